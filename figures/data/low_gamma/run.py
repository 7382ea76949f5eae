"""Issue 29.1: fig 3.8's low-Gamma column (side-wall convection for all Gamma > 1,
a mound for 1.0 < Gamma < 1.6) with the wall friction Table 3.1 prints (mu_pw =
0.1) and with the mu = 1.0 of Appendix II, over long runs (fig 5.1 averaged
800 cycles). ``--bed small``: Table 3.1 at W/d = 40, h0/d = 10 (a pilot, 400
discs); ``--bed thesis``: Table 3.1 itself (W/d = 100, h0/d = 20, 2000 discs).
``--mu-pw`` (default 0.1 and 1.0), ``--gammas`` (default 1.2 1.6; the issue's
plan: 0.8-2.0 every 0.2), ``--seeds`` (default 0), ``--cycles`` (default 400,
40 of transient)::

    nice -n 10 python figures/data/low_gamma/run.py --bed small --store figures/data/low_gamma/small

The committed store of the small bed is ``figures/data/low_gamma/small/``
(the sweep tables; the series, 6-12 MB a run, are git-ignored), so a rerun
there runs only what is missing. It
writes ``figures/data/low_gamma/phase_map_<bed>_mu<mu_pw>.json`` (the result:
table and params, :meth:`dem.studies.PhaseMapResult.save`) and
``summary_<bed>.json`` (each mu_pw's summary beside fig 3.8's ranges, and each
run's wall-convection rate Delta y_w with its error and mound height).
"""
from __future__ import annotations

import argparse
import json
import pathlib

import dem

HERE = pathlib.Path(__file__).resolve().parent
BEDS = {"small": dict(width_d=40, h0_d=10), "thesis": {}}
#: each run's columns the summary keeps (the evidence for convection and the mound)
COLUMNS = ("gamma", "seed", "convection", "mound", "ev_dy_w", "ev_dy_w_error", "ev_dy_w_floor",
           "ev_mound_height", "mean_flight", "seconds")


def study(bed: str, mu_pw: float, seeds=(0,), gammas=(1.2, 1.6), cycles: float = 400,
          transient: float = 40) -> dem.studies.PhaseMap:
    """The Table 3.1 bed of ``bed`` with side walls of friction ``mu_pw``."""
    scene = dem.Scene.preset("table_3_1", mu_pw=mu_pw, **BEDS[bed])
    return dem.studies.PhaseMap(scene, gammas=list(gammas), seeds=tuple(seeds), cycles=cycles,
                                transient=transient)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bed", choices=tuple(BEDS), default="small")
    ap.add_argument("--store", required=True, help="run store (one folder a mu_pw inside)")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--mu-pw", type=float, nargs="+", default=[0.1, 1.0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--gammas", type=float, nargs="+", default=[1.2, 1.6])
    ap.add_argument("--cycles", type=float, default=400)
    ap.add_argument("--transient", type=float, default=40)
    ap.add_argument("--estimate", action="store_true", help="print the cost and stop")
    ap.add_argument("--summary-only", action="store_true",
                    help="run nothing: the outputs from the runs already in the store")
    args = ap.parse_args()
    studies = {mu: study(args.bed, mu, args.seeds, args.gammas, args.cycles, args.transient)
               for mu in args.mu_pw}
    for mu, st in studies.items():
        store = pathlib.Path(args.store) / f"mu{mu:g}"
        print(f"mu_pw = {mu:g}: {st.estimate(workers=args.workers, store=store)}", flush=True)
    if args.estimate:
        return
    out = {"bed": args.bed, "cycles": args.cycles, "transient": args.transient, "by_mu_pw": {}}
    for mu, st in studies.items():
        store = pathlib.Path(args.store) / f"mu{mu:g}"
        res = st.collect(store) if args.summary_only else st.run(store=store, workers=args.workers)
        res.save(HERE / f"phase_map_{args.bed}_mu{mu:g}.json")
        t = res.table
        out["by_mu_pw"][f"{mu:g}"] = {
            "summary": res.summary(),
            "runs": t[[c for c in COLUMNS if c in t]].to_dict(orient="records")}
    (HERE / f"summary_{args.bed}.json").write_text(json.dumps(out, indent=1, default=float) + "\n")
    for mu, block in out["by_mu_pw"].items():
        for r in block["runs"]:
            print(f"mu_pw {mu}: Gamma {r['gamma']:.1f} seed {r['seed']}: "
                  f"convection {r.get('convection')} mound {r.get('mound')}")


if __name__ == "__main__":
    main()
