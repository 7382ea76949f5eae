"""Per-chunk cost of the force sweep (issue 8): each chunk of a 2-chunk split
alone, both one after the other, and both in parallel, each timed from a
compiled loop (no Python dispatch in the timing), forces only at a fixed
settled state (dt = 0; each chunk's segments of rows, reach bound 0). If the
parallel time is near one chunk's, the chunks scale;
the gap between the two is what a parallel sweep costs beyond its slowest
chunk (start-up, waiting, traffic between the cores).

    python figures/profile_dem_chunks.py [--preset table_3_1] [--repeats 3000]

Prints one line per preset (microseconds per sweep,
:func:`dem.bench.profile.chunk_times`); needs an idle machine.
"""
from __future__ import annotations

import argparse

import dem
from dem.bench.profile import chunk_times


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", nargs="+", default=["table_2_3", "table_3_1"])
    ap.add_argument("--repeats", type=int, default=3000)
    a = ap.parse_args(argv)
    for preset in a.preset:
        r = chunk_times(dem.Scene.preset(preset), repeats=a.repeats)
        print(f"{preset} N = {r['n_particles']}: chunk 0 {r['chunk0_us']:.1f} us, chunk 1 "
              f"{r['chunk1_us']:.1f} us, in turn {r['in_turn_us']:.1f} us, parallel "
              f"{r['parallel_us']:.1f} us", flush=True)


if __name__ == "__main__":
    main()
