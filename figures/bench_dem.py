"""DEM benchmark (issue 8): throughput of one run on 1 and 2 threads beside
LAMMPS on 1 and 2 MPI ranks in the same run, on the thesis's beds:

* Table 2.3 (N = 1000, side walls, friction; the thesis needed 8.1 CPU h for
  60 cycles on a 50 MHz Sparc 20),
* Table 3.1 (N = 2000, W/d = 100, h0/d = 20) and a 20000-disc bed (ten
  Table 3.1 beds side by side),
* scaling with N = 1e3 ... 1e5 (tiled settled Table 2.3 beds, same steps),
* memory per particle, compile time (cold / from the cache),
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
Writes ``bench_dem.json``, ``bench_dem.csv`` (scaling) and ``bench_dem.png``
into ``figures/`` (the committed reference; ``bench_dem_quick.*`` with
``--quick``; ``--out FOLDER`` elsewhere: ``make figures`` runs ``--quick --out
figures/out``, git-ignored).
Run: ``make bench-dem`` (full, ~15 min) or ``python figures/bench_dem.py --quick``.
Throughput needs an otherwise idle machine: the numbers are only as good as that.
"""
from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import subprocess
import tempfile
import time

import matplotlib.pyplot as plt
import numba
import numpy as np
import pandas as pd

import dem
from dem._engine.state import Friction
from _common import head_on_pair, output_dir, save, set_output_dir
from _common import compile_time as shared_compile_time

THESIS_CPU_HOURS = 8.1
MAX_THREADS = numba.config.NUMBA_NUM_THREADS


def compile_time() -> dict:
    code = ("import time; t=time.perf_counter(); import dem; "
            "s=dem.Simulation(dem.Scene(n_particles=20, width=0.01, settle_time=0.001)); "
            "s.run(0.05); s2=dem.Simulation(dem.Scene.preset('table_4_1', n_particles=20, "
            "width=0.01, settle_time=0.001)); s2.run(0.05); print(time.perf_counter()-t)")
    return shared_compile_time(code)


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
def lammps_input(sim: dem.Simulation, steps: int, folder: str) -> None:
    """A walled bed as a LAMMPS input (GRANULAR: hooke + velocity damping +
    linear_history tangential spring; floor and side walls wiggling in y)."""
    sc = sim.scene
    c = sc.contacts()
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
    pp = (f"hooke {c['kn_pp']:.10g} {c['nu_pp']:.10g} tangential linear_history "
          f"{c['ks_pp']:.10g} 0.0 {sc.mu_pp} damping velocity")
    pw = (f"hooke {c['kn_pw']:.10g} {c['nu_pw']:.10g} tangential linear_history "
          f"{c['ks_pw']:.10g} 0.0 {sc.mu_pw} damping velocity")
    inp = f"""# dem bed, written by figures/bench_dem.py
dimension 2
units si
atom_style sphere
boundary f f p
processors * 1 1
comm_modify vel yes
read_data bed.data
neighbor {sim.model.skin:.6g} bin
neigh_modify delay 0 every 1 check yes
pair_style granular
pair_coeff * * {pp}
fix grav all gravity 9.81 vector 0 -1 0
fix integ all nve/sphere
fix floor all wall/gran granular {pw} yplane 0.0 NULL wiggle y {amp:.10g} {period:.10g}
fix sides all wall/gran granular {pw} xplane 0.0 {sc.width:.10g} wiggle y {amp:.10g} {period:.10g}
fix twod all enforce2d
timestep {sim.dt:.10g}
thermo {max(steps // 4, 1)}
run {steps}
"""
    with open(os.path.join(folder, "in.bed"), "w") as fh:
        fh.write(inp)


def run_lammps(sim: dem.Simulation, steps: int, ranks: int) -> dict:
    lmp = shutil.which("lmp")
    if lmp is None:
        return {"available": False}
    with tempfile.TemporaryDirectory() as folder:
        lammps_input(sim, steps, folder)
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


def bed_throughput(label: str, base: dem.Simulation, copies: int, steps: int,
                   repeats: int = 3) -> list[dict]:
    """dem at 1..MAX_THREADS threads, two independent one-thread runs of the
    same bed at once (``dem_2_runs``: the machine's own ceiling for two cores,
    whatever the code), and LAMMPS at 1 and 2 ranks; same state, same steps;
    ``repeats`` interleaved rounds (the chart and ratios use the median)."""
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
                    sec = timed_steps(sim, steps)
                    rows.append({"bed": label, "code": code, "threads": threads, "repeat": rep,
                                 "n_particles": sim.scene.n_particles, "steps": steps,
                                 "seconds": sec,
                                 "particle_steps_per_s": steps * sim.scene.n_particles / sec})
            numba.set_num_threads(MAX_THREADS)
            secs = [f.result() for f in [pool.submit(_timed_copy, *state) for _ in range(2)]]
            rows.append({"bed": label, "code": "dem_2_runs", "threads": 2, "repeat": rep,
                         "n_particles": twin.scene.n_particles, "steps": steps,
                         "seconds": max(secs),
                         "particle_steps_per_s": 2 * steps * twin.scene.n_particles / max(secs)})
            for ranks in (1, 2):
                lm = run_lammps(twin, steps, ranks)
                if lm.get("particle_steps_per_s"):
                    rows.append({"bed": label, "code": "lammps", "threads": ranks,
                                 "repeat": rep, "n_particles": twin.scene.n_particles,
                                 "steps": steps, "seconds": lm["loop_seconds"],
                                 "particle_steps_per_s": lm["particle_steps_per_s"]})
    return rows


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
            lm = run_lammps(twin, steps, ranks)
            if lm.get("particle_steps_per_s"):
                rows.append({"code": "lammps", "threads": ranks,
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
    sc_df = pd.DataFrame(results["scaling"])
    rest = pd.DataFrame(results["restitution_vs_dt"])
    fig, ax = plt.subplots(2, 2, figsize=(11, 7.5))
    a = ax[0, 0]
    labels = list(dict.fromkeys(beds.bed))
    series = [("dem", t, f"dem, {t} thread{'s' if t > 1 else ''}") for t in
              sorted(beds[beds.code == "dem"].threads.unique())]
    series += [("dem_sorted", t, f"dem sorted, {t} thread{'s' if t > 1 else ''}") for t in
               sorted(beds[beds.code == "dem_sorted"].threads.unique())]
    series += [("lammps", r, f"LAMMPS, {r} rank{'s' if r > 1 else ''}") for r in
               sorted(beds[beds.code == "lammps"].threads.unique())]
    width = 0.8 / max(1, len(series))
    for k, (code, t, lab) in enumerate(series):
        vals = [beds[(beds.bed == b) & (beds.code == code) & (beds.threads == t)]
                .particle_steps_per_s.median() / 1e6 for b in labels]
        a.bar(np.arange(len(labels)) + (k - (len(series) - 1) / 2) * width, vals, width,
              label=lab, color={"dem": "C0", "dem_sorted": "C2"}.get(code, "C1"),
              alpha=0.5 + 0.5 * (t / 2))
    a.set_xticks(np.arange(len(labels)), labels, fontsize=7)
    a.set_ylabel("million particle-steps / s (median of repeats)")
    a.set_title("One run: dem threads vs LAMMPS MPI ranks (same state, same steps)", fontsize=8)
    a.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    b = ax[0, 1]
    for (code, t), g in sc_df.groupby(["code", "threads"]):
        b.plot(g.n_particles, g.ns_per_particle_step, "o-" if code == "dem" else "s--",
               color="C0" if code == "dem" else "C1", alpha=0.5 + 0.5 * (t / 2),
               label=f"{code} {t}")
    b.set_xscale("log")
    b.set_ylim(0, sc_df.ns_per_particle_step.max() * 1.2)
    b.set_xlabel("N (tiled settled Table 2.3 beds)")
    b.set_ylabel("ns per particle-step")
    mem = sc_df[(sc_df.code == "dem") & (sc_df.threads == 1)].state_bytes_per_particle
    b.set_title(f"Cost vs N and threads/ranks; state {mem.min():.0f}-{mem.max():.0f} "
                "B/particle", fontsize=8)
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
    c.plot([1, MAX_THREADS], [1, MAX_THREADS], "k:", lw=0.8, label="ideal")
    c.axhline(1.7, color="C3", ls="--", lw=0.8, label="issue 8 target at 2 threads (1.7x)")
    c.set_xlabel("threads")
    c.set_ylabel("speed-up over 1 thread")
    fg = results["frictionless"]
    c.set_title("Thread speed-up of one run; frictionless specialisation: "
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
    d.set_title("Head-on pair: restitution error vs time step (second order)", fontsize=8)
    d.legend(fontsize=7)
    fig.tight_layout()
    save(fig, f"{stem}.png")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="short runs (used by make figures)")
    ap.add_argument("--plot-only", action="store_true", help="redraw the chart from the JSON")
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
                           "threading_layer": None}, "quick": q}
    results["compile"] = compile_time()
    base23 = settled(dem.Scene.preset("table_2_3"))
    base31 = settled(dem.Scene.preset("table_3_1"))
    beds = pd.DataFrame(
        bed_throughput("Table 2.3\nN = 1000", base23, 1, 2000 if q else 20000)
        + bed_throughput("Table 3.1\nN = 2000", base31, 1, 1000 if q else 10000)
        + bed_throughput("10 x Table 3.1\nN = 20000", base31, 10, 200 if q else 2000))
    results["machine"]["threading_layer"] = numba.threading_layer()
    results["beds"] = beds.to_dict(orient="records")
    for bed, g in beds.groupby("bed", sort=False):
        key = bed.split("\n")[0].replace(" ", "_").replace(".", "_")
        med = g.groupby(["code", "threads"]).particle_steps_per_s.median()
        d1, d2 = med.get(("dem", 1)), med.get(("dem", 2))
        l1, l2 = med.get(("lammps", 1)), med.get(("lammps", 2))
        r = {"median_particle_steps_per_s": {f"{c}_{t}": float(v) for (c, t), v in med.items()}}
        two = med.get(("dem_2_runs", 2))
        if d2 is not None:
            r["thread_speedup_2"] = float(d2 / d1)
        if two is not None:
            r["two_runs_speedup"] = float(two / d1)
            if d2 is not None:
                r["thread_speedup_of_two_runs_ceiling"] = float(d2 / two)
        if l1 is not None:
            r["dem_1_thread_vs_lammps_1_rank"] = float(d1 / l1)
        if l2 is not None and d2 is not None:
            r["dem_2_threads_vs_lammps_2_ranks"] = float(d2 / l2)
        s1, s2 = med.get(("dem_sorted", 1)), med.get(("dem_sorted", 2))
        if s1 is not None and s2 is not None:
            r["sorted_thread_speedup_2"] = float(s2 / s1)
            r["sorted_vs_unsorted_1"] = float(s1 / d1)
            r["sorted_vs_unsorted_2"] = float(s2 / d2)
            if l1 is not None:
                r["dem_sorted_1_thread_vs_lammps_1_rank"] = float(s1 / l1)
            if l2 is not None:
                r["dem_sorted_2_threads_vs_lammps_2_ranks"] = float(s2 / l2)
        results[f"ratios_{key}"] = r
    results["table_2_3_run"] = table_2_3_full(6.0 if q else 60.0, base23)
    results["sweep_2_runs"] = sweep_throughput(2.0 if q else 20.0)
    sc_df = scaling(base23, (1000, 10000, 100000), 200 if q else 2000)
    results["scaling"] = sc_df.to_dict(orient="records")
    results["frictionless"] = [frictionless_gain(p, 500 if q else 5000)
                               for p in ("table_6_1", "table_7_1")]
    rest = restitution_vs_dt()
    results["restitution_vs_dt"] = rest.to_dict(orient="records")
    (out / f"{stem}.json").write_text(json.dumps(results, indent=2, default=float))
    sc_df.to_csv(out / f"{stem}.csv", index=False)
    print(json.dumps({k: v for k, v in results.items()
                      if k not in ("scaling", "restitution_vs_dt", "beds")}, indent=1, default=float))
    print(beds.to_string())
    print(sc_df.to_string())
    plot(results, stem)


if __name__ == "__main__":
    main()
