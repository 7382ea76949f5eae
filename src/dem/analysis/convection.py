"""Side-wall convection measures from a long-term velocity field (thesis
ch. 5.2, figs 5.4-5.13): the convection cell centre height h, the boundary
layer width w at height h, the downward number flux j_d through w at h, the
flow w j_d, and least-squares fits of the vertical velocity profile to
(5.1) (cosh) and (5.2) (I_0); the tilt of an asymmetric heap (fig 5.3); and
the floor and side-wall forces on the bed binned by drive phase, with the
wall impulse in and out of flight (figs 5.14-5.16, the asymmetric-drag check);
the flow into the upward bulk at every depth through a cell centre
(:func:`entry_velocity`, fig 5.6), the linearity of the centreline velocity and
of w j_d(y) (:func:`centreline_velocity`, :func:`downward_flow_profile`,
:func:`linearity`, fig 5.7 and eq. 5.4), and the landing of fig 5.17
(:func:`impact_phase`, :func:`bottom_gap`, :func:`settled_layer`).

Definitions (ch. 5.2, fig 5.4), for the cell next to one wall
----------------------------------------------------------------
* ``D(y, s)``: the net number of particles per cycle going *down* through the
  horizontal segment from the wall to a distance ``s`` from it at height
  ``y`` -- counted from the exact line crossings of
  :class:`dem.analysis.fields.LongTermVelocity` (the thesis counts the particles that
  cross the plane from the wall to the convection cell at height h each
  cycle). Along ``s``, ``D`` grows while the long-term vertical velocity is
  downward and peaks where it turns upward; along ``y`` the peak grows while
  particles leave the downward flow into the upward bulk (below the cell
  centre, eq 5.4) and falls above it.
* h: the height of the maximum over y of ``max_s D(y, s)`` (the cell centre,
  where both long-term velocity components vanish), refined by a parabola
  through the neighbouring grid lines.
* w: the distance from the wall at which the vertical long-term velocity at
  height h (interpolated between rows) changes sign from down to up, linear
  between column centres (the crossing nearest the maximum of D; the thesis
  reads w from the vertical velocity profile).
* w j_d = D(h, w) [particles/cycle]; j_d = D(h, w) / w [particles/(m cycle)].

Uncertainties come from independent replicates stacked along a ``block``
dimension: the accumulator's :meth:`~dem.analysis.fields.LongTermVelocity.blocks`
(cycle blocks), or the Datasets of several seeds joined with
``xarray.concat(..., dim="block")``. The central value is taken from the
pooled field (:func:`dem.analysis.fields.combine` for seeds) and the error is the
standard deviation of the replicate estimates over the square root of their
number.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field as dc_field
from typing import Any

import numpy as np
import pandas as pd
import xarray as xr
from scipy.optimize import least_squares
from scipy.special import i0

from bounceball.validation import check_int, check_real

from .fields import _check_blocks, _check_field, _phase_slot, _profile_sample

__all__ = ["downward_flow", "convection_cells", "vertical_profile", "horizontal_profile",
           "profile_cosh", "profile_bessel", "ProfileFit", "fit_profile", "fit_vertical_profile",
           "heap_tilt", "wall_shear_by_phase", "wall_collisions_in_flight", "COUNT_COLUMNS",
           "cycle_error_factor", "linearity", "entry_velocity", "centreline_velocity",
           "downward_flow_profile", "impact_phase", "bottom_gap", "settled_layer"]

SIDES = ("left", "right")
MODELS = ("cosh", "bessel")
_MEASURES = ("h", "w", "j_d", "w_jd", "x_centre")


# --------------------------------------------------------------------------- flux from the wall
def _flip(a: np.ndarray, side: str) -> np.ndarray:
    return a[..., ::-1] if side == "right" else a


def downward_flow(field: xr.Dataset, side: str = "left") -> xr.DataArray:
    """``D(y_edge, distance)``: net particles per cycle going down through the
    grid line ``y_edge`` between the ``side`` wall and ``distance`` from it
    (cumulative line crossings), at the column edges ``distance = e cell``.
    """
    _check_field(field)
    if side not in SIDES:
        raise ValueError(f"side must be one of {list(SIDES)}, got {side!r}")
    return xr.DataArray(_downward(field.crossings.values, side),
                        dims=("y_edge", "distance"),
                        coords={"y_edge": field.y_edge.values,
                                "distance": np.arange(field.sizes["x"] + 1)
                                * float(field.attrs["cell_size"])},
                        attrs={"units": "1/cycle", "long_name": f"downward flow from the {side} wall"})


def _downward(crossings: np.ndarray, side: str) -> np.ndarray:
    c = _flip(np.nan_to_num(crossings), side)
    D = np.zeros((c.shape[0], c.shape[1] + 1))
    D[:, 1:] = -np.cumsum(c, axis=1)
    return D


def _profile_at(v: np.ndarray, h: float, cell: float) -> np.ndarray:
    """v (ny, nx) linearly interpolated between row centres at height h."""
    ny = v.shape[0]
    r = h / cell - 0.5
    j0 = int(np.clip(math.floor(r), 0, max(ny - 2, 0)))
    if ny == 1:
        return v[0].copy()
    t = float(np.clip(r - j0, 0.0, 1.0))
    a, b = v[j0], v[j0 + 1]
    out = (1 - t) * a + t * b
    out = np.where(np.isnan(a), b, out)
    return np.where(np.isnan(b), a, out)


def _one_cell(v, occ_frac, flux_y, crossings, cell: float, width: float, side: str,
              min_occupancy: float):
    """h, w, j_d, w j_d, x_centre for the cell next to ``side`` (dict)."""
    v = _flip(v, side)
    occ = _flip(occ_frac, side)
    ny, nx = v.shape
    half = nx // 2
    none = {"h": np.nan, "w": np.nan, "j_d": 0.0, "w_jd": 0.0, "x_centre": np.nan, "found": False}
    if half < 1:
        return none
    # downward flow from the wall through each row's mid-line, from the number flux density
    Df = _downward(flux_y * cell, side)
    best_e = 1 + np.argmax(Df[:, 1:half + 1], axis=1)
    peak = Df[np.arange(ny), best_e]
    valid = np.all(occ[:, :half + 1] >= min_occupancy, axis=1)
    score = np.where(valid, peak, -np.inf)
    j = int(np.argmax(score))
    if not np.isfinite(score[j]) or score[j] <= 0:
        return none
    delta = 0.0
    if 0 < j < ny - 1 and np.isfinite(score[j - 1]) and np.isfinite(score[j + 1]):
        den = score[j - 1] - 2 * score[j] + score[j + 1]
        if den < 0:
            delta = float(np.clip(0.5 * (score[j - 1] - score[j + 1]) / den, -0.5, 0.5))
    h = (j + 0.5 + delta) * cell
    vh = _profile_at(v, h, cell)
    x_e = best_e[j] * cell
    w = x_e
    cands = []
    for i in range(half):
        a, b = vh[i], vh[i + 1]
        if np.isfinite(a) and np.isfinite(b) and a <= 0 < b:
            cands.append((i + 0.5) * cell + cell * (-a) / (b - a))
    if cands:
        c = min(cands, key=lambda s: abs(s - x_e))
        if abs(c - x_e) <= 1.5 * cell:
            w = c
    # the count of downward line crossings, D(h, w), bilinear on lines k cell and edges e cell
    D = _downward(crossings, side)
    kf = min(int(math.floor(h / cell)), ny - 1)
    ty = h / cell - kf
    ef = min(int(math.floor(w / cell)), nx - 1)
    tx = w / cell - ef
    Dh = (1 - ty) * D[kf] + ty * D[kf + 1]
    flow = float((1 - tx) * Dh[ef] + tx * Dh[ef + 1])
    x_c = w if side == "left" else width - w
    return {"h": h, "w": w, "j_d": flow / w, "w_jd": flow, "x_centre": x_c, "found": True}


def _arrays(ds) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    return (ds.v.values, (ds.occupied / ds.n_cycles).values, ds.number_flux_y.values,
            ds.crossings.values)


def convection_cells(field: xr.Dataset, *, blocks: xr.Dataset | None = None,
                     min_occupancy: float = 0.9) -> pd.DataFrame:
    """The two side-wall convection cells of a long-term velocity field.

    Parameters
    ----------
    field : xarray.Dataset
        From :meth:`dem.analysis.fields.LongTermVelocity.dataset` (or pooled with
        :func:`dem.analysis.fields.combine`).
    blocks : xarray.Dataset, optional
        Replicates along ``block`` (cycle blocks or seeds) for the errors.
    min_occupancy : float
        The centre is searched in the rows whose cells, from the wall to the
        middle, are all occupied in at least this fraction of the cycles
        (inside the bed, below the fluctuating free surface whose cells carry
        a large, binning-dependent long-term velocity).

    Returns
    -------
    pandas.DataFrame
        Index ``left``, ``right``; columns ``h`` [m] (above the floor),
        ``w`` [m], ``j_d`` [1/(m cycle)], ``w_jd`` [1/cycle], ``x_centre``
        [m], ``found`` (False: no downward flow at that wall; then ``j_d`` =
        ``w_jd`` = 0 and h, w are NaN), and with ``blocks`` ``<name>_err``
        for each measure and ``n_blocks`` (blocks where the cell was found).
        ``attrs`` holds the units.
    """
    _check_field(field)
    min_occupancy = check_real("min_occupancy", min_occupancy, low=0.0, high=1.0)
    cell = float(field.attrs["cell_size"])
    width = float(field.attrs["width"])
    rows = {s: _one_cell(*_arrays(field), cell, width, s, min_occupancy) for s in SIDES}
    df = pd.DataFrame.from_dict(rows, orient="index")
    if blocks is not None:
        _check_blocks(blocks, field)
        nb = blocks.sizes["block"]
        if nb < 2:
            raise ValueError("blocks must hold at least 2 blocks")
        for s in SIDES:
            est = [_one_cell(*_arrays(blocks.isel(block=b)), cell, width, s, min_occupancy)
                   for b in range(nb)]
            found = [e for e in est if e["found"]]
            df.loc[s, "n_blocks"] = len(found)
            for q in _MEASURES:
                vals = np.array([e[q] for e in found])
                df.loc[s, q + "_err"] = (float(vals.std(ddof=1) / math.sqrt(vals.size))
                                         if vals.size >= 2 else np.nan)
        df["n_blocks"] = df["n_blocks"].astype(int)
    df.index.name = "side"
    df.attrs = {"units": {"h": "m", "w": "m", "j_d": "1/(m cycle)", "w_jd": "1/cycle",
                          "x_centre": "m"}, "n_cycles": int(field.n_cycles)}
    return df


# --------------------------------------------------------------------------- profiles
def vertical_profile(field: xr.Dataset, height: float, *, min_occupancy: float = 0.5) -> xr.DataArray:
    """The vertical long-term velocity v(x) [m/cycle] at ``height`` [m] above
    the floor (linear between row centres; NaN where the bracketing cells are
    occupied in fewer than ``min_occupancy`` of the cycles). Fig 5.5."""
    _check_field(field)
    cell = float(field.attrs["cell_size"])
    height = check_real("height", height, low=0.0, high=field.sizes["y"] * cell)
    min_occupancy = check_real("min_occupancy", min_occupancy, low=0.0, high=1.0)
    return _vertical_profile(field, height, min_occupancy)


def _vertical_profile(field: xr.Dataset, height: float, min_occupancy: float) -> xr.DataArray:
    """:func:`vertical_profile` without its checks: reads only ``v``,
    ``occupied`` and ``n_cycles`` (also of one cycle block, whose other
    variables a store may have left out)."""
    cell = float(field.attrs["cell_size"])
    occ = (field.occupied / field.n_cycles).values
    v = np.where(occ >= min_occupancy, field.v.values, np.nan)
    return xr.DataArray(_profile_at(v, height, cell), dims="x", coords={"x": field.x.values},
                        attrs={"units": "m/cycle", "height": height,
                               "long_name": "vertical long-term velocity"})


def horizontal_profile(field: xr.Dataset, x: float, *, min_occupancy: float = 0.5) -> xr.DataArray:
    """The horizontal long-term velocity u(y) [m/cycle] on the vertical line
    at ``x`` [m] (linear between column centres). Fig 5.6."""
    _check_field(field)
    W = float(field.attrs["width"])
    x = check_real("x", x, low=0.0, high=W)
    min_occupancy = check_real("min_occupancy", min_occupancy, low=0.0, high=1.0)
    occ = (field.occupied / field.n_cycles).values
    u = np.where(occ >= min_occupancy, field.u.values, np.nan)
    prof = _profile_at(u.T, x, float(field.attrs["cell_size"]))
    return xr.DataArray(prof, dims="y", coords={"y": field.y.values},
                        attrs={"units": "m/cycle", "x": x, "long_name": "horizontal long-term velocity"})


def _arg(x, centre, x_c):
    return np.clip((np.asarray(x, float) - centre) / x_c, -700.0, 700.0)


def _check_model_args(x, v_c, B, x_c, centre):
    try:
        xa = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("x must be a numeric array [m]") from None
    if not np.all(np.isfinite(xa)):
        raise ValueError("x must be finite (no NaN or inf)")
    check_real("v_c", v_c)
    check_real("B", B)
    check_real("x_c", x_c, low=0.0, low_open=True)
    check_real("centre", centre)


def profile_cosh(x, v_c: float, B: float, x_c: float, centre: float) -> np.ndarray:
    """(5.1): ``v = v_c + B (1 - cosh((x - centre) / x_c))`` (centre = W/2)."""
    _check_model_args(x, v_c, B, x_c, centre)
    return _finite_profile("(5.1)", _cosh, x, v_c, B, x_c, centre)


def profile_bessel(x, v_c: float, B: float, x_c: float, centre: float) -> np.ndarray:
    """(5.2): ``v = v_c + B (1 - I_0((x - centre) / x_c))`` (the thesis's text
    calls I_0 "first-order"; the equation has the zeroth-order I_0)."""
    _check_model_args(x, v_c, B, x_c, centre)
    return _finite_profile("(5.2)", _bessel, x, v_c, B, x_c, centre)


def _finite_profile(eq, fn, x, v_c, B, x_c, centre) -> np.ndarray:
    """``fn``'s profile, or ``ValueError`` naming ``B`` and ``x_c`` where it
    overflows float64 (IEEE would give -inf or nan silently)."""
    with np.errstate(over="ignore", invalid="ignore"):
        v = fn(x, v_c, B, x_c, centre)
    if not np.all(np.isfinite(v)):
        arg = float(np.max(np.abs(np.asarray(x, float) - centre))) / x_c
        raise ValueError(f"the profile {eq} overflows float64 with B = {B!r} and x_c = {x_c!r} "
                         f"(|x - centre| / x_c up to {arg:.4g}): B (1 - cosh) must stay below "
                         f"1.8e308 in magnitude; lower B or raise x_c")
    return v


def _cosh(x, v_c, B, x_c, centre):
    return v_c + B * (1.0 - np.cosh(_arg(x, centre, x_c)))


def _bessel(x, v_c, B, x_c, centre):
    return v_c + B * (1.0 - i0(_arg(x, centre, x_c)))


_MODEL_FN = {"cosh": _cosh, "bessel": _bessel}


@dataclass
class ProfileFit:
    """A least-squares fit of (5.1) or (5.2).

    ``v_c`` [m/cycle] (axial velocity), ``B`` [m/cycle] (curvature
    amplitude; > 0 for downflow at the walls), ``x_c`` [m] (width scale);
    ``errors`` their standard errors from the Jacobian (residual variance),
    ``block_errors`` from replicate fits (or None); ``residuals`` (data -
    model) and ``rms`` [m/cycle] on the points used (``x``).
    """

    model: str
    v_c: float
    B: float
    x_c: float
    centre: float
    errors: dict
    residuals: np.ndarray
    x: np.ndarray
    rms: float
    success: bool
    block_errors: dict | None = dc_field(default=None)

    def predict(self, x) -> np.ndarray:
        return _MODEL_FN[self.model](x, self.v_c, self.B, self.x_c, self.centre)

    def as_dict(self) -> dict:
        out = {"model": self.model, "v_c": self.v_c, "B": self.B, "x_c": self.x_c,
               "rms": self.rms, **{f"{k}_err": v for k, v in self.errors.items()}}
        if self.block_errors:
            out.update({f"{k}_block_err": v for k, v in self.block_errors.items()})
        return out


def fit_profile(x, v, *, centre: float, model: str = "cosh") -> ProfileFit:
    """Least-squares fit of a vertical velocity profile to (5.1) ``"cosh"`` or
    (5.2) ``"bessel"`` (scipy ``least_squares``; x_c fitted through its log
    within [L/700, 100 L], L the largest ``|x - centre|``, several starting
    widths, the best kept).

    Parameters
    ----------
    x, v : arrays
        Positions [m] and velocities [m/cycle]; NaN points are dropped (at
        least 4 finite points are needed).
    centre : float
        The profile's axis [m] (W/2 in the thesis).
    """
    if model not in MODELS:
        raise ValueError(f"model must be one of {list(MODELS)}, got {model!r}")
    try:
        xa = np.asarray(x, dtype=float).ravel()
        va = np.asarray(v, dtype=float).ravel()
    except (TypeError, ValueError):
        raise ValueError("x and v must be numeric arrays") from None
    if xa.shape != va.shape:
        raise ValueError(f"x and v must have the same shape, got {xa.shape} and {va.shape}")
    if np.any(~np.isfinite(xa)):
        raise ValueError("x must be finite")
    centre = check_real("centre", centre)
    ok = np.isfinite(va)
    xa, va = xa[ok], va[ok]
    if xa.size < 4:
        raise ValueError(f"v must hold at least 4 finite points, got {xa.size}")
    fn = _MODEL_FN[model]
    L = float(np.max(np.abs(xa - centre)))
    if L <= 0:
        raise ValueError("x must extend away from centre")
    scale = float(np.max(np.abs(va))) or 1.0
    v_c0 = float(va[np.argmin(np.abs(xa - centre))])
    v_edge = float(va[np.argmax(np.abs(xa - centre))])

    def resid(p):
        return (fn(xa, p[0], p[1], np.exp(p[2]), centre) - va) / scale

    best: Any = None
    for frac in (0.05, 0.1, 0.2, 0.4, 1.0):
        xc0 = frac * L
        denom = (np.cosh(min(L / xc0, 700.0)) - 1.0) if model == "cosh" else (i0(min(L / xc0, 700.0)) - 1.0)
        B0 = (v_c0 - v_edge) / denom if denom > 0 else 0.0
        r = least_squares(resid, [v_c0, B0, math.log(xc0)], method="trf", x_scale="jac",
                          bounds=([-np.inf, -np.inf, math.log(L / 700)],
                                  [np.inf, np.inf, math.log(100 * L)]),
                          xtol=1e-15, ftol=1e-15, gtol=1e-15, max_nfev=4000)
        if best is None or r.cost < best.cost:
            best = r
    p = best.x
    x_c = float(np.exp(p[2]))
    res = va - fn(xa, p[0], p[1], x_c, centre)
    dof = max(xa.size - 3, 1)
    s2 = float(np.sum(res ** 2)) / dof
    J = best.jac * scale
    try:
        cov = np.linalg.pinv(J.T @ J) * s2
        sd = np.sqrt(np.maximum(np.diag(cov), 0.0))
    except np.linalg.LinAlgError:
        sd = np.full(3, np.nan)
    return ProfileFit(model, float(p[0]), float(p[1]), x_c, centre,
                      {"v_c": float(sd[0]), "B": float(sd[1]), "x_c": float(x_c * sd[2])},
                      res, xa, float(math.sqrt(np.mean(res ** 2))), bool(best.success))


def fit_vertical_profile(field: xr.Dataset, height: float | None = None, *, model: str = "cosh",
                         blocks: xr.Dataset | None = None, min_occupancy: float = 0.9) -> ProfileFit:
    """Fit (5.1) or (5.2) to the vertical velocity profile across the whole
    container at ``height`` (default: the mean convection cell centre height
    of :func:`convection_cells`), centred on W/2 (fig 5.5). With ``blocks``
    each replicate's profile at the same height is fitted too and
    ``block_errors`` holds the standard errors of the parameters."""
    _check_field(field)
    if model not in MODELS:
        raise ValueError(f"model must be one of {list(MODELS)}, got {model!r}")
    if height is None:
        cells = convection_cells(field, min_occupancy=min_occupancy)
        hs = cells.h[cells.found]
        if hs.empty:
            raise ValueError("height must be given: no convection cell was found in field")
        height = float(hs.mean())
    centre = 0.5 * float(field.attrs["width"])
    prof = vertical_profile(field, height, min_occupancy=min_occupancy)
    fit = fit_profile(prof.x.values, prof.values, centre=centre, model=model)
    if blocks is not None:
        _check_blocks(blocks, field)
        nb = blocks.sizes["block"]
        if nb < 2:
            raise ValueError("blocks must hold at least 2 blocks")
        lack = [v for v in ("v", "occupied", "n_cycles") if v not in blocks.variables]
        if lack:
            raise ValueError(f"blocks lacks {lack} (LongTermVelocity.blocks())")
        ests = []
        for b in range(nb):
            # a block replicate needs only v and the occupancy (checked by _check_blocks)
            pb = _vertical_profile(blocks.isel(block=b), height, min_occupancy)
            if np.count_nonzero(np.isfinite(pb.values)) >= 4:
                f = fit_profile(pb.x.values, pb.values, centre=centre, model=model)
                ests.append((f.v_c, f.B, f.x_c))
        if len(ests) >= 2:
            e = np.array(ests)
            se = e.std(axis=0, ddof=1) / math.sqrt(len(ests))
            fit.block_errors = {"v_c": float(se[0]), "B": float(se[1]), "x_c": float(se[2])}
    return fit


# --------------------------------------------------------------------------- asymmetric heap
def heap_tilt(profile: xr.Dataset, *, phase: float | None = None) -> dict:
    """Tilt of the free surface (thesis fig 5.3: with a horizontal drive the
    heap leans to one side; with the vertical drive alone it is symmetric).

    The least-squares slope of the mean surface height against x over all
    columns, ``slope = sum_i c_i h_i`` with ``c_i = (x_i - <x>) / sum (x - <x>)^2``;
    its cycle-to-cycle scatter is ``sqrt(c^T C c)`` from the column covariance
    ``C`` of :class:`dem.analysis.fields.SurfaceProfile` (as :func:`dem.analysis.fields.mound`).

    Parameters
    ----------
    profile : xarray.Dataset
        :meth:`dem.analysis.fields.SurfaceProfile.dataset`.
    phase : float, optional
        One of the profile's phases [rad] (default: the first).

    Returns
    -------
    dict
        ``slope`` (dh/dx, dimensionless; > 0: higher at the right wall),
        ``drop`` = slope W [m] (right minus left across the container),
        ``scatter`` [m] and ``stderr`` [m] of ``drop`` (scatter / sqrt(samples)),
        ``n_samples``, ``phase`` [rad].
    """
    if not isinstance(profile, xr.Dataset) or profile.attrs.get("kind") != "surface_profile":
        raise ValueError("profile must be a surface profile Dataset (SurfaceProfile.dataset())")
    s = _profile_sample(profile, phase)
    x = profile.x.values
    if x.size < 2:
        raise ValueError("profile must have at least 2 columns for a tilt")
    W = float(profile.attrs["width"])
    c = (x - x.mean()) / np.sum((x - x.mean()) ** 2)
    h = profile.height.values[s]
    cov = profile.height_cov.values[s]
    slope = float(c @ h)
    scatter = float(math.sqrt(max(c @ cov @ c, 0.0))) * W
    n = int(profile.n_samples.values[s])
    return {"slope": slope, "drop": slope * W, "scatter": scatter,
            "stderr": scatter / math.sqrt(n), "n_samples": n,
            "phase": float(profile.phase.values[s])}


# --------------------------------------------------------------------------- wall forces by phase
#: Per-sample count columns :func:`wall_shear_by_phase` bins by default when a
#: probe table has them: the engine's ``<wall>_collisions`` (contacts with a
#: wall begun since the previous sample, fig 5.16) for the side walls of its
#: box, and a ``wall_collisions`` total if a caller adds one.
COUNT_COLUMNS = ("wall_collisions", "left_collisions", "right_collisions")


def _wall_normals(names, walls) -> dict:
    """Unit normal (into the box) of each named wall: from ``walls`` (a
    :class:`dem.Walls`, e.g. ``sim.walls``) or from the engine's own box."""
    if walls is None:
        from ..geometry import box_walls
        walls = box_walls(1.0, periodic=False, height=1.0, lid=1.0)
    if not (hasattr(walls, "names") and hasattr(walls, "unit_normals")):
        raise ValueError(f"walls must be a dem.Walls (e.g. sim.walls) or None, got "
                         f"{type(walls).__name__}")
    normals = dict(zip(walls.names, walls.unit_normals(), strict=True))
    missing = [n for n in names if n not in normals]
    if missing:
        raise ValueError(f"walls has no wall named {missing} (has {list(walls.names)})")
    return {n: normals[n] for n in names}


def _circular_run(mask: np.ndarray):
    """(first, last) index of the longest circular run of True, or None."""
    n = mask.size
    if not mask.any():
        return None
    if mask.all():
        return 0, n - 1
    start = int(np.argmin(mask))                 # a False: runs cannot wrap past it
    best, cur, best_end = 0, 0, -1
    for k in range(1, n + 1):
        i = (start + k) % n
        cur = cur + 1 if mask[i] else 0
        if cur > best:
            best, best_end = cur, i
    return (best_end - best + 1) % n, best_end


def wall_shear_by_phase(probes: pd.DataFrame, weight: float, *, bins: int = 20, walls=None,
                        start_cycle: float = 0.0, flight_level: float = 0.02,
                        counts=None) -> pd.DataFrame:
    """Forces of the floor and the side walls on the bed, binned by drive
    phase over many cycles (thesis figs 5.14-5.15; for the inclined walls of a
    hopper, the shear of fig 8.3's mechanism), and the wall impulse per cycle
    in and out of flight (the asymmetric-drag check of ch. 5.2-5.3: a net
    downward wall shear while the bed is in flight). The one wall-shear-by-phase
    of the package, for boxes and hoppers alike.

    The probes hold, per sample, the force each wall feels from the bed as
    a normal (``<wall>_normal``, positive pushing on the wall) and a
    tangential (``<wall>_tangential``, along ``t = (n_y, -n_x)``) part, ``n``
    the wall's unit normal into the box. The force of wall k on the bed is
    ``N n - T t``, so its vertical part is ``N n_y + T n_x``: the floor's
    normal force, and for the side walls their shear (+T on the left wall,
    -T on the right one in the engine's box). The *shear along a wall*, up
    the wall positive, is the component of that force along the wall's unit
    tangent ``u`` with ``u_y > 0``: ``-T (t . u)`` (for vertical side walls
    their vertical force; for a hopper's inclined walls their pull up or
    down the slope). Forces are instantaneous (the last step of each sample);
    their mean over many cycles at a phase is the phase-resolved mean force.
    A container without a floor (an open hopper) has no floor columns and
    no flight: its bins all count as on the ground.

    Parameters
    ----------
    probes : pandas.DataFrame
        :attr:`dem.RunResult.probes` (columns ``phase``, ``cycle`` and the
        wall forces [N]).
    weight : float
        The bed's weight ``M g`` [N]; forces are returned in bed weights
        (``weight=1.0``: in newtons).
    bins : int
        Equal phase bins over the cycle (choose a divisor of the run's
        ``samples_per_cycle`` so each bin holds the same sample phases).
    walls : dem.Walls, optional
        The walls the probes name (``sim.walls``); default: the engine's
        box (``floor``, ``left``, ``right``, ``lid``), those the probes have.
    start_cycle : float
        Only samples with ``cycle >= start_cycle`` (skip the transient).
    flight_level : float
        A bin is *in flight* when the mean floor force is below this many
        bed weights (as :func:`dem.analysis.measure.detect_flights`).
    counts : sequence of str, optional
        Per-sample count columns to bin as well (mean count per sample);
        default: those of :data:`COUNT_COLUMNS` the probes have (the
        engine's ``left_collisions``, ``right_collisions``: fig 5.16).

    Returns
    -------
    pandas.DataFrame
        One row per bin: ``phase`` (bin centre [rad]), ``phase_fraction``
        (centre / 2 pi), ``floor``, ``walls`` (both side walls), each side
        wall by name, ``<wall>_shear`` (each side wall's shear along it, up
        positive) and ``shear`` (their mean), ``wall_normal`` (sum of the side
        walls' normal push),
        ``total`` (all walls' vertical force) -- in bed weights -- each with
        ``<name>_err`` (standard error over cycles of the per-cycle bin
        means), ``n_samples``, ``in_flight`` and the ``counts`` columns.
        ``attrs["impulse"]``: the impulses per cycle in units of ``M g T``
        (the mean of the force in weights over the cycle, or over its flight
        or ground bins times their share of the cycle) for ``walls``,
        ``floor`` and ``total``, each ``_cycle``, ``_flight``, ``_ground``
        with ``_err`` (standard error over the complete cycles), and
        ``flight_fraction``, ``takeoff_phase``, ``landing_phase`` [rad] (edges
        of the longest run of flight bins; NaN if the bed never flies),
        ``n_cycles``. In a steady state ``total_cycle`` is 1 (the bed's
        momentum is periodic): a check of the signs.
    """
    if not isinstance(probes, pd.DataFrame):
        raise ValueError(f"probes must be a pandas DataFrame (RunResult.probes), got "
                         f"{type(probes).__name__}")
    weight = check_real("weight", weight, low=0.0, low_open=True)
    bins = check_int("bins", bins, 2)
    start_cycle = check_real("start_cycle", start_cycle, low=0.0)
    flight_level = check_real("flight_level", flight_level, low=0.0, high=1.0, low_open=True)
    for c in ("phase", "cycle"):
        if c not in probes:
            raise ValueError(f"probes lacks the column {c!r} (has {list(probes.columns)})")
    names = [c[:-len("_normal")] for c in probes.columns if c.endswith("_normal")
             and c[:-len("_normal")] + "_tangential" in probes]
    side = [n for n in names if n not in ("floor", "lid", "exit")]
    if "floor" not in names and not side:
        raise ValueError("probes must hold <wall>_normal and <wall>_tangential columns of the "
                         f"floor or the side walls (has {list(probes.columns)})")
    if counts is None:
        counts = [c for c in COUNT_COLUMNS if c in probes]
    else:
        if isinstance(counts, str) or not all(isinstance(c, str) for c in counts):
            raise ValueError(f"counts must be a sequence of column names, got {counts!r}")
        missing = [c for c in counts if c not in probes]
        if missing:
            raise ValueError(f"counts names columns the probes lack: {missing}")
        counts = list(counts)
    normals = _wall_normals(names, walls)
    p = probes[probes["cycle"] >= start_cycle - 1e-9]
    if p.empty:
        raise ValueError(f"no probe sample at cycle >= start_cycle = {start_cycle:g}")
    cols = ["phase", "cycle"] + [f"{n}_{k}" for n in names for k in ("normal", "tangential")] + counts
    arr = {c: p[c].to_numpy(dtype=float) for c in cols}
    for c, a in arr.items():
        if not np.all(np.isfinite(a)):
            raise ValueError(f"probes[{c!r}] must be finite")
    frac = np.mod(arr["phase"] / (2 * math.pi), 1.0)
    b = np.floor(frac * bins + 1e-9).astype(np.int64) % bins
    cyc = np.floor(arr["cycle"] + 1e-9).astype(np.int64)
    fy = {n: (arr[f"{n}_normal"] * normals[n][1] + arr[f"{n}_tangential"] * normals[n][0]) / weight
          for n in names}
    up = {}                          # -T (t . u): t = (n_y, -n_x), u along the wall with u_y > 0
    for n in side:
        t_y = -normals[n][0]
        up[f"{n}_shear"] = (-np.sign(t_y) * arr[f"{n}_tangential"] / weight if t_y != 0.0
                            else np.full_like(frac, np.nan))
    no_floor = np.full_like(frac, np.nan)
    series = {"floor": fy.get("floor", no_floor),
              "walls": sum((fy[n] for n in side), np.zeros_like(frac)),
              **{n: fy[n] for n in side}, **up,
              "shear": (sum(up.values()) / len(up)) if up else no_floor,
              "wall_normal": sum((arr[f"{n}_normal"] for n in side), np.zeros_like(frac)) / weight,
              "total": sum(fy.values()), **{c: arr[c] for c in counts}}
    cycles = np.unique(cyc)
    if cycles.size < 2:
        raise ValueError("probes must span at least 2 cycles after start_cycle (errors are "
                         "taken over cycles)")
    ci = np.searchsorted(cycles, cyc)
    shape = (cycles.size, bins)
    n_cb = np.zeros(shape)
    np.add.at(n_cb, (ci, b), 1.0)
    table = {"phase": (np.arange(bins) + 0.5) / bins * 2 * math.pi,
             "phase_fraction": (np.arange(bins) + 0.5) / bins}
    per_cycle = {}
    for name, v in series.items():
        s_cb = np.zeros(shape)
        np.add.at(s_cb, (ci, b), v)
        with np.errstate(invalid="ignore", divide="ignore"):
            m_cb = np.where(n_cb > 0, s_cb / np.maximum(n_cb, 1), np.nan)
        per_cycle[name] = m_cb
        n_c = np.sum(n_cb > 0, axis=0)
        mean = np.nansum(m_cb, axis=0) / np.maximum(n_c, 1)
        var = np.nansum((m_cb - mean) ** 2, axis=0) / np.maximum(n_c - 1, 1)
        table[name] = np.where(n_c > 0, mean, np.nan)
        table[name + "_err"] = np.where(n_c > 1, np.sqrt(var / np.maximum(n_c, 1)), np.nan)
        if not np.isfinite(v).any():         # a quantity this container lacks (no floor)
            table[name] = table[name + "_err"] = np.full(bins, np.nan)
    table["n_samples"] = n_cb.sum(axis=0).astype(int)
    if np.any(table["n_samples"] == 0):
        empty = np.nonzero(table["n_samples"] == 0)[0]
        raise ValueError(f"bins = {bins} leaves phase bins {empty.tolist()} without a sample: "
                         "use a divisor of the run's samples_per_cycle")
    flight = table["floor"] < flight_level       # NaN (no floor): never in flight
    df = pd.DataFrame(table)
    df["in_flight"] = flight
    complete = np.all(n_cb > 0, axis=1)
    imp: dict[str, float] = {"n_cycles": int(complete.sum())}
    for name in ("walls", "floor", "total"):
        m = per_cycle[name][complete]
        for part, sel in (("cycle", np.ones(bins, bool)), ("flight", flight), ("ground", ~flight)):
            per = m[:, sel].sum(axis=1) / bins if sel.any() else np.zeros(m.shape[0])
            imp[f"{name}_{part}"] = float(per.mean()) if per.size else float("nan")
            imp[f"{name}_{part}_err"] = (float(per.std(ddof=1) / math.sqrt(per.size))
                                         if per.size > 1 else float("nan"))
    imp["flight_fraction"] = float(flight.mean())
    run = _circular_run(flight)
    if run is None:
        imp["takeoff_phase"] = imp["landing_phase"] = float("nan")
    else:
        imp["takeoff_phase"] = run[0] / bins * 2 * math.pi
        imp["landing_phase"] = ((run[1] + 1) % bins) / bins * 2 * math.pi
    df.attrs = {"impulse": imp, "bins": bins, "weight": weight, "start_cycle": start_cycle,
                "units": "bed weights (M g); impulses in M g T", "side_walls": side,
                "counts": list(counts)}
    return df


def wall_collisions_in_flight(table: pd.DataFrame, samples_per_cycle: int, frequency: float, *,
                              columns=None, height: str = "com_height") -> dict:
    """Side-wall collision rate while the bed rises and while it falls back
    (thesis fig 5.16, ch. 5.3: fewer collisions as the bed falls than as it
    moves up relative to the base, hence a net downward wall shear).

    The flight is the longest run of ``in_flight`` bins of a
    :func:`wall_shear_by_phase` table; it is split at its apex, the flight
    bin where ``height`` (binned with ``counts=[..., height]``, e.g. the
    probes' ``com_height``: the bed's mean height above the base) is
    largest. Before the apex the bed moves up relative to the walls, after
    it down.

    Parameters
    ----------
    table : pandas.DataFrame
        From :func:`wall_shear_by_phase` with the collision columns and
        ``height`` among its counts.
    samples_per_cycle : int
        Of the run (the counts are collisions begun per sample interval).
    frequency : float
        Drive frequency [Hz].
    columns : sequence of str, optional
        Collision columns summed (default: those of :data:`COUNT_COLUMNS` in
        the table, ``wall_collisions`` alone when present).
    height : str
        The binned bed height column.

    Returns
    -------
    dict
        ``rate`` (array per bin [collisions/s], all walls), ``rising``,
        ``falling`` (mean rates [1/s] over the flight bins before / from
        the apex) with ``_err`` (from the bins' standard errors),
        ``ratio`` = falling / rising with ``ratio_err``, ``apex_phase`` and
        ``takeoff_phase``, ``landing_phase`` [rad], ``n_rising``,
        ``n_falling`` (bins).
    """
    if not isinstance(table, pd.DataFrame) or "in_flight" not in table:
        raise ValueError("table must be a wall_shear_by_phase DataFrame (with in_flight)")
    samples_per_cycle = check_int("samples_per_cycle", samples_per_cycle, 1)
    frequency = check_real("frequency", frequency, low=0.0, low_open=True)
    if not isinstance(height, str) or height not in table:
        raise ValueError(f"height must name a binned column of table, got {height!r}")
    if columns is None:
        columns = (["wall_collisions"] if "wall_collisions" in table else
                   [c for c in COUNT_COLUMNS if c in table])
    if isinstance(columns, str) or not columns or not all(
            isinstance(c, str) and c in table for c in columns):
        raise ValueError(f"columns must name collision columns of table, got {columns!r}")
    scale = samples_per_cycle * frequency
    rate = np.sum([table[c].to_numpy(float) for c in columns], axis=0) * scale
    err = np.sqrt(np.sum([table[c + "_err"].to_numpy(float) ** 2 if c + "_err" in table else
                          np.zeros(len(table)) for c in columns], axis=0)) * scale
    flight = table["in_flight"].to_numpy(bool)
    run = _circular_run(flight)
    n = len(table)
    if run is None:
        raise ValueError("table has no flight bins (the bed never leaves the base)")
    idx = [(run[0] + k) % n for k in range(((run[1] - run[0]) % n) + 1)]
    if len(idx) < 2:
        raise ValueError("the flight spans fewer than 2 bins: too few to split at the apex")
    hy = table[height].to_numpy(float)[idx]
    a = int(np.argmax(hy))
    a = min(max(a, 1), len(idx) - 1)          # both parts hold at least one bin
    parts = {"rising": idx[:a], "falling": idx[a:]}
    out: dict[str, Any] = {"rate": rate, "columns": list(columns)}
    for name, sel in parts.items():
        out[name] = float(rate[sel].mean())
        e = err[sel]
        out[name + "_err"] = float(np.sqrt(np.sum(e ** 2)) / len(sel)) if np.all(
            np.isfinite(e)) else float("nan")
        out["n_" + name] = len(sel)
    r, f = out["rising"], out["falling"]
    out["ratio"] = f / r if r > 0 else float("nan")
    out["ratio_err"] = (abs(out["ratio"]) * math.hypot(out["rising_err"] / r,
                                                        out["falling_err"] / f)
                        if r > 0 and f > 0 else float("nan"))
    ph = table["phase"].to_numpy(float)
    width = 2 * math.pi / n
    out["apex_phase"] = float(ph[idx[a]] - 0.5 * width)
    out["takeoff_phase"] = float(ph[idx[0]] - 0.5 * width) % (2 * math.pi)
    out["landing_phase"] = float(ph[idx[-1]] + 0.5 * width) % (2 * math.pi)
    return out


# --------------------------------------------------------------------------- figs 5.6, 5.7, 5.17
def cycle_error_factor(field: xr.Dataset, blocks: xr.Dataset, *, var: str = "v",
                       min_occupancy: float = 0.9) -> float:
    """How far the cycle-block standard error of a long-term velocity
    component departs from the one that treats the cycles as independent.

    The median, over the cells occupied in at least ``min_occupancy`` of the
    cycles, of ``SE_blocks(var) / sqrt(var_var / occupied)``: the standard
    error over the ``blocks`` replicates against the per-cycle scatter the
    field keeps (``<var>_var``). Used to put a block-calibrated error on a
    component the blocks of a store do not keep (the horizontal ``u`` of
    fig 5.6 when the blocks hold only ``v``).

    Raises
    ------
    ValueError
        When ``blocks`` lacks ``var`` or holds fewer than 2 blocks, or no cell
        qualifies.
    """
    _check_field(field)
    _check_blocks(blocks, field)
    if var not in ("u", "v"):
        raise ValueError(f"var must be 'u' or 'v', got {var!r}")
    min_occupancy = check_real("min_occupancy", min_occupancy, low=0.0, high=1.0)
    if var not in blocks or blocks.sizes["block"] < 2:
        raise ValueError(f"blocks must hold {var!r} in at least 2 blocks")
    b = blocks[var].values
    nb = b.shape[0]
    with np.errstate(invalid="ignore", divide="ignore"):
        se_b = np.nanstd(b, axis=0, ddof=1) / math.sqrt(nb) if nb > 1 else np.full(b.shape[1:], np.nan)
        naive = np.sqrt(field[var + "_var"].values / field.occupied.values)
        ratio = se_b / naive
    occ = (field.occupied / field.n_cycles).values
    ok = (occ >= min_occupancy) & np.isfinite(ratio) & (naive > 0) & np.all(np.isfinite(b), axis=0)
    if not ok.any():
        raise ValueError("no cell occupied in min_occupancy of the cycles with finite block values")
    return float(np.median(ratio[ok]))


def linearity(y, values, *, errors=None, replicates=None) -> dict:
    """Is a profile linear in y? (eq. 5.4: w j_d and the centreline velocity
    of fig 5.7 linear in the height above the base.)

    A straight line ``a + b y`` weighted by ``1/errors^2`` (unweighted
    without errors) and a quadratic ``a + b y + c y^2``; the curvature is
    reported as ``2 c (y_max - y_min) / b``, the change of the local slope
    across the range in units of the mean slope (0 for a line, about 1 when
    the slope doubles across the range, -1 when it falls to 0).

    Parameters
    ----------
    y, values : 1-D arrays
        Heights and the profile (NaN pairs dropped; at least 4 points).
    errors : 1-D array, optional
        The values' standard errors (default: the standard error of the
        ``replicates``' mean, when given).
    replicates : 2-D array (replicate, y), optional
        Independent replicates (cycle blocks, seeds): the curvature's error
        is then the standard error of the replicates' curvature coefficients
        (which carries the correlation between neighbouring rows), otherwise
        that of the weighted quadratic fit.

    Returns
    -------
    dict
        ``slope``, ``slope_err``, ``intercept``, ``intercept_err`` (line;
        errors scaled by the reduced chi^2 when above 1), ``chi2``, ``dof``,
        ``p_value`` (chi^2 of the line with the given errors; NaN without
        errors), ``r2`` (unweighted coefficient of determination),
        ``residuals`` (values - line), ``rms``, ``curvature`` and
        ``curvature_err``, ``n``, ``error_source`` (``"errors"``,
        ``"replicates"`` or ``"none"``).
    """
    from scipy.stats import chi2 as chi2_dist
    try:
        ya = np.asarray(y, dtype=float)
        va = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("y and values must be numeric arrays") from None
    if ya.ndim != 1 or ya.shape != va.shape:
        raise ValueError(f"y and values must be 1-D of one length, got {ya.shape} and {va.shape}")
    reps = None
    if replicates is not None:
        reps = np.asarray(replicates, dtype=float)
        if reps.ndim != 2 or reps.shape[1] != ya.size or reps.shape[0] < 2:
            raise ValueError(f"replicates must be 2-D (at least 2 replicates, {ya.size} heights), "
                             f"got shape {reps.shape}")
    if errors is not None:
        ea = np.asarray(errors, dtype=float)
        if ea.shape != ya.shape:
            raise ValueError(f"errors must match y's shape {ya.shape}, got {ea.shape}")
        source = "errors"
    elif reps is not None:
        ea = np.nanstd(reps, axis=0, ddof=1) / np.sqrt(np.sum(np.isfinite(reps), axis=0))
        source = "replicates"
    else:
        ea = None
        source = "none"
    ok = np.isfinite(ya) & np.isfinite(va)
    if ea is not None:
        ok &= np.isfinite(ea) & (ea > 0)
    if reps is not None:
        ok &= np.all(np.isfinite(reps), axis=0)
    if ok.sum() < 4:
        raise ValueError(f"values must hold at least 4 finite points (with finite errors), got "
                         f"{int(ok.sum())}")
    yy, vv = ya[ok], va[ok]
    if np.ptp(yy) == 0:
        raise ValueError("y must span a range")
    w = np.ones_like(yy) if ea is None else 1.0 / ea[ok] ** 2
    y0, span = float(yy.min()), float(np.ptp(yy))
    t = (yy - y0) / span                          # conditioned abscissa in [0, 1]

    def wfit(deg, vals):
        X = np.vander(t, deg + 1, increasing=True)
        A = X.T @ (w[:, None] * X)
        beta = np.linalg.solve(A, X.T @ (w * vals))
        return beta, np.linalg.inv(A), vals - X @ beta

    (a1, b1), cov1, res = wfit(1, vv)
    n = int(yy.size)
    dof = n - 2
    chi2 = float(np.sum(w * res ** 2)) if ea is not None else math.nan
    scale = max(chi2 / dof, 1.0) if ea is not None else float(np.sum(res ** 2) / dof)
    cov1 = cov1 * scale
    slope, slope_err = b1 / span, math.sqrt(cov1[1, 1]) / span
    intercept = a1 - b1 * y0 / span
    J = np.array([1.0, -y0 / span])
    intercept_err = math.sqrt(max(float(J @ cov1 @ J), 0.0))
    ss_tot = float(np.sum((vv - vv.mean()) ** 2))
    r2 = 1.0 - float(np.sum(res ** 2)) / ss_tot if ss_tot > 0 else math.nan
    (_, b2, c2), cov2, res2 = wfit(2, vv)
    curv = 2.0 * c2 / b1 if b1 != 0 else math.nan   # (2 c span^2 / span) / (b1 / span)
    if reps is not None:
        cs = np.array([wfit(2, r[ok])[0][2] for r in reps])
        c_err = float(cs.std(ddof=1) / math.sqrt(cs.size))
    else:
        s2 = (max(float(np.sum(w * res2 ** 2)) / max(n - 3, 1), 1.0) if ea is not None
              else float(np.sum(res2 ** 2) / max(n - 3, 1)))
        c_err = math.sqrt(cov2[2, 2] * s2)
    curv_err = abs(2.0 * c_err / b1) if b1 != 0 else math.nan
    p = float(chi2_dist.sf(chi2, dof)) if ea is not None and dof > 0 else math.nan
    return {"slope": float(slope), "slope_err": float(slope_err), "intercept": float(intercept),
            "intercept_err": intercept_err, "chi2": chi2, "dof": dof, "p_value": p, "r2": r2,
            "residuals": res, "y": yy, "rms": float(math.sqrt(np.mean(res ** 2))),
            "curvature": float(curv), "curvature_err": float(curv_err), "n": n,
            "error_source": source}


def _line(a: np.ndarray, x: float, cell: float) -> np.ndarray:
    """a (ny, nx) along the vertical line at x (linear between column centres)."""
    return _profile_at(np.asarray(a, float).T, x, cell)


def _line_err(se: np.ndarray, x: float, cell: float) -> np.ndarray:
    """The standard error of :func:`_line` from the cells' independent
    standard errors se (ny, nx): weights squared, as for any linear mix."""
    a2 = np.asarray(se, float).T                  # (nx, ny): interpolate along x
    nx = a2.shape[0]
    if nx == 1:
        return a2[0].copy()
    r = x / cell - 0.5
    j0 = int(np.clip(math.floor(r), 0, nx - 2))
    t = float(np.clip(r - j0, 0.0, 1.0))
    a, b = a2[j0], a2[j0 + 1]
    out = np.sqrt((1 - t) ** 2 * a ** 2 + t ** 2 * b ** 2)
    out = np.where(np.isnan(a), b, out)
    return np.where(np.isnan(b), a, out)


def _line_rows(field, x, height, min_occupancy, below: bool | None):
    cell = float(field.attrs["cell_size"])
    occ = _line((field.occupied / field.n_cycles).values, x, cell)
    y = field.y.values
    keep = occ >= min_occupancy
    if below is True:
        keep &= y < height
    elif below is False:
        keep &= y >= height
    return cell, y, keep


def entry_velocity(field: xr.Dataset, x: float, height: float, *, side: str,
                   blocks: xr.Dataset | None = None, min_occupancy: float = 0.9,
                   n_sigma: float = 2.0) -> dict:
    """The horizontal long-term velocity u(y) on the vertical line through a
    convection cell's centre (fig 5.6) and the sign test of ch. 5.2:
    "particles enter the upward flow in the bulk at all depths below the
    convection cell center", and leave it above the centre.

    Below ``height`` the flow should point away from the ``side`` wall (into
    the bulk: u > 0 for the left cell, u < 0 for the right one), above it
    toward the wall.

    Parameters
    ----------
    field : xarray.Dataset
        A long-term velocity field.
    x, height : float
        The cell centre [m] (:func:`convection_cells`: ``x_centre``, ``h``).
    side : ``"left"`` or ``"right"``
        The wall the cell belongs to.
    blocks : xarray.Dataset, optional
        Cycle-block replicates. With ``u`` in them the errors are the block
        standard errors of u; with only ``v`` (a packed store) they are the
        per-cycle standard error ``sqrt(u_var / occupied)`` times
        ``max(1, k)``, k the :func:`cycle_error_factor` of v (never below the
        independent-cycle error); without blocks the per-cycle error alone.
    min_occupancy : float
        Rows whose cells on the line are occupied in fewer of the cycles
        (the free surface, above the bed) are left out.
    n_sigma : float
        A row's sign counts as *significant* beyond this many errors.

    Returns
    -------
    dict
        ``y``, ``u``, ``u_err`` [m, m/cycle] of the rows kept, ``below``
        (mask), ``into_bulk`` (+1 / -1: the sign of u into the bulk);
        ``fraction_below`` (rows below h whose u points into the bulk) with
        ``fraction_below_err`` (binomial spread of the rows' sign
        probabilities ``Phi(|u|/u_err)``), ``significant_below`` (the
        fraction beyond ``n_sigma``), ``contrary_below`` (rows whose u points
        the other way beyond ``n_sigma``), ``n_below``; the same for the return
        flow above h (``fraction_above`` ...); ``error_source``,
        ``error_factor`` (k, or NaN).
    """
    from scipy.stats import norm
    _check_field(field)
    if side not in SIDES:
        raise ValueError(f"side must be one of {list(SIDES)}, got {side!r}")
    W = float(field.attrs["width"])
    x = check_real("x", x, low=0.0, high=W)
    height = check_real("height", height, low=0.0, low_open=True)
    min_occupancy = check_real("min_occupancy", min_occupancy, low=0.0, high=1.0)
    n_sigma = check_real("n_sigma", n_sigma, low=0.0, low_open=True)
    cell, y, keep = _line_rows(field, x, height, min_occupancy, None)
    u = _line(field.u.values, x, cell)
    k = math.nan
    if blocks is not None and "u" in blocks:
        _check_blocks(blocks, field)
        ub = np.array([_line(blocks.u.values[i], x, cell) for i in range(blocks.sizes["block"])])
        err = np.nanstd(ub, axis=0, ddof=1) / math.sqrt(ub.shape[0])
        source = "cycle blocks (u)"
    else:
        with np.errstate(invalid="ignore", divide="ignore"):
            naive = _line_err(np.sqrt(field.u_var.values / field.occupied.values), x, cell)
        if blocks is not None:
            k = cycle_error_factor(field, blocks, var="v", min_occupancy=min_occupancy)
            err = naive * max(1.0, k)
            source = "per-cycle scatter of u x max(1, block/cycle error ratio of v)"
        else:
            err = naive
            source = "per-cycle scatter of u (cycles taken as independent)"
    keep &= np.isfinite(u) & np.isfinite(err) & (err > 0)
    s = 1.0 if side == "left" else -1.0
    out: dict[str, Any] = {"y": y[keep], "u": u[keep], "u_err": err[keep],
                           "below": y[keep] < height, "into_bulk": s, "error_source": source,
                           "error_factor": k, "x": x, "height": height, "side": side}
    for part, sel, sgn in (("below", y[keep] < height, s), ("above", y[keep] >= height, -s)):
        uu, ee = u[keep][sel], err[keep][sel]
        n = int(uu.size)
        out["n_" + part] = n
        if n == 0:
            out.update({f"fraction_{part}": math.nan, f"fraction_{part}_err": math.nan,
                        f"significant_{part}": math.nan, f"contrary_{part}": 0})
            continue
        p = norm.cdf(sgn * uu / ee)               # probability each row's true sign is right
        out[f"fraction_{part}"] = float(np.mean(sgn * uu > 0))
        out[f"fraction_{part}_err"] = float(math.sqrt(np.sum(p * (1 - p))) / n)
        out[f"significant_{part}"] = float(np.mean(sgn * uu > n_sigma * ee))
        out[f"contrary_{part}"] = int(np.sum(sgn * uu < -n_sigma * ee))
    return out


def centreline_velocity(field: xr.Dataset, height: float, *, blocks: xr.Dataset | None = None,
                        x: float | None = None, min_occupancy: float = 0.9) -> dict:
    """The vertical long-term velocity on the centreline against height
    (fig 5.7) from the base up to ``height`` (the cell centre), with the
    :func:`linearity` test of eq. 5.4 (the centreline velocity, like the
    upward flux, proportional to w j_d(y) = j_e y).

    Errors: the cycle-block standard errors of v with ``blocks`` (and the
    curvature's error from the blocks' own fits), else the per-cycle scatter
    ``sqrt(v_var / occupied)``. ``x`` defaults to W/2. Returns the
    :func:`linearity` dict with ``y``, ``v``, ``v_err`` of the rows used
    (``y_all``, ``v_all``: every occupied row, for the figure).
    """
    _check_field(field)
    W = float(field.attrs["width"])
    x = 0.5 * W if x is None else check_real("x", x, low=0.0, high=W)
    height = check_real("height", height, low=0.0, low_open=True)
    min_occupancy = check_real("min_occupancy", min_occupancy, low=0.0, high=1.0)
    cell, y, keep_all = _line_rows(field, x, height, min_occupancy, None)
    v = _line(field.v.values, x, cell)
    keep = keep_all & (y < height) & np.isfinite(v)
    reps = None
    if blocks is not None:
        _check_blocks(blocks, field)
        reps = np.array([_line(blocks.v.values[i], x, cell) for i in range(blocks.sizes["block"])])
        err = np.nanstd(reps, axis=0, ddof=1) / math.sqrt(reps.shape[0])
        keep &= np.all(np.isfinite(reps), axis=0)
    else:
        with np.errstate(invalid="ignore", divide="ignore"):
            err = _line_err(np.sqrt(field.v_var.values / field.occupied.values), x, cell)
    keep &= np.isfinite(err) & (err > 0)
    out = linearity(y[keep], v[keep], errors=err[keep],
                    replicates=None if reps is None else reps[:, keep])
    out["error_source"] = "cycle blocks" if reps is not None else "per-cycle scatter"
    out.update(v=v[keep], v_err=err[keep], y_all=y[keep_all], v_all=v[keep_all], x=x,
               height=height)
    return out


def downward_flow_profile(field: xr.Dataset, w: float, height: float, *, side: str) -> dict:
    """w j_d(y) = D(y, w), the net downward flow through the segment from the
    ``side`` wall to the distance ``w`` at each grid line below ``height``
    (the cell centre), and its :func:`linearity` (eq. 5.4: w j_d(y) =
    j_e y). No errors: the crossings are kept for the whole run only (the
    curvature's error is that of the unweighted quadratic fit)."""
    _check_field(field)
    if side not in SIDES:
        raise ValueError(f"side must be one of {list(SIDES)}, got {side!r}")
    W = float(field.attrs["width"])
    w = check_real("w", w, low=0.0, high=W, low_open=True)
    height = check_real("height", height, low=0.0, low_open=True)
    D = downward_flow(field, side)
    ye = D.y_edge.values
    prof = np.array([np.interp(w, D.distance.values, D.values[k]) for k in range(ye.size)])
    keep = (ye > 0) & (ye <= height)
    out = linearity(ye[keep], prof[keep])
    out.update(flow=prof[keep], w=w, height=height, side=side,
               zero_intercept=float(out["intercept"] / (out["slope"] * height))
               if out["slope"] else math.nan)
    return out


def impact_phase(table: pd.DataFrame, column: str = "floor") -> dict:
    """The phase of the bed's impact on the base (figs 5.14, 5.17): the
    force-weighted centroid of the phase bins of a :func:`wall_shear_by_phase`
    table around the largest peak of ``column`` (the contiguous bins above
    half its maximum), its error from the bins' standard errors and the bin
    width (``1 / (bins sqrt 12)`` in quadrature), and the first bin where the
    force returns after the flight (the first contact).

    Returns
    -------
    dict
        ``phase`` and ``phase_err`` (fractions of the cycle), ``peak`` (the
        maximum, in the table's units), ``first_contact`` (fraction; NaN
        without a flight), ``n_bins`` (bins in the centroid).
    """
    if not isinstance(table, pd.DataFrame) or "phase_fraction" not in table:
        raise ValueError("table must be a wall_shear_by_phase DataFrame (with phase_fraction)")
    if not isinstance(column, str) or column not in table:
        raise ValueError(f"column must name a force column of table, got {column!r}")
    f = table[column].to_numpy(float)
    e = table[column + "_err"].to_numpy(float) if column + "_err" in table else np.zeros_like(f)
    if not np.all(np.isfinite(f)):
        raise ValueError(f"table[{column!r}] must be finite")
    n = f.size
    k = int(np.argmax(f))
    half = 0.5 * f[k]
    idx = [k]
    for step in (-1, 1):                           # the contiguous run above half max, circular
        j = k
        while len(idx) < n:
            j = (j + step) % n
            if f[j] < half or j in idx:
                break
            idx.append(j)
    idx = sorted(idx, key=lambda j: ((j - k + n // 2) % n))
    ph = table["phase_fraction"].to_numpy(float)
    rel = np.array([((ph[j] - ph[k] + 0.5) % 1.0) - 0.5 for j in idx])   # unwrapped about k
    fw = f[idx]
    c = float(np.sum(rel * fw) / np.sum(fw))
    var = float(np.sum(((rel - c) / np.sum(fw)) ** 2 * e[idx] ** 2))
    err = math.sqrt(var + (1.0 / (n * math.sqrt(12))) ** 2)
    first = math.nan
    if "in_flight" in table and table["in_flight"].any():
        run = _circular_run(table["in_flight"].to_numpy(bool))
        if run is not None:
            first = float(((run[1] + 1) % n) / n)
    return {"phase": float((ph[k] + c) % 1.0), "phase_err": err, "peak": float(f[k]),
            "first_contact": first, "n_bins": len(idx)}


def bottom_gap(phase_field: xr.Dataset, phase: float, *, rest: float, quantile: float = 1.0,
               wall_fraction: float = 0.15, centre_fraction: float = 0.3) -> dict:
    """The gap between the base and the bottom of the bed at the walls and at
    the centre at one phase of a :class:`dem.analysis.fields.PhaseVelocity`
    Dataset (fig 5.17: "near the walls the separation distance from the
    particles and the base is not as great as it is at the centerline. As a
    result, these regions near the walls collide with the base first").

    In each column the bed's bottom is the height at which the mean number of
    particle centres counted up from the base reaches ``quantile``; the gap
    is its rise above the bottom at the ``rest`` phase (the bed on the base).

    Parameters
    ----------
    phase_field : xarray.Dataset
        With ``number`` (phase, y, x) and a ``phase`` coordinate [rad].
    phase, rest : float
        Phases [rad] among the Dataset's (the one examined, the one at rest).
    quantile : float
        Particles counted up from the base that mark the bottom.
    wall_fraction, centre_fraction : float
        Columns within ``wall_fraction`` W of either wall, and within
        ``centre_fraction`` W / 2 of the centreline.

    Returns
    -------
    dict
        ``walls``, ``centre`` [m] (mean gap over the region's columns) with
        ``walls_err``, ``centre_err`` (spread over the columns / sqrt(n):
        the stored phase averages keep no per-cycle data),
        ``difference`` = centre - walls with ``difference_err``,
        ``gap`` (per column), ``x``.
    """
    if not isinstance(phase_field, xr.Dataset) or "number" not in phase_field \
            or "phase" not in phase_field.coords:
        raise ValueError("phase_field must be a PhaseVelocity Dataset (number, phase)")
    quantile = check_real("quantile", quantile, low=0.0, low_open=True)
    wall_fraction = check_real("wall_fraction", wall_fraction, low=0.0, high=0.5, low_open=True)
    centre_fraction = check_real("centre_fraction", centre_fraction, low=0.0, high=1.0,
                                 low_open=True)

    def index(name, p):
        return _phase_slot(phase_field.phase.values, check_real(name, p), name, "the Dataset's")

    i, i0_ = index("phase", phase), index("rest", rest)
    cell = float(phase_field.attrs["cell_size"])

    def bottom(num):                               # (ny, nx) -> (nx,)
        cum = np.cumsum(np.nan_to_num(num), axis=0)
        out = np.full(num.shape[1], np.nan)
        for c in range(num.shape[1]):
            k = int(np.searchsorted(cum[:, c], quantile))
            if k >= num.shape[0]:
                continue
            below = cum[k - 1, c] if k > 0 else 0.0
            frac = (quantile - below) / max(cum[k, c] - below, 1e-300)
            out[c] = (k + frac) * cell
        return out

    num = phase_field.number.values
    gap = bottom(num[i]) - bottom(num[i0_])
    x = phase_field.x.values
    W = float(phase_field.attrs["width"])
    walls = (x < wall_fraction * W) | (x > (1 - wall_fraction) * W)
    centre = np.abs(x - 0.5 * W) <= 0.5 * centre_fraction * W
    out: dict[str, Any] = {"gap": gap, "x": x}
    for name, sel in (("walls", walls), ("centre", centre)):
        g = gap[sel & np.isfinite(gap)]
        if g.size < 2:
            raise ValueError(f"wall_fraction and centre_fraction leave fewer than 2 {name} columns")
        out[name] = float(g.mean())
        out[name + "_err"] = float(g.std(ddof=1) / math.sqrt(g.size))
    out["difference"] = out["centre"] - out["walls"]
    out["difference_err"] = math.hypot(out["centre_err"], out["walls_err"])
    return out


def settled_layer(phase_field: xr.Dataset, phase: float, *, threshold: float,
                  min_number: float = 0.5, wall_fraction: float = 0.15,
                  centre_fraction: float = 0.3) -> dict:
    """The layer of the bed already at rest on the base after the impact, at
    the walls and at the centre, at one phase of a
    :class:`dem.analysis.fields.PhaseVelocity` Dataset (fig 5.17's
    consolidation wave: "particles continue to collect on the base").

    In each column the velocity is taken relative to its lowest row (the
    bed's bottom, on the base once it has landed: check with
    :func:`bottom_gap`; any common reference, base or centre of mass, drops
    out). The settled layer reaches up to the lowest row from which every row
    above it, to the top of the bed (rows holding at least ``min_number``
    particle centres on average), still falls faster than ``threshold``
    relative to the bottom; a column in which no such row exists has settled
    through (the wave has passed).

    Parameters
    ----------
    phase_field : xarray.Dataset
        With ``vy``, ``number`` (phase, y, x) and a ``phase`` coordinate [rad].
    phase : float
        One of its phases [rad].
    threshold : float
        Speed [m/s] above which a row counts as still falling.
    min_number, wall_fraction, centre_fraction : float
        The bed's rows; the wall and centre columns (as :func:`bottom_gap`).

    Returns
    -------
    dict
        ``walls``, ``centre`` [m] (mean settled thickness over the region's
        columns) with ``_err`` (column spread / sqrt(n)), ``walls_fraction``,
        ``centre_fraction`` (of each column's bed thickness) with ``_err``,
        ``bed`` [m] (mean bed thickness), ``through`` (share of all columns
        settled through), ``settled`` per column.
    """
    if not isinstance(phase_field, xr.Dataset) or not {"vy", "number"} <= set(phase_field) \
            or "phase" not in phase_field.coords:
        raise ValueError("phase_field must be a PhaseVelocity Dataset (vy, number, phase)")
    threshold = check_real("threshold", threshold, low=0.0, low_open=True)
    min_number = check_real("min_number", min_number, low=0.0, low_open=True)
    wall_fraction = check_real("wall_fraction", wall_fraction, low=0.0, high=0.5, low_open=True)
    centre_fraction = check_real("centre_fraction", centre_fraction, low=0.0, high=1.0,
                                 low_open=True)
    phase = check_real("phase", phase)
    dd = np.abs(phase_field.phase.values - phase)
    i = int(np.argmin(dd))
    if dd[i] > 1e-6:
        raise ValueError(f"phase must be one of the Dataset's phases "
                         f"{list(phase_field.phase.values)}, got {phase}")
    cell = float(phase_field.attrs["cell_size"])
    vy, num = phase_field.vy.values[i], phase_field.number.values[i]
    nx = vy.shape[1]
    settled = np.full(nx, np.nan)
    bed = np.full(nx, np.nan)
    through = np.zeros(nx, bool)
    for c in range(nx):
        rows = np.nonzero((num[:, c] >= min_number) & np.isfinite(vy[:, c]))[0]
        if rows.size < 2:
            continue
        rows = rows[: int(np.argmax(np.diff(np.r_[rows, rows[-1] + 2]) > 1)) + 1]  # contiguous
        rel = vy[rows, c] - vy[rows[0], c]
        falling = rel < -threshold
        # the lowest row from which every row up to the top falls
        tail = np.flip(np.cumprod(np.flip(falling)).astype(bool))
        bed[c] = (rows[-1] + 1) * cell
        if tail.any():
            settled[c] = rows[int(np.argmax(tail))] * cell
        else:
            settled[c] = bed[c]
            through[c] = True
    x = phase_field.x.values
    W = float(phase_field.attrs["width"])
    regions = {"walls": (x < wall_fraction * W) | (x > (1 - wall_fraction) * W),
               "centre": np.abs(x - 0.5 * W) <= 0.5 * centre_fraction * W}
    out: dict[str, Any] = {"settled": settled, "x": x, "bed": float(np.nanmean(bed)),
                           "through": float(np.mean(through[np.isfinite(bed)]))}
    for name, sel in regions.items():
        ok = sel & np.isfinite(settled)
        if ok.sum() < 2:
            raise ValueError(f"wall_fraction and centre_fraction leave fewer than 2 {name} "
                             f"columns in the bed")
        s, fr = settled[ok], settled[ok] / bed[ok]
        out[name] = float(s.mean())
        out[name + "_err"] = float(s.std(ddof=1) / math.sqrt(s.size))
        out[name + "_fraction"] = float(fr.mean())
        out[name + "_fraction_err"] = float(fr.std(ddof=1) / math.sqrt(fr.size))
    return out
