"""Surface waves, bin spectra (3.4), kinks and the fig 3.8 classifier
(dem.waves) on synthetic signals with known answers, plus one small DEM run."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

import dem
from dem import fields, waves

F = 20.0       # drive frequency [Hz]
S = 20         # samples per cycle


def _fill(series: waves.BinSeries, vx, vy, contact=None, width=0.1):
    """Feed a BinSeries one particle per bin whose velocity is the signal (and
    which touches the floor when ``contact`` > 0.5)."""
    n_t, nb = vx.shape
    x = (np.arange(nb) + 0.5) * width / nb
    r = np.full(nb, 0.5e-3)
    m = np.ones(nb)
    for i in range(n_t):
        y = np.full(nb, 0.5e-3) if contact is None else np.where(contact[i] > 0.5, 0.5e-3, 3e-3)
        series.add(np.column_stack([x, y]), np.column_stack([vx[i], vy[i]]), m, r,
                   time=(i + 1) / (S * F))


def _standing_wave_series(seed=0, cycles=40, nb=8, amp=0.02, noise=0.01):
    rng = np.random.default_rng(seed)
    t = np.arange(1, cycles * S + 1) / (S * F)
    shape = np.cos(2 * np.pi * 2 * (np.arange(nb) + 0.5) / nb)       # 2 waves across 8 bins
    vx = amp * np.sin(np.pi * F * t)[:, None] * shape[None, :]       # f/2 swaying
    vy = 0.05 * np.sin(2 * np.pi * F * t)[:, None] * np.ones(nb)     # the drive's own line
    vx = vx + noise * rng.standard_normal(vx.shape)
    vy = vy + noise * rng.standard_normal(vy.shape)
    bs = waves.BinSeries(0.1, nb, cycles, S)
    _fill(bs, vx, vy)
    return bs.dataset(frequency=F)


def test_bin_spectra_find_the_f2_line_and_its_significance():
    ds = _standing_wave_series()
    assert ds.vx.shape == (800, 8)
    sp = waves.bin_spectra(ds)
    # Parseval: the lines sum to the variance of each bin's signal
    var = ds.vx.values.var(axis=0)
    np.testing.assert_allclose(sp.power.sel(component="vx").sum("frequency"), var, rtol=1e-9)
    pk = waves.subharmonic_peaks(sp).set_index(["component", "harmonic"])
    f2 = pk.loc[("vx", "f/2")]
    assert f2["frequency"] == pytest.approx(F / 2)
    assert f2["detected"] and f2["significance"] > 100
    # amplitude of the swaying: rms over bins of 0.02 cos -> 0.02 / sqrt(2)
    assert f2["amplitude"] == pytest.approx(0.02 / math.sqrt(2), rel=0.1)
    assert f2["uniform_fraction"] < 0.05               # the bins sway against each other
    assert not pk.loc[("vx", "f/4")]["detected"]
    assert not pk.loc[("vy", "f/2")]["detected"]       # only the drive line in vy
    assert pk.loc[("vy", "f/2")]["significance"] < waves.SIGNIFICANCE_LEVEL


def test_noise_alone_is_not_significant():
    ds = _standing_wave_series(seed=3, amp=0.0)
    pk = waves.subharmonic_peaks(waves.bin_spectra(ds))
    assert not pk["detected"].any()


def test_bin_velocity_is_the_mass_average():
    pos = np.array([[0.01, 0.0005], [0.02, 0.004], [0.08, 0.0005]])
    vel = np.array([[1.0, 0.0], [0.0, 3.0], [2.0, 2.0]])
    m = np.array([1.0, 3.0, 1.0])
    b = waves.bin_velocity(pos, vel, m, np.full(3, 0.5e-3), width=0.1, n_bins=2)
    np.testing.assert_allclose(b["vx"], [0.25, 2.0])
    np.testing.assert_allclose(b["vy"], [2.25, 2.0])
    # floor contact: one disc of 1 mm touching the floor in each 50 mm bin; the
    # one at y = 4 mm does not touch
    np.testing.assert_allclose(b["floor_contact"], [0.02, 0.02])


def _profiles(n, cycles, period, periodic=True, nx=100, width=0.1, noise=1e-5, seed=0,
              shape="round"):
    rng = np.random.default_rng(seed)
    x = (np.arange(nx) + 0.5) * width / nx
    k = 2 * np.pi * n / width if periodic else np.pi * 2 * n / width
    wave = np.cos(k * x)
    if shape == "cusp":
        wave = np.exp(3 * np.cos(k * x))
        wave = (wave - wave.mean()) / wave.std()
    c = np.arange(cycles)
    time = (-1.0) ** c if period == 2 else np.cos(np.pi * c / 2 + 0.3)
    mound = 2e-3 * np.exp(-((x - width / 2) / (0.2 * width)) ** 2)   # removed as the mean
    return 0.02 + mound + 1e-3 * time[:, None] * wave[None, :] + noise * rng.standard_normal(
        (cycles, nx))


@pytest.mark.parametrize("n", [3, 4, 7])
def test_alternating_profile_gives_n_lambda_and_f2(n):
    w = waves.surface_waves(_profiles(n, 24, 2), width=0.1, periodic=True)
    assert w.subharmonic == "f/2"
    assert w.n_peaks == n and w.wavelength == pytest.approx(0.1 / n)
    assert w.f2_fraction > 0.95 and w.f4_fraction < 0.05
    assert w.shape == "round" and abs(w.skewness) < 0.2
    assert w.amplitude == pytest.approx(1e-3 / math.sqrt(2), rel=0.05)


def test_four_cycle_profile_is_f4_and_walls_use_half_waves():
    w = waves.surface_waves(_profiles(5, 32, 4), width=0.1, periodic=True)
    assert w.subharmonic == "f/4" and w.n_peaks == 5 and w.f4_fraction > 0.95
    # between walls a cosine with anti-nodes at the walls: 2.5 waves -> n = 2.5
    ww = waves.surface_waves(_profiles(2.5, 24, 2, periodic=False), width=0.1, periodic=False)
    assert ww.subharmonic == "f/2" and ww.n_peaks == 2.5
    assert ww.wavelength == pytest.approx(0.04)


def test_cusp_shape_and_no_wave():
    w = waves.surface_waves(_profiles(4, 24, 2, shape="cusp"), width=0.1, periodic=True)
    assert w.subharmonic == "f/2" and w.shape == "cusp" and w.skewness > 1
    flat = waves.surface_waves(_profiles(4, 24, 2, noise=1e-4) * 0 + 0.02
                               + 1e-5 * np.random.default_rng(1).standard_normal((24, 100)),
                               width=0.1, periodic=True)
    assert flat.subharmonic is None


def test_surface_waves_from_a_surface_profile_dataset():
    grid = fields.Grid(0.1, 0.05, 1e-3, periodic=True)
    sp = fields.SurfaceProfile(grid, keep=True)
    H = _profiles(4, 16, 2)
    for c, h in enumerate(H):
        # one disc per column whose top is the wanted height
        pos = np.column_stack([grid.x, h - 0.5e-3])
        sp.add(pos, np.full(grid.nx, 0.5e-3), phase=0.0, cycle=c)
    w = waves.surface_waves(sp.dataset())
    assert w.subharmonic == "f/2" and w.n_peaks == 4


def _kinked_series(boundaries, nb=20, cycles=16, width=0.2, periodic=True, noise=0.05, seed=0,
                   period=2):
    """Floor contact of sections that land a cycle apart: bins in [b_2i, b_2i+1)
    are shifted by one cycle."""
    rng = np.random.default_rng(seed)
    bs = waves.BinSeries(width, nb, cycles, S, periodic=periodic)
    n_t = cycles * S
    t = np.arange(n_t) / S                      # in cycles
    shifted = np.zeros(nb, dtype=bool)
    for a, b in zip(boundaries[::2], boundaries[1::2], strict=True):
        shifted[a:b] = True
    cyc = (t[:, None] + shifted[None, :]) % period
    contact = ((cyc > 0.7) & (cyc < 1.3)).astype(float)    # lands near the end of its flight
    contact = np.clip(contact + noise * rng.standard_normal(contact.shape), 0, 1)
    vy = np.zeros_like(contact)
    _fill(bs, vy, vy, contact, width)
    return bs.dataset(frequency=F)


def test_kinks_count_positions_and_spacing():
    ds = _kinked_series([5, 10, 15, 20])
    k = waves.kinks(ds)
    bw = 0.2 / 20
    assert k.n_kinks == 4
    np.testing.assert_allclose(k.positions, np.array([0.0, 5, 10, 15]) * bw, atol=0.3 * bw)
    assert k.spacing == pytest.approx(0.05, rel=0.02)
    assert set(np.unique(k.section)) == {-1, 1}
    # the two sections are a cycle (pi at f/2) apart
    d = np.angle(np.exp(1j * (k.phase[k.section > 0].mean() - k.phase[k.section < 0].mean())))
    assert abs(abs(d) - np.pi) < 0.2


def test_kinks_between_walls_and_none_without_sections():
    k = waves.kinks(_kinked_series([7, 20], periodic=False))
    assert k.n_kinks == 1 and k.spacing is None
    assert k.positions[0] == pytest.approx(0.07, abs=0.003)
    assert waves.kinks(_kinked_series([])).n_kinks == 0                 # whole bed in phase
    flat = waves.kinks(_kinked_series([], period=1))                    # period-1 bed
    assert flat.n_kinks == 0 and flat.period_two_bins == 0


def test_classifier_joins_the_detectors():
    pk_wave = waves.subharmonic_peaks(waves.bin_spectra(_standing_wave_series()))
    ft_p1 = pd.DataFrame({"flight_time": [0.6] * 10})
    ft_p2 = pd.DataFrame({"flight_time": [1.1, 0.6] * 5})
    ft_long = pd.DataFrame({"flight_time": [1.6] * 8})
    conv = fields.WallConvection(-1e-4, 1e-5, 20)
    p = waves.classify_phenomena(convection=conv, mound={"detected": False, "height": 0.0},
                                 peaks=pk_wave, flights=ft_p1,
                                 kinks=waves.kinks(_kinked_series([])))
    assert p.present == ["convection", "f2_waves"]
    assert p.flags["long_flight"] is False
    p2 = waves.classify_phenomena(flights=ft_p2, kinks=waves.kinks(_kinked_series([5, 15])))
    assert p2.present == ["period_doubling", "kinks"] and p2.flags["convection"] is None
    w4 = waves.surface_waves(_profiles(5, 32, 4), width=0.1, periodic=True)
    p3 = waves.classify_phenomena(flights=ft_long, surface=w4,
                                  convection=fields.WallConvection(-1e-6, 1e-6, 20))
    assert p3.present == ["long_flight", "f4_waves"]          # dy_w within 2 errors: no convection
    # a bed-wide f/2 in vx (all bins in phase) is not a wave
    uni = pk_wave.assign(uniform_fraction=1.0)
    assert waves.classify_phenomena(peaks=uni).flags["f2_waves"] is False


def test_long_flight_from_the_flight_rate():
    """A deep bed above Gamma*_1 flies 1.3-1.4 T once every second cycle
    (Table 3.1 bed, Gamma = 4.6): shorter than the ball's 1.5 T, so only the
    flight rate tells it from period 1; one flight a cycle stays period 1."""
    deep = pd.DataFrame({"flight_time": [1.3, 1.4] * 10})             # 20 flights
    assert waves.classify_phenomena(flights=deep).flags["long_flight"] is False
    p = waves.classify_phenomena(flights=deep, cycles=40)
    assert p.flags["long_flight"] is True and p.evidence["flights_per_cycle"] == 0.5
    assert p.flags["period_doubling"] is False
    every_cycle = pd.DataFrame({"flight_time": [0.7] * 40})
    assert waves.classify_phenomena(flights=every_cycle, cycles=40).flags["long_flight"] is False
    # a short and a long flight alternating (period 2): two flights in two cycles
    p2 = waves.classify_phenomena(flights=pd.DataFrame({"flight_time": [1.1, 0.1] * 20}),
                                  cycles=40)
    assert p2.flags["long_flight"] is False and p2.flags["period_doubling"] is True


def test_phase_map_and_ranges():
    rows = []
    for g in np.arange(0.0, 7.01, 0.5):
        for s in range(3):
            rows.append({"gamma": g, "seed": s, "convection": g > 1.0, "mound": 1.0 < g < 1.6,
                         "f2_waves": (1.6 < g < 3.6) and s != 2, "kinks": g > 3.6,
                         "f4_waves": None if g < 5 else g > 4.8})
    pm = waves.phase_map(pd.DataFrame(rows))
    assert pm.loc[2.0, "f2_waves"] == pytest.approx(2 / 3)
    assert pm.loc[0.0, "f4_waves"] == -1.0 and pm.loc[5.0, "f4_waves"] == 1.0
    rg = waves.phenomenon_ranges(pm)
    assert rg.loc["convection", "onset"] == 1.5 and rg.loc["convection", "end"] == 7.0
    assert (rg.loc["f2_waves", "onset"], rg.loc["f2_waves", "end"]) == (2.0, 3.5)
    assert (rg.loc["mound", "onset"], rg.loc["mound", "end"]) == (1.5, 1.5)
    assert waves.phenomenon_ranges(pm, level=1.0).loc["f2_waves", "onset"] is None
    assert rg.loc["kinks", "thesis_onset"] == 3.6


def test_plots_draw(tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    sp = waves.bin_spectra(_standing_wave_series())
    ax = dem.plot.plot_bin_spectra(sp, waves.subharmonic_peaks(sp))
    assert len(ax.lines) >= 4
    a0, a1 = dem.plot.plot_surface_waves(waves.surface_waves(_profiles(4, 24, 2), width=0.1,
                                                          periodic=True), d=1e-3)
    assert "n = 4" in a0.get_title()
    ax = dem.plot.plot_kinks(waves.kinks(_kinked_series([5, 10, 15, 20])))
    assert "4 kink" in ax.get_title()
    pm = waves.phase_map(pd.DataFrame({"gamma": [1.0, 2.0], "kinks": [False, True]}))
    dem.plot.plot_phase_map(pm)
    plt.close("all")


def test_small_dem_run_observers_and_shapes():
    sc = dem.Scene.preset("table_3_1", n_particles=150, width=15e-3, settle_time=0.05,
                          gamma=2.5)
    sim = dem.Simulation(sc, samples_per_cycle=20, threads=1)
    cycles = 8
    bs = waves.BinSeries.for_simulation(sim, cycles)
    prof = fields.SurfaceProfile.for_simulation(sim, keep=True)
    res = sim.run(cycles, observers=[bs, prof], progress=False)
    assert res.trustworthy
    ds = bs.dataset()
    assert bs.n_bins == 3 and ds.vx.shape == (cycles * 20, 3)
    assert ds.attrs["samples_dropped"] == 0
    assert np.isfinite(ds.vx.values).all() and np.isfinite(ds.vy.values).all()
    fc = ds.floor_contact.values
    assert 0.0 <= fc.min() and fc.max() <= 1.3 and fc.mean() > 0.2   # on the floor part of a cycle
    sp = waves.bin_spectra(ds)
    assert sp.sizes["frequency"] == cycles * 20 // 2 + 1
    pk = waves.subharmonic_peaks(sp)
    assert len(pk) == 4 and np.isfinite(pk["significance"]).all()
    w = waves.surface_waves(prof.dataset())
    assert w.wavelength > 0 and math.isfinite(w.f2_fraction)
    k = waves.kinks(ds)
    assert k.section.shape == (3,)


def test_dispersion_fit_recovers_a_known_law():
    """fig 6.15's lambda/d = lambda0/d + (g_eff/d)/f^2: exact data give the
    law back with zero error; noisy data give it within a few errors."""
    d = 1e-3
    f = np.repeat([8.0, 9.0, 10.0, 11.0, 12.0, 15.0], 3)
    lam = (19.3 + 4.7 / d / f ** 2) * d
    assert np.allclose(waves.dispersion_law(f, **waves.THESIS_DISPERSION, diameter=d), lam / d)
    fit = waves.fit_dispersion(f, lam, diameter=d)
    assert fit["lambda0_over_d"] == pytest.approx(19.3) and fit["g_eff_m_s2"] == pytest.approx(4.7)
    assert fit["lambda0_over_d_error"] < 1e-9 and fit["runs"] == 18 and fit["frequencies"] == 6
    rng = np.random.default_rng(4)
    noisy = waves.fit_dispersion(f, lam + rng.normal(0, 2 * d, f.size), diameter=d)
    assert abs(noisy["lambda0_over_d"] - 19.3) < 4 * noisy["lambda0_over_d_error"]
    assert abs(noisy["g_eff_m_s2"] - 4.7) < 4 * noisy["g_eff_m_s2_error"]
    assert 1.0 < noisy["rms_residual_over_d"] < 3.0
    two = waves.fit_dispersion([10.0, 12.0], lam[[6, 12]], diameter=d)
    assert two["lambda0_over_d_error"] is None and two["lambda0_over_d"] == pytest.approx(19.3)
    for bad in (dict(frequency=[10.0, 10.0], wavelength=[0.05, 0.06]),
                dict(frequency=[10.0, 12.0], wavelength=[0.05]),
                dict(frequency=[10.0, -12.0], wavelength=[0.05, 0.04]),
                dict(frequency=[[10.0, 12.0]], wavelength=[0.05, 0.04])):
        with pytest.raises(ValueError):
            waves.fit_dispersion(**bad, diameter=d)
    with pytest.raises(ValueError, match="diameter"):
        waves.fit_dispersion(f, lam, diameter=0.0)


def test_plot_dispersion_draws_runs_fit_and_thesis():
    import matplotlib
    matplotlib.use("Agg")
    d = 1e-3
    f = np.array([11.0, 12.0, 15.0, 15.0])
    lam = np.array([50.0, 46.0, 40.0, 40.0]) * d
    ax = dem.plot.plot_dispersion(f, lam, diameter=d)
    assert len(ax.lines) == 2 and len(ax.collections) == 1          # fit, thesis; the runs
    fit = waves.fit_dispersion(f, lam, diameter=d)
    x, y = ax.lines[0].get_data()
    assert y[0] == pytest.approx(fit["lambda0_over_d"] + fit["g_eff_m_s2"] / d / x[0] ** 2)
    assert len(dem.plot.plot_dispersion(f[:1], lam[:1], diameter=d, thesis=False).lines) == 0
    with pytest.raises(ValueError, match="thesis"):
        dem.plot.plot_dispersion(f, lam, diameter=d, thesis="yes")
