"""Figs 5.6, 5.7 and 5.17 measures on synthetic input with known answers:
the horizontal flow through a cell centre (entry_velocity), the linearity of
a profile (linearity, centreline_velocity, downward_flow_profile), the
block/cycle error ratio (cycle_error_factor), the impact phase and the gap
under the bed (impact_phase, bottom_gap), and the 2-sigma flat verdict."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
import xarray as xr

from dem import convection as cv
from dem import fields as fl
from dem.analysis.trends import verdict

CELL = 1e-3
W = 0.02


def synth_field(u_fn, v_fn, *, cycles=40, block=5, noise=2e-5, common=False, seed=0,
                jitter=0.3):
    """A long-term velocity field (and its blocks) of one disc per cell each
    cycle, displaced by (u_fn, v_fn)(end position) plus Gaussian noise: fresh
    per disc and cycle, or (``common``) one draw per cycle block shared by
    every disc and every cycle of the block."""
    grid = fl.Grid(W, 0.02, CELL, False)
    ltv = fl.LongTermVelocity(grid, block_cycles=block)
    rng = np.random.default_rng(seed)
    xs, ys = np.meshgrid(grid.x, grid.y)
    centres = np.column_stack([xs.ravel(), ys.ravel()])
    m = np.full(len(centres), 1e-6)
    eps = None
    for c in range(cycles):
        after = centres + rng.uniform(-jitter, jitter, centres.shape) * CELL
        d = np.column_stack([u_fn(after[:, 0], after[:, 1]), v_fn(after[:, 0], after[:, 1])])
        if common:
            if c % block == 0:
                eps = rng.normal(0.0, noise, 2)
            d = d + eps
        else:
            d = d + rng.normal(0.0, noise, d.shape)
        ltv.add_pair(after - d, after, m, cycle=c)
    return ltv.dataset(), ltv.blocks()


# --------------------------------------------------------------------------- linearity
def test_linearity_of_a_line_and_of_a_parabola():
    y = np.linspace(0.0, 1.0, 30)
    line = linearity = cv.linearity(y, 2.0 + 3.0 * y)
    assert line["slope"] == pytest.approx(3.0) and line["intercept"] == pytest.approx(2.0)
    assert line["r2"] == pytest.approx(1.0) and abs(line["curvature"]) < 1e-9
    par = cv.linearity(y, y ** 2)                 # slope 0 -> 2: change 2 / mean slope 1
    assert par["curvature"] == pytest.approx(2.0, rel=1e-9)
    y2 = np.linspace(1.0, 3.0, 30)                # y^2 on [1, 3]: 2 (3 - 1) / (3 + 1) = 1
    assert cv.linearity(y2, y2 ** 2)["curvature"] == pytest.approx(1.0, rel=1e-9)
    del linearity


def test_linearity_chi2_and_replicate_errors_match_the_noise():
    rng = np.random.default_rng(3)
    y = np.linspace(0.0, 1.0, 25)
    reps = 1.0 + 0.5 * y + rng.normal(0.0, 0.05, (40, y.size))
    r = cv.linearity(y, reps.mean(axis=0), replicates=reps)
    assert r["error_source"] == "replicates"
    assert r["dof"] == 23 and 0.001 < r["p_value"] < 0.999
    assert abs(r["curvature"]) < 3 * r["curvature_err"]
    assert r["slope"] == pytest.approx(0.5, abs=4 * r["slope_err"])
    curved = 1.0 + 0.5 * y + 0.5 * y ** 2 + rng.normal(0.0, 0.05, (40, y.size))
    c = cv.linearity(y, curved.mean(axis=0), replicates=curved)
    assert c["curvature"] == pytest.approx(2 * 0.5 / 1.0, abs=4 * c["curvature_err"])
    assert c["curvature"] > 5 * c["curvature_err"] and c["p_value"] < 1e-3


def test_linearity_refuses_bad_input_by_name():
    y = np.linspace(0, 1, 5)
    with pytest.raises(ValueError, match="at least 4"):
        cv.linearity(y[:3], y[:3])
    with pytest.raises(ValueError, match="replicates"):
        cv.linearity(y, y, replicates=np.ones((1, 5)))
    with pytest.raises(ValueError, match="errors"):
        cv.linearity(y, y, errors=np.ones(4))
    with pytest.raises(ValueError, match="y must span"):
        cv.linearity(np.ones(5), y)


# --------------------------------------------------------------------------- fig 5.6
H = 0.012


def _u_two_layer(x, y):
    return np.where(y < H, 1e-4, -1e-4)


def test_entry_velocity_finds_the_sign_pattern_at_every_depth():
    field, blocks = synth_field(_u_two_layer, lambda x, y: 0 * y)
    left = cv.entry_velocity(field, 0.005, H, side="left", blocks=blocks)
    assert left["error_source"] == "cycle blocks (u)"
    assert left["n_below"] == 12 and left["n_above"] == 8
    assert left["fraction_below"] == 1.0 and left["fraction_above"] == 1.0
    assert left["significant_below"] == 1.0 and left["contrary_below"] == 0
    assert left["fraction_below_err"] < 1e-6     # every row's sign is certain
    np.testing.assert_allclose(left["u"][left["below"]], 1e-4, rtol=0.1)
    # the same field read for a right cell: every row points the wrong way
    right = cv.entry_velocity(field, 0.015, H, side="right", blocks=blocks)
    assert right["fraction_below"] == 0.0 and right["contrary_below"] == right["n_below"]


def test_entry_velocity_errors_from_blocks_without_u_are_the_calibrated_cycle_errors():
    field, blocks = synth_field(lambda x, y: 0 * y + 1e-6, lambda x, y: 0 * y, noise=2e-5)
    x = 4.5 * CELL                                # a column centre
    e_blocks = cv.entry_velocity(field, x, H, side="left", blocks=blocks)
    packed = blocks[["v", "occupied", "n_cycles"]]          # a packed store: no u
    e_packed = cv.entry_velocity(field, x, H, side="left", blocks=packed)
    e_none = cv.entry_velocity(field, x, H, side="left")
    assert "x max(1" in e_packed["error_source"] and e_packed["error_factor"] > 0
    # one disc a cell a cycle: the per-cycle error is noise / sqrt(cycles)
    np.testing.assert_allclose(np.median(e_none["u_err"]), 2e-5 / math.sqrt(40), rtol=0.15)
    # halfway between two columns: the mean of two independent cells, 1/sqrt(2) of that
    mid = cv.entry_velocity(field, 5.0 * CELL, H, side="left")
    np.testing.assert_allclose(np.median(mid["u_err"]), 2e-5 / math.sqrt(80), rtol=0.15)
    assert np.all(e_packed["u_err"] >= e_none["u_err"] - 1e-18)
    assert np.median(e_blocks["u_err"]) == pytest.approx(np.median(e_none["u_err"]), rel=0.3)
    # a few rows of the near-zero u point either way: the fraction carries an error
    assert 0.0 < e_none["fraction_below"] <= 1.0 and e_none["fraction_below_err"] > 0


def test_cycle_error_factor_is_one_for_independent_cycles_and_sqrt_block_for_shared_noise():
    zero = lambda x, y: 0 * y          # noqa: E731
    f1, b1 = synth_field(zero, zero, cycles=80, block=5)
    assert cv.cycle_error_factor(f1, b1) == pytest.approx(1.0, abs=0.25)
    f2, b2 = synth_field(zero, zero, cycles=160, block=5, common=True)
    assert cv.cycle_error_factor(f2, b2) == pytest.approx(math.sqrt(5), rel=0.3)
    with pytest.raises(ValueError, match="'u'"):
        cv.cycle_error_factor(f1, b1[["v", "occupied", "n_cycles"]], var="u")
    with pytest.raises(ValueError, match="var"):
        cv.cycle_error_factor(f1, b1, var="w")


# --------------------------------------------------------------------------- fig 5.7
def test_centreline_velocity_of_a_linear_and_a_quadratic_rise():
    lin, lb = synth_field(lambda x, y: 0 * y, lambda x, y: 0.01 * y, noise=1e-5)
    r = cv.centreline_velocity(lin, 0.015, blocks=lb)
    assert r["error_source"] == "cycle blocks" and r["n"] == 15
    assert r["slope"] == pytest.approx(0.01, abs=4 * r["slope_err"])
    assert abs(r["curvature"]) < 3 * r["curvature_err"]
    quad, qb = synth_field(lambda x, y: 0 * y, lambda x, y: 1.0 * y ** 2, noise=1e-5)
    q = cv.centreline_velocity(quad, 0.015, blocks=qb)
    ys = q["y"]                                   # y^2 on [y0, y1]: 2 (y1 - y0) / (y0 + y1)
    want = 2 * (ys.max() - ys.min()) / (ys.max() + ys.min())
    assert q["curvature"] == pytest.approx(want, rel=0.1)
    assert verdict(q["curvature"], q["curvature_err"], "~0", zero_sigma=2.0) == "disagrees"


def test_downward_flow_profile_is_linear_where_the_wall_flow_grows_linearly():
    # down at the left wall (x < 4 mm) with a speed growing linearly with height
    field, _ = synth_field(lambda x, y: 0 * y, lambda x, y: np.where(x < 0.004, -0.02 * y, 0.0),
                           noise=1e-6, cycles=200, jitter=0.5)
    r = cv.downward_flow_profile(field, 0.004, 0.015, side="left")
    assert r["r2"] > 0.97 and abs(r["curvature"]) < 3 * r["curvature_err"]
    assert r["slope"] == pytest.approx(4 * 0.02 / CELL, rel=0.1)   # 4 columns, d = 0.02 y
    assert r["flow"][-1] > 5 * r["flow"][0] > 0
    with pytest.raises(ValueError, match="side"):
        cv.downward_flow_profile(field, 0.004, 0.015, side="middle")


# --------------------------------------------------------------------------- fig 5.17
def _impact_table(peak=0.725, width=0.008, bins=100):
    ph = (np.arange(bins) + 0.5) / bins
    dist = ((ph - peak + 0.5) % 1.0) - 0.5
    floor = 20.0 * np.exp(-0.5 * (dist / width) ** 2)
    in_flight = (ph > 0.2) & (ph < 0.65)
    floor = np.where(in_flight, 0.0, floor + 0.5)
    return pd.DataFrame({"phase": 2 * np.pi * ph, "phase_fraction": ph, "floor": floor,
                         "floor_err": np.full(bins, 0.05), "in_flight": in_flight})


@pytest.mark.parametrize("peak", [0.725, 0.995, 0.004])
def test_impact_phase_is_the_centroid_of_the_floor_peak(peak):
    t = _impact_table(peak)
    r = cv.impact_phase(t)
    assert ((r["phase"] - peak + 0.5) % 1.0) - 0.5 == pytest.approx(0.0, abs=0.003)
    assert 0.0 < r["phase_err"] < 0.01 and r["first_contact"] == pytest.approx(0.65)
    with pytest.raises(ValueError, match="column"):
        cv.impact_phase(t, column="lid")


def _phase_ds(shift_walls=1, shift_centre=3, nx=20, ny=15):
    x = (np.arange(nx) + 0.5) * CELL
    rest = np.ones((ny, nx))
    flight = np.zeros((ny, nx))
    for c in range(nx):
        s = shift_walls if (x[c] < 0.15 * W or x[c] > 0.85 * W) else shift_centre
        flight[s:, c] = 1.0
    return xr.Dataset({"number": (("phase", "y", "x"), np.stack([rest, flight]))},
                      coords={"phase": [0.5, 3.8], "x": x, "y": (np.arange(ny) + 0.5) * CELL},
                      attrs={"cell_size": CELL, "width": W})


def test_bottom_gap_measures_the_rise_of_the_bottom_at_the_walls_and_the_centre():
    g = cv.bottom_gap(_phase_ds(), 3.8, rest=0.5)
    assert g["walls"] == pytest.approx(1 * CELL) and g["centre"] == pytest.approx(3 * CELL)
    assert g["difference"] == pytest.approx(2 * CELL)
    assert cv.bottom_gap(_phase_ds(), 0.5, rest=0.5)["difference"] == 0.0
    with pytest.raises(ValueError, match=r"phase must be one of the Dataset's phases .*got 1\.0"):
        cv.bottom_gap(_phase_ds(), 1.0, rest=0.5)
    with pytest.raises(ValueError, match="rest must be one of the Dataset's phases"):
        cv.bottom_gap(_phase_ds(), 3.8, rest=1.0)
    with pytest.raises(ValueError, match="phase_field"):
        cv.bottom_gap(xr.Dataset(), 3.8, rest=0.5)


def test_flat_verdict_within_two_sigma():
    assert verdict(1.9, 1.0, "~0", zero_sigma=2.0) == "agrees"
    assert verdict(2.1, 1.0, "~0", zero_sigma=2.0) == "disagrees"
    assert verdict(2.9, 1.0, "~0") == "agrees"           # the default stays 3 sigma
    with pytest.raises(ValueError, match="zero_sigma"):
        verdict(1.0, 1.0, "~0", zero_sigma=0.0)


def _velocity_ds(settled_walls=5, settled_centre=3, nx=20, ny=15):
    """Bottom rows at rest (relative to the bottom), the rows above falling at
    0.1 m/s; phase 0: every column settled through."""
    x = (np.arange(nx) + 0.5) * CELL
    vy = np.full((2, ny, nx), 0.3)                # a common offset (e.g. the c.o.m.) drops out
    for c in range(nx):
        k = settled_walls if (x[c] < 0.15 * W or x[c] > 0.85 * W) else settled_centre
        vy[1, k:, c] -= 0.1
    num = np.ones((2, ny, nx))
    num[:, 12:] = 0.0                             # the bed is 12 rows deep
    return xr.Dataset({"vy": (("phase", "y", "x"), vy), "number": (("phase", "y", "x"), num)},
                      coords={"phase": [0.5, 4.5], "x": x, "y": (np.arange(ny) + 0.5) * CELL},
                      attrs={"cell_size": CELL, "width": W})


def test_settled_layer_is_the_part_at_rest_below_the_falling_bed():
    r = cv.settled_layer(_velocity_ds(), 4.5, threshold=0.05)
    assert r["walls"] == pytest.approx(5 * CELL) and r["centre"] == pytest.approx(3 * CELL)
    assert r["walls_fraction"] == pytest.approx(5 / 12) and r["bed"] == pytest.approx(12 * CELL)
    assert r["through"] == 0.0 and r["walls_err"] == 0.0
    done = cv.settled_layer(_velocity_ds(), 0.5, threshold=0.05)
    assert done["through"] == 1.0 and done["centre_fraction"] == 1.0
    # a threshold above the falling speed: nothing counts as falling
    assert cv.settled_layer(_velocity_ds(), 4.5, threshold=0.2)["through"] == 1.0
    with pytest.raises(ValueError, match="threshold"):
        cv.settled_layer(_velocity_ds(), 4.5, threshold=0.0)
    with pytest.raises(ValueError, match="phase"):
        cv.settled_layer(_velocity_ds(), 1.0, threshold=0.05)
