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
from _common import ALT, HERE, first_crossing as _cross, save

COLORS = {"period-1": "C0", "period-2": "C3", "period-3": "C4", "period-4": "C1", "chaotic": "0.5"}
LABELS = {"chaotic": "irregular (no period within 0.05 T)"}


def stem(h0, width_d=40):
    return f"deep_h{h0}" + ("" if width_d == 40 else f"_w{width_d}")


def load(h0, width_d=40):
    raw = pd.read_parquet(HERE / "data" / f"{stem(h0, width_d)}.parquet")
    summ = pd.read_csv(HERE / "data" / f"{stem(h0, width_d)}_summary.csv")
    return raw, summ


LONG = 1.45   # T: longer than the map's period-2 long flight (<= 1.38), as its single flight above Gamma*_1 (>= 1.5)
RATE = 0.75   # flights per cycle halfway from 1 (a flight a cycle) to 1/2 (one every 2 cycles)


def flight_rate(raw: pd.DataFrame) -> pd.Series:
    """Flights per drive cycle after the transient, pooled over seeds, per Gamma.
    Period-1 and period-2 (short + long) beds take one flight a cycle; above
    Gamma*_1 the ball (and the bed) takes one long flight every second cycle."""
    ok = raw[raw.error.isna()]
    n = ok.all_flights.apply(len)
    cyc = ok.cycles - ok.transient_cycles
    return (n.groupby(ok.gamma).sum() / cyc.groupby(ok.gamma).sum()).sort_index()


def thresholds_from(summ: pd.DataFrame, raw: pd.DataFrame | None = None) -> dict:
    """Gamma'_1: where the odd/even flight alternation first exceeds ALT.
    Gamma*_1 (one flight time again, the long flight spanning two cycles):
    where the flights per cycle first fall below RATE above Gamma'_1 (for the
    map this is exactly its Gamma*_1). Older sweeps without the alternation
    column fall back to the period classification (first majority period-2)."""
    g = summ.gamma.to_numpy()
    if "dem_alternation" in summ:
        alt = summ.dem_alternation.to_numpy()
        gp, i = _cross(g, alt, ALT)
        gs, fewest = None, None
        if i is not None and raw is not None and "all_flights" in raw:
            rate = flight_rate(raw)
            rg = rate.index.to_numpy()
            gs = _cross(rg, rate.to_numpy(), RATE, start=int(np.searchsorted(rg, gp)),
                        rising=False)[0]
            above = rate[rate.index > gp]
            if len(above):
                g_min = float(above.idxmin())
                ok = raw[raw.error.isna() & np.isclose(raw.gamma, g_min)]
                fl = np.concatenate([np.asarray(f, float) for f in ok.all_flights])
                long = fl[fl > LONG]
                fewest = {"gamma": g_min, "flights_per_cycle": float(above.min()),
                          f"share_of_flights_over_{LONG}_T": float(len(long) / max(len(fl), 1)),
                          "median_long_flight_T": float(np.median(long)) if len(long) else None}
        return {"gamma_prime": gp, "gamma_star": gs, "fewest_flights_above_gamma_prime": fewest,
                "method": f"Γ'1: alternation > {ALT} T; Γ*1: flights per cycle < {RATE}"}
    kind = summ.dem_kind.to_numpy()
    p2 = np.where(kind == "period-2")[0]
    gp = float(0.5 * (g[p2[0]] + g[p2[0] - 1])) if p2.size and p2[0] > 0 else None
    return {"gamma_prime": gp, "gamma_star": None, "method": "first period-2 (majority)"}


def main():
    depths = [h for h in (10, 20, 40) if (HERE / "data" / f"deep_h{h}_summary.csv").exists()]
    if 20 not in depths:
        raise SystemExit("run figures/dem_deep_sweep.py first")
    curve = bb.bifurcation_diagram(np.linspace(1.0, 7.2, 1241), 0.0, n_transient=300, n_record=32)
    full = (HERE / "data" / f"{stem(20, 100)}_summary.csv").exists()
    width_main = 100 if full else 40
    raw, summ = load(20, width_main)
    fig = plt.figure(figsize=(10.5, 4.8))
    gs_ = fig.add_gridspec(2, 3)
    ax = fig.add_subplot(gs_[:, :2])
    ax_alt = fig.add_subplot(gs_[0, 2])
    ax_rate = fig.add_subplot(gs_[1, 2], sharex=ax_alt)
    ax.plot(curve.gamma, curve.value, ",", color="0.6", label="inelastic ball (fig 7.4)")
    ok = raw[raw.error.isna()]
    if "all_flights" in ok:   # every detected flight (newer sweeps record them)
        for g, fl in zip(ok.gamma, ok.all_flights):
            ax.plot(np.full(len(fl), g), fl, ".", color="C2", ms=2, alpha=0.4)
    for k, col in (("flight_1", "C0"), ("flight_2", "C3")):
        ax.plot(ok.gamma, ok[k], ".", color=col, ms=4, alpha=0.5)
    for k, col in (("1", "C0"), ("2", "C3")):
        ax.errorbar(summ.gamma, summ[f"dem_flight_{k}"], yerr=summ[f"dem_seed_std_{k}"],
                    fmt="o-", ms=3, lw=0.8, color=col, capsize=2,
                    label=f"DEM flight {k} (mean ± seed std)")
    if full:   # the narrowed bed beside the full-width one
        s40 = load(20)[1]
        ax.plot(s40.gamma, s40.dem_flight_1, "-", color="C0", lw=0.6, alpha=0.6,
                label="DEM flight 1, W/d = 40")
        ax.plot(s40.gamma, s40.dem_flight_2, "-", color="C3", lw=0.6, alpha=0.6)
    irr = summ[~summ.dem_kind.str.startswith("period")]
    ax.plot(irr.gamma, np.full(len(irr), 0.06), "x", color="0.3", ms=5,
            label="DEM irregular (no period within 0.05 T)")
    data = {h: load(h) for h in depths}   # (raw, summary) per depth at W/d = 40
    thr = {h: thresholds_from(data[h][1], data[h][0]) for h in depths}
    if full:
        thr["20_w100"] = thresholds_from(summ, raw)
    t20 = thr["20_w100" if full else 20]
    map_gp, map_gs = bb.thresholds(0.0)[1], bb.gamma_star()
    for x, name, col in ((map_gp, "map Γ'₁", "k"), (map_gs, "map Γ*₁", "k"),
                         (t20["gamma_prime"], "DEM Γ'₁", "C3"), (t20["gamma_star"], "DEM Γ*₁", "C3")):
        if x:
            ax.axvline(x, ls="--" if col == "k" else ":", color=col, lw=0.8)
            ax.text(x, 2.55, f" {name}={x:.2f}", fontsize=6.5, color=col, rotation=90, va="top")
    ax.set_xlabel("Γ")
    ax.set_ylabel("flight time / T")
    ax.set_ylim(0, 2.6)
    ax.set_title(f"Deep bed (Table 3.1 parameters, h0/d = 20, W/d = {width_main}, 3 seeds) "
                 "vs the inelastic ball", fontsize=8)
    ax.legend(fontsize=6.5, loc="upper left")
    sets = [(f"h0/d={h}, W/d=40", data[h]) for h in depths]
    if full:
        sets.append(("h0/d=20, W/d=100", (raw, summ)))
    for lab, (r_, s_) in sets:
        sty = "k.-" if "100" in lab else "o-"
        if "dem_alternation" in s_:
            ax_alt.plot(s_.gamma, s_.dem_alternation, sty, ms=2, lw=0.8, label=lab)
        if "all_flights" in r_:
            fr = flight_rate(r_)
            ax_rate.plot(fr.index, fr.to_numpy(), sty, ms=2, lw=0.8, label=lab)
    ax_alt.axhline(ALT, color="k", lw=0.6, ls=":")
    ax_alt.set_ylabel("odd/even alternation [T]", fontsize=7)
    ax_alt.set_title(f"Γ'₁: alternation first > {ALT} T", fontsize=7)
    ax_alt.legend(fontsize=5.5)
    ax_rate.axhline(RATE, color="k", lw=0.6, ls=":")
    ax_rate.set_ylabel("flights per cycle", fontsize=7)
    ax_rate.set_xlabel("Γ")
    ax_rate.set_title(f"Γ*₁: flights per cycle first < {RATE} above Γ'₁", fontsize=7)
    for a_ in (ax_alt, ax_rate):
        a_.tick_params(labelsize=6)
    fig.tight_layout()
    save(fig, "fig_dem_7_4_overlay.png")

    fig, ax = plt.subplots(figsize=(7, 3.2))
    for yi, h in enumerate(depths):
        r, s = data[h]
        for g, k in zip(s.gamma, s.dem_kind):
            ax.scatter(g, h, color=COLORS.get(k, "k"), marker="s", s=60)
        if "dem_alternation" in s:
            big = s[s.dem_alternation > ALT]
            ax.scatter(big.gamma, np.full(len(big), h), facecolor="none", edgecolor="k", marker="o",
                       s=110, lw=0.8)
        fr = flight_rate(r) if "all_flights" in r else pd.Series(dtype=float)
        slow = fr[fr < RATE]
        ax.scatter(slow.index, np.full(len(slow), h), color="w", marker="v", s=14)
    for k, c in COLORS.items():
        ax.scatter([], [], color=c, marker="s", label=LABELS.get(k, k))
    ax.scatter([], [], facecolor="none", edgecolor="k", marker="o", label=f"alternation > {ALT} T")
    ax.scatter([], [], color="w", edgecolor="k", marker="v", s=14,
               label=f"< {RATE} flights per cycle (long flights over 2 cycles)")
    ax.set_yticks(depths)
    ax.set_ylim(min(depths) - 8, max(depths) + 8)
    ax.set_xlabel("Γ")
    ax.set_ylabel("h0/d")
    ax.legend(fontsize=6, ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.22))
    fig.suptitle("DEM flight behaviour (majority of 3 seeds; Table 3.1 parameters, W/d = 40)",
                 fontsize=8)
    save(fig, "fig_dem_phase_map.png")
    result = {"map": {"gamma_prime": map_gp, "gamma_star": map_gs},
              "dem": {str(h): v for h, v in thr.items()},
              "dem_note": "keys: h0/d at W/d = 40; '20_w100': h0/d = 20 at the thesis's W/d = 100",
              "thesis_simulation": {"gamma_prime": 3.6, "gamma_star": 4.8},
              "thesis_experiment_gamma_prime": {"10": 4.2, "40": 3.0}}
    (HERE / "data" / "deep_thresholds.json").write_text(json.dumps(result, indent=2, ensure_ascii=False))
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
