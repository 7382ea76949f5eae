"""Faults the engine must survive or report (issue 12): corrupted and
mismatched checkpoints, unwritable folders, a time step past the stability
limit, ballistic flights at large Gamma, bad run options."""
from __future__ import annotations

import math
import os

import numpy as np
import pytest

import dem
import scenes  # tests/scenes.py (on the path by conftest)


def _scene(**kw):
    return scenes.shallow_bed(**{"gamma": 2.0, "settle_time": 0.0, **kw})


@pytest.fixture
def checkpoint(tmp_path):
    sc = _scene()
    sim = dem.Simulation(sc, samples_per_cycle=10, threads=1)
    ck = tmp_path / "ck.npz"
    sim.run(0.5, observers=[dem.Checkpoint(ck, every=0.1)], progress=False)
    return sc, ck


def test_checkpoint_at_other_samples_per_cycle_is_refused(checkpoint):
    sc, ck = checkpoint
    with pytest.raises(ValueError, match="samples_per_cycle"):
        dem.Simulation.resume(ck, sc, samples_per_cycle=20)


def test_truncated_checkpoint_names_the_file(checkpoint, tmp_path):
    sc, ck = checkpoint
    bad = tmp_path / "cut.npz"
    bad.write_bytes(ck.read_bytes()[:2000])
    with pytest.raises(ValueError, match="cut.npz"):
        dem.Simulation.resume(bad, sc, samples_per_cycle=10)
    junk = tmp_path / "junk.npz"
    junk.write_bytes(os.urandom(5000))
    with pytest.raises(ValueError, match="junk.npz"):
        dem.Simulation.resume(junk, sc, samples_per_cycle=10)


def _edited(ck, tmp_path, **changes):
    with np.load(ck) as z:
        data = {k: z[k] for k in z.files}
    data.update(changes)
    out = tmp_path / "edited.npz"
    np.savez(out, **data)
    return out


@pytest.mark.parametrize("edit", [
    lambda d: {"p_pos": d["p_pos"][:-1]},                                   # wrong shape
    lambda d: {"nb_partner": np.full_like(d["nb_partner"], 10 ** 6)},       # index out of range
    lambda d: {"nb_start": d["nb_start"][::-1].copy()},                     # reversed index array
    lambda d: {"cycle_index": np.array(10 ** 6)},                           # wrong cycle index
    lambda d: {"p_vel": np.full_like(d["p_vel"], np.nan)},                  # non-finite state
    lambda d: {"scene": np.array("[scene]\nn_particles = 31\n")},           # other scene
])
def test_edited_checkpoint_is_refused(checkpoint, tmp_path, edit):
    sc, ck = checkpoint
    with np.load(ck) as z:
        d = {k: z[k] for k in z.files}
    bad = _edited(ck, tmp_path, **edit(d))
    with pytest.raises(ValueError, match="checkpoint|scene"):
        dem.Simulation.resume(bad, sc, samples_per_cycle=10)


def test_unwritable_folders_fail_before_the_run(tmp_path):
    if os.geteuid() == 0:
        target = "/proc/dem_cannot_write_here"         # root may write anywhere else
    else:
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o500)
        target = str(ro / "sub")
    sim = dem.Simulation(_scene(), samples_per_cycle=10, threads=1)
    with pytest.raises(ValueError, match="Snapshots folder"):
        sim.run(1, observers=[dem.Snapshots(target, phases=[0.0])], progress=False)
    with pytest.raises(ValueError, match="Checkpoint path"):
        sim.run(1, observers=[dem.Checkpoint(os.path.join(target, "ck.npz"))], progress=False)
    assert sim.step_count == 0                            # nothing ran


@pytest.mark.parametrize("phase", [-0.1, 2 * math.pi, 7.0, float("nan")])
def test_snapshot_phase_outside_cycle_is_rejected(tmp_path, phase):
    with pytest.raises(ValueError, match="phases"):
        dem.Snapshots(tmp_path, phases=[phase])


def test_snapshots_are_named_by_cycle_and_phase_and_document_walls(tmp_path):
    sim = dem.Simulation(_scene(), samples_per_cycle=4, threads=1)
    r = sim.run(2, observers=[dem.Snapshots(tmp_path, phases=[0.0, math.pi / 2])], progress=False)
    names = sorted(os.path.basename(p) for p in r.snapshots)
    # the start (phase 0 of cycle 0), then every sample at phase 0 or pi/2 up to cycle 2
    assert names == ["snapshot_cycle000000_phase000.npz", "snapshot_cycle000000_phase090.npz",
                     "snapshot_cycle000001_phase000.npz", "snapshot_cycle000001_phase090.npz",
                     "snapshot_cycle000002_phase000.npz"]
    with np.load(r.snapshots[0]) as z:
        assert {"cycle", "phase", "wall_a", "wall_b", "wall_kind", "wall_names",
                "base_offset", "width", "periodic"} <= set(z.files)
    assert not list(tmp_path.glob("*.tmp*"))              # written atomically


def test_time_step_above_the_limit_flags_the_result():
    sc = _scene()
    sc = sc.replace(dt=3.3 * sc.stability_dt(), dt_policy="warn")
    sim = dem.Simulation(sc, samples_per_cycle=10, threads=1)
    with pytest.warns(RuntimeWarning, match="stability limit"):
        r = sim.run(2, progress=False)
    assert not r.trustworthy and any("stability" in f for f in r.flags)
    good = dem.Simulation(_scene(), samples_per_cycle=10, threads=1).run(2, progress=False)
    assert good.trustworthy, good.flags


def test_energy_bound_holds_for_a_sound_run():
    sim = dem.Simulation(_scene(settle_time=0.05), samples_per_cycle=10, threads=1)
    r = sim.run(3, progress=False)
    assert r.probes.kinetic_energy.max() < sim.energy_bound()


def test_ballistic_flight_at_large_gamma_is_not_a_blow_up():
    """Gamma = 100: a particle thrown from the base flies metres high; the
    domain is sized from the drive, and an escape message says the bound."""
    sc = _scene(gamma=100.0, n_particles=10)
    sim = dem.Simulation(sc, samples_per_cycle=10, threads=1)
    a, _, w = sim.drive
    assert sim.model.y_high > (a * w) ** 2 / (2 * 9.81)
    sim.run(4, progress=False)                             # (used to stop at cycle 3.1)
    sim.vel[0, 1] = 1e4                                    # a real escape
    with pytest.raises(dem.SimulationError, match="domain: .* m below the base to"):
        sim.run(6, progress=False)
