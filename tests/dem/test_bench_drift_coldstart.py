"""dem.bench.drift (two engines' trajectories compared) and dem.bench.coldstart
(a sweep's CPU time read over its process tree): the measures on inputs with
known answers; the subprocess runs themselves are benchmarks, not tests."""
from __future__ import annotations

import os

import numpy as np
import pytest

from dem.bench.coldstart import cold_sweep, tree_cpu
from dem.bench.drift import drift_rows


def states(pos, vel, d=2.0, m=5):
    return {"d": np.array(d), f"pos_{m}": np.asarray(pos, float),
            f"vel_{m}": np.asarray(vel, float)}


def test_identical_states_have_no_drift():
    pos, vel = [[0.0, 0.0], [1.0, 2.0]], [[1.0, 0.0], [0.0, 1.0]]
    (row,) = drift_rows(states(pos, vel), states(pos, vel), [5])
    assert row == {"steps": 5, "max_dpos_d": 0.0, "rms_dpos_d": 0.0, "rms_dvel_rel": 0.0,
                   "identical": True}


def test_drift_in_diameters_and_relative_speed():
    a = states([[0.0, 0.0], [3.0, 4.0]], [[1.0, 0.0], [0.0, 2.0]])
    b = states([[0.0, 0.0], [0.0, 0.0]], [[1.0, 0.0], [0.0, 1.0]])
    (row,) = drift_rows(a, b, [5])
    assert row["max_dpos_d"] == pytest.approx(2.5)              # |(3, 4)| = 5 over d = 2
    assert row["rms_dpos_d"] == pytest.approx(np.sqrt(2.5 ** 2 / 2))
    assert row["rms_dvel_rel"] == pytest.approx(np.sqrt(0.5) / 1.0)   # b's rms speed is 1
    assert row["identical"] is False


def test_tree_cpu_reads_this_process():
    burn = sum(i * i for i in range(200_000))
    seen = tree_cpu(os.getpid(), {})
    assert burn > 0 and os.getpid() in seen and seen[os.getpid()] > 0.0
    assert tree_cpu(2 ** 22 + 12345, {}) == {}               # no such process: nothing


def test_cold_sweep_refuses_an_unknown_kind():
    with pytest.raises(ValueError, match="how must be 'local' or 'dask'"):
        cold_sweep(True, "mpi")
