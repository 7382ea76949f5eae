"""Beds in the formats other tools read: extended XYZ (ASE, OVITO), legacy
VTK polydata (ParaView, VisIt) and LAMMPS text dumps (OVITO, LAMMPS
``read_dump``), plus :func:`read_snapshot`, which turns a snapshot file, a
dict or a live :class:`dem.Simulation` into one :class:`BedState`.

Positions are written in the lab frame as the snapshot stores them (the
container has moved by ``base_offset``), with z = 0: the DEM is 2D, the
particles are spheres of radius ``radius`` in the plane z = 0. SI units.
Numbers are written with 17 significant digits, so a file read back gives
the stored doubles exactly.

The VTK writer is a few lines of our own rather than meshio: the legacy
ASCII format is a short, stable, documented text format (VTK file-format
specification, "Simple Legacy Formats"), a point cloud with point data needs
nothing else, and meshio would add a dependency for one file type (and
meshio 5.3 does not read legacy POLYDATA at all). The files were checked
with VTK 9.7's own ``vtkPolyDataReader``, the reader ParaView uses (see the
test that runs when the ``vtk`` package is installed).
"""
from __future__ import annotations

import math
import os
import pathlib
import zipfile
import zlib
from typing import Any

import numpy as np

from ..geometry import LINE, Walls, box_walls, hopper_walls
from .bed_state import BedState

__all__ = ["BedState", "read_snapshot", "scene_walls", "container_width", "write_xyz",
           "write_vtk", "write_lammps_dump", "export", "FORMATS"]

FORMATS = {"xyz": ".xyz", "vtk": ".vtk", "lammps": ".dump"}

# keys a snapshot may use for each quantity (the first present wins)
_ALIASES = {
    "positions": ("pos", "positions"),
    "velocities": ("vel", "velocities"),
    "spins": ("omega", "spins"),
    "radii": ("radius", "radii"),
    "masses": ("mass", "masses"),
    "time": ("t", "time"),
}


def _check_scene(scene) -> None:
    from ..scene import Scene
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")


def scene_walls(scene) -> Walls:
    """The container walls a :class:`dem.Simulation` builds for ``scene``
    (container frame): the box, or for a wedge hopper (``hopper_angle_deg``
    set) its inclined walls (and the ``exit`` segment when closed)."""
    _check_scene(scene)
    if scene.is_hopper:
        return hopper_walls(scene.width, scene.hopper_angle_deg, scene.hopper_height,
                            closed=bool(scene.exit_closed))
    height = scene.wall_height if scene.wall_height is not None else 1000 * scene.d_mean
    return box_walls(scene.width, periodic=scene.periodic, height=height, lid=scene.lid)


def container_width(scene) -> float:
    """Width [m] of the container a :class:`dem.Simulation` builds for
    ``scene``: ``scene.width`` for a box (the period when periodic); for a
    wedge hopper, whose ``width`` is the exit width W_e, the distance between
    the tops of its walls, ``W_e + 2 h tan(theta_w)``."""
    _check_scene(scene)
    if scene.is_hopper:
        return float(scene_walls(scene).b[1, 0])
    return float(scene.width)


def _walls_from(d: dict) -> Walls | None:
    for a_key, b_key, k_key, n_key in (("wall_a", "wall_b", "wall_kind", "wall_names"),
                                       ("walls_a", "walls_b", "walls_kind", "walls_names")):
        if a_key in d and b_key in d:
            a = np.asarray(d[a_key], float).reshape(-1, 2)
            b = np.asarray(d[b_key], float).reshape(-1, 2)
            kind = (np.asarray(d[k_key], np.int64).reshape(-1) if k_key in d
                    else np.zeros(len(a), np.int64))
            names = ([str(x) for x in np.asarray(d[n_key]).reshape(-1)] if n_key in d
                     else [f"wall_{i}" for i in range(len(a))])
            if not (len(a) == len(b) == len(kind) == len(names)):
                raise ValueError(f"snapshot walls: {a_key}, {b_key}, {k_key}, {n_key} "
                                 "have different lengths")
            return Walls(a, b, kind, names)
    return None


def _scalar(d: dict, *keys):
    for k in keys:
        if k in d:
            v = np.asarray(d[k])
            if v.size == 1:
                return v.reshape(()).item()
    return None


def read_snapshot(source, scene=None) -> BedState:
    """A :class:`BedState` from a snapshot file (``.npz`` written by
    :meth:`dem.Simulation.snapshot`), a dict of the same keys, or a
    :class:`dem.Simulation`.

    Snapshot keys (npz): ``t``, ``pos``, ``vel``, ``omega``, ``radius``,
    ``mass`` and ``floor_y`` (base height [m]); optional ``base_offset``,
    ``phase``, ``cycle``, ``step``, ``width``, ``periodic`` and the walls as
    ``wall_a``, ``wall_b``, ``wall_kind``, ``wall_names``. Keys are read
    defensively: missing optional keys are filled from ``scene`` (a
    :class:`dem.Scene`) when given.

    Raises
    ------
    FileNotFoundError, ValueError
        Naming the file or the missing / malformed key.
    """
    from ..scene import Scene
    if scene is not None and not isinstance(scene, Scene):
        raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")
    if hasattr(source, "positions") and hasattr(source, "scene") and hasattr(source, "walls"):
        return BedState.from_simulation(source)
    if isinstance(source, BedState):
        return source
    where = "snapshot"
    if isinstance(source, (str, os.PathLike)):
        path = pathlib.Path(source)
        where = str(path)
        if not path.exists():
            raise FileNotFoundError(f"snapshot file {path} does not exist")
        try:
            with np.load(path, allow_pickle=False) as z:
                d = {k: z[k] for k in z.files}
        except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile, zlib.error) as exc:
            raise ValueError(f"snapshot file {path} is not a readable .npz file "
                             f"({type(exc).__name__}: {exc})") from None
    elif isinstance(source, dict):
        d = dict(source)
    else:
        raise TypeError("source must be a snapshot path, a dict of snapshot arrays or a "
                        f"dem.Simulation, got {type(source).__name__}")
    arrays: dict[str, Any] = {}
    for name, keys in _ALIASES.items():
        key = next((k for k in keys if k in d), None)
        if key is None and name != "time":
            raise ValueError(f"{where}: missing key {keys[0]!r} ({name})")
        arrays[name] = None if key is None else np.asarray(d[key], float)
    pos = arrays["positions"]
    if pos.ndim != 2 or pos.shape[1] != 2:
        raise ValueError(f"{where}: 'pos' must have shape (N, 2), got {pos.shape}")
    n = pos.shape[0]
    for name, shape in (("velocities", (n, 2)), ("spins", (n,)), ("radii", (n,)),
                        ("masses", (n,))):
        if arrays[name].shape != shape:
            raise ValueError(f"{where}: {_ALIASES[name][0]!r} must have shape {shape}, "
                             f"got {arrays[name].shape}")
    for name in ("positions", "velocities", "spins", "radii", "masses", "time"):
        if arrays[name] is not None and not np.all(np.isfinite(arrays[name])):
            bad = np.flatnonzero(~np.isfinite(np.atleast_1d(arrays[name])).reshape(
                np.atleast_1d(arrays[name]).shape[0], -1).all(axis=1))
            raise ValueError(f"{where}: {_ALIASES[name][0]!r} ({name}) must be finite; "
                             f"row {int(bad[0])} is not ({bad.size} rows in all)")
    time = float(arrays["time"]) if arrays["time"] is not None else 0.0
    if "base_offset" in d:
        offset = np.asarray(d["base_offset"], float).reshape(2)
    elif "floor_y" in d:
        offset = np.array([0.0, float(d["floor_y"])])
    elif scene is not None:
        w = 2 * math.pi * scene.frequency
        offset = np.array([scene.amplitude_h, scene.amplitude]) * math.sin(w * time)
    else:
        offset = np.zeros(2)
    walls = _walls_from(d)
    if walls is None and scene is not None:
        walls = scene_walls(scene)
    periodic = _scalar(d, "periodic")
    if periodic is None:
        if scene is not None:
            periodic = scene.periodic
        elif walls is not None and "floor" in walls.names:
            periodic = bool(walls.kind[walls.index("floor")] == LINE)
    width = _scalar(d, "width")
    if width is None and scene is not None:
        width = container_width(scene)
    phase = _scalar(d, "phase")
    cycle = _scalar(d, "cycle")
    if scene is not None:
        if phase is None:
            phase = (2 * math.pi * scene.frequency * time) % (2 * math.pi)
        if cycle is None:
            cycle = time * scene.frequency
    step = _scalar(d, "step")
    known = {k for keys in _ALIASES.values() for k in keys} | {
        "floor_y", "base_offset", "phase", "cycle", "step", "width", "periodic", "wall_a",
        "wall_b", "wall_kind", "wall_names", "walls_a", "walls_b", "walls_kind", "walls_names"}
    try:
        return BedState(pos, arrays["velocities"], arrays["spins"], arrays["radii"],
                        masses=arrays["masses"], time=time, base_offset=offset,
                        phase=None if phase is None else float(phase),
                        cycle=None if cycle is None else float(cycle), walls=walls,
                        periodic=None if periodic is None else bool(periodic),
                        width=None if width is None else float(width),
                        step=None if step is None else int(step),
                        extra={k: v for k, v in d.items() if k not in known})
    except ValueError as exc:
        raise ValueError(f"{where}: {exc}") from None


# ---------------------------------------------------------------- writers
def _masses(bed: BedState) -> np.ndarray:
    """The masses every export format writes (a state read from LAMMPS has none)."""
    if bed.masses is None:
        raise ValueError("the state holds no masses (a BedState from a LAMMPS file): "
                         "export a snapshot or a dem.Simulation")
    return bed.masses


def _g(x) -> str:
    return repr(float(x))


def _box(bed: BedState) -> tuple[float, float, float, float]:
    """(xlo, xhi, ylo, yhi) enclosing the container (if known) and every particle."""
    p, r = bed.positions, bed.radii
    xlo = float((p[:, 0] - r).min()) if bed.n else 0.0
    xhi = float((p[:, 0] + r).max()) if bed.n else 1.0
    if bed.width is not None:
        x0 = float(bed.base_offset[0])
        xlo, xhi = min(xlo, x0), max(xhi, x0 + bed.width)
        if bed.periodic:
            xlo, xhi = x0, x0 + bed.width
    ylo = min(float((p[:, 1] - r).min()) if bed.n else 0.0, bed.floor_y)
    yhi = float((p[:, 1] + r).max()) if bed.n else 1.0
    return xlo, xhi, ylo, yhi


def write_xyz(source, path, *, scene=None) -> pathlib.Path:
    """Extended XYZ (one frame): line 1 the particle count, line 2 the
    properties and per-frame values, then one line per particle
    ``species x y z vx vy vz radius mass spin`` (species ``X``, the dummy
    element of ASE, z = vz = 0).

    The comment line carries ``Properties=species:S:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1:spin:R:1``,
    ``Time`` [s], ``floor_y`` [m], ``pbc`` and, when the width is known, a
    ``Lattice`` spanning the container. Readable with ``ase.io.read``
    and OVITO."""
    bed = read_snapshot(source, scene)
    path = pathlib.Path(path)
    xlo, xhi, ylo, yhi = _box(bed)
    props = "species:S:1:pos:R:3:velo:R:3:radius:R:1:mass:R:1:spin:R:1"
    pbc = f'pbc="{"T" if bed.periodic else "F"} F F"'
    head = [f'Properties={props}', f"Time={_g(bed.time)}", f"floor_y={_g(bed.floor_y)}", pbc]
    if bed.width is not None:
        head.insert(0, f'Lattice="{_g(bed.width)} 0.0 0.0 0.0 {_g(yhi - ylo)} 0.0 0.0 0.0 '
                       f'{_g(2 * bed.radii.max() if bed.n else 1.0)}"')
    lines = [str(bed.n), " ".join(head)]
    p, v, m = bed.positions, bed.velocities, _masses(bed)
    for i in range(bed.n):
        lines.append(f"X {_g(p[i, 0])} {_g(p[i, 1])} 0.0 {_g(v[i, 0])} {_g(v[i, 1])} 0.0 "
                     f"{_g(bed.radii[i])} {_g(m[i])} {_g(bed.spins[i])}")
    path.write_text("\n".join(lines) + "\n")
    return path


def write_vtk(source, path, *, scene=None) -> pathlib.Path:
    """Legacy ASCII VTK polydata: one vertex per particle at (x, y, 0) with
    point data ``radius`` (the active scalars), ``velocity`` (vectors, vz = 0)
    and the point arrays ``diameter``, ``mass``, ``spin``; dataset field data
    ``TIME`` [s] and ``floor_y`` [m].

    In ParaView: open the file, apply *Glyph* (glyph type Sphere, scale array
    ``diameter``, scale factor 1) to see the discs to scale, colour by
    ``velocity`` or ``spin``."""
    bed = read_snapshot(source, scene)
    path = pathlib.Path(path)
    n = bed.n
    out = ["# vtk DataFile Version 3.0",
           f"dem bed t = {bed.time!r} s, N = {n}",
           "ASCII", "DATASET POLYDATA",
           "FIELD FieldData 2", "TIME 1 1 double", _g(bed.time), "floor_y 1 1 double",
           _g(bed.floor_y),
           f"POINTS {n} double"]
    out += [f"{_g(x)} {_g(y)} 0.0" for x, y in bed.positions]
    out.append(f"VERTICES {n} {2 * n}")
    out += [f"1 {i}" for i in range(n)]
    out.append(f"POINT_DATA {n}")
    out += ["SCALARS radius double 1", "LOOKUP_TABLE default"] + [_g(x) for x in bed.radii]
    out.append("VECTORS velocity double")
    out += [f"{_g(vx)} {_g(vy)} 0.0" for vx, vy in bed.velocities]
    # further arrays as field data: every reader loads these (a second SCALARS
    # block is skipped by VTK's reader unless ReadAllScalars is on)
    out.append("FIELD PointArrays 3")
    for name, values in (("diameter", 2 * bed.radii), ("mass", _masses(bed)), ("spin", bed.spins)):
        out.append(f"{name} 1 {n} double")
        out += [_g(x) for x in values]
    path.write_text("\n".join(out) + "\n")
    return path


def write_lammps_dump(source, path, *, scene=None, timestep: int | None = None) -> pathlib.Path:
    """LAMMPS text dump (one frame), as ``dump custom`` writes it::

        ITEM: TIMESTEP / ITEM: NUMBER OF ATOMS / ITEM: BOX BOUNDS xx yy zz
        ITEM: ATOMS id type x y z vx vy vz radius omegaz mass

    ``timestep`` defaults to the snapshot's ``step`` (else 0). The box spans
    the container (x periodic ``pp`` when the bed is laterally periodic, else
    ``ff``; y ``ff``; z ``pp`` of one diameter). Ids are 1-based in snapshot
    order; all particles have type 1."""
    bed = read_snapshot(source, scene)
    path = pathlib.Path(path)
    if timestep is None:
        timestep = bed.step if bed.step is not None else 0
    if isinstance(timestep, bool) or not isinstance(timestep, (int, np.integer)) or timestep < 0:
        raise ValueError(f"timestep must be an integer >= 0, got {timestep!r}")
    xlo, xhi, ylo, yhi = _box(bed)
    rmax = float(bed.radii.max()) if bed.n else 0.5
    out = ["ITEM: TIMESTEP", str(int(timestep)), "ITEM: NUMBER OF ATOMS", str(bed.n),
           f"ITEM: BOX BOUNDS {'pp' if bed.periodic else 'ff'} ff pp",
           f"{_g(xlo)} {_g(xhi)}", f"{_g(ylo)} {_g(yhi)}", f"{_g(-rmax)} {_g(rmax)}",
           "ITEM: ATOMS id type x y z vx vy vz radius omegaz mass"]
    p, v, m = bed.positions, bed.velocities, _masses(bed)
    for i in range(bed.n):
        out.append(f"{i + 1} 1 {_g(p[i, 0])} {_g(p[i, 1])} 0.0 {_g(v[i, 0])} {_g(v[i, 1])} 0.0 "
                   f"{_g(bed.radii[i])} {_g(bed.spins[i])} {_g(m[i])}")
    path.write_text("\n".join(out) + "\n")
    return path


def export(source, path, fmt: str | None = None, *, scene=None) -> pathlib.Path:
    """Write ``source`` (see :func:`read_snapshot`) as ``fmt`` (``"xyz"``,
    ``"vtk"`` or ``"lammps"``; default from the suffix of ``path``:
    ``.xyz``/``.extxyz``, ``.vtk``, ``.dump``/``.lammpstrj``)."""
    path = pathlib.Path(path)
    if fmt is None:
        by_suffix = {".xyz": "xyz", ".extxyz": "xyz", ".vtk": "vtk", ".dump": "lammps",
                     ".lammpstrj": "lammps"}
        fmt = by_suffix.get(path.suffix.lower())
        if fmt is None:
            raise ValueError(f"format must be given or path must end in one of "
                             f"{sorted(by_suffix)}; got {path.name!r}")
    writers = {"xyz": write_xyz, "vtk": write_vtk, "lammps": write_lammps_dump}
    if fmt not in writers:
        raise ValueError(f"format must be one of {sorted(writers)}, got {fmt!r}")
    return writers[fmt](source, path, scene=scene)
