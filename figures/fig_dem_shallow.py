"""Shallow bed (Table 4.1: 100 frictionless discs, W/d = 25, h0/d = 4, e = 0.8,
periodic, 20 Hz): expansion vs Gamma (fig 4.8) with the sudden expansion
located, granular temperature vs time at Gamma = 1.7 and 1.8 (fig 4.9), and
the drop-test effective restitution against the e that the map infers from
the measured critical Gamma (ch. 4.4), as a function of how dilated the bed
is when dropped, beside the dilation the vibrated bed has at impact. Writes
``fig_dem_4_8.png``, ``fig_dem_4_9.png``, ``fig_dem_effective_restitution.png``
and ``data/shallow.json`` (+ ``data/shallow.parquet``). About 15 minutes on
two cores with the thesis's 5 s transient + 5 s average. ``--plot-only``
redraws fig 4.8 from the stored sweep in seconds (figs 4.9 and the drop test
need their runs)."""
from __future__ import annotations

import argparse
import json

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

import bounceball as bb
import dem
from _common import HERE, save

GAMMAS = np.round(np.concatenate([np.arange(1.0, 3.01, 0.1), np.arange(3.5, 6.01, 0.5)]), 2)


def expansion_point(scene: str, gamma: float, seed: int, transient: float, average: float) -> dict:
    sc = dem.Scene.from_toml_text(scene).replace(gamma=gamma, seed=seed)
    h0 = dem.rest_height(sc)
    sim = dem.Simulation(sc, samples_per_cycle=20)
    res = sim.run((transient + average) * sc.frequency)
    e = dem.measure.expansion(res.probes, h0, gamma, sc.frequency, start_cycle=transient * sc.frequency)
    return {"expansion": e["expansion"], "cycle_std": e["cycle_std"], "h_cm0": h0}


def plot_expansion(raw: pd.DataFrame, a) -> tuple[float, pd.DataFrame]:
    """Fig 4.8 from the sweep table; returns (Gamma_c, per-Gamma mean and std)."""
    ok = raw[raw.error.isna() & (raw.transient == a.transient) & (raw.average == a.average)
             & (raw.seed < a.seeds)]
    if ok.empty:
        raise SystemExit(f"no stored points with transient {a.transient} s, average "
                         f"{a.average} s: run without --plot-only")
    summ = ok.groupby("gamma").expansion.agg(["mean", "std"]).reset_index()
    jumps = np.diff(summ["mean"].to_numpy())
    k = int(np.argmax(jumps[: int(np.searchsorted(summ.gamma, 3.0))]))
    gamma_c = float(0.5 * (summ.gamma.iloc[k] + summ.gamma.iloc[k + 1]))

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(ok.gamma, ok.expansion, ".", color="0.6", ms=3, label="each seed")
    ax.errorbar(summ.gamma, summ["mean"], yerr=summ["std"], fmt="o-", ms=3, color="C0",
                capsize=2, label=f"mean ± seed std ({a.seeds} seeds)")
    ax.axvline(gamma_c, color="C3", ls=":", lw=1)
    ax.text(gamma_c, ax.get_ylim()[1] * 0.9, f" sudden expansion at $\\Gamma_\\mathrm{{c}}$ ≈ {gamma_c:.2f}\n"
            " (thesis: 1.7-1.8)", fontsize=7, color="C3")
    ax.set_xlabel("Γ")
    ax.set_ylabel(r"expansion  $(h_\mathrm{cm} - h_{\mathrm{cm},0})\,\omega^2/g$")
    ax.set_title(f"Shallow bed expansion (Table 4.1; transient {a.transient} s, average "
                 f"{a.average} s; thesis 5 s + 5 s)", fontsize=8)
    ax.legend(fontsize=7)
    save(fig, "fig_dem_4_8.png")
    return gamma_c, summ


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--transient", type=float, default=5.0, help="s (thesis: 5)")
    ap.add_argument("--average", type=float, default=5.0, help="s (thesis: 5)")
    ap.add_argument("--plot-only", action="store_true",
                    help="redraw fig 4.8 from data/shallow.parquet (no DEM runs)")
    a = ap.parse_args()
    if a.plot_only:
        plot_expansion(pd.read_parquet(HERE / "data" / "shallow.parquet"), a)
        return
    scene = dem.Scene.preset("table_4_1")
    pts = dem.grid(scene=[scene.to_toml()], gamma=list(GAMMAS), seed=list(range(a.seeds)),
                   transient=[a.transient], average=[a.average])
    raw = dem.run_sweep(expansion_point, pts, HERE / "data" / "shallow.parquet")
    gamma_c, summ = plot_expansion(raw, a)

    fig, ax = plt.subplots(figsize=(6, 3.5))
    diss, dil_impact = {}, {}
    h0 = dem.rest_height(scene)
    base = scene.d_max / 2
    for gamma, col in ((1.7, "C0"), (1.8, "C3")):
        shares, dils = [], []
        for seed in range(a.seeds):
            sim = dem.Simulation(scene.replace(gamma=gamma, seed=seed), samples_per_cycle=50)
            skip = a.transient * scene.frequency          # the same transient as the sweep
            res = sim.run(skip + 20)
            p = res.probes[res.probes.cycle > skip]
            if seed == 0:
                ax.plot(p.time - p.time.iloc[0], p.temperature, color=col, lw=1,
                        label=f"Γ = {gamma} (seed 0)")
            shares.append(float(dem.measure.temperature_cycles(p).dissipated.mean()))
            fl = dem.measure.detect_flights(p.time, p.floor_normal, sim.mass.sum() * scene.gravity,
                                            scene.frequency)
            idx = np.searchsorted(p.time.to_numpy(), fl.impact.to_numpy()) - 1
            hc = p.com_height.to_numpy()[idx[idx >= 0]]
            dils += list((hc - base) / (h0 - base) - 1)
        diss[gamma] = {"mean": float(np.mean(shares)), "std": float(np.std(shares, ddof=1)),
                       "per_seed": shares}
        dil_impact[gamma] = {"mean": float(np.mean(dils)), "std": float(np.std(dils, ddof=1)),
                             "n_impacts": len(dils)}
    ax.set_xlabel(f"time [s] (after a {a.transient:g} s transient)")
    ax.set_ylabel("granular temperature γ [m²/s²]")
    ax.set_yscale("log")
    ax.set_title("Granular temperature per unit mass (4.15), fig 4.9. Cycles dissipated "
                 f"(20 cycles x {a.seeds} seeds):\nΓ=1.7: {diss[1.7]['mean']:.0%} ± "
                 f"{diss[1.7]['std']:.0%}, Γ=1.8: {diss[1.8]['mean']:.0%} ± {diss[1.8]['std']:.0%}",
                 fontsize=8)
    ax.legend(fontsize=7)
    save(fig, "fig_dem_4_9.png")

    dilations = [0.0, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0]
    drops = pd.DataFrame([{"dilation": dl, "seed": sd, "e_eff": dem.effective_restitution(
        scene.replace(seed=sd), dilation=dl)["e_eff"]} for dl in dilations for sd in range(a.seeds)])
    de = drops.groupby("dilation").e_eff.agg(["mean", "std"]).reset_index()
    e_sn = bb.restitution_from_threshold(gamma_c, "saddle-node")
    fig, ax = plt.subplots(figsize=(6, 3.8))
    ax.plot(drops.dilation, drops.e_eff, ".", color="0.6", ms=4, label="each seed")
    ax.errorbar(de.dilation, de["mean"], yerr=de["std"], fmt="o-", color="C0", capsize=2,
                label=f"drop test, mean ± seed std ({a.seeds} seeds)")
    ax.axhline(0.11, color="k", ls=":", lw=0.8)
    ax.text(0.02, 0.115, "thesis drop test: 0.11", fontsize=7)
    ax.axhline(e_sn, color="C3", ls="--", lw=0.8)
    ax.text(0.02, e_sn + 0.005, f"map's e from Γc = {gamma_c:.2f} (4.12): {e_sn:.2f}", fontsize=7,
            color="C3")
    for gamma, col in ((1.7, "C1"), (1.8, "C2")):
        d = dil_impact[gamma]
        ax.axvspan(d["mean"] - d["std"], d["mean"] + d["std"], color=col, alpha=0.2,
                   label=f"vibrated bed's dilation at impact, Γ = {gamma}")
    ax.set_xscale("symlog", linthresh=0.02)
    ax.set_xlabel("dilation of the dropped bed (height above the lowest centres x (1 + dilation))")
    ax.set_ylabel(r"effective restitution $e_\mathrm{eff}$")
    ax.set_title("Drop test of the Table 4.1 bed (2 d drop onto a fixed floor)", fontsize=8)
    ax.legend(fontsize=6, loc="upper right")
    save(fig, "fig_dem_effective_restitution.png")

    compact = drops[drops.dilation == 0].e_eff
    result = {"gamma_c": gamma_c, "transient_s": a.transient, "average_s": a.average,
              "seeds": a.seeds,
              "e_from_gamma_c_saddle_node": e_sn,
              "e_from_gamma_c_period_doubling": bb.restitution_from_threshold(
                  max(gamma_c, 1.0), "period-doubling"),
              "e_eff_drop_mean": float(compact.mean()), "e_eff_drop_std": float(compact.std(ddof=1)),
              "e_eff_vs_dilation": de.to_dict(orient="records"),
              "dilation_at_impact": dil_impact,
              "thesis": {"gamma_c": "1.7-1.8", "e_eff_drop": 0.11, "e_from_gamma_c": 0.27},
              "dissipated_share": diss, "expansion": summ.to_dict(orient="records")}
    (HERE / "data" / "shallow.json").write_text(json.dumps(result, indent=2, default=float))
    print(json.dumps({k: v for k, v in result.items() if k != "expansion"}, indent=1, default=float))


if __name__ == "__main__":
    main()
