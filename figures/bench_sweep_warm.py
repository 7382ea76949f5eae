"""A sweep's first run on a cold numba cache, with and without compiling the
engine once before the workers start (``dem.run_sweep(warm=)``, issue 28).

Each case runs in a fresh Python process with an empty ``NUMBA_CACHE_DIR``: a
two-point :class:`dem.studies.PhaseMap` on a tiny bed over two local worker
processes (``--dask``: also a process-based dask ``LocalCluster`` of two
workers). Measured: wall time and the CPU time of the process and all its
workers (psutil), cases interleaved and repeated, since this
shared machine's load varies. CPU time is the number to trust on a busy
machine; the wall time gains only where workers outnumber idle cores.

Writes ``bench_sweep_warm.json`` / ``.csv`` and ``bench_sweep_warm.png``
(figures/out/ unless ``--commit-outputs``).
"""
from __future__ import annotations

import argparse
import json

import matplotlib.pyplot as plt
import pandas as pd

import _common
from _common import HERE, save, write_json
from dem.bench.coldstart import cold_sweep


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=2)
    ap.add_argument("--dask", action="store_true", help="also a dask LocalCluster of 2")
    ap.add_argument("--commit-outputs", action="store_true",
                    help="write into figures/ (default figures/out/)")
    a = ap.parse_args()
    _common.set_output_dir(None if a.commit_outputs else HERE / "out")
    hows = ["local"] + (["dask"] if a.dask else [])
    rows = []
    for r in range(a.repeats):
        for how in hows:
            for warm in ((True, False) if r % 2 == 0 else (False, True)):   # interleaved
                row = cold_sweep(warm, how) | {"repeat": r}
                rows.append(row)
                print(json.dumps(row), flush=True)
    table = pd.DataFrame(rows)
    out = _common.output_dir()
    table.to_csv(out / "bench_sweep_warm.csv", index=False)
    ratios = {}
    for how, grp in table.groupby("how"):
        w = grp[grp["warm"]].set_index("repeat")
        c = grp[~grp["warm"]].set_index("repeat")
        ratios[how] = {"cpu_warm_over_cold": (w["cpu_seconds"] / c["cpu_seconds"]).tolist(),
                       "wall_warm_over_cold": (w["wall_seconds"] / c["wall_seconds"]).tolist()}
    write_json(out / "bench_sweep_warm.json", {"what": __doc__.split("\n\n")[0],
                                               "runs": rows, "ratios": ratios})
    fig, axs = plt.subplots(1, 2, figsize=(8, 3.2))
    for ax, col in zip(axs, ("cpu_seconds", "wall_seconds")):
        for k, (key, grp) in enumerate(table.groupby(["how", "warm"])):
            ax.scatter([k] * len(grp), grp[col], color="C0" if key[1] else "C3")
        labels = [f"{h}\n{'warm first' if w else 'each compiles'}"
                  for h, w in table.groupby(["how", "warm"]).groups]
        ax.set_xticks(range(len(labels)), labels, fontsize=8)
        ax.set_ylabel(col.replace("_", " "))
        ax.set_ylim(bottom=0)
    fig.suptitle("A two-worker sweep on a cold numba cache", fontsize=10)
    fig.tight_layout()
    save(fig, "bench_sweep_warm.png")


if __name__ == "__main__":
    main()
