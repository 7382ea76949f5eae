"""dem: 2D soft-particle DEM of vibrated granular beds (thesis ch. 2.2).

Work in progress (issue 3): so far only the contact-parameter layer
(eqs. 2.14-2.21) and the thesis's parameter tables exist; the integrator,
neighbour search, boundaries and scenes are not written yet.
"""
from .parameters import (ContactParameters, contact_parameters, particle_inertia,
                         particle_mass, time_step)
from .tables import table_names, thesis_table

__all__ = ["ContactParameters", "contact_parameters", "time_step", "particle_mass",
           "particle_inertia", "thesis_table", "table_names"]
