"""DEM against the map: short deep-bed runs, the drop test, and the sweep
runner (local processes and a dask LocalCluster)."""

import numpy as np
import pandas as pd
import pytest

import dem
from dem.analysis.compare import SUMMARY_COLUMNS, run_kinds, summarize

DEEP = dict(n_particles=800, width=40e-3)   # Table 3.1 bed, h0/d = 20, narrowed to W/d = 40


def test_deep_bed_period_one_at_gamma_2():
    m = dem.measure_flights(dem.Scene.preset("table_3_1", gamma=2.0, **DEEP), cycles=16)
    assert m["kind"] == "period-1"
    # shorter than the inelastic ball's 0.741 T (the bed dilates and its impact lasts)
    assert 0.45 < m["flight_times"][0] < 0.75


def test_deep_bed_period_two_at_gamma_4_2():
    m = dem.measure_flights(dem.Scene.preset("table_3_1", gamma=4.2, **DEEP), cycles=16)
    assert m["kind"] == "period-2"
    short, long = m["flight_times"]
    assert short < 1.0 < long + 0.05 and long - short > 0.15


def test_drop_test_gives_a_low_effective_restitution():
    r = dem.effective_restitution(dem.Scene.preset("table_4_1"))
    assert r["v_before"] < 0 < r["v_after"]
    assert 0.0 < r["e_eff"] < 0.8   # far below the particles' e = 0.8


def test_a_dilated_bed_dissipates_more_when_dropped():
    """Layers arriving one after another lose more than a compact bed that
    rebounds as one elastic block (seed-averaged, 10 % dilation)."""
    sc = dem.Scene.preset("table_4_1")
    compact = [dem.effective_restitution(sc.replace(seed=s))["e_eff"] for s in (0, 1)]
    loose = [dem.effective_restitution(sc.replace(seed=s), dilation=0.1)["e_eff"] for s in (0, 1)]
    assert np.mean(loose) < 0.6 * np.mean(compact)
    with pytest.raises(ValueError, match="dilation"):
        dem.effective_restitution(sc, dilation=-0.1)


def _toy(gamma, seed):
    if gamma < 0:
        raise ValueError("gamma must be >= 0")
    return {"twice": 2 * gamma + seed}


def test_sweep_local_restart_and_failures(tmp_path):
    path = tmp_path / "sweep.parquet"
    pts = dem.grid(gamma=[1.0, -1.0, 2.0], seed=[0, 1])
    df = dem.run_sweep(_toy, pts, path, workers=2)
    assert len(df) == 6
    bad = df[df.error.notna()]
    assert len(bad) == 2 and bad.error.str.contains("gamma must be").all()
    good = df[df.error.isna()].sort_values(["gamma", "seed"])
    assert list(good.twice) == [2.0, 3.0, 4.0, 5.0]
    assert good.code_version.str.startswith(dem.__version__).all()
    # restart: finished points are skipped, failed ones retried
    back = pd.read_parquet(path)
    assert len(back) == 6
    df2 = dem.run_sweep(_toy, pts, path, workers=1)
    assert len(df2) == 6 and (df2.error.notna().sum() == 2)
    # another sweep sharing the file: only its own points come back, all stay in the file
    other = dem.run_sweep(_toy, dem.grid(gamma=[3.0], seed=[0]), path, workers=1)
    assert list(other.twice) == [6.0]
    assert len(pd.read_parquet(path)) == 7   # the first sweep's 6 rows (errors too) + the new one


def test_sweep_on_a_dask_local_cluster(tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        sc = dem.Scene.preset("table_4_1", n_particles=30, width=10e-3, settle_time=0.05)
        out = dem.compare(sc, [2.0], seeds=[0, 1], cycles=4, transient_cycles=1,
                          samples_per_cycle=100, client=client, path=tmp_path / "c.parquet")
    assert isinstance(out, dem.Comparison)
    summ = out.summary
    assert list(summ.columns) == list(SUMMARY_COLUMNS) and not summ.attrs
    assert summ.n_seeds.iloc[0] == 2 and summ.n_failed.iloc[0] == 0
    assert summ.map_flight_1.iloc[0] == pytest.approx(0.7415, abs=1e-3)
    raw = out.flights
    assert set(raw.seed) == {0, 1} and raw.error.isna().all()
    assert summ.dem_kind.iloc[0] in set(run_kinds(raw).kind)
    # the summary is rebuilt from the stored runs alone
    pd.testing.assert_frame_equal(summarize(raw), summ)
    text = repr(out)
    assert text.startswith("Comparison of 1 Gamma x 2 seeds (2 DEM runs, 0 failed)")
    assert "[scene]" not in text and "dem_kind" in text


SMALL = dict(n_particles=30, width=10e-3, settle_time=0.02)


@pytest.mark.parametrize("kwargs, exc, name", [
    ({"gammas": [float("nan")]}, ValueError, "gammas"), ({"gammas": [-2.0]}, ValueError, "gammas"),
    ({"gammas": ["x"]}, ValueError, "gammas"), ({"gammas": "2.0"}, ValueError, "gammas"),
    ({"gammas": []}, ValueError, "gammas"), ({"seeds": 5}, ValueError, "seeds"),
    ({"seeds": (-1,)}, ValueError, "seeds"), ({"seeds": ()}, ValueError, "seeds"),
    ({"restitution": 2.0}, ValueError, "restitution"), ({"cycles": 0}, ValueError, "cycles"),
    ({"transient_cycles": 5}, ValueError, "transient_cycles"),
    ({"samples_per_cycle": 0}, ValueError, "samples_per_cycle"),
    ({"scene": "table_4_1"}, TypeError, "scene"), ({"workers": 0}, ValueError, "workers")])
def test_compare_refuses_bad_input_before_any_run(kwargs, exc, name):
    args = dict(scene=dem.Scene.preset("table_4_1", **SMALL), gammas=[2.0], seeds=(0,),
                cycles=1, transient_cycles=0, samples_per_cycle=20, workers=1) | kwargs
    with pytest.raises(exc, match=name):
        dem.compare(**args)


def test_compare_raises_when_every_run_failed(tmp_path):
    with pytest.warns(RuntimeWarning, match="stability limit"):
        sc = dem.Scene.preset("table_4_1", dt_policy="warn", dt=1e-4, **SMALL)  # blows up at once
    with pytest.raises(RuntimeError, match="every DEM run of compare"):
        dem.compare(sc, [2.0], seeds=(0,), cycles=1, transient_cycles=0, samples_per_cycle=20,
                    workers=1, path=tmp_path / "f.parquet")
    assert pd.read_parquet(tmp_path / "f.parquet").error.str.contains("SimulationError").all()
    with pytest.raises(NotImplementedError, match="hopper"):
        dem.compare(dem.Scene.preset("table_8_1"), [2.0], seeds=(0,))


def test_drop_test_and_rest_height_check_their_input_first():
    sc = dem.Scene.preset("table_4_1", **SMALL)
    for kwargs, name in (({"samples": 0}, "samples"), ({"samples": -3}, "samples"),
                         ({"samples": 2.5}, "samples"), ({"drop_height": 0.0}, "drop_height"),
                         ({"dilation": float("nan")}, "dilation")):
        with pytest.raises(ValueError, match=name):
            dem.effective_restitution(sc, **kwargs)
    with pytest.raises(ValueError, match="settle_time"):
        dem.rest_height(sc, settle_time=-1.0)
    with pytest.raises(TypeError, match="scene"):
        dem.rest_height("table_4_1")
    # settle_time=0.0 means no settling, not the scene's own settle time
    assert dem.rest_height(sc, settle_time=0.0) == pytest.approx(
        dem.rest_height(sc.replace(settle_time=0.0)))
    assert dem.rest_height(sc, settle_time=0.0) != pytest.approx(dem.rest_height(sc))


def test_summary_gives_a_flight_time_for_an_irregular_bed():
    """The new-user trial's bed: one 0.065 T re-bounce among 14 flights of about
    0.69 T is 'irregular' (no distinct flight times), yet the summary reports its
    mean and median flight and their spread (issue 26.4)."""
    rng = np.random.default_rng(0)
    flights = list(0.69 + 0.005 * rng.standard_normal(14))
    flights.insert(6, 0.065)
    takeoffs = list(np.arange(len(flights)) + 0.1)
    runs = pd.DataFrame([{
        "gamma": 2.5, "seed": 0, "kind": "irregular", "flights_per_repeat": None,
        "n_flight_times": 0, "all_flights": flights, "all_takeoffs": takeoffs,
        "alternation": float("nan"), "flight_1": float("nan"), "flight_2": float("nan"),
        "cycle_spread": 0.1, "error": None}])
    row = summarize(runs, restitution=0.0).iloc[0]
    assert row["dem_kind"] == "irregular" and np.isnan(row["dem_flight_1"])
    f = np.array(flights)
    assert row["dem_mean_flight"] == pytest.approx(f.mean())
    assert row["dem_median_flight"] == pytest.approx(np.median(f))
    assert abs(row["dem_median_flight"] - 0.69) < 0.01            # the typical flight
    assert row["dem_flight_std"] == pytest.approx(f.std(ddof=1))
    assert row["dem_n_flights"] == 15
    # a bed that never flies has no flight time, stated as NaN with zero flights
    still = runs.assign(all_flights=[[]], all_takeoffs=[[]], kind="no flight")
    r0 = summarize(still).iloc[0]
    assert r0["dem_n_flights"] == 0 and np.isnan(r0["dem_mean_flight"])


# ---- sweep_shift: what moved between two sweeps (issue 30, make figures-dem rerun)
def _sweep(shift_1=0.0, seeds=3, scatter=0.01, gammas=(2.0, 3.0), rng=0):
    """Synthetic flights tables: seed s at Gamma g flies 0.5 + 0.1 g (+ shift_1 at
    Gamma 3) with a known seed scatter; 16 cycles after the transient."""
    r = np.random.default_rng(rng)
    rows = []
    for g in gammas:
        for s in range(seeds):
            f1 = 0.5 + 0.1 * g + (shift_1 if g == 3.0 else 0.0) + scatter * r.standard_normal()
            rows.append({"gamma": g, "seed": s, "cycles": 20.0, "transient_cycles": 4.0,
                         "all_flights": [f1] * 16, "n_flight_times": 1, "flight_1": f1,
                         "flight_2": np.nan, "mean_flight": f1, "cycle_spread": 0.0,
                         "alternation": 0.0, "error": None})
    return pd.DataFrame(rows)


def test_sweep_shift_finds_a_known_move_and_nothing_else():
    from dem.analysis.compare import sweep_shift
    before, after = _sweep(rng=1), _sweep(shift_1=0.1, rng=2)
    t = sweep_shift(before, after).set_index("gamma")
    # the shift at Gamma 3 is 0.1 against a standard error of about 0.01 * sqrt(2/3)
    assert t.loc[3.0, "flight_1_shift"] == pytest.approx(0.1, abs=0.03)
    assert t.loc[3.0, "flight_1_z"] > 5 and t.loc[3.0, "mean_flight_z"] > 5
    assert t.loc[3.0, "flight_1_p"] < 0.01 and t.loc[3.0, "moved"]
    # with these draws Gamma 2 has |z| 2.7 by chance, which 3 seeds a side do not
    # resolve (Welch's p above 0.05): not moved
    assert abs(t.loc[2.0, "flight_1_z"]) > 2 and t.loc[2.0, "flight_1_p"] > 0.05
    assert not t.loc[2.0, "moved"]
    # the same draws on both sides move nothing
    same = sweep_shift(before, _sweep(shift_1=0.1, rng=1)).set_index("gamma")
    assert same.loc[2.0, "flight_1_shift"] == 0 and not same.loc[2.0, "moved"]
    assert same.loc[3.0, "flight_1_shift"] == pytest.approx(0.1) and same.loc[3.0, "moved"]
    # the z of a shift is the shift over the quadrature of the two seed errors
    b3 = before[before.gamma == 3.0].flight_1
    a3 = after[after.gamma == 3.0].flight_1
    se = np.sqrt(b3.var(ddof=1) / 3 + a3.var(ddof=1) / 3)
    assert t.loc[3.0, "flight_1_z"] == pytest.approx((a3.mean() - b3.mean()) / se)
    # quantities a sweep does not give are NaN, never a zero shift
    assert np.isnan(t.loc[3.0, "flight_2_shift"]) and np.isnan(t.loc[3.0, "flight_2_z"])
    assert t.loc[3.0, "flights_per_cycle_before"] == pytest.approx(1.0)
    assert t.loc[3.0, "kind_before"] == t.loc[3.0, "kind_after"] == "period-1"


def test_sweep_shift_reads_only_common_gammas_and_successful_runs():
    from dem.analysis.compare import sweep_shift
    before = _sweep(gammas=(2.0, 3.0, 4.0))
    after = _sweep(gammas=(3.0, 4.0, 5.0))
    after.loc[after.index[-1], "error"] = "blew up"     # one failed run at Gamma 5
    t = sweep_shift(before, after)
    assert list(t.gamma) == [3.0, 4.0]
    after.loc[after.gamma == 4.0, "error"] = "blew up"
    t = sweep_shift(before, after)
    assert list(t.gamma) == [3.0]
    assert (t.n_before == 3).all() and (t.n_after == 3).all()


def test_plot_sweep_shift_marks_the_moved_points():
    import matplotlib
    matplotlib.use("Agg")
    from dem.analysis.compare import sweep_shift
    from dem.plot import plot_sweep_shift
    t = sweep_shift(_sweep(rng=1), _sweep(shift_1=0.1, rng=2))
    ax = plot_sweep_shift(t, quantity="flight_1")
    twin = [a for a in ax.figure.axes if a is not ax][0]
    red = [ln for ln in twin.lines if ln.get_label() == "p < 0.05"][0]
    assert list(red.get_xdata()) == [3.0]


def test_flights_result_shift_from_counts_moves_against_chance():
    from dem.studies.flights import FlightsResult
    before = FlightsResult(_sweep(rng=1), {"gammas": [2.0, 3.0]})
    after = FlightsResult(_sweep(shift_1=0.1, rng=1), {"gammas": [2.0, 3.0]})
    d = after.shift_from(before)
    # mean_flight and flight_1 at Gamma 3 move; alternation and the rate do not scatter (no test)
    assert d["by_quantity"]["flight_1"] == {"tests": 2, "below_alpha": 1, "gammas": [3.0]}
    assert d["by_quantity"]["mean_flight"]["gammas"] == [3.0]
    assert d["by_quantity"]["alternation"]["tests"] == 0
    assert d["tests"] == 4 and d["below_alpha"] == 2
    assert d["expected_by_chance"] == pytest.approx(0.2) and d["kind_changed"] == []
    assert d["thresholds"]["before"]["gamma_prime"] is None     # no alternation anywhere
    with pytest.raises(TypeError, match="before"):
        after.shift_from(before.table)


def _bed(gammas, kinds, alternation, rates, cycles=20.0, transient=4.0):
    """A synthetic deep-bed sweep: per Gamma one run per seed (2 seeds) with
    ``rate`` flights per cycle, and a summary with the given kinds and alternation."""
    runs = pd.DataFrame([{"gamma": g, "seed": s, "cycles": cycles, "transient_cycles": transient,
                          "all_flights": [0.7] * int(round(r * (cycles - transient))), "error": None}
                         for g, r in zip(gammas, rates) for s in range(2)])
    summ = pd.DataFrame({"gamma": gammas, "dem_kind": kinds, "dem_alternation": alternation})
    return runs, summ


def test_plot_flight_kinds_marks_kinds_doubling_and_long_flights():
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.colors import to_rgba
    from dem.plot import KIND_COLORS, plot_flight_kinds
    g = [3.0, 4.0, 5.0]
    beds = {10: _bed(g, ["period-1", "period-2", "irregular"], [0.0, 0.3, 0.05], [1.0, 1.0, 0.5]),
            40: _bed(g, ["period-1", "period-1", "period-2"], [0.0, 0.05, 0.2], [1.0, 1.0, 1.0])}
    ax = plot_flight_kinds(beds)
    squares = {(tuple(c.get_offsets()[0]), tuple(c.get_facecolor()[0])) for c in ax.collections
               if len(c.get_offsets()) == 1 and c.get_sizes()[0] == 60}
    want = {((gg, h), to_rgba(KIND_COLORS[k])) for h, (_, s) in beds.items()
            for gg, k in zip(s.gamma, s.dem_kind)}
    assert squares == want
    rings = np.concatenate([c.get_offsets() for c in ax.collections if c.get_sizes()[0] == 110])
    assert sorted(map(tuple, rings)) == [(4.0, 10.0), (5.0, 40.0)]     # alternation > 0.1 T
    slow = np.concatenate([c.get_offsets() for c in ax.collections if c.get_sizes()[0] == 14])
    assert [tuple(x) for x in slow] == [(5.0, 10.0)]                  # < 0.75 flights a cycle
    assert list(ax.get_yticks()) == [10, 40]
    labels = ax.get_legend_handles_labels()[1]
    assert "period-3" not in labels and "irregular (no repeat within 0.05 T)" in labels
    with pytest.raises(ValueError, match="keys must be the depths"):
        plot_flight_kinds({"deep": beds[10]})


def test_plot_threshold_signals_draws_each_beds_signals():
    import matplotlib
    matplotlib.use("Agg")
    from dem.analysis.measure import flights_per_cycle
    from dem.plot import plot_threshold_signals
    g = [3.0, 4.0, 5.0]
    beds = {"h0/d=10": _bed(g, ["period-1"] * 3, [0.0, 0.3, 0.05], [1.0, 1.0, 0.5]),
            "h0/d=20, W/d=100": _bed(g, ["period-1"] * 3, [0.0, 0.05, 0.2], [1.0, 0.875, 0.625])}
    a1, a2 = plot_threshold_signals(beds, alternation_level=0.2, rate_level=0.6)
    for (lab, (runs, s)), la, lr in zip(beds.items(), a1.lines, a2.lines):
        assert la.get_label() == lab and list(la.get_ydata()) == list(s.dem_alternation)
        assert list(lr.get_ydata()) == list(flights_per_cycle(runs).to_numpy())
    assert a1.lines[1].get_color() == "k" and a1.lines[0].get_color() != "k"
    assert a1.lines[-1].get_ydata()[0] == 0.2 and a2.lines[-1].get_ydata()[0] == 0.6
    with pytest.raises(ValueError, match="given together"):
        plot_threshold_signals(beds, a1, None)
