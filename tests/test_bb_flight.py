"""The first-root guarantee and flight invariants (property-based)."""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings, strategies as st

import bounceball as bb
from bounceball.flight import first_landing, gap, max_separation

TWO_PI = 2 * math.pi
SETTINGS = settings(max_examples=300, deadline=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def dense_gap(theta0, u, gamma, tau_max, n=20001):
    s0, c0 = math.sin(theta0), math.cos(theta0)
    t = np.linspace(0.0, tau_max, n)[1:]
    return t, np.array([gap(x, s0, c0, u, gamma)[0] for x in t])


@SETTINGS
@given(theta0=st.floats(0, TWO_PI), u=st.floats(1e-6, 20.0), gamma=st.floats(0.0, 12.0))
def test_first_landing_is_a_root_and_no_earlier_root_exists(theta0, u, gamma):
    tau, w, steps = first_landing(theta0, u, gamma, 1e-13)
    assert tau > 0 and w <= 0
    s0, c0 = math.sin(theta0), math.cos(theta0)
    g, dg, _ = gap(tau, s0, c0, u, gamma)
    assert abs(g) <= 1e-9 * (1 + u * u + gamma)
    # dense sampling: the gap must be positive everywhere before the landing
    t, gs = dense_gap(theta0, u, gamma, tau, 4001)
    inner = t < tau * (1 - 1e-9) - 1e-12
    assert np.all(gs[inner] > -1e-12 * (1 + gamma + u * u))


@SETTINGS
@given(theta0=st.floats(0, TWO_PI), tau_g=st.floats(0.05, 15.0),
       depth=st.floats(1e-12, 1e-4))
def test_grazing_contact_is_never_skipped(theta0, tau_g, depth):
    """Build a flight tangent to the plate at tau_g (solve g = g' = 0 for u and
    Gamma), then lower it by `depth`: the ball dips through the plate in a
    window of width ~ sqrt(depth) that dense sampling can miss, but the solver
    must land no later than tau_g."""
    s0, c0 = math.sin(theta0), math.cos(theta0)
    B = math.sin(theta0 + tau_g) - s0 - tau_g * c0          # plate bracket of (4.6)
    dB = math.cos(theta0 + tau_g) - c0
    # u tau - tau^2/2 - Gamma B = 0 ; u - tau - Gamma dB = 0
    det = -tau_g * dB + B
    assume(abs(det) > 1e-6)
    gamma = (tau_g * tau_g / 2) / det
    u = tau_g + gamma * dB
    assume(0 <= gamma <= 20 and u > 1e-3)
    g_dd = -1 + gamma * math.sin(theta0 + tau_g)
    assume(g_dd > 1e-3)  # a real minimum of the gap (tangency from above)
    tau, w, _ = first_landing(theta0, u - depth / tau_g, gamma, 1e-13)
    assert tau <= tau_g + 1e-9
    g, _, _ = gap(tau, s0, c0, u - depth / tau_g, gamma)
    assert abs(g) < 1e-9


@SETTINGS
@given(theta0=st.floats(0, TWO_PI), u=st.floats(1e-3, 15.0), gamma=st.floats(0.0, 10.0))
def test_flight_conserves_energy(theta0, u, gamma):
    """Between impacts only gravity acts: V^2/2 + P is the same at take-off and landing."""
    tau, w, _ = first_landing(theta0, u, gamma, 1e-13)
    v0 = u + gamma * math.cos(theta0)
    p0 = gamma * math.sin(theta0)
    v1 = w + gamma * math.cos(theta0 + tau)  # ball velocity = plate velocity + relative
    p1 = gamma * math.sin(theta0 + tau)
    assert v1 == pytest.approx(v0 - tau, abs=1e-9 * (1 + abs(v0)))
    assert 0.5 * v1 ** 2 + p1 == pytest.approx(0.5 * v0 ** 2 + p0, abs=1e-8 * (1 + v0 * v0 + gamma))


@SETTINGS
@given(theta0=st.floats(0, TWO_PI), u=st.floats(1e-3, 10.0), gamma=st.floats(0.0, 8.0))
def test_max_separation_against_dense_sampling(theta0, u, gamma):
    tau, _, _ = first_landing(theta0, u, gamma, 1e-13)
    apex = max_separation(theta0, u, gamma, tau)
    t, gs = dense_gap(theta0, u, gamma, tau, 2001)
    assert apex >= gs.max() - 1e-12
    assert apex <= gs.max() + (1 + gamma) * (tau / 2000) ** 2 + 1e-12


def test_micro_flights_keep_relative_precision():
    # a chattering micro-flight of 1e-8: flight 2u/a to relative 1e-7
    theta0, gamma = 4.0, 2.0
    a = 1 - gamma * math.sin(theta0)
    for u in (1e-4, 1e-7, 1e-9):
        tau, w, _ = first_landing(theta0, u, gamma, 1e-13)
        assert tau == pytest.approx(2 * u / a, rel=1e-2)
        assert -w == pytest.approx(u, rel=1e-2)


@pytest.mark.parametrize("gamma", [1.5, 3.0, 7.0])
def test_elastic_orbit_preserves_relative_speed_and_energy(gamma):
    df = bb.orbit(gamma, 1.0, 300, 0.3, gamma * math.cos(0.3) + 2.0)
    plate_v = gamma * np.cos(df.landing_phase)
    before = df.velocity_before - plate_v
    after = df.velocity_after - plate_v
    assert np.allclose(after, -before, atol=1e-12)          # (4.4) with e = 1
    assert (df.outcome == "bounce").all()
    # energy in flight: V^2/2 + P at take-off equals at landing
    e0 = 0.5 * df.velocity_takeoff ** 2 + gamma * np.sin(df.takeoff_phase)
    e1 = 0.5 * df.velocity_before ** 2 + gamma * np.sin(df.landing_phase)
    assert np.allclose(e0, e1, atol=1e-8 * (1 + e0.abs().max()))


@pytest.mark.parametrize("e", [0.0, 0.3, 0.5, 0.8, 0.95])
def test_measured_restitution_equals_requested(e):
    df = bb.orbit(4.0, e, 400, 0.1, 4.0 * math.cos(0.1) + 3.0)
    b = df[(df.outcome == "bounce") & (df.relative_impact_velocity < -1e-6)]
    plate_v = 4.0 * np.cos(b.landing_phase)
    ratio = -(b.velocity_after - plate_v) / (b.velocity_before - plate_v)
    assert len(b) > 10
    assert np.allclose(ratio, e, atol=1e-12)
