"""Fig 8.6 model curves: vibrated hopper discharge D/D0 vs Gamma (8.5)-(8.6)
for several impact durations dphi, over Gamma in [0, 4] as the thesis's
experiments. Above ~2.975 the bed lands in the next cycle, above
sqrt(pi^2 + 1) = 3.297 its flight lasts a whole period (no rest) and above
Gamma'_1 = 3.724 the flights alternate long and short (period 2); the model
there is the extension in ``bounceball.hopper`` (mean over the bed's
attractor, see that module)."""
import matplotlib.pyplot as plt

from bounceball.plot import plot_hopper
from _common import save


def main():
    fig, ax = plt.subplots(figsize=(6, 4))
    plot_hopper((0.01, 0.05, 0.2, 0.5, 1.0), ax=ax)
    ax.set_title("Effective-gravity hopper discharge model (8.5)-(8.6), extended", fontsize=9)
    save(fig, "fig_8_6_hopper.png")


if __name__ == "__main__":
    main()
