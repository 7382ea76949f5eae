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

__all__ = ["Drive", "Walls", "box_walls"]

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
