"""Chapter 5 figures and numbers from the stored runs of ``ch5_sweep.py``
(issues 9, 26): side-wall convection, the mound, the asymmetric heap, the ch. 5.2
convection measures and the wall forces and collisions by phase, beside the
thesis, every one a :class:`dem.studies.Convection` result read back from the
store (no run is started here).

Reads ``figures/data/ch5/full/`` (the runs table and the runs' series,
committed) and writes into ``figures/``:

* ``fig_dem_5_1_5_2.png``   bed, surface profile and mound, long-term velocity
  (W/d = 100, h0/d = 20, Gamma = 1.5)
* ``fig_dem_5_3.png``       asymmetric heap with Gamma_h = 0.3 and the same bed without it (Table 5.1)
* ``fig_dem_5_4_5_7.png``   two interacting cells (W/d = 50, h0/d = 75, Gamma = 1.6), the
  (5.1)/(5.2) fits, u(y), centreline v(y)
* ``fig_dem_onset.png``     Delta y_w (3.3) against Gamma, walls and periodic sides
* ``fig_dem_5_8_5_13.png``  w against W, h against h0 and a w, w j_d against a w, mu_pw and e
* ``fig_dem_5_14_5_16.png`` floor and wall forces by phase, the wall shear in flight, the wall collision rate
* ``fig_dem_5_17.png``      velocities relative to the centre of mass at the six phases of fig 5.17
* ``dem_ch5.json`` / ``dem_ch5.csv``  every chapter-5 number and trend beside the thesis's
  (the studies' ``summary()["numbers"]``), with the seeds, cycles and uncertainty, a
  verdict and, in ``meta``, the wall time per study

A study that was not run leaves its panel empty and its numbers out. Usage:
``python figures/fig_dem_ch5.py`` (about half a minute: the block-replicate
fits of fig 5.5), ``--quick`` for the quick runs (outputs to the git-ignored
``figures/out/ch5_quick/``).
"""
from __future__ import annotations

import argparse
import json
import sys

import pandas as pd

from _common import HERE, output_dir, save, set_output_dir

sys.path.insert(0, str(HERE))
import ch5_sweep as cs  # noqa: E402
from dem.plot import convection as pc  # noqa: E402
from dem.studies.convection import collect_studies, store_seeds  # noqa: E402

#: the order of the numbers in dem_ch5.json (the figures' order)
ORDER = ("fig_5_1", "fig_5_3", "fig_5_4", "onset", "onset_3_1", "w_vs_W", "h_vs_h0", "vs_aw",
         "vs_mu_pw", "vs_e", "periodic", "forces")
TREND_PANELS = {"w_vs_W": "width", "h_vs_h0": "depth", "vs_aw": "drive",
                "vs_mu_pw": "wall_friction", "vs_e": "restitution", "periodic": "periodic"}


def maybe_save(fig, name: str) -> None:
    """Save a figure (a study not run has none)."""
    if fig is not None:
        save(fig, name)


def results(mode: str) -> tuple[dict, dict]:
    """``({study: ConvectionResult}, {study: seeds})`` read back from the store
    of ``mode`` at every seed it holds (:func:`dem.studies.convection.collect_studies`),
    fig 5.8's wide beds (``w_vs_W_wide``) joined to ``w_vs_W``."""
    store = cs.store(mode)
    return collect_studies(cs.studies(mode, seeds=store_seeds(HERE / store)), store,
                           join={"w_vs_W_wide": "w_vs_W"})


def three_seeds(mode: str, S: dict, res: dict) -> dict:
    """The cost of seeds 0-2 for every study (``Convection.estimate()``, one worker):
    the runs and core-hours of the 3-seed plans and of the seeds 1, 2 they add."""
    S3 = cs.studies(mode, seeds=(0, 1, 2))
    e1 = [s.estimate(workers=1) for plans in S.values() for s in plans]
    e3 = [s.estimate(workers=1) for plans in S3.values() for s in plans]
    ran = [s.estimate(workers=1) for k, plans in S.items() for s in plans if k != "onset_3_1"]
    h = sum(e.core_seconds for e in e3) / 3600
    add = (sum(e.core_seconds for e in e3) - sum(e.core_seconds for e in e1)) / 3600
    return {"runs": int(sum(e.runs for e in e3)), "core_hours": round(h, 2),
            "added_runs": int(sum(e.runs for e in e3) - sum(e.runs for e in e1)),
            "added_core_hours": round(add, 2),
            "estimate_over_measured": round(sum(e.core_seconds for e in ran) / max(
                1.0, float(sum(r.ok.wall_seconds[r.ok.seed == 0].sum() for k, r in res.items()
                               if k != "onset_3_1"))), 3),
            "how": "dem.studies.Convection(..., seeds=[0, 1, 2]).estimate(workers=1) per study "
                   "(at Convection.rate; estimate_over_measured compares the seed-0 plans' "
                   "with the committed seed-0 runs' wall seconds)"}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true",
                    help="the quick runs; outputs to figures/out/ch5_quick/ (git-ignored)")
    ap.add_argument("--out", default=None, help="folder for the figures and numbers")
    a = ap.parse_args(argv)
    mode = "quick" if a.quick else "full"
    set_output_dir(a.out or (HERE / "out" / "ch5_quick" if a.quick else None))
    S = cs.studies(mode)
    store = cs.store(mode)
    try:
        res, seeds = results(mode)
    except ValueError as exc:
        raise SystemExit(f"{exc} (run figures/ch5_sweep.py{' --quick' if a.quick else ''})") from None
    full = mode == "full"           # block-replicate fits of fig 5.5 on the thesis's beds only
    cells, heap = pc.figure_cells(res["fig_5_1"]), pc.figure_heap(res["fig_5_3"])
    maybe_save(cells, "fig_dem_5_1_5_2.png")
    maybe_save(heap, "fig_dem_5_3.png")
    profile = pc.figure_profile(res["fig_5_4"], block_fits=full)
    maybe_save(profile, "fig_dem_5_4_5_7.png")
    onset = pc.figure_onset([res[k] for k in ("onset", "onset_3_1") if k in res])
    maybe_save(onset, "fig_dem_onset.png")
    trends = pc.figure_trends({v: res[k] for k, v in TREND_PANELS.items()})
    maybe_save(trends, "fig_dem_5_8_5_13.png")
    forces, phases = pc.figure_forces(res["forces"]), pc.figure_phase_velocity(res["forces"])
    maybe_save(forces, "fig_dem_5_14_5_16.png")
    maybe_save(phases, "fig_dem_5_17.png")
    numbers = []
    for name in ORDER:
        if name in res:
            for n in res[name].numbers(block_fits=full):
                numbers.append({**{k: n[k] for k in list(n)[:-1]}, "mode": mode, "note": n["note"]})
    t = pd.read_parquet(f"{store}/runs.parquet")
    failed = t[t.error.notna()] if "error" in t else t.iloc[:0]
    t = t[t.error.isna()] if "error" in t else t
    meta = {"mode": mode, "runs": int(len(t)), "failed_runs": int(len(failed)),
            "code_versions": sorted(map(str, t.code_version.unique())) if len(t) else [],
            "points_run": {s: f"{len(r.ok)} of {r.params['planned']}" for s, r in res.items()},
            "wall_seconds": {s: float(r.ok.wall_seconds.sum()) if len(r.ok) else 0.0
                             for s, r in res.items()},
            "machine": "one sweep worker, one numba thread, nice 19, on a shared 2-core machine "
                       "(the other core busy)",
            "particle_steps": float(t.particle_steps.sum()) if len(t) else 0.0,
            "untrustworthy_runs": int((~t.trustworthy.astype(bool)).sum()) if len(t) else 0,
            "uncertainty": "standard error over cycle blocks (block_cycles per run) and, where "
                           "there are several seeds, the larger of that and seed std/sqrt(n)",
            "seeds": {k: v for k, v in seeds.items() if len(res[k].ok)},
            "seed_averaging": "each point's measures averaged over its seeds, error max(block "
                              "error of the mean, seed std/sqrt(n)); trends are slopes through "
                              "these means weighted by their errors",
            "three_seeds": three_seeds(mode, S, res)}
    folder = output_dir()
    (folder / "dem_ch5.json").write_text(json.dumps({"meta": meta, "numbers": numbers},
                                                    indent=1) + "\n")
    pd.DataFrame(numbers).to_csv(folder / "dem_ch5.csv", index=False)
    print(f"wrote {folder / 'dem_ch5.json'}, .csv ({len(numbers)} numbers)")
    print(pd.DataFrame(numbers).verdict.value_counts().to_string())


if __name__ == "__main__":
    main()
