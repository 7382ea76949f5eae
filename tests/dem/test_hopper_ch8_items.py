"""Issue 30, chapter 8: the collapse of D/D0 across frequencies (figs 8.2, 8.6),
the closed hopper's wall asymmetry split into bed and bias (fig 8.3), and the
wall contacts of fig 8.5 -- on synthetic tables and tiny beds."""
from __future__ import annotations

import json
import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

import dem  # noqa: E402
from dem.analysis.discharge import frequency_collapse  # noqa: E402

C = math.sqrt(9.81 / 1e-3) / (2 * math.pi)      # velocity = C Gamma / f


def _table(law, freqs=(10.0, 20.0, 30.0), seeds=(0, 1, 2), gammas=(0.5, 1, 1.5, 2, 2.5, 3, 3.5)):
    rng = np.random.default_rng(1)
    rows = []
    for f in freqs:
        for s in seeds:
            for g in gammas:
                v = C * g / f
                rows.append(dict(frequency=f, seed=s, gamma=g, velocity=v,
                                 ratio=law(g, v) + 0.002 * rng.standard_normal(), error=0.002))
    return pd.DataFrame(rows)


def test_collapse_finds_the_variable_the_data_follow():
    by_v = frequency_collapse(_table(lambda g, v: 1.0 - 0.1 * v))
    assert by_v["verdict"] == "velocity collapses better"
    assert by_v["velocity"]["spread"] < 0.01 < by_v["gamma"]["spread"]
    # the velocity range every frequency covers: 30 Hz's top to 10 Hz's bottom
    assert by_v["velocity"]["low"] == pytest.approx(C * 0.5 / 10)
    assert by_v["velocity"]["high"] == pytest.approx(C * 3.5 / 30)
    by_g = frequency_collapse(_table(lambda g, v: 1.0 - 0.05 * g))
    assert by_g["verdict"] == "Gamma collapses better"
    assert by_g["gamma"]["spread"] < 0.01 < by_g["velocity"]["spread"]
    # noise alone: neither resolved, spreads at the noise level
    flat = frequency_collapse(_table(lambda g, v: 1.0))
    assert flat["verdict"] == "not resolved"
    assert flat["gamma"]["spread"] == pytest.approx(0.002, rel=0.6)
    # Gamma >= 1 only drops the points below
    assert frequency_collapse(_table(lambda g, v: 1.0), min_gamma=1.0)["gamma"]["low"] == 1.0


def test_collapse_pairs_seeds_and_needs_overlap():
    one = frequency_collapse(_table(lambda g, v: 1 - 0.1 * v, seeds=(0,)))
    assert one["verdict"] == "not resolved (one seed)" and one["gamma"]["spread_error"] is None
    with pytest.raises(ValueError, match="do not overlap"):
        frequency_collapse(_table(lambda g, v: 1.0, freqs=(1.0, 100.0), gammas=(1, 2)))


def test_study_collapse_skips_subsets_without_overlap(monkeypatch):
    """HopperDischargeResult.frequency_collapse on a study stopped part-way
    (10 Hz run up to Gamma 1.2 only, as issue 30's staged Table 8.1 runs):
    ``all`` and the pairs are computed, the Gamma >= 1 subset (one common
    Gamma) is marked not computed instead of raising; the function itself
    still raises on it."""
    full = _table(lambda g, v: 1.0 - 0.1 * v, freqs=(20.0, 30.0))
    part = _table(lambda g, v: 1.0 - 0.1 * v, freqs=(10.0,), gammas=(0.5, 1.2))
    seeds = pd.concat([full, part], ignore_index=True)
    res = dem.studies.hopper.HopperDischargeResult(pd.DataFrame(), {})
    monkeypatch.setattr(type(res), "frequencies", lambda self: [10.0, 20.0, 30.0])
    monkeypatch.setattr(type(res), "by_frequency", lambda self, method="ratios": seeds)
    c = res.frequency_collapse()
    assert c["all"]["verdict"] == "velocity collapses better"
    assert "do not overlap" in c["gamma_above_1"]["not_computed"]
    assert "velocity" in c["20_30_Hz"] and "velocity" in c["10_20_Hz"]
    with pytest.raises(ValueError, match="do not overlap"):
        frequency_collapse(seeds[seeds.frequency != 20.0], min_gamma=1.0)


def _closed(lr_plain, lr_mirrored):
    rows = []
    for s, (a, b) in enumerate(zip(lr_plain, lr_mirrored, strict=True)):
        for m, x in ((False, a), (True, b)):
            rows.append(dict(constants="printed", seed=s, mirror=m, gamma=2.0, frequency=5.0,
                             up_left_d_per_cycle=0.5 + x / 2, up_right_d_per_cycle=0.5 - x / 2,
                             up_left_error=0.02, up_right_error=0.02, error=None))
    return dem.studies.ClosedHopperResult(pd.DataFrame(rows), {})


def test_asymmetry_tells_a_bias_from_the_seeded_bed():
    bias = _closed([-1.0, -1.1, -0.9], [-1.0, -1.1, -0.9]).asymmetry("printed")
    assert bias["verdict"] == "bias" and bias["bias"] == pytest.approx(-1.0)
    assert bias["bed"] == pytest.approx(0.0) and bias["bed_resolved_seeds"] == 0
    both = _closed([-1.0, -1.1, -0.9], [-1.0, -0.9, -1.1]).asymmetry("printed")
    assert both["verdict"] == "both" and both["bed_resolved_seeds"] == 2
    bed = _closed([1.0, -0.5, 0.8], [-1.0, 0.5, -0.8]).asymmetry("printed")
    assert bed["verdict"] == "seeded bed" and bed["bias"] == pytest.approx(0.0)
    assert bed["bed_resolved_seeds"] == 3 and abs(bed["bed"]) < 2 * bed["bed_error"]
    assert bed["per_seed"]["bed"] == pytest.approx([1.0, -0.5, 0.8])
    # the propagated block error: hypot(0.02, 0.02) per difference, halved and over 3 seeds
    assert bed["bias_error"] == pytest.approx(math.hypot(0.02 * math.sqrt(2), 0.02 * math.sqrt(2))
                                              / 2 / math.sqrt(3))
    with pytest.raises(ValueError, match="mirror=True"):
        _closed([1.0], [1.0]).asymmetry("formulas")


def test_flows_take_the_block_mean_with_its_own_error():
    # one run whose whole field says -1.8 up the right wall while its five blocks
    # average +0.15 (a sparsely occupied cell the blocks do not count): the block
    # estimate is the blocks' mean and standard error, the whole one keeps -1.8
    blocks = {"up_wall": [0.1, 0.2, 0.3, 0.2, 0.2], "up_left": [0.3, 0.2, 0.3, 0.4, 0.3],
              "up_right": [-0.67, 0.68, 0.70, -0.29, 0.33], "centre_v": [-0.3] * 5}
    row = dict(constants="formulas", seed=2, mirror=False, gamma=2.0, frequency=5.0,
               up_wall_d_per_cycle=-1.0, up_left_d_per_cycle=0.29, up_right_d_per_cycle=-1.8,
               centre_v_d_per_cycle=-0.65, up_wall_error=0.02, up_left_error=0.02,
               up_right_error=0.27, centre_v_error=0.0, per_block=json.dumps(blocks),
               mean_shear_up_N=0.0, error=None)
    plain = dict(row, seed=3, per_block=json.dumps({k: [] for k in blocks}))
    res = dem.studies.ClosedHopperResult(pd.DataFrame([row, plain]), {})
    b, w = res.flows(), res.flows("whole")
    right = np.array(blocks["up_right"])
    assert b["up_right"][0] == pytest.approx(right.mean())
    assert b["up_right_error"][0] == pytest.approx(right.std(ddof=1) / math.sqrt(5))
    assert w["up_right"][0] == -1.8 and w["up_right_error"][0] == 0.27
    assert b["up_right_whole"][0] == -1.8 and w["up_right_blocks"][0] == pytest.approx(0.15)
    assert b["centre_v_error"][0] == 0.0            # five equal blocks
    # without two block values both estimates keep the whole run's number
    assert b["up_right"][1] == w["up_right"][1] == -1.8
    assert math.isnan(b["up_right_blocks"][1])
    # walls() averages the chosen estimate over the seeds
    assert res.walls()["up_right"][0] == pytest.approx((right.mean() - 1.8) / 2)
    assert res.walls("whole")["up_right"][0] == pytest.approx(-1.8)
    with pytest.raises(ValueError, match="estimate"):
        res.flows("median")


def test_plot_wall_flows_draws_each_wall_and_the_split():
    res = _closed([1.0, -0.5, 0.8], [-1.0, 0.5, -0.8])
    fig, axs = plt.subplots(1, 2)
    out = dem.plot.plot_wall_flows(res, axs, constants="printed")
    # per wall and mirror one errorbar series of three seeds; bias and bed on the right
    assert len(out[0].containers) == 4 and len(out[1].containers) == 2
    left = out[0].containers[0].lines[0].get_ydata()
    assert left == pytest.approx([1.0, 0.25, 0.9])           # 0.5 + x / 2 as settled
    bed = out[1].containers[1].lines[0].get_ydata()
    assert bed == pytest.approx([1.0, -0.5, 0.8])
    assert "seeded bed" in out[1].get_title()
    plt.close(fig)
    with pytest.raises(ValueError, match="mirror=True"):
        dem.plot.plot_wall_flows(res, constants="formulas")
    with pytest.raises(ValueError, match="constants"):
        dem.plot.plot_wall_flows(res, constants="both")
    with pytest.raises(TypeError, match="ClosedHopperResult"):
        dem.plot.plot_wall_flows(res.table)


def _bed(x, y, r):
    walls = dem.geometry.hopper_walls(0.01, 45.0, 0.02, closed=True)
    n = len(x)
    return dict(pos=np.column_stack([x, y]), vel=np.zeros((n, 2)), omega=np.zeros(n),
                radius=np.full(n, r), mass=np.ones(n), floor_y=0.0, t=0.0,
                base_offset=np.array([0.0, 0.003]), wall_a=walls.a, wall_b=walls.b,
                wall_kind=walls.kind, wall_names=np.array(walls.names))


def test_wall_contacts_by_distance_to_each_wall():
    # walls: left from (0, 0.02) to (0.02, 0); exit from (0.02, 0) to (0.03, 0); base at +3 mm
    r = 1e-3
    x = np.array([0.025, 0.025, 0.01 + 0.9 * r / math.sqrt(2) + 1e-4, 0.01 + 2 * r, 0.04])
    y = np.array([0.9 * r, 1.1 * r, 0.01, 0.01, 0.001]) + 0.003
    touch = dem.hopper.wall_contacts(_bed(x, y, r))
    assert touch["exit"].tolist() == [True, False, False, False, False]
    d_left = (x + (y - 0.003) - 0.02) / math.sqrt(2)
    assert touch["left"].tolist() == list(np.abs(d_left) < r)
    assert touch["left"][2] and not touch["left"][3]
    assert not touch["right"].any()


def test_bed_at_phases_and_its_picture():
    sc = dem.Scene.preset("table_8_2", n_particles=60, settle_time=0.05)
    snaps = dem.hopper.bed_at_phases(sc, cycles=0, phases=[0.8, 0.3], threads=1)
    assert [s["phase"] for s in snaps] == [0.3, 0.8]
    for s in snaps:
        assert s["phase_actual"] == pytest.approx(s["phase"], abs=1e-3)
        assert s["contact_counts"] == {k: int(v.sum()) for k, v in s["contacts"].items()}
    assert snaps[1]["time"] == pytest.approx(0.8 / sc.frequency, abs=1e-4)
    fig, ax = plt.subplots()
    s = dict(snaps[1])
    s["contacts"] = {k: np.zeros(60, bool) for k in s["contacts"]}
    s["contacts"]["left"][:5] = True
    dem.plot.plot_wall_contacts(s, ax)
    discs = next(c for c in ax.collections if c.get_gid() == "discs")
    fc = discs.get_facecolors()
    assert len(fc) == 60
    red = matplotlib.colors.to_rgba("C3")
    assert all(np.allclose(fc[i], red) for i in range(5)) and not np.allclose(fc[5], red)
    plt.close(fig)
    with pytest.raises(TypeError, match="snapshot"):
        dem.plot.plot_wall_contacts({"bed": None})


def test_plot_discharge_frequencies():
    t = _table(lambda g, v: 1 - 0.1 * v, seeds=(0,))
    fig, ax = plt.subplots()
    dem.plot.plot_discharge_frequencies(t, "gamma", ax)
    assert len(ax.containers) == 3          # one errorbar per frequency
    with pytest.raises(ValueError, match="x must be"):
        dem.plot.plot_discharge_frequencies(t, "phase", ax)
    plt.close(fig)


def test_collapse_range_shrinks_to_what_every_seed_covers():
    t = _table(lambda g, v: 1.0 - 0.1 * v)
    t = t[~((t["frequency"] == 10.0) & (t["seed"] == 1) & (t["gamma"] > 2.0))]   # failed runs
    c = frequency_collapse(t)
    assert c["gamma"]["high"] == 2.0 and len(c["gamma"]["per_seed"]) == 3
