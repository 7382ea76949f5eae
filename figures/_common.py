"""Shared helpers for the figure scripts: a headless backend, one style, and
where outputs go: this folder, or ``$FIGURES_OUT`` when set (``make figures``
sets it to ``figures/out/``, which git ignores, for the benchmarks, whose
timings change on every run; the committed benchmark results are written only
by their own make targets)."""
from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
plt.rcParams.update({"figure.dpi": 110, "savefig.dpi": 130, "font.size": 9,
                     "axes.grid": True, "grid.alpha": 0.3})


OUT_ENV = "FIGURES_OUT"


def output_dir() -> pathlib.Path:
    """The folder outputs go to: ``$FIGURES_OUT`` if set (created), else ``figures/``."""
    out = pathlib.Path(os.environ.get(OUT_ENV) or HERE)
    out.mkdir(parents=True, exist_ok=True)
    return out


def set_output_dir(folder) -> None:
    """``--out FOLDER`` of the benchmark scripts: later :func:`save` calls and
    benchmark files go there (None: leave the current choice)."""
    if folder is not None:
        os.environ[OUT_ENV] = str(folder)


def write_json(path: pathlib.Path, data: dict) -> None:
    """``data`` as indented JSON (numpy scalars as floats, NaN kept) at ``path``."""
    path.write_text(json.dumps(data, indent=1, default=float) + "\n")
    print(f"wrote {path}")


def save(fig, name: str) -> pathlib.Path:
    path = output_dir() / name
    fig.savefig(path, bbox_inches="tight", metadata={"Software": None})  # reruns: same bytes
    plt.close(fig)
    print(f"wrote {os.path.relpath(path, HERE.parent)}")
    return path


def compile_time(code: str) -> dict:
    """Run ``code`` (which prints its own elapsed seconds) twice in fresh
    interpreters sharing an empty numba cache: the first run compiles, the
    second loads from the cache."""
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for label in ("cold_compile_s", "cached_load_s"):
            r = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                               text=True, check=True)
            out[label] = float(r.stdout.strip().splitlines()[-1])
    return out


def other_commit(root, commit: str) -> tuple[str, str]:
    """``(HEAD, commit)`` of the repository at ``root`` as full hashes, for the
    A/B scripts (``--commit`` names the other engine); exits with a message if
    ``commit`` is not one of its commits."""
    import subprocess
    rev = subprocess.run(["git", "-C", str(root), "rev-parse", "--verify", commit + "^{commit}"],
                         capture_output=True, text=True)
    if rev.returncode != 0:
        raise SystemExit(f"--commit {commit!r} is not a commit of {root}")
    head = subprocess.run(["git", "-C", str(root), "rev-parse", "HEAD"], capture_output=True,
                          text=True).stdout.strip()
    return head, rev.stdout.strip()
