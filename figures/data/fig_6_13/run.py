"""Issue 29.6: fig 6.13, round f/2 waves at 25 Hz and cusped ones at 10 Hz
(dem.studies.StandingWaves; the shapes by dem.waves.wave_shape).

The bed of the caption: Gamma = 2.0, W/d = 200, h0/d = 40 (N = 8000), the
Table 6.1 contact model (periodic, e_pp = 0.5, frictionless; the caption says
"table 5.2", see the validation page), 140 cycles of which the last 100 are
recorded (the surface profile once a cycle at phase 0)::

    nice -n 10 python figures/data/fig_6_13/run.py --estimate
    nice -n 10 python figures/data/fig_6_13/run.py --seeds 0
    nice -n 10 python figures/data/fig_6_13/run.py --seeds 0 1 2
    python figures/data/fig_6_13/run.py --seeds 0 1 2 --collect    # re-derive, no run

The store is figures/data/fig_6_13/runs/ (runs.parquet committed, series/
git-ignored); the study's result (table, params, summary) goes to
fig_6_13.json and the shapes to shapes.json: per run the numbers of
dem.waves.wave_shape (cusp index and error, asymmetry, n, the aligned profile and
the two extreme surfaces, in d), per frequency the seeds beside the thesis's
shape (dem.studies.waves.shape_summary), and the cost measured against the
estimate.
"""
from __future__ import annotations

import argparse
import json
import pathlib

import dem
from dem.studies import waves as waves_study

HERE = pathlib.Path(__file__).resolve().parent
STORE = HERE / "runs"
FREQUENCIES = [25.0, 10.0]        # fig 6.13: round (top) at 25 Hz, cusped (bottom) at 10 Hz


def study(seeds, frequencies=FREQUENCIES) -> dem.studies.StandingWaves:
    """The plan of fig 6.13 for ``seeds``."""
    bed = dem.Scene.preset("table_6_1", width_d=200, h0_d=40)
    return dem.studies.StandingWaves(bed, gammas=[2.0], frequencies=list(frequencies),
                                     seeds=tuple(seeds), cycles=140, transient=40)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--estimate", action="store_true", help="print the cost only")
    ap.add_argument("--collect", action="store_true", help="re-derive from the store, no run")
    args = ap.parse_args()
    st = study(args.seeds)
    print(st.estimate(workers=args.workers, store=STORE), flush=True)
    if args.estimate:
        return
    res = st.collect(STORE) if args.collect else st.run(store=STORE, workers=args.workers,
                                                        threads=1)
    res.save(HERE / "fig_6_13.json")
    shapes = res.wave_shapes()
    t = res.ok
    est = {f: study([0], [f]).estimate(workers=1).core_seconds / 3600.0 for f in FREQUENCIES}
    cost = [{"frequency": float(r["frequency"]), "seed": int(r["seed"]),
             "particle_steps": float(r["particle_steps"]),
             "core_hours": float(r["seconds"]) / 3600.0,
             "estimated_core_hours": est[float(r["frequency"])]} for _, r in t.iterrows()]
    out = {"shapes": shapes, "by_frequency": waves_study.shape_summary(shapes),
           "calibration": {"threshold": dem.waves.CUSP_INDEX, "orders": dem.waves.SHAPE_ORDERS,
                           "min_snr": dem.waves.SHAPE_SNR,
                           "min_margin": dem.waves.SHAPE_MARGIN},
           "cost": cost}
    (HERE / "shapes.json").write_text(json.dumps(out, indent=1) + "\n")
    for f, v in out["by_frequency"].items():
        print(f, v["labels"], v["cusp_index"], v["cusp_index_error"], v["verdict"], flush=True)


if __name__ == "__main__":
    main()
