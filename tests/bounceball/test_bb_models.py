"""Two-ball kink model (ch. 7.2) and hopper discharge (8.1)-(8.6)."""
import math

import numpy as np
import pytest

import bounceball as bb
from bounceball import hopper


def test_kinks_only_after_period_doubling():
    g_pd = bb.thresholds(0.0)[1]
    for g in (2.0, 3.0, 3.5, g_pd - 0.02):
        assert not bb.kink_possible(g)
    for g in (g_pd + 0.05, 4.0, 5.0, 6.0):
        assert bb.kink_possible(g)


def test_two_ball_frame():
    m = bb.two_ball(4.0, 0.0, 2 * math.pi, n_cycles=2)
    assert list(m.frame.columns) == ["phase", "plate", "ball_a", "ball_b"]
    assert (m.frame.ball_a >= m.frame.plate - 1e-9).all()
    assert m.out_of_phase and m.max_height_difference > 0.1


def test_hopper_rest_and_limits():
    assert hopper.discharge_ratio(0.0, 0.1) == pytest.approx(1.0, abs=1e-12)
    # (8.6) below 1 g: mean of sqrt(1 - Gamma sin phi) < 1 by Jensen
    r = [hopper.discharge_ratio(g, 0.1) for g in (0.3, 0.6, 0.9)]
    assert all(x < 1 for x in r) and r[0] > r[1] > r[2]
    # (8.5) joins (8.6) continuously at Gamma = 1 (the flight vanishes)
    assert hopper.discharge_ratio(1.0 + 1e-7, 0.2) == pytest.approx(hopper.discharge_ratio(1.0, 0.2),
                                                                    abs=1e-3)
    # falls with Gamma above 1
    r = [hopper.discharge_ratio(g, 0.2) for g in (1.2, 1.6, 2.0, 2.4)]
    assert all(a > b for a, b in zip(r, r[1:]))


def test_hopper_phases_from_inelastic_ball():
    phi0, phi1 = hopper.takeoff_landing(2.0)
    assert phi0 == pytest.approx(math.pi / 6)
    # landing: the parabola from (phi0, Gamma cos phi0) meets Gamma sin phi
    v0 = 2.0 * math.cos(phi0)
    p1 = 2.0 * math.sin(phi0) + v0 * (phi1 - phi0) - 0.5 * (phi1 - phi0) ** 2
    assert p1 == pytest.approx(2.0 * math.sin(phi1), abs=1e-10)


def test_hopper_goes_past_where_the_landing_leaves_the_cycle():
    """Changed with issue 30: the model used to refuse Gamma above
    validity_limit() (landing after 2 pi); it now follows the bed's landing into
    the next cycle and its longer flights (tests/bounceball/test_bb_hopper.py),
    up to MODEL_GAMMA_MAX, and refuses only beyond that."""
    lim = hopper.validity_limit()
    assert 2.5 < lim < math.sqrt(math.pi ** 2 + 1)
    assert 0 < hopper.discharge_ratio(lim + 0.01, 0.05) < hopper.discharge_ratio(lim, 0.05)
    with pytest.raises(ValueError, match="gamma must be in"):
        hopper.discharge_ratio(hopper.MODEL_GAMMA_MAX + 0.01, 0.05)
    c = hopper.discharge_curve(np.linspace(0, 8, 81), 0.1)
    assert c.ratio.notna().all() and c.gamma.max() == pytest.approx(6.5)
    assert min(c.attrs["outside"]) == pytest.approx(6.6)


def test_beverloo_rate():
    base = hopper.discharge_rate(0.0, 0.1, bulk_density=1500.0, outlet_diameter=0.01,
                                 particle_diameter=1e-3)
    assert base == pytest.approx(0.58 * 1500 * math.sqrt(9.81) * (0.01 - 1.4e-3) ** 2.5)
    with pytest.raises(ValueError, match="outlet_diameter"):
        hopper.discharge_rate(0.0, 0.1, bulk_density=1500.0, outlet_diameter=1e-3,
                              particle_diameter=1e-3)


# --- silent swallowing (issue 12) and small surprises (issue 13) ----------------

@pytest.mark.parametrize("dphi", [float("nan"), -1.0, 0.0, float("inf"), "0.1", 7.0])
def test_discharge_curve_refuses_bad_dphi(dphi):
    """It returned an empty frame and filed every Gamma as 'outside the model'."""
    with pytest.raises(ValueError, match="dphi"):
        hopper.discharge_curve([1.5, 2.0], dphi)
    with pytest.raises(ValueError, match="dphi"):
        hopper.discharge_ratio(2.0, dphi)


@pytest.mark.parametrize("gammas", [["x"], "2.0", [], [[1.0, 2.0]], [1.0, float("nan")], [-1.0]])
def test_discharge_curve_refuses_bad_gammas(gammas):
    with pytest.raises(ValueError, match="gammas"):
        hopper.discharge_curve(gammas, 0.1)


def test_validity_limit_uses_dphi():
    """It ignored dphi: the limit is where phi_1 + dphi = 2 pi. Since issue 30
    it only marks where (8.5) as written (one cycle [0, 2 pi)) ends: the model
    goes on past it without a jump."""
    lims = [hopper.validity_limit(d) for d in (0.0, 0.05, 0.2, 0.5)]
    assert all(a > b for a, b in zip(lims, lims[1:]))
    for d, lim in zip((0.0, 0.05, 0.2, 0.5), lims):
        assert hopper.takeoff_landing(lim)[1] + d == pytest.approx(2 * math.pi, abs=1e-10)
        d = max(d, 1e-9)
        inside, past = hopper.discharge_ratio(lim - 1e-6, d), hopper.discharge_ratio(lim + 1e-3, d)
        assert 0 < past < inside and inside - past < 1e-2
    c = hopper.discharge_curve(np.linspace(0.5, 3.0, 26), 0.2)
    assert c.attrs["limit"] == hopper.MODEL_GAMMA_MAX and c.attrs["outside"] == []
    assert c.gamma.max() == 3.0 and c.gamma.max() > lims[2]
    # the condition holds at the limit itself, not just above it
    for d in (1e-9, 1e-3, 0.05, 0.2, 0.5, 1.0, 2.0):
        lim = hopper.validity_limit(d)
        assert hopper.takeoff_landing(lim)[1] + d <= 2 * math.pi
        assert hopper.takeoff_landing(math.nextafter(lim, 10.0))[1] + d > 2 * math.pi - 1e-12
        assert 0.0 < hopper.discharge_ratio(lim, d) < 1.0
    # dphi -> 0: the limit tends to where the flight alone fills the cycle, from below
    small = [hopper.validity_limit(d) for d in (1e-2, 1e-4, 1e-6)]
    assert all(a < b for a, b in zip(small, small[1:])) and small[-1] < lims[0]
    assert lims[0] - small[-1] < 1e-5
    with pytest.raises(ValueError, match="dphi"):
        hopper.validity_limit(-0.1)
    with pytest.raises(ValueError, match="dphi"):
        hopper.validity_limit(6.0)  # no Gamma > 1 leaves room for so long an impact
