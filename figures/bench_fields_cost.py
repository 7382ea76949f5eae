"""Cost of the streaming field accumulators (dem.fields) against the DEM run
they observe (issue 9 target: <= 10 %).

The Table 5.2 bed (1000 discs, W/d = 50, mu = 1, Gamma = 1.6, 20 samples per
cycle) runs once with every observer wrapped in a timer, so the observers'
share is measured inside the same run (robust on a shared machine):

* typical: LongTermVelocity at phase 0 with blocks, PhaseVelocity at 6
  phases, SurfaceProfile ("top") at phase 0;
* heavy: the same plus PhaseVelocity (base and com) and SurfaceProfile
  ("density") at all 20 phases of the cycle.

Writes ``bench_fields_cost.json`` (about a minute on an idle core).
Usage: ``python figures/bench_fields_cost.py [cycles]``.
"""
from __future__ import annotations

import json
import math
import pathlib
import sys
import time

import dem
from dem import fields as fl

HERE = pathlib.Path(__file__).resolve().parent


class Timed:
    """An observer wrapper adding up the wall time of its calls."""

    def __init__(self, obs):
        self.obs = obs
        self.seconds = 0.0
        self.calls = 0

    def __call__(self, sim):
        t = time.perf_counter()
        self.obs(sim)
        self.seconds += time.perf_counter() - t
        self.calls += 1


def observers(sim, heavy: bool):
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


def run(cycles: int, heavy: bool) -> dict:
    sc = dem.Scene.preset("table_5_2", gamma=1.6)
    sim = dem.Simulation(sc)
    sim.settle()
    obs = observers(sim, heavy)
    res = sim.run(cycles, observers=list(obs.values()), progress=False)
    spent = sum(o.seconds for o in obs.values())
    engine = res.seconds - spent
    return {"n_particles": sc.n_particles, "cycles": cycles, "run_seconds": res.seconds,
            "observer_seconds": spent, "engine_seconds": engine,
            "cost_fraction": spent / engine,
            "per_observer_ms_per_cycle": {k: 1e3 * o.seconds / cycles for k, o in obs.items()}}


def main():
    cycles = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    out = {"typical": run(cycles, False), "heavy": run(cycles, True)}
    (HERE / "bench_fields_cost.json").write_text(json.dumps(out, indent=2))
    for k, r in out.items():
        print(f"{k}: {r['n_particles']} discs, {cycles} cycles, run {r['run_seconds']:.1f} s, "
              f"observers {r['observer_seconds']:.3f} s = {100 * r['cost_fraction']:.2f} % of the "
              f"engine time")
        for name, ms in r["per_observer_ms_per_cycle"].items():
            print(f"    {name}: {ms:.2f} ms per cycle")


if __name__ == "__main__":
    main()
