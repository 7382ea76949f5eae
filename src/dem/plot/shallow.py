"""The shallow bed of thesis ch. 4 (:class:`dem.studies.ShallowBed`): expansion
against Gamma (fig 4.8, :func:`plot_expansion`), the granular temperature
(fig 4.9, :func:`plot_temperature`), the drop test against dilation
(:func:`plot_drop_test`), Gamma_c against depth, friction and restitution
(ch. 4.3, :func:`plot_gamma_c_trends`).
"""
from __future__ import annotations

from bounceball.plot import check_ax

from .bed import _axes

__all__ = ["plot_expansion", "plot_temperature", "plot_drop_test", "plot_gamma_c_trends"]


def _start(result, ax, figsize, need: str | None = None):
    """The checked result, the Axes to draw into and the result's summary
    (which must hold ``need``)."""
    if not (hasattr(result, "summary") and hasattr(result, "table") and
            getattr(result, "kind", None) == "shallow_bed"):
        raise TypeError(f"result must be a dem.studies.ShallowBedResult, got "
                        f"{type(result).__name__}")
    check_ax(ax)
    s = result.summary()
    if need is not None and need not in s:
        what = {"dissipated_share": "temperature runs", "e_eff_vs_dilation": "drop tests",
                "gamma_c_trends": "depths, friction or restitution swept"}
        raise ValueError(f"this study has no {what.get(need, need)}")
    return result, _axes(ax, figsize), s


def plot_expansion(result, ax=None):
    """Fig 4.8: the expansion of each run (grey), the mean +- seed deviation
    per Gamma, and Gamma_c marked beside the thesis's 1.7-1.8.

    Parameters
    ----------
    result : dem.studies.ShallowBedResult
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes
    """
    r, ax, s = _start(result, ax, (6.0, 4.0))
    runs = r.table[r.table["part"] == "expansion"]
    summ = r.expansion()
    ax.plot(runs.gamma, runs.expansion, ".", color="0.6", ms=3, label="each seed")
    ax.errorbar(summ.gamma, summ["mean"], yerr=summ["std"], fmt="o-", ms=3, color="C0",
                capsize=2, label=f"mean ± seed std ({s['seeds']} seeds)")
    ax.axvline(s["gamma_c"], color="C3", ls=":", lw=1)
    ax.text(s["gamma_c"], ax.get_ylim()[1] * 0.9,
            f" sudden expansion at $\\Gamma_\\mathrm{{c}}$ ≈ {s['gamma_c']:.2f}\n"
            f" (thesis: {s['thesis']['gamma_c']})", fontsize=7, color="C3")
    ax.set_xlabel("Γ")
    ax.set_ylabel(r"expansion  $(h_\mathrm{cm} - h_{\mathrm{cm},0})\,\omega^2/g$")
    ax.set_title(f"Shallow bed expansion (transient {s['transient_s']:g} s, average "
                 f"{s['average_s']:g} s; thesis 5 s + 5 s)", fontsize=8)
    ax.legend(fontsize=7)
    return ax


def plot_temperature(result, ax=None, *, seed: int = 0):
    """Fig 4.9: the granular temperature (4.15) of ``seed`` at every temperature
    Gamma of the study, with the share of cycles dissipated over all seeds."""
    r, ax, s = _start(result, ax, (6.0, 3.5), "dissipated_share")
    for k, (g, d) in enumerate(s["dissipated_share"].items()):
        ds = r.temperature_series(float(g), seed)
        t = ds["time"].to_numpy()
        ax.plot(t - t[0], ds["temperature"].to_numpy(), color=f"C{3 * k}", lw=1,
                label=f"Γ = {g} (seed {seed}): {d['mean']:.0%} ± {d['std']:.0%} of cycles "
                      f"dissipated")
    ax.set_xlabel(f"time [s] (after a {s['transient_s']:g} s transient)")
    ax.set_ylabel("granular temperature γ [m²/s²]")
    ax.set_yscale("log")
    ax.set_title(f"Granular temperature per unit mass (4.15), fig 4.9 ({s['seeds']} seeds)",
                 fontsize=8)
    ax.legend(fontsize=7)
    return ax


def plot_drop_test(result, ax=None):
    """The drop test's effective restitution against the dilation of the dropped
    bed, beside the thesis's 0.11, the map's e from Gamma_c (4.12) and the
    vibrated bed's dilation at impact."""
    r, ax, s = _start(result, ax, (6.0, 3.8), "e_eff_vs_dilation")
    drops = r.table[r.table["part"] == "drop"]
    dil = [x["dilation"] for x in s["e_eff_vs_dilation"]]
    ax.plot(drops.dilation, drops.e_eff, ".", color="0.6", ms=4, label="each seed")
    ax.errorbar(dil, [x["mean"] for x in s["e_eff_vs_dilation"]],
                yerr=[x["std"] for x in s["e_eff_vs_dilation"]], fmt="o-", color="C0",
                capsize=2, label=f"drop test, mean ± seed std ({s['seeds']} seeds)")
    e_th = s["thesis"]["e_eff_drop"]
    ax.axhline(e_th, color="k", ls=":", lw=0.8)
    ax.text(0.02, e_th + 0.005, f"thesis drop test: {e_th:g}", fontsize=7)
    e_sn = s["e_from_gamma_c_saddle_node"]
    ax.axhline(e_sn, color="C3", ls="--", lw=0.8)
    ax.text(0.02, e_sn + 0.005, f"map's e from Γc = {s['gamma_c']:.2f} (4.12): {e_sn:.2f}",
            fontsize=7, color="C3")
    for k, (g, d) in enumerate(s.get("dilation_at_impact", {}).items()):
        ax.axvspan(d["mean"] - d["std"], d["mean"] + d["std"], color=f"C{k + 1}", alpha=0.2,
                   label=f"vibrated bed's dilation at impact, Γ = {g}")
    ax.set_xscale("symlog", linthresh=0.02)
    ax.set_xlabel("dilation of the dropped bed (height above the lowest centres x "
                  "(1 + dilation))")
    ax.set_ylabel(r"effective restitution $e_\mathrm{eff}$")
    ax.set_title("Drop test of the bed (2 d drop onto a fixed floor)", fontsize=8)
    ax.legend(fontsize=6, loc="upper right")
    return ax


_FACTOR_LABELS = {"depth": "bed depth $h_0/d$", "friction": r"friction $\mu_{pp} = \mu_{pw}$",
                  "restitution": r"restitution $e_{pp} = e_{pw}$"}


def plot_gamma_c_trends(result, ax=None, *, factor: str = "depth"):
    """Ch. 4.3 (fig 4.3's trends in the simulations): Gamma_c of each seed (grey)
    and its mean +- seed deviation against one ``factor`` (``depth``,
    ``friction`` or ``restitution``), with the fitted slope, the thesis's
    direction and the verdict.

    Parameters
    ----------
    result : dem.studies.ShallowBedResult
        A study with ``depths``, ``friction`` or ``restitution`` swept.
    ax : matplotlib Axes, optional
    factor : {"depth", "friction", "restitution"}

    Returns
    -------
    matplotlib Axes
    """
    if not isinstance(factor, str) or factor not in _FACTOR_LABELS:
        raise ValueError(f"factor must be one of {list(_FACTOR_LABELS)}, got {factor!r}")
    r, ax, s = _start(result, ax, (4.0, 3.5), "gamma_c_trends")
    if factor not in s["gamma_c_trends"]:
        raise ValueError(f"this study did not sweep {factor}")
    t = s["gamma_c_trends"][factor]
    for v in t["values"]:
        ax.plot([v["value"]] * len(v["gamma_c_per_seed"]), v["gamma_c_per_seed"], ".",
                color="0.6", ms=4)
    x = [v["value"] for v in t["values"]]
    ax.errorbar(x, [v["gamma_c_mean"] for v in t["values"]],
                yerr=[v["gamma_c_std"] for v in t["values"]], fmt="o-", color="C0", capsize=2,
                label=f"mean ± seed std ({len(t['values'][0]['seeds'])} seeds)")
    want = {">0": "rises", "<0": "falls"}[t["thesis"]]
    ax.set_title(f"dΓc/dx = {t['slope']:.3g} ± {t['slope_err']:.2g}\n(thesis: {want}; "
                 f"{t['verdict']})", fontsize=8)
    ax.set_xlabel(_FACTOR_LABELS[factor])
    ax.set_ylabel(r"$\Gamma_\mathrm{c}$ (largest rise of the expansion)")
    ax.legend(fontsize=6)
    return ax
