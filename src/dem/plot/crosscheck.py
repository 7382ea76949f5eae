"""dem against LAMMPS (:class:`dem.studies.LammpsCrossCheck`): flight times of
every code against Gamma (:func:`plot_crosscheck_flights`), the single contacts
and the paired differences (:func:`plot_crosscheck`), and the long flight
against the bed's compaction (:func:`plot_compaction`).
"""
from __future__ import annotations

import numpy as np

from bounceball.plot import check_ax

from .bed import _axes

__all__ = ["plot_crosscheck_flights", "plot_crosscheck", "plot_compaction"]

COLORS = {"lammps": "C3", "dem": "C0", "dem_verlet": "C0", "dem_leapfrog": "C2",
          "lammps_tdamp": "C1"}
_OFFSET = {"lammps": 0.0, "dem_verlet": -0.05, "dem_leapfrog": 0.05}


def _summary(summary, need: str) -> dict:
    if hasattr(summary, "summary") and callable(summary.summary):
        summary = summary.summary()
    if not isinstance(summary, dict) or need not in summary:
        raise ValueError(f"summary must be a cross-check summary (a dict with {need!r}), got "
                         f"{type(summary).__name__}")
    return summary


def plot_crosscheck_flights(summary, ax=None):
    """Steady-state flight times against Gamma for every code (mean, or long and
    short flights of period doubling, +- standard error over beds), with the
    inelastic ball's flights (crosses).

    Parameters
    ----------
    summary : dict or CrossCheckResult
        :meth:`dem.studies.CrossCheckResult.summary` (or the result).
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes
    """
    s = _summary(summary, "flights")
    check_ax(ax)
    ax = _axes(ax, (5.0, 3.9))
    codes = [c for c in ("lammps", "dem_verlet", "dem_leapfrog")
             if any(c in g for g in s["flights"].values())]
    for code in codes:
        for key, mk in (("mean", "o"), ("long", "^"), ("short", "v")):
            gs, ys, es = [], [], []
            for g, gres in s["flights"].items():
                if code in gres and key in gres[code]:
                    gs.append(float(g) + _OFFSET[code])
                    ys.append(gres[code][key]["mean"])
                    es.append(gres[code][key]["sem"])
            if gs:
                ax.errorbar(gs, ys, yerr=np.nan_to_num(es), fmt=mk, color=COLORS[code],
                            capsize=2, label=code if key == "mean" else None)
    for g, gres in s["flights"].items():
        for v in gres["inelastic_ball"]:
            ax.plot(float(g), v, "kx")
    ax.plot([], [], "kx", label="inelastic ball")
    ax.set_xlabel("Gamma")
    ax.set_ylabel("flight time / T (steady state)")
    ax.legend(fontsize=7)
    ax.set_title("same conditioned beds in both codes", fontsize=8)
    return ax


def plot_crosscheck(summary, axes=None):
    """The whole cross-check in four panels: single-impact restitution and the
    bed at rest, the stuck disc's tangential oscillation, the flights
    (:func:`plot_crosscheck_flights`), and dem - LAMMPS paired by bed.

    Parameters
    ----------
    summary : dict or CrossCheckResult
        With the single contacts (``restitution``, ``rest``, ``tangential_spring``).
    axes : sequence of four Axes, optional

    Returns
    -------
    list of matplotlib Axes
    """
    s = _summary(summary, "restitution")
    if axes is None:
        import matplotlib.pyplot as plt
        _, axes = plt.subplots(1, 4, figsize=(16, 3.9))
    axes = list(axes)
    if len(axes) != 4:
        raise ValueError(f"axes must be four Axes, got {len(axes)}")
    for a in axes:
        check_ax(a)
    ax = axes
    r = s["restitution"]
    for k, kind in enumerate(("wall", "pair")):
        for j, code in enumerate(("dem", "lammps")):
            v = r[kind][code]
            ax[0].errorbar(k + 0.15 * (2 * j - 1), v["mean"], yerr=v["std"], fmt="o",
                           color=COLORS[code], label=code if k == 0 else None, capsize=3)
    e = r["wall"].get("exact", 0.8)
    ax[0].axhline(e, color="k", lw=0.8, ls="--", label=f"e = {e:g} (2.17)")
    ax[0].set_xticks([0, 1], ["disc-floor", "disc-disc"])
    ax[0].set_ylabel("restitution (mean +- std over entry phases)")
    rest = s["rest"]
    ax[0].set_title(f"single impacts. Bed at rest, floor/weight: "
                    f"{rest['dem']['floor_over_weight']:.4f} (dem), "
                    f"{rest['lammps']['floor_over_weight']:.4f} (LAMMPS)", fontsize=7)
    ax[0].legend(fontsize=7)
    ts = s["tangential_spring"]
    for code in ("lammps", "dem"):
        ax[1].semilogy(1e3 * np.array(ts[code]["window_mid_s"]), ts[code]["amplitude_mps"], "o-",
                       color=COLORS[code],
                       label=f"{code}: damping ratio {ts[code]['damping_ratio']:.4f}")
    ax[1].set_xlabel("time [ms]")
    ax[1].set_ylabel("tangential oscillation amplitude of v_x [m/s]")
    ax[1].set_title(f"stuck disc on the floor (the old dem spring increment damped it: "
                    f"omega_t dt/4 = {ts['predicted_dem_damping_ratio']:.4f})", fontsize=7)
    ax[1].legend(fontsize=7)
    plot_crosscheck_flights(s, ax[2])
    labels, diffs, errs = [], [], []
    for g, gres in s["flights"].items():
        for c in ("dem_verlet", "dem_leapfrog"):
            for k, v in gres.get(f"{c}_minus_lammps", {}).items():
                labels.append(f"G{g} {k} {c[4:]}")
                diffs.append(v["paired"]["mean"])
                errs.append(v["paired"]["sem"])
    ax[3].errorbar(range(len(diffs)), diffs, yerr=np.nan_to_num(errs), fmt="o", capsize=2,
                   color="k")
    ax[3].axhline(0, color="k", lw=0.6)
    ax[3].set_xticks(range(len(diffs)), labels, fontsize=6, rotation=90)
    ax[3].set_ylabel("dem - LAMMPS flight time / T (paired by bed)")
    ax[3].set_title("differences, +- standard error over beds", fontsize=8)
    return ax


def plot_compaction(summary, axes=None):
    """The long flight of period doubling against time and against the bed's
    coordination (10-cycle blocks of each run), with one line through all runs
    (:class:`dem.studies.CompactionCrossCheck`).

    Parameters
    ----------
    summary : dict or CompactionResult
    axes : sequence of two Axes, optional

    Returns
    -------
    list of matplotlib Axes
    """
    s = _summary(summary, "runs")
    if axes is None:
        import matplotlib.pyplot as plt
        _, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    ax = list(axes)
    if len(ax) != 2:
        raise ValueError(f"axes must be two Axes, got {len(ax)}")
    for a in ax:
        check_ax(a)
    marks = {0: "o", 1: "s", 2: "^", 3: "D"}
    for r in s["runs"]:
        c = [b["cycle"] for b in r["blocks"]]
        lf = [b["long_flight"] for b in r["blocks"]]
        z = [b["coordination"] for b in r["blocks"]]
        col = COLORS.get(r["code"], "k")
        ax[0].plot(c, lf, marker=marks.get(r["seed"], "o"), color=col, ms=3,
                   label=f"{r['code']} bed {r['seed']}")
        ax[1].plot(z, lf, marks.get(r["seed"], "o"), color=col, ms=4)
    f = s["fit_long_vs_coordination"]
    zz = np.linspace(1.4, 3.3, 10)
    ax[1].plot(zz, f["slope"] * zz + f["intercept"], "k--", lw=0.8, label="one line, all runs")
    ax[0].set_xlabel("cycle")
    ax[0].set_ylabel(f"long flight / T ({s.get('block_cycles', 10)}-cycle means)")
    ax[0].legend(fontsize=6)
    ax[0].set_title(f"Gamma = {s.get('gamma', 4.5):g} from settled beds", fontsize=8)
    ax[1].set_xlabel("coordination (neighbours closer than 1.02 (r_i + r_j)), phase 0")
    ax[1].set_ylabel("long flight / T")
    ax[1].legend(fontsize=7)
    ax[1].set_title("the long flight follows the bed's compaction", fontsize=8)
    return ax
