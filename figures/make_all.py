"""The main job (``make figures``): regenerate the figures of this folder.

What it writes, and why ``git status`` stays clean afterwards:

* The paper figures (``FIGURES``) are deterministic: ``_common.save`` strips
  the PNG's software stamp, so a rerun writes the same bytes. They are
  committed and rewritten in place.
* The benchmarks (``BENCHMARKS``) measure time, which changes on every run, so
  here they write into ``figures/out/`` (git-ignored). The committed results
  that the README quotes are written only by their own targets: ``make bench``
  (``bench_impact_solver.*``), ``make bench-dem`` (``bench_dem.*``, the full 60
  cycles), ``make bench-dem-sort`` (``bench_dem_sort.*``) and ``make bench-energy``
  (``bench_dem_energy.*``).
* The DEM-against-map figures (``fig_dem_*``, ``fig_map_vs_dem_cost``) come from
  ``make figures-dem`` (about 2 h); ``make figures-dem-plot`` redraws the deep
  bed's from the stored sweeps in ``figures/data/`` in seconds.

``python figures/make_all.py --no-benchmarks`` runs only the paper figures.
"""
import argparse
import os
import pathlib
import runpy
import sys
import time

HERE = pathlib.Path(__file__).resolve().parent
OUT = HERE / "out"            # git-ignored: everything here is regenerated output
OUT_ENV = "FIGURES_OUT"       # read by _common.output_dir()
FIGURES = [
    "fig_4_6_trajectories.py",
    "fig_4_7_separation.py",
    "fig_7_3_inelastic_trajectories.py",
    "fig_7_4_flight_time.py",
    "fig_impact_phase.py",
    "fig_8_6_hopper.py",
]
BENCHMARKS = [                # (script, extra arguments); each also gets --out OUT
    ("bench_impact_solver.py", []),
    ("bench_dem.py", ["--quick"]),   # 6 cycles here; `make bench-dem` runs the full 60
    ("bench_dem_energy.py", []),     # e = 1 energy conservation (issue 3), ~20 s
    ("bench_dem_sort.py", ["--quick"]),  # spatial sorting, ~1 min; `make bench-dem-sort`: full
]


def jobs(benchmarks: bool = True) -> list[tuple[str, list[str], pathlib.Path]]:
    """(script, argv after the script name, folder its outputs go to), in run order."""
    out = [(name, [], HERE) for name in FIGURES]
    if benchmarks:
        out += [(name, args + ["--out", str(OUT)], OUT) for name, args in BENCHMARKS]
    return out


def run(name: str, args: list[str], folder: pathlib.Path) -> None:
    """One script in this interpreter (numba's compiled functions are shared),
    with its argv and output folder; the environment is restored afterwards."""
    argv, sys.argv = sys.argv, [name] + args
    before = os.environ.get(OUT_ENV)
    os.environ[OUT_ENV] = str(folder)
    try:
        runpy.run_path(str(HERE / name), run_name="__main__")
    finally:
        sys.argv = argv
        if before is None:
            os.environ.pop(OUT_ENV, None)
        else:
            os.environ[OUT_ENV] = before


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--no-benchmarks", action="store_true",
                    help="only the paper figures (about 15 s), not the timing benchmarks")
    args = ap.parse_args()
    sys.path.insert(0, str(HERE))
    t_all = time.perf_counter()
    for name, script_args, folder in jobs(not args.no_benchmarks):
        t = time.perf_counter()
        run(name, script_args, folder)
        print(f"  {name}: {time.perf_counter() - t:.1f} s")
    print(f"all figures: {time.perf_counter() - t_all:.1f} s")


if __name__ == "__main__":
    main()
