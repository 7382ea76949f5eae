"""The vibrated hopper's discharge at three frequencies and with Table 8.1's
printed dashpot (thesis figs 8.2 and 8.6, Table 8.1; issue 30, ch. 8), drawn
from ``dem.studies.HopperDischarge``.

* Frequencies: D/D0 of the reduced bed of ``fig_dem_hopper.py`` (W_e = 6 d,
  200 discs, springs for a 5 % overlap) at f = 10, 20 and 30 Hz, 3 seeds,
  against Gamma and against a w / sqrt(g d), and how well the three
  frequencies collapse against each
  (:func:`dem.analysis.discharge.frequency_collapse`): the thesis's claim (figs
  8.2, 8.6) is that D/D0 follows the vibration velocity and does not collapse
  against Gamma. The 20 Hz runs are those of ``fig_dem_hopper.py`` (one store).
* Printed: the same 200-disc bed with Table 8.1's own springs (1 % overlap),
  once with the formulas' dashpot (e_pp = 0.8) and once with the printed
  nu_pp = 8.337e-2 (10x the formula, e_pp = 0.043), at 20 Hz, Gamma 0.4, 2, 3.5,
  seeds 0-2 (``PRINTED_*``: reduced for cost), beside the
  thesis's simulated D/D0 (a monotonic fall with a w / sqrt(g d), no rise at
  low velocity) and fig 8.2's experimental marks.

* ``--table``: the frequencies on Table 8.1's own bed (W_e = 10 d, N = 5000,
  1 % overlap; the Gammas and seeds of ``fig_dem_hopper.py --table``, whose
  20 Hz runs it reads back from ``figures/data/hopper/table/discharge``),
  written to ``fig_dem_hopper_freq_table.*``; ``--frequencies`` and
  ``--gammas`` run part of it, ``--collect`` draws what the store holds.

Writes ``fig_dem_hopper_freq.json``/``.csv``/``.png`` and
``fig_dem_hopper_printed.json``/``.csv``. The runs are kept in the committed
store ``figures/data/hopper/`` (``discharge/`` and ``discharge_t81/``), so a
rerun reads them back; ``--estimate`` prints the cost and stops.
Run with ``make figures-hopper-freq``.
"""
from __future__ import annotations

import argparse
import pathlib

import pandas as pd

import _common
from _common import plt, save, write_json

import dem

import fig_dem_hopper as base

HERE = pathlib.Path(__file__).resolve().parent
STORE = HERE / "data" / "hopper"
FREQUENCIES = [10.0, 20.0, 30.0]
# the FULL mode's Gammas and two between them (a denser velocity overlap across frequencies)
GAMMAS = sorted(base.FULL["gammas"] + [1.0, 1.6])
# the printed-dashpot comparison: fewer Gammas and seeds (its springs make each run ~5x
# dearer, and the machine was shared)
PRINTED_GAMMAS = [0.4, 2.0, 3.5]
PRINTED_SEEDS = [0, 1, 2]


def frequency_study(p: dict | None = None, gammas=None,
                    frequencies=None) -> dem.studies.HopperDischarge:
    """Mode ``p``'s bed and cycles (default the FULL mode, at ``GAMMAS``) at 10,
    20 and 30 Hz (no Beverloo widths)."""
    p = base.FULL if p is None else p
    scene = dem.Scene.preset("table_8_1", width_d=p["we_d"], n_particles=p["n"],
                             settle_time=0.15, overlap=p["overlap"])
    return dem.studies.HopperDischarge(
        scene, gammas=gammas or (GAMMAS if p is base.FULL else p["gammas"]),
        frequencies=frequencies or FREQUENCIES, seeds=p["seeds"], cycles=p["cycles"],
        transient=p["transient"], fit_gamma=2.0, bins=p["bins"])


def constants_study(printed: bool) -> dem.studies.HopperDischarge:
    """The same bed with Table 8.1's own springs (overlap 0.01) at 20 Hz: the
    formulas' dashpot or the printed one (``printed``)."""
    p = base.FULL
    scene = dem.Scene.preset("table_8_1", width_d=p["we_d"], n_particles=p["n"],
                             settle_time=0.15, overlap=0.01)
    return dem.studies.HopperDischarge(
        scene, gammas=PRINTED_GAMMAS, seeds=PRINTED_SEEDS, cycles=p["cycles"],
        transient=p["transient"], fit_gamma=2.0, bins=p["bins"], printed=printed)



def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--estimate", action="store_true", help="print the costs and stop")
    ap.add_argument("--only", choices=["frequencies", "printed"], default=None)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--table", action="store_true",
                    help="the frequencies on Table 8.1's own bed (fig_dem_hopper_freq_table.*)")
    ap.add_argument("--frequencies", type=float, nargs="+", default=None,
                    help="with --table: run these frequencies only [Hz]")
    ap.add_argument("--gammas", type=float, nargs="+", default=None,
                    help="with --table: run these Gammas only")
    ap.add_argument("--collect", action="store_true",
                    help="with --table: draw the runs the store holds, run nothing")
    args = ap.parse_args(argv)
    if args.table:
        return table_main(args)
    if args.frequencies or args.gammas or args.collect:
        ap.error("--frequencies, --gammas and --collect go with --table")
    jobs = []
    if args.only != "printed":
        jobs.append(("frequencies", frequency_study(), STORE / "discharge"))
    if args.only != "frequencies":
        jobs += [(f"printed={pr}", constants_study(pr), STORE / "discharge_t81")
                 for pr in (False, True)]
    for name, study, _ in jobs:
        print(f"{name}: {study.estimate(workers=args.workers)}", flush=True)
    if args.estimate:
        return
    results = {name: study.run(store, workers=args.workers, threads=1)
               for name, study, store in jobs}
    outputs(results)


def table_main(args) -> None:
    """``--table``: Table 8.1's bed at 10, 20 and 30 Hz (its 20 Hz runs shared
    with ``fig_dem_hopper.py --table``)."""
    store = STORE / "table" / "discharge"
    study = frequency_study(base.TABLE, args.gammas, args.frequencies)
    if args.collect:
        frequency_outputs(frequency_study(base.TABLE).collect(store), base.TABLE, "_table")
        return
    print(f"Table 8.1 bed: {study.estimate(workers=args.workers, store=store)}", flush=True)
    if not args.estimate:
        study.run(store, workers=args.workers, threads=1)
        frequency_outputs(frequency_study(base.TABLE).collect(store), base.TABLE, "_table")


def frequency_outputs(result, p: dict | None = None, suffix: str = "") -> None:
    """D/D0 against Gamma and a w / sqrt(g d) at 10, 20, 30 Hz and the collapse
    (mode ``p``'s bed, default the FULL mode's; file names end in ``suffix``,
    "" or "_table")."""
    p = base.FULL if p is None else p
    # without the model's wall time (model_seconds): a rerun then writes the same files
    table, seeds = (result.by_frequency(m).drop(columns="model_seconds", errors="ignore")
                    for m in ("ratios", "seeds_table"))
    collapse = result.frequency_collapse()
    fig, axs = plt.subplots(1, 2, figsize=(10, 4))
    dem.plot.plot_discharge_frequencies(table, "velocity", axs[0])
    dem.plot.plot_discharge_frequencies(table, "gamma", axs[1])
    c = collapse["all"]
    for ax, v, fig_no in ((axs[0], "velocity", "8.2"), (axs[1], "gamma", "8.6")):
        err = c[v]["spread_error"]
        ax.set_title(f"fig {fig_no}: spread across f {c[v]['spread']:.3f}"
                     + (f" $\\pm$ {err:.3f}" if err is not None else "")
                     + f" over {c[v]['low']:.2g}-{c[v]['high']:.2g}", fontsize=9)
    fig.tight_layout()
    if suffix:
        save(fig, "fig_dem_hopper_freq_table.png")
    else:
        save(fig, "fig_dem_hopper_freq.png")
    out = _common.output_dir()
    table.to_csv(out / f"fig_dem_hopper_freq{suffix}.csv", index=False)
    summary = result.summary()
    write_json(out / f"fig_dem_hopper_freq{suffix}.json", dict(
        params=result.params, gammas=result.params["gammas"], frequencies=result.frequencies(),
        scene=dict(preset="table_8_1", exit_width_d=p["we_d"],
                   n_particles=p["n"], overlap=p["overlap"]),
        table=table.to_dict(orient="list"), seeds_table=seeds.to_dict(orient="list"),
        collapse=collapse,
        d0={k: {x: v[x] for x in ("rate", "error", "seed_scatter")}
            for k, v in ((k, r["d0"]) for k, r in summary["by_frequency"].items())},
        trend={k: r["trend"] for k, r in summary["by_frequency"].items()},
        thesis_fig_8_2={k: r["thesis_fig_8_2"] for k, r in summary["by_frequency"].items()},
        thesis_claim="D/D0 follows a w / sqrt(g d) (fig 8.2); the data do not collapse "
                     "against Gamma (fig 8.6)"))


def printed_outputs(formulas, printed) -> None:
    """The 200-disc bed with Table 8.1's springs: the formulas' dashpot beside the printed."""
    out, recs, tables = _common.output_dir(), {}, []
    for name, res in (("formulas", formulas), ("printed", printed)):
        s = res.summary()["by_frequency"]["20"]
        t = res.ratios().drop(columns="model_seconds", errors="ignore")
        low = t.iloc[0]
        recs[name] = dict(d0=res.d0(), table=t.to_dict(orient="list"), trend=s["trend"],
                          thesis_fig_8_2=s["thesis_fig_8_2"], model_fit=s["model_fit"],
                          low_velocity_rise_in_errors=float((low["ratio"] - 1.0) / low["error"]),
                          restitution_pp=dem.studies.hopper.pair_restitution(
                              dem.Scene.from_toml_text(res.table["scene"].iloc[0])),
                          seconds=float(res.table["total_seconds"].sum()))
        tables.append(t.assign(constants=name))
    pd.concat(tables).to_csv(out / "fig_dem_hopper_printed.csv", index=False)
    write_json(out / "fig_dem_hopper_printed.json", dict(
        scene=dict(preset="table_8_1", exit_width_d=base.FULL["we_d"],
                   n_particles=base.FULL["n"], overlap=0.01, frequency=20.0),
        gammas=PRINTED_GAMMAS, seeds=PRINTED_SEEDS, params=formulas.params, runs=recs,
        thesis_simulation=dem.studies.hopper.THESIS_SIMULATION))


def outputs(results: dict) -> None:
    if "frequencies" in results:
        frequency_outputs(results["frequencies"])
    if "printed=True" in results:
        printed_outputs(results["printed=False"], results["printed=True"])


if __name__ == "__main__":
    main()
