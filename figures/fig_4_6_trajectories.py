"""Fig 4.6: ball and plate trajectories for e = 0.25 at Gamma = 1.8, 1.9, 2.5
(chattering to rest each cycle; period-1 fixed point; period-doubled motion).
Periods count drive cycles; "flights" lists the distinct flight times of one
repetition (chattering bounces shorter than 0.01 T are counted, not listed)."""
import matplotlib.pyplot as plt

import bounceball as bb
from bounceball.plot import plot_trajectory
from _common import save

E = 0.25


def describe(att) -> str:
    every = "every cycle" if att.period == 1 else f"every {att.period} cycles"
    times = ", ".join(f"{x:.3f}" for x in att.flight_times)
    short = f" + {att.n_short_flights} chattering bounces" if att.n_short_flights else ""
    return f"repeats {every}; flights {times} T{short}"


def main():
    fig, axes = plt.subplots(3, 1, figsize=(6.5, 7), sharex=True, layout="constrained")
    for ax, gamma in zip(axes, (1.8, 1.9, 2.5)):
        # below Gamma_1 start at rest; above it next to the stable fixed point
        # (the chattering motion coexists with it, see bb.attractors)
        if gamma > bb.thresholds(E)[0]:
            ph, v = bb.find_fixed_point(gamma, E)
            start = (ph + 1e-3, v + 1e-3)
        else:
            start = (0.0, None)
        att = bb.flight_times(gamma, E, *start, n_transient=20000)
        plot_trajectory(bb.trajectory(gamma, E, 4, *start, skip_cycles=200), ax)
        ax.set_title(f"Γ = {gamma}: {describe(att)}", fontsize=8)
        ax.set_xlabel("")
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside lower center", ncols=2,
               fontsize=8, frameon=False)
    axes[-1].set_xlabel("time / T (after 200 cycles of transient)")
    fig.suptitle(f"Ball on a vibrating plate, e = {E} (Γ₁ = {bb.thresholds(E)[0]:.3f}, "
                 f"Γ'₁ = {bb.thresholds(E)[1]:.3f})", fontsize=10)
    save(fig, "fig_4_6_trajectories.png")


if __name__ == "__main__":
    main()
