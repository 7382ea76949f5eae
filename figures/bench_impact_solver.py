"""Benchmark of the exact impact solver: throughput, compile time, a full
bifurcation diagram, and speed against accuracy versus scipy's solve_ivp
with a terminal event (including the cases where the event approach fails).

Writes ``bench_impact_solver.json``, ``bench_impact_solver.csv`` and
``bench_impact_solver.png`` into ``figures/`` (the committed reference the
README quotes): ``make bench``. ``make figures`` runs it with ``--out
figures/out`` (git-ignored), so its fresh timings never touch the committed
files.
"""
from __future__ import annotations

import argparse
import json
import os

import matplotlib.pyplot as plt
import numba
import numpy as np
import pandas as pd

from bounceball.bench import (SEED, accuracy_table, chattering_case, diagram_time,
                              grazing_cases, throughput)
from _common import output_dir, save, set_output_dir
from _common import compile_time as shared_compile_time


def compile_time() -> dict:
    """Time to compile the kernels from scratch (empty numba cache) and to
    load them from the cache, each in a fresh interpreter."""
    code = ("import time; t=time.perf_counter(); import numpy as np; import bounceball as bb; "
            "bb.bifurcation_diagram([2.0, 4.0], 0.5, n_transient=10, n_record=10); "
            "bb.orbit(2.0, 0.5, 10); print(time.perf_counter()-t)")
    return shared_compile_time(code)


def plot(results: dict, acc: pd.DataFrame) -> None:
    """Three panels from the stored results: speed vs accuracy, grazing
    contacts skipped, and how far each solver follows a chattering sequence.
    Numbers live in the JSON (the README quotes them), not in the titles."""
    fig, (ax, bx, cx) = plt.subplots(1, 3, figsize=(12, 3.8), layout="constrained",
                                     gridspec_kw={"width_ratios": [1.25, 1, 1]})
    markers = ["o", "s", "^"]          # loosest -> tightest tolerance of each method
    for i, (method, grp) in enumerate(acc.groupby("method", sort=False)):
        err = grp.max_error.clip(lower=1e-17)
        ax.loglog(grp.s_per_impact, err, "-", color=f"C{i}", lw=0.8, label=method)
        for k, (x, y) in enumerate(zip(grp.s_per_impact, err)):
            ax.loglog(x, y, markers[k % 3], color=f"C{i}", ms=6, mfc="w" if k == 0 else f"C{i}")
    for k, text in enumerate(("tol 1e-6", "tol 1e-9", "tol 1e-12 (1e-13 for bounceball)")):
        ax.plot([], [], markers[k], color="0.3", mfc="w" if k == 0 else "0.3", label=text)
    ax.set_xlabel("time per impact [s] (one core)")
    ax.set_ylabel("largest landing-phase error (120 flights, Γ = 3)")
    ax.set_title("(a) speed vs accuracy", fontsize=9)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(0.18, 0.55))
    labels = list(results["grazing"])
    vals = [results["grazing"][k]["skipped_contacts"] for k in labels]
    bx.barh(range(len(labels)), vals, color=["C0"] + ["C3"] * (len(labels) - 1))
    for y, v in enumerate(vals):
        bx.text(v + 3, y, str(v), va="center", fontsize=7)
    bx.set_yticks(range(len(labels)), [lab.replace("solve_ivp ", "solve_ivp\n") for lab in labels],
                  fontsize=7)
    bx.set_xlim(0, 215)
    bx.set_xlabel("grazing flights whose first contact was skipped (of 200)")
    bx.set_title("(b) grazing contacts", fontsize=9)
    ch = results["chattering"]
    rows = [("bounceball", ch["bounceball"]["explicit_impacts_before_sum"],
             "then summed, took off at arcsin(1/Γ)")]
    rows += [(k.replace("solve_ivp ", "solve_ivp\n"), v["impacts"], v["status"].split(" after")[0])
             for k, v in ch.items() if k.startswith("solve_ivp")]
    cx.barh(range(len(rows)), [r[1] for r in rows], color=["C0"] + ["C3"] * (len(rows) - 1))
    for y, (_, n, status) in enumerate(rows):
        cx.text(n + 0.5, y, status, va="center", fontsize=7)
    cx.set_yticks(range(len(rows)), [r[0] for r in rows], fontsize=7)
    cx.set_xlim(0, 2.2 * max(r[1] for r in rows))
    cx.set_xlabel("impacts followed explicitly")
    cx.set_title(f"(c) chattering, e = {ch['restitution']}, Γ = 1.2 Γ₁", fontsize=9)
    save(fig, "bench_impact_solver.png")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--plot-only", action="store_true",
                    help="redraw the figure from bench_impact_solver.json/.csv")
    ap.add_argument("--out", metavar="FOLDER",
                    help="write (with --plot-only: read) the outputs there instead of "
                         "figures/, the committed reference (make figures: figures/out/)")
    args = ap.parse_args()
    set_output_dir(args.out)
    out = output_dir()
    if args.plot_only:
        plot(json.loads((out / "bench_impact_solver.json").read_text()),
             pd.read_csv(out / "bench_impact_solver.csv"))
        return
    results = {"machine": {"cpus": os.cpu_count(), "numba_threads": numba.config.NUMBA_NUM_THREADS,
                           "numba": numba.__version__}}
    results["compile"] = compile_time()
    results["throughput"] = [throughput(e, 1) for e in (0.0, 0.8)] + \
                            [throughput(e, numba.config.NUMBA_NUM_THREADS) for e in (0.0, 0.8)]
    results["diagram_1000x2000"] = diagram_time()
    rng = np.random.default_rng(SEED)     # the flights of both tables, drawn in turn
    acc = accuracy_table(rng=rng)
    results["accuracy"] = acc.to_dict(orient="records")
    ours = acc[acc.method.str.startswith("bounceball")].iloc[-1]
    best_ivp = acc[~acc.method.str.startswith("bounceball")].sort_values("max_error").iloc[0]
    results["speedup_vs_most_accurate_ivp"] = float(best_ivp.s_per_impact / ours.s_per_impact)
    results["grazing"] = grazing_cases(rng=rng)
    results["chattering"] = chattering_case()
    (out / "bench_impact_solver.json").write_text(json.dumps(results, indent=2, default=float))
    acc.to_csv(out / "bench_impact_solver.csv", index=False)
    print(json.dumps({k: results[k] for k in ("compile", "throughput", "diagram_1000x2000",
                                              "speedup_vs_most_accurate_ivp", "grazing")},
                     indent=1, default=float))
    print(acc.to_string())

    plot(results, acc)

if __name__ == "__main__":
    main()
