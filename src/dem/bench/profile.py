"""Where a one-thread step's time goes over a drive cycle (issue 28): the
far-pair rejection, the near pairs' contacts, the walls, the update pass and
the rebuilds, in ns per particle-step, beside the whole step.

:func:`step_breakdown` runs a settled bed through one cycle in
``snapshots`` chunks. Each chunk's steps are timed as the run takes them
(the cycle-weighted cost of a step), and at the start of each chunk the
parts of a step are timed on copies of that state with the engine's own
kernels, each in a compiled loop (no Python between calls):

* ``rejection``: the pair loop with every pair rejected on positions and
  radii alone (the first of :func:`dem._engine.integrate._sweep_segments`'s
  two pair loops: all radii and the reach bound set to zero, which rejects
  every pair after the same loads), no walls;
* ``pairs``: the pair loops as a step runs them (rejection, then the exact
  reach test and the contact law (2.4)-(2.9) of the pairs within reach), no
  walls; ``contacts`` = ``pairs`` - ``rejection``;
* ``walls``: the wall loop alone (an empty pair list);
* ``sweep``: the whole force pass; ``update``: the update pass
  (:func:`dem._engine.integrate._update_range`, leap-frog (2.13) or Verlet);
* ``rebuild``: one neighbour-list rebuild times the rebuilds per step of the
  chunk;
* ``other``: the measured step less sweep, update and rebuild (the per-step
  totals, the escape check, the reach bound, the call).

Times are the calling thread's CPU time (``time.thread_time_ns``: a busy
machine inflates them less than wall time), medians of ``repeats``.

:func:`pass_times` times the passes of a step on ``threads`` threads (issue 8:
why small beds do not scale), in wall time: the whole step, the force pass
with and without the springs advancing, the update pass, a rebuild and an
empty parallel region of the same width (the threading layer's own cost).

:func:`chunk_times` times each chunk of a two-chunk force pass alone, both in
turn and both in parallel; :func:`two_chunk_profile` sets a 2-chunk step
beside the 1-chunk one and beside what any two chunks of pure arithmetic of
the same length reach on this machine (issue 8).
"""
from __future__ import annotations

import time
from typing import Any

import numba
import numpy as np
from numba import njit, prange

from bounceball.validation import check_int

from .._engine import integrate, neighbors
from .._engine.jit import python_entry
from .._engine.state import LEAPFROG, VERLET
from ..scene import Scene
from ..simulation import Simulation, kernel_threads

__all__ = ["step_breakdown", "pass_times", "chunk_times", "two_chunk_profile", "PARTS"]

PARTS = ("step", "sweep", "rejection", "pairs", "contacts", "walls", "update", "rebuild",
         "other")
"""The parts of :func:`step_breakdown`, ns per particle-step."""


@njit(cache=True)
def _sweeps(n, reach, pos, vel, v_eval, omega, radius, mass, start, pair_i, pair_j, hist,
            wstart, wlist, wall_hist, wall_touch, segments, force_buf, wall_force_buf, counts,
            wall_counts, torque, wall_a, wall_b, wall_kind, periodic, consts):
    for _ in range(n):
        integrate._sweep_segments(np.uint64(0), 0, segments.shape[0], reach, pos, vel, v_eval,
                                  omega, radius, mass, start, pair_i, pair_j, hist, wstart,
                                  wlist, wall_hist, wall_touch, segments, force_buf,
                                  wall_force_buf, counts, wall_counts, torque, wall_a, wall_b,
                                  wall_kind, periodic, consts)


@njit(cache=True)
def _updates(n, pos, vel, v_eval, omega, w_eval, mass, inertia, force_buf, torque, gx, gy, dt,
             periodic, box_w, integrator):
    v2 = 0.0
    for _ in range(n):
        v2 = integrate._update_range(np.int64(0), np.int64(pos.shape[0]), pos, vel, v_eval,
                                     omega, w_eval, mass, inertia, force_buf, torque, gx, gy,
                                     dt, periodic, box_w, integrator, False)
    return v2


@njit(cache=True)
def _rebuilds(n, pos, radius, nb, walls, skin, periodic, box_w, ox, oy):
    for _ in range(n):
        nb = neighbors.rebuild(pos, radius, nb, walls, skin, periodic, box_w, ox, oy)
    return nb


def _median_ns(fn, inner: int, repeats: int) -> float:
    """Median thread-CPU nanoseconds of one call of ``fn(inner)``, per inner call."""
    fn(1)                                           # compile and warm the caches
    out = []
    for _ in range(repeats):
        t0 = time.thread_time_ns()
        fn(inner)
        out.append(time.thread_time_ns() - t0)
    return float(np.median(out)) / inner


def _parts_at(sim: Simulation, inner: int, repeats: int) -> dict:
    """ns per particle of one sweep's parts, the update and one rebuild, on copies."""
    p, nb, fb, w, m = sim.particles, sim.neighbours, sim.forces, sim.wall_arrays, sim.model
    n = p.pos.shape[0]
    torque = sim._kernel_friction.torque
    consts = python_entry(integrate.run_constants)(m, sim.t, m.dt)
    reach = 1.25 * (0.5 * m.dt) * python_entry(integrate._relative_speed_bound)(p.v_eval)

    def sweep(radius, start, wstart, reach_):
        def fn(k):
            _sweeps(k, reach_, p.pos, p.vel, p.v_eval, p.omega, radius, p.mass, start,
                    nb.pair_i, nb.pair_j, nb.hist.copy(), wstart, nb.wlist,
                    nb.wall_hist.copy(), nb.wall_touch.copy(), nb.segments, fb.force.copy(),
                    fb.wall_force.copy(), fb.counts.copy(), fb.wall_counts.copy(),
                    torque.copy(), w.a, w.b, w.kind, m.periodic, consts)
        return _median_ns(fn, inner, repeats) / n

    no_walls = np.zeros_like(nb.wstart)
    out = {"sweep": sweep(p.radius, nb.start, nb.wstart, reach),
           "rejection": sweep(np.zeros_like(p.radius), nb.start, no_walls, 0.0),
           "pairs": sweep(p.radius, nb.start, no_walls, reach),
           "walls": sweep(p.radius, np.zeros_like(nb.start), nb.wstart, reach)}
    out["contacts"] = out["pairs"] - out["rejection"]
    gx, gy = m.gravity
    integ = VERLET if sim.scene.integrator == "verlet" else LEAPFROG

    def update(k):
        _updates(k, p.pos.copy(), p.vel.copy(), p.v_eval.copy(), p.omega.copy(),
                 p.w_eval.copy(), p.mass, p.inertia, fb.force[:1].copy(), torque[:1].copy(),
                 gx, gy, m.dt, m.periodic, m.box_w, integ)
    out["update"] = _median_ns(update, inner, repeats) / n
    a_v, a_h, w_d = m.drive

    nb_copy = type(nb)(*(a.copy() for a in nb))    # a rebuild writes the build positions

    def rebuild(k):
        _rebuilds(k, p.pos, p.radius, nb_copy, w, m.skin, m.periodic, m.box_w,
                  a_h * np.sin(w_d * sim.t), a_v * np.sin(w_d * sim.t))
    out["one_rebuild"] = _median_ns(rebuild, max(1, inner // 10), repeats) / n
    out["candidate_pairs_per_particle"] = nb.pair_i.shape[0] / n
    out["contacts_per_particle"] = sim.contact_count / n
    return out


def _snapshot(sim: Simulation, chunk: int, inner: int, repeats: int) -> dict:
    """The parts at the current state, then ``chunk`` steps of the run, timed."""
    n = sim.scene.n_particles
    row = {"phase": (sim.t * sim.scene.frequency) % 1.0, **_parts_at(sim, inner, repeats)}
    r0, s0 = int(sim.stats.rebuilds[0]), int(sim.stats.steps[0])
    t0 = time.thread_time_ns()
    sim.step(chunk)
    row["step"] = (time.thread_time_ns() - t0) / (chunk * n)
    row["rebuilds_per_step"] = ((int(sim.stats.rebuilds[0]) - r0)
                                / (int(sim.stats.steps[0]) - s0))
    row["rebuild"] = row["one_rebuild"] * row["rebuilds_per_step"]
    row["other"] = row["step"] - row["sweep"] - row["update"] - row["rebuild"]
    return row


def step_breakdown(scene: Scene, snapshots: int = 10, inner: int = 50,
                   repeats: int = 3) -> dict:
    """Where a one-thread step of ``scene`` goes over one drive cycle.

    Parameters
    ----------
    scene : dem.Scene
        The bed; it is settled first (``Simulation.settle``), on one thread.
    snapshots : int
        Chunks of the cycle; the parts are timed at the start of each.
    inner : int
        Calls per timing of a part (one tenth of it for a rebuild).
    repeats : int
        Timings per part (their median is kept).

    Returns
    -------
    dict
        ``scene``, ``n_particles``, ``steps_per_cycle``; ``snapshots``: per
        chunk its ``phase`` (cycles), the measured ``step`` and the parts
        (:data:`PARTS`, ns per particle-step), ``one_rebuild`` (ns per
        particle), ``rebuilds_per_step``, ``candidate_pairs_per_particle``
        (the half list) and ``contacts_per_particle`` (touching in the step
        before the snapshot);
        ``cycle_mean``: each of those averaged over the chunks (every chunk
        has the same number of steps, so this is the cycle-weighted cost);
        ``shares``: each part's share of the mean step.
    """
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")
    snapshots = check_int("snapshots", snapshots, 1)
    inner = check_int("inner", inner, 1)
    repeats = check_int("repeats", repeats, 1)
    sim = Simulation(scene, threads=1)
    sim.settle()
    n = scene.n_particles
    per_cycle = sim.steps_per_sample * sim.samples_per_cycle
    chunk = max(1, per_cycle // snapshots)
    rows = []
    with kernel_threads(1):          # the list build's parallel loops on one thread, as a run
        for _ in range(snapshots):
            rows.append(_snapshot(sim, chunk, inner, repeats))
    keys = [k for k in rows[0] if k != "phase"]
    mean = {k: float(np.mean([r[k] for r in rows])) for k in keys}
    shares = {k: mean[k] / mean["step"] for k in PARTS if k != "step"}
    return {"scene": scene.name, "n_particles": n, "steps_per_cycle": per_cycle,
            "steps_per_snapshot": chunk, "snapshots": rows, "cycle_mean": mean,
            "shares": shares, "timer": "time.thread_time_ns (thread CPU time)"}


@njit(cache=True, parallel=True)
def _empty_region(out):
    for c in prange(out.shape[0]):
        out[c] += 1.0


@njit(cache=True)
def _fork_join(n, out):
    for _ in range(n):
        _empty_region(out)


@njit(cache=True)
def _sweeps_only(n, p, nb, fb, walls, model, friction, t, dt):
    """``n`` force passes (``dt = 0``: the springs frozen and the buffers
    cleared, every call at the same state; else the springs advance and the
    forces pile up in the buffers, fine for a few hundred calls)."""
    for _ in range(n):
        integrate.sweep(p, nb, fb, walls, model, friction, t, dt, False)
        if dt == 0.0:
            fb.force[:, :, :] = 0.0
        t += dt
    return t


@njit(cache=True)
def _update_only(n, integrator, p, fb, model, friction, stats):
    v = 0.0
    for _ in range(n):
        integrate._reduce_counts(fb, stats)
        v += integrate.update(p, fb, friction, model, integrator, False, False)
    return v


def _median_wall(fn, repeats: int) -> float:
    """Median wall seconds of ``fn()`` over ``repeats`` calls (after a warm-up call)."""
    fn()
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return float(np.median(out))


def pass_times(scene: Scene, threads: int = 1, steps: int = 400, repeats: int = 5) -> dict:
    """The passes of a step of ``scene`` on ``threads`` threads, in wall time.

    The bed runs two cycles first; the timings then advance it as a run
    would (the step), or work on its state (the passes) or on copies (the
    update).

    Parameters
    ----------
    scene : dem.Scene
        The bed.
    threads : int
        numba threads (at least 1).
    steps : int
        Steps (calls) per timing; a rebuild is timed over ``steps // 20``.
    repeats : int
        Timings per pass (their median is kept).

    Returns
    -------
    dict
        ``step_us`` (a whole step), ``sweep_us`` (the force pass, springs
        advancing), ``forces_us`` (the force pass at a frozen state, the one
        timing that does not drift with the bed's phase), ``update_us`` (the
        update pass and the per-step totals), ``rebuild_us`` (one rebuild),
        ``rebuilds_per_step`` and ``rebuild_share_us``, ``fork_join_us``
        (an empty parallel region of the same width), all microseconds per
        step; ``shared_particles`` and ``particle_steps_per_s``.
    """
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")
    threads = check_int("threads", threads, 1)
    steps = check_int("steps", steps, 1)
    repeats = check_int("repeats", repeats, 1)
    with kernel_threads(threads):
        return _pass_times(scene, threads, steps, repeats)


def _pass_times(scene: Scene, threads: int, steps: int, repeats: int) -> dict:
    sim = Simulation(scene, threads=threads)
    sim.run(2, progress=False)
    integ = VERLET if scene.integrator == "verlet" else LEAPFROG
    n = scene.n_particles
    r0, s0 = int(sim.stats.rebuilds[0]), int(sim.stats.steps[0])
    t_step = _median_wall(lambda: sim.step(steps), repeats) / steps
    rebuild_rate = (int(sim.stats.rebuilds[0]) - r0) / (int(sim.stats.steps[0]) - s0)
    args = (sim.particles, sim.neighbours, sim.forces, sim.wall_arrays, sim.model,
            sim._kernel_friction)
    m = sim.model
    t_sweep = _median_wall(lambda: _sweeps_only(steps, *args, sim.t, m.dt), repeats) / steps
    t_forces = _median_wall(lambda: _sweeps_only(steps, *args, sim.t, 0.0), repeats) / steps
    pc = type(sim.particles)(*(a.copy() for a in sim.particles))   # the bed does not move
    t_update = _median_wall(lambda: _update_only(steps, integ, pc, sim.forces, m,
                                                 sim._kernel_friction, sim.stats),
                            repeats) / steps
    k = max(1, steps // 20)
    a_v, a_h, w_d = m.drive
    p, nb = sim.particles, sim.neighbours
    t_rebuild = _median_wall(lambda: _rebuilds(
        k, p.pos, p.radius, nb, sim.wall_arrays, m.skin, m.periodic, m.box_w,
        a_h * np.sin(w_d * sim.t), a_v * np.sin(w_d * sim.t)), repeats) / k
    buf = np.zeros(threads)
    t_fj = _median_wall(lambda: _fork_join(steps, buf), repeats) / steps
    return {"scene": scene.name, "n_particles": n, "threads": threads, "steps": steps,
            "step_us": 1e6 * t_step, "sweep_us": 1e6 * t_sweep, "forces_us": 1e6 * t_forces,
            "update_us": 1e6 * t_update, "rebuild_us": 1e6 * t_rebuild,
            "rebuilds_per_step": rebuild_rate,
            "rebuild_share_us": 1e6 * t_rebuild * rebuild_rate, "fork_join_us": 1e6 * t_fj,
            "shared_particles": int(sim.neighbours.shared_list.shape[0]),
            "particle_steps_per_s": n / t_step}


# ---- the chunks of a two-chunk force pass (issue 8) -------------------------------------
def _two_chunk_bed(scene: Scene, steps: int) -> Simulation:
    """``scene`` settled, on two chunks, ``steps`` steps on."""
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")
    if scene.n_particles < 2:
        raise ValueError(f"scene must have at least 2 particles to split, got "
                         f"{scene.n_particles}")
    sim = Simulation(scene, threads=2)
    sim.settle()
    sim.step(steps)
    return sim


def _segment_args(sim: Simulation) -> tuple:
    """The arguments of :func:`dem._engine.integrate._sweep_segments` after
    ``reach_max``, at the bed's state with frozen springs (dt = 0)."""
    p, nb, fb, w, m = sim.particles, sim.neighbours, sim.forces, sim.wall_arrays, sim.model
    return (p.pos, p.vel, p.v_eval, p.omega, p.radius, p.mass, nb.start, nb.pair_i,
            nb.pair_j, nb.hist, nb.wstart, nb.wlist, nb.wall_hist, nb.wall_touch, nb.segments,
            fb.force, fb.wall_force, fb.counts, fb.wall_counts, sim._kernel_friction.torque,
            w.a, w.b, w.kind, m.periodic, python_entry(integrate.run_constants)(m, sim.t, 0.0))


@njit(cache=True)
def _chunk_alone(n, c, lo, hi, a):
    for _ in range(n):
        integrate._sweep_segments(np.uint64(c), lo, hi, 0.0, *a)


@njit(cache=True)
def _chunks_in_turn(n, ch, a):
    for _ in range(n):
        integrate._sweep_segments(np.uint64(0), ch[0], ch[1], 0.0, *a)
        integrate._sweep_segments(np.uint64(1), ch[1], ch[2], 0.0, *a)


@njit(cache=True)
def _chunks_parallel(n, ch, a):
    (pos, vel, v_eval, omega, radius, mass, start, pair_i, pair_j, hist, wstart, wlist,
     wall_hist, wall_touch, segments, force, wall_force, counts, wall_counts, torque,
     wall_a, wall_b, wall_kind, periodic, consts) = a
    for _ in range(n):
        integrate._sweep_chunks(pos, vel, v_eval, omega, radius, mass, start, pair_i, pair_j,
                                hist, wstart, wlist, wall_hist, wall_touch, segments, ch,
                                force, wall_force, counts, wall_counts, torque, wall_a, wall_b,
                                wall_kind, periodic, consts, False)


def _per_call_us(fn, calls: int) -> float:
    """Wall microseconds per call of ``fn(calls)`` (after a warm-up of 2 calls)."""
    fn(2)
    t0 = time.perf_counter()
    fn(calls)
    return 1e6 * (time.perf_counter() - t0) / calls


def chunk_times(scene: Scene, repeats: int = 3000, steps: int = 20) -> dict:
    """The force pass of ``scene``'s bed split in two chunks (issue 8): each
    chunk alone, both one after the other and both in parallel, in wall
    microseconds per pass, each from a compiled loop of ``repeats`` passes at
    one frozen state (dt = 0, reach bound 0: the same pairs every pass).

    If the parallel time is near the slower chunk's, the chunks scale; the
    gap is what a parallel pass costs beyond its slowest chunk (start-up,
    waiting, traffic between the cores).

    Parameters
    ----------
    scene : dem.Scene
        The bed (settled, then ``steps`` steps vibrated, on 2 chunks).
    repeats : int
        Passes per timing (at least 1).
    steps : int
        Steps after settling (at least 0).

    Returns
    -------
    dict
        ``chunk0_us``, ``chunk1_us``, ``in_turn_us``, ``parallel_us``,
        ``parallel_vs_in_turn`` (the speed-up of the parallel pass) and
        ``n_particles``; ``os_threads``, numba's threads for the parallel loop.
    """
    repeats = check_int("repeats", repeats, 1)
    steps = check_int("steps", steps, 0)
    sim = _two_chunk_bed(scene, steps)
    a, ch = _segment_args(sim), sim.neighbours.seg_chunks
    with kernel_threads(2):
        out: dict[str, Any] = {
            "scene": scene.name, "n_particles": scene.n_particles,
            "os_threads": numba.get_num_threads(),
            "chunk0_us": _per_call_us(lambda n: _chunk_alone(n, 0, ch[0], ch[1], a), repeats),
            "chunk1_us": _per_call_us(lambda n: _chunk_alone(n, 1, ch[1], ch[2], a), repeats),
            "in_turn_us": _per_call_us(lambda n: _chunks_in_turn(n, ch, a), repeats),
            "parallel_us": _per_call_us(lambda n: _chunks_parallel(n, ch, a), repeats)}
    out["parallel_vs_in_turn"] = out["in_turn_us"] / out["parallel_us"]
    return out


@njit(cache=True)
def _arithmetic(n, seed):
    x = seed
    for _ in range(n):
        x = x * 0.999999 + 1e-7
    return x


@njit(cache=True, parallel=True)
def _arithmetic_parallel(n, out):
    for c in prange(2):
        out[c * 8] = _arithmetic(n, out[c * 8])      # a cache line apart


@njit(cache=True)
def _arithmetic_loop(m, n, out, parallel):
    for _ in range(m):
        if parallel:
            _arithmetic_parallel(n, out)
        else:
            out[0] = _arithmetic(n, out[0])
            out[8] = _arithmetic(n, out[8])


@njit(cache=True)
def _steps_no_rebuild(n, with_update, p, nb, fb, walls, model, friction, stats, t,
                      integrator):
    """``n`` steps without rebuilds: the force pass, the totals, and with
    ``with_update`` the update pass."""
    for _ in range(n):
        integrate.sweep(p, nb, fb, walls, model, friction, t, model.dt, False)
        integrate._reduce_counts(fb, stats)
        if with_update:
            integrate.update(p, fb, friction, model, integrator, False, False)
        t += model.dt


def _best_us(fn, calls: int, repeats: int = 3) -> float:
    """The fastest of ``repeats`` timings of ``fn(calls)``, microseconds per call."""
    fn(2)
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(calls)
        best = min(best, (time.perf_counter() - t0) / calls * 1e6)
    return best


def two_chunk_profile(scene: Scene, repeats: int = 3000) -> dict:
    """Where a 2-chunk step of a small bed loses time (issue 8), from compiled
    loops on ``scene``'s settled bed (200 steps on, at rest: no rebuilds).

    Times (wall microseconds per step, the best of 3 loops of ``repeats``
    steps): the 1-chunk step (force and update passes), the 2-chunk force
    pass alone and the 2-chunk step; and the machine's own limit: two chunks
    of pure arithmetic (no shared data), each as long as half the 1-chunk
    step, run in turn and in parallel (``machine_speedup``: what any 2-chunk
    split of that size can reach here).

    Parameters
    ----------
    scene : dem.Scene
        The bed.
    repeats : int
        Steps per timing (at least 1).

    Returns
    -------
    dict
        ``one_chunk_step_us``, ``two_chunk_sweep_us``, ``two_chunk_step_us``,
        ``engine_speedup`` (1-chunk over 2-chunk step), ``machine_chunk_us``,
        ``machine_in_turn_us``, ``machine_parallel_us``, ``machine_speedup``,
        ``shared_particles`` and ``n_particles``.
    """
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")
    repeats = check_int("repeats", repeats, 1)
    base = Simulation(scene, threads=1)
    base.settle()
    integ = VERLET if scene.integrator == "verlet" else LEAPFROG
    sims = {}
    for threads in (1, 2):
        s = Simulation.from_state(base.scene, base.positions, base.velocities, base.spins,
                                  2 * base.radii, threads=threads)
        s.step(200, vibrate=False)
        sims[threads] = s

    def run(sim, with_update):
        a = (sim.particles, sim.neighbours, sim.forces, sim.wall_arrays, sim.model,
             sim._kernel_friction, sim.stats)
        return lambda m: _steps_no_rebuild(m, with_update, *a, sim.t, integ)

    with kernel_threads(2):
        two = sims[2]
        row: dict[str, Any] = {
            "scene": scene.name, "n_particles": scene.n_particles,
            "shared_particles": int(two.neighbours.shared_list.shape[0]),
            "one_chunk_step_us": _best_us(run(sims[1], True), repeats),
            "two_chunk_sweep_us": _best_us(run(two, False), repeats),
            "two_chunk_step_us": _best_us(run(two, True), repeats)}
        row["engine_speedup"] = row["one_chunk_step_us"] / row["two_chunk_step_us"]
        out = np.ones(16)
        n = 2000
        per = _best_us(lambda m: _arithmetic_loop(m, n, out, False), 200) / 2
        n = max(1, int(n * 0.5 * row["one_chunk_step_us"] / per))
        turn = _best_us(lambda m: _arithmetic_loop(m, n, out, False), repeats)
        par = _best_us(lambda m: _arithmetic_loop(m, n, out, True), repeats)
    row.update(machine_chunk_us=turn / 2, machine_in_turn_us=turn, machine_parallel_us=par,
               machine_speedup=turn / par)
    return row
