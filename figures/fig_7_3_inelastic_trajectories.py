"""Fig 7.3: completely inelastic ball at Gamma = 2.0, 3.4, 4.0, 6.0; for the
period-doubled cases both possible (cycle-shifted) trajectories are drawn,
as in the two-ball kink model. Periods count drive cycles."""
import matplotlib.pyplot as plt

import bounceball as bb
from bounceball.plot import plot_trajectory
from _common import save


def main():
    fig, axes = plt.subplots(2, 2, figsize=(8, 5.5), sharex=True, layout="constrained")
    for ax, gamma in zip(axes.flat, (2.0, 3.4, 4.0, 6.0)):
        m = bb.two_ball(gamma, 0.0, 2 * 3.141592653589793, n_cycles=4, transient_cycles=50)
        f = m.frame
        plot_trajectory(f.rename(columns={"ball_a": "ball"}), ax, ball_label="ball A",
                        plate_label="plate", color="C0")
        if m.out_of_phase:
            t = (f.phase - f.phase.iloc[0]) / (2 * 3.141592653589793)
            ax.plot(t, f.ball_b, color="C1", lw=1.3, ls="--", label="ball B (one cycle later)")
        att = bb.flight_times(gamma, 0.0)
        every = "every cycle" if att.period == 1 else f"every {att.period} cycles"
        ax.set_title(f"Γ = {gamma}: repeats {every}; flights "
                     + ", ".join(f"{x:.3f}" for x in att.flight_times) + " T"
                     + ("; B out of phase" if m.out_of_phase else ""), fontsize=8)
        ax.set_xlabel("")
        ax.set_ylabel("")
    for ax in axes[1]:
        ax.set_xlabel("time / T")
    for ax in axes[:, 0]:
        ax.set_ylabel("height  P = p ω²/g")
    fig.legend(*axes[1, 0].get_legend_handles_labels(), loc="outside lower center", ncols=3,
               fontsize=8, frameon=False)
    fig.suptitle("Completely inelastic ball (7.1)-(7.3)", fontsize=10)
    save(fig, "fig_7_3_inelastic_trajectories.png")


if __name__ == "__main__":
    main()
