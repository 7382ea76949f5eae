"""dem.studies.ShallowBed (issue 26.3: the ch. 4 shallow bed as a study): a tiny
plan of every part on the Table 4.1 bed, Gamma_c on synthetic expansions, the
store that resumes, save/load, the three pictures, bad input."""
from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest

import dem
from dem.studies import ShallowBed, ShallowBedResult
from dem.studies.shallow import gamma_c_of


def test_gamma_c_is_the_midpoint_of_the_largest_rise_below_3():
    g = np.array([1.0, 1.2, 1.4, 1.6, 1.8, 2.0, 3.5, 4.0])
    mean = np.array([0.0, 0.01, 0.02, 0.5, 0.6, 0.7, 9.0, 12.0])   # the big rise past 3 ignored
    assert gamma_c_of(pd.DataFrame({"gamma": g, "mean": mean})) == pytest.approx(1.5)
    assert gamma_c_of(pd.DataFrame({"gamma": g, "mean": mean}), below=5.0) == pytest.approx(2.75)
    with pytest.raises(ValueError, match="two Gammas at most"):
        gamma_c_of(pd.DataFrame({"gamma": [3.5, 4.0], "mean": [0.0, 1.0]}))


def tiny():
    return ShallowBed(dem.Scene.preset("table_4_1"), gammas=[1.0, 1.4, 2.0, 2.6], seeds=(0, 1),
                      cycles=16, transient=8, temperature_gammas=(1.8,), temperature_cycles=4,
                      dilations=(0.0, 0.2))


@pytest.fixture(scope="module")
def done(tmp_path_factory):
    store = tmp_path_factory.mktemp("shallow")
    st = tiny()
    return st, store, st.run(store, workers=1, threads=1, progress=False)


def test_plan_has_every_part():
    plan = tiny().plan()
    parts = pd.Series([p["part"] for p in plan.points]).value_counts().to_dict()
    assert parts == {"expansion": 8, "temperature": 2, "drop": 4}
    exp = [p for p in plan.points if p["part"] == "expansion"]
    assert {p["transient"] for p in exp} == {0.4} and {p["average"] for p in exp} == {0.4}
    assert tiny().estimate(workers=1, rate=1e7).runs == 14


def test_summary_from_the_runs(done):
    st, store, res = done
    t = res.table
    assert len(t) == 14 and t["error"].isna().all()
    s = res.summary()
    assert s["seeds"] == 2 and s["transient_s"] == pytest.approx(0.4)
    assert s["gamma_c"] in (1.2, 1.7, 2.3)                         # a midpoint of the grid
    gc = s["gamma_c"]
    assert s["e_from_gamma_c_saddle_node"] == pytest.approx((math.pi - gc) / (math.pi + gc))
    assert [r["gamma"] for r in s["expansion"]] == [1.0, 1.4, 2.0, 2.6]
    assert abs(s["expansion"][0]["mean"]) < 0.05                   # at rest below Gamma 1
    assert 0.0 <= s["dissipated_share"]["1.8"]["mean"] <= 1.0
    assert s["dilation_at_impact"]["1.8"]["n_impacts"] >= 1
    assert [r["dilation"] for r in s["e_eff_vs_dilation"]] == [0.0, 0.2]
    assert 0.0 < s["e_eff_drop_mean"] < 1.0
    assert s["verdicts"]["gamma_c"] in ("agrees", "disagrees")
    ds = res.temperature_series(1.8, 0)
    assert ds["temperature"].size == 4 * 50 and (ds["temperature"] >= 0).all()
    with pytest.raises(ValueError, match="no stored temperature"):
        res.temperature_series(1.7, 0)


def test_resumes_saves_and_plots(done, tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    st, store, res = done
    again = st.run(store, workers=1, threads=1, progress=False)
    pd.testing.assert_frame_equal(again.table, res.table)
    back = ShallowBedResult.load(res.save(tmp_path / "s.json"))
    assert json.dumps(back.summary(), sort_keys=True) == json.dumps(res.summary(), sort_keys=True)
    for draw in (dem.plot.plot_expansion, dem.plot.plot_temperature, dem.plot.plot_drop_test):
        assert draw(res) is not None
    with pytest.raises(TypeError, match="ShallowBedResult"):
        dem.plot.plot_expansion(res.table)
    plt.close("all")


@pytest.mark.parametrize("kw, match", [
    (dict(gammas=[]), "gammas"), (dict(seeds=()), "seeds"), (dict(cycles=0), "cycles"),
    (dict(transient=16), "transient"), (dict(temperature_gammas=[-1.0]), "gammas"),
    (dict(temperature_cycles=1), "temperature_cycles"), (dict(dilations=[-0.1]), "dilations"),
    (dict(dilations=0.1), "dilations"),
])
def test_bad_input(kw, match):
    base = dict(gammas=[1.0, 2.0], seeds=(0,), cycles=16, transient=8)
    base.update(kw)
    with pytest.raises((ValueError, TypeError), match=match):
        ShallowBed(dem.Scene.preset("table_4_1"), **base)
