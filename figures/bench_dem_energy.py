"""DEM energy conservation with e = 1, mu = 0 (issue 3: drift < 1e-3 over
1e5 default steps), the numbers quoted in the README.

* One collision (head-on pair, and a disc on the floor) at 20 entry timings
  within a step: mean and rms of the relative energy error.
* A closed box of discs (40 monodisperse, 120 polydisperse; leap-frog and
  Verlet): the largest relative energy change over 1e5 steps at the default
  dt (about 14 steps per contact), and at dt/2 and dt/4 with the same
  simulated time. Energy is sampled only when no pair or wall is within two
  steps of travel, so it is all kinetic.

Writes ``bench_dem_energy.json`` and ``bench_dem_energy.png`` (about 20 s;
``--plot-only`` redraws the figure from the JSON) into ``figures/``, the
committed reference (``make bench-energy``); ``make figures`` runs it with
``--out figures/out`` (git-ignored).
"""
from __future__ import annotations

import argparse
import json

import matplotlib.pyplot as plt

from _common import output_dir, save, set_output_dir
from dem.bench.energy import R, collisions, gas_drift

CASES = [(40, 2 * R, "leapfrog"), (40, 2 * R, "verlet"), (120, 1.6 * R, "leapfrog")]


def plot(result: dict) -> None:
    """The gas drift against dt, with the single-collision errors as a note
    (the title carries no numbers; they are in the JSON the README quotes)."""
    from matplotlib.ticker import FixedLocator, NullLocator, ScalarFormatter
    fig, ax = plt.subplots(figsize=(5.8, 3.9), layout="constrained")
    for n, dmin, integ in CASES:
        rows = [g for g in result["gas"] if g["n_particles"] == n and g["integrator"] == integ]
        ax.loglog([1 / g["dt_fraction"] for g in rows], [g["max_rel_change"] for g in rows], "o-",
                  label=f"{n} discs{' (polydisperse)' if dmin < 2 * R else ''}, {integ}")
    ax.axhline(1e-3, color="C3", ls=":", lw=0.8)
    ax.text(41, 1.15e-3, "issue 3 target at the default dt", fontsize=7, color="C3", ha="right",
            va="bottom")
    ax.set_ylim(top=4e-3)
    ax.xaxis.set_major_locator(FixedLocator([10, 20, 40]))
    ax.xaxis.set_major_formatter(ScalarFormatter())
    ax.xaxis.set_minor_locator(NullLocator())
    ax.set_xlabel("contact duration / dt (default 10, ≈ 14 steps per contact)")
    ax.set_ylabel("largest |E/E0 - 1| over 1e5 default steps")
    c = result["collisions_at_14_steps_per_contact"]
    ax.text(0.98, 0.80, "one collision at 14 steps per contact,\n"
            f"{c['pair']['timings']} entry timings (mean, rms of E/E0 - 1):\n"
            f"pair  {c['pair']['mean']:.1e}, {c['pair']['rms']:.1e}\n"
            f"floor {c['floor']['mean']:.1e}, {c['floor']['rms']:.1e}",
            transform=ax.transAxes, fontsize=7, ha="right", va="top")
    ax.set_title("Energy conservation, e = 1, μ = 0: gas in a closed box", fontsize=9)
    ax.legend(fontsize=7, loc="lower left")
    save(fig, "bench_dem_energy.png")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--plot-only", action="store_true",
                    help="redraw the figure from bench_dem_energy.json")
    ap.add_argument("--out", metavar="FOLDER",
                    help="write (with --plot-only: read) the outputs there instead of "
                         "figures/, the committed reference (make figures: figures/out/)")
    args = ap.parse_args()
    set_output_dir(args.out)
    out = output_dir()
    if args.plot_only:
        plot(json.loads((out / "bench_dem_energy.json").read_text()))
        return
    result = {"collisions_at_14_steps_per_contact": collisions(), "gas": []}
    for n, dmin, integ in CASES:
        for f in (0.1, 0.05, 0.025):
            result["gas"].append(gas_drift(n, dmin, integ, f))
    (out / "bench_dem_energy.json").write_text(json.dumps(result, indent=2))
    print(json.dumps(result["collisions_at_14_steps_per_contact"], indent=1))
    for g in result["gas"]:
        print(g)

    plot(result)

if __name__ == "__main__":
    main()
