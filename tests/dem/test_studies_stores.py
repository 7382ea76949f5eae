"""The committed stores (figures/data/) are read back by their studies.

A finished run is found again by its point key (:func:`dem.run_sweep`): a
change to how a study builds its plan that changes a point's key or values
(a renamed key, another order of the swept values that changes a value, a
series path that became identity) would orphan the committed runs, and a
figure script would silently run them again. Every row of every committed
store must be a point of the studies the figure scripts build for it.
"""
from __future__ import annotations

import pathlib
import sys

import numpy as np
import pandas as pd
import pytest

FIGURES = pathlib.Path(__file__).resolve().parents[2] / "figures"


@pytest.fixture()
def in_figures(monkeypatch):
    """Run from figures/ (the stores' series paths are relative to it)."""
    monkeypatch.chdir(FIGURES)
    monkeypatch.setattr(sys, "path", [str(FIGURES), *sys.path])
    monkeypatch.setenv("MPLBACKEND", "Agg")


def _studies(store: str) -> list:
    import dem
    if store.startswith("data/waves/"):
        import fig_dem_waves as w
        kind = store.rsplit("/", 1)[1]
        return [w.study_of(b) for plan in w.PLANS.values() for b in plan.values()
                if b["kind"] == kind]
    if store == "data/kinks":
        import fig_dem_kinks as k
        return [k.study_of(k.FULL, [6.5, 7.0, 7.5], [0, 1, 2], walls) for walls in (None, 1.0)]
    if store == "data/ch5/full":
        import ch5_sweep as c
        from dem.studies.convection import store_seeds
        return [s for group in c.studies("full", seeds=store_seeds(store)).values()
                for s in group]
    if store == "data/shallow":               # figures/fig_dem_shallow.py's defaults
        import fig_dem_shallow as s
        scene = dem.Scene.preset("table_4_1")
        return [dem.studies.ShallowBed(scene, gammas=s.GAMMAS, seeds=range(3),
                                       cycles=10.0 * scene.frequency,
                                       transient=5.0 * scene.frequency)]
    if store == "data/shallow_trends":        # figures/fig_dem_shallow_trends.py's defaults
        import fig_dem_shallow_trends as t
        return [dem.studies.ShallowBed(dem.Scene.preset("table_4_1"), gammas=t.GAMMAS,
                                       seeds=range(3), cycles=50, transient=25,
                                       temperature_gammas=(), dilations=(), depths=t.DEPTHS,
                                       friction=t.FRICTION, restitution=t.RESTITUTION)]
    raise AssertionError(store)              # pragma: no cover


STORES = ["data/waves/phase_map", "data/waves/standing_waves", "data/kinks", "data/ch5/full",
          "data/shallow", "data/shallow_trends"]


@pytest.mark.parametrize("store", STORES)
def test_every_committed_run_is_a_point_of_its_studies(in_figures, store):
    from dem.io.sweep import _row_key, point_key
    from dem.studies.base import CONTEXT
    table = pd.read_parquet(pathlib.Path(store) / "runs.parquet")
    assert len(table)
    rows = table.to_dict(orient="records")
    found = np.zeros(len(table), dtype=bool)
    for study in _studies(store):          # each row's key as Study.collect finds it
        points = [{k: v for k, v in p.items() if k not in CONTEXT}
                  for p in study.plan(store).points]
        keys = {point_key(p) for p in points}
        names = sorted({k for p in points for k in p})
        found |= [_row_key(r, names) in keys for r in rows]
    orphans = table.loc[~found, ["gamma", "seed"]]
    assert orphans.empty, f"{len(orphans)} of the {len(table)} runs in {store} are no point " \
                          f"of its studies, e.g. {orphans.head(3).to_dict(orient='records')}"


def test_sized_beds_run_in_the_order_of_the_nested_loops():
    """Kinks: Gamma by Gamma, seed by seed; StandingWaves: seed by seed, then
    Gamma, then frequency (an interrupted sweep leaves whole seeds)."""
    import dem
    bed = dem.Scene.preset("table_6_1", width_d=30, h0_d=5)
    waves = dem.studies.StandingWaves(bed, gammas=[2.0, 3.0], frequencies=[10.0, 15.0],
                                      seeds=(0, 1), cycles=10, transient=2)
    got = [(p["seed"], p["gamma"], p["frequency"]) for p in waves.plan().points]
    assert got == [(s, g, f) for s in (0, 1) for g in (2.0, 3.0) for f in (10.0, 15.0)]
    kinks = dem.studies.Kinks(dem.Scene.preset("table_7_1", width_d=30, h0_d=8),
                              gammas=[6.0, 7.0], seeds=(0, 1), cycles=12, transient=4)
    plan = kinks.plan()
    assert [(p["gamma"], p["seed"]) for p in plan.points] == \
        [(g, s) for g in (6.0, 7.0) for s in (0, 1)]
    assert [(sc.gamma, sc.seed) for sc in plan.scenes] == [(p["gamma"], p["seed"])
                                                           for p in plan.points]
    assert plan.cycles == [12] * 4 and all(p["series"] is None for p in plan.points)
    assert np.isclose(plan.points[0]["width_d"], 30.0)
