"""DEM flight times beside the ball-on-a-plate map (:func:`plot_comparison`);
what moved between two sweeps (:func:`plot_sweep_shift`).
"""
from __future__ import annotations

from .bed import _axes
import numpy as np
import pandas as pd
from bounceball.validation import GAMMA_MAX, check_restitution
from bounceball.plot import (check_ax, check_frame, check_marks,
                             mark_thresholds, threshold_marks)


# ---------------------------------------------------------------- compare
def _summary_table(table) -> pd.DataFrame:
    if isinstance(table, pd.DataFrame):
        return table
    if hasattr(table, "summary") and isinstance(table.summary, pd.DataFrame):
        return table.summary
    raise TypeError("table must be the DataFrame that dem.compare returns or an object with a "
                    f".summary DataFrame, got {type(table).__name__}")


def plot_comparison(table, ax=None, *, thresholds="auto", map_diagram: pd.DataFrame | None = None,
                    restitution: float | None = None):
    """DEM flight times beside the ball-on-a-plate map, from :func:`dem.compare`.

    Parameters
    ----------
    table : DataFrame or result with ``.summary`` (and optionally ``.flights``)
        Columns ``gamma``, ``dem_flight_1`` (``dem_flight_2``), optional
        ``dem_seed_std_1/2`` (error bars), ``map_flight_1`` (``map_flight_2``).
        With ``.flights`` (one row per DEM flight, columns ``gamma`` and
        ``flight_time``) every flight is drawn as a small dot.
    thresholds : "auto", dict or None
        Thresholds of the map for ``restitution`` (default: the table's
        ``restitution`` column or attribute, else 0) marked along the top.
    map_diagram : DataFrame, optional
        A :func:`bounceball.bifurcation_diagram` of flight times drawn
        behind the points in grey.

    Returns
    -------
    matplotlib Axes
    """
    s = _summary_table(table)
    if not {"gamma", "dem_flight_1", "map_flight_1"} <= set(s.columns):
        raise ValueError("table must have columns gamma, dem_flight_1 and map_flight_1 "
                         "(the output of dem.compare)")
    if s.empty:
        raise ValueError("table is empty: nothing to draw")
    for c in ["gamma"] + [f"{w}_{k}" for w in ("dem_flight", "map_flight", "dem_seed_std")
                          for k in (1, 2)]:
        if c not in s:
            continue
        if s[c].dtype.kind not in "iuf":
            raise ValueError(f"table: column {c} must hold numbers, got dtype {s[c].dtype}")
        x = s[c].to_numpy(float)
        if c == "gamma" and not (np.isfinite(x) & (x >= 0) & (x <= GAMMA_MAX)).all():
            raise ValueError(f"table: column gamma must hold finite values in "
                             f"[0, {GAMMA_MAX:g}]")
        if np.isinf(x).any() or (x < 0).any():
            raise ValueError(f"table: column {c} must hold values >= 0 (NaN where none), "
                             f"got {x[np.isinf(x) | (x < 0)][0]!r}")
    flights = getattr(table, "flights", None)
    if isinstance(flights, pd.DataFrame) and {"gamma", "flight_time"} <= set(flights.columns):
        for c in ("gamma", "flight_time"):
            if flights[c].dtype.kind not in "iuf" or np.isinf(flights[c].to_numpy(float)).any():
                raise ValueError(f"table.flights: column {c} must hold finite numbers")
    else:
        flights = None
    check_ax(ax)
    if thresholds is not None:
        if isinstance(thresholds, str):
            if thresholds != "auto":
                raise ValueError(f"thresholds must be 'auto', a dict {{name: gamma}} or None, "
                                 f"got {thresholds!r}")
        else:
            thresholds = check_marks("thresholds", thresholds)
    if map_diagram is not None:
        check_frame("map_diagram", map_diagram, ("gamma", "value"),
                     "bounceball.bifurcation_diagram")
    if restitution is None and isinstance(thresholds, str):
        if "restitution" in s:
            restitution, where = s["restitution"].iloc[0], "table: column restitution"
        else:
            restitution = getattr(table, "restitution", None)
            where = "table.restitution"
            if restitution is None:
                restitution, where = s.attrs.get("restitution", 0.0), "table.attrs['restitution']"
        try:
            restitution = check_restitution(restitution)
        except ValueError as exc:
            raise ValueError(f"{where}: {exc}") from None
    elif restitution is not None:
        restitution = check_restitution(restitution)
    ax = _axes(ax, (7.0, 4.0))
    if map_diagram is not None:
        ax.plot(map_diagram["gamma"], map_diagram["value"], ",", color="0.6", rasterized=True)
        ax.plot([], [], ".", color="0.6", ms=4, label="map, every flight")
    if flights is not None:
        ax.plot(flights["gamma"], flights["flight_time"], ".", ms=2, color="C2", alpha=0.4,
                label="DEM, every flight")
    g = s["gamma"].to_numpy(float)
    for k, mk in ((1, "o"), (2, "s")):
        col = f"dem_flight_{k}"
        if col not in s or not np.isfinite(s[col].to_numpy(float)).any():
            continue
        err = s.get(f"dem_seed_std_{k}")
        ax.errorbar(g, s[col], yerr=None if err is None else err.fillna(0.0), fmt=mk, ms=5,
                    color="C0", mfc="C0" if k == 1 else "w", capsize=2, lw=1,
                    label=f"DEM flight {k} (mean ± seed std)")
    for k, mk in ((1, "x"), (2, "+")):
        col = f"map_flight_{k}"
        if col in s and np.isfinite(s[col].to_numpy(float)).any():
            ax.plot(g, s[col], mk, ms=7, color="C3", label=f"map flight {k}")
    ax.set_xlabel("Γ = aω²/g")
    ax.set_ylabel("flight time  Δt / T")
    if len(g):
        pad = 0.05 * (g.max() - g.min() or 1.0)
        ax.set_xlim(g.min() - pad, g.max() + pad)
    if thresholds is not None:
        if isinstance(thresholds, str):
            assert restitution is not None      # set above for "auto"
            lo, hi = ax.get_xlim()
            marks = threshold_marks(restitution, min(hi, GAMMA_MAX), min(max(lo, 0.0), hi))
        else:
            marks = thresholds
        mark_thresholds(ax, marks, legend_kw={"loc": "upper left"})
    ax.legend(loc="lower left", bbox_to_anchor=(1.01, 0.0), fontsize=7, frameon=False,
              borderaxespad=0.0)
    return ax


def plot_sweep_shift(shift: pd.DataFrame, ax=None, *, quantity: str = "mean_flight",
                     level: float = 2.0):
    """One quantity of :func:`dem.analysis.compare.sweep_shift` against Gamma:
    the seed means before (open) and after (filled), and a second axis with
    the shift in standard errors, the band ``|z| < level`` shaded and the
    points whose Welch p is below 0.05 in red.

    Parameters
    ----------
    shift : DataFrame
        The table of :func:`dem.analysis.compare.sweep_shift`.
    quantity : str
        One of :data:`dem.analysis.compare.SHIFT_QUANTITIES`.
    level : float
        The ``|z|`` drawn as the band of no resolved move.
    """
    from ..analysis.compare import SHIFT_QUANTITIES
    if not isinstance(shift, pd.DataFrame) or "gamma" not in shift:
        raise TypeError("shift must be the DataFrame of dem.analysis.compare.sweep_shift, got "
                        f"{type(shift).__name__}")
    if quantity not in SHIFT_QUANTITIES:
        raise ValueError(f"quantity must be one of {list(SHIFT_QUANTITIES)}, got {quantity!r}")
    if not {f"{quantity}_z", f"{quantity}_p"} <= set(shift.columns):
        raise ValueError(f"shift has no {quantity}_z and _p columns (not a sweep_shift table)")
    if not (isinstance(level, (int, float)) and np.isfinite(level) and level > 0):
        raise ValueError(f"level must be a finite number > 0, got {level!r}")
    ax = _axes(ax)
    g = shift["gamma"].to_numpy(float)
    ax.plot(g, shift[f"{quantity}_before"], "o", mfc="w", color="0.3", ms=4, label="before")
    ax.plot(g, shift[f"{quantity}_after"], "o", color="C0", ms=3, label="after")
    ax.set_xlabel("Γ = aω²/g")
    ax.set_ylabel(quantity.replace("_", " ") + (" / T" if "flight_" in quantity
                                                  and "per" not in quantity else ""))
    tw = ax.twinx()
    z = shift[f"{quantity}_z"].to_numpy(float)
    far = shift[f"{quantity}_p"].to_numpy(float) < 0.05
    tw.axhspan(-level, level, color="0.9", zorder=0)
    tw.plot(g[~far], z[~far], "_", color="0.4", ms=8)
    tw.plot(g[far], z[far], "_", color="C3", ms=10, mew=2, label="p < 0.05")
    tw.set_ylabel("shift / standard error")
    ax.legend(loc="upper left", fontsize=7, frameon=False)
    return ax


# ------------------------------------------------ deep-bed sweeps (fig 7.4, 3.8)
#: Colours of the kinds of motion (:func:`dem.analysis.measure.classify_period`).
KIND_COLORS = {"period-1": "C0", "period-2": "C3", "period-3": "C4", "period-4": "C1",
               "irregular": "0.5"}
_KIND_LABELS = {"irregular": "irregular (no repeat within 0.05 T)"}


def _bed_tables(beds, name: str = "beds") -> dict:
    """{key: (runs, summary)} from a dict of FlightsResult or (runs, summary) pairs."""
    if not isinstance(beds, dict) or not beds:
        raise TypeError(f"{name} must be a non-empty dict {{key: FlightsResult or (runs, summary)}}, "
                        f"got {type(beds).__name__}")
    out = {}
    for k, v in beds.items():
        if hasattr(v, "table") and hasattr(v, "comparison"):
            v = (v.table, v.comparison().summary)
        if not (isinstance(v, tuple) and len(v) == 2
                and all(isinstance(x, pd.DataFrame) for x in v)):
            raise TypeError(f"{name}[{k!r}] must be a FlightsResult or a (runs, summary) pair of "
                            f"DataFrames, got {type(v).__name__}")
        runs, summ = v
        for frame, cols, what in ((runs, ("gamma", "all_flights", "cycles", "transient_cycles"),
                                   "runs"), (summ, ("gamma", "dem_kind"), "summary")):
            missing = [c for c in cols if c not in frame]
            if missing:
                raise ValueError(f"{name}[{k!r}]: {what} lacks the columns {missing}")
        out[k] = (runs, summ)
    return out


def plot_flight_kinds(beds, ax=None, *, alternation_level: float | None = None,
                      rate_level: float | None = None):
    """A flight-behaviour phase map over (Gamma, h0/d), in the spirit of fig 3.8:
    each bed's majority kind of motion per Gamma (a square coloured by kind),
    a ring where the seeds' mean alternation exceeds ``alternation_level``
    (period doubling, Gamma'_1) and a triangle where the flights per cycle
    fall below ``rate_level`` (long flights over two cycles, Gamma*_1).

    Parameters
    ----------
    beds : dict
        ``{h0/d: FlightsResult or (runs, summary)}``, the depth as a number.
    alternation_level, rate_level : float, optional
        Default :data:`dem.analysis.measure.ALTERNATION_LEVEL` and
        :data:`~dem.analysis.measure.FLIGHT_RATE_LEVEL`.
    """
    from ..analysis.measure import ALTERNATION_LEVEL, FLIGHT_RATE_LEVEL, flights_per_cycle
    from bounceball.validation import check_real
    tables = _bed_tables(beds)
    for k in tables:
        if isinstance(k, bool) or not isinstance(k, (int, float)) or not np.isfinite(k) or k <= 0:
            raise ValueError(f"beds: keys must be the depths h0/d (numbers > 0), got {k!r}")
    alt = ALTERNATION_LEVEL if alternation_level is None else check_real(
        "alternation_level", alternation_level, low=0.0, low_open=True)
    rate = FLIGHT_RATE_LEVEL if rate_level is None else check_real(
        "rate_level", rate_level, low=0.0, low_open=True)
    ax = _axes(ax, (7.0, 3.2))
    depths = sorted(tables)
    for h in depths:
        r, s = tables[h]
        for g, k in zip(s.gamma, s.dem_kind, strict=True):
            ax.scatter(g, h, color=KIND_COLORS.get(k, "k"), marker="s", s=60)
        if "dem_alternation" in s:
            big = s[s.dem_alternation > alt]
            ax.scatter(big.gamma, np.full(len(big), h), facecolor="none", edgecolor="k",
                       marker="o", s=110, lw=0.8)
        fr = flights_per_cycle(r)
        slow = fr[fr < rate]
        ax.scatter(slow.index, np.full(len(slow), h), color="w", marker="v", s=14)
    seen = {k for h in depths for k in tables[h][1].dem_kind}
    for k, c in KIND_COLORS.items():
        if k in seen:   # legend entries only for the kinds that occur
            ax.scatter([], [], color=c, marker="s", label=_KIND_LABELS.get(k, k))
    ax.scatter([], [], facecolor="none", edgecolor="k", marker="o", label=f"alternation > {alt} T")
    ax.scatter([], [], color="w", edgecolor="k", marker="v", s=14,
               label=f"< {rate} flights per cycle (long flights over 2 cycles)")
    ax.set_yticks(depths)
    ax.set_ylim(min(depths) - 8, max(depths) + 8)
    ax.set_xlabel("Γ")
    ax.set_ylabel("bed depth  $h_0/d$")
    ax.legend(fontsize=6, ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.22))
    return ax


def plot_threshold_signals(beds, ax_alternation=None, ax_rate=None, *,
                           alternation_level: float | None = None,
                           rate_level: float | None = None):
    """The two signals that locate Gamma'_1 and Gamma*_1
    (:func:`dem.analysis.measure.flight_thresholds`) against Gamma for each
    bed: the seeds' mean odd/even alternation and the flights per cycle,
    with the levels dotted. A bed whose key contains "100" is drawn black.

    Parameters
    ----------
    beds : dict
        ``{label: FlightsResult or (runs, summary)}``.
    ax_alternation, ax_rate : matplotlib Axes, optional
        New ones (stacked, Gamma shared) when both are None.

    Returns
    -------
    (Axes, Axes): the alternation's and the flight rate's.
    """
    from ..analysis.measure import ALTERNATION_LEVEL, FLIGHT_RATE_LEVEL, flights_per_cycle
    from bounceball.validation import check_real
    tables = _bed_tables(beds)
    alt = ALTERNATION_LEVEL if alternation_level is None else check_real(
        "alternation_level", alternation_level, low=0.0, low_open=True)
    rate = FLIGHT_RATE_LEVEL if rate_level is None else check_real(
        "rate_level", rate_level, low=0.0, low_open=True)
    for name, a in (("ax_alternation", ax_alternation), ("ax_rate", ax_rate)):
        try:
            check_ax(a)
        except TypeError as exc:
            raise TypeError(f"{name}: {exc}") from None
    if (ax_alternation is None) != (ax_rate is None):
        raise ValueError("ax_alternation and ax_rate must be given together or both left None")
    if ax_alternation is None:
        import matplotlib.pyplot as plt
        _, (ax_alternation, ax_rate) = plt.subplots(2, 1, sharex=True, figsize=(4.0, 4.5),
                                                     layout="constrained")
    for lab, (r_, s_) in tables.items():
        sty = "k.-" if "100" in str(lab) else "o-"
        if "dem_alternation" in s_:
            ax_alternation.plot(s_.gamma, s_.dem_alternation, sty, ms=2, lw=0.8, label=lab)
        fr = flights_per_cycle(r_)
        ax_rate.plot(fr.index, fr.to_numpy(), sty, ms=2, lw=0.8, label=lab)
    ax_alternation.axhline(alt, color="k", lw=0.6, ls=":")
    ax_alternation.set_ylabel("odd/even alternation [T]", fontsize=7)
    ax_alternation.set_title(f"Γ'₁: alternation first > {alt} T", fontsize=7)
    ax_alternation.legend(fontsize=5.5, loc="upper left")   # Γ < 3.5: every curve is near 0
    ax_rate.axhline(rate, color="k", lw=0.6, ls=":")
    ax_rate.set_ylabel("flights per cycle", fontsize=7)
    ax_rate.set_xlabel("Γ")
    ax_rate.set_title(f"Γ*₁: flights per cycle first < {rate} above Γ'₁", fontsize=7)
    for a_ in (ax_alternation, ax_rate):
        a_.tick_params(labelsize=6)
    return ax_alternation, ax_rate
