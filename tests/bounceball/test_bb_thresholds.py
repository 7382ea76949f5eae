"""Closed forms (4.10)-(4.13), (7.4)-(7.5) against the thesis's numbers, the
symbolic derivation and the numerical map."""
import math

import numpy as np
import pytest

import bounceball as bb
from bounceball.symbolic import derive


@pytest.mark.parametrize("e, m, g_m, g_pd", [
    (0.25, 1, 1.89, 2.32),   # ch. 4.2, fig 4.6
    (0.0, 1, 3.14, 3.72),    # ch. 7.2: 3.1 < Gamma < 3.7
    (0.0, 2, 6.28, None),    # Gamma_2 = 6.3
    (0.25, 2, 3.77, None),   # "second bifurcation ... 3.77"
    (0.25, 3, 5.66, None),   # "third ... 5.66"
])
def test_thresholds_match_thesis(e, m, g_m, g_pd):
    got_m, got_pd = bb.thresholds(e, m)
    assert got_m == pytest.approx(g_m, abs=0.006)
    if g_pd is not None:
        assert got_pd == pytest.approx(g_pd, abs=0.006)


@pytest.mark.parametrize("m", [1, 2, 3])
def test_inelastic_limit(m):
    g_m, g_pd = bb.thresholds(0.0, m)
    assert g_m == pytest.approx(m * math.pi, rel=1e-15)            # (7.4)
    assert g_pd == pytest.approx(math.sqrt(m * m * math.pi ** 2 + 4), rel=1e-15)  # (7.5)


def test_symbolic_matches_closed_forms():
    d = derive()
    S = d.symbols
    for e in np.linspace(0.0, 1.0, 11):
        for m in (1, 2, 5):
            subs = {S["e"]: e, S["m"]: m}
            g_m, g_pd = bb.thresholds(e, m)
            assert float(d.gamma_saddle_node.subs(subs)) == pytest.approx(g_m, abs=1e-10)
            assert float(d.gamma_period_doubling.subs(subs)) == pytest.approx(g_pd, abs=1e-10)
            assert float(d.fixed_velocity.subs(subs)) == pytest.approx(m * math.pi, abs=1e-12)
            # Jacobian at a fixed point: symbolic vs the numeric closed form
            gamma = g_m + 0.7
            s = math.sqrt(gamma ** 2 - g_m ** 2)
            Js = np.array(d.jacobian_fixed.subs({**subs, S["s"]: s}).evalf(), dtype=float)
            assert np.allclose(Js, bb.jacobian(gamma, e, m), atol=1e-10, rtol=0)
            assert np.linalg.det(Js) == pytest.approx(e * e, abs=1e-10)


def test_closed_form_jacobian_matches_finite_differences_of_the_map():
    for e, gamma in [(0.25, 2.0), (0.5, 1.2), (0.8, 0.5), (0.9, 0.3)]:
        ph, v = bb.find_fixed_point(gamma, e, 1)
        fp = bb.fixed_points(gamma, e, 1)
        node = fp[fp.branch == 1].iloc[0]
        assert ph == pytest.approx(node.phase, abs=1e-10)
        assert v == pytest.approx(math.pi, abs=1e-10)
        J = bb.map_jacobian(ph, v, gamma, e)
        assert np.allclose(J, bb.jacobian(gamma, e), atol=2e-6)


@pytest.mark.parametrize("e", [0.1, 0.25, 0.5, 0.8])
def test_numeric_period_doubling_threshold_matches_4_13(e):
    assert bb.stability_boundary(e) == pytest.approx(bb.thresholds(e)[1], abs=1e-8)


@pytest.mark.parametrize("e", [0.25, 0.5])
def test_orbits_change_period_across_gamma_prime(e):
    g_m, g_pd = bb.thresholds(e)
    fp = bb.fixed_points(0.5 * (g_m + g_pd), e)
    assert fp[fp.branch == 1].physical.iloc[0] and fp[fp.branch == 1].stable.iloc[0]
    ph = fp[fp.branch == 1].phase.iloc[0]
    below = bb.flight_times(g_pd - 0.01, e, ph + 0.01, math.pi + 0.01, n_transient=20000)
    assert below.kind == "period-1"
    assert below.flight_times == pytest.approx([1.0], abs=1e-9)
    above = bb.flight_times(g_pd + 0.01, e, ph + 0.01, math.pi + 0.01, n_transient=20000)
    assert above.kind == "period-2"
    assert len(above.flight_times) == 2 and above.flight_times.sum() == pytest.approx(2.0, abs=1e-9)


def test_inelastic_period_one_is_physical_only_between_sqrt_pi2_plus_1_and_gamma_prime():
    lo = math.sqrt(math.pi ** 2 + 1)
    for gamma, physical in [(3.2, False), (lo + 0.01, True), (3.7, True)]:
        fp = bb.fixed_points(gamma, 0.0)
        assert bool(fp[fp.branch == 1].physical.iloc[0]) is physical
    # the saddle branch (sin phi* < 0) is never a physical e = 0 motion
    assert not bb.fixed_points(3.5, 0.0).query("branch == -1").physical.any()
    att = bb.flight_times(3.5, 0.0)
    assert att.kind == "period-1" and att.flight_times == pytest.approx([1.0], abs=1e-9)


def test_fixed_point_passing_through_plate_is_flagged():
    # e = 0.5, Gamma = 8: the saddle branch (sin phi* < 0) takes off into the
    # rising plate and meets it long before the 1 T of the fixed point
    fp = bb.fixed_points(8.0, 0.5, m=1)
    saddle = fp[fp.branch == -1].iloc[0]
    assert not saddle.physical and "meets the plate" in saddle.reason
    node = fp[fp.branch == 1].iloc[0]
    assert node.physical and not node.stable  # far above Gamma'_1: unstable but physical
    # and the flagged early contact is real: the solver's first landing is early
    from bounceball.flight import first_landing
    tau, _, _ = first_landing(saddle.phase, saddle.relative_velocity, 8.0, 1e-13)
    assert tau < 0.5 * 2 * math.pi


def test_no_fixed_points_below_gamma_m():
    assert bb.fixed_points(1.0, 0.25).empty
    with pytest.raises(ValueError, match="gamma"):
        bb.jacobian(1.0, 0.25)


def test_restitution_from_threshold():
    # thesis ch. 4.4: e ~ 0.27 from Gamma_c = 1.8; it is the saddle-node formula (4.12)
    assert bb.restitution_from_threshold(1.8, "saddle-node") == pytest.approx(0.27, abs=0.005)
    assert bb.restitution_from_threshold(1.8, "period-doubling") == pytest.approx(0.398, abs=0.002)
    for e in (0.0, 0.3, 0.7, 0.95):
        for m in (1, 2):
            g_m, g_pd = bb.thresholds(e, m)
            assert bb.restitution_from_threshold(g_m, "saddle-node", m) == pytest.approx(e, abs=1e-12)
            assert bb.restitution_from_threshold(g_pd, "period-doubling", m) == pytest.approx(e, abs=1e-9)
    with pytest.raises(ValueError, match="gamma_c"):
        bb.restitution_from_threshold(4.0, "saddle-node")
    with pytest.raises(ValueError, match="kind"):
        bb.restitution_from_threshold(1.8, "hopf")


def test_lyapunov_at_stable_focus_is_log_e():
    # complex multipliers of modulus sqrt(det J) = e: exponent log(e) per impact
    for e, gamma in [(0.5, 1.3), (0.8, 0.6)]:
        lam = bb.lyapunov_exponent(gamma, e, *bb.find_fixed_point(gamma, e), n_record=20000)
        assert lam.value == pytest.approx(math.log(e), abs=2e-3)
        # and the block standard error covers the (tiny) finite-record deviation
        assert abs(lam.value - math.log(e)) <= 4 * lam.stderr + 1e-4


@pytest.mark.parametrize("e", [0.05, 0.5, 0.9, 1.0])
@pytest.mark.parametrize("m", [2, 3, 10, 100])
def test_numeric_period_doubling_of_the_period_m_branch(e, m):
    """A period-m fixed point (4.8) is one flight of m cycles. find_fixed_point
    used to compose m flights (the period-1 motion repeated), so
    stability_boundary failed for every m >= 2; with the one-flight map it
    reproduces (4.13) for any m."""
    ph, v = bb.find_fixed_point(bb.thresholds(e, m)[0] + 0.3 * (
        bb.thresholds(e, m)[1] - bb.thresholds(e, m)[0]), e, m)
    assert v == pytest.approx(m * math.pi, rel=1e-9)
    assert bb.stability_boundary(e, m) == pytest.approx(bb.thresholds(e, m)[1], rel=1e-8)
