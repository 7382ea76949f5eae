"""The minimum spacing of kinks by the experiments' protocol (thesis ch. 7.1,
fig 7.2; Table 7.1's two kinks at Gamma = 6, fig 7.5)::

    bed = dem.Scene.preset("table_7_1", width_d=400, h0_d=10, frequency=30)
    study = dem.studies.KinkSpacing(bed, gammas=[7.0, 6.8, 6.6, 6.4], seeds=(0,),
                                    sections=(8,), cycles=20, record=8)
    print(study.estimate())
    result = study.run(store="runs/kink_spacing", workers=1)
    result.summary()     # the kinks step by step, where they vanish, h0/l against Gamma
    result.plot()

"The bed starts with a given number of kinks and the acceleration amplitude is
slowly decreased while the frequency is held constant. The Gamma at which a
kink suddenly disappears is recorded. The distance between the kinks just
prior to the transition is the critical kink separation distance" (ch. 7.1).
One run is one such ramp for a bed, a seed and a number of seeded sections:

1. **Seeding** (:func:`seed_sections`): the flat bed settles and runs
   ``seed_cycles`` cycles at ``seed_gamma`` (default the ramp's first Gamma),
   until it flies every second cycle; its states at phase 0 of that cycle
   (``A``) and of the next (``B``) are one cycle apart, so in the two the bed
   is at opposite points of its period-2 flight. The bed is cut into
   ``sections`` equal sections, alternately taken from ``A`` and from ``B``
   (each particle from the state its x in ``A`` falls in): neighbouring
   sections fly out of phase, with a kink at each boundary (``sections`` kinks
   in a periodic bed, ``sections - 1`` between walls). Where the two states
   meet, discs that would overlap are lifted until they touch
   (:func:`lift_overlaps`; no spring energy is added, a few seam columns are
   left a little loose). Of the three ways of seeding kinks the issue names
   (phase-shifted sections, a local perturbation, Gamma ramped down from 7)
   this is the one that sets the number and places of the kinks: a local
   kick may or may not shift a section by a cycle, and a bed ramped down from
   7 keeps whatever kinks it formed by itself (none at all in two seeds of the
   Table 7.1 bed at its own Gamma = 6, and from a flat start the 200 d bed
   only ever chose l = 100 d).
2. **The ramp**: at every Gamma of ``gammas`` (descending) the bed runs
   ``cycles`` cycles, each step starting from the previous step's final state
   (positions, velocities, spins; the drive's amplitude changes at phase 0,
   where the base is at rest position; contact history, tangential springs
   only, is cleared at each step). The kinks at the end of each step are
   :func:`dem.waves.kinks` of the bins' floor contact over its last
   ``record`` cycles.
3. **The transitions** (:func:`dem.analysis.kinks.vanish_events`): the steps
   with fewer kinks than the step before, with the smallest gap before (l),
   and h0/l; the result fits h0/l = slope Gamma + intercept through them
   (:func:`dem.analysis.kinks.spacing_fit`) beside the experiments' slope 0.27
   (zero near Gamma = 4.0) and Douady's 0.16 (Gamma - 4.2).

A ramp of one Gamma is a seeded run at that Gamma: ``gammas=[6.0]`` on the
Table 7.1 bed with 2 sections asks whether its two kinks (fig 7.5) last
there once seeded. The bins of every step go to the store
(``series/<key>.nc``, one Dataset ``step00``, ``step01``, ... each) and the
final bed to ``<key>_final.npz``.
"""
from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd

from bounceball.validation import GAMMA_MAX, check_int, check_real

from ..analysis import kinks as _kinks
from ..analysis import waves as _waves
from ..analysis.fields import container_frame
from ..scene import Scene
from .base import Plan, Runs, Study, StudyResult
from .phase_map import read_series, write_series
from .waves import _sizes, records, sized, sized_beds

__all__ = ["KinkSpacing", "KinkSpacingResult", "seed_sections", "lift_overlaps", "bed_state",
           "MIN_SECTION_D"]

SAMPLES_PER_CYCLE = 20          # the bins' 20 samples a cycle (ch. 3.4)
#: the narrowest section that may be seeded [mean diameters]: two 5 d bins
MIN_SECTION_D = 10.0
#: overlap [mean diameters] above which :func:`lift_overlaps` separates two discs
LIFT_TOLERANCE_D = 0.002


# --------------------------------------------------------------------------- seeding
def bed_state(sim) -> dict:
    """The state of ``sim`` in the container frame (x wrapped into [0, W) in a
    periodic bed): ``positions``, ``velocities`` (lab), ``spins``,
    ``diameters``; arrays copied, in the user's particle order."""
    sc = sim.scene
    return {"positions": container_frame(sim.positions, sim.base_offset, sc.width,
                                         bool(sc.periodic)),
            "velocities": np.array(sim.velocities), "spins": np.array(sim.spins),
            "diameters": 2.0 * np.array(sim.radii)}


def lift_overlaps(positions, radii, *, width: float, periodic: bool, d: float,
                  tolerance_d: float = LIFT_TOLERANCE_D, only=None,
                  max_passes: int = 10_000) -> tuple[np.ndarray, int]:
    """Discs lifted until no two overlap by more than ``tolerance_d`` x ``d``.

    Parameters
    ----------
    positions : array (N, 2)
        Centres [m], container frame.
    radii : array (N,)
    width : float
        Container width [m] (x is periodic over it when ``periodic``).
    periodic : bool
    d : float
        The mean diameter [m].
    tolerance_d : float
        Overlaps at most this many diameters are left (a bed's own contacts).
    only : callable or None
        ``only(i, j)`` (index arrays of pairs) -> bool array: which overlapping
        pairs need separating (None: all); pairs with a lifted disc always do.
    max_passes : int

    Returns
    -------
    (positions, n_lifted): the new centres and how many discs moved. Of each
    overlapping pair the upper disc (larger y) is raised until the two just
    touch; a pass raises every disc by the most any lower partner needs, and
    passes repeat until nothing overlaps: only upward moves, no spring energy.
    """
    from scipy.spatial import cKDTree
    pos = np.array(positions, dtype=float)
    r = np.asarray(radii, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 2 or r.shape != (pos.shape[0],):
        raise ValueError(f"positions must be (N, 2) and radii (N,), got {pos.shape} and {r.shape}")
    d = check_real("d", d, low=0.0, low_open=True)
    width = check_real("width", width, low=0.0, low_open=True)
    tol = check_real("tolerance_d", tolerance_d, low=0.0) * d
    max_passes = check_int("max_passes", max_passes, 1)
    moved = np.zeros(len(pos), bool)
    reach = 2.0 * float(r.max())
    for n_pass in range(max_passes):
        if periodic:
            x = np.mod(pos[:, 0], width)
            y0 = float(pos[:, 1].min())
            pts = np.column_stack([x, pos[:, 1] - y0])
            tree = cKDTree(pts, boxsize=[width, max(1.0, 4.0 * float(pts[:, 1].max()) + 1.0)])
        else:
            pts = pos
            tree = cKDTree(pts)
        pairs = tree.query_pairs(reach, output_type="ndarray")
        if pairs.size == 0:
            break
        i, j = pairs[:, 0], pairs[:, 1]
        dx = pos[j, 0] - pos[i, 0]
        if periodic:
            dx = (dx + 0.5 * width) % width - 0.5 * width
        dy = pos[j, 1] - pos[i, 1]
        rr = r[i] + r[j]
        over = rr - np.hypot(dx, dy)
        need = over > tol
        if only is not None and n_pass == 0:
            need &= np.asarray(only(i, j), bool) | moved[i] | moved[j]
        elif only is not None:
            need &= moved[i] | moved[j]
        if not need.any():
            break
        i, j, dx, dy, rr = i[need], j[need], dx[need], dy[need], rr[need]
        upper = np.where(dy >= 0, j, i)
        lower_dy = np.abs(dy)
        # raise the upper disc so that the pair just touches (|dx| < rr: they overlap)
        lift = np.sqrt(np.maximum(rr ** 2 - dx ** 2, 0.0)) - lower_dy + 1e-9 * d
        up = np.zeros(len(pos))
        np.maximum.at(up, upper, lift)
        pos[:, 1] += up
        moved |= up > 0
    else:
        raise ValueError(f"max_passes: discs still overlap after {max_passes} passes")
    return pos, int(moved.sum())


def seed_sections(a: dict, b: dict, *, width: float, sections: int, periodic: bool,
                  d: float, tolerance_d: float = LIFT_TOLERANCE_D) -> dict:
    """A bed of ``sections`` equal sections flying out of phase, from two states
    of one bed a cycle apart (step 1 of :class:`KinkSpacing`).

    Parameters
    ----------
    a, b : dict
        :func:`bed_state` of the bed at phase 0 of two successive cycles (at
        opposite points of its period-2 flight): ``positions`` (container
        frame), ``velocities``, ``spins``, ``diameters``, one particle order.
    width : float
        Container width [m].
    sections : int
        Sections seeded: section k spans [k W/n, (k+1) W/n); even ones come
        from ``a``, odd ones from ``b`` (each particle from the state its x in
        ``a`` falls in). A periodic bed needs an even number (the seam at
        x = 0 is a section boundary too).
    periodic : bool
    d : float
        The mean diameter [m].
    tolerance_d : float
        As :func:`lift_overlaps`, which separates the discs where the states meet.

    Returns
    -------
    dict: ``positions``, ``velocities``, ``spins``, ``diameters`` of the seeded
    bed, ``from_b`` (bool per particle), ``lifted`` (discs moved),
    ``boundaries`` (the seeded kinks' x [m]).
    """
    for name, s in (("a", a), ("b", b)):
        if not isinstance(s, dict) or any(k not in s for k in ("positions", "velocities",
                                                                "spins", "diameters")):
            raise TypeError(f"{name} must be a bed_state dict (positions, velocities, spins, "
                            f"diameters), got {type(s).__name__}")
    n = len(a["positions"])
    if len(b["positions"]) != n:
        raise ValueError(f"b must hold the same {n} particles as a, got {len(b['positions'])}")
    width = check_real("width", width, low=0.0, low_open=True)
    d = check_real("d", d, low=0.0, low_open=True)
    sections = check_int("sections", sections, 2)
    if periodic and sections % 2:
        raise ValueError(f"sections must be even in a periodic bed (the seam at x = 0 is a "
                         f"boundary too), got {sections}")
    L = width / sections
    xa = np.asarray(a["positions"], float)[:, 0]
    k = np.clip(np.floor(xa / L).astype(int), 0, sections - 1)
    from_b = (k % 2) == 1
    pick = from_b[:, None]
    pos = np.where(pick, b["positions"], a["positions"]).astype(float)
    vel = np.where(pick, b["velocities"], a["velocities"]).astype(float)
    spins = np.where(from_b, b["spins"], a["spins"]).astype(float)
    diam = np.asarray(a["diameters"], float)
    if not np.allclose(diam, b["diameters"]):
        raise ValueError("b must hold the same particles as a (diameters differ)")

    def cross(i, j):                # pairs where the two states meet
        return from_b[i] != from_b[j]

    pos, lifted = lift_overlaps(pos, 0.5 * diam, width=width, periodic=periodic, d=d,
                                tolerance_d=tolerance_d, only=cross)
    bounds = np.arange(0 if periodic else 1, sections) * L
    return {"positions": pos, "velocities": vel, "spins": spins, "diameters": diam,
            "from_b": from_b, "lifted": lifted, "boundaries": bounds}


# --------------------------------------------------------------------------- one ramp
def _step_kinks(ds, d: float) -> dict:
    kk = _waves.kinks(ds)
    return {"n_kinks": kk.n_kinks, "positions_over_d": (kk.positions / d).tolist(),
            "spacing_over_d": None if kk.spacing is None else kk.spacing / d,
            "period_two_bins": kk.period_two_bins}


def run_point(scene: str, gammas: list, seed: int, sections: int, cycles: int, record: int,
              seed_gamma: float, seed_cycles: int, width_d: float, h0_d: float,
              samples_per_cycle: int = SAMPLES_PER_CYCLE, stop_when_gone: bool = True,
              threads: int = 1, series: str | None = None) -> dict:
    """One ramp (a :func:`dem.run_sweep` worker): the sized scene (TOML text) of
    ``seed``, seeded with ``sections`` sections at ``seed_gamma`` after
    ``seed_cycles`` cycles (:func:`seed_sections`), then ``cycles`` cycles at
    each Gamma of ``gammas`` in turn, each from the previous step's end; the
    kinks over the last ``record`` cycles of each step. Returns the table row:
    the steps (JSON), the transitions (JSON), the seeded kinks, the cost.
    With ``stop_when_gone`` the ramp ends at the first step without kinks."""
    from ..simulation import Simulation
    sc0 = Scene.from_toml_text(scene).replace(seed=seed)
    d = sc0.d_mean
    S = samples_per_cycle
    flags: list = []
    steps_total = 0
    seconds = 0.0
    sim = Simulation(sc0.replace(gamma=seed_gamma), samples_per_cycle=S, threads=threads)
    res = sim.run(seed_cycles, progress=False)
    a = bed_state(sim)
    res2 = sim.run(seed_cycles + 1, progress=False)
    b = bed_state(sim)
    for r in (res, res2):
        flags += list(r.flags)
        steps_total += r.steps
        seconds += r.seconds
    steps_total += math.ceil(sc0.settle_time / sim.dt) if sc0.settle_time else 0
    seeded = seed_sections(a, b, width=sc0.width, sections=sections,
                           periodic=bool(sc0.periodic), d=d)
    state = {k: seeded[k] for k in ("positions", "velocities", "spins", "diameters")}
    steps, datasets = [], {}
    for i, g in enumerate(gammas):
        sim = Simulation.from_state(sc0.replace(gamma=g), state["positions"],
                                    state["velocities"], state["spins"], state["diameters"],
                                    samples_per_cycle=S, threads=threads)
        bins = _waves.BinSeries.for_simulation(sim, record, start_cycle=cycles - record)
        r = sim.run(cycles, observers=[bins], progress=False)
        flags += list(r.flags)
        steps_total += r.steps
        seconds += r.seconds
        ds = bins.dataset()
        steps.append({"gamma": float(g), **_step_kinks(ds, d)})
        datasets[f"step{i:02d}"] = ds
        state = bed_state(sim)
        if stop_when_gone and steps[-1]["n_kinks"] == 0:
            break
    events = _kinks.vanish_events([s["gamma"] for s in steps],
                                  [s["positions_over_d"] for s in steps], width=width_d,
                                  h0=h0_d, periodic=bool(sc0.periodic))
    with_kinks = [s["gamma"] for s in steps if s["n_kinks"] > 0]
    out = {"n_particles": sc0.n_particles, "periodic": bool(sc0.periodic),
           "seeded_kinks": len(seeded["boundaries"]),
           "seeded_positions_over_d": json.dumps((seeded["boundaries"] / d).tolist()),
           "lifted": seeded["lifted"], "steps": json.dumps(steps), "events": json.dumps(events),
           "n_kinks_first": steps[0]["n_kinks"], "n_kinks_last": steps[-1]["n_kinks"],
           "lowest_gamma_with_kinks": min(with_kinks) if with_kinks else None,
           "engine_flags": json.dumps(flags), "particle_steps": steps_total * sc0.n_particles,
           "seconds": seconds}
    if series is not None:
        write_series(series, datasets, scene=scene, seed=seed, gammas=list(gammas),
                     cycles=cycles, record=record, sections=sections)
        sim.snapshot(final_path(series))
        out["series_written"] = True
    return out


def final_path(series: str) -> str:
    """Where a ramp with series file ``series`` keeps its final bed (npz)."""
    return str(series)[:-3] + "_final.npz" if str(series).endswith(".nc") else f"{series}_final.npz"


def _descending(gammas) -> list:
    g = [float(v) for v in gammas]
    if any(b >= a for a, b in zip(g[:-1], g[1:], strict=True)):
        raise ValueError(f"gammas must be strictly descending (one ramp down, ch. 7.1; on the "
                         f"command line a comma list from the highest: 7,6.8,6.6), got {g}")
    return g


class KinkSpacing(Study):
    """The plan: for every bed (``widths`` x ``depths``), seed of ``seeds`` and
    number of ``sections``, one ramp down ``gammas`` of ``cycles`` cycles a
    step, seeded at ``seed_gamma`` (:mod:`dem.studies.kink_spacing`).

    Parameters
    ----------
    scene : dem.Scene
        The bed (e.g. ``dem.Scene.preset("table_7_1", width_d=400, h0_d=10,
        frequency=30)``: the experiments' 30 Hz in a bed wide enough for
        several spacings).
    gammas : sequence of float
        The ramp, strictly descending (fig 7.2: 7.0 down to 4.0).
    seeds : sequence of int
    sections : sequence of int
        Sections seeded per ramp, each >= 2 (even in a periodic bed) and at
        least :data:`MIN_SECTION_D` diameters wide: ``sections`` kinks
        periodic, ``sections - 1`` between walls.
    cycles : int
        Cycles per step (>= ``record``).
    record : int
        The last cycles of each step whose bins find its kinks (>= 4).
    seed_gamma : float, optional
        The Gamma of the seeding cycles (default ``gammas[0]``).
    seed_cycles : int
        Cycles at ``seed_gamma`` from the flat bed before the states are taken (>= 2).
    stop_when_gone : bool
        End a ramp at its first step without kinks (the steps below it are
        not run; :meth:`estimate` counts the whole ramp, an upper bound).
    widths, depths : sequence of float, optional
        W/d and h0/d (:meth:`dem.Scene.preset`; a thesis bed only).
    samples_per_cycle : int
        At least 20.
    """

    kind = "kink_spacing"

    def __init__(self, scene: Scene, *, gammas, seeds=(0,), sections=(2,), cycles: int = 20,
                 record: int = 8, seed_gamma: float | None = None, seed_cycles: int = 12,
                 stop_when_gone: bool = True, widths=None, depths=None,
                 samples_per_cycle: int = SAMPLES_PER_CYCLE):
        self._check_sweep(scene, gammas, seeds)
        self.gammas = _descending(self.gammas)
        self.cycles = check_int("cycles", cycles, 4)
        self.record = check_int("record", record, 4)
        if self.record > self.cycles:
            raise ValueError(f"record must be at most cycles = {self.cycles}, got {self.record}")
        self.seed_gamma = (self.gammas[0] if seed_gamma is None else
                           check_real("seed_gamma", seed_gamma, low=0.0, high=GAMMA_MAX,
                                      low_open=True))
        self.seed_cycles = check_int("seed_cycles", seed_cycles, 2)
        if not isinstance(stop_when_gone, (bool, np.bool_)):
            raise TypeError(f"stop_when_gone must be True or False, got {stop_when_gone!r}")
        self.stop_when_gone = bool(stop_when_gone)
        self.samples_per_cycle = check_int("samples_per_cycle", samples_per_cycle,
                                           _waves.MIN_SAMPLES_PER_CYCLE)
        if isinstance(sections, (str, bytes, float)) or (not hasattr(sections, "__iter__")
                                                          and not isinstance(sections, int)):
            raise ValueError(f"sections must be a sequence of integers >= 2, got {sections!r}")
        secs = [sections] if isinstance(sections, int) else list(sections)
        self.sections = [check_int("sections", s, 2) for s in secs]
        if not self.sections:
            raise ValueError("sections must not be empty")
        self.widths = _sizes("widths", widths)
        self.depths = _sizes("depths", depths)
        self._beds = [(w, h, sized(scene, w, h)) for w in self.widths for h in self.depths]
        for _, _, bed in self._beds:
            for s in self.sections:
                if bed.periodic and s % 2:
                    raise ValueError(f"sections must be even in a periodic bed (the seam at "
                                     f"x = 0 is a kink too), got {s}")
                if bed.width / s < MIN_SECTION_D * bed.d_mean:
                    raise ValueError(f"sections must leave sections of at least {MIN_SECTION_D:g} "
                                     f"d (W/d = {bed.width / bed.d_mean:g}), got {s}")

    settings = ("sections", "cycles", "record", "seed_gamma", "seed_cycles", "stop_when_gone",
                "widths",
                "depths", "samples_per_cycle")

    def plan(self, store=None) -> Plan:
        """The ramps (points for :func:`dem.run_sweep`): bed by bed, seed by
        seed, section count by section count."""
        runs = Runs(store)
        total = self.seed_cycles + 1 + self.cycles * len(self.gammas)
        for text, wd, hd, bed in sized_beds(self._beds):
            for s, n in self.grid(self.seeds, self.sections):
                runs.add({"scene": text, "gammas": list(self.gammas), "seed": s, "sections": n,
                          "cycles": self.cycles, "record": self.record,
                          "seed_gamma": self.seed_gamma, "seed_cycles": self.seed_cycles,
                          "width_d": wd, "h0_d": hd, "samples_per_cycle": self.samples_per_cycle,
                          "stop_when_gone": self.stop_when_gone},
                         bed.replace(gamma=self.seed_gamma, seed=s), total)
        return runs.plan(run_point, self.samples_per_cycle)

    def _params(self) -> dict:
        return {**super()._params(), "d_mean": self.scene.d_mean}


class KinkSpacingResult(StudyResult):
    """Kink spacing: ``table`` (one row per ramp: width_d, h0_d, seed,
    sections, the steps and transitions as JSON, cost, ``error``),
    :meth:`ramps`, :meth:`events`, :meth:`steps`, :meth:`unstable_at_seeding`,
    :meth:`series`,
    :meth:`summary` and :meth:`plot`."""

    kind = "kink_spacing"

    @property
    def ok(self) -> pd.DataFrame:
        """The ramps that finished without an error, in the plan's order."""
        t = self.table
        t = t[t["error"].isna()] if "error" in t else t
        if t.empty:
            raise ValueError("no ramp of this study finished without an error")
        return t.reset_index(drop=True)

    def ramps(self) -> list[dict]:
        """One record per ramp with its steps and transitions read back."""
        out = []
        for r in records(self.ok):
            out.append({"W_over_d": _whole(r["width_d"]), "h0_over_d": _whole(r["h0_d"]),
                        "seed": int(r["seed"]), "sections": int(r["sections"]),
                        "seeded_kinks": int(r["seeded_kinks"]), "lifted": int(r["lifted"]),
                        "n_particles": int(r["n_particles"]),
                        "periodic": bool(r["periodic"]), "cycles": int(r["cycles"]),
                        "record": int(r["record"]), "seed_gamma": r["seed_gamma"],
                        "flags": json.loads(r["engine_flags"]),
                        "steps": json.loads(r["steps"]), "events": json.loads(r["events"]),
                        "lowest_gamma_with_kinks": r["lowest_gamma_with_kinks"],
                        "seconds": r["seconds"]})
        return out

    def steps(self) -> pd.DataFrame:
        """One row per ramp step: W_over_d, h0_over_d, seed, sections, gamma,
        n_kinks, spacing_over_d (mean), min_gap_over_d."""
        rows = []
        for r in self.ramps():
            for s in r["steps"]:
                gaps = _kinks.kink_gaps(s["positions_over_d"], r["W_over_d"], r["periodic"])
                rows.append({"W_over_d": r["W_over_d"], "h0_over_d": r["h0_over_d"],
                             "seed": r["seed"], "sections": r["sections"], "gamma": s["gamma"],
                             "n_kinks": s["n_kinks"], "spacing_over_d": s["spacing_over_d"],
                             "min_gap_over_d": float(gaps.min()) if gaps.size else None})
        return pd.DataFrame(rows)

    def events(self) -> pd.DataFrame:
        """One row per transition (a step with fewer kinks than the one
        before): the ramp's W_over_d, h0_over_d, seed, sections and the
        :func:`dem.analysis.kinks.vanish_events` record (l in d)."""
        rows = [{"W_over_d": r["W_over_d"], "h0_over_d": r["h0_over_d"], "seed": r["seed"],
                 "sections": r["sections"], **e, "h0_over_l_mean": r["h0_over_d"] / e["l_mean"]}
                for r in self.ramps() for e in r["events"]]
        cols = ["W_over_d", "h0_over_d", "seed", "sections", "gamma", "gamma_before", "n_before",
                "n_after", "l_min", "l_mean", "h0_over_l", "h0_over_l_mean"]
        return pd.DataFrame(rows, columns=cols)

    def unstable_at_seeding(self) -> list[dict]:
        """The ramps whose first step ends with fewer kinks than were seeded:
        the seeded spacing l = W / sections did not last at the first Gamma
        (a bound, h0/l above what that Gamma allows, not a transition found by
        lowering Gamma; the seeding's own disturbance may share in it)."""
        out = []
        for r in self.ramps():
            first = r["steps"][0]
            if first["n_kinks"] < r["seeded_kinks"]:
                l_seed = r["W_over_d"] / r["sections"]
                out.append({"seed": r["seed"], "sections": r["sections"],
                            "W_over_d": r["W_over_d"], "h0_over_d": r["h0_over_d"],
                            "gamma": first["gamma"], "seeded_kinks": r["seeded_kinks"],
                            "n_kinks_first": first["n_kinks"], "l_seeded": l_seed,
                            "h0_over_l": r["h0_over_d"] / l_seed})
        return out

    def series(self, index: int = 0) -> dict:
        """The bins of every step of ramp ``index`` of :attr:`ok` (``step00``,
        ...) and ``final``, the path of its final bed."""
        index = check_int("index", index, 0)
        t = self.ok
        if index >= len(t):
            raise ValueError(f"index must be below the {len(t)} finished ramps, got {index}")
        path = t["series"].iloc[index] if "series" in t else None
        if path is None or (isinstance(path, float) and math.isnan(path)):
            raise ValueError("this study ran without a store: no series were kept")
        n = len(json.loads(t["steps"].iloc[index]))
        out = read_series(path, names=tuple(f"step{i:02d}" for i in range(n)))
        out["final"] = final_path(path)
        return out

    def summary(self) -> dict:
        """The ramps; per bed (W/d x h0/d) and Gamma the kinks per ramp; the
        transitions (Gamma, l/d before, h0/l), the spacing at which kinks
        vanished per bed, and the fit of h0/l against Gamma through all the
        transitions (:func:`dem.analysis.kinks.spacing_fit`; ``fit`` with l the
        smallest gap before, ``fit_mean_spacing`` with the mean gap) beside the
        experiments' 0.27 (Gamma - 4.0) and Douady's 0.16 (Gamma - 4.2), and
        :meth:`unstable_at_seeding`; with several depths, ``fit_by_depth``
        (the smallest-gap fit of each h0/d alone: the experiments' one line
        through h0/d 5.5-46.1 says they agree)."""
        ramps = self.ramps()
        beds: dict = {}
        for r in ramps:
            key = f"W{r['W_over_d']}_h{r['h0_over_d']}"
            b = beds.setdefault(key, {"W_over_d": r["W_over_d"], "h0_over_d": r["h0_over_d"],
                                      "ramps": 0, "kinks_by_gamma": {}, "events": []})
            b["ramps"] += 1
            tag = f"seed{r['seed']}_sections{r['sections']}"
            for s in r["steps"]:
                b["kinks_by_gamma"].setdefault(f"{s['gamma']:g}", {})[tag] = s["n_kinks"]
            b["events"] += [{"seed": r["seed"], "sections": r["sections"], **e}
                            for e in r["events"]]
        ev = self.events()
        g = ev["gamma"].to_numpy(float)
        fit = _kinks.spacing_fit(g, ev["h0_over_l"].to_numpy(float))
        fit_mean = _kinks.spacing_fit(g, ev["h0_over_l_mean"].to_numpy(float))
        by_depth = {f"{_whole(float(h)):g}": _kinks.spacing_fit(
            e["gamma"].to_numpy(float), e["h0_over_l"].to_numpy(float))
            for h, e in ev.groupby("h0_over_d")} if ev["h0_over_d"].nunique() > 1 else {}
        return {"ramps": int(len(self.table)), "failed": int(len(self.table) - len(ramps)),
                "protocol": ("seeded sections flying out of phase, then Gamma lowered step by "
                             "step from each step's final state; a transition is a step with "
                             "fewer kinks than the one before, l the smallest gap before it "
                             "(fit) or the mean gap before it (fit_mean_spacing)"),
                "beds": beds, "n_events": int(len(ev)), "fit": fit,
                "fit_mean_spacing": fit_mean, "fit_by_depth": by_depth,
                "unstable_at_seeding": self.unstable_at_seeding(),
                "first_events": [{"seed": r["seed"], "sections": r["sections"],
                                  "W_over_d": r["W_over_d"], "h0_over_d": r["h0_over_d"],
                                  **r["events"][0]} for r in ramps if r["events"]],
                "thesis": {"experiments": "h0/l slope 0.27, h0/l -> 0 near Gamma = 4.0 (fig 7.2,"
                                          " 30 Hz, h0/d 5.5-46.1)",
                           "douady": "h0/l = 0.16 (Gamma - 4.2)",
                           "table_7_1": "two kinks at Gamma = 6.0, 25 Hz (fig 7.5)"}}

    @classmethod
    def combine(cls, results) -> "KinkSpacingResult":
        """One result of several kink-spacing studies (e.g. one ramp plan per
        depth): tables joined, the first study's params with ``combined``,
        the number of studies."""
        results = list(results) if isinstance(results, (list, tuple)) else []
        if not results or not all(isinstance(r, cls) for r in results):
            raise TypeError("results must be a non-empty list or tuple of KinkSpacingResult")
        t = pd.concat([r.table for r in results], ignore_index=True)
        return cls(t, {**results[0].params, "combined": len(results)})

    def plot(self, ax=None):
        """h0/l of the transitions against Gamma with the thesis's laws
        (:func:`dem.plot.plot_kink_spacing`) and the fit through them."""
        from ..plot import plot_kink_spacing
        ev = self.events()
        if ev.empty:
            raise ValueError("no kink vanished in these ramps: nothing to draw")
        depth = ev["h0_over_d"].to_numpy(float) if ev["h0_over_d"].nunique() > 1 else None
        ax = plot_kink_spacing(ev["gamma"].to_numpy(float), ev["h0_over_l"].to_numpy(float), ax,
                               depth=depth)
        fit = _kinks.spacing_fit(ev["gamma"].to_numpy(float), ev["h0_over_l"].to_numpy(float))
        if fit["slope"] is not None:
            g = np.linspace(float(ev["gamma"].min()), float(ev["gamma"].max()), 20)
            ax.plot(g, fit["slope"] * g + fit["intercept"], "-", color="k", lw=1,
                    label=f"fit: {fit['slope']:.2f} $\\Gamma$ {fit['intercept']:+.2f}")
            ax.legend(fontsize=7, loc="lower right")
        return ax


def _whole(v):
    return int(v) if isinstance(v, float) and v.is_integer() else v


KinkSpacing.result = KinkSpacingResult
