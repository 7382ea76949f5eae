"""Small scenes shared by the tests (jax-md's ``test_util``, HOOMD's factories).

Each is a thesis preset shrunk to run in a second or two; tests pass keyword
overrides for what they need. ``conftest.py`` also offers them as fixtures
(``scene_factory``, ``simulation_factory``).
"""
from __future__ import annotations

import dem


def shallow_bed(**kw) -> dem.Scene:
    """Table 4.1's laws, 30 discs in a box 10 mm wide (about 10 d), brief settling."""
    base = dict(n_particles=30, width=10e-3, settle_time=0.02)
    base.update(kw)
    return dem.Scene.preset("table_4_1", **base)


def deep_bed(preset: str = "table_2_3", **kw) -> dem.Scene:
    """A preset's laws with 300 discs (Table 2.3: 20 mm wide), brief settling."""
    base: dict = dict(n_particles=300, settle_time=0.02)
    if preset == "table_2_3":
        base["width"] = 0.02
    base.update(kw)
    return dem.Scene.preset(preset, **base)


def hopper_bed(**kw) -> dem.Scene:
    """Table 8.1's open wedge hopper with W_e = 4 d, 40 discs, contacts softened to a
    5 % overlap (dt 5x the table's) so that a discharge takes seconds."""
    base = dict(n_particles=40, width=4e-3, overlap=0.05, settle_time=0.0)
    base.update(kw)
    return dem.Scene.preset("table_8_1", **base)


def lone_discs(n: int = 1, radius: float = 5e-4, **kw) -> dem.Scene:
    """``n`` monodisperse frictionless discs, no gravity, no drive, no settling."""
    base = dict(n_particles=n, d_min=2 * radius, d_max=2 * radius, width=0.05, lateral="walls",
                gravity=0.0, gamma=0.0, init_speed=0.0, settle_time=0.0, mu_pp=0.0, mu_pw=0.0)
    base.update(kw)
    return dem.Scene(**base).validate()


def simulation(scene: dem.Scene | None = None, **kw) -> dem.Simulation:
    """A one-thread simulation of ``scene`` (default :func:`shallow_bed`), 10 samples a cycle."""
    base = dict(samples_per_cycle=10, threads=1)
    base.update(kw)
    return dem.Simulation(shallow_bed() if scene is None else scene, **base)


# ---------------------------------------------------------------- what every study's tests check
def study_refuses(make, scene, base: dict, kw: dict, match: str, error=ValueError) -> None:
    """``make(scene, **base, **kw)`` raises ``error`` whose message matches ``match``
    (a study's bad-input rows: ``base`` valid, ``kw`` the one bad setting)."""
    import pytest
    with pytest.raises(error, match=match):
        make(scene, **{**base, **kw})


def run_once(study, store):
    """``(study, store, result)``: ``study`` run on ``store`` (one worker, one
    thread, no progress bar), what a study's finished fixture returns."""
    return study, store, study.run(store, workers=1, threads=1, progress=False)


def ok_table(result, runs: int):
    """The table of a study's ``result``, checked: ``runs`` rows, none failed."""
    t = result.table
    assert len(t) == runs and t["error"].isna().all(), t.get("error")
    return t


def reruns_nothing(done, *, whole_table: bool = False):
    """A finished fixture ``(study, store, result)``'s study run again on its
    store runs nothing: the stored timings come back (``whole_table``: the
    whole table). Returns the second result."""
    import pandas as pd
    study, store, result = done
    again = study.run(store, workers=1, threads=1, progress=False)
    if whole_table:
        pd.testing.assert_frame_equal(again.table, result.table)
    else:
        pd.testing.assert_series_equal(again.table["seconds"], result.table["seconds"])
    return again


def resumes_and_saves(done, tmp_path, *, whole_table: bool = False, as_json: bool = False):
    """:func:`reruns_nothing`, and the result saved and loaded back has the
    same summary (``as_json``: compared as JSON). Returns the result."""
    import json
    reruns_nothing(done, whole_table=whole_table)
    result = done[2]
    back = type(result).load(result.save(tmp_path / f"{result.kind}.json"))
    if as_json:
        assert json.dumps(back.summary(), sort_keys=True) == \
            json.dumps(result.summary(), sort_keys=True)
    else:
        assert back.summary() == result.summary()
    return result
