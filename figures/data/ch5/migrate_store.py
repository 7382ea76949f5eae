"""One-off migration (issue 26) of the committed chapter-5 runs from the packed
store of the old ``figures/ch5_sweep.py`` (``full/runs.parquet`` keyed by its
17-parameter points, and one netCDF per study: ``fig_5_1.nc``, ``fig_5_3.nc``,
``fig_5_4.nc``, ``forces.nc``) to the store of :class:`dem.studies.Convection`
(``full/runs.parquet`` keyed by the study's points, and ``full/series/<key>.nc``
per run with fields).

Nothing is recomputed: every old row keeps its scalars (renamed columns: spc ->
samples_per_cycle, start -> transient, block -> block_cycles; mode dropped;
the old per-run file names of figures/out/ dropped), takes the point of the
study that plans it, and its packed parts are copied as they were stored
(float32 fields stay float32). Run once from figures/::

    cd figures && ../.venv/bin/python data/ch5/migrate_store.py
"""
from __future__ import annotations

import json
import math
import pathlib
import sys

import pandas as pd
import xarray as xr

HERE = pathlib.Path(__file__).resolve().parents[2]          # figures/
sys.path.insert(0, str(HERE))
import ch5_sweep as cs  # noqa: E402
from dem.io.sweep import point_key  # noqa: E402
from dem.studies.convection import write_run_series  # noqa: E402

OLD_PACKED = {"fig_5_1": ("ltv", "surface", "snapshot"), "fig_5_3": ("ltv", "surface", "snapshot"),
              "fig_5_4": ("ltv", "blocks", "surface"), "forces": ("ltv", "forces", "phase")}
RENAME = {"spc": "samples_per_cycle", "start": "transient", "block": "block_cycles"}
DROP = ("mode", "ltv_file", "blocks_file", "surface_file", "snapshot_file", "scene_file",
        "probes_file", "forces_file", "phase_file", "settle")


def old_parts(folder: pathlib.Path) -> dict:
    """``{old point_key: {part: Dataset}}`` as stored (no dtype change)."""
    out: dict = {}
    for study, parts in OLD_PACKED.items():
        path = folder / f"{study}.nc"
        if not path.exists():
            continue
        pk = xr.load_dataset(path, engine="scipy")
        k = 0
        while f"p{k}__point_key" in pk.attrs:
            key = pk.attrs[f"p{k}__point_key"]
            for part in parts:
                pre = f"p{k}__{part}__"
                if pre + "attrs" not in pk.attrs:
                    continue
                names = [v for v in pk.variables if str(v).startswith(pre)]
                ds = pk[[v for v in names if v in pk.data_vars]]
                ds = ds.rename({n: str(n)[len(pre):] for n in set(ds.variables) | set(ds.dims)})
                ds.attrs = json.loads(pk.attrs[pre + "attrs"])
                out.setdefault(key, {})[part] = ds
            k += 1
    return out


def old_match(row, p: dict, scene_name: str) -> bool:
    """Does the old row hold the run of the new point ``p``?"""
    same = (row["preset"] == scene_name and row["lateral"] == p["lateral"]
            and row["record"] == p["record"])
    for old, new in (("width_d", "width_d"), ("h0_d", "h0_d"), ("gamma", "gamma"),
                     ("gamma_h", "gamma_h"), ("frequency", "frequency"), ("mu_pw", "mu_pw"),
                     ("e", "e"), ("seed", "seed"), ("cycles", "cycles"), ("start", "transient"),
                     ("block", "block_cycles"), ("spc", "samples_per_cycle")):
        same = same and math.isclose(float(row[old]), float(p[new]), rel_tol=1e-12)
    return same and math.isclose(float(row["settle"]), 0.3)


def main():
    store = cs.store("full")                   # chdir to figures/
    folder = pathlib.Path(store)
    old = pd.read_parquet(folder / "runs.parquet")
    if "transient" in old:
        raise SystemExit(f"{folder / 'runs.parquet'} is already migrated")
    parts = old_parts(folder)
    (folder / "series").mkdir(exist_ok=True)
    rows, used = {}, set()
    for plans in cs.studies("full").values():
        for study in plans:
            for p in study.points(store):
                hit = [i for i, r in old.iterrows() if old_match(r, p, study.scene.name)]
                if not hit:
                    continue
                assert len(hit) == 1, (p, hit)
                r = old.loc[hit[0]].to_dict()
                key = point_key(p)
                new = {**{RENAME.get(k, k): v for k, v in r.items() if k not in DROP}, **p,
                       "point_key": key}
                if r["point_key"] in parts:
                    write_run_series(p["series"], parts[r["point_key"]])
                    new["series_written"] = True
                rows[key] = new
                used.add(hit[0])
    missing = set(old.index) - used
    if missing:
        raise SystemExit(f"old rows without a study point: {sorted(missing)}")
    order = [rows[k] for k in dict.fromkeys(
        point_key(p) for pl in cs.studies("full").values() for s in pl for p in s.points(store))
        if k in rows]
    # the old file's row order (the committed meta sums over it)
    by_old = {r["point_key"]: r for r in order}
    keys_in_old_order = []
    for _, r in old.iterrows():
        for k, n in by_old.items():
            if n["run_seconds"] == r["run_seconds"] and n["particle_steps"] == r["particle_steps"]:
                keys_in_old_order.append(k)
                break
    pd.DataFrame([by_old[k] for k in keys_in_old_order]).to_parquet(folder / "runs.parquet",
                                                                    index=False)
    for study in OLD_PACKED:
        (folder / f"{study}.nc").unlink(missing_ok=True)
    print(f"migrated {len(rows)} runs, {sum(bool(r.get('series_written')) for r in rows.values())}"
          " with series")


if __name__ == "__main__":
    main()
