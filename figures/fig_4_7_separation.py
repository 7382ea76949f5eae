"""Fig 4.7 analogue: largest ball-plate separation vs Gamma for e = 0.25."""
import matplotlib.pyplot as plt
import numpy as np

import bounceball as bb
from _common import save

E = 0.25


def main():
    gammas = np.linspace(1.0, 4.0, 901)
    d = bb.bifurcation_diagram(gammas, E, "separation", n_transient=2000, n_record=100,
                               min_flight_time=0.01)
    peak = d.groupby("gamma").value.max()
    # the period-1 fixed point (4.10)-(4.11) where it is stable: its basin is
    # small, so starts at rest stay on the chattering motion past Gamma_1
    from bounceball.flight import max_separation
    g1, g1p = bb.thresholds(E)
    gfp = gammas[(gammas > g1) & (gammas < g1p)]
    sep_fp = []
    for g in gfp:
        node = bb.fixed_points(g, E).query("branch == 1").iloc[0]
        sep_fp.append(max_separation(node.phase, node.relative_velocity, g, 2 * np.pi))
    g1, g1p = bb.thresholds(E)
    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax.plot(d.gamma, d.value, ",", color="0.5", label="each flight")
    ax.plot(peak.index, peak.values, color="C3", lw=1, label="maximum, start at rest on the plate")
    ax.plot(gfp, sep_fp, color="C0", lw=1.5, ls="--", label="stable period-1 fixed point")
    for g, name in ((g1, "Γ₁"), (g1p, "Γ'₁"), (bb.thresholds(E, 2)[0], "Γ₂")):
        ax.axvline(g, ls="--", lw=0.8, color="k")
        ax.text(g, ax.get_ylim()[1] * 0.92, f" {name}={g:.2f}", fontsize=7)
    ax.set_xlabel("Γ")
    ax.set_ylabel("max separation  (p - b) ω²/g")
    ax.set_title(f"Ball-plate separation, e = {E}: the sudden expansion at Γ₁ (fig 4.7)", fontsize=9)
    ax.legend(fontsize=7, loc="center right")
    save(fig, "fig_4_7_separation.png")


if __name__ == "__main__":
    main()
