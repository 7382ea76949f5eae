"""Energy conservation with e = 1, mu = 0 (issue 3: drift < 1e-3 over 1e5
default steps): the measures of ``figures/bench_dem_energy.py``.

:func:`collisions` (one collision at many entry timings within a step: the
head-on pair and a disc on the floor, :func:`floor_collision`) and
:func:`gas_drift` (a closed box of discs, energy sampled only when it is all
kinetic: :func:`force_free`).
"""
from __future__ import annotations

import numpy as np

from bounceball.validation import check_int, check_positive, check_real

from ..parameters import contact_parameters
from ..scene import Scene
from ..simulation import Simulation
from .accuracy import head_on_pair

__all__ = ["R", "V0", "BOX", "floor_collision", "collisions", "force_free", "gas_drift"]

R = 0.5e-3
"""Disc radius [m] (1 mm discs)."""
V0 = 1000 * R
"""Impact speed [m/s]: the reference velocity, 1000 radii per second."""
BOX = 0.02
"""Side of the closed box of :func:`gas_drift` [m]."""


def floor_collision(gap_steps: float, dt_fraction: float = 0.1) -> float:
    """Energy error (v_out / v_in)^2 - 1 of an e = 1 disc hitting the floor at
    1000 radii/s, starting ``gap_steps`` steps of travel away (no gravity, no drive)."""
    gap_steps = check_positive("gap_steps", gap_steps)
    sc = Scene(n_particles=1, d_min=2 * R, d_max=2 * R, width=0.05, gravity=0.0, gamma=0.0,
                   init_speed=0.0, settle_time=0.0, mu_pp=0.0, mu_pw=0.0, e_pp=1.0, e_pw=1.0,
                   dt_fraction=dt_fraction)
    sim = Simulation(sc, samples_per_cycle=1)
    sim.set_state(pos=[[0.025, R + V0 * sim.dt * gap_steps]], vel=[[0.0, -V0]])
    while not (sim.velocities[0, 1] > 0 and sim.contact_count == 0):
        sim.step(5, vibrate=False)
    return (sim.velocities[0, 1] / V0) ** 2 - 1


def collisions(n_timings: int = 20) -> dict:
    """Energy error of one e = 1 collision at ``n_timings`` entry timings
    within a step (about 14 steps per contact): the head-on pair
    (:func:`dem.bench.accuracy.head_on_pair`) and a disc on the floor
    (:func:`floor_collision`).

    Returns
    -------
    dict
        ``"pair"`` and ``"floor"`` -> ``mean``, ``rms``, ``max_abs`` of
        (v_out / v_in)^2 - 1, and ``timings``.
    """
    n_timings = check_int("n_timings", n_timings)
    out = {}
    phases = np.linspace(0.0, 1.0, n_timings, endpoint=False)
    dt = contact_parameters(1.0).duration / 14   # about the default step: spaces the timings
    pair = np.array([head_on_pair(1.0, gap=V0 * dt * (3 + p) / (2 * R))[0] ** 2 - 1
                     for p in phases])
    wall = np.array([floor_collision(3 + p) for p in phases])
    for name, err in (("pair", pair), ("floor", wall)):
        out[name] = {"mean": float(err.mean()), "rms": float(np.sqrt((err ** 2).mean())),
                     "max_abs": float(np.abs(err).max()), "timings": n_timings}
    return out


def force_free(sim) -> bool:
    """True when no pair and no wall of the :data:`BOX` is within two steps of
    travel (four times the fastest speed times dt: the energy is all kinetic)."""
    reach = 4.0 * np.abs(sim.vel).max() * sim.dt
    x, y, r = sim.pos[:, 0], sim.pos[:, 1], sim.radius
    walls = np.minimum.reduce([x - r, BOX - x - r, y - r, BOX - y - r])
    dist = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :]) - (r[:, None] + r[None, :])
    np.fill_diagonal(dist, np.inf)
    return walls.min() > reach and dist.min() > reach


def gas_drift(n: int, d_min: float, integrator: str, dt_fraction: float,
              default_steps: int = 100_000) -> dict:
    """Energy drift of a closed box of ``n`` e = 1, mu = 0 discs (issue 3):
    ``default_steps`` steps scaled to the same simulated time at
    ``dt_fraction`` (0.1: the default), kinetic energy sampled 100 times when
    :func:`force_free`.

    Returns
    -------
    dict
        ``n_particles``, ``d_min``, ``integrator``, ``dt_fraction``, ``steps``,
        ``samples``, ``max_rel_change`` (largest ``|KE / KE_0 - 1|``).
    """
    n = check_int("n", n, 2)
    dt_fraction = check_real("dt_fraction", dt_fraction, 0.0, 1.0, low_open=True)
    default_steps = check_int("default_steps", default_steps, 100)
    sc = Scene(n_particles=n, d_min=d_min, d_max=2 * R, width=BOX, lid=BOX, gravity=0.0,
                   gamma=0.0, init_speed=0.3, settle_time=0.0, mu_pp=0.0, mu_pw=0.0, e_pp=1.0,
                   e_pw=1.0, seed=4, dt_fraction=dt_fraction, integrator=integrator)
    sim = Simulation(sc)
    steps = int(round(default_steps * 0.1 / dt_fraction))
    samples: list[float] = []
    for _ in range(100):
        sim.step(steps // 100, vibrate=False)
        if force_free(sim):
            samples.append(0.5 * (sim.mass * (sim.vel ** 2).sum(axis=1)).sum())
    ke = np.array(samples)
    return {"n_particles": n, "d_min": d_min, "integrator": integrator, "dt_fraction": dt_fraction,
            "steps": steps, "samples": len(ke),
            "max_rel_change": float(np.abs(ke / ke[0] - 1).max())}
