"""Chapter 5 runs (issues 9, 26): side-wall convection, mounds, the asymmetric
heap and the wall forces by phase, as :class:`dem.studies.Convection` studies.

Every study below is one or two ``Convection`` plans on the thesis's beds; all
of them run into one store, ``figures/data/ch5/full/`` (committed: the sweep
table ``runs.parquet`` and ``series/<key>.nc`` for the runs whose figures need
fields), so points shared by several studies run once and an interrupted sweep
continues where it stopped. ``fig_dem_ch5.py`` reads the store back without
running anything (``make figures-ch5-plot``).

===========  =============================================================
fig_5_1      fig 5.1/5.2: W/d = 100, h0/d = 20, Gamma = 1.5; 421 cycles, 400 averaged
             (the thesis: 821 cycles, 800 averaged)
fig_5_3      fig 5.3: Table 5.1 (W/d = 100, h0/d = 10, Gamma_v = 1.5, Gamma_h = 0.3) and
             Gamma_h = 0; 100 cycles, the last 50 averaged (as the thesis)
fig_5_4      figs 5.4-5.7: W/d = 50, h0/d = 75, Gamma = 1.6; 160 cycles, 130 averaged (as
             the thesis), 10 blocks of 13 for the fit errors
onset        ch. 3.2: Delta y_w at Gamma 0.8-2.0 with walls, 0.8, 1.2, 1.6, 2.0 with
             periodic sides (Table 5.2 bed, W/d = 50, h0/d = 20); 60 cycles, 40 averaged
             in 5 blocks of 8
onset_3_1    the same on the phase-map bed of Table 3.1 (W/d = 100, mu_pw = 0.1)
w_vs_W       fig 5.8: w against W/d = 20-100 for h0/d = 10, 20, 30
w_vs_W_wide  fig 5.8's flat part (h0/W < 0.2): W/d = 150, 200 at h0/d = 10, 20
h_vs_h0      fig 5.9: h against h0/d = 10-75 at W/d = 50
vs_aw        figs 5.10, 5.11: h and w j_d against a w / sqrt(g d) (Gamma 1.2-2.0 at 20 Hz,
             15 and 25 Hz at Gamma 1.6); 240 cycles, 220 averaged in 27 blocks of 8
vs_mu_pw     fig 5.12: w j_d against the wall friction mu_pw = 0.1, 0.3, 0.5, 1.0
vs_e         fig 5.13: w j_d against e = e_pp = e_pw = 0.5, 0.7, 0.8, 0.9, 0.95; 240
             cycles, 220 averaged in 27 blocks of 8
vs_aw_60,    vs_aw and vs_e over 60 cycles (40 averaged), as run before issue 30: kept in
vs_e_60      the store for comparison, no numbers in dem_ch5.json
periodic     ch. 5.2: periodic sides give j_d = 0 (the onset's Gamma = 1.6 pair)
forces       figs 5.14-5.17: wall forces and wall collisions by phase, Table 5.2 bed at
             Gamma = 1.6; 200 samples a cycle, 120 cycles, 100 averaged (as the thesis)
===========  =============================================================

The Table 5.2 studies run 60 cycles (40 averaged) like the onset, so their
Gamma = 1.2-2.0 points and the base bed are the onset's points. The committed
runs: every study at seed 0, and some at seeds 1 and 2 (issue 30:
``figures/dem_ch5.json``, meta ``points_run`` and ``seeds``); the series of the
Table 5.2 and Table 3.1 (onset_3_1) sweep runs and of fig 5.1's seeds 1 and 2
(no figure or number reads them: their numbers are table columns) are not
committed; the series that are kept are compacted
(:func:`dem.studies.convection.compact_run_series`: float32, v blocks only).

``--quick``: tiny beds (W/d 10-40, h0/d 6-24) and 25-50 cycles into the
git-ignored ``figures/out/ch5/quick/``, a check of the whole pipeline.
``--seeds 0 1 2`` runs every chosen study at these seeds (default 0; the store
keeps each seed's run as its own point, ``fig_dem_ch5.py`` averages them).
``--store DIR`` runs into another store (relative to figures/, e.g. a scratch
copy of the committed one; default the mode's).
``--estimate`` prints each study's cost (:meth:`dem.studies.base.Plan.estimate`).
Each sweep worker runs numba with ``--threads`` threads (default 1: on a busy
machine a parallel region waiting for a second thread costs a time slice per step).

Usage::

    python figures/ch5_sweep.py --quick [--workers 1] [--only forces]
    python figures/ch5_sweep.py --only fig_5_1 onset   # full mode (make figures-ch5: all)
    python figures/ch5_sweep.py --estimate
    python figures/ch5_sweep.py --only vs_e --seeds 1 2 --store out/ch5/scratch --workers 1
"""
from __future__ import annotations

import argparse
import functools
import os
import pathlib
import time

import dem
from dem.studies import Convection as _Convection

HERE = pathlib.Path(__file__).resolve().parent
#: the stores, relative to figures/ (the runs' series paths are stored relative to it)
STORES = {"full": "data/ch5/full", "quick": "out/ch5/quick"}


def store(mode: str) -> str:
    """The store of a mode, relative to figures/ (the scripts run from there)."""
    if mode not in STORES:
        raise ValueError(f"mode must be one of {list(STORES)}, got {mode!r}")
    os.chdir(HERE)
    return STORES[mode]


def studies(mode: str, seeds=(0,)) -> dict:
    """``{name: [Convection, ...]}`` of one mode (``"quick"`` or ``"full"``);
    ``seeds``: the seeds of every study (default 0; ``fig_dem_ch5.results`` reads
    every seed the store holds)."""
    if mode not in STORES:
        raise ValueError(f"mode must be one of {list(STORES)}, got {mode!r}")
    q = mode == "quick"
    Convection = functools.partial(_Convection, seeds=list(seeds))  # noqa: N806

    def pick(quick, full):
        return quick if q else full

    s52 = dem.Scene.preset("table_5_2", settle_time=pick(0.15, 0.3))
    s51 = dem.Scene.preset("table_5_1", settle_time=pick(0.15, 0.3))
    s31 = dem.Scene.preset("table_3_1", settle_time=0.3, gamma_h=0.0, frequency=20.0)
    run = pick(dict(cycles=25, transient=5, block_cycles=5),
               dict(cycles=60, transient=20, block_cycles=8))
    base = pick(dict(widths=[16], depths=[10]), dict(widths=[50], depths=[20]))
    gammas = pick([0.8, 1.2, 1.6, 2.0], [0.8, 0.9, 1.0, 1.1, 1.2, 1.4, 1.6, 1.8, 2.0])
    S = {}
    S["fig_5_1"] = [Convection(s52, sweep="cells", widths=[pick(40, 100)], depths=[pick(8, 20)],
                               gammas=[1.5], **pick(dict(cycles=50, transient=10, block_cycles=10),
                                                    dict(cycles=421, transient=21,
                                                         block_cycles=25)))]
    S["fig_5_3"] = [Convection(s51, sweep="heap", widths=[pick(40, 100)], depths=[pick(6, 10)],
                               gammas=[1.5], gammas_h=[0.3, 0.0],
                               **pick(dict(cycles=40, transient=10, block_cycles=6),
                                      dict(cycles=100, transient=50, block_cycles=10)))]
    S["fig_5_4"] = [Convection(s52, sweep="profile", widths=[pick(16, 50)], depths=[pick(24, 75)],
                               gammas=[1.6], **pick(dict(cycles=40, transient=8, block_cycles=8),
                                                    dict(cycles=160, transient=30,
                                                         block_cycles=13)))]
    onset_bed = pick(dict(widths=[15], depths=[10]), base)
    S["onset"] = [Convection(s52, sweep="onset", gammas=gammas, laterals=["walls"], **onset_bed,
                             **run),
                  Convection(s52, sweep="onset", gammas=pick(gammas, [0.8, 1.2, 1.6, 2.0]),
                             laterals=["periodic"], **onset_bed, **run)]
    if not q:
        S["onset_3_1"] = [Convection(s31, sweep="onset", widths=[100], depths=[20],
                                     gammas=gammas, laterals=["walls", "periodic"], mu_pw=[0.1],
                                     restitution=[0.8], **run)]
    S["w_vs_W"] = [Convection(s52, sweep="width", widths=pick([10, 16, 24], [20, 30, 50, 75, 100]),
                              depths=pick([6, 10], [10, 20, 30]), **run)]
    S["w_vs_W_wide"] = [Convection(s52, sweep="width", widths=pick([30, 40], [150, 200]),
                                   depths=pick([6], [10, 20]), **run)]
    S["h_vs_h0"] = [Convection(s52, sweep="depth", widths=base["widths"],
                               depths=pick([6, 10, 16], [10, 20, 30, 50, 75]), **run)]
    # figs 5.10/5.11 over 240 cycles too (fig 5.10's fall of h was not resolved over 60)
    long = pick(run, dict(run, cycles=240))
    S["vs_aw"] = [Convection(s52, sweep="drive", gammas=pick([1.2, 1.6, 2.0],
                                                             [1.2, 1.4, 1.6, 1.8, 2.0]),
                             **base, **long)]
    if not q:
        S["vs_aw"].append(Convection(s52, sweep="drive", frequencies=[15.0, 25.0], **base,
                                     **long))
    S["vs_mu_pw"] = [Convection(s52, sweep="wall_friction",
                                mu_pw=pick([0.1, 0.4, 1.0], [0.1, 0.3, 0.5, 1.0]), **base, **run)]
    # fig 5.13 over 240 cycles (220 averaged, 27 blocks): its change of slope at e = 0.7
    # was -0.69 +- 0.74 over 60 (issue 30: "resolve with more cycles")
    S["vs_e"] = [Convection(s52, sweep="restitution",
                            restitution=pick([0.5, 0.8, 0.9], [0.5, 0.7, 0.8, 0.9, 0.95]),
                            **base, **long)]
    if not q:   # figs 5.10-5.13 over 60 cycles, as run before issue 30 (kept, no numbers)
        S["vs_aw_60"] = [Convection(s52, sweep="drive", gammas=[1.2, 1.4, 1.6, 1.8, 2.0],
                                    **base, **run),
                         Convection(s52, sweep="drive", frequencies=[15.0, 25.0], **base, **run)]
        S["vs_e_60"] = [Convection(s52, sweep="restitution", restitution=[0.5, 0.7, 0.8, 0.9,
                                                                           0.95],
                                   **base, **run)]
    S["periodic"] = [Convection(s52, sweep="periodic", laterals=["walls", "periodic"], **base,
                                **run)]
    S["forces"] = [Convection(s52, sweep="forces", record="forces", samples_per_cycle=pick(100, 200),
                              **base, **pick(dict(cycles=30, transient=6, block_cycles=6),
                                             dict(cycles=120, transient=20, block_cycles=10)))]
    return S


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="tiny beds, few cycles (~10 min)")
    ap.add_argument("--workers", type=int, default=None,
                    help="sweep processes (default: 1 quick, 2 full)")
    ap.add_argument("--threads", type=int, default=1, help="numba threads per worker")
    ap.add_argument("--only", nargs="+", help="run only these studies")
    ap.add_argument("--estimate", action="store_true", help="print the cost estimate and exit")
    ap.add_argument("--seeds", nargs="+", type=int, default=[0],
                    help="seeds of every chosen study (default 0)")
    ap.add_argument("--store", default=None,
                    help="store folder relative to figures/ (default the mode's)")
    a = ap.parse_args(argv)
    mode = "quick" if a.quick else "full"
    workers = a.workers or (1 if a.quick else 2)
    if any(s < 0 for s in a.seeds) or len(set(a.seeds)) != len(a.seeds):
        raise SystemExit(f"--seeds must be distinct non-negative integers, got {a.seeds}")
    S = studies(mode, seeds=a.seeds)
    unknown = set(a.only or ()) - set(S)
    if unknown:
        raise SystemExit(f"--only must name studies of {list(S)}, got {sorted(unknown)}")
    folder = store(mode)
    if a.store:
        folder = a.store
    for name, plans in S.items():
        if a.only and name not in a.only:
            continue
        for study in plans:
            if a.estimate:
                print(f"{name:10s} {study.estimate(store=folder, workers=workers, threads=a.threads)}")
                continue
            t = time.perf_counter()
            res = study.run(store=folder, workers=workers, threads=a.threads)
            bad = res.table[res.table["error"].notna()] if "error" in res.table else []
            print(f"{name}: {len(res.table)} runs, {len(bad)} failed, "
                  f"{time.perf_counter() - t:.0f} s")


if __name__ == "__main__":
    main()
