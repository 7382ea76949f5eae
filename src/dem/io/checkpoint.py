"""Checkpoints: everything a run needs to continue bit for bit, in one npz file.

:func:`save_checkpoint` writes the state of a :class:`dem.Simulation` (particles,
neighbour lists with their contact history, force buffers, statistics, the probe
rows, the clock, the engine's row order) and the state of the run's stateful
observers; :func:`load_checkpoint` (:meth:`dem.Simulation.resume`) reads it back
with every array checked, so a truncated, corrupted or foreign file raises a
``ValueError`` naming it. :class:`Checkpoint` is the writer a run calls after
every sample (HOOMD's triggered writers)::

    sim.run(60, observers=[counter, dem.Checkpoint("bed.ckpt.npz", every=5)])
    sim = dem.Simulation.resume("bed.ckpt.npz", scene, observers=[counter])

It writes when the run starts (a run that blows up before its first period
keeps a good file), every ``every`` cycles, and when the run ends, also on
Ctrl-C (:meth:`dem.Simulation.run` holds a Ctrl-C until the current sample is
complete, so the state is whole). On a blow-up it writes nothing:
the file keeps the last good state, which :class:`dem.SimulationError` names.

Observers with ``state_dict()``/``load_state_dict()`` (e.g.
:class:`dem.hopper.Discharge`, the accumulators of :mod:`dem.fields`) are
saved with the state; on resume they are matched in order with the stateful
observers passed to :meth:`dem.Simulation.resume` (writers such as this one
hold no state and may sit anywhere in the list).
"""
from __future__ import annotations

import math
import pathlib
import tomllib
import zipfile

import numpy as np
import pandas as pd

from bounceball.validation import check_int, check_real

from .._engine.neighbors import work_split
from .files import Writer, atomic_savez

__all__ = ["save_checkpoint", "load_checkpoint", "Checkpoint", "CHECKPOINT_VERSION"]

CHECKPOINT_VERSION = 2
PARTICLE_KEYS = ("pos", "vel", "v_eval", "omega", "w_eval", "radius", "mass", "inertia")
NEIGHBOUR_KEYS = ("start", "partner", "hist", "wstart", "wlist", "wall_hist", "wall_touch",
                  "pos_built", "offset_built")


def _scene_difference(saved: str, given: str) -> str:
    """Which scene keys differ between two scene TOML texts (for the mismatch message)."""
    try:
        a, b = tomllib.loads(saved), tomllib.loads(given)
    except tomllib.TOMLDecodeError:
        return "the checkpoint's scene cannot be parsed"

    def flat(d, prefix=""):
        out = {}
        for k, v in d.items():
            if isinstance(v, dict):
                out.update(flat(v, f"{prefix}{k}."))
            else:
                out[prefix + k] = v
        return out

    fa, fb = flat(a), flat(b)
    keys = sorted(set(fa) | set(fb))
    diff = [f"{k} = {fa.get(k, '(unset)')!r} in the checkpoint, {fb.get(k, '(unset)')!r} given"
            for k in keys if fa.get(k) != fb.get(k)]
    return "; ".join(diff[:6]) + (f" (and {len(diff) - 6} more)" if len(diff) > 6 else "") \
        if diff else "the scene texts differ"


def save_checkpoint(sim, path, observers=()) -> pathlib.Path:
    """Everything needed to continue bit for bit (written atomically).

    ``observers`` (those of the run, in order; :class:`Checkpoint` passes the run's)
    that have a ``state_dict()`` method are saved with the state: it
    returns a mapping of names to numpy arrays of numbers, booleans or
    strings (e.g. :class:`dem.hopper.Discharge`, whose exit table, crossing
    times and random state would otherwise be lost on resume).
    :func:`load_checkpoint` (:meth:`dem.Simulation.resume`) gives them back through
    their ``load_state_dict``.
    """
    path = pathlib.Path(path)
    arrays = observer_arrays(observers)
    arrays.update({f"p_{k}": getattr(sim.particles, k) for k in PARTICLE_KEYS})
    arrays.update({f"nb_{k}": getattr(sim.neighbours, k) for k in NEIGHBOUR_KEYS})
    arrays.update({f"stats_{k}": v for k, v in sim.stats._asdict().items()})
    # between calls the buffers hold the complete forces (Verlet) in row 0
    arrays["force"] = sim.forces.force[0]
    arrays["torque"] = (sim.friction.torque[0] if sim.friction is not None
                        else np.zeros(sim.scene.n_particles))
    arrays["wall_force"] = sim.forces.total_wall_force
    arrays["wall_contacts"] = sim.forces.wall_contacts
    arrays["wall_collisions"] = sim.forces.wall_collisions
    arrays["engine_order"] = sim.engine_order
    arrays["sort_every"] = sim.sort_every
    arrays["sort_clock"] = sim._sort_clock
    rows = pd.DataFrame(sim._rows)
    atomic_savez(path, version=CHECKPOINT_VERSION, t=sim.t, forces_valid=sim.forces_valid,
                 settled=sim.settled, cycle_index=sim.cycle_index,
                 samples_per_cycle=sim.samples_per_cycle, dt=sim.dt, threads=sim.threads,
                 scene=sim.scene.to_toml(),
                 row_names=np.array(list(rows.columns), dtype=str),
                 row_data=rows.to_numpy(dtype=float) if len(rows) else np.zeros((0, 0)), **arrays)
    return path


def load_checkpoint(cls, path, scene, samples_per_cycle: int = 20,
                    threads: int | None = None, *, observers=(),
                    sort_every: int | None = None):
    """Rebuild a ``cls`` (:class:`dem.Simulation`) from :func:`save_checkpoint`
    (:meth:`dem.Simulation.resume` calls this).

    ``scene`` and ``samples_per_cycle`` must be those that wrote it
    (checked; ``ValueError`` otherwise). ``threads`` defaults to the
    checkpoint's, which continues bit for bit, and so does ``sort_every``
    (checkpoints written before spatial sorting existed: 0). A truncated, corrupted or
    inconsistent file raises ``ValueError`` naming it.

    ``observers``: fresh instances of the run's stateful observers (those
    with ``load_state_dict``), in the order they had in the run's list; each
    gets the state its predecessor had when the checkpoint was written
    (``ValueError`` if the checkpoint holds none for it, or one of another
    class). Writers and other stateless observers may be left out. Pass the
    same objects to the resumed run, e.g.::

        counter = dem.hopper.Discharge(seed=s)
        sim = Simulation.resume(ck, scene, observers=[counter])
        sim.run(cycles, observers=[counter, dem.Checkpoint(ck)])

    States in the checkpoint that no observer takes back are reported by a
    ``RuntimeWarning``.
    """
    observers = tuple(observers)
    for ob in observers:
        if not callable(ob):
            raise TypeError(f"observers must be callables taking the simulation, got {ob!r}")
    if sort_every is not None:
        sort_every = check_int("sort_every", sort_every, 0)
    path = str(path)
    try:
        z = np.load(path, allow_pickle=False)
    except (OSError, ValueError, zipfile.BadZipFile, EOFError) as exc:
        raise ValueError(f"checkpoint {path!r} cannot be read: {exc}") from None
    try:
        with z:
            data = {k: z[k] for k in z.files}
    except (OSError, ValueError, zipfile.BadZipFile, EOFError, KeyError) as exc:
        raise ValueError(f"checkpoint {path!r} is truncated or corrupted: {exc}") from None

    def need(key):
        if key not in data:
            raise ValueError(f"checkpoint {path!r} lacks {key!r} (not a dem checkpoint, or "
                             "written by an older version)")
        return data[key]

    if int(need("version")) != CHECKPOINT_VERSION:
        raise ValueError(f"checkpoint {path!r} has version {int(data['version'])}, "
                         f"this dem reads version {CHECKPOINT_VERSION}")
    if str(need("scene")) != scene.to_toml():
        raise ValueError(f"scene does not match the scene of checkpoint {path!r}: "
                         f"{_scene_difference(str(data['scene']), scene.to_toml())}")
    spc = int(need("samples_per_cycle"))
    if spc != samples_per_cycle:
        raise ValueError(f"samples_per_cycle = {samples_per_cycle} differs from the "
                         f"checkpoint's {spc} ({path!r}): resume with samples_per_cycle={spc}")
    ck_threads = int(need("threads"))
    ck_sort = int(data.get("sort_every", 0))
    sim = cls(scene, samples_per_cycle, ck_threads if threads is None else threads,
              sort_every=ck_sort if sort_every is None else sort_every)
    if float(need("dt")) != sim.dt:
        raise ValueError(f"checkpoint {path!r} was written with dt = {float(data['dt'])!r}, "
                         f"this scene gives {sim.dt!r}")
    p = {k: need(f"p_{k}").copy() for k in PARTICLE_KEYS}
    nb = {k: need(f"nb_{k}").copy() for k in NEIGHBOUR_KEYS}
    _check_arrays(path, p, nb, scene.n_particles, len(sim.walls))
    sim.particles = sim.particles._make(
        np.ascontiguousarray(p[k], dtype=float) for k in PARTICLE_KEYS)
    nb_tuple = sim.neighbours._replace(**nb)
    split = work_split(nb_tuple.start, nb_tuple.partner, nb_tuple.wstart, sim.threads,
                       nb_tuple.pos_built, sim.model.periodic, sim.model.box_w)
    sim.neighbours = nb_tuple._make(tuple(nb_tuple)[:len(nb_tuple) - len(split)] + split)
    force = need("force")
    torque = need("torque")
    wall_force = need("wall_force")
    n, nw = scene.n_particles, len(sim.walls)
    if force.shape != (n, 2) or torque.shape != (n,) or wall_force.shape != (nw, 2):
        raise ValueError(f"checkpoint {path!r}: force arrays have wrong shapes")
    sim.forces.force[0] = force
    sim.forces.total_wall_force[:] = wall_force
    for k in ("wall_contacts", "wall_collisions"):
        arr = need(k)
        if arr.shape != (nw,):
            raise ValueError(f"checkpoint {path!r}: {k} has the wrong shape")
        getattr(sim.forces, k)[:] = arr
    if sim.friction is not None:
        sim.friction.torque[0] = torque
    st = sim.stats
    for k in st._fields:
        arr = need(f"stats_{k}")
        getattr(st, k)[:] = arr
    order = np.asarray(data.get("engine_order", np.arange(n)))
    if order.shape != (n,) or order.dtype.kind not in "iu" or \
            not np.array_equal(np.sort(order), np.arange(n)):
        raise ValueError(f"checkpoint {path!r}: engine_order is not a permutation of "
                         f"the {n} particles")
    sim._set_order(order.astype(np.int64))
    sim._sort_clock = int(data.get("sort_clock", 0))
    if sim._sort_clock < 0:
        raise ValueError(f"checkpoint {path!r}: negative sort_clock")
    sim.t = float(need("t"))
    sim.forces_valid = bool(need("forces_valid"))
    sim.settled = bool(need("settled"))
    sim.cycle_index = int(need("cycle_index"))
    if not (math.isfinite(sim.t) and sim.cycle_index >= 0):
        raise ValueError(f"checkpoint {path!r}: invalid time or cycle index")
    expect_t = sim.cycle_index * sim.steps_per_sample * sim.dt
    if sim.settled and abs(sim.t - expect_t) > 1e-6 * max(1.0, abs(expect_t)) + 10 * sim.dt:
        raise ValueError(f"checkpoint {path!r}: time {sim.t!r} s does not match its cycle "
                         f"index {sim.cycle_index} (expected {expect_t!r} s)")
    names = [str(x) for x in need("row_names")]
    row_data = need("row_data")
    if names and (row_data.ndim != 2 or row_data.shape[1] != len(names)):
        raise ValueError(f"checkpoint {path!r}: probe table has the wrong shape")
    rows = pd.DataFrame(row_data, columns=names) if names else pd.DataFrame()
    for col in rows.columns:
        if col == "contacts" or col.endswith("_contacts") or col.endswith("_collisions"):
            rows[col] = rows[col].astype(int)
    sim._rows = rows.to_dict(orient="records")
    restore_observers(path, data, observers)
    return sim


def _observer_name(ob) -> str:
    cls = type(ob)
    return f"{cls.__module__}.{cls.__qualname__}"


def observer_arrays(observers) -> dict:
    """Checkpoint arrays of the observers with ``state_dict()``: ``observer_names``
    (one per observer, "" for those without state) and ``obs<i>_<key>``."""
    names, arrays = [], {}
    for i, ob in enumerate(observers):
        get = getattr(ob, "state_dict", None)
        if not callable(get) or not callable(getattr(ob, "load_state_dict", None)):
            names.append("")
            continue
        names.append(_observer_name(ob))
        state = get()
        if not isinstance(state, dict):
            raise TypeError(f"observers[{i}] ({type(ob).__name__}).state_dict() must return a "
                            f"dict of numpy arrays, got {type(state).__name__}")
        for k, v in state.items():
            a = np.asarray(v)
            if not isinstance(k, str) or a.dtype.kind not in "biufU":
                raise TypeError(f"observers[{i}] ({type(ob).__name__}).state_dict()[{k!r}] must "
                                f"be a str key to an array of numbers, booleans or strings "
                                f"(dtype {a.dtype})")
            arrays[f"obs{i}_{k}"] = a
    arrays["observer_names"] = np.array(names, dtype=str)
    return arrays


def restore_observers(path, data: dict, observers) -> None:
    """Give the checkpoint's observer states back (:meth:`dem.Simulation.resume`).

    The states saved (at the positions their observers had in the run's list)
    are matched in order with the stateful ``observers`` given here."""
    import warnings
    names = [str(x) for x in data.get("observer_names", np.array([], dtype=str))]
    saved = [(i, n) for i, n in enumerate(names) if n]
    stateful = [ob for ob in observers if callable(getattr(ob, "load_state_dict", None))]
    for j, ob in enumerate(stateful):
        if j >= len(saved):
            raise ValueError(f"checkpoint {path!r} holds the state of {len(saved)} observer(s), "
                             f"not of a stateful observer number {j + 1} ({type(ob).__name__}): "
                             "pass the run's stateful observers, in order")
        i, name = saved[j]
        if name != _observer_name(ob):
            raise ValueError(f"checkpoint {path!r}: stateful observer number {j + 1} is a "
                             f"{_observer_name(ob)}, the checkpoint holds the state of a {name}")
        prefix = f"obs{i}_"
        state = {k[len(prefix):]: v for k, v in data.items() if k.startswith(prefix)}
        try:
            ob.load_state_dict(state)
        except (ValueError, KeyError, TypeError) as exc:
            raise ValueError(f"checkpoint {path!r}: the state of {type(ob).__name__} "
                             f"cannot be restored: {exc}") from None
    left = [f"{n}" for _, n in saved[len(stateful):]]
    if left:
        warnings.warn(f"checkpoint {path!r} holds the state of {', '.join(left)}, not restored: "
                      "pass fresh instances to Simulation.resume(observers=...) to continue "
                      "their counts", RuntimeWarning, stacklevel=3)


def _check_arrays(path, p, nb, n, n_walls) -> None:
    """Shapes, finiteness and index ranges of a checkpoint's state."""
    def bad(what):
        raise ValueError(f"checkpoint {path!r}: {what}")

    for k in ("pos", "vel", "v_eval"):
        if p[k].shape != (n, 2):
            bad(f"{k} has shape {p[k].shape}, expected {(n, 2)}")
    for k in ("omega", "w_eval", "radius", "mass", "inertia"):
        if p[k].shape != (n,):
            bad(f"{k} has shape {p[k].shape}, expected {(n,)}")
    for k, v in p.items():
        if not np.all(np.isfinite(v)):
            bad(f"{k} holds non-finite values")
    if np.any(p["radius"] <= 0) or np.any(p["mass"] <= 0) or np.any(p["inertia"] <= 0):
        bad("radius, mass and inertia must be positive")
    for rows, items, name in ((nb["start"], nb["partner"], "start/partner"),
                              (nb["wstart"], nb["wlist"], "wstart/wlist")):
        if rows.shape != (n + 1,) or rows[0] != 0 or np.any(np.diff(rows) < 0) or \
                rows[-1] != items.shape[0]:
            bad(f"{name}: row index array is not a monotone CSR index over {n} particles")
    if nb["hist"].shape != nb["partner"].shape:
        bad("hist and partner differ in length")
    row_of = np.repeat(np.arange(n), np.diff(nb["start"]))
    if nb["partner"].size and (np.any(nb["partner"] <= row_of) or np.any(nb["partner"] >= n)):
        bad("partner indices out of range (each must exceed its row and be < N)")
    if nb["wlist"].size and (np.any(nb["wlist"] < 0) or np.any(nb["wlist"] >= n_walls)):
        bad("wall indices out of range")
    if nb["wall_hist"].shape != (n, n_walls) or nb["wall_touch"].shape != (n, n_walls) or \
            nb["pos_built"].shape != (n, 2) or \
            nb["offset_built"].shape != (2,):
        bad("neighbour arrays have wrong shapes")
    for k in ("start", "partner", "wstart", "wlist"):
        if nb[k].dtype.kind not in "iu":
            bad(f"{k} must be an integer array")
        nb[k] = nb[k].astype(np.int64)


class Checkpoint(Writer):
    """Writer of a resumable checkpoint: pass it in ``Simulation.run(observers=[...])``.

    Parameters
    ----------
    path : path
        The checkpoint file (npz), rewritten atomically; its folder must be
        writable and the path must not be a folder (checked when the run starts).
    every : float
        Cycles between writes (rounded to the sample grid, at least one sample).
    final : bool
        Also write when the run ends (normally or on Ctrl-C); default True.

    Attributes
    ----------
    last_good : str or None
        The file as last written by this writer (None before the first write);
        :class:`dem.SimulationError` reports it when a run blows up.
    """

    def __init__(self, path, every: float = 1.0, *, final: bool = True):
        if not isinstance(path, (str, pathlib.PurePath)) or not str(path).strip():
            raise TypeError(f"path must be a file path, got {path!r}")
        self.path = pathlib.Path(path)
        self.every = check_real("every", every, low=0.0, low_open=True)
        if not isinstance(final, bool):
            raise TypeError(f"final must be True or False, got {final!r}")
        self.final = final
        self.last_good: str | None = str(self.path) if self.path.is_file() else None
        self._observers: tuple = ()
        self._period = 0

    target_name = "Checkpoint path"

    def __repr__(self) -> str:
        return f"Checkpoint({str(self.path)!r}, every={self.every:g})"

    def _start(self, sim, observers: tuple) -> None:
        """Remember the run's observers and write the starting state."""
        self._observers = observers
        self._period = max(1, int(round(self.every * sim.samples_per_cycle)))
        self.write(sim)

    def _due(self, sim) -> bool:
        return sim.cycle_index % self._period == 0

    def end_run(self, sim, error) -> None:
        """A final write when the run ended normally or was interrupted between
        samples; none after a blow-up (the file keeps the last good state)."""
        if not self.final or not self._started:
            return
        if error is None or (isinstance(error, KeyboardInterrupt) and sim.between_samples):
            self.write(sim)

    def write(self, sim) -> str | None:
        """Write the checkpoint now, unless the state holds non-finite numbers
        (then the file keeps its last good state; the run stops at its next step)."""
        p = sim.particles
        if not (np.all(np.isfinite(p.pos)) and np.all(np.isfinite(p.vel))
                and np.all(np.isfinite(p.omega))):
            return self.last_good
        save_checkpoint(sim, self.path, self._observers)
        self.last_good = str(self.path)
        return self.last_good

    _write = write
