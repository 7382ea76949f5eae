"""bounceball: the exact reduced model of a vibrated bed -- a ball with
restitution e on a plate moving as b(t) = a sin(w t) (Wassgren 1996, ch. 4.2,
7.2, 8.3; Holmes 1982; Luck & Mehta 1993).

Dimensionless throughout (``Gamma = a w^2/g``, phase ``phi = w t``, heights
``P = p w^2/g``, velocities ``V = v w/g``); :mod:`bounceball.units` converts.
A ``period`` is always counted in drive cycles; "chaotic" means a significantly
positive Lyapunov exponent, "irregular" only that no period was found
(:mod:`bounceball.attractor`). ``Gamma`` and start velocities are limited to
1e6, where double precision stops resolving the landing phase
(:mod:`bounceball.validation`).

Main entry points
-----------------
::

    orbit, trajectory           exact flights, one row per flight; dense sampler
    flight_times, attractors    the attractor from a start; all attractors by sampling
    lyapunov_exponent           the largest Lyapunov exponent with its standard error
    fixed_points, thresholds    period-m fixed points; Gamma_m, Gamma'_m (4.12)-(4.13)
    bifurcation_diagram         flight time / impact phase / separation vs Gamma:
                                restart, continuation up and down, or multi-start
    restitution_from_threshold  e from a measured threshold
    two_ball, kink_possible     the two-ball kink model (ch. 7.2)
    hopper                      vibrated hopper discharge (8.1)-(8.6)
"""
from . import hopper
from . import plot
from . import symbolic
from . import units
from .attractor import Attractor, LyapunovExponent, attractors, flight_times, lyapunov_exponent
from .bifurcation import (MODES, QUANTITIES, bifurcation_diagram, gamma_flight_reaches_period,
                          gamma_star, lyapunov_sweep)
from .fixed_points import (find_fixed_point, fixed_points, jacobian, map_jacobian,
                           restitution_from_threshold, stability_boundary, thresholds)
from .kinks import kink_possible, two_ball
from .orbit import ORBIT_COLUMNS, orbit, trajectory

try:                    # the version of the installed distribution (pyproject.toml)
    from importlib.metadata import PackageNotFoundError as _NotFound, version as _version
    __version__ = _version("granular-vibration") or "0+unknown"   # None: broken metadata
except _NotFound:       # run from a source tree that was never installed
    __version__ = "0+unknown"

__all__ = [
    "orbit", "trajectory", "ORBIT_COLUMNS", "flight_times", "attractors", "Attractor",
    "lyapunov_exponent", "LyapunovExponent", "fixed_points", "jacobian", "map_jacobian", "find_fixed_point",
    "thresholds", "stability_boundary", "restitution_from_threshold", "bifurcation_diagram",
    "lyapunov_sweep", "gamma_flight_reaches_period", "gamma_star", "QUANTITIES", "MODES",
    "two_ball", "kink_possible", "hopper", "plot", "symbolic", "units",
]
