"""Fig 4.7 analogue: largest ball-plate separation vs Gamma for e = 0.25.

Starts at rest on the plate stay on the chattering motion past Gamma_1 (the
period-1 fixed point's basin is small there, see ``bounceball.plot.basin_map``),
so the from-rest maximum jumps only near Gamma'_1; the stable period-1 fixed
point (4.10)-(4.11), which exists from Gamma_1, is drawn separately.
"""
import matplotlib.pyplot as plt
import numpy as np

import bounceball as bb
from bounceball.flight import max_separation
from bounceball.plot import plot_bifurcation
from _common import save

E = 0.25


def main():
    gammas = np.linspace(1.0, 4.0, 901)
    d = bb.bifurcation_diagram(gammas, E, "separation", n_transient=2000, n_record=100,
                               min_flight_time=0.01)
    peak = d.groupby("gamma").value.max()
    g1, g1p = bb.thresholds(E)
    gfp = gammas[(gammas > g1) & (gammas < g1p)]
    sep_fp = []
    for g in gfp:
        node = bb.fixed_points(g, E).query("branch == 1").iloc[0]
        sep_fp.append(max_separation(node.phase, node.relative_velocity, g, 2 * np.pi))
    fig, ax = plt.subplots(figsize=(7.5, 4))
    marks = {"Γ₁": g1, "Γ'₁": g1p, "Γ₂": bb.thresholds(E, 2)[0]}
    plot_bifurcation(d, ax, thresholds=marks, color="0.45",
                     label="each flight ≥ 0.01 T, start at rest")
    ax.plot(peak.index, peak.values, color="C3", lw=1, label="largest, start at rest")
    ax.plot(gfp, sep_fp, color="C0", lw=1.5, ls="--", label="stable period-1 fixed point")
    ax.legend(loc="lower left", bbox_to_anchor=(1.01, 0.0), fontsize=7, frameon=False,
              borderaxespad=0.0)
    ax.set_ylabel("largest separation  (p − b) ω²/g")
    ax.set_title(f"Largest ball-plate separation in a flight, e = {E} (fig 4.7)", fontsize=9)
    save(fig, "fig_4_7_separation.png")


if __name__ == "__main__":
    main()
