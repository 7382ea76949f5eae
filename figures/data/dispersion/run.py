"""Issue 29.5: the Table 6.1 bed (W/d = 200, h0/d = 15, the bed of
``fig_dem_waves.py``'s frequency block) at Gamma = 3 and f = 8, 9, 10 Hz,
``--cycles`` (default 100) with 20 of transient (80 recorded, the issue's
minimum), seeds ``--seeds``; the series files kept in the store so the
surface-wave detector can be applied again without rerunning::

    nice -n 10 python figures/data/dispersion/run.py --seeds 0 \
        --store figures/data/dispersion/store

``--estimate`` prints the plan's cost and runs nothing (``--seeds 0 1 2``: the
issue's plan).
"""
from __future__ import annotations

import argparse
import pathlib

import dem

HERE = pathlib.Path(__file__).resolve().parent
FREQUENCIES = (8.0, 9.0, 10.0)


def study(seeds=(0,), cycles: int = 100, transient: int = 20,
          frequencies=FREQUENCIES) -> dem.studies.StandingWaves:
    bed = dem.Scene.preset("table_6_1", width_d=200, h0_d=15)
    return dem.studies.StandingWaves(bed, gammas=[3.0], frequencies=list(frequencies),
                                     seeds=tuple(seeds), cycles=cycles, transient=transient)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", default=str(HERE / "store"))
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--cycles", type=int, default=100)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--estimate", action="store_true")
    args = ap.parse_args()
    st = study(args.seeds, args.cycles)
    print(st.estimate(workers=args.workers), flush=True)
    if args.estimate:
        return
    res = st.run(store=args.store, workers=args.workers, threads=1)
    print(res.table[["frequency", "seed", "seconds", "error"]].to_string(), flush=True)


if __name__ == "__main__":
    main()
