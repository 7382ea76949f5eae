"""Input validation: every public entry point checks its arguments here first,
so bad input fails with a ``ValueError`` naming the parameter and its allowed
range before any work starts."""
from __future__ import annotations

import math
import numbers

import numpy as np


def check_real(name: str, value, low: float | None = None, high: float | None = None,
               low_open: bool = False, high_open: bool = False) -> float:
    """Return ``float(value)`` or raise ``ValueError`` naming ``name`` and the range."""
    if isinstance(value, bool) or not isinstance(value, (numbers.Real, np.floating, np.integer)):
        raise ValueError(f"{name} must be a real number, got {value!r}")
    v = float(value)
    lo = "(" if low_open else "["
    hi = ")" if high_open else "]"
    rng = f"{lo}{'-inf' if low is None else low}, {'inf' if high is None else high}{hi}"
    if not math.isfinite(v):
        raise ValueError(f"{name} must be finite and in {rng}, got {value!r}")
    if low is not None and (v < low or (low_open and v == low)):
        raise ValueError(f"{name} must be in {rng}, got {v!r}")
    if high is not None and (v > high or (high_open and v == high)):
        raise ValueError(f"{name} must be in {rng}, got {v!r}")
    return v


def check_positive(name: str, value) -> float:
    return check_real(name, value, low=0.0, low_open=True)


def check_gamma(gamma) -> float:
    """Dimensionless acceleration amplitude ``Gamma = a w^2/g`` in [0, inf)."""
    return check_real("gamma", gamma, low=0.0)


def check_restitution(restitution) -> float:
    """Coefficient of restitution ``e`` in [0, 1] (eq. 4.4)."""
    return check_real("restitution", restitution, low=0.0, high=1.0)


def check_int(name: str, value, low: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, (numbers.Integral, np.integer)):
        raise ValueError(f"{name} must be an integer >= {low}, got {value!r}")
    v = int(value)
    if v < low:
        raise ValueError(f"{name} must be an integer >= {low}, got {v}")
    return v


def check_gammas(gammas) -> np.ndarray:
    """A 1-D array of Gamma values, each finite and >= 0."""
    arr = np.atleast_1d(np.asarray(gammas, dtype=float))
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError("gammas must be a non-empty 1-D sequence of numbers >= 0")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0):
        bad = arr[~(np.isfinite(arr) & (arr >= 0))][0]
        raise ValueError(f"gammas must all be finite and in [0, inf), got {bad!r}")
    return arr
