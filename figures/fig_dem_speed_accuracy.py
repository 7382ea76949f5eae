"""DEM speed against accuracy: error against cost for the time step (tau/5 ...
tau/100 of the contact duration), the stiffness (allowed overlap 0.1 % ... 5 %)
and the integrator (leap-frog vs velocity Verlet), measured on (a) the
restitution of a head-on pair (e = 0.8) and (b) the flight time of a deep bed
at Gamma = 2 against the map's inelastic ball; each setting is also run at
Gamma = 4.2 to see whether it still finds the period doubling (c). Failures are
marked: refused time step, runaway overlaps (> 3 % of a radius), wrong period.
Also the map and the DEM answering the same question (flight time at Gamma = 2),
with their costs. Writes ``fig_dem_speed_accuracy.png`` and
``data/speed_accuracy.csv``."""
from __future__ import annotations

import time

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

import bounceball as bb
import dem
from _common import HERE, head_on_pair, save

DEEP = dict(n_particles=800, width=40e-3)


def pair_error(e, frac_of_tau, overlap, integrator):
    """Head-on pair at the reference velocity: relative restitution error and
    wall time per collision."""
    dt = dem.contact_parameters(e, overlap=overlap).duration / frac_of_tau
    e_meas, _, sec = head_on_pair(e, overlap=overlap, dt=dt, integrator=integrator)
    return e_meas / e - 1, sec


def bed_flight(frac_of_tau, overlap, integrator, gamma):
    c = dem.contact_parameters(0.8, overlap=overlap)
    dt = c.duration / frac_of_tau
    sc = dem.Scene.preset("table_3_1", gamma=gamma, overlap=overlap, dt=dt, dt_policy="raise",
                          integrator=integrator, **DEEP)
    return dem.measure_flights(sc, cycles=14, transient_cycles=5)


def run():
    settings = ([("dt", f, 0.01, "leapfrog") for f in (5, 10, 14, 20, 50, 100)]
                + [("dt", f, 0.01, "verlet") for f in (5, 10, 14, 20, 50)]
                + [("overlap", 14, o, "leapfrog") for o in (0.001, 0.005, 0.02, 0.05)])
    map_ft = bb.flight_times(2.0, 0.0).flight_times[0]
    rows = []
    for what, frac, ov, integ in settings:
        row = {"varied": what, "steps_per_contact": frac, "overlap": ov, "integrator": integ}
        err, sec = pair_error(0.8, frac, ov, integ)
        row.update(restitution_error=err, pair_seconds=sec)
        try:
            m2 = bed_flight(frac, ov, integ, 2.0)
            m4 = bed_flight(frac, ov, integ, 4.2)
            row.update(status="ok", bed_flight=m2["flight_times"][0] if m2["kind"] == "period-1"
                       else np.nan, bed_kind=m2["kind"], bed_seconds=m2["seconds"],
                       kind_at_4_2=m4["kind"])
            if m4["kind"] != "period-2":
                row["status"] = "wrong bifurcation"
        except ValueError as exc:
            row.update(status="refused: " + str(exc).split(",")[0][:60], bed_flight=np.nan,
                       bed_seconds=np.nan, bed_kind="", kind_at_4_2="")
        except dem.SimulationError as exc:
            row.update(status="blew up", bed_flight=np.nan, bed_seconds=np.nan, bed_kind="",
                       kind_at_4_2="")
        rows.append(row)
        print(row)
    df = pd.DataFrame(rows)
    df["bed_vs_map"] = df.bed_flight - map_ft
    df.to_csv(HERE / "data" / "speed_accuracy.csv", index=False)
    t = time.perf_counter()
    for _ in range(20):
        bb.flight_times(2.0, 0.0)
    map_sec = (time.perf_counter() - t) / 20

    print(df.to_string())
    plot(df, map_ft, map_sec)


def plot(df, map_ft, map_sec):
    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for (what, integ), grp in df.groupby(["varied", "integrator"], sort=False):
        lab = f"{what} ({integ})"
        x = grp.steps_per_contact if what == "dt" else grp.overlap * 100
        if what == "dt":
            ax[0].loglog(x, grp.restitution_error.abs().clip(lower=1e-6), "o-", label=lab)
    ov = df[df.varied == "overlap"]
    ax0b = ax[0].twiny()
    ax0b.semilogx(ov.overlap * 100, ov.restitution_error.abs(), "s--", color="C2",
                  label="overlap (leapfrog, τ/14; top axis)")
    ax0b.set_xlabel("allowed overlap [% of radius] (squares)", fontsize=7)
    ax[0].set_xlabel("steps per contact (cost per collision is proportional)")
    ax[0].set_ylabel("|restitution error| (e = 0.8 pair)")
    ax[0].legend(fontsize=6, loc="lower left")
    ax0b.legend(fontsize=6, loc="upper right")
    for (what, integ), grp in df.groupby(["varied", "integrator"], sort=False):
        okk = grp[grp.bed_flight.notna()]
        ax[1].plot(okk.bed_seconds, okk.bed_vs_map, "o-", label=f"{what} ({integ})")
        for _, r in okk.iterrows():
            tag = f"τ/{r.steps_per_contact}" if what == "dt" else f"{r.overlap:.1%}"
            bad = r.status != "ok"
            ax[1].annotate(tag + (" ✗" if bad else ""), (r.bed_seconds, r.bed_vs_map), fontsize=6,
                           color="C3" if bad else "k", xytext=(3, 2), textcoords="offset points")
    ax[1].axhline(0, color="k", lw=0.6)
    ax[1].set_xlabel("wall time of a 14-cycle deep-bed run (N = 800) [s]")
    ax[1].set_ylabel("DEM flight time - map (e = 0) at Γ = 2 [T]")
    refused = ", ".join(f"τ/{r.steps_per_contact} {r.integrator}" for _, r in df.iterrows()
                        if str(r.status).startswith("refused"))
    ax[1].set_title(f"map answers {map_ft:.3f} T in {map_sec * 1e3:.1f} ms. ✗: Γ = 4.2 run not "
                    f"classified period-2 (1 seed, 14 cycles).\nRefused (unstable dt): {refused}",
                    fontsize=7)
    ax[1].legend(fontsize=6)
    fig.tight_layout()
    save(fig, "fig_dem_speed_accuracy.png")


def main():
    import sys
    if "--plot-only" in sys.argv:
        df = pd.read_csv(HERE / "data" / "speed_accuracy.csv")
        t = time.perf_counter()
        for _ in range(20):
            bb.flight_times(2.0, 0.0)
        plot(df, bb.flight_times(2.0, 0.0).flight_times[0], (time.perf_counter() - t) / 20)
        return
    run()




if __name__ == "__main__":
    main()
