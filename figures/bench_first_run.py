"""First-run cost of the DEM (issue 27 item 4): wall time of the README's first
DEM block in a fresh interpreter, once with an empty numba cache (every kernel
compiles) and then with the cache that run left (the kernels load).

Each run is a new process with ``NUMBA_CACHE_DIR`` pointing at a fresh
temporary folder shared by the runs, in a scratch working folder (the block
writes ``my_bed.toml``, ``bed.ckpt.npz`` and ``snaps/``). The time is the whole
process, imports included, as a user waits for it. The compile notice of
:mod:`dem.warmup` goes to stderr and is kept in the JSON (first lines only).

    python figures/bench_first_run.py            # -> figures/bench_first_run.json
    python figures/bench_first_run.py --warm 3   # three warm reruns (default 2)

The machine's load average at the start and end of each run is recorded: on a
shared machine a cold run takes longer than on an idle one.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import platform
import subprocess
import sys
import tempfile
import time

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent

# The README's first DEM block (keep in step with README.md; it is run as one script).
BLOCK = '''
import dem

scene = dem.Scene.preset("table_4_1", gamma=1.8, settle_time=0.05)   # 100 frictionless discs, periodic
scene.to_toml("my_bed.toml")
sim = dem.Simulation(scene, samples_per_cycle=20)
res = sim.run(cycles=2, checkpoint="bed.ckpt.npz", snapshot_phases=[0.0], snapshot_dir="snaps")
res.probes
res.flags, res.large_overlaps, res.max_overlap, res.particle_steps_per_second
sim = dem.Simulation.resume("bed.ckpt.npz", scene)
sim.run_for(1.0)
sim.positions, sim.velocities, sim.spins, sim.radii, sim.masses, sim.phase
dem.contact_parameters(0.8)
'''


def _load() -> list[float]:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:                     # not on every platform
        return []


def run_block(cache: str, label: str) -> dict:
    """One fresh interpreter running BLOCK with NUMBA_CACHE_DIR=cache."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache,
               PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT / "src"),
                                                        os.environ.get("PYTHONPATH")])))
    with tempfile.TemporaryDirectory() as work:
        load0 = _load()
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, "-c", BLOCK], cwd=work, env=env,
                           capture_output=True, text=True)
        seconds = time.perf_counter() - t0
    if r.returncode != 0:
        raise SystemExit(f"{label} run failed (exit {r.returncode}):\n{r.stderr}")
    out = {"seconds": round(seconds, 1), "load_before": load0, "load_after": _load()}
    notice = [ln for ln in r.stderr.splitlines() if ln.strip()][:3]
    if notice:
        out["stderr_head"] = notice
    print(f"{label}: {seconds:.1f} s (load {load0} -> {out['load_after']})", flush=True)
    return out


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--warm", type=int, default=2, help="warm reruns (default 2)")
    ap.add_argument("--out", default=str(HERE / "bench_first_run.json"), help="JSON written")
    args = ap.parse_args(argv)
    import numba

    with tempfile.TemporaryDirectory() as cache:
        cold = run_block(cache, "cold (empty numba cache)")
        warm = [run_block(cache, f"warm {i + 1}") for i in range(args.warm)]
    result = {
        "what": "wall time of the README's first DEM block (table_4_1, 100 discs, 2 + 1 "
                "cycles, default threads) in a fresh interpreter, imports included",
        "cold_s": cold["seconds"],
        "warm_s": min(w["seconds"] for w in warm) if warm else None,
        "cold": cold,
        "warm": warm,
        "machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                    "numba": numba.__version__, "platform": platform.platform()},
        "date": time.strftime("%Y-%m-%d", time.gmtime()),
        "command": "python figures/bench_first_run.py",
    }
    pathlib.Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {args.out}")
    return result


if __name__ == "__main__":
    main()
