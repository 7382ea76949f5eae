"""Issue 29.5: the calibrated surface-wave detector (dem.waves.harmonic_wave) on
synthetic surfaces with known n (round, cusped and trochoid waves, f/2 and f/4,
with noise, centre-of-mass motion, a mound, particles in flight, drift and phase
slips), flat beds that give none, and the dispersion fit with the wavelengths
quantised to W/n (fit_dispersion_quantised) on data drawn from the law with
known lambda0/d and g_eff."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from dem import waves

W = 0.2             # a Table 6.1 bed: W/d = 200 for d = 1 mm
D = 1e-3
NX = 180            # columns of about d_max = 1.1 mm
#: the messy surface of a slow deep bed: noise half the wave's height, the
#: centre of mass wandering and flying with period 2, a mound, 2 % of the
#: columns topped by a particle in flight
MESS = dict(noise=1.5e-3, com_amplitude=2e-3, com_period_two=3e-3, mound=3e-3, spikes=0.02,
            columns=NX, width=W)


def detect(H, periodic=True, **kw):
    return waves.harmonic_wave(H, width=W, periodic=periodic, shuffles=99, **kw)


@pytest.mark.parametrize("shape", waves.SYNTHETIC_SHAPES)
@pytest.mark.parametrize("n", [2, 3, 5, 8])
def test_round_and_cusped_f2_waves_give_their_n(shape, n):
    H = waves.synthetic_surface(n, shape=shape, amplitude=3e-3, drift=0.02, seed=n, **MESS)
    r = detect(H)
    assert r.detected and r.harmonic == "f/2" and r.lag == 1
    assert r.n_peaks == n and r.wavelength == pytest.approx(W / n)
    assert r.swap > 0.8 and r.p_value <= 0.01 and r.significance > 10
    assert r.spikes > 0.01 * H.size                       # the particles in flight taken out
    assert r.shape == ("round" if shape == "round" else "cusp")


@pytest.mark.parametrize("n", [1.5, 2.5, 4.0])
def test_waves_between_side_walls_give_half_integer_n(n):
    H = waves.synthetic_surface(n, shape="cusp", amplitude=3e-3, periodic=False, seed=3, **MESS)
    r = detect(H, periodic=False)
    assert r.detected and r.n_peaks == n


@pytest.mark.parametrize("n", [2, 3, 4])
def test_slow_waves_with_phase_slips_that_the_spectral_score_misses(n):
    """The failure of issue 29.5: a wave that drifts and skips a change of sign
    in 15 % of the cycles scores below 10 on surface_waves's single Fourier line
    (and is thrown out), while the cycle-to-cycle swap still gives its n."""
    H = waves.synthetic_surface(n, shape="cusp", amplitude=2e-3, drift=0.05, slips=0.15,
                                seed=10 + n, cycles=80, **{**MESS, "com_period_two": 0.0})
    old = waves.surface_waves(H, width=W, periodic=True)
    assert old.f2_significance < waves.SIGNIFICANCE_LEVEL and old.subharmonic is None
    r = detect(H)
    assert r.detected and r.n_peaks == n
    assert 0.4 < r.swap < 0.85                             # 1 - 2 x 0.15, less the drift


@pytest.mark.parametrize("seed", range(12))
def test_flat_noisy_beds_give_no_wave(seed):
    H = waves.synthetic_surface(3, amplitude=0.0, seed=100 + seed, **MESS)
    r = detect(H)
    assert not r.detected
    assert r.swap < waves.HARMONIC_SWAP


def test_a_sub_multiple_cannot_win_on_the_harmonics_of_a_sharp_cusp():
    """For sharp cusps the harmonics 3n, 5n carry a large share; the
    sub-multiple n/3, whose own mode does not swap, is no candidate."""
    H = waves.synthetic_surface(6, shape="trochoid", sharpness=0.99, amplitude=4e-3, seed=5,
                                noise=5e-4, columns=360, width=W)
    r = detect(H)
    assert r.detected and r.n_peaks == 6 and r.harmonic_share > 0.02
    assert r.scores.loc[2.0] == 0.0                        # n / 3 scored nothing
    assert r.score >= r.fundamental_power > 0


def test_f4_waves_are_found_at_lag_two_and_not_at_lag_one():
    H = waves.synthetic_surface(4, shape="cusp", harmonic="f/4", amplitude=3e-3, seed=8, **MESS)
    r4 = detect(H, harmonic="f/4")
    assert r4.detected and r4.n_peaks == 4 and r4.lag == 2
    assert not detect(H, harmonic="f/2").detected
    F2 = waves.synthetic_surface(4, amplitude=3e-3, seed=8, **MESS)
    assert not detect(F2, harmonic="f/4").detected       # an f/2 wave stays after 2 cycles


def test_a_wave_below_the_amplitude_floor_or_too_long_does_not_count():
    H = waves.synthetic_surface(3, amplitude=3e-3, seed=4, **MESS)
    assert not detect(H, min_amplitude=5e-3).detected
    assert not detect(H, max_wavelength=W / 4).detected
    assert detect(H, despike=0.0).n_peaks == 3            # despiking is not what finds it


def test_the_profile_dataset_and_a_gap():
    import xarray as xr
    H = waves.synthetic_surface(4, shape="cusp", amplitude=3e-3, seed=2, **MESS)
    H[7] = np.nan                                           # a cycle with a gap is left out
    ds = xr.Dataset({"profile": (("phase", "cycle", "x"), H[None])},
                    coords={"phase": [0.0], "x": (np.arange(NX) + 0.5) * W / NX},
                    attrs={"kind": "surface_profile", "width": W, "periodic": 1})
    r = waves.harmonic_wave(ds, shuffles=99)
    assert r.detected and r.n_peaks == 4 and r.width == W


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(n=st.integers(2, 9), amplitude=st.floats(1.5e-3, 6e-3),
       shape=st.sampled_from(waves.SYNTHETIC_SHAPES), seed=st.integers(0, 2 ** 16))
def test_property_the_detector_returns_the_synthetic_n(n, amplitude, shape, seed):
    H = waves.synthetic_surface(n, shape=shape, amplitude=amplitude, seed=seed, **MESS)
    r = detect(H)
    assert r.detected and r.n_peaks == n


def test_synthetic_surface_shapes():
    x = (np.arange(NX) + 0.5) * W / NX
    H = waves.synthetic_surface(2, shape="cusp", amplitude=1.0, mean_height=0.0, columns=NX,
                                width=W, cycles=8)
    assert H[0] == pytest.approx(1 - 2 * np.abs(np.sin(np.pi * 2 * x / W)))
    assert H[1] == pytest.approx(1 - 2 * np.abs(np.cos(np.pi * 2 * x / W)))   # peaks where troughs were
    assert H.max() <= 1 + 1e-12 and H.min() >= -1 - 1e-12
    R = waves.synthetic_surface(2, amplitude=1.0, mean_height=0.0, columns=NX, width=W, cycles=8)
    assert R[0] == pytest.approx(np.cos(2 * np.pi * 2 * x / W)) and R[1] == pytest.approx(-R[0])
    T = waves.synthetic_surface(2, shape="trochoid", amplitude=1.0, mean_height=0.0, cycles=8)
    # the sharp crest falls between column centres
    assert T.max() == pytest.approx(1.0, abs=0.06) and T.min() == pytest.approx(-1.0, abs=0.01)


# --------------------------------------------------------------------------- quantised fit
F6 = np.repeat([8.0, 9.0, 10.0, 11.0, 12.0, 15.0], 3)       # the thesis's frequencies, 3 seeds


def test_predicted_modes_of_the_thesis_law():
    n = waves.predicted_modes([8, 9, 10, 11, 12, 15], width=W, diameter=D)
    # lambda/d = 92.7, 77.3, 66.3, 58.1, 51.9, 40.2 -> W/lambda = 2.16, 2.59, 3.02, 3.44, 3.85, 4.98
    assert n.tolist() == [2, 3, 3, 3, 4, 5]
    assert waves.predicted_modes(10.0, width=W, diameter=D, step=0.5).tolist() == [3.0]
    assert waves.predicted_modes(100.0, width=0.01, diameter=D).tolist() == [1.0]   # at least one


@pytest.mark.parametrize("lam0,g", [(19.3, 4.7), (28.0, 2.6), (10.0, 8.0)])
def test_the_quantised_fit_recovers_known_parameters(lam0, g):
    f = np.tile(np.linspace(8.0, 15.0, 8), 4)
    errs = []
    for seed in range(6):
        n = waves.synthetic_dispersion(f, width=W, diameter=D, lambda0_over_d=lam0, g_eff_m_s2=g,
                                       scatter_over_d=2.0, seed=seed)
        q = waves.fit_dispersion_quantised(f, n, width=W, diameter=D)["quantised"]
        errs.append(((q["lambda0_over_d"] - lam0) / q["lambda0_over_d_error"],
                     (q["g_eff_m_s2"] - g) / q["g_eff_m_s2_error"]))
    z = np.array(errs)
    assert np.all(np.abs(z) < 3.5)                           # within their errors
    assert np.sqrt(np.mean(z ** 2)) < 2.0


def test_runs_on_the_law_s_own_modes():
    n = waves.predicted_modes(F6, width=W, diameter=D)
    r = waves.fit_dispersion_quantised(F6, n, width=W, diameter=D)
    assert r["agree_share"] == 1.0 and all(x["agrees"] for x in r["runs"])
    c = r["consistent"]
    assert c["lambda0_over_d"][0] <= 19.3 <= c["lambda0_over_d"][1]
    assert c["g_eff_m_s2"][0] <= 4.7 <= c["g_eff_m_s2"][1]
    q = r["quantised"]
    assert q["floored"] and q["variance_floor_n"] == pytest.approx(1 / 12)
    assert abs(q["lambda0_over_d"] - 19.3) < 2 * q["lambda0_over_d_error"]
    assert abs(q["g_eff_m_s2"] - 4.7) < 2 * q["g_eff_m_s2_error"]
    p = r["plain"]
    assert p["runs"] == 18 and p["lambda0_over_d_error"] > 0


def test_runs_no_single_law_rounds_to_have_no_consistent_range():
    r = waves.fit_dispersion_quantised([10.0, 10.0, 15.0], [2.0, 4.0, 5.0], width=W, diameter=D)
    assert r["consistent"] is None
    assert [x["n_predicted"] for x in r["runs"]] == [3.0, 3.0, 5.0]
    assert r["agree_share"] == pytest.approx(1 / 3)


def test_the_runs_helper_picks_each_detector_s_runs():
    runs = pd.DataFrame({"frequency": [8.0, 10.0, 12.0, 15.0], "width_d": 200.0,
                         "surface_subharmonic": [None, None, "f/2", "f/2"],
                         "surface_n_peaks": [1.0, 3.0, 4.0, 5.0],
                         "harmonic_f2": [True, True, True, False],
                         "harmonic_f2_n_peaks": [2.0, 3.0, 4.0, 5.0]})
    s = waves.dispersion_quantised_of_runs(runs, diameter=D, source="surface")
    h = waves.dispersion_quantised_of_runs(runs, diameter=D, source="harmonic")
    assert s["runs_used"] == 2 and h["runs_used"] == 3 and h["source"] == "harmonic"
    assert [x["n_observed"] for x in h["runs"]] == [2.0, 3.0, 4.0]
    assert waves.dispersion_quantised_of_runs(runs.iloc[3:], diameter=D) is None
    with pytest.raises(ValueError, match="source"):
        waves.dispersion_quantised_of_runs(runs, diameter=D, source="bins")


def test_the_runs_helper_fits_f4_waves_on_the_f4_law():
    # f/4 waves placed on the experiments' f/4 law (fig 6.12) at its own modes: the fit
    # with law=THESIS_F4_DISPERSION finds every run on its predicted n
    law = waves.THESIS_F4_DISPERSION
    f = np.array([15.0, 20.0, 25.0, 30.0, 35.0, 40.0])
    n = np.array([waves.predicted_modes(x, width=200 * D, diameter=D, **law)[0] for x in f])
    runs = pd.DataFrame({"frequency": f, "width_d": 200.0, "harmonic_f4": True,
                         "harmonic_f4_n_peaks": n, "harmonic_f2": False,
                         "harmonic_f2_n_peaks": 1.0})
    r = waves.dispersion_quantised_of_runs(runs, diameter=D, source="harmonic_f4", law=law)
    assert r["source"] == "harmonic_f4" and r["runs_used"] == 6 and r["agree_share"] == 1.0
    q = r["quantised"]
    assert abs(q["g_eff_m_s2"] - law["g_eff_m_s2"]) < 2 * q["g_eff_m_s2_error"]
    # the f/2 columns of the same runs: no f/2 wave, no fit
    assert waves.dispersion_quantised_of_runs(runs, diameter=D, source="harmonic") is None


def test_f4_law_of_the_experiments():
    lam = waves.dispersion_law(25.0, **waves.THESIS_F4_DISPERSION,
                               diameter=waves.THESIS_F4_DIAMETER)
    assert lam == pytest.approx(20.56 + 19.85 / 1.3e-3 / 625)
    assert math.isclose(lam, 45.0, abs_tol=0.1)


def test_windows_follow_a_wave_that_changes_its_number_of_peaks():
    a = waves.synthetic_surface(2, shape="cusp", amplitude=3e-3, seed=1, cycles=40, **MESS)
    b = waves.synthetic_surface(3, shape="cusp", amplitude=3e-3, seed=2, cycles=40, **MESS)
    H = np.vstack([a, b])
    whole = detect(H)
    assert whole.detected and whole.n_peaks in (2.0, 3.0)
    w = waves.harmonic_wave_windows(H, width=W, periodic=True, window_cycles=20,
                                    step_cycles=20, shuffles=99)
    assert w["first_cycle"].tolist() == [0, 20, 40, 60]
    assert w["detected"].all() and w["n_peaks"].tolist() == [2.0, 2.0, 3.0, 3.0]
    with pytest.raises(ValueError, match="window_cycles"):
        waves.harmonic_wave_windows(H, width=W, periodic=True, window_cycles=100)


def test_the_drift_of_a_moving_wave_is_measured_through_its_sign_changes():
    x = (np.arange(NX) + 0.5) * W / NX
    c = np.arange(80)[:, None]
    # n = 4 moving by 1/80 wavelength a cycle: one wavelength over the run (79/80 measured)
    H = 3e-3 * (-1.0) ** c * np.cos(2 * np.pi * 4 * (x[None, :] - c / 80 * W / 4) / W)
    r = detect(H + 1e-4 * np.random.default_rng(0).standard_normal(H.shape))
    assert r.detected and r.n_peaks == 4
    assert r.drift == pytest.approx(79 / 80, abs=0.02)
    still = detect(waves.synthetic_surface(4, amplitude=3e-3, seed=1, noise=1e-4, width=W,
                                           columns=NX))
    assert abs(still.drift) < 0.02
    walls = detect(waves.synthetic_surface(4, amplitude=3e-3, periodic=False, seed=1,
                                           noise=1e-4, width=W, columns=NX), periodic=False)
    assert walls.drift == 0.0


@pytest.mark.slow
def test_false_alarms_on_many_flat_beds():
    """The calibration check of the docs: no wave on 100 white-noise flat beds
    (with the centre of mass, mound and spikes of MESS) nor on 50 temporally
    red ones (each mode an AR(1) process with rho = 0.8, smoothed over 15
    columns); the nominal rate is at most 1 % (p <= 0.01) before the swap and
    amplitude conditions."""
    from scipy.ndimage import uniform_filter1d
    white = sum(waves.harmonic_wave(waves.synthetic_surface(3, amplitude=0.0, seed=1000 + s,
                                                            **MESS),
                                    width=W, periodic=True).detected for s in range(100))
    rng = np.random.default_rng(0)
    red = 0
    for _ in range(50):
        X = np.zeros((80, NX))
        e = 1e-3 * rng.standard_normal((80, NX))
        for c in range(1, 80):
            X[c] = 0.8 * X[c - 1] + e[c]
        X = 4 * uniform_filter1d(X, 15, axis=1, mode="wrap")
        red += waves.harmonic_wave(0.015 + X, width=W, periodic=True).detected
    assert white == 0 and red == 0
