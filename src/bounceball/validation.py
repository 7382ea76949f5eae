"""Input validation for both packages: every public entry point of
:mod:`bounceball` and :mod:`dem` checks its arguments here first, so bad input
fails with a ``ValueError`` (or ``TypeError``) naming the parameter and its
allowed range before any work starts.

Generic checkers (:func:`check_real`, :func:`check_int`, :func:`check_bool`,
:func:`check_count`, :func:`check_restitution`), plot arguments
(:func:`check_ax`, :func:`check_color`, :func:`check_text`, :func:`check_frame`,
:func:`check_marks`) and the map's limits of double precision below. This is
public API: :mod:`dem` imports it, and tests/test_public_api.py refuses imports
of another package's private names.

Limits of double precision
--------------------------
``GAMMA_MAX`` and ``VELOCITY_MAX`` bound the drive and the take-off velocity
at 1e6. Derivation: at ``Gamma`` (or a take-off velocity ``V``) of that size a
flight lasts ``tau ~ 2 V ~ 2 Gamma`` rad and rises to ``~ V**2/2``. The
landing is the root of a gap made of terms of size ``Gamma tau ~ 2 Gamma**2``
(:func:`bounceball.flight.gap_far`), so its rounding error is about
``2 eps Gamma**2``; divided by the impact velocity ``~ Gamma`` it moves the
landing phase by ``~ 2 eps Gamma`` rad, and the phase ``tau`` itself is stored
to half its spacing, ``~ eps Gamma`` (``eps = 2.2e-16``). At ``Gamma = 1e6``
the landing phase is therefore resolved to about 4e-10 rad (6e-11 T; measured
against 50-digit roots: within 2 spacings of ``tau``, at most 1e-9 rad for
take-off velocities up to ``3 Gamma``), well inside the loosest solver
tolerance accepted (``TOL_MAX = 1e-6``); the error
grows linearly beyond, reaching 1e-6 rad near 2e9 and a whole radian near
4e15, and the cycle count ``~ Gamma/pi`` per flight overflows 64-bit integers
near 1e19 (the audit's negative ``landing_cycle``). Above the bound the motion
is refused rather than computed wrongly.
"""
from __future__ import annotations

import math
import numbers

import numpy as np
import pandas as pd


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


GAMMA_MAX = 1e6
"""Largest ``Gamma`` accepted (see the module docstring for the derivation)."""
VELOCITY_MAX = 1e6
"""Largest ``|velocity0|`` accepted (same derivation: flights of ``~ 2 V`` rad)."""
TOL_MAX = 1e-6
"""Loosest landing / chattering tolerance accepted (phase, rad): the solver
stops once its guaranteed-safe step is below ``tol``, which bounds the error
only when ``tol`` is small against a flight."""
MAX_FLIGHTS = 10_000_000
"""Most flights one call computes for one Gamma (about 10-30 s; split longer runs)."""
MAX_RECORDS = 20_000_000
"""Most recorded values one call holds in memory (two float arrays, 320 MB)."""
M_MAX = 100_000
"""Largest period index ``m``: the fixed point's velocity ``m pi`` stays below
``VELOCITY_MAX``."""
M_MAX_NUMERIC = 1000
"""Largest ``m`` for the numerical (Newton on the event loop) fixed-point tools."""


def check_positive(name: str, value) -> float:
    return check_real(name, value, low=0.0, low_open=True)


def check_gamma(gamma, name: str = "gamma") -> float:
    """Dimensionless acceleration amplitude ``Gamma = a w^2/g`` in [0, GAMMA_MAX]."""
    v = check_real(name, gamma, low=0.0)
    if v > GAMMA_MAX:
        raise ValueError(
            f"{name} must be in [0, {GAMMA_MAX:g}], got {v!r}: beyond that double precision "
            f"cannot resolve the landing phases (error ~ 2.2e-16 * {name} rad; see "
            f"bounceball.validation)")
    return v


def check_velocity(name: str, value) -> float:
    """A dimensionless velocity with ``|V| <= VELOCITY_MAX``."""
    v = check_real(name, value)
    if abs(v) > VELOCITY_MAX:
        raise ValueError(
            f"{name} must be in [-{VELOCITY_MAX:g}, {VELOCITY_MAX:g}], got {v!r}: beyond that "
            f"double precision cannot resolve the landing phases (see bounceball.validation)")
    return v


def check_tol(name: str, value) -> float:
    """A solver tolerance in (0, TOL_MAX]."""
    return check_real(name, value, low=0.0, high=TOL_MAX, low_open=True)


def check_bool(name: str, value) -> bool:
    """``True``/``False`` (or a numpy bool); anything else is refused."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise TypeError(f"{name} must be True or False, got {value!r}")


def check_count(name: str, value, low: int = 0, high: int = MAX_FLIGHTS) -> int:
    """An integer count in [low, high]."""
    v = check_int(name, value, low)
    if v > high:
        raise ValueError(f"{name} must be an integer in [{low}, {high}], got {v}")
    return v


def check_m(value, high: int = M_MAX) -> int:
    """Period index ``m`` (drive cycles of a fixed point), an integer in [1, high]."""
    return check_count("m", value, 1, high)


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


def check_gammas(gammas, name: str = "gammas") -> np.ndarray:
    """A non-empty 1-D array of Gamma values, each a finite number in [0, GAMMA_MAX]
    (a single number is taken as a one-element sequence; strings and booleans
    are refused, numpy scalars and integer arrays accepted)."""
    if isinstance(gammas, (str, bytes, bool, np.bool_)):
        raise ValueError(f"{name} must be a non-empty 1-D sequence of numbers >= 0, "
                         f"got {gammas!r}")
    try:
        raw = np.asarray(gammas)
    except (ValueError, TypeError) as exc:  # ragged nesting
        raise ValueError(f"{name} must be a non-empty 1-D sequence of numbers >= 0, "
                         f"got {gammas!r}") from exc
    if raw.dtype.kind not in "iuf" or raw.size == 0 or raw.ndim > 1:
        raise ValueError(f"{name} must be a non-empty 1-D sequence of numbers >= 0, "
                         f"got {gammas!r}")
    arr = np.atleast_1d(raw.astype(float))
    if not np.all(np.isfinite(arr)) or np.any(arr < 0) or np.any(arr > GAMMA_MAX):
        bad = arr[~(np.isfinite(arr) & (arr >= 0) & (arr <= GAMMA_MAX))][0]
        raise ValueError(f"{name} must all be finite and in [0, {GAMMA_MAX:g}], got {bad!r}")
    return arr


def check_ax(ax, optional: bool = True):
    """``ax`` as a matplotlib Axes (``None``: a new figure, when ``optional``)."""
    from matplotlib.axes import Axes
    if ax is None and optional:
        return None
    if not isinstance(ax, Axes):
        alt = " (or None for a new figure)" if optional else ""
        raise TypeError(f"ax must be a matplotlib Axes{alt}, got {type(ax).__name__}")
    return ax


def check_color(name: str, color):
    import matplotlib.colors as mcolors
    if not mcolors.is_color_like(color):
        raise ValueError(f"{name} must be a matplotlib colour ('k', 'C3', '0.5', an RGB "
                         f"tuple in [0, 1] ...), got {color!r}")
    return color


def check_text(name: str, text, optional: bool = False):
    if text is None and optional:
        return None
    if not isinstance(text, str):
        raise TypeError(f"{name} must be a string{' or None' if optional else ''}, "
                        f"got {text!r}")
    return text


def check_frame(name: str, table, columns, source: str) -> pd.DataFrame:
    """A non-empty DataFrame with numeric ``columns``."""
    if not isinstance(table, pd.DataFrame) or not set(columns) <= set(table.columns):
        raise TypeError(f"{name} must be a DataFrame with columns {', '.join(columns)} "
                        f"(from {source})")
    if table.empty:
        raise ValueError(f"{name} is empty: nothing to draw")
    for c in columns:
        if table[c].dtype.kind not in "biuf":
            raise ValueError(f"{name}: column {c} must hold numbers, got dtype {table[c].dtype}")
    return table


def check_marks(name: str, marks) -> dict:
    """``{name: gamma}`` or ``{name: (gamma, description)}`` with finite Gamma values."""
    if not isinstance(marks, dict):
        raise TypeError(f"{name} must be a dict {{name: gamma}} or {{name: (gamma, description)}}, "
                        f"got {type(marks).__name__}")
    out = {}
    for k, v in marks.items():
        g, desc = (v if isinstance(v, tuple) and len(v) == 2 else (v, ""))
        if isinstance(v, tuple) and len(v) != 2:
            raise ValueError(f"{name}[{k!r}] must be gamma or (gamma, description), got {v!r}")
        check_real(f"{name}[{k!r}]", g)
        check_text(f"{name}[{k!r}] description", desc)
        out[str(k)] = (float(g), desc)
    return out
