"""dem.studies.Convection (issue 26, thesis ch. 5): the plan and its cost, two
tiny beds run into a store (walls and periodic sides, wall forces by phase),
the table, the series kept per run, the summary beside the thesis, resume
without rerunning, collect, save/load, plot and bad input; the trends and
verdicts (dem.analysis.trends) on tables with known answers."""
from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

import dem
from dem.analysis import convection_thesis as ct
from dem.analysis.trends import seed_mean, slope, verdict
from dem.studies import Convection, ConvectionResult
from dem.studies.convection import bed_scene, read_run_series


def tiny():
    return dem.Scene.preset("table_5_2", settle_time=0.1)


RUN = dict(widths=[10], depths=[6], cycles=10, transient=2, block_cycles=2,
           samples_per_cycle=100, record="forces")


def test_plan_is_the_product_of_the_swept_values_and_sizes_beds_by_preset():
    study = Convection(tiny(), sweep="width", widths=[10, 14], depths=[5, 6], cycles=10,
                       transient=2, block_cycles=2)
    plan = study.plan()
    assert len(plan) == 4
    assert [(p["h0_d"], p["width_d"]) for p in plan.points] == [(5, 10), (5, 14), (6, 10), (6, 14)]
    assert all("series" not in p for p in plan.points)              # no store, no files
    assert [sc.n_particles for sc in plan.scenes] == [50, 70, 60, 84]   # N = (W/d)(h0/d)
    sc = plan.scenes[3]
    assert sc.width == pytest.approx(14 * sc.d_mean) and sc.e_pp == 0.8 and sc.mu_pw == 1.0
    e = study.estimate(workers=1, rate=1e7)
    assert e.runs == 4 and e.particle_steps == pytest.approx(
        sum(s.n_particles * dem.studies.base.steps_of(s, 10, 20) for s in plan.scenes))
    # the swept values default to the scene's own; e sets e_pp = e_pw
    one = Convection(tiny(), restitution=[0.5]).points()[0]
    assert (one["width_d"], one["h0_d"], one["gamma"], one["e"]) == (50, 20, 1.6, 0.5)
    b = bed_scene(tiny(), width_d=10, h0_d=6, gamma=1.2, gamma_h=0.0, frequency=25.0,
                  mu_pw=0.3, e=0.5, lateral="periodic", seed=2)
    assert (b.gamma, b.frequency, b.mu_pw, b.e_pp, b.e_pw, b.lateral, b.seed, b.settle_time) == \
        (1.2, 25.0, 0.3, 0.5, 0.5, "periodic", 2, 0.1)       # the scene's own settle_time kept


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    store = tmp_path_factory.mktemp("ch5")
    forces = Convection(tiny(), sweep="forces", **RUN)
    periodic = Convection(tiny(), sweep="periodic", laterals=["walls", "periodic"], **RUN)
    a = forces.run(store, workers=1, threads=1, progress=False)
    b = periodic.run(store, workers=1, threads=1, progress=False)    # walls: forces' run
    return dict(store=store, forces=forces, periodic=periodic, a=a, b=b)


def test_runs_record_the_chapter_5_scalars_and_their_series(finished):
    a, b = finished["a"], finished["b"]
    assert len(a.table) == 1 and len(b.table) == 2 and b.table["error"].isna().all()
    assert b.table["point_key"].iloc[0] == a.table["point_key"].iloc[0]     # shared, run once
    w, p = b.ok.iloc[0], b.ok.iloc[1]
    assert (w.lateral, p.lateral) == ("walls", "periodic") and w.n_particles == 60
    # frictional walls carry particles down, significantly; periodic sides give zero within
    # their (large, on this 60-disc 8-cycle bed) block error (thesis ch. 3.2)
    assert w.dy_w_d < 0 and w.dy_w_d < -3 * w.dy_w_err_d
    assert abs(p.dy_w_d) < 3 * p.dy_w_err_d + 0.005
    assert w.impulse_total_cycle == pytest.approx(1.0, abs=0.1)      # momentum balance
    assert w.impulse_walls_flight < 0                                 # the asymmetric drag
    assert int(w.n_cycles) == 8 and int(w.n_blocks) == 4 and w.trustworthy
    assert {"fit_cosh_v_c_d", "fit_bessel_x_c_err_d", "found_left", "w_jd_right",
            "mound_d", "tilt_d"} <= set(b.table.columns)
    files = sorted((finished["store"] / "series").glob("*.nc"))
    assert len(files) == 2 and set(b.table["series"]) == {str(f) for f in files}
    back = read_run_series(w.series)
    assert set(back) == {"ltv", "blocks", "surface", "snapshot", "forces", "phase"}
    assert b.part(w, "ltv").attrs["kind"] == "long_term_velocity"
    assert b.part(w, "blocks").sizes["block"] == 4
    assert b.part(w, "snapshot")["pos"].shape == (60, 2)
    forces = b.part(w, "forces")
    assert len(forces) == 50 and forces.in_flight.dtype == bool and forces.in_flight.any()
    assert b.part(w, "phase").sizes["phase"] == 6
    # thresholds re-applied on the stored fields, without rerunning: the same h as the run's
    cells = dem.convection.convection_cells(b.part(w, "ltv"), blocks=b.part(w, "blocks"))
    f = cells[cells.found]
    assert float((f.h / w.d_mean).mean()) == pytest.approx(w.h_d)


def test_summary_gives_the_sweeps_numbers_beside_the_thesis(finished):
    s = finished["a"].summary()
    assert s["sweep"] == "forces" and s["runs"] == 1 and s["failed"] == 0 and s["planned"] == 1
    items = pd.DataFrame(s["numbers"])
    assert set(items["item"]) == {"figs 5.14-5.15", "fig 5.16", "fig 5.17"}
    assert set(items.verdict) <= {"agrees", "disagrees", "not resolved", "not measured", ""}
    f516 = items[items["item"] == "fig 5.16"]
    assert "not measured" not in set(f516.verdict)      # from the engine's collision counts
    assert f516[f516.quantity.str.contains("rising")]["dem"].iloc[0] > 0
    bal = items[items.quantity.str.contains("momentum balance")].iloc[0]
    assert bal.verdict == "agrees" and bal.thesis.startswith("1")
    json.dumps(s)                                        # plain JSON, no NaN
    assert not any(isinstance(v, float) and math.isnan(v) for it in s["numbers"]
                   for v in it.values())
    p = pd.DataFrame(finished["b"].summary()["numbers"])
    assert list(p.quantity) == ["w j_d, walls", "Delta y_w, walls", "w j_d, periodic",
                                "Delta y_w, periodic"]
    assert p.verdict.iloc[1] == "agrees" and p.verdict.iloc[3] == "agrees"


def test_a_second_run_reads_the_store_back_and_collect_runs_nothing(finished, tmp_path):
    store, a, b = finished["store"], finished["a"], finished["b"]
    again = finished["periodic"].run(store, workers=1, threads=1, progress=False)
    pd.testing.assert_series_equal(again.table["run_seconds"], b.table["run_seconds"])
    got = finished["forces"].collect(store)
    assert list(got.table["run_seconds"]) == list(a.table["run_seconds"])
    # a study of points not run: collect leaves them out, and runs nothing
    more = Convection(tiny(), sweep="periodic", laterals=["walls", "periodic"], seeds=[0, 7], **RUN)
    part = more.collect(store)
    assert len(part.table) == 2 and part.summary()["planned"] == 4
    with pytest.raises(ValueError, match="store"):
        more.collect(tmp_path)


def test_save_load_and_plot(finished, tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    a, b = finished["a"], finished["b"]
    back = ConvectionResult.load(a.save(tmp_path / "c.json"))
    assert back.summary()["numbers"] == a.summary()["numbers"]
    with pytest.raises(ValueError, match="convection"):
        dem.studies.PhaseMapResult.load(tmp_path / "c.json")
    for res, q in ((a, None), (b, None), (b, "dy_w_d")):
        ax = res.plot(quantity=q)
        assert isinstance(ax, matplotlib.axes.Axes) and ax.has_data()
        plt.close(ax.figure)
    for fig in (dem.plot.convection.figure_forces(a), dem.plot.convection.figure_phase_velocity(a),
                dem.plot.convection.figure_cells(b)):
        assert fig is not None
        plt.close(fig)
    with pytest.raises(ValueError, match="quantity"):
        a.plot(quantity="speed")
    with pytest.raises(TypeError, match="ax"):
        a.plot(ax="axes")
    both = ConvectionResult.combine([b, finished["periodic"].collect(finished["store"])])
    assert len(both.table) == 2                        # shared runs once
    with pytest.raises(ValueError, match="sweep"):
        ConvectionResult.combine([a, b])


# --------------------------------------------------------------------------- known answers
def _table(**cols):
    n = len(next(iter(cols.values())))
    base = dict(seed=[0] * n, n_cycles=[40] * n, lateral=["walls"] * n, preset=["table_5_2"] * n,
                d_mean=[1e-3] * n, gamma=[1.6] * n, frequency=[20.0] * n, width_d=[50] * n,
                h0_d=[20] * n, mu_pw=[1.0] * n, e=[0.8] * n, gamma_h=[0.0] * n)
    base.update(cols)
    return pd.DataFrame(base)


def test_trend_numbers_recover_known_slopes_and_verdicts():
    W = np.array([20.0, 30.0, 50.0, 75.0, 100.0] * 2)
    h0 = np.array([10.0] * 5 + [30.0] * 5)
    w = np.where(h0 / W < 0.2, 4.0, 0.2 * W)             # constant when shallow, ~W when deep
    t = _table(width_d=W, h0_d=h0, w_d=w, w_d_err=np.full(10, 0.1))
    res = ConvectionResult(t, {"sweep": "width", "scene_name": "table_5_2"})
    nums = {n["quantity"]: n for n in res.numbers()}
    deep = nums["slope dw/dW, h0/W > 0.2"]
    assert deep["dem"] == pytest.approx(0.2) and deep["verdict"] == "agrees"
    assert nums["slope dw/dW, h0/W < 0.2"]["verdict"] == "agrees"          # ~0
    assert not any(q.startswith("slope dh/dW") for q in nums)   # no h in this table
    # ch. 5.2: h independent of W, flat within 2 errors, per depth and over the depths
    flat = {n["quantity"]: n for n in ConvectionResult(
        t.assign(h_d=0.7 * h0, h_d_err=0.2), {"sweep": "width", "scene_name": "table_5_2"}
    ).numbers()}
    both = flat["slope dh/dW, weighted mean over the depths"]
    assert both["dem"] == pytest.approx(0.0, abs=1e-9) and both["verdict"] == "agrees"
    assert flat["slope dh/dW (h0/d = 10)"]["verdict"] == "agrees"
    tilted = {n["quantity"]: n for n in ConvectionResult(
        t.assign(h_d=0.7 * h0 + 0.05 * W, h_d_err=0.2),
        {"sweep": "width", "scene_name": "table_5_2"}).numbers()}
    both = tilted["slope dh/dW, weighted mean over the depths"]
    assert both["dem"] == pytest.approx(0.05) and both["verdict"] == "disagrees"
    mu = _table(mu_pw=[0.1, 0.3, 0.5, 1.0], w_jd=[0.0, 2.0, 4.0, 9.0], w_jd_err=[0.2] * 4)
    nums = ConvectionResult(mu, {"sweep": "wall_friction", "scene_name": "table_5_2"}).numbers()
    assert [n["verdict"] for n in nums] == ["agrees", "agrees", "agrees"]
    assert nums[0]["dem"] == pytest.approx(10.0, rel=0.05)
    # not a thesis bed: the numbers without the thesis's column or verdicts
    other = ConvectionResult(mu, {"sweep": "wall_friction", "scene_name": "custom"}).numbers()
    assert all(n["thesis"] == "" and n["verdict"] == "" for n in other)
    tr = ConvectionResult(mu.assign(h_d=1.0, h_d_err=0.1, w_d=1.0, w_d_err=0.1, dy_w_d=-0.01,
                                    dy_w_err_d=0.001), {"sweep": "wall_friction"}).trends()
    assert tr["mu_pw"]["w_jd"]["slope"] == pytest.approx(10.0, rel=0.05)
    assert tr["mu_pw"]["h_d"]["slope"] == pytest.approx(0.0, abs=1e-9)


def test_onset_is_read_between_the_last_still_and_the_first_convecting_gamma():
    g = [0.8, 0.9, 1.0, 1.1, 1.2]
    t = _table(gamma=g, dy_w_d=[0.0, 0.0005, -0.02, -0.03, -0.05], dy_w_err_d=[0.002] * 5)
    assert ct.onset_gamma(t) == (0.9, 1.0)
    nums = ConvectionResult(t, {"sweep": "onset", "scene_name": "table_5_2"}).numbers()
    on = nums[-1]
    assert on["quantity"].startswith("onset Gamma") and on["dem"] == pytest.approx(0.95)
    assert on["uncertainty"] == pytest.approx(0.05) and on["verdict"] == "agrees"
    assert ct.onset_gamma(t.assign(dy_w_d=-0.05)) is None               # convecting everywhere


def test_slope_verdict_and_seed_mean():
    x = np.arange(6.0)
    s, e = slope(x, 2 * x + 1)
    assert s == pytest.approx(2.0) and e == pytest.approx(0.0, abs=1e-12)
    rng = np.random.default_rng(0)
    y = 0.5 * x + rng.normal(0, 0.1, 6)
    s, e = slope(x, y, np.full(6, 1e-4))                 # errors far below the scatter
    assert abs(s - 0.5) < 4 * e and e > 0.01
    assert all(math.isnan(v) for v in slope([1.0], [2.0]))
    assert verdict(-1.0, 0.1, "<0") == "agrees" and verdict(1.0, 0.1, "<0") == "disagrees"
    assert verdict(0.1, 0.1, ">0") == "not resolved" and verdict(0.01, 0.001, "~0", 0.02) == "agrees"
    assert verdict(math.nan, 0.1, ">0") == "not resolved"
    with pytest.raises(ValueError, match="expect"):
        verdict(1.0, 0.1, "positive")
    with pytest.raises(ValueError, match="x and y"):
        slope([1.0, 2.0], [1.0])
    t = pd.DataFrame({"gamma": [1.0, 1.0, 2.0], "seed": [0, 1, 0], "v": [1.0, 3.0, 5.0],
                      "v_err": [0.1, 0.1, 0.1], "n_cycles": [40, 40, 40]})
    m = seed_mean(t, "v", "v_err", "gamma")
    assert list(m.v) == [2.0, 5.0] and m.v_err.iloc[0] == pytest.approx(math.sqrt(2) / math.sqrt(2))
    assert m.seeds.iloc[0] == [0, 1] and m.v_err.iloc[1] == pytest.approx(0.1)
    with pytest.raises(ValueError, match="missing"):
        seed_mean(t.drop(columns="seed"), "v", "v_err", "gamma")


@pytest.mark.parametrize("kw, match", [
    (dict(sweep="everything"), "sweep"),
    (dict(widths=[1.0]), "widths"),
    (dict(depths=[]), "depths"),
    (dict(restitution=[1.5]), "restitution"),
    (dict(mu_pw=[-0.1]), "mu_pw"),
    (dict(frequencies=[0.0]), "frequencies"),
    (dict(laterals=["open"]), "laterals"),
    (dict(gammas=[1.2, 1.2]), "gammas"),
    (dict(cycles=10, transient=8, block_cycles=2), "transient"),
    (dict(record="probes"), "record"),
    (dict(seeds=[]), "seeds"),
    (dict(samples_per_cycle=2), "samples_per_cycle"),
])
def test_bad_input_is_refused_by_name(kw, match):
    with pytest.raises(ValueError, match=match):
        Convection(tiny(), **kw)


def test_a_bed_of_ones_own_runs_only_at_its_size():
    own = tiny().replace(name="custom")
    assert len(Convection(own).points()) == 1
    with pytest.raises(ValueError, match="widths"):
        Convection(own, widths=[20])
    with pytest.raises(TypeError, match="scene"):
        Convection("table_5_2")


# --------------------------------------------------------------------------- the committed store
FIGURES = __import__("pathlib").Path(__file__).resolve().parents[2] / "figures"


def _committed_numbers(monkeypatch, block_fits):
    import sys
    monkeypatch.syspath_prepend(str(FIGURES))
    monkeypatch.chdir(FIGURES)
    sys.modules.pop("ch5_sweep", None)
    sys.modules.pop("fig_dem_ch5", None)
    import fig_dem_ch5 as fd
    res, seeds = fd.results("full")          # every seed of the store, fig 5.8's wide beds joined
    committed = json.loads((FIGURES / "dem_ch5.json").read_text())
    assert committed["meta"]["seeds"] == {k: v for k, v in seeds.items() if len(res[k].ok)}
    got = []
    for name in fd.ORDER:
        planned = res[name].params["planned"]
        assert committed["meta"]["points_run"][name] == f"{len(res[name].ok)} of {planned}"
        assert 0 < len(res[name].ok) <= planned or name == "onset_3_1"
        got += [{**{k: n[k] for k in list(n)[:-1]}, "mode": "full", "note": n["note"]}
                for n in res[name].numbers(block_fits=block_fits)]
    return got, committed["numbers"]


def test_the_committed_chapter_5_store_gives_back_dem_ch5_json(monkeypatch):
    """figures/data/ch5/full/ (migrated from the old packed store) holds every
    planned run but onset_3_1's, and the studies' numbers are those of the
    committed figures/dem_ch5.json, to the digit (nothing is run; the fit
    errors of fig 5.5 from the cycle blocks in the slow test below)."""
    got, committed = _committed_numbers(monkeypatch, block_fits=False)
    fits = [n["item"] == "fig 5.4-5.5" for n in committed]
    assert sum(fits) == 6 and len(got) == len(committed)
    assert [g for g, f in zip(got, fits) if not f] == [c for c, f in zip(committed, fits) if not f]


@pytest.mark.slow
def test_the_committed_store_gives_back_the_fits_of_fig_5_5(monkeypatch):
    got, committed = _committed_numbers(monkeypatch, block_fits=True)
    assert got == committed


def test_trends_average_the_seeds_before_the_slope_and_test_the_kink_of_fig_5_13():
    """Issue 30: with several seeds a point's measure is the seed mean with the
    larger of the block error and the seed error, the trends of numbers() are
    slopes through those means (one seed: the run's own values), and fig
    5.13's "rapidly decreases when e > 0.7" is the change of slope at 0.7."""
    e = np.array([0.5, 0.7, 0.8, 0.9, 0.95])
    y = 1.0 - 0.2 * (e - 0.7) - 3.0 * np.maximum(e - 0.7, 0.0)   # kink at 0.7
    b, be, c, ce = ct.hinge_slopes(e, y, np.full(5, 0.01), 0.7)
    assert b == pytest.approx(-0.2) and c == pytest.approx(-3.0) and 0 < ce < 0.2 and be > 0
    assert all(math.isnan(v) for v in ct.hinge_slopes(e[:3], y[:3], np.full(3, 0.01), 0.7))
    one = _table(e=e, w_jd=y, w_jd_err=np.full(5, 0.01))
    # two seeds a bed, +-0.05 about y: the means are y, the error the seed error 0.05/sqrt(2)
    two = pd.concat([one.assign(seed=0, w_jd=y + 0.05), one.assign(seed=1, w_jd=y - 0.05)])
    pts = ct.seed_points(two, ["e"], ["w_jd"])
    assert list(pts.n_seeds) == [2] * 5 and pts.seeds.iloc[0] == [0, 1]
    assert np.allclose(pts.w_jd, y) and np.allclose(pts.w_jd_err, 0.05)  # std 0.0707 / sqrt 2
    back = ct.seed_points(one, ["e"], ["w_jd"])                # one seed: the run's values
    assert np.allclose(back.w_jd, y) and np.allclose(back.w_jd_err, 0.01)
    # a run whose measure is NaN is left out of that measure's mean only
    gap = ct.seed_points(pd.concat([one, one.assign(seed=1, w_jd=np.nan)]), ["e"], ["w_jd"])
    assert np.allclose(gap.w_jd, y) and list(gap.n_seeds) == [2] * 5
    meta = {"sweep": "restitution", "scene_name": "table_5_2"}
    nums = {n["quantity"]: n for n in ConvectionResult(two, meta).numbers()}
    kink = nums["change of slope d(w j_d)/de at e = 0.7 (above minus below)"]
    assert kink["dem"] == pytest.approx(-3.0) and kink["verdict"] == "agrees"
    assert kink["seeds"] == [0, 1] and "2 seeds a point" in kink["note"]
    whole = nums["slope d(w j_d)/de"]
    assert whole["dem"] == pytest.approx(slope(e, y, np.full(5, 0.05))[0], rel=1e-3)
    # fig 5.8: flat below h0/W = 0.2 within 2 errors, but not resolved unless the errors
    # also keep it more than 2 errors below the deep beds' slope
    W = np.array([20.0, 30.0, 50.0, 100.0, 150.0, 200.0])
    h0 = np.array([10.0, 10.0, 10.0, 10.0, 10.0, 10.0])
    w = np.where(h0 / W < 0.2, 8.0, 0.4 * W)
    for err, expect in ((0.2, "agrees"), (40.0, "not resolved")):
        t = _table(width_d=W, h0_d=h0, w_d=w, w_d_err=np.where(h0 / W < 0.2, err, 0.2))
        n = {x["quantity"]: x for x in ConvectionResult(t, {"sweep": "width",
                                                             "scene_name": "table_5_2"}).numbers()}
        assert n["slope dw/dW, h0/W < 0.2"]["verdict"] == expect
        assert n["mean w, h0/W < 0.2"]["dem"] == pytest.approx(8.0)
    # the shared base bed carries the seeds of other studies: one record per side, not per run
    per = _table(lateral=["walls", "walls", "periodic", "periodic"], seed=[0, 1, 0, 1],
                 w_jd=[0.5, 0.3, 0.01, -0.01], w_jd_err=[0.05] * 4,
                 dy_w_d=[-0.05, -0.03, 0.0, 0.0], dy_w_err_d=[0.005] * 4)
    pn = ConvectionResult(per, {"sweep": "periodic", "scene_name": "table_5_2"}).numbers()
    assert [n["quantity"] for n in pn] == ["w j_d, walls", "Delta y_w, walls",
                                           "w j_d, periodic", "Delta y_w, periodic"]
    assert pn[0]["dem"] == pytest.approx(0.4) and pn[0]["uncertainty"] == pytest.approx(0.1)
    assert pn[0]["seeds"] == [0, 1] and [n["verdict"] for n in pn] == ["agrees"] * 4


def test_seed_mean_record_averages_numbers_with_their_errors_key_by_key():
    """The phase-resolved numbers of figs 5.16-5.17 over seeds: a number with
    an error gets the seed mean and max(block error of the mean, seed
    std/sqrt(n)); one without is averaged (kept where the seeds agree); nested
    dicts over the keys every seed has; one record comes back unchanged."""
    a = {"ratio": 0.10, "ratio_err": 0.03, "n_bins": 11, "label": "x",
         "gaps": {0.6: {"walls": 1.0, "walls_err": 0.5}, 0.72: {"walls": 0.0, "walls_err": 0.1}}}
    b = {"ratio": 0.20, "ratio_err": 0.04, "n_bins": 11, "label": "y",
         "gaps": {0.6: {"walls": 3.0, "walls_err": 0.5}}}
    m = ct._seed_mean_record([a, b])
    assert m["ratio"] == pytest.approx(0.15)
    # block error sqrt(0.03^2 + 0.04^2)/2 = 0.025 against seed std/sqrt(2) = 0.05
    assert m["ratio_err"] == pytest.approx(0.05)
    assert m["n_bins"] == 11 and isinstance(m["n_bins"], int) and m["label"] == "x"
    assert list(m["gaps"]) == [0.6]                       # 0.72 only in one seed
    g = m["gaps"][0.6]
    # seed std/sqrt(2) = 1.0 against block sqrt(0.5)/2 = 0.354
    assert g["walls"] == pytest.approx(2.0) and g["walls_err"] == pytest.approx(1.0)
    c = dict(a, ratio=0.10)
    assert ct._seed_mean_record([a, c])["ratio_err"] == pytest.approx(math.hypot(0.03, 0.03) / 2)
    assert ct._seed_mean_record([a]) is a
    with pytest.raises(ValueError, match="records"):
        ct._seed_mean_record([])
    with pytest.raises(TypeError, match="dicts"):
        ct._seed_mean_record([a, 1.0])


def test_one_bed_numbers_of_figs_5_1_5_2_are_seed_means():
    """Issue 30: fig 5.1-5.2's numbers (one bed) are the means over its seeds,
    error max(block error of the mean, seed std/sqrt(n)); one seed gives its run's
    values back; the cells count as found only when every seed finds both."""
    base = dict(gamma=1.5, n_cycles=400, mound_err_d=0.1, dy_w_d=-0.08, dy_w_err_d=0.01,
                h_d=15.0, h_d_err=0.5, h_d_spread=0.6, w_d=11.0, w_d_err=3.0, w_d_spread=1.4,
                w_jd=0.17, w_jd_err=0.02, w_jd_spread=0.02, found_left=True, found_right=True)
    runs = pd.DataFrame([{**base, "seed": s, "mound_d": m} for s, m in ((0, 2.0), (1, 3.0),
                                                                         (2, 2.5))])
    runs.loc[2, "found_right"] = False
    meta = {"sweep": "cells", "scene_name": "table_5_2"}
    nums = {n["quantity"]: n for n in ConvectionResult(runs, meta).numbers()}
    mound = nums["mound: centre minus walls height"]
    assert mound["dem"] == pytest.approx(2.5) and mound["seeds"] == [0, 1, 2]
    # seed std 0.5 / sqrt(3) = 0.289 beats the block error sqrt(3 * 0.1^2) / 3 = 0.058
    assert mound["uncertainty"] == pytest.approx(0.5 / math.sqrt(3), rel=1e-3)
    assert mound["verdict"] == "agrees" and "mean over seeds 0, 1, 2" in mound["note"]
    # equal values over the seeds: the block error of the mean, sqrt(3) smaller than a run's
    dyw = nums["Delta y_w (3.3)"]
    assert dyw["dem"] == pytest.approx(-0.08) and dyw["uncertainty"] == pytest.approx(
        0.01 / math.sqrt(3), rel=1e-3)
    found = nums["convection cells found (left, right)"]
    assert found["dem"] == pytest.approx(5 / 3, rel=1e-3) and found["verdict"] == "disagrees"
    assert found["note"] == "per seed 2, 2, 1"
    one = {n["quantity"]: n for n in ConvectionResult(runs.iloc[:1], meta).numbers()}
    assert one["mound: centre minus walls height"]["dem"] == 2.0
    assert one["mound: centre minus walls height"]["uncertainty"] == 0.1
    assert one["mound: centre minus walls height"]["note"] == ""
    assert one["convection cells found (left, right)"]["verdict"] == "agrees"


def test_figs_5_6_5_7_over_seeds_sum_the_chi2_and_the_contrary_rows():
    from scipy.stats import chi2
    ev = dict(fraction_below=0.95, fraction_below_err=0.02, significant_below=0.8,
              contrary_below=0, n_below=50, error_source="cycle blocks", error_factor=0.6,
              fraction_above=0.9, fraction_above_err=0.05, contrary_above=0, n_above=6)
    cl = dict(slope=0.01, slope_err=0.001, intercept=0.0, intercept_err=1e-5, chi2=40.0,
              dof=50, p_value=float(chi2.sf(40.0, 50)), r2=0.9, rms=1e-4, curvature=0.1,
              curvature_err=0.2, n=52, height=0.05, error_source="cycle blocks")
    fl_ = dict(curvature=-0.5, curvature_err=0.1, r2=0.98, zero_intercept=0.03, n=50)

    def rec(**cl_over):
        return {"entry": {"right": dict(ev), "left": dict(ev, contrary_below=1)},
                "centreline": {**cl, **cl_over}, "flow": {"right": fl_, "left": fl_}}

    row = pd.Series({"d_mean": 1e-3, "h0_d": 75.0, "seed": 0})
    nums = ct._Numbers(True)
    flows = [(row, rec()), (row.copy().rename(None), rec(chi2=120.0, dof=50, slope=0.012))]
    flows[1][0]["seed"] = 1
    ct._entry_and_centreline(row, flows, nums, 100)
    got = {n["quantity"]: n for n in nums.items}
    c2 = got["centreline v: chi^2 / dof of the line (block errors)"]
    assert c2["dem"] == pytest.approx(160.0 / 100, rel=1e-3) and c2["verdict"] == "disagrees"
    assert "160.0 on 100 dof" in c2["note"] and "per seed chi^2/dof 0.80, 2.40" in c2["note"]
    slope = got["centreline v: slope of the line against y/h0"]
    assert slope["dem"] == pytest.approx(0.011 * 75, rel=1e-3) and slope["seeds"] == [0, 1]
    # a contrary row in either seed makes the left cell's entry disagree; none in the right
    assert got["depths below h where u enters the upward flow, left cell"]["verdict"] == \
        "disagrees"
    assert "2 contrary" in got["depths below h where u enters the upward flow, left cell"]["note"]
    assert got["depths below h where u enters the upward flow, right cell"]["verdict"] == "agrees"
    # one seed: its own p-value and no per-seed note
    one = ct._Numbers(True)
    ct._entry_and_centreline(row, flows[:1], one, 100)
    c1 = {n["quantity"]: n for n in one.items}["centreline v: chi^2 / dof of the line (block errors)"]
    assert c1["dem"] == pytest.approx(0.8) and c1["verdict"] == "agrees"
    assert "per seed" not in c1["note"]


def _series_file(path):
    import xarray as xr

    from dem.studies.convection import write_run_series
    rng = np.random.default_rng(3)
    ltv = xr.Dataset({"v": (("y", "x"), rng.normal(size=(40, 30))),
                      "n": (("x",), rng.normal(size=30))},
                     coords={"y": np.arange(40.0), "x": np.arange(30.0)}, attrs={"kind": "ltv"})
    blocks = xr.Dataset({"v": (("block", "y", "x"), rng.normal(size=(4, 40, 30))),
                         "u": (("block", "y", "x"), rng.normal(size=(4, 40, 30))),
                         "n_cycles": (("block",), np.full(4, 10, np.int32))},
                        coords={"block": np.arange(4)}, attrs={"kind": "blocks"})
    snap = xr.Dataset({"pos": (("particle", "k"), rng.normal(size=(50, 2)))})
    write_run_series(path, {"ltv": ltv, "blocks": blocks, "snapshot": snap}, seed=1)
    return ltv, blocks


def test_compact_run_series_keeps_what_the_numbers_read_in_float32(tmp_path):
    from dem.studies.convection import compact_run_series
    path = tmp_path / "run.nc"
    ltv, blocks = _series_file(path)
    size = path.stat().st_size
    new = compact_run_series(path, block_variables=("v", "n_cycles"))
    assert new == path.stat().st_size and new < 0.6 * size
    back = read_run_series(path)
    assert set(back) == {"ltv", "blocks"}                       # the snapshot is gone
    assert set(back["blocks"].data_vars) == {"v", "n_cycles"}  # u is gone
    assert back["ltv"].attrs == {"kind": "ltv"} and back["blocks"].attrs == {"kind": "blocks"}
    # large fields come back as float64 from float32, small ones and counters untouched
    np.testing.assert_array_equal(back["ltv"].v.values,
                                  ltv.v.values.astype(np.float32).astype(np.float64))
    np.testing.assert_array_equal(back["ltv"].n.values, ltv.n.values)
    np.testing.assert_array_equal(back["blocks"].n_cycles.values, blocks.n_cycles.values)
    # compacting again changes nothing
    compact_run_series(path, block_variables=("v", "n_cycles"))
    again = read_run_series(path)
    assert all(again[p].identical(back[p]) for p in back)
