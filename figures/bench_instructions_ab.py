"""Instructions per particle-step of this tree's engine against another commit's
(issue 28): valgrind's callgrind counts, which the machine's load does not move
(:func:`dem.bench.instructions.instructions_per_particle_step`), from one
settled bed. Needs valgrind; a few minutes per engine.

    python figures/bench_instructions_ab.py --commit b32501b [--preset table_2_3] [--threads 1]

Writes ``figures/out/<name>`` (default ``bench_instructions_ab.json``).
"""
import argparse
import json
import pathlib
import subprocess
import tempfile

import dem
from dem.bench.engine import settled
from dem.bench.instructions import instructions_per_particle_step, save_state

HERE = pathlib.Path(__file__).resolve().parent


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--commit", required=True)
    ap.add_argument("--preset", default="table_2_3")
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--out", default=str(HERE / "out"))
    ap.add_argument("--name", default="bench_instructions_ab.json")
    a = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        sim = settled(dem.Scene.preset(a.preset))
        sim.step(2000)
        state = save_state(sim, tmp / "state.npz")
        subprocess.run(["git", "worktree", "add", "--detach", str(tmp / "b"), a.commit],
                       cwd=HERE.parent, check=True, capture_output=True)
        try:
            res = {name: instructions_per_particle_step(
                       src, state, a.preset, sim.scene.n_particles, threads=a.threads,
                       cache_dir=tmp / f"cache_{name}")
                   for name, src in (("A", HERE.parent / "src"), ("B", tmp / "b" / "src"))}
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(tmp / "b")],
                           cwd=HERE.parent, check=False)
    res.update(commit_B=a.commit, preset=a.preset, threads=a.threads,
               ratio_A_over_B=res["A"]["instructions_per_particle_step"]
               / res["B"]["instructions_per_particle_step"])
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / a.name).write_text(json.dumps(res, indent=1) + "\n")
    print(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
