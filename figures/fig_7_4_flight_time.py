"""Fig 7.4: flight time of the completely inelastic ball vs Gamma (1 to 8),
with the characteristic values computed, not read off."""
import math

import matplotlib.pyplot as plt
import numpy as np

import bounceball as bb
from _common import save


def main():
    gammas = np.linspace(1.0, 8.0, 1401)
    d = bb.bifurcation_diagram(gammas, 0.0, n_transient=400, n_record=64)
    fig, ax = plt.subplots(figsize=(6.5, 4))
    ax.plot(d.gamma, d.value, ",", color="k")
    marks = {
        "Γ₁ = π": bb.thresholds(0.0)[0],
        "Δt = T at √(π²+1)": bb.gamma_flight_reaches_period(),
        "Γ'₁ = √(π²+4)": bb.thresholds(0.0)[1],
        "Γ*₁": bb.gamma_star(),
        "Γ₂ = 2π": bb.thresholds(0.0, 2)[0],
        "Γ'₂": bb.thresholds(0.0, 2)[1],
    }
    for i, (name, g) in enumerate(marks.items()):
        ax.axvline(g, color=f"C{i}", lw=0.8, ls="--")
        ax.text(g, 2.6 - 0.18 * i, f" {name} = {g:.3f}", color=f"C{i}", fontsize=7)
    ax.set_xlabel("Γ = aω²/g")
    ax.set_ylabel("flight time Δt / T")
    ax.set_ylim(0, 2.8)
    ax.set_title("Completely inelastic ball: flight times on the attractor (fig 7.4)", fontsize=9)
    save(fig, "fig_7_4_flight_time.png")


if __name__ == "__main__":
    main()
