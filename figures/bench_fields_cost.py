"""Cost of the streaming field accumulators (dem.fields) against the DEM run
they observe (issue 9 target: <= 10 %).

The Table 5.2 bed (1000 discs, W/d = 50, mu = 1, Gamma = 1.6, 20 samples per
cycle) runs once with every observer wrapped in a timer, so the observers'
share is measured inside the same run (robust on a shared machine;
:func:`dem.bench.fields.observer_cost`):

* typical: LongTermVelocity at phase 0 with blocks, PhaseVelocity at 6
  phases, SurfaceProfile ("top") at phase 0;
* heavy: the same plus PhaseVelocity (base and com) and SurfaceProfile
  ("density") at all 20 phases of the cycle.

Writes ``bench_fields_cost.json`` (about a minute on an idle core).
Usage: ``python figures/bench_fields_cost.py [cycles]``.
"""
from __future__ import annotations

import json
import pathlib
import sys

import dem
from dem.bench.fields import observer_cost

HERE = pathlib.Path(__file__).resolve().parent


def main():
    cycles = int(sys.argv[1]) if len(sys.argv) > 1 else 10
    sc = dem.Scene.preset("table_5_2", gamma=1.6)
    out = {"typical": observer_cost(sc, cycles, False), "heavy": observer_cost(sc, cycles, True)}
    (HERE / "bench_fields_cost.json").write_text(json.dumps(out, indent=2))
    for k, r in out.items():
        print(f"{k}: {r['n_particles']} discs, {cycles} cycles, run {r['run_seconds']:.1f} s, "
              f"observers {r['observer_seconds']:.3f} s = {100 * r['cost_fraction']:.2f} % of the "
              f"engine time")
        for name, ms in r["per_observer_ms_per_cycle"].items():
            print(f"    {name}: {ms:.2f} ms per cycle")


if __name__ == "__main__":
    main()
