"""DEM benchmark: the thesis's Table 2.3 scene (N = 1000, side walls,
friction, dt = 2.552e-6 s, 60 cycles at 20 Hz; 8.1 CPU hours on a 50 MHz
Sparc 20), the same scene in LAMMPS when ``lmp`` is on the PATH, scaling
with N, memory, the frictionless kernel against the full one, compile time,
and restitution error against the time step.

Writes ``bench_dem.json``, ``bench_dem.csv`` (scaling) and ``bench_dem.png``
(``bench_dem_quick.*`` with ``--quick``).
Run: ``make bench-dem`` (full, ~6 min) or ``python figures/bench_dem.py --quick``
(6 cycles, smaller scaling runs; used by ``make figures``); ``--plot-only``
redraws the figure from the stored JSON.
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
import numpy as np
import pandas as pd

import dem
from _common import HERE, head_on_pair, save
from _common import compile_time as shared_compile_time

THESIS_CPU_HOURS = 8.1


def compile_time() -> dict:
    code = ("import time; t=time.perf_counter(); import dem; "
            "s=dem.Simulation(dem.Scene(n_particles=20, width=0.01, settle_time=0.001)); "
            "s.run(0.05); s2=dem.Simulation(dem.Scene.preset('table_4_1', n_particles=20, "
            "width=0.01, settle_time=0.001)); s2.run(0.05); print(time.perf_counter()-t)")
    return shared_compile_time(code)


def settled(scene: dem.Scene) -> dem.Simulation:
    sim = dem.Simulation(scene)
    sim.settle()
    return sim


def table_2_3(cycles: float, sim: dem.Simulation) -> dict:
    res = sim.run(cycles)
    return {"cycles": cycles, "steps": res.steps, "seconds": res.seconds,
            "particle_steps_per_s": res.particle_steps_per_second,
            "full_60_cycle_seconds": res.seconds * 60 / cycles,
            "speedup_vs_thesis": THESIS_CPU_HOURS * 3600 / (res.seconds * 60 / cycles),
            "dt": sim.dt, "large_overlaps": res.large_overlaps, "max_overlap": res.max_overlap,
            "rebuilds": res.rebuilds}


def _one_table_2_3_run(seed: int, cycles: float) -> tuple[int, float]:
    sim = settled(dem.Scene.preset("table_2_3", seed=seed))
    res = sim.run(cycles)
    return res.steps * sim.scene.n_particles, res.seconds


def sweep_throughput(cycles: float, runs: int = 2) -> dict:
    """Sweep mode: ``runs`` independent Table 2.3 runs at once, one process per
    core (what dem.run_sweep does); aggregate particle-steps per second of the
    stepping (each run's own loop time, overlapped)."""
    import concurrent.futures as cf
    with cf.ProcessPoolExecutor(runs) as pool:
        out = list(pool.map(_one_table_2_3_run, range(runs), [cycles] * runs))
    psteps = sum(o[0] for o in out)
    slowest = max(o[1] for o in out)
    return {"runs": runs, "cycles_each": cycles, "particle_steps": psteps,
            "slowest_run_seconds": slowest, "aggregate_particle_steps_per_s": psteps / slowest}


# ----------------------------------------------------------------- LAMMPS
def lammps_input(sim: dem.Simulation, steps: int, folder: str) -> str:
    """The Table 2.3 scene as a LAMMPS input (GRANULAR: hooke + velocity
    damping + linear_history tangential spring; walls wiggling in y)."""
    sc = sim.scene
    c = sc.contacts()
    n = sc.n_particles
    # this LAMMPS (29 Sep 2021) turns a data-file density into 4/3 pi r^3 rho even in
    # 2D, i.e. sphere mass as in the thesis (checked: total mass matches dem's)
    lines = ["LAMMPS data: dem Table 2.3 bed", "", f"{n} atoms", "1 atom types", "",
             f"0 {sc.width} xlo xhi", "-0.005 0.5 ylo yhi", "-0.0005 0.0005 zlo zhi", "",
             "Atoms # sphere", ""]
    for i in range(n):
        lines.append(f"{i + 1} 1 {2 * sim.radius[i]:.17g} {sc.density:.17g} "
                     f"{sim.pos[i, 0]:.17g} {sim.pos[i, 1]:.17g} 0.0")
    lines += ["", "Velocities", ""]
    for i in range(n):
        lines.append(f"{i + 1} {sim.vel[i, 0]:.17g} {sim.vel[i, 1]:.17g} 0 0 0 {sim.omega[i]:.17g}")
    with open(os.path.join(folder, "bed.data"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    period = 1.0 / sc.frequency
    amp = sc.amplitude
    pp = (f"hooke {c['kn_pp']:.10g} {c['nu_pp']:.10g} tangential linear_history "
          f"{c['ks_pp']:.10g} 0.0 {sc.mu_pp} damping velocity")
    pw = (f"hooke {c['kn_pw']:.10g} {c['nu_pw']:.10g} tangential linear_history "
          f"{c['ks_pw']:.10g} 0.0 {sc.mu_pw} damping velocity")
    inp = f"""# Table 2.3 scene, written by figures/bench_dem.py
dimension 2
units si
atom_style sphere
boundary f f p
processors * 1 1
comm_modify vel yes
read_data bed.data
neighbor {sim.skin:.6g} bin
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
    return inp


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
    m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", r.stdout)
    if r.returncode != 0 or m is None:
        return {"available": True, "error": (r.stdout + r.stderr)[-2000:]}
    loop = float(m.group(1))
    return {"available": True, "ranks": ranks, "steps": steps, "loop_seconds": loop,
            "wall_seconds": wall, "particle_steps_per_s": steps * sim.scene.n_particles / loop}


# ----------------------------------------------------------------- scaling
def tiled(base: dem.Simulation, copies: int) -> dem.Simulation:
    """A bed ``copies`` times as wide, made of side-by-side copies of a settled bed."""
    sc = base.scene.replace(n_particles=base.scene.n_particles * copies,
                            width=base.scene.width * copies, settle_time=0.0)
    sim = dem.Simulation(sc)
    shift = np.repeat(np.arange(copies) * base.scene.width, base.scene.n_particles)
    pos = np.tile(base.pos, (copies, 1))
    pos[:, 0] += shift
    sim.radius = np.tile(base.radius, copies)
    sim.mass = np.tile(base.mass, copies)
    sim.inertia = np.tile(base.inertia, copies)
    sim.set_state(pos=pos, vel=np.tile(base.vel, (copies, 1)), omega=np.tile(base.omega, copies))
    return sim


def state_bytes(sim: dem.Simulation) -> int:
    names = ("pos", "vel", "omega", "radius", "mass", "inertia", "force", "torque", "start",
             "partner", "hist", "pos_built", "wall_hist")
    return int(sum(getattr(sim, k).nbytes for k in names))


def scaling(base: dem.Simulation, sizes, steps: int) -> pd.DataFrame:
    """Same number of steps from the same settled state for every N: the
    copies move alike, so the work per particle is the same and only the
    cost of size shows (the cost per particle-step depends strongly on the
    phase of the cycle -- a bed pressed on the floor has all its contacts
    active, a bed in flight almost none)."""
    rows = []
    for n in sizes:
        copies = max(1, n // base.scene.n_particles)
        rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        sim = tiled(base, copies)
        sim.step(1)    # first neighbour list
        t = time.perf_counter()
        sim.step(steps)
        sec = time.perf_counter() - t
        rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        rows.append({"n_particles": sim.scene.n_particles, "steps": steps, "seconds": sec,
                     "ns_per_particle_step": sec / (steps * sim.scene.n_particles) * 1e9,
                     "state_bytes_per_particle": state_bytes(sim) / sim.scene.n_particles,
                     "peak_rss_growth_kb": rss1 - rss0,
                     "pairs_per_particle": sim.partner.size / sim.scene.n_particles})
    return pd.DataFrame(rows)


def kernels(cycles: float) -> dict:
    sc = dem.Scene.preset("table_6_1", gamma=3.0, frequency=15.0, settle_time=0.2)
    out = {}
    base = settled(sc)
    for label, frictional in (("frictionless_kernel", False), ("full_kernel", True)):
        sim = tiled(base, 1)
        sim.frictional = frictional
        sim.step(10)
        t = time.perf_counter()
        steps = int(cycles * sim.steps_per_sample * sim.samples_per_cycle)
        sim.step(steps)
        sec = time.perf_counter() - t
        out[label] = {"n_particles": sc.n_particles, "steps": steps, "seconds": sec,
                      "particle_steps_per_s": steps * sc.n_particles / sec}
    out["speedup_frictionless"] = out["full_kernel"]["seconds"] / out["frictionless_kernel"]["seconds"]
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


def plot(results: dict, stem: str) -> None:
    """The four panels from a results dict (``bench_dem[_quick].json``).
    Titles carry no measured numbers (those live in the JSON the README
    quotes); the bars and points are labelled with their own values."""
    sc_df = pd.DataFrame(results["scaling"])
    rest = pd.DataFrame(results["restitution_vs_dt"])
    fig, ax = plt.subplots(2, 2, figsize=(10, 7), layout="constrained")
    a = ax[0, 0]
    labels = ["dem (1 core)", "dem sweep\n(2 runs, 2 cores)"]
    vals = [results["table_2_3"]["particle_steps_per_s"],
            results["sweep_2_runs"]["aggregate_particle_steps_per_s"]]
    for k, lab in (("lammps_1_rank", "LAMMPS 1 rank"), ("lammps_2_ranks", "LAMMPS 2 ranks")):
        if results[k].get("particle_steps_per_s"):
            labels.append(lab)
            vals.append(results[k]["particle_steps_per_s"])
    bars = a.bar(labels, np.array(vals) / 1e6, color=["C0", "C2"] + ["C1"] * (len(vals) - 2))
    a.bar_label(bars, fmt="%.1f", fontsize=7, padding=2)
    a.set_ylim(0, max(vals) / 1e6 * 1.35)   # room for the note above the bars
    a.tick_params(axis="x", labelsize=7)
    a.set_ylabel("million particle-steps / s")
    t23 = results["table_2_3"]
    run = (f"measured over {t23['cycles']:g} cycles; 60 cycles ≈ {t23['full_60_cycle_seconds']:.0f} s "
           "(extrapolated)" if t23["cycles"] != 60 else
           f"60 cycles in {t23['seconds']:.0f} s")
    a.set_title("(a) Table 2.3 scene (N = 1000, walls, μ = 0.1)", fontsize=8)
    a.text(0.02, 0.97, run + "\nthesis: 60 cycles in 8.1 CPU h", transform=a.transAxes,
           fontsize=7, va="top")
    b = ax[0, 1]
    b.plot(sc_df.n_particles, sc_df.ns_per_particle_step, "o-")
    b.set_xscale("log")
    b.set_xlim(sc_df.n_particles.min() / 2.5, sc_df.n_particles.max() * 2.5)
    b.set_ylim(0, sc_df.ns_per_particle_step.max() * 1.3)
    b.set_xlabel("N (tiled settled Table 2.3 beds)")
    b.set_ylabel("ns per particle-step")
    for x, y, m in zip(sc_df.n_particles, sc_df.ns_per_particle_step, sc_df.state_bytes_per_particle):
        b.annotate(f"{y:.0f} ns\n{m:.0f} B/particle", (x, y), fontsize=7, xytext=(0, 6),
                   textcoords="offset points", ha="center", va="bottom")
    b.set_title("(b) cost per particle-step and state memory vs N", fontsize=8)
    c = ax[1, 0]
    k = results["kernels"]
    bars = c.bar(["frictionless kernel", "full kernel"],
                 [k["frictionless_kernel"]["particle_steps_per_s"] / 1e6,
                  k["full_kernel"]["particle_steps_per_s"] / 1e6])
    c.bar_label(bars, fmt="%.1f", fontsize=7, padding=2)
    c.set_ylim(0, max(b_.get_height() for b_ in bars) * 1.15)
    c.set_ylabel("million particle-steps / s")
    c.set_title(f"(c) Table 6.1 scene (N = {k['full_kernel']['n_particles']}, periodic, μ = 0): "
                "frictionless vs full kernel", fontsize=8)
    d = ax[1, 1]
    for e, grp in rest.groupby("restitution"):
        d.loglog(grp.steps_per_contact, grp.relative_error.abs().clip(lower=1e-7), "o-", label=f"e = {e}")
    d.axvline(dem.contact_parameters(0.8).duration / dem.time_step(5289.0, 5289.0), color="k", ls=":", lw=0.8)
    d.set_xlabel("steps per contact (default ≈ 14, dotted)")
    d.set_ylabel("|measured e / requested e - 1|")
    d.set_title("(d) head-on pair: restitution error vs time step (second order)", fontsize=8)
    d.legend(fontsize=7, loc="lower left")
    save(fig, f"{stem}.png")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="6 cycles and smaller scaling runs")
    ap.add_argument("--plot-only", action="store_true",
                    help="redraw bench_dem[_quick].png from the stored JSON (no runs)")
    args = ap.parse_args()
    if args.plot_only:
        stem = "bench_dem_quick" if args.quick else "bench_dem"
        plot(json.loads((HERE / f"{stem}.json").read_text()), stem)
        return
    cycles = 6.0 if args.quick else 60.0
    results = {"machine": {"cpus": os.cpu_count()}, "quick": args.quick}
    results["compile"] = compile_time()
    base = settled(dem.Scene.preset("table_2_3"))
    bed = tiled(base, 1)
    results["table_2_3"] = table_2_3(cycles, bed)
    lsteps = results["table_2_3"]["steps"]
    results["lammps_1_rank"] = run_lammps(base, lsteps, 1)
    results["lammps_2_ranks"] = run_lammps(base, lsteps, 2)
    if results["lammps_1_rank"].get("particle_steps_per_s"):
        results["ratio_vs_lammps_1_core"] = (results["table_2_3"]["particle_steps_per_s"]
                                             / results["lammps_1_rank"]["particle_steps_per_s"])
    if results["lammps_2_ranks"].get("particle_steps_per_s"):
        results["ratio_vs_lammps_2_ranks_on_1_core"] = (
            results["table_2_3"]["particle_steps_per_s"]
            / results["lammps_2_ranks"]["particle_steps_per_s"])
    results["sweep_2_runs"] = sweep_throughput(cycles / 3)
    if results["lammps_2_ranks"].get("particle_steps_per_s"):
        results["ratio_sweep_2_runs_vs_lammps_2_ranks"] = (
            results["sweep_2_runs"]["aggregate_particle_steps_per_s"]
            / results["lammps_2_ranks"]["particle_steps_per_s"])
    sizes = (1000, 10000, 100000)
    sc_df = scaling(base, sizes, 500 if args.quick else 2000)
    results["scaling"] = sc_df.to_dict(orient="records")
    results["kernels"] = kernels(0.5 if args.quick else 2.0)
    rest = restitution_vs_dt()
    results["restitution_vs_dt"] = rest.to_dict(orient="records")
    stem = "bench_dem_quick" if args.quick else "bench_dem"
    (HERE / f"{stem}.json").write_text(json.dumps(results, indent=2, default=float))
    sc_df.to_csv(HERE / f"{stem}.csv", index=False)
    print(json.dumps({k: v for k, v in results.items() if k not in ("scaling", "restitution_vs_dt")},
                     indent=1, default=float))
    print(sc_df.to_string())
    print(rest.to_string())

    plot(results, stem)

if __name__ == "__main__":
    main()
