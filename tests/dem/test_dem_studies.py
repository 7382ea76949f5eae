"""dem.studies (issue 26): a study on a tiny bed from Python: its plan and cost,
its table and summary, the store that resumes without rerunning, save/load, plot."""
from __future__ import annotations

import pandas as pd
import pytest
from scenes import ok_table, reruns_nothing, run_once, resumes_and_saves, study_refuses

import dem
from dem.studies import PhaseMap, PhaseMapResult


def tiny_bed():
    return dem.Scene.preset("table_3_1", width_d=20, h0_d=5, settle_time=0.05)


def test_phase_map_plan_and_estimate():
    study = PhaseMap(tiny_bed(), gammas=[1.5, 2.5], seeds=(0, 1), cycles=12, transient=4)
    plan = study.plan()
    assert len(plan) == 4 and {p["gamma"] for p in plan.points} == {1.5, 2.5}
    assert all(p["series"] is None for p in plan.points)            # no store, no files
    e = study.estimate(workers=2, rate=1e7)
    sc = tiny_bed()
    one = sc.n_particles * dem.studies.base.steps_of(sc, 12, 20)
    assert e.runs == 4 and e.particle_steps == pytest.approx(4 * one)
    assert e.core_seconds == pytest.approx(4 * one / 1e7)
    assert e.wall_seconds == pytest.approx(2 * one / 1e7)           # two rounds of two workers
    assert "core-hours" in str(e)


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    store = tmp_path_factory.mktemp("pm")
    study = PhaseMap(tiny_bed(), gammas=[1.5, 2.5], seeds=(0,), cycles=12, transient=4)
    result = study.run(store, workers=1, threads=1, progress=False)
    return study, store, result


def test_phase_map_table_summary_and_store(finished):
    study, store, result = finished
    t = ok_table(result, 2)
    assert set(dem.waves.PHENOMENA) <= set(t.columns)
    assert (t["particle_steps"] > 0).all() and t["median_flight"].notna().all()
    # the series of every run are in the store, one netCDF each
    files = sorted((store / "series").glob("*.nc"))
    assert len(files) == 2 and set(t["series"]) == {str(f) for f in files}
    import xarray as xr
    with xr.open_dataset(files[0]) as ds:
        assert ds.attrs["cycles"] == 12 and any(v.startswith("series_") for v in ds.data_vars)
    # the detectors run again on the stored series, without rerunning (thresholds re-applied)
    back = dem.studies.phase_map.read_series(t["series"].iloc[1])
    assert {"series", "profile", "field_blocks"} == set(back)
    peaks = dem.waves.subharmonic_peaks(dem.waves.bin_spectra(back["series"]))
    assert len(peaks) > 0 and "significance" in peaks
    s = result.summary()
    assert s["runs"] == 2 and s["failed"] == 0 and s["gamma_step"] == pytest.approx(1.0)
    assert set(s["phenomena"]) <= set(dem.waves.PHENOMENA)
    for row in s["phenomena"].values():             # the Table 3.1 bed: beside fig 3.8
        assert row["verdict"] in ("agrees", "disagrees", "not seen")
        assert "thesis_onset" in row
    shares = result.shares()
    assert list(shares.index) == [1.5, 2.5] and (shares["n_runs"] == 1).all()


def test_phase_map_keeps_each_runs_kinks(finished):
    _, _, result = finished
    t = result.table
    assert {"n_kinks", "kink_positions_d", "kink_spacing_d", "period_two_bins"} <= set(t.columns)
    k = result.kinks()
    assert [(r["gamma"], r["seed"]) for r in k] == [(1.5, 0), (2.5, 0)]
    for r, n in zip(k, t.sort_values("gamma")["n_kinks"], strict=True):
        assert r["n"] == n == len(r["positions_over_d"])
        assert r["period_two_bins"] >= 0
    # a store from before the positions were kept says so
    old = PhaseMapResult(t.drop(columns=["kink_positions_d"]), result.params)
    with pytest.raises(ValueError, match="kink_positions_d"):
        old.kinks()


def test_phase_map_reports_both_f2_signals(finished):
    _, _, result = finished
    t = result.table
    assert t["standing_f2"].isin([True, False]).all() and "ev_standing_swap" in t
    s = result.summary()
    both = s["f2_signals"]
    assert set(both) >= {"spectral", "standing", "gamma1_prime", "standing_end_minus_gamma1_prime"}
    assert both["standing"]["gammas"] == [1.5, 2.5]
    assert both["spectral"]["share"] == [float(v) for v in t.sort_values("gamma")["f2_waves"]]
    # a store from before the detector: no standing column, no f2_signals, nothing else changed
    old = PhaseMapResult(t.drop(columns=[c for c in t if "standing" in c]), result.params)
    so = old.summary()
    assert "f2_signals" not in so and "standing_f2" not in so["phenomena"]
    assert so["phenomena"]["f2_waves"] == s["phenomena"]["f2_waves"]
    # re-derived from the stored series: the same flags and evidence as recorded
    again = old.with_standing_waves()
    assert list(again.table["standing_f2"]) == list(t["standing_f2"])
    pd.testing.assert_series_equal(again.table["ev_standing_swap"], t["ev_standing_swap"])
    assert again.summary()["f2_signals"] == both


def test_phase_map_resumes_without_rerunning(finished):
    study, store, result = finished
    reruns_nothing(finished)      # read back from the store: each run's cost is the first run's
    bigger = PhaseMap(tiny_bed(), gammas=[1.5], seeds=(0,), cycles=12, transient=4)
    part = bigger.run(store, workers=1, threads=1, progress=False)
    assert part.table["seconds"].iloc[0] == result.table["seconds"].iloc[0]


def test_phase_map_save_load_and_plot(finished, tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    _, _, result = finished
    path = result.save(tmp_path / "pm.json")
    back = PhaseMapResult.load(path)
    assert back.params == result.params
    assert back.summary() == result.summary()
    ax = result.plot()
    assert ax is not None
    plt.close("all")
    (tmp_path / "other.json").write_text('{"kind": "convection"}')
    with pytest.raises(ValueError, match="phase_map"):
        PhaseMapResult.load(tmp_path / "other.json")


@pytest.mark.parametrize("kw, match", [
    (dict(gammas=[]), "gammas"), (dict(gammas=[-1.0]), "gammas"), (dict(seeds=()), "seeds"),
    (dict(seeds=(-1,)), "seeds"), (dict(cycles=1), "cycles"), (dict(cycles=12, transient=5), "transient"),
    (dict(samples_per_cycle=10), "samples_per_cycle"),
])
def test_phase_map_bad_input(kw, match):
    study_refuses(PhaseMap, tiny_bed(), dict(gammas=[2.0], seeds=(0,), cycles=12, transient=4), kw, match)
    with pytest.raises(TypeError, match="scene"):
        PhaseMap("table_3_1", gammas=[2.0])
    with pytest.raises(ValueError, match="hopper"):
        PhaseMap(dem.Scene.preset("table_8_1"), gammas=[2.0])
    with pytest.raises(TypeError, match="store"):
        PhaseMap(tiny_bed(), gammas=[2.0], cycles=12, transient=4).plan(store=5)


# ---------------------------------------------------------------- flights against the map
def shallow():
    return dem.Scene.preset("table_4_1", n_particles=30, width=10e-3, settle_time=0.02)


@pytest.fixture(scope="module")
def flights_done(tmp_path_factory):
    from dem.studies import FlightsAgainstMap
    store = tmp_path_factory.mktemp("fl")
    study = FlightsAgainstMap(shallow(), gammas=[2.0, 3.0], seeds=(0,), cycles=4, transient=1,
                              samples_per_cycle=100)
    return run_once(study, store)


def test_flights_study_is_compare_with_a_store(flights_done):
    study, store, result = flights_done
    t = ok_table(result, 2)
    assert (store / "runs.parquet").is_file()
    s = result.summary()
    assert s["runs"] == 2 and s["failed"] == 0 and [r["gamma"] for r in s["by_gamma"]] == [2.0, 3.0]
    for row in s["by_gamma"]:
        assert row["map_kind"] and row["dem_n_flights"] >= 0
        assert row["map_flight_1"] is not None                  # the ball flies above Gamma 1
    # the same numbers as dem.compare's summary of the same runs
    from dem.analysis.compare import summarize
    pd.testing.assert_frame_equal(result.comparison().summary,
                                  summarize(t, [2.0, 3.0], restitution=0.0))
    e = study.estimate(workers=1, rate=1e7)
    assert e.runs == 2 and e.particle_steps > 0


def test_flights_study_resumes_saves_and_plots(flights_done, tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from dem.studies import FlightsResult
    result = resumes_and_saves(flights_done, tmp_path)
    assert isinstance(result, FlightsResult)
    assert result.plot() is not None
    plt.close("all")


@pytest.mark.parametrize("kw, match", [
    (dict(gammas=[]), "gammas"), (dict(seeds=()), "seeds"), (dict(cycles=0), "cycles"),
    (dict(transient=4), "transient"), (dict(restitution=1.5), "restitution"),
    (dict(threshold=0.0), "threshold"), (dict(min_flight=-1), "min_flight"),
    (dict(samples_per_cycle=0), "samples_per_cycle"),
])
def test_flights_study_bad_input(kw, match):
    from dem.studies import FlightsAgainstMap
    study_refuses(FlightsAgainstMap, shallow(),
                  dict(gammas=[2.0], seeds=(0,), cycles=4, transient=1), kw, match)


# ---------------------------------------------------------------- what every study shares
def test_collect_reads_back_the_finished_runs_of_a_plan(finished, tmp_path):
    """Study.collect: the result of the plan's runs already in the store, run nothing;
    runs of other plans in the same store are left out; an empty store is refused."""
    study, store, result = finished
    back = study.collect(store)
    pd.testing.assert_frame_equal(back.table, result.table)
    assert back.summary() == result.summary()
    part = PhaseMap(tiny_bed(), gammas=[2.5], seeds=(0,), cycles=12, transient=4).collect(store)
    assert list(part.table["gamma"]) == [2.5]
    with pytest.raises(ValueError, match="no finished run"):
        PhaseMap(tiny_bed(), gammas=[3.5], seeds=(0,), cycles=12, transient=4).collect(store)
    with pytest.raises(ValueError, match="no runs"):
        study.collect(tmp_path / "empty")


def test_every_study_is_registered_under_its_kind():
    """dem.studies.STUDIES (what ``dem study NAME`` runs): each class under its own
    kind, its result of the same kind, and a scene-first keyword-only constructor."""
    import inspect

    from dem.studies import STUDIES
    assert {"phase_map", "flights"} <= set(STUDIES)
    for kind, cls in STUDIES.items():
        assert cls.kind == kind and cls.result.kind == kind
        params = list(inspect.signature(cls.__init__).parameters.values())
        assert params[1].name == "scene"
        assert all(q.kind is q.KEYWORD_ONLY for q in params[2:]), kind


def test_a_moved_store_keeps_its_runs(finished, tmp_path):
    """The series paths are context, not identity (dem.studies.base.CONTEXT): a
    store copied elsewhere (a fresh clone of committed runs) is read back without
    rerunning, with the paths of its new place."""
    import shutil
    study, store, result = finished
    moved = tmp_path / "moved"
    shutil.copytree(store, moved)
    again = study.run(moved, workers=1, threads=1, progress=False)
    pd.testing.assert_series_equal(again.table["seconds"], result.table["seconds"])
    assert all(str(p).startswith(str(moved)) for p in again.table["series"])
    assert all(str(p).startswith(str(moved)) for p in study.collect(moved).table["series"])


def test_run_sweep_context_keys_are_not_identity(tmp_path):
    from dem.io.sweep import run_sweep
    pts = [{"x": 1.0, "out": "a"}, {"x": 2.0, "out": "b"}]
    first = run_sweep(_double, pts, tmp_path / "t.parquet", workers=1, context=("out",))
    moved = [{"x": 1.0, "out": "c"}, {"x": 2.0, "out": "d"}]
    again = run_sweep(_double, moved, tmp_path / "t.parquet", workers=1, context=("out",))
    assert list(again["out"]) == ["c", "d"] and list(again["y"]) == list(first["y"])
    assert list(again["point_key"]) == list(first["point_key"])
    with pytest.raises(TypeError, match="context"):
        run_sweep(_double, pts, None, workers=1, context="out")


def _double(x, out):
    import os
    return {"y": 2 * x, "pid": os.getpid()}


# --------------------------------------------------------------------------- committed stores
FIGURES = __import__("pathlib").Path(__file__).resolve().parents[2] / "figures"


def test_the_committed_deep_store_gives_back_deep_thresholds_json():
    """figures/data/deep (the rerun of 2026-12-25) read back through
    FlightsAgainstMap: every bed's 90 runs and the thresholds of
    figures/data/deep_thresholds.json to the digit (nothing is run); the store it
    replaced (deep_f9413bc, dem.compare's runs of b4151c3) reads back too."""
    import json

    import numpy as np

    from dem.analysis.measure import flight_thresholds, seed_thresholds
    from dem.studies import FlightsAgainstMap
    committed = json.loads((FIGURES / "data" / "deep_thresholds.json").read_text())["dem"]
    gammas = np.round(np.arange(1.2, 7.01, 0.2), 2)
    for key, (h, w) in {"10": (10, 40), "20": (20, 40), "40": (40, 40),
                        "20_w100": (20, 100)}.items():
        bed = dem.Scene.preset("table_3_1", width_d=w, h0_d=h)
        res = FlightsAgainstMap(bed, gammas=gammas).collect(FIGURES / "data" / "deep")
        assert len(res.table) == 90 and res.table["error"].isna().all()
        old = FlightsAgainstMap(bed, gammas=gammas).collect(FIGURES / "data" / "deep_f9413bc")
        assert len(old.table) == 90 and set(old.table.code_version) <= {"0.1.0+f9413bc",
                                                                         "0.1.0+cae2d67"}
        summ = res.comparison().summary
        clear = committed[key]["clear_doubling"]["alternation_level"]
        got = {**flight_thresholds(summ, res.table), "seeds": seed_thresholds(res.table),
               "clear_doubling": {
                   "alternation_level": clear,
                   "gamma_prime": flight_thresholds(summ, res.table,
                                                    alternation_level=clear)["gamma_prime"],
                   "seeds": seed_thresholds(res.table, alternation_level=clear)}}
        assert json.loads(json.dumps(got)) == committed[key]


def test_the_committed_phase_map_store_gives_back_the_three_seed_kinks():
    """figures/data/waves/phase_map read back through PhaseMap: the kinks of every
    fig 3.8 run as figures/fig_dem_waves_three_seed.json lists them."""
    import json
    committed = json.loads((FIGURES / "fig_dem_waves_three_seed.json").read_text())["kinks"]
    bed = dem.Scene.preset("table_3_1", width_d=100, h0_d=20)
    study = PhaseMap(bed, gammas=[round(0.2 * i, 1) for i in range(36)], seeds=(0, 1, 2))
    res = study.collect(FIGURES / "data" / "waves" / "phase_map")
    assert len(res.ok) == 108
    assert res.kinks() == committed
    assert sum(k["n"] > 0 for k in committed) == 8


def test_phase_map_derives_the_f4_waves_from_its_stored_series(finished):
    _, _, result = finished
    assert "f4_signals" not in result.summary()          # not recorded by the run itself
    again = result.with_harmonic_waves()
    t = again.table
    assert t["harmonic_f4"].isin([True, False]).all() and t["harmonic_f2"].isin([True, False]).all()
    assert {"harmonic_f4_n_peaks", "harmonic_f4_swap", "harmonic_f4_wavelength_d"} <= set(t)
    s = again.summary()["f4_signals"]
    assert s["standing"]["gammas"] == [1.5, 2.5]
    assert s["standing"]["share"] == [float(v) for v in t.sort_values("gamma")["harmonic_f4"]]
    # the recorded columns are untouched, and a run without its series file gets None
    pd.testing.assert_frame_equal(t[result.table.columns], result.table)
    gone = type(result)(result.table.assign(series="/nonexistent/x.nc"), result.params)
    assert gone.with_harmonic_waves().table["harmonic_f4"].isna().all()
