"""The thesis's studies as library calls, on any bed (issue 26).

Each study takes a scene and the swept values, builds its plan of runs
(``estimate()`` gives the cost first), runs it on :func:`dem.run_sweep` (local
processes or a dask cluster) resumably from one store folder, and returns a
result with ``table`` (one row per run), ``summary()`` (beside the thesis's
values when the scene is the thesis's), ``plot()``, ``save()``/``load()``.

    phase_map    which phenomena a deep bed shows at each Gamma (figs 3.7-3.8)
    flights      a bed's flight times against the bouncing-ball map (ch. 3.2, 4.3, 7.2)
    standing_waves  surface waves, their f/2 range and the dispersion law (ch. 6, figs 6.13-6.15)
    kinks        kinks, their spacing and the flow at them and at side walls (ch. 7.3, Table 7.1)

The other studies of the thesis (convection, the hopper,
the LAMMPS cross-check) still run from their figure scripts in ``figures/``;
they move here next.
"""
from . import base
from .flights import FlightsAgainstMap, FlightsResult
from .kinks import Kinks, KinksResult
from .phase_map import PhaseMap, PhaseMapResult
from .waves import StandingWaves, StandingWavesResult

__all__ = ["base", "PhaseMap", "PhaseMapResult", "FlightsAgainstMap", "FlightsResult",
           "StandingWaves", "StandingWavesResult", "Kinks", "KinksResult"]
