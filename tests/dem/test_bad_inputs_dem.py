"""Bad-input catalogue of the public ``dem`` entry points (issue 12).

Every row calls one entry point with valid arguments except one. The call
must either work (and return nothing non-finite where a number is promised)
or raise ``ValueError``/``TypeError`` whose message names the parameter: no
other exception, no crash, no hang, no silent NaN.

The catalogue is data. To add an entry point, add it to ``ENTRIES`` (a
callable taking keyword arguments and the valid ones) and its rows to
``CASES`` with :func:`bad` / :func:`good`; rows that run a simulation or
start processes set ``isolate=True`` (run in a child process with a time
limit, so a crash or hang is caught and reported) and, if heavy,
``slow=True``. Run ``pytest tests/test_bad_inputs_dem.py -q`` to see its size.

The ``dem.plot`` entry points (``plot.*``) are wrapped by :func:`drawn`: the
call runs on the Agg backend, the figure is rendered (so errors matplotlib
raises only at draw time count), and the result is a flat summary of what was
drawn (disc offsets and colour values, line points, axis limits, the written
file), so "must work" means "drew something finite". A value that must be
built just before the call (a fresh Axes, a scratch file) is a :class:`Make`;
a row may set several arguments at once (``param="vmin,vmax"``, a tuple value).
"""
from __future__ import annotations

import atexit
import dataclasses
import math
import numbers
import os
import pathlib
import re
import shutil
import sys
import tempfile
from dataclasses import dataclass
from typing import Any, Callable

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

import dem  # noqa: E402
from dem import measure  # noqa: E402
from dem import plot as dplot  # noqa: E402
from dem.analysis.compare import run_kinds, summarize, sweep_shift  # noqa: E402
from dem.io.sweep import point_key  # noqa: E402
from dem import hopper as H  # noqa: E402
from dem.geometry import hopper_walls, wedge_grid  # noqa: E402
_TESTS = pathlib.Path(__file__).resolve().parents[1]       # tests/: shared helpers; siblings
FIGURES_DIR = _TESTS.parent / "figures"                     # committed stores (read only)
sys.path[:0] = [str(_TESTS), str(_TESTS / "bounceball"), str(_TESTS / "dem")]  # children load us by path
from _catalogue import drawn_with, new_axes, new_figure  # noqa: E402,F401
import scenes  # noqa: E402

NAN, INF = float("nan"), float("inf")
HUGE = 1e300
SMALL = dict(n_particles=30, width=10e-3, settle_time=0.02)


# ---------------------------------------------------------------- fixtures
def _small_scene():
    return scenes.shallow_bed(**SMALL)


def _state_file():
    from dem.bench.instructions import save_state
    return save_state(_settled_small(), scratch("state.npz")())


def _settled_small():
    """A settled small bed (fresh each call: the benchmarks step copies of it)."""
    sim = dem.Simulation(_small_scene(), threads=1)
    sim.settle()
    return sim


def _collapse_table():
    """D/D0 = 1 - 0.1 v at 10 and 20 Hz, two seeds (v = Gamma sqrt(g/d) / w)."""
    rows = []
    for f in (10.0, 20.0):
        for seed in (0, 1):
            for g in (1.0, 2.0, 3.0):
                v = g * math.sqrt(9.81 / 1e-3) / (2 * math.pi * f)
                rows.append(dict(frequency=f, seed=seed, gamma=g, velocity=v,
                                 ratio=1 - 0.1 * v + 0.001 * seed, error=0.01))
    return pd.DataFrame(rows)


def _closed_result():
    """A closed-hopper result of two seeds, each as settled and mirrored (table only)."""
    rows = [dict(constants="printed", seed=s, mirror=m, gamma=2.0, frequency=5.0,
                 up_left_d_per_cycle=0.3 if m else 1.3, up_right_d_per_cycle=1.3 if m else 0.3,
                 up_left_error=0.05, up_right_error=0.05, error=None)
            for s in (0, 1) for m in (False, True)]
    return dem.studies.ClosedHopperResult(pd.DataFrame(rows), {})


def _convection_result():
    """A convection result of one run, from its table alone (a trend sweep)."""
    t = pd.DataFrame({"seed": [0, 0], "n_cycles": [8, 8], "mu_pw": [0.1, 1.0],
                      "w_jd": [0.1, 2.0], "w_jd_err": [0.1, 0.1], "lateral": ["walls"] * 2,
                      "d_mean": [1e-3] * 2, "gamma": [1.6] * 2, "frequency": [20.0] * 2})
    return dem.studies.ConvectionResult(t, {"sweep": "wall_friction"})
def _ltv(cycles: int = 3):
    """A long-term velocity of a 10 d x 4 d grid, one particle per cell, each
    moving down 0.1 d a cycle (with blocks of one cycle)."""
    fl = __import__("dem").fields
    d = 1e-3
    g = fl.Grid(10 * d, 4 * d, d)
    X, Y = np.meshgrid(g.x, g.y)
    p = np.stack([X.ravel(), Y.ravel()], axis=1)
    acc = fl.LongTermVelocity(g, block_cycles=1)
    rng = np.random.default_rng(0)
    for _ in range(cycles):
        acc.add_pair(p - [0.0, -0.1 * d] - rng.normal(0, 1e-6, p.shape), p, np.ones(len(p)))
    return acc


def _pv():
    """A phase velocity of period 2 whose odd cycles mirror the even ones."""
    import xarray as xr
    s = np.sin(np.linspace(0, 2 * np.pi, 12, endpoint=False))
    vy = np.stack([np.tile(s, (3, 1)), np.tile(-s, (3, 1))])[:, None]
    dims = ("cycle_mod", "phase", "y", "x")
    return xr.Dataset({"vy": (dims, vy), "mass": (dims, np.ones_like(vy))},
                      coords={"phase": [0.0], "cycle_mod": [0, 1]})


def _wave_runs():
    return pd.DataFrame({"gamma": [2.0, 2.0, 3.0], "seed": [0, 1, 0],
                         "f2_waves": [True, False, True], "frequency": [10.0, 15.0, 15.0],
                         "surface_subharmonic": ["f/2", "f/2", None],
                         "surface_wavelength_d": [66.3, 40.2, 50.0]})


def _compact_file():
    """A fresh run series file (ltv and blocks) to compact."""
    import tempfile

    import xarray as xr

    from dem.studies.convection import write_run_series
    path = tempfile.mkdtemp() + "/run.nc"
    blocks = xr.Dataset({"v": (("block", "x"), np.zeros((2, 3)))})
    write_run_series(path, {"ltv": xr.Dataset({"v": (("x",), np.zeros(3))}), "blocks": blocks})
    return path


def _phase_map_table():
    """One phase-map row whose series file is gone (nothing to derive again)."""
    return pd.DataFrame({"gamma": [2.0], "seed": [0], "series": ["/nonexistent/series.nc"],
                         "scene": [dem.Scene.preset("table_3_1", width_d=10, h0_d=4).to_toml()],
                         "error": [None]})


def _signal():
    """A floor force with four clean flights of 0.5 T at 20 Hz (100 samples a cycle)."""
    t = np.arange(400) / 400 / 20.0 * 4      # 4 cycles, 100 samples each
    f = np.ones_like(t)
    f[(t * 20 % 1 > 0.3) & (t * 20 % 1 < 0.8)] = 0.0
    return t, f


def _probes():
    cyc = np.arange(1, 41) * 0.05
    return pd.DataFrame({"cycle": cyc, "com_height": 0.005 + 0.001 * np.sin(cyc),
                         "temperature": 1e-4 * (1 + np.cos(2 * np.pi * cyc))})


def _runs():
    return pd.DataFrame({"gamma": [2.0, 3.0], "seed": [0, 0], "cycles": [20.0, 20.0],
                         "transient_cycles": [4.0, 4.0], "all_flights": [[0.7] * 16, [0.9, 1.1] * 8],
                         "n_flight_times": [1, 2], "flight_1": [0.7, 0.9],
                         "flight_2": [NAN, 1.1], "cycle_spread": [0.01, 0.01],
                         "alternation": [0.0, 0.2], "error": [None, None]})


_ACCURACY_BED = {"n_particles": 20, "width": 0.01}


def _accuracy_runs():
    """Runs of one speed-accuracy setting (dt = tau/14 on a 20-disc bed), 3 seeds at Gamma 2."""
    from dem.bench.accuracy import scene_for
    toml = scene_for(14, 0.01, "leapfrog", **_ACCURACY_BED).to_toml()
    r = pd.concat([_runs().assign(seed=s) for s in range(3)], ignore_index=True)
    return r.assign(scene=toml, seconds=1.0, particle_steps=100, large_overlaps=0,
                    max_overlap=0.01, mean_flight=r.flight_1)


def _deep_summary():
    return pd.DataFrame({"gamma": [2.0, 3.0], "dem_kind": ["period-1", "period-2"],
                         "dem_alternation": [0.0, 0.2]})


# dem.waves fixtures: a standing f/2 sway in 4 bins over 8 cycles, alternating profiles
def _bin_series(cycles=8, fill=True):
    from dem import waves
    bs = waves.BinSeries(0.04, 4, cycles, 20)
    if fill:
        x = np.array([0.005, 0.015, 0.025, 0.035])
        r, m = np.full(4, 5e-4), np.ones(4)
        for i in range(cycles * 20):
            t = (i + 1) / 400.0
            v = 0.01 * np.sin(np.pi * 20 * t) * np.array([1.0, -1.0, 1.0, -1.0])
            bs.add(np.column_stack([x, [5e-4, 5e-4, 3e-3, 3e-3] if (i // 20) % 2 else
                                    [3e-3, 3e-3, 5e-4, 5e-4]]),
                   np.column_stack([v, 0.0 * v]), m, r, time=t)
    return bs


def _series():
    return _bin_series().dataset(frequency=20.0)


def _spectra():
    from dem import waves
    return waves.bin_spectra(_series())


def _wave_profiles():
    x = (np.arange(40) + 0.5) / 40
    return 0.02 + 1e-3 * np.cos(2 * np.pi * 3 * x)[None, :] * ((-1.0) ** np.arange(12))[:, None]


def _surface():
    from dem import waves
    return waves.surface_waves(_wave_profiles(), width=0.04, periodic=True)


def _state_dict(lift=0.0):
    """A 20 x 2 square packing (d = 1 mm), as dem.studies.kink_spacing.bed_state gives."""
    x, y = np.meshgrid((np.arange(20) + 0.5) * 1e-3, (np.arange(2) + 0.5) * 1e-3 + lift)
    return {"positions": np.column_stack([x.ravel(), y.ravel()]), "velocities": np.zeros((40, 2)),
            "spins": np.zeros(40), "diameters": np.full(40, 1e-3)}


def _kinks():
    from dem import waves
    return waves.kinks(_series())


def _pmap():
    from dem import waves
    return waves.phase_map(pd.DataFrame({"gamma": [1.0, 2.0, 2.0], "kinks": [False, True, None]}))


def _peaks():
    from dem import waves
    return waves.subharmonic_peaks(_spectra())


def _hopper_scene(**kw):
    """A tiny open wedge hopper (Table 8.1 laws, W_e = 4 d, 40 particles)."""
    return scenes.hopper_bed(**{"settle_time": 0.03, "gamma": 0.0, **kw})


def _landing_table():
    """A two-cycle table in dem.hopper.landing_order's layout."""
    t = pd.DataFrame({"seed": [0, 0], "cycle": [3, 4], "land_left": [0.80, 0.81],
                      "land_right": [0.81, 0.80], "land_exit": [0.82, 0.81],
                      "touch_left": [0.79, 0.80], "touch_right": [0.80, 0.79],
                      "touch_exit": [0.81, 0.80], "airborne": [True, True],
                      "lead": [0.02, 0.01]})
    t.attrs.update(base_wall="exit", inclined_walls=["left", "right"], resolution=0.01,
                   level=0.5)
    return t


def _hopper_rate(rate=100.0):
    return H.Rate(rate, 1.0, None, None, 5, 0.1, 50)


def _hopper_field():
    """A uniform upward long-term velocity on the grid of the tiny hopper."""
    import xarray as xr
    sc = _hopper_scene()
    x = np.arange(0.0, H.hopper_width(sc), 1e-3) + 5e-4
    y = np.arange(0.0, sc.hopper_height, 1e-3) + 5e-4
    z = np.zeros((y.size, x.size))
    return xr.Dataset({"u": (("y", "x"), z), "v": (("y", "x"), z + 1e-4),
                       "occupied": (("y", "x"), z + 3), "n_cycles": ((), 3)},
                      coords={"x": x, "y": y})


def _point(x):
    return {"y": 2 * x}


def _own_error(x):
    """A point function whose output is named like the sweep's own ``error`` column (W02)."""
    return {"error": "my own error column", "y": x}


def _walls_scene():
    return dem.Scene.preset("table_4_1", lateral="walls", **SMALL)


# ---------------------------------------------------------------- dem.plot fixtures
@dataclass(frozen=True)
class Make:
    """A value built just before the call (in the child process for isolated rows)."""
    factory: Callable

    def __repr__(self):
        return f"Make({getattr(self.factory, '__name__', self.factory)})"


_CACHE: dict = {}


def _scratch_dir() -> pathlib.Path:
    if "scratch" not in _CACHE:
        d = pathlib.Path(tempfile.mkdtemp(prefix="dem_bad_plot_"))
        atexit.register(shutil.rmtree, d, True)
        _CACHE["scratch"] = d
    return _CACHE["scratch"]


def scratch(name):
    """A fresh path ``name`` in this process's scratch folder."""
    def make():
        _CACHE["n"] = _CACHE.get("n", 0) + 1
        return _scratch_dir() / f"{_CACHE['n']}_{name}"
    make.__name__ = f"scratch({name})"
    return make


def _snap(n=20, seed=0):
    """A snapshot dict of ``n`` discs 1 mm across in a 10 mm wide container."""
    rng = np.random.default_rng(seed)
    pos = np.column_stack([rng.uniform(0.001, 0.009, n), rng.uniform(0.001, 0.006, n)])
    return {"t": 0.01 * seed, "pos": pos, "vel": rng.normal(0, 0.1, (n, 2)),
            "omega": rng.normal(0, 40, n), "radius": np.full(n, 5e-4),
            "mass": np.full(n, 1.3e-6), "floor_y": 0.0}


def _snap_with(**changes):
    def make():
        return {**_snap(), **changes}
    make.__name__ = "snapshot with " + ", ".join(changes)
    return make


def _snap_nan(key):
    s = _snap()
    s[key] = np.where(np.arange(s[key].size).reshape(s[key].shape) == 3, NAN, s[key])
    return s


def _empty_snap():
    return {k: (v[:0] if isinstance(v, np.ndarray) else v) for k, v in _snap().items()}


def _bed_state():
    return dem.export.read_snapshot(_snap())


def _sim():
    """One 20-disc Simulation per process (not run; settle_time = 0)."""
    if "sim" not in _CACHE:
        sc = dem.Scene.preset("table_4_1", n_particles=20, width=10e-3, settle_time=0.0)
        _CACHE["sim"] = dem.Simulation(sc, threads=1)
    return _CACHE["sim"]


def _npz_file():
    path = scratch("snap.npz")()
    np.savez(path, **_snap())
    return path


def _npz_folder():
    folder = scratch("snaps")()
    folder.mkdir()
    for i in range(2):
        np.savez(folder / f"snapshot_{i:08d}.npz", **_snap(seed=i))
    return folder


def _npz_glob():
    return str(_npz_folder() / "snapshot_*.npz")


def _npz_folder_with_partial():
    """Two snapshots and the partial temporary file a writer killed mid-write leaves (F-snap)."""
    folder = _npz_folder()
    raw = (folder / "snapshot_00000001.npz").read_bytes()
    (folder / "snapshot_00000002.npz.tmp.npz").write_bytes(raw[: len(raw) // 2])
    return folder


def _npz_damaged(how):
    """A snapshot file truncated to half or with 16 bytes overwritten in its data (L04, L05)."""
    def make():
        path = _npz_file()
        raw = bytearray(path.read_bytes())
        if how == "truncated":
            raw = raw[: len(raw) // 2]
        else:
            mid = len(raw) // 2
            raw[mid:mid + 16] = bytes(range(16))          # within pos's data: a CRC error
        path.write_bytes(bytes(raw))
        return path
    make.__name__ = f"a {how} snapshot file"
    return make


def _npz_nan():
    path = scratch("nan.npz")()
    np.savez(path, **_snap_nan("pos"))
    return path


def _ltv_field(cell=1e-3):
    """A long-term velocity field of 3 displacements of 20 discs on a 10 mm wide grid."""
    from dem import fields as fl
    ltv = fl.LongTermVelocity(fl.Grid(0.01, 0.005, cell, True))
    rng = np.random.default_rng(1)
    p = rng.uniform(0.0, 0.005, (20, 2))
    for c in range(4):
        ltv.add(p + rng.normal(0.0, 1e-4, p.shape), np.full(20, 1e-6), cycle=c)
    return ltv.dataset()


def _phase_numbers():
    """A PhaseVelocity-like Dataset: one disc a cell at rest (phase 0), the
    bottom row empty at phase 1."""
    import xarray as xr
    rest = np.ones((6, 10))
    up = rest.copy()
    up[0] = 0.0
    return xr.Dataset({"number": (("phase", "y", "x"), np.stack([rest, up]))},
                      coords={"phase": [0.0, 1.0], "x": (np.arange(10) + 0.5) * 1e-3,
                              "y": (np.arange(6) + 0.5) * 1e-3},
                      attrs={"cell_size": 1e-3, "width": 0.01})


def xr_empty():
    import xarray as xr
    return xr.Dataset()


def _field_without_v():
    from dem import fields as fl
    return fl.save_field(_ltv_field().drop_vars("v"), scratch("no_v.nc")())


def _file(name: str, content: str | bytes, what: str):
    """A factory of a scratch file ``name`` holding ``content`` (named ``what`` in the row ids)."""
    def make():
        path = scratch(name)()
        if isinstance(content, bytes):
            path.write_bytes(content)
        else:
            path.write_text(content)
        return path
    make.__name__ = what
    return make


def _dump(text):
    return _file("dump.txt", text, "a dump file")


_DUMP_HEAD = ("ITEM: TIMESTEP\n0\nITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS pp ff pp\n"
              "0 1\n0 1\n-0.5 0.5\nITEM: ATOMS id x y\n")


def _toml_file(data: bytes):
    return _file("scene.toml", data, "a scene file")


def _folder_named_gif():
    folder = scratch("movie.gif")()
    folder.mkdir()
    return folder


def axes_pair():
    import matplotlib.pyplot as plt
    return plt.subplots(2, 1, figsize=(2, 2))[1]


def axes_list(k):
    def make():
        return [new_axes() for _ in range(k)]
    make.__name__ = f"{k} Axes"
    return make


def colormap():
    return matplotlib.colormaps["magma"]


F_DRIVE = 20.0   # the table_4_1 preset's drive frequency [Hz] (the probes and _sim agree)


def _plot_probes(cycles=4, samples=50):
    """A bed that rests from phase 0 to 0.3 T and flies until 0.9 T (weight 1 N)."""
    t = np.arange(1, cycles * samples + 1) / (samples * F_DRIVE)
    ph = (t * F_DRIVE) % 1.0
    force = np.where((ph >= 0.3) & (ph < 0.9), 0.0, 1.0)
    return pd.DataFrame({"time": t, "cycle": t * F_DRIVE, "floor_normal": force,
                         "com_height": 1e-3 + 1e-3 * (force == 0)})


def _probes_with(column, values):
    def make():
        p = _plot_probes()
        p[column] = values(p[column].to_numpy()) if callable(values) else values
        return p
    make.__name__ = f"probes with {column} changed"
    return make


def _comparison(**changes):
    """A table like dem.compare's summary (NaN: no second flight)."""
    def make():
        t = pd.DataFrame({"gamma": [2.0, 3.0, 4.2], "dem_flight_1": [0.68, 0.78, 0.65],
                          "dem_flight_2": [NAN, NAN, 1.0], "dem_seed_std_1": [0.01, 0.02, NAN],
                          "dem_seed_std_2": [NAN, NAN, NAN], "map_flight_1": [0.741, 0.95, 0.742],
                          "map_flight_2": [NAN, NAN, 1.167]})
        for k, v in changes.items():
            if v is None:
                t = t.drop(columns=k)
            else:
                t[k] = v
        return t
    make.__name__ = "comparison " + (", ".join(f"{k}={v!r:.20}" for k, v in changes.items())
                                     or "table")
    return make


@dataclass
class _Result:          # what dem.compare returns, as far as plot_comparison reads it
    summary: Any
    flights: Any = None
    restitution: Any = None


def _result(flights=None, restitution=None, summary=None):
    def make():
        fl = flights() if callable(flights) else flights
        return _Result(_comparison()() if summary is None else summary, fl, restitution)
    make.__name__ = f"result(flights={flights is not None}, restitution={restitution!r})"
    return make


def _flights():
    return pd.DataFrame({"gamma": [2.0, 2.0, 3.0], "flight_time": [0.67, 0.69, 0.78]})


def _diagram(**changes):
    def make():
        d = pd.DataFrame({"gamma": [2.0, 2.5, 3.0], "value": [0.74, 0.85, 0.95]})
        for k, v in changes.items():
            d = d.drop(columns=k) if v is None else d.assign(**{k: v})
        return d
    make.__name__ = "diagram " + ", ".join(changes)
    return make


def _drawn_summary(out) -> dict:
    """What a plot call drew, flat (for the finiteness check): per Axes its limits,
    the offsets / sizes / colour values of its collections, the finite points of
    its lines (NaN in a line is a gap: no second flight), its flight spans; for a
    written file its name and size."""
    from matplotlib.axes import Axes
    if isinstance(out, pathlib.Path):
        files = sorted(out.glob("*.png")) if out.is_dir() else [out]
        return {"path": out.name, "files": len(files),
                "bytes": sum(f.stat().st_size for f in files)}
    axes = list(out) if isinstance(out, (list, tuple)) else [out]
    assert all(isinstance(a, Axes) for a in axes), f"returned {type(out).__name__}, not Axes"
    axes[0].figure.canvas.draw()          # errors at draw time count
    got: dict = {"n_axes": len(axes)}
    for i, a in enumerate(axes):
        got[f"{i}.xlim"] = np.array(a.get_xlim())
        got[f"{i}.ylim"] = np.array(a.get_ylim())
        got[f"{i}.title"] = a.get_title()
        for k, c in enumerate(a.collections):
            name = c.get_gid() or f"collection{k}"
            got[f"{i}.{name}.offsets"] = np.asarray(c.get_offsets(), float)
            if hasattr(c, "get_widths"):
                got[f"{i}.{name}.widths"] = np.asarray(c.get_widths(), float)
            if c.get_array() is not None:
                got[f"{i}.{name}.values"] = np.asarray(c.get_array(), float)
        pts = []
        for ln in a.get_lines():
            xy = np.column_stack([np.asarray(ln.get_xdata(), float),
                                  np.asarray(ln.get_ydata(), float)])
            pts.append(xy[~np.isnan(xy).any(axis=1)])
        got[f"{i}.lines"] = pts
        got[f"{i}.line_gids"] = [str(ln.get_gid()) for ln in a.get_lines()]
        got[f"{i}.flights"] = sum(p.get_gid() == "flight" for p in a.patches)
    return got


drawn = drawn_with(_drawn_summary)   # plot entry -> what it drew


def _discs(n, values=True):
    """A check: ``n`` discs drawn (with colour values when ``values``), finite limits."""
    def check(got):
        off = got.get("0.discs.offsets")
        ok = off is not None and off.shape == (n, 2) and got["0.discs.widths"].shape == (n,)
        return ok and (("0.discs.values" in got) == values)
    return check


def _written(frames=None):
    def check(got):
        return got["bytes"] > 0 and (frames is None or got["files"] == frames)
    return check


def _flight_spans(k, axes=(0, 1)):
    def check(got):
        return all(got[f"{i}.flights"] == k for i in axes)
    return check


@dataclass(frozen=True)
class Entry:
    call: Callable
    base: Callable[[], dict] = dict    # fresh valid keyword arguments


ENTRIES: dict[str, Entry] = {
    "Scene": Entry(dem.Scene),
    "Scene.replace": Entry(lambda **kw: _small_scene().replace(**kw)),
    "Scene.preset": Entry(dem.Scene.preset, lambda: {"name": "table_4_1"}),
    "Scene.from_toml_text": Entry(dem.Scene.from_toml_text, lambda: {"text": "[scene]\n"}),
    "Scene.from_dict": Entry(dem.Scene.from_dict, lambda: {"data": {}}),
    "grid": Entry(dem.grid, lambda: {"gamma": [1.0, 2.0]}),
    "point_key": Entry(point_key, lambda: {"point": {"gamma": 2.0}}),
    "run_sweep": Entry(dem.run_sweep, lambda: {"func": _point, "points": [{"x": 1.0}],
                                               "workers": 1}),
    "detect_flights": Entry(measure.detect_flights,
                            lambda: dict(zip(("time", "floor_force"), _signal()), weight=1.0,
                                         frequency=20.0)),
    "classify_period": Entry(measure.classify_period, lambda: {"flight_times": [0.7] * 6}),
    "alternation": Entry(measure.alternation, lambda: {"flight_times": [0.6, 1.0] * 3}),
    "expansion": Entry(measure.expansion, lambda: dict(probes=_probes(), h_cm0=0.005, gamma=2.0,
                                                       frequency=20.0)),
    "temperature_cycles": Entry(measure.temperature_cycles, lambda: {"probes": _probes()}),
    "first_crossing": Entry(measure.first_crossing,
                            lambda: dict(x=[1.0, 2.0, 3.0], y=[0.0, 0.2, 0.4], level=0.1)),
    "flights_per_cycle": Entry(measure.flights_per_cycle, lambda: {"runs": _runs()}),
    "flight_thresholds": Entry(measure.flight_thresholds,
                               lambda: dict(summary=pd.DataFrame({"gamma": [2.0, 3.0],
                                                                  "dem_alternation": [0.0, 0.2]}),
                                            runs=_runs())),
    "seed_thresholds": Entry(measure.seed_thresholds, lambda: {"runs": _runs()}),
    "summarize": Entry(summarize, lambda: {"runs": _runs()}),
    "run_kinds": Entry(run_kinds, lambda: {"runs": _runs()}),
    "sweep_shift": Entry(sweep_shift, lambda: {"before": _runs(), "after": _runs()}),
    "compare": Entry(dem.compare, lambda: dict(scene=_small_scene(), gammas=[2.0], seeds=(0,),
                                               cycles=1, transient_cycles=0,
                                               samples_per_cycle=20, workers=1)),
    "measure_flights": Entry(dem.measure_flights, lambda: dict(scene=_small_scene(), cycles=1,
                                                               transient_cycles=0,
                                                               samples_per_cycle=20)),
    "effective_restitution": Entry(dem.effective_restitution, lambda: {"scene": _small_scene()}),
    "rest_height": Entry(dem.rest_height, lambda: {"scene": _small_scene()}),
    "contact_parameters": Entry(dem.contact_parameters, lambda: {"restitution": 0.8}),
    "time_step": Entry(dem.time_step, lambda: {"kn": 5.289e3, "ks": 5.289e3}),
    "particle_mass": Entry(dem.particle_mass, lambda: {"diameter": 1e-3, "density": 2500.0}),
    "particle_inertia": Entry(dem.particle_inertia, lambda: {"diameter": 1e-3, "density": 2500.0}),
    "thesis_table": Entry(dem.thesis_table, lambda: {"name": "table_2_3"}),
    "table_names": Entry(dem.table_names),
    # the engine's entry points (a tiny scene; most rows fail before any step)
    "Simulation": Entry(dem.Simulation, lambda: {"scene": _small_scene()}),
    "Simulation.from_state": Entry(dem.Simulation.from_state,
                                   lambda: {"scene": _small_scene(),
                                            "positions": [[0.002, 0.001], [0.006, 0.001]]}),
    "Simulation.run": Entry(lambda **kw: dem.Simulation(_small_scene(), samples_per_cycle=10,
                                                        threads=1).run(**kw),
                            lambda: {"cycles": 0.2, "progress": False}),
    "Simulation.run_for": Entry(lambda **kw: dem.Simulation(_small_scene(), samples_per_cycle=10,
                                                            threads=1).run_for(**kw),
                                lambda: {"cycles": 0.2, "progress": False}),
    "Simulation.step": Entry(lambda **kw: dem.Simulation(_small_scene(), threads=1).step(**kw),
                             lambda: {"n_steps": 5}),
    "Simulation.set_state": Entry(lambda **kw: dem.Simulation(_small_scene(), threads=1)
                                  .set_state(**kw), dict),
    "Simulation.relocate": Entry(lambda **kw: dem.Simulation(_small_scene(), threads=1)
                                 .relocate(**kw),
                                 lambda: {"indices": [0], "positions": [[0.005, 0.02]]}),
    # files and analyses of round 3 (issue 31)
    "Scene.from_toml": Entry(dem.Scene.from_toml,
                             lambda: {"path": Make(_toml_file(b"[scene]\ngamma = 2.0\n"))}),
    "export.read_snapshot": Entry(dem.export.read_snapshot, lambda: {"source": Make(_npz_file)}),
    "export.export": Entry(dem.export.export, lambda: {"source": Make(_npz_file),
                                                       "path": Make(scratch("bed.xyz"))}),
    "fields.Grid": Entry(lambda **kw: __import__("dem").fields.Grid(**kw),
                         lambda: dict(width=0.01, height=0.01, cell_size=1e-3)),
    "fields.combine": Entry(lambda **kw: __import__("dem").fields.combine(**kw),
                            lambda: {"fields": [_ltv_field()] * 2}),
    "fields.load_field": Entry(lambda **kw: __import__("dem").fields.load_field(**kw),
                               lambda: {"path": Make(_field_without_v)}),
    "convection.profile_cosh": Entry(
        lambda **kw: __import__("dem").convection.profile_cosh(**kw),
        lambda: dict(x=np.linspace(0.0, 0.05, 11), v_c=0.1, B=1e-3, x_c=0.003, centre=0.025)),
    "convection.vertical_profile": Entry(
        lambda **kw: __import__("dem").convection.vertical_profile(**kw),
        lambda: dict(field=_ltv_field(), height=0.002)),
    # figs 5.6, 5.7, 5.17 (issue 30)
    "convection.linearity": Entry(
        lambda **kw: __import__("dem").convection.linearity(**kw),
        lambda: dict(y=np.linspace(0.0, 1.0, 6), values=np.linspace(0.0, 1.0, 6) ** 2)),
    "convection.entry_velocity": Entry(
        lambda **kw: __import__("dem").convection.entry_velocity(**kw),
        lambda: dict(field=_ltv_field(), x=0.005, height=0.002, side="left",
                     min_occupancy=0.0)),
    "convection.centreline_velocity": Entry(
        lambda **kw: __import__("dem").convection.centreline_velocity(**kw),
        lambda: dict(field=_ltv_field(), height=0.004)),
    "convection.downward_flow_profile": Entry(
        lambda **kw: __import__("dem").convection.downward_flow_profile(**kw),
        lambda: dict(field=_ltv_field(), w=0.002, height=0.004, side="left")),
    "convection.impact_phase": Entry(
        lambda **kw: __import__("dem").convection.impact_phase(**kw),
        lambda: {"table": pd.DataFrame({"phase_fraction": np.arange(10) / 10 + 0.05,
                                        "floor": np.r_[np.zeros(9), 5.0]})}),
    "convection.bottom_gap": Entry(
        lambda **kw: __import__("dem").convection.bottom_gap(**kw),
        lambda: dict(phase_field=_phase_numbers(), phase=1.0, rest=0.0)),
    "convection.settled_layer": Entry(
        lambda **kw: __import__("dem").convection.settled_layer(**kw),
        lambda: dict(phase_field=_phase_numbers().assign(
            vy=(("phase", "y", "x"), np.zeros((2, 6, 10)))), phase=1.0, threshold=0.01)),
    "lammps.read_dump": Entry(lambda **kw: __import__("dem").lammps.read_dump(**kw),
                              lambda: {"path": Make(_dump(_DUMP_HEAD + "1 0.1 0.2\n2 0.3 0.4\n"))}),
    # the wedge hopper (issue 11)
    "Scene.preset(hopper)": Entry(dem.Scene.preset, lambda: {"name": "table_8_1"}),
    "Scene.hopper_fill_height": Entry(lambda **kw: dem.Scene(**kw).hopper_fill_height(),
                                      lambda: {"hopper_angle_deg": 45.0, "width": 0.01,
                                               "n_particles": 100}),
    "hopper_walls": Entry(hopper_walls, lambda: dict(exit_width=0.01, angle_deg=45.0,
                                                     height=0.05)),
    "wedge_grid": Entry(wedge_grid, lambda: dict(n=20, exit_width=0.01, angle_deg=45.0,
                                                 spacing=1.2e-3, clearance=7e-4, top=0.05)),
    "hopper.hopper_width": Entry(H.hopper_width, lambda: {"scene": _hopper_scene()}),
    "hopper.exit_centre": Entry(H.exit_centre, lambda: {"scene": _hopper_scene()}),
    "hopper.velocity_amplitude": Entry(H.velocity_amplitude, lambda: {"scene": _hopper_scene()}),
    "hopper.particles_for_fill": Entry(H.particles_for_fill,
                                       lambda: dict(scene=_hopper_scene(), fill_height=0.01)),
    "hopper.clogged": Entry(H.clogged, lambda: dict(exit_times=[0.1, 0.5], start=0.0, stop=1.0,
                                                    block=0.25)),
    "hopper.pour": Entry(H.pour, lambda: {"scene": _hopper_scene(), "threads": 1}),
    "hopper.fill_hopper": Entry(H.fill_hopper, lambda: {"scene": _hopper_scene(), "threads": 1}),
    "hopper.fill_height": Entry(H.fill_height, lambda: {"sim": dem.Simulation(_hopper_scene(),
                                                                               threads=1)}),
    "hopper.Discharge": Entry(H.Discharge),
    "hopper.Discharge.pending": Entry(
        lambda **kw: H.Discharge(seed=3).pending(**kw),
        lambda: {"sim": dem.Simulation(_hopper_scene(), threads=1)}),
    "export.scene_walls": Entry(dem.export.scene_walls, lambda: {"scene": _hopper_scene()}),
    "export.container_width": Entry(dem.export.container_width,
                                    lambda: {"scene": _hopper_scene()}),
    "hopper.Discharge.load_state_dict": Entry(
        lambda **kw: H.Discharge(seed=3).load_state_dict(**kw),
        lambda: {"state": H.Discharge(seed=3).state_dict()}),
    "hopper.run_discharge": Entry(H.run_discharge, lambda: dict(scene=_hopper_scene(), cycles=3,
                                                                transient_cycles=1, threads=1)),
    "hopper.discharge_rate": Entry(H.discharge_rate,
                                   lambda: dict(exit_times=np.linspace(0.05, 0.95, 90),
                                                start=0.0, stop=1.0)),
    "hopper.rate_ratio": Entry(H.rate_ratio, lambda: dict(rate=_hopper_rate(90.0),
                                                          rate0=_hopper_rate())),
    "hopper.phase_rate": Entry(H.phase_rate, lambda: dict(exit_phases=[0.1, 1.0, 4.0],
                                                          cycles=10, frequency=20.0)),
    "hopper.effective_gravity": Entry(H.effective_gravity,
                                      lambda: dict(phase=[0.0, 1.0], gamma=2.0, dphi=0.3)),
    "hopper.model_phase_rate": Entry(H.model_phase_rate,
                                     lambda: dict(phase=[0.0, 1.0], gamma=2.0, dphi=0.3)),
    "hopper.fit_impact_duration": Entry(H.fit_impact_duration, lambda: {"ratio": 0.5}),
    "hopper.model_residuals": Entry(H.model_residuals,
                                    lambda: dict(gammas=[1.0, 2.0], ratios=[0.95, 0.9],
                                                 errors=[0.02, 0.02], dphi=0.3)),
    "hopper.beverloo_fit": Entry(H.beverloo_fit,
                                 lambda: dict(exit_widths=[4e-3, 6e-3, 8e-3, 10e-3],
                                              rates=[1.1e2, 2.7e2, 4.6e2, 6.7e2],
                                              diameter=1e-3)),
    "hopper.convection_grid": Entry(H.convection_grid,
                                    lambda: {"sim": dem.Simulation(_hopper_scene(), threads=1)}),
    "hopper.wall_and_centre_flow": Entry(
        H.wall_and_centre_flow, lambda: dict(field=_hopper_field(), scene=_hopper_scene())),
    "hopper.wall_contacts": Entry(
        H.wall_contacts, lambda: {"bed": dem.Simulation(_hopper_scene(), threads=1)}),
    "hopper.bed_at_phases": Entry(
        H.bed_at_phases, lambda: dict(scene=_hopper_scene(), cycles=0, phases=[0.3],
                                      threads=1)),
    "hopper.landing_order": Entry(
        H.landing_order, lambda: dict(scene=_hopper_scene(), cycles=0, record_cycles=1,
                                      window=(0.7, 0.72), resolution=0.01, threads=1)),
    "hopper.landing_summary": Entry(H.landing_summary, lambda: {"order": _landing_table()}),
    "plot_landing_order": Entry(lambda **kw: __import__("dem").plot.plot_landing_order(**kw),
                                lambda: {"order": _landing_table()}),
    "discharge.frequency_collapse": Entry(
        __import__("dem.analysis.discharge").analysis.discharge.frequency_collapse,
        lambda: {"table": _collapse_table()}),
    "studies.KinkSpacingResult.combine": Entry(
        dem.studies.KinkSpacingResult.combine,
        lambda: {"results": [dem.studies.KinkSpacingResult.load(
            FIGURES_DIR / "data" / "kink_spacing" / "ramp_w400_h10_s16.json")]}),
    "studies.ClosedHopperResult.asymmetry": Entry(
        lambda **kw: _closed_result().asymmetry(**kw), lambda: {"constants": "printed"}),
    "studies.ClosedHopperResult.flows": Entry(lambda **kw: _closed_result().flows(**kw)),
    "studies.ClosedHopperResult.walls": Entry(lambda **kw: _closed_result().walls(**kw)),
    "plot_wall_flows": Entry(lambda **kw: __import__("dem").plot.plot_wall_flows(**kw),
                             lambda: {"result": _closed_result(), "constants": "printed"}),
    "Simulation.resume": Entry(dem.Simulation.resume,
                               lambda: {"path": "/nonexistent_dir_xyz/ck.npz",
                                        "scene": _small_scene()}),
    # dem.waves (issue 10): detectors on synthetic series, classifier, plots
    "BinSeries": Entry(lambda **kw: __import__("dem").waves.BinSeries(**kw),
                       lambda: dict(width=0.04, n_bins=4, n_cycles=8)),
    "BinSeries.add": Entry(lambda **kw: _bin_series(fill=False).add(**kw),
                           lambda: dict(positions=[[0.01, 5e-4]], velocities=[[0.0, 0.1]],
                                        masses=[1e-6], radii=[5e-4], time=0.01)),
    "BinSeries.dataset": Entry(lambda **kw: _bin_series().dataset(**kw),
                               lambda: {"frequency": 20.0}),
    "BinSeries.for_simulation": Entry(
        lambda **kw: __import__("dem").waves.BinSeries.for_simulation(**kw),
        lambda: {"sim": dem.Simulation(_small_scene(), threads=1), "n_cycles": 4}),
    "Checkpoint": Entry(dem.Checkpoint, lambda: {"path": "ck.npz"}),
    "Snapshots": Entry(dem.Snapshots, lambda: {"folder": "snaps"}),
    "studies.FlightsAgainstMap": Entry(dem.studies.FlightsAgainstMap,
                                       lambda: {"scene": _small_scene(), "gammas": [2.0],
                                                "cycles": 4, "transient": 1}),
    "studies.FlightsResult.shift_from": Entry(
        lambda **kw: dem.studies.flights.FlightsResult(_runs(), {}).shift_from(**kw),
        lambda: {"before": dem.studies.flights.FlightsResult(_runs(), {})}),
    "studies.LammpsCrossCheck": Entry(dem.studies.LammpsCrossCheck,
                                      lambda: {"scene": _small_scene(), "gammas": [2.0],
                                               "cycles": 6, "transient": 1}),
    "studies.CompactionCrossCheck": Entry(dem.studies.CompactionCrossCheck,
                                          lambda: {"scene": _small_scene(), "cycles": 20}),
    "analysis.crosscheck.coordination": Entry(
        lambda **kw: __import__("dem").analysis.crosscheck.coordination(**kw),
        lambda: {"positions": [[0.0, 0.0], [1e-3, 0.0]], "diameters": [1e-3, 1e-3]}),
    "analysis.crosscheck.merged_flights": Entry(
        lambda **kw: __import__("dem").analysis.crosscheck.merged_flights(**kw),
        lambda: {"time": np.arange(200) / 2000.0, "floor_force": np.r_[np.ones(50), np.zeros(50),
                                                                       np.ones(100)],
                 "weight": 1.0, "frequency": 20.0}),
    "bench.fields.observer_cost": Entry(
        lambda **kw: __import__("dem.bench").bench.fields.observer_cost(**kw),
        lambda: {"scene": dem.Scene.preset("table_5_2", width_d=8, h0_d=5, settle_time=0.02),
                 "cycles": 1}),
    "bench.fields.field_observers": Entry(
        lambda **kw: __import__("dem.bench").bench.fields.field_observers(**kw),
        lambda: {"sim": dem.Simulation(dem.Scene.preset("table_5_2", width_d=8, h0_d=5))}),
    "bench.lammps.bed_ratios": Entry(
        lambda **kw: __import__("dem.bench").bench.lammps.bed_ratios(**kw),
        lambda: {"g": [{"code": "dem", "threads": 1, "particle_steps_per_s": 1e6}]}),
    "bench.lammps.bed_table": Entry(
        lambda **kw: __import__("dem.bench").bench.lammps.bed_table(**kw),
        lambda: {"beds": [{"bed": "b", "code": "dem", "threads": 1,
                           "particle_steps_per_s": 1e6}]}),
    "bench.lammps.lammps_input": Entry(
        lambda **kw: __import__("dem.bench").bench.lammps.lammps_input(**kw),
        lambda: {"sim": "not a simulation", "steps": 10, "folder": "."}),
    "bench.targets.thread_crossover": Entry(
        lambda **kw: __import__("dem.bench").bench.targets.thread_crossover(**kw),
        lambda: {"sizes": [1000, 10000], "ns_1": [20.0, 20.0], "ns_2": [25.0, 15.0]}),
    "bench.targets.scaling_summary": Entry(
        lambda **kw: __import__("dem.bench").bench.targets.scaling_summary(**kw),
        lambda: {"scaling": [{"code": "dem", "threads": t, "n_particles": 1000,
                              "ns_per_particle_step": 20.0} for t in (1, 2)],
                 "threads_pay_from": 1500}),
    "bench.targets.bed_crossover": Entry(
        lambda **kw: __import__("dem.bench").bench.targets.bed_crossover(**kw),
        lambda: {"beds": [{"bed": "b", "code": "dem", "threads": t, "n_particles": 1000,
                           "particle_steps_per_s": 1e6} for t in (1, 2)],
                 "threads_pay_from": 1500}),
    "bench.targets.issue28_targets": Entry(
        lambda **kw: __import__("dem.bench").bench.targets.issue28_targets(**kw),
        lambda: {"results": {}}),
    "bench.profile.step_breakdown": Entry(
        lambda **kw: __import__("dem.bench").bench.profile.step_breakdown(**kw),
        lambda: {"scene": dem.Scene.preset("table_2_3", n_particles=40, settle_time=0.01),
                 "snapshots": 1, "inner": 1, "repeats": 1}),
    "bench.profile.pass_times": Entry(
        lambda **kw: __import__("dem.bench").bench.profile.pass_times(**kw),
        lambda: {"scene": dem.Scene.preset("table_2_3", n_particles=40, settle_time=0.01),
                 "threads": 1, "steps": 2, "repeats": 1}),
    "bench.profile.chunk_times": Entry(
        lambda **kw: __import__("dem.bench").bench.profile.chunk_times(**kw),
        lambda: {"scene": dem.Scene.preset("table_2_3", n_particles=40, settle_time=0.01),
                 "repeats": 1, "steps": 0}),
    "bench.profile.two_chunk_profile": Entry(
        lambda **kw: __import__("dem.bench").bench.profile.two_chunk_profile(**kw),
        lambda: {"scene": dem.Scene.preset("table_2_3", n_particles=40, settle_time=0.01),
                 "repeats": 1}),
    "bench.engine.bed_key": Entry(
        lambda **kw: __import__("dem.bench").bench.engine.bed_key(**kw),
        lambda: {"label": "Table 2.3\nN = 1000"}),
    "bench.engine.loaded_ratios": Entry(
        lambda **kw: __import__("dem.bench").bench.engine.loaded_ratios(**kw),
        lambda: {"runs": [{"bed": "b", "case": c, "particle_steps_per_s": 1e6}
                          for c in ("1 thread", "default (threads=None)",
                                    "2 threads (default fallback)", "2 threads forced")]}),
    "bench.engine.chunks_on_one_thread": Entry(
        lambda **kw: __import__("dem.bench").bench.engine.chunks_on_one_thread(**kw),
        lambda: {"beds": [("b", _settled_small(), 1, 2)], "repeats": 1}),
    "bench.instructions.instructions_per_particle_step": Entry(
        lambda **kw: __import__("dem.bench.instructions").bench.instructions
        .instructions_per_particle_step(**kw),
        lambda: {"src": pathlib.Path(dem.__file__).parents[1], "state": Make(_state_file),
                 "preset": "table_2_3", "n_particles": 40}),
    "bench.instructions.save_state": Entry(
        lambda **kw: __import__("dem.bench.instructions").bench.instructions.save_state(**kw),
        lambda: {"sim": _settled_small(), "path": Make(scratch("s.npz"))}),
    "bench.engine.restitution_vs_dt": Entry(
        lambda **kw: __import__("dem.bench").bench.engine.restitution_vs_dt(**kw),
        lambda: {"restitutions": [0.8], "dt_fractions": [0.1]}),
    "bench.engine.full_run": Entry(
        lambda **kw: __import__("dem.bench").bench.engine.full_run(**kw),
        lambda: {"base": dem.Simulation(dem.Scene.preset("table_2_3", n_particles=40,
                                                         settle_time=0.0)), "cycles": 0.01}),
    "bench.engine.scaling": Entry(
        lambda **kw: __import__("dem.bench").bench.engine.scaling(**kw),
        lambda: {"base": None, "sizes": [10], "steps": 2, "lammps": False}),
    "bench.engine.threading_setups": Entry(
        lambda **kw: __import__("dem.bench").bench.engine.threading_setups(**kw),
        lambda: {"base": None, "preset": "table_2_3", "sizes": [(1, 10)]}),
    "bench.accuracy.head_on_pair": Entry(
        lambda **kw: __import__("dem.bench").bench.accuracy.head_on_pair(**kw),
        lambda: {"restitution": 0.8}),
    "bench.accuracy.pair_error": Entry(
        lambda **kw: __import__("dem.bench").bench.accuracy.pair_error(**kw),
        lambda: {"steps_per_contact": 20, "overlap": 0.01, "integrator": "leapfrog",
                 "phases": 1}),
    "bench.energy.floor_collision": Entry(
        lambda **kw: __import__("dem.bench").bench.energy.floor_collision(**kw),
        lambda: {"gap_steps": 3.0}),
    "bench.energy.gas_drift": Entry(
        lambda **kw: __import__("dem.bench").bench.energy.gas_drift(**kw),
        lambda: {"n": 10, "d_min": 1e-3, "integrator": "leapfrog", "dt_fraction": 0.1,
                 "default_steps": 1000}),
    "bench.accuracy.evaluate_setting": Entry(
        lambda **kw: __import__("dem.bench").bench.accuracy.evaluate_setting(**kw),
        lambda: {"varied": "dt", "steps_per_contact": 3, "overlap": 0.01,
                 "integrator": "leapfrog", "forced": False, "store": None}),
    "bench.accuracy.status_of": Entry(
        lambda **kw: __import__("dem.bench").bench.accuracy.status_of(**kw),
        lambda: {"row": {"gamma_prime_seeds": "[3.7]", "alternation_at_2": 0.0}}),
    "bench.accuracy.summarize": Entry(
        lambda **kw: __import__("dem.bench").bench.accuracy.summarize(**kw),
        lambda: {"row": {}, "raw": None}),
    "bench.accuracy.setting_shift": Entry(
        lambda **kw: __import__("dem.bench").bench.accuracy.setting_shift(**kw),
        lambda: {"before": _accuracy_runs(), "after": _accuracy_runs(),
                 "settings": [("dt", 14, 0.01, "leapfrog", False)], **_ACCURACY_BED}),
    "studies.ShallowBed": Entry(dem.studies.ShallowBed,
                                lambda: {"scene": _small_scene(), "gammas": [1.0, 2.0],
                                         "cycles": 16, "transient": 8}),
    "studies.Convection": Entry(dem.studies.Convection,
                                lambda: {"scene": dem.Scene.preset("table_5_2"), "cycles": 12,
                                         "transient": 4, "block_cycles": 2}),
    "studies.convection.store_seeds": Entry(
        lambda **kw: dem.studies.convection.store_seeds(**kw),
        lambda: {"store": str(FIGURES_DIR / "data" / "ch5" / "full")}),
    "studies.convection.collect_studies": Entry(
        lambda **kw: dem.studies.convection.collect_studies(**kw),
        lambda: {"studies": {"a": [dem.studies.Convection(dem.Scene.preset("table_5_2"))]},
                 "store": str(FIGURES_DIR / "data" / "ch5" / "full")}),
    "studies.ConvectionResult.plot": Entry(lambda **kw: _convection_result().plot(**kw)),
    "analysis.trends.slope": Entry(lambda **kw: __import__("dem").analysis.trends.slope(**kw),
                                   lambda: {"x": [1.0, 2.0, 3.0], "y": [2.0, 4.0, 6.5]}),
    "analysis.trends.verdict": Entry(
        lambda **kw: __import__("dem").analysis.trends.verdict(**kw),
        lambda: {"value": 1.0, "err": 0.1, "expect": ">0"}),
    "analysis.trends.seed_mean": Entry(
        lambda **kw: __import__("dem").analysis.trends.seed_mean(**kw),
        lambda: {"rows": pd.DataFrame({"gamma": [1.0, 1.0], "seed": [0, 1], "v": [1.0, 2.0],
                                       "v_err": [0.1, 0.1], "n_cycles": [8, 8]}),
                 "col": "v", "err_col": "v_err", "by": "gamma"}),
    "analysis.convection_thesis.seed_points": Entry(
        lambda **kw: __import__("dem").analysis.convection_thesis.seed_points(**kw),
        lambda: {"rows": pd.DataFrame({"e": [0.5, 0.5, 0.9], "seed": [0, 1, 0],
                                       "w_jd": [1.0, 2.0, 0.5], "w_jd_err": [0.1] * 3,
                                       "n_cycles": [8] * 3}),
                 "by": ["e"], "measures": ["w_jd"]}),
    "analysis.convection_thesis.hinge_slopes": Entry(
        lambda **kw: __import__("dem").analysis.convection_thesis.hinge_slopes(**kw),
        lambda: {"x": [0.5, 0.7, 0.8, 0.9, 0.95], "y": [1.0, 0.9, 0.6, 0.3, 0.1],
                 "err": [0.1] * 5, "x0": 0.7}),
    "studies.PhaseMap": Entry(dem.studies.PhaseMap,
                              lambda: {"scene": _small_scene(), "gammas": [2.0], "cycles": 12,
                                       "transient": 4}),
    "bench.coldstart.cold_sweep": Entry(
        lambda **kw: __import__("dem.bench.coldstart").bench.coldstart.cold_sweep(**kw),
        lambda: {"warm": True, "how": "local"}),
    "studies.Study.estimate": Entry(
        lambda **kw: dem.studies.PhaseMap(_small_scene(), gammas=[2.0], cycles=12,
                                          transient=4).estimate(**kw),
        lambda: {"workers": 1, "store": None}),
    "studies.Study.calibration": Entry(
        lambda **kw: dem.studies.PhaseMap(_small_scene(), gammas=[2.0], cycles=12,
                                          transient=4).calibration(**kw),
        lambda: {"store": "no-such-store"}),
    "studies.StandingWaves": Entry(dem.studies.StandingWaves,
                                   lambda: {"scene": _small_scene(), "gammas": [2.0],
                                            "cycles": 12, "transient": 4}),
    "studies.Kinks": Entry(dem.studies.Kinks,
                           lambda: {"scene": _small_scene(), "gammas": [7.0], "cycles": 12,
                                    "transient": 4}),
    "studies.KinkSpacing": Entry(dem.studies.KinkSpacing,
                                 lambda: {"scene": dem.Scene.preset("table_7_1", width_d=40,
                                                                    h0_d=4),
                                          "gammas": [6.0, 5.8], "cycles": 8, "record": 4}),
    "kinks.kink_gaps": Entry(lambda **kw: __import__("dem").analysis.kinks.kink_gaps(**kw),
                             lambda: {"positions": [10.0, 30.0], "width": 40.0,
                                      "periodic": True}),
    "kinks.vanish_events": Entry(
        lambda **kw: __import__("dem").analysis.kinks.vanish_events(**kw),
        lambda: {"gammas": [6.0, 5.8], "positions": [[0.0, 20.0], []], "width": 40.0,
                 "h0": 10.0, "periodic": True}),
    "kinks.spacing_fit": Entry(lambda **kw: __import__("dem").analysis.kinks.spacing_fit(**kw),
                               lambda: {"gamma": [5.0, 6.0, 7.0],
                                        "h0_over_l": [0.3, 0.5, 0.8]}),
    "kink_spacing.seed_sections": Entry(
        lambda **kw: __import__("dem").studies.kink_spacing.seed_sections(**kw),
        lambda: {"a": _state_dict(), "b": _state_dict(0.4e-3), "width": 20e-3, "sections": 2,
                 "periodic": True, "d": 1e-3}),
    "kink_spacing.lift_overlaps": Entry(
        lambda **kw: __import__("dem").studies.kink_spacing.lift_overlaps(**kw),
        lambda: {"positions": _state_dict()["positions"], "radii": np.full(40, 0.5e-3),
                 "width": 20e-3, "periodic": True, "d": 1e-3}),
    "kinks.kink_flow": Entry(lambda **kw: __import__("dem").analysis.kinks.kink_flow(**kw),
                             lambda: dict(ltv=_ltv().dataset(), positions=[5e-3], d=1e-3,
                                          width=10e-3)),
    "kinks.wall_flows": Entry(lambda **kw: __import__("dem").analysis.kinks.wall_flows(**kw),
                              lambda: dict(ltv=_ltv().dataset(), blocks=_ltv().blocks(),
                                           positions=[5e-3], d=1e-3, width=10e-3)),
    "kinks.swap_correlation": Entry(
        lambda **kw: __import__("dem").analysis.kinks.swap_correlation(**kw),
        lambda: {"pv": _pv()}),
    "kinks.wall_summary": Entry(lambda **kw: __import__("dem").analysis.kinks.wall_summary(**kw),
                                lambda: {"runs": [{"walls": [{"dy_w_d_per_cycle": -0.1,
                                                              "nearest_kink_d": 10.0,
                                                              "flow": "down"}]}]}),
    "kinks.two_ball_check": Entry(
        lambda **kw: __import__("dem").analysis.kinks.two_ball_check(**kw),
        lambda: {"runs": pd.DataFrame({"gamma": [7.0], "kinks": [True]})}),
    "kinks.h0_over_l": Entry(lambda **kw: __import__("dem").analysis.kinks.h0_over_l(**kw),
                             lambda: {"gamma": 7.0}),
    "kinks.kink_columns": Entry(
        lambda **kw: __import__("dem").analysis.kinks.kink_columns(**kw),
        lambda: {"found": {"n": 1, "positions_over_d": [5.0], "spacing_over_d": None,
                           "period_two_bins": 3}}),
    "kinks.kinks_per_run": Entry(
        lambda **kw: __import__("dem").analysis.kinks.kinks_per_run(**kw),
        lambda: {"runs": pd.DataFrame({"gamma": [7.0], "seed": [0], "n_kinks": [1],
                                       "kink_positions_d": ["[5.0]"], "kink_spacing_d": [None],
                                       "period_two_bins": [3]})}),
    "onsets_per_seed": Entry(lambda **kw: __import__("dem").waves.onsets_per_seed(**kw),
                             lambda: {"runs": _wave_runs()}),
    "f2_range": Entry(lambda **kw: __import__("dem").waves.f2_range(**kw),
                      lambda: {"runs": _wave_runs()}),
    "dispersion_of_runs": Entry(lambda **kw: __import__("dem").waves.dispersion_of_runs(**kw),
                                lambda: {"runs": _wave_runs(), "diameter": 1e-3}),
    "plot_wavelengths": Entry(lambda **kw: __import__("dem").plot.plot_wavelengths(**kw),
                              lambda: {"runs": _wave_runs(), "diameter": 1e-3}),
    "plot_kink_spacing": Entry(lambda **kw: __import__("dem").plot.plot_kink_spacing(**kw),
                               lambda: {"gamma": [6.5, 7.0], "h0_over_l": [0.4, NAN]}),
    "studies.HopperDischarge": Entry(
        dem.studies.HopperDischarge,
        lambda: {"scene": dem.Scene.preset("table_8_1", width_d=5, n_particles=60),
                 "gammas": [2.0], "cycles": 4, "transient": 1}),
    "studies.ClosedHopper": Entry(
        dem.studies.ClosedHopper,
        lambda: {"scene": dem.Scene.preset("table_8_2"), "cycles": 6, "transient": 1}),
    "PhenomenaRecorder.for_simulation": Entry(
        dem.PhenomenaRecorder.for_simulation,
        lambda: {"sim": dem.Simulation(_small_scene(), samples_per_cycle=20, threads=1),
                 "cycles": 10, "transient": 2}),
    "bin_velocity": Entry(lambda **kw: __import__("dem").waves.bin_velocity(**kw),
                          lambda: dict(positions=[[0.01, 5e-4], [0.03, 2e-3]],
                                       velocities=[[0.0, 0.1], [0.1, 0.0]], masses=[1e-6, 1e-6],
                                       radii=[5e-4, 5e-4], width=0.04, n_bins=2)),
    "bin_spectra": Entry(lambda **kw: __import__("dem").waves.bin_spectra(**kw),
                         lambda: {"series": _series()}),
    "subharmonic_peaks": Entry(lambda **kw: __import__("dem").waves.subharmonic_peaks(**kw),
                               lambda: {"spectra": _spectra()}),
    "surface_waves": Entry(lambda **kw: __import__("dem").waves.surface_waves(**kw),
                           lambda: dict(profile=_wave_profiles(), width=0.04, periodic=True)),
    "kinks": Entry(lambda **kw: __import__("dem").waves.kinks(**kw),
                   lambda: {"series": _series()}),
    "standing_wave": Entry(lambda **kw: __import__("dem").waves.standing_wave(**kw),
                           lambda: dict(profile=_wave_profiles(), width=0.04, periodic=True)),
    "harmonic_wave": Entry(lambda **kw: __import__("dem").waves.harmonic_wave(**kw),
                           lambda: dict(profile=_wave_profiles(), width=0.04, periodic=True)),
    "harmonic_wave_windows": Entry(
        lambda **kw: __import__("dem").waves.harmonic_wave_windows(**kw),
        lambda: dict(profile=_wave_profiles(), width=0.04, periodic=True, window_cycles=8,
                     step_cycles=4)),
    "wave_shape": Entry(lambda **kw: __import__("dem").waves.wave_shape(**kw),
                        lambda: dict(profile=_wave_profiles(), width=0.04, periodic=True)),
    "wave_shape_calibration": Entry(
        lambda **kw: __import__("dem").waves.wave_shape_calibration(**kw),
        lambda: dict(n_peaks=(3,), amplitudes=(3e-3,), seeds=(0,), cycles=16, columns=60)),
    "synthetic_surface": Entry(lambda **kw: __import__("dem").waves.synthetic_surface(**kw),
                               lambda: dict(n_peaks=3, cycles=8, columns=40, width=0.04)),
    "predicted_modes": Entry(lambda **kw: __import__("dem").waves.predicted_modes(**kw),
                             lambda: dict(frequency=[10.0, 15.0], width=0.2, diameter=1e-3)),
    "synthetic_dispersion": Entry(lambda **kw: __import__("dem").waves.synthetic_dispersion(**kw),
                                  lambda: dict(frequency=[10.0, 15.0], width=0.2, diameter=1e-3,
                                               lambda0_over_d=19.3, g_eff_m_s2=4.7)),
    "fit_dispersion_quantised": Entry(
        lambda **kw: __import__("dem").waves.fit_dispersion_quantised(**kw),
        lambda: dict(frequency=[10.0, 12.0, 15.0], n_peaks=[3.0, 4.0, 5.0], width=0.2,
                     diameter=1e-3)),
    "dispersion_quantised_of_runs": Entry(
        lambda **kw: __import__("dem").waves.dispersion_quantised_of_runs(**kw),
        lambda: dict(runs=pd.DataFrame({"frequency": [10.0, 15.0], "width_d": 200.0,
                                        "surface_subharmonic": ["f/2", "f/2"],
                                        "surface_n_peaks": [3.0, 5.0]}), diameter=1e-3)),
    "studies.waves.harmonic_columns": Entry(
        lambda **kw: __import__("dem").studies.waves.harmonic_columns(**kw),
        lambda: {"path": "/nonexistent/series.nc", "d_mean": 1e-3}),
    "studies.waves.shape_columns": Entry(
        lambda **kw: __import__("dem").studies.waves.shape_columns(**kw),
        lambda: {"path": "/nonexistent/series.nc", "d_mean": 1e-3}),
    "studies.waves.shape_summary": Entry(
        lambda **kw: __import__("dem").studies.waves.shape_summary(**kw),
        lambda: {"shapes": [dict(frequency=10.0, seed=0, shape="cusped", cusp_index=0.2,
                                 cusp_index_error=0.01)]}),
    "plot_wave_shapes": Entry(lambda **kw: __import__("dem").plot.plot_wave_shapes(**kw),
                              lambda: {"shapes": []}),
    "thesis_range": Entry(lambda **kw: __import__("dem").waves.thesis_range(**kw),
                          lambda: {"name": "standing_f2"}),
    "f2_signals": Entry(lambda **kw: __import__("dem").waves.f2_signals(**kw),
                        lambda: {"runs": _wave_runs().assign(standing_f2=[True, False, False])}),
    "studies.convection.compact_run_series": Entry(
        lambda **kw: __import__("dem").studies.convection.compact_run_series(**kw),
        lambda: {"path": _compact_file()}),
    "f4_signals": Entry(lambda **kw: __import__("dem").waves.f4_signals(**kw),
                        lambda: {"runs": _wave_runs().assign(harmonic_f4=[True, False, False])}),
    "PhaseMapResult.with_harmonic_waves": Entry(
        lambda **kw: __import__("dem").studies.PhaseMapResult(_phase_map_table()
                                                              ).with_harmonic_waves(**kw),
        lambda: {}),
    "studies.base.Runs": Entry(lambda **kw: __import__("dem").studies.base.Runs(**kw),
                               lambda: {"store": None}),
    "studies.phase_map.standing_columns": Entry(
        lambda **kw: __import__("dem").studies.phase_map.standing_columns(**kw),
        lambda: {"path": "/nonexistent/series.nc", "d_mean": 1e-3}),
    "classify_phenomena": Entry(lambda **kw: __import__("dem").waves.classify_phenomena(**kw),
                                lambda: dict(flights=pd.DataFrame({"flight_time": [0.6] * 6}))),
    "phase_map": Entry(lambda **kw: __import__("dem").waves.phase_map(**kw),
                       lambda: {"runs": pd.DataFrame({"gamma": [1.0, 2.0], "kinks": [False, True]})}),
    "phenomenon_ranges": Entry(lambda **kw: __import__("dem").waves.phenomenon_ranges(**kw),
                               lambda: {"pmap": _pmap()}),
    "fit_dispersion": Entry(lambda **kw: __import__("dem").waves.fit_dispersion(**kw),
                            lambda: dict(frequency=[10.0, 12.0, 15.0],
                                         wavelength=[0.066, 0.052, 0.040], diameter=1e-3)),
    "dispersion_law": Entry(lambda **kw: __import__("dem").waves.dispersion_law(**kw),
                            lambda: dict(frequency=[10.0, 15.0], lambda0_over_d=19.3,
                                         g_eff_m_s2=4.7, diameter=1e-3)),
    "plot_dispersion": Entry(lambda **kw: __import__("dem").plot.plot_dispersion(**kw),
                             lambda: dict(frequency=[10.0, 12.0, 15.0],
                                          wavelength=[0.066, 0.052, 0.040], diameter=1e-3)),
    "plot_bin_spectra": Entry(lambda **kw: __import__("dem").plot.plot_bin_spectra(**kw),
                              lambda: {"spectra": _spectra(), "peaks": _peaks()}),
    "plot_surface_waves": Entry(lambda **kw: __import__("dem").plot.plot_surface_waves(**kw),
                                lambda: {"waves": _surface()}),
    "plot_kinks": Entry(lambda **kw: __import__("dem").plot.plot_kinks(**kw),
                        lambda: {"k": _kinks()}),
    "plot_phase_map": Entry(lambda **kw: __import__("dem").plot.plot_phase_map(**kw),
                            lambda: {"pmap": _pmap()}),
    # dem.plot: each call on the Agg backend, rendered, summarised (see drawn)
    "plot.draw_bed": Entry(drawn(dplot.draw_bed), lambda: {"source": _snap()}),
    "plot.animate": Entry(drawn(dplot.animate),
                          lambda: {"snapshots": [_snap(seed=0), _snap(seed=1)],
                                   "path": Make(scratch("movie.gif")), "fps": 5.0, "dpi": 20.0}),
    "plot.plot_probes": Entry(drawn(dplot.plot_probes),
                              lambda: {"probes": _plot_probes(), "weight": 1.0}),
    "plot.plot_comparison": Entry(drawn(dplot.plot_comparison),
                                  lambda: {"table": _comparison()()}),
    "plot.plot_sweep_shift": Entry(drawn(dplot.plot_sweep_shift),
                                   lambda: {"shift": sweep_shift(_runs(), _runs())}),
    "plot.plot_flight_kinds": Entry(drawn(dplot.plot_flight_kinds),
                                    lambda: {"beds": {10: (_runs(), _deep_summary())}}),
    "plot.plot_threshold_signals": Entry(drawn(dplot.plot_threshold_signals),
                                         lambda: {"beds": {"h0/d 10": (_runs(), _deep_summary())}}),
    "plot.save_figure": Entry(drawn(dplot.save_figure),
                              lambda: {"fig": Make(new_figure), "path": Make(scratch("f.png")),
                                       "dpi": 20.0}),
}


# ---------------------------------------------------------------- rows
@dataclass(frozen=True)
class Case:
    entry: str
    param: str                      # the argument set to ``value`` ('' for none)
    value: Any
    raises: bool                    # True: ValueError/TypeError naming ``names``
    names: str = ""                 # text the message must contain (default: param)
    check: Callable | None = None   # for a good call: extra check of the result
    isolate: bool = False           # run in a child process with a time limit
    slow: bool = False
    timeout: float = 120.0
    label: str = ""

    @property
    def id(self) -> str:
        v = self.label or (repr(self.value) if not isinstance(self.value, (pd.DataFrame, dict, list))
                           else type(self.value).__name__)
        # no memory address in an id ("<function <lambda> at 0x7f...>"): the ids must be the
        # same in every process (pytest-xdist's workers collect the same tests)
        v = re.sub(r" at 0x[0-9a-fA-F]+", "", v)
        return f"{self.entry}:{self.param}={v[:40]}:{'raises' if self.raises else 'works'}"


def bad(entry, param, value, names="", **kw) -> Case:
    return Case(entry, param, value, True, names, **kw)


def good(entry, param, value, check=None, **kw) -> Case:
    return Case(entry, param, value, False, check=check, **kw)


def _round_trips(sc) -> bool:
    return dem.Scene.from_toml_text(sc.to_toml()) == sc


# Scene fields: (when 0, when -1, when 1e300) -> raises?; a valid value for the numpy rows.
# Some refusals name dt rather than the field: ks_pp = 0 makes the default dt (from the
# pair springs, 2.20) exceed the stability limit set by the stiffer wall springs, and a
# huge wall spring does the same; the message says "lower dt_fraction or set dt".
R, OK = True, False
NAMES = {("ks_ratio_pp", 0.0): "dt", ("ks_pp", 0.0): "dt", ("ks_ratio_pw", HUGE): "dt",
         ("kn_pw", HUGE): "dt", ("ks_pw", HUGE): "dt"}
FLOAT_FIELDS = {
    "d_min": (R, R, R, 1.0e-3), "d_max": (R, R, R, 1.1e-3), "density": (R, R, OK, 2000.0),
    "width": (R, R, OK, 0.05), "frequency": (R, R, R, 15.0), "gamma": (OK, R, OK, 3.0),
    "gamma_h": (OK, R, OK, 0.3), "gravity": (R, R, OK, 9.0), "tilt_deg": (OK, OK, R, 5.0),
    "e_pp": (R, R, R, 0.5), "e_pw": (R, R, R, 0.5), "mu_pp": (OK, R, OK, 0.5),
    "mu_pw": (OK, R, OK, 0.5), "overlap": (R, R, R, 0.02), "ks_ratio_pp": (R, R, OK, 0.5),
    "ks_ratio_pw": (OK, R, R, 0.5), "dt_fraction": (R, R, R, 0.05), "init_speed": (OK, R, OK, 0.1),
    "settle_time": (OK, R, OK, 0.1), "skin": (R, R, R, 0.5),
}
OPTIONAL_FIELDS = {
    "lid": (R, R, OK, 0.05), "wall_height": (R, R, OK, 0.5), "impact_velocity": (R, R, R, 0.5),
    "kn_pp": (R, R, OK, 6e3), "kn_pw": (R, R, R, 1.2e4), "nu_pp": (OK, R, OK, 1e-2),
    "nu_pw": (OK, R, OK, 2e-2), "ks_pp": (R, R, OK, 5e3), "ks_pw": (OK, R, R, 1e3),
    "dt": (R, R, R, 1e-6), "hopper_angle_deg": (OK, R, R, 45.0),
}
CHOICES = {"lateral": "periodic", "dt_policy": "raise", "integrator": "verlet", "source": "printed"}


def _scene_cases() -> list[Case]:
    out = []
    for name, (zero, neg, huge, valid) in {**FLOAT_FIELDS, **OPTIONAL_FIELDS}.items():
        for v in (NAN, INF, -INF, "1.0", True, [valid], 10**400):
            out.append(bad("Scene", name, v))
        out += [Case("Scene", name, 0.0, zero, NAMES.get((name, 0.0), "")),
                Case("Scene", name, -1.0, neg), Case("Scene", name, HUGE, huge, NAMES.get((name, HUGE), "")),
                good("Scene", name, np.float32(valid), _round_trips),
                good("Scene", name, np.float64(valid), _round_trips),
                Case("Scene", name, None, name in FLOAT_FIELDS)]
        if name in ("d_min", "gamma", "lid", "dt"):
            out.append(bad("Scene.replace", name, NAN))
    for v in (NAN, 2.5, True, "10", -1, 0, np.float64(10.0), 10**12, None):
        out.append(bad("Scene", "n_particles", v))
    out += [good("Scene", "n_particles", np.int64(10), _round_trips),
            good("Scene", "n_particles", np.int32(10), _round_trips)]
    for v in (NAN, 2.5, True, "3", -1, None):
        out.append(bad("Scene", "seed", v))
    out += [good("Scene", "seed", np.int64(7), _round_trips),
            good("Scene", "seed", 10**30, _round_trips)]
    for name, valid in CHOICES.items():
        for v in (5, None, "", "nonsense", b"walls"):
            out.append(bad("Scene", name, v))
        out.append(good("Scene", name, np.str_(valid), _round_trips))
    for v in (5, None, b"x"):
        out.append(bad("Scene", "name", v))
    for v in ("", np.str_("bed"), "C:\\temp\\u", 'q"uote\n\x00'):
        out.append(good("Scene", "name", v, _round_trips))
    out += [bad("Scene", "extra", v) for v in (5, None, [1])]
    out.append(good("Scene", "extra", {"note": 1}))
    return out


def _four_half_cycle_flights(df) -> bool:
    return len(df) == 4 and np.allclose(df.flight_time, 0.5, atol=0.025) and _finite_frame(df)


def _finite_frame(df) -> bool:
    num = df.select_dtypes("number")
    return bool(np.isfinite(num.to_numpy()).all())


CASES: list[Case] = _scene_cases() + [
    # Scene.preset
    *[bad("Scene.preset", "name", v) for v in (NAN, None, 5, "table_9_9", "experiments_2_1",
                                               ["table_4_1"])],
    bad("Scene.preset", "printed", "yes"), good("Scene.preset", "printed", np.bool_(True)),
    # table_4_1 has no variant; Table 3.1's is "appendix_ii" (tests/dem/test_dem_scene.py)
    *[bad("Scene.preset", "variant", v) for v in ("appendix_ii", "x", 5, ["appendix_ii"], NAN)],
    good("Scene.preset", "variant", None, lambda sc: "variant" not in sc.extra),
    bad("Scene.preset", "colour", "red"), bad("Scene.preset", "gamma", NAN),
    good("Scene.preset", "gamma", np.float32(3.0), lambda sc: sc.gamma == 3.0),
    good("Scene.preset", "n_particles", np.int64(50), _round_trips),
    *[bad("Scene.preset", "width_d", v) for v in (NAN, 0.0, -3.0, "40", [40])],
    *[bad("Scene.preset", "h0_d", v) for v in (NAN, 0.0, float("inf"), "10")],
    good("Scene.preset", "width_d", np.float32(40.0), lambda sc: sc.n_particles == 100),
    good("Scene.preset", "h0_d", 20, lambda sc: sc.n_particles == round(sc.width / sc.d_mean * 20)),
    # TOML text
    *[bad("Scene.from_toml_text", "text", v) for v in (None, 5, b"[scene]\n", "[scene\n",
                                                       "n_particles = \n")],
    *[bad("Scene.from_toml_text", "text", t, names=k, label=t.strip()) for t, k in (
        ("[scene]\ngamma = nan\n", "gamma"), ("[scene]\ngamma = inf\n", "gamma"),
        ("[scene]\nn_particles = 1e3\n", "n_particles"), ("[scene]\nn_particles = true\n", "n_particles"),
        ("[scene]\ndensity = '2500'\n", "density"), ("[scene]\nextra = 5\n", "extra"),
        ("[scene]\ncolour = 'red'\n", "colour"), ("scene = 5\n", "scene"),
        ("[scene]\nlid = -1.0\n", "lid"), ("[scene]\nwidth = 1e400\n", "width"))],
    good("Scene.from_toml_text", "text",
         dem.Scene.preset("table_4_1", n_particles=np.int64(50), gamma=np.float32(2.5)).to_toml(),
         lambda sc: sc.n_particles == 50 and sc.gamma == 2.5, label="to_toml of numpy scalars"),
    *[bad("Scene.from_dict", "data", v) for v in (None, 5, [("gamma", 2.0)])],
    bad("Scene.from_dict", "data", {"gamma": "x"}, names="gamma"),
    # grid / point_key / run_sweep (all refused before a process starts)
    *[bad("grid", "gamma", v) for v in (2.0, "abc", [], np.array([]), [object()], None)],
    good("grid", "gamma", np.linspace(1, 2, 3), lambda p: len(p) == 3),
    good("grid", "gamma", [[1, 2], [3]], lambda p: len(p) == 2),
    bad("point_key", "point", {"x": object()}, names="'x'"),
    good("point_key", "point", {"gamma": np.float64(2.0), "seed": np.int64(1)},
         lambda k: k == point_key({"gamma": 2, "seed": 1})),
    *[bad("run_sweep", "func", v) for v in (None, 5, lambda x: {"y": x})],
    *[bad("run_sweep", "points", v) for v in ([], 5, [5], {"x": 1}, None)],
    bad("run_sweep", "points", [{"x": object()}], names="'x'"),
    bad("run_sweep", "points", [{"x": 1}, {"x": "a"}], names="'x'"),
    *[bad("run_sweep", "workers", v) for v in (0, -1, 1.5, True, "2", NAN, 10**6)],
    *[bad("run_sweep", "threads", v) for v in (0, -1, 1.5, True, "2", 10**6)],
    bad("run_sweep", "progress", "yes"), bad("run_sweep", "path", 5),
    bad("run_sweep", "path", "/nonexistent_dir_xyz/s.parquet"),
    bad("run_sweep", "path", os.path.dirname(os.path.abspath(__file__))),
    good("run_sweep", "workers", np.int64(1), lambda df: list(df.y) == [2.0] and df.error.isna().all()),
    *[bad("run_sweep", "points", [{c: 1.0}], names=f"'{c}'") for c in (
        "error", "point_key", "traceback", "signal", "threads", "code_version")],
    *[bad("run_sweep", "points", [{"x": v}], names="'x'") for v in (2 ** 64, -2 ** 63 - 1,
                                                                   [1, 2 ** 70])],
    good("run_sweep", "func", _own_error,
         lambda df: "['error']" in df.error[0] and "named like columns" in df.error[0],
         label="an output named error"),
    # scene files (S11, S20, X10)
    *[bad("Scene.from_toml_text", "text", t, names=k, label=lab) for t, k, lab in (
        ("", "no [scene]", "empty"), ("# nothing\n", "no [scene]", "only a comment"),
        ("[scene]\ngamma = 2.0\n[run]\ncycles = 3\n", "run", "a [run] table"),
        ("gamma = 2.0\n[run]\ncycles = 3\n", "run", "flat keys and a [run] table"))],
    good("Scene.from_toml_text", "text", "gamma = 2.5\n", lambda sc: sc.gamma == 2.5,
         label="flat scene keys"),
    *[bad("Scene.from_toml", "path", Make(_toml_file(b)), names="scene.toml", label=lab)
      for b, lab in ((b"", "empty file"), (b"PK\x03\x04\x14\x00\x00\x08\xff\xfe", "binary"),
                     (b"[scene]\n[run]\n", "a [run] table"))],
    bad("Scene.from_toml", "path", Make(_npz_file), names="snap.npz", label="a snapshot"),
    good("Scene.from_toml", "", None, lambda sc: sc.gamma == 2.0),
    # snapshot files (D22, X01, L04, L05, F-snapcorrupt, F-snap)
    *[bad("export.read_snapshot", "source", Make(_npz_damaged(h)), names="snap.npz",
          label=f"a {h} file") for h in ("truncated", "overwritten")],
    bad("export.read_snapshot", "source", Make(_npz_nan), names="'pos'", label="NaN in pos"),
    *[bad("export.read_snapshot", "source", Make(lambda k=k: _snap_nan(k)), names=f"'{k}'",
          label=f"NaN in {k}") for k in ("pos", "vel", "omega", "radius", "mass")],
    good("export.read_snapshot", "", None, lambda b: b.positions.shape == (20, 2)),
    bad("export.export", "source", Make(_npz_nan), names="'pos'", label="NaN in pos"),
    bad("export.export", "source", Make(_npz_damaged("truncated")), names="snap.npz",
        label="a truncated file"),
    good("export.export", "", None, lambda p: p.stat().st_size > 0),
    # fields (D01, D11, D13) and the convection profiles (D17)
    bad("fields.Grid", "cell_size", 1e-7),
    bad("fields.Grid", "width,height,cell_size", (1e-3, 1.0, 1e-7), names="cell_size",
        label="745 GiB of cells"),
    good("fields.Grid", "cell_size", 1e-5, lambda g: g.nx * g.ny == 10 ** 6),
    bad("fields.load_field", "path", Make(_field_without_v), names="'v'", label="no v"),
    bad("convection.vertical_profile", "field", _ltv_field().drop_vars("v"), names="'v'",
        label="no v"),
    good("convection.vertical_profile", "", None, lambda p: p.sizes["x"] == 10),
    bad("fields.combine", "fields", [_ltv_field(), _ltv_field(2e-3)], names="one grid",
        label="a 1 mm and a 2 mm grid"),
    good("fields.combine", "", None, lambda ds: int(ds.n_cycles) == 6),
    *[bad("convection.profile_cosh", "B", v) for v in (1e308, -1e308)],
    bad("convection.profile_cosh", "B,x_c", (1e10, 1e-6), names="x_c", label="a tiny x_c"),
    good("convection.profile_cosh", "B", 1e300, lambda v: np.all(np.isfinite(v)),
         label="a huge but finite profile"),
    # figs 5.6, 5.7, 5.17 (issue 30)
    bad("convection.linearity", "values", np.ones(5), names="one length"),
    bad("convection.linearity", "y", np.ones(6), names="y must span"),
    bad("convection.linearity", "replicates", np.ones((1, 6))),
    bad("convection.entry_velocity", "side", "middle"),
    bad("convection.entry_velocity", "x", 1.0),
    bad("convection.entry_velocity", "height", -1.0),
    bad("convection.entry_velocity", "n_sigma", 0.0),
    bad("convection.entry_velocity", "field", _ltv_field().drop_vars("u"), names="'u'",
        label="no u"),
    bad("convection.centreline_velocity", "height", 0.0),
    bad("convection.centreline_velocity", "x", -1.0),
    bad("convection.centreline_velocity", "min_occupancy", 2.0),
    bad("convection.downward_flow_profile", "side", "up"),
    bad("convection.downward_flow_profile", "w", 0.0),
    bad("convection.impact_phase", "column", "lid"),
    bad("convection.impact_phase", "table", [1, 2], names="wall_shear_by_phase"),
    bad("convection.bottom_gap", "phase", 0.5),
    bad("convection.bottom_gap", "quantile", 0.0),
    bad("convection.bottom_gap", "wall_fraction", 0.9),
    bad("convection.bottom_gap", "phase_field", [1], names="PhaseVelocity"),
    good("convection.bottom_gap", "", None, lambda g: abs(g["walls"] - 1e-3) < 1e-12),
    bad("convection.settled_layer", "threshold", -1.0),
    bad("convection.settled_layer", "phase", 0.5),
    bad("convection.settled_layer", "min_number", 0.0),
    bad("convection.settled_layer", "phase_field", xr_empty(), names="PhaseVelocity",
        label="no vy"),
    good("convection.settled_layer", "", None, lambda r: r["through"] == 1.0),
    # lammps dumps (D29)
    *[bad("lammps.read_dump", "path", Make(_dump(t)), names="dump.txt", label=lab) for t, lab in (
        (_DUMP_HEAD + "1 0.1 0.2\n2 0.3\n", "a short last row"),
        (_DUMP_HEAD + "1 0.1 0.2\n", "a missing row"),
        (_DUMP_HEAD[:40], "cut in the header"),
        ("ITEM: TIMESTEP\n", "cut after TIMESTEP"),
        (_DUMP_HEAD.replace("\n2\n", "\ntwo\n", 1), "a word for the atom count"),
        ("", "empty"))],
    good("lammps.read_dump", "", None, lambda df: len(df) == 2),
    # measure.detect_flights
    *[bad("detect_flights", "floor_force", v) for v in (
        np.where(np.arange(400) == 7, NAN, 1.0), np.where(np.arange(400) == 7, INF, 1.0),
        np.where(np.arange(400) == 7, -INF, 1.0), [], np.ones((2, 200)), "abc", np.ones(399))],
    *[bad("detect_flights", "time", v) for v in (np.where(np.arange(400) == 3, NAN, np.arange(400.0)),
                                                  np.arange(400.0)[::-1], np.zeros(400), "abc")],
    *[bad("detect_flights", "weight", v) for v in (0.0, -1.0, NAN, INF, True, "1")],
    *[bad("detect_flights", "frequency", v) for v in (0.0, -20.0, NAN, INF, True, "20")],
    *[bad("detect_flights", "threshold", v) for v in (0.0, 1.0, NAN, -0.1)],
    *[bad("detect_flights", "min_flight", v) for v in (-1.0, NAN)],
    good("detect_flights", "weight", np.float32(1.0), lambda df: _four_half_cycle_flights(df)),
    good("detect_flights", "frequency", np.int64(20), lambda df: _four_half_cycle_flights(df)),
    good("detect_flights", "weight", HUGE, _finite_frame),
    # classify_period, alternation
    *[bad("classify_period", "flight_times", v) for v in (
        [], [1.0], [1.0, 2.0, NAN, 1.0], [1.0, INF, 1.0], [0.5, -0.5, 0.5], "abc", np.ones((3, 3)))],
    *[bad("classify_period", "tol", v) for v in (0.0, -1.0, NAN, "0.1")],
    *[bad("classify_period", "max_period", v) for v in (0, 2.5, True, NAN)],
    *[bad("classify_period", "takeoff", v) for v in ([0, 1], [0, 1, 2, NAN, 4, 5], [5, 4, 3, 2, 1, 0])],
    good("classify_period", "tol", np.float32(0.03), lambda r: r["kind"] == "period-1"),
    good("classify_period", "flight_times", np.full(6, HUGE, np.float64),
         lambda r: r["flights_per_repeat"] == 1),
    good("classify_period", "max_period", 10**9, lambda r: r["kind"] == "period-1"),
    *[bad("alternation", "flight_times", v) for v in ([1.0] * 3, [1.0, NAN, 1.0, 1.0], [INF] * 4,
                                                      [-1.0] * 4, "abcd")],
    good("alternation", "flight_times", np.array([0.6, 1.0] * 3, np.float32),
         lambda a: a == pytest.approx(0.4, abs=1e-6)),
    # expansion, temperature_cycles
    *[bad("expansion", "frequency", v) for v in (0.0, -20.0, NAN, INF, True, "20")],
    *[bad("expansion", "gamma", v) for v in (NAN, -1.0, "2")],
    *[bad("expansion", "h_cm0", v) for v in (NAN, -1.0)],
    *[bad("expansion", "g", v) for v in (0.0, NAN)],
    *[bad("expansion", "start_cycle", v) for v in (NAN, HUGE)],
    *[bad("expansion", "probes", v) for v in (None, {"cycle": [1.0]}, _probes().iloc[:0],
                                              _probes().drop(columns="com_height"),
                                              _probes().assign(com_height=NAN))],
    good("expansion", "frequency", np.float32(20.0), lambda e: math.isfinite(e["expansion"])),
    *[bad("temperature_cycles", "probes", v) for v in (None, _probes().iloc[:0],
                                                       _probes().assign(temperature=INF))],
    *[bad("temperature_cycles", "dissipated_fraction", v) for v in (NAN, 2.0, -0.1)],
    good("temperature_cycles", "dissipated_fraction", np.float64(0.5), _finite_frame),
    *[bad("temperature_cycles", "criterion", v) for v in ("peak", "", None, 1)],
    good("temperature_cycles", "criterion", "floor", lambda f: "decades" in f),
    # threshold locators
    *[bad("first_crossing", "x", v) for v in ([1.0, NAN, 3.0], [3.0, 2.0, 1.0], "abc")],
    *[bad("first_crossing", "y", v) for v in ([0.0, 0.2], np.ones((3, 1)))],
    *[bad("first_crossing", "level", v) for v in (NAN, INF, "0.1")],
    *[bad("first_crossing", "start", v) for v in (-1, 1.5, True)],
    bad("first_crossing", "rising", "yes"),
    good("first_crossing", "level", np.float32(0.1), lambda r: r[0] == pytest.approx(1.5)),
    *[bad("flights_per_cycle", "runs", v) for v in (None, _runs().drop(columns="all_flights"),
                                                    _runs().assign(cycles=4.0))],
    *[bad("flight_thresholds", "summary", v) for v in (None, pd.DataFrame({"x": [1.0]}))],
    *[bad("flight_thresholds", p, v) for p in ("alternation_level", "rate_level", "long_flight")
      for v in (NAN, -1.0, 0.0)],
    *[bad("seed_thresholds", "runs", v) for v in (None, _runs().drop(columns="seed"),
                                                  _runs().assign(error="SimulationError"))],
    *[bad("seed_thresholds", p, v) for p in ("alternation_level", "rate_level")
      for v in (NAN, -1.0, 0.0)],
    *[bad(e, "sustained", v) for e in ("seed_thresholds", "flight_thresholds", "first_crossing")
      for v in (0, -1, 1.5, "2", True)],
    good("seed_thresholds", "runs", _runs(),
         lambda r: r["gamma_prime"]["crossed"] == 1 and r["by_seed"][0]["gamma_prime"] == 2.5),
    *[bad("summarize", "runs", v) for v in (None, pd.DataFrame({"x": [1.0]}))],
    *[bad("summarize", "restitution", v) for v in (NAN, 2.0, -0.5)],
    *[bad("summarize", "gammas", v) for v in ([NAN], [-1.0], "2", [])],
    bad("summarize", "tol", 0.0),
    *[bad("sweep_shift", "before", v) for v in (None, [1.0], pd.DataFrame({"x": [1.0]}))],
    *[bad("studies.FlightsResult.shift_from", "before", v) for v in (None, Make(_runs))],
    *[bad("studies.FlightsResult.shift_from", "alpha", v) for v in (0.0, 1.5, NAN)],
    good("studies.FlightsResult.shift_from", "alpha", 0.1,
         lambda d: d["tests"] == 0 and d["kind_changed"] == [] and len(d["table"]) == 2),
    bad("sweep_shift", "after", Make(lambda: _runs().assign(gamma=[5.0, 6.0])),
        names="in common", label="no Gamma in common"),
    *[bad("sweep_shift", "alpha", v) for v in (0.0, 1.0, -1.0, NAN, "0.05")],
    good("sweep_shift", "alpha", 0.5, lambda t: list(t.gamma) == [2.0, 3.0]
         and not t.moved.any() and (t.flights_per_cycle_shift == 0).all()),
    good("summarize", "restitution", np.float32(0.5), lambda s: list(s.dem_kind) == ["period-1", "period-2"]),
    *[bad("run_kinds", "runs", v) for v in (None, [1, 2])], bad("run_kinds", "tol", NAN),
    # compare and the runs behind it: refused before any run
    *[bad("compare", "gammas", v) for v in ([NAN], [-2.0], ["x"], "2.0", [], [[2.0, 3.0]], [INF])],
    *[bad("compare", "seeds", v) for v in (5, (-1,), (), (1.5,), (True,), "01")],
    *[bad("compare", "cycles", v) for v in (0, -1, NAN, INF)],
    *[bad("compare", "threshold", v) for v in (NAN, 0.0, 1.0, -0.1, "0.02")],
    *[bad("compare", "min_flight", v) for v in (NAN, -0.1, INF, None)],
    *[bad("compare", "transient_cycles", v) for v in (5, -1, NAN)],
    *[bad("compare", "samples_per_cycle", v) for v in (0, 2.5, True)],
    *[bad("compare", "restitution", v) for v in (NAN, 2.0)],
    *[bad("compare", "scene", v) for v in ("table_4_1", None)],
    bad("compare", "workers", 0), bad("compare", "threads", 0), bad("compare", "threads", 10**6),
    good("compare", "gammas", np.array([2.0]), lambda c: len(c.summary) == 1 and c.summary.n_failed[0] == 0,
         isolate=True, slow=True),
    *[bad("measure_flights", p, v) for p, v in (("scene", None), ("cycles", 0), ("cycles", NAN),
                                                 ("transient_cycles", 5), ("samples_per_cycle", 0),
                                                 ("threshold", 1.5), ("min_flight", NAN),
                                                 ("tol", 0.0))],
    *[bad("effective_restitution", p, v) for p, v in (
        ("scene", None), ("drop_height", 0.0), ("drop_height", NAN), ("drop_height", -1.0),
        ("samples", 0), ("samples", -3), ("samples", 2.5), ("samples", True), ("dilation", NAN),
        ("dilation", 11.0))],
    *[bad("rest_height", p, v) for p, v in (("scene", None), ("scene", "table_4_1"),
                                             ("settle_time", NAN), ("settle_time", -1.0),
                                             ("settle_time", "0.1"))],
    good("rest_height", "settle_time", np.float32(0.0), lambda h: 0 < h < 0.01),
    # parameters and tables
    *[bad("contact_parameters", "restitution", v) for v in (NAN, 0.0, 1.5, -0.5, "0.8", True)],
    *[bad("contact_parameters", "overlap", v) for v in (0.0, NAN, -0.1)],
    *[bad("contact_parameters", "impact_velocity", v) for v in (0.0, NAN, HUGE)],
    *[bad("contact_parameters", "diameter", v) for v in (0.0, -1e-3, NAN, HUGE)],
    *[bad("contact_parameters", "density", v) for v in (0.0, INF)],
    bad("contact_parameters", "wall", "yes"), bad("contact_parameters", "ks_ratio", -1.0),
    good("contact_parameters", "restitution", np.float32(0.8),
         lambda p: all(math.isfinite(getattr(p, f.name)) for f in dataclasses.fields(p))),
    good("contact_parameters", "restitution", 1.0, lambda p: p.nu == 0.0),
    *[bad("time_step", p, v) for p, v in (("kn", 0.0), ("kn", NAN), ("kn", -1.0), ("ks", -1.0),
                                           ("ks", NAN), ("fraction", 0.0), ("fraction", 2.0),
                                           ("diameter", NAN), ("density", 0.0))],
    good("time_step", "kn", np.float64(HUGE), lambda dt: 0 < dt < 1e-100),
    good("time_step", "kn", np.float32(5.289e3), lambda dt: dt == pytest.approx(2.552e-6, rel=1e-3)),
    *[bad("particle_mass", p, v) for p, v in (("diameter", NAN), ("diameter", 0.0), ("diameter", -1.0),
                                               ("diameter", "1"), ("diameter", HUGE),
                                               ("density", INF), ("density", True))],
    good("particle_mass", "diameter", np.float32(1e-3), lambda m: m == pytest.approx(1.309e-6, rel=1e-3)),
    *[bad("particle_inertia", p, v) for p, v in (("diameter", NAN), ("diameter", -1.0),
                                                  ("density", 0.0))],
    *[bad("thesis_table", "name", v) for v in (None, 5, "table_9_9", ["table_2_3"])],
    good("thesis_table", "name", np.str_("table_2_3"), lambda t: t["N"] == 1000),
    good("table_names", "", None, lambda n: set(dem.PRESETS) < set(n)),
    # Simulation and its methods
    *[bad("Simulation", "scene", v) for v in (None, "table_4_1", {"gamma": 2.0})],
    *[bad("Simulation", "samples_per_cycle", v) for v in (0, -1, 2.5, True, "20", NAN)],
    *[bad("Simulation", "threads", v) for v in (0, -2, 1.5, True, "2")],
    good("Simulation", "samples_per_cycle", np.int64(10), lambda sim: sim.samples_per_cycle == 10),
    good("Simulation", "threads", np.int32(1), lambda sim: sim.threads == 1),
    *[bad("Simulation", "sort_every", v) for v in (-1, 1.5, True, "10", NAN)],
    good("Simulation", "sort_every", np.int64(1000), lambda sim: sim.sort_every == 1000),
    bad("Simulation.from_state", "sort_every", -5),
    *[bad("Simulation.from_state", "positions", v) for v in ([], [[0.0, 0.0, 0.0]], [[NAN, 0.001]],
                                                            "abc", np.zeros((2, 2, 2)))],
    *[bad("Simulation.from_state", "velocities", v) for v in ([[0.0, 0.0]], [[INF, 0], [0, 0]])],
    *[bad("Simulation.from_state", "spins", v) for v in ([0.0], [NAN, 0.0])],
    *[bad("Simulation.from_state", "diameters", v) for v in ([1e-3], [NAN, 1e-3], [0.0, 1e-3],
                                                            [5e-3, 5e-3], [-1e-3, 1e-3])],
    bad("Simulation.from_state", "scene", None),
    # positions against the container and each other (issue 31: M19-M23, X06, RW210, M24)
    *[bad("Simulation.from_state", "positions", v, label=lab) for v, lab in (
        ([[0.002, -0.001], [0.006, 0.001]], "below the floor"),
        ([[0.002, 0.00015], [0.006, 0.001]], "deep in the floor"),
        ([[0.002, 0.001], [0.002, 0.001]], "coincident"),
        ([[0.002, 0.001], [0.0021, 0.001]], "90 % overlapping"),
        ([[0.002, 1e3], [0.006, 0.001]], "above the domain"))],
    *[bad("Simulation.from_state", "scene,positions", (_walls_scene(), v), names="positions",
          label=lab) for v, lab in (([[-0.003, 0.001], [0.006, 0.001]], "outside the walls"),
                                    ([[0.0001, 0.001], [0.006, 0.001]], "in a wall"),
                                    ([[0.0101, 0.001], [0.006, 0.001]], "in the right wall"))],
    bad("Simulation.from_state", "scene,positions",
        (dem.Scene.preset("table_4_1", lid=0.01, **SMALL), [[0.003, 0.0102], [0.006, 0.001]]),
        names="positions", label="above the lid"),
    good("Simulation.from_state", "positions", [[0.002, 0.000502], [0.0031, 0.001]],
         lambda sim: sim.scene.n_particles == 2, label="on the floor, touching"),
    good("Simulation.from_state", "diameters", np.array([1e-3, 1e-3]),
         lambda sim: sim.scene.n_particles == 2 and sim.radii[0] == 0.5e-3),
    *[bad("Simulation.run", "cycles", v) for v in (0, -1, NAN, INF, "2", None)],
    *[bad("Simulation.run", "checkpoint_every", v) for v in (0, -1, NAN)],
    *[bad("Simulation.run", "stop_after_samples", v) for v in (0, -1, 1.5, True)],
    *[bad("Simulation.run", "snapshot_phases", v) for v in ([-0.1], [7.0], [NAN], ["a"])],
    bad("Simulation.run", "observers", [5]),
    bad("Simulation.run", "checkpoint", "/proc/dem_no_write/ck.npz"),
    good("Simulation.run", "cycles", np.float32(0.2), lambda r: len(r.probes) == 2 and r.trustworthy),
    *[bad("Simulation.run_for", "cycles", v) for v in (0, -1, NAN, "1")],
    *[bad("Simulation.step", "n_steps", v) for v in (0, -5, 2.5, True, "5", NAN)],
    good("Simulation.step", "n_steps", np.int64(3)),
    *[bad("Simulation.set_state", p, v) for p, v in (("pos", [[0.0, 0.0]]), ("pos", "x"),
                                                      ("vel", np.full((30, 2), NAN)),
                                                      ("omega", np.zeros(29)),
                                                      ("diameters", np.zeros(30)),
                                                      ("diameters", np.full(30, NAN)))],
    bad("Simulation.set_state", "pos", np.full((30, 2), 0.003), names="pos",
        label="all discs at one point"),
    bad("Simulation.set_state", "positions", np.tile([0.003, -0.002], (30, 1)),
        label="all below the floor"),
    bad("Simulation.run", "progress", "yes"), bad("Simulation.run", "progress", 1),
    *[bad("Simulation.resume", "path", v, names="checkpoint") for v in
      ("/nonexistent_dir_xyz/ck.npz", os.path.abspath(__file__))],
    bad("Simulation.resume", "samples_per_cycle", 0, names="checkpoint"),
    *[bad("Simulation.resume", "observers", v) for v in ([5], [None])],
    *[bad("Simulation.resume", "sort_every", v) for v in (-1, 2.5)],
    # dem.waves
    *[bad("BinSeries", "width", v) for v in (0.0, -1.0, NAN, "0.1")],
    *[bad("BinSeries", "n_bins", v) for v in (0, 2.5, True)],
    *[bad("BinSeries", "n_cycles", v) for v in (0, -3, NAN, 10**9)],
    *[bad("BinSeries", "samples_per_cycle", v) for v in (10, 19, 0)],
    bad("BinSeries", "reference", "com"),
    bad("BinSeries", "periodic", "yes"),
    bad("BinSeries", "floor_gap", -0.1),
    good("BinSeries", "samples_per_cycle", np.int64(40), lambda b: b.samples_per_cycle == 40),
    *[bad("BinSeries.add", "positions", v) for v in ([[NAN, 0.0]], [[0.0, 0.0, 0.0]], "x")],
    bad("BinSeries.add", "velocities", [[0.0, 0.1], [0.0, 0.0]]),
    bad("BinSeries.add", "masses", [0.0]),
    bad("BinSeries.add", "radii", [-1e-3]),
    *[bad("BinSeries.add", "time", v) for v in (-1.0, NAN, "1")],
    bad("BinSeries.add", "reference_velocity", [NAN, 0.0]),
    *[bad("BinSeries.dataset", "frequency", v) for v in (0.0, -20.0, INF)],
    good("BinSeries.dataset", "frequency", 20.0, lambda ds: ds.vx.shape == (160, 4)),
    bad("BinSeries.for_simulation", "bin_diameters", 0.0),
    bad("BinSeries.for_simulation", "n_cycles", 0),
    *[bad("Checkpoint", "path", v) for v in (None, "", 5)],
    *[bad("Checkpoint", "every", v) for v in (0.0, -1.0, NAN, INF, "1")],
    bad("Checkpoint", "final", "yes"),
    good("Checkpoint", "every", 0.25, lambda c: c.every == 0.25 and c.final),
    *[bad("Snapshots", "folder", v) for v in (None, "", 5)],
    *[bad("Snapshots", "phases", v) for v in ((), (-0.1,), (7.0,), (NAN,), "0", None)],
    *[bad("Snapshots", "every", v) for v in (0, -1, 1.5)],
    good("Snapshots", "phases", 3.0, lambda s: s.phases == (3.0,)),
    *[bad("studies.FlightsAgainstMap", "scene", v) for v in (None, "table_3_1")],
    *[bad("studies.FlightsAgainstMap", "gammas", v) for v in ([], [NAN], [-1.0], "2")],
    *[bad("studies.FlightsAgainstMap", "seeds", v) for v in ((), (-1,), "0")],
    *[bad("studies.FlightsAgainstMap", "cycles", v) for v in (0, -1.0, NAN, INF)],
    *[bad("studies.FlightsAgainstMap", "transient", v) for v in (-1, 4, 5, NAN)],
    *[bad("studies.FlightsAgainstMap", "restitution", v) for v in (-0.1, 1.5, NAN)],
    *[bad("studies.FlightsAgainstMap", "threshold", v) for v in (0.0, 1.0, NAN)],
    *[bad("studies.FlightsAgainstMap", "min_flight", v) for v in (-1.0, NAN, INF)],
    *[bad("studies.FlightsAgainstMap", "samples_per_cycle", v) for v in (0, 2.5)],
    good("studies.FlightsAgainstMap", "seeds", (0, 1), lambda s: len(s.plan()) == 2),
    *[bad("studies.StandingWaves", "scene", v) for v in (None, "table_6_1")],
    *[bad("studies.StandingWaves", "gammas", v) for v in ([], [NAN], [-1.0], "2")],
    *[bad("studies.StandingWaves", "frequencies", v) for v in ([], [0.0], [-5.0], [NAN], ["a"])],
    *[bad("studies.StandingWaves", "seeds", v) for v in ((), (-1,), "0")],
    *[bad("studies.StandingWaves", "cycles", v) for v in (0, 1, 2.5, NAN)],
    *[bad("studies.StandingWaves", "transient", v) for v in (-1, 5, 1.5)],
    *[bad("studies.StandingWaves", "widths", v) for v in ([], [0.0], [NAN], ["a"])],
    *[bad("studies.StandingWaves", "depths", v) for v in ([], [-2.0], [INF])],
    *[bad("studies.StandingWaves", "samples_per_cycle", v) for v in (0, 10, 20.5)],
    good("studies.StandingWaves", "frequencies", [10.0, 15.0], lambda s: len(s.plan()) == 2),
    good("studies.StandingWaves", "widths", [10, 20], lambda s: len(s.plan()) == 2),
    *[bad("studies.Kinks", "scene", v) for v in (None, "table_7_1")],
    *[bad("studies.Kinks", "gammas", v) for v in ([], [NAN], [-1.0])],
    *[bad("studies.Kinks", "seeds", v) for v in ((), (-1,))],
    *[bad("studies.Kinks", "cycles", v) for v in (0, 2.5, NAN)],
    *[bad("studies.Kinks", "transient", v) for v in (-1, 9, 1.5)],
    *[bad("studies.Kinks", "wall_friction", v) for v in (-0.1, NAN, INF, "rough")],
    *[bad("studies.Kinks", "block_cycles", v) for v in (0, 9, 1.5)],
    *[bad("studies.Kinks", "samples_per_cycle", v) for v in (0, 10)],
    *[bad("studies.Kinks", "depths", v) for v in ([], [0.0])],
    good("studies.Kinks", "wall_friction", 1.0,
         lambda s: "walls" in s.plan().points[0]["scene"]),
    *[bad("studies.KinkSpacing", "scene", v) for v in (None, "table_7_1")],
    *[bad("studies.KinkSpacing", "gammas", v, names=n) for v, n in (
        ([], "gammas"), ([NAN], "gammas"), ([5.8, 6.0], "descending"), ([6.0, 6.0], "descending"))],
    *[bad("studies.KinkSpacing", "seeds", v) for v in ((), (-1,))],
    *[bad("studies.KinkSpacing", "sections", v) for v in ((3,), (1,), (), "2", 2.0, (4.5,), (8,))],
    *[bad("studies.KinkSpacing", "cycles", v) for v in (3, 2.5, NAN)],
    *[bad("studies.KinkSpacing", "record", v) for v in (3, 9, NAN)],
    *[bad("studies.KinkSpacing", "seed_gamma", v) for v in (0.0, -1.0, NAN, INF, "6")],
    *[bad("studies.KinkSpacing", "seed_cycles", v) for v in (1, 2.5)],
    *[bad("studies.KinkSpacing", "stop_when_gone", v) for v in ("yes", 1, None)],
    *[bad("studies.KinkSpacing", "samples_per_cycle", v) for v in (0, 10)],
    *[bad("studies.KinkSpacing", "depths", v) for v in ([], [0.0])],
    good("studies.KinkSpacing", "sections", (2, 4),
         lambda s: [p["sections"] for p in s.plan().points] == [2, 4]),
    good("studies.KinkSpacing", "seed_gamma", np.float32(7.0),
         lambda s: s.plan().scenes[0].gamma == 7.0),
    *[bad("kinks.kink_gaps", "positions", v) for v in ([NAN], ["a"], [-1.0], [41.0])],
    *[bad("kinks.kink_gaps", "width", v) for v in (0.0, NAN, "40")],
    bad("kinks.kink_gaps", "periodic", "yes"),
    good("kinks.kink_gaps", "positions", [], lambda r: r.size == 0),
    *[bad("kinks.vanish_events", "gammas", v) for v in ([], [NAN, 5.8], "6")],
    *[bad("kinks.vanish_events", "positions", v) for v in ([[0.0]], "ab", None, [[0.0], [NAN]])],
    *[bad("kinks.vanish_events", "h0", v) for v in (0.0, NAN)],
    good("kinks.vanish_events", "positions", [[], []], lambda r: r == []),
    *[bad("kinks.spacing_fit", "h0_over_l", v, names="gamma") for v in ([0.3], [0.3, NAN, 0.8])],
    good("kinks.spacing_fit", "gamma", [6.0, 6.0, 6.0], lambda r: r["slope"] is None),
    *[bad("kink_spacing.seed_sections", "a", v) for v in (None, {"positions": []})],
    bad("kink_spacing.seed_sections", "b", {"positions": np.zeros((3, 2)), "velocities": 0,
                                            "spins": 0, "diameters": 0}),
    *[bad("kink_spacing.seed_sections", "sections", v) for v in (1, 3, 2.5)],
    *[bad("kink_spacing.seed_sections", "width", v) for v in (0.0, NAN)],
    bad("kink_spacing.seed_sections", "d", 0.0),
    good("kink_spacing.seed_sections", "sections", 4,
         lambda r: len(r["boundaries"]) == 4 and r["positions"].shape == (40, 2)),
    *[bad("kink_spacing.lift_overlaps", "positions", v) for v in (np.zeros((40, 3)),
                                                                   np.zeros(40))],
    *[bad("kink_spacing.lift_overlaps", "d", v) for v in (0.0, NAN)],
    *[bad("kink_spacing.lift_overlaps", "tolerance_d", v) for v in (-1.0, NAN)],
    bad("kink_spacing.lift_overlaps", "max_passes", 0),
    good("kink_spacing.lift_overlaps", "periodic", False, lambda r: r[1] == 0),
    *[bad("kinks.kink_flow", "ltv", v) for v in (None, _pv())],
    *[bad("kinks.kink_flow", "positions", v) for v in ([NAN], ["a"])],
    *[bad("kinks.kink_flow", "d", v) for v in (0.0, -1e-3, NAN)],
    *[bad("kinks.kink_flow", "width", v) for v in (0.0, NAN)],
    good("kinks.kink_flow", "positions", [], lambda r: r == []),
    *[bad("kinks.wall_flows", "ltv", v) for v in (None, _pv())],
    bad("kinks.wall_flows", "d", 0.0),
    good("kinks.wall_flows", "positions", [], lambda r: [w["nearest_kink_d"] for w in r]
         == [None, None]),
    *[bad("kinks.swap_correlation", "pv", v) for v in (None, _pv().isel(cycle_mod=[0]))],
    good("kinks.swap_correlation", "pv", _pv(), lambda r: abs(r + 1.0) < 1e-12),
    *[bad("kinks.wall_summary", "runs", v) for v in (None, "runs", 5)],
    *[bad("kinks.wall_summary", "near_d", v) for v in (-1.0, NAN)],
    good("kinks.wall_summary", "near_d", 5.0, lambda r: r["far"]["walls"] == 1),
    *[bad("kinks.two_ball_check", "runs", v) for v in (pd.DataFrame({"gamma": [7.0]}),)],
    good("kinks.two_ball_check", "runs", [], lambda r: r == []),
    *[bad("kinks.h0_over_l", "gamma", v) for v in (NAN, "7")],
    bad("kinks.h0_over_l", "law", "mine"),
    *[bad("kinks.kink_columns", "found", v) for v in (None, [], {"n": 1},
                                                      {"n": 1, "positions_over_d": [NAN],
                                                       "spacing_over_d": None,
                                                       "period_two_bins": 0})],
    *[bad("kinks.kinks_per_run", "runs", v) for v in (None, "runs", 5,
                                                      pd.DataFrame({"gamma": [7.0]}))],
    good("kinks.kinks_per_run", "runs", [], lambda r: r == []),
    *[bad("onsets_per_seed", "runs", v) for v in (pd.DataFrame(), pd.DataFrame({"gamma": [1.0]}))],
    bad("onsets_per_seed", "level", 0.0),
    good("onsets_per_seed", "level", 1.0, lambda r: r["per_seed"][0]["f2_waves"]["onset"] == 2.0),
    *[bad("f2_range", "runs", v) for v in (pd.DataFrame({"seed": [0]}),
                                            pd.DataFrame({"gamma": [1.0], "mound": [True]}))],
    good("f2_range", "runs", [], lambda r: r is None),
    *[bad("dispersion_of_runs", "diameter", v) for v in (0.0, NAN)],
    bad("dispersion_of_runs", "runs", pd.DataFrame({"frequency": [10.0]})),
    good("dispersion_of_runs", "diameter", 1e-3,
         lambda r: r["runs"] == 2 and r["lambda0_over_d_error"] is None),
    *[bad("plot_wavelengths", "runs", v) for v in (None, pd.DataFrame(),
                                                    pd.DataFrame({"gamma": [1.0]}))],
    *[bad("plot_wavelengths", "diameter", v) for v in (0.0, NAN)],
    bad("plot_wavelengths", "ax", "axes"),
    *[bad("plot_kink_spacing", "gamma", v) for v in ([], [6.5])],
    bad("plot_kink_spacing", "thesis", "no"),
    *[bad("plot_kink_spacing", "depth", v) for v in ([10.0], [10.0, NAN], "ab")],
    good("plot_kink_spacing", "depth", [10.0, 20.0], lambda ax: len(ax.lines) == 4),
    bad("plot_kink_spacing", "ax", 5),
    *[bad("studies.LammpsCrossCheck", "scene", v) for v in (None, "table_2_3")],
    *[bad("studies.LammpsCrossCheck", "gammas", v) for v in ([], [NAN], [-1.0], "2")],
    *[bad("studies.LammpsCrossCheck", "seeds", v) for v in ((), (-1,), "0")],
    *[bad("studies.LammpsCrossCheck", "cycles", v) for v in (0, -1.0, NAN, INF, [6, 6], "6")],
    *[bad("studies.LammpsCrossCheck", "precondition", v) for v in (0, NAN, [1, 2], None)],
    *[bad("studies.LammpsCrossCheck", "transient", v) for v in (-1, 6, NAN)],
    *[bad("studies.LammpsCrossCheck", "codes", v) for v in ((), "lammps", ("hoomd",))],
    *[bad("studies.LammpsCrossCheck", "samples_per_cycle", v) for v in (0, 19, 20.5)],
    *[bad("studies.LammpsCrossCheck", "threshold", v) for v in (0.0, 1.0, NAN)],
    *[bad("studies.LammpsCrossCheck", "max_gap_samples", v) for v in (-1, 1.5)],
    *[bad("studies.LammpsCrossCheck", "contacts", v) for v in ("yes", 1, None)],
    good("studies.LammpsCrossCheck", "codes", ("dem_verlet",),
         lambda s: len(s.plan()) == 3 and s.codes == ["dem_verlet"]),  # contacts + 2 seeds
    *[bad("studies.CompactionCrossCheck", "cycles", v) for v in (0, NAN, INF)],
    *[bad("studies.CompactionCrossCheck", "codes", v) for v in ((), ("dem_leapfrog",))],
    *[bad("studies.CompactionCrossCheck", "block_cycles", v) for v in (0, 21, 2.5)],
    *[bad("studies.CompactionCrossCheck", "split", v) for v in (0.0, -1.0, NAN, 3.0)],
    *[bad("studies.CompactionCrossCheck", "late", v) for v in ((1,), (10, 5), (0, 30), "ab")],
    good("studies.CompactionCrossCheck", "late", (0, 20), lambda s: s.late == [0.0, 20.0]),
    *[bad("analysis.crosscheck.coordination", "positions", v)
      for v in ([[0.0]], [], [[NAN, 0.0], [0.0, 0.0]])],
    *[bad("analysis.crosscheck.coordination", "tol", v) for v in (0.5, 3.0, NAN)],
    *[bad("analysis.crosscheck.merged_flights", "weight", v) for v in (0.0, -1.0, NAN)],
    *[bad("analysis.crosscheck.merged_flights", "max_gap_samples", v) for v in (-1, 1.5)],
    *[bad("analysis.crosscheck.merged_flights", "min_flight", v) for v in (-1.0, NAN)],
    *[bad("analysis.crosscheck.merged_flights", "transient", v) for v in (-1.0, NAN)],
    good("analysis.crosscheck.merged_flights", "max_gap_samples", 0, lambda f: len(f) == 1),
    *[bad("bench.fields.observer_cost", "scene", v) for v in (None, "table_5_2")],
    *[bad("bench.fields.observer_cost", "cycles", v) for v in (0, -1, 1.5, NAN)],
    bad("bench.fields.observer_cost", "heavy", "yes"),
    *[bad("bench.fields.field_observers", "sim", v) for v in (None, "sim")],
    bad("bench.fields.field_observers", "heavy", 2),
    *[bad("bench.lammps.bed_ratios", "g", v) for v in ([{"code": "dem"}], None)],
    *[bad("bench.lammps.bed_table", "beds", v)
      for v in ([{"code": "dem", "threads": 1, "particle_steps_per_s": 1.0}],
                [{"bed": "", "code": "dem", "threads": 1, "particle_steps_per_s": 1.0}])],
    *[bad("bench.lammps.lammps_input", "sim", v) for v in ("not a simulation", None)],
    *[bad("bench.engine.bed_key", "label", v) for v in ("", None, 3)],
    *[bad("bench.lammps.bed_ratios", "limit", v) for v in ([9.0, 6.0], [1.0])],
    *[bad("bench.targets.thread_crossover", "sizes", v)
      for v in ([], [10000, 1000], [0, 1000], [[1000, 2000]])],
    *[bad("bench.targets.thread_crossover", "ns_1", v) for v in ([20.0], [-1.0, 1.0])],
    bad("bench.targets.thread_crossover", "ns_2", [float("nan"), 1.0]),
    *[bad("bench.targets.scaling_summary", "scaling", v)
      for v in ([{"code": "dem"}], [{"code": "lammps_granular", "threads": 1,
                                     "n_particles": 1000, "ns_per_particle_step": 1.0}])],
    *[bad("bench.targets.scaling_summary", "threads_pay_from", v) for v in (0, 1.5, True)],
    *[bad("bench.targets.scaling_summary", "limit", v) for v in ([9.0, 6.0], [1.0])],
    *[bad("bench.targets.issue28_targets", "results", v) for v in (None, [1])],
    bad("bench.targets.issue28_targets", "command", 3),
    *[bad("bench.targets.bed_crossover", "beds", v)
      for v in ([{"bed": "b", "code": "dem"}], [{"bed": "b", "code": "dem", "threads": 1,
                                                 "n_particles": 10, "particle_steps_per_s": 1.0}])],
    *[bad("bench.targets.bed_crossover", "threads_pay_from", v) for v in (0, 2.5, False)],
    *[bad("bench.profile.step_breakdown", "scene", v) for v in (None, "table_2_3")],
    *[bad("bench.profile.step_breakdown", k, v) for k in ("snapshots", "inner", "repeats")
      for v in (0, 1.5)],
    *[bad("bench.profile.pass_times", "scene", v) for v in (None, "table_2_3")],
    *[bad("bench.profile.pass_times", k, v) for k in ("threads", "steps", "repeats")
      for v in (0, 1.5)],
    *[bad("bench.profile.chunk_times", "scene", v) for v in (None, "table_2_3")],
    *[bad("bench.profile.chunk_times", "repeats", v) for v in (0, 1.5, True)],
    *[bad("bench.profile.chunk_times", "steps", v) for v in (-1, 1.5)],
    *[bad("bench.profile.two_chunk_profile", "scene", v) for v in (None, "table_2_3")],
    *[bad("bench.profile.two_chunk_profile", "repeats", v) for v in (0, 1.5, True)],
    *[bad("bench.instructions.instructions_per_particle_step", "src", v)
      for v in ("/nonexistent", Make(lambda: scratch("empty")()))],
    *[bad("bench.instructions.instructions_per_particle_step", "state", v)
      for v in ("/nonexistent.npz",)],
    *[bad("bench.instructions.instructions_per_particle_step", "steps", v)
      for v in ((100,), (500, 100), (100, 100), (0, 10), (1.5, 3))],
    *[bad("bench.instructions.instructions_per_particle_step", k, v)
      for k in ("n_particles", "threads") for v in (0, 2.5)],
    *[bad("bench.instructions.save_state", "sim", v) for v in (None, "sim")],
    *[bad("bench.engine.chunks_on_one_thread", "beds", v)
      for v in ([], [("b", None, 1, 2)], [("b",)], [("", Make(_settled_small), 1, 2)])],
    *[bad("bench.engine.chunks_on_one_thread", "repeats", v) for v in (0, 1.5)],
    *[bad("bench.engine.chunks_on_one_thread", "chunks", v) for v in (1, 0, 2.5)],
    good("bench.engine.chunks_on_one_thread", "chunks", 3,
         lambda d: d["chunks"] == 3 and d["b"]["ratio"] > 0 and len(d["runs"]) == 2),
    *[bad("bench.engine.loaded_ratios", "runs", v)
      for v in ([{"bed": "b", "case": "1 thread", "particle_steps_per_s": 1.0}], [{"x": 1}])],
    *[bad("bench.engine.restitution_vs_dt", "restitutions", v, isolate=True)
      for v in ([0.0], [1.5], [NAN], ["a"])],
    *[bad("bench.engine.restitution_vs_dt", "dt_fractions", v, isolate=True)
      for v in ([0.0], [2.0], [NAN])],
    good("bench.engine.restitution_vs_dt", "dt_fractions", [0.05],
         lambda df: len(df) == 1 and np.isfinite(df.relative_error).all(), isolate=True),
    *[bad("bench.engine.full_run", "base", v) for v in (None, "table_2_3")],
    *[bad("bench.engine.full_run", "cycles", v) for v in (0.0, -1.0, NAN, "2")],
    *[bad("bench.engine.full_run", "threads", v) for v in (0, 1.5, "2")],
    good("bench.engine.full_run", "threads", None, lambda r: r["threads"] == 1),
    *[bad("bench.engine.scaling", "base", v) for v in (None, "table_2_3")],
    *[bad("bench.engine.threading_setups", "base", v) for v in (None, "table_2_3")],
    *[bad("bench.accuracy.head_on_pair", "restitution", v, isolate=True)
      for v in (0.0, -0.5, 1.5, NAN, "0.8")],
    *[bad("bench.accuracy.head_on_pair", "gap", v, isolate=True) for v in (0.0, -1.0, NAN)],
    *[bad("bench.accuracy.pair_error", "steps_per_contact", v, isolate=True)
      for v in (0, -3, NAN, INF)],
    *[bad("bench.accuracy.pair_error", "phases", v, isolate=True) for v in (0, 1.5)],
    good("bench.accuracy.pair_error", "phases", 2,
         lambda r: len(r) == 3 and all(np.isfinite(r)), isolate=True),
    *[bad("bench.energy.floor_collision", "gap_steps", v, isolate=True)
      for v in (0.0, -1.0, NAN, INF)],
    good("bench.energy.floor_collision", "gap_steps", 3.5, lambda e: abs(e) < 1e-2,
         isolate=True),
    *[bad("bench.energy.gas_drift", "n", v, isolate=True) for v in (0, 1, 2.5)],
    *[bad("bench.energy.gas_drift", "dt_fraction", v, isolate=True) for v in (0.0, 2.0, NAN)],
    *[bad("bench.energy.gas_drift", "default_steps", v, isolate=True) for v in (0, 50)],
    *[bad("bench.accuracy.evaluate_setting", "run_bed", v) for v in ("yes", 1, None)],
    *[bad("bench.accuracy.evaluate_setting", "cycles", v) for v in (0, -1, 2.5)],
    *[bad("bench.accuracy.evaluate_setting", "transient", v) for v in (-1, 1.5)],
    good("bench.accuracy.evaluate_setting", "steps_per_contact", 3,     # above the stable dt
         lambda r: r["status"] == "refused" and r["refused"] != "", isolate=True),
    *[bad("bench.accuracy.status_of", "row", v) for v in (None, [1, 2])],
    *[bad("bench.accuracy.status_of", "runaway", v) for v in (0.0, -1.0, NAN)],
    good("bench.accuracy.status_of", "level", 0.1, lambda s: s == "ok"),
    *[bad("bench.accuracy.summarize", "raw", v) for v in (None, [1, 2])],
    *[bad("bench.accuracy.setting_shift", p, v) for p in ("before", "after")
      for v in (None, [1.0], Make(lambda: _accuracy_runs().drop(columns="scene")))],
    *[bad("bench.accuracy.setting_shift", "settings", v)
      for v in (None, 5, [], [("dt", 14)], [("dt", 50, 0.01, "leapfrog", False)])],
    *[bad("bench.accuracy.setting_shift", "alpha", v) for v in (0.0, 1.0, NAN, "0.05")],
    good("bench.accuracy.setting_shift", "alpha", 0.1,
         lambda t: t.below_alpha.tolist() == [0] and t.bed_flight_after.iloc[0] == pytest.approx(0.7)),
    *[bad("studies.ShallowBed", "scene", v) for v in (None, "table_4_1")],
    *[bad("studies.ShallowBed", "gammas", v) for v in ([], [NAN], [-1.0], "2")],
    *[bad("studies.ShallowBed", "seeds", v) for v in ((), (-1,), "0")],
    *[bad("studies.ShallowBed", "cycles", v) for v in (0, -1.0, NAN, INF)],
    *[bad("studies.ShallowBed", "transient", v) for v in (-1, 16, 20, NAN)],
    *[bad("studies.ShallowBed", "temperature_gammas", v, names="gammas")
      for v in ([NAN], [-1.0], "2")],
    *[bad("studies.ShallowBed", "temperature_cycles", v) for v in (0, 1, 2.5)],
    *[bad("studies.ShallowBed", "dilations", v) for v in ([-0.1], [NAN], 0.1, [20.0])],
    good("studies.ShallowBed", "dilations", (), lambda s: len(s.plan()) == 2 * 3 + 2 * 3),
    *[bad("studies.ShallowBed", "depths", v) for v in ([0.0], [NAN], [-1.0], 2.0, "2")],
    *[bad("studies.ShallowBed", "friction", v) for v in ([-0.1], [NAN], [11.0], 0.5)],
    *[bad("studies.ShallowBed", "restitution", v) for v in ([0.0], [1.5], [NAN], 0.8)],
    good("studies.ShallowBed", "friction", (0.5,), lambda s: len(s.plan()) == 33 + 2 * 3),
    *[bad("studies.convection.store_seeds", "store", v) for v in (None, 5, "")],
    bad("studies.convection.store_seeds", "store", "no-such-store", "run the study"),
    *[bad("studies.convection.collect_studies", "store", v) for v in (None, 5, "")],
    *[bad("studies.convection.collect_studies", "studies", v)
      for v in (None, [1], {"a": []}, {"a": ["table_5_2"]})],
    bad("studies.convection.collect_studies", "join", {"a": "b"}, "not a study"),
    *[bad("studies.Convection", "scene", v) for v in (None, "table_5_2")],
    *[bad("studies.Convection", "sweep", v) for v in ("fig_5_8", "", 5)],
    *[bad("studies.Convection", "gammas", v) for v in ([], [NAN], [-1.0], [1.2, 1.2])],
    *[bad("studies.Convection", "widths", v) for v in ([], [1.0], [NAN], ["50"])],
    *[bad("studies.Convection", "depths", v) for v in ([], [0.1], [INF])],
    *[bad("studies.Convection", "frequencies", v) for v in ([0.0], [-20.0], [NAN])],
    *[bad("studies.Convection", "mu_pw", v) for v in ([-0.1], [NAN], [0.1, 0.1])],
    *[bad("studies.Convection", "restitution", v) for v in ([0.0], [1.5], [NAN])],
    *[bad("studies.Convection", "gammas_h", v) for v in ([-0.3], [NAN])],
    *[bad("studies.Convection", "laterals", v) for v in (["open"], [], ["walls", "walls"])],
    *[bad("studies.Convection", "seeds", v) for v in ((), (-1,), "0")],
    *[bad("studies.Convection", "cycles", v) for v in (0, 2, 2.5, NAN)],
    *[bad("studies.Convection", "transient", v) for v in (-1, 9, 1.5)],
    *[bad("studies.Convection", "block_cycles", v) for v in (0, 5, NAN)],
    *[bad("studies.Convection", "samples_per_cycle", v) for v in (0, 3, 20.5)],
    *[bad("studies.Convection", "record", v) for v in ("probes", None)],
    good("studies.Convection", "widths", [20, 30], lambda s: len(s.plan()) == 2),
    good("studies.Convection", "laterals", ["walls", "periodic"],
         lambda s: {p["lateral"] for p in s.points()} == {"walls", "periodic"}),
    *[bad("studies.ConvectionResult.plot", "quantity", v) for v in ("speed", 5)],
    *[bad("studies.ConvectionResult.plot", "ax", v) for v in ("axes", 5)],
    *[bad("analysis.trends.slope", "y", v, names="x and y") for v in ([1.0], [[1.0, 2.0, 3.0]])],
    *[bad("analysis.trends.verdict", "expect", v) for v in ("positive", None, "<")],
    *[bad("analysis.trends.seed_mean", "rows", v) for v in (None, {"v": [1.0]})],
    bad("analysis.trends.seed_mean", "col", "speed", names="missing"),
    good("analysis.trends.verdict", "expect", "~0", lambda v: v == "disagrees"),
    *[bad("analysis.convection_thesis.seed_points", "rows", v) for v in (None, {"e": [0.5]})],
    *[bad("analysis.convection_thesis.seed_points", "by", v) for v in ("e", [])],
    bad("analysis.convection_thesis.seed_points", "by", ["gamma"], names="missing"),
    bad("analysis.convection_thesis.seed_points", "extra", ["aw"], names="missing"),
    *[bad("analysis.convection_thesis.hinge_slopes", "y", v, names="x, y and err")
      for v in ([1.0], [[1.0, 2.0]])],
    *[bad("analysis.convection_thesis.hinge_slopes", "x0", v) for v in (NAN, math.inf)],
    *[bad("studies.base.Runs", "store", v) for v in (5, "", "  ", ["runs"])],
    bad("studies.base.Runs", "store", Make(_file("runs.parquet", "not a folder", "a file")),
        label="a file"),
    good("studies.base.Runs", "store", None, check=lambda r: r.where is None and not r.points),
    good("studies.base.Runs", "store", Make(scratch("store")),
         check=lambda r: pathlib.Path(r.where, "series").is_dir()),
    *[bad("studies.PhaseMap", "scene", v) for v in (None, "table_3_1", 5)],
    *[bad("bench.coldstart.cold_sweep", "how", v) for v in ("mpi", "", None)],
    *[bad("studies.Study.estimate", "store", v) for v in (5, "", "  ")],
    *[bad("studies.Study.estimate", "rate", v) for v in (0.0, -1.0, NAN)],
    *[bad("studies.Study.estimate", "workers", v) for v in (0, 1.5)],
    good("studies.Study.estimate", "store", "no-such-store", lambda e: e.runs == 1 and not e.done),
    *[bad("studies.Study.calibration", "store", v) for v in (None, 5, "")],
    bad("studies.Study.calibration", "store", "no-such-store", "timed"),
    *[bad("studies.PhaseMap", "gammas", v) for v in ([], [NAN], [-1.0], "2", [[1.0, 2.0]])],
    *[bad("studies.PhaseMap", "seeds", v) for v in ((), (-1,), (1.5,), "0", 3)],
    *[bad("studies.PhaseMap", "cycles", v) for v in (0, 1, 2.5, NAN)],
    *[bad("studies.PhaseMap", "transient", v) for v in (-1, 5, 12, 1.5)],
    *[bad("studies.PhaseMap", "samples_per_cycle", v) for v in (0, 10, 20.5)],
    good("studies.PhaseMap", "seeds", (0, 1, 2), lambda s: len(s.plan()) == 3),
    *[bad("studies.HopperDischarge", "scene", v) for v in (None, "table_8_1", 5)],
    bad("studies.HopperDischarge", "scene", dem.Scene.preset("table_8_2")),
    bad("studies.HopperDischarge", "scene", dem.Scene.preset("table_3_1")),
    *[bad("studies.HopperDischarge", "gammas", v) for v in ([], [NAN], [-1.0], [0.0], "2",
                                                            [2.0, 2.0])],
    *[bad("studies.HopperDischarge", "frequencies", v) for v in ([], [0.0], [NAN], [-5.0], "a")],
    *[bad("studies.HopperDischarge", "seeds", v) for v in ((), (-1,), (1.5,), "0", 3)],
    *[bad("studies.HopperDischarge", "cycles", v) for v in (0, -1.0, NAN, INF, 2.0)],
    *[bad("studies.HopperDischarge", "transient", v) for v in (-1, 4, 5, NAN)],
    *[bad("studies.HopperDischarge", "widths", v) for v in ([0.0], [-1.0], [NAN], [5, 5], "5")],
    *[bad("studies.HopperDischarge", "head", v) for v in (0.0, -1.0, NAN, INF)],
    *[bad("studies.HopperDischarge", "beverloo_seeds", v) for v in ((), (-1,), "0")],
    *[bad("studies.HopperDischarge", "fit_gamma", v) for v in (1.0, 0.5, NAN, INF)],
    *[bad("studies.HopperDischarge", "samples_per_cycle", v) for v in (0, 2.5)],
    *[bad("studies.HopperDischarge", "bins", v) for v in (0, 2.5, 10**6)],
    *[bad("studies.HopperDischarge", "printed", v) for v in ("yes", 1, None)],
    good("studies.HopperDischarge", "seeds", (0, 1), lambda s: len(s.plan()) == 4),
    good("studies.HopperDischarge", "widths", [5, 6, 8],
         lambda s: [p["role"] for p in s.plan().points].count("beverloo") == 3),
    *[bad("studies.ClosedHopper", "scene", v) for v in (None, "table_8_2", 5)],
    bad("studies.ClosedHopper", "scene", dem.Scene.preset("table_8_1")),
    *[bad("studies.ClosedHopper", "gammas", v) for v in ([], [NAN], [-1.0], "2")],
    *[bad("studies.ClosedHopper", "seeds", v) for v in ((), (-1,), "0")],
    *[bad("studies.ClosedHopper", "cycles", v) for v in (0, 1, 2.5, NAN)],
    *[bad("studies.ClosedHopper", "transient", v) for v in (-1, 5, 1.5)],
    *[bad("studies.ClosedHopper", "period_cycles", v) for v in (0, 1.5, 3)],
    *[bad("studies.ClosedHopper", "block_cycles", v) for v in (0, 1.5)],
    *[bad("studies.ClosedHopper", "printed", v) for v in ("yes", (), (True, True), 1)],
    *[bad("studies.ClosedHopper", "mirror", v) for v in ("yes", (), (False, False), 1)],
    *[bad("studies.ClosedHopper", "bins", v) for v in (0, 1, 2.5)],
    good("studies.ClosedHopper", "mirror", (False, True), lambda s: len(s.plan()) == 2),
    good("studies.ClosedHopper", "printed", (False, True), lambda s: len(s.plan()) == 2),
    *[bad("PhenomenaRecorder.for_simulation", "cycles", v) for v in (0, 2.5, NAN, "10", True)],
    *[bad("PhenomenaRecorder.for_simulation", "transient", v) for v in (-1, 10, 11, 1.5)],
    *[bad("PhenomenaRecorder.for_simulation", "block_cycles", v) for v in (0, -2, 1.5)],
    bad("PhenomenaRecorder.for_simulation", "bin_diameters", 0.0),
    good("PhenomenaRecorder.for_simulation", "transient", 0,
         lambda r: r.record_cycles == 10 and r.velocity is None),   # table_4_1: periodic
    *[bad("bin_velocity", "n_bins", v) for v in (0, -1, 1.5)],
    *[bad("bin_velocity", "width", v) for v in (0.0, NAN)],
    bad("bin_velocity", "masses", [1e-6]),
    bad("bin_velocity", "reference", (0.0,)),
    bad("bin_velocity", "positions", [[0.01, NAN], [0.03, 0.0]]),
    good("bin_velocity", "n_bins", 1, lambda b: b["vx"].shape == (1,) and b["mass"][0] == 2e-6),
    bad("bin_spectra", "series", None),
    bad("bin_spectra", "series", _bin_series(cycles=6).dataset(frequency=20.0), names="cycles",
        label="6cycles"),
    good("bin_spectra", "series", _series(), lambda sp: sp.attrs["cycles"] == 8),
    *[bad("subharmonic_peaks", "window", v) for v in (0.0, 0.6, NAN)],
    *[bad("subharmonic_peaks", "threshold", v) for v in (0.0, -1.0)],
    *[bad("subharmonic_peaks", "components", v) for v in (["vz"], [])],
    bad("subharmonic_peaks", "spectra", pd.DataFrame()),
    good("subharmonic_peaks", "components", "vx", lambda df: len(df) == 2),
    *[bad("surface_waves", "profile", v) for v in (np.zeros((4, 40)), np.zeros((12, 2)),
                                                   np.full((12, 40), NAN), "abc")],
    bad("surface_waves", "width", None),
    bad("surface_waves", "width", -1.0),
    bad("surface_waves", "periodic", 1),
    bad("surface_waves", "threshold", 0.0),
    bad("surface_waves", "cusp_skewness", -1.0),
    good("surface_waves", "periodic", True, lambda w: w.n_peaks == 3 and w.subharmonic == "f/2"),
    *[bad("standing_wave", "profile", v) for v in (np.zeros((4, 40)), np.zeros((12, 2)),
                                                   np.full((12, 40), NAN), "abc")],
    bad("standing_wave", "width", None),
    bad("standing_wave", "width", -1.0),
    bad("standing_wave", "periodic", 1),
    *[bad("standing_wave", "max_wavelength", v) for v in (0.0, -1.0, NAN, 1e-4)],
    *[bad("standing_wave", "min_amplitude", v) for v in (-1.0, NAN)],
    *[bad("standing_wave", "min_swap", v) for v in (1.5, -2.0, NAN)],
    *[bad("standing_wave", "min_share", v) for v in (1.5, -0.1)],
    *[bad("standing_wave", "p_level", v) for v in (0.0, 1.5)],
    *[bad("standing_wave", "shuffles", v) for v in (0, 10, 19.5)],
    bad("standing_wave", "seed", -1),
    good("standing_wave", "periodic", True, lambda w: w.detected and w.n_peaks == 3),
    good("standing_wave", "periodic", False, lambda w: w.detected and w.n_peaks == 3),
    *[bad("harmonic_wave", "profile", v) for v in (np.zeros((4, 40)), np.zeros((12, 2)),
                                                   np.full((12, 40), NAN), "abc")],
    bad("harmonic_wave", "width", None),
    bad("harmonic_wave", "periodic", 1),
    *[bad("harmonic_wave", "harmonic", v) for v in ("f/3", None)],
    *[bad("harmonic_wave", "max_wavelength", v) for v in (0.0, NAN, 1e-4)],
    *[bad("harmonic_wave", "min_amplitude", v) for v in (-1.0, NAN)],
    *[bad("harmonic_wave", "min_swap", v) for v in (1.5, NAN)],
    *[bad("harmonic_wave", "p_level", v) for v in (0.0, 1.5)],
    *[bad("harmonic_wave", "shuffles", v) for v in (0, 10)],
    *[bad("harmonic_wave", "despike", v) for v in (-1.0, NAN)],
    *[bad("harmonic_wave", "fundamental_share", v) for v in (0.0, 1.5)],
    bad("harmonic_wave", "max_harmonic", 0),
    bad("harmonic_wave", "cusp_skewness", -1.0),
    bad("harmonic_wave", "seed", -1),
    good("harmonic_wave", "periodic", True, lambda w: w.detected and w.n_peaks == 3),
    good("harmonic_wave", "despike", 0.0, lambda w: w.spikes == 0 and w.n_peaks == 3),
    *[bad("harmonic_wave_windows", "window_cycles", v) for v in (4, 13)],
    bad("harmonic_wave_windows", "step_cycles", 0),
    good("harmonic_wave_windows", "step_cycles", 2, lambda w: len(w) == 3),
    bad("wave_shape", "harmonic", "f/3"),
    *[bad("wave_shape", "threshold", v) for v in (NAN, "x")],
    *[bad("wave_shape", "min_snr", v) for v in (0.0, -1.0, NAN)],
    *[bad("wave_shape", "min_margin", v) for v in (-1.0, NAN)],
    *[bad("wave_shape", "min_amplitude", v) for v in (-1.0, NAN)],
    *[bad("wave_shape", "despike", v) for v in (-1.0, NAN)],
    *[bad("wave_shape", "blocks", v) for v in (1, 2.5)],
    bad("wave_shape", "seed", -1),
    bad("wave_shape", "wave", "f/2"),
    bad("wave_shape", "width", 0.0),
    bad("wave_shape", "profile", np.ones((4, 40))),
    good("wave_shape", "periodic", True, lambda r: r.n_peaks == 3 and r.shape == "round"),
    good("wave_shape", "min_margin", 0.0, lambda r: r.shape == "round"),
    *[bad("wave_shape_calibration", "n_peaks", v) for v in ((0,), (2.5,))],
    bad("wave_shape_calibration", "amplitudes", (-1e-3,)),
    bad("wave_shape_calibration", "noise", -1.0),
    bad("wave_shape_calibration", "threshold", NAN),
    good("wave_shape_calibration", "seeds", (0, 1), lambda df: len(df) == 8
         and set(df["label"]) <= {"round", "cusped", "none"}),
    *[bad("synthetic_surface", "n_peaks", v) for v in (0.0, -1.0, 2.5)],
    bad("synthetic_surface", "cycles", 4),
    bad("synthetic_surface", "columns", 4),
    bad("synthetic_surface", "shape", "square"),
    bad("synthetic_surface", "harmonic", "f/8"),
    *[bad("synthetic_surface", "sharpness", v) for v in (0.0, 1.0)],
    *[bad("synthetic_surface", k, -1.0) for k in ("amplitude", "noise", "com_amplitude",
                                                   "com_period_two", "drift", "spikes")],
    *[bad("synthetic_surface", "slips", v) for v in (1.0, -0.1)],
    bad("synthetic_surface", "periodic", 0),
    good("synthetic_surface", "shape", "trochoid", lambda h: h.shape == (8, 40)),
    bad("predicted_modes", "frequency", [0.0]),
    bad("predicted_modes", "width", 0.0),
    bad("predicted_modes", "step", 0.3),
    bad("predicted_modes", "lambda0_over_d", -100.0, names="positive wavelengths"),
    good("predicted_modes", "step", 0.5, lambda n: n.tolist() == [3.0, 5.0]),
    bad("synthetic_dispersion", "scatter_over_d", -1.0),
    bad("synthetic_dispersion", "seed", -1),
    bad("fit_dispersion_quantised", "n_peaks", [3.0, 4.0]),
    bad("fit_dispersion_quantised", "n_peaks", [3.0, 4.5, 5.0], names="multiples of step"),
    bad("fit_dispersion_quantised", "frequency", [10.0, 10.0, 10.0]),
    bad("fit_dispersion_quantised", "step", 2.0),
    bad("fit_dispersion_quantised", "law", {"lambda0_over_d": 19.3}),
    good("fit_dispersion_quantised", "step", 0.5, lambda r: r["step"] == 0.5),
    bad("dispersion_quantised_of_runs", "source", "bins"),
    bad("dispersion_quantised_of_runs", "runs", pd.DataFrame({"frequency": [10.0]}),
        names="width_d"),
    bad("dispersion_quantised_of_runs", "diameter", 0.0),
    bad("studies.waves.harmonic_columns", "d_mean", 0.0),
    bad("studies.waves.harmonic_columns", "min_amplitude_d", -1.0),
    bad("studies.waves.shape_columns", "d_mean", 0.0),
    bad("studies.waves.shape_columns", "min_amplitude_d", -1.0),
    *[bad("plot_wave_shapes", "shapes", v) for v in (None, {}, [], [{"seed": 0}])],
    *[bad("studies.waves.shape_summary", "shapes", v) for v in (None, {}, "x", [{"seed": 0}])],
    bad("studies.waves.shape_summary", "thesis", [10.0]),
    good("studies.waves.shape_summary", "thesis", {10.0: "cusped"},
         lambda s: s["10"]["verdict"] == "agrees" and s["10"]["pooled"] == "cusped"),
    *[bad("f2_signals", "runs", v) for v in (pd.DataFrame({"seed": [0]}),)],
    bad("f2_signals", "level", 0.0),
    good("f2_signals", "runs", _wave_runs(), lambda r: r is None),
    good("f2_signals", "level", 0.5, lambda r: r["standing"]["end"] == 2.0),
    *[bad("studies.convection.compact_run_series", "path", v, "path")
      for v in ("/nonexistent/run.nc",)],
    *[bad("studies.convection.compact_run_series", "parts", v, "parts")
      for v in (["ltv", "fields"], ["x"])],
    bad("studies.convection.compact_run_series", "block_variables", ["v", "w"], "block_variables"),
    good("studies.convection.compact_run_series", "block_variables", ["v"], lambda n: n > 0),
    *[bad("f4_signals", "runs", v) for v in (pd.DataFrame({"seed": [0]}), [{"seed": 0}])],
    *[bad("f4_signals", "level", v, "level") for v in (0.0, -0.5, 1.5, math.nan, "x", None)],
    good("f4_signals", "runs", _wave_runs(), lambda r: r is None),
    good("f4_signals", "level", 0.5, lambda r: r["standing"]["onset"] == r["standing"]["end"]
         == 2.0 and r["spectral"] is None and "per_seed" in r),
    *[bad("PhaseMapResult.with_harmonic_waves", "min_amplitude_d", v, "min_amplitude_d")
      for v in (-0.1, math.nan, math.inf, "x", None)],
    good("PhaseMapResult.with_harmonic_waves", "min_amplitude_d", 0.25,
         lambda r: r.table["harmonic_f4"].isna().all() and "harmonic_f2" in r.table),
    bad("f2_range", "flag", "kinks"),
    *[bad("thesis_range", "name", v) for v in ("waves", None)],
    good("thesis_range", "name", "standing_f2", lambda r: r == (1.6, 3.6)),
    bad("studies.phase_map.standing_columns", "d_mean", 0.0),
    bad("studies.phase_map.standing_columns", "min_amplitude_d", -1.0),
    bad("kinks", "series", None),
    bad("kinks", "signal", "vx"),
    *[bad("kinks", "min_amplitude", v) for v in (0.0, 1.5, NAN)],
    good("kinks", "signal", "vy", lambda k: k.section.shape == (4,)),
    good("kinks", "signal", "floor_contact", lambda k: k.n_kinks == 1),
    bad("classify_phenomena", "flights", pd.DataFrame({"flight_time": [0.6]})),
    bad("classify_phenomena", "flights", pd.DataFrame({"t": [0.6] * 5})),
    bad("classify_phenomena", "mound", {"height": 1.0}),
    bad("classify_phenomena", "kinks", 3),
    bad("classify_phenomena", "surface", "f/2"),
    bad("classify_phenomena", "peaks", pd.DataFrame({"x": [1]})),
    bad("classify_phenomena", "convection", NAN),
    bad("classify_phenomena", "convection_sigma", -1.0),
    bad("classify_phenomena", "alternation_level", 0.0),
    bad("classify_phenomena", "uniform_level", 2.0),
    *[bad("classify_phenomena", "cycles", v) for v in (0.0, -3.0, NAN, "40")],
    *[bad("classify_phenomena", "rate_level", v) for v in (0.0, 1.5, NAN)],
    good("classify_phenomena", "cycles", 12.0,
         lambda p: p.flags["long_flight"] is True and p.evidence["flights_per_cycle"] == 0.5),
    good("classify_phenomena", "convection", -1e-4,
         lambda p: p.flags["convection"] is True and p.flags["period_doubling"] is False),
    *[bad("phase_map", "runs", v) for v in (None, pd.DataFrame(), pd.DataFrame({"gamma": [1.0]}),
                                             pd.DataFrame({"gamma": [NAN], "kinks": [True]}))],
    good("phase_map", "runs", pd.DataFrame({"gamma": [1.0, 1.0], "mound": [True, False]}),
         lambda pm: pm.loc[1.0, "mound"] == 0.5),
    *[bad("phenomenon_ranges", "level", v) for v in (0.0, 1.5, NAN)],
    bad("phenomenon_ranges", "pmap", pd.DataFrame()),
    good("phenomenon_ranges", "level", 1.0, lambda r: r.loc["kinks", "onset"] == 2.0),
    *[bad("fit_dispersion", "frequency", v) for v in ([10.0, 10.0, 10.0], [10.0, NAN, 15.0],
                                                      [10.0, -12.0, 15.0], "abc", [])],
    *[bad("fit_dispersion", "wavelength", v) for v in ([0.066, 0.052], [0.066, 0.0, 0.04])],
    *[bad("fit_dispersion", "diameter", v) for v in (0.0, -1e-3, NAN)],
    *[bad("dispersion_law", "frequency", v) for v in (0.0, [10.0, NAN], "abc")],
    *[bad("dispersion_law", "lambda0_over_d", v) for v in (NAN, "x")],
    *[bad("dispersion_law", "g_eff_m_s2", v) for v in (NAN, None)],
    *[bad("dispersion_law", "diameter", v) for v in (0.0, -1.0)],
    good("dispersion_law", "frequency", 15.0, lambda v: abs(v - 40.1889) < 1e-3),
    *[bad("plot_dispersion", "frequency", v) for v in ([10.0, NAN, 15.0], "abc", [])],
    *[bad("plot_dispersion", "wavelength", v) for v in ([0.066, 0.052], [0.066, -1.0, 0.04])],
    *[bad("plot_dispersion", "diameter", v) for v in (0.0, NAN)],
    bad("plot_dispersion", "thesis", "no"),
    good("fit_dispersion", "wavelength", [0.066, 0.052, 0.040],
         lambda r: r["runs"] == 3 and r["lambda0_over_d_error"] is not None),
    bad("plot_bin_spectra", "spectra", None),
    bad("plot_bin_spectra", "max_ratio", 0.0),
    bad("plot_bin_spectra", "components", ["vz"]),
    bad("plot_surface_waves", "waves", None),
    bad("plot_surface_waves", "d", 0.0),
    bad("plot_kinks", "k", None),
    bad("plot_kinks", "d", -1.0),
    bad("plot_phase_map", "pmap", pd.DataFrame()),
    bad("plot_phase_map", "level", 0.0),
    good("plot_phase_map", "thesis", False),
    # Simulation.relocate
    *[bad("Simulation.relocate", "indices", v) for v in ([0, 0], [30], [-1], [0.5], "a", [[0]])],
    *[bad("Simulation.relocate", "positions", v) for v in ([[0, NAN]], [[0, 0, 0]], "x",
                                                            [[0, 0], [1, 1]])],
    bad("Simulation.relocate", "positions",
        [dem.Simulation(_small_scene(), threads=1).positions[1].tolist()],
        label="onto disc 1"),
    bad("Simulation.relocate", "positions", [[0.005, -0.002]], label="below the floor"),
    bad("Simulation.relocate", "indices,positions", ([0, 1], [[0.005, 0.02], [0.005, 0.02]]),
        names="positions", label="two onto one spot"),
    bad("Simulation.relocate", "velocities", [[0, INF]]),
    bad("Simulation.relocate", "spins", [1.0, 2.0]),
    good("Simulation.relocate", "indices", np.array([3], np.int32)),
    good("Simulation.relocate", "velocities", [[0.0, -0.1]]),
    # hopper scenes
    *[bad("Scene.preset(hopper)", "hopper_angle_deg", v) for v in (-1.0, 85.0, NAN, "45", True)],
    bad("Scene.preset(hopper)", "width", 1.5e-3), bad("Scene.preset(hopper)", "wall_height", 0.03),
    bad("Scene.preset(hopper)", "lateral", "periodic"), bad("Scene.preset(hopper)", "lid", 0.2),
    *[bad("Scene.preset(hopper)", "exit_closed", v) for v in ("yes", 1, 0.0)],
    bad("Scene.preset(hopper)", "tilt_deg", 3.0, names="tilt_deg"),
    bad("Scene.preset(hopper)", "gamma_h", 0.2, names="gamma_h"),
    good("Scene.preset(hopper)", "exit_closed", np.bool_(True), _round_trips),
    good("Scene.preset(hopper)", "hopper_angle_deg", 0.0, _round_trips),
    bad("Scene.preset", "exit_closed", True),                  # a box scene
    good("Scene.hopper_fill_height", "n_particles", 5000, lambda h: 0.0 < h < 1.0),
    *[bad("hopper_walls", "exit_width", v) for v in (0.0, -1.0, NAN, "1", True)],
    *[bad("hopper_walls", "height", v) for v in (0.0, INF)],
    *[bad("hopper_walls", "angle_deg", v) for v in (-5.0, 90.0, NAN, None)],
    good("hopper_walls", "closed", True, lambda w: len(w) == 3),
    good("wedge_grid", "n", 50, lambda g: g.shape == (50, 2)),
    *[bad(f"hopper.{f}", "scene", v, names="scene") for f in ("hopper_width", "exit_centre")
      for v in (None, _small_scene())],
    bad("hopper.velocity_amplitude", "scene", None),
    *[bad("hopper.particles_for_fill", "fill_height", v) for v in (0.0, -1.0, NAN, INF, "1")],
    bad("hopper.particles_for_fill", "scene", _small_scene()),
    good("hopper.particles_for_fill", "fill_height", 1e-9, lambda n: n == 1),
    *[bad("hopper.clogged", "exit_times", v) for v in ([NAN], "x")],
    *[bad("hopper.clogged", "block", v) for v in (0.0, 0.6, NAN)],
    good("hopper.clogged", "block", 0.5, lambda c: c is False),
    *[bad(f"hopper.{f}", "scene", _small_scene()) for f in ("pour", "fill_hopper",
                                                             "run_discharge")],
    bad("hopper.fill_hopper", "bed", (1, 2, 3)),
    *[bad("hopper.fill_hopper", "sort_every", v) for v in (-1, 0.5)],
    good("hopper.fill_hopper", "samples_per_cycle", 10, lambda s: s.settled,
         isolate=True, timeout=300),
    good("hopper.pour", "threads", 1, lambda b: b[0].shape == (40, 2), isolate=True,
         timeout=300),
    *[bad("hopper.fill_height", "sim", v, names="sim") for v in (None, 5)],
    bad("hopper.fill_height", "sim", dem.Simulation(_small_scene(), threads=1), names="scene"),
    good("hopper.fill_height", "", None, lambda h: h > 0),
    *[bad("hopper.Discharge", "recycle", v) for v in ("yes", 1, None)],
    *[bad("hopper.Discharge", "seed", v) for v in (-1, 1.5, NAN)],
    *[bad(f"export.{f}", "scene", v) for f in ("scene_walls", "container_width")
      for v in (None, "table_8_1", 5)],
    good("export.scene_walls", "", None, lambda w: w.names == ["left", "right"]),
    good("export.container_width", "", None,
         lambda w: w == pytest.approx(H.hopper_width(_hopper_scene()), rel=1e-14)),
    bad("hopper.Discharge.load_state_dict", "state", {}, names="lacks"),
    bad("hopper.Discharge.load_state_dict", "state", H.Discharge(seed=4).state_dict(),
        names="seed", label="other seed"),
    bad("hopper.Discharge.load_state_dict", "state",
        H.Discharge(recycle=False, seed=3).state_dict(), names="recycle", label="parking"),
    bad("hopper.Discharge.load_state_dict", "state",
        dict(H.Discharge(seed=3).state_dict(), rng=np.array("{}")), names="rng", label="bad rng"),
    bad("hopper.Discharge.load_state_dict", "state",
        dict(H.Discharge(seed=3).state_dict(), rows=np.zeros((2, 6))), names="inconsistent",
        label="rows without counts"),
    good("hopper.Discharge.load_state_dict", "", None),
    *[bad("hopper.Discharge.pending", "sim", v) for v in (None, 5, "sim")],
    good("hopper.Discharge.pending", "", None, lambda df: len(df) == 0),
    *[bad("hopper.run_discharge", "cycles", v) for v in (0, -1, NAN, INF, "2")],
    *[bad("hopper.run_discharge", "transient_cycles", v) for v in (-1, NAN, 3, 5)],
    *[bad("hopper.run_discharge", "block_cycles", v) for v in (0, 1.5, 2)],
    bad("hopper.run_discharge", "cycles,transient_cycles", (2, 1), names="block_cycles",
        label="a window of one block"),
    *[bad("hopper.run_discharge", "sort_every", v) for v in (-1, 2.5)],
    bad("hopper.run_discharge", "recycle", "no"),
    bad("hopper.run_discharge", "samples_per_cycle", 0),
    bad("hopper.run_discharge", "scene", _hopper_scene(exit_closed=True), names="exit_closed"),
    good("hopper.run_discharge", "recycle", False, lambda r: r.inventory["parked"].iloc[-1] >= 0,
         isolate=True, timeout=300),
    *[bad("hopper.discharge_rate", "exit_times", v) for v in ([NAN], "a", [[0.1]])],
    *[bad("hopper.discharge_rate", "start", v) for v in (NAN, "0")],
    bad("hopper.discharge_rate", "stop", 0.0), bad("hopper.discharge_rate", "stop", -1.0),
    *[bad("hopper.discharge_rate", "block", v) for v in (0.0, -0.1, 0.6, 2.0, NAN)],
    *[bad("hopper.discharge_rate", "masses", v) for v in ([1.0], np.zeros(90), np.full(90, NAN))],
    good("hopper.discharge_rate", "block", 0.25, lambda r: r.blocks == 4 and r.exits == 90),
    *[bad("hopper.rate_ratio", "rate", v) for v in (None, 1.0, (1.0, 0.1))],
    bad("hopper.rate_ratio", "rate0", _hopper_rate(0.0)),
    *[bad("hopper.phase_rate", "exit_phases", v) for v in ([-0.1], [7.0], [NAN], "x")],
    *[bad("hopper.phase_rate", "cycles", v) for v in (0, -1, NAN)],
    *[bad("hopper.phase_rate", "frequency", v) for v in (0, NAN)],
    *[bad("hopper.phase_rate", "bins", v) for v in (0, 1.5, 10**7)],
    bad("hopper.phase_rate", "rate0", 0.0),
    good("hopper.phase_rate", "bins", 4, lambda df: df["count"].sum() == 3),
    *[bad(f"hopper.{f}", "gamma", v) for f in ("effective_gravity", "model_phase_rate")
      for v in (-1.0, NAN, 5.0)],
    *[bad("hopper.effective_gravity", "dphi", v) for v in (0.0, -1.0, 7.0, NAN)],
    bad("hopper.effective_gravity", "dphi", 5.0, names="gamma"),   # impact past the cycle
    bad("hopper.effective_gravity", "phase", [NAN]),
    good("hopper.effective_gravity", "gamma", 0.5, lambda g: np.all(g > 0)),
    *[bad("hopper.fit_impact_duration", "ratio", v) for v in (0.0, -1.0, NAN, 5.0, 0.01)],
    *[bad("hopper.fit_impact_duration", "gamma", v) for v in (1.0, 0.5, 4.0, NAN)],
    good("hopper.fit_impact_duration", "ratio", 0.6, lambda d: 0 < d < 2 * math.pi),
    *[bad("hopper.model_residuals", p, v) for p, v in (("gammas", [1.0]), ("ratios", [NAN, 1.0]),
                                                        ("errors", [0.0, 0.1]), ("dphi", 0.0),
                                                        ("gammas", []), ("errors", "x"))],
    *[bad("hopper.beverloo_fit", p, v) for p, v in (("exit_widths", [1e-3, 2e-3]),
                                                     ("rates", [1.0, -1.0, 2.0, 3.0]),
                                                     ("diameter", 0.0), ("diameter", NAN),
                                                     ("errors", [0.0, 1.0, 1.0, 1.0]),
                                                     ("rates", [1.0, NAN, 2.0, 3.0]))],
    good("hopper.beverloo_fit", "errors", [2.0, 5.0, 9.0, 13.0], lambda f: 0 < f.k < 4),
    bad("hopper.convection_grid", "sim", None),
    bad("hopper.convection_grid", "cell_size", -1.0),
    good("hopper.convection_grid", "cell_size", 2e-3, lambda g: g.cell >= 2e-3),
    bad("hopper.wall_and_centre_flow", "field", _probes(), names="field"),
    bad("hopper.wall_and_centre_flow", "band", 0.0),
    bad("hopper.wall_and_centre_flow", "min_occupancy", 2.0),
    bad("hopper.wall_and_centre_flow", "scene", _small_scene()),
    good("hopper.wall_and_centre_flow", "band", 2e-3,
         lambda d: d["centre_cells"] > 0 and d["centre_v"] == pytest.approx(1e-4)
         and d["up_wall"] == pytest.approx(1e-4 * math.cos(math.radians(45)))),
    *[bad("hopper.wall_contacts", "bed", v) for v in (None, 5, "/nonexistent_xyz/bed.npz")],
    *[bad("hopper.bed_at_phases", "scene", v) for v in (None, _small_scene())],
    *[bad("hopper.bed_at_phases", "cycles", v) for v in (-1, 1.5, NAN)],
    *[bad("hopper.bed_at_phases", "phases", v) for v in ([1.0], [-0.1], [NAN], [], "a")],
    bad("hopper.bed_at_phases", "mirror", "yes"),
    *[bad("hopper.landing_order", "scene", v) for v in (None, _small_scene())],
    *[bad("hopper.landing_order", "cycles", v) for v in (-1, 1.5, NAN)],
    *[bad("hopper.landing_order", "record_cycles", v) for v in (0, -1, 2.5, None)],
    *[bad("hopper.landing_order", "window", v, "window")
      for v in ((0.8, 0.7), (0.5,), "ab", (-0.1, 0.5), (0.5, 1.5), (NAN, 0.9), None)],
    *[bad("hopper.landing_order", "resolution", v) for v in (0.0, -0.01, 0.2, NAN, 1e-9)],
    *[bad("hopper.landing_order", "level", v) for v in (0.0, 1.5, NAN)],
    *[bad("hopper.landing_order", "seeds", v) for v in ([], [0, 0], [-1], "0", 3, [1.5])],
    bad("hopper.landing_order", "mirror", "yes"),
    *[bad("hopper.landing_summary", "order", v)
      for v in (None, {}, pd.DataFrame(), pd.DataFrame({"cycle": [1], "lead": [0.1]}))],
    *[bad("hopper.landing_summary", "at_phase", v) for v in (-0.1, 1.5, NAN, "a")],
    *[bad("plot_landing_order", "order", v) for v in (None, pd.DataFrame())],
    *[bad("plot_landing_order", "thesis_phase", v) for v in (1.5, NAN, "a")],
    *[bad("discharge.frequency_collapse", "table", v)
      for v in (None, _collapse_table().drop(columns="velocity"),
                _collapse_table().query("frequency == 10.0"))],
    *[bad("discharge.frequency_collapse", "min_gamma", v) for v in (-1.0, NAN, 4.0)],
    good("discharge.frequency_collapse", "min_gamma", 1.0,
         lambda c: c["gamma"]["points"] == 3 and c["velocity"]["points"] == 2
         and c["velocity"]["spread"] < 1e-9 < c["gamma"]["spread"]
         and c["verdict"] == "velocity collapses better"),
    *[bad("studies.KinkSpacingResult.combine", "results", v) for v in ([], None, ["x"], 5)],
    good("studies.KinkSpacingResult.combine", "results", [dem.studies.KinkSpacingResult.load(
        FIGURES_DIR / "data" / "kink_spacing" / "ramp_w400_h10_s16.json")] * 2,
         lambda r: len(r.table) == 6 and r.params["combined"] == 2),
    bad("studies.ClosedHopperResult.asymmetry", "constants", "formulas"),
    good("studies.ClosedHopperResult.asymmetry", "constants", "printed",
         lambda a: a["verdict"] == "seeded bed" and a["bed"] == pytest.approx(1.0)
         and a["bias"] == pytest.approx(0.0)),
    *[bad(f"studies.ClosedHopperResult.{m}", "estimate", v) for m in ("flows", "walls")
      for v in ("median", None, 1)],
    good("studies.ClosedHopperResult.flows", "estimate", "whole",
         lambda f: f["up_left"].tolist() == [1.3, 0.3, 1.3, 0.3]),
    bad("studies.ClosedHopperResult.asymmetry", "estimate", "median"),
    bad("plot_wall_flows", "estimate", "median"),
    *[bad("plot_wall_flows", "constants", v) for v in ("formulas", "both", None)],
    *[bad("plot_wall_flows", "result", v) for v in (None, pd.DataFrame())],
    bad("plot_wall_flows", "axes", [None]),
    good("plot_wall_flows", "constants", "printed", lambda axs: len(axs[1].containers) == 2),
]


def _plot_cases() -> list[Case]:
    """Rows of the dem.plot entry points."""
    D, A, P, C, S = ("plot.draw_bed", "plot.animate", "plot.plot_probes", "plot.plot_comparison",
                     "plot.save_figure")
    axes_bad = ("ax", 1, Make(new_figure))
    colours_bad = ("colour", 5, NAN, (2.0, 0.0, 0.0), (0.1, 0.2))
    many = [_snap()] * (dplot.MAX_FRAMES + 1)       # one dict, MAX_FRAMES + 1 times
    out = [
        # ---- draw_bed: the source and what it holds
        *[bad(D, "source", v) for v in (None, 5, [1.0, 2.0], "/nonexistent_dir_xyz/s.npz",
                                       os.path.abspath(__file__), {})],
        *[bad(D, "source", Make(f)) for f in (
            _snap_with(pos=np.zeros((20, 3))), _snap_with(vel=np.zeros((3, 2))),
            _snap_with(pos=np.full((20, 2), "a")), _snap_with(radius=np.zeros(20)),
            _snap_with(radius=np.full(20, -5e-4)), _snap_with(width=-1.0),
            _snap_with(pos=np.full((20, 2), 1e308)),
            _snap_with(wall_a=[[0.0, NAN]], wall_b=[[1.0, 0.0]], wall_kind=[0],
                       wall_names=["floor"]))],
        *[bad(D, "source", Make(lambda k=k: _snap_nan(k)), label=f"NaN in {k}")
          for k in ("pos", "vel", "omega", "radius")],
        bad(D, "source", Make(_snap_with(t=INF)), label="t = inf"),
        good(D, "source", Make(_bed_state), _discs(20)),
        good(D, "source", Make(_npz_file), _discs(20)),
        good(D, "source", Make(_sim), _discs(20)),
        good(D, "source", Make(_empty_snap), _discs(0), label="no particles"),
        good(D, "source,color_by,arrows", (Make(_empty_snap), "spin", True), _discs(0),
             label="no particles, spin, arrows"),
        good(D, "source", Make(_snap_with(pos=_snap()["pos"] * 1e200)), _discs(20),
             label="positions 1e200 m"),
        # ---- draw_bed: options
        *[bad(D, "ax", v) for v in axes_bad],
        good(D, "ax", Make(new_axes), _discs(20)),
        *[bad(D, "color_by", v) for v in ("temperature", "", b"speed", 5, True, {"a": 1},
                                         ["a"] * 20, np.arange(4.0), np.full(20, NAN),
                                         np.where(np.arange(20) == 5, INF, 1.0),
                                         np.ones((20, 1)), [[1.0], [2.0, 3.0]])],
        *[good(D, "color_by", v, _discs(20)) for v in ("speed", "height", "spin",
                                                      np.str_("height"), list(np.linspace(0, 1, 20)),
                                                      np.arange(20, dtype=np.int64),
                                                      np.arange(20, dtype=np.float32))],
        good(D, "color_by", None, _discs(20, values=False)),
        *[bad(D, "arrows", v) for v in ("yes", 1, None)],
        good(D, "arrows", np.bool_(True), _discs(20)),
        *[bad(D, "scene", v) for v in ("table_4_1", 5, {"width": 0.01})],
        good(D, "scene", dem.Scene(n_particles=20, width=0.01), _discs(20)),
        *[bad(D, "frame", v) for v in ("body", None, 5, ["lab"], np.array(["lab", "lab"]))],
        good(D, "frame", "container", _discs(20)),
        *[bad(D, "cmap", v) for v in ("colour", 5, ["r"])],
        good(D, "cmap", "magma", _discs(20)), good(D, "cmap", Make(colormap), _discs(20)),
        *[bad(D, p, v) for p in ("vmin", "vmax") for v in (NAN, INF, "0", True, [0.0])],
        bad(D, "vmin,vmax", (2.0, 1.0), names="vmin", label="vmin > vmax"),
        bad(D, "vmin", 1e300, label="vmin above every value"),
        bad(D, "vmax", -1e300, label="vmax below every value"),
        good(D, "vmin,vmax", (np.float32(0.0), np.int64(1)), _discs(20), label="numpy limits"),
        good(D, "vmin", 0.0, _discs(20)),
        *[bad(D, "colorbar", v) for v in ("yes", None)],
        good(D, "colorbar", False, _discs(20)),
        *[bad(D, "arrow_scale", v) for v in (0.0, -1.0, NAN, INF, "0.01", True, [0.01])],
        good(D, "arrows,arrow_scale", (True, np.float32(0.01)), _discs(20), label="float32 scale"),
        good(D, "arrows,arrow_scale", (True, 1e300), _discs(20), label="arrows 1e300 s long"),
        bad(D, "arrows,arrow_scale,source",
            (True, 1e10, Make(_snap_with(vel=np.full((20, 2), 1e300)))), names="arrow_scale",
            label="arrow tips beyond double precision"),
        *[bad(D, "title", v) for v in (5, None, ["t"], NAN)],
        good(D, "title", "a bed", lambda g: g["0.title"] == "a bed"),
        good(D, "title", False, lambda g: g["0.title"] == ""),
        *[bad(D, "limits", v) for v in ((0.0, 1.0), ((0.0, 1.0),), ((0.0, NAN), (0.0, 1.0)),
                                       ((1.0, 0.0), (0.0, 1.0)), ((0.0, 1.0), (2.0, 2.0)),
                                       ((0.0, INF), (0.0, 1.0)), "abc", 5,
                                       ((-1e308, 1e308), (0.0, 1.0)),
                                       (("a", "b"), ("c", "d")), ((0, 1), (0, 1, 2)))],
        good(D, "limits", ((0.0, 0.01), (0.0, 0.01)),
             lambda g: np.allclose(g["0.xlim"], (0.0, 0.01))),
        good(D, "limits", np.array([[0, 1e300], [0, 1e300]]),
             lambda g: g["0.xlim"][1] == 1e300, label="limits 1e300 m"),
        *[bad(D, p, v) for p in ("edgecolor", "facecolor") for v in colours_bad],
        good(D, "edgecolor", "k", _discs(20)),
        good(D, "color_by,facecolor", (None, (0.1, 0.2, 0.3)), _discs(20, values=False),
             label="one facecolor"),
        bad(D, "colour", "red"),
        # ---- animate: the frames
        *[bad(A, "snapshots", v) for v in (None, 5, [], (), "/nonexistent_dir_xyz/*.npz",
                                          "/nonexistent_dir_xyz", b"snaps", [5], [None], [{}],
                                          ["/nonexistent_dir_xyz/s.npz"])],
        *[bad(A, "snapshots", Make(f)) for f in (_snap, _bed_state, _sim)],
        bad(A, "snapshots", Make(lambda: [_snap(), _snap_nan("pos")]), label="NaN in frame 1"),
        bad(A, "snapshots", many, isolate=True, timeout=60.0, label="MAX_FRAMES + 1 frames"),
        bad(A, "snapshots,dpi", ([_snap()] * 60, 1000.0), names="snapshots", isolate=True,
            timeout=60.0, label="60 GIF frames at 1000 dpi"),
        good(A, "snapshots", Make(_npz_folder), _written()),
        good(A, "snapshots", Make(_npz_folder_with_partial), _written(),
             label="a folder with a partial .npz.tmp.npz"),
        good(A, "snapshots", Make(lambda: str(_npz_folder_with_partial() / "*.npz")),
             _written(), label="a glob matching a partial .npz.tmp.npz"),
        good(A, "snapshots", Make(_npz_glob), _written()),
        good(A, "snapshots", Make(lambda: (_bed_state(), _snap(seed=3))), _written(),
             label="tuple of a BedState and a dict"),
        good(A, "snapshots", Make(lambda: np.array([_snap(), _snap(seed=1)], dtype=object)),
             _written(), label="object array of dicts"),
        # ---- animate: the file and its size
        *[bad(A, "path", v) for v in (5, None, ["m.gif"], "m.avi", "m", "m.png",
                                     "/nonexistent_dir_xyz/m.gif")],
        bad(A, "path", Make(_folder_named_gif), label="a folder named movie.gif"),
        good(A, "path", Make(lambda: str(scratch("movie.GIF")())), _written(),
             label="str path, upper-case suffix"),
        *[bad(A, "fps", v) for v in (0.0, -1.0, NAN, INF, 1001.0, 1e300, True, "10", None)],
        good(A, "fps", np.float32(5.0), _written()), good(A, "fps", np.int64(5), _written()),
        *[bad(A, "dpi", v) for v in (0.0, -1.0, NAN, INF, 1001.0, True, "100", None)],
        bad(A, "dpi", 1e300, isolate=True, timeout=60.0),
        bad(A, "dpi,figsize", (1000.0, (100.0, 100.0)), names="dpi", label="1e10 pixels a frame"),
        good(A, "dpi", np.float64(10.0), _written()),
        *[bad(A, "figsize", v) for v in ((0.0, 1.0), (NAN, 1.0), (1e300, 1.0), (101.0, 1.0),
                                        "big", (1.0,), 5, ((1.0, 2.0), (3.0, 4.0)), ("a", "b"))],
        good(A, "figsize", (2.0, 1.5), _written()),
        good(A, "figsize", np.array([2, 1]), _written()),
        # ---- animate: the drawing options, checked before the first frame
        *[bad(A, "color_by", v) for v in ("temperature", np.full(20, NAN), [1.0, 2.0, 3.0], True)],
        good(A, "color_by", None, _written()), good(A, "color_by", "spin", _written()),
        good(A, "color_by", np.arange(20.0), _written()),
        *[bad(A, "frame", v) for v in ("body", None)], good(A, "frame", "container", _written()),
        *[bad(A, "arrows", v) for v in ("yes", 1)], good(A, "arrows", True, _written()),
        *[bad(A, "scene", v) for v in ("table_4_1", 5)],
        good(A, "scene", dem.Scene(n_particles=20, width=0.01), _written()),
        bad(A, "colour", "red"), bad(A, "ax", Make(new_axes)), bad(A, "colorbar", False),
        bad(A, "source", _snap()),
        *[bad(A, "cmap", v) for v in ("colour", 5)], good(A, "cmap", "magma", _written()),
        *[bad(A, "vmin", v) for v in (NAN, "0", 1e300)], bad(A, "vmax", -1e300),
        bad(A, "vmin,vmax", (1.0, 0.0), names="vmin"),
        good(A, "vmin,vmax", (0.0, 1.0), _written()),
        *[bad(A, "limits", v) for v in ((0.0, 1.0), ((0.0, NAN), (0.0, 1.0)))],
        good(A, "limits", ((0.0, 0.01), (0.0, 0.01)), _written()),
        *[bad(A, "title", v) for v in (5, None)], bad(A, "arrow_scale", -1.0),
        *[bad(A, p, "colour") for p in ("edgecolor", "facecolor")],
        # ---- plot_probes
        *[bad(P, "probes", v) for v in (None, 5, "probes.csv", {"time": [0.0, 1.0]},
                                       pd.DataFrame({"time": [0.0, 1.0]}))],
        *[bad(P, "probes", Make(f)) for f in (
            lambda: _plot_probes().drop(columns="com_height"), lambda: _plot_probes().iloc[:0],
            lambda: _plot_probes().iloc[:1], _probes_with("floor_normal", "abc"),
            _probes_with("floor_normal", lambda x: np.where(np.arange(x.size) == 7, NAN, x)),
            _probes_with("com_height", INF), _probes_with("time", lambda x: x[::-1].copy()),
            _probes_with("time", 0.1), _probes_with("cycle", lambda x: x.astype(object)))],
        good(P, "probes", Make(lambda: _plot_probes().astype(np.float32)), _flight_spans(4),
             label="float32 probes"),
        good(P, "probes", Make(lambda: type("Run", (), {"probes": _plot_probes()})()),
             _flight_spans(4), label="a RunResult-like object"),
        *[bad(P, "ax", v) for v in axes_bad],
        *[bad(P, "ax", Make(f)) for f in (axes_list(1), axes_list(3))],
        bad(P, "ax", ["a", "b"]),
        good(P, "ax", None, _flight_spans(4)),
        good(P, "ax", Make(new_axes), _flight_spans(4, axes=(0,))),
        good(P, "ax", Make(axes_pair), _flight_spans(4)),
        good(P, "ax", Make(axes_list(2)), _flight_spans(4)),
        *[bad(P, "weight", v) for v in (0.0, -1.0, NAN, INF, "1", True, [1.0])],
        good(P, "weight", np.float32(1.0), _flight_spans(4)),
        good(P, "weight", None, _flight_spans(4), label="weight estimated"),
        good(P, "weight", HUGE, _flight_spans(0), label="weight 1e300: never loaded"),
        bad(P, "weight,probes", (None, Make(lambda: _plot_probes(cycles=4).iloc[:30])),
            names="weight", label="under one cycle, no weight"),
        *[bad(P, "frequency", v) for v in (0.0, -20.0, NAN, INF, "20", True, 40.0, HUGE)],
        good(P, "frequency", np.int64(20), _flight_spans(4)),
        *[bad(P, "sim", v) for v in ("sim", 5, _small_scene())],
        good(P, "sim,weight", (Make(_sim), None), _flight_spans(4), label="weight from sim"),
        bad(P, "sim,probes", (Make(_sim), Make(lambda: _plot_probes().assign(
            cycle=lambda d: d.time * 15.0))), names="sim", label="sim at another frequency"),
        *[bad(P, "threshold", v) for v in (0.0, 1.0, NAN, -0.1, "0.02")],
        good(P, "threshold", np.float32(0.05), _flight_spans(4)),
        *[bad(P, "min_flight", v) for v in (-1.0, NAN, INF, "0")],
        good(P, "min_flight", 0.0, _flight_spans(4)),
        *[bad(P, "shade", v) for v in ("yes", 1, None)],
        good(P, "shade", False, _flight_spans(0)),
        # ---- plot_flight_kinds, plot_threshold_signals
        *[bad(P_, "beds", v) for P_ in ("plot.plot_flight_kinds", "plot.plot_threshold_signals")
          for v in (None, {}, [1.0], {10: 5}, {10: (_runs(), 5)},
                    Make(lambda: {10: (_runs().drop(columns="all_flights"), _deep_summary())}),
                    Make(lambda: {10: (_runs(), _deep_summary().drop(columns="dem_kind"))}))],
        *[bad("plot.plot_flight_kinds", "beds", Make(lambda k=k: {k: (_runs(), _deep_summary())}))
          for k in ("10", -10.0, NAN, True)],
        *[bad(P_, p, v) for P_ in ("plot.plot_flight_kinds", "plot.plot_threshold_signals")
          for p in ("alternation_level", "rate_level") for v in (0.0, NAN, "0.1", -1.0)],
        bad("plot.plot_threshold_signals", "ax_rate", Make(lambda: new_figure().add_subplot())),
        bad("plot.plot_threshold_signals", "ax_rate", Make(new_figure)),
        good("plot.plot_flight_kinds", "alternation_level", 0.15,
             lambda g: g["0.collection0.offsets"].tolist() == [[2.0, 10.0]]),
        good("plot.plot_threshold_signals", "rate_level", 0.5, lambda g: g["n_axes"] == 2),
        # ---- plot_sweep_shift
        *[bad("plot.plot_sweep_shift", "shift", v)
          for v in (None, [1.0], pd.DataFrame({"x": [1.0]}), pd.DataFrame({"gamma": [1.0]}))],
        *[bad("plot.plot_sweep_shift", "quantity", v) for v in ("x", None, 1)],
        *[bad("plot.plot_sweep_shift", "level", v) for v in (0.0, NAN, "2", INF)],
        good("plot.plot_sweep_shift", "quantity", "alternation", lambda g: len(g["0.lines"]) > 0),
        # ---- plot_comparison
        *[bad(C, "table", v) for v in (None, [1, 2, 3], 5, "table", pd.DataFrame({"x": [1.0]}))],
        *[bad(C, "table", Make(f)) for f in (
            lambda: _comparison()().iloc[:0], _comparison(gamma=None),
            _comparison(gamma=[2.0, NAN, 4.0]), _comparison(gamma=["a", "b", "c"]),
            _comparison(gamma=[-1.0, 2.0, 3.0]), _comparison(gamma=[2.0, 3.0, 1e300]),
            _comparison(dem_flight_1=[0.5, INF, 0.5]), _comparison(dem_flight_1=["a"] * 3),
            _comparison(map_flight_1=[-0.5, 0.5, 0.5]),
            _comparison(dem_seed_std_1=[-0.01, 0.0, 0.0]),
            _comparison(restitution=[2.0] * 3), _comparison(restitution=[NAN] * 3),
            _result(summary=[1, 2]), _result(restitution="half"),
            _result(flights=lambda: _flights().assign(flight_time=["a"] * 3)),
            _result(flights=lambda: _flights().assign(gamma=[INF] * 3)))],
        good(C, "table", Make(_result(flights=_flights)),
             lambda g: len(g["0.lines"]) > 0, label="result with flights"),
        good(C, "table", Make(_result(restitution=0.5)), lambda g: len(g["0.lines"]) > 0,
             label="result with restitution"),
        good(C, "table", Make(_comparison(gamma=[0.0, 0.5, 0.9], map_flight_1=[NAN] * 3,
                                          map_flight_2=[NAN] * 3)),
             lambda g: g["0.xlim"][0] < 0, label="gamma from 0, no map flights"),
        good(C, "table", Make(_comparison(gamma=np.array([2, 3, 4]))),
             lambda g: len(g["0.lines"]) > 0, label="integer gamma"),
        *[bad(C, "ax", v) for v in axes_bad],
        good(C, "ax", Make(new_axes), lambda g: len(g["0.lines"]) > 0),
        *[bad(C, "thresholds", v) for v in ("colour", "", 5, ["a"], {"a": NAN},
                                           {"a": (1.0, 2.0, 3.0)}, {"a": "x"})],
        *[good(C, "thresholds", v, lambda g: len(g["0.lines"]) > 0)
          for v in (None, {}, {"x": 2.2}, {"x": (2.2, "a mark")})],
        *[bad(C, "map_diagram", v) for v in ("diagram", 5, {"gamma": [1.0]})],
        *[bad(C, "map_diagram", Make(f)) for f in (_diagram(value=None),
                                                    lambda: _diagram()().iloc[:0],
                                                    _diagram(value=["a", "b", "c"]))],
        good(C, "map_diagram", Make(_diagram()), lambda g: len(g["0.lines"]) > 0),
        *[bad(C, "restitution", v) for v in (NAN, -0.1, 1.5, "0.5", True, INF)],
        good(C, "restitution", np.float32(0.5), lambda g: len(g["0.lines"]) > 0),
        good(C, "restitution", 1.0, lambda g: len(g["0.lines"]) > 0),
        # ---- save_figure (bounceball.plot's, re-exported)
        *[bad(S, "fig", v) for v in (None, "fig", Make(new_axes))],
        *[bad(S, "path", v) for v in (5, None, "/nonexistent_dir_xyz/f.png", "f.xyz", "f")],
        *[bad(S, "dpi", v) for v in (0.0, -1.0, NAN, 1e300, "100", True)],
        good(S, "dpi", np.float32(20.0), _written()),
        good(S, "path", Make(lambda: str(scratch("f.svg")())), _written(), label="an svg"),
    ]
    return out


CASES += _plot_cases()
BY_ID = {}
for _c in CASES:
    _k, _i = _c.id, 2
    while _k in BY_ID:
        _k, _i = f"{_c.id}#{_i}", _i + 1
    BY_ID[_k] = _c


# ---------------------------------------------------------------- runner
def _call(case: Case):
    entry = ENTRIES[case.entry]
    kwargs = entry.base()
    if "," in case.param:               # several arguments at once
        kwargs.update(zip(case.param.split(","), case.value, strict=True))
    elif case.param:
        kwargs[case.param] = case.value
    kwargs = {k: (v.factory() if isinstance(v, Make) else v) for k, v in kwargs.items()}
    return entry.call(**kwargs)


def _non_finite(x, depth=0) -> bool:
    """Any NaN/inf in a returned number, array or flat container?"""
    if depth > 3:
        return False
    if isinstance(x, (bool, np.bool_)):
        return False
    if isinstance(x, (numbers.Real, np.floating, np.integer)):
        return not math.isfinite(float(x))
    if isinstance(x, np.ndarray) and x.dtype.kind in "fiu":
        return not np.isfinite(x).all()
    if isinstance(x, dict):
        return any(_non_finite(v, depth + 1) for v in x.values())
    if isinstance(x, (list, tuple)):
        return any(_non_finite(v, depth + 1) for v in x if v is not None)
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return any(_non_finite(getattr(x, f.name), depth + 1) for f in dataclasses.fields(x)
                   if not isinstance(getattr(x, f.name), pd.DataFrame))
    return False


def outcome(key: str) -> tuple:
    """Run one row; returns ('ok', check_passed, non_finite) or
    ('raised', exception type name, message)."""
    case = BY_ID[key]
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            result = _call(case)
        except Exception as exc:  # noqa: BLE001 -- classified by the test
            return ("raised", type(exc).__name__, str(exc))
    passed = case.check(result) if case.check is not None else True
    # NaN is allowed only where the check accepts a DataFrame (e.g. compare's missing flight 2)
    return ("ok", bool(passed), _non_finite(result))


_ISOLATED: dict = {}


def _outcome_isolated(key: str, session) -> tuple:
    """The outcome of an isolated row: with the other isolated rows selected in
    this session, in one watched child (:func:`_catalogue.run_isolated`: each
    row within its own ``timeout``; a hang or a crash is recorded as
    ``("hang", timeout)`` or ``("crash", returncode)`` and a new child goes on)."""
    if key not in _ISOLATED:
        from _catalogue import module_prelude, run_isolated
        keys = [k for k in _selected_isolated(session) if k not in _ISOLATED]
        keys = keys if key in keys else [key, *keys]
        prelude = module_prelude(__file__, "dem_catalogue", f"KEYS = {keys!r}", "def run(i):",
                                 "    return {'got': list(mod.outcome(KEYS[i]))}")
        for k, r in zip(keys, run_isolated(prelude, len(keys),
                                           timeout=[BY_ID[k].timeout for k in keys]), strict=True):
            _ISOLATED[k] = (tuple(r["got"]) if r["status"] == "returned" else
                            ("hang", BY_ID[k].timeout) if r["status"] == "hang" else
                            ("crash", r.get("returncode", f"{r.get('type')}: {r.get('message')}")))
    return _ISOLATED[key]


def _selected_isolated(session) -> list:
    """The keys of this module's isolated rows among the session's selected tests."""
    out = []
    for item in session.items:
        key = getattr(getattr(item, "callspec", None), "params", {}).get("key")
        if getattr(item, "module", None) is sys.modules[__name__] and key in BY_ID \
                and BY_ID[key].isolate:
            out.append(key)
    return out


VALUE_ERROR_SUBCLASSES = ("LammpsFileError",)   # raised as ValueErrors that say more


def _marks(case: Case):
    return [pytest.mark.slow] if case.slow else []


@pytest.mark.parametrize("key", [pytest.param(k, marks=_marks(c), id=k) for k, c in BY_ID.items()])
def test_bad_input(key, request):
    case = BY_ID[key]
    got = _outcome_isolated(key, request.session) if case.isolate else outcome(key)
    assert got[0] in ("ok", "raised"), f"{key}: {got}"     # no crash, no hang
    if case.raises:
        assert got[0] == "raised", f"{key}: expected ValueError/TypeError, the call worked"
        kind, msg = got[1], got[2]
        assert kind in ("ValueError", "TypeError") or kind.endswith("DecodeError") \
            or kind in VALUE_ERROR_SUBCLASSES, \
            f"{key}: raised {kind}: {msg}"
        want = case.names or case.param
        assert want in msg, f"{key}: the message does not name {want!r}: {msg}"
    else:
        assert got[0] == "ok", f"{key}: expected to work, raised {got[1]}: {got[2]}"
        assert got[1], f"{key}: the result failed its check"
        assert not got[2], f"{key}: the result holds NaN or inf"


def test_catalogue_size(capsys):
    n_bad = sum(c.raises for c in CASES)
    entries = {c.entry for c in CASES}
    assert entries == set(ENTRIES), f"entry points without rows: {set(ENTRIES) - entries}"
    assert len(CASES) >= 400
    with capsys.disabled():
        print(f"\nbad-input catalogue (dem): {len(CASES)} cases over {len(entries)} entry points "
              f"({n_bad} must raise naming the parameter, {len(CASES) - n_bad} must work; "
              f"{sum(c.isolate for c in CASES)} isolated with a time limit, "
              f"{sum(c.slow for c in CASES)} slow)")
