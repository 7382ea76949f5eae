"""The LAMMPS bridge (dem.lammps): the deck and data file written without
LAMMPS (every constant the scene's, units and phase right, exact round trips),
the readers on small synthetic files, and end-to-end runs when ``lmp`` is on
the PATH (skipped otherwise)."""
import math
import pathlib
import re
import shutil

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dem
from dem import lammps as L

HAVE_LMP = L.find_lammps() is not None
needs_lmp = pytest.mark.skipif(not HAVE_LMP, reason="LAMMPS (lmp) not on the PATH")
SHARED = pathlib.Path("/work/shared/lammps")


def small_scene(**kw):
    base = dict(n_particles=1, width=0.01, d_min=1e-3, d_max=1e-3, settle_time=0.0,
                integrator="verlet")
    base.update(kw)
    return dem.Scene(**base).validate()


def one_particle(y=0.0015, v=(0.0, 0.0), spin=0.0, x=0.005):
    return L.BedState.from_arrays([[x, y]], [list(v)], [spin], [1e-3])


def parse_deck(text):
    """Commands of a deck as {first word: [argument lists]}."""
    out = {}
    for line in text.splitlines():
        line = line.split("#")[0].strip() if not line.startswith("fix             probes") \
            else line.strip()
        if not line:
            continue
        words = line.split()
        out.setdefault(words[0], []).append(words[1:])
    return out


def wall_fix(cmds, name):
    for args in cmds["fix"]:
        if args[0] == f"w_{name}":
            return args
    raise KeyError(name)


def wiggle_position(args, steps, dt, origin):
    """The wall position LAMMPS's fix wall/gran computes at ``steps``:
    ``lo + A (1 - cos(w (n - origin) dt))`` (lo or hi plane), with its wiggle axis."""
    style = next(a for a in args if a in ("xplane", "yplane"))
    k = args.index("wiggle")
    axis, amp, period = args[k + 1], float(args[k + 2]), float(args[k + 3])
    lo = args[args.index(style) + 1]
    hi = args[args.index(style) + 2]
    plane = float(lo) if lo != "NULL" else float(hi)
    normal = "y" if style == "yplane" else "x"
    w = 2 * math.pi / period
    if axis == normal:
        return axis, plane + amp - amp * np.cos(w * (steps - origin) * dt), \
            amp * w * np.sin(w * (steps - origin) * dt)
    return axis, np.full(steps.shape, plane), amp * w * np.sin(w * (steps - origin) * dt)


# ------------------------------------------------------------------ writer, no LAMMPS needed
def test_deck_constants_are_the_scenes(tmp_path):
    sc = dem.Scene.preset("table_2_3", gamma=4.5, integrator="verlet")
    sim = dem.Simulation(sc, samples_per_cycle=980)
    deck = L.write_deck(sc, tmp_path, cycles=2, state=sim)
    cmds = parse_deck(deck.input.read_text())
    c = sc.contacts()
    pair = cmds["pair_coeff"][0]
    assert pair[:3] == ["*", "*", "hooke"]
    assert float(pair[3]) == c["kn_pp"] and float(pair[4]) == c["nu_pp"]
    assert pair[5:7] == ["tangential", "linear_history"]
    assert float(pair[7]) == c["ks_pp"] and float(pair[8]) == 0.0 and float(pair[9]) == sc.mu_pp
    assert pair[10:] == ["damping", "velocity"]
    assert cmds["pair_style"] == [["granular"]]
    names = [a[0] for a in cmds["fix"] if a[0].startswith("w_")]
    assert names == ["w_floor", "w_left", "w_right"]
    for name in ("floor", "left", "right"):
        a = wall_fix(cmds, name)
        assert a[2:4] == ["wall/gran", "granular"]
        assert float(a[5]) == c["kn_pw"] and float(a[6]) == c["nu_pw"]
        assert float(a[9]) == c["ks_pw"] and float(a[10]) == 0.0 and float(a[11]) == sc.mu_pw
        assert a[12:14] == ["damping", "velocity"] and a[-1] == "contacts"
    # dt and sampling are dem's chunking of the cycle, not scene.time_step()
    assert float(cmds["timestep"][0][0]) == sim.dt == deck.dt
    assert deck.steps_per_sample == sim.steps_per_sample == 20
    assert int(cmds["run"][-1][0]) == 2 * 980 * 20 == deck.n_steps
    probe = [a for a in cmds["fix"] if a[0] == "probes"][0]
    assert int(probe[3]) == 20
    # gravity (SI), sphere inertia integrator, 2D, skin of dem
    assert cmds["fix"][[a[0] for a in cmds["fix"]].index("grav")][3:] == ["9.81", "vector", "0.0",
                                                                         "-1.0", "0.0"]
    assert ["integ", "all", "nve/sphere"] in cmds["fix"]
    assert cmds["units"] == [["si"]] and cmds["dimension"] == [["2"]]
    assert float(cmds["neighbor"][0][0]) == sc.skin * sc.d_mean
    assert deck.weight == pytest.approx(float(sim.masses.sum()) * 9.81, rel=1e-14)
    # the deck reloads from its directory
    back = L.Deck.load(tmp_path)
    assert back.dt == deck.dt and back.scene.to_toml() == deck.scene.to_toml()
    assert back.walls == deck.walls and back.n_steps == deck.n_steps


@pytest.mark.parametrize("samples", [20, 980, 7, 13])
def test_wiggle_matches_dems_drive_sin(tmp_path, samples):
    """lo + A (1 - cos w (n - o) dt) with the deck's o and clock reset equals
    dem's y_b = a sin(w n dt) (exactly when steps_per_cycle is a multiple of 4,
    within the recorded phase error otherwise)."""
    sc = dem.Scene.preset("table_2_3", gamma=3.0)
    deck = L.write_deck(sc, tmp_path, cycles=1, state=dem.Simulation(sc, samples),
                        samples_per_cycle=samples)
    text = deck.input.read_text()
    cmds = parse_deck(text)
    resets = [int(a[0]) for a in cmds["reset_timestep"]]
    assert resets[-1] == 0          # step 0 is t = 0
    origin = resets[-2]             # the fixes' time origin: the step they were defined at
    assert text.index(f"reset_timestep  {resets[-2]}") < text.index("fix             w_floor") \
        < text.index("reset_timestep  0")
    n = np.arange(0, deck.steps_per_cycle + 1)
    w = 2 * math.pi * sc.frequency
    y_dem = sc.amplitude * np.sin(w * n * deck.dt)
    v_dem = sc.amplitude * w * np.cos(w * n * deck.dt)
    axis, y, v = wiggle_position(wall_fix(cmds, "floor"), n, deck.dt, origin)
    assert axis == "y"
    tol = 2 * math.pi * abs(deck.phase_error) * sc.amplitude + 1e-18
    assert np.max(np.abs(y - y_dem)) <= tol + 1e-15 * sc.amplitude
    assert np.max(np.abs(v - v_dem)) <= (tol + 1e-15 * sc.amplitude) * w
    if deck.steps_per_cycle % 4 == 0:
        assert deck.phase_error == 0.0
    else:
        assert 0 < abs(deck.phase_error) <= 0.5 / deck.steps_per_cycle
    # side walls: planes at rest, sliding vertically with the base (a shear)
    for name, plane in (("left", 0.0), ("right", sc.width)):
        axis, x, v = wiggle_position(wall_fix(cmds, name), n, deck.dt, origin)
        assert axis == "y" and np.all(x == plane)
        assert np.max(np.abs(v - v_dem)) <= (tol + 1e-15 * sc.amplitude) * w
    # the probe table's floor_y is LAMMPS's floor
    assert np.max(np.abs(L._drive_offset(deck, n)[1] - y)) < 1e-15 * sc.amplitude + 1e-18


def test_horizontal_drive_moves_side_walls_and_shears_the_floor(tmp_path):
    sc = small_scene(gamma=0.0, gamma_h=1.2)
    deck = L.write_deck(sc, tmp_path, cycles=1, state=one_particle(), samples_per_cycle=20)
    cmds = parse_deck(deck.input.read_text())
    origin = int(cmds["reset_timestep"][-2][0])
    n = np.arange(0, deck.steps_per_cycle + 1)
    w = 2 * math.pi * sc.frequency
    x_dem = sc.amplitude_h * np.sin(w * n * deck.dt)
    for name, plane in (("left", 0.0), ("right", sc.width)):
        axis, x, _ = wiggle_position(wall_fix(cmds, name), n, deck.dt, origin)
        assert axis == "x" and np.max(np.abs(x - plane - x_dem)) < 1e-15
    axis, y, v = wiggle_position(wall_fix(cmds, "floor"), n, deck.dt, origin)
    assert axis == "x" and np.all(y == 0.0)
    assert np.max(np.abs(v - sc.amplitude_h * w * np.cos(w * n * deck.dt))) < 1e-12
    assert deck.frame == "lab"


def test_both_drives_run_in_the_container_frame(tmp_path):
    sc = dem.Scene.preset("table_5_1")
    assert sc.gamma > 0 and sc.gamma_h > 0
    with pytest.raises(ValueError, match="frame='container'"):
        L.write_deck(sc, tmp_path / "lab", cycles=1, state=dem.Simulation(sc), frame="lab")
    deck = L.write_deck(sc, tmp_path, cycles=1, state=dem.Simulation(sc))
    assert deck.frame == "container"
    cmds = parse_deck(deck.input.read_text())
    assert not any("wiggle" in a for a in cmds["fix"])
    var = {a[0]: " ".join(a[2:]) for a in cmds["variable"]}
    w = 2 * math.pi * sc.frequency
    amp_x = float(var["ax"].split("*")[0])
    amp_y = float(var["ay"].split("*")[0])
    assert amp_x == pytest.approx(sc.amplitude_h * w * w, rel=1e-15)
    assert amp_y == pytest.approx(sc.amplitude * w * w, rel=1e-15)   # -m a_b = m w^2 a sin
    assert var["fx"] == "mass*v_ax" and ["inertial", "all", "addforce", "v_fx", "v_fy", "0.0"] \
        in cmds["fix"]
    # initial velocities made relative to the container
    vel = cmds["velocity"][-1]
    assert float(vel[2]) == -sc.amplitude_h * w and float(vel[3]) == -sc.amplitude * w


def test_periodic_lid_and_tilt(tmp_path):
    sc = dem.Scene.preset("table_4_1", lid=0.02, tilt_deg=10.0, mu_pw=0.3)
    deck = L.write_deck(sc, tmp_path, cycles=1, state=dem.Simulation(sc))
    cmds = parse_deck(deck.input.read_text())
    assert cmds["boundary"][0][0] == "p"
    assert deck.walls == ["floor", "lid"]
    lid = wall_fix(cmds, "lid")
    assert lid[lid.index("yplane") + 1] == "NULL"
    assert float(lid[lid.index("yplane") + 2]) == pytest.approx(0.02 - sc.amplitude, abs=1e-18)
    assert float(lid[11]) == 0.3
    g = cmds["fix"][[a[0] for a in cmds["fix"]].index("grav")]
    assert float(g[5]) == pytest.approx(math.sin(math.radians(10)), rel=1e-15)
    assert float(g[6]) == pytest.approx(-math.cos(math.radians(10)), rel=1e-15)
    box = deck.data.read_text()
    xlo, xhi = map(float, re.search(r"(\S+) (\S+) xlo xhi", box).groups())
    assert (xlo, xhi) == (0.0, sc.width)


def test_seeded_grid_is_settled_in_lammps_like_dem(tmp_path):
    sc = dem.Scene.preset("table_4_1", gamma=2.5)
    deck = L.write_deck(sc, tmp_path, cycles=1)
    st_ = L.read_data(deck.data)
    sim = dem.Simulation(sc)
    assert np.array_equal(st_.positions, sim.positions)
    assert np.array_equal(st_.velocities, sim.velocities)
    assert np.array_equal(st_.diameters, 2 * sim.radii)
    assert deck.settle_steps == round(sc.settle_time / deck.dt)
    cmds = parse_deck(deck.input.read_text())
    assert int(cmds["run"][0][0]) == deck.settle_steps
    w = 2 * math.pi * sc.frequency
    assert [float(x) for x in cmds["velocity"][0][2:4]] == [0.0, sc.amplitude * w]


def test_data_file_round_trips_exactly(tmp_path):
    sc = dem.Scene.preset("table_2_3")
    sim = dem.Simulation(sc)
    rng = np.random.default_rng(3)
    spins = rng.normal(0, 50, sc.n_particles)
    st0 = L.BedState(sim.positions, sim.velocities, spins, sim.radii)
    L.write_data(tmp_path / "a.data", st0, sc.density, (-0.01, 0.11, -0.01, 0.1))
    back = L.read_data(tmp_path / "a.data")
    for name in ("positions", "velocities", "spins", "diameters"):
        assert np.array_equal(getattr(back, name), getattr(st0, name)), name
    assert np.array_equal(back.ids, np.arange(1, sc.n_particles + 1))
    assert np.all(back.density == sc.density)
    # and into dem: masses are the sphere masses of the same diameters
    sim2 = back.to_simulation(sc)
    assert np.array_equal(sim2.masses, sim.masses)
    assert np.array_equal(sim2.positions, sim.positions)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3), st.floats(-1e3, 1e3),
                          st.floats(1e-9, 1e3), st.floats(-1e6, 1e6)), min_size=1, max_size=8),
       st.permutations(range(8)))
def test_data_round_trip_property(tmp_path_factory, rows, perm):
    """Any finite floats survive write_data/read_data bit for bit, in any id order."""
    n = len(rows)
    a = np.array(rows)
    ids = np.array([p for p in perm if p < n]) + 1
    s0 = L.BedState(a[:, :2], a[:, 2:4][:, ::-1], a[:, 4], a[:, 3] / 2, ids=ids)
    path = tmp_path_factory.mktemp("rt") / "x.data"
    L.write_data(path, s0, 2500.0, (-2e3, 2e3, -2e3, 2e3))
    back = L.read_data(path)
    order = np.argsort(ids)
    assert np.array_equal(back.ids, ids[order])
    for name in ("positions", "velocities", "spins", "diameters"):
        assert np.array_equal(getattr(back, name), getattr(s0, name)[order]), name


def test_read_data_of_lammps_write_data_format(tmp_path):
    """LAMMPS's own write_data: image flags, comments, Velocities in another order."""
    text = """LAMMPS data file via write_data, version 29 Sep 2021, timestep = 100

2 atoms
1 atom types

0 0.1 xlo xhi
-0.002 0.2 ylo yhi
-0.005 0.005 zlo zhi

Atoms # sphere

2 1 0.0011 2500.0000000000005 0.0515 0.00055 0 0 0 0
1 1 0.0009 2499.9999999999995 0.0025 0.00045 0 1 0 0

Velocities

1 0.1 -0.2 0 0 0 3.5
2 -0.01 0.02 0 0 0 -7
"""
    p = tmp_path / "w.data"
    p.write_text(text)
    s = L.read_data(p)
    assert list(s.ids) == [1, 2]
    assert np.array_equal(s.positions, [[0.0025, 0.00045], [0.0515, 0.00055]])
    assert np.array_equal(s.diameters, [0.0009, 0.0011])
    assert np.array_equal(s.velocities, [[0.1, -0.2], [-0.01, 0.02]])
    assert np.array_equal(s.spins, [3.5, -7.0])
    assert s.density[0] == pytest.approx(2500.0, rel=1e-15)


def test_read_state_csv(tmp_path):
    p = tmp_path / "s.csv"
    d = np.array([0.9e-3, 1.1e-3])
    m = [float(x) for x in 2500.0 * 4 / 3 * math.pi * (d / 2) ** 3]
    p.write_text("id,x_m,y_m,diameter_m,mass_kg,vx_mps,vy_mps\n"
                 f"2,0.03,0.002,{float(d[1])!r},{m[1]!r},0.5,-0.25\n"
                 f"1,0.01,0.001,{float(d[0])!r},{m[0]!r},-0.125,0.0\n")
    s = L.read_state_csv(p)
    assert list(s.ids) == [1, 2]
    assert np.array_equal(s.positions, [[0.01, 0.001], [0.03, 0.002]])
    assert np.array_equal(s.velocities, [[-0.125, 0.0], [0.5, -0.25]])
    assert np.array_equal(s.diameters, d)
    assert np.allclose(s.density, 2500.0, rtol=1e-14)
    (tmp_path / "bad.csv").write_text("id,x,y\n1,0,0\n")
    with pytest.raises(ValueError, match="missing columns"):
        L.read_state_csv(tmp_path / "bad.csv")


@pytest.mark.skipif(not (SHARED / "init_N1000.csv").exists(), reason="shared LAMMPS state absent")
def test_shared_initial_state_csv_and_data_agree():
    a = L.read_data(SHARED / "init_N1000.data")
    b = L.read_state_csv(SHARED / "init_N1000.csv")
    assert a.n_particles == b.n_particles == 1000
    for name in ("positions", "velocities", "diameters", "ids"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    sim = a.to_simulation(dem.Scene.preset("table_2_3"))
    assert sim.masses.sum() * 9.81 == pytest.approx(0.012926153680333, rel=1e-12)


def test_read_probes_signs_and_energies(tmp_path):
    """Synthetic probe file: dem's sign conventions (normal: pushing on the
    wall; tangential: the bed's force on the wall along t) and the energies."""
    sc = small_scene(n_particles=2, gamma=2.0)
    two = L.BedState.from_arrays([[0.003, 0.0006], [0.007, 0.0006]], [[0.1, 0.2], [-0.1, 0.0]],
                                 [0.0, 0.0], [1e-3, 1e-3])
    deck = L.write_deck(sc, tmp_path, cycles=1, state=two, samples_per_cycle=20)
    m = deck.bed_mass
    rows = ["# step floor_fx floor_fy left_fx left_fy right_fx right_fy ke erot ymean vcmx vcmy",
            "0 0 0 0 0 0 0 0 0 0 0 0",
            f"{deck.steps_per_sample} 0.5 2.0 3.0 -0.25 -4.0 0.75 {0.5 * m * 0.08} 1e-9 0.0007 "
            "0.1 -0.2"]
    (tmp_path / "probes.txt").write_text("\n".join(rows) + "\n")
    p = L.read_probes(tmp_path / "probes.txt", deck)
    assert len(p) == 1                       # the t = 0 row is not a sample
    r = p.iloc[0]
    assert r["time"] == deck.steps_per_sample * deck.dt and r["cycle"] == pytest.approx(0.05)
    assert r["floor_normal"] == 2.0 and r["floor_tangential"] == -0.5
    assert r["left_normal"] == 3.0 and r["left_tangential"] == -0.25
    assert r["right_normal"] == 4.0 and r["right_tangential"] == -0.75
    w = 2 * math.pi * sc.frequency
    assert r["floor_y"] == pytest.approx(sc.amplitude * math.sin(w * r["time"]), rel=1e-12)
    assert r["com_height"] == pytest.approx(0.0007 - r["floor_y"], rel=1e-12)
    # (4.15): KE/M - |v_cm|^2 / 2 = 0.04 - 0.025
    assert r["temperature"] == pytest.approx(0.015, rel=1e-12)
    assert r["kinetic_energy"] == pytest.approx(0.5 * m * 0.08 + 1e-9, rel=1e-12)
    assert set(p.columns) >= {"time", "floor_normal", "com_height", "temperature"}
    # the same signs as dem's own probes for the same contact: a disc resting on
    # the floor pushes it (floor_normal > 0 in both)
    (tmp_path / "probes.txt").write_text("# step floor_fx\n20 1\n")
    with pytest.raises(L.LammpsError, match="columns|wall"):
        L.read_probes(tmp_path / "probes.txt", deck)


def test_read_dump_synthetic(tmp_path):
    text = """ITEM: TIMESTEP
40
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS ff ff pp
0 0.1
0 0.2
-0.001 0.001
ITEM: ATOMS id x y vx vy omegaz diameter
2 0.5 0.25 1 2 3 0.001
1 0.125 0.75 -1 -2 -3 0.0011
ITEM: TIMESTEP
60
ITEM: NUMBER OF ATOMS
2
ITEM: BOX BOUNDS ff ff pp
0 0.1
0 0.2
-0.001 0.001
ITEM: ATOMS id x y vx vy omegaz diameter
1 0.5 0.5 0 0 0 0.0011
2 0.25 0.25 0 0 0 0.001
"""
    p = tmp_path / "dump.txt"
    p.write_text(text)
    d = L.read_dump(p)
    assert list(d["step"]) == [40, 40, 60, 60] and list(d["id"]) == [1, 2, 1, 2]
    assert list(d.columns) == ["step", "id", "x", "y", "vx", "vy", "omega", "diameter"]
    assert d["omega"].tolist() == [-3.0, 3.0, 0.0, 0.0]
    p.write_text(text.replace("2\nITEM: BOX", "3\nITEM: BOX", 1))
    with pytest.raises(L.LammpsError, match="announces 3 atoms"):
        L.read_dump(p)


def test_chunking_is_simulations():
    for name, S in (("table_2_3", 980), ("table_4_1", 20), ("table_6_1", 7)):
        sc = dem.Scene.preset(name)
        sim = dem.Simulation(sc, S)
        assert L.chunking(sc, S) == (sim.steps_per_sample, sim.dt)


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize("call, name", [
    (lambda d: L.write_deck(dem.Scene.preset("table_4_1"), d, cycles=0.0), "cycles"),
    (lambda d: L.write_deck(dem.Scene.preset("table_4_1"), d, cycles=1, frame="rotating"),
     "frame"),
    (lambda d: L.write_deck(dem.Scene.preset("table_4_1"), d, cycles=1, dump_every=0),
     "dump_every"),
    (lambda d: L.write_deck(dem.Scene.preset("table_4_1"), d, cycles=1, samples_per_cycle=0),
     "samples_per_cycle"),
    (lambda d: L.write_deck(dem.Scene.preset("table_4_1"), d, cycles=1, settle_time=-1.0),
     "settle_time"),
    (lambda d: L.write_deck(small_scene(), d, cycles=1, state=L.BedState.from_arrays(
        [[0.005, 0.002]], None, None, [2e-3])), "diameters"),
    (lambda d: L.write_deck(small_scene(), d, cycles=1, state={"positions": [[0.005, 0.002]],
                                                               "colour": 1}), "unknown keys"),
    (lambda d: L.write_deck(dem.Scene.preset("table_4_1"), d, cycles=1, state=L.BedState.from_arrays(
        [[-0.001, 0.002]], None, None, [1e-3])), "periodic box"),
    (lambda d: L.BedState.from_arrays([[0.0, 0.0]], None, None, None), "diameters"),
    (lambda d: L.BedState.from_arrays([[0.0, np.nan]], None, None, [1e-3]), "positions"),
    (lambda d: L.BedState.from_arrays([[0.0, 0.0]], None, None, [-1e-3]), "diameters"),
    (lambda d: L.BedState([[0.0, 0.0], [1.0, 1.0]], None, None, [5e-4, 5e-4], ids=[1, 1]), "ids"),
    (lambda d: L.write_data(d / "x.data", one_particle(), 0.0, (0, 1, 0, 1)), "density"),
    (lambda d: L.write_data(d / "x.data", one_particle(), 2500.0, (1, 0, 0, 1)), "box"),
    (lambda d: L.chunking(dem.Scene(), 0), "samples_per_cycle"),
])
def test_bad_input_names_the_parameter(tmp_path, call, name):
    with pytest.raises(ValueError, match=name):
        call(tmp_path)


def test_wrong_types_and_hoppers_are_refused(tmp_path):
    with pytest.raises(TypeError, match="scene"):
        L.write_deck({"gamma": 2}, tmp_path, cycles=1)
    with pytest.raises(TypeError, match="state"):
        L.write_deck(small_scene(), tmp_path, cycles=1, state=[1, 2, 3])
    with pytest.raises(NotImplementedError, match="hopper"):
        L.write_deck(dem.Scene.preset("table_8_1"), tmp_path, cycles=1)
    with pytest.raises(TypeError, match="deck"):
        L.run("in.dem")
    with pytest.raises(FileNotFoundError, match="deck.json"):
        L.Deck.load(tmp_path / "nowhere")
    (tmp_path / "bad.data").write_text("title\n\n1 atoms\n\nAtoms # atomic\n\n1 1 0 0 0\n")
    with pytest.raises(ValueError, match="sphere"):
        L.read_data(tmp_path / "bad.data")
    (tmp_path / "bad2.data").write_text("title\n\n2 atoms\n\nAtoms # sphere\n\n1 1 1e-3 2500 0 0 0\n")
    with pytest.raises(ValueError, match="2 atoms"):
        L.read_data(tmp_path / "bad2.data")


def test_missing_lammps_is_a_clear_error(tmp_path, monkeypatch):
    deck = L.write_deck(small_scene(), tmp_path, cycles=0.05, state=one_particle(),
                        samples_per_cycle=20)
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.delenv("LAMMPS_BINARY", raising=False)
    assert L.find_lammps() is None
    with pytest.raises(L.LammpsError, match="LAMMPS executable not found.*lmp"):
        L.run(deck)
    with pytest.raises(ValueError, match="np"):
        L.run(deck, np=0)


def test_missing_mpirun_is_a_clear_error(tmp_path, monkeypatch):
    deck = L.write_deck(small_scene(), tmp_path, cycles=0.05, state=one_particle(),
                        samples_per_cycle=20)
    fake = tmp_path / "bin"
    fake.mkdir()
    exe = fake / "lmp"
    exe.write_text("#!/bin/sh\nexit 0\n")
    exe.chmod(0o755)
    monkeypatch.setenv("PATH", str(fake))
    with pytest.raises(L.LammpsError, match="mpirun"):
        L.run(deck, np=2)


# ------------------------------------------------------------------ end to end (LAMMPS present)
@needs_lmp
def test_free_flight_is_the_same_trajectory_in_both_codes(tmp_path):
    """Gravity only, no contact: both velocity-Verlet runs agree to rounding
    (checks units, dt, sampling and the t = 0 alignment)."""
    sc = small_scene(gamma=2.0)
    s0 = one_particle(y=0.004, v=(0.01, 0.3), spin=5.0)
    deck = L.write_deck(sc, tmp_path, cycles=0.5, state=s0, samples_per_cycle=100,
                        dump_every=49)
    r = L.run(deck)
    sim = s0.to_simulation(sc, 100)
    res = sim.run(0.5)
    p, q = r.probes, res.probes
    assert len(p) == len(q)       # dem sums t += dt, LAMMPS takes step * dt: rounding apart
    assert np.allclose(p["time"], q["time"], rtol=1e-12, atol=0)
    assert np.allclose(p["com_height"], q["com_height"], rtol=0, atol=1e-13)
    assert np.allclose(p["floor_y"], q["floor_y"], rtol=0, atol=1e-15)
    assert np.allclose(r.final.positions, sim.positions, rtol=0, atol=1e-13)
    assert np.allclose(r.final.velocities, sim.velocities, rtol=0, atol=1e-12)
    assert r.final.spins[0] == 5.0
    assert (p["floor_normal"] == 0).all() and (q["floor_normal"] == 0).all()
    d = r.dump
    assert list(d["step"]) == list(range(0, deck.n_steps + 1, 49))
    t = d["time"].to_numpy()
    assert np.allclose(d["y"], 0.004 + 0.3 * t - 0.5 * 9.81 * t ** 2, rtol=0, atol=1e-12)
    assert np.allclose(d["x"], 0.005 + 0.01 * t, rtol=0, atol=1e-14)


@needs_lmp
def test_base_phase_matches_dem(tmp_path):
    """A disc resting on a plate at Gamma = 0.6 rides it: its height follows
    y_b = a sin(w t) in both codes (a quarter-cycle slip would show at once)."""
    sc = small_scene(gamma=0.6, mu_pw=0.0)
    w = 2 * math.pi * sc.frequency
    rest = 0.5e-3 - 9.81 * sc.contacts()["kn_pw"] ** -1 * 1.309e-6
    s0 = one_particle(y=rest, v=(0.0, sc.amplitude * w))
    deck = L.write_deck(sc, tmp_path, cycles=1, state=s0, samples_per_cycle=40)
    r = L.run(deck)
    res = s0.to_simulation(sc, 40).run(1)
    for p in (r.probes, res.probes):
        assert np.max(np.abs(p["com_height"] - 0.5e-3)) < 2e-6
    y_l = r.probes["com_height"] + r.probes["floor_y"]
    y_d = res.probes["com_height"] + res.probes["floor_y"]
    assert np.max(np.abs(y_l - y_d)) < 1e-7 * sc.amplitude / 1e-4


@needs_lmp
def test_single_impact_restitution_in_both_codes(tmp_path):
    """A disc dropped on the fixed floor rebounds with e_pw = 0.8 (2.17) in
    both codes, to the time-discretisation error: dem (onset-averaged
    contacts) within 0.5 %, LAMMPS (no averaging) within 2.5 %."""
    out = {}
    for v0 in (0.05, 0.2, 0.5):
        sc = small_scene(gamma=0.0, gravity=0.0)
        s0 = one_particle(y=0.5e-3 + 2e-6, v=(0.0, -v0))
        deck = L.write_deck(sc, tmp_path / str(v0), cycles=0.01, state=s0, samples_per_cycle=980)
        r = L.run(deck)
        sim = s0.to_simulation(sc, 980)
        sim.run(0.01)
        out[v0] = (r.final.velocities[0, 1] / v0, sim.velocities[0, 1] / v0)
    for e_l, e_d in out.values():
        assert e_d == pytest.approx(0.8, rel=5e-3)
        assert e_l == pytest.approx(0.8, rel=2.5e-2)
        assert e_l < e_d      # LAMMPS dissipates a little more (see figures/lammps_crosscheck.py)


@pytest.fixture(scope="module")
def settled_small_bed():
    sc = dem.Scene.preset("table_4_1", gamma=0.0, integrator="verlet", settle_time=0.15)
    sim = dem.Simulation(sc, 20)
    sim.settle()
    return sc.replace(settle_time=0.0), L.BedState.from_simulation(sim)


@needs_lmp
def test_resting_bed_floor_force_is_its_weight(tmp_path, settled_small_bed):
    """A settled bed of 100 discs (Table 4.1, periodic) at rest: the floor
    carries the weight in LAMMPS as in dem (to 1e-4; measured ~1e-6)."""
    sc0, s0 = settled_small_bed
    deck = L.write_deck(sc0, tmp_path, cycles=2, state=s0, samples_per_cycle=20)
    r = L.run(deck)
    res = s0.to_simulation(sc0, 20).run(2)
    late_l = r.probes[r.probes["cycle"] > 0.5]
    late_d = res.probes[res.probes["cycle"] > 0.5]
    assert late_l["floor_normal"].mean() == pytest.approx(deck.weight, rel=1e-4)
    assert late_d["floor_normal"].mean() == pytest.approx(deck.weight, rel=1e-4)
    assert r.particle_steps_per_second > 0 and r.ranks == 1


@needs_lmp
@pytest.mark.skipif(shutil.which("mpirun") is None, reason="mpirun not on the PATH")
def test_mpi_run_on_two_ranks(tmp_path, settled_small_bed):
    sc0, s0 = settled_small_bed
    deck = L.write_deck(sc0, tmp_path, cycles=1, state=s0, samples_per_cycle=20)
    r = L.run(deck, np=2)
    assert r.ranks == 2 and "2 procs" in r.log
    late = r.probes[r.probes["cycle"] > 0.5]
    assert late["floor_normal"].mean() == pytest.approx(deck.weight, rel=1e-4)


def _stuck_disc(tmp_path):
    """A disc set rolling on the floor with mu = 10 sticks at once; returns the
    x-velocity oscillation about the rolling velocity in both codes over 1 ms."""
    sc = small_scene(gamma=0.0, mu_pw=10.0, ks_ratio_pw=0.1)
    m = dem.particle_mass(1e-3, 2500.0)
    s0 = one_particle(y=0.5e-3 - m * 9.81 / sc.contacts()["kn_pw"], v=(0.01, 0.0))
    deck = L.write_deck(sc, tmp_path, cycles=0.02, state=s0, samples_per_cycle=9800,
                        dump_every=2)
    d = L.run(deck).dump
    rows = []
    s0.to_simulation(sc, 9800).run(0.02, observers=[
        lambda s: rows.append((s.time, s.velocities[0, 0]))])
    t_d, v_d = np.array(rows).T

    def amplitudes(t, v):
        x = v - 5.0 / 7.0 * 0.01
        return np.array([0.5 * np.ptp(x[(t >= a) & (t < a + 1e-4)]) for a in (1e-4, 8.5e-4)])
    return amplitudes(d["time"].to_numpy()[1:], d["vx"].to_numpy()[1:]), amplitudes(t_d, v_d)


@needs_lmp
def test_stuck_tangential_spring_keeps_oscillating_in_lammps(tmp_path):
    """The thesis's tangential spring (2.6-2.7) has no dashpot: LAMMPS keeps a
    stuck contact's oscillation (amplitude after 0.75 ms within 5 %)."""
    lmp, _ = _stuck_disc(tmp_path)
    assert lmp[1] == pytest.approx(lmp[0], rel=0.05)


@needs_lmp
def test_stuck_tangential_spring_in_dem_is_undamped_like_lammps(tmp_path):
    """dem integrates the spring (2.7) with mid-step velocities: no numerical dashpot,
    the same late amplitude as LAMMPS (within 5 %)."""
    lmp, dm = _stuck_disc(tmp_path)
    assert dm[1] == pytest.approx(lmp[1], rel=0.05)


@needs_lmp
@pytest.mark.parametrize("gamma, gamma_h, frame", [(0.0, 0.5, "lab"), (0.6, 0.4, "container"),
                                                   (0.6, 0.0, "container")])
def test_horizontal_and_two_axis_drives_match_dem(tmp_path, gamma, gamma_h, frame):
    """A disc riding a plate that moves sideways (wiggle x) or both ways (the
    container frame's inertial force): same lab-frame motion in both codes."""
    sc = small_scene(gamma=gamma, gamma_h=gamma_h, mu_pw=0.5)
    w = 2 * math.pi * sc.frequency
    m = dem.particle_mass(1e-3, 2500.0)
    s0 = one_particle(y=0.5e-3 - m * 9.81 / sc.contacts()["kn_pw"],
                      v=(sc.amplitude_h * w, sc.amplitude * w))
    deck = L.write_deck(sc, tmp_path, cycles=1, state=s0, samples_per_cycle=40, frame=frame,
                        dump_every=245)
    assert deck.frame == frame
    r = L.run(deck)
    sim = s0.to_simulation(sc, 40)
    res = sim.run(1)
    p, q = r.probes, res.probes
    weight = m * 9.81
    assert np.allclose(p["floor_normal"], q["floor_normal"], rtol=0, atol=0.02 * weight)
    assert np.allclose(p["com_height"], q["com_height"], rtol=0, atol=1e-8)
    assert np.allclose(p["kinetic_energy"], q["kinetic_energy"], rtol=1e-3, atol=1e-12)
    assert np.allclose(r.final.positions, sim.positions, rtol=0, atol=1e-8)
    assert np.allclose(r.final.velocities, sim.velocities, rtol=0, atol=1e-5)
    # dumps are turned into the lab frame as the final state is
    last = r.dump[r.dump["step"] == deck.n_steps]
    assert np.array_equal(last[["x", "y"]].to_numpy(), r.final.positions)
    assert np.allclose(last[["vx", "vy"]].to_numpy(), r.final.velocities, rtol=1e-12, atol=0)


@needs_lmp
@pytest.mark.slow
def test_lammps_settles_the_seeded_grid(tmp_path):
    """state=None: LAMMPS settles dem's seeded grid with the walls at rest,
    then vibrates; at Gamma = 0.5 the bed rides the plate and the floor carries
    its weight on average (the plate's acceleration averages out)."""
    sc = dem.Scene.preset("table_4_1", gamma=0.5, settle_time=0.15, integrator="verlet")
    deck = L.write_deck(sc, tmp_path, cycles=2, samples_per_cycle=20)
    assert deck.settle_steps > 0
    p = L.run(deck).probes
    late = p[p["cycle"] > 1]
    assert late["floor_normal"].mean() == pytest.approx(deck.weight, rel=0.02)
    assert late["floor_normal"].min() > 0.3 * deck.weight      # never leaves (Gamma < 1)
    assert (late["com_height"] < 6 * sc.d_max).all()


def test_write_snapshot_data_from_a_snapshot_file(tmp_path):
    """Issue 27.6 / the new-user trial: a LAMMPS data file from a snapshot
    (write_data with export.read_snapshot's BedState raised AttributeError)."""
    n = 5
    pos = np.column_stack([np.linspace(0.001, 0.009, n), np.full(n, 0.002)])
    r = np.full(n, 5e-4)
    snap = dict(t=0.1, pos=pos, vel=np.ones((n, 2)) * 0.01, omega=np.arange(n, dtype=float),
                radius=r, mass=2500.0 * 4 / 3 * np.pi * r ** 3, floor_y=0.0, width=0.01,
                periodic=True)
    np.savez(tmp_path / "s.npz", **snap)
    out = dem.lammps.write_snapshot_data(tmp_path / "s.data", tmp_path / "s.npz")
    back = dem.lammps.read_data(out)
    assert np.array_equal(back.positions, pos) and np.array_equal(back.spins, snap["omega"])
    assert np.allclose(back.density, 2500.0, rtol=1e-12)
    text = out.read_text()
    assert "0 0.01 xlo xhi" in text or "0.0 0.01 xlo xhi" in text      # the periodic box
    with pytest.raises(ValueError, match="different densities"):
        dem.lammps.write_snapshot_data(tmp_path / "x.data",
                                       dict(snap, mass=snap["mass"] * np.arange(1, n + 1)))
    with pytest.raises(TypeError, match="scene"):
        dem.lammps.write_snapshot_data(tmp_path / "x.data", tmp_path / "s.npz", scene="bed.toml")
