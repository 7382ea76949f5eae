"""Benchmark of the exact impact solver: throughput, compile time, a full
bifurcation diagram, and speed against accuracy versus scipy's solve_ivp
with a terminal event (including the cases where the event approach fails).

Writes ``bench_impact_solver.json``, ``bench_impact_solver.csv`` and
``bench_impact_solver.png`` into ``figures/`` (the committed reference the
README quotes): ``make bench``. ``make figures`` runs it with ``--out
figures/out`` (git-ignored), so its fresh timings never touch the committed
files.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import time

import matplotlib.pyplot as plt
import mpmath
import numba
import numpy as np
import pandas as pd
from scipy.integrate import solve_ivp

import bounceball as bb
from bounceball.flight import first_landing, gap
from bounceball.mapping import sweep
from _common import output_dir, save, set_output_dir
from _common import compile_time as shared_compile_time

TWO_PI = 2 * math.pi
RNG = np.random.default_rng(20261213)


def compile_time() -> dict:
    """Time to compile the kernels from scratch (empty numba cache) and to
    load them from the cache, each in a fresh interpreter."""
    code = ("import time; t=time.perf_counter(); import numpy as np; import bounceball as bb; "
            "bb.bifurcation_diagram([2.0, 4.0], 0.5, n_transient=10, n_record=10); "
            "bb.orbit(2.0, 0.5, 10); print(time.perf_counter()-t)")
    return shared_compile_time(code)


def throughput(e: float, threads: int, n_gamma: int = 200, n_flights: int = 5000) -> dict:
    gammas = np.linspace(1.2, 7.5, n_gamma) if e == 0 else np.linspace(0.5, 7.5, n_gamma)
    numba.set_num_threads(threads)
    sweep(gammas[:2], e, 0.0, 0.0, 5, 5, 0, 1e-13, 1e-13)  # warm
    best = math.inf
    for _ in range(3):
        t = time.perf_counter()
        _, _, _, imp, _ = sweep(gammas, e, 0.0, 0.0, 0, n_flights, 0, 1e-13, 1e-13)
        best = min(best, time.perf_counter() - t)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    n = int(imp.sum())
    return {"restitution": e, "threads": threads, "impacts": n, "seconds": best,
            "impacts_per_s": n / best}


def diagram_time() -> dict:
    gammas = np.linspace(1.0, 8.0, 1000)
    out = {}
    for e in (0.0, 0.8):
        bb.bifurcation_diagram(gammas[:3], e, n_transient=5, n_record=5)
        t = time.perf_counter()
        d = bb.bifurcation_diagram(gammas, e, n_transient=1000, n_record=1000)
        out[f"e={e}"] = {"seconds": time.perf_counter() - t, "impacts": d.attrs["impacts"],
                         "threads": numba.get_num_threads()}
    return out


# ---------------------------------------------------------------- accuracy
def reference_landing(theta0: float, u: float, gamma: float, tau0: float) -> float:
    """The landing to 30 digits: mpmath's root of the gap near a bracketing start."""
    mpmath.mp.dps = 40
    s0, c0 = mpmath.sin(theta0), mpmath.cos(theta0)
    def f(t):
        return u * t - t * t / 2 - gamma * (mpmath.sin(theta0 + t) - s0 - t * c0)

    return float(mpmath.findroot(f, mpmath.mpf(tau0)))


def ivp_landing(theta0: float, u: float, gamma: float, rtol: float, method: str = "DOP853"):
    """Landing from solve_ivp: ball state (P, V) with a terminal event on the
    gap P - Gamma sin(phi) falling through zero."""
    p0 = gamma * math.sin(theta0)
    v0 = u + gamma * math.cos(theta0)

    def rhs(t, y):
        return (y[1], -1.0)

    def ev(t, y):
        return y[0] - gamma * math.sin(t)
    ev.terminal = True
    ev.direction = -1
    sol = solve_ivp(rhs, (theta0, theta0 + 4 * (v0 + gamma + 2) + 10), (p0 + 1e-300, v0),
                    method=method, rtol=rtol, atol=rtol * 1e-3, events=ev)
    if sol.t_events[0].size == 0:
        return math.nan
    return float(sol.t_events[0][0] - theta0)


@numba.njit(cache=True)
def _batch(thetas, us, gamma, tol):
    """All flights of the accuracy set inside one compiled loop, so the time
    per impact is the solver's, not Python's call overhead."""
    out = np.empty(thetas.size)
    for i in range(thetas.size):
        out[i] = first_landing(thetas[i], us[i], gamma, tol)[0]
    return out


def accuracy_table(n: int = 120) -> pd.DataFrame:
    gamma = 3.0
    starts = [(RNG.uniform(0, TWO_PI), RNG.uniform(0.2, 6.0)) for _ in range(n)]
    refs = []
    for th, u in starts:
        tau, _, _ = first_landing(th, u, gamma, 1e-13)
        refs.append(reference_landing(th, u, gamma, tau))
    rows = []
    # this solver at several tolerances (timing over many repetitions)
    for tol in (1e-6, 1e-9, 1e-13):
        ths = np.array([x[0] for x in starts])
        us = np.array([x[1] for x in starts])
        errs = list(np.abs(_batch(ths, us, gamma, tol) - np.array(refs)))
        reps = 2000
        t = time.perf_counter()
        for _ in range(reps):
            _batch(ths, us, gamma, tol)
        dt = (time.perf_counter() - t) / (reps * n)
        rows.append({"method": "bounceball safe-step", "setting": f"tol={tol:g}",
                     "s_per_impact": dt, "max_error": max(errs), "median_error": float(np.median(errs))})
    for method in ("RK45", "DOP853"):
        for rtol in (1e-6, 1e-9, 1e-12):
            errs = []
            t = time.perf_counter()
            for (th, u), ref in zip(starts, refs):
                tau = ivp_landing(th, u, gamma, rtol, method)
                errs.append(abs(tau - ref) if np.isfinite(tau) else math.inf)
            dt = (time.perf_counter() - t) / n
            rows.append({"method": f"solve_ivp {method} + event", "setting": f"rtol={rtol:g}",
                         "s_per_impact": dt, "max_error": max(errs),
                         "median_error": float(np.median(errs))})
    return pd.DataFrame(rows)


def grazing_cases(n: int = 200) -> dict:
    """Flights made tangent to the plate and lowered by `depth`: the true first
    contact is the shallow dip. Count how often each method lands after it
    (i.e. skips the earlier contact)."""
    cases = []
    while len(cases) < n:
        th, tg = RNG.uniform(0, TWO_PI), RNG.uniform(0.3, 10.0)
        s0, c0 = math.sin(th), math.cos(th)
        B = math.sin(th + tg) - s0 - tg * c0
        dB = math.cos(th + tg) - c0
        det = B - tg * dB
        if abs(det) < 1e-6:
            continue
        gamma = tg * tg / 2 / det
        u = tg + gamma * dB
        if not (0 < gamma < 10 and u > 0.05 and -1 + gamma * math.sin(th + tg) > 0.05):
            continue
        depth = 10 ** RNG.uniform(-10, -4)
        u2 = u - depth / tg
        tau_true, _, _ = first_landing(th, u2, gamma, 1e-13)
        if tau_true > tg + 1e-9:
            continue
        cases.append((th, u2, gamma, tau_true, tg))
    out = {}
    miss = sum(first_landing(th, u, g, 1e-13)[0] > tt + 1e-9 for th, u, g, tt, _ in cases)
    out["bounceball"] = {"cases": n, "skipped_contacts": int(miss)}
    for rtol in (1e-6, 1e-9, 1e-12):
        miss = 0
        for th, u, g, tt, _ in cases:
            tau = ivp_landing(th, u, g, rtol)
            if not np.isfinite(tau) or tau > tt + 1e-6:
                miss += 1
        out[f"solve_ivp DOP853 rtol={rtol:g}"] = {"cases": n, "skipped_contacts": miss}
    return out


def chattering_case() -> dict:
    """Complete chattering near Gamma_1 (e = 0.5, Gamma = 1.2 Gamma_1): follow
    impacts with solve_ivp restarted at each event until it fails, and compare
    with this solver, which sums the sequence and takes off per (7.3)."""
    e = 0.5
    gamma = 1.2 * bb.thresholds(e)[0]  # 1.257: above 1 g, so the ball can leave
    df = bb.orbit(gamma, e, 200, 0.0, None)
    ch = df[df.outcome == "chatter"]
    res = {"gamma": gamma, "restitution": e,
           "bounceball": {"explicit_impacts_before_sum": int(df.index.get_loc(ch.index[0]) + 1),
                          "takeoff_after_chatter_mod_2pi": float(df.takeoff_phase.iloc[
                              df.index.get_loc(ch.index[0]) + 1] % TWO_PI),
                          "expected_arcsin_1_over_gamma": math.asin(1 / gamma)}}
    for rtol in (1e-6, 1e-9, 1e-12):
        th, u = math.asin(1 / gamma), 1e-12  # leaves the plate as in (7.3)
        impacts, status = 0, "ok"
        phi = th
        t0 = time.perf_counter()
        while impacts < 400:
            tau = ivp_landing(phi, u, gamma, rtol)
            if not np.isfinite(tau) or tau <= 0:
                status = f"no event found after {impacts} impacts"
                break
            s0, c0 = math.sin(phi), math.cos(phi)
            _, w, _ = gap(tau, s0, c0, u, gamma)
            phi += tau
            u = -e * w
            impacts += 1
            if u < 1e-14:
                status = f"velocity underflow after {impacts} impacts"
                break
        if impacts >= 400:
            status = "still chattering after 400 impacts (never takes off)"
        res[f"solve_ivp rtol={rtol:g}"] = {"status": status, "impacts": impacts,
                                          "seconds": time.perf_counter() - t0,
                                          "final_phase_mod_2pi": phi % TWO_PI}
    return res


def plot(results: dict, acc: pd.DataFrame) -> None:
    """Three panels from the stored results: speed vs accuracy, grazing
    contacts skipped, and how far each solver follows a chattering sequence.
    Numbers live in the JSON (the README quotes them), not in the titles."""
    fig, (ax, bx, cx) = plt.subplots(1, 3, figsize=(12, 3.8), layout="constrained",
                                     gridspec_kw={"width_ratios": [1.25, 1, 1]})
    markers = ["o", "s", "^"]          # loosest -> tightest tolerance of each method
    for i, (method, grp) in enumerate(acc.groupby("method", sort=False)):
        err = grp.max_error.clip(lower=1e-17)
        ax.loglog(grp.s_per_impact, err, "-", color=f"C{i}", lw=0.8, label=method)
        for k, (x, y) in enumerate(zip(grp.s_per_impact, err)):
            ax.loglog(x, y, markers[k % 3], color=f"C{i}", ms=6, mfc="w" if k == 0 else f"C{i}")
    for k, text in enumerate(("tol 1e-6", "tol 1e-9", "tol 1e-12 (1e-13 for bounceball)")):
        ax.plot([], [], markers[k], color="0.3", mfc="w" if k == 0 else "0.3", label=text)
    ax.set_xlabel("time per impact [s] (one core)")
    ax.set_ylabel("largest landing-phase error (120 flights, Γ = 3)")
    ax.set_title("(a) speed vs accuracy", fontsize=9)
    ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(0.18, 0.55))
    labels = list(results["grazing"])
    vals = [results["grazing"][k]["skipped_contacts"] for k in labels]
    bx.barh(range(len(labels)), vals, color=["C0"] + ["C3"] * (len(labels) - 1))
    for y, v in enumerate(vals):
        bx.text(v + 3, y, str(v), va="center", fontsize=7)
    bx.set_yticks(range(len(labels)), [lab.replace("solve_ivp ", "solve_ivp\n") for lab in labels],
                  fontsize=7)
    bx.set_xlim(0, 215)
    bx.set_xlabel("grazing flights whose first contact was skipped (of 200)")
    bx.set_title("(b) grazing contacts", fontsize=9)
    ch = results["chattering"]
    rows = [("bounceball", ch["bounceball"]["explicit_impacts_before_sum"],
             "then summed, took off at arcsin(1/Γ)")]
    rows += [(k.replace("solve_ivp ", "solve_ivp\n"), v["impacts"], v["status"].split(" after")[0])
             for k, v in ch.items() if k.startswith("solve_ivp")]
    cx.barh(range(len(rows)), [r[1] for r in rows], color=["C0"] + ["C3"] * (len(rows) - 1))
    for y, (_, n, status) in enumerate(rows):
        cx.text(n + 0.5, y, status, va="center", fontsize=7)
    cx.set_yticks(range(len(rows)), [r[0] for r in rows], fontsize=7)
    cx.set_xlim(0, 2.2 * max(r[1] for r in rows))
    cx.set_xlabel("impacts followed explicitly")
    cx.set_title(f"(c) chattering, e = {ch['restitution']}, Γ = 1.2 Γ₁", fontsize=9)
    save(fig, "bench_impact_solver.png")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--plot-only", action="store_true",
                    help="redraw the figure from bench_impact_solver.json/.csv")
    ap.add_argument("--out", metavar="FOLDER",
                    help="write (with --plot-only: read) the outputs there instead of "
                         "figures/, the committed reference (make figures: figures/out/)")
    args = ap.parse_args()
    set_output_dir(args.out)
    out = output_dir()
    if args.plot_only:
        plot(json.loads((out / "bench_impact_solver.json").read_text()),
             pd.read_csv(out / "bench_impact_solver.csv"))
        return
    results = {"machine": {"cpus": os.cpu_count(), "numba_threads": numba.config.NUMBA_NUM_THREADS,
                           "numba": numba.__version__}}
    results["compile"] = compile_time()
    results["throughput"] = [throughput(e, 1) for e in (0.0, 0.8)] + \
                            [throughput(e, numba.config.NUMBA_NUM_THREADS) for e in (0.0, 0.8)]
    results["diagram_1000x2000"] = diagram_time()
    acc = accuracy_table()
    results["accuracy"] = acc.to_dict(orient="records")
    ours = acc[acc.method.str.startswith("bounceball")].iloc[-1]
    best_ivp = acc[~acc.method.str.startswith("bounceball")].sort_values("max_error").iloc[0]
    results["speedup_vs_most_accurate_ivp"] = float(best_ivp.s_per_impact / ours.s_per_impact)
    results["grazing"] = grazing_cases()
    results["chattering"] = chattering_case()
    (out / "bench_impact_solver.json").write_text(json.dumps(results, indent=2, default=float))
    acc.to_csv(out / "bench_impact_solver.csv", index=False)
    print(json.dumps({k: results[k] for k in ("compile", "throughput", "diagram_1000x2000",
                                              "speedup_vs_most_accurate_ivp", "grazing")},
                     indent=1, default=float))
    print(acc.to_string())

    plot(results, acc)

if __name__ == "__main__":
    main()
