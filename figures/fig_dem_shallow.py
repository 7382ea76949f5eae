"""Shallow bed (Table 4.1: 100 frictionless discs, W/d = 25, h0/d = 4, e = 0.8,
periodic, 20 Hz) through :class:`dem.studies.ShallowBed`: expansion vs Gamma
(fig 4.8) with the sudden expansion located, granular temperature vs time at
Gamma = 1.7 and 1.8 (fig 4.9), and the drop-test effective restitution against
the e that the map infers from the measured critical Gamma (ch. 4.4), as a
function of how dilated the bed is when dropped, beside the dilation the
vibrated bed has at impact. Writes ``fig_dem_4_8.png``, ``fig_dem_4_9.png``,
``fig_dem_effective_restitution.png`` and ``data/shallow.json``; the runs are
kept in ``data/shallow/`` (the expansion sweep is committed, so a rerun only
redoes the temperature runs and drop tests: about a minute; from nothing about
15 minutes on two cores with the thesis's 5 s transient + 5 s average)."""
from __future__ import annotations

import argparse
import json

import matplotlib.pyplot as plt
import numpy as np

import dem
from _common import HERE, save

GAMMAS = np.round(np.concatenate([np.arange(1.0, 3.01, 0.1), np.arange(3.5, 6.01, 0.5)]), 2)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--transient", type=float, default=5.0, help="s (thesis: 5)")
    ap.add_argument("--average", type=float, default=5.0, help="s (thesis: 5)")
    ap.add_argument("--estimate", action="store_true", help="print the cost and stop")
    a = ap.parse_args()
    scene = dem.Scene.preset("table_4_1")
    f = scene.frequency
    study = dem.studies.ShallowBed(scene, gammas=GAMMAS, seeds=range(a.seeds),
                                   cycles=(a.transient + a.average) * f,
                                   transient=a.transient * f)
    print(study.estimate())
    if a.estimate:
        return
    result = study.run(HERE / "data" / "shallow")
    fig = dem.plot.plot_expansion(result).figure
    save(fig, "fig_dem_4_8.png")
    fig = dem.plot.plot_temperature(result).figure
    save(fig, "fig_dem_4_9.png")
    fig = dem.plot.plot_drop_test(result).figure
    save(fig, "fig_dem_effective_restitution.png")
    plt.close("all")
    summary = result.summary()
    (HERE / "data" / "shallow.json").write_text(json.dumps(summary, indent=2, default=float))
    print(json.dumps({k: v for k, v in summary.items() if k != "expansion"}, indent=1,
                     default=float))


if __name__ == "__main__":
    main()
