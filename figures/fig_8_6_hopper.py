"""Fig 8.6 model curves: vibrated hopper discharge D/D0 vs Gamma (8.5)-(8.6)
for several impact durations dphi; the model stops where the bed would land
after the end of the cycle."""
import matplotlib.pyplot as plt
import numpy as np

from bounceball import hopper
from _common import save


def main():
    gammas = np.linspace(0.0, 3.2, 641)
    fig, ax = plt.subplots(figsize=(6, 4))
    for dphi in (0.05, 0.2, 0.5, 1.0):
        c = hopper.discharge_curve(gammas, dphi)
        ax.plot(c.gamma, c.ratio, label=f"Δφ = {dphi}")
    ax.axvline(hopper.validity_limit(), color="k", ls=":", lw=0.8)
    ax.text(hopper.validity_limit(), 1.02, " landing leaves the cycle", fontsize=7)
    ax.set_xlabel("Γ")
    ax.set_ylabel("D / D₀")
    ax.set_ylim(0, 1.1)
    ax.set_title("Effective-gravity hopper discharge model (8.5)-(8.6)", fontsize=9)
    ax.legend(fontsize=8)
    save(fig, "fig_8_6_hopper.png")


if __name__ == "__main__":
    main()
