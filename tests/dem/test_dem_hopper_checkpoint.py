"""A hopper run checkpointed and resumed continues exactly (issue 11): the
dem.hopper.Discharge observer's state (exit table, inventory, crossing times,
parked flags, random generator) travels with the checkpoint through
``state_dict``/``load_state_dict``, so the resumed run has the uninterrupted
run's exit table and bitwise-identical positions."""
from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

import dem
import scenes  # tests/scenes.py (on the path by conftest)
from dem import hopper as H

CYCLES = 4.0
SPC = 20


def scene(**kw):
    """A tiny vibrated open hopper (W_e = 6 d, 60 particles, springs for a 10 % overlap): it
    discharges some tens of particles a cycle."""
    return scenes.hopper_bed(**{"n_particles": 60, "width": 6e-3, "overlap": 0.1,
                                "settle_time": 0.08, "gamma": 2.0, **kw})


@pytest.fixture(scope="module")
def bed():
    return H.pour(scene(), threads=1)


def _uninterrupted(sc, bed, recycle):
    sim = H.fill_hopper(sc, bed=bed, threads=1, samples_per_cycle=SPC)
    counter = H.Discharge(recycle=recycle, seed=7)
    sim.run(CYCLES, progress=False, observers=[counter])
    return sim, counter


@pytest.mark.parametrize("recycle", [True, False])
def test_resumed_hopper_run_continues_exactly(bed, tmp_path, recycle):
    sc = scene()
    ref_sim, ref = _uninterrupted(sc, bed, recycle)
    assert len(ref.exits) > 10                     # the run discharges (the test means something)
    # the same run, stopped 7 samples past a checkpoint (so the live counter has moved on
    # and only the checkpoint's copy of its state is right), then resumed with a fresh counter
    ck = tmp_path / "hopper.npz"
    sim = H.fill_hopper(sc, bed=bed, threads=1, samples_per_cycle=SPC)
    first = H.Discharge(recycle=recycle, seed=7)
    stateless = []                                 # an observer without state beside it
    sim.run(CYCLES, progress=False,
            observers=[first, stateless.append, dem.Checkpoint(ck, every=1.0, final=False)],
            stop_after_samples=2 * SPC + 7)
    assert sim.cycle_index == 2 * SPC + 7
    with np.load(ck) as z:
        at_checkpoint = int(z["obs0_exit_count"].sum())
        assert list(z["observer_names"]) == ["dem.hopper.Discharge", "", ""]
    assert 0 < at_checkpoint < len(first.exits)    # exits before and after the checkpoint
    counter = H.Discharge(recycle=recycle, seed=7)
    # the scene that wrote the checkpoint: fill_hopper's (settle_time = 0)
    res_sim = dem.Simulation.resume(ck, sim.scene, samples_per_cycle=SPC,
                                    observers=[counter, print])
    assert res_sim.cycle_index == 2 * SPC and len(counter.exits) == at_checkpoint
    res_sim.run(CYCLES, progress=False, observers=[counter])
    assert res_sim.time == ref_sim.time
    np.testing.assert_array_equal(res_sim.positions, ref_sim.positions)
    np.testing.assert_array_equal(res_sim.velocities, ref_sim.velocities)
    pd.testing.assert_frame_equal(counter.exits, ref.exits)
    pd.testing.assert_frame_equal(counter.inventory, ref.inventory)
    np.testing.assert_array_equal(counter.exit_count, ref.exit_count)


def test_resume_without_the_counter_warns_and_a_wrong_counter_is_refused(bed, tmp_path):
    sc = scene()
    ck = tmp_path / "hopper.npz"
    sim = H.fill_hopper(sc, bed=bed, threads=1, samples_per_cycle=SPC)
    sim.run(0.5, progress=False, observers=[H.Discharge(seed=7), dem.Checkpoint(ck, every=0.5)])
    sc = sim.scene
    with pytest.warns(RuntimeWarning, match="Discharge"):
        dem.Simulation.resume(ck, sc, samples_per_cycle=SPC)
    with pytest.raises(ValueError, match="seed"):
        dem.Simulation.resume(ck, sc, samples_per_cycle=SPC, observers=[H.Discharge(seed=8)])
    with pytest.raises(ValueError, match="recycle"):
        dem.Simulation.resume(ck, sc, samples_per_cycle=SPC,
                              observers=[H.Discharge(recycle=False, seed=7)])
    # a checkpoint written without the counter holds no state for one
    ck2 = tmp_path / "plain.npz"
    sim.run_for(0.5, progress=False, observers=[dem.Checkpoint(ck2, every=0.5)])
    with pytest.raises(ValueError, match="holds the state of 0 observer"):
        dem.Simulation.resume(ck2, sc, samples_per_cycle=SPC, observers=[H.Discharge(seed=7)])
    # an edited (inconsistent) counter state is refused, naming the checkpoint
    with np.load(ck) as z:
        data = {k: z[k] for k in z.files}
    data["obs0_exit_count"] = data["obs0_exit_count"] + 1
    bad = tmp_path / "edited.npz"
    np.savez(bad, **data)
    with pytest.raises(ValueError, match="edited.npz.*inconsistent"):
        dem.Simulation.resume(bad, sc, samples_per_cycle=SPC, observers=[H.Discharge(seed=7)])


def test_discharge_state_round_trips_and_bad_states_are_refused():
    c = H.Discharge(seed=4)
    c._rng.uniform(size=5)                          # the generator has moved on
    state = c.state_dict()
    d = H.Discharge(seed=4)
    d.load_state_dict(state)
    assert d._rng.uniform() == c._rng.uniform()
    with pytest.raises(ValueError, match="lacks"):
        d.load_state_dict({k: v for k, v in state.items() if k != "rows"})
    with pytest.raises(ValueError, match="rng"):
        d.load_state_dict(dict(state, rng=np.array("not json")))
    with pytest.raises(ValueError, match="non-finite"):
        d.load_state_dict(dict(state, prev_y=np.array([np.nan]), cross=np.zeros(1),
                               parked=np.zeros(1, bool), exit_count=np.zeros(1, np.int64)))
