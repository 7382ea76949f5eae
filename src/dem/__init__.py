"""dem: a compact 2D soft-particle DEM of vibrated granular beds (thesis ch. 2.2).

Modules, one idea each (jax-md style):
    parameters   contact constants and time step from physics (2.14)-(2.21)
    geometry     walls (segments / lines), drive, periodic box
    state        the engine's named bundles of arrays (Particles, Neighbours, ...)
    neighbors    cell list -> Verlet pair list, contact-history carry-over
    contact      the one contact routine for pairs and walls (2.2)-(2.11)
    integrate    leap-frog (2.13) and velocity Verlet, multi-threaded sweeps
    scene        Scene: everything defining a bed; TOML; thesis presets
    simulation   Simulation: state + probes, snapshots, checkpoints, progress
    tables       the thesis's parameter tables as data
    measure      flight detection, period classification, expansion, temperature
    compare      DEM against the bounceball map; effective restitution of a bed
    sweep        parameter sweeps on local cores or a dask.distributed cluster
    hopper       the vibrated wedge hopper (ch. 8): filling, recycling, discharge

SI units at every public boundary.
"""
from .geometry import Drive, Walls, box_walls
from .parameters import (ContactParameters, contact_parameters, particle_inertia,
                         particle_mass, time_step)
from .scene import PRESETS, Scene
from .simulation import RunResult, Simulation, SimulationError
from ._engine.state import Status
from .tables import table_names, thesis_table
from .io import export, lammps
from .analysis import measure, fields, convection, waves
from .analysis.compare import Comparison, compare, effective_restitution, measure_flights, rest_height
from .io.sweep import grid, run_sweep
from .io.bed_state import BedState
from .analysis.recorder import PhenomenaRecorder, RunPhenomena
from .io.checkpoint import Checkpoint
from .io.snapshot import Snapshots
from . import plot
from . import hopper
from . import studies

try:                    # the version of the installed distribution (pyproject.toml)
    from importlib.metadata import PackageNotFoundError as _NotFound, version as _version
    __version__ = _version("granular-vibration") or "0+unknown"   # None: broken metadata
except _NotFound:       # run from a source tree that was never installed
    __version__ = "0+unknown"

__all__ = ["ContactParameters", "contact_parameters", "time_step", "particle_mass",
           "particle_inertia", "thesis_table", "table_names", "Scene", "PRESETS",
           "Simulation", "SimulationError", "RunResult", "Status", "Drive", "Walls", "box_walls",
           "measure", "export", "plot", "compare", "Comparison", "effective_restitution", "measure_flights",
           "rest_height", "fields", "convection", "waves", "lammps", "hopper",
           "grid", "run_sweep", "Checkpoint", "Snapshots", "BedState",
           "PhenomenaRecorder", "RunPhenomena", "studies"]
