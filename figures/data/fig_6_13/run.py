"""Issue 29.6: fig 6.13, round f/2 waves at 25 Hz and cusped ones at 10 Hz
(dem.studies.StandingWaves; the shapes by dem.waves.wave_shape).

The bed of the caption: Gamma = 2.0, W/d = 200, h0/d = 40 (N = 8000), 140
cycles of which the last 100 are recorded (the surface profile once a cycle at
phase 0). ``--bed table_6_1`` (default) takes the contact model of the
chapter's other simulations (Table 6.1: periodic, e_pp = 0.5, frictionless);
the caption itself says "The remainder of the simulation parameters are given
in table 5.2" (side walls, e_pp = 0.8, mu = 1): ``--bed table_5_2``::

    nice -n 10 python figures/data/fig_6_13/run.py --estimate
    nice -n 10 python figures/data/fig_6_13/run.py --seeds 0
    nice -n 10 python figures/data/fig_6_13/run.py --seeds 1 2 --frequencies 25
    python figures/data/fig_6_13/run.py --seeds 0 1 2 --collect    # re-derive, no run
    python figures/data/fig_6_13/run.py --plot       # fig_6_13.png from shapes.json
    nice -n 10 python figures/data/fig_6_13/run.py --bed table_5_2 --seeds 0

The store is figures/data/fig_6_13/runs/ (runs_table_5_2/ for Table 5.2;
runs.parquet committed, series/ git-ignored); the study's result (table,
params, summary) goes to fig_6_13.json (fig_6_13_table_5_2.json) and the
shapes to shapes.json (shapes_table_5_2.json): per run the numbers of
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
FREQUENCIES = [25.0, 10.0]        # fig 6.13: round (top) at 25 Hz, cusped (bottom) at 10 Hz


BEDS = ("table_6_1", "table_5_2")


def study(seeds, frequencies=FREQUENCIES, bed: str = "table_6_1") -> dem.studies.StandingWaves:
    """The plan of fig 6.13 for ``seeds`` on the contact model of ``bed``."""
    bed = dem.Scene.preset(bed, width_d=200, h0_d=40)
    return dem.studies.StandingWaves(bed, gammas=[2.0], frequencies=list(frequencies),
                                     seeds=tuple(seeds), cycles=140, transient=40)


def plot(source: pathlib.Path, target: pathlib.Path) -> None:
    """Fig 6.13 (dem.plot.plot_wave_shapes) from the committed shapes JSON."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    shapes = [s for s in json.loads(source.read_text())["shapes"] if s.get("surface_d")]
    axes = dem.plot.plot_wave_shapes(shapes)
    fig = axes.flat[0].figure
    fig.suptitle("fig 6.13: f/2 waves at Gamma = 2.0, W/d = 200, h0/d = 40", fontsize=9)
    fig.tight_layout()
    fig.savefig(target, dpi=120, bbox_inches="tight", metadata={"Software": None})
    plt.close(fig)
    print(f"wrote {target.name}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--bed", choices=BEDS, default="table_6_1")
    ap.add_argument("--frequencies", type=float, nargs="+", default=FREQUENCIES,
                    help="run these only (the shapes: every run of --seeds in the store)")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--estimate", action="store_true", help="print the cost only")
    ap.add_argument("--collect", action="store_true", help="re-derive from the store, no run")
    ap.add_argument("--plot", action="store_true", help="draw fig_6_13.png from shapes.json")
    args = ap.parse_args()
    tag = "" if args.bed == "table_6_1" else f"_{args.bed}"
    if args.plot:
        plot(HERE / f"shapes{tag}.json", HERE / f"fig_6_13{tag}.png")
        return
    store = HERE / f"runs{tag}"
    st = study(args.seeds, bed=args.bed)
    todo = study(args.seeds, args.frequencies, args.bed)
    print(todo.estimate(workers=args.workers, store=store), flush=True)
    if args.estimate:
        return
    if not args.collect:
        todo.run(store=store, workers=args.workers, threads=1)
    res = st.collect(store)
    res.save(HERE / f"fig_6_13{tag}.json")
    shapes = res.wave_shapes()
    t = res.ok
    est = {f: study([0], [f], args.bed).estimate(workers=1).core_seconds / 3600.0
           for f in FREQUENCIES}
    cost = [{"frequency": float(r["frequency"]), "seed": int(r["seed"]),
             "particle_steps": float(r["particle_steps"]),
             "wall_hours": float(r["seconds"]) / 3600.0,     # one worker, nice 10, busy machine
             "estimated_core_hours": est[float(r["frequency"])]} for _, r in t.iterrows()]
    out = {"shapes": shapes, "by_frequency": waves_study.shape_summary(shapes),
           "calibration": {"threshold": dem.waves.CUSP_INDEX, "orders": dem.waves.SHAPE_ORDERS,
                           "min_snr": dem.waves.SHAPE_SNR,
                           "min_margin": dem.waves.SHAPE_MARGIN},
           "cost": cost}
    (HERE / f"shapes{tag}.json").write_text(json.dumps(out, indent=1) + "\n")
    for f, v in out["by_frequency"].items():
        print(f, v["labels"], v["cusp_index"], v["cusp_index_error"], v["verdict"], flush=True)


if __name__ == "__main__":
    main()
