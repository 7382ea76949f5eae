"""Where a DEM step's time goes, on 1 and 2 threads (issue 8: why small beds
do not scale).

For the Table 3.1 bed (N = 2000) and a 20000-disc bed of ten of them side by
side, after the bed is settled and vibrated for a few cycles, this times
(each a median over repeats, the state advancing as in a run):

* ``step``: a whole step (``dem._engine.integrate.run_steps``, what a run costs),
* ``sweep``: the force pass alone (``integrate.sweep``, one parallel region;
  the springs advance by dt, nothing moves: the buffers pile up, fine for
  timing a few hundred steps),
* ``forces``: the force pass with dt = 0 (springs not advanced), so every
  call sees the same state: the one timing here that does not drift with
  the bed's phase,
* ``update``: the update pass (``integrate.update``: the buffers summed and
  every particle integrated) and the per-step totals (``_reduce_counts``);
  until issue 28 part B the sweep integrated most particles itself and this
  timed the chunk-boundary particles' update (``shared_us``),
* ``rebuild``: one neighbour-list rebuild times the measured rebuilds per step,
* ``fork_join``: an empty ``prange`` region of the same width (numba's
  threading layer's own cost per parallel region);

and, on one thread over one drive cycle of the Table 2.3 and 3.1 beds, where a
step's time goes: the far-pair rejection, the near pairs' contacts, the walls,
the update pass and the rebuilds (``breakdown_one_thread``,
:func:`dem.bench.profile.step_breakdown`, thread CPU time), beside the machine's
limit of 6-9 ns per particle-step (``shared/reviews/engine-performance-r3.md``).

Writes ``profile_dem_step.json`` (``--out`` folder; default ``figures/out``,
git-ignored). Needs an otherwise idle machine.
Run: ``python figures/profile_dem_step.py``.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys

import numba

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import dem  # noqa: E402
from dem.bench.profile import pass_times, step_breakdown  # noqa: E402


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(pathlib.Path(__file__).resolve().parent / "out"))
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--snapshots", type=int, default=10,
                    help="chunks of the cycle of the one-thread breakdown (0: skip it)")
    ap.add_argument("--breakdown-only", action="store_true",
                    help="only the one-thread breakdown (no 1/2-thread rows)")
    a = ap.parse_args(argv)
    # one thread, over a cycle: pair rejection, contacts, walls, update, rebuild
    # (dem.bench.profile.step_breakdown), beside the machine's limit
    breakdown = []
    for name in ([] if a.snapshots == 0 else ["table_2_3", "table_3_1"]):
        b = step_breakdown(dem.Scene.preset(name), snapshots=a.snapshots)
        breakdown.append(b)
        print(json.dumps({"scene": name, **{k: round(v, 2) for k, v in b["cycle_mean"].items()}}),
              flush=True)
    base = dem.Scene.preset("table_3_1")
    beds = [base, base.replace(n_particles=10 * base.n_particles, width=10 * base.width)]
    rows = []
    for sc in ([] if a.breakdown_only else beds):
        for th in a.threads:
            r = pass_times(sc, th, a.steps, a.repeats)
            rows.append(r)
            print(json.dumps({k: (round(v, 2) if isinstance(v, float) else v)
                              for k, v in r.items()}), flush=True)
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "profile_dem_step.json").write_text(json.dumps(
        {"rows": rows, "breakdown_one_thread": breakdown,
         "machine_limit_ns_per_particle_step_one_core": [6.0, 9.0],
         "machine_limit_source": "shared/reviews/engine-performance-r3.md, section 1",
         "load_average": [round(x, 2) for x in os.getloadavg()],
         "threading_layer": numba.threading_layer(),
         "cpus": numba.config.NUMBA_NUM_THREADS}, indent=1) + "\n")


if __name__ == "__main__":
    main()
