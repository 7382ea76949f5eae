"""Issue 29.5: fig 6.15 with the calibrated surface-wave detector and the
wavelengths quantised to W/n.

Runs: the Table 6.1 bed (W/d = 200, h0/d = 15, periodic: the bed of
``fig_dem_waves.py``'s frequency block) at Gamma = 3 and f = 8, 9, 10 Hz,
``--cycles`` (default 100) with 20 of transient (80 recorded, the issue's
minimum), seeds ``--seeds``; their series files stay in the store so the
detector can be applied again without rerunning::

    nice -n 10 python figures/data/dispersion/run.py --seeds 0

``--estimate`` prints the plan's cost and runs nothing (``--seeds 0 1 2``: the
issue's plan); ``--summary-only`` runs nothing.

``--plan f4``: the f/4 waves against frequency, as the experiments of fig 6.12
measured them (Gamma = 6.8, h0/d = 18, 15-40 Hz in 5 Hz steps; here Table
6.1's contacts, W/d = 200, periodic), into ``store_f4/`` and ``f4_sweep.json``::

    nice -n 10 python figures/data/dispersion/run.py --plan f4 --seeds 0

``--plan width``: the same bed and Gamma at 10-12 Hz, where the W/d = 200
waves are one mode shorter than the law, in a wider periodic bed (``--width``,
default W/d = 300: modes 75, 60, 50 d against 100, 67, 50 d), into
``store_w<W>/`` and ``width_<W>.json``: whether the shorter wave is the bed's
own wavelength or the choice between two modes of the narrower bed::

    nice -n 10 python figures/data/dispersion/run.py --plan width --seeds 0 1

Summary (``figures/data/dispersion/summary.json``): the runs of this store with
:func:`dem.waves.harmonic_wave` (f/2 and f/4) beside the old detector
(:func:`dem.waves.surface_waves`), each run's n against the n the thesis's law
predicts, and the plain and quantised fits (:func:`dem.waves.fit_dispersion_quantised`)
over (a) the committed frequency block of ``figures/data/waves/standing_waves``
(60 cycles, 3 seeds, 8-15 Hz; its series files were never kept, so only its
stored surface_waves numbers), (b) this store's runs with the calibrated
detector, (c) (b) with (a)'s 11, 12, 15 Hz runs; and the f/4 waves of the
committed Table 7.1 runs (25 Hz only) beside the experiments' f/4 law (fig 6.12).
"""
from __future__ import annotations

import argparse
import json
import pathlib

import numpy as np
import pandas as pd

import dem
from dem import waves
from dem.studies.phase_map import read_series
from dem.studies.waves import records

HERE = pathlib.Path(__file__).resolve().parent
FIGURES = HERE.parents[1]
FREQUENCIES = (8.0, 9.0, 10.0)
#: the committed store of fig_dem_waves.py and its two blocks read here
WAVES_STORE = FIGURES / "data" / "waves" / "standing_waves"
OLD_FREQUENCIES = (8.0, 9.0, 10.0, 11.0, 12.0, 15.0)


def bed():
    return dem.Scene.preset("table_6_1", width_d=200, h0_d=15)


def study(seeds=(0,), cycles: int = 100, transient: int = 20,
          frequencies=FREQUENCIES) -> dem.studies.StandingWaves:
    return dem.studies.StandingWaves(bed(), gammas=[3.0], frequencies=list(frequencies),
                                     seeds=tuple(seeds), cycles=cycles, transient=transient)


#: fig 6.12: the experiments' f/4 waves at Gamma = 6.8, 15-40 Hz in 5 Hz steps,
#: all with h0/d = 18 (ch. 6.1)
F4_GAMMA = 6.8
F4_FREQUENCIES = (15.0, 20.0, 25.0, 30.0, 35.0, 40.0)
F4_DEPTH = 18


def f4_study(seeds=(0,), cycles: int = 100, transient: int = 20) -> dem.studies.StandingWaves:
    """The f/4 waves against frequency (``--plan f4``): Table 6.1's contacts,
    W/d = 200 periodic, at the experiments' depth, Gamma and frequencies."""
    sc = dem.Scene.preset("table_6_1", width_d=200, h0_d=F4_DEPTH)
    return dem.studies.StandingWaves(sc, gammas=[F4_GAMMA], frequencies=list(F4_FREQUENCIES),
                                     seeds=tuple(seeds), cycles=cycles, transient=transient)


F4_COLUMNS = ["frequency", "seed", "cycles", "transient", "harmonic_f4", "harmonic_f4_n_peaks",
              "harmonic_f4_wavelength_d", "harmonic_f4_amplitude_d", "harmonic_f4_swap",
              "harmonic_f4_p_value", "harmonic_f2", "harmonic_f2_n_peaks", "f4_waves",
              "ev_vy_f/4_significance", "ev_vx_f/4_significance", "surface_subharmonic",
              "surface_n_peaks", "period_doubling", "long_flight", "kinks", "mean_flight"]


def f4_sweep_summary(res) -> dict:
    """The f/4 sweep: per run the calibrated detector at f/4 (n, lambda/d) beside
    the n the experiments' f/4 law allows (with this bed's d), and the fit of
    lambda/d = lambda0/d + (g_eff/d)/f**2 quantised to W/n beside fig 6.12's."""
    d = res.diameter
    law = waves.THESIS_F4_DISPERSION
    t = res.with_harmonic_waves().ok.assign(periodic=True)
    runs = records(t[[c for c in F4_COLUMNS if c in t]])
    for r in runs:
        r["n_law"] = float(waves.predicted_modes(r["frequency"], width=200 * d, diameter=d,
                                                 **law)[0])
        r["lambda_law_over_d"] = float(waves.dispersion_law(r["frequency"], **law, diameter=d))
    fit = waves.dispersion_quantised_of_runs(t, diameter=d, source="harmonic_f4", law=law)
    det = [r for r in runs if r.get("harmonic_f4")]
    return {"bed": {"preset": "table_6_1", "W_over_d": 200, "h0_over_d": F4_DEPTH,
                    "periodic": True, "gamma": F4_GAMMA, "d_mean": d},
            "thesis": {"fig_6_12_f4_experiments": {**law, "gamma": F4_GAMMA,
                                                   "diameter": waves.THESIS_F4_DIAMETER,
                                                   "h0_over_d": F4_DEPTH,
                                                   "frequencies": list(F4_FREQUENCIES)}},
            "runs": runs, "detected": len(det), "frequencies_detected": sorted(
                {r["frequency"] for r in det}),
            "n_agrees_with_law": sum(r["harmonic_f4_n_peaks"] == r["n_law"] for r in det),
            "fit": fit, "run_seconds": float(t["seconds"].sum()),
            "particle_steps": float(t["particle_steps"].sum())}


#: issue 29.5: the frequencies where the W/d = 200 waves are one mode shorter than the law
WIDTH_FREQUENCIES = (10.0, 11.0, 12.0)
_LAW = {k: waves.THESIS_DISPERSION[k] for k in ("lambda0_over_d", "g_eff_m_s2")}


def width_study(seeds=(0,), width_d: float = 300.0, cycles: int = 100, transient: int = 20,
                frequencies=WIDTH_FREQUENCIES) -> dem.studies.StandingWaves:
    """Fig 6.15's bed (Table 6.1, h0/d 15, periodic) at Gamma 3 in a bed W/d =
    ``width_d`` wide (``--plan width``)."""
    sc = dem.Scene.preset("table_6_1", width_d=width_d, h0_d=15)
    return dem.studies.StandingWaves(sc, gammas=[3.0], frequencies=list(frequencies),
                                     seeds=tuple(seeds), cycles=cycles, transient=transient)


def width_summary(res, width_d: float) -> dict:
    """Per run of the wider bed: the calibrated detector's n and lambda/d beside
    the law's lambda/d and the modes W/n either side of it, and the same
    frequencies of the W/d = 200 runs (this store's and the committed
    frequency block's): does the wider bed, with modes 25-33 % apart in
    place of 33-50 %, take the law's wavelength or the short one?"""
    d = res.diameter
    t = res.with_harmonic_waves().ok
    runs = records(t[[c for c in RUN_COLUMNS if c in t] + [
        c for c in ("harmonic_f2", "harmonic_f2_n_peaks", "harmonic_f2_wavelength_d",
                    "harmonic_f2_amplitude_d", "harmonic_f2_swap", "harmonic_f2_p_value",
                    "seconds") if c in t]])
    for r in runs:
        lam = float(waves.dispersion_law(r["frequency"], **_LAW, diameter=d))
        r["lambda_law_over_d"] = lam
        r["n_law"] = float(waves.predicted_modes(r["frequency"], width=width_d * d,
                                                 diameter=d)[0])
        n = r.get("harmonic_f2_n_peaks")
        r["lambda_over_d"] = width_d / n if r.get("harmonic_f2") and n else None
        r["lambda_over_law"] = (r["lambda_over_d"] / lam) if r["lambda_over_d"] else None
    narrow = []
    wide_f = {r["frequency"] for r in runs}          # the same frequencies in the W/d 200 bed
    for src, rows in (("store (100 cycles)", _store_runs()),
                      ("committed frequency block (60 cycles)", _old_runs())):
        for r in rows:
            if r["frequency"] in wide_f and r.get("n"):
                lam = float(waves.dispersion_law(r["frequency"], **_LAW, diameter=d))
                narrow.append({**r, "source": src, "lambda_over_d": 200.0 / r["n"],
                               "lambda_law_over_d": lam,
                               "lambda_over_law": 200.0 / r["n"] / lam})
    det = [r for r in runs if r["lambda_over_law"]]
    ratios = np.asarray([r["lambda_over_law"] for r in det])
    nr = np.asarray([r["lambda_over_law"] for r in narrow])
    return {"bed": {"preset": "table_6_1", "W_over_d": width_d, "h0_over_d": 15,
                    "periodic": True, "gamma": 3.0, "d_mean": d},
            "thesis": {"fig_6_15": waves.THESIS_DISPERSION},
            "runs": runs, "detected": len(det),
            "lambda_over_law_mean": float(ratios.mean()) if len(det) else None,
            "lambda_over_law_sem": float(ratios.std(ddof=1) / np.sqrt(len(det)))
            if len(det) > 1 else None,
            "narrow_bed_runs": narrow,
            "narrow_lambda_over_law_mean": float(nr.mean()) if len(nr) else None,
            "narrow_lambda_over_law_sem": float(nr.std(ddof=1) / np.sqrt(len(nr)))
            if len(nr) > 1 else None,
            "run_seconds": float(t["seconds"].sum()),
            "particle_steps": float(t["particle_steps"].sum())}


def _store_runs() -> list:
    """The W/d = 200 runs of this store (the calibrated detector's n)."""
    if not (HERE / "store" / "runs.parquet").exists():
        return []
    t = study((0, 1, 2), frequencies=FREQUENCIES).collect(HERE / "store").with_harmonic_waves().ok
    return [{"frequency": float(r.frequency), "seed": int(r.seed),
             "n": float(r.harmonic_f2_n_peaks) if bool(r.harmonic_f2) else None}
            for r in t.itertuples()]


def _old_runs() -> list:
    t = old_frequency_block().ok
    return [{"frequency": float(r.frequency), "seed": int(r.seed),
             "n": float(r.surface_n_peaks) if r.surface_subharmonic == "f/2" else None}
            for r in t.itertuples()]


def old_frequency_block():
    """fig_dem_waves.py's FULL "waves_frequency" block, as committed (60 cycles)."""
    return dem.studies.StandingWaves(bed(), gammas=[3.0], frequencies=list(OLD_FREQUENCIES),
                                     seeds=(0, 1, 2), cycles=60, transient=20).collect(WAVES_STORE)


def old_kink_block():
    """fig_dem_waves.py's "kinks" block (Table 7.1, W/d = 200, h0/d = 40, 25 Hz)."""
    sc = dem.Scene.preset("table_7_1", width_d=200, h0_d=40)
    return dem.studies.StandingWaves(sc, gammas=[4.4, 5.0, 5.5, 6.0, 6.5, 7.0],
                                     frequencies=[25.0], seeds=(0, 1), cycles=60,
                                     transient=20).collect(WAVES_STORE)


RUN_COLUMNS = ["frequency", "seed", "cycles", "transient", "surface_subharmonic",
               "surface_n_peaks", "surface_f2_significance", "surface_shape", "f2_waves",
               "ev_vx_f/2_significance", "standing_f2", "ev_standing_n_peaks",
               "ev_standing_swap", "ev_standing_p_value"]


def _law_n(f, d):
    return waves.predicted_modes(f, width=200 * d, diameter=d).tolist()


def summarise(res) -> dict:
    d = res.diameter
    new = res.with_harmonic_waves()
    t = new.ok
    cols = [c for c in RUN_COLUMNS if c in t] + [c for c in t if c.startswith("harmonic_")]
    runs = records(t[cols])
    for r, path in zip(runs, t["series"], strict=True):
        r["n_law"] = _law_n(r["frequency"], d)[0]
        prof = read_series(path, names=("profile",))["profile"]
        w = waves.harmonic_wave_windows(prof, window_cycles=20, step_cycles=10,
                                        min_amplitude=waves.STANDING_AMPLITUDE_D * d)
        r["windows_20_cycles"] = records(w)
        r["windows_n_count"] = {f"{k:g}": int(v) for k, v in
                                w.loc[w["detected"], "n_peaks"].value_counts().items()}
        r["windows_detected"] = int(w["detected"].sum())
        raw = waves.harmonic_wave(prof, despike=0.0, min_amplitude=waves.STANDING_AMPLITUDE_D * d)
        r["no_despike"] = {"detected": raw.detected, "n_peaks": raw.n_peaks, "swap": raw.swap,
                           "p_value": raw.p_value}
    out: dict = {"bed": {"preset": "table_6_1", "W_over_d": 200, "h0_over_d": 15,
                         "periodic": True, "gamma": 3.0, "d_mean": d},
                 "thesis": {"fig_6_15": waves.THESIS_DISPERSION,
                            "fig_6_12_f4_experiments": {**waves.THESIS_F4_DISPERSION,
                                                        "gamma": 6.8,
                                                        "diameter": waves.THESIS_F4_DIAMETER}},
                 "detector": {"harmonic_swap": waves.HARMONIC_SWAP,
                              "p_value": waves.STANDING_P_VALUE,
                              "shuffles": waves.STANDING_SHUFFLES,
                              "min_amplitude_d": waves.STANDING_AMPLITUDE_D,
                              "despike": waves.DESPIKE_LEVEL,
                              "fundamental_share": waves.FUNDAMENTAL_SHARE,
                              "max_harmonic": waves.MAX_HARMONIC},
                 "runs_8_10_hz": runs,
                 "run_seconds": float(t["seconds"].sum()),
                 "particle_steps": float(t["particle_steps"].sum())}
    old = old_frequency_block()
    ot = old.ok.assign(periodic=True)
    out["old_store"] = {"runs": len(ot), "series_files_present": int(sum(
        isinstance(p, str) and (FIGURES / p).exists() for p in ot["series"]))}
    fits = {"a_committed_plain": old.dispersion(),
            "a_committed_quantised": waves.dispersion_quantised_of_runs(ot, diameter=d)}
    nt = t.assign(periodic=True)
    fits["b_new_runs_harmonic"] = waves.dispersion_quantised_of_runs(nt, diameter=d,
                                                                     source="harmonic")
    hi = ot[ot["frequency"] > 10.0]
    both = pd.DataFrame({
        "frequency": np.concatenate([nt["frequency"], hi["frequency"]]),
        "width_d": 200.0, "periodic": True,
        "harmonic_f2": np.concatenate([nt["harmonic_f2"].astype(bool),
                                       hi["surface_subharmonic"] == "f/2"]),
        "harmonic_f2_n_peaks": np.concatenate([nt["harmonic_f2_n_peaks"],
                                               hi["surface_n_peaks"]])})
    fits["c_new_8_10_with_committed_11_15"] = waves.dispersion_quantised_of_runs(
        both, diameter=d, source="harmonic")
    # sensitivity: the 8 Hz wave swaps between n = 2 and 3 (windows); with n = 2 there
    alt = both.copy()
    alt.loc[alt["frequency"] == 8.0, "harmonic_f2_n_peaks"] = 2.0
    fits["c_sensitivity_8_hz_as_n_2"] = waves.dispersion_quantised_of_runs(
        alt, diameter=d, source="harmonic")
    out["fits"] = fits
    rate = float(t["particle_steps"].sum() / t["seconds"].sum())
    out["cost"] = {"measured_particle_steps_per_second": rate,
                   "issue_plan_3_seeds_8_9_10_hz": str(study((0, 1, 2)).estimate(
                       workers=1, rate=rate)),
                   "remaining_seeds_1_2": str(study((1, 2)).estimate(workers=1, rate=rate)),
                   "run_here": str(study(tuple(sorted(set(int(x) for x in t["seed"])))).estimate(
                       workers=1, rate=rate))}
    out["f4"] = f4_summary(new, d)
    return out


def f4_summary(new, d) -> dict:
    kk = old_kink_block().ok
    law25 = float(waves.dispersion_law(25.0, **waves.THESIS_F4_DISPERSION,
                                       diameter=waves.THESIS_F4_DIAMETER))
    law25_own_d = float(waves.dispersion_law(25.0, **waves.THESIS_F4_DISPERSION,
                                             diameter=float(kk["d_mean"].iloc[0])))
    rows = records(kk[["gamma", "seed", "cycles", "surface_subharmonic", "surface_n_peaks",
                       "surface_wavelength_d", "surface_f4_significance", "f4_waves",
                       "ev_vy_f/4_significance", "surface_shape"]])
    seen = [r for r in rows if r["surface_subharmonic"] == "f/4"]
    nt = new.ok
    return {"frequencies_with_f4_runs": sorted({25.0}),
            "table_7_1_runs_25_hz": rows,
            "surface_f4_runs": len(seen),
            "surface_f4_wavelength_over_d": [r["surface_wavelength_d"] for r in seen],
            "experiments_f4_law_at_25_hz_over_d": law25,
            "experiments_f4_law_at_25_hz_over_d_with_the_bed_s_d": law25_own_d,
            "experiments_f4_law_with_omega_at_25_hz_over_d": float(
                waves.THESIS_F4_DISPERSION["lambda0_over_d"]
                + waves.THESIS_F4_DISPERSION["g_eff_m_s2"] / waves.THESIS_F4_DIAMETER
                / (2 * np.pi * 25.0) ** 2),
            "new_runs_harmonic_f4_detected": int(nt["harmonic_f4"].astype(bool).sum()),
            "law_against_frequency": "f4_sweep.json (run.py --plan f4: Gamma 6.8, h0/d 18, "
                                     "15-40 Hz)",
            "why_not_here": "f/4 waves need Gamma > Gamma*_1 (4.8); the stored runs here "
                            "are Table 7.1's, all at 25 Hz: one frequency"}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--store", default=str(HERE / "store"))
    ap.add_argument("--seeds", type=int, nargs="+", default=[0])
    ap.add_argument("--cycles", type=int, default=100)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--estimate", action="store_true")
    ap.add_argument("--summary-only", action="store_true")
    ap.add_argument("--plan", choices=["f2", "f4", "width"], default="f2",
                    help="f2: fig 6.15 at 8-10 Hz (default); f4: the f/4 waves against "
                         "frequency (fig 6.12's Gamma 6.8, h0/d 18, 15-40 Hz) into store_f4/; "
                         "width: 10-12 Hz in a bed --width wide into store_w<W>/")
    ap.add_argument("--width", type=float, default=300.0, help="W/d of --plan width")
    ap.add_argument("--frequencies", type=float, nargs="+", default=list(WIDTH_FREQUENCIES),
                    help="--plan width only")
    args = ap.parse_args()
    if args.plan == "width":
        st = width_study(args.seeds, args.width, args.cycles, frequencies=args.frequencies)
        print(st.estimate(workers=args.workers), flush=True)
        if args.estimate:
            return
        store = HERE / f"store_w{args.width:g}"
        res = st.collect(store) if args.summary_only else \
            st.run(store=store, workers=args.workers, threads=1)
        out = width_summary(res, args.width)
        (HERE / f"width_{args.width:g}.json").write_text(
            json.dumps(out, indent=1, default=float) + "\n")
        for r in out["runs"]:
            print(f"{r['frequency']:g} Hz seed {r['seed']}: n {r.get('harmonic_f2_n_peaks')} "
                  f"lambda/d {r['lambda_over_d']} law {r['lambda_law_over_d']:.1f}")
        print("lambda / law:", out["lambda_over_law_mean"], "+-", out["lambda_over_law_sem"],
              "; W/d 200:", out["narrow_lambda_over_law_mean"], "+-",
              out["narrow_lambda_over_law_sem"])
        return
    if args.plan == "f4":
        st = f4_study(args.seeds, args.cycles)
        print(st.estimate(workers=args.workers), flush=True)
        if args.estimate:
            return
        store = HERE / "store_f4"
        res = st.collect(store) if args.summary_only else \
            st.run(store=store, workers=args.workers, threads=1)
        out = f4_sweep_summary(res)
        (HERE / "f4_sweep.json").write_text(json.dumps(out, indent=1, default=float) + "\n")
        q = (out["fit"] or {}).get("quantised", {})
        print(f"f/4 detected in {out['detected']} of {len(out['runs'])} runs; fit", q)
        return
    st = study(args.seeds, args.cycles)
    print(st.estimate(workers=args.workers), flush=True)
    if args.estimate:
        return
    res = st.collect(args.store) if args.summary_only else \
        st.run(store=args.store, workers=args.workers, threads=1)
    summary = summarise(res)
    (HERE / "summary.json").write_text(json.dumps(summary, indent=1, default=float) + "\n")
    for k, v in summary["fits"].items():
        q = None if v is None else v.get("quantised", v)
        print(k, None if q is None else {x: q.get(x) for x in (
            "lambda0_over_d", "lambda0_over_d_error", "g_eff_m_s2", "g_eff_m_s2_error")})


if __name__ == "__main__":
    main()
