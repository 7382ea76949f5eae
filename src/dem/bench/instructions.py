"""Instructions per particle-step (issue 28): the engine's cost in a count that
the machine's load does not move.

Timings on a shared machine scatter by 10-50 % between processes (the
scheduler, the other core's cache traffic); valgrind's ``callgrind`` counts
the instructions a process executes, the same for the same binary, input and
environment whatever else runs. :func:`instructions_per_particle_step` runs a
bed from a saved state under callgrind with the instrumentation switched on
only around ``steps`` vibrated steps (``callgrind_control -i on/off``), for
two step counts, and takes the difference: the start-up, the first list build
and the switching cancel out. It answers "did this change add work to the
step?" exactly, not "is it faster" (instructions are not cycles: a cache miss
costs no instruction).
"""
from __future__ import annotations

import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np

from bounceball.validation import check_int

__all__ = ["CHILD", "save_state", "instructions_per_particle_step"]

CHILD = r"""
import os, subprocess, sys
import numpy as np, dem
st = np.load(sys.argv[1])
sim = dem.Simulation.from_state(dem.Scene.preset(sys.argv[2]), st["pos"], st["vel"], st["spin"],
                                st["diam"], threads=int(sys.argv[3]))
sim.step(20)
if len(sys.argv) > 5:
    subprocess.run(["callgrind_control", "-i", "on", str(os.getpid())], check=True,
                   capture_output=True)
sim.step(int(sys.argv[4]))
if len(sys.argv) > 5:
    subprocess.run(["callgrind_control", "-i", "off", str(os.getpid())], check=True,
                   capture_output=True)
"""
"""The counted process: the saved state as a simulation of the preset, 20 steps
to build its lists, then the counted steps (argv: state, preset, threads, steps,
and ``count`` to switch callgrind's instrumentation)."""


def save_state(sim, path) -> pathlib.Path:
    """Write a simulation's positions, velocities, spins and diameters to an
    ``.npz`` file that :func:`instructions_per_particle_step` starts from."""
    from ..simulation import Simulation
    if not isinstance(sim, Simulation):
        raise TypeError(f"sim must be a dem.Simulation, got {type(sim).__name__}")
    path = pathlib.Path(path)
    np.savez(path, pos=sim.positions, vel=sim.velocities, spin=sim.spins, diam=2 * sim.radii)
    return path


def instructions_per_particle_step(src, state, preset: str, n_particles: int, *,
                                   threads: int = 1, steps=(100, 500),
                                   cache_dir=None) -> dict:
    """Instructions per particle-step of the engine in ``src`` (a tree's
    ``src`` folder), from the state file ``state`` (:func:`save_state`) as a
    ``preset`` bed of ``n_particles``: the difference of the counts of two runs of
    ``steps[0]`` and ``steps[1]`` steps under ``valgrind --tool=callgrind``.

    ``cache_dir`` is the numba cache (filled first by a plain run: compiling
    under valgrind takes an hour). Raises ``RuntimeError`` without valgrind.

    Returns
    -------
    dict with ``instructions`` (the two totals), ``steps``,
    ``instructions_per_particle_step``.
    """
    src = pathlib.Path(src)
    if not (src / "dem").is_dir():
        raise ValueError(f"src must be a folder holding the dem package, got {str(src)!r}")
    state = pathlib.Path(state)
    if not state.is_file():
        raise ValueError(f"state must be a file written by save_state, got {str(state)!r}")
    n_particles = check_int("n_particles", n_particles)
    threads = check_int("threads", threads)
    steps = [check_int("steps", s) for s in steps]
    if len(steps) != 2 or steps[1] <= steps[0]:
        raise ValueError(f"steps must be two increasing step counts, got {steps!r}")
    if shutil.which("valgrind") is None or shutil.which("callgrind_control") is None:
        raise RuntimeError("valgrind (callgrind) is not installed: apt-get install valgrind")
    env = dict(os.environ, PYTHONPATH=str(src), DEM_COMPILE_NOTICE="0")
    if cache_dir is not None:
        env["NUMBA_CACHE_DIR"] = str(cache_dir)
    args = [sys.executable, "-c", CHILD, str(state), preset, str(threads)]
    subprocess.run(args + ["1"], env=env, check=True, capture_output=True)   # compile, cache
    totals = []
    for n in steps:
        out = state.with_name(f"{state.stem}.{os.getpid()}.{n}.callgrind")
        subprocess.run(["valgrind", "--tool=callgrind", "--instr-atstart=no",
                        f"--callgrind-out-file={out}"] + args + [str(n), "count"],
                       env=env, check=True, capture_output=True)
        line = [x for x in out.read_text().splitlines() if x.startswith("totals:")]
        out.unlink()
        totals.append(int(line[0].split()[1]))
    return {"instructions": totals, "steps": steps,
            "instructions_per_particle_step":
                (totals[1] - totals[0]) / ((steps[1] - steps[0]) * n_particles)}
