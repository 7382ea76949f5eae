"""One-off migration (issue 26) of the runs of fig_dem_waves.py and fig_dem_kinks.py
from before the studies into the studies' stores.

The runs of ``data/dem_waves_sweep.parquet``
(the sweep table of fig_dem_waves.py before the studies: one JSON record per
run, keyed by preset, W/d, h0/d, Gamma, seed, f, cycles) into the stores of
:class:`dem.studies.PhaseMap` and :class:`dem.studies.StandingWaves`
(``data/waves/phase_map``, ``data/waves/standing_waves``), under the point keys
the studies of fig_dem_waves.py's plans plan, so that they read the runs back
instead of running them.

Each record gets the rules added after it ran
(:func:`dem.studies.waves.recalibrate_record`, as the old script applied at
every summary) and becomes a table row by :func:`dem.studies.waves.record_row`.
The series of those runs were never kept (git-ignored ``out/waves/``).

The runs of ``fig_dem_kinks.json`` and ``fig_dem_kinks_walls.json`` (the old
script kept no store: its JSON holds every number of a run) into the store of
:class:`dem.studies.Kinks` (``data/kinks``), one table row per run
(``particle_steps`` unknown: None; no series, so figs 7.5-7.7 need a rerun).

Run once: ``python figures/data/migrate_stores.py`` (seconds; rewrites the three stores).
"""
from __future__ import annotations

import json
import os
import pathlib
import sys

import pandas as pd

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1]))      # figures/
import fig_dem_kinks as kfig  # noqa: E402
import fig_dem_waves as fig  # noqa: E402

import dem  # noqa: E402
from dem.io.sweep import point_key  # noqa: E402
from dem.studies.waves import recalibrate_record, record_row  # noqa: E402

LEGACY = "data/dem_waves_sweep.parquet"
PHASE_MAP_COLUMNS = ("mean_flight", "median_flight", "n_flights", "surface_shape",
                     "surface_wavelength_d", "n_kinks", "engine_flags", "particle_steps",
                     "seconds")


def legacy_point(block: dict, p: dict) -> dict:
    """The old script's point of a study point (its _points)."""
    out = dict(preset=block["preset"], W_d=block["W_d"], h0_d=block["h0_d"], gamma=p["gamma"],
               seed=p["seed"], cycles=block["cycles"], transient=block["transient"],
               frequency=p.get("frequency"))
    out.update(block.get("overrides", {}))
    return out


def outputs(kind: str, rec: dict) -> dict:
    d = rec.get("d_mean") or dem.Scene.preset(rec["preset"]).d_mean
    rec = recalibrate_record(rec, d)
    flat = record_row({"flags": {k: rec[k] for k in dem.waves.PHENOMENA},
                       **{k: rec[k] for k in ("evidence", "flight_times", "peaks", "surface",
                                              "kinks_found")}})
    flat.update(engine_flags="; ".join(rec["flags_engine"]), particle_steps=rec["particle_steps"],
                seconds=rec["seconds"])
    if kind == "phase_map":
        keep = [*dem.waves.PHENOMENA, *PHASE_MAP_COLUMNS]
        return {k: v for k, v in flat.items() if k in keep or k.startswith("ev_")}
    flat.update(convection_error=rec.get("convection_error"), n_particles=rec["n_particles"],
                d_mean=d, mu_pp=rec.get("mu_pp"), ks_ratio_pp=rec.get("ks_ratio_pp"))
    return flat


def main() -> None:
    os.chdir(fig.HERE)
    old = pd.read_parquet(LEGACY)
    old = old[old["error"].isna()].drop_duplicates("point_key", keep="last")
    by_key = {k: (r, t, v) for k, r, t, v in zip(old["point_key"], old["result"],
                                                 old["threads"], old["code_version"])}
    rows: dict = {kind: {} for kind in fig.STORES}
    for plan_name in ("full", "three_seed", "one_seed"):        # full's order first
        for block in fig.PLANS[plan_name].values():
            kind = block["kind"]
            for p in fig.study_of(block).plan(fig.STORES[kind]).points:
                found = by_key.get(point_key(legacy_point(block, p)))
                if found is None:
                    continue
                rec, threads, version = found
                rows[kind][point_key(p)] = {**p, **outputs(kind, json.loads(rec)), "error": None,
                                            "point_key": point_key(p), "threads": threads,
                                            "code_version": version}
    for kind, store in fig.STORES.items():
        folder = dem.studies.base.run_store(store)
        pd.DataFrame(list(rows[kind].values())).to_parquet(folder / "runs.parquet", index=False)
        print(f"{store}: {len(rows[kind])} runs")
    print(f"of {len(by_key)} in {LEGACY}")
    kink_rows: dict = {}
    for name in ("fig_dem_kinks.json", "fig_dem_kinks_walls.json"):
        old = json.loads(pathlib.Path(name).read_text())
        walls = old.get("wall_mu")
        for r in old["runs"]:
            study = kfig.study_of(old["params"], [r["gamma"]], [r["seed"]], walls)
            p = study.plan(kfig.STORE).points[0]
            kink_rows[point_key(p)] = {**p, **kink_outputs(r), "error": None,
                                       "point_key": point_key(p), "threads": None,
                                       "code_version": None}
    folder = dem.studies.base.run_store(kfig.STORE)
    pd.DataFrame(list(kink_rows.values())).to_parquet(folder / "runs.parquet", index=False)
    print(f"{kfig.STORE}: {len(kink_rows)} runs")


def kink_outputs(r: dict) -> dict:
    """A run of the old fig_dem_kinks JSON as a row of dem.studies.Kinks's table."""
    return {"n_kinks": r["n_kinks"], "positions_over_d": json.dumps(r["positions_over_d"]),
            "spacing_over_d": r["spacing_over_d"], "h0_over_l": r["h0_over_l"],
            "experiments_h0_over_l": r["experiments_h0_over_l"],
            "douady_h0_over_l": r["douady_h0_over_l"], "period_two_bins": r["period_two_bins"],
            "kink_flow": json.dumps(r["kink_flow"]),
            "phase0_swap_correlation": r["phase0_swap_correlation"],
            "walls": json.dumps(r["walls"]) if "walls" in r else None,
            "n_particles": r["n_particles"], "mu_pw": r.get("wall_mu"),
            "engine_flags": json.dumps(r["flags"]), "particle_steps": None,
            "seconds": r["seconds"]}


if __name__ == "__main__":
    main()
