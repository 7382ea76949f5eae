"""Parameter sweeps that outgrow one machine.

:func:`run_sweep` evaluates a function at many parameter points -- locally on
all cores by default, or on a ``dask.distributed`` cluster when given a
``Client`` (an existing scheduler, ``Client("tcp://...")``, or a
``LocalCluster``) -- and collects one tidy table (Parquet) with every
parameter, the outputs, the code version and the seed. A restarted sweep
skips points already in the table; a point that raises is recorded with its
error and does not stop the others.
"""
from __future__ import annotations

import concurrent.futures as cf
import json
import os
import pathlib
import subprocess
import traceback
from typing import Callable, Iterable

import pandas as pd

__all__ = ["run_sweep", "grid", "code_version"]


def grid(**axes) -> list[dict]:
    """Cartesian product of parameter axes: ``grid(gamma=[2, 3], seed=[0, 1])``."""
    points = [{}]
    for name, values in axes.items():
        values = list(values)
        if not values:
            raise ValueError(f"axis {name!r} must not be empty")
        points = [dict(p, **{name: v}) for p in points for v in values]
    return points


def code_version() -> str:
    """Package version plus the git commit of the source tree, when known."""
    from . import __version__
    here = pathlib.Path(__file__).resolve().parent
    try:
        sha = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=here, capture_output=True,
                             text=True, timeout=5).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", str(here.parent)], cwd=here,
                               capture_output=True, text=True, timeout=5).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        sha, dirty = "", ""
    return f"{__version__}+{sha}{'.dirty' if dirty else ''}" if sha else __version__


def _key(point: dict) -> str:
    return json.dumps(point, sort_keys=True, default=str)


def _evaluate(func: Callable, point: dict) -> dict:
    """Run one point; never raises (the error is returned in the row)."""
    try:
        out = func(**point)
        if not isinstance(out, dict):
            raise TypeError(f"sweep function must return a dict, got {type(out).__name__}")
        return {**point, **out, "error": None}
    except Exception as exc:  # noqa: BLE001 -- recorded, the sweep goes on
        return {**point, "error": f"{type(exc).__name__}: {exc}",
                "traceback": traceback.format_exc(limit=5)}


def run_sweep(func: Callable[..., dict], points: Iterable[dict], path=None, *,
              client=None, workers: int | None = None, progress: bool | None = None
              ) -> pd.DataFrame:
    """Evaluate ``func(**point)`` for every point and collect a table.

    Parameters
    ----------
    func : callable
        A module-level function (picklable) returning a dict of outputs.
    points : iterable of dict
        Parameter points (e.g. from :func:`grid`); include ``seed`` where the
        function draws random numbers.
    path : path, optional
        Parquet file of results. Points already in it (same parameters, no
        error) are skipped; new rows are appended and the file rewritten
        after every finished point, so an interrupted sweep loses nothing.
    client : dask.distributed.Client, optional
        Spread the points over this cluster; default: a local process pool.
    workers : int, optional
        Local processes (default: all cores).
    progress : bool, optional
        tqdm bar over points (None: only on a terminal).

    Returns
    -------
    pandas.DataFrame
        One row per requested point: its parameters, the outputs, ``error``
        (None if it succeeded), ``code_version``. Other rows already in ``path``
        (other sweeps sharing the file) are kept there but not returned.
    """
    points = [dict(p) for p in points]
    if not points:
        raise ValueError("points must not be empty")
    version = code_version()
    done = pd.DataFrame()
    if path is not None and pathlib.Path(path).exists():
        done = pd.read_parquet(path)
    wanted = {_key(p) for p in points}
    kept, finished = [], set()   # rows of the file: all are written back; ours are returned
    if not done.empty:
        param_cols = list(points[0])
        for row in done.to_dict(orient="records"):
            key = _key({c: _py(row[c]) for c in param_cols if c in row})
            failed = isinstance(row.get("error"), str)
            if key in wanted and failed:
                continue                      # retried below
            kept.append(row)
            if key in wanted:
                finished.add(key)
    todo = [p for p in points if _key(p) not in finished]
    rows = list(kept)

    def save():
        if path is not None:
            df = pd.DataFrame(rows)
            tmp = pathlib.Path(str(path) + ".tmp")
            df.to_parquet(tmp, index=False)
            os.replace(tmp, path)

    from tqdm.auto import tqdm
    bar = tqdm(total=len(points), initial=len(points) - len(todo), unit="point",
               disable=(None if progress is None else not progress), leave=False)
    try:
        if client is not None:
            from distributed import as_completed
            futures = client.map(_evaluate, [func] * len(todo), todo, pure=False)
            iterator = (f.result() for f in as_completed(futures))
        else:
            pool = cf.ProcessPoolExecutor(max_workers=workers or os.cpu_count())
            futures = [pool.submit(_evaluate, func, p) for p in todo]
            iterator = (f.result() for f in cf.as_completed(futures))
        for row in iterator:
            row["code_version"] = version
            rows.append(row)
            save()
            bar.update(1)
        if client is None:
            pool.shutdown()
    finally:
        bar.close()
    ours = [r for r in rows
            if _key({c: _py(r[c]) for c in points[0] if c in r}) in wanted]
    return pd.DataFrame(ours)


def _py(value):
    """numpy scalars from Parquet back to Python values for key matching."""
    return value.item() if hasattr(value, "item") else value
