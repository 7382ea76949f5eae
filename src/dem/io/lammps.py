"""A bridge to LAMMPS: the same bed, written as a LAMMPS input deck, run by
LAMMPS (serial or ``mpirun -np N``) and read back into the tables that
:mod:`dem.analysis.measure` takes. This is how a scene goes to a cluster: LAMMPS's MPI
domain decomposition runs single beds too large for one machine; sweeps stay
with :func:`dem.run_sweep` (dask).

The contact law is the thesis's (eqs. 2.2-2.9) in LAMMPS's GRANULAR package:

* particle pairs: ``pair_style granular`` with ``hooke k_n nu_n`` (linear
  spring, 2.4), ``damping velocity`` (a constant dashpot ``nu_n``, not scaled
  by the mass) and ``tangential linear_history k_s 0 mu`` (tangential spring
  with history, 2.6-2.7, no tangential dashpot, capped by ``mu |F_n|`` with
  the spring reset to the cap, 2.8-2.9); no rolling or twisting resistance;
* walls: ``fix wall/gran granular`` with the particle-wall constants, one fix
  per wall (``floor``, ``left``, ``right``, ``lid``: the names of
  :func:`dem.box_walls`), moving with ``wiggle``;
* or, with ``style="hooke/history"`` (:data:`STYLES`), LAMMPS's older and
  faster ``pair_style gran/hooke/history`` and ``fix wall/gran
  hooke/history``: the same springs and Coulomb cap, but a dashpot scaled by
  the effective mass (``gamma_n m*``), here ``gamma_n = nu / m*`` with ``m*``
  from the bed's mean mass (half of it for pairs): exact for equal masses
  only, an approximation of the thesis's constant dashpot for speed
  comparisons (:func:`contact_commands`);
* velocity Verlet (``fix nve/sphere``) with sphere mass and moment of inertia
  ``2/5 m r^2`` (2D discs carrying sphere mass, as :mod:`dem.parameters`),
  ``fix enforce2d``; periodic sides are a periodic ``x`` boundary of width W.

Drive and phase
---------------
dem moves the container as ``y_b = a sin(w t)`` (and ``x_b = a_h sin(w t)``)
from ``t = 0``. LAMMPS's ``wiggle`` moves a wall as ``lo + A (1 - cos(w t'))``
with ``t'`` counted from the step at which the fix was defined. The deck puts
each moving plane at ``lo - A`` and defines the wall fixes at time step
``o = steps_per_cycle - q`` with ``q = steps_per_cycle / 4`` (rounded to a
step), then resets the clock to step 0: at step ``n`` the wall is at
``-A cos(w (n + q) dt) = A sin(w n dt)``, the drive of dem, and step 0 is
``t = 0`` (samples then fall on the same steps in both codes). When
``steps_per_cycle`` is not a multiple of 4 the phase is off by less than half
a step; :attr:`Deck.phase_error` records it (in cycles) and the floor position
written to the probe table is LAMMPS's own.

``wiggle`` moves a wall along one axis only. A vertical *or* a horizontal
drive runs in the lab frame (``frame="lab"``): with a vertical drive the
floor and lid move normally and the side walls slide vertically (a shear, as
dem's rigid container); with a horizontal drive the roles swap. A scene with
both (Table 5.1) runs in the container frame (``frame="container"``): walls at
rest and every particle pushed by the inertial force ``-m a_b(t)``
(``fix addforce``), which is the same motion; positions and velocities read
back are converted to the lab frame.

Output
------
Every ``steps_per_sample`` steps the deck prints the force each wall exerts
on the bed, the bed's kinetic energies, mean height and centre-of-mass
velocity to ``probes.txt``; :func:`read_probes` turns it into the probe table
of :class:`dem.RunResult` (``time``, ``cycle``, ``phase``, ``floor_y``,
``<wall>_normal``, ``<wall>_tangential``, ``com_height``, ``temperature``,
``kinetic_energy``), so that ``dem.analysis.measure.detect_flights(p["time"],
p["floor_normal"], ...)`` works unchanged. Optional dumps (``dump.txt``) and
the final state (``final.data``) are read with :func:`read_dump` and
:func:`read_data`.

Limits: side walls are infinite planes in LAMMPS (dem's have a height,
``wall_height``, by default 1000 diameters); wedge hoppers are not written.

Where the two codes differ (measured by ``figures/lammps_crosscheck.py``)
-------------------------------------------------------------------------
* Tangential spring. The thesis's spring (2.6-2.7) has no dashpot. Both
  codes increment it with the mid-step velocity ``v_{n+1/2}`` (as the
  thesis's own leap-frog code does), which keeps a stuck contact
  oscillating. (Until 2026-12-15 dem used the end-of-step velocity predicted
  for its dashpots, which acted as a tangential dashpot ``k_s dt / 2``:
  damping ratio ``omega_t dt / 4``, 0.034 at a wall, 0.11 between discs at
  the Table 2.3 step.)
* Contact onset. dem averages the normal force over a step in which a
  contact starts or ends; LAMMPS does not, so its single-impact restitution
  scatters by about 1.3 % with the entry phase (dem about 0.5 %), both about
  0.8 on average.
* Lever arms: dem uses ``r - Delta/2`` (pairs) and ``r - Delta`` (walls) for
  the slip velocity and the torque; LAMMPS uses ``r`` for the slip velocity
  and ``r - Delta/2`` (pairs) or ``r`` (walls) for the torque.
* Dashpots see ``v_{n+1/2}`` in LAMMPS (half a step late), dem's predicted
  ``v_{n+1}``.

None of these moves the steady flight of the Table 2.3 bed by more than
about 1 %; at Gamma = 4.5 the long flight grows for about 100 cycles as the
bed compacts, at a rate that differs from run to run (see the figure script).
"""
from __future__ import annotations

import dataclasses
import json
import math
import os
import pathlib
import shutil
import subprocess
import time
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from bounceball.validation import check_int, check_real

from ..geometry import SEGMENT, box_walls
from ..parameters import particle_mass
from ..scene import Scene
from .bed_state import BedState

__all__ = [
    "BedState",
    "Deck",
    "LammpsError",
    "LammpsFileError",
    "LammpsRun",
    "STYLES",
    "chunking",
    "contact_commands",
    "find_lammps",
    "read_data",
    "read_dump",
    "read_probes",
    "read_state_csv",
    "run",
    "write_data",
    "write_deck",
    "write_snapshot_data",
]

LAMMPS_NAMES = ("lmp", "lmp_serial", "lmp_mpi", "lammps")
PROBE_FILE = "probes.txt"
DUMP_FILE = "dump.txt"
FINAL_DATA = "final.data"
LOG_FILE = "log.lammps"
META_FILE = "deck.json"
STYLES = ("granular", "hooke/history")   # the contact styles write_deck writes


class LammpsError(RuntimeError):
    """LAMMPS is missing, failed, or wrote something this module cannot read."""


class LammpsFileError(LammpsError, ValueError):
    """A LAMMPS file that is truncated or malformed (a ``LammpsError`` and a
    ``ValueError``, naming the file and the line)."""


# --------------------------------------------------------------------------- timing
def chunking(scene: Scene, samples_per_cycle: int) -> tuple[int, float]:
    """``(steps_per_sample, dt)`` exactly as :class:`dem.Simulation` chunks a
    cycle: ``samples_per_cycle`` samples of a whole number of steps, ``dt``
    lowered slightly from ``scene.time_step()`` so that they fill ``T = 1/f``."""
    samples_per_cycle = check_int("samples_per_cycle", samples_per_cycle, 1)
    period = 1.0 / scene.frequency
    sps = max(1, math.ceil(period / (scene.time_step() * samples_per_cycle)))
    return sps, period / (sps * samples_per_cycle)


# --------------------------------------------------------------------------- deck
@dataclass
class Deck:
    """A LAMMPS input written by :func:`write_deck` (read it back with
    :meth:`load`).

    Attributes
    ----------
    directory : pathlib.Path
        Where the deck lives and LAMMPS runs.
    input, data : pathlib.Path
        The input script and the data file.
    scene : Scene
    dt : float
        Time step [s] (dem's chunked ``Simulation.dt``).
    steps_per_sample, samples_per_cycle : int
        Output cadence: every ``steps_per_sample`` steps.
    n_steps : int
        Vibrated steps (``cycles`` times the steps of a cycle).
    settle_steps : int
        Steps with walls at rest before the drive starts (0: none).
    phase_steps : int
        ``q``, the quarter cycle (steps) that turns ``1 - cos`` into ``sin``.
    phase_error : float
        ``(q - steps_per_cycle/4) / steps_per_cycle`` [cycles].
    frame : str
        ``"lab"`` (walls wiggle) or ``"container"`` (inertial force).
    dump_every : int or None
        Steps between particle dumps.
    bed_mass, weight : float
        Bed mass ``sum(m)`` [kg] (sphere masses of the scene's density) and
        weight ``sum(m) g`` [N].
    n_particles : int
    walls : list of str
        Wall fixes written (dem's wall names).
    style : str
        The LAMMPS contact style (:data:`STYLES`).
    """

    directory: pathlib.Path
    input: pathlib.Path
    data: pathlib.Path
    scene: Scene
    dt: float
    steps_per_sample: int
    samples_per_cycle: int
    n_steps: int
    settle_steps: int
    phase_steps: int
    phase_error: float
    frame: str
    dump_every: int | None
    bed_mass: float
    weight: float
    n_particles: int
    walls: list = field(default_factory=list)
    style: str = "granular"

    @property
    def steps_per_cycle(self) -> int:
        return self.steps_per_sample * self.samples_per_cycle

    @property
    def probe_file(self) -> pathlib.Path:
        return self.directory / PROBE_FILE

    @property
    def dump_file(self) -> pathlib.Path:
        return self.directory / DUMP_FILE

    @property
    def final_data(self) -> pathlib.Path:
        return self.directory / FINAL_DATA

    @property
    def log_file(self) -> pathlib.Path:
        return self.directory / LOG_FILE

    def _meta(self) -> dict:
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}
        d["directory"] = str(self.directory)
        d["input"] = str(self.input)
        d["data"] = str(self.data)
        d["scene"] = self.scene.to_toml()
        if self.style == "granular":      # the default: deck.json as before the style option
            del d["style"]
        return d

    @classmethod
    def load(cls, directory) -> Deck:
        """The deck written into ``directory`` (from its ``deck.json``)."""
        directory = pathlib.Path(directory)
        path = directory / META_FILE
        if not path.exists():
            raise FileNotFoundError(f"no {META_FILE} in {directory}: not a deck written by "
                                    "dem.io.lammps.write_deck")
        d = json.loads(path.read_text())
        d["directory"] = directory
        d["input"] = directory / pathlib.Path(d["input"]).name
        d["data"] = directory / pathlib.Path(d["data"]).name
        d["scene"] = Scene.from_toml_text(d["scene"])
        return cls(**d)


def _g(x: float) -> str:
    """A float written so that it reads back bit for bit."""
    return repr(float(x))


def contact_commands(scene: Scene, style: str = "granular", masses=None) -> tuple[list, str]:
    """The LAMMPS pair commands and the ``fix wall/gran`` model of a scene's
    contact law: ``(lines, wall_model)``.

    ``style="granular"`` (the default) is the thesis's law exactly
    (``pair_style granular``, hooke with a constant ``damping velocity``
    dashpot, ``linear_history`` tangential spring, no tangential dashpot).
    ``style="hooke/history"`` is ``pair_style gran/hooke/history``, whose
    dashpot is ``gamma_n m* v_n``: written with ``gamma_n = nu / m*`` for
    ``m*`` = half the mean mass of ``masses`` (pairs) or the mean mass
    (walls), so equal discs get the thesis's dashpot and unequal ones an
    approximation; the tangential dashpot is off (``gamma_t = 0``,
    ``dampflag 0``). ``masses`` (kg) is needed for that style only.
    """
    if style not in STYLES:
        raise ValueError(f"style must be one of {', '.join(map(repr, STYLES))}, got {style!r}")
    c = scene.contacts()
    if style == "granular":
        lines = ["pair_style      granular",
                 f"pair_coeff      * * hooke {_g(c['kn_pp'])} {_g(c['nu_pp'])} tangential "
                 f"linear_history {_g(c['ks_pp'])} 0.0 {_g(scene.mu_pp)} damping velocity"]
        wall_model = (f"granular hooke {_g(c['kn_pw'])} {_g(c['nu_pw'])} tangential "
                      f"linear_history {_g(c['ks_pw'])} 0.0 {_g(scene.mu_pw)} damping velocity")
        return lines, wall_model
    if masses is None:
        raise ValueError("masses are needed for style='hooke/history' (its dashpot is scaled "
                         "by the mean mass)")
    m_bar = float(np.mean(np.asarray(masses, dtype=float)))
    if not (math.isfinite(m_bar) and m_bar > 0.0):
        raise ValueError(f"masses must be positive and finite, got a mean of {m_bar!r}")
    gn_pp = c["nu_pp"] / (0.5 * m_bar)
    gn_pw = c["nu_pw"] / m_bar
    lines = ["# gran/hooke/history: dashpot gamma_n m* v_n with gamma_n = nu / m*, m* from the",
             "# mean mass (exact for equal discs; an approximation of the constant dashpot)",
             f"pair_style      gran/hooke/history {_g(c['kn_pp'])} {_g(c['ks_pp'])} "
             f"{_g(gn_pp)} 0.0 {_g(scene.mu_pp)} 0",
             "pair_coeff      * *"]
    wall_model = (f"hooke/history {_g(c['kn_pw'])} {_g(c['ks_pw'])} {_g(gn_pw)} 0.0 "
                  f"{_g(scene.mu_pw)} 0")
    return lines, wall_model


def _resolve_state(scene: Scene, state) -> tuple[BedState, bool]:
    """The state to write and whether it came from the seeded grid (unsettled)."""
    st, grid = _any_state(scene, state)
    if st.n_particles < 1:
        raise ValueError("state must hold at least one particle (positions of shape (N, 2), "
                         "N >= 1)")
    return st, grid


def _any_state(scene: Scene, state) -> tuple[BedState, bool]:
    if state is None:
        from ..simulation import Simulation
        sim = Simulation(scene)          # seeded grid, not settled
        return BedState.from_simulation(sim), True
    if isinstance(state, BedState):
        return state, False
    if hasattr(state, "positions") and hasattr(state, "radii"):
        return BedState.from_simulation(state), False
    if isinstance(state, dict):
        keys = {"positions", "velocities", "spins", "diameters"}
        unknown = set(state) - keys
        if unknown:
            raise ValueError(f"state has unknown keys {sorted(unknown)}; allowed: {sorted(keys)}")
        return BedState.from_arrays(state.get("positions"), state.get("velocities"),
                                    state.get("spins"), state.get("diameters")), False
    raise TypeError("state must be None, a dem.Simulation, a dem.BedState or a dict "
                    f"of arrays, got {type(state).__name__}")


def write_data(path, state: BedState, density: float, box: tuple, *, title: str = "dem") -> None:
    """Write a LAMMPS data file (``atom_style sphere``) of ``state``.

    Parameters
    ----------
    path : path
    state : BedState
        Lab-frame positions; velocities and spins go to the ``Velocities`` section.
    density : float
        Particle density [kg/m^3] (LAMMPS makes the sphere mass ``rho 4/3 pi r^3``).
    box : (xlo, xhi, ylo, yhi)
        Simulation box [m]; z spans +-d_max (2D).
    """
    check_real("density", density, low=0.0, low_open=True)
    xlo, xhi, ylo, yhi = (float(b) for b in box)
    if not (xlo < xhi and ylo < yhi):
        raise ValueError(f"box must be (xlo, xhi, ylo, yhi) with xlo < xhi and ylo < yhi, got {box}")
    dz = float(state.diameters.max())
    lines = [f"LAMMPS data file written by dem.io.lammps: {title}", "",
             f"{state.n_particles} atoms", "1 atom types", "",
             f"{_g(xlo)} {_g(xhi)} xlo xhi", f"{_g(ylo)} {_g(yhi)} ylo yhi",
             f"{_g(-dz)} {_g(dz)} zlo zhi", "", "Atoms # sphere", ""]
    ids = state.ids if state.ids is not None else np.arange(1, state.n_particles + 1)
    for k in range(state.n_particles):
        lines.append(f"{ids[k]} 1 {_g(state.diameters[k])} {_g(density)} "
                     f"{_g(state.positions[k, 0])} {_g(state.positions[k, 1])} 0.0")
    lines += ["", "Velocities", ""]
    for k in range(state.n_particles):
        lines.append(f"{ids[k]} {_g(state.velocities[k, 0])} {_g(state.velocities[k, 1])} "
                     f"0.0 0.0 0.0 {_g(state.spins[k])}")
    pathlib.Path(path).write_text("\n".join(lines) + "\n")


def write_snapshot_data(path, source, *, scene: Scene | None = None) -> pathlib.Path:
    """Write a snapshot as a LAMMPS data file (``atom_style sphere``, for ``read_data``).

    ``source`` is anything :func:`dem.export.read_snapshot` reads (a snapshot
    ``.npz``, a dict, a :class:`dem.Simulation`); ``scene`` fills keys the
    snapshot lacks and gives the density. The density is the scene's, else
    the snapshot's masses over ``4/3 pi r^3`` (one value: ``ValueError`` if the
    particles differ). The box: laterally periodic beds ``[0, W]``; otherwise
    the walls and particles with ``2 d_max`` to spare; in y from ``5 d_max``
    below the base (or the lowest particle) to ``100 d_max`` above the highest
    particle. Positions in the lab frame, as the snapshot stores them.
    """
    from .export import read_snapshot
    if scene is not None and not isinstance(scene, Scene):
        raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")
    bed = read_snapshot(source, scene=scene)
    state = BedState.from_arrays(bed.positions, bed.velocities, bed.spins, 2.0 * bed.radii)
    if scene is not None:
        density = float(scene.density)
    else:
        rho = np.asarray(bed.masses, float) / (4.0 / 3.0 * math.pi * np.asarray(bed.radii) ** 3)
        if not (np.all(np.isfinite(rho)) and np.all(rho > 0)):
            raise ValueError("snapshot masses and radii must give a finite positive density")
        density = float(np.median(rho))
        if np.max(np.abs(rho - density)) > 1e-9 * density:
            raise ValueError(f"snapshot particles have different densities ({rho.min():.6g} to "
                             f"{rho.max():.6g} kg/m^3); a LAMMPS data file here holds one")
    d_max = float(state.diameters.max())
    pos = state.positions
    width = bed.width if bed.width is not None else (scene.width if scene is not None else None)
    if bed.periodic and width is not None:
        xlo, xhi = 0.0, float(width)
    else:
        xs = [float(pos[:, 0].min()), float(pos[:, 0].max())]
        if bed.walls is not None and len(bed.walls.a):       # the segments (side walls)
            seg = np.asarray(bed.walls.kind) == SEGMENT
            ends = np.concatenate([bed.walls.a[seg, 0], bed.walls.b[seg, 0]]) + bed.base_offset[0]
            xs += [float(ends.min()), float(ends.max())] if ends.size else []
        xlo, xhi = min(xs) - 2 * d_max, max(xs) + 2 * d_max
    ylo = min(bed.floor_y, float(pos[:, 1].min())) - 5.0 * d_max
    yhi = float(pos[:, 1].max()) + 100.0 * d_max
    out = pathlib.Path(path)
    write_data(out, state, density, (xlo, xhi, ylo, yhi),
               title=f"snapshot t={_g(bed.time)} s N={state.n_particles}")
    return out


def _wall_planes(scene: Scene) -> list[tuple[str, str, float | None, float | None]]:
    """(name, LAMMPS plane style, lo, hi) of dem's walls in the container frame."""
    walls = box_walls(scene.width, periodic=scene.periodic, height=1.0, lid=scene.lid)
    out: list[tuple[str, str, float | None, float | None]] = []
    for name in walls.names:
        if name == "floor":
            out.append(("floor", "yplane", 0.0, None))
        elif name == "left":
            out.append(("left", "xplane", 0.0, None))
        elif name == "right":
            out.append(("right", "xplane", None, scene.width))
        elif name == "lid":
            out.append(("lid", "yplane", None, float(scene.lid or 0.0)))
    return out


def write_deck(scene: Scene, directory, *, cycles: float, state=None,
               samples_per_cycle: int | None = None, settle_time: float | None = None,
               dump_every: int | None = None, frame: str = "auto",
               write_final: bool = True, style: str = "granular") -> Deck:
    """Write ``scene`` as a LAMMPS input deck and data file into ``directory``.

    Parameters
    ----------
    scene : Scene
        Any scene but the hoppers (validated; ``ValueError`` naming the bad
        parameter). ``n_particles`` is taken from the state.
    directory : path
        Created if missing; the deck (``in.dem``), data file (``bed.data``)
        and ``deck.json`` are written there and LAMMPS runs there.
    cycles : float
        Vibrated drive cycles to run (> 0; rounded to whole samples).
    state : None, dem.Simulation, BedState or dict, optional
        The bed at ``t = 0``: ``None`` places the seeded grid exactly as
        :class:`dem.Simulation` does and settles it in LAMMPS for
        ``scene.settle_time`` (walls at rest, then the bed gets the base's
        velocity ``a w``, as ``Simulation.settle``); a ``Simulation`` gives its
        current state (and its ``dt`` and sampling); a dict takes
        ``positions``, ``velocities``, ``spins``, ``diameters``.
    samples_per_cycle : int, optional
        Output samples per cycle (default: the simulation's, else 20). The
        step is dem's chunked step (:func:`chunking`), so both codes take the
        same steps and sample on the same steps.
    settle_time : float, optional
        Seconds to settle with walls at rest before the drive (default:
        ``scene.settle_time`` for the seeded grid, else 0).
    dump_every : int, optional
        Write every particle's state every ``dump_every`` steps (``dump.txt``).
    frame : {"auto", "lab", "container"}
        ``"lab"``: walls move with ``wiggle`` (one drive direction only);
        ``"container"``: walls at rest, inertial force on the particles;
        ``"auto"``: lab unless the scene drives both directions.
    write_final : bool
        End with ``write_data final.data``.
    style : {"granular", "hooke/history"}
        The LAMMPS contact style (:func:`contact_commands`): ``"granular"``
        (default) is the thesis's law; ``"hooke/history"`` the faster
        mass-scaled dashpot, for speed comparisons.

    Returns
    -------
    Deck
    """
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")
    scene.validate()
    if scene.is_hopper:
        raise NotImplementedError(f"{scene.name}: hopper scenes cannot be written for LAMMPS "
                                  "(the wedge geometry is not implemented)")
    check_real("cycles", cycles, low=0.0, low_open=True)
    if frame not in ("auto", "lab", "container"):
        raise ValueError(f"frame must be 'auto', 'lab' or 'container', got {frame!r}")
    if not isinstance(style, str):
        raise TypeError(f"style must be a str, got {type(style).__name__}")
    if style not in STYLES:
        raise ValueError(f"style must be one of {', '.join(map(repr, STYLES))}, got {style!r}")
    if dump_every is not None:
        dump_every = check_int("dump_every", dump_every, 1)
    st, from_grid = _resolve_state(scene, state)
    sim_like = state is not None and hasattr(state, "steps_per_sample")
    if samples_per_cycle is None:
        samples_per_cycle = state.samples_per_cycle if sim_like else 20
    samples_per_cycle = check_int("samples_per_cycle", samples_per_cycle, 1)
    if sim_like and samples_per_cycle == state.samples_per_cycle:
        sps, dt = int(state.steps_per_sample), float(state.dt)
    else:
        sps, dt = chunking(scene, samples_per_cycle)
    if settle_time is None:
        settle_time = scene.settle_time if from_grid else 0.0
    settle_time = check_real("settle_time", settle_time, low=0.0)
    lo, hi = scene.d_min * (1 - 1e-9), scene.d_max * (1 + 1e-9)
    if st.diameters.min() < lo or st.diameters.max() > hi:
        raise ValueError(f"diameters must lie in the scene's [d_min, d_max] = [{scene.d_min:g}, "
                         f"{scene.d_max:g}] m; got [{st.diameters.min():g}, "
                         f"{st.diameters.max():g}] m")
    a_v, a_h = scene.amplitude, scene.amplitude_h
    if frame == "auto":
        frame = "container" if (a_v > 0 and a_h > 0) else "lab"
    if frame == "lab" and a_v > 0 and a_h > 0:
        raise ValueError("frame='lab' moves walls with LAMMPS's wiggle, which drives one axis: "
                         "a scene with gamma > 0 and gamma_h > 0 needs frame='container'")
    sc = scene.replace(n_particles=st.n_particles)
    directory = pathlib.Path(directory)
    directory.mkdir(parents=True, exist_ok=True)

    n_samples = int(round(cycles * samples_per_cycle))
    if n_samples < 1:
        raise ValueError(f"cycles must give at least one sample, got {cycles}")
    n_steps = n_samples * sps
    spc = sps * samples_per_cycle
    q = int(round(spc / 4))
    phase_error = (q - spc / 4) / spc
    settle_steps = int(round(settle_time / dt)) if settle_time > 0 else 0
    w = 2 * math.pi * sc.frequency
    masses = np.array([particle_mass(d, sc.density) for d in st.diameters])
    weight = float(masses.sum() * sc.gravity)
    d_max = sc.d_max
    # box: x walls inside [-2 d, W + 2 d] (moving by a_h in the lab frame), or periodic [0, W]
    if sc.periodic:
        xlo, xhi = 0.0, sc.width
        if np.any(st.positions[:, 0] < 0) or np.any(st.positions[:, 0] >= sc.width):
            raise ValueError(f"positions must lie in the periodic box [0, {sc.width:g}) m")
    else:
        xlo, xhi = -2 * d_max - a_h, sc.width + 2 * d_max + a_h
    height = sc.wall_height if sc.wall_height is not None else 1000 * sc.d_mean
    ylo = -5.0 * d_max - a_v                   # dem's y_low below the lowest floor position
    yhi = max((sc.lid if sc.lid is not None else height) + 100 * d_max,
              float(st.positions[:, 1].max()) + 10 * d_max)
    if st.positions[:, 1].min() <= ylo:
        raise ValueError("positions must lie above the floor (y > -5 d_max - a)")
    data = directory / "bed.data"
    write_data(data, st, sc.density, (xlo, xhi, ylo, yhi), title=f"{sc.name} N={st.n_particles}")
    tilt = math.radians(sc.tilt_deg)
    gx, gy = sc.gravity * math.sin(tilt), -sc.gravity * math.cos(tilt)
    planes = _wall_planes(sc)

    L: list[str] = []
    add = L.append
    add(f"# dem.io.lammps deck: scene {sc.name!r}, N = {st.n_particles}, Gamma = {sc.gamma}, "
        f"Gamma_h = {sc.gamma_h}, f = {sc.frequency} Hz, frame = {frame}")
    add("# written for LAMMPS 29 Sep 2021 or later (GRANULAR package); SI units")
    add("units           si")
    add("dimension       2")
    add("atom_style      sphere")
    add("atom_modify     map array")
    add(f"boundary        {'p' if sc.periodic else 'f'} fm p")
    add("newton          off")
    add("comm_modify     vel yes")
    add("processors      * 1 1")
    add(f"read_data       {data.name}")
    add("# sphere masses (rho 4/3 pi r^3) also in 2D; the bed mass is checked against dem's")
    add(f"variable        mass_expected equal {_g(masses.sum())}")
    add("variable        mass_lammps equal mass(all)")
    add('print           "CHECK mass ${mass_lammps} expected ${mass_expected}"')
    add("")
    add("# contact law (thesis 2.2-2.9): linear spring, constant dashpot, tangential spring")
    add("# with history capped by Coulomb friction, no tangential dashpot, no rolling/twisting")
    pair_lines, wall_model = contact_commands(sc, style, masses)
    L.extend(pair_lines)
    add(f"neighbor        {_g(sc.skin * sc.d_mean)} bin")
    add("neigh_modify    delay 0 every 1 check yes")
    add(f"timestep        {_g(dt)}")
    if sc.gravity > 0:
        add(f"fix             grav all gravity {_g(sc.gravity)} vector {_g(gx / sc.gravity)} "
            f"{_g(gy / sc.gravity)} 0.0")
    add("fix             integ all nve/sphere")
    add("thermo_modify   lost error norm no")
    add("thermo          100000")

    def wall_fixes(moving: bool) -> list:
        out = []
        for name, style, plo, phi in planes:
            axis = None
            amp = 0.0
            if moving and frame == "lab":
                if a_v > 0:
                    axis, amp = "y", a_v
                elif a_h > 0:
                    axis, amp = "x", a_h
            normal_axis = "y" if style == "yplane" else "x"
            shift = amp if axis == normal_axis else 0.0
            lo_s = "NULL" if plo is None else _g(plo - shift)
            hi_s = "NULL" if phi is None else _g(phi - shift)
            wig = f" wiggle {axis} {_g(amp)} {_g(1.0 / sc.frequency)}" if axis else ""
            out.append(f"fix             w_{name} all wall/gran {wall_model} {style} {lo_s} {hi_s}"
                       f"{wig} contacts")
        return out

    def unfix_walls() -> list:
        return [f"unfix           w_{name}" for name, *_ in planes] + ["unfix           e2d"]

    if settle_steps > 0:
        add("")
        add(f"# ---- settle {settle_steps} steps with the walls at rest")
        L.extend(wall_fixes(False))
        add("fix             e2d all enforce2d")
        add(f"run             {settle_steps}")
        L.extend(unfix_walls())
        if frame == "lab" and (a_v > 0 or a_h > 0):
            add("# the bed takes the base's velocity at t = 0 (as dem.Simulation.settle)")
            add(f"velocity        all set {_g(a_h * w)} {_g(a_v * w)} NULL sum yes")
    add("")
    add("# ---- the drive: fixes defined at step o = steps_per_cycle - q, clock reset to 0,")
    add(f"# so that wiggle's lo + A (1 - cos w (n + q) dt) = A sin(w n dt) (q = {q} steps)")
    add(f"reset_timestep  {spc - q}")
    L.extend(wall_fixes(True))
    add("fix             e2d all enforce2d")
    add("reset_timestep  0")
    if frame == "container":
        add("# container frame: walls at rest, inertial force -m a_b(t) = m w^2 (a_h, a) sin(w t)")
        add(f"variable        ax equal {_g(a_h * w * w)}*sin({_g(w)}*step*dt)")
        add(f"variable        ay equal {_g(a_v * w * w)}*sin({_g(w)}*step*dt)")
        add("variable        fx atom mass*v_ax")
        add("variable        fy atom mass*v_ay")
        add("fix             inertial all addforce v_fx v_fy 0.0")
        add("# velocities relative to the container (which moves at (a_h, a) w at t = 0)")
        if settle_steps == 0:
            add(f"velocity        all set {_g(-a_h * w)} {_g(-a_v * w)} NULL sum yes")
    add("")
    add("# ---- probes every steps_per_sample steps: forces of each wall on the bed, energies")
    cols = ["step"]
    for name, *_ in planes:
        add(f"compute         r_{name} all reduce sum f_w_{name}[2] f_w_{name}[3]")
        cols += [f"{name}_fx", f"{name}_fy"]
    add("compute         ke all ke")
    add("compute         erot all erotate/sphere")
    add("compute         ymean all reduce ave y")
    add("variable        vcmx equal vcm(all,x)")
    add("variable        vcmy equal vcm(all,y)")
    cols += ["ke", "erot", "ymean", "vcmx", "vcmy"]
    fields = ["$(step)"]
    for name, *_ in planes:
        fields += [f"$(c_r_{name}[1]:%.12e)", f"$(c_r_{name}[2]:%.12e)"]
    fields += ["$(c_ke:%.12e)", "$(c_erot:%.12e)", "$(c_ymean:%.12e)", "$(v_vcmx:%.12e)",
               "$(v_vcmy:%.12e)"]
    add(f"fix             probes all print {sps} \"{' '.join(fields)}\" file {PROBE_FILE} "
        f"screen no title \"# {' '.join(cols)}\"")
    if dump_every:
        add(f"dump            d all custom {dump_every} {DUMP_FILE} id x y vx vy omegaz diameter")
        add('dump_modify     d sort id format float %.17g')
    add(f"run             {n_steps}")
    if write_final:
        add(f"write_data      {FINAL_DATA}")
    inp = directory / "in.dem"
    inp.write_text("\n".join(L) + "\n")
    deck = Deck(directory=directory, input=inp, data=data, scene=sc, dt=dt,
                steps_per_sample=sps, samples_per_cycle=samples_per_cycle, n_steps=n_steps,
                settle_steps=settle_steps, phase_steps=q, phase_error=phase_error, frame=frame,
                dump_every=dump_every, bed_mass=float(masses.sum()), weight=weight,
                n_particles=st.n_particles,
                walls=[p[0] for p in planes], style=style)
    (directory / META_FILE).write_text(json.dumps(deck._meta(), indent=1))
    return deck


# --------------------------------------------------------------------------- running
def find_lammps(lmp: str | None = None) -> str | None:
    """Path of the LAMMPS executable: ``lmp`` if given (a name or path), else
    ``$LAMMPS_BINARY``, else the first of ``lmp``, ``lmp_serial``, ``lmp_mpi``,
    ``lammps`` on the PATH; ``None`` if there is none."""
    names = [lmp] if lmp else ([os.environ["LAMMPS_BINARY"]] if os.environ.get("LAMMPS_BINARY")
                               else list(LAMMPS_NAMES))
    for name in names:
        p = shutil.which(name)
        if p:
            return p
    return None


@dataclass
class LammpsRun:
    """What :func:`run` returns.

    Attributes
    ----------
    deck : Deck
    probes : pandas.DataFrame
        The probe table (see :func:`read_probes`).
    dump : pandas.DataFrame or None
        Particle states (see :func:`read_dump`) if the deck dumps.
    final : BedState or None
        The state at the end (``final.data``).
    seconds : float
        Wall time of the LAMMPS process.
    loop_seconds : float
        LAMMPS's own loop time of the vibrated run.
    particle_steps_per_second : float
        ``N * n_steps / loop_seconds``.
    ranks : int
    log : str
        The LAMMPS log.
    """

    deck: Deck
    probes: pd.DataFrame
    dump: pd.DataFrame | None
    final: BedState | None
    seconds: float
    loop_seconds: float
    particle_steps_per_second: float
    ranks: int
    log: str


def _command(deck: Deck, np_: int, lmp: str | None, mpirun: str | None, mpirun_args) -> list:
    exe = find_lammps(lmp)
    if exe is None:
        raise LammpsError(
            "LAMMPS executable not found: looked for "
            + (repr(lmp) if lmp else ("$LAMMPS_BINARY=" + repr(os.environ["LAMMPS_BINARY"])
                                      if os.environ.get("LAMMPS_BINARY")
                                      else ", ".join(LAMMPS_NAMES)))
            + " on the PATH. Install LAMMPS with the GRANULAR package (Debian/Ubuntu: "
            "apt-get install lammps) or pass lmp='/path/to/lmp'")
    cmd = [exe, "-in", deck.input.name, "-log", LOG_FILE, "-screen", "none", "-nocite"]
    if np_ == 1:
        return cmd
    mp = shutil.which(mpirun or "mpirun")
    if mp is None:
        raise LammpsError(f"np = {np_} needs an MPI launcher, but {mpirun or 'mpirun'!r} is not on "
                          "the PATH (install Open MPI or MPICH, or run with np=1)")
    extra = list(mpirun_args) if mpirun_args is not None else []
    if mpirun_args is None and os.geteuid() == 0:
        try:
            ver = subprocess.run([mp, "--version"], capture_output=True, text=True, timeout=30,
                                 check=False)
            if "Open MPI" in ver.stdout + ver.stderr:
                extra.append("--allow-run-as-root")
        except (OSError, subprocess.SubprocessError):
            pass
    return [mp, "-np", str(np_)] + extra + cmd


def run(deck: Deck, *, np: int = 1, lmp: str | None = None, mpirun: str | None = None,
        mpirun_args=None, timeout: float | None = None) -> LammpsRun:
    """Run a deck with LAMMPS and read its output.

    Parameters
    ----------
    deck : Deck
        From :func:`write_deck` (or :meth:`Deck.load`).
    np : int
        MPI ranks: 1 runs LAMMPS directly, more run ``mpirun -np np``.
    lmp : str, optional
        LAMMPS executable (name or path; default: see :func:`find_lammps`).
    mpirun : str, optional
        MPI launcher (default ``mpirun``).
    mpirun_args : sequence of str, optional
        Extra launcher arguments (default: ``--allow-run-as-root`` for Open MPI as root).
    timeout : float, optional
        Seconds before the run is killed (``LammpsError``).

    Raises
    ------
    LammpsError
        LAMMPS (or the MPI launcher) is not on the PATH, exits with an error
        (the message quotes its ERROR line), times out, or gives the bed a
        different mass than dem.
    """
    if not isinstance(deck, Deck):
        raise TypeError(f"deck must be a dem.io.lammps.Deck, got {type(deck).__name__}")
    np_ = check_int("np", np, 1)
    if timeout is not None:
        check_real("timeout", timeout, low=0.0, low_open=True)
    cmd = _command(deck, np_, lmp, mpirun, mpirun_args)
    for f in (deck.probe_file, deck.dump_file, deck.final_data, deck.log_file):
        if f.exists():
            f.unlink()
    env = dict(os.environ, OMP_NUM_THREADS="1")
    t0 = time.perf_counter()
    try:
        proc = subprocess.run(cmd, cwd=deck.directory, capture_output=True, text=True,
                              timeout=timeout, env=env, check=False)
    except subprocess.TimeoutExpired as exc:
        raise LammpsError(f"LAMMPS did not finish within timeout = {timeout} s") from exc
    seconds = time.perf_counter() - t0
    log = deck.log_file.read_text() if deck.log_file.exists() else ""
    errors = [ln for ln in (log + "\n" + proc.stdout + "\n" + proc.stderr).splitlines()
              if "ERROR" in ln]
    if proc.returncode != 0 or errors:
        msg = errors[0].strip() if errors else (proc.stderr.strip().splitlines() or ["?"])[-1]
        raise LammpsError(f"LAMMPS failed (exit code {proc.returncode}) in {deck.directory}: {msg}")
    _check_mass(log)
    loops = [float(x.split()[3]) for x in log.splitlines() if x.startswith("Loop time of ")]
    loop = loops[-1] if loops else float("nan")
    probes = read_probes(deck.probe_file, deck)
    dump = read_dump(deck.dump_file, deck) if deck.dump_every else None
    final = read_data(deck.final_data) if deck.final_data.exists() else None
    if final is not None and deck.frame == "container":
        final = _container_to_lab(final, deck, deck.n_steps)
    return LammpsRun(deck=deck, probes=probes, dump=dump, final=final, seconds=seconds,
                     loop_seconds=loop,
                     particle_steps_per_second=deck.n_particles * deck.n_steps / loop
                     if loop > 0 else float("nan"), ranks=np_, log=log)


def _check_mass(log: str) -> None:
    for line in log.splitlines():
        if line.startswith("CHECK mass "):
            parts = line.split()
            got, want = float(parts[2]), float(parts[4])
            if not math.isclose(got, want, rel_tol=1e-9):
                raise LammpsError(f"LAMMPS gave the bed a mass of {got:.9g} kg, dem {want:.9g} kg "
                                  "(sphere masses): this LAMMPS version treats 2D density "
                                  "differently")
            return


# --------------------------------------------------------------------------- reading
def _drive_offset(deck: Deck, steps: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray,
                                                           np.ndarray]:
    """Container offset (x, y) and velocity (vx, vy) at the given vibrated
    steps, as LAMMPS moves its walls (lab frame) or as dem does (container frame)."""
    sc = deck.scene
    w = 2 * math.pi * sc.frequency
    n = np.asarray(steps, dtype=float)
    if deck.frame == "lab":
        arg = w * (n + deck.phase_steps - deck.steps_per_cycle) * deck.dt
        s, c = -np.cos(arg), np.sin(arg)
    else:
        arg = w * n * deck.dt
        s, c = np.sin(arg), np.cos(arg)
    return (sc.amplitude_h * s, sc.amplitude * s, sc.amplitude_h * w * c, sc.amplitude * w * c)


def read_probes(path, deck: Deck) -> pd.DataFrame:
    """The probe table of a LAMMPS run (``probes.txt``), in the columns of
    :class:`dem.RunResult` ``.probes``.

    Columns: ``step``, ``time`` [s] since the drive started, ``cycle``,
    ``phase`` (rad in [0, 2 pi)), ``floor_y`` (the floor's position as
    LAMMPS moves it), for every wall ``<name>_normal`` and
    ``<name>_tangential`` (force the particles exert on the wall [N], normal
    positive when pushing, signs as dem's), ``com_height`` (mean height above
    the floor, 4.14), ``temperature`` (4.15, per unit mass, lab frame) and
    ``kinetic_energy`` (translation + rotation, lab frame).
    """
    path = pathlib.Path(path)
    if not path.exists():
        raise LammpsError(f"no probe file {path}")
    with open(path) as fh:
        header = fh.readline()
    if not header.startswith("#"):
        raise LammpsError(f"{path}: first line must be the '# step ...' title")
    cols = header[1:].split()
    raw = np.loadtxt(path, comments="#", ndmin=2)
    if raw.size == 0:
        raise LammpsError(f"{path} holds no samples")
    if raw.shape[1] != len(cols):
        raise LammpsError(f"{path}: {raw.shape[1]} columns, title names {len(cols)}")
    r = pd.DataFrame(raw, columns=cols)
    missing = [c for c in ("step", "ke", "erot", "ymean", "vcmx", "vcmy") if c not in r]
    if missing:
        raise LammpsError(f"{path}: columns {missing} missing (not a dem.io.lammps probe file)")
    r = r[r["step"] > 0].reset_index(drop=True)       # the t = 0 row (before any step)
    sc = deck.scene
    w = 2 * math.pi * sc.frequency
    step = r["step"].to_numpy().astype(np.int64)
    t = step * deck.dt
    _, oy, ovx, ovy = _drive_offset(deck, step)
    out = pd.DataFrame({"step": step, "time": t, "cycle": t * sc.frequency,
                        "phase": (w * t) % (2 * math.pi), "floor_y": oy})
    walls = box_walls(sc.width, periodic=sc.periodic, height=1.0, lid=sc.lid)
    normals = walls.unit_normals()
    for k, name in enumerate(walls.names):
        if f"{name}_fx" not in r or f"{name}_fy" not in r:
            raise LammpsError(f"{path} has no forces of wall {name!r}")
        f_bed = np.stack([r[f"{name}_fx"].to_numpy(), r[f"{name}_fy"].to_numpy()], axis=1)
        n = normals[k]
        tang = np.array([n[1], -n[0]])
        out[f"{name}_normal"] = f_bed @ n                 # = -(force on wall) . n
        out[f"{name}_tangential"] = -(f_bed @ tang)       # (force on wall) . t
    mass = deck.bed_mass
    vcx, vcy = r["vcmx"].to_numpy(), r["vcmy"].to_numpy()
    ke = r["ke"].to_numpy()
    # temperature (4.15): fluctuations about the centre-of-mass velocity, the
    # same in any frame; energies and heights are turned into the lab frame
    out["temperature"] = ke / mass - 0.5 * (vcx ** 2 + vcy ** 2)
    if deck.frame == "container":
        ke_lab = ke + mass * (vcx * ovx + vcy * ovy) + 0.5 * mass * (ovx ** 2 + ovy ** 2)
        out["com_height"] = r["ymean"].to_numpy()
    else:
        ke_lab = ke
        out["com_height"] = r["ymean"].to_numpy() - oy
    out["kinetic_energy"] = ke_lab + r["erot"].to_numpy()
    out = out[["step", "time", "cycle", "phase", "floor_y"]
              + [c for c in out.columns if c.endswith(("_normal", "_tangential"))]
              + ["com_height", "temperature", "kinetic_energy"]]
    return out


def read_dump(path, deck: Deck | None = None) -> pd.DataFrame:
    """Particle states from a ``dump custom`` file (``id x y vx vy omegaz
    diameter``, any order, any subset with ``id``) as one long table.

    Columns: ``step``, ``id``, ``x``, ``y``, ``vx``, ``vy``, ``omega``,
    ``diameter`` (those present), plus ``time`` [s] when ``deck`` is given; a
    container-frame deck's positions and velocities are turned into the lab
    frame.
    """
    path = pathlib.Path(path)
    if not path.exists():
        raise LammpsError(f"no dump file {path}")
    frames = []
    with open(path) as fh:
        lines = fh.read().splitlines()
    i = 0
    rename = {"omegaz": "omega"}
    while i < len(lines):
        if not lines[i].startswith("ITEM: TIMESTEP"):
            if lines[i].strip():
                raise LammpsFileError(f"{path}:{i + 1}: expected 'ITEM: TIMESTEP', got {lines[i]!r}")
            i += 1
            continue
        try:
            frame, i = _dump_frame(path, lines, i, rename)
        except (IndexError, ValueError) as exc:
            if isinstance(exc, LammpsFileError):
                raise
            raise LammpsFileError(f"{path}: the dump frame starting at line {i + 1} is "
                                  f"truncated or malformed ({type(exc).__name__}: {exc})") \
                from None
        frames.append(frame)
    if not frames:
        raise LammpsFileError(f"{path} holds no dump frames")
    out = pd.concat(frames, ignore_index=True)
    if deck is not None:
        out.insert(1, "time", out["step"] * deck.dt)
        if deck.frame == "container":
            ox, oy, ovx, ovy = _drive_offset(deck, out["step"].to_numpy())
            for col, off in (("x", ox), ("y", oy), ("vx", ovx), ("vy", ovy)):
                if col in out:
                    out[col] = out[col] + off
    return out


def _dump_frame(path, lines: list, i: int, rename: dict):
    """One frame of a dump starting at ``lines[i]`` (``ITEM: TIMESTEP``):
    its table and the index of the line after it."""
    step = int(lines[i + 1])
    if not lines[i + 2].startswith("ITEM: NUMBER OF ATOMS"):
        raise LammpsFileError(f"{path}:{i + 3}: expected 'ITEM: NUMBER OF ATOMS'")
    n = int(lines[i + 3])
    j = i + 4
    if not lines[j].startswith("ITEM: BOX BOUNDS"):
        raise LammpsFileError(f"{path}:{j + 1}: expected 'ITEM: BOX BOUNDS'")
    j += 4
    if not lines[j].startswith("ITEM: ATOMS"):
        raise LammpsFileError(f"{path}:{j + 1}: expected 'ITEM: ATOMS'")
    names = [rename.get(c, c) for c in lines[j].split()[2:]]
    if "id" not in names:
        raise LammpsFileError(f"{path}: dump has no 'id' column")
    rows = lines[j + 1: j + 1 + n]
    if len(rows) != n or any(r.startswith("ITEM:") for r in rows):
        rows = [r for r in rows if not r.startswith("ITEM:")]
        raise LammpsFileError(f"{path}: step {step} announces {n} atoms, holds fewer")
    arr = np.array([r.split() for r in rows], dtype=float).reshape(n, len(names))
    df = pd.DataFrame(arr, columns=names)
    df["id"] = df["id"].astype(np.int64)
    df.insert(0, "step", step)
    return df.sort_values("id"), j + 1 + n


def _container_to_lab(state: BedState, deck: Deck, step: int) -> BedState:
    ox, oy, ovx, ovy = (float(np.ravel(v)[0]) for v in _drive_offset(deck, np.array([step])))
    return BedState(state.positions + [ox, oy], state.velocities + [ovx, ovy], state.spins,
                    state.radii, ids=state.ids, density=state.density)


def _sections(path) -> tuple[list, dict]:
    lines = pathlib.Path(path).read_text().splitlines()
    header: list[str] = []
    secs: dict = {}
    cur = None
    names = ("Atoms", "Velocities", "Masses", "Ellipsoids", "Lines", "Triangles", "Bodies",
             "Bonds", "Angles", "Dihedrals", "Impropers", "Pair Coeffs", "PairIJ Coeffs")
    for ln in lines[1:]:
        s = ln.split("#")[0].strip()
        head = ln.strip()
        key = next((n for n in names if head == n or head.startswith(n + " ")), None)
        if key is not None:
            cur = key
            secs[cur] = {"comment": ln.split("#", 1)[1].strip() if "#" in ln else "", "rows": []}
            continue
        if not s:
            continue
        if cur is None:
            header.append(s)
        else:
            secs[cur]["rows"].append(s.split())
    return header, secs


def read_data(path) -> BedState:
    """A LAMMPS data file of ``atom_style sphere`` (as :func:`write_data` or
    LAMMPS's ``write_data`` write it) as a :class:`BedState`.

    The ``Atoms`` rows are ``id type diameter density x y z [ix iy iz]``
    (image flags are ignored: positions are taken as written); the optional
    ``Velocities`` rows ``id vx vy vz wx wy wz`` give velocities and the
    spin ``wz``. Rows are sorted by id.
    """
    path = pathlib.Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no data file {path}")
    header, secs = _sections(path)
    n_atoms = None
    for h in header:
        parts = h.split()
        if len(parts) == 2 and parts[1] == "atoms":
            n_atoms = int(parts[0])
    if n_atoms is None:
        raise ValueError(f"{path}: header has no 'N atoms' line")
    if "Atoms" not in secs:
        raise ValueError(f"{path}: no Atoms section")
    style = secs["Atoms"]["comment"]
    if style and style != "sphere":
        raise ValueError(f"{path}: Atoms section is '# {style}', need atom_style sphere")
    rows = secs["Atoms"]["rows"]
    if len(rows) != n_atoms:
        raise ValueError(f"{path}: header says {n_atoms} atoms, Atoms section has {len(rows)}")
    if any(len(r) not in (7, 10) for r in rows):
        raise ValueError(f"{path}: sphere Atoms rows need 7 (or 10 with image flags) columns")
    ids = np.array([int(r[0]) for r in rows])
    diam = np.array([float(r[2]) for r in rows])
    dens = np.array([float(r[3]) for r in rows])
    pos = np.array([[float(r[4]), float(r[5])] for r in rows])
    vel = np.zeros((n_atoms, 2))
    spin = np.zeros(n_atoms)
    if "Velocities" in secs:
        vrows = secs["Velocities"]["rows"]
        if len(vrows) != n_atoms or any(len(r) != 7 for r in vrows):
            raise ValueError(f"{path}: Velocities needs {n_atoms} rows 'id vx vy vz wx wy wz'")
        idx = {i: k for k, i in enumerate(ids)}
        for r in vrows:
            k = idx.get(int(r[0]))
            if k is None:
                raise ValueError(f"{path}: Velocities names atom {r[0]} missing from Atoms")
            vel[k] = float(r[1]), float(r[2])
            spin[k] = float(r[6])
    order = np.argsort(ids)
    return BedState(pos[order], vel[order], spin[order], diam[order] / 2.0, ids=ids[order],
                    density=dens[order])


def read_state_csv(path) -> BedState:
    """The initial-state CSV of ``shared/lammps/gen_init.py``
    (``id,x_m,y_m,diameter_m,mass_kg,vx_mps,vy_mps``; optional ``omega_radps``)
    as a :class:`BedState` (density from mass and diameter, spheres)."""
    path = pathlib.Path(path)
    if not path.exists():
        raise FileNotFoundError(f"no CSV file {path}")
    df = pd.read_csv(path)
    need = ["id", "x_m", "y_m", "diameter_m"]
    missing = [c for c in need if c not in df]
    if missing:
        raise ValueError(f"{path}: missing columns {missing}; need {need} (+ vx_mps, vy_mps, "
                         "mass_kg, omega_radps optional)")
    df = df.sort_values("id")
    n = len(df)
    d = df["diameter_m"].to_numpy(float)
    vel = np.stack([df["vx_mps"].to_numpy(float) if "vx_mps" in df else np.zeros(n),
                    df["vy_mps"].to_numpy(float) if "vy_mps" in df else np.zeros(n)], axis=1)
    spin = df["omega_radps"].to_numpy(float) if "omega_radps" in df else np.zeros(n)
    dens = (df["mass_kg"].to_numpy(float) / (4.0 / 3.0 * math.pi * (0.5 * d) ** 3)
            if "mass_kg" in df else None)
    return BedState(df[["x_m", "y_m"]].to_numpy(float), vel, spin, d / 2.0,
                    ids=df["id"].to_numpy(np.int64), density=dens)
