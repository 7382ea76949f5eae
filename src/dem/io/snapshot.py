"""Snapshots of a run's particles: :func:`write_snapshot` writes one file,
:class:`Snapshots` is the writer that a run calls after every sample and that
writes at chosen drive phases (HOOMD's ``write.GSD(trigger, filename)``)::

    sim.run(20, observers=[dem.Snapshots("snaps", phases=[0.0, math.pi])])

Files are npz, readable with numpy alone (keys in :func:`write_snapshot`),
named ``snapshot_cycle<cycle>_phase<degrees>.npz`` (:func:`snapshot_name`),
e.g. ``snapshot_cycle000020_phase000.npz``; :func:`dem.export.read_snapshot`
reads them back. Writes are atomic (:mod:`dem.io.files`).
"""
from __future__ import annotations

import math
import pathlib

import numpy as np

from bounceball.validation import check_int, check_real

from .files import Writer, atomic_savez, check_writable_dir

__all__ = ["write_snapshot", "snapshot_name", "Snapshots"]


def snapshot_name(cycle: int, degrees: int) -> str:
    """``snapshot_cycle<cycle:06d>_phase<degrees:03d>.npz``: the name a run gives
    the snapshot at drive phase ``degrees`` of cycle ``cycle``."""
    return f"snapshot_cycle{int(cycle):06d}_phase{int(degrees):03d}.npz"


def write_snapshot(sim, path) -> str:
    """Write the particles' state of ``sim`` to ``path`` (``.npz`` appended if missing).

    Keys: ``t`` (time [s]), ``cycle`` (t f), ``phase`` (drive phase [rad],
    in [0, 2 pi)), ``pos`` (N, 2) [m, lab frame], ``vel`` (N, 2) [m/s],
    ``omega`` (N,) [rad/s], ``radius`` (N,) [m], ``mass`` (N,) [kg],
    ``floor_y`` (base height y_b = a sin(w t) [m]), ``base_offset`` (x_b, y_b) [m],
    ``wall_a``, ``wall_b`` (W, 2) wall end points in the container frame
    [m] (lab frame: add ``base_offset``), ``wall_kind`` (0 segment, 1 line),
    ``wall_names``, ``width`` (container width / period [m]; for a hopper
    the width between its walls' tops, not the exit width), ``periodic``.
    Particles are in the user's order (not the engine's sorted rows).
    """
    path = str(path)
    final = path if path.endswith(".npz") else path + ".npz"
    off = sim.base_offset
    walls = sim.walls
    scene = sim.scene
    # a whole cycle is phase 0 of the next one (not 2 pi - 1e-15 of this one)
    phase = float(sim.phase)
    phase = 0.0 if 2 * math.pi - phase < 1e-9 else phase
    cycle = sim.time * scene.frequency
    cycle = float(round(cycle)) if abs(cycle - round(cycle)) < 1e-9 else cycle
    atomic_savez(final, t=sim.time, cycle=cycle, phase=phase,
                 pos=sim.positions, vel=sim.velocities, omega=sim.spins, radius=sim.radii,
                 mass=sim.masses, floor_y=off[1], base_offset=off, wall_a=walls.a,
                 wall_b=walls.b, wall_kind=walls.kind,
                 wall_names=np.array(walls.names, dtype=str),
                 width=float(walls.b[1, 0]) if scene.is_hopper else scene.width,
                 periodic=scene.periodic)
    return final


class Snapshots(Writer):
    """Writer of snapshots at drive phases: pass it in ``Simulation.run(observers=[...])``.

    Parameters
    ----------
    folder : path
        Created if needed (checked writable when the run starts).
    phases : sequence of float
        Drive phases [rad] in [0, 2 pi), rounded to the run's sample grid
        (default ``(0.0,)``: one snapshot per cycle, at the start of each).
        Phase 0 of cycle ``k`` is the state after ``k`` whole cycles; a run that
        starts at cycle 0 also writes its starting state there.
    every : int
        Write every ``every``-th cycle only (cycles ``0, every, 2 every`` ...).

    Attributes
    ----------
    written : list of str
        The files written in the current (or last) run, in order.
    """

    def __init__(self, folder, phases=(0.0,), every: int = 1):
        if isinstance(folder, (str, pathlib.PurePath)):
            if not str(folder).strip():
                raise ValueError("folder must be a non-empty path")
        else:
            raise TypeError(f"folder must be a path, got {type(folder).__name__}")
        self.folder = pathlib.Path(folder)
        if isinstance(phases, (int, float)):
            phases = (phases,)
        try:
            phases = tuple(phases)
        except TypeError:
            raise TypeError(f"phases must be a sequence of phases [rad], got {phases!r}") from None
        if not phases:
            raise ValueError("phases must name at least one drive phase (e.g. (0.0,))")
        self.phases = tuple(check_real("phases", p, low=0.0, high=2 * math.pi, high_open=True)
                            for p in phases)
        self.every = check_int("every", every, 1)
        self.written: list[str] = []
        self._slots: set[int] = set()
        self._S = 0

    target, target_name, target_check = "folder", "Snapshots folder", staticmethod(
        check_writable_dir)

    def __repr__(self) -> str:
        return f"Snapshots({str(self.folder)!r}, phases={self.phases}, every={self.every})"

    def _start(self, sim, observers: tuple) -> None:
        """Fix the sample slots for ``sim``'s sample grid; write the start at cycle 0."""
        S = sim.samples_per_cycle
        self._S = S
        self._slots = {int(round(p / (2 * math.pi) * S)) % S for p in self.phases}
        self.written = []
        if sim.cycle_index == 0 and self._due(sim):   # the start is phase 0 of cycle 0
            self._write(sim, only_new=True)

    def _due(self, sim) -> bool:
        cycle, k = divmod(sim.cycle_index, self._S)
        return k in self._slots and not cycle % self.every

    def _write(self, sim, only_new: bool = False) -> None:
        cycle, k = divmod(sim.cycle_index, self._S)
        path = self.folder / snapshot_name(cycle, int(round(360.0 * k / self._S)))
        if only_new and path.exists():
            return
        self.written.append(write_snapshot(sim, path))
