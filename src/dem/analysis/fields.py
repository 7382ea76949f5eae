"""Coarse-grained fields of a vibrated bed on a grid of square cells (thesis
ch. 3.2, eqs 3.1-3.3; ch. 5): the long-term velocity, number density and
mass per cell, the flux through horizontal lines, the wall convection
indicator, phase-averaged instantaneous velocities and the free surface.

Frames and grid
---------------
Every field lives in the *container frame*: ``x`` from the left side wall
(0) to the right one (``width``), ``y`` up from the floor. A lab-frame
position becomes ``positions - base_offset`` (:func:`container_frame`; in a
periodic bed ``x`` is wrapped into [0, width)). The container is split into
square cells of side ``cell`` (:class:`Grid`), just larger than a particle
diameter as in the thesis: ``nx = floor(width / cell_size)`` columns tile
the width exactly, so the requested ``cell_size`` is rounded up to
``width / nx``; ``ny = ceil(height / cell)`` rows. Cell ``(j, i)`` holds the
particles whose centres satisfy ``floor(x / cell) = i`` and
``floor(y / cell) = j``. Centres outside the grid (fliers above
``height``) are counted (``samples_outside``) but not binned.

Long-term velocity (3.1)-(3.2)
------------------------------
At one fixed phase each cycle, the displacement of every particle since the
same phase of the previous cycle (minimum image across a periodic seam) is
mass-averaged over the particles of each cell (3.1) and the cell means are
averaged over the cycles in which the cell held a particle (3.2; the thesis
divides by C - 1, i.e. assumes every cell is always occupied, which holds in
the bulk). (3.1) does not say at which end of the displacement a particle is
counted in a cell; here ``bin_at="end"`` (default) counts it where it is at
cycle c, when the cycle's displacement is formed, ``"start"`` where it was
at c - 1, ``"midpoint"`` halfway. The accumulators also count, exactly, the
particles crossing each horizontal grid line per column (the thesis's way to
get the downward flux j_d, ch. 5.2): the signed crossings through a whole
line sum to the change in the number below it, so they conserve mass.

Streaming: :class:`LongTermVelocity`, :class:`PhaseVelocity` and
:class:`SurfaceProfile` are observers for ``Simulation.run(observers=...)``
that keep running sums only (memory independent of the number of cycles;
``LongTermVelocity`` optionally keeps one set of sums per block of cycles
for uncertainties). Each also has a plain-array ``add`` method, and the pure
functions (:func:`bin_displacements`, :func:`line_crossings`,
:func:`cell_velocity`, :func:`surface_height`) work on arrays alone.

Fields come back as :class:`xarray.Dataset` objects with cell coordinates in
metres and a ``units`` attribute on every variable; :func:`save_field` and
:func:`load_field` write and read netCDF (netCDF3 via scipy, no extra
library). The ch. 5.2 convection measures built on these fields are in
:mod:`dem.analysis.convection`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import xarray as xr

from bounceball.validation import check_int, check_real

from ..constants import TWO_PI

from .._resumable import Resumable

__all__ = ["Grid", "container_frame", "displacement", "bin_displacements", "line_crossings",
           "cell_velocity", "surface_height", "LongTermVelocity", "long_term_velocity",
           "combine", "wall_convection", "WallConvection", "CONVECTION_FLOOR", "MOUND_FLOOR",
           "PhaseVelocity", "SurfaceProfile",
           "mound", "save_field", "load_field"]

BIN_AT = ("end", "start", "midpoint")
#: Delta y_w (3.3) [d/cycle] a downflow at the walls must exceed to count as
#: side-wall convection. A settled bed that never leaves the base (Gamma <= 1)
#: still creeps by up to 7e-4 d/cycle (the Table 3.1 bed, 40 cycles:
#: ``fig_dem_waves.py --plan three_seed``), with a block error so small that
#: the creep alone passes a test against the error; convection runs at 0.01-0.1
#: d/cycle (thesis ch. 5; ``fig_dem_ch5.py``).
CONVECTION_FLOOR = 1e-3
#: Mound height [d] (centre minus walls) a mound must exceed. A settled bed's
#: surface next to a wall is ordered by the wall and sits 0.07-0.09 d lower
#: than the centre with no motion at all (the same runs); the thesis's mound
#: (fig 5.1) is a few d high.
MOUND_FLOOR = 0.5


# --------------------------------------------------------------------------- input checks
def _as_points(name: str, value, n: int | None = None) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a numeric array of shape (N, 2), "
                         f"got {type(value).__name__}") from None
    if arr.ndim != 2 or arr.shape[1] != 2 or arr.shape[0] < 1:
        raise ValueError(f"{name} must have shape (N, 2) with N >= 1, got {arr.shape}")
    if n is not None and arr.shape[0] != n:
        raise ValueError(f"{name} must have shape ({n}, 2) like the other arrays, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite (no NaN or inf)")
    return arr


def _as_positive(name: str, value, n: int) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a numeric array of shape ({n},)") from None
    if arr.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},) (one per particle), got {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"{name} must be finite and > 0")
    return arr


def _check_phase(name: str, value) -> float:
    return check_real(name, value, low=0.0, high=TWO_PI, high_open=True)


def _profile_sample(profile: xr.Dataset, phase) -> int:
    """Index of the sample of a surface profile taken at ``phase`` [rad] (the
    first when ``phase`` is None); ``ValueError`` unless it is one of them."""
    if phase is None:
        return 0
    return _phase_slot(profile.phase.values, _check_phase("phase", phase), "phase",
                       "the profile's")


def _phase_slot(phases, phase: float, name: str, owner: str) -> int:
    """Index of ``phase`` among the recorded ``phases`` (to 1e-6);
    ``ValueError`` naming ``name`` and listing ``owner``'s phases otherwise."""
    d = np.abs(np.asarray(phases) - phase)
    s = int(np.argmin(d))
    if d[s] > 1e-6:
        raise ValueError(f"{name} must be one of {owner} phases {list(phases)}, got {phase}")
    return s


def _check_phases(name: str, values) -> tuple:
    try:
        vals = [float(v) for v in np.atleast_1d(np.asarray(values, dtype=float))]
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a sequence of phases in [0, 2 pi) rad, got {values!r}") from None
    if not vals:
        raise ValueError(f"{name} must hold at least one phase in [0, 2 pi) rad")
    for v in vals:
        _check_phase(name, v)
    return tuple(vals)


def _check_choice(name: str, value, allowed) -> str:
    if value not in allowed:
        raise ValueError(f"{name} must be one of {list(allowed)}, got {value!r}")
    return value


def _check_optional_int(name: str, value, low: int):
    return None if value is None else check_int(name, value, low)


# --------------------------------------------------------------------------- grid
MAX_CELLS = 10_000_000
"""Most cells a :class:`Grid` may have (the accumulators keep about 16 float
arrays of them: 1.3 GB at the limit)."""


@dataclass(frozen=True)
class Grid:
    """Square cells over the container (container frame, SI).

    Parameters
    ----------
    width : float
        Container width W [m]; columns tile [0, W] exactly.
    height : float
        Height [m] the rows must cover from the floor (rounded up to whole cells).
    cell_size : float
        Smallest acceptable cell side [m]; the side used, :attr:`cell`, is
        ``width / floor(width / cell_size)`` (thesis: just larger than a
        particle diameter).
    periodic : bool
        Laterally periodic bed (x wraps, displacements use the minimum image).
    """

    width: float
    height: float
    cell_size: float
    periodic: bool = False

    def __post_init__(self):
        check_real("width", self.width, low=0.0, low_open=True)
        check_real("cell_size", self.cell_size, low=0.0, high=self.width, low_open=True)
        check_real("height", self.height, low=0.0, low_open=True)
        if not isinstance(self.periodic, (bool, np.bool_)):
            raise ValueError(f"periodic must be True or False, got {self.periodic!r}")
        cells = self.nx * self.ny
        if cells > MAX_CELLS:
            raise ValueError(f"cell_size = {self.cell_size:g} m gives {self.nx} x {self.ny} = "
                             f"{cells:.3g} cells over width = {self.width:g} m and height = "
                             f"{self.height:g} m; at most {MAX_CELLS:.0e} cells (an accumulator "
                             f"keeps about 16 arrays of them): raise cell_size or lower height")

    @classmethod
    def for_simulation(cls, sim, cell_size: float | None = None,
                       height: float | None = None) -> "Grid":
        """The grid of a :class:`dem.Simulation`'s container.

        ``cell_size`` defaults to the largest particle diameter ``d_max``;
        ``height`` to twice the current top of the bed above the floor.
        """
        sc = sim.scene
        if cell_size is None:
            cell_size = sc.d_max
        if height is None:
            pos = container_frame(sim.positions, sim.base_offset, sc.width, sc.periodic)
            height = 2.0 * float(np.max(pos[:, 1] + sim.radii))
        return cls(float(sc.width), float(height), float(cell_size), bool(sc.periodic))

    @property
    def nx(self) -> int:
        return max(1, int(math.floor(self.width / self.cell_size * (1 + 1e-12))))

    @property
    def cell(self) -> float:
        """Side of the square cells actually used [m]."""
        return self.width / self.nx

    @property
    def ny(self) -> int:
        return max(1, int(math.ceil(self.height / self.cell * (1 - 1e-12))))

    @property
    def x(self) -> np.ndarray:
        """Column centres [m]."""
        return (np.arange(self.nx) + 0.5) * self.cell

    @property
    def y(self) -> np.ndarray:
        """Row centres [m] above the floor."""
        return (np.arange(self.ny) + 0.5) * self.cell

    @property
    def y_edges(self) -> np.ndarray:
        """Horizontal grid lines ``k * cell``, k = 0 .. ny [m]."""
        return np.arange(self.ny + 1) * self.cell

    def wrap(self, x: np.ndarray) -> np.ndarray:
        """x wrapped into [0, width) if periodic (unchanged otherwise)."""
        if not self.periodic:
            return x
        w = x - self.width * np.floor(x / self.width)
        return np.where(w >= self.width, 0.0, w)

    def column(self, x: np.ndarray) -> np.ndarray:
        """Column index ``floor(x / cell)`` (wrapped if periodic; may be out of range)."""
        i = np.floor(self.wrap(x) / self.cell).astype(np.int64)
        if self.periodic:
            i = np.minimum(i, self.nx - 1)
        return i

    def row(self, y: np.ndarray) -> np.ndarray:
        """Row index ``floor(y / cell)`` (may be out of range)."""
        return np.floor(y / self.cell).astype(np.int64)

    def cells(self, points: np.ndarray):
        """Flat cell index ``j * nx + i`` of each point and the mask of points inside."""
        i = self.column(points[:, 0])
        j = self.row(points[:, 1])
        inside = (i >= 0) & (i < self.nx) & (j >= 0) & (j < self.ny)
        return j * self.nx + i, inside

    def coords(self) -> dict:
        return {"x": ("x", self.x, {"units": "m", "long_name": "cell centre, from the left wall"}),
                "y": ("y", self.y, {"units": "m", "long_name": "cell centre, above the floor"})}

    def attrs(self) -> dict:
        return {"width": self.width, "height": self.ny * self.cell, "cell_size": self.cell,
                "periodic": int(self.periodic)}

    @classmethod
    def from_attrs(cls, attrs) -> "Grid":
        """The grid a field was computed on (from its ``attrs``)."""
        return cls(float(attrs["width"]), float(attrs["height"]), float(attrs["cell_size"]),
                   bool(int(attrs["periodic"])))


# --------------------------------------------------------------------------- pure functions
def container_frame(positions, base_offset, width: float | None = None,
                    periodic: bool = False) -> np.ndarray:
    """Lab-frame centres (N, 2) [m] in the container frame: ``positions -
    base_offset``, with x wrapped into [0, width) when ``periodic``."""
    p = _as_points("positions", positions)
    off = np.asarray(base_offset, dtype=float)
    if off.shape != (2,) or not np.all(np.isfinite(off)):
        raise ValueError(f"base_offset must be a finite (x, y) pair [m], got {base_offset!r}")
    p = p - off
    if periodic:
        w = _periodic_width(width)
        p[:, 0] -= w * np.floor(p[:, 0] / w)
        p[p[:, 0] >= w, 0] = 0.0
    return p


def displacement(before, after, width: float | None = None, periodic: bool = False) -> np.ndarray:
    """``after - before`` (N, 2) [m]; across a periodic seam the minimum image
    in x (a particle is assumed to move less than half the width per cycle)."""
    a = _as_points("before", before)
    b = _as_points("after", after, a.shape[0])
    d = b - a
    if periodic:
        w = _periodic_width(width)
        d[:, 0] -= w * np.round(d[:, 0] / w)
    return d


def _periodic_width(width) -> float:
    """The period [m] of a periodic bed: ``width``, which must be given (> 0)."""
    if width is None:
        raise ValueError("width must be given for a periodic bed")
    return check_real("width", width, low=0.0, low_open=True)


def _binning_points(grid: Grid, before, after, d, bin_at):
    if bin_at == "end":
        return after
    if bin_at == "start":
        return before
    mid = before + 0.5 * d
    mid[:, 0] = grid.wrap(mid[:, 0])
    return mid


def bin_displacements(before, after, masses, grid: Grid, *, bin_at: str = "end") -> dict:
    """One cycle of (3.1): the displacements from ``before`` to ``after`` (the
    same phase one cycle apart, container frame) summed per cell.

    Returns
    -------
    dict of arrays (ny, nx)
        ``mass`` and ``number`` of the particles binned in each cell,
        ``mass_dx``/``mass_dy`` (sums of m dx, m dy) [kg m], ``dx``/``dy``
        (sums of dx, dy) [m], the cell means ``u``/``v`` = (3.1) [m] (NaN in
        empty cells) and ``outside`` (particles not on the grid).
    """
    if not isinstance(grid, Grid):
        raise ValueError(f"grid must be a dem.analysis.fields.Grid, got {type(grid).__name__}")
    _check_choice("bin_at", bin_at, BIN_AT)
    a = _as_points("before", before)
    b = _as_points("after", after, a.shape[0])
    m = _as_positive("masses", masses, a.shape[0])
    d = displacement(a, b, grid.width, grid.periodic)
    p = _binning_points(grid, a, b, d, bin_at)
    (mass, number, mass_dx, mass_dy, dx, dy), outside = _cell_sums(grid, p, m, d, plain=True)
    return {"mass": mass, "number": number, "mass_dx": mass_dx, "mass_dy": mass_dy, "dx": dx,
            "dy": dy, "outside": outside, "u": _mass_mean(mass_dx, mass),
            "v": _mass_mean(mass_dy, mass)}


def _cell_sums(grid: Grid, points, masses, values, *, plain: bool = False) -> tuple:
    """The particles at ``points`` binned on ``grid``'s cells: per cell (ny, nx)
    the mass, the number and the mass-weighted sums of both components of
    ``values`` (N, 2) (the sums of (3.1), of :func:`cell_velocity`), with
    ``plain`` also their unweighted sums; and the number off the grid.
    Returns ``(list of arrays, outside)``."""
    flat, inside = grid.cells(points)
    flat, m_in, w_in = flat[inside], masses[inside], values[inside]
    n_cells = grid.nx * grid.ny
    shape = (grid.ny, grid.nx)

    def total(w):
        return np.bincount(flat, weights=w, minlength=n_cells).reshape(shape)

    sums = [total(m_in), total(None).astype(float), total(m_in * w_in[:, 0]),
            total(m_in * w_in[:, 1])]
    if plain:
        sums += [total(w_in[:, 0]), total(w_in[:, 1])]
    return sums, int(np.count_nonzero(~inside))


def _mass_mean(mass_sum, mass) -> np.ndarray:
    """A cell mean from its mass-weighted sum (NaN in empty cells)."""
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(mass > 0, mass_sum / mass, np.nan)


def line_crossings(before, after, masses, grid: Grid):
    """Signed crossings of the horizontal grid lines ``y_k = k cell`` (k = 0 ..
    ny) between ``before`` and ``after``, per column.

    A particle is *below* line k when its row index ``floor(y / cell)`` is
    below k. Moving along the straight displacement (minimum image), it
    crosses each line between its start and end rows once, at the x where
    the segment meets the line; an upward crossing counts +1, a downward one
    -1, in the column of that x (wrapped if periodic; with walls a crossing
    outside [0, W), impossible for particles inside the box, is dropped).

    Returns
    -------
    number, mass : arrays (ny + 1, nx)
        Net upward crossings and the mass they carry [kg]. Summed over the
        columns, line k gives exactly (number or mass below it before) -
        (below it after): mass conservation.
    """
    if not isinstance(grid, Grid):
        raise ValueError(f"grid must be a dem.analysis.fields.Grid, got {type(grid).__name__}")
    a = _as_points("before", before)
    b = _as_points("after", after, a.shape[0])
    m = _as_positive("masses", masses, a.shape[0])
    d = displacement(a, b, grid.width, grid.periodic)
    k0 = grid.row(a[:, 1])
    k1 = grid.row(b[:, 1])
    nlines = np.abs(k1 - k0)
    moved = np.nonzero(nlines)[0]
    shape = (grid.ny + 1, grid.nx)
    if moved.size == 0:
        return np.zeros(shape), np.zeros(shape)
    n_per = nlines[moved]
    rep = np.repeat(moved, n_per)
    first = np.repeat(np.cumsum(n_per) - n_per, n_per)
    k = np.minimum(k0, k1)[rep] + 1 + (np.arange(rep.size) - first)
    sign = np.sign(k1 - k0)[rep].astype(float)
    y_line = k * grid.cell
    t = (y_line - a[rep, 1]) / d[rep, 1]
    x = grid.wrap(a[rep, 0] + t * d[rep, 0])
    i = grid.column(x)
    keep = (k >= 0) & (k <= grid.ny) & (i >= 0) & (i < grid.nx)
    flat = k[keep] * grid.nx + i[keep]
    size = shape[0] * shape[1]
    number = np.bincount(flat, weights=sign[keep], minlength=size).reshape(shape)
    mass = np.bincount(flat, weights=(sign * m[rep])[keep], minlength=size).reshape(shape)
    return number, mass


def cell_velocity(positions, velocities, masses, grid: Grid, reference=(0.0, 0.0)) -> dict:
    """Mass-weighted sums of the velocity relative to ``reference`` per cell
    (one sample; container-frame positions).

    Returns
    -------
    dict of arrays (ny, nx)
        ``mass`` [kg], ``number``, ``mass_vx``/``mass_vy`` [kg m/s], the
        means ``vx``/``vy`` [m/s] (NaN in empty cells) and ``outside``.
    """
    if not isinstance(grid, Grid):
        raise ValueError(f"grid must be a dem.analysis.fields.Grid, got {type(grid).__name__}")
    p = _as_points("positions", positions)
    v = _as_points("velocities", velocities, p.shape[0])
    m = _as_positive("masses", masses, p.shape[0])
    ref = np.asarray(reference, dtype=float)
    if ref.shape != (2,) or not np.all(np.isfinite(ref)):
        raise ValueError(f"reference must be a finite (vx, vy) pair [m/s], got {reference!r}")
    (mass, number, mass_vx, mass_vy), outside = _cell_sums(grid, p, m, v - ref)
    return {"mass": mass, "number": number, "mass_vx": mass_vx, "mass_vy": mass_vy,
            "outside": outside, "vx": _mass_mean(mass_vx, mass), "vy": _mass_mean(mass_vy, mass)}


SURFACE_METHODS = ("top", "density")


def surface_height(positions, radii, grid: Grid, *, method: str = "top", n_top: int = 1,
                   threshold: float = 0.4, window: int = 3) -> np.ndarray:
    """Free-surface height above the floor per grid column (one sample) [m].

    Parameters
    ----------
    positions : array (N, 2)
        Centres in the container frame [m].
    radii : array (N,)
        [m].
    method : ``"top"`` or ``"density"``
        ``"top"``: the mean top ``y + r`` of the ``n_top`` highest particles
        whose centres are in the column (all heights, above the grid too).
        ``"density"``: the solid area fraction ``sum(pi r^2) / cell^2`` of
        the column's cells, smoothed by a running mean over ``window`` rows;
        the surface is where it last falls below ``threshold`` going up
        (linear between row centres; capped at the grid top).
        An empty column has height 0 (bare floor).
    """
    if not isinstance(grid, Grid):
        raise ValueError(f"grid must be a dem.analysis.fields.Grid, got {type(grid).__name__}")
    _check_choice("method", method, SURFACE_METHODS)
    n_top = check_int("n_top", n_top, 1)
    threshold = check_real("threshold", threshold, low=0.0, high=1.0, low_open=True)
    window = check_int("window", window, 1)
    if window % 2 == 0:
        raise ValueError(f"window must be an odd number of rows, got {window}")
    p = _as_points("positions", positions)
    r = _as_positive("radii", radii, p.shape[0])
    col = grid.column(p[:, 0])
    ok = (col >= 0) & (col < grid.nx)
    h = np.zeros(grid.nx)
    if method == "top":
        col, top = col[ok], (p[:, 1] + r)[ok]
        if col.size == 0:
            return h
        order = np.lexsort((-top, col))
        col_s, top_s = col[order], top[order]
        starts = np.searchsorted(col_s, np.arange(grid.nx))
        rank = np.arange(col_s.size) - starts[col_s]
        sel = rank < n_top
        sums = np.bincount(col_s[sel], weights=top_s[sel], minlength=grid.nx)
        counts = np.bincount(col_s[sel], minlength=grid.nx)
        filled = counts > 0
        h[filled] = sums[filled] / counts[filled]
        return h
    flat, inside = grid.cells(p)
    area = np.bincount(flat[inside], weights=(math.pi * r * r)[inside],
                       minlength=grid.nx * grid.ny).reshape(grid.ny, grid.nx) / grid.cell ** 2
    if window > 1:
        c = np.cumsum(np.vstack([np.zeros((1, grid.nx)), area]), axis=0)
        half = window // 2
        lo = np.clip(np.arange(grid.ny) - half, 0, grid.ny)
        hi = np.clip(np.arange(grid.ny) + half + 1, 0, grid.ny)
        area = (c[hi] - c[lo]) / window
    dense = area >= threshold
    yc = grid.y
    for i in range(grid.nx):
        rows = np.nonzero(dense[:, i])[0]
        if rows.size == 0:
            continue
        j = rows[-1]
        if j == grid.ny - 1:
            h[i] = grid.ny * grid.cell
            continue
        f0, f1 = area[j, i], area[j + 1, i]
        h[i] = yc[j] + grid.cell * (f0 - threshold) / (f0 - f1)
    return h


# --------------------------------------------------------------------------- helpers for observers
def _sample_index(phase: float, samples_per_cycle: int) -> int:
    return int(round(phase / TWO_PI * samples_per_cycle)) % samples_per_cycle


def _cycle_of(sim, k: int) -> int:
    """Cycle number of the current sample (the sample at phase index k of cycle c
    is taken at t f = c + k / S)."""
    return int(round(sim.time * sim.scene.frequency - k / sim.samples_per_cycle))


def _base_velocity(sim) -> np.ndarray:
    """Container velocity (x, y) [m/s] at the current instant."""
    sc = sim.scene
    w = TWO_PI * sc.frequency
    c = w * math.cos(w * sim.time)
    return np.array([sc.amplitude_h * c, sc.amplitude * c])


def _scene_attrs(sim) -> dict:
    sc = sim.scene
    return {"d_mean": float(sc.d_mean), "frequency": float(sc.frequency),
            "gamma": float(sc.gamma), "scene": str(sc.name)}


# --------------------------------------------------------------------------- long-term velocity
class _Sums:
    """Running sums of the long-term velocity over some cycles."""

    def __init__(self, grid: Grid):
        shape = (grid.ny, grid.nx)
        self.cycles = 0
        self.first_cycle = -1
        self.last_cycle = -1
        self.u = np.zeros(shape)
        self.v = np.zeros(shape)
        self.uu = np.zeros(shape)
        self.vv = np.zeros(shape)
        self.occupied = np.zeros(shape, dtype=np.int64)
        self.number = np.zeros(shape)
        self.mass = np.zeros(shape)
        self.dx = np.zeros(shape)
        self.dy = np.zeros(shape)
        self.mass_dx = np.zeros(shape)
        self.mass_dy = np.zeros(shape)
        self.cross_n = np.zeros((grid.ny + 1, grid.nx))
        self.cross_m = np.zeros((grid.ny + 1, grid.nx))
        self.outside = 0

    def add(self, b: dict, cn, cm, cycle):
        occ = b["mass"] > 0
        u = np.where(occ, b["u"], 0.0)
        v = np.where(occ, b["v"], 0.0)
        self.u += u
        self.v += v
        self.uu += u * u
        self.vv += v * v
        self.occupied += occ
        for k in ("number", "mass", "dx", "dy", "mass_dx", "mass_dy"):
            getattr(self, k).__iadd__(b[k])
        self.cross_n += cn
        self.cross_m += cm
        self.outside += b["outside"]
        self.cycles += 1
        c = -1 if cycle is None else int(cycle)
        if self.cycles == 1:
            self.first_cycle = c
        self.last_cycle = c


def _ltv_dataset(grid: Grid, s: _Sums, attrs: dict) -> xr.Dataset:
    C = s.cycles
    occ = s.occupied
    with np.errstate(invalid="ignore", divide="ignore"):
        u = np.where(occ > 0, s.u / occ, np.nan)
        v = np.where(occ > 0, s.v / occ, np.nan)
        u_var = np.where(occ > 0, np.maximum(s.uu / occ - u * u, 0.0), np.nan)
        v_var = np.where(occ > 0, np.maximum(s.vv / occ - v * v, 0.0), np.nan)
    A = grid.cell ** 2
    yx = ("y", "x")
    data = {
        "u": (yx, u, {"units": "m/cycle", "long_name": "long-term velocity x (mean displacement "
                      "per cycle, eqs 3.1-3.2)"}),
        "v": (yx, v, {"units": "m/cycle", "long_name": "long-term velocity y (eqs 3.1-3.2)"}),
        "u_var": (yx, u_var, {"units": "m^2/cycle^2", "long_name": "cycle-to-cycle variance of "
                              "the cell's (3.1) x displacement"}),
        "v_var": (yx, v_var, {"units": "m^2/cycle^2", "long_name": "cycle-to-cycle variance of "
                              "the cell's (3.1) y displacement"}),
        "occupied": (yx, occ.astype(np.int32), {"units": "cycles", "long_name":
                                                "cycles in which the cell held a particle"}),
        "number": (yx, s.number / C, {"units": "1", "long_name": "mean number of particle "
                                      "centres in the cell"}),
        "number_density": (yx, s.number / C / A, {"units": "1/m^2",
                                                  "long_name": "mean number per area"}),
        "mass": (yx, s.mass / C, {"units": "kg", "long_name": "mean mass in the cell"}),
        "number_flux_x": (yx, s.dx / C / A, {"units": "1/(m cycle)", "long_name":
                                             "number flux density x (sum of dx per area per cycle)"}),
        "number_flux_y": (yx, s.dy / C / A, {"units": "1/(m cycle)", "long_name":
                                             "number flux density y"}),
        "mass_flux_x": (yx, s.mass_dx / C / A, {"units": "kg/(m cycle)",
                                                "long_name": "mass flux density x"}),
        "mass_flux_y": (yx, s.mass_dy / C / A, {"units": "kg/(m cycle)",
                                                "long_name": "mass flux density y"}),
        "crossings": (("y_edge", "x"), s.cross_n / C, {
            "units": "1/cycle", "long_name": "net particles crossing the line y_edge upward per "
            "cycle within the column"}),
        "mass_crossings": (("y_edge", "x"), s.cross_m / C, {
            "units": "kg/cycle", "long_name": "net mass crossing the line y_edge upward per cycle "
            "within the column"}),
        "n_cycles": ((), np.int32(C), {"units": "cycles", "long_name": "displacements averaged (C - 1)"}),
        "first_cycle": ((), np.int32(s.first_cycle), {"units": "cycle",
                                                     "long_name": "cycle c of the first displacement"}),
        "last_cycle": ((), np.int32(s.last_cycle), {"units": "cycle",
                                                   "long_name": "cycle c of the last displacement"}),
    }
    coords = grid.coords()
    coords["y_edge"] = ("y_edge", grid.y_edges, {"units": "m", "long_name": "horizontal grid line"})
    a = {"kind": "long_term_velocity", "equations": "3.1-3.2", **grid.attrs(),
         "samples_outside": int(s.outside)}
    a.update(attrs)
    return xr.Dataset(data, coords=coords, attrs=a)


class LongTermVelocity(Resumable):
    """Streaming long-term velocity (3.1)-(3.2), number density, mass and line
    crossings per cell; an observer for ``Simulation.run(observers=[...])``.

    Parameters
    ----------
    grid : Grid
        The cells (see :meth:`for_simulation`).
    phase : float
        Drive phase [rad] in [0, 2 pi) at which positions are compared each
        cycle; as an observer it is rounded to the simulation's sample grid
        ``2 pi k / samples_per_cycle`` (the phase used is in ``attrs``).
    bin_at : ``"end"``, ``"start"`` or ``"midpoint"``
        Which end of a cycle's displacement places the particle in a cell
        (module notes; the thesis does not say).
    start_cycle : int
        First cycle c whose positions are recorded (skip the transient); the
        first displacement is c -> c + 1.
    block_cycles : int, optional
        Also keep the sums of each block of this many displacements
        (:meth:`blocks`, for uncertainties); memory then grows by one set of
        grid arrays per block. Without it memory is independent of the
        number of cycles.
    period_cycles : int
        Cycles between the compared positions (default 1, eq. 3.1). A bed
        whose motion repeats every k cycles (period doubling, f/2 waves:
        k = 2) is at a different place at the phase of consecutive cycles,
        and one-cycle displacements binned at one end show that alternation
        as a large spurious flow; with ``period_cycles = k`` positions are
        compared k cycles apart (cycles ``start_cycle``, ``start_cycle + k``,
        ...) and every displacement, flux and crossing count is divided by
        k, so the fields stay per cycle.
    attrs : dict, optional
        Extra metadata for the Datasets (as an observer the scene's
        ``d_mean``, ``frequency``, ``gamma`` and name are added).

    Notes
    -----
    If a cycle is missed (the observer not called at the phase in some
    cycle), no displacement is formed across the gap (``attrs["gaps"]``).
    """

    _CONFIG = ("grid", "phase", "bin_at", "start_cycle", "block_cycles", "period_cycles")
    _NESTED = {"Grid": Grid, "_Sums": _Sums}

    def __init__(self, grid: Grid, phase: float = 0.0, *, bin_at: str = "end",
                 start_cycle: int = 0, block_cycles: int | None = None, period_cycles: int = 1,
                 attrs: dict | None = None):
        if not isinstance(grid, Grid):
            raise ValueError(f"grid must be a dem.analysis.fields.Grid, got {type(grid).__name__}")
        self.grid = grid
        self.phase = _check_phase("phase", phase)
        self.bin_at = _check_choice("bin_at", bin_at, BIN_AT)
        self.start_cycle = check_int("start_cycle", start_cycle, 0)
        self.block_cycles = _check_optional_int("block_cycles", block_cycles, 1)
        self.period_cycles = check_int("period_cycles", period_cycles, 1)
        self.attrs = dict(attrs or {})
        self._total = _Sums(grid)
        self._current = _Sums(grid) if self.block_cycles else None
        self._blocks: list = []
        self._prev: np.ndarray | None = None
        self._prev_cycle: int | None = None
        self._masses: np.ndarray | None = None
        self.gaps = 0
        self._phase_used = self.phase
        self._k: int | None = None

    @classmethod
    def for_simulation(cls, sim, phase: float = 0.0, *, cell_size: float | None = None,
                       height: float | None = None, **kw) -> "LongTermVelocity":
        """An accumulator on :meth:`Grid.for_simulation` of ``sim``."""
        return cls(Grid.for_simulation(sim, cell_size, height), phase, **kw)

    # -- observer
    def __call__(self, sim) -> None:
        S = sim.samples_per_cycle
        if self._k is None:
            self._k = _sample_index(self.phase, S)
            self._phase_used = TWO_PI * self._k / S
            self.attrs = {**_scene_attrs(sim), **self.attrs}
        if _sample_index(sim.phase, S) != self._k:
            return
        cycle = _cycle_of(sim, self._k)
        if cycle < self.start_cycle or (cycle - self.start_cycle) % self.period_cycles:
            return
        g = self.grid
        self.add(container_frame(sim.positions, sim.base_offset, g.width, g.periodic),
                 sim.masses, cycle=cycle)

    # -- plain arrays
    def add(self, positions, masses, *, cycle: int | None = None) -> None:
        """Record the container-frame ``positions`` (N, 2) [m] at the phase of
        cycle ``cycle`` (default: ``period_cycles`` after the last); from the
        second call on, the displacement since the previous call joins the
        sums."""
        p = _as_points("positions", positions)
        m = _as_positive("masses", masses, p.shape[0])
        if cycle is not None:
            cycle = check_int("cycle", cycle, 0)
        if self._prev is not None and self._prev.shape != p.shape:
            raise ValueError(f"positions must keep the shape {self._prev.shape} of the earlier "
                             f"calls, got {p.shape}")
        prev, prev_cycle = self._prev, self._prev_cycle
        self._prev = p.copy()
        self._prev_cycle = cycle
        self._masses = m
        if prev is None:
            return
        if cycle is not None and prev_cycle is not None and cycle != prev_cycle + self.period_cycles:
            self.gaps += 1
            return
        self.add_pair(prev, p, m, cycle=cycle)

    def add_pair(self, before, after, masses, *, cycle: int | None = None) -> None:
        """Add one displacement from ``before`` to ``after`` (container frame,
        the same phase ``period_cycles`` apart; divided by ``period_cycles``)
        without touching the stored previous positions (for offline or
        synthetic data)."""
        b = bin_displacements(before, after, masses, self.grid, bin_at=self.bin_at)
        cn, cm = line_crossings(before, after, masses, self.grid)
        k = self.period_cycles
        if k != 1:
            for name in ("u", "v", "dx", "dy", "mass_dx", "mass_dy"):
                b[name] = b[name] / k
            cn, cm = cn / k, cm / k
        self._total.add(b, cn, cm, cycle)
        if self._current is not None:
            self._current.add(b, cn, cm, cycle)
            if self._current.cycles == self.block_cycles:
                self._blocks.append(self._current)
                self._current = _Sums(self.grid)

    @property
    def n_cycles(self) -> int:
        """Displacements accumulated so far."""
        return self._total.cycles

    def _attrs(self) -> dict:
        return {"phase": self._phase_used, "phase_requested": self.phase, "bin_at": self.bin_at,
                "start_cycle": self.start_cycle, "period_cycles": self.period_cycles,
                "gaps": self.gaps, **self.attrs}

    def dataset(self) -> xr.Dataset:
        """The fields over all cycles so far (dims ``y``, ``x``; ``y_edge`` for
        the crossings). Empty cells have NaN velocities."""
        if self._total.cycles < 1:
            raise ValueError("the long-term velocity needs at least two samples at the phase "
                             "(one displacement); none recorded yet")
        return _ltv_dataset(self.grid, self._total, self._attrs())

    def blocks(self) -> xr.Dataset:
        """The fields of each complete block of ``block_cycles`` displacements,
        stacked along a ``block`` dimension (for :func:`combine` and the
        uncertainties of :mod:`dem.analysis.convection`)."""
        if self.block_cycles is None:
            raise ValueError("block_cycles must be set on the accumulator to keep blocks")
        if not self._blocks:
            raise ValueError(f"no complete block of block_cycles = {self.block_cycles} "
                             f"displacements yet ({self._current.cycles} so far)")  # type: ignore[union-attr]
        parts = [_ltv_dataset(self.grid, s, self._attrs()) for s in self._blocks]
        out = xr.concat(parts, dim="block", data_vars="all", coords="minimal",
                        compat="override", join="override", combine_attrs="override")
        return out.assign_coords(block=np.arange(len(parts)))


def long_term_velocity(positions, masses, grid: Grid, *, bin_at: str = "end",
                       block_cycles: int | None = None, attrs: dict | None = None):
    """(3.1)-(3.2) from positions at one phase in consecutive cycles.

    Parameters
    ----------
    positions : sequence of arrays (N, 2) or array (C, N, 2)
        Container-frame centres [m] at the same phase of C >= 2 consecutive cycles.
    masses : array (N,)
        [kg].

    Returns
    -------
    xarray.Dataset, or (Dataset, blocks Dataset) if ``block_cycles`` is given.
    """
    acc = LongTermVelocity(grid, bin_at=bin_at, block_cycles=block_cycles, attrs=attrs)
    frames = list(positions)
    if len(frames) < 2:
        raise ValueError(f"positions must hold at least 2 cycles, got {len(frames)}")
    for f in frames:
        acc.add(f, masses)
    ds = acc.dataset()
    return (ds, acc.blocks()) if block_cycles else ds


def combine(fields, dim: str = "block") -> xr.Dataset:
    """Pool long-term velocity Datasets of separate blocks or seeds into one,
    exactly as if accumulated together (cell means weighted by their
    occupied cycles, densities and fluxes by their cycles).

    ``fields`` is a Dataset with dimension ``dim`` or a sequence of Datasets
    on the same grid.
    """
    if not isinstance(fields, xr.Dataset):
        fields = list(fields)
        if not fields or not all(isinstance(f, xr.Dataset) for f in fields):
            raise ValueError("fields must be a Dataset or a non-empty sequence of Datasets")
        for i, f in enumerate(fields[1:], 1):
            for c in ("x", "y"):
                a, b = fields[0].get(c), f.get(c)
                if a is None or b is None or a.shape != b.shape \
                        or not np.allclose(a, b, rtol=1e-12, atol=0.0):
                    def size(d):
                        return "none" if d is None else str(d.size)
                    raise ValueError(f"fields must share one grid: fields[{i}] has "
                                     f"{size(b)} cells along {c} and fields[0] {size(a)} (or "
                                     f"the cell centres differ); pool fields of one Grid")
        fields = xr.concat(fields, dim=dim, data_vars="all", coords="minimal",
                           compat="override", join="override", combine_attrs="override")
    if dim not in fields.dims:
        raise ValueError(f"dim must be a dimension of fields, got {dim!r} (dims {list(fields.dims)})")
    if fields.attrs.get("kind") != "long_term_velocity":
        raise ValueError("fields must be long-term velocity Datasets")
    f = fields
    occ = f.occupied.astype(float)
    occ_t = occ.sum(dim)
    C = f.n_cycles.astype(float)
    C_t = C.sum(dim)
    out = {}
    with np.errstate(invalid="ignore", divide="ignore"):
        for c in ("u", "v"):
            mean = (f[c].fillna(0) * occ).sum(dim) / occ_t
            second = ((f[c + "_var"].fillna(0) + f[c].fillna(0) ** 2) * occ).sum(dim) / occ_t
            out[c] = mean.where(occ_t > 0)
            out[c + "_var"] = np.maximum(second - mean ** 2, 0.0).where(occ_t > 0)
    out["occupied"] = occ_t.astype(np.int32)
    for c in ("number", "number_density", "mass", "number_flux_x", "number_flux_y",
              "mass_flux_x", "mass_flux_y", "crossings", "mass_crossings"):
        out[c] = (f[c] * C).sum(dim) / C_t
    out["n_cycles"] = C_t.astype(np.int32)
    out["first_cycle"] = f.first_cycle.min(dim)
    out["last_cycle"] = f.last_cycle.max(dim)
    ds = xr.Dataset(out)
    for name in ds.data_vars:
        ds[name].attrs = dict(f[name].attrs)
    ds.attrs = dict(f.attrs)
    if "samples_outside" in f.attrs:
        ds.attrs["combined_from"] = int(f.sizes[dim])
    return ds


@dataclass(frozen=True)
class WallConvection:
    """Delta y_w (3.3) [m/cycle] with its block standard error (None without
    blocks), the number of wall cells averaged and the magnitude ``floor``
    [m/cycle] a downflow must exceed (:data:`CONVECTION_FLOOR` diameters per
    cycle; 0 for none)."""

    dy_w: float
    error: float | None
    n_cells: int
    floor: float = 0.0

    def significant(self, n_sigma: float = 2.0) -> bool:
        """Side-wall convection: ``dy_w < 0``, below ``-n_sigma`` errors when
        an error is known, and at least ``floor`` in magnitude."""
        n_sigma = check_real("n_sigma", n_sigma, low=0.0)
        return bool(self.dy_w < 0 and -self.dy_w >= self.floor
                    and (self.error is None or self.dy_w < -n_sigma * self.error))


def _diameter(ds: xr.Dataset) -> float:
    """The particle diameter of a field's scene (``attrs["d_mean"]``, set when
    the recorder was built from a simulation), else the cell size (the
    thesis's cells are just over a diameter)."""
    return float(ds.attrs.get("d_mean", ds.attrs["cell_size"]))


WALL_SIDES = ("both", "left", "right")


def _wall_mask(field: xr.Dataset, min_occupancy: float, side: str = "both") -> xr.DataArray:
    frac = field.occupied / field.n_cycles
    nx = field.sizes["x"]
    cols = {"both": [0, nx - 1], "left": [0], "right": [nx - 1]}[side]
    edge = xr.DataArray(np.isin(np.arange(nx), cols), dims="x")
    return (frac >= min_occupancy) & edge


def wall_convection(field: xr.Dataset, *, blocks: xr.Dataset | None = None,
                    min_occupancy: float = 0.5, floor: float = CONVECTION_FLOOR,
                    side: str = "both") -> WallConvection:
    """The wall convection indicator (3.3): the mean vertical long-term
    displacement per cycle of the cells next to the side walls (the first and
    last column; in a periodic bed the columns at the seam). Negative: the
    particles go down the walls (side-wall convection).

    Cells count if they held a particle in at least ``min_occupancy`` of the
    cycles (the thesis's N_w cells bordering the walls, inside the bed). With
    ``blocks`` (a Dataset with a ``block`` dimension, e.g.
    :meth:`LongTermVelocity.blocks` or several seeds stacked), the error is the
    standard deviation of the blocks' Delta y_w over sqrt(n_blocks), on the
    same cells. ``floor`` [d/cycle] is the magnitude a downflow must reach for
    :meth:`WallConvection.significant` (default :data:`CONVECTION_FLOOR`; d
    from ``attrs["d_mean"]``, else the cell size). ``side``: ``"both"``
    walls (3.3), or the ``"left"`` (first column) or ``"right"`` (last) wall
    alone (ch. 7.3: a kink near one wall reverses the flow at that wall).
    """
    _check_field(field)
    min_occupancy = check_real("min_occupancy", min_occupancy, low=0.0, high=1.0)
    floor = check_real("floor", floor, low=0.0)
    if side not in WALL_SIDES:
        raise ValueError(f"side must be one of {WALL_SIDES}, got {side!r}")
    mask = _wall_mask(field, min_occupancy, side)
    n = int(mask.sum())
    if n == 0:
        raise ValueError(f"no wall cell held a particle in at least min_occupancy = "
                         f"{min_occupancy:g} of the cycles")
    dy = float(field.v.where(mask).mean())
    err = None
    if blocks is not None:
        _check_blocks(blocks, field)
        per = blocks.v.where(mask).mean(("y", "x"))
        nb = int(per.count())
        if nb < 2:
            raise ValueError("blocks must hold at least 2 blocks with occupied wall cells")
        err = float(per.std(ddof=1) / math.sqrt(nb))
    return WallConvection(dy, err, n, floor * _diameter(field))


def _check_field(field) -> None:
    if not isinstance(field, xr.Dataset) or field.attrs.get("kind") != "long_term_velocity":
        raise ValueError("field must be a long-term velocity Dataset (LongTermVelocity.dataset())")
    missing = [v for v in REQUIRED_VARIABLES["long_term_velocity"] if v not in field.data_vars]
    missing += [a for a in ("cell_size", "width") if a not in field.attrs]
    if missing:
        raise ValueError(f"field lacks {missing}: not a complete long-term velocity Dataset "
                         f"(LongTermVelocity.dataset())")
    extra = set(field.dims) - {"x", "y", "y_edge"}
    if extra:
        raise ValueError(f"field must have only the dims x, y, y_edge, got extra {sorted(map(str, extra))} "
                         "(pass stacked blocks as blocks=, or pool them with combine())")


def _check_blocks(blocks, field) -> None:
    if not isinstance(blocks, xr.Dataset) or "block" not in blocks.dims:
        raise ValueError("blocks must be a Dataset with a 'block' dimension")
    if blocks.sizes["x"] != field.sizes["x"] or blocks.sizes["y"] != field.sizes["y"]:
        raise ValueError("blocks must be on the same grid as field")


# --------------------------------------------------------------------------- phase-averaged velocity
class _PhaseSampler:
    """What the phase-sampling observers (``phases``, ``start_cycle``, ``grid``)
    share: where they stand at a sample (:meth:`_at`; as an observer each
    sample on a phase goes to their ``_sample(sim, slot, cycle, positions)``),
    the slot of a sample added by hand (:meth:`_slot`) and their construction
    on a simulation's grid (:meth:`for_simulation`)."""

    phases: tuple
    start_cycle: int
    grid: "Grid"
    attrs: dict

    def _init_slots(self) -> None:
        self._used = list(self.phases)
        self._slot_of_k: dict[int, int] | None = None

    @classmethod
    def for_simulation(cls, sim, phases=(0.0,), *, cell_size: float | None = None,
                       height: float | None = None, **kw):
        """The observer on the grid of ``sim``'s container (:meth:`Grid.for_simulation`)."""
        return cls(Grid.for_simulation(sim, cell_size, height), phases, **kw)  # type: ignore[call-arg]

    def _at(self, sim):
        """``(slot, cycle, container-frame positions)`` when this sample falls on
        one of the phases after ``start_cycle``, else None. On the first sample
        the phases are put on the simulation's sample grid."""
        S = sim.samples_per_cycle
        if self._slot_of_k is None:
            ks = [_sample_index(p, S) for p in self.phases]
            if len(set(ks)) != len(ks):
                raise ValueError(f"phases {self.phases} fall on the same sample of the "
                                 f"{S}-per-cycle grid; give distinct phases 2 pi k / {S}")
            self._slot_of_k = {k: s for s, k in enumerate(ks)}
            self._used = [TWO_PI * k / S for k in ks]
            self.attrs = {**_scene_attrs(sim), **self.attrs}
        k = _sample_index(sim.phase, S)
        slot = self._slot_of_k.get(k)
        if slot is None:
            return None
        cycle = _cycle_of(sim, k)
        if cycle < self.start_cycle:
            return None
        g = self.grid
        return slot, cycle, container_frame(sim.positions, sim.base_offset, g.width, g.periodic)

    def __call__(self, sim) -> None:
        at = self._at(sim)
        if at is not None:
            self._sample(sim, *at)

    def _sample(self, sim, slot: int, cycle: int, pos) -> None:   # pragma: no cover
        raise NotImplementedError

    def _slot(self, phase, cycle) -> tuple[int, int]:
        """``(slot, cycle)`` of a sample added at ``phase`` (one of the configured
        phases) of ``cycle`` (an integer >= 0), both checked."""
        phase = _check_phase("phase", phase)
        slots = [s for s, p in enumerate(self.phases) if abs(p - phase) < 1e-9]
        if not slots:
            raise ValueError(f"phase must be one of the configured phases {self.phases}, got {phase}")
        return slots[0], check_int("cycle", cycle, 0)


class PhaseVelocity(_PhaseSampler, Resumable):
    """Instantaneous velocities per cell averaged at chosen phases over many
    cycles (thesis figs 5.17, 7.7): mass-weighted, relative to the container
    (``reference="base"``), to the bed's centre of mass (``"com"``) or the lab
    (``"lab"``).

    Parameters
    ----------
    grid : Grid
    phases : sequence of float
        Phases [rad] in [0, 2 pi); as an observer each is rounded to the
        sample grid (the phases used are the ``phase`` coordinate).
    reference : ``"base"``, ``"com"`` or ``"lab"``
    period : int
        Average cycles c with the same ``c % period`` separately (dimension
        ``cycle_mod`` when > 1): 2 keeps the two alternating states of a
        period-doubled bed apart (fig 7.7).
    start_cycle : int
        First cycle recorded.
    """

    REFERENCES = ("base", "com", "lab")
    _CONFIG = ("grid", "phases", "reference", "period", "start_cycle")
    _NESTED = {"Grid": Grid}

    def __init__(self, grid: Grid, phases=(0.0,), *, reference: str = "base", period: int = 1,
                 start_cycle: int = 0, attrs: dict | None = None):
        if not isinstance(grid, Grid):
            raise ValueError(f"grid must be a dem.analysis.fields.Grid, got {type(grid).__name__}")
        self.grid = grid
        self.phases = _check_phases("phases", phases)
        self.reference = _check_choice("reference", reference, self.REFERENCES)
        self.period = check_int("period", period, 1)
        self.start_cycle = check_int("start_cycle", start_cycle, 0)
        self.attrs = dict(attrs or {})
        P = len(self.phases)
        shape = (self.period, P, grid.ny, grid.nx)
        self._mass = np.zeros(shape)
        self._number = np.zeros(shape)
        self._mvx = np.zeros(shape)
        self._mvy = np.zeros(shape)
        self._samples = np.zeros((self.period, P), dtype=np.int64)
        self._outside = 0
        self._init_slots()

    def _sample(self, sim, slot: int, cycle: int, pos) -> None:
        vel = sim.velocities
        if self.reference == "base":
            ref = _base_velocity(sim)
        elif self.reference == "com":
            m = sim.masses
            ref = (m[:, None] * vel).sum(axis=0) / m.sum()
        else:
            ref = np.zeros(2)
        self._add(slot, cycle, pos, vel, sim.masses, ref)

    def add(self, positions, velocities, masses, *, phase: float, cycle: int = 0,
            reference_velocity=None) -> None:
        """Add one sample (container-frame positions, lab velocities [m/s]) at
        one of the configured ``phases``. ``reference_velocity`` is the
        container's velocity for ``reference="base"`` (required then); for
        ``"com"`` the centre-of-mass velocity is computed here."""
        slot, cycle = self._slot(phase, cycle)
        p = _as_points("positions", positions)
        v = _as_points("velocities", velocities, p.shape[0])
        m = _as_positive("masses", masses, p.shape[0])
        if self.reference == "base":
            if reference_velocity is None:
                raise ValueError("reference_velocity (the container's velocity) must be given "
                                 "for reference='base'")
            ref = np.asarray(reference_velocity, dtype=float)
        elif self.reference == "com":
            ref = (m[:, None] * v).sum(axis=0) / m.sum()
        else:
            ref = np.zeros(2)
        if cycle < self.start_cycle:
            return
        self._add(slot, cycle, p, v, m, ref)

    def _add(self, slot, cycle, pos, vel, masses, ref):
        b = cell_velocity(pos, vel, masses, self.grid, ref)
        r = cycle % self.period
        self._mass[r, slot] += b["mass"]
        self._number[r, slot] += b["number"]
        self._mvx[r, slot] += b["mass_vx"]
        self._mvy[r, slot] += b["mass_vy"]
        self._samples[r, slot] += 1
        self._outside += b["outside"]

    def dataset(self) -> xr.Dataset:
        """Mean velocities per cell (dims ``phase``, ``y``, ``x``, and
        ``cycle_mod`` if ``period`` > 1); NaN where no particle was seen."""
        if not self._samples.any():
            raise ValueError("no sample recorded at the configured phases yet")
        n = np.maximum(self._samples, 1)[..., None, None]
        with np.errstate(invalid="ignore", divide="ignore"):
            vx = np.where(self._mass > 0, self._mvx / self._mass, np.nan)
            vy = np.where(self._mass > 0, self._mvy / self._mass, np.nan)
        dims = ("cycle_mod", "phase", "y", "x")
        data = {
            "vx": (dims, vx, {"units": "m/s", "long_name": f"mean velocity x relative to {self.reference}"}),
            "vy": (dims, vy, {"units": "m/s", "long_name": f"mean velocity y relative to {self.reference}"}),
            "mass": (dims, self._mass / n, {"units": "kg", "long_name": "mean mass in the cell"}),
            "number": (dims, self._number / n, {"units": "1", "long_name": "mean number in the cell"}),
            "n_samples": (("cycle_mod", "phase"), self._samples.astype(np.int32), {"units": "1"}),
        }
        coords = self.grid.coords()
        coords["phase"] = ("phase", np.array(self._used), {"units": "rad"})
        coords["cycle_mod"] = ("cycle_mod", np.arange(self.period), {"units": "1"})
        ds = xr.Dataset(data, coords=coords,
                        attrs={"kind": "phase_velocity", "reference": self.reference,
                               "period": self.period, "start_cycle": self.start_cycle,
                               **self.grid.attrs(), "samples_outside": int(self._outside),
                               **self.attrs})
        return ds.isel(cycle_mod=0, drop=True) if self.period == 1 else ds


# --------------------------------------------------------------------------- surface profile
class SurfaceProfile(_PhaseSampler, Resumable):
    """Free-surface height per column (:func:`surface_height`) at chosen
    phases, averaged over cycles with its cycle-to-cycle scatter and the
    covariance between columns (for :func:`mound`).

    Parameters
    ----------
    grid : Grid
    phases : sequence of float
        [rad] in [0, 2 pi) (rounded to the sample grid as an observer).
    method, n_top, threshold, window :
        As :func:`surface_height`.
    start_cycle : int
    keep : bool
        Also keep every sampled profile (memory grows with the cycles; for
        wave spectra).
    """

    _CONFIG = ("grid", "phases", "options", "start_cycle", "keep")
    _NESTED = {"Grid": Grid}

    def __init__(self, grid: Grid, phases=(0.0,), *, method: str = "top", n_top: int = 1,
                 threshold: float = 0.4, window: int = 3, start_cycle: int = 0,
                 keep: bool = False, attrs: dict | None = None):
        if not isinstance(grid, Grid):
            raise ValueError(f"grid must be a dem.analysis.fields.Grid, got {type(grid).__name__}")
        self.grid = grid
        self.phases = _check_phases("phases", phases)
        self.options: dict[str, Any] = dict(method=_check_choice("method", method, SURFACE_METHODS),
                            n_top=check_int("n_top", n_top, 1),
                            threshold=check_real("threshold", threshold, low=0.0, high=1.0,
                                                 low_open=True),
                            window=check_int("window", window, 1))
        if window % 2 == 0:
            raise ValueError(f"window must be an odd number of rows, got {window}")
        self.start_cycle = check_int("start_cycle", start_cycle, 0)
        if not isinstance(keep, bool):
            raise ValueError(f"keep must be True or False, got {keep!r}")
        self.keep = keep
        self.attrs = dict(attrs or {})
        P, nx = len(self.phases), grid.nx
        self._n = np.zeros(P, dtype=np.int64)
        self._sum = np.zeros((P, nx))
        self._outer = np.zeros((P, nx, nx))
        self._kept: list = [[] for _ in range(P)]
        self._init_slots()

    def _sample(self, sim, slot: int, cycle: int, pos) -> None:
        self._add(slot, cycle, surface_height(pos, sim.radii, self.grid, **self.options))

    def add(self, positions, radii, *, phase: float, cycle: int = 0) -> None:
        """Add one sample (container-frame positions [m], radii [m]) at one of
        the configured phases."""
        slot, cycle = self._slot(phase, cycle)
        h = surface_height(positions, radii, self.grid, **self.options)
        if cycle >= self.start_cycle:
            self._add(slot, cycle, h)

    def _add(self, slot, cycle, h):
        self._n[slot] += 1
        self._sum[slot] += h
        self._outer[slot] += np.outer(h, h)
        if self.keep:
            self._kept[slot].append((cycle, h))

    def dataset(self) -> xr.Dataset:
        """``height`` (phase, x) [m] mean over the samples, ``height_std``
        (cycle-to-cycle), ``height_cov`` (phase, x, x2) and ``n_samples``;
        with ``keep``, ``profile`` (phase, cycle, x)."""
        if not self._n.all():
            missing = [p for p, n in zip(self._used, self._n, strict=True) if n == 0]
            raise ValueError(f"no surface sample recorded yet at phases {missing}")
        n = self._n.astype(float)
        mean = self._sum / n[:, None]
        cov = self._outer / n[:, None, None] - mean[:, :, None] * mean[:, None, :]
        std = np.sqrt(np.maximum(np.diagonal(cov, axis1=1, axis2=2), 0.0))
        coords = {"x": self.grid.coords()["x"], "x2": ("x2", self.grid.x, {"units": "m"}),
                  "phase": ("phase", np.array(self._used), {"units": "rad"})}
        data = {
            "height": (("phase", "x"), mean, {"units": "m", "long_name": "free-surface height "
                                              "above the floor, mean over cycles"}),
            "height_std": (("phase", "x"), std, {"units": "m", "long_name": "cycle-to-cycle scatter"}),
            "height_cov": (("phase", "x", "x2"), cov, {"units": "m^2", "long_name":
                                                       "covariance between columns over cycles"}),
            "n_samples": (("phase",), self._n.astype(np.int32), {"units": "1"}),
        }
        if self.keep:
            cycles = sorted({c for k in self._kept for c, _ in k})
            idx = {c: i for i, c in enumerate(cycles)}
            prof = np.full((len(self.phases), len(cycles), self.grid.nx), np.nan)
            for s, k in enumerate(self._kept):
                for c, h in k:
                    prof[s, idx[c]] = h
            coords["cycle"] = ("cycle", np.array(cycles, dtype=np.int32), {"units": "cycle"})
            data["profile"] = (("phase", "cycle", "x"), prof, {"units": "m",
                                                             "long_name": "profile per cycle"})
        o = self.options
        return xr.Dataset(data, coords=coords, attrs={
            "kind": "surface_profile", "method": o["method"], "n_top": o["n_top"],
            "threshold": o["threshold"], "window": o["window"], "start_cycle": self.start_cycle,
            **self.grid.attrs(), **self.attrs})


def mound(profile: xr.Dataset, *, phase: float | None = None, centre_fraction: float = 0.2,
          wall_fraction: float = 0.1, n_sigma: float = 1.0,
          floor: float = MOUND_FLOOR) -> dict:
    """Mound detection on a :class:`SurfaceProfile` Dataset.

    The mound height is the mean surface height of the central columns
    (``|x - W/2| <= centre_fraction W / 2``, at least the middle column)
    minus that of the columns next to the walls (``wall_fraction`` of the
    width on each side, at least one column each). The mound is detected
    when that height exceeds ``n_sigma`` times its cycle-to-cycle scatter
    (the standard deviation over samples of the per-sample centre-minus-wall
    difference, from the column covariance) and ``floor`` diameters (default
    :data:`MOUND_FLOOR`; d from ``attrs["d_mean"]``, else the cell size): a
    bed at rest has no scatter, and its wall-ordered packing alone is a
    fraction of a diameter lower at the walls.

    Returns
    -------
    dict
        ``height`` [m], ``scatter`` [m], ``stderr`` (scatter / sqrt(samples))
        [m], ``centre_height``, ``wall_height`` [m], ``floor`` [m],
        ``detected`` (bool), ``n_samples`` and ``phase`` [rad].
    """
    if not isinstance(profile, xr.Dataset) or profile.attrs.get("kind") != "surface_profile":
        raise ValueError("profile must be a surface profile Dataset (SurfaceProfile.dataset())")
    centre_fraction = check_real("centre_fraction", centre_fraction, low=0.0, high=1.0,
                                 low_open=True)
    wall_fraction = check_real("wall_fraction", wall_fraction, low=0.0, high=0.5, low_open=True)
    n_sigma = check_real("n_sigma", n_sigma, low=0.0)
    floor = check_real("floor", floor, low=0.0) * _diameter(profile)
    s = _profile_sample(profile, phase)
    x = profile.x.values
    W = float(profile.attrs["width"])
    centre = np.abs(x - 0.5 * W) <= 0.5 * centre_fraction * W
    if not centre.any():
        centre[np.argmin(np.abs(x - 0.5 * W))] = True
    walls = (x < wall_fraction * W) | (x > (1 - wall_fraction) * W)
    walls[[0, -1]] = True
    walls &= ~centre
    if not walls.any():
        raise ValueError("wall_fraction and centre_fraction leave no wall column")
    w = np.where(centre, 1.0 / centre.sum(), 0.0) - np.where(walls, 1.0 / walls.sum(), 0.0)
    h = profile.height.values[s]
    cov = profile.height_cov.values[s]
    height = float(w @ h)
    scatter = float(math.sqrt(max(w @ cov @ w, 0.0)))
    n = int(profile.n_samples.values[s])
    return {"height": height, "scatter": scatter, "stderr": scatter / math.sqrt(n),
            "centre_height": float(h[centre].mean()), "wall_height": float(h[walls].mean()),
            "floor": floor,
            "detected": bool(height > 0 and height > n_sigma * scatter and height >= floor),
            "n_samples": n,
            "phase": float(profile.phase.values[s])}


# --------------------------------------------------------------------------- I/O
def save_field(field: xr.Dataset, path) -> str:
    """Write a field Dataset to netCDF (netCDF3 through scipy: no extra library)."""
    if not isinstance(field, xr.Dataset):
        raise ValueError(f"field must be an xarray Dataset, got {type(field).__name__}")
    path = str(path)
    out = field.copy()
    out.attrs = {k: v for k, v in field.attrs.items() if k != CHECKSUM_ATTR}
    out.attrs[CHECKSUM_ATTR] = field_checksum(out)
    out.to_netcdf(path, engine="scipy")
    return path


CHECKSUM_ATTR = "dem_sha256"
"""Attribute of a saved field holding :func:`field_checksum` of its contents."""

REQUIRED_VARIABLES = {
    "long_term_velocity": ("u", "v", "u_var", "v_var", "occupied", "number", "mass",
                           "n_cycles"),
    "phase_velocity": ("vx", "vy", "mass", "number", "n_samples"),
    "surface_profile": ("height", "height_std", "height_cov", "n_samples"),
}
"""Data variables each kind of field file must hold (checked by :func:`load_field`)."""


def _canonical(value):
    """An attribute or value in a form that survives a netCDF3 round trip."""
    if isinstance(value, (np.ndarray, np.generic)):
        value = np.asarray(value)
        if value.ndim == 0:
            return _canonical(value.item())
        if value.dtype.kind in "biu":
            return np.asarray(value, np.int64).tolist()
        if value.dtype.kind == "f":
            return [float(x).hex() for x in np.asarray(value, np.float64).ravel()]
        return value.astype(str).tolist()
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, float):
        return float(value).hex()
    if isinstance(value, (list, tuple)):
        return [_canonical(v) for v in value]
    return value if isinstance(value, (int, str)) else str(value)


def field_checksum(field: xr.Dataset) -> str:
    """SHA-256 over a field's variables (names, dims, values as int64/float64
    bytes, their attributes) and its attributes (without the checksum): the
    value :func:`save_field` stores and :func:`load_field` verifies."""
    import hashlib
    import json
    h = hashlib.sha256()
    for name in sorted(map(str, field.variables)):
        var = field.variables[name]
        a = np.asarray(var.values)
        kind = a.dtype.kind
        canon = (np.ascontiguousarray(a, np.int64) if kind in "biu" else
                 np.ascontiguousarray(a, np.float64) if kind == "f" else
                 np.ascontiguousarray(a.astype(str)))
        h.update(json.dumps([name, list(var.dims), list(canon.shape), canon.dtype.str,
                             {str(k): _canonical(v) for k, v in sorted(var.attrs.items())}])
                 .encode())
        h.update(canon.tobytes() if canon.dtype.kind != "U" else "\0".join(canon.ravel())
                 .encode())
    h.update(json.dumps({str(k): _canonical(v) for k, v in sorted(field.attrs.items())
                         if k != CHECKSUM_ATTR}, sort_keys=True).encode())
    return h.hexdigest()


def load_field(path) -> xr.Dataset:
    """Read a field written by :func:`save_field` (loaded into memory).

    Raises ``FileNotFoundError`` for a missing file and ``ValueError`` naming
    ``path`` for a file that is not a field written by :func:`save_field`:
    unreadable, without a known ``kind`` or one of its
    :data:`REQUIRED_VARIABLES`, or whose contents differ from the checksum
    :func:`save_field` stored (a damaged or edited file). Files written
    before the checksum existed (no ``dem_sha256`` attribute) are read
    unverified.
    """
    import os
    path = str(path)
    if not os.path.exists(path):
        raise FileNotFoundError(path)
    try:
        ds = xr.load_dataset(path, engine="scipy")
    except Exception as exc:          # scipy/xarray raise several types for a foreign file
        raise ValueError(f"path {path!r} is not a netCDF3 field file: {exc}") from None
    kind = ds.attrs.get("kind")
    if kind not in REQUIRED_VARIABLES:
        raise ValueError(f"path {path!r} does not hold a dem.fields Dataset (no 'kind' attribute)")
    missing = [v for v in REQUIRED_VARIABLES[kind] if v not in ds.data_vars]
    if missing:
        raise ValueError(f"path {path!r}: the {kind} field lacks the variables {missing} "
                         f"(not a complete file written by save_field)")
    saved = ds.attrs.get(CHECKSUM_ATTR)
    if saved is not None:
        if field_checksum(ds) != str(saved):
            raise ValueError(f"path {path!r}: the contents differ from the checksum save_field "
                             f"stored ({CHECKSUM_ATTR}): the file is damaged or was edited")
        del ds.attrs[CHECKSUM_ATTR]
    for c in ds.data_vars:
        if ds[c].dtype.kind == "i":
            ds[c] = ds[c].astype(np.int32)
    return ds












