"""The command lines ``python -m dem`` and ``python -m bounceball``: exit codes,
one-line errors naming the parameter, and the files each command writes.
A few runs go through a real subprocess; the rest call ``main(argv)``."""
import json
import math
import os
import pathlib
import subprocess
import sys
import tomllib

import numpy as np
import pandas as pd
import pytest

import dem
from bounceball import cli as bcli
from dem import cli as dcli

ROOT = pathlib.Path(__file__).resolve().parents[1]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def run(*args, cwd=None):
    env = dict(os.environ, PYTHONPATH=str(ROOT / "src"))
    return subprocess.run([sys.executable, "-m", *args], capture_output=True, text=True,
                          cwd=cwd, env=env, timeout=300)


def one_line_error(stderr: str, *words):
    lines = [ln for ln in stderr.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, stderr
    assert "Traceback" not in stderr
    for w in words:
        assert w in lines[0], (w, lines[0])


@pytest.fixture(scope="module")
def small_scene(tmp_path_factory):
    path = tmp_path_factory.mktemp("scene") / "bed.toml"
    dem.Scene(n_particles=24, width=0.01, settle_time=0.02, gamma=2.5).to_toml(path)
    return path


# ---------------------------------------------------------------- subprocess
# Each interpreter start imports numba, scipy and pandas (2-4 s): the default
# suite runs three real processes (dem: success and bad input; bounceball:
# success); the longer round trip is marked slow. Bad input of every command
# is checked in process below.
def test_dem_run_in_a_subprocess_and_bad_input_exit_2(small_scene, tmp_path):
    r = run("dem", "run", str(small_scene), "--cycles", "0.5", "--probes", "probes.csv",
            "--snapshots", "snaps", "--snapshot-phases", "0,pi/2", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "24 particles, 0.50 cycles" in r.stderr
    p = pd.read_csv(tmp_path / "probes.csv")
    assert len(p) == 10 and p.cycle.iloc[-1] == pytest.approx(0.5)
    assert {"floor_normal", "com_height", "temperature"} <= set(p.columns)
    # the start (phase 0 of cycle 0) and pi/2 at cycle 0.25; 0.5 cycles reach no other
    assert len(list((tmp_path / "snaps").glob("*.npz"))) == 2
    r = run("dem", "run", str(small_scene), "--cycles", "-1")
    assert r.returncode == 2
    one_line_error(r.stderr, "--cycles", "(0, 1e+06]")


def test_bounceball_diagram_in_a_subprocess(tmp_path):
    r = run("bounceball", "diagram", "--restitution", "0.5", "--gamma", "1:5:60",
            "-o", "diagram.png", "--csv", "diagram.csv", "--transient", "50", "--record", "20",
            cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "diagram.png").read_bytes()[:8] == PNG_MAGIC
    d = pd.read_csv(tmp_path / "diagram.csv")
    assert d.gamma.nunique() <= 60 and d.gamma.min() >= 1.0 and d.gamma.max() <= 5.0


@pytest.mark.slow
def test_dem_round_trip_in_subprocesses(small_scene, tmp_path):
    r = run("bounceball", "diagram", "--restitution", "1.5", "--gamma", "1:5:10", "-o", "d.png",
            cwd=tmp_path)
    assert r.returncode == 2
    one_line_error(r.stderr, "--restitution", "[0, 1]")
    r = run("dem", "--help")
    assert r.returncode == 0
    for cmd in ("preset", "run", "compare", "render", "animate", "export"):
        assert cmd in r.stdout
    r = run("dem", "preset", "table_3_1")
    assert r.returncode == 0
    assert dem.Scene.from_toml_text(r.stdout).to_toml() == dem.Scene.preset("table_3_1").to_toml()
    args = ["dem", "run", str(small_scene), "--cycles", "0.5", "--probes", "probes.csv",
            "--snapshots", "snaps", "--snapshot-phases", "0,pi/2", "--checkpoint", "ck.npz",
            "--checkpoint-every", "0.25"]
    assert run(*args, cwd=tmp_path).returncode == 0
    p = pd.read_csv(tmp_path / "probes.csv")
    args[4] = "1.0"                 # the same command with a larger total resumes
    r = run(*args, cwd=tmp_path)
    assert r.returncode == 0 and "resuming" in r.stderr
    p2 = pd.read_csv(tmp_path / "probes.csv")
    assert len(p2) == 20 and np.array_equal(p2.time.iloc[:10], p.time)
    snaps = sorted((tmp_path / "snaps").glob("*.npz"))
    # the start and phase pi/2 of cycle 0 (t = T/4) in the first run, phase 0 of cycle 1
    # (t = T) after resuming (the resumed run does not write the start again)
    assert [f.name for f in snaps] == ["snapshot_cycle000000_phase000.npz",
                                       "snapshot_cycle000000_phase090.npz",
                                       "snapshot_cycle000001_phase000.npz"]
    r = run("dem", "render", str(snaps[-1]), "-o", "bed.png", "--scene", str(small_scene),
            "--arrows", cwd=tmp_path)
    assert r.returncode == 0 and (tmp_path / "bed.png").read_bytes()[:8] == PNG_MAGIC
    r = run("dem", "export", str(snaps[-1]), "--format", "vtk", "-o", "bed.vtk", cwd=tmp_path)
    assert r.returncode == 0 and "POINTS 24 double" in (tmp_path / "bed.vtk").read_text()


# ---------------------------------------------------------------- in process
@pytest.mark.parametrize("argv, words", [
    (["preset", "table_9"], ["name", "table_3_1"]),
    (["preset", "table_4_1", "--set", "gama=3"], ["--set", "gama"]),
    (["preset", "table_4_1", "--set", "gamma"], ["--set", "key=value"]),
    (["run", "missing.toml", "--cycles", "1"], ["scene", "missing.toml"]),
    (["run", "{scene}", "--cycles", "x"], ["--cycles"]),
    (["run", "{scene}", "--cycles", "1", "--snapshot-phases", "7"], ["--snapshot-phases", "2 pi"]),
    (["run", "{scene}", "--cycles", "1", "--snapshot-phases", "pi"], ["--snapshots"]),
    (["run", "{scene}", "--cycles", "1", "--probes", "p.xlsx"], ["--probes", ".csv"]),
    (["run", "{scene}", "--cycles", "1", "--set", "gamma=-2"], ["gamma"]),
    (["run", "{scene}", "--cycles", "1", "--samples-per-cycle", "0"], ["--samples-per-cycle"]),
    (["compare", "{scene}", "--gamma", "1:5"], ["--gamma", "start:stop:count"]),
    (["compare", "{scene}", "--gamma", "2", "--restitution", "2"], ["--restitution", "[0, 1]"]),
    (["compare", "{scene}", "--gamma", "2", "--cycles", "4", "--transient", "5"], ["--transient"]),
    (["compare", "{scene}", "--gamma", "2", "--seeds", "a"], ["--seeds"]),
    (["render", "nope.npz", "-o", "x.png"], ["nope.npz"]),
    (["render", "{snap}", "-o", "x.jpg"], ["--output", ".png"]),
    (["render", "{snap}", "-o", "x.png", "--color-by", "mass"], ["--color-by"]),
    (["animate", "{snap}", "-o", "x.avi"], ["--output", ".gif"]),
    (["animate", "{snap}", "-o", "x.gif", "--fps", "0"], ["--fps"]),
    (["export", "{snap}", "--format", "pdb"], ["--format"]),
    (["export", "{snap}", "--format", "vtk", "-o", "/no/such/dir/x.vtk"], ["--output", "folder"]),
    (["probes", "nope.csv", "-o", "x.png"], ["nope.csv"]),
    ([], ["COMMAND"]),
])
def test_dem_bad_input_exit_2_one_line(argv, words, small_scene, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    snap = tmp_path / "s.npz"
    np.savez(snap, t=0.0, pos=np.zeros((1, 2)) + 0.005, vel=np.zeros((1, 2)), omega=np.zeros(1),
             radius=np.full(1, 5e-4), mass=np.ones(1), floor_y=0.0)
    argv = [a.format(scene=small_scene, snap=snap) for a in argv]
    assert dcli.main(argv) == 2
    out = capsys.readouterr()
    one_line_error(out.err, *words)


def test_dem_compare_animate_probes_in_process(small_scene, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    code = dcli.main(["compare", str(small_scene), "--gamma", "2.5", "--seeds", "0",
                      "--cycles", "3", "--transient", "1", "--samples-per-cycle", "50",
                      "--workers", "1", "-o", "cmp.csv", "--plot", "cmp.png"])
    assert code == 0
    t = pd.read_csv("cmp.csv")
    assert list(t.gamma) == [2.5] and {"dem_flight_1", "map_flight_1"} <= set(t.columns)
    import bounceball as bb
    assert t.map_flight_1.iloc[0] == pytest.approx(bb.flight_times(2.5, 0.0).flight_times[0])
    assert pathlib.Path("cmp.png").read_bytes()[:8] == PNG_MAGIC
    # a run to stdout, then its probes plotted and its snapshots animated
    assert dcli.main(["run", str(small_scene), "--cycles", "1", "--samples-per-cycle", "40",
                      "--snapshots", "sn", "--snapshot-phases", "0,pi/2,pi,3pi/2"]) == 0
    out = capsys.readouterr().out
    pathlib.Path("probes.csv").write_text(out)
    assert len(pd.read_csv("probes.csv")) == 40
    assert dcli.main(["probes", "probes.csv", "-o", "probes.png"]) == 0
    assert pathlib.Path("probes.png").read_bytes()[:8] == PNG_MAGIC
    assert dcli.main(["animate", "sn", "-o", "run.gif", "--fps", "4"]) == 0
    from PIL import Image
    with Image.open("run.gif") as im:
        assert im.n_frames == 5            # the start and the four phases of cycle 0
    for fmt, first in (("xyz", "24"), ("lammps", "ITEM: TIMESTEP")):
        snap = sorted(pathlib.Path("sn").glob("*.npz"))[0]
        assert dcli.main(["export", str(snap), "--format", fmt]) == 0
        suffix = {"xyz": ".xyz", "lammps": ".dump"}[fmt]
        assert snap.with_suffix(suffix).read_text().splitlines()[0] == first


def test_dem_preset_and_resume_in_process(small_scene, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert dcli.main(["preset", "table_4_1", "--set", "gamma=3.0", "--set", "seed=2"]) == 0
    sc = dem.Scene.from_toml_text(capsys.readouterr().out)
    assert sc.to_toml() == dem.Scene.preset("table_4_1", gamma=3.0, seed=2).to_toml()
    args = ["run", str(small_scene), "--cycles", "0.5", "--probes", "p.parquet",
            "--checkpoint", "ck.npz", "--checkpoint-every", "0.25"]
    assert dcli.main(args) == 0
    first = pd.read_parquet("p.parquet")
    args[3] = "1.0"
    assert dcli.main(args) == 0
    assert "resuming ck.npz at cycle 0.50 of 1" in capsys.readouterr().err
    both = pd.read_parquet("p.parquet")
    assert len(first) == 10 and len(both) == 20
    assert np.array_equal(both.iloc[:10].to_numpy(), first.to_numpy())
    # --restart ignores the checkpoint: a fresh run gives the first half bit for bit
    assert dcli.main(args[:2] + ["--cycles", "0.5", "--probes", "q.csv", "--checkpoint",
                                 "ck.npz", "--restart"]) == 0
    assert np.array_equal(pd.read_csv("q.csv").time, first.time)
    capsys.readouterr()
    # a checkpoint of another scene is refused with exit 2
    other = tmp_path / "other.toml"
    dem.Scene(n_particles=24, width=0.01, settle_time=0.02, gamma=3.0).to_toml(other)
    assert dcli.main(["run", str(other), "--cycles", "1", "--checkpoint", "ck.npz"]) == 2
    one_line_error(capsys.readouterr().err, "scene")


def test_phase_and_gamma_parsers():
    assert dcli.parse_phase("pi/2") == pytest.approx(math.pi / 2)
    assert dcli.parse_phase("3pi/2") == pytest.approx(1.5 * math.pi)
    assert dcli.parse_phase("0.5pi") == pytest.approx(0.5 * math.pi)
    assert dcli.parse_phase("1.25") == 1.25 and dcli.parse_phase("0") == 0.0
    assert dcli.parse_phases("0, pi") == pytest.approx([0.0, math.pi])
    assert np.allclose(dcli.parse_gammas("1:5:5"), [1, 2, 3, 4, 5])
    assert np.allclose(dcli.parse_gammas("1.5,2,3"), [1.5, 2, 3])


@pytest.mark.parametrize("argv, words", [
    (["diagram", "--restitution", "0.5", "--gamma", "5:1:10", "-o", "d.png"], ["--gamma"]),
    (["diagram", "--restitution", "0.5", "--gamma", "1:5:10"], ["--output", "--csv"]),
    (["diagram", "--restitution", "0.5", "--gamma", "1:5:10", "--quantity", "x", "-o", "d.png"],
     ["--quantity"]),
    (["thresholds", "--restitution", "-0.1"], ["--restitution"]),
    (["thresholds", "--restitution", "0.5", "--m", "0"], ["--m"]),
    (["attractors", "--gamma", "2", "--restitution", "0.25", "--starts", "0"], ["--starts"]),
    (["basins", "--gamma", "-2", "--restitution", "0.25"], ["--gamma"]),
    (["trajectory", "--gamma", "2.5", "--restitution", "0.25", "--velocity0", "-5", "-o", "t.png"],
     ["velocity0"]),
    (["hopper", "--dphi", "0", "-o", "h.png"], ["--dphi"]),
    (["hopper", "-o", "h.gif"], ["--output"]),
])
def test_bounceball_bad_input_exit_2_one_line(argv, words, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert bcli.main(argv) == 2
    one_line_error(capsys.readouterr().err, *words)


def test_bounceball_commands_in_process(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert bcli.main(["thresholds", "--restitution", "0.5", "--m", "2"]) == 0
    rows = capsys.readouterr().out.strip().splitlines()
    assert rows[0] == "m,gamma_m,gamma_prime_m" and len(rows) == 3
    m2 = [float(x) for x in rows[2].split(",")]
    import bounceball as bb
    assert m2[1:] == list(bb.thresholds(0.5, 2))
    assert bcli.main(["attractors", "--gamma", "2", "--restitution", "0.25", "--starts", "40"]) == 0
    t = pd.read_csv(__import__("io").StringIO(capsys.readouterr().out))
    assert t.share.sum() == pytest.approx(1.0) and "share_err" in t and "1" in set(t.flight_times)
    assert bcli.main(["basins", "--gamma", "2", "--restitution", "0.25", "--n-phase", "6",
                      "--n-velocity", "4", "-o", "b.png"]) == 0
    assert pathlib.Path("b.png").read_bytes()[:8] == PNG_MAGIC
    for argv in (["trajectory", "--gamma", "2.5", "--restitution", "0.25", "-o", "t.png"],
                 ["hopper", "--dphi", "0.2,0.5", "-o", "h.png"]):
        assert bcli.main(argv) == 0
    with pytest.raises(SystemExit) as exc:
        bcli.main(["diagram", "--help"])
    assert exc.value.code == 0
    assert "start:stop:count" in capsys.readouterr().out


def test_console_scripts_point_at_the_mains():
    scripts = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["scripts"]
    assert scripts == {"dem": "dem.cli:main", "bounceball": "bounceball.cli:main"}
    assert dcli.main is __import__("dem.cli", fromlist=["main"]).main


def test_bounceball_diagram_continuation_shows_the_period_doubling(tmp_path, capsys, monkeypatch):
    """e = 0.5: from rest the ball chatters; continued from the stable period-1
    fixed point the diagram has one impact phase below Gamma'_1 = 1.527 and
    two just above it (the period doubling), in both sweeps."""
    monkeypatch.chdir(tmp_path)
    assert bcli.main(["diagram", "--restitution", "0.5", "--gamma", "1.1:1.62:27",
                      "--quantity", "impact_phase", "--mode", "continuation",
                      "--start", "fixed-point", "--transient", "400", "--record", "40",
                      "--csv", "d.csv", "-o", "d.png"]) == 0
    d = pd.read_csv("d.csv")
    assert set(d.sweep) == {"up", "down"}
    phases = d.groupby(["sweep", "gamma"]).value.apply(lambda v: len(set(np.round(v, 6))))
    for sweep in ("up", "down"):
        n = phases[sweep]
        assert (n[n.index < 1.5] == 1).all(), n
        assert (n[(n.index > 1.55) & (n.index < 1.62)] == 2).all(), n
    assert pathlib.Path("d.png").read_bytes()[:8] == PNG_MAGIC
    capsys.readouterr()
    # the fixed-point start needs a first Gamma where that fixed point is stable
    assert bcli.main(["diagram", "--restitution", "0.5", "--gamma", "2:3:3", "--start",
                      "fixed-point", "--csv", "d.csv"]) == 2
    one_line_error(capsys.readouterr().err, "--start", "Gamma'_1")


def test_dem_study_flights_takes_its_own_options(tmp_path):
    """The generic ``dem study``: flights on a 30-disc shallow bed with
    ``--option restitution=0.5`` runs and summarises beside that ball; a swept value
    the study does not take, and an option it does not have, are refused by name."""
    import json
    sc = __import__("dem").Scene.preset("table_4_1", n_particles=30, width=10e-3,
                                        settle_time=0.02)
    sc.to_toml(tmp_path / "bed.toml")
    args = ["dem", "study", "flights", "bed.toml", "--gammas", "2,3", "--cycles", "4",
            "--transient", "1", "--seeds", "0", "--option", "samples_per_cycle=100", "--option",
            "restitution=0.5", "--workers", "1", "--threads", "1", "--no-progress"]
    r = run(*args, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["restitution"] == 0.5 and out["runs"] == 2
    assert [row["gamma"] for row in out["by_gamma"]] == [2.0, 3.0]
    r = run(*args[:4], "--gammas", "2", "--depths", "10", "--estimate", cwd=tmp_path)
    assert r.returncode == 2
    one_line_error(r.stderr, "--depths", "takes no depths", "--gammas")
    r = run(*args[:4], "--gammas", "2", "--option", "min_flite=0.1", "--estimate", cwd=tmp_path)
    assert r.returncode == 2
    one_line_error(r.stderr, "--option min_flite", "min_flight")
    r = run(*args[:4], "--estimate", cwd=tmp_path)
    assert r.returncode == 2
    one_line_error(r.stderr, "--gammas", "required")


def test_dem_study_phase_map_runs_resumes_and_summarises(tmp_path):
    """issue 26.6: ``dem study phase_map`` on a 100-disc Table 3.1 bed: the cost
    first, the runs kept in --store (a rerun reads them back), --summary-only
    summarises the store, the result saved as JSON and drawn (~40 s)."""
    import json
    sc = __import__("dem").Scene.preset("table_3_1", width_d=20, h0_d=5, settle_time=0.05)
    sc.to_toml(tmp_path / "bed.toml")
    args = ["dem", "study", "phase_map", "bed.toml", "--gammas", "1.5,2.5", "--cycles", "12",
            "--transient", "4", "--workers", "1", "--threads", "1", "--store", "runs",
            "--no-progress"]
    r = run(*args, "-o", "pm.json", "--plot", "pm.png", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert "2 runs" in r.stderr and "core-hours" in r.stderr
    saved = json.loads((tmp_path / "pm.json").read_text())
    assert saved["kind"] == "phase_map" and len(saved["table"]) == 2
    assert saved["summary"]["runs"] == 2 and "convection" in saved["summary"]["phenomena"]
    assert (tmp_path / "pm.png").read_bytes()[:8] == PNG_MAGIC
    assert len(list((tmp_path / "runs" / "series").glob("*.nc"))) == 2
    again = run(*args, cwd=tmp_path)                      # everything is in the store
    assert again.returncode == 0, again.stderr
    assert json.loads(again.stdout) == saved["summary"]
    only = run(*args, "--summary-only", cwd=tmp_path)
    assert only.returncode == 0 and json.loads(only.stdout) == saved["summary"]
    r = run("dem", "study", "phase_map", "bed.toml", "--gammas", "2", "--cycles", "10",
            "--transient", "4", "--estimate", cwd=tmp_path)
    assert r.returncode == 2
    one_line_error(r.stderr, "--transient", "cycles = 10")


def test_dem_study_standing_waves_and_kinks(tmp_path):
    """issue 26.3: ``dem study standing_waves`` with --frequencies and --widths, and
    ``dem study kinks`` with --option wall_friction=..., on 80-disc beds: the
    summary on stdout, the runs in the store (a rerun reads them back)."""
    import json
    dem = __import__("dem")
    dem.Scene.preset("table_6_1", width_d=20, h0_d=4, settle_time=0.05).to_toml(
        tmp_path / "waves.toml")
    dem.Scene.preset("table_7_1", width_d=20, h0_d=4, settle_time=0.05).to_toml(
        tmp_path / "kinks.toml")
    common = ["--workers", "1", "--threads", "1", "--no-progress", "--store", "runs"]
    args = ["dem", "study", "standing_waves", "waves.toml", "--gammas", "3", "--frequencies",
            "12,15", "--widths", "20", "--cycles", "12", "--transient", "4", *common]
    r = run(*args, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["runs"] == 2 and set(out["by_frequency"]) == {"12", "15"}
    assert out["beds"] == [[20.0, 4.0]] and list(out["dispersion"]) == ["3"]
    again = run(*args, "--summary-only", cwd=tmp_path)
    assert again.returncode == 0 and json.loads(again.stdout) == out
    r = run("dem", "study", "kinks", "kinks.toml", "--gammas", "7", "--cycles", "8",
            "--transient", "4", "--option", "wall_friction=1.0", "--option", "block_cycles=2",
            *common, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["runs"] == 1 and list(out["by_gamma"]) == ["7"]
    assert out["walls"]["near"]["walls"] + out["walls"]["far"]["walls"] == 2
    r = run("dem", "study", "kinks", "kinks.toml", "--gammas", "7", "--frequencies", "20",
            "--estimate", cwd=tmp_path)
    assert r.returncode == 2
    one_line_error(r.stderr, "--frequencies", "takes no frequencies")


# every study of the registry from the command line: its cost (each with the values it
# sweeps; a hopper study on a hopper), and a tiny run of those no other test runs by CLI
_STUDY_ARGS = {
    "phase_map": ("box", ["--gammas", "2", "--cycles", "12", "--transient", "4"]),
    "flights": ("box", ["--gammas", "2,3", "--cycles", "4", "--transient", "1"]),
    "convection": ("box", ["--gammas", "1.6", "--widths", "20", "--depths", "5",
                           "--option", "sweep='onset'"]),
    "shallow_bed": ("box", ["--gammas", "1,2", "--cycles", "16", "--transient", "8"]),
    "standing_waves": ("box", ["--gammas", "3", "--frequencies", "12,15"]),
    "kinks": ("box", ["--gammas", "7", "--depths", "5"]),
    "kink_spacing": ("box", ["--gammas", "7,6.8", "--widths", "40", "--depths", "5",
                             "--option", "sections=[2]"]),
    "hopper_discharge": ("hopper", ["--gammas", "1,2", "--frequencies", "20"]),
    "closed_hopper": ("hopper", ["--gammas", "1.5", "--option", "mirror=true", "--set",
                                 "exit_closed=true"]),
    "lammps_crosscheck": ("box", ["--gammas", "2,4", "--seeds", "0,1", "--option",
                                  "precondition=[20, 100]"]),
    "lammps_compaction": ("box", ["--cycles", "20", "--option", "block_cycles=5", "--option",
                                  "late=[10, 20]"]),
}


def test_every_registered_study_has_cli_arguments():
    assert set(_STUDY_ARGS) == set(__import__("dem").studies.STUDIES)


@pytest.fixture(scope="module")
def study_scenes(tmp_path_factory):
    d = tmp_path_factory.mktemp("study_scenes")
    dem_ = __import__("dem")
    dem_.Scene.preset("table_4_1", n_particles=40, width=10e-3, settle_time=0.02).to_toml(
        d / "box.toml")
    dem_.Scene.preset("table_8_1", n_particles=40, width=4e-3, overlap=0.05,
                      settle_time=0.0).to_toml(d / "hopper.toml")
    return d


@pytest.mark.parametrize("name", sorted(_STUDY_ARGS))
def test_dem_study_estimates_every_study(name, study_scenes):
    scene, args = _STUDY_ARGS[name]
    r = run("dem", "study", name, f"{scene}.toml", *args, "--estimate", cwd=study_scenes)
    assert r.returncode == 0, r.stderr
    assert "runs" in r.stderr and "core-hours" in r.stderr and r.stdout == ""


def test_dem_study_shallow_bed_and_dem_only_crosscheck_run(tmp_path):
    """Tiny runs of two studies by CLI: the shallow bed's expansion, temperature and
    drop test (JSON on stdout), and the cross-check with dem alone (no lmp needed)."""
    import json
    dem_ = __import__("dem")
    dem_.Scene.preset("table_4_1", n_particles=40, width=10e-3, settle_time=0.02).to_toml(
        tmp_path / "box.toml")
    common = ["--workers", "1", "--threads", "1", "--no-progress", "--seeds", "0"]
    r = run("dem", "study", "shallow_bed", "box.toml", "--gammas", "1,1.5,2", "--cycles", "10",
            "--transient", "6", "--option", "temperature_gammas=[1.8]", "--option",
            "temperature_cycles=2", "--option", "dilations=[0.0]", *common,
            "--store", "shallow", cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["gamma_c"] in (1.25, 1.75) and "1.8" in out["dissipated_share"]
    assert [x["dilation"] for x in out["e_eff_vs_dilation"]] == [0.0]
    dem_.Scene.preset("table_2_3", width_d=12, h0_d=8, settle_time=0.05).to_toml(
        tmp_path / "bed.toml")
    r = run("dem", "study", "lammps_crosscheck", "bed.toml", "--gammas", "2", "--cycles", "4",
            "--transient", "1", "--option", "precondition=1", "--option",
            "codes=['dem_verlet']", "--option", "contacts=false", "--option",
            "samples_per_cycle=100", *common, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["flights"]["2"]["dem_verlet"]["per_seed"][0]["n_flights"] >= 1


def _store_state(store: pathlib.Path) -> dict:
    """Every file of a study's store (its lock aside) with its bytes and mtime."""
    return {str(p.relative_to(store)): (p.read_bytes(), p.stat().st_mtime_ns)
            for p in sorted(store.rglob("*")) if p.is_file() and p.suffix != ".lock"}


def _without(value, keys: tuple):
    """A JSON value with the entries named ``keys`` left out, at any depth."""
    if isinstance(value, dict):
        return {k: _without(v, keys) for k, v in value.items() if k not in keys}
    if isinstance(value, list):
        return [_without(v, keys) for v in value]
    return value


def _run_and_resume(args: list, cwd: pathlib.Path, store: str, capsys, monkeypatch,
                    timings: tuple = ()):
    """``dem study ...`` twice into one store: the summary (stdout JSON) and the
    store's table of the first (a real subprocess); the second (``main(argv)`` in
    this process, to save an interpreter start) reruns nothing: every file of the
    store untouched, the same summary but for ``timings`` (times measured while
    summarising)."""
    import json
    r = run(*args, "--store", store, cwd=cwd)
    assert r.returncode == 0, r.stderr
    assert "core-hours" in r.stderr                      # the cost first
    summary = json.loads(r.stdout)
    before = _store_state(cwd / store)
    assert "runs.parquet" in before
    monkeypatch.chdir(cwd)
    capsys.readouterr()
    assert dcli.main([*args[1:], "--store", store]) == 0
    out = capsys.readouterr()
    assert "core-hours" in out.err
    assert _without(json.loads(out.out), timings) == _without(summary, timings)
    assert _store_state(cwd / store) == before           # nothing was rerun or rewritten
    return summary, pd.read_parquet(cwd / store / "runs.parquet")


_TINY = ["--workers", "1", "--threads", "1", "--no-progress", "--seeds", "0"]


def test_dem_study_convection_runs_and_resumes(tmp_path, capsys, monkeypatch):
    """``dem study convection`` end to end: one 60-disc Table 5.2 bed (W/d = 10,
    h0/d = 6) for 10 cycles; the cells' summary beside figs 5.1-5.2."""
    __import__("dem").Scene.preset("table_5_2", settle_time=0.1).to_toml(tmp_path / "ch5.toml")
    s, t = _run_and_resume(["dem", "study", "convection", "ch5.toml", "--gammas", "1.6",
                            "--widths", "10", "--depths", "6", "--cycles", "10", "--transient",
                            "2", "--option", "block_cycles=2", "--option",
                            "samples_per_cycle=100", *_TINY], tmp_path, "conv", capsys, monkeypatch)
    assert s["sweep"] == "cells" and s["planned"] == s["runs"] == 1 and s["failed"] == 0
    by = {n["quantity"]: n for n in s["numbers"]}
    dy = by["Delta y_w (3.3)"]
    assert dy["n_cycles"] == 8 and dy["seeds"] == [0] and math.isfinite(dy["dem"])
    assert dy["verdict"] in ("agrees", "disagrees", "inconclusive")
    assert len(t) == 1 and t["error"].isna().all()
    assert (t["width_d"].iloc[0], t["h0_d"].iloc[0], t["n_particles"].iloc[0]) == (10, 6, 60)
    assert t["dy_w_d"].iloc[0] == pytest.approx(dy["dem"], abs=1e-3)
    assert t["n_blocks"].iloc[0] == 4 and (tmp_path / t["series"].iloc[0]).exists()


def test_dem_study_hopper_discharge_runs_and_resumes(tmp_path, capsys, monkeypatch):
    """``dem study hopper_discharge`` end to end: a 60-disc Table 8.1 wedge (W_e =
    5 d), its D0 and one Gamma for 4 cycles; D and D/D0 in the summary."""
    __import__("dem").Scene.preset("table_8_1", width_d=5, n_particles=60, overlap=0.05,
                                   settle_time=0.1).to_toml(tmp_path / "hopper.toml")
    s, t = _run_and_resume(["dem", "study", "hopper_discharge", "hopper.toml", "--gammas", "2",
                            "--cycles", "4", "--transient", "1", *_TINY], tmp_path, "hd",
                           capsys, monkeypatch, timings=("model_seconds",))   # the model's, timed at summary
    assert s["runs"] == 2 and s["failed"] == 0 and list(s["by_frequency"]) == ["20"]
    f20 = s["by_frequency"]["20"]
    assert f20["d0"]["rate"] > 0 and f20["d0"]["exits"] > 0
    assert f20["table"]["gamma"] == [2.0] and f20["table"]["rate"][0] > 0
    assert f20["table"]["ratio"][0] == pytest.approx(f20["table"]["rate"][0] / f20["d0"]["rate"])
    assert sorted(t["gamma"]) == [0.0, 2.0] and t["error"].isna().all()
    assert (t["exits"] > 0).all() and set(t["role"]) == {"discharge"}


def test_dem_study_closed_hopper_runs_and_resumes(tmp_path, capsys, monkeypatch):
    """``dem study closed_hopper`` end to end: Table 8.2's closed wedge with 120
    discs for 6 cycles; the flow up the walls and down the centre (fig 8.3)."""
    __import__("dem").Scene.preset("table_8_2", n_particles=120, settle_time=0.1).to_toml(
        tmp_path / "closed.toml")
    s, t = _run_and_resume(["dem", "study", "closed_hopper", "closed.toml", "--cycles", "6",
                            "--transient", "1", "--option", "block_cycles=1", *_TINY],
                           tmp_path, "ch", capsys, monkeypatch)
    assert s["runs"] == 1 and s["failed"] == 0 and len(s["groups"]) == 1
    g = s["groups"][0]
    assert (g["gamma"], g["frequency"], g["mirror"]) == (2.0, 5.0, False)
    for k in ("up_wall", "up_left", "up_right", "centre_v"):
        assert math.isfinite(g[k]) and g[f"{k}_error"] > 0
        # the summary's flows are each run's block means (ClosedHopperResult.flows)
        blocks = json.loads(t["per_block"].iloc[0])[k]
        assert len(blocks) > 1 and g[k] == pytest.approx(sum(blocks) / len(blocks))
    assert s["estimate"] == "blocks" and g["verdict_fig_8_3"] in ("agrees", "disagrees", "inconclusive")
    assert len(t) == 1 and t["error"].isna().all() and t["cycles"].iloc[0] == 6


def test_dem_study_lammps_compaction_dem_only_runs_and_resumes(tmp_path, capsys, monkeypatch):
    """``dem study lammps_compaction`` with dem alone (no lmp in CI): a 96-disc
    Table 2.3 bed at Gamma 4.5 for 4 cycles in blocks of 2; long flight and
    coordination per block and their fit."""
    __import__("dem").Scene.preset("table_2_3", width_d=12, h0_d=8, settle_time=0.05).to_toml(
        tmp_path / "bed.toml")
    s, t = _run_and_resume(["dem", "study", "lammps_compaction", "bed.toml", "--cycles", "4",
                            "--option", "codes=['dem_verlet']", "--option",
                            "samples_per_cycle=100", "--option", "block_cycles=2", "--option",
                            "late=[2, 4]", *_TINY], tmp_path, "lc", capsys, monkeypatch)
    assert s["gamma"] == 4.5 and s["seeds"] == [0] and s["block_cycles"] == 2
    (one,) = s["runs"]
    assert (one["code"], one["seed"]) == ("dem_verlet", 0)
    assert [b["cycle"] for b in one["blocks"]] == [1, 3]
    assert all(0.0 <= b["coordination"] < 6.0 for b in one["blocks"])
    assert math.isfinite(s["fit_long_vs_coordination"]["slope"])
    assert list(t["code"]) == ["dem_verlet"] and t["error"].isna().all()
    assert t["gamma"].iloc[0] == 4.5
