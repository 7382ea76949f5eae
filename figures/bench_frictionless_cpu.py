"""The frictionless path (the kernels skip the spins, torques and tangential
springs: issue 28 made it a run-time branch, a ``(T, 0)`` torque buffer, in
place of the ``friction=None`` specialisation) against the full kernel on the
same frictionless Table 6.1 bed (mu = 0, so the same physics), in CPU time of
one thread, interleaved repetitions (robust on a shared machine). Writes
``out/bench_frictionless_cpu.json`` (``--name``). Run:
``python figures/bench_frictionless_cpu.py [--preset table_7_1]``.
"""
from __future__ import annotations

import argparse
import json
import time

import numba
import numpy as np

import dem
from dem._engine.state import Friction
from _common import HERE


def main(steps: int = 300, repeats: int = 6, preset: str = "table_6_1",
         name: str = "bench_frictionless_cpu.json") -> dict:
    numba.set_num_threads(1)
    sc = dem.Scene.preset(preset, settle_time=0.05)
    base = dem.Simulation(sc, threads=1)
    base.settle()
    sims = {}
    for label in ("frictionless_kernel", "full_kernel"):
        s = dem.Simulation.from_state(sc, base.positions, base.velocities, base.spins,
                                      2 * base.radii, threads=1)
        if label == "full_kernel":
            s.friction = Friction(np.zeros((1, sc.n_particles)))
        s.step(10)
        sims[label] = s
    cpu = {k: [] for k in sims}
    for _ in range(repeats):
        for label, s in sims.items():
            t = time.process_time()
            s.step(steps)
            cpu[label].append(time.process_time() - t)
    med = {k: float(np.median(v)) for k, v in cpu.items()}
    out = {"preset": preset, "n_particles": sc.n_particles, "steps": steps,
           "repeats": repeats, "median_cpu_seconds": med,
           "speedup_frictionless": med["full_kernel"] / med["frictionless_kernel"]}
    folder = HERE / "out"
    folder.mkdir(exist_ok=True)
    (folder / name).write_text(json.dumps(out, indent=1))
    print(json.dumps(out, indent=1))
    return out


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", default="table_6_1")
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=6)
    ap.add_argument("--name", default="bench_frictionless_cpu.json")
    a = ap.parse_args()
    main(a.steps, a.repeats, a.preset, a.name)
