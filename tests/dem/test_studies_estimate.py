"""A study's cost from its store (issue 26: ``estimate()`` gives the cost first):
the runs already finished are left out and the time they took sets the rate;
``calibration`` compares that time with the default rate's estimate. The stores
here are written by hand, with known seconds, so every number is exact."""
from __future__ import annotations

import pandas as pd
import pytest

import dem
from dem.io.sweep import point_key
from dem.studies import PhaseMap
from dem.studies.base import CONTEXT, PARTICLE_STEPS_PER_SECOND, steps_of


def study(gammas=(1.5, 2.5, 3.5)):
    bed = dem.Scene.preset("table_3_1", width_d=20, h0_d=5, settle_time=0.05)
    return PhaseMap(bed, gammas=list(gammas), seeds=(0,), cycles=12, transient=4)


def one_run() -> float:
    sc = study().scene
    return float(sc.n_particles * steps_of(sc, 12, 20))


def write_store(folder, points, seconds, *, clock="total_seconds", threads=None, error=None):
    rows = []
    for i, (p, s) in enumerate(zip(points, seconds)):
        key = point_key({k: v for k, v in p.items() if k not in CONTEXT})
        row = {**{k: v for k, v in p.items() if k not in CONTEXT}, "point_key": key, clock: s,
               "error": error[i] if error else None}
        if threads is not None:
            row["threads"] = threads
        rows.append(row)
    folder.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(rows).to_parquet(folder / "runs.parquet")
    return folder


def test_store_runs_are_left_out_and_set_the_rate(tmp_path):
    st = study()
    done = st.plan().points[:2]
    store = write_store(tmp_path / "s", done, [10.0, 30.0])
    e = st.estimate(workers=1, store=store)
    rate = 2 * one_run() / 40.0
    assert (e.runs, e.done, e.measured) == (1, 2, True)
    assert e.rate == pytest.approx(rate)
    assert e.particle_steps == pytest.approx(one_run())
    assert e.core_seconds == pytest.approx(20.0)            # the remaining run at the measured rate
    assert "2 more in the store" in str(e) and "measured" in str(e)
    # an explicit rate wins over the store's, which still leaves its runs out
    e2 = st.estimate(workers=1, store=store, rate=1e7)
    assert (e2.runs, e2.done, e2.measured) == (1, 2, False)
    assert e2.core_seconds == pytest.approx(one_run() / 1e7)


def test_threads_and_other_clocks_count(tmp_path):
    st = study()
    done = st.plan().points[:1]
    store = write_store(tmp_path / "t", done, [10.0], clock="wall_seconds", threads=2)
    e = st.estimate(workers=1, store=store)
    assert e.rate == pytest.approx(one_run() / 20.0)         # thread seconds: 2 x 10 s


def test_failed_runs_are_not_done(tmp_path):
    st = study()
    pts = st.plan().points[:2]
    store = write_store(tmp_path / "f", pts, [10.0, 10.0], error=[None, "blew up"])
    e = st.estimate(workers=1, store=store)
    assert (e.runs, e.done) == (2, 1)


def test_a_store_without_the_plan_estimates_at_the_default(tmp_path):
    st = study()
    other = study(gammas=(4.5,)).plan().points
    store = write_store(tmp_path / "o", other, [1.0])
    e = st.estimate(workers=1, store=store)
    assert (e.runs, e.done, e.measured) == (3, 0, False)
    assert e.rate == PARTICLE_STEPS_PER_SECOND
    assert st.estimate(workers=1, store=tmp_path / "missing").runs == 3   # nothing created
    assert not (tmp_path / "missing").exists()


def test_calibration_compares_with_the_default(tmp_path):
    st = study()
    store = write_store(tmp_path / "c", st.plan().points, [5.0, 5.0, 5.0])
    c = st.calibration(store)
    assert c["runs"] == 3 and c["thread_seconds"] == pytest.approx(15.0)
    assert c["rate"] == pytest.approx(3 * one_run() / 15.0)
    assert c["ratio"] == pytest.approx(15.0 / (3 * one_run() / PARTICLE_STEPS_PER_SECOND))
    with pytest.raises(ValueError, match="no timed finished run"):
        st.calibration(tmp_path / "empty")
    with pytest.raises(TypeError, match="store"):
        st.calibration(None)


def test_the_hopper_defaults_err_long_of_a_flying_bed():
    """Dense beds run slower than flying ones: the studies say so in their
    default rates (figures/bench_estimate.json)."""
    assert dem.studies.HopperDischarge.rate < dem.studies.Convection.rate < \
        PARTICLE_STEPS_PER_SECOND
    assert dem.studies.ClosedHopper.rate < PARTICLE_STEPS_PER_SECOND
