"""Attractors: stability of detected periodic orbits (issue 12)."""
import math

import numpy as np
import pytest

import bounceball as bb

TWO_PI = 2 * math.pi


# --- flight_times on an unstable periodic orbit ------------------------------

def _unstable_period_one():
    fp = bb.fixed_points(2.4, 0.25).query("branch == 1").iloc[0]
    assert not fp.stable and fp.physical  # above Gamma'_1 = 2.32: unstable
    return fp


def test_start_on_an_unstable_fixed_point_is_kicked_off_it():
    """Gamma = 2.4, e = 0.25 from the period-1 fixed point: rounding keeps the
    orbit exactly on it, and it used to be reported as a 'period-1'
    attractor with Lyapunov exponent +0.19."""
    fp = _unstable_period_one()
    att = bb.flight_times(2.4, 0.25, fp.phase, fp.velocity)
    assert att.kicks >= 1
    assert att.kind != "period-1"
    if att.period is not None:
        assert att.lyapunov < 0          # a periodic attractor is stable
    # the motion it reaches is the one a nearby start reaches (period 2 here)
    near = bb.flight_times(2.4, 0.25, fp.phase + 1e-4, fp.velocity)
    assert att.signature() == near.signature() and near.kicks == 0
    # seeded: the same seed gives the same answer
    again = bb.flight_times(2.4, 0.25, fp.phase, fp.velocity)
    assert again.signature() == att.signature() and again.kicks == att.kicks
    assert again.lyapunov == att.lyapunov


def test_without_kicks_the_orbit_is_labelled_unstable_with_its_exact_exponent():
    """Known case: the exponent of the period-1 orbit is log|largest
    multiplier| of the closed-form Jacobian (4.10)-(4.13)."""
    fp = _unstable_period_one()
    att = bb.flight_times(2.4, 0.25, fp.phase, fp.velocity, max_kicks=0)
    assert att.kind == "unstable-period-1" and att.period == 1
    mult = np.max(np.abs(np.linalg.eigvals(bb.jacobian(2.4, 0.25))))
    assert att.lyapunov == pytest.approx(math.log(mult), abs=1e-6)
    assert att.lyapunov > 0.18


@pytest.mark.parametrize("gamma, e", [(2.4, 0.25), (1.8, 0.5), (3.0, 0.8), (4.0, 0.5)])
def test_no_periodic_attractor_has_a_positive_exponent(gamma, e):
    fp = bb.fixed_points(gamma, e).query("branch == 1").iloc[0]
    for start in [(fp.phase, fp.velocity), (0.0, None), (1.0, gamma * math.cos(1.0) + 1.0)]:
        att = bb.flight_times(gamma, e, *start)
        if att.kind.startswith("period-"):
            assert att.lyapunov <= 1e-9, (start, att)
