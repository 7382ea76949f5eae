"""Kinks in the deep Table 7.1 bed (thesis ch. 7.3, figs 7.5-7.7) from the DEM.

One run per Gamma of the Table 7.1 bed (W/d = 200, h0/d = 40, 8000 discs,
frictionless, periodic, f = 25 Hz) with three observers:

* :class:`dem.waves.BinSeries` -> :func:`dem.waves.kinks`: the number and
  positions of the kinks (sections leaving and landing a cycle apart) and
  their spacing l (h0/l beside the experiments' 0.27 (Gamma - 4) and
  Douady's 0.16 (Gamma - 4.2)),
* :class:`dem.fields.LongTermVelocity` (fig 7.6): the long-term velocity;
  at each kink the column-mean vertical long-term velocity against the bed's
  mean (the thesis: particles go down at the kinks, between counter-rotating
  cells), and the sign of the horizontal flow either side of the kink
  (towards it on both sides for a counter-rotating pair whose downflow is at
  the kink),
* :class:`dem.fields.PhaseVelocity` with ``period=2`` (fig 7.7): the
  velocities at phase 0 in even and odd cycles; the correlation of their
  vertical-velocity profiles along x (negative: the solid and the
  avalanching regions swap from one cycle to the next).

The first Gamma also gives fig 7.5: the bed at phase 0 at the end of the run,
coloured by vertical velocity.

Writes ``fig_dem_kinks.json`` and ``fig_dem_7_5_7_7.png`` (``--out``
elsewhere; ``--quick``: a 60 x 20 bed for 12 cycles, into ``figures/out/``).
Run: ``python figures/fig_dem_kinks.py`` (Gamma = 7, 40 cycles: about 5 min on
one core) or ``--gammas 6 6.5 7 --seeds 0 1``.

``--walls MU_PW`` replaces the periodic sides by walls of friction MU_PW
(k_s = k_n there, dt 0.08 of the caged period; the particles stay frictionless) and adds, for each wall,
Delta y_w (3.3) of that wall alone, the distance to the nearest kink and
which flow wins there (ch. 7.3: the kink's cell drives particles up at a
nearby wall, side-wall convection down at a wall far from any kink); writes
``fig_dem_kinks_walls.json`` and ``fig_dem_7_5_7_7_walls.png``.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import time

import numpy as np

import _common
from _common import plt, save

import dem
from dem import fields, waves

HERE = pathlib.Path(__file__).resolve().parent
SAMPLES = 20          # per cycle (the bins' 20 per cycle of ch. 3.4)
FULL = dict(W_d=200, h0_d=40, cycles=40, transient=8)
QUICK = dict(W_d=60, h0_d=20, cycles=12, transient=4)
THESIS = {"experiments": "h0/l = 0.27 (Gamma - 4)", "douady": "h0/l = 0.16 (Gamma - 4.2)"}


def scene_for(p: dict, gamma: float, seed: int, wall_mu: float | None = None) -> dem.Scene:
    """The Table 7.1 bed; with ``wall_mu``, side walls of that friction (and
    k_s = k_n at the walls) instead of periodic sides (ch. 7.3: the two
    convection mechanisms compete)."""
    kw: dict = {}
    if wall_mu is not None:
        # the wall's tangential spring (k_s = k_n, as Table 5.1's walls) is the
        # stiffest spring now: dt from 0.08 instead of 0.1 of the caged period
        kw = dict(lateral="walls", mu_pw=wall_mu, ks_ratio_pw=1.0, dt_fraction=0.08)
    return dem.Scene.preset("table_7_1", width_d=p["W_d"], h0_d=p["h0_d"], gamma=gamma, seed=seed,
                            **kw)


def wall_flows(ltv, blocks, positions, d: float, width: float) -> list[dict]:
    """Delta y_w (3.3) at each wall alone [d/cycle] with its block error, the
    distance from that wall to the nearest kink [d], and which way the wall
    cells go: "down" (side-wall convection wins), "up" (the kink's cell wins,
    ch. 7.3) or "still" (within 2 errors of 0 or below the floor,
    :meth:`dem.fields.WallConvection.significant`, mirrored for "up")."""
    out = []
    for side, x_wall in (("left", 0.0), ("right", width)):
        wc = fields.wall_convection(ltv, blocks=blocks, side=side)
        up = fields.WallConvection(-wc.dy_w, wc.error, wc.n_cells, wc.floor)  # mirrored
        out.append({"side": side, "dy_w_d_per_cycle": wc.dy_w / d,
                    "error_d_per_cycle": wc.error / d,
                    "nearest_kink_d": (float(np.min(np.abs(np.asarray(positions) - x_wall)) / d)
                                       if len(positions) else None),
                    "flow": ("down" if wc.significant() else "up" if up.significant()
                             else "still")})
    return out


def _column_profile(ds, var: str, weight: str) -> np.ndarray:
    """Weighted mean of ``var`` over y in each column (NaN cells skipped)."""
    v = np.nan_to_num(ds[var].values)
    w = np.nan_to_num(ds[weight].values)
    with np.errstate(invalid="ignore", divide="ignore"):
        return (v * w).sum(axis=0) / w.sum(axis=0)


def _near(x: np.ndarray, x0: float, half: float, width: float) -> np.ndarray:
    dx = (x - x0 + 0.5 * width) % width - 0.5 * width
    return np.abs(dx) <= half


def kink_flow(ltv, positions, d: float, width: float) -> list[dict]:
    """At each kink: the column-mean long-term vertical velocity within 5 d
    of the kink against the bed's mean, and the mean horizontal long-term
    velocity 5-20 d left and right of it [d/cycle]."""
    x = ltv.x.values
    v = _column_profile(ltv, "v", "mass")
    u = _column_profile(ltv, "u", "mass")
    out = []
    for x0 in positions:
        at = _near(x, x0, 5 * d, width)
        dx = (x - x0 + 0.5 * width) % width - 0.5 * width
        left = (dx < -5 * d) & (dx > -20 * d)
        right = (dx > 5 * d) & (dx < 20 * d)
        out.append({"x_over_d": float(x0 / d),
                    "v_at_kink_d_per_cycle": float(np.nanmean(v[at]) / d),
                    "v_mean_d_per_cycle": float(np.nanmean(v) / d),
                    "u_left_d_per_cycle": float(np.nanmean(u[left]) / d),
                    "u_right_d_per_cycle": float(np.nanmean(u[right]) / d)})
    return out


def swap_correlation(pv) -> float:
    """Correlation along x of the column-mean vertical velocity at phase 0 in
    even against odd cycles (fig 7.7; -1: the two states are mirror images)."""
    prof = []
    for m in range(2):
        s = pv.isel(cycle_mod=m, phase=0)
        prof.append(_column_profile(s, "vy", "mass"))
    a, b = prof
    ok = np.isfinite(a) & np.isfinite(b)
    if ok.sum() < 3:
        return float("nan")
    return float(np.corrcoef(a[ok], b[ok])[0, 1])


#: a wall is "near" a kink within this many diameters: half the kinks' spacing
#: of 100 d in the 200 d bed, the width of the cell on either side of a kink
NEAR_KINK_D = 50.0


def wall_summary(rows: list[dict], near_d: float = NEAR_KINK_D) -> dict:
    """The walls' Delta y_w [d/cycle] pooled over runs: walls with a kink
    within ``near_d`` against the others (farther kink or none): mean, its
    standard error from the spread over walls, the count, and how many flow
    up / down / neither (ch. 7.3: near a kink the kink's cell pushes the
    particles up the wall, far from it side-wall convection takes them down)."""
    groups: dict = {"near": [], "far": []}
    for r in rows:
        for w in r.get("walls", []):
            near = w["nearest_kink_d"] is not None and w["nearest_kink_d"] <= near_d
            groups["near" if near else "far"].append(w)
    out: dict = {"near_kink_d": near_d}
    for name, ws in groups.items():
        v = np.array([w["dy_w_d_per_cycle"] for w in ws])
        out[name] = {"walls": len(ws),
                     "mean_d_per_cycle": float(v.mean()) if len(v) else None,
                     "stderr_d_per_cycle": float(v.std(ddof=1) / np.sqrt(len(v))) if len(v) > 1
                     else None,
                     **{flow: sum(w["flow"] == flow for w in ws) for flow in ("up", "down",
                                                                              "still")}}
    return out


def run_point(p: dict, gamma: float, seed: int, threads: int = 1,
              wall_mu: float | None = None):
    sc = scene_for(p, gamma, seed, wall_mu)
    sim = dem.Simulation(sc, samples_per_cycle=SAMPLES, threads=threads)
    rec = p["cycles"] - p["transient"]
    bins = waves.BinSeries.for_simulation(sim, rec, start_cycle=p["transient"])
    ltv = fields.LongTermVelocity.for_simulation(sim, start_cycle=p["transient"],
                                                 block_cycles=4)
    pv = fields.PhaseVelocity.for_simulation(sim, (0.0,), reference="base", period=2,
                                             start_cycle=p["transient"])
    t0 = time.perf_counter()
    res = sim.run(p["cycles"], observers=[bins, ltv, pv], progress=False)
    kk = waves.kinks(bins.dataset())
    d, W = sc.d_mean, sc.width
    ltv_ds, pv_ds = ltv.dataset(), pv.dataset()
    row = {"gamma": gamma, "seed": seed, "n_particles": sc.n_particles,
           "W_over_d": p["W_d"], "h0_over_d": p["h0_d"], "cycles": p["cycles"],
           "transient": p["transient"], "seconds": time.perf_counter() - t0,
           "flags": res.flags, "n_kinks": kk.n_kinks,
           "positions_over_d": (kk.positions / d).tolist(),
           "spacing_over_d": None if kk.spacing is None else kk.spacing / d,
           "h0_over_l": None if kk.spacing is None else p["h0_d"] * d / kk.spacing,
           "experiments_h0_over_l": 0.27 * (gamma - 4.0),
           "douady_h0_over_l": 0.16 * (gamma - 4.2),
           "period_two_bins": kk.period_two_bins,
           "kink_flow": kink_flow(ltv_ds, kk.positions, d, W),
           "phase0_swap_correlation": swap_correlation(pv_ds)}
    if wall_mu is not None:
        row["wall_mu"] = wall_mu
        row["walls"] = wall_flows(ltv_ds, ltv.blocks(), kk.positions, d, W)
    return row, sim, kk, ltv_ds, pv_ds


def figure(row, sim, kk, ltv_ds, pv_ds) -> None:
    d = sim.scene.d_mean
    fig, axs = plt.subplots(4, 1, figsize=(10, 11))
    dem.plot.draw_bed(sim, axs[0], color_by=np.asarray(sim.velocities)[:, 1], title=False)
    sides = (f", side walls μ_pw = {row['wall_mu']:g}" if "wall_mu" in row else "")
    axs[0].set_title(f"fig 7.5: Table 7.1 bed at the end of the run (phase 0), Γ = {row['gamma']:g}"
                     f"{sides}, coloured by v_y [m/s]; kinks found: {row['n_kinks']}", fontsize=9)
    dem.plot.plot_long_term_velocity(ltv_ds, axs[1])
    axs[1].set_title("fig 7.6: long-term velocity (cycles "
                     f"{row['transient']}-{row['cycles']})", fontsize=9)
    for m, ax in zip(range(2), axs[2:]):
        dem.plot.plot_phase_velocity(pv_ds, 0.0, ax, cycle_mod=m)
        ax.set_title(f"fig 7.7: velocity at phase 0, {'even' if m == 0 else 'odd'} cycles"
                     + (f" (profile correlation between the two: "
                        f"{row['phase0_swap_correlation']:.2f})" if m else ""), fontsize=9)
    for ax in axs[1:]:
        ax.set_ylim(-1.0, 1.4 * row["h0_over_d"])
        for x0 in kk.positions:
            ax.axvline(x0 / d, color="C3", ls="--", lw=1)
    if "walls" in row:
        flows = "; ".join(f"{w['side']} wall {w['dy_w_d_per_cycle']:+.3f} ± "
                          f"{w['error_d_per_cycle']:.3f} d/cycle ({w['flow']})"
                          for w in row["walls"])
        axs[1].set_title(axs[1].get_title() + f"; Δy_w {flows}", fontsize=8)
    fig.tight_layout()
    if "walls" in row:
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
                    help="run nothing: re-make the summary of the JSON already written")
    a = ap.parse_args(argv)
    p = QUICK if a.quick else FULL
    _common.set_output_dir(a.out if a.out else (HERE / "out" if a.quick else None))
    suffix = "" if a.walls is None else "_walls"
    if a.summary_only:
        out = _common.output_dir() / f"fig_dem_kinks{suffix}.json"
        summary = json.loads(out.read_text())
        if a.walls is not None:
            summary["wall_summary"] = wall_summary(summary["runs"])
        out.write_text(json.dumps(summary, indent=1, default=float) + "\n")
        print(f"wrote {out}")
        return
    rows = []
    first = True
    for g in a.gammas:
        for s in a.seeds:
            row, sim, kk, ltv_ds, pv_ds = run_point(p, g, s, a.threads, a.walls)
            rows.append(row)
            print(json.dumps({k: row[k] for k in ("gamma", "seed", "n_kinks", "positions_over_d",
                                                  "h0_over_l", "phase0_swap_correlation",
                                                  "seconds")} | {"walls": row.get("walls")}),
                  flush=True)
            if first:
                figure(row, sim, kk, ltv_ds, pv_ds)
                first = False
    out = _common.output_dir() / f"fig_dem_kinks{suffix}.json"
    summary = {"mode": "quick" if a.quick else "full", "params": p, "wall_mu": a.walls,
               "thesis": THESIS, "runs": rows}
    if a.walls is not None:
        summary["wall_summary"] = wall_summary(rows)
    out.write_text(json.dumps(summary, indent=1, default=float) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
