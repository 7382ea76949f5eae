"""DEM benchmark (issues 8 and 28): throughput of one run on 1 and 2 threads
beside LAMMPS on 1 and 2 MPI ranks in both of its granular contact styles
(``pair_style granular``, the thesis's law, and the faster
``gran/hooke/history``, with the mass-scaled dashpot from the mean mass:
:func:`dem.lammps.contact_commands`), timed interleaved in the same run;
ratios name the faster style first (``dem_1_thread_vs_lammps_best_1_rank``).
Beds:

* Table 2.3 (N = 1000, side walls, friction; the thesis needed 8.1 CPU h for
  60 cycles on a 50 MHz Sparc 20),
* Table 3.1 (N = 2000, W/d = 100, h0/d = 20) and a 20000-disc bed (ten
  Table 3.1 beds side by side),
* scaling with N = 1e3 ... 1e5 (tiled settled Table 2.3 beds, same steps), with
  the size where 2 threads start to beat 1, what ``threads=None`` picks at
  each size, and the two-core comparisons at 1000-2000 and 2e4-1e5 discs
  (``scaling_summary``: :func:`dem.bench.targets.scaling_summary`),
* memory per particle, compile time (cold, in a fresh interpreter with an
  empty ``NUMBA_CACHE_DIR``, and the load from that cache; ``--quick``: the
  cached load only),
* the loaded case (``loaded`` in the JSON; ``--loaded-only`` adds it to a
  stored JSON, with ``loaded_ambient``, the same without busy loops, under
  whatever else runs; ``--no-loaded`` skips it): one busy process per core
  while dem runs on 1 thread, with the default ``threads=None``, on 2 as the
  default runs them (fewer OS threads when cores are busy:
  ``dem.simulation.os_threads``) and on 2 forced OS threads, on the Table 2.3,
  3.1 and 20000-disc beds,
* the frictionless specialisation against the full kernel on the Table 6.1
  and 7.1 scenes (frictionless, periodic),
* sweep mode (two independent runs, one per core), and per bed the same bed
  run twice at once, one process per core (``dem_2_runs``): what this machine
  gives two cores of independent work, the ceiling of any thread speed-up,
* restitution error against the time step,
* each bed also with its rows sorted in space first (``dem_sorted``:
  ``Simulation.sort()``, what ``sort_every`` does; LAMMPS sorts its atoms
  every 1000 steps by default).

``targets`` lists every target of issue 28 beside its measured number, the
machine's limit beside the ns per particle-step, and by how much a target is
missed (:func:`dem.bench.targets.issue28_targets`).

Every dem run starts from the same settled state as its LAMMPS twin
(``dem.Simulation.from_state``); LAMMPS times are its own loop time.
Writes ``bench_dem.json``, ``bench_dem.csv`` (scaling), ``bench_dem_beds.csv``
(the per-bed medians and ratios) and ``bench_dem.png``
into ``figures/`` (the committed reference; ``bench_dem_quick.*`` with
``--quick``; ``--out FOLDER`` elsewhere: ``make figures`` runs ``--quick --out
figures/out``, git-ignored).
Run: ``make bench-dem`` (full, ~15 min) or ``python figures/bench_dem.py --quick``.
Throughput needs an otherwise idle machine: the numbers are only as good as that
(every timed row records the 1-minute load average).
"""
from __future__ import annotations

import argparse
import json
import os

import numba
import pandas as pd

import dem
from dem.bench import engine
from dem.bench.engine import MAX_THREADS, load_average, settled
from dem.bench.lammps import bed_table, bed_throughput
from dem.bench.targets import issue28_targets, scaling_summary
from dem.plot.bench import plot_bench
from _common import output_dir, save, set_output_dir

# The review's limit of this machine, one core, cycle-weighted over the thesis's
# beds (instructions, not bandwidth): shared/reviews/engine-performance-r3.md, section 1.
MACHINE_LIMIT = {"ns_per_particle_step_one_core": [6.0, 9.0],
                 "particle_steps_per_s_one_core": [1.1e8, 1.7e8],
                 "source": "shared/reviews/engine-performance-r3.md, section 1 (estimate)"}


def plot(results: dict, stem: str) -> None:
    """The chart, from the results dict alone (``--plot-only`` redraws the stored JSON)."""
    fig = plot_bench(results).flat[0].figure
    save(fig, f"{stem}.png")


def loaded_case(quick: bool, bases=None, busy_processes=None) -> dict:
    """:func:`dem.bench.engine.loaded_throughput` on the Table 2.3 and 3.1 beds
    and ten Table 3.1 beds side by side (N = 20000); ``busy_processes=0``:
    without busy loops (the machine's own load)."""
    if bases is None:
        bases = (settled(dem.Scene.preset("table_2_3")), settled(dem.Scene.preset("table_3_1")))
    b23, b31 = bases
    # runs of about a second under load: shorter ones (0.2 s) put a one-thread run
    # 0.7-1.4x another one-thread run (the scheduler's noise, 2026-12-25)
    beds = [("Table 2.3\nN = 1000", b23, 1, 2000 if quick else 24000),
            ("Table 3.1\nN = 2000", b31, 1, 1000 if quick else 12000),
            ("10 x Table 3.1\nN = 20000", b31, 10, 100 if quick else 1200)]
    out = engine.loaded_throughput(beds, 2 if quick else 5, busy_processes=busy_processes)
    out["chunks_on_one_thread"] = engine.chunks_on_one_thread(beds, 2 if quick else 6)
    return out


# the scaling's bed sizes (tiled Table 2.3 beds): enough between 1e3 and 1e4 to place the
# size where 2 threads start to pay (dem.bench.targets.thread_crossover)
SCALING_SIZES = {False: (1000, 2000, 3000, 5000, 10000, 20000, 100000),
                 True: (1000, 10000)}

def add_targets(results: dict, quick: bool) -> dict:
    """``results`` with ``scaling_summary`` (where 2 threads start to pay, what
    threads=None picks, the two-core rows) from its scaling rows and ``targets``
    (every issue-28 target beside its measured number and by how much it is missed)."""
    if results.get("scaling"):
        results["scaling_summary"] = scaling_summary(
            results["scaling"], dem.simulation.THREADS_PAY_FROM,
            MACHINE_LIMIT["ns_per_particle_step_one_core"])
    results["targets"] = issue28_targets(results, "python figures/bench_dem.py"
                                         + (" --quick" if quick else ""))
    return results


def later_runs(stored: dict) -> list:
    """The ``--parts`` / ``--loaded-only`` runs a stored JSON records after its
    whole run (older files: one ``parts_run``)."""
    return list(stored.get("parts_runs", [stored["parts_run"]] if "parts_run" in stored else []))


PARTS = ("compile", "beds", "loaded", "full_run", "sweep", "scaling", "frictionless",
         "restitution")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="short runs (used by make figures)")
    ap.add_argument("--plot-only", action="store_true", help="redraw the chart from the JSON")
    ap.add_argument("--targets-only", action="store_true",
                    help="recompute the scaling summary and targets of the stored JSON, redraw")
    ap.add_argument("--no-loaded", action="store_true",
                    help="skip the loaded case (one busy process per core)")
    ap.add_argument("--loaded-only", action="store_true",
                    help="measure only the loaded case and add it to the stored JSON")
    ap.add_argument("--parts", default=",".join(PARTS),
                    help="comma-separated sections to measure (default all: "
                         + ",".join(PARTS) + ")")
    ap.add_argument("--compile", action="store_true",
                    help="with --quick: measure the cold compile too (minutes when busy)")
    ap.add_argument("--no-adapt", action="store_true",
                    help="2-thread rows on 2 OS threads (dem.simulation.ADAPT_TO_LOAD off; the "
                         "loaded case sets it per case)")
    ap.add_argument("--out", metavar="FOLDER",
                    help="write (with --plot-only: read) the outputs there instead of "
                         "figures/, the committed reference (make figures: figures/out/)")
    args = ap.parse_args()
    set_output_dir(args.out)
    out = output_dir()
    q = args.quick
    stem = "bench_dem_quick" if q else "bench_dem"
    if args.plot_only:
        plot(json.loads((out / f"{stem}.json").read_text()), stem)
        return
    if args.targets_only:                      # from the stored numbers, nothing timed
        results = add_targets(json.loads((out / f"{stem}.json").read_text()), q)
        (out / f"{stem}.json").write_text(json.dumps(results, indent=2, default=float))
        print(json.dumps(results["targets"], indent=1, default=float))
        plot(results, stem)
        return
    if args.no_adapt:     # the load fallback ran idle-machine 2-thread rows on 1 OS thread
        dem.simulation.ADAPT_TO_LOAD = False
    results = {"machine": {"cpus": os.cpu_count(), "numba_threads": MAX_THREADS,
                           "threading_layer": None, "load_average_at_start": load_average(),
                           "adapt_to_load": dem.simulation.ADAPT_TO_LOAD},
               "quick": q, "machine_limit": MACHINE_LIMIT}
    if args.loaded_only:                       # add the loaded case to the stored JSON
        results = json.loads((out / f"{stem}.json").read_text())
        bases = (settled(dem.Scene.preset("table_2_3")), settled(dem.Scene.preset("table_3_1")))
        # interleaved in time: the machine's own load, the explicit busy loops, again
        results["loaded_ambient"] = loaded_case(q, bases, busy_processes=0)
        results["loaded"] = loaded_case(q, bases)
        results["parts_runs"] = later_runs(results) + [{"parts": ["loaded"], "machine": {
            "load_average_at_start": results["loaded_ambient"]["load_average_at_start"]}}]
        results.pop("parts_run", None)
        kept = results.get("kept_from_previous_run", {})
        kept["keys"] = [k for k in kept.get("keys", []) if k != "loaded"]
        (out / f"{stem}.json").write_text(json.dumps(results, indent=2, default=float))
        for key in ("loaded_ambient", "loaded"):
            print(key, json.dumps({k: v for k, v in results[key].items() if k != "runs"},
                                  indent=1))
        plot(results, stem)
        return
    parts = [x.strip() for x in args.parts.split(",") if x.strip()]
    unknown = sorted(set(parts) - set(PARTS))
    if unknown:
        raise SystemExit(f"--parts: unknown section(s) {unknown}; choose from {list(PARTS)}")
    if args.no_loaded and "loaded" in parts:
        parts.remove("loaded")
    results["parts"] = parts
    if "compile" in parts:
        # the cold compile takes minutes on a busy machine: --quick measures the cached load
        results["compile"] = engine.compile_time(cold=not q or args.compile)
    base23 = settled(dem.Scene.preset("table_2_3"))
    base31 = settled(dem.Scene.preset("table_3_1"))
    reps = 2 if q else 3
    beds = pd.DataFrame()
    if "beds" in parts:
        beds = pd.DataFrame(
            bed_throughput("Table 2.3\nN = 1000", base23, 1, 2000 if q else 20000, reps)
            + bed_throughput("Table 3.1\nN = 2000", base31, 1, 1000 if q else 10000, reps)
            + bed_throughput("10 x Table 3.1\nN = 20000", base31, 10, 200 if q else 2000, reps))
        results["beds"] = beds.to_dict(orient="records")
        ratios, table = bed_table(beds, MACHINE_LIMIT["ns_per_particle_step_one_core"])
        results.update(ratios)
        # the per-bed ratios (against the faster LAMMPS style first) as a table
        table.to_csv(out / f"{stem}_beds.csv", index=False)
    results["machine"]["threading_layer"] = numba.threading_layer()
    if "loaded" in parts:
        results["loaded"] = loaded_case(q, (base23, base31))
    if "full_run" in parts:
        results["table_2_3_run"] = engine.full_run(base23, 2.0 if q else 60.0)
    if "sweep" in parts:
        results["sweep_2_runs"] = engine.sweep_throughput(2.0 if q else 20.0)
    sc_df = pd.DataFrame()
    if "scaling" in parts:
        sc_df = engine.scaling(base23, SCALING_SIZES[q], 200 if q else 2000)
        results["scaling"] = sc_df.to_dict(orient="records")
    if "frictionless" in parts:
        results["frictionless"] = [engine.frictionless_gain(p, 500 if q else 5000)
                                   for p in ("table_6_1", "table_7_1")]
    if "restitution" in parts:
        results["restitution_vs_dt"] = engine.restitution_vs_dt().to_dict(orient="records")
    results["machine"]["load_average_at_end"] = load_average()
    stored = out / f"{stem}.json"
    if set(parts) != set(PARTS) and stored.exists():
        # a --parts run keeps the stored sections it did not measure, and says so
        old = json.loads(stored.read_text())
        kept = [k for k in old if k not in results and not k.startswith("ratios_")
                and k not in ("kept_from_previous_run",)]
        if "beds" not in parts:
            kept += [k for k in old if k.startswith("ratios_")]
        # the stored run's machine and parts stay (listed as kept); this run's joins parts_runs
        results["parts_runs"] = later_runs(old) + [
            {"parts": results.pop("parts"), "machine": results.pop("machine")}]
        kept = [k for k in kept if k not in ("parts_run", "parts_runs")] + ["machine", "parts"]
        merged = {k: results.get(k, old[k]) for k in old if k in results or k in kept}
        results = merged | {k: v for k, v in results.items() if k not in merged}
        if kept:
            results["kept_from_previous_run"] = {
                "keys": kept, "note": "not measured by this --parts run: copied from the "
                "previous bench_dem.json (its own run, an engine no newer)"}
    results = add_targets(results, q)
    (out / f"{stem}.json").write_text(json.dumps(results, indent=2, default=float))
    if len(sc_df):
        sc_df.to_csv(out / f"{stem}.csv", index=False)
    print(json.dumps({k: v for k, v in results.items()
                      if k not in ("scaling", "restitution_vs_dt", "beds", "loaded")}, indent=1,
                     default=float))
    if "loaded" in results:
        print(json.dumps({k: v for k, v in results["loaded"].items() if k != "runs"}, indent=1))
    print(beds.to_string())
    print(sc_df.to_string())
    if "beds" in results:
        plot(results, stem)


if __name__ == "__main__":
    main()
