"""Pictures of the ball-on-a-plate map: bifurcation diagrams with the
thresholds (4.12)-(4.13) marked, Lyapunov exponents, ball and plate
trajectories (figs 4.6, 7.3), basin maps of coexisting attractors over the
take-off state, and the hopper discharge curve (fig 8.6).

Every function draws into ``ax`` (a new figure when ``None``) and returns the
Axes, so it works the same in scripts and notebooks. Nothing here computes
physics that :mod:`bounceball` does not already compute, except
:func:`basin_map`, which runs :func:`bounceball.flight_times` over a grid of
starts.

Vocabulary on the plots follows :class:`bounceball.Attractor`: a motion
"repeats every p cycles" (``period``, counted in drive cycles) with
``flights_per_period`` flights per repetition.
"""
from __future__ import annotations

from .units import TWO_PI

import math
import pathlib
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from .validation import (check_ax, check_color, check_frame, check_marks, check_text,
                         GAMMA_MAX, VELOCITY_MAX, check_bool, check_count, check_gamma,
                      check_gammas, check_int, check_real, check_restitution)

__all__ = ["save_figure", "mark_thresholds", "threshold_marks", "plot_bifurcation",
           "plot_lyapunov", "plot_trajectory", "BasinMap", "basin_map", "plot_basins",
           "plot_hopper"]

_SUB = str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉")

QUANTITY_LABELS = {
    "flight_time": "flight time  Δt / T",
    "impact_phase": "impact phase  (φ mod 2π) / 2π",
    "separation": "largest separation  (p − b) ω²/g",
    "impact_velocity": "relative impact velocity  w ω/g",
}


MAX_DPI = 2400.0
"""Highest resolution :func:`save_figure` renders at (a 6.5 x 4 inch figure is then
15600 x 9600 pixels, 600 MB of RGBA)."""
MAX_BASIN_CELLS = 1024
"""Most cells along either axis of :func:`basin_map` (about 1.5 ms each: a
1024 x 1024 map takes about 25 min)."""




def _axes(ax, figsize=(6.5, 4.0)):
    ax = check_ax(ax)
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt
    return plt.subplots(figsize=figsize, layout="constrained")[1]










def save_figure(fig, path, *, dpi: float | None = None, **kwargs) -> pathlib.Path:
    """Save ``fig`` so that reruns give identical files: no software or date
    stamp in the metadata (PNG, PDF, SVG), tight bounding box. Returns the path."""
    from matplotlib.figure import Figure
    if not isinstance(fig, Figure):
        raise TypeError(f"fig must be a matplotlib Figure (ax.figure for an Axes), "
                        f"got {type(fig).__name__}")
    if not isinstance(path, (str, pathlib.PurePath)):
        raise TypeError(f"path must be a file name (str or pathlib.Path), got {path!r}")
    path = pathlib.Path(path)
    suffix = path.suffix.lower()
    formats = fig.canvas.get_supported_filetypes()
    if suffix[1:] not in formats:
        raise ValueError(f"path must end in a figure format ({', '.join(sorted(formats))}), "
                         f"got {path.name!r}")
    if not path.parent.is_dir():
        raise ValueError(f"path: folder {path.parent} does not exist")
    if dpi is not None:
        dpi = check_real("dpi", dpi, low=0.0, high=MAX_DPI, low_open=True)
    meta = {".png": {"Software": None}, ".pdf": {"Creator": None, "Producer": None,
                                                 "CreationDate": None},
            ".svg": {"Creator": None, "Date": None}}.get(suffix)
    if meta is not None:
        kwargs.setdefault("metadata", meta)
    kwargs.setdefault("bbox_inches", "tight")
    if dpi is not None:
        kwargs["dpi"] = dpi
    fig.savefig(path, **kwargs)
    return path


# ---------------------------------------------------------------- thresholds
def threshold_marks(restitution: float, gamma_max: float, gamma_min: float = 0.0) -> dict:
    """Named characteristic Gamma values of the map inside ``[gamma_min, gamma_max]``:
    ``Gamma_m`` and ``Gamma'_m`` (4.12)-(4.13) for every m that fits, and for
    the completely inelastic ball (e = 0) also ``Gamma*_m`` (ch. 7.2) and
    ``sqrt(pi^2 + 1)``, where its flight from rest first lasts T.

    Returns ``{label: gamma}`` sorted by Gamma.
    """
    from .bifurcation import gamma_flight_reaches_period, gamma_star
    from .fixed_points import thresholds
    e = check_restitution(restitution)
    gmax = check_gamma(gamma_max, "gamma_max")
    gamma_min = check_real("gamma_min", gamma_min, low=0.0, high=GAMMA_MAX)
    marks = {}
    m = 1
    while True:
        g, gp = thresholds(e, m)
        if g > gmax or m > 20:
            break
        s = str(m).translate(_SUB)
        marks[f"Γ{s}"] = g
        marks[f"Γ'{s}"] = gp
        if e == 0.0:
            try:
                marks[f"Γ*{s}"] = gamma_star(m)
            except RuntimeError:
                pass
        m += 1
    if e == 0.0:
        marks["Δt = T"] = gamma_flight_reaches_period(1)
    return dict(sorted(((k, v) for k, v in marks.items() if gamma_min <= v <= gmax),
                       key=lambda kv: kv[1]))


_MARKS_ATTR = "_bounceball_threshold_marks"   # what mark_thresholds drew on an axes
_LABEL_ROWS = 4                                # rows of names along the top edge
_LINESTYLES = ("--", ":", "-.", (0, (5, 1, 1, 1)))


def _label_rows(items, lo: float, hi: float, n_rows: int = _LABEL_ROWS) -> list[list]:
    """``(name, gamma, colour)`` items, sorted by Gamma, spread over rows so that
    two names of one row are at least 4 % of the width apart (the lowest row
    that has room; the last row takes the rest). With ``n_rows = 2``: a name
    closer than 4 % to its left neighbour goes one row higher (the layout of
    one set of marks, kept so that the committed figures do not change)."""
    if n_rows == 2:
        two: list[list] = [[], []]
        level_prev, g_prev = 1, -math.inf
        for item in items:
            level = 1 if (item[1] - g_prev) / (hi - lo) < 0.04 and level_prev == 0 else 0
            two[level].append(item)
            level_prev, g_prev = level, item[1]
        return two
    rows: list[list] = [[] for _ in range(_LABEL_ROWS)]
    last = [-math.inf] * _LABEL_ROWS
    for item in items:
        g = item[1]
        level = next((r for r in range(_LABEL_ROWS) if (g - last[r]) / (hi - lo) >= 0.04),
                     _LABEL_ROWS - 1)
        rows[level].append(item)
        last[level] = g
    return rows


def mark_thresholds(ax, marks: dict, *, legend: bool = True, top_labels: bool = True,
                    colors=None, legend_kw: dict | None = None, group: str | None = None):
    """Mark Gamma values as dashed vertical lines, named on a top axis (so the
    names never sit on the data) and listed with their values in a legend
    outside the axes on the right.

    Called again on the same axes (two diagrams on one axes, e.g. two
    restitutions) it adds its marks to the earlier ones: one legend lists them
    all, the names along the top are spread over up to four rows so that they
    do not overlap, and each call's lines get their own colours and line style.

    Parameters
    ----------
    ax : matplotlib Axes
    marks : dict
        ``{name: gamma}`` or ``{name: (gamma, description)}``, e.g. from
        :func:`threshold_marks`; the short name goes on the top axis, the
        legend reads ``name = value  (description)``.
    legend, top_labels : bool
        Draw the legend of values / the names along the top edge.
    group : str, optional
        What this call's marks belong to (e.g. ``"e = 0.5"``), added to their
        legend entries.
    """
    check_ax(ax, optional=False)
    norm = check_marks("marks", marks)
    check_bool("legend", legend)
    check_bool("top_labels", top_labels)
    check_text("group", group, optional=True)
    if colors is not None:
        if isinstance(colors, str) or not isinstance(colors, (list, tuple)):
            raise TypeError(f"colors must be a list of colours (one per mark) or None, "
                            f"got {colors!r}")
        if len(colors) < len(norm):
            raise ValueError(f"colors has {len(colors)} colours for {len(norm)} marks")
        for c in colors:
            check_color("colors", c)
    if legend_kw is not None and not isinstance(legend_kw, dict):
        raise TypeError(f"legend_kw must be a dict of matplotlib Legend options or None, "
                        f"got {legend_kw!r}")
    if not norm:
        return ax
    drawn = getattr(ax, _MARKS_ATTR, None)
    if drawn is None:
        drawn = {"entries": [], "artists": [], "calls": 0}
        setattr(ax, _MARKS_ATTR, drawn)
    for artist in drawn["artists"]:         # the earlier calls' names and legend, redrawn
        artist.remove()
    drawn["artists"] = []
    items = sorted(((k, float(v[0])) for k, v in norm.items()), key=lambda kv: kv[1])
    lo, hi = ax.get_xlim()
    first = len(drawn["entries"])
    ls = _LINESTYLES[drawn["calls"] % len(_LINESTYLES)]
    drawn["calls"] += 1
    for i, (name, g) in enumerate(items):
        c = colors[i] if colors is not None else f"C{(first + i) % 10}"
        desc = norm[name][1]
        h = ax.axvline(g, color=c, lw=0.8, ls=ls, zorder=0.5, label="_threshold")
        drawn["entries"].append((name, g, h, f"{name} = {g:.3f}" + (f"  ({desc})" if desc else ""),
                                 group))
    several = drawn["calls"] > 1          # name each entry's set once there are two
    ax.set_xlim(lo, hi)
    entries = drawn["entries"]
    if top_labels:
        # names on secondary top axes (the title moves above them), one per row of names
        inside = sorted(((n, g, h.get_color()) for n, g, h, _, _ in entries if lo <= g <= hi),
                        key=lambda x: x[1])
        for level, row in enumerate(_label_rows(inside, lo, hi, _LABEL_ROWS if several else 2)):
            if not row:
                continue
            top = ax.secondary_xaxis("top")
            top.set_xticks([g for _, g, _ in row], labels=[n for n, _, _ in row])
            top.tick_params(labelsize=7, length=3 + 9 * level, pad=1)
            top.grid(False)
            top.set_gid("threshold_names")
            for lab, (_, _, c) in zip(top.get_xticklabels(), row, strict=True):
                lab.set_color(c)
            if level:
                top.spines["top"].set_visible(False)
            drawn["artists"].append(top)
    if legend:
        from matplotlib.legend import Legend
        kw: dict[str, Any] = dict(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False,
                  handlelength=1.5, borderaxespad=0.0)
        kw.update(legend_kw or {})
        try:
            leg = Legend(ax, [e[2] for e in entries],
                         [e[3] + (f"  [{e[4]}]" if several and e[4] else "") for e in entries],
                         **kw)
        except TypeError as exc:
            raise TypeError(f"legend_kw: {exc}") from None
        ax.add_artist(leg)
        leg.set_clip_on(False)   # add_artist clips to the axes; this legend sits outside
        drawn["artists"].append(leg)
    return ax


# ---------------------------------------------------------------- diagrams
def plot_bifurcation(diagram: pd.DataFrame, ax=None, *, thresholds="auto", hue: str | None = None,
                     color="k", marker: str = ",", markersize: float = 1.0,
                     label: str | None = None):
    """Draw a bifurcation diagram from :func:`bounceball.bifurcation_diagram`.

    Parameters
    ----------
    diagram : pandas.DataFrame
        Columns ``gamma``, ``value`` and ``quantity`` (one quantity);
        ``attrs['restitution']`` is used for the thresholds.
    ax : matplotlib Axes, optional
    thresholds : "auto", dict or None
        ``"auto"``: the thresholds of :func:`threshold_marks` inside the Gamma
        range; a dict ``{name: gamma}``; ``None``: none.
    hue : str, optional
        Column to colour the points by (e.g. a sweep direction or start label).
    color, marker, markersize, label :
        Style of the points (default: one pixel each); impact phases are
        drawn divided by 2 pi. With ``label`` (or ``hue``) a legend is drawn
        outside the axes, lower right.

    Returns
    -------
    matplotlib Axes
    """
    check_frame("diagram", diagram, ("gamma", "value"), "bounceball.bifurcation_diagram")
    if thresholds is not None and not (isinstance(thresholds, str) and thresholds == "auto"):
        if isinstance(thresholds, str):
            raise ValueError(f"thresholds must be 'auto', a dict or None, got {thresholds!r}")
        thresholds = check_marks("thresholds", thresholds)
    if hue is not None and (not isinstance(hue, str) or hue not in diagram.columns):
        raise ValueError(f"hue must be None or a column of the diagram "
                         f"({', '.join(map(str, diagram.columns))}), got {hue!r}")
    check_color("color", color)
    from matplotlib.markers import MarkerStyle
    try:
        MarkerStyle(marker)
    except (ValueError, TypeError):
        raise ValueError(f"marker must be a matplotlib marker (',', '.', 'o' ...), "
                         f"got {marker!r}") from None
    markersize = check_real("markersize", markersize, low=0.0, high=1000.0)
    check_text("label", label, optional=True)
    ax = _axes(ax)
    quantity = str(diagram["quantity"].iloc[0]) if "quantity" in diagram and len(diagram) else ""
    scale = 1.0 / TWO_PI if quantity == "impact_phase" else 1.0
    groups = [(None, diagram)] if hue is None else list(diagram.groupby(hue, sort=False))
    for i, (key, grp) in enumerate(groups):
        c = color if hue is None else f"C{i % 10}"
        ax.plot(grp["gamma"], grp["value"] * scale, ls="none", marker=marker, ms=markersize,
                mew=0, lw=0, color=c, rasterized=True)
        text = label if hue is None else f"{hue} = {key}"
        if text is not None:   # a visible legend marker (a pixel would not show)
            ax.plot([], [], ".", ms=5, color=c, label=text)
    ax.set_xlabel("Γ = aω²/g")
    ax.set_ylabel(QUANTITY_LABELS.get(quantity, quantity or "value"))
    if quantity == "impact_phase":
        ax.set_ylim(0, 1)
    if len(diagram):
        g0, g1 = float(diagram["gamma"].min()), float(diagram["gamma"].max())
        pad = 0.01 * (g1 - g0 or 1.0)
        ax.set_xlim(g0 - pad, g1 + pad)
    if thresholds is not None:
        if isinstance(thresholds, str):
            e = diagram.attrs.get("restitution")
            lo, hi = ax.get_xlim()
            marks = threshold_marks(e, min(hi, GAMMA_MAX), max(lo, 0.0)) if e is not None else {}
        else:
            marks = thresholds
        e = diagram.attrs.get("restitution")
        mark_thresholds(ax, marks, group=None if e is None else f"e = {float(e):g}")
    if hue is not None or label is not None:
        ax.legend(loc="lower left", bbox_to_anchor=(1.01, 0.0), fontsize=7, frameon=False,
                  borderaxespad=0.0)
    return ax


def plot_lyapunov(lyapunov: pd.DataFrame, ax=None, *, color="C3"):
    """Largest Lyapunov exponent per impact against Gamma
    (:func:`bounceball.lyapunov_sweep`). Finite values are dots; Gamma values
    where the motion rides the plate (lambda = -inf, superstable) are a rug
    along the bottom edge, so they do not stretch the scale."""
    check_frame("lyapunov", lyapunov, ("gamma", "lyapunov"), "bounceball.lyapunov_sweep")
    check_color("color", color)
    ax = _axes(ax, (6.5, 2.0))
    lam = lyapunov["lyapunov"].to_numpy(float)
    g = lyapunov["gamma"].to_numpy(float)
    fin = np.isfinite(lam)
    ax.plot(g[fin], lam[fin], ".", ms=2.5, color=color, label="λ (finite)")
    ax.axhline(0.0, color="k", lw=0.6)
    if (~fin).any():
        import matplotlib.transforms as mt
        tr = mt.blended_transform_factory(ax.transData, ax.transAxes)
        ax.plot(g[~fin], np.full((~fin).sum(), 0.04), "|", ms=5, color="C2", transform=tr,
                label="λ = −∞: rides the plate (superstable)")
    if not fin.any():
        ax.set_ylim(-1, 1)
    else:
        lo, hi = lam[fin].min(), lam[fin].max()
        span = max(hi - lo, 0.1)
        ax.set_ylim(min(lo, 0.0) - 0.25 * span, max(hi, 0.0) + 0.1 * span)
    ax.set_xlabel("Γ = aω²/g")
    ax.set_ylabel("λ per impact")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False,
              borderaxespad=0.0)
    return ax


def plot_trajectory(trajectory, ax=None, *, ball_label: str = "ball  P(φ)",
                    plate_label: str = "plate  B = Γ sin φ", color="C3"):
    """Ball and plate heights (P units) against time in drive periods, from
    :func:`bounceball.trajectory` (a ``Trajectory`` or its ``to_frame()``).
    Time starts at 0 at the first sample."""
    if hasattr(trajectory, "to_frame") and not isinstance(trajectory, pd.DataFrame):
        trajectory = trajectory.to_frame()
    check_frame("trajectory", trajectory, ("phase", "ball", "plate"),
                 "bounceball.trajectory, or its to_frame()")
    check_text("ball_label", ball_label)
    check_text("plate_label", plate_label)
    check_color("color", color)
    ax = _axes(ax, (6.5, 2.5))
    t = (trajectory["phase"] - trajectory["phase"].iloc[0]) / TWO_PI
    ax.plot(t, trajectory["plate"], color="0.4", lw=1, label=plate_label)
    ax.plot(t, trajectory["ball"], color=color, lw=1.3, label=ball_label)
    ax.set_xlabel("time / T")
    ax.set_ylabel("height  P = p ω²/g")
    return ax


# ---------------------------------------------------------------- basins
@dataclass(frozen=True)
class BasinMap:
    """Which attractor each take-off state leads to, on a grid of
    (take-off phase, take-off velocity relative to the plate).

    Attributes
    ----------
    gamma, restitution : float
    phase : ndarray (n_phase,)
        Cell centres in [0, 2 pi) [rad].
    relative_velocity : ndarray (n_velocity,)
        Cell centres in (0, max_relative_velocity), dimensionless ``u = V - Gamma cos(phase)``.
    label : ndarray (n_velocity, n_phase) of int
        Row of :attr:`attractors` reached from each cell.
    start_phase, start_relative_velocity : ndarray (n_velocity, n_phase)
        The start actually used in each cell (its centre, or the jittered point).
    attractors : pandas.DataFrame
        One row per attractor: ``label``, ``kind``, ``period`` (drive cycles),
        ``flights_per_period``, ``flight_times`` (tuple, T), ``chatter``,
        ``lyapunov``, ``n_points``, ``share`` of the grid's starts and
        ``share_err`` (see :func:`basin_map`).
    jitter : bool
        Each cell was sampled at a random point (True) or at its centre.
    """

    gamma: float
    restitution: float
    phase: np.ndarray
    relative_velocity: np.ndarray
    label: np.ndarray
    attractors: pd.DataFrame
    jitter: bool
    start_phase: np.ndarray
    start_relative_velocity: np.ndarray

    def to_frame(self) -> pd.DataFrame:
        """Tidy table: one row per cell (``phase``, ``relative_velocity``, ``label``)."""
        ph, u = np.meshgrid(self.phase, self.relative_velocity)
        return pd.DataFrame({"phase": ph.ravel(), "relative_velocity": u.ravel(),
                             "label": self.label.ravel()})


def basin_map(gamma: float, restitution: float, n_phase: int = 48, n_velocity: int = 32, *,
              max_relative_velocity: float | None = None, jitter: bool = True, seed: int = 0,
              **flight_kwargs) -> BasinMap:
    """Basins of the coexisting attractors over the take-off state.

    The square ``[0, 2 pi) x (0, max_relative_velocity)`` of take-off phase
    and take-off velocity *relative to the plate* (the same starts as
    :func:`bounceball.attractors`; default ``2 (Gamma + pi)``) is cut into
    ``n_phase x n_velocity`` cells. From one start per cell
    :func:`bounceball.flight_times` finds the attractor; starts reaching the
    same :meth:`Attractor.signature` share a label.

    With ``jitter=True`` (default) each cell's start is drawn uniformly inside
    the cell (seeded): stratified sampling, so a share is an unbiased estimate
    of the attractor's share of the square, and the binomial standard error
    ``sqrt(p (1 - p) / n)`` reported as ``share_err`` bounds its standard
    deviation from above. With ``jitter=False`` the cell centres are used and
    ``share_err`` is the same binomial figure (then only indicative).

    Parameters
    ----------
    gamma, restitution : float
    n_phase, n_velocity : int
        Grid size (>= 2 each); cost is about 1.5 ms per cell.
    max_relative_velocity : float, optional
    jitter : bool
    seed : int
        Seed of the jitter.
    **flight_kwargs
        Passed to :func:`bounceball.flight_times` (``n_transient``, ``min_flight_time`` ...).

    Returns
    -------
    BasinMap
    """
    from .attractor import flight_times
    gamma = check_gamma(gamma)
    restitution = check_restitution(restitution)
    n_phase = check_count("n_phase", n_phase, 2, MAX_BASIN_CELLS)
    n_velocity = check_count("n_velocity", n_velocity, 2, MAX_BASIN_CELLS)
    jitter = check_bool("jitter", jitter)
    check_int("seed", seed, 0)
    if max_relative_velocity is None:
        vmax = 2.0 * (gamma + math.pi)
        if gamma + vmax > VELOCITY_MAX:
            raise ValueError(f"gamma = {gamma!r} is too large for the default velocity range "
                             f"2 (gamma + pi): take-off velocities would exceed "
                             f"{VELOCITY_MAX:g}; give max_relative_velocity")
    else:
        vmax = check_real("max_relative_velocity", max_relative_velocity, low=0.0,
                          low_open=True)
        if gamma + vmax > VELOCITY_MAX:
            raise ValueError(f"max_relative_velocity + gamma must be at most {VELOCITY_MAX:g} "
                             f"(the largest take-off velocity), got {vmax!r} + {gamma!r}")
    dph, du = TWO_PI / n_phase, vmax / n_velocity
    phase_c = (np.arange(n_phase) + 0.5) * dph
    u_c = (np.arange(n_velocity) + 0.5) * du
    rng = np.random.default_rng(seed)
    off = (rng.uniform(-0.5, 0.5, (n_velocity, n_phase, 2)) if jitter
           else np.zeros((n_velocity, n_phase, 2)))
    label = np.empty((n_velocity, n_phase), dtype=np.int64)
    start_ph = phase_c[None, :] + off[:, :, 0] * dph
    start_u = np.maximum(u_c[:, None] + off[:, :, 1] * du, 0.0)
    groups: dict = {}
    for j in range(n_velocity):
        for i in range(n_phase):
            ph, u = float(start_ph[j, i]), float(start_u[j, i])
            att = flight_times(gamma, restitution, ph, u + gamma * math.cos(ph), **flight_kwargs)
            key = att.signature()
            if key not in groups:
                groups[key] = [len(groups), att, 0]
            groups[key][2] += 1
            label[j, i] = groups[key][0]
    n = n_phase * n_velocity
    rows = []
    for lab, att, count in groups.values():
        p = count / n
        rows.append({"label": lab, "kind": att.kind, "period": att.period,
                     "flights_per_period": att.flights_per_period,
                     "flight_times": tuple(float(x) for x in np.round(att.flight_times, 6)),
                     "chatter": att.chatter,
                     "lyapunov": att.lyapunov, "n_points": count, "share": p,
                     "share_err": math.sqrt(p * (1.0 - p) / n)})
    table = pd.DataFrame(rows).sort_values("label", ignore_index=True)
    return BasinMap(gamma, restitution, phase_c, u_c, label, table, bool(jitter), start_ph,
                    start_u)


def _attractor_text(row) -> str:
    ft = row["flight_times"]
    if row["period"] is None or (isinstance(row["period"], float) and math.isnan(row["period"])):
        return f"{row['kind']} (no period found)"
    p = int(row["period"])
    every = "every cycle" if p == 1 else f"every {p} cycles"
    if row["chatter"]:
        longest = f", longest flight {max(ft):.3f} T" if len(ft) else ""
        return f"chattering{longest}, repeats {every}"
    times = ", ".join(f"{x:.3f}" for x in ft[:3]) + (" ..." if len(ft) > 3 else "")
    return f"flights {times} T, repeats {every}"


def plot_basins(basins: BasinMap, ax=None, *, fixed_points: bool = True, cmap="tab10"):
    """Colour each take-off state by the attractor it leads to; the legend
    names each attractor with its share of starts and the share's standard
    error (:func:`basin_map`). The period-1 fixed points (4.10)-(4.11) are
    marked (filled: stable, open: unstable) when ``fixed_points``."""
    if not isinstance(basins, BasinMap):
        raise TypeError(f"basins must be a BasinMap from bounceball.plot.basin_map, "
                        f"got {type(basins).__name__}")
    check_bool("fixed_points", fixed_points)
    import matplotlib
    if not isinstance(cmap, matplotlib.colors.Colormap) and (
            not isinstance(cmap, str) or cmap not in matplotlib.colormaps):
        raise ValueError(f"cmap must be a matplotlib colormap or its name ('tab10', "
                         f"'viridis' ...), got {cmap!r}")
    import matplotlib.colors as mcolors
    from matplotlib.patches import Patch
    ax = _axes(ax, (6.5, 4.0))
    n_lab = len(basins.attractors)
    base = cmap if isinstance(cmap, mcolors.Colormap) else matplotlib.colormaps[cmap]
    colors = [base(i % base.N) for i in range(n_lab)]
    cm = mcolors.ListedColormap(colors)
    dph = basins.phase[1] - basins.phase[0]
    du = basins.relative_velocity[1] - basins.relative_velocity[0]
    extent = (0.0, (basins.phase[-1] + dph / 2) / TWO_PI, 0.0, basins.relative_velocity[-1] + du / 2)
    ax.imshow(basins.label, origin="lower", extent=extent, aspect="auto", cmap=cm,
              vmin=-0.5, vmax=n_lab - 0.5, interpolation="nearest")
    handles = []
    for _, row in basins.attractors.iterrows():
        handles.append(Patch(color=colors[int(row["label"])],
                             label=f"{_attractor_text(row)}: "
                                   f"{100 * row['share']:.1f} ± {100 * row['share_err']:.1f} %"))
    if fixed_points:
        from .fixed_points import fixed_points as fps
        fp = fps(basins.gamma, basins.restitution)
        for _, r in fp[fp["physical"]].iterrows():
            h, = ax.plot(r["phase"] / TWO_PI, r["relative_velocity"], "o", ms=6, mec="k",
                         mfc="k" if r["stable"] else "w",
                         label=f"period-1 fixed point ({'stable' if r['stable'] else 'unstable'})")
            handles.append(h)
    ax.set_xlim(extent[0], extent[1])
    ax.set_ylim(extent[2], extent[3])
    ax.set_xlabel("take-off phase / 2π")
    ax.set_ylabel("take-off velocity relative to the plate  u ω/g")
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(0.0, -0.15), fontsize=7,
              frameon=False, borderaxespad=0.0)
    return ax


# ---------------------------------------------------------------- hopper
def plot_hopper(dphi=(0.05, 0.2, 0.5, 1.0), gammas=None, ax=None):
    """Vibrated-hopper discharge D/D0 against Gamma, (8.5)-(8.6) and their
    extension to flights longer than a cycle (:mod:`bounceball.hopper`), one
    curve per impact duration ``dphi``, by default over Gamma in [0, 4] (the
    range of the thesis's experiments, fig 8.6). Dotted lines mark where the
    bed's flight fills the cycle (``sqrt(pi^2 + 1)``: above it the bed never
    rests and ``D/D0 = sqrt(dphi / 2 pi)``) and the period doubling
    ``Gamma'_1 = sqrt(pi^2 + 4)`` (7.5), when inside the range drawn. Gamma
    values above the model's range (:data:`bounceball.hopper.MODEL_GAMMA_MAX`)
    are left out.

    ``dphi`` may also be one or a list of DataFrames from
    :func:`bounceball.hopper.discharge_curve`."""
    from . import hopper
    gammas = np.linspace(0.0, 4.0, 801) if gammas is None else check_gammas(gammas)
    if isinstance(dphi, np.ndarray) and dphi.ndim == 1:
        dphi = list(dphi)
    items = dphi if isinstance(dphi, (list, tuple)) else [dphi]
    if not items:
        raise ValueError("dphi must hold at least one impact duration (or discharge curve)")
    curves = []
    for it in items:
        if isinstance(it, pd.DataFrame):
            check_frame("dphi", it, ("gamma", "ratio", "dphi"), "bounceball.hopper.discharge_curve")
            curves.append(it)
        else:
            check_real("dphi", it, low=0.0, high=TWO_PI, low_open=True, high_open=True)
    ax = _axes(ax, (6.0, 4.0))
    curves = [it if isinstance(it, pd.DataFrame) else hopper.discharge_curve(gammas, it)
              for it in items]
    for i, c in enumerate(curves):
        if c.empty:
            continue
        d = float(c["dphi"].iloc[0])
        ax.plot(c["gamma"].to_numpy(float), c["ratio"].to_numpy(float), color=f"C{i}",
                label=f"Δφ = {d:g}")
    marks = ((hopper.GAMMA_FLIGHT_FILLS_CYCLE, "0.4", ":",
              f"Γ = {hopper.GAMMA_FLIGHT_FILLS_CYCLE:.3f}: flight fills the cycle\n"
              "(no rest: D/D₀ = √(Δφ/2π))"),
             (hopper.GAMMA_PERIOD_DOUBLING, "0.6", "--",
              f"Γ'₁ = {hopper.GAMMA_PERIOD_DOUBLING:.3f}: period doubling (7.5)"))
    for g_mark, color, ls, label in marks:
        if gammas.min() <= g_mark <= gammas.max():
            ax.axvline(g_mark, color=color, lw=0.8, ls=ls, label=label)
    pad = 0.02 * float(np.ptp(gammas) or 1.0)
    ax.set_xlim(float(gammas.min()) - pad, float(gammas.max()) + pad)
    ax.set_xlabel("Γ = aω²/g")
    ax.set_ylabel("D / D₀")
    ax.set_ylim(0, 1.08)
    ax.legend(fontsize=7, loc="upper right")
    return ax
