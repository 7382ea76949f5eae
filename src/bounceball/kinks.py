"""Two-ball kink model (ch. 7.2): two completely inelastic balls on one
plate, started at different times. Kinks need parts of a bed to move out of
phase, which is possible only once the motion repeats over more than one
drive cycle (above Gamma'_1 = sqrt(pi^2 + 4), eq. 7.5)."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from .validation import check_count, check_gamma, check_int, check_real, check_restitution
from .orbit import MAX_SAMPLES, PHASE_MAX, trajectory

__all__ = ["TwoBallMotion", "two_ball", "kink_possible"]


@dataclass(frozen=True)
class TwoBallMotion:
    """Heights of two balls above the plate over the recorded cycles.

    Attributes
    ----------
    frame : pandas.DataFrame
        Columns ``phase``, ``plate``, ``ball_a``, ``ball_b`` (P units).
    out_of_phase : bool
        The two balls' heights differ after the transient (by more than
        ``1e-6 (1 + Gamma)``): the bed sections they stand for can form a kink.
    max_height_difference : float
        Largest ``|P_a - P_b|`` over the recorded cycles.
    """

    frame: pd.DataFrame
    out_of_phase: bool
    max_height_difference: float


def two_ball(gamma: float, start_a: float = 0.0, start_b: float = 2 * np.pi, *,
             restitution: float = 0.0, transient_cycles: int = 2000, n_cycles: int = 4,
             points_per_cycle: int = 400) -> TwoBallMotion:
    """Two balls placed at rest on the plate at phases ``start_a`` and
    ``start_b`` (e.g. one drive cycle apart); report whether they end up
    moving out of phase. Both are completely inelastic by default (7.1)-(7.3).

    Parameters
    ----------
    gamma : float
        ``Gamma`` in [0, 1e6].
    start_a, start_b : float
        Phases [rad] at which the balls are placed, ``|phase| <= 1e6``.
    restitution : float
        ``e`` in [0, 1] of both balls.
    transient_cycles : int
        Drive cycles dropped before recording, in [0, 1e6].
    n_cycles : int
        Drive cycles recorded, >= 1.
    points_per_cycle : int
        Samples per cycle, >= 2 (``n_cycles * points_per_cycle`` at most 2e7).
    """
    gamma = check_gamma(gamma)
    e = check_restitution(restitution)
    start_a = check_real("start_a", start_a, low=-PHASE_MAX, high=PHASE_MAX)
    start_b = check_real("start_b", start_b, low=-PHASE_MAX, high=PHASE_MAX)
    transient_cycles = check_count("transient_cycles", transient_cycles, 0, 1_000_000)
    n_cycles = check_count("n_cycles", n_cycles, 1, MAX_SAMPLES // 2)
    points_per_cycle = check_int("points_per_cycle", points_per_cycle, 2)
    if n_cycles * points_per_cycle > MAX_SAMPLES:
        raise ValueError(f"n_cycles * points_per_cycle must be at most {MAX_SAMPLES:g}, got "
                         f"{n_cycles} * {points_per_cycle}")
    skip = transient_cycles + max(start_a, start_b) / (2 * np.pi)
    ta = trajectory(gamma, e, n_cycles, start_a, None, skip_cycles=skip - start_a / (2 * np.pi),
                    points_per_cycle=points_per_cycle)
    tb = trajectory(gamma, e, n_cycles, start_b, None, skip_cycles=skip - start_b / (2 * np.pi),
                    points_per_cycle=points_per_cycle)
    n = min(ta.phase.size, tb.phase.size)
    frame = pd.DataFrame({"phase": ta.phase[:n], "plate": ta.plate[:n],
                          "ball_a": ta.ball[:n], "ball_b": tb.ball[:n]})
    diff = float(np.max(np.abs(frame["ball_a"] - frame["ball_b"])))
    return TwoBallMotion(frame, diff > 1e-6 * (1.0 + gamma), diff)


def kink_possible(gamma: float, restitution: float = 0.0) -> bool:
    """Can two sections of a bed (two balls) move out of phase at ``Gamma``?

    Starts the second ball one drive cycle after the first: for a motion that
    repeats every cycle both end up identical; for a period-doubled motion
    the shift survives, which is what a kink needs (thesis: Gamma > Gamma'_1).
    ``gamma`` in [0, 1e6], ``restitution`` in [0, 1].
    """
    return two_ball(gamma, 0.0, 2 * np.pi, restitution=restitution).out_of_phase
