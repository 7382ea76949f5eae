"""Period-m fixed points of the map, their stability and the bifurcation
thresholds Gamma_m (saddle-node) and Gamma'_m (period doubling).

``m`` counts drive cycles, as every ``period`` in :mod:`bounceball` does: a
period-m fixed point is one flight lasting m cycles, ``phi_n = phi_{n-1} + 2 pi m``
(4.8).

Fixed points (4.8)-(4.11): ``phi_n = phi_{n-1} + 2 pi m``, ``V* = m pi`` and
``Gamma cos phi* = m pi (1 - e)/(1 + e)``. With ``s = Gamma sin phi*`` the
Jacobian of (4.6)-(4.7) at the fixed point is (derived in
:mod:`bounceball.symbolic`)

    J = [[1,          1 + e              ],
         [-(1 + e) s, e**2 - (1 + e)**2 s]],   det J = e**2,

so an eigenvalue +1 needs ``s = 0`` (saddle-node, eq. 4.12) and an eigenvalue
-1 needs ``s = 2 (1 + e**2)/(1 + e)**2`` (period doubling, eq. 4.13); the
branch ``0 < s < 2 (1 + e**2)/(1 + e)**2`` is stable. For ``e = 0`` these are
(7.4) and (7.5).
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from .validation import (M_MAX_NUMERIC, check_gamma, check_m, check_real, check_restitution,
                      check_velocity)
from .flight import DEFAULT_TOL, TWO_PI, landing
from .impact import DEFAULT_CHATTER_TOL
from .mapping import FAIL, advance

__all__ = ["fixed_points", "jacobian", "thresholds", "restitution_from_threshold",
           "map_jacobian", "find_fixed_point", "stability_boundary"]


def _cos_star(m: int, restitution: float) -> float:
    """``Gamma cos phi*`` of eq. (4.10)."""
    return m * math.pi * (1.0 - restitution) / (1.0 + restitution)


def _pd_sine(restitution: float) -> float:
    """``Gamma sin phi*`` at the period-doubling threshold."""
    return 2.0 * (1.0 + restitution ** 2) / (1.0 + restitution) ** 2


def thresholds(restitution: float, m: int = 1) -> tuple[float, float]:
    """``(Gamma_m, Gamma'_m)`` from (4.12)-(4.13) for the period-m motion (one
    flight of m drive cycles, m in [1, 1e5]); for ``e = 0`` these are
    ``m pi`` and ``sqrt(m^2 pi^2 + 4)`` (7.4)-(7.5).

    Examples
    --------
    >>> [round(x, 2) for x in thresholds(0.25)]
    [1.88, 2.32]
    """
    e = check_restitution(restitution)
    m = check_m(m)
    c = _cos_star(m, e)
    return c, math.hypot(c, _pd_sine(e))


def jacobian(gamma: float, restitution: float, m: int = 1, branch: int = +1) -> np.ndarray:
    """Closed-form Jacobian of the map at the period-m fixed point.

    ``branch = +1`` takes ``sin phi* > 0`` (the node), ``-1`` the saddle;
    ``m`` is the period in drive cycles, in [1, 1e5].
    Raises ``ValueError`` if ``Gamma < Gamma_m`` (no fixed point).
    """
    gamma = check_gamma(gamma)
    e = check_restitution(restitution)
    m = check_m(m)
    if (isinstance(branch, (bool, np.bool_)) or not isinstance(branch, (int, np.integer))
            or branch not in (+1, -1)):
        raise ValueError(f"branch must be the integer +1 or -1, got {branch!r}")
    c = _cos_star(m, e)
    if gamma < c:
        raise ValueError(f"gamma must be >= Gamma_m = m pi (1 - restitution)/(1 + restitution) = "
                         f"{c:.6g} (4.12) for a period-{m} fixed point at restitution {e!r}, "
                         f"got {gamma!r}")
    s = branch * math.sqrt(max(gamma * gamma - c * c, 0.0))
    return np.array([[1.0, 1.0 + e], [-(1.0 + e) * s, e * e - (1.0 + e) ** 2 * s]])


def map_jacobian(phase: float, velocity: float, gamma: float, restitution: float,
                 m: int = 1, h: float = 1e-6) -> np.ndarray:
    """Jacobian of the map ``(phi, V) -> (phi', V')`` composed over ``m``
    flights, by central differences of the exact event loop (no closed form
    used). The map must be a pure bounce sequence near the point. At a
    period-m fixed point (4.8), which is one flight of m drive cycles, the
    Jacobian of that fixed point is the one-flight map's, ``m=1``.

    Parameters
    ----------
    phase, velocity : float
        Take-off phase [rad] and *absolute* take-off velocity ``V`` (not below
        the plate's ``Gamma cos(phase)``).
    gamma, restitution : float
        ``Gamma`` in [0, 1e6], ``e`` in [0, 1].
    m : int
        Flights composed (not drive cycles), in [1, 1000].
    h : float
        Finite-difference step, in [1e-10, 1e-2].
    """
    phase = check_real("phase", phase, low=-1e6, high=1e6)
    velocity = check_velocity("velocity", velocity)
    gamma = check_gamma(gamma)
    restitution = check_restitution(restitution)
    m = check_m(m, M_MAX_NUMERIC)
    h = check_real("h", h, low=1e-10, high=1e-2)
    if velocity - h < gamma * math.cos(phase) - 1e-12 * (1.0 + abs(velocity)):
        raise ValueError(f"velocity must be at least the plate velocity Gamma cos(phase) + h = "
                         f"{gamma * math.cos(phase) + h:.6g} (a ball leaving the plate), "
                         f"got {velocity!r}")
    def f(ph, v):
        return _map(ph, v, gamma, restitution, m)
    J = np.empty((2, 2))
    J[:, 0] = (f(phase + h, velocity) - f(phase - h, velocity)) / (2 * h)
    J[:, 1] = (f(phase, velocity + h) - f(phase, velocity - h)) / (2 * h)
    return J


def fixed_points(gamma: float, restitution: float, m: int = 1) -> pd.DataFrame:
    """All period-m fixed points (one flight of m drive cycles, m in [1, 1e5])
    at ``Gamma``, with stability and physicality.

    A map fixed point is a *physical* motion only if (a) the ball's first
    contact after take-off is the landing 2 pi m later (the parabola must not
    pass through the plate on the way), and (b) the ball actually leaves at
    take-off: for ``e = 0`` it lands with zero relative velocity and leaves at
    once only if ``Gamma sin phi* > 1`` (otherwise it is caught riding, 7.3).

    Returns
    -------
    pandas.DataFrame
        Rows ``phase`` (in [0, 2 pi)), ``velocity`` (= m pi), ``relative_velocity``
        (take-off, relative to the plate), ``branch`` (+1 node / -1 saddle),
        ``eig1``, ``eig2`` (complex), ``stable``, ``physical`` and ``reason``.
        Empty when ``Gamma < Gamma_m``.
    """
    gamma = check_gamma(gamma)
    e = check_restitution(restitution)
    m = check_m(m)
    c = _cos_star(m, e)
    rows = []
    if gamma >= c and gamma > 0:
        base = math.acos(min(1.0, c / gamma))
        branches = (+1,) if base == 0.0 else (+1, -1)
        for br in branches:
            phase = base if br > 0 else TWO_PI - base
            J = jacobian(gamma, e, m, br)
            eig = np.linalg.eigvals(J.astype(complex))
            eig = eig[np.argsort(-np.abs(eig))]
            stable = bool(np.all(np.abs(eig) < 1.0))
            v_star = m * math.pi
            u_star = v_star - gamma * math.cos(phase)
            s = gamma * math.sin(phase)
            reason = ""
            if u_star < 0:
                reason = "take-off velocity below the plate's"
            elif u_star <= 1e-14 and not s > 1.0:
                reason = "e = 0 landing is caught riding the plate (Gamma sin phi* <= 1)"
            else:
                tau, _, _ = landing(phase, max(u_star, 0.0), gamma, DEFAULT_TOL)
                if abs(tau - TWO_PI * m) > 1e-8 * m:
                    reason = (f"ball meets the plate after {tau / TWO_PI:.6g} T, "
                              f"before the {m} T of the fixed point")
            rows.append({"m": m, "phase": phase, "velocity": v_star,
                         "relative_velocity": u_star, "branch": br,
                         "eig1": eig[0], "eig2": eig[1], "stable": stable,
                         "physical": reason == "", "reason": reason})
    cols = ["m", "phase", "velocity", "relative_velocity", "branch", "eig1", "eig2",
            "stable", "physical", "reason"]
    return pd.DataFrame(rows, columns=cols)


def _map(ph: float, v: float, gamma: float, e: float, m: int) -> np.ndarray:
    """m flights of the exact event loop from take-off ``(phi, V)``."""
    k = math.floor(ph / TWO_PI)
    th = ph - TWO_PI * k
    u = v - gamma * math.cos(th)
    if u < 0:
        if u > -1e-12 * (1.0 + abs(v)):
            u = 0.0
        else:
            raise ValueError(f"velocity {float(v)!r} is below the plate velocity gamma cos(phase) "
                             f"= {gamma * math.cos(th):.6g} at phase {float(ph)!r} (gamma "
                             f"{gamma!r}): not a take-off")
    for _ in range(m):
        k, th_l, tau, w, outcome, k, th, u, wait, steps = advance(
            np.int64(k), th, u, gamma, e, DEFAULT_TOL, DEFAULT_CHATTER_TOL)
        if outcome == FAIL:
            raise RuntimeError(f"bounceball: the landing solver did not converge (gamma="
                               f"{gamma!r}, restitution={e!r}); please report the input")
        if outcome != 0:
            raise ValueError(f"the ball sticks or chatters near (phase, velocity) = "
                             f"({float(ph)!r}, {float(v)!r}) at gamma {gamma!r}, restitution "
                             f"{e!r}: the map is not differentiable there")
    return np.array([TWO_PI * k + th, u + gamma * math.cos(th)])


def find_fixed_point(gamma: float, restitution: float, m: int = 1,
                     guess: tuple[float, float] | None = None) -> tuple[float, float]:
    """Solve ``map(phi, V) = (phi + 2 pi m, V)``, one flight lasting m drive
    cycles (4.8)-(4.9), by Newton's method on the exact event loop
    (finite-difference Jacobian), independent of (4.10)-(4.11).

    Parameters
    ----------
    gamma, restitution : float
        ``Gamma`` in [0, 1e6] and ``e`` in [0, 1]. A period-m fixed point
        exists only for ``Gamma >= Gamma_m`` (4.12); below it a ``ValueError``
        is raised (that one closed-form value is the only thing taken from
        the theory).
    m : int
        Period in drive cycles, in [1, 1000].
    guess : (float, float), optional
        Start ``(phase, absolute velocity)``; default next to the node of (4.10).

    Returns
    -------
    (phase in [0, 2 pi), velocity)
    """
    gamma = check_gamma(gamma)
    e = check_restitution(restitution)
    m = check_m(m, M_MAX_NUMERIC)
    c = _cos_star(m, e)
    if gamma < c or gamma == 0.0:
        raise ValueError(f"gamma must be > 0 and >= Gamma_m = m pi (1 - restitution)/"
                         f"(1 + restitution) = {c:.6g} (4.12) for a period-{m} fixed point to "
                         f"exist at restitution {e!r}, got {gamma!r}")
    if guess is None:  # next to the node, closer than its distance to phase 0
        phase_star = math.acos(min(1.0, c / gamma))
        delta = min(0.01, 0.1 * phase_star)
        guess = (phase_star + delta, m * math.pi + delta)
    else:
        if isinstance(guess, (str, bytes)) or np.ndim(guess) != 1 or len(guess) != 2:
            raise ValueError(f"guess must be a pair (phase, velocity), got {guess!r}")
        guess = (check_real("guess[0] (phase)", guess[0], low=-1e6, high=1e6),
                 check_velocity("guess[1] (velocity)", guess[1]))
    x = np.array(guess, dtype=float)
    for _ in range(50):
        # a period-m fixed point (4.8) is ONE flight lasting m drive cycles
        r = _map(x[0], x[1], gamma, e, 1) - x - np.array([TWO_PI * m, 0.0])
        # 1e-13, or a few rounding units of the phase and velocity for long flights
        if np.max(np.abs(r)) < max(1e-13, 8 * 2.2e-16 * (abs(x[0]) + TWO_PI * m + abs(x[1]))):
            break
        J = map_jacobian(x[0], x[1], gamma, e, 1) - np.eye(2)
        x = x - np.linalg.solve(J, r)
        if not np.all(np.isfinite(x)):
            break
    else:
        raise RuntimeError(f"find_fixed_point: Newton did not converge from guess {guess!r} "
                           f"(gamma={gamma!r}, restitution={e!r}, m={m}); try another guess")
    if not np.all(np.isfinite(x)):
        raise RuntimeError(f"find_fixed_point: Newton diverged from guess {guess!r} "
                           f"(gamma={gamma!r}, restitution={e!r}, m={m}); try another guess")
    return float(x[0] % TWO_PI), float(x[1])


def stability_boundary(restitution: float, m: int = 1, *, xtol: float = 1e-12) -> float:
    """Locate Gamma'_m from the *numerical* map alone: the fixed point found
    by :func:`find_fixed_point` and the eigenvalues of :func:`map_jacobian`
    (finite differences of the exact event loop); Brent's method on Gamma
    for the smaller eigenvalue crossing -1. Checks (4.13) independently.
    ``m``: period in drive cycles, in [1, 1000]; ``xtol`` in [1e-15, 1e-2]."""
    e = check_restitution(restitution)
    m = check_m(m, M_MAX_NUMERIC)
    xtol = check_real("xtol", xtol, low=1e-15, high=1e-2)
    if e == 0.0:
        raise ValueError("restitution must be in (0, 1]: for e = 0 the fixed point sits on "
                         "the sticking boundary and the map is not differentiable there")

    def f(g):
        ph, v = find_fixed_point(g, e, m)
        J = map_jacobian(ph, v, g, e, 1)  # one flight of m cycles
        return float(np.min(np.real(np.linalg.eigvals(J)))) + 1.0
    c, gp = thresholds(e, m)
    lo = c + 0.3 * (gp - c)
    hi = gp + 0.3 * (gp - c)
    return brentq(f, lo, hi, xtol=xtol)


def restitution_from_threshold(gamma_c: float, kind: str = "saddle-node", m: int = 1) -> float:
    """The ``e`` that places a threshold at ``gamma_c``.

    ``kind="saddle-node"`` inverts (4.12): ``e = (m pi - Gamma_c)/(m pi + Gamma_c)``;
    ``kind="period-doubling"`` inverts (4.13) numerically (Gamma'_m decreases
    monotonically from ``sqrt(m^2 pi^2 + 4)`` at e = 0 to 1 at e = 1).
    The thesis's e ~ 0.27 from Gamma_c = 1.8 (ch. 4.4) is the saddle-node
    inversion; the period-doubling one gives about 0.40. ``m`` (drive cycles)
    in [1, 1e5].
    """
    m = check_m(m)
    if not isinstance(kind, str) or kind not in ("saddle-node", "period-doubling"):
        raise ValueError(f"kind must be 'saddle-node' or 'period-doubling', got {kind!r}")
    if kind == "saddle-node":
        g = check_real("gamma_c", gamma_c, low=0.0, high=m * math.pi, low_open=True)
        return (m * math.pi - g) / (m * math.pi + g)
    if kind == "period-doubling":
        top = math.sqrt(m * m * math.pi ** 2 + 4.0)
        g = check_real("gamma_c", gamma_c, low=1.0, high=top)
        if g == top:
            return 0.0
        if g == 1.0:
            return 1.0
        return brentq(lambda e: thresholds(e, m)[1] - g, 0.0, 1.0, xtol=1e-15)
    raise ValueError(f"kind must be 'saddle-node' or 'period-doubling', got {kind!r}")
