"""The simulation: a :class:`Simulation` holds the state of one scene and
advances it, sampling probes and writing snapshots and checkpoints as it goes
(HOOMD-style: state + plugged-in measurements; the hot loop is
:func:`dem.integrate.run_steps`).

Time is chunked into samples: a cycle ``T = 1/f`` is split into
``samples_per_cycle`` equal chunks of an integer number of steps, so ``dt``
is lowered slightly (reported as ``Simulation.dt``) and probes land on exact
phases. Same scene and seed on the same platform give bitwise identical runs,
with or without an interruption and resume from a checkpoint.
"""
from __future__ import annotations

import math
import os
import pathlib
import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from bounceball._checks import check_int, check_real

from .geometry import Walls, box_walls
from .integrate import LEAPFROG, OK, STATUS, VERLET, run_steps
from .neighbors import build_pairs, build_wall_candidates
from .parameters import particle_inertia, particle_mass
from .scene import Scene

__all__ = ["Simulation", "SimulationError", "RunResult"]

WARN_OVERLAP = 0.03      # thesis MAX_OVERLAP: report contacts above 3 % of the smaller radius
BLOWUP_OVERLAP = 0.5     # an overlap of half a radius means the run has blown up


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
        (translation + rotation) and ``contacts``.
    large_overlaps : int
        Contact-steps with overlap above 3 % of the smaller radius (thesis warning level).
    max_overlap : float
        Largest overlap seen, in radii.
    steps, seconds, particle_steps_per_second, rebuilds : run cost
    snapshots : list of str
        Files written (npz, readable with numpy alone).
    """

    probes: pd.DataFrame
    large_overlaps: int
    max_overlap: float
    steps: int
    seconds: float
    particle_steps_per_second: float
    rebuilds: int
    snapshots: list = field(default_factory=list)


class Simulation:
    """A bed of :class:`dem.Scene` on the CPU.

    Parameters
    ----------
    scene : Scene
        Validated on construction (``ValueError`` naming the bad parameter).
    samples_per_cycle : int
        Probe samples per drive cycle (fixes the step chunking).

    Notes
    -----
    Particles are placed on a square grid (spacing 1.1 d_max) with random
    velocities from ``scene.seed`` (thesis §2.2.1). :meth:`settle` lets them
    fall and come to rest without vibration; :meth:`run` settles first if
    that has not been done.
    """

    def __init__(self, scene: Scene, samples_per_cycle: int = 20):
        scene.validate()
        if scene.is_hopper:
            raise NotImplementedError(
                f"{scene.name}: the wedge-hopper geometry and particle recycling are not "
                "implemented yet (the scene loads; general wall segments exist in dem.geometry)")
        self.scene = scene
        self.samples_per_cycle = check_int("samples_per_cycle", samples_per_cycle, 1)
        period = 1.0 / scene.frequency
        dt0 = scene.time_step()
        self.steps_per_sample = max(1, math.ceil(period / (dt0 * self.samples_per_cycle)))
        self.dt = period / (self.steps_per_sample * self.samples_per_cycle)
        c = scene.contacts()
        self.pp = (c["kn_pp"], c["nu_pp"], c["ks_pp"], scene.mu_pp)
        self.pw = (c["kn_pw"], c["nu_pw"], c["ks_pw"], scene.mu_pw)
        self.frictional = scene.frictional
        tilt = math.radians(scene.tilt_deg)
        self.gravity = (scene.gravity * math.sin(tilt), -scene.gravity * math.cos(tilt))
        self.box_w = scene.width
        height = scene.wall_height if scene.wall_height is not None else 1000 * scene.d_mean
        self.walls: Walls = box_walls(scene.width, periodic=scene.periodic, height=height,
                                      lid=scene.lid)
        self.y_low = -5.0 * scene.d_max
        self.y_high = (scene.lid if scene.lid is not None else height) + 100 * scene.d_max
        self._place_particles()
        self.settled = scene.settle_time == 0.0
        self.cycle_index = 0     # samples taken in the current run plan
        self._rows: list = []
        self._stats = np.zeros(5)

    # ------------------------------------------------------------ state
    def _place_particles(self) -> None:
        s = self.scene
        rng = np.random.default_rng(s.seed)
        n = s.n_particles
        diam = rng.uniform(s.d_min, s.d_max, n) if s.d_max > s.d_min else np.full(n, s.d_min)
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
        self.radius = 0.5 * diam
        self.mass = np.array([particle_mass(d, s.density) for d in diam])
        self.inertia = np.array([particle_inertia(d, s.density) for d in diam])
        self.pos = pos
        self.vel = rng.uniform(-s.init_speed, s.init_speed, (n, 2))
        self.omega = np.zeros(n)
        self.v_eval = self.vel.copy()
        self.w_eval = self.omega.copy()
        self.force = np.zeros((n, 2))
        self.torque = np.zeros(n)
        self.skin = s.skin * s.d_mean
        self.start, self.partner = build_pairs(self.pos, self.radius, self.skin, s.periodic, self.box_w)
        self.hist = np.zeros(self.partner.shape[0])
        self.pos_built = self.pos.copy()
        self.wall_hist = np.zeros((n, len(self.walls)))
        self.wall_force = np.zeros((len(self.walls), 2))
        self.offset_built = np.zeros(2)
        self.wstart, self.wlist = build_wall_candidates(
            self.pos, self.radius, self.walls.a, self.walls.b, self.walls.kind, 0.0, 0.0,
            self.skin, self.wall_hist)
        self.forces_valid = False
        self.t = 0.0

    @classmethod
    def from_state(cls, scene: Scene, positions, velocities=None, spins=None, diameters=None,
                   *, samples_per_cycle: int = 20) -> "Simulation":
        """A simulation started from a given configuration instead of the
        seeded grid (e.g. the initial bed of another code).

        Parameters
        ----------
        scene : Scene
            Everything but the particles' state; ``n_particles`` is taken from
            ``positions`` and the scene is not settled (``settle_time`` unused).
        positions : array (N, 2)
            Centres [m] in the container frame at t = 0.
        velocities : array (N, 2), optional
            [m/s] (default: at rest).
        spins : array (N,), optional
            Angular velocities [rad/s] (default: 0).
        diameters : array (N,), optional
            [m] (default: the scene's mean diameter); masses and moments of
            inertia follow from them (spheres of the scene's density).
        """
        pos = np.asarray(positions, dtype=float)
        if pos.ndim != 2 or pos.shape[1] != 2 or pos.shape[0] < 1:
            raise ValueError(f"positions must have shape (N, 2) with N >= 1, got {pos.shape}")
        n = pos.shape[0]
        if diameters is None:
            diam = np.full(n, scene.d_mean)
        else:
            diam = np.asarray(diameters, dtype=float)
            if diam.shape != (n,) or not np.all(np.isfinite(diam)) or np.any(diam <= 0):
                raise ValueError(f"diameters must be {n} finite positive values [m]")
            lo, hi = scene.d_min * (1 - 1e-9), scene.d_max * (1 + 1e-9)
            if diam.min() < lo or diam.max() > hi:
                raise ValueError(
                    f"diameters must lie in the scene's [d_min, d_max] = [{scene.d_min:g}, "
                    f"{scene.d_max:g}] m (the contact constants and time step follow from "
                    f"them); got [{diam.min():g}, {diam.max():g}] m")
        sc = scene.replace(n_particles=n, settle_time=0.0)
        sim = cls(sc, samples_per_cycle)
        sim.set_state(pos=pos, vel=np.zeros((n, 2)) if velocities is None else velocities,
                      omega=np.zeros(n) if spins is None else spins, diameters=diam)
        return sim

    def set_state(self, pos=None, vel=None, omega=None, diameters=None) -> None:
        """Replace positions [m], velocities [m/s], spins [rad/s] or diameters
        [m] (masses and inertias follow); rebuilds the neighbour list and
        clears contact history."""
        n = self.scene.n_particles
        for name, val, shape in (("pos", pos, (n, 2)), ("vel", vel, (n, 2)), ("omega", omega, (n,)),
                                 ("diameters", diameters, (n,))):
            if val is None:
                continue
            arr = np.array(val, dtype=float)
            if arr.shape != shape or not np.all(np.isfinite(arr)):
                raise ValueError(f"{name} must be a finite array of shape {shape}")
            if name == "diameters":
                if np.any(arr <= 0):
                    raise ValueError("diameters must be positive")
                s = self.scene
                self.radius = 0.5 * arr
                self.mass = np.array([particle_mass(d, s.density) for d in arr])
                self.inertia = np.array([particle_inertia(d, s.density) for d in arr])
                continue
            setattr(self, name, arr)
        self.start, self.partner = build_pairs(self.pos, self.radius, self.skin,
                                               self.scene.periodic, self.box_w)
        self.hist = np.zeros(self.partner.shape[0])
        self.pos_built = self.pos.copy()
        self.wall_hist[:] = 0.0
        a, a_h, w = self.drive
        self.offset_built = np.array([a_h * math.sin(w * self.t), a * math.sin(w * self.t)])
        self.wstart, self.wlist = build_wall_candidates(
            self.pos, self.radius, self.walls.a, self.walls.b, self.walls.kind,
            self.offset_built[0], self.offset_built[1], self.skin, self.wall_hist)
        self.forces_valid = False

    def step(self, n_steps: int, *, vibrate: bool = True) -> None:
        """Advance ``n_steps`` time steps without sampling (low-level use)."""
        n_steps = check_int("n_steps", n_steps, 1)
        drive = self.drive if vibrate else (0.0, 0.0, 2 * math.pi * self.scene.frequency)
        status = self._advance(n_steps, drive)
        if status != OK:
            raise SimulationError(f"stopped at t = {self.t:.6g} s: {STATUS[status]}", None)

    def _advance(self, n_steps: int, drive: tuple) -> int:
        s = self.scene
        (status, done, t, self.start, self.partner, self.hist, self.wstart,
         self.wlist) = run_steps(
            n_steps, self.t, self.dt, VERLET if s.integrator == "verlet" else LEAPFROG,
            self.pos, self.vel, self.v_eval, self.omega, self.w_eval, self.radius, self.mass,
            self.inertia, self.force, self.torque, self.start, self.partner, self.hist,
            self.pos_built, self.wstart,
            self.wlist, self.offset_built,
            self.walls.a, self.walls.b, self.walls.kind, self.wall_hist, self.wall_force,
            drive, self.gravity, self.pp, self.pw, s.periodic, self.box_w, self.skin,
            self.frictional, self.forces_valid, WARN_OVERLAP, BLOWUP_OVERLAP, self.y_low,
            self.y_high, self._stats)
        self.t = t
        self.forces_valid = True
        return status

    # ------------------------------------------------------------ public state (read-only views)
    @staticmethod
    def _view(a: np.ndarray) -> np.ndarray:
        v = a.view()
        v.flags.writeable = False
        return v

    @property
    def positions(self) -> np.ndarray:
        """Particle centres (N, 2) [m] in the lab frame (read-only view)."""
        return self._view(self.pos)

    @property
    def velocities(self) -> np.ndarray:
        """Particle velocities (N, 2) [m/s] (leap-frog: at the last half step; read-only)."""
        return self._view(self.vel)

    @property
    def spins(self) -> np.ndarray:
        """Angular velocities (N,) [rad/s] (read-only)."""
        return self._view(self.omega)

    @property
    def radii(self) -> np.ndarray:
        """Particle radii (N,) [m] (read-only)."""
        return self._view(self.radius)

    @property
    def masses(self) -> np.ndarray:
        """Particle masses (N,) [kg] (spheres of the scene's density; read-only)."""
        return self._view(self.mass)

    @property
    def time(self) -> float:
        """Simulated time since the drive started [s] (t = 0 after settling)."""
        return float(self.t)

    @property
    def phase(self) -> float:
        """Drive phase ``w t`` wrapped to [0, 2 pi) [rad]."""
        return (2 * math.pi * self.scene.frequency * self.t) % (2 * math.pi)

    @property
    def base_offset(self) -> np.ndarray:
        """Displacement (x, y) of the container from its rest position [m]."""
        a, a_h, w = self.drive
        return np.array([a_h * math.sin(w * self.t), a * math.sin(w * self.t)])

    @property
    def contact_count(self) -> int:
        """Contacts (pairs and walls) in the last step."""
        return int(self._stats[3])

    @property
    def step_count(self) -> int:
        """Time steps taken since the drive started (settling excluded)."""
        return int(self._stats[4])

    @property
    def drive(self) -> tuple:
        s = self.scene
        return (s.amplitude, s.amplitude_h, 2 * math.pi * s.frequency)

    def settle(self) -> None:
        """Let the grid fall and come to rest for ``scene.settle_time`` without
        vibration; the clock is then reset to t = 0 (phase 0) and the bed is
        given the base's velocity at t = 0 (``a w``), so that the drive starts
        without a velocity jump between base and bed."""
        n = max(1, int(round(self.scene.settle_time / self.dt)))
        status = self._advance(n, (0.0, 0.0, 2 * math.pi * self.scene.frequency))
        if status != OK:
            raise SimulationError(f"settling blew up: {STATUS[status]}", None)
        self.t = 0.0
        a, a_h, w = self.drive
        self.vel[:, 0] += a_h * w
        self.vel[:, 1] += a * w
        self.settled = True
        self._stats[:] = 0.0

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
        for k, name in enumerate(self.walls.names):
            row[f"{name}_normal"] = float(-self.wall_force[k] @ normals[k])
            row[f"{name}_tangential"] = float(self.wall_force[k] @ tangents[k])
        m = self.mass
        M = m.sum()
        row["com_height"] = float(self.pos[:, 1].mean() - y_b)               # (4.14)
        vcm = (m[:, None] * self.vel).sum(axis=0) / M
        fluct = self.vel - vcm
        row["temperature"] = float(0.5 * (m * (fluct ** 2).sum(axis=1)).sum() / M)  # (4.15)
        row["kinetic_energy"] = float(0.5 * (m * (self.vel ** 2).sum(axis=1)).sum()
                                      + 0.5 * (self.inertia * self.omega ** 2).sum())
        row["contacts"] = int(self._stats[3])
        return row

    def snapshot(self, path) -> str:
        """Write all particle states to ``path`` (npz: t, pos, vel, omega, radius, mass)."""
        path = str(path)
        np.savez(path, t=self.t, pos=self.pos, vel=self.vel, omega=self.omega,
                 radius=self.radius, mass=self.mass, floor_y=self.scene.amplitude *
                 math.sin(2 * math.pi * self.scene.frequency * self.t))
        return path if path.endswith(".npz") else path + ".npz"

    # ------------------------------------------------------------ checkpoints
    _STATE = ("pos", "vel", "v_eval", "omega", "w_eval", "radius", "mass", "inertia", "force", "torque", "start",
              "partner", "hist", "pos_built", "wstart", "wlist", "offset_built", "wall_hist",
              "wall_force", "_stats")

    def save_checkpoint(self, path) -> None:
        """Everything needed to continue bit for bit (written atomically)."""
        path = pathlib.Path(path)
        tmp = path.with_name(path.name + ".tmp.npz")
        arrays = {k: getattr(self, k) for k in self._STATE}
        rows = pd.DataFrame(self._rows)
        np.savez(tmp, t=self.t, forces_valid=self.forces_valid, settled=self.settled,
                 cycle_index=self.cycle_index, scene=self.scene.to_toml(),
                 row_names=np.array(list(rows.columns), dtype=str),
                 row_data=rows.to_numpy(dtype=float) if len(rows) else np.zeros((0, 0)), **arrays)
        os.replace(tmp, path)

    @classmethod
    def resume(cls, path, scene: Scene, samples_per_cycle: int = 20) -> "Simulation":
        """Rebuild a simulation from :meth:`save_checkpoint`; ``scene`` must be
        the scene that wrote it (checked)."""
        sim = cls(scene, samples_per_cycle)
        with np.load(path, allow_pickle=False) as z:
            if str(z["scene"]) != scene.to_toml():
                raise ValueError("scene does not match the checkpoint's scene")
            for k in cls._STATE:
                setattr(sim, k, z[k].copy())
            sim.t = float(z["t"])
            sim.forces_valid = bool(z["forces_valid"])
            sim.settled = bool(z["settled"])
            sim.cycle_index = int(z["cycle_index"])
            names = [str(x) for x in z["row_names"]]
            rows = pd.DataFrame(z["row_data"], columns=names) if names else pd.DataFrame()
            if "contacts" in rows:
                rows["contacts"] = rows["contacts"].astype(int)
            sim._rows = rows.to_dict(orient="records")
        return sim

    # ------------------------------------------------------------ running
    def run(self, cycles: float, *, snapshot_phases=(), snapshot_dir=None,
            checkpoint=None, checkpoint_every: float = 1.0, progress: bool | None = None,
            stop_after_samples: int | None = None, observers=()) -> RunResult:
        """Run until ``cycles`` drive cycles have been sampled in total.

        Parameters
        ----------
        cycles : float
            Total cycles of the run plan (a resumed run continues towards it).
        snapshot_phases : sequence of float
            Phases (rad, in [0, 2 pi)) at which to write snapshots (rounded to
            the sample grid) into ``snapshot_dir``.
        checkpoint : path, optional
            Checkpoint file, rewritten every ``checkpoint_every`` cycles.
        progress : bool, optional
            tqdm bar (None: only on a terminal).
        stop_after_samples : int, optional
            Stop after this many samples (for tests of interruption).
        observers : sequence of callables
            Each is called as ``observer(sim)`` after every sample (after the
            probe row is taken), e.g. a :mod:`dem.fields` accumulator; it may
            read the state (``positions``, ``velocities``, ``phase`` ...) but
            must not change it.
        """
        observers = tuple(observers)
        for ob in observers:
            if not callable(ob):
                raise TypeError(f"observers must be callables taking the simulation, got {ob!r}")
        check_real("cycles", cycles, low=0.0, low_open=True)
        check_real("checkpoint_every", checkpoint_every, low=0.0, low_open=True)
        S = self.samples_per_cycle
        phases = [float(p) % (2 * math.pi) for p in snapshot_phases]
        snap_idx = {int(round(p / (2 * math.pi) * S)) % S for p in phases}
        if snap_idx and snapshot_dir is None:
            raise ValueError("snapshot_dir must be given with snapshot_phases")
        if not self.settled:
            self.settle()
        total = int(round(cycles * S))
        every = max(1, int(round(checkpoint_every * S)))
        from tqdm.auto import tqdm
        bar = tqdm(total=total / S, initial=self.cycle_index / S, unit="cycle",
                   disable=(None if progress is None else not progress), leave=False)
        snaps = []
        steps0 = int(self._stats[4])
        t_wall = time.perf_counter()
        last_ckpt = str(checkpoint) if checkpoint and pathlib.Path(checkpoint).exists() else None
        taken = 0
        try:
            while self.cycle_index < total:
                status = self._advance(self.steps_per_sample, self.drive)
                if status != OK:
                    raise SimulationError(
                        f"run stopped at t = {self.t:.6g} s (cycle {self.t * self.scene.frequency:.3f}):"
                        f" {STATUS[status]}", last_ckpt)
                self.cycle_index += 1
                taken += 1
                self._rows.append(self.measure())
                for ob in observers:
                    ob(self)
                if self.cycle_index % S in snap_idx:
                    d = pathlib.Path(snapshot_dir)
                    d.mkdir(parents=True, exist_ok=True)
                    snaps.append(self.snapshot(d / f"snapshot_{self.cycle_index:08d}.npz"))
                if checkpoint and self.cycle_index % every == 0:
                    self.save_checkpoint(checkpoint)
                    last_ckpt = str(checkpoint)
                bar.update(1 / S)
                if stop_after_samples is not None and taken >= stop_after_samples:
                    break
        finally:
            bar.close()
        seconds = time.perf_counter() - t_wall
        steps = int(self._stats[4]) - steps0
        return RunResult(
            probes=pd.DataFrame(self._rows), large_overlaps=int(self._stats[1]),
            max_overlap=float(self._stats[2]), steps=steps, seconds=seconds,
            particle_steps_per_second=steps * self.scene.n_particles / seconds if seconds > 0 else 0.0,
            rebuilds=int(self._stats[0]), snapshots=snaps)
