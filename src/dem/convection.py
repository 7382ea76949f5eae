"""Side-wall convection measures from a long-term velocity field (thesis
ch. 5.2, figs 5.4-5.13): the convection cell centre height h, the boundary
layer width w at height h, the downward number flux j_d through w at h, the
flow w j_d, and least-squares fits of the vertical velocity profile to
(5.1) (cosh) and (5.2) (I_0).

Definitions (ch. 5.2, fig 5.4), for the cell next to one wall
----------------------------------------------------------------
* ``D(y, s)``: the net number of particles per cycle going *down* through the
  horizontal segment from the wall to a distance ``s`` from it at height
  ``y`` -- counted from the exact line crossings of
  :class:`dem.fields.LongTermVelocity` (the thesis counts the particles that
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
dimension: the accumulator's :meth:`~dem.fields.LongTermVelocity.blocks`
(cycle blocks), or the Datasets of several seeds joined with
``xarray.concat(..., dim="block")``. The central value is taken from the
pooled field (:func:`dem.fields.combine` for seeds) and the error is the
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

from bounceball._checks import check_real

from .fields import _check_blocks, _check_field

__all__ = ["downward_flow", "convection_cells", "vertical_profile", "horizontal_profile",
           "profile_cosh", "profile_bessel", "ProfileFit", "fit_profile", "fit_vertical_profile"]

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
        From :meth:`dem.fields.LongTermVelocity.dataset` (or pooled with
        :func:`dem.fields.combine`).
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
    return _cosh(x, v_c, B, x_c, centre)


def profile_bessel(x, v_c: float, B: float, x_c: float, centre: float) -> np.ndarray:
    """(5.2): ``v = v_c + B (1 - I_0((x - centre) / x_c))`` (the thesis's text
    calls I_0 "first-order"; the equation has the zeroth-order I_0)."""
    _check_model_args(x, v_c, B, x_c, centre)
    return _bessel(x, v_c, B, x_c, centre)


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
        ests = []
        for b in range(nb):
            pb = vertical_profile(blocks.isel(block=b), height, min_occupancy=min_occupancy)
            if np.count_nonzero(np.isfinite(pb.values)) >= 4:
                f = fit_profile(pb.x.values, pb.values, centre=centre, model=model)
                ests.append((f.v_c, f.B, f.x_c))
        if len(ests) >= 2:
            e = np.array(ests)
            se = e.std(axis=0, ddof=1) / math.sqrt(len(ests))
            fit.block_errors = {"v_c": float(se[0]), "B": float(se[1]), "x_c": float(se[2])}
    return fit
