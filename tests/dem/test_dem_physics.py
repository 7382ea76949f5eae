"""DEM physics that can fail: restitution, momentum, friction regimes, energy,
static beds, periodic seam, determinism, checkpoints, bad input."""
import math

import numpy as np
import pytest

import dem
import scenes  # tests/scenes.py (on the path by conftest)

R = 0.5e-3
V0 = 1000 * R  # the reference impact velocity of appendix III


def lone(n=1, **kw):
    """A scene of n monodisperse particles, no gravity, no settling."""
    return scenes.lone_discs(n, radius=R, **kw)


def run_until_apart(sim, max_steps=100000, chunk=20):
    done = 0
    while done < max_steps:
        sim.step(chunk, vibrate=False)
        done += chunk
        if sim.contact_count == 0 and done > 200:
            return
    raise AssertionError("collision did not end")


def measured_wall_restitution(e, dt_fraction):
    sc = lone(1, e_pw=e, dt_fraction=dt_fraction)
    sim = dem.Simulation(sc)
    sim.set_state(pos=[[0.025, R * 1.001]], vel=[[0.0, -V0]])
    run_until_apart(sim)
    return sim.vel[0, 1] / V0


def measured_pair_restitution(e, dt_fraction):
    sc = lone(2, e_pp=e, dt_fraction=dt_fraction)
    sim = dem.Simulation(sc)
    sim.set_state(pos=[[0.02, 0.01], [0.02 + 2 * R * 1.001, 0.01]],
                  vel=[[V0 / 2, 0.0], [-V0 / 2, 0.0]])
    run_until_apart(sim)
    return (sim.vel[1, 0] - sim.vel[0, 0]) / V0


@pytest.mark.parametrize("e", [0.3, 0.5, 0.8, 0.95])
def test_restitution_matches_request_at_fine_dt(e):
    assert measured_wall_restitution(e, 0.01) == pytest.approx(e, rel=5e-3)
    assert measured_pair_restitution(e, 0.01) == pytest.approx(e, rel=5e-3)


def test_restitution_error_at_default_dt_is_small_and_reported():
    errs = {e: abs(measured_pair_restitution(e, 0.1) / e - 1) for e in (0.3, 0.8)}
    # about 14 steps per contact: -2.7 % at e = 0.3, -0.4 % at 0.8 (charted by the benchmark)
    assert all(err < 0.035 for err in errs.values()), errs


def test_oblique_frictional_collision_conserves_momenta():
    sc = lone(2, mu_pp=0.5, e_pp=0.8)
    sim = dem.Simulation(sc)
    sim.set_state(pos=[[0.02, 0.01], [0.02 + 2 * R * 0.98, 0.01 + 2 * R * 0.4]],
                  vel=[[V0 / 2, 0.1], [-V0 / 2, -0.05]], omega=[30.0, -80.0])

    def momenta():
        p = (sim.mass[:, None] * sim.vel).sum(axis=0)
        L = (sim.mass * (sim.pos[:, 0] * sim.vel[:, 1] - sim.pos[:, 1] * sim.vel[:, 0])).sum() \
            + (sim.inertia * sim.omega).sum()
        return p, L
    p0, L0 = momenta()
    run_until_apart(sim)
    p1, L1 = momenta()
    assert np.allclose(p1, p0, rtol=0, atol=1e-15 * np.abs(p0).max())
    assert L1 == pytest.approx(L0, rel=1e-12)
    assert not np.allclose(sim.omega, [30.0, -80.0])  # friction acted


@pytest.mark.parametrize("mu, tilt, regime", [(0.5, 20.0, "roll"), (0.05, 30.0, "slide")])
def test_friction_regimes_on_an_incline(mu, tilt, regime):
    """A sphere-inertia disc on a plane with gravity tilted by `tilt`: with
    tan(tilt) < 7/2 mu the contact sticks and it rolls, a = 5/7 g sin;
    otherwise it slides, a = g (sin - mu cos) (2.8)-(2.9)."""
    g = 9.81
    sc = lone(1, lateral="periodic", gravity=g, tilt_deg=tilt, mu_pw=mu, e_pw=0.3, width=0.02)
    sim = dem.Simulation(sc)
    sim.set_state(pos=[[0.01, R * 0.999]], vel=[[0.0, 0.0]])
    sim.step(20000, vibrate=False)           # contact settles
    t0, v0 = sim.t, sim.vel[0, 0]
    sim.step(20000, vibrate=False)
    acc = (sim.vel[0, 0] - v0) / (sim.t - t0)
    th = math.radians(tilt)
    slip = sim.vel[0, 0] + sim.omega[0] * R   # contact-point velocity (rolling: 0)
    if regime == "roll":
        assert acc == pytest.approx(5 / 7 * g * math.sin(th), rel=1e-2)
        assert abs(slip) < 1e-3 * abs(sim.vel[0, 0])
    else:
        assert acc == pytest.approx(g * (math.sin(th) - mu * math.cos(th)), rel=1e-2)
        assert abs(slip) > 0.1 * abs(sim.vel[0, 0])


def force_free(sim, box):
    """No pair and no wall within two steps of travel: every force is zero, so
    the energy is all kinetic (velocities at half or whole steps alike)."""
    reach = 2.0 * np.abs(sim.vel).max() * sim.dt * 2
    x, y, r = sim.pos[:, 0], sim.pos[:, 1], sim.radius
    walls = np.minimum.reduce([x - r, box - x - r, y - r, box - y - r])
    dist = np.hypot(x[:, None] - x[None, :], y[:, None] - y[None, :]) - (r[:, None] + r[None, :])
    np.fill_diagonal(dist, np.inf)
    return walls.min() > reach and dist.min() > reach


def gas_energy_drift(dt_fraction, steps=100000, n=40, d_min=2 * R, integrator="leapfrog"):
    """Largest relative change of the energy of an e = 1, mu = 0 gas in a
    closed box, sampled whenever no force acts (then it is all kinetic)."""
    sc = lone(n, e_pp=1.0, e_pw=1.0, width=0.02, lid=0.02, init_speed=0.3, seed=4,
              dt_fraction=dt_fraction, d_min=d_min, integrator=integrator)
    sim = dem.Simulation(sc)
    ke = []
    chunk = steps // 100
    for _ in range(100):
        sim.step(chunk, vibrate=False)
        if force_free(sim, 0.02):
            ke.append(0.5 * (sim.mass * (sim.vel ** 2).sum(axis=1)).sum())
    assert sim.step_count == steps and len(ke) > 10
    return max(abs(k / ke[0] - 1) for k in ke)


@pytest.mark.parametrize("n, d_min, integrator, gain", [(40, 2 * R, "leapfrog", 4),
                                                        (40, 2 * R, "verlet", 4),
                                                        (120, 1.6 * R, "leapfrog", 2)])
def test_elastic_frictionless_gas_conserves_energy(n, d_min, integrator, gain):
    """e = 1, mu = 0: over 1e5 default steps (about 14 per contact) the energy
    drifts by less than 1e-3 (issue 3; measured 3e-5 to 6e-5), for a dilute
    monodisperse and a denser polydisperse gas and both integrators. A binary
    collision misses by O(dt^4) with zero mean (contact.onset_force), so
    halving dt cuts the dilute gas's drift by well over 4 (measured ~17x). In
    the denser gas the gain is only ~3x: a floor near 1e-5 whose cause is not
    pinned down (contacts of three bodies at once are one candidate)."""
    d_default = gas_energy_drift(0.1, n=n, d_min=d_min, integrator=integrator)
    d_fine = gas_energy_drift(0.05, steps=200000, n=n, d_min=d_min, integrator=integrator)
    assert d_default < 1e-3
    assert d_fine < d_default / gain


def test_elastic_collision_energy_error_has_no_bias():
    """Head-on e = 1 pair at 20 entry timings within a step: the energy error
    of one collision is below 2e-4 and averages to zero (|mean| < rms / 10):
    touch and separation are handled symmetrically."""
    errs = []
    for phase in np.linspace(0.0, 1.0, 20, endpoint=False):
        sc = lone(2, e_pp=1.0)
        sim = dem.Simulation(sc)
        gap = V0 * sim.dt * (phase + 3)
        sim.set_state(pos=[[0.02, 0.01], [0.02 + 2 * R + gap, 0.01]],
                      vel=[[V0 / 2, 0.0], [-V0 / 2, 0.0]])
        run_until_apart(sim)
        errs.append(((sim.vel[1, 0] - sim.vel[0, 0]) / V0) ** 2 - 1)
    errs = np.array(errs)
    rms = np.sqrt((errs ** 2).mean())
    assert 0 < rms < 2e-4
    assert abs(errs.mean()) < rms / 10


def test_static_bed_carries_its_weight_and_never_lifts_below_one_g():
    sc = dem.Scene(n_particles=60, width=20e-3, lateral="periodic", gamma=0.0, mu_pp=0.3,
                   mu_pw=0.3, settle_time=0.3, seed=1).validate()
    sim = dem.Simulation(sc)
    res = sim.run(1)
    weight = sim.mass.sum() * 9.81
    assert res.probes.floor_normal.mean() == pytest.approx(weight, rel=1e-2)
    sim2 = dem.Simulation(sc.replace(gamma=0.5))
    r2 = sim2.run(2)
    assert (r2.probes.floor_normal > 0).all()
    # Gamma < 1: the floor force follows m (g + base acceleration) on average
    assert r2.probes.floor_normal.min() > 0.3 * weight


def test_periodic_seam_force_equals_bulk_force():
    sc = lone(2, lateral="periodic", width=0.01, mu_pp=0.4)
    out = []
    for x0 in (0.005 - 0.99 * R, 0.01 - 0.99 * R):   # middle, and straddling x = W
        sim = dem.Simulation(sc)
        x1 = (x0 + 1.98 * R) % 0.01
        sim.set_state(pos=[[x0, 0.004], [x1, 0.004 + 0.1 * R]], vel=[[0.1, 0.0], [-0.1, 0.02]])
        v0, w0 = sim.vel.copy(), sim.omega.copy()
        sim.step(1, vibrate=False)
        # one leap-frog kick: the change of momentum and spin is dt times force and torque
        out.append(np.concatenate([((sim.vel - v0) * sim.mass[:, None]).ravel(),
                                   (sim.omega - w0) * sim.inertia]) / sim.dt)
    assert np.abs(out[0][:4]).max() > 0 and np.abs(out[0][4:]).max() > 0
    assert np.allclose(out[0], out[1], rtol=1e-9, atol=1e-15)


def test_same_seed_same_run_and_resume_is_identical(tmp_path):
    sc = dem.Scene.preset("table_4_1", gamma=2.0, settle_time=0.05, n_particles=40,
                          width=25e-3 * 0.4)
    a = dem.Simulation(sc).run(1.0)
    b = dem.Simulation(sc).run(1.0)
    assert a.probes.equals(b.probes)
    ck = tmp_path / "ck.npz"
    s1 = dem.Simulation(sc)
    s1.run(1.0, observers=[dem.Checkpoint(ck, every=0.25, final=False)],
           stop_after_samples=7)  # "killed": no final checkpoint
    s2 = dem.Simulation.resume(ck, sc)
    assert s2.cycle_index == 5
    c = s2.run(1.0)
    pd_a = a.probes.reset_index(drop=True)
    pd_c = c.probes.reset_index(drop=True)
    assert len(pd_c) == len(pd_a)
    assert np.array_equal(pd_a.to_numpy(dtype=float), pd_c.to_numpy(dtype=float))


def test_frictionless_kernel_matches_full_kernel_without_friction():
    sc = dem.Scene.preset("table_4_1", gamma=2.5, settle_time=0.02, n_particles=40, width=10e-3)
    assert not sc.frictional
    a = dem.Simulation(sc)
    b = dem.Simulation(sc)
    b.frictional = True   # force the full kernel (mu = 0: zero tangential force)
    a.run(0.5)
    b.run(0.5)
    assert np.allclose(a.pos, b.pos, rtol=0, atol=1e-12)


def test_snapshots_are_plain_npz(tmp_path):
    sc = dem.Scene.preset("table_4_1", gamma=1.5, settle_time=0.02, n_particles=30, width=10e-3)
    r = dem.Simulation(sc, samples_per_cycle=10).run(
        1, observers=[dem.Snapshots(tmp_path, phases=[0.0, math.pi])])
    assert len(r.snapshots) == 3               # cycle 0 (the start), phase pi, cycle 1
    with np.load(r.snapshots[0]) as z:
        assert z["pos"].shape == (30, 2) and set(z.files) >= {"t", "pos", "vel", "omega", "radius"}


def test_blow_up_stops_with_message_and_keeps_checkpoint(tmp_path):
    sc = dem.Scene.preset("table_4_1", gamma=2.0, settle_time=0.0, n_particles=30, width=10e-3)
    sim = dem.Simulation(sc)
    ck = tmp_path / "ck.npz"
    sim.run(0.2, observers=[dem.Checkpoint(ck, every=0.05)])
    sim.vel[0] = np.nan
    with pytest.raises(dem.SimulationError, match="non-finite") as exc:
        sim.run(1.0, observers=[dem.Checkpoint(ck, every=0.05)])
    assert exc.value.checkpoint == str(ck)
    good = dem.Simulation.resume(ck, sc)
    assert np.all(np.isfinite(good.vel))


def test_too_large_dt_is_refused_or_warned():
    with pytest.raises(ValueError, match="dt must be"):
        dem.Scene.preset("table_2_3", dt=1e-4)
    with pytest.warns(RuntimeWarning, match="dt must be"):
        dem.Scene.preset("table_2_3", dt=1e-4, dt_policy="warn")


@pytest.mark.parametrize("kw, name", [
    ({"e_pp": 0.0}, "e_pp"), ({"e_pw": 1.5}, "e_pw"), ({"mu_pp": -0.1}, "mu_pp"),
    ({"d_min": -1e-3}, "d_min"), ({"density": 0.0}, "density"), ({"gamma": -1.0}, "gamma"),
    ({"lateral": "sideways"}, "lateral"), ({"n_particles": 0}, "n_particles"),
])
def test_bad_scene_input_names_parameter(kw, name):
    with pytest.raises(ValueError, match=name):
        dem.Scene(**kw).validate()


def test_particles_that_do_not_fit_are_refused():
    with pytest.raises(ValueError, match="lid"):
        dem.Simulation(dem.Scene(n_particles=500, width=10e-3, lid=5e-3))


def test_every_preset_loads_and_hoppers_build_their_walls():
    for name in dem.PRESETS:
        sc = dem.Scene.preset(name)
        assert sc.n_particles == dem.thesis_table(name)["N"]
        if sc.is_hopper:        # the wedge of dem.geometry.hopper_walls (tests/test_dem_hopper.py)
            assert dem.Simulation(sc, threads=1).walls.names[:2] == ["left", "right"]
    # printed values stay reachable; formulas are the default
    t81 = dem.Scene.preset("table_8_1", printed=True)
    assert t81.contacts()["nu_pp"] == pytest.approx(8.337e-2)
    assert dem.Scene.preset("table_8_1").contacts()["nu_pp"] == pytest.approx(8.337e-3, rel=1e-3)
    assert dem.Scene.preset("table_3_1").time_step() == pytest.approx(2.552e-6, rel=1e-3)
    assert dem.Scene.preset("table_3_1", printed=True).time_step() == pytest.approx(3.504e-6)


def test_scene_toml_round_trip(tmp_path):
    sc = dem.Scene.preset("table_6_1", gamma=2.4)
    path = tmp_path / "scene.toml"
    sc.to_toml(path)
    back = dem.Scene.from_toml(path)
    assert back.to_toml() == sc.to_toml()
    with pytest.raises(ValueError, match="unknown scene keys"):
        dem.Scene.from_dict({"gamma": 2.0, "colour": "red"})


@pytest.mark.parametrize("integrator", ["verlet", "leapfrog"])
def test_stuck_tangential_spring_is_undamped(integrator):
    """The thesis's tangential spring (2.6)-(2.7) has no dashpot: a disc set rolling on
    the floor with mu = 10 sticks, and the spring's oscillation about the rolling
    velocity 5/7 v0 keeps its amplitude (within 3 % after 0.75 ms, ~60 periods).
    Integrating the spring with the predicted end-of-step velocities instead damped
    it by exp(-zeta w t), zeta = 0.034: to a tenth of its amplitude."""
    sc = dem.Scene(n_particles=1, width=0.01, d_min=1e-3, d_max=1e-3, settle_time=0.0,
                   integrator=integrator, gamma=0.0, mu_pw=10.0, ks_ratio_pw=0.1).validate()
    m = dem.particle_mass(1e-3, 2500.0)
    sim = dem.Simulation(sc, samples_per_cycle=9800, threads=1)
    y0 = 0.5e-3 - m * 9.81 / sc.contacts()["kn_pw"]
    sim.set_state(positions=[[0.005, y0]], velocities=[[0.01, 0.0]], spins=[0.0])
    rows = []
    sim.run(0.02, observers=[lambda s: rows.append((s.time, s.velocities[0, 0]))],
            progress=False)
    t, v = np.array(rows).T
    x = v - 5.0 / 7.0 * 0.01
    amp = [0.5 * np.ptp(x[(t >= a) & (t < a + 1e-4)]) for a in (1e-4, 8.5e-4)]
    assert amp[0] > 1e-4                          # a real oscillation (v0 = 1 cm/s)
    assert amp[1] == pytest.approx(amp[0], rel=0.03)
