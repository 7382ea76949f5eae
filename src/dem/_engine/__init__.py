"""The engine: plain arrays and pure numba kernels (internal).

    state       the named bundles of arrays a run passes to its kernels
    neighbors   cell list -> Verlet pair list, contact-history carry-over, spatial order
    contact     the one contact routine for pairs and walls (2.2)-(2.11)
    integrate   leap-frog (2.13) and velocity Verlet over the pair list, in chunks

Nothing here is public API: :class:`dem.Simulation` owns the state and calls
:func:`~dem._engine.integrate.run_steps`. See ARCHITECTURE.md for where to add a
per-particle array or a wall type.
"""
