"""The writers a run attaches (dem.Checkpoint, dem.Snapshots; issue 25.3) and the
ends of runs and file faults of issue 31 that they own: X03 (a final checkpoint),
Ctrl-C, M08/X04 (a checkpoint path that is a folder), M17 (snapshots without
phases), M31 (the requested path in errors), F-snap (temporaries never match
*.npz), M28/L08 (the differing scene key)."""
from __future__ import annotations

import os
import signal

import numpy as np
import pytest

import dem
import scenes
from dem.io.files import atomic_savez, is_temporary, temporary_name


def _sim(**kw):
    return scenes.simulation(scenes.shallow_bed(gamma=2.0, settle_time=0.0, **kw))


def test_a_run_shorter_than_the_checkpoint_period_can_be_resumed(tmp_path):
    """X03: run(0.3) with a checkpoint every cycle used to write nothing."""
    ck = tmp_path / "ck.npz"
    sim = _sim()
    sim.run(0.3, observers=[dem.Checkpoint(ck, every=1.0)], progress=False)
    assert ck.is_file()
    back = dem.Simulation.resume(ck, sim.scene, samples_per_cycle=10, threads=1)
    assert back.cycle_index == sim.cycle_index == 3
    np.testing.assert_array_equal(back.positions, sim.positions)


def test_ctrl_c_between_samples_leaves_a_checkpoint_that_continues_bit_for_bit(tmp_path):
    ref = _sim()
    ref.run(1.0, progress=False)
    ck = tmp_path / "ck.npz"
    sim = _sim()
    calls = []
    # the caller's handler: Python's default, or SIG_IGN where the suite runs as a
    # background job of a non-interactive shell (bash ignores SIGINT there)
    before = signal.getsignal(signal.SIGINT)

    def interrupt(s):                            # Ctrl-C while the 4th sample is handled
        calls.append(s.cycle_index)
        if len(calls) == 4:
            os.kill(os.getpid(), signal.SIGINT)

    with pytest.raises(KeyboardInterrupt):
        sim.run(1.0, observers=[dem.Checkpoint(ck, every=10.0), interrupt], progress=False)
    assert calls == [1, 2, 3, 4]                  # the run stopped after the sample, whole
    assert signal.getsignal(signal.SIGINT) is before     # the caller's handler restored
    back = dem.Simulation.resume(ck, sim.scene, samples_per_cycle=10, threads=1)
    assert back.cycle_index == 4                  # the sample the interrupt came at
    back.run(1.0, progress=False)
    np.testing.assert_array_equal(back.positions, ref.positions)
    np.testing.assert_array_equal(back.velocities, ref.velocities)


def test_a_blow_up_keeps_the_last_good_checkpoint_written_at_the_start(tmp_path):
    ck = tmp_path / "ck.npz"
    sim = _sim()

    def blow_up(s):
        if s.cycle_index == 2:
            s.vel[0] = np.nan                       # the next step finds it

    with pytest.raises(dem.SimulationError) as exc:
        sim.run(1.0, observers=[dem.Checkpoint(ck, every=5.0), blow_up], progress=False)
    assert exc.value.checkpoint == str(ck)
    good = dem.Simulation.resume(ck, sim.scene, samples_per_cycle=10, threads=1)
    assert good.cycle_index == 0 and np.all(np.isfinite(good.velocities))


def test_a_checkpoint_path_that_is_a_folder_is_refused_before_the_work(tmp_path):
    """M08/X04: used to fail after a cycle with a raw IsADirectoryError."""
    (tmp_path / "ckdir").mkdir()
    sim = _sim()
    with pytest.raises(ValueError, match="Checkpoint path.*is a folder"):
        sim.run(2, observers=[dem.Checkpoint(tmp_path / "ckdir")], progress=False)
    assert sim.step_count == 0


def test_snapshots_need_phases_and_a_path():
    """M17: snapshot_dir without phases used to write nothing, silently."""
    with pytest.raises(ValueError, match="phases"):
        dem.Snapshots("snaps", phases=())
    with pytest.raises(TypeError, match="folder"):
        dem.Snapshots(None)
    with pytest.raises(ValueError, match="every"):
        dem.Snapshots("snaps", every=0)
    with pytest.raises(TypeError, match="path"):
        dem.Checkpoint(None)
    with pytest.raises(ValueError, match="every"):
        dem.Checkpoint("ck.npz", every=0.0)


def test_errors_name_the_requested_file_not_the_temporary(tmp_path):
    """M31: snapshot('no_dir/s.npz') named 'no_dir/s.npz.tmp.npz'."""
    sim = _sim()
    target = tmp_path / "no_dir" / "s.npz"
    with pytest.raises(FileNotFoundError) as exc:
        sim.snapshot(target)
    assert str(target) in str(exc.value) and ".tmp" not in str(exc.value)


def test_temporary_files_are_hidden_and_match_no_npz_glob(tmp_path):
    """F-snap, the writer's side: a kill during a write leaves at most a hidden
    '.<name>.<pid>.tmp', which no '*.npz' glob and no snapshot reader takes."""
    final = tmp_path / "snapshot_cycle000001_phase000.npz"
    tmp = temporary_name(final)
    assert tmp.parent == final.parent and tmp.name.startswith(".") and tmp.suffix == ".tmp"
    assert is_temporary(tmp) and not is_temporary(final)
    tmp.write_bytes(b"PK\x03\x04 partial")            # what a kill -9 leaves
    assert list(tmp_path.glob("*.npz")) == []
    atomic_savez(final, a=np.arange(3))               # a later write replaces nothing else
    assert sorted(p.name for p in tmp_path.glob("*.npz")) == [final.name]


def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path, monkeypatch):
    final = tmp_path / "ck.npz"
    atomic_savez(final, a=np.arange(3))
    before = final.read_bytes()

    def broken(fh, **arrays):
        fh.write(b"half")
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(np, "savez", broken)
    with pytest.raises(OSError, match="ck.npz"):
        atomic_savez(final, a=np.arange(5))
    assert final.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == ["ck.npz"]


def test_a_scene_mismatch_names_the_differing_keys(tmp_path):
    """M28/L08: 'scene does not match' without saying which key."""
    ck = tmp_path / "ck.npz"
    sim = _sim()
    sim.run(0.2, observers=[dem.Checkpoint(ck)], progress=False)
    with pytest.raises(ValueError, match=r"gamma = 2\.0 in the checkpoint, 2\.5 given"):
        dem.Simulation.resume(ck, sim.scene.replace(gamma=2.5), samples_per_cycle=10)


def test_writers_may_sit_anywhere_among_the_observers(tmp_path):
    """Stateful observers are matched in order on resume, whatever the writers'
    places in the run's list (a Discharge-like counter before or after them)."""

    class Counter:
        def __init__(self):
            self.n = np.zeros(1, np.int64)

        def __call__(self, sim):
            self.n += 1

        def state_dict(self):
            return {"n": self.n.copy()}

        def load_state_dict(self, state):
            self.n = np.asarray(state["n"]).copy()

    ck = tmp_path / "ck.npz"
    sim = _sim()
    c = Counter()
    sim.run(0.5, observers=[dem.Snapshots(tmp_path / "s"), dem.Checkpoint(ck), c],
            progress=False)
    fresh = Counter()
    dem.Simulation.resume(ck, sim.scene, samples_per_cycle=10, observers=[fresh])
    assert int(fresh.n[0]) == int(c.n[0]) == 5
