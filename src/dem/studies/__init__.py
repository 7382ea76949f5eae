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
    lammps_crosscheck   dem against LAMMPS from the same beds: contacts and flights (issue 8)
    lammps_compaction   the long flight against compaction at Gamma = 4.5 in both codes

The other studies of the thesis (convection, the hopper) still run from their
figure scripts in ``figures/``; they move here next.
"""
from . import base
from .crosscheck import (CompactionCrossCheck, CompactionResult, CrossCheckResult,
                         LammpsCrossCheck)
from .flights import FlightsAgainstMap, FlightsResult
from .kinks import Kinks, KinksResult
from .phase_map import PhaseMap, PhaseMapResult
from .waves import StandingWaves, StandingWavesResult

STUDIES: dict = {cls.kind: cls for cls in (PhaseMap, FlightsAgainstMap, LammpsCrossCheck,
                                            CompactionCrossCheck, StandingWaves, Kinks)}
"""Every study by its name (``kind``): what ``dem study NAME`` runs."""

__all__ = ["base", "STUDIES", "PhaseMap", "PhaseMapResult", "FlightsAgainstMap",
           "FlightsResult", "LammpsCrossCheck", "CrossCheckResult", "CompactionCrossCheck",
           "CompactionResult", "StandingWaves", "StandingWavesResult",
           "Kinks", "KinksResult"]
