"""Bifurcation diagrams over Gamma and the characteristic values read from
them by computation (figs 4.7, 7.4)."""
from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from ._checks import check_gammas, check_int, check_real, check_restitution
from .flight import DEFAULT_TOL, TWO_PI, first_landing
from .fixed_points import thresholds
from .impact import DEFAULT_CHATTER_TOL
from .mapping import (Q_FLIGHT_TIME, Q_IMPACT_PHASE, Q_IMPACT_VELOCITY, Q_SEPARATION,
                      lyapunov_kernel, sweep)
from .orbit import start_state

__all__ = ["bifurcation_diagram", "lyapunov_sweep", "gamma_flight_reaches_period",
           "gamma_star", "QUANTITIES"]

QUANTITIES = {
    "flight_time": (Q_FLIGHT_TIME, "flight duration in T (fig 7.4)"),
    "impact_phase": (Q_IMPACT_PHASE, "landing phase mod 2 pi [rad]"),
    "separation": (Q_SEPARATION, "largest ball-plate separation in a flight, P units (fig 4.7)"),
    "impact_velocity": (Q_IMPACT_VELOCITY, "relative velocity just before impact"),
}


def bifurcation_diagram(gammas, restitution: float, quantity: str = "flight_time", *,
                        n_transient: int = 500, n_record: int = 200, phase0: float = 0.0,
                        velocity0: float | None = None, min_flight_time: float = 0.0,
                        tol: float = DEFAULT_TOL,
                        chatter_tol: float = DEFAULT_CHATTER_TOL) -> pd.DataFrame:
    """Sweep Gamma and record a quantity on the attractor (transients dropped).

    Parameters
    ----------
    gammas : array_like
        Gamma values (>= 0); computed in parallel (numba threads).
    restitution : float
        ``e`` in [0, 1].
    quantity : str
        One of :data:`QUANTITIES`.
    n_transient, n_record : int
        Flights discarded, then recorded, per Gamma.
    phase0, velocity0 : float
        Start for every Gamma (default: at rest on the plate at phase 0).
    min_flight_time : float
        Drop records of flights shorter than this many T (chattering bounces).

    Returns
    -------
    pandas.DataFrame
        Tidy: columns ``gamma``, ``flight`` (index within the record),
        ``quantity`` and ``value``. ``attrs`` hold ``impacts`` (flights
        computed), ``seconds`` (wall time, compilation excluded after first call)
        and ``resting`` (Gamma values where the ball never leaves the plate).
    """
    g = check_gammas(gammas)
    e = check_restitution(restitution)
    if quantity not in QUANTITIES:
        raise ValueError(f"quantity must be one of {sorted(QUANTITIES)}, got {quantity!r}")
    n_transient = check_int("n_transient", n_transient, 0)
    n_record = check_int("n_record", n_record, 1)
    min_flight_time = check_real("min_flight_time", min_flight_time, low=0.0)
    code = QUANTITIES[quantity][0]
    rows_g, rows_i, rows_v = [], [], []
    resting = []
    impacts = 0
    t0 = time.perf_counter()
    # one start per Gamma: the start must be valid for every Gamma
    starts = [start_state(float(gi), phase0, velocity0) for gi in g]
    same_u = len({round(s[2], 15) for s in starts}) == 1
    if same_u:
        k0, th0, u0 = starts[0]
        vals, fts, n_valid, imp = sweep(g, e, th0 + TWO_PI * k0, u0, n_transient, n_record,
                                        code, tol, chatter_tol)
        blocks = [(i, vals[i, :n_valid[i]], fts[i, :n_valid[i]]) for i in range(len(g))]
        impacts = int(imp.sum())
    else:  # the relative start velocity depends on Gamma: one kernel call each
        blocks = []
        for i, (k0, th0, u0) in enumerate(starts):
            vals, fts, n_valid, imp = sweep(g[i:i + 1], e, th0 + TWO_PI * k0, u0, n_transient,
                                            n_record, code, tol, chatter_tol)
            blocks.append((i, vals[0, :n_valid[0]], fts[0, :n_valid[0]]))
            impacts += int(imp.sum())
    for i, v, ft in blocks:
        if v.size == 0:
            resting.append(float(g[i]))
            continue
        idx = np.arange(v.size)
        if min_flight_time > 0:
            keep = ft >= min_flight_time
            v, idx = v[keep], idx[keep]
        rows_g.append(np.full(v.size, g[i]))
        rows_i.append(idx)
        rows_v.append(v)
    seconds = time.perf_counter() - t0
    df = pd.DataFrame({
        "gamma": np.concatenate(rows_g) if rows_g else np.empty(0),
        "flight": np.concatenate(rows_i) if rows_i else np.empty(0, int),
        "quantity": quantity,
        "value": np.concatenate(rows_v) if rows_v else np.empty(0),
    })
    df.attrs.update(restitution=e, impacts=impacts, seconds=seconds, resting=resting,
                    description=QUANTITIES[quantity][1])
    return df


def lyapunov_sweep(gammas, restitution: float, *, n_transient: int = 1000,
                   n_record: int = 5000, phase0: float = 0.0,
                   velocity0: float | None = None) -> pd.DataFrame:
    """Largest Lyapunov exponent (per impact) along a Gamma sweep; ``-inf``
    where the attractor rides the plate. Returns columns ``gamma``, ``lyapunov``."""
    g = check_gammas(gammas)
    e = check_restitution(restitution)
    out = np.empty(g.size)
    for i, gi in enumerate(g):
        k0, th0, u0 = start_state(float(gi), phase0, velocity0)
        out[i] = lyapunov_kernel(float(gi), e, th0 + TWO_PI * k0, u0, n_transient, n_record,
                                 DEFAULT_TOL, DEFAULT_CHATTER_TOL)
    return pd.DataFrame({"gamma": g, "lyapunov": out})


def _flight_from_rest(gamma: float) -> tuple[float, float]:
    """Inelastic ball: take-off phase arcsin(1/Gamma) (7.3) with the plate's
    velocity, and the duration of the flight that follows (7.1)."""
    ta = math.asin(1.0 / gamma)
    tau, _, _ = first_landing(ta, 0.0, gamma, DEFAULT_TOL)
    return ta, tau


def gamma_flight_reaches_period(m: int = 1) -> float:
    """Smallest Gamma at which the inelastic ball's flight from rest lasts
    ``m`` periods: the flight-time curve of fig 7.4 reaching ``m T``
    (closed form for m = 1: ``sqrt(pi^2 + 1)``, where V* = pi is the plate
    velocity at take-off)."""
    m = check_int("m", m, 1)
    def f(g):
        return _flight_from_rest(g)[1] - TWO_PI * m

    lo, hi = 1.0 + 1e-9, 1.5
    while f(hi) < 0:
        lo, hi = hi, hi * 1.5
    return brentq(f, lo, hi, xtol=1e-14)


def gamma_star(m: int = 1) -> float:
    """``Gamma*_m`` of the inelastic ball (ch. 7.2, thesis: Gamma*_1 = 4.6):
    above Gamma'_m the period-doubled motion has a long and a short flight;
    the short one shrinks to zero where the long flight from rest lands
    exactly at the end of the phase interval in which the plate falls away
    faster than g (``phi = pi - arcsin(1/Gamma)``), so only one flight time
    remains. Found by Brent's method between Gamma'_m and Gamma_{m+1}."""
    m = check_int("m", m, 1)

    def f(g):
        ta, tau = _flight_from_rest(g)
        land = ta + tau
        target = math.pi - ta + TWO_PI * (math.floor((land - (math.pi - ta)) / TWO_PI + 0.5))
        return land - target
    lo = thresholds(0.0, m)[1]
    hi = thresholds(0.0, m + 1)[0]
    grid = np.linspace(lo + 1e-6, hi - 1e-6, 200)
    vals = np.array([f(x) for x in grid])
    sign = np.where(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)[0]
    for i in sign:  # the first genuine root (skip wrap-around jumps of the target)
        a, b = grid[i], grid[i + 1]
        if abs(vals[i]) < 1.0 and abs(vals[i + 1]) < 1.0:
            return brentq(f, a, b, xtol=1e-13)
    raise RuntimeError("gamma_star: no merging found between Gamma'_m and Gamma_{m+1}")
