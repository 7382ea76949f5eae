"""Every picture of :mod:`dem`, in one place.

    bed          a bed as discs to scale with its walls (:func:`draw_bed`), movies (:func:`animate`)
    probes       the probe time series with the detected flights shaded (:func:`plot_probes`)
    comparison   DEM flights beside the map (:func:`plot_comparison`), shifts, deep-bed phase maps
    crosscheck   dem against LAMMPS: flights, single contacts, compaction (issue 8)
    shallow      the shallow bed: figs 4.8, 4.9, the drop test, Gamma_c trends (ch. 4.3)
    fields       long-term velocity (figs 5.2, 5.4), surface profiles, phase velocities
    waves        spectra, surface waves, kinks, dispersion (6.15), phase map (3.8), wave shapes (6.13)
    hopper       discharge against velocity and Gamma (figs 8.2, 8.6), rates by phase, wall shear, Beverloo
    convection   a dem.studies.Convection study: one Axes, or the figures of ch. 5 (5.1-5.17)

Every function draws into ``ax`` (a new figure when ``None``) and returns the
Axes, so it works the same in scripts and notebooks; SI units on the axes unless
a label says otherwise. :func:`save_figure` writes files that do not change
between reruns. Every argument is checked before anything is read or drawn:
bad input raises ``ValueError``/``TypeError`` naming the parameter.
"""
from .bed import (COLOR_BY, MAX_FRAME_PIXELS, MAX_FRAMES, MAX_GIF_PIXELS, MAX_MOVIE_DPI, animate,
                  draw_bed, save_figure)
from . import convection
from .comparison import (KIND_COLORS, plot_comparison, plot_flight_kinds, plot_sweep_shift,
                         plot_threshold_signals)
from .crosscheck import plot_compaction, plot_crosscheck, plot_crosscheck_flights
from .convection import plot_convection_study
from .fields import plot_long_term_velocity, plot_phase_velocity, plot_surface_profile
from .hopper import (plot_beverloo, plot_convection, plot_discharge_frequencies,
                     plot_discharge_vs_gamma, plot_discharge_vs_velocity, plot_phase_rate,
                     plot_landing_order, plot_wall_contacts, plot_wall_flows, plot_wall_shear)
from .probes import plot_probes
from .shallow import plot_drop_test, plot_expansion, plot_gamma_c_trends, plot_temperature
from .waves import (plot_bin_spectra, plot_dispersion, plot_kink_spacing, plot_kinks, plot_phase_map,
                    plot_surface_waves, plot_wave_shapes, plot_wavelengths)

__all__ = ["draw_bed", "animate", "save_figure", "plot_probes", "plot_comparison", "plot_sweep_shift",
           "plot_flight_kinds", "plot_threshold_signals", "KIND_COLORS",
           "plot_long_term_velocity", "plot_surface_profile", "plot_phase_velocity",
           "plot_bin_spectra", "plot_surface_waves", "plot_kinks", "plot_dispersion", "plot_phase_map",
           "plot_wavelengths", "plot_kink_spacing", "plot_wave_shapes",
           "plot_discharge_vs_velocity", "plot_phase_rate", "plot_discharge_vs_gamma",
           "plot_convection", "plot_wall_shear", "plot_beverloo", "plot_discharge_frequencies",
           "plot_wall_contacts", "plot_wall_flows", "plot_landing_order",
           "plot_crosscheck_flights", "plot_crosscheck", "plot_compaction",
           "plot_expansion", "plot_temperature", "plot_drop_test", "plot_gamma_c_trends",
           "plot_convection_study", "convection",
           "COLOR_BY", "MAX_FRAMES", "MAX_MOVIE_DPI", "MAX_FRAME_PIXELS", "MAX_GIF_PIXELS"]
