"""The probe time series of a run with the detected flights shaded (:func:`plot_probes`).
"""
from __future__ import annotations

import math
import numpy as np
import pandas as pd
from bounceball.validation import check_bool, check_real
from bounceball.plot import (check_ax)


# ---------------------------------------------------------------- probes
def plot_probes(probes, ax=None, *, weight: float | None = None, frequency: float | None = None,
                sim=None, threshold: float = 0.02, min_flight: float = 0.05,
                shade: bool = True):
    """Floor normal force and centre-of-mass height (4.14) against time in
    cycles, with the flights that :func:`dem.analysis.measure.detect_flights` finds
    shaded.

    Parameters
    ----------
    probes : pandas.DataFrame or RunResult
        :attr:`dem.RunResult.probes` (columns ``time``, ``cycle``,
        ``floor_normal``, ``com_height``).
    ax : Axes, pair of Axes, or None
        Two Axes (force, height); one Axes (height on a twin y axis); None:
        a new figure with two panels.
    weight : float, optional
        The bed's weight M g [N] (the force is drawn in units of it); taken
        from ``sim`` if given, else estimated as the mean floor force over the
        whole cycles of the record (momentum balance; good once the
        transient is over).
    frequency : float, optional
        Drive frequency [Hz]; default from ``sim`` or the probes' ``cycle / time``.
    threshold, min_flight :
        Passed to :func:`dem.analysis.measure.detect_flights`.

    Returns
    -------
    list of two Axes
        ``[force_axes, height_axes]``; each flight is an ``axvspan`` patch
        with ``gid == "flight"``.
    """
    from ..analysis.measure import detect_flights
    from ..simulation import Simulation
    if hasattr(probes, "probes") and not isinstance(probes, pd.DataFrame):
        probes = probes.probes
    need = ("time", "cycle", "floor_normal", "com_height")
    if not isinstance(probes, pd.DataFrame) or not set(need) <= set(probes.columns):
        raise ValueError(f"probes must be a DataFrame with columns {sorted(need)} "
                         "(dem.RunResult.probes)")
    if len(probes) < 2:
        raise ValueError(f"probes must have at least 2 rows, got {len(probes)}")
    for c in need:
        if probes[c].dtype.kind not in "iuf":
            raise ValueError(f"probes: column {c} must hold numbers, got dtype {probes[c].dtype}")
        if not np.isfinite(probes[c].to_numpy(float)).all():
            raise ValueError(f"probes: column {c} must hold finite values")
    t = probes["time"].to_numpy(float)
    cyc = probes["cycle"].to_numpy(float)
    force = probes["floor_normal"].to_numpy(float)
    if not (np.diff(t) > 0).all():
        raise ValueError("probes: column time must be strictly increasing")
    _check_probe_axes(ax)
    if sim is not None and not isinstance(sim, Simulation):
        raise TypeError(f"sim must be a dem.Simulation or None, got {type(sim).__name__}")
    if weight is not None:
        weight = check_real("weight", weight, low=0.0, low_open=True)
    if frequency is not None:
        frequency = check_real("frequency", frequency, low=0.0, low_open=True)
    threshold = check_real("threshold", threshold, low=0.0, high=1.0, low_open=True,
                           high_open=True)
    min_flight = check_real("min_flight", min_flight, low=0.0)
    check_bool("shade", shade)
    given = "frequency" if frequency is not None else "sim"
    if sim is not None:
        weight = weight if weight is not None else float(np.sum(sim.masses) * sim.scene.gravity)
        frequency = frequency if frequency is not None else float(sim.scene.frequency)
    own = float(cyc[-1] / t[-1]) if t[-1] > 0 else None     # the probes' cycle = time * f
    if frequency is None:
        frequency = own
        if not frequency or not (math.isfinite(frequency) and frequency > 0):
            raise ValueError("frequency must be given (the probes do not fix it)")
    elif own is not None and abs(frequency - own) > 1e-6 * abs(own):
        raise ValueError(f"{given}: frequency {frequency!r} Hz disagrees with the probes' "
                         f"cycle / time = {own!r} Hz")
    if weight is None:
        whole = cyc <= math.floor(cyc[-1] + 1e-9)
        weight = float(np.mean(force[whole])) if whole.any() else math.nan
        if not weight > 0:
            raise ValueError("weight must be given: the mean floor force over whole cycles "
                             "is not positive (or the record is shorter than one cycle)")
    if not (np.isfinite(weight) and weight > 0):
        raise ValueError(f"weight must be a positive number [N], got {weight!r}")
    flights = detect_flights(t, force, weight, frequency, threshold, min_flight)
    import matplotlib.pyplot as plt
    if ax is None:
        fig, axes = plt.subplots(2, 1, figsize=(7.0, 4.5), sharex=True, layout="constrained")
        fa, ha = axes
        shaded = [fa, ha]
    elif isinstance(ax, (list, tuple, np.ndarray)):
        fa, ha = list(np.ravel(np.asarray(ax, dtype=object)))
        shaded = [fa, ha]
    else:
        fa = ax
        ha = ax.twinx()
        shaded = [fa]
    fa.plot(cyc, force / weight, color="C0", lw=0.9, label="floor normal force")
    fa.set_ylabel("floor force / bed weight")
    ha.plot(cyc, probes["com_height"].to_numpy(float) * 1e3, color="C3", lw=0.9,
            label="centre-of-mass height")
    ha.set_ylabel("centre of mass above base [mm]")
    for a in shaded:
        a.set_xlabel("time [cycles]")
        if shade:
            for i, row in enumerate(flights.itertuples()):
                a.axvspan(row.takeoff * frequency, row.impact * frequency, color="C1",
                          alpha=0.18, lw=0, gid="flight",
                          label="flight (detected)" if i == 0 else None)
    handles = fa.get_legend_handles_labels()
    if ha is not fa and len(shaded) == 1:
        h2 = ha.get_legend_handles_labels()
        handles = (handles[0] + h2[0], handles[1] + h2[1])
    fa.legend(*handles, loc="upper right", fontsize=7)
    return [fa, ha]


def _check_probe_axes(ax):
    """None, one Axes, or a pair of Axes (force, height)."""
    if ax is None or not isinstance(ax, (list, tuple, np.ndarray)):
        check_ax(ax)
        return
    items = list(np.ravel(np.asarray(ax, dtype=object)))
    if len(items) != 2:
        raise ValueError(f"ax must be None, one Axes or a pair of Axes (force, height), got "
                         f"{len(items)} items")
    for a in items:
        check_ax(a, optional=False)
