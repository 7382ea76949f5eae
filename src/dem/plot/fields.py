"""Pictures of the fields of :mod:`dem.fields`: long-term velocity (figs 5.2, 5.4),
surface profiles and phase velocities.
"""
from __future__ import annotations

from ..analysis.fields import _check_choice, _check_field, _check_phase
from ..constants import TWO_PI
import numpy as np
import xarray as xr
from bounceball.validation import check_int, check_real


# --------------------------------------------------------------------------- plots
def _length_scale(ds):
    d = ds.attrs.get("d_mean")
    return (float(d), "/d") if d else (1.0, " [m]")


def _new_axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots(figsize=(7, 4))
    return ax


def _draw_container(ax, ds, scale, top):
    if not int(ds.attrs.get("periodic", 0)):
        W = float(ds.attrs["width"]) / scale
        ax.plot([0, 0, W, W], [top, 0, 0, top], color="k", lw=1.5)
    else:
        ax.axhline(0, color="k", lw=1.5)


def plot_long_term_velocity(field: xr.Dataset, ax=None, *, kind: str = "quiver",
                            scale: float | None = None, min_occupancy: float = 0.5,
                            cells=None):
    """Quiver (thesis figs 5.2, 5.4) or streamline plot of the long-term
    velocity; lengths in particle diameters when ``attrs["d_mean"]`` is known.

    Parameters
    ----------
    field : long-term velocity Dataset
    kind : ``"quiver"`` or ``"streamlines"``
    scale : float, optional
        Quiver arrow length per (displacement per cycle), in plot lengths
        (default: the 90th-percentile arrow one cell long, so that a few
        fast surface cells do not shrink the rest; the thesis also scales).
    min_occupancy : float
        Draw only cells occupied in at least this fraction of the cycles.
    cells : DataFrame, optional
        :func:`dem.analysis.convection.convection_cells` output: the centres and the
        boundary-layer widths are marked (fig 5.4).

    Returns
    -------
    matplotlib.axes.Axes
    """
    _check_field(field)
    _check_choice("kind", kind, ("quiver", "streamlines"))
    min_occupancy = check_real("min_occupancy", min_occupancy, low=0.0, high=1.0)
    if scale is not None:
        scale = check_real("scale", scale, low=0.0, low_open=True)
    ax = _new_axes(ax)
    L, unit = _length_scale(field)
    x = field.x.values / L
    y = field.y.values / L
    ok = (field.occupied / field.n_cycles >= min_occupancy).values
    u = np.where(ok, field.u.values, np.nan) / L
    v = np.where(ok, field.v.values, np.nan) / L
    if kind == "quiver":
        speed = float(np.nanpercentile(np.hypot(u, v)[ok], 90)) if np.any(ok) else 0.0
        s = scale if scale is not None else (float(field.attrs["cell_size"]) / L / speed
                                             if speed > 0 else 1.0)
        X, Y = np.meshgrid(x, y)
        ax.quiver(X[ok], Y[ok], u[ok] * s, v[ok] * s, angles="xy", scale_units="xy", scale=1.0,
                  width=0.003)
    else:
        ax.streamplot(x, y, np.nan_to_num(u), np.nan_to_num(v), density=1.2, linewidth=0.8,
                      color=np.nan_to_num(np.hypot(u, v)), cmap="viridis")
    top = y[ok.any(axis=1)].max() + 1.0 if ok.any() else y[-1]
    _draw_container(ax, field, L, top)
    if cells is not None:
        for side, r in cells.iterrows():
            if not r.get("found", True) or not np.isfinite(r["h"]):
                continue
            xw = 0.0 if side == "left" else float(field.attrs["width"])
            sgn = 1.0 if side == "left" else -1.0
            ax.plot([xw / L, (xw + sgn * r["w"]) / L], [r["h"] / L] * 2, color="tab:red", lw=2)
            ax.plot((xw + sgn * r["w"]) / L, r["h"] / L, "o", color="tab:red")
    ax.set_xlabel("x" + unit)
    ax.set_ylabel("y" + unit)
    ax.set_aspect("equal")
    ax.set_title(f"long-term velocity over {int(field.n_cycles)} cycles")
    return ax


def plot_surface_profile(profile: xr.Dataset, ax=None, *, phase: float | None = None):
    """Mean free-surface height against x with the cycle-to-cycle scatter as a
    band (all phases of the Dataset, or only ``phase``). Returns the Axes."""
    if not isinstance(profile, xr.Dataset) or profile.attrs.get("kind") != "surface_profile":
        raise ValueError("profile must be a surface profile Dataset (SurfaceProfile.dataset())")
    ax = _new_axes(ax)
    L, unit = _length_scale(profile)
    x = profile.x.values / L
    sel: list[int] | range = range(profile.sizes["phase"])
    if phase is not None:
        phase = _check_phase("phase", phase)
        sel = [int(np.argmin(np.abs(profile.phase.values - phase)))]
    for s in sel:
        h = profile.height.values[s] / L
        e = profile.height_std.values[s] / L
        lab = f"phase/2pi = {profile.phase.values[s] / TWO_PI:.2f}"
        line, = ax.plot(x, h, label=lab)
        ax.fill_between(x, h - e, h + e, color=line.get_color(), alpha=0.25, lw=0)
    ax.set_xlabel("x" + unit)
    ax.set_ylabel("surface height" + unit)
    ax.legend(frameon=False)
    return ax


def plot_phase_velocity(velocity: xr.Dataset, phase: float, ax=None, *, cycle_mod: int = 0,
                        scale: float | None = None, min_number: float = 0.2):
    """Quiver of phase-averaged velocities at one phase (thesis fig 5.17);
    cells with a mean number of particles below ``min_number`` are left out.
    Returns the Axes."""
    if not isinstance(velocity, xr.Dataset) or velocity.attrs.get("kind") != "phase_velocity":
        raise ValueError("velocity must be a phase velocity Dataset (PhaseVelocity.dataset())")
    phase = _check_phase("phase", phase)
    if scale is not None:
        scale = check_real("scale", scale, low=0.0, low_open=True)
    min_number = check_real("min_number", min_number, low=0.0)
    d = np.abs(velocity.phase.values - phase)
    if d.min() > 1e-6:
        raise ValueError(f"phase must be one of {list(velocity.phase.values)}, got {phase}")
    v = velocity.isel(phase=int(np.argmin(d)))
    if "cycle_mod" in v.dims:
        v = v.isel(cycle_mod=check_int("cycle_mod", cycle_mod, 0))
    ax = _new_axes(ax)
    L, unit = _length_scale(velocity)
    x, y = velocity.x.values / L, velocity.y.values / L
    ok = (v.number >= min_number).values & np.isfinite(v.vx.values)
    X, Y = np.meshgrid(x, y)
    vx, vy = v.vx.values, v.vy.values
    speed = float(np.nanpercentile(np.hypot(vx[ok], vy[ok]), 90)) if ok.any() else 0.0
    s = scale if scale is not None else (float(velocity.attrs["cell_size"]) / L / speed
                                         if speed > 0 else 1.0)
    ax.quiver(X[ok], Y[ok], vx[ok] * s, vy[ok] * s, angles="xy", scale_units="xy", scale=1.0,
              width=0.003)
    top = y[ok.any(axis=1)].max() + 1.0 if ok.any() else y[-1]
    _draw_container(ax, velocity, L, top)
    ax.set_xlabel("x" + unit)
    ax.set_ylabel("y" + unit)
    ax.set_aspect("equal")
    ax.set_title(f"velocity rel. {velocity.attrs['reference']} at phase/2pi = "
                 f"{float(v.phase) / TWO_PI:.2f}")
    return ax
