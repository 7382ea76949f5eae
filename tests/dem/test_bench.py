"""dem.bench (issue 26.5): the measures of the benchmark scripts, on synthetic
inputs with known answers (no timing is asserted)."""
from __future__ import annotations

import json
import math
import os
import shutil

import matplotlib

matplotlib.use("Agg")
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402
import pytest  # noqa: E402

from dem.bench import accuracy, engine, lammps  # noqa: E402
from dem.plot.bench import plot_bench, plot_map_vs_dem_cost, plot_speed_accuracy  # noqa: E402
from scenes import shallow_bed  # noqa: E402

FIGURES = os.path.join(os.path.dirname(__file__), "..", "..", "figures")


def _rows(bed, med: dict, spread: float = 10.0) -> list[dict]:
    """Two repeats per (code, threads) whose median is ``med[(code, threads)]``."""
    out = []
    for (code, threads), v in med.items():
        for k, x in enumerate((v - spread, v + spread)):
            out.append({"bed": bed, "code": code, "threads": threads, "repeat": k,
                        "particle_steps_per_s": x, "load_average": [1.0 + k, 1.0, 1.0]})
    return out


MED = {("dem", 1): 100.0, ("dem", 2): 180.0, ("dem_sorted", 1): 110.0, ("dem_sorted", 2): 200.0,
       ("dem_2_runs", 2): 190.0, ("lammps_granular", 1): 50.0, ("lammps_hooke_history", 1): 80.0,
       ("lammps_granular", 2): 90.0, ("lammps_hooke_history", 2): 150.0}


def test_bed_ratios_from_fixed_timings():
    r = lammps.bed_ratios(_rows("Table 2.3\nN = 1000", MED))
    assert r["lammps_best_style_1_rank"] == "hooke_history"
    assert r["dem_1_thread_vs_lammps_best_1_rank"] == pytest.approx(100 / 80)
    assert r["dem_2_threads_vs_lammps_best_2_ranks"] == pytest.approx(180 / 150)
    assert r["dem_1_thread_vs_lammps_granular_1_rank"] == pytest.approx(2.0)
    assert r["dem_sorted_2_threads_vs_lammps_best_2_ranks"] == pytest.approx(200 / 150)
    assert r["lammps_hooke_history_vs_granular_2_ranks"] == pytest.approx(150 / 90)
    assert r["dem_1_thread_ns_per_particle_step"] == pytest.approx(1e7)
    assert r["thread_speedup_2"] == pytest.approx(1.8)
    assert r["two_runs_speedup"] == pytest.approx(1.9)
    assert r["thread_speedup_of_two_runs_ceiling"] == pytest.approx(180 / 190)
    assert r["sorted_vs_unsorted_1"] == pytest.approx(1.1)
    assert r["median_particle_steps_per_s"]["dem_2_runs_2"] == pytest.approx(190.0)
    assert r["load_average_1min_range"] == [1.0, 2.0]


def test_bed_ratios_leave_out_what_is_missing():
    only = {k: v for k, v in MED.items() if not k[0].startswith("lammps")}
    r = lammps.bed_ratios(_rows("b", only))
    assert not any("lammps" in k for k in r)
    assert r["thread_speedup_2"] == pytest.approx(1.8)
    with pytest.raises(ValueError, match="columns"):
        lammps.bed_ratios([{"code": "dem"}])


def test_bed_table_keys_and_long_table():
    rows = _rows("Table 2.3\nN = 1000", MED) + _rows("10 x Table 3.1\nN = 20000", MED)
    ratios, table = lammps.bed_table(pd.DataFrame(rows))
    assert list(ratios) == ["ratios_Table_2_3", "ratios_10_x_Table_3_1"]
    assert list(table.columns) == ["bed", "quantity", "value"]
    t23 = table[table.bed == "Table_2_3"].set_index("quantity").value
    assert t23["particle_steps_per_s_dem_1"] == pytest.approx(100.0)
    assert t23["thread_speedup_2"] == pytest.approx(1.8)
    assert "lammps_best_style_1_rank" not in t23     # strings stay in the JSON only


def test_bed_key():
    assert engine.bed_key("Table 2.3\nN = 1000") == "Table_2_3"
    with pytest.raises(ValueError, match="label"):
        engine.bed_key("")


def test_loaded_ratios_from_fixed_timings():
    cases = {"1 thread": [100, 100], "default (threads=None)": [95, 97],
             "2 threads (default fallback)": [90, 110], "2 threads forced": [20, 30]}
    rows = [{"bed": "Table 3.1\nN = 2000", "case": c, "particle_steps_per_s": v}
            for c, vs in cases.items() for v in vs]
    r = engine.loaded_ratios(rows)["ratios_Table_3_1"]
    assert r["default_threads_None_vs_1_thread"] == pytest.approx(0.96)
    assert r["default_2_threads_vs_1_thread"] == pytest.approx(1.0)
    assert r["forced_2_threads_vs_1_thread"] == pytest.approx(0.25)
    assert r["worst_default_2_threads_vs_median_1_thread"] == pytest.approx(0.9)
    with pytest.raises(ValueError, match="case"):
        engine.loaded_ratios(rows[:2])


@pytest.fixture(scope="module")
def base():
    return engine.settled(shallow_bed())


def test_tiled_copies_and_state_bytes(base):
    two = engine.tiled(base, 2, 1)
    n = base.scene.n_particles
    assert two.scene.n_particles == 2 * n
    assert two.scene.width == pytest.approx(2 * base.scene.width)
    np.testing.assert_allclose(two.positions[n:, 0] - two.positions[:n, 0], base.scene.width)

    def fixed(sim):   # without the neighbour list (pairs vary): affine in the discs
        return engine.state_bytes(sim) - sum(a.nbytes for a in sim.neighbours
                                             if isinstance(a, np.ndarray))
    one, three = engine.tiled(base, 1, 1), engine.tiled(base, 3, 1)
    assert fixed(one) > 0
    assert fixed(three) - fixed(two) == fixed(two) - fixed(one) > 0
    assert fixed(two) - fixed(one) >= n * 8 * 5      # positions, velocities, spin at least
    assert engine.state_bytes(one) >= one.positions.nbytes + one.velocities.nbytes


def test_scaling_rows_are_consistent(base):
    df = engine.scaling(base, [base.scene.n_particles, 2 * base.scene.n_particles], 5,
                        lammps=False)
    assert len(df) == 2 * engine.MAX_THREADS
    assert set(df.n_particles) == {base.scene.n_particles, 2 * base.scene.n_particles}
    np.testing.assert_allclose(df.ns_per_particle_step,
                               df.seconds / (df.steps * df.n_particles) * 1e9)
    assert (df.state_bytes_per_particle > 0).all()
    with pytest.raises(ValueError, match="sizes"):
        engine.scaling(base, [], 5)


def test_lammps_input_writes_both_styles(base, tmp_path):
    for style in lammps.LAMMPS_STYLES:
        lammps.lammps_input(base, 10, str(tmp_path), style)
        text = (tmp_path / "in.bed").read_text()
        assert "run 10" in text and f"({style})" in text
        assert (tmp_path / "bed.data").read_text().count("\n") > 2 * base.scene.n_particles
    with pytest.raises(ValueError, match="style"):
        lammps.lammps_input(base, 10, str(tmp_path), "gran/hertz")


# ------------------------------------------------------------- accuracy
def test_pair_error_of_a_fine_step_is_small():
    err, spread, sec = accuracy.pair_error(100, 0.01, "leapfrog", phases=2)
    assert abs(err) < 5e-3 and spread < 5e-3 and sec > 0
    coarse, _, _ = accuracy.pair_error(5, 0.01, "leapfrog", phases=2)
    assert abs(coarse) > abs(err)


def _raw(alternations: dict, flights=(0.5,) * 12) -> pd.DataFrame:
    rows = []
    for seed, alts in alternations.items():
        rows.append({"seed": seed, "gamma": 2.0, "alternation": 0.01, "error": None,
                     "seconds": 1.0, "particle_steps": 100, "large_overlaps": 1,
                     "max_overlap": 0.02, "all_flights": list(flights), "kind": "period-1"})
        for g, a in zip(accuracy.GAMMAS_DOUBLING, alts, strict=True):
            rows.append({"seed": seed, "gamma": float(g), "alternation": a, "error": None,
                         "seconds": 1.0, "particle_steps": 100, "large_overlaps": 0,
                         "max_overlap": 0.01, "all_flights": list(flights), "kind": "period-1"})
    return pd.DataFrame(rows)


def test_summarize_locates_gamma_prime_per_seed():
    ramp = [0.0, 0.0, 0.05, 0.15, 0.2, 0.3, 0.3]      # crosses 0.1 halfway between 3.6 and 3.8
    later = [0.0, 0.0, 0.0, 0.05, 0.15, 0.3, 0.3]     # halfway between 3.8 and 4.0
    row = accuracy.summarize({"varied": "dt"}, _raw({0: ramp, 1: later}), seeds=(0, 1))
    assert json.loads(row["gamma_prime_seeds"]) == [3.7, 3.9]
    assert row["gamma_prime"] == pytest.approx(3.8)
    assert row["gamma_prime_seed_std"] == pytest.approx(np.std([3.7, 3.9], ddof=1))
    assert row["bed_flight"] == pytest.approx(0.5)
    assert row["bed_flight_cycle_spread"] == pytest.approx(0.0)
    assert row["n_runs"] == 16 and row["n_failed"] == 0 and row["large_overlaps"] == 2
    assert row["status"] == "ok"


def test_setting_shift_finds_the_setting_that_moved():
    bed = dict(n_particles=20, width=0.01)
    a, b = (accuracy.scene_for(14, 0.01, "leapfrog", **bed).to_toml(),
            accuracy.scene_for(20, 0.01, "leapfrog", **bed).to_toml())
    ramp = [0.0, 0.0, 0.05, 0.15, 0.2, 0.3, 0.3]

    def table(flight_b):
        rows = []
        for scene, fl in ((a, 0.5), (b, flight_b)):
            # three seeds, each its own flight time at Gamma 2 (a seed scatter of 0.01)
            r = pd.concat([_raw({s: ramp}, flights=(fl + 0.01 * s,) * 12) for s in range(3)])
            fl1 = [np.mean(f) for f in r.all_flights]
            rows.append(r.assign(scene=scene, mean_flight=fl1, flight_1=fl1, flight_2=np.nan,
                                 n_flight_times=1, cycle_spread=0.0, cycles=20.0,
                                 transient_cycles=8.0))
        return pd.concat(rows, ignore_index=True)
    settings = [("dt", 14, 0.01, "leapfrog", False), ("dt", 20, 0.01, "leapfrog", False),
                ("dt", 50, 0.01, "leapfrog", False)]          # no runs: left out
    t = accuracy.setting_shift(table(0.5), table(0.6), settings, **bed)
    assert list(t.steps_per_contact) == [14, 20]
    # the second setting's flights move by 10 seed sds at every Gamma: its mean flight
    # and its flight time at each of the 8 Gammas; the first setting's not at all
    gammas = [2.0, *map(float, accuracy.GAMMAS_DOUBLING)]
    assert t.below_alpha.tolist() == [0, 16] and t.moved_at.tolist() == [[], gammas]
    assert t.bed_flight_before.tolist() == pytest.approx([0.51, 0.51])
    assert t.bed_flight_after.tolist() == pytest.approx([0.51, 0.61])
    assert t.bed_flight_after_seed_std.tolist() == pytest.approx([0.01, 0.01])
    assert t.gamma_prime_before.tolist() == pytest.approx([3.7, 3.7])
    assert (t.expected_by_chance == 0.05 * t.tests).all()
    with pytest.raises(ValueError, match="no setting in common"):
        accuracy.setting_shift(table(0.5), table(0.6), settings[2:], **bed)
    with pytest.raises(ValueError, match="scene column"):
        accuracy.setting_shift(table(0.5).drop(columns="scene"), table(0.6), settings, **bed)


def test_status_of_each_class():
    ok = {"gamma_prime_seeds": "[3.7, 3.9]", "alternation_at_2": 0.0, "max_overlap": 0.01}
    assert accuracy.status_of(ok) == "ok"
    assert accuracy.status_of({**ok, "refused": "dt too large"}) == "refused"
    assert accuracy.status_of({**ok, "refused": "dt too large", "forced": True}) == "ok"
    assert accuracy.status_of({**ok, "n_failed": 1}) == "blew up"
    assert accuracy.status_of({**ok, "max_overlap": 0.2}) == "runaway overlaps"
    assert accuracy.status_of({**ok, "gamma_prime_seeds": "[3.7, null]"}) == "wrong bifurcation"
    assert accuracy.status_of({**ok, "alternation_at_2": 0.5}) == "wrong bifurcation"


def test_refused_and_labels():
    sc = accuracy.scene_for(3, 0.01, "leapfrog", True, n_particles=20, width=0.01)
    assert accuracy.refused(sc) != ""
    assert accuracy.refused(accuracy.scene_for(14, 0.01, "leapfrog", n_particles=20,
                                               width=0.01)) == ""
    assert accuracy.setting_label({"varied": "overlap", "overlap": 0.005}) == "0.5% overlap"
    assert accuracy.setting_label({"varied": "dt", "steps_per_contact": 3, "forced": True,
                                   "integrator": "verlet"}) == "τ/3(forced) verlet"


def test_seconds_per_particle_step_from_a_benchmark():
    bench = {"ratios_Table_2_3": {"median_particle_steps_per_s": {"dem_1": 2e7}}}
    sec, src = accuracy.seconds_per_particle_step(None, bench)
    assert sec == pytest.approx(5e-8) and "bench_dem.json" in src
    with pytest.raises(ValueError, match="Table 2.3"):
        accuracy.seconds_per_particle_step(None, {})


# ------------------------------------------------------------- pictures
def test_plot_bench_returns_its_axes():
    rows = _rows("Table 2.3\nN = 1000", MED)
    results = {"beds": rows, "scaling": [
        {"code": "dem", "threads": 1, "n_particles": n, "ns_per_particle_step": 10.0,
         "state_bytes_per_particle": 300.0} for n in (1000, 10000)],
        "restitution_vs_dt": [{"restitution": 0.8, "steps_per_contact": s,
                               "relative_error": 1 / s ** 2} for s in (10, 20)],
        "frictionless": [{"preset": "table_6_1", "speedup_frictionless": 1.3}]}
    ax = plot_bench(results)
    assert ax.shape == (2, 2) and len(ax[0, 0].patches) > 0
    n_lines = len(ax[0, 1].lines)
    # the thread crossover and the default's threshold as two vertical lines
    results["scaling_summary"] = {"crossover": {"n": 4000.0}, "threads_pay_from": 1500}
    ax = plot_bench(results)
    xs = sorted(ln.get_xdata()[0] for ln in ax[0, 1].lines[n_lines:])
    assert len(ax[0, 1].lines) == n_lines + 2 and xs == [1500, 4000.0]
    with pytest.raises(ValueError, match="beds"):
        plot_bench({})
    import matplotlib.pyplot as plt
    plt.close("all")


def test_plot_speed_accuracy_from_the_committed_table():
    df = pd.read_csv(os.path.join(FIGURES, "data", "speed_accuracy.csv"))
    for c in ("refused", "error_message"):
        df[c] = df[c].astype(object).where(df[c].notna(), "")
    mp = json.loads(open(os.path.join(FIGURES, "data", "map_costs.json")).read())
    assert len(plot_speed_accuracy(df, mp)) == 3
    assert len(plot_map_vs_dem_cost(df, mp)) == 2
    with pytest.raises(ValueError, match="costs"):
        plot_speed_accuracy(df, {})
    with pytest.raises(ValueError, match="axes"):
        plot_map_vs_dem_cost(df, mp, axes=[None])
    import matplotlib.pyplot as plt
    plt.close("all")


def test_head_on_pair_checks_its_input():
    with pytest.raises(ValueError, match="restitution"):
        accuracy.head_on_pair(0.0)
    with pytest.raises(ValueError, match="gap"):
        accuracy.head_on_pair(0.8, gap=-1.0)


# ------------------------------------------------------------- sorting
def test_line_order_numbers_lines_along_x():
    from dem.bench import sorting
    pos = np.array([[2.0, 0.0], [0.0, 1.0], [1.0, 0.1], [0.5, 1.2]])
    # lines 1 high from the lowest point: (0, 2) in the first, (1, 3) in the second, by x
    assert sorting.line_order(pos, 1.0).tolist() == [2, 0, 1, 3]
    # blocks 1.5 wide first: x < 1.5 before x >= 1.5
    assert sorting.line_order(pos, 1.0, 1.5).tolist() == [2, 1, 3, 0]
    with pytest.raises(ValueError, match="line"):
        sorting.line_order(pos, 0.0)


def test_renumbered_and_pair_spread(base):
    from dem.bench import sorting
    n = base.scene.n_particles
    rev = sorting.renumbered(base, np.arange(n)[::-1], 1)
    np.testing.assert_allclose(rev.positions[::-1], base.positions - base.base_offset)
    assert sorting.pair_spread(base) >= 0
    with pytest.raises(ValueError, match="order"):
        sorting.renumbered(base, np.zeros(n, int), 1)


def test_sorting_summary_from_fixed_timings():
    from dem.bench import sorting
    limit = pd.DataFrame([
        {"bed": "Table 3.1\nN = 2000", "numbering": nb, "code": "dem", "sorted": so,
         "threads": t, "particle_steps_per_s": v}
        for t in range(1, sorting.MAX_THREADS + 1)
        for nb, so, v in (("ordered", False, 100.0), ("ordered", True, 101.0),
                          ("shuffled", False, 50.0), ("shuffled", True, 98.0))])
    variants = pd.DataFrame([{"order": "as built", "threads": 1, "particle_steps_per_s": 7.0}])
    out = sorting.summary(limit, pd.DataFrame(), variants)
    assert out["order_variants_median"] == {"as built, 1 thread": 7.0}
    r = out["Table_3_1"]["threads_1"]
    assert r["gain_of_sorting_shuffled"] == pytest.approx(98 / 50)
    assert r["shuffled_sorted_vs_ordered"] == pytest.approx(0.98)
    with pytest.raises(TypeError, match="mixing"):
        sorting.summary(limit, None, variants)


# ------------------------------------------------------------- energy
def test_elastic_collisions_conserve_energy():
    from dem.bench import energy
    c = energy.collisions(2)
    for k in ("pair", "floor"):
        assert c[k]["timings"] == 2
        assert abs(c[k]["mean"]) < 1e-2 and c[k]["rms"] >= abs(c[k]["mean"]) - 1e-15
    with pytest.raises(ValueError, match="n_timings"):
        energy.collisions(0)


def test_force_free_of_a_lone_disc():
    from dem.bench import energy

    class Lone:      # what force_free reads of a simulation
        pos = np.array([[0.01, 0.01], [0.015, 0.01]])
        vel = np.array([[1.0, 0.0], [0.0, 0.0]])
        radius = np.array([0.5e-3, 0.5e-3])
        dt = 1e-6
    assert energy.force_free(Lone)
    Lone.pos = np.array([[0.01, 0.01], [0.01 + 1.0e-3 + 1e-6, 0.01]])   # 1 um apart, 4 um reach
    assert not energy.force_free(Lone)


# ------------------------------------------------------------- fields
def test_observer_cost_times_every_field_observer():
    """dem.bench.fields on a 40-disc Table 5.2 bed for 2 cycles: every observer
    called once a sample, its time counted inside the run's."""
    import dem
    from dem.bench import fields
    sc = dem.Scene.preset("table_5_2", width_d=8, h0_d=5, settle_time=0.02)
    r = fields.observer_cost(sc, cycles=2, heavy=True)
    assert r["n_particles"] == 40 and r["cycles"] == 2
    assert set(r["per_observer_ms_per_cycle"]) == {
        "long_term_velocity", "phase_velocity_6", "surface_top", "phase_velocity_all_base",
        "phase_velocity_all_com", "surface_density_all"}
    assert 0.0 < r["observer_seconds"] < r["run_seconds"]
    assert r["engine_seconds"] == pytest.approx(r["run_seconds"] - r["observer_seconds"])
    assert r["cost_fraction"] == pytest.approx(r["observer_seconds"] / r["engine_seconds"])
    sim = dem.Simulation(sc)
    light = fields.field_observers(sim)
    assert set(light) == {"long_term_velocity", "phase_velocity_6", "surface_top"}
    sim.run(1, observers=list(light.values()), progress=False)
    assert {o.calls for o in light.values()} == {sim.samples_per_cycle}
    with pytest.raises(TypeError, match="obs"):
        fields.Timed(None)


# ---- dem.bench.targets (issue 28): known answers on synthetic timings

def test_thread_crossover_is_interpolated_in_log_n():
    from dem.bench.targets import thread_crossover
    # speed-up 0.8 at 1e3 and 1.2 at 1e4: it reaches 1 half way in log N, at 10**3.5
    r = thread_crossover([1000, 10000], [8.0, 12.0], [10.0, 10.0])
    assert r["how"] == "interpolated" and r["n"] == pytest.approx(10 ** 3.5)
    assert r["speedups"] == pytest.approx([0.8, 1.2])
    # the first winning size counts, not a later dip
    r = thread_crossover([1e3, 1e4, 1e5], [1.0, 2.0, 1.0], [2.0, 1.0, 2.0])
    assert r["n"] == pytest.approx(10 ** (3 + 0.5 / 1.5))
    assert thread_crossover([1000, 2000], [2.0, 2.0], [1.0, 1.0])["how"] == \
        "at or below the smallest size"
    never = thread_crossover([1000, 2000], [1.0, 1.0], [2.0, 2.0])
    assert never["n"] is None and never["how"] == "above the largest size"


def _scaling_rows():
    """dem on 1 and 2 threads and both LAMMPS styles on 1 and 2 ranks at four sizes:
    the 2-thread speed-up is 0.5, 0.9, 1.1, 1.5 and 1.8 at 1000 ... 100000."""
    speedup = {1000: 0.5, 2000: 0.9, 10000: 1.1, 20000: 1.5, 100000: 1.8}
    rows = []
    for n, s in speedup.items():
        rows += [{"code": "dem", "threads": 1, "n_particles": n, "ns_per_particle_step": 20.0},
                 {"code": "dem", "threads": 2, "n_particles": n,
                  "ns_per_particle_step": 20.0 / s},
                 {"code": "lammps_granular", "threads": 1, "n_particles": n,
                  "ns_per_particle_step": 60.0},
                 {"code": "lammps_hooke_history", "threads": 1, "n_particles": n,
                  "ns_per_particle_step": 40.0},
                 {"code": "lammps_granular", "threads": 2, "n_particles": n,
                  "ns_per_particle_step": 30.0},
                 {"code": "lammps_hooke_history", "threads": 2, "n_particles": n,
                  "ns_per_particle_step": 25.0}]
    return rows


def test_scaling_summary_crossover_default_and_two_core_ratios():
    from dem.bench.targets import scaling_summary
    s = scaling_summary(_scaling_rows(), threads_pay_from=1500, limit=[6.0, 9.0])
    by_n = {ln["n_particles"]: ln for ln in s["sizes"]}
    assert by_n[1000]["lammps_best_1_rank_style"] == "hooke_history"
    assert by_n[1000]["dem_1_thread_vs_lammps_best_1_rank"] == pytest.approx(2.0)
    assert by_n[1000]["default_threads"] == 1 and by_n[1000]["default_vs_best"] == 1.0
    # at 2000 the default takes 2 threads, which run at 0.9x of one
    assert by_n[2000]["default_threads"] == 2
    assert by_n[2000]["default_vs_best"] == pytest.approx(0.9)
    assert by_n[1000]["dem_1_thread_over_limit"] == pytest.approx([20 / 9, 20 / 6])
    # speed-up 0.9 at 2000 and 1.1 at 10000: 1 half way in log N
    assert s["crossover"]["n"] == pytest.approx(math.sqrt(2000 * 10000))
    assert s["default_one_thread_below_crossover"] is False      # 2000 takes 2 threads
    assert scaling_summary(_scaling_rows(), 3000)["default_one_thread_below_crossover"] is True
    # two cores: 1000-2000 on dem's faster choice (1 thread: 25/20), 2e4-1e5 on 2 threads
    small, large = s["two_cores_small_beds"], s["two_cores_large_beds"]
    assert small["least_ratio"] == pytest.approx(25 / 20) and small["sizes"] == [1000, 2000]
    assert large["least_ratio"] == pytest.approx(25 / (20 / 1.5)) and large["at_n"] == 20000


def test_issue28_targets_say_met_or_missed_and_by_how_much():
    from dem.bench.targets import issue28_targets
    results = {"ratios_Table_2_3": {"dem_1_thread_vs_lammps_granular_1_rank": 2.5,
                                    "dem_1_thread_vs_lammps_hooke_history_1_rank": 2.3,
                                    "dem_1_thread_ns_per_particle_step": 24.0,
                                    "dem_best_vs_lammps_best_2_ranks": 2.2},
               "machine_limit": {"ns_per_particle_step_one_core": [6.0, 9.0]},
               "compile": {"cold_compile_s": 33.0, "cold_compile_cpu_s": 30.0},
               "loaded": {"ratios_Table_2_3": {"default_2_threads_vs_1_thread": 0.95,
                                               "default_threads_None_vs_1_thread": 1.0},
                          "ratios_Table_3_1": {"default_2_threads_vs_1_thread": 0.85,
                                               "default_threads_None_vs_1_thread": 1.0}}}
    t = issue28_targets(results, "cmd")
    g = t["Table_2_3: dem_1_thread_vs_lammps_granular_1_rank"]
    assert g["met"] is False and g["missed_by"] == pytest.approx(3.0 / 2.5)
    assert t["Table_2_3: dem_1_thread_vs_lammps_hooke_history_1_rank"]["met"] is True
    ns = t["Table_2_3: dem_1_thread_ns_per_particle_step"]
    assert ns["missed_by"] == pytest.approx(2.0) and ns["machine_limit_ns"] == [6.0, 9.0]
    assert t["Table_2_3: dem_best_vs_lammps_best_2_ranks"]["met"] is True
    assert t["Table_3_1: dem_1_thread_ns_per_particle_step"]["met"] is None   # not measured
    c = t["cold compile, wall s"]
    assert c["met"] is False and c["missed_by"] == pytest.approx(1.1) and c["command"] == "cmd"
    lo = t["loaded (one busy process per core): default_2_threads_vs_1_thread, least over beds"]
    assert lo["measured"] == 0.85 and lo["at_bed"] == "Table_3_1" and lo["met"] is False


def test_bed_ratios_record_the_machine_limit_beside_the_cost():
    r = lammps.bed_ratios(_rows("b", MED), limit=[6.0, 9.0])
    assert r["machine_limit_ns_per_particle_step"] == [6.0, 9.0]
    assert r["dem_1_thread_over_machine_limit"] == pytest.approx([1e7 / 9, 1e7 / 6])
    # two cores: dem's faster choice (2 threads, 180) against the best on 2 ranks (150)
    assert r["dem_best_vs_lammps_best_2_ranks"] == pytest.approx(180 / 150)


def test_step_breakdown_parts_add_up_on_a_tiny_bed():
    """dem.bench.profile.step_breakdown on a 40-disc bed, two chunks of a cycle:
    every part is timed, contacts are pairs less rejection, the parts and
    ``other`` add up to the measured step, and the counts are the bed's."""
    import dem
    from dem.bench.profile import PARTS, step_breakdown
    b = step_breakdown(dem.Scene.preset("table_2_3", n_particles=40, settle_time=0.01),
                       snapshots=2, inner=2, repeats=1)
    assert b["n_particles"] == 40 and len(b["snapshots"]) == 2
    for row in b["snapshots"]:
        assert set(PARTS) <= set(row)
        assert row["contacts"] == pytest.approx(row["pairs"] - row["rejection"])
        assert row["step"] == pytest.approx(row["sweep"] + row["update"] + row["rebuild"]
                                            + row["other"])
        assert all(row[k] > 0 for k in ("step", "sweep", "rejection", "pairs", "walls",
                                         "update", "one_rebuild"))
        assert 0 <= row["phase"] < 1 and row["candidate_pairs_per_particle"] > 0
    m = b["cycle_mean"]
    assert m["step"] == pytest.approx(np.mean([r["step"] for r in b["snapshots"]]))
    assert b["shares"]["update"] == pytest.approx(m["update"] / m["step"])


def test_bed_crossover_from_the_benchmark_beds():
    from dem.bench.targets import bed_crossover
    rows = []
    for bed, n, s in (("Table 2.3\nN = 1000", 1000, 0.7), ("Table 3.1\nN = 2000", 2000, 0.8),
                      ("10 x Table 3.1\nN = 20000", 20000, 1.5)):
        for threads, v in ((1, 100.0), (2, 100.0 * s)):
            rows += [{"bed": bed, "code": "dem", "threads": threads, "n_particles": n,
                      "particle_steps_per_s": v * f} for f in (0.9, 1.0, 1.1)]
        rows.append({"bed": bed, "code": "lammps_granular", "threads": 1, "n_particles": n,
                     "particle_steps_per_s": 1.0})
    b = bed_crossover(rows, 1500)
    assert [ln["n_particles"] for ln in b["beds"]] == [1000, 2000, 20000]
    assert b["beds"][1]["thread_speedup_2"] == pytest.approx(0.8)
    # 0.8 at 2000, 1.5 at 20000: 1 at 2000 * 10 ** (0.2 / 0.7)
    assert b["how"] == "interpolated" and b["n"] == pytest.approx(2000 * 10 ** (0.2 / 0.7))
    assert b["default_one_thread_where_one_is_faster"] is False       # 2000 takes 2
    assert bed_crossover(rows, 5000)["default_one_thread_where_one_is_faster"] is True
    with pytest.raises(ValueError, match="beds"):
        bed_crossover([r for r in rows if r["threads"] == 1], 1500)


def test_pass_times_on_a_tiny_bed():
    """dem.bench.profile.pass_times on a 40-disc bed: every pass is timed and
    positive, the throughput is the bed over the step, and the caller's numba
    thread count is restored."""
    import numba

    import dem
    from dem.bench.profile import pass_times
    before = numba.get_num_threads()
    r = pass_times(dem.Scene.preset("table_2_3", n_particles=40, settle_time=0.01),
                   threads=1, steps=20, repeats=1)
    assert numba.get_num_threads() == before
    assert r["n_particles"] == 40 and r["threads"] == 1 and r["steps"] == 20
    for k in ("step_us", "sweep_us", "forces_us", "update_us", "rebuild_us", "fork_join_us"):
        assert np.isfinite(r[k]) and r[k] > 0, k
    assert r["particle_steps_per_s"] == pytest.approx(40 / (1e-6 * r["step_us"]))
    assert 0 <= r["rebuilds_per_step"] <= 1
    assert r["rebuild_share_us"] == pytest.approx(r["rebuild_us"] * r["rebuilds_per_step"])


def test_chunk_times_runs_the_engines_two_chunk_pass():
    """dem.bench.profile.chunk_times on a 40-disc bed: every timing positive,
    the speed-up is in turn over parallel, the caller's thread count is
    restored; and its kernels compute the engine's force pass: both chunks in
    turn (and in parallel) from zeroed buffers give the buffers of
    integrate.sweep at the same frozen state, bit for bit."""
    import numba

    import dem
    from dem._engine import integrate
    from dem.bench import profile as P
    # settled long enough for the bed to rest on the base two steps on (contacts)
    scene = dem.Scene.preset("table_2_3", n_particles=40, settle_time=0.1)
    before = numba.get_num_threads()
    r = P.chunk_times(scene, repeats=3, steps=2)
    assert numba.get_num_threads() == before
    assert r["n_particles"] == 40
    for k in ("chunk0_us", "chunk1_us", "in_turn_us", "parallel_us"):
        assert np.isfinite(r[k]) and r[k] > 0, k
    assert r["parallel_vs_in_turn"] == pytest.approx(r["in_turn_us"] / r["parallel_us"])
    sim = P._two_chunk_bed(scene, 2)
    assert sim.neighbours.seg_chunks.shape[0] == 3                 # two chunks
    fb = sim.forces

    def zero():
        for a in (fb.force, fb.wall_force, fb.counts, fb.wall_counts):
            a[...] = 0
    zero()
    integrate.sweep(sim.particles, sim.neighbours, fb, sim.wall_arrays, sim.model,
                    sim._kernel_friction, sim.t, 0.0, True)
    want = fb.force.copy()
    assert np.abs(want).sum() > 0
    for run in (lambda a, ch: P._chunks_in_turn(1, ch, a),
                lambda a, ch: P._chunks_parallel(1, ch, a)):
        zero()
        run(P._segment_args(sim), sim.neighbours.seg_chunks)
        assert np.array_equal(fb.force, want)


def test_two_chunk_profile_on_a_tiny_bed():
    """dem.bench.profile.two_chunk_profile on a 40-disc bed: every timing
    positive and the two speed-ups the ratios of their timings."""
    import dem
    from dem.bench.profile import two_chunk_profile
    r = two_chunk_profile(dem.Scene.preset("table_2_3", n_particles=40, settle_time=0.01),
                          repeats=3)
    assert r["n_particles"] == 40 and r["shared_particles"] >= 0
    for k in ("one_chunk_step_us", "two_chunk_sweep_us", "two_chunk_step_us",
              "machine_chunk_us", "machine_in_turn_us", "machine_parallel_us"):
        assert np.isfinite(r[k]) and r[k] > 0, k
    assert r["engine_speedup"] == pytest.approx(r["one_chunk_step_us"] / r["two_chunk_step_us"])
    assert r["machine_speedup"] == pytest.approx(r["machine_in_turn_us"]
                                                 / r["machine_parallel_us"])
    assert r["machine_chunk_us"] == pytest.approx(r["machine_in_turn_us"] / 2)


def test_chunks_on_one_thread_times_both_cases_and_restores_the_probe(base):
    import dem.simulation as S
    probe = S.busy_elsewhere
    d = engine.chunks_on_one_thread([("Small bed\nN = 40", base, 1, 20)], repeats=2)
    assert S.busy_elsewhere is probe
    runs = pd.DataFrame(d["runs"])
    assert sorted(runs.case.unique()) == ["1 chunk", "2 chunks on 1 thread"]
    assert list(runs.case[:2]) == ["1 chunk", "2 chunks on 1 thread"]      # interleaved:
    assert list(runs.case[2:]) == ["2 chunks on 1 thread", "1 chunk"]      # order reversed
    r = d["Small_bed"]
    assert r["ratio"] == pytest.approx(r["median_ns_1_chunk"] / r["median_ns_chunks_on_1_thread"])
    assert (runs.ns > 0).all()


def test_targets_list_the_fallback_cost():
    from dem.bench.targets import issue28_targets
    res = {"loaded": {"chunks_on_one_thread": {"chunks": 2, "runs": [],
                                               "Table_2_3": {"ratio": 0.85},
                                               "Table_3_1": {"ratio": 0.95}}}}
    e = issue28_targets(res)["load fallback: 2 chunks on 1 OS thread vs 1 chunk, least over beds"]
    assert e["measured"] == 0.85 and e["at_bed"] == "Table_2_3" and e["met"] is False


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("valgrind") is None, reason="needs valgrind")
def test_instructions_per_particle_step_is_repeatable(tmp_path, base):
    """The callgrind count of the same steps of the same state is the same
    number twice (to a few instructions per particle-step) and positive."""
    import pathlib
    from dem.bench.instructions import instructions_per_particle_step, save_state
    import dem as _dem
    state = save_state(base, tmp_path / "state.npz")
    src = pathlib.Path(_dem.__file__).parents[1]
    kw = dict(threads=1, steps=(20, 60), cache_dir=tmp_path / "cache")
    a = instructions_per_particle_step(src, state, "table_4_1", base.scene.n_particles, **kw)
    b = instructions_per_particle_step(src, state, "table_4_1", base.scene.n_particles, **kw)
    assert a["instructions_per_particle_step"] > 50
    assert abs(a["instructions_per_particle_step"] - b["instructions_per_particle_step"]) < 2.0
