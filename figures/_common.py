"""Shared helpers for the figure scripts: a headless backend, one style, and
where outputs go (this folder)."""
from __future__ import annotations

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


def save(fig, name: str) -> pathlib.Path:
    path = HERE / name
    fig.savefig(path, bbox_inches="tight")
    plt.close(fig)
    print(f"wrote {path.relative_to(HERE.parent)}")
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
