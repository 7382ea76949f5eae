"""Small scenes shared by the tests (jax-md's ``test_util``, HOOMD's factories).

Each is a thesis preset shrunk to run in a second or two; tests pass keyword
overrides for what they need. ``conftest.py`` also offers them as fixtures
(``scene_factory``, ``simulation_factory``).
"""
from __future__ import annotations

import dem


def shallow_bed(**kw) -> dem.Scene:
    """Table 4.1's laws, 30 discs in a box 10 mm wide (about 10 d), brief settling."""
    base = dict(n_particles=30, width=10e-3, settle_time=0.02)
    base.update(kw)
    return dem.Scene.preset("table_4_1", **base)


def deep_bed(preset: str = "table_2_3", **kw) -> dem.Scene:
    """A preset's laws with 300 discs (Table 2.3: 20 mm wide), brief settling."""
    base: dict = dict(n_particles=300, settle_time=0.02)
    if preset == "table_2_3":
        base["width"] = 0.02
    base.update(kw)
    return dem.Scene.preset(preset, **base)


def hopper_bed(**kw) -> dem.Scene:
    """Table 8.1's open wedge hopper with W_e = 4 d, 40 discs, contacts softened to a
    5 % overlap (dt 5x the table's) so that a discharge takes seconds."""
    base = dict(n_particles=40, width=4e-3, overlap=0.05, settle_time=0.0)
    base.update(kw)
    return dem.Scene.preset("table_8_1", **base)


def lone_discs(n: int = 1, radius: float = 5e-4, **kw) -> dem.Scene:
    """``n`` monodisperse frictionless discs, no gravity, no drive, no settling."""
    base = dict(n_particles=n, d_min=2 * radius, d_max=2 * radius, width=0.05, lateral="walls",
                gravity=0.0, gamma=0.0, init_speed=0.0, settle_time=0.0, mu_pp=0.0, mu_pw=0.0)
    base.update(kw)
    return dem.Scene(**base).validate()


def simulation(scene: dem.Scene | None = None, **kw) -> dem.Simulation:
    """A one-thread simulation of ``scene`` (default :func:`shallow_bed`), 10 samples a cycle."""
    base = dict(samples_per_cycle=10, threads=1)
    base.update(kw)
    return dem.Simulation(shallow_bed() if scene is None else scene, **base)
