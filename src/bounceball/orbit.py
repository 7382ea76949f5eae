"""Orbits of the ball: one row per flight, and a dense trajectory sampler."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd
from numba import njit

from .validation import (MAX_FLIGHTS, check_bool, check_count, check_gamma, check_int,
                      check_real, check_restitution, check_tol, check_velocity)
from .flight import DEFAULT_TOL, TWO_PI
from .impact import DEFAULT_CHATTER_TOL, OUTCOMES
from .mapping import SOLVER_FAILED, run_orbit

PHASE_MAX = 1e6
"""Largest ``|phase0|`` accepted [rad]: reducing it mod 2 pi costs ``~ eps |phase0|``."""
MAX_SAMPLES = 20_000_000
"""Most phase samples one :func:`trajectory` call holds."""

__all__ = ["orbit", "trajectory", "start_state", "ORBIT_COLUMNS"]

ORBIT_COLUMNS = {
    "takeoff_phase": "absolute phase phi = w t of take-off [rad]",
    "landing_phase": "absolute phase of the landing [rad]",
    "takeoff_cycle": "drive cycle of the take-off (floor(phi / 2 pi))",
    "landing_cycle": "drive cycle of the landing",
    "velocity_takeoff": "ball velocity V = v w/g just after take-off",
    "velocity_before": "ball velocity just before the landing impact",
    "velocity_after": "ball velocity just after the impact (4.7); plate velocity if it sticks",
    "relative_impact_velocity": "ball minus plate velocity just before impact (<= 0)",
    "flight_time": "flight duration in drive periods T",
    "apex": "largest ball-plate separation during the flight, P units (fig 4.7)",
    "ride_time": "time in T between landing and next take-off (chattering + riding)",
    "outcome": "bounce | chatter (accumulated, then rides) | stick (e = 0 or tangent) | rest (never leaves)",
    "solver_steps": "safe steps the first-root solver took",
}


def start_state(gamma: float, phase0: float = 0.0, velocity0: float | None = None):
    """Validate a start and express it as (cycle, phase, relative velocity).

    ``velocity0 = None`` places the ball at rest on the plate at ``phase0``;
    otherwise the ball is on the plate at ``phase0`` leaving with absolute
    dimensionless velocity ``velocity0`` (the thesis's ``P'_{n-1}^+``), which
    must not be below the plate's, ``Gamma cos(phase0)``.
    """
    phase0 = check_real("phase0", phase0, low=-PHASE_MAX, high=PHASE_MAX)
    k = math.floor(phase0 / TWO_PI)
    theta = phase0 - TWO_PI * k
    if velocity0 is None:
        return k, theta, 0.0
    velocity0 = check_velocity("velocity0", velocity0)
    u = velocity0 - gamma * math.cos(phase0)
    if u < 0.0:
        if u > -1e-12 * max(1.0, abs(velocity0)):
            u = 0.0  # equal to the plate's velocity to rounding
        else:
            raise ValueError(
                f"velocity0 must be >= the plate velocity Gamma*cos(phase0) = "
                f"{gamma * math.cos(phase0):.6g} (a ball leaving the plate), got {velocity0!r}")
    return k, theta, u


def orbit(gamma: float, restitution: float, n_impacts: int, phase0: float = 0.0,
          velocity0: float | None = None, *, tol: float = DEFAULT_TOL,
          chatter_tol: float = DEFAULT_CHATTER_TOL, apex: bool = True) -> pd.DataFrame:
    """Follow the ball for ``n_impacts`` flights of the exact map (4.5)-(4.7).

    Parameters
    ----------
    gamma : float
        ``Gamma = a w^2 / g`` in [0, 1e6] (the bound is where double precision
        stops resolving the landing phase, see :mod:`bounceball.validation`).
    restitution : float
        Coefficient of restitution ``e`` in [0, 1] (4.4).
    n_impacts : int
        Number of flights (landings) to compute, in [1, 1e7].
    phase0 : float
        Start phase (rad), ``|phase0| <= 1e6``.
    velocity0 : float, optional
        *Absolute* take-off velocity ``V`` at ``phase0`` (not relative to the
        plate), ``|V| <= 1e6`` and not below the plate's ``Gamma cos(phase0)``;
        ``None`` (default): the ball rests on the plate and leaves when (7.3)
        allows.
    tol : float
        Landing-phase tolerance of the first-root solver, in (0, 1e-6].
    chatter_tol : float
        Phase error accepted when a chattering sequence is summed in closed
        form, in (0, 1e-6].
    apex : bool
        Compute the largest ball-plate separation of each flight.

    Returns
    -------
    pandas.DataFrame
        One row per flight, columns described in :data:`ORBIT_COLUMNS`.
        ``df.attrs["status"]`` is ``"ok"``, ``"came to rest"`` (Gamma <= 1 and
        the ball settled; the last row has outcome ``rest``) or
        ``"never leaves the plate"`` (no flight at all; empty frame).
    """
    gamma = check_gamma(gamma)
    restitution = check_restitution(restitution)
    n_impacts = check_count("n_impacts", n_impacts, 1)
    tol = check_tol("tol", tol)
    chatter_tol = check_tol("chatter_tol", chatter_tol)
    apex = check_bool("apex", apex)
    k0, theta0, u0 = start_state(gamma, phase0, velocity0)
    (to_k, to_th, to_u, la_k, la_th, la_w, tau, outcome, wait, apex_arr, steps, n_done,
     wait0, status) = run_orbit(gamma, restitution, np.int64(k0), theta0, u0, n_impacts, tol,
                                chatter_tol, apex)
    n = int(n_done)
    if status == SOLVER_FAILED:
        raise_solver_failure(gamma, restitution, to_k[n], to_th[n], to_u[n], n)
    sl = slice(0, n)
    to_phase = TWO_PI * to_k[sl] + to_th[sl]
    la_phase = TWO_PI * la_k[sl] + la_th[sl]
    v_to = to_u[sl] + gamma * np.cos(to_th[sl])
    v_before = v_to - tau[sl]
    plate_v = gamma * np.cos(la_th[sl])
    codes = outcome[sl].astype(int)
    rel_after = np.where(codes == 0, -restitution * la_w[sl], 0.0)
    df = pd.DataFrame({
        "takeoff_phase": to_phase,
        "landing_phase": la_phase,
        "takeoff_cycle": to_k[sl],
        "landing_cycle": la_k[sl],
        "velocity_takeoff": v_to,
        "velocity_before": v_before,
        "velocity_after": plate_v + rel_after,
        "relative_impact_velocity": la_w[sl],
        "flight_time": tau[sl] / TWO_PI,
        "apex": apex_arr[sl] if apex else np.full(n, np.nan),
        "ride_time": wait[sl] / TWO_PI,
        "outcome": pd.Categorical.from_codes(codes, categories=list(OUTCOMES)),
        "solver_steps": steps[sl],
    })
    if not apex:
        df = df.drop(columns="apex")
    if wait0 == math.inf:
        df.attrs["status"] = "never leaves the plate"
    elif n < n_impacts:
        df.attrs["status"] = "came to rest"
    else:
        df.attrs["status"] = "ok"
    df.attrs.update(gamma=gamma, restitution=restitution)
    return df


@dataclass(frozen=True)
class Trajectory:
    """Ball and plate positions sampled densely in phase (P units)."""

    phase: np.ndarray
    ball: np.ndarray
    plate: np.ndarray

    def to_frame(self) -> pd.DataFrame:
        return pd.DataFrame({"phase": self.phase, "ball": self.ball, "plate": self.plate})


def raise_solver_failure(gamma, restitution, k, theta, u, flight):
    """Turn a landing-solver failure reported by a compiled kernel into a
    ``RuntimeError`` that says where it happened."""
    raise RuntimeError(
        f"bounceball: the landing solver did not converge on flight {flight} "
        f"(gamma={gamma!r}, restitution={restitution!r}, take-off cycle {int(k)}, "
        f"phase {float(theta)!r}, relative velocity {float(u)!r}); this is a bug, "
        f"please report the input")


@njit(cache=True)
def _sample_flights(phases, gamma, takeoff, landing, v_takeoff, ball):
    """Write the ballistic height (4.3) of every flight into ``ball`` at the
    sample phases inside it. Both ``phases`` and the flights are in time
    order, so one merge pass does it; returns the number of loop iterations
    (the work, linear in samples + flights)."""
    n = phases.size
    j = 0
    work = 0
    for i in range(takeoff.size):
        t0 = takeoff[i]
        # a sample at a landing that is also the next take-off belongs to the next flight
        while j > 0 and phases[j - 1] >= t0:
            j -= 1
            work += 1
        while j < n and phases[j] < t0:
            j += 1
            work += 1
        p0 = gamma * math.sin(t0)
        v0 = v_takeoff[i]
        while j < n and phases[j] <= landing[i]:
            tau = phases[j] - t0
            ball[j] = p0 + v0 * tau - 0.5 * tau ** 2
            j += 1
            work += 1
        work += 1
    return work


def trajectory(gamma: float, restitution: float, n_cycles: float, phase0: float = 0.0,
               velocity0: float | None = None, *, points_per_cycle: int = 400,
               skip_cycles: float = 0.0, **kwargs) -> Trajectory:
    """Dense ball and plate heights ``P(phi)``, ``B(phi) = Gamma sin(phi)`` for plots
    (figs 4.6, 7.3).

    Runs :func:`orbit` from the start and samples phases in
    ``[phase0 + 2 pi skip_cycles, phase0 + 2 pi (skip_cycles + n_cycles)]``. While the ball
    flies it follows the parabola (4.3); on the plate (riding or chattering
    below the solver's resolution) it sits on the plate.

    Parameters
    ----------
    gamma, restitution, phase0, velocity0
        As for :func:`orbit` (``velocity0`` is the absolute take-off velocity).
    n_cycles : float
        Drive cycles sampled, > 0.
    points_per_cycle : int
        Samples per drive cycle, >= 2; ``points_per_cycle * n_cycles`` at most 2e7.
    skip_cycles : float
        Drive cycles computed but not sampled, >= 0.
    **kwargs
        ``tol``, ``chatter_tol`` of :func:`orbit`.

    The cost is linear in the cycles: the orbit is computed once (its length
    estimated from the flights per cycle) and sampled in one merge pass.
    """
    gamma = check_gamma(gamma)
    restitution = check_restitution(restitution)
    n_cycles = check_real("n_cycles", n_cycles, low=0.0, low_open=True)
    skip_cycles = check_real("skip_cycles", skip_cycles, low=0.0)
    points_per_cycle = check_int("points_per_cycle", points_per_cycle, 2)
    unknown = set(kwargs) - {"tol", "chatter_tol"}
    if unknown:
        raise TypeError(f"trajectory() got unexpected keyword arguments {sorted(unknown)}")
    n_samples = points_per_cycle * n_cycles
    if n_samples > MAX_SAMPLES:
        raise ValueError(f"points_per_cycle * n_cycles must be at most {MAX_SAMPLES:g} samples, "
                         f"got {points_per_cycle} * {n_cycles!r}")
    k0, _, _ = start_state(gamma, phase0, velocity0)
    phase0 = float(phase0)
    if skip_cycles + n_cycles > MAX_FLIGHTS:
        raise ValueError(f"skip_cycles + n_cycles must be at most {MAX_FLIGHTS:g} cycles, "
                         f"got {skip_cycles!r} + {n_cycles!r}")
    phi_start = phase0 + TWO_PI * skip_cycles
    phi_end = phi_start + TWO_PI * n_cycles
    phases = np.linspace(phi_start, phi_end, int(n_samples) + 1)
    ball = gamma * np.sin(phases)  # on the plate unless in flight
    plate = gamma * np.sin(phases)
    n_guess = 64
    while True:
        df = orbit(gamma, restitution, n_guess, phase0, velocity0, apex=False, **kwargs)
        if len(df) == 0 or df["landing_phase"].iloc[-1] >= phi_end or len(df) < n_guess:
            break
        if n_guess >= MAX_FLIGHTS:
            raise ValueError(f"the requested window (skip_cycles + n_cycles = "
                             f"{skip_cycles + n_cycles:g}) needs more than {MAX_FLIGHTS:g} flights")
        # flights per cycle so far, with a margin: one more call almost always suffices
        covered = max(df["landing_phase"].iloc[-1] - phase0, TWO_PI)
        n_guess = min(MAX_FLIGHTS, max(4 * n_guess, int(1.25 * n_guess * (phi_end - phase0)
                                                        / covered) + 64))
    if len(df):
        _sample_flights(phases, gamma, df["takeoff_phase"].to_numpy(),
                        df["landing_phase"].to_numpy(), df["velocity_takeoff"].to_numpy(), ball)
    return Trajectory(phases, ball, plate)
