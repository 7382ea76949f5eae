"""Compile-time A/B (issue 28, item 6): the engine's cold compile and cached
load in this tree against another commit, interleaved.

Each round runs, for each engine, one fresh interpreter with an empty
``NUMBA_CACHE_DIR`` (the cold compile) and a second one from the cache it
filled (the cached load), on the code of ``dem.bench.engine.compile_time`` (import
dem, a tiny frictional and a frictionless bed on two chunks). Wall and CPU
seconds are recorded (CPU time is what a busy machine inflates least); the
order of the engines alternates between rounds.

    python figures/bench_compile_ab.py --commit 81d4f0a --repeats 2

Writes ``bench_compile_ab.json`` into ``figures/out/`` (``--out``, ``--name``).
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import shutil
import statistics
import subprocess
import sys
import tempfile

import _common

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent

CODE = (
    "import time; t=time.perf_counter(); c=time.process_time(); import dem; "
    "s=dem.Simulation(dem.Scene(n_particles=20, width=0.01, settle_time=0.001), threads=2); "
    "s.run(0.05, progress=False); s2=dem.Simulation(dem.Scene.preset('table_4_1', "
    "n_particles=20, width=0.01, settle_time=0.001), threads=2); s2.run(0.05, progress=False); "
    "print(time.perf_counter()-t, time.process_time()-c)")


def _run(src: pathlib.Path, cache: str) -> tuple[float, float]:
    env = dict(os.environ, PYTHONPATH=str(src), NUMBA_CACHE_DIR=cache)
    r = subprocess.run([sys.executable, "-c", CODE], env=env, capture_output=True, text=True,
                       cwd=tempfile.gettempdir())
    if r.returncode != 0:
        raise SystemExit(f"engine at {src} failed:\n{r.stderr[-2000:]}")
    wall, cpu = r.stdout.strip().splitlines()[-1].split()
    return float(wall), float(cpu)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--commit", required=True, help="the other engine's commit (B)")
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--out", default=str(HERE / "out"))
    ap.add_argument("--name", default="bench_compile_ab.json")
    a = ap.parse_args(argv)
    if a.repeats < 1:
        raise SystemExit("--repeats must be >= 1")
    head, sha = _common.other_commit(ROOT, a.commit)
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="dem_compile_ab_"))
    engines = {"A": ROOT / "src", "B": tmp / "B" / "src"}
    rows = []
    try:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-f",
                        str(tmp / "B"), sha], check=True, capture_output=True)
        for k in range(a.repeats):
            for tag in (("A", "B") if k % 2 == 0 else ("B", "A")):
                cache = tempfile.mkdtemp(prefix="numba_cache_", dir=tmp)
                la0 = os.getloadavg()[0]
                cold = _run(engines[tag], cache)
                cached = _run(engines[tag], cache)
                rows.append({"engine": tag, "repeat": k, "cold_wall_s": cold[0],
                             "cold_cpu_s": cold[1], "cached_wall_s": cached[0],
                             "cached_cpu_s": cached[1],
                             "load_average_1min": [la0, os.getloadavg()[0]]})
                print(json.dumps(rows[-1]), flush=True)
    finally:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tmp / "B")],
                       capture_output=True)
        shutil.rmtree(tmp, ignore_errors=True)
    med = {t: {f: statistics.median(r[f] for r in rows if r["engine"] == t)
               for f in ("cold_wall_s", "cold_cpu_s", "cached_wall_s", "cached_cpu_s")}
           for t in engines}
    res = {"A": {"commit": head, "label": "this tree"}, "B": {"commit": sha},
           "runs": rows, "median": med,
           "cold_cpu_ratio_A_over_B": med["A"]["cold_cpu_s"] / med["B"]["cold_cpu_s"],
           "cold_wall_ratio_A_over_B": med["A"]["cold_wall_s"] / med["B"]["cold_wall_s"],
           "cpus": os.cpu_count()}
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / a.name).write_text(json.dumps(res, indent=1) + "\n")
    print(json.dumps(res["median"], indent=1))
    print(f"cold compile, CPU time: A/B = {res['cold_cpu_ratio_A_over_B']:.3f}")


if __name__ == "__main__":
    main()
