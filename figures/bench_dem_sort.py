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
import numpy as np
import pandas as pd

import dem
from _common import output_dir, save, set_output_dir
from dem.bench.engine import settled
from dem.bench.sorting import (MAX_THREADS, SORT_EVERY, mixed_limit, mixing_run, order_variants,
                               summary)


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
