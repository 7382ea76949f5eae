"""Vibrated hopper discharge by effective gravity (ch. 8.3, eqs. 8.1-8.6).

The instantaneous discharge rate follows Beverloo-type scaling with the
effective gravity on the bed, ``rate ~ rho_b sqrt(g_eff) D_h^(5/2)`` (8.1).
Over one cycle ``g_eff`` is (8.2): ``g (1 - Gamma sin phi)`` while the bed
rests on the hopper, 0 in flight, and the mean deceleration of the impact
(8.3) over a short impact of duration ``dphi``. The bed is a completely
inelastic ball: it leaves at ``phi_0 = arcsin(1/Gamma)`` (7.3) and lands at
``phi_1`` from (7.1). Averaging gives (8.5) for Gamma > 1 and (8.6) for
Gamma <= 1, normalised by the rate of the hopper at rest.
"""
from __future__ import annotations

import math
from functools import lru_cache

import pandas as pd
from scipy.integrate import quad

from .validation import check_gamma, check_gammas, check_positive, check_real
from .flight import DEFAULT_TOL, TWO_PI, landing

__all__ = ["takeoff_landing", "discharge_ratio", "discharge_rate", "discharge_curve",
           "validity_limit"]


def takeoff_landing(gamma: float) -> tuple[float, float]:
    """``(phi_0, phi_1)``: take-off (7.3) and landing (7.1) phases of the
    inelastic bed, phi_1 as an absolute phase after phi_0 (it may exceed 2 pi).
    ``gamma`` in (1, 1e6]."""
    gamma = check_gamma(gamma)
    if gamma <= 1.0:
        raise ValueError(f"gamma must be > 1 for the bed to leave the hopper floor, got {gamma!r}")
    phi0 = math.asin(1.0 / gamma)
    tau, _, _ = landing(phi0, 0.0, gamma, DEFAULT_TOL)
    return phi0, phi0 + tau


def _rest_integral(a: float, b: float, gamma: float) -> float:
    """Integral of sqrt(1 - Gamma sin phi) over [a, b]."""
    val, _ = quad(lambda p: math.sqrt(max(1.0 - gamma * math.sin(p), 0.0)), a, b,
                  limit=200, epsabs=1e-13, epsrel=1e-12)
    return val


def _check_dphi(dphi) -> float:
    return check_real("dphi", dphi, low=0.0, high=TWO_PI, low_open=True, high_open=True)


def validity_limit(dphi: float = 0.0) -> float:
    """Largest Gamma for which (8.5) holds: the bed must land and finish its
    impact inside the cycle it left, ``phi_1(Gamma) + dphi <= 2 pi``.

    Parameters
    ----------
    dphi : float
        Dimensionless impact duration ``w Delta t`` in [0, 2 pi); the default 0
        is the short-impact limit, about 2.975: the bed, taking off at
        ``phi_0 = arcsin(1/Gamma)``, lands exactly at the end of the cycle
        (below ``sqrt(pi^2 + 1) = 3.30``, where the flight itself lasts a whole
        period). A longer impact lowers the limit; as ``dphi -> 0`` it rises to
        the short-impact limit. The returned Gamma itself is inside the model
        (``discharge_ratio(validity_limit(dphi), dphi)`` works).

    Raises
    ------
    ValueError
        If no ``Gamma > 1`` satisfies the condition (``dphi`` too long for even
        the shortest flights).
    """
    dphi = check_real("dphi", dphi, low=0.0, high=TWO_PI, high_open=True)
    return _validity_limit(dphi)


@lru_cache(maxsize=64)
def _validity_limit(dphi: float) -> float:
    from scipy.optimize import brentq
    lo, hi = 1.0 + 1e-9, math.sqrt(math.pi ** 2 + 1)
    def f(g):
        return takeoff_landing(g)[1] + dphi - TWO_PI
    if f(lo) > 0:
        raise ValueError(f"dphi = {dphi!r} is too long: even the flight just above Gamma = 1 "
                         f"does not leave room for the impact within the cycle (8.5)")
    g = brentq(f, lo, hi, xtol=1e-14)
    # the root to within xtol may sit a few ulps outside: step down until the limit itself
    # passes discharge_ratio's test phi_1 + dphi <= 2 pi (so the curve can end exactly there)
    for _ in range(1000):
        if not takeoff_landing(g)[1] + dphi > TWO_PI:
            break
        g = math.nextafter(g, 0.0)
    return g


def discharge_ratio(gamma: float, dphi: float) -> float:
    """Mean discharge rate of the vibrated hopper over that at rest, D/D0.

    Parameters
    ----------
    gamma : float
        ``Gamma`` in [0, 1e6].
    dphi : float
        Dimensionless impact duration ``w Delta t`` in (0, 2 pi) (only used for
        Gamma > 1; the thesis fits it at Gamma = 2, f = 20 Hz).

    Returns
    -------
    float
        (8.6) for Gamma <= 1, (8.5) for Gamma > 1.

    Raises
    ------
    ValueError
        If the model's assumptions fail: the bed would land after the end of
        the cycle (``phi_1 + dphi > 2 pi``), i.e. Gamma above
        ``validity_limit(dphi)`` (about 2.9 for small dphi).
    """
    gamma = check_gamma(gamma)
    dphi = _check_dphi(dphi)
    if gamma <= 1.0:
        return _rest_integral(0.0, TWO_PI, gamma) / TWO_PI  # (8.6)
    if gamma > math.sqrt(math.pi ** 2 + 1):
        phi1 = math.inf  # the flight alone lasts more than a cycle (fig 7.4)
    else:
        phi0, phi1 = takeoff_landing(gamma)
    if phi1 + dphi > TWO_PI:
        try:
            limit = f"valid for gamma <= validity_limit(dphi) = {validity_limit(dphi):.4f}"
        except ValueError:
            limit = f"no gamma > 1 leaves room for an impact of dphi = {dphi:g}"
        raise ValueError(
            f"gamma = {gamma:g} is outside the hopper model's range: the bed lands at phase "
            f"{phi1:.4f} (+ dphi = {dphi:g}) after the end of the cycle (2 pi); eq. (8.5) "
            f"assumes landing within the cycle, {limit}")
    dv = gamma * math.cos(phi1) - gamma * math.cos(phi0) + (phi1 - phi0)  # velocity change (8.3)
    impact = math.sqrt(dv) * math.sqrt(dphi)
    return (_rest_integral(0.0, phi0, gamma) + impact + _rest_integral(phi1, TWO_PI, gamma)) / TWO_PI


def discharge_rate(gamma: float, dphi: float, *, bulk_density: float, outlet_diameter: float,
                   particle_diameter: float = 0.0, g: float = 9.81, c: float = 0.58,
                   k: float = 1.4) -> float:
    """Absolute mean discharge rate [kg/s] of a vibrated 3D hopper: the
    Beverloo rate ``c rho_b sqrt(g) (D_h - k d)^(5/2)`` (Nedderman et al. 1982,
    eq. 8.1 at rest) times :func:`discharge_ratio`. Constants are parameters
    (SI: ``bulk_density`` kg/m^3, diameters m, ``g`` m/s^2), each positive and
    finite; a rate that overflows is refused."""
    rho = check_positive("bulk_density", bulk_density)
    D = check_positive("outlet_diameter", outlet_diameter)
    d = check_real("particle_diameter", particle_diameter, low=0.0)
    g = check_positive("g", g)
    c = check_positive("c", c)
    k = check_real("k", k, low=0.0)
    eff = D - k * d
    if eff <= 0:
        raise ValueError(f"outlet_diameter must exceed k * particle_diameter = {k * d:g}, got {D:g}")
    try:
        rate = c * rho * math.sqrt(g) * eff ** 2.5 * discharge_ratio(gamma, dphi)
    except OverflowError:
        rate = math.inf
    if not math.isfinite(rate):
        raise ValueError(f"the rate overflows: bulk_density={rho:g}, outlet_diameter={D:g}, "
                         f"g={g:g}, c={c:g} are too large together")
    return rate


def discharge_curve(gammas, dphi: float) -> pd.DataFrame:
    """D/D0 over a Gamma range (fig 8.6).

    ``gammas`` (a non-empty sequence of numbers in [0, 1e6]) and ``dphi`` (in
    (0, 2 pi)) are checked first; bad values raise ``ValueError``. Gamma values
    above ``validity_limit(dphi)``, where the model does not apply, are listed
    in ``attrs['outside']`` and left out of the frame (and ``attrs['limit']``
    is that limit; 1.0 if ``dphi`` is so long that only (8.6), Gamma <= 1,
    applies).
    """
    g = check_gammas(gammas)
    dphi = _check_dphi(dphi)
    try:
        limit = validity_limit(dphi)
    except ValueError:
        limit = 1.0
    rows, outside = [], []
    for gm in g:
        if gm > 1.0 and not gm <= limit:
            outside.append(float(gm))
            continue
        try:
            rows.append((gm, dphi, discharge_ratio(gm, dphi)))
        except ValueError as exc:
            if "outside the hopper model" not in str(exc):
                raise
            outside.append(float(gm))
    df = pd.DataFrame(rows, columns=["gamma", "dphi", "ratio"])
    df.attrs["outside"] = outside
    df.attrs["limit"] = limit
    return df
