"""What the per-wall contact and collision counters cost (issue 28, item 3).

EXPERIMENT on the branch wall-counters (the engine's zero-length count buffers,
``dem._engine.state.forces(wall_counters=False)``, exist only in its
experiment commit). In one process, from the same state, the same compiled
kernel runs ``--steps`` steps with the counters (full ``(T, W, 2)`` buffers)
and without (``(T, W, 0)``), alternating which goes first; each pair starts
from one deep copy of the bed, and the bed then moves on by the counting
copy's steps. Paired blocks of the same phase of the same bed cancel the
bed's cost changes over a cycle and most of the machine's load; the ratio
is the median over pairs of (thread CPU time with counters) / (without).
The two copies' positions and velocities are compared bitwise after every
pair (the counters do not feed back into the motion).

    python figures/bench_wall_counters.py --preset table_2_3 --pairs 40
"""
from __future__ import annotations

import argparse
import copy
import json
import os
import pathlib
import statistics
import time

HERE = pathlib.Path(__file__).resolve().parent


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="table_2_3")
    ap.add_argument("--steps", type=int, default=5000)
    ap.add_argument("--pairs", type=int, default=40)
    ap.add_argument("--out", default=str(HERE / "bench_wall_counters_table_2_3.json"))
    a = ap.parse_args(argv)
    import numba
    numba.set_num_threads(1)
    import numpy as np

    import dem
    from dem._engine.state import forces

    sc = dem.Scene.preset(a.preset)
    if sc.integrator != "leapfrog":
        raise SystemExit("the Forces bundle is swapped between calls: leap-frog scenes only")
    sim = dem.Simulation(sc, threads=1)
    sim.settle()
    sim.step(1)
    n, nw = sc.n_particles, len(sim.walls)
    on, off, same = [], [], True
    wall_contacts = []
    for k in range(a.pairs):
        base = copy.deepcopy(sim)
        runs = {}
        for counting in ((True, False) if k % 2 == 0 else (False, True)):
            s = copy.deepcopy(base)
            s.forces = forces(1, n, nw, counting)
            h = time.thread_time()
            s.step(a.steps)
            runs[counting] = (time.thread_time() - h, s)
        on.append(runs[True][0])
        off.append(runs[False][0])
        a_sim, b_sim = runs[True][1], runs[False][1]
        same &= bool(np.array_equal(a_sim.pos, b_sim.pos) and np.array_equal(a_sim.vel, b_sim.vel))
        wall_contacts.append(int(a_sim.forces.wall_contacts.sum()))
        sim = a_sim
    ratios = [x / y for x, y in zip(on, off, strict=True)]
    ps = a.steps * n
    res = {"preset": a.preset, "n_particles": n, "walls": nw, "steps": a.steps,
           "pairs": a.pairs, "thread_seconds_with_counters": on,
           "thread_seconds_without": off, "ratio_time_with_over_without": ratios,
           "median_ratio_time_with_over_without": statistics.median(ratios),
           "ns_per_particle_step_with": 1e9 * statistics.median(on) / ps,
           "ns_per_particle_step_without": 1e9 * statistics.median(off) / ps,
           "wall_contacts_last_step_of_each_pair": wall_contacts,
           "trajectories_bitwise_equal": same, "load_average_1min": os.getloadavg()[0],
           "cpus": os.cpu_count()}
    pathlib.Path(a.out).write_text(json.dumps(res, indent=1) + "\n")
    q = sorted(ratios)
    print(f"{a.preset}: time with/without counters, median over {a.pairs} pairs "
          f"{res['median_ratio_time_with_over_without']:.4f} (quartiles "
          f"{q[len(q) // 4]:.4f}-{q[3 * len(q) // 4]:.4f}); "
          f"{res['ns_per_particle_step_with']:.2f} / {res['ns_per_particle_step_without']:.2f} ns "
          f"per particle-step; trajectories bitwise equal: {same}")


if __name__ == "__main__":
    main()
