"""The chapter-5 numbers of a :class:`dem.studies.Convection` study beside the
thesis's: one list of records per ``sweep`` (:data:`dem.studies.convection.SWEEPS`),
each with the DEM value, its uncertainty (cycle-block errors, the seed spread
where there are several seeds, slope errors), the thesis's value or statement
and a verdict (``agrees`` / ``disagrees`` / ``not resolved`` / ``not
measured``; :func:`dem.analysis.trends.verdict`).

The thesis's printed numbers: the fits (5.1)/(5.2) of fig 5.5
(:data:`THESIS_FIT`), the flight phases of figs 5.14-5.16
(:data:`THESIS_FLIGHT`); the other figures give trends (signs), which the
verdicts test. These are the numbers of ``figures/dem_ch5.json``.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy.stats import chi2 as _chi2

from . import convection as cv
from . import fields as fl
from .trends import seed_mean, slope, verdict

__all__ = ["numbers", "trends", "fits", "onset_gamma", "aw_number", "entry_and_centreline",
           "landing", "hinge_slopes", "seed_points", "THESIS_FIT", "THESIS_FLIGHT",
           "THESIS_LANDING", "THESIS_LANDING_READ", "SETTLED_THRESHOLD", "DYW_TOL", "TILT_TOL"]

G = 9.81
TWO_PI = 2 * math.pi
#: Delta y_w [d/cycle] below which the walls count as still (convection: 0.01-0.1 d/cycle)
DYW_TOL = fl.CONVECTION_FLOOR
#: surface tilt [d] across the container below which a bed counts as level (one grain)
TILT_TOL = 1.0
#: numbers the thesis prints (ch. 5.2, fig 5.5 caption)
THESIS_FIT = {"cosh": {"v_c": 0.14, "B": 0.0030, "x_c": 3.86},
              "bessel": {"v_c": 0.14, "B": 0.0055, "x_c": 3.56}}
#: flight phases / 2 pi the thesis reads off figs 5.14-5.16
THESIS_FLIGHT = {"takeoff": 0.20, "falls": 0.54, "landing": 0.64}


class _Numbers:
    """The records of one sweep, in order."""

    def __init__(self, thesis_scene: bool):
        self.thesis_scene = thesis_scene
        self.items: list = []

    def add(self, item, quantity, dem_value, err=math.nan, *, thesis="", unit="",
            seeds=(0,), n_cycles=None, verdict_="", note=""):
        if _num(dem_value) is None and verdict_ in ("", "not resolved") and thesis:
            verdict_ = "not measured"        # no value: the study (or enough of it) was not run
        if not self.thesis_scene:
            thesis, verdict_ = "", ""
        self.items.append({"item": item, "quantity": quantity, "thesis": thesis,
                           "dem": _num(dem_value), "uncertainty": _num(err), "unit": unit,
                           "seeds": list(map(int, seeds)), "n_cycles": n_cycles,
                           "verdict": verdict_, "note": note})


def _num(v):
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if v is None:
        return None
    v = float(v)
    return None if not math.isfinite(v) else float(f"{v:.4g}")


def aw_number(row) -> float:
    """Dimensionless velocity amplitude a omega / sqrt(g d) (figs 5.10, 5.11)."""
    w = TWO_PI * row["frequency"]
    return row["gamma"] * G / w / math.sqrt(G * row["d_mean"])


def numbers(result, *, block_fits: bool = True) -> list:
    """The records of ``result``'s sweep (see the module docstring);
    ``block_fits``: the fit errors of fig 5.5 also from the cycle-block
    replicates (about half a minute on the thesis's bed)."""
    nums = _Numbers(result.thesis_scene)
    _SWEEP_NUMBERS[result.sweep](result, nums, block_fits)
    return nums.items


# --------------------------------------------------------------------------- one bed
def _cells(res, nums, block_fits):
    r = res.ok
    if r.empty:
        return
    # one bed: each measure averaged over the seeds (seed_points: max(block, seed) error)
    cols = [("mound_d", "mound_err_d"), ("dy_w_d", "dy_w_err_d"), ("h_d", "h_d_err"),
            ("w_d", "w_d_err"), ("w_jd", "w_jd_err")]
    row = seed_points(r, ["gamma"], cols,
                      extra=("h_d_spread", "w_d_spread", "w_jd_spread")).iloc[0]
    n, seeds = int(row.n_cycles), row.seeds
    snote = _seeds_note(seeds)
    nums.add("fig 5.1", "mound: centre minus walls height", row.mound_d, row.mound_err_d,
             thesis="rounded mound, lowest at the walls (no number)", unit="d", n_cycles=n,
             seeds=seeds, verdict_=verdict(row.mound_d, row.mound_err_d, ">0"),
             note=snote.lstrip("; "))
    nums.add("fig 5.2", "Delta y_w (3.3)", row.dy_w_d, row.dy_w_err_d,
             thesis="< 0 (particles down the walls)", unit="d/cycle", n_cycles=n, seeds=seeds,
             verdict_=verdict(row.dy_w_d, row.dy_w_err_d, "<0"), note=snote.lstrip("; "))
    for q, unit in (("h", "d"), ("w", "d"), ("w_jd", "particles/cycle")):
        col = f"{q}_d" if q != "w_jd" else q
        nums.add("fig 5.2", f"{q} (mean of the two cells)", row[col], row[col + "_err"],
                 unit=unit, n_cycles=n, seeds=seeds, thesis="(no number for this bed)",
                 note=f"half spread between cells {row[col + '_spread']:.3g}" + snote)
    found = [int(bool(q.found_left)) + int(bool(q.found_right))
             for _, q in r.sort_values("seed").iterrows()]
    nums.add("fig 5.2", "convection cells found (left, right)", float(np.mean(found)),
             thesis="2", unit="cells", n_cycles=n, seeds=seeds,
             verdict_="agrees" if all(k == 2 for k in found) else "disagrees",
             note=("per seed " + ", ".join(map(str, found))) if len(found) > 1 else "")


def _heap(res, nums, block_fits):
    r = res.ok
    if r.empty:
        return
    # each Gamma_h's tilt over its seeds (seed_points: the mean, max(block, seed) error)
    pts = seed_points(r, ["gamma_h"], [("tilt_d", "tilt_err_d")])
    tilts = {float(p.gamma_h): p for _, p in pts.sort_values("gamma_h",
                                                               ascending=False).iterrows()}
    for gh, row in tilts.items():
        nums.add("fig 5.3", f"surface drop right - left, Gamma_h = {gh:g}", row.tilt_d,
                 row.tilt_err_d, unit="d", n_cycles=int(row.n_cycles), seeds=row.seeds,
                 thesis="heap on one side" if gh > 0 else "no preferred side",
                 verdict_=verdict(row.tilt_d, row.tilt_err_d, "~0", TILT_TOL) if gh == 0 else
                 ("agrees" if abs(row.tilt_d) > 3 * row.tilt_err_d else "not resolved"),
                 note=_seed_note(pts).lstrip("; "))
    if 0.0 in tilts and len(tilts) == 2:
        a, b = tilts[max(tilts)], tilts[0.0]
        ratio = abs(b.tilt_d) / abs(a.tilt_d) if a.tilt_d else math.nan
        nums.add("fig 5.3", "|tilt without| / |tilt with horizontal drive|", ratio,
                 thesis="asymmetry goes without the horizontal drive (<< 1)", unit="1",
                 seeds=_union([a.seeds, b.seeds]),
                 verdict_="agrees" if ratio < 0.5 and abs(a.tilt_d) > 3 * a.tilt_err_d
                 else "not resolved")


def fits(res, row, *, block_fits: bool = True) -> dict | None:
    """(5.1) and (5.2) through the vertical profile at the mean cell height of
    one run's stored long-term velocity: ``{"h", "profile", "cosh", "bessel"}``
    (:class:`dem.analysis.convection.ProfileFit`), None without a cell."""
    key = ("fits", row["point_key"] if "point_key" in row else id(row), block_fits)
    cache = res._cache
    if key in cache:
        return cache[key]
    field, blocks = res.part(row, "ltv"), res.part(row, "blocks")
    if field is None:
        return None
    cells = cv.convection_cells(field)
    out = None
    if cells.found.any():
        h = float(cells.h[cells.found].mean())
        out = {"h": h, "cells": cells,
               "profile": cv.vertical_profile(field, h, min_occupancy=0.9)}
        for model in ("cosh", "bessel"):
            # block replicates fitted only when asked: on the noisy profile of one block
            # of a tiny bed a fit can run to its evaluation limit (seconds each)
            out[model] = cv.fit_vertical_profile(field, h, model=model,
                                                 blocks=blocks if block_fits else None)
    cache[key] = out
    return out


def _profile_measures(res, row, block_fits) -> dict | None:
    """One run's numbers of figs 5.4-5.7 as a nested record of numbers with
    their errors (``k``, ``k_err``) for :func:`_seed_mean_record`: the fits
    (5.1)/(5.2), the cells, and figs 5.6-5.7 (:func:`entry_and_centreline`);
    None without a stored field."""
    field = res.part(row, "ltv")
    if field is None:
        return None
    d = float(row.d_mean)
    out: dict = {"n_cycles": int(field.n_cycles), "fits": None}
    f = fits(res, row, block_fits=block_fits)
    if f is not None:
        out["fits"] = {"h_d": f["h"] / d}
        for model in ("cosh", "bessel"):
            fit = f[model]
            be = fit.block_errors or {}
            m = {"rms_d": fit.rms / d, "block_errors": bool(fit.block_errors)}
            for k in ("v_c", "B", "x_c"):
                m[k] = getattr(fit, k) / d
                m[k + "_err"] = max(fit.errors[k], be.get(k, 0.0)) / d
            out["fits"][model] = m
    cells = cv.convection_cells(field)
    out["found"] = float(cells.found.sum())
    out["all_found"] = bool(cells.found.all())
    for q in ("h", "w"):
        out[q] = float(row[f"{q}_d"])
        out[q + "_err"] = float(row[f"{q}_d_err"])
        out[q + "_spread"] = float(row[f"{q}_d_spread"])
    out["flows"] = entry_and_centreline(res, row)
    return out


def _profile(res, nums, block_fits):
    r = res.ok
    if r.empty:
        return
    rows = [row for _, row in r.sort_values("seed").iterrows()]
    per = [(q, _profile_measures(res, q, block_fits)) for q in rows]
    per = [(q, m) for q, m in per if m is not None]
    item = "fig 5.4-5.5"
    if not per:
        nums.add(item, "(5.1)/(5.2) fits", math.nan, note="no stored field")
        return
    seeds = [int(q.seed) for q, _ in per]
    snote = _seeds_note(seeds)
    n = int(per[0][1]["n_cycles"])
    with_fits = [(q, m) for q, m in per if m["fits"] is not None]
    if not with_fits:
        nums.add(item, "(5.1)/(5.2) fits", math.nan, note="no convection cell found")
    else:
        fs = _seed_mean_record([m["fits"] for _, m in with_fits])
        fseeds = [int(q.seed) for q, _ in with_fits]
        for model in ("cosh", "bessel"):
            fit = fs[model]
            for k in ("v_c", "B", "x_c"):
                nums.add(item, f"fit ({'5.1' if model == 'cosh' else '5.2'}) {k}/d", fit[k],
                         fit[k + "_err"], thesis=f"{THESIS_FIT[model][k]:g}",
                         unit="d/cycle" if k != "x_c" else "1", n_cycles=n, seeds=fseeds,
                         note=f"rms {fit['rms_d']:.3g} d/cycle at h/d = {fs['h_d']:.2f}"
                              + ("" if fit["block_errors"] else "; Jacobian error only "
                                 "(fit_profile's covariance of the correlated B, x_c can come "
                                 "out far too small)") + _seeds_note(fseeds))
    found = [m["found"] for _, m in per]
    nums.add("fig 5.4", "convection cells found", float(np.mean(found)), thesis="2",
             unit="cells", n_cycles=int(rows[0].n_cycles), seeds=seeds,
             verdict_="agrees" if all(m["all_found"] for _, m in per) else "disagrees",
             note=("per seed " + ", ".join(f"{k:g}" for k in found)) if len(found) > 1 else "")
    cm = _seed_mean_record([{k: m[k] for k in ("h", "h_err", "h_spread", "w", "w_err",
                                                "w_spread")} for _, m in per])
    for q, unit in (("h", "d"), ("w", "d")):
        nums.add("fig 5.4", f"{q}/d (mean of the two cells)", cm[q], cm[q + "_err"],
                 unit=unit, n_cycles=int(rows[0].n_cycles), seeds=seeds,
                 note=f"half spread between cells {cm[q + '_spread']:.3g}" + snote)
    flows = [(q, m["flows"]) for q, m in per if m["flows"] is not None]
    if flows:
        _entry_and_centreline(rows[0], flows, nums, n)


def entry_and_centreline(res, row) -> dict | None:
    """Figs 5.6 and 5.7 of one run's stored long-term velocity: the
    horizontal velocity through each cell centre
    (:func:`dem.analysis.convection.entry_velocity`), w j_d(y) at each wall
    (:func:`~dem.analysis.convection.downward_flow_profile`) and the
    centreline velocity up to the mean cell height
    (:func:`~dem.analysis.convection.centreline_velocity`), errors over the
    stored cycle blocks; None without a field or a cell."""
    key = ("entry", row["point_key"] if "point_key" in row else id(row))
    cache = res._cache
    if key in cache:
        return cache[key]
    field, blocks = res.part(row, "ltv"), res.part(row, "blocks")
    out: dict | None = None
    if field is not None:
        cells = cv.convection_cells(field)
        if cells.found.any():
            out = {"entry": {}, "flow": {}}
            for side in ("right", "left"):
                c = cells.loc[side]
                if c.found:
                    out["entry"][side] = cv.entry_velocity(field, float(c.x_centre), float(c.h),
                                                           side=side, blocks=blocks)
                    out["flow"][side] = cv.downward_flow_profile(field, float(c.w), float(c.h),
                                                                 side=side)
            out["centreline"] = cv.centreline_velocity(field, float(cells.h[cells.found].mean()),
                                                       blocks=blocks)
    cache[key] = out
    return out


def _entry_and_centreline(row, flows, nums, n):
    """Figs 5.6 and 5.7 from each seed's :func:`entry_and_centreline` (``flows``:
    ``(row, record)`` pairs): numbers with errors averaged over the seeds
    (:func:`_seed_mean_record`), counts of contrary rows summed, and the
    centreline's chi^2 summed over the seeds with its degrees of freedom
    (independent runs)."""
    seeds = [int(q.seed) for q, _ in flows]
    snote = _seeds_note(seeds)
    recs = [e for _, e in flows]
    d, h0 = float(row.d_mean), float(row.h0_d)
    sides = [s for s in ("right", "left") if all(s in e["entry"] for e in recs)]
    for side in sides:
        evs = [e["entry"][side] for e in recs]
        ev = _seed_mean_record([{k: v for k, v in x.items() if not isinstance(v, str)}
                                for x in evs])
        below = int(sum(x["contrary_below"] for x in evs))
        above = int(sum(x["contrary_above"] for x in evs))
        nums.add("fig 5.6", f"depths below h where u enters the upward flow, {side} cell",
                 ev["fraction_below"], ev["fraction_below_err"], unit="1", n_cycles=n,
                 seeds=seeds, thesis="1 (at all depths below the cell centre)",
                 verdict_="agrees" if below == 0 else "disagrees",
                 note=f"{ev['n_below']:.0f} rows; {ev['significant_below']:.2f} of them beyond 2 "
                      f"errors, {below} contrary beyond 2 errors; error: "
                      f"{evs[0]['error_source']} (ratio {ev['error_factor']:.2f})" + snote)
        nums.add("fig 5.6", f"depths above h where u returns toward the wall, {side} cell",
                 ev["fraction_above"], ev["fraction_above_err"], unit="1", n_cycles=n,
                 seeds=seeds, thesis="a small region from the free surface to the cell centre",
                 verdict_="agrees" if above == 0 and all(x["n_above"] for x in evs) else
                 "disagrees",
                 note=f"{ev['n_above']:.0f} rows; {above} contrary beyond 2 errors" + snote)
    cs = [e["centreline"] for e in recs]
    c = _seed_mean_record([{k: v for k, v in x.items() if not isinstance(v, str)} for x in cs])
    nums.add("fig 5.7", "centreline v: slope of the line against y/h0", c["slope"] * h0,
             c["slope_err"] * h0, unit="d/cycle", n_cycles=n, seeds=seeds,
             thesis="> 0 (upward flow grows with y)", verdict_=verdict(c["slope"], c["slope_err"],
                                                                        ">0"),
             note=f"{c['n']:.0f} rows from the base to y/h0 = {c['height'] / d / h0:.2f} (the mean "
                  f"cell centre); intercept {c['intercept'] / d:.3g} +- "
                  f"{c['intercept_err'] / d:.2g} d/cycle" + snote)
    chi2 = float(sum(x["chi2"] for x in cs))
    dof = int(sum(x["dof"] for x in cs))
    p = float(cs[0]["p_value"]) if len(cs) == 1 else float(_chi2.sf(chi2, dof))
    nums.add("fig 5.7", "centreline v: chi^2 / dof of the line (block errors)",
             chi2 / dof, math.sqrt(2.0 / dof), unit="1", n_cycles=n, seeds=seeds,
             thesis="linear (eq. 5.4)", verdict_="agrees" if p > 0.05 else "disagrees",
             note=f"chi^2 = {chi2:.1f} on {dof} dof, p = {p:.2f}"
                  + (" (summed over the seeds; per seed chi^2/dof "
                     + ", ".join(f"{x['chi2'] / x['dof']:.2f}" for x in cs) + ")"
                     if len(cs) > 1 else "")
                  + f"; R^2 = {c['r2']:.3f}; rms residual {c['rms'] / d:.2g} d/cycle; "
                    f"uncertainty: sqrt(2/dof); neighbouring rows are correlated")
    nums.add("fig 5.7", "centreline v: curvature (slope change across 0..h / mean slope)",
             c["curvature"], c["curvature_err"], unit="1", n_cycles=n, seeds=seeds,
             thesis="0 (linear, eq. 5.4)",
             verdict_=verdict(c["curvature"], c["curvature_err"], "~0", zero_sigma=2.0),
             note="quadratic term of each cycle block's fit for the error" + snote)
    for side in [s for s in ("right", "left") if all(s in e["flow"] for e in recs)]:
        fv = _seed_mean_record([e["flow"][side] for e in recs])
        nums.add("fig 5.7", f"w j_d(y) = D(y, w), {side} wall: curvature", fv["curvature"],
                 fv["curvature_err"], unit="1", n_cycles=n, seeds=seeds,
                 thesis="0 (w j_d = j_e y, eq. 5.4)",
                 note=f"R^2 of the line {fv['r2']:.4f}; intercept / (slope h) = "
                      f"{fv['zero_intercept']:.3f}; {fv['n']:.0f} grid lines; no block error (the "
                      f"store keeps the line crossings for the whole run only): the error is "
                      f"the residual scatter's, on correlated (cumulative) rows, so too small"
                      + snote)


# --------------------------------------------------------------------------- onset
def onset_gamma(g: pd.DataFrame):
    """The onset of side-wall convection from seed means of Delta y_w against
    Gamma (columns gamma, dy_w_d, dy_w_err_d): between the last Gamma without
    Delta y_w < 0 (beyond 2 errors and :data:`DYW_TOL`) and the first of the
    convecting run above it; ``(lo, hi)`` or None when there is no such pair."""
    g = g.sort_values("gamma")
    neg = (g.dy_w_d < -2 * g.dy_w_err_d) & (g.dy_w_d < -DYW_TOL)
    tail = np.flip(np.cumprod(np.flip(neg.to_numpy())).astype(bool))
    if tail.any() and not tail.all():
        k = int(np.argmax(tail))
        return float(g.gamma.iloc[k - 1]), float(g.gamma.iloc[k])
    return None


def _onset(res, nums, block_fits):
    r = res.ok
    if r.empty:
        return
    s = seed_mean(r, "dy_w_d", "dy_w_err_d", ["lateral", "gamma"])
    preset = r.preset.iloc[0]
    for lat, g in s.groupby("lateral"):
        for _, p in g.iterrows():
            exp = "~0" if (lat == "periodic" or p.gamma <= 1.0) else "<0"
            nums.add("onset (ch. 3.2)", f"Delta y_w, {lat}, Gamma = {p.gamma:g}, {preset}",
                     p.dy_w_d, p.dy_w_err_d, unit="d/cycle", seeds=p.seeds,
                     n_cycles=p.n_cycles,
                     thesis="< 0 for Gamma > 1" if exp == "<0" else "0",
                     verdict_=verdict(p.dy_w_d, p.dy_w_err_d, exp, DYW_TOL))
        if lat == "walls":
            g = g.sort_values("gamma")
            lohi = onset_gamma(g)
            if lohi is not None:
                lo, hi = lohi
                nums.add("onset (ch. 3.2)", f"onset Gamma of side-wall convection (walls), "
                         f"{preset}", 0.5 * (lo + hi), 0.5 * (hi - lo),
                         thesis="1 (convection for Gamma > 1)", unit="1",
                         seeds=sorted({x for ss in g.seeds for x in ss}),
                         n_cycles=int(g.n_cycles.iloc[0]),
                         verdict_=verdict(0.5 * (lo + hi) - 1.0, 0.5 * (hi - lo), "~0"),
                         note=f"last Gamma without Delta y_w < 0: {lo:g}, first of the "
                              f"convecting run above it: {hi:g}")


# --------------------------------------------------------------------------- trends
def seed_points(rows: pd.DataFrame, by: list, measures, *, extra=()) -> pd.DataFrame:
    """One row per sweep point (the values of ``by``, a list of columns): each
    measure of ``measures`` (e.g. ``w_d``, figs 5.8-5.13; or a pair
    ``(column, error column)``) averaged over the seeds where it and its error
    (``<measure>_err``) are finite, with the error
    max(block error of the mean, seed std/sqrt(n))
    (:func:`dem.analysis.trends.seed_mean`); ``extra`` columns averaged over
    the point's runs; ``seeds`` (all the point's seeds), ``n_seeds`` and
    ``n_cycles``. A single seed gives its run's values and errors back, so the
    trends of :func:`numbers` are slopes through the seed means, weighted by
    these errors."""
    if not isinstance(rows, pd.DataFrame):
        raise TypeError(f"rows must be a DataFrame, got {type(rows).__name__}")
    if isinstance(by, str) or not by:
        raise ValueError(f"by must be a non-empty list of columns, got {by!r}")
    by = list(by)
    missing = sorted(({"seed", "n_cycles"} | set(by) | set(extra)) - set(rows.columns))
    if missing:
        raise ValueError(f"rows must have the columns seed, n_cycles, {by} and {list(extra)}; "
                         f"missing {missing}")
    groups = rows.groupby(by, sort=True)
    out = groups.agg(n_cycles=("n_cycles", "first")).reset_index()
    out["seeds"] = [sorted(int(v) for v in g.seed) for _, g in groups]
    out["n_seeds"] = [len(v) for v in out.seeds]
    for c in extra:
        out[c] = groups[c].mean().to_numpy()
    for m in measures:
        m, e = (m, m + "_err") if isinstance(m, str) else m
        if m not in rows or e not in rows:
            continue
        ok = rows[np.isfinite(rows[m].astype(float)) & np.isfinite(rows[e].astype(float))]
        if ok.empty:
            out[m], out[e] = math.nan, math.nan
            continue
        sm = seed_mean(ok, m, e, list(by))[list(by) + [m, e]]
        out = out.merge(sm, on=list(by), how="left")
    return out


def _all_seeds(r) -> list:
    return sorted({int(v) for v in r.seed})


def _union(seed_lists) -> list:
    return sorted({int(x) for ss in seed_lists for x in ss})


def _seed_note(pts) -> str:
    """'; n seeds a point' when some point has more than one seed (else '')."""
    n = pts.n_seeds
    if n.max() <= 1:
        return ""
    return (f"; {n.min()} seeds a point" if n.min() == n.max()
            else f"; {n.min()}-{n.max()} seeds a point")


def _trend(nums, r, x, col, fig_, quantity, *, thesis, unit, expect):
    pts = seed_points(r, [x], [col])
    s, e = slope(pts[x], pts[col], pts[col + "_err"])
    note = _seed_note(pts)
    nums.add(fig_, quantity, s, e, thesis=thesis, unit=unit, n_cycles=int(r.n_cycles.iloc[0]),
             seeds=_all_seeds(r), verdict_=verdict(s, e, expect),
             note=f"{len(pts)} beds{note}" if note else "")


def width_parts(r: pd.DataFrame) -> tuple[list, list]:
    """The beds of fig 5.8 split at h0/W = 0.2 (shallow, deep), in h0 then W order."""
    lo: list = []
    hi: list = []
    for _, g in r.groupby("h0_d"):
        for _, p in g.sort_values("width_d").iterrows():
            (lo if p.h0_d / p.width_d < 0.2 else hi).append(p)
    return lo, hi


def _width(res, nums, block_fits):
    """Fig 5.8: the slope dw/dW of the seed means below and above h0/W = 0.2.
    Below, "w about constant" agrees when the slope is within 2 errors of 0
    and also more than 2 errors (combined) below the deep beds' slope, so that
    the errors rule out w proportional to W; within 2 errors of both, it is
    not resolved. Below 0.2 also: the weighted mean w, the slope over the beds
    with a resolved flow (w j_d > 2 errors; a bed without one has no boundary
    layer, its "cell" fills the half width) and the slope depth by depth."""
    r = res.ok
    pts = seed_points(r, ["h0_d", "width_d"], ["w_d", "w_jd"])
    lo, hi = width_parts(pts)
    fits = {}
    for part, sel in (("h0/W < 0.2", lo), ("h0/W > 0.2", hi)):
        df = pd.DataFrame(sel)
        fits[part] = slope(df.width_d, df.w_d, df.w_d_err) if len(sel) >= 2 else (math.nan,
                                                                                   math.nan)
    sd, ed = fits["h0/W > 0.2"]

    def flat(s, e):
        """~0 within 2 errors, and apart from the deep beds' slope by 2 errors."""
        v = verdict(s, e, "~0", zero_sigma=2.0)
        apart = bool(np.isfinite(sd) and np.isfinite(ed) and sd - s > 2 * math.hypot(e, ed))
        return "not resolved" if v == "agrees" and not apart else v

    for part, sel, expect, thesis in (("h0/W < 0.2", lo, "~0", "w about constant"),
                                      ("h0/W > 0.2", hi, ">0", "w proportional to W")):
        if len(sel) < 2:
            nums.add("fig 5.8", f"slope dw/dW, {part}", math.nan, thesis=thesis,
                     note=f"{len(sel)} beds in this mode: not measured")
            continue
        df = pd.DataFrame(sel)
        s, e = fits[part]
        v = flat(s, e) if expect == "~0" else verdict(s, e, expect)
        note = f"{len(sel)} beds" + _seed_note(df)
        if expect == "~0":
            beds = ", ".join(f"{p.width_d:g}/{p.h0_d:g}" for p in sel)
            note += (f" (W/d / h0/d: {beds}); constant means within 2 errors of 0 and more "
                     f"than 2 errors below the slope above h0/W = 0.2"
                     + ("" if np.isfinite(sd) else " (not measured)"))
        nums.add("fig 5.8", f"slope dw/dW, {part}", s, e, thesis=thesis, unit="1",
                 n_cycles=int(df.n_cycles.iloc[0]), seeds=_union(df.seeds), verdict_=v,
                 note=note)
        if expect == "~0":
            w_ = 1.0 / df.w_d_err.to_numpy(float) ** 2
            wm = float(np.sum(w_ * df.w_d.to_numpy(float)) / w_.sum())
            chi = float(np.sum(w_ * (df.w_d.to_numpy(float) - wm) ** 2)) / max(len(df) - 1, 1)
            wm_err = float(math.sqrt(max(chi, 1.0) / w_.sum()))
            nums.add("fig 5.8", f"mean w, {part}", wm, wm_err, unit="d",
                     thesis="about constant, of the order of ten diameters (ch. 9)",
                     n_cycles=int(df.n_cycles.iloc[0]), seeds=_union(df.seeds),
                     note=f"{len(sel)} beds, weighted mean (error scaled by the scatter)"
                          + _seed_note(df))
            # a bed without a resolved flow has no boundary layer: its "cell" fills the half width
            flow = df[df.w_jd > 2 * df.w_jd_err] if "w_jd_err" in df else df.iloc[:0]
            if len(flow) >= 2 and flow.width_d.nunique() >= 2:
                sf, ef = slope(flow.width_d, flow.w_d, flow.w_d_err)
                weak = df[~df.index.isin(flow.index)]
                nums.add("fig 5.8", f"slope dw/dW, {part}, convecting beds (w j_d > 2 errors)",
                         sf, ef, unit="1", thesis=thesis, n_cycles=int(flow.n_cycles.iloc[0]),
                         seeds=_union(flow.seeds),
                         verdict_=flat(sf, ef),
                         note=f"{len(flow)} beds (W/d / h0/d: "
                              + ", ".join(f"{q.width_d:g}/{q.h0_d:g}" for q in flow.itertuples())
                              + "); left out, w j_d within 2 errors of 0: "
                              + (", ".join(f"{q.width_d:g}/{q.h0_d:g} (w j_d {q.w_jd:.2g} +- "
                                           f"{q.w_jd_err:.2g}, w/d {q.w_d:.3g})"
                                           for q in weak.itertuples()) or "none")
                              + _seed_note(flow))
            for h0, g in df.groupby("h0_d"):         # the flat part depth by depth
                if len(g) < 2:
                    continue
                sg, eg = slope(g.width_d, g.w_d, g.w_d_err)
                half = ", ".join(f"{w:.3g} ({2 * w / W:.2f} of W/2)"
                                 for w, W in zip(g.w_d, g.width_d, strict=True))
                nums.add("fig 5.8", f"slope dw/dW, {part}, h0/d = {h0:g}", sg, eg, unit="1",
                         thesis=thesis, n_cycles=int(g.n_cycles.iloc[0]),
                         seeds=_union(g.seeds),
                         verdict_=flat(sg, eg),
                         note=f"W/d {', '.join(f'{v:g}' for v in g.width_d)}; w/d {half}"
                              + _seed_note(g))
    per: list = []
    for h0, g in (r.groupby("h0_d") if {"h_d", "h_d_err"} <= set(r) else ()):
        if g.width_d.nunique() >= 2:
            _flat(nums, g, "width_d", "h_d", f"W (h0/d = {h0:g})",
                  unit="1", thesis="h independent of W")
            p = seed_points(g, ["width_d"], ["h_d"])
            s, e = slope(p.width_d, p.h_d, p.h_d_err)
            if np.isfinite(s) and np.isfinite(e) and e > 0:
                per.append((s, e))
    if len(per) >= 2:
        w_ = np.array([1 / e ** 2 for _, e in per])
        sm = float(np.sum(w_ * np.array([s for s, _ in per])) / w_.sum())
        em = float(1 / math.sqrt(w_.sum()))
        nums.add("ch. 5.2 trends", "slope dh/dW, weighted mean over the depths", sm, em,
                 unit="1", thesis="h independent of W", n_cycles=int(r.n_cycles.iloc[0]),
                 seeds=_all_seeds(r), verdict_=verdict(sm, em, "~0", zero_sigma=2.0),
                 note=f"{len(per)} depths (h0/d {', '.join(f'{v:g}' for v in sorted(r.h0_d.unique()))})")


def _depth(res, nums, block_fits):
    r = res.ok
    if len(r):
        _trend(nums, r.sort_values("h0_d"), "h0_d", "h_d", "fig 5.9", "slope dh/dh0",
               thesis="h linear in h0 (slope > 0)", unit="1", expect=">0")


def _drive(res, nums, block_fits):
    r = res.ok.copy()
    if not len(r):
        return
    r["aw"] = [aw_number(p) for _, p in r.iterrows()]
    pts = seed_points(r, ["gamma", "frequency"], ["h_d", "w_jd"], extra=["aw"]).sort_values("aw")
    for col, fig_, exp, thesis in (("h_d", "fig 5.10", "<0", "h decreases"),
                                   ("w_jd", "fig 5.11", ">0", "w j_d increases")):
        s, e = slope(pts.aw, pts[col], pts[col + "_err"])
        note = _seed_note(pts)
        span, mean = float(pts.aw.max() - pts.aw.min()), float(pts[col].mean())
        nums.add(fig_, f"slope d({col})/d(a w / sqrt(g d))", s, e, thesis=thesis,
                 unit="d" if col == "h_d" else "particles/cycle", seeds=_all_seeds(r),
                 n_cycles=int(r.n_cycles.iloc[0]), verdict_=verdict(s, e, exp),
                 note=(f"{len(pts)} beds, a w / sqrt(g d) {pts.aw.min():.3g}-{pts.aw.max():.3g}; "
                       f"change across the range {s * span / mean:+.2f} +- "
                       f"{e * span / abs(mean):.2f} of the mean {mean:.3g}{note}") if note else "")
    r20 = r[np.isclose(r.frequency, r.frequency.mode().iloc[0])]
    g16 = r[np.isclose(r.gamma, r.gamma.mode().iloc[0])]
    _flat(nums, r20, "gamma", "w_d", "Gamma", thesis="w independent of Gamma")
    _flat(nums, g16, "frequency", "w_d", "f", unit="d/Hz", thesis="w independent of f")


def _flat(nums, r, x, col, label, *, thesis, unit=None, expect="~0", item="ch. 5.2 trends"):
    """One trend of ch. 5.2: the weighted slope of the seed means of ``col``
    against ``x`` over the rows ``r`` with its error, flat within 2 errors
    (``expect="~0"``) or of the expected sign."""
    if col not in r or col + "_err" not in r or len(r) < 2 or r[x].nunique() < 2:
        return
    pts = seed_points(r, [x], [col])
    s, e = slope(pts[x], pts[col], pts[col + "_err"])
    q = col.split("_")[0]
    span = float(pts[x].max() - pts[x].min())
    mean = float(pts[col].mean())
    nums.add(item, f"slope d{q}/d{label}", s, e, unit=unit or f"d/{label}",
             thesis=thesis, n_cycles=int(r.n_cycles.iloc[0]), seeds=_all_seeds(r),
             verdict_=verdict(s, e, expect, zero_sigma=2.0),
             note=f"{len(pts)} beds, {label} {pts[x].min():g}-{pts[x].max():g}; change across the "
                  f"range {s * span / mean:+.2f} +- {e * span / abs(mean):.2f} of the mean "
                  f"{q} = {mean:.3g} d" + ("; flat means within 2 errors" if expect == "~0" else "")
                  + _seed_note(pts))


def _wall_friction(res, nums, block_fits):
    r = res.ok
    if not len(r):
        return
    r = r.sort_values("mu_pw")
    _trend(nums, r, "mu_pw", "w_jd", "fig 5.12", "slope d(w j_d)/d(mu_pw)",
           thesis="w j_d increases with mu_pw", unit="particles/cycle", expect=">0")
    pts = seed_points(r, ["mu_pw"], ["w_jd"])
    low, top = pts.iloc[0], pts.iloc[-1]
    if low.mu_pw <= 0.15 and top.mu_pw >= 0.5 and top.w_jd > 0:
        nums.add("fig 5.12", f"w j_d at mu_pw = {low.mu_pw:g}", low.w_jd, low.w_jd_err,
                 thesis="approaches 0 near mu_pw = 0.1", unit="particles/cycle",
                 n_cycles=int(low.n_cycles), seeds=low.seeds,
                 verdict_=verdict(low.w_jd, low.w_jd_err, "~0"))
        ratio = low.w_jd / top.w_jd
        err = abs(ratio) * math.hypot(low.w_jd_err / low.w_jd if low.w_jd else 0.0,
                                      top.w_jd_err / top.w_jd)
        nums.add("fig 5.12", f"w j_d(mu_pw = {low.mu_pw:g}) / w j_d(mu_pw = {top.mu_pw:g})",
                 ratio, err, thesis="<< 1 (flow near 0 at mu_pw = 0.1)", unit="1",
                 n_cycles=int(low.n_cycles), seeds=sorted(set(low.seeds) | set(top.seeds)),
                 verdict_=verdict(0.5 - ratio, err, ">0"),
                 note="agrees when the ratio is below 1/2 by two errors")
    _flat(nums, r, "mu_pw", "w_d", "mu_pw", unit="d", thesis="w independent of mu_pw")
    _flat(nums, r, "mu_pw", "h_d", "mu_pw", unit="d", thesis="h independent of mu_pw")


def hinge_slopes(x, y, err, x0: float) -> tuple[float, float, float, float]:
    """The weighted fit y = a + b (x - x0) + c max(x - x0, 0): the slope below
    ``x0`` (b), the change of slope above it (c) and their errors (the
    covariance scaled by the reduced chi^2 when above 1, as :func:`slope`);
    fig 5.13's "decreases rapidly when e > 0.7" is c < 0. Needs points on both
    sides of x0 and at least four points, else NaNs."""
    x, y, e = (np.asarray(v, float) for v in (x, y, err))
    if x.ndim != 1 or x.shape != y.shape or x.shape != e.shape:
        raise ValueError(f"x, y and err must be 1-D of one length, got shapes {x.shape}, "
                         f"{y.shape} and {e.shape}")
    x0 = float(x0)
    if not math.isfinite(x0):
        raise ValueError(f"x0 must be finite, got {x0!r}")
    ok = np.isfinite(x) & np.isfinite(y) & np.isfinite(e) & (e > 0)
    x, y, e = x[ok], y[ok], e[ok]
    if x.size < 4 or not (np.sum(x < x0) >= 1 and np.sum(x > x0) >= 1):
        return math.nan, math.nan, math.nan, math.nan
    X = np.column_stack([np.ones_like(x), x - x0, np.maximum(x - x0, 0.0)])
    w = 1.0 / e ** 2
    A = X.T @ (w[:, None] * X)
    beta = np.linalg.solve(A, X.T @ (w * y))
    cov = np.linalg.inv(A)
    dof = x.size - 3
    if dof > 0:
        cov = cov * max(float(np.sum(w * (y - X @ beta) ** 2) / dof), 1.0)
    return (float(beta[1]), float(math.sqrt(cov[1, 1])), float(beta[2]),
            float(math.sqrt(cov[2, 2])))


def _restitution(res, nums, block_fits):
    r = res.ok
    if not len(r):
        return
    r = r.sort_values("e")
    _trend(nums, r, "e", "w_jd", "fig 5.13", "slope d(w j_d)/de",
           thesis="w j_d falls with e", unit="particles/cycle", expect="<0")
    pts = seed_points(r, ["e"], ["w_jd"])
    for part, sel in (("e <= 0.7", pts.e <= 0.7 + 1e-9), ("e >= 0.7", pts.e >= 0.7 - 1e-9)):
        g = pts[sel]
        s2, e2 = slope(g.e, g.w_jd, g.w_jd_err) if len(g) >= 2 else (math.nan, math.nan)
        nums.add("fig 5.13", f"slope d(w j_d)/de, {part}", s2, e2,
                 thesis="falls sharply above e = 0.7" if ">" in part else "falls slowly",
                 unit="particles/cycle", verdict_=verdict(s2, e2, "<0"), seeds=_all_seeds(r),
                 note=f"{len(g)} beds" + (_seed_note(g) if len(g) else ""))
    _, _, c, ce = hinge_slopes(pts.e, pts.w_jd, pts.w_jd_err, 0.7)
    nums.add("fig 5.13", "change of slope d(w j_d)/de at e = 0.7 (above minus below)", c, ce,
             thesis="< 0 (decreases rapidly when e > 0.7)", unit="particles/cycle",
             n_cycles=int(r.n_cycles.iloc[0]), seeds=_all_seeds(r), verdict_=verdict(c, ce, "<0"),
             note=f"one weighted fit of a line with a kink at e = 0.7 through {len(pts)} beds"
                  + _seed_note(pts))
    _flat(nums, r, "e", "w_d", "e", unit="d", expect="<0", thesis="w falls with e")
    _flat(nums, r, "e", "h_d", "e", unit="d", thesis="h independent of e")


def _periodic(res, nums, block_fits):
    r = res.ok
    if r.empty:
        return
    pts = seed_points(r, ["lateral"], ["w_jd", ("dy_w_d", "dy_w_err_d")]).set_index("lateral")
    for lat in r.lateral.unique():                     # the plan's order (walls, periodic)
        p = pts.loc[lat]
        seeds, n = p.seeds, int(p.n_cycles)
        note = f"{len(seeds)} seeds" if len(seeds) > 1 else ""
        nums.add("ch. 5.2 periodic", f"w j_d, {lat}", p.w_jd, p.w_jd_err,
                 thesis="0 with periodic sides" if lat == "periodic" else "> 0",
                 unit="particles/cycle", n_cycles=n, seeds=seeds, note=note,
                 verdict_=verdict(p.w_jd, p.w_jd_err, "~0" if lat == "periodic" else ">0"))
        nums.add("ch. 5.2 periodic", f"Delta y_w, {lat}", p.dy_w_d, p.dy_w_err_d,
                 thesis="0" if lat == "periodic" else "< 0", unit="d/cycle",
                 n_cycles=n, seeds=seeds, note=note,
                 verdict_=verdict(p.dy_w_d, p.dy_w_err_d, "~0" if lat == "periodic" else "<0",
                                  DYW_TOL))


# --------------------------------------------------------------------------- forces
def collisions(res, row) -> dict | None:
    """The wall collision rate in flight of one force run (fig 5.16,
    :func:`dem.analysis.convection.wall_collisions_in_flight`), or None."""
    t = res.part(row, "forces")
    if t is None or not ("com_height" in t and any(c in t for c in cv.COUNT_COLUMNS)
                         and t.in_flight.any()):
        return None
    return cv.wall_collisions_in_flight(t, int(row.samples_per_cycle), float(row.frequency))


def _seed_mean_record(records: list) -> dict:
    """The mean over seeds of per-seed measurement records (dicts, possibly
    nested, of the same layout: :func:`collisions`, :func:`landing`): every
    number ``k`` with an error ``k_err`` is averaged with the error
    max(block error of the mean, seed std/sqrt(n)), as
    :func:`dem.analysis.trends.seed_mean` does for table columns; a number
    without an error is averaged (kept as it is where every seed agrees);
    a nested dict is averaged key by key over the keys every seed has (e.g.
    the stored phases after each seed's own first floor contact); anything
    else is the first seed's. One record is returned as it is."""
    if not isinstance(records, (list, tuple)) or not records:
        raise ValueError(f"records must be a non-empty list of dicts, got {records!r}")
    if not all(isinstance(r, dict) for r in records):
        raise TypeError("records must be dicts")
    if len(records) == 1:
        return records[0]
    n = len(records)
    out: dict = {}
    keys = [k for k in records[0] if all(k in r for r in records[1:])]
    for k in keys:
        vals = [r[k] for r in records]
        if isinstance(vals[0], dict):
            out[k] = _seed_mean_record(vals)
        elif isinstance(k, str) and k.endswith("_err") and k[:-4] in records[0]:
            continue                                  # with its number, below
        elif all(isinstance(v, (int, float, np.number)) and not isinstance(v, bool)
                 for v in vals):
            x = np.asarray(vals, dtype=float)
            ek = f"{k}_err" if isinstance(k, str) else None
            if ek is not None and all(ek in r for r in records):      # a number and its error
                e = np.asarray([r[ek] for r in records], dtype=float)
                out[k] = float(np.mean(x))
                out[ek] = max(float(np.sqrt(np.sum(e ** 2)) / n),
                              float(np.std(x, ddof=1) / math.sqrt(n)))
            else:                                     # kept where every seed agrees
                out[k] = vals[0] if all(v == vals[0] for v in vals) else float(np.mean(x))
        else:
            out[k] = vals[0]
    return out


def _forces(res, nums, block_fits):
    r = res.ok
    if r.empty:
        return
    rows = [row for _, row in r.sort_values("seed").iterrows()]
    row = rows[0]                           # the lowest seed: bins and sampling of the plan
    t = res.part(row, "forces")
    n = int(row.impulse_n_cycles)
    # the impulses per cycle: each run's columns, averaged over the seeds (seed_points)
    imp_cols = [(f"impulse_walls_{p}", f"impulse_walls_{p}_err") for p in
                ("flight", "ground", "cycle")] + [("impulse_total_cycle",
                                                    "impulse_total_cycle_err")]
    pt = seed_points(r.assign(n_cycles=r.impulse_n_cycles), ["gamma"], imp_cols).iloc[0]
    seeds, note = pt.seeds, (f"{len(pt.seeds)} seeds" if len(pt.seeds) > 1 else "")
    for part, thesis, exp in (("flight", "net downward (< 0) while in flight", "<0"),
                              ("ground", "", ""), ("cycle", "net downward over a cycle", "<0")):
        v, e = pt[f"impulse_walls_{part}"], pt[f"impulse_walls_{part}_err"]
        nums.add("figs 5.14-5.15", f"wall shear impulse per cycle, {part}", v, e, thesis=thesis,
                 unit="m_tot g T", n_cycles=n, seeds=seeds, note=note,
                 verdict_=verdict(v, e, exp) if exp else "")
    fl_, cy = pt.impulse_walls_flight, pt.impulse_walls_cycle
    share = fl_ / cy if cy else math.nan
    share_err = abs(share) * math.hypot(pt.impulse_walls_flight_err / fl_ if fl_ else 0.0,
                                        pt.impulse_walls_cycle_err / cy if cy else 0.0)
    nums.add("figs 5.14-5.15", "share of the net wall impulse delivered in flight", share,
             share_err, thesis="most of it (> 0.5)", unit="1", n_cycles=n, seeds=seeds,
             verdict_=verdict(share - 0.5, share_err, ">0"),
             note="flight + ground = cycle; the rest comes at and after the impact"
                  + (f"; {note}" if note else ""))
    nums.add("figs 5.14-5.15", "momentum balance: floor + walls impulse per cycle",
             pt.impulse_total_cycle, pt.impulse_total_cycle_err, thesis="1 (steady state)",
             unit="m_tot g T", n_cycles=n, seeds=seeds,
             verdict_=verdict(pt.impulse_total_cycle - 1.0, pt.impulse_total_cycle_err, "~0"),
             note="a check of the probe signs and of the phase sampling"
                  + (f"; {note}" if note else ""))
    # the phase-resolved numbers (figs 5.14-5.17): each seed's, then their mean over seeds
    spc = int(row.samples_per_cycle)
    for key, name, thesis in (
            ("impulse_takeoff_phase", "take-off phase / 2 pi",
             f"~{THESIS_FLIGHT['takeoff']:g} (bed rests 0-0.20)"),
            ("impulse_landing_phase", "landing phase / 2 pi", f"{THESIS_FLIGHT['landing']:g}")):
        ph = np.asarray([float(q[key]) for q in rows]) / TWO_PI
        m, e = _phase_mean(ph, 1.0 / (spc // 2))
        nums.add("figs 5.14-5.15", name, m, e, thesis=thesis, unit="1", n_cycles=n,
                 seeds=[int(q.seed) for q in rows],
                 note="bin width as uncertainty" + _per_seed(ph, rows))
    per = [(q, collisions(res, q)) for q in rows]
    per = [(q, c) for q, c in per if c is not None]
    if per:
        coll = _seed_mean_record([c for _, c in per])
        cseeds = [int(q.seed) for q, _ in per]
        snote = _seeds_note(cseeds)
        for part in ("rising", "falling"):
            nums.add("fig 5.16", f"side-wall collision rate in flight, {part}", coll[part],
                     coll[part + "_err"], unit="1/s", n_cycles=n, seeds=cseeds,
                     note=f"{coll['n_' + part]:g} phase bins; apex at phase/2pi = "
                          f"{coll['apex_phase'] / TWO_PI:.2f} (max com height above the base)"
                          + snote)
        nums.add("fig 5.16", "collision rate falling / rising", coll["ratio"], coll["ratio_err"],
                 thesis="< 1 (fewer collisions as the bed falls back)", unit="1", n_cycles=n,
                 seeds=cseeds, verdict_=verdict(1.0 - coll["ratio"], coll["ratio_err"], ">0"),
                 note=snote.lstrip("; "))
        apex = np.asarray([c["apex_phase"] for _, c in per]) / TWO_PI
        m, e = _phase_mean(apex, 1.0 / len(t))
        nums.add("fig 5.16", "apex (bed starts falling back) phase / 2 pi", m, e,
                 thesis=f"{THESIS_FLIGHT['falls']:g}", unit="1", n_cycles=n, seeds=cseeds,
                 note="bin width as uncertainty" + _per_seed(apex, [q for q, _ in per]))
        _landing(res, [q for q, _ in per], nums, n)
    else:
        nums.add("fig 5.16", "wall collisions by phase", math.nan, verdict_="not measured",
                 thesis="fewer collisions while the bed falls than while it rises",
                 note="the forces run has no collision counts or no flight")


def _phase_mean(ph, bin_width: float) -> tuple[float, float]:
    """Mean over seeds of a phase read off binned data, with the error the
    larger of the bin width and the seed std/sqrt(n)."""
    n = len(ph)
    spread = float(np.std(ph, ddof=1) / math.sqrt(n)) if n > 1 else 0.0
    return float(np.mean(ph)), max(bin_width, spread)


def _per_seed(values, rows) -> str:
    if len(rows) < 2:
        return ""
    return "; mean over seeds " + ", ".join(f"{int(q.seed)}: {v:.3f}"
                                            for q, v in zip(rows, values, strict=True))


def _seeds_note(seeds) -> str:
    if len(seeds) < 2:
        return ""
    return (f"; mean over seeds {', '.join(map(str, seeds))}, error max(block error of the "
            f"mean, seed std/sqrt(n))")


#: fig 5.17's phases / 2 pi: the walls land at 0.72, a consolidation wave at 0.74, 0.76
THESIS_LANDING = {"walls": 0.72, "wave": (0.74, 0.76)}
#: how closely fig 5.17 fixes a phase: half the spacing of its panels (0.72, 0.74, 0.76)
THESIS_LANDING_READ = 0.01
#: a row of the bed still falls when it moves down faster than this share of a omega
#: relative to its column's bottom (fig 5.17's settled layer)
SETTLED_THRESHOLD = 0.2


def landing(res, row) -> dict | None:
    """Fig 5.17 of one force run: the impact phase of the floor force
    (:func:`dem.analysis.convection.impact_phase`) and the gap under the bed
    at the walls and the centre at each stored phase
    (:func:`~dem.analysis.convection.bottom_gap`, the first stored phase as
    the bed at rest) and, at the stored phases after the first contact, the
    layer settled on the base (:func:`~dem.analysis.convection.settled_layer`,
    rows falling slower than :data:`SETTLED_THRESHOLD` a omega); None
    without the parts."""
    t, pv = res.part(row, "forces"), res.part(row, "phase")
    if t is None or pv is None:
        return None
    ph = pv.phase.values
    imp = cv.impact_phase(t)
    thr = SETTLED_THRESHOLD * float(row["gamma"]) * G / (TWO_PI * float(row["frequency"]))
    return {"impact": imp,
            "gaps": {float(p) / TWO_PI: cv.bottom_gap(pv, float(p), rest=float(ph[0]))
                     for p in ph},
            "settled": {float(p) / TWO_PI: cv.settled_layer(pv, float(p), threshold=thr)
                        for p in ph if float(p) / TWO_PI > imp["first_contact"]}}


def _landing(res, rows, nums, n):
    per = [(q, landing(res, q)) for q in rows]
    per = [(q, v) for q, v in per if v is not None]
    if not per:
        return
    row = per[0][0]
    lg = _seed_mean_record([v for _, v in per])
    seeds = [int(q.seed) for q, _ in per]
    snote = _seeds_note(seeds)
    d = float(np.mean([float(q.d_mean) for q, _ in per]))
    imp = lg["impact"]
    # the bin width's share of each seed's error is common to the seeds (the same bins):
    # the mean is no sharper than the sharpest seed
    imp_err = max(imp["phase_err"], min(v["impact"]["phase_err"] for _, v in per))
    nums.add("fig 5.17", "impact phase (centroid of the floor force peak) / 2 pi", imp["phase"],
             imp_err, thesis=f"{THESIS_LANDING['walls']:g} (the walls land)", unit="1",
             n_cycles=n, seeds=seeds,
             verdict_=verdict(imp["phase"] - THESIS_LANDING["walls"], imp_err, "~0",
                              THESIS_LANDING_READ, zero_sigma=2.0),
             note=f"peak {imp['peak']:.3g} bed weights; first floor contact after the flight at "
                  f"{imp['first_contact']:.3f}; error from the bins' cycle errors and the bin "
                  f"width, no smaller than one seed's; agrees within 2 errors or within "
                  f"{THESIS_LANDING_READ:g} of 0.72 (half the spacing of fig 5.17's panels, "
                  f"0.72, 0.74, 0.76)" + _per_seed([v["impact"]["phase"] for _, v in per],
                                                  [q for q, _ in per]))
    fl_ = [p for p in lg["gaps"] if p < imp["first_contact"] - 1e-9 and lg["gaps"][p]["walls"] > 0]
    if fl_:
        p = max(fl_)
        g = lg["gaps"][p]
        nums.add("fig 5.17", f"gap under the bed at phase {p:.2f}, centre minus walls",
                 g["difference"] / d, g["difference_err"] / d, unit="d", n_cycles=n, seeds=seeds,
                 thesis="> 0 (the walls nearer the base: they land first)",
                 verdict_=verdict(g["difference"], g["difference_err"], ">0"),
                 note=f"walls {g['walls'] / d:.3f} +- {g['walls_err'] / d:.2g} d, centre "
                      f"{g['centre'] / d:.3f} +- {g['centre_err'] / d:.2g} d (the last stored "
                      f"phase in flight); error: spread over the columns (the stored phase "
                      f"averages keep no per-cycle data)" + snote)
    near = min(lg["gaps"], key=lambda q: abs(q - THESIS_LANDING["walls"]))
    g = lg["gaps"][near]
    nums.add("fig 5.17", f"gap under the bed at the centre, phase {near:.2f}", g["centre"] / d,
             g["centre_err"] / d, unit="d", n_cycles=n, seeds=seeds,
             thesis="> 0 (at 0.72 the walls have landed, the centre not yet)",
             verdict_=verdict(g["centre"], g["centre_err"], ">0"),
             note=f"walls {g['walls'] / d:.3f} +- {g['walls_err'] / d:.2g} d: the whole bottom "
                  f"is on the base by this phase; the stored phases (0.60, then 0.72) do not "
                  f"resolve when each part lands" + snote)
    thr = SETTLED_THRESHOLD * float(row.gamma) * G / (TWO_PI * float(row.frequency))
    layers = lg["settled"]
    if near in layers:
        s = layers[near]
        diff = s["walls_fraction"] - s["centre_fraction"]
        err = math.hypot(s["walls_fraction_err"], s["centre_fraction_err"])
        nums.add("fig 5.17", f"settled layer at phase {near:.2f}, walls minus centre (share of "
                 f"the bed)", diff, err, unit="1", n_cycles=n, seeds=seeds,
                 thesis="> 0 (the walls land first, at 0.72)", verdict_=verdict(diff, err, ">0"),
                 note=f"walls {s['walls_fraction']:.3f} +- {s['walls_fraction_err']:.2g} "
                      f"({s['walls'] / d:.1f} d), centre {s['centre_fraction']:.3f} +- "
                      f"{s['centre_fraction_err']:.2g} ({s['centre'] / d:.1f} d) of a "
                      f"{s['bed'] / d:.1f} d bed at rest on the base (rows falling slower than "
                      f"{SETTLED_THRESHOLD:g} a omega = {thr:.3g} m/s relative to the bottom); "
                      f"error: spread over the columns" + snote)
    for p in THESIS_LANDING["wave"]:
        q = min(layers, key=lambda v: abs(v - p))
        if abs(q - p) > 0.005:
            continue
        s = layers[q]
        nums.add("fig 5.17", f"settled share of the bed at the centre, phase {q:.2f}",
                 s["centre_fraction"], s["centre_fraction_err"], unit="1", n_cycles=n, seeds=seeds,
                 thesis=f"< 1 (a consolidation wave still rising through the bed at {p:g})",
                 verdict_="agrees" if 1.0 - s["centre_fraction"] > 2 * s["centre_fraction_err"]
                 else "disagrees",
                 note=f"walls {s['walls_fraction']:.3f} +- {s['walls_fraction_err']:.2g}; "
                      f"{s['through']:.2f} of all columns settled through; agrees when below 1 "
                      f"by two errors" + snote)


_SWEEP_NUMBERS = {"cells": _cells, "heap": _heap, "profile": _profile, "onset": _onset,
                  "width": _width, "depth": _depth, "drive": _drive,
                  "wall_friction": _wall_friction, "restitution": _restitution,
                  "periodic": _periodic, "forces": _forces}

#: the swept columns a trend is taken against, and the measures
_AXES = {"width_d": "widths", "h0_d": "depths", "gamma": "gammas", "frequency": "frequencies",
         "mu_pw": "mu_pw", "e": "restitution", "gamma_h": "gammas_h"}
_MEASURES = (("h_d", "h_d_err"), ("w_d", "w_d_err"), ("w_jd", "w_jd_err"),
             ("dy_w_d", "dy_w_err_d"))


def trends(result) -> dict:
    """``{axis: {measure: {"slope", "error", "n"}}}`` for every swept column with
    more than one value: the weighted slope (:func:`dem.analysis.trends.slope`)
    of the seed means (:func:`dem.analysis.trends.seed_mean`) of h, w, w j_d
    and Delta y_w, along the line where the other swept values (and the side
    boundaries) take their most common value."""
    r = result.ok
    out: dict = {}
    for col, name in _AXES.items():
        if col not in r or r[col].nunique(dropna=True) < 2:
            continue
        others = [c for c in _AXES if c != col and c in r and r[c].notna().all()]
        sel = r
        for c in others:                # the line through the most common value of the others
            sel = sel[sel[c] == sel[c].mode().iloc[0]]
        if "lateral" in sel and sel["lateral"].nunique() > 1:
            sel = sel[sel["lateral"] == sel["lateral"].mode().iloc[0]]
        out[name] = {}
        for m, e in _MEASURES:
            if m not in sel or not {"seed", "n_cycles"} <= set(sel):
                continue
            g = seed_mean(sel, m, e, col)
            s, err = slope(g[col], g[m], g[e]) if len(g) >= 2 else (math.nan, math.nan)
            out[name][m] = {"slope": _num(s), "error": _num(err), "n": int(len(g))}
    return out
