"""Shallow bed (Table 4.1: 100 frictionless discs, W/d = 25, h0/d = 4, e = 0.8,
periodic, 20 Hz): expansion vs Gamma (fig 4.8) with the sudden expansion
located, granular temperature vs time at Gamma = 1.7 and 1.8 (fig 4.9), and
the drop-test effective restitution against the e that the map infers from
the measured critical Gamma (ch. 4.4). Writes ``fig_dem_4_8.png``,
``fig_dem_4_9.png`` and ``data/shallow.json`` (+ ``data/shallow.parquet``)."""
from __future__ import annotations

import argparse
import json
import math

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


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--transient", type=float, default=2.0, help="s (thesis: 5)")
    ap.add_argument("--average", type=float, default=3.0, help="s (thesis: 5)")
    a = ap.parse_args()
    scene = dem.Scene.preset("table_4_1")
    pts = dem.grid(scene=[scene.to_toml()], gamma=list(GAMMAS), seed=list(range(a.seeds)),
                   transient=[a.transient], average=[a.average])
    raw = dem.run_sweep(expansion_point, pts, HERE / "data" / "shallow.parquet")
    ok = raw[raw.error.isna()]
    summ = ok.groupby("gamma").expansion.agg(["mean", "std"]).reset_index()
    jumps = np.diff(summ["mean"].to_numpy())
    k = int(np.argmax(jumps[: int(np.searchsorted(summ.gamma, 3.0))]))
    gamma_c = float(0.5 * (summ.gamma.iloc[k] + summ.gamma.iloc[k + 1]))

    fig, ax = plt.subplots(figsize=(6, 4))
    ax.plot(ok.gamma, ok.expansion, ".", color="0.6", ms=3, label="each seed")
    ax.errorbar(summ.gamma, summ["mean"], yerr=summ["std"], fmt="o-", ms=3, color="C0",
                capsize=2, label=f"mean ± seed std ({a.seeds} seeds)")
    ax.axvline(gamma_c, color="C3", ls=":", lw=1)
    ax.text(gamma_c, ax.get_ylim()[1] * 0.9, f" sudden expansion at Γc ≈ {gamma_c:.2f}\n"
            " (thesis: 1.7-1.8)", fontsize=7, color="C3")
    ax.set_xlabel("Γ")
    ax.set_ylabel("(h_cm - h_cm,0) ω²/g")
    ax.set_title(f"Shallow bed expansion (Table 4.1; transient {a.transient} s, average "
                 f"{a.average} s; thesis 5 s + 5 s)", fontsize=8)
    ax.legend(fontsize=7)
    save(fig, "fig_dem_4_8.png")

    fig, ax = plt.subplots(figsize=(6, 3.5))
    diss = {}
    for gamma, col in ((1.7, "C0"), (1.8, "C3")):
        sim = dem.Simulation(scene.replace(gamma=gamma), samples_per_cycle=50)
        res = sim.run(12)
        p = res.probes[res.probes.cycle > 6]
        ax.plot(p.time - p.time.iloc[0], p.temperature, color=col, lw=1, label=f"Γ = {gamma}")
        tc = dem.measure.temperature_cycles(p)
        diss[gamma] = float(tc.dissipated.mean())
    ax.set_xlabel("time [s] (after 6 cycles)")
    ax.set_ylabel("granular temperature γ [m²/s²]")
    ax.set_yscale("log")
    ax.set_title("Granular temperature per unit mass (4.15), fig 4.9; share of cycles "
                 f"dissipated: Γ=1.7: {diss[1.7]:.0%}, Γ=1.8: {diss[1.8]:.0%}", fontsize=8)
    ax.legend(fontsize=7)
    save(fig, "fig_dem_4_9.png")

    drops = [dem.effective_restitution(scene.replace(seed=s)) for s in range(a.seeds)]
    e_eff = [d["e_eff"] for d in drops]
    result = {"gamma_c": gamma_c,
              "e_from_gamma_c_saddle_node": bb.restitution_from_threshold(gamma_c, "saddle-node"),
              "e_from_gamma_c_period_doubling": bb.restitution_from_threshold(
                  max(gamma_c, 1.0), "period-doubling"),
              "e_eff_drop_mean": float(np.mean(e_eff)), "e_eff_drop_std": float(np.std(e_eff, ddof=1)),
              "thesis": {"gamma_c": "1.7-1.8", "e_eff_drop": 0.11, "e_from_gamma_c": 0.27},
              "dissipated_share": diss, "expansion": summ.to_dict(orient="records")}
    (HERE / "data" / "shallow.json").write_text(json.dumps(result, indent=2, default=float))
    print(json.dumps({k: v for k, v in result.items() if k != "expansion"}, indent=1, default=float))


if __name__ == "__main__":
    main()
