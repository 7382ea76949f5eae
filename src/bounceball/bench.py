"""Benchmarks of the exact impact solver: throughput, a whole bifurcation
diagram, and speed against accuracy versus ``scipy.integrate.solve_ivp`` with
a terminal event, including the cases where the event approach fails.

:func:`throughput` and :func:`diagram_time` time the map;
:func:`reference_landing` (mpmath, 30 digits) is the truth that
:func:`accuracy_table` measures this solver and :func:`ivp_landing` against;
:func:`grazing_cases` counts skipped grazing contacts and
:func:`chattering_case` follows a complete chattering sequence (eq. 7.3).
``figures/bench_impact_solver.py`` calls them. Timings are only as good as
the machine is idle.
"""
from __future__ import annotations

import math
import time

import numba
import numpy as np
import pandas as pd

from .bifurcation import bifurcation_diagram
from .fixed_points import thresholds
from .flight import first_landing, gap
from .mapping import sweep
from .orbit import orbit
from .validation import check_count, check_gamma, check_real, check_restitution

__all__ = ["SEED", "throughput", "diagram_time", "reference_landing", "ivp_landing",
           "accuracy_table", "grazing_cases", "chattering_case"]

TWO_PI = 2 * math.pi
SEED = 20261213
"""Seed of the random flights when no generator is given."""


def _rng(rng):
    if rng is None:
        return np.random.default_rng(SEED)
    if not isinstance(rng, np.random.Generator):
        raise TypeError(f"rng must be a numpy.random.Generator or None, got {type(rng).__name__}")
    return rng


def throughput(e: float, threads: int, n_gamma: int = 200, n_flights: int = 5000) -> dict:
    """Impacts per second of the map sweep (``bounceball.mapping.sweep``) over
    ``n_gamma`` Gammas (1.2 ... 7.5 for e = 0, else 0.5 ... 7.5), ``n_flights``
    flights each, on ``threads`` threads; best of three.

    Returns
    -------
    dict
        ``restitution``, ``threads``, ``impacts``, ``seconds``, ``impacts_per_s``.
    """
    e = check_restitution(e)
    threads = check_count("threads", threads, 1, numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]
    n_gamma = check_count("n_gamma", n_gamma, 2)
    n_flights = check_count("n_flights", n_flights, 1)
    gammas = np.linspace(1.2, 7.5, n_gamma) if e == 0 else np.linspace(0.5, 7.5, n_gamma)
    numba.set_num_threads(threads)
    sweep(gammas[:2], e, 0.0, 0.0, 5, 5, 0, 1e-13, 1e-13)  # warm
    best = math.inf
    for _ in range(3):
        t = time.perf_counter()
        _, _, _, imp, _ = sweep(gammas, e, 0.0, 0.0, 0, n_flights, 0, 1e-13, 1e-13)
        best = min(best, time.perf_counter() - t)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]
    n = int(imp.sum())
    return {"restitution": e, "threads": threads, "impacts": n, "seconds": best,
            "impacts_per_s": n / best}


def diagram_time(n_gamma: int = 1000, n_flights: int = 1000) -> dict:
    """Seconds of a whole bifurcation diagram (``n_gamma`` Gammas on 1 ... 8,
    ``n_flights`` transient and recorded flights) at e = 0 and 0.8.

    Returns
    -------
    dict
        ``"e=<e>"`` -> ``{"seconds", "impacts", "threads"}``.
    """
    n_gamma = check_count("n_gamma", n_gamma, 3)
    n_flights = check_count("n_flights", n_flights, 1)
    gammas = np.linspace(1.0, 8.0, n_gamma)
    out = {}
    for e in (0.0, 0.8):
        bifurcation_diagram(gammas[:3], e, n_transient=5, n_record=5)
        t = time.perf_counter()
        d = bifurcation_diagram(gammas, e, n_transient=n_flights, n_record=n_flights)
        out[f"e={e}"] = {"seconds": time.perf_counter() - t, "impacts": d.attrs["impacts"],
                         "threads": numba.get_num_threads()}
    return out


# ---------------------------------------------------------------- accuracy
def reference_landing(theta0: float, u: float, gamma: float, tau0: float) -> float:
    """The landing to 30 digits: mpmath's root (40 digits of working precision)
    of the gap (eq. 4.2) of a flight leaving at phase ``theta0`` with relative
    velocity ``u``, started from the landing estimate ``tau0`` (flight
    duration, rad); returns the flight duration."""
    import mpmath
    mpmath.mp.dps = 40
    s0, c0 = mpmath.sin(theta0), mpmath.cos(theta0)
    def f(t):
        return u * t - t * t / 2 - gamma * (mpmath.sin(theta0 + t) - s0 - t * c0)

    return float(mpmath.findroot(f, mpmath.mpf(tau0)))


def ivp_landing(theta0: float, u: float, gamma: float, rtol: float,
                method: str = "DOP853") -> float:
    """Flight duration from ``scipy.integrate.solve_ivp``: the ball's state
    (P, V) with a terminal event on the gap P - Gamma sin(phi) falling
    through zero (atol = rtol / 1000); NaN when no event is found."""
    from scipy.integrate import solve_ivp
    p0 = gamma * math.sin(theta0)
    v0 = u + gamma * math.cos(theta0)

    def rhs(t, y):
        return (y[1], -1.0)

    def ev(t, y):
        return y[0] - gamma * math.sin(t)
    ev.terminal = True  # type: ignore[attr-defined]
    ev.direction = -1  # type: ignore[attr-defined]
    sol = solve_ivp(rhs, (theta0, theta0 + 4 * (v0 + gamma + 2) + 10), (p0 + 1e-300, v0),
                    method=method, rtol=rtol, atol=rtol * 1e-3, events=ev)
    if sol.t_events[0].size == 0:
        return math.nan
    return float(sol.t_events[0][0] - theta0)


@numba.njit(cache=True)
def _batch(thetas, us, gamma, tol):
    """All flights of the accuracy set inside one compiled loop, so the time
    per impact is the solver's, not Python's call overhead."""
    out = np.empty(thetas.size)
    for i in range(thetas.size):
        out[i] = first_landing(thetas[i], us[i], gamma, tol)[0]
    return out


def accuracy_table(n: int = 120, rng=None, gamma: float = 3.0, reps: int = 2000) -> pd.DataFrame:
    """Speed against accuracy of the landing: this solver at three tolerances
    and ``solve_ivp`` (RK45, DOP853) with a terminal event at three rtols, on
    ``n`` random flights (phase in [0, 2 pi), velocity in [0.2, 6]) at
    ``gamma``, against :func:`reference_landing`.

    Parameters
    ----------
    n : int
        Flights.
    rng : numpy.random.Generator, optional
        Draws the flights (None: seeded with :data:`SEED`).
    gamma : float
    reps : int
        Repetitions of this solver's batch for its timing.

    Returns
    -------
    pandas.DataFrame
        One row per method and setting: ``method``, ``setting``,
        ``s_per_impact``, ``max_error``, ``median_error`` (phase, rad).
    """
    n = check_count("n", n, 1)
    rng = _rng(rng)
    gamma = check_gamma(gamma)
    reps = check_count("reps", reps, 1)
    starts = [(rng.uniform(0, TWO_PI), rng.uniform(0.2, 6.0)) for _ in range(n)]
    refs = []
    for th, u in starts:
        tau, _, _ = first_landing(th, u, gamma, 1e-13)
        refs.append(reference_landing(th, u, gamma, tau))
    rows = []
    # this solver at several tolerances (timing over many repetitions)
    for tol in (1e-6, 1e-9, 1e-13):
        ths = np.array([x[0] for x in starts])
        us = np.array([x[1] for x in starts])
        errs = list(np.abs(_batch(ths, us, gamma, tol) - np.array(refs)))
        t = time.perf_counter()
        for _ in range(reps):
            _batch(ths, us, gamma, tol)
        dt = (time.perf_counter() - t) / (reps * n)
        rows.append({"method": "bounceball safe-step", "setting": f"tol={tol:g}",
                     "s_per_impact": dt, "max_error": max(errs), "median_error": float(np.median(errs))})
    for method in ("RK45", "DOP853"):
        for rtol in (1e-6, 1e-9, 1e-12):
            errs = []
            t = time.perf_counter()
            for (th, u), ref in zip(starts, refs, strict=True):
                tau = ivp_landing(th, u, gamma, rtol, method)
                errs.append(abs(tau - ref) if np.isfinite(tau) else math.inf)
            dt = (time.perf_counter() - t) / n
            rows.append({"method": f"solve_ivp {method} + event", "setting": f"rtol={rtol:g}",
                         "s_per_impact": dt, "max_error": max(errs),
                         "median_error": float(np.median(errs))})
    return pd.DataFrame(rows)


def grazing_cases(n: int = 200, rng=None) -> dict:
    """Grazing contacts: ``n`` flights made tangent to the plate and lowered by
    a depth of 1e-10 ... 1e-4, so that the true first contact is the shallow
    dip. Counts how often each method lands after it (skips the earlier
    contact): this solver, and ``solve_ivp`` DOP853 at three rtols.

    Returns
    -------
    dict
        ``"bounceball"`` and ``"solve_ivp DOP853 rtol=<r>"`` -> ``{"cases",
        "skipped_contacts"}``.
    """
    n = check_count("n", n, 1)
    rng = _rng(rng)
    cases: list[tuple[float, float, float, float, float]] = []
    while len(cases) < n:
        th, tg = rng.uniform(0, TWO_PI), rng.uniform(0.3, 10.0)
        s0, c0 = math.sin(th), math.cos(th)
        B = math.sin(th + tg) - s0 - tg * c0
        dB = math.cos(th + tg) - c0
        det = B - tg * dB
        if abs(det) < 1e-6:
            continue
        gamma = tg * tg / 2 / det
        u = tg + gamma * dB
        if not (0 < gamma < 10 and u > 0.05 and -1 + gamma * math.sin(th + tg) > 0.05):
            continue
        depth = 10 ** rng.uniform(-10, -4)
        u2 = u - depth / tg
        tau_true, _, _ = first_landing(th, u2, gamma, 1e-13)
        if tau_true > tg + 1e-9:
            continue
        cases.append((th, u2, gamma, tau_true, tg))
    out = {}
    miss = sum(first_landing(th, u, g, 1e-13)[0] > tt + 1e-9 for th, u, g, tt, _ in cases)
    out["bounceball"] = {"cases": n, "skipped_contacts": int(miss)}
    for rtol in (1e-6, 1e-9, 1e-12):
        miss = 0
        for th, u, g, tt, _ in cases:
            tau = ivp_landing(th, u, g, rtol)
            if not np.isfinite(tau) or tau > tt + 1e-6:
                miss += 1
        out[f"solve_ivp DOP853 rtol={rtol:g}"] = {"cases": n, "skipped_contacts": miss}
    return out


def chattering_case(restitution: float = 0.5, factor: float = 1.2) -> dict:
    """Complete chattering near Gamma_1 (default e = 0.5, Gamma = 1.2 Gamma_1):
    follow impacts with ``solve_ivp`` restarted at each event until it fails
    (or 400 impacts), and compare with this solver, which sums the sequence
    and takes off per (7.3).

    Returns
    -------
    dict
        ``gamma``, ``restitution``, ``bounceball`` (impacts before the sum,
        take-off phase, arcsin(1/Gamma)) and per rtol ``"solve_ivp rtol=<r>"``
        -> ``{"status", "impacts", "seconds", "final_phase_mod_2pi"}``.
    """
    e = check_real("restitution", restitution, 0.0, 1.0, low_open=True, high_open=True)
    factor = check_real("factor", factor, 1.0, 10.0, low_open=True)
    gamma = factor * thresholds(e)[0]  # 1.257 by default: above 1 g, so the ball can leave
    df = orbit(gamma, e, 200, 0.0, None)
    ch = df[df.outcome == "chatter"]
    res = {"gamma": gamma, "restitution": e,
           "bounceball": {"explicit_impacts_before_sum": int(df.index.get_loc(ch.index[0]) + 1),
                          "takeoff_after_chatter_mod_2pi": float(df.takeoff_phase.iloc[
                              df.index.get_loc(ch.index[0]) + 1] % TWO_PI),
                          "expected_arcsin_1_over_gamma": math.asin(1 / gamma)}}
    for rtol in (1e-6, 1e-9, 1e-12):
        th, u = math.asin(1 / gamma), 1e-12  # leaves the plate as in (7.3)
        impacts, status = 0, "ok"
        phi = th
        t0 = time.perf_counter()
        while impacts < 400:
            tau = ivp_landing(phi, u, gamma, rtol)
            if not np.isfinite(tau) or tau <= 0:
                status = f"no event found after {impacts} impacts"
                break
            s0, c0 = math.sin(phi), math.cos(phi)
            _, w, _ = gap(tau, s0, c0, u, gamma)
            phi += tau
            u = -e * w
            impacts += 1
            if u < 1e-14:
                status = f"velocity underflow after {impacts} impacts"
                break
        if impacts >= 400:
            status = "still chattering after 400 impacts (never takes off)"
        res[f"solve_ivp rtol={rtol:g}"] = {"status": status, "impacts": impacts,
                                          "seconds": time.perf_counter() - t0,
                                          "final_phase_mod_2pi": phi % TWO_PI}
    return res
