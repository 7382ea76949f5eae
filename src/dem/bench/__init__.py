"""Measure the engine on your own bed: throughput, scaling, memory, LAMMPS.

    engine     timed steps of a settled bed, tiled beds, scaling with N and
               threads, the memory of a state, the busy-machine case, the
               two-runs ceiling, compile time (:mod:`dem.bench.engine`)
    lammps     the same bed timed in LAMMPS in both of its granular pair styles
               (``granular``, ``gran/hooke/history``), interleaved with dem, and
               the ratios against the faster style (:mod:`dem.bench.lammps`)
    accuracy   speed against accuracy: the head-on pair's restitution error,
               a setting's bed summary and failure class (:mod:`dem.bench.accuracy`)
    sorting    what rows in spatial order gain: shuffled beds, orders, a mixing
               bed (:mod:`dem.bench.sorting`)
    energy     energy conservation with e = 1: one collision, a box of discs
               (:mod:`dem.bench.energy`)
    fields     the field accumulators' share of a run's time
               (:mod:`dem.bench.fields`)
    profile    where a one-thread step's time goes over a cycle: pair rejection,
               contacts, walls, update, rebuild (:mod:`dem.bench.profile`)
    instructions  instructions per particle-step under valgrind's callgrind, a
               count the machine's load does not move (:mod:`dem.bench.instructions`)
    targets    issue 28's targets beside a benchmark's numbers: where two
               threads start to pay, the two-core comparison, the machine's
               limit (:mod:`dem.bench.targets`)

The pictures are in :mod:`dem.plot.bench`. These functions time what they are
given and return plain dicts and DataFrames; the numbers are only as good as
the machine is idle (every timed row records the 1-minute load average).
``figures/bench_dem.py``, ``bench_dem_sort.py``, ``bench_dem_energy.py``,
``bench_fields_cost.py`` and ``fig_dem_speed_accuracy.py`` call them.

Example
-------
>>> from dem.bench import engine
>>> base = engine.settled(dem.Scene.preset("table_2_3"))      # doctest: +SKIP
>>> engine.scaling(base, (1000, 10000), steps=200)           # doctest: +SKIP
"""
from . import accuracy, energy, engine, fields, instructions, lammps, profile, sorting, targets

__all__ = ["engine", "lammps", "accuracy", "sorting", "energy", "fields", "profile", "instructions",
           "targets"]
