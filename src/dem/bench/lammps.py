"""The same bed timed in dem and in LAMMPS (issues 8 and 28).

LAMMPS runs the settled state of a dem bed (:func:`lammps_input`,
:func:`run_lammps`) in both of its granular pair styles of
:func:`dem.lammps.contact_commands`: ``granular`` (hooke + velocity damping +
linear_history tangential spring: the thesis's law) and ``gran/hooke/history``
(the mass-scaled dashpot from the mean mass: the faster style). The timed
round of :func:`bed_throughput` interleaves dem (1 ... all threads, unsorted
and sorted rows), two independent one-thread dem runs at once and LAMMPS on
1 and 2 ranks in both styles, same state and steps; :func:`bed_ratios` gives
the medians and the ratios, naming the faster LAMMPS style first
(``dem_1_thread_vs_lammps_best_1_rank``), and :func:`bed_table` does so for
every bed. LAMMPS times are its own loop time.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
import time

import numba
import pandas as pd

from bounceball.validation import check_int

from ..io import lammps as dem_lammps
from . import engine
from .engine import MAX_THREADS, bed_key, load_average, tiled, timed_steps

__all__ = ["LAMMPS_STYLES", "lammps_input", "run_lammps", "lammps_rows", "bed_throughput",
           "bed_ratios", "bed_table"]

LAMMPS_STYLES = {"granular": "lammps_granular", "hooke/history": "lammps_hooke_history"}
"""The two LAMMPS pair styles (keys, as :func:`dem.lammps.contact_commands`
names them) and the ``code`` of their timed rows."""


def _check_style(style) -> str:
    if style not in LAMMPS_STYLES:
        raise ValueError(f"style must be one of {sorted(LAMMPS_STYLES)}, got {style!r}")
    return style


def lammps_input(sim, steps: int, folder, style: str = "granular") -> None:
    """Write ``bed.data`` and ``in.bed`` into ``folder``: the state of ``sim``
    as a walled LAMMPS bed, floor and side walls wiggling in y, running
    ``steps`` steps of ``sim``'s time step in pair style ``style``
    (a key of :data:`LAMMPS_STYLES`)."""
    engine._check_sim(sim)
    steps = check_int("steps", steps)
    _check_style(style)
    if not os.path.isdir(folder):
        raise ValueError(f"folder must be an existing directory, got {folder!r}")
    sc = sim.scene
    n = sc.n_particles
    top = float(sim.positions[:, 1].max()) + 0.5
    # this LAMMPS (29 Sep 2021) turns a data-file density into 4/3 pi r^3 rho even in
    # 2D, i.e. sphere mass as in the thesis (checked: total mass matches dem's)
    lines = ["LAMMPS data: dem bed", "", f"{n} atoms", "1 atom types", "",
             f"0 {sc.width} xlo xhi", f"-0.005 {top} ylo yhi", "-0.0005 0.0005 zlo zhi", "",
             "Atoms # sphere", ""]
    pos, vel, om, rad = sim.positions, sim.velocities, sim.spins, sim.radii
    for i in range(n):
        lines.append(f"{i + 1} 1 {2 * rad[i]:.17g} {sc.density:.17g} {pos[i, 0]:.17g} "
                     f"{pos[i, 1]:.17g} 0.0")
    lines += ["", "Velocities", ""]
    for i in range(n):
        lines.append(f"{i + 1} {vel[i, 0]:.17g} {vel[i, 1]:.17g} 0 0 0 {om[i]:.17g}")
    with open(os.path.join(folder, "bed.data"), "w") as fh:
        fh.write("\n".join(lines) + "\n")
    period = 1.0 / sc.frequency
    amp = sc.amplitude
    pair_lines, pw = dem_lammps.contact_commands(sc, style, sim.masses)
    pair = "\n".join(pair_lines)
    inp = f"""# dem bed, written by dem.bench.lammps ({style})
dimension 2
units si
atom_style sphere
boundary f f p
processors * 1 1
comm_modify vel yes
read_data bed.data
neighbor {sim.model.skin:.6g} bin
neigh_modify delay 0 every 1 check yes
{pair}
fix grav all gravity 9.81 vector 0 -1 0
fix integ all nve/sphere
fix floor all wall/gran {pw} yplane 0.0 NULL wiggle y {amp:.10g} {period:.10g}
fix sides all wall/gran {pw} xplane 0.0 {sc.width:.10g} wiggle y {amp:.10g} {period:.10g}
fix twod all enforce2d
timestep {sim.dt:.10g}
thermo {max(steps // 4, 1)}
run {steps}
"""
    with open(os.path.join(folder, "in.bed"), "w") as fh:
        fh.write(inp)


def run_lammps(sim, steps: int, ranks: int, style: str = "granular") -> dict:
    """Time ``steps`` steps of ``sim``'s state in LAMMPS (``lmp`` on the PATH)
    on ``ranks`` MPI ranks.

    Returns
    -------
    dict
        ``available`` (False: no ``lmp``; nothing else), else ``ranks``,
        ``steps``, ``loop_seconds`` (LAMMPS's own loop time),
        ``wall_seconds``, ``particle_steps_per_s``; or ``error`` (the end of
        its output) when it failed.
    """
    engine._check_sim(sim)
    steps = check_int("steps", steps)
    ranks = check_int("ranks", ranks)
    _check_style(style)
    lmp = shutil.which("lmp")
    if lmp is None:
        return {"available": False}
    with tempfile.TemporaryDirectory() as folder:
        lammps_input(sim, steps, folder, style)
        cmd = [lmp, "-in", "in.bed", "-log", "none", "-nocite"]
        if ranks > 1:
            cmd = ["mpirun", "--allow-run-as-root", "--oversubscribe", "-np", str(ranks)] + cmd
        t = time.perf_counter()
        r = subprocess.run(cmd, cwd=folder, capture_output=True, text=True,
                           env=dict(os.environ, OMP_NUM_THREADS="1"))
        wall = time.perf_counter() - t
    m = re.search(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms",
                  r.stdout)
    if r.returncode != 0 or m is None:
        return {"available": True, "error": (r.stdout + r.stderr)[-2000:]}
    loop = float(m.group(1))
    return {"available": True, "ranks": ranks, "steps": steps, "loop_seconds": loop,
            "wall_seconds": wall, "particle_steps_per_s": steps * sim.scene.n_particles / loop}


def lammps_rows(label: str, twin, steps: int, rep: int, ranks_list=(1, 2)) -> list[dict]:
    """LAMMPS in both pair styles on each of ``ranks_list``, same state and
    steps, the style order alternating with the repeat ``rep``; one row per
    successful run (``bed``, ``code``, ``threads`` = ranks, ``repeat``,
    ``n_particles``, ``steps``, ``seconds``, ``particle_steps_per_s``,
    ``load_average``)."""
    rows = []
    styles = list(LAMMPS_STYLES)
    for ranks in ranks_list:
        for style in (styles if rep % 2 == 0 else styles[::-1]):
            lm = run_lammps(twin, steps, ranks, style)
            if lm.get("particle_steps_per_s"):
                rows.append({"bed": label, "code": LAMMPS_STYLES[style], "threads": ranks,
                             "repeat": rep, "n_particles": twin.scene.n_particles,
                             "steps": steps, "seconds": lm["loop_seconds"],
                             "particle_steps_per_s": lm["particle_steps_per_s"],
                             "load_average": load_average()})
    return rows


def bed_throughput(label: str, base, copies: int, steps: int, repeats: int = 3) -> list[dict]:
    """One bed in every code, ``repeats`` interleaved rounds.

    Per round: dem at 1 ... :data:`~dem.bench.engine.MAX_THREADS` threads,
    each unsorted (``dem``) and with its rows sorted in space first
    (``dem_sorted``: ``Simulation.sort()``, what ``sort_every`` does); two
    independent one-thread runs of the same bed at once (``dem_2_runs``: the
    machine's own ceiling for two cores, whatever the code); LAMMPS at 1 and
    2 ranks in both pair styles. dem runs as a user's simulation does
    (``ADAPT_TO_LOAD`` on): each row records the OS threads
    :func:`dem.simulation.os_threads` chose just before it (``os_threads``)
    and the load average, so a 2-thread row measured on a busy machine says so.

    Parameters
    ----------
    label : str
        The bed's name (its first line gives the JSON key, :func:`~dem.bench.engine.bed_key`).
    base : dem.Simulation
        A settled bed; the runs are ``copies`` of it side by side.
    copies, steps, repeats : int

    Returns
    -------
    list of dict
        One row per run: ``bed``, ``code``, ``threads``, ``repeat``,
        ``n_particles``, ``steps``, ``seconds``, ``particle_steps_per_s``,
        ``load_average`` (dem rows also ``os_threads``).
    """
    from .. import simulation as dem_simulation
    bed_key(label)
    engine._check_sim(base, "base")
    copies = check_int("copies", copies)
    steps = check_int("steps", steps)
    repeats = check_int("repeats", repeats)
    rows = []
    twin = tiled(base, copies, 1)
    with engine.copy_pool(2) as pool:
        for rep in range(repeats):
            for threads in range(1, MAX_THREADS + 1):
                numba.set_num_threads(threads)
                for code in ("dem", "dem_sorted"):
                    sim = tiled(base, copies, threads)
                    if code == "dem_sorted":       # rows in spatial order (sort_every)
                        sim.sort()
                    os_t = dem_simulation.os_threads(threads)
                    sec = timed_steps(sim, steps)
                    rows.append({"bed": label, "code": code, "threads": threads,
                                 "os_threads": os_t, "repeat": rep,
                                 "n_particles": sim.scene.n_particles,
                                 "steps": steps, "seconds": sec,
                                 "particle_steps_per_s": steps * sim.scene.n_particles / sec,
                                 "load_average": load_average()})
            numba.set_num_threads(MAX_THREADS)
            sec = engine.two_runs(twin, steps, pool, 2)
            rows.append({"bed": label, "code": "dem_2_runs", "threads": 2, "repeat": rep,
                         "n_particles": twin.scene.n_particles, "steps": steps,
                         "seconds": sec,
                         "particle_steps_per_s": 2 * steps * twin.scene.n_particles / sec,
                         "load_average": load_average()})
            rows += lammps_rows(label, twin, steps, rep, (1, 2))
    return rows


def _check_rows(g, name: str) -> pd.DataFrame:
    df = pd.DataFrame(g)
    need = {"code", "threads", "particle_steps_per_s"}
    if not need <= set(df.columns):
        raise ValueError(f"{name} must have columns {sorted(need)}, got {sorted(df.columns)}")
    return df


def bed_ratios(g, limit=None) -> dict:
    """Medians and ratios of one bed's rows (:func:`bed_throughput`).

    Against LAMMPS the faster style first: for 1 and 2 threads (ranks),
    ``lammps_best_style_<k>_rank(s)``, ``dem_<k>_thread(s)_vs_lammps_best_<k>_rank(s)``,
    dem against each style, sorted dem against the best, the two styles
    against each other, and ``dem_best_vs_lammps_best_2_ranks`` (the faster of
    dem's 1 and 2 threads against the best on 2 ranks: two cores); then ``dem_1_thread_ns_per_particle_step``,
    ``thread_speedup_2``, ``two_runs_speedup``,
    ``thread_speedup_of_two_runs_ceiling``, the sorted ratios,
    ``median_particle_steps_per_s`` (``"<code>_<threads>"`` -> median),
    ``machine_limit_ns_per_particle_step`` (with ``limit``) and
    ``load_average_1min_range``. A ratio whose rows are missing is left out.

    Parameters
    ----------
    g : pandas.DataFrame or list of dict
        Rows with ``code``, ``threads``, ``particle_steps_per_s`` (optionally
        ``load_average``).
    limit : sequence of two float, optional
        The machine's limit, ns per particle-step on one core (low, high):
        recorded beside dem's one-thread cost, with that cost over the
        limit's high and low ends (``dem_1_thread_over_machine_limit``).

    Returns
    -------
    dict
    """
    g = _check_rows(g, "g")
    med = g.groupby(["code", "threads"]).particle_steps_per_s.median()
    r: dict = {}
    d1, d2 = med.get(("dem", 1)), med.get(("dem", 2))
    s1, s2 = med.get(("dem_sorted", 1)), med.get(("dem_sorted", 2))
    for ranks, mine, sorted_ in ((1, d1, s1), (2, d2, s2)):
        styles = {code: med.get((code, ranks)) for code in LAMMPS_STYLES.values()}
        styles = {k: v for k, v in styles.items() if v is not None}
        if not styles or mine is None:
            continue
        best = max(styles, key=lambda k: styles[k])
        t = f"{ranks}_thread{'s' if ranks > 1 else ''}"
        rk = f"{ranks}_rank{'s' if ranks > 1 else ''}"
        r[f"lammps_best_style_{rk}"] = best.replace("lammps_", "")
        r[f"dem_{t}_vs_lammps_best_{rk}"] = float(mine / styles[best])
        for code, v in styles.items():
            r[f"dem_{t}_vs_{code}_{rk}"] = float(mine / v)
        if sorted_ is not None:
            r[f"dem_sorted_{t}_vs_lammps_best_{rk}"] = float(sorted_ / styles[best])
        if ranks == 2 and d1 is not None:       # two cores: one thread may be the faster
            r["dem_best_vs_lammps_best_2_ranks"] = float(max(d1, d2) / styles[best])
        if len(styles) == 2:
            r[f"lammps_hooke_history_vs_granular_{rk}"] = float(
                styles["lammps_hooke_history"] / styles["lammps_granular"])
    if d1 is not None:
        r["dem_1_thread_ns_per_particle_step"] = float(1e9 / d1)
    if limit is not None:
        lim = [float(x) for x in limit]
        if len(lim) != 2 or not 0 < lim[0] <= lim[1]:
            raise ValueError(f"limit must be two numbers 0 < low <= high, got {limit!r}")
        r["machine_limit_ns_per_particle_step"] = lim
        if d1 is not None:
            r["dem_1_thread_over_machine_limit"] = [1e9 / d1 / lim[1], 1e9 / d1 / lim[0]]
    two = med.get(("dem_2_runs", 2))
    if d2 is not None and d1 is not None:
        r["thread_speedup_2"] = float(d2 / d1)
    if two is not None and d1 is not None:
        r["two_runs_speedup"] = float(two / d1)
        if d2 is not None:
            r["thread_speedup_of_two_runs_ceiling"] = float(d2 / two)
    if s1 is not None and s2 is not None and d1 is not None and d2 is not None:
        r["sorted_thread_speedup_2"] = float(s2 / s1)
        r["sorted_vs_unsorted_1"] = float(s1 / d1)
        r["sorted_vs_unsorted_2"] = float(s2 / d2)
    r["median_particle_steps_per_s"] = {f"{c}_{t}": float(v) for (c, t), v in med.items()}
    la = [x["load_average"][0] for x in g.to_dict(orient="records")
          if isinstance(x.get("load_average"), (list, tuple)) and x["load_average"]]
    if la:
        r["load_average_1min_range"] = [min(la), max(la)]
    return r


def bed_table(beds, limit=None) -> tuple[dict, pd.DataFrame]:
    """:func:`bed_ratios` of every bed of ``beds`` (rows with a ``bed`` label),
    each with the machine's ``limit`` (ns per particle-step on one core, low
    and high; optional) beside dem's one-thread cost.

    Returns
    -------
    ratios : dict
        ``"ratios_<key>"`` (:func:`~dem.bench.engine.bed_key`) -> that bed's ratios.
    table : pandas.DataFrame
        The same numbers long: ``bed`` (key), ``quantity``, ``value``; the
        medians as ``particle_steps_per_s_<code>_<threads>``.
    """
    df = _check_rows(beds, "beds")
    if "bed" not in df.columns:
        raise ValueError("beds must have a 'bed' column")
    ratios, medians = {}, []
    for bed, g in df.groupby("bed", sort=False):
        key = engine._bed_key(bed, "beds (bed labels)")
        ratios[f"ratios_{key}"] = r = bed_ratios(g, limit)
        for name, v in r.items():
            if isinstance(v, (int, float)):
                medians.append({"bed": key, "quantity": name, "value": v})
            elif name == "median_particle_steps_per_s":
                medians += [{"bed": key, "quantity": f"particle_steps_per_s_{c}", "value": x}
                            for c, x in v.items()]
    return ratios, pd.DataFrame(medians)
