"""Side-wall convection (thesis ch. 5): the convection cells, the fits (5.1)/(5.2)
of the vertical long-term velocity, the cell height h, the boundary layer width
w and the flow w j_d against W, h0, a omega, mu_pw and e, the onset of Delta y_w
(3.3), the asymmetric heap (fig 5.3) and the wall forces and collisions by
phase (figs 5.14-5.17)::

    scene = dem.Scene.preset("table_5_2")                   # W/d = 50, h0/d = 20, Gamma = 1.6
    study = dem.studies.Convection(scene, sweep="width", widths=[20, 50, 100],
                                   depths=[10, 20], cycles=60, transient=20)
    print(study.estimate())
    result = study.run(store="runs/ch5", workers=2)
    result.summary()       # the trend dw/dW with its error, beside fig 5.8's verdict
    result.plot()

One class for every sub-study: the plan is the product of the swept values
(``gammas``, ``widths``, ``depths``, ``frequencies``, ``mu_pw``,
``restitution``, ``gammas_h``, ``laterals``, ``seeds``), and ``sweep`` names
the question its summary answers beside the thesis (:data:`SWEEPS`), since the
runs of every sub-study are the same kind of run (one bed, its long-term
velocity, surface profile and, with ``record="forces"``, its wall forces by
phase) and only the reading differs.

Each run (:func:`run_point`) keeps its scalars in the table (Delta y_w, h, w,
j_d, w j_d with cycle-block errors, the cells of both walls, the fits (5.1) and
(5.2), mound and heap tilt, wall impulses) and its series in the store
(``series/<key>.nc``: the long-term velocity and its cycle blocks, the surface
profile, the last snapshot, and for the force runs the wall forces binned by
phase and the phase velocities of fig 5.17), so that the figures and the
summary are drawn again, and thresholds re-applied, without rerunning.
"""
from __future__ import annotations

import dataclasses
import functools
import json
import math
import pathlib
import tempfile
import time

import numpy as np
import pandas as pd

from bounceball.validation import check_bool, check_int, check_real

from ..io.sweep import point_key
from ..scene import PRESETS, Scene
from .base import CONTEXT, Plan, Study, StudyResult, run_store, run_store_table, series_path

__all__ = ["Convection", "ConvectionResult", "collect_studies", "store_seeds", "run_point",
           "bed_scene", "write_run_series", "read_run_series", "compact_run_series", "SWEEPS",
           "PARTS", "PHASES_5_17", "COMPACT_BLOCK_VARIABLES"]

TWO_PI = 2 * math.pi
#: fig 5.17 phases / 2 pi (thesis)
PHASES_5_17 = (0.16, 0.40, 0.60, 0.72, 0.74, 0.76)
#: what the summary of each ``sweep`` reads, with the thesis figures it stands beside
SWEEPS = {
    "cells": "figs 5.1-5.2: the mound, Delta y_w and the two cells of one bed",
    "heap": "fig 5.3: the heap of a vertical + horizontal drive (sweep gammas_h)",
    "profile": "figs 5.4-5.7: two cells, the fits (5.1)/(5.2), u(y) and the centreline v(y)",
    "onset": "ch. 3.2: Delta y_w against Gamma, walls and periodic sides (sweep gammas, laterals)",
    "width": "fig 5.8: w against W/d for several h0/d (sweep widths, depths)",
    "depth": "fig 5.9: h against h0/d (sweep depths)",
    "drive": "figs 5.10-5.11: h and w j_d against a omega / sqrt(g d) (gammas, frequencies)",
    "wall_friction": "fig 5.12: w j_d against mu_pw (sweep mu_pw)",
    "restitution": "fig 5.13: w j_d against e = e_pp = e_pw (sweep restitution)",
    "periodic": "ch. 5.2: j_d = 0 with periodic sides (sweep laterals)",
    "forces": "figs 5.14-5.17: wall forces and wall collisions by phase (record='forces')",
}
RECORDS = ("fields", "forces")
#: the parts of a run's series file (forces and phase only in force runs)
PARTS = ("ltv", "blocks", "surface", "snapshot", "forces", "phase")


# --------------------------------------------------------------------------- one run
def bed_scene(base: Scene, *, width_d: float, h0_d: float, gamma: float, gamma_h: float,
              frequency: float, mu_pw: float, e: float | None, lateral: str,
              seed: int) -> Scene:
    """The bed of one run: a thesis bed resized with :meth:`dem.Scene.preset`
    (``N = (W/d)(h0/d)`` discs, the thesis's rule), keeping every field in which
    ``base`` differs from its preset; a bed of your own only at its own size.
    ``e`` sets e_pp = e_pw (None: the scene's own)."""
    over = dict(gamma=gamma, gamma_h=gamma_h, frequency=frequency, mu_pw=mu_pw,
                lateral=lateral, seed=seed)
    if e is not None:
        over.update(e_pp=e, e_pw=e)
    if base.name in PRESETS:
        ref = Scene.preset(base.name)
        keep = {f.name: getattr(base, f.name) for f in dataclasses.fields(Scene)
                if f.name not in ("width", "n_particles", "name", "source")
                and getattr(base, f.name) != getattr(ref, f.name)}
        return Scene.preset(base.name, width_d=width_d, h0_d=h0_d, **{**keep, **over})
    if not (math.isclose(width_d, _width_d(base), rel_tol=1e-9)
            and math.isclose(h0_d, _h0_d(base), rel_tol=1e-9)):
        raise ValueError(f"widths and depths other than the scene's own need a thesis bed "
                         f"(a scene of dem.Scene.preset, one of {list(PRESETS)}), got the "
                         f"scene {base.name!r}")
    return base.replace(**over)


def _width_d(scene: Scene) -> float:
    return round(scene.width / scene.d_mean, 9)


def _h0_d(scene: Scene) -> float:
    return round(scene.n_particles / (scene.width / scene.d_mean), 9)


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


def run_point(*, scene: str, width_d: float, h0_d: float, gamma: float, gamma_h: float,
              frequency: float, mu_pw: float, e: float | None = None, lateral: str, seed: int,
              cycles: int, transient: int, block_cycles: int, samples_per_cycle: int,
              record: str, series: str | None = None) -> dict:
    """One convection run (a :func:`dem.run_sweep` worker): the bed of
    :func:`bed_scene` settled, then ``cycles`` cycles, the fields recorded after
    ``transient`` in blocks of ``block_cycles`` cycles.

    Returns the chapter-5 scalars: Delta y_w (3.3), h, w, w j_d, j_d (mean of
    the two cells, block error, half spread; lengths in mean diameters d,
    suffix ``_d``; flows in particles per cycle), each cell's h, w, w j_d and
    centre, the fits (5.1) and (5.2) through the vertical profile at the mean
    cell height (``fit_cosh_v_c_d`` ...: Jacobian errors), mound and heap tilt;
    with ``record="forces"`` also the wall impulses in and out of flight
    (``impulse_*``). The series go to ``series`` (netCDF, :func:`write_run_series`).
    """
    from ..analysis import convection as cv
    from ..analysis import fields as fl
    from ..simulation import Simulation
    if record not in RECORDS:
        raise ValueError(f"record must be one of {list(RECORDS)}, got {record!r}")
    t0 = time.perf_counter()
    base = Scene.from_toml_text(scene)
    sc = bed_scene(base, width_d=width_d, h0_d=h0_d, gamma=gamma, gamma_h=gamma_h,
                   frequency=frequency, mu_pw=mu_pw, e=e, lateral=lateral, seed=seed)
    d = sc.d_mean
    spc = samples_per_cycle
    sim = Simulation(sc, samples_per_cycle=spc)
    sim.settle()
    pos = fl.container_frame(sim.positions, sim.base_offset, sc.width, sc.periodic)
    top = float(np.max(pos[:, 1] + sim.radii))
    height = max(2.0 * top, top + 20 * d)
    ltv = fl.LongTermVelocity.for_simulation(sim, phase=0.0, start_cycle=transient,
                                             block_cycles=block_cycles, height=height)
    surf = fl.SurfaceProfile.for_simulation(sim, phases=(0.0,), start_cycle=transient,
                                            height=height)
    observers: list = [ltv, surf]
    pv = None
    if record == "forces":
        phases = sorted({TWO_PI * round(p * spc) / spc for p in PHASES_5_17})
        pv = fl.PhaseVelocity.for_simulation(sim, phases=phases, reference="com",
                                             start_cycle=transient, height=height)
        observers.append(pv)
    res = sim.run(cycles, observers=observers, progress=False)
    field, blocks, profile = ltv.dataset(), ltv.blocks(), surf.dataset()
    parts: dict = {"ltv": field, "blocks": blocks, "surface": profile}
    with tempfile.TemporaryDirectory() as tmp:
        parts["snapshot"] = _snapshot_dataset(sim.snapshot(pathlib.Path(tmp) / "last.npz"))

    wc = fl.wall_convection(field, blocks=blocks)
    cells = cv.convection_cells(field, blocks=blocks)
    row = {"preset": sc.name, "n_particles": sc.n_particles, "d_mean": d,
           "n_cycles": int(field.n_cycles), "n_blocks": int(blocks.sizes["block"]),
           "dy_w_d": wc.dy_w / d,
           "dy_w_err_d": math.nan if wc.error is None else wc.error / d,
           "n_wall_cells": wc.n_cells}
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
    row.update(_fit_columns(field, cells, d))
    mnd = fl.mound(profile)
    row.update(mound_d=mnd["height"] / d, mound_err_d=mnd["stderr"] / d,
               mound_scatter_d=mnd["scatter"] / d, mound_detected=mnd["detected"])
    tilt = cv.heap_tilt(profile)
    row.update(tilt_d=tilt["drop"] / d, tilt_err_d=tilt["stderr"] / d,
               tilt_scatter_d=tilt["scatter"] / d)
    if record == "forces":
        probes = res.probes
        weight = float(sim.masses.sum()) * sc.gravity
        bins = spc // 2 if spc % 2 == 0 else spc
        counts = [c for c in cv.COUNT_COLUMNS if c in probes] + ["com_height"]
        table = cv.wall_shear_by_phase(probes, weight, bins=bins, walls=sim.walls,
                                       start_cycle=transient, counts=counts)
        row.update({f"impulse_{k}": v for k, v in table.attrs["impulse"].items()})
        parts["forces"] = _forces_dataset(table)
        assert pv is not None
        parts["phase"] = pv.dataset()
    if series is not None:
        write_run_series(series, parts, point_key=None)
        row["series_written"] = True
    row.update(run_seconds=res.seconds, wall_seconds=time.perf_counter() - t0,
               particle_steps=res.steps * sc.n_particles, steps_per_cycle=res.steps / cycles,
               max_overlap=res.max_overlap, trustworthy=res.trustworthy,
               flags="; ".join(res.flags))
    return row


def _fit_columns(field, cells, d: float) -> dict:
    """(5.1) and (5.2) through the vertical profile at the mean cell height."""
    from ..analysis import convection as cv
    out: dict = {}
    for model in ("cosh", "bessel"):
        for k in ("v_c", "B", "x_c", "rms"):
            out[f"fit_{model}_{k}_d"] = math.nan
            if k != "rms":
                out[f"fit_{model}_{k}_err_d"] = math.nan
    if not cells.found.any():
        return out
    h = float(cells.h[cells.found].mean())
    for model in ("cosh", "bessel"):
        try:
            f = cv.fit_vertical_profile(field, h, model=model)
        except ValueError:          # too few occupied columns at h for a fit
            continue
        for k in ("v_c", "B", "x_c"):
            out[f"fit_{model}_{k}_d"] = float(getattr(f, k)) / d
            out[f"fit_{model}_{k}_err_d"] = float(f.errors[k]) / d
        out[f"fit_{model}_rms_d"] = float(f.rms) / d
    return out


# --------------------------------------------------------------------------- series files
def _snapshot_dataset(path):
    import xarray as xr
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


def _snapshot_dict(ds) -> dict:
    """The arrays of :func:`dem.export.read_snapshot` from a stored snapshot."""
    out = {k: ds[k].values for k in ds.data_vars}
    out.update({k: np.float64(ds.attrs[k]) for k in ("t", "cycle", "phase", "floor_y", "width")})
    out["periodic"] = bool(ds.attrs["periodic"])
    out["wall_names"] = np.array(ds.attrs["wall_names"])
    out["wall_kind"] = out["wall_kind"].astype(np.int64)
    return out


def _forces_dataset(table: pd.DataFrame):
    import xarray as xr
    ds = xr.Dataset.from_dataframe(table.reset_index(drop=True).rename_axis("bin"))
    ds["in_flight"] = ds.in_flight.astype(np.int8)
    return ds


def write_run_series(path, parts: dict, **attrs) -> None:
    """The series of one run in one netCDF file (netCDF3, no groups): each
    part's variables and dimensions prefixed ``<part>__``, its attributes as
    JSON in ``<part>__attrs``; :func:`read_run_series` splits them again."""
    import xarray as xr
    out = xr.Dataset()
    meta = {k: v for k, v in attrs.items() if v is not None}
    for part, ds in parts.items():
        if part not in PARTS:
            raise ValueError(f"parts must be named from {list(PARTS)}, got {part!r}")
        pre = f"{part}__"
        ds = ds.rename({n: pre + str(n) for n in set(ds.variables) | set(ds.dims)})
        meta[pre + "attrs"] = json.dumps(ds.attrs, default=float)
        out = out.merge(ds.assign_attrs({}), combine_attrs="override")
    out.attrs = meta
    out.to_netcdf(path, engine="scipy")


def read_run_series(path) -> dict:
    """``{part: Dataset}`` of :func:`write_run_series` (attributes restored,
    float32 arrays as float64)."""
    import xarray as xr
    f = xr.load_dataset(path, engine="scipy")
    out = {}
    for part in PARTS:
        pre = f"{part}__"
        if pre + "attrs" not in f.attrs:
            continue
        names = [v for v in f.variables if str(v).startswith(pre)]
        ds = f[[v for v in names if v in f.data_vars]]
        ds = ds.rename({n: str(n)[len(pre):] for n in set(ds.variables) | set(ds.dims)})
        for v in ds.data_vars:
            if ds[v].dtype == np.float32:
                ds[v] = ds[v].astype(np.float64)
        ds.attrs = json.loads(f.attrs[pre + "attrs"])
        out[part] = ds
    return out


#: The cycle-block variables :func:`compact_run_series` keeps: v (the block
#: errors of figs 5.4-5.7's fits and centreline) and the blocks' bookkeeping.
COMPACT_BLOCK_VARIABLES = ("v", "occupied", "n_cycles", "first_cycle", "last_cycle")


def compact_run_series(path, *, parts=("ltv", "blocks", "surface"),
                       block_variables=COMPACT_BLOCK_VARIABLES) -> int:
    """Rewrite one run's series file (:func:`write_run_series`) as the committed
    chapter-5 store keeps its series: only ``parts``, the cycle blocks only
    ``block_variables``, and every float64 field (not coordinate) of 1000 values
    or more stored as float32 (:func:`read_run_series` reads it back as float64). What the chapter-5
    numbers and figures read of a fields run survives, at about an eighth of the
    size; the u blocks go, so fig 5.6's errors of u come from its per-cycle
    scatter as for the store's other runs. Returns the new size in bytes."""
    import os

    import xarray as xr
    parts = list(parts)
    for p in parts:
        if p not in PARTS:
            raise ValueError(f"parts must be named from {list(PARTS)}, got {p!r}")
    block_variables = list(block_variables)
    path = str(path)
    if not os.path.exists(path):
        raise ValueError(f"path {path!r} does not exist")
    old = read_run_series(path)
    with xr.open_dataset(path, engine="scipy") as f:
        attrs = {k: v for k, v in f.attrs.items() if not str(k).endswith("__attrs")}
        floats = {str(v).split("__", 1)[0] + "/" + str(v).split("__", 1)[1]
                  for v in f.data_vars if f[v].dtype == np.float64 and f[v].size >= 1000}
    keep = {}
    for part in parts:
        if part not in old:
            continue
        ds = old[part]
        if part == "blocks":
            missing = [v for v in block_variables if v not in ds.data_vars]
            if missing:
                raise ValueError(f"block_variables must name variables of the blocks, "
                                 f"missing {missing}")
            ds = ds[block_variables]
        for v in ds.data_vars:
            if f"{part}/{v}" in floats:
                ds[v] = ds[v].astype(np.float32)
        keep[part] = ds
    tmp = path + ".compact.tmp"
    write_run_series(tmp, keep, **attrs)
    os.replace(tmp, path)
    return os.path.getsize(path)


# --------------------------------------------------------------------------- the study
def _values(name: str, values, default, check) -> list:
    if values is None:
        return [default]
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        values = [values]
    out = [check(name, v) for v in values]
    if not out:
        raise ValueError(f"{name} must not be empty")
    if len(set(map(repr, out))) != len(out):
        raise ValueError(f"{name} must not repeat a value, got {list(values)!r}")
    return out


class Convection(Study):
    """The plan of a chapter-5 study: the product of the swept values, one run
    of ``cycles`` cycles each (fields recorded after ``transient``, in blocks
    of ``block_cycles`` for the errors).

    Parameters
    ----------
    scene : dem.Scene
        The bed; widths or depths other than its own need a thesis bed
        (``dem.Scene.preset("table_5_2")``, ``"table_5_1"`` for fig 5.3 ...),
        resized with :meth:`dem.Scene.preset` (N = (W/d)(h0/d)).
    sweep : str
        What the summary reads and which thesis figure it stands beside
        (:data:`SWEEPS`): ``cells``, ``heap``, ``profile``, ``onset``,
        ``width``, ``depth``, ``drive``, ``wall_friction``, ``restitution``,
        ``periodic`` or ``forces``.
    gammas, widths, depths, frequencies, mu_pw, restitution, gammas_h : sequence of float
        Gamma, W/d, h0/d, f [Hz], the particle-wall friction, e = e_pp = e_pw
        and the horizontal Gamma_h (each default: the scene's own).
    laterals : sequence of str
        ``"walls"`` and/or ``"periodic"`` side boundaries (default: the scene's).
    seeds : sequence of int
    cycles, transient, block_cycles : int
        Cycles per run, the first cycles left out, the cycle-block length
        (at least two blocks must fit after the transient).
    samples_per_cycle : int
        Samples a cycle (the wall forces are binned in half as many phases).
    record : str
        ``"fields"``, or ``"forces"``: also the wall forces and collisions by
        phase and the fig 5.17 phase velocities.
    """

    kind = "convection"

    def __init__(self, scene: Scene, *, sweep: str = "cells", gammas=None, widths=None,
                 depths=None, frequencies=None, mu_pw=None, restitution=None, gammas_h=None,
                 laterals=None, seeds=(0,), cycles: int = 60, transient: int = 20,
                 block_cycles: int = 8, samples_per_cycle: int = 20, record: str = "fields"):
        if not isinstance(scene, Scene):
            raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")
        self._check_sweep(scene, [scene.gamma] if gammas is None else gammas, seeds)
        if len(set(self.gammas)) != len(self.gammas):
            raise ValueError(f"gammas must not repeat a value, got {self.gammas}")
        if sweep not in SWEEPS:
            raise ValueError(f"sweep must be one of {list(SWEEPS)}, got {sweep!r}")
        self.sweep = sweep
        pos = functools.partial(check_real, low=0.0, low_open=True)
        self.widths = _values("widths", widths, _width_d(scene),
                              lambda n, v: check_real(n, v, low=2.0, high=1e5))
        self.depths = _values("depths", depths, _h0_d(scene),
                              lambda n, v: check_real(n, v, low=0.5, high=1e5))
        self.frequencies = _values("frequencies", frequencies, scene.frequency,
                                   lambda n, v: pos(n, v, high=1e6))
        self.mu_pw = _values("mu_pw", mu_pw, scene.mu_pw,
                             lambda n, v: check_real(n, v, low=0.0, high=10.0))
        e0 = scene.e_pp if scene.e_pp == scene.e_pw else None
        self.restitution = _values("restitution", restitution, e0,
                                   lambda n, v: check_real(n, v, low=0.0, high=1.0,
                                                           low_open=True))
        self.gammas_h = _values("gammas_h", gammas_h, scene.gamma_h,
                                lambda n, v: check_real(n, v, low=0.0, high=100.0))
        self.laterals = _values("laterals", laterals, scene.lateral, _check_lateral)
        if self.widths != [_width_d(scene)] or self.depths != [_h0_d(scene)]:
            if scene.name not in PRESETS:
                raise ValueError(f"widths and depths other than the scene's own need a thesis "
                                 f"bed (dem.Scene.preset, one of {list(PRESETS)}), got the "
                                 f"scene {scene.name!r}")
        self.cycles = check_int("cycles", cycles, 3)
        self.transient = check_int("transient", transient, 0)
        self.block_cycles = check_int("block_cycles", block_cycles, 1)
        if self.cycles - self.transient < 2 * self.block_cycles:
            raise ValueError(f"transient must leave at least two blocks of block_cycles = "
                             f"{self.block_cycles} of cycles = {self.cycles}, got transient = "
                             f"{self.transient}")
        self.samples_per_cycle = check_int("samples_per_cycle", samples_per_cycle, 4)
        if record not in RECORDS:
            raise ValueError(f"record must be one of {list(RECORDS)}, got {record!r}")
        self.record = record

    def points(self, store=None) -> list:
        """The sweep points, in plan order (laterals, Gamma_h, depths, widths,
        Gamma, f, mu_pw, e, seeds); with ``series`` paths when ``store`` is given."""
        text = self.scene.to_toml()
        out = []
        for lat, gh, h0, w, g, f, mu, e, s in self.grid(
                self.laterals, self.gammas_h, self.depths, self.widths, self.gammas,
                self.frequencies, self.mu_pw, self.restitution, self.seeds):
            p = dict(scene=text, width_d=w, h0_d=h0, gamma=g, gamma_h=gh, frequency=f, mu_pw=mu,
                     e=e, lateral=lat, seed=s, cycles=self.cycles, transient=self.transient,
                     block_cycles=self.block_cycles, samples_per_cycle=self.samples_per_cycle,
                     record=self.record)
            if e is None:
                del p["e"]
            if store is not None:
                p["series"] = series_path(store, p)
            out.append(p)
        return out

    def plan(self, store=None) -> Plan:
        """The runs (points of :func:`run_point` for :func:`dem.run_sweep`).

        Each point names its series file in ``store`` (``series``), which is
        context, not identity (:data:`dem.studies.base.CONTEXT`): a store that
        moves keeps its runs.
        """
        folder = run_store(store)
        pts = self.points(None if folder is None else str(store))
        scenes = [bed_scene(self.scene, **{k: p.get(k) for k in (
            "width_d", "h0_d", "gamma", "gamma_h", "frequency", "mu_pw", "e", "lateral",
            "seed")}) for p in pts]
        return Plan(run_point, pts, scenes, [self.cycles] * len(pts), self.samples_per_cycle)

    def collect(self, store) -> "ConvectionResult":
        """The result of the runs already finished in ``store``, running none
        (the figures drawn again from a committed store); points not run are
        left out (``summary()["runs"]`` against ``planned``)."""
        path = pathlib.Path(store) / "runs.parquet"
        if not path.exists():
            raise ValueError(f"store: no sweep table {str(path)!r}; run the study first")
        t = pd.read_parquet(path)
        points = {point_key({k: v for k, v in p.items() if k not in CONTEXT}): p
                  for p in self.points(str(store))}
        done = t[t["error"].isna()] if "error" in t else t
        done = done.drop_duplicates("point_key").set_index("point_key", drop=False)
        have = [k for k in points if k in done.index]
        table = done.loc[have].reset_index(drop=True)
        if "series" in table:                   # the files where this store keeps them
            table["series"] = [points[k].get("series") for k in have]
        return self.result(table, self.params())

    rate = 1.4e7
    """Particle-steps per second of one thread for :meth:`estimate` without a
    store: the committed chapter-5 runs took 0.9e7-1.7e7 (median 1.5e7;
    ``figures/bench_estimate.json``): beds at Gamma below 2 touch the plate
    most of a cycle, and the fields cost."""
    settings = ("sweep", "widths", "depths", "frequencies", "mu_pw", "restitution", "gammas_h",
                "laterals", "cycles", "transient", "block_cycles", "samples_per_cycle", "record")

    def _params(self) -> dict:
        return {**super()._params(), "planned": len(self.points())}


def _check_lateral(name: str, v) -> str:
    if v not in ("walls", "periodic"):
        raise ValueError(f"{name} must hold 'walls' or 'periodic', got {v!r}")
    return str(v)


# --------------------------------------------------------------------------- the result
class ConvectionResult(StudyResult):
    """A chapter-5 study: ``table`` (one row per run: the swept values, the
    scalars of :func:`run_point`, ``series``, cost, ``error``), :meth:`part`
    (a run's stored series), :meth:`summary` (the sweep's numbers beside the
    thesis, :func:`dem.analysis.convection_thesis.numbers`), :meth:`plot`."""

    kind = "convection"

    @property
    def ok(self) -> pd.DataFrame:
        """The runs that finished without an error."""
        t = self.table
        return (t[t["error"].isna()] if "error" in t else t).reset_index(drop=True)

    @property
    def sweep(self) -> str:
        return str(self.params.get("sweep", "cells"))

    @property
    def thesis_scene(self) -> bool:
        """True for the thesis's beds of ch. 5 (Tables 5.1, 5.2, 3.1)."""
        return self.params.get("scene_name") in ("table_5_1", "table_5_2", "table_3_1")

    def part(self, row, name: str):
        """A stored part of a run (``ltv``, ``blocks``, ``surface``, ``phase``:
        Datasets; ``forces``: DataFrame; ``snapshot``: the dict of
        :func:`dem.export.read_snapshot`), or None when it was not stored."""
        if name not in PARTS:
            raise ValueError(f"name must be one of {list(PARTS)}, got {name!r}")
        path = row.get("series") if hasattr(row, "get") else None
        if not isinstance(path, str):
            return None
        p = pathlib.Path(path)
        ds = _read_cached(path, p.stat().st_mtime_ns if p.exists() else 0).get(name)
        if ds is None or name not in ("forces", "snapshot"):
            return ds
        if name == "snapshot":
            return _snapshot_dict(ds)
        t = ds.to_dataframe().reset_index(drop=True)
        t["in_flight"] = t.in_flight.astype(bool)
        return t

    @functools.cached_property
    def _cache(self) -> dict:
        return {}

    def numbers(self, *, block_fits: bool = True) -> list:
        """The sweep's numbers beside the thesis (records: item, quantity,
        thesis, dem, uncertainty, unit, seeds, n_cycles, verdict, note)."""
        block_fits = check_bool("block_fits", block_fits)
        key = ("numbers", block_fits)
        if key not in self._cache:
            from ..analysis.convection_thesis import numbers
            self._cache[key] = numbers(self, block_fits=block_fits)
        return self._cache[key]

    def trends(self) -> dict:
        """Slopes of h, w, w j_d and Delta y_w against every swept value with
        more than one value (seeds averaged, weighted by the errors)."""
        from ..analysis.convection_thesis import trends
        return trends(self)

    def summary(self, *, block_fits: bool = True) -> dict:
        """The sweep, the runs (planned, finished, failed), the trends against
        every swept value, and the sweep's numbers beside the thesis with a
        verdict (thesis columns empty when the scene is not a thesis bed)."""
        t = self.table
        return {"sweep": self.sweep, "planned": self.params.get("planned"),
                "runs": int(len(self.ok)),
                "failed": int(t["error"].notna().sum()) if "error" in t else 0,
                "trends": self.trends(), "numbers": self.numbers(block_fits=block_fits)}

    def plot(self, ax=None, *, quantity: str | None = None):
        """The sweep's picture in one Axes (:func:`dem.plot.plot_convection_study`)."""
        from ..plot.convection import plot_convection_study
        return plot_convection_study(self, ax, quantity=quantity)

    @classmethod
    def combine(cls, results) -> "ConvectionResult":
        """One result of several studies of the same sweep (e.g. walls at nine
        Gammas and periodic sides at four): tables joined, shared runs once."""
        results = list(results)
        if not results or not all(isinstance(r, cls) for r in results):
            raise TypeError("results must be a non-empty sequence of ConvectionResult")
        if len({r.sweep for r in results}) != 1:
            raise ValueError(f"results must share one sweep, got {[r.sweep for r in results]}")
        t = pd.concat([r.table for r in results], ignore_index=True)
        if "point_key" in t:
            t = t.drop_duplicates("point_key").reset_index(drop=True)
        params = dict(results[0].params)
        params["planned"] = sum(int(r.params.get("planned") or 0) for r in results)
        return cls(t, params)


def store_seeds(store) -> list[int]:
    """The seeds of the runs in the store folder ``store`` (its sweep table,
    ``runs.parquet``), sorted; ``[0]`` if the table has none."""
    path = run_store_table(store)
    if not path.exists():
        raise ValueError(f"store: no sweep table {str(path)!r}; run the study first")
    return sorted({int(v) for v in pd.read_parquet(path, columns=["seed"]).seed}) or [0]


def collect_studies(studies, store, join=None) -> tuple[dict, dict]:
    """Named studies read back from one store, running nothing.

    Parameters
    ----------
    studies : mapping of str to sequence of Convection
        Each study's plans (e.g. walls and periodic sides), built at the
        seeds to read (:func:`store_seeds` for every seed the store holds).
    store : path-like
        The store folder.
    join : mapping of str to str, optional
        Studies folded into another after reading (fig 5.8's wide beds
        ``{"w_vs_W_wide": "w_vs_W"}``).

    Returns
    -------
    (dict, dict)
        ``{study: ConvectionResult}`` (:meth:`Convection.collect` of each
        plan, :meth:`ConvectionResult.combine`), with ``params["planned"]``
        counting the points at the seeds the study has runs for; and
        ``{study: seeds}``, those seeds (each seed a point of its own; the
        numbers average them, :func:`dem.analysis.convection_thesis.seed_points`).
    """
    run_store_table(store)
    if not hasattr(studies, "items"):
        raise TypeError(f"studies must be a mapping of names to Convection plans, got "
                        f"{type(studies).__name__}")
    res, seeds = {}, {}
    for name, plans in studies.items():
        plans = list(plans)
        if not plans or not all(isinstance(p, Convection) for p in plans):
            raise TypeError(f"studies[{name!r}] must be a non-empty sequence of Convection")
        every = sorted({int(s) for p in plans for s in p.seeds})
        r = ConvectionResult.combine([p.collect(store) for p in plans])
        own = sorted({int(v) for v in r.ok.seed}) or [0]
        r.params["planned"] = r.params["planned"] * len(own) // len(every)
        res[name], seeds[name] = r, own
    for part, into in (join or {}).items():
        if part in res:
            if into not in res:
                raise ValueError(f"join: {part!r} into {into!r}, which is not a study")
            res[into] = ConvectionResult.combine([res[into], res.pop(part)])
            seeds[into] = sorted(set(seeds[into]) | set(seeds.pop(part)))
    return res, seeds


@functools.lru_cache(maxsize=16)
def _read_cached(path: str, mtime: int) -> dict:
    if not mtime:
        return {}
    return read_run_series(path)


Convection.result = ConvectionResult
