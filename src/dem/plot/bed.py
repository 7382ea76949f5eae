"""Pictures of DEM beds: the bed as discs to scale with its walls
(:func:`draw_bed`) and a movie of snapshots (:func:`animate`).

Every function draws into ``ax`` (a new figure when ``None``) and returns the
Axes, so it works the same in scripts and notebooks. SI units on the axes
unless a label says otherwise. :func:`save_figure` writes files that do not
change between reruns.

Every argument is checked before a snapshot is read or anything is drawn:
bad input raises ``ValueError``/``TypeError`` naming the parameter and what
it accepts (tests/dem/test_bad_inputs_dem.py, the ``plot.*`` rows).
"""
from __future__ import annotations

import glob
import math
import os
import pathlib
import warnings

import numpy as np

from bounceball.validation import check_bool, check_real
from bounceball.plot import (check_ax, check_color, save_figure)

from ..io.export import BedState, read_snapshot
from ..io.files import is_temporary
from ..geometry import LINE

__all__ = ["draw_bed", "animate", "save_figure",
           "COLOR_BY", "MAX_FRAMES", "MAX_MOVIE_DPI", "MAX_FRAME_PIXELS", "MAX_GIF_PIXELS"]

MAX_FRAMES = 20_000
"""Most frames :func:`animate` draws (about 0.1 s each: half an hour)."""
MAX_MOVIE_DPI = 1000.0
"""Highest resolution of a movie frame [dots per inch]."""
MAX_FIGSIZE = 100.0
"""Largest figure side [inches]."""
MAX_FRAME_PIXELS = 50_000_000
"""Most pixels in one movie frame (200 MB of RGBA)."""
MAX_GIF_PIXELS = 1_000_000_000
"""Most pixels over all frames of a GIF: matplotlib's Pillow writer holds
every frame in memory as RGBA until the file is written (4 GB)."""

COLOR_BY = {
    "speed": ("speed |v| [m/s]", "viridis"),
    "height": ("height above the base [m]", "cividis"),
    "spin": ("spin ω [rad/s]", "coolwarm"),
}


def _axes(ax, figsize=(6.0, 4.0)):
    if check_ax(ax) is not None:
        return ax
    import matplotlib.pyplot as plt
    return plt.subplots(figsize=figsize, layout="constrained")[1]


def _figsize_for(xlim, ylim, colorbar: bool, width: float = 6.0) -> tuple[float, float]:
    """A figure size whose axes have about the bed's aspect ratio (inches)."""
    aspect = (ylim[1] - ylim[0]) / max(xlim[1] - xlim[0], 1e-300)
    ax_w = width - (1.6 if colorbar else 0.9)
    ax_h = ax_w * aspect
    if ax_h > 7.0:                     # a tall bed: keep the height, narrow the figure
        ax_h = 7.0
        ax_w = max(ax_h / aspect, 1.2)
    ax_h = max(ax_h, 1.2)
    return ax_w + (1.6 if colorbar else 0.9), ax_h + 0.9


def _colorbar(ax, mappable, label):
    """A colour bar as tall as the (equal-aspect) axes, 0.12 inch wide, on its right."""
    from mpl_toolkits.axes_grid1.inset_locator import inset_axes
    cax = inset_axes(ax, width=0.12, height="100%", loc="lower left",
                     bbox_to_anchor=(1.02, 0.0, 1.0, 1.0), bbox_transform=ax.transAxes,
                     borderpad=0)
    cb = ax.figure.colorbar(mappable, cax=cax)
    cb.set_label(label)
    return cb


def _check_color_by(color_by):
    """``color_by`` as None, one of :data:`COLOR_BY` or a 1-D float array of finite values."""
    if color_by is None:
        return None
    if isinstance(color_by, str):
        if color_by not in COLOR_BY:
            raise ValueError(f"color_by must be one of {sorted(COLOR_BY)}, an array of one "
                             f"value per particle or None, got {color_by!r}")
        return str(color_by)
    if isinstance(color_by, (bool, np.bool_, dict, bytes)):
        raise TypeError(f"color_by must be one of {sorted(COLOR_BY)}, an array of one value "
                        f"per particle or None, got {type(color_by).__name__}")
    try:
        raw = np.asarray(color_by)
    except (ValueError, TypeError):     # ragged nesting
        raw = np.asarray(None)
    if raw.dtype.kind not in "iuf":
        raise TypeError(f"color_by must be one of {sorted(COLOR_BY)}, an array of one value "
                        f"per particle or None, got {color_by!r:.60}")
    vals = raw.astype(float)
    if vals.ndim != 1:
        raise ValueError(f"color_by must have one value per particle (a 1-D array), got "
                         f"shape {vals.shape}")
    if not np.isfinite(vals).all():
        i = int(np.flatnonzero(~np.isfinite(vals))[0])
        raise ValueError(f"color_by must hold finite values, got {vals[i]!r} for particle {i}")
    return vals


def _values(bed: BedState, color_by, frame: str):
    """(values or None, colourbar label, cmap) for a checked ``color_by``."""
    if color_by is None:
        return None, None, None
    if isinstance(color_by, str):
        label, cmap = COLOR_BY[color_by]
        if color_by == "speed":
            v = bed.velocities
            return np.hypot(v[:, 0], v[:, 1]), label, cmap
        if color_by == "height":
            return bed.positions[:, 1] - bed.floor_y, label, cmap
        return bed.spins.copy(), label, cmap
    vals = np.asarray(color_by, float)
    if vals.shape != (bed.n,):
        raise ValueError(f"color_by must have one value per particle, shape ({bed.n},), "
                         f"got {vals.shape}")
    return vals, "value", "viridis"


def _read_bed(source, scene, name: str = "source") -> BedState:
    """:func:`dem.io.export.read_snapshot` with errors naming ``name``, then the
    drawn arrays checked: finite positions, velocities, spins, walls, and radii > 0."""
    from ..scene import Scene
    if scene is not None and not isinstance(scene, Scene):
        raise TypeError(f"scene must be a dem.Scene or None, got {type(scene).__name__}")
    try:
        bed = read_snapshot(source, scene)
    except FileNotFoundError as exc:
        raise ValueError(f"{name}: {exc}") from None
    except (ValueError, TypeError) as exc:
        msg = str(exc)
        raise type(exc)(msg if msg.startswith(name) else f"{name}: {msg}") from None
    for key, arr in (("pos", bed.positions), ("vel", bed.velocities), ("omega", bed.spins),
                     ("radius", bed.radii), ("base_offset", bed.base_offset),
                     ("t", np.asarray(bed.time, float))):
        if not np.isfinite(arr).all():
            raise ValueError(f"{name}: {key!r} must hold finite values (nothing to draw for a "
                             f"NaN or infinite {key})")
    if bed.n and not (bed.radii > 0).all():
        i = int(np.flatnonzero(~(bed.radii > 0))[0])
        raise ValueError(f"{name}: 'radius' must be > 0, got {bed.radii[i]!r} for particle {i}")
    if bed.walls is not None and not (np.isfinite(bed.walls.a).all()
                                      and np.isfinite(bed.walls.b).all()):
        raise ValueError(f"{name}: the walls ('wall_a', 'wall_b') must be finite")
    if bed.width is not None and not (math.isfinite(bed.width) and bed.width > 0):
        raise ValueError(f"{name}: 'width' must be a positive number [m], got {bed.width!r}")
    return bed


def _check_cmap(cmap):
    import matplotlib
    if cmap is None or isinstance(cmap, matplotlib.colors.Colormap):
        return cmap
    if not isinstance(cmap, str) or cmap not in matplotlib.colormaps:
        raise ValueError(f"cmap must be None, a matplotlib colormap or its name ('viridis', "
                         f"'coolwarm' ...), got {cmap!r:.60}")
    return cmap


def _check_limits(limits):
    """``((x0, x1), (y0, y1))`` with finite x0 < x1, y0 < y1, or None."""
    if limits is None:
        return None
    msg = "limits must be ((x0, x1), (y0, y1)) of finite numbers [m] with x0 < x1 and y0 < y1"
    arr = _numbers(limits, (2, 2), msg).astype(float)
    if not (np.isfinite(arr).all() and _view_ok(tuple(arr[0]), tuple(arr[1]))):
        raise ValueError(f"{msg} (x1 - x0 at least 1e-9 of |x0|, |x1|), got {limits!r:.80}")
    return (float(arr[0, 0]), float(arr[0, 1])), (float(arr[1, 0]), float(arr[1, 1]))


def _numbers(value, shape: tuple, msg: str) -> np.ndarray:
    """``value`` as a numeric array of ``shape``; anything else (text, a dict, a
    ragged or wrong-shaped sequence) is a TypeError: ``msg, got value``."""
    if isinstance(value, (str, bytes, dict)):
        raise TypeError(f"{msg}, got {value!r:.60}")
    try:
        arr = np.asarray(value)
    except (ValueError, TypeError):
        raise TypeError(f"{msg}, got {value!r:.60}") from None
    if arr.dtype.kind not in "iuf" or arr.shape != shape:
        raise TypeError(f"{msg}, got {value!r:.60}")
    return arr


def _view_ok(xlim, ylim) -> bool:
    """Finite limits whose spans double precision resolves (span >= 1e-9 of the coordinates)."""
    for lo, hi in (xlim, ylim):
        span = hi - lo
        if not (math.isfinite(lo) and math.isfinite(hi) and math.isfinite(span) and span > 0
                and span >= 1e-9 * max(abs(lo), abs(hi))):
            return False
    return True


def _check_options(*, color_by, arrows, frame, cmap, vmin, vmax, colorbar, arrow_scale, title,
                   limits, edgecolor, facecolor):
    """The drawing options of :func:`draw_bed` (and :func:`animate`), checked
    before anything is read or drawn; returns the normalised values."""
    if not isinstance(frame, str) or frame not in ("lab", "container"):
        raise ValueError(f"frame must be 'lab' or 'container', got {frame!r:.60}")
    color_by = _check_color_by(color_by)
    check_bool("arrows", arrows)
    check_bool("colorbar", colorbar)
    _check_cmap(cmap)
    vmin = None if vmin is None else check_real("vmin", vmin)
    vmax = None if vmax is None else check_real("vmax", vmax)
    if vmin is not None and vmax is not None and vmin > vmax:
        raise ValueError(f"vmin must be <= vmax, got vmin = {vmin!r}, vmax = {vmax!r}")
    if arrow_scale is not None:
        arrow_scale = check_real("arrow_scale", arrow_scale, low=0.0, low_open=True)
    if not isinstance(title, (bool, np.bool_, str)):
        raise TypeError(f"title must be True, False or a string, got {title!r:.60}")
    limits = _check_limits(limits)
    check_color("edgecolor", edgecolor)
    check_color("facecolor", facecolor)
    return dict(color_by=color_by, vmin=vmin, vmax=vmax, arrow_scale=arrow_scale,
                limits=limits, title=bool(title) if not isinstance(title, str) else title)


def _lab_walls(bed: BedState, frame: str):
    """Wall segments [(a, b, is_line, name)] in the drawing frame."""
    if bed.walls is None:
        return []
    shift = bed.base_offset if frame == "lab" else np.zeros(2)
    return [(bed.walls.a[k] + shift, bed.walls.b[k] + shift, bool(bed.walls.kind[k] == LINE),
             bed.walls.names[k]) for k in range(len(bed.walls))]


def _bed_limits(bed: BedState, pos: np.ndarray, walls, margin: float):
    """Axis limits holding every particle, the container's width, floor and lid
    (side walls are cut at the top of the bed: they may be 1000 diameters tall)."""
    r = bed.radii
    xs = [(pos[:, 0] - r).min(), (pos[:, 0] + r).max()] if bed.n else [0.0, 1.0]
    ys = [(pos[:, 1] - r).min(), (pos[:, 1] + r).max()] if bed.n else [0.0, 1.0]
    for a, b, line, _name in walls:
        horizontal = abs(a[1] - b[1]) < 1e-12 * max(1.0, abs(a[1]))
        if not line or not horizontal:
            xs += [a[0], b[0]]
        if horizontal:
            ys += [a[1]]
    x0, x1 = min(xs), max(xs)
    y0, y1 = min(ys), max(ys)
    m = margin * max(x1 - x0, y1 - y0, 1e-12)
    return (x0 - m, x1 + m), (y0 - m, y1 + m)


def draw_bed(source, ax=None, color_by="speed", arrows: bool = False, *, scene=None,
             frame: str = "lab", cmap=None, vmin=None, vmax=None, colorbar: bool = True,
             arrow_scale: float | None = None, title: bool | str = True, limits=None,
             edgecolor="none", facecolor="0.6"):
    """Draw a bed as discs to scale, with its walls and base.

    Parameters
    ----------
    source : dem.Simulation, snapshot path (.npz), dict or BedState
        See :func:`dem.io.export.read_snapshot`. Positions, velocities, spins
        and walls must be finite and radii > 0 (a bed of no particles draws
        its walls).
    ax : matplotlib Axes, optional
    color_by : "speed", "height", "spin", array (N,) or None
        Disc colour: speed ``|v|`` [m/s], height above the base [m], spin
        [rad/s] (diverging map centred on 0), any per-particle value
        (finite), or one colour (``facecolor``).
    arrows : bool
        Velocity arrows (lab-frame velocity). Their length in data units is
        ``arrow_scale`` seconds times the velocity (default: the fastest
        particle's arrow is two mean diameters long); a key gives the scale.
    scene : dem.Scene, optional
        Supplies the walls (and width) when the snapshot does not hold them.
    frame : "lab" or "container"
        Lab frame (the base moves with the drive) or the container frame.
    cmap, vmin, vmax, colorbar :
        Colour map (name or Colormap), its limits (finite, ``vmin <= vmax``),
        and whether to draw a colour bar.
    title : bool or str
        ``True``: time, cycle and phase when known.
    limits : ((x0, x1), (y0, y1)), optional
        Fixed axis limits [m] (e.g. for the frames of a movie): finite,
        ``x0 < x1``, ``y0 < y1``, each span at least 1e-9 of its coordinates.
    edgecolor, facecolor :
        Disc edge colour; disc colour when ``color_by`` is None.

    Returns
    -------
    matplotlib Axes
        The discs are ``ax.collections`` with ``gid == "discs"`` (N
        offsets); discs crossing a periodic seam are repeated on the other
        side in a collection with ``gid == "images"``.
    """
    from matplotlib.collections import EllipseCollection
    check_ax(ax)
    opts = _check_options(color_by=color_by, arrows=arrows, frame=frame, cmap=cmap, vmin=vmin,
                          vmax=vmax, colorbar=colorbar, arrow_scale=arrow_scale, title=title,
                          limits=limits, edgecolor=edgecolor, facecolor=facecolor)
    color_by, vmin, vmax, limits, title = (opts["color_by"], opts["vmin"], opts["vmax"],
                                           opts["limits"], opts["title"])
    arrows, colorbar = bool(arrows), bool(colorbar)
    bed = _read_bed(source, scene)
    vals, clabel, default_cmap = _values(bed, color_by, frame)
    if vals is not None and vals.size and (vmin is None) != (vmax is None):
        lo = vmin if vmin is not None else float(vals.min())
        hi = vmax if vmax is not None else float(vals.max())
        if lo > hi:
            raise ValueError(f"{'vmin' if vmin is not None else 'vmax'} = "
                             f"{vmin if vmin is not None else vmax!r} leaves no colour range: "
                             f"the values span [{float(vals.min())!r}, {float(vals.max())!r}]; "
                             "give both vmin <= vmax")
    pos = bed.positions - (bed.base_offset if frame == "container" else 0.0)
    d = 2 * bed.radii
    walls = _lab_walls(bed, frame)
    arrow_scale = _arrow_scale(bed, opts["arrow_scale"]) if arrows else None
    if limits is None:
        xlim, ylim = _bed_limits(bed, pos, walls, 0.03)
        if arrows and bed.n:    # room for the arrow tips
            assert arrow_scale is not None
            tips = pos + bed.velocities * arrow_scale
            xlim = (min(xlim[0], tips[:, 0].min()), max(xlim[1], tips[:, 0].max()))
            ylim = (min(ylim[0], tips[:, 1].min()), max(ylim[1], tips[:, 1].max()))
        if not _view_ok(xlim, ylim):
            raise ValueError(f"{'arrow_scale' if arrows else 'source'}: the drawing spans "
                             f"x {xlim}, y {ylim} [m], which double precision does not "
                             "resolve (overflow, or discs too small for their distance "
                             "from the origin)")
    else:
        xlim, ylim = limits
    ax = _axes(ax, _figsize_for(xlim, ylim, vals is not None and colorbar))
    kw = dict(units="xy", offset_transform=ax.transData, edgecolors=edgecolor, linewidths=0.3)
    discs = EllipseCollection(d, d, np.zeros(bed.n), offsets=pos, **kw)
    discs.set_gid("discs")
    cm = cmap or default_cmap
    if vals is not None:
        if isinstance(color_by, str) and color_by == "spin" and vmin is None and vmax is None:
            s = (float(np.abs(vals).max()) if vals.size else 0.0) or 1.0
            vmin, vmax = -s, s
        discs.set_array(vals)
        discs.set_cmap(cm)
        discs.set_clim(vmin, vmax)
    else:
        discs.set_facecolor(facecolor)
    ax.add_collection(discs)
    # periodic images of discs that cross the seam
    if bed.periodic and bed.width is not None:
        x0 = (bed.base_offset[0] if frame == "lab" else 0.0)
        left = pos[:, 0] - bed.radii < x0
        right = pos[:, 0] + bed.radii > x0 + bed.width
        sel = left | right
        if sel.any():
            img = pos[sel].copy()
            img[:, 0] += np.where(left[sel], bed.width, -bed.width)
            images = EllipseCollection(d[sel], d[sel], np.zeros(sel.sum()), offsets=img, **kw)
            images.set_gid("images")
            if vals is not None:
                images.set_array(vals[sel])
                images.set_cmap(cm)
                images.set_clim(*discs.get_clim())
            else:
                images.set_facecolor(facecolor)
            ax.add_collection(images)
    # walls: segments as drawn lines; infinite lines across the view; the base shaded
    for a, b, line, name in walls:
        if line:
            t = b - a
            if abs(t[0]) > abs(t[1]):
                xa, xb = xlim[0] - 1.0, xlim[1] + 1.0
                ya = a[1] + (xa - a[0]) * t[1] / t[0]
                yb = a[1] + (xb - a[0]) * t[1] / t[0]
            else:
                ya, yb = ylim[0] - 1.0, ylim[1] + 1.0
                xa = a[0] + (ya - a[1]) * t[0] / t[1]
                xb = a[0] + (yb - a[1]) * t[0] / t[1]
            seg = ((xa, ya), (xb, yb))
        else:
            seg = (tuple(a), tuple(b))
            if a[1] > ylim[1] or b[1] > ylim[1]:   # tall side walls: cut at the view top
                top = ylim[1] + (ylim[1] - ylim[0])
                seg = ((a[0], min(a[1], top)), (b[0], min(b[1], top)))
        ax.plot(*zip(*seg, strict=True), color="0.15", lw=1.6 if name == "floor" else 1.2,
                solid_capstyle="butt", gid=f"wall:{name}")
        if name == "floor":
            ax.fill_between([min(seg[0][0], seg[1][0]), max(seg[0][0], seg[1][0])],
                            [seg[0][1], seg[1][1]] if seg[0][0] <= seg[1][0] else
                            [seg[1][1], seg[0][1]], ylim[0] - (ylim[1] - ylim[0]),
                            color="0.85", hatch="///", edgecolor="0.6", lw=0, zorder=0,
                            gid="base")
    if bed.walls is None:   # no walls known: at least the base at floor_y
        ax.axhline(bed.floor_y - (bed.base_offset[1] if frame == "container" else 0.0),
                   color="0.15", lw=1.6, gid="wall:floor")
    if bed.periodic and bed.width is not None:
        x0 = (bed.base_offset[0] if frame == "lab" else 0.0)
        for x in (x0, x0 + bed.width):
            ax.axvline(x, color="0.5", lw=0.6, ls=":", gid="seam")
    if arrows and bed.n:
        v = bed.velocities
        vmax_a = float(np.hypot(v[:, 0], v[:, 1]).max())
        assert arrow_scale is not None    # set above whenever arrows
        q = ax.quiver(pos[:, 0], pos[:, 1], v[:, 0] * arrow_scale, v[:, 1] * arrow_scale,
                      angles="xy", scale_units="xy", scale=1.0, width=0.002, color="k",
                      gid="arrows")
        ref = float(f"{vmax_a:.1g}") if vmax_a > 0 else 1.0
        frac = ref * arrow_scale / (xlim[1] - xlim[0])    # key arrow length, axes fraction
        key = ax.quiverkey(q, max(0.99 - frac, 0.5), 1.012, ref * arrow_scale, f"{ref:g} m/s",
                           labelpos="W",
                           coordinates="axes", fontproperties={"size": 7})
        key.set_clip_on(False)   # it sits just above the axes, below the title
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]" + (" (lab frame)" if frame == "lab" else " (container frame)"))
    ax.grid(False)
    if vals is not None and colorbar:
        _colorbar(ax, discs, clabel)
    if title is True:
        parts = [f"t = {bed.time:.4g} s"]
        cycle, phase = _cycle_phase(bed.cycle, bed.phase)
        if cycle is not None:
            parts.append(f"cycle {cycle:.2f}")
        if phase is not None:
            parts.append(f"phase {phase / math.pi:.2f} π")
        ax.set_title(f"{bed.n} particles, " + ", ".join(parts), fontsize=9,
                     pad=14 if arrows else 6)
    elif isinstance(title, str):
        ax.set_title(title, fontsize=9, pad=14 if arrows else 6)
    return ax


_PHASE_TOL = 1e-6      # rad: a phase this close below 2 pi is phase 0 of the next cycle


def _cycle_phase(cycle, phase):
    """Cycle and phase for a title: a phase within ``_PHASE_TOL`` below 2 pi
    (the end of a whole cycle, ``w t mod 2 pi`` one rounding short) is phase 0,
    and the cycle count, if as close below a whole number, that number."""
    if phase is not None and 2 * math.pi - float(phase) < _PHASE_TOL:
        phase = 0.0
        if cycle is not None and abs(float(cycle) - round(float(cycle))) < _PHASE_TOL:
            cycle = float(round(float(cycle)))
    return cycle, phase


def _arrow_scale(bed: BedState, arrow_scale) -> float:
    """Seconds of travel an arrow stands for: default, the fastest particle's
    arrow is two mean diameters long."""
    if arrow_scale is not None:     # checked by _check_options
        return float(arrow_scale)
    v = bed.velocities
    vmax = float(np.hypot(v[:, 0], v[:, 1]).max()) if bed.n else 0.0
    return 2 * float(2 * bed.radii.mean()) / vmax if vmax > 0 else 1.0


def _snapshot_list(snapshots) -> list:
    """The frames of :func:`animate`: files of a folder or glob, or the items of a sequence."""
    if isinstance(snapshots, (str, os.PathLike)):
        p = pathlib.Path(snapshots)
        if p.is_dir():
            files = sorted(p.glob("*.npz"))
        else:
            files = [pathlib.Path(x) for x in sorted(glob.glob(str(snapshots)))]
        files = [f for f in files if not is_temporary(f)]   # a writer's partial files
        if not files:
            raise ValueError(f"snapshots: no .npz files found at {snapshots}")
        items: list = files
    else:
        if isinstance(snapshots, (dict, BedState, bytes)) or hasattr(snapshots, "walls"):
            raise TypeError("snapshots must be a folder, a glob pattern or a sequence of "
                            f"snapshots, got one {type(snapshots).__name__} (draw one bed "
                            "with draw_bed, or pass [it])")
        if not isinstance(snapshots, (list, tuple, np.ndarray)):
            raise TypeError("snapshots must be a folder, a glob pattern or a list of snapshot "
                            "paths / dicts / BedStates, got "
                            f"{type(snapshots).__name__}")
        items = list(snapshots)
        if not items:
            raise ValueError("snapshots must not be empty")
    if len(items) > MAX_FRAMES:
        raise ValueError(f"snapshots: at most {MAX_FRAMES} frames in one movie, got "
                         f"{len(items)} (take every k-th snapshot)")
    return items


_DRAW_KW = ("cmap", "vmin", "vmax", "arrow_scale", "title", "limits", "edgecolor", "facecolor")


def _check_figsize(figsize):
    msg = f"figsize must be (width, height) in inches, each in (0, {MAX_FIGSIZE:g}], or None"
    if figsize is None:
        return None
    w, h = (float(x) for x in _numbers(figsize, (2,), msg))
    if not all(math.isfinite(x) and 0 < x <= MAX_FIGSIZE for x in (w, h)):
        raise ValueError(f"{msg}, got {figsize!r:.60}")
    return w, h


# margins of a movie frame [inch]: tick labels and axis labels on the left and at
# the bottom, the title on top (more with the velocity key), the colour bar on the right
_MOVIE_MARGINS = {"left": 0.75, "bottom": 0.5, "top": 0.4, "top_arrows": 0.55,
                  "right": 0.15, "right_cbar": 0.85, "cbar_gap": 0.08, "cbar_width": 0.12}


def _movie_layout(figsize, xlim, ylim, colorbar: bool, arrows: bool):
    """Figure-fraction rectangles of the axes and of the colour bar for a movie
    frame of ``figsize`` inches: the axes box has the view's aspect ratio (so
    that ``set_aspect('equal')`` leaves it where it is), centred in the space
    the margins leave, with the colour bar just to its right."""
    m = _MOVIE_MARGINS
    fw, fh = float(figsize[0]), float(figsize[1])
    right = m["right_cbar"] if colorbar else m["right"]
    top = m["top_arrows"] if arrows else m["top"]
    avail_w = max(fw - m["left"] - right, 0.2)
    avail_h = max(fh - m["bottom"] - top, 0.2)
    aspect = (ylim[1] - ylim[0]) / max(xlim[1] - xlim[0], 1e-300)
    w, h = avail_w, avail_w * aspect
    if h > avail_h:
        w, h = avail_h / aspect, avail_h
    x0 = m["left"] + 0.5 * (avail_w - w)
    y0 = m["bottom"] + 0.5 * (avail_h - h)
    ax_rect = (x0 / fw, y0 / fh, w / fw, h / fh)
    cbar_rect = ((x0 + w + m["cbar_gap"]) / fw, y0 / fh, m["cbar_width"] / fw, h / fh)
    return ax_rect, cbar_rect


def animate(snapshots, path, *, fps: float = 10.0, color_by="speed", scene=None,
            frame: str = "lab", dpi: float = 100, figsize=None, arrows: bool = False,
            **draw_kw) -> pathlib.Path:
    """A movie of a run from its snapshots.

    Parameters
    ----------
    snapshots : folder, glob pattern, or sequence of paths / dicts / BedStates
        Frames, drawn in time order; at most :data:`MAX_FRAMES`.
    path : str or Path
        ``.gif`` (matplotlib's Pillow writer) or ``.mp4`` (ffmpeg), in an
        existing folder. When the writer is not available (no ffmpeg for
        ``.mp4``) the frames are written as PNGs into the folder
        ``<path without suffix>_frames`` and that folder is returned (with a
        warning).
    fps : float
        Frames per second, in (0, 1000].
    dpi, figsize :
        Resolution in (0, :data:`MAX_MOVIE_DPI`] and size in inches (default:
        the bed's aspect ratio). One frame holds at most
        :data:`MAX_FRAME_PIXELS` pixels, a GIF at most :data:`MAX_GIF_PIXELS`
        over all its frames (the Pillow writer keeps every frame in memory).
    color_by, scene, frame, arrows, **draw_kw :
        As :func:`draw_bed` (``draw_kw``: ``cmap``, ``vmin``, ``vmax``,
        ``arrow_scale``, ``title``, ``limits``, ``edgecolor``,
        ``facecolor``); the colour scale and axis limits are fixed over all
        frames so that the movie does not flicker.

    Returns
    -------
    pathlib.Path
        The movie, or the folder of frames.

    Every argument is checked, and every snapshot read once, before the
    first frame is drawn.
    """
    import matplotlib.pyplot as plt
    from matplotlib import animation
    from matplotlib.cm import ScalarMappable
    from matplotlib.colors import Normalize
    fps = check_real("fps", fps, low=0.0, high=1000.0, low_open=True)
    dpi = check_real("dpi", dpi, low=0.0, high=MAX_MOVIE_DPI, low_open=True)
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a file name (str or pathlib.Path) ending in .gif or "
                        f".mp4, got {type(path).__name__}")
    path = pathlib.Path(path)
    suffix = path.suffix.lower()
    if suffix not in (".gif", ".mp4"):
        raise ValueError(f"path must end in .gif or .mp4, got {path.name!r}")
    if not path.parent.is_dir():
        raise ValueError(f"path: folder {path.parent} does not exist")
    if path.is_dir():
        raise ValueError(f"path {path} is a folder; give a file name ending in {suffix}")
    figsize = _check_figsize(figsize)
    unknown = sorted(set(draw_kw) - set(_DRAW_KW))
    if unknown:
        raise TypeError(f"animate got unexpected keyword argument(s) {', '.join(unknown)}; "
                        f"the draw_bed options it passes on are {', '.join(_DRAW_KW)}")
    opts = _check_options(color_by=color_by, arrows=arrows, frame=frame,
                          cmap=draw_kw.get("cmap"), vmin=draw_kw.get("vmin"),
                          vmax=draw_kw.get("vmax"), colorbar=True,
                          arrow_scale=draw_kw.get("arrow_scale"),
                          title=draw_kw.get("title", True), limits=draw_kw.get("limits"),
                          edgecolor=draw_kw.get("edgecolor", "none"),
                          facecolor=draw_kw.get("facecolor", "0.6"))
    color_by = opts["color_by"]
    sources = _snapshot_list(snapshots)
    # one pass over the snapshots: checked, their times, one colour scale and one view
    # for all frames (the beds are read again when drawn: only one is held at a time)
    times = []
    lims, lo, hi = None, math.inf, -math.inf
    for i, src in enumerate(sources):
        b = _read_bed(src, scene, f"snapshots[{i}]")
        times.append(b.time)
        pos = b.positions - (b.base_offset if frame == "container" else 0.0)
        xl, yl = _bed_limits(b, pos, _lab_walls(b, frame), 0.03)
        lims = (xl, yl) if lims is None else ((min(lims[0][0], xl[0]), max(lims[0][1], xl[1])),
                                              (min(lims[1][0], yl[0]), max(lims[1][1], yl[1])))
        vals = _values(b, color_by, frame)[0]
        if vals is not None and vals.size:
            lo, hi = min(lo, float(vals.min())), max(hi, float(vals.max()))
    order = sorted(range(len(sources)), key=lambda k: times[k])
    if isinstance(color_by, str) and color_by == "spin" and np.isfinite(lo):
        s = max(abs(lo), abs(hi)) or 1.0
        lo, hi = -s, s
    draw_kw = dict(draw_kw)
    vmin = opts["vmin"] if "vmin" in draw_kw else (lo if np.isfinite(lo) else None)
    vmax = opts["vmax"] if "vmax" in draw_kw else (hi if np.isfinite(hi) else None)
    for key in ("vmin", "vmax", "limits"):
        draw_kw.pop(key, None)
    if vmin is not None and vmax is not None and vmin > vmax:
        raise ValueError(f"vmin = {vmin!r} and vmax = {vmax!r} leave no colour range (the "
                         f"values span [{lo!r}, {hi!r}])")
    if opts["limits"] is not None:
        lims = opts["limits"]
    assert lims is not None
    if not _view_ok(*lims):
        raise ValueError(f"snapshots: the beds span x {lims[0]}, y {lims[1]} [m], which "
                         "double precision does not resolve")
    if figsize is None:
        figsize = _figsize_for(*lims, color_by is not None)
    pixels = (figsize[0] * dpi) * (figsize[1] * dpi)
    if pixels > MAX_FRAME_PIXELS:
        raise ValueError(f"dpi = {dpi:g} and figsize = {figsize} give {pixels:.3g} pixels a "
                         f"frame; at most {MAX_FRAME_PIXELS:.3g} (lower dpi or figsize)")
    if suffix == ".gif" and pixels * len(sources) > MAX_GIF_PIXELS:
        raise ValueError(f"snapshots: {len(sources)} frames of {pixels:.3g} pixels "
                         f"(dpi = {dpi:g}) exceed the {MAX_GIF_PIXELS:.3g} pixels a GIF may hold "
                         "in memory; lower dpi, take fewer snapshots or write .mp4")
    with_cbar = color_by is not None and vmin is not None
    # One fixed layout for every frame: the axes and the colour bar are placed once,
    # in inches, from the view (no layout engine, which re-ran on every frame and
    # moved the bed as tick labels and the colour bar came and went)
    fig = plt.figure(figsize=figsize)
    ax_rect, cbar_rect = _movie_layout(figsize, *lims, with_cbar, bool(arrows))
    ax = fig.add_axes(ax_rect)
    if with_cbar:
        label, cmap = COLOR_BY[color_by] if isinstance(color_by, str) else ("value", "viridis")
        sm = ScalarMappable(Normalize(vmin, vmax), draw_kw.get("cmap") or cmap)
        fig.colorbar(sm, cax=fig.add_axes(cbar_rect)).set_label(label)

    def draw(k):
        ax.clear()
        draw_bed(_read_bed(sources[k], scene, f"snapshots[{k}]"), ax, color_by=color_by,
                 frame=frame, arrows=arrows, vmin=vmin, vmax=vmax, colorbar=False,
                 limits=lims, **draw_kw)
        ax.set_position(ax_rect)      # set_aspect may not move it: the box already fits

    writer: animation.AbstractMovieWriter | None = None
    if suffix == ".gif" and animation.writers.is_available("pillow"):
        writer = animation.PillowWriter(fps=fps)  # type: ignore[arg-type]  # float fps works
    elif suffix == ".mp4" and animation.writers.is_available("ffmpeg"):
        writer = animation.FFMpegWriter(fps=fps)  # type: ignore[arg-type]
    try:
        if writer is None:
            folder = path.with_name(path.stem + "_frames")
            folder.mkdir(parents=True, exist_ok=True)
            warnings.warn(f"no {'ffmpeg' if suffix == '.mp4' else 'pillow'} movie writer: "
                          f"wrote {len(sources)} PNG frames into {folder}", RuntimeWarning,
                          stacklevel=2)
            for i, k in enumerate(order):
                draw(k)
                save_figure(fig, folder / f"frame_{i:05d}.png", dpi=dpi, bbox_inches=None)
            return folder
        with writer.saving(fig, str(path), dpi):
            for k in order:
                draw(k)
                writer.grab_frame()
        return path
    finally:
        plt.close(fig)








