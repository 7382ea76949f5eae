"""The vibrated wedge hopper (thesis ch. 8): filling, recycling of discharged
particles, and the discharge measures set against the effective-gravity
model of :mod:`bounceball.hopper` (eqs 8.1-8.6).

Geometry
--------
A hopper scene is a :class:`dem.Scene` with ``hopper_angle_deg`` (theta_w,
from the vertical centre line) set; ``width`` is then the exit width W_e and
the walls come from :func:`dem.geometry.hopper_walls`. Container frame: the
exit plane is y = 0, the exit centre at x_c (:func:`exit_centre`), the walls'
tops at x = 0 and x = :func:`hopper_width`. Presets: ``table_8_1`` (open,
45 deg, W_e = 10 d, N = 5000: fill height h0/W_e = 6.5) and ``table_8_2``
(closed, 25 deg, W_e = 25 d, N = 513).

Filling (:func:`fill_hopper`): the particles are placed on a seeded grid in
the wedge, poured (they fall onto the closed exit and come to rest for
``settle_time``), then the exit opens and the run starts from the settled
bed at rest relative to the hopper.

Recycling (ch. 8.2, :class:`Discharge`): a particle more than W_e below the
exit plane is counted as discharged, with the time and drive phase at which it
last crossed the exit plane downwards, and re-placed just above the free
surface at rest (zero velocity, as in the thesis). With ``recycle=False``
it is parked instead (at rest, in rows far below the exit, out of the run).

Measures
--------
The rates and fits (:func:`discharge_rate`, :func:`rate_ratio`,
:func:`phase_rate`, :func:`effective_gravity`, :func:`beverloo_fit`,
:func:`fit_impact_duration`, ...) live in :mod:`dem.analysis.discharge` and
are importable from here too. Pictures: :mod:`dem.plot.hopper`.

- :func:`dem.convection.wall_shear_by_phase` (the one wall shear by phase,
  for boxes and hoppers): with ``walls=sim.walls`` the shear of the inclined
  walls on the bed up the slope and the wall collisions per phase bin (the
  ch. 5 mechanism behind fig 8.3).

Units: SI; rates in particles per second (and kg/s where masses are given).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from bounceball.validation import check_bool, check_int, check_real

from .constants import TWO_PI

from .scene import Scene
from .simulation import Simulation
from .analysis.discharge import (BeverlooFit, Rate, beverloo_fit, clogged, discharge_rate,
                                 effective_gravity, fit_impact_duration, model_phase_rate,
                                 model_residuals, phase_rate, rate_ratio)

__all__ = ["exit_centre", "hopper_width", "particles_for_fill", "clogged", "pour", "fill_hopper",
           "fill_height", "Discharge", "ExitLedger", "SurfaceInserter", "Parking",
           "DischargeRun", "run_discharge", "Rate", "discharge_rate", "rate_ratio",
           "phase_rate", "effective_gravity", "model_phase_rate", "BeverlooFit", "beverloo_fit",
           "fit_impact_duration", "model_residuals", "convection_grid",
           "wall_and_centre_flow", "velocity_amplitude", "wall_contacts", "bed_at_phases",
           "landing_order", "landing_summary"]



# --------------------------------------------------------------------------- geometry
def _check_hopper_scene(scene) -> Scene:
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")
    if not scene.is_hopper:
        raise ValueError(f"scene must be a hopper (hopper_angle_deg set, e.g. "
                         f"Scene.preset('table_8_1')), got {scene.name!r} without hopper_angle_deg")
    return scene


def _angle(scene: Scene) -> float:
    """theta_w [deg] of a hopper scene."""
    if scene.hopper_angle_deg is None:
        raise ValueError("scene must be a hopper (hopper_angle_deg set)")
    return float(scene.hopper_angle_deg)


def _check_sim(sim) -> Simulation:
    if not isinstance(sim, Simulation):
        raise TypeError(f"sim must be a dem.Simulation, got {type(sim).__name__}")
    _check_hopper_scene(sim.scene)
    return sim


def hopper_width(scene: Scene) -> float:
    """Width [m] between the tops of the hopper's walls."""
    sc = _check_hopper_scene(scene)
    return sc.width + 2.0 * sc.hopper_height * math.tan(math.radians(_angle(sc)))


def exit_centre(scene: Scene) -> float:
    """x [m] of the exit's centre in the container frame."""
    return 0.5 * hopper_width(scene)


def velocity_amplitude(scene: Scene) -> float:
    """Dimensionless vibration velocity ``a w / sqrt(g d)`` (fig 8.2; d the mean diameter)."""
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")
    w = TWO_PI * scene.frequency
    return scene.amplitude * w / math.sqrt(scene.gravity * scene.d_mean) \
        if scene.gravity > 0 else math.inf


def particles_for_fill(scene: Scene, fill_height: float) -> int:
    """Number of particles that fill the scene's wedge to ``fill_height`` h0
    [m] above the exit: the inverse of :meth:`Scene.hopper_fill_height`
    (``N = phi (W_e h0 + h0^2 tan theta_w) / <pi d^2 / 4>``, packing
    :data:`dem.scene.HOPPER_PACKING`), rounded to the nearest integer >= 1."""
    from .scene import HOPPER_PACKING
    sc = _check_hopper_scene(scene)
    h = check_real("fill_height", fill_height, low=0.0, low_open=True, high=1e3)
    d2 = (sc.d_max ** 3 - sc.d_min ** 3) / (3 * (sc.d_max - sc.d_min)) \
        if sc.d_max > sc.d_min else sc.d_min ** 2
    area = sc.width * h + h * h * math.tan(math.radians(_angle(sc)))
    return max(1, int(round(area * HOPPER_PACKING / (math.pi * d2 / 4.0))))




def fill_height(sim: Simulation) -> float:
    """Free-surface height h0 [m] above the exit plane: the median over
    columns one d_max wide (across the wedge at the bed's top) of the
    highest particle top in each column, of the particles above the exit."""
    sim = _check_sim(sim)
    sc = sim.scene
    p = sim.positions - sim.base_offset
    r = sim.radii
    inside = p[:, 1] > 0.0
    if not np.any(inside):
        return 0.0
    p, r = p[inside], r[inside]
    top = p[:, 1] + r
    col = np.floor(p[:, 0] / sc.d_max).astype(np.int64)
    tops = pd.Series(top).groupby(col).max()
    # columns fully inside the bed: drop the outermost two columns on each side
    if len(tops) > 6:
        tops = tops.iloc[2:-2]
    return float(np.median(tops.to_numpy()))


def pour(scene: Scene, *, threads: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Pour the scene's particles into the hopper with the exit closed: the
    seeded grid in the wedge falls and settles for ``scene.settle_time``
    without vibration. Returns ``(positions, diameters)`` of the settled bed
    for :func:`fill_hopper`, with x measured from the exit's centre line and
    y above the exit plane (so the bed fits any scene with the same
    particles, exit and angle: the drive and wall height may differ)."""
    sc = _check_hopper_scene(scene)
    sim = Simulation(sc.replace(exit_closed=True), 20, threads)
    sim.settle()
    pos = np.array(sim.positions)
    pos[:, 0] -= exit_centre(sc)
    return pos, 2.0 * np.array(sim.radii)


def fill_hopper(scene: Scene, *, samples_per_cycle: int = 20, threads: int | None = None,
                bed: tuple | None = None, sort_every: int = 0) -> Simulation:
    """A hopper simulation started from a poured, settled bed.

    The particles are poured onto the closed exit (:func:`pour`, or ``bed``
    from an earlier :func:`pour` of a scene with the same particles, exit and
    angle); the run then starts from that bed (positions, diameters; no
    contact history) at rest relative to the hopper, whose velocity at t = 0
    is ``a w``, with the exit open unless ``scene.exit_closed``.

    Parameters
    ----------
    scene : Scene
        A hopper scene (``hopper_angle_deg`` set).
    samples_per_cycle, threads, sort_every : as for :class:`Simulation`
        (recycling moves particles from the exit to the top of the bed, so a
        long discharge scatters the numbering fastest of all scenes:
        ``sort_every=1000`` keeps it in spatial order).
    bed : (positions (N, 2), diameters (N,)), optional
        A poured bed from :func:`pour` (x from the exit's centre line).

    Returns
    -------
    Simulation
        Settled (``settled = True``), at t = 0.
    """
    sc = _check_hopper_scene(scene)
    check_int("sort_every", sort_every, 0)
    if bed is None:
        bed = pour(sc, threads=threads)
    if not isinstance(bed, tuple) or len(bed) != 2:
        raise ValueError("bed must be a (positions, diameters) pair from dem.hopper.pour")
    pos = np.array(bed[0], dtype=float)
    if pos.shape != (sc.n_particles, 2):
        raise ValueError(f"bed positions must have shape {(sc.n_particles, 2)} (the scene's "
                         f"n_particles), got {pos.shape}")
    pos[:, 0] += exit_centre(sc)
    a = sc.amplitude
    w = TWO_PI * sc.frequency
    vel = np.zeros((sc.n_particles, 2))
    vel[:, 1] = a * w
    return Simulation.from_state(sc, pos, vel, None, bed[1], samples_per_cycle=samples_per_cycle,
                                 threads=threads, sort_every=sort_every)


# --------------------------------------------------------------------------- recycling
class ExitLedger:
    """The exits of a hopper: which particles left, when, at which phase.

    A particle is *discharged* when its centre is more than ``depth`` (W_e)
    below the exit plane (container frame) at a sample. Its exit time is the
    last downward crossing of the exit plane (linear interpolation between the
    two samples around it; the sample time if it was below at the first
    sample). Testable without a simulation: :meth:`update` takes heights.
    """

    ROW_COLUMNS = ("time", "phase", "cycle", "particle", "mass", "sample_time")
    INVENTORY_COLUMNS = ("time", "in_hopper", "below", "parked")

    def __init__(self):
        self.started = False
        self.prev_y = np.zeros(0)
        self.prev_t = 0.0
        self.cross = np.zeros(0)
        self.rows: list = []
        self.inventory_rows: list = []
        self.exit_count = np.zeros(0, np.int64)

    def start(self, t: float, y: np.ndarray) -> None:
        """The first sample: heights ``y`` above the exit plane at time ``t``."""
        n = y.shape[0]
        self.started = True
        self.prev_y = y.copy()
        self.prev_t = t
        self.cross = np.full(n, np.nan)
        self.exit_count = np.zeros(n, np.int64)

    def update(self, t: float, y: np.ndarray, depth: float, frequency: float, masses,
               excluded: np.ndarray) -> np.ndarray:
        """Record the crossings of the exit plane since the last sample and the
        particles now ``depth`` below it (not ``excluded``); returns their indices."""
        prev = self.prev_y
        down = (prev >= 0.0) & (y < 0.0)
        if np.any(down):
            frac = prev[down] / (prev[down] - y[down])
            self.cross[down] = self.prev_t + frac * (t - self.prev_t)
        up = (prev < 0.0) & (y >= 0.0)
        self.cross[up] = np.nan
        gone = np.flatnonzero((y < -depth) & ~excluded)
        if gone.size:
            times = np.where(np.isnan(self.cross[gone]), t, self.cross[gone])
            w = TWO_PI * frequency
            for i, te in zip(gone, times, strict=True):
                self.rows.append((te, (w * te) % TWO_PI, te * frequency, int(i),
                                  float(masses[i]), t))
            self.exit_count[gone] += 1
            self.cross[gone] = np.nan
        return gone

    def close_sample(self, t: float, y: np.ndarray, parked: np.ndarray) -> None:
        """Heights after the sample's moves; one inventory row."""
        self.prev_y = y.copy()
        self.prev_t = t
        self.inventory_rows.append((t, int(np.sum((y >= 0) & ~parked)),
                                    int(np.sum((y < 0) & ~parked)), int(parked.sum())))

    @property
    def exits(self) -> pd.DataFrame:
        return pd.DataFrame(self.rows, columns=list(self.ROW_COLUMNS))

    @property
    def inventory(self) -> pd.DataFrame:
        return pd.DataFrame(self.inventory_rows, columns=list(self.INVENTORY_COLUMNS))

    def pending(self, frequency: float, masses, parked: np.ndarray) -> pd.DataFrame:
        """Crossings of the exit plane not yet counted (see :meth:`Discharge.pending`)."""
        cols = list(self.ROW_COLUMNS)
        if not self.started:
            return pd.DataFrame({c: np.zeros(0, np.int64 if c == "particle" else float)
                                 for c in cols})
        idx = np.flatnonzero(np.isfinite(self.cross) & ~parked)
        te = self.cross[idx]
        return pd.DataFrame({"time": te, "phase": (TWO_PI * frequency * te) % TWO_PI,
                             "cycle": te * frequency, "particle": idx.astype(np.int64),
                             "mass": np.array(masses)[idx], "sample_time": np.nan})


class SurfaceInserter:
    """Re-places discharged particles just above the free surface, at rest
    (thesis ch. 8.2): at a seeded random x across the wedge, on top of the
    highest particle under it (in the bed or still falling through the exit)."""

    def __init__(self, seed: int = 0):
        self.seed = check_int("seed", seed, 0)
        self.rng = np.random.default_rng(self.seed)
        #: largest overlap [m] of a re-placed particle with the bed (0 by construction)
        self.max_placement_overlap = 0.0

    def positions(self, scene: Scene, pos: np.ndarray, radii: np.ndarray, idx: np.ndarray,
                  parked: np.ndarray) -> np.ndarray:
        """New container-frame centres for the particles ``idx`` of a bed at ``pos``."""
        sc = scene
        r = radii
        xc = exit_centre(sc)
        th = math.radians(_angle(sc))
        tan, sin, cos = math.tan(th), math.sin(th), math.cos(th)
        # every particle still in the run, including those falling through the exit
        # (below the exit plane but not yet W_e below it): a column left empty by
        # the discharge puts the re-placed particle at the exit plane, right on top
        # of them
        keep = np.ones(sc.n_particles, bool)
        keep[idx] = False
        keep &= ~parked
        px, py, pr = pos[keep, 0], pos[keep, 1], r[keep]
        new = np.empty((idx.size, 2))
        for k, i in enumerate(idx):
            ri = r[i]
            h_top = float(np.max(py + pr)) if py.size else 0.0
            half = 0.5 * sc.width + h_top * tan - ri / cos - 0.01 * ri
            half = max(half, 0.0)
            x = xc + self.rng.uniform(-half, half)
            dx = px - x
            near = np.abs(dx) < pr + ri
            yy = ri
            if np.any(near):
                yy = max(yy, float(np.max(py[near] + np.sqrt((pr[near] + ri) ** 2 - dx[near] ** 2))))
            beyond = abs(x - xc) - 0.5 * sc.width
            if beyond > 0 and sin > 0:
                yy = max(yy, beyond / tan + ri / sin)
            yy += 0.02 * ri
            new[k] = (x, yy)
            if px.size:
                gap = np.hypot(px - x, py - yy) - (pr + ri)
                self.max_placement_overlap = max(self.max_placement_overlap,
                                                 float(max(0.0, -gap.min())))
            px, py, pr = np.append(px, x), np.append(py, yy), np.append(pr, ri)
        return new


class Parking:
    """Holds discharged particles at rest in rows far below the exit, out of the
    run (``Discharge(recycle=False)``): parked particles are never counted again."""

    def __init__(self):
        self.parked = np.zeros(0, bool)
        self._park_pos: np.ndarray | None = None

    def start(self, n: int) -> None:
        self.parked = np.zeros(n, bool)

    def park(self, idx: np.ndarray) -> None:
        self.parked[idx] = True

    def slots(self, scene: Scene) -> np.ndarray:
        """The parking position [m, container frame] of every particle."""
        if self._park_pos is None:
            sc = scene
            width = hopper_width(sc)
            step = 1.5 * sc.d_max
            per_row = max(1, int(width / step))
            j = np.arange(sc.n_particles)
            top = -(3.0 * sc.width + 2.0 * sc.amplitude)
            self._park_pos = np.stack([(j % per_row + 0.5) * step, top - (j // per_row) * step],
                                      axis=1)
        return self._park_pos

    def hold(self, sim: Simulation) -> None:
        """Put every parked particle back at its slot, at rest."""
        idx = np.flatnonzero(self.parked)
        sim.relocate(idx, self.slots(sim.scene)[idx])


class Discharge:
    """Observer counting the particles that leave the hopper and recycling
    (or parking) them; pass it in ``Simulation.run(observers=[...])``.

    It joins three parts: an :class:`ExitLedger` (a particle is *discharged*
    when its centre is more than W_e below the exit plane at a sample; its exit
    time is the last downward crossing of the exit plane), a
    :class:`SurfaceInserter` (``recycle=True``, ch. 8.2: re-placed just above
    the free surface at rest, at a seeded random x across the wedge) and a
    :class:`Parking` (``recycle=False``: held at rest far below the exit at
    every sample and never counted again).

    Parameters
    ----------
    recycle : bool
        Recycle (default) or park.
    seed : int
        Seed of the x positions of recycled particles.

    Attributes
    ----------
    exits : pandas.DataFrame
        One row per discharge: ``time`` [s], ``phase`` [rad, in [0, 2 pi)],
        ``cycle`` (time f), ``particle`` (index), ``mass`` [kg],
        ``sample_time`` [s] (when it was found below W_e).
    inventory : pandas.DataFrame
        Per sample: ``time``, ``in_hopper`` (centres above the exit plane),
        ``below`` (between the exit plane and W_e below it), ``parked``.

    Notes
    -----
    Checkpoints: :meth:`state_dict` / :meth:`load_state_dict` carry the whole
    state (exit table, inventory, last positions and crossing times, parked
    flags, the random generator), so a run checkpointed with the counter among
    its observers (``sim.run(..., observers=[counter, dem.Checkpoint(ck)])``) and
    resumed with a fresh one (``Simulation.resume(ck, sim.scene,
    observers=[Discharge(seed=s)])``; ``sim.scene`` is the scene of
    :func:`fill_hopper`'s simulation, with ``settle_time = 0``) continues bit
    for bit, counts included.
    """

    def __init__(self, *, recycle: bool = True, seed: int = 0):
        self.recycle = check_bool("recycle", recycle)
        self.ledger = ExitLedger()
        self.inserter = SurfaceInserter(seed)
        self.parking = Parking()
        self.seed = self.inserter.seed

    # views kept for readers of the counter's state
    @property
    def exit_count(self) -> np.ndarray:
        """Exits per particle."""
        return self.ledger.exit_count

    @property
    def max_placement_overlap(self) -> float:
        """Largest overlap [m] of a re-placed particle with the bed (0 by construction)."""
        return self.inserter.max_placement_overlap

    @property
    def _rng(self) -> np.random.Generator:
        return self.inserter.rng

    @property
    def _parked(self) -> np.ndarray:
        return self.parking.parked

    @property
    def _inv(self) -> list:
        return self.ledger.inventory_rows

    # -- checkpoints
    _ROW_COLUMNS = len(ExitLedger.ROW_COLUMNS)              # time, phase, cycle, particle, mass, sample_time
    _INV_COLUMNS = len(ExitLedger.INVENTORY_COLUMNS)        # time, in_hopper, below, parked

    def state_dict(self) -> dict:
        """The counter's state as numpy arrays (for
        :meth:`dem.Simulation.save_checkpoint`): settings, exit table and
        inventory, last sample's heights and time, pending crossing times,
        parked flags, exits per particle and the generator of recycled x."""
        lg = self.ledger
        return dict(
            recycle=np.array(self.recycle), seed=np.array(self.seed),
            started=np.array(lg.started), prev_t=np.array(float(lg.prev_t)),
            prev_y=np.array(lg.prev_y, float), cross=np.array(lg.cross, float),
            parked=np.array(self.parking.parked, bool),
            exit_count=np.array(lg.exit_count, np.int64),
            rows=np.array(lg.rows, float).reshape(-1, self._ROW_COLUMNS),
            inventory=np.array(lg.inventory_rows, float).reshape(-1, self._INV_COLUMNS),
            max_placement_overlap=np.array(float(self.inserter.max_placement_overlap)),
            rng=np.array(json.dumps(self.inserter.rng.bit_generator.state)))

    def load_state_dict(self, state) -> None:
        """Take back a :meth:`state_dict` (from :meth:`dem.Simulation.resume`).
        The counter must have been made with the same ``recycle`` and ``seed``;
        an incomplete or inconsistent state raises ``ValueError``."""
        keys = ("recycle", "seed", "started", "prev_t", "prev_y", "cross", "parked",
                "exit_count", "rows", "inventory", "max_placement_overlap", "rng")
        missing = [k for k in keys if k not in state]
        if missing:
            raise ValueError(f"Discharge state lacks {missing}")
        st = {k: np.asarray(state[k]) for k in keys}
        if bool(st["recycle"]) != self.recycle:
            raise ValueError(f"recycle = {self.recycle} differs from the saved counter's "
                             f"{bool(st['recycle'])}")
        if int(st["seed"]) != self.seed:
            raise ValueError(f"seed = {self.seed} differs from the saved counter's "
                             f"{int(st['seed'])}")
        n = st["prev_y"].shape[0] if st["prev_y"].ndim == 1 else -1
        rows, inv = st["rows"], st["inventory"]
        if n < 0 or any(st[k].shape != (n,) for k in ("cross", "parked", "exit_count")) \
                or rows.ndim != 2 or rows.shape[1] != self._ROW_COLUMNS \
                or inv.ndim != 2 or inv.shape[1] != self._INV_COLUMNS \
                or int(st["exit_count"].sum()) != rows.shape[0]:
            raise ValueError("Discharge state is inconsistent (array shapes, or exits per "
                             "particle against the exit table)")
        for k in ("prev_y", "rows", "inventory"):
            if not np.all(np.isfinite(st[k])):
                raise ValueError(f"Discharge state {k} holds non-finite values")
        try:
            rng_state = json.loads(str(st["rng"]))
            rng = np.random.default_rng(self.seed)
            rng.bit_generator.state = rng_state
        except (ValueError, TypeError, KeyError) as exc:
            raise ValueError(f"Discharge state rng is not a generator state: {exc}") from None
        self.inserter.rng = rng
        lg = self.ledger
        lg.started = bool(st["started"])
        lg.prev_t = float(st["prev_t"])
        lg.prev_y = st["prev_y"].astype(float).copy()
        lg.cross = st["cross"].astype(float).copy()
        self.parking.parked = st["parked"].astype(bool).copy()
        lg.exit_count = st["exit_count"].astype(np.int64).copy()
        lg.rows = [(float(r[0]), float(r[1]), float(r[2]), int(r[3]), float(r[4]),
                    float(r[5])) for r in rows]
        lg.inventory_rows = [(float(r[0]), int(r[1]), int(r[2]), int(r[3])) for r in inv]
        self.inserter.max_placement_overlap = float(st["max_placement_overlap"])

    # -- observer
    def __call__(self, sim: Simulation) -> None:
        sc = sim.scene
        if sc.exit_closed:
            raise ValueError("sim must have an open exit for Discharge (exit_closed is True)")
        n = sc.n_particles
        lg = self.ledger
        if lg.started and lg.prev_y.shape != (n,):
            raise ValueError(f"this Discharge counted {lg.prev_y.shape[0]} particles, the "
                             f"simulation has n_particles = {n}: use a fresh counter")
        t = sim.time
        off = sim.base_offset
        y = sim.positions[:, 1] - off[1]
        if not lg.started:
            lg.start(t, y)
            self.parking.start(n)
        gone = lg.update(t, y, sc.width, sc.frequency, sim.masses, self.parking.parked)
        if gone.size:
            if self.recycle:
                new = self.inserter.positions(sc, np.array(sim.positions) - off,
                                              np.array(sim.radii), gone, self.parking.parked)
                sim.relocate(gone, new + off)
            else:
                self.parking.park(gone)
        if not self.recycle and np.any(self.parking.parked):
            self.parking.hold(sim)
        lg.close_sample(t, sim.positions[:, 1] - sim.base_offset[1], self.parking.parked)

    # -- results
    @property
    def exits(self) -> pd.DataFrame:
        return self.ledger.exits

    @property
    def inventory(self) -> pd.DataFrame:
        return self.ledger.inventory

    def pending(self, sim: Simulation) -> pd.DataFrame:
        """The particles that have crossed the exit plane downwards but were
        not yet W_e below it at the last sample, so not yet in :attr:`exits`
        (each is counted a few hundredths of a second later, at its fall below
        W_e): the columns of :attr:`exits`, ``sample_time`` NaN. A rate over a
        window that ends with the run needs them: without them the last
        0.04 s or so of crossings are missing (in a 1-cycle block at 20 Hz,
        about 40 % of its exits)."""
        if not (hasattr(sim, "scene") and hasattr(sim, "masses")):
            raise TypeError(f"sim must be the dem.Simulation this counter observed, got "
                            f"{type(sim).__name__}")
        return self.ledger.pending(sim.scene.frequency, sim.masses, self.parking.parked)


@dataclass
class DischargeRun:
    """What :func:`run_discharge` returns.

    Attributes
    ----------
    scene : the scene run (its ``gamma`` and ``frequency``)
    exits, inventory : from :class:`Discharge`
    pending : :meth:`Discharge.pending` at the end (crossed, not yet counted)
    crossings : (property) ``exits`` and ``pending`` together: every downward
        crossing of the exit plane in the run, the table the rates come from
    rate : :class:`Rate` of ``crossings`` over the measured window (after
        ``transient_cycles``, up to the end of the run)
    start, stop : the window [s]
    fill_height : h0 [m] of the settled bed before the exit opened
    probes : the run's probe table
    seconds : wall time of the run
    """

    scene: Scene
    exits: pd.DataFrame
    inventory: pd.DataFrame
    rate: "Rate"
    start: float
    stop: float
    fill_height: float
    probes: pd.DataFrame
    seconds: float
    flags: list = field(default_factory=list)
    pending: pd.DataFrame | None = None

    @property
    def crossings(self) -> pd.DataFrame:
        return _join_crossings(self.exits, self.pending)


def _join_crossings(exits: pd.DataFrame, pending: pd.DataFrame | None) -> pd.DataFrame:
    """The counted exits and the still-falling crossings in one table."""
    if pending is None or len(pending) == 0:
        return exits.copy()
    if len(exits) == 0:
        return pending.copy()
    return pd.DataFrame({c: np.concatenate([exits[c].to_numpy(), pending[c].to_numpy()])
                         for c in exits.columns})


def run_discharge(scene: Scene, *, cycles: float, transient_cycles: float = 2.0,
                  recycle: bool = True, samples_per_cycle: int = 20,
                  threads: int | None = None, block_cycles: int = 1,
                  observers=(), bed: tuple | None = None,
                  sort_every: int = 0) -> DischargeRun:
    """Fill the hopper (:func:`fill_hopper`), open it and run ``cycles``
    drive cycles with a :class:`Discharge` observer; the rate is measured
    after ``transient_cycles`` (the start-up of the flow) to the end of the
    run, from the crossings of the exit plane (the counted exits and those
    still falling at the end, :meth:`Discharge.pending`).

    ``gamma = 0`` gives the non-vibrated D0 (cycles still count periods of
    ``scene.frequency``). ``block_cycles``: cycles per block of the rate's
    error (:func:`discharge_rate`). ``observers`` run beside the counter.
    ``bed``: a poured bed from :func:`pour` (shared between runs that differ
    only in the drive). ``sort_every``: as for :func:`fill_hopper`.
    """
    sc = _check_hopper_scene(scene)
    if sc.exit_closed:
        raise ValueError("scene must have an open exit for run_discharge (exit_closed is True)")
    cycles = check_real("cycles", cycles, low=0.0, low_open=True, high=1e7)
    transient_cycles = check_real("transient_cycles", transient_cycles, low=0.0, high=1e7)
    if not transient_cycles < cycles:
        raise ValueError(f"transient_cycles must be < cycles = {cycles!r}, got {transient_cycles!r}")
    check_bool("recycle", recycle)
    check_int("samples_per_cycle", samples_per_cycle, 1)
    block_cycles = check_int("block_cycles", block_cycles, 1)
    window = round(cycles * samples_per_cycle) / samples_per_cycle - transient_cycles
    if block_cycles > 0.5 * window * (1 + 1e-9):     # discharge_rate needs two blocks
        raise ValueError(f"block_cycles must be <= half the measuring window (cycles - "
                         f"transient_cycles) / 2 = {0.5 * window:.6g} cycles, so that the rate's "
                         f"error has at least two blocks; got {block_cycles} (raise cycles or "
                         f"lower transient_cycles)")
    obs = tuple(observers)
    sim = fill_hopper(sc, samples_per_cycle=samples_per_cycle, threads=threads, bed=bed,
                      sort_every=sort_every)
    h0 = fill_height(sim)
    counter = Discharge(recycle=recycle, seed=sc.seed)
    res = sim.run(cycles, progress=False, observers=(counter,) + obs)
    T = 1.0 / sc.frequency
    start, stop = transient_cycles * T, sim.time
    pending = counter.pending(sim)
    cross = _join_crossings(counter.exits, pending)
    rate = discharge_rate(cross["time"].to_numpy(), start, stop, block=block_cycles * T,
                          masses=cross["mass"].to_numpy())
    return DischargeRun(sc, counter.exits, counter.inventory, rate, start, stop, h0,
                        res.probes, res.seconds, res.flags, pending)
























# --------------------------------------------------------------------------- walls, fields
def convection_grid(sim: Simulation, cell_size: float | None = None):
    """A :class:`dem.analysis.fields.Grid` over the hopper (container frame: x from the
    left wall's top, y up from the exit plane, up to the walls' top)."""
    from .analysis.fields import Grid
    sim = _check_sim(sim)
    sc = sim.scene
    return Grid(hopper_width(sc), sc.hopper_height, sc.d_max if cell_size is None else cell_size)


def wall_and_centre_flow(field, scene: Scene, *, band: float | None = None,
                         min_occupancy: float = 0.5) -> dict:
    """Convection of a closed hopper from its long-term velocity field
    (:mod:`dem.analysis.fields`, container frame of :func:`convection_grid`): the
    mean long-term velocity *up the wall* of the cells whose centres lie within
    ``band`` (default 3 d_max) of an inclined wall, and the mean vertical
    long-term velocity of the cells within ``band`` of the centre line (and
    not within ``band`` of a wall), over cells occupied in at least
    ``min_occupancy`` of the cycles. Fig 8.3: up the walls (> 0), down the
    centre (< 0). Values in m/cycle, with the cell counts; ``up_left`` and
    ``up_right`` are the two walls' bands alone (a bed that climbs one wall
    shows as a difference)."""
    sc = _check_hopper_scene(scene)
    for v in ("u", "v", "occupied", "n_cycles"):
        if v not in field:
            raise ValueError(f"field lacks {v!r}: pass a dem.analysis.fields long-term velocity Dataset")
    band = 3.0 * sc.d_max if band is None else check_real("band", band, low=0.0, low_open=True)
    min_occupancy = check_real("min_occupancy", min_occupancy, low=0.0, high=1.0)
    th = math.radians(_angle(sc))
    xc = exit_centre(sc)
    X, Y = np.meshgrid(field["x"].values, field["y"].values)
    u, v = field["u"].values, field["v"].values
    C = max(int(field["n_cycles"]), 1)
    ok = (field["occupied"].values >= min_occupancy * C) & np.isfinite(u) & (Y > 0)
    s = np.abs(X - xc) - 0.5 * sc.width            # horizontal distance beyond the exit edge
    dist = (Y * math.tan(th) - s) * math.cos(th)   # perpendicular distance from the wall
    near = ok & (dist < band) & (dist > 0)
    side = np.sign(X - xc)                         # -1 left, +1 right
    up_wall = side * u * math.sin(th) + v * math.cos(th)
    centre = ok & (np.abs(X - xc) < band) & ~near
    if not near.any() or not centre.any():
        raise ValueError(f"field has no cells occupied in >= {min_occupancy:g} of the cycles "
                         f"within band = {band:g} m of the walls ({int(near.sum())}) or of the "
                         f"centre line ({int(centre.sum())}): is it the field of this scene's "
                         "hopper (dem.hopper.convection_grid)?")
    left, right = near & (side < 0), near & (side > 0)
    return {"up_wall": float(np.mean(up_wall[near])), "wall_cells": int(near.sum()),
            "up_left": float(np.mean(up_wall[left])) if left.any() else math.nan,
            "up_right": float(np.mean(up_wall[right])) if right.any() else math.nan,
            "centre_v": float(np.mean(v[centre])),
            "centre_cells": int(centre.sum()), "band": band}
















# --------------------------------------------------------------------------- fig 8.5
def wall_contacts(bed) -> dict:
    """Which discs touch each wall of a bed (thesis fig 8.5): per wall name a
    boolean array (N,), True where the disc's centre lies closer than its
    radius to the wall (the segment, or the line of a ``line`` wall, moved
    with the container's ``base_offset``).

    Parameters
    ----------
    bed : dem.Simulation, dem.io.BedState, snapshot path or dict
        Any source :func:`dem.io.export.read_snapshot` reads; it must hold
        its walls.
    """
    from .io.export import read_snapshot
    try:
        b = read_snapshot(bed)
    except TypeError as exc:
        raise TypeError(f"bed: {exc}") from None
    except (ValueError, FileNotFoundError) as exc:
        raise ValueError(f"bed: {exc}") from None
    if b.walls is None or len(b.walls) == 0:
        raise ValueError("bed must hold its walls (a simulation, or a snapshot with wall_a, "
                         "wall_b)")
    pos = np.asarray(b.positions, float) - np.asarray(b.base_offset, float)
    out = {}
    for k, name in enumerate(b.walls.names):
        a, e = np.asarray(b.walls.a[k], float), np.asarray(b.walls.b[k], float)
        t = e - a
        lam = ((pos - a) @ t) / float(t @ t)
        if int(b.walls.kind[k]) == 0:
            lam = np.clip(lam, 0.0, 1.0)
        dist = np.hypot(*(a + lam[:, None] * t - pos).T)
        out[str(name)] = dist < np.asarray(b.radii, float)
    return out


def _settled(sc: Scene, mirror: bool, samples_per_cycle: int, threads,
             sim: Simulation | None = None) -> Simulation:
    """The closed hopper settled (and mirrored) as :func:`dem.studies.hopper.closed_point`
    starts it (``sim``: the simulation of ``sc`` already built, not yet run)."""
    if sim is None:
        sim = Simulation(sc, samples_per_cycle=samples_per_cycle, threads=threads)
    sim.settle()
    if mirror:
        from .studies.hopper import _mirrored
        sim = _mirrored(sim, samples_per_cycle, threads)
    return sim


def bed_at_phases(scene: Scene, *, cycles: int, phases, mirror: bool = False,
                  samples_per_cycle: int = 20, threads: int | None = None) -> list:
    """The bed of a hopper at drive phases ``phases`` of the cycle after
    ``cycles`` cycles (thesis fig 8.5: the closed Table 8.2 hopper at
    phi/2pi = 0.30 and 0.80), settled and driven as
    :func:`dem.studies.hopper.closed_point` does (``mirror``: the settled bed
    mirrored left-right).

    Parameters
    ----------
    scene : dem.Scene
        A wedge hopper (with its drive and seed).
    cycles : int
        Whole cycles run before the snapshots (>= 0).
    phases : sequence of float
        Phases phi/(2 pi) in [0, 1), taken in increasing order within cycle
        ``cycles`` (the time step nearest to each).

    Returns
    -------
    list of dict
        Per phase: ``phase`` (asked), ``phase_actual`` (of the nearest step),
        ``time`` [s], ``bed`` (:class:`dem.io.BedState`), ``contacts``
        (:func:`wall_contacts`) and ``contact_counts`` per wall.
    """
    from .io.bed_state import BedState
    sc = _check_hopper_scene(scene)
    cycles = check_int("cycles", cycles, 0)
    mirror = check_bool("mirror", mirror)
    if isinstance(phases, (str, bytes)) or not hasattr(phases, "__iter__"):
        phases = [phases]
    ph = sorted(check_real("phases", p, low=0.0, high=1.0, high_open=True) for p in phases)
    if not ph:
        raise ValueError("phases must not be empty")
    sim = _settled(sc, mirror, samples_per_cycle, threads)
    if cycles:
        sim.run(cycles, progress=False)
    period = 1.0 / sc.frequency
    out = []
    for p in ph:
        n = int(round(((cycles + p) * period - sim.t) / sim.dt))
        if n > 0:
            sim.step(n)
        bed = BedState.from_simulation(sim)
        touch = wall_contacts(bed)
        out.append(dict(phase=p, phase_actual=float((sim.t / period) % 1.0), time=float(sim.t),
                        bed=bed, contacts=touch,
                        contact_counts={k: int(v.sum()) for k, v in touch.items()}))
    return out


def landing_order(scene: Scene, *, cycles: int, record_cycles: int, seeds=None,
                  window: tuple = (0.6, 1.0), resolution: float = 0.001, level: float = 0.5,
                  mirror: bool = False, samples_per_cycle: int = 20,
                  threads: int | None = None) -> pd.DataFrame:
    """When the falling bed of a hopper lands on each wall, cycle by cycle
    (thesis fig 8.5, ch. 8.2: at phi/2pi = 0.80 "the dilated bed meets the
    inclined walls before the base").

    The hopper is settled (and mirrored) as :func:`bed_at_phases` does and
    driven ``cycles`` cycles; then in each of ``record_cycles`` cycles it is
    stepped through ``window`` (phases phi/2pi) in steps of ``resolution`` of
    a cycle, counting at each step the discs that touch each wall
    (:func:`wall_contacts`). A wall is landed on at the first scanned phase
    where its count reaches ``level`` of its largest count in the window (the
    bed, not a stray disc: the impact phase of :func:`dem.analysis.convection.impact_phase`
    takes the floor force's half maximum the same way).

    Parameters
    ----------
    scene : dem.Scene
        A wedge hopper (with its drive and seed), e.g. the closed Table 8.2 bed.
    cycles : int
        Whole cycles run before the first recorded one (>= 0).
    record_cycles : int
        Cycles recorded (>= 1).
    seeds : sequence of int, optional
        Run the scene with each of these seeds in turn (default: its own).
    window : (float, float)
        Phases lo < hi in [0, 1] scanned in each recorded cycle; the bed
        should be in flight at lo and at rest by hi.
    resolution : float
        Phase step in (0, 0.1] (at least one time step).
    level : float
        Share in (0, 1] of a wall's largest count in the window that marks
        its landing.

    Returns
    -------
    pandas.DataFrame
        One row per seed and recorded cycle: ``seed``, ``cycle``; per wall name ``land_<wall>``
        (the landing phase; NaN where no disc touches the wall in the window
        or the wall was touched at lo by ``level`` of its count already),
        ``touch_<wall>`` (the first phase with any disc on it), ``max_<wall>``
        (its largest count) and ``at_start_<wall>`` (its count at lo);
        ``airborne`` (no disc on any wall at lo: only such cycles are
        ordered); ``first`` (the wall or walls landed on first, joined by
        ``+``; "" if none or not airborne) and ``lead`` (the base wall's
        landing phase minus the earliest inclined wall's: positive when the
        walls come first; NaN unless airborne and both land in the window). ``attrs`` holds the parameters and
        the wall names.
    """
    sc = _check_hopper_scene(scene)
    cycles = check_int("cycles", cycles, 0)
    record_cycles = check_int("record_cycles", record_cycles, 1)
    mirror = check_bool("mirror", mirror)
    if isinstance(window, (str, bytes)) or not hasattr(window, "__len__") or len(window) != 2:
        raise ValueError(f"window must be two phases (lo, hi), got {window!r}")
    lo = check_real("window[0]", window[0], low=0.0, high=1.0)
    hi = check_real("window[1]", window[1], low=0.0, high=1.0)
    if not hi > lo:
        raise ValueError(f"window must have lo < hi, got {window!r}")
    resolution = check_real("resolution", resolution, low=0.0, high=0.1, low_open=True)
    level = check_real("level", level, low=0.0, high=1.0, low_open=True)
    seeds = [int(sc.seed)] if seeds is None else _check_seeds(seeds)
    period = 1.0 / sc.frequency
    first = Simulation(sc.replace(seed=seeds[0]), samples_per_cycle=samples_per_cycle,
                       threads=threads)
    if resolution * period < first.dt:
        raise ValueError(f"resolution must be at least one time step ({first.dt / period:.3g} "
                         f"of a cycle), got {resolution!r}")
    rows: list = []
    for k, seed in enumerate(seeds):
        sim = _settled(sc.replace(seed=seed), mirror, samples_per_cycle, threads,
                       first if k == 0 else None)
        if cycles:
            sim.run(cycles, progress=False)
        base = _base_wall(sim)
        names = [str(n) for n in sim.walls.names]
        inclined = [n for n in names if n != base]
        rows += _landings(sim, seed, range(cycles, cycles + record_cycles), names, base,
                          inclined, np.arange(lo, hi + 0.5 * resolution, resolution), level)
    out = pd.DataFrame(rows)
    out.attrs.update(scene=sc.name, seeds=seeds, mirror=mirror, window=[lo, hi],
                     resolution=resolution, level=level, cycles=cycles, base_wall=base,
                     inclined_walls=inclined)
    return out


def _check_seeds(seeds) -> list:
    if isinstance(seeds, (str, bytes)) or not hasattr(seeds, "__iter__"):
        raise TypeError(f"seeds must be a sequence of int, got {type(seeds).__name__}")
    out = [check_int("seeds", s, 0) for s in seeds]
    if not out or len(set(out)) != len(out):
        raise ValueError(f"seeds must be distinct and not empty, got {seeds!r}")
    return out


def _landings(sim, seed, cycle_range, names, base, inclined, scan, level) -> list:
    """The rows of :func:`landing_order` for one seed's simulation."""
    period = 1.0 / sim.scene.frequency
    rows = []
    for c in cycle_range:
        counts = np.zeros((len(scan), len(names)), dtype=np.int64)
        for k, p in enumerate(scan):
            n_steps = int(round(((c + p) * period - sim.t) / sim.dt))
            if n_steps > 0:
                sim.step(n_steps)
            touch = wall_contacts(sim)
            counts[k] = [int(touch[n].sum()) for n in names]
        row: dict = {"seed": seed, "cycle": c}
        land: dict = {}
        for j, n in enumerate(names):
            top = int(counts[:, j].max())
            hit = np.flatnonzero(counts[:, j] > 0)
            up = np.flatnonzero(counts[:, j] >= level * top) if top else hit
            land[n] = float(scan[up[0]]) if top and up[0] > 0 else math.nan
            row[f"land_{n}"] = land[n]
            row[f"touch_{n}"] = float(scan[hit[0]]) if len(hit) else math.nan
            row[f"max_{n}"] = top
            row[f"at_start_{n}"] = int(counts[0, j])
        row["airborne"] = bool(not counts[0].any())
        landed = {n: v for n, v in land.items() if not math.isnan(v)} if row["airborne"] else {}
        t0 = min(landed.values()) if landed else math.nan
        walls_t = [landed[n] for n in inclined if n in landed]
        row["first"] = "+".join(n for n in names if landed.get(n) == t0) if landed else ""
        row["lead"] = (landed[base] - min(walls_t)) if (base in landed and walls_t) else math.nan
        rows.append(row)
    return rows


def landing_summary(order: pd.DataFrame, *, at_phase: float | None = None) -> dict:
    """The landing order of :func:`landing_order` over cycles and seeds.

    Parameters
    ----------
    order : pandas.DataFrame
        The table of :func:`landing_order`, with its ``attrs``.
    at_phase : float, optional
        A phase in [0, 1] (fig 8.5's 0.80): count the airborne cycles in
        which by then a disc has touched an inclined wall but none the base
        (``walls_only``), both (``both``), the base only (``base_only``) or
        none (``none``), into ``at_phase``.

    Returns
    -------
    dict
        ``cycles``, ``seeds``, ``airborne_cycles`` (the cycles ordered); for
        ``land`` (the half-count landing) and ``touch`` (the first disc):
        ``lead`` (base minus earliest inclined wall, mean over the cycles),
        ``lead_err`` (the larger of the cycles'
        standard error and the seed means' std/sqrt(n)), ``per_seed`` (mean
        lead of each seed), ``walls_first``, ``base_first`` and ``together``
        (the cycles, within one scanned step), and ``cycles_measured``.
    """
    if not isinstance(order, pd.DataFrame):
        raise TypeError(f"order must be a DataFrame of landing_order, got {type(order).__name__}")
    if order.empty or "cycle" not in order or "lead" not in order:
        raise ValueError("order must hold landing_order's rows (cycle, lead, land_*, touch_*)")
    base = order.attrs.get("base_wall")
    inclined = order.attrs.get("inclined_walls")
    res = order.attrs.get("resolution")
    if base is None or not inclined or res is None:
        raise ValueError("order must keep landing_order's attrs (base_wall, inclined_walls, "
                         "resolution)")
    if "seed" not in order:
        raise ValueError("order must hold landing_order's seed column")
    seeds = order["seed"]
    out: dict = {"cycles": int(len(order)), "seeds": sorted(int(v) for v in seeds.unique()),
                 "resolution": float(res), "level": order.attrs.get("level"),
                 "base_wall": base, "inclined_walls": list(inclined)}
    air = order["airborne"].astype(bool) if "airborne" in order else \
        pd.Series(True, index=order.index)
    out["airborne_cycles"] = int(air.sum())
    if at_phase is not None:
        p = check_real("at_phase", at_phase, low=0.0, high=1.0)
        a = order[air]
        w = (a[[f"touch_{n}" for n in inclined]] <= p).any(axis=1)
        b = a[f"touch_{base}"] <= p
        out["at_phase"] = {"phase": p, "walls_only": int((w & ~b).sum()),
                           "both": int((w & b).sum()), "base_only": int((~w & b).sum()),
                           "none": int((~w & ~b).sum())}
    for kind in ("land", "touch"):
        walls = order[[f"{kind}_{n}" for n in inclined]].min(axis=1, skipna=True)
        lead = order[f"{kind}_{base}"] - walls
        ok = lead.notna() & air
        x, sd = lead[ok].to_numpy(float), seeds[ok]
        per = {int(k): float(g.mean()) for k, g in lead[ok].groupby(sd)}
        if len(x) == 0:
            out[kind] = {"cycles_measured": 0, "lead": None, "lead_err": None,
                         "per_seed": {}, "walls_first": 0, "base_first": 0, "together": 0}
            continue
        se = float(x.std(ddof=1) / math.sqrt(len(x))) if len(x) > 1 else float(res)
        pm = np.asarray(list(per.values()))
        se_seed = float(pm.std(ddof=1) / math.sqrt(len(pm))) if len(pm) > 1 else 0.0
        tie = 0.5 * float(res)
        out[kind] = {"cycles_measured": int(len(x)), "lead": float(x.mean()),
                     "lead_err": max(se, se_seed), "per_seed": per,
                     "walls_first": int((x > tie).sum()), "base_first": int((x < -tie).sum()),
                     "together": int((np.abs(x) <= tie).sum())}
    return out


def _base_wall(sim: Simulation) -> str:
    """The name of the hopper's horizontal wall (the closed exit, or the base)."""
    w = sim.walls
    for k, n in enumerate(w.names):
        a, b = np.asarray(w.a[k], float), np.asarray(w.b[k], float)
        if abs(b[1] - a[1]) <= 1e-12 * max(1.0, abs(b[0] - a[0])):
            return str(n)
    raise ValueError("the hopper has no horizontal wall (base or closed exit)")
