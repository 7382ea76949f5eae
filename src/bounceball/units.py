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

from .validation import check_positive, check_real

__all__ = ["G_STANDARD", "omega", "gamma_from_amplitude", "amplitude_from_gamma", "length_scale",
           "velocity_scale", "to_dimensionless", "to_si"]

G_STANDARD = 9.81
"""Gravitational acceleration used by the thesis [m/s^2]."""

TWO_PI = 2.0 * math.pi


def _finite(name: str, value: float, **inputs) -> float:
    """Refuse a result that overflowed (inputs finite but too large together)."""
    if not math.isfinite(value):
        given = ", ".join(f"{k}={v!r}" for k, v in inputs.items())
        raise ValueError(f"{name} overflows for {given}: the inputs are too large together")
    return value


def omega(frequency: float) -> float:
    """Radian frequency ``w = 2 pi f`` [rad/s] from the frequency ``f`` [Hz] (> 0, finite)."""
    f = check_positive("frequency", frequency)
    return _finite("omega = 2 pi frequency", TWO_PI * f, frequency=f)


def gamma_from_amplitude(amplitude: float, frequency: float, g: float = G_STANDARD) -> float:
    """``Gamma = a w**2 / g`` from the amplitude ``a`` [m] (>= 0) and frequency ``f`` [Hz]."""
    a = check_real("amplitude", amplitude, low=0.0)
    g = check_positive("g", g)
    w = omega(frequency)
    return _finite("gamma", a * (w * w) / g, amplitude=a, frequency=frequency, g=g)


def amplitude_from_gamma(gamma: float, frequency: float, g: float = G_STANDARD) -> float:
    """Amplitude ``a = Gamma g / w**2`` [m] for a given ``Gamma`` (>= 0) and frequency [Hz]."""
    gamma = check_real("gamma", gamma, low=0.0)
    g = check_positive("g", g)
    w = omega(frequency)
    return _finite("amplitude", gamma * g / (w * w), gamma=gamma, frequency=frequency, g=g)


def length_scale(frequency: float, g: float = G_STANDARD) -> float:
    """Length unit ``g / w**2`` [m]: a height ``p`` is ``P = p / length_scale``."""
    g = check_positive("g", g)
    w = omega(frequency)
    ls = g / (w * w)
    if not (math.isfinite(ls) and ls > 0.0):
        raise ValueError(f"length_scale = g / omega^2 is not a positive finite number for "
                         f"frequency={frequency!r}, g={g!r}")
    return ls


def velocity_scale(frequency: float, g: float = G_STANDARD) -> float:
    """Velocity unit ``g / w`` [m/s]: a velocity ``v`` is ``V = v / velocity_scale``."""
    g = check_positive("g", g)
    vs = g / omega(frequency)
    if not (math.isfinite(vs) and vs > 0.0):
        raise ValueError(f"velocity_scale = g / omega is not a positive finite number for "
                         f"frequency={frequency!r}, g={g!r}")
    return vs


def to_dimensionless(*, height: float | None = None, velocity: float | None = None,
                     time: float | None = None, frequency: float, g: float = G_STANDARD) -> dict:
    """Convert SI height [m], velocity [m/s] and time [s] (any finite reals)
    to ``P``, ``V`` and ``phi``; only the quantities given are returned."""
    out = {}
    if height is not None:
        out["P"] = _finite("P", check_real("height", height) / length_scale(frequency, g),
                           height=height, frequency=frequency, g=g)
    if velocity is not None:
        out["V"] = _finite("V", check_real("velocity", velocity) / velocity_scale(frequency, g),
                           velocity=velocity, frequency=frequency, g=g)
    if time is not None:
        out["phi"] = _finite("phi", check_real("time", time) * omega(frequency),
                             time=time, frequency=frequency)
    if not out:
        check_positive("frequency", frequency)
        check_positive("g", g)
    return out


def to_si(*, P: float | None = None, V: float | None = None, phi: float | None = None,
          frequency: float, g: float = G_STANDARD) -> dict:
    """Convert ``P``, ``V`` and ``phi`` (any finite reals) back to height [m],
    velocity [m/s] and time [s]; only the quantities given are returned."""
    out = {}
    if P is not None:
        out["height"] = _finite("height", check_real("P", P) * length_scale(frequency, g),
                                P=P, frequency=frequency, g=g)
    if V is not None:
        out["velocity"] = _finite("velocity", check_real("V", V) * velocity_scale(frequency, g),
                                  V=V, frequency=frequency, g=g)
    if phi is not None:
        out["time"] = _finite("time", check_real("phi", phi) / omega(frequency),
                              phi=phi, frequency=frequency)
    if not out:
        check_positive("frequency", frequency)
        check_positive("g", g)
    return out
