"""Pictures of the benchmarks (:mod:`dem.bench`): the DEM benchmark's chart
(:func:`plot_bench`), DEM error against cost (:func:`plot_speed_accuracy`)
and the map against the DEM (:func:`plot_map_vs_dem_cost`).

Each draws into the Axes it is given (a new figure of the scripts' layout when
None) and returns them; arguments are checked before anything is drawn.
"""
from __future__ import annotations

import numpy as np
import pandas as pd

from bounceball.plot import check_ax

from ..bench.accuracy import E_PAIR, GAMMA_FLIGHT, GAMMAS_DOUBLING, PHASES, setting_label
from ..bench.engine import MAX_THREADS
from ..parameters import contact_parameters, time_step

__all__ = ["plot_bench", "plot_speed_accuracy", "plot_map_vs_dem_cost", "plot_threading_setups"]


def _grid(axes, shape, figsize):
    """``(axes as an array of shape, figure or None)``: the given Axes, or a new figure."""
    if axes is None:
        import matplotlib.pyplot as plt
        fig, ax = plt.subplots(*shape, figsize=figsize)
        return np.asarray(ax), fig
    arr = np.asarray(axes, dtype=object)
    if arr.size != int(np.prod(shape)):
        raise ValueError(f"axes must hold {int(np.prod(shape))} matplotlib Axes, got {arr.size}")
    for a in arr.flat:
        check_ax(a, optional=False)
    return arr.reshape(shape), None


def _suptitle(ax, fig, text, **kw):
    (fig or ax.flat[0].figure).suptitle(text, **kw)


_COSTS = ("dem_seconds_per_particle_step", "flight_e0", "flight_e0_seconds", "gamma_prime_e0",
          "gamma_prime_seconds")
_SETTING = ("varied", "steps_per_contact", "overlap", "integrator", "status", "refused",
            "restitution_error", "restitution_error_spread", "particle_steps_per_run",
            "bed_flight", "bed_flight_seed_std", "gamma_prime", "gamma_prime_seed_std")


def _settings(settings, costs):
    if not isinstance(settings, pd.DataFrame):
        raise TypeError(f"settings must be a pandas DataFrame, got {type(settings).__name__}")
    missing = [c for c in _SETTING if c not in settings]
    if missing:
        raise ValueError(f"settings lacks the column(s) {missing}")
    if not isinstance(costs, dict) or any(k not in costs for k in _COSTS):
        raise ValueError(f"costs must be a dict with {list(_COSTS)}")
    df = settings.assign(cost_seconds=settings.particle_steps_per_run
                         * costs["dem_seconds_per_particle_step"])
    return df, costs


def plot_bench(results: dict, axes=None):
    """The DEM benchmark's chart (``figures/bench_dem.py``) from its results alone.

    Four panels: throughput of each bed in every code (median of repeats),
    cost per particle-step against N, thread speed-up of one run (with the
    two-runs ceiling and the loaded case), restitution error against the
    time step. Sections a ``--parts`` run did not measure say so.

    Parameters
    ----------
    results : dict
        The dict of ``bench_dem.json``: ``beds`` (rows of
        :func:`dem.bench.lammps.bed_throughput`) at least; optionally
        ``scaling``, ``restitution_vs_dt``, ``frictionless``, ``loaded``,
        ``machine_limit``, ``scaling_summary`` (the thread crossover and the
        default's threshold, drawn on the scaling panel), ``kept_from_previous_run``.
    axes : 2 x 2 array of matplotlib Axes, optional
        Where to draw (None: a new 11 x 7.5 in figure).

    Returns
    -------
    numpy.ndarray of matplotlib Axes, shape (2, 2)
    """
    if not isinstance(results, dict) or not isinstance(results.get("beds"), list):
        raise ValueError("results must be the dict of bench_dem.json, with a 'beds' list")
    beds = pd.DataFrame(results["beds"])
    ax, fig = _grid(axes, (2, 2), (11, 7.5))
    missing = [k for k in ("scaling", "restitution_vs_dt", "frictionless") if k not in results]
    if missing:        # a --parts run: the panels it did not measure say so
        for part, pa in (("scaling", ax[0, 1]), ("restitution_vs_dt", ax[1, 1])):
            if part in missing:
                pa.text(0.5, 0.5, f"{part}: not measured in this run (--parts)", ha="center",
                       va="center", fontsize=8, transform=pa.transAxes)
        results = {**{"scaling": [], "restitution_vs_dt": [], "frictionless": []}, **results}
    sc_df = pd.DataFrame(results["scaling"],
                         columns=None if results["scaling"] else ["code", "threads",
                                                                  "n_particles",
                                                                  "ns_per_particle_step",
                                                                  "state_bytes_per_particle"])
    rest = pd.DataFrame(results["restitution_vs_dt"],
                        columns=None if results["restitution_vs_dt"] else
                        ["restitution", "steps_per_contact", "relative_error"])
    a = ax[0, 0]
    labels = list(dict.fromkeys(beds.bed))
    series = [("dem", t, f"dem, {t} thread{'s' if t > 1 else ''}") for t in
              sorted(beds[beds.code == "dem"].threads.unique())]
    series += [("dem_sorted", t, f"dem sorted, {t} thread{'s' if t > 1 else ''}") for t in
               sorted(beds[beds.code == "dem_sorted"].threads.unique())]
    for code, name in (("lammps_hooke_history", "gran/hooke/history"),
                       ("lammps_granular", "granular"), ("lammps", "granular")):
        series += [(code, r, f"LAMMPS {name}, {r} rank{'s' if r > 1 else ''}") for r in
                   sorted(beds[beds.code == code].threads.unique())]
    width = 0.8 / max(1, len(series))
    for k, (code, t, lab) in enumerate(series):
        vals = [beds[(beds.bed == b) & (beds.code == code) & (beds.threads == t)]
                .particle_steps_per_s.median() / 1e6 for b in labels]
        a.bar(np.arange(len(labels)) + (k - (len(series) - 1) / 2) * width, vals, width,
              label=lab, color={"dem": "C0", "dem_sorted": "C2",
                                "lammps_hooke_history": "C3"}.get(code, "C1"),
              alpha=0.5 + 0.5 * (t / 2))
    a.set_xticks(np.arange(len(labels)), labels, fontsize=7)
    a.set_ylabel("million particle-steps / s (median of repeats)")
    a.set_title("One run: dem threads vs LAMMPS MPI ranks (same state, same steps)", fontsize=8)
    a.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.0, 1.0))
    b = ax[0, 1]
    for (code, t), g in sc_df.groupby(["code", "threads"]):
        b.plot(g.n_particles, g.ns_per_particle_step, "o-" if code == "dem" else "s--",
               color={"dem": "C0", "lammps_hooke_history": "C3"}.get(code, "C1"),
               alpha=0.5 + 0.5 * (t / 2), label=f"{code} {t}")
    lim = results.get("machine_limit", {}).get("ns_per_particle_step_one_core")
    if lim:
        b.axhspan(lim[0], lim[1], color="k", alpha=0.1, label="machine limit, 1 core")
    ss = results.get("scaling_summary") or {}
    cross = (ss.get("crossover") or {}).get("n")
    if cross:                       # where 2 threads start to beat 1 (dem.bench.targets)
        b.axvline(cross, color="C0", ls=":", lw=1,
                  label=f"2 threads pay from {cross:.0f} (these runs)")
    beds_cross = ((results.get("targets") or {}).get(
        "beds (about a cycle each): thread crossover") or {}).get("measured")
    if beds_cross:                  # the same from the beds, each vibrated for about a cycle
        b.axvline(beds_cross, color="C0", ls="--", lw=1,
                  label=f"2 threads pay from {beds_cross:.0f} (the beds, a cycle)")
    if ss.get("threads_pay_from"):
        b.axvline(ss["threads_pay_from"], color="k", ls="-.", lw=0.8,
                  label=f"threads=None: 2 from {ss['threads_pay_from']}")
    b.set_xscale("log")
    if len(sc_df):
        b.set_ylim(0, sc_df.ns_per_particle_step.max() * 1.2)
    b.set_xlabel("N (tiled settled Table 2.3 beds)")
    b.set_ylabel("ns per particle-step")
    mem = sc_df[(sc_df.code == "dem") & (sc_df.threads == 1)].state_bytes_per_particle
    kept = results.get("kept_from_previous_run", {}).get("keys", [])
    old = " [previous run, older engine]" if "scaling" in kept else ""
    b.set_title(f"Cost vs N and threads/ranks; state {mem.min():.0f}-{mem.max():.0f} "
                f"B/particle{old}", fontsize=8)
    b.legend(fontsize=7, title="code, threads/ranks", title_fontsize=7)
    c = ax[1, 0]
    dem_b = beds[beds.code == "dem"]
    for bed, g in dem_b.groupby("bed", sort=False):
        med = g.groupby("threads").particle_steps_per_s.median()
        c.plot(med.index, med / med.loc[1], "o-", label=bed.replace("\n", ", "))
    two = beds[beds.code == "dem_2_runs"]
    for k, (bed, g) in enumerate(two.groupby("bed", sort=False)):
        one = dem_b[(dem_b.bed == bed) & (dem_b.threads == 1)].particle_steps_per_s.median()
        c.plot([2], [g.particle_steps_per_s.median() / one], "x", ms=8, color=f"C{k}",
               label="two independent 1-thread runs" if k == 0 else None)
    loaded = results.get("loaded") or {}
    for k, bed in enumerate(dict.fromkeys(dem_b.bed)):
        r = loaded.get("ratios_" + bed.split("\n")[0].replace(" ", "_").replace(".", "_"))
        if r:
            c.plot([2], [r["default_2_threads_vs_1_thread"]], "s", color=f"C{k}", mfc="none",
                   label="loaded: default (fallback) / 1 thread" if k == 0 else None)
            c.plot([2], [r["forced_2_threads_vs_1_thread"]], "v", color=f"C{k}", mfc="none",
                   label="loaded: 2 forced threads / 1 thread" if k == 0 else None)
    if loaded:
        c.axhline(0.9, color="C7", ls="-.", lw=0.8, label="loaded target (0.9x)")
    c.plot([1, MAX_THREADS], [1, MAX_THREADS], "k:", lw=0.8, label="ideal")
    c.axhline(1.7, color="C3", ls="--", lw=0.8, label="issue 8 target at 2 threads (1.7x)")
    c.set_xlabel("threads")
    c.set_ylabel("speed-up over 1 thread")
    fg = results["frictionless"]
    c.set_title(("[loaded machine: the 2-thread rows ran on 1 OS thread]\n" if any(
                    r.get("os_threads") == 1 and r.get("threads") == 2
                    for r in results["beds"]) else "")
                + "Thread speed-up of one run; frictionless specialisation"
                + (" [previous run]" if "frictionless" in kept else "") + ": "
                + ", ".join(f"{f['preset']} {f['speedup_frictionless']:.2f}x" for f in fg),
                fontsize=8)
    c.legend(fontsize=7)
    d = ax[1, 1]
    for e, grp in rest.groupby("restitution"):
        d.loglog(grp.steps_per_contact, grp.relative_error.abs().clip(lower=1e-7), "o-",
                 label=f"e = {e}")
    d.axvline(contact_parameters(0.8).duration / time_step(5289.0, 5289.0), color="k",
              ls=":", lw=0.8)
    d.set_xlabel("steps per contact (default about 14, dotted)")
    d.set_ylabel("|measured e / requested e - 1|")
    d.set_title("Head-on pair: restitution error vs time step (second order)"
                + (" [previous run]" if "restitution_vs_dt" in kept else ""), fontsize=8)
    d.legend(fontsize=7)
    if fig is not None:
        fig.tight_layout()
    return ax




def plot_speed_accuracy(settings, costs: dict, axes=None):
    """DEM error against cost (``figures/fig_dem_speed_accuracy.png``).

    Panel (a): the restitution error of a head-on pair against steps per contact;
    (b) the bed's flight time at Gamma = 2 and (c) its Gamma'_1 against the
    cost of a run, beside the map's answers (e = 0). Failed settings are
    marked and named in the title.

    Parameters
    ----------
    settings : pandas.DataFrame
        One row per setting (``data/speed_accuracy.csv``: the setting and the
        columns of :func:`dem.bench.accuracy.summarize`).
    costs : dict
        :func:`dem.bench.accuracy.map_costs` plus ``dem_seconds_per_particle_step``.
    axes : three matplotlib Axes, optional
        (None: a new 14 x 4.3 in figure.)

    Returns
    -------
    numpy.ndarray of three matplotlib Axes
    """
    df, mp = _settings(settings, costs)
    ax, fig = _grid(axes, (3,), (14, 4.3))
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
                a.annotate(setting_label(r).split(" ")[0] + (f" ✗ {r.status}" if bad else ""),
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
    failed = [f"{setting_label(r)}: {r.status}"
              + (f" ({r.error_message[:40]})" if r.get("error_message") else "")
              for _, r in df.iterrows() if r.status in ("refused", "blew up", "failed")]
    _suptitle(ax, fig, "DEM error against cost (Table 3.1 bed at h0/d = 10, W/d = 40; 3 seeds; "
                 "error bars: seed std)" + ((". Not plotted: " + "; ".join(failed)) if failed else ""),
                 fontsize=7)
    if fig is not None:
        fig.tight_layout()
    return ax


def plot_map_vs_dem_cost(settings, costs: dict, axes=None):
    """The map and the DEM answering the same questions
    (``figures/fig_map_vs_dem_cost.png``): flight time at Gamma = 2 and the
    period doubling Gamma'_1, each against its cost.

    Parameters and Returns as :func:`plot_speed_accuracy` (two Axes; None:
    a new 10 x 4 in figure).
    """
    df, mp = _settings(settings, costs)
    ax, fig = _grid(axes, (2,), (10, 4))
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
    _suptitle(ax, fig, "The map and the DEM answering the same question (DEM: Table 3.1 bed, h0/d = 10)",
                 fontsize=8)
    if fig is not None:
        fig.tight_layout()
    return ax




def plot_threading_setups(results: dict, ax=None):
    """Two forced threads against one under load, per threading set-up and bed
    size (:func:`dem.bench.engine.threading_setups`): bars of the median
    2-thread / 1-thread throughput, with the 0.9x target of issue 28, item 5.

    Parameters
    ----------
    results : dict
        What :func:`dem.bench.engine.threading_setups` returns (``ratios``).
    ax : matplotlib Axes, optional

    Returns
    -------
    matplotlib Axes
    """
    if not isinstance(results, dict) or not isinstance(results.get("ratios"), dict):
        raise ValueError("results must be the dict dem.bench.engine.threading_setups returns")
    ax = check_ax(ax)
    if ax is None:
        import matplotlib.pyplot as plt
        ax = plt.subplots(figsize=(6.4, 3.6))[1]
    ratios = results["ratios"]
    names = list(ratios)
    sizes = sorted({int(n) for r in ratios.values() for n in r})
    width = 0.8 / max(1, len(sizes))
    for k, n in enumerate(sizes):
        vals = [ratios[s].get(str(n), {}).get("2_threads_vs_1_thread", np.nan) for s in names]
        ax.bar(np.arange(len(names)) + (k - (len(sizes) - 1) / 2) * width, vals, width,
               label=f"N = {n}")
    ax.axhline(0.9, color="C3", ls="--", lw=0.8, label="target (0.9x)")
    ax.axhline(1.0, color="k", ls=":", lw=0.8)
    ax.set_xticks(np.arange(len(names)), [s.replace(", ", ",\n") for s in names], fontsize=8)
    ax.set_ylabel("2 forced threads / 1 thread")
    ax.set_title(f"{results.get('busy_processes')} busy processes besides the machine's own "
                 f"load (load average {results.get('load_average', [[None]])[0][0]})",
                 fontsize=8)
    ax.legend(fontsize=7)
    return ax
