"""What happens when the ball meets the plate: the impact law (4.4)/(4.7),
sticking of an inelastic ball (7.2)-(7.3), and complete chattering.

All phases dimensionless, velocities relative to the plate.

* Impact (4.4): the relative velocity reverses and shrinks, ``u = -e w``.
  With absolute velocities this is eq. (4.7),
  ``V_n = -e V_{n-1} + e (phi_n - phi_{n-1}) + (1 + e) Gamma cos phi_n``.
* ``e = 0`` (7.2)-(7.3): the ball takes the plate's velocity and rides it
  until the plate's acceleration ``-Gamma sin phi`` falls below ``-1``
  (i.e. ``Gamma sin phi > 1``); if it lands where that already holds it
  leaves at once.
* ``0 < e < 1``: a ball landing with small relative velocity ``u`` while the
  plate presses it (``a = 1 - Gamma sin phi > 0``) makes flights of length
  ``2 u e**k / a`` that accumulate after ``t_acc = 2 u / (a (1 - e))`` (Luck &
  Mehta 1993, "complete chattering"). The event loop follows impacts exactly
  while that time is long enough for the plate's acceleration to change; once
  the neglected drift ``Gamma t_acc**2 / a`` is below ``chatter_tol`` (and
  ``Gamma t_acc < 1e-3 a``) the rest of the geometric series is summed in one
  jump and the ball then rides the plate.
* ``e = 1``: elastic; no sticking unless a landing is exactly tangent.
"""
from __future__ import annotations

import math

from numba import njit

from .flight import TWO_PI, ZONE_EPS, leave_zone_end

# outcome codes of a landing (index into OUTCOMES)
BOUNCE = 0
CHATTER = 1
STICK = 2
REST = 3
OUTCOMES = ("bounce", "chatter", "stick", "rest")
DEFAULT_CHATTER_TOL = 1e-13


@njit(cache=True)
def ride(k, theta, gamma):
    """Ride the plate from phase ``theta`` (in [0, 2 pi)) of cycle ``k`` until
    the plate's acceleration falls below -g (7.3).

    Returns ``(k, theta, wait)``: the take-off cycle and phase (exactly
    ``arcsin(1/Gamma)`` unless the ball is already where it may leave) and the
    phase spent on the plate; ``wait = inf`` when ``Gamma <= 1`` (never leaves).
    """
    if gamma <= 1.0:
        return k, theta, math.inf
    ta = math.asin(1.0 / gamma)
    if theta <= ta:
        return k, ta, ta - theta
    if leave_zone_end(theta, gamma) > ZONE_EPS:
        return k, theta, 0.0
    return k + 1, ta, ta + TWO_PI - theta


@njit(cache=True)
def land(theta, w, gamma, restitution, chatter_tol):
    """Apply the impact law at a landing.

    Parameters
    ----------
    theta : float
        Landing phase in [0, 2 pi).
    w : float
        Velocity relative to the plate just before impact (``<= 0``).
    gamma, restitution : float
        ``Gamma`` and ``e``.
    chatter_tol : float
        Largest neglected phase drift accepted when summing a chattering
        sequence in closed form.

    Returns
    -------
    outcome : int
        ``BOUNCE`` (flies on with ``u``), ``CHATTER`` (accumulation after
        ``t_acc``, then rides) or ``STICK`` (rides from here).
    u : float
        Relative take-off velocity of the next flight for a bounce.
    t_acc : float
        Phase until the chattering sequence accumulates (0 otherwise).
    """
    u = -restitution * w
    if u <= 0.0:
        # completely inelastic (or exactly tangent) landing
        if leave_zone_end(theta, gamma) > ZONE_EPS:
            return BOUNCE, 0.0, 0.0  # plate falls away faster than g: leaves at once
        return STICK, 0.0, 0.0
    a = 1.0 - gamma * math.sin(theta)  # net downward acceleration of a resting ball
    if a > 0.0 and restitution < 1.0:
        t_acc = 2.0 * u / (a * (1.0 - restitution))  # sum of 2 u e^k / a
        if gamma * t_acc <= 1e-3 * a and gamma * t_acc * t_acc <= chatter_tol * a:
            return CHATTER, 0.0, t_acc
    return BOUNCE, u, 0.0
