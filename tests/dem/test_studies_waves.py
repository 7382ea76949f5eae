"""dem.studies.StandingWaves and dem.studies.Kinks (issue 26.3) on tiny beds from
Python: plan and cost, table and summary, the store that resumes without
rerunning, save/load, plot, bad input."""
from __future__ import annotations

import json

import matplotlib
import numpy as np
import pandas as pd
import pytest
from scenes import ok_table, reruns_nothing, run_once, study_refuses

import dem
from dem.studies import Kinks, KinksResult, StandingWaves, StandingWavesResult

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def wave_bed(**kw):
    return dem.Scene.preset("table_6_1", width_d=20, h0_d=4, settle_time=0.05, **kw)


def kink_bed(**kw):
    return dem.Scene.preset("table_7_1", width_d=20, h0_d=4, settle_time=0.05, **kw)


# --------------------------------------------------------------------------- standing waves
def test_standing_waves_plan_sizes_and_estimate():
    study = StandingWaves(wave_bed(), gammas=[2.0, 3.0], frequencies=[10.0, 15.0], seeds=(0, 1),
                          cycles=12, transient=4, widths=[20, 30], depths=[4])
    plan = study.plan()
    assert len(plan) == 2 * 2 * 2 * 2
    # bed by bed, seed by seed (an interrupted sweep leaves whole seeds), then Gamma, then f
    first = plan.points[:8]
    assert {p["width_d"] for p in first} == {20.0} and [p["seed"] for p in first] == [0] * 4 + [1] * 4
    assert [(p["gamma"], p["frequency"]) for p in first[:4]] == [(2.0, 10.0), (2.0, 15.0),
                                                                 (3.0, 10.0), (3.0, 15.0)]
    wide = dem.Scene.from_toml_text(plan.points[-1]["scene"])
    assert wide.n_particles == 120 and wide.width / wide.d_mean == pytest.approx(30)
    assert wide.settle_time == 0.05                    # the scene's own overrides are kept
    assert plan.scenes[-1].frequency == 15.0 and plan.scenes[-1].gamma == 3.0
    assert all(p["series"] is None for p in plan.points)
    e = study.estimate(workers=2, rate=1e7)
    assert e.runs == 16 and e.particle_steps > 0
    same = StandingWaves(wave_bed(), gammas=[3.0], cycles=12, transient=4)
    assert same.frequencies == [wave_bed().frequency] and same.plan().points[0]["h0_d"] == 4.0


@pytest.fixture(scope="module")
def waves_done(tmp_path_factory):
    store = tmp_path_factory.mktemp("sw")
    study = StandingWaves(wave_bed(), gammas=[3.0], frequencies=[12.0, 15.0], seeds=(0,),
                          cycles=12, transient=4)
    return run_once(study, store)


def test_standing_waves_table_and_summary(waves_done):
    study, store, result = waves_done
    t = ok_table(result, 2)
    assert set(dem.waves.PHENOMENA) <= set(t.columns)
    for c in ("surface_subharmonic", "surface_wavelength_d", "surface_n_peaks", "n_kinks",
              "kink_positions_d", "mean_flight", "particle_steps", "width_d", "h0_d"):
        assert c in t, c
    assert sorted(t["frequency"]) == [12.0, 15.0] and (t["width_d"] == 20.0).all()
    # a periodic bed 20 d wide: lambda = W / n
    n = 20.0 / t["surface_wavelength_d"]
    assert np.allclose(n, np.round(n))
    files = sorted((store / "series").glob("*.nc"))
    assert len(files) == 2
    back = dem.studies.phase_map.read_series(t["series"].iloc[0])
    assert {"series", "profile"} <= set(back)
    w = result.wavelengths()
    assert [x["frequency"] for x in w] == [12.0, 15.0]
    assert set(w[0]) == {"gamma", "frequency", "seed", "subharmonic", "n_peaks",
                         "wavelength_over_d", "f2_fraction", "f4_fraction", "f2_significance",
                         "f4_significance", "shape"}
    k = result.kinks()
    assert [x["n"] for x in k] == t.sort_values("frequency")["n_kinks"].tolist()
    s = result.summary()
    assert s["runs"] == 2 and s["failed"] == 0 and s["beds"] == [[20.0, 4.0]]
    assert set(s["by_frequency"]) == {"12", "15"}
    row = s["by_frequency"]["15"]
    assert row["f2_range"]["runs"] == 1 and row["f2_range"]["gammas"] == [3.0]
    assert row["thesis_f2_range"] == [1.4, 3.6]               # the Table 6.1 bed, mu_pp = 0
    assert row["verdict"] in ("agrees", "disagrees", "not seen")
    assert row["wavelength_over_d"][0]["runs"] == 1 and row["wavelength_over_d"][0]["sd"] is None
    # both f/2 signals: the spectral range and the standing wave's, beside Gamma'_1
    assert row["standing_f2_range"]["gammas"] == [3.0] and "gamma1_prime" in row
    assert row["standing_f2_range"]["share"] == [float(t[t["frequency"] == 15.0]["standing_f2"].iloc[0])]
    assert "standing_wavelength_d" in t and t["ev_standing_p_value"].between(0, 1).all()
    assert list(s["dispersion"]) == ["3"]                      # one Gamma at two frequencies
    fit = s["dispersion"]["3"]
    f2 = (t["surface_subharmonic"] == "f/2").sum()
    if f2 == 2:
        assert fit["runs"] == 2 and fit["thesis"] == dem.waves.THESIS_DISPERSION
    else:
        assert fit is None
    json.dumps(s)                                              # JSON-able


def test_standing_waves_with_the_calibrated_detector(waves_done):
    """Issue 29.5: the harmonic-wave columns derived from the stored series, and
    the quantised dispersion fit from them (nothing is rerun)."""
    _, _, result = waves_done
    with pytest.raises(ValueError, match="with_harmonic_waves"):
        result.dispersion_quantised()
    again = result.with_harmonic_waves()
    t = again.table
    assert len(t) == 2 and t["periodic"].all()
    for tag in ("f2", "f4"):
        assert t[f"harmonic_{tag}"].isin([True, False]).all()
        assert t[f"harmonic_{tag}_p_value"].between(0, 1).all()
        assert t[f"harmonic_{tag}_shape"].isin(["round", "cusp"]).all()
    found = t[t["harmonic_f2"].astype(bool)]
    n = 20.0 / found["harmonic_f2_wavelength_d"]
    assert np.allclose(n, found["harmonic_f2_n_peaks"])        # W / lambda, whole (periodic)
    fit = again.dispersion_quantised(gamma=3.0)
    if found["frequency"].nunique() == 2:
        assert fit["source"] == "harmonic" and fit["runs_used"] == 2
    else:
        assert fit is None
    assert result.table.shape[1] < t.shape[1]                  # the result itself unchanged


def test_standing_waves_resume_save_load_plot(waves_done, tmp_path):
    study, store, result = waves_done
    reruns_nothing(waves_done)
    part = StandingWaves(wave_bed(), gammas=[3.0], frequencies=[15.0], seeds=(0,), cycles=12,
                         transient=4).collect(store)
    assert len(part.table) == 1 and part.table["frequency"].iloc[0] == 15.0
    back = StandingWavesResult.load(result.save(tmp_path / "sw.json"))
    assert back.summary() == result.summary() == json.loads(json.dumps(result.summary()))
    assert result.plot() is not None
    fig, ax = plt.subplots()
    assert result.plot(ax) is ax
    plt.close("all")
    with pytest.raises(TypeError, match="ax"):
        result.plot(ax="axes")


@pytest.mark.parametrize("kw, match", [
    (dict(gammas=[]), "gammas"), (dict(seeds=(-1,)), "seeds"), (dict(frequencies=[0.0]), "frequencies"),
    (dict(frequencies=[]), "frequencies"), (dict(cycles=12, transient=5), "transient"),
    (dict(widths=[-5]), "widths"), (dict(depths=[]), "depths"),
    (dict(samples_per_cycle=10), "samples_per_cycle"),
])
def test_standing_waves_bad_input(kw, match):
    study_refuses(StandingWaves, wave_bed(),
                  dict(gammas=[3.0], seeds=(0,), cycles=12, transient=4), kw, match)
    with pytest.raises(TypeError, match="scene"):
        StandingWaves("table_6_1", gammas=[3.0])
    mine = dem.Scene(n_particles=20, width=0.01)
    with pytest.raises(ValueError, match="thesis bed"):
        StandingWaves(mine, gammas=[3.0], widths=[30])


# --------------------------------------------------------------------------- kinks
@pytest.fixture(scope="module")
def kinks_done(tmp_path_factory):
    store = tmp_path_factory.mktemp("kk")
    study = Kinks(kink_bed(), gammas=[7.0], seeds=(0,), cycles=8, transient=4)
    walls = Kinks(kink_bed(), gammas=[7.0], seeds=(0,), cycles=8, transient=4, wall_friction=1.0,
                  block_cycles=2)
    return (study, walls, store, study.run(store, workers=1, threads=1, progress=False),
            walls.run(store, workers=1, threads=1, progress=False))


def test_kinks_table_runs_and_summary(kinks_done):
    study, walls, store, result, walled = kinks_done
    ok_table(result, 1)
    run = result.runs()[0]
    assert run["W_over_d"] == 20 and run["h0_over_d"] == 4 and run["gamma"] == 7.0
    assert run["experiments_h0_over_l"] == pytest.approx(0.27 * 3)
    assert run["douady_h0_over_l"] == pytest.approx(0.16 * 2.8)
    assert len(run["positions_over_d"]) == run["n_kinks"] == len(run["kink_flow"])
    assert "walls" not in run and result.wall_summary() is None
    assert -1.0 <= run["phase0_swap_correlation"] <= 1.0 or np.isnan(run["phase0_swap_correlation"])
    s = result.summary()
    assert s["runs"] == 1 and list(s["by_gamma"]) == ["7"]
    g = s["by_gamma"]["7"]
    assert g["n_kinks_per_seed"] == {"0": run["n_kinks"]} and g["kinks"] == run["n_kinks"]
    assert g["experiments_h0_over_l"] == pytest.approx(0.81)
    assert s["two_ball_check"][0]["kinks_detected_in_runs"] == int(run["n_kinks"] > 0)
    assert "walls" not in s
    # with walls: Delta y_w of each wall and the pooled summary
    wrun = walled.runs()[0]
    assert wrun["wall_mu"] == 1.0 and [w["side"] for w in wrun["walls"]] == ["left", "right"]
    assert {w["flow"] for w in wrun["walls"]} <= {"up", "down", "still"}
    ws = walled.summary()["walls"]
    assert ws["near"]["walls"] + ws["far"]["walls"] == 2
    scene = dem.Scene.from_toml_text(walls.plan().points[0]["scene"])
    assert scene.lateral == "walls" and scene.mu_pw == 1.0 and scene.ks_ratio_pw == 1.0


def test_kinks_series_resume_save_load_plot(kinks_done, tmp_path):
    study, walls, store, result, walled = kinks_done
    s = result.series(0)
    assert {"series", "ltv", "pv", "final"} <= set(s)
    assert s["pv"].sizes["cycle_mod"] == 2
    final = dem.io.export.read_snapshot(s["final"])
    assert len(final.positions) == kink_bed().n_particles
    # the measures again from the stored series: the same numbers
    again_row = dem.studies.kinks.kink_row(s["series"], s["ltv"], None, s["pv"],
                                           d=kink_bed().d_mean, width=kink_bed().width, h0_d=4.0,
                                           gamma=7.0, walls=False)
    assert again_row["n_kinks"] == result.table["n_kinks"].iloc[0]
    assert again_row["kink_flow"] == result.table["kink_flow"].iloc[0]
    again = study.run(store, workers=1, threads=1, progress=False)
    pd.testing.assert_series_equal(again.table["seconds"], result.table["seconds"])
    assert len(pd.read_parquet(store / "runs.parquet")) == 2            # both studies, one store
    back = KinksResult.load(walled.save(tmp_path / "kk.json"))
    assert back.summary() == walled.summary()
    assert result.plot() is not None
    plt.close("all")
    with pytest.raises(ValueError, match="index"):
        result.series(5)


@pytest.mark.parametrize("kw, match", [
    (dict(gammas=[-1.0]), "gammas"), (dict(seeds=()), "seeds"), (dict(cycles=6, transient=4), "transient"),
    (dict(wall_friction=-0.5), "wall_friction"), (dict(widths=[0.0]), "widths"),
    (dict(block_cycles=0), "block_cycles"), (dict(block_cycles=9), "block_cycles"),
    (dict(samples_per_cycle=5), "samples_per_cycle"),
    (dict(wall_friction=1.0, cycles=10, transient=4, block_cycles=4), "2 blocks"),
])
def test_kinks_bad_input(kw, match):
    study_refuses(Kinks, kink_bed(), dict(gammas=[7.0], seeds=(0,), cycles=12, transient=4), kw, match)
    with pytest.raises(ValueError, match="hopper"):
        Kinks(dem.Scene.preset("table_8_1"), gammas=[7.0])
