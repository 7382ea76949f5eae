"""The command lines as a user meets them (issue 27 items 4 and 6, issue 31
items 5 and 6), each case in a real subprocess: no abbreviated options,
negative values after an option, "did you mean", --threads, outputs that
cannot be written refused before the work and partial outputs removed, the
LAMMPS export saying what it writes, help examples with the snapshot names runs
write, and ``dem warm``.

Every dem subprocess pays numba's cache load, so the beds are tiny and the
cases that must fail are put together where one process can check several.
"""
import os
import pathlib
import resource
import subprocess
import sys

import numpy as np
import pytest

import dem

ROOT = pathlib.Path(__file__).resolve().parents[1]


def run(*args, cwd=None, env=None, preexec_fn=None, timeout=600):
    full = dict(os.environ, PYTHONPATH=str(ROOT / "src"), MPLBACKEND="Agg", **(env or {}))
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True,
                          cwd=cwd, env=full, timeout=timeout, preexec_fn=preexec_fn)


def error_line(r) -> str:
    """The one stderr line of a bad-input exit (code 2, no traceback)."""
    lines = [ln for ln in r.stderr.strip().splitlines() if ln.strip()]
    assert r.returncode == 2, (r.returncode, r.stderr)
    assert len(lines) == 1 and "Traceback" not in r.stderr, r.stderr
    return lines[0]


@pytest.fixture(scope="module")
def bed(tmp_path_factory):
    path = tmp_path_factory.mktemp("scene") / "bed.toml"
    dem.Scene(n_particles=12, width=0.006, settle_time=0.005, gamma=2.5).to_toml(path)
    return path


# ---------------------------------------------------------------- bounceball
def test_bounceball_no_abbreviation_and_negative_values(tmp_path):
    # --gamma is not --gamma-max: an unknown option, with the close one named
    line = error_line(run("bounceball", "hopper", "--gamma", "-1", "-o", "h.png", cwd=tmp_path))
    assert "unrecognized arguments: --gamma -1" in line
    assert "did you mean '--gamma-max'" in line and "must be a number" not in line
    # a range that starts with a minus sign reaches the range's own check
    line = error_line(run("bounceball", "diagram", "--restitution", "0.5", "--gamma", "-1:5:10",
                          "-o", "d.png", cwd=tmp_path))
    assert "--gamma" in line and "expected one argument" not in line
    assert "Gamma must be in [0, 1e+06], got -1" in line
    assert not list(tmp_path.iterdir())


def test_bounceball_outputs_checked_before_the_work(tmp_path):
    (tmp_path / "folder.png").mkdir()
    line = error_line(run("bounceball", "hopper", "-o", "folder.png", cwd=tmp_path))
    assert "--output" in line and "is a folder" in line
    line = error_line(run("bounceball", "diagram", "--restitution", "0.5", "--gamma", "1:5:10",
                          "--csv", "/proc/d.csv", cwd=tmp_path))
    assert "--csv" in line and "cannot write into folder /proc" in line
    line = error_line(run("bounceball", "diagram", "--restitution", "0.5", "--gamma", "1:5:10",
                          "--csv", "missing/d.csv", cwd=tmp_path))
    assert "--csv" in line and "folder missing does not exist" in line


def _file_limit():
    resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096))


def test_bounceball_partial_output_removed_when_the_write_fails(tmp_path):
    """`ulimit -f` during the table's write: exit 1, and no truncated table is
    left under the requested name (it used to be: 512 bytes of it)."""
    args = ["bounceball", "diagram", "--restitution", "0.5", "--gamma", "1:5:200",
            "--transient", "20", "--record", "20"]
    assert run(*args, "--csv", "full.csv", cwd=tmp_path).returncode == 0  # (warms the cache)
    assert (tmp_path / "full.csv").stat().st_size > 4096
    r = run(*args, "--csv", "d.csv", cwd=tmp_path, preexec_fn=_file_limit)
    assert r.returncode == 1, r.stderr
    assert "File too large" in r.stderr and "Traceback" not in r.stderr
    assert not (tmp_path / "d.csv").exists()


# ---------------------------------------------------------------- dem, failing before the work
def test_dem_bad_input_before_the_work(bed, tmp_path):
    # a mistyped scene key: the closest key is named
    line = error_line(run("dem", "run", str(bed), "--cycles", "0.1", "--set", "gamm=2",
                          cwd=tmp_path))
    assert "--set: unknown scene key 'gamm' (did you mean 'gamma'" in line
    # outputs that cannot be written fail before the run, naming the option
    line = error_line(run("dem", "run", str(bed), "--cycles", "0.1", "--probes", "/proc/p.csv",
                          cwd=tmp_path))
    assert "--probes" in line and "cannot write" in line
    line = error_line(run("dem", "run", str(bed), "--cycles", "0.1", "--threads", "0",
                          cwd=tmp_path))
    assert "--threads" in line and "[1, 1024]" in line
    assert not list(tmp_path.iterdir())
    # a mistyped key in a scene file, too
    (tmp_path / "typo.toml").write_text(bed.read_text().replace("gamma =", "gama ="))
    line = error_line(run("dem", "run", "typo.toml", "--cycles", "0.1", cwd=tmp_path))
    assert "unknown scene keys 'gama' (did you mean 'gamma'?)" in line


def test_dem_help_names_the_snapshots_runs_write_and_every_command_has_threads():
    r = run("dem", "--help")
    assert r.returncode == 0
    assert "snapshot_cycle000020_phase000.npz" in r.stdout and "snapshot_00000200" not in r.stdout
    assert "warm" in r.stdout
    from dem import cli
    parser = cli.build_parser()
    sub = next(a for a in parser._actions if a.dest == "command")
    for name, p in sub.choices.items():
        assert "--threads" in p._option_string_actions, name
        assert not p.allow_abbrev, name
        for text in (p.epilog or "", p.description or ""):
            assert "snapshot_0" not in text, name


# ---------------------------------------------------------------- dem, real runs
def test_dem_run_threads_then_export_lammps_dump_and_data(bed, tmp_path):
    r = run("dem", "run", str(bed), "--cycles", "0.5", "--samples-per-cycle", "4",
            "--threads", "1", "--probes", "p.csv", "--snapshots", "snaps", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "12 particles, 0.50 cycles" in r.stderr and (tmp_path / "p.csv").stat().st_size
    sim = dem.Simulation(dem.Scene.from_toml(bed), samples_per_cycle=4, threads=1)
    sim.settle()
    snap = sim.snapshot(tmp_path / "s.npz")
    r = run("dem", "export", snap, "--format", "lammps", "-o", "bed.dump", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "LAMMPS text dump" in r.stderr and "not a data file" in r.stderr
    assert "ITEM: ATOMS" in (tmp_path / "bed.dump").read_text()
    r = run("dem", "export", snap, "--format", "lammps-data", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "LAMMPS data file" in r.stderr and "read_data" in r.stderr
    back = dem.lammps.read_data(tmp_path / "s.data")
    assert back.n_particles == 12
    assert np.array_equal(back.positions, sim.positions)
    assert np.array_equal(back.velocities, sim.velocities)
    assert np.array_equal(back.diameters, 2 * sim.radii)
    # dem animate: the colour bar and the axes stand still from frame to frame
    sim.run(0.5, progress=False)
    sim.snapshot(tmp_path / "s2.npz")
    r = run("dem", "animate", "s.npz", "s2.npz", "-o", "a.gif", "--dpi", "50", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    from PIL import Image, ImageSequence
    spines = []
    with Image.open(tmp_path / "a.gif") as im:
        for fr in ImageSequence.Iterator(im):
            a = np.asarray(fr.convert("RGB")).astype(int)
            black = (a < 80).all(axis=2)
            spines.append((tuple(np.nonzero(black.sum(axis=0) > 0.4 * a.shape[0])[0]),
                           tuple(np.nonzero(black.sum(axis=1) > 0.4 * a.shape[1])[0])))
    assert len(spines) == 2 and spines[0] == spines[1] and spines[0][0]


def test_dem_run_failure_leaves_no_partial_output(bed, tmp_path):
    """A run that fails (here: a file-size limit while writing the probes)
    exits 1 and leaves no truncated probe table."""
    r = run("dem", "run", str(bed), "--cycles", "2", "--samples-per-cycle", "200",
            "--threads", "1", "--probes", "p.csv", cwd=tmp_path, preexec_fn=_file_limit)
    assert r.returncode == 1, r.stderr
    assert "File too large" in r.stderr
    assert not (tmp_path / "p.csv").exists()


def test_dem_warm(tmp_path):
    r = run("dem", "warm", "--threads", "1", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "dem warm: 3/3" in r.stderr and "dem warm: done" in r.stderr
    assert dem.warmup.cache_dir() in r.stderr or "cached in" in r.stderr


# ---------------------------------------------------------------- the first-run notice
def test_compile_notice_says_what_how_long_once_and_where(monkeypatch):
    import io

    from dem import warmup
    monkeypatch.setattr(warmup, "_announced", False)
    monkeypatch.setattr(warmup, "is_cold", lambda: True)
    monkeypatch.setattr(warmup, "_enabled", None)
    monkeypatch.setenv(warmup.ENV, "1")
    out = io.StringIO()
    assert warmup.notice(out)
    text = out.getvalue()
    for words in ("compiling", "numba kernels", "min", "once per machine", warmup.cache_dir(),
                  "make warm", "python -m dem warm", f"{warmup.ENV}=0"):
        assert words in text, words
    assert not warmup.notice(out)                      # once per process
    monkeypatch.setattr(warmup, "_announced", False)
    monkeypatch.setenv(warmup.ENV, "0")                # silenced
    assert not warmup.notice(out)
    monkeypatch.setattr(warmup, "_announced", False)
    monkeypatch.setenv(warmup.ENV, "1")
    warmup.set_notice(False)
    try:
        assert not warmup.notice(out)
    finally:
        warmup.set_notice(None)
    with pytest.raises(TypeError, match="enabled"):
        warmup.set_notice("yes")


def test_is_cold_reads_numba_cache_index():
    from dem import warmup
    assert warmup.is_cold() in (True, False, None)
    dem.Simulation(dem.Scene(n_particles=12, width=0.006, settle_time=0.0), 4, 1).step(1)
    assert warmup.is_cold() is False                   # compiled (or loaded) in this process


@pytest.mark.slow
def test_cold_first_run_prints_the_notice_and_progress(tmp_path):
    """A fresh NUMBA_CACHE_DIR: the first Simulation announces the compile on
    stderr and reports when it is done (minutes: slow-marked)."""
    code = ("import dem\n"
            "dem.Simulation(dem.Scene(n_particles=12, width=0.006, settle_time=0.002,"
            " mu_pp=0.0, mu_pw=0.0), 4, 1).run(0.05, progress=False)\n"
            "import time; time.sleep(1.5)\n")              # the watcher's last line
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"), NUMBA_CACHE_DIR=str(tmp_path / "nc"),
               DEM_COMPILE_NOTICE="1")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env,
                       timeout=3600)
    assert r.returncode == 0, r.stderr
    assert "dem: compiling the DEM engine's numba kernels" in r.stderr
    assert str(tmp_path / "nc") in r.stderr and "dem: compiled in" in r.stderr
