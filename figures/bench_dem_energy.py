"""DEM energy conservation with e = 1, mu = 0 (issue 3: drift < 1e-3 over
1e5 default steps), the numbers quoted in the README.

* One collision (head-on pair, and a disc on the floor) at 20 entry timings
  within a step: mean and rms of the relative energy error.
* A closed box of discs (40 monodisperse, 120 polydisperse; leap-frog and
  Verlet): the largest relative energy change over 1e5 steps at the default
  dt (about 14 steps per contact), and at dt/2 and dt/4 with the same
  simulated time. Energy is sampled only when no pair or wall is within two
  steps of travel, so it is all kinetic.

Writes ``bench_dem_energy.json`` and ``bench_dem_energy.png`` (about 20 s;
``--plot-only`` redraws the figure from the JSON) into ``figures/``, the
committed reference (``make bench-energy``); ``make figures`` runs it with
``--out figures/out`` (git-ignored).
"""
from __future__ import annotations

import argparse
import json

import matplotlib.pyplot as plt
import numpy as np

import dem
from _common import output_dir, save, set_output_dir
from dem.bench.accuracy import head_on_pair

R = 0.5e-3
V0 = 1000 * R
BOX = 0.02


def floor_collision(gap_steps: float, dt_fraction: float = 0.1) -> float:
    """Energy error of an e = 1 disc hitting the floor, ``gap_steps`` steps of travel away."""
    sc = dem.Scene(n_particles=1, d_min=2 * R, d_max=2 * R, width=0.05, gravity=0.0, gamma=0.0,
                   init_speed=0.0, settle_time=0.0, mu_pp=0.0, mu_pw=0.0, e_pp=1.0, e_pw=1.0,
                   dt_fraction=dt_fraction)
    sim = dem.Simulation(sc, samples_per_cycle=1)
    sim.set_state(pos=[[0.025, R + V0 * sim.dt * gap_steps]], vel=[[0.0, -V0]])
    while not (sim.velocities[0, 1] > 0 and sim.contact_count == 0):
        sim.step(5, vibrate=False)
    return (sim.velocities[0, 1] / V0) ** 2 - 1


def collisions(n_timings: int = 20) -> dict:
    out = {}
    phases = np.linspace(0.0, 1.0, n_timings, endpoint=False)
    dt = dem.contact_parameters(1.0).duration / 14   # about the default step: spaces the timings
    pair = np.array([head_on_pair(1.0, gap=V0 * dt * (3 + p) / (2 * R))[0] ** 2 - 1
                     for p in phases])
    wall = np.array([floor_collision(3 + p) for p in phases])
    for name, err in (("pair", pair), ("floor", wall)):
        out[name] = {"mean": float(err.mean()), "rms": float(np.sqrt((err ** 2).mean())),
                     "max_abs": float(np.abs(err).max()), "timings": n_timings}
    return out


def force_free(sim) -> bool:
    reach = 4.0 * np.abs(sim.vel).max() * sim.dt
    x, y, r = sim.pos[:, 0], sim.pos[:, 1], sim.radius
    walls = np.minimum.reduce([x - r, BOX - x - r, y - r, BOX - y - r])
    dist = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :]) - (r[:, None] + r[None, :])
    np.fill_diagonal(dist, np.inf)
    return walls.min() > reach and dist.min() > reach


def gas_drift(n: int, d_min: float, integrator: str, dt_fraction: float,
              default_steps: int = 100_000) -> dict:
    sc = dem.Scene(n_particles=n, d_min=d_min, d_max=2 * R, width=BOX, lid=BOX, gravity=0.0,
                   gamma=0.0, init_speed=0.3, settle_time=0.0, mu_pp=0.0, mu_pw=0.0, e_pp=1.0,
                   e_pw=1.0, seed=4, dt_fraction=dt_fraction, integrator=integrator)
    sim = dem.Simulation(sc)
    steps = int(round(default_steps * 0.1 / dt_fraction))
    ke = []
    for _ in range(100):
        sim.step(steps // 100, vibrate=False)
        if force_free(sim):
            ke.append(0.5 * (sim.mass * (sim.vel ** 2).sum(axis=1)).sum())
    ke = np.array(ke)
    return {"n_particles": n, "d_min": d_min, "integrator": integrator, "dt_fraction": dt_fraction,
            "steps": steps, "samples": len(ke), "max_rel_change": float(np.abs(ke / ke[0] - 1).max())}


CASES = [(40, 2 * R, "leapfrog"), (40, 2 * R, "verlet"), (120, 1.6 * R, "leapfrog")]


def plot(result: dict) -> None:
    """The gas drift against dt, with the single-collision errors as a note
    (the title carries no numbers; they are in the JSON the README quotes)."""
    from matplotlib.ticker import FixedLocator, NullLocator, ScalarFormatter
    fig, ax = plt.subplots(figsize=(5.8, 3.9), layout="constrained")
    for n, dmin, integ in CASES:
        rows = [g for g in result["gas"] if g["n_particles"] == n and g["integrator"] == integ]
        ax.loglog([1 / g["dt_fraction"] for g in rows], [g["max_rel_change"] for g in rows], "o-",
                  label=f"{n} discs{' (polydisperse)' if dmin < 2 * R else ''}, {integ}")
    ax.axhline(1e-3, color="C3", ls=":", lw=0.8)
    ax.text(41, 1.15e-3, "issue 3 target at the default dt", fontsize=7, color="C3", ha="right",
            va="bottom")
    ax.set_ylim(top=4e-3)
    ax.xaxis.set_major_locator(FixedLocator([10, 20, 40]))
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_locator(NullLocator())
    ax.set_xlabel("contact duration / dt (default 10, ≈ 14 steps per contact)")
    ax.set_ylabel("largest |E/E0 - 1| over 1e5 default steps")
    c = result["collisions_at_14_steps_per_contact"]
    ax.text(0.98, 0.80, "one collision at 14 steps per contact,\n"
            f"{c['pair']['timings']} entry timings (mean, rms of E/E0 - 1):\n"
            f"pair  {c['pair']['mean']:.1e}, {c['pair']['rms']:.1e}\n"
            f"floor {c['floor']['mean']:.1e}, {c['floor']['rms']:.1e}",
            transform=ax.transAxes, fontsize=7, ha="right", va="top")
    ax.set_title("Energy conservation, e = 1, μ = 0: gas in a closed box", fontsize=9)
    ax.legend(fontsize=7, loc="lower left")
    save(fig, "bench_dem_energy.png")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--plot-only", action="store_true",
                    help="redraw the figure from bench_dem_energy.json")
    ap.add_argument("--out", metavar="FOLDER",
                    help="write (with --plot-only: read) the outputs there instead of "
                         "figures/, the committed reference (make figures: figures/out/)")
    args = ap.parse_args()
    set_output_dir(args.out)
    out = output_dir()
    if args.plot_only:
        plot(json.loads((out / "bench_dem_energy.json").read_text()))
        return
    result = {"collisions_at_14_steps_per_contact": collisions(), "gas": []}
    for n, dmin, integ in CASES:
        for f in (0.1, 0.05, 0.025):
            result["gas"].append(gas_drift(n, dmin, integ, f))
    (out / "bench_dem_energy.json").write_text(json.dumps(result, indent=2))
    print(json.dumps(result["collisions_at_14_steps_per_contact"], indent=1))
    for g in result["gas"]:
        print(g)

    plot(result)

if __name__ == "__main__":
    main()
