"""Where a 2-thread step of a small bed loses time (issue 8), from compiled
loops on a settled bed at rest (no list rebuilds), one JSON line per bed:

* the machine's own limit: two chunks of pure arithmetic (no shared data) as
  long as half this bed's 1-chunk step, run in turn and in parallel
  (``machine_speedup``: what any 2-chunk split of that size can reach here);
* the engine: the 1-chunk step (force pass and update pass), the 2-chunk
  force pass alone, and the 2-chunk step (with the update pass,
  :func:`dem._engine.integrate.update`, a second parallel region over index
  ranges since issue 28 part B; before it, a serial update of the particles
  two chunks share, and an alternative ``owned_shared`` that this script
  timed then).

Writes ``profile_dem_threads.json`` (``figures/``, or ``$FIGURES_OUT``).
Needs an idle machine::

    python figures/profile_dem_threads.py [--preset table_2_3 table_3_1] [--repeats 3000]
"""
from __future__ import annotations

import argparse
import json
import time

import numba
import numpy as np
from numba import njit, prange

import _common
import dem
from dem._engine import integrate
from dem._engine.state import LEAPFROG


@njit
def _arithmetic(n, seed):
    x = seed
    for _ in range(n):
        x = x * 0.999999 + 1e-7
    return x


@njit(parallel=True)
def _arithmetic_parallel(n, out):
    for c in prange(2):
        out[c * 8] = _arithmetic(n, out[c * 8])      # a cache line apart


@njit
def _arithmetic_loop(m, n, out, parallel):
    for _ in range(m):
        if parallel:
            _arithmetic_parallel(n, out)
        else:
            out[0] = _arithmetic(n, out[0])
            out[8] = _arithmetic(n, out[8])


@njit
def _steps(n, variant, p, nb, fb, walls, model, friction, stats, t):
    """``n`` leap-frog steps without rebuilds: 0 the force pass only, 1 with
    the update pass."""
    for _ in range(n):
        integrate.sweep(p, nb, fb, walls, model, friction, t, model.dt)
        integrate._reduce_counts(fb, stats)
        if variant == 1:
            integrate.update(p, fb, friction, model, LEAPFROG, False)
        t += model.dt


def _best_us(f, m: int, repeats: int = 3) -> float:
    f(5)
    best = float("inf")
    for _ in range(repeats):
        t0 = time.perf_counter()
        f(m)
        best = min(best, (time.perf_counter() - t0) / m * 1e6)
    return best


def profile(preset: str, repeats: int) -> dict:
    base = dem.Simulation(dem.Scene.preset(preset), threads=1)
    base.settle()
    sims = {}
    for threads in (1, 2):
        s = dem.Simulation.from_state(base.scene, base.positions, base.velocities, base.spins,
                                      2 * base.radii, threads=threads)
        s.step(200, vibrate=False)
        sims[threads] = s

    def run(sim, variant):
        a = (sim.particles, sim.neighbours, sim.forces, sim.wall_arrays, sim.model,
             sim._kernel_friction, sim.stats)
        return lambda m: _steps(m, variant, *a, sim.time)

    two = sims[2]
    row = {"preset": preset, "n_particles": base.scene.n_particles,
           "shared_particles": int(two.neighbours.shared_list.shape[0]),
           "one_chunk_step_us": _best_us(run(sims[1], 1), repeats),
           "two_chunk_sweep_us": _best_us(run(two, 0), repeats),
           "two_chunk_step_us": _best_us(run(two, 1), repeats)}
    row["engine_speedup"] = row["one_chunk_step_us"] / row["two_chunk_step_us"]
    # pure arithmetic chunks as long as half the 1-chunk step
    out = np.ones(16)
    n = 2000
    per = _best_us(lambda m: _arithmetic_loop(m, n, out, False), 2000) / 2
    n = max(1, int(n * 0.5 * row["one_chunk_step_us"] / per))
    turn = _best_us(lambda m: _arithmetic_loop(m, n, out, False), repeats)
    par = _best_us(lambda m: _arithmetic_loop(m, n, out, True), repeats)
    row.update(machine_chunk_us=turn / 2, machine_in_turn_us=turn, machine_parallel_us=par,
               machine_speedup=turn / par)
    return row


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", nargs="+", default=["table_2_3", "table_3_1"])
    ap.add_argument("--repeats", type=int, default=3000)
    a = ap.parse_args(argv)
    numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
    rows = []
    for preset in a.preset:
        rows.append(profile(preset, a.repeats))
        print(json.dumps({k: (round(v, 2) if isinstance(v, float) else v)
                          for k, v in rows[-1].items()}), flush=True)
    out = _common.output_dir() / "profile_dem_threads.json"
    out.write_text(json.dumps({"rows": rows, "threading_layer": numba.threading_layer(),
                               "cpus": numba.config.NUMBA_NUM_THREADS}, indent=1) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
