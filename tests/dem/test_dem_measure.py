"""Flight detection and period classification on synthetic floor-force
signals whose flights are known exactly (the inelastic ball of bounceball)."""
import math

import numpy as np
import pandas as pd
import pytest

import bounceball as bb
from dem.analysis.measure import (alternation, classify_period, detect_flights, expansion,
                         first_crossing, flight_thresholds, flights_per_cycle, seed_thresholds,
                         temperature_cycles)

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
    assert p2["kind"] == "period-2" and p2["period_cycles"] == 2 and p2["flights_per_repeat"] == 2
    rng = np.random.default_rng(1)
    irr = classify_period(rng.uniform(0.2, 1.8, 40))
    assert irr["kind"] == "irregular" and irr["period_cycles"] is None   # not 'chaotic': no lambda
    with pytest.raises(ValueError, match="flight_times"):
        classify_period([1.0])


def test_period_counts_drive_cycles_as_in_bounceball():
    """One vocabulary: a single 1.94 T flight every second cycle is period-2
    (bounceball.flight_times(6, 0) says so), with one flight per repeat."""
    att = bb.flight_times(6.0, 0.0)
    assert att.kind == "period-2" and len(att.flight_times) == 1
    t, f, _ = synthetic(6.0, cycles=40)
    fl = detect_flights(t, f, W, F)
    got = classify_period(fl.flight_time.iloc[2:], tol=0.01, takeoff=fl.takeoff.iloc[2:] * F)
    assert got["kind"] == att.kind
    assert got["period_cycles"] == 2 and got["flights_per_repeat"] == 1
    assert got["flight_times"][0] == pytest.approx(att.flight_times[0], abs=2.5 / 400)
    # the same without take-off times (summed flight time rounded up)
    assert classify_period([1.94] * 6)["kind"] == "period-2"
    # three flights within each cycle (chattering) repeat every cycle: period-1
    takeoff = np.concatenate([[c, c + 0.3, c + 0.5] for c in range(6)])
    chat = classify_period([0.2, 0.1, 0.4] * 6, takeoff=takeoff)
    assert chat["kind"] == "period-1" and chat["flights_per_repeat"] == 3
    with pytest.raises(ValueError, match="takeoff"):
        classify_period([0.7] * 6, takeoff=[0, 1, 2])
    with pytest.raises(ValueError, match="takeoff must be strictly increasing"):
        classify_period([0.7] * 3, takeoff=[0, 2, 1])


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


def test_first_crossing_known_answers():
    g = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    y = np.array([0.0, 0.05, 0.2, 0.3, 0.1])
    assert first_crossing(g, y, 0.1) == (pytest.approx(2.0 + (0.1 - 0.05) / 0.15), 2)
    assert first_crossing(g, y, 0.2, start=3) == (None, None)     # 0.2 <= 0.3 already
    assert first_crossing(g, y, 0.25, rising=False) == (pytest.approx(4.25), 4)
    assert first_crossing(g, y, 1.0) == (None, None)
    assert first_crossing(g, [0.0, NAN, 0.05, 0.3, 0.1], 0.1) == (pytest.approx(3.2), 3)  # NaN pairs skipped
    with pytest.raises(ValueError, match="x must be strictly increasing"):
        first_crossing([1.0, 1.0, 2.0], [0, 1, 2], 0.5)
    with pytest.raises(ValueError, match="y must have the shape"):
        first_crossing(g, y[:3], 0.5)
    with pytest.raises(ValueError, match="level"):
        first_crossing(g, y, NAN)


def _runs(gammas, rates, seeds=2, cycles=20.0, transient=4.0, long=1.9):
    """Synthetic per-run table: at each Gamma, flights at the given rate per
    cycle; below rate 1 some flights are long (long T), the others 0.7 T."""
    rows = []
    for g, r in zip(gammas, rates):
        n = int(round(r * (cycles - transient)))
        n_long = int(round((1 - r) * 2 * n))     # one long flight per two cycles instead of two
        for s in range(seeds):
            rows.append({"gamma": g, "seed": s, "cycles": cycles, "transient_cycles": transient,
                         "all_flights": [long] * n_long + [0.7] * (n - n_long), "error": None})
    rows.append({"gamma": gammas[0], "seed": 99, "cycles": cycles, "transient_cycles": transient,
                 "all_flights": [], "error": "SimulationError: ignored"})
    return pd.DataFrame(rows)


def test_flights_per_cycle_and_thresholds_on_synthetic_sweeps():
    gammas = np.round(np.arange(3.0, 6.01, 0.5), 2)
    rates = np.array([1.0, 1.0, 1.0, 1.0, 0.875, 0.625, 0.5])   # 0.75 crossed at 5.25
    runs = _runs(gammas, rates)
    fr = flights_per_cycle(runs)
    assert list(fr.index) == list(gammas) and np.allclose(fr.to_numpy(), rates)
    alternation_ = np.array([0.0, 0.02, 0.06, 0.3, 0.4, 0.3, 0.0])  # 0.1 crossed at 4.0 + 0.5/6
    summary = pd.DataFrame({"gamma": gammas, "dem_alternation": alternation_})
    thr = flight_thresholds(summary.iloc[::-1], runs)              # order does not matter
    assert thr["gamma_prime"] == pytest.approx(4.0 + 0.5 * 0.04 / 0.24)
    assert thr["gamma_star"] == pytest.approx(5.25)
    few = thr["fewest_flights_above_gamma_prime"]
    assert few["gamma"] == 6.0 and few["flights_per_cycle"] == pytest.approx(0.5)
    assert few["share_of_flights_over_1.45_T"] == 1.0 and few["median_long_flight_T"] == 1.9
    # no doubling: no thresholds
    flat = flight_thresholds(summary.assign(dem_alternation=0.0), runs)
    assert flat["gamma_prime"] is None and flat["gamma_star"] is None
    # old summaries without the alternation: first majority period-2
    old = pd.DataFrame({"gamma": [3.0, 3.5, 4.0], "dem_kind": ["period-1", "period-1", "period-2"]})
    assert flight_thresholds(old)["gamma_prime"] == 3.75
    with pytest.raises(ValueError, match="runs lacks the columns"):
        flights_per_cycle(runs.drop(columns="all_flights"))
    with pytest.raises(ValueError, match="alternation_level"):
        flight_thresholds(summary, runs, alternation_level=-1)


def test_seed_thresholds_locate_each_seed_on_synthetic_sweeps():
    gammas = np.round(np.arange(3.0, 6.01, 0.5), 2)
    rates = np.array([1.0, 1.0, 1.0, 1.0, 0.875, 0.625, 0.5])   # 0.75 crossed at 5.25
    runs = _runs(gammas, rates, seeds=3)
    # seed s: alternation 0 below 3.5 + 0.5 s, 0.3 from there: crossing 1/3 of the step before
    step = {s: 3.5 + 0.5 * s for s in range(3)}
    runs["alternation"] = [0.3 if (r.seed in step and r.gamma >= step[r.seed]) else 0.0
                           for r in runs.itertuples()]
    got = seed_thresholds(runs)
    gp = [b["gamma_prime"] for b in got["by_seed"]]
    assert [b["seed"] for b in got["by_seed"]] == [0, 1, 2]       # the failed run's seed 99 left out
    assert gp == pytest.approx([step[s] - 0.5 * 2 / 3 for s in range(3)])
    assert got["gamma_prime"]["mean"] == pytest.approx(np.mean(gp))
    assert got["gamma_prime"]["std"] == pytest.approx(0.5)
    assert got["gamma_star"] == {"mean": pytest.approx(5.25), "std": pytest.approx(0.0),
                                 "crossed": 3}
    # a seed that never doubles counts as not crossed, not as a number
    runs.loc[runs.seed == 2, "alternation"] = 0.0
    got = seed_thresholds(runs)
    assert got["by_seed"][2] == {"seed": 2, "gamma_prime": None, "gamma_star": None}
    assert got["gamma_prime"]["crossed"] == 2
    # one outlying run below the doubling (seed 0 doubled at 3.5 but not at 4.0) is not
    # the onset unless sustained=1 asks for the first crossing whatever follows
    runs.loc[(runs.seed == 0) & (runs.gamma == 4.0), "alternation"] = 0.0
    assert seed_thresholds(runs)["by_seed"][0]["gamma_prime"] == pytest.approx(4.0 + 0.5 / 3)
    assert seed_thresholds(runs, sustained=1)["by_seed"][0]["gamma_prime"] == pytest.approx(
        3.0 + 0.5 / 3)
    runs.loc[(runs.seed == 0) & (runs.gamma == 4.0), "alternation"] = 0.3
    one = seed_thresholds(runs[runs.seed == 0])
    assert one["gamma_prime"]["std"] is None and one["gamma_prime"]["crossed"] == 1
    with pytest.raises(ValueError, match="runs lacks the columns"):
        seed_thresholds(runs.drop(columns="alternation"))
    with pytest.raises(ValueError, match="no successful run"):
        seed_thresholds(runs[runs.error.notna()])


def test_first_crossing_sustained_skips_a_lone_sample():
    x = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    y = [0.0, 0.3, 0.0, 0.2, 0.4, 0.5]
    assert first_crossing(x, y, 0.1) == (pytest.approx(1 + 1 / 3), 1)
    assert first_crossing(x, y, 0.1, sustained=2) == (pytest.approx(3.5), 3)
    assert first_crossing(x, y, 0.1, sustained=3) == (pytest.approx(3.5), 3)
    assert first_crossing(x, y, 0.1, sustained=4) == (pytest.approx(3.5), 3)  # the end does not refute
    assert first_crossing(x, [0.5, 0.0, 0.0, 0.0, 0.0, 0.2], 0.1, rising=False,
                          sustained=2)[1] == 1
    assert first_crossing(x, [0.5, 0.0, 0.5, 0.0, 0.0, 0.0], 0.1, rising=False,
                          sustained=2, start=2)[1] == 3
    with pytest.raises(ValueError, match="sustained"):
        first_crossing(x, y, 0.1, sustained=0)
