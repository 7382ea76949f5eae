"""DEM speed against accuracy (issue 4): the measures of
``figures/fig_dem_speed_accuracy.py``.

A setting is a time step (``steps_per_contact``: the contact duration tau over
dt), an allowed overlap (the stiffness) and an integrator. Its accuracy is
measured (a) on the restitution of one head-on pair against the one asked for
(:func:`head_on_pair`, :func:`pair_error`), (b) on a bed's flight time at
Gamma = 2 against the map's inelastic ball (e = 0, thesis ch. 7.2), and (c) on
the bed's period-doubling Gamma'_1, located per seed where the odd/even flight
alternation first exceeds :data:`dem.analysis.measure.ALTERNATION_LEVEL`
(:func:`summarize`). :func:`status_of` names the failure class of a setting;
:func:`map_costs` is the map's answer to the same questions and its cost.
"""
from __future__ import annotations

import json
import time
import warnings

import numpy as np
import pandas as pd

from bounceball.validation import check_bool, check_int, check_positive, check_real

from ..analysis.compare import run_kinds
from ..analysis.measure import ALTERNATION_LEVEL, first_crossing
from ..parameters import contact_parameters
from ..scene import Scene
from ..simulation import Simulation

__all__ = ["E_PAIR", "PHASES", "RUNAWAY", "GAMMA_FLIGHT", "GAMMAS_DOUBLING", "SEEDS",
           "head_on_pair", "pair_error", "scene_for", "refused", "summarize", "status_of",
           "map_costs", "seconds_per_particle_step", "setting_label", "evaluate_setting",
           "setting_shift"]

E_PAIR = 0.8
"""Restitution of the head-on pair of :func:`pair_error`."""
PHASES = 8
"""Entry timings of the head-on pair within a step (:func:`pair_error`)."""
RUNAWAY = 0.10
"""Largest overlap [radii] that counts as overlaps running away (:func:`status_of`)."""
GAMMA_FLIGHT = 2.0
"""Gamma of the flight-time measure (b)."""
GAMMAS_DOUBLING = np.round(np.arange(3.2, 4.41, 0.2), 2)
"""Gammas on which Gamma'_1 is located (c)."""
SEEDS = (0, 1, 2)
"""Seeds of the bed runs of one setting."""


def setting_label(row) -> str:
    """A setting's short name: ``"0.5% overlap"`` when the overlap is varied,
    else ``"τ/<steps per contact>[(forced)] <integrator>"``."""
    if row["varied"] == "overlap":
        return f"{row['overlap']:.1%} overlap"
    forced = "(forced)" if row.get("forced") else ""
    return f"τ/{row['steps_per_contact']}{forced} {row['integrator']}"


def head_on_pair(restitution: float, gap: float = 0.001, **scene_kw) -> tuple[float, float, float]:
    """Collide two 1 mm discs head-on at the reference velocity (1000 radii/s).

    No gravity, no friction, starting ``gap`` diameters apart; the pair is
    stepped until it separates.

    Parameters
    ----------
    restitution : float
        The restitution asked for (eq. 2.8), in (0, 1].
    gap : float
        Initial gap in diameters (> 0).
    **scene_kw
        More :class:`dem.Scene` fields (``dt``, ``dt_fraction``, ``overlap``,
        ``integrator``...).

    Returns
    -------
    (float, float, float)
        Measured restitution (separation over approach speed), the time
        step, and the wall seconds of the collision.
    """
    e = check_real("restitution", restitution, 0.0, 1.0, low_open=True)
    gap = check_positive("gap", gap)
    r = 0.5e-3
    v0 = 1000 * r
    sc = Scene(n_particles=2, d_min=2 * r, d_max=2 * r, width=0.05, gravity=0.0, gamma=0.0,
               init_speed=0.0, settle_time=0.0, mu_pp=0.0, mu_pw=0.0, e_pp=e,
               e_pw=e, dt_policy="warn", **scene_kw)
    sim = Simulation(sc, samples_per_cycle=1)
    sim.set_state(pos=[[0.02, 0.01], [0.02 + 2 * r * (1 + gap), 0.01]],
                  vel=[[v0 / 2, 0.0], [-v0 / 2, 0.0]])
    t = time.perf_counter()
    steps = 0
    while True:
        sim.step(5, vibrate=False)
        steps += 5
        if sim.contact_count == 0 and steps > 10:
            break
    return (sim.vel[1, 0] - sim.vel[0, 0]) / v0, sim.dt, time.perf_counter() - t


def pair_error(steps_per_contact: float, overlap: float, integrator: str,
               restitution: float = E_PAIR, phases: int = PHASES) -> tuple[float, float, float]:
    """Restitution error of a head-on pair at dt = tau / ``steps_per_contact``.

    The error depends on where in a step the contact begins, so the pair is
    started at ``phases`` entry timings spread over one step.

    Returns
    -------
    (float, float, float)
        Mean and standard deviation over the entry timings of
        ``measured / restitution - 1``, and the mean wall seconds of one collision.
    """
    spc = check_positive("steps_per_contact", steps_per_contact)
    e = check_real("restitution", restitution, 0.0, 1.0, low_open=True)
    phases = check_int("phases", phases)
    dt = contact_parameters(e, overlap=overlap).duration / spc
    v0 = 1000 * 0.5e-3
    errs, secs = [], []
    for k in range(phases):
        gap = (0.001 + v0 * dt * k / phases / 1e-3)   # in diameters (1 mm)
        e_meas, _, sec = head_on_pair(e, overlap=overlap, integrator=integrator, dt=dt, gap=gap)
        errs.append(e_meas / e - 1)
        secs.append(sec)
    return float(np.mean(errs)), float(np.std(errs)), float(np.mean(secs))


def scene_for(steps_per_contact: float, overlap: float, integrator: str, forced: bool = False,
              preset: str = "table_3_1", restitution: float = 0.8, **overrides) -> Scene:
    """The bed of one setting: ``preset`` with the springs for ``overlap``,
    dt = tau / ``steps_per_contact`` (tau: the contact duration at
    ``restitution``) and ``integrator``; ``forced``: a dt above the scene's
    stability check only warns (``dt_policy="warn"``). ``overrides`` size the
    bed (``n_particles``, ``width``...)."""
    spc = check_positive("steps_per_contact", steps_per_contact)
    forced = check_bool("forced", forced)
    c = contact_parameters(restitution, overlap=overlap)
    return Scene.preset(preset, overlap=overlap, dt=c.duration / spc, integrator=integrator,
                        dt_policy="warn" if forced else "raise", **overrides)


def refused(scene: Scene) -> str:
    """The scene's own verdict on its time step with the default policy: ``''``
    when accepted, else the first clause of the ``ValueError`` it raises."""
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")
    try:
        scene.replace(dt_policy="raise").validate()
        return ""
    except ValueError as exc:
        return str(exc).split(",")[0]


def summarize(row: dict, raw: pd.DataFrame, gamma_flight: float = GAMMA_FLIGHT,
              gammas_doubling=GAMMAS_DOUBLING, seeds=SEEDS,
              level: float = ALTERNATION_LEVEL, runaway: float = RUNAWAY) -> dict:
    """Bed results of one setting from its runs, added to ``row``.

    Parameters
    ----------
    row : dict
        The setting (updated in place and returned).
    raw : pandas.DataFrame
        Its runs, as :func:`dem.compare` records them (``flights``): columns
        ``error``, ``seconds``, ``particle_steps``, ``large_overlaps``,
        ``max_overlap``, ``gamma``, ``seed``, ``alternation``,
        ``all_flights`` and what :func:`dem.analysis.compare.run_kinds` reads.
    gamma_flight : float
        The Gamma of the flight-time measure.
    gammas_doubling : sequence of float
        The Gammas where Gamma'_1 is located; a seed missing some is not located.
    seeds : sequence of int
    level : float
        Alternation (in drive periods) that marks period doubling.
    runaway : float
        :func:`status_of`'s runaway-overlap limit [radii].

    Returns
    -------
    dict
        ``row`` with ``n_runs``, ``n_failed``, ``error_message``,
        ``seconds_per_run``, ``particle_steps_per_run``, ``large_overlaps``,
        ``max_overlap``, ``kind_at_2``, ``alternation_at_2``, ``bed_flight``
        (mean over seeds of the per-seed mean flight), ``bed_flight_seed_std``,
        ``bed_flight_cycle_spread``, ``gamma_prime_seeds`` (JSON list, None
        where not located), ``gamma_prime``, ``gamma_prime_seed_std``, ``status``.
    """
    if not isinstance(row, dict):
        raise TypeError(f"row must be a dict, got {type(row).__name__}")
    if not isinstance(raw, pd.DataFrame):
        raise TypeError(f"raw must be a pandas DataFrame, got {type(raw).__name__}")
    gamma_flight = check_real("gamma_flight", gamma_flight, 0.0)
    bad = raw[raw.error.notna()]
    ok = raw[raw.error.isna()]
    row["n_runs"], row["n_failed"] = len(raw), len(bad)
    row["error_message"] = bad.error.iloc[0][:80] if len(bad) else ""
    row["seconds_per_run"] = float(ok.seconds.mean()) if len(ok) else np.nan
    row["particle_steps_per_run"] = float(ok.particle_steps.mean()) if len(ok) else np.nan
    row["large_overlaps"] = int(ok.large_overlaps.sum()) if len(ok) else 0
    row["max_overlap"] = float(ok.max_overlap.max()) if len(ok) else np.nan
    at2 = ok[np.isclose(ok.gamma, gamma_flight)]
    # kinds in today's vocabulary (period-n: repeats every n drive cycles)
    row["kind_at_2"] = run_kinds(at2).kind.mode().iloc[0] if len(at2) else "failed"
    row["alternation_at_2"] = float(at2.alternation.mean()) if len(at2) else np.nan
    # flight time: every flight after the transient; per-seed means (cycle
    # spread: their std), then the mean and std over seeds
    per_seed = [np.asarray(f) for f in at2.all_flights if len(f)]
    means = np.array([f.mean() for f in per_seed])
    row["bed_flight"] = float(means.mean()) if len(means) else np.nan
    row["bed_flight_seed_std"] = float(means.std(ddof=1)) if len(means) > 1 else np.nan
    row["bed_flight_cycle_spread"] = (float(np.mean([f.std() for f in per_seed]))
                                      if per_seed else np.nan)
    located: list[float] = []
    for s in seeds:
        per = ok[(ok.seed == s) & ~np.isclose(ok.gamma, gamma_flight)].sort_values("gamma")
        gp = (first_crossing(per.gamma.to_numpy(), per.alternation.to_numpy(), level)[0]
              if len(per) == len(gammas_doubling) else None)
        located.append(np.nan if gp is None else gp)
    gps = np.array(located, dtype=float)
    row["gamma_prime_seeds"] = json.dumps([None if np.isnan(x) else round(x, 4) for x in gps])
    row["gamma_prime"] = float(np.nanmean(gps)) if np.isfinite(gps).any() else np.nan
    row["gamma_prime_seed_std"] = (float(np.nanstd(gps, ddof=1))
                                   if np.isfinite(gps).sum() > 1 else np.nan)
    row["status"] = status_of(row, level=level, runaway=runaway)
    return row


def status_of(row: dict, level: float = ALTERNATION_LEVEL, runaway: float = RUNAWAY) -> str:
    """Failure class of a setting (a row of :func:`summarize`).

    In order: ``"refused"`` (dt above the scene's check and not forced),
    ``"blew up"`` (a run failed), ``"runaway overlaps"`` (largest overlap
    above ``runaway`` radii), ``"wrong bifurcation"`` (flights already doubled
    at Gamma = 2, i.e. alternation not below ``level`` there, or no doubling
    located for some seed), else ``"ok"``. Overlaps above 3 % of a radius (the
    thesis's warning level) are counted, not failed: at Gamma ~ 4 the impacts
    of a bed exceed the reference velocity the springs were set for.
    """
    if not isinstance(row, dict):
        raise TypeError(f"row must be a dict, got {type(row).__name__}")
    level = check_positive("level", level)
    runaway = check_positive("runaway", runaway)
    if row.get("refused") and not row.get("forced"):
        return "refused"
    if row.get("n_failed", 0):
        return "blew up"
    if row.get("max_overlap", 0) > runaway:
        return "runaway overlaps"
    gps = row.get("gamma_prime_seeds")
    seeds = json.loads(gps) if isinstance(gps, str) else []
    if not row.get("alternation_at_2", np.inf) < level or not seeds or any(x is None for x in seeds):
        return "wrong bifurcation"
    return "ok"


def map_costs(gamma: float = GAMMA_FLIGHT) -> dict:
    """The map's answers to the same questions and their cost: the inelastic
    ball's (e = 0) flight time at ``gamma`` and Gamma'_1 (eq. 4.13), each with
    the mean seconds of one call (``flight_e0``, ``flight_e0_seconds``,
    ``gamma_prime_e0``, ``gamma_prime_seconds``)."""
    import bounceball as bb
    gamma = check_positive("gamma", gamma)

    def timed(fn, reps):
        fn()
        t = time.perf_counter()
        for _ in range(reps):
            val = fn()
        return val, (time.perf_counter() - t) / reps
    ft0, s0 = timed(lambda: bb.flight_times(gamma, 0.0).flight_times[0], 50)
    gp, sgp = timed(lambda: bb.thresholds(0.0)[1], 2000)
    return {"flight_e0": float(ft0), "flight_e0_seconds": s0,
            "gamma_prime_e0": float(gp), "gamma_prime_seconds": sgp}


def seconds_per_particle_step(scene: Scene, bench: dict | None = None) -> tuple[float, str]:
    """Cost of one particle-step on one idle core, and where it comes from.

    From a DEM benchmark (``bench``: the dict of ``bench_dem.json``; its
    Table 2.3 bed on one thread) when given, else timed here: two cycles of
    ``scene`` after one cycle of settling and compiling.
    """
    if bench is not None:
        if not isinstance(bench, dict):
            raise TypeError(f"bench must be the dict of bench_dem.json, got {type(bench).__name__}")
        med = bench.get("ratios_Table_2_3", {}).get("median_particle_steps_per_s", {})
        if "dem_1" not in med:
            raise ValueError("bench has no Table 2.3 one-thread median "
                             "(ratios_Table_2_3.median_particle_steps_per_s.dem_1)")
        return 1.0 / med["dem_1"], "bench_dem.json (Table 2.3, one core)"
    if not isinstance(scene, Scene):
        raise TypeError(f"scene must be a dem.Scene, got {type(scene).__name__}")
    sim = Simulation(scene)
    sim.run(1)   # settle, compile
    res = sim.run(2)
    return res.seconds / (res.steps * scene.n_particles), "timed here (default setting)"


def evaluate_setting(varied: str, steps_per_contact: float, overlap: float, integrator: str,
                     forced: bool, *, store, run_bed: bool = True, cycles: int = 20,
                     transient: int = 6, **bed) -> dict:
    """One setting of the speed-accuracy study, measured: the head-on pair
    (:func:`pair_error`), the scene's verdict on its time step (:func:`refused`:
    a refused, unforced setting stops there, ``status`` "refused"), then the
    bed's flight time and Gamma'_1 (:func:`summarize`) from its runs at
    :data:`GAMMA_FLIGHT` and :data:`GAMMAS_DOUBLING` over :data:`SEEDS`.

    Parameters
    ----------
    varied : str
        What the setting varies (``"dt"``, ``"overlap"``), kept in the row.
    steps_per_contact, overlap, integrator, forced
        The setting (:func:`scene_for`).
    store : str or path
        The bed runs' table (:func:`dem.compare`'s ``path``: finished runs are
        read back, never rerun).
    run_bed : bool
        Run the bed (missing runs only); False: read the bed's runs from
        ``store`` alone (the pair test is always rerun: seconds).
    cycles, transient : int
        Recorded cycles and transient cycles of each bed run.
    **bed
        The bed's size (``n_particles``, ``width``: :func:`scene_for`).

    Returns
    -------
    dict
        The setting, the pair's ``restitution_error`` (mean and spread over
        entry phases) and ``pair_seconds``, ``refused``, and the bed's columns
        of :func:`summarize` with its ``status``.
    """
    from ..analysis.compare import compare
    run_bed = check_bool("run_bed", run_bed)
    cycles = check_int("cycles", cycles, 1)
    transient = check_int("transient", transient, 0)
    row = {"varied": varied, "steps_per_contact": steps_per_contact, "overlap": overlap,
           "integrator": integrator, "forced": forced}
    err, err_spread, sec = pair_error(steps_per_contact, overlap, integrator)
    row.update(restitution_error=err, restitution_error_spread=err_spread, pair_seconds=sec)
    row["refused"] = refused(scene_for(steps_per_contact, overlap, integrator, True, **bed))
    if row["refused"] and not forced:
        row["status"] = "refused"
        return row
    sc = scene_for(steps_per_contact, overlap, integrator, forced, **bed)
    if run_bed:
        raw = compare(sc, [GAMMA_FLIGHT, *GAMMAS_DOUBLING], seeds=SEEDS, cycles=cycles,
                      transient_cycles=transient, path=store).flights
    else:
        raw = pd.read_parquet(store)
    return summarize(row, raw[raw.scene == sc.to_toml()])


def setting_shift(before: pd.DataFrame, after: pd.DataFrame, settings, *, alpha: float = 0.05,
                  **bed) -> pd.DataFrame:
    """What moved, setting by setting, between two runs tables of the study
    (two engine versions, say): each setting's runs are picked from both by
    its scene (:func:`scene_for`), set side by side with
    :func:`dem.analysis.compare.sweep_shift` (Welch tests on the seed means of
    every flight quantity at every Gamma) and summarised as here
    (:func:`summarize`: the flight time at :data:`GAMMA_FLIGHT` and Gamma'_1,
    each with its seed spread).

    Parameters
    ----------
    before, after : pandas.DataFrame
        Runs tables of :func:`evaluate_setting`'s store (``dem.compare`` rows
        with a ``scene`` column).
    settings : sequence of (varied, steps_per_contact, overlap, integrator, forced)
        The settings to compare (a setting with no runs on a side is left out:
        one the scene refuses, say).
    alpha : float
        Welch p-value below which a test counts as moved.
    **bed
        The bed's size, as for :func:`scene_for`.

    Returns
    -------
    pandas.DataFrame, one row per setting with runs on both sides: the setting,
    ``tests``, ``below_alpha``, ``expected_by_chance``, ``moved_at`` (the
    Gammas with a p below ``alpha`` or a changed kind), ``bed_flight_before``/
    ``_after`` with their ``_seed_std``, ``gamma_prime_before``/``_after`` with
    theirs.
    """
    from ..analysis.compare import SHIFT_QUANTITIES, sweep_shift
    for name, t in (("before", before), ("after", after)):
        if not isinstance(t, pd.DataFrame):
            raise TypeError(f"{name} must be a pandas DataFrame, got {type(t).__name__}")
        if "scene" not in t:
            raise ValueError(f"{name} must have a scene column (the study's runs table)")
    alpha = check_real("alpha", alpha, low=0.0, high=1.0, low_open=True, high_open=True)
    try:
        settings = [tuple(s) for s in settings]
    except TypeError:
        raise TypeError("settings must be a sequence of (varied, steps_per_contact, overlap, "
                        "integrator, forced) tuples") from None
    if not settings or any(len(s) != 5 for s in settings):
        raise ValueError("settings must be a non-empty sequence of (varied, steps_per_contact, "
                         "overlap, integrator, forced) tuples")
    rows = []
    for varied, steps, overlap, integrator, forced in settings:
        with warnings.catch_warnings():     # a forced setting's dt warning: asked for
            warnings.simplefilter("ignore", RuntimeWarning)
            toml = scene_for(steps, overlap, integrator, forced, **bed).to_toml()
        b, a = before[before.scene == toml], after[after.scene == toml]
        if b.empty or a.empty:
            continue
        t = sweep_shift(b, a, alpha=alpha)
        p = t[[f"{q}_p" for q in SHIFT_QUANTITIES]].to_numpy(float)
        row = {"varied": varied, "steps_per_contact": steps, "overlap": overlap,
               "integrator": integrator, "tests": int(np.isfinite(p).sum()),
               "below_alpha": int((p < alpha).sum()),
               "expected_by_chance": float(alpha * np.isfinite(p).sum()),
               "moved_at": [float(g) for g in t.gamma[t.moved]]}
        for side, raw in (("before", b), ("after", a)):
            s = summarize({}, raw)
            for k in ("bed_flight", "bed_flight_seed_std", "gamma_prime", "gamma_prime_seed_std"):
                row[f"{k}_{side}" if not k.endswith("seed_std") else
                    f"{k[:-len('_seed_std')]}_{side}_seed_std"] = s[k]
        rows.append(row)
    if not rows:
        raise ValueError("before and after have no setting in common (no scene of settings in both)")
    return pd.DataFrame(rows)
