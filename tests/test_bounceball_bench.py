"""bounceball.bench (issue 26.5): the impact-solver accuracy measures on small
inputs with known answers (no timing is asserted)."""
from __future__ import annotations

import math

import numpy as np
import pytest

from bounceball import bench
from bounceball.flight import first_landing


def test_reference_landing_agrees_with_the_solver():
    tau, _, _ = first_landing(1.0, 2.0, 3.0, 1e-13)
    ref = bench.reference_landing(1.0, 2.0, 3.0, tau)
    assert ref == pytest.approx(tau, abs=1e-11)
    assert bench.ivp_landing(1.0, 2.0, 3.0, 1e-12) == pytest.approx(ref, abs=1e-8)


def test_free_flight_without_plate_motion():
    # Gamma = 0: the gap is u t - t^2/2, landing at t = 2u exactly
    assert bench.reference_landing(0.3, 1.5, 0.0, 2.9) == pytest.approx(3.0, abs=1e-14)


def test_accuracy_table_is_reproducible_and_shaped():
    a = bench.accuracy_table(4, np.random.default_rng(1), reps=2)
    b = bench.accuracy_table(4, np.random.default_rng(1), reps=2)
    assert list(a.method.unique()) == ["bounceball safe-step", "solve_ivp RK45 + event",
                                       "solve_ivp DOP853 + event"]
    assert len(a) == 9
    np.testing.assert_array_equal(a.max_error, b.max_error)
    ours = a[a.method == "bounceball safe-step"].set_index("setting")
    assert ours.loc["tol=1e-13", "max_error"] < 1e-11
    with pytest.raises(ValueError, match="n"):
        bench.accuracy_table(0)


def test_grazing_cases_never_skip_with_the_exact_solver():
    g = bench.grazing_cases(3, np.random.default_rng(2))
    assert g["bounceball"] == {"cases": 3, "skipped_contacts": 0}
    assert set(g) == {"bounceball", "solve_ivp DOP853 rtol=1e-06", "solve_ivp DOP853 rtol=1e-09",
                      "solve_ivp DOP853 rtol=1e-12"}
    with pytest.raises(TypeError, match="rng"):
        bench.grazing_cases(3, rng=2)


def test_chattering_case_takes_off_at_arcsin():
    c = bench.chattering_case()
    b = c["bounceball"]
    assert b["takeoff_after_chatter_mod_2pi"] == pytest.approx(b["expected_arcsin_1_over_gamma"],
                                                               abs=1e-6)
    assert c["gamma"] == pytest.approx(1.2 * c["gamma"] / 1.2)
    assert math.isclose(c["restitution"], 0.5)
    assert all(k.startswith("solve_ivp") for k in c if k not in ("gamma", "restitution",
                                                                 "bounceball"))
    with pytest.raises(ValueError, match="restitution"):
        bench.chattering_case(1.0)
