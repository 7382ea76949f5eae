"""dem.export: snapshots read defensively, and written as extended XYZ, legacy
VTK and LAMMPS dumps that parse back to exactly the stored values."""
import numpy as np
import pytest

import dem
from dem.io.export import export, read_snapshot, write_lammps_dump, write_vtk, write_xyz


def synthetic(n=7, seed=3, **extra):
    rng = np.random.default_rng(seed)
    snap = {"t": np.float64(0.0123456789012345), "pos": rng.uniform(0, 0.01, (n, 2)),
            "vel": rng.normal(0, 0.1, (n, 2)), "omega": rng.normal(0, 50, n),
            "radius": rng.uniform(4.5e-4, 5.5e-4, n), "mass": rng.uniform(1e-6, 2e-6, n),
            "floor_y": np.float64(-3.3e-4)}
    snap.update(extra)
    return snap


def test_read_snapshot_npz_and_defaults(tmp_path):
    s = synthetic()
    np.savez(tmp_path / "s.npz", **s)
    bed = read_snapshot(tmp_path / "s.npz")
    assert bed.n == 7
    assert np.array_equal(bed.positions, s["pos"]) and np.array_equal(bed.spins, s["omega"])
    assert bed.time == float(s["t"])
    assert np.array_equal(bed.base_offset, [0.0, -3.3e-4]) and bed.floor_y == -3.3e-4
    assert bed.walls is None and bed.periodic is None and bed.width is None
    # a scene fills walls, width, periodicity, phase and cycle
    sc = dem.Scene(n_particles=7, width=0.012, frequency=20.0)
    bed = read_snapshot(s, scene=sc)
    assert bed.walls.names == ["floor", "left", "right"] and bed.width == 0.012
    assert bed.periodic is False
    assert bed.cycle == pytest.approx(float(s["t"]) * 20)
    assert bed.phase == pytest.approx((2 * np.pi * 20 * float(s["t"])) % (2 * np.pi))


def test_read_snapshot_walls_and_extra_keys_from_the_file():
    s = synthetic(wall_a=np.array([[0.0, 0.0]]), wall_b=np.array([[0.02, 0.0]]),
                  wall_kind=np.array([1]), wall_names=np.array(["floor"]),
                  base_offset=np.array([1e-4, -2e-4]), phase=np.float64(1.5), cycle=np.float64(3.25),
                  step=np.int64(1234), temperature_field=np.arange(3.0))
    bed = read_snapshot(s)
    assert bed.walls.names == ["floor"] and bed.walls.kind[0] == 1
    assert bed.periodic is True            # an infinite floor line: periodic bed
    assert np.array_equal(bed.base_offset, [1e-4, -2e-4]) and bed.floor_y == -2e-4
    assert (bed.phase, bed.cycle, bed.step) == (1.5, 3.25, 1234)
    assert np.array_equal(bed.extra["temperature_field"], np.arange(3.0))


def test_read_snapshot_of_a_simulation_matches_its_snapshot_file(tmp_path):
    sc = dem.Scene(n_particles=12, width=0.008, settle_time=0.0, gamma=2.0)
    sim = dem.Simulation(sc)
    path = sim.snapshot(tmp_path / "snap.npz")
    a, b = read_snapshot(sim), read_snapshot(path, scene=sc)
    for k in ("positions", "velocities", "spins", "radii", "masses", "base_offset"):
        assert np.array_equal(getattr(a, k), getattr(b, k)), k
    assert a.walls.names == b.walls.names and np.array_equal(a.walls.b, b.walls.b)


@pytest.mark.parametrize("bad, word", [
    (lambda s: s.pop("pos"), "'pos'"),
    (lambda s: s.__setitem__("vel", np.zeros((3, 2))), "'vel'"),
    (lambda s: s.__setitem__("pos", np.zeros(7)), "'pos'"),
    (lambda s: s.pop("radius"), "'radius'"),
])
def test_read_snapshot_names_the_bad_key(bad, word):
    s = synthetic()
    bad(s)
    with pytest.raises(ValueError, match=word):
        read_snapshot(s)


def test_read_snapshot_bad_sources(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.npz"):
        read_snapshot(tmp_path / "nope.npz")
    (tmp_path / "junk.npz").write_text("not a zip")
    with pytest.raises(ValueError, match="junk.npz"):
        read_snapshot(tmp_path / "junk.npz")
    with pytest.raises(TypeError, match="source"):
        read_snapshot(42)
    with pytest.raises(TypeError, match="scene"):
        read_snapshot(synthetic(), scene="table_2_3")


def test_xyz_round_trip_is_exact(tmp_path):
    s = synthetic()
    sc = dem.Scene(n_particles=7, width=0.012, lateral="periodic")
    p = write_xyz(s, tmp_path / "bed.xyz", scene=sc)
    lines = p.read_text().splitlines()
    assert int(lines[0]) == 7 and len(lines) == 9
    head = lines[1]
    assert "Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1:spin:R:1" in head
    assert f"Time={float(s['t'])!r}" in head and 'pbc="T F F"' in head and "Lattice=" in head
    rows = np.array([[float(x) for x in ln.split()[1:]] for ln in lines[2:]])
    assert all(ln.split()[0] == "X" for ln in lines[2:])
    assert np.array_equal(rows[:, 0:2], s["pos"]) and np.all(rows[:, 2] == 0)
    assert np.array_equal(rows[:, 3:5], s["vel"]) and np.all(rows[:, 5] == 0)
    assert np.array_equal(rows[:, 6], s["radius"]) and np.array_equal(rows[:, 7], s["mass"])
    assert np.array_equal(rows[:, 8], s["omega"])


def _vtk_sections(text):
    tok = text.split("\n")
    out, i = {}, 0
    while i < len(tok):
        ln = tok[i]
        if ln.startswith("POINTS"):
            n = int(ln.split()[1])
            out["points"] = np.array([[float(x) for x in r.split()] for r in tok[i + 1:i + 1 + n]])
            i += n
        elif ln.startswith("VERTICES"):
            n = int(ln.split()[1])
            assert int(ln.split()[2]) == 2 * n
            out["vertices"] = [tuple(int(x) for x in r.split()) for r in tok[i + 1:i + 1 + n]]
            i += n
        elif ln.startswith("SCALARS"):
            name = ln.split()[1]
            assert tok[i + 1] == "LOOKUP_TABLE default"
            n = out["n"]
            out[name] = np.array([float(x) for x in tok[i + 2:i + 2 + n]])
            i += n + 1
        elif ln.startswith("VECTORS"):
            n = out["n"]
            out[ln.split()[1]] = np.array([[float(x) for x in r.split()] for r in tok[i + 1:i + 1 + n]])
            i += n
        elif ln.startswith("POINT_DATA"):
            out["n"] = int(ln.split()[1])
        elif ln.startswith("FIELD PointArrays"):
            for _ in range(int(ln.split()[2])):
                i += 1
                name, comps, n, _type = tok[i].split()
                assert comps == "1" and int(n) == out["n"]
                out[name] = np.array([float(x) for x in tok[i + 1:i + 1 + out["n"]]])
                i += out["n"]
        elif ln.startswith("TIME"):
            out["time"] = float(tok[i + 1])
        i += 1
    return out


def test_vtk_round_trip_is_exact(tmp_path):
    s = synthetic()
    p = write_vtk(s, tmp_path / "bed.vtk")
    text = p.read_text()
    assert text.startswith("# vtk DataFile Version 3.0\n") and "\nASCII\nDATASET POLYDATA\n" in text
    v = _vtk_sections(text)
    assert v["n"] == 7 and v["vertices"] == [(1, i) for i in range(7)]
    assert np.array_equal(v["points"][:, :2], s["pos"]) and np.all(v["points"][:, 2] == 0)
    assert np.array_equal(v["radius"], s["radius"]) and np.array_equal(v["diameter"], 2 * s["radius"])
    assert np.array_equal(v["mass"], s["mass"]) and np.array_equal(v["spin"], s["omega"])
    assert np.array_equal(v["velocity"][:, :2], s["vel"])
    assert v["time"] == float(s["t"])


def test_vtk_reads_in_vtk_itself_if_installed(tmp_path):
    """VTK's own legacy reader (the one ParaView uses) sees every array."""
    vtk = pytest.importorskip("vtk")
    from vtk.util.numpy_support import vtk_to_numpy
    s = synthetic()
    r = vtk.vtkPolyDataReader()
    r.SetFileName(str(write_vtk(s, tmp_path / "bed.vtk")))
    r.Update()
    assert r.IsFilePolyData()
    pd = r.GetOutput()
    assert pd.GetNumberOfPoints() == 7 and pd.GetNumberOfVerts() == 7
    assert np.array_equal(vtk_to_numpy(pd.GetPoints().GetData())[:, :2], s["pos"])
    arr = {pd.GetPointData().GetArrayName(i): vtk_to_numpy(pd.GetPointData().GetArray(i))
           for i in range(pd.GetPointData().GetNumberOfArrays())}
    assert np.array_equal(arr["radius"], s["radius"]) and np.array_equal(arr["spin"], s["omega"])
    assert np.array_equal(arr["mass"], s["mass"]) and np.array_equal(arr["velocity"][:, :2], s["vel"])
    assert vtk_to_numpy(pd.GetFieldData().GetArray("TIME"))[0] == float(s["t"])


def test_lammps_dump_round_trip_is_exact(tmp_path):
    s = synthetic(step=np.int64(4321))
    sc = dem.Scene(n_particles=7, width=0.012)
    p = write_lammps_dump(s, tmp_path / "bed.dump", scene=sc)
    lines = p.read_text().splitlines()
    assert lines[0] == "ITEM: TIMESTEP" and lines[1] == "4321"
    assert lines[2] == "ITEM: NUMBER OF ATOMS" and lines[3] == "7"
    assert lines[4] == "ITEM: BOX BOUNDS ff ff pp"
    (xlo, xhi), (ylo, yhi), (zlo, zhi) = [tuple(map(float, ln.split())) for ln in lines[5:8]]
    cols = lines[8].split()[2:]
    assert cols[:9] == ["id", "type", "x", "y", "z", "vx", "vy", "vz", "radius"]
    data = np.array([[float(x) for x in ln.split()] for ln in lines[9:]])
    assert data.shape == (7, len(cols))
    c = {name: data[:, k] for k, name in enumerate(cols)}
    assert np.array_equal(c["id"], np.arange(1, 8)) and np.all(c["type"] == 1)
    assert np.array_equal(c["x"], s["pos"][:, 0]) and np.array_equal(c["y"], s["pos"][:, 1])
    assert np.array_equal(c["vx"], s["vel"][:, 0]) and np.array_equal(c["vy"], s["vel"][:, 1])
    assert np.array_equal(c["radius"], s["radius"]) and np.array_equal(c["omegaz"], s["omega"])
    assert np.array_equal(c["mass"], s["mass"])
    # the box holds the container and every disc
    assert xlo <= 0.0 and xhi >= 0.012 and ylo <= -3.3e-4
    assert np.all(c["x"] - c["radius"] >= xlo) and np.all(c["y"] + c["radius"] <= yhi)
    assert zlo < 0 < zhi
    # periodic scenes: x boundary pp; explicit timestep
    p = write_lammps_dump(s, tmp_path / "b2.dump", scene=sc.replace(lateral="periodic"),
                          timestep=7)
    lines = p.read_text().splitlines()
    assert lines[1] == "7" and lines[4] == "ITEM: BOX BOUNDS pp ff pp"
    with pytest.raises(ValueError, match="timestep"):
        write_lammps_dump(s, tmp_path / "b3.dump", timestep=-1)


def test_export_picks_the_format_and_names_bad_ones(tmp_path):
    s = synthetic()
    assert export(s, tmp_path / "a.vtk").read_text().startswith("# vtk")
    assert export(s, tmp_path / "a.dump").read_text().startswith("ITEM: TIMESTEP")
    assert export(s, tmp_path / "a.extxyz").read_text().startswith("7\n")
    with pytest.raises(ValueError, match="format"):
        export(s, tmp_path / "a.txt")
    with pytest.raises(ValueError, match="format"):
        export(s, tmp_path / "a.vtk", "pdb")


def test_xyz_reads_in_ase_if_installed(tmp_path):
    ase_io = pytest.importorskip("ase.io")
    s = synthetic()
    a = ase_io.read(write_xyz(s, tmp_path / "bed.xyz", scene=dem.Scene(n_particles=7, width=0.012)))
    assert len(a) == 7 and list(a.pbc) == [False, False, False]
    assert np.array_equal(a.positions[:, :2], s["pos"])
    assert np.array_equal(a.arrays["radius"], s["radius"]) and np.array_equal(a.arrays["spin"], s["omega"])
    assert a.info["Time"] == float(s["t"])
