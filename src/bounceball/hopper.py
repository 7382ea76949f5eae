"""Vibrated hopper discharge by effective gravity (ch. 8.3, eqs. 8.1-8.6),
extended to flights longer than a cycle and to the period-2 bed.

The thesis (ch. 8.3): the instantaneous rate is "d ~ rho_b sqrt(g_eff)
D_h^(5/2)" (8.1), with ``g_eff`` (8.2) "g(1 - Gamma sin(w t))" while "the bed
rests on the hopper walls", "0" while "the bed is in flight", and the mean
deceleration of the impact (8.3) over "the impact duration" Delta t. "If the
time of impact is assumed to be small such that t_1 + Delta t ~ t_1, the mean
discharge rate over an oscillation cycle" over that at rest is, for Gamma > 1,

    D/D0 = 1/(2 pi) [ int_0^phi_0 sqrt(1 - Gamma sin phi) dphi
                      + sqrt(Gamma cos phi_1 - Gamma cos phi_0 + phi_1 - phi_0) sqrt(dphi)
                      + int_phi_1^(2 pi) sqrt(1 - Gamma sin phi) dphi ]          (8.5)

and for Gamma <= 1, "D/D0 = 1/(2 pi) int_0^(2 pi) sqrt(1 - Gamma sin phi) dphi"
(8.6). The bed is the completely inelastic ball of ch. 7.2: it leaves at
``phi_0 = arcsin(1/Gamma)`` (7.3) and lands at ``phi_1`` from (7.1)-(7.2).

Where the thesis stops, and what is done here
---------------------------------------------
(8.5) is written for a bed that leaves and lands within one cycle
``[0, 2 pi)``, which holds up to Gamma = 2.975 (:func:`validity_limit`). The
thesis's fig 8.6 compares it with experiments run "up to Gamma = 4.0, the
maximum Gamma examined in these experiments" (ch. 8.2); its ch. 7.2 describes
the inelastic bed's flights there: "When Gamma_1 < Gamma < Gamma'_1 (3.1 <
Gamma < 3.7), two trajectories appear with flight time Delta t = T", and "For
Gamma'_1 < Gamma < Gamma_2 ...
the ball has a single trajectory but with two flight times, Delta t_1 > T and
Delta t_2 < T ... each trajectory repeats every two oscillation cycles", until
"Gamma*_1 = 4.6", above which "the ball has a single flight time" (with
``Gamma'_m = sqrt(m^2 pi^2 + 4)``, 7.5). (The flights of exactly T that
appear at ``Gamma_1 = pi`` (7.4) would leave the plate where it still pushes
the bed, ``Gamma sin phi < 1``, until ``sqrt(pi^2 + 1)``; the bed that rides
the plate as (7.3) says reaches them only from there.) The thesis gives no
discharge formula for these motions. The extension here keeps (8.1)-(8.3)
and the short-impact assumption unchanged and only drops the restriction to
one flight per cycle:

* The bed's motion is the attractor of the inelastic ball reached from rest
  (exact map of :mod:`bounceball`, restitution 0), one period of which lasts
  ``C`` whole drive cycles. D/D0 is the mean of ``sqrt(g_eff/g)`` over that
  period: each time the bed rides the hopper (from a landing to the next
  take-off) contributes ``int sqrt(1 - Gamma sin phi) dphi`` over the ride,
  each landing the impact term ``sqrt(dV) sqrt(dphi)`` of (8.5) with ``dV``
  the plate's minus the bed's velocity at the landing (8.3), and the sum is
  divided by ``2 pi C``. A ``C``-cycle period averaged this way is the
  average over the attractor's flights (the period-2 bed's long and short
  flights together).
* Because ``g_eff`` is periodic in the steady motion, the mean over a cycle
  does not depend on where the cycle starts: a bed landing after ``2 pi`` and
  before ``phi_0 + 2 pi`` (``2.975 < Gamma <= sqrt(pi^2 + 1) = 3.297``) rests
  from ``phi_1 - 2 pi`` to ``phi_0``, which is (8.5) with its last integral
  read over the periodic integrand. The old cut at ``phi_1 + dphi = 2 pi``
  (:func:`validity_limit`) was therefore only the choice of window ``[0, 2 pi)``.
* The impact stays instantaneous in the integrals (the thesis's
  ``t_1 + Delta t ~ t_1``); ``dphi`` only scales the impact term, as in (8.5).
  Between ``sqrt(pi^2 + 1)`` and ``Gamma'_1 = sqrt(pi^2 + 4) = 3.724`` the bed
  never rests (flight time exactly T, ``dV = 2 pi``), so
  ``D/D0 = sqrt(dphi / (2 pi))``; there the whole discharge is the impact's.
* The range ends at ``Gamma'_2 = sqrt(4 pi^2 + 4) = 6.594`` (7.5), the end of
  the period-2 motion the thesis describes; above it the inelastic ball
  doubles again (period 4 and beyond, ch. 7.2: "other period doubling
  bifurcations occur at higher values of Gamma"), which the thesis does not
  discuss for the hopper. Every Gamma in ``[0, Gamma'_2]`` is accepted; the
  attractor there has a period of 1 or 2 cycles (tests check it).

D/D0 is continuous in Gamma over the whole range, including ``Gamma'_1``
(period doubling) and ``Gamma*_1 = 4.603`` (the short flight shrinks to
nothing), where it has infinite slope. Momentum balance over a period
(``sum of rest integrals of (1 - Gamma sin phi) + sum of dV = 2 pi C``, the
hopper supports the bed's weight on average) and the Cauchy-Schwarz inequality
bound it: ``D/D0 <= sqrt((R + n dphi) / (2 pi C))``, R the phase spent at rest
and n the landings per period, so ``D/D0 <= 1`` whenever an impact is no
longer than the mean flight (:func:`bed_cycle` gives every term).
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import pandas as pd
from scipy.integrate import quad

from .validation import check_gamma, check_gammas, check_positive, check_real
from .flight import DEFAULT_TOL, TWO_PI, landing

__all__ = ["takeoff_landing", "discharge_ratio", "discharge_rate", "discharge_curve",
           "validity_limit", "bed_cycle", "MODEL_GAMMA_MAX", "GAMMA_FLIGHT_FILLS_CYCLE",
           "GAMMA_PERIOD_DOUBLING"]

GAMMA_FLIGHT_FILLS_CYCLE = math.sqrt(math.pi ** 2 + 1)
"""``sqrt(pi^2 + 1) = 3.297``: the bed's flight from rest lasts exactly one
period T (its take-off velocity is ``pi``); above it the bed never rests."""
GAMMA_PERIOD_DOUBLING = math.sqrt(math.pi ** 2 + 4)
"""``Gamma'_1 = sqrt(pi^2 + 4) = 3.724`` (7.5): the flight of exactly T
period-doubles into a long and a short flight."""
MODEL_GAMMA_MAX = math.sqrt(4 * math.pi ** 2 + 4)
"""``Gamma'_2 = sqrt(4 pi^2 + 4) = 6.594`` (7.5): the largest Gamma of the
hopper model, the end of the period-2 motion of ch. 7.2."""

def takeoff_landing(gamma: float) -> tuple[float, float]:
    """``(phi_0, phi_1)``: take-off (7.3) and landing (7.1) phases of the
    inelastic bed, phi_1 as an absolute phase after phi_0 (it may exceed 2 pi).
    ``gamma`` in (1, 1e6]."""
    gamma = check_gamma(gamma)
    if gamma <= 1.0:
        raise ValueError(f"gamma must be > 1 for the bed to leave the hopper floor, got {gamma!r}")
    phi0 = math.asin(1.0 / gamma)
    tau, _, _ = landing(phi0, 0.0, gamma, DEFAULT_TOL)
    return phi0, phi0 + tau


def _rest_integral(a: float, b: float, gamma: float) -> float:
    """Integral of sqrt(1 - Gamma sin phi) over [a, b]. A ride across the
    start of a cycle is integrated in pieces split at ``2 pi k``, as (8.5)'s
    own two integrals are, so that no piece has a zero of the integrand
    (where it is not smooth) except at its ends."""
    def piece(lo, hi):
        val, _ = quad(lambda p: math.sqrt(max(1.0 - gamma * math.sin(p), 0.0)), lo, hi,
                      limit=200, epsabs=1e-13, epsrel=1e-12)
        return val
    cuts = [TWO_PI * k for k in range(math.floor(a / TWO_PI) + 1, math.ceil(b / TWO_PI))
            if a < TWO_PI * k < b]
    if not cuts:
        return piece(a, b)
    ends = [a, *cuts, b]
    return sum(piece(lo, hi) for lo, hi in zip(ends, ends[1:], strict=False))


def _check_dphi(dphi) -> float:
    return check_real("dphi", dphi, low=0.0, high=TWO_PI, low_open=True, high_open=True)


def validity_limit(dphi: float = 0.0) -> float:
    """Largest Gamma at which the bed lands and finishes its impact inside the
    cycle it left, ``phi_1(Gamma) + dphi <= 2 pi``: the range of (8.5) read
    literally over the window ``[0, 2 pi)``, where this module used to stop.
    :func:`discharge_ratio` is no longer limited by it (it goes on to
    :data:`MODEL_GAMMA_MAX`, continuously, see the module docstring); the
    limit is kept to mark where the thesis's own writing of (8.5) ends.

    Parameters
    ----------
    dphi : float
        Dimensionless impact duration ``w Delta t`` in [0, 2 pi); the default 0
        is the short-impact limit, about 2.975: the bed, taking off at
        ``phi_0 = arcsin(1/Gamma)``, lands exactly at the end of the cycle
        (below ``sqrt(pi^2 + 1) = 3.30``, where the flight itself lasts a whole
        period). A longer impact lowers the limit; as ``dphi -> 0`` it rises to
        the short-impact limit. At the returned Gamma itself the condition
        holds (``takeoff_landing(g)[1] + dphi <= 2 pi``).

    Raises
    ------
    ValueError
        If no ``Gamma > 1`` satisfies the condition (``dphi`` too long for even
        the shortest flights).
    """
    dphi = check_real("dphi", dphi, low=0.0, high=TWO_PI, high_open=True)
    return _validity_limit(dphi)


@lru_cache(maxsize=64)
def _validity_limit(dphi: float) -> float:
    from scipy.optimize import brentq
    lo, hi = 1.0 + 1e-9, math.sqrt(math.pi ** 2 + 1)
    def f(g):
        return takeoff_landing(g)[1] + dphi - TWO_PI
    if f(lo) > 0:
        raise ValueError(f"dphi = {dphi!r} is too long: even the flight just above Gamma = 1 "
                         f"does not leave room for the impact within the cycle (8.5)")
    g = brentq(f, lo, hi, xtol=1e-14)
    # the root to within xtol may sit a few ulps outside: step down until the limit itself
    # passes the test phi_1 + dphi <= 2 pi
    for _ in range(1000):
        if not takeoff_landing(g)[1] + dphi > TWO_PI:
            break
        g = math.nextafter(g, 0.0)
    return g


# --------------------------------------------------------------- the bed's motion
_OUTCOME_STICK = 2        # bounceball.impact.STICK: the bed rides the hopper after landing
_FIRST_FLIGHTS = 64       # flights searched for a ride before the motion is called bouncing
_TRANSIENT = 2000         # flights discarded on a bouncing attractor before its period is sought
_RECORD = 512             # flights recorded there (even: a mean over it cancels alternation)
_MAX_TRANSIENT = 256_000  # transient reached by doubling near a bifurcation (slow convergence)
_PERIOD_TOL = 1e-10       # take-off phases repeating to this define the period


def _ride_integrals(gamma: float, start: np.ndarray, end: np.ndarray) -> np.ndarray:
    return np.array([_rest_integral(float(a), float(b), gamma) if b > a else 0.0
                     for a, b in zip(start, end, strict=True)])


@lru_cache(maxsize=4096)
def _cycle(gamma: float) -> tuple:
    """One period of the inelastic bed's motion from rest (Gamma > 1), as
    ``(takeoff, landing, release, dv, rest, cycles, exact)``: per flight the
    absolute take-off and landing phases, the next take-off (``release``),
    the impact's velocity change ``dv`` (8.3) and the rest integral over the
    ride ``[landing, release]``; ``cycles`` the drive cycles they span;
    ``exact`` False only where no period was found (at a bifurcation point the
    approach to the attractor is algebraic): then the flights are a long even
    record and ``cycles`` its (non-integer) length."""
    from .mapping import SOLVER_FAILED, run_orbit
    from .orbit import raise_solver_failure

    def run(n):
        out = run_orbit(gamma, 0.0, np.int64(0), 0.0, 0.0, n, DEFAULT_TOL, DEFAULT_TOL, False)
        (to_k, to_th, to_u, la_k, la_th, la_w, _tau, outcome, wait, _ap, _st, n_done, _w0,
         status) = out
        if status == SOLVER_FAILED:
            raise_solver_failure(gamma, 0.0, to_k[n_done], to_th[n_done], to_u[n_done],
                                 int(n_done))
        return TWO_PI * to_k + to_th, TWO_PI * la_k + la_th, -la_w, outcome, wait, to_th

    def closed_by_ride(takeoff, land, dv, outcome, wait):
        # a ride ends at phi_0 with the plate's velocity: the state the bed left rest in,
        # so the flights up to the first ride are one exact period of the motion
        j = int(np.flatnonzero(outcome == _OUTCOME_STICK)[0]) + 1
        release = np.where(outcome[:j] == _OUTCOME_STICK, land[:j] + wait[:j], land[:j])
        cycles = (release[-1] - takeoff[0]) / TWO_PI
        rest = _ride_integrals(gamma, land[:j], release)
        return (takeoff[:j], land[:j], release, np.maximum(dv[:j], 0.0), rest,
                float(round(cycles)), True)

    takeoff, land, dv, outcome, wait, theta = run(_FIRST_FLIGHTS)
    if np.any(outcome == _OUTCOME_STICK):
        return closed_by_ride(takeoff, land, dv, outcome, wait)
    # the bed never rests: every landing relaunches it at once (7.2)
    n_tr = _TRANSIENT
    while True:
        takeoff, land, dv, outcome, wait, theta = run(n_tr + _RECORD + 1)
        if np.any(outcome == _OUTCOME_STICK):      # rests after a long transient after all
            return closed_by_ride(takeoff, land, dv, outcome, wait)
        th = theta[n_tr:n_tr + _RECORD]
        period = None
        for p in (1, 2, 4):
            d = (th[p:] - th[:-p] + math.pi) % TWO_PI - math.pi
            if np.all(np.abs(d) <= _PERIOD_TOL):
                period = p
                break
        if period is not None or 2 * n_tr > _MAX_TRANSIENT:
            break
        n_tr *= 2
    # one period of the relaunched motion, or (none found: at a period doubling, where the
    # motion alternates about its limit) an even record, whose mean cancels the alternation
    n = period if period is not None else _RECORD
    i = slice(n_tr, n_tr + n)
    cycles = (takeoff[n_tr + n] - takeoff[n_tr]) / TWO_PI
    if period is not None:
        cycles = float(round(cycles))
    return (takeoff[i], land[i], land[i], np.maximum(dv[i], 0.0), np.zeros(n), float(cycles),
            period is not None)


def _check_model_gamma(gamma) -> float:
    gamma = check_gamma(gamma)
    if gamma > MODEL_GAMMA_MAX:
        raise ValueError(
            f"gamma must be in [0, {MODEL_GAMMA_MAX:.6f}] (Gamma'_2 = sqrt(4 pi^2 + 4), 7.5) "
            f"for the hopper model, got {gamma!r}: beyond Gamma'_2 the inelastic bed doubles "
            "its period again, a motion the thesis's model (8.5) does not describe")
    return gamma


def bed_cycle(gamma: float) -> pd.DataFrame:
    """One period of the hopper bed's motion, the completely inelastic ball of
    ch. 7.2 reached from rest, with the terms of the discharge model.

    Parameters
    ----------
    gamma : float
        ``Gamma`` in (1, :data:`MODEL_GAMMA_MAX`].

    Returns
    -------
    pandas.DataFrame
        One row per flight: ``takeoff_phase``, ``landing_phase`` and
        ``release_phase`` (the next take-off; the landing itself when the bed
        is relaunched at once) as absolute phases [rad]; ``flight_time`` in T;
        ``impact_velocity``, the plate's minus the bed's velocity at the
        landing (``dV`` of 8.3, ``>= 0``, units ``g / w``); ``rest_phase``, the
        phase spent riding the hopper after it; ``rest_integral``, ``int
        sqrt(1 - Gamma sin phi) dphi`` over that ride. ``attrs``: ``gamma``,
        ``cycles`` (the period in drive cycles; the flights span exactly
        that; close to a period doubling, where the motion converges slowly,
        it may be closed after twice its smallest period), ``periodic``
        (False only at a bifurcation point, where the flights are a long
        record of the slowly converging motion).
        ``discharge_ratio(gamma, dphi) = (rest_integral.sum() +
        sqrt(dphi) * sqrt(impact_velocity).sum()) / (2 pi cycles)``.

    Raises
    ------
    ValueError
        For Gamma <= 1 (the bed never leaves the hopper) or above the model's
        range.
    """
    gamma = _check_model_gamma(gamma)
    if gamma <= 1.0:
        raise ValueError(f"gamma must be in (1, {MODEL_GAMMA_MAX:.6f}] for the bed to leave the "
                         f"hopper floor, got {gamma!r}")
    to, la, re, dv, rest, cycles, exact = _cycle(gamma)
    df = pd.DataFrame({"takeoff_phase": to, "landing_phase": la, "release_phase": re,
                       "flight_time": (la - to) / TWO_PI, "impact_velocity": dv,
                       "rest_phase": re - la, "rest_integral": rest})
    df.attrs.update(gamma=gamma, cycles=cycles, periodic=bool(exact))
    return df


def discharge_ratio(gamma: float, dphi: float) -> float:
    """Mean discharge rate of the vibrated hopper over that at rest, D/D0.

    Parameters
    ----------
    gamma : float
        ``Gamma`` in [0, :data:`MODEL_GAMMA_MAX`] (``Gamma'_2 = 6.594``).
    dphi : float
        Dimensionless impact duration ``w Delta t`` in (0, 2 pi) (only used for
        Gamma > 1; the thesis fits it at Gamma = 2, f = 20 Hz).

    Returns
    -------
    float
        (8.6) for Gamma <= 1; (8.5) while the bed's flight from rest lasts
        at most a cycle (``Gamma <= sqrt(pi^2 + 1)``; a landing after
        ``2 pi`` rests until ``phi_0`` of the next cycle, the last integral of
        (8.5) read over the periodic integrand); above, the mean over one
        period of the bed's attractor (:func:`bed_cycle`, module docstring).
        Below :func:`validity_limit` the value is (8.5) exactly as before the
        extension. Finite and positive; continuous in Gamma.

    Raises
    ------
    ValueError
        If ``gamma`` is outside ``[0, MODEL_GAMMA_MAX]`` or ``dphi`` outside
        (0, 2 pi).
    """
    gamma = _check_model_gamma(gamma)
    dphi = _check_dphi(dphi)
    if gamma <= 1.0:
        return _rest_integral(0.0, TWO_PI, gamma) / TWO_PI  # (8.6)
    phi0, phi1 = takeoff_landing(gamma)
    if phi1 - phi0 <= TWO_PI:
        dv = gamma * math.cos(phi1) - gamma * math.cos(phi0) + (phi1 - phi0)  # velocity change (8.3)
        impact = math.sqrt(max(dv, 0.0)) * math.sqrt(dphi)
        if phi1 <= TWO_PI:                                                   # (8.5) as written
            rest = _rest_integral(0.0, phi0, gamma) + _rest_integral(phi1, TWO_PI, gamma)
        else:             # lands in the next cycle before phi_0: rests from phi_1 - 2 pi to phi_0
            rest = _rest_integral(phi1 - TWO_PI, phi0, gamma)
        return (rest + impact) / TWO_PI
    _to, _la, _re, dv_all, rest_all, cycles, _exact = _cycle(gamma)
    total = float(np.sum(rest_all)) + math.sqrt(dphi) * float(np.sum(np.sqrt(dv_all)))
    return total / (TWO_PI * cycles)


def discharge_rate(gamma: float, dphi: float, *, bulk_density: float, outlet_diameter: float,
                   particle_diameter: float = 0.0, g: float = 9.81, c: float = 0.58,
                   k: float = 1.4) -> float:
    """Absolute mean discharge rate [kg/s] of a vibrated 3D hopper: the
    Beverloo rate ``c rho_b sqrt(g) (D_h - k d)^(5/2)`` (Nedderman et al. 1982,
    eq. 8.1 at rest) times :func:`discharge_ratio`. Constants are parameters
    (SI: ``bulk_density`` kg/m^3, diameters m, ``g`` m/s^2), each positive and
    finite; a rate that overflows is refused."""
    rho = check_positive("bulk_density", bulk_density)
    D = check_positive("outlet_diameter", outlet_diameter)
    d = check_real("particle_diameter", particle_diameter, low=0.0)
    g = check_positive("g", g)
    c = check_positive("c", c)
    k = check_real("k", k, low=0.0)
    eff = D - k * d
    if eff <= 0:
        raise ValueError(f"outlet_diameter must exceed k * particle_diameter = {k * d:g}, got {D:g}")
    try:
        rate = c * rho * math.sqrt(g) * eff ** 2.5 * discharge_ratio(gamma, dphi)
    except OverflowError:
        rate = math.inf
    if not math.isfinite(rate):
        raise ValueError(f"the rate overflows: bulk_density={rho:g}, outlet_diameter={D:g}, "
                         f"g={g:g}, c={c:g} are too large together")
    return rate


def discharge_curve(gammas, dphi: float) -> pd.DataFrame:
    """D/D0 over a Gamma range (fig 8.6).

    ``gammas`` (a non-empty sequence of numbers in [0, 1e6]) and ``dphi`` (in
    (0, 2 pi)) are checked first; bad values raise ``ValueError``. Gamma values
    above :data:`MODEL_GAMMA_MAX`, where the model does not apply, are listed
    in ``attrs['outside']`` and left out of the frame; ``attrs['limit']`` is
    that largest Gamma of the model (the same for every ``dphi``: the
    short-impact model is not limited by where the impact ends).
    """
    g = check_gammas(gammas)
    dphi = _check_dphi(dphi)
    rows, outside = [], []
    for gm in g:
        if gm > MODEL_GAMMA_MAX:
            outside.append(float(gm))
            continue
        rows.append((gm, dphi, discharge_ratio(gm, dphi)))
    df = pd.DataFrame(rows, columns=["gamma", "dphi", "ratio"])
    df.attrs["outside"] = outside
    df.attrs["limit"] = MODEL_GAMMA_MAX
    return df
