"""Fig 7.4 overlay (DEM deep bed vs the inelastic ball) and a flight-behaviour
phase map over (Gamma, h0/d) in the spirit of fig 3.8, from the sweeps of
``dem_deep_sweep.py`` (run first; ``make figures-dem`` does both)."""
from __future__ import annotations

import json
import pathlib

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

import bounceball as bb
from _common import HERE, save

COLORS = {"period-1": "C0", "period-2": "C3", "period-3": "C4", "period-4": "C1", "chaotic": "0.5"}


def load(h0):
    raw = pd.read_parquet(HERE / "data" / f"deep_h{h0}.parquet")
    summ = pd.read_csv(HERE / "data" / f"deep_h{h0}_summary.csv")
    return raw, summ


def thresholds_from(summ: pd.DataFrame) -> dict:
    """Gamma'_1: between the last period-1 and the first period-2 Gamma (majority
    of seeds); Gamma*_1: first Gamma above it with a single flight time longer than T."""
    g = summ.gamma.to_numpy()
    kind = summ.dem_kind.to_numpy()
    out = {"gamma_prime": None, "gamma_star": None}
    p2 = np.where(kind == "period-2")[0]
    if p2.size:
        i = p2[0]
        out["gamma_prime"] = float(0.5 * (g[i] + g[i - 1])) if i > 0 else float(g[i])
        after = np.where((np.arange(len(g)) > i) & (kind == "period-1")
                         & (summ.dem_flight_1.to_numpy() > 1.0))[0]
        if after.size:
            j = after[0]
            out["gamma_star"] = float(0.5 * (g[j] + g[j - 1]))
    return out


def main():
    depths = [h for h in (10, 20, 40) if (HERE / "data" / f"deep_h{h}.parquet").exists()]
    if 20 not in depths:
        raise SystemExit("run figures/dem_deep_sweep.py first")
    curve = bb.bifurcation_diagram(np.linspace(1.0, 7.2, 1241), 0.0, n_transient=300, n_record=32)
    raw, summ = load(20)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(curve.gamma, curve.value, ",", color="0.6", label="inelastic ball (fig 7.4)")
    ok = raw[raw.error.isna()]
    for k, col in (("flight_1", "C0"), ("flight_2", "C3")):
        ax.plot(ok.gamma, ok[k], ".", color=col, ms=4, alpha=0.5)
    for k, col in (("1", "C0"), ("2", "C3")):
        ax.errorbar(summ.gamma, summ[f"dem_flight_{k}"], yerr=summ[f"dem_seed_std_{k}"],
                    fmt="o-", ms=3, lw=0.8, color=col, capsize=2,
                    label=f"DEM flight {k} (mean ± seed std)")
    thr = {h: thresholds_from(load(h)[1]) for h in depths}
    t20 = thr[20]
    map_gp, map_gs = bb.thresholds(0.0)[1], bb.gamma_star()
    for x, name, col in ((map_gp, "map Γ'₁", "k"), (map_gs, "map Γ*₁", "k"),
                         (t20["gamma_prime"], "DEM Γ'₁", "C3"), (t20["gamma_star"], "DEM Γ*₁", "C3")):
        if x:
            ax.axvline(x, ls="--" if col == "k" else ":", color=col, lw=0.8)
            ax.text(x, 2.55, f" {name}={x:.2f}", fontsize=6.5, color=col, rotation=90, va="top")
    ax.set_xlabel("Γ")
    ax.set_ylabel("flight time / T")
    ax.set_ylim(0, 2.6)
    ax.set_title("Deep bed (Table 3.1 parameters, h0/d = 20, W/d = 40, 3 seeds) vs the inelastic ball",
                 fontsize=8)
    ax.legend(fontsize=6.5, loc="upper left")
    save(fig, "fig_dem_7_4_overlay.png")

    fig, ax = plt.subplots(figsize=(7, 2.8))
    for yi, h in enumerate(depths):
        s = load(h)[1]
        for g, k in zip(s.gamma, s.dem_kind):
            ax.scatter(g, h, color=COLORS.get(k, "k"), marker="s", s=60)
    for k, c in COLORS.items():
        ax.scatter([], [], color=c, marker="s", label=k)
    ax.set_yticks(depths)
    ax.set_xlabel("Γ")
    ax.set_ylabel("h0/d")
    ax.legend(fontsize=6.5, ncol=5, loc="upper center", bbox_to_anchor=(0.5, 1.3))
    ax.set_title("DEM flight behaviour (majority of 3 seeds)", fontsize=8, pad=28)
    save(fig, "fig_dem_phase_map.png")
    result = {"map": {"gamma_prime": map_gp, "gamma_star": map_gs},
              "dem": {str(h): thr[h] for h in depths},
              "thesis_simulation": {"gamma_prime": 3.6, "gamma_star": 4.8},
              "thesis_experiment_gamma_prime": {"10": 4.2, "40": 3.0}}
    (HERE / "data" / "deep_thresholds.json").write_text(json.dumps(result, indent=2))
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
