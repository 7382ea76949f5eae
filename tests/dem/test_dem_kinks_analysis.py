"""The measures moved out of figures/ (issue 26): the flow at kinks and walls
(dem.analysis.kinks, ch. 7.3) and the statistics over runs and seeds of
dem.waves (onsets per seed, the f/2 range, the dispersion fit of fig 6.15), on
synthetic inputs of known answer."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from bounceball import kink_possible
from dem import fields as fl
from dem import waves
from dem.analysis import kinks as kk

D = 1e-3


def ltv_field(v_of_x, u_of_x, cycles=1, noise=0.0, seed=0):
    """One particle per cell centre of a 50 d x 10 d grid, displaced every cycle
    by (u(x), v(x)) [m/cycle] (plus noise): the long-term velocity of every
    cell of column x is (u(x), v(x))."""
    g = fl.Grid(50 * D, 10 * D, D)
    X, Y = np.meshgrid(g.x, g.y)
    p = np.stack([X.ravel(), Y.ravel()], axis=1)
    rng = np.random.default_rng(seed)
    acc = fl.LongTermVelocity(g, block_cycles=1)
    for _ in range(cycles):
        d = np.column_stack([u_of_x(p[:, 0]), v_of_x(p[:, 0]) + rng.normal(0, noise, len(p))])
        acc.add_pair(p - d, p, np.ones(len(p)))
    return acc


def test_kink_flow_reads_the_downflow_at_the_kink_and_the_inflow_either_side():
    x0 = 25 * D
    acc = ltv_field(lambda x: np.where(np.abs(x - x0) <= 5 * D, -1.0 * D, 0.0),
                    lambda x: np.where(x < x0, 0.1 * D, -0.1 * D))
    ds = acc.dataset()
    (f,) = kk.kink_flow(ds, [x0], D, 50 * D)
    assert f["x_over_d"] == pytest.approx(25.0)
    assert f["v_at_kink_d_per_cycle"] == pytest.approx(-1.0)
    assert f["v_mean_d_per_cycle"] == pytest.approx(-10 / 50)      # 10 of 50 columns go down
    assert f["u_left_d_per_cycle"] == pytest.approx(0.1)
    assert f["u_right_d_per_cycle"] == pytest.approx(-0.1)
    # periodic in x: a kink at the seam sees the other end's columns on its left
    (g,) = kk.kink_flow(ds, [0.0], D, 50 * D)
    assert g["u_left_d_per_cycle"] == pytest.approx(-0.1)
    assert g["u_right_d_per_cycle"] == pytest.approx(0.1)
    assert kk.kink_flow(ds, [], D, 50 * D) == []
    prof = kk.column_profile(ds, "v", "mass")
    assert prof.shape == (50,) and prof.min() == pytest.approx(-D)


def test_wall_flows_tell_down_from_up_and_still():
    # the left wall's column goes down 0.5 d/cycle, the right one up, the middle is still
    acc = ltv_field(lambda x: np.where(x < D, -0.5 * D, np.where(x > 49 * D, 0.5 * D, 0.0)),
                    lambda x: np.zeros_like(x), cycles=6, noise=0.01 * D, seed=1)
    walls = kk.wall_flows(acc.dataset(), acc.blocks(), [45 * D], D, 50 * D)
    left, right = walls
    assert (left["side"], left["flow"], right["side"], right["flow"]) == \
        ("left", "down", "right", "up")
    assert left["dy_w_d_per_cycle"] == pytest.approx(-0.5, abs=0.02)
    assert right["dy_w_d_per_cycle"] == pytest.approx(0.5, abs=0.02)
    assert 0 < left["error_d_per_cycle"] < 0.01
    assert left["nearest_kink_d"] == pytest.approx(45.0) and right["nearest_kink_d"] == \
        pytest.approx(5.0)
    still = ltv_field(lambda x: np.zeros_like(x), lambda x: np.zeros_like(x), cycles=4,
                      noise=0.01 * D, seed=2)
    assert {w["flow"] for w in kk.wall_flows(still.dataset(), still.blocks(), [], D, 50 * D)} \
        == {"still"}
    assert all(w["nearest_kink_d"] is None
               for w in kk.wall_flows(still.dataset(), still.blocks(), [], D, 50 * D))


def pv_dataset(even, odd):
    nx = len(even)
    vy = np.stack([np.tile(even, (3, 1)), np.tile(odd, (3, 1))])[:, None]     # (2, 1, 3, nx)
    return xr.Dataset({"vy": (("cycle_mod", "phase", "y", "x"), vy),
                       "mass": (("cycle_mod", "phase", "y", "x"), np.ones_like(vy))},
                      coords={"x": np.arange(nx) * D, "phase": [0.0], "cycle_mod": [0, 1]})


def test_swap_correlation_is_minus_one_for_mirror_states():
    s = np.sin(np.linspace(0, 2 * np.pi, 40, endpoint=False))
    assert kk.swap_correlation(pv_dataset(s, -s)) == pytest.approx(-1.0)
    assert kk.swap_correlation(pv_dataset(s, 2 * s)) == pytest.approx(1.0)
    assert math.isnan(kk.swap_correlation(pv_dataset(s[:2], s[:2])))   # fewer than 3 columns
    with pytest.raises(ValueError, match="period 2"):
        kk.swap_correlation(pv_dataset(s, s).isel(cycle_mod=[0]))


def test_wall_summary_pools_near_and_far_walls():
    def wall(dy, near, flow):
        return {"dy_w_d_per_cycle": dy, "nearest_kink_d": near, "flow": flow}
    runs = [{"walls": [wall(0.2, 10.0, "up"), wall(-0.6, 150.0, "down")]},
            {"walls": [wall(0.4, 50.0, "up"), wall(-0.2, None, "still")]},
            {"gamma": 4.0}]                                   # a run without walls
    s = kk.wall_summary(runs)
    assert s["near_kink_d"] == kk.NEAR_KINK_D == 50.0
    assert s["near"]["walls"] == 2 and s["near"]["mean_d_per_cycle"] == pytest.approx(0.3)
    assert s["near"]["stderr_d_per_cycle"] == pytest.approx(np.std([0.2, 0.4], ddof=1) / 2 ** 0.5)
    assert (s["near"]["up"], s["near"]["down"], s["near"]["still"]) == (2, 0, 0)
    assert s["far"]["mean_d_per_cycle"] == pytest.approx(-0.4)
    assert (s["far"]["up"], s["far"]["down"], s["far"]["still"]) == (0, 1, 1)
    s = kk.wall_summary(runs, near_d=20.0)
    assert s["near"]["walls"] == 1 and s["near"]["stderr_d_per_cycle"] is None
    empty = kk.wall_summary([])
    assert empty["near"]["walls"] == 0 and empty["near"]["mean_d_per_cycle"] is None


def test_two_ball_check_counts_the_flagged_runs_beside_kink_possible():
    runs = pd.DataFrame({"gamma": [3.0, 3.0, 7.0, 7.0, 7.0], "kinks": [False, None, True, True,
                                                                      False]})
    out = kk.two_ball_check(runs)
    assert [r["gamma"] for r in out] == [3.0, 7.0]
    assert [r["kinks_detected_in_runs"] for r in out] == [0, 2]
    assert [r["runs"] for r in out] == [2, 3]
    assert [r["kink_possible"] for r in out] == [bool(kink_possible(3.0)), bool(kink_possible(7.0))]
    assert kk.two_ball_check([]) == []


def test_kink_columns_and_kinks_per_run_round_trip():
    found = {"n": 2, "positions_over_d": [12.5, 112.25], "spacing_over_d": 99.75,
             "period_two_bins": 17}
    cols = kk.kink_columns(found)
    assert cols == {"n_kinks": 2, "kink_positions_d": "[12.5, 112.25]", "kink_spacing_d": 99.75,
                    "period_two_bins": 17}
    none = kk.kink_columns({"n": 0, "positions_over_d": [], "spacing_over_d": None,
                            "period_two_bins": 0})
    runs = pd.DataFrame([{"gamma": 7.0, "seed": 1, **cols}, {"gamma": 2.0, "seed": 0, **none}])
    runs.loc[1, "kink_spacing_d"] = np.nan               # a parquet column's missing spacing
    back = kk.kinks_per_run(runs)
    assert back == [{"gamma": 7.0, "seed": 1, "n": 2, "positions_over_d": [12.5, 112.25],
                     "spacing_over_d": 99.75, "period_two_bins": 17},
                    {"gamma": 2.0, "seed": 0, "n": 0, "positions_over_d": [],
                     "spacing_over_d": None, "period_two_bins": 0}]
    assert kk.kinks_per_run([]) == []
    with pytest.raises(ValueError, match="kink_positions_d"):   # a table with the number only
        kk.kinks_per_run(runs.drop(columns=["kink_positions_d"]))
    with pytest.raises(ValueError, match="found"):
        kk.kink_columns({"n": 1})


def test_h0_over_l_laws():
    assert kk.h0_over_l(7.0) == pytest.approx(0.27 * 3.0)
    assert kk.h0_over_l(7.0, "douady") == pytest.approx(0.16 * 2.8)
    np.testing.assert_allclose(kk.h0_over_l(np.array([4.0, 5.0])), [0.0, 0.27])
    with pytest.raises(ValueError, match="law"):
        kk.h0_over_l(5.0, "mine")


# --------------------------------------------------------------------------- over runs and seeds
def runs_with_f2(ranges: dict, gammas) -> pd.DataFrame:
    """Runs flagging f/2 inside each seed's range, nothing else."""
    return pd.DataFrame([{"gamma": g, "seed": s, "f2_waves": lo <= g <= hi, "mound": False}
                         for s, (lo, hi) in ranges.items() for g in gammas])


def test_onsets_per_seed_and_their_spread():
    gammas = np.round(np.arange(1.0, 4.01, 0.2), 1)
    out = waves.onsets_per_seed(runs_with_f2({0: (2.0, 3.0), 1: (2.2, 3.4)}, gammas))
    assert out["per_seed"][0]["f2_waves"] == {"onset": 2.0, "end": 3.0}
    assert out["per_seed"][1]["f2_waves"] == {"onset": 2.2, "end": 3.4}
    sp = out["spread"]["f2_waves"]
    assert sp["onset"]["mean"] == pytest.approx(2.1) and sp["onset"]["seeds"] == 2
    assert sp["onset"]["std"] == pytest.approx(np.std([2.0, 2.2], ddof=1))
    assert out["spread"]["mound"] == {"onset": None, "end": None}
    one = waves.onsets_per_seed(runs_with_f2({3: (1.4, 1.8)}, gammas))
    assert one["spread"]["f2_waves"]["onset"] == {"mean": 1.4, "std": None, "seeds": 1}


def test_f2_range_of_runs():
    gammas = [1.2, 1.4, 1.6, 1.8]
    runs = runs_with_f2({0: (1.4, 1.6), 1: (1.6, 1.8)}, gammas)
    r = waves.f2_range(runs)
    assert r["gammas"] == gammas and r["share"] == [0.0, 0.5, 1.0, 0.5] and r["runs"] == 8
    assert (r["onset"], r["end"]) == (1.4, 1.8)                  # a share of 1/2 counts
    assert waves.f2_range(runs, level=1.0)["onset"] == 1.6
    assert waves.f2_range([]) is None


def test_dispersion_of_runs_recovers_the_law_it_was_made_from():
    f = np.array([8.0, 10.0, 12.0, 15.0, 15.0])
    lam_d = waves.dispersion_law(f, 19.3, 4.7, D)
    runs = pd.DataFrame({"frequency": [*f, 9.0], "surface_subharmonic": ["f/2"] * 5 + [None],
                         "surface_wavelength_d": [*lam_d, 80.0]})
    fit = waves.dispersion_of_runs(runs, diameter=D)
    assert fit["lambda0_over_d"] == pytest.approx(19.3) and fit["g_eff_m_s2"] == pytest.approx(4.7)
    assert fit["runs"] == 5 and fit["frequencies"] == 4
    assert fit["rms_residual_over_d"] == pytest.approx(0.0, abs=1e-9)
    per = {p["frequency"]: p for p in fit["per_frequency"]}
    assert 9.0 not in per                                       # no f/2 waves at 9 Hz
    assert per[15.0]["runs_with_waves"] == 2 and per[15.0]["wavelength_over_d_sd"] == \
        pytest.approx(0.0, abs=1e-9)
    assert per[8.0]["wavelength_over_d_sd"] is None
    assert per[8.0]["thesis_fit_over_d"] == pytest.approx(19.3 + 4.7 / D / 64)
    one = runs[runs["frequency"] == 15.0]
    assert waves.dispersion_of_runs(one, diameter=D) is None    # one frequency: no fit
    with pytest.raises(ValueError, match="surface_wavelength_d"):
        waves.dispersion_of_runs(runs.drop(columns="surface_wavelength_d"), diameter=D)
