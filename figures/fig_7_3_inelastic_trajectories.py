"""Fig 7.3: completely inelastic ball at Gamma = 2.0, 3.4, 4.0, 6.0; for the
period-doubled cases both possible (cycle-shifted) trajectories are drawn,
as in the two-ball kink model."""
import math

import matplotlib.pyplot as plt

import bounceball as bb
from _common import save


def main():
    fig, axes = plt.subplots(2, 2, figsize=(8, 5.5), sharex=True)
    for ax, gamma in zip(axes.flat, (2.0, 3.4, 4.0, 6.0)):
        m = bb.two_ball(gamma, 0.0, 2 * math.pi, n_cycles=4, transient_cycles=50)
        f = m.frame
        t = (f.phase - f.phase.iloc[0]) / (2 * math.pi)
        ax.plot(t, f.plate, color="0.4", lw=1, label="plate")
        ax.plot(t, f.ball_a, color="C0", lw=1.3, label="ball A")
        if m.out_of_phase:
            ax.plot(t, f.ball_b, color="C1", lw=1.3, ls="--", label="ball B (one cycle later)")
        att = bb.flight_times(gamma, 0.0)
        ax.set_title(f"Γ = {gamma}: {att.kind}, Δt/T = "
                     + ", ".join(f"{x:.3f}" for x in att.flight_times)
                     + ("; out of phase possible" if m.out_of_phase else ""), fontsize=8)
        ax.legend(fontsize=6, loc="upper right")
    for ax in axes[1]:
        ax.set_xlabel("time / T")
    for ax in axes[:, 0]:
        ax.set_ylabel("height P")
    fig.suptitle("Completely inelastic ball (7.1)-(7.3)", fontsize=10)
    save(fig, "fig_7_3_inelastic_trajectories.png")


if __name__ == "__main__":
    main()
