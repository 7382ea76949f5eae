"""The vibrated wedge hopper in the DEM (thesis ch. 8, figs 8.2-8.6), drawn from
the studies ``dem.studies.HopperDischarge`` and ``dem.studies.ClosedHopper``.

* fig 8.2: D/D0 against a w / sqrt(g d) at f = 20 Hz for several Gamma (Table 8.1
  contact laws and 45 deg wedge; the bed is smaller than Table 8.1's 5000
  particles, see the JSON's ``scene`` and ``note``), beside the experimental marks.
* fig 8.4: instantaneous rate per phase bin over D0 beside sqrt(g_eff/g) of the model.
* fig 8.6: the DEM's D/D0 against Gamma beside ``bounceball.hopper.discharge_ratio``
  (8.5)-(8.6) with dphi fitted to the DEM at Gamma = 2 (fitted dphi, chi2).
* Beverloo: D0 against the exit width, fitted k of D0 ~ (W_e - k d)^(3/2).
* figs 8.3/8.5: the closed Table 8.2 hopper (Gamma = 2, f = 5 Hz): long-term velocity
  field (up the inclined walls, down the centre) and the inclined-wall shear by phase.

Writes ``fig_dem_hopper.json`` (every number), ``fig_dem_hopper.csv`` (the D/D0
table, averaged over the seeds' beds), ``fig_dem_hopper_seeds.csv`` (every bed and
Gamma) and ``fig_dem_hopper.png``. The default bed is small (W_e = 6 d, 200
particles, h0/W_e ~ 1.9) with springs softened to a 5 % overlap, for cost;
``--table`` runs Table 8.1's own bed (25 runs of 5-13 min on one busy core:
about 3.5 core-hours) and writes ``fig_dem_hopper_table.*`` instead. ``--quick`` (about 10 minutes, 8 measured
cycles per point) writes into ``figures/out/`` unless ``--out`` is given.
Finished runs are kept in the studies' store (``--store DIR``; default: for
the full mode the committed ``figures/data/hopper/``, for ``--table``
``figures/data/hopper/table/``, whose tables a rerun reads back without running,
else ``figures/out/hopper_store/<mode>/``, git-ignored);
``--fresh`` runs everything again without a store.
Run with ``make figures-hopper`` (full) or ``python figures/fig_dem_hopper.py --quick``;
``--only discharge`` writes the open-hopper outputs alone, ``--only closed`` the
closed Table 8.2 hopper alone.
"""
from __future__ import annotations

import argparse
import pathlib
import tempfile

import pandas as pd

import _common
from _common import plt, save, write_json

import dem

HERE = pathlib.Path(__file__).resolve().parent

# overlap: allowed overlap at the reference impact velocity (2.14)-(2.18); Table 8.1's
# constants are overlap = 0.01. The open hopper runs soften them to 0.05 (dt 5x longer);
# the closed Table 8.2 run keeps the table's (softened, its heavy bed landing at
# 2 a w = 1.2 m/s overlaps by 0.39 radii).
QUICK = dict(we_d=6, n=200, overlap=0.05, cycles=10, transient=2, gammas=[0.5, 1.0, 2.0, 3.0],
             seeds=[0],
             beverloo_we=[5, 6, 8, 10], beverloo_cycles=6, closed_cycles=5, closed_transient=1,
             closed_block=None,
             phase_gammas=[2.0], bins=10)
# the default (committed numbers): the quick bed, 3x longer, six Gamma (a w/sqrt(gd) 0.3-2.8);
# the closed Table 8.2 bed over 120 cycles, 20 of transient, positions compared 2 cycles apart
# (the bed carries f/2 waves), blocks of 5 such displacements (10 cycles) for the error
FULL = dict(QUICK, cycles=30, transient=3, gammas=[0.4, 0.8, 1.2, 2.0, 2.8, 3.5], seeds=[0, 1, 2],
            beverloo_we=[5, 6, 7, 8, 10], beverloo_cycles=12, closed_cycles=120,
            closed_transient=20, closed_block=5,
            phase_gammas=[2.0, 3.5],
            bins=20)
# Table 8.1 itself (W_e = 10 d, N = 5000, h0/W_e = 6.5, overlap 0.01): 5-34 min per Gamma
# and seed on one busy core (make figures-hopper-table; store figures/data/hopper/table)
TABLE = dict(FULL, we_d=10, n=5000, overlap=0.01, beverloo_we=[6, 8, 10, 12])


def discharge_study(p: dict) -> dem.studies.HopperDischarge:
    """The open Table 8.1 hopper of mode ``p``: D0 and D/D0 per Gamma and seed,
    Beverloo's widths (one bed, seed 0, 2 cycles of transient)."""
    scene = dem.Scene.preset("table_8_1", width_d=p["we_d"], n_particles=p["n"],
                             settle_time=0.15, overlap=p["overlap"])
    return dem.studies.HopperDischarge(
        scene, gammas=p["gammas"], seeds=p["seeds"], cycles=p["cycles"],
        transient=p["transient"], widths=p["beverloo_we"], head=2.0,
        beverloo_cycles=p["beverloo_cycles"], beverloo_transient=2, beverloo_seeds=[0],
        fit_gamma=2.0, bins=p["bins"])


def closed_study(p: dict) -> dem.studies.ClosedHopper:
    """The closed Table 8.2 hopper with the formulas' and the printed constants."""
    return dem.studies.ClosedHopper(
        dem.Scene.preset("table_8_2", settle_time=0.3), seeds=[0], cycles=p["closed_cycles"],
        transient=p["closed_transient"], period_cycles=2, block_cycles=p["closed_block"],
        printed=(False, True), bins=20)



def discharge_outputs(p: dict, mode: str, result, seconds: float) -> None:
    """figs 8.2, 8.4, 8.6 and Beverloo: PNG, CSVs and JSON of the open hopper."""
    table, d0, fit = result.ratios(), result.d0(), result.model_fit()
    dphi = result.dphi()
    g_ph = next((g for g in p["phase_gammas"] if g in p["gammas"]), None)
    pr = result.phase_rate(g_ph) if g_ph is not None else None
    bev = result.beverloo()
    fig, axs = plt.subplots(2, 2, figsize=(10, 7.5))
    dem.plot.plot_discharge_vs_velocity(table, axs[0, 0])
    axs[0, 0].set_title("fig 8.2: D/D0 vs vibration velocity (f = 20 Hz)", fontsize=9)
    if pr is not None:
        dem.plot.plot_phase_rate(pr, g_ph, dphi, axs[0, 1])
        axs[0, 1].set_title(rf"fig 8.4: $\dot d/\dot D_0$ by phase, $\Gamma$ = {g_ph}", fontsize=9)
    dem.plot.plot_discharge_vs_gamma(table, dphi, axs[1, 0])
    axs[1, 0].set_title("fig 8.6: DEM vs (8.5)-(8.6), dphi " + (
        "fitted at Gamma = 2" if fit.get("dphi") else "least squares (none fits Gamma = 2)"),
        fontsize=9)
    dem.plot.plot_beverloo(pd.DataFrame(bev["table"]), C=bev["C"], k=bev["k"], k_error=bev["k_error"],
                           ax=axs[1, 1])
    axs[1, 1].set_title("Beverloo (2D), non-vibrated hopper", fontsize=9)
    fig.tight_layout()
    # Table 8.1's own bed (--table) writes beside the default run, not over it
    if mode == "table":
        save(fig, "fig_dem_hopper_table.png")
    else:
        save(fig, "fig_dem_hopper.png")
    stem = "fig_dem_hopper_table" if mode == "table" else "fig_dem_hopper"
    out_dir = _common.output_dir()
    table.to_csv(out_dir / f"{stem}.csv", index=False)
    result.seeds_table().to_csv(out_dir / f"{stem}_seeds.csv", index=False)
    data = dict(
        mode=mode, params=p,
        scene=dict(preset="table_8_1", exit_width_d=p["we_d"], n_particles=p["n"],
                   theta_w_deg=45.0, frequency=20.0, overlap=p["overlap"],
                   contact=("Table 8.1 formulas (nu_pp 8.337e-3)" if p["overlap"] == 0.01 else
                            f"Table 8.1 restitutions and friction, springs for overlap "
                            f"{p['overlap']} (softer than the table's 0.01)"),
                   fill_height_over_we=d0["fill_height_over_we"]),
        note=("Table 8.1 has W_e = 10 d and N = 5000 (h0/W_e = 6.5); the runs here use the "
              "bed above (cost: 2 shared cores)."),
        d0=d0, table=table.to_dict(orient="list"), dphi_fit=fit, beverloo=bev,
        phase_rate=(pr.to_dict(orient="list") if pr is not None else None),
        closed_table_8_2="fig_dem_hopper_closed.json (the full and quick modes)",
        thesis=dict(experiment={f"{v:g}": r for v, r in
                                dem.studies.hopper.THESIS_FIG_8_2.items()},
                    simulation=dem.studies.hopper.THESIS_SIMULATION),
        seconds=seconds)
    write_json(out_dir / f"{stem}.json", data)


def closed_outputs(p: dict, result, seconds: float) -> None:
    """figs 8.3/8.5 with both sets of Table 8.2 constants: the long-term velocity
    fields and the inclined-wall shear by phase (PNG and JSON)."""
    runs = {}
    fig, axs = plt.subplots(2, 2, figsize=(10, 7.5))
    for col, constants in enumerate(("formulas", "printed")):
        rec = result.record(constants)
        runs[constants] = rec
        err = rec["up_wall_error"]
        ax = dem.plot.plot_convection(result.field(constants), result.scene(constants),
                                      axs[0, col])
        ax.set_title(
            f"fig 8.3, Table 8.2 {'as printed' if constants == 'printed' else 'from the formulas'}"
            f" (e_pp = {rec['restitution_pp']:.2f}):\nup the walls "
            f"{rec['up_wall_d_per_cycle']:+.2f}" + (f" $\\pm$ {err:.2f}" if err else "")
            + f" d/cycle (left {rec['up_left_d_per_cycle']:+.2f}, right "
            f"{rec['up_right_d_per_cycle']:+.2f})", fontsize=9)
        result.plot(axs[1, col], constants=constants)
        axs[1, col].set_title(f"inclined-wall shear on the bed by phase "
                              f"(mean {rec['mean_shear_up_N'] * 1e3:+.2f} mN up)", fontsize=9)
    fig.tight_layout()
    save(fig, "fig_dem_hopper_closed.png")
    data = dict(scene="table_8_2", gamma=2.0, frequency=5.0, params={
        k: p[k] for k in ("closed_cycles", "closed_transient", "closed_block")}, runs=runs,
        thesis=dem.studies.hopper.THESIS_FIG_8_3, seconds=seconds)
    write_json(_common.output_dir() / "fig_dem_hopper_closed.json", data)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small, short runs (~10 minutes)")
    ap.add_argument("--table", action="store_true",
                    help="Table 8.1's own bed (N = 5000, W_e = 10 d, overlap 0.01; ~3.7 h), "
                         "written to fig_dem_hopper_table.*")
    ap.add_argument("--out", default=None, help="output folder (quick default: figures/out)")
    ap.add_argument("--only", choices=["discharge", "closed"], default=None,
                    help="discharge: only the open hopper (figs 8.2, 8.4, 8.6, Beverloo); "
                         "closed: only the closed Table 8.2 hopper (figs 8.3/8.5)")
    ap.add_argument("--gammas", type=float, nargs="+", default=None,
                    help="override the mode's Gammas (and use the first one of them that is "
                         "a phase Gamma for fig 8.4)")
    ap.add_argument("--seeds", type=int, nargs="+", default=None, help="override the seeds")
    ap.add_argument("--cycles", type=int, default=None, help="override cycles per run")
    ap.add_argument("--workers", type=int, default=1, help="processes (default 1)")
    ap.add_argument("--store", default=None,
                    help="the studies' store (default: figures/data/hopper for the full "
                         "mode, figures/data/hopper/table for --table, else "
                         "figures/out/hopper_store/<mode>)")
    ap.add_argument("--fresh", action="store_true", help="rerun every run (no store)")
    args = ap.parse_args(argv)
    p = dict(QUICK if args.quick else TABLE if args.table else FULL)
    if args.gammas:
        p["gammas"] = list(args.gammas)
    if args.seeds:
        p["seeds"] = list(args.seeds)
    if args.cycles:
        if args.cycles <= p["transient"]:
            raise SystemExit(f"--cycles must exceed the transient ({p['transient']} cycles)")
        p["cycles"] = args.cycles
    mode = "quick" if args.quick else "table" if args.table else "full"
    _common.set_output_dir(args.out if args.out else (HERE / "out" if args.quick else None))
    store = None if args.fresh else pathlib.Path(
        args.store or (HERE / "data" / "hopper" if mode == "full" else
                       HERE / "data" / "hopper" / "table" if mode == "table" else
                       HERE / "out" / "hopper_store" / mode))
    if args.only != "closed":
        study = discharge_study(p)
        cost = study.estimate(workers=args.workers,
                              store=None if store is None else store / "discharge")
        print(f"open hopper: {cost}", flush=True)
        result = study.run(None if store is None else store / "discharge",
                           workers=args.workers, threads=1)
        # the runs' own cost (read back from the store: a rerun writes the same JSON)
        discharge_outputs(p, mode, result, float(result.table["total_seconds"].sum()))
    if args.only == "closed" or (args.only is None and mode != "table"):
        # the closed Table 8.2 hopper does not depend on the mode's bed
        study = closed_study(p)
        print(f"closed hopper: {study.estimate(workers=args.workers)}", flush=True)
        # the velocity fields are read back from the store (a scratch one with --fresh);
        # the committed store keeps the table but not the fields (~11 MB a run): without
        # them (a fresh clone) the two runs go again into the git-ignored figures/out/
        closed_store = store / "closed" if store is not None else pathlib.Path(tempfile.mkdtemp())
        result = study.run(closed_store, workers=args.workers, threads=1)
        if not all(pathlib.Path(str(p)).exists() for p in result.table["series"]):
            print(f"{closed_store}: the velocity fields are not stored; running the closed "
                  "hopper again into figures/out/hopper_store/", flush=True)
            result = study.run(HERE / "out" / "hopper_store" / mode / "closed",
                               workers=args.workers, threads=1)
        closed_outputs(p, result, float(result.table["seconds"].sum()))


if __name__ == "__main__":
    main()
