"""Where a DEM step's time goes, on 1 and 2 threads (issue 8: why small beds
do not scale).

For the Table 3.1 bed (N = 2000) and a 20000-disc bed of ten of them side by
side, after the bed is settled and vibrated for a few cycles, this times
(each a median over repeats, the state advancing as in a run):

* ``step``: a whole step (``dem._engine.integrate.run_steps``, what a run costs),
* ``sweep``: the force pass alone (``integrate.sweep``, one parallel region;
  the springs advance by dt, nothing moves: the buffers pile up, fine for
  timing a few hundred steps),
* ``forces``: the force pass with dt = 0 (springs not advanced), so every
  call sees the same state: the one timing here that does not drift with
  the bed's phase,
* ``update``: the update pass (``integrate.update``: the buffers summed and
  every particle integrated) and the per-step totals (``_reduce_counts``);
  until issue 28 part B the sweep integrated most particles itself and this
  timed the chunk-boundary particles' update (``shared_us``),
* ``rebuild``: one neighbour-list rebuild times the measured rebuilds per step,
* ``fork_join``: an empty ``prange`` region of the same width (numba's
  threading layer's own cost per parallel region);

and, on one thread over one drive cycle of the Table 2.3 and 3.1 beds, where a
step's time goes: the far-pair rejection, the near pairs' contacts, the walls,
the update pass and the rebuilds (``breakdown_one_thread``,
:func:`dem.bench.profile.step_breakdown`, thread CPU time), beside the machine's
limit of 6-9 ns per particle-step (``shared/reviews/engine-performance-r3.md``).

Writes ``profile_dem_step.json`` (``--out`` folder; default ``figures/out``,
git-ignored). Needs an otherwise idle machine.
Run: ``python figures/profile_dem_step.py``.
"""
from __future__ import annotations

import argparse
import json
import os
import pathlib
import sys
import time

import numba
import numpy as np
from numba import njit, prange

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import dem  # noqa: E402
from dem._engine import integrate, neighbors  # noqa: E402
from dem._engine.integrate import LEAPFROG, VERLET  # noqa: E402
from dem.bench.profile import step_breakdown  # noqa: E402


@njit(cache=True, parallel=True)
def _empty_region(out):
    for c in prange(out.shape[0]):
        out[c] += 1.0


@njit(cache=True)
def _fork_join(n, out):
    for _ in range(n):
        _empty_region(out)


@njit(cache=True)
def _sweeps_only(n, p, nb, fb, walls, model, friction, t):
    """The force pass without the update (forces pile up in the buffers;
    fine for timing a few hundred steps)."""
    for _ in range(n):
        integrate.sweep(p, nb, fb, walls, model, friction, t, model.dt)
        t += model.dt
    return t


@njit(cache=True)
def _forces_only(n, p, nb, fb, walls, model, friction, t):
    """Forces at a fixed state (dt = 0: springs frozen, nothing moves)."""
    for _ in range(n):
        integrate.sweep(p, nb, fb, walls, model, friction, t, 0.0)
        fb.force[:, :, :] = 0.0


@njit(cache=True)
def _update_only(n, integrator, p, fb, model, friction, stats):
    v = 0.0
    for _ in range(n):
        integrate._reduce_counts(fb, stats)
        v += integrate.update(p, fb, friction, model, integrator, False)
    return v


@njit(cache=True)
def _rebuilds(n, p, nb, walls, model, t):
    a_v, a_h, w_d = model.drive
    for _ in range(n):
        nb = neighbors.rebuild(p.pos, p.radius, nb, walls, model.skin, model.periodic,
                               model.box_w, a_h * np.sin(w_d * t), a_v * np.sin(w_d * t))
    return nb


def _median_time(fn, repeats):
    fn()                                   # compile / warm the caches
    out = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return float(np.median(out))


def profile(scene: dem.Scene, threads: int, steps: int, repeats: int) -> dict:
    numba.set_num_threads(threads)
    sim = dem.Simulation(scene, threads=threads)
    sim.run(2, progress=False)
    integ = VERLET if scene.integrator == "verlet" else LEAPFROG
    n = scene.n_particles
    r0 = int(sim.stats.rebuilds[0])
    s0 = int(sim.stats.steps[0])
    t_step = _median_time(lambda: sim.step(steps), repeats) / steps
    rebuild_rate = (int(sim.stats.rebuilds[0]) - r0) / (int(sim.stats.steps[0]) - s0)
    args = (sim.particles, sim.neighbours, sim.forces, sim.wall_arrays, sim.model,
            sim._kernel_friction)
    t_sweep = _median_time(lambda: _sweeps_only(steps, *args, sim.t), repeats) / steps
    t_forces = _median_time(lambda: _forces_only(steps, *args, sim.t), repeats) / steps
    # the update pass alone (on a copy of the particles: the bed does not move)
    pc = sim.particles._make(a.copy() for a in sim.particles)
    t_update = _median_time(lambda: _update_only(steps, integ, pc, sim.forces, sim.model,
                                                 sim._kernel_friction, sim.stats),
                            repeats) / steps
    k = max(1, steps // 20)
    t_rebuild = _median_time(lambda: _rebuilds(k, sim.particles, sim.neighbours,
                                               sim.wall_arrays, sim.model, sim.t), repeats) / k
    buf = np.zeros(threads)
    t_fj = _median_time(lambda: _fork_join(steps, buf), repeats) / steps
    return {"scene": scene.name, "n_particles": n, "threads": threads, "steps": steps,
            "step_us": 1e6 * t_step, "sweep_us": 1e6 * t_sweep, "forces_us": 1e6 * t_forces,
            "update_us": 1e6 * t_update,
            "rebuild_us": 1e6 * t_rebuild, "rebuilds_per_step": rebuild_rate,
            "rebuild_share_us": 1e6 * t_rebuild * rebuild_rate, "fork_join_us": 1e6 * t_fj,
            "shared_particles": int(sim.neighbours.shared_list.shape[0]),
            "particle_steps_per_s": n / t_step}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", default=str(pathlib.Path(__file__).resolve().parent / "out"))
    ap.add_argument("--steps", type=int, default=400)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--snapshots", type=int, default=10,
                    help="chunks of the cycle of the one-thread breakdown (0: skip it)")
    ap.add_argument("--breakdown-only", action="store_true",
                    help="only the one-thread breakdown (no 1/2-thread rows)")
    a = ap.parse_args(argv)
    # one thread, over a cycle: pair rejection, contacts, walls, update, rebuild
    # (dem.bench.profile.step_breakdown), beside the machine's limit
    breakdown = []
    for name in ([] if a.snapshots == 0 else ["table_2_3", "table_3_1"]):
        b = step_breakdown(dem.Scene.preset(name), snapshots=a.snapshots)
        breakdown.append(b)
        print(json.dumps({"scene": name, **{k: round(v, 2) for k, v in b["cycle_mean"].items()}}),
              flush=True)
    base = dem.Scene.preset("table_3_1")
    beds = [base, base.replace(n_particles=10 * base.n_particles, width=10 * base.width)]
    rows = []
    for sc in ([] if a.breakdown_only else beds):
        for th in a.threads:
            r = profile(sc, th, a.steps, a.repeats)
            rows.append(r)
            print(json.dumps({k: (round(v, 2) if isinstance(v, float) else v)
                              for k, v in r.items()}), flush=True)
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "profile_dem_step.json").write_text(json.dumps(
        {"rows": rows, "breakdown_one_thread": breakdown,
         "machine_limit_ns_per_particle_step_one_core": [6.0, 9.0],
         "machine_limit_source": "shared/reviews/engine-performance-r3.md, section 1",
         "load_average": [round(x, 2) for x in os.getloadavg()],
         "threading_layer": numba.threading_layer(),
         "cpus": numba.config.NUMBA_NUM_THREADS}, indent=1) + "\n")


if __name__ == "__main__":
    main()
