"""Engine A/B (issue 8): this tree's dem against the dem of another commit, on
the same bed, interleaved in one run, so that the VM's day-to-day speed
cancels out of the ratio.

The other commit is checked out into a temporary git worktree; each repeat
runs one fresh process per engine (``PYTHONPATH`` set to that engine's
``src``), alternating A, B, A, B, ... Each process builds the preset, settles
it (its own engine), warms up one step and times ``--steps`` vibrated steps
``--inner`` times on ``--threads`` threads. The beds differ between engines
when their physics differs (a process settles its own bed), so the ratio is
of throughput on statistically alike beds, not of identical trajectories.

Writes ``bench_engine_ab.json`` (every timing and the medians) into
``figures/out/`` (git-ignored; ``--out`` elsewhere). Needs git and an
otherwise idle machine.

    python figures/bench_engine_ab.py --commit 5bea430        # session 2's serial engine
    python figures/bench_engine_ab.py --commit 677afd1 --preset table_3_1 --threads 2
    python figures/bench_engine_ab.py --commit 5bea430 043877a acdcdee --repeats 3   # bisect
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

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent

CHILD = r"""
import json, sys, time
import numba
threads = int(sys.argv[2]); steps = int(sys.argv[3]); inner = int(sys.argv[4])
numba.set_num_threads(threads)
import dem
sc = dem.Scene.preset(sys.argv[1])
try:
    sim = dem.Simulation(sc, threads=threads)
except TypeError:                     # engines before the threads keyword
    sim = dem.Simulation(sc)
sim.settle()
sim.step(1)
out = []
cpu = []
thread = []
for _ in range(inner):
    t = time.perf_counter()
    c = time.process_time()
    h = time.thread_time()
    sim.step(steps)
    thread.append(time.thread_time() - h)
    cpu.append(time.process_time() - c)
    out.append(time.perf_counter() - t)
print(json.dumps({"seconds": out, "cpu_seconds": cpu, "thread_seconds": thread,
                  "n_particles": sc.n_particles}))
"""


def _run(src: pathlib.Path, preset: str, threads: int, steps: int, inner: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(src), NUMBA_NUM_THREADS=str(max(threads, 1)))
    r = subprocess.run([sys.executable, "-c", CHILD, preset, str(threads), str(steps),
                        str(inner)], capture_output=True, text=True, env=env, cwd=tempfile.gettempdir())
    if r.returncode != 0:
        raise SystemExit(f"engine at {src} failed:\n{r.stderr[-2000:]}")
    return json.loads(r.stdout.strip().splitlines()[-1])


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--commit", required=True, nargs="+",
                    help="the other engines' commits (B, or B1, B2, ... for several: a bisection "
                         "in one interleaved run)")
    ap.add_argument("--preset", default="table_2_3")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--steps", type=int, default=20000)
    ap.add_argument("--inner", type=int, default=5, help="timed blocks per process")
    ap.add_argument("--repeats", type=int, default=2, help="processes per engine")
    ap.add_argument("--out", default=str(HERE / "out"))
    ap.add_argument("--name", help="file name of the JSON (default bench_engine_ab.json)")
    a = ap.parse_args(argv)
    if a.threads < 1 or a.steps < 1 or a.inner < 1 or a.repeats < 1:
        raise SystemExit("--threads, --steps, --inner and --repeats must be >= 1")
    if shutil.which("git") is None:
        raise SystemExit("bench_engine_ab needs git")
    shas = []
    for c in a.commit:
        rev = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--verify", c + "^{commit}"],
                             capture_output=True, text=True)
        if rev.returncode != 0:
            raise SystemExit(f"--commit {c!r} is not a commit of {ROOT}")
        shas.append(rev.stdout.strip())
    head = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "HEAD"], capture_output=True,
                          text=True).stdout.strip()
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="dem_ab_"))
    engines = {"A": ROOT / "src"}
    runs: dict[str, list] = {"A": []}
    cpu_runs: dict[str, list] = {"A": []}
    thread_runs: dict[str, list] = {"A": []}
    loads = [os.getloadavg()[0]]
    try:
        for k, sha in enumerate(shas):
            tag = "B" if len(shas) == 1 else f"B{k + 1}"
            wt = tmp / tag
            subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-f", str(wt),
                            sha], check=True, capture_output=True)
            engines[tag] = wt / "src"
            runs[tag] = []
            cpu_runs[tag] = []
            thread_runs[tag] = []
        order = list(engines)
        for k in range(a.repeats):
            for tag in (order if k % 2 == 0 else order[::-1]):      # interleaved, alternating
                r = _run(engines[tag], a.preset, a.threads, a.steps, a.inner)
                rates = [a.steps * r["n_particles"] / s for s in r["seconds"]]
                runs[tag].extend(rates)
                cpu_rates = [a.steps * r["n_particles"] / s for s in r["cpu_seconds"]]
                cpu_runs[tag].extend(cpu_rates)
                thread_rates = [a.steps * r["n_particles"] / s for s in r["thread_seconds"]]
                thread_runs[tag].extend(thread_rates)
                loads.append(os.getloadavg()[0])
                print(f"repeat {k} {tag}: " + " ".join(f"{x / 1e6:.1f}" for x in rates)
                      + " e6 particle-steps/s (wall); CPU time: "
                      + " ".join(f"{x / 1e6:.1f}" for x in cpu_rates)
                      + "; thread CPU time: "
                      + " ".join(f"{x / 1e6:.1f}" for x in thread_rates)
                      + f"; load {loads[-1]:.1f}", flush=True)
    finally:
        for tag, src in engines.items():
            if tag != "A":
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force",
                                str(src.parent)], capture_output=True)
        shutil.rmtree(tmp, ignore_errors=True)
    med = {t: statistics.median(v) for t, v in runs.items()}
    med_cpu = {t: statistics.median(v) for t, v in cpu_runs.items()}
    med_thread = {t: statistics.median(v) for t, v in thread_runs.items()}
    dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--", "src"],
                           capture_output=True, text=True).stdout.strip()
    res = {"A": {"commit": head, "label": "this tree"
                 + (" (with uncommitted changes in src)" if dirty else "")},
           **{t: {"commit": sha} for t, sha in zip([t for t in engines if t != "A"], shas)},
           "preset": a.preset, "threads": a.threads, "steps": a.steps, "inner": a.inner,
           "repeats": a.repeats, "particle_steps_per_s": runs, "median": med,
           **{f"ratio_A_over_{t}": med["A"] / med[t] for t in med if t != "A"},
           "cpu_time_particle_steps_per_s": cpu_runs, "median_cpu_time": med_cpu,
           **{f"ratio_cpu_time_A_over_{t}": med_cpu["A"] / med_cpu[t]
              for t in med_cpu if t != "A"},
           "thread_time_particle_steps_per_s": thread_runs, "median_thread_time": med_thread,
           "ns_per_particle_step_thread_time": {t: 1e9 / m for t, m in med_thread.items()},
           **{f"ratio_thread_time_A_over_{t}": med_thread["A"] / med_thread[t]
              for t in med_thread if t != "A"},
           "load_average_1min": {"min": min(loads), "max": max(loads), "samples": loads},
           "cpus": os.cpu_count()}
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    name = a.name or "bench_engine_ab.json"
    (out / name).write_text(json.dumps(res, indent=1) + "\n")
    print("median " + ", ".join(f"{t} ({res[t]['commit'][:7]}) {m / 1e6:.1f}e6"
                                for t, m in med.items()))
    print("median thread CPU time " + ", ".join(f"{t} {m / 1e6:.1f}e6 ({1e9 / m:.1f} ns)"
                                                for t, m in med_thread.items()))
    print("median CPU time " + ", ".join(f"{t} {m / 1e6:.1f}e6" for t, m in med_cpu.items())
          + "; ratios " + ", ".join(f"{k} {v:.3f}" for k, v in res.items()
                                    if k.startswith("ratio")))


if __name__ == "__main__":
    main()
