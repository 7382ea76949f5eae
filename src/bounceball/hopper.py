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

import numpy as np
import pandas as pd
from scipy.integrate import quad

from ._checks import check_gamma, check_positive, check_real
from .flight import DEFAULT_TOL, TWO_PI, landing

__all__ = ["takeoff_landing", "discharge_ratio", "discharge_rate", "discharge_curve",
           "validity_limit"]


def takeoff_landing(gamma: float) -> tuple[float, float]:
    """``(phi_0, phi_1)``: take-off (7.3) and landing (7.1) phases of the
    inelastic bed, phi_1 as an absolute phase after phi_0 (it may exceed 2 pi)."""
    gamma = check_real("gamma", gamma, low=1.0, low_open=True)
    phi0 = math.asin(1.0 / gamma)
    tau, _, _ = landing(phi0, 0.0, gamma, DEFAULT_TOL)
    return phi0, phi0 + tau


def _rest_integral(a: float, b: float, gamma: float) -> float:
    """Integral of sqrt(1 - Gamma sin phi) over [a, b]."""
    val, _ = quad(lambda p: math.sqrt(max(1.0 - gamma * math.sin(p), 0.0)), a, b,
                  limit=200, epsabs=1e-13, epsrel=1e-12)
    return val


def validity_limit() -> float:
    """Largest Gamma for which (8.5) holds: the bed must land inside the
    cycle it left (phi_1 + dphi <= 2 pi, taken here with dphi -> 0)."""
    from scipy.optimize import brentq
    return brentq(lambda g: takeoff_landing(g)[1] - TWO_PI, 1.0 + 1e-9, math.sqrt(math.pi ** 2 + 1),
                  xtol=1e-14)


def discharge_ratio(gamma: float, dphi: float) -> float:
    """Mean discharge rate of the vibrated hopper over that at rest, D/D0.

    Parameters
    ----------
    gamma : float
        ``Gamma >= 0``.
    dphi : float
        Dimensionless impact duration ``w Delta t`` > 0 (only used for Gamma > 1;
        the thesis fits it at Gamma = 2, f = 20 Hz).

    Returns
    -------
    float
        (8.6) for Gamma <= 1, (8.5) for Gamma > 1.

    Raises
    ------
    ValueError
        If the model's assumptions fail: the bed would land after the end of
        the cycle (``phi_1 + dphi > 2 pi``), i.e. Gamma above
        :func:`validity_limit` (about 2.9 for small dphi).
    """
    gamma = check_gamma(gamma)
    dphi = check_positive("dphi", dphi)
    if gamma <= 1.0:
        return _rest_integral(0.0, TWO_PI, gamma) / TWO_PI  # (8.6)
    phi0, phi1 = takeoff_landing(gamma)
    if phi1 + dphi > TWO_PI:
        raise ValueError(
            f"gamma = {gamma:g} is outside the hopper model's range: the bed lands at phase "
            f"{phi1:.4f} (+ dphi = {dphi:g}) after the end of the cycle (2 pi); eq. (8.5) "
            f"assumes landing within the cycle, valid for gamma <= {validity_limit():.4f} "
            f"minus the impact duration")
    dv = gamma * math.cos(phi1) - gamma * math.cos(phi0) + (phi1 - phi0)  # velocity change (8.3)
    impact = math.sqrt(dv) * math.sqrt(dphi)
    return (_rest_integral(0.0, phi0, gamma) + impact + _rest_integral(phi1, TWO_PI, gamma)) / TWO_PI


def discharge_rate(gamma: float, dphi: float, *, bulk_density: float, outlet_diameter: float,
                   particle_diameter: float = 0.0, g: float = 9.81, c: float = 0.58,
                   k: float = 1.4) -> float:
    """Absolute mean discharge rate [kg/s] of a vibrated 3D hopper: the
    Beverloo rate ``c rho_b sqrt(g) (D_h - k d)^(5/2)`` (Nedderman et al. 1982,
    eq. 8.1 at rest) times :func:`discharge_ratio`. Constants are parameters."""
    rho = check_positive("bulk_density", bulk_density)
    D = check_positive("outlet_diameter", outlet_diameter)
    d = check_real("particle_diameter", particle_diameter, low=0.0)
    check_positive("g", g)
    check_positive("c", c)
    check_real("k", k, low=0.0)
    eff = D - k * d
    if eff <= 0:
        raise ValueError(f"outlet_diameter must exceed k * particle_diameter = {k * d:g}, got {D:g}")
    return c * rho * math.sqrt(g) * eff ** 2.5 * discharge_ratio(gamma, dphi)


def discharge_curve(gammas, dphi: float) -> pd.DataFrame:
    """D/D0 over a Gamma range (fig 8.6); Gamma values where the model does
    not apply are listed in ``attrs['outside']`` and left out of the frame."""
    rows, outside = [], []
    for gm in np.atleast_1d(np.asarray(gammas, float)):
        try:
            rows.append((gm, dphi, discharge_ratio(gm, dphi)))
        except ValueError:
            if not (np.isfinite(gm) and gm >= 0):
                raise
            outside.append(float(gm))
    df = pd.DataFrame(rows, columns=["gamma", "dphi", "ratio"])
    df.attrs["outside"] = outside
    return df
