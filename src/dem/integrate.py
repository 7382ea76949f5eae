"""Time integration: the thesis's centre-difference (leap-frog) scheme (2.13)
and velocity Verlet, run for many steps inside one compiled loop.

Leap-frog stores velocities at half steps: forces at ``x_n`` (dashpots with
``v_{n-1/2}``), then ``v_{n+1/2} = v_{n-1/2} + dt a_n``,
``x_{n+1} = x_n + dt v_{n+1/2}``. Velocity Verlet stores ``v_n``: half kick,
drift, forces at ``x_{n+1}`` (dashpots with the half-step velocity), half kick.

The loop rebuilds the neighbour list when needed, moves the walls with the
drive, and stops early with an error code when the run blows up:
``OK`` (0), ``NOT_FINITE`` (1), ``OVERLAP`` (2: an overlap above
``blowup_overlap`` radii) or ``ESCAPED`` (3: a particle left the domain).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from .contact import forces_frictionless, forces_full
from .neighbors import build_pairs, build_wall_candidates, carry_history, needs_rebuild

LEAPFROG = 0
VERLET = 1
OK = 0
NOT_FINITE = 1
OVERLAP = 2
ESCAPED = 3
STATUS = ("ok", "non-finite position or velocity", "runaway overlap", "particle left the domain")


@njit(cache=True)
def _forces(pos, vel_in, omega_in, radius, mass, inertia, force, torque, start, partner, hist,
            wstart, wlist, wall_a, wall_b, wall_kind, wall_hist, wall_force, t, drive, gravity, pp, pw,
            periodic, box_w, frictional, dt_hist, warn_overlap, vel, omega, predict):
    """Forces at time t. Dashpots and tangential springs see the velocities
    predicted at t from the stored (half-step) ones and the previous force,
    ``v + dt/2 F/m`` (``predict``), which makes them second-order accurate;
    ``vel``/``omega`` are scratch arrays for that prediction."""
    a, a_h, w = drive
    if predict:
        h = 0.5 * dt_hist
        for i in range(pos.shape[0]):
            vel[i, 0] = vel_in[i, 0] + h * force[i, 0] / mass[i]
            vel[i, 1] = vel_in[i, 1] + h * force[i, 1] / mass[i]
            omega[i] = omega_in[i] + h * torque[i] / inertia[i]
    else:
        vel[:, :] = vel_in
        omega[:] = omega_in
    s = math.sin(w * t)
    c = math.cos(w * t) * w
    force[:, :] = 0.0
    torque[:] = 0.0
    wall_force[:, :] = 0.0
    if frictional:
        res = forces_full(pos, vel, omega, radius, force, torque, start, partner, hist,
                          wstart, wlist, wall_a, wall_b, wall_kind, wall_hist, a_h * s, a * s, a_h * c, a * c,
                          wall_force, pp, pw, periodic, box_w, dt_hist, warn_overlap)
    else:
        res = forces_frictionless(pos, vel, radius, force, start, partner, wstart, wlist,
                                  wall_a, wall_b, wall_kind, a_h * s, a * s, a_h * c, a * c,
                                  wall_force, pp, pw, periodic, box_w, dt_hist, warn_overlap)
    gx, gy = gravity
    for i in range(pos.shape[0]):
        force[i, 0] += mass[i] * gx
        force[i, 1] += mass[i] * gy
    return res


@njit(cache=True)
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


@njit(cache=True)
def run_steps(n_steps, t, dt, integrator, pos, vel, omega, radius, mass, inertia, force, torque,
              start, partner, hist, pos_built, wstart, wlist, offset_built, wall_a, wall_b, wall_kind, wall_hist, wall_force,
              drive, gravity, pp, pw, periodic, box_w, skin, frictional, forces_valid,
              warn_overlap, blowup_overlap, y_low, y_high, stats):
    """Advance the state in place by up to ``n_steps`` steps.

    ``stats`` (float64[5]) accumulates: rebuilds, steps with large overlaps
    (count of contacts above ``warn_overlap``), the largest overlap ratio, the
    contact count of the last step, and steps taken.

    Returns ``(status, steps_done, t, start, partner, hist, wstart, wlist)`` --
    the neighbour arrays are returned because a rebuild replaces them;
    ``offset_built`` (the wall offset at the last build) is updated in place.
    """
    n = pos.shape[0]
    res = (0, 0, 0.0)
    v_eval = np.empty_like(vel)
    w_eval = np.empty_like(omega)
    if integrator == VERLET and not forces_valid:
        res = _forces(pos, vel, omega, radius, mass, inertia, force, torque, start, partner, hist,
                      wstart, wlist, wall_a, wall_b, wall_kind, wall_hist, wall_force, t, drive, gravity, pp, pw,
                      periodic, box_w, frictional, 0.0, warn_overlap, v_eval, w_eval, False)
        forces_valid = True
    for step in range(n_steps):
        if integrator == LEAPFROG:
            ox = drive[1] * math.sin(drive[2] * t)
            oy = drive[0] * math.sin(drive[2] * t)
            if needs_rebuild(pos, pos_built, skin, periodic, box_w, ox - offset_built[0],
                             oy - offset_built[1]):
                new_start, new_partner = build_pairs(pos, radius, skin, periodic, box_w)
                hist = carry_history(start, partner, hist, new_start, new_partner)
                start = new_start
                partner = new_partner
                wstart, wlist = build_wall_candidates(pos, radius, wall_a, wall_b, wall_kind,
                                                      ox, oy, skin, wall_hist)
                pos_built[:, :] = pos
                offset_built[0] = ox
                offset_built[1] = oy
                stats[0] += 1
            res = _forces(pos, vel, omega, radius, mass, inertia, force, torque, start, partner,
                          hist, wstart, wlist, wall_a, wall_b, wall_kind, wall_hist, wall_force, t, drive,
                          gravity, pp, pw, periodic, box_w, frictional, dt, warn_overlap,
                          v_eval, w_eval, forces_valid)
            forces_valid = True
            for i in range(n):
                vel[i, 0] += dt * force[i, 0] / mass[i]
                vel[i, 1] += dt * force[i, 1] / mass[i]
                pos[i, 0] += dt * vel[i, 0]
                pos[i, 1] += dt * vel[i, 1]
                if frictional:
                    omega[i] += dt * torque[i] / inertia[i]
            t += dt
        else:
            h = 0.5 * dt
            for i in range(n):
                vel[i, 0] += h * force[i, 0] / mass[i]
                vel[i, 1] += h * force[i, 1] / mass[i]
                pos[i, 0] += dt * vel[i, 0]
                pos[i, 1] += dt * vel[i, 1]
                if frictional:
                    omega[i] += h * torque[i] / inertia[i]
            t += dt
            if periodic:
                for i in range(n):
                    pos[i, 0] -= box_w * math.floor(pos[i, 0] / box_w)
            ox = drive[1] * math.sin(drive[2] * t)
            oy = drive[0] * math.sin(drive[2] * t)
            if needs_rebuild(pos, pos_built, skin, periodic, box_w, ox - offset_built[0],
                             oy - offset_built[1]):
                new_start, new_partner = build_pairs(pos, radius, skin, periodic, box_w)
                hist = carry_history(start, partner, hist, new_start, new_partner)
                start = new_start
                partner = new_partner
                wstart, wlist = build_wall_candidates(pos, radius, wall_a, wall_b, wall_kind,
                                                      ox, oy, skin, wall_hist)
                pos_built[:, :] = pos
                offset_built[0] = ox
                offset_built[1] = oy
                stats[0] += 1
            res = _forces(pos, vel, omega, radius, mass, inertia, force, torque, start, partner,
                          hist, wstart, wlist, wall_a, wall_b, wall_kind, wall_hist, wall_force, t, drive,
                          gravity, pp, pw, periodic, box_w, frictional, dt, warn_overlap,
                          v_eval, w_eval, forces_valid)
            forces_valid = True
            for i in range(n):
                vel[i, 0] += h * force[i, 0] / mass[i]
                vel[i, 1] += h * force[i, 1] / mass[i]
                if frictional:
                    omega[i] += h * torque[i] / inertia[i]
        if integrator == LEAPFROG and periodic:
            for i in range(n):
                pos[i, 0] -= box_w * math.floor(pos[i, 0] / box_w)
        stats[1] += res[1]
        if res[2] > stats[2]:
            stats[2] = res[2]
        stats[3] = res[0]
        stats[4] += 1
        if res[2] > blowup_overlap:
            return OVERLAP, step + 1, t, start, partner, hist, wstart, wlist
        if step % 64 == 63 or step == n_steps - 1:
            st = _check(pos, vel, periodic, box_w, y_low + drive[0] * math.sin(drive[2] * t), y_high)
            if st != OK:
                return st, step + 1, t, start, partner, hist, wstart, wlist
    return OK, n_steps, t, start, partner, hist, wstart, wlist
