"""How far the studies' cost estimates are from the runs they planned: for every
committed store, :meth:`dem.studies.Study.calibration` (the particle-steps of
the finished runs, the thread seconds they took, the rate they ran at and that
time over the time the study's default rate predicts, ``ratio``, and the time
the single default of 2e7 particle-steps/s predicts, ``ratio_single_default``:
the one rate every study used before each had its own).

A ratio above 1 means ``estimate()`` without a store is short by that factor;
with ``store=``, ``estimate()`` uses the measured rate of the runs already
there (and leaves them out). The runs were made on this shared 2-core machine
over several sessions, at loads of 1 to 12, so a rate here is one machine's,
busy, and the spread between stores is part of the answer. Nothing is run.

Writes ``bench_estimate.json`` and ``bench_estimate.csv`` and the chart
``bench_estimate.png`` (figures/).
"""
from __future__ import annotations

import os

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

import ch5_sweep
import dem_deep_sweep
import fig_dem_hopper
import fig_dem_hopper_freq
import fig_dem_hopper_walls
import fig_dem_kinks
import dem
from _common import HERE, output_dir, save, write_json


def cases():
    """``(label, study, store)`` for every committed store this script can plan
    again (the stores' paths are relative to figures/)."""
    yield "hopper, reduced bed 20 Hz", fig_dem_hopper.discharge_study(
        dict(fig_dem_hopper.FULL)), "data/hopper/discharge"
    yield "hopper, reduced bed 10/20/30 Hz", fig_dem_hopper_freq.frequency_study(), \
        "data/hopper/discharge"
    for printed in (False, True):
        yield f"hopper, Table 8.1 springs (printed={printed})", \
            fig_dem_hopper_freq.constants_study(printed), "data/hopper/discharge_t81"
    if (HERE / "data/hopper/table/discharge/runs.parquet").exists():
        yield "hopper, Table 8.1 bed", fig_dem_hopper.discharge_study(
            dict(fig_dem_hopper.TABLE)), "data/hopper/table/discharge"
    yield "closed hopper, Table 8.2", fig_dem_hopper_walls.walls_study(), "data/hopper/closed"
    for h0, w in ((20, 40), (10, 40), (40, 40), (20, 100)):
        yield f"deep bed h0/d {h0}, W/d {w}", dem_deep_sweep.study_of(h0, w), "data/deep"
    kinks = pd.read_parquet(HERE / "data/kinks/runs.parquet")
    for walls, runs in kinks.groupby(kinks["mu_pw"].fillna(-1.0)):
        yield f"kinks, Table 7.1{' walled' if walls >= 0 else ''}", fig_dem_kinks.study_of(
            fig_dem_kinks.FULL, sorted(runs["gamma"].unique()), sorted(runs["seed"].unique()),
            None if walls < 0 else float(walls)), "data/kinks"
    for name, plans in ch5_sweep.studies("full").items():
        for i, study in enumerate(plans):
            yield f"convection {name}" + (f" ({i})" if len(plans) > 1 else ""), study, \
                "data/ch5/full"
    scene = dem.Scene.preset("table_4_1")
    f = scene.frequency
    yield "shallow bed, Table 4.1", dem.studies.ShallowBed(
        scene, gammas=np.round(np.arange(1.0, 3.01, 0.1), 2), seeds=range(3),
        cycles=10 * f, transient=5 * f), "data/shallow"


def main() -> None:
    os.chdir(HERE)
    rows = []
    for label, study, store in cases():
        try:
            c = study.calibration(store)
        except ValueError:                       # a plan whose runs are elsewhere
            continue
        n = study.plan().scenes[0].n_particles
        base = dem.studies.base.PARTICLE_STEPS_PER_SECOND
        rows.append(dict(case=label, store=store, n_particles=n, **c,
                         ratio_single_default=c["thread_seconds"] / (c["particle_steps"] / base)))
        print(f"{label:45s} {c['runs']:3d} runs  {c['rate']:9.3g} particle-steps/s  "
              f"x{c['ratio']:.2f} the study's estimate, x{rows[-1]['ratio_single_default']:.2f}"
              f" the single default's", flush=True)
    table = pd.DataFrame(rows)
    out = output_dir()
    table.to_csv(out / "bench_estimate.csv", index=False)
    by_kind = {
        "hopper": table[table["case"].str.contains("hopper")],
        "plate": table[~table["case"].str.contains("hopper")]}
    write_json(out / "bench_estimate.json", {
        "what": __doc__.split("\n\n")[0],
        "default_rate": dem.studies.base.PARTICLE_STEPS_PER_SECOND,
        "cases": rows,
        "median_ratio": {k: float(v["ratio"].median()) for k, v in by_kind.items() if len(v)},
        "median_ratio_single_default": {k: float(v["ratio_single_default"].median())
                                        for k, v in by_kind.items() if len(v)},
        "median_rate": {k: float(v["rate"].median()) for k, v in by_kind.items() if len(v)},
    })
    fig, ax = plt.subplots(figsize=(7, 0.28 * len(table) + 1.2))
    y = np.arange(len(table))
    ax.barh(y - 0.2, table["ratio_single_default"], height=0.4, color="0.7",
            label="the single default, 2e7 /s")
    ax.barh(y + 0.2, table["ratio"], height=0.4,
            color=["C3" if "hopper" in c else "C0" for c in table["case"]],
            label="the study's own rate")
    ax.legend(fontsize=7)
    ax.axvline(1.0, color="k", lw=0.8)
    ax.set_yticks(y, [f"{c} ({n} discs)" for c, n in zip(table["case"], table["n_particles"])],
                  fontsize=7)
    ax.set_xscale("log")
    ticks = [0.25, 0.5, 1, 2, 4, 8]
    ax.set_xticks(ticks, [f"{t:g}" for t in ticks])
    ax.xaxis.set_minor_locator(plt.NullLocator())
    ax.set_xlabel("time taken / time estimated")
    ax.set_title("Study estimates against their committed runs (shared 2-core machine)",
                 fontsize=9)
    fig.tight_layout()
    save(fig, "bench_estimate.png")


if __name__ == "__main__":
    main()
