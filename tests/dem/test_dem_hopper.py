"""The vibrated wedge hopper (thesis ch. 8, issue 11): geometry, filling,
recycling bookkeeping, discharge measures on synthetic inputs with known
answers, and small real runs."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

import dem
import scenes  # tests/scenes.py (on the path by conftest)
from bounceball.hopper import discharge_ratio
from dem import hopper as H
from dem.geometry import hopper_walls, wedge_grid

TWO_PI = 2 * math.pi


def tiny(**kw):
    """A cheap open hopper: W_e = 4 d, 60 particles, softer contacts (overlap 5 %
    of a radius, dt 5x the table's) so that a discharge takes seconds."""
    return scenes.hopper_bed(**{"n_particles": 60, "settle_time": 0.08, "gamma": 0.0, **kw})


# --------------------------------------------------------------------------- scene
def test_presets_are_hoppers_with_the_tables_geometry():
    s1, s2 = dem.Scene.preset("table_8_1"), dem.Scene.preset("table_8_2")
    assert s1.is_hopper and s2.is_hopper and not dem.Scene.preset("table_2_3").is_hopper
    assert s1.hopper_angle_deg == 45.0 and s2.hopper_angle_deg == 25.0
    assert s1.width == pytest.approx(10 * s1.d_mean) and s2.width == pytest.approx(25 * s2.d_mean)
    assert not s1.exit_closed and s2.exit_closed
    # N = 5000 fills the 45 deg wedge to h0/W_e = 6.5 at 2D random packing (Table 8.1)
    assert s1.hopper_fill_height() / s1.width == pytest.approx(6.5, abs=0.1)
    # TOML round trip keeps the hopper fields
    assert dem.Scene.from_toml_text(s2.to_toml()) == s2


def test_particles_for_fill_inverts_the_fill_height():
    sc = dem.Scene.preset("table_8_1")
    n = H.particles_for_fill(sc, 6.5 * sc.width)
    assert n == pytest.approx(5000, rel=0.01)        # Table 8.1: N = 5000 <-> h0/W_e = 6.5
    h = sc.replace(n_particles=n).hopper_fill_height()
    assert h == pytest.approx(6.5 * sc.width, rel=1e-3)


def test_clogged_flags_a_gap_in_the_exits():
    t = (np.arange(1000) + 0.5) * 1e-3
    assert not H.clogged(t, 0.0, 1.0, 0.05)
    assert H.clogged(t[(t < 0.4) | (t > 0.5)], 0.0, 1.0, 0.05)


def test_table_8_1_dashpot_defaults_to_the_formula_printed_value_reachable():
    assert dem.Scene.preset("table_8_1").contacts()["nu_pp"] == pytest.approx(8.337e-3, rel=1e-3)
    assert dem.Scene.preset("table_8_1", printed=True).contacts()["nu_pp"] == pytest.approx(8.337e-2)


def test_simulation_builds_the_wedge_and_room_below_the_exit():
    sc = dem.Scene.preset("table_8_1")
    sim = dem.Simulation(sc, threads=1)
    w = sim.walls
    assert w.names == ["left", "right"]
    xc, we, h = H.exit_centre(sc), sc.width, sc.hopper_height
    np.testing.assert_allclose(w.a[0], (0.0, h))
    np.testing.assert_allclose(w.b[0], (xc - we / 2, 0.0))
    np.testing.assert_allclose(w.a[1], (xc + we / 2, 0.0))
    np.testing.assert_allclose(w.b[1], (H.hopper_width(sc), h), atol=1e-15)
    for k in (0, 1):        # 45 deg from the vertical
        t = w.b[k] - w.a[k]
        assert math.degrees(math.atan2(abs(t[0]), abs(t[1]))) == pytest.approx(45.0)
    n = w.unit_normals()    # both normals point into the hopper (towards the centre line)
    assert n[0, 0] > 0 and n[1, 0] < 0
    assert sim.model.y_low < -(sc.width + 2 * sc.amplitude + sim.hopper_parking_depth())
    assert sim.model.box_w == pytest.approx(H.hopper_width(sc))
    p = sim.positions       # the grid lies inside the wedge, above the exit
    assert p[:, 1].min() > 0
    half = we / 2 + np.minimum(p[:, 1], h) * math.tan(math.radians(45)) - sim.radii * math.sqrt(2)
    assert np.all(np.abs(p[:, 0] - xc) <= half + 1e-12)
    closed = dem.Simulation(dem.Scene.preset("table_8_2"), threads=1)
    assert closed.walls.names == ["left", "right", "exit"]


@pytest.mark.parametrize("over, name", [
    (dict(hopper_angle_deg=-5.0), "hopper_angle_deg"),
    (dict(hopper_angle_deg=85.0), "hopper_angle_deg"),
    (dict(hopper_angle_deg=float("nan")), "hopper_angle_deg"),
    (dict(hopper_angle_deg="45"), "hopper_angle_deg"),
    (dict(width=1.5e-3), "width"),                    # exit narrower than 2 particles
    (dict(wall_height=0.03), "wall_height"),          # fill (65 mm) higher than the walls
    (dict(lateral="periodic"), "lateral"),
    (dict(lid=0.2), "lid"),
    (dict(exit_closed="yes"), "exit_closed"),
    (dict(tilt_deg=5.0), "tilt_deg"),
])
def test_bad_hopper_geometry_is_refused_by_name(over, name):
    with pytest.raises(ValueError, match=name):
        dem.Scene.preset("table_8_1", **over)


def test_exit_closed_needs_a_hopper():
    with pytest.raises(ValueError, match="exit_closed"):
        dem.Scene(exit_closed=True)


def test_hopper_walls_and_wedge_grid():
    with pytest.raises(ValueError, match="angle_deg"):
        hopper_walls(0.01, -1.0, 0.05)
    with pytest.raises(ValueError, match="exit_width"):
        hopper_walls(0.0, 45.0, 0.05)
    with pytest.raises(ValueError, match="height"):
        hopper_walls(0.01, 45.0, float("inf"))
    w = hopper_walls(0.01, 0.0, 0.05, closed=True)        # vertical walls: a channel
    np.testing.assert_allclose(w.a[0], (0.0, 0.05))
    np.testing.assert_allclose(w.b[1], (0.01, 0.05))
    g = wedge_grid(500, 0.01, 30.0, 1.2e-3, 0.7e-3, top=0.02)
    assert g.shape == (500, 2)
    # distinct points, spacing respected within each row
    d = np.hypot(*(g[:, None, :] - g[None, :, :]).transpose(2, 0, 1))
    assert d[~np.eye(500, dtype=bool)].min() >= 1.2e-3 - 1e-12


# --------------------------------------------------------------------------- relocate
def test_relocate_clears_only_the_moved_particles_history():
    sc = dem.Scene.preset("table_2_3", n_particles=120, width=12e-3, settle_time=0.02, mu_pp=0.5)
    sim = dem.Simulation(sc, threads=1)
    sim.run(0.2, progress=False)
    nb = sim.neighbours
    rows = np.repeat(np.arange(sc.n_particles), np.diff(nb.start))
    i = int(np.argmax(np.bincount(rows[nb.hist != 0], minlength=sc.n_particles)))
    assert np.any(nb.hist[(rows == i) | (nb.partner == i)] != 0)
    keep = (rows != i) & (nb.partner != i)
    hist_before = nb.hist[keep].copy()
    wall_before = nb.wall_hist.copy()
    others = np.arange(sc.n_particles) != i
    pos_before = np.array(sim.positions)
    top = pos_before[:, 1].max() + 3e-3
    sim.relocate([i], [[6e-3, top]])
    assert np.all(sim.positions[i] == (6e-3, top)) and np.all(sim.velocities[i] == 0)
    assert np.all(nb.hist[(rows == i) | (nb.partner == i)] == 0)
    assert np.array_equal(nb.hist[keep], hist_before)
    assert np.all(nb.wall_hist[i] == 0)
    assert np.array_equal(nb.wall_hist[others], wall_before[others])
    assert np.array_equal(sim.positions[others], pos_before[others])
    r0 = int(sim.stats.rebuilds[0])
    sim.step(1)
    assert int(sim.stats.rebuilds[0]) == r0 + 1       # the list is rebuilt first
    rows = np.repeat(np.arange(sc.n_particles), np.diff(sim.neighbours.start))
    assert not np.any((rows == i) | (sim.neighbours.partner == i))   # far from all others


@pytest.mark.parametrize("args, name", [
    (([0, 0], [[0, 0], [1, 1]]), "indices"),
    (([500], [[0, 0]]), "indices"),
    (([-1], [[0, 0]]), "indices"),
    (([0.5], [[0, 0]]), "indices"),
    (([0], [[0, float("nan")]]), "positions"),
    (([0], [[0, 0, 0]]), "positions"),
    (([0, 1], [[0, 0]]), "positions"),
])
def test_relocate_bad_input(args, name):
    sim = dem.Simulation(dem.Scene.preset("table_4_1", n_particles=30, width=10e-3), threads=1)
    with pytest.raises(ValueError, match=name):
        sim.relocate(*args)


# --------------------------------------------------------------------------- bookkeeping
class FakeHopperSim:
    """Stand-in for a Simulation: particles fall through the open exit at a
    constant speed (they pass through each other), the base does not move.
    Enough for the Discharge observer's bookkeeping with known exit times."""

    def __init__(self, scene, speed, rng):
        self.scene = scene
        self.n = scene.n_particles
        self.samples_per_cycle = 20
        xc = H.exit_centre(scene)
        self.pos = np.column_stack([xc + rng.uniform(-0.4, 0.4, self.n) * scene.width,
                                    rng.uniform(0.0, 0.03, self.n)])
        self.vel = np.zeros((self.n, 2))
        self.vel[:, 1] = -speed
        self.radii = np.full(self.n, scene.d_mean / 2)
        self.masses = np.full(self.n, 1e-6)
        self.base_offset = np.zeros(2)
        self.time = 0.0
        self.crossings = []          # (particle, exact time of crossing y = 0)
        self.relocated = 0
        self.speed = speed

    @property
    def positions(self):
        return self.pos

    def advance(self, dt):
        y0 = self.pos[:, 1].copy()
        self.pos += dt * self.vel
        crossed = np.flatnonzero((y0 >= 0) & (self.pos[:, 1] < 0))
        for i in crossed:
            self.crossings.append((int(i), self.time + y0[i] / self.speed))
        self.time += dt

    def relocate(self, idx, positions, velocities=None, spins=None):
        idx = np.asarray(idx)
        assert np.unique(idx).size == idx.size
        self.pos[idx] = positions
        self.vel[idx] = (0.0, -self.speed)       # keep falling (the fake's "gravity")
        self.relocated += idx.size


def test_recycling_conserves_particles_over_ten_thousand_exits():
    """10^4 exits through the observer's bookkeeping (fake kinematics with
    exact crossing times): every exit counted once, with its crossing time,
    every discharged particle back above the exit, none lost or duplicated."""
    sc = dem.Scene.preset("table_8_1", n_particles=200)
    rng = np.random.default_rng(3)
    fake = FakeHopperSim(sc, speed=0.5, rng=rng)
    obs = H.Discharge(seed=1)
    dt = 1e-3
    obs(fake)
    while len(obs.ledger.rows) < 10_000:
        fake.advance(dt)
        obs(fake)
        assert np.all(fake.pos[:, 1] >= -sc.width)              # nobody left below
    ex = obs.exits
    assert len(ex) >= 10_000
    assert fake.relocated == len(ex) == int(obs.exit_count.sum())
    inv = obs.inventory
    assert np.all(inv["in_hopper"] + inv["below"] == sc.n_particles)
    # each exit matches one exact crossing of that particle (the last before recycling)
    cross = pd.DataFrame(fake.crossings, columns=["particle", "time"])
    last = cross.groupby("particle")["time"].apply(list)
    matched = 0
    for p, grp in ex.groupby("particle"):
        exact = np.array(last[p])
        got = grp["time"].to_numpy()
        assert got.size <= exact.size
        np.testing.assert_allclose(got, exact[: got.size], atol=1e-12, rtol=0)
        matched += got.size
    assert matched == len(ex)
    np.testing.assert_allclose(ex["phase"], (TWO_PI * sc.frequency * ex["time"]) % TWO_PI)
    # placement on top of the highest particle under it (no overlap with it)
    assert obs.max_placement_overlap == 0.0


def test_exits_and_pending_are_every_crossing_up_to_the_end():
    """A window that ends with the run: the counted exits and the pending
    crossings (crossed, not yet W_e below) together are exactly the fake's
    crossings of the exit plane, each once with its exact time; the exits
    alone miss the last fall time's worth (the bias the rate had)."""
    sc = dem.Scene.preset("table_8_1", n_particles=200)
    fake = FakeHopperSim(sc, speed=0.5, rng=np.random.default_rng(8))
    obs = H.Discharge(seed=2)
    obs(fake)
    for _ in range(700):
        fake.advance(1e-3)
        obs(fake)
    ex, pend = obs.exits, obs.pending(fake)
    assert len(pend) > 0 and pend["sample_time"].isna().all()
    got = pd.concat([ex[["particle", "time"]], pend[["particle", "time"]]]).sort_values(
        ["particle", "time"]).to_numpy()
    exact = pd.DataFrame(fake.crossings, columns=["particle", "time"]).sort_values(
        ["particle", "time"]).to_numpy()
    assert got.shape == exact.shape
    np.testing.assert_array_equal(got[:, 0], exact[:, 0])
    np.testing.assert_allclose(got[:, 1], exact[:, 1], atol=1e-12, rtol=0)
    y = fake.pos[pend["particle"].to_numpy(), 1]
    assert np.all((y < 0) & (y >= -sc.width))          # all still falling through the exit
    # the last 0.02 s (the fall time W_e / speed): in the crossings, not yet in the exits
    late = exact[:, 1] > fake.time - sc.width / 0.5
    assert late.sum() > 0 and np.all(ex["time"] < fake.time - 0.5 * sc.width / 0.5)
    assert len(H.Discharge().pending(fake)) == 0          # nothing observed: nothing pending


def test_parking_without_recycling_holds_the_discharged():
    sc = dem.Scene.preset("table_8_1", n_particles=100)
    fake = FakeHopperSim(sc, speed=0.5, rng=np.random.default_rng(0))
    obs = H.Discharge(recycle=False)
    obs(fake)
    for _ in range(200):
        fake.advance(1e-3)
        obs(fake)
    inv = obs.inventory
    assert inv["parked"].iloc[-1] == len(obs.exits) == sc.n_particles   # all drained, once each
    assert np.all(inv["in_hopper"] + inv["below"] + inv["parked"] == sc.n_particles)
    assert fake.pos[:, 1].max() < -3 * sc.width


def test_a_real_tiny_hopper_discharges_and_recycles():
    sc = tiny()
    run = H.run_discharge(sc, cycles=4, transient_cycles=1, threads=1)
    assert run.rate.exits > 20 and run.rate.rate > 0 and math.isfinite(run.rate.error)
    # the rate counts the crossings: exits in the window plus those still falling at the end
    cross = run.crossings
    assert len(cross) == len(run.exits) + len(run.pending)
    assert run.rate.exits == int(((cross["time"] >= run.start) & (cross["time"] < run.stop)).sum())
    inv = run.inventory
    assert np.all(inv["in_hopper"] + inv["below"] + inv["parked"] == sc.n_particles)
    assert not run.flags
    # every exit lies in the run and after the start
    assert run.exits["time"].between(0, run.stop).all()
    assert run.fill_height > sc.width


def test_a_sorted_hopper_recycles_the_users_particles():
    """Spatial sorting under recycling (the scene that scatters the numbering
    most): the observer's particle indices are the user's, every particle
    is accounted for, and the engine's rows really were renumbered."""
    sc = tiny()
    sim = H.fill_hopper(sc, threads=1, sort_every=50)
    radii = sim.radii.copy()
    counter = H.Discharge(seed=sc.seed)
    res = sim.run(3, progress=False, observers=(counter,))
    assert not np.array_equal(sim.engine_order, np.arange(sc.n_particles))
    assert np.array_equal(sim.radii, radii)           # particle k is still particle k
    assert len(counter.exits) > 10 and not res.flags
    inv = counter.inventory
    assert np.all(inv["in_hopper"] + inv["below"] + inv["parked"] == sc.n_particles)
    # an exit's mass is its particle's (the user's index)
    ex = counter.exits
    np.testing.assert_array_equal(ex["mass"].to_numpy(), sim.masses[ex["particle"].to_numpy()])


# --------------------------------------------------------------------------- measures
def test_discharge_rate_of_a_regular_and_a_poisson_stream():
    t = (np.arange(2000) + 0.5) * 1e-3               # 1000 /s exactly
    r = H.discharge_rate(t, 0.0, 2.0, block=0.1)
    assert r.rate == pytest.approx(1000.0) and r.error == pytest.approx(0.0, abs=1e-9)
    assert r.blocks == 20 and r.exits == 2000
    rng = np.random.default_rng(5)
    lam, T = 800.0, 50.0
    times = np.sort(rng.uniform(0, T, rng.poisson(lam * T)))
    r = H.discharge_rate(times, 0.0, T, block=0.5, masses=np.full(times.size, 2e-6))
    assert abs(r.rate - lam) < 4 * math.sqrt(lam / T)
    assert r.error == pytest.approx(math.sqrt(lam / T), rel=0.3)     # Poisson error
    assert r.mass_rate == pytest.approx(2e-6 * r.rate)
    q, e = H.rate_ratio(r, H.Rate(400.0, 4.0, None, None, 10, 1.0, 4000))
    assert q == pytest.approx(r.rate / 400) and e == pytest.approx(
        q * math.hypot(r.error / r.rate, 0.01))
    with pytest.raises(ValueError, match="block"):       # one block has no error
        H.discharge_rate(t, 0.0, 2.0, block=1.5)


def test_discharge_rate_keeps_a_block_cut_short_by_the_clocks_rounding():
    """A run's clock, summed step by step, ends 12 cycles at 0.59999999999947 s
    (measured): the window [0.1, stop) still holds 10 whole cycles (it was 9,
    dropping the last cycle's exits); a window a real fraction short is not
    rounded up."""
    t = (np.arange(500) + 0.5) * 1e-3 + 0.1            # 1000 /s over [0.1, 0.6)
    r = H.discharge_rate(t, 0.1, 0.59999999999947, block=0.05)
    assert r.blocks == 10 and r.exits == 500 and r.rate == pytest.approx(1000.0)
    assert H.discharge_rate(t, 0.1, 0.5999, block=0.05).blocks == 9


def test_phase_rate_recovers_a_known_modulation():
    rng = np.random.default_rng(2)
    f, cycles = 20.0, 4000
    # rejection sampling of exits with density 1 + 0.5 cos(phi)
    ph = rng.uniform(0, TWO_PI, 400_000)
    ph = ph[rng.uniform(0, 1.5, ph.size) < 1 + 0.5 * np.cos(ph)]
    df = H.phase_rate(ph, cycles, f, bins=10, rate0=ph.size / (cycles / f))
    bins = np.linspace(0, TWO_PI, 11)
    exact = 1 + 0.5 * (np.sin(bins[1:]) - np.sin(bins[:-1])) / (TWO_PI / 10)
    np.testing.assert_allclose(df["ratio"], exact, atol=4 * df["ratio_error"].max())
    assert df["count"].sum() == ph.size


@pytest.mark.parametrize("gamma, dphi", [(0.0, 0.5), (0.7, 0.5), (1.5, 0.3), (2.0, 0.8),
                                         (2.5, 0.2)])
def test_effective_gravity_averages_to_eq_8_5(gamma, dphi):
    """The cycle mean of sqrt(g_eff/g) is (8.5) up to (8.5)'s short-impact
    step: (8.5) keeps the rest integral over the impact interval
    (t_1 + dt ~ t_1); adding that interval back gives (8.5) exactly."""
    from scipy.integrate import quad
    from bounceball.hopper import takeoff_landing
    n = 200_000
    phi = (np.arange(n) + 0.5) / n * TWO_PI
    mean = H.model_phase_rate(phi, gamma, dphi).mean()
    extra = 0.0
    if gamma > 1:
        phi1 = takeoff_landing(gamma)[1]
        extra = quad(lambda p: math.sqrt(max(1 - gamma * math.sin(p), 0)), phi1,
                     phi1 + dphi)[0] / TWO_PI
    assert mean + extra == pytest.approx(discharge_ratio(gamma, dphi), abs=2e-4)


def test_effective_gravity_is_zero_in_flight():
    from bounceball.hopper import takeoff_landing
    phi0, phi1 = takeoff_landing(2.0)
    g = H.effective_gravity([0.0, 0.5 * (phi0 + phi1), phi1 + 0.01], 2.0, 0.3)
    assert g[0] == 1.0 and g[1] == 0.0 and g[2] > 1.0


def test_fit_impact_duration_round_trips():
    for d in (0.05, 0.3, 1.0):
        assert H.fit_impact_duration(discharge_ratio(2.0, d), 2.0) == pytest.approx(d, rel=1e-8)
    with pytest.raises(ValueError, match="ratio"):
        H.fit_impact_duration(5.0)


def test_model_residuals_zero_for_the_model_itself():
    # (issue 30: Gamma = 4 is inside the extended model now; 7 is past its end, Gamma'_2)
    g = np.array([0.5, 1.0, 1.5, 2.0, 2.5, 4.0, 7.0])
    r = np.array([discharge_ratio(x, 0.4) if x < 6.5 else 0.5 for x in g])
    df = H.model_residuals(g, r, np.full(g.size, 0.02), 0.4)
    assert df.attrs["chi2"] == pytest.approx(0.0, abs=1e-20) and df.attrs["dof"] == 5
    assert np.isnan(df["model"].iloc[-1])         # Gamma = 7 outside the model


def test_beverloo_fit_recovers_k():
    d = 1e-3
    W = np.array([4, 5, 6, 8, 10, 12]) * d
    rng = np.random.default_rng(0)
    C, k = 3.0e5, 1.4
    q = C * (W - k * d) ** 1.5 * (1 + 0.01 * rng.standard_normal(W.size))
    fit = H.beverloo_fit(W, q, d, errors=0.01 * q)
    assert fit.k == pytest.approx(k, abs=3 * fit.k_error + 0.05)
    assert fit.C == pytest.approx(C, rel=0.05)
    assert fit.rms_relative < 0.03


def test_wall_shear_by_phase_on_known_signals():
    """The one wall shear by phase (dem.convection) on an open hopper's inclined
    walls: the shear up each wall is +T on the left wall and -T on the right one
    (their tangents point down the left wall and up the right one), there is no
    floor and so no flight, and the counts are binned per sample."""
    S = 20
    ph = np.tile((np.arange(S) + 0.0) / S * TWO_PI, 5)
    cycle = np.arange(ph.size) / S
    probes = pd.DataFrame({"phase": ph, "cycle": cycle, "left_tangential": np.sin(ph),
                           "right_tangential": -np.sin(ph), "left_normal": 1.0,
                           "right_normal": 3.0, "left_collisions": 1, "right_collisions": 2})
    walls = dem.geometry.hopper_walls(4e-3, 45.0, 0.05)
    df = dem.convection.wall_shear_by_phase(probes, 1.0, bins=S, walls=walls)
    expect = np.sin(np.arange(S) / S * TWO_PI)
    for col in ("left_shear", "right_shear", "shear"):
        np.testing.assert_allclose(df[col], expect, atol=1e-12)
    assert np.all(df["wall_normal"] == 4.0) and np.all(df["n_samples"] == 5)
    assert np.all(df["left_collisions"] == 1) and np.all(df["right_collisions"] == 2)
    assert df["floor"].isna().all() and not df["in_flight"].any()
    # vertical walls of a box: the shear up the wall is the wall's vertical force
    box = dem.convection.wall_shear_by_phase(probes.assign(floor_normal=1.0, floor_tangential=0.0),
                                             1.0, bins=S)
    np.testing.assert_allclose(box["left_shear"], box["left"], atol=1e-12)
    np.testing.assert_allclose(box["right_shear"], box["right"], atol=1e-12)


def test_wall_and_centre_flow_of_a_known_field():
    """A synthetic fig 8.3 field on the closed Table 8.2 hopper's grid: the
    left wall's band moves up its wall at 2 mm/cycle, the right one at
    1 mm/cycle, the centre down at 3 mm/cycle, everything else at rest; an
    empty cell is left out."""
    import xarray as xr
    sc = dem.Scene.preset("table_8_2")
    cell = 1e-3
    x = np.arange(0.0, H.hopper_width(sc), cell) + 0.5 * cell
    y = np.arange(0.0, 30 * cell, cell) + 0.5 * cell
    X, Y = np.meshgrid(x, y)
    th = math.radians(sc.hopper_angle_deg)
    xc = H.exit_centre(sc)
    dist = (Y * math.tan(th) - (np.abs(X - xc) - 0.5 * sc.width)) * math.cos(th)
    band = 3.0 * sc.d_max
    near = (dist > 0) & (dist < band)
    side = np.sign(X - xc)
    speed = np.where(side < 0, 2e-3, 1e-3)
    u = np.where(near, side * speed * math.sin(th), 0.0)   # along the wall, upward
    v = np.where(near, speed * math.cos(th), 0.0)
    centre = (np.abs(X - xc) < band) & ~near
    v = np.where(centre, -3e-3, v)
    occ = np.where(dist > 0, 10, 0)
    u, v = np.where(occ > 0, u, np.nan), np.where(occ > 0, v, np.nan)
    field = xr.Dataset({"u": (("y", "x"), u), "v": (("y", "x"), v),
                        "occupied": (("y", "x"), occ), "n_cycles": ((), 10)},
                       coords={"x": x, "y": y})
    out = H.wall_and_centre_flow(field, sc)
    n_left, n_right = int((near & (side < 0)).sum()), int((near & (side > 0)).sum())
    assert out["up_left"] == pytest.approx(2e-3, rel=1e-12)
    assert out["up_right"] == pytest.approx(1e-3, rel=1e-12)
    assert out["up_wall"] == pytest.approx((2e-3 * n_left + 1e-3 * n_right) / (n_left + n_right),
                                           rel=1e-12)
    assert out["centre_v"] == pytest.approx(-3e-3, rel=1e-12)
    assert out["wall_cells"] == n_left + n_right and out["centre_cells"] == int(centre.sum())


def test_velocity_amplitude_of_fig_8_2():
    sc = dem.Scene.preset("table_8_1", gamma=2.0)   # a w / sqrt(g d) = Gamma g / (w sqrt(g d))
    w = TWO_PI * 20.0
    assert H.velocity_amplitude(sc) == pytest.approx(2.0 * 9.81 / w / math.sqrt(9.81e-3))


def test_plots_draw(tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t = pd.DataFrame({"velocity": [0.5, 1.0], "gamma": [0.6, 1.3], "ratio": [1.0, 0.9],
                      "error": [0.02, 0.02]})
    dem.plot.plot_discharge_vs_velocity(t)
    dem.plot.plot_discharge_vs_gamma(t, 0.3)
    pr = H.phase_rate(np.linspace(0, 6, 100), 10, 20.0, rate0=200.0)
    dem.plot.plot_phase_rate(pr, 2.0, 0.3)
    k = np.arange(8)
    probes = pd.DataFrame({"phase": TWO_PI * (k % 4) / 4, "cycle": k / 4,
                           "left_tangential": np.cos(k), "right_tangential": np.sin(k),
                           "left_normal": 1.0, "right_normal": 1.0,
                           "left_collisions": k % 2, "right_collisions": 0})
    dem.plot.plot_wall_shear(dem.convection.wall_shear_by_phase(
        probes, 1.0, bins=4, walls=dem.geometry.hopper_walls(4e-3, 45.0, 0.05)))
    plt.close("all")


# --------------------------------------------------------------------------- slow runs
@pytest.mark.slow
def test_d0_stable_across_seeds_and_recycling_agrees_with_draining():
    """The figure script's bed (W_e = 6 d, 200 particles; W_e = 4 d clogs):
    D0 of two seeds agree within 3 sigma, and a draining hopper (parking, no
    recycling) discharges at the recycled rate while its head stays above W_e;
    particles are conserved at every sample over thousands of real exits."""
    def scene(seed, n=200):
        return tiny(seed=seed, n_particles=n, width=6e-3, settle_time=0.15)
    rates = []
    for seed in (0, 1):
        run = H.run_discharge(scene(seed), cycles=20, transient_cycles=3, threads=1)
        inv = run.inventory
        assert np.all(inv["in_hopper"] + inv["below"] + inv["parked"] == 200)
        rates.append(run.rate)
    diff = abs(rates[0].rate - rates[1].rate)
    assert diff < 3 * math.hypot(rates[0].error, rates[1].error)
    # a deeper bed (h0 ~ 3.5 W_e) drained for 4 cycles (~180 exits): the head stays > 2.5 W_e
    drain = H.run_discharge(scene(0, 600), cycles=5, transient_cycles=1, recycle=False,
                            threads=1)
    assert drain.inventory["parked"].iloc[-1] == len(drain.exits)
    assert np.all(drain.inventory.sum(axis=1) - drain.inventory["time"] == 600)
    assert abs(drain.rate.rate - rates[0].rate) < 3 * math.hypot(drain.rate.error, rates[0].error)


@pytest.mark.slow
def test_table_8_1_pours_to_h0_over_we_of_6_5():
    sc = dem.Scene.preset("table_8_1", settle_time=0.25)
    pos, diam = H.pour(sc)
    sim = H.fill_hopper(sc, bed=(pos, diam))
    assert H.fill_height(sim) / sc.width == pytest.approx(6.5, abs=0.4)
