"""Deep-bed flight-time sweeps (Table 3.1 scene): Gamma from 1.2 to 7 in
steps of 0.2 at h0/d = 10, 20, 40, three seeds each, against the inelastic
ball of bounceball, through :class:`dem.studies.FlightsAgainstMap`. The runs
go to one store, ``figures/data/deep`` (resumable: an interrupted run
continues where it stopped; a finished run is read back, not rerun); each
bed's per-Gamma summary to ``figures/data/deep_h<h0>[_w<W/d>]_summary.csv``.

The phase map uses a container narrowed from the thesis's W/d = 100 to
W/d = 40 (about 30 minutes on two cores for the three depths); h0/d = 20 is
also run at the full W/d = 100 (2000 particles, about 20 minutes), the
fig 7.4 overlay's main curve. The committed runs were made on 2026-12-25
with the centred tangential spring (code 44d6671 / 313d222, the same engine);
the earlier ones (``dem.compare`` at b4151c3, code f9413bc / cae2d67, before
the fix) are kept in ``figures/data/deep_f9413bc`` for ``--against``.

Run: ``make figures-dem`` (all DEM figures) or
``python figures/dem_deep_sweep.py [--depths 20] [--width 40] [--estimate]``;
``--store DIR --summaries DIR --against OLD`` reruns into a new store and says what
moved against the older one (issue 30).
"""
from __future__ import annotations

import argparse
import json
import pathlib
import time

import numpy as np

import dem
from dem.studies import FlightsAgainstMap

HERE = pathlib.Path(__file__).resolve().parent
STORE = HERE / "data" / "deep"
GAMMAS = np.round(np.arange(1.2, 7.01, 0.2), 2)


def study_of(h0: float, width_d: float, seeds=(0, 1, 2), cycles: float = 20,
             transient: float = 6) -> FlightsAgainstMap:
    """The sweep of one bed: the Table 3.1 bed sized W/d x h0/d by Scene.preset."""
    return FlightsAgainstMap(dem.Scene.preset("table_3_1", width_d=width_d, h0_d=h0),
                             gammas=GAMMAS, seeds=seeds, cycles=cycles, transient=transient)


def stem(h0: float, width_d: float = 40) -> str:
    """The name of a bed's summary CSV (W/d = 40 unmarked)."""
    return f"deep_h{h0:g}" + ("" if width_d == 40 else f"_w{width_d:g}")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--depths", type=int, nargs="+", default=[20, 10, 40])
    ap.add_argument("--width", type=int, nargs="+", default=[40],
                    help="W/d values (each depth is run at each)")
    ap.add_argument("--full-width", action="store_true",
                    help="also run h0/d = 20 at the thesis's W/d = 100")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--cycles", type=float, default=20)
    ap.add_argument("--transient", type=float, default=6)
    ap.add_argument("--workers", type=int, default=None,
                    help="processes (default: one per core)")
    ap.add_argument("--estimate", action="store_true", help="print the cost and run nothing")
    ap.add_argument("--store", default=str(STORE), help="run store (a new folder reruns all)")
    ap.add_argument("--summaries", default=str(HERE / "data"), help="folder of the summary CSVs")
    ap.add_argument("--against", help="an older store of the same plans: what moved, to "
                    "<summaries>/deep_shift.json (FlightsResult.shift_from)")
    a = ap.parse_args()
    summaries, shifts = pathlib.Path(a.summaries), {}
    summaries.mkdir(parents=True, exist_ok=True)
    runs = [(h0, w) for w in a.width for h0 in a.depths]
    if a.full_width and (20, 100) not in runs:
        runs.append((20, 100))
    for h0, w in runs:
        study = study_of(h0, w, range(a.seeds), a.cycles, a.transient)
        print(f"h0/d = {h0}, W/d = {w}: {study.estimate(workers=a.workers, store=a.store)}",
              flush=True)
        if a.estimate:
            continue
        t = time.perf_counter()
        res = study.run(a.store, workers=a.workers, threads=1)
        res.comparison().summary.to_csv(summaries / f"{stem(h0, w)}_summary.csv", index=False)
        print(f"h0/d = {h0}, W/d = {w}: {len(res.table)} runs, "
              f"{time.perf_counter() - t:.0f} s", flush=True)
        if a.against:
            d = res.shift_from(study.collect(a.against))
            shifts[stem(h0, w)] = {**d, "table": d["table"].to_dict(orient="records")}
    if shifts:
        (summaries / "deep_shift.json").write_text(json.dumps(
            {"before": a.against, "after": a.store, **shifts}, indent=1, default=float) + "\n")


if __name__ == "__main__":
    main()
