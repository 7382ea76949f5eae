"""Surface waves, bin velocity spectra and kinks of a deep vibrated bed, and
the per-Gamma phase-map classification of thesis fig 3.8 (ch. 3.2, eq 3.4;
ch. 6; ch. 7.3).

Bin velocity spectra (3.4)
--------------------------
The container (container frame, :mod:`dem.analysis.fields`) is cut into vertical
bins about 5 d wide spanning the whole height. At every sample (the thesis:
20 per cycle) :class:`BinSeries` stores the mass-averaged velocity of each
bin, (3.4) ``v_b(t) = sum_n m_n v_n(t) / M_b``, relative to the container,
and the fraction of the bin's floor covered by particles touching it (a
local floor contact signal, standing in for the thesis's floor force per
section, which the engine does not split by x), into arrays allocated once.
:func:`bin_spectra` forms the Fourier spectra of both velocity components
(and of the contact signal) over a whole multiple of four cycles, so that
f/2 and f/4 fall exactly on frequency lines; :func:`subharmonic_peaks`
reports the power at f/2 and f/4 against the spectrum's background.

Significance of a peak
~~~~~~~~~~~~~~~~~~~~~~
``significance = P(f_k) / median{P(f) : 0 < |f - f_k| <= window f, f not
within one line of f_k}``, with ``P`` the periodogram averaged over the
bins. For a single periodogram of white noise ``P`` is exponentially
distributed, so ``P / median > s`` has probability ``2**-s``: the default
threshold :data:`SIGNIFICANCE_LEVEL` = 10 is a false alarm rate of about
1e-3 per tested line (less after averaging over bins).

The ``uniform_fraction`` of a peak, ``|mean_b Z_b|^2 / mean_b |Z_b|^2`` of
the bins' complex Fourier coefficients ``Z_b``, separates a bed-wide
oscillation at f/2 (period doubling of the whole bed: 1) from swaying
standing waves or out-of-phase sections (kinks), whose bins cancel (near 0).

Surface waves (ch. 6)
---------------------
From free-surface profiles sampled once per cycle at one phase
(:class:`dem.analysis.fields.SurfaceProfile` with ``keep=True``), :func:`surface_waves`
removes the mean profile (a mound) and each cycle's mean height and takes the
discrete Fourier transform over the cycles: f/2 waves alternate between two
shapes (a peak becomes a trough the next cycle: power at 1/2 per cycle), f/4
waves repeat after four cycles (1/4 per cycle). The spatial spectrum of the
dominant subharmonic's shape gives the number of wave peaks n and the
wavelength ``lambda = W / n`` (quantised: W / lambda is a whole number in a
periodic bed, a multiple of 1/2 between side walls, where the thesis finds
anti-nodes at the walls and a cosine series is used).

Kinks (ch. 7.3)
---------------
A kink lies between two sections of the bed that leave and land on the base
a cycle apart. :func:`kinks` takes the bins' floor contact (or vertical
velocity) at f/2: its phase is the same within a section and differs by pi
between sections. Each bin's coefficient is projected on the bed's principal
phase; kinks are where the projection changes sign along x (interpolated),
bins whose f/2 amplitude is below ``min_amplitude`` of their signal's
scatter are left out.

Phase map (fig 3.8)
-------------------
:func:`classify_phenomena` joins the detectors of one run (wall convection
(3.3), the mound, the period-doubling alternation of :mod:`dem.analysis.measure`, the
bin spectra, surface waves and kinks) into the flags of :data:`PHENOMENA`;
:func:`phase_map` pools runs (seeds) per Gamma and :func:`phenomenon_ranges`
reads off each phenomenon's Gamma range beside the thesis's
(:data:`THESIS_RANGES`).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd
import xarray as xr

from bounceball.validation import check_int, check_real

from . import measure
from ..constants import TWO_PI
from .._resumable import Resumable
from .fields import (WallConvection, _as_points, _as_positive, _base_velocity,
                     _check_choice, _cycle_of, _scene_attrs, container_frame)

__all__ = ["BinSeries", "bin_velocity", "bin_spectra", "subharmonic_peaks", "SurfaceWaves",
           "surface_waves", "StandingWave", "standing_wave", "Kinks", "kinks", "Phenomena",
           "classify_phenomena", "phase_map",
           "phenomenon_ranges", "fit_dispersion", "dispersion_law", "PHENOMENA", "THESIS_RANGES",
           "THESIS_DISPERSION", "THESIS_F2_RANGE", "thesis_range", "onsets_per_seed", "f2_range",
           "f2_signals", "f4_signals",
           "dispersion_of_runs", "SIGNIFICANCE_LEVEL",
           "MIN_SAMPLES_PER_CYCLE", "KINK_AMPLITUDE", "UNIFORM_LEVEL", "STANDING_SHUFFLES",
           "STANDING_P_VALUE", "STANDING_SWAP", "STANDING_SHARE", "STANDING_AMPLITUDE_D",
           "HarmonicWave", "harmonic_wave", "synthetic_surface", "WAVE_LAGS", "SYNTHETIC_SHAPES",
           "DESPIKE_LEVEL", "FUNDAMENTAL_SHARE", "MAX_HARMONIC", "HARMONIC_SWAP",
           "HARMONIC_CUSP_SKEWNESS", "dispersion_quantised_of_runs", "harmonic_wave_windows",
           "predicted_modes", "fit_dispersion_quantised", "synthetic_dispersion",
           "THESIS_F4_DISPERSION", "THESIS_F4_DIAMETER", "WaveShape", "wave_shape",
           "CUSP_INDEX", "SHAPE_ORDERS", "SHAPE_SNR", "SHAPE_MARGIN", "SHAPE_DESPIKE_FLOOR",
           "wave_shape_calibration", "CALIBRATION_SHAPES", "THESIS_SHAPES"]

#: Peak power over the median background above which a subharmonic counts
#: (false alarm about 2**-10 per line for one white-noise periodogram).
SIGNIFICANCE_LEVEL = 10.0
#: Samples per cycle the bin spectra need (thesis: twenty).
MIN_SAMPLES_PER_CYCLE = 20
#: Smallest f/2 amplitude, as a fraction of a bin signal's sqrt(2) x standard
#: deviation (1 for a pure f/2 sinusoid), for a bin to belong to a section.
KINK_AMPLITUDE = 0.2
#: A peak whose bins move in phase more than this (uniform_fraction) is a
#: bed-wide oscillation, not a wave.
UNIFORM_LEVEL = 0.5
#: Classes of fig 3.8, in the order of the map.
PHENOMENA = ("convection", "mound", "f2_waves", "standing_f2", "period_doubling", "kinks",
             "long_flight", "f4_waves")
#: Gamma ranges of the thesis's simulations (ch. 3.2, fig 3.8; h0/d = 20, f = 20 Hz):
#: (onset, end or None for "to at least 7"). ``f2_waves`` is the spectral flag
#: (bin spectra or surface alternation); the standing wave itself
#: (``standing_f2``, :func:`standing_wave`) is compared with the same f/2 range
#: (:func:`thesis_range`): the thesis's f/2 waves end at Gamma'_1 = 3.6, with
#: only "poorly formed" ones appearing intermittently up to Gamma*_1.
THESIS_RANGES = {
    "convection": (1.0, None), "mound": (1.0, 1.6), "f2_waves": (1.6, 3.6),
    "period_doubling": (3.6, 4.8), "kinks": (3.6, None), "long_flight": (4.8, None),
    "f4_waves": (4.8, None),
}
HARMONICS = {"f/2": 0.5, "f/4": 0.25}


def thesis_range(name: str) -> tuple:
    """The thesis's Gamma range of a phenomenon of :data:`PHENOMENA`
    (:data:`THESIS_RANGES`; ``standing_f2``: the f/2 waves' range)."""
    if name not in PHENOMENA:
        raise ValueError(f"name must be one of {list(PHENOMENA)}, got {name!r}")
    return THESIS_RANGES["f2_waves" if name == "standing_f2" else name]
COMPONENTS = ("vx", "vy", "floor_contact")
REFERENCES = ("base", "lab")


# --------------------------------------------------------------------------- checks
def _check_bool(name: str, value) -> bool:
    if not isinstance(value, (bool, np.bool_)):
        raise ValueError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def _check_kind(name: str, ds, kind: str, what: str) -> xr.Dataset:
    if not isinstance(ds, xr.Dataset) or ds.attrs.get("kind") != kind:
        raise ValueError(f"{name} must be a {what} Dataset, got {type(ds).__name__}")
    return ds


def _bin_index(x: np.ndarray, width: float, n_bins: int, periodic: bool) -> np.ndarray:
    b = np.floor(x / width * n_bins).astype(np.int64)
    if periodic:
        return np.mod(b, n_bins)
    return b


# --------------------------------------------------------------------------- (3.4)
def bin_velocity(positions, velocities, masses, radii, *, width: float, n_bins: int,
                 periodic: bool = False, reference=(0.0, 0.0), floor_gap: float = 0.05
                 ) -> dict:
    """One sample of (3.4): the mass-averaged velocity of each vertical bin.

    Parameters
    ----------
    positions : array (N, 2)
        Centres in the container frame [m] (``x`` from the left wall, ``y`` up
        from the floor; :func:`dem.analysis.fields.container_frame`).
    velocities : array (N, 2)
        Lab-frame velocities [m/s].
    masses, radii : array (N,)
        [kg], [m].
    width : float
        Container width W [m]; the bins are ``n_bins`` equal slices of [0, W].
    n_bins : int
        Number of bins (thesis: bins about 5 d wide, ``round(W / 5 d)``).
    periodic : bool
        Wrap ``x`` into [0, W) (a periodic bed).
    reference : (vx, vy)
        Velocity subtracted [m/s] (the container's, for velocities relative to it).
    floor_gap : float
        A particle touches the floor when ``y - r <= floor_gap * r``.

    Returns
    -------
    dict of arrays (n_bins,)
        ``vx``, ``vy`` [m/s] (3.4; NaN in an empty bin), ``mass`` [kg],
        ``floor_contact``: the summed diameters of the particles touching the
        floor over the bin width (about 1 when a bin's bottom layer rests on
        the floor, 0 in flight).
    """
    width = check_real("width", width, low=0.0, low_open=True)
    n_bins = check_int("n_bins", n_bins, 1)
    periodic = _check_bool("periodic", periodic)
    floor_gap = check_real("floor_gap", floor_gap, low=0.0)
    p = _as_points("positions", positions)
    v = _as_points("velocities", velocities, p.shape[0])
    m = _as_positive("masses", masses, p.shape[0])
    r = _as_positive("radii", radii, p.shape[0])
    ref = np.asarray(reference, dtype=float)
    if ref.shape != (2,) or not np.all(np.isfinite(ref)):
        raise ValueError(f"reference must be a finite (vx, vy) pair [m/s], got {reference!r}")
    return _bin_velocity(p, v - ref, m, r, width, n_bins, periodic, floor_gap)


def _bin_velocity(p, v, m, r, width, n_bins, periodic, floor_gap) -> dict:
    b = _bin_index(p[:, 0], width, n_bins, periodic)
    ok = (b >= 0) & (b < n_bins)
    b, mm, vv = b[ok], m[ok], v[ok]
    mass = np.bincount(b, weights=mm, minlength=n_bins)
    mvx = np.bincount(b, weights=mm * vv[:, 0], minlength=n_bins)
    mvy = np.bincount(b, weights=mm * vv[:, 1], minlength=n_bins)
    touch = (p[ok, 1] - r[ok]) <= floor_gap * r[ok]
    cover = np.bincount(b[touch], weights=2.0 * r[ok][touch], minlength=n_bins)
    with np.errstate(invalid="ignore", divide="ignore"):
        vx = np.where(mass > 0, mvx / mass, np.nan)
        vy = np.where(mass > 0, mvy / mass, np.nan)
    return {"vx": vx, "vy": vy, "mass": mass, "floor_contact": cover / (width / n_bins)}


class BinSeries(Resumable):
    """Streaming record of the bin velocities (3.4) and floor contact at
    every sample; an observer for ``Simulation.run(observers=[...])``.

    Memory is allocated once: ``n_cycles * samples_per_cycle`` rows of
    ``n_bins`` values per signal. Samples after the arrays are full are not
    recorded and counted in ``attrs["samples_dropped"]`` of :meth:`dataset`.

    Parameters
    ----------
    width : float
        Container width W [m].
    n_bins : int
        Vertical bins (see :meth:`for_simulation`: about 5 d wide).
    n_cycles : int
        Cycles to record (sizes the arrays).
    samples_per_cycle : int
        Samples per cycle of the run, >= :data:`MIN_SAMPLES_PER_CYCLE` (as
        an observer it must equal the simulation's).
    periodic : bool
        Periodic bed (x wrapped).
    reference : ``"base"`` or ``"lab"``
        Velocities relative to the container (default) or the lab.
    start_cycle : int
        First cycle recorded (skip the transient).
    floor_gap : float
        As :func:`bin_velocity`.
    """

    _CONFIG = ("width", "n_bins", "n_cycles", "samples_per_cycle", "periodic", "reference",
               "start_cycle", "floor_gap")

    def __init__(self, width: float, n_bins: int, n_cycles: int, samples_per_cycle: int = 20, *,
                 periodic: bool = False, reference: str = "base", start_cycle: int = 0,
                 floor_gap: float = 0.05, attrs: dict | None = None):
        self.width = check_real("width", width, low=0.0, low_open=True)
        self.n_bins = check_int("n_bins", n_bins, 1)
        self.n_cycles = check_int("n_cycles", n_cycles, 1)
        self.samples_per_cycle = check_int("samples_per_cycle", samples_per_cycle,
                                           MIN_SAMPLES_PER_CYCLE)
        if self.n_cycles * self.samples_per_cycle * self.n_bins > 50_000_000:
            raise ValueError(f"n_cycles * samples_per_cycle * n_bins must be at most 5e7 "
                             f"(400 MB per signal), got {self.n_cycles} * "
                             f"{self.samples_per_cycle} * {self.n_bins}")
        self.periodic = _check_bool("periodic", periodic)
        self.reference = _check_choice("reference", reference, REFERENCES)
        self.start_cycle = check_int("start_cycle", start_cycle, 0)
        self.floor_gap = check_real("floor_gap", floor_gap, low=0.0)
        self.attrs = dict(attrs or {})
        rows = self.n_cycles * self.samples_per_cycle
        self._t = np.zeros(rows)
        self._vx = np.zeros((rows, self.n_bins))
        self._vy = np.zeros((rows, self.n_bins))
        self._mass = np.zeros((rows, self.n_bins))
        self._contact = np.zeros((rows, self.n_bins))
        self._n = 0
        self.dropped = 0
        self.frequency: float | None = None

    @classmethod
    def for_simulation(cls, sim, n_cycles: int, *, bin_diameters: float = 5.0,
                       **kw) -> "BinSeries":
        """Bins about ``bin_diameters`` mean diameters wide over ``sim``'s container."""
        bin_diameters = check_real("bin_diameters", bin_diameters, low=0.0, low_open=True)
        sc = sim.scene
        n_bins = max(1, int(round(sc.width / (bin_diameters * sc.d_mean))))
        out = cls(float(sc.width), n_bins, n_cycles, sim.samples_per_cycle,
                  periodic=bool(sc.periodic), **kw)
        out.frequency = float(sc.frequency)
        return out

    def __call__(self, sim) -> None:
        S = sim.samples_per_cycle
        if S != self.samples_per_cycle:
            raise ValueError(f"samples_per_cycle = {self.samples_per_cycle} of the BinSeries "
                             f"differs from the simulation's {S}")
        if self.frequency is None or "scene" not in self.attrs:
            self.frequency = float(sim.scene.frequency)
            self.attrs = {**_scene_attrs(sim), **self.attrs}
        k = int(round(sim.phase / TWO_PI * S)) % S
        if _cycle_of(sim, k) < self.start_cycle:
            return
        pos = container_frame(sim.positions, sim.base_offset, self.width, self.periodic)
        ref = _base_velocity(sim) if self.reference == "base" else np.zeros(2)
        self._store(sim.time, _bin_velocity(pos, sim.velocities - ref, sim.masses, sim.radii,
                                            self.width, self.n_bins, self.periodic,
                                            self.floor_gap))

    def add(self, positions, velocities, masses, radii, *, time: float,
            reference_velocity=(0.0, 0.0)) -> None:
        """Add one sample from plain arrays (container-frame positions [m],
        lab velocities [m/s]) taken at ``time`` [s]; ``reference_velocity`` is
        subtracted (the container's velocity for ``reference="base"``)."""
        time = check_real("time", time, low=0.0)
        rv = np.asarray(reference_velocity, dtype=float)
        if rv.shape != (2,) or not np.all(np.isfinite(rv)):
            raise ValueError(f"reference_velocity must be a finite (vx, vy) pair [m/s], got "
                             f"{reference_velocity!r}")
        if self._n and time <= self._t[self._n - 1]:
            raise ValueError(f"time must increase from sample to sample, got {time} after "
                             f"{self._t[self._n - 1]}")
        self._store(time, bin_velocity(positions, velocities, masses, radii, width=self.width,
                                       n_bins=self.n_bins, periodic=self.periodic,
                                       reference=reference_velocity, floor_gap=self.floor_gap))

    def _store(self, t, b) -> None:
        if self._n >= self._t.size:
            self.dropped += 1
            return
        i = self._n
        self._t[i] = t
        self._vx[i] = b["vx"]
        self._vy[i] = b["vy"]
        self._mass[i] = b["mass"]
        self._contact[i] = b["floor_contact"]
        self._n += 1

    def dataset(self, frequency: float | None = None) -> xr.Dataset:
        """The recorded series: ``vx``, ``vy`` [m/s], ``mass`` [kg] and
        ``floor_contact`` on dims (time, bin). ``frequency`` [Hz] is needed
        only for a series filled by :meth:`add` (an observer knows it)."""
        if self._n < 2:
            raise ValueError(f"BinSeries holds {self._n} samples; record at least 2 first")
        if frequency is not None:
            self.frequency = check_real("frequency", frequency, low=0.0, low_open=True)
        if self.frequency is None:
            raise ValueError("frequency must be given for a BinSeries filled by add()")
        n = self._n
        t = self._t[:n].copy()
        x = (np.arange(self.n_bins) + 0.5) * self.width / self.n_bins
        tb = ("time", "bin")
        return xr.Dataset(
            {"vx": (tb, self._vx[:n].copy(), {"units": "m/s", "long_name":
                                              f"bin velocity x (3.4) rel. {self.reference}"}),
             "vy": (tb, self._vy[:n].copy(), {"units": "m/s", "long_name":
                                              f"bin velocity y (3.4) rel. {self.reference}"}),
             "mass": (tb, self._mass[:n].copy(), {"units": "kg"}),
             "floor_contact": (tb, self._contact[:n].copy(), {
                 "units": "1", "long_name": "floor covered by touching particles / bin width"})},
            coords={"time": ("time", t, {"units": "s"}),
                    "cycle": ("time", t * self.frequency, {"units": "cycle"}),
                    "x": ("bin", x, {"units": "m", "long_name": "bin centre"})},
            attrs={"kind": "bin_series", "equation": "3.4", "width": self.width,
                   "n_bins": self.n_bins, "periodic": int(self.periodic),
                   "reference": self.reference, "frequency": self.frequency,
                   "samples_per_cycle": self.samples_per_cycle, "start_cycle": self.start_cycle,
                   "samples_dropped": int(self.dropped), "floor_gap": self.floor_gap,
                   **self.attrs})


# --------------------------------------------------------------------------- spectra
def _whole_cycles(ds: xr.Dataset, multiple: int) -> tuple[int, int]:
    S = int(ds.attrs["samples_per_cycle"])
    C = ds.sizes["time"] // S
    C -= C % multiple
    if C < 2 * multiple:
        raise ValueError(f"series must span at least {2 * multiple} whole cycles, got "
                         f"{ds.sizes['time'] / S:.3g}")
    return C, S


def bin_spectra(series: xr.Dataset) -> xr.Dataset:
    """Fourier spectra of the bin velocities (3.4) and floor contact.

    The last ``C`` whole cycles of the series are used, ``C`` a multiple of 4
    (so f/2 and f/4 lie on frequency lines ``k f / C``); each bin's signal
    minus its mean is transformed (rectangular window: the drive's
    harmonics fall exactly on lines too). Empty-bin samples (NaN) are set to
    the bin's mean.

    Returns
    -------
    xarray.Dataset
        ``power`` (component, bin, frequency): one-sided periodogram, the
        mean square of the signal carried by each line [units^2] (sums to
        the variance); ``mean_power`` (component, frequency): averaged over
        the bins; ``re``/``im`` (component, bin, frequency): the complex
        amplitude of each line's sinusoid (``2/N`` times the DFT, interior
        lines). ``frequency`` in Hz and ``ratio`` = frequency / f.
    """
    _check_kind("series", series, "bin_series", "BinSeries.dataset()")
    C, S = _whole_cycles(series, 4)
    N = C * S
    f = float(series.attrs["frequency"])
    comps = []
    for c in COMPONENTS:
        a = series[c].values[-N:]
        mean = np.nanmean(a, axis=0) if np.isfinite(a).any() else np.zeros(a.shape[1])
        a = np.where(np.isfinite(a), a, np.nan_to_num(mean)[None, :]) - np.nan_to_num(mean)
        comps.append(np.fft.rfft(a, axis=0).T / N)        # (bin, freq)
    Z = np.stack(comps)                                   # (component, bin, freq)
    amp = 2.0 * Z
    amp[..., 0] = Z[..., 0]
    if N % 2 == 0:
        amp[..., -1] = Z[..., -1]
    power = np.abs(amp) ** 2 / 2.0
    power[..., 0] = np.abs(Z[..., 0]) ** 2
    if N % 2 == 0:
        power[..., -1] = np.abs(Z[..., -1]) ** 2
    freq = np.fft.rfftfreq(N, d=1.0 / (S * f))
    dims = ("component", "bin", "frequency")
    return xr.Dataset(
        {"power": (dims, power, {"units": "signal^2", "long_name": "periodogram (one-sided)"}),
         "mean_power": (("component", "frequency"), power.mean(axis=1), {"units": "signal^2"}),
         "re": (dims, amp.real, {"units": "signal"}), "im": (dims, amp.imag, {"units": "signal"})},
        coords={"component": ("component", list(COMPONENTS)),
                "frequency": ("frequency", freq, {"units": "Hz"}),
                "ratio": ("frequency", freq / f, {"units": "1", "long_name": "frequency / f"}),
                "x": ("bin", series.x.values, {"units": "m"})},
        attrs={"kind": "bin_spectra", "frequency": f, "cycles": C, "samples_per_cycle": S,
               **{k: v for k, v in series.attrs.items() if k not in ("kind", "frequency")}})


def _ratio(peak: float, background: float, total: float) -> float:
    """peak / background, the background floored at 1e-12 of the total power
    (a noise-free signal gives a large finite number, not inf); 0 if all is 0."""
    floor = max(background, 1e-12 * total)
    return float(peak / floor) if floor > 0 else 0.0


def _significance(P: np.ndarray, ratio: np.ndarray, target: float, window: float,
                  skip: float) -> tuple[int, float, float]:
    k = int(np.argmin(np.abs(ratio - target)))
    d = np.abs(ratio - target)
    window = max(window, 4.0 * skip)                    # at least 3 lines on each side
    harmonic = np.abs(ratio - np.round(ratio)) < 0.5 * skip   # the drive's own lines
    near = (d <= window) & (d > skip * 1.0001) & (ratio > 0) & ~harmonic
    bg = float(np.median(P[near]))
    return k, bg, _ratio(float(P[k]), bg, float(P.sum()))


def subharmonic_peaks(spectra: xr.Dataset, *, components=("vx", "vy"), window: float = 0.2,
                      threshold: float = SIGNIFICANCE_LEVEL) -> pd.DataFrame:
    """Peaks at f/2 and f/4 of :func:`bin_spectra` with their significance.

    Parameters
    ----------
    spectra : Dataset from :func:`bin_spectra`
    components : sequence of ``"vx"``, ``"vy"``, ``"floor_contact"``
    window : float
        Background lines within ``window * f`` of the peak (in (0, 0.5];
        widened to 4 lines when the run is short); the peak's own line, its
        immediate neighbours and the drive's harmonics ``k f`` are excluded.
    threshold : float
        Significance (peak power / median background) for ``detected``.

    Returns
    -------
    pandas.DataFrame
        One row per component and harmonic: ``component``, ``harmonic``
        (``"f/2"``, ``"f/4"``), ``frequency`` [Hz], ``power`` (bin mean),
        ``background``, ``significance``, ``detected``, ``uniform_fraction``
        (1: all bins in phase; 0: they cancel), ``amplitude`` (rms over the
        bins of the line's sinusoid amplitude).
    """
    _check_kind("spectra", spectra, "bin_spectra", "bin_spectra()")
    comps = [components] if isinstance(components, str) else list(components)
    if not comps:
        raise ValueError("components must name at least one of " + str(list(COMPONENTS)))
    for c in comps:
        _check_choice("components", c, COMPONENTS)
    window = check_real("window", window, low=0.0, high=0.5, low_open=True)
    threshold = check_real("threshold", threshold, low=0.0, low_open=True)
    ratio = spectra.ratio.values
    skip = 1.0 / float(spectra.attrs["cycles"])         # one line
    rows = []
    for c in comps:
        P = spectra.mean_power.sel(component=c).values
        for name, target in HARMONICS.items():
            k, bg, sig = _significance(P, ratio, target, window, skip)
            z = (spectra.re.sel(component=c).values[:, k]
                 + 1j * spectra.im.sel(component=c).values[:, k])
            tot = float(np.mean(np.abs(z) ** 2))
            rows.append({"component": c, "harmonic": name,
                         "frequency": float(spectra.frequency.values[k]), "power": float(P[k]),
                         "background": bg, "significance": sig, "detected": bool(sig >= threshold),
                         "uniform_fraction": float(abs(z.mean()) ** 2 / tot) if tot > 0 else 0.0,
                         "amplitude": math.sqrt(tot)})
    return pd.DataFrame(rows)


# --------------------------------------------------------------------------- surface waves
@dataclass(frozen=True)
class SurfaceWaves:
    """Standing surface waves from profiles sampled once per cycle (ch. 6).

    Attributes
    ----------
    subharmonic : ``"f/2"``, ``"f/4"`` or None
        The significant temporal subharmonic with the larger variance
        fraction (None: neither reaches the threshold).
    f2_fraction, f4_fraction : float
        Shares of the profile's cycle-to-cycle variance (mound and mean
        height removed) that alternate every cycle (f/2) and repeat after
        four cycles (f/4); 1 for a pure wave of that kind.
    f2_significance, f4_significance : float
        Their power over the median power of the other temporal lines.
    n_peaks : float
        Wave peaks across the width, ``W / lambda`` (whole in a periodic bed;
        multiples of 1/2 between walls).
    wavelength : float
        ``lambda = W / n_peaks`` [m].
    spatial_significance : float
        Power of the chosen spatial mode over the median of the others.
    skewness : float
        Skewness of the wave's height over x at its extreme (0 for a
        sinusoid; cusps, sharp peaks and flat troughs, are strongly positive).
    shape : ``"round"`` or ``"cusp"`` (skewness above 0.5)
    spatial : pandas.Series
        Spatial power per mode, indexed by ``n_peaks``.
    temporal : pandas.Series
        Mean temporal power per line, indexed by cycles^-1 (0 .. 1/2).
    amplitude : float
        rms wave height of the dominant subharmonic [m] (half peak-to-trough
        for a sinusoid times 1/sqrt(2)).
    """

    subharmonic: str | None
    f2_fraction: float
    f4_fraction: float
    f2_significance: float
    f4_significance: float
    n_peaks: float
    wavelength: float
    spatial_significance: float
    skewness: float
    shape: str
    amplitude: float
    width: float
    spatial: pd.Series = field(repr=False)
    temporal: pd.Series = field(repr=False)
    mean_profile: np.ndarray = field(repr=False)
    wave_profile: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)


def _profiles(profile, width, periodic, phase):
    if isinstance(profile, xr.Dataset):
        _check_kind("profile", profile, "surface_profile", "SurfaceProfile.dataset()")
        if "profile" not in profile:
            raise ValueError("profile must hold the per-cycle profiles: SurfaceProfile(..., keep=True)")
        s = 0
        if phase is not None:
            phase = check_real("phase", phase, low=0.0, high=TWO_PI, high_open=True)
            d = np.abs(profile.phase.values - phase)
            s = int(np.argmin(d))
            if d[s] > 1e-6:
                raise ValueError(f"phase must be one of {list(profile.phase.values)}, got {phase}")
        H = profile.profile.values[s]
        H = H[np.all(np.isfinite(H), axis=1)]
        return H, float(profile.attrs["width"]), bool(int(profile.attrs["periodic"])), \
            profile.x.values
    if width is None:
        raise ValueError("width must be given with a plain array of profiles")
    width = check_real("width", width, low=0.0, low_open=True)
    periodic = _check_bool("periodic", periodic)
    try:
        H = np.asarray(profile, dtype=float)
    except (TypeError, ValueError):
        raise ValueError("profile must be a (cycle, x) array of heights [m]") from None
    if H.ndim != 2 or H.shape[1] < 4:
        raise ValueError(f"profile must have shape (cycles, columns >= 4), got {H.shape}")
    if not np.all(np.isfinite(H)):
        raise ValueError("profile must be finite")
    x = (np.arange(H.shape[1]) + 0.5) * width / H.shape[1]
    return H, width, periodic, x


def _spatial_power(shape: np.ndarray, periodic: bool) -> tuple[np.ndarray, np.ndarray]:
    """Power per mode and the modes' n_peaks (= W / lambda) of a (complex) shape over x."""
    nx = shape.shape[-1]
    if periodic:
        F = np.fft.fft(shape) / nx
        n = np.arange(1, nx // 2 + 1)
        P = np.abs(F[n]) ** 2 + np.abs(F[-n]) ** 2
        if nx % 2 == 0:
            P[-1] = np.abs(F[nx // 2]) ** 2
        return P, n.astype(float)
    from scipy.fft import dct
    F = dct(shape.real, type=2, norm="ortho") + 1j * dct(shape.imag, type=2, norm="ortho")
    m = np.arange(1, nx)
    return np.abs(F[m]) ** 2, m / 2.0          # m half wavelengths across W


def surface_waves(profile, *, width: float | None = None, periodic: bool = False,
                  phase: float | None = None, threshold: float = SIGNIFICANCE_LEVEL,
                  cusp_skewness: float = 0.5) -> SurfaceWaves:
    """Standing waves from surface profiles sampled once per cycle.

    Parameters
    ----------
    profile : Dataset or array (cycles, columns)
        A :class:`dem.analysis.fields.SurfaceProfile` Dataset recorded with
        ``keep=True`` (its ``profile`` at ``phase``, default the first), or
        heights [m] with ``width`` and ``periodic``. At least 8 cycles; the
        last multiple of 4 is used.
    threshold : float
        Significance for a temporal subharmonic (power over the median of
        the other lines, excluding 0, 1/4 and 1/2 per cycle).
    cusp_skewness : float
        Skewness above which the shape is ``"cusp"``.

    Notes
    -----
    With ``d_c(x)`` the profile of cycle ``c`` minus the mean profile and
    minus its own mean over x, ``Z(nu, x) = (1/C) sum_c d_c(x) exp(-2 pi i nu
    c)``. The f/2 fraction is ``sum_x |Z(1/2)|^2 / sum_x var_c``, the f/4
    fraction ``2 sum_x |Z(1/4)|^2 / sum_x var_c``. The spatial spectrum is
    that of ``Z`` at the dominant subharmonic (or, with none, the mean over
    cycles of each ``d_c``'s spectrum).
    """
    threshold = check_real("threshold", threshold, low=0.0, low_open=True)
    cusp_skewness = check_real("cusp_skewness", cusp_skewness, low=0.0)
    H, W, periodic, x = _profiles(profile, width, periodic, phase)
    C = H.shape[0] - H.shape[0] % 4
    if C < 8:
        raise ValueError(f"profile must hold at least 8 cycles, got {H.shape[0]}")
    H = H[-C:]
    mean_profile = H.mean(axis=0)
    d = H - mean_profile[None, :]
    d -= d.mean(axis=1, keepdims=True)
    var = float(np.mean(d ** 2))
    Z = np.fft.fft(d, axis=0) / C                     # (nu = k / C, x)
    P = np.mean(np.abs(Z[: C // 2 + 1]) ** 2, axis=1)  # two-sided power per line
    nu = np.arange(C // 2 + 1) / C
    others = np.ones(nu.size, dtype=bool)
    others[[0, C // 4, C // 2]] = False
    bg = float(np.median(P[others]))

    def sig(k):
        return _ratio(float(P[k]), bg, float(P.sum()))

    f2 = float(P[C // 2] / var) if var > 0 else 0.0
    f4 = float(2 * P[C // 4] / var) if var > 0 else 0.0
    s2, s4 = sig(C // 2), sig(C // 4)
    cands = []
    if s2 >= threshold:
        cands.append((f2, "f/2", Z[C // 2]))
    if s4 >= threshold:
        cands.append((f4, "f/4", Z[C // 4]))
    if cands:
        frac, sub, shape = max(cands, key=lambda c: c[0])
        Ps, modes = _spatial_power(shape, periodic)
        # the wave at its extreme: the shape rotated onto its principal phase
        ph = 0.5 * np.angle(np.sum(shape ** 2))
        wave = np.real(shape * np.exp(-1j * ph))
        k_ext = int(np.argmax(np.abs(d @ wave)))
        extreme = d[k_ext] * np.sign(d[k_ext] @ wave)
        amp = math.sqrt(float(np.mean(np.abs(shape) ** 2)) * (1.0 if sub == "f/2" else 4.0))
    else:
        sub = None
        Ps = np.mean([_spatial_power(r.astype(complex), periodic)[0] for r in d], axis=0)
        modes = _spatial_power(d[0].astype(complex), periodic)[1]
        wave = np.zeros_like(mean_profile)
        extreme = d[int(np.argmax(np.sum(d ** 2, axis=1)))]
        amp = math.sqrt(var)
    j = int(np.argmax(Ps))
    rest = np.delete(Ps, j)
    med = float(np.median(rest)) if rest.size else 0.0
    ssig = _ratio(float(Ps[j]), med, float(Ps.sum()))
    sd = float(extreme.std())
    skew = float(np.mean((extreme - extreme.mean()) ** 3) / sd ** 3) if sd > 0 else 0.0
    n = float(modes[j])
    return SurfaceWaves(sub, f2, f4, s2, s4, n, W / n, ssig, skew,
                        "cusp" if skew > cusp_skewness else "round", amp, W,
                        pd.Series(Ps, index=pd.Index(modes, name="n_peaks"), name="power"),
                        pd.Series(P, index=pd.Index(nu, name="per_cycle"), name="power"),
                        mean_profile, wave, x)


# --------------------------------------------------------------------------- standing f/2 wave
#: Shuffles of the cycles behind the standing wave's p-value (p >= 1/(1 + this)).
STANDING_SHUFFLES = 199
#: p-value at or below which the standing wave's swap counts.
STANDING_P_VALUE = 0.01
#: Smallest swap correlation of the mode (1: its sign flips every cycle).
STANDING_SWAP = 0.5
#: Smallest share of consecutive cycle pairs in which the mode swaps (a wave
#: present most of the time, not "poorly formed ... intermittently", ch. 3.2).
STANDING_SHARE = 0.5
#: Smallest rms height of the swapping mode, in mean diameters, used by
#: :class:`dem.PhenomenaRecorder` (a wave, not the surface's grain-scale jitter).
STANDING_AMPLITUDE_D = 0.25


@dataclass(frozen=True)
class StandingWave:
    """The f/2 standing surface wave itself, centre-of-mass motion removed
    (:func:`standing_wave`; ch. 6, ch. 3.2's "poorly formed" waves between
    Gamma'_1 and Gamma*_1).

    Attributes
    ----------
    detected : bool
        The dominant swapping mode has a wavelength below ``max_wavelength``,
        swaps sign from cycle to cycle (``swap >= min_swap``) in most pairs of
        cycles (``swap_share >= min_share``), beats the
        shuffled-cycle null (``p_value <= p_level``) and has at least
        ``min_amplitude`` rms height.
    n_peaks : float
        ``W / lambda`` of the dominant swapping mode (NaN when nothing swaps).
    wavelength : float
        ``lambda = W / n_peaks`` [m].
    swap : float
        The mode's swap correlation ``-Re <b_c b*_{c+1}> / <|b_c|^2>`` over
        consecutive cycles: 1 when nodes and antinodes exchange every cycle, 0
        for a random surface, -1 for a shape that stays.
    swap_share : float
        Share of consecutive cycle pairs in which the mode swaps by at least
        half its mean swap power at that phase (``-Re b_c b*_{c+1} >= S / 2``): near
        1 for a steady wave, the share of time present for an intermittent one.
    swap_power : float
        ``-Re <b_c b*_{c+1}>`` of the mode [m^2] (its height's swapping variance).
    amplitude : float
        ``sqrt(swap_power)``: rms height of the swapping wave [m].
    significance : float
        ``swap_power`` over the median of the shuffled-cycle null's largest
        swap power (about 1 for noise).
    p_value : float
        Share of the ``shuffles`` cycle shuffles whose largest swap power over
        the short modes reaches the observed one, ``(1 + k) / (1 + shuffles)``.
    long_wave : bool
        The largest swap power is in a mode of wavelength >= ``max_wavelength``
        (a tilt or sections out of phase: kinks), not a surface wave.
    uniform_swap : float
        Swap correlation of the spatially uniform part (the mean surface
        height): near 1 when the whole bed flies with period 2 (period
        doubling, no wave), near 0 or below otherwise.
    uniform_amplitude : float
        rms cycle-to-cycle swing of the mean surface height [m].
    width : float
    spatial : pandas.Series
        Swap power per mode [m^2], indexed by ``n_peaks``.
    """

    detected: bool
    n_peaks: float
    wavelength: float
    swap: float
    swap_share: float
    swap_power: float
    amplitude: float
    significance: float
    p_value: float
    long_wave: bool
    uniform_swap: float
    uniform_amplitude: float
    width: float
    spatial: pd.Series = field(repr=False)


def _profile_stack(profile, width, periodic):
    """(phases, cycles, columns) heights, W, periodic and the cycles' numbers from a
    SurfaceProfile Dataset (every phase; cycles with a gap at any phase left out)
    or an array."""
    if isinstance(profile, xr.Dataset):
        _check_kind("profile", profile, "surface_profile", "SurfaceProfile.dataset()")
        if "profile" not in profile:
            raise ValueError("profile must hold the per-cycle profiles: SurfaceProfile(..., keep=True)")
        H = np.asarray(profile.profile.values, dtype=float)
        if H.ndim == 2:
            H = H[None]
        ok = np.all(np.isfinite(H), axis=(0, 2))
        return (H[:, ok], float(profile.attrs["width"]), bool(int(profile.attrs["periodic"])),
                np.flatnonzero(ok))
    H, W, periodic, _ = _profiles(profile, width, periodic, None)
    return H[None], W, periodic, np.arange(H.shape[0])


def _checked_stack(profile, width, periodic, max_wavelength):
    """:func:`_profile_stack` of a recorded profile with at least 8 cycles, and
    ``max_wavelength`` checked (default: the bed's width)."""
    H, W, periodic, cyc = _profile_stack(profile, width, periodic)
    if max_wavelength is None:
        max_wavelength = W
    max_wavelength = check_real("max_wavelength", max_wavelength, low=0.0, low_open=True)
    if H.shape[1] < 8:
        raise ValueError(f"profile must hold at least 8 cycles, got {H.shape[1]}")
    return H, W, periodic, cyc, max_wavelength


def _mode_heights(d: np.ndarray, periodic: bool) -> tuple[np.ndarray, np.ndarray]:
    """Complex mode coefficients scaled so that mean |b|^2 is the mode's mean
    square height over x, and the modes' n_peaks (= W / lambda)."""
    nx = d.shape[-1]
    if periodic:
        F = np.fft.fft(d, axis=-1) / nx
        n = np.arange(1, nx // 2 + 1)
        b = math.sqrt(2.0) * F[..., n]
        if nx % 2 == 0:
            b[..., -1] = F[..., nx // 2]
        return b, n.astype(float)
    from scipy.fft import dct
    F = dct(d, type=2, norm="ortho", axis=-1) / math.sqrt(nx)
    m = np.arange(1, nx)
    return F[..., m].astype(complex), m / 2.0


def _swap_power(b: np.ndarray, pairs: np.ndarray) -> np.ndarray:
    """-Re <b_c conj(b_{c+1})> over phases and the consecutive cycles ``pairs``
    (indices i with cycles i, i + 1 one cycle apart), per mode."""
    return -np.mean(np.real(b[:, pairs] * np.conj(b[:, pairs + 1])), axis=(0, 1))


def standing_wave(profile, *, width: float | None = None, periodic: bool = False,
                  max_wavelength: float | None = None, min_amplitude: float = 0.0,
                  min_swap: float = STANDING_SWAP, min_share: float = STANDING_SHARE,
                  p_level: float = STANDING_P_VALUE,
                  shuffles: int = STANDING_SHUFFLES, seed: int = 0) -> StandingWave:
    """Detect an f/2 standing surface wave, separated from period doubling of the
    bed's flight (ch. 3.2, ch. 6).

    An f/2 standing wave is a spatial mode of the surface whose nodes and
    antinodes exchange every cycle: seen once a cycle at a fixed phase, its
    sign flips from one cycle to the next. A bed whose whole surface flies
    with period 2 (period doubling, Gamma'_1 < Gamma < Gamma*_1) also gives an
    f/2 line in the bin spectra (3.4), but in the spatially uniform part only;
    here that part (the centre-of-mass motion: each cycle's mean height) and the
    bed's mean profile are removed first, so it cannot count.

    Parameters
    ----------
    profile : Dataset or array (cycles, columns)
        A :class:`dem.analysis.fields.SurfaceProfile` Dataset recorded with
        ``keep=True`` (every phase it holds is used, the same cycles at each),
        or heights [m] with ``width`` and ``periodic``. At least 8 cycles.
    max_wavelength : float, optional
        Waves are modes with ``lambda < max_wavelength`` [m] (default: the
        width W). Longer modes (a tilt, sections a cycle apart between kinks)
        are measured but do not count.
    min_amplitude : float
        Smallest rms height of the swapping wave [m].
    min_swap : float
        Smallest swap correlation of the mode (-1 to 1).
    min_share : float
        Smallest share of cycle pairs in which the mode swaps (0-1).
    p_level : float
        Largest p-value against the shuffled-cycle null (0-1).
    shuffles : int
        Random permutations of the cycles for the null (>= 19).
    seed : int
        Seed of the permutations (the result is reproducible).

    Returns
    -------
    StandingWave

    Notes
    -----
    With ``H_c(x)`` the profile of cycle ``c``, ``u_c`` its mean over x and
    ``d_c(x) = H_c(x) - u_c - <H_c(x) - u_c>_c``, each mode ``k`` of ``d_c``
    (Fourier in a periodic bed, ``n = k``; cosine between side walls, antinodes
    at the walls, ``n = k / 2``) has coefficients ``b_c`` scaled to its rms
    height. The swap power ``S_k = -Re <b_c b*_{c+1}>_c`` is positive only
    when the mode flips sign from cycle to cycle (for ``b_c = A (-1)^c + noise``
    it is ``|A|^2``) and is independent of where along x the wave sits. The
    dominant swapping mode is ``argmax_k S_k`` over all modes; it is a wave when
    its wavelength ``W / n`` is below ``max_wavelength``. The null: the same
    largest ``S_k`` over the short modes after randomly permuting the cycles,
    which keeps every mode's amplitude distribution and destroys only the
    order of the cycles. A poorly formed wave that appears intermittently
    (ch. 3.2) swaps in some pairs of cycles only: its ``swap_share`` is the
    share of the time it is there.
    """
    min_amplitude = check_real("min_amplitude", min_amplitude, low=0.0)
    min_swap = check_real("min_swap", min_swap, low=-1.0, high=1.0)
    min_share = check_real("min_share", min_share, low=0.0, high=1.0)
    p_level = check_real("p_level", p_level, low=0.0, high=1.0, low_open=True)
    shuffles = check_int("shuffles", shuffles, 19)
    seed = check_int("seed", seed, 0)
    H, W, periodic, cyc, max_wavelength = _checked_stack(profile, width, periodic,
                                                         max_wavelength)
    pairs = np.flatnonzero(np.diff(cyc) == 1)                  # cycles c, c + 1 both recorded
    if pairs.size < 4:
        raise ValueError("profile must hold at least 4 pairs of consecutive cycles")
    u = H.mean(axis=2)                                         # (phase, cycle): the mean height
    du = u - u.mean(axis=1, keepdims=True)
    uvar = float(np.mean(du ** 2))
    uswap = float(-np.mean(du[:, pairs] * du[:, pairs + 1]))
    uniform_swap = uswap / uvar if uvar > 0 else 0.0
    d = H - u[..., None]
    d -= d.mean(axis=1, keepdims=True)                         # the bed's mean profile
    b, n = _mode_heights(d, periodic)
    S = _swap_power(b, pairs)
    V = np.mean(np.abs(b) ** 2, axis=(0, 1))
    short = W / n < max_wavelength * (1 - 1e-9)
    if not np.any(short):
        raise ValueError(f"max_wavelength = {max_wavelength} leaves no mode (shortest "
                         f"wavelength {W / n.max()})")
    j_all = int(np.argmax(S))
    j = int(np.flatnonzero(short)[np.argmax(S[short])])
    long_wave = bool(not short[j_all] and S[j_all] > S[j])
    obs = float(S[j])
    rng = np.random.default_rng(seed)
    C = b.shape[1]
    null = np.empty(shuffles)
    bs = b[..., short]
    for i in range(shuffles):
        null[i] = float(np.max(_swap_power(bs[:, rng.permutation(C)], pairs)))
    p = float((1 + np.count_nonzero(null >= obs)) / (1 + shuffles))
    med = float(np.median(null))
    sig = _ratio(obs, med, float(np.sum(V))) if obs > 0 else 0.0
    swap = obs / float(V[j]) if V[j] > 0 else 0.0
    swaps = obs > 0
    prod = -np.real(b[:, pairs, j] * np.conj(b[:, pairs + 1, j]))   # (phase, pair)
    per_phase = prod.mean(axis=1, keepdims=True)                      # each phase's own level
    share = float(np.mean((prod >= 0.5 * per_phase) & (per_phase > 0))) if swaps else 0.0
    amp = math.sqrt(obs) if swaps else 0.0
    detected = bool(swaps and not long_wave and swap >= min_swap and share >= min_share
                    and p <= p_level and amp >= min_amplitude)
    nn = float(n[j]) if swaps else math.nan
    return StandingWave(detected, nn, W / nn if swaps else math.nan, float(swap), share, obs, amp,
                        float(sig), p, long_wave, float(uniform_swap), math.sqrt(uvar), W,
                        pd.Series(S, index=pd.Index(n, name="n_peaks"), name="swap_power"))


# --------------------------------------------------------------------------- slow, cusped waves
#: Lag in cycles at which a subharmonic wave's odd spatial harmonics change
#: sign (f/2: every cycle; f/4: every second cycle).
WAVE_LAGS = {"f/2": 1, "f/4": 2}
#: Shapes of :func:`synthetic_surface`.
SYNTHETIC_SHAPES = ("round", "cusp", "trochoid")
#: Spike threshold of :func:`harmonic_wave`: a column more than this many
#: robust standard deviations above its 5-column running median is a particle
#: in flight above the surface, not the surface (0: no despiking).
DESPIKE_LEVEL = 5.0
#: Smallest share of the largest swap power a mode needs to be a candidate
#: fundamental of :func:`harmonic_wave` (a sub-multiple n/3 whose own mode does
#: not swap cannot win on its harmonics alone).
FUNDAMENTAL_SHARE = 0.25
#: Odd harmonics m = 1, 3, ..., summed into a candidate's score.
MAX_HARMONIC = 7
#: Smallest swap correlation of the harmonic wave (its swap power over the
#: variance of its modes): ``1 - 2 p`` for a wave that skips a change of sign
#: in a share ``p`` of the cycles, so 0.3 admits phase slips in up to a third
#: of them; noise gives about 0.1 (calibrated on :func:`synthetic_surface`).
HARMONIC_SWAP = 0.3
#: Skewness above which :func:`harmonic_wave` calls a wave cusped: the wave's
#: modes of a noise-free ``1 - 2|sin|`` cusp give 0.50, a trochoid (k a = 0.9)
#: 0.95, a sinusoid 0; with noise of half the amplitude 0.2, 0.4 and 0.0.
HARMONIC_CUSP_SKEWNESS = 0.1


@dataclass(frozen=True)
class HarmonicWave:
    """A subharmonic standing wave scored with its odd spatial harmonics
    (:func:`harmonic_wave`; ch. 6, figs 6.13-6.15: slow, cusped f/2 waves and
    the f/4 waves, only cusped in the thesis).

    Attributes
    ----------
    detected : bool
        The best candidate fundamental swaps (``swap >= min_swap``), beats the
        shuffled-cycle null (``p_value <= p_level``), has at least
        ``min_amplitude`` rms height and a wavelength below ``max_wavelength``.
    harmonic : ``"f/2"`` or ``"f/4"``
    n_peaks : float
        ``W / lambda`` of the fundamental (NaN when nothing swaps).
    wavelength : float
        ``lambda = W / n_peaks`` [m].
    score : float
        The candidate's swap power summed over its odd harmonics n, 3n, 5n, ...
        (:data:`MAX_HARMONIC`) [m^2].
    fundamental_power : float
        Swap power of the fundamental mode alone [m^2].
    harmonic_share : float
        Share of ``score`` carried by the harmonics 3n, 5n, ... (0 for a
        sinusoid; larger for sharp cusps).
    swap : float
        ``score`` over the variance of the same modes (1: they flip sign every
        ``lag`` cycles; 0: a random surface).
    significance : float
        ``score`` over the median of the shuffled null's best score.
    p_value : float
        ``(1 + k) / (1 + shuffles)``, ``k`` the shuffles scoring at least as high.
    amplitude : float
        ``sqrt(score)``: rms height of the swapping wave [m].
    skewness : float
        Skewness over x of the profiles restricted to modes n and above,
        averaged over the cycles (0 for a sinusoid, > 0 for cusps: sharp peaks,
        round troughs).
    shape : ``"round"`` or ``"cusp"`` (skewness above ``cusp_skewness``)
    spikes : int
        Profile columns replaced as particles in flight (despiking).
    drift : float
        Net displacement of the fundamental along x from the first to the last
        recorded cycle, in wavelengths (from the unwrapped phase of ``b_c**2``,
        blind to the sign changes; 0 between walls, where modes cannot move;
        NaN when nothing swaps).
    lag : int
        1 (f/2) or 2 (f/4).
    width : float
    spatial : pandas.Series
        Swap power per mode [m^2], indexed by ``n_peaks``.
    scores : pandas.Series
        The harmonic score of every mode as a fundamental (0 where not a candidate).
    """

    detected: bool
    harmonic: str
    n_peaks: float
    wavelength: float
    score: float
    fundamental_power: float
    harmonic_share: float
    swap: float
    significance: float
    p_value: float
    amplitude: float
    skewness: float
    shape: str
    spikes: int
    drift: float
    lag: int
    width: float
    spatial: pd.Series = field(repr=False)
    scores: pd.Series = field(repr=False)


def _despike(H: np.ndarray, periodic: bool, level: float,
             floor: float = 0.1) -> tuple[np.ndarray, int]:
    """Columns of each profile more than ``level`` robust standard deviations
    (1.4826 x the median absolute deviation from a 5-column running median,
    at least ``floor`` times the profile's standard deviation) above that
    median are set to it: a particle in flight above the surface."""
    if level <= 0:
        return H, 0
    from scipy.ndimage import median_filter
    size = [1] * (H.ndim - 1) + [5]
    med = median_filter(H, size=size, mode="wrap" if periodic else "nearest")
    r = H - med
    mad = 1.4826 * np.median(np.abs(r), axis=-1, keepdims=True)
    spike = r > level * np.maximum(mad, floor * H.std(axis=-1, keepdims=True))
    return np.where(spike, med, H), int(np.count_nonzero(spike))


def _lag_pairs(cyc: np.ndarray, lag: int) -> tuple[np.ndarray, np.ndarray]:
    """Indices i of recorded cycles with the cycle ``lag`` later also recorded."""
    pos = {int(c): i for i, c in enumerate(cyc)}
    return np.array([i for i, c in enumerate(cyc) if int(c) + lag in pos], dtype=np.int64), \
        np.array([pos[int(c) + lag] for c in cyc if int(c) + lag in pos], dtype=np.int64)


def _harmonic_scores(S: np.ndarray, short: np.ndarray, share: float,
                     max_harmonic: int) -> tuple[np.ndarray, np.ndarray]:
    """Per mode index j (n = (j + 1) n_1): the summed positive swap power of its
    odd harmonics, where j is a candidate (short, swap power >= ``share`` x the
    largest among the short modes), else 0; and the candidates."""
    M = S.size
    Sp = np.clip(S, 0.0, None)
    top = float(Sp[short].max()) if np.any(short) else 0.0
    cand = short & (Sp > 0) & (Sp >= share * top)
    T = np.zeros(M)
    for j in np.flatnonzero(cand):
        idx = (j + 1) * np.arange(1, max_harmonic + 1, 2) - 1
        T[j] = float(Sp[idx[idx < M]].sum())
    return T, cand


def harmonic_wave(profile, *, width: float | None = None, periodic: bool = False,
                  harmonic: str = "f/2", max_wavelength: float | None = None,
                  min_amplitude: float = 0.0, min_swap: float = HARMONIC_SWAP,
                  p_level: float = STANDING_P_VALUE, shuffles: int = STANDING_SHUFFLES,
                  despike: float = DESPIKE_LEVEL, fundamental_share: float = FUNDAMENTAL_SHARE,
                  max_harmonic: int = MAX_HARMONIC, cusp_skewness: float = HARMONIC_CUSP_SKEWNESS,
                  seed: int = 0) -> HarmonicWave:
    """Detect a slow or cusped subharmonic standing wave and its number of peaks
    n, scoring each candidate fundamental with its odd spatial harmonics (ch. 6;
    figs 6.13-6.15).

    A standing wave seen once a cycle at a fixed phase changes sign every
    cycle (f/2) or every second cycle (f/4). A cusped wave (sharp peaks that
    become troughs the next time) is not a sinusoid: with peaks at x = k lambda
    one time and at (k + 1/2) lambda the next, its odd spatial harmonics n, 3n,
    5n, ... change sign and its even ones (2n, 4n, ...) stay. The surface's
    cycle-to-cycle wandering (the pattern drifting along x, phase slips,
    particles thrown from the cusps) spreads the power of one Fourier line in
    time (:func:`surface_waves`'s score) without stopping the sign change from
    one cycle to the next, which this detector measures.

    Parameters
    ----------
    profile : Dataset or array (cycles, columns)
        As :func:`standing_wave` (every phase of a SurfaceProfile Dataset is used).
    harmonic : ``"f/2"`` or ``"f/4"``
        The subharmonic: sign change after ``lag`` = 1 or 2 cycles.
    max_wavelength : float, optional
        Waves are modes with ``lambda < max_wavelength`` [m] (default W).
    min_amplitude : float
        Smallest rms height of the wave [m].
    min_swap : float
        Smallest swap correlation (-1 to 1).
    p_level : float
        Largest p-value against the shuffled-cycle null (0-1].
    shuffles : int
        Random permutations of the cycles for the null (>= 19).
    despike : float
        :data:`DESPIKE_LEVEL`; 0 keeps every column.
    fundamental_share : float
        In (0, 1]: :data:`FUNDAMENTAL_SHARE`.
    max_harmonic : int
        Odd harmonics 1, 3, ..., ``max_harmonic`` (>= 1) in a score.
    cusp_skewness : float
        Skewness above which the shape is ``"cusp"`` (:data:`HARMONIC_CUSP_SKEWNESS`).
    seed : int
        Seed of the permutations.

    Returns
    -------
    HarmonicWave

    Notes
    -----
    With ``b_c(k)`` the mode coefficients of the profile of cycle ``c`` minus
    its mean height (the centre-of-mass motion) and minus the mean profile
    (:func:`standing_wave`), the swap power of mode ``k`` at lag ``L`` is
    ``S_k = -Re <b_c b*_{c+L}>_c``. A mode ``j`` whose ``S_j`` is at least
    ``fundamental_share`` of the largest over the short modes is a candidate;
    its score is ``T_j = sum_{m odd <= max_harmonic} max(S_{m j}, 0)``. The
    wave's fundamental is ``argmax T_j``; the null is the same largest score
    after randomly permuting the cycles.
    """
    if harmonic not in WAVE_LAGS:
        raise ValueError(f"harmonic must be one of {list(WAVE_LAGS)}, got {harmonic!r}")
    lag = WAVE_LAGS[harmonic]
    min_amplitude = check_real("min_amplitude", min_amplitude, low=0.0)
    min_swap = check_real("min_swap", min_swap, low=-1.0, high=1.0)
    p_level = check_real("p_level", p_level, low=0.0, high=1.0, low_open=True)
    shuffles = check_int("shuffles", shuffles, 19)
    despike = check_real("despike", despike, low=0.0)
    fundamental_share = check_real("fundamental_share", fundamental_share, low=0.0, high=1.0,
                                   low_open=True)
    max_harmonic = check_int("max_harmonic", max_harmonic, 1)
    cusp_skewness = check_real("cusp_skewness", cusp_skewness, low=0.0)
    seed = check_int("seed", seed, 0)
    H, W, periodic, cyc, max_wavelength = _checked_stack(profile, width, periodic,
                                                         max_wavelength)
    i0, i1 = _lag_pairs(cyc, lag)
    if i0.size < 4:
        raise ValueError(f"profile must hold at least 4 pairs of cycles {lag} apart")
    H, spikes = _despike(H, periodic, despike)
    e = H - H.mean(axis=2, keepdims=True)                      # centre-of-mass motion out
    d = e - e.mean(axis=1, keepdims=True)                      # the bed's mean profile out
    b, n = _mode_heights(d, periodic)
    short = W / n < max_wavelength * (1 - 1e-9)
    if not np.any(short):
        raise ValueError(f"max_wavelength = {max_wavelength} leaves no mode (shortest "
                         f"wavelength {W / n.max()})")

    def swap_of(bb):
        return -np.mean(np.real(bb[:, i0] * np.conj(bb[:, i1])), axis=(0, 1))

    S = swap_of(b)
    V = np.mean(np.abs(b) ** 2, axis=(0, 1))
    T, cand = _harmonic_scores(S, short, fundamental_share, max_harmonic)
    rng = np.random.default_rng(seed)
    C = b.shape[1]
    null = np.empty(shuffles)
    for i in range(shuffles):
        Tn, _ = _harmonic_scores(swap_of(b[:, rng.permutation(C)]), short,
                                 fundamental_share, max_harmonic)
        null[i] = float(Tn.max())
    found = bool(np.any(cand))
    j = int(np.argmax(T)) if found else -1
    obs = float(T[j]) if found else 0.0
    idx = (j + 1) * np.arange(1, max_harmonic + 1, 2) - 1 if found else np.array([], int)
    idx = idx[idx < n.size]
    var = float(V[idx].sum()) if found else 0.0
    swap = obs / var if var > 0 else 0.0
    p = float((1 + np.count_nonzero(null >= obs)) / (1 + shuffles)) if found else 1.0
    med = float(np.median(null))
    sig = _ratio(obs, med, float(V.sum())) if obs > 0 else 0.0
    amp = math.sqrt(obs)
    fund = float(S[j]) if found else 0.0
    skew = 0.0
    if found:
        keep = np.zeros(n.size, dtype=bool)
        keep[j:] = True
        skew = _mode_skewness(e, periodic, keep, b[..., j])
    detected = bool(found and swap >= min_swap and p <= p_level and amp >= min_amplitude)
    nn = float(n[j]) if found else math.nan
    drift = math.nan
    if found:
        drift = 0.0
        if periodic:     # b = A exp(-i k x0): x0 / lambda = -arg(b) / 2 pi, b**2 blind to the sign
            ph = np.unwrap(np.angle(b[0, :, j] ** 2))
            drift = float(-(ph[-1] - ph[0]) / (4 * np.pi))
    return HarmonicWave(detected, harmonic, nn, W / nn if found else math.nan, obs, fund,
                        (obs - max(fund, 0.0)) / obs if obs > 0 else 0.0, float(swap),
                        float(sig), p, amp, float(skew),
                        "cusp" if skew > cusp_skewness else "round", spikes, drift, lag, W,
                        pd.Series(S, index=pd.Index(n, name="n_peaks"), name="swap_power"),
                        pd.Series(T, index=pd.Index(n, name="n_peaks"), name="score"))


def harmonic_wave_windows(profile, *, width: float | None = None, periodic: bool = False,
                          window_cycles: int = 20, step_cycles: int = 10,
                          **kw) -> pd.DataFrame:
    """:func:`harmonic_wave` over windows of ``window_cycles`` consecutive
    recorded cycles, every ``step_cycles``: whether a slow wave keeps one
    number of peaks or switches between neighbouring modes during a run (at
    8 Hz the Table 6.1 bed's cusps swap between n = 2 and 3).

    Parameters
    ----------
    profile : Dataset or array (cycles, columns)
        As :func:`harmonic_wave`.
    window_cycles : int
        Cycles per window (>= 8).
    step_cycles : int
        Cycles between window starts (>= 1).
    **kw
        Passed on to :func:`harmonic_wave` (``harmonic``, ``min_amplitude``, ...).

    Returns
    -------
    pandas.DataFrame
        One row per window: ``first_cycle`` (index of its first recorded
        cycle), ``detected``, ``n_peaks``, ``swap``, ``p_value``, ``amplitude`` [m].
    """
    window_cycles = check_int("window_cycles", window_cycles, 8)
    step_cycles = check_int("step_cycles", step_cycles, 1)
    H, W, periodic, cyc = _profile_stack(profile, width, periodic)
    C = int(cyc[-1]) + 1 if cyc.size else 0            # the cycles, gaps included
    if C < window_cycles:
        raise ValueError(f"window_cycles must be at most the {C} recorded cycles, got "
                         f"{window_cycles}")
    full = np.full((H.shape[0], C, H.shape[2]), np.nan)
    full[:, cyc] = H                                   # a gap stays a gap (NaN: left out)
    rows = []
    for a in range(0, C - window_cycles + 1, step_cycles):
        ds = xr.Dataset({"profile": (("phase", "cycle", "x"), full[:, a:a + window_cycles])},
                        attrs={"kind": "surface_profile", "width": W, "periodic": int(periodic)})
        r = harmonic_wave(ds, **kw)
        rows.append({"first_cycle": int(a), "detected": r.detected, "n_peaks": r.n_peaks,
                     "swap": r.swap, "p_value": r.p_value, "amplitude": r.amplitude})
    return pd.DataFrame(rows)


# --------------------------------------------------------------------------- wave shape
#: Odd spatial harmonics m of the wave's fundamental n whose share of the
#: fundamental, ``sum_m a_mn / a_n``, is the cusp index of :func:`wave_shape`.
SHAPE_ORDERS = (3, 5)
#: Cusp index above which :func:`wave_shape` calls an f/2 wave cusped. A sine
#: gives 0; a ``1 - 2 |sin|`` cusp 0.115 (its harmonics fall as 1/(4 m^2 - 1));
#: a trochoid (Gerstner wave) 0.035, 0.096, 0.18 and 0.25 at k a = 0.3, 0.5,
#: 0.7, 0.9. The threshold sits between the sine with noise (at most 0.02 in
#: the calibration of tests/dem/test_wave_shape.py) and the cusp with noise of
#: half its amplitude (at least 0.08).
CUSP_INDEX = 0.05
#: Smallest power of the fundamental per cycle over the noise floor of one
#: mode for :func:`wave_shape` to name a shape. Below it the fundamental's
#: phase, on which every profile is aligned, wanders by more than about 0.3
#: rad and smears the harmonics (the third by more than a third): the shape
#: is ``"none"``.
SHAPE_SNR = 8.0
#: Smallest robust scale of :func:`wave_shape`'s despiking, as a share of a
#: profile's standard deviation (:func:`harmonic_wave` uses 0.1): at 0.1 the
#: sharp crests of a large, short wave (a k a = 0.5 trochoid 6 mm high, 10 d
#: long) are clipped as particles in flight and its cusp index loses about a
#: third (tests/dem/test_wave_shape.py).
SHAPE_DESPIKE_FLOOR = 0.5
#: Errors by which :func:`wave_shape`'s cusp index must clear the threshold
#: for a shape to be named (else ``"none"``, reason ``"unresolved"``).
SHAPE_MARGIN = 2.0


@dataclass(frozen=True)
class WaveShape:
    """How cusped a standing f/2 (or f/4) surface wave is (:func:`wave_shape`;
    thesis fig 6.13: round f/2 waves at 25 Hz, cusped at 10 Hz, ch. 6.2).

    Attributes
    ----------
    shape : ``"round"``, ``"cusped"`` or ``"none"``
        ``"cusped"`` when ``cusp_index`` exceeds ``threshold`` by at least
        ``min_margin`` errors, ``"round"`` when it falls short of it by as
        much; otherwise ``"none"``, for the ``reason`` given.
    reason : str
        Why the shape is ``"none"``: ``"no wave"`` (:func:`harmonic_wave`
        detects none), ``"weak"`` (``snr < min_snr``: the alignment too noisy)
        or ``"unresolved"`` (``|margin| < min_margin``); ``""`` otherwise.
    cusp_index : float
        ``(a_3n + a_5n) / a_n``: the wave's odd spatial harmonics
        (:data:`SHAPE_ORDERS`) over its fundamental, the profiles aligned on
        the fundamental's crest cycle by cycle (0 for a sine; 0.115 for a
        ``1 - 2 |sin|`` cusp; > 0 for a peaked wave, < 0 for a flat-topped
        one). NaN when nothing swaps.
    cusp_index_error : float
        Its jackknife standard error over blocks of consecutive cycles.
    asymmetry, asymmetry_error : float
        ``a_2n / a_n`` of the aligned profiles, mean profile kept (crest
        against trough: > 0 when the crests are sharper than the troughs, as a
        cusp's 0.20 or a trochoid's; 0 for a sine or a wave that is as sharp
        at its troughs as at its crests) and its error.
    harmonics : pandas.Series
        ``a_mn / a_n`` for m = 1, 2, ... (the even ones with the mean profile,
        the odd ones without), indexed by m.
    margin : float
        ``(cusp_index - threshold) / cusp_index_error``: how many errors the
        shape lies from the threshold (``|margin| < 2``: not resolved).
    snr : float
        Mean power of the fundamental per cycle over the noise floor of one
        mode (the median of the modes that are not harmonics of n).
    phase_jitter : float
        ``sqrt(1 / (2 snr))`` [rad]: the noise on the alignment.
    n_peaks, wavelength, amplitude : float
        Of the wave (:func:`harmonic_wave`); the amplitude is ``a_n``, half
        the fundamental's peak-to-trough height [m].
    detected : bool
        :attr:`HarmonicWave.detected` of the wave.
    phase : int
        Index of the recorded phase used (the one where the wave is largest).
    cycles : int
        Cycles aligned.
    threshold, min_snr, min_margin : float
    x : ndarray
        Positions over one wavelength, crest at ``lambda / 2`` [m].
    profile : ndarray
        The mean aligned profile over one wavelength (odd harmonics without
        the mean profile, even ones with it) [m], mean 0.
    surface : ndarray (2, columns)
        The wave at its two extremes: the despiked profiles, mean height out,
        of the two consecutive recorded cycles with the largest fundamental
        (peaks of one where the troughs of the other are, for an f/2 wave) [m].
    surface_x : ndarray
        Their column centres [m].
    """

    shape: str
    reason: str
    cusp_index: float
    cusp_index_error: float
    asymmetry: float
    asymmetry_error: float
    margin: float
    snr: float
    phase_jitter: float
    n_peaks: float
    wavelength: float
    amplitude: float
    detected: bool
    phase: int
    cycles: int
    threshold: float
    min_snr: float
    min_margin: float
    harmonics: pd.Series = field(repr=False)
    x: np.ndarray = field(repr=False)
    profile: np.ndarray = field(repr=False)
    surface: np.ndarray = field(repr=False)
    surface_x: np.ndarray = field(repr=False)

    def to_dict(self, d_mean: float | None = None) -> dict:
        """The numbers as plain floats (lengths also over ``d_mean`` when given)."""
        out = {k: getattr(self, k) for k in (
            "shape", "reason", "cusp_index", "cusp_index_error", "asymmetry",
            "asymmetry_error", "margin", "snr", "phase_jitter", "n_peaks", "wavelength",
            "amplitude", "detected", "phase", "cycles", "threshold", "min_snr", "min_margin")}
        out = {k: (v if isinstance(v, (str, bool)) else float(v)) for k, v in out.items()}
        out["detected"] = bool(self.detected)
        out["harmonics"] = {int(m): float(v) for m, v in self.harmonics.items()}
        if d_mean is not None:
            d_mean = check_real("d_mean", d_mean, low=0.0, low_open=True)
            out["wavelength_over_d"] = float(self.wavelength / d_mean)
            out["amplitude_over_d"] = float(self.amplitude / d_mean)
        return out


def _aligned_harmonics(e: np.ndarray, d: np.ndarray, n: float, periodic: bool
                       ) -> tuple[np.ndarray, float, np.ndarray]:
    """Per cycle, the coefficients ``A_c(m)`` of the harmonics m n (m = 1, 2, ...)
    of one phase's profiles, rotated so that the fundamental's crest is at
    x = 0 (``A_c(1)`` real and >= 0): odd m from ``d`` (mean profile out), even m
    from ``e`` (mean profile kept); the noise floor of one mode per cycle
    [m^2]; and the orders m."""
    nx = e.shape[-1]
    if periodic:
        k = int(round(n))
        Fe, Fd = np.fft.fft(e, axis=-1) / nx, np.fft.fft(d, axis=-1) / nx
        top = nx // 2 if nx % 2 else nx // 2 - 1          # below Nyquist: a complex line
        orders = np.arange(1, top // k + 1)
        if not orders.size:
            return np.zeros((e.shape[0], 0), dtype=complex), 0.0, orders
        rot = np.exp(-1j * np.angle(Fd[:, k]))
        A = np.stack([(Fd if m % 2 else Fe)[:, m * k] * rot ** m for m in orders], axis=1)
        A = 2.0 * A                                         # cos amplitude of each line
        other = np.ones(top, dtype=bool)
        other[k - 1::k] = False
        noise = (4.0 * float(np.median(np.abs(Fd[:, 1:top + 1][:, other]) ** 2)) / math.log(2.0)
                 if other.any() else 0.0)      # median of an exponential: ln 2 x its mean
    else:
        from scipy.fft import dct
        k = int(round(2 * n))                               # half wavelengths across W
        Fe = dct(e, type=2, norm="ortho", axis=-1) * math.sqrt(2.0 / nx)
        Fd = dct(d, type=2, norm="ortho", axis=-1) * math.sqrt(2.0 / nx)
        orders = np.arange(1, (nx - 1) // k + 1)
        if not orders.size:
            return np.zeros((e.shape[0], 0), dtype=complex), 0.0, orders
        sgn = np.where(Fd[:, k] < 0, -1.0, 1.0)
        A = np.stack([(Fd if m % 2 else Fe)[:, m * k] * sgn ** m for m in orders],
                     axis=1).astype(complex)
        other = np.ones(nx - 1, dtype=bool)
        other[k - 1::k] = False
        noise = (float(np.median(Fd[:, 1:][:, other] ** 2)) / 0.454936 if other.any()
                 else 0.0)                     # median of chi^2(1): 0.455 x its mean
    return A, float(noise), orders


def _jackknife(A: np.ndarray, stat, blocks: int) -> tuple[float, float]:
    """``stat`` of the cycles' rows ``A`` and its jackknife standard error over
    ``blocks`` blocks of consecutive rows."""
    value = stat(A)
    edges = np.linspace(0, A.shape[0], blocks + 1).astype(int)
    loo = np.array([stat(np.delete(A, np.s_[a:b], axis=0))
                    for a, b in zip(edges[:-1], edges[1:], strict=True)])
    loo = loo[np.isfinite(loo)]
    if loo.size < 2:
        return value, math.nan
    err = math.sqrt((loo.size - 1) / loo.size * float(np.sum((loo - loo.mean()) ** 2)))
    return value, err


def wave_shape(profile, *, width: float | None = None, periodic: bool = False,
               harmonic: str = "f/2", threshold: float = CUSP_INDEX,
               min_snr: float = SHAPE_SNR, min_margin: float = SHAPE_MARGIN,
               min_amplitude: float = 0.0,
               despike: float = DESPIKE_LEVEL, blocks: int = 10,
               wave: HarmonicWave | None = None, seed: int = 0) -> WaveShape:
    """Classify a standing subharmonic surface wave as round or cusped (thesis
    fig 6.13: f/2 waves round at 25 Hz and cusped at 10 Hz, Gamma = 2.0, W/d =
    200, h0/d = 40; ch. 6.2: f/4 waves only cusped).

    The wave is found by :func:`harmonic_wave` (its fundamental, n peaks across
    W). Each cycle's profile (despiked, its mean height, the centre-of-mass
    motion, removed) is shifted so that the fundamental's crest lies at x =
    0: the two extreme configurations of the f/2 wave, peaks where the troughs
    were a cycle before, then have the same shape. Averaged over the cycles,
    the harmonics m n of the aligned profile, ``a_mn``, describe one
    wavelength of the wave: a sine has only ``a_n``; a wave with sharp crests
    (a ``1 - 2 |sin|`` cusp, a trochoid) has odd harmonics ``a_3n, a_5n > 0``,
    and, sharper at its crests than at its troughs, ``a_2n > 0``.

    Parameters
    ----------
    profile : Dataset or array (cycles, columns)
        As :func:`harmonic_wave` (a SurfaceProfile Dataset with ``keep=True``,
        or heights [m] with ``width`` and ``periodic``). With several phases,
        the phase where the wave's fundamental is largest is used.
    harmonic : ``"f/2"`` or ``"f/4"``
    threshold : float
        Cusp index above which the wave is ``"cusped"`` (:data:`CUSP_INDEX`).
    min_snr : float
        Smallest fundamental power per cycle over the noise floor for a shape
        (:data:`SHAPE_SNR`; > 0).
    min_margin : float
        Errors by which the cusp index must clear ``threshold`` (>= 0;
        :data:`SHAPE_MARGIN`).
    min_amplitude : float
        Passed to :func:`harmonic_wave` (its detection) [m].
    despike : float
        :data:`DESPIKE_LEVEL`; 0 keeps every column.
    blocks : int
        Blocks of consecutive cycles of the jackknife error (>= 2).
    wave : HarmonicWave, optional
        The wave already found in ``profile`` (skips :func:`harmonic_wave`).
    seed : int
        Seed of :func:`harmonic_wave`'s shuffles.

    Returns
    -------
    WaveShape

    Notes
    -----
    In a periodic bed, with ``F_c(k)`` the Fourier coefficient of mode k
    (k waves across W) of cycle c and ``phi_c = arg F_c(n)``, the aligned
    harmonic is ``A_c(m) = 2 F_c(m n) exp(-i m phi_c)``; between side walls
    (cosine modes, antinodes at the walls) ``A_c(m) = F_c(m n) sign(F_c(n))^m``.
    Odd m are taken from the profile minus the bed's mean profile (the part
    that swaps: a mound or a static pattern cannot enter), even m with it
    (a cusp's even harmonics do not swap: they are in the mean profile). The
    cusp index is ``sum_{m in SHAPE_ORDERS} Re<A(m)> / Re<A(1)>``. Noise on
    ``F_c(n)`` jitters the alignment and shrinks ``a_mn`` by about ``exp(-m^2
    sigma^2 / 2)``, ``sigma^2 = 1 / (2 snr)``; additive noise at ``m n``
    averages to zero, so a sine does not turn cusped with noise.
    """
    if harmonic not in WAVE_LAGS:
        raise ValueError(f"harmonic must be one of {list(WAVE_LAGS)}, got {harmonic!r}")
    threshold = check_real("threshold", threshold)
    min_snr = check_real("min_snr", min_snr, low=0.0, low_open=True)
    min_margin = check_real("min_margin", min_margin, low=0.0)
    min_amplitude = check_real("min_amplitude", min_amplitude, low=0.0)
    despike = check_real("despike", despike, low=0.0)
    blocks = check_int("blocks", blocks, 2)
    seed = check_int("seed", seed, 0)
    if wave is not None and not isinstance(wave, HarmonicWave):
        raise ValueError(f"wave must be a HarmonicWave or None, got {type(wave).__name__}")
    H, W, periodic, cyc, _ = _checked_stack(profile, width, periodic, None)
    if wave is None:
        wave = harmonic_wave(profile, width=width, periodic=periodic, harmonic=harmonic,
                             min_amplitude=min_amplitude, despike=despike, seed=seed)
    empty = pd.Series([], dtype=float, index=pd.Index([], name="m", dtype=int), name="a_over_a1")
    nan = math.nan
    if not math.isfinite(wave.n_peaks):
        return WaveShape("none", "no wave", nan, nan, nan, nan, nan, 0.0, nan, nan, nan, 0.0,
                         False, 0, 0, threshold, min_snr, min_margin, empty, np.array([]),
                         np.array([]), np.zeros((0, H.shape[-1])), np.array([]))
    n = float(wave.n_peaks)
    H, _ = _despike(H, periodic, despike, SHAPE_DESPIKE_FLOOR)
    e = H - H.mean(axis=2, keepdims=True)                       # centre-of-mass motion out
    d = e - e.mean(axis=1, keepdims=True)                       # the bed's mean profile out
    best = None
    for p in range(H.shape[0]):
        A, noise, orders = _aligned_harmonics(e[p], d[p], n, periodic)
        if not orders.size:                 # the fundamental at the grid's Nyquist line
            continue
        power = float(np.mean(np.abs(A[:, 0]) ** 2))
        if best is None or power > best[0]:
            best = (power, p, A, noise, orders)
    if best is None:
        return WaveShape("none", "unresolved", nan, nan, nan, nan, nan, 0.0, nan, n, W / n,
                         0.0, bool(wave.detected), 0, 0, threshold, min_snr, min_margin,
                         empty, np.array([]), np.array([]), np.zeros((0, H.shape[-1])),
                         np.array([]))
    power, p, A, noise, orders = best
    snr = power / noise if noise > 0 else math.inf
    jitter = math.sqrt(1.0 / (2.0 * snr)) if snr > 0 else math.inf
    C = A.shape[0]
    blocks = min(blocks, C)
    use = [int(m) - 1 for m in SHAPE_ORDERS if m <= orders.size]

    def ratio(idx):
        def f(a):
            r = np.real(a.mean(axis=0))
            return float(sum(r[i] for i in idx) / r[0]) if r[0] > 0 else nan
        return f

    ci, ci_err = _jackknife(A, ratio(use), blocks) if use else (nan, nan)
    asym, asym_err = _jackknife(A, ratio([1]), blocks) if orders.size >= 2 else (nan, nan)
    mean = np.mean(A, axis=0)
    a1 = float(np.real(mean[0]))
    harm = pd.Series(np.real(mean) / a1 if a1 > 0 else np.full(orders.size, nan),
                     index=pd.Index(orders.astype(int), name="m"), name="a_over_a1")
    # one wavelength, crest at lambda / 2 (x' = x - lambda / 2 from the crest)
    lam = W / n
    x = (np.arange(64) + 0.5) * lam / 64
    th = TWO_PI * (x - lam / 2) / lam
    prof = np.sum(np.real(mean)[:, None] * np.cos(orders[:, None] * th[None, :]), axis=0)
    if math.isfinite(ci_err) and ci_err > 0:
        margin = (ci - threshold) / ci_err
    elif ci_err == 0 and math.isfinite(ci):                # noise-free profiles
        margin = math.copysign(math.inf, ci - threshold) if ci != threshold else 0.0
    else:
        margin = nan
    i0, i1 = _lag_pairs(cyc, 1)
    if i0.size:
        k = int(np.argmax(np.abs(A[i0, 0]) ** 2 + np.abs(A[i1, 0]) ** 2))
        surface = e[p][[i0[k], i1[k]]]
    else:
        surface = np.zeros((0, H.shape[-1]))
    shape, reason = "none", ""
    if not wave.detected:
        reason = "no wave"
    elif snr < min_snr:
        reason = "weak"
    elif not (abs(margin) >= min_margin and margin != 0):   # NaN fails too
        reason = "unresolved"
    else:
        shape = "cusped" if ci > threshold else "round"
    return WaveShape(shape, reason, ci, ci_err, asym, asym_err, float(margin), float(snr),
                     float(jitter), n, lam, max(a1, 0.0), bool(wave.detected), int(p), int(C),
                     threshold, min_snr, min_margin, harm, x, prof, surface,
                     (np.arange(H.shape[-1]) + 0.5) * W / H.shape[-1])


#: The thesis's f/2 wave shapes by drive frequency [Hz] (fig 6.13: Gamma = 2.0,
#: W/d = 200, h0/d = 40: "f/2 round-shaped waves (top) and cusp-shaped waves
#: (bottom)" at 25 and 10 Hz).
THESIS_SHAPES = {25.0: "round", 10.0: "cusped"}

#: Shapes of :func:`wave_shape_calibration`: (shape, sharpness, expected label).
CALIBRATION_SHAPES = (("round", 0.9, "round"), ("cusp", 0.9, "cusped"),
                      ("trochoid", 0.5, "cusped"), ("trochoid", 0.9, "cusped"))


def wave_shape_calibration(*, n_peaks=(2, 3, 4, 6, 8, 10), amplitudes=(1.5e-3, 3e-3, 6e-3),
                           seeds=(0, 1, 2), noise: float = 1.5e-3, com_amplitude: float = 1e-3,
                           com_period_two: float = 1e-3, drift: float = 0.05,
                           spikes: float = 0.01, slips: float = 0.05, cycles: int = 80,
                           columns: int = 200, width: float = 0.2,
                           threshold: float = CUSP_INDEX) -> pd.DataFrame:
    """:func:`wave_shape` on :func:`synthetic_surface` profiles of known shape
    (:data:`CALIBRATION_SHAPES`: round, ``1 - 2 |sin|`` cusps, trochoids of
    k a = 0.5 and 0.9) with noise, centre-of-mass motion (random and period
    two), drift, phase slips and particles in flight: the calibration of
    :data:`CUSP_INDEX` (fig 6.13).

    Parameters
    ----------
    n_peaks, amplitudes, seeds : sequences
        Whole numbers of peaks (periodic bed), half peak-to-trough heights [m]
        and seeds; every combination with every shape.
    noise, com_amplitude, com_period_two, drift, spikes, slips, cycles, columns, width :
        As :func:`synthetic_surface`.
    threshold : float
        Passed to :func:`wave_shape`.

    Returns
    -------
    pandas.DataFrame
        One row per profile: ``shape``, ``sharpness``, ``expected``,
        ``n_peaks``, ``amplitude``, ``seed``, and :func:`wave_shape`'s
        ``label``, ``reason``, ``cusp_index``, ``cusp_index_error``,
        ``asymmetry``, ``snr``, ``n_found``.
    """
    def seq(name, values, check):
        if isinstance(values, (str, bytes)) or not hasattr(values, "__iter__"):
            raise ValueError(f"{name} must be a sequence, got {values!r}")
        out = [check(name, v) for v in values]
        if not out:
            raise ValueError(f"{name} must not be empty")
        return out

    n_peaks = seq("n_peaks", n_peaks, lambda k, v: check_int(k, v, 1))
    amplitudes = seq("amplitudes", amplitudes, lambda k, v: check_real(k, v, low=0.0))
    seeds = seq("seeds", seeds, lambda k, v: check_int(k, v, 0))
    threshold = check_real("threshold", threshold)
    rows = []
    for shape, sharp, expected in CALIBRATION_SHAPES:
        for n in n_peaks:
            for amp in amplitudes:
                for s in seeds:
                    H = synthetic_surface(n, cycles=cycles, columns=columns, width=width,
                                          amplitude=amp, shape=shape, sharpness=sharp,
                                          noise=noise, com_amplitude=com_amplitude,
                                          com_period_two=com_period_two, drift=drift,
                                          spikes=spikes, slips=slips, seed=s)
                    r = wave_shape(H, width=width, periodic=True, threshold=threshold)
                    rows.append(dict(shape=shape, sharpness=sharp if shape == "trochoid"
                                     else math.nan, expected=expected, n_peaks=int(n),
                                     amplitude=float(amp), seed=int(s), label=r.shape,
                                     reason=r.reason, cusp_index=r.cusp_index,
                                     cusp_index_error=r.cusp_index_error,
                                     asymmetry=r.asymmetry, snr=r.snr, n_found=r.n_peaks))
    return pd.DataFrame(rows)


def _mode_skewness(d: np.ndarray, periodic: bool, keep: np.ndarray,
                   fundamental: np.ndarray) -> float:
    """Skewness over x of each profile ``d`` (centre of mass out, the mean
    profile kept: it holds a standing cusp's even harmonics) restricted to the
    modes ``keep`` (the wave's fundamental and shorter ones), averaged over the
    cycles weighted by the fundamental's power."""
    nx = d.shape[-1]
    if periodic:
        F = np.fft.rfft(d, axis=-1)
        mask = np.zeros(F.shape[-1], dtype=bool)
        mask[1:][: keep.size] = keep
        hp = np.fft.irfft(np.where(mask, F, 0.0), n=nx, axis=-1)
    else:
        from scipy.fft import dct, idct
        F = dct(d, type=2, norm="ortho", axis=-1)
        mask = np.zeros(nx, dtype=bool)
        mask[1:][: keep.size] = keep
        hp = idct(np.where(mask, F, 0.0), type=2, norm="ortho", axis=-1)
    sd = hp.std(axis=-1)
    with np.errstate(invalid="ignore", divide="ignore"):
        sk = np.where(sd > 0, np.mean((hp - hp.mean(axis=-1, keepdims=True)) ** 3, axis=-1)
                      / sd ** 3, 0.0)
    w = np.abs(fundamental) ** 2
    return float(np.sum(sk * w) / np.sum(w)) if np.sum(w) > 0 else 0.0


def synthetic_surface(n_peaks: float, *, cycles: int = 80, columns: int = 200,
                      width: float = 0.2, amplitude: float = 3e-3, shape: str = "round",
                      harmonic: str = "f/2", sharpness: float = 0.9, noise: float = 0.0,
                      com_amplitude: float = 0.0, com_period_two: float = 0.0,
                      mean_height: float = 0.015, mound: float = 0.0, drift: float = 0.0,
                      slips: float = 0.0, spikes: float = 0.0, spike_height: float | None = None,
                      periodic: bool = True, seed: int = 0) -> np.ndarray:
    """Free-surface profiles of a standing subharmonic wave with a known number of
    peaks, once a cycle at one phase, for calibrating :func:`harmonic_wave`,
    :func:`standing_wave` and :func:`surface_waves` (ch. 6, fig 6.13: round and
    cusped f/2 waves; only cusped f/4 waves).

    Parameters
    ----------
    n_peaks : float
        Wave peaks across the width, ``W / lambda`` (> 0; whole in a periodic
        bed, a multiple of 1/2 between walls, antinodes at the walls).
    cycles, columns : int
        Profiles (>= 8) and columns over ``width`` [m] (>= 8).
    amplitude : float
        Half the peak-to-trough height [m] (>= 0).
    shape : ``"round"``, ``"cusp"`` or ``"trochoid"``
        ``round``: ``cos(k x)``; ``cusp``: ``1 - 2 |sin(k x / 2)|`` (sharp
        peaks, round troughs; odd harmonics fall as 1/m^2); ``trochoid``: a
        Gerstner wave with ``k a = sharpness`` (a cusp at the crest as it
        tends to 1).
    harmonic : ``"f/2"`` (peaks become troughs every cycle) or ``"f/4"`` (the
        temporal factor ``sqrt(2) cos(pi c / 2 + pi / 4)``: after two cycles).
    sharpness : float
        ``k a`` of the trochoid, in (0, 1).
    noise : float
        rms white noise per column [m].
    com_amplitude : float
        rms random cycle-to-cycle change of the mean height [m] (centre of mass).
    com_period_two : float
        Mean height up and down every other cycle [m] (the bed's own period-2
        flight, no wave).
    mean_height, mound : float
        The bed's mean height and a parabolic mound's height at mid-width [m].
    drift : float
        rms random walk of the wave's position per cycle, in wavelengths
        (periodic beds only).
    slips : float
        Probability per cycle that the wave skips one change of sign (a phase
        slip: it keeps its shape one cycle longer), in [0, 1).
    spikes : float
        Share of columns topped by a particle in flight, each ``spike_height``
        (default 4 ``amplitude`` + 2 mm) above the surface.
    periodic : bool
    seed : int

    Returns
    -------
    ndarray (cycles, columns) of heights [m] (x at the column centres).
    """
    n_peaks = check_real("n_peaks", n_peaks, low=0.0, low_open=True)
    cycles = check_int("cycles", cycles, 8)
    columns = check_int("columns", columns, 8)
    width = check_real("width", width, low=0.0, low_open=True)
    amplitude = check_real("amplitude", amplitude, low=0.0)
    _check_choice("shape", shape, SYNTHETIC_SHAPES)
    if harmonic not in WAVE_LAGS:
        raise ValueError(f"harmonic must be one of {list(WAVE_LAGS)}, got {harmonic!r}")
    sharpness = check_real("sharpness", sharpness, low=0.0, high=1.0, low_open=True,
                           high_open=True)
    noise, com_amplitude, com_period_two = (check_real(k, v, low=0.0) for k, v in (
        ("noise", noise), ("com_amplitude", com_amplitude), ("com_period_two", com_period_two)))
    mean_height = check_real("mean_height", mean_height)
    mound = check_real("mound", mound)
    drift = check_real("drift", drift, low=0.0)
    slips = check_real("slips", slips, low=0.0, high=1.0, high_open=True)
    spikes = check_real("spikes", spikes, low=0.0, high=1.0)
    spike_height = (4 * amplitude + 2e-3 if spike_height is None
                    else check_real("spike_height", spike_height, low=0.0))
    periodic = _check_bool("periodic", periodic)
    seed = check_int("seed", seed, 0)
    if periodic and abs(n_peaks - round(n_peaks)) > 1e-9:
        raise ValueError(f"n_peaks must be whole in a periodic bed, got {n_peaks}")
    if not periodic and abs(2 * n_peaks - round(2 * n_peaks)) > 1e-9:
        raise ValueError(f"n_peaks must be a multiple of 1/2 between walls, got {n_peaks}")
    if not periodic and drift > 0:
        raise ValueError("drift must be 0 between walls (the antinodes stay at the walls)")
    rng = np.random.default_rng(seed)
    x = (np.arange(columns) + 0.5) * width / columns
    k = TWO_PI * n_peaks / width
    c = np.arange(cycles)
    lag = WAVE_LAGS[harmonic]
    # the wave's own clock: one tick a cycle, one tick lost at each phase slip
    tick = c - np.cumsum(rng.random(cycles) < slips) if slips else c
    s = (-1.0) ** tick if lag == 1 else math.sqrt(2) * np.cos(np.pi * tick / 2 + np.pi / 4)
    shift = np.cumsum(drift * rng.standard_normal(cycles)) / n_peaks * width if drift else \
        np.zeros(cycles)

    def g(theta):                                    # the shape, crest at theta = 0, in [-1, 1]
        if shape == "round":
            return np.cos(theta)
        if shape == "cusp":
            return 1.0 - 2.0 * np.abs(np.sin(np.mod(theta, TWO_PI) / 2.0))
        th = np.linspace(-np.pi, np.pi, 2001)
        xs, ys = th - sharpness * np.sin(th), sharpness * np.cos(th)
        ys = (ys - ys.min()) / (ys.max() - ys.min()) * 2 - 1
        return np.interp(np.mod(theta + np.pi, TWO_PI) - np.pi, xs, ys)

    H = np.empty((cycles, columns))
    for i in range(cycles):
        th = k * (x[None, :] - shift[i])[0]
        up, down = g(th), g(th + np.pi)              # peaks, and peaks where troughs were
        H[i] = amplitude * (0.5 * (1 + s[i]) * up + 0.5 * (1 - s[i]) * down)
    H += mean_height + mound * (1 - (2 * x / width - 1) ** 2)[None, :]
    H += (com_amplitude * rng.standard_normal(cycles) + com_period_two * (-1.0) ** c)[:, None]
    if noise:
        H += noise * rng.standard_normal(H.shape)
    if spikes:
        H += spike_height * (rng.random(H.shape) < spikes)
    return H


# --------------------------------------------------------------------------- kinks
@dataclass(frozen=True)
class Kinks:
    """Kinks of a bed from the bins' f/2 phase (ch. 7.3).

    Attributes
    ----------
    n_kinks : int
    positions : ndarray
        Kink positions x [m] (container frame), increasing.
    spacing : float or None
        Mean distance between neighbouring kinks ``l`` [m] (across the seam
        in a periodic bed); None with fewer than 2 kinks.
    section : ndarray of int
        Per bin: +1 / -1 (the two sections landing a cycle apart), 0 where
        the f/2 amplitude is below ``min_amplitude``.
    projection : ndarray
        Per bin: the f/2 coefficient projected on the principal phase.
    relative_amplitude : ndarray
        Per bin: f/2 amplitude over sqrt(2) times the signal's standard deviation.
    phase : ndarray
        Per bin: phase of the f/2 coefficient [rad].
    x : ndarray
        Bin centres [m].
    signal : str
    period_two_bins : int
        Bins with a significant f/2 motion.
    """

    n_kinks: int
    positions: np.ndarray
    spacing: float | None
    section: np.ndarray = field(repr=False)
    projection: np.ndarray = field(repr=False)
    relative_amplitude: np.ndarray = field(repr=False)
    phase: np.ndarray = field(repr=False)
    x: np.ndarray = field(repr=False)
    signal: str = "floor_contact"
    period_two_bins: int = 0
    width: float = 0.0
    periodic: bool = False


def kinks(series: xr.Dataset, *, signal: str = "floor_contact",
          min_amplitude: float = KINK_AMPLITUDE) -> Kinks:
    """Kinks from a :class:`BinSeries` Dataset.

    Parameters
    ----------
    series : BinSeries Dataset
        At least 4 whole cycles (the last even number of cycles is used).
    signal : ``"floor_contact"`` (default) or ``"vy"``
        The bins' floor contact (sections land a cycle apart) or vertical
        velocity.
    min_amplitude : float
        In (0, 1]: bins whose f/2 amplitude is below this fraction of
        ``sqrt(2)`` times their signal's standard deviation do not vote.

    Notes
    -----
    With ``Z_b`` the f/2 Fourier coefficient of bin ``b``, the principal
    phase is ``phi_0 = arg(sum_b Z_b^2) / 2`` (the two sections sit at
    ``phi_0`` and ``phi_0 + pi``); ``p_b = Re(Z_b exp(-i phi_0))``. A kink is
    a sign change of ``p`` between neighbouring voting bins (and across the
    seam of a periodic bed), placed where ``p`` interpolates to zero.
    """
    _check_kind("series", series, "bin_series", "BinSeries.dataset()")
    _check_choice("signal", signal, ("floor_contact", "vy"))
    min_amplitude = check_real("min_amplitude", min_amplitude, low=0.0, high=1.0, low_open=True)
    C, S = _whole_cycles(series, 2)
    N = C * S
    a = series[signal].values[-N:]
    mean = np.nanmean(a, axis=0)
    a = np.where(np.isfinite(a), a, mean[None, :]) - mean[None, :]
    t = np.arange(N)
    Z = (2.0 / N) * (a * np.exp(-1j * np.pi * t / S)[:, None]).sum(axis=0)   # f/2 line
    std = a.std(axis=0)
    with np.errstate(invalid="ignore", divide="ignore"):
        rel = np.where(std > 0, np.abs(Z) / (math.sqrt(2.0) * std), 0.0)
    phi0 = 0.5 * np.angle(np.sum(Z ** 2))
    p = np.real(Z * np.exp(-1j * phi0))
    vote = rel >= min_amplitude
    sec = np.where(vote, np.sign(p), 0).astype(int)
    x = series.x.values
    W = float(series.attrs["width"])
    periodic = bool(int(series.attrs["periodic"]))
    idx = np.nonzero(sec)[0]
    pos = []
    pairs = list(zip(idx[:-1], idx[1:], strict=True))
    if periodic and idx.size >= 2:
        pairs.append((idx[-1], idx[0]))
    for i, j in pairs:
        if sec[i] == sec[j]:
            continue
        xi, xj = x[i], x[j]
        if xj <= xi:
            xj += W
        xk = xi + (xj - xi) * p[i] / (p[i] - p[j])
        pos.append(xk - W if xk >= W else xk)
    pos_arr = np.sort(np.array(pos, dtype=float))
    n = pos_arr.size
    spacing: float | None = None
    if n >= 2:
        gaps = np.diff(pos_arr)
        if periodic:
            gaps = np.append(gaps, pos_arr[0] + W - pos_arr[-1])
        spacing = float(gaps.mean())
    return Kinks(n, pos_arr, spacing, sec, p, rel, np.angle(Z), x, signal, int(vote.sum()), W,
                 periodic)


# --------------------------------------------------------------------------- classifier
@dataclass(frozen=True)
class Phenomena:
    """Which fig 3.8 phenomena one run shows.

    ``flags`` maps each name of :data:`PHENOMENA` to True/False (None when
    its detector was not given); ``evidence`` holds the numbers behind them.
    """

    flags: dict
    evidence: dict

    @property
    def present(self) -> list:
        """The names flagged True, in the order of :data:`PHENOMENA`."""
        return [k for k in PHENOMENA if self.flags.get(k)]


def _peak(peaks: pd.DataFrame, component: str, harmonic: str):
    r = peaks[(peaks["component"] == component) & (peaks["harmonic"] == harmonic)]
    return None if r.empty else r.iloc[0]


def classify_phenomena(*, convection=None, mound: dict | None = None,
                       peaks: pd.DataFrame | None = None, surface: SurfaceWaves | None = None,
                       flights: pd.DataFrame | None = None, kinks: Kinks | None = None,
                       standing: StandingWave | None = None,
                       convection_sigma: float = 2.0,
                       alternation_level: float = measure.ALTERNATION_LEVEL,
                       long_flight: float = measure.LONG_FLIGHT,
                       uniform_level: float = UNIFORM_LEVEL,
                       cycles: float | None = None,
                       rate_level: float = measure.FLIGHT_RATE_LEVEL) -> Phenomena:
    """Join one run's detectors into the phase-map classes of fig 3.8.

    Rules (each uses only its own detector; a missing detector gives None):

    * ``convection``: the wall indicator (3.3) ``dy_w < 0``, by more than
      ``convection_sigma`` errors when an error is known and by at least the
      indicator's floor (:meth:`dem.analysis.fields.WallConvection.significant`: a
      bed at rest creeps; a float is taken as ``dy_w`` with no error or floor).
    * ``mound``: ``mound["detected"]`` (:func:`dem.analysis.fields.mound`: above the
      scatter and :data:`dem.analysis.fields.MOUND_FLOOR` diameters).
    * ``period_doubling``: two flight times, the odd/even alternation of the
      flights (:func:`dem.analysis.measure.alternation`) above ``alternation_level`` T.
    * ``long_flight``: the single flight again above Gamma*_1: most flights
      longer than ``long_flight`` T (the inelastic ball's >= 1.5 T), or, when
      ``cycles`` (the cycles the flights were recorded over) is given, fewer
      than ``rate_level`` flights a cycle (one flight every second cycle; a
      deep bed's flight there lasts only 1.3-1.4 T, e.g. the Table 3.1 bed at
      Gamma = 4.6).
    * ``kinks``: at least one kink (:func:`kinks`).
    * ``f2_waves``: the surface alternates every cycle (``surface.subharmonic
      == "f/2"``), or the horizontal bin velocity has a significant f/2 peak
      whose bins do not move together (``uniform_fraction < uniform_level``).
    * ``f4_waves``: likewise at f/4 (surface, or vx / vy peak not uniform).
    * ``standing_f2``: the standing f/2 wave itself, centre-of-mass motion
      removed (``standing.detected``, :func:`standing_wave`); unlike
      ``f2_waves`` it does not fire for a bed that only flies with period 2.

    ``peaks`` is :func:`subharmonic_peaks` output; ``flights`` is
    :func:`dem.analysis.measure.detect_flights` output (after the transient).
    """
    convection_sigma = check_real("convection_sigma", convection_sigma, low=0.0)
    alternation_level = check_real("alternation_level", alternation_level, low=0.0, low_open=True)
    long_flight = check_real("long_flight", long_flight, low=0.0, low_open=True)
    uniform_level = check_real("uniform_level", uniform_level, low=0.0, high=1.0)
    rate_level = check_real("rate_level", rate_level, low=0.0, high=1.0, low_open=True)
    if cycles is not None:
        cycles = check_real("cycles", cycles, low=0.0, low_open=True)
    flags: dict[str, Any] = dict.fromkeys(PHENOMENA)
    ev: dict[str, Any] = {}
    if convection is not None:
        conv = convection if isinstance(convection, WallConvection) else \
            WallConvection(check_real("convection", convection), None, 0)
        ev["dy_w"], ev["dy_w_error"], ev["dy_w_floor"] = conv.dy_w, conv.error, conv.floor
        flags["convection"] = conv.significant(convection_sigma)
    if mound is not None:
        if not isinstance(mound, dict) or "detected" not in mound:
            raise ValueError("mound must be the dict of dem.analysis.fields.mound()")
        flags["mound"] = bool(mound["detected"])
        ev["mound_height"] = float(mound["height"])
    if flights is not None:
        if not isinstance(flights, pd.DataFrame) or "flight_time" not in flights:
            raise ValueError("flights must be a DataFrame with a flight_time column "
                             "(dem.analysis.measure.detect_flights)")
        ft = flights["flight_time"].to_numpy(dtype=float)
        if ft.size < 4:
            raise ValueError(f"flights must hold at least 4 flights, got {ft.size}")
        alt = measure.alternation(ft)
        share = float(np.mean(ft > long_flight))
        ev.update(alternation=alt, long_flight_share=share)
        flags["period_doubling"] = bool(alt > alternation_level)
        flags["long_flight"] = bool(share > 0.5)
        if cycles is not None:
            rate = ft.size / cycles
            ev["flights_per_cycle"] = rate
            flags["long_flight"] = bool(share > 0.5 or rate < rate_level)
    if kinks is not None:
        if not isinstance(kinks, Kinks):
            raise ValueError(f"kinks must be a dem.analysis.waves.Kinks, got {type(kinks).__name__}")
        flags["kinks"] = kinks.n_kinks >= 1
        ev["n_kinks"] = kinks.n_kinks
        ev["kink_spacing"] = kinks.spacing
    if standing is not None:
        if not isinstance(standing, StandingWave):
            raise ValueError(f"standing must be a dem.analysis.waves.StandingWave, got "
                             f"{type(standing).__name__}")
        flags["standing_f2"] = standing.detected
        ev.update(standing_swap=standing.swap, standing_swap_share=standing.swap_share,
                  standing_significance=standing.significance,
                  standing_p_value=standing.p_value, standing_n_peaks=standing.n_peaks,
                  standing_wavelength=standing.wavelength, standing_amplitude=standing.amplitude,
                  standing_uniform_swap=standing.uniform_swap)
    if surface is not None and not isinstance(surface, SurfaceWaves):
        raise ValueError(f"surface must be a dem.analysis.waves.SurfaceWaves, got {type(surface).__name__}")
    if peaks is not None:
        if not isinstance(peaks, pd.DataFrame) or not {"component", "harmonic", "detected",
                                                       "uniform_fraction"} <= set(peaks):
            raise ValueError("peaks must be the DataFrame of dem.analysis.waves.subharmonic_peaks()")
    for name, harm in (("f2_waves", "f/2"), ("f4_waves", "f/4")):
        votes = []
        if surface is not None:
            votes.append(surface.subharmonic == harm)
            ev[f"surface_{harm}_fraction"] = surface.f2_fraction if harm == "f/2" \
                else surface.f4_fraction
        if peaks is not None:
            comps = ("vx",) if harm == "f/2" else ("vx", "vy")
            for c in comps:
                r = _peak(peaks, c, harm)
                if r is not None:
                    ev[f"{c}_{harm}_significance"] = float(r["significance"])
                    votes.append(bool(r["detected"]) and r["uniform_fraction"] < uniform_level)
        if votes:
            flags[name] = any(votes)
    return Phenomena(flags, ev)


def _flag_value(z) -> float:
    if z is None or (isinstance(z, float) and math.isnan(z)):
        return np.nan
    return float(bool(z))


def phase_map(runs: pd.DataFrame) -> pd.DataFrame:
    """Fraction of runs (seeds) showing each phenomenon, per Gamma.

    ``runs`` has a ``gamma`` column and one boolean (or None/NaN: not
    measured) column per name of :data:`PHENOMENA` it covers, e.g. rows of
    ``{"gamma": g, "seed": s, **classify_phenomena(...).flags}``.

    Returns
    -------
    pandas.DataFrame indexed by Gamma: the share of runs flagged per
    phenomenon (NaN-free: unmeasured runs are left out of the share; a
    phenomenon no run at a Gamma measured is absent from that row's mean
    and reported as -1) and ``n_runs``.
    """
    if not isinstance(runs, pd.DataFrame) or "gamma" not in runs or runs.empty:
        raise ValueError("runs must be a non-empty DataFrame with a gamma column")
    cols = [c for c in PHENOMENA if c in runs]
    if not cols:
        raise ValueError(f"runs must have at least one column of {list(PHENOMENA)}")
    g = runs["gamma"].to_numpy(dtype=float)
    if not np.all(np.isfinite(g)):
        raise ValueError("runs.gamma must be finite")
    out = {}
    for c in cols:
        v = runs[c].map(_flag_value)
        share = v.groupby(g).mean()
        out[c] = share.fillna(-1.0)
    res = pd.DataFrame(out)
    res["n_runs"] = runs.groupby(g).size()
    res.index.name = "gamma"
    return res.sort_index()


def phenomenon_ranges(pmap: pd.DataFrame, *, level: float = 0.5) -> pd.DataFrame:
    """Each phenomenon's Gamma range from :func:`phase_map`: the lowest and the
    highest Gamma where at least ``level`` of the runs show it (``onset``,
    ``end``; None when never), beside :data:`THESIS_RANGES`."""
    if not isinstance(pmap, pd.DataFrame) or pmap.empty:
        raise ValueError("pmap must be the non-empty DataFrame of phase_map()")
    level = check_real("level", level, low=0.0, high=1.0, low_open=True)
    rows = []
    for c in PHENOMENA:
        if c not in pmap:
            continue
        on = pmap.index[pmap[c] >= level].to_numpy(dtype=float)
        th = thesis_range(c)
        rows.append({"phenomenon": c, "onset": float(on.min()) if on.size else None,
                     "end": float(on.max()) if on.size else None,
                     "gammas_seen": int(on.size), "thesis_onset": th[0], "thesis_end": th[1]})
    df = pd.DataFrame(rows).set_index("phenomenon")
    for c in ("onset", "end", "thesis_end"):
        col = df[c].astype(object)
        df[c] = col.where(col.notna(), None)
    return df


# --------------------------------------------------------------------------- wavelength against f
def _positive_1d(name: str, value) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a 1-D numeric array") from None
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D array, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr <= 0):
        raise ValueError(f"{name} must be finite and > 0")
    return arr


#: Fig 6.15's fit in the thesis: lambda0/d and g_eff [m/s^2].
THESIS_DISPERSION = {"lambda0_over_d": 19.3, "g_eff_m_s2": 4.7}
#: Fig 6.12's fit (ch. 6.1, the experiments' f/4 waves at Gamma = 6.8, 1.3 mm
#: glass spheres, h0/d = 18, f = 15-40 Hz): lambda/d = lambda0/d + (g_eff/d)/f**2.
#: The figure's axis is (1/omega)^2 while its caption and the text write the
#: fit with f; with d = 1.3 mm and f in Hz the law gives lambda/d = 45 at 25 Hz.
THESIS_F4_DISPERSION = {"lambda0_over_d": 20.56, "g_eff_m_s2": 19.85}
#: The particle diameter of the experiments behind fig 6.12 [m].
THESIS_F4_DIAMETER = 1.3e-3


def _dispersion_data(frequency, wavelength, diameter) -> tuple[np.ndarray, np.ndarray, float]:
    """Checked (f [Hz], lambda [m], d [m]) for :func:`fit_dispersion` and
    :func:`plot_dispersion`."""
    f, lam = (_positive_1d(n, v) for n, v in (("frequency", frequency),
                                              ("wavelength", wavelength)))
    if lam.shape != f.shape:
        raise ValueError(f"wavelength must have one value per frequency ({f.size}), "
                         f"got {lam.size}")
    return f, lam, check_real("diameter", diameter, low=0.0, low_open=True)


def dispersion_law(frequency, lambda0_over_d: float, g_eff_m_s2: float, diameter: float):
    """Fig 6.15's law, lambda/d = lambda0/d + (g_eff/d) / f**2, at the drive
    frequencies ``frequency`` [Hz] (g_eff [m/s^2], d [m]); e.g.
    ``dispersion_law(f, **THESIS_DISPERSION, diameter=d)``."""
    f = _positive_1d("frequency", np.atleast_1d(frequency))
    lambda0_over_d = check_real("lambda0_over_d", lambda0_over_d)
    g_eff_m_s2 = check_real("g_eff_m_s2", g_eff_m_s2)
    diameter = check_real("diameter", diameter, low=0.0, low_open=True)
    out = lambda0_over_d + g_eff_m_s2 / diameter / f ** 2
    return out if np.ndim(frequency) else float(out[0])


def fit_dispersion(frequency, wavelength, *, diameter: float) -> dict:
    """Least-squares fit of the f/2 wavelength against the drive frequency,
    ``lambda/d = lambda0/d + (g_eff/d) / f**2`` (thesis fig 6.15: lambda0/d =
    19.3, g_eff = 4.7 m/s^2), with standard errors from the residuals.

    Parameters
    ----------
    frequency : array of drive frequencies f [Hz], one per run with waves
        (at least two different ones)
    wavelength : array of the runs' wavelengths lambda [m]
    diameter : particle diameter d [m]

    Returns
    -------
    dict
        ``lambda0_over_d``, ``g_eff_m_s2`` and their standard errors
        ``*_error`` (None with only two runs: no residual is left), ``runs``,
        ``frequencies`` (distinct), ``rms_residual_over_d``.
    """
    f, lam, d = _dispersion_data(frequency, wavelength, diameter)
    if np.unique(f).size < 2:
        raise ValueError(f"frequency must hold at least 2 different values, got {np.unique(f)}")
    A = np.column_stack([np.ones_like(f), 1.0 / f ** 2])
    y = lam / d
    coef, *_ = np.linalg.lstsq(A, y, rcond=None)
    resid = y - A @ coef
    dof = f.size - 2
    err: list[float | None] = [None, None]
    if dof > 0:
        cov = float(resid @ resid) / dof * np.linalg.inv(A.T @ A)
        err = [float(math.sqrt(cov[0, 0])), float(math.sqrt(cov[1, 1]) * d)]
    return {"lambda0_over_d": float(coef[0]), "lambda0_over_d_error": err[0],
            "g_eff_m_s2": float(coef[1] * d), "g_eff_m_s2_error": err[1], "runs": int(f.size),
            "frequencies": int(np.unique(f).size),
            "rms_residual_over_d": float(math.sqrt(np.mean(resid ** 2)))}


def predicted_modes(frequency, *, width: float, diameter: float,
                    lambda0_over_d: float = THESIS_DISPERSION["lambda0_over_d"],
                    g_eff_m_s2: float = THESIS_DISPERSION["g_eff_m_s2"],
                    step: float = 1.0) -> np.ndarray:
    """The number of wave peaks a bed of width W allows nearest the law of fig
    6.15 (ch. 6.2: "the wavelengths will be equal to W/n where n is a positive
    integer"): the multiple of ``step`` nearest ``W / lambda_law(f)``, at least
    ``step``.

    Parameters
    ----------
    frequency : array of drive frequencies [Hz]
    width, diameter : W and d [m]
    lambda0_over_d, g_eff_m_s2 : the law (default the thesis's, fig 6.15)
    step : 1 (periodic bed, W = n lambda) or 0.5 (side walls with antinodes at
        both: n a multiple of 1/2)

    Returns
    -------
    ndarray of n, one per frequency.
    """
    f = _positive_1d("frequency", np.atleast_1d(frequency))
    width = check_real("width", width, low=0.0, low_open=True)
    diameter = check_real("diameter", diameter, low=0.0, low_open=True)
    step = _check_step(step)
    lam = dispersion_law(f, lambda0_over_d, g_eff_m_s2, diameter) * diameter
    if np.any(lam <= 0):
        raise ValueError("the law must give positive wavelengths at every frequency")
    return np.maximum(step, step * np.round(width / lam / step))


def _check_step(step) -> float:
    step = check_real("step", step, low=0.0, low_open=True)
    if step not in (0.5, 1.0):
        raise ValueError(f"step must be 1 (periodic) or 0.5 (side walls), got {step}")
    return step


def synthetic_dispersion(frequency, *, width: float, diameter: float, lambda0_over_d: float,
                         g_eff_m_s2: float, scatter_over_d: float = 0.0, step: float = 1.0,
                         seed: int = 0) -> np.ndarray:
    """Observed numbers of wave peaks drawn from the law of fig 6.15: each run's
    preferred wavelength ``lambda/d = lambda0/d + (g_eff/d)/f**2`` plus Gaussian
    scatter (``scatter_over_d``, in diameters), quantised to the nearest allowed
    n (a multiple of ``step``, :func:`predicted_modes`); to test
    :func:`fit_dispersion_quantised` against known parameters."""
    f = _positive_1d("frequency", np.atleast_1d(frequency))
    width = check_real("width", width, low=0.0, low_open=True)
    diameter = check_real("diameter", diameter, low=0.0, low_open=True)
    scatter_over_d = check_real("scatter_over_d", scatter_over_d, low=0.0)
    step = _check_step(step)
    seed = check_int("seed", seed, 0)
    lam_d = dispersion_law(f, lambda0_over_d, g_eff_m_s2, diameter)
    lam_d = lam_d + scatter_over_d * np.random.default_rng(seed).standard_normal(f.size)
    if np.any(lam_d <= 0):
        raise ValueError("the law and its scatter must give positive wavelengths")
    return np.maximum(step, step * np.round(width / diameter / lam_d / step))


def fit_dispersion_quantised(frequency, n_peaks, *, width: float, diameter: float,
                             step: float = 1.0, law: dict | None = None) -> dict:
    """Fig 6.15's fit with the wavelengths quantised to W/n (ch. 6.2), beside
    the plain fit.

    Each run's observed number of peaks ``n`` is the allowed mode nearest its
    preferred wavenumber ``q(f) = (W/d) / (lambda0/d + (g_eff/d)/f**2)``, so
    ``n = q + e`` with a rounding error ``e`` uniform over one ``step``
    (variance ``step**2 / 12``) on top of any run-to-run scatter. The plain fit
    (:func:`fit_dispersion` of ``lambda = W/n``) weighs every run alike in
    lambda, although a step in n at low frequency (large lambda, small n) is a
    large step in lambda; here the model is fitted in n (nonlinear least
    squares, ``lambda0/d >= 0``, ``g_eff >= 0``) with the residual variance
    floored at the rounding's, so even runs that all fall on the law's own
    modes get the error that the quantisation alone leaves.

    Parameters
    ----------
    frequency : array of drive frequencies f [Hz] (at least 2 different)
    n_peaks : array of observed peaks across the width (multiples of ``step``)
    width, diameter : W and d [m]
    step : 1 (periodic bed) or 0.5 (side walls)
    law : dict, optional
        ``lambda0_over_d`` and ``g_eff_m_s2`` of the law whose predicted modes
        (:func:`predicted_modes`) each run is compared with (default the
        thesis's, :data:`THESIS_DISPERSION`).

    Returns
    -------
    dict
        ``plain`` (:func:`fit_dispersion`); ``quantised``: ``lambda0_over_d``,
        ``g_eff_m_s2``, their standard errors, ``rms_residual_n`` (in peaks),
        ``variance_floor_n`` (``step**2 / 12``), ``floored`` (the residual
        variance was below the floor), ``at_bound``; ``consistent``: the range
        of each parameter over every law that rounds to all the observed n
        (a linear programme; None when no law does: the runs scatter by more
        than the quantisation); ``runs``: per run ``frequency``,
        ``n_observed``, ``n_predicted``, ``lambda_law_over_d``,
        ``q_law`` (W / lambda_law) and ``agrees``; ``agree_share``.
    """
    from scipy.optimize import least_squares, linprog
    f = _positive_1d("frequency", np.atleast_1d(frequency))
    n = _positive_1d("n_peaks", np.atleast_1d(n_peaks))
    if n.shape != f.shape:
        raise ValueError(f"n_peaks must have one value per frequency ({f.size}), got {n.size}")
    width = check_real("width", width, low=0.0, low_open=True)
    d = check_real("diameter", diameter, low=0.0, low_open=True)
    step = _check_step(step)
    if np.any(np.abs(n / step - np.round(n / step)) > 1e-9):
        raise ValueError(f"n_peaks must be multiples of step = {step}, got {n.tolist()}")
    if np.unique(f).size < 2:
        raise ValueError(f"frequency must hold at least 2 different values, got {np.unique(f)}")
    law = dict(THESIS_DISPERSION if law is None else law)
    if set(law) != {"lambda0_over_d", "g_eff_m_s2"}:
        raise ValueError(f"law must have lambda0_over_d and g_eff_m_s2, got {sorted(law)}")
    Wd = width / d
    u = 1.0 / (d * f ** 2)                                    # (g_eff/d)/f^2 = g_eff * u
    plain = fit_dispersion(f, width / n, diameter=d)

    def resid(p):
        return n - Wd / (p[0] + p[1] * u)

    start = np.array([plain["lambda0_over_d"], plain["g_eff_m_s2"]])
    if np.any(start < 0) or np.any(start[0] + start[1] * u <= 0):
        start = np.array([law["lambda0_over_d"], law["g_eff_m_s2"]])
    start = np.maximum(start, 1e-6)
    sol = least_squares(resid, start, bounds=([0.0, 0.0], [np.inf, np.inf]), method="trf")
    r = sol.fun
    dof = f.size - 2
    floor = step ** 2 / 12.0
    rv = float(r @ r) / dof if dof > 0 else 0.0
    s2 = max(rv, floor)
    J = sol.jac
    err: list[float | None] = [None, None]
    try:
        cov = s2 * np.linalg.inv(J.T @ J)
        err = [float(math.sqrt(cov[0, 0])), float(math.sqrt(cov[1, 1]))]
    except np.linalg.LinAlgError:
        pass
    quant = {"lambda0_over_d": float(sol.x[0]), "lambda0_over_d_error": err[0],
             "g_eff_m_s2": float(sol.x[1]), "g_eff_m_s2_error": err[1],
             "rms_residual_n": float(math.sqrt(np.mean(r ** 2))), "variance_floor_n": floor,
             "residual_variance_n": rv if dof > 0 else None, "floored": bool(rv < floor),
             "at_bound": bool(np.any(sol.active_mask != 0)), "runs": int(f.size)}
    # every (lambda0/d, g_eff) whose rounded modes are all the observed ones
    lo = Wd / (n + step / 2) * (1 + 1e-6)          # half-open: a tie rounds one way only
    hi = np.where(n - step / 2 > 0, Wd / np.maximum(n - step / 2, 1e-300) * (1 - 1e-6), np.inf)
    A = np.vstack([-np.column_stack([np.ones_like(u), u]),
                   np.column_stack([np.ones_like(u), u])[np.isfinite(hi)]])
    bvec = np.concatenate([-lo, hi[np.isfinite(hi)]])
    consistent: dict | None = {}
    for i, key in enumerate(("lambda0_over_d", "g_eff_m_s2")):
        ends = []
        for sign in (1.0, -1.0):
            c = np.zeros(2)
            c[i] = sign
            lp = linprog(c, A_ub=A, b_ub=bvec, bounds=[(0, None), (0, None)], method="highs")
            if lp.status == 2:                                  # infeasible
                consistent = None
                break
            ends.append(None if lp.status == 3 else float(lp.x[i]))   # 3: unbounded
        if consistent is None:
            break
        consistent[key] = ends
    pred = predicted_modes(f, width=width, diameter=d, step=step, **law)
    lam_law = dispersion_law(f, law["lambda0_over_d"], law["g_eff_m_s2"], d)
    runs = [{"frequency": float(fk), "n_observed": float(nk), "n_predicted": float(pk),
             "lambda_law_over_d": float(lk), "q_law": float(Wd / lk), "agrees": bool(nk == pk)}
            for fk, nk, pk, lk in zip(f, n, pred, lam_law, strict=True)]
    return {"plain": plain, "quantised": quant, "consistent": consistent, "law": law,
            "runs": runs, "agree_share": float(np.mean(n == pred)), "step": step,
            "width_over_d": float(Wd)}

# --------------------------------------------------------------------------- over runs and seeds
#: The Gamma range of f/2 waves in the thesis's Table 6.1 bed (ch. 6): with
#: particle friction mu_pp = 1 and without.
THESIS_F2_RANGE = {"mu_pp_1": (1.8, 3.6), "mu_pp_0": (1.4, 3.6)}


def _runs_frame(runs) -> pd.DataFrame:
    df = runs if isinstance(runs, pd.DataFrame) else pd.DataFrame(list(runs))
    if "gamma" not in df:
        raise ValueError("runs must have a gamma column")
    return df


def onsets_per_seed(runs, *, level: float = 0.5) -> dict:
    """Each phenomenon's Gamma range seed by seed, and its spread over the seeds:
    the seed-to-seed uncertainty of fig 3.8.

    Parameters
    ----------
    runs : DataFrame or records
        One row per run with ``gamma``, ``seed`` and the flags of :data:`PHENOMENA`.

    Returns
    -------
    dict
        ``per_seed``: {seed: {phenomenon: {onset, end}}} (:func:`phenomenon_ranges`
        of that seed's runs alone); ``spread``: {phenomenon: {onset, end}}, each
        None when no seed shows it, else the ``mean``, the standard deviation
        ``std`` (None for one seed) and the number of ``seeds`` that show it.
    """
    df = _runs_frame(runs)
    if "seed" not in df or df.empty:
        raise ValueError("runs must be a non-empty table with a seed column")
    per_seed = {}
    for seed, grp in df.groupby("seed"):
        rng = phenomenon_ranges(phase_map(grp), level=level)
        per_seed[int(seed)] = {k: {"onset": v["onset"], "end": v["end"]}
                               for k, v in rng.to_dict("index").items()}
    out: dict = {"per_seed": per_seed, "spread": {}}
    for name in PHENOMENA:
        if name not in df:           # a store from before this flag: not reported
            continue
        for edge in ("onset", "end"):
            vals = [r[name][edge] for r in per_seed.values()
                    if name in r and r[name][edge] is not None]
            out["spread"].setdefault(name, {})[edge] = (
                None if not vals else {"mean": float(np.mean(vals)),
                                       "std": float(np.std(vals, ddof=1)) if len(vals) > 1
                                       else None, "seeds": len(vals)})
    return out


def f2_range(runs, *, level: float = 0.5, flag: str = "f2_waves") -> dict | None:
    """The Gamma range of f/2 waves of one bed's runs (ch. 6: the share of seeds
    flagging ``flag`` at least ``level``): ``onset``, ``end``, the ``gammas``
    run, the ``share`` at each and the number of ``runs``; None without runs.
    ``flag``: ``"f2_waves"`` (the spectral f/2 flag) or ``"standing_f2"`` (the
    standing wave itself, :func:`standing_wave`)."""
    if flag not in ("f2_waves", "standing_f2"):
        raise ValueError(f"flag must be 'f2_waves' or 'standing_f2', got {flag!r}")
    df = runs if isinstance(runs, pd.DataFrame) else pd.DataFrame(list(runs))
    if df.empty:
        return None
    df = _runs_frame(df)
    if flag not in df:
        raise ValueError(f"runs must have an {flag} column")
    pm = phase_map(df)
    rng = phenomenon_ranges(pm, level=level).loc[flag]
    return {"onset": rng["onset"], "end": rng["end"],
            "gammas": [float(g) for g in pm.index],
            "share": [float(v) for v in pm[flag]], "runs": int(len(df))}


def f2_signals(runs, *, level: float = 0.5) -> dict | None:
    """Both f/2 signals of one bed's runs side by side (ch. 3.2, ch. 6): the
    ``spectral`` range (``f2_waves``: bin-spectrum line or surface alternation,
    which also carries the bed's own period-2 flight) and the ``standing``
    range (``standing_f2``: the standing wave, centre-of-mass motion removed),
    with the onset of ``period_doubling`` (Gamma'_1 from the flights) and
    ``standing_end_minus_gamma1_prime``; the thesis's f/2 waves end at Gamma'_1.
    None when the runs have no ``standing_f2`` column (a store from before the
    standing-wave detector)."""
    df = _runs_frame(runs)
    if "standing_f2" not in df or df.empty:
        return None
    pm = phase_map(df)
    rng = phenomenon_ranges(pm, level=level)
    g1 = rng.loc["period_doubling", "onset"] if "period_doubling" in rng.index else None
    st = f2_range(df, level=level, flag="standing_f2")
    sp = f2_range(df, level=level) if "f2_waves" in df else None
    end = None if st is None else st["end"]
    out = {"spectral": sp, "standing": st, "gamma1_prime": g1,
           "standing_end_minus_gamma1_prime": (None if end is None or g1 is None
                                               else float(end - g1)),
           "thesis": {"f2_waves": list(THESIS_RANGES["f2_waves"]),
                      "gamma1_prime": THESIS_RANGES["period_doubling"][0]}}
    if "seed" in df and df["seed"].nunique() > 1:
        out["per_seed"] = _f2_signals_per_seed(df, level)
    return out


def _f2_signals_per_seed(df: pd.DataFrame, level: float) -> dict:
    """Each seed's spectral and standing f/2 ranges and Gamma'_1 (the ranges of
    :func:`f2_signals` on that seed's runs alone), with the mean and the sample
    standard deviation over the seeds where a value exists."""
    rows = []
    for seed, runs in df.groupby("seed"):
        one = f2_signals(runs.drop(columns="seed"), level=level) or {}
        sp, st = one.get("spectral") or {}, one.get("standing") or {}
        rows.append({"seed": int(seed), "spectral_onset": sp.get("onset"),
                     "spectral_end": sp.get("end"), "standing_onset": st.get("onset"),
                     "standing_end": st.get("end"), "gamma1_prime": one.get("gamma1_prime"),
                     "standing_end_minus_gamma1_prime":
                         one.get("standing_end_minus_gamma1_prime")})
    return {"seeds": rows, "stats": _seed_stats(rows)}


def _seed_stats(rows: list) -> dict:
    """Mean and sample standard deviation over the seeds of every key of the
    per-seed ``rows`` but ``seed`` (the seeds where it has a value)."""
    stats = {}
    for key in rows[0]:
        if key == "seed":
            continue
        v = np.array([r[key] for r in rows if r[key] is not None], dtype=float)
        stats[key] = {"mean": float(v.mean()) if v.size else None,
                      "sd": float(v.std(ddof=1)) if v.size > 1 else None,
                      "seeds_with_value": int(v.size)}
    return stats


def _flag_range(df: pd.DataFrame, flag: str, level: float) -> dict:
    """The Gamma range where at least ``level`` of the runs measuring ``flag``
    show it (as :func:`phenomenon_ranges`, for a column outside
    :data:`PHENOMENA`): ``onset``, ``end`` (None when never), ``gammas`` and
    ``share`` (-1 where no run measured it)."""
    g = df["gamma"].to_numpy(dtype=float)
    share = df[flag].map(_flag_value).groupby(g).mean().sort_index()
    on = share.index[share.fillna(-1.0) >= level].to_numpy(dtype=float)
    return {"onset": float(on.min()) if on.size else None,
            "end": float(on.max()) if on.size else None,
            "gammas": [float(x) for x in share.index],
            "share": [float(v) for v in share.fillna(-1.0)]}


def f4_signals(runs, *, level: float = 0.5) -> dict | None:
    """The f/4 waves of one bed's runs against its flight (ch. 3.2, §3.3, ch. 6):
    the ``spectral`` range (``f4_waves``: a bin-spectrum line at f/4 whose bins
    do not move together, or the surface's f/4 alternation) and the
    ``standing`` range (``harmonic_f4``: :func:`harmonic_wave` at f/4, the
    surface's odd spatial harmonics changing sign every second cycle,
    centre-of-mass motion removed), beside the flight's bifurcations from the
    flights: ``period_doubling`` (onset Gamma'_1, ``end``) and ``long_flight``
    (onset Gamma*_1, the single flight again; None when never reached).

    The thesis: the f/4 waves "appear for Gamma greater than approximately
    Gamma*_1" (§3.3) with a flight longer than the period (ch. 6), while
    between Gamma'_1 and Gamma*_1 only poorly formed f/2 and f/4 waves appear
    intermittently. ``at_standing_onset`` says how the bed flies where the
    standing f/4 wave first reaches ``level``: the share of those runs
    period-doubled and with the long flight, and their mean flight time
    [periods]; ``standing_onset_minus_gamma1_prime`` and
    ``standing_onset_minus_period_doubling_end`` place the onset against the
    bifurcations. ``n_peaks`` (median W/lambda of the runs with a standing
    f/4 wave, per Gamma) and, with two or more seeds, ``per_seed`` (each
    seed's standing onset, Gamma'_1 and end of period doubling; mean and sd).

    Returns None when the runs have no ``harmonic_f4`` column
    (:meth:`dem.studies.PhaseMapResult.with_harmonic_waves` adds it).
    """
    level = check_real("level", level, low=0.0, high=1.0, low_open=True)
    df = _runs_frame(runs)
    if "harmonic_f4" not in df or df.empty:
        return None
    st = _flag_range(df, "harmonic_f4", level)
    sp = _flag_range(df, "f4_waves", level) if "f4_waves" in df else None
    pdbl = _flag_range(df, "period_doubling", level) if "period_doubling" in df else None
    longf = _flag_range(df, "long_flight", level) if "long_flight" in df else None
    g1 = None if pdbl is None else pdbl["onset"]
    g1_end = None if pdbl is None else pdbl["end"]
    on = st["onset"]
    at = None
    if on is not None:
        r = df[np.isclose(df["gamma"].to_numpy(dtype=float), on)]
        at = {"gamma": on, "runs": int(len(r))}
        for c in ("period_doubling", "long_flight"):
            if c in r:
                at[f"{c}_share"] = float(r[c].map(_flag_value).mean())
        if "mean_flight" in r:
            at["mean_flight"] = float(np.nanmean(r["mean_flight"].to_numpy(dtype=float)))
    npk = {}
    if "harmonic_f4_n_peaks" in df:
        hit = df[df["harmonic_f4"].map(_flag_value) == 1.0]
        for g, grp in hit.groupby("gamma"):
            npk[f"{float(g):g}"] = float(np.median(grp["harmonic_f4_n_peaks"].to_numpy(float)))
    out = {"spectral": sp, "standing": st, "period_doubling": pdbl, "long_flight": longf,
           "gamma1_prime": g1, "gamma1_star": None if longf is None else longf["onset"],
           "at_standing_onset": at, "n_peaks": npk,
           "standing_onset_minus_gamma1_prime": (None if on is None or g1 is None
                                                 else float(on - g1)),
           "standing_onset_minus_period_doubling_end": (None if on is None or g1_end is None
                                                        else float(on - g1_end)),
           "thesis": {"f4_waves_from": THESIS_RANGES["f4_waves"][0],
                      "gamma1_star": THESIS_RANGES["long_flight"][0]}}
    if "seed" in df and df["seed"].nunique() > 1:
        rows = []
        for seed, one in df.groupby("seed"):
            o = f4_signals(one.drop(columns="seed"), level=level) or {}
            rows.append({"seed": int(seed), "standing_onset": (o.get("standing") or {}).get("onset"),
                         "spectral_onset": (o.get("spectral") or {}).get("onset"),
                         "gamma1_prime": o.get("gamma1_prime"),
                         "period_doubling_end": (o.get("period_doubling") or {}).get("end"),
                         "gamma1_star": o.get("gamma1_star")})
        out["per_seed"] = {"seeds": rows, "stats": _seed_stats(rows)}
    return out


def dispersion_quantised_of_runs(runs, *, diameter: float, source: str = "surface",
                                 law: dict | None = None) -> dict | None:
    """:func:`fit_dispersion_quantised` over a set of runs with f/2 (or f/4) waves.

    Parameters
    ----------
    runs : DataFrame or records
        ``frequency`` [Hz], ``width_d`` (W/d), ``periodic`` (bool; default True
        when absent) and, for ``source="surface"``, ``surface_subharmonic`` and
        ``surface_n_peaks`` (:func:`surface_waves`), for ``source="harmonic"``,
        ``harmonic_f2`` and ``harmonic_f2_n_peaks`` (:func:`harmonic_wave`),
        for ``source="harmonic_f4"``, ``harmonic_f4`` and ``harmonic_f4_n_peaks``
        (the f/4 waves of figs 6.8-6.12; pass ``law=THESIS_F4_DISPERSION``).
    diameter : float
        The mean diameter d [m].
    source : ``"surface"``, ``"harmonic"`` or ``"harmonic_f4"``
        Which detector's runs and n (f/2 waves, or the f/4 ones).
    law : dict, optional
        As :func:`fit_dispersion_quantised`.

    Returns
    -------
    dict or None
        The fit's dict with ``source`` and ``runs_used``; None when the runs
        with waves span fewer than two frequencies.
    """
    df = runs if isinstance(runs, pd.DataFrame) else pd.DataFrame(list(runs))
    d = check_real("diameter", diameter, low=0.0, low_open=True)
    columns = {"surface": ("surface_subharmonic", "surface_n_peaks"),
               "harmonic": ("harmonic_f2", "harmonic_f2_n_peaks"),
               "harmonic_f4": ("harmonic_f4", "harmonic_f4_n_peaks")}
    if source not in columns:
        raise ValueError(f"source must be 'surface', 'harmonic' or 'harmonic_f4', got "
                         f"{source!r}")
    det, ncol = columns[source]
    for c in ("frequency", "width_d", det, ncol):
        if c not in df:
            raise ValueError(f"runs must have a {c} column")
    if df.empty:
        return None
    mask = (df[det] == "f/2") if source == "surface" else df[det].fillna(False).astype(bool)
    r = df[mask]
    if r["frequency"].nunique() < 2:
        return None
    widths = r["width_d"].unique()
    if widths.size != 1:
        raise ValueError(f"runs must share one width_d, got {sorted(widths)}")
    periodic = bool(r["periodic"].all()) if "periodic" in r else True
    out = fit_dispersion_quantised(r["frequency"].to_numpy(dtype=float),
                                   r[ncol].to_numpy(dtype=float),
                                   width=float(widths[0]) * d, diameter=d,
                                   step=1.0 if periodic else 0.5, law=law)
    out["source"] = source
    out["runs_used"] = int(len(r))
    return out


def dispersion_of_runs(runs, *, diameter: float) -> dict | None:
    """Fig 6.15 from a set of runs: :func:`fit_dispersion` over the runs whose
    surface alternates (``surface_subharmonic == "f/2"``), with the mean and
    spread of lambda/d at each frequency beside the thesis's fit.

    Parameters
    ----------
    runs : DataFrame or records
        ``frequency`` [Hz], ``surface_subharmonic`` and ``surface_wavelength_d``
        (lambda/d) per run.
    diameter : float
        The mean diameter d [m].

    Returns
    -------
    dict or None
        The fit's entries and ``per_frequency`` (``frequency``,
        ``runs_with_waves``, ``runs``, ``wavelength_over_d_mean`` and ``_sd``
        (None for one run), ``thesis_fit_over_d``); None when fewer than two
        frequencies have runs with f/2 waves.
    """
    df = runs if isinstance(runs, pd.DataFrame) else pd.DataFrame(list(runs))
    d = check_real("diameter", diameter, low=0.0, low_open=True)
    if df.empty:
        return None
    for c in ("frequency", "surface_subharmonic", "surface_wavelength_d"):
        if c not in df:
            raise ValueError(f"runs must have a {c} column")
    r = df[df["surface_subharmonic"] == "f/2"]
    if r["frequency"].nunique() < 2:
        return None
    f = r["frequency"].to_numpy(dtype=float)
    lam = r["surface_wavelength_d"].to_numpy(dtype=float) * d
    fit = fit_dispersion(f, lam, diameter=d)
    all_f = df["frequency"].to_numpy(dtype=float)
    fit["per_frequency"] = [
        {"frequency": float(fk), "runs_with_waves": int((f == fk).sum()),
         "runs": int((all_f == fk).sum()),
         "wavelength_over_d_mean": float(np.mean(lam[f == fk]) / d),
         "wavelength_over_d_sd": float(np.std(lam[f == fk], ddof=1) / d) if (f == fk).sum() > 1
         else None,
         "thesis_fit_over_d": float(dispersion_law(fk, **THESIS_DISPERSION, diameter=d))}
        for fk in sorted(set(f))]
    return fit
