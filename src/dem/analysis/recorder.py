"""One recorder for the phenomena of the thesis's phase map (figs 3.7-3.8).

Attach a :class:`PhenomenaRecorder` to a run and ask it what the bed did::

    sim = dem.Simulation(scene)
    rec = dem.PhenomenaRecorder.for_simulation(sim, cycles=60, transient=20)
    sim.run(60, observers=[rec])
    found = rec.phenomena()          # a RunPhenomena: flags, evidence, summary(), plot()
    found.summary()                  # one row per phenomenon with the number behind it

It records, after ``transient`` cycles, everything the detectors of
:mod:`dem.waves` and :mod:`dem.fields` need:

- the floor's normal force at every sample, for the flights and the period
  (:func:`dem.measure.detect_flights`, the thesis's method of ch. 3.2);
- the mass-averaged velocity of vertical bins about 5 d wide (3.4)
  (:class:`dem.waves.BinSeries`), for the bin spectra and kinks;
- the free-surface profile once a cycle (:class:`dem.fields.SurfaceProfile`),
  for surface waves and the mound;
- the long-term velocity field in blocks of cycles
  (:class:`dem.fields.LongTermVelocity`), for side-wall convection (3.3) with
  its error (walled beds only).

:meth:`PhenomenaRecorder.phenomena` joins them in
:func:`dem.waves.classify_phenomena`. The recorded series are kept
(:meth:`RunPhenomena.datasets`, xarray), so thresholds can be applied again
without rerunning. SI units inside; lengths in mean diameters ``d`` in the
summary.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from bounceball.validation import check_int, check_real

from . import fields as _fields
from . import measure as _measure
from . import waves as _waves

__all__ = ["PhenomenaRecorder", "RunPhenomena"]


@dataclass(frozen=True, eq=False)
class RunPhenomena:
    """What one run showed (returned by :meth:`PhenomenaRecorder.phenomena`).

    Attributes
    ----------
    flags : dict
        Each name of :data:`dem.waves.PHENOMENA` -> True/False (None: not
        measurable in this bed, e.g. side-wall convection in a periodic bed).
    evidence : dict
        The numbers behind the flags (significances, ``dy_w`` with its error,
        the mound height, the kink count ...; see :func:`dem.waves.classify_phenomena`).
    flights : pandas.DataFrame
        Flights after the transient (:func:`dem.measure.detect_flights`).
    peaks : pandas.DataFrame
        Subharmonic peaks of the bin spectra (:func:`dem.waves.subharmonic_peaks`).
    surface : dem.waves.SurfaceWaves
    standing : dem.waves.StandingWave or None
        The standing f/2 wave, centre-of-mass motion removed (:func:`dem.waves.standing_wave`).
    kinks : dem.waves.Kinks
    convection : dem.fields.WallConvection or None
    mound : dict or None
    diameter : float
        The bed's mean diameter [m] (lengths in the summary are in it).
    series, profile, field_blocks : xarray.Dataset or None
        The recorded bin series, surface profiles and long-term velocity blocks.
    """

    flags: dict
    evidence: dict
    flights: pd.DataFrame
    peaks: pd.DataFrame
    surface: Any
    kinks: Any
    convection: Any
    mound: dict | None
    diameter: float
    series: Any = None
    profile: Any = None
    field_blocks: Any = None
    attrs: dict = field(default_factory=dict)
    standing: Any = None

    @property
    def present(self) -> list:
        """The phenomena flagged, in the order of :data:`dem.waves.PHENOMENA`."""
        return [k for k in _waves.PHENOMENA if self.flags.get(k)]

    def flight_times(self) -> dict:
        """Mean, median and spread of the flights [T] and their number."""
        f = self.flights["flight_time"].to_numpy(float) if len(self.flights) else np.zeros(0)
        return {"mean": float(f.mean()) if f.size else math.nan,
                "median": float(np.median(f)) if f.size else math.nan,
                "std": float(f.std(ddof=1)) if f.size > 1 else math.nan, "n": int(f.size)}

    def summary(self) -> pd.DataFrame:
        """One row per phenomenon: ``phenomenon``, ``detected`` (True/False/None)
        and ``evidence`` (the evidence entries that belong to it, as text)."""
        rows = []
        for name in _waves.PHENOMENA:
            keys = [k for k in self.evidence if _EVIDENCE.get(name, lambda key: False)(k)]
            ev = ", ".join(f"{k} = {_fmt(self.evidence[k])}" for k in keys)
            rows.append({"phenomenon": name, "detected": self.flags.get(name), "evidence": ev})
        return pd.DataFrame(rows)

    def to_dict(self) -> dict:
        """A JSON-able record of the run's phenomena (flags, evidence, flights, surface
        waves, kinks), lengths in diameters."""
        d = self.diameter
        s, k = self.surface, self.kinks
        return {"flags": dict(self.flags),
                "evidence": {key: (None if v is None else float(v))
                             for key, v in self.evidence.items()},
                "flight_times": self.flights["flight_time"].round(4).tolist(),
                "flights": self.flight_times(),
                "peaks": self.peaks.to_dict("records"),
                "surface": {"subharmonic": s.subharmonic, "n_peaks": s.n_peaks,
                            "wavelength_over_d": s.wavelength / d, "f2_fraction": s.f2_fraction,
                            "f4_fraction": s.f4_fraction, "f2_significance": s.f2_significance,
                            "f4_significance": s.f4_significance, "shape": s.shape},
                "standing": None if self.standing is None else {
                    "detected": self.standing.detected, "n_peaks": _json_float(self.standing.n_peaks),
                    "wavelength_over_d": _json_float(self.standing.wavelength / d),
                    "swap": self.standing.swap, "swap_share": self.standing.swap_share,
                    "significance": self.standing.significance,
                    "p_value": self.standing.p_value,
                    "amplitude_over_d": self.standing.amplitude / d,
                    "long_wave": self.standing.long_wave,
                    "uniform_swap": self.standing.uniform_swap},
                "kinks_found": {"n": k.n_kinks, "positions_over_d": (k.positions / d).tolist(),
                                "spacing_over_d": None if k.spacing is None else k.spacing / d,
                                "period_two_bins": k.period_two_bins}}

    def datasets(self) -> dict:
        """The recorded series as xarray Datasets (``series``, ``profile``,
        ``field_blocks``; those recorded), e.g. for :func:`dem.fields.save_field`-style files."""
        return {k: v for k, v in (("series", self.series), ("profile", self.profile),
                                  ("field_blocks", self.field_blocks)) if v is not None}

    def plot(self, axes=None):
        """Three panels: the bin spectra with their subharmonic peaks
        (:func:`dem.plot.plot_bin_spectra`), the surface waves
        (:func:`dem.plot.plot_surface_waves`, two panels). ``axes``: a sequence of
        three Axes, or None for a new figure. Returns the Axes."""
        from ..plot import plot_bin_spectra, plot_surface_waves
        if axes is None:
            import matplotlib.pyplot as plt
            _, axes = plt.subplots(1, 3, figsize=(13, 3.6), layout="constrained")
        axes = list(np.ravel(axes))
        if len(axes) != 3:
            raise ValueError(f"axes must be three Axes (spectra, surface, surface shapes), "
                             f"got {len(axes)}")
        spectra = _waves.bin_spectra(self.series)
        plot_bin_spectra(spectra, self.peaks, axes[0])
        plot_surface_waves(self.surface, axes[1:], d=self.diameter)
        axes[0].set_title("present: " + (", ".join(self.present) or "none"), fontsize=9)
        return axes


_EVIDENCE = {                      # which evidence entries belong to which phenomenon
    "convection": lambda k: k.startswith("dy_w"),
    "mound": lambda k: k.startswith("mound"),
    "period_doubling": lambda k: k == "alternation",
    "long_flight": lambda k: k in ("long_flight_share", "flights_per_cycle"),
    "kinks": lambda k: k in ("n_kinks", "kink_spacing"),
    "f2_waves": lambda k: "f/2" in k,
    "standing_f2": lambda k: k.startswith("standing"),
    "f4_waves": lambda k: "f/4" in k,
}


def _json_float(v) -> float | None:
    return None if v is None or math.isnan(v) else float(v)


def _fmt(v) -> str:
    if v is None:
        return "None"
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v))
    try:
        return f"{float(v):.4g}"
    except (TypeError, ValueError):
        return str(v)


class PhenomenaRecorder:
    """An observer that records a run for the phenomena of fig 3.8 (see the
    module docstring); build it with :meth:`for_simulation`.

    Parameters
    ----------
    bins : dem.waves.BinSeries
    profile : dem.fields.SurfaceProfile
    velocity : dem.fields.LongTermVelocity or None
        None for a periodic bed (no side walls, no wall convection).
    transient : float
        Cycles skipped before recording.
    record_cycles : int
        Cycles recorded.
    """

    def __init__(self, bins, profile, velocity, *, transient: float, record_cycles: int):
        self.bins = bins
        self.profile = profile
        self.velocity = velocity
        self.transient = check_real("transient", transient, low=0.0)
        self.record_cycles = check_int("record_cycles", record_cycles, 1)
        self._floor: list = []           # (time, floor normal force) per sample
        self._weight: float | None = None
        self._frequency: float | None = None
        self._diameter: float | None = None
        self._periodic = velocity is None

    @classmethod
    def for_simulation(cls, sim, *, cycles: int, transient: int, block_cycles: int = 4,
                       bin_diameters: float = 5.0) -> "PhenomenaRecorder":
        """A recorder for ``sim`` over a run of ``cycles`` cycles, recording after
        ``transient`` (the thesis's bin width ``bin_diameters`` d; long-term velocity
        in blocks of ``block_cycles`` for its error)."""
        cycles = check_int("cycles", cycles, 1)
        transient = check_int("transient", transient, 0)
        if transient >= cycles:
            raise ValueError(f"transient must be below cycles = {cycles}, got {transient}")
        block_cycles = check_int("block_cycles", block_cycles, 1)
        rec = cycles - transient
        sc = sim.scene
        bins = _waves.BinSeries.for_simulation(sim, rec, start_cycle=transient,
                                               bin_diameters=bin_diameters)
        prof = _fields.SurfaceProfile.for_simulation(sim, keep=True, start_cycle=transient)
        ltv = (None if sc.periodic else
               _fields.LongTermVelocity.for_simulation(sim, start_cycle=transient,
                                                       block_cycles=block_cycles))
        out = cls(bins, prof, ltv, transient=transient, record_cycles=rec)
        out._bind(sim)
        return out

    def _bind(self, sim) -> None:
        sc = sim.scene
        self._weight = float(np.sum(sim.masses) * sc.gravity)
        self._frequency = float(sc.frequency)
        self._diameter = float(sc.d_mean)
        self._floor_index = list(sim.walls.names).index("floor")
        self._floor_normal = np.array(sim.walls.unit_normals()[self._floor_index])

    def _observers(self) -> list:
        return [o for o in (self.bins, self.profile, self.velocity) if o is not None]

    def __call__(self, sim) -> None:
        if self._weight is None:
            self._bind(sim)
        f = np.asarray(sim.wall_forces)[self._floor_index]
        self._floor.append((float(sim.time), float(-f @ self._floor_normal)))
        for ob in self._observers():
            ob(sim)

    # -- checkpoints: the recorder's own samples and its parts' states, when they have them
    def state_dict(self) -> dict:
        out: dict = {"floor": np.array(self._floor, float).reshape(-1, 2)}
        for name, ob in (("bins", self.bins), ("profile", self.profile),
                         ("velocity", self.velocity)):
            if ob is None:
                continue
            get = getattr(ob, "state_dict", None)
            if not callable(get):
                raise TypeError(f"{type(ob).__name__} cannot be checkpointed (no state_dict)")
            out.update({f"{name}.{k}": v for k, v in get().items()})
        return out

    def load_state_dict(self, state) -> None:
        if "floor" not in state:
            raise ValueError("PhenomenaRecorder state lacks 'floor'")
        floor = np.asarray(state["floor"], float)
        if floor.ndim != 2 or floor.shape[1] != 2 or not np.all(np.isfinite(floor)):
            raise ValueError("PhenomenaRecorder state 'floor' must be finite (time, force) pairs")
        for name, ob in (("bins", self.bins), ("profile", self.profile),
                         ("velocity", self.velocity)):
            if ob is None:
                continue
            sub = {k[len(name) + 1:]: v for k, v in state.items() if k.startswith(name + ".")}
            ob.load_state_dict(sub)
        self._floor = [tuple(r) for r in floor]

    # -- results
    def flights(self, *, threshold: float = 0.02, min_flight: float = 0.05) -> pd.DataFrame:
        """The flights after the transient, from the recorded floor force."""
        if not self._floor or self._weight is None or self._frequency is None:
            raise ValueError("nothing recorded yet: pass the recorder to Simulation.run")
        a = np.array(self._floor)
        fl = _measure.detect_flights(a[:, 0], a[:, 1], self._weight, self._frequency,
                                     threshold, min_flight)
        return fl[fl["cycle"] >= self.transient].reset_index(drop=True)

    def phenomena(self, **thresholds) -> RunPhenomena:
        """Run every detector on what was recorded and classify the run
        (keyword thresholds go to :func:`dem.waves.classify_phenomena`)."""
        if self._diameter is None:
            raise ValueError("nothing recorded yet: pass the recorder to Simulation.run")
        fl = self.flights()
        series = self.bins.dataset()
        spectra = _waves.bin_spectra(series)
        peaks = _waves.subharmonic_peaks(spectra)
        profile = self.profile.dataset()
        surf = _waves.surface_waves(profile)
        standing = _waves.standing_wave(
            profile, min_amplitude=_waves.STANDING_AMPLITUDE_D * self._diameter)
        kk = _waves.kinks(series)
        conv, blocks, attrs = None, None, {}
        if self.velocity is not None:
            try:
                blocks = self.velocity.blocks()
                conv = _fields.wall_convection(self.velocity.dataset(), blocks=blocks)
            except ValueError as exc:        # too few occupied cells or blocks: say why
                attrs["convection_error"] = str(exc)
        mnd = _fields.mound(profile) if not self._periodic else None
        ph = _waves.classify_phenomena(convection=conv, mound=mnd, peaks=peaks, surface=surf,
                                       flights=fl if len(fl) >= 4 else None, kinks=kk,
                                       standing=standing,
                                       cycles=self.record_cycles, **thresholds)
        return RunPhenomena(flags=dict(ph.flags), evidence=dict(ph.evidence), flights=fl,
                            peaks=peaks, surface=surf, kinks=kk, convection=conv, mound=mnd,
                            diameter=self._diameter, series=series, profile=profile,
                            field_blocks=blocks, attrs=attrs, standing=standing)
