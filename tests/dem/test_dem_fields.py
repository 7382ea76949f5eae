"""Coarse-grained fields (dem.fields) and convection measures (dem.convection):
synthetic particle sets whose fields are known exactly, the flux identity
(mass conservation through every horizontal line), a synthetic convection
roll, the (5.1)/(5.2) fits, two short DEM beds (frictional walls: particles
go down the walls; periodic: no wall flow), netCDF round trip, plots, and the
bad-input catalogue."""
import math
import os
import tempfile
from types import SimpleNamespace

import matplotlib
import numpy as np
import pandas as pd
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import dem  # noqa: E402
from dem import convection as cv  # noqa: E402
from dem import fields as fl  # noqa: E402
from dem import waves  # noqa: E402

CELL = 1.0e-3
GRID = fl.Grid(width=20 * CELL, height=10 * CELL, cell_size=CELL)
TWO_PI = 2 * math.pi


def symmetric_points(grid, rng):
    """Four points per cell, symmetric about its centre, masses equal in
    opposite pairs: the mass centre of every cell is the cell centre."""
    X, Y = np.meshgrid(grid.x, grid.y)
    c = np.stack([X.ravel(), Y.ravel()], axis=1)
    n = c.shape[0]
    a = rng.uniform(0.05, 0.45, (n, 2)) * grid.cell
    m1, m2 = rng.uniform(1.0, 2.0, (2, n))
    b = a * [1, -1]
    pts = np.concatenate([c + a, c - a, c + b, c - b])
    ms = np.concatenate([m1, m1, m2, m2]) * 1e-6
    return pts, ms, c


# --------------------------------------------------------------------------- grid
def test_grid_cells_tile_the_width_just_above_the_requested_size():
    g = fl.Grid(width=0.1, height=0.03, cell_size=1.1e-3)
    assert g.nx == 90 and g.cell == pytest.approx(0.1 / 90) and g.cell >= 1.1e-3
    assert g.ny == math.ceil(0.03 / g.cell) and g.ny * g.cell >= 0.03
    assert np.allclose(np.diff(g.x), g.cell) and g.x[0] == pytest.approx(g.cell / 2)
    assert fl.Grid(width=0.02, height=0.01, cell_size=1e-3).nx == 20   # exact fit kept


# --------------------------------------------------------------------------- (3.1)-(3.2) exactness
@pytest.mark.parametrize("bin_at", fl.BIN_AT)
@pytest.mark.parametrize("periodic", [False, True])
def test_uniform_translation_is_returned_in_every_cell(bin_at, periodic):
    g = fl.Grid(GRID.width, GRID.height, CELL, periodic)
    rng = np.random.default_rng(1)
    before = np.column_stack([rng.uniform(0, g.width, 3000), rng.uniform(0, 8 * CELL, 3000)])
    d = np.array([0.37, -0.21]) * CELL
    after = before + d
    if periodic:                       # particles near the seam wrap around
        after[:, 0] %= g.width
    else:
        before[:, 0] = np.clip(before[:, 0], 0.5 * CELL, g.width - 0.5 * CELL)
        after = before + d
    acc = fl.LongTermVelocity(g, bin_at=bin_at)
    acc.add_pair(before, after, rng.uniform(1, 3, 3000) * 1e-6)
    ds = acc.dataset()
    occ = ds.occupied.values > 0
    assert occ.sum() > 150
    assert np.allclose(ds.u.values[occ], d[0], rtol=0, atol=1e-15)
    assert np.allclose(ds.v.values[occ], d[1], rtol=0, atol=1e-15)
    assert np.isnan(ds.u.values[~occ]).all()


ROT = 0.3
LINEAR_MAPS = {
    "rotation": np.array([[math.cos(ROT), -math.sin(ROT)], [math.sin(ROT), math.cos(ROT)]]),
    "shear": np.array([[1.0, 0.35], [0.0, 1.0]]),
    "strain": np.array([[1.2, 0.0], [0.1, 0.9]]),
}


@pytest.mark.parametrize("bin_at", fl.BIN_AT)
@pytest.mark.parametrize("name", LINEAR_MAPS)
def test_linear_displacement_fields_are_returned_exactly(name, bin_at):
    """after = x0 + A (before - x0) (solid rotation, simple shear, strain):
    binned at p = x0 + P (before - x0) with P = I, A or (I + A)/2, the
    displacement (A - I) P^-1 (p - x0) is linear in p, so the mass average of
    a cell whose mass centre is its centre is the field at the centre."""
    A = LINEAR_MAPS[name]
    P = {"start": np.eye(2), "end": A, "midpoint": 0.5 * (np.eye(2) + A)}[bin_at]
    x0 = np.array([0.5 * GRID.width, 0.4 * GRID.height])
    pts, ms, centres = symmetric_points(GRID, np.random.default_rng(2))
    before = x0 + (pts - x0) @ np.linalg.inv(P).T
    after = x0 + (before - x0) @ A.T
    ds = fl.LongTermVelocity(GRID, bin_at=bin_at)
    ds.add_pair(before, after, ms)
    ds = ds.dataset()
    want = (centres - x0) @ ((A - np.eye(2)) @ np.linalg.inv(P)).T
    assert (ds.occupied.values == 1).all()
    assert np.allclose(ds.u.values.ravel(), want[:, 0], rtol=0, atol=1e-15)
    assert np.allclose(ds.v.values.ravel(), want[:, 1], rtol=0, atol=1e-15)
    assert np.allclose(ds.number.values, 4) and np.allclose(ds.number_density, 4 / CELL ** 2)
    m_cell = ms.reshape(4, -1).sum(axis=0).reshape(GRID.ny, GRID.nx)
    assert np.allclose(ds.mass.values, m_cell)


def test_cycle_average_3_2_over_occupied_cycles_with_scatter():
    rng = np.random.default_rng(3)
    p = np.column_stack([rng.uniform(0, GRID.width, 2000), rng.uniform(0, 6 * CELL, 2000)])
    m = np.full(2000, 1e-6)
    d1, d2 = np.array([0.1, 0.2]) * CELL, np.array([0.3, -0.4]) * CELL
    acc = fl.LongTermVelocity(GRID)
    acc.add_pair(p - d1, p, m)
    acc.add_pair(p - d2, p, m)
    lone = np.array([[0.5 * CELL, 9.5 * CELL]])       # a cell occupied in one cycle only
    acc.add_pair(lone - d1, lone, m[:1])
    ds = acc.dataset()
    assert int(ds.n_cycles) == 3
    bulk = ds.occupied.values == 2
    assert np.allclose(ds.u.values[bulk], 0.5 * (d1[0] + d2[0]), atol=1e-15)
    assert np.allclose(ds.v.values[bulk], 0.5 * (d1[1] + d2[1]), atol=1e-15)
    assert np.allclose(ds.v_var.values[bulk], (0.5 * (d1[1] - d2[1])) ** 2, atol=1e-18)
    assert ds.occupied.values[9, 0] == 1 and ds.v.values[9, 0] == pytest.approx(d1[1])


def test_streaming_add_forms_displacements_from_consecutive_cycles_and_skips_gaps():
    rng = np.random.default_rng(4)
    p0 = np.column_stack([rng.uniform(0, GRID.width, 500), rng.uniform(0, 5 * CELL, 500)])
    m = np.full(500, 1e-6)
    d = np.array([0.0, 0.1]) * CELL
    acc = fl.LongTermVelocity(GRID)
    for c in (0, 1, 2):
        acc.add(p0 + c * d, m, cycle=c)
    acc.add(p0 + 10 * d, m, cycle=5)       # cycles 3, 4 missed: no displacement across the gap
    acc.add(p0 + 11 * d, m, cycle=6)
    ds = acc.dataset()
    assert acc.n_cycles == 3 and ds.attrs["gaps"] == 1
    occ = ds.occupied.values > 0
    assert np.allclose(ds.v.values[occ], d[1], atol=1e-15)
    with pytest.raises(ValueError, match="positions"):
        acc.add(p0[:10], m[:10], cycle=7)
    whole = fl.long_term_velocity([p0 + c * d for c in range(4)], m, GRID)
    assert int(whole.n_cycles) == 3 and np.allclose(whole.v.values[whole.occupied.values > 0], d[1])


def test_period_cycles_removes_the_alternation_of_a_period_two_bed():
    """A bed that alternates between two states every cycle (f/2 waves, period
    doubling) on top of a slow drift: one-cycle displacements binned at their
    end show the alternation as a flow of +-A per cycle; comparing positions
    two cycles apart recovers the drift exactly, per cycle, and its fluxes and
    crossings."""
    rng = np.random.default_rng(11)
    n = 600
    p0 = np.column_stack([rng.uniform(0, GRID.width, n), rng.uniform(2 * CELL, 6 * CELL, n)])
    m = np.full(n, 1e-6)
    drift = np.array([0.0, 0.01]) * CELL                 # per cycle
    jump = np.where((p0[:, 0] < 0.5 * GRID.width)[:, None], 1.0, -1.0) * np.array([0.0, 1.5]) * CELL

    def at(c):                                            # alternates: +jump in odd cycles
        return p0 + c * drift + (c % 2) * jump

    one = fl.LongTermVelocity(GRID)
    two = fl.LongTermVelocity(GRID, period_cycles=2)
    for c in range(12):
        one.add(at(c), m, cycle=c)
        if c % 2 == 0:                                    # the observer skips odd cycles
            two.add(at(c), m, cycle=c)
    d1, d2 = one.dataset(), two.dataset()
    assert int(d1.n_cycles) == 11 and int(d2.n_cycles) == 5 and d2.attrs["gaps"] == 0
    assert d2.attrs["period_cycles"] == 2
    occ = d2.occupied.values > 0
    assert np.allclose(d2.v.values[occ], drift[1], atol=1e-15)      # the drift, per cycle
    assert np.allclose(d2.u.values[occ], 0.0, atol=1e-15)
    # one-cycle displacements: cells see +-(jump) far above the drift
    assert np.nanmax(np.abs(d1.v.values)) > 50 * drift[1]
    # flux and crossings per cycle: the total number flux is n * drift / area per cycle
    A = GRID.cell ** 2
    assert float(d2.number_flux_y.sum()) * A == pytest.approx(n * drift[1], rel=1e-9)
    with pytest.raises(ValueError, match="period_cycles"):
        fl.LongTermVelocity(GRID, period_cycles=0)
    gap = fl.LongTermVelocity(GRID, period_cycles=2)
    gap.add(at(0), m, cycle=0)
    gap.add(at(1), m, cycle=1)                           # not 2 cycles later: a gap, no sum
    assert gap.gaps == 1 and gap.n_cycles == 0


def test_blocks_pool_back_to_the_whole_run():
    rng = np.random.default_rng(5)
    acc = fl.LongTermVelocity(GRID, block_cycles=3)
    p = np.column_stack([rng.uniform(0, GRID.width, 800), rng.uniform(0, 5 * CELL, 800)])
    m = rng.uniform(1, 2, 800) * 1e-6
    for _ in range(9):
        q = p + rng.normal(0, 0.3 * CELL, p.shape)
        q[:, 0] = np.clip(q[:, 0], 0, GRID.width - 1e-9)
        acc.add_pair(p, q, m)
        p = q
    blocks = acc.blocks()
    assert blocks.sizes["block"] == 3 and (blocks.n_cycles.values == 3).all()
    pooled = fl.combine(blocks)
    whole = acc.dataset()
    for name in ("u", "v", "u_var", "v_var", "number_density", "mass", "number_flux_y",
                 "mass_flux_x", "crossings", "mass_crossings"):
        xr.testing.assert_allclose(pooled[name], whole[name], rtol=1e-12, atol=1e-20)
    assert (pooled.occupied.values == whole.occupied.values).all()
    seeds = fl.combine([blocks.isel(block=0), blocks.isel(block=1)], dim="seed")
    assert int(seeds.n_cycles) == 6


# --------------------------------------------------------------------------- flux identity
def below(y, grid, k):
    return np.floor(y / grid.cell) < k


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2 ** 31 - 1), step=st.floats(0.01, 4.0), periodic=st.booleans())
def test_crossings_conserve_mass_through_every_horizontal_line(seed, step, periodic):
    """Over one cycle, the net number (and mass) going up through any grid
    line equals the drop of the number (mass) below it."""
    g = fl.Grid(GRID.width, GRID.height, CELL, periodic)
    rng = np.random.default_rng(seed)
    n = 400
    before = np.column_stack([rng.uniform(0, g.width, n), rng.uniform(-CELL, 11 * CELL, n)])
    after = before + rng.normal(0, step * CELL, (n, 2))
    if periodic:
        after[:, 0] %= g.width
    else:
        after[:, 0] = np.clip(after[:, 0], 0, g.width * (1 - 1e-12))
    m = rng.uniform(1, 3, n)
    number, mass = fl.line_crossings(before, after, m, g)
    for k in range(g.ny + 1):
        b0, b1 = below(before[:, 1], g, k), below(after[:, 1], g, k)
        assert number[k].sum() == pytest.approx(b0.sum() - b1.sum(), abs=1e-9)
        assert mass[k].sum() == pytest.approx(m[b0].sum() - m[b1].sum(), abs=1e-9)


def test_crossings_are_binned_at_the_crossing_point():
    g = GRID
    before = np.array([[2.5 * CELL, 0.5 * CELL], [10.2 * CELL, 4.5 * CELL]])
    after = np.array([[4.5 * CELL, 2.5 * CELL], [10.2 * CELL, 1.5 * CELL]])
    n, _ = fl.line_crossings(before, after, np.ones(2), g)
    # first: up through y = 1 at x = 3.5 cells, y = 2 at x = 4.5 -> columns 3 and 4
    assert n[1, 3] == 1 and n[2, 4] == 1
    # second: down through lines 2, 3, 4 in column 10
    assert n[2, 10] == n[3, 10] == n[4, 10] == -1
    assert np.count_nonzero(n) == 5


# --------------------------------------------------------------------------- synthetic convection roll
ROLL_CYCLES = 120


@pytest.fixture(scope="module")
def roll():
    """Two counter-rotating rolls from psi = A f(x) g(y): f = s (1 - s)^3
    (s = distance from the nearer wall / (W/2)) peaks at w = W/8; g = t^2 (1 - t)
    (t = y/H) at h = 2H/3. Down at the walls, up in the middle; the particles
    (16 per cell on a lattice shifted each cycle along the R2 low-discrepancy
    sequence: uniform density, small counting noise) follow the flow map for
    one cycle (RK4), at most 0.14 cell per cycle. One accumulator per bin_at."""
    W, H = 40 * CELL, 20 * CELL
    L = W / 2
    A = CELL * L

    def vel(p):
        x, y = p[:, 0], p[:, 1]
        left = x < L
        s = np.where(left, x, W - x) / L
        t = y / H
        f = s * (1 - s) ** 3
        fp = ((1 - s) ** 3 - 3 * s * (1 - s) ** 2) / L
        gy = t * t * (1 - t)
        gp = (2 * t - 3 * t * t) / H
        return np.stack([A * f * gp * np.where(left, 1, -1), -A * fp * gy], axis=1)

    sp = CELL / 4
    X, Y = np.meshgrid((np.arange(int(W / sp)) + 0.5) * sp, (np.arange(int(H / sp)) + 0.5) * sp)
    lattice = np.stack([X.ravel(), Y.ravel()], axis=1)
    alpha = 1 / np.array([1.324717957244746, 1.324717957244746 ** 2])
    grid = fl.Grid(W, H + 2 * CELL, CELL)
    accs = {b: fl.LongTermVelocity(grid, bin_at=b, block_cycles=ROLL_CYCLES // 4) for b in fl.BIN_AT}
    m = np.full(len(lattice), 1e-6)
    for c in range(ROLL_CYCLES):
        p0 = lattice + ((0.5 + c * alpha) % 1.0 - 0.5) * sp
        q = p0.copy()
        dt = 1 / 4
        for _ in range(4):
            k1 = vel(q)
            k2 = vel(q + dt / 2 * k1)
            k3 = vel(q + dt / 2 * k2)
            k4 = vel(q + dt * k3)
            q = q + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        for acc in accs.values():
            acc.add_pair(p0, q, m)
    n = 1 / sp ** 2
    expect = {"h": 2 * H / 3, "w": L / 4,
              "w_jd": n * A * (0.25 * 0.75 ** 3) * ((2 / 3) ** 2 / 3)}   # n psi(w, h)
    return accs, expect


@pytest.mark.parametrize("bin_at,tol_h", [("midpoint", 0.1), ("end", 0.2), ("start", 0.2)])
def test_synthetic_convection_roll_gives_h_w_and_the_downward_flux(roll, bin_at, tol_h):
    """end/start binning shift the field by half a displacement (0.07 cell
    here; the thesis's convection moves ~0.05 d per cycle), midpoint not."""
    accs, expect = roll
    acc = accs[bin_at]
    ds = acc.dataset()
    cells = cv.convection_cells(ds, blocks=acc.blocks())
    assert cells.found.all()
    for side in ("left", "right"):
        r = cells.loc[side]
        assert abs(r.h - expect["h"]) < tol_h * CELL, (side, r.h / CELL)
        assert abs(r.w - expect["w"]) < 0.1 * CELL, (side, r.w / CELL)
        assert r.w_jd == pytest.approx(expect["w_jd"], rel=0.06)    # counting noise ~ 3 %
        assert r.j_d == pytest.approx(r.w_jd / r.w)
        assert r.h_err < 0.5 * CELL and r.w_jd_err < 0.1 * r.w_jd
    assert cells.loc["right", "x_centre"] == pytest.approx(ds.attrs["width"] - cells.loc["right", "w"])
    # the wall columns carry the downward boundary layer: Delta y_w < 0
    assert fl.wall_convection(ds).dy_w < 0
    # the field's number flux and the counted crossings describe the same flow
    D = cv.downward_flow(ds, "left")
    k = int(round(expect["h"] / CELL))
    e = int(round(expect["w"] / CELL))
    from_field = -(ds.number_flux_y.isel(y=[k - 1, k]).mean("y").values[:e] * CELL).sum()
    assert float(D.isel(y_edge=k, distance=e)) == pytest.approx(from_field, rel=0.06)


def test_no_downward_flow_means_no_convection_cell():
    rng = np.random.default_rng(6)
    p = np.column_stack([rng.uniform(0, GRID.width, 3000), rng.uniform(0, 8 * CELL, 3000)])
    acc = fl.LongTermVelocity(GRID)
    acc.add_pair(p, p + [0.0, 0.0], np.ones(3000))
    cells = cv.convection_cells(acc.dataset())
    assert not cells.found.any() and (cells.j_d == 0).all() and cells.h.isna().all()


# --------------------------------------------------------------------------- fits (5.1), (5.2)
D = 1.0e-3
FIG_5_5 = {"cosh": (0.14 * D, 0.0030 * D, 3.86 * D), "bessel": (0.14 * D, 0.0055 * D, 3.56 * D)}
X50 = (np.arange(50) + 0.5) * D


@pytest.mark.parametrize("model", cv.MODELS)
def test_fits_recover_the_thesis_fig_5_5_parameters(model):
    fn = cv.profile_cosh if model == "cosh" else cv.profile_bessel
    v_c, B, x_c = FIG_5_5[model]
    v = fn(X50, v_c, B, x_c, 25 * D)
    f = cv.fit_profile(X50, v, centre=25 * D, model=model)
    assert f.success and f.rms < 1e-9 * D
    assert (f.v_c, f.B, f.x_c) == pytest.approx((v_c, B, x_c), rel=1e-6)
    noisy = v + np.random.default_rng(7).normal(0, 0.01 * D, v.size)
    g = cv.fit_profile(X50, noisy, centre=25 * D, model=model)
    for name, true in zip(("v_c", "B", "x_c"), (v_c, B, x_c)):
        assert abs(getattr(g, name) - true) < 4 * g.errors[name], name
    assert 0.6 * 0.01 * D < g.rms < 1.2 * 0.01 * D
    assert np.allclose(g.residuals, noisy - g.predict(X50))


def test_cosh_and_bessel_fits_are_indistinguishable_as_in_fig_5_5():
    v = cv.profile_bessel(X50, *FIG_5_5["bessel"], 25 * D)
    f = cv.fit_profile(X50, v, centre=25 * D, model="cosh")
    assert f.rms < 0.02 * (v.max() - v.min())


def synthetic_profile_field(cycles, noise, seed=0):
    """One particle per cell centre, displaced each cycle by the (5.1) profile
    of fig 5.5 (plus noise): the field of each row is that profile."""
    g = fl.Grid(50 * D, 20 * D, D)
    X, Y = np.meshgrid(g.x, g.y)
    p = np.stack([X.ravel(), Y.ravel()], axis=1)
    v = cv.profile_cosh(p[:, 0], *FIG_5_5["cosh"], 25 * D)
    rng = np.random.default_rng(seed)
    acc = fl.LongTermVelocity(g, block_cycles=1)
    for _ in range(cycles):
        d = np.column_stack([np.zeros(len(p)), v + rng.normal(0, noise, len(p))])
        acc.add_pair(p - d, p, np.ones(len(p)))
    return acc


def test_fit_vertical_profile_from_a_field_with_block_errors():
    exact = synthetic_profile_field(2, 0.0)
    f = cv.fit_vertical_profile(exact.dataset(), 10 * D)
    assert (f.v_c, f.B, f.x_c) == pytest.approx(FIG_5_5["cosh"], rel=1e-6)
    acc = synthetic_profile_field(8, 0.02 * D, seed=1)
    g = cv.fit_vertical_profile(acc.dataset(), 10.3 * D, model="cosh", blocks=acc.blocks())
    assert set(g.block_errors) == {"v_c", "B", "x_c"}
    for name, true in zip(("v_c", "B", "x_c"), FIG_5_5["cosh"]):
        assert abs(getattr(g, name) - true) < 5 * g.block_errors[name], name
    prof = cv.vertical_profile(acc.dataset(), 10.3 * D)
    assert prof.sizes["x"] == 50 and prof.attrs["units"] == "m/cycle"
    assert "v_c_block_err" in g.as_dict()


# --------------------------------------------------------------------------- surface and mound
def stacks(heights, grid, r):
    """Columns of touching discs of radius r: column i holds heights[i] discs."""
    pts = [(x, (2 * k + 1) * r) for x, n in zip(grid.x, heights) for k in range(n)]
    return np.array(pts), np.full(len(pts), r)


def test_surface_height_top_and_density_methods():
    g = fl.Grid(10 * CELL, 12 * CELL, CELL)
    heights = [3, 4, 5, 6, 0, 7, 6, 5, 4, 3]
    p, r = stacks(heights, g, 0.5 * CELL)
    top = fl.surface_height(p, r, g)
    assert np.allclose(top, np.array(heights) * CELL)
    two = fl.surface_height(p, r, g, n_top=2)
    want2 = np.where(np.array(heights) > 0, (np.array(heights) - 0.5) * CELL, 0.0)
    assert np.allclose(two, want2)
    dens = fl.surface_height(p, r, g, method="density", window=1)
    assert np.all(np.abs(dens - np.array(heights) * CELL) < CELL)
    assert dens[4] == 0.0


def test_mound_is_detected_only_above_the_cycle_to_cycle_scatter():
    g = fl.Grid(40 * CELL, 30 * CELL, CELL)
    rng = np.random.default_rng(8)
    sigma = 0.5 * CELL
    x = g.x
    results = {}
    for M in (0.0, 4 * sigma):
        sp = fl.SurfaceProfile(g, phases=(0.0,), keep=True)
        true = 15 * CELL + M * (1 - ((x - g.width / 2) / (g.width / 2)) ** 2)
        for c in range(60):
            h = np.round((true + rng.normal(0, sigma, x.size)) / CELL).astype(int)
            p, r = stacks(h, g, 0.5 * CELL)
            sp.add(p, r, phase=0.0, cycle=c)
        ds = sp.dataset()
        results[M] = fl.mound(ds)
        assert ds.profile.shape == (1, 60, 40)
    flat, mound = results[0.0], results[4 * sigma]
    assert not flat["detected"] and abs(flat["height"]) < 4 * flat["stderr"]
    centre = np.abs(x - g.width / 2) <= 0.1 * g.width
    walls = (x < 0.1 * g.width) | (x > 0.9 * g.width)
    expect = 4 * sigma * ((1 - ((x[centre] - g.width / 2) / (g.width / 2)) ** 2).mean()
                          - (1 - ((x[walls] - g.width / 2) / (g.width / 2)) ** 2).mean())
    assert mound["detected"] and abs(mound["height"] - expect) < 4 * mound["stderr"] + 0.05 * CELL
    assert 0.5 * sigma < mound["scatter"] < 2 * sigma


def test_a_settled_bed_has_no_mound_however_still_it_is():
    """A bed at rest has no cycle-to-cycle scatter, so a static relief of a
    tenth of a diameter (a wall-ordered packing) passes the scatter test; the
    floor of fields.MOUND_FLOOR diameters rejects it and keeps a real mound."""
    g = fl.Grid(40 * CELL, 30 * CELL, CELL)
    x = g.x
    centre = np.abs(x - g.width / 2) <= 0.1 * g.width
    found = {}
    for relief in (0.1, 2.0):
        sp = fl.SurfaceProfile(g, phases=(0.0,), attrs={"d_mean": CELL})
        for c in range(40):
            # the same bed every cycle: the centre columns one relief higher
            p, r = stacks(np.full(x.size, 15), g, 0.5 * CELL)
            p[:, 1] += np.where(centre[np.searchsorted(x, p[:, 0])], relief * CELL, 0.0)
            sp.add(p, r, phase=0.0, cycle=c)
        ds = sp.dataset()
        found[relief] = (fl.mound(ds), fl.mound(ds, floor=0.0))
    (still, still_no_floor), (real, _) = found[0.1], found[2.0]
    assert still["height"] == pytest.approx(0.1 * CELL) and still["scatter"] < 1e-5 * CELL
    assert still_no_floor["detected"] and not still["detected"]
    assert still["floor"] == pytest.approx(fl.MOUND_FLOOR * CELL)
    assert real["detected"] and real["height"] == pytest.approx(2.0 * CELL)


def _creeping_walls(speed_d: float, cycles: int = 41):
    """A bed whose wall columns sink ``speed_d`` diameters a cycle (with a
    small cycle-to-cycle jitter), the rest still: (field, blocks)."""
    g = fl.Grid(20 * CELL, 10 * CELL, CELL)
    gx, gy = np.meshgrid(g.x, (np.arange(8) + 0.5) * CELL)
    q0 = np.column_stack([gx.ravel(), gy.ravel()])
    wall = (q0[:, 0] < CELL) | (q0[:, 0] > g.width - CELL)
    rng = np.random.default_rng(3)
    frames = [q0 - np.outer(wall, [0.0, 1.0]) * CELL * (speed_d * c + 0.01 * speed_d
                                                        * rng.normal())
              for c in range(cycles)]
    return fl.long_term_velocity(frames, np.full(len(q0), 1e-6), g, block_cycles=8,
                                 attrs={"d_mean": CELL})


@pytest.mark.parametrize("speed_d,convecting", [(5e-4, False), (2e-3, True), (0.05, True)])
def test_wall_creep_below_the_floor_is_not_convection(speed_d, convecting):
    """A settled bed (Gamma <= 1) creeps down the walls by up to 7e-4 d/cycle
    with a tiny block error: significant against the error, not convection.
    Above fields.CONVECTION_FLOOR (1e-3 d/cycle) the same flow counts."""
    field, blocks = _creeping_walls(speed_d)
    wc = fl.wall_convection(field, blocks=blocks)
    assert wc.dy_w == pytest.approx(-speed_d * CELL, rel=0.05)
    assert wc.dy_w < -10 * wc.error                     # the error alone would accept it
    assert wc.floor == pytest.approx(fl.CONVECTION_FLOOR * CELL)
    assert wc.significant() is convecting
    assert fl.wall_convection(field, blocks=blocks, floor=0.0).significant()
    flags = waves.classify_phenomena(convection=wc).flags
    assert flags["convection"] is convecting
    left, right = (fl.wall_convection(field, blocks=blocks, side=s) for s in ("left", "right"))
    assert left.dy_w == pytest.approx(wc.dy_w, rel=1e-9) and right.dy_w == pytest.approx(wc.dy_w)
    assert left.n_cells + right.n_cells == wc.n_cells


def test_one_wall_alone():
    """side= picks the first or last column: a bed sinking at the left wall
    and rising at the right one has Delta y_w = 0 over both walls."""
    g = fl.Grid(20 * CELL, 10 * CELL, CELL)
    gx, gy = np.meshgrid(g.x, (np.arange(8) + 0.5) * CELL)
    q0 = np.column_stack([gx.ravel(), gy.ravel()])
    sign = np.where(q0[:, 0] < CELL, -1.0, np.where(q0[:, 0] > g.width - CELL, 1.0, 0.0))
    frames = [q0 + np.outer(sign, [0.0, 0.01 * CELL * c]) for c in range(9)]
    field = fl.long_term_velocity(frames, np.full(len(q0), 1e-6), g)
    both, left, right = (fl.wall_convection(field, side=s) for s in ("both", "left", "right"))
    assert left.dy_w == pytest.approx(-0.01 * CELL) and right.dy_w == pytest.approx(0.01 * CELL)
    assert abs(both.dy_w) < 1e-12 * CELL and left.significant() and not right.significant()


# --------------------------------------------------------------------------- phase-averaged velocity
def test_phase_velocity_relative_to_base_com_and_lab():
    pts, ms, centres = symmetric_points(GRID, np.random.default_rng(9))
    field = np.column_stack([np.sin(pts[:, 0] / GRID.width * 6), pts[:, 1] / GRID.height])
    vb = np.array([0.0, 0.12])
    out = {}
    for ref in ("base", "com", "lab"):
        pv = fl.PhaseVelocity(GRID, phases=(0.0, math.pi), reference=ref, period=2)
        for c in range(4):
            sign = 1.0 if c % 2 == 0 else -1.0
            pv.add(pts, vb + sign * field, ms, phase=math.pi, cycle=c, reference_velocity=vb)
        out[ref] = pv.dataset()
    base = out["base"].sel(phase=math.pi)
    cell_mean = (ms[:, None] * field).reshape(4, -1, 2).sum(axis=0) / ms.reshape(4, -1).sum(axis=0)[:, None]
    assert np.allclose(base.vx.isel(cycle_mod=0).values.ravel(), cell_mean[:, 0])
    assert np.allclose(base.vy.isel(cycle_mod=1).values.ravel(), -cell_mean[:, 1])
    com = (ms[:, None] * field).sum(axis=0) / ms.sum()
    assert np.allclose(out["com"].sel(phase=math.pi).vy.isel(cycle_mod=0).values.ravel(),
                       cell_mean[:, 1] - com[1])
    assert np.allclose(out["lab"].sel(phase=math.pi).vy.isel(cycle_mod=0).values.ravel(),
                       cell_mean[:, 1] + vb[1])
    assert (out["base"].n_samples.sel(phase=math.pi).values == [2, 2]).all()
    assert (out["base"].n_samples.sel(phase=0.0).values == 0).all()


# --------------------------------------------------------------------------- DEM beds
def convection_scene(lateral, seed=0):
    """Table 5.2 (mu = 1) narrowed to 200 discs, W/d = 16 (h0/d ~ 12), Gamma = 1.6."""
    return dem.Scene.preset("table_5_2", n_particles=200, width=16e-3, gamma=1.6,
                            lateral=lateral, seed=seed)


CYCLES, START, BLOCK = 30, 6, 4


@pytest.fixture(scope="module")
def walled_run():
    sim = dem.Simulation(convection_scene("walls"))
    ltv = fl.LongTermVelocity.for_simulation(sim, start_cycle=START, block_cycles=BLOCK)
    resting, flying = 0.1 * TWO_PI, 0.45 * TWO_PI
    pv = fl.PhaseVelocity.for_simulation(sim, phases=(resting, flying), reference="base")
    lab = fl.PhaseVelocity.for_simulation(sim, phases=(resting,), reference="lab")
    com = fl.PhaseVelocity.for_simulation(sim, phases=(flying,), reference="com")
    sp = fl.SurfaceProfile.for_simulation(sim, phases=(0.0,), start_cycle=START)
    frames = []

    def record(s):
        if fl._sample_index(s.phase, s.samples_per_cycle) == 0 and \
                fl._cycle_of(s, 0) >= START:
            frames.append(fl.container_frame(s.positions, s.base_offset, s.scene.width))

    result = sim.run(CYCLES, observers=[ltv, pv, lab, com, sp, record])
    return SimpleNamespace(sim=sim, ltv=ltv, pv=pv, lab=lab, com=com, sp=sp, frames=frames,
                           result=result, flying=flying, resting=resting)


def test_frictional_walls_carry_particles_down(walled_run):
    """Thesis ch. 3.2/5: with frictional walls at Gamma = 1.6 the cells next
    to the walls move down (Delta y_w < 0), well outside the block scatter."""
    acc = walled_run.ltv
    ds = acc.dataset()
    assert int(ds.n_cycles) == CYCLES - START and acc.blocks().sizes["block"] == (CYCLES - START) // BLOCK
    wc = fl.wall_convection(ds, blocks=acc.blocks())
    assert wc.dy_w < 0 and wc.dy_w < -3 * wc.error, wc
    cells = cv.convection_cells(ds)
    assert cells.found.all() and (cells.w_jd > 0).all()
    assert ds.attrs["phase"] == 0.0 and ds.attrs["d_mean"] == pytest.approx(1e-3)


def test_dem_line_crossings_conserve_the_particles(walled_run):
    ds = walled_run.ltv.dataset()
    first, last = walled_run.frames[0], walled_run.frames[-1]
    g = walled_run.ltv.grid
    C = int(ds.n_cycles)
    for k in range(g.ny + 1):
        net = float(ds.crossings.isel(y_edge=k).sum()) * C
        assert net == pytest.approx(below(first[:, 1], g, k).sum() - below(last[:, 1], g, k).sum(),
                                    abs=1e-9)


def test_phase_velocity_of_a_resting_bed_is_the_base_velocity(walled_run):
    """At phase/2pi = 0.1 the Gamma = 1.6 bed rides the base (thesis: it rests
    for 0 < phase/2pi < 0.2): relative to the base it is nearly still, in the
    lab it moves at the base velocity a w cos(phase)."""
    sc = walled_run.sim.scene
    aw = sc.amplitude * TWO_PI * sc.frequency
    rest = walled_run.pv.dataset().sel(phase=walled_run.resting)
    ok = rest.number.values > 0.5
    vy_rel = np.nansum((rest.vy * rest.mass).values[ok]) / rest.mass.values[ok].sum()
    assert abs(vy_rel) < 0.05 * aw
    lab = walled_run.lab.dataset().isel(phase=0)
    vy_lab = np.nansum((lab.vy * lab.mass).values[ok]) / lab.mass.values[ok].sum()
    assert vy_lab == pytest.approx(aw * math.cos(walled_run.resting), rel=0.05)
    com = walled_run.com.dataset().isel(phase=0)
    total = np.nansum((com.vy * com.mass).values) + 0.0
    assert abs(total) < 1e-9 * np.nansum(com.mass.values) * aw    # the centre of mass is at rest
    assert walled_run.pv.dataset().attrs["samples_outside"] == 0


def test_periodic_bed_has_no_wall_convection():
    """Thesis ch. 3.2: no convection with periodic sides; Delta y_w at the
    seam is zero within the block scatter."""
    sim = dem.Simulation(convection_scene("periodic"))
    acc = fl.LongTermVelocity.for_simulation(sim, start_cycle=START, block_cycles=BLOCK)
    sim.run(CYCLES, observers=[acc])
    wc = fl.wall_convection(acc.dataset(), blocks=acc.blocks())
    assert abs(wc.dy_w) < 3 * wc.error, wc
    assert abs(wc.dy_w) < 0.02 * 1e-3           # < 0.02 d per cycle (walls: ~ -0.06 d)


def test_save_load_round_trip(tmp_path, walled_run):
    for ds in (walled_run.ltv.dataset(), walled_run.ltv.blocks(), walled_run.pv.dataset(),
               walled_run.sp.dataset()):
        path = fl.save_field(ds, tmp_path / f"{ds.attrs['kind']}.nc")
        back = fl.load_field(path)
        xr.testing.assert_identical(back, ds)


def test_plots_return_axes_with_the_field_drawn(walled_run):
    ds = walled_run.ltv.dataset()
    ax = dem.plot.plot_long_term_velocity(ds, cells=cv.convection_cells(ds))
    q = ax.collections[0]
    assert q.N == int((ds.occupied / ds.n_cycles >= 0.5).sum())
    assert ax.get_xlabel() == "x/d"
    ax2 = dem.plot.plot_long_term_velocity(ds, kind="streamlines")
    assert len(ax2.collections) >= 1
    ax3 = dem.plot.plot_surface_profile(walled_run.sp.dataset())
    assert len(ax3.lines) == 1 and np.allclose(ax3.lines[0].get_ydata(),
                                              walled_run.sp.dataset().height.values[0] / 1e-3)
    ax4 = dem.plot.plot_phase_velocity(walled_run.pv.dataset(), walled_run.flying)
    assert ax4.collections[0].N > 50
    plt.close("all")


# --------------------------------------------------------------------------- bad input catalogue
_P = np.column_stack([np.linspace(1e-3, 19e-3, 10), np.linspace(1e-3, 5e-3, 10)])
_M = np.full(10, 1e-6)
_NAN = _P.copy()
_NAN[3, 1] = np.nan
_Q = np.random.default_rng(10).uniform(0, 1, (600, 2)) * [0.02, 6e-3]
_FIELD = fl.long_term_velocity([_Q, _Q + [0, 1e-4] * np.cos(_Q[:, :1] * 300)], np.full(600, 1e-6),
                               GRID)
_SURF = fl.SurfaceProfile(GRID)
_SURF.add(_P, np.full(10, 4e-4), phase=0.0)
_SURF_DS = _SURF.dataset()
_PV = fl.PhaseVelocity(GRID, phases=(0.0,), reference="lab")
_PV.add(_P, _P, _M, phase=0.0)
_PV_DS = _PV.dataset()
_ACC = fl.LongTermVelocity(GRID)
_GOOD_NC = fl.save_field(_FIELD, os.path.join(tempfile.mkdtemp(), "field.nc"))
_WALL_PROBES = pd.DataFrame({"cycle": np.arange(16) / 8, "phase": TWO_PI * (np.arange(16) % 8) / 8,
                             **{f"{w}_{k}": np.ones(16) for w in ("floor", "left", "right")
                                for k in ("normal", "tangential")}})
_FLIGHT_TABLE = pd.DataFrame({"phase": TWO_PI * (np.arange(8) + 0.5) / 8,
                              "in_flight": np.arange(8) % 8 >= 4,
                              "left_collisions": np.ones(8), "com_height": np.arange(8) % 6})
_FAKE_SIM = SimpleNamespace(scene=SimpleNamespace(width=0.02, d_max=1e-3, periodic=False),
                            positions=_P, base_offset=np.zeros(2), radii=np.full(10, 4e-4))



def _blocked_field():
    """6 displacements (3 blocks of 2) of one disc a cell with noisy velocities."""
    acc = fl.LongTermVelocity(GRID, block_cycles=2)
    rng = np.random.default_rng(11)
    xs, ys = np.meshgrid(GRID.x, GRID.y)
    c = np.column_stack([xs.ravel(), ys.ravel()])
    for k in range(6):
        after = c + rng.uniform(-0.3, 0.3, c.shape) * CELL
        d = np.column_stack([np.where(after[:, 1] < 5 * CELL, 1e-5, -1e-5), 2e-3 * after[:, 1]])
        acc.add_pair(after - d - rng.normal(0, 2e-6, c.shape), after, np.full(len(c), 1e-6),
                     cycle=k)
    return acc.dataset(), acc.blocks()


_F6, _B6 = _blocked_field()
_PH_X = (np.arange(10) + 0.5) * CELL
_PHASES = xr.Dataset({"number": (("phase", "y", "x"), np.stack([np.ones((6, 10)),
                                                                np.r_[np.zeros((1, 10)),
                                                                      np.ones((5, 10))]])),
                      "vy": (("phase", "y", "x"), np.zeros((2, 6, 10)))},
                     coords={"phase": [0.0, 1.0], "x": _PH_X, "y": (np.arange(6) + 0.5) * CELL},
                     attrs={"cell_size": CELL, "width": 10 * CELL})
_IMPACT = pd.DataFrame({"phase_fraction": (np.arange(10) + 0.5) / 10,
                        "floor": np.r_[np.zeros(9), 5.0], "floor_err": np.full(10, 0.1)})

GOOD = {
    fl.Grid: dict(width=0.02, height=0.01, cell_size=1e-3, periodic=False),
    fl.Grid.for_simulation: dict(sim=_FAKE_SIM, cell_size=None, height=None),
    fl.container_frame: dict(positions=_P, base_offset=np.zeros(2), width=0.02, periodic=True),
    fl.displacement: dict(before=_P, after=_P, width=0.02, periodic=True),
    fl.bin_displacements: dict(before=_P, after=_P, masses=_M, grid=GRID, bin_at="end"),
    fl.line_crossings: dict(before=_P, after=_P, masses=_M, grid=GRID),
    fl.cell_velocity: dict(positions=_P, velocities=_P, masses=_M, grid=GRID, reference=(0, 0)),
    fl.surface_height: dict(positions=_P, radii=_M, grid=GRID, method="top", n_top=1,
                            threshold=0.4, window=3),
    fl.LongTermVelocity: dict(grid=GRID, phase=0.0, bin_at="end", start_cycle=0, block_cycles=None,
                              period_cycles=1),
    _ACC.add: dict(positions=_P, masses=_M, cycle=None),
    _ACC.add_pair: dict(before=_P, after=_P, masses=_M, cycle=None),
    fl.long_term_velocity: dict(positions=[_P, _P], masses=_M, grid=GRID, bin_at="end"),
    fl.combine: dict(fields=[_FIELD, _FIELD], dim="block"),
    fl.wall_convection: dict(field=_FIELD, blocks=None, min_occupancy=0.5, floor=1e-3,
                             side="left"),
    fl.PhaseVelocity: dict(grid=GRID, phases=(0.0,), reference="base", period=1, start_cycle=0),
    _PV.add: dict(positions=_P, velocities=_P, masses=_M, phase=0.0, cycle=0,
                  reference_velocity=None),
    fl.SurfaceProfile: dict(grid=GRID, phases=(0.0,), method="top", n_top=1, threshold=0.4,
                            window=3, start_cycle=0, keep=False),
    _SURF.add: dict(positions=_P, radii=_M, phase=0.0, cycle=0),
    fl.mound: dict(profile=_SURF_DS, phase=None, centre_fraction=0.2, wall_fraction=0.1,
                   n_sigma=1.0, floor=0.5),
    fl.save_field: dict(field=_FIELD, path="unused.nc"),
    fl.load_field: dict(path=_GOOD_NC),
    dem.plot.plot_long_term_velocity: dict(field=_FIELD, kind="quiver", scale=None, min_occupancy=0.5),
    dem.plot.plot_surface_profile: dict(profile=_SURF_DS, phase=None),
    dem.plot.plot_phase_velocity: dict(velocity=_PV_DS, phase=0.0, cycle_mod=0, scale=None,
                                 min_number=0.2),
    cv.downward_flow: dict(field=_FIELD, side="left"),
    cv.convection_cells: dict(field=_FIELD, blocks=None, min_occupancy=0.5),
    cv.vertical_profile: dict(field=_FIELD, height=3e-3, min_occupancy=0.5),
    cv.horizontal_profile: dict(field=_FIELD, x=3e-3, min_occupancy=0.5),
    cv.profile_cosh: dict(x=X50, v_c=0.1, B=0.01, x_c=0.003, centre=0.025),
    cv.profile_bessel: dict(x=X50, v_c=0.1, B=0.01, x_c=0.003, centre=0.025),
    cv.fit_profile: dict(x=X50, v=np.cos(X50 * 60), centre=0.025, model="cosh"),
    cv.fit_vertical_profile: dict(field=_FIELD, height=3e-3, model="cosh", blocks=None),
    cv.heap_tilt: dict(profile=_SURF_DS, phase=None),
    cv.wall_shear_by_phase: dict(probes=_WALL_PROBES, weight=1.0, bins=4, walls=None,
                                 start_cycle=0.0, flight_level=0.02, counts=None),
    cv.wall_collisions_in_flight: dict(table=_FLIGHT_TABLE, samples_per_cycle=8, frequency=20.0,
                                       columns=None, height="com_height"),
    cv.cycle_error_factor: dict(field=_F6, blocks=_B6, var="v", min_occupancy=0.5),
    cv.linearity: dict(y=X50, values=X50 ** 2, errors=None, replicates=None),
    cv.entry_velocity: dict(field=_F6, x=5e-3, height=5e-3, side="left", blocks=_B6,
                            min_occupancy=0.5, n_sigma=2.0),
    cv.centreline_velocity: dict(field=_F6, height=8e-3, blocks=_B6, x=None, min_occupancy=0.5),
    cv.downward_flow_profile: dict(field=_F6, w=4e-3, height=8e-3, side="left"),
    cv.impact_phase: dict(table=_IMPACT, column="floor"),
    cv.bottom_gap: dict(phase_field=_PHASES, phase=1.0, rest=0.0, quantile=1.0,
                        wall_fraction=0.15, centre_fraction=0.3),
    cv.settled_layer: dict(phase_field=_PHASES, phase=1.0, threshold=0.01, min_number=0.5,
                           wall_fraction=0.15, centre_fraction=0.3),
}

NAN = float("nan")
BAD_VALUES = {
    fl.Grid: dict(width=[0.0, -1.0, NAN], height=[0.0, NAN], cell_size=[0.0, -1e-3, NAN, 0.5],
                  periodic=["yes"]),
    fl.Grid.for_simulation: dict(cell_size=[0.0, NAN], height=[-1.0]),
    fl.container_frame: dict(positions=[_NAN, _P[:, 0], "abc"], base_offset=[(0, 0, 0), (NAN, 0)],
                             width=[None, 0.0]),
    fl.displacement: dict(before=[_NAN], after=[_P[:5], _NAN], width=[None, -1.0]),
    fl.bin_displacements: dict(before=[_NAN, np.zeros((10, 3))], after=[_P[:4]],
                               masses=[_M[:3], -_M, _M * NAN], grid=[None], bin_at=["centre"]),
    fl.line_crossings: dict(before=[_NAN], after=[_P[1:]], masses=[np.zeros(10)], grid=["grid"]),
    fl.cell_velocity: dict(positions=[_NAN], velocities=[_NAN, _P[:2]], masses=[_M[:2]],
                           grid=[1.0], reference=[(NAN, 0), (1, 2, 3)]),
    fl.surface_height: dict(positions=[_NAN], radii=[-_M, _M[:3]], grid=[None], method=["max"],
                            n_top=[0, 1.5], threshold=[0.0, 1.5, NAN], window=[0, 2]),
    fl.LongTermVelocity: dict(grid=[None], phase=[-0.1, TWO_PI, 7.0, NAN], bin_at=["middle"],
                              period_cycles=[0, 1.5, "2"],
                              start_cycle=[-1, 0.5], block_cycles=[0, 2.5]),
    _ACC.add: dict(positions=[_NAN, _P[:, :1]], masses=[_M[:4], -_M], cycle=[-1, 1.5]),
    _ACC.add_pair: dict(before=[_NAN], after=[_NAN, _P[:3]], masses=[_M * 0]),
    fl.long_term_velocity: dict(positions=[[_P], [_P, _NAN]], masses=[_M[:2]], grid=[None],
                                bin_at=["mid"]),
    fl.combine: dict(fields=[[], [1, 2], _FIELD]),
    fl.wall_convection: dict(field=[_SURF_DS, None], blocks=[_FIELD], min_occupancy=[1.5, -0.1],
                             floor=[-1e-3, NAN, "big"], side=["top", 0]),
    fl.PhaseVelocity: dict(grid=[None], phases=[(), (0.0, 7.0), (-1.0,), "x"],
                           reference=["wall"], period=[0], start_cycle=[-2]),
    _PV.add: dict(positions=[_NAN], velocities=[_P[:3], _NAN], masses=[_M[:1]],
                  phase=[1.0, 7.0, NAN], cycle=[-1]),
    fl.SurfaceProfile: dict(grid=[None], phases=[(TWO_PI,), ()], method=["peak"], n_top=[0],
                            threshold=[0.0, 2.0], window=[4], start_cycle=[-1], keep=["no"]),
    _SURF.add: dict(positions=[_NAN], radii=[_M[:2], -_M], phase=[0.5, -0.5], cycle=[-3]),
    fl.mound: dict(profile=[_FIELD], phase=[1.0, 9.0], centre_fraction=[0.0, 2.0],
                   wall_fraction=[0.0, 0.6], n_sigma=[-1.0, NAN], floor=[-0.5, NAN]),
    fl.save_field: dict(field=[{"a": 1}]),
    fl.load_field: dict(path=[__file__]),
    dem.plot.plot_long_term_velocity: dict(field=[_SURF_DS], kind=["arrows"], scale=[0.0, -1.0],
                                     min_occupancy=[2.0]),
    dem.plot.plot_surface_profile: dict(profile=[_FIELD], phase=[7.0, -1.0]),
    dem.plot.plot_phase_velocity: dict(velocity=[_FIELD], phase=[7.0, 1.0], scale=[0.0],
                                 min_number=[-1.0]),
    cv.downward_flow: dict(field=[_SURF_DS], side=["top"]),
    cv.convection_cells: dict(field=[_PV_DS], blocks=[_FIELD], min_occupancy=[1.1]),
    cv.vertical_profile: dict(field=[None], height=[-1e-3, 1.0, NAN], min_occupancy=[NAN]),
    cv.horizontal_profile: dict(field=[None], x=[-1e-3, 1.0], min_occupancy=[-1.0]),
    cv.profile_cosh: dict(x=[np.array([NAN])], v_c=[NAN], B=[NAN], x_c=[0.0, -1.0], centre=[NAN]),
    cv.profile_bessel: dict(x=["abc"], x_c=[0.0], centre=[float("inf")]),
    cv.fit_profile: dict(x=[X50[:10], np.full(50, NAN)], v=[np.full(50, NAN), X50[:3]],
                         centre=[NAN], model=["parabola"]),
    cv.fit_vertical_profile: dict(field=[_SURF_DS], height=[-1.0], model=["sin"],
                                  blocks=[_FIELD]),
    cv.heap_tilt: dict(profile=[_FIELD], phase=[1.0, 7.0]),
    cv.wall_shear_by_phase: dict(probes=[None, pd.DataFrame()], weight=[0.0, NAN, -1.0],
                                 bins=[1, 2.5, 400], walls=["box"], start_cycle=[-1.0, NAN, 99.0],
                                 flight_level=[0.0, 1.5], counts=["wall_collisions", ["nope"]]),
    cv.wall_collisions_in_flight: dict(table=[None, pd.DataFrame()], samples_per_cycle=[0, 2.5],
                                       frequency=[0.0, NAN, -1.0], columns=["left", ["nope"], []],
                                       height=["nope", 3]),
    cv.cycle_error_factor: dict(field=[_SURF_DS], blocks=[_FIELD], var=["w"],
                                min_occupancy=[1.5]),
    cv.linearity: dict(y=[X50[:3], "abc"], values=[X50[:10]], errors=[X50[:5]],
                       replicates=[np.ones((1, 50))]),
    cv.entry_velocity: dict(field=[_SURF_DS], x=[-1.0, NAN], height=[0.0, NAN], side=["top"],
                            min_occupancy=[2.0], n_sigma=[0.0]),
    cv.centreline_velocity: dict(field=[None], height=[-1.0], x=[1.0], min_occupancy=[-0.5]),
    cv.downward_flow_profile: dict(field=[_PV_DS], w=[0.0, 1.0], height=[NAN], side=["up"]),
    cv.impact_phase: dict(table=[None, pd.DataFrame()], column=["lid", 3]),
    cv.bottom_gap: dict(phase_field=[_FIELD], phase=[0.5, NAN], rest=[2.0], quantile=[0.0],
                        wall_fraction=[0.0, 0.9], centre_fraction=[0.0, 2.0]),
    cv.settled_layer: dict(phase_field=[_SURF_DS], phase=[0.5], threshold=[0.0, NAN],
                           min_number=[0.0], wall_fraction=[0.6], centre_fraction=[-1.0]),
}

CATALOGUE = [(fn, {**GOOD[fn], name: value})
             for fn, bad in BAD_VALUES.items() for name, values in bad.items() for value in values]


def _label(row):
    fn, kwargs = row
    bad = [k for k in kwargs if kwargs[k] is not GOOD[fn][k]]
    return f"{getattr(fn, '__qualname__', fn)}-{bad[0]}"


def test_every_public_callable_is_in_the_catalogue():
    public = {getattr(fl, n) for n in fl.__all__ if callable(getattr(fl, n))} | \
             {getattr(cv, n) for n in cv.__all__ if callable(getattr(cv, n))}
    public -= {fl.WallConvection, cv.ProfileFit}            # result records
    covered = {fn for fn in GOOD if not hasattr(fn, "__self__") or isinstance(fn.__self__, type)}
    assert public <= covered, sorted(str(p) for p in public - covered)


def test_good_catalogue_calls_work(tmp_path):
    for fn, kwargs in GOOD.items():
        kw = dict(kwargs)
        if fn is fl.save_field:
            kw["path"] = tmp_path / "ok.nc"
        fn(**kw)
    plt.close("all")


@pytest.mark.parametrize("row", CATALOGUE, ids=[_label(r) for r in CATALOGUE])
def test_bad_input_raises_value_error_naming_the_parameter(row):
    fn, kwargs = row
    bad = [k for k in kwargs if kwargs[k] is not GOOD[fn][k]]
    assert len(bad) == 1
    with pytest.raises(ValueError) as exc:
        fn(**kwargs)
    plt.close("all")
    assert bad[0] in str(exc.value), (bad[0], str(exc.value))
