"""DEM speed against accuracy, and the map against the DEM (issue 4).

Error against cost for the time step (tau/3 ... tau/100 of the contact
duration tau), the stiffness (allowed overlap 0.1 % ... 5 %) and the
integrator (leap-frog vs velocity Verlet), measured on

(a) the restitution of one head-on pair (e = 0.8) against the one asked for;
(b) the flight time of a deep bed at Gamma = 2 against the map's inelastic
    ball (e = 0, thesis ch. 7.2);
(c) the bed's period-doubling Gamma'_1, located per seed where the odd/even
    flight alternation first exceeds 0.1 T on Gamma = 3.2 ... 4.4.

The bed is the Table 3.1 scene at h0/d = 10, W/d = 40 (400 particles), three
seeds, 20 cycles after a 6-cycle transient, so that every setting gets the
same statistics. Failures are marked: a time step the scene refuses (above
its stability limit; such steps are also forced with ``dt_policy="warn"`` to
show what happens), runs that blow up, runaway overlaps (contact-steps above
3 % of a radius), and a wrong bifurcation (no period-1 at Gamma = 2, or no
doubling found).

Cost is counted in particle-steps (machine independent) and in the measured
single-core seconds of each run (the sweep runs one point per core).

Writes ``data/speed_accuracy.csv`` (one row per setting),
``data/speed_accuracy_raw.parquet`` (every run; resumable),
``fig_dem_speed_accuracy.png`` and ``fig_map_vs_dem_cost.png``.
Run: ``python figures/fig_dem_speed_accuracy.py [--plot-only] [--raw FILE] [--against
OLD]`` (about 40 min on two cores; ``--raw``: another runs table, a new file reruns
every bed; ``--against``: what moved against an older table, per setting, to
``data/speed_accuracy_shift.csv``;
``--plot-only`` re-reads the bed runs and redoes only the pairs;
``--redraw`` only redraws both figures from ``data/speed_accuracy.csv`` and
``data/map_costs.json``).
"""
from __future__ import annotations

import argparse
import json
import pathlib
import time

import numpy as np
import pandas as pd

from _common import HERE, save
from dem.bench.accuracy import (GAMMA_FLIGHT, evaluate_setting, map_costs, scene_for,
                                seconds_per_particle_step, setting_label, setting_shift)
from dem.plot.bench import plot_map_vs_dem_cost, plot_speed_accuracy

H0, WIDTH_D = 10, 40
BED = dict(n_particles=H0 * WIDTH_D, width=WIDTH_D * 1e-3)
CYCLES, TRANSIENT = 20, 6
RAW = HERE / "data" / "speed_accuracy_raw.parquet"

# (varied, steps per contact, overlap, integrator, forced)
SETTINGS = ([("dt", f, 0.01, "leapfrog", f < 10) for f in (3, 5, 10, 14, 20, 50, 100)]
            + [("dt", f, 0.01, "verlet", False) for f in (10, 14, 20)]
            + [("overlap", 14, o, "leapfrog", False) for o in (0.001, 0.005, 0.02, 0.05)])
REFERENCE = ("dt", 100, 0.01, "leapfrog")


def run(bed=True, raw=RAW):
    rows = []
    for st in SETTINGS:
        t = time.perf_counter()
        row = evaluate_setting(*st, store=raw, run_bed=bed, cycles=CYCLES, transient=TRANSIENT,
                               **BED)
        rows.append(row)
        print(f"{setting_label(row):>22}: {row['status']:<18} "
              f"flight {row.get('bed_flight', np.nan):.3f} "
              f"Γ'1 {row.get('gamma_prime', np.nan):.2f} ({time.perf_counter() - t:.0f} s)",
              flush=True)
    df = pd.DataFrame(rows)
    df.to_csv(HERE / "data" / "speed_accuracy.csv", index=False)
    return df


def plot(df: pd.DataFrame, mp: dict):
    fig = plot_speed_accuracy(df, mp).flat[0].figure
    save(fig, "fig_dem_speed_accuracy.png")
    fig = plot_map_vs_dem_cost(df, mp).flat[0].figure
    save(fig, "fig_map_vs_dem_cost.png")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--plot-only", action="store_true", help="no bed runs: read them from --raw")
    ap.add_argument("--redraw", action="store_true", help="only redraw from the committed tables")
    ap.add_argument("--raw", type=pathlib.Path, default=RAW,
                    help="the bed runs' table (a new file reruns every bed)")
    ap.add_argument("--against", type=pathlib.Path, default=None,
                    help="an older runs table: what moved, setting by setting, to "
                         "data/speed_accuracy_shift.csv (dem.bench.accuracy.setting_shift)")
    a = ap.parse_args()
    if a.redraw:   # both figures from the stored tables, nothing rerun
        df = pd.read_csv(HERE / "data" / "speed_accuracy.csv")
        for c in ("refused", "error_message"):
            df[c] = df[c].astype(object).where(df[c].notna(), "")
        plot(df, json.loads((HERE / "data" / "map_costs.json").read_text()))
        return
    mp = map_costs(GAMMA_FLIGHT)
    bench = HERE / "bench_dem.json"
    mp["dem_seconds_per_particle_step"], mp["dem_cost_source"] = seconds_per_particle_step(
        scene_for(14, 0.01, "leapfrog", **BED).replace(gamma=GAMMA_FLIGHT),
        json.loads(bench.read_text()) if bench.exists() else None)
    (HERE / "data" / "map_costs.json").write_text(json.dumps(mp, indent=2))
    # --plot-only: no bed runs; pairs rerun (seconds), beds read from RAW
    df = run(bed=not a.plot_only, raw=a.raw)
    cols = ["varied", "steps_per_contact", "overlap", "integrator", "status", "restitution_error",
            "bed_flight", "bed_flight_seed_std", "gamma_prime", "gamma_prime_seed_std",
            "seconds_per_run", "large_overlaps", "max_overlap"]
    print(df[[c for c in cols if c in df]].to_string())
    plot(df, mp)
    if a.against:
        shift = setting_shift(pd.read_parquet(a.against), pd.read_parquet(a.raw), SETTINGS, **BED)
        shift.to_csv(HERE / "data" / "speed_accuracy_shift.csv", index=False)
        print(shift.to_string())


if __name__ == "__main__":
    main()
