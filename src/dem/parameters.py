"""Contact-model parameters from physics (thesis eqs. 2.14-2.21).

SI units at this boundary: metres, kilograms, seconds.

For a linear spring-dashpot contact the overlap is a damped oscillation; with
``alpha = pi / ln(e)`` (negative for e < 1) the largest overlap at impact
velocity ``v`` is (2.14)

    Delta_max = v sqrt(m*/k_n) exp(arctan(-alpha) / alpha),

so the spring follows from the allowed overlap (2.15), the dashpot from the
restitution (2.17)-(2.18), ``nu_n / m* = sqrt(4 (k_n/m*) / (1 + alpha^2))``, and the
contact duration is half a damped period, ``tau = pi / omega_d`` with
``omega_d = sqrt(k_n/m*) / sqrt(1 + 1/alpha^2)``. (Eq. 2.16 as printed puts the
factor ``1 + 1/alpha^2`` under the other side of the root, which is shorter by
that factor -- 0.5 % at e = 0.8; an integrated collision lasts ``pi / omega_d``,
see the tests.)
Particle pairs use ``m* = m/2`` of the mean particle, walls ``m* = m``.
The time step is a tenth of the shorter of the translational (2.20) and
rotational (2.21) periods of a particle caged by six neighbours.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bounceball.validation import check_real

__all__ = ["ContactParameters", "contact_parameters", "time_step", "particle_mass",
           "particle_inertia"]


def particle_mass(diameter: float, density: float) -> float:
    """Sphere mass ``rho 4/3 pi r^3`` [kg] (2D discs carry sphere mass, ch. 2.2)."""
    d = check_real("diameter", diameter, low=0.0, low_open=True)
    rho = check_real("density", density, low=0.0, low_open=True)
    try:
        m = rho * 4.0 / 3.0 * math.pi * (0.5 * d) ** 3
    except OverflowError:
        m = math.inf
    if not (math.isfinite(m) and m > 0.0):
        raise ValueError(f"diameter = {d!r} m and density = {rho!r} kg/m^3 give a particle mass "
                         f"{m!r} kg that is not a finite positive number")
    return m


def particle_inertia(diameter: float, density: float) -> float:
    """Sphere moment of inertia ``2/5 m r^2`` [kg m^2]."""
    return 0.4 * particle_mass(diameter, density) * (0.5 * diameter) ** 2


@dataclass(frozen=True)
class ContactParameters:
    """Spring-dashpot constants of one kind of contact.

    Attributes
    ----------
    kn : float
        Normal spring constant [N/m].
    nu : float
        Normal dashpot coefficient [N s/m].
    ks : float
        Tangential spring constant [N/m] (``ks_ratio * kn``).
    restitution : float
        The ``e`` these constants reproduce (2.17).
    reduced_mass : float
        ``m*`` used [kg].
    duration : float
        Contact duration ``pi / omega_d`` [s] (eq. 2.16, corrected).
    max_overlap : float
        Largest overlap at the reference impact velocity [m].
    """

    kn: float
    nu: float
    ks: float
    restitution: float
    reduced_mass: float
    duration: float
    max_overlap: float


def _overlap_factor(alpha: float) -> float:
    """``exp(arctan(-alpha)/alpha)`` of (2.14); tends to 1 as e -> 1."""
    if math.isinf(alpha):
        return 1.0
    return math.exp(math.atan(-alpha) / alpha)


def contact_parameters(restitution: float, overlap: float = 0.01,
                       impact_velocity: float | None = None, diameter: float = 1e-3,
                       density: float = 2500.0, wall: bool = False,
                       ks_ratio: float = 1.0) -> ContactParameters:
    """Spring and dashpot from restitution, allowed overlap and impact velocity.

    Parameters
    ----------
    restitution : float
        Normal coefficient of restitution ``e`` in (0, 1].
    overlap : float
        Allowed overlap at ``impact_velocity`` as a fraction of the mean radius.
    impact_velocity : float, optional
        Reference relative impact velocity [m/s]; default 1000 mean radii per
        second (appendix III).
    diameter, density : float
        Mean particle diameter [m] and density [kg/m^3].
    wall : bool
        Particle-wall contact (``m* = m``) instead of particle pair (``m* = m/2``).
    ks_ratio : float
        ``k_s / k_n`` (thesis: 1; Cundall & Strack recommend 2/3..1, eq. 2.19).

    Examples
    --------
    Table 2.3 (e = 0.8): ``contact_parameters(0.8).kn`` is 5.289e3 N/m.
    """
    e = check_real("restitution", restitution, low=0.0, high=1.0, low_open=True)
    ov = check_real("overlap", overlap, low=0.0, low_open=True)
    d = check_real("diameter", diameter, low=0.0, low_open=True)
    check_real("density", density, low=0.0, low_open=True)
    ks_ratio = check_real("ks_ratio", ks_ratio, low=0.0)
    if not isinstance(wall, (bool, np.bool_)):
        raise ValueError(f"wall must be True or False, got {wall!r}")
    r = 0.5 * d
    v = 1000.0 * r if impact_velocity is None else check_real(
        "impact_velocity", impact_velocity, low=0.0, low_open=True)
    m = particle_mass(d, density)
    m_star = m if wall else 0.5 * m
    alpha = math.pi / math.log(e) if e < 1.0 else -math.inf
    delta = ov * r
    try:
        kn_over_m = (v / delta) ** 2 * _overlap_factor(alpha) ** 2        # (2.15)
    except OverflowError:
        kn_over_m = math.inf
    kn = kn_over_m * m_star
    if not (math.isfinite(kn) and kn > 0.0):
        raise ValueError(f"impact_velocity = {v!r} m/s, overlap = {ov!r} and diameter = {d!r} m give "
                         f"a spring constant kn = {kn!r} N/m that is not a finite positive number")
    nu = 0.0 if e == 1.0 else m_star * math.sqrt(4.0 * kn_over_m / (1.0 + alpha ** 2))  # (2.18)
    inv_a2 = 0.0 if e == 1.0 else 1.0 / alpha ** 2
    tau = math.pi * math.sqrt((1.0 + inv_a2) / kn_over_m)   # pi / omega_d (cf. 2.16)
    return ContactParameters(kn=kn, nu=nu, ks=ks_ratio * kn, restitution=e,
                             reduced_mass=m_star, duration=tau, max_overlap=delta)


def time_step(kn: float, ks: float, diameter: float = 1e-3, density: float = 2500.0,
              fraction: float = 0.1) -> float:
    """``fraction`` of the shorter of the caged-particle periods (2.20)-(2.21) [s].

    ``tau_trans = 2 pi sqrt(m / (3 kn + 3 ks))``, ``tau_rot = 2 pi sqrt(I / (6 ks r^2))``;
    with ``ks = 0`` only the translational period applies.
    """
    kn = check_real("kn", kn, low=0.0, low_open=True)
    ks = check_real("ks", ks, low=0.0)
    fraction = check_real("fraction", fraction, low=0.0, high=1.0, low_open=True)
    m = particle_mass(diameter, density)
    inertia = particle_inertia(diameter, density)
    r = 0.5 * diameter
    tau_trans = 2.0 * math.pi * math.sqrt(m / (3.0 * kn + 3.0 * ks))
    dt = fraction * tau_trans
    if ks > 0.0 and 6.0 * ks * r * r > 0.0:   # (a subnormal ks: no rotational limit)
        tau_rot = 2.0 * math.pi * math.sqrt(inertia / (6.0 * ks * r * r))
        dt = fraction * min(tau_trans, tau_rot)
    if not (math.isfinite(dt) and dt > 0.0):
        raise ValueError(f"kn = {kn!r} N/m and ks = {ks!r} N/m give a time step {dt!r} s that is "
                         "not a finite positive number")
    return dt
