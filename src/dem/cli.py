"""Command line of the DEM: ``python -m dem <command> ...`` (or ``dem ...``).

Commands
--------
preset   print a thesis scene as TOML (edit it, then ``run`` it)
run      run a scene for a number of drive cycles (probes, snapshots, a resumable checkpoint)
compare  DEM flight times against the ball-on-a-plate map over Gamma
render   draw a snapshot as discs to scale (PNG/PDF/SVG)
animate  a GIF/MP4 of snapshots
probes   plot a probe table (floor force, centre of mass, flights)
export   a snapshot as extended XYZ, VTK (ParaView), a LAMMPS dump or a LAMMPS data file
warm     compile the numba kernels ahead (once per machine; the first run otherwise does it)
study    any study of ``dem.studies.STUDIES`` on a scene (``dem study phase_map bed.toml ...``)
hopper   discharge runs of an open wedge hopper: D0 and D/D0 per Gamma (thesis ch. 8)

Exit codes: 0 success, 2 bad input (one line on stderr naming the
parameter), 1 a run that failed (e.g. blew up), 130 interrupted.
"""
from __future__ import annotations

import argparse
import dataclasses
import math
import pathlib
import re
import sys
from typing import Any

from bounceball.clitools import (Command, UsageError, arg, build_parser as _build,
                                 check_output as _check_output,
                                 check_writable as _check_writable, count as _count,
                                 did_you_mean as _did_you_mean, doc as _doc, gammas as parse_gammas,
                                 number, number_list, run_main, use_agg as _matplotlib)

__all__ = ["main", "build_parser"]

PROG = "dem"


# ---------------------------------------------------------------- value parsers
_POSITIVE = number(0.0, low_open=True)
_CYCLES = number(0.0, 1e6, low_open=True)     # drive cycles of one run (1e6 cycles: days)


_PHASE = re.compile(r"^\s*([0-9.eE+-]*)\s*\*?\s*(pi|π)?\s*(?:/\s*([0-9.eE+]+))?\s*$")


def parse_phase(text: str) -> float:
    """A drive phase in radians: ``1.57``, ``pi/2``, ``3pi/2``, ``0.5pi``."""
    m = _PHASE.match(text)
    if not m or not (m.group(1) or m.group(2)):
        raise argparse.ArgumentTypeError(f"must be a phase in radians such as 0, 1.57, pi/2 "
                                         f"or 3pi/2, got {text!r}")
    try:
        num = float(m.group(1)) if m.group(1) not in ("", "+", "-") else (-1.0 if m.group(1) == "-" else 1.0)
        val = num * (math.pi if m.group(2) else 1.0) / (float(m.group(3)) if m.group(3) else 1.0)
    except (ValueError, ZeroDivisionError):
        raise argparse.ArgumentTypeError(f"must be a phase in radians, got {text!r}") from None
    if not (0.0 <= val < 2 * math.pi):
        raise argparse.ArgumentTypeError(f"must be in [0, 2 pi), got {text!r} = {val:g} rad")
    return val


def parse_phases(text: str) -> list[float]:
    return [parse_phase(p) for p in text.split(",") if p.strip()]


def _ints(text: str) -> list[int]:
    try:
        vals = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a comma list of integers >= 0, got {text!r}") from None
    if not vals or min(vals) < 0:
        raise argparse.ArgumentTypeError(f"must be a comma list of integers >= 0, got {text!r}")
    return vals


def _assignment(text: str):
    """``key=value`` with a TOML value (``gamma=3``, ``lateral="periodic"``)."""
    import tomllib
    if "=" not in text:
        raise argparse.ArgumentTypeError(f"must be key=value, e.g. gamma=3.0, got {text!r}")
    key, value = text.split("=", 1)
    try:
        parsed = tomllib.loads(f"v = {value.strip()}")["v"]
    except tomllib.TOMLDecodeError:
        parsed = value.strip()          # a bare word: take it as a string
    return key.strip(), parsed


# ---------------------------------------------------------------- helpers
def _load_scene(path: str, overrides, what: str = "scene"):
    from .scene import Scene
    p = pathlib.Path(path)
    if not p.exists():
        raise UsageError(f"{what}: file {path} does not exist")
    if not p.is_file():
        raise UsageError(f"{what}: {path} is not a file")
    try:
        sc = Scene.from_toml(p)
    except Exception as exc:                         # tomllib errors, unknown keys
        if isinstance(exc, (ValueError, TypeError, UnicodeDecodeError)):
            raise UsageError(f"{what} {path}: {str(exc).strip().splitlines()[0]}") from None
        raise
    if overrides:
        sc = _with_overrides(sc.replace, overrides)
    return sc


def _with_overrides(make, overrides, **kwargs):
    """``make(**kwargs, **overrides)``; a value the scene refuses is reported as ``--set``."""
    try:
        return make(**kwargs, **_checked_overrides(overrides))
    except (ValueError, TypeError) as exc:
        if not overrides:
            raise
        raise UsageError(f"--set {' '.join(f'{k}={v!r}' for k, v in overrides)}: "
                         f"{str(exc).strip().splitlines()[0]}") from None


def _checked_overrides(overrides) -> dict:
    """``--set`` pairs as a dict; unknown scene keys are bad input."""
    import dataclasses

    from .scene import Scene
    allowed = {f.name for f in dataclasses.fields(Scene)} - {"extra"}
    changes = dict(overrides or [])
    unknown = sorted(set(changes) - allowed)
    if unknown:
        hint = _did_you_mean(unknown[0], allowed)
        raise UsageError(f"--set: unknown scene key {unknown[0]!r}{hint}; "
                         + ("the keys are those of 'dem preset NAME'" if hint else
                            f"allowed: {', '.join(sorted(allowed))}"))
    return changes


def _write_table(df, path: str | None, what: str) -> None:
    if path is None:
        return
    p = pathlib.Path(path)
    if p.suffix.lower() == ".parquet":
        df.to_parquet(p, index=False)
    elif p.suffix.lower() in (".csv", ".txt"):
        df.to_csv(p, index=False)
    else:
        raise UsageError(f"{what} must end in .csv or .parquet, got {p.name!r}")


# ---------------------------------------------------------------- commands
def cmd_preset(args) -> int:
    from .scene import PRESETS, Scene
    if args.list or args.name is None:
        from .tables import thesis_table
        for name in PRESETS:
            t = thesis_table(name)
            print(f"{name}  N = {int(t['N'])}" + ("  (wedge hopper: dem.hopper)"
                                                 if name in ("table_8_1", "table_8_2") else ""))
        return 0
    if args.name not in PRESETS:
        raise UsageError(f"name must be one of {', '.join(PRESETS)}; got {args.name!r}")
    sc = _with_overrides(Scene.preset, args.set or [], name=args.name, printed=args.printed)
    sys.stdout.write(sc.to_toml())
    return 0


def cmd_run(args) -> int:
    from .simulation import Simulation
    scene = _load_scene(args.scene, args.set)
    if scene.is_hopper and not scene.exit_closed:
        raise UsageError(f"scene {args.scene} is an open hopper (hopper_angle_deg set, the exit "
                         f"open): its particles leave through the exit, which 'dem run' does "
                         f"not recycle; run its discharge with 'dem hopper {args.scene} "
                         f"--gammas ...' instead")
    if args.probes is not None:
        _check_output(args.probes, (".csv", ".parquet"), "--probes")
    if args.checkpoint is not None:
        _check_output(args.checkpoint, (".npz",), "--checkpoint")
    if args.snapshots is not None and not args.snapshots.strip():
        raise UsageError("--snapshots needs a folder name")
    if args.cycles * args.samples_per_cycle < 1:
        raise UsageError(f"--samples-per-cycle {args.samples_per_cycle} takes no probe sample in "
                         f"--cycles {args.cycles:g}: give more cycles or samples")
    phases = args.snapshot_phases
    if args.snapshots and phases is None:
        phases = [0.0]
    if phases and not args.snapshots:
        raise UsageError("--snapshot-phases needs --snapshots DIR")
    sim = None
    ckpt = pathlib.Path(args.checkpoint) if args.checkpoint else None
    if ckpt is not None and ckpt.exists() and not args.restart:
        sim = Simulation.resume(ckpt, scene, args.samples_per_cycle, args.threads,
                                sort_every=args.sort_every)
        print(f"{PROG} run: resuming {ckpt} at cycle {sim.time * scene.frequency:.2f} "
              f"of {args.cycles:g}", file=sys.stderr)
    if sim is None:
        sim = Simulation(scene, args.samples_per_cycle, args.threads,
                         sort_every=args.sort_every or 0)
    from .io.checkpoint import Checkpoint
    from .io.snapshot import Snapshots
    writers: list = []
    if phases:
        writers.append(Snapshots(args.snapshots, phases=phases))
    if ckpt is not None:
        writers.append(Checkpoint(ckpt, every=args.checkpoint_every))
    res = sim.run(args.cycles, observers=writers, progress=args.progress)
    _write_table(res.probes, args.probes, "--probes")
    print(f"{PROG} run: {scene.n_particles} particles, {sim.time * scene.frequency:.2f} cycles "
          f"(t = {sim.time:.4g} s), {res.steps} steps in {res.seconds:.1f} s "
          f"({res.particle_steps_per_second:.3g} particle-steps/s); largest overlap "
          f"{100 * res.max_overlap:.2f} % of a radius; {len(res.snapshots)} snapshots"
          + (f"; probes -> {args.probes}" if args.probes else ""), file=sys.stderr)
    if not args.probes:
        res.probes.to_csv(sys.stdout, index=False)
    return 0


def cmd_compare(args) -> int:
    from .analysis.compare import compare
    scene = _load_scene(args.scene, args.set)
    if args.output is not None:
        _check_output(args.output, (".csv", ".parquet"), "--output")
    if args.plot is not None:
        _check_output(args.plot, (".png", ".pdf", ".svg"), "--plot")
    if args.sweep_file is not None:
        _check_output(args.sweep_file, (".parquet",), "--sweep-file")
    if args.transient >= args.cycles:
        raise UsageError(f"--transient must be below --cycles = {args.cycles:g}, "
                         f"got {args.transient:g}")
    result = compare(scene, args.gamma, seeds=args.seeds, cycles=args.cycles,
                     transient_cycles=args.transient, samples_per_cycle=args.samples_per_cycle,
                     restitution=args.restitution, workers=args.workers, threads=args.threads,
                     path=args.sweep_file)
    table: Any = getattr(result, "summary", result)
    _write_table(table, args.output, "--output")
    if args.output is None:
        table.to_csv(sys.stdout, index=False)
    if args.plot is not None:
        plt = _matplotlib()
        from .plot import plot_comparison, save_figure
        ax = plot_comparison(result, restitution=args.restitution)
        ax.set_title(f"{scene.name}: DEM flights vs the map (e = {args.restitution:g})",
                     fontsize=9)
        save_figure(ax.figure, args.plot)
        plt.close(ax.figure)
    return 0


# the swept values every study names alike; a study takes those its constructor has
SWEPT = ("gammas", "seeds", "cycles", "transient", "frequencies", "depths", "widths")


def _study_keywords(cls) -> dict:
    """A study's keyword-only constructor parameters (name -> inspect.Parameter)."""
    import inspect
    return {n: q for n, q in inspect.signature(cls.__init__).parameters.items()
            if q.kind is q.KEYWORD_ONLY}


def _study_kwargs(name: str, cls, args) -> dict:
    """The constructor keywords of study ``name`` from the swept options and ``--option``."""
    params = _study_keywords(cls)
    takes = ", ".join(f"--{k}" if k in SWEPT else f"--option {k}=..." for k in params)
    kwargs: dict = {}
    for key in SWEPT:
        value = getattr(args, key)
        if value is None:
            continue
        if key not in params:
            raise UsageError(f"--{key}: study {name} takes no {key}; it takes {takes}")
        if key in ("cycles", "transient") and float(value).is_integer():
            value = int(value)
        kwargs[key] = value
    for key, value in args.option or []:
        k = key.replace("-", "_")
        if k in SWEPT and k in params:
            raise UsageError(f"--option {key}: give it as --{k}")
        if k not in params:
            hint = _did_you_mean(k, [q for q in params if q not in SWEPT])
            raise UsageError(f"--option {key}: study {name} has no option {key!r}{hint}; "
                             f"it takes {takes}")
        kwargs[k] = value
    missing = [k for k, q in params.items() if q.default is q.empty and k not in kwargs]
    if missing:
        flag = f"--{missing[0]}" if missing[0] in SWEPT else f"--option {missing[0]}=..."
        raise UsageError(f"{flag} is required by study {name}")
    return kwargs


def cmd_study(args) -> int:
    import json

    from .studies import STUDIES
    cls = STUDIES[args.name]
    scene = _load_scene(args.scene, args.set)
    if args.output is not None:
        _check_output(args.output, (".json",), "--output")
    if args.plot is not None:
        _check_output(args.plot, (".png", ".pdf", ".svg"), "--plot")
    if args.summary_only and args.store is None:
        raise UsageError("--summary-only needs --store DIR (the runs to summarise)")
    if args.store is not None and not args.store.strip():
        raise UsageError("--store needs a folder name")
    if args.store is not None and pathlib.Path(args.store).exists() and \
            not pathlib.Path(args.store).is_dir():
        raise UsageError(f"--store: {args.store} exists and is not a folder")
    kwargs = _study_kwargs(args.name, cls, args)
    try:
        study = cls(scene, **kwargs)
    except (ValueError, TypeError) as exc:
        raise UsageError(f"{_option_of(str(exc), kwargs)}: {exc}") from None
    estimate = study.estimate(workers=args.workers, threads=args.threads or 1,
                              store=args.store)
    print(f"{PROG} study {args.name}: {estimate}", file=sys.stderr)
    if args.estimate:
        return 0
    if args.summary_only:
        try:
            result = study.collect(args.store)
        except ValueError as exc:
            raise UsageError(f"--store: {exc}") from None
    else:
        result = study.run(args.store, workers=args.workers, threads=args.threads,
                           progress=args.progress)
    summary = result.summary()
    if args.output is not None:
        result.save(args.output)
    else:
        print(json.dumps(summary, indent=1, default=str))
    if args.plot is not None:
        plt = _matplotlib()
        from .plot import save_figure
        ax = result.plot()
        save_figure(ax.figure, args.plot)
        plt.close(ax.figure)
    return 0


def _first_line(cls) -> str:
    """What a study is: the first clause of its module's docstring (``dem study -h``)."""
    text = " ".join((sys.modules[cls.__module__].__doc__ or cls.__name__).split())
    return re.split(r":\s|\.\s(?=[A-Z])", text, maxsplit=1)[0].rstrip(".:")


def _option_of(message: str, kwargs: dict) -> str:
    """The option a study's ValueError names (its first word), as the command
    line spells it: ``--gammas`` for a swept value, ``--option name=...`` else."""
    word = message.split()[0].strip(":,") if message else "gammas"
    if word in SWEPT:
        return f"--{word}"
    if word in kwargs:
        return f"--option {word}"
    return "scene" if word == "scene" else f"--option {word}"


def _scene_opt(args):
    if getattr(args, "scene", None) is None:
        return None
    return _load_scene(args.scene, [], "--scene")


def cmd_render(args) -> int:
    out = _check_output(args.output, (".png", ".pdf", ".svg"), "--output")
    plt = _matplotlib()
    from .plot import draw_bed, save_figure
    color = None if args.color_by == "none" else args.color_by
    ax = draw_bed(args.snapshot, color_by=color, arrows=args.arrows, scene=_scene_opt(args),
                  frame=args.frame)
    save_figure(ax.figure, out, dpi=args.dpi)
    plt.close(ax.figure)
    print(f"{PROG} render: wrote {out}", file=sys.stderr)
    return 0


def cmd_animate(args) -> int:
    out = _check_output(args.output, (".gif", ".mp4"), "--output")
    _matplotlib()
    from .io.files import is_temporary
    from .plot import animate
    # a shell glob (snaps/*.npz) also expands to a killed writer's partial files: skip them
    snaps = args.snapshots[0] if len(args.snapshots) == 1 else [
        s for s in args.snapshots if not is_temporary(s)]
    color = None if args.color_by == "none" else args.color_by
    import warnings
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", RuntimeWarning)
        written = animate(snaps, out, fps=args.fps, color_by=color, scene=_scene_opt(args),
                          frame=args.frame, arrows=args.arrows, dpi=args.dpi)
    for w in caught:
        print(f"{PROG} animate: {w.message}", file=sys.stderr)
    print(f"{PROG} animate: wrote {written}", file=sys.stderr)
    return 0


def cmd_probes(args) -> int:
    import pandas as pd
    out = _check_output(args.output, (".png", ".pdf", ".svg"), "--output")
    p = pathlib.Path(args.table)
    if not p.is_file():
        raise UsageError(f"table: file {p} does not exist")
    need = {"time", "cycle", "floor_normal", "com_height"}
    try:
        df = pd.read_parquet(p) if p.suffix.lower() == ".parquet" else pd.read_csv(p)
    except (ValueError, OSError, UnicodeDecodeError) as exc:   # not a table
        raise UsageError(f"table {p}: not a probe table ({str(exc).strip()[:80]})") from None
    if not need <= set(df.columns) or df.empty:
        raise UsageError(f"table {p}: not a probe table of 'dem run' (needs the columns "
                         f"{', '.join(sorted(need))})")
    plt = _matplotlib()
    from .plot import plot_probes, save_figure
    import warnings
    with warnings.catch_warnings():      # the error below says what is wrong
        warnings.simplefilter("ignore", RuntimeWarning)
        axes = plot_probes(df, weight=args.weight, frequency=args.frequency,
                           threshold=args.threshold)
    save_figure(axes[0].figure, out)
    plt.close(axes[0].figure)
    print(f"{PROG} probes: wrote {out}", file=sys.stderr)
    return 0


_EXPORTS = {   # --format: (suffix, what the file is, what reads it)
    "xyz": (".xyz", "extended XYZ", "ASE, OVITO"),
    "vtk": (".vtk", "legacy VTK polydata", "ParaView: Glyph > Sphere scaled by 'diameter'"),
    "lammps": (".dump", "LAMMPS text dump (one timestep; not a data file)",
               "LAMMPS read_dump, OVITO; for read_data use --format lammps-data"),
    "lammps-data": (".data", "LAMMPS data file (atom_style sphere, with velocities)",
                    "LAMMPS read_data"),
}


def cmd_export(args) -> int:
    from .io.export import export
    suffix, what, readers = _EXPORTS[args.format]
    snap = pathlib.Path(args.snapshot)
    if not snap.is_file():
        raise UsageError(f"snapshot: {snap} is not a file" if snap.exists()
                         else f"snapshot: file {snap} does not exist")
    out = pathlib.Path(args.output) if args.output is not None else snap.with_suffix(suffix)
    _check_writable(out, "--output")
    from bounceball.clitools import output_files
    with output_files(out):
        if args.format == "lammps-data":
            from .io.lammps import write_snapshot_data
            write_snapshot_data(out, snap, scene=_scene_opt(args))
        else:
            export(snap, out, args.format, scene=_scene_opt(args))
    print(f"{PROG} export: wrote {out}: {what}, for {readers}", file=sys.stderr)
    return 0


def cmd_warm(args) -> int:
    from . import warmup
    warmup.warm(threads=args.threads, stream=sys.stderr)
    return 0


def cmd_hopper(args) -> int:
    from .studies import HopperDischarge
    scene = _load_scene(args.scene, args.set)
    if not scene.is_hopper:
        raise UsageError(f"scene {args.scene} is not a hopper (no hopper_angle_deg): 'dem "
                         f"hopper' discharges a wedge hopper such as 'dem preset table_8_1'")
    if scene.exit_closed:
        raise UsageError(f"scene {args.scene} is a closed hopper (exit_closed = true): it does "
                         f"not discharge; 'dem hopper' needs an open one (e.g. 'dem preset "
                         f"table_8_1'); the closed hopper is the closed_hopper study")
    if args.output is not None:
        _check_output(args.output, (".json",), "--output")
    if args.plot is not None:
        _check_output(args.plot, (".png", ".pdf", ".svg"), "--plot")
    if args.store is not None:
        if not args.store.strip():
            raise UsageError("--store needs a folder name")
        if pathlib.Path(args.store).exists() and not pathlib.Path(args.store).is_dir():
            raise UsageError(f"--store: {args.store} exists and is not a folder")
    if args.transient >= args.cycles:
        raise UsageError(f"--transient must be below --cycles = {args.cycles:g}, "
                         f"got {args.transient:g}")
    if min(args.gammas) <= 0.0:
        raise UsageError("--gammas must all be > 0: the zero-vibration rate D0 is always run")
    try:
        study = HopperDischarge(scene, gammas=args.gammas, frequencies=args.frequency,
                                seeds=args.seeds, cycles=args.cycles, transient=args.transient,
                                widths=args.widths or (),
                                samples_per_cycle=args.samples_per_cycle)
    except ValueError as exc:
        raise UsageError(f"--{_hopper_option(str(exc))}: {exc}") from None
    cost = study.estimate(workers=args.workers, threads=args.threads or 1,
                          store=None if args.store is None else pathlib.Path(args.store) / "discharge")
    print(f"{PROG} hopper: {cost}", file=sys.stderr)
    if args.estimate:
        return 0
    result: Any = study.run(args.store, workers=args.workers, threads=args.threads,
                            progress=args.progress)
    table = result.table
    failed = table[table["error"].notna()] if "error" in table else table.iloc[:0]
    if len(failed):
        print(f"{PROG} hopper: {len(failed)} of {len(table)} run(s) failed; the first: "
              f"{failed['error'].iloc[0]}", file=sys.stderr)
        if len(failed) == len(table):
            return 1
    for f in result.frequencies():
        d0 = result.d0(f)
        print(f"f = {f:g} Hz: D0 = {d0['rate']:.1f} +- {max(d0['error'], d0['seed_scatter']):.1f}"
              f" particles/s ({d0['exits']} exits, {len(d0['per_seed']['seed'])} seed(s), "
              f"h0/W_e = {d0['fill_height_over_we']:.2f})")
        rates = result.ratios(f)
        cols = ["gamma", "velocity", "rate", "rate_error", "ratio", "error", "exits", "seeds"]
        print(rates[cols].rename(columns={"velocity": "a_w/sqrt(gd)", "rate": "D",
                                          "rate_error": "D_error", "ratio": "D/D0",
                                          "error": "D/D0_error"})
              .to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    if study.widths:
        bev = result.beverloo()
        print("Beverloo: " + (f"k = {bev['k']:.3f} +- {bev['k_error']:.3f}, C = {bev['C']:.4g}"
                              if bev["k"] is not None else bev.get("error", "no fit")))
    if args.output is not None:
        result.save(args.output)
        print(f"{PROG} hopper: result -> {args.output}", file=sys.stderr)
    if args.plot is not None:
        plt = _matplotlib()
        from .plot import save_figure
        ax = result.plot()
        ax.set_title(f"{scene.name}: D/D0 against the vibration velocity", fontsize=9)
        save_figure(ax.figure, args.plot)
        plt.close(ax.figure)
    return 0


def _hopper_option(message: str) -> str:
    """The ``dem hopper`` option a HopperDischarge ValueError names."""
    word = message.split()[0] if message else "gammas"
    return {"frequencies": "frequency", "samples_per_cycle": "samples-per-cycle"}.get(word, word)


# ---------------------------------------------------------------- parser
_THREADS_HELP = {
    "run": "threads of the run: the force sweep's chunks (default: numba's thread count, i.e. "
           "every core; a resumed run: the checkpoint's, which continues bit for bit). On a "
           "busy machine give 1. Results are bitwise reproducible for a fixed N",
    "compare": "numba threads of each worker process (default: the cores over --workers)",
    "warm": "threads the kernels are compiled and tried with (default: numba's thread count)",
    "hopper": "numba threads of each worker process (default: the cores over --workers)",
    "study": "numba threads of each worker process (default: the cores over --workers)",
    "*": "numba threads (accepted by every command; this one runs no DEM kernel)",
}


_SET = arg("--set", metavar="KEY=VALUE", action="append", type=_assignment,
           help="change one scene parameter (repeatable), e.g. --set gamma=3.0 "
                "--set seed=2; keys as in the TOML")
_SCENE = arg("scene", help="scene TOML file")
_SAMPLES = dict(type=_count(1, 100_000), metavar="N")
_WORKERS = arg("--workers", type=_count(1, 1024), default=None, help="processes (default: all cores)")
#: what a study's command takes: a store, the cost first, a progress bar, the result
_STORE = (arg("--store", metavar="DIR",
              help="keep every run here (runs.parquet, series/*.nc); a rerun skips "
                   "finished runs"),
          arg("--estimate", action="store_true", help="print the cost and stop"))
_RESULT = (arg("--no-progress", dest="progress", action="store_false", default=None,
               help="no progress bar"),
           arg("-o", "--output", metavar="FILE.json", help="the study's result (JSON)"))
#: how a snapshot is drawn (render, animate)
_DRAWING = (
    arg("--color-by", choices=["speed", "height", "spin", "none"], default="speed",
        help="colour of the discs: speed |v|, height above the base, spin, or none "
             "(default speed)"),
    arg("--arrows", action="store_true", help="draw velocity arrows"),
    arg("--scene", metavar="SCENE.toml",
        help="scene that wrote the snapshot (draws its walls if the snapshot "
             "does not hold them)"),
    arg("--frame", choices=["lab", "container"], default="lab",
        help="lab frame (the base moves) or the container frame (default lab)"))


def _dpi(default: int) -> tuple:
    return arg("--dpi", type=number(0.0, 2400.0, low_open=True), default=default,
               help=f"resolution (default {default})")


def _commands() -> tuple:
    """The commands of ``dem``, in the order of its help (:class:`Command` rows)."""
    from .studies import STUDIES
    listing = "; ".join(f"{k}: {_first_line(c)}" for k, c in STUDIES.items())
    return (
        Command("preset", cmd_preset, "print a thesis scene as TOML", (
            "Print the scene of one of the thesis's parameter tables as "
            "TOML on stdout (redirect it to a file, edit, then 'dem run' "
            "it). Without a name: list the presets.",),
            "example: dem preset table_4_1 --set gamma=3.0 > shallow.toml", (
                arg("name", nargs="?", help="table name, e.g. table_3_1 (see 'dem preset --list')"),
                arg("--list", action="store_true",
                    help="list the presets and their particle counts"),
                arg("--printed", action="store_true",
                    help="use the table's printed springs, dashpots and time step instead of "
                         "the formulas (2.14)-(2.21)"),
                _SET)),
        Command("run", cmd_run, "run a scene for a number of cycles", (
            "Settle the bed of SCENE (a TOML file from 'dem preset' or "
            "Scene.to_toml) without vibration, then vibrate it until --cycles "
            "drive cycles have been sampled. The probe table (time, cycle, "
            "phase, floor_y, wall forces, com_height, temperature, "
            "kinetic_energy, contacts; SI) goes to --probes or, without it, to "
            "stdout as CSV.",
            "With --checkpoint the run is resumable: rerun the same command "
            "after an interruption and it continues from the checkpoint bit for "
            "bit (--cycles is the total, not an increment)."),
            "example: dem run bed.toml --cycles 50 --checkpoint bed.ckpt.npz "
            "--snapshots snaps --snapshot-phases 0,pi/2 --probes probes.parquet", (
                _SCENE,
                arg("--cycles", required=True, type=_CYCLES,
                    help="total drive cycles of the run (> 0; a resumed run continues towards it)"),
                arg("--samples-per-cycle", default=20, help="probe samples per cycle (default 20)",
                    **_SAMPLES),
                arg("--probes", metavar="FILE", help="write the probes to FILE (.csv or .parquet)"),
                arg("--snapshots", metavar="DIR",
                    help="write particle snapshots (npz: t, pos, vel, omega, radius, mass, "
                         "floor_y) into DIR"),
                arg("--snapshot-phases", type=parse_phases, metavar="PHASES",
                    help="drive phases in radians for the snapshots, comma separated: "
                         "0,pi/2,pi,3pi/2 (default 0: one snapshot per cycle)"),
                arg("--checkpoint", metavar="FILE",
                    help="checkpoint file (.npz), rewritten every --checkpoint-every cycles; "
                         "if it exists the run resumes from it"),
                arg("--checkpoint-every", type=_POSITIVE, default=1.0,
                    metavar="CYCLES", help="cycles between checkpoints (default 1)"),
                arg("--restart", action="store_true",
                    help="ignore an existing checkpoint and start again from the scene"),
                arg("--progress", action=argparse.BooleanOptionalAction, default=None,
                    help="progress bar (default: only on a terminal)"),
                arg("--sort-every", type=_count(0, 10**9), default=None, metavar="STEPS",
                    help="re-sort the engine's rows in space every STEPS steps (0: never; "
                         "default 0, or the checkpoint's when resuming)"),
                _SET)),
        Command("compare", cmd_compare, "DEM flight times against the ball-on-a-plate map", (
            "Run SCENE at every Gamma and seed (one process per core), "
            "detect the bed's flights from the floor force and set them "
            "beside the flight times of the map's attractor "
            "(bounceball). Flight times are in drive periods T. The "
            "table goes to --output or stdout (CSV).",),
            "example: dem compare bed.toml --gamma 2:4:5 --seeds 0,1,2 "
            "--cycles 20 -o table.csv --plot table.png", (
                _SCENE,
                arg("--gamma", required=True, type=parse_gammas, metavar="GAMMAS",
                    help="Gamma values: start:stop:count or a comma list"),
                arg("--seeds", type=_ints, default=[0, 1, 2], metavar="S1,S2,..",
                    help="random seeds of the particle placement (default 0,1,2)"),
                arg("--cycles", type=_CYCLES, default=20.0, help="drive cycles per run (default 20)"),
                arg("--transient", type=_CYCLES, default=6.0, metavar="CYCLES",
                    help="cycles left out before flights are counted (default 6)"),
                arg("--samples-per-cycle", default=200,
                    help="floor-force samples per cycle (default 200)", **_SAMPLES),
                arg("--restitution", type=number(0.0, 1.0), default=0.0,
                    help="restitution e of the map's ball (default 0: completely inelastic)"),
                _WORKERS,
                arg("--sweep-file", metavar="FILE.parquet",
                    help="keep every run in this Parquet file (a rerun skips finished runs)"),
                arg("-o", "--output", metavar="FILE", help="table file (.csv or .parquet)"),
                arg("--plot", metavar="FILE", help="also draw the comparison (.png/.pdf/.svg)"),
                _SET)),
        Command("hopper", cmd_hopper, "discharge runs of an open wedge hopper (D0, D/D0)", (
            "Discharge the open wedge hopper of SCENE (thesis ch. 8, "
            "e.g. 'dem preset table_8_1'): each seed's bed is "
            "poured with the exit closed, then discharged with "
            "recycling at Gamma = 0 (D0) and at every Gamma of "
            "--gammas; the rate is counted after --transient "
            "cycles. Prints D0 and, per Gamma, D and D/D0 with "
            "their errors (dem.studies.HopperDischarge; figs 8.2, "
            "8.6). With --widths also D0 against the exit width "
            "and Beverloo's fit. With --store a rerun reads the "
            "finished runs back.",),
            "example: dem preset table_8_1 --set n_particles=200 > hopper.toml\n"
            "  dem hopper hopper.toml --gammas 0.5,1,2,3 --frequency 20 "
            "--seeds 0,1 --cycles 20 --store runs/ -o hopper.json "
            "--plot hopper.png", (
                arg("scene", help="scene TOML file of an open hopper"),
                arg("--gammas", required=True, type=parse_gammas, metavar="GAMMAS",
                    help="Gamma values > 0: start:stop:count or a comma list (D0 at Gamma = 0 "
                         "is always run)"),
                arg("--frequency", type=number_list(_POSITIVE), default=None, metavar="HZ",
                    help="drive frequencies [Hz], a comma list (default: the scene's)"),
                arg("--seeds", type=_ints, default=[0], metavar="S1,S2,..",
                    help="seeds of the poured bed (default 0)"),
                arg("--cycles", type=_CYCLES, default=20.0, help="drive cycles per run (default 20)"),
                arg("--transient", type=number(0.0, 1e6), default=3.0, metavar="CYCLES",
                    help="cycles left out before the exits are counted (default 3)"),
                arg("--widths", type=number_list(_POSITIVE), default=None, metavar="W1,W2,..",
                    help="also D0 at these exit widths W_e/d (filled to h0 = 2 W_e) and "
                         "Beverloo's fit D0 ~ (W_e - k d)^(3/2)"),
                arg("--samples-per-cycle", default=20,
                    help="samples per cycle (the exit test runs at each; default 20)", **_SAMPLES),
                _WORKERS, *_STORE, *_RESULT,
                arg("--plot", metavar="FILE", help="also draw D/D0 (fig 8.2; .png/.pdf/.svg)"),
                _SET)),
        Command("render", cmd_render, "draw a snapshot", (
            "Draw the particles of a snapshot as discs to scale with "
            "the walls and the base.",),
            "example: dem render snaps/snapshot_cycle000020_phase000.npz "
            "-o bed.png --color-by height --arrows\n"
            "(snapshots are named by drive cycle and phase in degrees: "
            "snapshot_cycle000020_phase090.npz is phase pi/2 of cycle 20)", (
                arg("snapshot", help="snapshot file (.npz)"),
                arg("-o", "--output", required=True, metavar="FILE",
                    help="image (.png/.pdf/.svg)"),
                *_DRAWING, _dpi(150))),
        Command("animate", cmd_animate, "a movie of snapshots", (
            "Draw snapshots in time order into a GIF (Pillow) or MP4 "
            "(needs ffmpeg; without it the frames are written as PNGs "
            "into a folder next to the output).",),
            "example: dem animate snaps -o run.gif --fps 10", (
                arg("snapshots", nargs="+",
                    help="a folder of snapshots, a glob pattern in quotes, or files"),
                arg("-o", "--output", required=True, metavar="FILE", help="movie (.gif or .mp4)"),
                arg("--fps", type=number(0.0, 1000.0, low_open=True), default=10.0,
                    help="frames per second (default 10)"),
                *_DRAWING, _dpi(100))),
        Command("probes", cmd_probes, "plot a probe table", (
            "Plot the floor normal force (in units of the bed weight) "
            "and the centre-of-mass height against time in cycles, with "
            "the detected flights shaded.",),
            "example: dem probes probes.csv -o probes.png", (
                arg("table", help="probe table written by 'dem run' (.csv or .parquet)"),
                arg("-o", "--output", required=True, metavar="FILE",
                    help="image (.png/.pdf/.svg)"),
                arg("--weight", type=_POSITIVE, default=None, metavar="NEWTON",
                    help="bed weight M g [N] (default: the mean floor force over whole cycles)"),
                arg("--frequency", type=_POSITIVE, default=None, metavar="HZ",
                    help="drive frequency [Hz] (default: from the table)"),
                arg("--threshold", type=_POSITIVE, default=0.02,
                    help="flight while the floor force is below this fraction of the weight "
                         "(default 0.02)"))),
        Command("export", cmd_export, "a snapshot in another format", (
            "Write a snapshot as extended XYZ (ASE, OVITO), legacy VTK "
            "polydata (ParaView: apply Glyph > Sphere scaled by "
            "'diameter'), a LAMMPS text dump (--format lammps: one "
            "timestep of atoms for read_dump or OVITO) or a LAMMPS data "
            "file (--format lammps-data: atom_style sphere with "
            "velocities and spins, for read_data; the density from "
            "--scene or the snapshot's masses). Positions in the lab "
            "frame, z = 0, SI units.",),
            "examples:\n"
            "  dem export snaps/snapshot_cycle000020_phase000.npz --format vtk "
            "-o bed.vtk\n"
            "  dem export snaps/snapshot_cycle000020_phase000.npz --format "
            "lammps-data -o bed.data", (
                arg("snapshot", help="snapshot file (.npz)"),
                arg("--format", required=True, choices=list(_EXPORTS),
                    help="xyz, vtk, lammps (a dump) or lammps-data (a data file)"),
                arg("-o", "--output", metavar="FILE",
                    help="output file (default: the snapshot's name with "
                         ".xyz/.vtk/.dump/.data)"),
                _DRAWING[2])),
        Command("warm", cmd_warm, "compile the numba kernels ahead", (
            "Compile the DEM's numba kernels (contact forces, "
            "neighbour lists, the time stepper; with and without "
            "friction, and spatial sorting) into numba's cache, so "
            "that the first real run starts at once. A cold "
            "compile takes minutes, once per machine (and again "
            "after the engine's source changes); 'make warm' runs "
            "this. The cache folder is numba's (NUMBA_CACHE_DIR "
            "if set, else __pycache__ beside the sources).",),
            "example: dem warm --threads 1"),
        Command("study", cmd_study, "a thesis study on a scene", (
            "Run one of the thesis's studies (dem.studies) on "
            "SCENE. The swept values (--gammas, --seeds, --cycles, "
            "--transient, --frequencies, --depths, --widths) go to "
            "the study's keywords of the same name, and its other "
            "keywords through --option NAME=VALUE; a study refuses "
            "what it does not take and names what it does. The "
            "cost is printed first; with --store the runs are kept "
            "and a rerun continues where it stopped. The summary "
            "(JSON, beside the thesis's values for a thesis bed) "
            "goes to --output or stdout. The studies: "
            f"{listing}.",),
            "example: dem study phase_map bed.toml --gammas 1:7:31 "
            "--seeds 0,1,2 --cycles 60 --transient 20 --workers 2 "
            "--store runs/ -o phase_map.json --plot phase_map.png", (
                arg("name", choices=tuple(STUDIES), help="the study"),
                _SCENE,
                arg("--gammas", type=parse_gammas, metavar="GAMMAS",
                    help="Gamma values: start:stop:count or a comma list"),
                arg("--seeds", type=_ints, metavar="S1,S2,..",
                    help="random seeds of the particle placement (default: the study's)"),
                arg("--cycles", type=_CYCLES, default=None,
                    help="drive cycles per run (default: the study's)"),
                arg("--transient", type=number(0.0, 1e6), default=None, metavar="CYCLES",
                    help="cycles left out before recording (default: the study's)"),
                arg("--frequencies", type=number_list(_POSITIVE), metavar="F1,F2,..",
                    help="drive frequencies [Hz]"),
                arg("--depths", type=number_list(_POSITIVE), metavar="H1,H2,..",
                    help="bed depths h0/d (in mean diameters)"),
                arg("--widths", type=number_list(_POSITIVE), metavar="W1,W2,..",
                    help="bed widths W/d (in mean diameters)"),
                arg("--option", type=_assignment, action="append", metavar="NAME=VALUE",
                    help="another keyword of the study (a TOML value: restitution=0.5, "
                         "printed=true); repeatable"),
                _WORKERS, *_STORE,
                arg("--summary-only", action="store_true",
                    help="summarise the runs already in --store; run nothing"),
                *_RESULT,
                arg("--plot", metavar="FILE", help="also draw it (.png/.pdf/.svg)"),
                _SET)),
    )


def build_parser() -> argparse.ArgumentParser:
    """The parser of ``dem``: a subcommand per row of the command table, each
    with ``--threads`` last."""
    commands = [dataclasses.replace(c, args=(*c.args, arg(
        "--threads", type=_count(1, 1024), default=None, metavar="N",
        help=_THREADS_HELP.get(c.name, _THREADS_HELP["*"])))) for c in _commands()]
    return _build(PROG, _doc("2D soft-particle DEM of vibrated granular beds (Wassgren 1996). "
                             "SI units throughout; the drive is y = a sin(2 pi f t) with "
                             "Gamma = a (2 pi f)^2 / g."),
                  "examples:\n"
                  "  dem preset table_3_1 > bed.toml\n"
                  "  dem run bed.toml --cycles 50 --probes probes.csv "
                  "--snapshots snaps --snapshot-phases 0,pi\n"
                  "  dem render snaps/snapshot_cycle000020_phase000.npz -o bed.png\n"
                  "  dem export snaps/snapshot_cycle000020_phase000.npz --format "
                  "lammps-data -o bed.data\n"
                  "  dem compare bed.toml --gamma 2,3,4 --seeds 0,1 -o table.csv\n"
                  "  dem hopper hopper.toml --gammas 1,2,3 --seeds 0,1 --cycles 20\n"
                  "  dem warm                     # compile the kernels once, ahead\n"
                  "run 'dem COMMAND --help' for the options of each command.", commands)


def _failures() -> tuple:
    from .simulation import SimulationError
    return (SimulationError, OSError)


def main(argv=None) -> int:
    """Run the command line; returns the exit code (0 ok, 2 bad input, 1 failure)."""
    return run_main(build_parser(), PROG, argv, bad_input=(ValueError, FileNotFoundError),
                    failures=_failures,
                    interrupted="interrupted (a --checkpoint, if given, holds the last "
                                "completed checkpoint; rerun the same command to resume)")
