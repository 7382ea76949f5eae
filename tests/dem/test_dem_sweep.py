"""Sweeps: points keyed by their normalised values (numpy scalars, None,
lists, files shared by two sweeps), workers that crash, workers that must die
with their parent, and no oversubscription of the cores."""
import json
import os
import signal
import subprocess
import sys
import textwrap
import time

import numpy as np
import pandas as pd
import pytest

import dem
from dem.io.sweep import available_cores, point_key

HERE = os.path.dirname(os.path.abspath(__file__))
TWO = min(2, available_cores())


# point functions (module level: the workers import them by name)
def _logged(log, **params):
    with open(log, "a") as fh:
        fh.write(json.dumps({k: (v.tolist() if hasattr(v, "tolist") else v)
                             for k, v in params.items()}) + "\n")
    val = params.get("gamma", params.get("x", params.get("xs", 0.0)))
    return {"value": float(np.sum(val)) * 10 + float(params.get("seed", 0) or 0)}


def _calls(log) -> int:
    return len(log.read_text().splitlines()) if log.exists() else 0


def _crash(x, log=None):
    import resource
    if x in (2, 3):
        resource.setrlimit(resource.RLIMIT_CORE, (0, 0))    # no core file
        os.kill(os.getpid(), signal.SIGSEGV if x == 2 else signal.SIGKILL)
    if log:
        with open(log, "a") as fh:
            fh.write(f"{x}\n")
    return {"y": 2 * x}


def _threads(x):
    import numba
    return {"numba_threads": numba.get_num_threads()}


def _sleepy(x, pid_dir):
    with open(os.path.join(pid_dir, f"{os.getpid()}.pid"), "w") as fh:
        fh.write(str(x))
    time.sleep(120)
    return {"y": x}


def _mixed(x):
    return {"out": 1.5 if x == 1 else "text"}


def test_numpy_points_are_returned_and_never_recomputed(tmp_path):
    path, log = tmp_path / "s.parquet", tmp_path / "calls.log"
    pts = dem.grid(gamma=np.linspace(1, 2, 3), seed=np.arange(2), log=[str(log)])
    first = dem.run_sweep(_logged, pts, path, workers=TWO)
    assert len(first) == 6 and first.error.isna().all()
    assert list(first.value) == [10.0, 11.0, 15.0, 16.0, 20.0, 21.0]   # in the order of points
    for _ in range(2):
        again = dem.run_sweep(_logged, pts, path, workers=TWO)
        assert len(again) == 6 and list(again.value) == list(first.value)
    assert _calls(log) == 6
    assert len(pd.read_parquet(path)) == 6
    # numpy and Python scalars, 2 and 2.0, are the same point
    assert point_key({"gamma": np.float64(2.0), "seed": np.int64(1)}) == point_key({"gamma": 2, "seed": 1})
    assert point_key({"gamma": 0.1}) != point_key({"gamma": 0.1 + 1e-17 + 2e-17})
    assert point_key({"gamma": np.float32(0.1)}) != point_key({"gamma": 0.1})


def test_none_for_some_points_list_values_and_shared_files(tmp_path):
    path, log = tmp_path / "s.parquet", tmp_path / "calls.log"
    a = [{"x": 1.0, "lid": None, "log": str(log)}, {"x": 2.0, "lid": 0.5, "log": str(log)}]
    for _ in range(3):
        assert len(dem.run_sweep(_logged, a, path, workers=1)) == 2
    assert _calls(log) == 2 and len(pd.read_parquet(path)) == 2
    # list-valued parameters
    lst = [{"xs": [1.0, 2.0], "log": str(log)}, {"xs": [3.0], "log": str(log)}]
    for _ in range(2):
        out = dem.run_sweep(_logged, lst, path, workers=1)
        assert list(out.value) == [30.0, 30.0]
    assert _calls(log) == 4
    with pytest.raises(TypeError, match="'x' holds number values in the rows already in"):
        dem.run_sweep(_logged, [{"x": [1.0], "log": str(log)}], path, workers=1)
    # a second sweep on the same file with an extra int parameter
    b = [{"x": 1.0, "lid": None, "extra": np.int64(k), "log": str(log)} for k in (1, 2)]
    for _ in range(2):
        out_b = dem.run_sweep(_logged, b, path, workers=1)
        assert len(out_b) == 2 and set(out_b.extra) == {1, 2}
    assert _calls(log) == 6 and len(pd.read_parquet(path)) == 6
    out_a = dem.run_sweep(_logged, a, path, workers=1)          # only A's rows come back
    assert len(out_a) == 2 and out_a.extra.isna().all() and _calls(log) == 6


def test_a_point_that_kills_its_worker_is_recorded_and_the_sweep_goes_on(tmp_path):
    path, log = tmp_path / "s.parquet", tmp_path / "calls.log"
    pts = dem.grid(x=[0, 1, 2, 3, 4, 5], log=[str(log)])
    out = dem.run_sweep(_crash, pts, path, workers=TWO)
    assert len(out) == 6
    by_x = out.set_index("x")
    assert by_x.loc[2, "signal"] == "SIGSEGV" and "killed by SIGSEGV" in by_x.loc[2, "error"]
    assert by_x.loc[3, "signal"] == "SIGKILL"
    ok = out[out.error.isna()]
    assert sorted(ok.x) == [0, 1, 4, 5] and list(ok.sort_values("x").y) == [0, 2, 8, 10]
    assert _calls(log) == 4
    # the rerun retries only the two crashed points and still finishes
    again = dem.run_sweep(_crash, pts, path, workers=TWO)
    assert len(again) == 6 and again.error.notna().sum() == 2 and _calls(log) == 4
    assert len(pd.read_parquet(path)) == 6


def test_outputs_that_do_not_fit_the_table_fail_that_point_only(tmp_path):
    out = dem.run_sweep(_mixed, dem.grid(x=[1, 2, 3]), tmp_path / "m.parquet", workers=1)
    assert len(out) == 3
    assert out.error.notna().sum() == 2 and out.error.dropna().str.contains("could not be stored").all()
    with pytest.raises(TypeError, match="'x' mixes kinds"):
        dem.run_sweep(_mixed, [{"x": 1}, {"x": "a"}], workers=1)


def test_threads_times_workers_never_exceed_the_cores():
    cores = available_cores()
    one = dem.run_sweep(_threads, [{"x": 0}], workers=1)
    assert one.numba_threads.iloc[0] == cores and one.threads.iloc[0] == cores
    many = dem.run_sweep(_threads, dem.grid(x=range(2 * cores)))
    assert (many.numba_threads * min(cores, 2 * cores) <= cores).all()
    assert (many.numba_threads == 1).all()
    assert dem.run_sweep(_threads, [{"x": 0}], threads=1).numba_threads.iloc[0] == 1
    with pytest.raises(ValueError, match="threads"):
        dem.run_sweep(_threads, dem.grid(x=range(4)), workers=cores, threads=2)
    with pytest.raises(ValueError, match="workers"):
        dem.run_sweep(_threads, [{"x": 0}], workers=cores + 1)
    for bad in (0, -1, 1.5, True, "2"):
        with pytest.raises(ValueError, match="threads"):
            dem.run_sweep(_threads, [{"x": 0}], threads=bad)


@pytest.mark.slow   # a second interpreter importing dem, then its workers: about 9 s here
def test_workers_exit_when_the_sweep_process_is_killed(tmp_path):
    psutil = pytest.importorskip("psutil")
    code = textwrap.dedent(f"""
        import sys
        sys.path.insert(0, {HERE!r})
        import dem, test_dem_sweep as t
        dem.run_sweep(t._sleepy, dem.grid(x=[0, 1], pid_dir=[{str(tmp_path)!r}]), workers=t.TWO)
    """)
    parent = subprocess.Popen([sys.executable, "-c", code], env=os.environ.copy())
    try:
        deadline = time.monotonic() + 60
        while len(list(tmp_path.glob("*.pid"))) < 2:
            assert time.monotonic() < deadline, "the workers did not start"
            assert parent.poll() is None, "the sweep process ended early"
            time.sleep(0.2)
        kids = psutil.Process(parent.pid).children(recursive=True)
        workers = [int(p.stem) for p in tmp_path.glob("*.pid")]
        assert set(workers) <= {k.pid for k in kids}
    finally:
        parent.send_signal(signal.SIGKILL)
        parent.wait()

    def alive(pid):
        try:
            return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
        except psutil.NoSuchProcess:
            return False
    deadline = time.monotonic() + 5
    while any(alive(k.pid) for k in kids) and time.monotonic() < deadline:
        time.sleep(0.1)
    left = [k.pid for k in kids if alive(k.pid)]
    for pid in left:                       # clean up before failing
        os.kill(pid, signal.SIGKILL)
    assert not left, f"workers outlived their killed parent: {left}"


@pytest.mark.slow   # a process-based LocalCluster: about 13 s on two busy cores
def test_dask_killed_worker_is_recorded_and_the_sweep_goes_on(tmp_path):
    distributed = pytest.importorskip("distributed")
    import dask
    with dask.config.set({"distributed.scheduler.allowed-failures": 0}), \
            distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                     dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        # the crashing point last, so that no other point is on the worker it kills
        # (with allowed-failures = 0 dask would give up on those too)
        out = dem.run_sweep(_crash, dem.grid(x=[0, 1, 4, 2]), tmp_path / "d.parquet",
                            client=client)
    assert len(out) == 4
    by_x = out.set_index("x")
    assert "KilledWorker" in by_x.loc[2, "error"]
    rest = by_x.drop(index=2)
    assert rest.error.isna().all() and list(rest.y) == [0, 2, 8]


def test_a_dask_sweep_runs_one_numba_thread_per_worker():
    """With ``client=`` and no ``threads`` each point runs on one numba thread
    (a cluster runs a worker per core; numba would start one thread per core in
    each: issue 28, item 5); ``threads=`` still overrides."""
    distributed = pytest.importorskip("distributed")
    import numba
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        out = dem.run_sweep(_threads, dem.grid(x=[0, 1]), client=client)
        assert (out.numba_threads == 1).all() and (out.threads == 1).all()
        if numba.config.NUMBA_NUM_THREADS >= 2:
            two = dem.run_sweep(_threads, [{"x": 0}], client=client, threads=2)
            assert two.numba_threads.iloc[0] == 2



def _warm_log(monkeypatch, cold):
    """Replace dem.warmup's compile and cache check by records (nothing compiles)."""
    from dem import warmup
    calls = []
    monkeypatch.setattr(warmup, "is_cold", lambda: cold)
    monkeypatch.setattr(warmup, "warm", lambda threads=None, stream=None: calls.append(threads)
                        or 0.0)
    return calls


@pytest.mark.parametrize("cold, warmed", [(True, [1]), (None, [1]), (False, [])])
def test_a_cold_engine_is_compiled_once_before_the_workers_start(monkeypatch, cold, warmed):
    """issue 28: with two dask workers on a cold cache each would compile the
    engine; run_sweep compiles it here first, once, and only when the cache is
    cold (or cannot be read)."""
    from dem.io import sweep
    calls = _warm_log(monkeypatch, cold)
    monkeypatch.setattr(sweep, "_uses_engine", lambda func: True)
    sweep._warm_engine(None)
    assert calls == warmed


def test_warm_is_chosen_by_the_function_and_the_workers(monkeypatch):
    from dem.io import sweep
    chosen = []
    monkeypatch.setattr(sweep, "_warm_engine", lambda client: chosen.append(client))
    dem.run_sweep(_threads, dem.grid(x=[0, 1]), workers=1)          # not a dem function
    monkeypatch.setattr(sweep, "_uses_engine", lambda func: True)
    dem.run_sweep(_threads, dem.grid(x=[0, 1]), workers=TWO)        # local: not by default
    assert chosen == []
    dem.run_sweep(_threads, dem.grid(x=[0, 1]), workers=1, warm=True)
    assert chosen == [None]
    dem.run_sweep(_threads, dem.grid(x=[0, 1]), workers=1, warm=False)
    assert chosen == [None]
    monkeypatch.undo()
    assert sweep._uses_engine(dem.studies.phase_map.run_point)
    assert not sweep._uses_engine(_threads) and not sweep._uses_engine(len)
    with pytest.raises(ValueError, match="warm must be True, False or None"):
        dem.run_sweep(_threads, [{"x": 0}], warm="yes")


def test_a_dask_sweep_loads_the_engine_on_every_worker_first(monkeypatch, tmp_path):
    distributed = pytest.importorskip("distributed")
    from dem.io import sweep
    calls = _warm_log(monkeypatch, False)
    mark = tmp_path / "loaded"

    def load():                                # runs on the worker (pickled by value)
        mark.write_text("loaded")
        return 0.0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False,
                                  dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        monkeypatch.setattr(sweep, "_load_engine", load)
        sweep._warm_engine(client)
    assert calls == [] and mark.read_text() == "loaded"   # warm here; the workers load it

def test_bad_sweep_arguments_are_refused_before_work(tmp_path):
    with pytest.raises(ValueError, match="points must not be empty"):
        dem.run_sweep(_crash, [])
    with pytest.raises(TypeError, match="points"):
        dem.run_sweep(_crash, [3.0])
    with pytest.raises(TypeError, match="func"):
        dem.run_sweep(lambda x: {"y": x}, [{"x": 1}])
    with pytest.raises(TypeError, match="'x'"):
        dem.run_sweep(_crash, [{"x": object()}])
    with pytest.raises(ValueError, match="path"):
        dem.run_sweep(_crash, [{"x": 1}], tmp_path / "missing" / "s.parquet")
    notparquet = tmp_path / "s.parquet"
    notparquet.write_text("hello")
    with pytest.raises(ValueError, match="s.parquet"):
        dem.run_sweep(_crash, [{"x": 1}], notparquet)
    with pytest.raises(TypeError, match="axis 'gamma'"):
        dem.grid(gamma=2.0)
    with pytest.raises(TypeError, match="axis 'name'"):
        dem.grid(name="abc")
    with pytest.raises(ValueError, match="axis 'gamma' must not be empty"):
        dem.grid(gamma=[])


def test_a_sweep_at_the_top_level_of_a_script_fails_at_once_with_the_guard(tmp_path):
    """issue 26.7: run_sweep (or dem.compare) at the top level of a plain script,
    without ``if __name__ == "__main__":``, used to die with multiprocessing's
    bootstrapping message and one "WorkerDied ... (a crash or an out-of-memory kill)"
    row per point. Now it stops at once and says where to put the guard (~20 s:
    two interpreters import dem)."""
    (tmp_path / "work.py").write_text("def f(x):\n    return {'y': 2 * x}\n")
    script = tmp_path / "script.py"
    script.write_text("import sys\nsys.path.insert(0, %r)\nfrom work import f\nimport dem\n"
                      "rows = dem.run_sweep(f, [{'x': 1}, {'x': 2}], workers=1, threads=1,\n"
                      "                     progress=False)\nprint('ROWS', len(rows))\n"
                      % str(tmp_path))
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                       timeout=600, cwd=tmp_path)
    assert r.returncode != 0
    assert 'if __name__ == "__main__":' in r.stderr and str(script) in r.stderr
    assert "WorkerDied" not in r.stderr and "ROWS" not in r.stdout
    assert r.stderr.count("RuntimeError") <= 2          # the parent's error, not one per point
