"""Impact-phase bifurcation diagram for e = 0.5 with the Lyapunov exponent."""
import math

import matplotlib.pyplot as plt
import numpy as np

import bounceball as bb
from _common import save

E = 0.5


def main():
    gammas = np.linspace(0.8, 5.0, 1201)
    d = bb.bifurcation_diagram(gammas, E, "impact_phase", n_transient=3000, n_record=200,
                               min_flight_time=0.01)
    lam = bb.lyapunov_sweep(gammas[::4], E, n_transient=3000, n_record=4000)
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(6.5, 6), sharex=True,
                                 gridspec_kw={"height_ratios": [3, 1]})
    ax.plot(d.gamma, d.value / (2 * math.pi), ",", color="k")
    for m in (1, 2):
        g, gp = bb.thresholds(E, m)
        for x, name in ((g, f"Γ{m}"), (gp, f"Γ'{m}")):
            ax.axvline(x, ls="--", lw=0.7, color="C0")
            ax.text(x, 1.01, name, fontsize=7, color="C0")
    ax.set_ylabel("impact phase  φ mod 2π  / 2π")
    ax.set_ylim(0, 1)
    ax.set_title(f"Impact phases on the attractor, e = {E} (start at rest; flights ≥ 0.01 T)", fontsize=9)
    finite = np.isfinite(lam.lyapunov)
    bx.plot(lam.gamma[finite], lam.lyapunov[finite], ".", ms=2, color="C3")
    bx.plot(lam.gamma[~finite], np.full((~finite).sum(), bx.get_ylim()[0] if finite.any() else -1),
            "|", color="C2", ms=4, label="rides the plate (λ = -∞)")
    bx.axhline(0, color="k", lw=0.6)
    bx.set_ylabel("Lyapunov λ / impact")
    bx.set_xlabel("Γ")
    bx.legend(fontsize=7, loc="lower right")
    save(fig, "fig_impact_phase_e05.png")


if __name__ == "__main__":
    main()
