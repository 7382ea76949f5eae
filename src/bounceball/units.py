"""Units: the one place where SI quantities meet the dimensionless map.

Thesis ch. 4.2 (nomenclature in ``REFERENCE.md``): the base moves as
``b(t) = a sin(w t)`` with ``w = 2 pi f``; lengths are scaled by ``g / w**2``,
velocities by ``g / w`` and time by ``1 / w``:

* ``Gamma = a w**2 / g``  (dimensionless acceleration amplitude)
* ``phi = w t``            (phase, radians)
* ``P = p w**2 / g``       (heights)
* ``V = v w / g``          (velocities)

Everything else in :mod:`bounceball` is dimensionless. Flight times are
reported in drive periods ``T = 1/f``, i.e. ``flight_time = (phi_n - phi_{n-1}) / (2 pi)``.
"""
from __future__ import annotations

import math

from ._checks import check_positive, check_real

G_STANDARD = 9.81
"""Gravitational acceleration used by the thesis [m/s^2]."""

TWO_PI = 2.0 * math.pi


def omega(frequency: float) -> float:
    """Radian frequency ``w = 2 pi f`` [rad/s] from the frequency ``f`` [Hz]."""
    check_positive("frequency", frequency)
    return TWO_PI * frequency


def gamma_from_amplitude(amplitude: float, frequency: float, g: float = G_STANDARD) -> float:
    """``Gamma = a w**2 / g`` from the amplitude ``a`` [m] and frequency ``f`` [Hz]."""
    check_real("amplitude", amplitude, low=0.0)
    check_positive("g", g)
    return amplitude * omega(frequency) ** 2 / g


def amplitude_from_gamma(gamma: float, frequency: float, g: float = G_STANDARD) -> float:
    """Amplitude ``a = Gamma g / w**2`` [m] for a given ``Gamma`` and frequency [Hz]."""
    check_real("gamma", gamma, low=0.0)
    check_positive("g", g)
    return gamma * g / omega(frequency) ** 2


def length_scale(frequency: float, g: float = G_STANDARD) -> float:
    """Length unit ``g / w**2`` [m]: a height ``p`` is ``P = p / length_scale``."""
    check_positive("g", g)
    return g / omega(frequency) ** 2


def velocity_scale(frequency: float, g: float = G_STANDARD) -> float:
    """Velocity unit ``g / w`` [m/s]: a velocity ``v`` is ``V = v / velocity_scale``."""
    check_positive("g", g)
    return g / omega(frequency)


def to_dimensionless(*, height: float | None = None, velocity: float | None = None,
                     time: float | None = None, frequency: float, g: float = G_STANDARD) -> dict:
    """Convert SI height [m], velocity [m/s] and time [s] to ``P``, ``V`` and ``phi``."""
    out = {}
    if height is not None:
        out["P"] = height / length_scale(frequency, g)
    if velocity is not None:
        out["V"] = velocity / velocity_scale(frequency, g)
    if time is not None:
        out["phi"] = time * omega(frequency)
    return out


def to_si(*, P: float | None = None, V: float | None = None, phi: float | None = None,
          frequency: float, g: float = G_STANDARD) -> dict:
    """Convert ``P``, ``V`` and ``phi`` back to height [m], velocity [m/s] and time [s]."""
    out = {}
    if P is not None:
        out["height"] = P * length_scale(frequency, g)
    if V is not None:
        out["velocity"] = V * velocity_scale(frequency, g)
    if phi is not None:
        out["time"] = phi / omega(frequency)
    return out
