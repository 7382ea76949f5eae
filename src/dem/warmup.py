"""The first run on a machine: a notice while numba compiles the engine, and
:func:`warm`, which compiles it ahead (``python -m dem warm``, ``make warm``).

The DEM's kernels (:mod:`dem._engine.contact`, :mod:`dem._engine.neighbors`,
:mod:`dem._engine.integrate`) are compiled by numba on first use and cached on disk
(``cache=True``). A cold compile takes minutes; a warm start loads the cache in
about a second. Without a word a first run looks hung, so :func:`notice` (called
when a :class:`dem.Simulation` is made) checks numba's cache index of the time
stepper, and when it holds nothing for this machine prints to stderr what is
compiling, about how long it takes, that it happens once, and where the cache
is; while the compile runs it prints how long it has taken so far and which
function numba is on, and when it is done, the total.

Silence it with the environment variable ``DEM_COMPILE_NOTICE=0`` or
:func:`set_notice` (``False``). The cache is numba's: ``NUMBA_CACHE_DIR`` if
set, else ``__pycache__`` beside the sources; deleting it (or editing the
engine's sources) makes the next run compile again.
"""
from __future__ import annotations

import os
import sys
import threading
import time
from typing import IO, Any

__all__ = ["notice", "set_notice", "is_cold", "cache_dir", "warm", "COLD_MINUTES", "ENV"]

ENV = "DEM_COMPILE_NOTICE"
"""Environment variable: ``0`` (or ``off``, ``no``, ``false``) silences :func:`notice`."""

COLD_MINUTES = "half a minute (an idle machine) to 2 (a busy one)"
"""How long a cold compile takes, in minutes, as the notice says: 26 s of wall
time on this idle 2-core machine (``compile`` of ``figures/bench_dem.json``,
2026-12-24), about 1 min at load 6 (``figures/bench_compile_ab_issue28_item6.json``).
Issue 28 (items 3 and 6: one kernel set for frictional and frictionless
scenes, fewer parallel kernels, the per-step wrappers inlined, then no C or
unneeded CPython wrappers and one call site per per-step kernel) took it
from 87 s of CPU time to 41 s, then to 30 s at that load. Before issue 28's
first fewer specialisations it took 7.7 min of wall time at load 12."""

_TICK = 20.0                  # seconds between "still compiling" lines
_enabled: bool | None = None  # None: follow the environment
_announced = False            # one notice per process


def set_notice(enabled: bool | None) -> None:
    """Turn the first-compile notice on or off for this process (``None``:
    follow ``DEM_COMPILE_NOTICE`` again)."""
    global _enabled
    if enabled is not None and not isinstance(enabled, bool):
        raise TypeError(f"enabled must be True, False or None, got {enabled!r}")
    _enabled = enabled


def _notice_on() -> bool:
    if _enabled is not None:
        return _enabled
    return os.environ.get(ENV, "1").strip().lower() not in ("0", "off", "no", "false")


def _stepper():
    from ._engine.integrate import run_steps
    return run_steps


def cache_dir() -> str:
    """The folder numba caches the engine's kernels in."""
    try:
        return str(_stepper()._cache._cache_path)
    except AttributeError:                      # another numba's internals
        import numba
        return (getattr(numba.config, "CACHE_DIR", "")
                or os.path.join(os.path.dirname(__file__), "__pycache__"))


def is_cold() -> bool | None:
    """Whether the time stepper must be compiled: True if numba's cache holds
    no compiled version of it for this machine and these sources, False if it
    does or it is already compiled in this process, None if numba's cache
    cannot be read (another numba version's internals)."""
    disp = _stepper()
    if disp.overloads:
        return False
    try:
        index = disp._cache._cache_file._load_index()     # {} if stale or missing
        magic = disp.targetctx.codegen().magic_tuple()
        return not any(key[1] == magic for key in index)
    except Exception:                                      # noqa: BLE001 - a private API
        return None


def _compiling(thread_id: int) -> str | None:
    """The dem function numba is compiling in thread ``thread_id``, if any
    (read from that thread's stack: a ``Dispatcher.compile`` frame)."""
    frame = sys._current_frames().get(thread_id)
    names = []                                             # innermost first
    while frame is not None:
        code = frame.f_code
        if code.co_name == "compile" and "numba" in code.co_filename:
            py_func = getattr(frame.f_locals.get("self"), "py_func", None)
            if py_func is not None:
                names.append(f"{py_func.__module__}.{py_func.__qualname__}")
        frame = frame.f_back
    ours = [n for n in names if n.startswith("dem.")]      # not numba's own helpers
    return ours[0] if ours else (names[-1] if names else None)


def _watch(thread_id: int, start: float, stream: IO[str]) -> None:
    """Print progress until the stepper is compiled (and numba is idle)."""
    stepper = _stepper()
    last_print = start
    deadline = start + 3600.0
    while time.monotonic() < deadline:
        time.sleep(0.5)
        if thread_id not in sys._current_frames():        # the thread ended
            return
        doing = _compiling(thread_id)
        now = time.monotonic()
        if doing is None and stepper.overloads:
            print(f"dem: compiled in {now - start:.0f} s and cached in {cache_dir()}; "
                  f"later runs start in about a second", file=stream, flush=True)
            return
        if doing is not None and now - last_print >= _TICK:
            last_print = now
            print(f"dem: still compiling ({doing}), {now - start:.0f} s so far",
                  file=stream, flush=True)


def notice(stream: IO[str] | None = None) -> bool:
    """Announce a cold compile (see the module docstring); called by
    :class:`dem.Simulation` before the engine first runs. Once per process;
    returns whether it printed."""
    global _announced
    if _announced or not _notice_on():
        return False
    _announced = True
    if not is_cold():
        return False
    stream = sys.stderr if stream is None else stream
    print(f"dem: compiling the DEM engine's numba kernels (contact forces, neighbour lists, "
          f"time stepper) for the first time: about {COLD_MINUTES} min, once per machine; "
          f"later runs load them from the cache in {cache_dir()}. Compile ahead with "
          f"'make warm' or 'python -m dem warm'; silence this note with {ENV}=0.",
          file=stream, flush=True)
    threading.Thread(target=_watch, args=(threading.get_ident(), time.monotonic(), stream),
                     name="dem-compile-notice", daemon=True).start()
    return True


def _beds() -> list[tuple[str, Any]]:
    """Tiny beds that between them reach every compiled specialisation."""
    from .scene import Scene
    small: dict[str, Any] = dict(n_particles=12, width=0.006, settle_time=0.002, gamma=2.0)
    return [("frictionless, periodic (e.g. Table 4.1)",
             Scene(**small, mu_pp=0.0, mu_pw=0.0, lateral="periodic")),
            ("with friction and side walls (e.g. Table 2.3)", Scene(**small)),
            ("velocity Verlet", Scene(**small, integrator="verlet"))]


def warm(threads: int | None = None, stream: IO[str] | None = None) -> float:
    """Compile the engine's kernels into numba's cache now (a few tiny runs,
    with and without friction, and a spatial sort); returns the seconds it
    took. Cheap when the cache is warm (each run then loads in a moment)."""
    from .simulation import Simulation
    stream = sys.stderr if stream is None else stream
    cold = is_cold()
    print(f"dem warm: {'compiling' if cold or cold is None else 'checking'} the numba "
          f"kernels into {cache_dir()}"
          + (f" (about {COLD_MINUTES} min, once per machine)" if cold else
             " (already compiled: seconds)"), file=stream, flush=True)
    before = _enabled
    set_notice(False)
    start = time.monotonic()
    try:
        beds = _beds()
        for k, (label, scene) in enumerate(beds, 1):
            t0 = time.monotonic()
            sim = Simulation(scene, samples_per_cycle=4, threads=threads, sort_every=1)
            sim.run(0.05, progress=False)
            sim.sort()
            print(f"dem warm: {k}/{len(beds)} {label}: {time.monotonic() - t0:.0f} s",
                  file=stream, flush=True)
    finally:
        set_notice(before)
    total = time.monotonic() - start
    print(f"dem warm: done in {total:.0f} s; the kernels are cached in {cache_dir()}",
          file=stream, flush=True)
    return total
