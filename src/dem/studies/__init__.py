"""The thesis's studies as library calls, on any bed (issue 26).

Each study takes a scene and the swept values, builds its plan of runs
(``estimate()`` gives the cost first), runs it on :func:`dem.run_sweep` (local
processes or a dask cluster) resumably from one store folder, and returns a
result with ``table`` (one row per run), ``summary()`` (beside the thesis's
values when the scene is the thesis's), ``plot()``, ``save()``/``load()``. The
studies, by the name ``dem study NAME`` knows them by::

    phase_map    which phenomena a deep bed shows at each Gamma (figs 3.7-3.8)
    flights      a bed's flight times against the bouncing-ball map (ch. 3.2, 4.3, 7.2)
    standing_waves  surface waves, their f/2 range and the dispersion law (ch. 6, figs 6.13-6.15)
    kinks        kinks, their spacing and the flow at them and at side walls (ch. 7.3, Table 7.1)
    kink_spacing the minimum spacing of kinks by the experiments' protocol: seeded kinks, Gamma
                 lowered step by step until they vanish (ch. 7.1, fig 7.2)
    lammps_crosscheck   dem against LAMMPS from the same beds: contacts and flights (issue 8)
    lammps_compaction   the long flight against compaction at Gamma = 4.5 in both codes
    shallow_bed  expansion, Gamma_c, temperature and effective restitution (ch. 4, figs 4.8-4.9)
    convection   side-wall convection (ch. 5): cells, fits (5.1)/(5.2), w, h, w j_d against
                 W, h0, a omega, mu_pw, e; the onset; wall forces and collisions by phase
    hopper_discharge  an open hopper's D/D0 against Gamma, D0, Beverloo (figs 8.2, 8.4, 8.6)
    closed_hopper     a closed hopper's flow up the walls and wall shear (fig 8.3)
"""
from . import base
from .crosscheck import (CompactionCrossCheck, CompactionResult, CrossCheckResult,
                         LammpsCrossCheck)
from .convection import Convection, ConvectionResult
from .flights import FlightsAgainstMap, FlightsResult
from .hopper import (ClosedHopper, ClosedHopperResult, HopperDischarge,
                     HopperDischargeResult)
from .kink_spacing import KinkSpacing, KinkSpacingResult
from .kinks import Kinks, KinksResult
from .phase_map import PhaseMap, PhaseMapResult
from .shallow import ShallowBed, ShallowBedResult
from .waves import StandingWaves, StandingWavesResult

STUDIES: dict = {cls.kind: cls for cls in (PhaseMap, FlightsAgainstMap, Convection, ShallowBed,
                                            StandingWaves, Kinks, KinkSpacing, HopperDischarge,
                                            ClosedHopper,
                                            LammpsCrossCheck, CompactionCrossCheck)}
"""Every study by its name (``kind``): what ``dem study NAME`` runs."""

__all__ = ["base", "STUDIES", "PhaseMap", "PhaseMapResult", "FlightsAgainstMap",
           "FlightsResult", "LammpsCrossCheck", "CrossCheckResult", "CompactionCrossCheck",
           "CompactionResult", "ShallowBed", "ShallowBedResult", "Convection",
           "ConvectionResult", "StandingWaves", "StandingWavesResult", "Kinks", "KinksResult",
           "KinkSpacing", "KinkSpacingResult",
           "HopperDischarge", "HopperDischargeResult", "ClosedHopper", "ClosedHopperResult"]
