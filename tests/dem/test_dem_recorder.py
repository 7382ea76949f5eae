"""dem.PhenomenaRecorder (issue 26.2): one observer records a run for the fig 3.8
phenomena; its result equals the detectors assembled by hand on the same run."""
from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

import dem
from dem import fields, measure, waves


@pytest.fixture(scope="module")
def walled_run():
    sc = dem.Scene.preset("table_3_1", width_d=20, h0_d=5, gamma=2.5, settle_time=0.05)
    sim = dem.Simulation(sc, samples_per_cycle=20, threads=1)
    cycles, transient = 12, 4
    rec = dem.PhenomenaRecorder.for_simulation(sim, cycles=cycles, transient=transient)
    # the same detectors by hand, built the same way, in the same run
    bins = waves.BinSeries.for_simulation(sim, cycles - transient, start_cycle=transient)
    prof = fields.SurfaceProfile.for_simulation(sim, keep=True, start_cycle=transient)
    ltv = fields.LongTermVelocity.for_simulation(sim, start_cycle=transient, block_cycles=4)
    res = sim.run(cycles, observers=[rec, bins, prof, ltv], progress=False)
    return sim, res, rec, (bins, prof, ltv), transient


def test_recorded_flights_are_those_of_the_probes(walled_run):
    sim, res, rec, _, transient = walled_run
    weight = float(sim.masses.sum() * sim.scene.gravity)
    fl = measure.detect_flights(res.probes["time"], res.probes["floor_normal"], weight,
                                sim.scene.frequency)
    fl = fl[fl["cycle"] >= transient].reset_index(drop=True)
    pd.testing.assert_frame_equal(rec.flights(), fl)
    assert len(fl) >= 4                       # Gamma = 2.5: the bed flies every cycle


def test_phenomena_equal_the_detectors_assembled_by_hand(walled_run):
    sim, res, rec, (bins, prof, ltv), transient = walled_run
    found = rec.phenomena()
    weight = float(sim.masses.sum() * sim.scene.gravity)
    fl = measure.detect_flights(res.probes["time"], res.probes["floor_normal"], weight,
                                sim.scene.frequency)
    fl = fl[fl["cycle"] >= transient]
    series = bins.dataset()
    peaks = waves.subharmonic_peaks(waves.bin_spectra(series))
    conv = fields.wall_convection(ltv.dataset(), blocks=ltv.blocks())
    ph = waves.classify_phenomena(convection=conv, mound=fields.mound(prof.dataset()),
                                  peaks=peaks, surface=waves.surface_waves(prof.dataset()),
                                  flights=fl, kinks=waves.kinks(series), cycles=8,
                                  standing=waves.standing_wave(
                                      prof.dataset(), min_amplitude=waves.STANDING_AMPLITUDE_D
                                      * sim.scene.d_mean))
    assert found.flags == ph.flags
    assert found.flags["standing_f2"] in (True, False) and found.standing is not None
    assert found.evidence.keys() == ph.evidence.keys()
    for k, v in ph.evidence.items():
        assert found.evidence[k] == v or (v is not None and np.isnan(v) and np.isnan(found.evidence[k]))
    assert found.convection is not None and found.mound is not None


def test_summary_record_and_plot(walled_run):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    *_, rec, _, _ = walled_run
    found = rec.phenomena()
    s = found.summary()
    assert list(s["phenomenon"]) == list(waves.PHENOMENA)
    conv = s.set_index("phenomenon").loc["convection"]
    assert conv["detected"] == found.flags["convection"] and "dy_w =" in conv["evidence"]
    d = found.to_dict()
    json.dumps(d)                                            # JSON-able
    ft = found.flight_times()
    assert ft["n"] == len(found.flights) and ft["median"] == pytest.approx(
        np.median(found.flights["flight_time"]))
    assert set(found.datasets()) == {"series", "profile", "field_blocks"}
    axes = found.plot()
    assert len(axes) == 3 and axes[0].get_title().startswith("present:")
    plt.close("all")
    with pytest.raises(ValueError, match="three Axes"):
        found.plot(axes=[axes[0]])


def test_a_periodic_bed_has_no_wall_convection():
    sc = dem.Scene.preset("table_6_1", width_d=40, h0_d=4, gamma=2.5, settle_time=0.02)
    sim = dem.Simulation(sc, samples_per_cycle=20, threads=1)
    rec = dem.PhenomenaRecorder.for_simulation(sim, cycles=10, transient=2)
    assert rec.velocity is None
    sim.run(10, observers=[rec], progress=False)
    found = rec.phenomena()
    assert found.flags.get("convection") is None and found.mound is None


def test_bad_input_and_use_before_a_run():
    sim = dem.Simulation(dem.Scene.preset("table_4_1", n_particles=20, width=10e-3,
                                          settle_time=0.0), samples_per_cycle=20, threads=1)
    for kw, name in ((dict(cycles=5, transient=5), "transient"), (dict(cycles=0, transient=0), "cycles"),
                     (dict(cycles=5, transient=-1), "transient"),
                     (dict(cycles=5, transient=1, block_cycles=0), "block_cycles"),
                     (dict(cycles=2.5, transient=1), "cycles")):
        with pytest.raises(ValueError, match=name):
            dem.PhenomenaRecorder.for_simulation(sim, **kw)
    rec = dem.PhenomenaRecorder.for_simulation(sim, cycles=5, transient=1)
    with pytest.raises(ValueError, match="nothing recorded"):
        rec.phenomena()


def test_a_resumed_recorder_gives_the_uninterrupted_phenomena(tmp_path):
    """The recorder is checkpointed with the run (its floor samples and its parts'
    states): stopped past a checkpoint, resumed with a fresh recorder, it ends with
    the same flags, evidence and flights as an uninterrupted run."""
    sc = dem.Scene.preset("table_3_1", width_d=16, h0_d=4, gamma=2.5, settle_time=0.05)
    ref_sim = dem.Simulation(sc, samples_per_cycle=20, threads=1)
    ref = dem.PhenomenaRecorder.for_simulation(ref_sim, cycles=10, transient=2)
    ref_sim.run(10, observers=[ref], progress=False)
    ck = tmp_path / "ck.npz"
    sim = dem.Simulation(sc, samples_per_cycle=20, threads=1)
    rec = dem.PhenomenaRecorder.for_simulation(sim, cycles=10, transient=2)
    sim.run(10, observers=[rec, dem.Checkpoint(ck, every=1.0, final=False)], progress=False,
            stop_after_samples=5 * 20 + 7)                  # "killed" past cycle 5's checkpoint
    fresh_sim = dem.Simulation(sc, samples_per_cycle=20, threads=1)
    fresh = dem.PhenomenaRecorder.for_simulation(fresh_sim, cycles=10, transient=2)
    back = dem.Simulation.resume(ck, sim.scene, samples_per_cycle=20, threads=1,
                                 observers=[fresh])
    back.run(10, observers=[fresh], progress=False)
    a, b = ref.phenomena(), fresh.phenomena()
    assert a.flags == b.flags
    pd.testing.assert_frame_equal(a.flights, b.flights)
    assert json.dumps(a.to_dict(), sort_keys=True) == json.dumps(b.to_dict(), sort_keys=True)
