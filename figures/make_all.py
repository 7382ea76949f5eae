"""The main job: regenerate every figure in this folder (``make figures``)."""
import pathlib
import runpy
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
SCRIPTS = [
    "fig_4_6_trajectories.py",
    "fig_4_7_separation.py",
    "fig_7_3_inelastic_trajectories.py",
    "fig_7_4_flight_time.py",
    "fig_impact_phase.py",
    "fig_8_6_hopper.py",
    "bench_impact_solver.py",
    "bench_dem.py",          # --quick here (6 cycles); `make bench-dem` runs the full 60
    "bench_dem_energy.py",   # e = 1 energy conservation (issue 3), ~10 s
]


def main():
    sys.path.insert(0, str(HERE))
    t_all = time.perf_counter()
    for name in SCRIPTS:
        t = time.perf_counter()
        argv, sys.argv = sys.argv, [name] + (["--quick"] if name == "bench_dem.py" else [])
        try:
            runpy.run_path(str(HERE / name), run_name="__main__")
        finally:
            sys.argv = argv
        print(f"  {name}: {time.perf_counter() - t:.1f} s")
    print(f"all figures: {time.perf_counter() - t_all:.1f} s")


if __name__ == "__main__":
    main()
