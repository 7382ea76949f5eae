"""Issue 29.1: fig 3.8's low-Gamma column (side-wall convection for all Gamma > 1,
a mound for 1.0 < Gamma < 1.6) with the wall friction Table 3.1 prints (mu_pw =
0.1) and with the mu = 1.0 of Appendix II, over long runs (fig 5.1 averaged
800 cycles). ``--bed small``: Table 3.1 at W/d = 40, h0/d = 10 (a pilot, 400
discs); ``--bed thesis``: Table 3.1 itself (W/d = 100, h0/d = 20, 2000 discs).
``--mu-pw`` (default 0.1 and 1.0), ``--gammas`` (default 1.2 1.6; the issue's
plan: 0.8-2.0 every 0.2), ``--seeds`` (default 0), ``--more-seeds`` run at the
``--more-gammas`` only (the issue: 3 seeds at 1.2 and 1.6), ``--cycles``
(default 400, 40 of transient)::

    nice -n 10 python figures/data/low_gamma/run.py --bed small --store figures/data/low_gamma/small \
        --gammas 0.8 1.0 1.2 1.4 1.6 1.8 2.0 --more-seeds 1 2 --more-gammas 1.2 1.6

The committed store of the small bed is ``figures/data/low_gamma/small/``
(the sweep tables; the series, 6-12 MB a run, are git-ignored), so a rerun
there runs only what is missing. It
writes ``figures/data/low_gamma/phase_map_<bed>_mu<mu_pw>.json`` (the result:
table and params, :meth:`dem.studies.PhaseMapResult.save`; the two plans' runs
in one table) and ``summary_<bed>.json`` (each mu_pw's summary beside fig 3.8's
ranges, each run's wall-convection rate Delta y_w with its error and mound
height, and per Gamma the seeds' mean Delta y_w with its spread; the blocks of
a mu_pw not in ``--mu-pw`` this time are kept from the file).
"""
from __future__ import annotations

import argparse
import json
import pathlib

import pandas as pd

import dem

HERE = pathlib.Path(__file__).resolve().parent
BEDS = {"small": dict(width_d=40, h0_d=10), "thesis": {}}
#: the runs that isolate why Table 3.1 does not convect at low Gamma: Table 3.1
#: and Table 5.2 (which does, figures/dem_ch5.json's onset) differ only in the
#: particle friction mu_pp (0.1 against 1.0) and the wall's tangential spring
#: ks_pw / kn_pw (1.0 against 0.1); ``--variant`` takes Table 3.1 with one or
#: both of Table 5.2's values (``table_5_2``: the preset itself, its mu_pw = 1.0)
VARIANTS = {"table_3_1": ("table_3_1", {}), "mu_pp1": ("table_3_1", dict(mu_pp=1.0)),
            "ks_pw": ("table_3_1", dict(ks_ratio_pw=0.1)), "table_5_2": ("table_5_2", {})}
#: each run's columns the summary keeps (the evidence for convection and the mound)
COLUMNS = ("gamma", "seed", "convection", "mound", "ev_dy_w", "ev_dy_w_error", "ev_dy_w_floor",
           "ev_mound_height", "mean_flight", "seconds")


def study(bed: str, mu_pw: float, seeds=(0,), gammas=(1.2, 1.6), cycles: float = 400,
          transient: float = 40, variant: str = "table_3_1") -> dem.studies.PhaseMap:
    """The Table 3.1 bed of ``bed`` (or its ``variant``, :data:`VARIANTS`) with
    side walls of friction ``mu_pw``."""
    preset, changes = VARIANTS[variant]
    scene = dem.Scene.preset(preset, **{**BEDS[bed], **changes, "mu_pw": mu_pw})
    return dem.studies.PhaseMap(scene, gammas=list(gammas), seeds=tuple(seeds), cycles=cycles,
                                transient=transient)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bed", choices=tuple(BEDS), default="small")
    ap.add_argument("--variant", choices=tuple(VARIANTS), default="table_3_1",
                    help="Table 3.1 with Table 5.2's mu_pp, ks_pw or both (store, outputs "
                         "named <bed>_<variant>)")
    ap.add_argument("--store", required=True, help="run store (one folder a mu_pw inside)")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--mu-pw", type=float, nargs="+", default=[0.1, 1.0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--gammas", type=float, nargs="+", default=[1.2, 1.6])
    ap.add_argument("--more-seeds", type=int, nargs="*", default=[],
                    help="seeds run at --more-gammas only")
    ap.add_argument("--more-gammas", type=float, nargs="*", default=[])
    ap.add_argument("--cycles", type=int, default=400)
    ap.add_argument("--transient", type=int, default=40)
    ap.add_argument("--estimate", action="store_true", help="print the cost and stop")
    ap.add_argument("--summary-only", action="store_true",
                    help="run nothing: the outputs from the runs already in the store")
    args = ap.parse_args()
    if bool(args.more_seeds) != bool(args.more_gammas):
        ap.error("--more-seeds and --more-gammas go together")
    tag = args.bed if args.variant == "table_3_1" else f"{args.bed}_{args.variant}"
    plans = {mu: [study(args.bed, mu, args.seeds, args.gammas, args.cycles, args.transient,
                        args.variant)]
             + ([study(args.bed, mu, args.more_seeds, args.more_gammas, args.cycles,
                       args.transient, args.variant)] if args.more_seeds else [])
             for mu in args.mu_pw}
    for mu, sts in plans.items():
        store = pathlib.Path(args.store) / f"mu{mu:g}"
        for st in sts:
            print(f"mu_pw = {mu:g}: {st.estimate(workers=args.workers, store=store)}", flush=True)
    if args.estimate:
        return
    out = {"bed": args.bed, "variant": args.variant, "cycles": args.cycles,
           "transient": args.transient, "by_mu_pw": {}}
    for mu, sts in plans.items():
        store = pathlib.Path(args.store) / f"mu{mu:g}"
        parts = [st.collect(store) if args.summary_only else
                 st.run(store=store, workers=args.workers) for st in sts]
        table = pd.concat([r.table for r in parts], ignore_index=True)
        res = dem.studies.PhaseMapResult(table, parts[0].params)
        res.save(HERE / f"phase_map_{tag}_mu{mu:g}.json")
        t = res.table
        out["by_mu_pw"][f"{mu:g}"] = {
            "summary": res.summary(),
            "runs": t[[c for c in COLUMNS if c in t]].to_dict(orient="records"),
            "by_gamma": by_gamma(t)}
    old = HERE / f"summary_{tag}.json"
    if old.exists():         # keep the other mu_pw's blocks of the same bed and plan (read now,
        prev = json.loads(old.read_text())           # after the runs: a concurrent run's too)
        if all(prev.get(k) == out[k] for k in ("bed", "variant", "cycles", "transient")):
            for k, v in prev.get("by_mu_pw", {}).items():
                out["by_mu_pw"].setdefault(k, v)
    out["by_mu_pw"] = dict(sorted(out["by_mu_pw"].items(), key=lambda kv: float(kv[0])))
    old.write_text(json.dumps(out, indent=1, default=float) + "\n")
    for mu, block in out["by_mu_pw"].items():
        for r in block["runs"]:
            print(f"mu_pw {mu}: Gamma {r['gamma']:.1f} seed {r['seed']}: "
                  f"convection {r.get('convection')} mound {r.get('mound')}")


def by_gamma(table: pd.DataFrame) -> list[dict]:
    """Per Gamma: the seeds, how many show convection and a mound, and the mean
    wall indicator Delta y_w (3.3) over seeds with its standard error (the spread
    over seeds; one seed: that run's own error) [m a cycle]."""
    rows = []
    for gamma, grp in table.groupby("gamma"):
        dy = grp["ev_dy_w"].to_numpy(float)
        err = (float(dy.std(ddof=1) / len(dy) ** 0.5) if len(dy) > 1
               else float(grp["ev_dy_w_error"].iloc[0]))
        rows.append({"gamma": float(gamma), "seeds": sorted(int(s) for s in grp["seed"]),
                     "convection": int(grp["convection"].astype(bool).sum()),
                     "mound": int(grp["mound"].astype(bool).sum()),
                     "dy_w_mean": float(dy.mean()), "dy_w_error": err})
    return rows


if __name__ == "__main__":
    main()
