"""Trajectory hashes of the engine's reference scenes (the refactor check).

A refactor of :mod:`dem` must keep these bitwise identical; a change meant to
alter physics says so in its commit and rewrites the reference with
``--write``. Scenes: Table 2.3 (leap-frog and Verlet), Table 4.1, and the
frictionless periodic Table 6.1 and horizontally driven Table 5.1 beds, each
settled briefly and run for two drive cycles. The reference holds each scene
with one force chunk (``threads=1``, the serial engine) and, as
``name@threads=T``, with 2 and 3 chunks (results depend on the chunk count at
the last bit, never on the OS threads that run them).

    python tests/trajectory_hashes.py            # print and compare with tests/data
    python tests/trajectory_hashes.py --write    # rewrite the reference
    python tests/trajectory_hashes.py --default-threads   # threads=None, numba's OS threads

``--default-threads`` runs every scene as a user would (``Simulation(threads=None)``
on all of numba's threads, the load fallback on) and compares it with the
reference of the chunk count the default picks (one chunk for these beds,
which are all below ``dem.simulation.THREADS_PAY_FROM``).
"""
from __future__ import annotations

import argparse
import hashlib
import json
import pathlib
import sys

import numpy as np

REFERENCE = pathlib.Path(__file__).with_name("data") / "trajectory_hashes.json"

SCENES = {
    "table_2_3_leapfrog": ("table_2_3", dict(integrator="leapfrog")),
    "table_2_3_verlet": ("table_2_3", dict(integrator="verlet")),
    "table_4_1": ("table_4_1", {}),
    "table_6_1": ("table_6_1", dict(n_particles=600, width=0.04, gamma=2.5, frequency=20.0)),
    "table_5_1": ("table_5_1", dict(n_particles=500)),
}


CHUNKS = (1, 2, 3)


def key(name: str, threads: int) -> str:
    return name if threads == 1 else f"{name}@threads={threads}"


def trajectory_hash(name: str, cycles: float = 2.0, threads: int | None = 1) -> str:
    import dem
    preset, over = SCENES[name]
    scene = dem.Scene.preset(preset, settle_time=0.05, **over)
    sim = dem.Simulation(scene, samples_per_cycle=10, threads=threads)
    res = sim.run(cycles, progress=False)
    h = hashlib.sha256()
    for arr in (sim.pos, sim.vel, sim.omega):
        h.update(np.ascontiguousarray(arr).tobytes())
    # the probe columns of the reference engine (later columns add information, not physics)
    cols = [c for c in res.probes.columns if not c.endswith(("_contacts", "_collisions"))]
    h.update(np.ascontiguousarray(res.probes[cols].to_numpy(dtype=float)).tobytes())
    return h.hexdigest()[:16]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--write", action="store_true", help="rewrite the reference file")
    ap.add_argument("--os-threads", type=int, default=1, help="numba OS threads (default 1)")
    ap.add_argument("--default-threads", action="store_true",
                    help="threads=None on numba's default OS threads, against the reference "
                         "of the chunk count the default picks")
    args = ap.parse_args(argv)
    import numba
    if args.default_threads:
        import dem
        ref = json.loads(REFERENCE.read_text())
        bad = 0
        for name in SCENES:
            preset, over = SCENES[name]
            chunks = dem.simulation.default_threads(dem.Scene.preset(preset, **over).n_particles)
            hx = trajectory_hash(name, threads=None)
            mark = "same" if ref.get(key(name, chunks)) == hx else "DIFFERENT"
            bad += mark != "same"
            print(f"{name:32s} {hx}  {mark} (default: {chunks} chunk(s), "
                  f"{numba.get_num_threads()} OS threads)")
        return 1 if bad else 0
    numba.set_num_threads(args.os_threads)
    got = {key(name, t): trajectory_hash(name, threads=t) for t in CHUNKS for name in SCENES}
    ref = json.loads(REFERENCE.read_text()) if REFERENCE.exists() else {}
    bad = 0
    for name, hx in got.items():
        mark = "same" if ref.get(name) == hx else ("NEW" if name not in ref else "DIFFERENT")
        bad += mark == "DIFFERENT"
        print(f"{name:32s} {hx}  {mark}")
    if args.write:
        got["_numba"] = numba.__version__
        REFERENCE.write_text(json.dumps(got, indent=1) + "\n")
        print(f"wrote {REFERENCE}")
        return 0
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
