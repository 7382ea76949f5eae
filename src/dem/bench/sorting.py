"""Spatial sorting (issue 8): what keeping the engine's rows in spatial order
(``dem.Simulation(sort_every=...)``, LAMMPS's ``atom_modify sort``) gains on a
bed whose numbering no longer follows space.

:func:`mixed_limit` (beds numbered at random against as built, sorted once
or not, beside LAMMPS), :func:`order_variants` (the library's order against
the alternatives it was chosen over, :func:`line_order`), :func:`mixing_run`
(a bed that mixes as it runs, ``sort_every`` 0 against :data:`SORT_EVERY`) and
:func:`summary`; :func:`pair_spread` and :func:`renumbered` are the tools.
``figures/bench_dem_sort.py`` calls them.
"""
from __future__ import annotations

import numba
import numpy as np
import pandas as pd

from bounceball.validation import check_int, check_positive

from .._engine.neighbors import SORT_LINE
from ..scene import Scene
from ..simulation import Simulation
from .engine import _check_sim, bed_key, settled, tiled, timed_steps
from .lammps import run_lammps

__all__ = ["MAX_THREADS", "SORT_EVERY", "pair_spread", "renumbered", "line_order",
           "mixed_limit", "order_variants", "mixing_run", "summary"]

MAX_THREADS = min(2, numba.config.NUMBA_NUM_THREADS)  # type: ignore[attr-defined]
"""Threads of the sorting runs (1 and 2)."""
SORT_EVERY = 1000
"""``sort_every`` of the sorted mixing run (LAMMPS's default sort interval)."""


def pair_spread(sim: Simulation) -> float:
    """Median ``j - i`` over the listed pairs (engine rows): how far apart in
    memory the partners of a pair are (small when rows follow space)."""
    _check_sim(sim)
    nb = sim.neighbours
    rows = np.repeat(np.arange(sim.scene.n_particles), np.diff(nb.start))
    return float(np.median(nb.partner - rows)) if rows.size else 0.0


def renumbered(sim: Simulation, order, threads: int, sort_every: int = 0) -> Simulation:
    """The same state with particle k of the new bed = particle ``order[k]``
    (a permutation of the rows), on ``threads`` threads."""
    _check_sim(sim)
    order = np.asarray(order)
    n = sim.scene.n_particles
    if order.shape != (n,) or not np.array_equal(np.sort(order), np.arange(n)):
        raise ValueError(f"order must be a permutation of the {n} rows")
    return Simulation.from_state(sim.scene, (sim.positions - sim.base_offset)[order],
                                     sim.velocities[order], sim.spins[order],
                                     2 * sim.radii[order], threads=threads,
                                     sort_every=sort_every)


def mixed_limit(label: str, base: Simulation, copies: int, steps: int,
                repeats: int) -> list[dict]:
    """The fully mixed limit: ``copies`` of ``base`` side by side, numbered as
    built (``ordered``) or at random (``shuffled``, seed 0), run by dem on 1
    and 2 threads unsorted and sorted once before the timing, beside LAMMPS
    (``granular``) on 1 and 2 ranks from the shuffled state; ``repeats``
    interleaved rounds. One row per run (``bed``, ``numbering``, ``code``,
    ``sorted``, ``threads``, ``repeat``, ``n_particles``, ``steps``,
    ``seconds``, ``particle_steps_per_s``; dem rows also ``pair_spread`` and
    ``shared``)."""
    _check_sim(base, "base")
    copies, steps, repeats = (check_int(k, v) for k, v in
                              (("copies", copies), ("steps", steps), ("repeats", repeats)))
    ref = tiled(base, copies, 1)
    n = ref.scene.n_particles
    shuffle = np.random.default_rng(0).permutation(n)
    rows = []
    for rep in range(repeats):
        for numbering, order in (("ordered", np.arange(n)), ("shuffled", shuffle)):
            for threads in range(1, MAX_THREADS + 1):
                for sort in (False, True):
                    numba.set_num_threads(threads)
                    sim = renumbered(ref, order, threads)
                    if sort:
                        sim.sort()
                    sec = timed_steps(sim, steps)
                    rows.append({"bed": label, "numbering": numbering, "code": "dem",
                                 "sorted": sort, "threads": threads, "repeat": rep,
                                 "n_particles": n, "steps": steps, "seconds": sec,
                                 "particle_steps_per_s": steps * n / sec,
                                 "pair_spread": pair_spread(sim),
                                 "shared": int(sim.neighbours.shared_list.size)})
        numba.set_num_threads(MAX_THREADS)
        twin = renumbered(ref, shuffle, 1)
        for ranks in (1, 2):
            lm = run_lammps(twin, steps, ranks)
            if lm.get("particle_steps_per_s"):
                rows.append({"bed": label, "numbering": "shuffled", "code": "lammps",
                             "sorted": True, "threads": ranks, "repeat": rep, "n_particles": n,
                             "steps": steps, "seconds": lm["loop_seconds"],
                             "particle_steps_per_s": lm["particle_steps_per_s"]})
    return rows


def line_order(pos, line: float, block: float | None = None) -> np.ndarray:
    """The permutation that numbers ``pos`` (N x 2) in horizontal lines of
    height ``line`` from the lowest point, along x within a line (optionally
    in blocks of width ``block`` along x first): the orders compared in
    :func:`order_variants`."""
    pos = np.asarray(pos, dtype=float)
    if pos.ndim != 2 or pos.shape[1] != 2 or not np.isfinite(pos).all():
        raise ValueError(f"pos must be a finite N x 2 array, got shape {pos.shape}")
    line = check_positive("line", line)
    if block is not None:
        block = check_positive("block", block)
    lines = np.floor((pos[:, 1] - pos[:, 1].min()) / line)
    keys = (pos[:, 0], lines) + (() if block is None else (np.floor(pos[:, 0] / block),))
    return np.lexsort(keys)


def order_variants(base: Simulation, copies: int, steps: int, repeats: int) -> list[dict]:
    """The choice of order: ``copies`` of ``base`` shuffled (seed 0), then
    renumbered as built, in lines one neighbour cell (2 r_max + skin) high,
    in lines ``SORT_LINE`` d high cut into 20 d blocks, in such lines in one
    strip, and by the library's ``sort()``; 1 and 2 threads, ``repeats``
    rounds. One row per run (``order``, ``threads``, ``repeat``,
    ``n_particles``, ``steps``, ``particle_steps_per_s``, ``pair_spread``,
    ``shared``)."""
    _check_sim(base, "base")
    ref = tiled(base, copies, 1)
    n = ref.scene.n_particles
    shuffle = np.random.default_rng(0).permutation(n)
    pos = ref.positions[shuffle]
    d = ref.scene.d_mean
    cell = 2 * float(ref.radii.max()) + ref.model.skin
    line = SORT_LINE * d
    variants = {"as built": np.arange(n),
                "lines 1 cell high": shuffle[line_order(pos, cell)],
                "lines d/2 high, 20 d blocks": shuffle[line_order(pos, line, 20 * d)],
                "lines d/2 high (1 strip)": shuffle[line_order(pos, line)]}
    rows = []
    for rep in range(repeats):
        for threads in range(1, MAX_THREADS + 1):
            numba.set_num_threads(threads)
            for name, order in list(variants.items()) + [("library sort()", None)]:
                sim = renumbered(ref, shuffle if order is None else order, threads)
                if order is None:
                    sim.sort()
                sec = timed_steps(sim, steps)
                rows.append({"order": name, "threads": threads, "repeat": rep, "n_particles": n,
                             "steps": steps, "particle_steps_per_s": steps * n / sec,
                             "pair_spread": pair_spread(sim),
                             "shared": int(sim.neighbours.shared_list.size)})
    return rows


def mixing_run(cycles: int, block: int, preset: str = "table_7_1") -> list[dict]:
    """A bed that mixes as it runs: ``preset`` from the same settled state for
    ``cycles`` cycles on 1 and 2 threads, ``sort_every`` 0 against
    :data:`SORT_EVERY`; one row per block of ``block`` cycles (``threads``,
    ``sort_every``, ``cycle``, ``particle_steps_per_s``, ``seconds``,
    ``rebuilds``, ``pair_spread``, ``shared``, ``contacts``)."""
    cycles, block = check_int("cycles", cycles), check_int("block", block)
    base = settled(Scene.preset(preset))
    rows = []
    for threads in range(1, MAX_THREADS + 1):
        for sort_every in (0, SORT_EVERY):
            numba.set_num_threads(threads)
            sim = renumbered(base, np.arange(base.scene.n_particles), threads, sort_every)
            done = 0
            while done < cycles:
                r = sim.run_for(block, progress=False)
                done += block
                rows.append({"threads": threads, "sort_every": sort_every, "cycle": done,
                             "particle_steps_per_s": r.particle_steps_per_second,
                             "seconds": r.seconds, "rebuilds": r.rebuilds,
                             "pair_spread": pair_spread(sim),
                             "shared": int(sim.neighbours.shared_list.size),
                             "contacts": sim.contact_count})
                print(rows[-1], flush=True)
    return rows


def summary(limit: pd.DataFrame, mixing: pd.DataFrame, variants: pd.DataFrame) -> dict:
    """Medians and gains of the three measurements: ``order_variants_median``
    (``"<order>, <t> thread(s)"``), per bed of ``limit`` (key as
    :func:`~dem.bench.engine.bed_key`) and thread count the ordered,
    shuffled and sorted medians with ``gain_of_sorting_shuffled``,
    ``shuffled_sorted_vs_ordered`` (and LAMMPS's), and per thread count of
    ``mixing`` (if any) ``table_7_1_threads_<t>``: first and last block
    throughputs, ``gain_last_block``, total seconds and pair spreads."""
    for name, df in (("limit", limit), ("mixing", mixing), ("variants", variants)):
        if not isinstance(df, pd.DataFrame):
            raise TypeError(f"{name} must be a pandas DataFrame, got {type(df).__name__}")
    out: dict = {"order_variants_median": {
        f"{o}, {t} thread{'s' if t > 1 else ''}": float(v) for (o, t), v in
        variants.groupby(["order", "threads"], sort=False).particle_steps_per_s.median().items()}}
    med = limit.groupby(["bed", "numbering", "code", "sorted", "threads"]) \
        .particle_steps_per_s.median()
    for bed in dict.fromkeys(limit.bed):
        key = bed_key(bed)
        r = {}
        for t in range(1, MAX_THREADS + 1):
            o = med.get((bed, "ordered", "dem", False, t))
            s_un = med.get((bed, "shuffled", "dem", False, t))
            s_so = med.get((bed, "shuffled", "dem", True, t))
            r[f"threads_{t}"] = {"ordered": o, "shuffled": s_un, "shuffled_sorted": s_so,
                                 "ordered_sorted": med.get((bed, "ordered", "dem", True, t)),
                                 "gain_of_sorting_shuffled": s_so / s_un,
                                 "shuffled_sorted_vs_ordered": s_so / o}
            lm = med.get((bed, "shuffled", "lammps", True, t))
            if lm is not None:
                r[f"threads_{t}"]["lammps_shuffled"] = lm
                r[f"threads_{t}"]["dem_sorted_vs_lammps"] = s_so / lm
        out[key] = r
    if len(mixing):
        last = mixing[mixing.cycle == mixing.cycle.max()]
        first = mixing[mixing.cycle == mixing.cycle.min()]
        for t, g in last.groupby("threads"):
            un = g[g.sort_every == 0].iloc[0]
            so = g[g.sort_every > 0].iloc[0]
            f = first[first.threads == t]
            out[f"table_7_1_threads_{t}"] = {
                "first_block_unsorted": float(f[f.sort_every == 0].particle_steps_per_s.iloc[0]),
                "first_block_sorted": float(f[f.sort_every > 0].particle_steps_per_s.iloc[0]),
                "last_block_unsorted": float(un.particle_steps_per_s),
                "last_block_sorted": float(so.particle_steps_per_s),
                "gain_last_block": float(so.particle_steps_per_s / un.particle_steps_per_s),
                "total_seconds_unsorted": float(
                    mixing[(mixing.threads == t) & (mixing.sort_every == 0)].seconds.sum()),
                "total_seconds_sorted": float(
                    mixing[(mixing.threads == t) & (mixing.sort_every > 0)].seconds.sum()),
                "pair_spread_last_unsorted": float(un.pair_spread),
                "pair_spread_last_sorted": float(so.pair_spread)}
    return out
