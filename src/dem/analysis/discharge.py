"""Discharge measures of the vibrated hopper (thesis ch. 8), set against the
effective-gravity model of :mod:`bounceball.hopper` (eqs 8.1-8.6).

- :func:`discharge_rate`: mean rate D over ``[start, stop)`` with a standard
  error from blocks of whole cycles; :func:`rate_ratio` D/D0 with its error;
  :func:`clogged` whether some block saw no exit.
- :func:`phase_rate`: instantaneous rate per phase bin over many cycles
  (fig 8.4); :func:`effective_gravity` the model's g_eff/g (8.2)-(8.3), whose
  square root is the model's instantaneous rate over D0 (8.1).
- :func:`beverloo_fit`: D0 = C (W_e - k d)^(3/2) for the 2D hopper, fitted k.
- :func:`fit_impact_duration`: dphi of (8.5) from one measured D/D0 (the
  thesis fits it at Gamma = 2); :func:`model_residuals` the fit quality.

Pure functions of exit times and phases (from :class:`dem.hopper.Discharge`):
no simulation is needed to test them. Rates in particles per second.
"""
from __future__ import annotations
import math
from typing import NamedTuple
import numpy as np
import pandas as pd
from bounceball.validation import check_int, check_real
from ..constants import TWO_PI


def clogged(exit_times, start: float, stop: float, block: float) -> bool:
    """True if some block of ``block`` seconds in ``[start, stop)`` saw no
    exit: the exit arched over (2D hoppers clog for W_e of a few d) and the
    rate is not a steady discharge rate."""
    t = _times("exit_times", exit_times)
    r = discharge_rate(t, start, stop, block=block)
    edges = start + r.block * np.arange(r.blocks + 1)
    return bool(np.any(np.histogram(t, bins=edges)[0] == 0))


# --------------------------------------------------------------------------- rates
class Rate(NamedTuple):
    """A mean discharge rate: ``rate`` [particles/s] and its standard error
    ``error`` from ``blocks`` blocks of ``block`` seconds; ``mass_rate``,
    ``mass_error`` [kg/s] (None without masses); ``exits`` counted."""

    rate: float
    error: float
    mass_rate: float | None
    mass_error: float | None
    blocks: int
    block: float
    exits: int


def _times(name, values) -> np.ndarray:
    try:
        a = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a 1-D array of numbers, got {values!r:.60}") from None
    if a.ndim != 1 or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be a 1-D array of finite numbers")
    return a


def discharge_rate(exit_times, start: float, stop: float, *, block: float | None = None,
                   masses=None) -> Rate:
    """Mean discharge rate over ``[start, stop)`` [s] with a standard error.

    The window is cut into ``floor((stop - start) / block)`` blocks of
    ``block`` seconds (default: 10 blocks; at least 2; a window short of a
    whole block by rounding, up to 1e-9 of it, keeps that block: a
    simulation's clock, summed step by step, ends 12 cycles at
    0.59999999999947 s); the rate is the total
    count over the blocks' total time and the error the standard deviation of
    the block rates over sqrt(blocks). Use whole drive cycles for
    ``block`` in a vibrated hopper, so the phase modulation (fig 8.4) averages out.

    Parameters
    ----------
    exit_times : 1-D array [s]
    start, stop : float, the window [s], ``stop > start``
    block : float, optional, block length [s] in (0, (stop - start) / 2]
    masses : 1-D array [kg], optional, one per exit (for the mass rate)
    """
    t = _times("exit_times", exit_times)
    start = check_real("start", start)
    stop = check_real("stop", stop)
    if not stop > start:
        raise ValueError(f"stop must be > start = {start!r}, got {stop!r}")
    span = stop - start
    if block is None:
        block = span / 10.0
    block = check_real("block", block, low=0.0, high=0.5 * span * (1 + 1e-9), low_open=True)
    m = None
    if masses is not None:
        m = _times("masses", masses)
        if m.shape != t.shape or np.any(m <= 0):
            raise ValueError(f"masses must be {t.size} positive values, one per exit")
    nb = max(2, int(math.floor(span / block * (1 + 1e-9))))
    edges = start + block * np.arange(nb + 1)
    counts = np.histogram(t, bins=edges)[0].astype(float)
    total = nb * block
    rate = counts.sum() / total
    err = float(np.std(counts / block, ddof=1) / math.sqrt(nb))
    mr = me = None
    if m is not None:
        mc = np.histogram(t, bins=edges, weights=m)[0]
        mr = float(mc.sum() / total)
        me = float(np.std(mc / block, ddof=1) / math.sqrt(nb))
    return Rate(float(rate), err, mr, me, nb, float(block), int(counts.sum()))


def rate_ratio(rate: Rate, rate0: Rate) -> tuple[float, float]:
    """``(D/D0, error)``: the ratio of two :class:`Rate` s and its first-order
    error from both standard errors (independent runs)."""
    for name, r in (("rate", rate), ("rate0", rate0)):
        if not isinstance(r, Rate):
            raise TypeError(f"{name} must be a dem.hopper.Rate, got {type(r).__name__}")
    if not rate0.rate > 0:
        raise ValueError(f"rate0 must have a positive rate (D0), got {rate0.rate!r}")
    q = rate.rate / rate0.rate
    # first order: sigma_q^2 = (sigma / D0)^2 + (q sigma_0 / D0)^2 (also for D = 0)
    err = math.hypot(rate.error, q * rate0.error) / rate0.rate
    return float(q), float(err)


def phase_rate(exit_phases, cycles: float, frequency: float, *, bins: int = 20,
               rate0: float | None = None) -> pd.DataFrame:
    """Instantaneous discharge rate against drive phase (fig 8.4): exits per
    phase bin over ``cycles`` cycles, divided by the bin's duration.

    Returns a frame with ``phase_lo``, ``phase_hi``, ``phase`` (bin centre,
    rad), ``count``, ``rate`` [1/s] and ``error`` (Poisson, sqrt(count)), and
    ``ratio``/``ratio_error`` (rate / ``rate0``) when ``rate0`` [1/s] is given.
    """
    ph = _times("exit_phases", exit_phases)
    if np.any(ph < 0) or np.any(ph >= TWO_PI):
        raise ValueError("exit_phases must lie in [0, 2 pi)")
    cycles = check_real("cycles", cycles, low=0.0, low_open=True)
    frequency = check_real("frequency", frequency, low=0.0, low_open=True)
    bins = check_int("bins", bins, 1)
    if bins > 100000:
        raise ValueError(f"bins must be <= 100000, got {bins}")
    edges = np.linspace(0.0, TWO_PI, bins + 1)
    counts = np.histogram(ph, bins=edges)[0].astype(float)
    dur = cycles / frequency / bins
    df = pd.DataFrame({"phase_lo": edges[:-1], "phase_hi": edges[1:],
                       "phase": 0.5 * (edges[:-1] + edges[1:]), "count": counts.astype(int),
                       "rate": counts / dur, "error": np.sqrt(counts) / dur})
    if rate0 is not None:
        rate0 = check_real("rate0", rate0, low=0.0, low_open=True)
        df["ratio"] = df["rate"] / rate0
        df["ratio_error"] = df["error"] / rate0
    return df


# --------------------------------------------------------------------------- the model
def effective_gravity(phase, gamma: float, dphi: float) -> np.ndarray:
    """The model's effective gravity over g at drive phase ``phase`` [rad]
    (8.2)-(8.3): ``1 - Gamma sin(phi)`` while the bed rests, 0 in flight
    (``phi_0 <= phi < phi_1``, the inelastic bed of (7.1)-(7.3)), and the mean
    deceleration ``dV / dphi`` over the impact ``phi_1 <= phi < phi_1 + dphi``.
    ``sqrt`` of it is the model's instantaneous rate over D0 (8.1). Its cycle
    mean is :func:`bounceball.hopper.discharge_ratio` (8.5) less the rest
    term over the impact interval, which (8.5) keeps (short impact,
    ``t_1 + dt ~ t_1``); the two agree as dphi -> 0."""
    from bounceball.hopper import takeoff_landing
    phi = np.asarray(phase, dtype=float)
    if not np.all(np.isfinite(phi)):
        raise ValueError("phase must be finite")
    gamma = check_real("gamma", gamma, low=0.0, high=math.sqrt(math.pi ** 2 + 1))
    dphi = check_real("dphi", dphi, low=0.0, high=TWO_PI, low_open=True, high_open=True)
    p = np.mod(phi, TWO_PI)
    g = np.maximum(1.0 - gamma * np.sin(p), 0.0)
    if gamma <= 1.0:
        return g
    phi0, phi1 = takeoff_landing(gamma)
    if phi1 + dphi > TWO_PI:
        raise ValueError(f"gamma = {gamma:g} with dphi = {dphi:g}: the impact ends after the "
                         "cycle (outside the model, bounceball.hopper.validity_limit)")
    dv = gamma * math.cos(phi1) - gamma * math.cos(phi0) + (phi1 - phi0)
    g = np.where((p >= phi0) & (p < phi1), 0.0, g)
    g = np.where((p >= phi1) & (p < phi1 + dphi), dv / dphi, g)
    return g


def model_phase_rate(phase, gamma: float, dphi: float) -> np.ndarray:
    """The model's instantaneous rate over D0: ``sqrt(g_eff / g)`` (8.1)."""
    return np.sqrt(effective_gravity(phase, gamma, dphi))


def fit_impact_duration(ratio: float, gamma: float = 2.0) -> float:
    """dphi for which (8.5) gives D/D0 = ``ratio`` at ``gamma`` (the thesis
    fits it at Gamma = 2, f = 20 Hz). (8.5) grows with dphi from its
    short-impact limit; a ratio outside the reachable range is refused."""
    from scipy.optimize import brentq
    from bounceball.hopper import discharge_ratio, takeoff_landing
    ratio = check_real("ratio", ratio, low=0.0, low_open=True)
    gamma = check_real("gamma", gamma, low=1.0, high=math.sqrt(math.pi ** 2 + 1), low_open=True)
    phi1 = takeoff_landing(gamma)[1]
    hi = TWO_PI - phi1 - 1e-12
    lo = 1e-12
    f_lo, f_hi = discharge_ratio(gamma, lo) - ratio, discharge_ratio(gamma, hi) - ratio
    if f_lo > 0 or f_hi < 0:
        raise ValueError(f"ratio = {ratio:g} is outside the range of (8.5) at gamma = {gamma:g}: "
                         f"[{f_lo + ratio:.4f}, {f_hi + ratio:.4f}] for dphi in (0, {hi:.3f})")
    return float(brentq(lambda d: discharge_ratio(gamma, d) - ratio, lo, hi, xtol=1e-13))


def model_residuals(gammas, ratios, errors, dphi: float) -> pd.DataFrame:
    """Measured D/D0 against (8.5)-(8.6) with ``dphi``: per Gamma the model,
    the residual and the residual in standard errors (``pull``; NaN outside
    the model's range). ``attrs``: ``chi2`` and ``dof`` over the points in
    range, ``rms`` of the residuals."""
    from bounceball.hopper import discharge_ratio
    g = _times("gammas", gammas)
    r = _times("ratios", ratios)
    e = _times("errors", errors)
    if not (g.shape == r.shape == e.shape) or g.size == 0:
        raise ValueError("gammas, ratios and errors must be non-empty and of equal length")
    if np.any(e <= 0):
        raise ValueError("errors must be positive")
    dphi = check_real("dphi", dphi, low=0.0, high=TWO_PI, low_open=True, high_open=True)
    model = []
    for gm in g:
        try:
            model.append(discharge_ratio(float(gm), dphi))
        except ValueError:
            model.append(math.nan)
    m = np.array(model)
    df = pd.DataFrame({"gamma": g, "ratio": r, "error": e, "model": m, "residual": r - m,
                       "pull": (r - m) / e})
    ok = np.isfinite(m)
    df.attrs["chi2"] = float(np.sum(df["pull"][ok] ** 2))
    df.attrs["dof"] = int(ok.sum()) - 1
    df.attrs["rms"] = float(np.sqrt(np.mean(df["residual"][ok] ** 2))) if ok.any() else math.nan
    return df


# --------------------------------------------------------------------------- Beverloo
class BeverlooFit(NamedTuple):
    """2D Beverloo law ``D0 = C (W_e - k d)^(3/2)``: ``C`` [1/(s m^1.5)],
    ``k``, their standard errors and the rms relative residual."""

    C: float
    k: float
    C_error: float
    k_error: float
    rms_relative: float


def beverloo_fit(exit_widths, rates, diameter: float, *, errors=None) -> BeverlooFit:
    """Fit ``rate = C (W_e - k d)^(3/2)`` (2D Beverloo: D0 ~ rho sqrt(g)
    (W_e - k d)^(3/2)) to rates [1/s or kg/s] at exit widths [m]; at least
    three widths. Weighted by ``errors`` if given."""
    from scipy.optimize import curve_fit
    w = _times("exit_widths", exit_widths)
    q = _times("rates", rates)
    d = check_real("diameter", diameter, low=0.0, low_open=True)
    if w.shape != q.shape or w.size < 3:
        raise ValueError("exit_widths and rates must have equal length >= 3")
    if np.any(w <= 0) or np.any(q <= 0):
        raise ValueError("exit_widths and rates must be positive")
    sig = None
    if errors is not None:
        sig = _times("errors", errors)
        if sig.shape != w.shape or np.any(sig <= 0):
            raise ValueError("errors must be positive, one per rate")
    x = w / d

    def law(x, C, k):
        return C * np.clip(x - k, 1e-9, None) ** 1.5

    # start: linear fit of rate^(2/3) against x
    A = np.vstack([x, np.ones_like(x)]).T
    s, c0 = np.linalg.lstsq(A, q ** (2 / 3), rcond=None)[0]
    k0 = -c0 / s if s > 0 else 1.0
    C0 = s ** 1.5 if s > 0 else q.max() / x.max() ** 1.5
    try:
        popt, pcov = curve_fit(law, x, q, p0=(C0, min(k0, 0.99 * x.min())), sigma=sig,
                               absolute_sigma=sig is not None, maxfev=20000)
    except RuntimeError as exc:
        raise ValueError(f"the Beverloo fit did not converge: {exc}") from None
    perr = np.sqrt(np.diag(pcov)) if np.all(np.isfinite(pcov)) else np.full(2, math.nan)
    C, k = popt
    rel = law(x, C, k) / q - 1.0
    C_si = C / d ** 1.5          # rate = C_si (W - k d)^1.5 with W in metres
    return BeverlooFit(float(C_si), float(k), float(perr[0] / d ** 1.5), float(perr[1]),
                       float(np.sqrt(np.mean(rel ** 2))))


# --------------------------------------------------------------------------- collapse
COLLAPSE_VARIABLES = ("gamma", "velocity")


def _collapse_one(table: pd.DataFrame, variable: str) -> dict:
    """The frequencies' spread of D/D0 at equal ``variable``, per seed."""
    freqs = sorted(set(table["frequency"].astype(float)))
    # the range every frequency's curve of every seed covers (a failed run shortens it)
    curves = table.groupby(["frequency", "seed"])[variable]
    lo, hi = float(curves.min().max()), float(curves.max().min())
    if not hi > lo:
        raise ValueError(f"the frequencies' ranges of {variable} do not overlap "
                         f"(from {lo:g} to {hi:g})")
    x = np.asarray(sorted(set(table[variable].astype(float))))
    grid = x[(x >= lo - 1e-12) & (x <= hi + 1e-12)]
    per_seed, noise = [], []
    for _, mine in table.groupby("seed", sort=True):
        curves, errs = [], []
        for f in freqs:
            c = mine[mine["frequency"] == f].sort_values(variable)
            if len(c) < 2 or c[variable].min() > lo + 1e-12 or c[variable].max() < hi - 1e-12:
                break
            curves.append(np.interp(grid, c[variable], c["ratio"]))
            errs.append(np.interp(grid, c[variable], c["error"]))
        else:
            y = np.vstack(curves)
            per_seed.append(float(np.sqrt(np.mean(np.var(y, axis=0, ddof=1)))))
            noise.append(float(np.sqrt(np.mean(np.vstack(errs) ** 2))))
    if not per_seed:
        raise ValueError("no seed was run at every frequency over the common range")
    s = np.asarray(per_seed)
    return dict(variable=variable, low=lo, high=hi, grid=grid.tolist(), points=int(grid.size),
                spread=float(s.mean()),
                spread_error=float(s.std(ddof=1) / math.sqrt(s.size)) if s.size > 1 else None,
                per_seed=per_seed, noise=float(np.mean(noise)))


def frequency_collapse(table: pd.DataFrame, *, min_gamma: float | None = None) -> dict:
    """How well D/D0 measured at several drive frequencies collapses onto one
    curve against Gamma and against the vibration velocity a w / sqrt(g d)
    (the claim of thesis figs 8.2 and 8.6: D/D0 follows a w / sqrt(g d), and
    does not collapse against Gamma = a w^2 / g).

    For each variable, over the range that every frequency's curve of every
    seed covers, each seed's
    D/D0 of each frequency is interpolated linearly to the variable's values
    there (every measured value in the range); the seed's ``spread`` is the
    rms over those points of the standard deviation across frequencies. The
    seeds' mean and its standard error (``spread_error``) are returned with
    ``noise``, the rms single-run error at those points (the spread that noise
    alone would give, about). A seed is the same poured bed at every
    frequency, so the difference velocity - Gamma of the spreads is paired by
    seed (``velocity_minus_gamma``, its standard error over seeds).

    Parameters
    ----------
    table : pandas.DataFrame
        One row per run: ``frequency``, ``seed``, ``gamma``, ``velocity``,
        ``ratio`` (D/D0) and ``error`` (as
        :meth:`dem.studies.HopperDischargeResult.seeds_table` per frequency,
        with a ``frequency`` column), at least two frequencies.
    min_gamma : float, optional
        Only the runs with Gamma >= ``min_gamma`` (e.g. 1: the bed leaves the
        base; below, D/D0 is close to 1 against either variable).

    Returns
    -------
    dict
        ``gamma`` and ``velocity`` (``low``, ``high``, ``grid``, ``points``,
        ``spread``, ``spread_error``, ``per_seed``, ``noise``),
        ``velocity_minus_gamma``, its ``_error``, and ``verdict``:
        ``"velocity collapses better"`` when the paired difference is below
        -2 standard errors, ``"Gamma collapses better"`` above +2, else
        ``"not resolved"``.
    """
    if not isinstance(table, pd.DataFrame):
        raise TypeError(f"table must be a pandas DataFrame, got {type(table).__name__}")
    need = {"frequency", "seed", "gamma", "velocity", "ratio", "error"}
    if not need <= set(table.columns):
        raise ValueError(f"table must have the columns {sorted(need)}, missing "
                         f"{sorted(need - set(table.columns))}")
    t = table
    if min_gamma is not None:
        min_gamma = check_real("min_gamma", min_gamma, low=0.0)
        t = t[t["gamma"].astype(float) >= min_gamma - 1e-12]
        if t["frequency"].nunique() < 2:
            raise ValueError(f"min_gamma = {min_gamma:g} leaves fewer than two frequencies")
    if t["frequency"].nunique() < 2:
        raise ValueError(f"table must hold at least two frequencies, got "
                         f"{sorted(set(t['frequency']))}")
    out: dict = {v: _collapse_one(t, v) for v in COLLAPSE_VARIABLES}
    out["min_gamma"] = min_gamma
    a, b = out["velocity"]["per_seed"], out["gamma"]["per_seed"]
    d = np.asarray(a) - np.asarray(b) if len(a) == len(b) else np.asarray([])
    if d.size:
        out["velocity_minus_gamma"] = float(d.mean())
        err = float(d.std(ddof=1) / math.sqrt(d.size)) if d.size > 1 else None
        out["velocity_minus_gamma_error"] = err
        if err is None:
            out["verdict"] = "not resolved (one seed)"
        elif d.mean() < -2 * err:
            out["verdict"] = "velocity collapses better"
        elif d.mean() > 2 * err:
            out["verdict"] = "Gamma collapses better"
        else:
            out["verdict"] = "not resolved"
    else:
        out.update(velocity_minus_gamma=None, velocity_minus_gamma_error=None,
                   verdict="not resolved (different seeds)")
    return out
