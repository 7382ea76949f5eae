"""A sweep's first run on a cold numba cache, with and without compiling the
engine once before its workers start (:func:`dem.run_sweep`'s ``warm``;
``figures/bench_sweep_warm.py``). Each case runs in a fresh Python process
with an empty ``NUMBA_CACHE_DIR``; its CPU time is read from the process and
all its workers with psutil while they run."""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

__all__ = ["cold_sweep", "tree_cpu", "SWEEP_CHILD"]

SWEEP_CHILD = r"""
import sys, dem
scene = dem.Scene.preset("table_3_1", width_d=12, h0_d=3, settle_time=0.02)
study = dem.studies.PhaseMap(scene, gammas=[1.5, 2.5], seeds=[0], cycles=10, transient=2)
warm = sys.argv[1] == "warm"
if sys.argv[2] == "dask":
    import distributed
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        dem.run_sweep(dem.studies.phase_map.run_point, study.plan().points, client=client,
                      warm=warm, progress=False)
else:
    dem.run_sweep(dem.studies.phase_map.run_point, study.plan().points, workers=2, threads=1,
                  warm=warm, progress=False)
"""
"""The measured sweep: a two-point :class:`dem.studies.PhaseMap` on a tiny bed
over two workers (``local`` processes or a process-based dask ``LocalCluster``)."""


def tree_cpu(pid: int, seen: dict) -> dict:
    """Record the CPU seconds (user + system) of process ``pid`` and every
    descendant alive now into ``seen`` (pid -> last reading, so a worker's
    time is kept after it exits); returns ``seen``."""
    import psutil
    try:
        proc = psutil.Process(pid)
        procs = [proc] + proc.children(recursive=True)
    except psutil.Error:
        return seen
    for p in procs:
        try:
            t = p.cpu_times()
            seen[p.pid] = t.user + t.system
        except psutil.Error:
            pass
    return seen


def cold_sweep(warm: bool, how: str = "local", every: float = 0.2) -> dict:
    """One cold sweep (:data:`SWEEP_CHILD`) in a fresh process: ``how`` is
    ``"local"`` or ``"dask"``; returns wall seconds and the CPU seconds of the
    process and its workers (read every ``every`` s, so a worker's last
    reading may miss up to that much), with the load average."""
    if how not in ("local", "dask"):
        raise ValueError(f"how must be 'local' or 'dask', got {how!r}")
    with tempfile.TemporaryDirectory() as cache, tempfile.TemporaryFile("w+") as log:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache, DEM_COMPILE_NOTICE="0")
        t0 = time.perf_counter()
        child = subprocess.Popen([sys.executable, "-c", SWEEP_CHILD,
                                  "warm" if warm else "cold", how],
                                 env=env, stdout=subprocess.DEVNULL, stderr=log, text=True)
        seen: dict = {}
        while child.poll() is None:
            tree_cpu(child.pid, seen)
            time.sleep(every)
        wall = time.perf_counter() - t0
        log.seek(0)
        if child.returncode:
            raise RuntimeError(f"the {how} sweep failed:\n{log.read()[-3000:]}")
    return dict(how=how, warm=bool(warm), wall_seconds=wall, cpu_seconds=sum(seen.values()),
                processes=len(seen), load=os.getloadavg()[0])
