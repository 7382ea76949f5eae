"""Free flight of the ball above the plate and the exact first landing.

Dimensionless throughout (see :mod:`bounceball.units`). The ball leaves the
plate at phase ``theta0`` with velocity ``u`` *relative to the plate*
(``u = V - Gamma cos theta0``, eq. 4.3 and 4.2 differentiated). Its gap above
the plate a phase ``tau`` later is

    g(tau) = u tau - tau**2/2 - Gamma [sin(theta0+tau) - sin theta0 - tau cos theta0]

which is eq. (4.6) with ``phi_n - phi_{n-1} = tau``: a landing is a root of g.
The bracket is evaluated as ``-sin theta0 (1 - cos tau) + cos theta0 (sin tau - tau)``
with series for small ``tau`` so that g keeps full *relative* precision even for
the micro-flights of chattering (tau ~ 1e-8), where the textbook form loses
every digit to cancellation.

First-root guarantee
--------------------
``g'' = -1 + Gamma sin(theta0 + tau)`` obeys ``g'' >= -(1 + Gamma)`` and, over a
step of length s from a point where ``g'' = c``, ``g'' >= c - Gamma s`` (since
``|g'''| <= Gamma``). Hence on ``[tau, tau + s]``

    g(tau + s) >= g + g' s - A s**2 / 2,   A = min(1 + Gamma, Gamma s - c)

and the first positive root of that quadratic is a step that cannot jump over
a contact (eq. "safe step" below). The solver only ever takes such steps, so
it approaches the first landing monotonically from the flight side and cannot
skip an earlier contact, including grazing ones. Convergence is quadratic at a
transversal landing and geometric (ratio < 0.6) at an exact tangency. It stops
when the safe step falls below ``tol`` (default 1e-13 in phase), so the
reported landing is never later than the true first root and earlier by at
most about ``tol``. A flight whose gap comes within ``~ (1+Gamma) tol**2 / 2``
of the plate (about 1e-26) is a grazing landing with zero relative velocity.
While the ball is higher than the plate can ever reach (``P > Gamma``) the
solver skips that stretch of the parabola in one step.

Where ``Gamma sin theta >= 1`` the plate falls away faster than gravity
(``g'' >= 0``); a ball leaving there with ``u >= 0`` cannot land before the
phase ``pi - arcsin(1/Gamma)`` and the solver jumps straight there. That is
how a ball leaves after riding the plate (eq. 7.3), where ``g = g' = g'' = 0``.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

TWO_PI = 2.0 * math.pi
DEFAULT_TOL = 1e-13
MAX_STEPS = 100_000  # far beyond any flight seen (< 100 steps); exceeding it raises
ZONE_EPS = 1e-9  # a leave-zone shorter than this is treated as absent (rounding of phases)


@njit(cache=True, inline="always")
def sin_minus_x(x):
    """``sin(x) - x`` without cancellation (Taylor series for ``|x| < 0.5``)."""
    if abs(x) < 0.5:
        x2 = x * x
        return x * x2 * (-1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0 + x2 * (
            1.0 / 362880.0 + x2 * (-1.0 / 39916800.0 + x2 * (1.0 / 6227020800.0 + x2 * (
                -1.0 / 1307674368000.0 + x2 / 355687428096000.0)))))))
    return math.sin(x) - x


@njit(cache=True, inline="always")
def one_minus_cos(x):
    """``1 - cos(x)`` without cancellation."""
    if abs(x) < 0.5:
        x2 = x * x
        return x2 * (0.5 - x2 * (1.0 / 24.0 - x2 * (1.0 / 720.0 - x2 * (1.0 / 40320.0 - x2 * (
            1.0 / 3628800.0 - x2 * (1.0 / 479001600.0 - x2 * (1.0 / 87178291200.0 - x2 / 20922789888000.0)))))))  # noqa: E501
    s = math.sin(0.5 * x)
    return 2.0 * s * s


@njit(cache=True)
def gap(tau, s0, c0, u, gamma):
    """Gap, relative velocity and relative acceleration a phase ``tau`` after take-off.

    Parameters
    ----------
    tau : float
        Phase since take-off.
    s0, c0 : float
        ``sin(theta0)``, ``cos(theta0)`` of the take-off phase.
    u : float
        Take-off velocity relative to the plate.
    gamma : float
        ``Gamma``.

    Returns
    -------
    g, dg, ddg : float
        ``g(tau)``, ``g'(tau)`` and ``g''(tau)`` (eq. 4.6 as a function of tau).
    """
    sm = sin_minus_x(tau)
    omc = one_minus_cos(tau)
    sin_t = tau + sm
    cos_t = 1.0 - omc
    g = u * tau - 0.5 * tau * tau - gamma * (c0 * sm - s0 * omc)
    dg = u - tau + gamma * (c0 * omc + s0 * sin_t)
    ddg = -1.0 + gamma * (s0 * cos_t + c0 * sin_t)
    return g, dg, ddg


@njit(cache=True, inline="always")
def _quadratic_step(g, dg, a):
    """First positive root of ``g + dg s - a s^2/2`` for a > 0, g >= 0 (stable form)."""
    disc = math.sqrt(dg * dg + 2.0 * a * g)
    if dg >= 0.0:
        return (dg + disc) / a
    return 2.0 * g / (disc - dg)


@njit(cache=True, inline="always")
def _wrap(x):
    """Reduce a phase to [0, 2 pi)."""
    y = x - TWO_PI * math.floor(x / TWO_PI)
    if y >= TWO_PI:
        y -= TWO_PI
    return y


@njit(cache=True)
def leave_zone_end(theta, gamma):
    """Phase distance from ``theta`` to the end of the current interval where
    ``Gamma sin theta >= 1`` (plate accelerating down faster than g), or -1
    if ``theta`` is not in such an interval."""
    if gamma <= 1.0:
        return -1.0
    ta = math.asin(1.0 / gamma)
    th = _wrap(theta)
    if th >= ta and th <= math.pi - ta:
        return math.pi - ta - th
    return -1.0


@njit(cache=True)
def first_landing(theta0, u, gamma, tol):
    """Exact first landing after a take-off.

    Parameters
    ----------
    theta0 : float
        Take-off phase (any real; only its value mod 2 pi matters).
    u : float
        Take-off velocity relative to the plate, ``>= 0``.
    gamma : float
        ``Gamma >= 0``.
    tol : float
        Stop when the guaranteed-safe step is below ``tol`` (phase).

    Returns
    -------
    tau : float
        Flight duration in phase (landing at ``theta0 + tau``); ``0.0`` when the
        ball cannot leave (``u == 0`` with the plate pressing it up).
    w : float
        Velocity relative to the plate at landing, ``<= 0`` (eq. 4.4 denominator).
    steps : int
        Number of safe steps taken (the cost).
    """
    s0 = math.sin(theta0)
    c0 = math.cos(theta0)
    big_a = 1.0 + gamma
    tau = 0.0
    g = 0.0
    dg = u
    ddg = -1.0 + gamma * s0
    steps = 0
    # above the plate's highest point the ball cannot land: while its height
    # Gamma sin(theta0) + V tau - tau^2/2 exceeds Gamma, skip ahead (4.3)
    v_abs = u + gamma * c0
    disc = v_abs * v_abs + 2.0 * gamma * (s0 - 1.0)
    t_above_lo = math.inf
    t_above_hi = -math.inf
    if v_abs > 0.0 and disc > 0.0:
        root = math.sqrt(disc)
        t_above_lo = v_abs - root
        t_above_hi = v_abs + root
    while True:
        steps += 1
        if steps > MAX_STEPS:
            raise RuntimeError("first_landing: no convergence (report this input)")
        if t_above_lo <= tau < t_above_hi:
            tau = t_above_hi
            t_above_lo = math.inf
            g, dg, ddg = gap(tau, s0, c0, u, gamma)
            if g <= 0.0:  # touches the plate exactly at the plate's crest
                return tau, (dg if dg < 0.0 else 0.0), steps
            continue
        # 1. convex stretch: plate falls away faster than g, ball cannot land
        if dg >= 0.0:
            d = leave_zone_end(theta0 + tau, gamma)
            if d > ZONE_EPS:
                tau += d
                g, dg, ddg = gap(tau, s0, c0, u, gamma)
                continue
        if g <= 0.0 and dg <= 0.0:
            # on the plate with no separating velocity: no flight at all
            # (only reachable at tau == 0; a landing is caught below)
            return 0.0, 0.0, steps
        # 2. global safe step (A = 1 + Gamma)
        s_safe = _quadratic_step(g, dg, big_a)
        # 3. sharper safe step from the local curvature bound g'' >= c - Gamma s
        c = ddg
        s_trial = -1.0
        if c < 0.0:
            s_trial = _quadratic_step(g, dg, -c)
        elif dg < 0.0 and dg * dg >= 2.0 * c * g:
            s_trial = 2.0 * g / (-dg + math.sqrt(dg * dg - 2.0 * c * g))
        if s_trial > 0.0:
            a = gamma * s_trial - c
            if a > big_a:
                a = big_a
            if a <= 0.0:
                if dg >= 0.0:
                    s_loc = s_trial
                else:
                    s_loc = min(s_trial, g / (-dg))
            else:
                s_loc = min(s_trial, _quadratic_step(g, dg, a))
            if s_loc > s_safe:
                s_safe = s_loc
        if s_safe <= tol:
            tau += s_safe
            g, dg, ddg = gap(tau, s0, c0, u, gamma)
            w = dg if dg < 0.0 else 0.0
            return tau, w, steps
        tau += s_safe
        g, dg, ddg = gap(tau, s0, c0, u, gamma)
        if g <= 0.0:
            # the step's end is a root to rounding (no root lies strictly inside)
            w = dg if dg < 0.0 else 0.0
            return tau, w, steps


@njit(cache=True)
def _refine_dg_root(lo, hi, s0, c0, u, gamma):
    """Root of g' on [lo, hi] where g'(lo) > 0 >= g'(hi) and g' is monotone
    (bisection safeguarded Newton)."""
    x = 0.5 * (lo + hi)
    for _ in range(200):
        g, dg, ddg = gap(x, s0, c0, u, gamma)
        if dg > 0.0:
            lo = x
        else:
            hi = x
        if hi - lo < 1e-15 * (1.0 + hi):
            break
        xn = x - dg / ddg if ddg != 0.0 else 0.5 * (lo + hi)
        if not (lo < xn < hi):
            xn = 0.5 * (lo + hi)
        x = xn
    return x


@njit(cache=True)
def max_separation(theta0, u, gamma, tau_land):
    """Largest gap between ball and plate during the flight ``[0, tau_land]``.

    ``g'`` is monotone between consecutive phases where ``Gamma sin theta = 1``
    (``g'' = 0``); each such piece holds at most one maximum of ``g``, found by a
    safeguarded Newton iteration on ``g' = 0``. Used for fig. 4.7.
    """
    s0 = math.sin(theta0)
    c0 = math.cos(theta0)
    best = 0.0
    # breakpoints where g'' changes sign
    lo = 0.0
    if gamma > 1.0:
        ta = math.asin(1.0 / gamma)
        th = _wrap(theta0)
        # candidate break phases relative to theta0
        k = 0
        marks = np.empty(2 * (int(tau_land / TWO_PI) + 3))
        nm = 0
        base = -th
        while True:
            b1 = base + ta + TWO_PI * k
            b2 = base + math.pi - ta + TWO_PI * k
            if b1 > tau_land and b2 > tau_land:
                break
            if 0.0 < b1 < tau_land:
                marks[nm] = b1
                nm += 1
            if 0.0 < b2 < tau_land:
                marks[nm] = b2
                nm += 1
            k += 1
        marks = np.sort(marks[:nm])
    else:
        marks = np.empty(0)
        nm = 0
    for i in range(nm + 1):
        hi = marks[i] if i < nm else tau_land
        glo, dlo, _ = gap(lo, s0, c0, u, gamma)
        ghi, dhi, _ = gap(hi, s0, c0, u, gamma)
        if glo > best:
            best = glo
        if ghi > best:
            best = ghi
        if dlo > 0.0 and dhi <= 0.0:
            x = _refine_dg_root(lo, hi, s0, c0, u, gamma)
            gx, _, _ = gap(x, s0, c0, u, gamma)
            if gx > best:
                best = gx
        lo = hi
    return best
