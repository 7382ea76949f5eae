"""dem.studies.KinkSpacing (issue 29.4, thesis ch. 7.1, fig 7.2): the
measurement on synthetic ramps with known kinks and spacings, the seeding of
phase-shifted sections (geometry, then a tiny bed: two kinks right after
seeding where the flat start has none), and the study's store round trip."""
from __future__ import annotations

import json

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

import dem  # noqa: E402
from dem.analysis import kinks as K  # noqa: E402
from dem.analysis import waves  # noqa: E402
from dem.studies import KinkSpacing, KinkSpacingResult  # noqa: E402
from dem.studies import kink_spacing as KS  # noqa: E402

S, F = 20, 30.0


# --------------------------------------------------------------------------- synthetic
def kinked_series(boundaries_d, width_d=400, d=1e-3, cycles=8, bin_d=5.0, noise=0.05, seed=0):
    """Floor contact of a periodic bed whose sections between successive
    ``boundaries_d`` (kink positions, in d, on bin edges) land a cycle apart."""
    rng = np.random.default_rng(seed)
    width = width_d * d
    nb = int(round(width_d / bin_d))
    bs = waves.BinSeries(width, nb, cycles, S, periodic=True)
    edges = np.arange(nb) * bin_d
    # section parity of each bin: the number of boundaries at or left of its left edge
    shifted = np.array([np.sum(np.asarray(boundaries_d) <= e) % 2 for e in edges], bool)
    t = np.arange(cycles * S) / S
    cyc = (t[:, None] + shifted[None, :]) % 2
    contact = ((cyc > 0.7) & (cyc < 1.3)).astype(float)
    contact = np.clip(contact + noise * rng.standard_normal(contact.shape), 0, 1)
    x = (np.arange(nb) + 0.5) * width / nb
    r = np.full(nb, 0.5 * d)
    for i in range(cycles * S):           # one disc per bin, on the floor when in contact
        y = np.where(contact[i] > 0.5, 0.5 * d, 3 * d)
        bs.add(np.column_stack([x, y]), np.zeros((nb, 2)), np.ones(nb), r,
               time=(i + 1) / (S * F))
    return bs.dataset(frequency=F)


def test_synthetic_ramp_gives_back_the_known_spacings():
    """A ramp whose synthetic beds hold 8 kinks (l = 50 d), then 8, then 4
    (l = 100 d), then 2 (l = 200 d), then none: the study's step measure
    finds them, and the transitions are where the count falls, with the
    spacing just before."""
    d, W, h0 = 1e-3, 400, 20
    plan = [(7.0, [0, 50, 100, 150, 200, 250, 300, 350]), (6.8, [0, 50, 100, 150, 200, 250, 300, 350]),
            (6.6, [0, 100, 200, 300]), (6.4, [100, 300]), (6.2, [])]
    steps = []
    for g, b in plan:
        st = KS._step_kinks(kinked_series(b, W, d), d)
        assert st["n_kinks"] == len(b)
        found = np.sort(np.mod(np.asarray(st["positions_over_d"]), W))
        want = np.sort(np.mod(np.asarray(b, float), W))
        if b:
            dist = np.abs((found - want + W / 2) % W - W / 2)
            assert dist.max() < 3.0                     # within a bin of where they are
        steps.append({"gamma": g, **st})
    ev = K.vanish_events([s["gamma"] for s in steps], [s["positions_over_d"] for s in steps],
                         width=W, h0=h0, periodic=True)
    assert [(e["gamma_before"], e["gamma"], e["n_before"], e["n_after"]) for e in ev] == \
        [(6.8, 6.6, 8, 4), (6.6, 6.4, 4, 2), (6.4, 6.2, 2, 0)]
    np.testing.assert_allclose([e["l_min"] for e in ev], [50, 100, 200], atol=3.0)
    np.testing.assert_allclose([e["l_mean"] for e in ev], [50, 100, 200], atol=1e-9)
    np.testing.assert_allclose([e["h0_over_l"] for e in ev], [0.4, 0.2, 0.1], rtol=0.06)


def test_gaps_events_and_fit_on_known_values():
    np.testing.assert_allclose(K.kink_gaps([300, 100], 400, True), [200, 200])
    np.testing.assert_allclose(K.kink_gaps([10, 30, 70], 100, False), [20, 40])
    assert K.kink_gaps([5.0], 100, True).size == 0
    # an irregular bed: the closest pair sets l
    ev = K.vanish_events([6.0, 5.8], [[0, 30, 200], [0]], width=400, h0=15, periodic=True)
    assert ev == [{"gamma": 5.8, "gamma_before": 6.0, "n_before": 3, "n_after": 1, "l_min": 30.0,
                   "l_mean": pytest.approx(400 / 3), "h0_over_l": 0.5}]
    # kinks that appear, or a single kink vanishing, are no transition with a spacing
    assert K.vanish_events([6.0, 5.8, 5.6], [[50], [50, 90], [50, 90]], width=100, h0=10,
                           periodic=False) == []
    # the fit: points on the experiments' line come back exactly
    g = np.array([4.5, 5.0, 5.5, 6.0, 7.0])
    fit = K.spacing_fit(g, 0.27 * (g - 4.0))
    assert fit["slope"] == pytest.approx(0.27) and fit["intercept"] == pytest.approx(-1.08)
    assert fit["gamma_at_zero"] == pytest.approx(4.0) and fit["slope_se"] == pytest.approx(0, abs=1e-9)
    noisy = K.spacing_fit(g, 0.27 * (g - 4.0) + np.array([0.02, -0.02, 0.01, -0.01, 0.0]))
    assert 0 < noisy["slope_se"] < 0.05 and abs(noisy["gamma_at_zero"] - 4.0) < 3 * noisy["gamma_at_zero_se"]
    two = K.spacing_fit([5.0, 6.0], [0.3, 0.5])
    assert two["slope"] == pytest.approx(0.2) and two["slope_se"] is None
    assert K.spacing_fit([5.0, 5.0], [0.3, 0.4])["slope"] is None
    assert K.spacing_fit([], [])["n"] == 0
    for bad in (dict(gamma=[5.0], h0_over_l=[0.1, 0.2]), dict(gamma=[5.0, np.nan], h0_over_l=[0.1, 0.2])):
        with pytest.raises(ValueError, match="gamma"):
            K.spacing_fit(**bad)
    with pytest.raises(ValueError, match="positions"):
        K.kink_gaps([500.0], 400, True)
    with pytest.raises(ValueError, match="positions"):
        K.vanish_events([6.0, 5.8], [[0, 100]], width=400, h0=10, periodic=True)


# --------------------------------------------------------------------------- seeding geometry
def lattice(nx=20, ny=6, d=1e-3, lift=0.0):
    x, y = np.meshgrid((np.arange(nx) + 0.5) * d, (np.arange(ny) + 0.5) * d + lift)
    pos = np.column_stack([x.ravel(), y.ravel()])
    n = len(pos)
    return {"positions": pos, "velocities": np.zeros((n, 2)), "spins": np.zeros(n),
            "diameters": np.full(n, d)}


def overlaps(pos, r, width, periodic):
    dx = pos[:, None, 0] - pos[None, :, 0]
    if periodic:
        dx = (dx + width / 2) % width - width / 2
    dist = np.hypot(dx, pos[:, None, 1] - pos[None, :, 1])
    np.fill_diagonal(dist, np.inf)
    return (r[:, None] + r[None, :] - dist).max()


def test_lift_overlaps_lifts_the_upper_disc_until_they_touch():
    d = 1e-3
    pos = np.array([[0.5e-3, 0.5e-3], [0.8e-3, 0.9e-3], [5e-3, 0.5e-3]])
    out, n = KS.lift_overlaps(pos, np.full(3, d / 2), width=10e-3, periodic=False, d=d)
    assert n == 1 and np.array_equal(out[[0, 2]], pos[[0, 2]]) and out[1, 0] == pos[1, 0]
    assert np.hypot(*(out[1] - out[0])) == pytest.approx(d, rel=1e-5)
    # across the seam of a periodic bed, and a cascade up a column
    pos = np.array([[0.2e-3, 0.5e-3], [9.9e-3, 0.6e-3], [9.9e-3, 1.5e-3]])
    out, n = KS.lift_overlaps(pos, np.full(3, d / 2), width=10e-3, periodic=True, d=d)
    assert n == 2 and overlaps(out, np.full(3, d / 2), 10e-3, True) <= 0.002 * d + 1e-12
    assert np.all(out[:, 1] >= pos[:, 1])
    # a packing without overlaps is left alone
    lat = lattice()["positions"]
    same, n = KS.lift_overlaps(lat, np.full(len(lat), 0.499e-3), width=20e-3, periodic=True, d=d)
    assert n == 0 and np.array_equal(same, lat)


def test_seed_sections_alternates_the_two_states_without_overlaps():
    d, W = 1e-3, 20e-3
    a, b = lattice(), lattice(lift=0.37e-3)          # b: the bed higher up (in flight)
    b["positions"][:, 0] += 0.3e-3                  # and moved sideways: the seams overlap
    b["velocities"][:] = [0.0, 0.3]
    out = KS.seed_sections(a, b, width=W, sections=4, periodic=True, d=d)
    x = a["positions"][:, 0]
    np.testing.assert_array_equal(out["from_b"], (np.floor(x / (W / 4)) % 2) == 1)
    np.testing.assert_allclose(out["boundaries"], [0, 5e-3, 10e-3, 15e-3])
    assert np.all(out["velocities"][out["from_b"], 1] == 0.3)
    assert np.all(out["velocities"][~out["from_b"], 1] == 0.0)
    assert overlaps(out["positions"], out["diameters"] / 2, W, True) <= 0.002 * d + 1e-12
    assert 0 < out["lifted"] < len(x) / 2        # only near the seams
    walls = KS.seed_sections(a, b, width=W, sections=3, periodic=False, d=d)
    np.testing.assert_allclose(walls["boundaries"], [W / 3, 2 * W / 3])
    with pytest.raises(ValueError, match="sections"):
        KS.seed_sections(a, b, width=W, sections=3, periodic=True, d=d)
    with pytest.raises(ValueError, match="b must"):
        KS.seed_sections(a, lattice(nx=10), width=W, sections=2, periodic=True, d=d)


# --------------------------------------------------------------------------- a tiny bed
def tiny_bed(width_d=40, h0_d=10):
    return dem.Scene.preset("table_7_1", width_d=width_d, h0_d=h0_d, frequency=30.0,
                            settle_time=0.1)


def test_a_tiny_seeded_bed_shows_two_kinks_right_after_seeding():
    """W/d = 40, h0/d = 10 at Gamma = 6, 30 Hz: 12 cycles from the flat bed, two
    sections a cycle apart, then 4 cycles: the two seeded kinks are there,
    about half the bed apart."""
    bed = tiny_bed()
    row = KS.run_point(bed.to_toml(), [6.0], 0, 2, 4, 4, 6.0, 12, 40, 10)
    step = json.loads(row["steps"])[0]
    assert row["seeded_kinks"] == 2 and json.loads(row["seeded_positions_over_d"]) == [0.0, 20.0]
    assert step["n_kinks"] == 2
    gaps = K.kink_gaps(step["positions_over_d"], 40, True)
    assert gaps.min() > 10                          # the seeded pair, not a narrow new one
    assert row["events"] == "[]" and row["n_particles"] == bed.n_particles
    assert json.loads(row["engine_flags"]) == []


@pytest.mark.slow
def test_the_same_tiny_bed_from_a_flat_start_has_no_kink():
    """The control: the flat start (:class:`dem.studies.Kinks`'s run) over the
    same 17 cycles, kinks over the same last 4: none."""
    from dem.studies import kinks as flat
    bed = tiny_bed()
    assert flat.run_point(bed.to_toml(), 6.0, 0, 17, 13, 40, 10)["n_kinks"] == 0


@pytest.fixture(scope="module")
def ramp_done(tmp_path_factory):
    """A two-step ramp on a bed too small for physics (W/d 20, h0/d 4): the
    plumbing of the study, its store and its result."""
    store = tmp_path_factory.mktemp("ks")
    bed = dem.Scene.preset("table_7_1", width_d=20, h0_d=4, frequency=30.0, settle_time=0.05)
    study = KinkSpacing(bed, gammas=[6.0, 5.0], seeds=(0,), sections=(2,), cycles=4, record=4,
                        seed_cycles=2, stop_when_gone=False)
    return study, store, study.run(store, workers=1, threads=1, progress=False)


def test_the_study_runs_a_ramp_into_its_store_and_reads_it_back(ramp_done, tmp_path):
    study, store, result = ramp_done
    assert result.table["error"].isna().all() and len(result.table) == 1
    ramp = result.ramps()[0]
    assert [s["gamma"] for s in ramp["steps"]] == [6.0, 5.0]
    assert ramp["seeded_kinks"] == 2 and ramp["W_over_d"] == 20 and ramp["h0_over_d"] == 4
    steps = result.steps()
    assert list(steps["gamma"]) == [6.0, 5.0] and set(steps["sections"]) == {2}
    s = result.summary()
    assert s["ramps"] == 1 and s["failed"] == 0 and list(s["beds"]) == ["W20_h4"]
    assert set(s["beds"]["W20_h4"]["kinks_by_gamma"]) == {"6", "5"}
    assert s["n_events"] == len(result.events()) == len(ramp["events"])
    assert s["fit"]["thesis"]["experiments"]["slope"] == 0.27
    assert s["fit_mean_spacing"]["n"] == s["n_events"]
    first = ramp["steps"][0]["n_kinks"]
    assert len(s["unstable_at_seeding"]) == int(first < 2)
    ser = result.series(0)
    assert {"step00", "step01", "final"} <= set(ser)
    assert ser["step01"].sizes["time"] == 4 * S
    # the stored bins give the table's kinks again
    again = KS._step_kinks(ser["step01"], study.scene.d_mean)
    assert again["n_kinks"] == ramp["steps"][1]["n_kinks"]
    final = dem.io.export.read_snapshot(ser["final"])
    assert len(final.positions) == study.scene.n_particles
    # a second run reads the ramp back; save/load keeps the summary
    back = study.run(store, workers=1, threads=1, progress=False)
    pd.testing.assert_series_equal(back.table["seconds"], result.table["seconds"])
    loaded = KinkSpacingResult.load(result.save(tmp_path / "ks.json"))
    assert loaded.summary() == json.loads(json.dumps(s, default=float))
    assert study.collect(store).summary()["ramps"] == 1
    if result.events().empty:
        with pytest.raises(ValueError, match="vanished"):
            result.plot()
    else:
        assert result.plot() is not None
    plt.close("all")
    with pytest.raises(ValueError, match="index"):
        result.series(3)


def test_the_plan_and_its_cost():
    bed = dem.Scene.preset("table_7_1", width_d=400, h0_d=10, frequency=30.0)
    st = KinkSpacing(bed, gammas=[7.0, 6.8, 6.6], seeds=(0, 1), sections=(8, 16), cycles=20)
    plan = st.plan()
    assert [(p["seed"], p["sections"]) for p in plan.points] == [(0, 8), (0, 16), (1, 8), (1, 16)]
    assert plan.cycles == [12 + 1 + 3 * 20] * 4
    assert all(p["gammas"] == [7.0, 6.8, 6.6] for p in plan.points)
    est = st.estimate(workers=1)
    steps = dem.studies.base.steps_of(bed, 73, 20)
    assert est.particle_steps == pytest.approx(4 * bed.n_particles * steps)
    deep = KinkSpacing(bed, gammas=[7.0], depths=(10, 20))
    assert deep.estimate().particle_steps == pytest.approx(
        3 * KinkSpacing(bed, gammas=[7.0]).estimate().particle_steps, rel=1e-3)
    assert "kink_spacing" in dem.studies.STUDIES


@pytest.mark.parametrize("kw, match", [
    (dict(gammas=[6.0, 6.2]), "descending"), (dict(gammas=[6.0, 6.0]), "descending"),
    (dict(gammas=[]), "gammas"), (dict(seeds=()), "seeds"), (dict(sections=(3,)), "even"),
    (dict(sections=(1,)), "sections"), (dict(sections=(20,)), "at least 10"),
    (dict(sections=()), "sections"), (dict(sections="2"), "sections"),
    (dict(cycles=3), "cycles"), (dict(record=3), "record"), (dict(cycles=6, record=8), "record"),
    (dict(seed_gamma=0.0), "seed_gamma"), (dict(seed_gamma=np.nan), "seed_gamma"),
    (dict(seed_cycles=1), "seed_cycles"), (dict(samples_per_cycle=10), "samples_per_cycle"),
    (dict(widths=[0.0]), "widths"),
])
def test_bad_input(kw, match):
    args = dict(gammas=[6.0], seeds=(0,), sections=(2,), cycles=8, record=4)
    args.update(kw)
    with pytest.raises(ValueError, match=match):
        KinkSpacing(tiny_bed(), **args)
    with pytest.raises(TypeError, match="stop_when_gone"):
        KinkSpacing(tiny_bed(), gammas=[6.0], stop_when_gone="yes")
    with pytest.raises(TypeError, match="scene"):
        KinkSpacing("table_7_1", gammas=[6.0])


def test_the_result_from_a_known_table():
    """A hand-made ramp (16 seeded, 8 at the first step, then 8 -> 4 -> 2): the
    events, both fits, the spacing that did not last at seeding."""
    def step(g, pos):
        return {"gamma": g, "n_kinks": len(pos), "positions_over_d": pos,
                "spacing_over_d": 400 / len(pos) if pos else None, "period_two_bins": 70}
    steps = [step(7.0, list(range(0, 400, 50))), step(6.0, list(range(0, 400, 50))),
             step(5.0, [0, 100, 200, 300]), step(4.5, [0, 200])]
    ev = K.vanish_events([s["gamma"] for s in steps], [s["positions_over_d"] for s in steps],
                         width=400, h0=20, periodic=True)
    row = {"width_d": 400.0, "h0_d": 20.0, "seed": 0, "sections": 16, "seeded_kinks": 16,
           "lifted": 3, "n_particles": 8000, "periodic": True, "cycles": 20, "record": 8,
           "seed_gamma": 7.0, "engine_flags": "[]", "steps": json.dumps(steps),
           "events": json.dumps(ev), "lowest_gamma_with_kinks": 4.5, "seconds": 1.0,
           "error": None}
    res = KinkSpacingResult(pd.DataFrame([row]), {})
    e = res.events()
    np.testing.assert_allclose(e["l_min"], [50, 100])
    np.testing.assert_allclose(e["h0_over_l"], [0.4, 0.2])
    np.testing.assert_allclose(e["h0_over_l_mean"], [0.4, 0.2])
    s = res.summary()
    assert s["fit"]["slope"] == pytest.approx(0.4) and s["fit"]["gamma_at_zero"] == pytest.approx(4.0)
    assert s["fit_mean_spacing"]["slope"] == pytest.approx(0.4)
    assert s["unstable_at_seeding"] == [{"seed": 0, "sections": 16, "W_over_d": 400,
                                         "h0_over_d": 20, "gamma": 7.0, "seeded_kinks": 16,
                                         "n_kinks_first": 8, "l_seeded": 25.0,
                                         "h0_over_l": 0.8}]
    assert s["beds"]["W400_h20"]["kinks_by_gamma"]["5"] == {"seed0_sections16": 4}
    assert list(res.steps()["min_gap_over_d"]) == [50.0, 50.0, 100.0, 200.0]
    assert res.plot() is not None
    plt.close("all")
    assert s["fit_by_depth"] == {}                      # one depth: no per-depth fits
    # the same ramp at h0/d = 40 (h0/l twice as large at the same Gamma): the
    # combined result fits each depth alone (slope 0.4 and 0.8, zero at 4.0)
    ev40 = K.vanish_events([s_["gamma"] for s_ in steps], [s_["positions_over_d"] for s_ in steps],
                           width=400, h0=40, periodic=True)
    deep = KinkSpacingResult(pd.DataFrame([{**row, "h0_d": 40.0, "events": json.dumps(ev40)}]),
                             {})
    both = KinkSpacingResult.combine([res, deep])
    assert len(both.table) == 2 and both.params["combined"] == 2
    by = both.summary()["fit_by_depth"]
    assert set(by) == {"20", "40"}
    assert by["20"]["slope"] == pytest.approx(0.4) and by["40"]["slope"] == pytest.approx(0.8)
    assert by["40"]["gamma_at_zero"] == pytest.approx(4.0)
    assert len(both.plot().lines) == 2 + 2 + 1         # two depths, two laws, the fit
    plt.close("all")
    with pytest.raises(TypeError, match="results"):
        KinkSpacingResult.combine([res, "x"])
    with pytest.raises(TypeError, match="results"):
        KinkSpacingResult.combine([])
