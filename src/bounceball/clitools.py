"""What the two command lines (``python -m bounceball``, ``python -m dem``)
share: a parser whose errors are one line, commands declared as data
(:class:`Command`, :func:`arg`, :func:`build_parser`: a command table as ASE's
``ase.cli``), value parsers that say the allowed range, output-file checks, and
``run_main``, which turns bad input into exit code 2 with one line on stderr
naming the option (no traceback).

``dem`` imports ``bounceball`` (never the other way round), so this lives here.
"""
from __future__ import annotations

import argparse
import contextlib
import difflib
import math
import os
import pathlib
import re
import sys
import textwrap
from dataclasses import dataclass
from typing import Any, Callable, Iterator

__all__ = ["UsageError", "Parser", "Command", "arg", "build_parser", "doc", "number", "count",
           "number_list", "gammas", "check_output", "check_writable", "output_files",
           "did_you_mean", "use_agg", "run_main"]


class UsageError(Exception):
    """Bad input found by the command line itself (exit code 2)."""


# A value after an option that starts with "-" and a digit (or is -inf/-nan) is a
# value, not an option: argparse's own test takes only plain numbers such as -1 or
# -0.5, so ``--gamma -1:5:10`` or ``--dphi -1,2`` were "expected one argument".
_NEGATIVE_VALUE = re.compile(r"^-(\.?\d|inf|nan)", re.IGNORECASE)


def did_you_mean(word: str, choices) -> str:
    """`` (did you mean 'x'?)`` for the closest of ``choices`` (difflib), or ''."""
    close = difflib.get_close_matches(word, list(choices), n=2, cutoff=0.6)
    if not close:
        return ""
    return " (did you mean " + " or ".join(repr(c) for c in close) + "?)"


class Parser(argparse.ArgumentParser):
    """argparse with a one-line error (no usage dump) and exit code 2, no
    abbreviated options (``--gamma`` is not taken for ``--gamma-max``), values
    that start with a minus sign (``--gamma -1:5:10``), and a "did you mean"
    for an unknown option."""

    def __init__(self, *args, **kwargs):
        kwargs["allow_abbrev"] = False
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = _NEGATIVE_VALUE

    def error(self, message):
        raise UsageError(f"{message} (see '{self.prog} --help')")

    def _command_parser(self, namespace) -> argparse.ArgumentParser:
        sub = next((a for a in self._actions if isinstance(a, argparse._SubParsersAction)), None)
        command = getattr(namespace, sub.dest, None) if sub is not None else None
        if sub is None or command not in sub.choices:
            return self
        return sub.choices[command]

    def parse_args(self, args=None, namespace=None):
        ns, extras = self.parse_known_args(args, namespace)
        if extras:
            parser = self._command_parser(ns)
            options = [o for a in parser._actions for o in a.option_strings if o.startswith("--")]
            hints = "".join(did_you_mean(x.split("=", 1)[0], options)
                            for x in extras if x.startswith("--"))
            parser.error(f"unrecognized arguments: {' '.join(extras)}{hints}")
        return ns


def doc(*paragraphs: str) -> str:
    """Paragraphs wrapped to 78 columns, for ``description=``."""
    return "\n\n".join(textwrap.fill(p, 78) for p in paragraphs)


def arg(*flags: str, **kwargs: Any) -> tuple:
    """One argument of a :class:`Command`, as data: what
    ``parser.add_argument(*flags, **kwargs)`` takes."""
    return flags, kwargs


@dataclass(frozen=True)
class Command:
    """A subcommand declared as data (a row of the command table).

    Parameters
    ----------
    name : str
        What the user types (``dem run``).
    func : callable
        ``func(args) -> exit code``, called with the parsed arguments.
    help : str
        The one line in the command list of ``PROG --help``.
    description : tuple of str
        The paragraphs of ``PROG NAME --help`` (wrapped by :func:`doc`).
    epilog : str, optional
        The examples, printed as written.
    args : tuple
        The arguments, :func:`arg` rows, added in order.
    """

    name: str
    func: Callable
    help: str
    description: tuple
    epilog: str | None = None
    args: tuple = ()


def build_parser(prog: str, description: str, epilog: str, commands) -> Parser:
    """The :class:`Parser` of a command line: ``prog`` with its description and
    epilog (printed as given), and a subcommand for each :class:`Command` of
    ``commands``, in order; the chosen one is ``args.command``, its function
    ``args.func``."""
    fmt = argparse.RawDescriptionHelpFormatter
    ap = Parser(prog=prog, formatter_class=fmt, description=description, epilog=epilog)
    sub = ap.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    sub.required = True
    for c in commands:
        p = sub.add_parser(c.name, formatter_class=fmt, help=c.help,
                           description=doc(*c.description), epilog=c.epilog)
        for flags, kwargs in c.args:
            p.add_argument(*flags, **kwargs)
        p.set_defaults(func=c.func)
    return ap


def _range_text(low, high, low_open) -> str:
    if high is None:
        return "a number" if low is None else f"a number {'>' if low_open else '>='} {low:g}"
    lo = "-inf" if low is None else f"{low:g}"
    return f"a number in {'(' if low_open else '['}{lo}, {high:g}]"


def number(low: float | None = None, high: float | None = None, low_open: bool = False):
    """Parser of one finite number in ``[low, high]`` (``(low, high]`` if ``low_open``)."""
    what = _range_text(low, high, low_open)

    def parse(text):
        try:
            v = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {what}, got {text!r}") from None
        if (not math.isfinite(v) or (low is not None and (v < low or (low_open and v == low)))
                or (high is not None and v > high)):
            raise argparse.ArgumentTypeError(f"must be {what}, got {text!r}")
        return v
    parse.__name__ = "number"
    return parse


def count(low: int, high: int | None = None):
    """Parser of one integer in ``[low, high]``."""
    what = f"an integer >= {low}" if high is None else f"an integer in [{low}, {high}]"

    def parse(text):
        try:
            v = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"must be {what}, got {text!r}") from None
        if v < low or (high is not None and v > high):
            raise argparse.ArgumentTypeError(f"must be {what}, got {text!r}")
        return v
    parse.__name__ = "integer"
    return parse


def number_list(parse_one):
    """Parser of a comma list, each item parsed by ``parse_one``."""
    def parse(text):
        vals = [parse_one(x) for x in text.split(",") if x.strip()]
        if not vals:
            raise argparse.ArgumentTypeError(f"must be a comma list of numbers, got {text!r}")
        return vals
    parse.__name__ = "list"
    return parse


MAX_GAMMAS = 1_000_000
"""Most Gamma values one option accepts."""


def gammas(text: str):
    """Gamma values: ``start:stop:count`` (evenly spaced, both ends included)
    or a comma list ``1.5,2,3``; each finite, in [0, GAMMA_MAX], at most
    ``MAX_GAMMAS`` of them."""
    import numpy as np

    from .validation import GAMMA_MAX
    try:
        if ":" in text:
            parts = text.split(":")
            if len(parts) != 3:
                raise ValueError
            a, b, n = float(parts[0]), float(parts[1]), int(parts[2])
            if not 1 <= n <= MAX_GAMMAS or not (math.isfinite(a) and math.isfinite(b)) or b < a:
                raise ValueError
            vals = np.linspace(a, b, n)
        else:
            vals = np.array([float(x) for x in text.split(",") if x.strip()])
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"must be start:stop:count (e.g. 1:5:1000, stop >= start, 1 <= count <= "
            f"{MAX_GAMMAS}) or a comma list (e.g. 1.5,2,3), got {text!r}") from None
    if vals.size == 0 or vals.size > MAX_GAMMAS:
        raise argparse.ArgumentTypeError(f"must hold 1 to {MAX_GAMMAS} values, got {text!r}")
    if not np.all(np.isfinite(vals)):
        raise argparse.ArgumentTypeError(f"values must be finite, got {text!r}")
    if np.any(vals < 0) or np.any(vals > GAMMA_MAX):
        bad = vals[(vals < 0) | (vals > GAMMA_MAX)][0]
        raise argparse.ArgumentTypeError(f"Gamma must be in [0, {GAMMA_MAX:g}], got {bad:g} "
                                         f"(in {text!r})")
    return vals


def check_output(path: str, suffixes, what: str) -> pathlib.Path:
    """An output file name: one of ``suffixes``, not a folder, in a folder that
    exists and can be written to (checked by creating and removing a scratch
    file there), so that a command fails before its work, not after it."""
    p = pathlib.Path(path)
    if p.suffix.lower() not in suffixes:
        raise UsageError(f"{what} must end in {', '.join(suffixes[:-1])}"
                         f"{' or ' if len(suffixes) > 1 else ''}{suffixes[-1]}, got {p.name!r}")
    return check_writable(p, what)


def check_writable(p: pathlib.Path, what: str) -> pathlib.Path:
    """``p`` can be written as a file (see :func:`check_output`)."""
    folder = p.parent
    if p.is_dir():
        raise UsageError(f"{what}: {p} is a folder, not a file name")
    if not folder.is_dir():
        raise UsageError(f"{what}: folder {folder} does not exist")
    if p.exists() and not os.access(p, os.W_OK):
        raise UsageError(f"{what}: {p} exists and cannot be written")
    import tempfile
    try:
        with tempfile.NamedTemporaryFile(dir=folder, prefix=".write-test-"):
            pass
    except OSError as exc:
        raise UsageError(f"{what}: cannot write into folder {folder} "
                         f"({exc.strerror or type(exc).__name__})") from None
    return p


@contextlib.contextmanager
def output_files(*paths) -> Iterator[None]:
    """Remove the outputs a failed command created or began to rewrite: on any
    exception (a full disk, a file-size limit, Ctrl-C, a failed run), each of
    ``paths`` (None: skipped) that did not exist before, or whose size or
    modification time changed, is deleted, so that no truncated file is left
    under a requested name."""
    def stamp(q: pathlib.Path):
        try:
            st = q.stat()
        except OSError:
            return None
        return (st.st_size, st.st_mtime_ns)
    files = [pathlib.Path(q) for q in paths if q is not None]
    before = {q: stamp(q) for q in files}
    try:
        yield
    except BaseException:
        for q in files:
            now = stamp(q)
            if now is not None and now != before[q] and q.is_file():
                with contextlib.suppress(OSError):
                    q.unlink()
        raise


def use_agg():
    """matplotlib.pyplot on the non-interactive Agg backend (files only)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def _options_of(parser: argparse.ArgumentParser, command: str) -> dict:
    """``{dest: '--option'}`` of one sub-command."""
    sub = next((a for a in parser._actions if isinstance(a, argparse._SubParsersAction)), None)
    p = sub.choices.get(command) if sub is not None else None
    if p is None:
        return {}
    return {a.dest: max(a.option_strings, key=len) for a in p._actions if a.option_strings}


def _message(exc: BaseException, parser, command: str) -> str:
    """First line of a library error; a leading parameter name that is also an
    option of the command is spelled as the option (``velocity0`` -> ``--velocity0``)."""
    text = str(exc).strip()
    msg = text.splitlines()[0] if text else type(exc).__name__
    m = re.match(r"(\w+)\b", msg)
    opt = _options_of(parser, command).get(m.group(1)) if m else None
    return f"{opt}: {msg}" if opt else msg


OUTPUT_OPTIONS = ("output", "csv", "probes", "plot")
"""Destinations of the options that name one output file: a failed command
removes what it wrote there (see :func:`output_files`; checkpoints and sweep
files are kept, they are for resuming)."""


def run_main(parser: argparse.ArgumentParser, prog: str, argv, *,
             bad_input: tuple = (ValueError,),
             failures: Callable[[], tuple] = lambda: (OSError,),
             interrupted: str = "interrupted") -> int:
    """Parse ``argv``, run ``args.func(args)`` and return the exit code: 0 done,
    2 bad input (``UsageError`` or one of ``bad_input``: one line on stderr
    naming the option), 1 a failure of one of ``failures()`` (e.g. a full disk),
    130 interrupted. Anything else is a bug and keeps its traceback. On any
    failure the partial files of ``OUTPUT_OPTIONS`` are removed."""
    cmd = "?"
    try:
        args = parser.parse_args(argv)
        cmd = args.command
        with output_files(*(getattr(args, dest, None) for dest in OUTPUT_OPTIONS)):
            return int(args.func(args) or 0)
    except UsageError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except bad_input as exc:                       # the library's bad-input errors
        print(f"{prog} {cmd}: error: {_message(exc, parser, cmd)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{prog} {cmd}: {interrupted}", file=sys.stderr)
        return 130
    except Exception as exc:
        if isinstance(exc, failures()):
            print(f"{prog} {cmd}: failed: {exc}", file=sys.stderr)
            return 1
        raise
