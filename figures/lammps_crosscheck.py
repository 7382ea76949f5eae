"""dem against LAMMPS on the same scenes from the same initial states
(issue 8 §3), through dem.lammps: same contact constants, same dt, same
sampling (the floor force every 20 steps in both codes).

1. Restitution of single impacts (disc on the fixed floor, head-on disc
   pairs) at seeded random impact speeds and entry phases: e_pw, e_pp
   against 0.8 (2.17).
2. Floor force of the settled Table 2.3 bed at rest, against its weight.
3. A stuck tangential contact (a disc rolling on the floor, mu = 10): the
   tangential spring's oscillation. The thesis's spring (2.6-2.7) has no
   dashpot; LAMMPS keeps the oscillation, and so does dem since its spring
   increment uses the mid-step velocities (2026-12-15). Before, it used the
   end-of-step predicted velocity: an implicit dashpot k_s dt / 2, damping
   ratio omega_t dt / 4 (``predicted_dem_damping_ratio``, shown for
   comparison). Measured decay rates of both codes.
4. Flight times of the Table 2.3 bed at Gamma = 2, 3, 4, 4.5 in steady
   state: each initial bed (dem-settled, seeds 0, 1, ...) is first vibrated
   at that Gamma until the slow compaction of the bed is over (100 cycles at
   Gamma >= 4; by dem for even seeds, by LAMMPS for odd ones, so neither
   code's steady state is favoured), then dem leap-frog, dem Verlet and
   LAMMPS (Verlet) all run on from that same state; flights after the first
   5 cycles. Flights: the floor force below 1 % of the weight
   (dem.measure.detect_flights, gaps of <= 3 samples merged, as
   shared/lammps/analyze_flight.py).

Writes figures/lammps/lammps_crosscheck.json and .png; runs are cached in
figures/lammps/runs/ (git-ignored), so an interrupted run resumes::

    python lammps_crosscheck.py            # 2 beds (about 20 min on 2 free cores)
    python lammps_crosscheck.py --full     # 4 beds, 200-cycle conditioning, 100-cycle runs
    python lammps_crosscheck.py --workers 1
    python lammps_crosscheck.py --investigate   # issue 8's Gamma = 4.5 gap: long flight
                                                # against compaction (about 15 min)

Exits quietly (status 0) when LAMMPS is not on the PATH.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
import multiprocessing
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait

import numpy as np
import pandas as pd
from _common import HERE, save

import bounceball as bb
import dem
from dem import lammps as L

# workers are spawned: the parent has run dem's OpenMP kernels, and GNU OpenMP
# aborts a process forked after that
_SPAWN = multiprocessing.get_context("spawn")

OUT = HERE / "lammps"
RUNS = OUT / "runs"
SAMPLES = 980               # 19600 steps per cycle: a sample every 20 steps, as the shared deck
THRESHOLD = 0.01            # flight: floor force below 1 % of the bed weight
MAX_GAP_SAMPLES = 3         # a shorter high-force blip (one disc touching) does not end a flight
GAMMAS = (2.0, 3.0, 4.0, 4.5)
CODES = ("lammps", "dem_verlet", "dem_leapfrog")
DEFAULT = {"seeds": 2, "pre": {2.0: 20, 3.0: 20, 4.0: 100, 4.5: 100},
           "cycles": {2.0: 30, 3.0: 30, 4.0: 40, 4.5: 40}, "skip": 5}
FULL = {"seeds": 4, "pre": {2.0: 40, 3.0: 40, 4.0: 200, 4.5: 200},
        "cycles": {2.0: 60, 3.0: 60, 4.0: 100, 4.5: 100}, "skip": 10}


def scene(gamma: float, integrator: str = "verlet", **kw) -> dem.Scene:
    return dem.Scene.preset("table_2_3", integrator=integrator, gamma=gamma, settle_time=0.0,
                            **kw)


# ---------------------------------------------------------------- 1. restitution
def restitution(n: int = 16, seed: int = 1) -> dict:
    rng = np.random.default_rng(seed)
    speeds = rng.uniform(0.02, 0.5, n)
    sc = dem.Scene(n_particles=2, width=0.01, d_min=1e-3, d_max=1e-3, gamma=0.0, gravity=0.0,
                   integrator="verlet", settle_time=0.0)
    out = {}
    for kind in ("wall", "pair"):
        e = {"lammps": [], "dem": []}
        for k, v0 in enumerate(speeds):
            gap = rng.uniform(0.05, 1.0) * v0 * 2.5e-6      # random entry phase within a step
            if kind == "wall":
                s0 = L.BedState.from_arrays([[0.005, 0.5e-3 + gap]], [[0.0, -v0]], [0.0], [1e-3])
            else:
                s0 = L.BedState.from_arrays([[0.004 - gap / 2, 0.003], [0.005 + gap / 2, 0.003]],
                                            [[v0 / 2, 0.0], [-v0 / 2, 0.0]], [0.0, 0.0],
                                            [1e-3, 1e-3])
            deck = L.write_deck(sc, RUNS / "restitution" / f"{kind}{k}", cycles=0.01, state=s0,
                                samples_per_cycle=SAMPLES)
            vl = L.run(deck).final.velocities
            sim = s0.to_simulation(sc, SAMPLES)
            sim.run(0.01)
            vd = np.array(sim.velocities)
            for code, v in (("lammps", vl), ("dem", vd)):
                e[code].append(v[0, 1] / v0 if kind == "wall" else (v[1, 0] - v[0, 0]) / v0)
        out[kind] = {code: {"mean": float(np.mean(x)), "std": float(np.std(x, ddof=1)),
                            "sem": float(np.std(x, ddof=1) / math.sqrt(n))}
                     for code, x in e.items()}
        out[kind]["exact"] = 0.8
    return out


# ---------------------------------------------------------------- initial beds
def settled_bed(seed: int) -> L.BedState:
    path = RUNS / f"bed_seed{seed}.data"
    if not path.exists():
        sim = dem.Simulation(dem.Scene.preset("table_2_3", integrator="verlet", seed=seed),
                             SAMPLES)
        sim.settle()
        _save_state(path, L.BedState.from_simulation(sim))
    return L.read_data(path)


def _save_state(path, st: L.BedState) -> None:
    RUNS.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f"{path.name}.{os.getpid()}.tmp")
    L.write_data(tmp, st, 2500.0, (-1.0, 1.0, -1.0, 1.0), title=path.stem)
    tmp.replace(path)


# ---------------------------------------------------------------- 2. rest
def rest_force(seed: int = 0) -> dict:
    st = settled_bed(seed)
    sc = scene(0.0)
    deck = L.write_deck(sc, RUNS / "rest", cycles=6, state=st, samples_per_cycle=20)
    pl = L.run(deck).probes
    pd_ = st.to_simulation(sc, 20).run(6).probes
    out = {"weight_N": deck.weight, "window_cycles": [2, 6]}
    for code, p in (("lammps", pl), ("dem", pd_)):
        late = p[p["cycle"] > 2]
        side = (late["left_tangential"] - late["right_tangential"]).mean()
        out[code] = {"floor_over_weight": float(late["floor_normal"].mean() / deck.weight),
                     "floor_std_over_weight": float(late["floor_normal"].std() / deck.weight),
                     "side_walls_over_weight": float(side / deck.weight)}
    return out


# ---------------------------------------------------------------- 3. tangential spring
def tangential_oscillation() -> dict:
    """A disc set rolling on the floor with mu = 10 sticks at once: its
    tangential spring oscillates at omega_t = sqrt(k_s (1/m + r^2/I))."""
    sc = dem.Scene(n_particles=1, width=0.01, d_min=1e-3, d_max=1e-3, gamma=0.0,
                   integrator="verlet", settle_time=0.0, mu_pw=10.0, ks_ratio_pw=0.1)
    c = sc.contacts()
    m = dem.particle_mass(1e-3, 2500.0)
    rest = 0.5e-3 - m * 9.81 / c["kn_pw"]
    s0 = L.BedState.from_arrays([[0.005, rest]], [[0.01, 0.0]], [0.0], [1e-3])
    S, cycles = 9800, 0.02                    # a sample every 2 steps, 1 ms
    deck = L.write_deck(sc, RUNS / "tangential", cycles=cycles, state=s0, samples_per_cycle=S,
                        dump_every=2)
    r = L.run(deck)
    dl = r.dump[r.dump["step"] > 0]
    rows = []
    s0.to_simulation(sc, S).run(cycles, observers=[
        lambda s: rows.append((s.time, s.velocities[0, 0]))])
    td, vd = np.array(rows).T
    tl, vl = dl["time"].to_numpy(), dl["vx"].to_numpy()
    w_t = math.sqrt(c["ks_pw"] * (1 / m + 2.5 / m))      # r^2 / I = 1 / (0.4 m)
    out = {"omega_t": w_t, "omega_t_dt": w_t * deck.dt,
           "predicted_dem_damping_ratio": w_t * deck.dt / 4, "dt": deck.dt}
    for code, t, v in (("lammps", tl, vl), ("dem", td, vd)):
        # oscillation about the rolling velocity (2/7 of the momentum goes to spin)
        x = v - 5.0 / 7.0 * 0.01
        amp = []
        edges = np.linspace(t[0], t[-1], 11)
        for a, b in zip(edges[:-1], edges[1:]):
            sel = (t >= a) & (t < b)
            amp.append(float(0.5 * (x[sel].max() - x[sel].min())))
        tm = 0.5 * (edges[:-1] + edges[1:])
        good = np.array(amp) > 1e-12
        rate = -np.polyfit(tm[good], np.log(np.array(amp)[good]), 1)[0] if good.sum() > 2 else \
            float("nan")
        out[code] = {"amplitude_mps": amp, "window_mid_s": list(map(float, tm)),
                     "decay_rate_per_s": float(rate), "damping_ratio": float(rate / w_t)}
    return out


# ---------------------------------------------------------------- 4. flights
def _tag(kind: str, gamma: float, seed: int, cycles: float) -> str:
    return f"{kind}_G{gamma:g}_s{seed}_c{cycles:g}"


def precondition(gamma: float, seed: int, cycles: float) -> str:
    """Vibrate the settled bed ``seed`` at ``gamma`` for ``cycles`` (dem for
    even seeds, LAMMPS for odd ones); the end state (phase 0) is cached."""
    tag = _tag("pre", gamma, seed, cycles)
    path = RUNS / f"{tag}.data"
    if path.exists():
        return str(path)
    st = settled_bed(seed)
    sc = scene(gamma)
    if seed % 2:
        deck = L.write_deck(sc, RUNS / "decks" / tag, cycles=cycles, state=st,
                            samples_per_cycle=20)
        end = L.run(deck).final
    else:
        sim = st.to_simulation(sc, 20)
        sim.run(cycles, progress=False)
        end = L.BedState.from_simulation(sim)
    _save_state(path, end)
    return str(path)


def production(code: str, gamma: float, seed: int, start: str, cycles: float) -> dict:
    tag = _tag(code, gamma, seed, cycles)
    path = RUNS / f"{tag}.parquet"
    meta = RUNS / f"{tag}.json"
    if path.exists() and meta.exists():
        return json.loads(meta.read_text())
    st = L.read_data(start)
    sc = scene(gamma, "leapfrog" if code == "dem_leapfrog" else "verlet")
    t0 = time.perf_counter()
    if code == "lammps":
        deck = L.write_deck(sc, RUNS / "decks" / tag, cycles=cycles, state=st,
                            samples_per_cycle=SAMPLES, write_final=False)
        r = L.run(deck)
        probes, weight, rate = r.probes, deck.weight, r.particle_steps_per_second
    else:
        sim = st.to_simulation(sc, SAMPLES)
        res = sim.run(cycles, progress=False)
        probes, weight = res.probes, float(sim.masses.sum() * sc.gravity)
        rate = res.particle_steps_per_second
    probes[["time", "floor_normal"]].to_parquet(path)
    info = {"code": code, "gamma": gamma, "seed": seed, "cycles": cycles, "weight": weight,
            "seconds": time.perf_counter() - t0, "particle_steps_per_second": rate,
            "tag": tag, "preconditioned_by": "lammps" if seed % 2 else "dem_verlet"}
    meta.write_text(json.dumps(info))
    return info


def flights(info: dict, skip: float) -> pd.DataFrame:
    p = pd.read_parquet(RUNS / f"{info['tag']}.parquet")
    fl = dem.measure.detect_flights(p["time"], p["floor_normal"], info["weight"], 20.0,
                                    threshold=THRESHOLD, min_flight=0.0)
    dts = float(np.median(np.diff(p["time"])))
    rows = []
    for r in fl.itertuples():
        if rows and r.takeoff - rows[-1]["impact"] <= MAX_GAP_SAMPLES * dts * 1.0001:
            rows[-1]["impact"] = r.impact          # merge across a short blip
        else:
            rows.append({"takeoff": r.takeoff, "impact": r.impact})
    f = pd.DataFrame(rows, columns=["takeoff", "impact"])
    f["flight_time"] = (f["impact"] - f["takeoff"]) * 20.0
    f["cycle"] = np.floor(f["takeoff"] * 20.0).astype(int)
    f = f[(f["flight_time"] >= 0.05) & (f["cycle"] >= skip)]
    return f.reset_index(drop=True)


def summarise(f: pd.DataFrame, gamma: float) -> dict:
    x = f["flight_time"].to_numpy()
    out = {"n_flights": int(x.size), "mean": float(x.mean()) if x.size else float("nan")}
    half = f["cycle"].median() if x.size else 0

    def sem(v):
        return float(np.std(v, ddof=1) / math.sqrt(v.size)) if v.size > 1 else float("nan")
    if gamma >= 3.9 and x.size >= 4:       # period doubled: long and short flights
        split = 0.5 * (np.percentile(x, 25) + np.percentile(x, 75))
        lng, sht = x[x > split], x[x <= split]
        out.update(long=float(lng.mean()), short=float(sht.mean()), long_sem=sem(lng),
                   short_sem=sem(sht), alternation=dem.measure.alternation(x))
        out["long_halves"] = [float(f[(f["cycle"] <= half) & (f["flight_time"] > split)]
                                    ["flight_time"].mean()),
                              float(f[(f["cycle"] > half) & (f["flight_time"] > split)]
                                    ["flight_time"].mean())]
    else:
        out["sem"] = sem(x)
        out["halves"] = [float(f[f["cycle"] <= half]["flight_time"].mean()),
                         float(f[f["cycle"] > half]["flight_time"].mean())]
    return out


def coordination(positions, diameters, tol: float = 1.02) -> float:
    """Mean number of neighbours with centres closer than ``tol (r_i + r_j)``:
    the bed's compaction (about 1.5 for the settled grid, 3.1 crystallised)."""
    from scipy.spatial import cKDTree
    x = np.asarray(positions)
    r = 0.5 * np.asarray(diameters)
    pairs = cKDTree(x).query_pairs(2 * tol * r.max(), output_type="ndarray")
    d = np.linalg.norm(x[pairs[:, 0]] - x[pairs[:, 1]], axis=1)
    return float(2 * np.sum(d < tol * (r[pairs[:, 0]] + r[pairs[:, 1]])) / x.shape[0])


def compaction_run(code: str, seed: int, cycles: float, gamma: float = 4.5) -> dict:
    """Issue 8's Gamma = 4.5 case from a settled bed: floor force every 20
    steps and the bed's coordination once a cycle (phase 0). ``code``:
    ``lammps``, ``dem_verlet``, or ``lammps_tdamp`` (LAMMPS with the
    tangential dashpot k_s dt / 2 that dem's spring increment implied before
    the mid-step fix)."""
    tag = _tag(f"compaction_{code}", gamma, seed, cycles)
    meta = RUNS / f"{tag}.json"
    if meta.exists() and (RUNS / f"{tag}.parquet").exists():
        return json.loads(meta.read_text())
    st = settled_bed(seed)
    sc = scene(gamma)
    t0 = time.perf_counter()
    z = []
    if code.startswith("lammps"):
        spc = 20 * SAMPLES
        deck = L.write_deck(sc, RUNS / "decks" / tag, cycles=cycles, state=st,
                            samples_per_cycle=SAMPLES, dump_every=spc, write_final=False)
        if code == "lammps_tdamp":
            c = sc.contacts()
            txt = deck.input.read_text()
            for ks, nu in ((c["ks_pp"], c["nu_pp"]), (c["ks_pw"], c["nu_pw"])):
                old = f"linear_history {ks!r} 0.0 "
                assert old in txt
                txt = txt.replace(old, f"linear_history {ks!r} {ks * deck.dt / 2 / nu!r} ")
            deck.input.write_text(txt)
        r = L.run(deck)
        for step, g in r.dump.groupby("step"):
            if step > 0:
                z.append(coordination(g[["x", "y"]].to_numpy(), g["diameter"].to_numpy()))
        probes, weight = r.probes, deck.weight
    else:
        sim = st.to_simulation(sc, SAMPLES)
        spc = sim.steps_per_sample * SAMPLES

        def observe(s):
            if s.step_count % spc == 0:
                z.append(coordination(s.positions, 2 * s.radii))
        res = sim.run(cycles, progress=False, observers=[observe])
        probes, weight = res.probes, float(sim.masses.sum() * sc.gravity)
    probes[["time", "floor_normal"]].to_parquet(RUNS / f"{tag}.parquet")
    info = {"code": code, "gamma": gamma, "seed": seed, "cycles": cycles, "weight": weight,
            "tag": tag, "coordination": z, "seconds": time.perf_counter() - t0}
    meta.write_text(json.dumps(info))
    return info


def investigate(seeds, cycles: float, workers: int) -> dict:
    """Long flight against compaction at Gamma = 4.5, per 10-cycle block."""
    codes = ("lammps", "dem_verlet", "lammps_tdamp")
    for s in seeds:
        settled_bed(s)
    with ProcessPoolExecutor(max_workers=workers, mp_context=_SPAWN) as ex:
        infos = list(ex.map(compaction_run, *zip(*[(c, s, cycles) for s in seeds
                                                     for c in codes])))
    out = {"gamma": 4.5, "cycles": cycles, "seeds": list(seeds), "block_cycles": 10, "runs": []}
    for info in infos:
        f = flights(info, 0)
        z = np.array(info["coordination"])
        split = 0.7                              # long flights (> 0.7 T) of the period-2 motion
        blocks = []
        for b in range(int(cycles // 10)):
            sel = (f["cycle"] >= 10 * b) & (f["cycle"] < 10 * b + 10) & (f["flight_time"] > split)
            blocks.append({"cycle": 10 * b + 5, "coordination": float(z[10 * b:10 * b + 10].mean()),
                           "long_flight": float(f[sel]["flight_time"].mean()),
                           "short_flight": float(f[(f["cycle"] >= 10 * b) & (f["cycle"] < 10 * b + 10)
                                                   & (f["flight_time"] <= split)]
                                                 ["flight_time"].mean())})
        late = f[(f["cycle"] >= 40) & (f["cycle"] < 80)]
        out["runs"].append({"code": info["code"], "seed": info["seed"], "blocks": blocks,
                            "long_40_80": float(late[late["flight_time"] > split]
                                                ["flight_time"].mean()),
                            "coordination_40_80": float(z[40:80].mean()) if z.size >= 80
                            else float("nan"), "seconds": info["seconds"]})
    # one straight line long_flight(coordination) through every block of every run
    pts = np.array([(b["coordination"], b["long_flight"]) for r in out["runs"]
                    for b in r["blocks"] if np.isfinite(b["long_flight"])])
    coef = np.polyfit(pts[:, 0], pts[:, 1], 1)
    out["fit_long_vs_coordination"] = {"slope": float(coef[0]), "intercept": float(coef[1])}
    for r in out["runs"]:
        res = [b["long_flight"] - np.polyval(coef, b["coordination"]) for b in r["blocks"]
               if np.isfinite(b["long_flight"])]
        r["fit_residual_mean"] = float(np.mean(res))
        r["fit_residual_rms"] = float(np.sqrt(np.mean(np.square(res))))
    return out


def chart_investigation(res: dict) -> None:
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.8))
    colors = {"lammps": "C3", "dem_verlet": "C0", "lammps_tdamp": "C1"}
    marks = {0: "o", 1: "s", 2: "^", 3: "D"}
    for r in res["runs"]:
        c = [b["cycle"] for b in r["blocks"]]
        lf = [b["long_flight"] for b in r["blocks"]]
        z = [b["coordination"] for b in r["blocks"]]
        ax[0].plot(c, lf, marker=marks.get(r["seed"], "o"), color=colors[r["code"]], ms=3,
                   label=f"{r['code']} bed {r['seed']}")
        ax[1].plot(z, lf, marks.get(r["seed"], "o"), color=colors[r["code"]], ms=4)
    f = res["fit_long_vs_coordination"]
    zz = np.linspace(1.4, 3.3, 10)
    ax[1].plot(zz, f["slope"] * zz + f["intercept"], "k--", lw=0.8, label="one line, all runs")
    ax[0].set_xlabel("cycle")
    ax[0].set_ylabel("long flight / T (10-cycle means)")
    ax[0].legend(fontsize=6)
    ax[0].set_title("Gamma = 4.5 from settled beds: slow growth in both codes", fontsize=8)
    ax[1].set_xlabel("coordination (neighbours closer than 1.02 (r_i + r_j)), phase 0")
    ax[1].set_ylabel("long flight / T")
    ax[1].legend(fontsize=7)
    ax[1].set_title("the long flight follows the bed's compaction", fontsize=8)
    fig.tight_layout()
    save(fig, "lammps/gamma45_compaction.png")


def combine(values) -> dict:
    v = np.array([x for x in values if np.isfinite(x)])
    if v.size == 0:
        return {"mean": float("nan"), "sem": float("nan"), "n": 0}
    return {"mean": float(v.mean()),
            "sem": float(v.std(ddof=1) / math.sqrt(v.size)) if v.size > 1 else float("nan"),
            "n": int(v.size), "per_seed": list(map(float, v))}


def run_flights(cfg: dict, workers: int) -> list:
    seeds = list(range(cfg["seeds"]))
    for s in seeds:
        settled_bed(s)
    infos = []
    with ProcessPoolExecutor(max_workers=workers, mp_context=_SPAWN) as ex:
        pending = {ex.submit(precondition, g, s, cfg["pre"][g]): ("pre", g, s)
                   for g in sorted(GAMMAS, reverse=True) for s in seeds}
        while pending:
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                kind, g, s = pending.pop(fut)
                if kind == "pre":
                    start = fut.result()
                    for c in CODES:
                        pending[ex.submit(production, c, g, s, start, cfg["cycles"][g])] = \
                            ("run", g, s)
                else:
                    infos.append(fut.result())
    return infos


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="4 beds, longer runs")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--seeds", type=int, default=None, help="number of initial beds")
    ap.add_argument("--investigate", action="store_true",
                    help="issue 8's Gamma = 4.5 case instead: long flight against the bed's "
                         "compaction, 120 cycles from 2 settled beds (LAMMPS, dem, LAMMPS with "
                         "dem's implicit tangential dashpot)")
    a = ap.parse_args()
    if L.find_lammps() is None:
        print("lammps_crosscheck: LAMMPS (lmp) is not on the PATH; skipped")
        return 0
    if a.investigate:
        RUNS.mkdir(parents=True, exist_ok=True)
        (OUT / ".gitignore").write_text("runs/\n")
        res = investigate(range(a.seeds or 2), 120, a.workers)
        path = OUT / "gamma45_compaction.json"
        path.write_text(json.dumps(res, indent=1))
        print(f"wrote {path.relative_to(HERE.parent)}")
        chart_investigation(res)
        return 0
    cfg = dict(FULL if a.full else DEFAULT)
    if a.seeds:
        cfg["seeds"] = a.seeds
    RUNS.mkdir(parents=True, exist_ok=True)
    (OUT / ".gitignore").write_text("runs/\n")
    t0 = time.perf_counter()
    result = {"restitution": restitution(), "rest": rest_force(0),
              "tangential_spring": tangential_oscillation()}
    print("single contacts done", flush=True)
    infos = run_flights(cfg, a.workers)
    result["settings"] = {
        "samples_per_cycle": SAMPLES, "steps_per_sample": 20, "threshold": THRESHOLD,
        "max_gap_samples": MAX_GAP_SAMPLES, "seeds": cfg["seeds"],
        "precondition_cycles": cfg["pre"], "cycles": cfg["cycles"], "skip_cycles": cfg["skip"],
        "lammps": L.find_lammps(), "full": a.full}
    result["flights"] = {}
    for g in GAMMAS:
        keys = ("long", "short") if g >= 3.9 else ("mean",)
        gres = {}
        per = {c: sorted((dict(summarise(flights(i, cfg["skip"]), g), seed=i["seed"],
                               seconds=i["seconds"],
                               particle_steps_per_second=i["particle_steps_per_second"],
                               preconditioned_by=i["preconditioned_by"])
                          for i in infos if i["code"] == c and i["gamma"] == g),
                         key=lambda s: s["seed"]) for c in CODES}
        for c in CODES:
            gres[c] = {"per_seed": per[c], **{k: combine([s.get(k, np.nan) for s in per[c]])
                                              for k in keys}}
        for c in ("dem_verlet", "dem_leapfrog"):
            d = {}
            for k in keys:
                paired = [a_.get(k, np.nan) - b_.get(k, np.nan)
                          for a_, b_ in zip(per[c], per["lammps"])]
                d[k] = {"paired": combine(paired),
                        "relative": combine([p / b_.get(k, np.nan)
                                             for p, b_ in zip(paired, per["lammps"])])}
            gres[f"{c}_minus_lammps"] = d
        gres["inelastic_ball"] = list(map(float, bb.flight_times(g, 0.0).flight_times))
        result["flights"][f"{g:g}"] = gres
    result["seconds"] = time.perf_counter() - t0
    path = OUT / "lammps_crosscheck.json"
    path.write_text(json.dumps(result, indent=1))
    print(f"wrote {path.relative_to(HERE.parent)}")
    chart(result)
    return 0


def chart(result: dict) -> None:
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(1, 4, figsize=(16, 3.9))
    colors = {"lammps": "C3", "dem": "C0", "dem_verlet": "C0", "dem_leapfrog": "C2"}
    r = result["restitution"]
    for k, kind in enumerate(("wall", "pair")):
        for j, code in enumerate(("dem", "lammps")):
            v = r[kind][code]
            ax[0].errorbar(k + 0.15 * (2 * j - 1), v["mean"], yerr=v["std"], fmt="o",
                           color=colors[code], label=code if k == 0 else None, capsize=3)
    ax[0].axhline(0.8, color="k", lw=0.8, ls="--", label="e = 0.8 (2.17)")
    ax[0].set_xticks([0, 1], ["disc-floor", "disc-disc"])
    ax[0].set_ylabel("restitution (mean +- std over entry phases)")
    rest = result["rest"]
    ax[0].set_title(f"single impacts. Bed at rest, floor/weight: "
                    f"{rest['dem']['floor_over_weight']:.4f} (dem), "
                    f"{rest['lammps']['floor_over_weight']:.4f} (LAMMPS)", fontsize=7)
    ax[0].legend(fontsize=7)
    ts = result["tangential_spring"]
    for code in ("lammps", "dem"):
        ax[1].semilogy(1e3 * np.array(ts[code]["window_mid_s"]), ts[code]["amplitude_mps"], "o-",
                       color=colors[code],
                       label=f"{code}: damping ratio {ts[code]['damping_ratio']:.4f}")
    ax[1].set_xlabel("time [ms]")
    ax[1].set_ylabel("tangential oscillation amplitude of v_x [m/s]")
    ax[1].set_title(f"stuck disc on the floor (the old dem spring increment damped it: "
                    f"omega_t dt/4 = {ts['predicted_dem_damping_ratio']:.4f})", fontsize=7)
    ax[1].legend(fontsize=7)
    for code in CODES:
        for key, mk in (("mean", "o"), ("long", "^"), ("short", "v")):
            gs, ys, es = [], [], []
            for g, gres in result["flights"].items():
                if key in gres[code]:
                    gs.append(float(g) + {"lammps": 0.0, "dem_verlet": -0.05,
                                          "dem_leapfrog": 0.05}[code])
                    ys.append(gres[code][key]["mean"])
                    es.append(gres[code][key]["sem"])
            ax[2].errorbar(gs, ys, yerr=es, fmt=mk, color=colors[code], capsize=2,
                           label=code if key in ("mean",) else None)
    for g, gres in result["flights"].items():
        for v in gres["inelastic_ball"]:
            ax[2].plot(float(g), v, "kx")
    ax[2].plot([], [], "kx", label="inelastic ball")
    ax[2].set_xlabel("Gamma")
    ax[2].set_ylabel("flight time / T (steady state)")
    ax[2].legend(fontsize=7)
    ax[2].set_title("Table 2.3 bed, same conditioned beds in both codes", fontsize=8)
    labels, diffs, errs = [], [], []
    for g, gres in result["flights"].items():
        for c in ("dem_verlet", "dem_leapfrog"):
            for k, v in gres[f"{c}_minus_lammps"].items():
                labels.append(f"G{g} {k} {c[4:]}")
                diffs.append(v["paired"]["mean"])
                errs.append(v["paired"]["sem"])
    ax[3].errorbar(range(len(diffs)), diffs, yerr=np.nan_to_num(errs), fmt="o", capsize=2,
                   color="k")
    ax[3].axhline(0, color="k", lw=0.6)
    ax[3].set_xticks(range(len(diffs)), labels, fontsize=6, rotation=90)
    ax[3].set_ylabel("dem - LAMMPS flight time / T (paired by bed)")
    ax[3].set_title("differences, +- standard error over beds", fontsize=8)
    fig.tight_layout()
    save(fig, "lammps/lammps_crosscheck.png")


if __name__ == "__main__":
    sys.exit(main())
