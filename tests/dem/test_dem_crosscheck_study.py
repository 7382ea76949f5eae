"""dem.studies.LammpsCrossCheck and CompactionCrossCheck (issue 26.3: the LAMMPS
cross-check as a study), and the measures behind them
(dem.analysis.crosscheck) on synthetic inputs with known answers. The dem-only
plans run here everywhere; the plans with LAMMPS run where ``lmp`` is on the PATH."""
from __future__ import annotations

import json
import math

import numpy as np
import pandas as pd
import pytest
from scenes import ok_table, run_once, resumes_and_saves, study_refuses

import dem
from dem.analysis import crosscheck as cc
from dem.studies import (CompactionCrossCheck, CompactionResult, CrossCheckResult,
                         LammpsCrossCheck)

HAVE_LMP = dem.lammps.find_lammps() is not None
needs_lmp = pytest.mark.skipif(not HAVE_LMP, reason="LAMMPS (lmp) not on the PATH")


# ---------------------------------------------------------------- measures
def _force(pattern, weight=1.0, n_per_cycle=100, frequency=20.0):
    """A floor force from a 0/1 pattern per sample (0: flight)."""
    f = np.array(pattern, dtype=float) * weight
    t = np.arange(f.size) / (n_per_cycle * frequency)
    return t, f


def test_merged_flights_joins_short_blips_only():
    # 3 cycles of 100 samples: flights of 40 samples, the second broken by a 2-sample
    # blip (joined: 40 + 2 + 40 = 82 samples), the third by a 5-sample one (not joined)
    pat = [1] * 30 + [0] * 40 + [1] * 60 + [0] * 40 + [1] * 2 + [0] * 40 + [1] * 18 \
        + [0] * 20 + [1] * 5 + [0] * 20 + [1] * 25
    t, f = _force(pat)
    fl = cc.merged_flights(t, f, 1.0, 20.0, threshold=0.5, max_gap_samples=3, min_flight=0.0)
    assert len(fl) == 4
    np.testing.assert_allclose(fl["flight_time"], np.array([40, 82, 20, 20]) / 100, atol=0.011)
    assert list(fl["cycle"]) == [0, 1, 2, 2]
    none_joined = cc.merged_flights(t, f, 1.0, 20.0, threshold=0.5, max_gap_samples=0,
                                    min_flight=0.0)
    assert len(none_joined) == 5
    late = cc.merged_flights(t, f, 1.0, 20.0, threshold=0.5, transient=2, min_flight=0.0)
    assert list(late["cycle"]) == [2, 2]
    short_dropped = cc.merged_flights(t, f, 1.0, 20.0, threshold=0.5, min_flight=0.3)
    assert len(short_dropped) == 2


def test_flight_statistics_splits_period_two_into_long_and_short():
    x = np.array([0.9, 0.5] * 10)
    f = pd.DataFrame({"flight_time": x, "cycle": np.arange(x.size)})
    two = cc.flight_statistics(f, 2)
    assert two["long"] == pytest.approx(0.9) and two["short"] == pytest.approx(0.5)
    assert two["n_flights"] == 20 and two["mean"] == pytest.approx(0.7)
    assert two["long_halves"] == pytest.approx([0.9, 0.9])
    one = cc.flight_statistics(f, 1)
    assert "long" not in one and one["mean"] == pytest.approx(0.7)
    assert one["sem"] == pytest.approx(np.std(x, ddof=1) / math.sqrt(20))
    with pytest.raises(ValueError, match="period"):
        cc.flight_statistics(f, 0)


def test_combine_and_paired():
    c = cc.combine([1.0, 3.0, float("nan")])
    assert c["mean"] == 2.0 and c["n"] == 2 and c["sem"] == pytest.approx(1.0)
    assert math.isnan(cc.combine([float("nan")])["mean"])
    p = cc.paired([1.1, 2.2], [1.0, 2.0])
    assert p["paired"]["mean"] == pytest.approx(0.15)
    assert p["relative"]["mean"] == pytest.approx(0.1)
    with pytest.raises(ValueError, match="pair"):
        cc.paired([1.0], [1.0, 2.0])


def test_coordination_of_lattices():
    d = 1e-3
    i, j = np.meshgrid(np.arange(12), np.arange(12))
    square = np.c_[i.ravel(), j.ravel()] * d
    # every disc touches 4 (inner discs) or fewer (the edge): mean 4 (1 - 1/12)
    assert cc.coordination(square, np.full(144, d)) == pytest.approx(4 * (1 - 1 / 12))
    hexagonal = np.c_[(i + 0.5 * (j % 2)).ravel(), j.ravel() * math.sqrt(3) / 2] * d
    assert cc.coordination(hexagonal, np.full(144, d)) > 5.0
    assert cc.coordination(square * 1.1, np.full(144, d)) == 0.0
    with pytest.raises(ValueError, match="positions"):
        cc.coordination(np.zeros((3, 3)), np.ones(3))


# ---------------------------------------------------------------- the study
def small_bed():
    return dem.Scene.preset("table_2_3", width_d=12, h0_d=8, settle_time=0.05)


def test_plan_conditions_first_and_estimates_both():
    st = LammpsCrossCheck(small_bed(), gammas=[2.0, 4.0], seeds=(0, 1), cycles=[3, 4],
                          precondition=2, transient=1, samples_per_cycle=100)
    plan = st.plan()
    assert len(plan.requires) == 4                       # (Gamma, seed) conditionings
    parts = [p["part"] for p in plan.points]
    assert parts.count("contacts") == 1 and parts.count("flights") == 12
    assert {p["cycles"] for p in plan.points if p["part"] == "flights"} == {3, 4}
    e, first = plan.estimate(workers=1, rate=1e7), plan.requires.estimate(workers=1, rate=1e7)
    assert e.runs == 17 and e.particle_steps > first.particle_steps > 0
    assert st.needs_lammps()
    dem_only = LammpsCrossCheck(small_bed(), gammas=[2.0], seeds=(0, 2),
                                codes=("dem_verlet", "dem_leapfrog"), contacts=False)
    assert not dem_only.needs_lammps()


@pytest.fixture(scope="module")
def dem_only(tmp_path_factory):
    """A dem-only cross-check (even seeds: dem conditions them; no contacts)."""
    store = tmp_path_factory.mktemp("cc")
    st = LammpsCrossCheck(small_bed(), gammas=[2.0, 4.0], seeds=(0,), cycles=6,
                          precondition=2, transient=1, samples_per_cycle=100,
                          codes=("dem_verlet", "dem_leapfrog"), contacts=False)
    return run_once(st, store)


def test_dem_only_crosscheck_table_summary_and_store(dem_only):
    st, store, res = dem_only
    ok_table(res, 4)
    assert (store / "conditioning.parquet").is_file() and (store / "runs.parquet").is_file()
    assert len(list((store / "series").glob("*.nc"))) == 4
    assert len(list((store / "series").glob("*.data"))) == 3     # 1 settled, 2 conditioned
    s = res.summary()
    assert set(s["flights"]) == {"2", "4"} and "restitution" not in s
    assert "mean" in s["flights"]["2"]["dem_verlet"]                 # period 1 at Gamma 2
    assert "long" in s["flights"]["4"]["dem_leapfrog"]               # period 2 at Gamma 4
    assert len(s["flights"]["4"]["inelastic_ball"]) == 2
    assert "dem_verlet_minus_lammps" not in s["flights"]["2"]
    # both integrators start from the same conditioned bed: close flights at Gamma 2
    a = s["flights"]["2"]["dem_verlet"]["per_seed"][0]["mean"]
    b = s["flights"]["2"]["dem_leapfrog"]["per_seed"][0]["mean"]
    assert a == pytest.approx(b, abs=0.05)


def test_crosscheck_resumes_saves_and_plots(dem_only, tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    res = resumes_and_saves(dem_only, tmp_path, as_json=True)
    assert isinstance(res, CrossCheckResult)
    assert res.plot() is not None
    plt.close("all")


@pytest.mark.parametrize("kw, match", [
    (dict(gammas=[]), "gammas"), (dict(seeds=()), "seeds"), (dict(cycles=0), "cycles"),
    (dict(cycles=[3, 4]), "one per Gamma"), (dict(precondition="x"), "precondition"),
    (dict(transient=6), "transient"), (dict(codes=("lammps", "gromacs")), "codes"),
    (dict(codes=()), "codes"), (dict(samples_per_cycle=10), "samples_per_cycle"),
    (dict(threshold=1.0), "threshold"), (dict(max_gap_samples=-1), "max_gap_samples"),
    (dict(contacts="yes"), "contacts"),
])
def test_crosscheck_bad_input(kw, match):
    study_refuses(LammpsCrossCheck, small_bed(),
                  dict(gammas=[2.0], seeds=(0,), cycles=6, transient=1), kw, match,
                  error=(ValueError, TypeError))


@pytest.mark.parametrize("kw, match", [
    (dict(cycles=0), "cycles"), (dict(codes=("dem_leapfrog",)), "codes"),
    (dict(block_cycles=0), "block_cycles"), (dict(cycles=5, block_cycles=10), "block_cycles"),
    (dict(split=0), "split"), (dict(late=(80, 40)), "late"), (dict(late=(1,)), "late"),
])
def test_compaction_bad_input(kw, match):
    with pytest.raises((ValueError, TypeError), match=match):
        CompactionCrossCheck(small_bed(), **kw)


def test_compaction_dem_only(tmp_path):
    """The Gamma = 4.5 study with dem alone on a small bed: blocks, the fit and
    its residuals; the coordination of a settled bed is that of touching discs."""
    st = CompactionCrossCheck(small_bed(), seeds=(0,), cycles=4, codes=("dem_verlet",),
                              samples_per_cycle=100, block_cycles=2, late=(2, 4))
    res = st.run(tmp_path, workers=1, threads=1, progress=False)
    s = res.summary()
    (run,) = s["runs"]
    assert [b["cycle"] for b in run["blocks"]] == [1, 3]
    z = json.loads(res.table["coordination"].iloc[0])
    assert len(z) == 4 and all(0.0 <= v < 6.0 for v in z) and max(z) > 1.0
    assert math.isfinite(s["fit_long_vs_coordination"]["slope"])
    back = CompactionResult.load(res.save(tmp_path / "c.json")).summary()
    assert json.dumps(back, sort_keys=True) == json.dumps(s, sort_keys=True)


@needs_lmp
def test_crosscheck_with_lammps_pairs_the_codes(tmp_path):
    """Both codes from the same conditioned beds (seed 1 conditioned by LAMMPS),
    with the single contacts: restitution of both codes near the scene's e."""
    st = LammpsCrossCheck(small_bed(), gammas=[2.0], seeds=(0, 1), cycles=6, precondition=2,
                          transient=1, samples_per_cycle=100, codes=("lammps", "dem_verlet"))
    res = st.run(tmp_path, workers=1, threads=1, progress=False)
    s = res.summary()
    g = s["flights"]["2"]
    assert [r["preconditioned_by"] for r in g["lammps"]["per_seed"]] == ["dem_verlet", "lammps"]
    assert g["dem_verlet_minus_lammps"]["mean"]["paired"]["n"] == 2
    assert abs(g["dem_verlet_minus_lammps"]["mean"]["paired"]["mean"]) < 0.05
    for kind in ("wall", "pair"):
        for code in ("dem", "lammps"):
            assert s["restitution"][kind][code]["mean"] == pytest.approx(0.8, abs=0.02)
    assert s["rest"]["dem"]["floor_over_weight"] == pytest.approx(1.0, abs=0.02)
