"""Impact-phase bifurcation diagram for e = 0.5, from rest and by
continuation, with the Lyapunov exponent.

Top: every Gamma starts at rest on the plate. At e = 0.5 that start lands,
almost everywhere, on motions that chatter and ride the plate each
repetition: they repeat after many cycles with many flights (the bands of
points), and riding the plate makes them superstable (lambda = -inf, the rug
in the lower panel). The stable period-1 fixed point (4.10)-(4.11), which the
start from rest misses, is drawn for comparison.

Middle: continuation (``bifurcation_diagram(..., mode="continuation")``):
the sweep up starts on the stable period-1 fixed point just above Gamma_1 and
each Gamma starts where the previous one ended, so the period-1 branch is
followed to Gamma'_1, where it period-doubles; the sweep down starts where the
sweep up ended. Where the two sweeps differ, two attractors coexist
(hysteresis).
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
    g1, g1p = bb.thresholds(E)
    start = bb.fixed_points(g1 + 0.01, E).query("branch == 1").iloc[0]
    cont = bb.bifurcation_diagram(gammas[gammas > g1 + 0.01], E, "impact_phase",
                                  mode="continuation", n_transient=1000, n_record=200,
                                  phase0=float(start.phase), velocity0=float(start.velocity),
                                  min_flight_time=0.01)
    lam = bb.lyapunov_sweep(gammas[::4], E, n_transient=3000, n_record=4000)
    fig, (ax, cx, bx) = plt.subplots(3, 1, figsize=(7.5, 8.6), sharex=True,
                                     gridspec_kw={"height_ratios": [3, 3, 1]},
                                     layout="constrained")
    plot_bifurcation(d, ax, thresholds="auto", label="each flight ≥ 0.01 T, start at rest")
    xlim = ax.get_xlim()
    gfp = np.linspace(g1, g1p, 200)
    node = [bb.fixed_points(g, E).query("branch == 1").iloc[0].phase for g in gfp]
    ax.plot(gfp, np.asarray(node) / (2 * math.pi), color="C0", lw=1.6,
            label="stable period-1 fixed point")
    ax.legend(loc="lower left", bbox_to_anchor=(1.01, 0.0), fontsize=7, frameon=False,
              borderaxespad=0.0)
    ax.set_xlabel("")
    ax.set_title(f"Impact phases on the attractor reached from rest (top) and by continuation "
                 f"(middle), e = {E}", fontsize=9)
    # the sweep up drawn over the sweep down: black shows only where the two differ
    # (hysteresis: coexisting attractors)
    up, down = cont[cont["sweep"] == "up"], cont[cont["sweep"] == "down"]
    plot_bifurcation(down, cx, thresholds="auto", color="k",
                     label="sweep down (visible\nwhere it differs)")
    plot_bifurcation(up, cx, thresholds=None, color="C1",
                     label="sweep up, from the\nperiod-1 fixed point")
    cx.set_xlabel("")
    plot_lyapunov(lam, bx)
    bx.set_title("Lyapunov exponent from rest", fontsize=8)
    bx.set_xlim(xlim)
    save(fig, "fig_impact_phase_e05.png")


if __name__ == "__main__":
    main()
