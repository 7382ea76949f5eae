"""The standing f/2 wave detector (dem.waves.standing_wave) on synthetic
surfaces with known answers: a standing wave alone, the bed's period-2 flight
alone, both, noise, a cusped wave with known n, a kink pattern; and its place
in classify_phenomena, f2_range and f2_signals."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from dem import waves

W = 0.04          # bed width [m] (W/d = 40 for d = 1 mm)
NX = 40           # profile columns
C = 40            # recorded cycles
X = (np.arange(NX) + 0.5) * W / NX
CYC = np.arange(C)[:, None]
ALT = (-1.0) ** CYC                 # +1, -1, +1, ... cycle by cycle


def _noise(seed=1, scale=2e-4):
    return scale * np.random.default_rng(seed).standard_normal((C, NX))


def _wave(n, amp=2e-3):
    """A round standing f/2 wave with n peaks across W (cosine: antinodes at x = 0, W)."""
    return amp * ALT * np.cos(2 * np.pi * n * X / W)


def _flight(amp=5e-3):
    """The whole surface up one cycle, down the next (period doubling of the flight)."""
    return amp * ALT * np.ones((1, NX))


def _com_period_one(amp=1e-3):
    """Centre of mass at the same height every cycle at this phase, with a slow drift."""
    return amp * np.sin(2 * np.pi * CYC / 17.0) * np.ones((1, NX))


@pytest.mark.parametrize("periodic", [True, False])
def test_a_standing_wave_on_a_period_one_bed_is_found_with_its_wavelength(periodic):
    H = 0.01 + _com_period_one() + _wave(3) + _noise()
    r = waves.standing_wave(H, width=W, periodic=periodic)
    assert r.detected and not r.long_wave
    assert r.n_peaks == 3.0 and r.wavelength == pytest.approx(W / 3)
    assert r.swap > 0.95 and r.p_value <= 0.01 and r.significance > 10
    assert r.amplitude == pytest.approx(2e-3 / math.sqrt(2), rel=0.05)   # rms of the cosine
    assert r.uniform_swap < 0                  # the mean height stays from cycle to cycle


@pytest.mark.parametrize("periodic", [True, False])
def test_a_flat_bed_flying_with_period_two_is_no_standing_wave(periodic):
    H = 0.01 + _flight() + _noise()
    r = waves.standing_wave(H, width=W, periodic=periodic)
    assert not r.detected
    assert r.uniform_swap > 0.99                    # the period doubling, seen in the mean height
    assert r.uniform_amplitude == pytest.approx(5e-3, rel=0.01)
    assert r.p_value > 0.01 and r.significance < 3
    # the old alternation detector counts the same surface as f/2 (it keeps x-uniform parts
    # only per cycle; a bin spectrum's f/2 line has the flight too)
    ph = waves.classify_phenomena(standing=r)
    assert ph.flags["standing_f2"] is False and ph.evidence["standing_uniform_swap"] > 0.99


@pytest.mark.parametrize("periodic", [True, False])
def test_wave_and_period_doubling_together_give_both_signals(periodic):
    H = 0.01 + _flight() + _wave(3) + _noise()
    r = waves.standing_wave(H, width=W, periodic=periodic)
    assert r.detected and r.n_peaks == 3.0
    assert r.uniform_swap > 0.99


@pytest.mark.parametrize("periodic", [True, False])
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_noise_alone_is_not_detected(periodic, seed):
    r = waves.standing_wave(0.01 + _noise(seed), width=W, periodic=periodic)
    assert not r.detected
    assert r.significance < 3


@pytest.mark.parametrize(("n", "periodic"), [(2.5, False), (3.0, False), (2.0, True), (4.0, True)])
def test_a_cusped_wave_gives_its_number_of_peaks(n, periodic):
    """Sharp peaks and flat troughs (fig 6.13's cusped f/2 waves at low f): the peaks
    of one cycle become the troughs of the next, shifted by half a wavelength."""
    theta = 2 * np.pi * n * X / W
    H = np.array([np.abs(np.cos((theta + np.pi * c) / 2)) ** 8 for c in range(C)])
    H = 0.01 + 3e-3 * H + _noise()
    h = H[0] - H[0].mean()
    assert np.mean(h ** 3) / np.std(h) ** 3 > 0.5            # sharp peaks, flat troughs
    r = waves.standing_wave(H, width=W, periodic=periodic)
    assert r.detected and r.n_peaks == n and r.wavelength == pytest.approx(W / n)


def test_sections_a_cycle_apart_are_a_long_mode_not_a_wave():
    """A kink in the middle of a walled bed: the halves swap every cycle. The
    dominant swapping mode is half a wavelength across W (lambda = 2W)."""
    H = 0.01 + 3e-3 * ALT * np.where(X < W / 2, 1.0, -1.0) + _noise()
    r = waves.standing_wave(H, width=W, periodic=False)
    assert r.long_wave and not r.detected
    assert r.spatial.idxmax() == 0.5


def test_an_intermittent_wave_swaps_less():
    """A wave present in one cycle block of four only (ch. 3.2's "poorly formed f/2
    waves appearing intermittently"): it swaps strongly when present (swap near
    0.75: three pairs of four in a block), but in too few pairs of cycles (swap_share
    below STANDING_SHARE)."""
    on = (np.arange(C) // 4 % 4 == 0)[:, None]
    H = 0.01 + _wave(3) * on + _noise(scale=1e-3)
    r = waves.standing_wave(H, width=W, periodic=True)
    assert r.swap > waves.STANDING_SWAP and r.p_value <= 0.01
    assert r.swap_share < waves.STANDING_SHARE and not r.detected
    steady = waves.standing_wave(0.01 + _wave(3) + _noise(scale=1e-3), width=W, periodic=True)
    assert steady.swap_share > 0.9 and steady.detected


def test_amplitude_floor_and_max_wavelength():
    H = 0.01 + _wave(3, amp=2e-4) + _noise(scale=2e-5)
    assert waves.standing_wave(H, width=W, periodic=True).detected
    assert not waves.standing_wave(H, width=W, periodic=True, min_amplitude=1e-3).detected
    # allowing only lambda < W/4 leaves the n = 3 wave out
    assert not waves.standing_wave(H, width=W, periodic=True, max_wavelength=W / 4).detected


def test_the_null_is_reproducible():
    H = 0.01 + _noise(5)
    a = waves.standing_wave(H, width=W, periodic=True, seed=3)
    b = waves.standing_wave(H, width=W, periodic=True, seed=3)
    assert a.p_value == b.p_value and a.significance == b.significance


def test_profile_dataset_with_two_phases():
    import xarray as xr
    H = 0.01 + _flight() + _wave(3) + _noise()
    prof = np.stack([H, 0.5 * (0.01 + _flight() + _noise(7)) + 0.5 * H])
    prof[1, 5] = np.nan                                        # a gap: cycle 5 left out
    ds = xr.Dataset({"profile": (("phase", "cycle", "x"), prof)},
                    coords={"phase": [0.0, 3.0], "x": X},
                    attrs={"kind": "surface_profile", "width": W, "periodic": 1})
    r = waves.standing_wave(ds)
    assert r.detected and r.n_peaks == 3.0


def test_f2_signals_report_both_ranges():
    runs = pd.DataFrame({"gamma": [2.0, 3.0, 4.0, 5.0, 6.0], "seed": [0] * 5,
                         "f2_waves": [True, True, True, True, True],
                         "standing_f2": [True, True, False, False, False],
                         "period_doubling": [False, False, True, True, False]})
    s = waves.f2_signals(runs)
    assert s["spectral"]["end"] == 6.0 and s["standing"]["end"] == 3.0
    assert s["gamma1_prime"] == 4.0 and s["standing_end_minus_gamma1_prime"] == -1.0
    assert waves.f2_range(runs, flag="standing_f2")["onset"] == 2.0
    # a store from before the detector: not reported, and the other summaries unchanged
    old = runs.drop(columns="standing_f2")
    assert waves.f2_signals(old) is None
    assert "standing_f2" not in waves.onsets_per_seed(old)["spread"]
    assert "standing_f2" not in waves.phenomenon_ranges(waves.phase_map(old)).index


def test_f2_signals_per_seed_gives_each_seeds_end_against_its_own_gamma1_prime():
    from dem.analysis.waves import f2_signals
    gammas = [2.0, 2.4, 2.8, 3.2, 3.6, 4.0, 4.4]
    rows = []
    # seed 0: standing f/2 on 2.4-3.2, period doubling from 3.6; seed 1: standing to 3.6,
    # doubling from 4.4; the spectral line stays on from 2.4 to the end in both
    for seed, (st_end, g1) in enumerate([(3.2, 3.6), (3.6, 4.4)]):
        for g in gammas:
            rows.append({"gamma": g, "seed": seed, "f2_waves": g >= 2.4,
                         "standing_f2": 2.4 <= g <= st_end, "period_doubling": g >= g1})
    out = f2_signals(pd.DataFrame(rows))
    per = out["per_seed"]
    assert [r["seed"] for r in per["seeds"]] == [0, 1]
    assert [r["standing_end"] for r in per["seeds"]] == [3.2, 3.6]
    assert [r["gamma1_prime"] for r in per["seeds"]] == [3.6, 4.4]
    assert [r["spectral_end"] for r in per["seeds"]] == [4.4, 4.4]
    d = per["stats"]["standing_end_minus_gamma1_prime"]
    assert d["mean"] == pytest.approx(-0.6) and d["sd"] == pytest.approx(np.std([-0.4, -0.8],
                                                                                 ddof=1))
    assert d["seeds_with_value"] == 2
    # one seed: no per-seed block (the committed one-seed summaries keep their keys)
    assert "per_seed" not in f2_signals(pd.DataFrame(rows[:len(gammas)]))
