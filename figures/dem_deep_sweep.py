"""Deep-bed flight-time sweeps (Table 3.1 scene): Gamma from 1.2 to 7 in
steps of 0.2 at h0/d = 10, 20, 40, three seeds each, against the inelastic
ball of bounceball. Results go to ``figures/data/deep_h<h0>.parquet``
(resumable: an interrupted run continues where it stopped).

The phase map uses a container narrowed from the thesis's W/d = 100 to
W/d = 40 (about 30 minutes on two cores for the three depths); h0/d = 20 is
also run at the full W/d = 100 (2000 particles, about 20 minutes), the
fig 7.4 overlay's main curve. Files: ``deep_h<h0>.parquet`` at W/d = 40,
``deep_h<h0>_w<W/d>.parquet`` otherwise.

Run: ``make figures-dem`` (all DEM figures) or
``python figures/dem_deep_sweep.py [--depths 20] [--width 40]``.
"""
from __future__ import annotations

import argparse
import pathlib
import time

import numpy as np

import dem

HERE = pathlib.Path(__file__).resolve().parent
GAMMAS = np.round(np.arange(1.2, 7.01, 0.2), 2)


def sweep_depth(h0: int, width_d: int, seeds, cycles: float, transient: float):
    d = 1e-3
    scene = dem.Scene.preset("table_3_1", n_particles=int(h0 * width_d), width=width_d * d)
    stem = f"deep_h{h0}" + ("" if width_d == 40 else f"_w{width_d}")
    path = HERE / "data" / f"{stem}.parquet"
    t = time.perf_counter()
    out = dem.compare(scene, GAMMAS, seeds=seeds, cycles=cycles, transient_cycles=transient,
                      path=path)
    out.summary.to_csv(HERE / "data" / f"{stem}_summary.csv", index=False)
    print(f"h0/d = {h0}, W/d = {width_d}: {time.perf_counter() - t:.0f} s")
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--depths", type=int, nargs="+", default=[20, 10, 40])
    ap.add_argument("--width", type=int, nargs="+", default=[40],
                    help="W/d values (each depth is run at each)")
    ap.add_argument("--full-width", action="store_true",
                    help="also run h0/d = 20 at the thesis's W/d = 100")
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--cycles", type=float, default=20)
    ap.add_argument("--transient", type=float, default=6)
    a = ap.parse_args()
    runs = [(h0, w) for w in a.width for h0 in a.depths]
    if a.full_width and (20, 100) not in runs:
        runs.append((20, 100))
    for h0, w in runs:
        sweep_depth(h0, w, list(range(a.seeds)), a.cycles, a.transient)


if __name__ == "__main__":
    main()
