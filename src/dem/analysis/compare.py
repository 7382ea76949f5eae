"""DEM beds against the reduced model (thesis ch. 3.2, 4.3-4.4, 7.2).

* :func:`measure_flights` -- run a scene and read its flight times from the
  floor normal force.
* :func:`compare` -- flight times of a scene over a list of Gamma, several
  seeds, set beside the ball-on-a-plate attractor (``bounceball``): a
  :class:`Comparison` with a per-Gamma summary (uncertainties included) and the
  per-run flights; :func:`summarize` rebuilds the summary from stored runs.
* :func:`effective_restitution` -- drop a settled bed on a fixed base and take
  the ratio of centre-of-mass velocities after/before (thesis §4.4: ~0.11).
* :func:`sweep_shift` -- what moved between two sweeps of one plan (an engine
  version against another): per Gamma and quantity, the shift in seed errors.
* :func:`rest_height` -- centre-of-mass height of the bed at rest (h_cm,0 of 4.14).

SI units; flight times in drive periods T.
"""
from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

import bounceball as bb
from bounceball.validation import check_int, check_real, check_restitution

from .measure import alternation, classify_period, detect_flights
from ..scene import Scene
from ..simulation import Simulation
from ..io.sweep import run_sweep

__all__ = ["measure_flights", "compare", "Comparison", "summarize", "run_kinds",
           "effective_restitution", "rest_height", "sweep_shift", "SHIFT_QUANTITIES"]


def measure_flights(scene: Scene, *, cycles: float = 20, transient_cycles: float = 6,
                    samples_per_cycle: int = 200, threshold: float = 0.02,
                    min_flight: float = 0.05, tol: float = 0.05) -> dict:
    """Run ``scene`` for ``cycles`` and detect its flights (after the transient).

    Returns a dict: ``flights`` (DataFrame of :func:`dem.analysis.measure.detect_flights`
    after ``transient_cycles``), ``kind`` (``"period-n"``: repeats every n drive
    cycles; ``"irregular"``; ``"no flight"``; ``"too few flights"``: see
    :func:`dem.analysis.measure.classify_period`), ``period_cycles`` and
    ``flights_per_repeat`` (None unless periodic), ``flight_times`` (distinct, T),
    ``spread`` (largest cycle-to-cycle standard deviation, T), ``probes``, the
    run's cost (``steps``, ``particle_steps``, ``particle_steps_per_second``,
    ``seconds``) and its ``large_overlaps`` (contact-steps above 3 % of a
    radius) and ``max_overlap`` (radii).
    """
    _check_run(scene, cycles, transient_cycles, samples_per_cycle)
    check_real("threshold", threshold, low=0.0, high=1.0, low_open=True, high_open=True)
    check_real("min_flight", min_flight, low=0.0)
    check_real("tol", tol, low=0.0, low_open=True)
    sim = Simulation(scene, samples_per_cycle)
    res = sim.run(cycles)
    weight = float(sim.mass.sum() * scene.gravity)
    fl = detect_flights(res.probes["time"], res.probes["floor_normal"], weight, scene.frequency,
                        threshold, min_flight)
    late = fl[fl["cycle"] >= transient_cycles].reset_index(drop=True)
    cls = _classify(late["flight_time"].to_numpy(), late["takeoff"].to_numpy() * scene.frequency,
                    tol)
    return {"flights": late, "kind": cls["kind"], "period_cycles": cls["period_cycles"],
            "flights_per_repeat": cls["flights_per_repeat"], "flight_times": cls["flight_times"],
            "spread": cls["spread"], "probes": res.probes, "steps": res.steps,
            "particle_steps": res.steps * scene.n_particles,
            "particle_steps_per_second": res.particle_steps_per_second, "seconds": res.seconds,
            "large_overlaps": res.large_overlaps, "max_overlap": res.max_overlap}


def _classify(flights, takeoffs, tol: float) -> dict:
    """:func:`dem.analysis.measure.classify_period` of one run's flights (take-offs in
    drive cycles, or None); 'no flight' / 'too few flights' below 3 flights."""
    flights = np.asarray(flights, float)
    if flights.size >= 3:
        return classify_period(flights, tol=tol, takeoff=takeoffs)
    return {"kind": "no flight" if flights.size == 0 else "too few flights",
            "period_cycles": None, "flights_per_repeat": None,
            "flight_times": np.sort(flights), "spread": float("nan")}


def _check_scene(scene) -> Scene:
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a dem.Scene (e.g. dem.Scene.preset('table_3_1')), got "
                        f"{type(scene).__name__}")
    return scene


def _check_run(scene, cycles, transient_cycles, samples_per_cycle) -> None:
    _check_scene(scene)
    cycles = check_real("cycles", cycles, low=0.0, low_open=True)
    check_real("transient_cycles", transient_cycles, low=0.0, high=cycles)
    check_int("samples_per_cycle", samples_per_cycle, 1)


def _check_gammas(gammas) -> np.ndarray:
    if isinstance(gammas, (str, bytes)):
        raise ValueError(f"gammas must be numbers, got {gammas!r}")
    try:
        g = np.atleast_1d(np.asarray(gammas, dtype=float))
    except (TypeError, ValueError) as exc:
        raise ValueError(f"gammas must be numbers: {exc}") from None
    if g.ndim != 1 or g.size == 0:
        raise ValueError(f"gammas must be a non-empty 1-D sequence, got shape {g.shape}")
    bad = ~(np.isfinite(g) & (g >= 0))
    if bad.any():
        raise ValueError(f"gammas must all be finite and >= 0, got {g[bad][0]!r}")
    return g


def _flight_point(scene: str, gamma: float, seed: int, cycles: float, transient_cycles: float,
                  samples_per_cycle: int, threshold: float = 0.02, min_flight: float = 0.05) -> dict:
    """Sweep worker: one (Gamma, seed) point of :func:`compare` (``scene`` as TOML
    text, so that the results table records it)."""
    sc = Scene.from_toml_text(scene)
    m = measure_flights(sc.replace(gamma=gamma, seed=seed), cycles=cycles,
                        transient_cycles=transient_cycles, samples_per_cycle=samples_per_cycle,
                        threshold=threshold, min_flight=min_flight)
    ft = list(m["flight_times"]) if m["kind"].startswith("period") else []
    fl = m["flights"]
    return {"kind": m["kind"], "flights_per_repeat": m["flights_per_repeat"],
            "n_flight_times": len(ft),
            "all_flights": [float(x) for x in fl["flight_time"]],
            "all_takeoffs": [float(x) * sc.frequency for x in fl["takeoff"]],
            "alternation": (alternation(fl["flight_time"]) if len(fl) >= 4 else float("nan")),
            "flight_1": ft[0] if ft else float("nan"),
            "flight_2": ft[1] if len(ft) > 1 else float("nan"),
            **_flight_stats(fl["flight_time"].to_numpy(float)),
            "cycle_spread": m["spread"], "seconds": m["seconds"],
            "particle_steps": m["particle_steps"], "large_overlaps": m["large_overlaps"],
            "max_overlap": m["max_overlap"]}


def _flight_stats(flights: np.ndarray) -> dict:
    """Mean, median and standard deviation of every flight [T] (NaN without flights):
    a flight time for every bed that flies, periodic or not."""
    f = np.asarray(flights, float)
    f = f[np.isfinite(f)]
    return {"mean_flight": float(f.mean()) if f.size else float("nan"),
            "median_flight": float(np.median(f)) if f.size else float("nan"),
            "flight_std": float(f.std(ddof=1)) if f.size > 1 else float("nan"),
            "n_flights": int(f.size)}


@dataclass(frozen=True, eq=False, repr=False)
class Comparison:
    """What :func:`compare` measured: the DEM's flights beside the map's.

    Attributes
    ----------
    summary : pandas.DataFrame
        One row per Gamma (columns in :data:`SUMMARY_COLUMNS`, described in
        :func:`summarize`).
    flights : pandas.DataFrame
        One row per DEM run (Gamma, seed): its parameters (``scene`` TOML,
        ``gamma``, ``seed``, ``cycles``, ...), ``kind``, ``flights_per_repeat``,
        every flight after the transient (``all_flights`` [T], ``all_takeoffs``
        [drive cycles]), ``alternation``, ``flight_1``/``flight_2``, the cost and
        overlaps, and ``error`` (None unless the run failed).
    restitution : float
        The map's coefficient of restitution.
    """

    summary: pd.DataFrame
    flights: pd.DataFrame
    restitution: float

    def __repr__(self) -> str:
        n_seeds = self.flights["seed"].nunique() if "seed" in self.flights else 0
        failed = int(self.flights["error"].notna().sum()) if "error" in self.flights else 0
        cols = [c for c in ("gamma", "n_seeds", "dem_kind", "dem_mean_flight",
                            "dem_median_flight", "dem_flight_1", "dem_flight_2", "map_kind",
                            "map_flight_1", "map_flight_2", "diff_1", "diff_2")
                if c in self.summary]
        table = self.summary[cols].to_string(index=False, float_format=lambda v: f"{v:.3f}")
        return (f"Comparison of {len(self.summary)} Gamma x {n_seeds} seeds "
                f"({len(self.flights)} DEM runs, {failed} failed) with the ball of "
                f"e = {self.restitution:g}; flight times in T, period-n = repeats every n "
                f"drive cycles\n{table}")

    __str__ = __repr__


SUMMARY_COLUMNS = ("gamma", "n_seeds", "dem_kind", "n_failed", "dem_flights_per_repeat",
                   "dem_mean_flight", "dem_median_flight", "dem_flight_std", "dem_n_flights",
                   "dem_flight_1", "dem_flight_2", "dem_seed_std_1", "dem_seed_std_2",
                   "dem_cycle_spread", "dem_alternation", "dem_alternation_std", "map_kind",
                   "map_flight_1", "map_flight_2", "diff_1", "diff_2")


def run_kinds(runs: pd.DataFrame, tol: float = 0.05) -> pd.DataFrame:
    """Kind and flights per repeat of every run, classified from its flights.

    Runs that store ``all_flights`` (and ``all_takeoffs``) are classified
    again with :func:`dem.analysis.measure.classify_period`, so tables written by older
    versions (which counted periods in flights and called an aperiodic run
    'chaotic') read in today's vocabulary; without take-offs the period in
    cycles is the summed flight time rounded up. Failed runs get 'failed'.

    Returns
    -------
    pandas.DataFrame with ``kind`` and ``flights_per_repeat``, indexed like ``runs``.
    """
    if not isinstance(runs, pd.DataFrame):
        raise TypeError(f"runs must be a DataFrame (Comparison.flights), got {type(runs).__name__}")
    tol = check_real("tol", tol, low=0.0, low_open=True)
    kinds, reps = [], []
    for _, r in runs.iterrows():
        if isinstance(r.get("error"), str):
            kinds.append("failed")
            reps.append(float("nan"))
            continue
        fl = r.get("all_flights")
        if fl is None or (np.ndim(fl) == 0 and pd.isna(fl)):
            kind = str(r.get("kind"))
            kinds.append("irregular" if kind == "chaotic" else kind)
            reps.append(float("nan"))
            continue
        tk = r.get("all_takeoffs")
        tk = None if tk is None or (np.ndim(tk) == 0 and pd.isna(tk)) else np.asarray(tk, float)
        cls = _classify(np.asarray(fl, float), tk if tk is not None and len(tk) >= 3 else None, tol)
        kinds.append(cls["kind"])
        reps.append(float("nan") if cls["flights_per_repeat"] is None else cls["flights_per_repeat"])
    return pd.DataFrame({"kind": kinds, "flights_per_repeat": reps}, index=runs.index)


def summarize(runs: pd.DataFrame, gammas=None, *, restitution: float = 0.0,
              tol: float = 0.05) -> pd.DataFrame:
    """One row per Gamma from the per-run table (:attr:`Comparison.flights`).

    Columns: ``gamma``; ``n_seeds`` (successful runs) and ``n_failed``;
    ``dem_kind`` (the most common kind of the runs, :func:`run_kinds`:
    ``period-n`` repeats every n drive cycles, ``irregular``, ``no flight``,
    ``too few flights``; ``failed`` if no run succeeded) and
    ``dem_flights_per_repeat``; ``dem_mean_flight``, ``dem_median_flight`` and
    ``dem_flight_std`` (over every flight of the Gamma's successful runs, pooled:
    a flight time for every bed that flies, whatever its kind) and
    ``dem_n_flights``; ``dem_flight_1``/``dem_flight_2`` (distinct flight
    times, mean over the seeds whose motion had the majority number of flight
    times, T) with their seed standard deviations ``dem_seed_std_1/2`` and the
    mean cycle-to-cycle spread ``dem_cycle_spread``; ``dem_alternation`` (mean
    over seeds of :func:`dem.analysis.measure.alternation`) and its seed std; the map's
    attractor for ``restitution`` (``map_kind``: bounceball's kinds, where
    'chaotic' means a positive Lyapunov exponent; ``map_flight_1/2``) and
    ``diff_1``/``diff_2`` (DEM minus map).
    """
    restitution = check_restitution(restitution)
    if not isinstance(runs, pd.DataFrame) or "gamma" not in runs:
        raise ValueError("runs must be a DataFrame with a gamma column (Comparison.flights)")
    gammas = (np.unique(runs["gamma"].to_numpy(dtype=float)) if gammas is None
              else _check_gammas(gammas))
    kinds = run_kinds(runs, tol)
    failed = runs["error"].notna() if "error" in runs else pd.Series(False, index=runs.index)
    rows = []
    for g in gammas:
        at = np.isclose(runs["gamma"].to_numpy(dtype=float), g)
        ok = runs[at & ~failed.to_numpy()]
        k = kinds[at & ~failed.to_numpy()]
        att = bb.flight_times(float(g), restitution) if g > 1 else None
        mft = list(att.flight_times) if att is not None else []
        row: dict[str, Any] = {"gamma": float(g), "n_seeds": int(len(ok)),
               "dem_kind": k["kind"].mode().iloc[0] if len(ok) else "failed",
               "n_failed": int((at & failed.to_numpy()).sum())}
        rep = k.loc[k["kind"] == row["dem_kind"], "flights_per_repeat"].dropna()
        row["dem_flights_per_repeat"] = float(rep.mode().iloc[0]) if len(rep) else float("nan")
        for c in ("dem_flight_1", "dem_flight_2", "dem_seed_std_1", "dem_seed_std_2",
                  "dem_cycle_spread", "dem_alternation", "dem_alternation_std"):
            row[c] = float("nan")
        pooled = [np.asarray(f, float) for f in ok["all_flights"]
                  if f is not None and np.ndim(f) > 0] if "all_flights" in ok else []
        stats = _flight_stats(np.concatenate(pooled) if pooled else np.zeros(0))
        row.update({f"dem_{k}": v for k, v in stats.items()})
        if len(ok):
            n_major = int(ok["n_flight_times"].mode().iloc[0])
            sel = ok[ok["n_flight_times"] == n_major]
            for j in (1, 2):
                vals = sel[f"flight_{j}"].dropna()
                row[f"dem_flight_{j}"] = float(vals.mean()) if len(vals) else float("nan")
                row[f"dem_seed_std_{j}"] = float(vals.std(ddof=1)) if len(vals) > 1 else float("nan")
            row["dem_cycle_spread"] = float(sel["cycle_spread"].mean())
            if "alternation" in ok:
                row["dem_alternation"] = float(ok["alternation"].mean())
                row["dem_alternation_std"] = (float(ok["alternation"].std(ddof=1)) if len(ok) > 1
                                              else float("nan"))
        row["map_kind"] = att.kind if att is not None else "rest"
        row["map_flight_1"] = mft[0] if mft else float("nan")
        row["map_flight_2"] = mft[1] if len(mft) > 1 else float("nan")
        row["diff_1"] = row["dem_flight_1"] - row["map_flight_1"]
        row["diff_2"] = row["dem_flight_2"] - row["map_flight_2"]
        rows.append(row)
    return pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))


SHIFT_QUANTITIES = ("mean_flight", "flight_1", "flight_2", "alternation", "flights_per_cycle")
"""The per-run quantities :func:`sweep_shift` sets side by side."""


def _per_run(runs: pd.DataFrame) -> pd.DataFrame:
    """The successful runs with :data:`SHIFT_QUANTITIES` as columns (NaN where a
    run does not give one: no second flight time, no stored flights)."""
    if not isinstance(runs, pd.DataFrame) or "gamma" not in runs:
        raise ValueError("runs must be a DataFrame with a gamma column (Comparison.flights)")
    ok = runs[runs["error"].isna()] if "error" in runs else runs
    out = pd.DataFrame({"gamma": ok["gamma"].to_numpy(float)}, index=ok.index)
    for q in SHIFT_QUANTITIES[:4]:
        out[q] = ok[q].to_numpy(float) if q in ok else np.nan
    if {"all_flights", "cycles", "transient_cycles"} <= set(ok.columns):
        out["flights_per_cycle"] = [len(f) / (c - t) if np.ndim(f) > 0 and c > t else np.nan
                                    for f, c, t in zip(ok["all_flights"], ok["cycles"],
                                                       ok["transient_cycles"], strict=True)]
    else:
        out["flights_per_cycle"] = np.nan
    return out


def sweep_shift(before, after, *, alpha: float = 0.05) -> pd.DataFrame:
    """What moved between two sweeps of the same plan (two engine versions, say).

    Per Gamma found in both and per quantity ``q`` of :data:`SHIFT_QUANTITIES`
    (each run's mean flight, its distinct flight times, its odd/even
    alternation, its flights per cycle after the transient): the seed means
    ``q_before`` and ``q_after``, ``q_shift`` (after minus before), ``q_z``,
    the shift over its standard error (each side's seed variance over its
    number of seeds, summed: Welch's t) and ``q_p``, Welch's two-sided p-value
    (Welch-Satterthwaite degrees of freedom; with three seeds a side a ``|z|``
    of 2 is no evidence: p is about 0.12). NaN where a side has fewer than two
    values, or neither scatters. The runs of a chaotic bed are not paired by
    seed: a change of the engine that moves a trajectory's last bit sends each
    seed elsewhere, so only the seed statistics compare.

    Parameters
    ----------
    before, after : Comparison or pandas.DataFrame
        The two sweeps (:class:`Comparison`, or its ``flights`` table).
    alpha : float
        ``moved`` is True at a Gamma where any ``q_p`` is below it, or where
        the majority kind of motion changed. Over many Gammas and quantities
        some points pass by chance (a share of about ``alpha`` of the tests).

    Returns
    -------
    pandas.DataFrame, one row per common Gamma: ``gamma``, ``n_before``,
    ``n_after`` (successful runs), ``kind_before``, ``kind_after``
    (:func:`summarize`'s ``dem_kind``), the five columns of each quantity and
    ``moved``.
    """
    from scipy import stats
    alpha = check_real("alpha", alpha, low=0.0, high=1.0, low_open=True, high_open=True)
    tables = [x.flights if isinstance(x, Comparison) else x for x in (before, after)]
    for name, t in zip(("before", "after"), tables, strict=True):
        if not isinstance(t, pd.DataFrame):
            raise TypeError(f"{name} must be a Comparison or its flights DataFrame, "
                            f"got {type(t).__name__}")
        if "gamma" not in t:
            raise ValueError(f"{name} must have a gamma column (Comparison.flights)")
    b, a = (_per_run(t) for t in tables)
    common = np.intersect1d(np.round(b["gamma"].to_numpy(), 9), np.round(a["gamma"].to_numpy(), 9))
    if common.size == 0:
        raise ValueError("before and after have no Gamma in common (with a successful run)")
    kinds = [summarize(t, common).set_index("gamma")["dem_kind"] for t in tables]
    rows = []
    for g in common:
        row: dict[str, Any] = {"gamma": float(g)}
        sides = [x[np.isclose(x["gamma"], g)] for x in (b, a)]
        row["n_before"], row["n_after"] = (int(len(x)) for x in sides)
        row["kind_before"], row["kind_after"] = (str(k.loc[g]) for k in kinds)
        moved = row["kind_before"] != row["kind_after"]
        for q in SHIFT_QUANTITIES:
            vals = [x[q].dropna().to_numpy(float) for x in sides]
            m = [float(v.mean()) if v.size else float("nan") for v in vals]
            var = [float(v.var(ddof=1)) / v.size if v.size > 1 else float("nan") for v in vals]
            se = math.sqrt(var[0] + var[1])
            row[f"{q}_before"], row[f"{q}_after"] = m
            row[f"{q}_shift"] = m[1] - m[0]
            ok = se > 0                      # False for NaN too
            row[f"{q}_z"] = row[f"{q}_shift"] / se if ok else float("nan")
            with warnings.catch_warnings():      # seeds alike to the last digits: p stands
                warnings.simplefilter("ignore", RuntimeWarning)
                row[f"{q}_p"] = (float(stats.ttest_ind(vals[1], vals[0], equal_var=False).pvalue)
                                 if ok else float("nan"))
            moved |= bool(row[f"{q}_p"] < alpha)
        row["moved"] = moved
        rows.append(row)
    return pd.DataFrame(rows)


def compare(scene: Scene, gammas, *, seeds=(0, 1, 2), cycles: float = 20,
            transient_cycles: float = 6, samples_per_cycle: int = 200,
            restitution: float = 0.0, threshold: float = 0.02, min_flight: float = 0.05,
            client=None, workers: int | None = None,
            threads: int | None = None, path=None) -> Comparison:
    """DEM flight times against the ball-on-a-plate map over a list of Gamma.

    Every (Gamma, seed) is a separate run (spread over ``workers`` processes
    with ``threads`` numba threads each, or a dask cluster with ``client``; see
    :func:`dem.io.sweep.run_sweep`; ``path`` makes it resumable). For each Gamma
    the summary gives the DEM's distinct flight times, their seed-to-seed
    standard deviation and cycle-to-cycle spread, the kind of motion (period-n:
    repeats every n drive cycles, as in :mod:`bounceball`), and the map's
    attractor flight times for ``restitution`` (0: the inelastic ball of ch.
    7.2) with the differences. Every bed that flies also gets its mean and
    median flight and their spread, periodic or not. ``threshold`` and
    ``min_flight`` are :func:`dem.analysis.measure.detect_flights`'s (the floor
    force below ``threshold`` bed weights is a flight; shorter flights than
    ``min_flight`` T are dropped).

    Returns
    -------
    Comparison
        ``.summary`` (one row per Gamma, see :func:`summarize`), ``.flights``
        (one row per run), ``.restitution``; printing it shows the summary.

    Raises
    ------
    ValueError, TypeError
        Bad input, before any run. RuntimeError: every run failed (the errors
        are in ``path``).
    """
    gammas = _check_gammas(gammas)
    _check_run(scene, cycles, transient_cycles, samples_per_cycle)
    if isinstance(seeds, (str, bytes)) or not hasattr(seeds, "__iter__"):
        raise ValueError(f"seeds must be a sequence of integers >= 0, got {seeds!r}")
    seeds = [check_int("seeds", s, 0) for s in seeds]
    if not seeds:
        raise ValueError("seeds must not be empty")
    restitution = check_restitution(restitution)
    threshold = check_real("threshold", threshold, low=0.0, high=1.0, low_open=True, high_open=True)
    min_flight = check_real("min_flight", min_flight, low=0.0)
    if scene.is_hopper:
        raise NotImplementedError(f"{scene.name}: dem.Simulation cannot run hopper scenes yet")
    text = scene.to_toml()
    points = [{"scene": text, "gamma": float(g), "seed": s, "cycles": cycles,
               "transient_cycles": transient_cycles, "samples_per_cycle": samples_per_cycle}
              for g in gammas for s in seeds]
    detection = {k: v for k, v in (("threshold", threshold), ("min_flight", min_flight))
                 if v != {"threshold": 0.02, "min_flight": 0.05}[k]}   # defaults keep old stores' keys
    points = [{**p, **detection} for p in points]
    raw = run_sweep(_flight_point, points, path, client=client, workers=workers, threads=threads)
    if raw["error"].notna().all():
        raise RuntimeError(f"every DEM run of compare() failed; the first: {raw['error'].iloc[0]}"
                           + (f" (all rows are in {path})" if path is not None else ""))
    return Comparison(summary=summarize(raw, gammas, restitution=restitution), flights=raw,
                      restitution=restitution)


def rest_height(scene: Scene, settle_time: float | None = None) -> float:
    """Centre-of-mass height above the floor of the bed settled without vibration [m]."""
    _check_scene(scene)
    if settle_time is not None:
        settle_time = check_real("settle_time", settle_time, low=0.0)
    sc = scene.replace(gamma=0.0, gamma_h=0.0,
                       settle_time=scene.settle_time if settle_time is None else settle_time)
    sim = Simulation(sc)
    sim.settle()
    return float(sim.pos[:, 1].mean())


def effective_restitution(scene: Scene, drop_height: float | None = None,
                          samples: int = 4000, dilation: float = 0.0) -> dict:
    """Drop the settled bed from ``drop_height`` (default 2 mean diameters) onto
    the fixed floor; ``e_eff = -v_cm(after) / v_cm(before)`` with v_cm the
    vertical centre-of-mass velocity just before the floor force rises and its
    largest upward value after the impact (thesis §4.4, after Lan & Rosato 1995).

    ``dilation`` stretches the settled bed vertically before the drop: every
    particle's height above the lowest centre line grows by the factor
    ``1 + dilation``, so the layers arrive one after another as in a bed that
    has dilated in flight (0: the compact, settled bed). The result depends on
    it strongly: the thesis does not say in which state its bed was dropped.
    """
    _check_scene(scene)
    samples = check_int("samples", samples, 2)
    sc = scene.replace(gamma=0.0, gamma_h=0.0)
    h = 2 * sc.d_mean if drop_height is None else check_real("drop_height", drop_height, low=0.0,
                                                              low_open=True)
    dilation = check_real("dilation", dilation, low=0.0, high=10.0)
    sim = Simulation(sc, samples_per_cycle=1)
    sim.settle()
    pos = sim.pos.copy()
    base = float(sim.radius.max())
    pos[:, 1] = base + (pos[:, 1] - base) * (1.0 + dilation) + h
    sim.set_state(pos=pos, vel=np.zeros_like(sim.vel), omega=np.zeros_like(sim.omega))
    fall = math.sqrt(2 * h / sc.gravity)
    total = 3 * fall + 0.05
    steps = max(1, int(total / samples / sim.dt))
    m = sim.mass
    t: Any = []
    vcm: Any = []
    floor: Any = []
    for _ in range(samples):
        sim.step(steps, vibrate=False)
        t.append(sim.t)
        vcm.append(float((m * sim.vel[:, 1]).sum() / m.sum()))
        floor.append(float(-sim.wall_force[sim.walls.index("floor"), 1]))
    t, vcm, floor = map(np.asarray, (t, vcm, floor))
    weight = m.sum() * sc.gravity
    hit = np.argmax(floor > 0.02 * weight)
    if floor[hit] <= 0.02 * weight:
        raise RuntimeError("the dropped bed never reached the floor; increase samples")
    v_before = vcm[max(hit - 1, 0)]
    v_after = vcm[hit:].max()
    return {"e_eff": -v_after / v_before, "v_before": v_before, "v_after": v_after,
            "drop_height": h, "dilation": dilation, "time": t, "com_velocity": vcm,
            "floor_force": floor}
