"""What the two command lines (``python -m bounceball``, ``python -m dem``)
share: a parser whose errors are one line, value parsers that say the allowed
range, output-file checks, and ``run_main``, which turns bad input into exit
code 2 with one line on stderr naming the option (no traceback).

``dem`` imports ``bounceball`` (never the other way round), so this lives here.
"""
from __future__ import annotations

import argparse
import math
import pathlib
import re
import sys
import textwrap
from typing import Callable

__all__ = ["UsageError", "Parser", "doc", "number", "count", "number_list", "gammas",
           "check_output", "use_agg", "run_main"]


class UsageError(Exception):
    """Bad input found by the command line itself (exit code 2)."""


class Parser(argparse.ArgumentParser):
    """argparse with a one-line error (no usage dump) and exit code 2."""

    def error(self, message):
        raise UsageError(f"{message} (see '{self.prog} --help')")


def doc(*paragraphs: str) -> str:
    """Paragraphs wrapped to 78 columns, for ``description=``."""
    return "\n\n".join(textwrap.fill(p, 78) for p in paragraphs)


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
    if (vals.size == 0 or vals.size > MAX_GAMMAS or not np.all(np.isfinite(vals))
            or np.any(vals < 0) or np.any(vals > GAMMA_MAX)):
        raise argparse.ArgumentTypeError(f"values must be finite and in [0, {GAMMA_MAX:g}] "
                                         f"(at most {MAX_GAMMAS}), got {text!r}")
    return vals


def check_output(path: str, suffixes, what: str) -> pathlib.Path:
    """An output file name: one of ``suffixes``, in a folder that exists."""
    p = pathlib.Path(path)
    if p.suffix.lower() not in suffixes:
        raise UsageError(f"{what} must end in {', '.join(suffixes[:-1])}"
                         f"{' or ' if len(suffixes) > 1 else ''}{suffixes[-1]}, got {p.name!r}")
    if not p.parent.is_dir():
        raise UsageError(f"{what}: folder {p.parent} does not exist")
    return p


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


def run_main(parser: argparse.ArgumentParser, prog: str, argv, *,
             bad_input: tuple = (ValueError,),
             failures: Callable[[], tuple] = lambda: (OSError,),
             interrupted: str = "interrupted") -> int:
    """Parse ``argv``, run ``args.func(args)`` and return the exit code: 0 done,
    2 bad input (``UsageError`` or one of ``bad_input``: one line on stderr
    naming the option), 1 a failure of one of ``failures()`` (e.g. a full disk),
    130 interrupted. Anything else is a bug and keeps its traceback."""
    cmd = "?"
    try:
        args = parser.parse_args(argv)
        cmd = args.command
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
