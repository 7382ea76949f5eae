"""Period-m fixed points of the map, their stability and the bifurcation
thresholds Gamma_m (saddle-node) and Gamma'_m (period doubling).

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

from ._checks import check_gamma, check_int, check_real, check_restitution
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
    """``(Gamma_m, Gamma'_m)`` from (4.12)-(4.13); for ``e = 0`` these are
    ``m pi`` and ``sqrt(m^2 pi^2 + 4)`` (7.4)-(7.5).

    Examples
    --------
    >>> [round(x, 2) for x in thresholds(0.25)]
    [1.88, 2.32]
    """
    e = check_restitution(restitution)
    m = check_int("m", m, 1)
    c = _cos_star(m, e)
    return c, math.hypot(c, _pd_sine(e))


def jacobian(gamma: float, restitution: float, m: int = 1, branch: int = +1) -> np.ndarray:
    """Closed-form Jacobian of the map at the period-m fixed point.

    ``branch = +1`` takes ``sin phi* > 0`` (the node), ``-1`` the saddle.
    Raises ``ValueError`` if ``Gamma < Gamma_m`` (no fixed point).
    """
    gamma = check_gamma(gamma)
    e = check_restitution(restitution)
    m = check_int("m", m, 1)
    c = _cos_star(m, e)
    if gamma < c:
        raise ValueError(f"gamma must be >= Gamma_m = {c:.6g} for a period-{m} fixed point, got {gamma}")
    if branch not in (+1, -1):
        raise ValueError(f"branch must be +1 or -1, got {branch!r}")
    s = branch * math.sqrt(max(gamma * gamma - c * c, 0.0))
    return np.array([[1.0, 1.0 + e], [-(1.0 + e) * s, e * e - (1.0 + e) ** 2 * s]])


def map_jacobian(phase: float, velocity: float, gamma: float, restitution: float,
                 m: int = 1, h: float = 1e-6) -> np.ndarray:
    """Jacobian of the m-fold map ``(phi, V) -> (phi', V')`` by central
    differences of the exact event loop (no closed form used). The map must
    be a pure bounce sequence near the point."""
    def f(ph, v):
        return _map(ph, v, gamma, restitution, m)
    J = np.empty((2, 2))
    J[:, 0] = (f(phase + h, velocity) - f(phase - h, velocity)) / (2 * h)
    J[:, 1] = (f(phase, velocity + h) - f(phase, velocity - h)) / (2 * h)
    return J


def fixed_points(gamma: float, restitution: float, m: int = 1) -> pd.DataFrame:
    """All period-m fixed points at ``Gamma``, with stability and physicality.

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
    m = check_int("m", m, 1)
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
        raise ValueError("take-off velocity below the plate's")
    for _ in range(m):
        k, th_l, tau, w, outcome, k, th, u, wait, steps = advance(
            np.int64(k), th, u, gamma, e, DEFAULT_TOL, DEFAULT_CHATTER_TOL)
        if outcome == FAIL:
            raise RuntimeError(f"bounceball: the landing solver did not converge (gamma="
                               f"{gamma!r}, restitution={e!r}); please report the input")
        if outcome != 0:
            raise ValueError("the ball sticks or chatters near this point")
    return np.array([TWO_PI * k + th, u + gamma * math.cos(th)])


def find_fixed_point(gamma: float, restitution: float, m: int = 1,
                     guess: tuple[float, float] | None = None) -> tuple[float, float]:
    """Solve ``map^m(phi, V) = (phi + 2 pi m, V)`` by Newton's method on the
    exact event loop (finite-difference Jacobian), independent of (4.10)-(4.11)."""
    gamma = check_gamma(gamma)
    e = check_restitution(restitution)
    m = check_int("m", m, 1)
    if guess is None:
        c = _cos_star(m, e)
        guess = (math.acos(min(1.0, c / gamma)) + 0.01, m * math.pi + 0.01)
    x = np.array(guess, dtype=float)
    for _ in range(50):
        r = _map(x[0], x[1], gamma, e, m) - x - np.array([TWO_PI * m, 0.0])
        if np.max(np.abs(r)) < 1e-13:
            break
        J = map_jacobian(x[0], x[1], gamma, e, m) - np.eye(2)
        x = x - np.linalg.solve(J, r)
    else:
        raise RuntimeError("find_fixed_point: Newton did not converge")
    return float(x[0] % TWO_PI), float(x[1])


def stability_boundary(restitution: float, m: int = 1, *, xtol: float = 1e-12) -> float:
    """Locate Gamma'_m from the *numerical* map alone: the fixed point found
    by :func:`find_fixed_point` and the eigenvalues of :func:`map_jacobian`
    (finite differences of the exact event loop); Brent's method on Gamma
    for the smaller eigenvalue crossing -1. Checks (4.13) independently."""
    e = check_restitution(restitution)
    m = check_int("m", m, 1)
    if e == 0.0:
        raise ValueError("restitution must be in (0, 1]: for e = 0 the fixed point sits on "
                         "the sticking boundary and the map is not differentiable there")

    def f(g):
        ph, v = find_fixed_point(g, e, m)
        J = map_jacobian(ph, v, g, e, m)
        return float(np.min(np.real(np.linalg.eigvals(J)))) + 1.0
    c, gp = thresholds(e, m)
    lo = max(c + 0.3 * (gp - c), c * 1.001)
    hi = gp + 0.3 * (gp - c)
    return brentq(f, lo, hi, xtol=xtol)


def restitution_from_threshold(gamma_c: float, kind: str = "saddle-node", m: int = 1) -> float:
    """The ``e`` that places a threshold at ``gamma_c``.

    ``kind="saddle-node"`` inverts (4.12): ``e = (m pi - Gamma_c)/(m pi + Gamma_c)``;
    ``kind="period-doubling"`` inverts (4.13) numerically (Gamma'_m decreases
    monotonically from ``sqrt(m^2 pi^2 + 4)`` at e = 0 to 1 at e = 1).
    The thesis's e ~ 0.27 from Gamma_c = 1.8 (ch. 4.4) is the saddle-node
    inversion; the period-doubling one gives about 0.40.
    """
    m = check_int("m", m, 1)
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
