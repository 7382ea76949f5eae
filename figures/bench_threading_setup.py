"""The threading set-up under load (issue 28, item 5): two forced threads
against one on the Table 3.1 bed (N = 2000) and ten of them side by side
(N = 20000), per numba threading layer and OpenMP wait policy
(``omp`` as numba picks it, ``omp`` with ``OMP_WAIT_POLICY=passive``,
``workqueue``), each in a fresh interpreter, with one busy process per core
(``--busy 0``: only the machine's own load); interleaved rounds
(:func:`dem.bench.engine.threading_setups`). "Forced": the load fallback of
``dem.simulation.os_threads`` off, so the threads meet the load.

    python figures/bench_threading_setup.py [--rounds 2] [--busy N] [--out FOLDER]

Writes ``bench_threading_setup.json`` and ``.png`` (``--name`` stem) into
``figures/`` (``--out`` elsewhere).
"""
from __future__ import annotations

import argparse
import json

import dem
from dem.bench import engine
from dem.plot.bench import plot_threading_setups
from _common import output_dir, save, set_output_dir


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("--busy", type=int, default=None, help="busy processes (default: one per core)")
    ap.add_argument("--name", default="bench_threading_setup")
    ap.add_argument("--out", metavar="FOLDER")
    a = ap.parse_args(argv)
    set_output_dir(a.out)
    base = engine.settled(dem.Scene.preset("table_3_1"))
    res = engine.threading_setups(base, "table_3_1", [(1, 500), (10, 60)], a.rounds,
                                  busy_processes=a.busy)
    stem = a.name
    (output_dir() / f"{stem}.json").write_text(json.dumps(res, indent=1, default=float) + "\n")
    print(json.dumps(res["ratios"], indent=1))
    fig = plot_threading_setups(res).figure
    save(fig, f"{stem}.png")
    return res


if __name__ == "__main__":
    main()
