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

The machine's load average at the start and end of each run is recorded, and
the CPU time (user + system) beside the wall time: on a shared machine a cold
run's wall time is several times its CPU time.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import platform
import re
import resource
import subprocess
import sys
import tempfile
import time

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent

def readme_block() -> str:
    """The README's first DEM block (the first ``python`` block that makes a
    ``dem.Simulation``), read from README.md so that the timing is of the block a
    new user runs."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    for block in re.findall(r"```python\n(.*?)```", text, flags=re.S):
        if "dem.Simulation(" in block:
            return block
    raise SystemExit("README.md has no python block that makes a dem.Simulation")


BLOCK = readme_block()


def _load() -> list[float]:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:                     # not on every platform
        return []


def run_block(cache: str, label: str, threads: int | None = None) -> dict:
    """One fresh interpreter running BLOCK with NUMBA_CACHE_DIR=cache (and
    NUMBA_NUM_THREADS=threads if given)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=cache,
               PYTHONPATH=os.pathsep.join(filter(None, [str(ROOT / "src"),
                                                        os.environ.get("PYTHONPATH")])))
    env.pop("DEM_COMPILE_NOTICE", None)          # the notice as a user sees it
    if threads is not None:
        env["NUMBA_NUM_THREADS"] = str(threads)
    with tempfile.TemporaryDirectory() as work:
        load0 = _load()
        cpu0 = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, "-c", BLOCK], cwd=work, env=env,
                           capture_output=True, text=True)
        seconds = time.perf_counter() - t0
        cpu1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    if r.returncode != 0:
        raise SystemExit(f"{label} run failed (exit {r.returncode}):\n{r.stderr}")
    cpu = (cpu1.ru_utime - cpu0.ru_utime) + (cpu1.ru_stime - cpu0.ru_stime)
    out = {"seconds": round(seconds, 1), "cpu_seconds": round(cpu, 1),
           "load_before": load0, "load_after": _load()}
    notice = [ln for ln in r.stderr.splitlines() if ln.strip()][:3]
    if notice:
        out["stderr_head"] = notice
    print(f"{label}: {seconds:.1f} s wall, {cpu:.1f} s CPU (load {load0} -> "
          f"{out['load_after']})", flush=True)
    return out


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--warm", type=int, default=2, help="warm reruns (default 2)")
    ap.add_argument("--threads", type=int, default=None,
                    help="NUMBA_NUM_THREADS of the runs (default: numba's, every core); "
                         "1 on a machine shared with other jobs, where a 2-thread team "
                         "waits for busy cores")
    ap.add_argument("--out", default=str(HERE / "bench_first_run.json"), help="JSON written")
    args = ap.parse_args(argv)
    import numba

    with tempfile.TemporaryDirectory() as cache:
        cold = run_block(cache, "cold (empty numba cache)", args.threads)
        warm = [run_block(cache, f"warm {i + 1}", args.threads) for i in range(args.warm)]
    result = {
        "what": "wall time of the README's first DEM block (read from README.md) in a fresh "
                "interpreter, imports included",
        "block": BLOCK,
        "threads": args.threads if args.threads is not None else "numba default (all cores)",
        "cold_s": cold["seconds"],
        "warm_s": min(w["seconds"] for w in warm) if warm else None,
        "cold_cpu_s": cold["cpu_seconds"],
        "warm_cpu_s": min(w["cpu_seconds"] for w in warm) if warm else None,
        "note": "wall time depends on the machine's load (load_before/after: 1, 5, 15 min "
                "averages); the CPU time (user + system of the run) much less so",
        "cold": cold,
        "warm": warm,
        "machine": {"cpus": os.cpu_count(), "python": platform.python_version(),
                    "numba": numba.__version__, "platform": platform.platform()},
        "date": time.strftime("%Y-%m-%d", time.gmtime()),
        "command": "python figures/bench_first_run.py"
                   + (f" --threads {args.threads}" if args.threads is not None else ""),
    }
    pathlib.Path(args.out).write_text(json.dumps(result, indent=1) + "\n")
    print(f"wrote {args.out}")
    return result


if __name__ == "__main__":
    main()
