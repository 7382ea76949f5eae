"""Bifurcation diagrams over Gamma and the characteristic values read from
them by computation (figs 4.7, 7.4)."""
from __future__ import annotations

import math
import time

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from .validation import (MAX_FLIGHTS, MAX_RECORDS, check_count,
                      check_gammas, check_int, check_m, check_real, check_restitution,
                      check_tol)
from .attractor import LyapunovExponent, _check_lyapunov_record, _lyapunov
from .flight import DEFAULT_TOL, TWO_PI, landing
from .fixed_points import thresholds
from .impact import DEFAULT_CHATTER_TOL
from .mapping import (OK, Q_FLIGHT_TIME, Q_IMPACT_PHASE, Q_IMPACT_VELOCITY, Q_SEPARATION,
                      sweep_continuation, sweep_starts)
from .orbit import start_state

__all__ = ["bifurcation_diagram", "lyapunov_sweep", "gamma_flight_reaches_period",
           "gamma_star", "QUANTITIES", "MODES"]

QUANTITIES = {
    "flight_time": (Q_FLIGHT_TIME, "flight duration in T (fig 7.4)"),
    "impact_phase": (Q_IMPACT_PHASE, "landing phase mod 2 pi [rad]"),
    "separation": (Q_SEPARATION, "largest ball-plate separation in a flight, P units (fig 4.7)"),
    "impact_velocity": (Q_IMPACT_VELOCITY, "relative velocity just before impact"),
}

MODES = {
    "restart": "every Gamma from the same start (phase0, velocity0; default at rest)",
    "continuation": "each Gamma from the attractor of the previous one, swept up then down",
    "multistart": "every Gamma from n_starts starts (the given one and seeded random ones)",
}


def _check_sweep_failure(status, gammas, restitution):
    bad = np.flatnonzero(status != OK)
    if bad.size:
        raise RuntimeError(
            f"bounceball: the landing solver did not converge at gamma={float(gammas[bad[0]])!r}, "
            f"restitution={restitution!r}; this is a bug, please report the input")


def _tidy(blocks, quantity, min_flight_time, extra=None):
    """Rows (gamma, flight, value[, extra columns]) from per-Gamma records."""
    cols = {"gamma": [], "flight": [], "value": []}
    extra_cols = {} if extra is None else {k: [] for k in extra}
    resting = []
    for b in blocks:
        g, v, ft = b["gamma"], b["values"], b["flight_times"]
        if v.size == 0:
            resting.append(float(g))
            continue
        idx = np.arange(v.size)
        if min_flight_time > 0:
            keep = ft >= min_flight_time
            v, idx = v[keep], idx[keep]
        cols["gamma"].append(np.full(v.size, g))
        cols["flight"].append(idx)
        cols["value"].append(v)
        for k in extra_cols:
            extra_cols[k].append(np.full(v.size, b[k], dtype=object if isinstance(b[k], str)
                                         else None))
    data = {
        "gamma": np.concatenate(cols["gamma"]) if cols["gamma"] else np.empty(0),
        "flight": np.concatenate(cols["flight"]) if cols["flight"] else np.empty(0, int),
        "quantity": quantity,
        "value": np.concatenate(cols["value"]) if cols["value"] else np.empty(0),
    }
    for k, parts in extra_cols.items():
        data[k] = np.concatenate(parts) if parts else np.empty(0)
    return pd.DataFrame(data), resting


def bifurcation_diagram(gammas, restitution: float, quantity: str = "flight_time", *,
                        mode: str = "restart", n_transient: int = 500, n_record: int = 200,
                        phase0: float = 0.0, velocity0: float | None = None,
                        n_starts: int = 8, seed: int = 0, min_flight_time: float = 0.0,
                        tol: float = DEFAULT_TOL,
                        chatter_tol: float = DEFAULT_CHATTER_TOL) -> pd.DataFrame:
    """Sweep Gamma and record a quantity on the attractor (transients dropped).

    Parameters
    ----------
    gammas : array_like
        Gamma values in [0, 1e6] (a non-empty 1-D sequence of numbers).
    restitution : float
        ``e`` in [0, 1].
    quantity : str
        One of :data:`QUANTITIES`.
    mode : str
        One of :data:`MODES`:

        * ``"restart"`` (default): every Gamma starts from ``(phase0,
          velocity0)``; computed in parallel (numba threads). From rest this
          finds the attractor whose basin holds the resting ball, which at
          e = 0.5 is chattering for most Gamma.
        * ``"continuation"``: the Gammas are visited in increasing order, the
          first from ``(phase0, velocity0)``, each later one from the take-off
          state the previous one ended in (so a branch is followed past the
          point where a restart would leave it), then in decreasing order
          from where the up sweep ended. Column ``sweep`` is ``"up"`` or
          ``"down"``; where the two differ the diagram shows hysteresis
          (coexisting attractors).
        * ``"multistart"``: every Gamma from ``n_starts`` starts: start 0 is
          ``(phase0, velocity0)``, the others take off at a seeded random phase
          in [0, 2 pi) with a relative velocity uniform in
          ``[0, 2 (max(gammas) + pi)]``. Column ``start`` numbers them.
    n_transient, n_record : int
        Flights discarded, then recorded, per Gamma (and per start / sweep).
    phase0, velocity0 : float
        The start (``velocity0`` absolute, as in :func:`bounceball.orbit`;
        default: at rest on the plate at phase 0).
    n_starts : int
        Starts per Gamma for ``mode="multistart"`` (1 to 1000).
    seed : int
        Seed of the random starts of ``mode="multistart"``.
    min_flight_time : float
        Drop records of flights shorter than this many T (chattering bounces).

    Returns
    -------
    pandas.DataFrame
        Tidy: columns ``gamma``, ``flight`` (index within the record),
        ``quantity`` and ``value``, plus ``sweep`` (continuation) or ``start``
        (multistart). ``attrs`` hold ``mode``, ``impacts`` (flights
        computed), ``seconds`` (wall time, compilation excluded after first
        call) and ``resting`` (Gamma values where the ball never leaves the
        plate, each once).
    """
    g = check_gammas(gammas)
    e = check_restitution(restitution)
    if not isinstance(quantity, str) or quantity not in QUANTITIES:
        raise ValueError(f"quantity must be one of {sorted(QUANTITIES)}, got {quantity!r}")
    if not isinstance(mode, str) or mode not in MODES:
        raise ValueError(f"mode must be one of {sorted(MODES)}, got {mode!r}")
    n_transient = check_count("n_transient", n_transient, 0)
    n_record = check_count("n_record", n_record, 1)
    n_starts = check_count("n_starts", n_starts, 1, 1000)
    seed = check_int("seed", seed, 0)
    min_flight_time = check_real("min_flight_time", min_flight_time, low=0.0)
    tol = check_tol("tol", tol)
    chatter_tol = check_tol("chatter_tol", chatter_tol)
    copies = {"restart": 1, "continuation": 2, "multistart": n_starts}[mode]
    if g.size * n_record * copies > MAX_RECORDS:
        raise ValueError(f"len(gammas) * n_record{' * ' + str(copies) if copies > 1 else ''} "
                         f"must be at most {MAX_RECORDS:g} recorded values, got "
                         f"{g.size} * {n_record}")
    if n_transient + n_record > MAX_FLIGHTS:
        raise ValueError(f"n_transient + n_record must be at most {MAX_FLIGHTS:g} flights, "
                         f"got {n_transient} + {n_record}")
    code = QUANTITIES[quantity][0]
    t0 = time.perf_counter()
    impacts = 0
    blocks = []
    extra = None

    if mode == "continuation":
        extra = ["sweep"]
        up = np.unique(g)
        k0, th0, u0 = start_state(float(up[0]), phase0, velocity0)
        vals, fts, n_valid, imp, status, last_th, last_u = sweep_continuation(
            up, e, th0 + TWO_PI * k0, u0, n_transient, n_record, code, tol, chatter_tol)
        _check_sweep_failure(status, up, e)
        impacts += int(imp.sum())
        for i in range(up.size):
            blocks.append({"gamma": up[i], "values": vals[i, :n_valid[i]],
                           "flight_times": fts[i, :n_valid[i]], "sweep": "up"})
        # down again from the state the up sweep ended in
        down = up[::-1].copy()
        vals, fts, n_valid, imp, status, _, _ = sweep_continuation(
            down, e, last_th, last_u, n_transient, n_record, code, tol, chatter_tol)
        _check_sweep_failure(status, down, e)
        impacts += int(imp.sum())
        for i in range(down.size):
            blocks.append({"gamma": down[i], "values": vals[i, :n_valid[i]],
                           "flight_times": fts[i, :n_valid[i]], "sweep": "down"})
    else:
        # one kernel call for every (start, Gamma) pair, in parallel
        st = [start_state(float(gi), phase0, velocity0) for gi in g]
        theta0s = [th0 + TWO_PI * k0 for k0, th0, _ in st]
        u0s = [u0 for _, _, u0 in st]
        labels = [0] * g.size
        gs = list(g)
        if mode == "multistart":
            extra = ["start"]
            rng = np.random.default_rng(seed)
            vmax = 2.0 * (float(g.max()) + math.pi)
            for si in range(1, n_starts):
                ph = float(rng.uniform(0.0, TWO_PI))
                ur = float(rng.uniform(0.0, vmax))
                gs += list(g)
                theta0s += [ph] * g.size
                u0s += [ur] * g.size
                labels += [si] * g.size
        g_all = np.array(gs)
        vals, fts, n_valid, imp, status = sweep_starts(g_all, e, np.array(theta0s), np.array(u0s),
                                                       n_transient, n_record, code, tol,
                                                       chatter_tol)
        _check_sweep_failure(status, g_all, e)
        impacts += int(imp.sum())
        for i in range(g_all.size):
            b = {"gamma": g_all[i], "values": vals[i, :n_valid[i]], "flight_times": fts[i, :n_valid[i]]}
            if mode == "multistart":
                b["start"] = labels[i]
            blocks.append(b)
    df, resting = _tidy(blocks, quantity, min_flight_time, extra)
    seconds = time.perf_counter() - t0
    df.attrs.update(restitution=e, mode=mode, impacts=impacts, seconds=seconds,
                    resting=sorted(set(resting)), description=QUANTITIES[quantity][1])
    return df


def lyapunov_sweep(gammas, restitution: float, *, n_transient: int = 1000,
                   n_record: int = 5000, n_blocks: int = 20, phase0: float = 0.0,
                   velocity0: float | None = None, tol: float = DEFAULT_TOL,
                   chatter_tol: float = DEFAULT_CHATTER_TOL) -> pd.DataFrame:
    """Largest Lyapunov exponent (per impact) along a Gamma sweep, each Gamma
    from the same start, by :func:`bounceball.lyapunov_exponent` (the one
    definition, with the block standard error).

    Returns
    -------
    pandas.DataFrame
        Columns ``gamma``, ``lyapunov`` (``-inf`` where the attractor rides the
        plate) and ``lyapunov_stderr``.
    """
    g = check_gammas(gammas)
    e = check_restitution(restitution)
    n_transient, n_record, n_blocks, tol, chatter_tol = _check_lyapunov_record(
        n_transient, n_record, n_blocks, tol, chatter_tol)
    out = np.empty(g.size)
    err = np.empty(g.size)
    for i, gi in enumerate(g):
        k0, th0, u0 = start_state(float(gi), phase0, velocity0)
        lam: LyapunovExponent = _lyapunov(float(gi), e, k0, th0, u0, n_transient, n_record,
                                          n_blocks, tol, chatter_tol)
        out[i] = lam.value
        err[i] = lam.stderr
    return pd.DataFrame({"gamma": g, "lyapunov": out, "lyapunov_stderr": err})


def _flight_from_rest(gamma: float) -> tuple[float, float]:
    """Inelastic ball: take-off phase arcsin(1/Gamma) (7.3) with the plate's
    velocity, and the duration of the flight that follows (7.1)."""
    ta = math.asin(1.0 / gamma)
    tau, _, _ = landing(ta, 0.0, gamma, DEFAULT_TOL)
    return ta, tau


def gamma_flight_reaches_period(m: int = 1) -> float:
    """Smallest Gamma at which the inelastic ball's flight from rest lasts
    ``m`` periods: the flight-time curve of fig 7.4 reaching ``m T``
    (closed form for m = 1: ``sqrt(pi^2 + 1)``, where V* = pi is the plate
    velocity at take-off). ``m`` is a number of drive cycles, in [1, 1e5]."""
    m = check_m(m)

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
    remains. Found by Brent's method between Gamma'_m and Gamma_{m+1}.
    ``m`` (drive cycles of the period-m branch) in [1, 1e5]."""
    m = check_m(m)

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
