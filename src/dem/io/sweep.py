"""Parameter sweeps that outgrow one machine.

:func:`run_sweep` evaluates a function at many parameter points -- locally on
all cores by default, or on a ``dask.distributed`` cluster when given a
``Client`` (an existing scheduler, ``Client("tcp://...")``, or a
``LocalCluster``) -- and collects one tidy table (Parquet) with every
parameter, the outputs, the code version and the seed.

* A restarted sweep skips points already in the table. Points are matched by
  a key of their normalised values (numpy scalars as Python numbers, whole
  numbers as integers, other floats by ``repr``, ``None`` and NaN alike, lists
  element by element), stored with each row as ``point_key``.
* A point that raises is recorded with its error and does not stop the others;
  so is a point that kills its worker process (a segfault, an out-of-memory
  kill): the row names the signal, a new worker takes over and the sweep goes
  on. With dask the same holds for ``KilledWorker``. Failed points are retried
  by the next run.
* Local workers exit when the sweep's process dies, even by ``kill -9``
  (``PR_SET_PDEATHSIG`` on Linux and a watchdog thread everywhere).
* No oversubscription: ``workers x threads <= cores``; each worker runs numba
  with ``threads`` threads (default ``cores // workers``).
"""
from __future__ import annotations

import contextlib
import json
import math
import multiprocessing as mp
import numbers
import os
import pathlib
import pickle
import signal
import subprocess
import sys
import threading
import time
import traceback
import types
import uuid
from multiprocessing.connection import wait as _wait
from typing import Any, Callable, Iterable

import numpy as np
import pandas as pd

__all__ = ["run_sweep", "grid", "code_version", "point_key", "available_cores",
           "RESERVED_COLUMNS", "SweepSaveError"]

RESERVED_COLUMNS = ("error", "traceback", "signal", "point_key", "threads", "code_version")
"""Columns :func:`run_sweep` writes itself: no parameter or output may take
these names (refused by name)."""

_INT64 = 2 ** 63


class SweepSaveError(OSError):
    """The sweep's table could not be written (disk full, a file-size limit,
    ...). ``rows`` (a DataFrame) holds every row this run computed, stored or
    not, so nothing computed is lost; ``path`` is the table's path."""

    def __init__(self, message: str, path, rows: pd.DataFrame, errno: int | None = None):
        super().__init__(errno, message, str(path))
        self.message = message
        self.path = str(path)
        self.rows = rows

    def __str__(self) -> str:
        return self.message


def grid(**axes) -> list[dict]:
    """Cartesian product of parameter axes: ``grid(gamma=[2, 3], seed=[0, 1])``.

    Each axis is a sequence (list, tuple, range, 1-D or higher numpy array:
    its rows are the values); a string or a scalar is refused (wrap it in a list).
    """
    if not axes:
        raise ValueError("grid needs at least one axis, e.g. grid(gamma=[2.0, 3.0])")
    points: list[dict] = [{}]
    for name, values in axes.items():
        if isinstance(values, (str, bytes, dict)) or not hasattr(values, "__iter__"):
            raise TypeError(f"axis {name!r} must be a sequence of values, got "
                            f"{type(values).__name__} (wrap a single value in a list)")
        values = list(values)
        if not values:
            raise ValueError(f"axis {name!r} must not be empty")
        for v in values:
            _normalise(name, v)      # refuse values a sweep table cannot hold
        points = [dict(p, **{name: v}) for p in points for v in values]
    return points


def code_version() -> str:
    """Package version plus the git commit of the source tree, when known."""
    from .. import __version__
    here = pathlib.Path(__file__).resolve().parent
    try:
        sha = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=here, capture_output=True,
                             text=True, timeout=5).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--", str(here.parent)], cwd=here,
                               capture_output=True, text=True, timeout=5).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        sha, dirty = "", ""
    return f"{__version__}+{sha}{'.dirty' if dirty else ''}" if sha else __version__


def available_cores() -> int:
    """Cores this process may run on (its CPU affinity where the OS tells it)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:    # not Linux
        return max(1, os.cpu_count() or 1)


# ---------------------------------------------------------------- point keys
def _normalise(name: str, value):
    """A parameter value as plain JSON-able Python: numpy scalars and arrays to
    Python numbers and lists, whole floats to int, NaN to None."""
    if value is None:
        return None
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (numbers.Integral, np.integer)):
        if not -_INT64 <= int(value) < _INT64:
            raise ValueError(f"sweep parameter {name!r} = {int(value)} does not fit a Parquet "
                             f"int64 column (integers must lie in [-2**63, 2**63)); pass it "
                             f"as a float or a string")
        return int(value)
    if isinstance(value, (numbers.Real, np.floating)):
        v = float(value)
        if math.isnan(v):
            return None
        if v.is_integer() and abs(v) < 2.0 ** 53:
            return int(v)
        return v
    if isinstance(value, (str, np.str_)):
        return str(value)
    if isinstance(value, (list, tuple, np.ndarray)):
        seq = value.tolist() if isinstance(value, np.ndarray) else value
        return [_normalise(name, v) for v in seq]
    raise TypeError(f"sweep parameter {name!r} must be None, a bool, a number, a string or a "
                    f"list of these; got {type(value).__name__}")


def point_key(point: dict) -> str:
    """The key that identifies a sweep point: JSON of its normalised values,
    sorted by name, ``None`` values left out (so a point with ``lid=None``
    and one without ``lid`` are the same point). Floats keep every digit
    (``repr``); ``2`` and ``2.0`` are the same value."""
    norm = {}
    for k, v in point.items():
        n = _normalise(k, v)
        if n is not None:
            norm[str(k)] = n
    return json.dumps(norm, sort_keys=True)


def _row_key(row: dict, names: Iterable[str]) -> str:
    """Key of a row read back from a file (its own ``point_key`` when stored;
    older files: from the parameter columns)."""
    k = row.get("point_key")
    if isinstance(k, str):
        return k
    return point_key({c: _from_file(row[c]) for c in names if c in row})


def _from_file(value):
    return value.item() if isinstance(value, np.generic) else value


# ---------------------------------------------------------------- evaluation
def _set_threads(threads: int | None) -> None:
    if threads is not None:
        import numba
        numba.set_num_threads(threads)


def _evaluate(func: Callable, point: dict, threads: int | None = None) -> dict:
    """Run one point; never raises (the error is returned in the row)."""
    try:
        _set_threads(threads)
        out = func(**point)
        if not isinstance(out, dict):
            raise TypeError(f"sweep function must return a dict, got {type(out).__name__}")
        clash = set(out) & set(point)
        if clash:
            raise ValueError(f"sweep function outputs {sorted(clash)} clash with parameter names")
        own = set(out) & set(RESERVED_COLUMNS)
        if own:
            raise ValueError(f"sweep function outputs {sorted(own)} are named like columns "
                             f"run_sweep writes itself {RESERVED_COLUMNS}: rename them")
        return {**point, **out, "error": None}
    except Exception as exc:  # noqa: BLE001 -- recorded, the sweep goes on
        return {**point, "error": f"{type(exc).__name__}: {exc}",
                "traceback": traceback.format_exc(limit=5)}


UNGUARDED_EXIT = 78
"""Exit code of a worker whose start re-ran a sweep at the top level of the user's
script (a call not under ``if __name__ == "__main__":``)."""

UNGUARDED_MESSAGE = (
    "run_sweep (or dem.compare) was called at the top level of the script {script}, which "
    "every worker process imports again when it starts (multiprocessing's forkserver and "
    "spawn do): put the call under\n\n    if __name__ == \"__main__\":\n        ...\n")


def _refuse_unguarded_main() -> None:
    """Inside a worker that is importing the user's script (multiprocessing names it
    ``__mp_main__``), a sweep started at that script's top level cannot run: leave
    with :data:`UNGUARDED_EXIT`, which the parent turns into a clear error at once
    (instead of multiprocessing's bootstrapping message and one WorkerDied row per
    point)."""
    frame: types.FrameType | None = sys._getframe(1)
    while frame is not None:
        if frame.f_globals.get("__name__") == "__mp_main__":
            os._exit(UNGUARDED_EXIT)        # the parent raises the error with the message
        frame = frame.f_back


def _died_row(point: dict, exitcode) -> dict:
    if exitcode is not None and exitcode < 0:
        try:
            sig = signal.Signals(-exitcode).name
        except ValueError:
            sig = f"signal {-exitcode}"
        how = f"was killed by {sig}"
    else:
        sig = None
        how = f"exited with code {exitcode}"
    return {**point, "error": f"WorkerDied: the worker process running this point {how} "
                              "(a crash or an out-of-memory kill); the sweep went on",
            "signal": sig, "traceback": None}


def _watch_parent(parent_pid: int) -> None:
    """Make this worker exit with the sweep's process: the kernel's parent-death
    signal on Linux, and a thread that polls the parent (everywhere)."""
    if sys.platform.startswith("linux"):
        try:
            import ctypes
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(1, signal.SIGKILL, 0, 0, 0)    # PR_SET_PDEATHSIG = 1
        except (OSError, AttributeError):
            pass
    ppid = os.getppid()

    def gone() -> bool:
        if os.getppid() != ppid:
            return True
        try:
            os.kill(parent_pid, 0)
        except ProcessLookupError:
            return True
        except PermissionError:
            pass
        return False

    if gone():
        os._exit(1)

    def watch():
        while not gone():
            time.sleep(0.5)
        os._exit(1)
    threading.Thread(target=watch, name="parent-watchdog", daemon=True).start()


def _worker_main(conn, parent_pid: int, threads: int | None) -> None:
    """A local worker: run (index, func, point) messages until told to stop."""
    _watch_parent(parent_pid)
    signal.signal(signal.SIGINT, signal.SIG_IGN)     # the parent handles Ctrl-C
    try:
        _set_threads(threads)
    except Exception:  # noqa: BLE001 -- reported with each point instead
        pass
    while True:
        try:
            blob = conn.recv_bytes()
        except (EOFError, OSError):
            return
        try:
            msg = pickle.loads(blob)
        except Exception as exc:  # noqa: BLE001 -- e.g. a function the worker cannot import
            conn.send((None, f"{type(exc).__name__}: {exc}"))
            continue
        if msg is None:
            return
        index, func, point = msg
        row = _evaluate(func, point, threads)
        try:
            conn.send((index, row))
        except Exception as exc:  # noqa: BLE001 -- outputs that cannot be pickled
            conn.send((index, {**point, "error": f"outputs could not be sent back: "
                                                 f"{type(exc).__name__}: {exc}"}))


class _LocalPool:
    """Worker processes that each run one point at a time, so that a worker
    that dies is known by the point it was running. Started with forkserver
    (spawn where there is none): never forked from a parent that may already
    run OpenMP threads."""

    def __init__(self, n: int, threads: int | None):
        self.ctx: Any
        if "forkserver" in mp.get_all_start_methods():
            self.ctx = mp.get_context("forkserver")
            self.ctx.set_forkserver_preload(["dem.io.sweep"])   # workers start with dem imported
        else:
            self.ctx = mp.get_context("spawn")
        self.threads = threads
        self.workers = [self._start() for _ in range(n)]

    def _start(self):
        parent, child = self.ctx.Pipe()
        proc = self.ctx.Process(target=_worker_main, args=(child, os.getpid(), self.threads),
                                name="dem-sweep-worker")
        proc.start()
        child.close()
        return [proc, parent, None]          # process, connection, (index, point) running

    def _replace(self, w) -> None:
        self._stop(w, kill=True)
        w[:] = self._start()

    @staticmethod
    def _stop(w, kill=False) -> None:
        proc, conn, _ = w
        try:
            if not kill and proc.is_alive():
                conn.send(None)
        except (OSError, ValueError):
            kill = True
        if kill and proc.is_alive():
            proc.kill()
        conn.close()

    def run(self, func: Callable, points: list[dict]):
        """Yield ``(index, row)`` for every point (results and failures, in
        completion order)."""
        todo = list(enumerate(points))[::-1]
        while todo or any(w[2] is not None for w in self.workers):
            for w in self.workers:
                if w[2] is None and todo:
                    index, point = todo.pop()
                    try:
                        w[1].send((index, func, point))
                    except (OSError, ValueError):    # the idle worker had died: replace, retry
                        self._replace(w)
                        w[1].send((index, func, point))
                    w[2] = (index, point)
            busy = [w for w in self.workers if w[2] is not None]
            ready = set(_wait([w[1] for w in busy] + [w[0].sentinel for w in busy]))
            for w in busy:
                proc, conn, (index, point) = w
                if conn in ready:
                    try:
                        got, row = conn.recv()
                    except (EOFError, OSError):
                        got = None
                    else:
                        w[2] = None
                        if got is None:       # the worker could not load the message
                            yield index, {**point, "error": f"the worker could not load the "
                                                            f"function or point (define the "
                                                            f"function in an importable module): "
                                                            f"{row}"}
                        else:
                            yield index, row
                        continue
                if (conn in ready or proc.sentinel in ready) and w[2] is not None:
                    proc.join(5)
                    code = proc.exitcode
                    if code == UNGUARDED_EXIT:
                        main = sys.modules.get("__main__")
                        raise RuntimeError(UNGUARDED_MESSAGE.format(
                            script=getattr(main, "__file__", "?")))
                    w[2] = None
                    self._replace(w)
                    yield index, _died_row(point, code)

    def close(self, kill: bool = False) -> None:
        for w in self.workers:
            self._stop(w, kill=kill or w[2] is not None)
        deadline = time.monotonic() + 5
        for w in self.workers:
            w[0].join(max(0.0, deadline - time.monotonic()))
            if w[0].is_alive():
                w[0].kill()
                w[0].join(1)


def _uses_engine(func) -> bool:
    """Whether ``func`` is one of the ``dem`` package's (its runs need the engine)."""
    module = getattr(func, "__module__", None) or ""
    return module == "dem" or module.startswith("dem.")


def _load_engine() -> float:
    """Load (or compile) the engine's kernels in this process, quietly: a dask
    worker's first task (:func:`run_sweep`'s ``warm``)."""
    import io

    from ..warmup import warm
    return warm(threads=1, stream=io.StringIO())


def _warm_engine(client) -> None:
    """Compile the engine into numba's cache here when it is cold, then (with
    ``client``) have every dask worker load it before the points go out."""
    from .. import warmup
    if warmup.is_cold() is not False:
        warmup.warm(threads=1)
    if client is not None:
        client.run(_load_engine)


def _dask_rows(client, func, points, threads):
    """Yield ``(index, row)`` per point from a dask cluster; a point whose workers died
    (``KilledWorker``) or that failed inside dask is recorded as failed."""
    from distributed import as_completed
    futures = client.map(_evaluate, [func] * len(points), points, [threads] * len(points),
                         pure=False)
    where = {f.key: i for i, f in enumerate(futures)}
    for fut in as_completed(futures):
        i = where[fut.key]
        try:
            yield i, fut.result()
        except Exception as exc:  # noqa: BLE001 -- KilledWorker, CancelledError, ...
            yield i, {**points[i], "error": f"{type(exc).__name__}: {exc}",
                      "signal": None, "traceback": None}


# ---------------------------------------------------------------- the sweep
def run_sweep(func: Callable[..., dict], points: Iterable[dict], path=None, *,
              client=None, workers: int | None = None, threads: int | None = None,
              progress: bool | None = None, context=(), warm: bool | None = None) -> pd.DataFrame:
    """Evaluate ``func(**point)`` for every point and collect a table.

    Parameters
    ----------
    func : callable
        A function defined in an importable module (workers import it by name),
        returning a dict of outputs.
    points : iterable of dict
        Parameter points (e.g. from :func:`grid`); include ``seed`` where the
        function draws random numbers. Values: None, bool, numbers (numpy
        scalars too), strings, or lists/arrays of these.
    path : path, optional
        Parquet file of results. Points already in it (same :func:`point_key`,
        no error) are skipped; new rows are appended and the file rewritten
        after every finished point, so an interrupted sweep loses nothing. Rows
        of other sweeps sharing the file are kept there but not returned.
        Several processes may sweep into one file at once: each rewrite takes
        a lock (``path + '.lock'``), re-reads the file and merges its rows
        into it, and writes through a temporary file of its own.
    client : dask.distributed.Client, optional
        Spread the points over this cluster; default: local worker processes.
    workers : int, optional
        Local processes (default: all cores, at most one per point).
    threads : int, optional
        numba threads in each worker (default ``max(1, cores // workers)``
        locally; with ``client``: 1, one thread per dask worker, since a
        cluster usually runs a worker per core and numba would otherwise
        start a thread per core in each of them: issue 28, item 5).
        ``workers x threads`` must not exceed the cores.
    progress : bool, optional
        tqdm bar over points (None: only on a terminal).
    context : sequence of str
        Point keys passed to ``func`` that are not part of a point's identity
        (e.g. where a run writes its files: a store that moves, or a fresh
        clone, keeps its finished points); a finished point is returned with
        the context values of the point asked for.
    warm : bool, optional
        Compile the DEM engine's kernels into numba's cache in this process
        before the workers start (:func:`dem.warmup.warm`), so that they load
        it instead of each compiling it at once on a cold cache; with
        ``client``, each dask worker then loads the kernels before its first
        point. Default (None): with ``client`` when ``func`` is a ``dem``
        function. Measured on a cold cache, two workers, a busy 2-core
        machine (``figures/bench_sweep_warm.json``, one run each): a dask
        cluster took 328 s and 67 CPU-s warmed against 691 s and 126 CPU-s;
        local processes 379 s and 52 CPU-s against 137 s and 64 CPU-s (two
        compiles side by side get two shares of a busy machine), so local
        sweeps do not warm unless asked. A warm cache costs a second.

    Returns
    -------
    pandas.DataFrame
        One row per distinct requested point, in the order of ``points``: its
        parameters, the outputs, ``error`` (None if it succeeded; a crashed
        worker gives ``"WorkerDied: ... killed by SIGSEGV"`` and the ``signal``
        column), ``point_key``, ``threads`` and ``code_version``.

    Raises
    ------
    ValueError, TypeError
        Before any work: bad arguments, a parameter named like a column the
        sweep writes itself (:data:`RESERVED_COLUMNS`), a value a Parquet
        column cannot hold (an integer beyond int64). An output named like
        one of those columns fails its point (recorded in ``error``).
    SweepSaveError
        (an ``OSError``) when the table cannot be written (disk full, a
        file-size limit): the file keeps its earlier rows and the exception's
        ``rows`` every row this run computed.
    """
    if not callable(func):
        raise TypeError(f"func must be callable, got {type(func).__name__}")
    if isinstance(points, dict) or not hasattr(points, "__iter__"):
        raise TypeError("points must be an iterable of dicts (e.g. dem.grid(...))")
    points = list(points)
    if not points:
        raise ValueError("points must not be empty")
    for p in points:
        if not isinstance(p, dict) or not all(isinstance(k, str) for k in p):
            raise TypeError(f"points must be dicts with str keys, got {p!r}")
    for p in points:
        own = sorted(set(p) & set(RESERVED_COLUMNS))
        if own:
            raise ValueError(f"points: parameters {own} are named like columns run_sweep "
                             f"writes itself {RESERVED_COLUMNS}: rename them")
    if isinstance(context, str) or not all(isinstance(c, str) for c in context):
        raise TypeError(f"context must be a sequence of point keys (str), got {context!r}")
    context = tuple(context)
    keys = [point_key({k: v for k, v in p.items() if k not in context})
            for p in points]                      # refuses values a table cannot hold
    if progress is not None and not isinstance(progress, (bool, np.bool_)):
        raise ValueError(f"progress must be True, False or None, got {progress!r}")
    if warm is not None and not isinstance(warm, (bool, np.bool_)):
        raise ValueError(f"warm must be True, False or None, got {warm!r}")
    cores = available_cores()
    if workers is not None:
        from bounceball.validation import check_int
        workers = check_int("workers", workers, 1)
        if client is None and workers > cores:
            raise ValueError(f"workers must be <= the {cores} available cores (no "
                             f"oversubscription), got {workers}")
    if threads is not None:
        from bounceball.validation import check_int
        threads = check_int("threads", threads, 1)
        import numba
        max_threads = numba.config.NUMBA_NUM_THREADS  # type: ignore[attr-defined]
        if threads > max_threads:
            raise ValueError(f"threads must be <= NUMBA_NUM_THREADS = "
                             f"{max_threads}, got {threads}")
    _refuse_unguarded_main()
    if client is None:
        try:
            pickle.dumps(func)
        except Exception as exc:  # noqa: BLE001
            raise TypeError(f"func must be a module-level (picklable) function: {exc}") from exc
        main = sys.modules.get("__main__")
        if getattr(func, "__module__", None) == "__main__" and not getattr(main, "__file__", None):
            raise TypeError("func is defined in an interactive session, which the worker "
                            "processes cannot import: define it in a module (or a script)")
    path = _check_path(path)

    version = code_version()
    done = pd.DataFrame()
    if path is not None and path.exists():
        try:
            done = pd.read_parquet(path)
        except Exception as exc:  # noqa: BLE001 -- name the file
            raise ValueError(f"path {str(path)!r} is not a readable Parquet sweep table: "
                             f"{type(exc).__name__}: {exc}") from exc
    _check_kinds(points, done, path)
    wanted = dict.fromkeys(keys)                  # distinct keys, in order
    names = sorted({k for p in points for k in p if k not in context})
    rows: list[dict] = []                         # every row of the file; ours are returned
    finished: dict[str, dict] = {}
    for row in done.to_dict(orient="records"):
        key = _row_key(row, names)
        if key in wanted:
            if isinstance(row.get("error"), str) or key in finished:
                continue                          # failed before: retried; or a duplicate
            row["point_key"] = key
            finished[key] = row
        rows.append(row)
    first: dict = {}
    for k, p in zip(keys, points, strict=True):
        first.setdefault(k, p)
    todo_keys = [k for k in wanted if k not in finished]
    todo = [first[k] for k in todo_keys]

    if client is None and workers is None and threads is not None:
        workers = max(1, cores // threads)
    if client is not None and threads is None:
        threads = 1                  # one numba thread per dask worker (no oversubscription)
    n_proc = min(workers or cores, max(len(todo), 1))
    if client is None:
        if threads is None:      # never more than numba allows (NUMBA_NUM_THREADS may be < cores)
            import numba
            threads = max(1, min(cores // n_proc, numba.config.NUMBA_NUM_THREADS))  # type: ignore[attr-defined]
        if n_proc * threads > cores:
            raise ValueError(f"workers x threads must be <= the {cores} available cores, got "
                             f"{n_proc} x {threads}")

    new_rows: list[dict] = []                     # the rows this run computed

    def save():
        if path is None:
            return
        try:
            with _locked(path):
                # other processes may share the file: re-read it and merge before rewriting
                disk = _read_rows(path) if path.exists() else rows
                try:
                    _write_rows(path, _merge(disk, new_rows, names))
                except OSError:
                    raise
                except Exception as exc:  # noqa: BLE001 -- the newest row does not fit the table
                    bad = new_rows.pop()
                    new_rows.append({c: bad[c] for c in names if c in bad} | {
                        "point_key": bad["point_key"], "code_version": version,
                        "error": f"outputs could not be stored beside the earlier rows of "
                                 f"{path.name}: {type(exc).__name__}: {exc}"})
                    _write_rows(path, _merge(disk, new_rows, names))
        except OSError as exc:
            raise SweepSaveError(
                f"path {str(path)!r}: the sweep table could not be written "
                f"({type(exc).__name__}: {exc}); the file keeps the rows stored before, and "
                f"the {len(new_rows)} rows this run computed are in this exception's .rows",
                path, pd.DataFrame(new_rows), getattr(exc, "errno", None)) from exc

    from tqdm.auto import tqdm
    bar = tqdm(total=len(wanted), initial=len(wanted) - len(todo), unit="point",
               disable=(None if progress is None else not progress), leave=False)
    pool = None
    ok = False
    try:
        if todo and (bool(warm) if warm is not None else
                     client is not None and _uses_engine(func)):
            _warm_engine(client)
        if todo:
            if client is not None:
                source = _dask_rows(client, func, todo, threads)
            else:
                pool = _LocalPool(n_proc, threads)
                source = pool.run(func, todo)
            for i, row in source:
                row["point_key"] = todo_keys[i]
                row["threads"] = threads
                row["code_version"] = version
                if client is None and str(row.get("error", "")).startswith("WorkerDied") \
                        and getattr(func, "__module__", None) == "__main__":
                    row["error"] += (" (func is defined in the main script: a script that "
                                     "calls run_sweep must do so under "
                                     "`if __name__ == '__main__':`, or every worker re-runs it "
                                     "when it imports func)")
                new_rows.append(row)
                save()
                finished[row["point_key"]] = new_rows[-1]
                bar.update(1)
        ok = True
    finally:
        bar.close()
        if pool is not None:
            pool.close(kill=not ok)
    ours = [finished[k] | {c: first[k][c] for c in context if c in first[k]}
            for k in wanted if k in finished]
    return pd.DataFrame(ours)


@contextlib.contextmanager
def _locked(path: pathlib.Path):
    """An exclusive lock on ``path + '.lock'`` (``fcntl.flock``; no lock where
    the OS has none), held while the table is re-read, merged and rewritten,
    so that sweeps in several processes sharing one file lose no rows."""
    try:
        import fcntl
    except ImportError:          # not POSIX
        yield
        return
    lock = path.with_name(path.name + ".lock")
    with open(lock, "a") as fh:
        fcntl.flock(fh.fileno(), fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh.fileno(), fcntl.LOCK_UN)


def _read_rows(path: pathlib.Path) -> list[dict]:
    try:
        return pd.read_parquet(path).to_dict(orient="records")
    except OSError:
        raise
    except Exception as exc:  # noqa: BLE001 -- name the file
        raise ValueError(f"path {str(path)!r} is not a readable Parquet sweep table: "
                         f"{type(exc).__name__}: {exc}") from exc


def _write_rows(path: pathlib.Path, rows: list[dict]) -> None:
    """Write the table to a temporary file of this process, then move it into place."""
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        # zstd: a third smaller than the default snappy on the stores' long list columns
        # (the hopper's exit phases), the same values
        pd.DataFrame(rows).to_parquet(tmp, index=False, compression="zstd")
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _merge(disk: list[dict], new: list[dict], names) -> list[dict]:
    """The file's rows with this run's rows in place of those of the same point."""
    keys = {r["point_key"] for r in new}
    return [r for r in disk if _row_key(r, names) not in keys] + list(new)


def _kind(n) -> str:
    return ("bool" if isinstance(n, bool) else "number" if isinstance(n, (int, float))
            else type(n).__name__)


def _check_kinds(points: list[dict], done: pd.DataFrame, path) -> None:
    """A parameter must hold one kind of value (numbers, bools, strings or
    lists; None anywhere) over the points and the rows already in the file,
    or no Parquet column can store it."""
    kinds: dict[str, set] = {}
    for p in points:
        for k, v in p.items():
            n = _normalise(k, v)
            if n is not None:
                kinds.setdefault(k, set()).add(_kind(n))
    for k, ks in kinds.items():
        if len(ks) > 1:
            raise TypeError(f"sweep parameter {k!r} mixes kinds of values over the points "
                            f"({', '.join(sorted(ks))}); a table column holds one kind")
        if k in done.columns:
            have = done[k].dropna()
            if len(have):
                old = _kind(_normalise(k, _from_file(have.iloc[0])))
                if old not in ks:
                    raise TypeError(f"sweep parameter {k!r} holds {old} values in the rows "
                                    f"already in {str(path)!r}, but {', '.join(ks)} values "
                                    "in these points: use another name or another file")


def _check_path(path):
    if path is None:
        return None
    if not isinstance(path, (str, os.PathLike)):
        raise TypeError(f"path must be a str or path-like, got {type(path).__name__}")
    path = pathlib.Path(path)
    if path.is_dir():
        raise ValueError(f"path {str(path)!r} is a directory, not a Parquet file")
    parent = path.parent if str(path.parent) else pathlib.Path(".")
    if not parent.is_dir():
        raise ValueError(f"path {str(path)!r}: the folder {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK):
        raise ValueError(f"path {str(path)!r}: the folder {str(parent)!r} is not writable")
    return path
