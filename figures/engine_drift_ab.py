"""Trajectory drift of this tree's engine against another commit's (issue 28
part B: a change meant to alter the bits, not the physics, shows how far the
trajectories part over a short run).

Each engine runs in its own process (``PYTHONPATH`` set to its ``src``; the
other commit checked out into a temporary git worktree) from the same scene:
the preset's initial grid (or, with ``--settle-time``, each engine's own
short settle, as ``tests/trajectory_hashes.py``) and vibrated steps on one
thread, saving positions and velocities after
``--checkpoints`` steps. The drift is the largest and rms position
difference in mean diameters and the rms velocity difference relative to the
rms speed, at each checkpoint: rounding-level at first, growing with the
bed's chaos (a particle diameter within 1-2 cycles, see
``dem._engine.integrate``).

    python figures/engine_drift_ab.py --commit b0addf6 --name engine_drift_issue28b.json
"""
from __future__ import annotations

import argparse
import json
import pathlib
import shutil
import subprocess
import tempfile

import _common
from dem.bench.drift import drift_rows, engine_states

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent

def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--commit", required=True, help="the other engine's commit")
    ap.add_argument("--presets", default="table_2_3,table_3_1")
    ap.add_argument("--settle-time", type=float, default=0.0,
                    help="settle first (each engine its own) [s]; 0: from the preset's "
                         "initial grid, the same state in both")
    ap.add_argument("--checkpoints", default="1,10,100,1000,3000,10000,19600",
                    help="vibrated steps (after the settle, if any) at which to compare")
    ap.add_argument("--out", default=str(HERE / "out"))
    ap.add_argument("--name", default="engine_drift_ab.json")
    a = ap.parse_args(argv)
    marks = sorted({int(x) for x in a.checkpoints.split(",")})
    if not marks or marks[0] < 1:
        raise SystemExit("--checkpoints must be positive step counts")
    head, sha = _common.other_commit(ROOT, a.commit)
    tmp = pathlib.Path(tempfile.mkdtemp(prefix="dem_drift_"))
    res = {"A": head, "B": sha, "settle_time": a.settle_time, "threads": 1, "presets": {}}
    try:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-f",
                        str(tmp / "B"), sha], check=True, capture_output=True)
        for preset in a.presets.split(","):
            ra = engine_states(ROOT / "src", preset, a.settle_time, marks, tmp / "a.npz")
            rb = engine_states(tmp / "B" / "src", preset, a.settle_time, marks, tmp / "b.npz")
            rows = drift_rows(ra, rb, marks)
            for row in rows:
                print(preset, row, flush=True)
            res["presets"][preset] = rows
    finally:
        subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(tmp / "B")],
                       capture_output=True)
        shutil.rmtree(tmp, ignore_errors=True)
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / a.name).write_text(json.dumps(res, indent=1) + "\n")


if __name__ == "__main__":
    main()
