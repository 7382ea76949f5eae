"""Chapter 5 runs (issue 9): side-wall convection, mounds, the asymmetric heap
and the wall forces by phase, every run one point of :func:`dem.run_sweep`.

Each point runs one bed and streams its fields (:mod:`dem.fields`: the
long-term velocity 3.1-3.2 with cycle blocks, the surface profile at phase
0, for the force run also the probes binned by phase and the phase-averaged
velocities of fig 5.17); the scalars (Delta y_w 3.3, h, w, j_d, w j_d of
ch. 5.2 with block errors, mound and heap tilt, wall impulses in and out of
flight) are the rows of the sweep table.

Where things go:

* ``figures/out/ch5/<mode>/`` (git-ignored): the resumable sweep table
  ``runs.parquet`` and each run's files (netCDF fields, last snapshot npz,
  scene TOML, probes). An interrupted sweep continues where it stopped, and
  points shared by several studies run once.
* ``figures/data/ch5/full/`` (committed, written by :func:`pack` after each
  full sweep or with ``--pack``): ``runs.parquet`` (every run's scalars) and
  one netCDF per study whose figure needs fields (:data:`PACKED`: fig_5_1,
  fig_5_3, fig_5_4, forces). ``fig_dem_ch5.py`` reads only these, so the
  figures and ``dem_ch5.json`` redraw on a fresh clone
  (``make figures-ch5-plot``). Quick-mode packs go to
  ``figures/out/ch5/packed/quick/``.

Studies (:func:`studies`; ``--only NAME`` runs those named):

==========  =============================================================
fig_5_1     fig 5.1/5.2: W/d = 100, h0/d = 20, Gamma = 1.5; 421 cycles, 400 averaged
            (the thesis: 821 cycles, 800 averaged)
fig_5_3     fig 5.3: Table 5.1 (W/d = 100, h0/d = 10, Gamma_v = 1.5, Gamma_h = 0.3) and
            Gamma_h = 0; 100 cycles, the last 50 averaged (as the thesis)
fig_5_4     figs 5.4-5.7: W/d = 50, h0/d = 75, Gamma = 1.6; 160 cycles, 130 averaged (as
            the thesis), 10 blocks of 13 for the fit errors
onset       ch. 3.2: Delta y_w at Gamma 0.8, 0.9, 1.0, 1.1, 1.2, 1.4, 1.6, 1.8, 2.0 with
            walls, 0.8, 1.2, 1.6, 2.0 with periodic sides (Table 5.2 bed, W/d = 50,
            h0/d = 20), seed 0; 60 cycles, 40 averaged in 5 blocks of 8
onset_3_1   the same on the phase-map bed of Table 3.1 (W/d = 100, mu_pw = 0.1)
w_vs_W      fig 5.8: w against W/d = 20-100 for h0/d = 10, 20, 30
h_vs_h0     fig 5.9: h against h0/d = 10-75 at W/d = 50
vs_aw       figs 5.10, 5.11: h and w j_d against a w / sqrt(g d) (Gamma 1.2-2.0 at 20 Hz,
            15 and 25 Hz at Gamma 1.6)
vs_mu_pw    fig 5.12: w j_d against the wall friction mu_pw = 0.1, 0.3, 0.5, 1.0
vs_e        fig 5.13: w j_d against e = e_pp = e_pw = 0.5, 0.7, 0.8, 0.9, 0.95
periodic    ch. 5.2: periodic sides give j_d = 0 (the onset's Gamma = 1.6 pair)
forces      figs 5.14-5.17: wall forces and wall collisions by phase, Table 5.2 bed at
            Gamma = 1.6; 200 samples a cycle, 120 cycles, 100 averaged (as the thesis)
==========  =============================================================

The Table 5.2 studies run 60 cycles (40 averaged) like the onset, so their
Gamma = 1.2-2.0 points and the base bed are the onset's points; the thesis
does not say how long its Table 5.2 runs were.

Modes. ``--quick``: tiny beds (W/d 10-40, h0/d 6-24, 60-384 discs) and 25-50
cycles, a check of the whole pipeline (27 runs, about 10 minutes on one
loaded core). Full mode: the thesis's beds. ``--estimate`` prints the cost
per study from the point list at :data:`IDLE_RATE` (measured) and at the
rate of the runs already in the mode's table; studies share points, the last
row counts each once. At 790 particle-cycles/s the full set (70 distinct
points, 7.1 M particle-cycles) is about 2.5 hours on one idle worker (3.4
hours at the 586 /s the committed runs averaged on the loaded machine).
The committed runs (``figures/dem_ch5.json``, meta ``points_run``): fig_5_1,
onset, fig_5_4, forces, fig_5_3, and of the Table 5.2 studies only the
points they share with the onset (the base bed, periodic, Gamma 1.2-2.0 at
20 Hz of figs 5.10-5.11); w_vs_W, h_vs_h0, vs_mu_pw, vs_e, the 15/25 Hz
points and onset_3_1 were not run.

Numba threads. Each sweep worker runs numba with ``--threads`` threads
(default 1): on a busy machine a parallel region waiting for a second
thread costs a scheduler time slice per step (a 200-disc bed ran 50 times
slower with numba's default 2 threads on 2 loaded cores than with 1).

Usage::

    python figures/ch5_sweep.py --quick [--workers 1] [--only forces]
    python figures/ch5_sweep.py --only fig_5_1 onset   # full mode (make figures-ch5: all)
    python figures/ch5_sweep.py --estimate             # point counts and wall-time estimate
    python figures/ch5_sweep.py --pack                 # repack figures/data/ch5/full/
"""
from __future__ import annotations

import argparse
import hashlib
import math
import pathlib
import sys
import time

import numpy as np
import pandas as pd
import xarray as xr

import dem
from dem import convection as cv
from dem import fields as fl
from dem.io.sweep import point_key

HERE = pathlib.Path(__file__).resolve().parent
DATA = HERE / "data" / "ch5"      # committed: one packed netCDF per study + the runs table
RAW = HERE / "out" / "ch5"        # git-ignored: per-point files and the resumable sweep table
TWO_PI = 2 * math.pi
#: fig 5.17 phases / 2 pi (thesis)
PHASES_5_17 = (0.16, 0.40, 0.60, 0.72, 0.74, 0.76)
#: particle-cycles per second of one worker at 20 Hz (14 700 steps per cycle at the Table
#: 5.2 time step): measured on the fig 5.1 bed (2000 discs), one numba thread under nice 19
#: on the shared 2-core machine with the other core busy (790 /s, 54 ns per particle step)
IDLE_RATE = 790.0


# --------------------------------------------------------------------------- one point
def make_scene(*, preset, width_d, h0_d, gamma, gamma_h, frequency, mu_pw, e, lateral, seed,
               settle):
    """The bed of one point: the preset's particles and contacts in a
    container W/d wide holding N = (W/d)(h0/d) discs (the thesis's N)."""
    return dem.Scene.preset(preset, width_d=width_d, h0_d=h0_d, gamma=gamma, gamma_h=gamma_h,
                            frequency=frequency, mu_pw=mu_pw, e_pp=e, e_pw=e, lateral=lateral,
                            seed=seed, settle_time=settle)


def stem_of(point: dict) -> str:
    """File stem of a point: readable prefix + hash of its key."""
    h = hashlib.sha1(point_key(point).encode()).hexdigest()[:10]
    return (f"{point['preset']}_W{point['width_d']:g}_h{point['h0_d']:g}_G{point['gamma']:g}"
            f"_{point['lateral'][0]}_s{point['seed']}_{h}")


def _side_mean(cells, col: str, scale: float):
    """Mean of the two cells' ``col`` / scale, its error, and the half spread."""
    f = cells[cells.found]
    if f.empty:
        return math.nan, math.nan, math.nan
    v = f[col].to_numpy() / scale
    e = (f[col + "_err"].to_numpy() / scale) if col + "_err" in f else np.full(v.size, np.nan)
    mean = float(v.mean())
    err = float(np.sqrt(np.nansum(e ** 2)) / v.size) if np.isfinite(e).any() else math.nan
    spread = float(0.5 * abs(v[0] - v[-1])) if v.size == 2 else 0.0
    return mean, err, spread


POINT_KEYS = ("mode", "preset", "width_d", "h0_d", "gamma", "gamma_h", "frequency", "mu_pw", "e",
              "lateral", "seed", "cycles", "start", "block", "spc", "settle", "record")


def run_point(*, mode: str, preset: str, width_d: float, h0_d: float, gamma: float,
              gamma_h: float, frequency: float, mu_pw: float, e: float, lateral: str, seed: int,
              cycles: int, start: int, block: int, spc: int, settle: float, record: str) -> dict:
    """Run one bed and return its chapter-5 scalars (fields written to disk).

    Parameters are the sweep point (all plain numbers and strings, see
    :func:`studies`); ``record`` is ``"fields"`` or ``"forces"`` (also the
    probes, the wall forces binned by phase and the fig 5.17 velocities).
    Lengths in the returned dict are in mean diameters d (suffix ``_d``),
    fluxes in particles per cycle.
    """
    if record not in ("fields", "forces"):
        raise ValueError(f"record must be 'fields' or 'forces', got {record!r}")
    args = locals()
    point = {k: args[k] for k in POINT_KEYS}
    t0 = time.perf_counter()
    scene = make_scene(preset=preset, width_d=width_d, h0_d=h0_d, gamma=gamma, gamma_h=gamma_h,
                       frequency=frequency, mu_pw=mu_pw, e=e, lateral=lateral, seed=seed,
                       settle=settle)
    d = scene.d_mean
    out_dir = RAW / mode
    out_dir.mkdir(parents=True, exist_ok=True)
    stem = stem_of(point)
    sim = dem.Simulation(scene, samples_per_cycle=spc)
    sim.settle()
    pos = fl.container_frame(sim.positions, sim.base_offset, scene.width, scene.periodic)
    top = float(np.max(pos[:, 1] + sim.radii))
    height = max(2.0 * top, top + 20 * d)
    ltv = fl.LongTermVelocity.for_simulation(sim, phase=0.0, start_cycle=start,
                                             block_cycles=block, height=height)
    surf = fl.SurfaceProfile.for_simulation(sim, phases=(0.0,), start_cycle=start, height=height)
    observers = [ltv, surf]
    pv = None
    if record == "forces":
        phases = sorted({TWO_PI * round(p * spc) / spc for p in PHASES_5_17})
        pv = fl.PhaseVelocity.for_simulation(sim, phases=phases, reference="com",
                                             start_cycle=start, height=height)
        observers.append(pv)
    res = sim.run(cycles, observers=observers, progress=False)
    field, blocks, profile = ltv.dataset(), ltv.blocks(), surf.dataset()
    files = {"ltv_file": f"{stem}_ltv.nc", "blocks_file": f"{stem}_blocks.nc",
             "surface_file": f"{stem}_surface.nc", "snapshot_file": f"{stem}_snapshot.npz",
             "scene_file": f"{stem}_scene.toml"}
    fl.save_field(field, out_dir / files["ltv_file"])
    fl.save_field(blocks, out_dir / files["blocks_file"])
    fl.save_field(profile, out_dir / files["surface_file"])
    sim.snapshot(out_dir / files["snapshot_file"])
    scene.to_toml(out_dir / files["scene_file"])

    wc = fl.wall_convection(field, blocks=blocks)
    cells = cv.convection_cells(field, blocks=blocks)
    row = {"n_particles": scene.n_particles, "d_mean": d, "n_cycles": int(field.n_cycles),
           "n_blocks": int(blocks.sizes["block"]),
           "dy_w_d": wc.dy_w / d, "dy_w_err_d": wc.error / d, "n_wall_cells": wc.n_cells}
    for q, (name, scale) in {"h": ("h_d", d), "w": ("w_d", d), "w_jd": ("w_jd", 1.0),
                             "j_d": ("j_d_d", 1.0 / d)}.items():
        row[name], row[name + "_err"], row[name + "_spread"] = _side_mean(cells, q, scale)
    for side in ("left", "right"):
        r = cells.loc[side]
        row[f"found_{side}"] = bool(r.found)
        row[f"h_{side}_d"] = float(r.h) / d
        row[f"w_{side}_d"] = float(r.w) / d
        row[f"w_jd_{side}"] = float(r.w_jd)
        row[f"x_centre_{side}_d"] = float(r.x_centre) / d
    mnd = fl.mound(profile)
    row.update(mound_d=mnd["height"] / d, mound_err_d=mnd["stderr"] / d,
               mound_scatter_d=mnd["scatter"] / d, mound_detected=mnd["detected"])
    tilt = cv.heap_tilt(profile)
    row.update(tilt_d=tilt["drop"] / d, tilt_err_d=tilt["stderr"] / d,
               tilt_scatter_d=tilt["scatter"] / d)
    if record == "forces":
        probes = res.probes
        files["probes_file"] = f"{stem}_probes.parquet"
        probes.to_parquet(out_dir / files["probes_file"], index=False)
        weight = float(sim.masses.sum()) * scene.gravity
        bins = spc // 2 if spc % 2 == 0 else spc
        counts = [c for c in cv.COUNT_COLUMNS if c in probes] + ["com_height"]
        table = cv.wall_shear_by_phase(probes, weight, bins=bins, walls=sim.walls,
                                       start_cycle=start, counts=counts)
        files["forces_file"] = f"{stem}_forces.csv"
        table.to_csv(out_dir / files["forces_file"], index=False)
        row.update({f"impulse_{k}": v for k, v in table.attrs["impulse"].items()})
        files["phase_file"] = f"{stem}_phase.nc"
        fl.save_field(pv.dataset(), out_dir / files["phase_file"])
    row.update({k: f"{mode}/{v}" for k, v in files.items()})
    row.update(run_seconds=res.seconds, wall_seconds=time.perf_counter() - t0,
               particle_steps=res.steps * scene.n_particles, steps_per_cycle=res.steps / cycles,
               max_overlap=res.max_overlap, trustworthy=res.trustworthy,
               flags="; ".join(res.flags))
    return row


# --------------------------------------------------------------------------- the studies
def _pt(mode, run, **kw):
    p = dict(mode=mode, preset="table_5_2", width_d=50, h0_d=20, gamma=1.6, gamma_h=0.0,
             frequency=20.0, mu_pw=1.0, e=0.8, lateral="walls", seed=0, spc=20, record="fields")
    p.update(run)
    p.update(kw)
    return p


def studies(mode: str) -> dict:
    """``{study: [points]}`` of one mode (``"quick"`` or ``"full"``)."""
    if mode not in ("quick", "full"):
        raise ValueError(f"mode must be 'quick' or 'full', got {mode!r}")
    q = mode == "quick"
    # cycles run, first recorded cycle, block length, settling time [s]
    # the Table 5.2 studies run as long as the onset points (60 cycles, 40 averaged in 5
    # blocks of 8) so that the points of the same bed are shared: the base bed and the
    # Gamma points of figs 5.10-5.11 are onset points
    run = (dict(cycles=25, start=5, block=5, settle=0.15) if q else
           dict(cycles=60, start=20, block=8, settle=0.3))
    onset_run = run
    base = dict(width_d=16, h0_d=10) if q else dict(width_d=50, h0_d=20)
    S = {}
    S["fig_5_1"] = [_pt(mode, dict(cycles=50, start=10, block=10, settle=0.15) if q else
                        dict(cycles=421, start=21, block=25, settle=0.3),
                        width_d=40 if q else 100, h0_d=8 if q else 20, gamma=1.5)]
    r53 = (dict(cycles=40, start=10, block=6, settle=0.15) if q else
           dict(cycles=100, start=50, block=10, settle=0.3))
    S["fig_5_3"] = [_pt(mode, r53, preset="table_5_1", width_d=40 if q else 100,
                        h0_d=6 if q else 10, gamma=1.5, gamma_h=gh) for gh in (0.3, 0.0)]
    S["fig_5_4"] = [_pt(mode, dict(cycles=40, start=8, block=8, settle=0.15) if q else
                        dict(cycles=160, start=30, block=13, settle=0.3),
                        width_d=16 if q else 50, h0_d=24 if q else 75, gamma=1.6)]
    gammas = [0.8, 1.2, 1.6, 2.0] if q else [0.8, 0.9, 1.0, 1.1, 1.2, 1.4, 1.6, 1.8, 2.0]
    seeds = [0]
    # periodic sides at fewer Gamma: they cost twice as much per step, and Delta y_w ~ 0 there
    periodic_gammas = gammas if q else [0.8, 1.2, 1.6, 2.0]
    S["onset"] = [_pt(mode, onset_run, gamma=g, lateral=lat, seed=s,
                      **(dict(width_d=15, h0_d=10) if q else base))
                  for lat in ("walls", "periodic")
                  for g in (gammas if lat == "walls" else periodic_gammas) for s in seeds]
    if not q:
        S["onset_3_1"] = [_pt(mode, onset_run, preset="table_3_1", width_d=100, h0_d=20,
                              gamma=g, lateral=lat, mu_pw=0.1)
                          for lat in ("walls", "periodic") for g in gammas]
    widths, depths = ([10, 16, 24], [6, 10]) if q else ([20, 30, 50, 75, 100], [10, 20, 30])
    S["w_vs_W"] = [_pt(mode, run, width_d=w, h0_d=h) for h in depths for w in widths]
    S["h_vs_h0"] = [_pt(mode, run, width_d=base["width_d"], h0_d=h)
                    for h in ([6, 10, 16] if q else [10, 20, 30, 50, 75])]
    aw = [_pt(mode, run, gamma=g, **base) for g in ([1.2, 1.6, 2.0] if q else
                                                      [1.2, 1.4, 1.6, 1.8, 2.0])]
    if not q:
        aw += [_pt(mode, run, frequency=f, **base) for f in (15.0, 25.0)]
    S["vs_aw"] = aw
    S["vs_mu_pw"] = [_pt(mode, run, mu_pw=m, **base)
                     for m in ([0.1, 0.4, 1.0] if q else [0.1, 0.3, 0.5, 1.0])]
    S["vs_e"] = [_pt(mode, run, e=x, **base)
                 for x in ([0.5, 0.8, 0.9] if q else [0.5, 0.7, 0.8, 0.9, 0.95])]
    S["periodic"] = [_pt(mode, run, lateral=lat, **base) for lat in ("walls", "periodic")]
    S["forces"] = [_pt(mode, dict(cycles=30, start=6, block=6, settle=0.15) if q else
                       dict(cycles=120, start=20, block=10, settle=0.3),
                       spc=100 if q else 200, record="forces", **base)]
    return S


def all_points(mode: str, only=None) -> list:
    """The distinct points of the studies (all, or those named in ``only``)."""
    S = studies(mode)
    if only:
        unknown = set(only) - set(S)
        if unknown:
            raise ValueError(f"only must name studies of {list(S)}, got {sorted(unknown)}")
    seen, pts = set(), []
    for name, ps in S.items():
        if only and name not in only:
            continue
        for p in ps:
            k = point_key(p)
            if k not in seen:
                seen.add(k)
                pts.append(p)
    return pts


def particle_cycles(p: dict) -> float:
    """Cost of a point in particle-cycles at 20 Hz (steps per cycle scale as
    1/(f dt); settling counted as its cycles)."""
    sc = make_scene(**{k: p[k] for k in ("preset", "width_d", "h0_d", "gamma", "gamma_h",
                                          "frequency", "mu_pw", "e", "lateral", "seed",
                                          "settle")})
    ref = 1.0 / (20.0 * dem.Scene.preset("table_5_2").time_step())
    steps = 1.0 / (sc.frequency * sc.time_step())
    return sc.n_particles * (p["cycles"] + p["settle"] * sc.frequency) * steps / ref


# --------------------------------------------------------------------------- packing
#: what each study's figures read back, packed into one netCDF per study (the
#: other studies' numbers are all in the runs table)
PACKED = {"fig_5_1": ("ltv", "surface", "snapshot"),
          "fig_5_3": ("ltv", "surface", "snapshot"),
          "fig_5_4": ("ltv", "blocks", "surface"),
          "forces": ("ltv", "forces", "phase")}
_PART_FILE = {"ltv": "ltv_file", "blocks": "blocks_file", "surface": "surface_file",
              "snapshot": "snapshot_file", "forces": "forces_file", "phase": "phase_file"}


def packed_dir(mode: str) -> pathlib.Path:
    """Where a mode's packed files go: ``figures/data/ch5/full/`` (committed)
    for the thesis-sized runs, the git-ignored ``figures/out/ch5/packed/<mode>/``
    for the quick and test modes."""
    return DATA / mode if mode == "full" else RAW / "packed" / mode


def packed_path(mode: str, study: str) -> pathlib.Path:
    """The packed netCDF of one study's fields."""
    return packed_dir(mode) / f"{study}.nc"


def packed_table_path(mode: str) -> pathlib.Path:
    """The packed copy of the sweep table (every run's scalars)."""
    return packed_dir(mode) / "runs.parquet"


def _snapshot_dataset(path) -> xr.Dataset:
    with np.load(path, allow_pickle=False) as z:
        d = {k: z[k] for k in z.files}
    ds = xr.Dataset({
        "pos": (("particle", "xy"), d["pos"]), "vel": (("particle", "xy"), d["vel"]),
        "omega": ("particle", d["omega"]), "radius": ("particle", d["radius"]),
        "mass": ("particle", d["mass"]), "base_offset": ("xy", d["base_offset"]),
        "wall_a": (("wall", "xy"), d["wall_a"]), "wall_b": (("wall", "xy"), d["wall_b"]),
        "wall_kind": ("wall", d["wall_kind"].astype(np.int32))})
    ds.attrs = {k: float(d[k]) for k in ("t", "cycle", "phase", "floor_y", "width")}
    ds.attrs["periodic"] = int(bool(d["periodic"]))
    ds.attrs["wall_names"] = [str(n) for n in d["wall_names"]]
    return ds


def snapshot_dict(ds) -> dict:
    """The snapshot arrays of :func:`dem.export.read_snapshot` from a packed snapshot."""
    out = {k: ds[k].values for k in ds.data_vars}
    out.update({k: np.float64(ds.attrs[k]) for k in ("t", "cycle", "phase", "floor_y", "width")})
    out["periodic"] = bool(ds.attrs["periodic"])
    out["wall_names"] = np.array(ds.attrs["wall_names"])
    out["wall_kind"] = out["wall_kind"].astype(np.int64)
    return out


def _part_dataset(row, part: str):
    """One stored part of a run as a Dataset (None if the run has none)."""
    col = _PART_FILE[part]
    name = row.get(col)
    if not isinstance(name, str) or not (RAW / name).exists():
        return None
    path = RAW / name
    if part == "snapshot":
        return _snapshot_dataset(path)
    if part == "forces":
        t = pd.read_csv(path)
        ds = xr.Dataset.from_dataframe(t.rename_axis("bin"))
        ds["in_flight"] = ds.in_flight.astype(np.int8)
        return ds
    ds = fl.load_field(path)
    if part == "blocks":       # the block-replicate fits of fig 5.5 read v and the occupancy
        ds = ds[[v for v in BLOCK_VARIABLES if v in ds.data_vars]]
    return ds


#: what :func:`pack` keeps of the cycle blocks (vertical_profile per block)
BLOCK_VARIABLES = ("v", "occupied", "n_cycles", "first_cycle", "last_cycle")


def pack(mode: str, studies_: dict | None = None) -> list:
    """Write the committed files of one mode from the raw runs: the sweep
    table (``runs.parquet``) and, per study of :data:`PACKED`, one netCDF
    holding each run's parts with variables and dimensions prefixed
    ``p<k>__<part>__`` (netCDF3 has no groups) and the parts' attributes as
    JSON; float fields stored as float32. ``studies_``: the study points
    (default :func:`studies` of the mode). Returns the paths written."""
    import json

    src = table_path(mode)
    if not src.exists():
        raise SystemExit(f"{src} not found: run the sweep first")
    table = pd.read_parquet(src)
    ok = table[table.error.isna()].set_index("point_key", drop=False)
    packed_dir(mode).mkdir(parents=True, exist_ok=True)
    out = [packed_table_path(mode)]
    table.to_parquet(out[0], index=False)
    for study, parts in PACKED.items():
        keys = [point_key(p) for p in (studies_ or studies(mode)).get(study, [])]
        keys = [k for k in keys if k in ok.index]
        if not keys:
            continue
        pk = xr.Dataset()
        attrs = {}
        for k, key in enumerate(keys):
            row = ok.loc[key]
            attrs[f"p{k}__point_key"] = key
            for part in parts:
                ds = _part_dataset(row, part)
                if ds is None:
                    continue
                pre = f"p{k}__{part}__"
                names = set(ds.variables) | set(ds.dims)
                ds = ds.rename({n: pre + str(n) for n in names})
                for v in ds.data_vars:
                    if ds[v].dtype == np.float64 and ds[v].size > 64:
                        ds[v] = ds[v].astype(np.float32)
                attrs[pre + "attrs"] = json.dumps(ds.attrs, default=float)
                pk = pk.merge(ds.drop_attrs() if hasattr(ds, "drop_attrs") else
                              ds.assign_attrs({}), combine_attrs="override")
        pk.attrs = {"study": study, "sweep_mode": mode, "n_runs": len(keys), **attrs}
        path = packed_path(mode, study)
        pk.to_netcdf(path, engine="scipy")
        out.append(path)
    return out


def load_packed(mode: str, study: str) -> dict:
    """``{point_key: {part: Dataset}}`` from a study's packed netCDF (the
    inverse of :func:`pack`; attributes and dtypes of the fields restored,
    floats as float64)."""
    import json

    path = packed_path(mode, study)
    if not path.exists():
        return {}
    pk = xr.load_dataset(path, engine="scipy")
    out = {}
    k = 0
    while f"p{k}__point_key" in pk.attrs:
        key = pk.attrs[f"p{k}__point_key"]
        out[key] = {}
        for part in PACKED[study]:
            pre = f"p{k}__{part}__"
            if pre + "attrs" not in pk.attrs:
                continue
            names = [v for v in pk.variables if str(v).startswith(pre)]
            ds = pk[[v for v in names if v in pk.data_vars]]
            ds = ds.rename({n: n[len(pre):] for n in set(ds.variables) | set(ds.dims)})
            for v in ds.data_vars:
                if ds[v].dtype == np.float32:
                    ds[v] = ds[v].astype(np.float64)
            ds.attrs = json.loads(pk.attrs[pre + "attrs"])
            out[key][part] = ds
        k += 1
    return out


def table_path(mode: str) -> pathlib.Path:
    return RAW / mode / "runs.parquet"


def estimate(mode: str, workers: int) -> pd.DataFrame:
    """Particle-cycles and estimated wall time per study: at the idle rate and
    at the rate measured in this mode's table (if it exists)."""
    measured = None
    path = table_path(mode)
    if path.exists():
        t = pd.read_parquet(path)
        t = t[t.error.isna()]
        if len(t):
            pc = sum(particle_cycles({k: r[k] for k in POINT_KEYS}) for _, r in t.iterrows())
            measured = pc / float(t.wall_seconds.sum())
    rows = []
    for name, ps in studies(mode).items():
        pc = sum(particle_cycles(p) for p in ps)
        big = max(particle_cycles(p) for p in ps)
        idle = max(pc / (IDLE_RATE * workers), big / IDLE_RATE)
        rows.append({"study": name, "points": len(ps), "particle_cycles": pc,
                     "minutes_at_790": idle / 60,
                     "measured_rate_minutes": (max(pc / (measured * workers), big / measured) / 60
                                               if measured else math.nan)})
    pts = all_points(mode)
    pc = sum(particle_cycles(p) for p in pts)
    big = max(particle_cycles(p) for p in pts)
    idle = max(pc / (IDLE_RATE * workers), big / IDLE_RATE)
    rows.append({"study": "all (distinct points)", "points": len(pts), "particle_cycles": pc,
                 "minutes_at_790": idle / 60,
                 "measured_rate_minutes": (max(pc / (measured * workers), big / measured) / 60
                                           if measured else math.nan)})
    df = pd.DataFrame(rows)
    df.attrs["measured_rate"] = measured
    return df


def run(mode: str, *, workers: int = 1, threads: int = 1, only=None) -> pd.DataFrame:
    """Run (or resume) the sweep of one mode; returns the table of its points."""
    sys.path.insert(0, str(HERE))
    import ch5_sweep                      # workers import the point function by module name
    pts = all_points(mode, only)
    (RAW / mode).mkdir(parents=True, exist_ok=True)
    t = time.perf_counter()
    table = dem.run_sweep(ch5_sweep.run_point, pts, table_path(mode), workers=workers,
                          threads=threads)
    bad = table[table.error.notna()]
    print(f"{mode}: {len(table)} points, {len(bad)} failed, {time.perf_counter() - t:.0f} s")
    for _, r in bad.iterrows():
        print("  failed:", r.point_key, r.error)
    return table


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="tiny beds, few cycles (~9 min)")
    ap.add_argument("--workers", type=int, default=None,
                    help="sweep processes (default: 1 quick, 2 full)")
    ap.add_argument("--threads", type=int, default=1, help="numba threads per worker")
    ap.add_argument("--only", nargs="+", help="run only these studies")
    ap.add_argument("--estimate", action="store_true", help="print the cost estimate and exit")
    ap.add_argument("--pack", action="store_true",
                    help="only pack the stored runs into figures/data/ch5/<mode>/ and exit")
    a = ap.parse_args(argv)
    mode = "quick" if a.quick else "full"
    workers = a.workers or (1 if a.quick else 2)
    if a.pack:
        for path in pack(mode):
            print("packed", path.relative_to(HERE.parent))
        return
    if a.estimate:
        df = estimate(mode, workers)
        print(df.to_string(index=False, float_format=lambda v: f"{v:.3g}"))
        tot = df.iloc[-1]
        print(f"total: {tot.minutes_at_790:.0f} min on {workers} worker(s) at {IDLE_RATE:g} "
              "particle-cycles/s each"
              + (f", {tot.measured_rate_minutes:.0f} min at the rate measured in this mode's runs "
                 f"({df.attrs['measured_rate']:.0f} particle-cycles/s per worker)"
                 if df.attrs["measured_rate"] else ""))
        return
    run(mode, workers=workers, threads=a.threads, only=a.only)
    for path in pack(mode):
        print("packed", path.relative_to(HERE.parent))


if __name__ == "__main__":
    main()
