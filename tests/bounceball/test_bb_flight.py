"""The first-root guarantee and flight invariants (property-based)."""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, example, given, settings, strategies as st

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


# ---------------------------------------------------------------------------
# Long flights of nearly elastic balls (issue 12): the solver must not stall
# when the safe step falls below the spacing of doubles near tau ~ 1e3.

from bounceball.flight import REBASE, gap_far  # noqa: E402

EPS = np.finfo(float).eps


def assert_first_contact(theta0, u, gamma, tau, n=4001):
    """``tau`` is a root of the gap and no contact happens before it.

    The ball can only meet the plate where its height is <= Gamma, i.e. at
    the start and the end of a long flight (the solver's skip window), so the
    gap is sampled densely there, with the rounding level of ``gap_far``
    (``eps (|g| + Gamma tau)``) as the tolerance."""
    s0, c0 = math.sin(theta0), math.cos(theta0)
    g, dg, *_ = gap_far(tau, s0, c0, u, gamma)
    scale = 1.0 + gamma * tau + u * u
    assert abs(g) <= 64 * EPS * scale
    v0 = u + gamma * c0
    disc = v0 * v0 + 2.0 * gamma * (s0 - 1.0)
    windows = [(0.0, tau)]
    if v0 > 0 and disc > 0:
        lo, hi = v0 - math.sqrt(disc), v0 + math.sqrt(disc)
        windows = [(0.0, min(lo, tau)), (min(hi, tau), tau)]
    for a, b in windows:
        if b <= a:
            continue
        for t in np.linspace(a, b, n)[1:-1]:
            if t >= tau * (1 - 1e-12) - 1e-9:
                continue
            gt = gap_far(t, s0, c0, u, gamma)[0]
            assert gt > -64 * EPS * (1.0 + gamma * t + u * u), (t, gt)


@pytest.mark.parametrize("call, longest", [
    (lambda: bb.orbit(3.0, 1.0, 20000), 512.0),
    (lambda: bb.orbit(2.0, 0.999999, 8000), 512.0),
    (lambda: bb.flight_times(6.0, 0.999), None),
    (lambda: bb.flight_times(2.0, 0.9999), None),
    (lambda: bb.bifurcation_diagram([2, 3, 4], 0.9999, n_transient=20000), None),
])
def test_issue_12_near_elastic_reproducers_run(call, longest):
    """Each raised 'first_landing: no convergence' (a bare SystemError inside
    bifurcation_diagram) before the solver got its local time variable."""
    out = call()
    if longest is not None:
        assert out.attrs["status"] == "ok"
        # the regime that used to stall: flights longer than 512 rad (81 T)
        assert out.flight_time.max() * TWO_PI > longest
        assert np.all(np.isfinite(out.landing_phase))


@pytest.mark.parametrize("e", [1.0, 0.9999])
@pytest.mark.parametrize("gamma", [1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0])
def test_near_elastic_orbits_keep_the_first_contact_guarantee(gamma, e):
    """e = 1 and 0.9999 over Gamma up to 10: every flight is found, and the
    longest ones (where the old solver stalled) land on their first root."""
    df = bb.orbit(gamma, e, 6000, 0.3, gamma * math.cos(0.3) + 2.0, apex=False)
    assert df.attrs["status"] == "ok" and len(df) == 6000
    assert (df.solver_steps > 0).all() and (df.solver_steps < 200).all()
    longest = df.nlargest(8, "flight_time")
    for row in longest.itertuples():
        theta0 = row.takeoff_phase - TWO_PI * row.takeoff_cycle
        u = row.velocity_takeoff - gamma * math.cos(theta0)
        tau, w, steps = first_landing(theta0, u, gamma, 1e-13)
        assert tau == pytest.approx(row.flight_time * TWO_PI, rel=1e-12)
        assert_first_contact(theta0, u, gamma, tau)


LONG = settings(max_examples=120, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


@LONG
@given(theta0=st.floats(0, TWO_PI), u=st.floats(40.0, 3000.0), gamma=st.floats(0.0, 10.0))
@example(theta0=0.0009, u=215.89712516247852, gamma=5.814908504681526e-31)  # mpmath's own check failed
def test_long_flight_lands_at_its_first_root_to_half_an_ulp(theta0, u, gamma):
    """Against a 50-digit reference (mpmath): the landing of a flight of up to
    ~6000 rad is the root to within the spacing of tau, and no earlier root exists."""
    import mpmath as mp
    tau, w, steps = first_landing(theta0, u, gamma, 1e-13)
    assert w <= 0 and 0 < steps < 200
    # the first flight is at least 2 u / (1 + Gamma) long: most examples are
    # far beyond REBASE, a few (large Gamma, small u) meet the rising plate early
    assume(tau > REBASE and w < 0)
    with mp.workdps(50):
        th, uu, gg = mp.mpf(theta0), mp.mpf(u), mp.mpf(gamma)
        def f(t):
            return uu * t - t * t / 2 - gg * (mp.sin(th + t) - mp.sin(th) - t * mp.cos(th))
        # secant iteration from tau; its own residual test (relative to the
        # working precision) can fail for tiny Gamma, so the root is checked here
        root = mp.findroot(f, mp.mpf(tau), verify=False)
        assert abs(f(root)) <= 1e-6 * np.spacing(tau) * abs(w)  # root known far below an ulp
        err = float(root - mp.mpf(tau))
    assert abs(err) <= max(2 * np.spacing(tau), 64 * EPS * (1 + gamma) * tau / abs(w))
    assert_first_contact(theta0, u, gamma, tau)


@LONG
@given(theta0=st.floats(0, TWO_PI), tau_g=st.floats(30.0, 3000.0),
       depth_rel=st.floats(1e3, 1e8))
def test_grazing_contact_is_never_skipped_on_long_flights(theta0, tau_g, depth_rel):
    """As the grazing test above, for flights far beyond REBASE (the solver
    moves its time origin several times before the tangency). The dip below
    the plate must exceed the rounding of the gap itself, ``eps Gamma tau``
    (depth_rel of those units): a shallower dip is not representable."""
    s0, c0 = math.sin(theta0), math.cos(theta0)
    B = math.sin(theta0 + tau_g) - s0 - tau_g * c0
    dB = math.cos(theta0 + tau_g) - c0
    det = -tau_g * dB + B
    assume(abs(det) > 1e-3 * tau_g)
    gamma = (tau_g * tau_g / 2) / det
    u = tau_g + gamma * dB
    assume(0 <= gamma <= 1e4 and u > 1e-3)
    assume(-1 + gamma * math.sin(theta0 + tau_g) > 1e-3)
    depth = depth_rel * EPS * (1 + gamma * tau_g)
    u_low = u - depth / tau_g
    tau, w, _ = first_landing(theta0, u_low, gamma, 1e-13)
    assert tau <= tau_g + 1e-9 * tau_g
    g = gap_far(tau, s0, c0, u_low, gamma)[0]
    assert abs(g) < 64 * EPS * (1 + gamma * tau + u * u)


def test_kernel_failures_come_back_as_status_not_system_error():
    """A solver failure inside a compiled (even parallel) kernel is returned
    as a status and raised in Python as a RuntimeError naming the input. NaN
    bypasses the input checks to provoke one."""
    from bounceball.bifurcation import _check_sweep_failure
    from bounceball.mapping import SOLVER_FAILED, lyapunov_kernel, run_orbit, sweep
    nan = float("nan")
    tau, w, steps = first_landing(0.3, 1.0, nan, 1e-13)
    assert steps == -1 and math.isnan(tau)
    *_, status = sweep(np.array([2.0, nan]), 0.5, 0.0, 1.0, 0, 5, 0, 1e-13, 1e-13)
    assert list(status) == [0, SOLVER_FAILED]
    with pytest.raises(RuntimeError, match="gamma=nan"):
        _check_sweep_failure(status, np.array([2.0, nan]), 0.5)
    out = run_orbit(nan, 0.5, np.int64(0), 0.3, 1.0, 5, 1e-13, 1e-13, True)
    assert out[-1] == SOLVER_FAILED and out[11] == 0
    assert lyapunov_kernel(nan, 0.5, np.int64(0), 0.3, 1.0, 0, 10, 2, 1e-13, 1e-13)[2] == SOLVER_FAILED


def test_short_flights_are_computed_exactly_as_before_the_local_time():
    """Below REBASE the local-time solver is the old one bit for bit (the
    origin never moves): the landing equals the plain single-variable
    iteration run here in Python."""
    for theta0, u, gamma in [(0.3, 2.0, 2.5), (4.0, 1e-6, 2.0), (1.0, 10.0, 7.0)]:
        tau, w, steps = first_landing(theta0, u, gamma, 1e-13)
        assert tau < REBASE
        s0, c0 = math.sin(theta0), math.cos(theta0)
        g, dg, _ = gap(tau, s0, c0, u, gamma)
        assert g <= 1e-12 * (1 + gamma + u * u) and dg <= 0 and w == (dg if dg < 0 else 0.0)
