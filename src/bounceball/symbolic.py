"""Symbolic derivation (sympy) of the fixed points, the Jacobian and the
bifurcation conditions straight from the map (4.6)-(4.7).

Nothing here is typed in from the thesis's results: the Jacobian comes from
implicit differentiation of (4.6), the fixed point from imposing (4.8)-(4.9),
and the thresholds from ``det(J - I) = 0`` and ``det(J + I) = 0``. Tests
compare these expressions with :mod:`bounceball.fixed_points` and with
(4.10)-(4.13), (7.4)-(7.5).
"""
from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import sympy as sp

__all__ = ["derive", "Derivation"]


@dataclass(frozen=True)
class Derivation:
    """Results of :func:`derive` (all sympy expressions).

    Attributes
    ----------
    symbols : dict
        ``phi0, phi1, V, Gamma, e, m, s`` (``s`` stands for ``Gamma sin phi*``).
    G : sp.Expr
        Left-hand side of (4.6), ``G(phi1; phi0, V) = 0``.
    V1 : sp.Expr
        Right-hand side of (4.7).
    jacobian : sp.Matrix
        General Jacobian of ``(phi0, V) -> (phi1, V1)``.
    fixed_velocity : sp.Expr
        ``V*`` from (4.6) with ``phi1 - phi0 = 2 pi m`` (eq. 4.11).
    fixed_cos : sp.Expr
        ``Gamma cos phi*`` from (4.7) at the fixed point (eq. 4.10).
    jacobian_fixed : sp.Matrix
        Jacobian at the fixed point in terms of ``e`` and ``s``.
    s_saddle_node, s_period_doubling : sp.Expr
        Values of ``s`` where an eigenvalue is +1 / -1.
    gamma_saddle_node, gamma_period_doubling : sp.Expr
        ``Gamma_m`` and ``Gamma'_m`` = ``sqrt(fixed_cos**2 + s**2)``.
    """

    symbols: dict
    G: sp.Expr
    V1: sp.Expr
    jacobian: sp.Matrix
    fixed_velocity: sp.Expr
    fixed_cos: sp.Expr
    jacobian_fixed: sp.Matrix
    s_saddle_node: sp.Expr
    s_period_doubling: sp.Expr
    gamma_saddle_node: sp.Expr
    gamma_period_doubling: sp.Expr


@lru_cache(maxsize=1)
def derive() -> Derivation:
    """Derive everything once (about a second) and cache it."""
    phi0, phi1, V, Gam, e, s = sp.symbols("phi0 phi1 V Gamma e s", real=True)
    m = sp.symbols("m", positive=True, integer=True)
    C = sp.symbols("C", real=True)  # Gamma cos(phi*) at the fixed point
    delta = phi1 - phi0
    G = -sp.Rational(1, 2) * delta ** 2 + V * delta + Gam * sp.sin(phi0) - Gam * sp.sin(phi1)  # (4.6)
    V1 = -e * V + e * delta + (1 + e) * Gam * sp.cos(phi1)  # (4.7)
    # implicit differentiation of G(phi1(phi0, V), phi0, V) = 0
    dphi1 = {x: -sp.diff(G, x) / sp.diff(G, phi1) for x in (phi0, V)}
    J = sp.Matrix([[dphi1[phi0], dphi1[V]],
                   [sp.diff(V1, phi0) + sp.diff(V1, phi1) * dphi1[phi0],
                    sp.diff(V1, V) + sp.diff(V1, phi1) * dphi1[V]]])
    # fixed point: phi1 = phi0 + 2 pi m, V1 = V
    at_fp = {phi1: phi0 + 2 * sp.pi * m}
    v_star = sp.solve(sp.Eq(G.subs(at_fp), 0), V)
    v_star = [v for v in v_star if v != 0][0] if len(v_star) > 1 else v_star[0]
    v_star = sp.simplify(v_star.subs(Gam * sp.sin(phi0) - Gam * sp.sin(phi0 + 2 * sp.pi * m), 0))
    v1_fp = V1.subs(at_fp).subs(V, v_star)
    v1_fp = v1_fp.subs(sp.cos(phi0 + 2 * sp.pi * m), sp.cos(phi0))
    cos_star = sp.solve(sp.Eq(v1_fp.subs(Gam * sp.cos(phi0), C), v_star), C)[0]
    Jf = J.subs(at_fp).subs(V, v_star)
    Jf = Jf.subs({sp.cos(phi0 + 2 * sp.pi * m): sp.cos(phi0),
                  sp.sin(phi0 + 2 * sp.pi * m): sp.sin(phi0)})
    Jf = Jf.subs(Gam * sp.cos(phi0), C).subs(Gam * sp.sin(phi0), s).subs(C, cos_star)
    Jf = sp.simplify(Jf)
    eye = sp.eye(2)
    s_sn = sp.solve(sp.simplify((Jf - eye).det()), s)
    s_pd = sp.solve(sp.simplify((Jf + eye).det()), s)
    s_sn = s_sn[0]
    s_pd = sp.simplify(s_pd[0])
    g_sn = sp.simplify(sp.sqrt(cos_star ** 2 + s_sn ** 2))
    g_pd = sp.simplify(sp.sqrt(cos_star ** 2 + s_pd ** 2))
    return Derivation(
        symbols={"phi0": phi0, "phi1": phi1, "V": V, "Gamma": Gam, "e": e, "m": m, "s": s},
        G=G, V1=V1, jacobian=J, fixed_velocity=v_star, fixed_cos=sp.simplify(cos_star),
        jacobian_fixed=Jf, s_saddle_node=s_sn, s_period_doubling=s_pd,
        gamma_saddle_node=g_sn, gamma_period_doubling=g_pd)
