"""The simulation: a :class:`Simulation` holds the state of one scene and
advances it, sampling probes and writing snapshots and checkpoints as it goes
(HOOMD-style: state + plugged-in observers; the hot loop is
:func:`dem._engine.integrate.run_steps` over the bundles of :mod:`dem._engine.state`).

Time is chunked into samples: a cycle ``T = 1/f`` is split into
``samples_per_cycle`` equal chunks of an integer number of steps, so ``dt``
is lowered slightly (reported as ``Simulation.dt``) and probes land on exact
phases.

Reproducibility: same scene, seed, ``samples_per_cycle`` and ``threads`` on
the same platform give bitwise identical runs, with or without an
interruption and resume from a checkpoint. ``threads`` is the number of
chunks the force sweep is split into (each run by one thread): the result
depends on it (per-particle force sums are grouped by chunk), not on how many
cores actually run the chunks. The difference is at the last bit in one step,
but the bed is chaotic: a ``threads=1`` and a ``threads=2`` run part by about
a diameter within 1-2 cycles, and only their statistics agree (e.g. the mean
centre-of-mass height, within its standard error). ``threads=1`` reproduces the
serial engine exactly.

Spatial sorting (``sort_every``, off by default): every ``sort_every`` steps
the engine renumbers its rows in spatial order (:func:`dem._engine.neighbors.spatial_order`,
LAMMPS's ``atom_modify sort``), which keeps a mixing bed fast. The public
arrays (``positions``, ``velocities`` ..., :meth:`set_state`,
:meth:`relocate`, snapshots) stay in the user's particle order; only the
engine's rows move. A sorted run sums the forces of each particle in another
order, so it differs from an unsorted one at the last bit in a step (and, the
dynamics being chaotic, by a diameter within a few cycles); it is bitwise reproducible for a
fixed ``sort_every`` and thread count, across checkpoint/resume too.
"""
from __future__ import annotations

import contextlib
import math
import os
import time
from dataclasses import dataclass, field

import numba
import numpy as np
import pandas as pd

from bounceball.validation import check_int, check_real

from . import warmup
from ._engine import neighbors
from .geometry import Walls, box_walls, check_positions, hopper_walls, wedge_grid
from ._engine.integrate import run_steps
from .parameters import particle_inertia, particle_mass
from .io.checkpoint import load_checkpoint, save_checkpoint
from .io.snapshot import Snapshots, write_snapshot
from .scene import Scene
from ._engine.state import (LEAPFROG, VERLET, ContactLaw, Friction, Model, Particles, Status, WallArrays,
                    forces, frictionless, particles, stats)

__all__ = ["Simulation", "SimulationError", "RunResult"]

WARN_OVERLAP = 0.03      # thesis MAX_OVERLAP: report contacts above 3 % of the smaller radius
BLOWUP_OVERLAP = 0.5     # an overlap of half a radius means the run has blown up
FLAG_OVERLAP = 0.2       # an overlap of a fifth of a radius flags the result
ENERGY_MARGIN = 1.5      # kinetic energy above 1.5 x Simulation.energy_bound flags the result
CHECKPOINT_VERSION = 2
_FRICTIONLESS = frictionless()   # the kernels' friction argument for a frictionless scene


@contextlib.contextmanager
def kernel_threads(threads: int):
    """Run numba's parallel regions on ``threads`` threads (at most numba's
    pool) for the duration of the block, then restore the caller's count.

    The engine splits its work into ``threads`` chunks, but every ``prange``
    region starts as many OpenMP threads as numba's current count. A
    one-thread simulation left at the default count woke the idle worker at
    every step, and the worker spun between steps: one run kept both cores
    busy and two runs side by side each ran at half speed. Results do not
    depend on this count (the chunks fix the summation order)."""
    threads = check_int("threads", threads, 1)
    want = min(threads, numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]
    before = numba.get_num_threads()
    if want == before:
        yield
        return
    numba.set_num_threads(want)
    try:
        yield
    finally:
        numba.set_num_threads(before)


# ---- the threads default and the load fallback (issue 28) -------------------------------
THREADS_PAY_FROM = 3300     # particles: below this the default ``threads`` is one chunk
# (issue 28: the idle benchmark of 2026-12-24, figures/bench_dem.json, ``beds (about a
# cycle each): thread crossover``: two threads pay from about 3300 discs of the thesis's
# flying beds; 0.91x at 1000 (Table 2.3) and 0.87x at 2000 (Table 3.1))
ADAPT_TO_LOAD = True        # run a multi-chunk step on fewer OS threads when cores are busy
LOAD_PROBE_EVERY = 1.0      # seconds between two looks at the machine's load
_probe_cache: dict = {"t": -math.inf, "looks": []}   # the last looks (busy tasks elsewhere)


def default_threads(n_particles: int) -> int:
    """``threads`` of ``Simulation(threads=None)``: one chunk below
    :data:`THREADS_PAY_FROM` particles (where a two-thread step is no faster
    over a cycle of the thesis's beds: a 1000-disc step takes about 20-30 us, a parallel region costs 1.5-2 us
    to enter and leave, and the two chunks share particles), else numba's
    thread count. It depends on the bed size only, never on the load, so a
    default run gives the same bits on a busy and on an idle machine."""
    if n_particles < THREADS_PAY_FROM:
        return 1
    return int(numba.get_num_threads())


def _own_running_tasks() -> int:
    """Threads of this process that are running or runnable (state R)."""
    n = 0
    try:
        for task in os.scandir("/proc/self/task"):
            try:
                with open(f"/proc/self/task/{task.name}/stat") as fh:
                    stat = fh.read()
            except OSError:
                continue
            if stat[stat.rfind(")") + 2:].startswith("R"):
                n += 1
    except OSError:
        return 1
    return n


def busy_elsewhere() -> int:
    """Runnable tasks on the machine that are not this process's: the
    running count of ``/proc/loadavg`` minus this process's running threads,
    looked at no more than once every :data:`LOAD_PROBE_EVERY` seconds; the
    median of the last three looks (one look is a snapshot; no sleeping
    between looks, which on a busy machine waits for the scheduler). 0 where
    /proc is missing."""
    now = time.monotonic()
    looks = _probe_cache["looks"]
    if now - _probe_cache["t"] >= LOAD_PROBE_EVERY or not looks:
        try:
            with open("/proc/loadavg") as fh:
                running = int(fh.read().split()[3].split("/")[0])
        except (OSError, ValueError, IndexError):
            return 0
        looks.append(max(0, running - _own_running_tasks()))
        del looks[:-3]
        _probe_cache["t"] = now
    return int(sorted(looks)[len(looks) // 2])


def os_threads(chunks: int) -> int:
    """OS threads to run ``chunks`` force chunks on: ``chunks`` (at most
    numba's pool and this process's cores), fewer when other processes keep
    cores busy (:func:`busy_elsewhere`; only if :data:`ADAPT_TO_LOAD`). The
    result of a run depends on the chunks only, not on this count, so the
    fallback changes speed, never bits. A step of a few tens of microseconds
    cannot afford a thread that the scheduler has parked behind another
    process: every parallel region then waits a time slice for it (measured:
    a two-thread run at load 5-6 fell 4-40x behind a one-thread run)."""
    want = min(int(chunks), numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]
    if want <= 1 or not ADAPT_TO_LOAD:
        return max(1, want)
    try:
        cores = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        cores = os.cpu_count() or 1
    return max(1, min(want, cores - busy_elsewhere()))


class SimulationError(RuntimeError):
    """A run blew up; ``checkpoint`` names the last good checkpoint (or None)."""

    def __init__(self, message: str, checkpoint: str | None):
        super().__init__(message + (f"; last good checkpoint: {checkpoint}" if checkpoint else
                                    "; no checkpoint was written"))
        self.checkpoint = checkpoint


@dataclass
class RunResult:
    """What :meth:`Simulation.run` returns.

    Attributes
    ----------
    probes : pandas.DataFrame
        One row per sample: ``time``, ``cycle``, ``phase`` (in [0, 2 pi)),
        ``floor_y`` (base position), per wall ``<name>_normal`` and
        ``<name>_tangential`` force the particles exert [N] (normal positive
        when pushing on the wall), ``com_height`` (4.14: mean particle height
        above the base), ``temperature`` (4.15, per unit mass), ``kinetic_energy``
        (translation + rotation), ``contacts`` (pairs and walls, last step),
        per wall ``<name>_contacts`` (particles touching it at the sample) and
        ``<name>_collisions`` (contacts with it begun since the previous
        sample: collisions per phase bin, figs 5.15-5.16).
    large_overlaps : int
        Contact-steps with overlap above 3 % of the smaller radius (thesis warning level).
    max_overlap : float
        Largest overlap seen, in radii.
    steps, seconds, particle_steps_per_second, rebuilds : run cost
    snapshots : list of str
        Files written (npz, readable with numpy alone; keys in :meth:`Simulation.snapshot`).
    flags : list of str
        What the guards found suspicious (empty for a sound run; each also
        raised as a ``RuntimeWarning``): a time step above the stability
        limit (``dt_policy="warn"``), a kinetic energy above what the drive
        can supply (1.5 x :meth:`Simulation.energy_bound`), overlaps above
        ``FLAG_OVERLAP`` radii.
    """

    probes: pd.DataFrame
    large_overlaps: int
    max_overlap: float
    steps: int
    seconds: float
    particle_steps_per_second: float
    rebuilds: int
    snapshots: list = field(default_factory=list)
    flags: list = field(default_factory=list)

    @property
    def trustworthy(self) -> bool:
        """False when a guard flagged the run (see ``flags``): its numbers may be wrong."""
        return not self.flags


class Simulation:
    """A bed of :class:`dem.Scene` on the CPU.

    Parameters
    ----------
    scene : Scene
        Validated on construction (``ValueError`` naming the bad parameter);
        kept as given (a Scene is immutable), so the drive and contact laws
        are fixed for the life of the simulation.
    samples_per_cycle : int
        Probe samples per drive cycle (fixes the step chunking).
    threads : int, optional
        Force-sweep chunks, one thread each. Results depend on it bitwise (other thread
        counts give statistically equal, not identical, runs: module notes), and
        on nothing else about threads. Default (``None``): one chunk
        for beds below :data:`THREADS_PAY_FROM` (3300) particles, where
        threads do not pay, else numba's thread count (every core numba was
        given); the choice depends on the bed size only, never on the
        machine's load. Whatever the chunk count, each step runs its chunks
        on at most as many OS threads as there are cores not kept busy by
        other processes (:func:`os_threads`, checked about once a second):
        on a loaded machine a multi-chunk run falls back to one OS thread
        instead of waiting for a descheduled worker at every step. That
        changes its speed, never its result (set
        ``dem.simulation.ADAPT_TO_LOAD = False`` to always use ``threads``
        OS threads).
    sort_every : int, optional
        Re-sort the engine's rows in space after every ``sort_every`` steps
        (at the end of the sample, or :meth:`step` call, in which they are
        reached; 0, the default: never). LAMMPS sorts every 1000 steps. It
        changes the trajectory (at the last bit in a step, which chaos grows;
        see the module notes), not the user's particle order.

    Notes
    -----
    Particles are placed on a square grid (spacing 1.1 d_max) with random
    velocities from ``scene.seed`` (thesis §2.2.1). :meth:`settle` lets them
    fall and come to rest without vibration; :meth:`run` settles first if
    that has not been done. :meth:`from_state` starts from given arrays instead.

    The state lives in the bundles ``particles``, ``neighbours``, ``forces``
    and ``stats`` (:mod:`dem._engine.state`); read it through the read-only
    properties ``positions``, ``velocities``, ``spins``, ``radii``, ``masses``,
    ``inertias``, ``wall_forces``, ``contact_count``, ``step_count``, all in
    the user's particle order; ``engine_order`` maps the engine's rows to it.
    """

    def __init__(self, scene: Scene, samples_per_cycle: int = 20, threads: int | None = None,
                 *, sort_every: int = 0):
        if not isinstance(scene, Scene):
            raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")
        scene.validate()
        warmup.notice()      # a cold numba cache: say what compiles, for how long (dem.warmup)
        self.scene = scene
        self.samples_per_cycle = check_int("samples_per_cycle", samples_per_cycle, 1)
        self.threads = (default_threads(scene.n_particles) if threads is None
                        else check_int("threads", threads, 1))
        self.sort_every = check_int("sort_every", sort_every, 0)
        self._order: np.ndarray | None = None   # engine row -> particle (None: identity)
        self._rank: np.ndarray | None = None    # particle -> engine row
        self._sort_clock = 0                    # steps since the last sort
        period = 1.0 / scene.frequency
        dt0 = scene.time_step()
        self.steps_per_sample = max(1, math.ceil(period / (dt0 * self.samples_per_cycle)))
        self.dt = period / (self.steps_per_sample * self.samples_per_cycle)
        if scene.is_hopper:         # wedge hopper (ch. 8): exit plane y = 0, dem.hopper
            height = scene.hopper_height
            self.walls: Walls = hopper_walls(scene.width, scene.hopper_angle_deg, height,
                                             closed=bool(scene.exit_closed))
        else:
            height = scene.wall_height if scene.wall_height is not None else 1000 * scene.d_mean
            self.walls = box_walls(scene.width, periodic=scene.periodic, height=height,
                                   lid=scene.lid)
        self.wall_arrays = WallArrays(self.walls.a, self.walls.b, self.walls.kind)
        self.model = self._model(scene, height)
        self._place_particles()
        self.settled = scene.settle_time == 0.0
        self._in_sample = False
        self.cycle_index = 0     # samples taken in the current run plan
        self._rows: list = []

    # ------------------------------------------------------------ set-up
    def _model(self, s: Scene, height: float) -> Model:
        c = s.contacts()
        tilt = math.radians(s.tilt_deg)
        w = 2 * math.pi * s.frequency
        # domain: the walls' top plus the apex of a particle leaving the base
        # at twice its peak speed (an elastic bounce), plus 100 diameters
        v_launch = 2.0 * max(s.amplitude, s.amplitude_h) * w
        apex = v_launch ** 2 / (2.0 * s.gravity) if s.gravity > 0 else 0.0
        top = s.lid if s.lid is not None else height
        box_w, y_low = s.width, -5.0 * s.d_max
        if s.is_hopper:
            # the x bounds cover the wedge's full width; below the exit: room for the
            # recycling depth W_e and for dem.hopper's parking rows (no-recycling mode)
            box_w = float(self.walls.b[1, 0])
            y_low = -(3.0 * s.width + 3.0 * s.amplitude + self.hopper_parking_depth()
                      + 10.0 * s.d_max)
        return Model(
            pair=ContactLaw(c["kn_pp"], c["nu_pp"], c["ks_pp"], s.mu_pp),
            wall=ContactLaw(c["kn_pw"], c["nu_pw"], c["ks_pw"], s.mu_pw),
            gravity=(s.gravity * math.sin(tilt), -s.gravity * math.cos(tilt)),
            drive=(s.amplitude, s.amplitude_h, w), periodic=s.periodic, box_w=box_w,
            skin=s.skin * s.d_mean, dt=self.dt, warn_overlap=WARN_OVERLAP,
            blowup_overlap=BLOWUP_OVERLAP, y_low=y_low,
            y_high=top + 100 * s.d_max + (apex if s.lid is None else 0.0))

    def hopper_parking_depth(self) -> float:
        """Depth [m] of the rows below a hopper's exit where :mod:`dem.hopper`
        parks discharged particles when they are not recycled (rows 1.5 d_max
        apart across the hopper's width; 0 for a box)."""
        s = self.scene
        if not s.is_hopper:
            return 0.0
        per_row = max(1, int(float(self.walls.b[1, 0]) / (1.5 * s.d_max)))
        return 1.5 * s.d_max * math.ceil(s.n_particles / per_row)

    def _place_hopper(self, rng, diam) -> None:
        """Grid in the wedge (spacing 1.1 d_max), poured by :meth:`settle`."""
        s = self.scene
        spacing = 1.1 * s.d_max
        pos = wedge_grid(s.n_particles, s.width, s.hopper_angle_deg, spacing,
                         0.55 * s.d_max + 0.05 * s.d_max, s.hopper_height)
        pos[:, 0] += 0.5 * float(self.walls.b[1, 0])
        top = float(pos[:, 1].max())
        if top + 100 * s.d_max > self.model.y_high:
            self.model = self.model._replace(y_high=top + 100 * s.d_max)
        vel = rng.uniform(-s.init_speed, s.init_speed, (s.n_particles, 2))
        self._new_state(pos, vel, np.zeros(s.n_particles), diam, offset=(0.0, 0.0))
        self.t = 0.0

    def _place_particles(self) -> None:
        s = self.scene
        rng = np.random.default_rng(s.seed)
        n = s.n_particles
        diam = rng.uniform(s.d_min, s.d_max, n) if s.d_max > s.d_min else np.full(n, s.d_min)
        if s.is_hopper:
            self._place_hopper(rng, diam)
            return
        spacing = 1.1 * s.d_max
        n_cols = int((s.width - (0.0 if s.periodic else 0.1 * s.d_max)) / spacing)
        if n_cols < 1:
            raise ValueError(f"width must hold at least one particle of d_max = {s.d_max:g} m, "
                             f"got {s.width:g} m")
        n_rows = math.ceil(n / n_cols)
        top = (n_rows + 0.5) * spacing
        if s.lid is not None and top > s.lid:
            raise ValueError(f"n_particles = {n} do not fit below the lid at {s.lid:g} m "
                             f"({n_rows} rows of {n_cols} need {top:.4g} m)")
        if s.wall_height is not None and top > s.wall_height:
            raise ValueError(f"n_particles = {n} do not fit inside side walls of height "
                             f"wall_height = {s.wall_height:g} m (need {top:.4g} m)")
        idx = np.arange(n)
        x0 = 0.5 * (s.width - n_cols * spacing)
        pos = np.empty((n, 2))
        pos[:, 0] = x0 + (idx % n_cols + 0.5) * spacing
        pos[:, 1] = (idx // n_cols + 0.5) * spacing + 0.05 * s.d_max
        vel = rng.uniform(-s.init_speed, s.init_speed, (n, 2))
        self._new_state(pos, vel, np.zeros(n), diam, offset=(0.0, 0.0))
        self.t = 0.0

    def _new_state(self, pos, vel, omega, diam, offset) -> None:
        """The bundles for a fresh state (no contact history, forces not yet valid)."""
        s = self.scene
        n = pos.shape[0]
        mass = np.array([particle_mass(d, s.density) for d in diam])
        inertia = np.array([particle_inertia(d, s.density) for d in diam])
        self.particles = particles(pos, vel, omega, 0.5 * np.asarray(diam, float), mass, inertia)
        self._rebuild_lists(offset)
        self.forces = forces(self.threads, n, len(self.walls))
        self.friction = Friction(np.zeros((self.threads, n))) if s.frictional else None
        self.stats = stats()
        self.forces_valid = False

    def _rebuild_lists(self, offset) -> None:
        m = self.model
        with kernel_threads(self.threads):
            self.neighbours = neighbors.build(self.particles.pos, self.particles.radius,
                                              self.wall_arrays, m.skin, m.periodic, m.box_w,
                                              offset, self.threads)

    @classmethod
    def from_state(cls, scene: Scene, positions, velocities=None, spins=None, diameters=None,
                   *, samples_per_cycle: int = 20, threads: int | None = None,
                   sort_every: int = 0) -> "Simulation":
        """A simulation started from a given configuration instead of the
        seeded grid (e.g. the initial bed of another code).

        Parameters
        ----------
        scene : Scene
            Everything but the particles' state; ``n_particles`` is taken from
            ``positions`` and the bed is not settled (``settle_time`` unused).
        positions : array (N, 2)
            Centres [m] in the container frame at t = 0.
        velocities : array (N, 2), optional
            [m/s] (default: at rest).
        spins : array (N,), optional
            Angular velocities [rad/s] (default: 0).
        diameters : array (N,), optional
            [m], within the scene's ``[d_min, d_max]`` (default: the scene's
            mean diameter); masses and moments of inertia follow from them.
        samples_per_cycle, threads, sort_every : as for :class:`Simulation`.
        """
        if not isinstance(scene, Scene):
            raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")
        pos = _finite_array("positions", positions)
        if pos.ndim != 2 or pos.shape[1] != 2 or pos.shape[0] < 1:
            raise ValueError(f"positions must have shape (N, 2) with N >= 1, got {pos.shape}")
        n = pos.shape[0]
        if diameters is None:
            diam = np.full(n, scene.d_mean)
        else:
            diam = _finite_array("diameters", diameters)
            if diam.shape != (n,) or np.any(diam <= 0):
                raise ValueError(f"diameters must be {n} finite positive values [m]")
            lo, hi = scene.d_min * (1 - 1e-9), scene.d_max * (1 + 1e-9)
            if diam.min() < lo or diam.max() > hi:
                raise ValueError(
                    f"diameters must lie in the scene's [d_min, d_max] = [{scene.d_min:g}, "
                    f"{scene.d_max:g}] m (the contact constants and time step follow from "
                    f"them); got [{diam.min():g}, {diam.max():g}] m")
        vel = np.zeros((n, 2)) if velocities is None else _finite_array("velocities", velocities)
        om = np.zeros(n) if spins is None else _finite_array("spins", spins)
        if vel.shape != (n, 2):
            raise ValueError(f"velocities must have shape {(n, 2)}, got {vel.shape}")
        if om.shape != (n,):
            raise ValueError(f"spins must have shape {(n,)}, got {om.shape}")
        sc = scene.replace(n_particles=n, settle_time=0.0)
        sim = cls(sc, samples_per_cycle, threads, sort_every=sort_every)
        sim.set_state(positions=pos, velocities=vel, spins=om, diameters=diam)
        return sim

    def set_state(self, positions=None, velocities=None, spins=None, diameters=None, *,
                  pos=None, vel=None, omega=None) -> None:
        """Replace positions [m], velocities [m/s], spins [rad/s] or diameters
        [m] (masses and inertias follow); rebuilds the neighbour list and
        clears contact history. ``pos``, ``vel``, ``omega`` are the engine's
        short names for the first three. Arrays are in the user's particle
        order; the engine's rows are put back in that order (a sorted
        simulation sorts again after ``sort_every`` more steps)."""
        n = self.scene.n_particles
        p: Particles = self.particles._make(self._user(a) for a in self.particles)
        new = {"positions": p.pos, "velocities": p.vel, "spins": p.omega,
               "diameters": 2.0 * p.radius}
        given = (("positions", positions, "pos", pos, (n, 2)),
                 ("velocities", velocities, "vel", vel, (n, 2)),
                 ("spins", spins, "omega", omega, (n,)),
                 ("diameters", diameters, "", None, (n,)))
        for name, val, short, short_val, shape in given:
            if val is not None and short_val is not None:
                raise TypeError(f"give {name} or {short}, not both")
            label = name if short_val is None else short
            val = val if short_val is None else short_val
            if val is None:
                continue
            arr = _finite_array(label, val)
            if arr.shape != shape:
                raise ValueError(f"{label} must be a finite array of shape {shape}, got {arr.shape}")
            if name == "diameters" and np.any(arr <= 0):
                raise ValueError("diameters must be positive")
            new[name] = arr
        if positions is not None or pos is not None or diameters is not None:
            check_positions(self.walls, new["positions"], 0.5 * new["diameters"],
                            offset=self.base_offset, model=self.model)
        pos, vel, omega = new["positions"], new["velocities"], new["spins"]
        new["pos"], new["vel"], new["omega"] = pos, vel, omega
        rebuilds = self.stats
        self._order = self._rank = None
        self._sort_clock = 0
        if diameters is None:           # keep masses bitwise (no recomputation)
            self.particles = particles(new["pos"], new["vel"], new["omega"], p.radius, p.mass,
                                       p.inertia)
            self._rebuild_lists(self.base_offset)
            self.forces = forces(self.threads, n, len(self.walls))
            if self.friction is not None:
                self.friction = Friction(np.zeros((self.threads, n)))
            self.forces_valid = False
        else:
            self._new_state(new["pos"], new["vel"], new["omega"], new["diameters"],
                            self.base_offset)
        self.stats = rebuilds

    def relocate(self, indices, positions, velocities=None, spins=None) -> None:
        """Move the particles ``indices`` to ``positions`` (k, 2) [m, lab
        frame] with ``velocities`` (k, 2) [m/s] and ``spins`` (k,) [rad/s]
        (default: at rest), e.g. to recycle a hopper's discharged particles
        (:mod:`dem.hopper`).

        Their contact history (tangential springs with partners and walls,
        wall-touch flags) and their stored forces are cleared and the
        neighbour list is rebuilt before the next step; every other particle
        keeps its state and history exactly. A disc placed outside the
        container, in a wall or deeply overlapping another disc (more than half
        the smaller radius) is refused with a ``ValueError`` naming
        ``positions`` (:func:`dem.geometry.check_positions`).
        """
        n = self.scene.n_particles
        try:
            idx = np.asarray(indices)
        except (TypeError, ValueError):
            raise ValueError(f"indices must be a sequence of particle indices, got "
                             f"{indices!r:.60}") from None
        if idx.ndim != 1 or (idx.size and idx.dtype.kind not in "iu"):
            raise ValueError(f"indices must be a 1-D sequence of integers, got {indices!r:.60}")
        idx = idx.astype(np.int64)
        if idx.size == 0:
            return
        if idx.min() < 0 or idx.max() >= n or np.unique(idx).size != idx.size:
            raise ValueError(f"indices must be distinct particle indices in [0, {n}), "
                             f"got {indices!r:.60}")
        k = idx.size
        user_idx = idx
        if self._rank is not None:
            idx = self._rank[idx]           # the particles' engine rows
        pos = _finite_array("positions", positions)
        vel = np.zeros((k, 2)) if velocities is None else _finite_array("velocities", velocities)
        om = np.zeros(k) if spins is None else _finite_array("spins", spins)
        for name, arr, shape in (("positions", pos, (k, 2)), ("velocities", vel, (k, 2)),
                                 ("spins", om, (k,))):
            if arr.shape != shape:
                raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
        check_positions(self.walls, pos, self.radii[user_idx], offset=self.base_offset,
                        model=self.model, others=self.positions, other_radii=self.radii,
                        moved=user_idx)
        p = self.particles
        p.pos[idx] = pos
        p.vel[idx] = vel
        p.v_eval[idx] = vel
        p.omega[idx] = om
        p.w_eval[idx] = om
        nb = self.neighbours
        moved = np.zeros(n, bool)
        moved[idx] = True
        rows = np.repeat(np.arange(n), np.diff(nb.start))
        nb.hist[moved[rows] | moved[nb.partner]] = 0.0
        nb.wall_hist[idx] = 0.0
        nb.wall_touch[idx] = 0
        # a displacement beyond the skin since the last build forces a rebuild
        nb.pos_built[idx] = pos + np.array([4.0 * self.model.skin + 1.0, 0.0])
        self.forces.force[:, idx] = 0.0
        if self.friction is not None:
            self.friction.torque[:, idx] = 0.0

    # ------------------------------------------------------------ advancing
    def step(self, n_steps: int, *, vibrate: bool = True) -> None:
        """Advance ``n_steps`` time steps without sampling (low-level use)."""
        n_steps = check_int("n_steps", n_steps, 1)
        status = self._advance(n_steps, vibrate)
        if status != Status.OK:
            raise SimulationError(f"stopped at t = {self.t:.6g} s: {status.message}"
                                  f"{self._bound_note(status)}", None)

    def _advance(self, n_steps: int, vibrate: bool = True) -> Status:
        s = self.scene
        model = self.model if vibrate else self.model._replace(
            drive=(0.0, 0.0, self.model.drive[2]))
        n_os = os_threads(self.threads)
        with kernel_threads(n_os):
            status, done, t, self.neighbours = run_steps(
                n_steps, self.t, VERLET if s.integrator == "verlet" else LEAPFROG,
                self.forces_valid, self.particles, self.neighbours, self.forces,
                self.wall_arrays, model, self._kernel_friction, self.stats, n_os == 1)
        self.t = t
        self.forces_valid = True
        if status == Status.OK and self.sort_every:
            self._sort_clock += int(done)
            if self._sort_clock >= self.sort_every:
                self.sort()
        return Status(status)

    @property
    def _kernel_friction(self) -> Friction:
        """The kernels' ``friction`` argument: the torque buffers, or for a
        frictionless scene a buffer without columns (the springs, spins and
        torques are skipped at run time; :func:`dem._engine.state.frictionless`)."""
        return self.friction if self.friction is not None else _FRICTIONLESS

    def sort(self) -> None:
        """Renumber the engine's rows in spatial order now
        (:func:`dem._engine.neighbors.spatial_order`; :meth:`run` does it every
        ``sort_every`` steps). The state is only moved: every particle keeps
        its position, velocity, spin, contact springs and forces bit for bit,
        and the public arrays keep the user's order."""
        m = self.model
        line = neighbors.SORT_LINE * 2.0 * float(self.particles.radius.mean())
        order = neighbors.spatial_order(self.particles.pos, line, m.periodic, m.box_w,
                                        self.threads)
        self.particles = self.particles._make(np.ascontiguousarray(a[order])
                                              for a in self.particles)
        self.neighbours = neighbors.permute(self.neighbours, order, m.periodic, m.box_w)
        self.forces = self.forces._replace(
            force=np.ascontiguousarray(self.forces.force[:, order]))
        if self.friction is not None:
            self.friction = Friction(np.ascontiguousarray(self.friction.torque[:, order]))
        self._set_order(order if self._order is None else self._order[order])
        self._sort_clock = 0

    def _set_order(self, order: np.ndarray) -> None:
        """Engine row k holds particle ``order[k]`` (identity: stored as None)."""
        if np.array_equal(order, np.arange(order.shape[0])):
            self._order = self._rank = None
            return
        self._order = np.asarray(order, dtype=np.int64)
        self._rank = neighbors.inverse_permutation(self._order)

    def _user(self, a: np.ndarray) -> np.ndarray:
        """An engine array in the user's particle order (the array itself
        when the engine's rows are in that order)."""
        return a if self._rank is None else a[self._rank]

    @property
    def engine_order(self) -> np.ndarray:
        """The particle held in each engine row (identity unless sorted):
        the engine's own arrays (``pos``, ``vel`` ..., the bundles) are in
        this order, ``positions`` etc. are not."""
        n = self.scene.n_particles
        return np.arange(n) if self._order is None else self._view(self._order)

    def _bound_note(self, status: Status) -> str:
        if status != Status.ESCAPED:
            return ""
        m = self.model
        pos, vel = self.particles.pos, self.particles.vel
        a_v, _, w_d = m.drive
        y_low = m.y_low + a_v * math.sin(w_d * self.t)
        out = (pos[:, 1] < y_low) | (pos[:, 1] > m.y_high)
        if not m.periodic:
            out |= (pos[:, 0] < -0.5 * m.box_w) | (pos[:, 0] > 1.5 * m.box_w)
        who = ""
        if out.any():
            i = int(np.argmax(out))
            pid = i if self._order is None else int(self._order[i])
            who = (f"; particle {pid} at ({pos[i, 0]:.4g}, {pos[i, 1]:.4g}) m moving "
                   f"({vel[i, 0]:.3g}, {vel[i, 1]:.3g}) m/s")
        return (f" (domain: {m.y_low:.4g} m below the base to {m.y_high:.4g} m"
                + ("" if m.periodic else f", x in [{-0.5 * m.box_w:.4g}, {1.5 * m.box_w:.4g}] m")
                + who + ")")

    @property
    def drive(self) -> tuple:
        """``(a_v, a_h, omega)``: ``y_b = a_v sin(omega t)``, ``x_b = a_h sin(omega t)``."""
        return self.model.drive

    def settle(self) -> None:
        """Let the grid fall and come to rest for ``scene.settle_time`` without
        vibration; the clock is then reset to t = 0 (phase 0) and the bed is
        given the base's velocity at t = 0 (``a w``), so that the drive starts
        without a velocity jump between base and bed."""
        n = max(1, int(round(self.scene.settle_time / self.dt)))
        status = self._advance(n, vibrate=False)
        if status != Status.OK:
            raise SimulationError(f"settling blew up: {status.message}{self._bound_note(status)}",
                                  None)
        self.t = 0.0
        a, a_h, w = self.drive
        self.particles.vel[:, 0] += a_h * w
        self.particles.vel[:, 1] += a * w
        self.settled = True
        self.stats = stats()
        self.forces.wall_collisions[:] = 0

    # ------------------------------------------------------------ public state (read-only views)
    @staticmethod
    def _view(a: np.ndarray) -> np.ndarray:
        v = a.view()
        v.flags.writeable = False
        return v

    def _public(self, a: np.ndarray) -> np.ndarray:
        """A read-only engine array in the user's particle order (a view
        unless the rows are sorted, then a copy)."""
        return self._view(self._user(a))

    @property
    def positions(self) -> np.ndarray:
        """Particle centres (N, 2) [m] in the lab frame (read-only view)."""
        return self._public(self.particles.pos)

    @property
    def velocities(self) -> np.ndarray:
        """Particle velocities (N, 2) [m/s] (leap-frog: at the last half step; read-only)."""
        return self._public(self.particles.vel)

    @property
    def spins(self) -> np.ndarray:
        """Angular velocities (N,) [rad/s] (read-only)."""
        return self._public(self.particles.omega)

    @property
    def radii(self) -> np.ndarray:
        """Particle radii (N,) [m] (read-only)."""
        return self._public(self.particles.radius)

    @property
    def masses(self) -> np.ndarray:
        """Particle masses (N,) [kg] (spheres of the scene's density; read-only)."""
        return self._public(self.particles.mass)

    @property
    def inertias(self) -> np.ndarray:
        """Moments of inertia (N,) [kg m^2] (spheres; read-only)."""
        return self._public(self.particles.inertia)

    @property
    def wall_forces(self) -> np.ndarray:
        """Force (W, 2) [N] the particles exerted on each wall in the last step
        (order of ``walls.names``; read-only)."""
        return self._view(self.forces.total_wall_force)

    @property
    def time(self) -> float:
        """Simulated time since the drive started [s] (t = 0 after settling)."""
        return float(self.t)

    @property
    def phase(self) -> float:
        """Drive phase ``w t`` wrapped to [0, 2 pi) [rad]."""
        return (self.model.drive[2] * self.t) % (2 * math.pi)

    @property
    def base_offset(self) -> np.ndarray:
        """Displacement (x, y) of the container from its rest position [m]."""
        a, a_h, w = self.drive
        return np.array([a_h * math.sin(w * self.t), a * math.sin(w * self.t)])

    @property
    def contact_count(self) -> int:
        """Contacts (pairs and walls) in the last step."""
        return int(self.stats.contacts[0])

    @property
    def step_count(self) -> int:
        """Time steps taken since the drive started (settling excluded)."""
        return int(self.stats.steps[0])

    def energy_bound(self) -> float:
        """Largest kinetic energy [J] the drive can plausibly give the bed.

        Every particle leaving the base at twice the base's peak speed
        (an elastic bounce off the moving base, ``2 a w``) and falling from
        the top of the bed as it is now, plus the initial random speeds:
        ``M (2 (a w)^2 + g (y_top - y_base) + init_speed^2)``. :meth:`run`
        adds the kinetic energy the run started with; a run above that
        gains energy from the integrator, not from the drive.
        """
        s = self.scene
        a, a_h, w = self.drive
        p = self.particles
        M = float(p.mass.sum())
        v_b = max(abs(a), abs(a_h)) * w
        height = float(p.pos[:, 1].max() - self.base_offset[1]) + 2.0 * s.d_max
        return M * (2.0 * v_b * v_b + s.gravity * max(height, 0.0) + s.init_speed ** 2)

    # Short names of the engine's arrays (writable: low-level use, e.g. tests
    # that corrupt a state on purpose; prefer set_state). They are in the
    # engine's row order (engine_order), not the user's, once sorted.
    pos = property(lambda self: self.particles.pos)
    vel = property(lambda self: self.particles.vel)
    omega = property(lambda self: self.particles.omega)
    radius = property(lambda self: self.particles.radius)
    mass = property(lambda self: self.particles.mass)
    inertia = property(lambda self: self.particles.inertia)
    wall_force = property(lambda self: self.forces.total_wall_force)

    # ------------------------------------------------------------ probes
    def measure(self) -> dict:
        """Probe values at the current instant (see :class:`RunResult`)."""
        s = self.scene
        w = 2 * math.pi * s.frequency
        y_b = s.amplitude * math.sin(w * self.t)
        row = {"time": self.t, "cycle": self.t * s.frequency,
               "phase": (w * self.t) % (2 * math.pi), "floor_y": y_b}
        normals = self.walls.unit_normals()
        tangents = np.stack([normals[:, 1], -normals[:, 0]], axis=1)
        wf = self.forces.total_wall_force
        for k, name in enumerate(self.walls.names):
            row[f"{name}_normal"] = float(-wf[k] @ normals[k])
            row[f"{name}_tangential"] = float(wf[k] @ tangents[k])
        for k, name in enumerate(self.walls.names):
            row[f"{name}_contacts"] = int(self.forces.wall_contacts[k])
            row[f"{name}_collisions"] = int(self.forces.wall_collisions[k])
        p = self.particles
        m = p.mass
        M = m.sum()
        row["com_height"] = float(p.pos[:, 1].mean() - y_b)               # (4.14)
        vcm = (m[:, None] * p.vel).sum(axis=0) / M
        fluct = p.vel - vcm
        row["temperature"] = float(0.5 * (m * (fluct ** 2).sum(axis=1)).sum() / M)  # (4.15)
        row["kinetic_energy"] = float(0.5 * (m * (p.vel ** 2).sum(axis=1)).sum()
                                      + 0.5 * (p.inertia * p.omega ** 2).sum())
        row["contacts"] = self.contact_count
        return row

    def snapshot(self, path) -> str:
        """Write the particles' state to ``path`` now (npz; keys in
        :func:`dem.io.snapshot.write_snapshot`). Returns the file written."""
        return write_snapshot(self, path)

    # ------------------------------------------------------------ checkpoints
    def save_checkpoint(self, path, observers=()) -> None:
        """Write everything needed to continue bit for bit to ``path`` now,
        with the state of the stateful ``observers``
        (:func:`dem.io.checkpoint.save_checkpoint`; during a run, attach a
        :class:`dem.Checkpoint` writer instead)."""
        save_checkpoint(self, path, observers)

    @classmethod
    def resume(cls, path, scene: Scene, samples_per_cycle: int = 20,
               threads: int | None = None, *, observers=(),
               sort_every: int | None = None) -> "Simulation":
        """Rebuild a simulation from a checkpoint, bit for bit
        (:func:`dem.io.checkpoint.load_checkpoint`: ``scene`` and
        ``samples_per_cycle`` must be those that wrote it; ``threads`` and
        ``sort_every`` default to the checkpoint's; ``observers``: fresh
        instances of the run's stateful observers, in order, which get their
        predecessors' state back)."""
        return load_checkpoint(cls, path, scene, samples_per_cycle, threads,
                               observers=observers, sort_every=sort_every)

    @property
    def between_samples(self) -> bool:
        """True when the state is that of a whole sample (not interrupted
        inside a step or between a step and its bookkeeping): what a
        checkpoint may hold."""
        if self._in_sample or not self.settled:
            return False
        expect = self.cycle_index * self.steps_per_sample * self.dt
        return abs(self.t - expect) <= 1e-9 * max(1.0, abs(expect)) + 0.5 * self.dt

    # ------------------------------------------------------------ running
    def run(self, cycles: float, *, observers=(), progress: bool | None = None,
            stop_after_samples: int | None = None) -> RunResult:
        """Run until ``cycles`` drive cycles have been sampled **in total**
        (a resumed run continues towards it; :meth:`run_for` adds cycles).

        Parameters
        ----------
        cycles : float
            Total cycles of the run plan.
        observers : sequence of callables
            Each is called as ``observer(sim)`` after every sample (after the
            probe row is taken), in order: measurements (the accumulators of
            :mod:`dem.fields`, :mod:`dem.waves`, :class:`dem.hopper.Discharge`)
            and writers (:class:`dem.Snapshots`, :class:`dem.Checkpoint`). An
            observer may read the state (``positions``, ``velocities``,
            ``phase`` ...) but must not change it (except through
            :meth:`relocate`, as :class:`dem.hopper.Discharge` does). Optional
            hooks: ``prepare(sim)`` before any work (check output paths),
            ``begin_run(sim, observers)`` once after settling, and
            ``end_run(sim, error)`` once at the end (``error`` None, the
            :class:`SimulationError`, or the ``KeyboardInterrupt``). An
            observer with ``state_dict()``/``load_state_dict()`` is saved in
            checkpoints and restored by :meth:`resume`.
        progress : bool, optional
            tqdm bar in whole cycles (None: only on a terminal).
        stop_after_samples : int, optional
            Stop after this many samples (for tests of interruption).

        Notes
        -----
        A Ctrl-C (in the main thread) stops the run at the end of the current
        sample, where the state is whole and a :class:`dem.Checkpoint` writes
        it; a second Ctrl-C stops at once.

        Examples
        --------
        >>> sim.run(60, observers=[field, dem.Snapshots("snaps", phases=[0.0]),
        ...                        dem.Checkpoint("bed.ckpt.npz", every=5)])  # doctest: +SKIP
        """
        check_real("cycles", cycles, low=0.0, low_open=True)
        if stop_after_samples is not None:
            check_int("stop_after_samples", stop_after_samples, 1)
        if progress is not None and not isinstance(progress, bool):
            raise TypeError(f"progress must be True, False or None, got {progress!r}")
        if isinstance(observers, (str, bytes)) or not hasattr(observers, "__iter__"):
            raise TypeError(f"observers must be a sequence of callables, got {observers!r}")
        observers = tuple(observers)
        for ob in observers:
            if not callable(ob):
                raise TypeError(f"observers must be callables taking the simulation, got {ob!r}")
        if progress is not None and not isinstance(progress, (bool, np.bool_)):
            raise TypeError(f"progress must be True, False or None, got {progress!r}")
        S = self.samples_per_cycle
        for ob in observers:                    # writers check their paths before any work
            prepare = getattr(ob, "prepare", None)
            if callable(prepare):
                prepare(self)
        if not self.settled:
            self.settle()
        for ob in observers:
            begin = getattr(ob, "begin_run", None)
            if callable(begin):
                begin(self, observers)
        total = int(round(cycles * S))
        from tqdm.auto import tqdm
        bar = tqdm(total=math.ceil(total / S), initial=self.cycle_index // S, unit="cycle",
                   disable=(None if progress is None else not progress), leave=False)
        steps0 = self.step_count
        t_wall = time.perf_counter()
        taken = 0
        ke_ratio = 0.0
        ke_start = self.measure()["kinetic_energy"]     # energy the run starts with
        error: BaseException | None = None
        interrupts: list = []
        restore = _defer_interrupts(interrupts)   # Ctrl-C waits for the end of the sample
        try:
            while self.cycle_index < total:
                self._in_sample = True      # a Ctrl-C from here on leaves a partial sample
                status = self._advance(self.steps_per_sample)
                if status != Status.OK:
                    last = [ob.last_good for ob in observers if getattr(ob, "last_good", None)]
                    raise SimulationError(
                        f"run stopped at t = {self.t:.6g} s (cycle {self.t * self.scene.frequency:.3f}):"
                        f" {status.message}{self._bound_note(status)}", last[-1] if last else None)
                self.cycle_index += 1
                taken += 1
                row = self.measure()
                self.forces.wall_collisions[:] = 0      # counted per sample interval
                self._rows.append(row)
                bound = self.energy_bound() + ke_start
                if bound > 0.0:
                    ke_ratio = max(ke_ratio, row["kinetic_energy"] / bound)
                for ob in observers:
                    ob(self)
                self._in_sample = False
                if interrupts:                      # Ctrl-C came during this sample
                    raise KeyboardInterrupt
                if self.cycle_index % S == 0:
                    bar.update(1)
                if stop_after_samples is not None and taken >= stop_after_samples:
                    break
        except BaseException as exc:
            error = exc
            raise
        finally:
            restore()
            bar.close()
            for ob in observers:
                end = getattr(ob, "end_run", None)
                if callable(end):
                    end(self, error)
        seconds = time.perf_counter() - t_wall
        steps = self.step_count - steps0
        flags = self._guard_flags(ke_ratio)
        snaps = [f for ob in observers if isinstance(ob, Snapshots) for f in ob.written]
        return RunResult(
            probes=pd.DataFrame(self._rows), large_overlaps=int(self.stats.large_overlaps[0]),
            max_overlap=float(self.stats.max_overlap[0]), steps=steps, seconds=seconds,
            particle_steps_per_second=steps * self.scene.n_particles / seconds if seconds > 0 else 0.0,
            rebuilds=int(self.stats.rebuilds[0]), snapshots=snaps, flags=flags)

    def _guard_flags(self, ke_ratio: float) -> list:
        import warnings
        flags = []
        limit = self.scene.stability_dt()
        if self.dt > limit:
            flags.append(f"dt = {self.dt:.4g} s is above the stability limit {limit:.4g} s "
                         "(dt_policy='warn')")
        if ke_ratio > ENERGY_MARGIN:
            flags.append(f"kinetic energy reached {ke_ratio:.3g} times what the drive can supply "
                         "(Simulation.energy_bound): the integrator is adding energy")
        if self.stats.max_overlap[0] > FLAG_OVERLAP:
            flags.append(f"overlaps reached {self.stats.max_overlap[0]:.3g} radii "
                         f"(flag level {FLAG_OVERLAP}): contacts too soft or dt too large")
        for f in flags:
            warnings.warn(f"{self.scene.name}: {f}", RuntimeWarning, stacklevel=3)
        return flags

    def run_for(self, cycles: float, **options) -> RunResult:
        """Run ``cycles`` more drive cycles (options as for :meth:`run`)."""
        check_real("cycles", cycles, low=0.0, low_open=True)
        return self.run(self.cycle_index / self.samples_per_cycle + cycles, **options)


def _defer_interrupts(interrupts: list):
    """Hold a Ctrl-C (SIGINT) until the current sample is complete, so that the
    run stops between samples, where a checkpoint may be written; a second Ctrl-C
    stops at once. Only in the main thread (elsewhere signals are not ours).
    Returns the function that restores the previous handler."""
    import signal
    import threading
    if threading.current_thread() is not threading.main_thread():
        return lambda: None
    previous = signal.getsignal(signal.SIGINT)

    def hold(signum, frame):
        if interrupts:                      # the second Ctrl-C: now
            raise KeyboardInterrupt
        interrupts.append(signum)

    try:
        signal.signal(signal.SIGINT, hold)
    except (ValueError, OSError):           # no signals here (an embedded interpreter)
        return lambda: None
    return lambda: signal.signal(signal.SIGINT, previous)


def _finite_array(name: str, value) -> np.ndarray:
    """``value`` as a float array, or ``ValueError`` naming ``name``."""
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be an array of numbers, got {value!r:.60}") from None
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite")
    return arr





