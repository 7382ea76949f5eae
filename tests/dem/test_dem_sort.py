"""Spatial sorting of the engine's rows (``Simulation(sort_every=...)``,
:func:`dem._engine.neighbors.spatial_order`, :func:`dem._engine.neighbors.permute`): a sort
moves the state without changing it, the public arrays stay in the user's
order, a sorted run follows the unsorted one to rounding, and it is bitwise
reproducible, across checkpoint/resume too."""
from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import dem
import scenes  # tests/scenes.py (on the path by conftest)
from dem._engine import neighbors
from dem._engine.jit import python_entry


def _scene(preset="table_2_3", **kw):
    return scenes.deep_bed(preset, **kw)


def _shuffled(sim, seed=0):
    """The same bed with its particles numbered at random (a fully mixed bed)."""
    order = np.random.default_rng(seed).permutation(sim.scene.n_particles)
    out = dem.Simulation.from_state(sim.scene, (sim.positions - sim.base_offset)[order],
                                    sim.velocities[order], sim.spins[order],
                                    2 * sim.radii[order], samples_per_cycle=10,
                                    threads=sim.threads, sort_every=sim.sort_every)
    return out, order


def _pair_springs(sim):
    """Tangential spring of every listed pair, keyed by the user's particle ids."""
    nb, o = sim.neighbours, sim.engine_order
    rows = np.repeat(np.arange(o.size), np.diff(nb.start))
    return {(min(o[i], o[j]), max(o[i], o[j])): h for i, j, h in zip(rows, nb.partner, nb.hist)}


def _user(sim, engine_array):
    return engine_array[np.argsort(sim.engine_order)]


@pytest.mark.parametrize("preset, integrator", [("table_2_3", "leapfrog"),
                                                ("table_2_3", "verlet"),
                                                ("table_6_1", "leapfrog")])
def test_a_sort_moves_the_state_without_changing_it(preset, integrator):
    sim = dem.Simulation(_scene(preset, integrator=integrator), samples_per_cycle=10, threads=2)
    sim.run(0.5, progress=False)
    before = {k: getattr(sim, k).copy() for k in ("positions", "velocities", "spins", "radii",
                                                  "masses", "inertias")}
    springs = _pair_springs(sim)
    assert any(v != 0.0 for v in springs.values()) == sim.scene.frictional
    wall_hist = _user(sim, sim.neighbours.wall_hist).copy()
    touch = _user(sim, sim.neighbours.wall_touch).copy()
    kept_force = _user(sim, sim.forces.force[0]).copy()     # Verlet's F_{n+1}
    built = _user(sim, sim.neighbours.pos_built).copy()
    sim.sort()
    assert not np.array_equal(sim.engine_order, np.arange(sim.scene.n_particles))
    for k, v in before.items():
        assert np.array_equal(getattr(sim, k), v), k
    assert _pair_springs(sim) == springs
    assert np.array_equal(_user(sim, sim.neighbours.wall_hist), wall_hist)
    assert np.array_equal(_user(sim, sim.neighbours.wall_touch), touch)
    assert np.array_equal(_user(sim, sim.forces.force[0]), kept_force)
    assert np.array_equal(_user(sim, sim.neighbours.pos_built), built)
    # the renumbered list is a valid half list: partners above their row, sorted
    nb = sim.neighbours
    rows = np.repeat(np.arange(sim.scene.n_particles), np.diff(nb.start))
    assert np.all(nb.partner > rows)
    for i in range(sim.scene.n_particles):
        assert np.all(np.diff(nb.partner[nb.start[i]:nb.start[i + 1]]) > 0)


def test_spatial_order_puts_touching_particles_close_in_the_arrays():
    sim = dem.Simulation(_scene(n_particles=600, width=0.04), samples_per_cycle=10, threads=1)
    sim.settle()
    mixed, _ = _shuffled(sim)

    def spread(s):
        nb = s.neighbours
        rows = np.repeat(np.arange(s.scene.n_particles), np.diff(nb.start))
        return np.median(nb.partner - rows)

    shuffled_spread = spread(mixed)
    mixed.sort()
    per_line = sim.scene.width / sim.scene.d_mean        # discs across the bed
    assert spread(mixed) < min(0.2 * shuffled_spread, 1.5 * per_line)
    # contiguous index ranges are now strips across the long side: a 2-chunk
    # split of the sorted bed shares few particles
    two = python_entry(neighbors.split_work)(
        mixed.neighbours.start, mixed.neighbours.partner, mixed.neighbours.wstart, 2,
        mixed.particles.pos, mixed.model.periodic, mixed.model.box_w)
    assert two[3].size < 0.1 * sim.scene.n_particles


def test_spatial_order_runs_strip_by_strip_and_line_by_line():
    """Synthetic: a 40 x 4 grid of unit cells, numbered backwards. One strip:
    the lines bottom-up, each left to right. Two strips: the left half first."""
    x, y = np.meshgrid(np.arange(40) + 0.5, np.arange(4) + 0.5)
    pos = np.stack([x.ravel(), y.ravel()], axis=1)[::-1]
    got = pos[neighbors.spatial_order(pos, 1.0, False, 0.0)]
    for line in range(4):
        assert np.all(got[40 * line:40 * (line + 1), 1] == line + 0.5)
        assert np.array_equal(got[40 * line:40 * (line + 1), 0], np.arange(40) + 0.5)
    two = pos[neighbors.spatial_order(pos, 1.0, False, 0.0, strips=2)]
    assert np.all(two[:80, 0] < 20) and np.all(two[80:, 0] > 20)
    assert np.array_equal(two[:20, 0], np.arange(20) + 0.5) and np.all(two[:20, 1] == 0.5)
    # periodic: the strips split the period, not the occupied extent
    per = pos[neighbors.spatial_order(pos, 1.0, True, 80.0, strips=2)]
    assert np.array_equal(per[:, 0], got[:, 0]) and np.array_equal(per[:, 1], got[:, 1])
    # a tall bed: strips along y (bands), lines still horizontal
    tall = pos[:, ::-1]
    t2 = tall[neighbors.spatial_order(tall, 1.0, False, 0.0, strips=2)]
    assert np.all(t2[:80, 1] < 20) and np.array_equal(t2[:4, 0], np.arange(4) + 0.5)


def test_a_sorted_run_follows_the_unsorted_one_to_rounding():
    sc = _scene()
    plain = dem.Simulation(sc, samples_per_cycle=10, threads=2)
    sorted_ = dem.Simulation(sc, samples_per_cycle=10, threads=2, sort_every=5)
    for s in (plain, sorted_):
        s.settle()
        s.step(40)
    assert sorted_._order is not None
    assert np.abs(sorted_.positions - plain.positions).max() < 1e-12 * np.abs(plain.positions).max()
    assert np.abs(sorted_.velocities - plain.velocities).max() < 1e-9


def test_sorting_is_bitwise_reproducible_and_resumes_bit_for_bit(tmp_path):
    sc = _scene(integrator="verlet", n_particles=200)
    every = 2 * dem.Simulation(sc, samples_per_cycle=10).steps_per_sample   # the 3rd sample
    full = dem.Simulation(sc, samples_per_cycle=10, threads=2, sort_every=every)  # is mid-way
    full.run(0.6, progress=False)
    again = dem.Simulation(sc, samples_per_cycle=10, threads=2, sort_every=every)
    again.run(0.6, progress=False)
    assert np.array_equal(full.positions, again.positions)
    ck = tmp_path / "ck.npz"
    s1 = dem.Simulation(sc, samples_per_cycle=10, threads=2, sort_every=every)
    s1.run(0.6, observers=[dem.Checkpoint(ck, every=0.1, final=False)], stop_after_samples=3,
           progress=False)
    assert s1._order is not None and s1._sort_clock > 0
    s2 = dem.Simulation.resume(ck, sc, samples_per_cycle=10)
    assert s2.sort_every == every and np.array_equal(s2.engine_order, s1.engine_order)
    s2.run(0.6, progress=False)
    assert np.array_equal(full.positions, s2.positions)
    assert np.array_equal(full.velocities, s2.velocities)
    assert np.array_equal(full.spins, s2.spins)


def test_public_arrays_relocate_and_snapshots_stay_in_the_users_order(tmp_path):
    sim = dem.Simulation(_scene(), samples_per_cycle=10, threads=1)
    sim.settle()
    mixed, order = _shuffled(sim)
    radii = mixed.radii.copy()
    mixed.sort()
    assert np.array_equal(mixed.radii, radii)           # particle k keeps its radius
    assert np.array_equal(mixed.radii, sim.radii[order])
    assert not mixed.radii.flags.writeable
    # relocate particle 7 (a user index) to an empty spot above the bed
    top = float(mixed.positions[:, 1].max()) + 5 * mixed.scene.d_max
    target = np.array([[0.5 * mixed.scene.width, top]])
    mixed.relocate([7], target)
    assert np.array_equal(mixed.positions[7], target[0])
    assert np.array_equal(mixed.pos[mixed._rank[7]], target[0])
    snap = np.load(mixed.snapshot(tmp_path / "s.npz"))
    assert np.array_equal(snap["pos"], mixed.positions)
    assert np.array_equal(snap["radius"], mixed.radii)
    # set_state takes the user's order and puts the engine rows back in it
    mixed.set_state(velocities=np.zeros((mixed.scene.n_particles, 2)))
    assert mixed._order is None and np.array_equal(mixed.radii, radii)


def test_a_mixed_bed_sorted_runs_like_an_ordered_one():
    """Physics does not depend on the numbering: the shuffled bed, sorted
    or not, keeps the ordered bed's contact count and centre of mass."""
    sim = dem.Simulation(_scene(), samples_per_cycle=10, threads=1)
    sim.settle()
    a, _ = _shuffled(sim)
    b, _ = _shuffled(sim)
    b.sort()
    for s in (a, b):
        s.step(30)
    assert a.contact_count == b.contact_count
    assert np.isclose(a.positions[:, 1].mean(), b.positions[:, 1].mean(), rtol=1e-12)


def test_sort_every_is_checked():
    sc = _scene()
    for bad in (-1, 1.5, "10", True):
        with pytest.raises(ValueError, match="sort_every"):
            dem.Simulation(sc, sort_every=bad)


def _brute_pairs(pos, radius, skin, periodic, box_w):
    n = pos.shape[0]
    rows = []
    for i in range(n):
        dx = pos[i + 1:, 0] - pos[i, 0]
        if periodic:
            dx = dx - box_w * np.round(dx / box_w)
        dy = pos[i + 1:, 1] - pos[i, 1]
        cut = radius[i] + radius[i + 1:] + skin
        rows.append(np.flatnonzero(dx * dx + dy * dy < cut * cut) + i + 1)
    start = np.concatenate([[0], np.cumsum([r.size for r in rows])])
    return start, np.concatenate(rows) if rows else np.zeros(0, np.int64)


@settings(max_examples=60, deadline=None)
@given(n=st.integers(1, 80), width_d=st.floats(1.2, 30.0), periodic=st.booleans(),
       seed=st.integers(0, 2**31 - 1))
def test_pair_list_is_every_pair_within_reach_sorted(n, width_d, periodic, seed):
    """The cell-list build against the O(N^2) definition, including periodic
    boxes one or two cells wide and positions outside the period."""
    rng = np.random.default_rng(seed)
    d = 1e-3
    box_w = width_d * d
    pos = np.column_stack([rng.uniform(-0.2 * box_w, 1.2 * box_w, n),
                           rng.uniform(0.0, 8 * d, n)])
    radius = rng.uniform(0.4 * d, 0.6 * d, n)
    skin = 0.3 * d
    if periodic and box_w < 2 * (2 * radius.max() + skin):
        return          # narrower than two reaches: a pair would touch through two images
    start, partner = neighbors.build_pairs(pos, radius, skin, periodic, box_w)
    ref_start, ref_partner = _brute_pairs(pos, radius, skin, periodic, box_w)
    assert np.array_equal(start, ref_start)
    assert np.array_equal(partner, ref_partner)


def test_a_sorted_three_chunk_frictionless_run_resumes_bit_for_bit(tmp_path):
    """Three strips (an odd count), the frictionless kernel, leap-frog."""
    sc = _scene("table_6_1", n_particles=240)
    every = dem.Simulation(sc, samples_per_cycle=10).steps_per_sample
    full = dem.Simulation(sc, samples_per_cycle=10, threads=3, sort_every=every)
    full.run(0.5, progress=False)
    assert full.neighbours.chunks.size == 4 and full._order is not None
    ck = tmp_path / "ck3.npz"
    part = dem.Simulation(sc, samples_per_cycle=10, threads=3, sort_every=every)
    part.run(0.5, observers=[dem.Checkpoint(ck, every=0.1, final=False)], stop_after_samples=2,
             progress=False)
    again = dem.Simulation.resume(ck, sc, samples_per_cycle=10)
    again.run(0.5, progress=False)
    assert np.array_equal(full.positions, again.positions)
    assert np.array_equal(full.velocities, again.velocities)
