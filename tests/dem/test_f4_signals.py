"""The f/4 waves against the bed's flight (issue 29.3, fig 3.7's f/4 onset):
the standing f/4 wave on synthetic surfaces that hold one effect alone, and
dem.waves.f4_signals on run tables with known ranges."""
import numpy as np
import pandas as pd
import pytest

from dem import waves

W = 0.1             # W/d = 100 between walls, as the depth beds
NX = 90


def _f4(H):
    return waves.harmonic_wave(H, width=W, periodic=False, harmonic="f/4", shuffles=99)


def test_standing_f4_wave_alone_is_found_and_the_beds_period_two_flight_alone_is_not():
    noisy = dict(noise=1e-3, com_amplitude=1e-3, columns=NX, width=W, periodic=False)
    # an f/4 wave of 2.5 peaks (the n the h0/d = 10 bed takes at its onset)
    wave = waves.synthetic_surface(2.5, shape="cusp", harmonic="f/4", amplitude=3e-3, seed=1,
                                   **noisy)
    r = _f4(wave)
    assert r.detected and r.n_peaks == 2.5 and r.lag == 2 and r.swap > 0.8
    # the whole bed flying with period 2 (period doubling), no wave: its mean height
    # swings by 5 mm every other cycle, more than the wave's height above
    flight = waves.synthetic_surface(2.5, amplitude=0.0, com_period_two=5e-3, seed=2, **noisy)
    assert not _f4(flight).detected
    # an f/2 wave on the period-doubled bed: its sign returns after two cycles
    f2 = waves.synthetic_surface(2.5, harmonic="f/2", amplitude=3e-3, com_period_two=5e-3,
                                 seed=3, **noisy)
    assert not _f4(f2).detected
    # and the f/4 wave on the period-doubled bed is still found, with its n
    both = waves.synthetic_surface(2.5, shape="cusp", harmonic="f/4", amplitude=3e-3,
                                   com_period_two=5e-3, seed=4, **noisy)
    r = _f4(both)
    assert r.detected and r.n_peaks == 2.5


def _runs():
    """Two seeds over Gamma 4.0-5.6. Seed 0: period doubling 4.0-4.8, the long
    flight from 5.2, the standing f/4 wave from 4.4; seed 1: doubling 4.4-5.6,
    no long flight, the wave from 4.8. The spectral f/4 line from 4.8 in both."""
    rows = []
    for seed, (pd_on, pd_end, lf_on, st_on) in enumerate([(4.0, 4.8, 5.2, 4.4),
                                                          (4.4, 5.6, None, 4.8)]):
        for k, g in enumerate([4.0, 4.4, 4.8, 5.2, 5.6]):
            long_ = lf_on is not None and g >= lf_on - 1e-9
            rows.append({"gamma": g, "seed": seed, "f4_waves": g >= 4.8 - 1e-9,
                         "harmonic_f4": g >= st_on - 1e-9,
                         "harmonic_f4_n_peaks": 3.0 - 0.5 * seed if g < 5.0 else 1.5,
                         "period_doubling": pd_on - 1e-9 <= g <= pd_end + 1e-9,
                         "long_flight": long_, "mean_flight": 1.4 if long_ else 0.6 + 0.01 * k})
    return pd.DataFrame(rows)


def test_f4_signals_place_the_standing_onset_against_the_flights_bifurcations():
    s = waves.f4_signals(_runs())
    assert s["standing"]["onset"] == 4.4 and s["standing"]["end"] == 5.6
    assert s["standing"]["share"] == [0.0, 0.5, 1.0, 1.0, 1.0]
    assert s["spectral"]["onset"] == 4.8
    # pooled (half the seeds): Gamma'_1 4.0, doubling to 5.6, the long flight from 5.2
    assert s["gamma1_prime"] == 4.0 and s["period_doubling"]["end"] == 5.6
    assert s["gamma1_star"] == 5.2
    assert s["standing_onset_minus_gamma1_prime"] == pytest.approx(0.4)
    assert s["standing_onset_minus_period_doubling_end"] == pytest.approx(-1.2)
    # at the onset (4.4) both runs fly period-doubled, neither with the long flight
    at = s["at_standing_onset"]
    assert at["gamma"] == 4.4 and at["runs"] == 2
    assert at["period_doubling_share"] == 1.0 and at["long_flight_share"] == 0.0
    assert at["mean_flight"] == pytest.approx(0.61)
    # n per Gamma: the median over the runs with the wave only
    assert s["n_peaks"] == {"4.4": 3.0, "4.8": 2.75, "5.2": 1.5, "5.6": 1.5}
    # seed by seed
    per = s["per_seed"]
    assert [r["standing_onset"] for r in per["seeds"]] == [4.4, 4.8]
    assert [r["gamma1_prime"] for r in per["seeds"]] == [4.0, 4.4]
    assert [r["period_doubling_end"] for r in per["seeds"]] == [4.8, 5.6]
    assert [r["gamma1_star"] for r in per["seeds"]] == [5.2, None]
    st = per["stats"]
    assert st["standing_onset"]["mean"] == pytest.approx(4.6)
    assert st["standing_onset"]["sd"] == pytest.approx(np.std([4.4, 4.8], ddof=1))
    assert st["gamma1_star"] == {"mean": 5.2, "sd": None, "seeds_with_value": 1}
    assert s["thesis"] == {"f4_waves_from": 4.8, "gamma1_star": 4.8}


def test_f4_signals_without_the_detector_or_a_wave():
    runs = _runs()
    assert waves.f4_signals(runs.drop(columns="harmonic_f4")) is None
    none = waves.f4_signals(runs.assign(harmonic_f4=False))
    assert none["standing"]["onset"] is None and none["at_standing_onset"] is None
    assert none["standing_onset_minus_gamma1_prime"] is None and none["n_peaks"] == {}
    # one seed: no per-seed block; a run that did not measure it (None) is left out
    one = runs[runs.seed == 0].astype({"harmonic_f4": object})
    one.loc[one.gamma == 4.0, "harmonic_f4"] = None
    s = waves.f4_signals(one)
    assert "per_seed" not in s and s["standing"]["share"][0] == -1.0
    assert s["standing"]["onset"] == 4.4
    # a stricter level moves the pooled onset to where both seeds show it
    assert waves.f4_signals(runs, level=1.0)["standing"]["onset"] == 4.8
