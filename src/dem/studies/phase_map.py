"""The phase map of a deep bed (thesis figs 3.7-3.8): which phenomena a bed shows
at each Gamma::

    study = dem.studies.PhaseMap(scene, gammas=np.arange(1.0, 7.01, 0.2), seeds=(0, 1, 2),
                                 cycles=60, transient=20)
    print(study.estimate())                 # the cost first
    result = study.run(store="runs/phase_map", workers=2)
    result.summary()                        # onsets and ends beside fig 3.8's ranges
    result.plot()

Each run is one :class:`dem.PhenomenaRecorder` over ``cycles`` cycles after
``transient``; its flags and evidence are the table's columns and its recorded
series are kept in the store (``series/<key>.nc``). The summary pools the seeds
per Gamma (:func:`dem.waves.phase_map`: the share of seeds flagging each
phenomenon) and reads off each phenomenon's Gamma range
(:func:`dem.waves.phenomenon_ranges`), beside the thesis's simulation ranges of
fig 3.8 (:data:`dem.waves.THESIS_RANGES`, the Table 3.1 bed) when the scene is
the Table 3.1 bed.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd

from bounceball.validation import check_int, check_real

from ..analysis import waves as _waves
from ..analysis.kinks import kink_columns, kinks_per_run
from ..analysis.recorder import PhenomenaRecorder
from ..scene import Scene
from .base import Plan, Runs, Study, StudyResult, with_series_columns

__all__ = ["PhaseMap", "PhaseMapResult", "write_series", "read_series", "standing_columns"]

SAMPLES_PER_CYCLE = 20          # the thesis's 20 bin samples a cycle (ch. 3.4)


def run_point(scene: str, gamma: float, seed: int, cycles: int, transient: int,
              samples_per_cycle: int = SAMPLES_PER_CYCLE, threads: int = 1,
              series: str | None = None) -> dict:
    """One run of the phase map (a :func:`dem.run_sweep` worker): the scene (TOML
    text) at ``gamma`` and ``seed``, recorded after ``transient`` cycles; returns
    the flags (one column per phenomenon), the evidence (``ev_<name>``), the
    flights' mean and median, the kinks (:func:`dem.analysis.kinks.kink_columns`:
    their number, positions, spacing) and the run's cost; the recorded series go
    to ``series`` (netCDF) when given."""
    from ..simulation import Simulation
    sc = Scene.from_toml_text(scene).replace(gamma=gamma, seed=seed)
    sim = Simulation(sc, samples_per_cycle=samples_per_cycle, threads=threads)
    rec = PhenomenaRecorder.for_simulation(sim, cycles=cycles, transient=transient)
    res = sim.run(cycles, observers=[rec], progress=False)
    found = rec.phenomena()
    out: dict = {k: found.flags.get(k) for k in _waves.PHENOMENA}
    out.update({f"ev_{k}": (None if v is None else float(v)) for k, v in found.evidence.items()})
    ft = found.flight_times()
    out.update(mean_flight=ft["mean"], median_flight=ft["median"], n_flights=ft["n"],
               surface_shape=found.surface.shape,
               surface_wavelength_d=found.surface.wavelength / sc.d_mean,
               standing_wavelength_d=found.standing.wavelength / sc.d_mean,
               **kink_columns(found.to_dict()["kinks_found"]), engine_flags="; ".join(res.flags),
               particle_steps=res.steps * sc.n_particles, seconds=res.seconds)
    if series is not None:
        write_series(series, found.datasets(), scene=scene, gamma=gamma, seed=seed,
                     cycles=cycles, transient=transient)
        out["series_written"] = True
    return out


def write_series(path, datasets: dict, **attrs) -> None:
    """The recorded series of one run in one netCDF file: each Dataset's
    variables and dimensions prefixed by its name (``series_vx``,
    ``profile_height`` ...), its attributes as JSON in ``<name>_attrs``;
    :func:`read_series` splits them again."""
    import json

    import xarray as xr
    parts = []
    for name, ds in datasets.items():
        p = f"{name}_"
        ren = {v: p + str(v) for v in ds.variables}
        ren.update({d: p + str(d) for d in ds.dims if d not in ds.variables})
        parts.append(ds.rename(ren).assign_attrs({}))
        attrs[f"{name}_attrs"] = json.dumps(ds.attrs, default=str)
    merged = xr.merge(parts, combine_attrs="drop") if parts else xr.Dataset()
    merged.attrs = {k: (json.dumps(v) if isinstance(v, (list, dict)) else v)
                    for k, v in attrs.items()}
    merged.to_netcdf(path)


def read_series(path, names=("series", "profile", "field_blocks")) -> dict:
    """The Datasets of :func:`write_series` (by default ``series``, ``profile``,
    ``field_blocks``: a phase-map run's; ``names``: those written)."""
    import json

    import xarray as xr
    with xr.open_dataset(path) as f:
        merged = f.load()
    out = {}
    for name in names:
        p = f"{name}_"
        keep = [v for v in merged.variables if str(v).startswith(p)]
        if not keep:
            continue
        ds = merged[[v for v in keep if v not in merged.dims]]
        ds = ds.rename({**{v: str(v)[len(p):] for v in ds.variables},
                        **{d: str(d)[len(p):] for d in ds.dims if d not in ds.variables}})
        ds.attrs = json.loads(merged.attrs.get(f"{name}_attrs", "{}"))
        out[name] = ds
    return out


def surface_profiles(path, d_mean: float, min_amplitude_d: float) -> tuple:
    """``(profiles, d_mean, floor)``: the surface profiles of one run's series
    file (``path``, :func:`write_series`), ``d_mean`` checked, and the wave
    detectors' amplitude floor ``min_amplitude_d`` x ``d_mean`` [m]."""
    d_mean = check_real("d_mean", d_mean, low=0.0, low_open=True)
    min_amplitude_d = check_real("min_amplitude_d", min_amplitude_d, low=0.0)
    prof = read_series(path, names=("profile",)).get("profile")
    if prof is None:
        raise ValueError(f"{path} holds no surface profiles")
    return prof, d_mean, min_amplitude_d * d_mean


def standing_columns(path, d_mean: float,
                     min_amplitude_d: float = _waves.STANDING_AMPLITUDE_D) -> dict:
    """The standing-wave columns of one run from its series file (``path``, of
    :func:`write_series`; the surface profiles): ``standing_f2`` and the
    ``ev_standing_*`` evidence of :func:`dem.waves.standing_wave` (amplitude floor
    ``min_amplitude_d`` x ``d_mean``), and ``standing_wavelength_d``, as
    :func:`run_point` now records them; for runs recorded before the detector."""
    prof, d_mean, floor = surface_profiles(path, d_mean, min_amplitude_d)
    sw = _waves.standing_wave(prof, min_amplitude=floor)
    ph = _waves.classify_phenomena(standing=sw)
    out: dict = {"standing_f2": ph.flags["standing_f2"]}
    out.update({f"ev_{k}": float(v) for k, v in ph.evidence.items()})
    out["standing_wavelength_d"] = sw.wavelength / d_mean
    return out


class PhaseMap(Study):
    """The plan of a phase map: ``scene`` at every Gamma of ``gammas`` with every
    seed of ``seeds``, ``cycles`` cycles each, recorded after ``transient``.

    Parameters
    ----------
    scene : dem.Scene
        The bed (e.g. ``dem.Scene.preset("table_3_1")``, or one of your own;
        :meth:`dem.Scene.preset` sizes a thesis bed with ``width_d``/``h0_d``).
    gammas : sequence of float
        Gamma values (>= 0).
    seeds : sequence of int
        Seeds of the initial state (one run per Gamma and seed).
    cycles, transient : int
        Cycles per run, and the first cycles left out of every measurement.
    samples_per_cycle : int
        At least 20 (the bin spectra of ch. 3.4).
    """

    kind = "phase_map"

    def __init__(self, scene: Scene, *, gammas, seeds=(0,), cycles: int = 60,
                 transient: int = 20, samples_per_cycle: int = SAMPLES_PER_CYCLE):
        self._check_sweep(scene, gammas, seeds)
        self.cycles = check_int("cycles", cycles, 2)
        self.transient = check_int("transient", transient, 0)
        if self.transient >= self.cycles - 7:
            raise ValueError(f"transient must leave at least 8 recorded cycles of cycles = "
                             f"{self.cycles} (the surface-wave detector's minimum), got "
                             f"{self.transient}")
        self.samples_per_cycle = check_int("samples_per_cycle", samples_per_cycle,
                                           _waves.MIN_SAMPLES_PER_CYCLE)

    settings = ("cycles", "transient", "samples_per_cycle")

    def plan(self, store=None) -> Plan:
        """The runs (points for :func:`dem.run_sweep`)."""
        runs, text = Runs(store), self.scene.to_toml()
        for g, s in self.grid(self.gammas, self.seeds):
            runs.add({"scene": text, "gamma": g, "seed": s, "cycles": self.cycles,
                      "transient": self.transient, "samples_per_cycle": self.samples_per_cycle},
                     self.scene.replace(gamma=g, seed=s), self.cycles)
        return runs.plan(run_point, self.samples_per_cycle)


class PhaseMapResult(StudyResult):
    """A phase map: ``table`` (one row per run: gamma, seed, flags, ``ev_*``
    evidence, flights, kinks, cost, ``error``), :meth:`shares`, :meth:`ranges`,
    :meth:`kinks`, :meth:`summary` and :meth:`plot`."""

    kind = "phase_map"

    @property
    def ok(self) -> pd.DataFrame:
        """The runs that finished without an error."""
        t = self.table
        return t[t["error"].isna()] if "error" in t else t

    def with_standing_waves(self, min_amplitude_d: float = _waves.STANDING_AMPLITUDE_D
                            ) -> "PhaseMapResult":
        """This result with the standing-wave columns (:func:`standing_columns`)
        computed again from every run's series file in the store (for a store
        recorded before :func:`dem.waves.standing_wave`, or another amplitude
        floor); nothing is rerun. Runs without a series file are left as they are
        (``standing_f2`` None)."""
        t = with_series_columns(
            self.table, lambda path, sc: standing_columns(path, sc.d_mean, min_amplitude_d),
            lambda sc: {"standing_f2": None})
        return type(self)(t, dict(self.params))

    def with_harmonic_waves(self, min_amplitude_d: float = _waves.STANDING_AMPLITUDE_D
                            ) -> "PhaseMapResult":
        """This result with the calibrated detector's columns at f/2 and f/4
        (:func:`dem.studies.waves.harmonic_columns`: ``harmonic_f4`` is the
        standing f/4 wave, its odd spatial harmonics changing sign every second
        cycle, centre-of-mass motion removed) computed from every run's series
        file in the store; nothing is rerun. Runs without a series file get
        ``harmonic_f2`` and ``harmonic_f4`` None. :meth:`summary` then adds
        ``f4_signals`` (:func:`dem.waves.f4_signals`)."""
        min_amplitude_d = check_real("min_amplitude_d", min_amplitude_d, low=0.0)
        from .waves import harmonic_columns
        t = with_series_columns(
            self.table, lambda path, sc: harmonic_columns(path, sc.d_mean, min_amplitude_d),
            lambda sc: {"harmonic_f2": None, "harmonic_f4": None})
        return type(self)(t, dict(self.params))

    def kinks(self) -> list[dict]:
        """Per run, seed by seed and Gamma by Gamma: gamma, seed and its kinks
        (``n``, ``positions_over_d``, ``spacing_over_d``, ``period_two_bins``;
        :func:`dem.analysis.kinks.kinks_per_run`): where fig 3.8's kink region
        puts them.

        Raises
        ------
        ValueError
            For a table without the kinks' positions (runs recorded before they
            were kept; ``figures/data/migrate_issue26.py`` added them to the
            committed store from the runs' own records).
        """
        t = self.ok
        if t.empty:
            raise ValueError("no run of this phase map finished without an error")
        return kinks_per_run(t.sort_values(["seed", "gamma"], kind="stable"))

    def shares(self) -> pd.DataFrame:
        """The share of seeds showing each phenomenon per Gamma (:func:`dem.waves.phase_map`)."""
        if self.ok.empty:
            raise ValueError("no run of this phase map finished without an error")
        return _waves.phase_map(self.ok)

    def ranges(self, level: float = 0.5) -> pd.DataFrame:
        """Each phenomenon's Gamma range where at least ``level`` of the seeds show it,
        beside fig 3.8's (:func:`dem.waves.phenomenon_ranges`)."""
        level = check_real("level", level, low=0.0, high=1.0, low_open=True)
        return _waves.phenomenon_ranges(self.shares(), level=level)

    def summary(self, level: float = 0.5) -> dict:
        """Per phenomenon its onset and end (the Gamma range of ``level`` of the
        seeds), the number of Gammas it was seen at (``standing_f2`` only when the
        runs recorded it), ``f2_signals`` (:func:`dem.waves.f2_signals`: the
        spectral f/2 range beside the standing wave's and Gamma'_1; absent for a
        store from before the standing-wave detector), and, for the Table 3.1 bed,
        the thesis's fig 3.8 range with a verdict: ``agrees`` when the onset is
        within one Gamma step of the thesis's, ``disagrees`` otherwise (``not
        seen`` when the phenomenon never reaches ``level``)."""
        rng = self.ranges(level)
        step = float(np.min(np.diff(sorted(set(self.ok["gamma"]))))) if \
            self.ok["gamma"].nunique() > 1 else math.inf
        thesis_bed = self.params.get("scene_name") == "table_3_1"
        out: dict = {"level": level, "gamma_step": step, "runs": int(len(self.table)),
                     "failed": int(len(self.table) - len(self.ok)), "phenomena": {}}
        for name, r in rng.iterrows():
            row = {"onset": r["onset"], "end": r["end"], "gammas_seen": int(r["gammas_seen"])}
            if thesis_bed:
                row.update(thesis_onset=r["thesis_onset"], thesis_end=r["thesis_end"])
                if r["onset"] is None:
                    row["verdict"] = "not seen"
                else:
                    row["verdict"] = ("agrees" if abs(r["onset"] - r["thesis_onset"]) <= step
                                      + 1e-9 else "disagrees")
            out["phenomena"][str(name)] = row
        both = _waves.f2_signals(self.ok, level=level)   # None for a store before standing_f2
        if both is not None:
            out["f2_signals"] = both
        f4 = _waves.f4_signals(self.ok, level=level)     # None without harmonic_f4
        if f4 is not None:
            out["f4_signals"] = f4
        return out

    def plot(self, ax=None, *, level: float = 0.5):
        """The map (:func:`dem.plot.plot_phase_map`), with fig 3.8's ranges for the
        Table 3.1 bed."""
        from ..plot import plot_phase_map
        return plot_phase_map(self.shares(), ax, thesis=self.params.get("scene_name")
                              == "table_3_1", level=level)


PhaseMap.result = PhaseMapResult
