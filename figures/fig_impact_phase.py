"""Impact-phase bifurcation diagram for e = 0.5 with the Lyapunov exponent.

Every Gamma starts at rest on the plate. At e = 0.5 that start lands, almost
everywhere, on motions that chatter and ride the plate each repetition: they
repeat after many cycles with many flights (the bands of points), and riding
the plate makes them superstable (lambda = -inf, the rug in the lower panel).
The stable period-1 fixed point (4.10)-(4.11), which the start from rest
misses, is drawn for comparison.
"""
import math

import matplotlib.pyplot as plt
import numpy as np

import bounceball as bb
from bounceball.plot import plot_bifurcation, plot_lyapunov
from _common import save

E = 0.5


def main():
    gammas = np.linspace(0.8, 5.0, 1201)
    d = bb.bifurcation_diagram(gammas, E, "impact_phase", n_transient=3000, n_record=200,
                               min_flight_time=0.01)
    lam = bb.lyapunov_sweep(gammas[::4], E, n_transient=3000, n_record=4000)
    fig, (ax, bx) = plt.subplots(2, 1, figsize=(7.5, 6), sharex=True,
                                 gridspec_kw={"height_ratios": [3, 1]}, layout="constrained")
    plot_bifurcation(d, ax, thresholds="auto", label="each flight ≥ 0.01 T, start at rest")
    g1, g1p = bb.thresholds(E)
    gfp = np.linspace(g1, g1p, 200)
    node = [bb.fixed_points(g, E).query("branch == 1").iloc[0].phase for g in gfp]
    ax.plot(gfp, np.asarray(node) / (2 * math.pi), color="C0", lw=1.6,
            label="stable period-1 fixed point")
    ax.legend(loc="lower left", bbox_to_anchor=(1.01, 0.0), fontsize=7, frameon=False,
              borderaxespad=0.0)
    ax.set_xlabel("")
    ax.set_title(f"Impact phases on the attractor reached from rest, e = {E}", fontsize=9)
    plot_lyapunov(lam, bx)
    save(fig, "fig_impact_phase_e05.png")


if __name__ == "__main__":
    main()
