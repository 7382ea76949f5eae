"""Time integration: the thesis's centre-difference (leap-frog) scheme (2.13)
and velocity Verlet, run for many steps inside one compiled loop.

Leap-frog stores velocities at half steps: forces at ``x_n``, then
``v_{n+1/2} = v_{n-1/2} + dt a_n``, ``x_{n+1} = x_n + dt v_{n+1/2}``. Velocity
Verlet stores ``v_n``: half kick, drift, forces at ``x_{n+1}``, half kick. In
both, the velocity-dependent forces (dashpots, tangential springs) see the
velocity predicted to the force time, ``v + dt/2 a`` from the last
acceleration (``v_eval``), which keeps them second-order accurate.

Each step is one sweep over the particles: with a half pair list, particle i's
force is complete once row i is done and no later row reads particle i, so it
is integrated right away, while its data are still in cache. The arithmetic
is the same as separate force and update sweeps.

The loop rebuilds the neighbour lists when the fastest particle could have
moved half a skin (or a skin relative to the walls), moves the walls with the
drive, and stops early with an error code when the run blows up:
``OK`` (0), ``NOT_FINITE`` (1), ``OVERLAP`` (2: an overlap above
``blowup_overlap`` radii) or ``ESCAPED`` (3: a particle left the domain).
"""
from __future__ import annotations

import math

from numba import njit

from .contact import (at_touch_or_separation, closest_on_wall, normal_force, onset_force,
                      tangential_force)
from .neighbors import min_image, rebuild

LEAPFROG = 0
VERLET = 1
OK = 0
NOT_FINITE = 1
OVERLAP = 2
ESCAPED = 3
STATUS = ("ok", "non-finite position or velocity", "runaway overlap", "particle left the domain")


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


FORCES_ONLY = 2


@njit(cache=True)
def sweep(mode, last, pos, vel, v_eval, omega, w_eval, radius, mass, inertia, force, torque,
          start, partner, hist, wstart, wlist, wall_a, wall_b, wall_kind, wall_hist, wall_force,
          t, drive, gravity, pp, pw, periodic, box_w, frictional, dt, warn_overlap):
    """One sweep over the particles: contact forces of row i (pairs j > i)
    and of i's walls, then -- since i's force is now complete -- the update of
    particle i (``mode`` LEAPFROG or VERLET; FORCES_ONLY just accumulates).

    Dashpots and springs see ``v_eval``/``w_eval``; the spring extensions
    advance by ``dt``. ``force``/``torque`` must hold the contributions of
    earlier rows only (zero at the start). ``last`` (Verlet): stop after the
    closing half kick. Returns ``(contacts, large overlaps, max overlap ratio,
    max speed^2)``.
    """
    n = pos.shape[0]
    kn, nu, ks, mu = pp
    kw_n, nu_w, ks_w, mu_w = pw
    gx, gy = gravity
    a_v, a_h, w_d = drive
    sn = math.sin(w_d * t)
    cs = math.cos(w_d * t) * w_d
    oxw = a_h * sn
    oyw = a_v * sn
    wvx = a_h * cs
    wvy = a_v * cs
    h = 0.5 * dt
    wall_force[:, :] = 0.0
    n_contacts = 0
    n_large = 0
    max_ratio = 0.0
    v2_max = 0.0
    for i in range(n):
        xi = pos[i, 0]
        yi = pos[i, 1]
        ri = radius[i]
        # ---- pairs (i, j > i): normal (2.4), tangential (2.5)-(2.9), torques (2.11)
        for k in range(start[i], start[i + 1]):
            j = partner[k]
            dx = min_image(pos[j, 0] - xi, box_w, periodic)
            dy = pos[j, 1] - yi
            d2 = dx * dx + dy * dy
            rs = ri + radius[j]
            dvx = v_eval[j, 0] - v_eval[i, 0]
            dvy = v_eval[j, 1] - v_eval[i, 1]
            touching = d2 < rs * rs
            if not touching:
                reach = rs + 1.25 * h * math.sqrt(dvx * dvx + dvy * dvy)
                if d2 >= reach * reach:
                    if frictional and hist[k] != 0.0:
                        hist[k] = 0.0   # (write only when needed: saves memory traffic)
                    continue
            d = math.sqrt(d2)
            nx = dx / d
            ny = dy / d
            delta = rs - d
            vn = dvx * nx + dvy * ny
            if at_touch_or_separation(delta, vn, dt):                      # along n, on i
                fn = onset_force(delta, (vel[j, 0] - vel[i, 0]) * nx + (vel[j, 1] - vel[i, 1]) * ny,
                                 1.0 / mass[i] + 1.0 / mass[j], kn, nu, dt)
            else:
                fn = normal_force(delta, vn, kn, nu)
            fx = fn * nx
            fy = fn * ny
            if touching:
                ratio = delta / min(ri, radius[j])
                max_ratio = max(max_ratio, ratio)
                if ratio > warn_overlap:
                    n_large += 1
                n_contacts += 1
            if frictional:
                fs = 0.0
                s_new = 0.0
                ai = ri - 0.5 * delta   # lever arms to the middle of the overlap
                aj = radius[j] - 0.5 * delta
                if touching:
                    vt = -dvx * ny + dvy * nx - (w_eval[j] * aj + w_eval[i] * ai)   # (2.5)
                    fs, s_new = tangential_force(hist[k], vt, dt, ks, mu, fn)
                hist[k] = s_new
                fx -= fs * ny
                fy += fs * nx
                torque[i] += ai * fs
                torque[j] += aj * fs
            force[i, 0] += fx
            force[i, 1] += fy
            force[j, 0] -= fx
            force[j, 1] -= fy
        # ---- walls of particle i
        for kw in range(wstart[i], wstart[i + 1]):
            w = wlist[kw]
            cx, cy = closest_on_wall(xi, yi, wall_a[w, 0] + oxw, wall_a[w, 1] + oyw,
                                     wall_b[w, 0] + oxw, wall_b[w, 1] + oyw, wall_kind[w])
            dx = min_image(cx - xi, box_w, periodic) if wall_kind[w] == 0 else cx - xi
            dy = cy - yi
            d2 = dx * dx + dy * dy
            dvx = wvx - v_eval[i, 0]
            dvy = wvy - v_eval[i, 1]
            touching = d2 < ri * ri
            if not touching:
                reach = ri + 1.25 * h * math.sqrt(dvx * dvx + dvy * dvy)
                if d2 >= reach * reach:
                    if frictional and wall_hist[i, w] != 0.0:
                        wall_hist[i, w] = 0.0
                    continue
            d = math.sqrt(d2)
            nx = dx / d
            ny = dy / d
            delta = ri - d
            vn = dvx * nx + dvy * ny
            if at_touch_or_separation(delta, vn, dt):
                fn = onset_force(delta, (wvx - vel[i, 0]) * nx + (wvy - vel[i, 1]) * ny,
                                 1.0 / mass[i], kw_n, nu_w, dt)
            else:
                fn = normal_force(delta, vn, kw_n, nu_w)
            fx = fn * nx
            fy = fn * ny
            if touching:
                ratio = delta / ri
                max_ratio = max(max_ratio, ratio)
                if ratio > warn_overlap:
                    n_large += 1
                n_contacts += 1
            if frictional:
                fs = 0.0
                s_new = 0.0
                ai = ri - delta
                if touching:
                    vt = -dvx * ny + dvy * nx - w_eval[i] * ai
                    fs, s_new = tangential_force(wall_hist[i, w], vt, dt, ks_w, mu_w, fn)
                wall_hist[i, w] = s_new
                fx -= fs * ny
                fy += fs * nx
                torque[i] += ai * fs
            force[i, 0] += fx
            force[i, 1] += fy
            wall_force[w, 0] -= fx
            wall_force[w, 1] -= fy
        if mode == FORCES_ONLY:
            continue
        # ---- particle i is complete: integrate it
        ax = force[i, 0] / mass[i] + gx
        ay = force[i, 1] / mass[i] + gy
        al = torque[i] / inertia[i] if frictional else 0.0
        if mode == LEAPFROG:
            vel[i, 0] += dt * ax                              # (2.13)
            vel[i, 1] += dt * ay
            pos[i, 0] += dt * vel[i, 0]
            pos[i, 1] += dt * vel[i, 1]
            v_eval[i, 0] = vel[i, 0] + h * ax                 # predicted v_{n+1}
            v_eval[i, 1] = vel[i, 1] + h * ay
            if frictional:
                omega[i] += dt * al
                w_eval[i] = omega[i] + h * al
                torque[i] = 0.0
            force[i, 0] = 0.0
            force[i, 1] = 0.0
        else:
            vel[i, 0] += h * ax                               # closing half kick: v_{n+1}
            vel[i, 1] += h * ay
            if frictional:
                omega[i] += h * al
            if not last:                                      # next step: half kick + drift
                vel[i, 0] += h * ax
                vel[i, 1] += h * ay
                pos[i, 0] += dt * vel[i, 0]
                pos[i, 1] += dt * vel[i, 1]
                v_eval[i, 0] = vel[i, 0] + h * ax
                v_eval[i, 1] = vel[i, 1] + h * ay
                if frictional:
                    omega[i] += h * al
                    w_eval[i] = omega[i] + h * al
                    torque[i] = 0.0
                force[i, 0] = 0.0
                force[i, 1] = 0.0
        if periodic:
            pos[i, 0] -= box_w * math.floor(pos[i, 0] / box_w)
        v2_max = max(v2_max, vel[i, 0] * vel[i, 0] + vel[i, 1] * vel[i, 1])
    return n_contacts, n_large, max_ratio, v2_max


@njit(cache=True)
def run_steps(n_steps, t, dt, integrator, pos, vel, v_eval, omega, w_eval, radius, mass, inertia,
              force, torque, start, partner, hist, pos_built, wstart, wlist, offset_built,
              wall_a, wall_b, wall_kind, wall_hist, wall_force, drive, gravity, pp, pw,
              periodic, box_w, skin, frictional, valid, warn_overlap, blowup_overlap, y_low,
              y_high, stats):
    """Advance the state in place by up to ``n_steps`` steps.

    State between calls: leap-frog keeps ``v_eval``/``w_eval`` (the predicted
    velocities for the next force evaluation) and zeroed force arrays;
    Verlet keeps the last contact forces in ``force``/``torque``. ``valid``
    says whether that state exists (False on a fresh start).

    ``stats`` (float64[5]) accumulates: rebuilds, contacts above
    ``warn_overlap`` (summed over steps), the largest overlap ratio, the
    contact count of the last step, and steps taken.

    Returns ``(status, steps_done, t, start, partner, hist, wstart, wlist)``
    -- the neighbour arrays are returned because a rebuild replaces them;
    ``offset_built`` (the wall offset at the last build) is updated in place.
    """
    n = pos.shape[0]
    gx, gy = gravity
    a_v, a_h, w_d = drive
    h = 0.5 * dt
    wall_speed = (abs(a_h) + abs(a_v)) * w_d
    # rebuild bound: the fastest particle's travel since the last build bounds
    # every displacement; rebuild before it reaches skin/2 (pairs) or a skin
    # relative to the walls. Start from the exact displacements.
    ox0 = a_h * math.sin(w_d * t) - offset_built[0]
    oy0 = a_v * math.sin(w_d * t) - offset_built[1]
    travel = 0.0
    rel = 0.0
    for i in range(n):
        dx = min_image(pos[i, 0] - pos_built[i, 0], box_w, periodic)
        dy = pos[i, 1] - pos_built[i, 1]
        travel = max(travel, math.sqrt(dx * dx + dy * dy))
        rel = max(rel, math.sqrt((dx - ox0) ** 2 + (dy - oy0) ** 2))
    wall_travel = max(0.0, rel - travel)
    need_rebuild = not valid or travel > 0.5 * skin or travel + wall_travel > skin

    if not valid:
        for i in range(n):
            v_eval[i, 0] = vel[i, 0]
            v_eval[i, 1] = vel[i, 1]
            w_eval[i] = omega[i]
        force[:, :] = 0.0
        torque[:] = 0.0
    if integrator == VERLET:
        if not valid or need_rebuild:
            start, partner, hist, wstart, wlist = rebuild(
                pos, radius, skin, periodic, box_w, start, partner, hist, wall_a, wall_b,
                wall_kind, wall_hist, a_h * math.sin(w_d * t), a_v * math.sin(w_d * t),
                pos_built, offset_built)
            travel = 0.0
            wall_travel = 0.0
            stats[0] += 1
        if not valid:
            # forces at the start (no spring increment: dt = 0)
            sweep(FORCES_ONLY, False, pos, vel, v_eval, omega, w_eval, radius, mass, inertia,
                  force, torque, start, partner, hist, wstart, wlist, wall_a, wall_b,
                  wall_kind, wall_hist, wall_force, t, drive, gravity, pp, pw, periodic, box_w,
                  frictional, 0.0, warn_overlap)
        # first half kick and drift of the first step
        v2_max = 0.0
        for i in range(n):
            ax = force[i, 0] / mass[i] + gx
            ay = force[i, 1] / mass[i] + gy
            vel[i, 0] += h * ax
            vel[i, 1] += h * ay
            pos[i, 0] += dt * vel[i, 0]
            pos[i, 1] += dt * vel[i, 1]
            if periodic:
                pos[i, 0] -= box_w * math.floor(pos[i, 0] / box_w)
            v_eval[i, 0] = vel[i, 0] + h * ax
            v_eval[i, 1] = vel[i, 1] + h * ay
            if frictional:
                al = torque[i] / inertia[i]
                omega[i] += h * al
                w_eval[i] = omega[i] + h * al
            force[i, 0] = 0.0
            force[i, 1] = 0.0
            torque[i] = 0.0
            v2_max = max(v2_max, vel[i, 0] ** 2 + vel[i, 1] ** 2)
        t += dt
        travel += math.sqrt(v2_max) * dt
        wall_travel += wall_speed * dt
        need_rebuild = travel > 0.5 * skin or travel + wall_travel > skin

    for step in range(n_steps):
        last = step == n_steps - 1
        if need_rebuild:
            start, partner, hist, wstart, wlist = rebuild(
                pos, radius, skin, periodic, box_w, start, partner, hist, wall_a, wall_b,
                wall_kind, wall_hist, a_h * math.sin(w_d * t), a_v * math.sin(w_d * t),
                pos_built, offset_built)
            travel = 0.0
            wall_travel = 0.0
            stats[0] += 1
        n_contacts, n_large, max_ratio, v2_max = sweep(
            integrator, last, pos, vel, v_eval, omega, w_eval, radius, mass, inertia, force,
            torque, start, partner, hist, wstart, wlist, wall_a, wall_b, wall_kind, wall_hist,
            wall_force, t, drive, gravity, pp, pw, periodic, box_w, frictional, dt,
            warn_overlap)
        if integrator == LEAPFROG or not last:
            t += dt
            travel += math.sqrt(v2_max) * dt
            wall_travel += wall_speed * dt
            need_rebuild = travel > 0.5 * skin or travel + wall_travel > skin
        stats[1] += n_large
        stats[2] = max(stats[2], max_ratio)
        stats[3] = n_contacts
        stats[4] += 1
        if max_ratio > blowup_overlap:
            return OVERLAP, step + 1, t, start, partner, hist, wstart, wlist
        if step % 64 == 63 or last:
            st = _check(pos, vel, periodic, box_w, y_low + a_v * math.sin(w_d * t), y_high)
            if st != OK:
                return st, step + 1, t, start, partner, hist, wstart, wlist
    return OK, n_steps, t, start, partner, hist, wstart, wlist
