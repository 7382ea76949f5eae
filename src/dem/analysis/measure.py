"""Measurements on DEM time series (thesis ch. 3.2, 4.3): flight times from
the floor normal force, period detection, bed expansion (4.14) and granular
temperature per cycle (4.15); and the locators of the flight thresholds over a
sweep in Gamma (Gamma'_1, Gamma*_1) from those measurements.

Inputs are the probe tables of :class:`dem.RunResult` (SI units) and, for
the locators, the tables of :func:`dem.compare` (flight times in T).

Vocabulary (shared with :mod:`bounceball`): a motion is ``period-n`` when it
repeats every n drive cycles, whatever the number of flights in a repeat
(``flights_per_repeat``); ``irregular`` when no repeat is found. Chaotic is
not claimed: that needs a positive Lyapunov exponent, which a DEM bed does
not give here.

Flight detection
----------------
The bed is in flight while the floor normal force is below ``threshold``
times the bed's weight (default 2 %). The crossings of that level are found
between samples and the force is then extrapolated linearly (slope of the
bracketing samples, not past the nearest zero-force sample) to zero: a resting bed
unloads smoothly before it leaves, so the level crossing alone would date the
take-off early by ``threshold / (2 pi sqrt(Gamma^2 - 1))`` T. The threshold
must sit above the noise of the force (zero in flight) and below the weight;
with the extrapolation the flight times agree with the exact inelastic-ball
flights to about two samples for thresholds from 0.5 % to 20 % (tests on
synthetic signals).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from bounceball.validation import check_int, check_real

__all__ = ["detect_flights", "classify_period", "alternation", "expansion", "temperature_cycles",
           "TEMPERATURE_CRITERIA", "THESIS_FLOOR_FRACTION",
           "first_crossing", "flights_per_cycle", "flight_thresholds", "seed_thresholds",
           "ALTERNATION_LEVEL",
           "FLIGHT_RATE_LEVEL", "LONG_FLIGHT"]

#: Odd/even flight alternation [T] above which a bed counts as period-doubled.
ALTERNATION_LEVEL = 0.1
#: Flights per drive cycle halfway from 1 (a flight a cycle) to 1/2 (one every 2 cycles).
FLIGHT_RATE_LEVEL = 0.75
#: [T] longer than the inelastic ball's period-2 long flight (<= 1.38 T) and
#: shorter than its single flight above Gamma*_1 (>= 1.5 T).
LONG_FLIGHT = 1.45


def _series(name: str, values, min_size: int = 0) -> np.ndarray:
    """A 1-D float array of finite values, or ``ValueError`` naming ``name``."""
    if isinstance(values, (str, bytes)):
        raise ValueError(f"{name} must be a 1-D array of numbers, got a string")
    try:
        x = np.asarray(values, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be a 1-D array of numbers: {exc}") from None
    if x.ndim != 1:
        raise ValueError(f"{name} must be 1-D, got shape {x.shape}")
    if x.size < min_size:
        raise ValueError(f"{name} needs at least {min_size} values, got {x.size}")
    bad = ~np.isfinite(x)
    if bad.any():
        i = int(np.argmax(bad))
        raise ValueError(f"{name} must be finite: value {x[i]!r} at index {i}")
    return x


def _probes(probes, columns) -> pd.DataFrame:
    if not isinstance(probes, pd.DataFrame):
        raise TypeError(f"probes must be a pandas DataFrame (RunResult.probes), got "
                        f"{type(probes).__name__}")
    missing = [c for c in columns if c not in probes]
    if missing:
        raise ValueError(f"probes lacks the columns {missing} (has {list(probes.columns)})")
    if probes.empty:
        raise ValueError("probes must not be empty")
    for c in columns:
        _series(f"probes[{c!r}]", probes[c])
    return probes


def detect_flights(time, floor_force, weight: float, frequency: float,
                   threshold: float = 0.02, min_flight: float = 0.05) -> pd.DataFrame:
    """Flights of the bed from the floor normal force.

    Parameters
    ----------
    time, floor_force : array_like
        Sample times [s] and the floor normal force [N] (positive: pressing).
    weight : float
        The bed's weight ``M g`` [N].
    frequency : float
        Drive frequency [Hz] (flight times are reported in periods T).
    threshold : float
        Flight while the force is below ``threshold * weight``.
    min_flight : float
        Gaps in the force shorter than this (in T) are not flights: during an
        impact the force of a deep bed flickers as waves cross it.

    Returns
    -------
    pandas.DataFrame
        One row per complete flight: ``takeoff`` and ``impact`` times [s],
        ``takeoff_phase`` (rad, in [0, 2 pi)), ``cycle`` of the take-off and
        ``flight_time`` in T.
    """
    t = _series("time", time, 3)
    f = _series("floor_force", floor_force, 3)
    if t.shape != f.shape:
        raise ValueError(f"time and floor_force must have equal lengths, got {t.size} and {f.size}")
    if np.any(np.diff(t) <= 0):
        raise ValueError("time must be strictly increasing")
    check_real("weight", weight, low=0.0, low_open=True)
    check_real("frequency", frequency, low=0.0, low_open=True)
    check_real("threshold", threshold, low=0.0, high=1.0, low_open=True, high_open=True)
    check_real("min_flight", min_flight, low=0.0)
    level = threshold * weight
    below = f < level
    edges = np.diff(below.astype(np.int8))
    downs = np.where(edges == 1)[0]     # force falls through the level between k and k+1
    ups = np.where(edges == -1)[0]

    def cross(k, falling):
        dt = t[k + 1] - t[k]
        f0, f1 = f[k] - level, f[k + 1] - level
        tc = t[k] + dt * f0 / (f0 - f1)
        slope = (f[k + 1] - f[k]) / dt
        # extrapolate from the level to zero force, but not past the nearest
        # sample (after a take-off, before an impact) where the force is zero
        shift = level / abs(slope) if slope != 0.0 else 0.0
        if falling:
            m = k + 1
            while m < f.size - 1 and f[m] > 0.0:
                m += 1
            return min(tc + shift, max(t[m], tc))
        m = k
        while m > 0 and f[m] > 0.0:
            m -= 1
        return max(tc - shift, min(t[m], tc))
    rows = []
    j = 0
    for k in downs:
        while j < ups.size and ups[j] <= k:
            j += 1
        if j == ups.size:
            break
        t0, t1 = cross(k, True), cross(ups[j], False)
        t1 = max(t1, t0)
        if (t1 - t0) * frequency < min_flight:
            continue
        w = 2 * math.pi * frequency
        rows.append({"takeoff": t0, "impact": t1, "takeoff_phase": (w * t0) % (2 * math.pi),
                     "cycle": int(math.floor(t0 * frequency)), "flight_time": (t1 - t0) * frequency})
    return pd.DataFrame(rows, columns=["takeoff", "impact", "takeoff_phase", "cycle", "flight_time"])


def classify_period(flight_times, tol: float = 0.03, max_period: int = 8,
                    takeoff=None) -> dict:
    """Period of a sequence of flights, counted in drive cycles as in
    :mod:`bounceball` (a motion that repeats every n cycles is period-n).

    The flights repeat after p flights if, grouping them by their index mod p,
    every group's standard deviation is at most ``tol`` (in T): robust to the
    cycle-to-cycle scatter of a DEM bed. The smallest such p wins. The period
    in drive cycles is the number of cycles those p flights (with the contacts
    between them) span: the median over the sequence of
    ``round(takeoff[i + p] - takeoff[i])`` when the take-off times are given,
    else the summed mean flight time of the p flights rounded up to whole
    cycles. So a single 1.94 T flight every second cycle is period-2 with one
    flight per repeat, as in ``bounceball.flight_times(6, 0)``; a short and a
    long flight alternating over two cycles is period-2 with two.

    Parameters
    ----------
    flight_times : array_like
        Flight times in drive periods T (finite, >= 0), at least 3.
    tol : float
        Largest standard deviation [T] of a group of repeating flights.
    max_period : int
        Longest repeat tried, in flights.
    takeoff : array_like, optional
        Take-off times of the same flights in drive cycles (time x frequency),
        increasing.

    Returns
    -------
    dict
        ``kind``: ``"period-n"`` (n drive cycles) or ``"irregular"`` (no repeat
        of up to ``max_period`` flights within ``tol``; a DEM bed's scatter and
        chaos look alike here: no Lyapunov exponent is measured, so this is not
        called chaotic); ``period_cycles`` (n or None); ``flights_per_repeat``
        (p or None); ``flight_times`` (the distinct group means, sorted, merged
        within ``tol``; all flights sorted if irregular); ``spread`` (the largest
        group standard deviation, T).
    """
    x = _series("flight_times", flight_times, 3)
    if np.any(x < 0):
        raise ValueError("flight_times must be >= 0")
    check_int("max_period", max_period, 1)
    check_real("tol", tol, low=0.0, low_open=True)
    if takeoff is not None:
        takeoff = _series("takeoff", takeoff)
        if takeoff.size != x.size:
            raise ValueError(f"takeoff must have one time per flight: {takeoff.size} for "
                             f"{x.size} flights")
        if np.any(np.diff(takeoff) <= 0):
            raise ValueError("takeoff must be strictly increasing")
    for p in range(1, min(max_period, x.size // 3) + 1):
        groups = [x[i::p] for i in range(p)]
        spread = max(float(g.std()) for g in groups)
        if spread <= tol:
            means = np.array([g.mean() for g in groups])
            distinct = np.sort(means)
            keep = np.concatenate(([True], np.diff(distinct) > tol))
            if takeoff is not None:
                cycles = int(np.median(np.round(takeoff[p:] - takeoff[:-p])))
            else:
                cycles = int(math.ceil(means.sum() - 1e-9))
            cycles = max(cycles, 1)
            return {"kind": f"period-{cycles}", "period_cycles": cycles,
                    "flights_per_repeat": p, "flight_times": distinct[keep], "spread": spread}
    return {"kind": "irregular", "period_cycles": None, "flights_per_repeat": None,
            "flight_times": np.sort(x), "spread": float(x.std())}


def alternation(flight_times) -> float:
    """Period-doubling indicator: ``|mean(odd flights) - mean(even flights)|`` in T.

    Near zero for a motion that repeats every flight; about the difference
    between the long and the short flight after a period doubling. Less
    sensitive to cycle-to-cycle scatter than :func:`classify_period`, so it
    locates Gamma'_1 in noisy beds.
    """
    x = _series("flight_times", flight_times, 4)
    if np.any(x < 0):
        raise ValueError("flight_times must be >= 0")
    n = x.size - x.size % 2
    return float(abs(x[0:n:2].mean() - x[1:n:2].mean()))


def expansion(probes: pd.DataFrame, h_cm0: float, gamma: float, frequency: float,
              g: float = 9.81, start_cycle: float = 0.0) -> dict:
    """Mean dimensionless expansion ``(h_cm - h_cm,0) w^2 / g`` (thesis fig 4.8)
    over the samples after ``start_cycle``, with its spread over cycles.

    ``h_cm0`` is the centre-of-mass height of the bed at rest (4.14).
    """
    check_real("h_cm0", h_cm0, low=0.0)
    gamma = check_real("gamma", gamma, low=0.0)
    frequency = check_real("frequency", frequency, low=0.0, low_open=True)
    g = check_real("g", g, low=0.0, low_open=True)
    start_cycle = check_real("start_cycle", start_cycle)
    _probes(probes, ["cycle", "com_height"])
    p = probes[probes["cycle"] > start_cycle]
    if p.empty:
        raise ValueError("no samples after start_cycle")
    w = 2 * math.pi * frequency
    x = (p["com_height"] - h_cm0) * w * w / g
    per_cycle = x.groupby(np.floor(p["cycle"] - 1e-9)).mean()
    return {"expansion": float(x.mean()),
            "cycle_std": float(per_cycle.std(ddof=1)) if per_cycle.size > 1 else 0.0,
            "n_cycles": int(per_cycle.size), "gamma": gamma}


TEMPERATURE_CRITERIA = ("end", "floor")
"""The criteria of :func:`temperature_cycles`: ``end`` (the value at the end of
the drive cycle against the cycle's peak) and ``floor`` (the least value
between the cycle's peak and the next cycle's peak against the peak)."""
THESIS_FLOOR_FRACTION = 0.03
"""Fig 4.9's "completely dissipated" under the ``floor`` criterion: between
one impact and the next the temperature falls to at most 3 % of the impact's
peak (1.5 decades), where the trace of the figure's linear axis lies on its
zero line; a trace still at 10 % of its peak (one decade) is visibly not
dissipated. (The thesis prints no level; see the shallow-bed study's summary
for the shares at 1 % and 10 % too.)"""


def temperature_cycles(probes: pd.DataFrame, dissipated_fraction: float = 0.05, *,
                       criterion: str = "end") -> pd.DataFrame:
    """Granular temperature (4.15) per cycle: its peak, its value at the end
    of the cycle, the least value between this cycle's peak and the next's
    (``floor``; to the last sample for the last cycle), and whether it was
    dissipated before the next cycle (thesis fig 4.9).

    Parameters
    ----------
    probes : DataFrame
        Columns ``cycle`` and ``temperature``.
    dissipated_fraction : float
        A cycle is dissipated when its measured value is at most this fraction
        of its peak (the thesis's "completely dissipated" under ``floor``:
        :data:`THESIS_FLOOR_FRACTION`, 0.03).
    criterion : {"end", "floor"}
        ``end`` (the default, the committed numbers' meaning): the value at the
        last sample of the drive cycle, which may already hold the rise of the
        next impact or the lift-off; ``floor``: the least value after the
        cycle's peak (its impact) and before the next cycle's peak, the level
        fig 4.9's trace falls to before the next impact. Under ``floor`` the
        last cycle (no next impact bounds it) and cycles with fewer than half
        the median samples (a part of a cycle at the record's ends) are left
        out.

    Returns
    -------
    DataFrame
        One row per cycle: ``cycle``, ``peak``, ``end``, ``floor``,
        ``decades`` (log10 of peak / floor; a floor of 0 counts as the
        smallest normal float, a peak of 0 as 0 decades) and ``dissipated``.
    """
    check_real("dissipated_fraction", dissipated_fraction, low=0.0, high=1.0)
    if not isinstance(criterion, str) or criterion not in TEMPERATURE_CRITERIA:
        raise ValueError(f"criterion must be one of {list(TEMPERATURE_CRITERIA)}, "
                         f"got {criterion!r}")
    _probes(probes, ["cycle", "temperature"])
    c = np.floor(probes["cycle"].to_numpy(float) - 1e-9).astype(int)
    temp = probes["temperature"].to_numpy(float)
    cycles = np.unique(c)
    peak_at = np.array([np.flatnonzero(c == k)[np.argmax(temp[c == k])] for k in cycles])
    counts = np.array([np.count_nonzero(c == k) for k in cycles])
    tiny = float(np.finfo(float).tiny)         # a floor of 0: about 308 decades below
    rows = []
    for i, cyc in enumerate(cycles):
        if criterion == "floor" and (i + 1 == cycles.size or counts[i] < 0.5 * np.median(counts)):
            continue                # no next impact to bound it, or a part of a cycle
        peak = float(temp[peak_at[i]])
        end = float(temp[np.flatnonzero(c == cyc)[-1]])
        stop = peak_at[i + 1] if i + 1 < cycles.size else temp.size - 1
        floor = float(temp[peak_at[i]:stop + 1].min())
        value = end if criterion == "end" else floor
        rows.append({"cycle": int(cyc), "peak": peak, "end": end, "floor": floor,
                     "decades": float(np.log10(peak / max(floor, tiny))) if peak > 0 else 0.0,
                     "dissipated": bool(value <= dissipated_fraction * peak)})
    return pd.DataFrame(rows, columns=["cycle", "peak", "end", "floor", "decades",
                                       "dissipated"])


# ------------------------------------------------------ threshold locators
def first_crossing(x, y, level: float, *, start: int = 0, rising: bool = True,
                   sustained: int = 1) -> tuple[float | None, int | None]:
    """First crossing of ``level`` by ``y(x)``, interpolated linearly.

    Scans the pairs ``(i - 1, i)`` for ``i > start`` (and ``i >= 1``) in order;
    a rising crossing is ``y[i-1] < level <= y[i]``, a falling one
    ``y[i-1] >= level > y[i]``. Pairs with a non-finite ``y`` are skipped.
    With ``sustained = n > 1`` a crossing counts only when ``y`` stays past
    the level at ``i`` and the ``n - 1`` samples after it (as many as there
    are: the end of the series does not refute it), so that one outlying
    sample (a single irregular run) is not taken for the onset.

    Returns
    -------
    (x_cross, i) : the interpolated abscissa and the index ``i`` after it, or
    ``(None, None)`` when ``y`` never crosses.
    """
    x = _series("x", x)
    y = np.asarray(y, dtype=float)
    if y.shape != x.shape:
        raise ValueError(f"y must have the shape of x {x.shape}, got {y.shape}")
    if np.any(np.diff(x) <= 0):
        raise ValueError("x must be strictly increasing")
    level = check_real("level", level)
    start = check_int("start", start, 0)
    if not isinstance(rising, (bool, np.bool_)):
        raise ValueError(f"rising must be True or False, got {rising!r}")
    sustained = check_int("sustained", sustained, 1)
    past = (y >= level) if rising else (y < level)
    for i in range(max(start, 1), x.size):
        a, b = y[i - 1], y[i]
        if np.isfinite(a) and np.isfinite(b) and ((a < level <= b) if rising else (a >= level > b)) \
                and past[i:i + sustained].all():
            return float(x[i - 1] + (x[i] - x[i - 1]) * (level - a) / (b - a)), i
    return None, None


def _ok_runs(runs: pd.DataFrame, columns) -> pd.DataFrame:
    if not isinstance(runs, pd.DataFrame):
        raise TypeError(f"runs must be a DataFrame (Comparison.flights), got {type(runs).__name__}")
    missing = [c for c in columns if c not in runs]
    if missing:
        raise ValueError(f"runs lacks the columns {missing}")
    return runs[runs["error"].isna()] if "error" in runs else runs


def flights_per_cycle(runs: pd.DataFrame) -> pd.Series:
    """Flights per drive cycle after the transient, pooled over seeds, per Gamma.

    ``runs``: one row per DEM run, as :attr:`dem.Comparison.flights` (columns
    ``gamma``, ``all_flights``, ``cycles``, ``transient_cycles``; rows with an
    ``error`` are left out). Period-1 and period-2 beds with a short and a long
    flight take one flight a cycle; above Gamma*_1 the ball (and the bed) takes
    one long flight every second cycle, 1/2 a cycle.

    Returns
    -------
    pandas.Series indexed by Gamma (sorted).
    """
    ok = _ok_runs(runs, ["gamma", "all_flights", "cycles", "transient_cycles"])
    if ok.empty:
        raise ValueError("runs has no successful run")
    n = ok["all_flights"].apply(len)
    cyc = ok["cycles"] - ok["transient_cycles"]
    if np.any(cyc <= 0):
        raise ValueError("runs must have cycles > transient_cycles")
    return (n.groupby(ok["gamma"]).sum() / cyc.groupby(ok["gamma"]).sum()).sort_index()


def flight_thresholds(summary: pd.DataFrame, runs: pd.DataFrame | None = None, *,
                      alternation_level: float = ALTERNATION_LEVEL,
                      rate_level: float = FLIGHT_RATE_LEVEL,
                      long_flight: float = LONG_FLIGHT, sustained: int = 1) -> dict:
    """Gamma'_1 and Gamma*_1 of a bed from a sweep in Gamma (thesis ch. 7.2).

    * Gamma'_1 (period doubling, eq. 4.13 for the ball): the first Gamma where
      the seed-averaged odd/even flight alternation (``summary.dem_alternation``,
      :func:`alternation`) rises through ``alternation_level`` (interpolated).
    * Gamma*_1 (one flight time again, the long flight spanning two cycles):
      where the flights per cycle (:func:`flights_per_cycle` of ``runs``) first
      fall through ``rate_level`` above Gamma'_1; for the ball this is exactly
      its Gamma*_1.
    * At the Gamma above Gamma'_1 with the fewest flights per cycle: that rate,
      the share of flights longer than ``long_flight`` and their median.

    Older summaries without ``dem_alternation`` fall back to the first Gamma
    whose majority kind is period-2 (midpoint with the Gamma before it).
    ``sustained``: the alternation must stay above its level for that many
    Gammas (:func:`first_crossing`); the flight rate's dip below its level is
    narrow in the beds (one Gamma step), so Gamma*_1 takes its first crossing.

    Returns
    -------
    dict with ``gamma_prime``, ``gamma_star`` (None when not crossed),
    ``fewest_flights_above_gamma_prime`` and ``method``.
    """
    if not isinstance(summary, pd.DataFrame) or "gamma" not in summary:
        raise ValueError("summary must be a DataFrame with a gamma column (Comparison.summary)")
    alternation_level = check_real("alternation_level", alternation_level, low=0.0, low_open=True)
    rate_level = check_real("rate_level", rate_level, low=0.0, low_open=True)
    long_flight = check_real("long_flight", long_flight, low=0.0, low_open=True)
    summ = summary.sort_values("gamma")
    g = summ["gamma"].to_numpy(dtype=float)
    if "dem_alternation" in summ:
        gp, i = first_crossing(g, summ["dem_alternation"].to_numpy(dtype=float), alternation_level,
                               sustained=sustained)
        gs, fewest = None, None
        if i is not None and runs is not None and "all_flights" in runs:
            rate = flights_per_cycle(runs)
            rg = rate.index.to_numpy(dtype=float)
            gs = first_crossing(rg, rate.to_numpy(), rate_level,
                                start=int(np.searchsorted(rg, gp)),  # type: ignore[arg-type]  # set with i
                                rising=False)[0]
            above = rate[rate.index > gp]
            if len(above):
                g_min = float(above.idxmin())
                ok = _ok_runs(runs, ["gamma"])
                ok = ok[np.isclose(ok["gamma"], g_min)]
                fl = np.concatenate([np.asarray(f, float) for f in ok["all_flights"]])
                long = fl[fl > long_flight]
                fewest = {"gamma": g_min, "flights_per_cycle": float(above.min()),
                          f"share_of_flights_over_{long_flight}_T": float(len(long) / max(len(fl), 1)),
                          "median_long_flight_T": float(np.median(long)) if len(long) else None}
        return {"gamma_prime": gp, "gamma_star": gs, "fewest_flights_above_gamma_prime": fewest,
                "method": f"Γ'1: alternation > {alternation_level} T; Γ*1: flights per cycle "
                          f"< {rate_level}"}
    kind = summ["dem_kind"].to_numpy()
    p2 = np.where(kind == "period-2")[0]
    gp = float(0.5 * (g[p2[0]] + g[p2[0] - 1])) if p2.size and p2[0] > 0 else None
    return {"gamma_prime": gp, "gamma_star": None, "method": "first period-2 (majority)"}


def seed_thresholds(runs: pd.DataFrame, *, alternation_level: float = ALTERNATION_LEVEL,
                    rate_level: float = FLIGHT_RATE_LEVEL, sustained: int = 2) -> dict:
    """Gamma'_1 and Gamma*_1 of each seed alone, and their spread over seeds.

    :func:`flight_thresholds` applied to one seed's runs at a time: its
    Gamma'_1 where that seed's alternation (column ``alternation``) first
    rises through ``alternation_level`` and stays above it for ``sustained``
    Gammas, its Gamma*_1 where its flights per cycle first fall through
    ``rate_level`` above it. One seed has one run
    per Gamma: a single irregular run below the doubling (an alternation of
    0.11 T at Gamma = 1.6, say) would otherwise be taken for its onset. The
    pooled locator averages the seeds first; the spread here says how far a
    single run of the bed can place a threshold.

    Parameters
    ----------
    runs : DataFrame
        One row per run (:attr:`dem.Comparison.flights`): ``gamma``, ``seed``,
        ``alternation``, ``all_flights``, ``cycles``, ``transient_cycles``;
        rows with an ``error`` are left out.

    Returns
    -------
    dict with ``by_seed`` (list of ``{"seed", "gamma_prime", "gamma_star"}``,
    None where a seed does not cross) and, for each threshold, ``mean``,
    ``std`` (ddof 1, None below two crossing seeds) and ``crossed`` (how
    many seeds cross) under ``gamma_prime`` and ``gamma_star``.
    """
    ok = _ok_runs(runs, ["gamma", "seed", "alternation", "all_flights", "cycles",
                         "transient_cycles"])
    if ok.empty:
        raise ValueError("runs has no successful run")
    by_seed = []
    for seed, r in ok.groupby("seed", sort=True):
        summ = r.groupby("gamma", as_index=False)["alternation"].mean().rename(
            columns={"alternation": "dem_alternation"})
        d = flight_thresholds(summ, r, alternation_level=alternation_level,
                              rate_level=rate_level, sustained=sustained)
        by_seed.append({"seed": int(seed), "gamma_prime": d["gamma_prime"],
                        "gamma_star": d["gamma_star"]})
    out: dict = {"by_seed": by_seed}
    for k in ("gamma_prime", "gamma_star"):
        v = np.array([b[k] for b in by_seed if b[k] is not None], dtype=float)
        out[k] = {"mean": float(v.mean()) if v.size else None,
                  "std": float(v.std(ddof=1)) if v.size > 1 else None, "crossed": int(v.size)}
    return out
