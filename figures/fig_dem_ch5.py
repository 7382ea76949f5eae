"""Chapter 5 figures and numbers from the packed runs of ``ch5_sweep.py``
(issue 9): side-wall convection, the mound, the asymmetric heap, the ch. 5.2
convection measures and the wall forces and collisions by phase, beside the
thesis.

Reads ``figures/data/ch5/full/`` (the runs table and one netCDF per study,
committed) and writes into ``figures/``:

* ``fig_dem_5_1_5_2.png``   bed, surface profile and mound, long-term velocity
  (W/d = 100, h0/d = 20, Gamma = 1.5)
* ``fig_dem_5_3.png``       asymmetric heap with Gamma_h = 0.3 and the same bed without it (Table 5.1)
* ``fig_dem_5_4_5_7.png``   two interacting cells (W/d = 50, h0/d = 75, Gamma = 1.6), the
  (5.1)/(5.2) fits, u(y), centreline v(y)
* ``fig_dem_onset.png``     Delta y_w (3.3) against Gamma, walls and periodic sides
* ``fig_dem_5_8_5_13.png``  w against W, h against h0 and a w, w j_d against a w, mu_pw and e
* ``fig_dem_5_14_5_16.png`` floor and wall forces by phase, the wall shear in flight, the wall collision rate
* ``fig_dem_5_17.png``      velocities relative to the centre of mass at the six phases of fig 5.17
* ``dem_ch5.json`` / ``dem_ch5.csv``  every chapter-5 number and trend beside the thesis's,
  with the seeds, cycles and uncertainty (block errors over cycle blocks, seed spread where
  there are several seeds), a verdict (agrees / disagrees / not resolved) and, in ``meta``,
  the wall time per study

A study that was not run leaves its panel empty and its numbers out. Usage:
``python figures/fig_dem_ch5.py`` (about half a minute: the block-replicate
fits of fig 5.5), ``--quick`` for the quick runs (outputs to the git-ignored
``figures/out/ch5_quick/``; their beds are far smaller than the thesis's:
they check the pipeline and the sign of the effects, not the values).
"""
from __future__ import annotations

import argparse
import json
import math
import sys

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from _common import HERE, output_dir, save, set_output_dir

sys.path.insert(0, str(HERE))
import ch5_sweep as cs  # noqa: E402
import dem  # noqa: E402
from dem import convection as cv  # noqa: E402
from dem import fields as fl  # noqa: E402
from dem.io.sweep import point_key  # noqa: E402

G = 9.81
TWO_PI = 2 * math.pi
#: Delta y_w [d/cycle] below which the walls count as still (convection: 0.01-0.1 d/cycle)
DYW_TOL = fl.CONVECTION_FLOOR
#: surface tilt [d] across the container below which a bed counts as level (one grain)
TILT_TOL = 1.0
#: numbers the thesis prints (ch. 5.2, fig 5.5 caption; fig 5.14-5.15 text)
THESIS_FIT = {"cosh": {"v_c": 0.14, "B": 0.0030, "x_c": 3.86},
              "bessel": {"v_c": 0.14, "B": 0.0055, "x_c": 3.56}}
THESIS_FLIGHT = {"takeoff": 0.20, "falls": 0.54, "landing": 0.64}


# --------------------------------------------------------------------------- loading
class Runs:
    """The committed runs of one mode (``figures/data/ch5/<mode>/``: the
    sweep table and one packed netCDF per study, see ``ch5_sweep.pack``),
    looked up by their sweep points."""

    def __init__(self, mode: str, studies: dict | None = None):
        self.mode = mode
        path = cs.packed_table_path(mode)
        if not path.exists():
            raise SystemExit(f"{path} not found: run figures/ch5_sweep.py"
                             f"{' --quick' if mode == 'quick' else ''} first")
        t = pd.read_parquet(path)
        self.failed = t[t.error.notna()] if "error" in t else t.iloc[:0]
        self.table = t[t.error.isna()].set_index("point_key", drop=False)
        self.studies = cs.studies(mode) if studies is None else studies
        self.parts = {}
        for study in cs.PACKED:                  # a run shared by studies: union of parts
            for key, parts in cs.load_packed(mode, study).items():
                self.parts.setdefault(key, {}).update(parts)

    def rows(self, study: str) -> pd.DataFrame:
        keys = [point_key(p) for p in self.studies.get(study, [])]
        have = [k for k in keys if k in self.table.index]
        return self.table.loc[have].reset_index(drop=True)

    def part(self, row, name: str):
        """A stored part of a run (``ltv``, ``blocks``, ``surface``, ``phase``:
        Datasets; ``forces``: DataFrame; ``snapshot``: dict), or None."""
        ds = self.parts.get(row["point_key"], {}).get(name)
        if ds is None or name not in ("forces", "snapshot"):
            return ds
        if name == "snapshot":
            return cs.snapshot_dict(ds)
        t = ds.to_dataframe().reset_index(drop=True)
        t["in_flight"] = t.in_flight.astype(bool)
        return t


def aw_number(row) -> float:
    """Dimensionless velocity amplitude a w / sqrt(g d) (figs 5.10, 5.11)."""
    w = TWO_PI * row["frequency"]
    return row["gamma"] * G / w / math.sqrt(G * row["d_mean"])


# --------------------------------------------------------------------------- statistics
def slope(x, y, err=None) -> tuple[float, float]:
    """Least-squares slope of y on x and its standard error (weighted by
    1/err^2 where all errors are finite and > 0; the error then also covers
    the scatter about the line, whichever is larger)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    x, y = x[ok], y[ok]
    if x.size < 2 or np.ptp(x) == 0:
        return math.nan, math.nan
    e = None if err is None else np.asarray(err, float)[ok]
    w = (1.0 / e ** 2) if e is not None and np.all(np.isfinite(e)) and np.all(e > 0) \
        else np.ones_like(x)
    X = np.column_stack([np.ones_like(x), x])
    A = X.T @ (w[:, None] * X)
    beta = np.linalg.solve(A, X.T @ (w * y))
    cov = np.linalg.inv(A)
    res = y - X @ beta
    dof = x.size - 2
    weighted = e is not None and not np.all(w == 1.0)
    if dof > 0:
        s2 = float(np.sum(w * res ** 2) / dof)      # reduced chi^2 (weighted) or variance
        cov = cov * (max(s2, 1.0) if weighted else s2)
    return float(beta[1]), float(math.sqrt(max(cov[1, 1], 0.0)))


def verdict(value, err, expect: str, tol: float = 0.0) -> str:
    """``agrees``/``disagrees``/``not resolved`` for an expected sign
    (``"<0"``, ``">0"``: beyond 2 errors) or ``"~0"`` (within 3 errors, or
    within ``tol``: a size below which the effect counts as absent, e.g. a
    wall drift of 0.001 d per cycle where convection gives 0.01-0.1)."""
    if not (np.isfinite(value) and np.isfinite(err)):
        return "not resolved"
    if expect == "~0":
        return "agrees" if abs(value) <= max(3 * err, tol) else "disagrees"
    s = 1.0 if expect == ">0" else -1.0
    if s * value > 2 * err:
        return "agrees"
    if s * value < -2 * err:
        return "disagrees"
    return "not resolved"


def seed_mean(rows: pd.DataFrame, col: str, err_col: str, by) -> pd.DataFrame:
    """Mean over seeds of ``col`` per group, with error max(block error of the
    mean, seed std / sqrt(n))."""
    out = []
    for key, g in rows.groupby(by, sort=True):
        n = len(g)
        m = float(g[col].mean())
        e_block = float(np.sqrt(np.sum(g[err_col] ** 2)) / n)
        e_seed = float(g[col].std(ddof=1) / math.sqrt(n)) if n > 1 else 0.0
        out.append({**dict(zip(by if isinstance(by, list) else [by],
                               key if isinstance(key, tuple) else (key,), strict=True)),
                    col: m, err_col: max(e_block, e_seed), "seeds": sorted(g.seed.tolist()),
                    "n_cycles": int(g.n_cycles.iloc[0])})
    return pd.DataFrame(out)


# --------------------------------------------------------------------------- results list
class Numbers:
    def __init__(self, mode):
        self.mode = mode
        self.items = []

    def add(self, item, quantity, dem_value, err=math.nan, *, thesis="", unit="",
            seeds=(0,), n_cycles=None, verdict_="", note=""):
        if _num(dem_value) is None and verdict_ in ("", "not resolved") and thesis:
            verdict_ = "not measured"        # no value: the study (or enough of it) was not run
        self.items.append({"item": item, "quantity": quantity, "thesis": thesis,
                           "dem": _num(dem_value), "uncertainty": _num(err), "unit": unit,
                           "seeds": list(map(int, seeds)), "n_cycles": n_cycles,
                           "verdict": verdict_, "mode": self.mode, "note": note})


def _num(v):
    if isinstance(v, (bool, np.bool_)):
        return bool(v)
    if v is None:
        return None
    v = float(v)
    return None if not math.isfinite(v) else float(f"{v:.4g}")


# --------------------------------------------------------------------------- figures
def _bed(ax, runs, row, title, top_d):
    """The stored last snapshot of a run, container frame, axes in d."""
    from matplotlib.ticker import FuncFormatter
    d = row["d_mean"]
    W = row["width_d"] * d
    dem.plot.draw_bed(runs.part(row, "snapshot"), ax, color_by=None, frame="container",
                      colorbar=False, title=False,
                      limits=((-0.02 * W, 1.02 * W), (-1.0 * d, top_d * d)))
    fmt = FuncFormatter(lambda v, _: f"{v / d:g}")
    ax.xaxis.set_major_formatter(fmt)
    ax.yaxis.set_major_formatter(fmt)
    ax.set_title(title, fontsize=8)
    ax.set_xlabel("x/d")
    ax.set_ylabel("y/d")


def _crop(ax, row, above=4.0):
    """Vertical limits from the floor to a few d above the bed."""
    ax.set_ylim(-1, row["h0_d"] * 1.15 + above)


def fig_5_1(runs: Runs, nums: Numbers):
    r = runs.rows("fig_5_1")
    if r.empty:
        return
    row = r.iloc[0]
    field, prof = runs.part(row, "ltv"), runs.part(row, "surface")
    cells = cv.convection_cells(field)
    fig, axs = plt.subplots(3, 1, figsize=(8, 9.5), gridspec_kw={"height_ratios": [1.1, 0.8, 1.3]})
    _bed(axs[0], runs, row, f"fig 5.1: bed after {int(row.cycles)} cycles, Γ = {row.gamma:g}, "
                      f"W/d = {row.width_d:g}, h0/d = {row.h0_d:g}", row.h0_d * 1.5 + 3)
    dem.plot.plot_surface_profile(prof, axs[1])
    m = fl.mound(prof)
    axs[1].set_title(f"surface at phase 0 over {int(m['n_samples'])} cycles: mound "
                     f"{m['height'] / row.d_mean:.2f} d ± {m['stderr'] / row.d_mean:.2f} d "
                     f"({'detected' if m['detected'] else 'not detected'})", fontsize=8)
    dem.plot.plot_long_term_velocity(field, axs[2], cells=cells)
    _crop(axs[2], row)
    axs[2].set_title(f"fig 5.2: long-term velocity over {int(field.n_cycles)} cycles "
                     f"(Δy_w = {row.dy_w_d:.3f} ± {row.dy_w_err_d:.3f} d/cycle)", fontsize=8)
    fig.tight_layout()
    save(fig, "fig_dem_5_1_5_2.png")
    n = int(row.n_cycles)
    nums.add("fig 5.1", "mound: centre minus walls height", row.mound_d, row.mound_err_d,
             thesis="rounded mound, lowest at the walls (no number)", unit="d", n_cycles=n,
             verdict_=verdict(row.mound_d, row.mound_err_d, ">0"))
    nums.add("fig 5.2", "Delta y_w (3.3)", row.dy_w_d, row.dy_w_err_d,
             thesis="< 0 (particles down the walls)", unit="d/cycle", n_cycles=n,
             verdict_=verdict(row.dy_w_d, row.dy_w_err_d, "<0"))
    for q, unit in (("h", "d"), ("w", "d"), ("w_jd", "particles/cycle")):
        col = f"{q}_d" if q != "w_jd" else q
        nums.add("fig 5.2", f"{q} (mean of the two cells)", row[col], row[col + "_err"],
                 unit=unit, n_cycles=n, thesis="(no number for this bed)",
                 note=f"half spread between cells {row[col + '_spread']:.3g}")
    nums.add("fig 5.2", "convection cells found (left, right)",
             float(row.found_left) + float(row.found_right), thesis="2", unit="cells",
             n_cycles=n, verdict_="agrees" if row.found_left and row.found_right else "disagrees")


def fig_5_3(runs: Runs, nums: Numbers):
    r = runs.rows("fig_5_3")
    if r.empty:
        return
    fig, axs = plt.subplots(3, 2, figsize=(11, 8), gridspec_kw={"height_ratios": [1, 1, 0.8]})
    tilts = {}
    for j, (_, row) in enumerate(r.sort_values("gamma_h", ascending=False).iterrows()):
        lab = f"Γ_v = {row.gamma:g}, Γ_h = {row.gamma_h:g}"
        _bed(axs[0, j], runs, row, f"bed after {int(row.cycles)} cycles, {lab}", row.h0_d * 2.2 + 3)
        field = runs.part(row, "ltv")
        dem.plot.plot_long_term_velocity(field, axs[1, j])
        axs[1, j].set_ylim(-1, row.h0_d * 2.2 + 3)
        axs[1, j].set_title(f"long-term velocity over {int(field.n_cycles)} cycles, {lab}",
                            fontsize=8)
        prof = runs.part(row, "surface")
        h = prof.height.values[0] / row.d_mean
        x = prof.x.values / row.d_mean
        axs[2, 0].plot(x, h, label=f"{lab}: right − left {row.tilt_d:+.2f} ± {row.tilt_err_d:.2f} d")
        tilts[row.gamma_h] = row
    axs[2, 0].set_xlabel("x/d")
    axs[2, 0].set_ylabel("surface height/d (phase 0)")
    _legend(axs[2, 0], fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    axs[2, 1].axis("off")
    fig.suptitle("fig 5.3 (Table 5.1): vertical + horizontal drive heaps to one side; "
                 "without the horizontal drive the bed stays level", fontsize=9)
    fig.tight_layout()
    save(fig, "fig_dem_5_3.png")
    for gh, row in tilts.items():
        nums.add("fig 5.3", f"surface drop right - left, Gamma_h = {gh:g}", row.tilt_d,
                 row.tilt_err_d, unit="d", n_cycles=int(row.n_cycles),
                 thesis="heap on one side" if gh > 0 else "no preferred side",
                 verdict_=verdict(row.tilt_d, row.tilt_err_d, "~0", TILT_TOL) if gh == 0 else
                 ("agrees" if abs(row.tilt_d) > 3 * row.tilt_err_d else "not resolved"))
    if 0.0 in tilts and len(tilts) == 2:
        a, b = tilts[max(tilts)], tilts[0.0]
        ratio = abs(b.tilt_d) / abs(a.tilt_d) if a.tilt_d else math.nan
        nums.add("fig 5.3", "|tilt without| / |tilt with horizontal drive|", ratio,
                 thesis="asymmetry goes without the horizontal drive (<< 1)", unit="1",
                 verdict_="agrees" if ratio < 0.5 and abs(a.tilt_d) > 3 * a.tilt_err_d
                 else "not resolved")


def _fits(field, blocks, cells, row, nums, item, draw=None):
    """(5.1) and (5.2) through the vertical profile at the mean cell height;
    with ``draw`` (an Axes) the profile and both fits are drawn (fig 5.5)."""
    d = row["d_mean"]
    if not cells.found.any():
        nums.add(item, "(5.1)/(5.2) fits", math.nan, note="no convection cell found")
        return
    h = float(cells.h[cells.found].mean())
    prof = cv.vertical_profile(field, h, min_occupancy=0.9)
    centre = 0.5 * float(field.attrs["width"])
    if draw is not None:
        draw.plot(prof.x / float(field.attrs["width"]), prof.values / d, "o", ms=3, color="k",
                  label="DEM (long-term v at h)")
    for model, ls in (("cosh", "-"), ("bessel", "--")):
        # block replicates are fitted in full mode only: on the noisy profile of one block of
        # a tiny bed a fit can run to its evaluation limit (seconds each)
        f = cv.fit_vertical_profile(field, h, model=model,
                                    blocks=blocks if nums.mode == "full" and blocks is not None
                                    else None)
        be = f.block_errors or {}
        for k, scale in (("v_c", d), ("B", d), ("x_c", d)):
            err = max(f.errors[k], be.get(k, 0.0)) / scale
            nums.add(item, f"fit ({'5.1' if model == 'cosh' else '5.2'}) {k}/d", getattr(f, k) / d,
                     err, thesis=f"{THESIS_FIT[model][k]:g}" if "5.4" in item else "",
                     unit="d/cycle" if k != "x_c" else "1", n_cycles=int(field.n_cycles),
                     note=f"rms {f.rms / d:.3g} d/cycle at h/d = {h / d:.2f}"
                          + ("" if f.block_errors else "; Jacobian error only (fit_profile's "
                             "covariance of the correlated B, x_c can come out far too small)"))
        if draw is not None:
            xs = np.linspace(0, float(field.attrs["width"]), 300)
            draw.plot(xs / float(field.attrs["width"]), f.predict(xs) / d, ls,
                      label=f"({'5.1' if model == 'cosh' else '5.2'}) {model}: v_c/d = "
                            f"{f.v_c / d:.3f}, B/d = {f.B / d:.2g}, x_c/d = {f.x_c / d:.2f}")
    if draw is not None:
        draw.axhline(0, color="0.5", lw=0.6)
        draw.set_xlabel("x/W")
        draw.set_ylabel("v/d per cycle")
        draw.set_title(f"fig 5.5: vertical long-term velocity at h/d = {h / d:.1f}", fontsize=8)
        _legend(draw, fontsize=6.5, loc="lower center", framealpha=0.9)
        draw.set_ylim(np.nanmin(prof.values / d) * 1.3 - 0.02, np.nanmax(prof.values / d) * 1.5 + 0.02)
        _ = centre


def fig_5_4(runs: Runs, nums: Numbers):
    r = runs.rows("fig_5_4")
    if r.empty:
        return
    row = r.iloc[0]
    d = row.d_mean
    field, blocks = runs.part(row, "ltv"), runs.part(row, "blocks")
    cells = cv.convection_cells(field)
    fig = plt.figure(figsize=(11, 8))
    gs = fig.add_gridspec(2, 3, width_ratios=[1.2, 1, 1])
    ax = fig.add_subplot(gs[:, 0])
    dem.plot.plot_long_term_velocity(field, ax, cells=cells)
    _crop(ax, row)
    ax.set_title(f"fig 5.4: W/d = {row.width_d:g}, h0/d = {row.h0_d:g}, Γ = {row.gamma:g}\n"
                 f"{int(field.n_cycles)} cycles; cells: h, w (red)", fontsize=8)
    ax5 = fig.add_subplot(gs[0, 1:])
    _fits(field, blocks, cells, row, nums, "fig 5.4-5.5", draw=ax5)
    ax6 = fig.add_subplot(gs[1, 1])
    right = cells.loc["right"]
    if right.found:
        u = cv.horizontal_profile(field, float(right.x_centre), min_occupancy=0.5)
        ax6.plot(u.values / d, u.y / d, "o-", ms=3)
        ax6.axhline(right.h / d, color="tab:red", lw=0.8, ls=":")
        ax6.set_title(f"fig 5.6: u at the right cell, x/d = {right.x_centre / d:.1f}", fontsize=8)
    ax6.axvline(0, color="0.5", lw=0.6)
    ax6.set_xlabel("u/d per cycle")
    ax6.set_ylabel("y/d")
    ax7 = fig.add_subplot(gs[1, 2])
    # v(y) on the centreline: horizontal_profile reads ``u``, so hand it v as u
    v = cv.horizontal_profile(field.assign(u=field.v), 0.5 * float(field.attrs["width"]),
                              min_occupancy=0.5)
    ax7.plot(v.y / d / row.h0_d, v.values / d, "o-", ms=3)
    ax7.axhline(0, color="0.5", lw=0.6)
    ax7.set_xlabel("y/h0")
    ax7.set_ylabel("centreline v/d per cycle")
    ax7.set_title("fig 5.7: centreline vertical velocity", fontsize=8)
    fig.tight_layout()
    save(fig, "fig_dem_5_4_5_7.png")
    n = int(row.n_cycles)
    nums.add("fig 5.4", "convection cells found", float(cells.found.sum()), thesis="2",
             unit="cells", n_cycles=n, verdict_="agrees" if cells.found.all() else "disagrees")
    for q, unit in (("h", "d"), ("w", "d")):
        nums.add("fig 5.4", f"{q}/d (mean of the two cells)", row[f"{q}_d"], row[f"{q}_d_err"],
                 unit=unit, n_cycles=n, note=f"half spread between cells {row[f'{q}_d_spread']:.3g}")


def fig_onset(runs: Runs, nums: Numbers):
    fig, ax = plt.subplots(figsize=(7, 4))
    marks = {"walls": "o-", "periodic": "s--"}
    for study, col in (("onset", "C0"), ("onset_3_1", "C2")):
        r = runs.rows(study)
        if r.empty:
            continue
        s = seed_mean(r, "dy_w_d", "dy_w_err_d", ["lateral", "gamma"])
        bed = f"{r.preset.iloc[0]} (W/d = {r.width_d.iloc[0]:g}, h0/d = {r.h0_d.iloc[0]:g}, " \
              f"μ_pw = {r.mu_pw.iloc[0]:g})"
        for lat, g in s.groupby("lateral"):
            ax.errorbar(g.gamma, g.dy_w_d, yerr=g.dy_w_err_d, fmt=marks[lat], ms=4, capsize=2,
                        color=col if lat == "walls" else "0.4" if study == "onset" else "0.7",
                        label=f"{lat}, {bed}")
            for _, p in g.iterrows():
                exp = "~0" if (lat == "periodic" or p.gamma <= 1.0) else "<0"
                nums.add("onset (ch. 3.2)", f"Delta y_w, {lat}, Gamma = {p.gamma:g}, {r.preset.iloc[0]}",
                         p.dy_w_d, p.dy_w_err_d, unit="d/cycle", seeds=p.seeds,
                         n_cycles=p.n_cycles,
                         thesis="< 0 for Gamma > 1" if exp == "<0" else "0",
                         verdict_=verdict(p.dy_w_d, p.dy_w_err_d, exp, DYW_TOL))
            if lat == "walls":
                g = g.sort_values("gamma")
                neg = (g.dy_w_d < -2 * g.dy_w_err_d) & (g.dy_w_d < -DYW_TOL)
                # onset: between the last Gamma without convection and the first with it,
                # counting from below (every higher Gamma convecting)
                tail = np.flip(np.cumprod(np.flip(neg.to_numpy())).astype(bool))
                if tail.any() and not tail.all():
                    k = int(np.argmax(tail))
                    lo, hi = float(g.gamma.iloc[k - 1]), float(g.gamma.iloc[k])
                    nums.add("onset (ch. 3.2)", f"onset Gamma of side-wall convection (walls), "
                             f"{r.preset.iloc[0]}", 0.5 * (lo + hi), 0.5 * (hi - lo),
                             thesis="1 (convection for Gamma > 1)", unit="1",
                             seeds=sorted({x for ss in g.seeds for x in ss}),
                             n_cycles=int(g.n_cycles.iloc[0]),
                             verdict_=verdict(0.5 * (lo + hi) - 1.0, 0.5 * (hi - lo), "~0"),
                             note=f"last Gamma without Delta y_w < 0: {lo:g}, first of the "
                                  f"convecting run above it: {hi:g}")
    ax.axhline(0, color="k", lw=0.6)
    ax.axvline(1.0, color="0.6", lw=0.6, ls=":")
    ax.set_xlabel("Γ")
    ax.set_ylabel("Δy_w / d per cycle (3.3)")
    ax.set_title("side-wall convection onset: Δy_w < 0 with walls for Γ > 1, ≈ 0 periodic", fontsize=9)
    _legend(ax, fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0), frameon=False)
    save(fig, "fig_dem_onset.png")


def _slope_txt(s, e) -> str:
    return f"slope {s:.3g} ± {e:.2g}" if np.isfinite(s) else "fewer than 2 beds run: no slope"


def _legend(ax, **kw):
    """A legend when the axes have labelled artists (a study not run has none)."""
    if ax.get_legend_handles_labels()[0]:
        ax.legend(**kw)


def _errbar(ax, x, r, col, label=None, **kw):
    ax.errorbar(x, r[col], yerr=r[col + "_err"], fmt="o-", ms=4, capsize=2, label=label, **kw)


def _trend_panel(ax, nums, r, x, col, xlabel, ylabel, fig_, title, quantity, *, thesis, unit,
                 expect):
    """One trend panel: ``r[col]`` against ``r[x]`` with error bars, the
    weighted slope in the title (after ``fig_: title``) and in ``nums``."""
    _errbar(ax, r[x], r, col)
    s, e = slope(r[x], r[col], r[col + "_err"])
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(f"{fig_}: {title}{_slope_txt(s, e)}", fontsize=8)
    nums.add(fig_, quantity, s, e, thesis=thesis, unit=unit, n_cycles=int(r.n_cycles.iloc[0]),
             verdict_=verdict(s, e, expect))


def fig_5_8(runs: Runs, nums: Numbers):
    fig, axs = plt.subplots(2, 3, figsize=(12, 7))
    # fig 5.8: w vs W for several h0
    r = runs.rows("w_vs_W")
    lo, hi = [], []
    for h0, g in r.groupby("h0_d"):
        g = g.sort_values("width_d")
        _errbar(axs[0, 0], g.width_d, g, "w_d", label=f"h0/d = {h0:g}")
        for _, p in g.iterrows():
            (lo if p.h0_d / p.width_d < 0.2 else hi).append(p)
    axs[0, 0].set_xlabel("W/d")
    axs[0, 0].set_ylabel("w/d")
    axs[0, 0].set_title("fig 5.8: boundary layer width", fontsize=8)
    _legend(axs[0, 0], fontsize=7, frameon=False)
    for part, pts, expect, thesis in (("h0/W < 0.2", lo, "~0", "w about constant"),
                                      ("h0/W > 0.2", hi, ">0", "w proportional to W")):
        if len(pts) >= 2:
            df = pd.DataFrame(pts)
            s, e = slope(df.width_d, df.w_d, df.w_d_err)
            nums.add("fig 5.8", f"slope dw/dW, {part}", s, e, thesis=thesis, unit="1",
                     n_cycles=int(df.n_cycles.iloc[0]), verdict_=verdict(s, e, expect),
                     note=f"{len(pts)} beds")
        else:
            nums.add("fig 5.8", f"slope dw/dW, {part}", math.nan, thesis=thesis,
                     note=f"{len(pts)} beds in this mode: not measured")
    # fig 5.9: h vs h0
    r = runs.rows("h_vs_h0")
    if len(r):
        r = r.sort_values("h0_d")
        _trend_panel(axs[0, 1], nums, r, "h0_d", "h_d", "h0/d", "h/d", "fig 5.9",
                     f"cell centre height, W/d = {r.width_d.iloc[0]:g}; ", "slope dh/dh0",
                     thesis="h linear in h0 (slope > 0)", unit="1", expect=">0")
    # figs 5.10, 5.11: vs a w
    r = runs.rows("vs_aw").copy()
    if len(r):
        r["aw"] = [aw_number(p) for _, p in r.iterrows()]
        r = r.sort_values("aw")
        for ax, col, fig_, exp, thesis in ((axs[0, 2], "h_d", "fig 5.10", "<0", "h decreases"),
                                           (axs[1, 0], "w_jd", "fig 5.11", ">0", "w j_d increases")):
            for f, g in r.groupby("frequency"):
                _errbar(ax, g.aw, g, col, label=f"f = {f:g} Hz")
            s, e = slope(r.aw, r[col], r[col + "_err"])
            ax.set_xlabel("a ω / (g d)^½")
            ax.set_ylabel("h/d" if col == "h_d" else "w j_d (particles/cycle)")
            ax.set_title(f"{fig_}: {_slope_txt(s, e)}", fontsize=8)
            _legend(ax, fontsize=7, frameon=False)
            nums.add(fig_, f"slope d({col})/d(a w / sqrt(g d))", s, e, thesis=thesis,
                     unit="d" if col == "h_d" else "particles/cycle",
                     n_cycles=int(r.n_cycles.iloc[0]), verdict_=verdict(s, e, exp))
    # fig 5.12: mu_pw
    r = runs.rows("vs_mu_pw")
    if len(r):
        r = r.sort_values("mu_pw")
        _trend_panel(axs[1, 1], nums, r, "mu_pw", "w_jd", "μ_pw", "w j_d (particles/cycle)",
                     "fig 5.12", "", "slope d(w j_d)/d(mu_pw)",
                     thesis="w j_d increases with mu_pw", unit="particles/cycle", expect=">0")
        low, top = r.iloc[0], r.iloc[-1]
        if low.mu_pw <= 0.15 and top.mu_pw >= 0.5 and top.w_jd > 0:
            nums.add("fig 5.12", f"w j_d at mu_pw = {low.mu_pw:g}", low.w_jd, low.w_jd_err,
                     thesis="approaches 0 near mu_pw = 0.1", unit="particles/cycle",
                     n_cycles=int(low.n_cycles), verdict_=verdict(low.w_jd, low.w_jd_err, "~0"))
            ratio = low.w_jd / top.w_jd
            err = abs(ratio) * math.hypot(low.w_jd_err / low.w_jd if low.w_jd else 0.0,
                                          top.w_jd_err / top.w_jd)
            nums.add("fig 5.12", f"w j_d(mu_pw = {low.mu_pw:g}) / w j_d(mu_pw = {top.mu_pw:g})",
                     ratio, err, thesis="<< 1 (flow near 0 at mu_pw = 0.1)", unit="1",
                     n_cycles=int(low.n_cycles), verdict_=verdict(0.5 - ratio, err, ">0"),
                     note="agrees when the ratio is below 1/2 by two errors")
    # fig 5.13: e
    r = runs.rows("vs_e")
    if len(r):
        r = r.sort_values("e")
        _trend_panel(axs[1, 2], nums, r, "e", "w_jd", "ε = ε_pp = ε_pw",
                     "w j_d (particles/cycle)", "fig 5.13", "", "slope d(w j_d)/de",
                     thesis="w j_d falls with e", unit="particles/cycle", expect="<0")
        for part, sel in (("e <= 0.7", r.e <= 0.7 + 1e-9), ("e >= 0.7", r.e >= 0.7 - 1e-9)):
            g = r[sel]
            s2, e2 = slope(g.e, g.w_jd, g.w_jd_err) if len(g) >= 2 else (math.nan, math.nan)
            nums.add("fig 5.13", f"slope d(w j_d)/de, {part}", s2, e2,
                     thesis="falls sharply above e = 0.7" if ">" in part else "falls slowly",
                     unit="particles/cycle", verdict_=verdict(s2, e2, "<0"),
                     note=f"{len(g)} beds")
    # periodic: j_d = 0
    r = runs.rows("periodic")
    for _, p in r.iterrows():
        nums.add("ch. 5.2 periodic", f"w j_d, {p.lateral}", p.w_jd, p.w_jd_err,
                 thesis="0 with periodic sides" if p.lateral == "periodic" else "> 0",
                 unit="particles/cycle", n_cycles=int(p.n_cycles),
                 verdict_=verdict(p.w_jd, p.w_jd_err, "~0" if p.lateral == "periodic" else ">0"))
        nums.add("ch. 5.2 periodic", f"Delta y_w, {p.lateral}", p.dy_w_d, p.dy_w_err_d,
                 thesis="0" if p.lateral == "periodic" else "< 0", unit="d/cycle",
                 n_cycles=int(p.n_cycles),
                 verdict_=verdict(p.dy_w_d, p.dy_w_err_d, "~0" if p.lateral == "periodic" else "<0",
                                  DYW_TOL))
        if p.lateral == "periodic":
            axs[1, 1].errorbar([0.0], [p.w_jd], yerr=[p.w_jd_err], fmt="s", color="C3",
                               label="periodic sides")
            _legend(axs[1, 1], fontsize=7, frameon=False)
    for ax in axs.flat:
        ax.axhline(0, color="0.5", lw=0.5)
    fig.suptitle("Table 5.2 studies (data: mean of the two cells ± block error)", fontsize=9)
    fig.tight_layout()
    save(fig, "fig_dem_5_8_5_13.png")


def fig_5_14(runs: Runs, nums: Numbers):
    r = runs.rows("forces")
    if r.empty:
        return
    row = r.iloc[0]
    t = runs.part(row, "forces")
    x = t.phase_fraction
    fig, axs = plt.subplots(2, 2, figsize=(11, 6.5))
    for ax, col, title in ((axs[0, 0], "floor", "fig 5.14a: floor"),
                           (axs[0, 1], "walls", "fig 5.14b: side walls (shear)")):
        ax.fill_between(x, t[col] - t[col + "_err"], t[col] + t[col + "_err"], alpha=0.3)
        ax.plot(x, t[col], "-", lw=1)
        ax.set_title(title, fontsize=8)
        ax.set_xlabel("φ / 2π")
        ax.set_ylabel("vertical force on the bed / m_tot g")
    fly = t[t.in_flight.astype(bool)]
    ax = axs[1, 0]
    lo = max(0.0, fly.phase_fraction.min() - 0.05) if len(fly) else 0.0
    hi = min(1.0, fly.phase_fraction.max() + 0.05) if len(fly) else 1.0
    sel = (x >= lo) & (x <= hi)
    for col, c in (("walls", "C1"), ("left", "C2"), ("right", "C4")):
        ax.errorbar(x[sel], t[col][sel], yerr=t[col + "_err"][sel], fmt=".-", ms=3, lw=0.8,
                    color=c, capsize=1.5, label=col)
    if len(fly):
        ax.axvspan(fly.phase_fraction.min(), fly.phase_fraction.max(), color="0.9", zorder=0,
                   label="in flight (floor < 2 % weight)")
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("φ / 2π")
    ax.set_ylabel("wall force on the bed / m_tot g")
    ax.set_title("fig 5.15: wall shear while in flight (enlarged)", fontsize=8)
    _legend(ax, fontsize=7, frameon=False)
    ax = axs[1, 1]
    imp = {k[8:]: row[k] for k in row.index if k.startswith("impulse_")}
    coll = None
    if "com_height" in t and any(c in t for c in cv.COUNT_COLUMNS) and t.in_flight.any():
        coll = cv.wall_collisions_in_flight(t, int(row.spc), float(row.frequency))
        ax.plot(x, coll["rate"], "-", lw=1, color="C3", label="both side walls")
        for c in ("left_collisions", "right_collisions"):
            if c in t:
                ax.plot(x, t[c] * row.spc * row.frequency, lw=0.6, alpha=0.6,
                        label=c.split("_")[0])
        for ph, ls in ((coll["takeoff_phase"], ":"), (coll["apex_phase"], "--"),
                       (coll["landing_phase"], ":")):
            ax.axvline(ph / TWO_PI, color="0.3", lw=0.8, ls=ls)
        ax.set_xlabel("φ / 2π")
        ax.set_ylabel("wall collisions per second")
        ax.set_title(f"fig 5.16: wall collision rate (dotted: take-off, landing; dashed: apex); "
                     f"falling/rising = {coll['ratio']:.2f} ± {coll['ratio_err']:.2f}", fontsize=8)
        _legend(ax, fontsize=7, frameon=False)
    else:
        ax.axis("off")
    ax.text(0.02, 0.98 if coll is None else 0.97,
            "wall shear impulse per cycle / (m_tot g T):\n"
            f"  in flight   {imp['walls_flight']:+.4f} ± {imp['walls_flight_err']:.4f}\n"
            f"  on the base {imp['walls_ground']:+.4f} ± {imp['walls_ground_err']:.4f}\n"
            f"  whole cycle {imp['walls_cycle']:+.4f} ± {imp['walls_cycle_err']:.4f}\n"
            f"floor + walls = {imp['total_cycle']:.3f} ± {imp['total_cycle_err']:.3f} (1)",
            va="top", fontsize=6.5, family="monospace", transform=ax.transAxes,
            bbox=dict(facecolor="white", alpha=0.8, lw=0))
    fig.suptitle(f"Table 5.2 bed, W/d = {row.width_d:g}, h0/d = {row.h0_d:g}, Γ = {row.gamma:g}, "
                 f"f = {row.frequency:g} Hz: forces averaged over {int(row.impulse_n_cycles)} cycles",
                 fontsize=9)
    fig.tight_layout()
    save(fig, "fig_dem_5_14_5_16.png")
    n = int(row.impulse_n_cycles)
    for part, thesis, exp in (("flight", "net downward (< 0) while in flight", "<0"),
                              ("ground", "", ""), ("cycle", "net downward over a cycle", "<0")):
        v, e = row[f"impulse_walls_{part}"], row[f"impulse_walls_{part}_err"]
        nums.add("figs 5.14-5.15", f"wall shear impulse per cycle, {part}", v, e, thesis=thesis,
                 unit="m_tot g T", n_cycles=n, verdict_=verdict(v, e, exp) if exp else "")
    fl_, cy = row.impulse_walls_flight, row.impulse_walls_cycle
    share = fl_ / cy if cy else math.nan
    share_err = abs(share) * math.hypot(row.impulse_walls_flight_err / fl_ if fl_ else 0.0,
                                        row.impulse_walls_cycle_err / cy if cy else 0.0)
    nums.add("figs 5.14-5.15", "share of the net wall impulse delivered in flight", share,
             share_err, thesis="most of it (> 0.5)", unit="1", n_cycles=n,
             verdict_=verdict(share - 0.5, share_err, ">0"),
             note="flight + ground = cycle; the rest comes at and after the impact")
    nums.add("figs 5.14-5.15", "momentum balance: floor + walls impulse per cycle",
             row.impulse_total_cycle, row.impulse_total_cycle_err, thesis="1 (steady state)",
             unit="m_tot g T", n_cycles=n,
             verdict_=verdict(row.impulse_total_cycle - 1.0, row.impulse_total_cycle_err, "~0"),
             note="a check of the probe signs and of the phase sampling")
    nums.add("figs 5.14-5.15", "take-off phase / 2 pi", row.impulse_takeoff_phase / TWO_PI,
             1.0 / (row.spc // 2), thesis=f"~{THESIS_FLIGHT['takeoff']:g} (bed rests 0-0.20)",
             unit="1", n_cycles=n, note="bin width as uncertainty")
    nums.add("figs 5.14-5.15", "landing phase / 2 pi", row.impulse_landing_phase / TWO_PI,
             1.0 / (row.spc // 2), thesis=f"{THESIS_FLIGHT['landing']:g}", unit="1", n_cycles=n,
             note="bin width as uncertainty")
    if coll is not None:
        for part in ("rising", "falling"):
            nums.add("fig 5.16", f"side-wall collision rate in flight, {part}", coll[part],
                     coll[part + "_err"], unit="1/s", n_cycles=n,
                     note=f"{coll['n_' + part]} phase bins; apex at phase/2pi = "
                          f"{coll['apex_phase'] / TWO_PI:.2f} (max com height above the base)")
        nums.add("fig 5.16", "collision rate falling / rising", coll["ratio"], coll["ratio_err"],
                 thesis="< 1 (fewer collisions as the bed falls back)", unit="1", n_cycles=n,
                 verdict_=verdict(1.0 - coll["ratio"], coll["ratio_err"], ">0"))
        nums.add("fig 5.16", "apex (bed starts falling back) phase / 2 pi",
                 coll["apex_phase"] / TWO_PI, 1.0 / len(t),
                 thesis=f"{THESIS_FLIGHT['falls']:g}", unit="1", n_cycles=n,
                 note="bin width as uncertainty")
    else:
        nums.add("fig 5.16", "wall collisions by phase", math.nan, verdict_="not measured",
                 thesis="fewer collisions while the bed falls than while it rises",
                 note="the forces run has no collision counts or no flight")
    pv = runs.part(row, "phase")
    if pv is not None:
        ph = pv.phase.values
        fig, axs = plt.subplots(2, 3, figsize=(12, 5.5))
        for ax, p in zip(axs.flat, ph, strict=False):
            dem.plot.plot_phase_velocity(pv, float(p), ax)
            ax.set_ylim(-1, row.h0_d * 1.5 + 2)
            ax.title.set_fontsize(8)
        for ax in list(axs.flat)[len(ph):]:
            ax.axis("off")
        fig.suptitle("fig 5.17: velocities relative to the centre of mass, averaged over "
                     f"{int(pv.n_samples.values.min())} cycles (arrows scaled per panel)",
                     fontsize=9)
        fig.tight_layout()
        save(fig, "fig_dem_5_17.png")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="the quick runs; outputs to figures/out/ch5_quick/ (git-ignored)")
    ap.add_argument("--out", default=None, help="folder for the figures and numbers")
    a = ap.parse_args(argv)
    mode = "quick" if a.quick else "full"
    set_output_dir(a.out or (HERE / "out" / "ch5_quick" if a.quick else None))
    runs = Runs(mode)
    nums = Numbers(mode)
    for fn in (fig_5_1, fig_5_3, fig_5_4, fig_onset, fig_5_8, fig_5_14):
        fn(runs, nums)
    t = runs.table
    meta = {"mode": mode, "runs": int(len(t)), "failed_runs": int(len(runs.failed)),
            "code_versions": sorted(map(str, t.code_version.unique())) if len(t) else [],
            "points_run": {s: f"{len(runs.rows(s))} of {len(ps)}" for s, ps in runs.studies.items()},
            "wall_seconds": {s: float(runs.rows(s).wall_seconds.sum()) for s in runs.studies},
            "machine": "one sweep worker, one numba thread, nice 19, on a shared 2-core machine "
                       "(the other core busy)",
            "particle_steps": float(t.particle_steps.sum()) if len(t) else 0.0,
            "untrustworthy_runs": int((~t.trustworthy.astype(bool)).sum()) if len(t) else 0,
            "uncertainty": "standard error over cycle blocks (block_cycles per run) and, where "
                           "there are several seeds, the larger of that and seed std/sqrt(n)"}
    out = {"meta": meta, "numbers": nums.items}
    folder = output_dir()
    (folder / "dem_ch5.json").write_text(json.dumps(out, indent=1) + "\n")
    pd.DataFrame(nums.items).to_csv(folder / "dem_ch5.csv", index=False)
    print(f"wrote {folder / 'dem_ch5.json'}, .csv ({len(nums.items)} numbers)")
    v = pd.DataFrame(nums.items).verdict.value_counts()
    print(v.to_string())


if __name__ == "__main__":
    main()
