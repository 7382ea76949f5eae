"""dem.studies.ShallowBed (issue 26.3: the ch. 4 shallow bed as a study): a tiny
plan of every part on the Table 4.1 bed, Gamma_c on synthetic expansions, the
store that resumes, save/load, the three pictures, bad input."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
from scenes import ok_table, run_once, resumes_and_saves, study_refuses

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
    return ShallowBed(dem.Scene.preset("table_4_1", settle_time=0.1), gammas=[1.0, 1.4, 2.0, 2.6],
                      seeds=(0, 1),
                      cycles=8, transient=4, temperature_gammas=(1.8,), temperature_cycles=4,
                      dilations=(0.0, 0.2))


@pytest.fixture(scope="module")
def done(tmp_path_factory):
    store = tmp_path_factory.mktemp("shallow")
    st = tiny()
    return run_once(st, store)


def test_plan_has_every_part():
    plan = tiny().plan()
    parts = pd.Series([p["part"] for p in plan.points]).value_counts().to_dict()
    assert parts == {"expansion": 8, "temperature": 2, "drop": 4}
    exp = [p for p in plan.points if p["part"] == "expansion"]
    assert {p["transient"] for p in exp} == {0.2} and {p["average"] for p in exp} == {0.2}
    assert tiny().estimate(workers=1, rate=1e7).runs == 14


def test_summary_from_the_runs(done):
    st, store, res = done
    ok_table(res, 14)
    s = res.summary()
    assert s["seeds"] == 2 and s["transient_s"] == pytest.approx(0.2)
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
    res = resumes_and_saves(done, tmp_path, whole_table=True, as_json=True)
    assert isinstance(res, ShallowBedResult)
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
    study_refuses(ShallowBed, dem.Scene.preset("table_4_1"),
                  dict(gammas=[1.0, 2.0], seeds=(0,), cycles=16, transient=8), kw, match,
                  error=(ValueError, TypeError))


# ------------------------------------------------ issue 30: fig 4.9, ch. 4.3 trends, e_eff
def _decaying(peak_phase: float, floor: float, cycles: int = 6, k: float = 10.0):
    """A temperature that jumps to 1 at ``peak_phase`` of each cycle (the impact)
    and decays as floor + (1 - floor) exp(-k (phase since the impact))."""
    cyc = np.arange(1, 50 * cycles + 1) / 50
    since = (cyc - 1e-9 - peak_phase) % 1
    return pd.DataFrame({"cycle": cyc, "temperature": floor + (1 - floor) * np.exp(-k * since)})


def test_floor_criterion_sees_the_floor_before_the_next_impact():
    from dem.analysis.measure import THESIS_FLOOR_FRACTION, temperature_cycles
    probes = _decaying(0.8, 0.0)                 # impact late in the cycle: the end is high
    end = temperature_cycles(probes)
    assert not end.dissipated.any()              # end / peak = exp(-2) = 0.14 > 5 %
    fl = temperature_cycles(probes, THESIS_FLOOR_FRACTION, criterion="floor")
    assert len(fl) == len(end) - 1               # the last cycle has no next impact
    assert fl.dissipated.all()
    assert fl.decades.iloc[1:].to_numpy() == pytest.approx(10 * (1 - 0.02) / math.log(10),
                                                           rel=1e-6)
    hot = temperature_cycles(_decaying(0.8, 0.1), THESIS_FLOOR_FRACTION, criterion="floor")
    assert not hot.dissipated.any()              # the floor stays at 10 % of the peak
    top, low = 0.1 + 0.9 * math.exp(-0.2), 0.1 + 0.9 * math.exp(-9.8)   # samples 0.02 after
    assert hot.decades.iloc[1:].to_numpy() == pytest.approx(math.log10(top / low), rel=1e-3)
    assert temperature_cycles(_decaying(0.8, 0.1), 0.2, criterion="floor").dissipated.all()
    with pytest.raises(ValueError, match="criterion"):
        temperature_cycles(probes, criterion="peak")


def _expansion_rows(beds, jumps):
    """Synthetic expansion runs: for each bed text and seed a step at ``jumps``."""
    rows = []
    for text, per_seed in zip(beds, jumps, strict=True):
        for seed, gc in enumerate(per_seed):
            for g in np.round(np.arange(1.2, 2.61, 0.2), 2):
                rows.append({"scene": text, "gamma": g, "seed": seed,
                             "expansion": 0.01 * g + (1.0 if g > gc else 0.0)})
    return pd.DataFrame(rows)


def test_gamma_c_trends_known_slopes():
    from dem.studies.shallow import gamma_c_trends
    beds = [("depth", 2.0, "a"), ("depth", 4.0, "b"), ("depth", 6.0, "c"),
            ("restitution", 0.6, "d"), ("restitution", 0.95, "e")]
    jumps = [(1.5, 1.5, 1.5), (1.7, 1.7, 1.9), (1.9, 2.1, 2.1), (1.9, 1.9, 1.9), (1.5, 1.7, 1.5)]
    t = gamma_c_trends(_expansion_rows("abcde", jumps), beds)
    assert set(t) == {"depth", "restitution"}
    d = t["depth"]
    assert np.array([v["gamma_c_per_seed"] for v in d["values"]]) == pytest.approx(
        np.array(jumps[:3]))
    assert d["values"][1]["gamma_c_mean"] == pytest.approx(1.7667, abs=1e-4)
    assert d["values"][1]["gamma_c_std"] == pytest.approx(np.std([1.7, 1.7, 1.9], ddof=1))
    assert d["slope"] == pytest.approx(np.polyfit([2] * 3 + [4] * 3 + [6] * 3,
                                                  sum(map(list, jumps[:3]), []), 1)[0])
    assert d["verdict"] == "agrees" and d["thesis"] == ">0"
    assert t["restitution"]["slope"] < 0 and t["restitution"]["verdict"] == "agrees"
    assert not any(v["at_edge"] for v in d["values"])
    edge = gamma_c_trends(_expansion_rows("a", [(2.5, 2.5, 2.5)]), [("friction", 0.0, "a")])
    assert edge["friction"]["values"][0]["at_edge"]
    assert edge["friction"]["verdict"] == "not resolved"      # one value: no slope
    part = gamma_c_trends(_expansion_rows("a", [(1.5, 1.7)]), [("depth", 2.0, "a"),
                                                                ("depth", 4.0, "zz"),
                                                                ("friction", 0.5, "zz")])
    assert part["depth"]["missing"] == [4.0] and len(part["depth"]["values"]) == 1
    assert "friction" not in part                                # nothing of it run yet


def test_dilation_at_thesis_e_eff():
    from dem.studies.shallow import dilation_at_e_eff
    drops = pd.DataFrame({"seed": [0, 0, 0, 1, 1, 1, 2, 2, 2],
                          "dilation": [0.0, 0.1, 0.2] * 3,
                          "e_eff": [0.4, 0.2, 0.0, 0.4, 0.11, 0.05, 0.4, 0.3, 0.2]})
    d = dilation_at_e_eff(drops, 0.11)
    assert d["per_seed"][0] == pytest.approx(0.145) and d["per_seed"][1] == pytest.approx(0.1)
    assert d["per_seed"][2] is None                            # never falls to 0.11
    assert d["mean"] == pytest.approx(0.1225) and d["std"] == pytest.approx(
        np.std([0.145, 0.1], ddof=1))


def trends_study(**kw):
    from tests import scenes
    base = dict(gammas=[1.0, 2.0, 2.6], seeds=(0, 1), cycles=6, transient=3,
                temperature_gammas=(), dilations=(), depths=(2.0, 3.0), friction=(0.0, 0.5),
                restitution=(0.8,))
    base.update(kw)
    return ShallowBed(scenes.shallow_bed(n_particles=30, lateral="periodic"), **base)


def test_trends_plan_sizes_each_bed_by_the_preset():
    st = trends_study()
    v = st.variants()
    assert [(f, x) for f, x, _ in v] == [("depth", 2.0), ("depth", 3.0), ("friction", 0.0),
                                          ("friction", 0.5), ("restitution", 0.8)]
    width_d = st.scene.width / st.scene.d_max
    assert [sc.n_particles for _, _, sc in v[:2]] == [round(width_d * 2), round(width_d * 3)]
    assert v[3][2].mu_pp == v[3][2].mu_pw == 0.5 and v[4][2].e_pw == 0.8
    # the study's own bed (30 discs 10 d wide: h0/d = 3), friction 0 and e 0.8 are one
    # bed: 3 beds x 3 Gammas x 2 seeds
    assert v[1][2].to_toml() == st.scene.to_toml() and len(st.plan()) == 3 * 3 * 2
    assert "depths" in st.params() and "depths" not in tiny().params()
    with pytest.raises(ValueError, match="preset"):
        ShallowBed(st.scene.replace(name="mine"), gammas=[1.0], depths=(2.0,))


@pytest.mark.parametrize("kw, match", [
    (dict(depths=[0.0]), "depths"), (dict(depths=2.0), "depths"), (dict(friction=[-0.1]),
                                                                   "friction"),
    (dict(restitution=[1.5]), "restitution"), (dict(restitution=[0.0]), "restitution"),
])
def test_trends_bad_input(kw, match):
    with pytest.raises((ValueError, TypeError), match=match):
        trends_study(**kw)


def test_trends_run_summary_and_plot(tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    st = trends_study(depths=(2.0,), friction=(0.5,), restitution=())
    res = st.run(tmp_path / "t", workers=1, threads=1, progress=False)
    s = res.summary()
    assert set(s["gamma_c_trends"]) == {"depth", "friction"}
    d = s["gamma_c_trends"]["depth"]["values"][0]
    assert d["seeds"] == [0, 1] and all(g in (1.5, 2.3) for g in d["gamma_c_per_seed"])
    assert [r["gamma"] for r in s["expansion"]] == [1.0, 2.0, 2.6]      # the study's bed only
    assert "gamma_c_vs_depth" in s["verdicts"]
    assert isinstance(res.study(), ShallowBed)
    assert dem.plot.plot_gamma_c_trends(res, factor="friction") is not None
    with pytest.raises(ValueError, match="did not sweep restitution"):
        dem.plot.plot_gamma_c_trends(res, factor="restitution")
    with pytest.raises(ValueError, match="factor"):
        dem.plot.plot_gamma_c_trends(res, factor="mu")
    with pytest.raises(ValueError, match="depths, friction or restitution"):
        plain = {k: v for k, v in res.params.items()
                 if k not in ("depths", "friction", "restitution")}
        dem.plot.plot_gamma_c_trends(ShallowBedResult(res.table, plain))
    plt.close("all")


def test_dissipation_under_the_thesis_criterion(done):
    st, store, res = done
    d = res.dissipation()
    assert d["criterion"] == "floor" and d["fraction"] == 0.03
    g = d["per_gamma"]["1.8"]
    assert g["seeds"] == [0, 1] and len(g["share"]) == 2 and all(0 <= x <= 1 for x in g["share"])
    assert all(n == 3 for n in g["n_cycles"])        # 4 cycles less the last
    assert res.summary()["dissipated_share_thesis"] == d
    assert ShallowBedResult(res.table.assign(series=None), res.params).dissipation() == {}
