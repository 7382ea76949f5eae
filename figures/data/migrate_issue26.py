"""One-off migration (issue 26) of two sets of committed runs into the studies' stores.

1. **The kinks of the fig 3.8 runs.** The phase-map store ``data/waves/phase_map``
   was migrated from the old sweep table of fig_dem_waves.py
   (``data/dem_waves_sweep.parquet``, removed in commit 4439358) with the number
   of kinks only; fig_dem_waves_three_seed.json lists each run's kinks (positions,
   spacing, period-2 bins). This adds those columns (:data:`KINK_COLUMNS`) to every
   row from the same run's record in that table, read from git (``LEGACY_WAVES``),
   checking that its number of kinks is the row's. The series of those runs were
   never kept, so the record is the only source.
2. **The deep-bed flight sweeps** of dem_deep_sweep.py (``data/deep_h<h0>[_w<W>].parquet``,
   written by :func:`dem.compare` at commit b4151c3, code versions f9413bc/cae2d67)
   into the store of :class:`dem.studies.FlightsAgainstMap` (``data/deep_f9413bc``;
   ``data/deep`` was rerun on 2026-12-25). Their
   points lack the detection keys, added with the values those runs used: at both
   code versions ``_flight_point`` passed none, so ``measure_flights``'s defaults
   ``threshold = 0.02`` bed weights and ``min_flight = 0.05`` T applied (the study's
   defaults). The per-run flight statistics of newer runs (``mean_flight``,
   ``median_flight``, ``flight_std``, ``n_flights``) are derived from the stored
   ``all_flights`` as :func:`dem.compare` computes them; the take-off times
   (``all_takeoffs``) and ``flights_per_repeat`` were not recorded and stay absent.

Run once from a git clone: ``python figures/data/migrate_issue26.py`` (seconds); a
rerun writes the same two tables.
"""
from __future__ import annotations

import io
import json
import pathlib
import subprocess
import sys

import numpy as np
import pandas as pd

FIGURES = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(FIGURES))
import fig_dem_waves as fig  # noqa: E402

import dem  # noqa: E402
from dem.analysis.compare import _flight_stats  # noqa: E402
from dem.analysis.kinks import KINK_COLUMNS, kink_columns  # noqa: E402
from dem.io.sweep import point_key  # noqa: E402

LEGACY_WAVES = ("4439358^", "figures/data/dem_waves_sweep.parquet")
LEGACY_DEEP = "b4151c3"
DEEP = {"deep_h20": (20, 40), "deep_h10": (10, 40), "deep_h40": (40, 40),
        "deep_h20_w100": (20, 100)}          # dem_deep_sweep.py's order of runs
DETECTION = {"threshold": 0.02, "min_flight": 0.05}


def from_git(rev: str, path: str) -> pd.DataFrame:
    blob = subprocess.run(["git", "show", f"{rev}:{path}"], cwd=FIGURES, check=True,
                          capture_output=True).stdout
    return pd.read_parquet(io.BytesIO(blob))


def legacy_key(row: dict) -> str:
    """The old sweep table's point key of a phase-map store row."""
    sc = dem.Scene.from_toml_text(row["scene"])
    w = round(sc.width / sc.d_mean, 6)
    return point_key(dict(preset=sc.name, W_d=w, h0_d=round(sc.n_particles / w, 6),
                          gamma=row["gamma"], seed=row["seed"], cycles=row["cycles"],
                          transient=row["transient"]))


def waves_kinks() -> None:
    old = from_git(*LEGACY_WAVES)
    old = old[old["error"].isna()].drop_duplicates("point_key", keep="last")
    found = {k: json.loads(r)["kinks_found"] for k, r in zip(old["point_key"], old["result"])}
    path = FIGURES / fig.STORES["phase_map"] / "runs.parquet"
    t = pd.read_parquet(path)
    cols = []
    for row in t.to_dict(orient="records"):
        c = kink_columns(found[legacy_key(row)])
        if c["n_kinks"] != row["n_kinks"]:
            raise SystemExit(f"gamma {row['gamma']}, seed {row['seed']}: {c['n_kinks']} kinks "
                             f"in the old record, {row['n_kinks']} in the store")
        cols.append(c)
    new = pd.DataFrame(cols, index=t.index)
    for c in KINK_COLUMNS[1:]:
        t[c] = new[c]
    t.to_parquet(path, index=False)
    print(f"{path.relative_to(FIGURES)}: kinks of {len(t)} runs, "
          f"{int((t['n_kinks'] > 0).sum())} with kinks")


def deep_store() -> None:
    names = ["scene", "gamma", "seed", "cycles", "transient_cycles", "samples_per_cycle",
             *DETECTION]
    parts = []
    for stem in DEEP:
        t = from_git(LEGACY_DEEP, f"figures/data/{stem}.parquet")
        for k, v in DETECTION.items():
            t.insert(t.columns.get_loc("samples_per_cycle") + 1 + list(DETECTION).index(k), k, v)
        stats = pd.DataFrame([_flight_stats(np.asarray(f, float)) for f in t["all_flights"]],
                             index=t.index)
        at = t.columns.get_loc("flight_2") + 1
        for i, c in enumerate(stats):
            t.insert(at + i, c, stats[c])
        t["point_key"] = [point_key({c: r[c] for c in names}) for r in
                          t[names].astype(object).to_dict(orient="records")]
        parts.append(t)
    out = pd.concat(parts, ignore_index=True)
    # data/deep holds the rerun of 2026-12-25; the migrated runs live beside it
    folder = dem.studies.base.run_store(FIGURES / "data" / "deep_f9413bc")
    out.to_parquet(folder / "runs.parquet", index=False)
    print(f"data/deep_f9413bc/runs.parquet: {len(out)} runs of {len(DEEP)} beds")


if __name__ == "__main__":
    waves_kinks()
    deep_store()
