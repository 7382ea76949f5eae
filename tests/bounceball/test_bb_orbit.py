"""Orbits: sticking, chattering, period detection, bad input."""
import math

import numpy as np
import pandas as pd
import pytest

import bounceball as bb
from bounceball.orbit import ORBIT_COLUMNS

TWO_PI = 2 * math.pi


def test_orbit_frame_has_documented_columns():
    df = bb.orbit(2.5, 0.5, 20)
    assert list(df.columns) == list(ORBIT_COLUMNS)
    assert len(df) == 20 and df.attrs["status"] == "ok"
    # flights chain: each take-off is the previous landing plus the ride
    assert np.allclose(df.takeoff_phase.iloc[1:].to_numpy(),
                       (df.landing_phase + TWO_PI * df.ride_time).iloc[:-1].to_numpy(), atol=1e-9)
    assert np.allclose(df.flight_time, (df.landing_phase - df.takeoff_phase) / TWO_PI)


@pytest.mark.parametrize("gamma", [1.5, 2.0, 3.0])
def test_inelastic_ball_rides_and_leaves_where_7_3_says(gamma):
    df = bb.orbit(gamma, 0.0, 10)
    ta = math.asin(1 / gamma)
    sticks = df.outcome == "stick"
    assert sticks.all()
    # every take-off after riding is where -Gamma sin(phi) falls below -1
    assert np.allclose(np.mod(df.takeoff_phase, TWO_PI), ta, atol=1e-14)
    # it leaves with the plate's velocity
    assert np.allclose(df.velocity_takeoff, gamma * np.cos(ta), atol=1e-12)


def test_inelastic_landing_in_leave_zone_takes_off_at_once():
    # Gamma = 4: the period-2 motion lands where Gamma sin(phi) > 1 and leaves again
    df = bb.orbit(4.0, 0.0, 40).iloc[10:]
    imm = df[df.outcome == "bounce"]
    assert len(imm) > 0
    assert np.all(4.0 * np.sin(imm.landing_phase) > 1.0)
    assert np.allclose(imm.ride_time, 0.0)


@pytest.mark.parametrize("e, gamma", [(0.25, 1.8), (0.5, 2.0), (0.8, 1.05), (0.7, 1.5), (0.5, 0.8)])
def test_complete_chattering_terminates_and_takes_off_per_7_3(e, gamma):
    df = bb.orbit(gamma, e, 400, 0.2, gamma * math.cos(0.2) + 0.5)
    ch = df[df.outcome.isin(["chatter", "rest"])]
    assert len(ch) >= 1
    if gamma <= 1:
        assert df.attrs["status"] == "came to rest" and df.outcome.iloc[-1] == "rest"
        return
    # after the accumulation the ball rides and leaves at arcsin(1/Gamma)
    nxt = df.index.get_indexer(ch.index) + 1
    nxt = nxt[nxt < len(df)]
    assert np.allclose(np.mod(df.takeoff_phase.iloc[nxt], TWO_PI), math.asin(1 / gamma), atol=1e-14)
    # the impact velocities before the jump decay geometrically by e
    first = df.index.get_loc(ch.index[0])
    w = df.relative_impact_velocity.iloc[first - 5:first + 1].to_numpy()
    assert np.allclose(w[1:] / w[:-1], e, rtol=1e-3)


def test_chatter_sum_agrees_with_explicit_impacts():
    """Summing the chattering series in closed form must land where following
    the impacts one by one (much stricter tolerance) lands."""
    gamma, e = 1.8, 0.25
    fast = bb.orbit(gamma, e, 60, 0.0, None)
    slow = bb.orbit(gamma, e, 600, 0.0, None, chatter_tol=1e-22)
    f_acc = (fast.landing_phase + TWO_PI * fast.ride_time)[fast.outcome == "chatter"].iloc[0]
    # accumulation point of the explicit sequence: landing phases converge to it
    s = slow[slow.takeoff_phase < f_acc + 1.0]
    last = s[s.outcome == "chatter"]
    s_acc = (last.landing_phase + TWO_PI * last.ride_time).iloc[0]
    assert s_acc == pytest.approx(f_acc, abs=1e-9)
    # and the accumulation time itself: both runs agree on the chatter end phase
    f_end = fast.landing_phase[fast.outcome == "chatter"].iloc[0]
    assert (slow.landing_phase < f_end + 1e-6).sum() > (fast.landing_phase < f_end + 1e-6).sum()


def test_resting_ball_below_one_g_never_leaves():
    df = bb.orbit(0.9, 0.5, 100)
    assert df.empty and df.attrs["status"] == "never leaves the plate"
    att = bb.flight_times(0.9, 0.5)
    assert att.kind == "rest" and att.flight_times.size == 0
    d = bb.bifurcation_diagram([0.5, 0.99, 2.0], 0.0)
    assert d.attrs["resting"] == [0.5, 0.99]
    assert (d.gamma == 2.0).all()


@pytest.mark.parametrize("call", [
    lambda: bb.orbit(2.0, 1.5, 10),
    lambda: bb.orbit(2.0, -0.1, 10),
    lambda: bb.orbit(-1.0, 0.5, 10),
    lambda: bb.orbit(float("nan"), 0.5, 10),
    lambda: bb.orbit(2.0, float("nan"), 10),
    lambda: bb.orbit(2.0, 0.5, 0),
    lambda: bb.orbit(2.0, 0.5, 10, 0.0, -5.0),
    lambda: bb.thresholds(0.5, m=0),
    lambda: bb.thresholds(1.2),
    lambda: bb.fixed_points(2.0, 0.5, m=0),
    lambda: bb.bifurcation_diagram([1.0, -2.0], 0.5),
    lambda: bb.bifurcation_diagram([1.0, 2.0], 0.5, quantity="colour"),
    lambda: bb.flight_times(2.0, 0.5, n_record=1),
    lambda: bb.hopper.discharge_ratio(2.0, -0.1),
])
def test_bad_input_raises_value_error_naming_parameter(call):
    with pytest.raises(ValueError) as exc:
        call()
    msg = str(exc.value)
    assert any(name in msg for name in ("gamma", "restitution", "n_impacts", "m ", "m must",
                                        "velocity0", "quantity", "n_record", "dphi"))


def test_inelastic_flight_time_curve_fig_7_4():
    # Gamma < sqrt(pi^2 + 1): one flight shorter than T, repeated every cycle
    a = bb.flight_times(2.0, 0.0)
    assert a.kind == "period-1" and a.flight_times.size == 1 and a.flight_times[0] < 1
    # between Gamma'_1 and Gamma*_1: two flight times, one > T, one < T, sum < 2T
    # (the ball rides the plate for the rest of the two cycles)
    b = bb.flight_times(4.0, 0.0)
    assert b.kind == "period-2" and b.flight_times.size == 2
    assert b.flight_times[0] < 1 < b.flight_times[1]
    assert b.flight_times.sum() < 2.0 and b.sticks
    # between Gamma*_1 and Gamma_2: a single flight time < 2T, repeating every 2 cycles
    c = bb.flight_times(5.5, 0.0)
    assert c.kind == "period-2" and c.flight_times.size == 1 and 1 < c.flight_times[0] < 2
    # thesis values of the characteristic Gammas
    assert bb.gamma_star() == pytest.approx(4.6, abs=0.01)
    assert bb.gamma_flight_reaches_period() == pytest.approx(math.sqrt(math.pi ** 2 + 1), abs=1e-10)


def test_gamma_star_is_where_two_flight_times_merge():
    gs = bb.gamma_star()
    assert bb.flight_times(gs - 0.02, 0.0).flight_times.size == 2
    assert bb.flight_times(gs + 0.02, 0.0).flight_times.size == 1


def test_attractors_sampling_is_seeded_and_finds_coexistence():
    a1 = bb.attractors(2.0, 0.5, 24, seed=3)
    a2 = bb.attractors(2.0, 0.5, 24, seed=3)
    pd.testing.assert_frame_equal(a1, a2)
    assert a1.share.sum() == pytest.approx(1.0)
    # e = 0.25 between Gamma_1 and Gamma'_1: the chattering motion (repeats each
    # cycle) coexists with the period-1 fixed point (one flight of exactly T)
    co = bb.attractors(2.0, 0.25, 48, seed=1)
    assert len(co) == 2
    assert (co.kind == "period-1").all()
    fixed = co[~co.chatter]
    assert fixed.flight_times.iloc[0] == pytest.approx((1.0,), abs=1e-6)
    chat = co[co.chatter]
    assert len(chat.flight_times.iloc[0]) >= 2 and max(chat.flight_times.iloc[0]) < 1


def test_bifurcation_diagram_tidy_and_consistent_with_flight_times():
    gs = [2.0, 3.5, 4.0, 5.5]
    d = bb.bifurcation_diagram(gs, 0.0, n_transient=300, n_record=40)
    assert set(d.columns) == {"gamma", "flight", "quantity", "value"}
    for g in gs:
        vals = np.unique(np.round(d[d.gamma == g].value, 8))
        assert np.allclose(vals, np.round(bb.flight_times(g, 0.0).flight_times, 8))
    sep = bb.bifurcation_diagram([2.0], 0.25, "separation", min_flight_time=0.05)
    ft = bb.bifurcation_diagram([2.0], 0.25, "flight_time")
    long = ft[ft.value >= 0.05]
    # the filter keeps exactly the flights that last at least 0.05 T
    assert list(sep.flight) == list(long.flight) and len(long) < len(ft)
    assert (sep.value > 0).all()
    ph = bb.bifurcation_diagram([2.0, 3.0], 0.5, "impact_phase")
    assert ((ph.value >= 0) & (ph.value < TWO_PI)).all()


def test_units_round_trip():
    from bounceball import units
    g = units.gamma_from_amplitude(1e-3, 20.0)
    assert units.amplitude_from_gamma(g, 20.0) == pytest.approx(1e-3)
    d = units.to_dimensionless(height=0.01, velocity=0.2, time=0.05, frequency=20.0)
    s = units.to_si(P=d["P"], V=d["V"], phi=d["phi"], frequency=20.0)
    assert s["height"] == pytest.approx(0.01) and s["velocity"] == pytest.approx(0.2)
    assert s["time"] == pytest.approx(0.05)
    with pytest.raises(ValueError, match="frequency"):
        units.omega(0.0)


def _naive_trajectory(gamma, e, n_cycles, phase0=0.0, velocity0=None, points_per_cycle=400):
    """The former O(samples x flights) sampler, as a reference."""
    phases = np.linspace(phase0, phase0 + TWO_PI * n_cycles, int(points_per_cycle * n_cycles) + 1)
    ball = gamma * np.sin(phases)
    df = bb.orbit(gamma, e, 4000, phase0, velocity0, apex=False)
    assert df.landing_phase.iloc[-1] > phases[-1]
    for row in df.itertuples(index=False):
        m = (phases >= row.takeoff_phase) & (phases <= row.landing_phase)
        tau = phases[m] - row.takeoff_phase
        ball[m] = gamma * math.sin(row.takeoff_phase) + row.velocity_takeoff * tau - 0.5 * tau ** 2
    return phases, ball


@pytest.mark.parametrize("gamma, e", [(4.0, 0.0), (2.5, 0.5), (6.0, 0.8)])
def test_trajectory_equals_the_naive_sampler(gamma, e):
    tr = bb.trajectory(gamma, e, 30)
    phases, ball = _naive_trajectory(gamma, e, 30)
    assert np.array_equal(tr.phase, phases)
    assert np.array_equal(tr.ball, ball)
    assert (tr.ball >= tr.plate - 1e-9 * (1 + gamma)).all()


def test_trajectory_cost_is_linear_in_cycles(monkeypatch):
    """Counted work (flights computed + iterations of the sampling pass) for
    N, 2N and 4N cycles grows by 2x per doubling (it grew 4x: 1e4 cycles took 40 s)."""
    import importlib
    orbit_mod = importlib.import_module("bounceball.orbit")
    work = {"n": 0}
    real_orbit, real_sample = orbit_mod.orbit, orbit_mod._sample_flights

    def counting_orbit(*args, **kwargs):
        df = real_orbit(*args, **kwargs)
        work["n"] += len(df)
        return df

    def counting_sample(*args):
        n = real_sample(*args)
        work["n"] += n
        return n

    monkeypatch.setattr(orbit_mod, "orbit", counting_orbit)
    monkeypatch.setattr(orbit_mod, "_sample_flights", counting_sample)
    costs = []
    for n in (250, 500, 1000, 2000):
        work["n"] = 0
        bb.trajectory(4.0, 0.0, n)
        costs.append(work["n"])
    ratios = np.array(costs[1:]) / np.array(costs[:-1])
    assert np.all((ratios > 1.8) & (ratios < 2.3)), (costs, ratios)
    # and the audit's case in wall time, generously
    monkeypatch.undo()
    import time
    t = time.perf_counter()
    tr = bb.trajectory(4.0, 0.0, 1e4)
    assert time.perf_counter() - t < 15.0
    assert tr.ball.size == 4_000_001


# --- silent swallowing and vague errors from the audit (issue 12) ----------------

@pytest.mark.parametrize("kwargs, name", [
    ({"n_record": -5}, "n_record"),      # returned -0.0
    ({"n_record": 0}, "n_record"),       # ZeroDivisionError
    ({"n_record": 3.7}, "n_record"),     # a wrongly normalised exponent
    ({"n_transient": 2.5}, "n_transient"),
    ({"n_transient": -3}, "n_transient"),
    ({"n_blocks": 1}, "n_blocks"),
    ({"tol": -1.0}, "tol"),
])
def test_lyapunov_sweep_validates_its_counts(kwargs, name):
    with pytest.raises(ValueError, match=name):
        bb.lyapunov_sweep([2.0, 3.0], 0.5, **kwargs)


@pytest.mark.parametrize("call, name", [
    (lambda: bb.map_jacobian(0.5, 3.0, 2.0, 5.0), "restitution"),        # gave a Jacobian
    (lambda: bb.map_jacobian(0.5, 3.0, float("nan"), 0.5), "gamma"),
    (lambda: bb.map_jacobian(0.5, -9.0, 2.0, 0.5), "velocity"),
    (lambda: bb.jacobian(4.0, 0.0, branch=True), "branch"),              # bool taken as +1
    (lambda: bb.jacobian(4.0, 0.0, branch=2), "branch"),
    (lambda: bb.find_fixed_point(2.0, 0.5, guess=(float("nan"), float("nan"))), "guess"),
    (lambda: bb.find_fixed_point(2.0, 0.5, guess=(1.0,)), "guess"),
    (lambda: bb.find_fixed_point(0.5, 0.5), "gamma"),                    # RuntimeError before
    (lambda: bb.bifurcation_diagram(["a"], 0.0), "gammas"),
    (lambda: bb.bifurcation_diagram("2.0", 0.0), "gammas"),              # a string was taken
    (lambda: bb.bifurcation_diagram([2.0, 3.0], 0.0, tol=-1.0), "tol"),  # accepted before
    (lambda: bb.bifurcation_diagram([True, False], 0.0), "gammas"),
    (lambda: bb.stability_boundary(0.5, xtol=-1.0), "xtol"),
    (lambda: bb.restitution_from_threshold(1.8, kind=None), "kind"),
    (lambda: bb.units.to_dimensionless(height=float("nan"), frequency=20.0), "height"),
    (lambda: bb.units.to_si(P="1", frequency=20.0), "P"),
    (lambda: bb.units.gamma_from_amplitude(1e300, 1e300), "gamma"),
    (lambda: bb.trajectory(2.0, 0.5, 2, colour=1), "colour"),
    (lambda: bb.attractors(2.0, 0.5, 2, colour=1), "colour"),
    (lambda: bb.flight_times(2.0, 0.5).signature(decimals=-1), "decimals"),
])
def test_audit_cases_raise_naming_the_parameter(call, name):
    with pytest.raises((ValueError, TypeError), match=name):
        call()


def test_apex_must_be_a_bool():
    with pytest.raises(TypeError, match="apex"):
        bb.orbit(2.0, 0.5, 10, apex="yes")   # was truthy, and a 1.3 s recompilation
    assert "apex" in bb.orbit(2.0, 0.5, 3, apex=np.True_)


def test_huge_gamma_grid_no_longer_raises_system_error():
    gs = np.linspace(1, 1e4, 200)
    d = bb.bifurcation_diagram(gs, 0.5, n_transient=50, n_record=5)
    assert np.isfinite(d.value).all() and set(d.gamma) == set(gs[1:])
    assert d.attrs["resting"] == [1.0]  # Gamma = 1: the ball never leaves
