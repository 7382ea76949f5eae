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
  exceeds Coulomb's limit.
* Torque (2.11) on *both* bodies. Lever arms run to the middle of the overlap
  (``r_i - Delta/2``), the point where both bodies' forces act, so that total
  angular momentum is conserved exactly; (2.5)/(2.11) use ``r_i``, which
  differs by ``Delta/2`` (0.5 % of r at the thesis's 1 % overlap).

The force laws here are scalar functions; :mod:`dem.integrate` applies them
in its sweep over the pair and wall lists (one compiled loop, so that numba
passes no arrays across calls). A frictionless scene (``mu = 0`` or
``k_s = 0``) skips the tangential spring, its history and all torques.

Parameters are packed as ``(kn, nu, ks, mu)`` tuples for particle pairs
(``pp``) and particle-wall contacts (``pw``).
"""
from __future__ import annotations

import math

from numba import njit

from .neighbors import min_image


@njit(cache=True, inline="always")
def normal_force(delta, vn, kn, nu):
    """Normal force (2.4) on i along n: ``-k_n Delta + nu v_n``, with ``vn`` the
    normal relative velocity ``(v_j - v_i) . n`` predicted to the force time."""
    return -kn * delta + nu * vn


@njit(cache=True, inline="always")
def at_touch_or_separation(delta, vn, dt):
    """Whether the contact may start or end within the step's impulse interval
    ``t_n +- dt/2`` (overlap changing at rate ``-v_n``; 25 % margin for the
    symmetric velocity of :func:`onset_force`)."""
    return delta < 0.625 * abs(vn) * dt


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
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


@njit(cache=True, inline="always")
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
