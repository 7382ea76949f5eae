"""The vibrated wedge hopper in the DEM (thesis ch. 8, figs 8.2-8.6).

* fig 8.2: D/D0 against a w / sqrt(g d) at f = 20 Hz for several Gamma (Table 8.1
  contact laws and 45 deg wedge; the bed is smaller than Table 8.1's 5000
  particles, see the JSON's ``scene`` and ``note``), beside the experimental marks.
* fig 8.4: instantaneous rate per phase bin over D0 beside sqrt(g_eff/g) of the model.
* fig 8.6: the DEM's D/D0 against Gamma beside ``bounceball.hopper.discharge_ratio``
  (8.5)-(8.6) with dphi fitted to the DEM at Gamma = 2 (fitted dphi, chi2).
* Beverloo: D0 against the exit width, fitted k of D0 ~ (W_e - k d)^(3/2).
* figs 8.3/8.5: the closed Table 8.2 hopper (Gamma = 2, f = 5 Hz): long-term velocity
  field (up the inclined walls, down the centre) and the inclined-wall shear by phase.

Writes ``fig_dem_hopper.json`` (every number), ``fig_dem_hopper.csv`` (the D/D0
table, averaged over the seeds' beds), ``fig_dem_hopper_seeds.csv`` (every bed and
Gamma) and ``fig_dem_hopper.png``. The default bed is small (W_e = 6 d, 200
particles, h0/W_e ~ 1.9) with springs softened to a 5 % overlap, for cost;
``--table`` runs Table 8.1's own bed (about 1.5 h on one core) and writes
``fig_dem_hopper_table.*`` instead. ``--quick`` (about
10 minutes, 8 measured cycles per point) writes into ``figures/out/`` unless
``--out`` is given.
Run with ``make figures-hopper`` (full) or ``python figures/fig_dem_hopper.py --quick``;
``--only beverloo`` reruns the Beverloo runs alone into the existing JSON's
``beverloo`` key (same mode flags; the PNG is left as it was).
"""
from __future__ import annotations

import argparse
import hashlib
import json
import math
import pathlib
import time

import numpy as np
import pandas as pd

import _common
from _common import plt, save

import dem
from bounceball.hopper import discharge_ratio
from dem import hopper as H

HERE = pathlib.Path(__file__).resolve().parent
TWO_PI = 2 * math.pi

# overlap: allowed overlap at the reference impact velocity (2.14)-(2.18); Table 8.1's
# constants are overlap = 0.01. The open hopper runs soften them to 0.05 (dt 5x longer);
# the closed Table 8.2 run keeps the table's (softened, its heavy bed landing at
# 2 a w = 1.2 m/s overlaps by 0.39 radii).
QUICK = dict(we_d=6, n=200, overlap=0.05, cycles=10, transient=2, gammas=[0.5, 1.0, 2.0, 3.0],
             seeds=[0],
             beverloo_we=[5, 6, 8, 10], beverloo_cycles=6, closed_cycles=5, closed_transient=1,
             closed_block=None,
             phase_gammas=[2.0], bins=10)
# the default (committed numbers): the quick bed, 3x longer, six Gamma (a w/sqrt(gd) 0.3-2.8);
# the closed Table 8.2 bed over 120 cycles, 20 of transient, positions compared 2 cycles apart
# (the bed carries f/2 waves), blocks of 5 such displacements (10 cycles) for the error
FULL = dict(QUICK, cycles=30, transient=3, gammas=[0.4, 0.8, 1.2, 2.0, 2.8, 3.5], seeds=[0, 1, 2],
            beverloo_we=[5, 6, 7, 8, 10], beverloo_cycles=12, closed_cycles=120,
            closed_transient=20, closed_block=5,
            phase_gammas=[2.0, 3.5],
            bins=20)
# Table 8.1 itself (W_e = 10 d, N = 5000, h0/W_e = 6.5, overlap 0.01): 3-4 min per Gamma
# and seed on one core (make figures-hopper-table)
TABLE = dict(FULL, we_d=10, n=5000, overlap=0.01, beverloo_we=[6, 8, 10, 12])


def hopper_scene(p: dict, gamma: float, **kw) -> dem.Scene:
    d = 1e-3
    base = dict(n_particles=p["n"], width=p["we_d"] * d, gamma=gamma, settle_time=0.15,
                overlap=p["overlap"])
    base.update(kw)
    return dem.Scene.preset("table_8_1", **base)


class RunStore:
    """Finished discharge runs on disk, one JSON per (seed, Gamma) (Gamma 0 is
    the seed's D0), so that an interrupted or split-up job continues where it
    stopped: a run is reused only if it was made with the same bed and run
    parameters (``KEY``). The store lives in the git-ignored ``figures/out/``;
    ``--fresh`` ignores it. Each seed's poured bed is remade (seeded, the same
    bed) only when one of its runs is missing."""

    KEY = ("we_d", "n", "overlap", "cycles", "transient", "bins")

    def __init__(self, folder: pathlib.Path | None, p: dict):
        self.folder = folder
        # ... and the same dem source (any change to the package invalidates the store)
        src = pathlib.Path(dem.__file__).resolve().parent
        digest = hashlib.sha1()
        for f in sorted(src.glob("*.py")):
            digest.update(f.name.encode() + f.read_bytes())
        self.key = {**{k: p[k] for k in self.KEY}, "dem_source": digest.hexdigest()}
        if folder is not None:
            folder.mkdir(parents=True, exist_ok=True)

    @staticmethod
    def name(seed: int, gamma: float) -> str:
        return f"seed{seed}_gamma{gamma:g}"

    def get(self, name: str) -> dict | None:
        if self.folder is None or not (self.folder / f"{name}.json").exists():
            return None
        rec = json.loads((self.folder / f"{name}.json").read_text())
        return rec if rec.get("key") == self.key else None

    def put(self, name: str, rec: dict) -> None:
        if self.folder is not None:
            tmp = self.folder / f"{name}.tmp"
            tmp.write_text(json.dumps(dict(rec, key=self.key), default=float) + "\n")
            tmp.replace(self.folder / f"{name}.json")


def _discharge_run(sc: dem.Scene, p: dict, bed, want_phases: bool) -> dict:
    """One discharge run as a plain record (the Rate, seconds, flags, and the
    exit phases inside the measured window when asked)."""
    run = H.run_discharge(sc, cycles=p["cycles"], transient_cycles=p["transient"], bed=bed,
                          threads=1)
    rec = dict(rate=run.rate._asdict(), seconds=run.seconds, flags=len(run.flags),
               fill_height_over_we=run.fill_height / sc.width)
    if want_phases:
        ex = run.crossings
        ex = ex[(ex["time"] >= run.start) & (ex["time"] < run.stop)]
        rec["phases"] = ex["phase"].to_numpy().tolist()
    return rec


def discharge_table(p: dict, log, store: RunStore | None = None):
    """D0 and D at each Gamma, each seed from its own poured bed (shared by its
    Gammas); returns the table (per Gamma: D/D0 as the mean over seeds of
    each bed's D/D0, error the larger of the propagated one and the seeds'
    standard error), the D0 record, the pooled exits of the phase-resolved
    Gammas and the per-seed table. Finished runs are taken from ``store``
    when it has them."""
    store = store or RunStore(None, p)
    per_seed, d0s, phases = [], [], {}
    for seed in p["seeds"]:
        bed = None

        def run_or_reuse(gamma: float, seed=seed) -> dict:
            nonlocal bed
            rec = store.get(store.name(seed, gamma))
            if rec is not None:
                log(f"seed {seed}, Gamma = {gamma}: reused from {store.folder}")
                return rec
            sc0 = hopper_scene(p, 0.0, seed=seed)
            if bed is None:
                t0 = time.perf_counter()
                bed = H.pour(sc0, threads=1)
                log(f"seed {seed}: poured {sc0.n_particles} particles in "
                    f"{time.perf_counter() - t0:.0f} s")
            rec = _discharge_run(hopper_scene(p, gamma, seed=seed), p, bed,
                                 gamma in p["phase_gammas"])
            store.put(store.name(seed, gamma), rec)
            return rec

        r0 = run_or_reuse(0.0)
        rate0 = H.Rate(**r0["rate"])
        log(f"seed {seed}: D0 = {rate0.rate:.1f} +- {rate0.error:.1f} /s "
            f"({rate0.exits} exits, h0/W_e = {r0['fill_height_over_we']:.2f}, "
            f"{r0['seconds']:.0f} s)")
        d0s.append(dict(seed=seed, rate=rate0.rate, error=rate0.error, exits=rate0.exits,
                        mass_rate=rate0.mass_rate,
                        fill_height_over_we=r0["fill_height_over_we"], seconds=r0["seconds"]))
        for g in p["gammas"]:
            sc = hopper_scene(p, g, seed=seed)
            r = run_or_reuse(g)
            rate = H.Rate(**r["rate"])
            q, e = H.rate_ratio(rate, rate0)
            per_seed.append(dict(seed=seed, gamma=g, velocity=H.velocity_amplitude(sc),
                                 rate=rate.rate, rate_error=rate.error,
                                 exits=rate.exits, ratio=q, error=e,
                                 dem_seconds=r["seconds"], flags=r["flags"]))
            log(f"seed {seed}, Gamma = {g}: D/D0 = {q:.3f} +- {e:.3f} ({rate.exits} exits, "
                f"{r['seconds']:.0f} s)")
            if g in p["phase_gammas"]:
                ph = phases.setdefault(g, dict(phases=[], cycles=0.0))
                ph["phases"].append(np.asarray(r["phases"], dtype=float))
                ph["cycles"] += p["cycles"] - p["transient"]
    for ph in phases.values():
        ph["phases"] = np.concatenate(ph["phases"])
    seeds = pd.DataFrame(per_seed)
    rows = []
    for g, grp in seeds.groupby("gamma", sort=True):
        n = len(grp)
        mean = float(grp["ratio"].mean())
        prop = float(np.sqrt((grp["error"] ** 2).sum()) / n)
        sem = float(grp["ratio"].std(ddof=1) / math.sqrt(n)) if n > 1 else 0.0
        t_model = time.perf_counter()
        try:
            model0 = discharge_ratio(g, 1e-9)
        except ValueError:
            model0 = math.nan
        t_model = time.perf_counter() - t_model
        rows.append(dict(gamma=g, velocity=float(grp["velocity"].iloc[0]),
                         rate=float(grp["rate"].mean()),
                         rate_error=float(np.sqrt((grp["rate_error"] ** 2).sum()) / n),
                         exits=int(grp["exits"].sum()), ratio=mean, error=max(prop, sem),
                         seed_scatter=sem, seeds=n, dem_seconds=float(grp["dem_seconds"].sum()),
                         model_short_impact=model0, model_seconds=t_model,
                         flags=int(grp["flags"].sum())))
    d0 = pd.DataFrame(d0s)
    n = len(d0)
    d0_rec = dict(rate=float(d0["rate"].mean()),
                  error=float(np.sqrt((d0["error"] ** 2).sum()) / n),
                  seed_scatter=float(d0["rate"].std(ddof=1) / math.sqrt(n)) if n > 1 else 0.0,
                  exits=int(d0["exits"].sum()), mass_rate=float(d0["mass_rate"].mean()),
                  fill_height_over_we=float(d0["fill_height_over_we"].mean()),
                  seconds=float(d0["seconds"].sum()), per_seed=d0.to_dict(orient="list"))
    return pd.DataFrame(rows), d0_rec, phases, seeds


def beverloo(p: dict, log, store: RunStore | None = None) -> dict:
    """D0 against W_e at a fixed head h0 = 2 W_e (N from the fill formula);
    runs whose exit arched over (a cycle without exits) are left out of the fit.
    Finished widths are taken from ``store`` when it has them."""
    store = store or RunStore(None, p)
    rows = []
    for we in p["beverloo_we"]:
        sc = hopper_scene(dict(p, we_d=we), 0.0)
        sc = sc.replace(n_particles=H.particles_for_fill(sc, 2.0 * sc.width))
        name = f"beverloo_we{we:g}_cycles{p['beverloo_cycles']}"
        row = store.get(name)
        if row is None:
            t0 = time.perf_counter()
            run = H.run_discharge(sc, cycles=p["beverloo_cycles"], transient_cycles=2,
                                  threads=1)
            clog = H.clogged(run.crossings["time"], run.start, run.stop, 1.0 / sc.frequency)
            row = dict(we_d=we, n_particles=sc.n_particles, rate=run.rate.rate,
                       error=run.rate.error, exits=run.rate.exits,
                       h0_over_we=run.fill_height / sc.width, clogged=bool(clog),
                       flags=len(run.flags), seconds=time.perf_counter() - t0)
            store.put(name, row)
        run_rate, run_err = row["rate"], row["error"]
        row = {k: v for k, v in row.items() if k != "key"}
        rows.append(row)
        log(f"Beverloo W_e = {we} d (N = {sc.n_particles}): D0 = {run_rate:.1f} +- "
            f"{run_err:.1f} /s, h0/W_e = {row['h0_over_we']:.2f}"
            + (" (clogged)" if row["clogged"] else ""))
    df = pd.DataFrame(rows)
    ok = df[~df["clogged"]]
    out = dict(table=df.to_dict(orient="list"), fitted_widths=ok["we_d"].tolist())
    if len(ok) >= 3:
        fit = H.beverloo_fit(ok["we_d"] * 1e-3, ok["rate"], 1e-3,
                             errors=np.maximum(ok["error"], 1e-3 * ok["rate"]))
        out.update(C=fit.C, k=fit.k, k_error=fit.k_error, rms_relative=fit.rms_relative)
    else:
        out.update(C=None, k=None, k_error=None, rms_relative=None,
                   error="fewer than 3 unclogged widths")
    return out


def closed_hopper(p: dict, log, printed: bool = False):
    """Figs 8.3/8.5: the closed Table 8.2 hopper at Gamma = 2, f = 5 Hz, with the
    contact constants from the table's restitutions (e_pp = 0.9, the default)
    or as printed (``printed``: the printed nu_pp is 10x the formula's, which
    makes e_pp = 0.33). The long-term velocity compares positions at phase 0
    two cycles apart (``period_cycles = 2``): the surface carries f/2 waves,
    and one-cycle displacements would show their alternation as flow.
    Returns (record, field, shear table, scene)."""
    sc = dem.Scene.preset("table_8_2", settle_time=0.3, printed=printed)
    sim = dem.Simulation(sc, samples_per_cycle=20, threads=1)
    sim.settle()
    grid = H.convection_grid(sim)
    ltv = dem.fields.LongTermVelocity(grid, phase=0.0, start_cycle=p["closed_transient"],
                                      period_cycles=2, block_cycles=p["closed_block"])
    t0 = time.perf_counter()
    res = sim.run(p["closed_cycles"], progress=False, observers=[ltv])
    field = ltv.dataset()
    flow = H.wall_and_centre_flow(field, sc)
    d = sc.d_mean
    keys = ("up_wall", "up_left", "up_right", "centre_v")
    per_block: dict[str, list] = {k: [] for k in keys}
    if p["closed_block"]:
        blocks = ltv.blocks()
        for k in range(blocks.sizes["block"]):
            try:
                fb = H.wall_and_centre_flow(blocks.isel(block=k), sc)
            except ValueError:          # a block without enough occupied cells
                continue
            for key in keys:
                per_block[key].append(fb[key] / d)
    errors = {k: (float(np.std(v, ddof=1) / math.sqrt(len(v))) if len(v) > 1 else None)
              for k, v in per_block.items()}
    probes = res.probes[res.probes["cycle"] > p["closed_transient"]]
    shear = dem.convection.wall_shear_by_phase(probes, 1.0, bins=20, walls=sim.walls)   # in N
    shear["collisions"] = shear["left_collisions"] + shear["right_collisions"]
    mean_shear = float(probes["left_tangential"].mean() - probes["right_tangential"].mean()) / 2
    label = "printed" if printed else "formulas"
    log(f"Table 8.2 ({label}): up the walls {flow['up_wall'] / d:.3f} +- {errors['up_wall']} "
        f"(left {flow['up_left'] / d:.3f}, right {flow['up_right'] / d:.3f}) d/cycle, "
        f"centre {flow['centre_v'] / d:.3f} +- {errors['centre_v']} d/cycle, mean wall shear "
        f"up {mean_shear * 1e3:.3f} mN ({time.perf_counter() - t0:.0f} s)")
    out = dict(constants=label, restitution_pp=_pair_restitution(sc),
               cycles=p["closed_cycles"], transient=p["closed_transient"], period_cycles=2,
               up_wall_d_per_cycle=flow["up_wall"] / d, up_wall_error=errors["up_wall"],
               up_left_d_per_cycle=flow["up_left"] / d, up_left_error=errors["up_left"],
               up_right_d_per_cycle=flow["up_right"] / d, up_right_error=errors["up_right"],
               centre_v_d_per_cycle=flow["centre_v"] / d, centre_v_error=errors["centre_v"],
               per_block=per_block, wall_cells=flow["wall_cells"],
               centre_cells=flow["centre_cells"], mean_shear_up_N=mean_shear,
               shear_by_phase=shear[["phase", "shear", "collisions"]].to_dict(orient="list"),
               flags=res.flags, seconds=time.perf_counter() - t0)
    return out, field, shear, sc


def _pair_restitution(sc: dem.Scene) -> float:
    """The particle-pair restitution the scene's spring and dashpot give
    (linear spring-dashpot, m* = m/2 of the mean particle)."""
    from dem.parameters import particle_mass
    c = sc.contacts()
    m_eff = 0.5 * particle_mass(sc.d_mean, sc.density)
    zeta = c["nu_pp"] / (2.0 * math.sqrt(c["kn_pp"] * m_eff))
    return float(math.exp(-math.pi * zeta / math.sqrt(1.0 - zeta * zeta))) if zeta < 1 else 0.0


def closed_figure(p: dict, log) -> None:
    """Figs 8.3/8.5 with both sets of Table 8.2 constants: the long-term velocity
    fields and the inclined-wall shear by phase; writes
    ``fig_dem_hopper_closed.json`` and ``fig_dem_hopper_closed.png``."""
    t0 = time.perf_counter()
    runs = {}
    fig, axs = plt.subplots(2, 2, figsize=(10, 7.5))
    for col, printed in enumerate((False, True)):
        rec, field, shear, sc = closed_hopper(p, log, printed=printed)
        runs[rec["constants"]] = rec
        err = rec["up_wall_error"]
        dem.plot.plot_convection(field, sc, axs[0, col])
        axs[0, col].set_title(
            f"fig 8.3, Table 8.2 {'as printed' if printed else 'from the formulas'} "
            f"(e_pp = {rec['restitution_pp']:.2f}):\nup the walls "
            f"{rec['up_wall_d_per_cycle']:+.2f}" + (f" $\\pm$ {err:.2f}" if err else "")
            + f" d/cycle (left {rec['up_left_d_per_cycle']:+.2f}, right "
            f"{rec['up_right_d_per_cycle']:+.2f})", fontsize=9)
        dem.plot.plot_wall_shear(shear, axs[1, col])
        axs[1, col].set_title(f"inclined-wall shear on the bed by phase "
                              f"(mean {rec['mean_shear_up_N'] * 1e3:+.2f} mN up)", fontsize=9)
    fig.tight_layout()
    save(fig, "fig_dem_hopper_closed.png")
    data = dict(scene="table_8_2", gamma=2.0, frequency=5.0, params={
        k: p[k] for k in ("closed_cycles", "closed_transient", "closed_block")}, runs=runs,
        thesis="particles move up along the inclined walls and down in the centre (fig 8.3, "
               "20 cycles averaged); f/2 waves on the free surface",
        seconds=time.perf_counter() - t0)
    path = _common.output_dir() / "fig_dem_hopper_closed.json"
    path.write_text(json.dumps(data, indent=1, default=float) + "\n")
    print(f"wrote {path}")


def rerun_beverloo(p: dict, mode: str, log) -> None:
    """``--only beverloo``: the Beverloo runs alone, written into the ``beverloo``
    key (and the ``beverloo_*`` parameters) of the existing JSON."""
    path = _common.output_dir() / ("fig_dem_hopper_table.json" if mode == "table"
                                   else "fig_dem_hopper.json")
    if not path.exists():
        raise SystemExit(f"--only beverloo updates {path}, which does not exist: run the "
                         "whole script first")
    data = json.loads(path.read_text())
    if data.get("mode") != mode:
        raise SystemExit(f"{path} was written in mode {data.get('mode')!r}, not {mode!r}: "
                         "rerun with the same mode flags")
    t0 = time.perf_counter()
    bev = beverloo(p, log)
    bev["seconds"] = time.perf_counter() - t0
    bev["note"] = ("rerun alone (fig_dem_hopper.py --only beverloo); the PNG's Beverloo panel "
                   "predates it")
    log(f"Beverloo: {bev}")
    data["beverloo"] = bev
    params = {k: v for k, v in data["params"].items() if not k.startswith("beverloo_")}
    params.update({k: v for k, v in p.items() if k.startswith("beverloo_")})
    data["params"] = params
    path.write_text(json.dumps(data, indent=1, default=float) + "\n")
    print(f"updated the beverloo key of {path}")


def phase_rate_of(p: dict, phases: dict, d0: dict):
    """Fig 8.4: ``(Gamma, rate table)`` of the first phase Gamma that was run
    (``(None, None)`` if none was)."""
    for g in p["phase_gammas"]:
        if g in phases:
            return g, H.phase_rate(phases[g]["phases"], phases[g]["cycles"], 20.0,
                                   bins=p["bins"], rate0=d0["rate"])
    return None, None


def discharge_only(p: dict, mode: str, log, store: RunStore | None = None) -> None:
    """``--only discharge``: D0, D/D0 per Gamma and fig 8.4's phase rate
    alone, written to ``fig_dem_hopper_discharge_<mode>.json`` and ``.csv``
    in the output folder (the main JSON, CSV and PNG are left as they are)."""
    t0 = time.perf_counter()
    table, d0, phases, seeds = discharge_table(p, log, store)
    _, pr = phase_rate_of(p, phases, d0)
    out_dir = _common.output_dir()
    stem = f"fig_dem_hopper_discharge_{mode}"
    table.to_csv(out_dir / f"{stem}.csv", index=False)
    data = dict(mode=mode, params=p, d0=d0, table=table.to_dict(orient="list"),
                seeds=seeds.to_dict(orient="list"),
                phase_rate=(pr.to_dict(orient="list") if pr is not None else None),
                seconds=time.perf_counter() - t0)
    (out_dir / f"{stem}.json").write_text(json.dumps(data, indent=1, default=float) + "\n")
    print(f"wrote {out_dir / stem}.json")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="small, short runs (~10 minutes)")
    ap.add_argument("--table", action="store_true",
                    help="Table 8.1's own bed (N = 5000, W_e = 10 d, overlap 0.01; ~1.5 h), "
                         "written to fig_dem_hopper_table.*")
    ap.add_argument("--out", default=None, help="output folder (quick default: figures/out)")
    ap.add_argument("--only", choices=["beverloo", "discharge", "closed"], default=None,
                    help="beverloo: rerun only the Beverloo runs and replace their key in the "
                         "fig_dem_hopper.json already in the output folder (written in the "
                         "same mode); discharge: only D0, D/D0 and the phase rate, into "
                         "fig_dem_hopper_discharge_<mode>.json/.csv; closed: only the closed "
                         "Table 8.2 hopper, into fig_dem_hopper_closed.json/.png")
    ap.add_argument("--gammas", type=float, nargs="+", default=None,
                    help="override the mode's Gammas (and use the first one of them that is "
                         "a phase Gamma for fig 8.4)")
    ap.add_argument("--seeds", type=int, nargs="+", default=None, help="override the seeds")
    ap.add_argument("--cycles", type=int, default=None, help="override cycles per run")
    ap.add_argument("--fresh", action="store_true",
                    help="rerun every discharge run (default: reuse the finished runs kept in "
                         "<out>/hopper_runs/<mode>/, made with the same parameters and dem source)")
    args = ap.parse_args(argv)
    p = dict(QUICK if args.quick else TABLE if args.table else FULL)
    if args.gammas:
        p["gammas"] = list(args.gammas)
    if args.seeds:
        p["seeds"] = list(args.seeds)
    if args.cycles:
        if args.cycles <= p["transient"]:
            raise SystemExit(f"--cycles must exceed the transient ({p['transient']} cycles)")
        p["cycles"] = args.cycles
    mode = "quick" if args.quick else "table" if args.table else "full"
    _common.set_output_dir(args.out if args.out else (HERE / "out" if args.quick else None))
    t_start = time.perf_counter()

    def log(msg):
        print(f"[{time.perf_counter() - t_start:6.0f} s] {msg}", flush=True)

    out = _common.output_dir()
    store = RunStore(None if args.fresh else
                     (HERE / "out" if out == HERE else out) / "hopper_runs" / mode, p)
    if args.only == "beverloo":
        rerun_beverloo(p, mode, log)
        return
    if args.only == "discharge":
        discharge_only(p, mode, log, store)
        return
    if args.only == "closed":
        closed_figure(p, log)
        return
    table, d0, phases, seeds = discharge_table(p, log, store)
    # fig 8.6: dphi fitted at Gamma = 2
    r2 = table.loc[table["gamma"] == 2.0]
    fit = dict(gamma=2.0)
    try:
        dphi = H.fit_impact_duration(float(r2["ratio"].iloc[0]), 2.0)
        res = H.model_residuals(table["gamma"], table["ratio"], table["error"], dphi)
        table["model"] = res["model"]
        table["pull"] = res["pull"]
        fit.update(dphi=dphi, chi2=res.attrs["chi2"], dof=res.attrs["dof"], rms=res.attrs["rms"])
    except ValueError as exc:
        # no dphi reproduces the DEM's D/D0 at Gamma = 2: (8.5) spans only
        # [D/D0(dphi -> 0), D/D0(dphi = 2 pi - phi_1)] there. Report that, and the
        # least-squares dphi over all Gamma inside the model's range instead.
        from bounceball.hopper import takeoff_landing
        fit.update(dphi=None, error=str(exc))
        hi = TWO_PI - takeoff_landing(2.0)[1]
        best = None
        for d in np.linspace(1e-3, hi - 1e-6, 400):
            res = H.model_residuals(table["gamma"], table["ratio"], table["error"], float(d))
            if best is None or res.attrs["chi2"] < best[1].attrs["chi2"]:
                best = (float(d), res)
        dphi, res = best
        table["model"] = res["model"]
        table["pull"] = res["pull"]
        fit.update(lsq_dphi=dphi, lsq_chi2=res.attrs["chi2"], lsq_dof=res.attrs["dof"],
                   lsq_rms=res.attrs["rms"])
    log(f"dphi fit: {fit}")
    bev = beverloo(p, log, store)
    log(f"Beverloo: {bev}")

    # ---- figure
    fig, axs = plt.subplots(2, 2, figsize=(10, 7.5))
    dem.plot.plot_discharge_vs_velocity(table, axs[0, 0])
    axs[0, 0].set_title("fig 8.2: D/D0 vs vibration velocity (f = 20 Hz)", fontsize=9)
    g_ph, pr = phase_rate_of(p, phases, d0)
    if pr is not None:
        dem.plot.plot_phase_rate(pr, g_ph, dphi, axs[0, 1])
        axs[0, 1].set_title(rf"fig 8.4: $\dot d/\dot D_0$ by phase, $\Gamma$ = {g_ph}", fontsize=9)
    dem.plot.plot_discharge_vs_gamma(table, dphi, axs[1, 0])
    axs[1, 0].set_title("fig 8.6: DEM vs (8.5)-(8.6), dphi " + (
        "fitted at Gamma = 2" if fit.get("dphi") else "least squares (none fits Gamma = 2)"),
        fontsize=9)
    bt = pd.DataFrame(bev["table"])
    ax = axs[1, 1]
    free = ~bt["clogged"].astype(bool)
    ax.errorbar(bt["we_d"][free], bt["rate"][free], yerr=bt["error"][free], fmt="o", capsize=3,
                label=r"DEM $\dot D_0$ ($h_0 = 2 W_e$)")
    if (~free).any():
        ax.plot(bt["we_d"][~free], bt["rate"][~free], "x", color="k", label="clogged (not fitted)")
    if bev["k"] is not None:
        w = np.linspace(max(bev["k"], 0.0) + 0.1, bt["we_d"].max() * 1.05, 100)
        ax.plot(w, bev["C"] * ((w - bev["k"]) * 1e-3) ** 1.5, color="C3",
                label=rf"$C(W_e - k d)^{{3/2}}$, k = {bev['k']:.2f} $\pm$ {bev['k_error']:.2f}")
    ax.set_xlabel(r"$W_e/d$")
    ax.set_ylabel(r"$\dot D_0$ [particles/s]")
    ax.set_title("Beverloo (2D), non-vibrated hopper", fontsize=9)
    ax.legend(fontsize=8)
    fig.tight_layout()
    # Table 8.1's own bed (--table) writes beside the default run, not over it
    if mode == "table":
        save(fig, "fig_dem_hopper_table.png")
    else:
        save(fig, "fig_dem_hopper.png")
    stem = "fig_dem_hopper_table" if mode == "table" else "fig_dem_hopper"

    # ---- numbers
    out_dir = _common.output_dir()
    table.to_csv(out_dir / f"{stem}.csv", index=False)
    seeds.to_csv(out_dir / f"{stem}_seeds.csv", index=False)
    data = dict(
        mode=mode, params=p,
        scene=dict(preset="table_8_1", exit_width_d=p["we_d"], n_particles=p["n"],
                   theta_w_deg=45.0, frequency=20.0, overlap=p["overlap"],
                   contact=("Table 8.1 formulas (nu_pp 8.337e-3)" if p["overlap"] == 0.01 else
                            f"Table 8.1 restitutions and friction, springs for overlap "
                            f"{p['overlap']} (softer than the table's 0.01)"),
                   fill_height_over_we=d0["fill_height_over_we"]),
        note=("Table 8.1 has W_e = 10 d and N = 5000 (h0/W_e = 6.5); the runs here use the "
              "bed above (cost: 2 shared cores)."),
        d0=d0, table=table.to_dict(orient="list"), dphi_fit=fit, beverloo=bev,
        phase_rate=(pr.to_dict(orient="list") if pr is not None else None),
        closed_table_8_2="fig_dem_hopper_closed.json (the full and quick modes)",
        thesis=dict(experiment={"0.3": 1.05, "0.7": 1.0, "2.8": 0.75},
                    simulation="D/D0 decreases monotonically with a w/sqrt(g d); no rise"),
        seconds=time.perf_counter() - t_start)
    path = out_dir / f"{stem}.json"
    path.write_text(json.dumps(data, indent=1, default=float) + "\n")
    print(f"wrote {path}")
    if mode != "table":             # the closed Table 8.2 hopper does not depend on the mode's bed
        closed_figure(p, log)


if __name__ == "__main__":
    main()
