"""Gamma_c of the shallow bed (Table 4.1: 100 frictionless discs, W/d = 25,
h0/d = 4, e = 0.8, periodic, 20 Hz) against the depth h0/d, the friction
mu = mu_pp = mu_pw and the restitution e = e_pp = e_pw, one factor at a time
around the table's bed, through :class:`dem.studies.ShallowBed` (thesis ch. 4.3:
"The critical transition occurs for higher Gamma when h0/d and mu increase and
when e decreases"; fig 4.3 shows the experiments' counterpart). A reduced
sweep: Gamma 1.0-2.6 in steps of 0.2, 3 seeds, 50 cycles of which 25 are the
transient (1.25 s + 1.25 s; the thesis: 5 s + 5 s), h0/d in {2, 4, 6}, mu in
{0, 0.5}, e in {0.6, 0.8, 0.95} (e = 0.95 and Gamma 1.0-1.2 added on
2026-12-24: e = 0.95's Gamma_c lies near the old grid's lowest 1.4). Writes ``fig_dem_shallow_trends.png`` and
``data/shallow_trends.json``; the runs are kept in ``data/shallow_trends/``
(committed: a rerun reads them back; from nothing about 25 minutes on one busy
core)."""
from __future__ import annotations

import argparse
import json

import matplotlib.pyplot as plt
import numpy as np

import dem
from _common import HERE, save

GAMMAS = np.round(np.arange(1.0, 2.61, 0.2), 2)
DEPTHS = (2.0, 4.0, 6.0)
FRICTION = (0.0, 0.5)
RESTITUTION = (0.6, 0.8, 0.95)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--cycles", type=float, default=50,
                    help="1.25 s + 1.25 s at 20 Hz (thesis: 5 s + 5 s, 200 and 100)")
    ap.add_argument("--transient", type=float, default=25)
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--estimate", action="store_true", help="print the cost and stop")
    a = ap.parse_args()
    study = dem.studies.ShallowBed(dem.Scene.preset("table_4_1"), gammas=GAMMAS,
                                   seeds=range(a.seeds), cycles=a.cycles,
                                   transient=a.transient, temperature_gammas=(),
                                   dilations=(), depths=DEPTHS, friction=FRICTION,
                                   restitution=RESTITUTION)
    print(study.estimate(workers=a.workers))
    if a.estimate:
        return
    result = study.run(HERE / "data" / "shallow_trends", workers=a.workers, threads=1)
    fig, axes = plt.subplots(1, 3, figsize=(11.0, 3.8), constrained_layout=True)
    for ax, factor in zip(axes, ("depth", "friction", "restitution"), strict=True):
        dem.plot.plot_gamma_c_trends(result, ax, factor=factor)
    save(fig, "fig_dem_shallow_trends.png")
    plt.close("all")
    summary = result.summary()
    (HERE / "data" / "shallow_trends.json").write_text(json.dumps(summary, indent=2,
                                                                  default=float))
    print(json.dumps(summary["gamma_c_trends"], indent=1, default=float))


if __name__ == "__main__":
    main()
