"""Pictures of a :class:`dem.studies.Convection` study (thesis ch. 5): the bed,
its surface and long-term velocity (figs 5.1-5.4), the fits (5.1)/(5.2) (fig
5.5), u(y) and the centreline v(y) (figs 5.6, 5.7), Delta y_w against Gamma
(the onset), the trends of figs 5.8-5.13, the wall forces and collisions by
phase (figs 5.14-5.16) and the phase velocities of fig 5.17.

:func:`plot_convection_study` draws a study's own picture into one Axes (what
``ConvectionResult.plot`` calls); the ``figure_*`` functions compose the
thesis's multi-panel figures from one or more studies and return the Figure
(None when the study has no finished run).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from bounceball.validation import check_ax

from ..analysis import convection as cv
from ..analysis import convection_thesis as ct
from ..analysis import fields as fl
from ..analysis.trends import seed_mean, slope
from .bed import draw_bed
from .fields import plot_long_term_velocity, plot_phase_velocity, plot_surface_profile

__all__ = ["plot_convection_study", "figure_cells", "figure_heap", "figure_profile",
           "figure_onset", "figure_trends", "figure_forces", "figure_phase_velocity"]

TWO_PI = 2 * math.pi
#: what plot_convection_study draws per sweep when no quantity is given
_DEFAULT_QUANTITY = {"width": "w_d", "depth": "h_d", "drive": "w_jd", "wall_friction": "w_jd",
                     "restitution": "w_jd", "periodic": "w_jd"}
_X = {"width": ("width_d", "W/d"), "depth": ("h0_d", "h0/d"),
      "drive": ("aw", "a ω / (g d)^½"), "wall_friction": ("mu_pw", "μ_pw"),
      "restitution": ("e", "ε = ε_pp = ε_pw"), "periodic": ("lateral", "sides")}
_YLABEL = {"h_d": "h/d", "w_d": "w/d", "w_jd": "w j_d (particles/cycle)",
           "dy_w_d": "Δy_w / d per cycle (3.3)", "j_d_d": "j_d d (particles/cycle)"}


def _new(ax, figsize=(6.0, 4.0)):
    ax = check_ax(ax)
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots(figsize=figsize)
    return ax


def _check_result(result):
    from ..studies.convection import ConvectionResult
    if not isinstance(result, ConvectionResult):
        raise TypeError(f"result must be a dem.studies.ConvectionResult, got "
                        f"{type(result).__name__}")
    return result


def _first_seed(rows):
    """The runs of the lowest seed (a figure draws one bed; the numbers use every seed)."""
    return rows[rows["seed"] == rows["seed"].min()] if "seed" in rows and len(rows) else rows


def _legend(ax, **kw):
    """A legend when the axes have labelled artists (a study not run has none)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(**kw)


def _errbar(ax, x, r, col, label=None, **kw):
    ax.errorbar(x, r[col], yerr=r[col + "_err"], fmt="o-", ms=4, capsize=2, label=label, **kw)


def _slope_txt(s, e) -> str:
    return f"slope {s:.3g} ± {e:.2g}" if np.isfinite(s) else "fewer than 2 beds run: no slope"


def plot_convection_study(result, ax=None, *, quantity: str | None = None):
    """One Axes of a study: the long-term velocity with its cells (``cells``,
    ``profile``, ``heap``: the first run), Delta y_w against Gamma (``onset``),
    the wall forces by phase (``forces``), or ``quantity`` (``h_d``, ``w_d``,
    ``w_jd``, ``dy_w_d``, ``j_d_d``; default per sweep) against the swept value
    with its errors and the weighted slope in the title."""
    result = _check_result(result)
    if quantity is not None and quantity not in _YLABEL:
        raise ValueError(f"quantity must be one of {list(_YLABEL)} or None, got {quantity!r}")
    ax = _new(ax)
    r = result.ok
    if r.empty:
        raise ValueError("the study has no finished run to plot")
    sweep = result.sweep
    if sweep in ("cells", "profile", "heap") and quantity is None:
        row = _first_seed(r).iloc[0]
        field = result.part(row, "ltv")
        if field is None:
            raise ValueError("the run's long-term velocity is not in the store (series)")
        plot_long_term_velocity(field, ax, cells=cv.convection_cells(field))
        ax.set_ylim(-1, row["h0_d"] * 1.15 + 4.0)
        return ax
    if sweep == "onset" and quantity is None:
        return _onset_axes(ax, [result])
    if sweep == "forces" and quantity is None:
        t = result.part(_first_seed(r).iloc[0], "forces")
        if t is None:
            raise ValueError("the run's wall forces are not in the store (series)")
        x = t.phase_fraction
        for col in ("floor", "walls"):
            ax.fill_between(x, t[col] - t[col + "_err"], t[col] + t[col + "_err"], alpha=0.3)
            ax.plot(x, t[col], "-", lw=1, label=col)
        ax.set_xlabel("φ / 2π")
        ax.set_ylabel("vertical force on the bed / m_tot g")
        _legend(ax, fontsize=7, frameon=False)
        return ax
    col = quantity or _DEFAULT_QUANTITY.get(sweep, "w_jd")
    xcol, xlabel = _X.get(sweep, ("gamma", "Γ"))
    r = r.copy()
    if xcol == "aw":
        r["aw"] = [ct.aw_number(p) for _, p in r.iterrows()]
    if xcol == "lateral":
        r["lateral_x"] = (r["lateral"] == "periodic").astype(float)
        xcol = "lateral_x"
    g = seed_mean(r, col, col + "_err" if col != "dy_w_d" else "dy_w_err_d", xcol)
    err = col + "_err" if col != "dy_w_d" else "dy_w_err_d"
    ax.errorbar(g[xcol], g[col], yerr=g[err], fmt="o-", ms=4, capsize=2)
    s, e = slope(g[xcol], g[col], g[err])
    ax.set_xlabel(xlabel if xcol != "lateral_x" else "walls (0), periodic (1)")
    ax.set_ylabel(_YLABEL[col])
    ax.set_title(f"{sweep}: {_slope_txt(s, e)}", fontsize=8)
    ax.axhline(0, color="0.5", lw=0.5)
    return ax


# --------------------------------------------------------------------------- beds
def _bed(ax, res, row, title, top_d):
    """The stored last snapshot of a run, container frame, axes in d."""
    from matplotlib.ticker import FuncFormatter
    d = row["d_mean"]
    W = row["width_d"] * d
    draw_bed(res.part(row, "snapshot"), ax, color_by=None, frame="container", colorbar=False,
             title=False, limits=((-0.02 * W, 1.02 * W), (-1.0 * d, top_d * d)))
    fmt = FuncFormatter(lambda v, _: f"{v / d:g}")
    ax.xaxis.set_major_formatter(fmt)
    ax.yaxis.set_major_formatter(fmt)
    ax.set_title(title, fontsize=8)
    ax.set_xlabel("x/d")
    ax.set_ylabel("y/d")


def _crop(ax, row, above=4.0):
    """Vertical limits from the floor to a few d above the bed."""
    ax.set_ylim(-1, row["h0_d"] * 1.15 + above)


def figure_cells(result):
    """Figs 5.1-5.2: the bed, its surface and mound, the long-term velocity."""
    import matplotlib.pyplot as plt
    r = _check_result(result).ok
    if r.empty:
        return None
    row = _first_seed(r).iloc[0]
    field, prof = result.part(row, "ltv"), result.part(row, "surface")
    cells = cv.convection_cells(field)
    fig, axs = plt.subplots(3, 1, figsize=(8, 9.5), gridspec_kw={"height_ratios": [1.1, 0.8, 1.3]})
    _bed(axs[0], result, row, f"fig 5.1: bed after {int(row.cycles)} cycles, Γ = {row.gamma:g}, "
                              f"W/d = {row.width_d:g}, h0/d = {row.h0_d:g}", row.h0_d * 1.5 + 3)
    plot_surface_profile(prof, axs[1])
    m = fl.mound(prof)
    axs[1].set_title(f"surface at phase 0 over {int(m['n_samples'])} cycles: mound "
                     f"{m['height'] / row.d_mean:.2f} d ± {m['stderr'] / row.d_mean:.2f} d "
                     f"({'detected' if m['detected'] else 'not detected'})", fontsize=8)
    plot_long_term_velocity(field, axs[2], cells=cells)
    _crop(axs[2], row)
    axs[2].set_title(f"fig 5.2: long-term velocity over {int(field.n_cycles)} cycles "
                     f"(Δy_w = {row.dy_w_d:.3f} ± {row.dy_w_err_d:.3f} d/cycle)", fontsize=8)
    fig.tight_layout()
    return fig


def figure_heap(result):
    """Fig 5.3: the beds, long-term velocities and surfaces with and without Gamma_h."""
    import matplotlib.pyplot as plt
    r = _check_result(result).ok
    if r.empty:
        return None
    fig, axs = plt.subplots(3, 2, figsize=(11, 8), gridspec_kw={"height_ratios": [1, 1, 0.8]})
    for j, (_, row) in enumerate(_first_seed(r).sort_values("gamma_h",
                                                            ascending=False).iterrows()):
        lab = f"Γ_v = {row.gamma:g}, Γ_h = {row.gamma_h:g}"
        _bed(axs[0, j], result, row, f"bed after {int(row.cycles)} cycles, {lab}",
             row.h0_d * 2.2 + 3)
        field = result.part(row, "ltv")
        plot_long_term_velocity(field, axs[1, j])
        axs[1, j].set_ylim(-1, row.h0_d * 2.2 + 3)
        axs[1, j].set_title(f"long-term velocity over {int(field.n_cycles)} cycles, {lab}",
                            fontsize=8)
        prof = result.part(row, "surface")
        h = prof.height.values[0] / row.d_mean
        x = prof.x.values / row.d_mean
        axs[2, 0].plot(x, h, label=f"{lab}: right − left {row.tilt_d:+.2f} ± {row.tilt_err_d:.2f} d")
    axs[2, 0].set_xlabel("x/d")
    axs[2, 0].set_ylabel("surface height/d (phase 0)")
    _legend(axs[2, 0], fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    axs[2, 1].axis("off")
    fig.suptitle("fig 5.3 (Table 5.1): vertical + horizontal drive heaps to one side; "
                 "without the horizontal drive the bed stays level", fontsize=9)
    fig.tight_layout()
    return fig


def _draw_fits(draw, field, f, d):
    prof = f["profile"]
    W = float(field.attrs["width"])
    draw.plot(prof.x / W, prof.values / d, "o", ms=3, color="k", label="DEM (long-term v at h)")
    for model, ls in (("cosh", "-"), ("bessel", "--")):
        fit = f[model]
        xs = np.linspace(0, W, 300)
        draw.plot(xs / W, fit.predict(xs) / d, ls,
                  label=f"({'5.1' if model == 'cosh' else '5.2'}) {model}: v_c/d = "
                        f"{fit.v_c / d:.3f}, B/d = {fit.B / d:.2g}, x_c/d = {fit.x_c / d:.2f}")
    draw.axhline(0, color="0.5", lw=0.6)
    draw.set_xlabel("x/W")
    draw.set_ylabel("v/d per cycle")
    draw.set_title(f"fig 5.5: vertical long-term velocity at h/d = {f['h'] / d:.1f}", fontsize=8)
    _legend(draw, fontsize=6.5, loc="lower center", framealpha=0.9)
    draw.set_ylim(np.nanmin(prof.values / d) * 1.3 - 0.02, np.nanmax(prof.values / d) * 1.5 + 0.02)


def figure_profile(result, *, block_fits: bool = True):
    """Figs 5.4-5.7: two cells, the fits (5.1)/(5.2), u(y) at the right cell, v(y)."""
    import matplotlib.pyplot as plt
    r = _check_result(result).ok
    if r.empty:
        return None
    row = _first_seed(r).iloc[0]
    d = row.d_mean
    field = result.part(row, "ltv")
    cells = cv.convection_cells(field)
    fig = plt.figure(figsize=(11, 8))
    gs = fig.add_gridspec(2, 3, width_ratios=[1.2, 1, 1])
    ax = fig.add_subplot(gs[:, 0])
    plot_long_term_velocity(field, ax, cells=cells)
    _crop(ax, row)
    ax.set_title(f"fig 5.4: W/d = {row.width_d:g}, h0/d = {row.h0_d:g}, Γ = {row.gamma:g}\n"
                 f"{int(field.n_cycles)} cycles; cells: h, w (red)", fontsize=8)
    ax5 = fig.add_subplot(gs[0, 1:])
    f = ct.fits(result, row, block_fits=block_fits)
    if f is not None:
        _draw_fits(ax5, field, f, d)
    ax6 = fig.add_subplot(gs[1, 1])
    right = cells.loc["right"]
    if right.found:
        u = cv.horizontal_profile(field, float(right.x_centre), min_occupancy=0.5)
        ax6.plot(u.values / d, u.y / d, "o-", ms=3)
        ax6.axhline(right.h / d, color="tab:red", lw=0.8, ls=":")
        ax6.set_title(f"fig 5.6: u at the right cell, x/d = {right.x_centre / d:.1f}", fontsize=8)
    ax6.axvline(0, color="0.5", lw=0.6)
    ax6.set_xlabel("u/d per cycle")
    ax6.set_ylabel("y/d")
    ax7 = fig.add_subplot(gs[1, 2])
    # v(y) on the centreline: horizontal_profile reads ``u``, so hand it v as u
    v = cv.horizontal_profile(field.assign(u=field.v), 0.5 * float(field.attrs["width"]),
                              min_occupancy=0.5)
    ax7.plot(v.y / d / row.h0_d, v.values / d, "o-", ms=3)
    ax7.axhline(0, color="0.5", lw=0.6)
    ax7.set_xlabel("y/h0")
    ax7.set_ylabel("centreline v/d per cycle")
    ax7.set_title("fig 5.7: centreline vertical velocity", fontsize=8)
    fig.tight_layout()
    return fig


# --------------------------------------------------------------------------- onset
def _onset_axes(ax, results):
    marks = {"walls": "o-", "periodic": "s--"}
    for k, res in enumerate(results):
        r = res.ok
        if r.empty:
            continue
        col = f"C{2 * k}"
        s = seed_mean(r, "dy_w_d", "dy_w_err_d", ["lateral", "gamma"])
        bed = f"{r.preset.iloc[0]} (W/d = {r.width_d.iloc[0]:g}, h0/d = {r.h0_d.iloc[0]:g}, " \
              f"μ_pw = {r.mu_pw.iloc[0]:g})"
        for lat, g in s.groupby("lateral"):
            ax.errorbar(g.gamma, g.dy_w_d, yerr=g.dy_w_err_d, fmt=marks[lat], ms=4, capsize=2,
                        color=col if lat == "walls" else "0.4" if k == 0 else "0.7",
                        label=f"{lat}, {bed}")
    ax.axhline(0, color="k", lw=0.6)
    ax.axvline(1.0, color="0.6", lw=0.6, ls=":")
    ax.set_xlabel("Γ")
    ax.set_ylabel("Δy_w / d per cycle (3.3)")
    return ax


def figure_onset(results):
    """Delta y_w (3.3) against Gamma, walls and periodic sides, for one or more beds."""
    import matplotlib.pyplot as plt
    results = [_check_result(r) for r in results]
    fig, ax = plt.subplots(figsize=(7, 4))
    _onset_axes(ax, results)
    ax.set_title("side-wall convection onset: Δy_w < 0 with walls for Γ > 1, ≈ 0 periodic",
                 fontsize=9)
    _legend(ax, fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    return fig


# --------------------------------------------------------------------------- trends
def _trend_panel(ax, r, x, col, xlabel, ylabel, fig_, title):
    r = ct.seed_points(r, [x], [col])               # seed means, as the numbers
    _errbar(ax, r[x], r, col)
    s, e = slope(r[x], r[col], r[col + "_err"])
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(f"{fig_}: {title}{_slope_txt(s, e)}", fontsize=8)


def figure_trends(results: dict):
    """Figs 5.8-5.13 in six panels from the studies of ``results`` (keys: the
    sweeps ``width``, ``depth``, ``drive``, ``wall_friction``, ``restitution``,
    ``periodic``; a missing or empty one leaves its panel empty). Each point is
    the mean over its seeds (:func:`dem.analysis.convection_thesis.seed_points`),
    the slopes those of ``dem_ch5.json``."""
    import matplotlib.pyplot as plt
    if not isinstance(results, dict):
        raise TypeError(f"results must be a dict of sweep -> ConvectionResult, got "
                        f"{type(results).__name__}")
    ok = {k: _check_result(v).ok for k, v in results.items()}
    empty = pd.DataFrame()
    fig, axs = plt.subplots(2, 3, figsize=(12, 7))
    r = ok.get("width", empty)
    if len(r):
        r = ct.seed_points(r, ["h0_d", "width_d"], ["w_d"])
        for h0, g in r.groupby("h0_d"):
            g = g.sort_values("width_d")
            _errbar(axs[0, 0], g.width_d, g, "w_d", label=f"h0/d = {h0:g}")
    axs[0, 0].set_xlabel("W/d")
    axs[0, 0].set_ylabel("w/d")
    axs[0, 0].set_title("fig 5.8: boundary layer width", fontsize=8)
    _legend(axs[0, 0], fontsize=7, frameon=False)
    r = ok.get("depth", empty)
    if len(r):
        r = r.sort_values("h0_d")
        _trend_panel(axs[0, 1], r, "h0_d", "h_d", "h0/d", "h/d", "fig 5.9",
                     f"cell centre height, W/d = {r.width_d.iloc[0]:g}; ")
    r = ok.get("drive", empty).copy()
    if len(r):
        r["aw"] = [ct.aw_number(p) for _, p in r.iterrows()]
        r = ct.seed_points(r, ["gamma", "frequency"], ["h_d", "w_jd"], extra=["aw"])
        r = r.sort_values("aw")
        for ax, col, fig_ in ((axs[0, 2], "h_d", "fig 5.10"), (axs[1, 0], "w_jd", "fig 5.11")):
            for f, g in r.groupby("frequency"):
                _errbar(ax, g.aw, g, col, label=f"f = {f:g} Hz")
            s, e = slope(r.aw, r[col], r[col + "_err"])
            ax.set_xlabel("a ω / (g d)^½")
            ax.set_ylabel("h/d" if col == "h_d" else "w j_d (particles/cycle)")
            ax.set_title(f"{fig_}: {_slope_txt(s, e)}", fontsize=8)
            _legend(ax, fontsize=7, frameon=False)
    r = ok.get("wall_friction", empty)
    if len(r):
        _trend_panel(axs[1, 1], r.sort_values("mu_pw"), "mu_pw", "w_jd", "μ_pw",
                     "w j_d (particles/cycle)", "fig 5.12", "")
    r = ok.get("restitution", empty)
    if len(r):
        _trend_panel(axs[1, 2], r.sort_values("e"), "e", "w_jd", "ε = ε_pp = ε_pw",
                     "w j_d (particles/cycle)", "fig 5.13", "")
    for _, p in ok.get("periodic", empty).iterrows():
        if p.lateral == "periodic":
            axs[1, 1].errorbar([0.0], [p.w_jd], yerr=[p.w_jd_err], fmt="s", color="C3",
                               label="periodic sides")
            _legend(axs[1, 1], fontsize=7, frameon=False)
    for ax in axs.flat:
        ax.axhline(0, color="0.5", lw=0.5)
    fig.suptitle("Table 5.2 studies (data: mean of the two cells and of the seeds ± the "
                 "larger of block and seed error)", fontsize=9)
    fig.tight_layout()
    return fig


# --------------------------------------------------------------------------- forces
def figure_forces(result):
    """Figs 5.14-5.16: floor and wall forces by phase, the wall shear in flight,
    the wall collision rate and the wall impulses."""
    import matplotlib.pyplot as plt
    r = _check_result(result).ok
    if r.empty:
        return None
    row = _first_seed(r).iloc[0]
    t = result.part(row, "forces")
    x = t.phase_fraction
    fig, axs = plt.subplots(2, 2, figsize=(11, 6.5))
    for ax, col, title in ((axs[0, 0], "floor", "fig 5.14a: floor"),
                           (axs[0, 1], "walls", "fig 5.14b: side walls (shear)")):
        ax.fill_between(x, t[col] - t[col + "_err"], t[col] + t[col + "_err"], alpha=0.3)
        ax.plot(x, t[col], "-", lw=1)
        ax.set_title(title, fontsize=8)
        ax.set_xlabel("φ / 2π")
        ax.set_ylabel("vertical force on the bed / m_tot g")
    fly = t[t.in_flight.astype(bool)]
    ax = axs[1, 0]
    lo = max(0.0, fly.phase_fraction.min() - 0.05) if len(fly) else 0.0
    hi = min(1.0, fly.phase_fraction.max() + 0.05) if len(fly) else 1.0
    sel = (x >= lo) & (x <= hi)
    for col, c in (("walls", "C1"), ("left", "C2"), ("right", "C4")):
        ax.errorbar(x[sel], t[col][sel], yerr=t[col + "_err"][sel], fmt=".-", ms=3, lw=0.8,
                    color=c, capsize=1.5, label=col)
    if len(fly):
        ax.axvspan(fly.phase_fraction.min(), fly.phase_fraction.max(), color="0.9", zorder=0,
                   label="in flight (floor < 2 % weight)")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("φ / 2π")
    ax.set_ylabel("wall force on the bed / m_tot g")
    ax.set_title("fig 5.15: wall shear while in flight (enlarged)", fontsize=8)
    _legend(ax, fontsize=7, frameon=False)
    ax = axs[1, 1]
    imp = {k[8:]: row[k] for k in row.index if k.startswith("impulse_")}
    coll = ct.collisions(result, row)
    spc = int(row.samples_per_cycle)
    if coll is not None:
        ax.plot(x, coll["rate"], "-", lw=1, color="C3", label="both side walls")
        for c in ("left_collisions", "right_collisions"):
            if c in t:
                ax.plot(x, t[c] * spc * row.frequency, lw=0.6, alpha=0.6, label=c.split("_")[0])
        for ph, ls in ((coll["takeoff_phase"], ":"), (coll["apex_phase"], "--"),
                       (coll["landing_phase"], ":")):
            ax.axvline(ph / TWO_PI, color="0.3", lw=0.8, ls=ls)
        ax.set_xlabel("φ / 2π")
        ax.set_ylabel("wall collisions per second")
        ax.set_title(f"fig 5.16: wall collision rate (dotted: take-off, landing; dashed: apex); "
                     f"falling/rising = {coll['ratio']:.2f} ± {coll['ratio_err']:.2f}", fontsize=8)
        _legend(ax, fontsize=7, frameon=False)
    else:
        ax.axis("off")
    ax.text(0.02, 0.98 if coll is None else 0.97,
            "wall shear impulse per cycle / (m_tot g T):\n"
            f"  in flight   {imp['walls_flight']:+.4f} ± {imp['walls_flight_err']:.4f}\n"
            f"  on the base {imp['walls_ground']:+.4f} ± {imp['walls_ground_err']:.4f}\n"
            f"  whole cycle {imp['walls_cycle']:+.4f} ± {imp['walls_cycle_err']:.4f}\n"
            f"floor + walls = {imp['total_cycle']:.3f} ± {imp['total_cycle_err']:.3f} (1)",
            va="top", fontsize=6.5, family="monospace", transform=ax.transAxes,
            bbox=dict(facecolor="white", alpha=0.8, lw=0))
    fig.suptitle(f"Table 5.2 bed, W/d = {row.width_d:g}, h0/d = {row.h0_d:g}, Γ = {row.gamma:g}, "
                 f"f = {row.frequency:g} Hz: forces averaged over {int(row.impulse_n_cycles)} cycles",
                 fontsize=9)
    fig.tight_layout()
    return fig


def figure_phase_velocity(result):
    """Fig 5.17: velocities relative to the centre of mass at the six phases."""
    import matplotlib.pyplot as plt
    r = _check_result(result).ok
    if r.empty:
        return None
    row = _first_seed(r).iloc[0]
    pv = result.part(row, "phase")
    if pv is None:
        return None
    ph = pv.phase.values
    fig, axs = plt.subplots(2, 3, figsize=(12, 5.5))
    for ax, p in zip(axs.flat, ph, strict=False):
        plot_phase_velocity(pv, float(p), ax)
        ax.set_ylim(-1, row.h0_d * 1.5 + 2)
        ax.title.set_fontsize(8)
    for ax in list(axs.flat)[len(ph):]:
        ax.axis("off")
    fig.suptitle("fig 5.17: velocities relative to the centre of mass, averaged over "
                 f"{int(pv.n_samples.values.min())} cycles (arrows scaled per panel)", fontsize=9)
    fig.tight_layout()
    return fig
