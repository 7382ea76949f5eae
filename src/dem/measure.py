"""Measurements on DEM time series (thesis ch. 3.2, 4.3): flight times from
the floor normal force, period detection, bed expansion (4.14) and granular
temperature per cycle (4.15).

All inputs are the probe tables of :class:`dem.RunResult` (SI units).

Flight detection
----------------
The bed is in flight while the floor normal force is below ``threshold``
times the bed's weight (default 2 %). The crossings of that level are found
between samples and the force is then extrapolated linearly (slope of the
bracketing samples, not past the nearest zero-force sample) to zero: a resting bed
unloads smoothly before it leaves, so the level crossing alone would date the
take-off early by ``threshold / (2 pi sqrt(Gamma^2 - 1))`` T. The threshold
must sit above the noise of the force (zero in flight) and below the weight;
with the extrapolation the flight times agree with the exact inelastic-ball
flights to about two samples for thresholds from 0.5 % to 20 % (tests on
synthetic signals).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from bounceball._checks import check_int, check_real

__all__ = ["detect_flights", "classify_period", "alternation", "expansion", "temperature_cycles"]


def _series(name: str, values, min_size: int = 0) -> np.ndarray:
    """A 1-D float array of finite values, or ``ValueError`` naming ``name``."""
    if isinstance(values, (str, bytes)):
        raise ValueError(f"{name} must be a 1-D array of numbers, got a string")
    try:
        x = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a 1-D array of numbers: {exc}") from None
    if x.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {x.shape}")
    if x.size < min_size:
        raise ValueError(f"{name} needs at least {min_size} values, got {x.size}")
    bad = ~np.isfinite(x)
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"{name} must be finite: value {x[i]!r} at index {i}")
    return x


def _probes(probes, columns) -> pd.DataFrame:
    if not isinstance(probes, pd.DataFrame):
        raise TypeError(f"probes must be a pandas DataFrame (RunResult.probes), got "
                        f"{type(probes).__name__}")
    missing = [c for c in columns if c not in probes]
    if missing:
        raise ValueError(f"probes lacks the columns {missing} (has {list(probes.columns)})")
    if probes.empty:
        raise ValueError("probes must not be empty")
    for c in columns:
        _series(f"probes[{c!r}]", probes[c])
    return probes


def detect_flights(time, floor_force, weight: float, frequency: float,
                   threshold: float = 0.02, min_flight: float = 0.05) -> pd.DataFrame:
    """Flights of the bed from the floor normal force.

    Parameters
    ----------
    time, floor_force : array_like
        Sample times [s] and the floor normal force [N] (positive: pressing).
    weight : float
        The bed's weight ``M g`` [N].
    frequency : float
        Drive frequency [Hz] (flight times are reported in periods T).
    threshold : float
        Flight while the force is below ``threshold * weight``.
    min_flight : float
        Gaps in the force shorter than this (in T) are not flights: during an
        impact the force of a deep bed flickers as waves cross it.

    Returns
    -------
    pandas.DataFrame
        One row per complete flight: ``takeoff`` and ``impact`` times [s],
        ``takeoff_phase`` (rad, in [0, 2 pi)), ``cycle`` of the take-off and
        ``flight_time`` in T.
    """
    t = _series("time", time, 3)
    f = _series("floor_force", floor_force, 3)
    if t.shape != f.shape:
        raise ValueError(f"time and floor_force must have equal lengths, got {t.size} and {f.size}")
    if np.any(np.diff(t) <= 0):
        raise ValueError("time must be strictly increasing")
    check_real("weight", weight, low=0.0, low_open=True)
    check_real("frequency", frequency, low=0.0, low_open=True)
    check_real("threshold", threshold, low=0.0, high=1.0, low_open=True, high_open=True)
    check_real("min_flight", min_flight, low=0.0)
    level = threshold * weight
    below = f < level
    edges = np.diff(below.astype(np.int8))
    downs = np.where(edges == 1)[0]     # force falls through the level between k and k+1
    ups = np.where(edges == -1)[0]

    def cross(k, falling):
        dt = t[k + 1] - t[k]
        f0, f1 = f[k] - level, f[k + 1] - level
        tc = t[k] + dt * f0 / (f0 - f1)
        slope = (f[k + 1] - f[k]) / dt
        # extrapolate from the level to zero force, but not past the nearest
        # sample (after a take-off, before an impact) where the force is zero
        shift = level / abs(slope) if slope != 0.0 else 0.0
        if falling:
            m = k + 1
            while m < f.size - 1 and f[m] > 0.0:
                m += 1
            return min(tc + shift, max(t[m], tc))
        m = k
        while m > 0 and f[m] > 0.0:
            m -= 1
        return max(tc - shift, min(t[m], tc))
    rows = []
    j = 0
    for k in downs:
        while j < ups.size and ups[j] <= k:
            j += 1
        if j == ups.size:
            break
        t0, t1 = cross(k, True), cross(ups[j], False)
        t1 = max(t1, t0)
        if (t1 - t0) * frequency < min_flight:
            continue
        w = 2 * math.pi * frequency
        rows.append({"takeoff": t0, "impact": t1, "takeoff_phase": (w * t0) % (2 * math.pi),
                     "cycle": int(math.floor(t0 * frequency)), "flight_time": (t1 - t0) * frequency})
    return pd.DataFrame(rows, columns=["takeoff", "impact", "takeoff_phase", "cycle", "flight_time"])


def classify_period(flight_times, tol: float = 0.03, max_period: int = 8) -> dict:
    """Period of a sequence of flight times (in T).

    The sequence has period p (in flights) if, grouping the flights by their
    index mod p, every group's standard deviation is at most ``tol`` (in T):
    robust to the cycle-to-cycle scatter of a DEM bed. The smallest such p
    wins. Returns ``{"kind": "period-p" | "chaotic", "period_flights": p or
    None, "cycles_per_period": ..., "flight_times": sorted group means (merged
    within ``tol``), "spread": the largest group standard deviation}``;
    ``cycles_per_period`` is the summed mean flight time rounded up to whole
    cycles.
    """
    x = _series("flight_times", flight_times, 3)
    if np.any(x < 0):
        raise ValueError("flight_times must be >= 0")
    check_int("max_period", max_period, 1)
    check_real("tol", tol, low=0.0, low_open=True)
    for p in range(1, min(max_period, x.size // 3) + 1):
        groups = [x[i::p] for i in range(p)]
        spread = max(float(g.std()) for g in groups)
        if spread <= tol:
            means = np.array([g.mean() for g in groups])
            distinct = np.sort(means)
            keep = np.concatenate(([True], np.diff(distinct) > tol))
            return {"kind": f"period-{p}", "period_flights": p,
                    "cycles_per_period": int(math.ceil(means.sum() - 1e-9)),
                    "flight_times": distinct[keep], "spread": spread}
    return {"kind": "chaotic", "period_flights": None, "cycles_per_period": None,
            "flight_times": np.sort(x), "spread": float(x.std())}


def alternation(flight_times) -> float:
    """Period-doubling indicator: ``|mean(odd flights) - mean(even flights)|`` in T.

    Near zero for a motion that repeats every flight; about the difference
    between the long and the short flight after a period doubling. Less
    sensitive to cycle-to-cycle scatter than :func:`classify_period`, so it
    locates Gamma'_1 in noisy beds.
    """
    x = _series("flight_times", flight_times, 4)
    if np.any(x < 0):
        raise ValueError("flight_times must be >= 0")
    n = x.size - x.size % 2
    return float(abs(x[0:n:2].mean() - x[1:n:2].mean()))


def expansion(probes: pd.DataFrame, h_cm0: float, gamma: float, frequency: float,
              g: float = 9.81, start_cycle: float = 0.0) -> dict:
    """Mean dimensionless expansion ``(h_cm - h_cm,0) w^2 / g`` (thesis fig 4.8)
    over the samples after ``start_cycle``, with its spread over cycles.

    ``h_cm0`` is the centre-of-mass height of the bed at rest (4.14).
    """
    check_real("h_cm0", h_cm0, low=0.0)
    gamma = check_real("gamma", gamma, low=0.0)
    frequency = check_real("frequency", frequency, low=0.0, low_open=True)
    g = check_real("g", g, low=0.0, low_open=True)
    start_cycle = check_real("start_cycle", start_cycle)
    _probes(probes, ["cycle", "com_height"])
    p = probes[probes["cycle"] > start_cycle]
    if p.empty:
        raise ValueError("no samples after start_cycle")
    w = 2 * math.pi * frequency
    x = (p["com_height"] - h_cm0) * w * w / g
    per_cycle = x.groupby(np.floor(p["cycle"] - 1e-9)).mean()
    return {"expansion": float(x.mean()),
            "cycle_std": float(per_cycle.std(ddof=1)) if per_cycle.size > 1 else 0.0,
            "n_cycles": int(per_cycle.size), "gamma": gamma}


def temperature_cycles(probes: pd.DataFrame, dissipated_fraction: float = 0.05) -> pd.DataFrame:
    """Granular temperature (4.15) per cycle: its peak, its value at the end
    of the cycle, and whether it was dissipated before the next cycle (end
    value below ``dissipated_fraction`` of the peak; thesis fig 4.9)."""
    check_real("dissipated_fraction", dissipated_fraction, low=0.0, high=1.0)
    _probes(probes, ["cycle", "temperature"])
    c = np.floor(probes["cycle"] - 1e-9).astype(int)
    rows = []
    for cyc, grp in probes.groupby(c):
        peak = float(grp["temperature"].max())
        end = float(grp["temperature"].iloc[-1])
        rows.append({"cycle": int(cyc), "peak": peak, "end": end,
                     "dissipated": bool(end <= dissipated_fraction * peak)})
    return pd.DataFrame(rows)
