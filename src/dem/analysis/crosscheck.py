"""Measures of the dem-against-LAMMPS cross-check (issue 8): flights from a
floor force sampled every few steps, their statistics per bed, the mean and
standard error over beds, paired differences between codes, and the bed's
coordination number.

Flights follow ``shared/lammps/analyze_flight.py``: the floor force below
``threshold`` of the weight (:func:`dem.measure.detect_flights`), with a flight
not ended by a blip of at most ``max_gap_samples`` samples above it (one disc
touching the floor); flights shorter than ``min_flight`` T are left out.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from bounceball.validation import check_int, check_real

from .measure import alternation, detect_flights

__all__ = ["merged_flights", "flight_statistics", "combine", "paired", "coordination"]


def merged_flights(time, floor_force, weight: float, frequency: float, *,
                   threshold: float = 0.01, max_gap_samples: int = 3,
                   min_flight: float = 0.05, transient: float = 0.0) -> pd.DataFrame:
    """The bed's flights, a short blip above the threshold not ending one.

    Parameters
    ----------
    time, floor_force : array_like
        Sample times [s] and the floor normal force [N].
    weight : float
        The bed's weight M g [N].
    frequency : float
        Drive frequency [Hz]; flight times are in periods T.
    threshold : float
        A flight while the force is below ``threshold * weight``.
    max_gap_samples : int
        A contact of at most this many samples between two flights joins them.
    min_flight : float
        Shorter flights (in T) are dropped, after the joining.
    transient : float
        Flights taking off before this cycle are dropped.

    Returns
    -------
    pandas.DataFrame
        ``takeoff``, ``impact`` [s], ``flight_time`` [T], ``cycle`` of the take-off.
    """
    check_int("max_gap_samples", max_gap_samples, 0)
    check_real("min_flight", min_flight, low=0.0)
    check_real("transient", transient, low=0.0)
    fl = detect_flights(time, floor_force, weight, frequency, threshold=threshold,
                        min_flight=0.0)
    dts = float(np.median(np.diff(np.asarray(time, dtype=float))))
    rows: list[dict] = []
    for r in fl.itertuples():
        if rows and r.takeoff - rows[-1]["impact"] <= max_gap_samples * dts * 1.0001:
            rows[-1]["impact"] = r.impact          # joined across a short blip
        else:
            rows.append({"takeoff": r.takeoff, "impact": r.impact})
    f = pd.DataFrame(rows, columns=["takeoff", "impact"])
    f["flight_time"] = (f["impact"] - f["takeoff"]) * frequency
    f["cycle"] = np.floor(f["takeoff"] * frequency).astype(int)
    f = f[(f["flight_time"] >= min_flight) & (f["cycle"] >= transient)]
    return f.reset_index(drop=True)


def _sem(v: np.ndarray) -> float:
    return float(np.std(v, ddof=1) / math.sqrt(v.size)) if v.size > 1 else float("nan")


def flight_statistics(flights: pd.DataFrame, period: int) -> dict:
    """One bed's flights: their number and mean; for a period-1 bed the standard
    error and the means of the first and second half of the run (``halves``, a
    drift check); for a bed of period >= 2 (the long and short flights of period
    doubling, ch. 3.3) the flights split at the mean of their quartiles into
    ``long`` and ``short`` with standard errors, their ``alternation``
    (:func:`dem.measure.alternation`) and the long flights' ``long_halves``."""
    check_int("period", period, 1)
    x = flights["flight_time"].to_numpy()
    out: dict = {"n_flights": int(x.size), "mean": float(x.mean()) if x.size else float("nan")}
    half = flights["cycle"].median() if x.size else 0
    first, second = flights["cycle"] <= half, flights["cycle"] > half
    if period >= 2 and x.size >= 4:
        split = 0.5 * (np.percentile(x, 25) + np.percentile(x, 75))
        lng, sht = x[x > split], x[x <= split]
        out.update(long=float(lng.mean()), short=float(sht.mean()), long_sem=_sem(lng),
                   short_sem=_sem(sht), alternation=alternation(x))
        is_long = flights["flight_time"] > split
        out["long_halves"] = [float(flights[first & is_long]["flight_time"].mean()),
                              float(flights[second & is_long]["flight_time"].mean())]
    else:
        out["sem"] = _sem(x)
        out["halves"] = [float(flights[first]["flight_time"].mean()),
                         float(flights[second]["flight_time"].mean())]
    return out


def combine(values) -> dict:
    """Mean, standard error over beds and count of the finite ``values`` (NaN
    mean and error when none is finite), with the values per bed."""
    v = np.array([x for x in values if x is not None and np.isfinite(x)], dtype=float)
    if v.size == 0:
        return {"mean": float("nan"), "sem": float("nan"), "n": 0}
    return {"mean": float(v.mean()), "sem": _sem(v), "n": int(v.size),
            "per_seed": list(map(float, v))}


def paired(a, b) -> dict:
    """Differences ``a - b`` of two codes on the same beds, and relative to ``b``,
    each :func:`combine`-d over the beds."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    if a.shape != b.shape:
        raise ValueError(f"a and b must pair bed by bed, got {a.shape} and {b.shape}")
    d = a - b
    return {"paired": combine(d), "relative": combine(d / b)}


def coordination(positions, diameters, tol: float = 1.02) -> float:
    """Mean number of neighbours with centres closer than ``tol (r_i + r_j)``:
    the bed's compaction (about 1.5 for the settled grid, 3.1 crystallised)."""
    from scipy.spatial import cKDTree
    tol = check_real("tol", tol, low=1.0, high=2.0)
    x = np.asarray(positions, dtype=float)
    r = 0.5 * np.asarray(diameters, dtype=float)
    if x.ndim != 2 or x.shape[1] != 2 or r.shape != (x.shape[0],) or x.shape[0] == 0:
        raise ValueError(f"positions must be (N, 2) with N >= 1 and diameters (N,), got "
                         f"{x.shape} and {r.shape}")
    if not (np.isfinite(x).all() and np.isfinite(r).all() and (r > 0).all()):
        raise ValueError("positions must be finite and diameters finite and > 0")
    pairs = cKDTree(x).query_pairs(2 * tol * r.max(), output_type="ndarray")
    d = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
    return float(2 * np.sum(d < tol * (r[pairs[:, 0]] + r[pairs[:, 1]])) / x.shape[0])
