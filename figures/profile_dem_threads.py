"""Where a 2-thread step of a small bed loses time (issue 8), from compiled
loops on a settled bed at rest (no list rebuilds), one JSON line per bed
(:func:`dem.bench.profile.two_chunk_profile`):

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

import numba

import _common
import dem
from dem.bench.profile import two_chunk_profile


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--preset", nargs="+", default=["table_2_3", "table_3_1"])
    ap.add_argument("--repeats", type=int, default=3000)
    a = ap.parse_args(argv)
    rows = []
    for preset in a.preset:
        rows.append(two_chunk_profile(dem.Scene.preset(preset), repeats=a.repeats))
        print(json.dumps({k: (round(v, 2) if isinstance(v, float) else v)
                          for k, v in rows[-1].items()}), flush=True)
    out = _common.output_dir() / "profile_dem_threads.json"
    out.write_text(json.dumps({"rows": rows, "threading_layer": numba.threading_layer(),
                               "cpus": numba.config.NUMBA_NUM_THREADS}, indent=1) + "\n")
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
