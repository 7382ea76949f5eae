"""DEM benchmark (issues 8 and 28): throughput of one run on 1 and 2 threads
beside LAMMPS on 1 and 2 MPI ranks in both of its granular contact styles
(``pair_style granular``, the thesis's law, and the faster
``gran/hooke/history``, with the mass-scaled dashpot from the mean mass:
:func:`dem.lammps.contact_commands`), timed interleaved in the same run;
ratios name the faster style first (``dem_1_thread_vs_lammps_best_1_rank``).
Beds:

* Table 2.3 (N = 1000, side walls, friction; the thesis needed 8.1 CPU h for
  60 cycles on a 50 MHz Sparc 20),
* Table 3.1 (N = 2000, W/d = 100, h0/d = 20) and a 20000-disc bed (ten
  Table 3.1 beds side by side),
* scaling with N = 1e3 ... 1e5 (tiled settled Table 2.3 beds, same steps),
* memory per particle, compile time (cold, in a fresh interpreter with an
  empty ``NUMBA_CACHE_DIR``, and the load from that cache; ``--quick``: the
  cached load only),
* the loaded case (``loaded`` in the JSON; ``--loaded-only`` adds it to a
  stored JSON, ``--no-loaded`` skips it): one busy process per core while dem
  runs on 1 thread, on 2 as the default runs them (fewer OS threads when
  cores are busy: ``dem.simulation.os_threads``) and on 2 forced OS threads,
* the frictionless specialisation against the full kernel on the Table 6.1
  and 7.1 scenes (frictionless, periodic),
* sweep mode (two independent runs, one per core), and per bed the same bed
  run twice at once, one process per core (``dem_2_runs``): what this machine
  gives two cores of independent work, the ceiling of any thread speed-up,
* restitution error against the time step,
* each bed also with its rows sorted in space first (``dem_sorted``:
  ``Simulation.sort()``, what ``sort_every`` does; LAMMPS sorts its atoms
  every 1000 steps by default).

Every dem run starts from the same settled state as its LAMMPS twin
(``dem.Simulation.from_state``); LAMMPS times are its own loop time.
Writes ``bench_dem.json``, ``bench_dem.csv`` (scaling), ``bench_dem_beds.csv``
(the per-bed medians and ratios) and ``bench_dem.png``
into ``figures/`` (the committed reference; ``bench_dem_quick.*`` with
``--quick``; ``--out FOLDER`` elsewhere: ``make figures`` runs ``--quick --out
figures/out``, git-ignored).
Run: ``make bench-dem`` (full, ~15 min) or ``python figures/bench_dem.py --quick``.
Throughput needs an otherwise idle machine: the numbers are only as good as that
(every timed row records the 1-minute load average).
"""
from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time

import matplotlib.pyplot as plt
import numba
import numpy as np
import pandas as pd

import dem
import dem.simulation as dem_simulation
from dem import lammps as dem_lammps
from dem._engine.state import Friction
from _common import head_on_pair, output_dir, save, set_output_dir

THESIS_CPU_HOURS = 8.1
MAX_THREADS = numba.config.NUMBA_NUM_THREADS


COMPILE_CODE = (
    "import time; t=time.perf_counter(); c=time.process_time(); import dem; "
    "s=dem.Simulation(dem.Scene(n_particles=20, width=0.01, settle_time=0.001), threads=2); "
    "s.run(0.05, progress=False); s2=dem.Simulation(dem.Scene.preset('table_4_1', "
    "n_particles=20, width=0.01, settle_time=0.001), threads=2); s2.run(0.05, progress=False); "
    "print(time.perf_counter()-t, time.process_time()-c)")


def _compile_run(env=None) -> tuple[float, float]:
    r = subprocess.run([sys.executable, "-c", COMPILE_CODE], env=env, capture_output=True,
                       text=True, check=True)
    wall, cpu = r.stdout.strip().splitlines()[-1].split()
    return float(wall), float(cpu)


def compile_time(cold: bool = True) -> dict:
    """Seconds to import dem and run a tiny frictional and a frictionless bed
    (two chunks: the serial and the parallel paths) in a fresh interpreter:
    with an empty ``NUMBA_CACHE_DIR`` (``cold_compile_s``; ``_cpu_s``: the
    process's CPU time, what a busy machine does not inflate) and again from
    the cache it filled (``cached_load_s``). ``cold=False`` (``--quick``)
    measures only the load from the cache this machine has (filled first if
    need be)."""
    la0 = load_average()
    out: dict = {}
    if cold:
        with tempfile.TemporaryDirectory() as cache:
            env = dict(os.environ, NUMBA_CACHE_DIR=cache)
            out["cold_compile_s"], out["cold_compile_cpu_s"] = _compile_run(env)
            out["cached_load_s"], out["cached_load_cpu_s"] = _compile_run(env)
    else:
        _compile_run()
        out = {"cold_compile_s": None, "note": "--quick: cold compile not measured (python "
                                               "figures/bench_dem.py --quick --compile does)"}
        out["cached_load_s"], out["cached_load_cpu_s"] = _compile_run()
    out["load_average"] = [la0, load_average()]
    return out


def settled(scene: dem.Scene) -> dem.Simulation:
    sim = dem.Simulation(scene, threads=1)
    sim.settle()
    return sim


def tiled(base: dem.Simulation, copies: int, threads: int) -> dem.Simulation:
    """A bed ``copies`` times as wide, made of side-by-side copies of a settled bed."""
    sc = base.scene.replace(n_particles=base.scene.n_particles * copies,
                            width=base.scene.width * copies)
    pos = np.tile(base.positions, (copies, 1))
    pos[:, 0] += np.repeat(np.arange(copies) * base.scene.width, base.scene.n_particles)
    return dem.Simulation.from_state(sc, pos, np.tile(base.velocities, (copies, 1)),
                                     np.tile(base.spins, copies), np.tile(2 * base.radii, copies),
                                     threads=threads)


def timed_steps(sim: dem.Simulation, steps: int) -> float:
    """Seconds for ``steps`` vibrated steps (after one warm-up step)."""
    sim.step(1)
    t = time.perf_counter()
    sim.step(steps)
    return time.perf_counter() - t


# ----------------------------------------------------------------- LAMMPS
def lammps_input(sim: dem.Simulation, steps: int, folder: str, style: str = "granular") -> None:
    """A walled bed as a LAMMPS input, floor and side walls wiggling in y, in
    one of the two contact styles of :func:`dem.lammps.contact_commands`:
    ``granular`` (hooke + velocity damping + linear_history tangential
    spring: the thesis's law) or ``hooke/history`` (``gran/hooke/history``,
    the mass-scaled dashpot from the mean mass: the faster style)."""
    sc = sim.scene
    n = sc.n_particles
    top = float(sim.positions[:, 1].max()) + 0.5
    # this LAMMPS (29 Sep 2021) turns a data-file density into 4/3 pi r^3 rho even in
    # 2D, i.e. sphere mass as in the thesis (checked: total mass matches dem's)
    lines = ["LAMMPS data: dem bed", "", f"{n} atoms", "1 atom types", "",
             f"0 {sc.width} xlo xhi", f"-0.005 {top} ylo yhi", "-0.0005 0.0005 zlo zhi", "",
             "Atoms # sphere", ""]
    pos, vel, om, rad = sim.positions, sim.velocities, sim.spins, sim.radii
    for i in range(n):
        lines.append(f"{i + 1} 1 {2 * rad[i]:.17g} {sc.density:.17g} {pos[i, 0]:.17g} "
                     f"{pos[i, 1]:.17g} 0.0")
    lines += ["", "Velocities", ""]
    for i in range(n):
        lines.append(f"{i + 1} {vel[i, 0]:.17g} {vel[i, 1]:.17g} 0 0 0 {om[i]:.17g}")
    with open(os.path.join(folder, "bed.data"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    period = 1.0 / sc.frequency
    amp = sc.amplitude
    pair_lines, pw = dem_lammps.contact_commands(sc, style, sim.masses)
    pair = "\n".join(pair_lines)
    inp = f"""# dem bed, written by figures/bench_dem.py ({style})
dimension 2
units si
atom_style sphere
boundary f f p
processors * 1 1
comm_modify vel yes
read_data bed.data
neighbor {sim.model.skin:.6g} bin
neigh_modify delay 0 every 1 check yes
{pair}
fix grav all gravity 9.81 vector 0 -1 0
fix integ all nve/sphere
fix floor all wall/gran {pw} yplane 0.0 NULL wiggle y {amp:.10g} {period:.10g}
fix sides all wall/gran {pw} xplane 0.0 {sc.width:.10g} wiggle y {amp:.10g} {period:.10g}
fix twod all enforce2d
timestep {sim.dt:.10g}
thermo {max(steps // 4, 1)}
run {steps}
"""
    with open(os.path.join(folder, "in.bed"), "w") as fh:
        fh.write(inp)


def run_lammps(sim: dem.Simulation, steps: int, ranks: int, style: str = "granular") -> dict:
    lmp = shutil.which("lmp")
    if lmp is None:
        return {"available": False}
    with tempfile.TemporaryDirectory() as folder:
        lammps_input(sim, steps, folder, style)
        cmd = [lmp, "-in", "in.bed", "-log", "none", "-nocite"]
        if ranks > 1:
            cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(ranks)] + cmd
        t = time.perf_counter()
        r = subprocess.run(cmd, cwd=folder, capture_output=True, text=True,
                           env=dict(os.environ, OMP_NUM_THREADS="1"))
        wall = time.perf_counter() - t
    m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms",
                  r.stdout)
    if r.returncode != 0 or m is None:
        return {"available": True, "error": (r.stdout + r.stderr)[-2000:]}
    loop = float(m.group(1))
    return {"available": True, "ranks": ranks, "steps": steps, "loop_seconds": loop,
            "wall_seconds": wall, "particle_steps_per_s": steps * sim.scene.n_particles / loop}


# ----------------------------------------------------------------- beds
_BARRIER = None


def _init_copy_worker(barrier) -> None:
    global _BARRIER
    _BARRIER = barrier
    numba.set_num_threads(1)


def _timed_copy(scene, pos, vel, spins, diameters, steps: int) -> float:
    """One run of the two-runs ceiling: build, warm up, wait for the other
    process, then time ``steps`` steps on one thread."""
    sim = dem.Simulation.from_state(scene, pos, vel, spins, diameters, threads=1)
    sim.step(1)
    _BARRIER.wait()
    t = time.perf_counter()
    sim.step(steps)
    return time.perf_counter() - t


LAMMPS_STYLES = {"granular": "lammps_granular", "hooke/history": "lammps_hooke_history"}


def load_average() -> list[float]:
    return [round(x, 2) for x in os.getloadavg()]


def _lammps_rows(label: str, twin: dem.Simulation, steps: int, rep: int, ranks_list) -> list:
    """LAMMPS in both contact styles, same state and steps, the style order
    alternating with the repeat (interleaved with dem by the caller)."""
    rows = []
    styles = list(LAMMPS_STYLES)
    for ranks in ranks_list:
        for style in (styles if rep % 2 == 0 else styles[::-1]):
            lm = run_lammps(twin, steps, ranks, style)
            if lm.get("particle_steps_per_s"):
                rows.append({"bed": label, "code": LAMMPS_STYLES[style], "threads": ranks,
                             "repeat": rep, "n_particles": twin.scene.n_particles,
                             "steps": steps, "seconds": lm["loop_seconds"],
                             "particle_steps_per_s": lm["particle_steps_per_s"],
                             "load_average": load_average()})
    return rows


def bed_throughput(label: str, base: dem.Simulation, copies: int, steps: int,
                   repeats: int = 3) -> list[dict]:
    """dem at 1..MAX_THREADS threads, two independent one-thread runs of the
    same bed at once (``dem_2_runs``: the machine's own ceiling for two cores,
    whatever the code), and LAMMPS at 1 and 2 ranks in both contact styles
    (``lammps_granular``, ``lammps_hooke_history``); same state, same steps;
    ``repeats`` interleaved rounds (the chart and ratios use the median).
    dem runs as a user's simulation does (``ADAPT_TO_LOAD`` on): on an idle
    machine ``threads`` OS threads, on a busy one fewer; each row records
    the OS threads :func:`dem.simulation.os_threads` chose just before it
    (``os_threads``) and the load average, so a 2-thread row measured on a
    busy machine says so (:func:`loaded_throughput` measures the load case
    on purpose)."""
    import concurrent.futures as cf
    import multiprocessing as mp
    rows = []
    twin = tiled(base, copies, 1)
    state = (twin.scene, twin.positions, twin.velocities, twin.spins, 2 * twin.radii, steps)
    ctx = mp.get_context("spawn")
    barrier = ctx.Barrier(2)
    with cf.ProcessPoolExecutor(2, mp_context=ctx, initializer=_init_copy_worker,
                                initargs=(barrier,)) as pool:
        for rep in range(repeats):
            for threads in range(1, MAX_THREADS + 1):
                numba.set_num_threads(threads)
                for code in ("dem", "dem_sorted"):
                    sim = tiled(base, copies, threads)
                    if code == "dem_sorted":       # rows in spatial order (sort_every)
                        sim.sort()
                    os_t = dem_simulation.os_threads(threads)
                    sec = timed_steps(sim, steps)
                    rows.append({"bed": label, "code": code, "threads": threads,
                                 "os_threads": os_t, "repeat": rep,
                                 "n_particles": sim.scene.n_particles,
                                 "steps": steps, "seconds": sec,
                                 "particle_steps_per_s": steps * sim.scene.n_particles / sec,
                                 "load_average": load_average()})
            numba.set_num_threads(MAX_THREADS)
            secs = [f.result() for f in [pool.submit(_timed_copy, *state) for _ in range(2)]]
            rows.append({"bed": label, "code": "dem_2_runs", "threads": 2, "repeat": rep,
                         "n_particles": twin.scene.n_particles, "steps": steps,
                         "seconds": max(secs),
                         "particle_steps_per_s": 2 * steps * twin.scene.n_particles / max(secs),
                         "load_average": load_average()})
            rows += _lammps_rows(label, twin, steps, rep, (1, 2))
    return rows


BUSY = "import time\nt = time.time() + {limit}\nwhile time.time() < t: pass\n"


def loaded_throughput(beds, repeats: int) -> dict:
    """No collapse under load (issue 28, item 5): one busy process per core
    (``python -c 'while True'``-like loops, bounded by a timeout, niceness 0)
    while dem runs the same bed on 1 thread, with the default
    ``threads=None`` (one chunk below 1500 discs), on 2 threads as a
    simulation runs them (``ADAPT_TO_LOAD``: fewer OS threads when cores are
    busy) and on 2 forced OS threads (the engine before issue 28);
    interleaved rounds, wall time (what waiting costs).
    ``beds`` are ``(label, settled base, copies, steps)``."""
    cores = len(os.sched_getaffinity(0))
    limit = 600
    procs = [subprocess.Popen([sys.executable, "-c", BUSY.format(limit=limit)])
             for _ in range(cores)]
    rows = []
    adapt = dem_simulation.ADAPT_TO_LOAD
    t_start = time.perf_counter()
    try:
        time.sleep(2.0)                      # let the loops take their cores
        la_start = load_average()
        for rep in range(repeats):
            for label, base, copies, steps in beds:
                order = [("1 thread", 1, True), ("default (threads=None)", None, True),
                         ("2 threads (default fallback)", 2, True),
                         ("2 threads forced", 2, False)]
                if rep % 2:
                    order = order[::-1]
                for case, threads, adaptive in order:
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
                    print(f"loaded {label.split(chr(10))[0]} {case}: "
                          f"{rows[-1]['particle_steps_per_s'] / 1e6:.2f}e6", flush=True)
    finally:
        for pr in procs:
            pr.kill()
            pr.wait()
    df = pd.DataFrame(rows)
    out = {"busy_processes": cores, "busy_niceness": 0, "load_average_at_start": la_start,
           "load_average_at_end": load_average(),
           "seconds": time.perf_counter() - t_start, "runs": rows}
    for label, g in df.groupby("bed", sort=False):
        med = g.groupby("case").particle_steps_per_s.median()
        key = label.split("\n")[0].replace(" ", "_").replace(".", "_")
        out[f"ratios_{key}"] = {
            "median_particle_steps_per_s": {k: float(v) for k, v in med.items()},
            "default_threads_None_vs_1_thread": float(med["default (threads=None)"]
                                                      / med["1 thread"]),
            "default_2_threads_vs_1_thread": float(med["2 threads (default fallback)"]
                                                    / med["1 thread"]),
            "forced_2_threads_vs_1_thread": float(med["2 threads forced"] / med["1 thread"]),
            "worst_default_2_threads_vs_median_1_thread": float(
                g[g.case == "2 threads (default fallback)"].particle_steps_per_s.min()
                / med["1 thread"]),
            "target": ">= 0.9"}
    return out


def table_2_3_full(cycles: float, base: dem.Simulation) -> dict:
    """The thesis's whole run (60 cycles) on every thread, with probes."""
    sim = tiled(base, 1, MAX_THREADS)
    res = sim.run(cycles, progress=False)
    return {"cycles": cycles, "threads": MAX_THREADS, "steps": res.steps,
            "seconds": res.seconds, "particle_steps_per_s": res.particle_steps_per_second,
            "full_60_cycle_seconds": res.seconds * 60 / cycles,
            "speedup_vs_thesis": THESIS_CPU_HOURS * 3600 / (res.seconds * 60 / cycles),
            "dt": sim.dt, "large_overlaps": res.large_overlaps, "max_overlap": res.max_overlap,
            "rebuilds": res.rebuilds}


def _one_table_2_3_run(seed: int, cycles: float) -> tuple[int, float]:
    numba.set_num_threads(1)
    sim = settled(dem.Scene.preset("table_2_3", seed=seed))
    res = sim.run(cycles, progress=False)
    return res.steps * sim.scene.n_particles, res.seconds


def sweep_throughput(cycles: float, runs: int = 2) -> dict:
    """Sweep mode: ``runs`` independent Table 2.3 runs at once, one process
    (one thread) per core, as dem.run_sweep does."""
    import concurrent.futures as cf
    import multiprocessing as mp
    with cf.ProcessPoolExecutor(runs, mp_context=mp.get_context("spawn")) as pool:
        out = list(pool.map(_one_table_2_3_run, range(runs), [cycles] * runs))
    psteps = sum(o[0] for o in out)
    slowest = max(o[1] for o in out)
    return {"runs": runs, "cycles_each": cycles, "particle_steps": psteps,
            "slowest_run_seconds": slowest, "aggregate_particle_steps_per_s": psteps / slowest}


# ----------------------------------------------------------------- scaling
def state_bytes(sim: dem.Simulation) -> int:
    bundles = [sim.particles, sim.neighbours, sim.forces] + ([sim.friction] if sim.friction else [])
    return int(sum(a.nbytes for b in bundles for a in b if isinstance(a, np.ndarray)))


def scaling(base: dem.Simulation, sizes, steps: int) -> pd.DataFrame:
    """Same number of steps from the same settled state for every N and
    thread count: the copies move alike, so the work per particle is the
    same and only the cost of size shows."""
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


def frictionless_gain(preset: str, steps: int) -> dict:
    """The specialisation without spins/torques (friction=None) against the
    full kernel running the same frictionless scene (mu = 0: same physics)."""
    sc = dem.Scene.preset(preset, settle_time=0.1)
    base = settled(sc)
    out = {"preset": preset, "n_particles": sc.n_particles, "steps": steps}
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


def restitution_vs_dt() -> pd.DataFrame:
    rows = []
    for e in (0.3, 0.8, 0.95):
        for frac in (0.15, 0.1, 0.07, 0.05, 0.03, 0.02, 0.01):
            e_meas, dt, _ = head_on_pair(e, dt_fraction=frac)
            tau = dem.contact_parameters(e).duration
            rows.append({"restitution": e, "dt_fraction": frac, "steps_per_contact": tau / dt,
                         "measured": e_meas, "relative_error": e_meas / e - 1})
    return pd.DataFrame(rows)


# ----------------------------------------------------------------- chart
def plot(results: dict, stem: str) -> None:
    """The chart, from the results dict alone (``--plot-only`` redraws the stored JSON)."""
    beds = pd.DataFrame(results["beds"])
    fig, ax = plt.subplots(2, 2, figsize=(11, 7.5))
    missing = [k for k in ("scaling", "restitution_vs_dt", "frictionless") if k not in results]
    if missing:        # a --parts run: the panels it did not measure say so
        for k, a in (("scaling", ax[0, 1]), ("restitution_vs_dt", ax[1, 1])):
            if k in missing:
                a.text(0.5, 0.5, f"{k}: not measured in this run (--parts)", ha="center",
                       va="center", fontsize=8, transform=a.transAxes)
        results = {**{"scaling": [], "restitution_vs_dt": [], "frictionless": []}, **results}
    sc_df = pd.DataFrame(results["scaling"],
                         columns=None if results["scaling"] else ["code", "threads",
                                                                  "n_particles",
                                                                  "ns_per_particle_step",
                                                                  "state_bytes_per_particle"])
    rest = pd.DataFrame(results["restitution_vs_dt"],
                        columns=None if results["restitution_vs_dt"] else
                        ["restitution", "steps_per_contact", "relative_error"])
    a = ax[0, 0]
    labels = list(dict.fromkeys(beds.bed))
    series = [("dem", t, f"dem, {t} thread{'s' if t > 1 else ''}") for t in
              sorted(beds[beds.code == "dem"].threads.unique())]
    series += [("dem_sorted", t, f"dem sorted, {t} thread{'s' if t > 1 else ''}") for t in
               sorted(beds[beds.code == "dem_sorted"].threads.unique())]
    for code, name in (("lammps_hooke_history", "gran/hooke/history"),
                       ("lammps_granular", "granular"), ("lammps", "granular")):
        series += [(code, r, f"LAMMPS {name}, {r} rank{'s' if r > 1 else ''}") for r in
                   sorted(beds[beds.code == code].threads.unique())]
    width = 0.8 / max(1, len(series))
    for k, (code, t, lab) in enumerate(series):
        vals = [beds[(beds.bed == b) & (beds.code == code) & (beds.threads == t)]
                .particle_steps_per_s.median() / 1e6 for b in labels]
        a.bar(np.arange(len(labels)) + (k - (len(series) - 1) / 2) * width, vals, width,
              label=lab, color={"dem": "C0", "dem_sorted": "C2",
                                "lammps_hooke_history": "C3"}.get(code, "C1"),
              alpha=0.5 + 0.5 * (t / 2))
    a.set_xticks(np.arange(len(labels)), labels, fontsize=7)
    a.set_ylabel("million particle-steps / s (median of repeats)")
    a.set_title("One run: dem threads vs LAMMPS MPI ranks (same state, same steps)", fontsize=8)
    a.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    b = ax[0, 1]
    for (code, t), g in sc_df.groupby(["code", "threads"]):
        b.plot(g.n_particles, g.ns_per_particle_step, "o-" if code == "dem" else "s--",
               color={"dem": "C0", "lammps_hooke_history": "C3"}.get(code, "C1"),
               alpha=0.5 + 0.5 * (t / 2), label=f"{code} {t}")
    lim = results.get("machine_limit", {}).get("ns_per_particle_step_one_core")
    if lim:
        b.axhspan(lim[0], lim[1], color="k", alpha=0.1, label="machine limit, 1 core")
    b.set_xscale("log")
    if len(sc_df):
        b.set_ylim(0, sc_df.ns_per_particle_step.max() * 1.2)
    b.set_xlabel("N (tiled settled Table 2.3 beds)")
    b.set_ylabel("ns per particle-step")
    mem = sc_df[(sc_df.code == "dem") & (sc_df.threads == 1)].state_bytes_per_particle
    kept = results.get("kept_from_previous_run", {}).get("keys", [])
    old = " [previous run, older engine]" if "scaling" in kept else ""
    b.set_title(f"Cost vs N and threads/ranks; state {mem.min():.0f}-{mem.max():.0f} "
                f"B/particle{old}", fontsize=8)
    b.legend(fontsize=7, title="code, threads/ranks", title_fontsize=7)
    c = ax[1, 0]
    dem_b = beds[beds.code == "dem"]
    for bed, g in dem_b.groupby("bed", sort=False):
        med = g.groupby("threads").particle_steps_per_s.median()
        c.plot(med.index, med / med.loc[1], "o-", label=bed.replace("\n", ", "))
    two = beds[beds.code == "dem_2_runs"]
    for k, (bed, g) in enumerate(two.groupby("bed", sort=False)):
        one = dem_b[(dem_b.bed == bed) & (dem_b.threads == 1)].particle_steps_per_s.median()
        c.plot([2], [g.particle_steps_per_s.median() / one], "x", ms=8, color=f"C{k}",
               label="two independent 1-thread runs" if k == 0 else None)
    loaded = results.get("loaded") or {}
    for k, bed in enumerate(dict.fromkeys(dem_b.bed)):
        r = loaded.get("ratios_" + bed.split("\n")[0].replace(" ", "_").replace(".", "_"))
        if r:
            c.plot([2], [r["default_2_threads_vs_1_thread"]], "s", color=f"C{k}", mfc="none",
                   label="loaded: default (fallback) / 1 thread" if k == 0 else None)
            c.plot([2], [r["forced_2_threads_vs_1_thread"]], "v", color=f"C{k}", mfc="none",
                   label="loaded: 2 forced threads / 1 thread" if k == 0 else None)
    if loaded:
        c.axhline(0.9, color="C7", ls="-.", lw=0.8, label="loaded target (0.9x)")
    c.plot([1, MAX_THREADS], [1, MAX_THREADS], "k:", lw=0.8, label="ideal")
    c.axhline(1.7, color="C3", ls="--", lw=0.8, label="issue 8 target at 2 threads (1.7x)")
    c.set_xlabel("threads")
    c.set_ylabel("speed-up over 1 thread")
    fg = results["frictionless"]
    c.set_title(("[loaded machine: the 2-thread rows ran on 1 OS thread]\n" if any(
                    r.get("os_threads") == 1 and r.get("threads") == 2
                    for r in results["beds"]) else "")
                + "Thread speed-up of one run; frictionless specialisation"
                + (" [previous run]" if "frictionless" in kept else "") + ": "
                + ", ".join(f"{f['preset']} {f['speedup_frictionless']:.2f}x" for f in fg),
                fontsize=8)
    c.legend(fontsize=7)
    d = ax[1, 1]
    for e, grp in rest.groupby("restitution"):
        d.loglog(grp.steps_per_contact, grp.relative_error.abs().clip(lower=1e-7), "o-",
                 label=f"e = {e}")
    d.axvline(dem.contact_parameters(0.8).duration / dem.time_step(5289.0, 5289.0), color="k",
              ls=":", lw=0.8)
    d.set_xlabel("steps per contact (default about 14, dotted)")
    d.set_ylabel("|measured e / requested e - 1|")
    d.set_title("Head-on pair: restitution error vs time step (second order)"
                + (" [previous run]" if "restitution_vs_dt" in kept else ""), fontsize=8)
    d.legend(fontsize=7)
    fig.tight_layout()
    save(fig, f"{stem}.png")


# The review's limit of this machine, one core, cycle-weighted over the thesis's
# beds (instructions, not bandwidth): shared/reviews/engine-performance-r3.md, section 1.
MACHINE_LIMIT = {"ns_per_particle_step_one_core": [6.0, 9.0],
                 "particle_steps_per_s_one_core": [1.1e8, 1.7e8],
                 "source": "shared/reviews/engine-performance-r3.md, section 1 (estimate)"}


def bed_ratios(g: pd.DataFrame) -> dict:
    """Medians and ratios of one bed; against LAMMPS the faster style first."""
    med = g.groupby(["code", "threads"]).particle_steps_per_s.median()
    r: dict = {}
    d1, d2 = med.get(("dem", 1)), med.get(("dem", 2))
    s1, s2 = med.get(("dem_sorted", 1)), med.get(("dem_sorted", 2))
    for ranks, mine, sorted_ in ((1, d1, s1), (2, d2, s2)):
        styles = {code: med.get((code, ranks)) for code in LAMMPS_STYLES.values()}
        styles = {k: v for k, v in styles.items() if v is not None}
        if not styles or mine is None:
            continue
        best = max(styles, key=lambda k: styles[k])
        t = f"{ranks}_thread{'s' if ranks > 1 else ''}"
        rk = f"{ranks}_rank{'s' if ranks > 1 else ''}"
        r[f"lammps_best_style_{rk}"] = best.replace("lammps_", "")
        r[f"dem_{t}_vs_lammps_best_{rk}"] = float(mine / styles[best])
        for code, v in styles.items():
            r[f"dem_{t}_vs_{code}_{rk}"] = float(mine / v)
        if sorted_ is not None:
            r[f"dem_sorted_{t}_vs_lammps_best_{rk}"] = float(sorted_ / styles[best])
        if len(styles) == 2:
            r[f"lammps_hooke_history_vs_granular_{rk}"] = float(
                styles["lammps_hooke_history"] / styles["lammps_granular"])
    if d1 is not None:
        r["dem_1_thread_ns_per_particle_step"] = float(1e9 / d1)
    two = med.get(("dem_2_runs", 2))
    if d2 is not None and d1 is not None:
        r["thread_speedup_2"] = float(d2 / d1)
    if two is not None and d1 is not None:
        r["two_runs_speedup"] = float(two / d1)
        if d2 is not None:
            r["thread_speedup_of_two_runs_ceiling"] = float(d2 / two)
    if s1 is not None and s2 is not None and d1 is not None and d2 is not None:
        r["sorted_thread_speedup_2"] = float(s2 / s1)
        r["sorted_vs_unsorted_1"] = float(s1 / d1)
        r["sorted_vs_unsorted_2"] = float(s2 / d2)
    r["median_particle_steps_per_s"] = {f"{c}_{t}": float(v) for (c, t), v in med.items()}
    la = [x["load_average"][0] for x in g.to_dict(orient="records") if x.get("load_average")]
    if la:
        r["load_average_1min_range"] = [min(la), max(la)]
    return r


def loaded_case(quick: bool, bases=None) -> dict:
    """:func:`loaded_throughput` on the Table 2.3 and 3.1 beds."""
    if bases is None:
        bases = (settled(dem.Scene.preset("table_2_3")), settled(dem.Scene.preset("table_3_1")))
    b23, b31 = bases
    return loaded_throughput([("Table 2.3\nN = 1000", b23, 1, 2000 if quick else 8000),
                              ("Table 3.1\nN = 2000", b31, 1, 1000 if quick else 4000)],
                             2 if quick else 3)


PARTS = ("compile", "beds", "loaded", "full_run", "sweep", "scaling", "frictionless",
         "restitution")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="short runs (used by make figures)")
    ap.add_argument("--plot-only", action="store_true", help="redraw the chart from the JSON")
    ap.add_argument("--no-loaded", action="store_true",
                    help="skip the loaded case (one busy process per core)")
    ap.add_argument("--loaded-only", action="store_true",
                    help="measure only the loaded case and add it to the stored JSON")
    ap.add_argument("--parts", default=",".join(PARTS),
                    help="comma-separated sections to measure (default all: "
                         + ",".join(PARTS) + ")")
    ap.add_argument("--compile", action="store_true",
                    help="with --quick: measure the cold compile too (minutes when busy)")
    ap.add_argument("--out", metavar="FOLDER",
                    help="write (with --plot-only: read) the outputs there instead of "
                         "figures/, the committed reference (make figures: figures/out/)")
    args = ap.parse_args()
    set_output_dir(args.out)
    out = output_dir()
    q = args.quick
    stem = "bench_dem_quick" if q else "bench_dem"
    if args.plot_only:
        plot(json.loads((out / f"{stem}.json").read_text()), stem)
        return
    results = {"machine": {"cpus": os.cpu_count(), "numba_threads": MAX_THREADS,
                           "threading_layer": None, "load_average_at_start": load_average()},
               "quick": q, "machine_limit": MACHINE_LIMIT}
    if args.loaded_only:                       # add the loaded case to the stored JSON
        results = json.loads((out / f"{stem}.json").read_text())
        results["loaded"] = loaded_case(q)
        (out / f"{stem}.json").write_text(json.dumps(results, indent=2, default=float))
        print(json.dumps({k: v for k, v in results["loaded"].items() if k != "runs"}, indent=1))
        plot(results, stem)
        return
    parts = [x.strip() for x in args.parts.split(",") if x.strip()]
    unknown = sorted(set(parts) - set(PARTS))
    if unknown:
        raise SystemExit(f"--parts: unknown section(s) {unknown}; choose from {list(PARTS)}")
    if args.no_loaded and "loaded" in parts:
        parts.remove("loaded")
    results["parts"] = parts
    if "compile" in parts:
        # the cold compile takes minutes on a busy machine: --quick measures the cached load
        results["compile"] = compile_time(cold=not q or args.compile)
    base23 = settled(dem.Scene.preset("table_2_3"))
    base31 = settled(dem.Scene.preset("table_3_1"))
    reps = 2 if q else 3
    beds = pd.DataFrame()
    if "beds" in parts:
        beds = pd.DataFrame(
            bed_throughput("Table 2.3\nN = 1000", base23, 1, 2000 if q else 20000, reps)
            + bed_throughput("Table 3.1\nN = 2000", base31, 1, 1000 if q else 10000, reps)
            + bed_throughput("10 x Table 3.1\nN = 20000", base31, 10, 200 if q else 2000, reps))
        results["beds"] = beds.to_dict(orient="records")
        medians = []
        for bed, g in beds.groupby("bed", sort=False):
            key = bed.split("\n")[0].replace(" ", "_").replace(".", "_")
            results[f"ratios_{key}"] = bed_ratios(g)
            for name, v in results[f"ratios_{key}"].items():
                if isinstance(v, (int, float)):
                    medians.append({"bed": key, "quantity": name, "value": v})
                elif name == "median_particle_steps_per_s":
                    medians += [{"bed": key, "quantity": f"particle_steps_per_s_{c}",
                                 "value": x} for c, x in v.items()]
        # the per-bed ratios (against the faster LAMMPS style first) as a table
        pd.DataFrame(medians).to_csv(out / f"{stem}_beds.csv", index=False)
    results["machine"]["threading_layer"] = numba.threading_layer()
    if "loaded" in parts:
        results["loaded"] = loaded_case(q, (base23, base31))
    if "full_run" in parts:
        results["table_2_3_run"] = table_2_3_full(2.0 if q else 60.0, base23)
    if "sweep" in parts:
        results["sweep_2_runs"] = sweep_throughput(2.0 if q else 20.0)
    sc_df = pd.DataFrame()
    if "scaling" in parts:
        sc_df = scaling(base23, (1000, 10000, 100000), 200 if q else 2000)
        results["scaling"] = sc_df.to_dict(orient="records")
    if "frictionless" in parts:
        results["frictionless"] = [frictionless_gain(p, 500 if q else 5000)
                                   for p in ("table_6_1", "table_7_1")]
    if "restitution" in parts:
        results["restitution_vs_dt"] = restitution_vs_dt().to_dict(orient="records")
    results["machine"]["load_average_at_end"] = load_average()
    stored = out / f"{stem}.json"
    if set(parts) != set(PARTS) and stored.exists():
        # a --parts run keeps the stored sections it did not measure, and says so
        old = json.loads(stored.read_text())
        kept = [k for k in old if k not in results and not k.startswith("ratios_")
                and k not in ("kept_from_previous_run",)]
        if "beds" not in parts:
            kept += [k for k in old if k.startswith("ratios_")]
        for k in kept:
            results[k] = old[k]
        if kept:
            results["kept_from_previous_run"] = {
                "keys": kept, "note": "not measured by this --parts run: copied from the "
                "previous bench_dem.json (its own run, older engine)"}
    (out / f"{stem}.json").write_text(json.dumps(results, indent=2, default=float))
    if len(sc_df):
        sc_df.to_csv(out / f"{stem}.csv", index=False)
    print(json.dumps({k: v for k, v in results.items()
                      if k not in ("scaling", "restitution_vs_dt", "beds", "loaded")}, indent=1,
                     default=float))
    if "loaded" in results:
        print(json.dumps({k: v for k, v in results["loaded"].items() if k != "runs"}, indent=1))
    print(beds.to_string())
    print(sc_df.to_string())
    if "beds" in results:
        plot(results, stem)


if __name__ == "__main__":
    main()
