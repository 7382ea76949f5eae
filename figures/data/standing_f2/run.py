"""Issue 29.2: the spectral f/2 range against the standing f/2 wave's. ``--bed
small``: a small deep bed (Table 3.1, W/d = 40, h0/d = 10, seed 0, Gamma =
2.0-6.8 every 0.4; 13 runs, about 0.1 core-hour); ``--bed thesis``: the Table
3.1 bed itself (W/d = 100, h0/d = 20, seed 0) at Gamma = 4.4, 5.2, 6.0, where
its spectral f/2 flag stays on above Gamma'_1 (3 runs, about 0.1 core-hour);
``--bed depth_h10`` / ``depth_h20`` / ``depth_h40``: the Table 3.1 bed at W/d =
100 and h0/d = 10, 20, 40 over the small bed's Gammas (issue 29.3: 13 runs a
seed, about 0.25, 0.5 and 1 core-hour a seed); 60 cycles with 20 of transient;
``--seeds`` (default 0)::

    nice -n 10 python figures/data/standing_f2/run.py --bed small --seeds 0 1 2 \
        --store runs/standing_f2_small

writes ``figures/data/standing_f2/phase_map_<bed>.json`` (the result: table and
params, :meth:`dem.studies.PhaseMapResult.save`) and ``summary_<bed>.json`` (its
summary with ``f2_signals``). The standing-wave columns are derived again from
the store's series files (:meth:`dem.studies.PhaseMapResult.with_standing_waves`),
so a store recorded before the detector gives the same numbers.
"""
from __future__ import annotations

import argparse
import json
import pathlib

import numpy as np

import dem

HERE = pathlib.Path(__file__).resolve().parent


def study(bed: str, seeds=(0,), gammas=None) -> dem.studies.PhaseMap:
    full_range = [round(g, 1) for g in np.arange(2.0, 7.01, 0.4)]
    if bed == "small":
        scene, gammas_of_bed = dem.Scene.preset("table_3_1", width_d=40, h0_d=10), full_range
    elif bed.startswith("depth_h"):       # issue 29.3: W/d = 100 at h0/d = 10, 20, 40
        scene = dem.Scene.preset("table_3_1", width_d=100, h0_d=int(bed[len("depth_h"):]))
        gammas_of_bed = full_range
    else:
        scene, gammas_of_bed = dem.Scene.preset("table_3_1"), [4.4, 5.2, 6.0]
    gammas = gammas_of_bed if gammas is None else gammas
    return dem.studies.PhaseMap(scene, gammas=gammas, seeds=tuple(seeds), cycles=60, transient=20)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bed", choices=("small", "thesis", "depth_h10", "depth_h20", "depth_h40"),
                    default="small")
    ap.add_argument("--store", required=True, help="run store (series files kept there)")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0],
                    help="seeds (default 0; the committed small bed ran 0 1 2)")
    ap.add_argument("--gammas", type=float, nargs="+", default=None,
                    help="Gammas in place of the bed's own (the committed thesis bed: "
                         "2.0 2.4 2.8 3.2 3.6 4.0 4.4 5.2 6.0)")
    args = ap.parse_args()
    st = study(args.bed, args.seeds, args.gammas)
    print(st.estimate(workers=args.workers), flush=True)
    res = st.run(store=args.store, workers=args.workers).with_standing_waves().with_harmonic_waves()
    res.save(HERE / f"phase_map_{args.bed}.json")
    summary = res.summary()
    (HERE / f"summary_{args.bed}.json").write_text(json.dumps(summary, indent=1) + "\n")
    both = summary["f2_signals"]
    print("spectral f/2:", both["spectral"]["onset"], "-", both["spectral"]["end"],
          "| standing f/2:", both["standing"]["onset"], "-", both["standing"]["end"],
          "| Gamma'_1:", both["gamma1_prime"])
    f4 = summary["f4_signals"]
    print("spectral f/4 from:", (f4["spectral"] or {}).get("onset"), "| standing f/4 from:",
          f4["standing"]["onset"], "| period doubling:", (f4["period_doubling"] or {}).get("onset"),
          "-", (f4["period_doubling"] or {}).get("end"), "| Gamma*_1:", f4["gamma1_star"])


if __name__ == "__main__":
    main()
