"""The cost of the streaming field accumulators (:mod:`dem.fields`, thesis ch. 5
and 6: the long-term and phase-averaged velocities and the surface profile)
against the run they observe (issue 9's target: at most 10 % of the engine
time): the measure of ``figures/bench_fields_cost.py``.

Each observer is wrapped in a :class:`Timed` that adds up the wall time of its
calls, so the observers' share is measured inside the same run (robust on a
shared machine). :func:`field_observers` builds the two sets of the benchmark
(``typical``: :class:`~dem.fields.LongTermVelocity` at phase 0 with blocks,
:class:`~dem.fields.PhaseVelocity` at 6 phases, :class:`~dem.fields.SurfaceProfile`
"top" at phase 0; ``heavy``: those and, at every sample phase of the cycle,
PhaseVelocity against the base and the centre of mass and the "density"
surface profile); :func:`observer_cost` runs a scene with them.
"""
from __future__ import annotations

import math
import time

from bounceball.validation import check_bool, check_int

from ..analysis import fields as fl
from ..scene import Scene
from ..simulation import Simulation

__all__ = ["Timed", "field_observers", "observer_cost"]


class Timed:
    """An observer wrapper adding up the wall time of its calls (``seconds``,
    ``calls``); calls ``obs(sim)`` as the simulation would."""

    def __init__(self, obs):
        if not callable(obs):
            raise TypeError(f"obs must be a callable observer, got {type(obs).__name__}")
        self.obs = obs
        self.seconds = 0.0
        self.calls = 0

    def __call__(self, sim):
        t = time.perf_counter()
        self.obs(sim)
        self.seconds += time.perf_counter() - t
        self.calls += 1


def field_observers(sim: Simulation, heavy: bool = False) -> dict:
    """The benchmark's field observers of ``sim`` by name, each :class:`Timed`
    (``heavy``: also those at every sample phase, see the module's text)."""
    if not isinstance(sim, Simulation):
        raise TypeError(f"sim must be a dem.Simulation, got {type(sim).__name__}")
    heavy = check_bool("heavy", heavy)
    S = sim.samples_per_cycle
    obs = {"long_term_velocity": fl.LongTermVelocity.for_simulation(sim, block_cycles=5),
           "phase_velocity_6": fl.PhaseVelocity.for_simulation(
               sim, phases=[2 * math.pi * k / 6 for k in range(6)], reference="com"),
           "surface_top": fl.SurfaceProfile.for_simulation(sim, phases=(0.0,))}
    if heavy:
        every = [2 * math.pi * k / S for k in range(S)]
        obs["phase_velocity_all_base"] = fl.PhaseVelocity.for_simulation(sim, phases=every)
        obs["phase_velocity_all_com"] = fl.PhaseVelocity.for_simulation(sim, phases=every,
                                                                         reference="com")
        obs["surface_density_all"] = fl.SurfaceProfile.for_simulation(sim, phases=every,
                                                                      method="density")
    return {k: Timed(v) for k, v in obs.items()}


def observer_cost(scene: Scene, cycles: int = 10, heavy: bool = False) -> dict:
    """Run ``scene`` (settled first) for ``cycles`` cycles with
    :func:`field_observers` and return the run's and the observers' seconds,
    ``cost_fraction`` (observers over engine time) and each observer's
    milliseconds per cycle."""
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")
    cycles = check_int("cycles", cycles, 1)
    sim = Simulation(scene)
    sim.settle()
    obs = field_observers(sim, heavy)
    res = sim.run(cycles, observers=list(obs.values()), progress=False)
    spent = sum(o.seconds for o in obs.values())
    engine = res.seconds - spent
    return {"n_particles": scene.n_particles, "cycles": cycles, "run_seconds": res.seconds,
            "observer_seconds": spent, "engine_seconds": engine,
            "cost_fraction": spent / engine,
            "per_observer_ms_per_cycle": {k: 1e3 * o.seconds / cycles for k, o in obs.items()}}
