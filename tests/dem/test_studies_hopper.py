"""dem.studies.HopperDischarge and ClosedHopper (issue 26.3) and ``dem hopper``
(issue 26.6): each on a tiny hopper from Python and the command line, its table
and summary, the store that resumes without rerunning, save/load, plot, bad input."""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from scenes import ok_table, reruns_nothing, run_once, resumes_and_saves, study_refuses

import dem
from dem.studies import ClosedHopper, ClosedHopperResult, HopperDischarge, HopperDischargeResult


def open_hopper(**kw):
    """Table 8.1's wedge, W_e = 5 d, 60 discs, springs for a 5 % overlap."""
    base = dict(width_d=5, n_particles=60, overlap=0.05, settle_time=0.1)
    base.update(kw)
    return dem.Scene.preset("table_8_1", **base)


def closed_hopper():
    """Table 8.2's closed wedge with 120 discs and brief settling."""
    return dem.Scene.preset("table_8_2", n_particles=120, settle_time=0.1)


# ---------------------------------------------------------------- discharge
def test_discharge_plan_and_estimate():
    study = HopperDischarge(open_hopper(), gammas=[1.0, 2.0], seeds=(0, 1), cycles=4,
                            transient=1, widths=[4, 6], beverloo_seeds=[0])
    plan = study.plan()
    roles = [p["role"] for p in plan.points]
    assert roles.count("discharge") == 6 and roles.count("beverloo") == 2   # D0 + 2 Gammas, 2 seeds
    assert [p["gamma"] for p in plan.points[:3]] == [0.0, 1.0, 2.0]
    assert all(p["series"] is None for p in plan.points)
    # the Beverloo hoppers are filled to h0 = 2 W_e (Scene.preset's h0_d rule)
    bev = study.beverloo_scene(6)
    ref = dem.Scene.preset("table_8_1", width_d=6, h0_d=12, overlap=0.05, settle_time=0.1)
    assert bev.n_particles == ref.n_particles and bev.width == ref.width
    e = study.estimate(workers=1, rate=1e7)
    assert e.runs == 8 and e.particle_steps > 0


@pytest.fixture(scope="module")
def discharged(tmp_path_factory):
    store = tmp_path_factory.mktemp("hd")
    study = HopperDischarge(open_hopper(), gammas=[1.0, 2.5], seeds=(0, 1), cycles=4,
                            transient=1, widths=[4, 5, 6], beverloo_seeds=[0],
                            beverloo_cycles=3, beverloo_transient=1)
    return run_once(study, store)


def test_discharge_table_and_summary(discharged):
    study, store, result = discharged
    t = ok_table(result, 9)
    assert (t["exits"] > 0).all() and (t["rate"] > 0).all()
    # the same bed per seed: its D0 and its Gammas share one poured bed (the fill height
    # is read on columns from the walls' tops, which rise with the amplitude: within 5 %)
    d = t[t["role"] == "discharge"]
    for _, grp in d.groupby("seed"):
        h = grp["fill_height_over_we"]
        assert h.max() - h.min() < 0.05 * h.mean()
    d0 = result.d0()
    assert d0["rate"] == pytest.approx(d[d["gamma"] == 0]["rate"].mean())
    assert d0["per_seed"]["seed"] == [0, 1]
    seeds = result.seeds_table()
    assert len(seeds) == 4 and set(seeds["gamma"]) == {1.0, 2.5}
    r = result.ratios()
    assert list(r["gamma"]) == [1.0, 2.5] and (r["seeds"] == 2).all()
    for g in (1.0, 2.5):
        assert r.loc[r["gamma"] == g, "ratio"].iloc[0] == pytest.approx(
            seeds.loc[seeds["gamma"] == g, "ratio"].mean())
    assert (r["error"] >= r["seed_scatter"]).all() and "model" in r and "pull" in r
    # the phase rate: every exit of the measured windows, pooled over the seeds
    pr = result.phase_rate(2.5)
    n = sum(len(json.loads(p)) for p in d.loc[d["gamma"] == 2.5, "exit_phases"])
    assert pr["count"].sum() == n and len(pr) == 20
    assert pr["ratio"].mean() == pytest.approx(pr["rate"].mean() / d0["rate"])
    bev = result.beverloo()
    assert bev["table"]["we_d"] == [4, 5, 6] and bev["table"]["n_particles"][0] < \
        bev["table"]["n_particles"][2]
    s = result.summary()
    assert s["runs"] == 9 and s["failed"] == 0 and list(s["by_frequency"]) == ["20"]
    f = s["by_frequency"]["20"]
    assert f["d0"]["rate"] == d0["rate"] and f["table"]["gamma"] == [1.0, 2.5]
    assert f["model_fit"]["gamma"] == 2.0 and "error" in f["model_fit"]     # 2.0 not run
    assert f["trend"]["largest_rise_in_errors"] is not None
    assert [row["thesis"] for row in f["thesis_fig_8_2"]] == [1.05, 1.0, 0.75]
    assert f["thesis_fig_8_2"][0]["dem"] is None            # 0.3 lies below the velocities run
    assert set(f["phase_rate"]) == {"1", "2.5"} and "beverloo" in s
    json.dumps(s)                                           # JSON-serialisable


def test_by_frequency_stacks_and_the_collapse_needs_two_frequencies(discharged):
    _, _, result = discharged
    stacked = result.by_frequency("seeds_table")
    assert set(stacked["frequency"]) == set(result.frequencies())
    assert len(stacked) == len(result.seeds_table())
    ratios = result.by_frequency()
    assert ratios["ratio"].tolist() == result.ratios()["ratio"].tolist()
    with pytest.raises(ValueError, match="method"):
        result.by_frequency("d0")
    with pytest.raises(ValueError, match="two frequencies"):
        result.frequency_collapse()


def test_discharge_series_in_the_store(discharged):
    _, store, result = discharged
    files = sorted((store / "series").glob("*.nc"))
    assert len(files) == 9 and set(result.table["series"]) == {str(f) for f in files}
    row = result.table.iloc[1]
    back = dem.studies.hopper.read_hopper_series(row["series"])
    assert {"crossings", "inventory"} <= set(back)
    cross = back["crossings"]
    assert {"time", "phase", "particle", "mass"} <= set(cross.columns)
    # the exits of the measured window are the stored crossings inside it
    start = row["transient"] / row["frequency"]
    inside = cross[(cross["time"] >= start)]
    assert len(inside) >= row["exits"]


def test_discharge_resumes_without_rerunning(discharged):
    study, store, result = discharged
    reruns_nothing(discharged)
    part = HopperDischarge(open_hopper(), gammas=[2.5], seeds=(1,), cycles=4, transient=1)
    back = part.run(store, workers=1, threads=1, progress=False)
    old = result.table[(result.table["seed"] == 1) & (result.table["role"] == "discharge")
                       & (result.table["gamma"].isin([0.0, 2.5]))]
    assert list(back.table["seconds"]) == list(old["seconds"])


def test_discharge_save_load_and_plot(discharged, tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    _, _, result = discharged
    back = HopperDischargeResult.load(result.save(tmp_path / "hd.json"))
    assert back.params == result.params
    pd.testing.assert_frame_equal(back.ratios().drop(columns="model_seconds"),
                                  result.ratios().drop(columns="model_seconds"))
    assert back.beverloo() == result.beverloo()
    ax = result.plot()
    assert ax.get_xlabel() and len(ax.lines) + len(ax.containers) > 0
    bev = result.beverloo()
    ax = dem.plot.plot_beverloo(pd.DataFrame(bev["table"]), C=bev["C"], k=bev["k"])
    assert ax is not None
    plt.close("all")
    with pytest.raises(ValueError, match="frequency"):
        result.d0(frequency=7.0)
    with pytest.raises(ValueError, match="gamma"):
        result.phase_rate(3.0)


@pytest.mark.parametrize("kw, match", [
    (dict(gammas=[]), "gammas"), (dict(gammas=[0.0, 1.0]), "gammas"),
    (dict(gammas=[1.0, 1.0]), "gammas"), (dict(seeds=()), "seeds"), (dict(seeds=(-1,)), "seeds"),
    (dict(cycles=0), "cycles"), (dict(transient=4), "transient"),
    (dict(cycles=2.5, transient=1), "cycles"), (dict(frequencies=[0.0]), "frequencies"),
    (dict(frequencies=[20.0, 20.0]), "frequencies"), (dict(widths=[-1.0]), "widths"),
    (dict(head=0.0), "head"), (dict(widths=[5], beverloo_cycles=2), "beverloo_cycles"),
    (dict(beverloo_seeds=()), "beverloo_seeds"), (dict(fit_gamma=0.5), "fit_gamma"),
    (dict(bins=0), "bins"), (dict(samples_per_cycle=0), "samples_per_cycle"),
])
def test_discharge_bad_input(kw, match):
    study_refuses(HopperDischarge, open_hopper(),
                  dict(gammas=[2.0], seeds=(0,), cycles=4, transient=1), kw, match)


def test_hopper_studies_refuse_other_scenes():
    with pytest.raises(TypeError, match="scene"):
        HopperDischarge("table_8_1", gammas=[2.0])
    with pytest.raises(ValueError, match="hopper"):
        HopperDischarge(dem.Scene.preset("table_3_1"), gammas=[2.0])
    with pytest.raises(ValueError, match="open hopper"):
        HopperDischarge(closed_hopper(), gammas=[2.0])
    with pytest.raises(ValueError, match="closed hopper"):
        ClosedHopper(open_hopper())
    with pytest.raises(TypeError, match="printed"):
        HopperDischarge(open_hopper(), gammas=[2.0], printed="yes")
    with pytest.raises(ValueError, match="printed"):
        ClosedHopper(closed_hopper().replace(name="mine"), printed=True)


def test_printed_constants_are_the_tables():
    study = HopperDischarge(dem.Scene.preset("table_8_1"), gammas=[2.0], printed=True)
    assert study.scene == dem.Scene.preset("table_8_1", printed=True)
    closed = ClosedHopper(dem.Scene.preset("table_8_2", settle_time=0.3), printed=(False, True))
    assert closed.scene_for(True) == dem.Scene.preset("table_8_2", settle_time=0.3, printed=True)
    assert closed.scene_for(False) == dem.Scene.preset("table_8_2", settle_time=0.3)
    assert dem.studies.hopper.pair_restitution(closed.scene_for(True)) == pytest.approx(0.33,
                                                                                         abs=0.01)


# ---------------------------------------------------------------- closed hopper
@pytest.fixture(scope="module")
def closed_done(tmp_path_factory):
    store = tmp_path_factory.mktemp("ch")
    study = ClosedHopper(closed_hopper(), seeds=(0,), cycles=6, transient=1, block_cycles=1,
                         mirror=(False, True))
    return run_once(study, store)


def test_closed_hopper_table_summary_and_mirror(closed_done):
    study, store, result = closed_done
    t = ok_table(result, 2)
    assert list(t["mirror"]) == [False, True]
    for k in ("up_wall", "up_left", "up_right", "centre_v"):
        assert np.isfinite(t[f"{k}_d_per_cycle"]).all()
    rec = result.record("formulas")
    assert rec["restitution_pp"] == pytest.approx(0.9, abs=0.01)
    assert len(rec["shear_by_phase"]["phase"]) == 20 and rec["cycles"] == 6
    assert len(rec["per_block"]["up_wall"]) >= 2 and rec["up_wall_error"] is not None
    shear = result.shear("formulas", mirror=True)
    assert {"left_shear", "right_shear", "shear"} <= set(shear.columns)
    np.testing.assert_allclose(shear["shear"], (shear["left_shear"] + shear["right_shear"]) / 2)
    # the mirrored bed starts from the same settled bed, flipped: another run
    a, b = t.iloc[0], t.iloc[1]
    assert a["up_left_d_per_cycle"] != b["up_left_d_per_cycle"]
    w = result.walls()
    assert len(w) == 2 and "left_minus_right" in w
    s = result.summary()
    assert s["runs"] == 2 and len(s["groups"]) == 2 and "inclined walls" in s["thesis"]
    for g in s["groups"]:
        assert g["verdict_fig_8_3"] in ("agrees", "disagrees", "inconclusive")
    json.dumps(s)
    field = result.field("formulas")
    assert {"u", "v", "occupied"} <= set(field.data_vars)


def test_closed_hopper_resumes_saves_and_plots(closed_done, tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    result = resumes_and_saves(closed_done, tmp_path)
    assert isinstance(result, ClosedHopperResult)
    assert result.plot() is not None
    ax = dem.plot.plot_convection(result.field(), result.scene())
    assert ax is not None
    plt.close("all")


@pytest.mark.parametrize("kw, match", [
    (dict(seeds=()), "seeds"), (dict(cycles=1), "cycles"), (dict(transient=-1), "transient"),
    (dict(cycles=4, transient=2), "transient"), (dict(period_cycles=0), "period_cycles"),
    (dict(block_cycles=0), "block_cycles"), (dict(bins=1), "bins"), (dict(gammas=[]), "gammas"),
    (dict(frequencies=[-5.0]), "frequencies"), (dict(printed=()), "printed"),
    (dict(mirror=(True, True)), "mirror"),
])
def test_closed_hopper_bad_input(kw, match):
    study_refuses(ClosedHopper, closed_hopper(), dict(cycles=6, transient=1), kw, match,
                  error=(ValueError, TypeError))


# ---------------------------------------------------------------- dem hopper
def test_dem_hopper_command(tmp_path, capsys):
    from dem import cli
    scene = tmp_path / "hopper.toml"
    open_hopper().to_toml(scene)
    argv = ["hopper", str(scene), "--gammas", "2", "--cycles", "3", "--transient", "1",
            "--seeds", "0", "--workers", "1", "--threads", "1", "--store", str(tmp_path / "runs"),
            "-o", str(tmp_path / "h.json"), "--plot", str(tmp_path / "h.png"), "--no-progress"]
    assert cli.main(argv) == 0
    out = capsys.readouterr().out
    assert "D0 =" in out and "D/D0" in out
    saved = json.loads((tmp_path / "h.json").read_text())
    assert saved["kind"] == "hopper_discharge"
    ratio = saved["summary"]["by_frequency"]["20"]["table"]["ratio"][0]
    assert 0.0 < ratio < 2.0 and f"{ratio:.4g}" in out
    assert (tmp_path / "h.png").stat().st_size > 0
    # a rerun reads the runs back from the store
    assert cli.main(argv) == 0
    again = json.loads((tmp_path / "h.json").read_text())
    assert again["table"] == saved["table"]


def test_dem_hopper_and_run_refuse_the_wrong_scene(tmp_path, capsys):
    from dem import cli
    bed, hopper = tmp_path / "bed.toml", tmp_path / "hopper.toml"
    dem.Scene.preset("table_3_1", width_d=10, h0_d=3).to_toml(bed)
    open_hopper().to_toml(hopper)
    assert cli.main(["hopper", str(bed), "--gammas", "2"]) == 2
    assert "not a hopper" in capsys.readouterr().err
    assert cli.main(["run", str(hopper), "--cycles", "1"]) == 2
    err = capsys.readouterr().err
    assert "dem hopper" in err and "blew up" not in err
    assert cli.main(["hopper", str(hopper), "--gammas", "0,2"]) == 2
    assert "--gammas" in capsys.readouterr().err
