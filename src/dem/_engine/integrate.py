"""Time integration: the thesis's centre-difference (leap-frog) scheme (2.13)
and velocity Verlet, run for many steps inside one compiled loop.

Leap-frog stores velocities at half steps: forces at ``x_n``, then
``v_{n+1/2} = v_{n-1/2} + dt a_n``, ``x_{n+1} = x_n + dt v_{n+1/2}``. Velocity
Verlet stores ``v_n``: half kick, drift, forces at ``x_{n+1}``, half kick. In
both, the velocity-dependent forces (dashpots, tangential springs) see the
velocity predicted to the force time, ``v + dt/2 a`` from the last
acceleration (``v_eval``), which keeps them second-order accurate.

Each step is two passes (numba ``prange`` over chunks, no atomics; one chunk
runs serially, without entering a parallel region):

1. :func:`sweep`, the force pass: thread ``c`` sweeps its chunk of the half
   pair list (index ranges or strips across the bed, whichever shares less:
   :func:`dem._engine.neighbors.split_work`) as a flat list of uint32 pairs
   (``nb.pair_i``, ``nb.pair_j``, in runs of consecutive rows:
   :func:`dem._engine.neighbors.pair_traversal`), then its particles' walls,
   adding forces and torques into its own buffer ``force[c]`` (wall totals in
   chunk-local arrays, copied out once): :func:`_sweep_segments`.
2. :func:`update`, the update pass over the particles (index ranges, one per
   chunk): each particle's force summed over the buffers in thread order
   (``force[0] + force[1] + ...``), which are cleared, and integrated
   (:func:`_update_range`, :func:`_advance`).

A particle's forces add up in the order of its chunk's rows whatever the
passes' layout: the pairs of row ``i`` come after every pair ``(r, i)`` of an
earlier row, and nothing adds to ``i`` after its own row's pairs and walls
(half list, ``j > i``, rows ascending within a chunk), so the pair loop can
run over all pairs before the walls. **Results depend on the chunk count**
(at the last bit in a step, which the chaotic bed grows to a particle
diameter within 1-2 cycles: runs with different chunk counts agree in their
statistics only) through the grouping of the buffers' sums, but are bitwise
reproducible for a fixed count, including across checkpoint/resume and
whatever OS threads run the chunks.

Until issue 28 (part B) the sweep looped over rows and their partners and
integrated every particle that no other chunk touches as soon as its row was
done, the few *shared* ones in a second pass; the separate passes give the
same bits at a lower cost (the fused update kept the particle state live
across the row loop; figures/bench_engine_ab_issue28b_*.json).

The loop rebuilds the neighbour lists when the fastest particle could have
moved half a skin (or a skin relative to the walls), moves the walls with the
drive, and stops early with a :class:`dem._engine.state.Status` when the run blows up.

A frictionless scene passes a :class:`dem._engine.state.Friction` whose torque
buffer has no columns, shape ``(T, 0)``: the kernels then skip the tangential
springs, spins and torques at run time (one branch per contact and particle,
taken the same way throughout a run). Until issue 28 it passed ``None`` and
numba compiled a second specialisation of every kernel without them: it ran
0.97-1.12x as fast as the full kernel on the same scene and doubled the
compile time (issue 28, items 3 and 6).
"""
from __future__ import annotations

import math

import numpy as np
from numba import prange

from .contact import TOUCH, closest_on_wall, contact, within_reach
from .jit import kernel
from .neighbors import min_image, rebuild
from .state import LEAPFROG, VERLET, Status

# The per-step wrappers (sweep, update) are
# inlined into run_steps in numba's IR (inline="always"): compiled as
# functions of their own, each one's finalisation took another 2-6 s (idle
# CPU) of the cold compile over the kernels it calls, for no run-time gain
# (issue 28, item 6: figures/bench_compile_kernels.py).
OK = int(Status.OK)
NOT_FINITE = int(Status.NOT_FINITE)
OVERLAP = int(Status.OVERLAP)
ESCAPED = int(Status.ESCAPED)

__all__ = ["run_steps", "sweep", "update", "LEAPFROG", "VERLET"]


@kernel(error_model="numpy")
def _check(pos, vel, periodic, box_w, y_low, y_high):
    for i in range(pos.shape[0]):
        for k in range(2):
            if not (math.isfinite(pos[i, k]) and math.isfinite(vel[i, k])):
                return NOT_FINITE
        if pos[i, 1] < y_low or pos[i, 1] > y_high:
            return ESCAPED
        if not periodic and (pos[i, 0] < -0.5 * box_w or pos[i, 0] > 1.5 * box_w):
            return ESCAPED
    return OK


@kernel(python=True, error_model="numpy", inline="always")
def sweep(p, nb, fb, walls, model, friction, t, dt, one_thread):
    """The force pass: contact forces of every pair (2.4)-(2.9) and
    particle-wall contact at time ``t`` into the per-thread buffers of ``fb``
    (zero on entry, except what the caller means to add to); springs advance
    by ``dt`` (0: evaluate only). Dashpots and springs see
    ``p.v_eval``/``p.w_eval``. Integrates nothing (:func:`update` does).
    ``one_thread``: the chunks run in turn on this thread, without entering
    a parallel region (the same bits; see :func:`_sweep_chunks`)."""
    consts = run_constants(model, t, dt)
    _sweep_chunks(p.pos, p.vel, p.v_eval, p.omega, p.radius, p.mass, nb.start, nb.pair_i,
                  nb.pair_j, nb.hist, nb.wstart, nb.wlist, nb.wall_hist, nb.wall_touch,
                  nb.segments, nb.seg_chunks, fb.force, fb.wall_force, fb.counts,
                  fb.wall_counts, friction.torque, walls.a, walls.b, walls.kind, model.periodic,
                  consts, one_thread)


# The parallel loops below take plain arrays, not bundles: inside a numba
# prange body, writes through the arrays of a NamedTuple argument are lost
# (numba 0.60-0.68), and tuples of scalars cannot be passed in at all.
# ``torque`` has no columns for a frictionless scene (``frictional`` below):
# the springs, spins and torques are then skipped at run time, in the same
# compiled code as a frictional scene's.

@kernel()
def run_constants(model, t, dt):
    """The run constants of one force sweep packed in one float64 array, in the
    order :func:`_sweep_segments` unpacks them (LAMMPS passes a params struct,
    ``GranNormalParams``): the pair and wall laws (kn, nu, ks, mu), the box
    period, the large-overlap level, the drive (a_v, a_h, omega), gravity, the
    time ``t``, the spring increment ``dt`` and the step ``model.dt``. Every
    value is a float64 already, so packing changes no bit (issue 25.5)."""
    a_v, a_h, w_d = model.drive
    kn_p, nu_p, ks_p, mu_p = model.pair
    kn_w, nu_w, ks_w, mu_w = model.wall
    gx, gy = model.gravity
    return np.array((kn_p, nu_p, ks_p, mu_p, kn_w, nu_w, ks_w, mu_w, model.box_w,
                     model.warn_overlap, a_v, a_h, w_d, gx, gy, t, dt, model.dt), np.float64)



@kernel(error_model="numpy")
def _relative_speed_bound(v_eval):
    """``((max vx - min vx) + (max vy - min vy)) (1 + 1e-9)`` over the
    predicted velocities: a bound on ``|dvx| + |dvy|`` of every pair, hence
    on ``|dv|``, with the rounding of the differences and sums (a few 1e-16
    relative) well inside the factor. The spread, not twice the largest
    speed: a bed that flies or rests as a block has nearly equal velocities,
    and its pairs, a fraction of a micrometre apart, are then still rejected
    (1.7 against 0.03 pairs per disc let through on Table 2.3 just after
    take-off)."""
    n = v_eval.shape[0]
    if n == 0:
        return 0.0
    lo_x = hi_x = v_eval[0, 0]
    lo_y = hi_y = v_eval[0, 1]
    for k in range(n):
        i = np.uint32(k)
        lo_x = min(lo_x, v_eval[i, 0])
        hi_x = max(hi_x, v_eval[i, 0])
        lo_y = min(lo_y, v_eval[i, 1])
        hi_y = max(hi_y, v_eval[i, 1])
    return ((hi_x - lo_x) + (hi_y - lo_y)) * (1.0 + 1e-9)


@kernel(error_model="numpy", parallel="prange")
def _sweep_chunks(pos, vel, v_eval, omega, radius, mass, start, pair_i, pair_j, hist, wstart,
                  wlist, wall_hist, wall_touch, segments, seg_chunks, force_buf, wall_force_buf,
                  counts, wall_counts, torque, wall_a, wall_b, wall_kind, periodic, consts,
                  one_thread):
    """:func:`_sweep_segments` for every chunk, one chunk per thread; one
    chunk runs directly, without entering a parallel region, and so do
    several with ``one_thread`` (the OS threads the load fallback of
    :func:`dem.simulation.os_threads` leaves a multi-chunk run: a parallel
    region on one thread cost a 1000-disc bed a fifth of its step). Each
    chunk writes only its own buffers, so the order of the chunks changes no
    bit.

    The chunk index goes to :func:`_sweep_segments` as a uint64 in both calls
    (a constant 0, and the prange index, which numba types int64 in one
    compilation of the loop and uint64 in another, each made their own
    specialisation of the sweep). Unsigned, it also indexes without the
    negative-index wrap."""
    n_chunks = seg_chunks.shape[0] - 1
    # the farthest any pair may reach this step beyond contact (see _sweep_segments)
    reach_max = 1.25 * (0.5 * consts[16]) * _relative_speed_bound(v_eval)
    if n_chunks == 1:
        _sweep_segments(np.uint64(0), seg_chunks[0], seg_chunks[1], reach_max, pos, vel, v_eval,
                        omega,
                        radius, mass, start, pair_i, pair_j, hist, wstart, wlist, wall_hist,
                        wall_touch, segments, force_buf, wall_force_buf, counts, wall_counts,
                        torque, wall_a, wall_b, wall_kind, periodic, consts)
        return
    if one_thread:                  # the chunks in turn: no parallel region
        for c in range(n_chunks):
            _sweep_segments(np.uint64(c), seg_chunks[c], seg_chunks[c + 1], reach_max, pos,
                            vel, v_eval, omega,
                            radius, mass, start, pair_i, pair_j, hist, wstart, wlist, wall_hist,
                            wall_touch, segments, force_buf, wall_force_buf, counts, wall_counts,
                            torque, wall_a, wall_b, wall_kind, periodic, consts)
        return
    for c in prange(n_chunks):
        _sweep_segments(np.uint64(c), seg_chunks[c], seg_chunks[c + 1], reach_max, pos, vel,
                        v_eval, omega,
                        radius, mass, start, pair_i, pair_j, hist, wstart, wlist, wall_hist,
                        wall_touch, segments, force_buf, wall_force_buf, counts, wall_counts,
                        torque, wall_a, wall_b, wall_kind, periodic, consts)


# The segments of one chunk: a plain (serial) compiled function, which the
# parallel loop calls once per chunk and a one-chunk run calls directly (no
# parallel region to enter each step).

@kernel(error_model="numpy")
def _sweep_segments(c, s_lo, s_hi, reach_max, pos, vel, v_eval, omega, radius, mass, start,
                    pair_i, pair_j,
                    hist, wstart, wlist, wall_hist, wall_touch, segments, force_buf,
                    wall_force_buf, counts, wall_counts, torque, wall_a, wall_b, wall_kind,
                    periodic, consts):
    """Forces of chunk ``c`` (row runs ``segments[s_lo:s_hi]``) into buffer
    ``c``: first the pairs of its rows, one flat loop over the uint32 pair
    list, then the walls of its particles (see :func:`sweep` for why this
    order adds up every particle's forces as a row-by-row sweep would).
    Wall totals stay local until the chunk is done: rows of the (T, W, 2)
    buffers are shorter than a cache line, and writing them on every wall
    contact would bounce the line between cores.

    ``reach_max`` bounds the reach of every pair beyond contact this step
    (:func:`dem._engine.contact.within_reach` with a bound on every pair's
    relative speed, :func:`_relative_speed_bound`): a pair farther than ``r_i + r_j +
    reach_max`` is rejected on positions and radii alone, before its
    velocities are loaded. It rejects only pairs the exact test rejects
    (rounding is monotonic and the bound is above every pair's reach), so
    no decision and no bit changes."""
    (kn_p, nu_p, ks_p, mu_p, kn_w, nu_w, ks_w, mu_w, box_w, warn, a_v, a_h, w_d, t, dt) = (
        consts[0], consts[1], consts[2], consts[3], consts[4], consts[5], consts[6], consts[7],
        consts[8], consts[9], consts[10], consts[11], consts[12], consts[15], consts[16])
    # frictionless at run time: a (T, 0) torque buffer (see dem._engine.state.Friction)
    frictional = torque.shape[1] != 0
    sn = math.sin(w_d * t)
    cs = math.cos(w_d * t) * w_d
    oxw = a_h * sn
    oyw = a_v * sn
    wvx = a_h * cs                       # wall velocity
    wvy = a_v * cs
    cm = math.cos(w_d * (t - 0.5 * dt)) * w_d
    wvx_half = a_h * cm                  # wall velocity at mid-step (tangential spring)
    wvy_half = a_v * cm
    n_walls = wall_kind.shape[0]
    wall_f = np.zeros((n_walls, 2))
    wall_n = np.zeros((n_walls, 2), np.int64)
    n_contacts = 0
    n_large = 0
    max_ratio = 0.0
    # ---- pairs (i, j > i), in two loops (LAMMPS KOKKOS's two passes): (a)
    # rejects the far pairs on positions and radii alone (reach_max) and lists
    # the rest; (b) tests those exactly (within_reach, on the predicted
    # velocities) and computes their contacts in list order, so each
    # particle's forces add up in the same order. Loop (a) is a few loads and
    # a compare per pair, without the contact code's registers. Indices are
    # unsigned: numba wraps every signed index it cannot prove non-negative
    # (a value loaded from an array) as Python's negative indexing, about 3
    # extra instructions per access and most of a far pair's cost (issue 28)
    n_pairs = 0
    for s in range(s_lo, s_hi):
        n_pairs += start[segments[s, 1]] - start[segments[s, 0]]
    near = np.empty(n_pairs, np.uint32)
    n_near = 0
    for s in range(s_lo, s_hi):          # (a) the pairs within reach_max, in order
        for k0 in range(start[segments[s, 0]], start[segments[s, 1]]):
            k = np.uint64(k0)
            i = pair_i[k]
            j = pair_j[k]
            dx = min_image(pos[j, 0] - pos[i, 0], box_w, periodic)
            dy = pos[j, 1] - pos[i, 1]
            far = radius[i] + radius[j] + reach_max
            if dx * dx + dy * dy >= far * far:
                if frictional:
                    if hist[k] != 0.0:
                        hist[k] = 0.0     # (write only when needed: memory traffic)
                continue
            near[n_near] = k0
            n_near += 1
    for q in range(n_near):              # (b) their contacts, in the same order
        k = np.uint64(near[q])
        i = pair_i[k]
        j = pair_j[k]
        ri = radius[i]
        rj = radius[j]
        dx = min_image(pos[j, 0] - pos[i, 0], box_w, periodic)
        dy = pos[j, 1] - pos[i, 1]
        dvx = v_eval[j, 0] - v_eval[i, 0]
        dvy = v_eval[j, 1] - v_eval[i, 1]
        if not within_reach(dx, dy, ri + rj, dvx, dvy, dt):
            if frictional:
                if hist[k] != 0.0:
                    hist[k] = 0.0     # (write only when needed: memory traffic)
            continue
        wi = 0.0
        wj = 0.0
        spring = 0.0
        if frictional:
            wi = omega[i]
            wj = omega[j]
            spring = hist[k]
        state, fx, fy, fs, s_new, ai, aj, ratio = contact(
            dx, dy, ri + rj, min(ri, rj), ri, rj, 0.5, dvx, dvy,
            vel[j, 0] - vel[i, 0], vel[j, 1] - vel[i, 1], mass[i], mass[j],
            wi, wj, kn_p, nu_p, ks_p, mu_p, spring, dt, frictional,
            vel[j, 0] - vel[i, 0], vel[j, 1] - vel[i, 1])
        if state == TOUCH:
            max_ratio = max(max_ratio, ratio)
            if ratio > warn:
                n_large += 1
            n_contacts += 1
        if frictional:
            hist[k] = s_new
            torque[c, i] += ai * fs
            torque[c, j] += aj * fs
        force_buf[c, i, 0] += fx
        force_buf[c, i, 1] += fy
        force_buf[c, j, 0] -= fx
        force_buf[c, j, 1] -= fy
    # ---- walls of the chunk's particles
    for s in range(s_lo, s_hi):
        for i0 in range(segments[s, 0], segments[s, 1]):
            i = np.uint32(i0)
            kw_lo = wstart[i]
            kw_hi = wstart[i + 1]
            if kw_lo == kw_hi:
                continue
            xi = pos[i, 0]
            yi = pos[i, 1]
            ri = radius[i]
            wi = 0.0
            if frictional:
                wi = omega[i]
            for kw0 in range(kw_lo, kw_hi):
                kw = np.uint64(kw0)
                w = np.uint32(wlist[kw])
                kind = wall_kind[w]
                cx, cy = closest_on_wall(xi, yi, wall_a[w, 0] + oxw, wall_a[w, 1] + oyw,
                                         wall_b[w, 0] + oxw, wall_b[w, 1] + oyw, kind)
                dx = min_image(cx - xi, box_w, periodic) if kind == 0 else cx - xi
                dy = cy - yi
                dvx = wvx - v_eval[i, 0]
                dvy = wvy - v_eval[i, 1]
                if not within_reach(dx, dy, ri, dvx, dvy, dt):
                    if wall_touch[i, w] != 0:
                        wall_touch[i, w] = 0
                    if frictional:
                        if wall_hist[i, w] != 0.0:
                            wall_hist[i, w] = 0.0
                    continue
                spring = 0.0
                if frictional:
                    spring = wall_hist[i, w]
                state, fx, fy, fs, s_new, ai, aj, ratio = contact(
                    dx, dy, ri, ri, ri, 0.0, 1.0, dvx, dvy, wvx - vel[i, 0], wvy - vel[i, 1],
                    mass[i], math.inf, wi, 0.0, kn_w, nu_w, ks_w, mu_w, spring, dt, frictional,
                    wvx_half - vel[i, 0], wvy_half - vel[i, 1])
                if state == TOUCH:                 # contact and collision counts per wall
                    wall_n[w, 0] += 1
                    if wall_touch[i, w] == 0 and dt > 0.0:
                        wall_n[w, 1] += 1
                    wall_touch[i, w] = 1
                    max_ratio = max(max_ratio, ratio)
                    if ratio > warn:
                        n_large += 1
                    n_contacts += 1
                else:
                    wall_touch[i, w] = 0
                if frictional:
                    wall_hist[i, w] = s_new
                    torque[c, i] += ai * fs
                force_buf[c, i, 0] += fx
                force_buf[c, i, 1] += fy
                wall_f[w, 0] -= fx
                wall_f[w, 1] -= fy
    for w in range(n_walls):
        wall_force_buf[c, w, 0] += wall_f[w, 0]
        wall_force_buf[c, w, 1] += wall_f[w, 1]
        wall_counts[c, w, 0] = wall_n[w, 0]
        wall_counts[c, w, 1] = wall_n[w, 1]
    counts[c, 0] = n_contacts
    counts[c, 1] = n_large
    counts[c, 2] = max_ratio


OPENING = 3      # _advance mode: Verlet's opening half kick and drift (a call's first step)


@kernel(python=True, error_model="numpy", inline="always")
def _kick(vx, vy, w, kick, ax, ay, al, frictional):
    """``v += kick a`` (and the spin ``w`` when ``frictional``)."""
    vx += kick * ax
    vy += kick * ay
    if frictional:
        w += kick * al
    return vx, vy, w


@kernel(python=True, error_model="numpy", inline="always")
def _advance(x, y, vx, vy, w, vx_pred, vy_pred, w_pred, m, inertia, fx, fy, tq, gx, gy, dt,
             periodic, box_w, integrator, last, frictional):
    """Integrate one particle with its complete contact force ``(fx, fy)`` and
    torque ``tq``: leap-frog (2.13); Verlet's closing half kick followed
    (unless ``last``) by the next step's half kick; OPENING, one half kick.
    Then (not after a ``last`` Verlet update) the drift ``x += dt v`` and the
    velocities predicted to the next force time, ``v + dt/2 a``; x wraps in a
    periodic box. Takes and returns the particle's ``(x, y, vx, vy, w,
    vx_pred, vy_pred, w_pred)`` as scalars (see :func:`_update_range`)."""
    h = 0.5 * dt
    ax = fx / m + gx
    ay = fy / m + gy
    al = 0.0
    if frictional:
        al = tq / inertia
    if integrator == LEAPFROG:
        vx, vy, w = _kick(vx, vy, w, dt, ax, ay, al, frictional)                 # (2.13)
    else:
        if integrator == VERLET:
            vx, vy, w = _kick(vx, vy, w, h, ax, ay, al, frictional)              # closing half
        if integrator == OPENING or not last:
            vx, vy, w = _kick(vx, vy, w, h, ax, ay, al, frictional)              # opening half
    if integrator != VERLET or not last:
        x += dt * vx
        y += dt * vy
        vx_pred = vx + h * ax
        vy_pred = vy + h * ay
        if frictional:
            w_pred = w + h * al
        if periodic:
            x -= box_w * math.floor(x / box_w)
    return x, y, vx, vy, w, vx_pred, vy_pred, w_pred



# The update pass. Its kick/drift helpers take and return scalars: an inlined
# helper that takes arrays makes numba increment and decrement each array's
# reference count on every call (18 atomic operations per particle update,
# more than the update itself).

@kernel(error_model="numpy")
def _sum_buffers(lo, hi, force_buf, torque):
    """Particles ``lo..hi-1``: the per-thread buffers summed into buffer 0 in
    thread order (``force[0] + force[1] + ...``), the others cleared. With
    one buffer there is nothing to do, and :func:`_update_chunks` does not
    call it: the update loop itself then has no loop over buffers (which
    cost it about 3 of its 10 ns per particle)."""
    frictional = torque.shape[1] != 0
    if force_buf.shape[0] == 2:          # two buffers (two threads): no loop over buffers
        for k in range(lo, hi):
            i = np.uint32(k)
            force_buf[0, i, 0] += force_buf[1, i, 0]
            force_buf[0, i, 1] += force_buf[1, i, 1]
            force_buf[1, i, 0] = 0.0
            force_buf[1, i, 1] = 0.0
        if frictional:
            for k in range(lo, hi):
                i = np.uint32(k)
                torque[0, i] += torque[1, i]
                torque[1, i] = 0.0
        return
    for k in range(lo, hi):
        i = np.uint32(k)
        fx = force_buf[0, i, 0]
        fy = force_buf[0, i, 1]
        for c in range(1, force_buf.shape[0]):
            fx += force_buf[c, i, 0]
            fy += force_buf[c, i, 1]
            force_buf[c, i, 0] = 0.0
            force_buf[c, i, 1] = 0.0
        force_buf[0, i, 0] = fx
        force_buf[0, i, 1] = fy
        if frictional:
            tq = torque[0, i]
            for c in range(1, torque.shape[0]):
                tq += torque[c, i]
                torque[c, i] = 0.0
            torque[0, i] = tq


@kernel(error_model="numpy")
def _update_range(lo, hi, pos, vel, v_eval, omega, w_eval, mass, inertia, force_buf, torque,
                  gx, gy, dt, periodic, box_w, integrator, last):
    """Particles ``lo..hi-1``: their complete force and torque read from
    buffer 0 (cleared; :func:`_sum_buffers` has added the other threads'),
    then :func:`_advance`. After a ``last`` Verlet update the force stays in
    buffer 0 (the next call starts from it). Returns the largest speed
    squared."""
    frictional = torque.shape[1] != 0      # a (T, 0) buffer: frictionless (see sweep)
    v2_max = 0.0
    for k in range(lo, hi):
        i = np.uint32(k)                 # unsigned: no negative-index wrap (see _sweep_segments)
        fx = force_buf[0, i, 0]
        fy = force_buf[0, i, 1]
        force_buf[0, i, 0] = 0.0
        force_buf[0, i, 1] = 0.0
        tq = 0.0
        spin = 0.0
        spin_pred = 0.0
        if frictional:
            tq = torque[0, i]
            torque[0, i] = 0.0
            spin = omega[i]
            spin_pred = w_eval[i]
        x, y, vx, vy, spin, vx_pred, vy_pred, spin_pred = _advance(
            pos[i, 0], pos[i, 1], vel[i, 0], vel[i, 1], spin, v_eval[i, 0], v_eval[i, 1],
            spin_pred, mass[i], inertia[i], fx, fy, tq, gx, gy, dt, periodic, box_w, integrator,
            last, frictional)
        pos[i, 0] = x
        pos[i, 1] = y
        vel[i, 0] = vx
        vel[i, 1] = vy
        v_eval[i, 0] = vx_pred
        v_eval[i, 1] = vy_pred
        if frictional:
            omega[i] = spin
            w_eval[i] = spin_pred
        if integrator == VERLET and last:                  # keep F_{n+1} for the next call
            force_buf[0, i, 0] = fx
            force_buf[0, i, 1] = fy
            if frictional:
                torque[0, i] = tq
        v2_max = max(v2_max, vx * vx + vy * vy)
    return v2_max


@kernel(error_model="numpy")
def _update_chunk(c, n_chunks, pos, vel, v_eval, omega, w_eval, mass, inertia, force_buf,
                  torque, gx, gy, dt, periodic, box_w, integrator, last):
    """Range ``c`` of ``n_chunks`` equal index ranges: its buffers summed
    (:func:`_sum_buffers`), then integrated (:func:`_update_range`); returns
    its largest speed squared."""
    n = pos.shape[0]
    lo = np.int64(n * c // n_chunks)
    hi = np.int64(n * (c + 1) // n_chunks)
    _sum_buffers(lo, hi, force_buf, torque)
    return _update_range(lo, hi, pos, vel, v_eval, omega, w_eval, mass, inertia, force_buf,
                         torque, gx, gy, dt, periodic, box_w, integrator, last)


@kernel(error_model="numpy", parallel="prange")
def _update_chunks(v2, pos, vel, v_eval, omega, w_eval, mass, inertia, force_buf, torque, gx,
                   gy, dt, periodic, box_w, integrator, last, one_thread):
    """:func:`_sum_buffers` and :func:`_update_range` over ``T`` index ranges
    of equal length, one per thread (``T`` = the buffers' count; one runs
    :func:`_update_range` directly, without a parallel region, and with
    ``one_thread`` the ranges run in turn, as in :func:`_sweep_chunks`); ``v2[c]``
    receives range ``c``'s largest speed squared. Each particle's sum is the
    same whichever thread takes it. Returns the largest."""
    n = pos.shape[0]
    n_chunks = force_buf.shape[0]
    if n_chunks == 1:
        return _update_range(np.int64(0), np.int64(n), pos, vel, v_eval, omega, w_eval, mass,
                             inertia, force_buf, torque, gx, gy, dt, periodic, box_w,
                             integrator, last)
    if one_thread:                  # the ranges in turn: no parallel region
        for c in range(n_chunks):
            v2[c] = _update_chunk(c, n_chunks, pos, vel, v_eval, omega, w_eval, mass, inertia,
                                  force_buf, torque, gx, gy, dt, periodic, box_w, integrator,
                                  last)
    else:
        for c in prange(n_chunks):
            v2[c] = _update_chunk(c, n_chunks, pos, vel, v_eval, omega, w_eval, mass, inertia,
                                  force_buf, torque, gx, gy, dt, periodic, box_w, integrator,
                                  last)
    v2_max = 0.0
    for c in range(n_chunks):
        v2_max = max(v2_max, v2[c])
    return v2_max


@kernel(python=True, error_model="numpy", inline="always")
def update(p, fb, friction, model, integrator, last, one_thread):
    """The update pass: every particle's buffers summed and integrated
    (:func:`_update_chunks`; ``one_thread`` as in :func:`sweep`); returns the
    largest speed squared."""
    gx, gy = model.gravity
    return _update_chunks(fb.counts[:, 3], p.pos, p.vel, p.v_eval, p.omega, p.w_eval, p.mass,
                          p.inertia, fb.force, friction.torque, gx, gy, model.dt,
                          model.periodic, model.box_w, integrator, last, one_thread)


@kernel(error_model="numpy")
def _reduce_counts(fb, stats):
    """Per-thread contact counts and wall forces -> totals of this step."""
    n_contacts = 0
    n_large = 0
    max_ratio = 0.0
    for c in range(fb.counts.shape[0]):
        n_contacts += int(fb.counts[c, 0])
        n_large += int(fb.counts[c, 1])
        max_ratio = max(max_ratio, fb.counts[c, 2])
    for w in range(fb.total_wall_force.shape[0]):
        for k in range(2):
            s = fb.wall_force[0, w, k]
            for c in range(1, fb.wall_force.shape[0]):
                s += fb.wall_force[c, w, k]
            fb.total_wall_force[w, k] = s
    fb.wall_force[:, :, :] = 0.0
    for w in range(fb.wall_contacts.shape[0]):
        touching = 0
        begun = 0
        for c in range(fb.wall_counts.shape[0]):
            touching += fb.wall_counts[c, w, 0]
            begun += fb.wall_counts[c, w, 1]
        fb.wall_contacts[w] = touching
        fb.wall_collisions[w] += begun
    stats.large_overlaps[0] += n_large
    stats.max_overlap[0] = max(stats.max_overlap[0], max_ratio)
    stats.contacts[0] = n_contacts
    return max_ratio


@kernel(python=True, error_model="numpy")
def run_steps(n_steps, t, integrator, valid, p, nb, fb, walls, model, friction, stats,
              one_thread):
    """Advance the state in place by up to ``n_steps`` steps from time ``t``
    (``one_thread``: several force chunks run in turn on this thread, as the
    load fallback runs them; the same bits, see :func:`_sweep_chunks`).

    State between calls: leap-frog keeps ``v_eval``/``w_eval`` (the predicted
    velocities for the next force evaluation) and zeroed force buffers;
    Verlet keeps the last contact forces in buffer 0. ``valid`` says whether
    that state exists (False on a fresh start).

    ``stats`` accumulates rebuilds, contacts above ``warn_overlap`` (summed
    over steps), the largest overlap ratio, the contact count of the last
    step and the steps taken; ``fb.total_wall_force`` holds the last step's
    force on each wall.

    Returns ``(status, steps_done, t, nb)``: the neighbour bundle is returned
    because a rebuild replaces its arrays.
    """
    n = p.pos.shape[0]
    a_v, a_h, w_d = model.drive
    dt = model.dt
    skin = model.skin
    wall_speed = (abs(a_h) + abs(a_v)) * w_d
    # rebuild bound: the fastest particle's travel since the last build bounds
    # every displacement; rebuild before it reaches skin/2 (pairs) or a skin
    # relative to the walls. Start from the exact displacements.
    ox0 = a_h * math.sin(w_d * t) - nb.offset_built[0]
    oy0 = a_v * math.sin(w_d * t) - nb.offset_built[1]
    travel = 0.0
    rel = 0.0
    for i in range(n):
        dx = min_image(p.pos[i, 0] - nb.pos_built[i, 0], model.box_w, model.periodic)
        dy = p.pos[i, 1] - nb.pos_built[i, 1]
        travel = max(travel, math.sqrt(dx * dx + dy * dy))
        rel = max(rel, math.sqrt((dx - ox0) ** 2 + (dy - oy0) ** 2))
    wall_travel = max(0.0, rel - travel)
    need_rebuild = not valid or travel > 0.5 * skin or travel + wall_travel > skin

    if not valid:
        for i in range(n):     # loops, not slice copies: no broadcast checks to compile
            p.v_eval[i, 0] = p.vel[i, 0]
            p.v_eval[i, 1] = p.vel[i, 1]
            p.w_eval[i] = p.omega[i]
        fb.force[:, :, :] = 0.0
        friction.torque[:, :] = 0.0
    # One loop, with one call site each of rebuild, sweep and update (every
    # inlined call site is typed and lowered again on a cold compile: issue
    # 28, item 6). Verlet starts at step -1, the opening: the rebuild check,
    # F_0 when there is no state (no spring increment, no counts), and the
    # half kick and drift (OPENING); the same operations in the same order as
    # a separate opening block.
    for step in range(-1 if integrator == VERLET else 0, n_steps):
        opening = step < 0
        last = step == n_steps - 1
        if need_rebuild:
            nb = rebuild(p.pos, p.radius, nb, walls, skin, model.periodic, model.box_w,
                         a_h * math.sin(w_d * t), a_v * math.sin(w_d * t))
            travel = 0.0
            wall_travel = 0.0
            stats.rebuilds[0] += 1
        max_ratio = 0.0
        if not (opening and valid):
            sweep(p, nb, fb, walls, model, friction, t, 0.0 if opening else dt,
                  one_thread)                                          # the force pass
            if opening:
                fb.wall_force[:, :, :] = 0.0          # F_0 only: no wall totals, no counts
            else:
                max_ratio = _reduce_counts(fb, stats)
        v2_max = update(p, fb, friction, model, np.int64(OPENING) if opening else integrator,
                        last and not opening, one_thread)              # the update pass
        if opening or integrator == LEAPFROG or not last:
            t += dt
            travel += math.sqrt(v2_max) * dt
            wall_travel += wall_speed * dt
            need_rebuild = travel > 0.5 * skin or travel + wall_travel > skin
        if opening:
            continue
        stats.steps[0] += 1
        if max_ratio > model.blowup_overlap:
            return OVERLAP, step + 1, t, nb
        if step % 64 == 63 or last:
            st = _check(p.pos, p.vel, model.periodic, model.box_w,
                        model.y_low + a_v * math.sin(w_d * t), model.y_high)
            if st != OK:
                return st, step + 1, t, nb
    return OK, n_steps, t, nb
