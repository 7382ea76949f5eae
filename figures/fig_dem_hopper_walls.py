"""The closed Table 8.2 hopper (thesis figs 8.3 and 8.5; issue 30, ch. 8):
is the difference between its two inclined walls a seed effect or a bias?
And the bed at phases 0.30 and 0.80 with its wall contacts (fig 8.5).

* Walls: ``dem.studies.ClosedHopper`` with Table 8.2's printed constants
  (e_pp = 0.33, the run of ``fig_dem_hopper.py`` whose right wall flows about
  5x its left) and with the formulas' (the default), seeds 0, 1, 2, 60
  cycles (10 of transient; the 120 of ``fig_dem_hopper.py`` halved for cost),
  each bed as settled and mirrored left-right before the drive (``mirror``):
  a left-right difference that changes sign with the mirror belongs to the
  seeded bed; one that keeps its sign belongs to the hopper
  (:meth:`dem.studies.ClosedHopperResult.asymmetry`; each run's flow the mean
  of its blocks, :meth:`~dem.studies.ClosedHopperResult.flows`).
* Fig 8.5: the bed of fig 8.3 (seed 0, printed constants) after
  ``SNAP_CYCLES`` cycles, at phase 0.30 (in flight: few wall contacts) and
  0.80 (landing: the dilated bed meets the inclined walls first), the discs
  touching a wall marked (:func:`dem.hopper.bed_at_phase`,
  :func:`dem.plot.plot_wall_contacts`).
* Fig 8.5's landing order: the phase at which each wall is landed on in 10
  cycles of each seed and constant set, scanned every 0.001 of a cycle
  (:func:`dem.hopper.landing_order`, :func:`dem.hopper.landing_summary`,
  :func:`dem.plot.plot_landing_order`), into ``fig_dem_hopper_landing.json``/``.png``.

Writes ``fig_dem_hopper_walls.json`` and ``.png`` and ``fig_dem_hopper_8_5.png``.
The runs are kept in the committed store ``figures/data/hopper/closed/`` (its
table; the velocity fields are not committed and not needed here), so a rerun
reads them back; the snapshots (about 2 minutes) are run each time.
``--estimate`` prints the cost and stops. Run with ``make figures-hopper-walls``.
"""
from __future__ import annotations

import argparse
import pathlib

import _common
from _common import plt, save, write_json

import dem


HERE = pathlib.Path(__file__).resolve().parent
STORE = HERE / "data" / "hopper" / "closed"
SEEDS = [0, 1, 2]
# half of fig_dem_hopper.py's 120 cycles (and 10, not 20, of transient) for cost: 5 blocks
# of 10 cycles per run for the block errors
CYCLES, TRANSIENT = 60, 10
SNAP_CYCLES = 10            # fig 8.3 averages 20 cycles; the snapshots are taken after 10 (cost)
PHASES = (0.30, 0.80)
# the contact counts also along the landing (the figure draws PHASES only)
SCAN = (0.70, 0.75, 0.825, 0.85, 0.875, 0.90, 0.925, 0.95, 0.975)
LANDING_WINDOW = (0.70, 0.95)


def walls_study() -> dem.studies.ClosedHopper:
    """The closed Table 8.2 hopper of ``fig_dem_hopper.py``, with the printed
    constants and the formulas, 3 seeds, each bed as settled and mirrored."""
    return dem.studies.ClosedHopper(
        dem.Scene.preset("table_8_2", settle_time=0.3), seeds=SEEDS, cycles=CYCLES,
        transient=TRANSIENT, period_cycles=2, block_cycles=5, printed=(True, False),
        mirror=(False, True), bins=20)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--estimate", action="store_true", help="print the cost and stop")
    ap.add_argument("--only", choices=["walls", "snapshots", "landing"], default=None)
    ap.add_argument("--workers", type=int, default=1)
    args = ap.parse_args(argv)
    study = walls_study()
    print(f"closed hopper, seeds x mirror: {study.estimate(workers=args.workers)}", flush=True)
    if args.estimate:
        return
    if args.only in (None, "walls"):
        result = study.run(STORE, workers=args.workers, threads=1)
        walls_outputs(result)
    if args.only in (None, "snapshots"):
        snapshot_outputs()
    if args.only in (None, "landing"):
        landing_outputs()


def landing_outputs() -> None:
    """Fig 8.5's landing order over seeds 0-2 and both constant sets."""
    fig, axs = plt.subplots(2, 1, figsize=(9, 7))
    out = dict(scene="table_8_2", window=LANDING_WINDOW, thesis="at 0.80 the dilated bed "
               "meets the inclined walls before the base (fig 8.5, sec. 8.2)")
    for ax, printed in zip(axs, (True, False), strict=True):
        sc = dem.studies.hopper.with_constants(dem.Scene.preset("table_8_2", settle_time=0.3),
                                               printed)
        order = dem.hopper.landing_order(sc, cycles=SNAP_CYCLES, record_cycles=10, seeds=SEEDS,
                                         window=LANDING_WINDOW, resolution=0.001)
        dem.plot.plot_landing_order(order, ax)
        key = "printed" if printed else "formulas"
        ax.set_title(f"{key} constants. {ax.get_title()}", fontsize=9)
        out[key] = dict(summary=dem.hopper.landing_summary(order, at_phase=PHASES[1]),
                        cycles=order.to_dict(orient="records"))
    fig.tight_layout()
    save(fig, "fig_dem_hopper_landing.png")
    write_json(_common.output_dir() / "fig_dem_hopper_landing.json", out)


def walls_outputs(result) -> None:
    """Per constants, seed and mirror the flow up each wall; the seed/bias split of L - R."""
    fig, axs = plt.subplots(2, 2, figsize=(10, 8))
    out = dict(scene="table_8_2", gamma=2.0, frequency=5.0, seeds=SEEDS, params=result.params,
               summary=result.summary(), thesis=dem.studies.hopper.THESIS_FIG_8_3)
    walls, flows = result.walls(), result.flows()     # each run's block mean and error
    for row, constants in zip(axs, ("printed", "formulas"), strict=True):
        dem.plot.plot_wall_flows(result, row, constants=constants)
        fl = flows[flows["constants"] == constants].sort_values(["mirror", "seed"])
        out[constants] = dict(
            runs=fl.drop(columns=["constants", "gamma", "frequency"]).to_dict(orient="records"),
            walls=walls[walls["constants"] == constants].to_dict(orient="list"),
            asymmetry=result.asymmetry(constants))
    fig.tight_layout()
    save(fig, "fig_dem_hopper_walls.png")
    write_json(_common.output_dir() / "fig_dem_hopper_walls.json", out)


def snapshot_outputs() -> dict:
    """Fig 8.5: the seed-0 bed of fig 8.3 at phases 0.30 and 0.80, wall contacts marked."""
    sc = dem.studies.hopper.with_constants(
        dem.Scene.preset("table_8_2", settle_time=0.3), True).replace(seed=0)
    snaps = dem.hopper.bed_at_phases(sc, cycles=SNAP_CYCLES, phases=PHASES + SCAN)
    fig, axs = plt.subplots(2, 1, figsize=(6, 6))
    for s, ax in zip([s for s in snaps if s["phase"] in PHASES], axs, strict=True):
        dem.plot.plot_wall_contacts(s, ax)
    fig.tight_layout()
    save(fig, "fig_dem_hopper_8_5.png")
    rec = dict(scene="table_8_2", constants="printed", seed=0, cycles=SNAP_CYCLES,
               snapshots=[{k: s[k] for k in ("phase", "phase_actual", "time", "contact_counts")}
                          for s in snaps],
               thesis="few wall collisions at phase 0.30 (the walls slope away from the bed in "
                      "flight); at 0.80 the dilated bed meets the inclined walls before the "
                      "base (fig 8.5, sec. 8.2)")
    write_json(_common.output_dir() / "fig_dem_hopper_8_5.json", rec)
    return rec


if __name__ == "__main__":
    main()
