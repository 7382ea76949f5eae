"""Bad-input catalogue of the ``dem`` command line (``python -m dem``): every
option and positional argument of every command.

The same rules as the bounceball command line (tests/test_bad_inputs_bounceball.py,
whose row machinery this reuses): each row runs ``dem.cli.main(argv)`` in
process, in one watched child (``run_isolated``: timeout, crash detection), in
a scratch folder holding a tiny scene, a snapshot and a probe table. Bad input
must end with exit code 2 and one line on stderr naming the option (for a
positional argument: its name or the bad value), with no traceback; "ok" must
exit 0; "either" may do both. ``compare`` starts worker processes, so only its
base call and its bad rows run.
"""
from __future__ import annotations

import pathlib
import sys

import pytest

_TESTS = pathlib.Path(__file__).resolve().parents[1]       # tests/: shared helpers; siblings
sys.path[:0] = [str(_TESTS), str(_TESTS / "bounceball"), str(_TESTS / "dem")]  # children load us by path
from _catalogue import TIMEOUT, CliCase, Opt, _check_cli, _with, cli_values  # noqa: E402

SCENE, SNAP, PROBES, TEXT = "bed.toml", "s.npz", "p.csv", "other.txt"
HOPPER = "hopper.toml"        # an open wedge hopper (dem hopper)

SET = Opt("set")
COLOR = Opt("choice", choices=("height", "spin", "none"))
FRAME = Opt("choice", choices=("container",))
POSITIVE = Opt("number", 0.0, low_open=True)
DPI = Opt("number", 0.0, 2400.0, low_open=True, try_high=False)
THREADS = Opt("count", 1, 1024)       # on every command (issue 27.6)

# command: (positional arguments, their specs, base options, option specs)
CLI = {
    "preset": (["table_4_1"], {"name": Opt("name")}, [],
               {"--list": Opt("flag"), "--printed": Opt("flag"), "--set": SET}),
    "run": ([SCENE], {"scene": Opt("infile")},
            ["--cycles", "0.1", "--samples-per-cycle", "10", "--probes", "out.csv"],
            {"--cycles": Opt("number", 0.0, 1e6, low_open=True, try_high=False),
             "--samples-per-cycle": Opt("count", 1, 100_000),
             "--probes": Opt("table"), "--snapshots": Opt("dir"),
             "--snapshot-phases": Opt("phases"), "--checkpoint": Opt("npz"),
             "--checkpoint-every": POSITIVE, "--restart": Opt("flag"),
             "--no-progress": Opt("flag"), "--sort-every": Opt("count", 0, 10**9),
             "--set": SET}),
    "compare": ([SCENE], {"scene": Opt("infile")},
                ["--gamma", "2.5", "--seeds", "0", "--cycles", "2", "--transient", "1",
                 "--samples-per-cycle", "20", "--workers", "1", "-o", "c.csv"],
                {"--gamma": Opt("gammas", required=True), "--seeds": Opt("ints"),
                 "--cycles": Opt("number", 0.0, 1e6, low_open=True),
                 "--transient": Opt("number", 0.0, 1e6, low_open=True),
                 "--samples-per-cycle": Opt("count", 1, 100_000),
                 "--restitution": Opt("number", 0.0, 1.0), "--workers": Opt("count", 1, 1024),
                 "--sweep-file": Opt("parquet"), "--output": Opt("table"),
                 "--plot": Opt("image"), "--set": SET}),
    "render": ([SNAP], {"snapshot": Opt("snapshot")}, ["-o", "r.png", "--dpi", "40"],
               {"--output": Opt("image", required=True), "--color-by": COLOR,
                "--arrows": Opt("flag"), "--scene": Opt("infile"), "--frame": FRAME,
                "--dpi": DPI}),
    "animate": ([SNAP], {"snapshots": Opt("snapshot")},
                ["-o", "a.gif", "--fps", "4", "--dpi", "30"],
                {"--output": Opt("anim", required=True), "--fps": Opt("number", 0.0, 1000.0,
                                                                      low_open=True),
                 "--color-by": COLOR, "--arrows": Opt("flag"), "--scene": Opt("infile"),
                 "--frame": FRAME, "--dpi": DPI}),
    "probes": ([PROBES], {"table": Opt("intable")}, ["-o", "pr.png"],
               {"--output": Opt("image", required=True), "--weight": POSITIVE,
                "--frequency": POSITIVE, "--threshold": POSITIVE}),
    "export": ([SNAP], {"snapshot": Opt("snapshot")}, ["--format", "xyz", "-o", "e.xyz"],
               {"--format": Opt("choice", required=True, choices=("vtk", "lammps", "lammps-data")),
                "--output": Opt("file"), "--scene": Opt("infile")}),
    "warm": ([], {}, [], {}),
    "study": (["phase_map", SCENE], {"name": Opt("choice", choices=("phase_map", "flights")),
                                     "scene": Opt("infile")},
              ["--gammas", "2", "--cycles", "12", "--transient", "4", "--estimate"],
              {"--gammas": Opt("gammas", required=True), "--seeds": Opt("ints"),
               "--cycles": Opt("number", 0.0, 1e6, low_open=True, try_high=False),
               "--transient": Opt("number", 0.0, 1e6, try_high=False),
               "--frequencies": Opt("unswept"), "--depths": Opt("unswept"),
               "--widths": Opt("unswept"), "--option": Opt("option"),
               "--workers": Opt("count", 1, 1024), "--store": Opt("dir"),
               "--estimate": Opt("flag"), "--summary-only": Opt("flag"),
               "--no-progress": Opt("flag"), "--output": Opt("file"), "--plot": Opt("image"),
               "--set": SET}),
    # issue 26.6: the base call only prints the estimate; tests/dem/test_studies_hopper.py
    # runs a discharge by the command line
    "hopper": ([HOPPER], {"scene": Opt("hopperfile")},
               ["--gammas", "2", "--cycles", "4", "--transient", "1", "--estimate"],
               {"--gammas": Opt("hopper_gammas", required=True),
                "--frequency": Opt("positives"), "--seeds": Opt("ints"),
                "--cycles": Opt("number", 0.0, 1e6, low_open=True, try_high=False),
                "--transient": Opt("number", 0.0, 1e6),
                "--widths": Opt("positives"), "--samples-per-cycle": Opt("count", 1, 100_000),
                "--workers": Opt("count", 1, 1024), "--store": Opt("dir"),
                "--estimate": Opt("flag"), "--no-progress": Opt("flag"),
                "--output": Opt("json"), "--plot": Opt("image"), "--set": SET}),
}
for _spec in CLI.values():
    _spec[3]["--threads"] = THREADS
# compare: its good rows would each start a worker process; warm: its base call runs
# three beds (tests/test_cli_polish.py runs it in a subprocess); study: its base call only
# prints the estimate, tests/test_cli.py runs a study by subprocess
ONLY_BAD = {"compare", "warm", "study"}


def dem_values(opt: Opt):
    """(label, text, expectation) for one option or positional argument."""
    no_folder = "no_such_dir/"          # relative: the scratch folder; nothing makes it
    if opt.kind == "set":
        return [("no =", "gamma", "raise"), ("unknown key", "gama=3", "raise"),
                ("refused value", "gamma=-2", "raise"), ("text", "gamma=abc", "raise"),
                ("nan", "gamma=nan", "raise"), ("inf", "gamma=inf", "raise"),
                ("bool", "gamma=true", "raise"), ("empty", "", "raise"),
                ("good", "gamma=3.0", "ok"), ("seed", "seed=2", "ok")]
    if opt.kind == "phases":
        return [("empty", "", "either"), ("above 2 pi", "7", "raise"), ("2 pi", "2pi", "raise"),
                ("negative", "-1", "raise"), ("word", "x", "raise"), ("by zero", "pi/0", "raise"),
                ("one bad", "0,x", "raise"), ("nan", "nan", "raise"),
                ("good", "0,pi/2", "either")]     # it needs --snapshots as well
    if opt.kind == "unswept":            # phase_map sweeps none of these: good ones refused too
        return [("empty", "", "raise"), ("word", "a", "raise"), ("zero", "0", "raise"),
                ("negative", "-1", "raise"), ("one bad", "10,x", "raise"), ("nan", "nan", "raise"),
                ("inf", "inf", "raise"), ("commas", ",", "raise"), ("two", "10,20", "raise")]
    if opt.kind == "option":
        return [("no =", "restitution", "raise"), ("unknown key", "restitutio=0.5", "raise"),
                ("swept key", "gammas=[2]", "raise"), ("empty", "", "raise"),
                ("refused value", "samples_per_cycle=1", "raise"),
                ("good", "samples_per_cycle=40", "ok")]
    if opt.kind == "positives":
        return [("empty", "", "raise"), ("word", "a", "raise"), ("zero", "0", "raise"),
                ("negative", "-1", "raise"), ("one bad", "10,x", "raise"), ("nan", "nan", "raise"),
                ("inf", "inf", "raise"), ("commas", ",", "raise"), ("two", "10,20", "ok")]
    if opt.kind == "hopper_gammas":
        return cli_values(Opt("gammas")) + [("zero", "0,2", "raise")]
    if opt.kind == "json":
        return [("no folder", no_folder + "x.json", "raise"), ("suffix", "x.csv", "raise"),
                ("no suffix", "x", "raise"), ("good", "x.json", "ok")]
    if opt.kind == "hopperfile":
        return [("missing", "missing.toml", "raise"), ("not toml", TEXT, "raise"),
                ("folder", ".", "raise"), ("not a hopper", SCENE, "raise"),
                ("good", HOPPER, "ok")]
    if opt.kind == "ints":
        return [("empty", "", "raise"), ("word", "a", "raise"), ("negative", "-1", "raise"),
                ("float", "1.5", "raise"), ("one bad", "0,x", "raise"), ("two", "0,1", "ok")]
    if opt.kind in ("table", "parquet", "anim", "file", "npz"):
        good = {"table": "t.csv", "parquet": "t.parquet", "anim": "x.gif", "file": "x.xyz",
                "npz": "ck.npz"}
        rows = [("no folder", no_folder + good[opt.kind], "raise"), ("good", good[opt.kind], "ok")]
        if opt.kind != "file":
            rows += [("suffix", "x.xlsx", "raise"), ("no suffix", "x", "raise")]
        return rows
    if opt.kind == "dir":
        # a missing folder is made (so not under no_folder, which must stay missing)
        return [("nested", "made/by/run/snaps", "ok"), ("good", "snaps", "ok"),
                ("empty", "", "raise")]
    if opt.kind == "infile":
        return [("missing", "missing.toml", "raise"), ("not toml", TEXT, "raise"),
                ("folder", ".", "raise"), ("good", SCENE, "ok")]
    if opt.kind == "snapshot":
        return [("missing", "nope.npz", "raise"), ("not a snapshot", TEXT, "raise"),
                ("scene file", SCENE, "raise")]
    if opt.kind == "intable":
        return [("missing", "nope.csv", "raise"), ("not a table", TEXT, "raise"),
                ("scene file", SCENE, "raise")]
    if opt.kind == "name":
        return [("unknown", "table_9", "raise"), ("empty", "", "raise"),
                ("good", "table_3_1", "ok")]
    if opt.kind in ("image",):
        return cli_values(opt)
    return cli_values(opt)


def build_cases() -> list[CliCase]:
    cases = []
    for cmd, (pos, pos_specs, base, opts) in CLI.items():
        argv0 = [cmd, *pos]
        cases.append(CliCase(cmd, "", "base", tuple([*argv0, *base]), "ok"))
        cases.append(CliCase(cmd, "--colour", "unknown option",
                             tuple([*argv0, *base, "--colour", "1"]), "raise"))
        rows = []
        for i, (name, spec) in enumerate(pos_specs.items()):
            for label, text, expect in dem_values(spec):
                argv = [cmd, *pos[:i], text, *pos[i + 1:], *base]
                rows.append(CliCase(cmd, name, label, tuple(argv), expect))
        for option, opt in opts.items():
            if opt.kind == "flag":
                rows.append(CliCase(cmd, option, "given",
                                    tuple([*argv0, *_with(base, option, True)]), "ok"))
                rows.append(CliCase(cmd, option, "with a value",
                                    tuple([*argv0, *base, f"{option}=1"]), "raise"))
                continue
            rows.append(CliCase(cmd, option, "no value", tuple([*argv0, *base, option]), "raise"))
            if opt.required:
                rows.append(CliCase(cmd, option, "left out",
                                    tuple([*argv0, *_with(base, option, None)]), "raise"))
            for label, text, expect in dem_values(opt):
                rows.append(CliCase(cmd, option, label,
                                    tuple([*argv0, *_with(base, option, text)]), expect))
        if cmd in ONLY_BAD:
            rows = [c for c in rows if c.expect == "raise"]
        cases += rows
    # issue 26.6: an open hopper is for 'dem hopper', not 'dem run' ("settling blew up")
    cases.append(CliCase("run", "scene", "open hopper", ("run", HOPPER, "--cycles", "0.1"),
                         "raise"))
    cases.append(CliCase("", "COMMAND", "no command", (), "raise"))
    cases.append(CliCase("", "COMMAND", "unknown command", ("colour",), "raise"))
    return cases


CASES = build_cases()


def prepare() -> None:
    """The scratch folder's inputs: a tiny scene, a snapshot, a probe table, a text file."""
    import pathlib

    import numpy as np

    import dem
    sc = dem.Scene(n_particles=24, width=0.01, settle_time=0.02, gamma=2.5)
    sc.to_toml(SCENE)
    np.savez(SNAP, t=0.0, pos=np.zeros((1, 2)) + 0.005, vel=np.zeros((1, 2)), omega=np.zeros(1),
             radius=np.full(1, 5e-4), mass=np.ones(1), floor_y=0.0)
    # a bed resting on the floor (Gamma = 1): its floor force gives the weight
    res = dem.Simulation(sc.replace(gamma=1.0), samples_per_cycle=20, threads=1).run(
        1.0, progress=False)
    res.probes.to_csv(PROBES, index=False)
    pathlib.Path(TEXT).write_text("not a scene, a snapshot or a table [[\n")
    dem.Scene.preset("table_8_1", n_particles=40, width=4e-3, overlap=0.05,
                     settle_time=0.0).to_toml(HOPPER)


def run_cli(i: int) -> dict:
    import contextlib
    import io

    from dem import cli
    case = CASES[i]
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = cli.main(list(case.argv))
    return {"code": code, "stderr": err.getvalue()}


def _run(indices: list[int]) -> dict:
    """Run the rows ``indices`` in one watched child; returns {index: result}."""
    from _catalogue import module_prelude, run_isolated
    prelude = module_prelude(__file__, "dem_cli_catalogue", "mod.prepare()",
                             f"ROWS = {indices!r}", "def run(i):",
                             "    return mod.run_cli(ROWS[i])")
    # compare's base call starts a worker process (numba cache load): allow it 2 min
    res = run_isolated(prelude, len(indices), timeout=max(TIMEOUT, 120.0))
    return dict(zip(indices, res))


# the default suite: the rows that must fail before any work (bad input), and the base
# call of each command but compare (a worker process; tests/test_cli.py runs compare);
# the rows that do real work (good values, range ends) are slow-marked
FAST = [i for i, c in enumerate(CASES)
        if c.expect == "raise" or (c.label == "base" and c.command not in ONLY_BAD)]


@pytest.fixture(scope="module")
def results():
    res = _run(FAST)
    print(f"\ndem command-line catalogue: {len(res)} of {len(CASES)} cases over {len(CLI)} "
          f"commands (the rest: -m slow)")
    return res


def _check(case: CliCase, r: dict) -> str | None:
    """As the bounceball rows; a positional argument may be named by its value instead."""
    positional = case.option and not case.option.startswith("-") and case.option != "COMMAND"
    if positional and r.get("status") == "returned" and r["code"] == 2:
        line = r["stderr"].strip().splitlines()[-1] if r["stderr"].strip() else ""
        value = case.argv[1] if len(case.argv) > 1 else ""
        if case.option not in line and value and value in line:
            return _check(CliCase(case.command, "", case.label, case.argv, case.expect), r)
    return _check_cli(case, r)


def _problems(results: dict, command: str) -> list[str]:
    out = []
    for i, r in results.items():
        case = CASES[i]
        if case.command != command:
            continue
        msg = _check(case, r)
        if msg:
            out.append(f"dem {' '.join(case.argv)} [{case.label}, expect {case.expect}]: {msg}")
    return out


@pytest.mark.parametrize("command", [*CLI, ""])
def test_command_line_catalogue(results, command):
    problems = _problems(results, command)
    assert not problems, "\n".join(problems)


@pytest.mark.slow
def test_command_line_catalogue_rows_that_do_work():
    """Good values and range ends (real runs, drawings, one compare)."""
    rest = _run([i for i in range(len(CASES)) if i not in set(FAST)])
    problems = [p for cmd in [*CLI, ""] for p in _problems(rest, cmd)]
    assert not problems, "\n".join(problems)


def test_every_option_has_a_row():
    """A new command, option or positional argument of ``python -m dem`` must join."""
    from _catalogue import assert_rows_cover

    from dem import cli
    assert_rows_cover(cli.build_parser(), {c: (v[3], v[1]) for c, v in CLI.items()})
