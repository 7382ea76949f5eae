"""The flow at and around the kinks of a deep bed (thesis ch. 7.3, figs 7.5-7.7,
Table 7.1), and which convection wins at a side wall.

A kink (found by :func:`dem.waves.kinks`) lies between two sections of the bed
that leave and land on the base a cycle apart. Around it:

* :func:`kink_flow` (fig 7.6): the column-mean vertical long-term velocity
  within 5 d of each kink against the bed's mean (the thesis: the particles go
  down at a kink, between two counter-rotating cells) and the mean horizontal
  long-term velocity 5-20 d either side of it (towards the kink on both sides
  for a counter-rotating pair whose downflow is at the kink);
* :func:`swap_correlation` (fig 7.7): the correlation along x of the vertical
  velocity profiles at phase 0 in even and odd cycles (negative: the solid and
  the avalanching regions swap from one cycle to the next);
* :func:`wall_flows` and :func:`wall_summary` (ch. 7.3): Delta y_w (3.3) of each
  side wall alone and which flow wins there: near a kink the kink's cell pushes
  the particles up the wall, far from one side-wall convection takes them down;
* :func:`two_ball_check` (ch. 7.2): the inelastic two-ball model's
  :func:`bounceball.kink_possible` against the kinks the detector finds;
* :func:`h0_over_l` and :data:`THESIS_KINK_SPACING`: the kinks' spacing l
  against the experiments' h0/l = 0.27 (Gamma - 4) and Douady's 0.16 (Gamma - 4.2);
* :func:`kink_gaps`, :func:`vanish_events` and :func:`spacing_fit` (fig 7.2, the
  experiments' protocol, :class:`dem.studies.KinkSpacing`): the gaps between
  the kinks, the steps of a descending Gamma ramp at which kinks vanish with
  the spacing they had just before, and the straight line h0/l = slope Gamma +
  intercept through those transitions;
* :func:`kink_columns` and :func:`kinks_per_run`: a run's kinks as the columns
  of a study's table (:class:`dem.studies.PhaseMap`, :class:`dem.studies.StandingWaves`)
  and back as one record per run (Table 7.1's kinks, fig 3.8's kink region).
"""
from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pandas as pd
import xarray as xr

from bounceball.validation import check_gammas, check_real

from .fields import WallConvection, wall_convection

__all__ = ["column_profile", "kink_flow", "swap_correlation", "wall_flows", "wall_summary",
           "two_ball_check", "h0_over_l", "kink_gaps", "vanish_events", "spacing_fit",
           "kink_columns", "kinks_per_run", "KINK_COLUMNS",
           "THESIS_KINK_SPACING", "NEAR_KINK_D"]

#: The thesis's laws for the spacing l of kinks (ch. 7.3): h0/l = slope (Gamma - onset).
THESIS_KINK_SPACING = {"experiments": {"slope": 0.27, "onset": 4.0},
                       "douady": {"slope": 0.16, "onset": 4.2}}
#: a wall is "near" a kink within this many diameters: half the kinks' spacing
#: of 100 d in the 200 d bed, the width of the cell on either side of a kink
NEAR_KINK_D = 50.0


def h0_over_l(gamma, law: str = "experiments"):
    """h0/l of :data:`THESIS_KINK_SPACING`'s ``law`` ("experiments": 0.27 (Gamma - 4),
    "douady": 0.16 (Gamma - 4.2)) at ``gamma``."""
    if law not in THESIS_KINK_SPACING:
        raise ValueError(f"law must be one of {sorted(THESIS_KINK_SPACING)}, got {law!r}")
    c = THESIS_KINK_SPACING[law]
    return c["slope"] * (np.asarray(gamma, dtype=float) - c["onset"]) if np.ndim(gamma) \
        else c["slope"] * (check_real("gamma", gamma) - c["onset"])


def _dataset(name: str, ds, needs: tuple) -> xr.Dataset:
    if not isinstance(ds, xr.Dataset):
        raise TypeError(f"{name} must be an xarray Dataset, got {type(ds).__name__}")
    missing = [v for v in needs if v not in ds.variables]
    if missing:
        raise ValueError(f"{name} lacks {missing} (has {sorted(map(str, ds.variables))})")
    return ds


def column_profile(ds: xr.Dataset, var: str, weight: str) -> np.ndarray:
    """Mean of ``var`` over y in each column of a (y, x) field, weighted by
    ``weight`` (e.g. ``mass``); NaN cells count as empty. A column without
    weight is NaN."""
    _dataset("ds", ds, (var, weight))
    v = np.nan_to_num(ds[var].values)
    w = np.nan_to_num(ds[weight].values)
    with np.errstate(invalid="ignore", divide="ignore"):
        return (v * w).sum(axis=0) / w.sum(axis=0)


def _periodic_dx(x: np.ndarray, x0: float, width: float) -> np.ndarray:
    return (x - x0 + 0.5 * width) % width - 0.5 * width


def _check_geometry(positions, d, width) -> tuple[np.ndarray, float, float]:
    d = check_real("d", d, low=0.0, low_open=True)
    width = check_real("width", width, low=0.0, low_open=True)
    try:
        pos = np.asarray(positions, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ValueError(f"positions must be kink positions x [m], got {positions!r}") from None
    if not np.all(np.isfinite(pos)):
        raise ValueError("positions must be finite")
    return pos, d, width


def kink_flow(ltv: xr.Dataset, positions, d: float, width: float) -> list[dict]:
    """The long-term flow at each kink (fig 7.6).

    Parameters
    ----------
    ltv : xarray.Dataset
        A long-term velocity field (:class:`dem.fields.LongTermVelocity`: ``u``,
        ``v``, ``mass`` on (y, x), coordinate ``x`` [m]).
    positions : array of the kinks' x [m] (:attr:`dem.waves.Kinks.positions`)
    d, width : the mean diameter and the container width [m]

    Returns
    -------
    list of dict, one per kink: ``x_over_d``, ``v_at_kink_d_per_cycle`` (the
    column-mean vertical velocity within 5 d of the kink), ``v_mean_d_per_cycle``
    (the bed's), ``u_left_d_per_cycle`` and ``u_right_d_per_cycle`` (the mean
    horizontal velocity 5-20 d left and right of it; periodic in x).
    """
    _dataset("ltv", ltv, ("u", "v", "mass", "x"))
    pos, d, width = _check_geometry(positions, d, width)
    x = ltv.x.values
    v = column_profile(ltv, "v", "mass")
    u = column_profile(ltv, "u", "mass")
    out = []
    for x0 in pos:
        dx = _periodic_dx(x, x0, width)
        at = np.abs(dx) <= 5 * d
        left = (dx < -5 * d) & (dx > -20 * d)
        right = (dx > 5 * d) & (dx < 20 * d)
        with warnings.catch_warnings():          # an empty side is NaN, not a warning
            warnings.simplefilter("ignore", RuntimeWarning)
            out.append({"x_over_d": float(x0 / d),
                        "v_at_kink_d_per_cycle": float(np.nanmean(v[at]) / d),
                        "v_mean_d_per_cycle": float(np.nanmean(v) / d),
                        "u_left_d_per_cycle": float(np.nanmean(u[left]) / d),
                        "u_right_d_per_cycle": float(np.nanmean(u[right]) / d)})
    return out


def swap_correlation(pv: xr.Dataset) -> float:
    """Correlation along x of the column-mean vertical velocity at the first
    phase in even against odd cycles (fig 7.7; -1: the two states are mirror
    images). ``pv``: :class:`dem.fields.PhaseVelocity` with ``period=2`` (``vy``,
    ``mass`` on (cycle_mod, phase, y, x)). NaN with fewer than 3 columns seen in both."""
    _dataset("pv", pv, ("vy", "mass"))
    if pv.sizes.get("cycle_mod", 0) != 2 or "phase" not in pv.dims:
        raise ValueError("pv must be a phase velocity of period 2 (dims cycle_mod = 2 and phase)")
    a, b = (column_profile(pv.isel(cycle_mod=m, phase=0), "vy", "mass") for m in range(2))
    ok = np.isfinite(a) & np.isfinite(b)
    if ok.sum() < 3:
        return float("nan")
    return float(np.corrcoef(a[ok], b[ok])[0, 1])


def wall_flows(ltv: xr.Dataset, blocks: xr.Dataset | None, positions, d: float,
               width: float) -> list[dict]:
    """Which flow wins at each side wall (ch. 7.3).

    Per wall (``left`` at x = 0, ``right`` at x = ``width``): Delta y_w (3.3) of
    that wall alone [d/cycle] with its block error (:func:`dem.fields.wall_convection`
    with ``side=``), the distance to the nearest kink [d] (None without kinks)
    and ``flow``: "down" (side-wall convection wins:
    :meth:`dem.fields.WallConvection.significant`), "up" (the kink's cell wins;
    the same test mirrored) or "still"."""
    _dataset("ltv", ltv, ("v", "mass", "occupied"))
    pos, d, width = _check_geometry(positions, d, width)
    out = []
    for side, x_wall in (("left", 0.0), ("right", width)):
        wc = wall_convection(ltv, blocks=blocks, side=side)
        up = WallConvection(-wc.dy_w, wc.error, wc.n_cells, wc.floor)  # mirrored
        out.append({"side": side, "dy_w_d_per_cycle": wc.dy_w / d,
                    "error_d_per_cycle": None if wc.error is None else wc.error / d,
                    "nearest_kink_d": (float(np.min(np.abs(pos - x_wall)) / d)
                                       if len(pos) else None),
                    "flow": ("down" if wc.significant() else "up" if up.significant()
                             else "still")})
    return out


def wall_summary(runs, near_d: float = NEAR_KINK_D) -> dict:
    """The walls' Delta y_w [d/cycle] pooled over runs (ch. 7.3).

    Parameters
    ----------
    runs : sequence of dict
        Runs with a ``walls`` entry each (the records of :func:`wall_flows`).
    near_d : float
        A wall is "near" a kink within this distance [d].

    Returns
    -------
    dict
        ``near_kink_d`` and, for ``near`` (a kink within ``near_d``) and ``far``
        (a farther kink or none): ``walls``, ``mean_d_per_cycle``, its standard
        error ``stderr_d_per_cycle`` (from the spread over walls; None below 2
        walls) and how many walls flow ``up`` / ``down`` / ``still``.
    """
    near_d = check_real("near_d", near_d, low=0.0)
    if isinstance(runs, (str, bytes, dict)) or not hasattr(runs, "__iter__"):
        raise TypeError(f"runs must be a sequence of run records, got {type(runs).__name__}")
    groups: dict = {"near": [], "far": []}
    for r in runs:
        for w in r.get("walls") or []:
            near = w["nearest_kink_d"] is not None and w["nearest_kink_d"] <= near_d
            groups["near" if near else "far"].append(w)
    out: dict = {"near_kink_d": near_d}
    for name, ws in groups.items():
        v = np.array([w["dy_w_d_per_cycle"] for w in ws])
        out[name] = {"walls": len(ws),
                     "mean_d_per_cycle": float(v.mean()) if len(v) else None,
                     "stderr_d_per_cycle": float(v.std(ddof=1) / np.sqrt(len(v))) if len(v) > 1
                     else None,
                     **{flow: sum(w["flow"] == flow for w in ws) for flow in ("up", "down",
                                                                              "still")}}
    return out


def two_ball_check(runs) -> list[dict]:
    """Per Gamma: the inelastic two-ball model's :func:`bounceball.kink_possible`
    (ch. 7.2) beside how many of the runs the kink detector flagged.

    ``runs``: a DataFrame (or records) with ``gamma`` and the ``kinks`` flag."""
    from bounceball import kink_possible
    df = runs if isinstance(runs, pd.DataFrame) else pd.DataFrame(list(runs))
    if df.empty:
        return []
    if "gamma" not in df or "kinks" not in df:
        raise ValueError("runs must have the columns gamma and kinks")
    out = []
    for g in sorted(set(df["gamma"].tolist())):
        found = df.loc[df["gamma"] == g, "kinks"].tolist()
        out.append({"gamma": g, "kink_possible": bool(kink_possible(g)),
                    "kinks_detected_in_runs": int(sum(_truthy(v) for v in found)),
                    "runs": len(found)})
    return out


def kink_gaps(positions, width: float, periodic: bool) -> np.ndarray:
    """The distances between neighbouring kinks (fig 7.2's l), in the units of
    ``positions`` and ``width``.

    Parameters
    ----------
    positions : sequence of float
        The kinks' x in [0, ``width``] (any order).
    width : float
        The container width W.
    periodic : bool
        A periodic bed: the gap across the seam counts too (n kinks, n gaps;
        between walls n - 1 gaps).

    Returns
    -------
    ndarray of the gaps (empty below two kinks).
    """
    width = check_real("width", width, low=0.0, low_open=True)
    if not isinstance(periodic, (bool, np.bool_)):
        raise TypeError(f"periodic must be True or False, got {periodic!r}")
    try:
        pos = np.sort(np.asarray(positions, dtype=float).ravel())
    except (TypeError, ValueError):
        raise ValueError(f"positions must be kink positions x, got {positions!r:.60}") from None
    if not np.all(np.isfinite(pos)) or (pos.size and (pos[0] < 0 or pos[-1] > width)):
        raise ValueError(f"positions must be finite and in [0, width = {width:g}], got "
                         f"{pos.tolist()!r:.80}")
    if pos.size < 2:
        return np.zeros(0)
    gaps = np.diff(pos)
    if periodic:
        gaps = np.append(gaps, pos[0] + width - pos[-1])
    return gaps


def vanish_events(gammas, positions, *, width: float, h0: float, periodic: bool) -> list[dict]:
    """The steps of a descending Gamma ramp at which kinks vanish (fig 7.2, the
    experiments' protocol of ch. 7.1: "the Gamma at which a kink suddenly
    disappears is recorded. The distance between the kinks just prior to the
    transition is the critical kink separation distance").

    Parameters
    ----------
    gammas : sequence of float
        The ramp's Gamma, step by step (descending).
    positions : sequence of sequences of float
        The kinks found at the end of each step (x, same units as ``width``).
    width, h0 : float
        Container width W and bed depth h0 (same units).
    periodic : bool
        As :func:`kink_gaps`.

    Returns
    -------
    list of dict, one per step with fewer kinks than the step before, that
    step having had a spacing (two kinks or more): ``gamma`` (the step where
    they are gone), ``gamma_before``, ``n_before``, ``n_after``, ``l_min`` (the
    smallest gap before: the pair nearest each other goes first), ``l_mean``
    (the mean gap before) and ``h0_over_l`` = h0 / ``l_min``.
    """
    g = check_gammas(gammas)
    h0 = check_real("h0", h0, low=0.0, low_open=True)
    if isinstance(positions, (str, bytes)) or not hasattr(positions, "__len__") or \
            len(positions) != g.size:
        raise ValueError(f"positions must hold one list of kink positions per step "
                         f"({g.size}), got {positions!r:.60}")
    gaps = [kink_gaps(p, width, periodic) for p in positions]
    counts = [int(np.asarray(p, dtype=float).size) for p in positions]
    out = []
    for i in range(1, g.size):
        if counts[i] < counts[i - 1] and gaps[i - 1].size:
            lo = float(gaps[i - 1].min())
            out.append({"gamma": float(g[i]), "gamma_before": float(g[i - 1]),
                        "n_before": counts[i - 1], "n_after": counts[i], "l_min": lo,
                        "l_mean": float(gaps[i - 1].mean()), "h0_over_l": h0 / lo})
    return out


def spacing_fit(gamma, h0_over_l) -> dict:
    """The straight line h0/l = slope Gamma + intercept through the transitions
    (fig 7.2), beside the experiments' slope 0.27 (zero near Gamma = 4.0) and
    Douady's 0.16 (Gamma - 4.2).

    Parameters
    ----------
    gamma, h0_over_l : sequences of float of one length
        The transitions' Gamma and h0/l (:func:`vanish_events`).

    Returns
    -------
    dict: ``n``; ``slope``, ``intercept`` and ``gamma_at_zero`` (where h0/l
    reaches 0: - intercept / slope) with standard errors ``*_se`` from the
    residuals (None with fewer than three transitions; all None with fewer than
    two distinct Gamma), and ``thesis``: :data:`THESIS_KINK_SPACING`.
    """
    g = np.asarray(gamma, dtype=float).ravel()
    r = np.asarray(h0_over_l, dtype=float).ravel()
    if g.shape != r.shape:
        raise ValueError(f"gamma and h0_over_l must be of one length, got {g.size} and {r.size}")
    if not (np.all(np.isfinite(g)) and np.all(np.isfinite(r))):
        raise ValueError("gamma and h0_over_l must be finite")
    out: dict = {"n": int(g.size), "slope": None, "slope_se": None, "intercept": None,
                 "intercept_se": None, "gamma_at_zero": None, "gamma_at_zero_se": None,
                 "thesis": {k: dict(v) for k, v in THESIS_KINK_SPACING.items()}}
    if np.unique(g).size < 2:
        return out
    A = np.column_stack([g, np.ones_like(g)])
    coef, *_ = np.linalg.lstsq(A, r, rcond=None)
    a, b = float(coef[0]), float(coef[1])
    out.update(slope=a, intercept=b, gamma_at_zero=-b / a if a != 0 else None)
    if g.size >= 3:
        res = r - A @ coef
        s2 = float(res @ res) / (g.size - 2)
        cov = s2 * np.linalg.inv(A.T @ A)
        out.update(slope_se=math.sqrt(cov[0, 0]), intercept_se=math.sqrt(cov[1, 1]))
        if a != 0:      # delta method for -b/a
            jac = np.array([b / a ** 2, -1.0 / a])
            out["gamma_at_zero_se"] = float(math.sqrt(max(jac @ cov @ jac, 0.0)))
    return out


#: the table columns of a run's kinks (:func:`kink_columns`)
KINK_COLUMNS = ("n_kinks", "kink_positions_d", "kink_spacing_d", "period_two_bins")


def kink_columns(found: dict) -> dict:
    """A run's kinks as table columns: ``n_kinks``, ``kink_positions_d`` (JSON
    list of the positions x/d), ``kink_spacing_d`` (mean spacing l/d, None for
    fewer than two kinks) and ``period_two_bins`` (bins leaving the base a cycle
    apart from the bed's mean).

    ``found``: the ``kinks_found`` record of
    :meth:`dem.analysis.recorder.RunPhenomena.to_dict` (``n``,
    ``positions_over_d``, ``spacing_over_d``, ``period_two_bins``)."""
    if not isinstance(found, dict):
        raise TypeError(f"found must be a dict (RunPhenomena.to_dict()['kinks_found']), "
                        f"got {type(found).__name__}")
    missing = [k for k in ("n", "positions_over_d", "spacing_over_d", "period_two_bins")
               if k not in found]
    if missing:
        raise ValueError(f"found lacks {missing} (RunPhenomena.to_dict()['kinks_found'])")
    pos = [float(x) for x in found["positions_over_d"]]
    if not all(math.isfinite(x) for x in pos):
        raise ValueError(f"found: positions_over_d must be finite, got {pos}")
    sp = found["spacing_over_d"]
    return {"n_kinks": int(found["n"]), "kink_positions_d": json.dumps(pos),
            "kink_spacing_d": None if sp is None else float(sp),
            "period_two_bins": int(found["period_two_bins"])}


def kinks_per_run(runs) -> list[dict]:
    """Per run: ``gamma``, ``seed`` and its kinks (``n``, ``positions_over_d``,
    ``spacing_over_d``, ``period_two_bins``), in the order of ``runs``.

    ``runs``: a study's table (DataFrame or records) with ``gamma``, ``seed``
    and the :data:`KINK_COLUMNS` of :func:`kink_columns`.

    Raises
    ------
    ValueError
        When a column is missing (a store written before the table kept the
        kinks' positions: :class:`dem.studies.PhaseMap` before issue 26).
    """
    if isinstance(runs, (str, bytes, dict)) or not (isinstance(runs, pd.DataFrame)
                                                    or hasattr(runs, "__iter__")):
        raise TypeError(f"runs must be a DataFrame or a list of records, got "
                        f"{type(runs).__name__}")
    df = runs if isinstance(runs, pd.DataFrame) else pd.DataFrame(list(runs))
    if df.empty:
        return []
    missing = [c for c in ("gamma", "seed", *KINK_COLUMNS) if c not in df]
    if missing:
        raise ValueError(f"runs lack the columns {missing} (a table from before the kinks' "
                         f"positions were kept; the run's series hold them: rerun, or "
                         f"re-detect with dem.waves.kinks)")
    out = []
    for r in df.to_dict(orient="records"):
        sp = r["kink_spacing_d"]
        out.append({"gamma": _plain(r["gamma"]), "seed": int(r["seed"]), "n": int(r["n_kinks"]),
                    "positions_over_d": json.loads(r["kink_positions_d"]),
                    "spacing_over_d": None if sp is None or (isinstance(sp, float)
                                                             and math.isnan(sp)) else float(sp),
                    "period_two_bins": int(r["period_two_bins"])})
    return out


def _plain(v):
    return v.item() if isinstance(v, np.generic) else v


def _truthy(v) -> bool:
    return bool(v) and not (isinstance(v, float) and math.isnan(v))
