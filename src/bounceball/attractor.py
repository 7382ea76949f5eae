"""Attractors of the map: period detection, stability, the Lyapunov exponent
with its uncertainty, and the distinct flight times the DEM is compared
against (thesis figs 7.4, 3.8).

Vocabulary (used the same way everywhere in :mod:`bounceball`)
---------------------------------------------------------------
* ``period``: the number of **drive cycles** after which the motion repeats
  (``flights_per_period`` counts the flights, chattering micro-flights
  included, in one repetition). A motion with one flight every two cycles is
  period-2 here.
* ``chaotic``: no period found **and** a Lyapunov exponent significantly
  above zero (``lambda > 3`` standard errors and ``> 1e-3``).
* ``irregular``: no period found and no significant positive exponent
  (quasi-periodic, or converging too slowly to show its period).
* ``unstable-period-<p>``: the start sits on a periodic orbit that is
  unstable (a multiplier outside the unit circle) and stayed there even after
  tiny seeded kicks; it is not an attractor.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from .validation import (MAX_FLIGHTS, VELOCITY_MAX, check_count, check_gamma, check_int, check_real,
                      check_restitution, check_tol)
from .flight import DEFAULT_TOL, TWO_PI
from .impact import BOUNCE, DEFAULT_CHATTER_TOL
from .mapping import GRAZES, RIDES, SOLVER_FAILED, lyapunov_kernel, normalize, run_orbit, tangent_map
from .orbit import raise_solver_failure, start_state

__all__ = ["Attractor", "LyapunovExponent", "flight_times", "attractors",
           "lyapunov_exponent"]

CHAOS_Z = 3.0
"""Standard errors by which a Lyapunov exponent must exceed zero to call a motion chaotic."""
CHAOS_FLOOR = 1e-3
"""... and the smallest exponent (per impact) called chaotic at all."""
UNSTABLE_MULTIPLIER = 1.0 + 1e-6
"""A periodic orbit with a multiplier of modulus above this is unstable."""
KICK = 1e-9
"""Relative size of the seeded kick that moves a start off an unstable periodic orbit."""


@dataclass(frozen=True)
class LyapunovExponent:
    """Largest Lyapunov exponent of the impact map, per impact (natural log),
    with its standard error.

    Attributes
    ----------
    value : float
        ``sum log|stretch| / n_impacts``; ``-inf`` when the motion rides the
        plate (sticking or completed chattering forgets the state:
        superstable), ``+inf`` if an exactly grazing impact makes the map
        singular.
    stderr : float
        Standard error of ``value`` from the spread of ``n_blocks``
        consecutive block means (``std(ddof=1) / sqrt(n_blocks)``); ``0`` for
        the exact exponent of a periodic orbit or ``-inf``; ``inf`` with ``+inf``.
    n_impacts : int
        Impacts averaged over.
    n_blocks : int
        Blocks the impacts were split into (0 for exact values).
    block_values : ndarray
        The block means.
    """

    value: float
    stderr: float
    n_impacts: int
    n_blocks: int
    block_values: np.ndarray = field(repr=False, default_factory=lambda: np.empty(0))

    def __float__(self) -> float:
        return float(self.value)

    def positive(self, z: float = CHAOS_Z) -> bool:
        """Significantly above zero: ``value > z * stderr`` and ``> 1e-3``
        (``z`` >= 0 standard errors)."""
        z = check_real("z", z, low=0.0, high=100.0)
        return bool(self.value > CHAOS_FLOOR and self.value > z * self.stderr)


def _lyapunov(gamma, restitution, k0, th0, u0, n_transient, n_record, n_blocks, tol,
              chatter_tol) -> LyapunovExponent:
    """The one definition of the exponent; every public function calls this."""
    sums, lengths, status, n_done = lyapunov_kernel(
        gamma, restitution, np.int64(k0), th0, u0, n_transient, n_record, n_blocks, tol,
        chatter_tol)
    if status == SOLVER_FAILED:
        raise_solver_failure(gamma, restitution, k0, th0, u0, int(n_done))
    if status == RIDES:
        return LyapunovExponent(-math.inf, 0.0, int(lengths.sum()), 0)
    if status == GRAZES:
        return LyapunovExponent(math.inf, math.inf, int(lengths.sum()), 0)
    used = lengths > 0
    rates = sums[used] / lengths[used]
    value = float(sums.sum() / lengths.sum())
    stderr = float(rates.std(ddof=1) / math.sqrt(rates.size)) if rates.size > 1 else math.inf
    return LyapunovExponent(value, stderr, int(lengths.sum()), int(rates.size), rates)


def _monodromy_exponent(to_u, tau, la_w, la_th, outcome, gamma, restitution):
    """Exact exponent ``log rho(M) / p`` of a periodic orbit from the product
    ``M`` of the tangent maps of its ``p`` flights; ``-inf`` if it rides the
    plate (superstable), ``+inf`` at an exactly grazing impact."""
    if np.any(outcome != BOUNCE):
        return -math.inf, 0.0
    m = np.eye(2)
    for i in range(len(tau)):
        if la_w[i] == 0.0:
            return math.inf, math.inf
        j11, j12, j21, j22 = tangent_map(to_u[i], tau[i], la_w[i], la_th[i], gamma, restitution)
        m = np.array([[j11, j12], [j21, j22]]) @ m
    rho = float(np.max(np.abs(np.linalg.eigvals(m))))
    return (math.log(rho) / len(tau) if rho > 0 else -math.inf), rho


@dataclass(frozen=True)
class Attractor:
    """The motion reached from one start after a transient.

    Attributes
    ----------
    kind : str
        ``"period-<p>"`` (a stable motion repeating every p **drive cycles**),
        ``"chaotic"`` (no period up to ``max_period`` flights and a Lyapunov
        exponent significantly above 0), ``"irregular"`` (no period found and
        no significant positive exponent: quasi-periodic or not yet
        converged), ``"unstable-period-<p>"`` (the start sits on an unstable
        periodic orbit and stays there: not an attractor) or ``"rest"`` (the
        ball stays on the plate, Gamma <= 1).
    period : int or None
        Drive cycles per repetition (not flights).
    flights_per_period : int or None
        Flights (landings) per repetition, micro-flights of chattering included.
    flight_times : ndarray
        Sorted distinct flight times in T of the flights not shorter than
        ``min_flight_time`` (for ``chaotic``/``irregular``: of the recorded flights).
    impact_phases : ndarray
        Landing phases mod 2 pi, in [0, 2 pi), of the same flights, sorted.
    n_short_flights : int
        Flights per period shorter than ``min_flight_time`` (chattering bounces).
    chatter : bool
        The motion contains a completed (summed) chattering sequence.
    sticks : bool
        The ball rides the plate at some point of the motion.
    lyapunov : float
        Largest Lyapunov exponent per impact. For a periodic motion the exact
        ``log rho(M) / flights_per_period`` from its multipliers (``-inf``
        when it rides the plate); otherwise the block estimate of
        :func:`lyapunov_exponent` over ``n_lyapunov`` impacts.
    lyapunov_stderr : float
        Its standard error (0 for the exact periodic value).
    kicks : int
        Seeded kicks of relative size 1e-9 applied to leave unstable periodic
        orbits before this motion was reached.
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
    lyapunov_stderr: float = 0.0
    kicks: int = 0

    def signature(self, decimals: int = 4) -> tuple:
        """Hashable summary used to group starts that reach the same attractor."""
        decimals = check_count("decimals", decimals, 0, 15)
        if self.period is None:
            return (self.kind, None, ())
        return (self.kind, self.period, tuple(np.round(self.flight_times, decimals)))


def _circ(a: np.ndarray) -> np.ndarray:
    """Phase differences folded into [-pi, pi)."""
    return (a + math.pi) % TWO_PI - math.pi


def _detect_period(theta: np.ndarray, u: np.ndarray, tol: float, max_period: int) -> int | None:
    """Smallest p (in flights) with take-off phases and velocities repeating to tol."""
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
                 min_flight_time: float = 1e-2, n_lyapunov: int = 5000,
                 seed: int = 0, max_kicks: int = 3, tol: float = DEFAULT_TOL,
                 chatter_tol: float = DEFAULT_CHATTER_TOL) -> Attractor:
    """Distinct flight times (in T) on the attractor reached from one start.

    Parameters
    ----------
    gamma, restitution : float
        ``Gamma`` in [0, 1e6] and ``e`` in [0, 1].
    phase0, velocity0 : float
        Start (see :func:`bounceball.orbit`; ``velocity0`` is the *absolute*
        take-off velocity); default: at rest on the plate at 0.
    n_transient : int
        Flights discarded before looking for a period. If none is found the
        transient is doubled, up to ``max_transient`` flights, before the
        motion is called chaotic or irregular (slow convergence near a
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
    n_lyapunov : int
        Impacts averaged for the Lyapunov exponent of a motion without a
        period (20 blocks; :func:`lyapunov_exponent`).
    seed : int
        Seed of the kicks that move a start off an unstable periodic orbit.
    max_kicks : int
        Kicks tried before such an orbit is reported as ``unstable-period-<p>``.

    Returns
    -------
    Attractor
        ``period`` in drive cycles; ``kind`` as described in :class:`Attractor`.
        A periodic motion is reported as an attractor only if it is stable
        (all multipliers inside the unit circle, or riding the plate); a
        start exactly on an unstable periodic orbit (which rounding can keep
        there for ever) is kicked off it by ``KICK = 1e-9`` (seeded) and
        followed again.
    """
    gamma = check_gamma(gamma)
    restitution = check_restitution(restitution)
    n_transient = check_count("n_transient", n_transient, 0)
    n_record = check_count("n_record", n_record, 3)
    max_period = check_count("max_period", max_period, 1)
    period_tol = check_real("period_tol", period_tol, low=0.0, high=1e-2, low_open=True)
    min_flight_time = check_real("min_flight_time", min_flight_time, low=0.0)
    max_transient = max(check_count("max_transient", max_transient, 0), n_transient)
    n_lyapunov = check_count("n_lyapunov", n_lyapunov, 2)
    seed = check_int("seed", seed, 0)
    max_kicks = check_count("max_kicks", max_kicks, 0, 100)
    tol = check_tol("tol", tol)
    chatter_tol = check_tol("chatter_tol", chatter_tol)
    if max_transient + n_record > MAX_FLIGHTS:
        raise ValueError(f"max_transient + n_record must be at most {MAX_FLIGHTS:g} flights, "
                         f"got {max_transient} + {n_record}")
    k0, th0, u0 = start_state(gamma, phase0, velocity0)
    rng = np.random.default_rng(seed)
    empty = np.empty(0)
    kicks = 0
    n_tr0 = n_transient
    while True:
        n_transient = n_tr0
        while True:
            n_total = n_transient + n_record
            (to_k, to_th, to_u, la_k, la_th, la_w, tau, outcome, wait, _apex, _steps, n_done,
             wait0, status) = run_orbit(gamma, restitution, np.int64(k0), th0, u0, n_total, tol,
                                        chatter_tol, False)
            if status == SOLVER_FAILED:
                raise_solver_failure(gamma, restitution, to_k[n_done], to_th[n_done],
                                     to_u[n_done], int(n_done))
            if wait0 == math.inf or n_done < n_total:
                return Attractor(gamma, restitution, "rest", None, None, empty, empty, 0,
                                 bool(np.any(outcome[:n_done] == 1)), True, -math.inf, 0.0,
                                 kicks)
            sl = slice(n_transient, n_total)
            theta, u, ft = to_th[sl], to_u[sl], tau[sl] / TWO_PI
            p = _detect_period(theta, u, period_tol, max_period)
            if p is not None or 2 * n_transient > max_transient:
                break
            n_transient = max(2 * n_transient, 1000)
        i0 = n_transient
        if p is None:
            # the exponent of the recorded motion: start a little before the
            # record so the tangent vector is aligned when recording begins
            j = max(i0 - 200, 0)
            lam = _lyapunov(gamma, restitution, to_k[j], to_th[j], to_u[j], i0 - j,
                            n_lyapunov, min(20, n_lyapunov), tol, chatter_tol)
            long = ft >= min_flight_time
            kind = "chaotic" if lam.positive() else "irregular"
            return Attractor(gamma, restitution, kind, None, None,
                             _distinct(ft[long], 1e-3), np.sort(la_th[sl][long]),
                             0, bool(np.any(outcome[sl] == 1)), bool(np.any(outcome[sl] >= 1)),
                             lam.value, lam.stderr, kicks)
        per = slice(i0, i0 + p)
        lam, rho = _monodromy_exponent(to_u[per], tau[per], la_w[per], la_th[per],
                                       outcome[per], gamma, restitution)
        cycles = (to_k[i0 + p] - to_k[i0]) + (to_th[i0 + p] - to_th[i0]) / TWO_PI
        period = int(round(cycles))
        ftp = ft[:p]
        long = ftp >= min_flight_time
        oc = outcome[per]
        stable = not rho > UNSTABLE_MULTIPLIER
        if stable or kicks >= max_kicks:
            kind = f"period-{period}" if stable else f"unstable-period-{period}"
            return Attractor(gamma, restitution, kind, period, p,
                             _distinct(ftp[long], max(1e-6, 10 * period_tol)),
                             np.sort(la_th[per][long]), int(np.sum(~long)),
                             bool(np.any(oc == 1)), bool(np.any(oc >= 1)), lam, 0.0, kicks)
        # on an unstable periodic orbit: kick the take-off state and follow again
        kicks += 1
        dth, du = KICK * rng.standard_normal(2)
        k0, th0 = normalize(np.int64(to_k[i0]), to_th[i0] + dth * TWO_PI)
        k0 = int(k0)
        u0 = max(to_u[i0] * (1.0 + du), 0.0)


def _check_lyapunov_record(n_transient, n_record, n_blocks, tol, chatter_tol):
    """The checked record settings of :func:`lyapunov_exponent` (also used by
    :func:`bounceball.bifurcation.lyapunov_sweep`)."""
    n_transient = check_count("n_transient", n_transient, 0)
    n_blocks = check_count("n_blocks", n_blocks, 2, 10_000)
    n_record = check_count("n_record", n_record, n_blocks)
    if n_transient + n_record > MAX_FLIGHTS:
        raise ValueError(f"n_transient + n_record must be at most {MAX_FLIGHTS:g} flights, "
                         f"got {n_transient} + {n_record}")
    return n_transient, n_record, n_blocks, check_tol("tol", tol), check_tol("chatter_tol",
                                                                               chatter_tol)


def lyapunov_exponent(gamma: float, restitution: float, phase0: float = 0.0,
                      velocity0: float | None = None, *, n_transient: int = 2000,
                      n_record: int = 20000, n_blocks: int = 20, tol: float = DEFAULT_TOL,
                      chatter_tol: float = DEFAULT_CHATTER_TOL) -> LyapunovExponent:
    """Largest Lyapunov exponent of the impact map per impact, with its standard error.

    The one definition used by :func:`flight_times`, :func:`attractors` and
    :func:`bounceball.lyapunov_sweep`: a tangent vector carried through the
    exact Jacobian of every bounce (implicit differentiation of 4.6, then 4.7)
    from the start, renormalised each impact; after ``n_transient`` flights the
    logarithms of its stretch over ``n_record`` impacts are averaged. The
    standard error comes from ``n_blocks`` consecutive blocks (their means'
    spread / sqrt(n_blocks)), valid when a block is much longer than the
    correlation time of the stretch factors.

    Parameters
    ----------
    gamma, restitution, phase0, velocity0
        As for :func:`bounceball.orbit` (``velocity0`` absolute).
    n_transient, n_record : int
        Flights before and during the average (``n_record >= n_blocks``).
    n_blocks : int
        Blocks for the standard error, >= 2.

    Returns
    -------
    LyapunovExponent
        ``value`` is ``-inf`` (``stderr`` 0) when the motion rides the plate
        during the record (superstable).
    """
    gamma = check_gamma(gamma)
    restitution = check_restitution(restitution)
    n_transient, n_record, n_blocks, tol, chatter_tol = _check_lyapunov_record(
        n_transient, n_record, n_blocks, tol, chatter_tol)
    k0, th0, u0 = start_state(gamma, phase0, velocity0)
    return _lyapunov(gamma, restitution, k0, th0, u0, n_transient, n_record, n_blocks, tol,
                     chatter_tol)


def attractors(gamma: float, restitution: float, n_starts: int = 64, *, seed: int = 0,
               max_relative_velocity: float | None = None, **kwargs) -> pd.DataFrame:
    """Sample random starts and report each attractor with its share of starts.

    Starts are take-offs at a phase uniform in [0, 2 pi) with a velocity
    relative to the plate uniform in [0, ``max_relative_velocity``]
    (default ``2 (Gamma + pi)``, beyond every period-1 take-off).

    Parameters
    ----------
    gamma, restitution : float
        ``Gamma`` in [0, 1e6], ``e`` in [0, 1].
    n_starts : int
        Random starts, in [1, 1e5].
    seed : int
        Seed of the starts (and of the kicks of :func:`flight_times`).
    max_relative_velocity : float, optional
        Upper end of the relative start velocities, in (0, 1e6].
    **kwargs
        Passed to :func:`flight_times`.

    Returns
    -------
    pandas.DataFrame
        One row per distinct attractor: ``kind``, ``period`` (drive cycles),
        ``flight_times`` (tuple, T), ``share`` of starts and its binomial
        standard error ``share_stderr``, ``n_starts``, ``chatter``,
        ``lyapunov``, ``lyapunov_stderr`` and one example start that reaches
        it: ``phase0`` [rad] and ``velocity0``, the **absolute** take-off
        velocity (ball velocity, not relative to the plate), exactly the
        arguments to pass back to :func:`flight_times` or
        :func:`bounceball.orbit`.
    """
    gamma = check_gamma(gamma)
    restitution = check_restitution(restitution)
    n_starts = check_count("n_starts", n_starts, 1, 100_000)
    seed = check_int("seed", seed, 0)
    vmax = 2.0 * (gamma + math.pi) if max_relative_velocity is None else check_real(
        "max_relative_velocity", max_relative_velocity, low=0.0, low_open=True)
    if vmax + gamma > VELOCITY_MAX:
        raise ValueError(f"max_relative_velocity + gamma must be at most {VELOCITY_MAX:g} (the "
                         f"largest start velocity), got {vmax:g} + {gamma:g} (the default "
                         f"max_relative_velocity is 2 (gamma + pi))")
    unknown = set(kwargs) - {"n_transient", "n_record", "max_period", "period_tol",
                             "max_transient", "min_flight_time", "n_lyapunov", "max_kicks",
                             "tol", "chatter_tol"}
    if unknown:
        raise TypeError(f"attractors() got unexpected keyword arguments {sorted(unknown)}")
    rng = np.random.default_rng(seed)
    phases = rng.uniform(0.0, TWO_PI, n_starts)
    rel = rng.uniform(0.0, vmax, n_starts)
    groups: dict = {}
    for ph, ur in zip(phases, rel, strict=True):
        v0 = ur + gamma * math.cos(ph)
        att = flight_times(gamma, restitution, ph, v0, seed=seed, **kwargs)
        key = att.signature()
        if key not in groups:
            groups[key] = [att, 0, ph, v0]
        groups[key][1] += 1
    rows = []
    for (att, count, ph, v0) in groups.values():
        share = count / n_starts
        rows.append({"kind": att.kind, "period": att.period,
                     "flight_times": tuple(np.round(att.flight_times, 6)),
                     "share": share,
                     "share_stderr": math.sqrt(share * (1.0 - share) / n_starts),
                     "n_starts": count, "chatter": att.chatter,
                     "lyapunov": att.lyapunov, "lyapunov_stderr": att.lyapunov_stderr,
                     "phase0": ph, "velocity0": v0})
    df = pd.DataFrame(rows).sort_values("share", ascending=False, ignore_index=True)
    df.attrs.update(gamma=gamma, restitution=restitution, seed=seed)
    return df
