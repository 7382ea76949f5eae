"""Where a cold compile goes (issue 28, item 6): the numba compilations of the
workload of ``dem.bench.engine.COMPILE_CODE`` (import dem, a tiny frictional
and a frictionless bed on two chunks) in a fresh interpreter with an empty
``NUMBA_CACHE_DIR``, one row per compiled specialisation: the kernel, its
inclusive and exclusive (callees' compilations removed) wall seconds, and the
whole run's wall and CPU seconds.

    python figures/bench_compile_kernels.py [--src PATH] [--name NAME]

``--src`` times another tree's ``src`` (e.g. a ``git worktree`` of main).
Writes ``figures/out/<name>`` (default ``bench_compile_kernels.json``).
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent

CHILD = r"""
import json, time
from numba.core import event
stack, rows = [], []
class L(event.Listener):
    def on_start(self, ev):
        stack.append([time.perf_counter(), 0.0])
    def on_end(self, ev):
        t0, child = stack.pop()
        dt = time.perf_counter() - t0
        if stack:
            stack[-1][1] += dt
        d = ev.data["dispatcher"]
        rows.append({"kernel": f"{d.py_func.__module__}.{d.py_func.__qualname__}",
                     "args": str(ev.data["args"])[:300], "inclusive_s": dt,
                     "exclusive_s": dt - child})
event.register("numba:compile", L())
t = time.perf_counter(); c = time.process_time()
import dem
s = dem.Simulation(dem.Scene(n_particles=20, width=0.01, settle_time=0.001), threads=2)
s.run(0.05, progress=False)
s2 = dem.Simulation(dem.Scene.preset('table_4_1', n_particles=20, width=0.01,
                                     settle_time=0.001), threads=2)
s2.run(0.05, progress=False)
print(json.dumps({"wall_s": time.perf_counter() - t, "cpu_s": time.process_time() - c,
                  "compilations": rows}))
"""


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--src", default=str(HERE.parent / "src"))
    ap.add_argument("--name", default="bench_compile_kernels.json")
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, PYTHONPATH=a.src, NUMBA_CACHE_DIR=cache)
        la0 = os.getloadavg()[0]
        r = subprocess.run([sys.executable, "-c", CHILD], env=env, capture_output=True,
                           text=True, cwd=tempfile.gettempdir())
    if r.returncode != 0:
        raise SystemExit(r.stderr[-3000:])
    res = json.loads(r.stdout.strip().splitlines()[-1])
    res["src"] = a.src
    res["load_average_1min"] = [la0, os.getloadavg()[0]]
    res["compilations"].sort(key=lambda row: -row["exclusive_s"])
    by_kernel: dict = {}
    for row in res["compilations"]:
        k = by_kernel.setdefault(row["kernel"], {"specialisations": 0, "exclusive_s": 0.0})
        k["specialisations"] += 1
        k["exclusive_s"] += row["exclusive_s"]
    res["by_kernel"] = dict(sorted(by_kernel.items(), key=lambda kv: -kv[1]["exclusive_s"]))
    out = HERE / "out"
    out.mkdir(exist_ok=True)
    (out / a.name).write_text(json.dumps(res, indent=1) + "\n")
    print(f"wall {res['wall_s']:.1f} s, CPU {res['cpu_s']:.1f} s, "
          f"{len(res['compilations'])} compilations")
    for k, v in res["by_kernel"].items():
        print(f"{v['exclusive_s']:7.2f} s  x{v['specialisations']}  {k}")
    return res


if __name__ == "__main__":
    main()
