"""The thesis's studies as library calls, on any bed (issue 26).

Each study takes a scene and the swept values, builds its plan of runs
(``estimate()`` gives the cost first), runs it on :func:`dem.run_sweep` (local
processes or a dask cluster) resumably from one store folder, and returns a
result with ``table`` (one row per run), ``summary()`` (beside the thesis's
values when the scene is the thesis's), ``plot()``, ``save()``/``load()``.

    phase_map    which phenomena a deep bed shows at each Gamma (figs 3.7-3.8)
    flights      a bed's flight times against the bouncing-ball map (ch. 3.2, 4.3, 7.2)
    hopper_discharge  an open hopper's D/D0 against Gamma, D0, Beverloo (figs 8.2, 8.4, 8.6)
    closed_hopper     a closed hopper's flow up the walls and wall shear (fig 8.3)

The other studies of the thesis (convection, standing waves, kinks,
the LAMMPS cross-check) still run from their figure scripts in ``figures/``;
they move here next.
"""
from . import base
from .flights import FlightsAgainstMap, FlightsResult
from .hopper import (ClosedHopper, ClosedHopperResult, HopperDischarge,
                     HopperDischargeResult)
from .phase_map import PhaseMap, PhaseMapResult

__all__ = ["base", "PhaseMap", "PhaseMapResult", "FlightsAgainstMap", "FlightsResult",
           "HopperDischarge", "HopperDischargeResult", "ClosedHopper", "ClosedHopperResult"]
