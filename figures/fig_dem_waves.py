"""Deep-bed phase map (thesis fig 3.8), standing-wave wavelengths (figs 6.14,
6.15) and kinks (ch. 7.3) from the DEM with the dem.waves detectors.

Every run records, after a transient, the bin velocities (3.4) and floor
contact at every sample (dem.waves.BinSeries), the free surface once per
cycle (dem.fields.SurfaceProfile, keep=True), the long-term velocity
(dem.fields.LongTermVelocity) and the floor force (flights, dem.measure);
dem.waves.classify_phenomena turns them into the fig 3.8 classes.

Modes
-----
``--quick``   a few minutes: a small Table 3.1-like bed (W/d = 30, h0/d = 10)
              at five Gammas, one seed, 24 cycles; one small periodic Table
              6.1-like bed at Gamma = 3; the two-ball check. Writes
              ``fig_dem_waves_quick.json`` and ``fig_dem_waves_quick.png``.
(default)     the thesis's runs: Table 3.1 (W/d = 100, h0/d = 20, Gamma 0-7
              step 0.2, 3 seeds), Table 6.1 (lambda against Gamma 1.6-3.6 at
              15 Hz and against f = 8-15 Hz at Gamma = 3, fit
              lambda/d = lambda0/d + (g_eff/d)/f^2), Table 7.1 (kinks at
              Gamma = 6, f = 25 Hz). Hours: see ``--estimate``. Writes
              ``fig_dem_waves.json`` / ``.png`` (resumable sweep in
              ``data/dem_waves_sweep.parquet``).
              Also fig 3.8 at h0/d = 10 and 40 (one seed, every 0.4 of
              Gamma; ``phase_map_by_depth`` in the JSON).
``--estimate`` print the full mode's wall time from the engine's measured
              speed (particle steps per second, ``--rate``) and exit.

Run under ``nice -n 19`` (``make figures-waves`` does).
"""
from __future__ import annotations

import argparse
import json
import math
import pathlib
import sys
import time

import numpy as np
import pandas as pd

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import _common  # noqa: E402,F401  (headless backend, style)
from _common import HERE, save  # noqa: E402

import dem  # noqa: E402
from dem import fields, waves  # noqa: E402
from dem.io.sweep import point_key  # noqa: E402

SAMPLES = 20
SERIES_DIR = HERE / "out" / "waves"
#: particle steps per second of one single-threaded run on this machine
#: (figures/bench_dem.json: 3.2e7 on Table 2.3; shared cores give less)
DEFAULT_RATE = 2.5e7

QUICK = {
    "phase_map": dict(preset="table_3_1", W_d=30, h0_d=10, gammas=[1.4, 2.4, 3.4, 4.4, 5.6],
                      seeds=[0], cycles=24, transient=8),
    "waves": dict(preset="table_6_1", W_d=60, h0_d=8, gammas=[3.0], frequencies=[15.0],
                  seeds=[0], cycles=24, transient=8),
    "kinks": None,
}
#: what fits one session on 2 cores beside other runs (about 1 core-hour):
#: the thesis's beds, one seed, the phase map at every other Gamma of FULL over
#: 60 cycles, the wavelength at every other Gamma and kinks at three Gammas
#: over 40 cycles (30 recorded)
ONE_SEED = {
    "phase_map": dict(preset="table_3_1", W_d=100, h0_d=20,
                      gammas=[round(0.2 + 0.4 * i, 1) for i in range(18)], seeds=[0],
                      cycles=60, transient=20),
    "waves_gamma": dict(preset="table_6_1", W_d=200, h0_d=15,
                        gammas=[round(1.6 + 0.4 * i, 1) for i in range(6)],
                        frequencies=[15.0], seeds=[0], cycles=40, transient=10),
    "waves_frequency": dict(preset="table_6_1", W_d=200, h0_d=15, gammas=[3.0],
                            frequencies=[8.0, 9.0, 10.0, 11.0, 12.0, 15.0], seeds=[0],
                            cycles=40, transient=10),
    "kinks": dict(preset="table_7_1", W_d=200, h0_d=40, gammas=[5.0, 6.0, 7.0],
                  frequencies=[25.0], seeds=[0], cycles=40, transient=10),
}
#: the thesis's runs (blocks run in this order): fig 3.8 at every 0.2 of Gamma
#: with 3 seeds over 60 cycles (40 recorded); the Table 6.1 bed's f/2 range and
#: wavelength at Gamma 1.2-4.0 with mu_pp = 0 (the preset, 3 seeds) and
#: mu_pp = 1 with a tangential spring (one seed), and against f at Gamma = 3
#: (3 seeds); kinks in the Table 7.1 bed at six Gammas (2 seeds). ``--estimate``
#: assumes 2.5e7 particle steps/s; the dense beds here ran at 6-15e6 per run
#: (2 runs on 2 cores), so expect 2-4x its hours.
FULL = {
    "phase_map": dict(preset="table_3_1", W_d=100, h0_d=20,
                      gammas=[round(0.2 * i, 1) for i in range(36)], seeds=[0, 1, 2],
                      cycles=60, transient=20),
    "waves_friction": dict(preset="table_6_1", W_d=200, h0_d=15,
                           gammas=[round(1.2 + 0.2 * i, 1) for i in range(15)],
                           frequencies=[15.0], seeds=[0], cycles=60, transient=20,
                           mu_pp=1.0, ks_ratio_pp=1.0),
    "waves_gamma": dict(preset="table_6_1", W_d=200, h0_d=15,
                        gammas=[round(1.2 + 0.2 * i, 1) for i in range(15)],
                        frequencies=[15.0], seeds=[0, 1, 2], cycles=60, transient=20),
    "waves_frequency": dict(preset="table_6_1", W_d=200, h0_d=15, gammas=[3.0],
                            frequencies=[8.0, 9.0, 10.0, 11.0, 12.0, 15.0], seeds=[0, 1, 2],
                            cycles=60, transient=20),
    "kinks": dict(preset="table_7_1", W_d=200, h0_d=40, gammas=[4.4, 5.0, 5.5, 6.0, 6.5, 7.0],
                  frequencies=[25.0], seeds=[0, 1], cycles=60, transient=20),
    # fig 3.8 at the other two depths of ch. 3 (one seed, every 0.4 of Gamma;
    # the thesis's experiments: Gamma'_1 = 4.2 at h0/d = 10, 3.0 at 40)
    "phase_map_h10": dict(preset="table_3_1", W_d=100, h0_d=10,
                          gammas=[round(0.2 + 0.4 * i, 1) for i in range(18)], seeds=[0],
                          cycles=60, transient=20),
    "phase_map_h40": dict(preset="table_3_1", W_d=100, h0_d=40,
                          gammas=[round(0.2 + 0.4 * i, 1) for i in range(18)], seeds=[0],
                          cycles=60, transient=20),
}
#: the part of FULL that fits two sessions beside other work (about 6
#: core-hours on this machine's dense beds, 6-15e6 particle steps/s per run):
#: fig 3.8 with seeds 0, 1, 2 at every 0.2 of Gamma from 0 to 7 (FULL's phase
#: map); the Table 6.1 bed's f/2 range with mu_pp = 0 and 1 at every 0.4
#: from 1.2 to 4.0 and at 1.4, 1.8 (the thesis's two onsets; seed 0), run
#: first. Every run is also a FULL run (same point keys).
THREE_SEED = {
    "waves_gamma": dict(FULL["waves_gamma"], seeds=[0],
                        gammas=sorted([round(1.2 + 0.4 * i, 1) for i in range(8)] + [1.4, 1.8])),
    "waves_friction": dict(FULL["waves_friction"], seeds=[0],
                           gammas=sorted([round(1.2 + 0.4 * i, 1) for i in range(8)]
                                         + [1.4, 1.8])),
    "phase_map": FULL["phase_map"],
}
PLANS = {"quick": QUICK, "one_seed": ONE_SEED, "three_seed": THREE_SEED, "full": FULL}
THESIS = {
    "phase_map_fig_3_8": waves.THESIS_RANGES,
    "wavelength_fig_6_15": waves.THESIS_DISPERSION,
    "wavelength_fig_6_14": "independent of Gamma (1.6-3.6 at 15 Hz)",
    "f2_range_mu_pp_1": [1.8, 3.6], "f2_range_mu_pp_0": [1.4, 3.6],
    "kink_spacing": {"experiments": "h0/l = 0.27 (Gamma - 4)", "douady": "h0/l = 0.16 (Gamma - 4.2)"},
}


def scene_for(preset: str, W_d: float, h0_d: float, gamma: float, seed: int,
              frequency: float | None = None, mu_pp: float | None = None,
              ks_ratio_pp: float | None = None) -> dem.Scene:
    """The preset's bed resized to W/d x h0/d (N = W/d h0/d discs, as Table 3.1's 2000),
    optionally at another drive frequency or particle friction ``mu_pp`` (with a
    tangential spring ``ks_ratio_pp``: Table 6.1's is 0, so ``mu_pp`` alone has
    no effect there)."""
    kw: dict = dict(gamma=gamma, seed=seed)
    if frequency is not None:
        kw["frequency"] = frequency
    if mu_pp is not None:
        kw["mu_pp"] = mu_pp
    if ks_ratio_pp is not None:
        kw["ks_ratio_pp"] = ks_ratio_pp
    return dem.Scene.preset(preset, width_d=W_d, h0_d=h0_d, **kw)


def run_point(preset: str, W_d: float, h0_d: float, gamma: float, seed: int, cycles: int,
              transient: int, frequency: float | None = None, threads: int = 1,
              mu_pp: float | None = None, ks_ratio_pp: float | None = None) -> dict:
    """One run: every detector of dem.waves and the fig 3.8 flags (JSON-able dict),
    through dem.PhenomenaRecorder."""
    sc = scene_for(preset, W_d, h0_d, gamma, seed, frequency, mu_pp, ks_ratio_pp)
    sim = dem.Simulation(sc, samples_per_cycle=SAMPLES, threads=threads)
    recorder = dem.PhenomenaRecorder.for_simulation(sim, cycles=cycles, transient=transient)
    t0 = time.perf_counter()
    res = sim.run(cycles, observers=[recorder], progress=False)
    out: dict = {"preset": preset, "gamma": gamma, "seed": seed, "frequency": sc.frequency,
                 "W_over_d": W_d, "h0_over_d": h0_d, "n_particles": sc.n_particles,
                 "d_mean": sc.d_mean,
                 "mu_pp": sc.mu_pp, "ks_ratio_pp": sc.ks_ratio_pp,
                 "cycles": cycles, "transient": transient, "seconds": time.perf_counter() - t0,
                 "particle_steps": res.steps * sc.n_particles, "flags_engine": res.flags}
    found = recorder.phenomena()
    out.update(found.attrs)                      # convection_error, when there is one
    rec = found.to_dict()
    out.update(rec["flags"])
    out.update({k: rec[k] for k in ("evidence", "peaks", "surface", "kinks_found", "flight_times")})
    out["series_file"] = _save_series(sc, cycles, found.series, found.profile, found.field_blocks)
    return out


def recalibrate(row: dict) -> dict:
    """Re-apply to a stored run the rules added after it ran, from the run's
    own numbers (the new rules only add conditions, so this is what the run
    would now give):

    * ``long_flight`` and ``period_doubling`` from its flight times over its
      recorded cycles (the flight-rate rule of ``long_flight``);
    * the magnitude floors of ``convection`` (|Delta y_w| >=
      ``fields.CONVECTION_FLOOR`` d/cycle) and ``mound`` (height >=
      ``fields.MOUND_FLOOR`` d): a bed at rest has almost no scatter, so its
      creep and its wall-ordered surface passed as significant before."""
    out = dict(row)
    ev = dict(row["evidence"])
    d = row.get("d_mean") or dem.Scene.preset(row["preset"]).d_mean
    if ev.get("dy_w") is not None:
        ev["dy_w_floor"] = fields.CONVECTION_FLOOR * d
        out["convection"] = fields.WallConvection(ev["dy_w"], ev["dy_w_error"], 0,
                                                  ev["dy_w_floor"]).significant()
    if row.get("mound") and ev.get("mound_height") is not None:
        out["mound"] = bool(ev["mound_height"] >= fields.MOUND_FLOOR * d)
    ft = row["flight_times"]
    if len(ft) >= 4:
        ph = waves.classify_phenomena(flights=pd.DataFrame({"flight_time": ft}),
                                      cycles=row["cycles"] - row["transient"])
        out.update(long_flight=ph.flags["long_flight"],
                   period_doubling=ph.flags["period_doubling"])
        ev["flights_per_cycle"] = ph.evidence["flights_per_cycle"]
    out["evidence"] = ev
    return out


def sweep_point(**point) -> dict:
    """:func:`run_point` for :func:`dem.run_sweep`: the nested result as one
    JSON column (the sweep table holds flat values, and the parameters must
    not come back as outputs)."""
    return {"result": json.dumps(run_point(**point), default=_json_default)}


def _save_series(sc: dem.Scene, cycles: int, series, surface, ltv) -> str:
    """Keep the run's recorded signals (git-ignored ``out/waves/``) so that the
    detectors' thresholds can be re-applied without rerunning; returns the path."""
    SERIES_DIR.mkdir(parents=True, exist_ok=True)
    name = (f"{sc.name}_W{sc.width / sc.d_mean:.0f}_N{sc.n_particles}_G{sc.gamma:g}_"
            f"f{sc.frequency:g}_s{sc.seed}_c{cycles}")
    for tag, ds in (("bins", series), ("surface", surface), ("ltv", ltv)):
        if ds is not None:
            ds.to_netcdf(SERIES_DIR / f"{name}_{tag}.nc")
    return str((SERIES_DIR / name).relative_to(HERE))


def _points(block: dict) -> list[dict]:
    """The block's runs, seed by seed (an interrupted sweep leaves whole seeds);
    ``mu_pp`` and ``ks_ratio_pp`` join a point only where the block sets them
    (the keys of the preset's own runs stay as they were)."""
    freqs = block.get("frequencies", [None])
    extra = {k: block[k] for k in ("mu_pp", "ks_ratio_pp") if k in block}
    by_seed = block.get("gammas_by_seed", {})
    return [dict(preset=block["preset"], W_d=block["W_d"], h0_d=block["h0_d"], gamma=g, seed=s,
                 cycles=block["cycles"], transient=block["transient"], frequency=f, **extra)
            for s in block["seeds"] for g in by_seed.get(s, block["gammas"]) for f in freqs]


def estimate(plan: dict, rate: float) -> dict:
    """Wall time of every block from dt, N and the cycles (``rate`` particle steps/s/core)."""
    out, total = {}, 0.0
    for name, block in plan.items():
        if block is None:
            continue
        ps = 0.0
        for p in _points(block):
            sc = scene_for(p["preset"], p["W_d"], p["h0_d"], p["gamma"], p["seed"], p["frequency"],
                           p.get("mu_pp"), p.get("ks_ratio_pp"))
            steps = math.ceil(1.0 / sc.frequency / sc.time_step() / SAMPLES) * SAMPLES
            ps += steps * p["cycles"] * sc.n_particles
        out[name] = {"runs": len(_points(block)), "particle_steps": ps,
                     "core_hours": ps / rate / 3600}
        total += ps / rate / 3600
    out["total_core_hours"] = total
    out["wall_hours_on_2_cores"] = total / 2
    out["rate_particle_steps_per_s"] = rate
    return out


def fit_dispersion(rows: list[dict]) -> dict | None:
    """:func:`dem.waves.fit_dispersion` over the runs whose surface alternates
    (f/2), with the mean and spread of lambda/d at each frequency."""
    r = [x for x in rows if x["surface"]["subharmonic"] == "f/2"]
    if len({x["frequency"] for x in r}) < 2:
        return None
    d = dem.Scene.preset("table_6_1").d_mean
    f = np.array([x["frequency"] for x in r])
    lam = np.array([x["surface"]["wavelength_over_d"] for x in r]) * d
    fit = waves.fit_dispersion(f, lam, diameter=d)
    fit["per_frequency"] = [
        {"frequency": float(fk), "runs_with_waves": int((f == fk).sum()),
         "runs": sum(1 for x in rows if x["frequency"] == fk),
         "wavelength_over_d_mean": float(np.mean(lam[f == fk]) / d),
         "wavelength_over_d_sd": float(np.std(lam[f == fk], ddof=1) / d) if (f == fk).sum() > 1
         else None,
         "thesis_fit_over_d": float(waves.dispersion_law(fk, **waves.THESIS_DISPERSION,
                                                          diameter=d))}
        for fk in sorted(set(f))]
    return fit


def two_ball_check(rows: list[dict]) -> list[dict]:
    """bounceball.kink_possible(Gamma) (inelastic ball) against the kink detector."""
    from bounceball import kink_possible
    out = []
    for g in sorted({x["gamma"] for x in rows}):
        found = [x["kinks"] for x in rows if x["gamma"] == g]
        out.append({"gamma": g, "kink_possible": bool(kink_possible(g)),
                    "kinks_detected_in_runs": int(sum(bool(v) for v in found)),
                    "runs": len(found)})
    return out


def onsets_per_seed(rows: list[dict]) -> dict:
    """Each phenomenon's Gamma range seed by seed (:func:`dem.waves.phenomenon_ranges`
    of one seed's runs), and the mean and standard deviation of the onsets and
    ends over the seeds that show it: the seed-to-seed uncertainty of fig 3.8."""
    df = pd.DataFrame(rows)
    per_seed = {}
    for seed, grp in df.groupby("seed"):
        rng = waves.phenomenon_ranges(waves.phase_map(grp))
        per_seed[int(seed)] = {k: {"onset": v["onset"], "end": v["end"]}
                               for k, v in rng.to_dict("index").items()}
    out: dict = {"per_seed": per_seed, "spread": {}}
    for name in waves.PHENOMENA:
        for edge in ("onset", "end"):
            vals = [r[name][edge] for r in per_seed.values()
                    if name in r and r[name][edge] is not None]
            out["spread"].setdefault(name, {})[edge] = (
                None if not vals else {"mean": float(np.mean(vals)),
                                       "std": float(np.std(vals, ddof=1)) if len(vals) > 1
                                       else None, "seeds": len(vals)})
    return out


def f2_range(rows: list[dict]) -> dict | None:
    """Gamma range of the f/2 waves (share of seeds >= 1/2) and the Gammas
    flagged, for one bed's runs (e.g. one mu_pp)."""
    if not rows:
        return None
    pm = waves.phase_map(pd.DataFrame(rows))
    rng = waves.phenomenon_ranges(pm).loc["f2_waves"]
    return {"onset": rng["onset"], "end": rng["end"],
            "gammas": [float(g) for g in pm.index],
            "share": [float(v) for v in pm["f2_waves"]], "runs": len(rows)}


def figure(pm_rows: list[dict], wave_rows: list[dict], friction_rows: list[dict] | None = None,
           frequency_rows: list[dict] | None = None):
    import matplotlib.pyplot as plt
    alternating = [r for r in (frequency_rows or []) if r["surface"]["subharmonic"] == "f/2"]
    n = 3 if alternating else 2
    fig, axes = plt.subplots(n, 1, figsize=(7.5, 6.2 + 2.8 * (n - 2)),
                             height_ratios=[1.3, 1, 1][:n])
    pm = waves.phase_map(pd.DataFrame(pm_rows))
    dem.plot.plot_phase_map(pm, axes[0])
    g = pm_rows[0]
    axes[0].set_title(f"DEM phase map (fig 3.8): W/d = {g['W_over_d']}, h0/d = {g['h0_over_d']}, "
                      f"f = {g['frequency']:g} Hz, {len({r['seed'] for r in pm_rows})} seed(s)",
                      fontsize=8)
    ax = axes[1]
    for r in pm_rows + wave_rows + (friction_rows or []):
        s = r["surface"]
        colour = "C0" if r["preset"] == "table_3_1" else (
            "C2" if r.get("mu_pp", 0.0) > 0 else "C1")
        ax.plot(r["gamma"], s["wavelength_over_d"], "o" if s["subharmonic"] else "x",
                color=colour, mfc="none")
    ax.set_xlabel(r"$\Gamma$")
    ax.set_ylabel(r"$\lambda/d$ (surface, dominant mode)")
    ax.set_title("wavelengths (o: a temporal subharmonic found; x: none); blue Table 3.1-like, "
                 "orange Table 6.1-like, green Table 6.1 with $\\mu_{pp}$ = 1", fontsize=8)
    if alternating:
        d = dem.Scene.preset("table_6_1").d_mean
        f = np.array([r["frequency"] for r in alternating])
        lam = np.array([r["surface"]["wavelength_over_d"] for r in alternating]) * d
        dem.plot.plot_dispersion(f, lam, axes[2], diameter=d)
        silent = sorted({r["frequency"] for r in frequency_rows or []} - set(f.tolist()))
        axes[2].set_title(f"fig 6.15: Table 6.1 bed at Γ = 3, runs whose surface alternates "
                          f"({len(alternating)} of {len(frequency_rows or [])}; none at "
                          f"{', '.join(f'{x:g}' for x in silent)} Hz)", fontsize=8)
    fig.tight_layout()
    return fig


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="the same as --plan quick")
    ap.add_argument("--plan", choices=sorted(PLANS), default="full",
                    help="which runs: quick (minutes), one_seed (~1 core-hour), three_seed "
                         "(~6 core-hours), full")
    ap.add_argument("--blocks", nargs="+", default=None,
                    help="run only these blocks of the plan (the summary reads them all)")
    ap.add_argument("--table", default=None,
                    help="sweep table (default data/dem_waves_sweep.parquet; quick: out/)")
    ap.add_argument("--summary-only", action="store_true",
                    help="run nothing: summarise the points already in the table "
                         "(missing points are counted, not run)")
    ap.add_argument("--estimate", action="store_true")
    ap.add_argument("--rate", type=float, default=DEFAULT_RATE)
    ap.add_argument("--workers", type=int, default=1)
    a = ap.parse_args(argv)
    plan_name = "quick" if a.quick else a.plan
    plan = {k: v for k, v in PLANS[plan_name].items() if v is not None}
    if a.blocks and not set(a.blocks) <= set(plan):
        ap.error(f"--blocks must be among {sorted(plan)}, got {a.blocks}")
    if a.estimate:
        print(json.dumps(estimate(plan, a.rate), indent=1))
        return
    t0 = time.perf_counter()
    stem = "fig_dem_waves" if plan_name == "full" else f"fig_dem_waves_{plan_name}"
    table = pathlib.Path(a.table) if a.table else (
        HERE / "out" / "dem_waves_quick_sweep.parquet" if plan_name == "quick"
        else HERE / "data" / "dem_waves_sweep.parquet")
    if not a.summary_only:
        for block_name, block in plan.items():
            if a.blocks and block_name not in a.blocks:
                continue
            df = dem.run_sweep(sweep_point, _points(block), table, workers=a.workers, threads=1)
            failed = df[df["error"].notna()]
            if len(failed):
                raise SystemExit(f"{block_name}: {len(failed)} run(s) failed, first: "
                                 f"{failed['error'].iloc[0]}")
            print(f"{block_name}: {len(df)} runs, {time.perf_counter() - t0:.0f} s so far",
                  flush=True)
        if a.blocks:
            return
    done = pd.read_parquet(table) if table.exists() else pd.DataFrame(
        columns=["point_key", "error", "result"])
    done = done[done["error"].isna()].drop_duplicates("point_key", keep="last")
    by_key = dict(zip(done["point_key"], done["result"]))
    results: dict = {}
    points_run: dict = {}
    for block_name, block in plan.items():
        pts = _points(block)
        rows = [recalibrate(json.loads(by_key[k])) for k in map(point_key, pts) if k in by_key]
        results[block_name] = rows
        points_run[block_name] = f"{len(rows)} of {len(pts)}"
    pm_rows = results["phase_map"]
    if not pm_rows:
        raise SystemExit(f"no phase-map run in {table}: nothing to summarise")
    wave_rows = [r for k, v in results.items() if k.startswith("waves") and k != "waves_friction"
                 for r in v]
    friction_rows = results.get("waves_friction", [])
    wave_gamma_rows = results.get("waves_gamma", [])
    pm = waves.phase_map(pd.DataFrame(pm_rows))
    ranges = waves.phenomenon_ranges(pm)
    summary = {
        "mode": plan_name,
        "points_run": points_run,
        "run_seconds": {k: float(sum(r["seconds"] for r in v)) for k, v in results.items()},
        "summary_seconds": time.perf_counter() - t0,
        "phase_map": {"share_per_gamma": pm.reset_index().to_dict("records"),
                      "ranges": ranges.reset_index().to_dict("records"),
                      "seeds": onsets_per_seed(pm_rows)},
        "f2_range_table_6_1": {
            "mu_pp_0": f2_range(wave_gamma_rows),
            "mu_pp_1": f2_range(friction_rows),
            "mu_pp_0_same_gammas_as_mu_pp_1": f2_range(
                [r for r in wave_gamma_rows if r["gamma"] in {x["gamma"] for x in friction_rows}
                 and r["seed"] in {x["seed"] for x in friction_rows}])},
        "wavelengths": [{"gamma": r["gamma"], "frequency": r["frequency"], "seed": r["seed"],
                         **r["surface"]} for r in wave_rows],
        # fig 6.15 is at Gamma = 3: the frequency block alone (the Gamma block's
        # 15 Hz runs at other Gamma would weigh 15 Hz more)
        "dispersion_fit": fit_dispersion(results.get("waves_frequency", [])),
        "kinks": [{"gamma": r["gamma"], "seed": r["seed"], **r["kinks_found"]}
                  for r in (results.get("kinks") or pm_rows)],
        "two_ball_check": two_ball_check(pm_rows),
        "two_ball_check_table_7_1": two_ball_check(results.get("kinks") or []),
        # fig 3.8 at the other depths: ranges and per-seed onsets, as for h0/d = 20
        "phase_map_by_depth": {
            f"h0/d = {v[0]['h0_over_d']:g}": {
                "runs": len(v),
                "ranges": waves.phenomenon_ranges(waves.phase_map(pd.DataFrame(v)))
                .reset_index().to_dict("records"),
                "seeds": onsets_per_seed(v)}
            for k, v in results.items() if k.startswith("phase_map_h") and v},
        "thesis": THESIS,
        "runs": results,
    }
    path = HERE / f"{stem}.json"
    path.write_text(json.dumps(summary, indent=1, default=_json_default) + "\n")
    print(f"wrote {path.name}: {points_run}")
    fig = figure(pm_rows, wave_rows, friction_rows, results.get("waves_frequency"))
    if plan_name == "one_seed":                 # the committed ones (named for the gallery)
        save(fig, "fig_dem_waves_one_seed.png")
    elif plan_name == "three_seed":
        save(fig, "fig_dem_waves_three_seed.png")
    else:
        save(fig, f"{stem}.png")


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.bool_):
        return bool(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o).__name__)


if __name__ == "__main__":
    main()
