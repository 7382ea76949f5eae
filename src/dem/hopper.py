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
- :func:`discharge_rate`: mean rate D over ``[start, stop)`` with a standard
  error from blocks of whole cycles; :func:`rate_ratio` D/D0 with its error.
- :func:`phase_rate`: instantaneous rate per phase bin over many cycles
  (fig 8.4); :func:`effective_gravity` the model's g_eff/g (8.2)-(8.3), whose
  square root is the model's instantaneous rate over D0 (8.1).
- :func:`beverloo_fit`: D0 = C (W_e - k d)^(3/2) for the 2D hopper, fitted k.
- :func:`fit_impact_duration`: dphi of (8.5) from one measured D/D0 (the
  thesis fits it at Gamma = 2); :func:`model_residuals` the fit quality.
- :func:`wall_shear_by_phase`: shear of the inclined walls on the bed and
  wall collisions per phase bin (the ch. 5 mechanism behind fig 8.3).

Units: SI; rates in particles per second (and kg/s where masses are given).
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np
import pandas as pd

from bounceball._checks import check_bool, check_int, check_real

from .scene import Scene
from .simulation import Simulation

__all__ = ["exit_centre", "hopper_width", "particles_for_fill", "clogged", "pour", "fill_hopper",
           "fill_height", "Discharge",
           "DischargeRun", "run_discharge", "Rate", "discharge_rate", "rate_ratio",
           "phase_rate", "effective_gravity", "model_phase_rate", "BeverlooFit", "beverloo_fit",
           "fit_impact_duration", "model_residuals", "wall_shear_by_phase", "convection_grid",
           "wall_and_centre_flow",
           "plot_discharge_vs_velocity", "plot_phase_rate", "plot_discharge_vs_gamma",
           "plot_convection", "plot_wall_shear", "velocity_amplitude"]

TWO_PI = 2.0 * math.pi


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


def clogged(exit_times, start: float, stop: float, block: float) -> bool:
    """True if some block of ``block`` seconds in ``[start, stop)`` saw no
    exit: the exit arched over (2D hoppers clog for W_e of a few d) and the
    rate is not a steady discharge rate."""
    t = _times("exit_times", exit_times)
    r = discharge_rate(t, start, stop, block=block)
    edges = start + r.block * np.arange(r.blocks + 1)
    return bool(np.any(np.histogram(t, bins=edges)[0] == 0))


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
class Discharge:
    """Observer counting the particles that leave the hopper and recycling
    (or parking) them; pass it in ``Simulation.run(observers=[...])``.

    A particle is *discharged* when its centre is more than W_e below the exit
    plane (container frame) at a sample. Its exit time is the last downward
    crossing of the exit plane (linear interpolation between the two samples
    around it; the sample time if it was below at the first sample). It is then
    re-placed just above the free surface at rest (``recycle=True``, ch. 8.2:
    at a seeded random x across the wedge, on top of the highest particle
    under it, in the bed or still falling through the exit) or parked at
    rest far below the exit (``recycle=False``; parked particles are held
    there at every sample and never counted again).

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
    its observers (``sim.run(..., checkpoint=ck, observers=[counter])``) and
    resumed with a fresh one (``Simulation.resume(ck, sim.scene,
    observers=[Discharge(seed=s)])``; ``sim.scene`` is the scene of
    :func:`fill_hopper`'s simulation, with ``settle_time = 0``) continues bit
    for bit, counts included.
    """

    def __init__(self, *, recycle: bool = True, seed: int = 0):
        self.recycle = check_bool("recycle", recycle)
        self.seed = check_int("seed", seed, 0)
        self._rng = np.random.default_rng(self.seed)
        self._started = False
        self._prev_y = np.zeros(0)
        self._prev_t = 0.0
        self._cross = np.zeros(0)
        self._parked = np.zeros(0, bool)
        self._park_pos: np.ndarray | None = None
        self._rows: list = []
        self._inv: list = []
        self.exit_count = np.zeros(0, np.int64)
        #: largest overlap [m] of a re-placed particle with the bed (0 by construction)
        self.max_placement_overlap = 0.0

    # -- checkpoints
    _ROW_COLUMNS = 6        # time, phase, cycle, particle, mass, sample_time
    _INV_COLUMNS = 4        # time, in_hopper, below, parked

    def state_dict(self) -> dict:
        """The counter's state as numpy arrays (for
        :meth:`dem.Simulation.save_checkpoint`): settings, exit table and
        inventory, last sample's heights and time, pending crossing times,
        parked flags, exits per particle and the generator of recycled x."""
        return dict(
            recycle=np.array(self.recycle), seed=np.array(self.seed),
            started=np.array(self._started), prev_t=np.array(float(self._prev_t)),
            prev_y=np.array(self._prev_y, float), cross=np.array(self._cross, float),
            parked=np.array(self._parked, bool), exit_count=np.array(self.exit_count, np.int64),
            rows=np.array(self._rows, float).reshape(-1, self._ROW_COLUMNS),
            inventory=np.array(self._inv, float).reshape(-1, self._INV_COLUMNS),
            max_placement_overlap=np.array(float(self.max_placement_overlap)),
            rng=np.array(json.dumps(self._rng.bit_generator.state)))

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
        self._rng = rng
        self._started = bool(st["started"])
        self._prev_t = float(st["prev_t"])
        self._prev_y = st["prev_y"].astype(float).copy()
        self._cross = st["cross"].astype(float).copy()
        self._parked = st["parked"].astype(bool).copy()
        self.exit_count = st["exit_count"].astype(np.int64).copy()
        self._rows = [(float(r[0]), float(r[1]), float(r[2]), int(r[3]), float(r[4]),
                       float(r[5])) for r in rows]
        self._inv = [(float(r[0]), int(r[1]), int(r[2]), int(r[3])) for r in inv]
        self.max_placement_overlap = float(st["max_placement_overlap"])

    # -- observer
    def __call__(self, sim: Simulation) -> None:
        sc = sim.scene
        if sc.exit_closed:
            raise ValueError("sim must have an open exit for Discharge (exit_closed is True)")
        n = sc.n_particles
        if self._started and self._prev_y.shape != (n,):
            raise ValueError(f"this Discharge counted {self._prev_y.shape[0]} particles, the "
                             f"simulation has n_particles = {n}: use a fresh counter")
        t = sim.time
        off = sim.base_offset
        y = sim.positions[:, 1] - off[1]
        if not self._started:
            self._started = True
            self._prev_y = y.copy()
            self._prev_t = t
            self._cross = np.full(n, np.nan)
            self._parked = np.zeros(n, bool)
            self.exit_count = np.zeros(n, np.int64)
        prev = self._prev_y
        down = (prev >= 0.0) & (y < 0.0)
        if np.any(down):
            frac = prev[down] / (prev[down] - y[down])
            self._cross[down] = self._prev_t + frac * (t - self._prev_t)
        up = (prev < 0.0) & (y >= 0.0)
        self._cross[up] = np.nan
        gone = np.flatnonzero((y < -sc.width) & ~self._parked)
        if gone.size:
            times = np.where(np.isnan(self._cross[gone]), t, self._cross[gone])
            w = TWO_PI * sc.frequency
            for i, te in zip(gone, times, strict=True):
                self._rows.append((te, (w * te) % TWO_PI, te * sc.frequency, int(i),
                                   float(sim.masses[i]), t))
            self.exit_count[gone] += 1
            self._cross[gone] = np.nan
            if self.recycle:
                self._place_on_surface(sim, gone)
            else:
                self._parked[gone] = True
        if not self.recycle and np.any(self._parked):
            self._hold_parked(sim)
        y = sim.positions[:, 1] - sim.base_offset[1]
        self._prev_y = y.copy()
        self._prev_t = t
        self._inv.append((t, int(np.sum((y >= 0) & ~self._parked)),
                          int(np.sum((y < 0) & ~self._parked)), int(self._parked.sum())))

    def _place_on_surface(self, sim: Simulation, idx: np.ndarray) -> None:
        sc = sim.scene
        off = sim.base_offset
        pos = np.array(sim.positions) - off
        r = np.array(sim.radii)
        xc = exit_centre(sc)
        th = math.radians(_angle(sc))
        tan, sin, cos = math.tan(th), math.sin(th), math.cos(th)
        # every particle still in the run, including those falling through the exit
        # (below the exit plane but not yet W_e below it): a column left empty by
        # the discharge puts the re-placed particle at the exit plane, right on top
        # of them
        keep = np.ones(sc.n_particles, bool)
        keep[idx] = False
        keep &= ~self._parked
        px, py, pr = pos[keep, 0], pos[keep, 1], r[keep]
        new = np.empty((idx.size, 2))
        for k, i in enumerate(idx):
            ri = r[i]
            h_top = float(np.max(py + pr)) if py.size else 0.0
            half = 0.5 * sc.width + h_top * tan - ri / cos - 0.01 * ri
            half = max(half, 0.0)
            x = xc + self._rng.uniform(-half, half)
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
        sim.relocate(idx, new + off)

    def _hold_parked(self, sim: Simulation) -> None:
        sc = sim.scene
        if self._park_pos is None:
            width = hopper_width(sc)
            step = 1.5 * sc.d_max
            per_row = max(1, int(width / step))
            j = np.arange(sc.n_particles)
            top = -(3.0 * sc.width + 2.0 * sc.amplitude)
            self._park_pos = np.stack([(j % per_row + 0.5) * step, top - (j // per_row) * step],
                                      axis=1)
        idx = np.flatnonzero(self._parked)
        sim.relocate(idx, self._park_pos[idx])

    # -- results
    @property
    def exits(self) -> pd.DataFrame:
        return pd.DataFrame(self._rows, columns=["time", "phase", "cycle", "particle", "mass",
                                                 "sample_time"])

    @property
    def inventory(self) -> pd.DataFrame:
        return pd.DataFrame(self._inv, columns=["time", "in_hopper", "below", "parked"])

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
        cols = ["time", "phase", "cycle", "particle", "mass", "sample_time"]
        if not self._started:
            return pd.DataFrame({c: np.zeros(0, np.int64 if c == "particle" else float)
                                 for c in cols})
        idx = np.flatnonzero(np.isfinite(self._cross) & ~self._parked)
        te = self._cross[idx]
        f = sim.scene.frequency
        return pd.DataFrame({"time": te, "phase": (TWO_PI * f * te) % TWO_PI, "cycle": te * f,
                             "particle": idx.astype(np.int64),
                             "mass": np.array(sim.masses)[idx], "sample_time": np.nan})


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


# --------------------------------------------------------------------------- rates
class Rate(NamedTuple):
    """A mean discharge rate: ``rate`` [particles/s] and its standard error
    ``error`` from ``blocks`` blocks of ``block`` seconds; ``mass_rate``,
    ``mass_error`` [kg/s] (None without masses); ``exits`` counted."""

    rate: float
    error: float
    mass_rate: float | None
    mass_error: float | None
    blocks: int
    block: float
    exits: int


def _times(name, values) -> np.ndarray:
    try:
        a = np.asarray(values, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a 1-D array of numbers, got {values!r:.60}") from None
    if a.ndim != 1 or not np.all(np.isfinite(a)):
        raise ValueError(f"{name} must be a 1-D array of finite numbers")
    return a


def discharge_rate(exit_times, start: float, stop: float, *, block: float | None = None,
                   masses=None) -> Rate:
    """Mean discharge rate over ``[start, stop)`` [s] with a standard error.

    The window is cut into ``floor((stop - start) / block)`` blocks of
    ``block`` seconds (default: 10 blocks; at least 2; a window short of a
    whole block by rounding, up to 1e-9 of it, keeps that block: a
    simulation's clock, summed step by step, ends 12 cycles at
    0.59999999999947 s); the rate is the total
    count over the blocks' total time and the error the standard deviation of
    the block rates over sqrt(blocks). Use whole drive cycles for
    ``block`` in a vibrated hopper, so the phase modulation (fig 8.4) averages out.

    Parameters
    ----------
    exit_times : 1-D array [s]
    start, stop : float, the window [s], ``stop > start``
    block : float, optional, block length [s] in (0, (stop - start) / 2]
    masses : 1-D array [kg], optional, one per exit (for the mass rate)
    """
    t = _times("exit_times", exit_times)
    start = check_real("start", start)
    stop = check_real("stop", stop)
    if not stop > start:
        raise ValueError(f"stop must be > start = {start!r}, got {stop!r}")
    span = stop - start
    if block is None:
        block = span / 10.0
    block = check_real("block", block, low=0.0, high=0.5 * span * (1 + 1e-9), low_open=True)
    m = None
    if masses is not None:
        m = _times("masses", masses)
        if m.shape != t.shape or np.any(m <= 0):
            raise ValueError(f"masses must be {t.size} positive values, one per exit")
    nb = max(2, int(math.floor(span / block * (1 + 1e-9))))
    edges = start + block * np.arange(nb + 1)
    counts = np.histogram(t, bins=edges)[0].astype(float)
    total = nb * block
    rate = counts.sum() / total
    err = float(np.std(counts / block, ddof=1) / math.sqrt(nb))
    mr = me = None
    if m is not None:
        mc = np.histogram(t, bins=edges, weights=m)[0]
        mr = float(mc.sum() / total)
        me = float(np.std(mc / block, ddof=1) / math.sqrt(nb))
    return Rate(float(rate), err, mr, me, nb, float(block), int(counts.sum()))


def rate_ratio(rate: Rate, rate0: Rate) -> tuple[float, float]:
    """``(D/D0, error)``: the ratio of two :class:`Rate` s and its first-order
    error from both standard errors (independent runs)."""
    for name, r in (("rate", rate), ("rate0", rate0)):
        if not isinstance(r, Rate):
            raise TypeError(f"{name} must be a dem.hopper.Rate, got {type(r).__name__}")
    if not rate0.rate > 0:
        raise ValueError(f"rate0 must have a positive rate (D0), got {rate0.rate!r}")
    q = rate.rate / rate0.rate
    # first order: sigma_q^2 = (sigma / D0)^2 + (q sigma_0 / D0)^2 (also for D = 0)
    err = math.hypot(rate.error, q * rate0.error) / rate0.rate
    return float(q), float(err)


def phase_rate(exit_phases, cycles: float, frequency: float, *, bins: int = 20,
               rate0: float | None = None) -> pd.DataFrame:
    """Instantaneous discharge rate against drive phase (fig 8.4): exits per
    phase bin over ``cycles`` cycles, divided by the bin's duration.

    Returns a frame with ``phase_lo``, ``phase_hi``, ``phase`` (bin centre,
    rad), ``count``, ``rate`` [1/s] and ``error`` (Poisson, sqrt(count)), and
    ``ratio``/``ratio_error`` (rate / ``rate0``) when ``rate0`` [1/s] is given.
    """
    ph = _times("exit_phases", exit_phases)
    if np.any(ph < 0) or np.any(ph >= TWO_PI):
        raise ValueError("exit_phases must lie in [0, 2 pi)")
    cycles = check_real("cycles", cycles, low=0.0, low_open=True)
    frequency = check_real("frequency", frequency, low=0.0, low_open=True)
    bins = check_int("bins", bins, 1)
    if bins > 100000:
        raise ValueError(f"bins must be <= 100000, got {bins}")
    edges = np.linspace(0.0, TWO_PI, bins + 1)
    counts = np.histogram(ph, bins=edges)[0].astype(float)
    dur = cycles / frequency / bins
    df = pd.DataFrame({"phase_lo": edges[:-1], "phase_hi": edges[1:],
                       "phase": 0.5 * (edges[:-1] + edges[1:]), "count": counts.astype(int),
                       "rate": counts / dur, "error": np.sqrt(counts) / dur})
    if rate0 is not None:
        rate0 = check_real("rate0", rate0, low=0.0, low_open=True)
        df["ratio"] = df["rate"] / rate0
        df["ratio_error"] = df["error"] / rate0
    return df


# --------------------------------------------------------------------------- the model
def effective_gravity(phase, gamma: float, dphi: float) -> np.ndarray:
    """The model's effective gravity over g at drive phase ``phase`` [rad]
    (8.2)-(8.3): ``1 - Gamma sin(phi)`` while the bed rests, 0 in flight
    (``phi_0 <= phi < phi_1``, the inelastic bed of (7.1)-(7.3)), and the mean
    deceleration ``dV / dphi`` over the impact ``phi_1 <= phi < phi_1 + dphi``.
    ``sqrt`` of it is the model's instantaneous rate over D0 (8.1). Its cycle
    mean is :func:`bounceball.hopper.discharge_ratio` (8.5) less the rest
    term over the impact interval, which (8.5) keeps (short impact,
    ``t_1 + dt ~ t_1``); the two agree as dphi -> 0."""
    from bounceball.hopper import takeoff_landing
    phi = np.asarray(phase, dtype=float)
    if not np.all(np.isfinite(phi)):
        raise ValueError("phase must be finite")
    gamma = check_real("gamma", gamma, low=0.0, high=math.sqrt(math.pi ** 2 + 1))
    dphi = check_real("dphi", dphi, low=0.0, high=TWO_PI, low_open=True, high_open=True)
    p = np.mod(phi, TWO_PI)
    g = np.maximum(1.0 - gamma * np.sin(p), 0.0)
    if gamma <= 1.0:
        return g
    phi0, phi1 = takeoff_landing(gamma)
    if phi1 + dphi > TWO_PI:
        raise ValueError(f"gamma = {gamma:g} with dphi = {dphi:g}: the impact ends after the "
                         "cycle (outside the model, bounceball.hopper.validity_limit)")
    dv = gamma * math.cos(phi1) - gamma * math.cos(phi0) + (phi1 - phi0)
    g = np.where((p >= phi0) & (p < phi1), 0.0, g)
    g = np.where((p >= phi1) & (p < phi1 + dphi), dv / dphi, g)
    return g


def model_phase_rate(phase, gamma: float, dphi: float) -> np.ndarray:
    """The model's instantaneous rate over D0: ``sqrt(g_eff / g)`` (8.1)."""
    return np.sqrt(effective_gravity(phase, gamma, dphi))


def fit_impact_duration(ratio: float, gamma: float = 2.0) -> float:
    """dphi for which (8.5) gives D/D0 = ``ratio`` at ``gamma`` (the thesis
    fits it at Gamma = 2, f = 20 Hz). (8.5) grows with dphi from its
    short-impact limit; a ratio outside the reachable range is refused."""
    from scipy.optimize import brentq
    from bounceball.hopper import discharge_ratio, takeoff_landing
    ratio = check_real("ratio", ratio, low=0.0, low_open=True)
    gamma = check_real("gamma", gamma, low=1.0, high=math.sqrt(math.pi ** 2 + 1), low_open=True)
    phi1 = takeoff_landing(gamma)[1]
    hi = TWO_PI - phi1 - 1e-12
    lo = 1e-12
    f_lo, f_hi = discharge_ratio(gamma, lo) - ratio, discharge_ratio(gamma, hi) - ratio
    if f_lo > 0 or f_hi < 0:
        raise ValueError(f"ratio = {ratio:g} is outside the range of (8.5) at gamma = {gamma:g}: "
                         f"[{f_lo + ratio:.4f}, {f_hi + ratio:.4f}] for dphi in (0, {hi:.3f})")
    return float(brentq(lambda d: discharge_ratio(gamma, d) - ratio, lo, hi, xtol=1e-13))


def model_residuals(gammas, ratios, errors, dphi: float) -> pd.DataFrame:
    """Measured D/D0 against (8.5)-(8.6) with ``dphi``: per Gamma the model,
    the residual and the residual in standard errors (``pull``; NaN outside
    the model's range). ``attrs``: ``chi2`` and ``dof`` over the points in
    range, ``rms`` of the residuals."""
    from bounceball.hopper import discharge_ratio
    g = _times("gammas", gammas)
    r = _times("ratios", ratios)
    e = _times("errors", errors)
    if not (g.shape == r.shape == e.shape) or g.size == 0:
        raise ValueError("gammas, ratios and errors must be non-empty and of equal length")
    if np.any(e <= 0):
        raise ValueError("errors must be positive")
    dphi = check_real("dphi", dphi, low=0.0, high=TWO_PI, low_open=True, high_open=True)
    model = []
    for gm in g:
        try:
            model.append(discharge_ratio(float(gm), dphi))
        except ValueError:
            model.append(math.nan)
    m = np.array(model)
    df = pd.DataFrame({"gamma": g, "ratio": r, "error": e, "model": m, "residual": r - m,
                       "pull": (r - m) / e})
    ok = np.isfinite(m)
    df.attrs["chi2"] = float(np.sum(df["pull"][ok] ** 2))
    df.attrs["dof"] = int(ok.sum()) - 1
    df.attrs["rms"] = float(np.sqrt(np.mean(df["residual"][ok] ** 2))) if ok.any() else math.nan
    return df


# --------------------------------------------------------------------------- Beverloo
class BeverlooFit(NamedTuple):
    """2D Beverloo law ``D0 = C (W_e - k d)^(3/2)``: ``C`` [1/(s m^1.5)],
    ``k``, their standard errors and the rms relative residual."""

    C: float
    k: float
    C_error: float
    k_error: float
    rms_relative: float


def beverloo_fit(exit_widths, rates, diameter: float, *, errors=None) -> BeverlooFit:
    """Fit ``rate = C (W_e - k d)^(3/2)`` (2D Beverloo: D0 ~ rho sqrt(g)
    (W_e - k d)^(3/2)) to rates [1/s or kg/s] at exit widths [m]; at least
    three widths. Weighted by ``errors`` if given."""
    from scipy.optimize import curve_fit
    w = _times("exit_widths", exit_widths)
    q = _times("rates", rates)
    d = check_real("diameter", diameter, low=0.0, low_open=True)
    if w.shape != q.shape or w.size < 3:
        raise ValueError("exit_widths and rates must have equal length >= 3")
    if np.any(w <= 0) or np.any(q <= 0):
        raise ValueError("exit_widths and rates must be positive")
    sig = None
    if errors is not None:
        sig = _times("errors", errors)
        if sig.shape != w.shape or np.any(sig <= 0):
            raise ValueError("errors must be positive, one per rate")
    x = w / d

    def law(x, C, k):
        return C * np.clip(x - k, 1e-9, None) ** 1.5

    # start: linear fit of rate^(2/3) against x
    A = np.vstack([x, np.ones_like(x)]).T
    s, c0 = np.linalg.lstsq(A, q ** (2 / 3), rcond=None)[0]
    k0 = -c0 / s if s > 0 else 1.0
    C0 = s ** 1.5 if s > 0 else q.max() / x.max() ** 1.5
    try:
        popt, pcov = curve_fit(law, x, q, p0=(C0, min(k0, 0.99 * x.min())), sigma=sig,
                               absolute_sigma=sig is not None, maxfev=20000)
    except RuntimeError as exc:
        raise ValueError(f"the Beverloo fit did not converge: {exc}") from None
    perr = np.sqrt(np.diag(pcov)) if np.all(np.isfinite(pcov)) else np.full(2, math.nan)
    C, k = popt
    rel = law(x, C, k) / q - 1.0
    C_si = C / d ** 1.5          # rate = C_si (W - k d)^1.5 with W in metres
    return BeverlooFit(float(C_si), float(k), float(perr[0] / d ** 1.5), float(perr[1]),
                       float(np.sqrt(np.mean(rel ** 2))))


# --------------------------------------------------------------------------- walls, fields
def wall_shear_by_phase(probes: pd.DataFrame, *, bins: int = 20) -> pd.DataFrame:
    """Shear of each inclined wall on the bed along the wall, positive *up*
    the wall [N], the normal force and the collisions begun, averaged per
    phase bin over the probe table of a hopper run (fig 8.5's mechanism).

    Columns: ``phase`` (bin centre), ``shear_left``, ``shear_right``,
    ``shear`` (their mean), ``normal``, ``collisions`` (per sample, both walls),
    ``samples``. The wall tangents of :func:`dem.geometry.hopper_walls` point
    down the left wall and up the right one; the bed feels minus the force it
    exerts, hence the signs.
    """
    if not isinstance(probes, pd.DataFrame):
        raise TypeError(f"probes must be a pandas DataFrame, got {type(probes).__name__}")
    need = ("phase", "left_tangential", "right_tangential", "left_normal", "right_normal",
            "left_collisions", "right_collisions")
    missing = [c for c in need if c not in probes.columns]
    if missing:
        raise ValueError(f"probes lacks the hopper wall columns {missing}")
    if len(probes) == 0:
        raise ValueError("probes must not be empty")
    bins = check_int("bins", bins, 1)
    ph = probes["phase"].to_numpy(float)
    k = np.minimum((ph / TWO_PI * bins).astype(int), bins - 1)
    coll = (probes["left_collisions"] + probes["right_collisions"]).to_numpy(float)
    df = pd.DataFrame({"bin": k, "shear_left": probes["left_tangential"].to_numpy(float),
                       "shear_right": -probes["right_tangential"].to_numpy(float),
                       "normal": 0.5 * (probes["left_normal"]
                                        + probes["right_normal"]).to_numpy(float),
                       "collisions": coll})
    g = df.groupby("bin")
    out = g.mean()
    out["samples"] = g.size()
    out = out.reindex(range(bins))
    out["phase"] = (np.arange(bins) + 0.5) * TWO_PI / bins
    out["shear"] = 0.5 * (out["shear_left"] + out["shear_right"])
    return out.reset_index(drop=True)[["phase", "shear_left", "shear_right", "shear", "normal",
                                       "collisions", "samples"]]


def convection_grid(sim: Simulation, cell_size: float | None = None):
    """A :class:`dem.fields.Grid` over the hopper (container frame: x from the
    left wall's top, y up from the exit plane, up to the walls' top)."""
    from .fields import Grid
    sim = _check_sim(sim)
    sc = sim.scene
    return Grid(hopper_width(sc), sc.hopper_height, sc.d_max if cell_size is None else cell_size)


def wall_and_centre_flow(field, scene: Scene, *, band: float | None = None,
                         min_occupancy: float = 0.5) -> dict:
    """Convection of a closed hopper from its long-term velocity field
    (:mod:`dem.fields`, container frame of :func:`convection_grid`): the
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
            raise ValueError(f"field lacks {v!r}: pass a dem.fields long-term velocity Dataset")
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


# --------------------------------------------------------------------------- plots
def _axes(ax):
    if ax is None:
        import matplotlib.pyplot as plt
        _, ax = plt.subplots(figsize=(5, 3.6))
    return ax


def _frame(df, cols, name):
    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"{name} must be a pandas DataFrame, got {type(df).__name__}")
    missing = [c for c in cols if c not in df.columns]
    if missing:
        raise ValueError(f"{name} lacks columns {missing}")


def plot_discharge_vs_velocity(table: pd.DataFrame, ax=None):
    """Fig 8.2: D/D0 against ``a w / sqrt(g d)`` (columns ``velocity``,
    ``ratio``, ``error``), with the thesis's experimental marks (1.05 at 0.3,
    1 at 0.7, 0.75 at 2.8)."""
    _frame(table, ("velocity", "ratio", "error"), "table")
    ax = _axes(ax)
    ax.errorbar(table["velocity"], table["ratio"], yerr=table["error"], fmt="o-", color="C0",
                capsize=3, label="DEM (this code)")
    ax.plot([0.3, 0.7, 2.8], [1.05, 1.0, 0.75], "s", mfc="none", color="k",
            label="experiment (thesis text)")
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel(r"$a\omega/\sqrt{g d}$")
    ax.set_ylabel(r"$\dot D/\dot D_0$")
    ax.legend(fontsize=8)
    return ax


def plot_phase_rate(rates: pd.DataFrame, gamma: float, dphi: float | None = None, ax=None):
    """Fig 8.4: instantaneous rate over D0 per phase bin (``phase``,
    ``ratio``, ``ratio_error``) beside sqrt(g_eff/g) of the model (and
    g_eff/g itself) for ``gamma`` (and ``dphi`` when Gamma > 1)."""
    _frame(rates, ("phase", "ratio", "ratio_error"), "rates")
    ax = _axes(ax)
    x = rates["phase"] / TWO_PI
    ax.errorbar(x, rates["ratio"], yerr=rates["ratio_error"], fmt="o-", capsize=2, color="C0",
                label=r"DEM $\dot d/\dot D_0$")
    phi = np.linspace(0, TWO_PI, 721)[:-1]
    if gamma <= 1.0 or dphi is not None:
        g = effective_gravity(phi, gamma, dphi if dphi is not None else 1.0)
        ax.plot(phi / TWO_PI, np.sqrt(g), color="C3", label=r"model $\sqrt{g_{eff}/g}$ (8.1)-(8.3)")
        ax.plot(phi / TWO_PI, g, color="C3", ls=":", lw=1, label=r"$g_{eff}/g$")
    ax.set_xlabel(r"$\phi/2\pi$")
    ax.set_ylabel(r"$\dot d/\dot D_0$")
    ax.set_title(rf"$\Gamma$ = {gamma:g}", fontsize=9)
    ax.legend(fontsize=7)
    return ax


def plot_discharge_vs_gamma(table: pd.DataFrame, dphi: float, ax=None):
    """Fig 8.6: DEM D/D0 against Gamma (``gamma``, ``ratio``, ``error``)
    beside (8.5)-(8.6) with ``dphi``."""
    from bounceball.hopper import discharge_curve
    _frame(table, ("gamma", "ratio", "error"), "table")
    dphi = check_real("dphi", dphi, low=0.0, high=TWO_PI, low_open=True, high_open=True)
    ax = _axes(ax)
    ax.errorbar(table["gamma"], table["ratio"], yerr=table["error"], fmt="o", capsize=3,
                color="C0", label="DEM")
    g = np.linspace(0.0, max(3.0, float(table["gamma"].max())), 400)
    curve = discharge_curve(g, dphi)
    ax.plot(curve["gamma"], curve["ratio"], color="C3",
            label=rf"(8.5)-(8.6), $\Delta\phi$ = {dphi:.3g}")
    ax.axhline(1.0, color="0.6", lw=0.8)
    ax.set_xlabel(r"$\Gamma$")
    ax.set_ylabel(r"$\dot D/\dot D_0$")
    ax.legend(fontsize=8)
    return ax


def plot_convection(field, scene: Scene, ax=None, **kw):
    """Fig 8.3: the long-term velocity field of a closed hopper
    (:mod:`dem.fields`) with the walls drawn, framed on the cells the bed
    occupied in at least half the cycles (the walls reach far above it)."""
    from .fields import plot_long_term_velocity
    from .geometry import hopper_walls
    sc = _check_hopper_scene(scene)
    ax = _axes(ax)
    plot_long_term_velocity(field, ax, **kw)
    L = sc.d_mean if "d_mean" in field.attrs else 1.0
    w = hopper_walls(sc.width, _angle(sc), sc.hopper_height, closed=bool(sc.exit_closed))
    for a, b in zip(w.a, w.b, strict=True):
        ax.plot([a[0] / L, b[0] / L], [a[1] / L, b[1] / L], color="k", lw=1.5)
    if "occupied" in field:
        cycles = np.asarray(field["occupied"].values)
        occ = cycles >= 0.5 * cycles.max()         # the bed, not the odd splashed disc
        if cycles.max() > 0:
            x = np.asarray(field.x.values)[occ.any(axis=0)] / L
            y = np.asarray(field.y.values)[occ.any(axis=1)] / L
            pad = 5.0 * sc.d_max / L
            ax.set_xlim(x.min() - pad, x.max() + pad)
            ax.set_ylim(min(0.0, y.min()) - pad, y.max() + pad)
    return ax


def plot_wall_shear(shear: pd.DataFrame, ax=None):
    """Inclined-wall shear on the bed (up the wall positive) and wall
    collisions against phase (:func:`wall_shear_by_phase`)."""
    _frame(shear, ("phase", "shear", "collisions"), "shear")
    ax = _axes(ax)
    x = shear["phase"] / TWO_PI
    ax.plot(x, shear["shear"] * 1e3, "o-", color="C0", label="shear on bed, up the wall [mN]")
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.set_xlabel(r"$\phi/2\pi$")
    ax.set_ylabel("wall shear [mN]")
    ax2 = ax.twinx()
    ax2.plot(x, shear["collisions"], "s--", color="C1", ms=3, label="collisions / sample")
    ax2.set_ylabel("wall collisions per sample", color="C1")
    ax.legend(fontsize=7, loc="upper left")
    return ax
