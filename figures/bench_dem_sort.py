"""Spatial sorting benchmark (issue 8): what keeping the engine's rows in
spatial order (``dem.Simulation(sort_every=...)``, LAMMPS's ``atom_modify
sort``) gains on a bed whose numbering no longer follows space.

Two measurements, on an otherwise idle machine:

* **the fully mixed limit**: the settled Table 3.1 bed (2000 discs) and ten
  of them side by side (20000), numbered as built (``ordered``) or at random
  (``shuffled``: what a bed that has convected for long enough looks like to
  the memory), run by dem on 1 and 2 threads unsorted and sorted once before
  the timing, beside LAMMPS on 1 and 2 MPI ranks from the shuffled state
  (LAMMPS sorts its atoms every 1000 steps by default); 3 interleaved rounds,
  medians;
* **the choice of order** (``order_variants``): the shuffled 20000-disc bed
  renumbered in the library's order (horizontal lines half a diameter high,
  along x, one strip per thread) and in the alternatives it was chosen
  over: lines one neighbour cell (2 r_max + skin) high, and the lines cut
  into blocks 20 diameters wide; 1 and 2 threads, 3 interleaved rounds;
* **a bed that mixes as it runs**: the Table 7.1 bed (8000 discs, Gamma = 6,
  the kinks of ch. 7) from rest for ``--cycles`` cycles on 1 and 2 threads,
  ``sort_every`` = 0 against 1000 steps: throughput per block of 10 cycles,
  with the spread of the pair list in the arrays (median ``j - i`` of the
  listed pairs) and the particles the two chunks share.

Writes ``bench_dem_sort.json`` and ``bench_dem_sort.png`` into ``figures/``
(``--quick``: ``bench_dem_sort_quick.*``; ``--out FOLDER`` elsewhere).
Run: ``make bench-dem-sort`` (~15 min) or ``python figures/bench_dem_sort.py --quick``.
"""
from __future__ import annotations

import argparse
import json
import os
import time

import matplotlib.pyplot as plt
import numba
import numpy as np
import pandas as pd

import dem
from _common import output_dir, save, set_output_dir
from dem.bench.engine import settled, tiled, timed_steps
from dem.bench.lammps import run_lammps

MAX_THREADS = min(2, numba.config.NUMBA_NUM_THREADS)
SORT_EVERY = 1000


def pair_spread(sim: dem.Simulation) -> float:
    """Median ``j - i`` over the listed pairs (engine rows)."""
    nb = sim.neighbours
    rows = np.repeat(np.arange(sim.scene.n_particles), np.diff(nb.start))
    return float(np.median(nb.partner - rows)) if rows.size else 0.0


def renumbered(sim: dem.Simulation, order, threads: int, sort_every: int = 0) -> dem.Simulation:
    """The same state with particle k of the new bed = particle ``order[k]``."""
    return dem.Simulation.from_state(sim.scene, (sim.positions - sim.base_offset)[order],
                                     sim.velocities[order], sim.spins[order],
                                     2 * sim.radii[order], threads=threads,
                                     sort_every=sort_every)


def mixed_limit(label: str, base: dem.Simulation, copies: int, steps: int,
                repeats: int) -> list[dict]:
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


def _lines(pos, line, block=None):
    """Horizontal lines of height ``line`` along x (optionally in blocks of
    width ``block`` along x): the orders compared in ``order_variants``."""
    lines = np.floor((pos[:, 1] - pos[:, 1].min()) / line)
    keys = (pos[:, 0], lines) + (() if block is None else (np.floor(pos[:, 0] / block),))
    return np.lexsort(keys)


def order_variants(base: dem.Simulation, copies: int, steps: int, repeats: int) -> list[dict]:
    ref = tiled(base, copies, 1)
    n = ref.scene.n_particles
    shuffle = np.random.default_rng(0).permutation(n)
    pos = ref.positions[shuffle]
    d = ref.scene.d_mean
    cell = 2 * float(ref.radii.max()) + ref.model.skin
    line = dem._engine.neighbors.SORT_LINE * d
    variants = {"as built": np.arange(n),
                "lines 1 cell high": shuffle[_lines(pos, cell)],
                "lines d/2 high, 20 d blocks": shuffle[_lines(pos, line, 20 * d)],
                "lines d/2 high (1 strip)": shuffle[_lines(pos, line)]}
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


def mixing_run(cycles: int, block: int) -> list[dict]:
    """Table 7.1 from the same settled state, sort_every 0 and SORT_EVERY."""
    base = settled(dem.Scene.preset("table_7_1"))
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
    out: dict = {"order_variants_median": {
        f"{o}, {t} thread{'s' if t > 1 else ''}": float(v) for (o, t), v in
        variants.groupby(["order", "threads"], sort=False).particle_steps_per_s.median().items()}}
    med = limit.groupby(["bed", "numbering", "code", "sorted", "threads"]) \
        .particle_steps_per_s.median()
    for bed in dict.fromkeys(limit.bed):
        key = bed.split("\n")[0].replace(" ", "_").replace(".", "_")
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


def plot(results: dict, stem: str) -> None:
    limit = pd.DataFrame(results["mixed_limit"])
    mixing = pd.DataFrame(results["mixing_run"])
    variants = pd.DataFrame(results["order_variants"])
    fig, ax = plt.subplots(1, 3, figsize=(17, 4.8))
    a = ax[0]
    med = limit.groupby(["bed", "numbering", "code", "sorted", "threads"], sort=False) \
        .particle_steps_per_s.median().reset_index()
    beds = list(dict.fromkeys(limit.bed))
    series = []
    for t in range(1, MAX_THREADS + 1):
        series += [("ordered", "dem", False, t, f"ordered, {t} thr", "C0"),
                   ("shuffled", "dem", False, t, f"shuffled, {t} thr", "C3"),
                   ("shuffled", "dem", True, t, f"shuffled + sort(), {t} thr", "C2"),
                   ("shuffled", "lammps", True, t, f"LAMMPS shuffled, {t} rank(s)", "C1")]
    width = 0.8 / len(series)
    for k, (num, code, srt, t, lab, col) in enumerate(series):
        vals = []
        for b in beds:
            m = med[(med.bed == b) & (med.numbering == num) & (med.code == code)
                    & (med.sorted == srt) & (med.threads == t)].particle_steps_per_s
            vals.append(m.iloc[0] / 1e6 if len(m) else np.nan)
        a.bar(np.arange(len(beds)) + (k - (len(series) - 1) / 2) * width, vals, width,
              label=lab, color=col, alpha=0.5 + 0.5 * (t / MAX_THREADS))
    a.set_xticks(np.arange(len(beds)), beds, fontsize=8)
    a.set_ylabel("million particle-steps / s (median)")
    a.set_title("Fully mixed numbering: dem unsorted / sorted vs LAMMPS", fontsize=9)
    a.legend(fontsize=6, ncol=2)
    v = ax[1]
    med_v = variants.groupby(["order", "threads"], sort=False).particle_steps_per_s.median()
    names = list(dict.fromkeys(variants.order))
    for k, t in enumerate(sorted(variants.threads.unique())):
        vals = [med_v.get((o, t), np.nan) / 1e6 for o in names]
        v.barh(np.arange(len(names)) + (k - 0.5) * 0.4, vals, 0.4,
               label=f"{t} thread{'s' if t > 1 else ''}", color=f"C{k}")
    v.set_yticks(np.arange(len(names)), names, fontsize=8)
    v.set_xlabel("million particle-steps / s (median)")
    v.set_title("Orders tried on the shuffled 20000-disc bed", fontsize=9)
    v.legend(fontsize=7)
    b = ax[2]
    if len(mixing):
        for (t, se), g in mixing.groupby(["threads", "sort_every"]):
            b.plot(g.cycle, g.particle_steps_per_s / 1e6, "o-" if se else "s--",
                   color="C2" if se else "C3", alpha=0.5 + 0.5 * (t / MAX_THREADS),
                   label=f"{t} thread{'s' if t > 1 else ''}, sort_every = {se}")
    b.set_xlabel("cycles since the drive started (end of each block)")
    b.set_ylabel("million particle-steps / s over the block")
    b.set_ylim(bottom=0)
    b.set_title("Table 7.1 bed (8000 discs, Gamma = 6) mixing as it runs", fontsize=9)
    b.legend(fontsize=7)
    fig.tight_layout()
    save(fig, f"{stem}.png")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="short runs (smoke test)")
    ap.add_argument("--cycles", type=int, default=40, help="Table 7.1 cycles (default 40)")
    ap.add_argument("--plot-only", action="store_true", help="redraw the chart from the JSON")
    ap.add_argument("--out", metavar="FOLDER", help="write there instead of figures/")
    args = ap.parse_args()
    set_output_dir(args.out)
    out = output_dir()
    q = args.quick
    stem = "bench_dem_sort_quick" if q else "bench_dem_sort"
    if args.plot_only:
        plot(json.loads((out / f"{stem}.json").read_text()), stem)
        return
    t0 = time.perf_counter()
    base31 = settled(dem.Scene.preset("table_3_1"))
    limit = pd.DataFrame(
        mixed_limit("Table 3.1\nN = 2000", base31, 1, 500 if q else 5000, 1 if q else 3)
        + mixed_limit("10 x Table 3.1\nN = 20000", base31, 10, 50 if q else 1000,
                      1 if q else 3))
    variants = pd.DataFrame(order_variants(base31, 10, 50 if q else 1000, 1 if q else 3))
    mixing = pd.DataFrame(mixing_run(1 if q else args.cycles, 1 if q else 10))
    results = {"machine": {"cpus": os.cpu_count(), "numba_threads": MAX_THREADS},
               "quick": q, "sort_every": SORT_EVERY,
               "mixed_limit": limit.to_dict(orient="records"),
               "order_variants": variants.to_dict(orient="records"),
               "mixing_run": mixing.to_dict(orient="records"),
               "summary": summary(limit, mixing, variants),
               "wall_seconds": time.perf_counter() - t0}
    (out / f"{stem}.json").write_text(json.dumps(results, indent=2, default=float))
    print(json.dumps(results["summary"], indent=1, default=float))
    plot(results, stem)


if __name__ == "__main__":
    main()
