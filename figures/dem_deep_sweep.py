"""Deep-bed flight-time sweeps (Table 3.1 scene): Gamma from 1.2 to 7 in
steps of 0.2 at h0/d = 10, 20, 40, three seeds each, against the inelastic
ball of bounceball. Results go to ``figures/data/deep_h<h0>.parquet``
(resumable: an interrupted run continues where it stopped).

The container is narrowed from the thesis's W/d = 100 to W/d = 40 (set
``--width``) to fit the run into about 40 minutes on two cores.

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
    path = HERE / "data" / f"deep_h{h0}.parquet"
    t = time.perf_counter()
    out = dem.compare(scene, GAMMAS, seeds=seeds, cycles=cycles, transient_cycles=transient,
                      path=path)
    out.to_csv(HERE / "data" / f"deep_h{h0}_summary.csv", index=False)
    print(f"h0/d = {h0}: {time.perf_counter() - t:.0f} s")
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--depths", type=int, nargs="+", default=[20, 10, 40])
    ap.add_argument("--width", type=int, default=40)
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--cycles", type=float, default=20)
    ap.add_argument("--transient", type=float, default=6)
    a = ap.parse_args()
    for h0 in a.depths:
        sweep_depth(h0, a.width, list(range(a.seeds)), a.cycles, a.transient)


if __name__ == "__main__":
    main()
