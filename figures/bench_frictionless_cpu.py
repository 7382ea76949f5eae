"""The frictionless specialisation (``friction=None``: no spins, torques or
tangential springs compiled in) against the full kernel on the same
frictionless Table 6.1 bed (mu = 0, so the same physics), in CPU time of one
thread, interleaved repetitions (robust on a shared machine). Writes
``out/bench_frictionless_cpu.json``. Run: ``python figures/bench_frictionless_cpu.py``.
"""
from __future__ import annotations

import json
import time

import numba
import numpy as np

import dem
from dem._engine.state import Friction
from _common import HERE


def main(steps: int = 300, repeats: int = 6) -> dict:
    numba.set_num_threads(1)
    sc = dem.Scene.preset("table_6_1", settle_time=0.05)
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
    out = {"preset": "table_6_1", "n_particles": sc.n_particles, "steps": steps,
           "repeats": repeats, "median_cpu_seconds": med,
           "speedup_frictionless": med["full_kernel"] / med["frictionless_kernel"]}
    folder = HERE / "out"
    folder.mkdir(exist_ok=True)
    (folder / "bench_frictionless_cpu.json").write_text(json.dumps(out, indent=1))
    print(json.dumps(out, indent=1))
    return out


if __name__ == "__main__":
    main()
