"""Attractors: stability of detected periodic orbits (issue 12), one
Lyapunov definition with an uncertainty, 'chaotic' vs 'irregular', and the
continuation / multi-start bifurcation diagrams (issue 13)."""
import math

import numpy as np
import pandas as pd
import pytest

import bounceball as bb
from bounceball.mapping import advance, normalize, prepare_start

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


# --- one Lyapunov definition with an uncertainty ------------------------------

def test_the_three_lyapunov_functions_agree_within_their_errors():
    """They gave 0.090, 0.086 and 0.067 at Gamma = 1.6, e = 0.5 with no error
    bar; now all three use one definition and report a standard error."""
    a = bb.lyapunov_exponent(1.6, 0.5)
    b = bb.lyapunov_sweep([1.6], 0.5).iloc[0]
    c = bb.flight_times(1.6, 0.5)
    assert c.kind == "chaotic"
    vals = [(a.value, a.stderr), (b.lyapunov, b.lyapunov_stderr), (c.lyapunov, c.lyapunov_stderr)]
    for v, s in vals:
        assert 0 < s < 0.02 and v > 5 * s
    for (v1, s1), (v2, s2) in [(vals[0], vals[1]), (vals[0], vals[2]), (vals[1], vals[2])]:
        assert abs(v1 - v2) < 4 * math.hypot(s1, s2)


def test_the_standard_error_is_honest():
    """Ten consecutive, non-overlapping stretches of one chaotic trajectory:
    the scatter of their estimates matches the reported standard error
    (within the sampling spread of a standard deviation from 10 values)."""
    n = 4000
    est = [bb.lyapunov_exponent(1.6, 0.5, n_transient=2000 + i * n, n_record=n)
           for i in range(10)]
    values = np.array([x.value for x in est])
    errors = np.array([x.stderr for x in est])
    assert (values > 0).all()
    ratio = values.std(ddof=1) / errors.mean()
    assert 0.4 < ratio < 2.2, ratio
    # and 16x more impacts shrink it about 4x (1/sqrt(n))
    long = bb.lyapunov_exponent(1.6, 0.5, n_record=16 * n)
    assert 0.1 * errors.mean() < long.stderr < 0.45 * errors.mean()


def _benettin(gamma, e, n_transient=2000, n=20000, d0=1e-9):
    """Independent estimate: two nearby trajectories of the exact event loop,
    renormalised each impact (no tangent map involved)."""
    k, th, _ = prepare_start(np.int64(0), 0.0, 0.0, gamma)
    u = 0.0
    for _ in range(n_transient):
        r = advance(k, th, u, gamma, e, 1e-13, 1e-13)
        k, th, u = r[5], r[6], r[7]
    k2, th2, u2 = k, th + d0, u
    total = 0.0
    for _ in range(n):
        r = advance(k, th, u, gamma, e, 1e-13, 1e-13)
        k, th, u = r[5], r[6], r[7]
        r2 = advance(k2, th2, u2, gamma, e, 1e-13, 1e-13)
        k2, th2, u2 = r2[5], r2[6], r2[7]
        assert r[4] == 0 and r2[4] == 0  # bounces only
        dphi = (k2 - k) * TWO_PI + (th2 - th)
        v1, v2 = u + gamma * math.cos(th), u2 + gamma * math.cos(th2)
        d = math.hypot(dphi, v2 - v1)
        total += math.log(d / d0)
        s = d0 / d
        k2, th2 = normalize(k, th + dphi * s)
        u2 = max(v1 + (v2 - v1) * s - gamma * math.cos(th2), 0.0)
    return total / n


def test_tangent_map_exponent_matches_two_trajectory_estimate():
    lam = bb.lyapunov_exponent(1.6, 0.5, n_transient=2000, n_record=20000)
    assert lam.value == pytest.approx(_benettin(1.6, 0.5), abs=max(lam.stderr, 2e-3))


def test_riding_motion_is_superstable():
    lam = bb.lyapunov_exponent(4.0, 0.0)
    assert lam.value == -math.inf and lam.stderr == 0.0
    assert bb.flight_times(4.0, 0.0).lyapunov == -math.inf


# --- vocabulary ---------------------------------------------------------------

def test_chaotic_needs_a_significant_positive_exponent_irregular_does_not():
    chaotic = bb.flight_times(1.6, 0.5)
    assert chaotic.kind == "chaotic" and chaotic.period is None
    assert chaotic.lyapunov > 3 * chaotic.lyapunov_stderr
    # an elastic ball on a KAM torus round the elliptic fixed point: no period,
    # exponent zero within its error -> 'irregular', not 'chaotic'
    ph, v = bb.find_fixed_point(0.5, 1.0)
    torus = bb.flight_times(0.5, 1.0, ph + 0.05, v)
    assert torus.kind == "irregular" and torus.period is None
    assert abs(torus.lyapunov) < max(3 * torus.lyapunov_stderr, 2e-3)


def test_period_counts_drive_cycles_not_flights():
    """Gamma = 5.5, e = 0: one flight every two cycles -> period 2, one flight."""
    att = bb.flight_times(5.5, 0.0)
    assert att.kind == "period-2" and att.period == 2 and att.flights_per_period == 1
    assert att.flight_times.size == 1 and 1 < att.flight_times[0] < 2


# --- bifurcation diagram modes ------------------------------------------------

def _distinct_per_gamma(d):
    return d.groupby("gamma").value.apply(lambda x: np.unique(np.round(x, 6)))


@pytest.fixture(scope="module")
def continuation_e05():
    gs = np.linspace(1.0, 2.0, 51)
    return bb.bifurcation_diagram(gs, 0.5, mode="continuation", n_transient=2000, n_record=64)


def test_continuation_shows_period_doubling_at_gamma_prime_1(continuation_e05):
    """e = 0.5: sweeping down from the chaotic band the diagram follows the
    period-2 branch into the period-1 orbit (flight time exactly T), which
    doubles at the closed-form Gamma'_1 = 1.527 (4.13)."""
    d = continuation_e05
    g1, g1p = bb.thresholds(0.5)
    down = _distinct_per_gamma(d[d.sweep == "down"])
    below = [g for g in down.index if g1 + 0.03 < g < g1p - 0.005]
    above = [g for g in down.index if g1p + 0.005 < g < g1p + 0.1]
    assert len(below) > 10 and len(above) > 3
    for g in below:
        assert down[g] == pytest.approx([1.0], abs=1e-6)
    for g in above:
        assert len(down[g]) == 2 and down[g].sum() == pytest.approx(2.0, abs=1e-5)
    # the change happens within one grid step of Gamma'_1
    first_two = min(g for g in down.index if g > g1 + 0.03 and len(down[g]) == 2)
    assert abs(first_two - g1p) < 0.02 + 1e-9


def test_continuation_shows_hysteresis(continuation_e05):
    """From rest the up sweep stays on the chattering attractor (many flight
    times per cycle); the down sweep stays on period 1: two coexisting
    attractors between Gamma_1 and Gamma'_1."""
    d = continuation_e05
    up = _distinct_per_gamma(d[d.sweep == "up"])
    down = _distinct_per_gamma(d[d.sweep == "down"])
    window = [g for g in up.index if 1.1 < g < 1.5]
    assert all(len(up[g]) > 5 for g in window)
    assert all(len(down[g]) == 1 for g in window)
    assert set(d.sweep) == {"up", "down"} and d.attrs["mode"] == "continuation"


def test_restart_mode_from_rest_hides_the_period_doubling():
    d = bb.bifurcation_diagram(np.linspace(1.1, 1.58, 13), 0.5, n_transient=2000, n_record=64)
    n = _distinct_per_gamma(d).apply(len)
    assert (n > 5).all()  # chattering everywhere: no period-1 / period-2 branch visible
    assert "sweep" not in d and "start" not in d


def test_multistart_finds_coexisting_attractors_and_is_seeded():
    gs = [1.3, 1.4]
    m1 = bb.bifurcation_diagram(gs, 0.5, mode="multistart", n_starts=8, seed=4,
                                n_transient=2000, n_record=32)
    m2 = bb.bifurcation_diagram(gs, 0.5, mode="multistart", n_starts=8, seed=4,
                                n_transient=2000, n_record=32)
    pd.testing.assert_frame_equal(m1, m2)
    assert sorted(set(m1.start)) == list(range(8))
    # start 0 is the given start: identical to restart mode
    r = bb.bifurcation_diagram(gs, 0.5, n_transient=2000, n_record=32)
    s0 = m1[m1.start == 0].drop(columns="start").reset_index(drop=True)
    pd.testing.assert_frame_equal(s0, r, check_like=True)
    for g in gs:
        counts = m1[m1.gamma == g].groupby("start").value.apply(
            lambda x: len(np.unique(np.round(x, 6))))
        assert (counts == 1).any() and (counts > 5).any()  # period 1 and chattering


def test_bad_mode_and_continuation_of_a_resting_ball():
    with pytest.raises(ValueError, match="mode"):
        bb.bifurcation_diagram([2.0], 0.5, mode="sideways")
    d = bb.bifurcation_diagram([0.5, 0.9, 2.0], 0.0, mode="continuation", n_record=8)
    assert d.attrs["resting"] == [0.5, 0.9]
    assert set(d.gamma) == {2.0}


def test_attractors_start_velocity_is_absolute():
    """The documented meaning of the 'velocity0' column: absolute ball
    velocity, so passing the row back to flight_times reaches that attractor."""
    df = bb.attractors(2.0, 0.25, 24, seed=1)
    for row in df.itertuples():
        assert row.velocity0 >= 2.0 * math.cos(row.phase0) - 1e-12  # not below the plate
        att = bb.flight_times(2.0, 0.25, row.phase0, row.velocity0, seed=1)
        assert att.kind == row.kind and tuple(np.round(att.flight_times, 6)) == row.flight_times
    assert np.allclose(df.share_stderr, np.sqrt(df.share * (1 - df.share) / 24))
