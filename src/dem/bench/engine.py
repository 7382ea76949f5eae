"""Timing the dem engine on a settled bed (issues 8 and 28).

The building blocks a user benchmarking their own bed needs: a settled bed
(:func:`settled`), wider beds made of side-by-side copies of it (:func:`tiled`,
so that the work per particle stays the same and only the cost of size
shows), the seconds of a number of vibrated steps (:func:`timed_steps`), the
cost against N and threads (:func:`scaling`, with the memory of the state,
:func:`state_bytes`), two independent one-thread runs at once, the ceiling
of any two-thread speed-up (:func:`two_runs`), the machine loaded by one busy
process per core (:func:`loaded_throughput`, :func:`loaded_ratios`), sweep mode
(:func:`sweep_throughput`), the frictionless kernel against the full one
(:func:`frictionless_gain`), restitution error against the time step
(:func:`restitution_vs_dt`) and compile time in a fresh interpreter
(:func:`compile_time`).

Nothing here asserts a speed: the functions return seconds and
particle-steps per second, each timed row with the 1-minute load average
(:func:`load_average`), since the numbers are only as good as the machine is idle.
"""
from __future__ import annotations

import json
import os
import resource
import subprocess
import sys
import tempfile
import time

import numba
import numpy as np
import pandas as pd

from bounceball.validation import check_bool, check_int, check_positive

from ..scene import Scene
from ..simulation import Simulation

__all__ = ["MAX_THREADS", "THESIS_CPU_HOURS", "COMPILE_CODE", "BUSY_CODE", "load_average",
           "bed_key", "compile_time", "settled", "tiled", "timed_steps", "state_bytes",
           "scaling", "two_runs", "loaded_throughput", "loaded_ratios", "chunks_on_one_thread",
           "full_run",
           "sweep_throughput", "frictionless_gain", "restitution_vs_dt"]

MAX_THREADS = numba.config.NUMBA_NUM_THREADS  # type: ignore[attr-defined]
"""Most threads numba offers on this machine (the scaling runs 1 ... this)."""
THESIS_CPU_HOURS = 8.1
"""The thesis's cost of the Table 2.3 run (60 cycles) on a 50 MHz Sparc 20, CPU hours."""

COMPILE_CODE = (
    "import time; t=time.perf_counter(); c=time.process_time(); import dem; "
    "s=dem.Simulation(dem.Scene(n_particles=20, width=0.01, settle_time=0.001), threads=2); "
    "s.run(0.05, progress=False); s2=dem.Simulation(dem.Scene.preset('table_4_1', "
    "n_particles=20, width=0.01, settle_time=0.001), threads=2); s2.run(0.05, progress=False); "
    "print(time.perf_counter()-t, time.process_time()-c)")
"""What :func:`compile_time` runs: import dem, a tiny frictional and a frictionless
bed (the serial and the parallel paths); prints wall and CPU seconds."""

BUSY_CODE = "import time\nt = time.time() + {limit}\nwhile time.time() < t: pass\n"
"""One busy process of :func:`loaded_throughput` (a bounded spin loop)."""


def _check_sim(sim, name: str = "sim") -> Simulation:
    if not isinstance(sim, Simulation):
        raise TypeError(f"{name} must be a dem.Simulation, got {type(sim).__name__}")
    return sim


def load_average() -> list[float]:
    """The 1-, 5- and 15-minute load averages, rounded to 0.01."""
    return [round(x, 2) for x in os.getloadavg()]


def bed_key(label: str) -> str:
    """The JSON key of a bed label: its first line, spaces and dots as ``_``
    (``"Table 2.3\\nN = 1000"`` -> ``"Table_2_3"``)."""
    return _bed_key(label)


def _check_beds(beds) -> list:
    """``beds`` as a list of checked (label, base, copies, steps) tuples."""
    beds = list(beds)
    if not beds:
        raise ValueError("beds must name at least one (label, base, copies, steps)")
    for b in beds:
        if not (isinstance(b, (tuple, list)) and len(b) == 4):
            raise ValueError(f"beds must hold (label, base, copies, steps) tuples, got {b!r}")
        _bed_key(b[0], "beds (label)")
        _check_sim(b[1], "beds")
        check_int("copies", b[2]), check_int("steps", b[3])
    return beds


def _bed_key(label, name: str = "label") -> str:
    if not isinstance(label, str) or not label.strip():
        raise ValueError(f"{name} must be a non-empty string, got {label!r}")
    return label.split("\n")[0].replace(" ", "_").replace(".", "_")


def _compile_run(code: str, env=None) -> tuple[float, float]:
    r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                       text=True, check=True)
    wall, cpu = r.stdout.strip().splitlines()[-1].split()
    return float(wall), float(cpu)


def compile_time(cold: bool = True, code: str = COMPILE_CODE) -> dict:
    """Seconds to import dem and run a tiny bed in a fresh interpreter.

    Parameters
    ----------
    cold : bool
        True: with an empty ``NUMBA_CACHE_DIR`` (``cold_compile_s``;
        ``cold_compile_cpu_s``: the process's CPU time, which a busy machine
        does not inflate), then again from the cache it filled
        (``cached_load_s``). False: only the load from this machine's cache
        (filled first if need be); ``cold_compile_s`` is None.
    code : str
        Python code that prints its wall and CPU seconds on its last line
        (default :data:`COMPILE_CODE`).

    Returns
    -------
    dict
        ``cold_compile_s``, ``cold_compile_cpu_s`` (cold only), ``note``
        (warm only), ``cached_load_s``, ``cached_load_cpu_s``,
        ``load_average`` (before and after).
    """
    cold = check_bool("cold", cold)
    if not isinstance(code, str) or not code.strip():
        raise ValueError(f"code must be a non-empty string of Python, got {code!r}")
    la0 = load_average()
    out: dict = {}
    if cold:
        with tempfile.TemporaryDirectory() as cache:
            env = dict(os.environ, NUMBA_CACHE_DIR=cache)
            out["cold_compile_s"], out["cold_compile_cpu_s"] = _compile_run(code, env)
            out["cached_load_s"], out["cached_load_cpu_s"] = _compile_run(code, env)
    else:
        _compile_run(code)
        out = {"cold_compile_s": None, "note": "--quick: cold compile not measured (python "
                                               "figures/bench_dem.py --quick --compile does)"}
        out["cached_load_s"], out["cached_load_cpu_s"] = _compile_run(code)
    out["load_average"] = [la0, load_average()]
    return out


def settled(scene: Scene, threads: int = 1) -> Simulation:
    """A simulation of ``scene`` after its settling phase (``Simulation.settle``)."""
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")
    sim = Simulation(scene, threads=check_int("threads", threads))
    sim.settle()
    return sim


def tiled(base: Simulation, copies: int, threads: int | None) -> Simulation:
    """A bed ``copies`` times as wide, made of side-by-side copies of ``base``.

    The copies start in the same state and move alike, so the work per
    particle is that of ``base`` and only the cost of size shows.

    Parameters
    ----------
    base : dem.Simulation
        A settled bed (:func:`settled`).
    copies : int
        Copies side by side (>= 1; 1: the same state in a fresh simulation).
    threads : int or None
        Threads of the new simulation (None: the default choice).

    Returns
    -------
    dem.Simulation
    """
    _check_sim(base, "base")
    copies = check_int("copies", copies)
    if threads is not None:
        threads = check_int("threads", threads)
    n = base.scene.n_particles
    sc = base.scene.replace(n_particles=n * copies, width=base.scene.width * copies)
    pos = np.tile(base.positions, (copies, 1))
    pos[:, 0] += np.repeat(np.arange(copies) * base.scene.width, n)
    return Simulation.from_state(sc, pos, np.tile(base.velocities, (copies, 1)),
                                 np.tile(base.spins, copies), np.tile(2 * base.radii, copies),
                                 threads=threads)


def timed_steps(sim: Simulation, steps: int) -> float:
    """Seconds for ``steps`` vibrated steps of ``sim`` (after one warm-up step)."""
    _check_sim(sim)
    steps = check_int("steps", steps)
    sim.step(1)
    t = time.perf_counter()
    sim.step(steps)
    return time.perf_counter() - t


def state_bytes(sim: Simulation) -> int:
    """Bytes of the arrays of a simulation's state: particles, neighbour list,
    forces and (frictional beds) the tangential springs."""
    _check_sim(sim)
    bundles = [sim.particles, sim.neighbours, sim.forces] + ([sim.friction] if sim.friction else [])
    return int(sum(a.nbytes for b in bundles for a in b if isinstance(a, np.ndarray)))


def scaling(base: Simulation, sizes, steps: int, lammps: bool = True) -> pd.DataFrame:
    """Cost per particle-step against N and threads, from one settled bed.

    Every N is ``base`` tiled (:func:`tiled`) and runs the same ``steps``
    from the same state on 1 ... :data:`MAX_THREADS` threads; with ``lammps``
    the same beds in LAMMPS on 1 and 2 ranks in both pair styles
    (:func:`dem.bench.lammps.run_lammps`; skipped where ``lmp`` is missing).

    Parameters
    ----------
    base : dem.Simulation
    sizes : sequence of int
        Target particle numbers (rounded down to whole copies, at least one).
    steps : int
    lammps : bool

    Returns
    -------
    pandas.DataFrame
        One row per code, threads (ranks) and N: ``code``, ``threads``,
        ``n_particles``, ``steps``, ``seconds``, ``ns_per_particle_step``; dem
        rows also ``state_bytes_per_particle``, ``peak_rss_growth_kb`` and
        ``pairs_per_particle``.
    """
    from .lammps import LAMMPS_STYLES, run_lammps
    _check_sim(base, "base")
    if isinstance(sizes, (str, bytes)) or not hasattr(sizes, "__iter__"):
        raise ValueError(f"sizes must be a sequence of particle numbers, got {sizes!r}")
    sizes = [check_int("sizes", n) for n in sizes]
    if not sizes:
        raise ValueError("sizes must not be empty")
    steps = check_int("steps", steps)
    lammps = check_bool("lammps", lammps)
    rows = []
    for n in sizes:
        copies = max(1, n // base.scene.n_particles)
        for threads in range(1, MAX_THREADS + 1):
            numba.set_num_threads(threads)
            rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
            sim = tiled(base, copies, threads)
            sec = timed_steps(sim, steps)
            rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
            rows.append({"code": "dem", "threads": threads, "n_particles": sim.scene.n_particles,
                         "steps": steps, "seconds": sec,
                         "ns_per_particle_step": sec / (steps * sim.scene.n_particles) * 1e9,
                         "state_bytes_per_particle": state_bytes(sim) / sim.scene.n_particles,
                         "peak_rss_growth_kb": rss1 - rss0,
                         "pairs_per_particle": sim.neighbours.partner.size / sim.scene.n_particles})
        numba.set_num_threads(MAX_THREADS)
        if not lammps:
            continue
        twin = tiled(base, copies, 1)
        for ranks in (1, 2):
            for style, code in LAMMPS_STYLES.items():
                lm = run_lammps(twin, steps, ranks, style)
                if lm.get("particle_steps_per_s"):
                    rows.append({"code": code, "threads": ranks,
                                 "n_particles": twin.scene.n_particles, "steps": steps,
                                 "seconds": lm["loop_seconds"],
                                 "ns_per_particle_step": 1e9 / lm["particle_steps_per_s"]})
    return pd.DataFrame(rows)


# ------------------------------------------------- two independent runs at once
_BARRIER = None


def _init_copy_worker(barrier) -> None:
    global _BARRIER
    _BARRIER = barrier
    numba.set_num_threads(1)


def _timed_copy(scene, pos, vel, spins, diameters, steps: int) -> float:
    """One run of the two-runs ceiling: build, warm up, wait for the other
    process, then time ``steps`` steps on one thread."""
    sim = Simulation.from_state(scene, pos, vel, spins, diameters, threads=1)
    sim.step(1)
    assert _BARRIER is not None, "run through two_runs (the pool's initializer sets the barrier)"
    _BARRIER.wait()
    t = time.perf_counter()
    sim.step(steps)
    return time.perf_counter() - t


def copy_pool(processes: int = 2):
    """A spawn process pool whose workers run one thread each and meet at a
    barrier before timing (what :func:`two_runs` submits to); use it as a
    context manager."""
    import concurrent.futures as cf
    import multiprocessing as mp
    processes = check_int("processes", processes)
    ctx = mp.get_context("spawn")
    return cf.ProcessPoolExecutor(processes, mp_context=ctx, initializer=_init_copy_worker,
                                  initargs=(ctx.Barrier(processes),))


def two_runs(sim: Simulation, steps: int, pool, runs: int = 2) -> float:
    """Seconds of the slower of ``runs`` one-thread runs of the state of
    ``sim``, started together in the processes of ``pool`` (:func:`copy_pool`
    with as many processes): what the machine gives independent work, the
    ceiling of any thread speed-up of one run."""
    _check_sim(sim)
    steps = check_int("steps", steps)
    runs = check_int("runs", runs)
    state = (sim.scene, sim.positions, sim.velocities, sim.spins, 2 * sim.radii, steps)
    return max(f.result() for f in [pool.submit(_timed_copy, *state) for _ in range(runs)])


__all__ += ["copy_pool"]


# ------------------------------------------------------------- a busy machine
_LOADED_CASES = (("1 thread", 1, True), ("default (threads=None)", None, True),
                 ("2 threads (default fallback)", 2, True), ("2 threads forced", 2, False))


def loaded_throughput(beds, repeats: int, busy_seconds: float = 600.0,
                      verbose: bool = True, busy_processes: int | None = None) -> dict:
    """No collapse under load (issue 28, item 5).

    One busy process per core (a bounded spin loop at this process's niceness; or
    ``busy_processes`` of them, 0: only what else runs on the machine) while
    dem runs each bed on 1 thread, with the default ``threads=None``, on 2
    threads as a simulation runs them (``ADAPT_TO_LOAD``: fewer OS threads
    when cores are busy) and on 2 forced OS threads (the engine before issue
    28); interleaved rounds (the order reversed every other round), wall time.

    Parameters
    ----------
    beds : sequence of (label, dem.Simulation, copies, steps)
        Label, settled base bed, copies side by side, steps per run.
    repeats : int
    busy_seconds : float
        Upper bound on the life of the busy processes (they are killed at the end).
    verbose : bool
        Print each run's throughput.
    busy_processes : int, optional
        Busy processes to start (default one per core; 0: none, the machine's
        own load only).

    Returns
    -------
    dict
        ``busy_processes``, ``busy_niceness``, ``load_average_at_start``,
        ``load_average_at_end``, ``seconds``, ``runs`` (one dict per run) and
        per bed ``ratios_<key>`` (:func:`loaded_ratios`).
    """
    from .. import simulation as dem_simulation
    beds = _check_beds(beds)
    repeats = check_int("repeats", repeats)
    limit = check_positive("busy_seconds", busy_seconds)
    cores = len(os.sched_getaffinity(0))
    n_busy = cores if busy_processes is None else check_int("busy_processes", busy_processes, 0)
    procs = [subprocess.Popen([sys.executable, "-c", BUSY_CODE.format(limit=limit)])
             for _ in range(n_busy)]
    rows = []
    adapt = dem_simulation.ADAPT_TO_LOAD
    t_start = time.perf_counter()
    try:
        time.sleep(2.0 if procs else 0.0)    # let the loops take their cores
        la_start = load_average()
        for rep in range(repeats):
            for label, base, copies, steps in beds:
                for case, threads, adaptive in (_LOADED_CASES[::-1] if rep % 2 else _LOADED_CASES):
                    dem_simulation.ADAPT_TO_LOAD = adaptive
                    numba.set_num_threads(min(threads or MAX_THREADS, MAX_THREADS))
                    try:
                        sim = tiled(base, copies, threads)
                        # the collapse being measured, fewer steps where it is expected
                        n = steps if adaptive else max(steps // 4, 50)
                        sec = timed_steps(sim, n)
                        busy = dem_simulation.busy_elsewhere()
                    finally:
                        dem_simulation.ADAPT_TO_LOAD = adapt
                        numba.set_num_threads(MAX_THREADS)
                    rows.append({"bed": label, "case": case, "threads": sim.threads,
                                 "adapt_to_load": adaptive, "repeat": rep,
                                 "n_particles": sim.scene.n_particles, "steps": n,
                                 "seconds": sec,
                                 "particle_steps_per_s": n * sim.scene.n_particles / sec,
                                 "busy_elsewhere": busy, "load_average": load_average()})
                    if verbose:
                        print(f"loaded {label.split(chr(10))[0]} {case}: "
                              f"{rows[-1]['particle_steps_per_s'] / 1e6:.2f}e6", flush=True)
    finally:
        for pr in procs:
            pr.kill()
            pr.wait()
    out = {"busy_processes": n_busy, "busy_niceness": os.nice(0),
           "load_average_at_start": la_start,
           "load_average_at_end": load_average(),
           "seconds": time.perf_counter() - t_start, "runs": rows}
    out.update(loaded_ratios(pd.DataFrame(rows)))
    return out


def loaded_ratios(runs) -> dict:
    """Per bed (``ratios_<key>``, :func:`bed_key`): the median throughput of
    each case of :func:`loaded_throughput` and its ratios to one thread
    (target: ``>= 0.9``), and the worst default 2-thread run against the
    median one-thread run.

    Parameters
    ----------
    runs : pandas.DataFrame or list of dict
        Rows with ``bed``, ``case`` (the four case names) and ``particle_steps_per_s``.
    """
    df = pd.DataFrame(runs)
    need = {"bed", "case", "particle_steps_per_s"}
    if not need <= set(df.columns):
        raise ValueError(f"runs must have columns {sorted(need)}, got {sorted(df.columns)}")
    out = {}
    for label, g in df.groupby("bed", sort=False):
        med = g.groupby("case").particle_steps_per_s.median()
        missing = [c for c, _, _ in _LOADED_CASES if c not in med]
        if missing:
            raise ValueError(f"runs of bed {label!r} lack the case(s) {missing}")
        one = med["1 thread"]
        out[f"ratios_{_bed_key(label, 'runs (bed)')}"] = {
            "median_particle_steps_per_s": {k: float(v) for k, v in med.items()},
            "default_threads_None_vs_1_thread": float(med["default (threads=None)"] / one),
            "default_2_threads_vs_1_thread": float(med["2 threads (default fallback)"] / one),
            "forced_2_threads_vs_1_thread": float(med["2 threads forced"] / one),
            "worst_default_2_threads_vs_median_1_thread": float(
                g[g.case == "2 threads (default fallback)"].particle_steps_per_s.min() / one),
            "target": ">= 0.9"}
    return out


def chunks_on_one_thread(beds, repeats: int = 4, chunks: int = 2) -> dict:
    """What the load fallback costs (issue 28, item 5): ``chunks`` force chunks
    run in turn on one OS thread (:func:`dem.simulation.os_threads` when the
    other cores are busy) against one chunk, in this thread's CPU time per
    particle-step, which other processes on the machine inflate little (a
    wall-time ratio under load mixes this cost with the scheduler's).
    Interleaved: the order of the two cases alternates between repeats.

    Parameters
    ----------
    beds : sequence of (label, dem.Simulation, copies, steps)
        As :func:`loaded_throughput`.
    repeats : int
    chunks : int
        Force chunks of the fallback run (>= 2).

    Returns
    -------
    dict with ``runs`` (one dict per run: bed, case, ns per particle-step of
    thread CPU time) and per bed (:func:`bed_key`) ``median_ns_1_chunk``,
    ``median_ns_chunks_on_1_thread`` and ``ratio`` (one chunk's time over the
    fallback's: the fallback's speed relative to one thread, target >= 0.9).
    """
    from .. import simulation as dem_simulation
    beds = _check_beds(beds)
    repeats = check_int("repeats", repeats)
    chunks = check_int("chunks", chunks, 2)
    probe = dem_simulation.busy_elsewhere
    dem_simulation.busy_elsewhere = lambda: 10 ** 6      # every other core busy: 1 OS thread
    rows = []
    try:
        for rep in range(repeats):
            for label, base, copies, steps in beds:
                cases = (("1 chunk", 1), (f"{chunks} chunks on 1 thread", chunks))
                for case, th in cases[::-1] if rep % 2 else cases:
                    sim = tiled(base, copies, th)
                    sim.step(1)
                    t = time.thread_time()
                    sim.step(steps)
                    ns = (time.thread_time() - t) / (steps * sim.scene.n_particles) * 1e9
                    rows.append({"bed": label, "case": case, "repeat": rep, "ns": ns,
                                 "load_average": load_average()})
    finally:
        dem_simulation.busy_elsewhere = probe
    df = pd.DataFrame(rows)
    out: dict = {"chunks": chunks, "runs": rows}
    for label, g in df.groupby("bed", sort=False):
        med = g.groupby("case").ns.median()
        one, fall = float(med["1 chunk"]), float(med[f"{chunks} chunks on 1 thread"])
        out[bed_key(str(label))] = {"median_ns_1_chunk": one,
                                    "median_ns_chunks_on_1_thread": fall,
                                    "ratio": one / fall, "target": ">= 0.9"}
    return out


# ------------------------------------------------------------- whole runs
def full_run(base: Simulation, cycles: float, threads: int | None = None) -> dict:
    """``cycles`` drive cycles of ``base``'s state, with probes, and the cost
    of a 60-cycle run against the thesis's (:data:`THESIS_CPU_HOURS`).

    ``threads``: the run's threads; ``None`` (default) takes what
    ``Simulation(threads=None)`` takes for the bed, as a user's run would
    (:func:`dem.simulation.default_threads`: one thread for the Table 2.3
    bed, where a second does not pay)."""
    _check_sim(base, "base")
    cycles = check_positive("cycles", cycles)
    sim = tiled(base, 1, threads)
    res = sim.run(cycles, progress=False)
    return {"cycles": cycles, "threads": sim.threads, "steps": res.steps,
            "seconds": res.seconds, "particle_steps_per_s": res.particle_steps_per_second,
            "full_60_cycle_seconds": res.seconds * 60 / cycles,
            "speedup_vs_thesis": THESIS_CPU_HOURS * 3600 / (res.seconds * 60 / cycles),
            "dt": sim.dt, "large_overlaps": res.large_overlaps, "max_overlap": res.max_overlap,
            "rebuilds": res.rebuilds}


def _one_run(preset: str, seed: int, cycles: float) -> tuple[int, float]:
    numba.set_num_threads(1)
    sim = settled(Scene.preset(preset, seed=seed))
    res = sim.run(cycles, progress=False)
    return res.steps * sim.scene.n_particles, res.seconds


def sweep_throughput(cycles: float, runs: int = 2, preset: str = "table_2_3") -> dict:
    """Sweep mode: ``runs`` independent runs of a preset (seeds 0, 1, ...) at
    once, one process (one thread) each, as :func:`dem.run_sweep` runs them.

    Returns
    -------
    dict
        ``runs``, ``cycles_each``, ``particle_steps``, ``slowest_run_seconds``,
        ``aggregate_particle_steps_per_s``.
    """
    import concurrent.futures as cf
    import multiprocessing as mp
    cycles = check_positive("cycles", cycles)
    runs = check_int("runs", runs)
    Scene.preset(preset)                     # a bad name raises here, not in a worker
    with cf.ProcessPoolExecutor(runs, mp_context=mp.get_context("spawn")) as pool:
        out = list(pool.map(_one_run, [preset] * runs, range(runs), [cycles] * runs))
    psteps = sum(o[0] for o in out)
    slowest = max(o[1] for o in out)
    return {"runs": runs, "cycles_each": cycles, "particle_steps": psteps,
            "slowest_run_seconds": slowest, "aggregate_particle_steps_per_s": psteps / slowest}


def frictionless_gain(preset: str, steps: int) -> dict:
    """The frictionless path (spins, torques and springs skipped at run time:
    a ``(T, 0)`` torque buffer, :func:`dem._engine.state.frictionless`; until
    issue 28 a ``friction=None`` specialisation) against the full kernel
    running the same frictionless scene (mu = 0: the same physics), one
    thread, from the same settled state.

    Returns
    -------
    dict
        ``preset``, ``n_particles``, ``steps``, ``frictionless_kernel`` and
        ``full_kernel`` (``seconds``, ``particle_steps_per_s``),
        ``speedup_frictionless`` (full seconds / frictionless seconds).
    """
    from .._engine.state import Friction
    steps = check_int("steps", steps)
    sc = Scene.preset(preset, settle_time=0.1)
    base = settled(sc)
    out: dict = {"preset": preset, "n_particles": sc.n_particles, "steps": steps}
    for label in ("frictionless_kernel", "full_kernel"):
        numba.set_num_threads(1)
        sim = tiled(base, 1, 1)
        if label == "full_kernel":
            sim.friction = Friction(np.zeros((sim.threads, sc.n_particles)))
        sec = timed_steps(sim, steps)
        out[label] = {"seconds": sec, "particle_steps_per_s": steps * sc.n_particles / sec}
    numba.set_num_threads(MAX_THREADS)
    out["speedup_frictionless"] = (out["full_kernel"]["seconds"]
                                   / out["frictionless_kernel"]["seconds"])
    return out


def restitution_vs_dt(restitutions=(0.3, 0.8, 0.95),
                      dt_fractions=(0.15, 0.1, 0.07, 0.05, 0.03, 0.02, 0.01)) -> pd.DataFrame:
    """Measured restitution of a head-on pair (:func:`dem.bench.accuracy.head_on_pair`)
    against the time step (``dt_fraction`` of the scene's stability limit).

    Returns
    -------
    pandas.DataFrame
        ``restitution``, ``dt_fraction``, ``steps_per_contact`` (contact
        duration / dt), ``measured``, ``relative_error`` (measured / asked - 1).
    """
    from ..parameters import contact_parameters
    from .accuracy import head_on_pair
    from bounceball.validation import check_real
    es = [check_real("restitutions", e, 0.0, 1.0, low_open=True) for e in restitutions]
    fr = [check_real("dt_fractions", f, 0.0, 1.0, low_open=True) for f in dt_fractions]
    rows = []
    for e in es:
        for frac in fr:
            e_meas, dt, _ = head_on_pair(e, dt_fraction=frac)
            tau = contact_parameters(e).duration
            rows.append({"restitution": e, "dt_fraction": frac, "steps_per_contact": tau / dt,
                         "measured": e_meas, "relative_error": e_meas / e - 1})
    return pd.DataFrame(rows)


# ------------------------------------------- the threading layer and wait policy
SETUP_CHILD = r"""
import json, sys, time
import numpy as np
import numba
import dem
from dem import simulation as S
from dem.bench.engine import tiled
S.ADAPT_TO_LOAD = False                  # the raw thread count: no fallback
f = np.load(sys.argv[1])
base = dem.Simulation.from_state(dem.Scene.preset(str(f["preset"])), f["pos"], f["vel"],
                                 f["spins"], f["diam"], threads=1)
out = []
for copies, steps in json.loads(sys.argv[2]):
    for threads in (1, 2, 1, 2):
        numba.set_num_threads(threads)
        sim = tiled(base, copies, threads)
        sim.step(1)
        t = time.perf_counter()
        sim.step(steps)
        sec = time.perf_counter() - t
        out.append({"copies": copies, "threads": threads, "steps": steps, "seconds": sec,
                    "particle_steps_per_s": steps * sim.scene.n_particles / sec})
print(json.dumps({"layer": numba.threading_layer(), "runs": out}))
"""
"""One child of :func:`threading_setups`: 1 and 2 forced OS threads on tiled copies
of a stored bed, twice each, interleaved; prints the layer numba chose."""

THREADING_SETUPS = {"omp (default wait policy)": {"NUMBA_THREADING_LAYER": "omp"},
                    "omp, OMP_WAIT_POLICY=passive": {"NUMBA_THREADING_LAYER": "omp",
                                                     "OMP_WAIT_POLICY": "passive"},
                    "workqueue": {"NUMBA_THREADING_LAYER": "workqueue"}}
"""The threading set-ups :func:`threading_setups` compares (environment of each child)."""


def threading_setups(base: Simulation, preset: str, sizes, rounds: int = 2,
                     busy_processes: int | None = None, setups=None) -> dict:
    """Two forced threads against one under load, per numba threading layer and
    OpenMP wait policy (issue 28, item 5): each set-up (:data:`THREADING_SETUPS`)
    runs in a fresh interpreter (the layer and the wait policy are fixed when
    the threads start), the set-ups in turn, the order reversed every other
    round, with ``busy_processes`` busy loops (default one per core; 0: none).

    Parameters
    ----------
    base : dem.Simulation
        A settled bed of ``preset`` (its state is what every child starts from).
    preset : str
    sizes : sequence of (copies, steps)
    rounds : int
    busy_processes : int, optional
    setups : dict, optional
        Name -> environment (default :data:`THREADING_SETUPS`).

    Returns
    -------
    dict
        ``runs`` (one row per timed run), ``ratios`` (per set-up and bed size:
        median 2-thread / median 1-thread throughput), ``busy_processes``,
        ``load_average`` (start, end).
    """
    _check_sim(base, "base")
    Scene.preset(preset)
    sizes = [(check_int("copies", c), check_int("steps", s)) for c, s in sizes]
    rounds = check_int("rounds", rounds)
    setups = dict(THREADING_SETUPS if setups is None else setups)
    cores = len(os.sched_getaffinity(0))
    n_busy = cores if busy_processes is None else check_int("busy_processes", busy_processes, 0)
    rows: list[dict] = []
    la0 = load_average()
    with tempfile.TemporaryDirectory() as tmp:
        state = os.path.join(tmp, "bed.npz")
        np.savez(state, preset=preset, pos=base.positions, vel=base.velocities,
                 spins=base.spins, diam=2 * base.radii)
        procs = [subprocess.Popen([sys.executable, "-c", BUSY_CODE.format(limit=3600)])
                 for _ in range(n_busy)]
        try:
            time.sleep(2.0 if procs else 0.0)
            names = list(setups)
            for rep in range(rounds):
                for name in (names[::-1] if rep % 2 else names):
                    env = {k: v for k, v in os.environ.items()
                           if k not in ("NUMBA_THREADING_LAYER", "OMP_WAIT_POLICY")}
                    env.update(setups[name])
                    r = subprocess.run([sys.executable, "-c", SETUP_CHILD, state,
                                        json.dumps(sizes)], env=env, capture_output=True,
                                       text=True)
                    if r.returncode != 0:
                        rows.append({"setup": name, "round": rep, "error": r.stderr[-500:]})
                        continue
                    got = json.loads(r.stdout.strip().splitlines()[-1])
                    for row in got["runs"]:
                        rows.append({"setup": name, "layer": got["layer"], "round": rep,
                                     "n_particles": row["copies"] * base.scene.n_particles,
                                     **row, "load_average": load_average()})
        finally:
            for pr in procs:
                pr.kill()
                pr.wait()
    df = pd.DataFrame([r for r in rows if "error" not in r])
    ratios: dict = {}
    if len(df):
        for (name, n), g in df.groupby(["setup", "n_particles"], sort=False):
            med = g.groupby("threads").particle_steps_per_s.median()
            ratios.setdefault(name, {})[str(n)] = {
                "1_thread": float(med.get(1, np.nan)), "2_threads": float(med.get(2, np.nan)),
                "2_threads_vs_1_thread": float(med.get(2, np.nan) / med.get(1, np.nan))}
    return {"busy_processes": n_busy, "busy_niceness": os.nice(0), "preset": preset,
            "rounds": rounds,
            "load_average": [la0, load_average()], "runs": rows, "ratios": ratios}


__all__ += ["threading_setups", "THREADING_SETUPS", "SETUP_CHILD"]
