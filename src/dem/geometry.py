"""Boundaries as geometry: straight wall segments (or infinite lines) fixed in
the container frame, the drive that moves the whole container rigidly, and
the lateral periodic box (thesis ch. 2.2, "Boundary Conditions").

SI units: metres, seconds.

The container frame moves with the drive
``x_b(t) = a_h sin(w t)``, ``y_b(t) = a sin(w t)`` (horizontal drive optional,
Table 5.1). A wall is a segment from ``a`` to ``b`` in that frame; a *line*
wall extends to infinity both ways (the floor of a periodic bed). Particles
interact with the closest point of each wall.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Drive", "Walls", "box_walls", "hopper_walls", "wedge_grid"]

SEGMENT = 0
LINE = 1


@dataclass(frozen=True)
class Drive:
    """Sinusoidal drive of the container (SI).

    Attributes
    ----------
    frequency : float
        f [Hz].
    amplitude : float
        Vertical amplitude a [m] (``Gamma = a w^2 / g``).
    amplitude_h : float
        Horizontal amplitude [m], same frequency and phase.
    """

    frequency: float
    amplitude: float = 0.0
    amplitude_h: float = 0.0

    @property
    def omega(self) -> float:
        return 2.0 * math.pi * self.frequency

    def offset(self, t: float) -> np.ndarray:
        s = math.sin(self.omega * t)
        return np.array([self.amplitude_h * s, self.amplitude * s])

    def velocity(self, t: float) -> np.ndarray:
        c = self.omega * math.cos(self.omega * t)
        return np.array([self.amplitude_h * c, self.amplitude * c])


@dataclass
class Walls:
    """Straight walls in the container frame.

    Attributes
    ----------
    a, b : ndarray (W, 2)
        End points [m].
    kind : ndarray (W,)
        ``SEGMENT`` (0) or ``LINE`` (1).
    names : list of str
        Labels used by the probes (``floor``, ``left``, ``right``, ``lid``, ...).
    """

    a: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    b: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    kind: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    names: list = field(default_factory=list)

    def add(self, name: str, a, b, line: bool = False) -> "Walls":
        a = np.asarray(a, float)
        b = np.asarray(b, float)
        if a.shape != (2,) or b.shape != (2,) or not np.all(np.isfinite(a)) or not np.all(np.isfinite(b)):
            raise ValueError(f"wall {name!r}: end points must be finite 2-vectors")
        if np.allclose(a, b):
            raise ValueError(f"wall {name!r}: end points must differ")
        self.a = np.vstack([self.a, a])
        self.b = np.vstack([self.b, b])
        self.kind = np.append(self.kind, LINE if line else SEGMENT).astype(np.int64)
        self.names.append(name)
        return self

    def __len__(self) -> int:
        return len(self.names)

    def index(self, name: str) -> int:
        return self.names.index(name)

    def unit_normals(self) -> np.ndarray:
        """Unit normal of each wall (the tangent rotated by +90 degrees)."""
        t = self.b - self.a
        t /= np.linalg.norm(t, axis=1)[:, None]
        return np.stack([-t[:, 1], t[:, 0]], axis=1)


def box_walls(width: float, *, periodic: bool, height: float, lid: float | None = None) -> Walls:
    """Floor at y = 0 (an infinite line when laterally periodic), side walls at
    x = 0 and x = width up to ``height`` (unless periodic), optional lid at y = lid."""
    w = Walls()
    if periodic:
        w.add("floor", (0.0, 0.0), (width, 0.0), line=True)
        if lid is not None:
            w.add("lid", (width, lid), (0.0, lid), line=True)
    else:
        w.add("floor", (0.0, 0.0), (width, 0.0))
        w.add("left", (0.0, height), (0.0, 0.0))
        w.add("right", (width, 0.0), (width, height))
        if lid is not None:
            w.add("lid", (width, lid), (0.0, lid))
    return w


def hopper_walls(exit_width: float, angle_deg: float, height: float, *,
                 closed: bool = False) -> Walls:
    """A 2D wedge hopper (thesis ch. 8): two straight walls at ``angle_deg``
    (theta_w) from the vertical centre line, from the edges of an exit of
    width ``exit_width`` (W_e) in the plane y = 0 up to ``height`` above it.

    Container frame: the exit spans ``x_c -+ W_e/2`` with
    ``x_c = W_e/2 + height tan(theta_w)``, so the walls' tops are at x = 0 and
    x = ``W_e + 2 height tan(theta_w)`` (the total width). Walls named
    ``left`` and ``right`` (their normals point into the hopper); with
    ``closed`` a floor segment ``exit`` closes the exit (Table 8.2).

    Raises
    ------
    ValueError
        ``exit_width`` or ``height`` not positive and finite, ``angle_deg``
        outside [0, 80] (converging walls would cross).
    """
    for name, v in (("exit_width", exit_width), ("height", height)):
        if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) \
                or not math.isfinite(v) or v <= 0:
            raise ValueError(f"{name} must be a positive finite length [m], got {v!r}")
    if isinstance(angle_deg, bool) or not isinstance(angle_deg, (int, float, np.floating,
                                                                 np.integer)) \
            or not math.isfinite(angle_deg) or not 0.0 <= angle_deg <= 80.0:
        raise ValueError(f"angle_deg must be in [0, 80] degrees from the vertical (walls that "
                         f"lean inwards would cross), got {angle_deg!r}")
    we = float(exit_width)
    h = float(height)
    spread = h * math.tan(math.radians(float(angle_deg)))
    xl, xr = spread, spread + we
    w = Walls()
    w.add("left", (0.0, h), (xl, 0.0))
    w.add("right", (xr, 0.0), (xr + spread, h))
    if closed:
        w.add("exit", (xl, 0.0), (xr, 0.0))
    return w


def wedge_grid(n: int, exit_width: float, angle_deg: float, spacing: float,
               clearance: float, top: float) -> np.ndarray:
    """``n`` grid points (spacing ``spacing``) filling the wedge of
    :func:`hopper_walls` row by row from the exit plane up, each at least
    ``clearance`` from the walls (measured perpendicular to them). Rows above
    the walls' ``top`` keep the width of the last row inside (they fall in
    when the bed is poured). Returns (n, 2) centres [m]: x from the exit's
    centre line, y above the exit plane; bottom row first."""
    t = math.tan(math.radians(angle_deg))
    c = math.cos(math.radians(angle_deg))
    out: list = []
    y = clearance
    while len(out) < n:
        half = 0.5 * exit_width + min(y, top) * t - clearance / c
        m = int(math.floor(2 * half / spacing)) + 1 if half >= 0 else 0
        xs = (np.arange(m) - 0.5 * (m - 1)) * spacing
        for x in xs[: n - len(out)]:
            out.append((float(x), y))
        y += spacing
    return np.array(out).reshape(-1, 2)
