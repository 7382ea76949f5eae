"""Contact forces (thesis eqs. 2.2-2.9, 2.11), compiled with numba.

Per contact of particle i with j (or a wall), ``n`` points from i to j,
``s`` is ``n`` turned by +90 degrees (``n x s = k``), ``Delta`` the overlap (2.2).

* Normal (2.4): ``F_n = (-k_n Delta + nu_n (dv . n)) n`` on i; the linear
  spring-dashpot is not clipped, so a collision's restitution is exactly (2.17).
  Contacts that begin or end within a step get the step-averaged force of
  :func:`onset_force` (pairs up to ``0.625 |v| dt`` apart are included).
* Tangential (2.6)-(2.9): the spring ``delta_s`` integrates the relative
  tangential velocity at the contact (2.5), ``F_s = k_s delta_s s``, and is
  reset to ``mu |F_n| / k_s`` (keeping its sign) whenever the spring force
  exceeds Coulomb's limit. The increment of a step uses the velocities at the
  middle of that step (the stored half-step velocities and spins, the wall's
  velocity at ``t - dt/2``): a centred, undamped integration of (2.7), as the
  thesis's model (no tangential dashpot) and LAMMPS. (The predicted
  end-of-step velocities, used up to 2026-12, acted as a numerical tangential
  dashpot ``k_s dt / 2``: damping ratio 0.03-0.11 at the thesis's time step.)
* Torque (2.11) on *both* bodies, with lever arms from each centre to the
  point where the force acts: for a pair, the middle of the overlap
  (``r_i - Delta/2``, ``r_j - Delta/2``; the arms add up to the centre
  distance, so total angular momentum is conserved exactly); for a wall, the
  wall's surface (``r_i - Delta``: the wall is the rigid body, the contact
  point lies on its line). (2.5)/(2.11) write ``r_i``, which differs by
  ``Delta/2`` or ``Delta`` (0.5 % or 1 % of r at the thesis's 1 % overlap).
  Both cases are one routine, :func:`contact`, with ``arm_share`` 1/2 or 1.

:func:`contact` is the one contact routine for particle pairs and walls; the
sweep of :mod:`dem._engine.integrate` calls it for every pair and wall candidate. It
takes and returns scalars only and is compiled once, then inlined by LLVM at
both call sites (``forceinline``); until issue 28 (item 6) numba inlined it in
its own IR (``inline="always"``), which typed and lowered it twice on a cold
compile. The small helpers stay inlined in numba's IR. For a frictionless
scene the sweep passes ``frictional=False`` at run time, which skips the
tangential spring, its history and the torques.

Contact laws are :class:`dem._engine.state.ContactLaw` tuples ``(kn, nu, ks, mu)``.
"""
from __future__ import annotations

import math

from .jit import kernel


@kernel(python=True, error_model="numpy", inline="always")
def normal_force(delta, vn, kn, nu):
    """Normal force (2.4) on i along n: ``-k_n Delta + nu v_n``, with ``vn`` the
    normal relative velocity ``(v_j - v_i) . n`` predicted to the force time."""
    return -kn * delta + nu * vn


@kernel(python=True, error_model="numpy", inline="always")
def at_touch_or_separation(delta, vn, dt):
    """Whether the contact may start or end within the step's impulse interval
    ``t_n +- dt/2`` (overlap changing at rate ``-v_n``; 25 % margin for the
    symmetric velocity of :func:`onset_force`)."""
    return delta < 0.625 * abs(vn) * dt


@kernel(python=True, error_model="numpy", inline="always")
def onset_force(delta, vn_half, inv_mass, kn, nu, dt):
    """Normal force (2.4) averaged over the impulse interval of a step in which
    the contact starts or ends.

    The dashpot acts for the fraction ``phi`` of the interval in contact and
    the spring for the matching triangle, ``-k_n (Delta + |v_n| dt/2) phi / 2``.
    ``v_n`` is the time-symmetric ``vn_half - (dt/2) F / m*`` (``vn_half`` from
    the stored half-step velocities, ``inv_mass = 1/m*``), solved by three
    fixed-point sweeps, each contracting by ~(w dt)^2/4. Touch and separation
    are then treated alike: for e = 1 the energy error of a collision has zero
    mean, about 3e-5..7e-5 rms at 14 steps per contact and O(dt^4), instead of
    an O(dt^2) bias; restitution converges at second order.
    """
    f = 0.0
    v = vn_half
    for _ in range(3):
        half = 0.5 * abs(v) * dt
        if delta >= half:
            f = -kn * delta + nu * v
        elif delta <= -half:
            f = 0.0
        else:
            frac = (delta + half) / (2.0 * half)
            f = -0.5 * kn * (delta + half) * frac + nu * v * frac
        v = vn_half - 0.5 * dt * f * inv_mass
    return f


@kernel(python=True, error_model="numpy", inline="always")
def closest_on_wall(px, py, ax, ay, bx, by, kind):
    """Closest point of a wall (segment, or infinite line for kind == 1)."""
    tx = bx - ax
    ty = by - ay
    lam = ((px - ax) * tx + (py - ay) * ty) / (tx * tx + ty * ty)
    if kind == 0:
        if lam < 0.0:
            lam = 0.0
        elif lam > 1.0:
            lam = 1.0
    return ax + lam * tx, ay + lam * ty


@kernel(python=True, error_model="numpy", inline="always")
def tangential_force(spring, vt, dt, ks, mu, fn):
    """Tangential spring (2.6)-(2.7) capped by Coulomb friction (2.8)-(2.9).

    ``spring`` is the stored extension ``delta_s``, ``vt`` the relative
    tangential velocity at the contact (2.5). Returns ``(F_s, new spring)``;
    when sliding, the spring is reset to ``mu |F_n| / k_s`` with its sign.
    """
    s = spring + vt * dt                                                # (2.7)
    fs = ks * s                                                         # (2.6)
    lim = mu * abs(fn)
    if abs(fs) > lim:                                                   # (2.8)
        fs = lim if fs > 0.0 else -lim
        s = fs / ks if ks > 0.0 else 0.0                                # (2.9)
    return fs, s


FAR = 0        # beyond reach this step (within_reach False): no force, history cleared
NEAR = 1       # within reach (the contact may start inside the step), not touching
TOUCH = 2      # overlapping


@kernel(python=True, error_model="numpy", inline="always")
def within_reach(dx, dy, rs, dvx, dvy, dt):
    """Whether a pair (or a wall) at separation ``(dx, dy)`` with contact
    distance ``rs`` and predicted relative velocity ``(dvx, dvy)`` touches or
    may touch within the step (:func:`onset_force`'s reach, ``1.25 |dv|
    dt/2``). False is FAR: the sweep tests this before :func:`contact`, so
    that a far pair costs only the loads it needs.

    A far pair is first rejected without the square root, on the bound
    ``|dv| <= (|dvx| + |dvy|) (1 + 1e-12)``: its reach is never below the
    exact one (the factor covers the rounding of ``sqrt`` and the products),
    so the bound rejects only pairs the exact test rejects too, and every
    decision, hence every bit of a trajectory, is the exact test's."""
    d2 = dx * dx + dy * dy
    if d2 < rs * rs:
        return True
    bound = rs + 1.25 * (0.5 * dt) * ((abs(dvx) + abs(dvy)) * (1.0 + 1e-12))
    if d2 >= bound * bound:
        return False
    reach = rs + 1.25 * (0.5 * dt) * math.sqrt(dvx * dvx + dvy * dvy)
    return d2 < reach * reach


@kernel(error_model="numpy", forceinline=True)
def contact(dx, dy, rs, r_small, r_i, r_j, arm_share, dvx, dvy, dvx_half, dvy_half, m_i, m_j,
            w_i_half, w_j_half, kn, nu, ks, mu, spring, dt, frictional, dvx_t, dvy_t):
    """Force of one contact on body i: normal (2.4), tangential (2.5)-(2.9).

    The caller has found the pair within reach (:func:`within_reach`; the
    sweep tests it first, so that a far pair costs only its loads, and since
    issue 28 part B the test is not made twice).

    Parameters
    ----------
    dx, dy : separation from i's centre to j's centre (pair) or to the
        closest wall point (wall) [m].
    rs : contact distance ``r_i + r_j`` (pair) or ``r_i`` (wall).
    r_small : radius the overlap ratio refers to (``min(r_i, r_j)`` or ``r_i``).
    r_i, r_j : radii for the lever arms (``r_j = 0`` for a wall).
    arm_share : lever arms ``r - arm_share Delta``: 1/2 for pairs, 1 for walls.
    dvx, dvy : relative velocity ``v_j - v_i`` predicted to the force time
        (the normal dashpot).
    dvx_half, dvy_half : the same from the stored half-step velocities, i.e. at
        the middle of the step that ends at the force time (the onset average).
    m_i, m_j : masses (``m_j = inf`` for a wall); ``1/m* = 1/m_i + 1/m_j``.
    w_i_half, w_j_half : spins at the middle of the step (``w_j_half = 0`` for
        a wall).
    kn, nu, ks, mu : the contact law (:class:`dem._engine.state.ContactLaw`).
    spring : stored tangential extension ``delta_s`` [m].
    dt : step [s] (0 for a force evaluation without spring increment).
    frictional : compile-time constant in practice (see module notes).
    dvx_t, dvy_t : relative velocity at the middle of the step (half-step
        velocities; a wall's at ``t - dt/2``): the tangential spring increment.

    Returns
    -------
    state, fx, fy, fs, spring, arm_i, arm_j, ratio
        ``state`` NEAR / TOUCH; the force on i (x, y); the tangential
        force (along ``s``, for the torques ``arm * fs``); the new spring;
        the lever arms; the overlap in ``r_small``.
    """
    d2 = dx * dx + dy * dy
    touching = d2 < rs * rs
    d = math.sqrt(d2)
    nx = dx / d
    ny = dy / d
    delta = rs - d
    vn = dvx * nx + dvy * ny
    if at_touch_or_separation(delta, vn, dt):                          # along n, on i
        fn = onset_force(delta, dvx_half * nx + dvy_half * ny, 1.0 / m_i + 1.0 / m_j, kn, nu, dt)
    else:
        fn = normal_force(delta, vn, kn, nu)
    fx = fn * nx
    fy = fn * ny
    ratio = delta / r_small if touching else 0.0
    fs = 0.0
    s_new = 0.0
    arm_i = 0.0
    arm_j = 0.0
    if frictional:
        arm_i = r_i - arm_share * delta
        arm_j = r_j - arm_share * delta
        if touching:       # (2.5), at mid-step: the spring (2.7) is integrated centred
            vt = -dvx_t * ny + dvy_t * nx - (w_j_half * arm_j + w_i_half * arm_i)
            fs, s_new = tangential_force(spring, vt, dt, ks, mu, fn)
        fx -= fs * ny
        fy += fs * nx
    return (TOUCH if touching else NEAR), fx, fy, fs, s_new, arm_i, arm_j, ratio
