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

__all__ = ["Drive", "Walls", "box_walls", "check_positions", "hopper_walls", "wedge_grid"]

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


DEEP_OVERLAP = 0.5   # an overlap of half the (smaller) radius: the engine's blow-up level


def check_positions(walls: Walls, positions, radii, *, offset=(0.0, 0.0), model=None,
                    others=None, other_radii=None, moved=None, name: str = "positions") -> None:
    """Refuse discs that a run cannot start from, with a ``ValueError`` naming
    ``name`` (``positions``), the offending row and where it is.

    A disc ``positions[k]`` (lab frame [m]; the container is displaced by
    ``offset``) with radius ``radii[k]`` is refused when

    - its centre is on the wrong side of a wall: below the floor, outside a
      side wall or a hopper's wedge, above the lid (for a segment the test
      applies across the segment's span: its height range for a steep wall,
      its width for a flat one; an infinite line everywhere);
    - it overlaps a wall by more than ``DEEP_OVERLAP`` of its radius;
    - it overlaps another disc by more than ``DEEP_OVERLAP`` of the smaller
      radius (coincident discs included: the contact law divides by the
      distance);
    - ``model`` (a :class:`dem._engine.state.Model`) is given and the centre is outside
      the engine's domain (``y_low``/``y_high``; ``x`` within half a width of
      a walled box), which would stop the run at its first check.

    ``others`` (M, 2) and ``other_radii`` are discs that stay where they are
    (checked against ``positions`` only); rows listed in ``moved`` are left out
    of them (the discs being moved). Overlaps above ``DEEP_OVERLAP`` stop the
    engine anyway; the checks only say so before the work, not after.
    """
    pos = np.asarray(positions, float).reshape(-1, 2)
    r = np.broadcast_to(np.asarray(radii, float), (pos.shape[0],))
    off = np.asarray(offset, float).reshape(2)
    periodic = bool(model.periodic) if model is not None else False
    box_w = float(model.box_w) if model is not None else 0.0
    rel = pos - off                                    # container frame

    def where(k: int) -> str:
        return f"{name}[{k}] = ({pos[k, 0]:.6g}, {pos[k, 1]:.6g}) m (radius {r[k]:.4g} m)"

    if model is not None:
        low = float(model.y_low)
        bad = (rel[:, 1] < low) | (pos[:, 1] > float(model.y_high))
        if not periodic:
            bad |= (pos[:, 0] < -0.5 * box_w) | (pos[:, 0] > 1.5 * box_w)
        if np.any(bad):
            k = int(np.flatnonzero(bad)[0])
            raise ValueError(f"{where(k)} is outside the simulated domain (heights "
                             f"{low:.4g} to {float(model.y_high):.4g} m above the base"
                             + ("" if periodic else f", x within half a width of [0, {box_w:.4g}] m")
                             + ")")
    if len(walls) and pos.shape[0]:
        a, b = walls.a, walls.b
        t = b - a
        length = np.linalg.norm(t, axis=1)
        t = t / length[:, None]
        nrm = np.stack([-t[:, 1], t[:, 0]], axis=1)          # points into the container
        d = rel[:, None, :] - a[None, :, :]                   # (N, W, 2)
        along = np.einsum("nwk,wk->nw", d, t)
        signed = np.einsum("nwk,wk->nw", d, nrm)
        line = walls.kind == LINE
        s = np.where(line[None, :], along, np.clip(along, 0.0, length[None, :]))
        closest = a[None, :, :] + s[..., None] * t[None, :, :]
        dist = np.linalg.norm(rel[:, None, :] - closest, axis=2)
        steep = np.abs(t[:, 1]) > 1e-12
        lo = np.where(steep, np.minimum(a[:, 1], b[:, 1]), np.minimum(a[:, 0], b[:, 0]))
        hi = np.where(steep, np.maximum(a[:, 1], b[:, 1]), np.maximum(a[:, 0], b[:, 0]))
        coord = np.where(steep[None, :], rel[:, 1:2], rel[:, 0:1])
        span = line[None, :] | ((coord >= lo[None, :]) & (coord <= hi[None, :]))
        behind = span & (signed < 0.0)
        if np.any(behind):
            k, w = (int(v[0]) for v in np.nonzero(behind))
            side = {"floor": "below the floor", "lid": "above the lid"}.get(
                walls.names[w], f"outside the wall {walls.names[w]!r}")
            raise ValueError(f"{where(k)} is {side}: its centre is {-signed[k, w]:.4g} m on the "
                             f"wrong side of the wall {walls.names[w]!r} (the container frame's "
                             f"walls; discs must start inside the container)")
        deep = dist < (1.0 - DEEP_OVERLAP) * r[:, None]
        if np.any(deep):
            k, w = (int(v[0]) for v in np.nonzero(deep))
            raise ValueError(f"{where(k)} overlaps the wall {walls.names[w]!r} by "
                             f"{1.0 - dist[k, w] / r[k]:.3g} of its radius (at most "
                             f"{DEEP_OVERLAP} allowed: the run would blow up)")
    _check_pairs(pos, r, others, other_radii, moved, periodic, box_w, where, name)


def _check_pairs(pos, r, others, other_radii, moved, periodic, box_w, where, name) -> None:
    """Deep overlaps among ``pos`` and between ``pos`` and the fixed ``others``."""
    from scipy.spatial import cKDTree

    if others is not None:
        opos = np.asarray(others, float).reshape(-1, 2)
        orad = np.asarray(other_radii, float).reshape(-1)
        keep = np.ones(opos.shape[0], bool)
        if moved is not None:
            keep[np.asarray(moved, np.int64)] = False
        label = np.flatnonzero(keep)
        opos, orad = opos[keep], orad[keep]
    else:
        opos, orad, label = np.zeros((0, 2)), np.zeros(0), np.zeros(0, np.int64)
    n = pos.shape[0]
    allp = np.vstack([pos, opos])
    allr = np.concatenate([r, orad])
    if allp.shape[0] < 2 or n == 0:
        return
    reach = 2.0 * float(allr.max())
    src = np.arange(allp.shape[0])
    pts = allp.copy()
    if periodic and box_w > 0:              # images across the lateral period
        pts[:, 0] = np.mod(pts[:, 0], box_w)
        lo, hi = pts[:, 0] < reach, pts[:, 0] > box_w - reach
        pts = np.vstack([pts, pts[lo] + [box_w, 0.0], pts[hi] - [box_w, 0.0]])
        src = np.concatenate([src, src[lo], src[hi]])
    tree = cKDTree(pts)
    pairs = tree.query_pairs(reach, output_type="ndarray")
    if pairs.size == 0:
        return
    i, j = src[pairs[:, 0]], src[pairs[:, 1]]
    gap = np.linalg.norm(pts[pairs[:, 0]] - pts[pairs[:, 1]], axis=1)
    i, j = np.minimum(i, j), np.maximum(i, j)
    ratio = (allr[i] + allr[j] - gap) / np.minimum(allr[i], allr[j])
    bad = (i != j) & (i < n) & (ratio > DEEP_OVERLAP)
    if not np.any(bad):
        return
    m = int(np.flatnonzero(bad)[0])
    k, q, dist = int(i[m]), int(j[m]), float(gap[m])
    what = "coincide" if dist == 0.0 else f"overlap by {ratio[m]:.3g} of the smaller radius"
    other = (f"{name}[{q}]" if q < n
             else f"particle {int(label[q - n])}, which stays where it is")
    raise ValueError(f"{where(k)} and {other} {what} (centres {dist:.4g} m apart; at most "
                     f"{DEEP_OVERLAP} of the smaller radius allowed: the contact law would "
                     f"divide by zero or the run blow up)")
