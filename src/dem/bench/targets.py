"""The engine's targets read off a benchmark run (issue 28): where two threads
start to beat one, the two-core comparison with LAMMPS, the distance to the
machine's limit, and each target beside its measured number.

:func:`thread_crossover` finds the bed size where a two-thread step becomes
faster than a one-thread step, from costs measured at a few sizes
(:func:`bed_crossover`: from the benchmark's beds, each vibrated for about a
cycle);
:func:`scaling_summary` turns the rows of :func:`dem.bench.engine.scaling`
into one line per bed size (dem on 1 and 2 threads, the faster LAMMPS style
on 1 and 2 ranks, what ``Simulation(threads=None)`` picks there and what it
loses against the faster choice) plus the crossover and the two-core
comparisons at 1000-2000 and 2e4-1e5 discs; :func:`issue28_targets` collects
every target of the issue beside the number a ``figures/bench_dem.py`` run
measured, and by how much it is missed.

These functions only read numbers; nothing is timed here.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

__all__ = ["thread_crossover", "bed_crossover", "scaling_summary", "issue28_targets", "TARGETS",
           "SMALL_BEDS", "LARGE_BEDS"]

SMALL_BEDS = (1000, 2000)
"""Bed sizes (discs) of the two-core target met by one thread or two (issue 28, Part B)."""
LARGE_BEDS = (20000, 100000)
"""Bed sizes (discs) of the two-core target met by two threads."""

TARGETS = {"dem_1_thread_vs_lammps_granular_1_rank": 3.0,
           "dem_1_thread_vs_lammps_hooke_history_1_rank": 2.3,
           "dem_1_thread_ns_per_particle_step": 12.0,
           "two_cores_vs_lammps_best_2_ranks": 2.0,
           "cold_compile_s": 30.0,
           "loaded_2_threads_vs_1_thread": 0.9}
"""Issue 28's targets: ratios are "at least", ns per particle-step and compile
seconds "at most"."""

_DEM = "dem"
_STYLES = ("lammps_granular", "lammps_hooke_history")


def thread_crossover(sizes, ns_1, ns_2) -> dict:
    """The bed size where two threads start to beat one.

    The speed-up ``ns_1 / ns_2`` is interpolated linearly in ``log N``
    between the last size where it is below 1 and the first where it is 1
    or more (a step's fixed cost, the parallel region's entry and exit, is
    shared by more particles as N grows, so the speed-up rises with N).

    Parameters
    ----------
    sizes : sequence of float
        Bed sizes (particles), increasing, at least one.
    ns_1, ns_2 : sequence of float
        Cost per particle-step on 1 and 2 threads at each size (> 0).

    Returns
    -------
    dict
        ``n`` (the crossover size; None if two threads never win), ``how``:
        ``"interpolated"``, ``"at or below the smallest size"`` (two threads
        already win at the first size: ``n`` is that size, an upper bound) or
        ``"above the largest size"``; ``speedups`` at each size.
    """
    n = np.asarray(sizes, dtype=float)
    a = np.asarray(ns_1, dtype=float)
    b = np.asarray(ns_2, dtype=float)
    if n.ndim != 1 or n.size == 0 or a.shape != n.shape or b.shape != n.shape:
        raise ValueError("sizes, ns_1 and ns_2 must be 1-d sequences of one equal length >= 1, "
                         f"got shapes {n.shape}, {a.shape}, {b.shape}")
    if not (np.all(np.isfinite(n)) and np.all(n > 0) and np.all(np.diff(n) > 0)):
        raise ValueError(f"sizes must be positive and increasing, got {n.tolist()}")
    if not (np.all(np.isfinite(a)) and np.all(a > 0) and np.all(np.isfinite(b))
            and np.all(b > 0)):
        raise ValueError("ns_1 and ns_2 must be positive and finite")
    s = a / b
    out: dict = {"speedups": s.tolist()}
    wins = np.nonzero(s >= 1.0)[0]
    if wins.size == 0:
        out.update(n=None, how="above the largest size")
        return out
    k = int(wins[0])
    if k == 0:
        out.update(n=float(n[0]), how="at or below the smallest size")
        return out
    x0, x1 = math.log(n[k - 1]), math.log(n[k])
    f = (1.0 - s[k - 1]) / (s[k] - s[k - 1])
    out.update(n=float(math.exp(x0 + f * (x1 - x0))), how="interpolated")
    return out


def bed_crossover(beds, threads_pay_from: int) -> dict:
    """:func:`thread_crossover` from the per-bed rows of a benchmark
    (:func:`dem.bench.lammps.bed_throughput`: each bed vibrated for about a
    cycle, so the speed-ups are cycle-weighted, unlike a scaling run's few
    thousand steps from the settled, dense state), and whether
    ``Simulation(threads=None)`` takes one thread on every bed where one
    thread is the faster.

    Parameters
    ----------
    beds : pandas.DataFrame or list of dict
        Rows with ``bed``, ``code``, ``threads``, ``n_particles``,
        ``particle_steps_per_s``; the ``dem`` rows on 1 and 2 threads are used.
    threads_pay_from : int
        :data:`dem.simulation.THREADS_PAY_FROM`.

    Returns
    -------
    dict
        ``beds`` (per bed ``n_particles`` and ``thread_speedup_2``, by size),
        the crossover (``n``, ``how``), ``threads_pay_from`` and
        ``default_one_thread_where_one_is_faster``.
    """
    df = pd.DataFrame(beds)
    need = {"bed", "code", "threads", "n_particles", "particle_steps_per_s"}
    if not need <= set(df.columns):
        raise ValueError(f"beds must have columns {sorted(need)}, got {sorted(df.columns)}")
    if isinstance(threads_pay_from, bool) or not isinstance(threads_pay_from, (int, np.integer)) \
            or threads_pay_from < 1:
        raise ValueError(f"threads_pay_from must be an int >= 1, got {threads_pay_from!r}")
    d = df[df.code == _DEM]
    lines: list[dict] = []
    for bed, g in d.groupby("bed", sort=False):
        med = g.groupby("threads").particle_steps_per_s.median()
        if 1 in med and 2 in med:
            lines.append({"bed": str(bed).split("\n")[0], "n_particles": int(g.n_particles.iloc[0]),
                          "thread_speedup_2": float(med[2] / med[1])})
    lines.sort(key=lambda ln: ln["n_particles"])
    if not lines:
        raise ValueError("beds has no dem rows on both 1 and 2 threads")
    sizes = [ln["n_particles"] for ln in lines]
    if len(set(sizes)) != len(sizes):
        raise ValueError(f"beds must have one bed per size, got sizes {sizes}")
    cross = thread_crossover(sizes, [1.0] * len(lines),
                             [1.0 / ln["thread_speedup_2"] for ln in lines])
    return {"beds": lines, "n": cross["n"], "how": cross["how"],
            "threads_pay_from": int(threads_pay_from),
            "default_one_thread_where_one_is_faster": all(
                ln["n_particles"] < threads_pay_from for ln in lines
                if ln["thread_speedup_2"] < 1.0)}


def _lammps_best(g: pd.DataFrame, ranks: int):
    rows = g[g.code.isin(_STYLES) & (g.threads == ranks)]
    if rows.empty:
        return None, None
    best = rows.loc[rows.ns_per_particle_step.idxmin()]
    return float(best.ns_per_particle_step), str(best.code).replace("lammps_", "")


def scaling_summary(scaling, threads_pay_from: int, limit=None) -> dict:
    """One line per bed size of a scaling run, the crossover and the
    two-core comparisons.

    Parameters
    ----------
    scaling : pandas.DataFrame or list of dict
        Rows of :func:`dem.bench.engine.scaling`: ``code``, ``threads``,
        ``n_particles``, ``ns_per_particle_step``.
    threads_pay_from : int
        The size from which ``Simulation(threads=None)`` takes more than one
        chunk (:data:`dem.simulation.THREADS_PAY_FROM`); below it, one.
    limit : sequence of two float, optional
        The machine's limit, ns per particle-step on one core (low, high).

    Returns
    -------
    dict
        ``sizes``: per size ``n_particles``, ``dem_1_thread_ns``,
        ``dem_2_threads_ns``, ``thread_speedup_2``, ``lammps_best_1_rank_ns``
        and its ``..._style``, the same for 2 ranks, ``dem_1_thread_vs_lammps_best_1_rank``,
        ``dem_2_threads_vs_lammps_best_2_ranks``, ``dem_best_vs_lammps_best_2_ranks``
        (the faster of 1 and 2 threads), ``default_threads`` and
        ``default_vs_best`` (the faster choice's cost over the default's: 1
        when the default picks it), ``dem_1_thread_over_limit`` (with
        ``limit``: the cost over the limit's high and low ends);
        ``crossover`` (:func:`thread_crossover`), ``threads_pay_from``,
        ``default_one_thread_below_crossover``; ``two_cores_small_beds`` and
        ``two_cores_large_beds``: the least ratio against LAMMPS's best on
        2 ranks over the sizes in :data:`SMALL_BEDS` (dem's faster choice)
        and :data:`LARGE_BEDS` (dem on 2 threads), with the sizes used.
    """
    df = pd.DataFrame(scaling)
    need = {"code", "threads", "n_particles", "ns_per_particle_step"}
    if not need <= set(df.columns):
        raise ValueError(f"scaling must have columns {sorted(need)}, got {sorted(df.columns)}")
    if isinstance(threads_pay_from, bool) or not isinstance(threads_pay_from, (int, np.integer)) \
            or threads_pay_from < 1:
        raise ValueError(f"threads_pay_from must be an int >= 1, got {threads_pay_from!r}")
    if limit is not None:
        limit = [float(x) for x in limit]
        if len(limit) != 2 or not 0 < limit[0] <= limit[1]:
            raise ValueError(f"limit must be two numbers 0 < low <= high, got {limit!r}")
    dem_rows = df[df.code == _DEM]
    sizes = sorted(set(int(x) for x in dem_rows.n_particles))
    if not sizes:
        raise ValueError("scaling has no dem rows")
    lines = []
    for n in sizes:
        g = df[df.n_particles == n]
        d = g[g.code == _DEM].groupby("threads").ns_per_particle_step.median()
        line: dict = {"n_particles": n, "dem_1_thread_ns": float(d.get(1, np.nan)),
                      "dem_2_threads_ns": float(d.get(2, np.nan))}
        line["thread_speedup_2"] = line["dem_1_thread_ns"] / line["dem_2_threads_ns"]
        for ranks in (1, 2):
            ns, style = _lammps_best(g, ranks)
            rk = f"{ranks}_rank{'s' if ranks > 1 else ''}"
            line[f"lammps_best_{rk}_ns"] = ns
            line[f"lammps_best_{rk}_style"] = style
        if line["lammps_best_1_rank_ns"] is not None:
            line["dem_1_thread_vs_lammps_best_1_rank"] = (line["lammps_best_1_rank_ns"]
                                                          / line["dem_1_thread_ns"])
        best_dem = min(line["dem_1_thread_ns"], line["dem_2_threads_ns"])
        if line["lammps_best_2_ranks_ns"] is not None:
            line["dem_2_threads_vs_lammps_best_2_ranks"] = (line["lammps_best_2_ranks_ns"]
                                                            / line["dem_2_threads_ns"])
            line["dem_best_vs_lammps_best_2_ranks"] = line["lammps_best_2_ranks_ns"] / best_dem
        line["default_threads"] = 1 if n < threads_pay_from else 2
        default_ns = line["dem_1_thread_ns" if n < threads_pay_from else "dem_2_threads_ns"]
        line["default_vs_best"] = best_dem / default_ns
        if limit is not None:
            line["dem_1_thread_over_limit"] = [line["dem_1_thread_ns"] / limit[1],
                                               line["dem_1_thread_ns"] / limit[0]]
        lines.append(line)
    ok = [ln for ln in lines if np.isfinite(ln["dem_1_thread_ns"])
          and np.isfinite(ln["dem_2_threads_ns"])]
    out: dict = {"sizes": lines, "threads_pay_from": int(threads_pay_from)}
    if ok:
        cross = thread_crossover([ln["n_particles"] for ln in ok],
                                 [ln["dem_1_thread_ns"] for ln in ok],
                                 [ln["dem_2_threads_ns"] for ln in ok])
        out["crossover"] = cross
        # at every measured size where one thread is the faster, the default takes one
        out["default_one_thread_below_crossover"] = all(
            ln["default_threads"] == 1 for ln in ok if ln["thread_speedup_2"] < 1.0)
    for key, (lo, hi), field in (("two_cores_small_beds", SMALL_BEDS,
                                  "dem_best_vs_lammps_best_2_ranks"),
                                 ("two_cores_large_beds", LARGE_BEDS,
                                  "dem_2_threads_vs_lammps_best_2_ranks")):
        sel = [ln for ln in lines if lo <= ln["n_particles"] <= hi and field in ln]
        if sel:
            worst = min(sel, key=lambda ln: ln[field])
            out[key] = {"least_ratio": worst[field], "at_n": worst["n_particles"],
                        "sizes": [ln["n_particles"] for ln in sel], "quantity": field,
                        "target": TARGETS["two_cores_vs_lammps_best_2_ranks"]}
    return out


def _entry(measured, target, at_least: bool, command: str) -> dict:
    e: dict = {"measured": measured, "target": target,
               "kind": "at least" if at_least else "at most", "command": command}
    if measured is None:
        e["met"] = None
        return e
    e["met"] = bool(measured >= target if at_least else measured <= target)
    e["missed_by"] = (None if e["met"] else
                      (target / measured if at_least else measured / target))
    return e


def issue28_targets(results: dict, command: str = "make bench-dem") -> dict:
    """Every target of issue 28 beside what a ``figures/bench_dem.py`` run measured.

    Parameters
    ----------
    results : dict
        The run's results (``bench_dem.json``): ``ratios_Table_2_3``,
        ``ratios_Table_3_1``, ``ratios_10_x_Table_3_1`` (:func:`dem.bench.lammps.bed_table`),
        and where measured ``scaling_summary`` (:func:`scaling_summary`),
        ``compile`` (:func:`dem.bench.engine.compile_time`), ``loaded``
        (:func:`dem.bench.engine.loaded_throughput`), ``machine_limit``.
    command : str
        The command that made ``results`` (recorded with each target).

    Returns
    -------
    dict
        Per target ``measured``, ``target``, ``kind`` ("at least" / "at
        most"), ``met`` and ``missed_by`` (the factor still to go, > 1).
    """
    if not isinstance(results, dict):
        raise TypeError(f"results must be a dict, got {type(results).__name__}")
    if not isinstance(command, str):
        raise TypeError(f"command must be a str, got {type(command).__name__}")
    out: dict = {}
    for bed in ("Table_2_3", "Table_3_1"):
        r = results.get(f"ratios_{bed}", {})
        for q in ("dem_1_thread_vs_lammps_granular_1_rank",
                  "dem_1_thread_vs_lammps_hooke_history_1_rank"):
            out[f"{bed}: {q}"] = _entry(r.get(q), TARGETS[q], True, command)
        ns = r.get("dem_1_thread_ns_per_particle_step")
        out[f"{bed}: dem_1_thread_ns_per_particle_step"] = e = _entry(
            ns, TARGETS["dem_1_thread_ns_per_particle_step"], False, command)
        e["machine_limit_ns"] = results.get("machine_limit", {}).get(
            "ns_per_particle_step_one_core")
        out[f"{bed}: dem_best_vs_lammps_best_2_ranks"] = _entry(
            r.get("dem_best_vs_lammps_best_2_ranks"), TARGETS["two_cores_vs_lammps_best_2_ranks"],
            True, command)
    r = results.get("ratios_10_x_Table_3_1", {})
    out["10_x_Table_3_1: dem_2_threads_vs_lammps_best_2_ranks"] = _entry(
        r.get("dem_2_threads_vs_lammps_best_2_ranks"),
        TARGETS["two_cores_vs_lammps_best_2_ranks"], True, command)
    ss = results.get("scaling_summary", {})
    for key in ("two_cores_small_beds", "two_cores_large_beds"):
        if key in ss:
            e = _entry(ss[key]["least_ratio"], ss[key]["target"], True, command)
            e.update(at_n=ss[key]["at_n"], sizes=ss[key]["sizes"], quantity=ss[key]["quantity"])
            out[f"scaling: {key}"] = e
    if "crossover" in ss:
        out["scaling: thread crossover"] = {
            "measured": ss["crossover"]["n"], "how": ss["crossover"]["how"],
            "threads_pay_from": ss["threads_pay_from"],
            "met": ss.get("default_one_thread_below_crossover"),
            "kind": "the default takes one thread below the crossover", "command": command}
    if results.get("beds"):
        pay_from = ss.get("threads_pay_from") or results.get("threads_pay_from")
        if pay_from:
            bc = bed_crossover(results["beds"], int(pay_from))
            out["beds (about a cycle each): thread crossover"] = {
                "measured": bc["n"], "how": bc["how"], "beds": bc["beds"],
                "threads_pay_from": bc["threads_pay_from"],
                "met": bc["default_one_thread_where_one_is_faster"],
                "kind": "the default takes one thread where one is the faster",
                "command": command}
    comp = results.get("compile", {})
    out["cold compile, wall s"] = _entry(comp.get("cold_compile_s"), TARGETS["cold_compile_s"],
                                         False, command)
    out["cold compile, wall s"]["cpu_s"] = comp.get("cold_compile_cpu_s")
    out["cold compile, wall s"]["cached_load_s"] = comp.get("cached_load_s")
    loaded = results.get("loaded", {})
    for q in ("default_2_threads_vs_1_thread", "default_threads_None_vs_1_thread"):
        vals = {k[len("ratios_"):]: v[q] for k, v in loaded.items()
                if k.startswith("ratios_") and isinstance(v, dict) and q in v}
        if vals:
            bed = min(vals, key=lambda k: vals[k])
            e = _entry(vals[bed], TARGETS["loaded_2_threads_vs_1_thread"], True, command)
            e.update(at_bed=bed, per_bed=vals)
            out[f"loaded (one busy process per core): {q}, least over beds"] = e
    chunks = loaded.get("chunks_on_one_thread", {})
    vals = {k: v["ratio"] for k, v in chunks.items() if isinstance(v, dict) and "ratio" in v}
    if vals:
        bed = min(vals, key=lambda k: vals[k])
        e = _entry(vals[bed], TARGETS["loaded_2_threads_vs_1_thread"], True, command)
        e.update(at_bed=bed, per_bed=vals, how="thread CPU time (chunks_on_one_thread)")
        out["load fallback: 2 chunks on 1 OS thread vs 1 chunk, least over beds"] = e
    return out
