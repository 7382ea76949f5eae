"""The closed Table 8.2 hopper (thesis figs 8.3 and 8.5; issue 30, ch. 8):
is the difference between its two inclined walls a seed effect or a bias?
And the bed at phases 0.30 and 0.80 with its wall contacts (fig 8.5).

* Walls: ``dem.studies.ClosedHopper`` with Table 8.2's printed constants
  (e_pp = 0.33, the run of ``fig_dem_hopper.py`` whose right wall flows about
  5x its left), seeds 0, 1, 2, 60 cycles (10 of transient; the 120 of
  ``fig_dem_hopper.py`` halved for cost), each bed as settled and mirrored left-right
  before the drive (``mirror``): a left-right difference that changes sign
  with the mirror belongs to the seeded bed; one that keeps its sign belongs
  to the hopper (:meth:`dem.studies.ClosedHopperResult.walls`).
* Fig 8.5: the bed of fig 8.3 (seed 0, printed constants) after
  ``SNAP_CYCLES`` cycles, at phase 0.30 (in flight: few wall contacts) and
  0.80 (landing: the dilated bed meets the inclined walls first), the discs
  touching a wall marked (:func:`dem.hopper.bed_at_phase`,
  :func:`dem.plot.plot_wall_contacts`).

Writes ``fig_dem_hopper_walls.json`` and ``.png`` and ``fig_dem_hopper_8_5.png``.
The runs are kept in the committed store ``figures/data/hopper/closed/`` (its
table; the velocity fields are not committed and not needed here), so a rerun
reads them back; the snapshots (about 2 minutes) are run each time.
``--estimate`` prints the cost and stops. Run with ``make figures-hopper-walls``.
"""
from __future__ import annotations

import argparse
import pathlib

import numpy as np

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


def walls_study() -> dem.studies.ClosedHopper:
    """The closed Table 8.2 hopper of ``fig_dem_hopper.py`` (printed constants),
    3 seeds, each bed as settled and mirrored."""
    return dem.studies.ClosedHopper(
        dem.Scene.preset("table_8_2", settle_time=0.3), seeds=SEEDS, cycles=CYCLES,
        transient=TRANSIENT, period_cycles=2, block_cycles=5, printed=True,
        mirror=(False, True), bins=20)



def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--estimate", action="store_true", help="print the cost and stop")
    ap.add_argument("--only", choices=["walls", "snapshots"], default=None)
    ap.add_argument("--workers", type=int, default=1)
    args = ap.parse_args(argv)
    study = walls_study()
    print(f"closed hopper, seeds x mirror: {study.estimate(workers=args.workers)}", flush=True)
    if args.estimate:
        return
    if args.only != "snapshots":
        result = study.run(STORE, workers=args.workers, threads=1)
        walls_outputs(result)
    if args.only != "walls":
        snapshot_outputs()


def walls_outputs(result) -> None:
    """Per seed and mirror the flow up each wall; the seed/bias split of L - R."""
    asym = result.asymmetry("printed")
    walls = result.walls()
    t = result.ok
    runs = [dict(seed=int(r["seed"]), mirror=bool(r["mirror"]),
                 **{f"{k}_{x}": float(r[f"{k}_{x}"]) for k in ("up_left", "up_right", "up_wall",
                                                              "centre_v")
                    for x in ("d_per_cycle", "error")},
                 mean_shear_up_N=float(r["mean_shear_up_N"]), seconds=float(r["seconds"]))
            for _, r in t.sort_values(["mirror", "seed"]).iterrows()]
    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    ax = axs[0]
    for k, (m, lab) in enumerate(((False, "as settled"), (True, "mirrored"))):
        rr = [r for r in runs if r["mirror"] == m]
        x = [r["seed"] + (k - 0.5) * 0.15 for r in rr]
        ax.errorbar(x, [r["up_left_d_per_cycle"] for r in rr],
                    yerr=[r["up_left_error"] for r in rr], fmt="<", color=f"C{k}", capsize=2,
                    label=f"left wall, {lab}")
        ax.errorbar(x, [r["up_right_d_per_cycle"] for r in rr],
                    yerr=[r["up_right_error"] for r in rr], fmt=">", color=f"C{k}", mfc="none",
                    capsize=2, label=f"right wall, {lab}")
    ax.set_xticks(SEEDS)
    ax.set_xlabel("seed")
    ax.set_ylabel("flow up the wall [d/cycle]")
    ax.axhline(0, color="0.6", lw=0.8)
    ax.legend(fontsize=7)
    ax.set_title("fig 8.3, Table 8.2 printed constants: each wall per seed", fontsize=9)
    ax = axs[1]
    ps = asym["per_seed"]
    ax.errorbar(ps["seed"], ps["bias"], yerr=ps["part_error"], fmt="o", capsize=2,
                label=f"bias (keeps its sign): {asym['bias']:+.2f} $\\pm$ "
                      f"{asym['bias_error']:.2f}")
    ax.errorbar(np.asarray(ps["seed"]) + 0.1, ps["bed"], yerr=ps["part_error"], fmt="s",
                capsize=2, label=f"seeded bed (flips): {asym['bed']:+.2f} $\\pm$ "
                                 f"{asym['bed_error']:.2f}")
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set_xticks(SEEDS)
    ax.set_xlabel("seed")
    ax.set_ylabel("left minus right [d/cycle]")
    ax.legend(fontsize=7)
    ax.set_title(f"wall asymmetry: {asym['verdict']}", fontsize=9)
    fig.tight_layout()
    save(fig, "fig_dem_hopper_walls.png")
    write_json(_common.output_dir() / "fig_dem_hopper_walls.json", dict(
        scene="table_8_2", constants="printed", gamma=2.0, frequency=5.0, seeds=SEEDS,
        params=result.params, runs=runs, walls=walls.to_dict(orient="list"), asymmetry=asym,
        thesis=dem.studies.hopper.THESIS_FIG_8_3))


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
