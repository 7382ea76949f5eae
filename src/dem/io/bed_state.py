"""The state of a bed at one instant, from any source: :class:`BedState`.

One class for every reader and writer: snapshots (:func:`dem.export.read_snapshot`),
a running :class:`dem.Simulation` (:meth:`BedState.from_simulation`), LAMMPS data
files, dumps and state tables (:mod:`dem.lammps`). SI units, lab frame.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry import Walls

__all__ = ["BedState"]


@dataclass(frozen=True)
class BedState:
    """The state of a bed at one instant (SI units, lab frame).

    Attributes
    ----------
    positions, velocities : ndarray (N, 2)
        Centres [m] and velocities [m/s] (velocities default to zero).
    spins : ndarray (N,)
        Angular velocities about z [rad/s] (default zero).
    radii : ndarray (N,)
        [m], positive.
    masses : ndarray (N,) or None
        [kg], when the source gives them (snapshots and simulations do).
    ids : ndarray (N,) of int
        Particle ids, 1-based as in LAMMPS (default ``1..N``).
    density : ndarray (N,) or None
        Per-particle density [kg/m^3] where the source gives one (LAMMPS files).
    time : float
        [s] since the drive started.
    base_offset : ndarray (2,)
        Container displacement from rest (x, y) [m].
    phase, cycle : float or None
        Drive phase [rad] and cycle count, when known.
    walls : dem.Walls or None
        In the container frame (add ``base_offset`` for the lab frame).
    periodic : bool or None
        Laterally periodic (None: unknown).
    width : float or None
        Container width [m] when known (a hopper's: between its walls' tops).
    step : int or None
        Time-step index, when known.
    extra : dict
        Any other arrays the source held.

    Every array is checked on construction: shapes, finite values, positive
    radii, masses and densities, distinct ids (``ValueError`` naming the field).
    """

    positions: np.ndarray
    velocities: np.ndarray
    spins: np.ndarray
    radii: np.ndarray
    masses: np.ndarray | None = None
    ids: np.ndarray | None = None
    density: np.ndarray | None = None
    time: float = 0.0
    base_offset: np.ndarray = field(default_factory=lambda: np.zeros(2))
    phase: float | None = None
    cycle: float | None = None
    walls: Walls | None = None
    periodic: bool | None = None
    width: float | None = None
    step: int | None = None
    extra: dict = field(default_factory=dict)

    def __post_init__(self):
        pos = np.array(self.positions, dtype=float)
        if pos.ndim == 1 and pos.size == 0:
            pos = pos.reshape(0, 2)                 # an empty bed: its container alone
        if pos.ndim != 2 or pos.shape[1] != 2:
            raise ValueError(f"positions must have shape (N, 2), got {pos.shape}")
        n = pos.shape[0]
        vel = np.zeros((n, 2)) if self.velocities is None else np.array(self.velocities, float)
        spin = np.zeros(n) if self.spins is None else np.array(self.spins, float)
        radii = np.array(self.radii, dtype=float)
        ids = np.arange(1, n + 1) if self.ids is None else np.array(self.ids)
        masses = None if self.masses is None else np.array(self.masses, dtype=float)
        shapes = [("velocities", vel, (n, 2)), ("spins", spin, (n,)), ("radii", radii, (n,)),
                  ("ids", ids, (n,))]
        if masses is not None:
            shapes.append(("masses", masses, (n,)))
        for name, arr, shape in shapes:
            if arr.shape != shape:
                raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
        for name, arr in (("positions", pos), ("velocities", vel), ("spins", spin),
                          ("radii", radii)):
            if not np.all(np.isfinite(arr)):
                bad = int(np.nonzero((~np.isfinite(arr.reshape(n, -1))).any(axis=1))[0][0]) \
                    if n else 0
                raise ValueError(f"{name} must be finite (particle {bad} is not)")
        if np.any(radii <= 0):
            raise ValueError("radii must be positive")
        if masses is not None and (not np.all(np.isfinite(masses)) or np.any(masses <= 0)):
            raise ValueError("masses must be finite and positive")
        if not np.issubdtype(ids.dtype, np.integer) or np.any(ids < 1) or \
                np.unique(ids).size != n:
            raise ValueError("ids must be distinct integers >= 1")
        dens = None
        if self.density is not None:
            dens = np.array(self.density, dtype=float)
            if dens.shape != (n,) or not np.all(np.isfinite(dens)) or np.any(dens <= 0):
                raise ValueError(f"density must be {n} finite positive values")
        offset = np.asarray(self.base_offset, dtype=float).reshape(2)
        for name, value in (("positions", pos), ("velocities", vel), ("spins", spin),
                            ("radii", radii), ("masses", masses), ("ids", ids.astype(np.int64)),
                            ("density", dens), ("base_offset", offset)):
            object.__setattr__(self, name, value)

    # ------------------------------------------------------------ views
    @property
    def n(self) -> int:
        """Number of particles."""
        return int(self.positions.shape[0])

    @property
    def n_particles(self) -> int:
        """Number of particles (as ``Scene.n_particles``)."""
        return self.n

    @property
    def diameters(self) -> np.ndarray:
        """``2 radii`` [m]."""
        return 2.0 * self.radii

    @property
    def floor_y(self) -> float:
        """Base height ``y_b`` [m]."""
        return float(self.base_offset[1])

    # ------------------------------------------------------------ sources
    @classmethod
    def from_arrays(cls, positions, velocities=None, spins=None, diameters=None) -> BedState:
        """A state from arrays (ids 1..N). ``diameters`` is required."""
        if diameters is None:
            raise ValueError("diameters must be given (N values [m])")
        d = np.asarray(diameters, dtype=float)
        if d.size and (not np.all(np.isfinite(d)) or np.any(d <= 0)):
            raise ValueError("diameters must be finite and positive [m]")
        return cls(positions, velocities, spins, d / 2.0)

    @classmethod
    def from_simulation(cls, sim) -> BedState:
        """The current state of a :class:`dem.Simulation` (lab frame), with its
        time, drive phase, walls and container.

        With the leap-frog integrator the velocities are those of the last
        half step (see ``Simulation.velocities``).
        """
        sc = sim.scene
        width = float(sim.walls.b[1, 0]) if sc.is_hopper else sc.width
        return cls(np.array(sim.positions), np.array(sim.velocities), np.array(sim.spins),
                   np.array(sim.radii), masses=np.array(sim.masses), time=float(sim.time),
                   base_offset=np.array(sim.base_offset, float), phase=float(sim.phase),
                   cycle=float(sim.time * sc.frequency), walls=sim.walls, periodic=sc.periodic,
                   width=width, step=getattr(sim, "step_count", None))

    # ------------------------------------------------------------ to a simulation
    def simulation_kwargs(self) -> dict:
        """Keyword arguments for :meth:`dem.Simulation.from_state`."""
        return {"positions": self.positions, "velocities": self.velocities,
                "spins": self.spins, "diameters": self.diameters}

    def to_simulation(self, scene, samples_per_cycle: int = 20):
        """``dem.Simulation.from_state(scene, ...)`` started from this state."""
        from ..simulation import Simulation
        return Simulation.from_state(scene, samples_per_cycle=samples_per_cycle,
                                     **self.simulation_kwargs())
