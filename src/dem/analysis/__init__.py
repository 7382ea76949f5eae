"""Measurements on runs: observers that record while a run steps, and functions
that reduce what they recorded::

    measure      flight detection, period classification, expansion, temperature
    fields       the container frame, grids, long-term velocity and surface fields (ch. 5)
    convection   convection cells and their fits (5.1)-(5.2), wall forces by phase
    waves        bin spectra (3.4), surface waves, kinks, the phase map (fig 3.8), the
                 f/2 range, onsets per seed and the dispersion fit over runs (ch. 6)
    kinks        the flow at kinks and at side walls, the kinks' spacing (ch. 7.3)
    compare      the DEM against the bounceball map; a bed's effective restitution
    recorder     one observer for the phenomena of the phase map (fig 3.8), with evidence
    discharge    the hopper's rates and fits (ch. 8)

Each module is also reachable from the top: ``dem.fields``, ``dem.waves``, ...
"""
from . import measure, fields, convection, waves, kinks, compare, discharge, recorder  # noqa: F401

__all__ = ["measure", "fields", "convection", "waves", "kinks", "compare", "discharge", "recorder"]
