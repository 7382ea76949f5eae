"""Attractors of the map: period detection and the distinct flight times the
DEM is compared against (thesis figs 7.4, 3.8)."""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ._checks import check_gamma, check_int, check_real, check_restitution
from .flight import DEFAULT_TOL, TWO_PI
from .impact import DEFAULT_CHATTER_TOL
from .mapping import lyapunov_kernel, run_orbit
from .orbit import start_state

__all__ = ["Attractor", "flight_times", "attractors", "lyapunov_exponent"]


@dataclass(frozen=True)
class Attractor:
    """The motion reached from one start after a transient.

    Attributes
    ----------
    kind : str
        ``"period-<p>"`` (the motion repeats every p drive cycles),
        ``"chaotic"`` (no period up to ``max_period`` flights and a positive
        Lyapunov exponent), ``"aperiodic"`` (no period found, exponent <= 0:
        quasi-periodic or not yet converged) or ``"rest"`` (the ball stays on
        the plate, Gamma <= 1).
    period : int or None
        Drive cycles per repetition.
    flights_per_period : int or None
        Flights (landings) per repetition, micro-flights of chattering included.
    flight_times : ndarray
        Sorted distinct flight times in T of the flights not shorter than
        ``min_flight_time`` (for ``chaotic``/``aperiodic``: of the recorded flights).
    impact_phases : ndarray
        Landing phases mod 2 pi, in [0, 2 pi), of the same flights, sorted.
    n_short_flights : int
        Flights per period shorter than ``min_flight_time`` (chattering bounces).
    chatter : bool
        The motion contains a completed (summed) chattering sequence.
    sticks : bool
        The ball rides the plate at some point of the motion.
    lyapunov : float
        Largest Lyapunov exponent per impact (``-inf`` when it rides the plate).
    """

    gamma: float
    restitution: float
    kind: str
    period: int | None
    flights_per_period: int | None
    flight_times: np.ndarray = field(repr=True)
    impact_phases: np.ndarray = field(repr=False)
    n_short_flights: int
    chatter: bool
    sticks: bool
    lyapunov: float

    def signature(self, decimals: int = 4) -> tuple:
        """Hashable summary used to group starts that reach the same attractor."""
        if self.period is None:
            return (self.kind, None, ())
        return (self.kind, self.period, tuple(np.round(self.flight_times, decimals)))


def _circ(a: np.ndarray) -> np.ndarray:
    """Phase differences folded into [-pi, pi)."""
    return (a + math.pi) % TWO_PI - math.pi


def _detect_period(theta: np.ndarray, u: np.ndarray, tol: float, max_period: int) -> int | None:
    n = len(theta)
    for p in range(1, min(max_period, n // 3) + 1):
        dth = np.abs(_circ(theta[p:] - theta[:-p]))
        du = np.abs(u[p:] - u[:-p])
        if np.all(dth <= tol) and np.all(du <= tol * (1.0 + np.abs(u[:-p]))):
            return p
    return None


def _distinct(values: np.ndarray, tol: float) -> np.ndarray:
    v = np.sort(values)
    if v.size == 0:
        return v
    keep = np.concatenate(([True], np.diff(v) > tol))
    return v[keep]


def flight_times(gamma: float, restitution: float, phase0: float = 0.0,
                 velocity0: float | None = None, *, n_transient: int = 2000,
                 n_record: int = 600, max_period: int = 128, period_tol: float = 1e-7,
                 max_transient: int = 64000,
                 min_flight_time: float = 1e-2, tol: float = DEFAULT_TOL,
                 chatter_tol: float = DEFAULT_CHATTER_TOL) -> Attractor:
    """Distinct flight times (in T) on the attractor reached from one start.

    Parameters
    ----------
    gamma, restitution : float
        ``Gamma >= 0`` and ``e`` in [0, 1].
    phase0, velocity0 : float
        Start (see :func:`bounceball.orbit`); default: at rest on the plate at 0.
    n_transient : int
        Flights discarded before looking for a period. If none is found the
        transient is doubled, up to ``max_transient`` flights, before the
        motion is called chaotic or aperiodic (slow convergence near a
        bifurcation).
    n_record : int
        Flights examined for a period (at least 3 repetitions are required).
    max_period : int
        Longest period, in flights, that is looked for.
    period_tol : float
        Take-off phases and velocities must repeat to this tolerance.
    min_flight_time : float
        Flights shorter than this (in T) count as part of a chattering contact
        phase, as a floor-force sensor would see them; they are counted in
        ``n_short_flights`` but not listed. Use 0 to list every flight.

    Returns
    -------
    Attractor
    """
    gamma = check_gamma(gamma)
    restitution = check_restitution(restitution)
    n_transient = check_int("n_transient", n_transient, 0)
    n_record = check_int("n_record", n_record, 3)
    max_period = check_int("max_period", max_period, 1)
    period_tol = check_real("period_tol", period_tol, low=0.0, low_open=True)
    min_flight_time = check_real("min_flight_time", min_flight_time, low=0.0)
    max_transient = max(check_int("max_transient", max_transient, 0), n_transient)
    k0, th0, u0 = start_state(gamma, phase0, velocity0)
    empty = np.empty(0)
    while True:
        n_total = n_transient + n_record
        (to_k, to_th, to_u, la_k, la_th, la_w, tau, outcome, wait, _apex, _steps, n_done,
         wait0) = run_orbit(gamma, restitution, np.int64(k0), th0, u0, n_total, tol,
                            chatter_tol, False)
        if wait0 == math.inf or n_done < n_total:
            return Attractor(gamma, restitution, "rest", None, None, empty, empty, 0,
                             bool(np.any(outcome[:n_done] == 1)), True, -math.inf)
        sl = slice(n_transient, n_total)
        theta, u, ft = to_th[sl], to_u[sl], tau[sl] / TWO_PI
        p = _detect_period(theta, u, period_tol, max_period)
        if p is not None or 2 * n_transient > max_transient:
            break
        n_transient = max(2 * n_transient, 1000)
    lam = float(lyapunov_kernel(gamma, restitution, th0 + TWO_PI * k0, u0, n_transient,
                                n_record, tol, chatter_tol))
    if p is None:
        long = ft >= min_flight_time
        kind = "chaotic" if lam > 1e-3 else "aperiodic"
        return Attractor(gamma, restitution, kind, None, None,
                         _distinct(ft[long], 1e-3), np.sort(la_th[sl][long]),
                         0, bool(np.any(outcome[sl] == 1)), bool(np.any(outcome[sl] >= 1)), lam)
    i0 = n_transient
    cycles = (to_k[i0 + p] - to_k[i0]) + (to_th[i0 + p] - to_th[i0]) / TWO_PI
    period = int(round(cycles))
    ftp = ft[:p]
    long = ftp >= min_flight_time
    oc = outcome[i0:i0 + p]
    return Attractor(gamma, restitution, f"period-{period}", period, p,
                     _distinct(ftp[long], max(1e-6, 10 * period_tol)),
                     np.sort(la_th[i0:i0 + p][long]), int(np.sum(~long)),
                     bool(np.any(oc == 1)), bool(np.any(oc >= 1)), lam)


def lyapunov_exponent(gamma: float, restitution: float, phase0: float = 0.0,
                      velocity0: float | None = None, *, n_transient: int = 2000,
                      n_record: int = 20000, tol: float = DEFAULT_TOL,
                      chatter_tol: float = DEFAULT_CHATTER_TOL) -> float:
    """Largest Lyapunov exponent of the impact map per impact (natural log);
    ``-inf`` when the motion rides the plate (superstable)."""
    gamma = check_gamma(gamma)
    restitution = check_restitution(restitution)
    n_transient = check_int("n_transient", n_transient, 0)
    n_record = check_int("n_record", n_record, 1)
    k0, th0, u0 = start_state(gamma, phase0, velocity0)
    return float(lyapunov_kernel(gamma, restitution, th0 + TWO_PI * k0, u0, n_transient,
                                 n_record, tol, chatter_tol))


def attractors(gamma: float, restitution: float, n_starts: int = 64, *, seed: int = 0,
               max_relative_velocity: float | None = None, **kwargs) -> pd.DataFrame:
    """Sample random starts and report each attractor with its share of starts.

    Starts are take-offs at a phase uniform in [0, 2 pi) with a velocity
    relative to the plate uniform in [0, ``max_relative_velocity``]
    (default ``2 (Gamma + pi)``, beyond every period-1 take-off).

    Returns
    -------
    pandas.DataFrame
        One row per distinct attractor: ``kind``, ``period``, ``flight_times``
        (tuple, T), ``share`` of starts, ``n_starts``, ``chatter``, ``lyapunov``
        and one example start (``phase0``, ``velocity0``) that reaches it.
    """
    gamma = check_gamma(gamma)
    restitution = check_restitution(restitution)
    n_starts = check_int("n_starts", n_starts, 1)
    check_int("seed", seed, 0)
    vmax = 2.0 * (gamma + math.pi) if max_relative_velocity is None else check_real(
        "max_relative_velocity", max_relative_velocity, low=0.0, low_open=True)
    rng = np.random.default_rng(seed)
    phases = rng.uniform(0.0, TWO_PI, n_starts)
    rel = rng.uniform(0.0, vmax, n_starts)
    groups: dict = {}
    for ph, ur in zip(phases, rel, strict=True):
        v0 = ur + gamma * math.cos(ph)
        att = flight_times(gamma, restitution, ph, v0, **kwargs)
        key = att.signature()
        if key not in groups:
            groups[key] = [att, 0, ph, v0]
        groups[key][1] += 1
    rows = []
    for (att, count, ph, v0) in groups.values():
        rows.append({"kind": att.kind, "period": att.period,
                     "flight_times": tuple(np.round(att.flight_times, 6)),
                     "share": count / n_starts, "n_starts": count, "chatter": att.chatter,
                     "lyapunov": att.lyapunov, "phase0": ph, "velocity0": v0})
    df = pd.DataFrame(rows).sort_values("share", ascending=False, ignore_index=True)
    df.attrs.update(gamma=gamma, restitution=restitution, seed=seed)
    return df
