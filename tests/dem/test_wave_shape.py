"""Issue 29.6: the shape of a standing f/2 wave (dem.waves.wave_shape; thesis fig
6.13: round f/2 waves at 25 Hz, cusped ones at 10 Hz) on synthetic surfaces of
known shape (round, 1 - 2|sin| cusps, trochoids) with noise, centre-of-mass
motion, particles in flight, drift and phase slips; no shape where there is no
wave; the threshold's calibration (wave_shape_calibration)."""
from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from dem import waves

W = 0.2             # a W/d = 200 bed for d = 1 mm
NX = 180            # columns of about d_max = 1.1 mm
#: a deep bed's messy surface: noise half the wave's height, the centre of mass
#: wandering and flying with period 2, 1 % of the columns topped by a particle in
#: flight, the wave drifting along x and skipping a change of sign now and then
MESS = dict(noise=1.5e-3, com_amplitude=1e-3, com_period_two=2e-3, spikes=0.01, drift=0.03,
            slips=0.05, columns=NX, width=W)

#: the 1 - 2|sin(theta/2)| cusp: harmonics a_m = 8 / (pi (4 m^2 - 1)), so a_m / a_1 =
#: 3 / (4 m^2 - 1): 1/5 at m = 2, 3/35 at 3, 3/99 at 5
CUSP_RATIO = {2: 3 / 15, 3: 3 / 35, 5: 3 / 99}


def shape_of(H, periodic=True, **kw):
    return waves.wave_shape(H, width=W, periodic=periodic, **kw)


@pytest.mark.parametrize("n", [3, 6])
def test_noise_free_cusp_has_the_analytic_harmonics(n):
    H = waves.synthetic_surface(n, shape="cusp", amplitude=3e-3, columns=600, width=W)
    r = shape_of(H, despike=0.0)
    assert r.detected and r.n_peaks == n and r.reason == ""
    for m, v in CUSP_RATIO.items():
        assert r.harmonics[m] == pytest.approx(v, abs=2e-3)
    assert r.cusp_index == pytest.approx(3 / 35 + 3 / 99, abs=3e-3)
    assert r.asymmetry == pytest.approx(0.2, abs=3e-3)
    assert r.shape == "cusped" and r.cusp_index_error == pytest.approx(0.0, abs=1e-9)
    # the fundamental's half peak-to-trough height: a_1 = 8 A / (3 pi)
    assert r.amplitude == pytest.approx(8 * 3e-3 / (3 * math.pi), rel=1e-2)
    # one wavelength, crest at lambda / 2: the crest is the sharp end
    assert r.x.size == r.profile.size and np.argmax(r.profile) in (31, 32)
    assert r.profile.max() - np.median(r.profile) > np.median(r.profile) - r.profile.min()


def test_noise_free_sine_has_none():
    H = waves.synthetic_surface(4, shape="round", amplitude=3e-3, columns=NX, width=W)
    r = shape_of(H, despike=0.0)
    assert r.shape == "round" and abs(r.cusp_index) < 1e-9 and abs(r.asymmetry) < 1e-9
    assert r.profile.max() == pytest.approx(-r.profile.min(), rel=1e-6)


@pytest.mark.parametrize("shape,sharpness,want,low,high", [
    ("round", 0.9, "round", -0.03, 0.03),
    ("cusp", 0.9, "cusped", 0.08, 0.14),
    ("trochoid", 0.5, "cusped", 0.07, 0.12),
    ("trochoid", 0.9, "cusped", 0.18, 0.27),
])
@pytest.mark.parametrize("n", [2, 5, 8])
def test_messy_waves_are_classified(shape, sharpness, want, low, high, n):
    H = waves.synthetic_surface(n, shape=shape, sharpness=sharpness, amplitude=3e-3, seed=n,
                                **MESS)
    r = shape_of(H)
    assert r.n_peaks == n and r.detected
    assert r.shape == want, r
    assert low < r.cusp_index < high
    assert 0 < r.cusp_index_error < 0.03 and abs(r.margin) >= waves.SHAPE_MARGIN
    if shape != "round":                               # sharper crests than troughs
        assert r.asymmetry > 0.15
    else:
        assert abs(r.asymmetry) < 0.03


def test_waves_between_side_walls():
    for shape, want in (("round", "round"), ("cusp", "cusped")):
        H = waves.synthetic_surface(2.5, shape=shape, amplitude=3e-3, periodic=False, seed=4,
                                    **{**MESS, "drift": 0.0})
        r = shape_of(H, periodic=False)
        assert r.n_peaks == 2.5 and r.shape == want


def test_no_wave_gives_none():
    """A flat bed with noise, and a bed whose whole surface flies with period 2
    (period doubling, no wave): no shape."""
    flat = waves.synthetic_surface(4, amplitude=0.0, **MESS)
    pd2 = waves.synthetic_surface(4, amplitude=0.0, **{**MESS, "com_period_two": 5e-3})
    for H in (flat, pd2):
        r = shape_of(H)
        assert r.shape == "none" and r.reason == "no wave"


def test_weak_wave_gives_none_not_round():
    """A cusp at a quarter of the noise: its alignment is too noisy to read the
    harmonics, so no shape rather than a wrong one."""
    H = waves.synthetic_surface(3, shape="cusp", amplitude=0.6e-3, seed=2,
                                **{**MESS, "noise": 2.5e-3})
    r = shape_of(H)
    assert r.shape == "none" and r.reason in ("weak", "unresolved", "no wave")


def test_the_error_is_the_seed_to_seed_scatter():
    """The jackknife error over blocks of cycles against the scatter of the cusp
    index over independent surfaces of the same wave."""
    rs = [shape_of(waves.synthetic_surface(4, shape="cusp", amplitude=2e-3, seed=s, **MESS))
          for s in range(8)]
    ci = np.array([r.cusp_index for r in rs])
    err = np.array([r.cusp_index_error for r in rs])
    assert 0.5 < ci.std(ddof=1) / np.mean(err) < 2.0


def test_the_phase_with_the_largest_wave_is_used():
    import xarray as xr
    big = waves.synthetic_surface(4, shape="cusp", amplitude=3e-3, seed=1, **MESS)
    small = waves.synthetic_surface(4, shape="round", amplitude=1e-3, seed=1, **MESS)
    ds = xr.Dataset({"profile": (("phase", "cycle", "x"), np.stack([small, big]))},
                    attrs={"kind": "surface_profile", "width": W, "periodic": 1})
    r = waves.wave_shape(ds)
    assert r.phase == 1 and r.shape == "cusped"


def test_to_dict_and_lengths_in_diameters():
    H = waves.synthetic_surface(5, shape="cusp", amplitude=3e-3, seed=3, **MESS)
    d = shape_of(H).to_dict(d_mean=1e-3)
    assert d["shape"] == "cusped" and d["wavelength_over_d"] == pytest.approx(40.0)
    assert set(d["harmonics"]) >= {1, 2, 3, 5} and d["harmonics"][1] == pytest.approx(1.0)
    import json
    json.dumps(d)


def test_calibration_separates_the_shapes():
    """The threshold's calibration (a small grid): no shape is given the other
    label, and the indices of round and cusped waves lie on either side of it."""
    df = waves.wave_shape_calibration(n_peaks=(3, 8), amplitudes=(3e-3,), seeds=(0,))
    assert len(df) == 2 * len(waves.CALIBRATION_SHAPES)
    named = df[df["label"] != "none"]
    assert (named["label"] == named["expected"]).all()
    assert len(named) >= len(df) - 1
    r = df[df["shape"] == "round"]["cusp_index"]
    c = df[df["expected"] == "cusped"]["cusp_index"]
    assert r.max() < waves.CUSP_INDEX < c.min()


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(n=st.integers(2, 10), amplitude=st.floats(1.5e-3, 6e-3), seed=st.integers(0, 10**6),
       cusped=st.booleans())
def test_round_never_cusped_and_cusped_never_round(n, amplitude, seed, cusped):
    shape = "cusp" if cusped else "round"
    H = waves.synthetic_surface(n, shape=shape, amplitude=amplitude, seed=seed, **MESS)
    r = shape_of(H)
    assert r.shape != ("round" if cusped else "cusped"), r
    if amplitude >= 3e-3:                        # twice the noise: named, and right
        assert r.shape == ("cusped" if cusped else "round"), r


def test_the_two_extremes_are_one_cycle_apart_and_swapped():
    H = waves.synthetic_surface(4, shape="round", amplitude=3e-3, seed=5,
                                **{**MESS, "slips": 0.0, "drift": 0.0})
    r = shape_of(H)
    assert r.surface.shape == (2, NX) and r.surface_x.size == NX
    # peaks of one where the troughs of the other are: the two anti-correlated
    assert np.corrcoef(r.surface[0], r.surface[1])[0, 1] < -0.5


def _run_dict(r, frequency, seed=0, d=1e-3):
    out = r.to_dict(d)
    out.update(frequency=frequency, seed=seed, profile_x_d=(r.x / d).tolist(),
               profile_d=(r.profile / d).tolist(), surface_x_d=(r.surface_x / d).tolist(),
               surface_d=(r.surface / d).tolist())
    return out


def test_plot_wave_shapes_draws_fig_6_13():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from dem.plot import plot_wave_shapes
    runs = [_run_dict(shape_of(waves.synthetic_surface(6, shape="round", amplitude=2e-3,
                                                       seed=1, **MESS)), 25.0),
            _run_dict(shape_of(waves.synthetic_surface(3, shape="cusp", amplitude=5e-3,
                                                       seed=1, **MESS)), 10.0)]
    axes = plot_wave_shapes(runs)
    assert axes.shape == (2, 2)
    assert axes[0, 0].get_title().startswith("25 Hz, seed 0: round")
    assert axes[1, 0].get_title().startswith("10 Hz, seed 0: cusped")
    assert len(axes[1, 0].lines) == 2 and len(axes[1, 1].lines) == 2
    plt.close("all")
    with pytest.raises(ValueError, match="shapes"):
        plot_wave_shapes([{"frequency": 10.0}])


def test_shape_summary_verdicts():
    from dem.studies.waves import shape_summary
    rows = [dict(frequency=25.0, seed=s, shape="round", cusp_index=0.01, cusp_index_error=0.01)
            for s in (0, 1)]
    rows += [dict(frequency=10.0, seed=0, shape="cusped", cusp_index=0.1, cusp_index_error=0.01),
             dict(frequency=10.0, seed=1, shape="round", cusp_index=0.01, cusp_index_error=0.01)]
    s = shape_summary(rows)
    assert list(s) == ["25", "10"]
    assert s["25"]["verdict"] == "agrees" and s["25"]["thesis"] == "round"
    assert s["25"]["mean"] == pytest.approx(0.01) and s["25"]["mean_error"] == pytest.approx(
        0.01 / math.sqrt(2))
    assert s["10"]["verdict"] == "disagrees" and s["10"]["labels"] == ["cusped", "round"]
    assert s["25"]["pooled"] == "round"              # 0.01 +- 0.007: 5.7 errors below 0.05
    none = shape_summary([dict(frequency=10.0, seed=0, shape="none", cusp_index=None,
                               cusp_index_error=None)])
    assert none["10"]["verdict"] == "not resolved" and none["10"]["mean"] is None
    # two unresolved seeds whose pooled index clears the margin: round by the pool
    two = shape_summary([dict(frequency=25.0, seed=s, shape="none", cusp_index=0.01,
                              cusp_index_error=0.025) for s in (0, 1, 2)])
    assert two["25"]["pooled"] == "round" and two["25"]["verdict"] == "agrees"


def test_despiking_keeps_sharp_crests(monkeypatch):
    """harmonic_wave's despiking floor (a tenth of the profile's sd) clips the
    crests of a large, short trochoid as particles in flight; the shape's floor
    (SHAPE_DESPIKE_FLOOR) keeps them: the index of the undespiked profile."""
    H = waves.synthetic_surface(10, shape="trochoid", sharpness=0.5, amplitude=6e-3, seed=1,
                                **{**MESS, "spikes": 0.0})
    raw = shape_of(H, despike=0.0).cusp_index
    kept = shape_of(H).cusp_index
    assert kept == pytest.approx(raw, abs=0.01) and kept > 0.08
    monkeypatch.setattr(waves, "SHAPE_DESPIKE_FLOOR", 0.1)
    assert shape_of(H).cusp_index < 0.75 * raw


def test_a_wave_at_the_grids_nyquist_line_has_no_shape():
    import dataclasses
    H = waves.synthetic_surface(3, shape="round", amplitude=3e-3, columns=20, width=W,
                                noise=1e-4, seed=2)
    hw = waves.harmonic_wave(H, width=W, periodic=True, shuffles=19)
    r = shape_of(H, wave=dataclasses.replace(hw, n_peaks=10.0))     # 20 columns: Nyquist
    assert r.shape == "none" and r.reason == "unresolved" and r.n_peaks == 10
    assert math.isnan(r.cusp_index)
