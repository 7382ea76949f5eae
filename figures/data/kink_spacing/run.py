"""Issue 29.4: kinks by the experiments' protocol (dem.studies.KinkSpacing).

``--plan table_7_1``: Table 7.1's bed (W/d = 200, h0/d = 40, 25 Hz) at its own
Gamma = 6.0 from a seeded start (two sections out of phase, 12 cycles at 6.0
from the flat bed), 24 cycles, kinks over the last 8 (fig 7.5: two kinks);
``--plan ramp``: one descending ramp, Gamma 7.0 -> 4.0 in 0.2 steps of 20
cycles, on the Table 7.1 bed at the experiments' 30 Hz, W/d = 400, h0/d =
``--depth`` (default 10), seeded with ``--sections`` (default 16: l = 25 d);
``--plan depths``: no runs; the three depths' ramps (h0/d 10, 20, 40 seeded
with 16, 8, 4 sections, as many as were run) joined into ``depths.json`` and
drawn in ``depths.png`` (fig 7.2: h0/l against Gamma, one colour a depth,
with each depth's own fit in the summary's ``fit_by_depth``);
``--plan full``: the issue's whole plan (three depths 10/20/40 seeded with 16,
8, 4 sections, 3 seeds, every ramp to Gamma = 4.0, and Table 7.1 with 3
seeds), for ``--estimate`` only unless asked::

    nice -n 10 python figures/data/kink_spacing/run.py --plan table_7_1 --seeds 0 1 2
    nice -n 10 python figures/data/kink_spacing/run.py --plan ramp --seeds 0

Each plan keeps its store in figures/data/kink_spacing/<plan>/ (runs.parquet
committed; series/ git-ignored) and writes <plan>.json (the result: table,
params, summary) beside this script.
"""
from __future__ import annotations

import argparse
import pathlib

import matplotlib
import numpy as np

import dem

matplotlib.use("Agg")

HERE = pathlib.Path(__file__).resolve().parent
RAMP = [round(float(g), 1) for g in np.arange(7.0, 3.99, -0.2)]
DEPTHS = (("ramp_w400_h10_s16", 10), ("ramp_w400_h20_s8", 20), ("ramp_w400_h40_s4", 40))


def depths() -> None:
    """Join the depths' saved ramps into depths.json / depths.png."""
    import matplotlib.pyplot as plt
    parts = [dem.studies.KinkSpacingResult.load(HERE / f"{n}.json") for n, _ in DEPTHS
             if (HERE / f"{n}.json").exists()]
    res = dem.studies.KinkSpacingResult.combine(parts)
    res.save(HERE / "depths.json")
    s = res.summary()
    print("all depths", s["n_events"], s["fit"], flush=True)
    for h, f in s["fit_by_depth"].items():
        print(f"h0/d {h}: n {f['n']} slope {f['slope']} +- {f['slope_se']}, zero at "
              f"{f['gamma_at_zero']} +- {f['gamma_at_zero_se']}", flush=True)
    fig, ax = plt.subplots(figsize=(5, 3.6))
    res.plot(ax)
    ax.set_title("kinks vanish (W/d 400, 30 Hz): h$_0$/l against $\\Gamma$", fontsize=9)
    fig.tight_layout()
    fig.savefig(HERE / "depths.png", dpi=120)


def studies(plan: str, seeds, depth: float = 10, sections: int = 16) -> dict:
    """The plan's studies by store name."""
    t71 = dem.studies.KinkSpacing(dem.Scene.preset("table_7_1"), gammas=[6.0], seeds=seeds,
                                  sections=(2,), cycles=24, record=8)
    if plan == "table_7_1":
        return {"table_7_1": t71}
    bed = dem.Scene.preset("table_7_1", width_d=400, h0_d=depth, frequency=30.0)
    if plan == "ramp":
        return {f"ramp_w400_h{depth:g}_s{sections}": dem.studies.KinkSpacing(
            bed, gammas=RAMP, seeds=seeds, sections=(sections,), cycles=20, record=8)}
    # the seeded l = 2.5 h0 (h0/l = 0.4, the most kinks the h0/d = 10 ramp kept at 7.0 was
    # half of that): 16, 8, 4 sections at h0/d = 10, 20, 40 in the 400 d bed
    full = {f"full_h{h}": dem.studies.KinkSpacing(
        bed, gammas=RAMP, seeds=(0, 1, 2), sections=(n,), cycles=20, record=8, depths=(h,),
        stop_when_gone=False) for h, n in ((10, 16), (20, 8), (40, 4))}
    return {**full, "full_table_7_1": dem.studies.KinkSpacing(
        dem.Scene.preset("table_7_1"), gammas=[6.0], seeds=(0, 1, 2), sections=(2,),
        cycles=24, record=8)}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plan", choices=("table_7_1", "ramp", "depths", "full"), required=True)
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--depth", type=float, default=10.0)
    ap.add_argument("--sections", type=int, default=16)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--estimate", action="store_true", help="print the cost only")
    args = ap.parse_args()
    if args.plan == "depths":
        return depths()
    for name, st in studies(args.plan, tuple(args.seeds), args.depth, args.sections).items():
        print(f"{name}: {st.estimate(workers=args.workers)}", flush=True)
        if args.estimate:
            continue
        res = st.run(store=HERE / name, workers=args.workers, threads=1)
        res.save(HERE / f"{name}.json")
        s = res.summary()
        print(name, s["n_events"], s["fit"], flush=True)
        for b in s["beds"].values():
            print(b["kinks_by_gamma"], b["events"], flush=True)


if __name__ == "__main__":
    main()
