"""Chapter 5 measures (issue 9): the wall forces by phase, the heap tilt and the
wall collisions in flight of dem.convection on inputs with known answers, and
the engine's probe signs through the force on a disc sliding down a wall. The
study that runs them (dem.studies.Convection: runs, store, summary, figures)
is tested in test_studies_convection.py."""
import math

import matplotlib
import numba
import numpy as np
import pandas as pd
import pytest

matplotlib.use("Agg")

import dem  # noqa: E402
from dem import convection as cv  # noqa: E402
from dem import fields as fl  # noqa: E402
from dem.geometry import box_walls  # noqa: E402

TWO_PI = 2 * math.pi


@pytest.fixture(autouse=True, scope="module")
def one_numba_thread():
    """The beds here are tiny: one numba thread (on a loaded machine a
    parallel region waiting for a second thread makes a run ~100x slower)."""
    old = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(old)


# --------------------------------------------------------------------------- synthetic probes
def probes_from_bed_forces(fy, fx=None, walls=None):
    """Probe columns (as dem.Simulation.measure writes them) for given forces
    *on the bed* per wall: N = F . n, T = -F . t with t = (n_y, -n_x)."""
    walls = walls or box_walls(1.0, periodic=False, height=1.0)
    normals = dict(zip(walls.names, walls.unit_normals(), strict=True))
    out = {}
    for name, y in fy.items():
        x = np.zeros_like(y) if fx is None or name not in fx else fx[name]
        n = normals[name]
        t = np.array([n[1], -n[0]])
        out[f"{name}_normal"] = x * n[0] + y * n[1]
        out[f"{name}_tangential"] = -(x * t[0] + y * t[1])
    return out


def synthetic_cycles(n_cycles=6, S=20, noise=0.0, seed=0):
    """A bed of weight 1 N: on the base for phase/2pi < 0.5 (floor 2 N), in
    flight above (floor 0); the left wall pulls it down by 0.1 N in flight,
    the right one pushes it up by 0.05 N on the base; the walls press with
    0.3 N each."""
    rng = np.random.default_rng(seed)
    k = np.tile(np.arange(S), n_cycles)
    c = np.repeat(np.arange(n_cycles), S)
    frac = k / S
    ground = frac < 0.5
    floor = np.where(ground, 2.0, 0.0) + noise * rng.standard_normal(k.size)
    left = np.where(ground, 0.0, -0.1)
    right = np.where(ground, 0.05, 0.0)
    cols = probes_from_bed_forces({"floor": floor, "left": left, "right": right},
                                  fx={"left": np.full(k.size, 0.3), "right": np.full(k.size, -0.3)})
    return pd.DataFrame({"time": (c + frac) / 20.0, "cycle": c + frac, "phase": TWO_PI * frac,
                         **cols})


def test_wall_shear_by_phase_recovers_known_forces_and_impulses():
    p = synthetic_cycles()
    t = cv.wall_shear_by_phase(p, 1.0, bins=10)
    ground = t.phase_fraction < 0.5
    assert np.allclose(t.floor[ground], 2.0) and np.allclose(t.floor[~ground], 0.0)
    assert np.allclose(t.left[~ground], -0.1) and np.allclose(t.left[ground], 0.0)
    assert np.allclose(t.right[ground], 0.05) and np.allclose(t.right[~ground], 0.0)
    assert np.allclose(t.walls, t.left + t.right)
    assert np.allclose(t.wall_normal, 0.6)           # both walls pressed by 0.3 N
    assert np.allclose(t.floor_err, 0.0) and (t.n_samples == 12).all()
    assert (t.in_flight == ~ground).all()
    imp = t.attrs["impulse"]
    # impulses in M g T: force (weights) x share of the cycle
    assert imp["walls_flight"] == pytest.approx(-0.05)
    assert imp["walls_ground"] == pytest.approx(0.025)
    assert imp["walls_cycle"] == pytest.approx(-0.025)
    assert imp["floor_cycle"] == pytest.approx(1.0)
    assert imp["total_cycle"] == pytest.approx(0.975)
    assert imp["flight_fraction"] == 0.5 and imp["n_cycles"] == 6
    assert imp["takeoff_phase"] == pytest.approx(math.pi)
    assert imp["landing_phase"] == pytest.approx(0.0)


def test_wall_shear_errors_are_the_standard_error_over_cycles():
    sigma, n = 0.2, 400
    t = cv.wall_shear_by_phase(synthetic_cycles(n_cycles=n, noise=sigma, seed=3), 1.0, bins=20,
                               start_cycle=0)
    # one sample per bin per cycle: error = sigma / sqrt(n) within its own scatter
    assert np.allclose(t.floor_err, sigma / math.sqrt(n), rtol=0.2)
    assert abs(t.floor[t.phase_fraction < 0.5] - 2.0).max() < 5 * sigma / math.sqrt(n)
    imp = t.attrs["impulse"]
    # the per-cycle floor impulse sums 20 noisy samples of weight 1/20 each
    assert imp["floor_cycle_err"] == pytest.approx(sigma * math.sqrt(20) / 20 / math.sqrt(n),
                                                   rel=0.2)


def test_wall_shear_skips_the_transient_and_bins_count_columns():
    p = synthetic_cycles(n_cycles=8)
    p.loc[p.cycle < 2, "floor_normal"] = 50.0              # a transient to skip
    p["wall_collisions"] = np.where(p.phase < math.pi, 1.0, 3.0)
    t = cv.wall_shear_by_phase(p, 1.0, bins=4, start_cycle=2)
    assert t.attrs["impulse"]["n_cycles"] == 6 and np.allclose(t.floor, [2, 2, 0, 0])
    assert np.allclose(t.wall_collisions, [1, 1, 3, 3])
    assert t.attrs["counts"] == ["wall_collisions"]


def test_wall_shear_bad_input_is_refused_by_name():
    p = synthetic_cycles()
    for kwargs, name in ((dict(weight=0.0), "weight"), (dict(weight=1.0, bins=1), "bins"),
                         (dict(weight=1.0, bins=40), "bins"),
                         (dict(weight=1.0, start_cycle=99.0), "start_cycle"),
                         (dict(weight=1.0, flight_level=2.0), "flight_level"),
                         (dict(weight=1.0, counts=["nope"]), "counts"),
                         (dict(weight=1.0, walls="box"), "walls")):
        with pytest.raises(ValueError, match=name):
            cv.wall_shear_by_phase(p, **kwargs)
    with pytest.raises(ValueError, match="probes"):         # no wall's force pair at all
        cv.wall_shear_by_phase(p[["phase", "cycle"]], 1.0)
    # without a floor (an open hopper) the side walls are still binned, never in flight
    nf = cv.wall_shear_by_phase(p.drop(columns=["floor_normal", "floor_tangential"]), 1.0, bins=10)
    assert nf["floor"].isna().all() and not nf["in_flight"].any() and nf["left"].notna().all()
    with pytest.raises(ValueError, match="probes"):
        cv.wall_shear_by_phase(p.to_dict(), 1.0)
    q = p.copy()
    q.loc[3, "left_tangential"] = np.nan
    with pytest.raises(ValueError, match="left_tangential"):
        cv.wall_shear_by_phase(q, 1.0)
    with pytest.raises(ValueError, match="2 cycles"):
        cv.wall_shear_by_phase(p[p.cycle < 1], 1.0)


@pytest.mark.parametrize("side, tilt", [("left", -90.0), ("right", 90.0)])
def test_wall_friction_on_a_sliding_disc_has_the_sign_and_size_of_its_momentum_change(side, tilt):
    """Signs of the engine's probes: gravity tilted sideways presses one disc
    on a side wall while it slides down it; the wall's friction pushes it
    up. The binned wall force, integrated over the run, is the disc's change
    of vertical momentum (and the floor, never touched, gives nothing)."""
    sc = dem.Scene.preset("table_5_2", n_particles=1, width=10e-3, gamma=0.0, settle_time=0.0,
                          tilt_deg=tilt)
    sim = dem.Simulation(sc, samples_per_cycle=100, threads=1)
    r = float(sim.radii[0])
    x = r if side == "left" else sc.width - r
    sim.set_state(pos=[[x, 0.5]], vel=[[0.0, -0.5]])           # far above the floor
    m = float(sim.masses[0])
    res = sim.run(2, progress=False)
    dv = float(sim.velocities[0, 1]) + 0.5
    assert dv > 0.05                                 # friction slowed the slide
    weight = m * sc.gravity
    t = cv.wall_shear_by_phase(res.probes, weight, bins=50, walls=sim.walls)
    assert t[side].sum() > 0 and np.allclose(t.floor, 0.0)
    other = "right" if side == "left" else "left"
    assert np.allclose(t[other], 0.0)
    impulse = t.attrs["impulse"]["walls_cycle"] * 2 * weight / sc.frequency   # 2 cycles of M g T
    assert impulse == pytest.approx(m * dv, rel=0.1)
    assert t.wall_normal.mean() == pytest.approx(1.0, rel=0.05)              # pressed by m g


# --------------------------------------------------------------------------- heap tilt
def test_heap_tilt_recovers_a_known_slope_and_scatter():
    g = fl.Grid(width=40e-3, height=20e-3, cell_size=1e-3)
    sp = fl.SurfaceProfile(g)
    rng = np.random.default_rng(1)
    slope, sigma, n = 0.05, 0.3e-3, 200
    for c in range(n):
        # one particle per column at the surface height, offset by a common noise
        h = 5e-3 + slope * g.x + sigma * rng.standard_normal()
        sp.add(np.column_stack([g.x, h - 4e-4]), np.full(g.nx, 4e-4), phase=0.0, cycle=c)
    ht = cv.heap_tilt(sp.dataset())
    assert ht["slope"] == pytest.approx(slope, rel=1e-9)     # a common offset has no tilt
    assert ht["drop"] == pytest.approx(slope * 40e-3, rel=1e-9)
    assert ht["scatter"] < 1e-12 and ht["n_samples"] == n
    sp2 = fl.SurfaceProfile(g)
    for c in range(n):
        tilt = sigma * rng.standard_normal()
        h = 5e-3 + (tilt / 40e-3) * (g.x - 20e-3)
        sp2.add(np.column_stack([g.x, h - 4e-4]), np.full(g.nx, 4e-4), phase=0.0, cycle=c)
    ht2 = cv.heap_tilt(sp2.dataset())
    assert ht2["scatter"] == pytest.approx(sigma, rel=0.15)
    assert abs(ht2["drop"]) < 4 * ht2["stderr"]
    with pytest.raises(ValueError, match="profile"):
        cv.heap_tilt(None)
    with pytest.raises(ValueError, match="phase"):
        cv.heap_tilt(sp.dataset(), phase=1.0)


def _flight_table(bins=20, rise=(30.0, 2.0), fall=(10.0, 1.0)):
    """A wall_shear_by_phase-like table: flight over bins 6-15, apex (max
    com height) at bin 10; collision counts per sample rise[0] / fall[0]."""
    k = np.arange(bins)
    fly = (k >= 6) & (k <= 15)
    h = np.where(fly, 5.0 - (k - 10.0) ** 2 / 25.0, 0.0)
    c = np.where(fly & (k < 10), rise[0], np.where(fly, fall[0], 50.0))
    e = np.where(fly & (k < 10), rise[1], np.where(fly, fall[1], 0.0))
    return pd.DataFrame({"phase": (k + 0.5) / bins * TWO_PI, "in_flight": fly,
                         "left_collisions": c / 2, "left_collisions_err": e / 2,
                         "right_collisions": c / 2, "right_collisions_err": e / 2,
                         "com_height": h})


def test_wall_collisions_in_flight_splits_at_the_apex():
    t = _flight_table()
    out = cv.wall_collisions_in_flight(t, samples_per_cycle=40, frequency=20.0)
    scale = 40 * 20.0                           # counts per sample -> per second
    assert out["rising"] == pytest.approx(30.0 * scale)
    assert out["falling"] == pytest.approx(10.0 * scale)
    assert out["n_rising"] == 4 and out["n_falling"] == 6
    assert out["ratio"] == pytest.approx(1 / 3)
    # errors: two walls' bin errors in quadrature, then the mean over the bins
    assert out["rising_err"] == pytest.approx(math.sqrt(4 * 2 * 1.0 ** 2) / 4 * scale)
    assert out["apex_phase"] == pytest.approx(10 / 20 * TWO_PI)
    assert out["takeoff_phase"] == pytest.approx(6 / 20 * TWO_PI)
    assert out["landing_phase"] == pytest.approx(16 / 20 * TWO_PI)
    assert np.allclose(out["rate"][:6], 50.0 * scale)


def test_wall_collisions_in_flight_refuses_bad_input_by_name():
    t = _flight_table()
    for kwargs, name in ((dict(samples_per_cycle=0, frequency=20.0), "samples_per_cycle"),
                         (dict(samples_per_cycle=40, frequency=0.0), "frequency"),
                         (dict(samples_per_cycle=40, frequency=20.0, height="nope"), "height"),
                         (dict(samples_per_cycle=40, frequency=20.0, columns=["x"]), "columns"),
                         (dict(samples_per_cycle=40, frequency=20.0, columns="left_collisions"),
                          "columns")):
        with pytest.raises(ValueError, match=name):
            cv.wall_collisions_in_flight(t, **kwargs)
    with pytest.raises(ValueError, match="table"):
        cv.wall_collisions_in_flight(t.drop(columns="in_flight"), 40, 20.0)
    with pytest.raises(ValueError, match="flight"):
        cv.wall_collisions_in_flight(t.assign(in_flight=False), 40, 20.0)


def test_heap_numbers_average_the_seeds():
    # fig 5.3 over three seeds: each Gamma_h's tilt is the seeds' mean with the larger
    # of the propagated block error and the seed spread (seed_points), all seeds named;
    # before, the last seed's run stood for the point, labelled seed 0
    import math
    import pandas as pd
    from dem.studies.convection import ConvectionResult
    rows = [dict(gamma_h=gh, seed=s, n_cycles=50, tilt_d=t, tilt_err_d=0.05)
            for gh, ts in ((0.3, (19.0, 19.5, 19.3)), (0.0, (-1.0, -0.5, -0.6)))
            for s, t in enumerate(ts)]
    res = ConvectionResult(pd.DataFrame(rows), {"sweep": "heap", "scene_name": "table_5_1"})
    nums = {n["quantity"]: n for n in res.numbers()}
    up = nums["surface drop right - left, Gamma_h = 0.3"]
    assert up["dem"] == pytest.approx(19.27, abs=0.01) and up["seeds"] == [0, 1, 2]
    assert up["uncertainty"] == pytest.approx(float(np.std([19.0, 19.5, 19.3], ddof=1))
                                              / math.sqrt(3), rel=1e-3)
    flat = nums["surface drop right - left, Gamma_h = 0"]
    assert flat["dem"] == pytest.approx(-0.7, abs=1e-3)
    ratio = nums["|tilt without| / |tilt with horizontal drive|"]
    assert ratio["dem"] == pytest.approx(0.7 / 19.2667, rel=1e-3) and ratio["seeds"] == [0, 1, 2]
