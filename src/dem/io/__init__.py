"""Files in and out of a run.

    export       snapshots to XYZ, VTK and LAMMPS dumps; the BedState a snapshot holds
    lammps       decks for LAMMPS from a scene, runs and readers of its output
    sweep        parameter sweeps on local processes or a dask cluster, with their run store
"""
from . import export, lammps, sweep  # noqa: F401

__all__ = ["export", "lammps", "sweep"]
