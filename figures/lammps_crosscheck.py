"""dem against LAMMPS on the same scenes from the same initial states (issue 8),
through :class:`dem.studies.LammpsCrossCheck` (single contacts, conditioned
beds, flights of every code) and :class:`dem.studies.CompactionCrossCheck`
(the Gamma = 4.5 gap: long flight against compaction). See the studies'
docstrings for what each part measures.

Writes figures/lammps/lammps_crosscheck.json and .png (or gamma45_compaction.*);
the runs are kept in figures/lammps/runs/ (git-ignored), so an interrupted run
resumes::

    python lammps_crosscheck.py            # 2 beds (about 20 min on 2 free cores)
    python lammps_crosscheck.py --full     # 4 beds, 200-cycle conditioning, 100-cycle runs
    python lammps_crosscheck.py --workers 1
    python lammps_crosscheck.py --investigate   # the Gamma = 4.5 case (about 15 min)
    python lammps_crosscheck.py --estimate      # the cost, nothing run

Exits quietly (status 0) when LAMMPS is not on the PATH.
"""
from __future__ import annotations

import argparse
import json
import sys
import time

import matplotlib.pyplot as plt
from _common import HERE, save

import dem
from dem.studies import CompactionCrossCheck, LammpsCrossCheck

OUT = HERE / "lammps"
RUNS = OUT / "runs"
GAMMAS = (2.0, 3.0, 4.0, 4.5)
DEFAULT = {"seeds": 2, "precondition": [20, 20, 100, 100], "cycles": [30, 30, 40, 40],
           "transient": 5}
FULL = {"seeds": 4, "precondition": [40, 40, 200, 200], "cycles": [60, 60, 100, 100],
        "transient": 10}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="4 beds, longer runs")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seeds", type=int, default=None, help="number of initial beds")
    ap.add_argument("--investigate", action="store_true",
                    help="the Gamma = 4.5 case: long flight against the bed's compaction, "
                         "120 cycles from 2 settled beds (LAMMPS, dem, LAMMPS with dem's "
                         "former implicit tangential dashpot)")
    ap.add_argument("--estimate", action="store_true", help="print the cost and stop")
    a = ap.parse_args()
    scene = dem.Scene.preset("table_2_3")
    cfg = dict(FULL if a.full else DEFAULT)
    seeds = tuple(range(a.seeds or (2 if a.investigate else cfg["seeds"])))
    if a.investigate:
        study: dem.studies.base.Study = CompactionCrossCheck(scene, gammas=[4.5], seeds=seeds,
                                                              cycles=120)
        store, name = RUNS / "compaction", "gamma45_compaction"
    else:
        study = LammpsCrossCheck(scene, gammas=GAMMAS, seeds=seeds, cycles=cfg["cycles"],
                                 precondition=cfg["precondition"], transient=cfg["transient"])
        store, name = RUNS / ("full" if a.full else "default"), "lammps_crosscheck"
    print(study.estimate(workers=a.workers))
    if a.estimate:
        return 0
    if dem.lammps.find_lammps() is None:
        print("lammps_crosscheck: LAMMPS (lmp) is not on the PATH; skipped")
        return 0
    RUNS.mkdir(parents=True, exist_ok=True)
    (OUT / ".gitignore").write_text("runs/\n")
    t0 = time.perf_counter()
    result = study.run(store, workers=a.workers, threads=1)
    summary = result.summary()
    if not a.investigate:
        summary["settings"] = {**result.params, "lammps": dem.lammps.find_lammps(),
                               "full": a.full}
        summary["settings"].pop("scene")
    summary["seconds"] = time.perf_counter() - t0
    path = OUT / f"{name}.json"
    path.write_text(json.dumps(summary, indent=1, default=str) + "\n")
    print(f"wrote {path.relative_to(HERE.parent)}")
    if a.investigate:
        axes = dem.plot.plot_compaction(summary)
    else:
        axes = dem.plot.plot_crosscheck(summary)
    axes[0].figure.tight_layout()
    save(axes[0].figure, f"lammps/{name}.png")
    plt.close("all")
    return 0


if __name__ == "__main__":
    sys.exit(main())
