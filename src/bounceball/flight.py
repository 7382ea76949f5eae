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

Long flights (local time variable)
----------------------------------
A nearly elastic ball makes flights of hundreds of cycles. Stepping a single
variable ``tau`` there fails: at ``tau ~ 1e3`` half the spacing of doubles
(1.1e-13) exceeds the last safe steps, ``tau + step == tau`` and the search
would never end. The solver therefore keeps its position as an origin ``T``
plus a local time ``s < REBASE`` (32 rad): at ``T`` the gap, relative velocity
and plate phase are evaluated once in a form without cancellation
(:func:`gap_far`), and from there the same expansion is used in ``s``
(:func:`gap_local`, an exact identity). Every step is still a safe step of the
same bound, so the guarantee above holds unchanged; only the final
``T + s`` is rounded, so the landing is reported to within
``max(tol, ulp(tau) / 2)``. The rounding error of the gap itself is about
``eps (|g| + Gamma tau)``, i.e. ``~ eps Gamma tau / |w|`` in phase at a
landing with relative velocity ``w``.

Where ``Gamma sin theta >= 1`` the plate falls away faster than gravity
(``g'' >= 0``); a ball leaving there with ``u >= 0`` cannot land before the
phase ``pi - arcsin(1/Gamma)`` and the solver jumps straight there. That is
how a ball leaves after riding the plate (eq. 7.3), where ``g = g' = g'' = 0``.
"""
from __future__ import annotations

from .units import TWO_PI

import math

import numpy as np
from numba import njit

DEFAULT_TOL = 1e-13
MAX_STEPS = 100_000  # far beyond any flight seen (< 100 steps); reaching it is reported
REBASE = 32.0  # longest local time before the solver's time origin moves (about 5 T)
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
def gap_far(tau, s0, c0, u, gamma):
    """:func:`gap` written for any flight length: the ball term as
    ``tau (u - tau/2)`` (the difference ``u - tau/2`` is exact near a landing,
    where ``tau ~ 2 u``), so ``g`` carries an absolute rounding error of about
    ``eps (|g| + Gamma tau)`` instead of ``eps u tau``. Also returns
    ``sin``/``cos`` of the plate phase ``theta0 + tau`` computed from the same
    ``sin tau``, ``cos tau``, so that a flight continued from ``tau`` in a local
    time variable (:func:`gap_local`) is the same curve."""
    if tau < 0.5:
        g, dg, ddg = gap(tau, s0, c0, u, gamma)
        sm = sin_minus_x(tau)
        omc = one_minus_cos(tau)
        sin_t = tau + sm
        cos_t = 1.0 - omc
    else:
        sin_t = math.sin(tau)
        cos_t = math.cos(tau)
        sm = sin_t - tau
        h = math.sin(0.5 * tau)
        omc = 2.0 * h * h
        g = tau * (u - 0.5 * tau) - gamma * (c0 * sm - s0 * omc)
        dg = (u - tau) + gamma * (c0 * omc + s0 * sin_t)
        ddg = -1.0 + gamma * (s0 * cos_t + c0 * sin_t)
    return g, dg, ddg, s0 * cos_t + c0 * sin_t, c0 * cos_t - s0 * sin_t


@njit(cache=True, inline="always")
def gap_local(s, g_t, dg_t, s_t, c_t, gamma):
    """Gap, relative velocity and acceleration a phase ``s`` after a point of
    the flight where the gap was ``g_t``, the relative velocity ``dg_t`` and
    the plate phase had sine ``s_t`` and cosine ``c_t``: the same expansion as
    :func:`gap` about a shifted origin (exact identity). With the origin at the
    take-off (``g_t = 0``, ``dg_t = u``) it is :func:`gap` bit for bit."""
    sm = sin_minus_x(s)
    omc = one_minus_cos(s)
    sin_t = s + sm
    cos_t = 1.0 - omc
    g = g_t + dg_t * s - 0.5 * s * s - gamma * (c_t * sm - s_t * omc)
    dg = dg_t - s + gamma * (c_t * omc + s_t * sin_t)
    ddg = -1.0 + gamma * (s_t * cos_t + c_t * sin_t)
    return g, dg, ddg


@njit(cache=True, inline="always")
def _two_sum(a, b):
    """``a + b`` rounded and its exact rounding error (Knuth's TwoSum)."""
    x = a + b
    bp = x - a
    ap = x - bp
    return x, (a - ap) + (b - bp)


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
        ball cannot leave (``u == 0`` with the plate pressing it up); ``nan``
        if the solver failed (see ``steps``).
    w : float
        Velocity relative to the plate at landing, ``<= 0`` (eq. 4.4 denominator).
    steps : int
        Number of safe steps taken (the cost); ``-1`` if the iteration cap
        ``MAX_STEPS`` was reached (a bug: callers turn it into a Python error).

    Notes
    -----
    The solver's position is kept as ``T + s``: an origin ``T`` (phase since
    take-off) at which the gap, the relative velocity and the plate phase are
    evaluated once by :func:`gap_far`, and a local time ``s`` measured from it
    (:func:`gap_local`). Whenever ``s`` exceeds ``REBASE`` the origin moves to
    the current position (split exactly into a double and a remainder with
    TwoSum), so ``s`` stays small: a safe step of ``1e-13`` still moves ``s``
    however long the flight (on a single variable ``tau ~ 1e3`` it would be
    below half the spacing of ``tau`` and the solver would stall). Flights
    shorter than ``REBASE`` never move the origin and are computed exactly as
    before. A step too small to change ``s`` at all (only possible for
    ``tol`` below ``~1e-14``) ends the search: the position cannot be resolved
    further, and it is still a safe (no-contact-yet) point.
    """
    s0 = math.sin(theta0)
    c0 = math.cos(theta0)
    big_a = 1.0 + gamma
    # origin of the local time variable and the flight state there
    t_org = 0.0
    g_t = 0.0
    dg_t = u
    s_t = s0
    c_t = c0
    s = 0.0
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
            return math.nan, 0.0, -1
        tau = t_org + s
        if t_above_lo <= tau < t_above_hi:
            t_above_lo = math.inf
            if t_above_hi <= REBASE and t_org == 0.0:
                s = t_above_hi
                g, dg, ddg = gap_local(s, g_t, dg_t, s_t, c_t, gamma)
            else:
                t_org = t_above_hi
                s = 0.0
                g_t, dg_t, ddg, s_t, c_t = gap_far(t_org, s0, c0, u, gamma)
                g = g_t
                dg = dg_t
            if g <= 0.0:  # touches the plate exactly at the plate's crest
                return t_org + s, (dg if dg < 0.0 else 0.0), steps
            continue
        # 1. convex stretch: plate falls away faster than g, ball cannot land
        if dg >= 0.0:
            d = leave_zone_end(theta0 + tau, gamma)
            if d > ZONE_EPS:
                s += d
                if s > REBASE:
                    t_org, s = _two_sum(t_org, s)
                    g_t, dg_t, _, s_t, c_t = gap_far(t_org, s0, c0, u, gamma)
                g, dg, ddg = gap_local(s, g_t, dg_t, s_t, c_t, gamma)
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
        if s_safe <= tol or s + s_safe == s:
            s += s_safe
            g, dg, ddg = gap_local(s, g_t, dg_t, s_t, c_t, gamma)
            w = dg if dg < 0.0 else 0.0
            return t_org + s, w, steps
        s += s_safe
        if s > REBASE:
            t_org, s = _two_sum(t_org, s)
            g_t, dg_t, _, s_t, c_t = gap_far(t_org, s0, c0, u, gamma)
        g, dg, ddg = gap_local(s, g_t, dg_t, s_t, c_t, gamma)
        if g <= 0.0:
            # the step's end is a root to rounding (no root lies strictly inside)
            w = dg if dg < 0.0 else 0.0
            return t_org + s, w, steps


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
def _apex_window(theta0, u, gamma, tau_land):
    """Sub-interval of ``[0, tau_land]`` that holds the largest gap.

    The ball's height is ``P(t) = H - (t - t_a)^2/2`` with apex time
    ``t_a = V0`` and apex height ``H``, and the plate never rises above
    ``Gamma``, so ``g(t) <= H + Gamma - (t - t_a)^2/2``. Any value ``L`` that
    ``g`` reaches in the flight bounds the maximum from below; beyond
    ``|t - t_a| > W = sqrt(2 (H + Gamma - L))`` the gap is below ``L``. Taking
    ``L`` at the lowest point of the plate nearest the apex (``g = P + Gamma``
    there) gives ``W <= pi``: the search costs O(1) however long the flight.
    """
    s0 = math.sin(theta0)
    c0 = math.cos(theta0)
    v0 = u + gamma * c0
    h = gamma * s0 + 0.5 * v0 * v0
    t_a = min(max(v0, 0.0), tau_land)
    best = gap_far(t_a, s0, c0, u, gamma)[0]
    # plate lowest (theta = 3 pi / 2 mod 2 pi) at the phase nearest t_a
    th = _wrap(theta0 + t_a)
    t_low = t_a + (1.5 * math.pi - th)
    if t_low - t_a > math.pi:
        t_low -= TWO_PI
    elif t_a - t_low > math.pi:
        t_low += TWO_PI
    for t in (t_low, t_low - TWO_PI, t_low + TWO_PI):
        if 0.0 <= t <= tau_land:
            gl = gap_far(t, s0, c0, u, gamma)[0]
            if gl > best:
                best = gl
    room = h + gamma - best
    w2 = 2.0 * max(room, 0.0) + 16.0 * 2.2e-16 * (abs(h) + gamma + abs(best)) + 1e-12
    w = math.sqrt(w2)
    return max(0.0, v0 - w), min(tau_land, v0 + w)


@njit(cache=True)
def max_separation(theta0, u, gamma, tau_land):
    """Largest gap between ball and plate during the flight ``[0, tau_land]``.

    ``g'`` is monotone between consecutive phases where ``Gamma sin theta = 1``
    (``g'' = 0``); each such piece holds at most one maximum of ``g``, found by a
    safeguarded Newton iteration on ``g' = 0``. Used for fig. 4.7. Flights
    longer than four drive cycles are searched only near their apex
    (:func:`_apex_window`), so the cost does not grow with the flight.
    """
    s0 = math.sin(theta0)
    c0 = math.cos(theta0)
    best = 0.0
    lo = 0.0
    hi_end = tau_land
    far = tau_land > 4.0 * TWO_PI
    if far:
        lo, hi_end = _apex_window(theta0, u, gamma, tau_land)
    # breakpoints where g'' changes sign
    if gamma > 1.0:
        ta = math.asin(1.0 / gamma)
        th = _wrap(theta0)
        # candidate break phases relative to theta0
        k = int(math.floor((lo + th) / TWO_PI)) - 1
        if k < 0:
            k = 0
        marks = np.empty(2 * (int((hi_end - lo) / TWO_PI) + 4))
        nm = 0
        base = -th
        while True:
            b1 = base + ta + TWO_PI * k
            b2 = base + math.pi - ta + TWO_PI * k
            if b1 > hi_end and b2 > hi_end:
                break
            if lo < b1 < hi_end:
                marks[nm] = b1
                nm += 1
            if lo < b2 < hi_end:
                marks[nm] = b2
                nm += 1
            k += 1
        marks = np.sort(marks[:nm])
    else:
        marks = np.empty(0)
        nm = 0
    for i in range(nm + 1):
        hi = marks[i] if i < nm else hi_end
        glo, dlo, _ = gap(lo, s0, c0, u, gamma)
        ghi, dhi, _ = gap(hi, s0, c0, u, gamma)
        if far:  # heights of a long flight: the form without cancellation
            glo = gap_far(lo, s0, c0, u, gamma)[0]
            ghi = gap_far(hi, s0, c0, u, gamma)[0]
        if glo > best:
            best = glo
        if ghi > best:
            best = ghi
        if dlo > 0.0 and dhi <= 0.0:
            x = _refine_dg_root(lo, hi, s0, c0, u, gamma)
            gx = gap_far(x, s0, c0, u, gamma)[0] if far else gap(x, s0, c0, u, gamma)[0]
            if gx > best:
                best = gx
        lo = hi
    return best


def landing(theta0: float, u: float, gamma: float, tol: float = DEFAULT_TOL):
    """:func:`first_landing` for Python callers: ``(tau, w, steps)``, raising a
    ``RuntimeError`` that names the flight if the solver failed."""
    tau, w, steps = first_landing(theta0, u, gamma, tol)
    if steps < 0:
        raise RuntimeError(
            f"bounceball: the landing solver did not converge (take-off phase {theta0!r}, "
            f"relative velocity {u!r}, gamma {gamma!r}); this is a bug, please report the input")
    return tau, w, steps
