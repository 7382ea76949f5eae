"""dem.export on a wedge hopper (issue 11): the walls and the container width
are the hopper's (not the box of W_e = the exit width that the writers used
to give: an XYZ lattice 4 mm wide around a 44 mm hopper, and box walls from a
hopper scene), from a live simulation, its snapshot file, or bare arrays with
the scene."""
from __future__ import annotations

import re

import numpy as np
import pytest

import dem
import scenes  # tests/scenes.py (on the path by conftest)
from dem import hopper as H
from dem.io.export import container_width, read_snapshot, scene_walls, write_lammps_dump, write_xyz


def tiny(**kw):
    return scenes.hopper_bed(**kw)


@pytest.mark.parametrize("closed", [False, True])
def test_scene_walls_and_width_of_a_hopper_are_the_simulations(closed):
    sc = tiny(exit_closed=closed)
    sim = dem.Simulation(sc, threads=1)
    w = scene_walls(sc)
    assert w.names == sim.walls.names == (["left", "right", "exit"] if closed else ["left", "right"])
    np.testing.assert_array_equal(w.a, sim.walls.a)
    np.testing.assert_array_equal(w.b, sim.walls.b)
    assert container_width(sc) == pytest.approx(H.hopper_width(sc), rel=1e-14)
    assert container_width(sc) > 10 * sc.width          # the tops, far wider than the exit
    box = dem.Scene(n_particles=30, width=10e-3)
    assert container_width(box) == box.width and scene_walls(box).names == ["floor", "left", "right"]


def test_every_source_of_a_hopper_bed_gives_its_walls_and_width(tmp_path):
    sc = tiny()
    sim = dem.Simulation(sc, threads=1)
    snap = sim.snapshot(tmp_path / "s.npz")
    with np.load(snap) as z:
        bare = {k: z[k] for k in z.files if not k.startswith("wall") and k != "width"}
    W = H.hopper_width(sc)
    for bed in (read_snapshot(sim), read_snapshot(snap), read_snapshot(bare, scene=sc)):
        assert bed.width == pytest.approx(W, rel=1e-14)
        assert bed.walls.names == ["left", "right"]
        np.testing.assert_array_equal(bed.walls.b, sim.walls.b)
        assert bed.periodic is False


def test_xyz_and_lammps_boxes_span_the_hopper(tmp_path):
    sc = tiny(gamma=2.0)
    sim = dem.Simulation(sc, threads=1)
    sim.step(50)                                   # the base has moved
    W = H.hopper_width(sc)
    head = write_xyz(sim, tmp_path / "b.xyz").read_text().splitlines()[1]
    lattice = [float(x) for x in re.search(r'Lattice="([^"]+)"', head).group(1).split()]
    assert lattice[0] == pytest.approx(W, rel=1e-14)
    lines = write_lammps_dump(sim, tmp_path / "b.dump").read_text().splitlines()
    xlo, xhi = (float(x) for x in lines[5].split())
    x0 = float(sim.base_offset[0])
    assert xlo <= x0 and xhi >= x0 + W * (1 - 1e-14)
    assert sim.positions[:, 0].min() > xlo and sim.positions[:, 0].max() < xhi
