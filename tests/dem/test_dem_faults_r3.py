"""Fault tests of the third reliability audit (issue 31,
shared/reviews/bad-input-and-fault-audit-r3.md): concurrent sweeps into one
file, a file-size limit under a sweep, damaged field and snapshot files,
accumulators that resume from a checkpoint bit for bit, and what determinism
means across thread counts. Each failed on the code the audit ran (81d4f0a).

The times in the comments are on two cores shared with other jobs.
"""
import json
import os
import subprocess
import sys
import textwrap

import numpy as np
import pandas as pd
import pytest
import xarray as xr

import dem
from dem import fields as fl
from dem import waves

HERE = os.path.dirname(os.path.abspath(__file__))
SMALL = dict(n_particles=30, width=10e-3, settle_time=0.02)


# point functions (module level: the workers import them by name)
def _slow_point(x, who):
    import time
    time.sleep(0.2)
    return {"y": 2.0 * x}


def _big_point(x):
    return {"y": np.random.default_rng(int(x)).random(1000).tolist()}


def _run(code: str, timeout: float = 300) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True,
                          text=True, timeout=timeout, cwd=HERE, env=os.environ.copy())


# ---------------------------------------------------------------- sweeps (F-2sweeps, F-fsize, W18)
@pytest.mark.slow   # two sweep processes with a worker each: 32-45 s on two busy cores
def test_two_processes_sweeping_into_one_file_keep_every_row(tmp_path):
    """F-2sweeps: two real processes, 6 disjoint points each, one Parquet file: all 12
    rows end in the file, each once (was: the last writer won, 6 rows)."""
    path = tmp_path / "shared.parquet"
    code = f"""
        import sys
        sys.path.insert(0, {HERE!r})
        import dem, test_dem_faults_r3 as t
        who = sys.argv[1]
        df = dem.run_sweep(t._slow_point, [{{"x": float(i), "who": who}} for i in range(6)],
                           {str(path)!r}, workers=1, threads=1, progress=False)
        assert len(df) == 6 and df.error.isna().all(), df
    """
    procs = [subprocess.Popen([sys.executable, "-c", textwrap.dedent(code), who], cwd=HERE,
                              stderr=subprocess.PIPE, text=True) for who in ("A", "B")]
    for p in procs:
        _, err = p.communicate(timeout=300)
        assert p.returncode == 0, err
    df = pd.read_parquet(path)
    assert len(df) == 12
    assert df.groupby("who").size().to_dict() == {"A": 6, "B": 6}
    assert df.point_key.is_unique and df.error.isna().all()
    assert not [f for f in os.listdir(tmp_path) if ".tmp" in f]     # no temporary left
    # a rerun of A finds its six points in the file and computes nothing
    again = dem.run_sweep(_slow_point, [{"x": float(i), "who": "A"} for i in range(6)], path,
                          workers=1, threads=1, progress=False)
    assert len(again) == 6 and len(pd.read_parquet(path)) == 12


def test_a_file_size_limit_raises_naming_the_file_and_keeps_the_rows(tmp_path):
    """F-fsize: under RLIMIT_FSIZE = 60 kB the rewrite fails with EFBIG. run_sweep raises
    SweepSaveError (an OSError naming the file) with every computed row in .rows; the file
    keeps its earlier rows (was: returned normally, 10 of 12 rows dropped as 'outputs could
    not be stored'). 25 s on two busy cores."""
    path = tmp_path / "s.parquet"
    r = _run(f"""
        import json, resource, sys
        sys.path.insert(0, {HERE!r})
        import dem, test_dem_faults_r3 as t
        from dem.io.sweep import SweepSaveError
        resource.setrlimit(resource.RLIMIT_FSIZE, (60_000, 60_000))
        try:
            dem.run_sweep(t._big_point, [{{"x": float(i)}} for i in range(12)], {str(path)!r},
                          workers=1, threads=1, progress=False)
        except SweepSaveError as exc:
            print(json.dumps({{"msg": str(exc), "errno": exc.errno, "rows": len(exc.rows),
                              "ok": int(exc.rows.error.isna().sum()),
                              "is_oserror": isinstance(exc, OSError)}}))
        else:
            print(json.dumps({{"msg": "returned normally"}}))
    """)
    assert r.returncode == 0, r.stderr
    got = json.loads(r.stdout.strip().splitlines()[-1])
    assert str(path) in got["msg"] and "could not be written" in got["msg"], got
    assert got["is_oserror"] and got["errno"] == 27
    stored = pd.read_parquet(path)
    assert got["rows"] == got["ok"] == len(stored) + 1      # the row that did not fit is kept
    assert stored.error.isna().all()


def test_a_directory_in_the_way_of_the_temporary_name_does_not_stop_a_sweep(tmp_path):
    """W18: ``s.parquet.tmp`` is a directory (was: raw IsADirectoryError after the work).
    10 s on two busy cores."""
    path = tmp_path / "s.parquet"
    (tmp_path / "s.parquet.tmp").mkdir()
    df = dem.run_sweep(_slow_point, [{"x": 1.0, "who": "A"}], path, workers=1, threads=1,
                       progress=False)
    assert list(df.y) == [2.0] and len(pd.read_parquet(path)) == 1


def test_a_script_without_a_main_guard_is_told_why_its_workers_die(tmp_path):
    """X05: a script that calls run_sweep at top level, its function defined in the
    script: the workers re-run the script when they start; the sweep now stops at
    once with the guard in its message (issue 26.7; tests/dem/test_dem_sweep.py has
    the case of an importable function). 23 s on two busy cores."""
    script = tmp_path / "sweep_script.py"
    script.write_text(textwrap.dedent("""
        import json, sys
        import dem
        def f(x):
            return {"y": x}
        df = dem.run_sweep(f, [{"x": 1.0}], workers=1, threads=1, progress=False)
        print(json.dumps(list(df.error)))
    """))
    r = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                       timeout=300, cwd=tmp_path)
    assert r.returncode != 0 and not r.stdout.strip()
    assert 'if __name__ == "__main__":' in r.stderr and "RuntimeError" in r.stderr
    assert "WorkerDied" not in r.stderr


# ---------------------------------------------------------------- files (F-nc, F-snap, X02)
def _field():
    ltv = fl.LongTermVelocity(fl.Grid(0.01, 0.005, 1e-3, True), block_cycles=1)
    rng = np.random.default_rng(0)
    p = rng.uniform(0.0, 0.005, (50, 2))
    for c in range(4):
        ltv.add(p + rng.normal(0.0, 1e-4, p.shape), np.full(50, 1e-6), cycle=c)
    return ltv


def test_random_overwrites_of_a_field_file_never_load_silently(tmp_path):
    """F-nc: 30 random 16-byte overwrites of a saved field: each raises a ValueError naming
    the file or loads the same values (was: 25 of 30 loaded different values)."""
    ltv = _field()
    path = fl.save_field(ltv.dataset(), tmp_path / "f.nc")
    clean = fl.load_field(path)
    xr.testing.assert_identical(clean, fl.load_field(fl.save_field(clean, tmp_path / "g.nc")))
    raw = open(path, "rb").read()
    rng = np.random.default_rng(31)
    silent = []
    for trial in range(30):
        b = bytearray(raw)
        at = int(rng.integers(0, len(b) - 16))
        b[at:at + 16] = rng.bytes(16)
        bad = tmp_path / f"bad{trial}.nc"
        bad.write_bytes(bytes(b))
        try:
            got = fl.load_field(bad)
        except ValueError as exc:
            assert str(bad) in str(exc)
            continue
        try:
            xr.testing.assert_identical(got, clean)
        except AssertionError:
            silent.append(at)
    assert not silent, f"overwrites at {silent} loaded different values"
    # every kind of field round-trips through its checksum
    for ds in (ltv.blocks(), _phase_velocity().dataset()):
        back = fl.load_field(fl.save_field(ds, tmp_path / "k.nc"))
        assert "dem_sha256" not in back.attrs and back.attrs["kind"] == ds.attrs["kind"]


def _phase_velocity():
    pv = fl.PhaseVelocity(fl.Grid(0.01, 0.005, 1e-3, True), (0.0,), reference="lab")
    p = np.random.default_rng(2).uniform(0.0, 0.005, (20, 2))
    pv.add(p, np.zeros_like(p) + 0.01, np.full(20, 1e-6), phase=0.0)
    return pv


def test_readers_of_snapshot_folders_skip_a_killed_writers_partial_file(tmp_path):
    """F-snap: a kill -9 during Simulation.snapshot leaves a partial ``*.npz.tmp.npz``;
    animate on the folder or a ``*.npz`` glob skips it (was: BadZipFile 6 of 6 times)."""
    import matplotlib
    matplotlib.use("Agg")
    from dem import plot
    sim = dem.Simulation(dem.Scene.preset("table_4_1", **SMALL), samples_per_cycle=10,
                         threads=1)
    folder = tmp_path / "snaps"
    folder.mkdir()
    for k in range(2):
        sim.step(20)
        sim.snapshot(folder / f"snapshot_{k:03d}.npz")
    raw = (folder / "snapshot_001.npz").read_bytes()
    (folder / "snapshot_002.npz.tmp.npz").write_bytes(raw[: len(raw) // 3])
    for source in (folder, str(folder / "*.npz")):
        out = plot.animate(source, tmp_path / "m.gif", fps=5.0, dpi=20.0)
        assert os.path.getsize(out) > 0
    with pytest.raises(ValueError, match="snapshot_002.npz.tmp.npz"):
        dem.export.read_snapshot(folder / "snapshot_002.npz.tmp.npz")
    # dem animate snaps/*.npz: the shell's expansion of the glob holds the partial file too
    from dem.cli import main
    files = sorted(str(f) for f in folder.glob("*.npz"))
    assert len(files) == 3
    assert main(["animate", *files, "-o", str(tmp_path / "c.gif"), "--dpi", "20"]) == 0


def test_dem_export_of_a_nan_snapshot_fails_and_writes_nothing(tmp_path):
    """X02: ``dem export nan.npz --format vtk -o n.vtk`` (was: wrote NaN, exit 0)."""
    from dem.cli import main
    sim = dem.Simulation(dem.Scene.preset("table_4_1", **SMALL), threads=1)
    path = sim.snapshot(tmp_path / "s.npz")
    with np.load(path) as z:
        d = {k: z[k] for k in z.files}
    d["pos"][2, 0] = np.nan
    np.savez(tmp_path / "nan.npz", **d)
    code = main(["export", str(tmp_path / "nan.npz"), "--format", "vtk", "-o",
                 str(tmp_path / "n.vtk")])
    assert code == 2 and not (tmp_path / "n.vtk").exists()


def test_the_dt_message_prints_enough_digits_to_tell_limit_and_value_apart():
    """P-dt: dt 1e-9 above the limit read "must be <= 5.744e-06 s ... got 5.744e-06 s"."""
    import re
    sc = dem.Scene.preset("table_4_1", **SMALL)
    with pytest.raises(ValueError) as info:
        sc.replace(dt=sc.stability_dt() * (1 + 1e-9))
    limit, got = re.search(r"dt must be <= (\S+) s.*got (\S+) s", str(info.value)).groups()
    assert limit != got and float(limit) < float(got)


# ---------------------------------------------------------------- observers that resume (X11)
SPC = 20


def _observers(sim):
    return [fl.LongTermVelocity.for_simulation(sim, 0.0, height=0.01, block_cycles=1),
            fl.PhaseVelocity.for_simulation(sim, (0.0, np.pi), height=0.01, period=2),
            fl.SurfaceProfile.for_simulation(sim, (0.0,), height=0.01, keep=True),
            waves.BinSeries.for_simulation(sim, 4, bin_diameters=2.0)]


def _datasets(obs) -> list:
    return [o.dataset() for o in obs] + [obs[0].blocks()]


# three 4-cycle runs of 40 discs: 8 s on two busy cores (once numba's cache is warm)
def test_a_resumed_run_with_fresh_accumulators_gives_the_uninterrupted_fields(tmp_path):
    """X11: run 4 cycles straight, against: stop 7 samples past the checkpoint of cycle 2,
    resume with fresh accumulators, run on to 4. Every field is identical bit for bit
    (was: the accumulators started from nothing, n_cycles 1 against 3)."""
    sc = dem.Scene.preset("table_4_1", gamma=3.0, settle_time=0.02, n_particles=40,
                          width=10e-3)
    ref_sim = dem.Simulation(sc, samples_per_cycle=SPC, threads=1)
    ref = _observers(ref_sim)
    ref_sim.run(4, progress=False, observers=ref)
    ck = tmp_path / "ck.npz"
    sim = dem.Simulation(sc, samples_per_cycle=SPC, threads=1)
    first = _observers(sim)
    sim.run(4, progress=False, observers=[*first, dem.Checkpoint(ck, every=1.0, final=False)],
            stop_after_samples=2 * SPC + 7)       # "killed" 7 samples past cycle 2's checkpoint
    fresh = _observers(sim)
    res = dem.Simulation.resume(ck, sim.scene, samples_per_cycle=SPC, threads=1,
                                observers=fresh)
    assert fresh[0].n_cycles == 1          # the state of the checkpoint, not of the live run
    res.run(4, progress=False, observers=fresh)
    assert ref[0].n_cycles == fresh[0].n_cycles == 3
    for a, b in zip(_datasets(ref), _datasets(fresh), strict=True):
        xr.testing.assert_identical(a, b)


def test_accumulator_states_round_trip_and_refuse_other_settings():
    """The state_dict of each accumulator: plain arrays, restored exactly into a fresh
    accumulator with the same settings; other settings are refused by name."""
    ltv = _field()
    twin = fl.LongTermVelocity(fl.Grid(0.01, 0.005, 1e-3, True), block_cycles=1)
    state = ltv.state_dict()
    assert all(isinstance(v, np.ndarray) and v.dtype.kind in "biufU" for v in state.values())
    twin.load_state_dict(state)
    xr.testing.assert_identical(twin.dataset(), ltv.dataset())
    xr.testing.assert_identical(twin.blocks(), ltv.blocks())
    other = fl.LongTermVelocity(fl.Grid(0.01, 0.005, 1e-3, True), block_cycles=2)
    with pytest.raises(ValueError, match="block_cycles"):
        other.load_state_dict(state)
    with pytest.raises(ValueError, match="grid"):
        fl.LongTermVelocity(fl.Grid(0.01, 0.005, 2e-3, True),
                            block_cycles=1).load_state_dict(state)
    with pytest.raises(ValueError, match="skeleton"):
        twin.load_state_dict({})
    with pytest.raises(ValueError, match="LongTermVelocity"):
        _phase_velocity().load_state_dict(state)
    pv = _phase_velocity()
    back = fl.PhaseVelocity(fl.Grid(0.01, 0.005, 1e-3, True), (0.0,), reference="lab")
    back.load_state_dict(pv.state_dict())
    xr.testing.assert_identical(back.dataset(), pv.dataset())


# ---------------------------------------------------------------- determinism (item 8, D-threads)
def _com_heights(threads: int, cycles: int) -> tuple:
    sc = dem.Scene.preset("table_4_1", gamma=3.0, n_particles=60, width=15e-3,
                          settle_time=0.05, seed=3)
    sim = dem.Simulation(sc, samples_per_cycle=10, threads=threads)
    res = sim.run(cycles, progress=False)
    return res.probes["com_height"].to_numpy(), sim.positions.copy()


@pytest.mark.slow   # two 12-cycle runs of 60 discs: 6 min on two cores at load 13 (the
#                     two-thread run waits for busy cores; 100 discs and 30 cycles took 13 min)
def test_threads_1_and_2_agree_in_their_statistics_not_their_trajectories():
    """threads=1 and threads=2 runs of one bed are each bitwise reproducible, but the
    summation order of the contact forces differs, and the chaotic bed amplifies that
    last-bit difference to the size of a particle within a few cycles. Only statistics
    agree: the mean centre-of-mass height over cycles 2-12 of the two runs agrees within
    the combined standard error of the two means (from the cycle-to-cycle scatter,
    sample autocorrelation allowed for by using cycle means)."""
    import numba
    if numba.config.NUMBA_NUM_THREADS < 2:   # type: ignore[attr-defined]
        pytest.skip("needs NUMBA_NUM_THREADS >= 2")
    cycles, spc = 12, 10
    h1, p1 = _com_heights(1, cycles)
    h2, p2 = _com_heights(2, cycles)
    assert np.max(np.abs(p1 - p2)) > 1e-4        # the trajectories have parted (> 0.1 d)
    m1 = h1.reshape(cycles, spc)[2:].mean(axis=1)     # cycle means, transient dropped
    m2 = h2.reshape(cycles, spc)[2:].mean(axis=1)
    se = np.hypot(m1.std(ddof=1) / np.sqrt(m1.size), m2.std(ddof=1) / np.sqrt(m2.size))
    assert abs(m1.mean() - m2.mean()) < 3 * se + 1e-6, (m1.mean(), m2.mean(), se)
