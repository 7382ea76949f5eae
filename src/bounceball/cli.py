"""Command line of the bouncing-ball map: ``python -m bounceball <command>``
(or ``bounceball ...``). Everything is dimensionless: Gamma = a w^2/g,
phases in radians, flight times in drive periods T.

Commands
--------
diagram      bifurcation diagram over Gamma (PNG and/or CSV)
thresholds   Gamma_m and Gamma'_m (4.12)-(4.13) for a restitution
attractors   the attractors reached from random starts, with their shares
basins       basin map of the coexisting attractors over the take-off state
trajectory   ball and plate heights over a few cycles
hopper       vibrated-hopper discharge D/D0 against Gamma (8.5)-(8.6)

Exit codes: 0 success, 2 bad input (one line on stderr naming the option), 1 a
failed write (e.g. a full disk), 130 interrupted.
"""
from __future__ import annotations

import argparse
import sys

from .validation import GAMMA_MAX, MAX_FLIGHTS
from .clitools import (Command, UsageError, arg, build_parser as _build, check_output,
                       count as _count, doc as _doc, gammas as _gammas, number as _number,
                       number_list as _list, run_main, use_agg as _plt)

__all__ = ["main", "build_parser"]

PROG = "bounceball"


def _image(path: str | None, what: str = "--output"):
    return None if path is None else check_output(path, (".png", ".pdf", ".svg"), what)


def _table(path: str | None, what: str = "--csv"):
    return None if path is None else check_output(path, (".csv",), what)


def _save(ax, out):
    from .plot import save_figure
    save_figure(ax.figure, out)
    _plt().close(ax.figure)
    print(f"{PROG}: wrote {out}", file=sys.stderr)


# ---------------------------------------------------------------- commands
def cmd_diagram(args) -> int:
    out, csv = _image(args.output), _table(args.csv)
    if out is None and csv is None:
        raise UsageError("give -o/--output IMAGE and/or --csv TABLE")
    from .bifurcation import bifurcation_diagram
    phase0, velocity0, start = 0.0, None, "rest"
    if args.start == "fixed-point":
        from .fixed_points import fixed_points, thresholds
        g0 = float(min(args.gamma))
        fp = fixed_points(g0, args.restitution)
        fp = fp[fp["stable"] & fp["physical"]]
        if fp.empty:
            g1, g1p = thresholds(args.restitution)
            raise UsageError(f"--start fixed-point: the first Gamma {g0:g} has no stable "
                             f"period-1 fixed point (it needs Gamma_1 = {g1:.4g} <= Gamma "
                             f"<= Gamma'_1 = {g1p:.4g} for e = {args.restitution:g})")
        phase0, velocity0 = float(fp["phase"].iloc[0]), float(fp["velocity"].iloc[0])
        start = f"the period-1 fixed point at Γ = {g0:g}"
    d = bifurcation_diagram(args.gamma, args.restitution, args.quantity, mode=args.mode,
                            n_transient=args.transient, n_record=args.record,
                            phase0=phase0, velocity0=velocity0, n_starts=args.starts,
                            seed=args.seed, min_flight_time=args.min_flight_time)
    if d.empty:
        raise UsageError(f"--min-flight-time {args.min_flight_time:g} leaves out every recorded "
                         f"flight: nothing to write")
    if csv is not None:
        d.to_csv(csv, index=False)
        print(f"{PROG}: wrote {csv} ({len(d)} rows)", file=sys.stderr)
    if out is not None:
        _plt()
        from .plot import plot_bifurcation
        hue = {"continuation": "sweep", "multistart": "start"}.get(args.mode)
        ax = plot_bifurcation(d, thresholds=None if args.no_thresholds else "auto", hue=hue)
        ax.figure.set_size_inches(7.5, 4.0)
        how = {"restart": "each Γ from", "continuation": "continued up and down from",
               "multistart": f"each Γ from {args.starts} starts, the first"}[args.mode]
        ax.set_title(f"{args.quantity.replace('_', ' ')} on the attractor: {how} {start}, "
                     f"e = {args.restitution:g}", fontsize=9)
        _save(ax, out)
    return 0


def cmd_thresholds(args) -> int:
    from .fixed_points import thresholds
    print("m,gamma_m,gamma_prime_m")
    for m in range(1, args.m + 1):
        g, gp = thresholds(args.restitution, m)
        print(f"{m},{g!r},{gp!r}")
    return 0


def cmd_attractors(args) -> int:
    from .attractor import attractors
    df = attractors(args.gamma, args.restitution, args.starts, seed=args.seed)
    n = df["n_starts"].sum()
    df["share_err"] = (df["share"] * (1 - df["share"]) / n) ** 0.5
    df["flight_times"] = [" ".join(f"{float(x):.6g}" for x in ft) for ft in df["flight_times"]]
    df.to_csv(sys.stdout, index=False)
    return 0


def cmd_basins(args) -> int:
    out, csv = _image(args.output), _table(args.csv)
    from .plot import basin_map, plot_basins
    b = basin_map(args.gamma, args.restitution, args.n_phase, args.n_velocity, seed=args.seed)
    table = b.attractors.copy()
    table["flight_times"] = [" ".join(f"{x:.6g}" for x in ft) for ft in table["flight_times"]]
    table.to_csv(sys.stdout, index=False)
    if csv is not None:
        b.to_frame().to_csv(csv, index=False)
    if out is not None:
        _plt()
        ax = plot_basins(b)
        ax.set_title(f"Basins of the attractors, Γ = {args.gamma:g}, e = {args.restitution:g}",
                     fontsize=9)
        _save(ax, out)
    return 0


def cmd_trajectory(args) -> int:
    out = _image(args.output)
    if out is None:
        raise UsageError("-o/--output IMAGE is required")
    from .orbit import trajectory
    from .plot import plot_trajectory
    tr = trajectory(args.gamma, args.restitution, args.cycles, args.phase0, args.velocity0,
                    skip_cycles=args.skip)
    _plt()
    ax = plot_trajectory(tr)
    ax.legend(loc="upper right", fontsize=7)
    ax.set_title(f"Γ = {args.gamma:g}, e = {args.restitution:g}"
                 + (f" (after {args.skip:g} cycles)" if args.skip else ""), fontsize=9)
    _save(ax, out)
    return 0


def cmd_hopper(args) -> int:
    out = _image(args.output)
    if out is None:
        raise UsageError("-o/--output IMAGE is required")
    import numpy as np

    from .plot import plot_hopper
    _plt()
    ax = plot_hopper(tuple(args.dphi), np.linspace(0.0, args.gamma_max, 641))
    ax.set_title("Effective-gravity hopper discharge model (8.5)-(8.6), extended", fontsize=9)
    _save(ax, out)
    return 0


# ---------------------------------------------------------------- parser
_E = dict(type=_number(0.0, 1.0), metavar="E", help="coefficient of restitution e in [0, 1] (4.4)")
_GAMMA = arg("--gamma", required=True, type=_number(0.0), metavar="GAMMA",
             help="Gamma = a w^2/g >= 0")
_RESTITUTION = arg("--restitution", required=True, **_E)
_IMAGE = arg("-o", "--output", metavar="IMAGE", help="image (.png/.pdf/.svg)")

COMMANDS = (
    Command("diagram", cmd_diagram, "bifurcation diagram over Gamma", (
        "Sweep Gamma and record a quantity on the attractor reached from "
        "one start (default: at rest on the plate at phase 0) after "
        "--transient flights; the thresholds Gamma_m, Gamma'_m (4.12)-(4.13) "
        "are marked along the top.",),
        "examples:\n"
        "  bounceball diagram --restitution 0.5 --gamma 1:5:1000 "
        "--quantity impact_phase -o diagram.png --csv diagram.csv\n"
        "  bounceball diagram --restitution 0.5 --gamma 1.1:5:1000 "
        "--mode continuation --start fixed-point -o doubling.png", (
            _RESTITUTION,
            arg("--gamma", required=True, type=_gammas, metavar="GAMMAS",
                help="Gamma values: start:stop:count (e.g. 1:5:1000) or a comma list"),
            arg("--quantity", default="flight_time",
                choices=["flight_time", "impact_phase", "separation", "impact_velocity"],
                help="what to record per flight (default flight_time, in T)"),
            arg("--transient", type=_count(0, MAX_FLIGHTS), default=500, metavar="N",
                help="flights discarded per Gamma (default 500)"),
            arg("--record", type=_count(1, MAX_FLIGHTS), default=200, metavar="N",
                help="flights recorded per Gamma (default 200)"),
            arg("--min-flight-time", type=_number(0.0), default=0.0, metavar="T",
                help="leave out flights shorter than this many T, e.g. 0.01 for "
                     "chattering bounces (default 0)"),
            arg("--mode", default="restart", choices=["restart", "continuation", "multistart"],
                help="restart: every Gamma from the start (default); continuation: each "
                     "Gamma from where the previous one ended, sweeping up then down "
                     "(hysteresis shows where the sweeps differ); multistart: every Gamma "
                     "from --starts starts (the first is the start, the others random)"),
            arg("--start", default="rest", choices=["rest", "fixed-point"],
                help="rest: at rest on the plate at phase 0 (default); fixed-point: on the "
                     "stable period-1 fixed point (4.10)-(4.11) of the first Gamma, which "
                     "must lie in [Gamma_1, Gamma'_1]"),
            arg("--starts", type=_count(1, 1000), default=8, metavar="N",
                help="starts per Gamma with --mode multistart (default 8)"),
            arg("--seed", type=_count(0), default=0,
                help="seed of the random starts of --mode multistart (default 0)"),
            arg("--no-thresholds", action="store_true", help="do not mark the thresholds"),
            _IMAGE,
            arg("--csv", metavar="TABLE", help="tidy table gamma,flight,quantity,value (.csv)"))),
    Command("thresholds", cmd_thresholds, "Gamma_m and Gamma'_m", (
        "Print Gamma_m (the period-m fixed point appears) and "
        "Gamma'_m (it period-doubles), (4.12)-(4.13), for "
        "m = 1 ... --m, as CSV.",),
        "example: bounceball thresholds --restitution 0.5 --m 2", (
            _RESTITUTION, arg("--m", type=_count(1), default=1, help="largest m (default 1)"))),
    Command("attractors", cmd_attractors, "attractors from random starts", (
        "Start from --starts random take-offs (phase uniform "
        "in [0, 2 pi), velocity relative to the plate uniform "
        "in [0, 2 (Gamma + pi)]) and list each attractor "
        "reached with its share of starts and the share's "
        "binomial standard error, as CSV. 'period' counts "
        "drive cycles.",),
        "example: bounceball attractors --gamma 2 --restitution 0.25 --starts 500 --seed 1", (
            _GAMMA, _RESTITUTION,
            arg("--starts", type=_count(1, 100_000), default=200,
                help="random starts (default 200)"),
            arg("--seed", type=_count(0), default=0, help="random seed (default 0)"))),
    Command("basins", cmd_basins, "basin map of the attractors", (
        "Colour a grid of take-off states (phase x velocity "
        "relative to the plate) by the attractor each reaches; "
        "one jittered start per cell (stratified sampling, "
        "seeded). The attractors with their shares and "
        "standard errors are printed as CSV.",),
        "example: bounceball basins --gamma 2 --restitution 0.25 "
        "--n-phase 64 --n-velocity 40 -o basins.png", (
            _GAMMA, _RESTITUTION,
            arg("--n-phase", type=_count(2), default=48, help="cells in phase (default 48)"),
            arg("--n-velocity", type=_count(2), default=32, help="cells in velocity (default 32)"),
            arg("--seed", type=_count(0), default=0, help="jitter seed (default 0)"),
            _IMAGE, arg("--csv", metavar="TABLE", help="one row per cell (.csv)"))),
    Command("trajectory", cmd_trajectory, "ball and plate over time", (
        "Draw the ball's and the plate's heights P = p w^2/g "
        "over --cycles drive cycles after --skip cycles.",),
        "example: bounceball trajectory --gamma 2.5 --restitution 0.25 "
        "--cycles 4 --skip 200 -o trajectory.png", (
            _GAMMA, _RESTITUTION,
            arg("--cycles", type=_number(0.0, 50_000.0, low_open=True), default=4.0,
                help="cycles drawn, at most 50000 (default 4)"),
            arg("--skip", type=_number(0.0, 1e6), default=0.0,
                help="cycles skipped first, at most 1e6 (default 0)"),
            arg("--phase0", type=_number(), default=0.0, help="start phase [rad] (default 0)"),
            arg("--velocity0", type=_number(), default=None,
                help="absolute take-off velocity at phase0 (default: at rest on the plate)"),
            _IMAGE)),
    Command("hopper", cmd_hopper, "hopper discharge D/D0", (
        "Draw the effective-gravity discharge ratio D/D0 "
        "(8.5)-(8.6) against Gamma for impact durations "
        "--dphi, extended past one flight per cycle "
        "(bounceball.hopper); Gamma above the model's end, "
        "Gamma'_2 = 6.594, is left out.",),
        "example: bounceball hopper --dphi 0.05,0.2,0.5 -o hopper.png", (
            arg("--dphi", type=_list(_number(0.0, low_open=True)), default=[0.05, 0.2, 0.5, 1.0],
                metavar="D1,D2,..", help="impact durations w dt > 0 (default 0.05,0.2,0.5,1)"),
            arg("--gamma-max", type=_number(0.0, GAMMA_MAX, low_open=True), default=4.0,
                help="largest Gamma (default 4, as the experiments of fig 8.6)"),
            _IMAGE)),
)
"""The commands of ``python -m bounceball``, in the order of its help."""


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``python -m bounceball``: one subcommand per :data:`COMMANDS` row."""
    return _build(PROG, _doc("The exact bouncing-ball map of a vibrated bed (Wassgren "
                             "1996, ch. 4.2, 7.2, 8.3): a ball with restitution e on a "
                             "plate moving as b = a sin(w t). Dimensionless: Gamma = a "
                             "w^2/g, phases in rad, flight times in periods T."),
                  "examples:\n"
                  "  bounceball diagram --restitution 0.5 --gamma 1:5:1000 -o diagram.png\n"
                  "  bounceball thresholds --restitution 0.25 --m 2\n"
                  "  bounceball basins --gamma 2 --restitution 0.25 -o basins.png\n"
                  "run 'bounceball COMMAND --help' for the options of each command.", COMMANDS)


def main(argv=None) -> int:
    """Run the command line; returns the exit code (0 ok, 2 bad input, 1 a
    failed write, 130 interrupted)."""
    return run_main(build_parser(), PROG, argv)
