"""The README as a new user meets it: every ```python block runs as pasted, and
every `make` target it names exists.

* Each ```python block runs alone in a fresh interpreter (nothing carried over
  from the block before, as when pasted into a new session), in a scratch
  folder (files the block writes land there), with a timeout.
* A block preceded by the HTML comment ``<!-- skip-test -->`` is not run
  (for a block that needs a cluster, LAMMPS or hours); say in the README why.
* ``<!-- test-timeout: N -->`` before a block raises its timeout to N seconds
  (default ``DEFAULT_TIMEOUT``): the README should say how long the block takes.
* ``make X`` in an inline code span or a shell block must be a Makefile target.

``README_TEST_PATH=other.md pytest tests/docs/test_readme.py`` checks another file
(a draft of the README) the same way.
"""
from __future__ import annotations

import dataclasses
import os
import pathlib
import re
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
README = pathlib.Path(os.environ.get("README_TEST_PATH") or ROOT / "README.md")
MAKEFILE = ROOT / "Makefile"
DEFAULT_TIMEOUT = 120.0      # seconds per block; shared 2-core machines run slower than a laptop

FENCE = re.compile(r"^```(\w*)[^\n]*\n(.*?)^```[ \t]*$", re.S | re.M)
DIRECTIVE = re.compile(r"<!--\s*(skip-test|test-timeout:\s*([0-9.]+))\s*-->")


@dataclasses.dataclass(frozen=True)
class Block:
    lang: str
    code: str
    line: int               # line of the opening fence (1-based)
    skip: bool
    timeout: float


def parse_blocks(text: str) -> list[Block]:
    """Fenced code blocks with the directives in the HTML comments just above
    them (only blank lines and comments may stand between)."""
    blocks = []
    for m in FENCE.finditer(text):
        before = text[:m.start()].rstrip("\n").splitlines()
        skip, timeout = False, DEFAULT_TIMEOUT
        for raw in reversed(before):
            line = raw.strip()
            if not line:
                continue
            d = DIRECTIVE.fullmatch(line)
            if d is None:
                break
            if d.group(1) == "skip-test":
                skip = True
            else:
                timeout = float(d.group(2))
        blocks.append(Block(m.group(1).lower(), m.group(2), text.count("\n", 0, m.start()) + 1,
                            skip, timeout))
    return blocks


def make_targets_named(text: str) -> set[str]:
    """Targets of ``make X`` in inline code spans and in shell blocks."""
    names = set()
    shell = [b.code for b in parse_blocks(text) if b.lang in ("", "sh", "bash", "shell", "console")]
    prose = FENCE.sub("", text)
    spans = re.findall(r"`([^`\n]+)`", prose)
    for chunk in spans + shell:
        for m in re.finditer(r"(?:^|[\s;&|(])make\s+((?:-\S+\s+)*)([A-Za-z0-9_.-]+)", chunk):
            names.add(m.group(2))
    return names


def makefile_targets(text: str) -> set[str]:
    targets = set()
    for line in text.splitlines():
        m = re.match(r"^([A-Za-z0-9_. -]+?)\s*::?(?!=)", line)
        if m and not line.startswith("\t"):
            targets.update(t for t in m.group(1).split() if not t.startswith("."))
    return targets


TEXT = README.read_text(encoding="utf-8")
PY_BLOCKS = [b for b in parse_blocks(TEXT) if b.lang in ("python", "py", "python3")]


def test_readme_has_python_blocks():
    assert PY_BLOCKS, f"{README} has no ```python block to check"


@pytest.mark.parametrize("block", PY_BLOCKS, ids=[f"line{b.line}" for b in PY_BLOCKS])
def test_python_block_runs_as_pasted(block, tmp_path):
    if block.skip:
        pytest.skip(f"marked <!-- skip-test --> at README line {block.line}")
    env = dict(os.environ, MPLBACKEND="Agg",
               PYTHONPATH=os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]))
    try:
        r = subprocess.run([sys.executable, "-c", block.code], cwd=tmp_path, env=env,
                           capture_output=True, text=True, timeout=block.timeout)
    except subprocess.TimeoutExpired:
        pytest.fail(f"README block at line {block.line} took longer than {block.timeout:g} s "
                    "(shrink it, or mark it <!-- test-timeout: N --> and say in the README "
                    "how long it takes)")
    assert r.returncode == 0, (f"README block at line {block.line} failed "
                               f"(exit {r.returncode}):\n{r.stderr[-3000:]}")


def test_every_make_target_named_exists():
    named = make_targets_named(TEXT)
    assert {"figures", "test"} <= named, "the README must name `make figures` and `make test`"
    missing = sorted(named - makefile_targets(MAKEFILE.read_text()))
    assert not missing, f"README names make targets that the Makefile lacks: {missing}"


MAX_LINES = 250


def test_readme_is_a_short_guide():
    n = TEXT.count("\n")
    assert n <= MAX_LINES, f"{README.name} has {n} lines; results and history belong in docs/"


def test_relative_links_point_at_files():
    """[text](path) links that are not URLs name files of the repository."""
    missing = [t for t in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", FENCE.sub("", TEXT))
               if "://" not in t and not (README.parent / t).exists()]
    assert not missing, f"{README.name} links to missing files: {missing}"


# ------------------------------------------------------------------ the parser itself
def test_parser_on_a_known_text():
    text = ("intro `make figures` and `make -j2 test`\n\n"
            "```python\nprint(1)\n```\n\n"
            "<!-- skip-test -->\n```python\nraise SystemExit(1)\n```\n"
            "<!-- test-timeout: 300 -->\n\n```py\nx = 2\n```\n"
            "```sh\nmake docs  # build\ncd x && make lint\n```\n"
            "text that says make sure, outside code\n")
    blocks = parse_blocks(text)
    assert [(b.lang, b.skip, b.timeout) for b in blocks] == [
        ("python", False, DEFAULT_TIMEOUT), ("python", True, DEFAULT_TIMEOUT),
        ("py", False, 300.0), ("sh", False, DEFAULT_TIMEOUT)]
    assert blocks[0].code == "print(1)\n" and blocks[0].line == 3
    assert make_targets_named(text) == {"figures", "test", "docs", "lint"}
    assert makefile_targets(".PHONY: a b\nx: y\n\tcmd: not\nV := 1\nz w: q\n") == {"x", "z", "w"}
