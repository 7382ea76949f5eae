"""Per-chunk cost of the force sweep (issue 8): each chunk of a 2-chunk split
alone, both one after the other, and both in parallel, each timed from a
compiled loop (no Python dispatch in the timing), forces only at a fixed
settled state (dt = 0; each chunk's segments of rows, reach bound 0). If the
parallel time is near one chunk's, the chunks scale;
the gap between the two is what a parallel sweep costs beyond its slowest
chunk (start-up, waiting, traffic between the cores).

    python figures/profile_dem_chunks.py [--preset table_3_1] [--repeats 3000]

Prints one line per preset (microseconds per sweep); needs an idle machine.
"""
from __future__ import annotations

import argparse
import time

import numba

import dem
from dem._engine import integrate
from dem._engine.jit import python_entry


def sweep_args(sim: dem.Simulation) -> tuple:
    """The chunk sweep's arguments, as :func:`dem._engine.integrate.sweep` builds them."""
    p, nb, fb, w, m = sim.particles, sim.neighbours, sim.forces, sim.wall_arrays, sim.model
    torque = sim._kernel_friction.torque
    return (p.pos, p.vel, p.v_eval, p.omega, p.radius, p.mass, nb.start, nb.pair_i,
            nb.pair_j, nb.hist, nb.wstart, nb.wlist, nb.wall_hist, nb.wall_touch, nb.segments,
            nb.seg_chunks, fb.force, fb.wall_force, fb.counts, fb.wall_counts, torque, w.a, w.b,
            w.kind, m.periodic, python_entry(integrate.run_constants)(m, sim.t, 0.0))


@numba.njit
def _rows(n, c, lo, hi, a):
    for _ in range(n):
        integrate._sweep_segments(c, lo, hi, 0.0, *a)


@numba.njit
def _in_turn(n, ch, a):
    for _ in range(n):
        integrate._sweep_segments(0, ch[0], ch[1], 0.0, *a)
        integrate._sweep_segments(1, ch[1], ch[2], 0.0, *a)


@numba.njit
def _parallel(n, a):
    for _ in range(n):
        integrate._sweep_chunks(*a)


def _us(f, n: int) -> float:
    f(10)
    t0 = time.perf_counter()
    f(n)
    return 1e6 * (time.perf_counter() - t0) / n


def profile(preset: str, repeats: int) -> str:
    """One line: the microseconds per forces-only sweep of each way to run the chunks."""
    sim = dem.Simulation(dem.Scene.preset(preset), threads=2)
    sim.settle()
    sim.step(20)
    args = sweep_args(sim)
    rest = args[:15] + args[16:]              # _sweep_segments takes no seg_chunks
    ch = sim.neighbours.seg_chunks
    one = _us(lambda n: _rows(n, 0, ch[0], ch[1], rest), repeats)
    two = _us(lambda n: _rows(n, 1, ch[1], ch[2], rest), repeats)
    turn = _us(lambda n: _in_turn(n, ch, rest), repeats)
    par = _us(lambda n: _parallel(n, args), repeats)
    return (f"{preset} N = {sim.scene.n_particles}: chunk 0 {one:.1f} us, chunk 1 {two:.1f} us, "
            f"in turn {turn:.1f} us, parallel {par:.1f} us")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", nargs="+", default=["table_2_3", "table_3_1"])
    ap.add_argument("--repeats", type=int, default=3000)
    a = ap.parse_args(argv)
    numba.set_num_threads(min(2, numba.config.NUMBA_NUM_THREADS))
    for preset in a.preset:
        print(profile(preset, a.repeats), flush=True)


if __name__ == "__main__":
    main()
