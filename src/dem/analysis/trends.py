"""Trends over a sweep with their uncertainties, and verdicts against an
expected sign (thesis ch. 5.2, figs 5.8-5.13; used by
:class:`dem.studies.Convection`).

* :func:`slope`: the least-squares slope of a measure against a swept value,
  weighted by the measure's errors, with its standard error;
* :func:`seed_mean`: a measure averaged over seeds per group, with the larger
  of the block error of the mean and the seed spread;
* :func:`verdict`: ``agrees`` / ``disagrees`` / ``not resolved`` for an
  expected sign or an expected zero.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

__all__ = ["slope", "verdict", "seed_mean", "EXPECTATIONS"]

EXPECTATIONS = ("<0", ">0", "~0")


def slope(x, y, err=None) -> tuple[float, float]:
    """Least-squares slope of y on x and its standard error.

    Weighted by 1/err^2 where all errors are finite and > 0; the error then
    also covers the scatter about the line, whichever is larger (the reduced
    chi^2 scales the covariance when above 1). Unweighted, the error is the
    ordinary least-squares standard error. Non-finite pairs are left out;
    fewer than two distinct x give ``(nan, nan)``.
    """
    x, y = np.asarray(x, float), np.asarray(y, float)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"x and y must be 1-D of one length, got shapes {x.shape} and {y.shape}")
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if x.size < 2 or np.ptp(x) == 0:
        return math.nan, math.nan
    e = None if err is None else np.asarray(err, float)[ok]
    w = (1.0 / e ** 2) if e is not None and np.all(np.isfinite(e)) and np.all(e > 0) \
        else np.ones_like(x)
    X = np.column_stack([np.ones_like(x), x])
    A = X.T @ (w[:, None] * X)
    beta = np.linalg.solve(A, X.T @ (w * y))
    cov = np.linalg.inv(A)
    res = y - X @ beta
    dof = x.size - 2
    weighted = e is not None and not np.all(w == 1.0)
    if dof > 0:
        s2 = float(np.sum(w * res ** 2) / dof)      # reduced chi^2 (weighted) or variance
        cov = cov * (max(s2, 1.0) if weighted else s2)
    return float(beta[1]), float(math.sqrt(max(cov[1, 1], 0.0)))


def verdict(value, err, expect: str, tol: float = 0.0, *, zero_sigma: float = 3.0) -> str:
    """``agrees``/``disagrees``/``not resolved`` for an expected sign
    (``"<0"``, ``">0"``: beyond 2 errors) or ``"~0"`` (within ``zero_sigma``
    errors, default 3, or within ``tol``: a size below which the effect
    counts as absent, e.g. a wall drift of 0.001 d per cycle where convection
    gives 0.01-0.1; the flat trends of ch. 5.2 use ``zero_sigma=2``). A value
    or error that is not finite is ``not resolved``."""
    if expect not in EXPECTATIONS:
        raise ValueError(f"expect must be one of {list(EXPECTATIONS)}, got {expect!r}")
    zero_sigma = float(zero_sigma)
    if not (math.isfinite(zero_sigma) and zero_sigma > 0):
        raise ValueError(f"zero_sigma must be a finite number > 0, got {zero_sigma!r}")
    if not (np.isfinite(value) and np.isfinite(err)):
        return "not resolved"
    if expect == "~0":
        return "agrees" if abs(value) <= max(zero_sigma * err, tol) else "disagrees"
    s = 1.0 if expect == ">0" else -1.0
    if s * value > 2 * err:
        return "agrees"
    if s * value < -2 * err:
        return "disagrees"
    return "not resolved"


def seed_mean(rows: pd.DataFrame, col: str, err_col: str, by) -> pd.DataFrame:
    """Mean over seeds of ``col`` per group of ``by`` (a column or a list of
    columns), with the error max(block error of the mean, seed std/sqrt(n)),
    the seeds and the recorded cycles (``n_cycles``) of each group."""
    if not isinstance(rows, pd.DataFrame):
        raise TypeError(f"rows must be a DataFrame, got {type(rows).__name__}")
    need = {col, err_col, "seed", "n_cycles"} | set(by if isinstance(by, list) else [by])
    missing = sorted(need - set(rows.columns))
    if missing:
        raise ValueError(f"rows must have the columns {sorted(need)}; missing {missing}")
    out = []
    for key, g in rows.groupby(by, sort=True):
        n = len(g)
        m = float(g[col].mean())
        e_block = float(np.sqrt(np.sum(g[err_col] ** 2)) / n)
        e_seed = float(g[col].std(ddof=1) / math.sqrt(n)) if n > 1 else 0.0
        out.append({**dict(zip(by if isinstance(by, list) else [by],
                               key if isinstance(key, tuple) else (key,), strict=True)),
                    col: m, err_col: max(e_block, e_seed), "seeds": sorted(g.seed.tolist()),
                    "n_cycles": int(g.n_cycles.iloc[0])})
    return pd.DataFrame(out)
