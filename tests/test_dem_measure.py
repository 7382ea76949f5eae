"""Flight detection and period classification on synthetic floor-force
signals whose flights are known exactly (the inelastic ball of bounceball)."""
import math

import numpy as np
import pandas as pd
import pytest

import bounceball as bb
from dem.measure import alternation, classify_period, detect_flights, expansion, temperature_cycles

F = 20.0
W = 1.0e-2   # bed weight [N]


IMPACT = 0.01   # impact duration of the synthetic bed [T]


def synthetic(gamma, cycles=30, samples_per_cycle=400, noise=0.0, seed=0):
    """Floor force of an inelastic bed: W (1 - Gamma sin phi) while it rides
    the plate, an impact pulse lasting IMPACT after each landing, 0 in flight
    (flights from bounceball's exact map). Returns the signal and the flight
    times a detector should find: landing minus the later of take-off and the
    end of the previous impact."""
    df = bb.orbit(gamma, 0.0, 4 * cycles)
    phi = np.arange(int(cycles * samples_per_cycle)) * 2 * math.pi / samples_per_cycle
    force = W * np.clip(1 - gamma * np.sin(phi), 0, None)
    expected = []
    prev_land = -np.inf
    for r in df.itertuples():
        start = max(r.takeoff_phase, prev_land + 2 * math.pi * IMPACT)
        force[(phi > start) & (phi < r.landing_phase)] = 0.0
        pulse = (phi >= r.landing_phase) & (phi <= r.landing_phase + 2 * math.pi * IMPACT)
        force[pulse] = 20 * W
        expected.append((r.landing_phase - start) / (2 * math.pi))
        prev_land = r.landing_phase
    rng = np.random.default_rng(seed)
    force = force + noise * W * rng.standard_normal(force.size) * (force > 0)
    return phi / (2 * math.pi * F), force, np.array(expected)


@pytest.mark.parametrize("gamma", [2.0, 3.5, 4.0, 5.0])
@pytest.mark.parametrize("threshold", [0.005, 0.02, 0.2])
def test_detected_flights_match_the_map(gamma, threshold):
    t, f, expected = synthetic(gamma)
    fl = detect_flights(t, f, W, F, threshold)
    got = classify_period(fl.flight_time.iloc[10:-1].to_numpy(), tol=0.01)
    want = classify_period(expected[10:len(fl) - 1], tol=1e-3)
    assert got["kind"] == want["kind"]
    assert np.allclose(got["flight_times"], want["flight_times"], atol=2.5 / 400)


def test_noise_on_the_resting_force_does_not_split_flights():
    t, f, _ = synthetic(4.0, noise=0.005)
    fl = detect_flights(t, f, W, F, 0.02)
    got = classify_period(fl.flight_time.iloc[2:].to_numpy(), tol=0.01)
    assert got["kind"] == "period-2"


def test_classify_period():
    assert classify_period([0.7] * 10)["kind"] == "period-1"
    p2 = classify_period([0.9, 1.1] * 6)
    assert p2["kind"] == "period-2" and p2["cycles_per_period"] == 2
    rng = np.random.default_rng(1)
    assert classify_period(rng.uniform(0.2, 1.8, 40))["kind"] == "chaotic"
    with pytest.raises(ValueError, match="flight_times"):
        classify_period([1.0])


def test_expansion_and_temperature_cycles():
    cyc = np.arange(1, 201) * 0.05          # samples end each cycle exactly, as the probes do
    probes = pd.DataFrame({"cycle": cyc, "com_height": 0.005 + 0.001 * (cyc > 5),
                           "temperature": np.exp(-10 * ((cyc - 1e-9) % 1))})
    w = 2 * math.pi * F
    e = expansion(probes, 0.005, 2.0, F, start_cycle=5.5)
    assert e["expansion"] == pytest.approx(0.001 * w * w / 9.81)
    tc = temperature_cycles(probes)
    assert tc.dissipated.all()
    probes["temperature"] = 1.0
    assert not temperature_cycles(probes).dissipated.any()


def test_alternation_separates_period_two():
    assert alternation([0.7] * 8) == pytest.approx(0.0)
    assert alternation([0.6, 1.0] * 5) == pytest.approx(0.4)
    rng = np.random.default_rng(0)
    noisy = np.array([0.6, 1.0] * 20) + 0.05 * rng.standard_normal(40)
    assert alternation(noisy) == pytest.approx(0.4, abs=0.05)


NAN, INF = float("nan"), float("inf")


@pytest.mark.parametrize("force", [[1, NAN, 1, 0], [1, INF, 1, 0], [1, -INF, 1, 0]])
def test_non_finite_force_is_refused_not_read_as_no_flights(force):
    with pytest.raises(ValueError, match="floor_force"):
        detect_flights([0, 1, 2, 3], force, 1.0, 20.0)


def test_detect_flights_refuses_bad_time_axes():
    with pytest.raises(ValueError, match="time"):
        detect_flights([0, 1, NAN, 3], [1, 0, 0, 1], 1.0, 20.0)
    with pytest.raises(ValueError, match="time must be strictly increasing"):
        detect_flights([0, 2, 1, 3], [1, 0, 0, 1], 1.0, 20.0)
    with pytest.raises(ValueError, match="equal lengths"):
        detect_flights([0, 1, 2], [1, 0, 0, 1], 1.0, 20.0)
    with pytest.raises(ValueError, match="floor_force must be 1-D"):
        detect_flights([0, 1, 2], [[1, 0, 1]], 1.0, 20.0)
    with pytest.raises(ValueError, match="frequency"):
        detect_flights([0, 1, 2], [1, 0, 1], 1.0, 0.0)


@pytest.mark.parametrize("bad", [[1.0, 2.0, NAN, 1.0], [1.0, INF, 1.0], [0.5, -0.5, 0.5]])
def test_classify_period_and_alternation_refuse_non_finite_or_negative_flights(bad):
    with pytest.raises(ValueError, match="flight_times"):
        classify_period(bad)
    with pytest.raises(ValueError, match="flight_times"):
        alternation(bad + [1.0])


def _probes():
    cyc = np.arange(1, 41) * 0.05
    return pd.DataFrame({"cycle": cyc, "com_height": 0.005 + 0 * cyc, "temperature": 1.0 + 0 * cyc})


@pytest.mark.parametrize("kwargs, name", [
    ({"frequency": 0.0}, "frequency"), ({"frequency": NAN}, "frequency"),
    ({"frequency": -20.0}, "frequency"), ({"gamma": NAN}, "gamma"), ({"g": 0.0}, "g"),
    ({"h_cm0": -1.0}, "h_cm0"), ({"start_cycle": NAN}, "start_cycle"),
    ({"start_cycle": 5.0}, "start_cycle")])
def test_expansion_refuses_bad_parameters(kwargs, name):
    args = dict(probes=_probes(), h_cm0=0.005, gamma=2.0, frequency=F) | kwargs
    with pytest.raises(ValueError, match=name):
        expansion(**args)


def test_probe_tables_are_checked():
    p = _probes()
    with pytest.raises(ValueError, match="com_height"):
        expansion(p.drop(columns="com_height"), 0.005, 2.0, F)
    p.loc[3, "com_height"] = NAN
    with pytest.raises(ValueError, match="com_height"):
        expansion(p, 0.005, 2.0, F)
    with pytest.raises(TypeError, match="probes"):
        temperature_cycles({"cycle": [1.0]})
    with pytest.raises(ValueError, match="empty"):
        temperature_cycles(_probes().iloc[:0])
