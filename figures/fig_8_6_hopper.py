"""Fig 8.6 model curves: vibrated hopper discharge D/D0 vs Gamma (8.5)-(8.6)
for several impact durations dphi; each curve stops where its bed would land
after the end of the cycle (phi_1 + dphi > 2 pi), exactly at
``bounceball.hopper.validity_limit(dphi)``; as dphi -> 0 the end moves to
validity_limit(0), where the flight alone fills the cycle (dotted)."""
import matplotlib.pyplot as plt

from bounceball.plot import plot_hopper
from _common import save


def main():
    fig, ax = plt.subplots(figsize=(6, 4))
    plot_hopper((0.01, 0.05, 0.2, 0.5, 1.0), ax=ax)
    ax.set_title("Effective-gravity hopper discharge model (8.5)-(8.6)", fontsize=9)
    save(fig, "fig_8_6_hopper.png")


if __name__ == "__main__":
    main()
