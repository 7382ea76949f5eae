"""Shared helpers for the figure scripts: a headless backend, one style, and
where outputs go: this folder, or ``$FIGURES_OUT`` when set (``make figures``
sets it to ``figures/out/``, which git ignores, for the benchmarks, whose
timings change on every run; the committed benchmark results are written only
by their own make targets)."""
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


def head_on_pair(restitution: float, gap: float = 0.001, **scene_kw) -> tuple[float, float, float]:
    """Collide two 1 mm discs head-on at the reference velocity (1000 radii/s)
    with no gravity, starting ``gap`` diameters apart; returns ``(measured
    restitution, time step, wall seconds)``. ``scene_kw`` go to
    :class:`dem.Scene` (dt, dt_fraction, overlap, integrator...)."""
    import time

    import dem
    r = 0.5e-3
    v0 = 1000 * r
    sc = dem.Scene(n_particles=2, d_min=2 * r, d_max=2 * r, width=0.05, gravity=0.0, gamma=0.0,
                   init_speed=0.0, settle_time=0.0, mu_pp=0.0, mu_pw=0.0, e_pp=restitution,
                   e_pw=restitution, dt_policy="warn", **scene_kw)
    sim = dem.Simulation(sc, samples_per_cycle=1)
    sim.set_state(pos=[[0.02, 0.01], [0.02 + 2 * r * (1 + gap), 0.01]],
                  vel=[[v0 / 2, 0.0], [-v0 / 2, 0.0]])
    t = time.perf_counter()
    steps = 0
    while True:
        sim.step(5, vibrate=False)
        steps += 5
        if sim.contact_count == 0 and steps > 10:
            break
    return (sim.vel[1, 0] - sim.vel[0, 0]) / v0, sim.dt, time.perf_counter() - t
