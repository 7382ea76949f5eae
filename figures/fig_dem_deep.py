"""Fig 7.4 overlay (DEM deep bed vs the inelastic ball) and a flight-behaviour
phase map over (Gamma, h0/d) in the spirit of fig 3.8, from the runs of
``dem_deep_sweep.py`` in the store ``data/deep`` (read back through
:class:`dem.studies.FlightsAgainstMap`; ``make figures-dem`` runs both)."""
from __future__ import annotations

import json

import matplotlib.pyplot as plt
import numpy as np

import bounceball as bb
from _common import HERE, save
from dem.analysis.measure import flight_thresholds, seed_thresholds
from dem.plot import plot_flight_kinds, plot_threshold_signals
from dem_deep_sweep import STORE, study_of

CLEAR = 0.3   # [T] an alternation no irregular bed below its doubling reaches here


def main():
    # every bed's runs (table) and per-Gamma summary, read back from the store; the
    # kinds are those of today's library whichever version wrote the runs
    data = {}
    for h, w in ((10, 40), (20, 40), (40, 40), (20, 100)):
        try:
            res = study_of(h, w).collect(STORE)
        except ValueError:                   # this bed not run yet
            continue
        data[h if w == 40 else f"{h}_w{w}"] = (res.table, res.comparison().summary)
    depths = [h for h in (10, 20, 40) if h in data]
    if 20 not in depths:
        raise SystemExit("run figures/dem_deep_sweep.py first")
    curve = bb.bifurcation_diagram(np.linspace(1.0, 7.2, 1241), 0.0, n_transient=300, n_record=32)
    full = "20_w100" in data
    width_main = 100 if full else 40
    raw, summ = data["20_w100" if full else 20]
    fig = plt.figure(figsize=(10.5, 4.8))
    gs_ = fig.add_gridspec(2, 3)
    ax = fig.add_subplot(gs_[:, :2])
    ax_alt = fig.add_subplot(gs_[0, 2])
    ax_rate = fig.add_subplot(gs_[1, 2], sharex=ax_alt)
    ax.plot(curve.gamma, curve.value, ",", color="0.6")
    ax.plot([], [], ".", color="0.6", ms=4, label="inelastic ball (fig 7.4)")   # a pixel would not show
    ok = raw[raw.error.isna()]
    if "all_flights" in ok:   # every detected flight (newer sweeps record them)
        for j, (g, fl) in enumerate(zip(ok.gamma, ok.all_flights)):
            ax.plot(np.full(len(fl), g), fl, ".", color="C2", ms=2, alpha=0.4,
                    label="every DEM flight after the transient" if j == 0 else None)
    for k, col in (("flight_1", "C0"), ("flight_2", "C3")):
        ax.plot(ok.gamma, ok[k], ".", color=col, ms=4, alpha=0.5,
                label=f"DEM flight {k[-1]} of each run (seed)")
    for k, col in (("1", "C0"), ("2", "C3")):
        ax.errorbar(summ.gamma, summ[f"dem_flight_{k}"], yerr=summ[f"dem_seed_std_{k}"],
                    fmt="o-", ms=3, lw=0.8, color=col, capsize=2,
                    label=f"DEM flight {k} (mean ± seed std)")
    if full:   # the narrowed bed beside the full-width one
        s40 = data[20][1]
        ax.plot(s40.gamma, s40.dem_flight_1, "-", color="C0", lw=0.6, alpha=0.6,
                label="DEM flight 1, W/d = 40")
        ax.plot(s40.gamma, s40.dem_flight_2, "-", color="C3", lw=0.6, alpha=0.6)
    irr = summ[~summ.dem_kind.str.startswith("period")]
    ax.plot(irr.gamma, np.full(len(irr), 0.06), "x", color="0.3", ms=5,
            label="DEM irregular (no repeat within 0.05 T)")
    # Gamma'_1 at the 0.1 T level, and where the doubling is clear (0.3 T): below the
    # doubling an irregular bed's alternation wanders up to about 0.15 T
    thr = {h: {**flight_thresholds(s_, r_), "seeds": seed_thresholds(r_),
               "clear_doubling": {"alternation_level": CLEAR,
                                  "gamma_prime": flight_thresholds(
                                      s_, r_, alternation_level=CLEAR)["gamma_prime"],
                                  "seeds": seed_thresholds(r_, alternation_level=CLEAR)}}
           for h, (r_, s_) in data.items()}
    t20 = thr["20_w100" if full else 20]
    map_gp, map_gs = bb.thresholds(0.0)[1], bb.gamma_star()
    for x, name, col in ((map_gp, "map Γ'₁", "k"), (map_gs, "map Γ*₁", "k"),
                         (t20["gamma_prime"], "DEM Γ'₁", "C3"), (t20["gamma_star"], "DEM Γ*₁", "C3")):
        if x:
            ax.axvline(x, ls="--" if col == "k" else ":", color=col, lw=0.8)
            ax.text(x, 2.55 if col == "k" else 2.05, f" {name}={x:.2f}", fontsize=6.5, color=col,
                    rotation=90, va="top")   # DEM labels lower: the two Γ'1 sit 0.03 apart
    ax.set_xlabel("Γ")
    ax.set_ylabel("flight time / T")
    ax.set_ylim(0, 2.6)
    ax.set_title(f"Deep bed (Table 3.1 parameters, h0/d = 20, W/d = {width_main}, 3 seeds) "
                 "vs the inelastic ball", fontsize=8)
    ax.legend(fontsize=6.5, loc="upper left")
    sets = {f"h0/d={h}, W/d=40": data[h] for h in depths}
    if full:
        sets["h0/d=20, W/d=100"] = (raw, summ)
    plot_threshold_signals(sets, ax_alt, ax_rate)
    fig.tight_layout()
    save(fig, "fig_dem_7_4_overlay.png")

    fig, ax = plt.subplots(figsize=(7, 3.2))
    plot_flight_kinds({h: data[h] for h in depths}, ax)
    fig.suptitle("DEM flight behaviour (majority of 3 seeds; Table 3.1 parameters, W/d = 40; "
                 "period-n: repeats every n drive cycles)", fontsize=8)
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
