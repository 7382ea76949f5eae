"""The engine's state as named bundles of plain arrays (jax-md style), passed
to the compiled kernels of :mod:`dem._engine.neighbors` and :mod:`dem._engine.integrate`.

Numba compiles and caches functions over ``NamedTuple`` s of arrays (a
jitclass would not cache), so every kernel takes a few bundles instead of
dozens of positional arrays, and adding a per-particle array touches one
place: its bundle, and the constructor :func:`particles`.

Bundles
-------
``Particles``
    Per-particle state: positions, velocities (leap-frog: at half steps),
    the velocities predicted to the next force time (``v_eval``, ``w_eval``),
    spins, radii, masses, moments of inertia.
``Neighbours``
    The Verlet pair list in CSR form with one tangential-history slot per
    pair, each particle's candidate walls with their history, the positions
    and wall offset at the last build, and the split of the particle rows
    into per-thread chunks of equal work (index ranges or strips), with the
    particles that two chunks share (:func:`dem._engine.neighbors.split_work`),
    and the force pass's traversal of it: the pairs as a flat uint32 list and
    each chunk's runs of consecutive rows
    (:func:`dem._engine.neighbors.pair_traversal`).
``Forces``
    Per-thread accumulation buffers (thread ``c`` writes only row ``c``):
    forces, torques, the force on each wall, and per-thread contact counts.
``WallArrays``
    The walls' end points in the container frame and their kind.
``Model``
    Every constant of a run: contact laws (``ContactLaw`` for pairs and
    walls), gravity, drive, box, skin, time step, overlap limits, domain.
``Stats``
    Counters accumulated by the kernels (1-element arrays, updated in place).

``friction`` is not a bundle field but a kernel argument: a ``Friction``
(the torque buffers, ``(T, N)``) for a frictional scene; for a frictionless
one a ``Friction`` with a ``(T, 0)`` buffer (:func:`frictionless`), on which
the kernels skip every tangential-spring, spin and torque statement at run
time. (Until issue 28 a frictionless scene passed ``None``, which made numba
compile a second specialisation of every kernel: 0.97-1.12x the speed, twice
the compile.)
"""
from __future__ import annotations

import enum
from typing import NamedTuple

import numpy as np

__all__ = ["Particles", "Neighbours", "Forces", "Friction", "WallArrays", "ContactLaw",
           "Model", "Stats", "Status", "particles", "forces", "frictionless", "stats", "LEAPFROG", "VERLET"]

LEAPFROG = 0
VERLET = 1


class Status(enum.IntEnum):
    """How a kernel call ended."""

    OK = 0
    NOT_FINITE = 1      # a position or velocity is not finite
    OVERLAP = 2         # an overlap above Model.blowup_overlap radii
    ESCAPED = 3         # a particle left the domain (Model.y_low .. y_high, |x| bounds)

    @property
    def message(self) -> str:
        return {0: "ok", 1: "non-finite position or velocity", 2: "runaway overlap",
                3: "particle left the domain"}[int(self)]


class Particles(NamedTuple):
    pos: np.ndarray       # (N, 2) centres [m], lab frame
    vel: np.ndarray       # (N, 2) [m/s]
    v_eval: np.ndarray    # (N, 2) velocity predicted to the next force evaluation
    omega: np.ndarray     # (N,) spins [rad/s] (stay 0 in a frictionless scene)
    w_eval: np.ndarray    # (N,) spin predicted to the next force evaluation
    radius: np.ndarray    # (N,) [m]
    mass: np.ndarray      # (N,) [kg]
    inertia: np.ndarray   # (N,) [kg m^2]


class Neighbours(NamedTuple):
    start: np.ndarray        # (N+1,) CSR rows of the half pair list (partners j > i)
    partner: np.ndarray      # (P,) partners, sorted within each row
    hist: np.ndarray         # (P,) tangential spring of each pair [m]
    wstart: np.ndarray       # (N+1,) CSR rows of each particle's candidate walls
    wlist: np.ndarray        # candidate wall indices
    wall_hist: np.ndarray    # (N, W) tangential spring of particle i on wall w [m]
    wall_touch: np.ndarray   # (N, W) uint8: particle i touched wall w in the last step
    pos_built: np.ndarray    # (N, 2) positions at the last build
    offset_built: np.ndarray  # (2,) container offset at the last build
    chunks: np.ndarray       # (T+1,) bounds in ``rows`` of the per-thread chunks
    rows: np.ndarray         # (N,) the rows of chunk c at chunks[c]:chunks[c+1], ascending
    shared: np.ndarray       # (N,) uint8: a row of another chunk has this particle as partner
    shared_list: np.ndarray  # the shared particles, ascending (forces from several buffers)
    pair_i: np.ndarray       # (P,) uint32: row of pair k (the sweep's flat COO pair list)
    pair_j: np.ndarray       # (P,) uint32: partner of pair k (= partner, unsigned)
    segments: np.ndarray     # (S, 2) runs [lo, hi) of consecutive rows, chunk by chunk
    seg_chunks: np.ndarray   # (T+1,) bounds in ``segments`` of the per-thread chunks


class Forces(NamedTuple):
    force: np.ndarray        # (T, N, 2) per-thread contact forces [N]
    wall_force: np.ndarray   # (T, W, 2) per-thread force on each wall (by the particles)
    counts: np.ndarray       # (T, 4) per thread: contacts, contacts above warn_overlap,
                             # max overlap ratio, max speed^2 of the particles it integrated
    wall_counts: np.ndarray  # (T, W, 2) per thread: particles touching wall w, collisions begun
    total_wall_force: np.ndarray  # (W, 2) force on each wall in the last step
    wall_contacts: np.ndarray     # (W,) particles touching each wall in the last step
    wall_collisions: np.ndarray   # (W,) collisions begun on each wall since the last reset


class Friction(NamedTuple):
    torque: np.ndarray       # (T, N) per-thread torques [N m]; (T, 0): frictionless scene


class WallArrays(NamedTuple):
    a: np.ndarray            # (W, 2) end points in the container frame [m]
    b: np.ndarray
    kind: np.ndarray         # (W,) SEGMENT (0) or LINE (1)


class ContactLaw(NamedTuple):
    kn: float                # normal spring (2.4) [N/m]
    nu: float                # normal dashpot (2.4) [N s/m]
    ks: float                # tangential spring (2.6) [N/m]
    mu: float                # Coulomb coefficient (2.8)


class Model(NamedTuple):
    pair: ContactLaw
    wall: ContactLaw
    gravity: tuple           # (gx, gy) [m/s^2]
    drive: tuple             # (a_v, a_h, omega): y_b = a_v sin(omega t), x_b = a_h sin(omega t)
    periodic: bool
    box_w: float             # lateral period [m]
    skin: float              # Verlet skin [m]
    dt: float                # time step [s]
    warn_overlap: float      # overlap counted as large, in radii (thesis: 0.03)
    blowup_overlap: float    # overlap that stops the run, in radii
    y_low: float             # domain below the base [m] (relative to the base)
    y_high: float            # domain top [m]


class Stats(NamedTuple):
    rebuilds: np.ndarray        # int64[1] neighbour-list builds
    large_overlaps: np.ndarray  # int64[1] contact-steps above warn_overlap
    max_overlap: np.ndarray     # float64[1] largest overlap ratio seen
    contacts: np.ndarray        # int64[1] contacts in the last step
    steps: np.ndarray           # int64[1] steps taken


def particles(pos, vel, omega, radius, mass, inertia) -> Particles:
    """A ``Particles`` bundle (copies; predicted velocities = current)."""
    pos = np.array(pos, dtype=float)
    vel = np.array(vel, dtype=float)
    omega = np.array(omega, dtype=float)
    return Particles(pos, vel, vel.copy(), omega, omega.copy(), np.array(radius, dtype=float),
                     np.array(mass, dtype=float), np.array(inertia, dtype=float))


def forces(threads: int, n: int, n_walls: int) -> Forces:
    """Zeroed per-thread buffers for ``threads`` threads."""
    return Forces(np.zeros((threads, n, 2)), np.zeros((threads, n_walls, 2)),
                  np.zeros((threads, 4)), np.zeros((threads, n_walls, 2), np.int64),
                  np.zeros((n_walls, 2)), np.zeros(n_walls, np.int64),
                  np.zeros(n_walls, np.int64))


def frictionless(threads: int = 1) -> Friction:
    """The ``friction`` kernel argument of a frictionless scene: no torque
    columns, so the kernels skip the springs, spins and torques."""
    return Friction(np.zeros((threads, 0)))


def stats() -> Stats:
    """Zeroed counters."""
    return Stats(np.zeros(1, np.int64), np.zeros(1, np.int64), np.zeros(1), np.zeros(1, np.int64),
                 np.zeros(1, np.int64))
