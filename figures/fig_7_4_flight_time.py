"""Fig 7.4: flight time of the completely inelastic ball vs Gamma (1 to 8),
with the characteristic values computed, not read off."""
import matplotlib.pyplot as plt
import numpy as np

import bounceball as bb
from bounceball.plot import plot_bifurcation
from _common import save


def main():
    gammas = np.linspace(1.0, 8.0, 1401)
    d = bb.bifurcation_diagram(gammas, 0.0, n_transient=400, n_record=64)
    fig, ax = plt.subplots(figsize=(7.5, 4))
    marks = {
        "Γ₁": (bb.thresholds(0.0)[0], "π"),
        "Δt=T": (bb.gamma_flight_reaches_period(), "√(π²+1), flight from rest lasts T"),
        "Γ'₁": (bb.thresholds(0.0)[1], "√(π²+4)"),
        "Γ*₁": (bb.gamma_star(), "short flight vanishes"),
        "Γ₂": (bb.thresholds(0.0, 2)[0], "2π"),
        "Γ'₂": (bb.thresholds(0.0, 2)[1], "√(4π²+4)"),
    }
    plot_bifurcation(d, ax, thresholds=marks)
    ax.set_ylim(0, 2.8)
    ax.set_title("Completely inelastic ball: flight times on the attractor from rest (fig 7.4)",
                 fontsize=9)
    save(fig, "fig_7_4_flight_time.png")


if __name__ == "__main__":
    main()
