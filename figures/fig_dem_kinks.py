"""Kinks in the deep Table 7.1 bed (thesis ch. 7.3, figs 7.5-7.7) from the DEM,
through :class:`dem.studies.Kinks`.

One run per Gamma and seed of the Table 7.1 bed (W/d = 200, h0/d = 40, 8000
discs, frictionless, periodic, f = 25 Hz): the kinks and their spacing l (h0/l
beside the experiments' 0.27 (Gamma - 4) and Douady's 0.16 (Gamma - 4.2)), the
long-term flow at each kink (fig 7.6: the particles go down at the kinks) and
the correlation of the phase-0 vertical velocity of even against odd cycles
(fig 7.7: negative, the solid and the avalanching regions swap). The first run
also gives fig 7.5 (the bed at the end, coloured by vertical velocity), drawn
from the series the study keeps in its store (``data/kinks``).

Writes ``fig_dem_kinks.json`` and ``fig_dem_7_5_7_7.png`` (``--out``
elsewhere; ``--quick``: a 60 x 20 bed for 12 cycles, into ``figures/out/``).
Run: ``python figures/fig_dem_kinks.py`` (Gamma = 7, 40 cycles: about 5 min on
one core) or ``--gammas 6 6.5 7 --seeds 0 1``.

``--walls MU_PW`` replaces the periodic sides by walls of friction MU_PW
(``Kinks(wall_friction=)``) and adds, for each wall, Delta y_w (3.3) of that
wall alone, the distance to the nearest kink and which flow wins there, and
their summary over the runs (:func:`dem.analysis.kinks.wall_summary`); writes
``fig_dem_kinks_walls.json`` and ``fig_dem_7_5_7_7_walls.png``.
``--summary-only`` runs nothing: the JSON from the runs already in the store.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib

import numpy as np

import _common
from _common import plt, save

import dem
from dem.analysis.kinks import THESIS_KINK_SPACING
from dem.studies import Kinks

HERE = pathlib.Path(__file__).resolve().parent
FULL = dict(W_d=200, h0_d=40, cycles=40, transient=8)
QUICK = dict(W_d=60, h0_d=20, cycles=12, transient=4)
#: the stores (relative to figures/: the point keys hold the series paths)
STORE, QUICK_STORE = "data/kinks", "out/kinks"
THESIS = {k: f"h0/l = {v['slope']:g} (Gamma - {v['onset']:g})"
          for k, v in THESIS_KINK_SPACING.items()}


def study_of(p: dict, gammas, seeds, walls: float | None) -> Kinks:
    """The Table 7.1 bed at W/d x h0/d (Scene.preset), optionally between walls."""
    bed = dem.Scene.preset("table_7_1", width_d=p["W_d"], h0_d=p["h0_d"])
    return Kinks(bed, gammas=gammas, seeds=seeds, cycles=p["cycles"], transient=p["transient"],
                 wall_friction=walls)


def figure(result, walls: bool) -> None:
    """Figs 7.5-7.7 of the first run, from its stored series."""
    row = result.runs()[0]
    s = result.series(0)
    final = dem.io.export.read_snapshot(s["final"])
    fig, axs = plt.subplots(4, 1, figsize=(10, 11))
    dem.plot.draw_bed(final, axs[0], color_by=np.asarray(final.velocities)[:, 1], title=False)
    sides = f", side walls μ_pw = {row['wall_mu']:g}" if walls else ""
    axs[0].set_title(f"fig 7.5: Table 7.1 bed at the end of the run (phase 0), Γ = {row['gamma']:g}"
                     f"{sides}, coloured by v_y [m/s]; kinks found: {row['n_kinks']}", fontsize=9)
    dem.plot.plot_long_term_velocity(s["ltv"], axs[1])
    axs[1].set_title("fig 7.6: long-term velocity (cycles "
                     f"{row['transient']}-{row['cycles']})", fontsize=9)
    for m, ax in zip(range(2), axs[2:]):
        dem.plot.plot_phase_velocity(s["pv"], 0.0, ax, cycle_mod=m)
        ax.set_title(f"fig 7.7: velocity at phase 0, {'even' if m == 0 else 'odd'} cycles"
                     + (f" (profile correlation between the two: "
                        f"{row['phase0_swap_correlation']:.2f})" if m else ""), fontsize=9)
    for ax in axs[1:]:
        ax.set_ylim(-1.0, 1.4 * row["h0_over_d"])
        for x0 in row["positions_over_d"]:
            ax.axvline(x0, color="C3", ls="--", lw=1)
    if walls:
        flows = "; ".join(f"{w['side']} wall {w['dy_w_d_per_cycle']:+.3f} ± "
                          f"{w['error_d_per_cycle']:.3f} d/cycle ({w['flow']})"
                          for w in row["walls"])
        axs[1].set_title(axs[1].get_title() + f"; Δy_w {flows}", fontsize=8)
    fig.tight_layout()
    if walls:
        save(fig, "fig_dem_7_5_7_7_walls.png")
    else:
        save(fig, "fig_dem_7_5_7_7.png")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--gammas", type=float, nargs="+", default=[7.0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--quick", action="store_true", help="a small bed, 12 cycles (figures/out/)")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--walls", type=float, default=None, metavar="MU_PW",
                    help="side walls of this friction instead of periodic sides (ch. 7.3: "
                         "which convection wins near a wall); writes fig_dem_kinks_walls.*")
    ap.add_argument("--out", default=None)
    ap.add_argument("--summary-only", action="store_true",
                    help="run nothing: the JSON from the runs already in the store")
    a = ap.parse_args(argv)
    p = QUICK if a.quick else FULL
    _common.set_output_dir(a.out if a.out else (HERE / "out" if a.quick else None))
    out_dir = _common.output_dir()
    os.chdir(HERE)                       # the store's paths are relative to figures/
    study = study_of(p, a.gammas, a.seeds, a.walls)
    store = QUICK_STORE if a.quick else STORE
    if a.summary_only:
        result = study.collect(store)
    else:
        result = study.run(store, workers=1, threads=a.threads, progress=False)
        bad = result.table[result.table["error"].notna()]
        if len(bad):
            raise SystemExit(f"{len(bad)} run(s) failed, first: {bad['error'].iloc[0]}")
    runs = result.runs()
    for row in runs:
        print(json.dumps({k: row[k] for k in ("gamma", "seed", "n_kinks", "positions_over_d",
                                              "h0_over_l", "phase0_swap_correlation",
                                              "seconds")} | {"walls": row.get("walls")}))
    suffix = "" if a.walls is None else "_walls"
    summary = {"mode": "quick" if a.quick else "full", "params": p}
    if a.walls is not None:
        summary["wall_mu"] = a.walls
    summary |= {"thesis": THESIS, "runs": runs}
    if a.walls is not None:
        summary["wall_summary"] = result.wall_summary()
    path = out_dir / f"fig_dem_kinks{suffix}.json"
    path.write_text(json.dumps(summary, indent=1, default=float) + "\n")
    print(f"wrote {path}")
    if "series_written" in result.ok and result.ok["series_written"].eq(True).iloc[0]:
        figure(result, a.walls is not None)


if __name__ == "__main__":
    main()
