"""Fig 4.6: ball and plate trajectories for e = 0.25 at Gamma = 1.8, 1.9, 2.5
(chattering to rest each cycle; period-1 fixed point; period-2)."""
import math

import matplotlib.pyplot as plt

import bounceball as bb
from _common import save

E = 0.25


def main():
    fig, axes = plt.subplots(3, 1, figsize=(6.5, 7), sharex=True)
    for ax, gamma in zip(axes, (1.8, 1.9, 2.5)):
        # below Gamma_1 start at rest; above it next to the stable fixed point
        # (the chattering motion coexists with it, see bb.attractors)
        if gamma > bb.thresholds(E)[0]:
            ph, v = bb.find_fixed_point(gamma, E)
            start = (ph + 1e-3, v + 1e-3)
        else:
            start = (0.0, None)
        att = bb.flight_times(gamma, E, *start, n_transient=20000)
        tr = bb.trajectory(gamma, E, 4, *start, skip_cycles=200)
        t = (tr.phase - tr.phase[0]) / (2 * math.pi)
        ax.plot(t, tr.plate, color="0.4", lw=1, label="plate  B = Γ sin φ")
        ax.plot(t, tr.ball, color="C3", lw=1.3, label="ball  P(φ)")
        times = ", ".join(f"{x:.3f}" for x in att.flight_times)
        ax.set_title(f"Γ = {gamma}: {att.kind}; flight times {times} T"
                     + (f" (+{att.n_short_flights} chattering bounces)" if att.n_short_flights else ""),
                     fontsize=8)
        ax.set_ylabel("height  P = p ω²/g")
    axes[0].legend(loc="upper right", fontsize=7)
    axes[-1].set_xlabel("time / T (after 200 cycles of transient)")
    g1, g1p = bb.thresholds(E)
    fig.suptitle(f"Ball on a vibrating plate, e = {E} (Γ₁ = {g1:.3f}, Γ'₁ = {g1p:.3f})", fontsize=10)
    save(fig, "fig_4_6_trajectories.png")


if __name__ == "__main__":
    main()
