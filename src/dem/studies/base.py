"""What every study shares: a plan of runs, its cost, a run store, a result.

A study is a plan of independent runs (one per point: a scene and the swept
values) executed by :func:`dem.run_sweep` on local processes or a dask cluster.
Its store is one folder::

    store/
      runs.parquet      the sweep table (one row per finished run; resumable)
      series/<key>.nc   each run's recorded series (xarray, netCDF), so that
                        thresholds can be applied again without rerunning

A finished run is never rerun: a second call with the same store reads it back.
"""
from __future__ import annotations

import itertools
import json
import math
import os
import pathlib
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from bounceball.validation import check_int, check_real

from ..io.sweep import point_key, run_sweep
from ..scene import Scene

__all__ = ["Plan", "Estimate", "Study", "StudyResult", "Runs", "run_store", "series_path",
           "CONTEXT", "PARTICLE_STEPS_PER_SECOND"]

PARTICLE_STEPS_PER_SECOND = 2.0e7
"""Default rate of one engine thread for cost estimates [particle-steps/s]: below
the committed benchmarks of the thesis's beds on one core (figures/bench_dem.json,
about 3e7), so that an estimate errs long; pass ``rate=`` for your machine."""


def run_store(store) -> pathlib.Path | None:
    """The store folder (created), or None for a study kept in memory."""
    if store is None:
        return None
    if not isinstance(store, (str, pathlib.PurePath)) or not str(store).strip():
        raise TypeError(f"store must be a folder path or None, got {store!r}")
    p = pathlib.Path(store)
    if p.exists() and not p.is_dir():
        raise ValueError(f"store: {str(p)!r} exists and is not a folder")
    (p / "series").mkdir(parents=True, exist_ok=True)
    return p


def run_store_table(store) -> pathlib.Path:
    """The sweep table of the store folder ``store`` (``runs.parquet``; the
    folder is not created)."""
    if not isinstance(store, (str, pathlib.PurePath)) or not str(store).strip():
        raise TypeError(f"store must be a folder path, got {store!r}")
    return pathlib.Path(store) / "runs.parquet"


CONTEXT = ("series", "settled", "start", "out", "folder")
"""Point keys that name files in the store: passed to the workers, but not part
of a run's identity (:func:`dem.run_sweep`'s ``context``), so that a store keeps
its finished runs when it moves (a fresh clone of committed runs)."""


def series_path(store: str | None, point: dict, suffix: str = ".nc") -> str | None:
    """Where a run keeps its series in the store: ``series/<point key hash>.nc``
    (or another ``suffix``: a LAMMPS data file of a bed's state, ``.data``); the
    hash leaves out the :data:`CONTEXT` keys (other files' paths)."""
    if store is None:
        return None
    import hashlib
    ident = {k: v for k, v in point.items() if k not in CONTEXT}
    name = hashlib.sha1(point_key(ident).encode()).hexdigest()[:16]
    return str(pathlib.Path(store) / "series" / f"{name}{suffix}")


@dataclass(frozen=True)
class Estimate:
    """The cost of a plan before it runs: the runs still to do and their
    particle-steps, core time and wall time at ``rate``; ``done`` runs already
    in the store (not counted), ``measured`` when ``rate`` comes from them."""

    runs: int
    particle_steps: float
    core_seconds: float
    wall_seconds: float
    workers: int
    done: int = 0
    rate: float = PARTICLE_STEPS_PER_SECOND
    measured: bool = False

    def __str__(self) -> str:
        text = (f"{self.runs} runs, {self.particle_steps:.3g} particle-steps: about "
                f"{self.core_seconds / 3600:.2g} core-hours, {self.wall_seconds / 60:.3g} min on "
                f"{self.workers} worker(s)")
        if self.done:
            how = "measured on them" if self.measured else "assumed"
            text += (f" ({self.done} more in the store; {self.rate:.3g} particle-steps/s "
                     f"a thread, {how})")
        return text


def store_costs(path, points: list, steps: list) -> tuple[set, float, float]:
    """The points of a plan already finished in the sweep table ``path`` (read,
    nothing created): their indices, and the particle-steps and thread seconds
    of those that record their time (``total_seconds`` or ``wall_seconds``,
    else ``seconds`` or ``run_seconds``, times the row's ``threads``), for
    :meth:`Plan.estimate`."""
    if path is None:
        return set(), 0.0, 0.0
    path = pathlib.Path(path)
    if not path.is_file():
        return set(), 0.0, 0.0
    from ..io.sweep import _row_key
    table = pd.read_parquet(path)
    keys = [point_key({k: v for k, v in p.items() if k not in CONTEXT}) for p in points]
    names = sorted({k for p in points for k in p if k not in CONTEXT})
    # a run's whole time (pour, settle, run) where the study records it
    clock = next((c for c in ("total_seconds", "wall_seconds", "seconds", "run_seconds")
                  if c in table), None)
    timed: dict = {}
    for r in table.to_dict(orient="records"):
        if isinstance(r.get("error"), str) and r["error"]:
            continue
        sec = float(r[clock]) if clock is not None and r.get(clock) is not None else math.nan
        threads = r.get("threads")
        threads = 1 if threads is None or not np.isfinite(float(threads)) else float(threads)
        timed[_row_key(r, names)] = sec * threads
    done = {i for i, k in enumerate(keys) if k in timed}
    ps = sum(steps[i] for i in done if np.isfinite(timed[keys[i]]))
    sec = sum(timed[keys[i]] for i in done if np.isfinite(timed[keys[i]]))
    return done, float(ps), float(sec)


def steps_of(scene: Scene, cycles: float, samples_per_cycle: int) -> int:
    """Time steps of a run of ``cycles`` (the engine's chunking of a cycle into
    ``samples_per_cycle`` samples of whole steps), plus its settling."""
    period = 1.0 / scene.frequency
    per_sample = max(1, math.ceil(period / (scene.time_step() * samples_per_cycle)))
    settle = math.ceil(scene.settle_time / scene.time_step()) if scene.settle_time else 0
    return int(round(cycles * samples_per_cycle)) * per_sample + settle


@dataclass
class Plan:
    """The runs of a study: ``func(**point)`` for every point (see
    :func:`dem.run_sweep`), with the scenes they run (for :meth:`estimate`)."""

    func: Any
    points: list
    scenes: list
    cycles: list
    samples_per_cycle: int
    requires: "Plan | None" = None
    """A plan whose runs must finish first (e.g. the conditioning runs whose end
    states these runs start from); kept in ``store/<requires_table>``."""
    requires_table: str = "requires.parquet"
    rate: float = PARTICLE_STEPS_PER_SECOND
    """Particle-steps per second of one thread on these beds, for
    :meth:`estimate` when no store has measured it (the study's default)."""

    def __len__(self) -> int:
        return len(self.points)

    def estimate(self, *, workers: int | None = None, threads: int = 1,
                 rate: float | None = None, store=None, table=None) -> Estimate:
        """Particle-steps, core-hours and wall time of the plan's runs still to
        do, ``workers`` processes of ``threads`` threads (default the cores).

        ``store``: the runs already finished there are not counted, and the
        thread seconds they took set the rate (particle-steps per second of one
        thread, measured on this machine and these beds), unless ``rate`` is
        given; without either, :attr:`rate` (the study's default). ``table``
        names the sweep table in place of ``store/runs.parquet`` (as :meth:`run`)."""
        import os
        if rate is not None:
            rate = check_real("rate", rate, low=0.0, low_open=True)
        threads = check_int("threads", threads, 1)
        cores = os.cpu_count() or 1
        workers = max(1, cores // threads) if workers is None else check_int("workers", workers, 1)
        steps = [float(sc.n_particles * steps_of(sc, c, self.samples_per_cycle))
                 for sc, c in zip(self.scenes, self.cycles, strict=True)]
        path = table if table is not None else None if store is None else \
            run_store_table(store)
        done, done_ps, done_s = store_costs(path, self.points, steps)
        measured = rate is None and done_ps > 0 and done_s > 0
        if rate is None:
            rate = done_ps / done_s if measured else self.rate
        first = None if self.requires is None else self.requires.estimate(
            workers=workers, threads=threads, rate=rate,
            table=None if store is None else pathlib.Path(store) / self.requires_table)
        per_run = [s / rate for i, s in enumerate(steps) if i not in done]
        core_s = sum(per_run)
        # runs spread over the workers: at least the longest run, at most all of them in turn
        wall = max(max(per_run), core_s / (workers * threads)) if per_run else 0.0
        ps = float(sum(s for i, s in enumerate(steps) if i not in done))
        est = Estimate(len(per_run), ps, core_s, wall, workers, len(done), rate, measured)
        if first is not None:                   # the required runs go first, in turn
            return Estimate(est.runs + first.runs, ps + first.particle_steps,
                            core_s + first.core_seconds, wall + first.wall_seconds, workers,
                            est.done + first.done, rate, measured or first.measured)
        return est

    def run(self, store=None, *, client=None, workers: int | None = None,
            threads: int | None = None, progress: bool | None = None,
            table=None) -> pd.DataFrame:
        """Run the plan (points already in ``store`` are read back, not rerun); the
        required plan first. ``table`` names the sweep table in place of
        ``store/runs.parquet``."""
        folder = run_store(store)
        path = table if table is not None else None if folder is None else \
            folder / "runs.parquet"
        if self.requires is not None:
            first = self.requires.run(None, client=client, workers=workers, threads=threads,
                                      progress=progress, table=None if folder is None else
                                      folder / self.requires_table)
            bad = first[first["error"].notna()] if "error" in first else first.iloc[:0]
            if len(bad):
                raise RuntimeError(f"{len(bad)} of the {len(first)} required runs failed; "
                                   f"the first: {bad['error'].iloc[0]}")
        return run_sweep(self.func, self.points, path, client=client, workers=workers,
                         threads=threads, progress=progress, context=CONTEXT)


class Runs:
    """A plan's runs, collected one by one, as every study's :meth:`Study.plan`
    builds them: :meth:`add` names a point's file in the store and keeps the
    point with its scene and cycles; :meth:`plan` makes the :class:`Plan`.

    Parameters
    ----------
    store : str or path or None
        The store folder (created, :func:`run_store`); None: a plan in memory,
        whose points name no files.

    Attributes
    ----------
    where : str or None
        The store folder as text, for the files a point names
        (:func:`series_path`).
    """

    def __init__(self, store):
        folder = run_store(store)
        self.where = None if folder is None else str(folder)
        self.points: list = []
        self.scenes: list = []
        self.cycles: list = []

    def add(self, point: dict, scene: Scene, cycles: float, *, file: str | None = "series",
            suffix: str = ".nc") -> dict:
        """Keep ``point`` (run on ``scene`` for ``cycles``), with
        ``point[file]`` its file in the store (:func:`series_path` of the point
        so far, ending ``suffix``); ``file=None``: a point without a file.
        Returns the point."""
        if file is not None:
            point[file] = series_path(self.where, point, suffix)
        self.points.append(point)
        self.scenes.append(scene)
        self.cycles.append(cycles)
        return point

    def plan(self, func, samples_per_cycle: int, **kwargs) -> Plan:
        """The :class:`Plan` of ``func`` over the points kept (``kwargs``:
        ``requires``, ``requires_table``)."""
        return Plan(func, self.points, self.scenes, self.cycles, samples_per_cycle, **kwargs)


class Study:
    """What every study's plan shares: the scene and the swept Gammas and seeds
    (checked here), :meth:`estimate`, :meth:`run` and :meth:`params`. A study
    defines ``result`` (its result class), :meth:`plan` (with :class:`Runs`
    and :meth:`grid`) and ``settings``, the names of the attributes that
    :meth:`params` keeps beside the sweep's (or its own :meth:`_params`)."""

    result: type
    settings: tuple = ()

    def _check_sweep(self, scene, gammas, seeds) -> None:
        from bounceball.validation import check_gammas
        if not isinstance(scene, Scene):
            raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")
        if scene.is_hopper:
            raise ValueError("scene must be a bed on a plate, not a hopper (see dem.hopper)")
        self.scene = scene
        self.gammas = [float(g) for g in check_gammas(gammas)]
        if isinstance(seeds, (str, bytes)) or not hasattr(seeds, "__iter__"):
            raise ValueError(f"seeds must be a sequence of integers >= 0, got {seeds!r}")
        self.seeds = [check_int("seeds", s, 0) for s in seeds]
        if not self.seeds:
            raise ValueError("seeds must not be empty")

    def plan(self, store=None) -> "Plan":             # pragma: no cover - every study defines it
        raise NotImplementedError

    def _params(self) -> dict:
        """The study's own settings: its attributes named in ``settings``."""
        return {name: getattr(self, name) for name in self.settings}

    @staticmethod
    def grid(*axes) -> "itertools.product":
        """Every combination of the values of ``axes``, the last varying
        fastest: the nested loops of a plan (``for g, s in
        self.grid(self.gammas, self.seeds)``)."""
        return itertools.product(*axes)

    rate: float = PARTICLE_STEPS_PER_SECOND
    """Particle-steps per second of one thread on this study's beds, the
    estimate's rate when no store has measured it."""

    def estimate(self, *, workers: int | None = None, threads: int = 1,
                 rate: float | None = None, store=None) -> Estimate:
        """The cost of the plan's runs not yet in ``store`` (:meth:`Plan.estimate`:
        at the rate the store's finished runs took, else ``rate``, else the
        study's :attr:`rate`)."""
        plan = self.plan()                      # in memory: the store is only read
        plan.rate = self.rate
        return plan.estimate(workers=workers, threads=threads, rate=rate, store=store)

    def calibration(self, store) -> dict:
        """How the estimate's default rate compares with the runs of this plan
        finished in ``store``: ``runs``, their ``particle_steps`` and
        ``thread_seconds``, the ``rate`` they ran at, the study's
        ``default_rate`` and ``ratio`` (the time they took over the time the
        default rate estimates: above 1, the estimate was short)."""
        plan = self.plan()
        path = run_store_table(store)
        steps = [float(sc.n_particles * steps_of(sc, c, plan.samples_per_cycle))
                 for sc, c in zip(plan.scenes, plan.cycles, strict=True)]
        done, ps, sec = store_costs(path, plan.points, steps)
        if not done or ps <= 0 or sec <= 0:
            raise ValueError(f"store {str(store)!r} holds no timed finished run of this plan")
        return dict(runs=len(done), particle_steps=ps, thread_seconds=sec, rate=ps / sec,
                    default_rate=self.rate, ratio=sec / (ps / self.rate))

    def run(self, store=None, *, client=None, workers: int | None = None,
            threads: int | None = None, progress: bool | None = None) -> "StudyResult":
        """Run every point not yet in ``store`` and return the study's result."""
        table = self.plan(store).run(store, client=client, workers=workers, threads=threads,
                                     progress=progress)
        return self.result(table, self.params())

    def collect(self, store) -> "StudyResult":
        """The result of the runs of this plan already in ``store`` (nothing is
        run): the summary of a study stopped part-way, or re-read later.

        Raises
        ------
        ValueError
            When ``store`` holds no finished run of this plan.
        """
        folder = run_store(store)
        path = folder / "runs.parquet" if folder is not None else None
        if path is None or not path.exists():
            raise ValueError(f"store {str(store)!r} holds no runs (no runs.parquet)")
        from ..io.sweep import _row_key
        table = pd.read_parquet(path)
        plan = self.plan(store).points
        points = {point_key({k: v for k, v in p.items() if k not in CONTEXT}): p for p in plan}
        names = sorted({k for p in plan for k in p if k not in CONTEXT})
        # rows of older tables carry no key: theirs from their parameter columns (as run_sweep)
        table["point_key"] = [_row_key(r, names) for r in table.to_dict(orient="records")]
        table = table[table["point_key"].isin(points)].reset_index(drop=True)
        for c in CONTEXT:                           # the files where this store keeps them
            if c in table:
                table[c] = [points[k].get(c) for k in table["point_key"]]
        if table.empty:
            raise ValueError(f"store {str(store)!r} holds no finished run of this plan")
        return self.result(table, self.params())

    def params(self) -> dict:
        """The study's settings (kept with its result)."""
        return {"scene": self.scene.to_toml(), "scene_name": self.scene.name,
                "gammas": self.gammas, "seeds": self.seeds, **self._params()}


@dataclass(frozen=True, eq=False)
class StudyResult:
    """A study's result: ``table`` (one row per run), the study's ``params``;
    subclasses add ``summary()`` and ``plot()``. :meth:`save` / :meth:`load`
    keep it as JSON beside the store (the table as records)."""

    table: pd.DataFrame
    params: dict = field(default_factory=dict)

    kind = "study"

    def save(self, path) -> pathlib.Path:
        """Write ``{kind, params, table, summary}`` as JSON to ``path``."""
        path = pathlib.Path(path)
        data = {"kind": self.kind, "params": self.params,
                "table": self.table.to_dict(orient="records"),   # floats as repr: exact
                "summary": self.summary()}
        path.write_text(json.dumps(data, indent=1, default=_json_default) + "\n")
        return path

    @classmethod
    def load(cls, path) -> "StudyResult":
        """Read back a :meth:`save` file of this kind of study."""
        path = pathlib.Path(path)
        try:
            data = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise ValueError(f"path {str(path)!r} is not a saved study: {exc}") from None
        if not isinstance(data, dict) or data.get("kind") != cls.kind:
            raise ValueError(f"path {str(path)!r} does not hold a {cls.kind} study "
                             f"(kind {data.get('kind') if isinstance(data, dict) else None!r})")
        return cls(pd.DataFrame(data["table"]), data.get("params", {}))

    def summary(self) -> dict:               # pragma: no cover - every study defines it
        raise NotImplementedError


def with_series_columns(table: pd.DataFrame, compute, missing) -> pd.DataFrame:
    """A copy of ``table`` with columns derived again from each run's series file
    in the store, nothing rerun: ``compute(path, scene)`` gives a finished run's
    columns (a dict; ``scene`` the run's :class:`dem.Scene`), ``missing(scene)``
    those of a run without a series file or with an ``error``. New columns are
    added, existing ones replaced (the ``with_*`` methods of the results)."""
    rows = []
    for _, r in table.iterrows():
        path = r.get("series")
        err = r.get("error")
        ok = isinstance(path, str) and (err is None or (isinstance(err, float)
                                                        and math.isnan(err)))
        sc = Scene.from_toml_text(r["scene"])
        rows.append(compute(path, sc) if ok and os.path.exists(path) else missing(sc))
    new = pd.DataFrame(rows, index=table.index)
    t = table.copy()
    for c in new:
        t[c] = new[c]
    return t


def _json_default(v):
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (np.floating,)):
        return float(v)
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (pd.Timestamp,)):
        return v.isoformat()
    if isinstance(v, (np.bool_,)):
        return bool(v)
    return str(v)


def check_seeds(seeds, name: str = "seeds") -> list[int]:
    """A non-empty sequence of integer seeds >= 0 (as :meth:`Study._check_sweep`)."""
    if isinstance(seeds, (str, bytes)) or not hasattr(seeds, "__iter__"):
        raise ValueError(f"{name} must be a sequence of integers >= 0, got {seeds!r}")
    out = [check_int(name, s, 0) for s in seeds]
    if not out:
        raise ValueError(f"{name} must not be empty")
    return out


def check_hopper_scene(scene, *, closed: bool) -> Scene:
    """The scene of a hopper study (thesis ch. 8): a :class:`dem.Scene` with
    ``hopper_angle_deg`` set, its exit open (``closed=False``: discharge, Table
    8.1) or closed (``closed=True``: the closed hopper of Table 8.2).
    :meth:`Study._check_sweep` refuses hoppers; the hopper studies use this."""
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")
    if not scene.is_hopper:
        raise ValueError(f"scene must be a wedge hopper (hopper_angle_deg set, e.g. "
                         f"Scene.preset({'table_8_2' if closed else 'table_8_1'!r})), got "
                         f"{scene.name!r} without hopper_angle_deg")
    if bool(scene.exit_closed) != closed:
        raise ValueError("scene must be a closed hopper (exit_closed = true, e.g. "
                         "Scene.preset('table_8_2'))" if closed else
                         "scene must be an open hopper (exit_closed = false, e.g. "
                         "Scene.preset('table_8_1')): a closed one does not discharge")
    return scene
