"""The hopper model (8.5)-(8.6) extended to flights longer than a cycle and to
the period-2 bed (issue 30): exact cases computed independently, closed forms
at special Gamma, continuity across the old cut and the bifurcations,
properties over the whole range, bad input."""
import functools
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st
from scipy.integrate import simpson
from scipy.optimize import brentq

import bounceball as bb
from bounceball import hopper

TWO_PI = 2 * math.pi
G_FILL = math.sqrt(math.pi ** 2 + 1)          # flight from rest lasts T
G_PD1 = math.sqrt(math.pi ** 2 + 4)           # Gamma'_1 (7.5)
G_FILL2 = math.sqrt(4 * math.pi ** 2 + 1)     # flight from rest lasts 2 T
G_PD2 = math.sqrt(4 * math.pi ** 2 + 4)       # Gamma'_2 (7.5), end of the model


# ------------------------------------------------------------------ the oracle
@functools.lru_cache(maxsize=None)
def _oracle_flights(gamma, n_max=6000, dt=2e-3):
    """The completely inelastic ball (7.1)-(7.3) followed here from scratch,
    without bounceball's solver: the gap of each parabola is scanned on a
    grid of ``dt`` and its first sign change refined by Brent's method; a
    landing where ``Gamma sin phi > 1`` relaunches the ball at once with the
    plate's velocity (7.2), any other rides the plate to the next
    ``arcsin(1/Gamma) + 2 pi k``. Returns one period of the attractor from rest
    as (landing phase, release phase, dV) per flight and the period in cycles."""
    phi0 = math.asin(1.0 / gamma)

    def next_release(phi):
        return phi0 + TWO_PI * math.ceil((phi - phi0) / TWO_PI - 1e-12)

    theta, flights, takeoffs = phi0, [], [phi0]
    grid = np.arange(1, int((2 * gamma + 4) / dt)) * dt   # longer than any flight here
    for _ in range(n_max):
        v = gamma * math.cos(theta)

        def gap(t, theta=theta, v=v):
            return gamma * math.sin(theta) + v * t - 0.5 * t * t - gamma * np.sin(theta + t)
        k = int(np.argmax(gap(grid) <= 0))      # first grid point at or below the plate
        assert gap(grid[k]) <= 0
        tau = brentq(gap, grid[k] - dt, grid[k], xtol=1e-15, rtol=1e-15)
        land = theta + tau
        dv = gamma * math.cos(land) - (v - tau)
        if gamma * math.sin(land) > 1.0:
            release = land
        else:
            release = next_release(land)
        flights.append((land, release, dv))
        theta = release
        takeoffs.append(theta)
        if release > land:                      # rode the plate: back to the start state
            return flights, round((release - phi0) / TWO_PI)
        if len(takeoffs) % 100 == 0:            # never rests: has it closed a period?
            ph = np.mod(np.array(takeoffs[-40:]), TWO_PI)
            for p in (1, 2):
                d = (ph[p:] - ph[:-p] + math.pi) % TWO_PI - math.pi
                if np.all(np.abs(d) < 1e-11):
                    return flights[-p:], round((takeoffs[-1] - takeoffs[-1 - p]) / TWO_PI)
    raise AssertionError(f"oracle: no period at gamma={gamma}")


def _oracle_ratio(gamma, dphi, n_grid=200_001):
    """D/D0 from the oracle's flights: Simpson quadrature of sqrt(1 - Gamma
    sin phi) over each ride plus the impact term of (8.5) per landing, over
    the period."""
    flights, cycles = _oracle_flights(gamma)
    total = 0.0
    for land, release, dv in flights:
        if release > land:
            x = np.linspace(land, release, n_grid)
            total += simpson(np.sqrt(np.maximum(1.0 - gamma * np.sin(x), 0.0)), x=x)
        total += math.sqrt(dv * dphi)
    return total / (TWO_PI * cycles)


@pytest.mark.parametrize("gamma", [1.5, 2.0, 2.9, 3.1, 3.25, 3.5, 3.8, 4.0, 4.4, 5.0, 6.0, 6.45])
def test_discharge_equals_the_independent_integration_over_the_exact_flights(gamma):
    """Below, at and far above the old cut (about 2.975): bed resting each
    cycle, landing in the next cycle, no rest (flight T), period 2 with and
    without a rest, one flight over two cycles, a flight of 2 T."""
    for dphi in (0.01, 0.3):
        # Simpson's error at the sqrt zero of the integrand is ~ h^1.5 ~ 1e-8
        assert hopper.discharge_ratio(gamma, dphi) == pytest.approx(_oracle_ratio(gamma, dphi),
                                                                    rel=2e-7, abs=1e-8)


@pytest.mark.parametrize("gamma", [2.0, 3.1, 3.5, 3.8, 4.4, 5.0, 6.45])
def test_bed_cycle_is_the_oracle_period(gamma):
    flights, cycles = _oracle_flights(gamma)
    c = hopper.bed_cycle(gamma)
    assert c.attrs["periodic"] and c.attrs["cycles"] == cycles and len(c) == len(flights)
    # same flights up to where the period starts (the oracle records the last one)
    got = np.sort(np.mod(c.landing_phase.to_numpy(), TWO_PI))
    ref = np.sort(np.mod([f[0] for f in flights], TWO_PI))
    assert got == pytest.approx(ref, abs=1e-9)
    assert np.sort(c.impact_velocity) == pytest.approx(np.sort([f[2] for f in flights]), abs=1e-9)
    # the flights and rides fill the period exactly
    span = c.release_phase.iloc[-1] - c.takeoff_phase.iloc[0]
    assert span == pytest.approx(TWO_PI * cycles, abs=1e-10)


# --------------------------------------------------------------- closed forms
def test_below_one_g_and_at_one_g_the_thesis_values():
    # (8.6) at Gamma = 0: the hopper at rest; small Gamma: the series of sqrt(1 - x)
    assert hopper.discharge_ratio(0.0, 0.2) == pytest.approx(1.0, abs=1e-14)
    for g in (0.05, 0.1, 0.2):
        series = 1 - g ** 2 / 16 - 15 * g ** 4 / 1024
        assert hopper.discharge_ratio(g, 0.2) == pytest.approx(series, abs=2 * g ** 6)
    # (8.6) at Gamma = 1: mean of sqrt(1 - sin) = |sin(phi/2) - cos(phi/2)| is 2 sqrt 2 / pi
    assert hopper.discharge_ratio(1.0, 0.2) == pytest.approx(2 * math.sqrt(2) / math.pi, rel=1e-12)
    # (8.5) -> (8.6) as Gamma -> 1+: the flight and its impact vanish (dV ~ (Gamma - 1)^(3/2))
    for eps in (1e-4, 1e-6):
        assert hopper.discharge_ratio(1 + eps, 0.2) == pytest.approx(
            hopper.discharge_ratio(1.0, 0.2), abs=5 * math.sqrt(eps))


@pytest.mark.parametrize("gamma", [G_FILL + 1e-6, 3.4, 3.6, G_PD1 - 1e-3])
@pytest.mark.parametrize("dphi", [1e-3, 0.2, 1.0])
def test_flight_of_exactly_one_period_discharges_only_at_impact(gamma, dphi):
    """sqrt(pi^2+1) < Gamma < Gamma'_1: the bed flies exactly T and is
    relaunched at once (never rests); dV = 2 pi, so D/D0 = sqrt(dphi / 2 pi)."""
    assert hopper.discharge_ratio(gamma, dphi) == pytest.approx(math.sqrt(dphi / TWO_PI),
                                                                rel=1e-9)
    c = hopper.bed_cycle(gamma)
    # one flight per cycle (near Gamma'_1 the slowly converging motion may be
    # closed after two of them, a period too)
    assert c.attrs["cycles"] == len(c) and (c.rest_phase == 0).all()
    assert c.impact_velocity.to_numpy() == pytest.approx(TWO_PI, rel=1e-6)


@pytest.mark.parametrize("gamma", [G_FILL2 + 1e-6, 6.45, G_PD2 - 1e-3])
def test_flight_of_exactly_two_periods(gamma):
    """Between sqrt(4 pi^2 + 1) and Gamma'_2: one flight of 2 T, dV = 4 pi."""
    assert hopper.discharge_ratio(gamma, 0.2) == pytest.approx(math.sqrt(0.2 / (2 * TWO_PI)),
                                                               rel=1e-9)


@pytest.mark.parametrize("gamma", [4.7, 5.0, 5.5, 6.0, 6.3])
def test_single_flight_over_two_cycles_is_85_over_two_cycles(gamma):
    """Gamma*_1 < Gamma < sqrt(4 pi^2 + 1): one flight from rest lasting
    between T and 2 T, then rest until phi_0 two cycles on; (8.5) over those
    two cycles from take-off_landing alone."""
    phi0, phi1 = hopper.takeoff_landing(gamma)
    assert TWO_PI < phi1 - phi0 < 2 * TWO_PI
    from scipy.integrate import quad
    rest = quad(lambda p: math.sqrt(max(1 - gamma * math.sin(p), 0.0)), phi1, phi0 + 2 * TWO_PI,
                epsabs=1e-13, limit=200)[0]
    dv = gamma * math.cos(phi1) - gamma * math.cos(phi0) + (phi1 - phi0)
    for dphi in (0.05, 0.5):
        ref = (rest + math.sqrt(dv * dphi)) / (2 * TWO_PI)
        assert hopper.discharge_ratio(gamma, dphi) == pytest.approx(ref, rel=1e-10)


def test_below_the_old_cut_the_values_are_85_as_written():
    """Where the old model applied (landing before 2 pi) it is unchanged: (8.5)
    term by term, from the same take-off and landing."""
    from scipy.integrate import quad
    for gamma in (1.2, 2.0, 2.9):
        phi0, phi1 = hopper.takeoff_landing(gamma)
        f = lambda p, gamma=gamma: math.sqrt(max(1 - gamma * math.sin(p), 0.0))  # noqa: E731
        rest = quad(f, 0, phi0, epsabs=1e-13)[0] + quad(f, phi1, TWO_PI, epsabs=1e-13)[0]
        dv = gamma * math.cos(phi1) - gamma * math.cos(phi0) + (phi1 - phi0)
        ref = (rest + math.sqrt(dv) * math.sqrt(0.2)) / TWO_PI
        assert hopper.discharge_ratio(gamma, 0.2) == pytest.approx(ref, rel=1e-11)


# ----------------------------------------------------------------- continuity
@pytest.mark.parametrize("dphi", [1e-3, 0.05, 0.2, 1.0])
def test_continuous_across_the_old_cut(dphi):
    """No jump where the old model stopped (landing + dphi at 2 pi) nor where
    the landing itself crosses 2 pi (validity_limit(0)): only the window of
    the periodic mean moves there."""
    for cut in {hopper.validity_limit(dphi), hopper.validity_limit(0.0)}:
        lo, hi = (hopper.discharge_ratio(cut + s, dphi) for s in (-1e-7, 1e-7))
        assert abs(hi - lo) < 1e-6
    # and the whole stretch up to the flight of a full period is smooth: tiny steps
    g = np.linspace(2.9, G_FILL + 0.05, 401)
    r = np.array([hopper.discharge_ratio(x, dphi) for x in g])
    assert np.max(np.abs(np.diff(r))) < 3e-3


@pytest.mark.parametrize("edge", [G_FILL, G_PD1, G_FILL2, G_PD2 - 1e-8])
def test_continuous_where_the_motion_changes(edge):
    """At sqrt(pi^2 + 1) the rest shrinks to nothing, at Gamma'_1 the flight
    of T period-doubles continuously (two flights of T), at sqrt(4 pi^2 + 1)
    the rest of the period-2 motion vanishes."""
    for dphi in (0.01, 0.5):
        lo, hi = (hopper.discharge_ratio(edge + s, dphi) for s in (-1e-8, 1e-8))
        assert abs(hi - lo) < 1e-6


def test_continuous_at_gamma_star_where_the_short_flight_vanishes():
    """Gamma*_1 = 4.603 (ch. 7.2: "only a single flight time remains"): the
    short flight shrinks to nothing and its impact (and the long flight's)
    to zero velocity, so D/D0 has no jump, only an infinite slope: the gap
    across Gamma* shrinks with it (about as its cube root)."""
    gs = bb.gamma_star(1)
    assert len(hopper.bed_cycle(gs - 1e-9)) == 2 and len(hopper.bed_cycle(gs + 1e-9)) == 1
    for dphi in (0.01, 0.5):
        gaps = [abs(hopper.discharge_ratio(gs + e, dphi) - hopper.discharge_ratio(gs - e, dphi))
                for e in (1e-4, 1e-6, 1e-8, 1e-10)]
        assert all(a > b for a, b in zip(gaps, gaps[1:]))
        assert gaps[-1] < 1e-3 * math.sqrt(dphi) and gaps[0] < 0.1


def test_attractor_has_period_one_or_two_over_the_whole_range():
    """The module's claim: every Gamma in (1, Gamma'_2] leads from rest to a
    motion of 1 or 2 cycles (the thesis's ch. 7.2 up to Gamma'_2). Within
    1e-3 of the period doublings the approach is too slow to close a period
    to 1e-10 and the mean is taken over a long record instead (checked at the
    closed forms above)."""
    for g in np.linspace(1.001, G_PD2 - 1e-3, 300):
        c = hopper.bed_cycle(g)
        if abs(g - G_PD1) < 1e-3:
            continue
        assert c.attrs["periodic"], g
        assert c.attrs["cycles"] == (1 if g < G_PD1 else 2), g
        assert len(c) <= 2 * c.attrs["cycles"]


# ------------------------------------------------------------------ properties
PROPS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@PROPS
@given(gamma=st.floats(1.0, hopper.MODEL_GAMMA_MAX), dphi=st.floats(1e-9, 2.0))
def test_rate_is_finite_positive_and_bounded(gamma, dphi):
    """Finite and positive; the hopper supports the bed's weight on average
    (momentum over a period: rest integrals of g_eff/g plus the impacts' dV
    make 2 pi C), so by Cauchy-Schwarz D/D0 <= sqrt((R + n dphi)/(2 pi C)),
    and <= 1 (the rate of the hopper at rest) when each impact is shorter
    than the shortest flight."""
    r = hopper.discharge_ratio(gamma, dphi)
    assert math.isfinite(r) and r > 0
    if gamma <= 1.0:
        assert r <= 1.0
        return
    c = hopper.bed_cycle(gamma)
    C = c.attrs["cycles"]
    from scipy.integrate import quad
    lin = sum(quad(lambda p: 1 - gamma * math.sin(p), a, b)[0]
              for a, b in zip(c.landing_phase, c.release_phase))
    assert lin + c.impact_velocity.sum() == pytest.approx(TWO_PI * C, rel=1e-6)
    R = c.rest_phase.sum()
    assert r <= math.sqrt((R + len(c) * dphi) / (TWO_PI * C)) * (1 + 1e-9)
    if dphi <= TWO_PI * c.flight_time.min():
        assert r <= 1.0 + 1e-12


@PROPS
@given(gamma=st.floats(1.0, hopper.MODEL_GAMMA_MAX), d1=st.floats(1e-6, 3.0),
       d2=st.floats(1e-6, 3.0))
def test_rate_grows_with_the_impact_duration(gamma, d1, d2):
    lo, hi = sorted((d1, d2))
    assert hopper.discharge_ratio(gamma, lo) <= hopper.discharge_ratio(gamma, hi)


# ------------------------------------------------------------------- bad input
@pytest.mark.parametrize("gamma", [hopper.MODEL_GAMMA_MAX * (1 + 1e-12), 6.6, 10.0, 1e6])
def test_gamma_above_the_model_raises_naming_gamma_and_range(gamma):
    for call in (lambda: hopper.discharge_ratio(gamma, 0.2),
                 lambda: hopper.bed_cycle(gamma),
                 lambda: hopper.discharge_rate(gamma, 0.2, bulk_density=1500.0,
                                               outlet_diameter=0.01)):
        with pytest.raises(ValueError, match=r"gamma must be in \[0, 6\.5938"):
            call()


@pytest.mark.parametrize("gamma", [-1e-300, -1.0, float("nan"), float("inf"), "3", None, True])
def test_gamma_not_a_number_in_range_raises(gamma):
    with pytest.raises(ValueError, match="gamma"):
        hopper.discharge_ratio(gamma, 0.2)


def test_bed_cycle_refuses_a_bed_that_never_leaves():
    with pytest.raises(ValueError, match=r"gamma must be in \(1, 6\.5938"):
        hopper.bed_cycle(1.0)


def test_the_range_end_itself_is_inside_and_curve_lists_what_is_outside():
    r = hopper.discharge_ratio(hopper.MODEL_GAMMA_MAX, 0.2)
    assert r == pytest.approx(math.sqrt(0.2 / (2 * TWO_PI)), rel=1e-6)   # slow approach there
    c = hopper.discharge_curve([0.5, 3.0, 3.5, 4.0, 6.5, 6.6, 8.0], 0.2)
    assert list(c.gamma) == [0.5, 3.0, 3.5, 4.0, 6.5] and c.ratio.notna().all()
    assert c.attrs["outside"] == [6.6, 8.0] and c.attrs["limit"] == hopper.MODEL_GAMMA_MAX
