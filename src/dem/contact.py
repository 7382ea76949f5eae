"""Contact forces (thesis eqs. 2.2-2.9, 2.11), compiled with numba.

Per contact of particle i with j (or a wall), ``n`` points from i to j,
``s`` is ``n`` turned by +90 degrees (``n x s = k``), ``Delta`` the overlap (2.2).

* Normal (2.4): ``F_n = (-k_n Delta + nu_n (dv . n)) n`` on i; the linear
  spring-dashpot is not clipped, so a collision's restitution is exactly (2.17).
  Contacts that begin or end within a step get the step-averaged force of
  :func:`normal_force` (pairs up to ``|v_n| dt / 2`` apart are included).
* Tangential (2.6)-(2.9): the spring ``delta_s`` integrates the relative
  tangential velocity at the contact (2.5), ``F_s = k_s delta_s s``, and is
  reset to ``mu |F_n| / k_s`` (keeping its sign) whenever the spring force
  exceeds Coulomb's limit.
* Torque (2.11) on *both* bodies. Lever arms run to the middle of the overlap
  (``r_i - Delta/2``), the point where both bodies' forces act, so that total
  angular momentum is conserved exactly; (2.5)/(2.11) use ``r_i``, which
  differs by ``Delta/2`` (0.5 % of r at the thesis's 1 % overlap).

Two kernels: :func:`forces_full` (friction, history, rotation) and
:func:`forces_frictionless` (normal force only, no history, no torque) for
scenes with ``mu = 0`` and ``k_s = 0``.

Parameters are packed as ``(kn, nu, ks, mu)`` tuples for particle pairs
(``pp``) and particle-wall contacts (``pw``).
"""
from __future__ import annotations

import math

from numba import njit

from .neighbors import min_image


@njit(cache=True, inline="always")
def normal_force(delta, vn, kn, nu, dt):
    """Normal force (2.4) on i along n, averaged over the step's impulse interval.

    A leap-frog force at ``t_n`` stands for the interval ``t_n +- dt/2``. Far
    from first touch and separation this is the plain ``-k_n Delta + nu v_n``.
    When the contact starts or ends inside that interval (``|Delta| <
    |v_n| dt / 2``, with the overlap changing at rate ``-v_n``), the force is
    its exact average over the interval: the dashpot acts for the fraction of
    the interval in contact and the spring for the matching triangle. The
    spring's kink and the dashpot's jump at touch and separation then cost
    O(dt^2) instead of O(dt) per collision, so restitution and (for e = 1)
    energy converge at second order. ``dt = 0``: the instantaneous force.
    """
    half = 0.5 * abs(vn) * dt
    if delta >= half:
        return -kn * delta + nu * vn
    if delta <= -half:
        return 0.0
    frac = (delta + half) / (2.0 * half)
    return -kn * (delta + half) * frac + nu * vn * frac


@njit(cache=True, inline="always")
def _closest_on_wall(px, py, ax, ay, bx, by, kind):
    """Closest point of a wall (segment, or infinite line for kind == 1)."""
    tx = bx - ax
    ty = by - ay
    tt = tx * tx + ty * ty
    lam = ((px - ax) * tx + (py - ay) * ty) / tt
    if kind == 0:
        if lam < 0.0:
            lam = 0.0
        elif lam > 1.0:
            lam = 1.0
    return ax + lam * tx, ay + lam * ty


@njit(cache=True)
def forces_full(pos, vel, omega, radius, force, torque,
                start, partner, hist, wstart, wlist,
                wall_a, wall_b, wall_kind, wall_hist, offset_x, offset_y, wall_vx, wall_vy,
                wall_force, pp, pw, periodic, box_w, dt, warn_overlap):
    """Accumulate contact forces and torques (forces must be zeroed by the caller).

    Updates the tangential springs ``hist`` (pairs) and ``wall_hist`` (N x W)
    by one step ``dt``. ``wall_force[w]`` receives the force the particles exert
    on wall w. Returns ``(n_contacts, n_large_overlaps, max_overlap_ratio)``.
    """
    kn, nu, ks, mu = pp
    n = pos.shape[0]
    n_contacts = 0
    n_large = 0
    max_ratio = 0.0
    for i in range(n):
        xi = pos[i, 0]
        yi = pos[i, 1]
        ri = radius[i]
        for k in range(start[i], start[i + 1]):
            j = partner[k]
            dx = min_image(pos[j, 0] - xi, box_w, periodic)
            dy = pos[j, 1] - yi
            d2 = dx * dx + dy * dy
            rs = ri + radius[j]
            dvx = vel[j, 0] - vel[i, 0]
            dvy = vel[j, 1] - vel[i, 1]
            touching = d2 < rs * rs
            if not touching:
                reach = rs + 0.5 * dt * math.sqrt(dvx * dvx + dvy * dvy)
                if d2 >= reach * reach:
                    hist[k] = 0.0
                    continue
            d = math.sqrt(d2)
            nx = dx / d
            ny = dy / d
            sx = -ny
            sy = nx
            delta = rs - d
            vn = dvx * nx + dvy * ny
            fn = normal_force(delta, vn, kn, nu, dt)                        # (2.4), along n on i
            fs = 0.0
            ai = ri - 0.5 * delta
            aj = radius[j] - 0.5 * delta
            if touching:
                ratio = delta / min(ri, radius[j])
                if ratio > max_ratio:
                    max_ratio = ratio
                if ratio > warn_overlap:
                    n_large += 1
                n_contacts += 1
                vt = dvx * sx + dvy * sy - (omega[j] * aj + omega[i] * ai)   # (2.5)
                s = hist[k] + vt * dt                                       # (2.7)
                fs = ks * s                                                 # (2.6)
                lim = mu * abs(fn)
                if abs(fs) > lim:                                           # (2.8)-(2.9)
                    fs = lim if fs > 0.0 else -lim
                    s = fs / ks if ks > 0.0 else 0.0
                hist[k] = s
            else:
                hist[k] = 0.0
            fx = fn * nx + fs * sx
            fy = fn * ny + fs * sy
            force[i, 0] += fx
            force[i, 1] += fy
            force[j, 0] -= fx
            force[j, 1] -= fy
            torque[i] += ai * fs                                            # (2.11)
            torque[j] += aj * fs
    # walls
    kn, nu, ks, mu = pw
    nw = wall_a.shape[0]
    for i in range(n):
        xi = pos[i, 0]
        yi = pos[i, 1]
        ri = radius[i]
        for kw in range(wstart[i], wstart[i + 1]):
            w = wlist[kw]
            cx, cy = _closest_on_wall(xi, yi, wall_a[w, 0] + offset_x, wall_a[w, 1] + offset_y,
                                      wall_b[w, 0] + offset_x, wall_b[w, 1] + offset_y,
                                      wall_kind[w])
            dx = min_image(cx - xi, box_w, periodic) if wall_kind[w] == 0 else cx - xi
            dy = cy - yi
            d2 = dx * dx + dy * dy
            dvx = wall_vx - vel[i, 0]
            dvy = wall_vy - vel[i, 1]
            touching = d2 < ri * ri
            if not touching:
                reach = ri + 0.5 * dt * math.sqrt(dvx * dvx + dvy * dvy)
                if d2 >= reach * reach:
                    wall_hist[i, w] = 0.0
                    continue
            d = math.sqrt(d2)
            nx = dx / d
            ny = dy / d
            sx = -ny
            sy = nx
            delta = ri - d
            vn = dvx * nx + dvy * ny
            fn = normal_force(delta, vn, kn, nu, dt)
            fs = 0.0
            ai = ri - delta
            if touching:
                ratio = delta / ri
                if ratio > max_ratio:
                    max_ratio = ratio
                if ratio > warn_overlap:
                    n_large += 1
                n_contacts += 1
                vt = dvx * sx + dvy * sy - omega[i] * ai
                s = wall_hist[i, w] + vt * dt
                fs = ks * s
                lim = mu * abs(fn)
                if abs(fs) > lim:
                    fs = lim if fs > 0.0 else -lim
                    s = fs / ks if ks > 0.0 else 0.0
                wall_hist[i, w] = s
            else:
                wall_hist[i, w] = 0.0
            fx = fn * nx + fs * sx
            fy = fn * ny + fs * sy
            force[i, 0] += fx
            force[i, 1] += fy
            torque[i] += ai * fs
            wall_force[w, 0] -= fx
            wall_force[w, 1] -= fy
    return n_contacts, n_large, max_ratio


@njit(cache=True)
def forces_frictionless(pos, vel, radius, force, start, partner, wstart, wlist,
                        wall_a, wall_b, wall_kind, offset_x, offset_y, wall_vx, wall_vy,
                        wall_force, pp, pw, periodic, box_w, dt, warn_overlap):
    """Normal spring-dashpot forces only (mu = 0, k_s = 0): no tangential
    history and no torques. Same return values as :func:`forces_full`."""
    kn = pp[0]
    nu = pp[1]
    n = pos.shape[0]
    n_contacts = 0
    n_large = 0
    max_ratio = 0.0
    for i in range(n):
        xi = pos[i, 0]
        yi = pos[i, 1]
        ri = radius[i]
        for k in range(start[i], start[i + 1]):
            j = partner[k]
            dx = min_image(pos[j, 0] - xi, box_w, periodic)
            dy = pos[j, 1] - yi
            d2 = dx * dx + dy * dy
            rs = ri + radius[j]
            dvx = vel[j, 0] - vel[i, 0]
            dvy = vel[j, 1] - vel[i, 1]
            if d2 >= rs * rs:
                reach = rs + 0.5 * dt * math.sqrt(dvx * dvx + dvy * dvy)
                if d2 >= reach * reach:
                    continue
            else:
                n_contacts += 1
            d = math.sqrt(d2)
            nx = dx / d
            ny = dy / d
            delta = rs - d
            ratio = delta / min(ri, radius[j])
            if ratio > max_ratio:
                max_ratio = ratio
            if ratio > warn_overlap:
                n_large += 1
            vn = dvx * nx + dvy * ny
            fn = normal_force(delta, vn, kn, nu, dt)
            force[i, 0] += fn * nx
            force[i, 1] += fn * ny
            force[j, 0] -= fn * nx
            force[j, 1] -= fn * ny
    kn = pw[0]
    nu = pw[1]
    nw = wall_a.shape[0]
    for i in range(n):
        xi = pos[i, 0]
        yi = pos[i, 1]
        ri = radius[i]
        for kw in range(wstart[i], wstart[i + 1]):
            w = wlist[kw]
            cx, cy = _closest_on_wall(xi, yi, wall_a[w, 0] + offset_x, wall_a[w, 1] + offset_y,
                                      wall_b[w, 0] + offset_x, wall_b[w, 1] + offset_y,
                                      wall_kind[w])
            dx = min_image(cx - xi, box_w, periodic) if wall_kind[w] == 0 else cx - xi
            dy = cy - yi
            d2 = dx * dx + dy * dy
            dvx = wall_vx - vel[i, 0]
            dvy = wall_vy - vel[i, 1]
            if d2 >= ri * ri:
                reach = ri + 0.5 * dt * math.sqrt(dvx * dvx + dvy * dvy)
                if d2 >= reach * reach:
                    continue
            else:
                n_contacts += 1
            d = math.sqrt(d2)
            nx = dx / d
            ny = dy / d
            delta = ri - d
            ratio = delta / ri
            if ratio > max_ratio:
                max_ratio = ratio
            if ratio > warn_overlap:
                n_large += 1
            vn = dvx * nx + dvy * ny
            fn = normal_force(delta, vn, kn, nu, dt)
            force[i, 0] += fn * nx
            force[i, 1] += fn * ny
            wall_force[w, 0] -= fn * nx
            wall_force[w, 1] -= fn * ny
    return n_contacts, n_large, max_ratio
