"""Deep-bed phase map (thesis fig 3.8), standing-wave wavelengths and the
dispersion law (figs 6.14, 6.15), the f/2 range and kinks (Table 7.1) from the
DEM, through :class:`dem.studies.PhaseMap` and :class:`dem.studies.StandingWaves`.

Each block of a plan is one study; its runs are kept in one of two stores,
``data/waves/phase_map`` and ``data/waves/standing_waves`` (the sweep table of
every run, resumable; a finished run is read back, not rerun).

Modes
-----
``--quick``   a few minutes: a small Table 3.1-like bed (W/d = 30, h0/d = 10)
              at five Gammas, one seed, 24 cycles; one small periodic Table
              6.1-like bed at Gamma = 3 (store in ``out/waves``). Writes
              ``fig_dem_waves_quick.json`` and ``.png``.
(default)     the thesis's runs (``--plan full``): Table 3.1 (W/d = 100, h0/d = 20,
              Gamma 0-7 step 0.2, 3 seeds; also h0/d = 10 and 40, one seed),
              Table 6.1 (the f/2 range with mu_pp = 0 and 1, lambda against f
              = 8-15 Hz at Gamma = 3, fit lambda/d = lambda0/d + (g_eff/d)/f^2),
              Table 7.1 (kinks at Gamma 4.4-7, f = 25 Hz). Hours: ``--estimate``.
              ``--plan one_seed`` / ``three_seed``: the parts of it that ran
              first. Writes ``fig_dem_waves[_<plan>].json`` / ``.png``.
``--summary-only``
              run nothing: summarise the runs already in the stores.

Run under ``nice -n 19`` (``make figures-waves`` does).
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import time

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import _common  # noqa: E402,F401  (headless backend, style)
from _common import HERE, save  # noqa: E402

import dem  # noqa: E402
from dem import waves  # noqa: E402
from dem.analysis.kinks import THESIS_KINK_SPACING, two_ball_check  # noqa: E402
from dem.studies import PhaseMap, StandingWaves  # noqa: E402

#: the stores (relative to figures/: the point keys hold the series paths)
STORES = {"phase_map": "data/waves/phase_map", "standing_waves": "data/waves/standing_waves"}
QUICK_STORES = {k: "out/waves/" + k for k in STORES}
#: particle steps per second of one single-threaded run on this machine
DEFAULT_RATE = 2.5e7


def _pm(W_d, h0_d, gammas, seeds, cycles=60, transient=20):
    return dict(kind="phase_map", preset="table_3_1", W_d=W_d, h0_d=h0_d, gammas=gammas,
                seeds=seeds, cycles=cycles, transient=transient)


def _sw(preset, W_d, h0_d, gammas, frequencies, seeds, cycles=60, transient=20, **overrides):
    return dict(kind="standing_waves", preset=preset, W_d=W_d, h0_d=h0_d, gammas=gammas,
                frequencies=frequencies, seeds=seeds, cycles=cycles, transient=transient,
                overrides=overrides)


EVERY_04 = [round(0.2 + 0.4 * i, 1) for i in range(18)]
F_SWEEP = [8.0, 9.0, 10.0, 11.0, 12.0, 15.0]
G_61 = [round(1.2 + 0.2 * i, 1) for i in range(15)]
QUICK = {"phase_map": _pm(30, 10, [1.4, 2.4, 3.4, 4.4, 5.6], [0], 24, 8),
         "waves": _sw("table_6_1", 60, 8, [3.0], [15.0], [0], 24, 8)}
#: about 1 core-hour: the thesis's beds, one seed, every other Gamma
ONE_SEED = {"phase_map": _pm(100, 20, EVERY_04, [0]),
            "waves_gamma": _sw("table_6_1", 200, 15, [round(1.6 + 0.4 * i, 1) for i in range(6)],
                               [15.0], [0], 40, 10),
            "waves_frequency": _sw("table_6_1", 200, 15, [3.0], F_SWEEP, [0], 40, 10),
            "kinks": _sw("table_7_1", 200, 40, [5.0, 6.0, 7.0], [25.0], [0], 40, 10)}
#: the thesis's runs; ``--estimate`` assumes 2.5e7 particle steps/s (the dense
#: beds ran at 6-15e6 per run, 2 runs on 2 cores: expect 2-4x its hours)
FULL = {"phase_map": _pm(100, 20, [round(0.2 * i, 1) for i in range(36)], [0, 1, 2]),
        "waves_friction": _sw("table_6_1", 200, 15, G_61, [15.0], [0], mu_pp=1.0,
                              ks_ratio_pp=1.0),
        "waves_gamma": _sw("table_6_1", 200, 15, G_61, [15.0], [0, 1, 2]),
        "waves_frequency": _sw("table_6_1", 200, 15, [3.0], F_SWEEP, [0, 1, 2]),
        "kinks": _sw("table_7_1", 200, 40, [4.4, 5.0, 5.5, 6.0, 6.5, 7.0], [25.0], [0, 1]),
        # fig 3.8 at the other two depths of ch. 3 (the thesis's experiments:
        # Gamma'_1 = 4.2 at h0/d = 10, 3.0 at 40)
        "phase_map_h10": _pm(100, 10, EVERY_04, [0]),
        "phase_map_h40": _pm(100, 40, EVERY_04, [0])}
#: the part of FULL run first (~6 core-hours): fig 3.8 with 3 seeds; the Table
#: 6.1 bed's f/2 range with mu_pp = 0 and 1 at every 0.4 from 1.2 to 4.0 and at
#: 1.4, 1.8 (seed 0). Every run is also a FULL run (the same points).
_G3 = sorted([round(1.2 + 0.4 * i, 1) for i in range(8)] + [1.4, 1.8])
THREE_SEED = {"waves_gamma": dict(FULL["waves_gamma"], seeds=[0], gammas=_G3),
              "waves_friction": dict(FULL["waves_friction"], gammas=_G3),
              "phase_map": FULL["phase_map"]}
PLANS = {"quick": QUICK, "one_seed": ONE_SEED, "three_seed": THREE_SEED, "full": FULL}
THESIS = {"phase_map_fig_3_8": waves.THESIS_RANGES,
          "wavelength_fig_6_15": waves.THESIS_DISPERSION,
          "wavelength_fig_6_14": "independent of Gamma (1.6-3.6 at 15 Hz)",
          "f2_range_mu_pp_1": waves.THESIS_F2_RANGE["mu_pp_1"],
          "f2_range_mu_pp_0": waves.THESIS_F2_RANGE["mu_pp_0"],
          "kink_spacing": {k: f"h0/l = {v['slope']:g} (Gamma - {v['onset']:g})"
                           for k, v in THESIS_KINK_SPACING.items()}}


def study_of(block: dict):
    """The block's study: its preset sized by Scene.preset."""
    scene = dem.Scene.preset(block["preset"], width_d=block["W_d"], h0_d=block["h0_d"],
                             **block.get("overrides", {}))
    kw = dict(gammas=block["gammas"], seeds=block["seeds"], cycles=block["cycles"],
              transient=block["transient"])
    if block["kind"] == "phase_map":
        return PhaseMap(scene, **kw)
    return StandingWaves(scene, frequencies=block["frequencies"], **kw)


def _ok(result):
    """A block's finished runs seed by seed, Gamma by Gamma (the order of its sweep)."""
    t = result.ok
    return t.sort_values([c for c in ("seed", "gamma", "frequency") if c in t], kind="stable")


def _rows(result, block) -> list[dict]:
    """A block's runs for the JSON: the table's columns, the bed's size beside them."""
    from dem.studies.waves import records
    drop = {"scene", "series", "point_key", "code_version", "threads", "traceback", "signal",
            "peaks", "flight_times"}
    if result is None:
        return []
    t = _ok(result)
    return [{"W_over_d": block["W_d"], "h0_over_d": block["h0_d"], **r}
            for r in records(t[[c for c in t.columns if c not in drop]])]


def summarise(plan_name: str, plan: dict, results: dict, t0: float) -> dict:
    """The figure's JSON from the blocks' results (None: a block with no run yet)."""
    pm = results["phase_map"]
    if pm is None:
        raise SystemExit("no phase-map run in the store: nothing to summarise")
    gam, fric = results.get("waves_gamma"), results.get("waves_friction")
    freq, kinks = results.get("waves_frequency"), results.get("kinks")
    fric_t = fric.ok if fric is not None else None
    same = None
    if gam is not None and fric_t is not None:
        g = gam.ok
        same = g[g["gamma"].isin(set(fric_t["gamma"])) & g["seed"].isin(set(fric_t["seed"]))]
    wave_results = [r for k, r in results.items() if k.startswith("waves") and
                    k != "waves_friction" and r is not None]
    return {
        "mode": plan_name,
        "points_run": {k: f"{0 if r is None else len(r.ok)} of {len(study_of(plan[k]).plan())}"
                       for k, r in results.items()},
        "run_seconds": {k: 0.0 if r is None else float(sum(_ok(r)["seconds"].tolist()))
                        for k, r in results.items()},
        "summary_seconds": time.perf_counter() - t0,
        "phase_map": {"share_per_gamma": pm.shares().reset_index().to_dict("records"),
                      "ranges": pm.ranges().reset_index().to_dict("records"),
                      "seeds": waves.onsets_per_seed(pm.ok)},
        "f2_range_table_6_1": {
            "mu_pp_0": None if gam is None else gam.f2_range(),
            "mu_pp_1": None if fric is None else fric.f2_range(),
            "mu_pp_0_same_gammas_as_mu_pp_1": None if same is None else waves.f2_range(same)},
        "wavelengths": [w for r in wave_results for w in r.wavelengths()],
        # fig 6.15 is at Gamma = 3: the frequency block alone
        "dispersion_fit": None if freq is None else freq.dispersion(),
        # Table 7.1's runs when the plan has them, else fig 3.8's (each run's kinks)
        "kinks": kinks.kinks() if kinks is not None else pm.kinks(),
        "two_ball_check": two_ball_check(pm.ok),
        "two_ball_check_table_7_1": kinks.two_ball_check() if kinks is not None else [],
        "phase_map_by_depth": {
            f"h0/d = {plan[k]['h0_d']:g}": {"runs": len(r.ok),
                                            "ranges": r.ranges().reset_index().to_dict("records"),
                                            "seeds": waves.onsets_per_seed(r.ok)}
            for k, r in results.items() if k.startswith("phase_map_h") and r is not None},
        "thesis": THESIS,
        "runs": {k: _rows(r, plan[k]) for k, r in results.items()},
    }


def figure(results: dict):
    import matplotlib.pyplot as plt
    panels = [k for k in ("waves_gamma", "waves", "waves_frequency") if results.get(k)]
    fig, axes = plt.subplots(1 + len(panels), 1, figsize=(7.5, 3.4 + 2.8 * len(panels)),
                             height_ratios=[1.3] + [1] * len(panels), squeeze=False)
    pm = results["phase_map"]
    pm.plot(axes[0, 0])
    t = pm.ok
    axes[0, 0].set_title(f"DEM phase map (fig 3.8): {pm.params['scene_name']}, "
                         f"{t['seed'].nunique()} seed(s)", fontsize=8)
    for ax, k in zip(axes[1:, 0], panels):
        results[k].plot(ax)
    fig.tight_layout()
    return fig


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="the same as --plan quick")
    ap.add_argument("--plan", choices=sorted(PLANS), default="full")
    ap.add_argument("--blocks", nargs="+", default=None,
                    help="run only these blocks of the plan (the summary reads them all)")
    ap.add_argument("--summary-only", action="store_true",
                    help="run nothing: summarise the runs already in the stores")
    ap.add_argument("--estimate", action="store_true")
    ap.add_argument("--rate", type=float, default=DEFAULT_RATE)
    ap.add_argument("--workers", type=int, default=1)
    a = ap.parse_args(argv)
    plan_name = "quick" if a.quick else a.plan
    plan = PLANS[plan_name]
    if a.blocks and not set(a.blocks) <= set(plan):
        ap.error(f"--blocks must be among {sorted(plan)}, got {a.blocks}")
    os.chdir(HERE)                       # the stores' paths are relative to figures/
    stores = QUICK_STORES if plan_name == "quick" else STORES
    if a.estimate:
        est = {k: str(study_of(b).estimate(workers=a.workers, rate=a.rate))
               for k, b in plan.items()}
        print(json.dumps(est, indent=1))
        return
    t0 = time.perf_counter()
    results: dict = {}
    for name, block in plan.items():
        study, store = study_of(block), stores[block["kind"]]
        if not a.summary_only and (not a.blocks or name in a.blocks):
            res = study.run(store, workers=a.workers, threads=1)
            failed = res.table[res.table["error"].notna()]
            if len(failed):
                raise SystemExit(f"{name}: {len(failed)} run(s) failed, first: "
                                 f"{failed['error'].iloc[0]}")
            print(f"{name}: {len(res.table)} runs, {time.perf_counter() - t0:.0f} s so far",
                  flush=True)
        try:
            results[name] = study.collect(store)
        except ValueError:                   # no run of this block yet
            results[name] = None
    if a.blocks and not a.summary_only:
        return
    stem = "fig_dem_waves" if plan_name == "full" else f"fig_dem_waves_{plan_name}"
    summary = summarise(plan_name, plan, results, t0)
    path = HERE / f"{stem}.json"
    path.write_text(json.dumps(summary, indent=1, default=_json_default) + "\n")
    print(f"wrote {path.name}: {summary['points_run']}")
    fig = figure(results)
    if plan_name == "one_seed":                 # the committed ones (named for the gallery)
        save(fig, "fig_dem_waves_one_seed.png")
    elif plan_name == "three_seed":
        save(fig, "fig_dem_waves_three_seed.png")
    else:
        save(fig, f"{stem}.png")


def _json_default(o):
    import numpy as np
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.bool_):
        return bool(o)
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o).__name__)


if __name__ == "__main__":
    main()
