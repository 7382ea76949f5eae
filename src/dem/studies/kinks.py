"""Kinks in a deep bed (thesis ch. 7.3, Table 7.1, figs 7.2, 7.5-7.7), optionally
between side walls with wall friction (ch. 7.3: which convection wins at a wall)::

    bed = dem.Scene.preset("table_7_1", width_d=200, h0_d=40)
    study = dem.studies.Kinks(bed, gammas=[6.5, 7.0], seeds=(0, 1), cycles=40, transient=8)
    print(study.estimate())
    result = study.run(store="runs/kinks", workers=2)
    result.summary()     # kinks per Gamma, spacing l and h0/l beside the thesis's laws
    result.plot()

Each run records three observers after ``transient`` cycles:
:class:`dem.waves.BinSeries` (-> :func:`dem.waves.kinks`: the number and
positions of the kinks and their spacing l), :class:`dem.fields.LongTermVelocity`
(-> :func:`dem.analysis.kinks.kink_flow`, fig 7.6; with walls
:func:`dem.analysis.kinks.wall_flows`) and :class:`dem.fields.PhaseVelocity` of
period 2 (-> :func:`dem.analysis.kinks.swap_correlation`, fig 7.7). The series
and the final bed go to the store. ``wall_friction`` replaces periodic sides
by walls of that friction mu_pw (k_s = k_n at the walls, and a time step of
0.08 of the caged period for their stiffer tangential spring; the particles
keep their own friction).
"""
from __future__ import annotations

import json
import math

import pandas as pd

from bounceball.validation import check_int, check_real

from ..analysis import fields as _fields
from ..analysis import kinks as _kinks
from ..analysis import waves as _waves
from ..scene import Scene
from .base import Plan, Runs, Study, StudyResult
from .phase_map import read_series, write_series
from .waves import records, _sizes, sized, sized_beds

__all__ = ["Kinks", "KinksResult"]

SAMPLES_PER_CYCLE = 20          # the bins' 20 samples a cycle (ch. 3.4)
#: the time step's fraction of the caged period with walls of k_s = k_n
WALL_DT_FRACTION = 0.08


def walled(scene: Scene, wall_friction: float | None) -> Scene:
    """``scene`` between side walls of friction ``wall_friction`` (k_s = k_n
    there, dt 0.08 of the caged period); the scene itself when None."""
    if wall_friction is None:
        return scene
    return scene.replace(lateral="walls", mu_pw=wall_friction, ks_ratio_pw=1.0,
                         dt_fraction=WALL_DT_FRACTION)


def kink_row(bins, ltv, blocks, pv, *, d: float, width: float, h0_d: float, gamma: float,
             walls: bool) -> dict:
    """The measures of one run from its recorded series: the kinks
    (:func:`dem.waves.kinks` of ``bins``), their spacing l and h0/l beside the
    thesis's laws, :func:`dem.analysis.kinks.kink_flow` of ``ltv`` and
    :func:`dem.analysis.kinks.swap_correlation` of ``pv``, and with ``walls``
    :func:`dem.analysis.kinks.wall_flows`; nested values as JSON text."""
    kk = _waves.kinks(bins)
    row = {"n_kinks": kk.n_kinks, "positions_over_d": json.dumps((kk.positions / d).tolist()),
           "spacing_over_d": None if kk.spacing is None else kk.spacing / d,
           "h0_over_l": None if kk.spacing is None else h0_d * d / kk.spacing,
           "experiments_h0_over_l": _kinks.h0_over_l(gamma, "experiments"),
           "douady_h0_over_l": _kinks.h0_over_l(gamma, "douady"),
           "period_two_bins": kk.period_two_bins,
           "kink_flow": json.dumps(_kinks.kink_flow(ltv, kk.positions, d, width)),
           "phase0_swap_correlation": _kinks.swap_correlation(pv),
           "walls": (json.dumps(_kinks.wall_flows(ltv, blocks, kk.positions, d, width))
                     if walls else None)}
    return row


def run_point(scene: str, gamma: float, seed: int, cycles: int, transient: int,
              width_d: float, h0_d: float, samples_per_cycle: int = SAMPLES_PER_CYCLE,
              block_cycles: int = 4, threads: int = 1, series: str | None = None) -> dict:
    """One run (a :func:`dem.run_sweep` worker): the sized scene (TOML text,
    ``width_d`` x ``h0_d``) at ``gamma`` and ``seed``; returns :func:`kink_row`
    with the run's cost; with ``series`` the bins, the long-term velocity (and
    its blocks), the phase velocity go there (netCDF) and the bed at the end to
    ``<series>_final.npz`` (fig 7.5)."""
    from ..simulation import Simulation
    sc = Scene.from_toml_text(scene).replace(gamma=gamma, seed=seed)
    sim = Simulation(sc, samples_per_cycle=samples_per_cycle, threads=threads)
    bins = _waves.BinSeries.for_simulation(sim, cycles - transient, start_cycle=transient)
    ltv = _fields.LongTermVelocity.for_simulation(sim, start_cycle=transient,
                                                  block_cycles=block_cycles)
    pv = _fields.PhaseVelocity.for_simulation(sim, (0.0,), reference="base", period=2,
                                              start_cycle=transient)
    res = sim.run(cycles, observers=[bins, ltv, pv], progress=False)
    walls = not sc.periodic
    ds = {"series": bins.dataset(), "ltv": ltv.dataset(), "pv": pv.dataset()}
    blocks = ltv.blocks() if walls else None
    out = kink_row(ds["series"], ds["ltv"], blocks, ds["pv"], d=sc.d_mean, width=sc.width,
                   h0_d=h0_d, gamma=gamma, walls=walls)
    out.update(n_particles=sc.n_particles, mu_pw=sc.mu_pw if walls else None,
               engine_flags=json.dumps(list(res.flags)),
               particle_steps=res.steps * sc.n_particles, seconds=res.seconds)
    if series is not None:
        if blocks is not None:
            ds["field_blocks"] = blocks
        write_series(series, ds, scene=scene, gamma=gamma, seed=seed, cycles=cycles,
                     transient=transient)
        sim.snapshot(final_path(series))
        out["series_written"] = True
    return out


def final_path(series: str) -> str:
    """Where a run with series file ``series`` keeps its final bed (npz snapshot)."""
    return str(series)[:-3] + "_final.npz" if str(series).endswith(".nc") else f"{series}_final.npz"


class Kinks(Study):
    """The plan: ``scene`` at every Gamma of ``gammas``, width of ``widths`` and
    depth of ``depths``, with every seed of ``seeds``; ``cycles`` cycles each,
    recorded after ``transient``.

    Parameters
    ----------
    scene : dem.Scene
        The bed (e.g. ``dem.Scene.preset("table_7_1")``: W/d = 200, h0/d = 40,
        frictionless, periodic, f = 25 Hz).
    gammas : sequence of float
    seeds : sequence of int
    cycles, transient : int
        Cycles per run and the first cycles left out (at least 4 recorded:
        the f/2 spectra need whole multiples of four cycles).
    widths, depths : sequence of float, optional
        W/d and h0/d (:meth:`dem.Scene.preset`; a thesis bed only).
    wall_friction : float, optional
        Side walls of this friction mu_pw instead of the scene's sides (ch. 7.3).
    samples_per_cycle : int
        At least 20.
    block_cycles : int
        Cycles per block of the long-term velocity (the walls' Delta y_w errors:
        with walls, at least 2 blocks of the recorded cycles).
    """

    kind = "kinks"

    def __init__(self, scene: Scene, *, gammas, seeds=(0,), cycles: int = 40, transient: int = 8,
                 widths=None, depths=None, wall_friction: float | None = None,
                 samples_per_cycle: int = SAMPLES_PER_CYCLE, block_cycles: int = 4):
        self._check_sweep(scene, gammas, seeds)
        self.cycles = check_int("cycles", cycles, 2)
        self.transient = check_int("transient", transient, 0)
        if self.cycles - self.transient < 4:
            raise ValueError(f"transient must leave at least 4 recorded cycles of cycles = "
                             f"{self.cycles}, got {self.transient}")
        self.widths = _sizes("widths", widths)
        self.depths = _sizes("depths", depths)
        self.wall_friction = (None if wall_friction is None else
                              check_real("wall_friction", wall_friction, low=0.0, high=10.0))
        self.samples_per_cycle = check_int("samples_per_cycle", samples_per_cycle,
                                           _waves.MIN_SAMPLES_PER_CYCLE)
        self.block_cycles = check_int("block_cycles", block_cycles, 1)
        if self.block_cycles > self.cycles - self.transient:
            raise ValueError(f"block_cycles must be at most the recorded cycles "
                             f"({self.cycles - self.transient}), got {self.block_cycles}")
        if self.wall_friction is not None and \
                2 * self.block_cycles > self.cycles - self.transient:
            raise ValueError(f"block_cycles must leave at least 2 blocks of the "
                             f"{self.cycles - self.transient} recorded cycles with walls (the "
                             f"error of Delta y_w), got {self.block_cycles}")
        self._beds = [(w, h, walled(sized(scene, w, h), self.wall_friction))
                      for w in self.widths for h in self.depths]

    rate = 8.0e6
    """Particle-steps per second of one thread for :meth:`estimate` without a
    store: the committed periodic Table 7.1 runs took 8.1e6 (8000
    discs), the walled ones 2.0e7 (``figures/bench_estimate.json``)."""
    settings = ("cycles", "transient", "widths", "depths", "wall_friction", "samples_per_cycle",
                "block_cycles")

    def plan(self, store=None) -> Plan:
        """The runs (points for :func:`dem.run_sweep`), Gamma by Gamma, seed by seed."""
        runs = Runs(store)
        for text, wd, hd, bed in sized_beds(self._beds):
            for g, s in self.grid(self.gammas, self.seeds):
                runs.add({"scene": text, "gamma": g, "seed": s, "cycles": self.cycles,
                          "transient": self.transient, "width_d": wd, "h0_d": hd,
                          "samples_per_cycle": self.samples_per_cycle,
                          "block_cycles": self.block_cycles},
                         bed.replace(gamma=g, seed=s), self.cycles)
        return runs.plan(run_point, self.samples_per_cycle)

    def _params(self) -> dict:
        return {**super()._params(), "d_mean": self.scene.d_mean}


class KinksResult(StudyResult):
    """Kinks: ``table`` (one row per run: gamma, seed, width_d, h0_d, n_kinks,
    positions, spacing, h0/l and the laws', the flow at the kinks and at the
    walls (JSON text), the swap correlation, cost, ``error``), :meth:`runs`,
    :meth:`wall_summary`, :meth:`series`, :meth:`summary` and :meth:`plot`."""

    kind = "kinks"

    @property
    def ok(self) -> pd.DataFrame:
        """The runs that finished without an error, in the plan's order."""
        t = self.table
        t = t[t["error"].isna()] if "error" in t else t
        if t.empty:
            raise ValueError("no run of this study finished without an error")
        return t.reset_index(drop=True)

    def runs(self) -> list[dict]:
        """One record per run with the nested values read back (``positions_over_d``,
        ``kink_flow``, ``walls`` as lists, ``flags`` the engine's), the bed's size
        as ``W_over_d``/``h0_over_d`` (the keys of fig 7.5-7.7's JSON)."""
        out = []
        for r in records(self.ok):
            row = {"gamma": r["gamma"], "seed": r["seed"], "n_particles": r["n_particles"],
                   "W_over_d": _whole(r["width_d"]), "h0_over_d": _whole(r["h0_d"]),
                   "cycles": r["cycles"],
                   "transient": r["transient"], "seconds": r["seconds"],
                   "flags": json.loads(r["engine_flags"]), "n_kinks": int(r["n_kinks"]),
                   "positions_over_d": json.loads(r["positions_over_d"]),
                   "spacing_over_d": r["spacing_over_d"], "h0_over_l": r["h0_over_l"],
                   "experiments_h0_over_l": r["experiments_h0_over_l"],
                   "douady_h0_over_l": r["douady_h0_over_l"],
                   "period_two_bins": int(r["period_two_bins"]),
                   "kink_flow": json.loads(r["kink_flow"]),
                   "phase0_swap_correlation": r["phase0_swap_correlation"]}
            if r.get("walls") is not None:
                row["wall_mu"] = r["mu_pw"]
                row["walls"] = json.loads(r["walls"])
            out.append(row)
        return out

    def wall_summary(self, near_d: float = _kinks.NEAR_KINK_D) -> dict | None:
        """:func:`dem.analysis.kinks.wall_summary` of the runs (None without walls)."""
        runs = self.runs()
        if not any("walls" in r for r in runs):
            return None
        return _kinks.wall_summary(runs, near_d)

    def series(self, index: int = 0) -> dict:
        """The recorded series of run ``index`` of :attr:`ok` (``series``: the bins,
        ``ltv``, ``pv``, with walls ``field_blocks``) and ``final``, the path of
        its final bed (for :func:`dem.plot.draw_bed`)."""
        index = check_int("index", index, 0)
        t = self.ok
        if index >= len(t):
            raise ValueError(f"index must be below the {len(t)} finished runs, got {index}")
        path = t["series"].iloc[index] if "series" in t else None
        if path is None or (isinstance(path, float) and math.isnan(path)):
            raise ValueError("this study ran without a store: no series were kept")
        out = read_series(path, names=("series", "ltv", "pv", "field_blocks"))
        out["final"] = final_path(path)
        return out

    def summary(self) -> dict:
        """Per Gamma: the runs, the kinks found per seed, the share of runs with
        kinks, the spacing l/d and h0/l (mean and sd over the runs with kinks)
        beside the experiments' 0.27 (Gamma - 4) and Douady's 0.16 (Gamma - 4.2),
        the vertical long-term velocity at the kinks against the bed's mean
        (runs where it is lower: particles go down at the kinks, fig 7.6), the
        swap correlation (fig 7.7; mean and sd); the two-ball check (ch. 7.2) and,
        with walls, :meth:`wall_summary`."""
        runs = self.runs()
        df = pd.DataFrame(runs)
        by: dict = {}
        for g, grp in df.groupby("gamma"):
            kinked = grp[grp["n_kinks"] > 0]
            flows = [f for fl in grp["kink_flow"] for f in fl]
            by[f"{g:g}"] = {
                "runs": int(len(grp)),
                "n_kinks_per_seed": {str(s): int(n) for s, n in zip(grp["seed"], grp["n_kinks"],
                                                                    strict=True)},
                "share_with_kinks": float(len(kinked) / len(grp)),
                "spacing_over_d": _mean_sd(kinked["spacing_over_d"]),
                "h0_over_l": _mean_sd(kinked["h0_over_l"]),
                "experiments_h0_over_l": float(_kinks.h0_over_l(float(g), "experiments")),
                "douady_h0_over_l": float(_kinks.h0_over_l(float(g), "douady")),
                "kinks_with_downflow": int(sum(f["v_at_kink_d_per_cycle"] < f["v_mean_d_per_cycle"]
                                               for f in flows)),
                "kinks": len(flows),
                "swap_correlation": _mean_sd(grp["phase0_swap_correlation"])}
        out = {"runs": int(len(self.table)), "failed": int(len(self.table) - len(df)),
               "by_gamma": by,
               "two_ball_check": _kinks.two_ball_check(
                   pd.DataFrame({"gamma": df["gamma"], "kinks": df["n_kinks"] > 0})),
               "thesis": {k: dict(v) for k, v in _kinks.THESIS_KINK_SPACING.items()}}
        walls = self.wall_summary()
        if walls is not None:
            out["walls"] = walls
        return out

    def plot(self, ax=None):
        """h0/l against Gamma with the thesis's laws (:func:`dem.plot.plot_kink_spacing`)."""
        from ..plot import plot_kink_spacing
        t = self.ok
        return plot_kink_spacing(t["gamma"].to_numpy(float),
                                 pd.to_numeric(t["h0_over_l"], errors="coerce").to_numpy(float),
                                 ax)


def _whole(v):
    """A size as an int when it is a whole number (200, not 200.0)."""
    return int(v) if isinstance(v, float) and v.is_integer() else v


def _mean_sd(values) -> dict | None:
    v = pd.to_numeric(pd.Series(list(values)), errors="coerce").dropna().to_numpy(float)
    if v.size == 0:
        return None
    return {"mean": float(v.mean()), "sd": float(v.std(ddof=1)) if v.size > 1 else None,
            "n": int(v.size)}


Kinks.result = KinksResult
