"""The harness of the bad-input catalogues (``tests/*/test_bad_inputs_*.py``; the
rows live with each package, the machinery here):

* :func:`run_isolated`: one child process runs the calls one after the other;
  the parent waits at most ``timeout`` seconds for each, records a hang (and
  restarts the child after it) or a crash (the child died), so one bad call
  cannot take the test session down or stall it;
* the command-line rows: :class:`Opt` (what an option takes), :func:`cli_values`
  (the bad, edge and good values to try for it), :class:`CliCase`, :func:`_with`
  (the base arguments with one option changed) and :func:`_check_cli` (exit code
  2 and one line naming the option, no traceback), for both command lines;
* fresh Matplotlib targets for the plot entry points, and the wrapper that
  calls a plot function and reduces what it drew to a summary the catalogue
  checks.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass
import json
import os
import select
import subprocess
import sys
import tempfile
import time
from pathlib import Path

SRC = str(Path(__file__).resolve().parents[1] / "src")



def new_axes():
    """A fresh small Axes."""
    import matplotlib.pyplot as plt
    return plt.subplots(figsize=(2, 1.5))[1]


def new_figure():
    """A fresh small Figure with one line drawn."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(1, 1))
    ax.plot([0, 1], [0, 1])
    return fig


def drawn_with(summary):
    """Decorator factory: ``drawn_with(summary)(func)`` calls ``func`` and returns
    ``summary`` of its result, closing every figure afterwards."""
    def drawn(func):
        @functools.wraps(func)
        def call(*args, **kwargs):
            import matplotlib.pyplot as plt
            try:
                return summary(func(*args, **kwargs))
            finally:
                plt.close("all")
        if not hasattr(func, "__name__"):
            call.__name__ = "drawn"
        return call
    return drawn


_CHILD = r"""
import json, sys, time, traceback
exec(sys.argv[1])                       # prelude: defines run(i) -> JSON-able dict
print(json.dumps({"ready": True}), flush=True)
for line in sys.stdin:
    i = int(line)
    t = time.perf_counter()
    try:
        out = run(i)
        out.setdefault("status", "returned")
    except BaseException as exc:        # noqa: BLE001 - everything is reported
        out = {"status": "raised", "type": type(exc).__name__, "message": str(exc)}
    out["seconds"] = time.perf_counter() - t
    out["i"] = i
    print(json.dumps(out, default=repr), flush=True)
"""


def run_isolated(prelude: str, n: int, timeout=30.0, startup: float = 300.0) -> list:
    """Run ``run(0) .. run(n-1)`` (defined by ``prelude``) in a child process.

    Returns one dict per call: ``status`` is ``returned``/``raised`` (with the
    child's fields), ``hang`` (no answer within ``timeout`` s, a number or one
    per call; the child is killed and a new one continues) or ``crash`` (the
    child died, e.g. a segmentation fault; ``returncode`` is kept)."""
    limits = [float(timeout)] * n if isinstance(timeout, (int, float)) else list(timeout)
    env = dict(os.environ, PYTHONPATH=SRC + os.pathsep + os.environ.get("PYTHONPATH", ""))
    results: list = [None] * n
    todo = list(range(n))
    while todo:
        with tempfile.TemporaryFile() as err:
            proc = subprocess.Popen([sys.executable, "-c", _CHILD, prelude], stdin=subprocess.PIPE,
                                    stdout=subprocess.PIPE, stderr=err, text=True, env=env)

            def answer(limit):
                ready, _, _ = select.select([proc.stdout], [], [], limit)  # noqa: B023 (called within this iteration)
                if not ready:
                    return None
                line = proc.stdout.readline()  # noqa: B023 (called within this iteration)
                return json.loads(line) if line else {}

            try:
                hello = answer(startup)
                if not hello:
                    err.seek(0)
                    raise RuntimeError(f"isolated child did not start: {err.read()[-2000:]!r}")
                while todo:
                    i = todo[0]
                    t0 = time.perf_counter()
                    proc.stdin.write(f"{i}\n")
                    proc.stdin.flush()
                    out = answer(limits[i])
                    if out is None:
                        results[i] = {"status": "hang", "seconds": time.perf_counter() - t0, "i": i}
                        todo.pop(0)
                        break
                    if out == {}:
                        proc.wait(timeout=10)
                        results[i] = {"status": "crash", "returncode": proc.returncode, "i": i}
                        todo.pop(0)
                        break
                    results[i] = out
                    todo.pop(0)
            finally:
                if proc.poll() is None:
                    proc.kill()
                proc.wait(timeout=10)
    return results


def module_prelude(path: str, name: str, *lines: str) -> str:
    """A :func:`run_isolated` prelude: the child works in a scratch folder
    (removed at its exit) with Matplotlib's Agg backend, imports the catalogue
    file ``path`` as module ``mod`` (``sys.modules[name]``; its folder first on
    ``sys.path``), then runs ``lines``, which define ``run(i)``."""
    return (f"import importlib.util, os, sys, tempfile\n"
            f"import atexit, shutil; os.environ['MPLBACKEND'] = 'Agg'; _d = tempfile.mkdtemp()\n"
            f"os.chdir(_d); atexit.register(shutil.rmtree, _d, True)\n"
            f"sys.path.insert(0, {str(Path(path).parent)!r})\n"
            f"spec = importlib.util.spec_from_file_location({name!r}, {str(path)!r})\n"
            f"mod = importlib.util.module_from_spec(spec); sys.modules[{name!r}] = mod\n"
            f"spec.loader.exec_module(mod)\n" + "".join(f"{line}\n" for line in lines))


# ---------------------------------------------------------------- command-line rows
def parser_options(parser) -> dict:
    """``{command: (options, positionals, required)}`` of a command line's
    ``argparse`` parser: each option by its longest flag (``--help`` left out),
    each positional argument by its name, the options it must be given; for
    the test that every option has a catalogue row."""
    import argparse
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    out = {}
    for cmd, p in sub.choices.items():
        flags = [a for a in p._actions
                 if a.option_strings and not isinstance(a, argparse._HelpAction)]
        out[cmd] = ({max(a.option_strings, key=len) for a in flags},
                    {a.dest for a in p._actions if not a.option_strings},
                    {max(a.option_strings, key=len) for a in flags if a.required})
    return out


def assert_rows_cover(parser, rows: dict) -> dict:
    """Every command, option and positional argument of ``parser`` has a
    catalogue row: ``rows`` is ``{command: (options, positionals)}`` (names as
    :func:`parser_options`). Returns :func:`parser_options` of ``parser``."""
    found = parser_options(parser)
    assert set(found) == set(rows), "commands without catalogue rows"
    for cmd, (options, positional, _) in found.items():
        assert options == set(rows[cmd][0]), (cmd, sorted(options ^ set(rows[cmd][0])))
        assert positional == set(rows[cmd][1]), (cmd, sorted(positional ^ set(rows[cmd][1])))
    return found


TIMEOUT = 30.0  # seconds per case (the slowest valid case takes ~1 s)


@dataclass(frozen=True)
class Opt:
    kind: str                   # number count gammas list choice flag image csv
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    required: bool = False
    try_high: bool = True       # run the upper end itself (False where that is a long job)
    choices: tuple = ()         # the valid values of a choice ("either": some need other options)


def cli_values(opt: Opt):
    """(label, text, expectation) for one option."""
    out = [("empty", "", "raise")]
    if opt.kind == "number":
        out += [("word", "abc", "raise"), ("nan", "nan", "raise"), ("inf", "inf", "raise"),
                ("-inf", "-inf", "raise"), ("overflow", "1e400", "raise"),
                ("two", "1,2", "raise")]
        if opt.low is not None:
            out += [("below", repr(opt.low - 1.0), "raise"),
                    ("low", repr(opt.low), "raise" if opt.low_open else "either")]
        else:
            out.append(("-huge", "-1e300", "either"))
        if opt.high is not None:
            out += [("above", repr(opt.high + 1.0), "raise"), ("huge", "1e300", "raise")]
            if opt.try_high:
                out.append(("high", repr(opt.high), "either"))
        else:
            out.append(("huge", "1e300", "either"))
    elif opt.kind == "count":
        out += [("word", "abc", "raise"), ("float", "1.5", "raise"), ("exp", "1e3", "raise"),
                ("nan", "nan", "raise"), ("below", str(int(opt.low) - 1), "raise"),
                ("very negative", "-" + "9" * 30, "raise"), ("low", str(int(opt.low)), "either")]
        if opt.high is not None:     # the upper end itself would be a long job: not run
            out += [("above", str(int(opt.high) + 1), "raise"), ("huge", "9" * 30, "raise")]
        else:
            out.append(("huge", "9" * 30, "either"))
    elif opt.kind == "gammas":
        out += [("reversed", "3:2:3", "raise"), ("two parts", "2:3", "raise"),
                ("zero count", "2:3:0", "raise"), ("huge count", "2:3:1000000000", "raise"),
                ("words", "a,b", "raise"), ("negative", "-1,2", "raise"), ("nan", "nan", "raise"),
                ("inf", "2:inf:3", "raise"), ("huge", "1e300", "raise"), ("above", "2e6", "raise"),
                ("list", "2,2.5", "ok"), ("one", "2", "ok")]
    elif opt.kind == "list":
        out += [("word", "a", "raise"), ("zero", "0", "raise"), ("negative", "-1", "raise"),
                ("one bad", "0.2,x", "raise"), ("nan", "nan", "raise"), ("inf", "inf", "raise"),
                ("above 2 pi", "7", "raise"), ("commas", ",", "raise"), ("two", "0.1,0.3", "ok")]
    elif opt.kind == "choice":
        out += [("unknown", "colour", "raise"), ("case", "COLOUR", "raise")]
        out += [(f"={c}", c, "either") for c in opt.choices]
    elif opt.kind == "flag":
        out = []                # no value: only "given" and "unknown value" rows below
    elif opt.kind in ("image", "csv"):
        good = "x.png" if opt.kind == "image" else "x.csv"
        out += [("suffix", "x.jpg" if opt.kind == "image" else "x.txt", "raise"),
                ("no suffix", "x", "raise"), ("no folder", f"/no/such/dir/{good}", "raise"),
                ("good", good, "ok")]
        if opt.kind == "image":
            out += [("pdf", "x.pdf", "ok"), ("svg", "x.svg", "ok")]
    else:  # pragma: no cover
        raise TypeError(opt)
    return out


@dataclass(frozen=True)
class CliCase:
    command: str
    option: str
    label: str
    argv: tuple
    expect: str


def _with(base: list, option: str, value) -> list:
    """``base`` with ``option`` set to ``value`` (None: left out); -o is --output."""
    argv, i = [], 0
    while i < len(base):
        name = "--output" if base[i] == "-o" else base[i]
        if name == option:
            i += 2
            continue
        argv.append(base[i])
        i += 1
    if value is not None:
        argv += [option] if value is True else [option, value]
    return argv


def _check_cli(case: CliCase, r: dict) -> str | None:
    if r["status"] != "returned":
        return f"{r['status']}: {r.get('type', '')} {r.get('message', '')}".strip()
    code, err = r["code"], r["stderr"]
    if "Traceback" in err:
        return f"traceback on stderr: {err[-300:]}"
    if case.expect == "ok" or (case.expect == "either" and code == 0):
        return None if code == 0 else f"exit {code}: {err.strip()}"
    if code != 2:
        return f"exit {code} instead of 2: {err.strip()[:300]}"
    lines = [ln for ln in err.splitlines() if ln.strip()]
    if len(lines) != 1:
        return f"{len(lines)} lines on stderr instead of one: {err[:300]}"
    if case.option and case.option not in lines[0]:
        return f"message does not name {case.option}: {lines[0]}"
    return None
