"""Standing surface waves of a deep bed and their dispersion law (thesis ch. 6,
figs 6.13-6.15)::

    bed = dem.Scene.preset("table_6_1", width_d=200, h0_d=15)
    study = dem.studies.StandingWaves(bed, gammas=[3.0], frequencies=[10, 11, 12, 15],
                                      seeds=(0, 1, 2), cycles=60, transient=20)
    print(study.estimate())
    result = study.run(store="runs/waves", workers=2)
    result.summary()     # f/2 ranges and onsets per seed, lambda/d, the fit of fig 6.15
    result.plot()

Each run is one :class:`dem.PhenomenaRecorder` (as :class:`dem.studies.PhaseMap`'s)
at one Gamma, drive frequency f, bed width W/d and depth h0/d
(:meth:`dem.Scene.preset` sizes a thesis bed), recorded after ``transient``
cycles. Its table row holds the flags of fig 3.8, the evidence (``ev_*``), the
surface waves (``surface_*``: the temporal subharmonic, the number of peaks
and lambda/d), the kinks and the run's cost; the recorded series go to the
store (``series/<key>.nc``). The summary gives, per f, the Gamma range of f/2
waves (:func:`dem.waves.f2_range`) and its onset seed by seed
(:func:`dem.waves.onsets_per_seed`), lambda/d per (f, Gamma), and, at each
Gamma run at two or more frequencies, the fit of fig 6.15,
``lambda/d = lambda0/d + (g_eff/d) / f**2`` with standard errors
(:func:`dem.waves.dispersion_of_runs`), beside the thesis's lambda0/d = 19.3,
g_eff = 4.7 m/s^2 (and the f/2 range 1.4-3.6, or 1.8-3.6 with mu_pp = 1) for
the Table 6.1 bed.
"""
from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pandas as pd

from bounceball.validation import check_int, check_real

from ..analysis import fields as _fields
from ..analysis import waves as _waves
from ..analysis.kinks import kink_columns, kinks_per_run, two_ball_check
from ..analysis.recorder import PhenomenaRecorder
from ..scene import PRESETS, Scene
from .base import Plan, Runs, Study, StudyResult, with_series_columns
from .phase_map import surface_profiles, write_series

__all__ = ["StandingWaves", "StandingWavesResult", "sized", "record_row", "recalibrate_record",
           "records", "harmonic_columns", "HARMONIC_KEYS", "shape_columns",
           "shape_summary"]

SAMPLES_PER_CYCLE = 20          # the thesis's 20 bin samples a cycle (ch. 3.4)
SURFACE_KEYS = ("subharmonic", "n_peaks", "wavelength_over_d", "f2_fraction", "f4_fraction",
                "f2_significance", "f4_significance", "shape")


# --------------------------------------------------------------------------- sizes
def _sizes(name: str, values) -> list:
    if values is None:
        return [None]
    if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
        values = [values]
    out = [check_real(name, v, low=0.0, low_open=True, high=1e6) for v in values]
    if not out:
        raise ValueError(f"{name} must not be empty (None: the scene's own)")
    return out


def sized(scene: Scene, width_d: float | None = None, h0_d: float | None = None) -> Scene:
    """``scene`` resized to ``width_d`` x ``h0_d`` mean diameters by
    :meth:`dem.Scene.preset` (its preset's bed with every other field of
    ``scene`` kept: a width alone keeps the scene's N, a depth alone its
    width); the scene itself when both are None."""
    if width_d is None and h0_d is None:
        return scene
    if scene.name not in PRESETS:
        raise ValueError(f"widths and depths resize a thesis bed (Scene.preset); scene "
                         f"{scene.name!r} is not one of {list(PRESETS)}: size it yourself")
    base = Scene.preset(scene.name)
    skip = {"width", "n_particles", "extra"}
    overrides = {f.name: getattr(scene, f.name) for f in dataclasses.fields(scene)
                 if f.name not in skip and getattr(scene, f.name) != getattr(base, f.name)}
    if width_d is None:
        overrides["width"] = scene.width
    if h0_d is None:
        overrides["n_particles"] = scene.n_particles
    return Scene.preset(scene.name, width_d=width_d, h0_d=h0_d, **overrides)


def sized_beds(beds):
    """``(TOML text, W/d, h0/d, scene)`` of every ``(width_d, h0_d, scene)`` of
    ``beds`` (:func:`sized`), W/d and h0/d as :func:`size_labels`: the beds a
    sized study's plan runs."""
    for w, h, bed in beds:
        yield (bed.to_toml(), *size_labels(bed, w, h), bed)


def size_labels(scene: Scene, width_d, h0_d) -> tuple[float, float]:
    """W/d and h0/d of a bed: those given, else the scene's (h0/d = N / (W/d),
    the rule of :meth:`dem.Scene.preset`), rounded to 6 digits."""
    w = width_d if width_d is not None else round(scene.width / scene.d_mean, 6)
    h = h0_d if h0_d is not None else round(scene.n_particles / w, 6)
    return float(w), float(h)


# --------------------------------------------------------------------------- one run
def record_row(record: dict) -> dict:
    """The flat table row of one run's phenomena record
    (:meth:`dem.analysis.recorder.RunPhenomena.to_dict`: flags, evidence,
    flights, peaks, surface, kinks): one column per flag of
    :data:`dem.waves.PHENOMENA`, ``ev_<name>`` per evidence entry, the flights'
    ``mean_flight``/``median_flight``/``n_flights`` and ``flight_times`` (JSON),
    ``surface_<key>`` (lambda/d as ``surface_wavelength_d``), ``n_kinks``,
    ``kink_positions_d`` (JSON), ``kink_spacing_d``, ``period_two_bins`` and
    ``peaks`` (JSON)."""
    out: dict = {k: record["flags"].get(k) for k in _waves.PHENOMENA}
    out.update({f"ev_{k}": (None if v is None else float(v))
                for k, v in record["evidence"].items()})
    ft = np.asarray(record["flight_times"], dtype=float)
    out.update(mean_flight=float(ft.mean()) if ft.size else math.nan,
               median_flight=float(np.median(ft)) if ft.size else math.nan,
               n_flights=int(ft.size), flight_times=json.dumps(ft.tolist()))
    s = record["surface"]
    for k in SURFACE_KEYS:
        out["surface_wavelength_d" if k == "wavelength_over_d" else f"surface_{k}"] = s[k]
    st = record.get("standing")
    if st is not None:
        out.update(standing_wavelength_d=st["wavelength_over_d"],
                   standing_amplitude_d=st["amplitude_over_d"])
    out.update(kink_columns(record["kinks_found"]),
               peaks=json.dumps(record["peaks"], default=_waves_json))
    return out


def _waves_json(v):
    if isinstance(v, (np.bool_,)):
        return bool(v)
    if isinstance(v, (np.integer, np.floating)):
        return v.item()
    raise TypeError(type(v).__name__)


def recalibrate_record(record: dict, d_mean: float) -> dict:
    """A run record of before the current rules, with them applied from its own
    numbers (they only add conditions, so this is what the run would now give):
    ``long_flight`` and ``period_doubling`` from its flight times (the
    flight-rate rule), and the magnitude floors of ``convection`` (``|Delta y_w|`` >=
    :data:`dem.fields.CONVECTION_FLOOR` d/cycle) and ``mound`` (height >=
    :data:`dem.fields.MOUND_FLOOR` d). ``record``: flags at the top level, with
    ``evidence``, ``flight_times``, ``cycles`` and ``transient`` (the rows of the
    sweep table of ``figures/fig_dem_waves.py`` before the studies)."""
    out = dict(record)
    ev = dict(record["evidence"])
    if ev.get("dy_w") is not None:
        ev["dy_w_floor"] = _fields.CONVECTION_FLOOR * d_mean
        out["convection"] = _fields.WallConvection(ev["dy_w"], ev["dy_w_error"], 0,
                                                   ev["dy_w_floor"]).significant()
    if record.get("mound") and ev.get("mound_height") is not None:
        out["mound"] = bool(ev["mound_height"] >= _fields.MOUND_FLOOR * d_mean)
    ft = record["flight_times"]
    if len(ft) >= 4:
        ph = _waves.classify_phenomena(flights=pd.DataFrame({"flight_time": ft}),
                                       cycles=record["cycles"] - record["transient"])
        out.update(long_flight=ph.flags["long_flight"],
                   period_doubling=ph.flags["period_doubling"])
        ev["flights_per_cycle"] = ph.evidence["flights_per_cycle"]
    out["evidence"] = ev
    return out


def run_point(scene: str, gamma: float, seed: int, frequency: float, cycles: int,
              transient: int, width_d: float, h0_d: float,
              samples_per_cycle: int = SAMPLES_PER_CYCLE, threads: int = 1,
              series: str | None = None) -> dict:
    """One run of the study (a :func:`dem.run_sweep` worker): the sized scene
    (TOML text; ``width_d``/``h0_d`` are its size, checked) at ``gamma``,
    ``seed`` and drive ``frequency``; returns :func:`record_row` of its
    phenomena with the bed's N, d, friction and the run's cost; the recorded
    series go to ``series`` (netCDF) when given."""
    from ..simulation import Simulation
    sc = Scene.from_toml_text(scene).replace(gamma=gamma, seed=seed, frequency=frequency)
    if abs(sc.width / sc.d_mean - width_d) > 1e-6 * width_d:
        raise ValueError(f"width_d = {width_d} is not the scene's W/d = {sc.width / sc.d_mean}")
    sim = Simulation(sc, samples_per_cycle=samples_per_cycle, threads=threads)
    rec = PhenomenaRecorder.for_simulation(sim, cycles=cycles, transient=transient)
    res = sim.run(cycles, observers=[rec], progress=False)
    found = rec.phenomena()
    out = record_row(found.to_dict())
    out["convection_error"] = found.attrs.get("convection_error")
    out.update(n_particles=sc.n_particles, d_mean=sc.d_mean, mu_pp=sc.mu_pp,
               ks_ratio_pp=sc.ks_ratio_pp, engine_flags="; ".join(res.flags),
               particle_steps=res.steps * sc.n_particles, seconds=res.seconds)
    if series is not None:
        write_series(series, found.datasets(), scene=scene, gamma=gamma, seed=seed,
                     frequency=frequency, cycles=cycles, transient=transient)
        out["series_written"] = True
    return out


# --------------------------------------------------------------------------- re-analysis
#: The :class:`dem.waves.HarmonicWave` entries :func:`harmonic_columns` keeps,
#: per subharmonic (``harmonic_f2_<key>``, ``harmonic_f4_<key>``).
HARMONIC_KEYS = ("n_peaks", "swap", "p_value", "significance", "harmonic_share", "skewness",
                 "shape", "spikes", "drift")


def harmonic_columns(path, d_mean: float,
                     min_amplitude_d: float = _waves.STANDING_AMPLITUDE_D) -> dict:
    """The calibrated surface-wave detector (:func:`dem.waves.harmonic_wave`) on
    one run's series file (``path``, :func:`dem.studies.phase_map.write_series`;
    its surface profiles), at f/2 and f/4: ``harmonic_f2`` / ``harmonic_f4``
    (detected), ``harmonic_f2_wavelength_d``, ``harmonic_f2_amplitude_d`` and
    the entries :data:`HARMONIC_KEYS` (likewise ``harmonic_f4_*``); the
    amplitude floor is ``min_amplitude_d`` x ``d_mean`` (ch. 6, figs 6.13-6.15)."""
    prof, d_mean, floor = surface_profiles(path, d_mean, min_amplitude_d)
    out: dict = {}
    for harm, tag in (("f/2", "f2"), ("f/4", "f4")):
        hw = _waves.harmonic_wave(prof, harmonic=harm, min_amplitude=floor)
        out[f"harmonic_{tag}"] = hw.detected
        out[f"harmonic_{tag}_wavelength_d"] = hw.wavelength / d_mean
        out[f"harmonic_{tag}_amplitude_d"] = hw.amplitude / d_mean
        for k in HARMONIC_KEYS:
            v = getattr(hw, k)
            out[f"harmonic_{tag}_{k}"] = v if isinstance(v, str) else float(v)
    return out


def shape_columns(path, d_mean: float,
                  min_amplitude_d: float = _waves.STANDING_AMPLITUDE_D) -> dict:
    """The f/2 wave's shape (:func:`dem.waves.wave_shape`; fig 6.13: round at 25
    Hz, cusped at 10 Hz) from one run's series file (``path``,
    :func:`dem.studies.phase_map.write_series`; its surface profiles):
    ``shape`` (``"round"``, ``"cusped"``, ``"none"``) and the other entries
    of :meth:`dem.waves.WaveShape.to_dict` (lengths also over ``d_mean``), with
    the detection's amplitude floor ``min_amplitude_d`` x ``d_mean``; the
    older skewness label of :func:`dem.waves.harmonic_wave` (``skewness``,
    ``skewness_shape``: "round" or "cusp"), for comparison; and the
    aligned mean profile over one wavelength and the two extreme profiles, in
    mean diameters (``profile_x_d``, ``profile_d``, ``surface_x_d``,
    ``surface_d``)."""
    prof, d_mean, floor = surface_profiles(path, d_mean, min_amplitude_d)
    hw = _waves.harmonic_wave(prof, min_amplitude=floor)
    r = _waves.wave_shape(prof, min_amplitude=floor, wave=hw)
    out = r.to_dict(d_mean)
    out.update(skewness=float(hw.skewness), skewness_shape=hw.shape)
    out.update(profile_x_d=(r.x / d_mean).tolist(), profile_d=(r.profile / d_mean).tolist(),
               surface_x_d=(r.surface_x / d_mean).tolist(),
               surface_d=(r.surface / d_mean).tolist())
    return out


def shape_summary(shapes: list[dict], thesis: dict | None = None) -> dict:
    """Per drive frequency, the shapes of :meth:`StandingWavesResult.wave_shapes`
    over the seeds beside the thesis's (fig 6.13, :data:`dem.waves.THESIS_SHAPES`
    by default): ``seeds``, ``labels``, ``cusp_index`` and
    ``cusp_index_error`` per seed, their inverse-variance mean and its error
    (``mean``, ``mean_error``, over the seeds with a finite error) and the
    ``pooled`` shape it gives by :func:`dem.waves.wave_shape`'s rule (beyond
    :data:`dem.waves.SHAPE_MARGIN` errors of the threshold, else ``"none"``),
    ``sd`` over the seeds, ``n_peaks`` per seed, the ``thesis`` shape and a
    ``verdict``: ``"agrees"`` when the pooled shape or a seed's is the
    thesis's and none is the other, ``"disagrees"`` when one is the other,
    ``"not resolved"`` when neither the pooled nor any seed has a shape
    ("none": no wave, too weak, or within the margin of the threshold)."""
    if thesis is None:
        thesis = _waves.THESIS_SHAPES
    if not isinstance(thesis, dict):
        raise ValueError(f"thesis must be a dict of frequency -> shape, got {thesis!r}")
    if isinstance(shapes, (str, bytes, dict)) or not hasattr(shapes, "__iter__"):
        raise ValueError("shapes must be a list of per-run dicts (wave_shapes())")
    shapes = list(shapes)
    for r in shapes:
        if not isinstance(r, dict) or "frequency" not in r or "seed" not in r:
            raise ValueError("shapes must hold dicts with 'frequency' and 'seed' "
                             "(StandingWavesResult.wave_shapes())")
    out: dict = {}
    freqs = sorted({float(r["frequency"]) for r in shapes}, reverse=True)
    for f in freqs:
        rs = sorted((r for r in shapes if float(r["frequency"]) == f), key=lambda r: r["seed"])
        ci = np.array([_nan(r.get("cusp_index")) for r in rs])
        er = np.array([_nan(r.get("cusp_index_error")) for r in rs])
        ok = np.isfinite(ci) & np.isfinite(er) & (er > 0)
        w = 1.0 / er[ok] ** 2 if ok.any() else np.array([])
        labels = [r.get("shape") for r in rs]
        want = thesis.get(f)
        thr = _waves.CUSP_INDEX
        mean = float(np.sum(w * ci[ok]) / np.sum(w)) if ok.any() else None
        merr = float(1.0 / math.sqrt(np.sum(w))) if ok.any() else None
        pooled = "none"
        if mean is not None and merr is not None and abs(mean - thr) >= _waves.SHAPE_MARGIN * merr:
            pooled = "cusped" if mean > thr else "round"
        named = [x for x in labels + [pooled] if x in ("round", "cusped")]
        verdict = ("not resolved" if not named else "no thesis value" if want is None else
                   "agrees" if all(x == want for x in named) else "disagrees")
        out[f"{f:g}"] = {
            "seeds": [int(r["seed"]) for r in rs], "labels": labels,
            "reasons": [r.get("reason") for r in rs],
            "cusp_index": [_none(float(v)) for v in ci],
            "cusp_index_error": [_none(float(v)) for v in er],
            "asymmetry": [_none(_nan(r.get("asymmetry"))) for r in rs],
            "n_peaks": [_none(_nan(r.get("n_peaks"))) for r in rs],
            "mean": mean, "mean_error": merr, "pooled": pooled,
            "sd": float(np.nanstd(ci, ddof=1)) if np.isfinite(ci).sum() > 1 else None,
            "threshold": thr, "thesis": want, "verdict": verdict}
    return out


def _nan(v) -> float:
    return math.nan if v is None else float(v)


# --------------------------------------------------------------------------- the study
def _check_cycles(cycles, transient) -> tuple[int, int]:
    cycles = check_int("cycles", cycles, 2)
    transient = check_int("transient", transient, 0)
    if transient >= cycles - 7:
        raise ValueError(f"transient must leave at least 8 recorded cycles of cycles = "
                         f"{cycles} (the surface-wave detector's minimum), got {transient}")
    return cycles, transient


class StandingWaves(Study):
    """The plan: ``scene`` at every Gamma of ``gammas``, drive frequency of
    ``frequencies``, width of ``widths`` and depth of ``depths``, with every
    seed of ``seeds``; ``cycles`` cycles each, recorded after ``transient``.

    Parameters
    ----------
    scene : dem.Scene
        The bed (e.g. ``dem.Scene.preset("table_6_1", width_d=200, h0_d=15)``).
    gammas : sequence of float
        Gamma values (>= 0).
    frequencies : sequence of float, optional
        Drive frequencies f [Hz] (> 0); default the scene's.
    seeds : sequence of int
        Seeds of the initial state.
    cycles, transient : int
        Cycles per run, and the first cycles left out (at least 8 recorded).
    widths, depths : sequence of float, optional
        W/d and h0/d of the bed (:meth:`dem.Scene.preset`; a thesis bed only);
        default the scene's size.
    samples_per_cycle : int
        At least 20 (the bin spectra of ch. 3.4).
    """

    kind = "standing_waves"

    def __init__(self, scene: Scene, *, gammas, frequencies=None, seeds=(0,), cycles: int = 60,
                 transient: int = 20, widths=None, depths=None,
                 samples_per_cycle: int = SAMPLES_PER_CYCLE):
        self._check_sweep(scene, gammas, seeds)
        if frequencies is None:
            frequencies = [scene.frequency]
        if isinstance(frequencies, (str, bytes)) or not hasattr(frequencies, "__iter__"):
            frequencies = [frequencies]
        self.frequencies = [check_real("frequencies", f, low=0.0, low_open=True, high=1e4)
                            for f in frequencies]
        if not self.frequencies:
            raise ValueError("frequencies must not be empty (None: the scene's own)")
        self.cycles, self.transient = _check_cycles(cycles, transient)
        self.widths = _sizes("widths", widths)
        self.depths = _sizes("depths", depths)
        self._beds = [(w, h, sized(scene, w, h)) for w in self.widths for h in self.depths]
        self.samples_per_cycle = check_int("samples_per_cycle", samples_per_cycle,
                                           _waves.MIN_SAMPLES_PER_CYCLE)

    settings = ("frequencies", "cycles", "transient", "widths", "depths", "samples_per_cycle")

    def plan(self, store=None) -> Plan:
        """The runs, bed by bed and seed by seed (an interrupted sweep leaves whole seeds)."""
        runs = Runs(store)
        for text, wd, hd, bed in sized_beds(self._beds):
            for s, g, f in self.grid(self.seeds, self.gammas, self.frequencies):
                runs.add({"scene": text, "gamma": g, "seed": s, "frequency": f,
                          "cycles": self.cycles, "transient": self.transient,
                          "width_d": wd, "h0_d": hd, "samples_per_cycle": self.samples_per_cycle},
                         bed.replace(gamma=g, seed=s, frequency=f), self.cycles)
        return runs.plan(run_point, self.samples_per_cycle)

    def _params(self) -> dict:
        return {**super()._params(), "d_mean": self.scene.d_mean, "mu_pp": self.scene.mu_pp,
                "ks_ratio_pp": self.scene.ks_ratio_pp}


def _within(value, error, target) -> str:
    if value is None or error is None:
        return "no error"
    return "agrees" if abs(value - target) <= 2.0 * error else "disagrees"


class StandingWavesResult(StudyResult):
    """Standing waves: ``table`` (one row per run: gamma, frequency, seed,
    width_d, h0_d, the flags, ``ev_*``, ``surface_*``, kinks, cost, ``error``),
    :meth:`wavelengths`, :meth:`kinks`, :meth:`f2_range`, :meth:`onsets`,
    :meth:`dispersion`, :meth:`summary` and :meth:`plot`."""

    kind = "standing_waves"

    @property
    def ok(self) -> pd.DataFrame:
        """The runs that finished without an error, bed by bed, seed by seed,
        Gamma by Gamma (the order of the plan)."""
        t = self.table
        t = t[t["error"].isna()] if "error" in t else t
        if t.empty:
            raise ValueError("no run of this study finished without an error")
        keys = [k for k in ("width_d", "h0_d", "seed", "gamma", "frequency") if k in t]
        return t.sort_values(keys, kind="stable").reset_index(drop=True)

    def _select(self, frequency=None, gamma=None) -> pd.DataFrame:
        t = self.ok
        if frequency is not None:
            t = t[t["frequency"] == check_real("frequency", frequency, low=0.0, low_open=True)]
        if gamma is not None:
            t = t[t["gamma"] == check_real("gamma", gamma, low=0.0)]
        return t

    @property
    def diameter(self) -> float:
        """The mean diameter d [m] of the bed."""
        if "d_mean" in self.params:
            return float(self.params["d_mean"])
        return float(self.ok["d_mean"].iloc[0])

    def wavelengths(self) -> list[dict]:
        """Per run: gamma, frequency, seed and its surface waves (the temporal
        ``subharmonic``, ``n_peaks``, ``wavelength_over_d``, the f/2 and f/4
        power fractions and significances, the mean ``shape``)."""
        t = self.ok
        cols = {("surface_wavelength_d" if k == "wavelength_over_d" else f"surface_{k}"): k
                for k in SURFACE_KEYS}
        rec = t[["gamma", "frequency", "seed", *cols]].rename(columns=cols)
        return records(rec)

    def kinks(self) -> list[dict]:
        """Per run: gamma, seed and its kinks (``n``, ``positions_over_d``,
        ``spacing_over_d``, ``period_two_bins``; :func:`dem.analysis.kinks.kinks_per_run`)."""
        return kinks_per_run(self.ok)

    def f2_range(self, frequency=None) -> dict | None:
        """The Gamma range of f/2 waves (:func:`dem.waves.f2_range`) of the runs
        at ``frequency`` (all runs when None)."""
        return _waves.f2_range(self._select(frequency))

    def onsets(self, frequency=None) -> dict:
        """Every phenomenon's Gamma range seed by seed and its spread over the
        seeds (:func:`dem.waves.onsets_per_seed`) at ``frequency`` (all when None)."""
        return _waves.onsets_per_seed(self._select(frequency))

    def dispersion(self, gamma=None) -> dict | None:
        """The fit of fig 6.15 over the runs at ``gamma`` (all when None) whose
        surface alternates (:func:`dem.waves.dispersion_of_runs`)."""
        return _waves.dispersion_of_runs(self._select(gamma=gamma), diameter=self.diameter)

    def two_ball_check(self) -> list[dict]:
        """:func:`dem.analysis.kinks.two_ball_check` of the runs."""
        return two_ball_check(self.ok)

    def with_harmonic_waves(self, min_amplitude_d: float = _waves.STANDING_AMPLITUDE_D
                            ) -> "StandingWavesResult":
        """This result with the calibrated detector's columns
        (:func:`harmonic_columns`) computed from every run's series file in the
        store, and ``periodic`` from each run's scene; nothing is rerun. Runs
        without a series file keep ``harmonic_f2`` None."""
        def columns(path, sc):
            return {"periodic": bool(sc.periodic),
                    **harmonic_columns(path, sc.d_mean, min_amplitude_d)}

        t = with_series_columns(self.table, columns, lambda sc: {
            "periodic": bool(sc.periodic), "harmonic_f2": None, "harmonic_f4": None})
        return type(self)(t, dict(self.params))

    def wave_shapes(self, min_amplitude_d: float = _waves.STANDING_AMPLITUDE_D) -> list[dict]:
        """Per run (``gamma``, ``frequency``, ``seed``, ``width_d``, ``h0_d``): the
        f/2 wave's shape from its series file in the store
        (:func:`shape_columns`; fig 6.13), or ``shape`` None without one;
        nothing is rerun."""
        import os
        out = []
        for _, r in self.ok.iterrows():
            row: dict = {k: float(r[k]) for k in ("gamma", "frequency", "width_d", "h0_d") if k in r}
            row["seed"] = int(r["seed"])
            path = r.get("series")
            if isinstance(path, str) and os.path.exists(path):
                sc = Scene.from_toml_text(r["scene"])
                row.update(shape_columns(path, sc.d_mean, min_amplitude_d))
            else:
                row["shape"] = None
            out.append(row)
        return out

    def dispersion_quantised(self, gamma=None, source: str = "harmonic") -> dict | None:
        """Fig 6.15's fit with the wavelengths quantised to W/n, beside the plain
        fit, and each run's n against the thesis's law
        (:func:`dem.waves.dispersion_quantised_of_runs`) over the runs at
        ``gamma`` (all when None); ``source="harmonic"`` needs
        :meth:`with_harmonic_waves` first."""
        t = self._select(gamma=gamma)
        if source == "harmonic" and "harmonic_f2" not in t:
            raise ValueError("source='harmonic' needs the detector's columns: call "
                             "with_harmonic_waves() first")
        if "periodic" not in t:
            t = t.assign(periodic=[bool(Scene.from_toml_text(x).periodic) for x in t["scene"]])
        return _waves.dispersion_quantised_of_runs(t, diameter=self.diameter, source=source)

    def _thesis_f2(self) -> tuple | None:
        if self.params.get("scene_name") != "table_6_1":
            return None
        friction = (self.params.get("mu_pp") or 0) > 0 and (self.params.get("ks_ratio_pp") or 0) > 0
        return _waves.THESIS_F2_RANGE["mu_pp_1" if friction else "mu_pp_0"]

    def summary(self) -> dict:
        """Per frequency: the f/2 Gamma range (spectral) and, when the runs recorded
        it, the standing wave's (``standing_f2_range``, :func:`dem.waves.f2_signals`)
        beside Gamma'_1, the f/2 onset per seed (with mean and
        sd over seeds) and lambda/d per Gamma (mean, sd over seeds, runs with f/2
        waves); per Gamma run at >= 2 frequencies, the dispersion fit of fig 6.15.
        For the Table 6.1 bed the thesis's f/2 range and fit beside them, with a
        verdict (the range: ``agrees`` when the onset is within one Gamma step;
        the fit: within 2 standard errors)."""
        t = self.ok
        thesis_f2 = self._thesis_f2()
        gammas = sorted(set(t["gamma"]))
        step = float(np.min(np.diff(gammas))) if len(gammas) > 1 else math.inf
        out: dict = {"runs": int(len(self.table)), "failed": int(len(self.table) - len(t)),
                     "beds": [list(b) for b in sorted({(float(w), float(h)) for w, h in
                                                       zip(t["width_d"], t["h0_d"], strict=True)})],
                     "by_frequency": {}, "dispersion": {}}
        for f in sorted(set(t["frequency"])):
            sel = self._select(frequency=f)
            rng = _waves.f2_range(sel)
            on = _waves.onsets_per_seed(sel)
            row: dict = {"f2_range": rng,
                         "f2_onset_per_seed": {str(s): v.get("f2_waves", {}).get("onset")
                                               for s, v in on["per_seed"].items()},
                         "f2_onset_spread": on["spread"]["f2_waves"]["onset"],
                         "wavelength_over_d": [
                             {"gamma": float(g), "runs": int(len(grp)),
                              "runs_with_f2": int((grp["surface_subharmonic"] == "f/2").sum()),
                              "mean": float(grp["surface_wavelength_d"].mean()),
                              "sd": (float(grp["surface_wavelength_d"].std(ddof=1))
                                     if len(grp) > 1 else None)}
                             for g, grp in sel.groupby("gamma")]}
            both = _waves.f2_signals(sel)     # None for a store before standing_f2
            if both is not None:
                row["standing_f2_range"] = both["standing"]
                row["gamma1_prime"] = both["gamma1_prime"]
                row["standing_end_minus_gamma1_prime"] = both["standing_end_minus_gamma1_prime"]
            if thesis_f2 is not None:
                row["thesis_f2_range"] = list(thesis_f2)
                row["verdict"] = ("not seen" if rng is None or rng["onset"] is None else
                                  "agrees" if abs(rng["onset"] - thesis_f2[0]) <= step + 1e-9
                                  else "disagrees")
            out["by_frequency"][f"{f:g}"] = row
        for g in gammas:
            if self._select(gamma=g)["frequency"].nunique() < 2:
                continue
            fit = self.dispersion(gamma=g)
            if fit is not None and self.params.get("scene_name") == "table_6_1":
                th = _waves.THESIS_DISPERSION
                fit["thesis"] = dict(th)
                fit["verdict"] = {
                    "lambda0_over_d": _within(fit["lambda0_over_d"], fit["lambda0_over_d_error"],
                                              th["lambda0_over_d"]),
                    "g_eff_m_s2": _within(fit["g_eff_m_s2"], fit["g_eff_m_s2_error"],
                                          th["g_eff_m_s2"])}
            out["dispersion"][f"{g:g}"] = fit
        return out

    def plot(self, ax=None):
        """lambda/d against f with the fit and the thesis's law (fig 6.15) when the
        runs span two or more frequencies with f/2 waves, else lambda/d against
        Gamma (fig 6.14) (:func:`dem.plot.plot_wavelengths`)."""
        from ..plot import plot_wavelengths
        return plot_wavelengths(self.ok, ax, diameter=self.diameter,
                                thesis=self.params.get("scene_name") == "table_6_1")


def _none(v):
    return None if v is None or (isinstance(v, float) and math.isnan(v)) else v


def records(df: pd.DataFrame) -> list[dict]:
    """Rows as plain Python values (numpy scalars unwrapped, NaN as None)."""
    out = []
    for r in df.to_dict(orient="records"):
        out.append({k: _none(v.item() if isinstance(v, np.generic) else v) for k, v in r.items()})
    return out


StandingWaves.result = StandingWavesResult
