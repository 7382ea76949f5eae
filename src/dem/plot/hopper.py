"""Pictures of the vibrated hopper (ch. 8): discharge against velocity and Gamma
(figs 8.2, 8.6), rates by phase, convection and wall shear.
"""
from __future__ import annotations

from ..analysis.discharge import effective_gravity
from ..constants import TWO_PI
from ..hopper import _angle, _check_hopper_scene
import numpy as np
import pandas as pd
from bounceball.validation import check_real
from ..scene import Scene


# --------------------------------------------------------------------------- plots
def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots(figsize=(5, 3.6))
    return ax


def _frame(df, cols, name):
    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"{name} must be a pandas DataFrame, got {type(df).__name__}")
    missing = [c for c in cols if c not in df.columns]
    if missing:
        raise ValueError(f"{name} lacks columns {missing}")


def plot_discharge_vs_velocity(table: pd.DataFrame, ax=None):
    """Fig 8.2: D/D0 against ``a w / sqrt(g d)`` (columns ``velocity``,
    ``ratio``, ``error``), with the thesis's experimental marks (1.05 at 0.3,
    1 at 0.7, 0.75 at 2.8)."""
    _frame(table, ("velocity", "ratio", "error"), "table")
    ax = _axes(ax)
    ax.errorbar(table["velocity"], table["ratio"], yerr=table["error"], fmt="o-", color="C0",
                capsize=3, label="DEM (this code)")
    ax.plot([0.3, 0.7, 2.8], [1.05, 1.0, 0.75], "s", mfc="none", color="k",
            label="experiment (thesis text)")
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel(r"$a\omega/\sqrt{g d}$")
    ax.set_ylabel(r"$\dot D/\dot D_0$")
    ax.legend(fontsize=8)
    return ax


def plot_phase_rate(rates: pd.DataFrame, gamma: float, dphi: float | None = None, ax=None):
    """Fig 8.4: instantaneous rate over D0 per phase bin (``phase``,
    ``ratio``, ``ratio_error``) beside sqrt(g_eff/g) of the model (and
    g_eff/g itself) for ``gamma`` (and ``dphi`` when Gamma > 1)."""
    _frame(rates, ("phase", "ratio", "ratio_error"), "rates")
    ax = _axes(ax)
    x = rates["phase"] / TWO_PI
    ax.errorbar(x, rates["ratio"], yerr=rates["ratio_error"], fmt="o-", capsize=2, color="C0",
                label=r"DEM $\dot d/\dot D_0$")
    phi = np.linspace(0, TWO_PI, 721)[:-1]
    if gamma <= 1.0 or dphi is not None:
        g = effective_gravity(phi, gamma, dphi if dphi is not None else 1.0)
        ax.plot(phi / TWO_PI, np.sqrt(g), color="C3", label=r"model $\sqrt{g_{eff}/g}$ (8.1)-(8.3)")
        ax.plot(phi / TWO_PI, g, color="C3", ls=":", lw=1, label=r"$g_{eff}/g$")
    ax.set_xlabel(r"$\phi/2\pi$")
    ax.set_ylabel(r"$\dot d/\dot D_0$")
    ax.set_title(rf"$\Gamma$ = {gamma:g}", fontsize=9)
    ax.legend(fontsize=7)
    return ax


def plot_discharge_vs_gamma(table: pd.DataFrame, dphi: float, ax=None):
    """Fig 8.6: DEM D/D0 against Gamma (``gamma``, ``ratio``, ``error``)
    beside (8.5)-(8.6) with ``dphi``."""
    from bounceball.hopper import discharge_curve
    _frame(table, ("gamma", "ratio", "error"), "table")
    dphi = check_real("dphi", dphi, low=0.0, high=TWO_PI, low_open=True, high_open=True)
    ax = _axes(ax)
    ax.errorbar(table["gamma"], table["ratio"], yerr=table["error"], fmt="o", capsize=3,
                color="C0", label="DEM")
    g = np.linspace(0.0, max(3.0, float(table["gamma"].max())), 400)
    curve = discharge_curve(g, dphi)
    ax.plot(curve["gamma"], curve["ratio"], color="C3",
            label=rf"(8.5)-(8.6), $\Delta\phi$ = {dphi:.3g}")
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel(r"$\Gamma$")
    ax.set_ylabel(r"$\dot D/\dot D_0$")
    ax.legend(fontsize=8)
    return ax


def plot_convection(field, scene: Scene, ax=None, **kw):
    """Fig 8.3: the long-term velocity field of a closed hopper
    (:mod:`dem.analysis.fields`) with the walls drawn, framed on the cells the bed
    occupied in at least half the cycles (the walls reach far above it)."""
    from ..geometry import hopper_walls
    from .fields import plot_long_term_velocity
    sc = _check_hopper_scene(scene)
    ax = _axes(ax)
    plot_long_term_velocity(field, ax, **kw)
    L = sc.d_mean if "d_mean" in field.attrs else 1.0
    w = hopper_walls(sc.width, _angle(sc), sc.hopper_height, closed=bool(sc.exit_closed))
    for a, b in zip(w.a, w.b, strict=True):
        ax.plot([a[0] / L, b[0] / L], [a[1] / L, b[1] / L], color="k", lw=1.5)
    if "occupied" in field:
        cycles = np.asarray(field["occupied"].values)
        occ = cycles >= 0.5 * cycles.max()         # the bed, not the odd splashed disc
        if cycles.max() > 0:
            x = np.asarray(field.x.values)[occ.any(axis=0)] / L
            y = np.asarray(field.y.values)[occ.any(axis=1)] / L
            pad = 5.0 * sc.d_max / L
            ax.set_xlim(x.min() - pad, x.max() + pad)
            ax.set_ylim(min(0.0, y.min()) - pad, y.max() + pad)
    return ax


def plot_wall_shear(shear: pd.DataFrame, ax=None):
    """Inclined-wall shear on the bed (up the wall positive, the mean of the two
    walls) and wall collisions per sample against phase, from
    :func:`dem.convection.wall_shear_by_phase` with ``walls=sim.walls`` (in
    newtons with ``weight=1.0``)."""
    _frame(shear, ("phase", "shear"), "shear")
    ax = _axes(ax)
    x = shear["phase"] / TWO_PI
    unit = "N" if shear.attrs.get("weight", 1.0) == 1.0 else "bed weights"
    scale = 1e3 if unit == "N" else 1.0
    label = "mN" if unit == "N" else "M g"
    ax.plot(x, shear["shear"] * scale, "o-", color="C0", label=f"shear on bed, up the wall [{label}]")
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel(r"$\phi/2\pi$")
    ax.set_ylabel(f"wall shear [{label}]")
    counts = [c for c in shear.attrs.get("counts", ()) if c in shear and c != "wall_collisions"]
    if counts:
        ax2 = ax.twinx()
        ax2.plot(x, sum(shear[c] for c in counts), "s--", color="C1", ms=3,
                 label="collisions / sample")
        ax2.set_ylabel("wall collisions per sample", color="C1")
    ax.legend(fontsize=7, loc="upper left")
    return ax


def plot_beverloo(table: pd.DataFrame, *, C: float | None = None, k: float | None = None,
                  k_error: float | None = None, diameter: float = 1e-3, ax=None):
    """Beverloo's law for the 2D hopper: D0 against W_e/d (``we_d``, ``rate``,
    ``error``, ``clogged``: clogged widths drawn as crosses, not fitted) and the
    fit ``C (W_e - k d)^(3/2)`` when ``C`` and ``k`` are given (``diameter`` d [m])."""
    _frame(table, ("we_d", "rate", "error", "clogged"), "table")
    diameter = check_real("diameter", diameter, low=0.0, low_open=True)
    ax = _axes(ax)
    free = ~table["clogged"].astype(bool)
    ax.errorbar(table["we_d"][free], table["rate"][free], yerr=table["error"][free], fmt="o",
                capsize=3, label=r"DEM $\dot D_0$ ($h_0 = 2 W_e$)")
    if (~free).any():
        ax.plot(table["we_d"][~free], table["rate"][~free], "x", color="k",
                label="clogged (not fitted)")
    if C is not None and k is not None:
        w = np.linspace(max(k, 0.0) + 0.1, float(table["we_d"].max()) * 1.05, 100)
        err = "" if k_error is None else rf" $\pm$ {k_error:.2f}"
        ax.plot(w, C * ((w - k) * diameter) ** 1.5, color="C3",
                label=rf"$C(W_e - k d)^{{3/2}}$, k = {k:.2f}{err}")
    ax.set_xlabel(r"$W_e/d$")
    ax.set_ylabel(r"$\dot D_0$ [particles/s]")
    ax.legend(fontsize=8)
    return ax


_DISCHARGE_X = {"velocity": r"$a\omega/\sqrt{g d}$", "gamma": r"$\Gamma = a\omega^2/g$"}


def plot_discharge_frequencies(table: pd.DataFrame, x: str = "velocity", ax=None):
    """Figs 8.2 and 8.6 across frequencies: D/D0 (``ratio``, ``error``)
    against ``x`` ("velocity": a w / sqrt(g d), fig 8.2, with the thesis's
    experimental marks; "gamma": Gamma, fig 8.6), one curve per drive
    ``frequency`` [Hz]. The thesis's claim is that the frequencies collapse
    against the velocity and not against Gamma
    (:func:`dem.analysis.discharge.frequency_collapse` measures it)."""
    if x not in _DISCHARGE_X:
        raise ValueError(f"x must be one of {sorted(_DISCHARGE_X)}, got {x!r}")
    _frame(table, ("frequency", x, "ratio", "error"), "table")
    ax = _axes(ax)
    for k, (f, grp) in enumerate(table.groupby("frequency", sort=True)):
        grp = grp.sort_values(x)
        ax.errorbar(grp[x], grp["ratio"], yerr=grp["error"], fmt="o-", ms=4, capsize=2,
                    color=f"C{k}", label=f"DEM, f = {float(f):g} Hz")
    if x == "velocity":
        ax.plot([0.3, 0.7, 2.8], [1.05, 1.0, 0.75], "s", mfc="none", color="k",
                label="experiment (thesis text)")
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel(_DISCHARGE_X[x])
    ax.set_ylabel(r"$\dot D/\dot D_0$")
    ax.legend(fontsize=7)
    return ax


def plot_wall_contacts(snapshot: dict, ax=None, *, colors=("C3", "C0", "C2")):
    """Fig 8.5: a hopper bed at one phase (a record of
    :func:`dem.hopper.bed_at_phases`: ``bed``, ``contacts``, ``phase``) in the
    container frame, the discs touching each wall filled in that wall's colour
    (``colors`` in wall order; the others grey), with the count per wall in
    the legend."""
    from matplotlib.lines import Line2D
    from .bed import draw_bed
    if not isinstance(snapshot, dict) or not {"bed", "contacts"} <= set(snapshot):
        raise TypeError("snapshot must be a record of dem.hopper.bed_at_phases (a dict with "
                        "'bed' and 'contacts')")
    bed, contacts = snapshot["bed"], snapshot["contacts"]
    n = len(bed.radii)
    if isinstance(colors, str) or len(colors) < len(contacts):
        raise ValueError(f"colors must give one colour per wall ({len(contacts)}), got {colors!r}")
    fc = np.array(["0.75"] * n, dtype=object)
    handles = []
    for (name, touch), c in zip(contacts.items(), colors, strict=False):
        touch = np.asarray(touch, bool)
        if touch.shape != (n,):
            raise ValueError(f"contacts[{name!r}] must have shape ({n},), got {touch.shape}")
        fc[touch] = c
        handles.append(Line2D([], [], marker="o", ls="none", color=c,
                              label=f"touching {name}: {int(touch.sum())}"))
    ax = _axes(ax)
    draw_bed(bed, ax, color_by=None, frame="container", colorbar=False, title=False,
             facecolor="0.75")
    discs = next(c for c in ax.collections if c.get_gid() == "discs")
    discs.set_facecolor(list(fc))
    pos = np.asarray(bed.positions, float) - np.asarray(bed.base_offset, float)
    r = float(np.max(bed.radii))
    top = float(pos[:, 1].max()) + 6 * r
    walls = bed.walls
    x0, x1 = float(pos[:, 0].min()) - 6 * r, float(pos[:, 0].max()) + 6 * r
    if walls is not None and "left" in walls.names and "right" in walls.names:
        # the walls where they reach the top of the view
        for name, k in (("left", 0), ("right", 1)):
            a, e = walls.a[walls.index(name)], walls.b[walls.index(name)]
            lam = (top - a[1]) / (e[1] - a[1]) if e[1] != a[1] else 0.0
            xw = float(a[0] + np.clip(lam, 0.0, 1.0) * (e[0] - a[0]))
            x0, x1 = (min(x0, xw - 2 * r), x1) if k == 0 else (x0, max(x1, xw + 2 * r))
    ax.set_xlim(x0, x1)
    ax.set_ylim(-4 * r, top)
    ax.set_aspect("equal")
    ph = snapshot.get("phase_actual", snapshot.get("phase"))
    if ph is not None:
        ax.set_title(rf"$\phi/2\pi$ = {float(ph):.2f}", fontsize=9)
    ax.legend(handles=handles, fontsize=7, loc="lower center", bbox_to_anchor=(0.5, 1.08),
              ncol=len(handles), frameon=False)
    return ax


def plot_wall_flows(result, axes=None, *, constants: str = "formulas", estimate: str = "blocks"):
    """Fig 8.3 per seed: the flow up each inclined wall [d/cycle] with its
    block error, as settled and mirrored (left axis), and the left-minus-right
    difference split into the part that keeps its sign through the mirror
    (the hopper's bias) and the part that flips (the seeded bed's), from
    :meth:`dem.studies.ClosedHopperResult.asymmetry` (right axis).

    Parameters
    ----------
    result : dem.studies.ClosedHopperResult
        A closed hopper run with ``mirror=(False, True)``.
    axes : pair of matplotlib Axes, optional
        Where to draw (default: a new figure of two).
    constants : {"formulas", "printed"}
        Which constant set's runs to draw.
    estimate : {"blocks", "whole"}
        Each run's flow as the mean of its blocks or from its whole field
        (:meth:`dem.studies.ClosedHopperResult.flows`).
    """
    from ..studies.hopper import ClosedHopperResult
    if not isinstance(result, ClosedHopperResult):
        raise TypeError(f"result must be a dem.studies.ClosedHopperResult, got "
                        f"{type(result).__name__}")
    if constants not in ("formulas", "printed"):
        raise ValueError(f"constants must be 'formulas' or 'printed', got {constants!r}")
    asym = result.asymmetry(constants, estimate=estimate)
    t = result.flows(estimate)
    t = t[t["constants"] == constants]
    if axes is None:
        import matplotlib.pyplot as plt
        _, axes = plt.subplots(1, 2, figsize=(10, 4))
    if len(axes) != 2:
        raise ValueError(f"axes must be two Axes, got {len(axes)}")
    ax = axes[0]
    seeds = sorted(int(s) for s in set(t["seed"]))
    for k, (m, lab) in enumerate(((False, "as settled"), (True, "mirrored"))):
        rr = t[t["mirror"].astype(bool) == m].sort_values("seed")
        x = rr["seed"].astype(float) + (k - 0.5) * 0.15
        for side, fmt, mfc in (("left", "<", None), ("right", ">", "none")):
            ax.errorbar(x, rr[f"up_{side}"], yerr=rr[f"up_{side}_error"], fmt=fmt,
                        color=f"C{k}", mfc=mfc, capsize=2, label=f"{side} wall, {lab}")
    ax.set_xticks(seeds)
    ax.set_xlabel("seed")
    ax.set_ylabel("flow up the wall [d/cycle]")
    ax.axhline(0, color="0.6", lw=0.8)
    ax.legend(fontsize=7)
    ax.set_title(f"fig 8.3, Table 8.2, {'printed' if constants == 'printed' else 'formula'} "
                 f"constants: each wall per seed", fontsize=9)
    ax = axes[1]
    ps = asym["per_seed"]
    ax.errorbar(ps["seed"], ps["bias"], yerr=ps["part_error"], fmt="o", capsize=2,
                label=f"bias (keeps its sign): {asym['bias']:+.2f} $\\pm$ "
                      f"{asym['bias_error']:.2f}")
    ax.errorbar(np.asarray(ps["seed"]) + 0.1, ps["bed"], yerr=ps["part_error"], fmt="s",
                capsize=2, label=f"seeded bed (flips): {asym['bed']:+.2f} $\\pm$ "
                                 f"{asym['bed_error']:.2f}")
    ax.axhline(0, color="0.6", lw=0.8)
    ax.set_xticks(seeds)
    ax.set_xlabel("seed")
    ax.set_ylabel("left minus right [d/cycle]")
    ax.legend(fontsize=7)
    ax.set_title(f"wall asymmetry ({constants}): {asym['verdict']}", fontsize=9)
    return axes


def plot_landing_order(order, ax=None, *, thesis_phase: float = 0.80):
    """Fig 8.5's landing, cycle by cycle: the phase at which each wall of the
    hopper is landed on (filled: ``level`` of its largest count) and first
    touched by a disc (open), from :func:`dem.hopper.landing_order` (several
    seeds concatenated with a ``seed`` column), with the thesis's phase 0.80
    (the dilated bed meets the inclined walls before the base).

    Parameters
    ----------
    order : pandas.DataFrame
        Rows of :func:`dem.hopper.landing_order`, with its ``attrs``.
    ax : matplotlib Axes, optional
    thesis_phase : float
        The phase drawn as the thesis's (fig 8.5's second panel).
    """
    from ..hopper import landing_summary
    s = landing_summary(order)                  # checks order and its attrs
    thesis_phase = check_real("thesis_phase", thesis_phase, low=0.0, high=1.0)
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots(figsize=(7, 3.5))
    x = np.arange(len(order))
    air = order["airborne"].astype(bool).to_numpy() if "airborne" in order else \
        np.ones(len(order), bool)
    order = order[air]                  # cycles whose bed had left every wall at the window's start
    x = x[air]
    walls = list(s["inclined_walls"]) + [s["base_wall"]]
    marks = {"left": "<", "right": ">"}
    for k, n in enumerate(walls):
        m = marks.get(n, "s" if n == s["base_wall"] else "o")
        dx = (k - 1) * 0.12
        ax.plot(x + dx, order[f"land_{n}"], m, color=f"C{k}", label=f"{n}: lands")
        ax.plot(x + dx, order[f"touch_{n}"], m, color=f"C{k}", mfc="none", alpha=0.7,
                label=f"{n}: first disc")
    ax.axhline(thesis_phase, color="0.5", ls="--", lw=0.8, label=f"thesis {thesis_phase:g}")
    seed = order["seed"].to_numpy()
    for b in np.flatnonzero(np.diff(seed) != 0):
        ax.axvline(0.5 * (x[b] + x[b + 1]), color="0.8", lw=0.8)
    ax.set_xlabel("recorded cycle (seeds in turn)")
    ax.set_ylabel(r"phase $\phi/2\pi$")
    land = s["land"]
    lead = "" if land["lead"] is None else (f": base after the walls by {land['lead']:+.4f} "
                                            f"$\\pm$ {land['lead_err']:.4f}")
    ax.set_title(f"fig 8.5: landing on each wall ({s['airborne_cycles']} of {s['cycles']} "
                 f"cycles airborne, seeds "
                 f"{', '.join(map(str, s['seeds']))}){lead}", fontsize=9)
    ax.legend(fontsize=6, ncol=4, loc="lower right")
    return ax
