"""DEM speed against accuracy, and the map against the DEM (issue 4).

Error against cost for the time step (tau/3 ... tau/100 of the contact
duration tau), the stiffness (allowed overlap 0.1 % ... 5 %) and the
integrator (leap-frog vs velocity Verlet), measured on

(a) the restitution of one head-on pair (e = 0.8) against the one asked for;
(b) the flight time of a deep bed at Gamma = 2 against the map's inelastic
    ball (e = 0, thesis ch. 7.2);
(c) the bed's period-doubling Gamma'_1, located per seed where the odd/even
    flight alternation first exceeds 0.1 T on Gamma = 3.2 ... 4.4.

The bed is the Table 3.1 scene at h0/d = 10, W/d = 40 (400 particles), three
seeds, 20 cycles after a 6-cycle transient, so that every setting gets the
same statistics. Failures are marked: a time step the scene refuses (above
its stability limit; such steps are also forced with ``dt_policy="warn"`` to
show what happens), runs that blow up, runaway overlaps (contact-steps above
3 % of a radius), and a wrong bifurcation (no period-1 at Gamma = 2, or no
doubling found).

Cost is counted in particle-steps (machine independent) and in the measured
single-core seconds of each run (the sweep runs one point per core).

Writes ``data/speed_accuracy.csv`` (one row per setting),
``data/speed_accuracy_raw.parquet`` (every run; resumable),
``fig_dem_speed_accuracy.png`` and ``fig_map_vs_dem_cost.png``.
Run: ``python figures/fig_dem_speed_accuracy.py [--plot-only]`` (about 30 min
on two cores; ``--plot-only`` re-reads the bed runs and redoes only the pairs;
``--redraw`` only redraws both figures from ``data/speed_accuracy.csv`` and
``data/map_costs.json``).
"""
from __future__ import annotations

import json
import sys
import time

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

import bounceball as bb
import dem
from _common import HERE, head_on_pair, save
from dem.analysis.compare import run_kinds
from dem.analysis.measure import ALTERNATION_LEVEL as ALT, first_crossing

H0, WIDTH_D = 10, 40
BED = dict(n_particles=H0 * WIDTH_D, width=WIDTH_D * 1e-3)
GAMMA_FLIGHT = 2.0
GAMMAS_DOUBLING = np.round(np.arange(3.2, 4.41, 0.2), 2)
SEEDS = (0, 1, 2)
CYCLES, TRANSIENT = 20, 6
E_PAIR = 0.8

# (varied, steps per contact, overlap, integrator, forced)
SETTINGS = ([("dt", f, 0.01, "leapfrog", f < 10) for f in (3, 5, 10, 14, 20, 50, 100)]
            + [("dt", f, 0.01, "verlet", False) for f in (10, 14, 20)]
            + [("overlap", 14, o, "leapfrog", False) for o in (0.001, 0.005, 0.02, 0.05)])
REFERENCE = ("dt", 100, 0.01, "leapfrog")


def label(row) -> str:
    if row["varied"] == "overlap":
        return f"{row['overlap']:.1%} overlap"
    return f"τ/{row['steps_per_contact']}{'(forced)' if row.get('forced') else ''} {row['integrator']}"


def seconds_per_particle_step() -> tuple[float, str]:
    """Cost of one particle-step on one idle core: from the DEM benchmark
    (``bench_dem.json``, Table 2.3 scene: the same contact laws and walls)
    when it exists, else timed here on the default setting."""
    bench = HERE / "bench_dem.json"
    if bench.exists():
        t23 = json.loads(bench.read_text())["table_2_3"]
        return 1.0 / t23["particle_steps_per_s"], "bench_dem.json (Table 2.3, one core)"
    sc = scene_for(14, 0.01, "leapfrog", False).replace(gamma=GAMMA_FLIGHT)
    sim = dem.Simulation(sc)
    sim.run(1)   # settle, compile
    res = sim.run(2)
    return res.seconds / (res.steps * sc.n_particles), "timed here (default setting)"


def scene_for(steps_per_contact, overlap, integrator, forced):
    c = dem.contact_parameters(0.8, overlap=overlap)
    return dem.Scene.preset("table_3_1", overlap=overlap, dt=c.duration / steps_per_contact,
                            integrator=integrator, dt_policy="warn" if forced else "raise", **BED)


def refused(steps_per_contact, overlap, integrator) -> str:
    """The scene's own verdict on this dt with the default policy ('' = accepted)."""
    try:
        scene_for(steps_per_contact, overlap, integrator, False).validate()
        return ""
    except ValueError as exc:
        return str(exc).split(",")[0]


RAW = HERE / "data" / "speed_accuracy_raw.parquet"
PHASES = 8   # entry timings of the head-on pair within a step


def pair_error(spc, ov, integ) -> tuple[float, float, float]:
    """Restitution error of a head-on pair, mean and spread over PHASES entry
    timings within a step (the error depends on where in a step the contact
    begins), and the wall time of one collision."""
    dt = dem.contact_parameters(E_PAIR, overlap=ov).duration / spc
    v0 = 1000 * 0.5e-3
    errs, secs = [], []
    for k in range(PHASES):
        gap = (0.001 + v0 * dt * k / PHASES / 1e-3)   # in diameters (1 mm)
        e_meas, _, sec = head_on_pair(E_PAIR, overlap=ov, integrator=integ, dt=dt, gap=gap)
        errs.append(e_meas / E_PAIR - 1)
        secs.append(sec)
    return float(np.mean(errs)), float(np.std(errs)), float(np.mean(secs))


def summarize(row: dict, raw: pd.DataFrame) -> dict:
    """Bed results of one setting from its runs (``raw``: rows of that scene)."""
    bad = raw[raw.error.notna()]
    ok = raw[raw.error.isna()]
    row["n_runs"], row["n_failed"] = len(raw), len(bad)
    row["error_message"] = bad.error.iloc[0][:80] if len(bad) else ""
    row["seconds_per_run"] = float(ok.seconds.mean()) if len(ok) else np.nan
    row["particle_steps_per_run"] = float(ok.particle_steps.mean()) if len(ok) else np.nan
    row["large_overlaps"] = int(ok.large_overlaps.sum()) if len(ok) else 0
    row["max_overlap"] = float(ok.max_overlap.max()) if len(ok) else np.nan
    at2 = ok[np.isclose(ok.gamma, GAMMA_FLIGHT)]
    # kinds in today's vocabulary (period-n: repeats every n drive cycles)
    row["kind_at_2"] = run_kinds(at2).kind.mode().iloc[0] if len(at2) else "failed"
    row["alternation_at_2"] = float(at2.alternation.mean()) if len(at2) else np.nan
    # flight time at Gamma = 2: every flight after the transient; per-seed means
    # (cycle spread: their std), then the mean and std over seeds
    per_seed = [np.asarray(f) for f in at2.all_flights if len(f)]
    means = np.array([f.mean() for f in per_seed])
    row["bed_flight"] = float(means.mean()) if len(means) else np.nan
    row["bed_flight_seed_std"] = float(means.std(ddof=1)) if len(means) > 1 else np.nan
    row["bed_flight_cycle_spread"] = float(np.mean([f.std() for f in per_seed])) if per_seed else np.nan
    gps = []
    for s in SEEDS:
        per = ok[(ok.seed == s) & ~np.isclose(ok.gamma, GAMMA_FLIGHT)].sort_values("gamma")
        gp = (first_crossing(per.gamma.to_numpy(), per.alternation.to_numpy(), ALT)[0]
              if len(per) == len(GAMMAS_DOUBLING) else None)
        gps.append(np.nan if gp is None else gp)
    gps = np.array(gps)
    row["gamma_prime_seeds"] = json.dumps([None if np.isnan(x) else round(x, 4) for x in gps])
    row["gamma_prime"] = float(np.nanmean(gps)) if np.isfinite(gps).any() else np.nan
    row["gamma_prime_seed_std"] = float(np.nanstd(gps, ddof=1)) if np.isfinite(gps).sum() > 1 else np.nan
    row["status"] = status_of(row)
    return row


def run_setting(varied, spc, ov, integ, forced, bed=True) -> dict:
    """One setting: the pair test, then (``bed``: run, else read from RAW) the bed."""
    row = {"varied": varied, "steps_per_contact": spc, "overlap": ov, "integrator": integ,
           "forced": forced}
    err, err_spread, sec = pair_error(spc, ov, integ)
    row.update(restitution_error=err, restitution_error_spread=err_spread, pair_seconds=sec)
    row["refused"] = refused(spc, ov, integ)
    if row["refused"] and not forced:
        row["status"] = "refused"
        return row
    sc = scene_for(spc, ov, integ, forced)
    if bed:
        raw = dem.compare(sc, [GAMMA_FLIGHT, *GAMMAS_DOUBLING], seeds=SEEDS, cycles=CYCLES,
                          transient_cycles=TRANSIENT, path=RAW).flights
    else:
        raw = pd.read_parquet(RAW)
    return summarize(row, raw[raw.scene == sc.to_toml()])


RUNAWAY = 0.10   # largest overlap [radii] that counts as overlaps running away


def status_of(row) -> str:
    """Failure class of a setting: refused dt, blew up, runaway overlaps (largest
    overlap above RUNAWAY radii), wrong bifurcation (flights already doubled at
    Gamma = 2, i.e. alternation above ALT there, or no doubling located on
    3.2 ... 4.4 for some seed), else ok. Overlaps above 3 % of a radius (the
    thesis's warning level) are counted, not failed: at Gamma ~ 4 the impacts
    of a bed exceed the reference velocity the springs were set for."""
    if row.get("refused") and not row.get("forced"):
        return "refused"
    if row.get("n_failed", 0):
        return "blew up"
    if row.get("max_overlap", 0) > RUNAWAY:
        return "runaway overlaps"
    seeds = json.loads(row["gamma_prime_seeds"]) if isinstance(row.get("gamma_prime_seeds"), str) else []
    if not row.get("alternation_at_2", np.inf) < ALT or not seeds or any(x is None for x in seeds):
        return "wrong bifurcation"
    return "ok"


def map_costs() -> dict:
    """The map's answers to the same questions, and what they cost."""
    def timed(fn, reps):
        fn()
        t = time.perf_counter()
        for _ in range(reps):
            val = fn()
        return val, (time.perf_counter() - t) / reps
    ft0, s0 = timed(lambda: bb.flight_times(GAMMA_FLIGHT, 0.0).flight_times[0], 50)
    gp, sgp = timed(lambda: bb.thresholds(0.0)[1], 2000)
    return {"flight_e0": float(ft0), "flight_e0_seconds": s0,
            "gamma_prime_e0": float(gp), "gamma_prime_seconds": sgp}


def run(bed=True):
    rows = []
    for st in SETTINGS:
        t = time.perf_counter()
        row = run_setting(*st, bed=bed)
        rows.append(row)
        print(f"{label(row):>22}: {row['status']:<18} flight {row.get('bed_flight', np.nan):.3f} "
              f"Γ'1 {row.get('gamma_prime', np.nan):.2f} ({time.perf_counter() - t:.0f} s)",
              flush=True)
    df = pd.DataFrame(rows)
    df.to_csv(HERE / "data" / "speed_accuracy.csv", index=False)
    return df


def plot(df: pd.DataFrame, mp: dict):
    df = df.assign(cost_seconds=df.particle_steps_per_run * mp["dem_seconds_per_particle_step"])
    fig, ax = plt.subplots(1, 3, figsize=(14, 4.3))
    groups = [("dt", "leapfrog", "C0", "o"), ("dt", "verlet", "C1", "s"),
              ("overlap", "leapfrog", "C2", "^")]
    # (a) restitution of one collision; cost per collision = steps per contact
    for what, integ, col, mk in groups[:2]:
        g = df[(df.varied == what) & (df.integrator == integ)]
        ax[0].errorbar(g.steps_per_contact, g.restitution_error.abs(),
                       yerr=g.restitution_error_spread, fmt=mk + "-", color=col, capsize=2,
                       label=f"time step ({integ}, 1 % overlap)")
    ax[0].set_xscale("log")
    ax[0].set_yscale("log")
    ax[0].set_xlabel("steps per contact = cost of one collision")
    ax[0].set_ylabel(f"|restitution error| of a head-on pair (e = {E_PAIR}),\n"
                     f"mean ± spread over {PHASES} entry timings")
    g = df[df.varied == "overlap"]
    ax[0].plot(np.full(len(g), 14), g.restitution_error.abs(), "^", color="C2", ms=4,
               label=f"overlap {g.overlap.min():.1%} … {g.overlap.max():.0%} at τ/14: "
                     f"{g.restitution_error.abs().min():.2%} … {g.restitution_error.abs().max():.2%}"
                     " (τ ∝ overlap)")
    ref = df[df.refused != ""]
    if len(ref):   # one legend entry, not a label per point (they sat on each other)
        ax[0].plot(ref.steps_per_contact, ref.restitution_error.abs(), "o", ms=10, mfc="none",
                   mec="C3", label="dt above the scene's check, forced (Scene refuses it)")
    ax[0].legend(fontsize=6)

    # (b) flight time of the bed at Gamma = 2 against the map; (c) Gamma'_1
    for k, (col_y, col_e, ylab) in enumerate(
            (("bed_flight", "bed_flight_seed_std", f"bed flight time at Γ = {GAMMA_FLIGHT} [T]"),
             ("gamma_prime", "gamma_prime_seed_std", "located Γ'₁ (alternation > 0.1 T)"))):
        a = ax[k + 1]
        for what, integ, col, mk in groups:
            g = df[(df.varied == what) & (df.integrator == integ)]
            g = g[g[col_y].notna()]
            a.errorbar(g.cost_seconds, g[col_y], yerr=g[col_e], fmt=mk + "-", color=col,
                       capsize=2, ms=4, lw=0.8,
                       label=f"{'time step' if what == 'dt' else 'stiffness'} ({integ})")
            # each family's labels on its own side of the points, so they do not collide
            dx, dy, ha, va = {"C0": (3, 4, "left", "bottom"), "C1": (-4, 4, "right", "bottom"),
                              "C2": (4, -4, "left", "top")}[col]
            for _, r in g.iterrows() if k == 0 else ():   # (c): same costs, labelled in (b)
                bad = r.status != "ok"
                a.annotate(label(r).split(" ")[0] + (f" ✗ {r.status}" if bad else ""),
                           (r.cost_seconds, r[col_y]), fontsize=5.5, ha=ha, va=va,
                           color="C3" if bad else col, xytext=(dx, dy), textcoords="offset points")
        a.set_xscale("log")
        a.set_xlabel(f"cost per run [s, one core]: particle-steps x "
                     f"{mp['dem_seconds_per_particle_step'] * 1e9:.0f} ns\n"
                     "(400 particles, 26 cycles)")
        a.set_ylabel(ylab)
    ax[1].axhline(mp["flight_e0"], color="k", lw=0.8, ls="--")
    ax[1].text(ax[1].get_xlim()[0], mp["flight_e0"], " map, e = 0", fontsize=6, va="bottom")
    ax[2].axhline(mp["gamma_prime_e0"], color="k", lw=0.8, ls="--")
    ax[2].text(ax[2].get_xlim()[0], mp["gamma_prime_e0"], " map, e = 0 (4.13)", fontsize=6,
               va="bottom")
    ax[2].set_title("settings at the same costs as in the middle panel", fontsize=7)
    ax[2].axhline(3.6, color="0.5", lw=0.8, ls=":")
    ax[2].text(ax[2].get_xlim()[0], 3.6, " thesis simulation", fontsize=6, va="top", color="0.4")
    ax[1].legend(fontsize=6, loc="lower right")
    failed = [f"{label(r)}: {r.status}" + (f" ({r.error_message[:40]})" if r.get("error_message") else "")
              for _, r in df.iterrows() if r.status in ("refused", "blew up", "failed")]
    fig.suptitle("DEM error against cost (Table 3.1 bed at h0/d = 10, W/d = 40; 3 seeds; "
                 "error bars: seed std)" + ((". Not plotted: " + "; ".join(failed)) if failed else ""),
                 fontsize=7)
    fig.tight_layout()
    save(fig, "fig_dem_speed_accuracy.png")

    # map against DEM: the same question, answer and cost of each
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    ok = df[df.bed_flight.notna()]
    families = [("dt", "leapfrog", "C0", "o", "DEM, time step varied (leapfrog)"),
                ("dt", "verlet", "C1", "s", "DEM, time step varied (verlet)"),
                ("overlap", "leapfrog", "C2", "^", "DEM, stiffness varied (leapfrog)")]
    for what, integ, col, mk, lab in families:   # settings as in fig_dem_speed_accuracy
        g = ok[(ok.varied == what) & (ok.integrator == integ)]
        ax[0].errorbar(g.cost_seconds, g.bed_flight, yerr=g.bed_flight_seed_std, fmt=mk,
                       color=col, capsize=2, ms=4, label=lab)
    ax[0].plot(mp["flight_e0_seconds"], mp["flight_e0"], "k*", ms=12, label="map, e = 0")
    default = df[(df.varied == "dt") & (df.steps_per_contact == 14) & (df.integrator == "leapfrog")]
    if len(default):
        r = default.iloc[0]
        ax[0].annotate(f"default DEM: {r.bed_flight:.3f} ± {r.bed_flight_seed_std:.3f} T in "
                       f"{r.cost_seconds:.1f} s\nmap: {mp['flight_e0']:.3f} T in "
                       f"{mp['flight_e0_seconds'] * 1e3:.1f} ms "
                       f"({r.cost_seconds / mp['flight_e0_seconds']:.0f}x cheaper)",
                       (0.03, 0.55), xycoords="axes fraction", fontsize=7)
    ax[0].set_xscale("log")
    ax[0].set_xlabel("cost [s, one core]")
    ax[0].set_ylabel(f"flight time at Γ = {GAMMA_FLIGHT} [T]")
    ax[0].set_title("flight time at Γ = 2", fontsize=8)
    ax[0].legend(fontsize=6, loc="lower left")
    okg = df[df.gamma_prime.notna()]
    nruns = len(GAMMAS_DOUBLING)
    for what, integ, col, mk, lab in families:
        g = okg[(okg.varied == what) & (okg.integrator == integ)]
        ax[1].errorbar(g.cost_seconds * nruns, g.gamma_prime, yerr=g.gamma_prime_seed_std,
                       fmt=mk, color=col, capsize=2, ms=4, label=f"{lab}, {nruns} Γ runs per seed")
    ax[1].plot(mp["gamma_prime_seconds"], mp["gamma_prime_e0"], "k*", ms=12,
               label="map, e = 0: closed form (4.13)")
    ax[1].axhline(3.6, color="0.5", lw=0.8, ls=":", label="thesis simulation")
    ax[1].set_xscale("log")
    ax[1].set_xlabel("cost of one located Γ'₁ [s, one core]")
    ax[1].set_ylabel("Γ'₁")
    ax[1].set_title("period doubling Γ'₁", fontsize=8)
    ax[1].legend(fontsize=6, loc="lower left")
    fig.suptitle("The map and the DEM answering the same question (DEM: Table 3.1 bed, h0/d = 10)",
                 fontsize=8)
    fig.tight_layout()
    save(fig, "fig_map_vs_dem_cost.png")


def main():
    if "--redraw" in sys.argv:   # both figures from the stored tables, nothing rerun
        df = pd.read_csv(HERE / "data" / "speed_accuracy.csv")
        for c in ("refused", "error_message"):
            df[c] = df[c].astype(object).where(df[c].notna(), "")
        plot(df, json.loads((HERE / "data" / "map_costs.json").read_text()))
        return
    mp = map_costs()
    mp["dem_seconds_per_particle_step"], mp["dem_cost_source"] = seconds_per_particle_step()
    (HERE / "data" / "map_costs.json").write_text(json.dumps(mp, indent=2))
    # --plot-only: no bed runs; pairs rerun (seconds), beds read from RAW
    df = run(bed="--plot-only" not in sys.argv)
    cols = ["varied", "steps_per_contact", "overlap", "integrator", "status", "restitution_error",
            "bed_flight", "bed_flight_seed_std", "gamma_prime", "gamma_prime_seed_std",
            "seconds_per_run", "large_overlaps", "max_overlap"]
    print(df[[c for c in cols if c in df]].to_string())
    plot(df, mp)


if __name__ == "__main__":
    main()
