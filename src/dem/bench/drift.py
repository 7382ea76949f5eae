"""How far two engines' trajectories part from the same state (issue 28 part
B: a change meant to alter the bits, not the physics; ``figures/engine_drift_ab.py``).

Each engine runs in its own Python process with ``PYTHONPATH`` at its
``src`` (:data:`DRIFT_CHILD`): the preset's initial grid (or each engine's own
short settle) and vibrated steps on one thread, positions and velocities
saved at the marks; :func:`drift_rows` compares them: rounding-level at
first, growing with the number of steps as a granular bed is chaotic."""
from __future__ import annotations

import os
import subprocess
import sys
import tempfile

import numpy as np

__all__ = ["DRIFT_CHILD", "engine_states", "drift_rows"]

DRIFT_CHILD = r"""
import sys, numpy as np, numba
numba.set_num_threads(1)
import dem
preset, settle, out = sys.argv[1], float(sys.argv[2]), sys.argv[3]
marks = [int(x) for x in sys.argv[4].split(",")]
sim = dem.Simulation(dem.Scene.preset(preset, settle_time=max(settle, 0.01)), threads=1)
if settle > 0:
    sim.settle()
done = 0
arrays = {"d": np.array(2.0 * sim.particles.radius.mean())}
for m in marks:
    sim.step(m - done)
    done = m
    arrays[f"pos_{m}"] = np.array(sim.positions)      # copies: the properties are views
    arrays[f"vel_{m}"] = np.array(sim.velocities)
np.savez(out, **arrays)
"""


def engine_states(src, preset: str, settle_time: float, marks, out) -> dict:
    """Run the engine whose package is in the folder ``src`` on ``preset``
    (settled ``settle_time`` s first if > 0) and return ``{"d": mean
    diameter, "pos_<m>", "vel_<m>"}`` at every mark ``m`` (steps), saved to
    ``out`` (.npz)."""
    env = dict(os.environ, PYTHONPATH=str(src), NUMBA_NUM_THREADS="1")
    r = subprocess.run([sys.executable, "-c", DRIFT_CHILD, preset, str(settle_time), str(out),
                        ",".join(map(str, marks))], capture_output=True, text=True, env=env,
                       cwd=tempfile.gettempdir())
    if r.returncode != 0:
        raise RuntimeError(f"engine at {src} failed:\n{r.stderr[-2000:]}")
    with np.load(out) as z:
        return {k: z[k] for k in z.files}


def drift_rows(a: dict, b: dict, marks) -> list[dict]:
    """At each mark: the largest and rms position difference of ``a`` from
    ``b`` in mean diameters (``a["d"]``), the rms velocity difference over
    ``b``'s rms speed, and whether the positions are bitwise identical."""
    d = float(a["d"])
    rows = []
    for m in marks:
        dp = np.hypot(*(a[f"pos_{m}"] - b[f"pos_{m}"]).T) / d
        dv = a[f"vel_{m}"] - b[f"vel_{m}"]
        v_rms = float(np.sqrt((b[f"vel_{m}"] ** 2).sum(axis=1).mean()))
        rows.append({"steps": int(m), "max_dpos_d": float(dp.max()),
                     "rms_dpos_d": float(np.sqrt((dp ** 2).mean())),
                     "rms_dvel_rel": float(np.sqrt((dv ** 2).sum(axis=1).mean())) / v_rms
                     if v_rms > 0 else 0.0,
                     "identical": bool(np.array_equal(a[f"pos_{m}"], b[f"pos_{m}"]))})
    return rows
