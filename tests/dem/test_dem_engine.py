"""The engine itself: trajectory hashes against the reference (the refactor
check), thread-count reproducibility, checkpoint/resume across threads, the
frictionless specialisation, the one contact routine's lever arms, and the
public state."""
from __future__ import annotations

import json
import pathlib
import sys

import numba
import numpy as np
import pytest

import dem

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))   # tests/trajectory_hashes.py
import trajectory_hashes  # noqa: E402


def _ref():
    return json.loads(trajectory_hashes.REFERENCE.read_text())


@pytest.mark.parametrize("name, threads", [
    ("table_2_3_leapfrog", 1), ("table_2_3_verlet", 1), ("table_4_1", 1), ("table_6_1", 1),
    ("table_5_1", 1), ("table_2_3_verlet", 2), ("table_6_1", 3)])
def test_trajectory_hash_unchanged(name, threads):
    """Bitwise-identical trajectories with 1 force chunk (the serial engine) and with
    2 and 3 chunks, each run on one OS thread."""
    ref = _ref()
    if ref.get("_numba") != numba.__version__:
        pytest.skip(f"reference hashes were written with numba {ref.get('_numba')}, "
                    f"this is {numba.__version__} (bitwise identity is per compiler)")
    old = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        got = trajectory_hashes.trajectory_hash(name, threads=threads)
        assert got == ref[trajectory_hashes.key(name, threads)]
    finally:
        numba.set_num_threads(old)


def _bed(threads, cycles=0.3, **kw):
    sc = dem.Scene.preset("table_2_3", n_particles=300, width=0.02, settle_time=0.02, **kw)
    sim = dem.Simulation(sc, samples_per_cycle=10, threads=threads)
    sim.run(cycles, progress=False)
    return sim


def test_fixed_thread_count_is_bitwise_reproducible():
    a, b = _bed(2), _bed(2)
    assert np.array_equal(a.positions, b.positions) and np.array_equal(a.spins, b.spins)


def test_result_depends_on_chunks_not_on_os_threads():
    """``threads`` fixes the chunking; how many OS threads run the chunks does not matter."""
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one_os = _bed(3)
        numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
        two_os = _bed(3)
    finally:
        numba.set_num_threads(old)
    assert np.array_equal(one_os.positions, two_os.positions)


def test_thread_counts_agree_to_rounding_for_a_few_steps():
    """Chunked sums differ from the serial sum only by rounding."""
    sc = dem.Scene.preset("table_2_3", n_particles=300, width=0.02, settle_time=0.02)
    sims = [dem.Simulation(sc, samples_per_cycle=10, threads=t) for t in (1, 2, 4)]
    for s in sims:
        s.settle()
        s.step(20)
    ref = sims[0].positions
    for s in sims[1:]:
        assert np.abs(s.positions - ref).max() < 1e-12 * np.abs(ref).max()
        assert np.isclose(s.contact_count, sims[0].contact_count, atol=2)


def test_resume_with_threads_is_identical(tmp_path):
    sc = dem.Scene.preset("table_2_3", n_particles=200, width=0.02, settle_time=0.02,
                          integrator="verlet")
    full = dem.Simulation(sc, samples_per_cycle=10, threads=2)
    full.run(0.6, progress=False)
    ck = tmp_path / "ck.npz"
    s1 = dem.Simulation(sc, samples_per_cycle=10, threads=2)
    s1.run(0.6, observers=[dem.Checkpoint(ck, every=0.1, final=False)], stop_after_samples=3,
           progress=False)
    s2 = dem.Simulation.resume(ck, sc, samples_per_cycle=10)
    assert s2.threads == 2
    s2.run(0.6, progress=False)
    assert np.array_equal(full.positions, s2.positions)
    assert np.array_equal(full.velocities, s2.velocities)


def test_frictionless_scene_compiles_without_spins():
    sc = dem.Scene.preset("table_6_1", n_particles=200, width=0.03, settle_time=0.02)
    assert not sc.frictional
    sim = dem.Simulation(sc, samples_per_cycle=10, threads=1)
    assert sim.friction is None
    sim.settle()
    spins = np.linspace(-5.0, 5.0, 200)
    sim.set_state(omega=spins)
    sim.run(0.3, progress=False)
    assert np.array_equal(sim.spins, spins)     # no torque, no spin update at all


def _rolling_disc(arm_of):
    """A disc resting on the floor (static overlap m g / k_n) set rolling at 0.1 m/s
    with spin -v / arm_of(r, Delta); returns (v0, w0, max |v - v0|, max |w - w0|)."""
    sc = dem.Scene(n_particles=1, d_min=1e-3, d_max=1e-3, width=0.2, gamma=0.0,
                   settle_time=0.0, mu_pw=0.5, e_pw=0.5)
    sim = dem.Simulation(sc, samples_per_cycle=200, threads=1)
    r = 0.5e-3
    delta = float(sim.masses[0]) * 9.81 / sc.contacts()["kn_pw"]
    v0 = 0.1
    w0 = -v0 / arm_of(r, delta)
    sim.set_state(positions=[[0.05, r - delta]], velocities=[[v0, 0.0]], spins=[w0])
    rows = []
    sim.run(0.2, observers=[lambda s: rows.append((s.velocities[0, 0], s.spins[0]))],
            progress=False)
    v, w = np.array(rows).T
    return v0, w0, np.abs(v - v0).max(), np.abs(w - w0).max()


def test_wall_lever_arm_is_distance_to_the_wall_surface():
    """A disc rolling on the floor with v = -omega (r - Delta) has no slip at the
    contact, so its tangential spring stays unloaded and it rolls on unchanged: the
    wall's contact point is on the wall's line (arm r - Delta). A pair's arm is the
    middle of the overlap (r - Delta/2, tested by angular momentum in test_dem_physics).
    Rolling with the arm r instead (slip v Delta / (r - Delta) = 3.6e-7 m/s) loads the
    undamped spring: an oscillation that this test sees."""
    v0, w0, dv, dw = _rolling_disc(lambda r, delta: r - delta)
    assert dv < 1e-9 * v0 and dw < 1e-9 * abs(w0)
    v0, w0, dv_r, _ = _rolling_disc(lambda r, delta: r)
    assert dv_r > 1e-7          # the test's resolution: the wrong arm is seen


def test_public_state_is_read_only_and_complete():
    sim = _bed(1, cycles=0.1)
    for name in ("positions", "velocities", "spins", "radii", "masses", "inertias",
                 "wall_forces"):
        arr = getattr(sim, name)
        assert isinstance(arr, np.ndarray) and not arr.flags.writeable
        with pytest.raises(ValueError):
            arr[...] = 0.0
    assert sim.step_count > 0 and sim.contact_count > 0
    assert 0.0 <= sim.phase < 2 * np.pi
    assert sim.base_offset.shape == (2,)


def test_from_state_round_trips_a_bed():
    a = _bed(1, cycles=0.2)
    b = dem.Simulation.from_state(a.scene, a.positions, a.velocities, a.spins, 2 * a.radii,
                                  samples_per_cycle=10, threads=1)
    assert np.array_equal(b.positions, a.positions) and np.array_equal(b.masses, a.masses)
    with pytest.raises(ValueError, match="diameters"):
        dem.Simulation.from_state(a.scene, a.positions, diameters=np.full(len(a.radii), 5e-3))
    with pytest.raises(ValueError, match="positions"):
        dem.Simulation.from_state(a.scene, np.zeros((3, 3)))


def test_observers_are_called_every_sample():
    sc = dem.Scene.preset("table_2_3", n_particles=50, width=0.01, settle_time=0.01)
    sim = dem.Simulation(sc, samples_per_cycle=8, threads=1)
    seen = []
    sim.run(1.0, observers=[lambda s: seen.append(s.phase)], progress=False)
    assert len(seen) == 8
    assert np.allclose(np.diff(seen[:7]), 2 * np.pi / 8)
    with pytest.raises(TypeError, match="observers"):
        sim.run(2.0, observers=[42])


def test_run_for_adds_cycles():
    sc = dem.Scene.preset("table_2_3", n_particles=50, width=0.01, settle_time=0.01)
    sim = dem.Simulation(sc, samples_per_cycle=4, threads=1)
    sim.run(1.0, progress=False)
    r = sim.run_for(1.0, progress=False)
    assert len(r.probes) == 8 and r.probes["cycle"].iloc[-1] == pytest.approx(2.0)


def test_wall_collision_counter_counts_bounces():
    """A disc bouncing on the floor: one collision per bounce, at the right
    times (ballistic flights between them, shrinking by e each bounce)."""
    e, h0, g = 0.8, 5e-3, 9.81
    sc = dem.Scene(n_particles=1, d_min=1e-3, d_max=1e-3, width=0.02, gamma=0.0,
                   settle_time=0.0, e_pw=e, mu_pw=0.0, mu_pp=0.0, frequency=20.0)
    sim = dem.Simulation(sc, samples_per_cycle=200, threads=1)
    sim.set_state(positions=[[0.01, 0.5e-3 + h0]], velocities=[[0.0, 0.0]])
    res = sim.run(4.0, progress=False)              # 0.2 s
    p = res.probes
    hits = p.time[p.floor_collisions > 0].to_numpy()
    v = np.sqrt(2 * g * h0)
    t, expect = np.sqrt(2 * h0 / g), []
    while t < 0.2:
        expect.append(t)
        v *= e
        t += 2 * v / g
    assert int(p.floor_collisions.sum()) == len(expect)
    assert np.allclose(hits, expect, atol=2e-3)     # (flights 25-50 ms apart)
    assert p.left_collisions.sum() == 0 and p.right_collisions.sum() == 0
    assert set(p.floor_contacts.unique()) <= {0, 1}


def test_wall_collisions_alternate_between_side_walls():
    sc = dem.Scene(n_particles=1, d_min=1e-3, d_max=1e-3, width=0.01, gamma=0.0, gravity=0.0,
                   settle_time=0.0, e_pw=1.0, mu_pw=0.0, mu_pp=0.0, frequency=20.0,
                   init_speed=0.0)
    sim = dem.Simulation(sc, samples_per_cycle=100, threads=1)
    sim.set_state(positions=[[0.005, 0.005]], velocities=[[0.5, 0.0]])
    res = sim.run(2.0, progress=False)     # 0.1 s: hits at 9, 27, 45, 63, 81, 99 ms
    p = res.probes
    assert int(p.right_collisions.sum()) == 3 and int(p.left_collisions.sum()) == 3
    order = [w for _, r in p.iterrows() for w in ("left", "right") if r[f"{w}_collisions"]]
    assert order == ["right", "left"] * 3
    assert res.trustworthy, res.flags                # e = 1: energy kept, no flag


def _owner_of(chunks, rows):
    owner = np.empty(rows.size, np.int64)
    for c in range(chunks.size - 1):
        owner[rows[chunks[c]:chunks[c + 1]]] = c
    return owner


def test_split_work_flags_exactly_the_particles_two_chunks_add_to():
    """A particle is shared iff a row of another chunk has it as a partner (synthetic
    half lists with a known answer, and random ones checked against the definition);
    every row is in exactly one chunk, ascending within it."""
    from dem._engine.jit import python_entry
    from dem._engine.neighbors import split_work
    split_work = python_entry(split_work)     # an internal kernel: no Python entry point
    # rows 0-3 on a line along x, pairs (0,1) (0,3) (1,2) (2,3); equal work: the
    # strips are {0, 1} and {2, 3}
    start = np.array([0, 2, 3, 4, 4])
    partner = np.array([1, 3, 2, 3])
    wstart = np.zeros(5, np.int64)
    pos = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]])
    chunks, rows, shared, shared_list = split_work(start, partner, wstart, 2, pos, False, 4.0)
    assert list(chunks) == [0, 2, 4] and list(rows) == [0, 1, 2, 3]
    assert list(shared) == [0, 0, 1, 1] and list(shared_list) == [2, 3]
    _, rows1, shared1, list1 = split_work(start, partner, wstart, 1, pos, False, 4.0)
    assert list(rows1) == [0, 1, 2, 3] and not shared1.any() and list1.size == 0
    rng = np.random.default_rng(5)
    for _ in range(20):
        n = int(rng.integers(5, 60))
        rows_ = [np.unique(rng.integers(i + 1, n, size=rng.integers(0, 4))) if i < n - 1
                 else np.array([], int) for i in range(n)]
        start = np.concatenate([[0], np.cumsum([len(r) for r in rows_])]).astype(np.int64)
        partner = np.concatenate(rows_).astype(np.int64)
        wstart = np.zeros(n + 1, np.int64)
        pos = rng.random((n, 2)) * [3.0, 1.0]
        for threads in (2, 3, 5):
            chunks, rows, shared, shared_list = split_work(start, partner, wstart, threads, pos,
                                                           bool(rng.integers(2)), 3.0)
            assert np.array_equal(np.sort(rows), np.arange(n))
            for c in range(threads):
                assert np.all(np.diff(rows[chunks[c]:chunks[c + 1]]) > 0)
            owner = _owner_of(chunks, rows)
            expect = np.zeros(n, bool)
            for i in range(n):
                for j in rows_[i]:
                    expect[j] |= owner[j] != owner[i]
            assert np.array_equal(shared.astype(bool), expect)
            assert np.array_equal(shared_list, np.nonzero(expect)[0])


@pytest.mark.parametrize("periodic", [False, True])
def test_work_split_is_strips_across_the_long_side_of_the_bed(periodic):
    """A bed 10x wider than deep, numbered layer by layer: two chunks split it
    into a left and a right half of equal work, so the shared particles are
    about one column (tens), not one layer (hundreds) as a split of the
    index range would give; a bed deeper than wide is split into layers."""
    from dem._engine.jit import python_entry
    from dem._engine.neighbors import build_pairs, split_work
    split_work = python_entry(split_work)
    d = 1.0
    nx, ny = 200, 20
    x, y = np.meshgrid((np.arange(nx) + 0.5) * d, (np.arange(ny) + 0.5) * d)
    pos = np.column_stack([x.ravel(), y.ravel()])       # layer by layer (index = row-major)
    radius = np.full(pos.shape[0], 0.5 * d)
    start, partner = build_pairs(pos, radius, 0.1 * d, periodic, nx * d)
    wstart = np.zeros(pos.shape[0] + 1, np.int64)
    chunks, rows, shared, shared_list = split_work(start, partner, wstart, 2, pos, periodic,
                                                   nx * d)
    owner = _owner_of(chunks, rows)
    left = pos[:, 0] < 0.5 * nx * d
    assert np.mean(owner[left] == 0) > 0.98 and np.mean(owner[~left] == 1) > 0.98
    work = np.diff(start) + 1
    assert abs(work[owner == 0].sum() / work.sum() - 0.5) < 0.02
    # one boundary column (two with the periodic seam) of ny particles, not a layer of nx
    assert 0 < shared_list.size <= (2 if periodic else 1) * 2 * ny
    # the same bed stood on its side: the strips are layers
    upright = pos[:, ::-1].copy()
    start, partner = build_pairs(upright, radius, 0.1 * d, False, nx * d)
    chunks, rows, _, shared_list = split_work(start, partner, wstart, 2, upright, False, nx * d)
    owner = _owner_of(chunks, rows)
    assert np.mean(owner[upright[:, 1] < 0.5 * nx * d] == 0) > 0.98
    assert 0 < shared_list.size <= 2 * ny


def test_work_split_keeps_index_ranges_when_strips_would_interleave_the_arrays():
    """Layers numbered in random order within each layer: strips would give
    both cores particles in the same cache lines of every per-particle array,
    so the split stays with index ranges (one layer shared) when that costs
    less by MIXED_GROUP_COST; strips when the index order runs across the bed."""
    from dem._engine.jit import python_entry
    from dem._engine.neighbors import MIXED_GROUP_COST, _split_cost, build_pairs, index_owner, split_work
    _split_cost, index_owner, split_work = map(python_entry, (_split_cost, index_owner, split_work))
    rng = np.random.default_rng(3)
    nx, ny = 40, 20
    x, y = np.meshgrid(np.arange(nx) + 0.5, np.arange(ny) + 0.5)
    pos = np.column_stack([x.ravel(), y.ravel()])
    for k in range(ny):                                   # scramble within each layer
        pos[k * nx:(k + 1) * nx] = pos[k * nx + rng.permutation(nx)]
    radius = np.full(pos.shape[0], 0.5)
    start, partner = build_pairs(pos, radius, 0.1, False, float(nx))
    wstart = np.zeros(pos.shape[0] + 1, np.int64)
    chunks, rows, shared, _ = split_work(start, partner, wstart, 2, pos, False, float(nx))
    owner = _owner_of(chunks, rows)
    assert np.array_equal(owner, index_owner(start, wstart, 2))          # index ranges
    assert np.array_equal(rows, np.arange(pos.shape[0]))
    assert _split_cost(owner, shared) < MIXED_GROUP_COST * nx


def test_a_simulation_runs_its_kernels_on_its_own_thread_count(monkeypatch):
    """numba's thread count inside the kernels is the simulation's ``threads``
    (a 1-thread run must not wake numba's other worker, which then spins on
    the other core between steps), and the caller's count is restored."""
    import dem.simulation as S
    seen = []
    real = S.run_steps

    def spy(*args):
        seen.append(numba.get_num_threads())
        return real(*args)

    monkeypatch.setattr(S, "run_steps", spy)
    before = numba.get_num_threads()
    sim = dem.Simulation(dem.Scene.preset("table_2_3", n_particles=40, settle_time=0.0),
                         threads=1)
    sim.step(5)
    assert seen == [1] and numba.get_num_threads() == before
    with S.kernel_threads(10 ** 6):          # never more than numba's pool
        assert numba.get_num_threads() == numba.config.NUMBA_NUM_THREADS
    assert numba.get_num_threads() == before
    for bad in (0, 1.5, "2"):
        with pytest.raises((ValueError, TypeError), match="threads"):
            with S.kernel_threads(bad):
                pass




def _sweep_args(sim):
    """The argument list :func:`dem._engine.integrate.sweep` gives the chunk sweep, on
    copies; returns it and the arrays a sweep may write, by name."""
    p, nb, fb, w, m = sim.particles, sim.neighbours, sim.forces, sim.wall_arrays, sim.model
    frictional = sim.friction is not None
    out = {k: getattr(p, k).copy() for k in ("pos", "vel", "v_eval", "w_eval")}
    out.update({k: getattr(nb, k).copy() for k in ("hist", "wall_hist", "wall_touch")})
    out.update(force=fb.force.copy(), wall_force=fb.wall_force.copy(), counts=fb.counts.copy(),
               wall_counts=fb.wall_counts.copy())
    omega = p.omega.copy()
    torque = sim._kernel_friction.torque.copy()      # (T, 0) when frictionless
    if frictional:
        out.update(omega=omega, torque=torque)
    from dem._engine.integrate import run_constants
    from dem._engine.jit import python_entry
    run_constants = python_entry(run_constants)
    args = [out["pos"], out["vel"], out["v_eval"], omega, p.radius, p.mass, nb.start,
            nb.pair_i, nb.pair_j, out["hist"], nb.wstart, nb.wlist, out["wall_hist"],
            out["wall_touch"], nb.segments, nb.seg_chunks, out["force"], out["wall_force"],
            out["counts"], out["wall_counts"], torque, w.a, w.b, w.kind, m.periodic,
            run_constants(m, sim.t, m.dt), False]
    return args, out


def _busy_bed(preset, threads):
    kw = dict(n_particles=300, width=0.02) if preset == "table_2_3" else dict(
        n_particles=300, width=0.03, gamma=2.5, frequency=20.0)
    sim = dem.Simulation(dem.Scene.preset(preset, settle_time=0.1, **kw), samples_per_cycle=10,
                         threads=threads)
    sim.settle()
    sim.step(50)                                     # on the base: pairs and walls touching
    assert sim.contact_count > 100 and sim.neighbours.shared_list.shape[0] > 0
    return sim


@pytest.mark.parametrize("one_thread", [False, True])
@pytest.mark.parametrize("threads", [2, 3])
@pytest.mark.parametrize("preset", ["table_2_3", "table_6_1"])
def test_parallel_force_pass_writes_the_bits_of_its_chunks_run_in_turn(preset, threads,
                                                                       one_thread):
    """The chunks of one force pass run at once on the threads and write only
    what is theirs (their own buffers, their pairs' springs, their particles'
    walls): the parallel pass must write exactly what
    :func:`dem._engine.integrate._sweep_segments` writes chunk after chunk,
    frictional and frictionless, and move nothing; so must its ``one_thread``
    path (the load fallback's: the chunks in turn, no parallel region)."""
    from dem._engine import integrate
    from dem._engine.jit import python_entry
    sim = _busy_bed(preset, threads)
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
        parallel_args, parallel = _sweep_args(sim)
        python_entry(integrate._sweep_chunks)(*parallel_args[:-1], one_thread)
    finally:
        numba.set_num_threads(old)
    in_turn_args, in_turn = _sweep_args(sim)
    seg = sim.neighbours.seg_chunks
    speed_bound = python_entry(integrate._relative_speed_bound)
    reach = 1.25 * (0.5 * sim.model.dt) * speed_bound(sim.particles.v_eval)
    rest = in_turn_args[:15] + in_turn_args[16:-1]    # _sweep_segments: no seg_chunks, one_thread
    for c in range(threads):
        python_entry(integrate._sweep_segments)(np.uint64(c), seg[c], seg[c + 1], reach, *rest)
    for name, a in in_turn.items():
        assert np.array_equal(a, parallel[name]), name
    assert np.array_equal(in_turn["pos"], sim.particles.pos)
    for c in range(threads):                         # every chunk added forces
        assert np.count_nonzero(in_turn["force"][c]) > 20


@pytest.mark.parametrize("one_thread", [False, True])
@pytest.mark.parametrize("threads", [2, 3])
@pytest.mark.parametrize("preset", ["table_2_3", "table_6_1"])
@pytest.mark.parametrize("mode,last", [(0, False), (1, False), (1, True)])
def test_parallel_update_pass_is_the_sum_in_thread_order_then_one_update(preset, mode, last,
                                                                         threads, one_thread):
    """The update pass over ``T`` buffers on the threads gives the bits of the
    buffers summed in thread order (``f[0] + f[1] + ...``) followed by one
    serial update from a single buffer, for leap-frog (0) and Verlet (1;
    ``last`` keeps the force in buffer 0), frictional and frictionless; the
    other buffers are left cleared."""
    from dem._engine import integrate
    from dem._engine.jit import python_entry
    sim = _busy_bed(preset, threads)
    args, filled = _sweep_args(sim)
    python_entry(integrate._sweep_chunks)(*args)     # the buffers of one force pass
    p, m = sim.particles, sim.model
    frictional = sim.friction is not None
    gx, gy = m.gravity
    state = ("pos", "vel", "v_eval", "omega", "w_eval")

    def copies():
        return [getattr(p, k).copy() for k in state]

    torque = filled.get("torque", sim._kernel_friction.torque.copy())
    par = copies()
    f_par = filled["force"].copy()
    t_par = torque.copy()
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(min(threads, numba.config.NUMBA_NUM_THREADS))
        v2_par = python_entry(integrate._update_chunks)(
            np.zeros(threads), *par, p.mass, p.inertia, f_par, t_par, gx, gy, m.dt,
            m.periodic, m.box_w, np.int64(mode), np.bool_(last), one_thread)
    finally:
        numba.set_num_threads(old)
    ref = copies()
    f_ref = filled["force"][:1].copy()
    t_ref = torque[:1].copy()
    for c in range(1, threads):
        f_ref[0] += filled["force"][c]
        if frictional:
            t_ref[0] += torque[c]
    v2_ref = python_entry(integrate._update_range)(
        np.int64(0), np.int64(p.pos.shape[0]), *ref, p.mass, p.inertia, f_ref, t_ref, gx, gy,
        m.dt, m.periodic, m.box_w, np.int64(mode), np.bool_(last))
    assert v2_par == v2_ref > 0.0
    for k, a, b in zip(state, par, ref):
        assert np.array_equal(a, b), k
    assert np.array_equal(f_par[:1], f_ref) and not f_par[1:].any()
    moved = np.count_nonzero(par[0] != p.pos)
    assert moved == 0 if last else moved > 250
