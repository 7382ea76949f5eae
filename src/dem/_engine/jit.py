"""How the engine's kernels are compiled: :func:`kernel`, numba's ``njit``
with the options that keep a cold compile short (issue 28, item 6), and
:func:`python_entry`, a Python-callable compilation of an internal kernel
for tests and profiles.

numba builds two wrappers around every function it compiles: a CPython entry
point (unboxing each argument from a Python object: sizeable for the
kernels that take 20-30 arrays) and a C callback wrapper (used only when the
function is passed as a first-class function value, which the engine never
does). Each is lowered, optimised and turned into machine code on a cold
compile, so :func:`kernel` drops the C wrapper of every kernel and the
CPython entry point of the kernels that only other kernels call (they call
the compiled function directly). Without them a cold compile of the engine
took 30.1 s of CPU against 35.3 s (a scratch A/B, medians of 4 interleaved
runs at load 6-7); with the fewer inlined call sites of issue 28's second
stage, 29.9 s against 37.3 s for the engine before
(``figures/bench_compile_ab_issue28_item6.json``). The wrappers do no
arithmetic: the trajectories are bitwise the same
(``tests/trajectory_hashes.py``).

``parallel="prange"`` turns only the explicit ``prange`` loops into
parallel regions, not the array allocations (``np.zeros``, ``np.empty``)
of a parallel kernel, which numba would otherwise turn into parallel loops
of their own: each is a separately compiled region.
"""
from __future__ import annotations

import types
from typing import Any

from numba import njit as _njit

__all__ = ["kernel", "python_entry", "prange_only"]

njit: Any = _njit      # (numba's stubs do not list the wrapper options)


def prange_only() -> dict:
    """numba's ``parallel`` option for parallel ``prange`` loops only (a
    fresh dict on every call: numba consumes it)."""
    return {"comprehension": False, "reduction": False, "inplace_binop": False,
            "setitem": False, "numpy": False, "stencil": False}


def kernel(*, python: bool = False, **options: Any):
    """``numba.njit(cache=True, **options)`` for an engine kernel, without
    the C callback wrapper, and without the CPython entry point unless
    ``python`` (a kernel that Python code calls: the time stepper, the list
    builds). ``parallel="prange"`` stands for :func:`prange_only`.
    :func:`python_entry` gives tests and profiles a Python-callable copy of
    a kernel compiled without the entry point."""
    if options.get("parallel") == "prange":
        options["parallel"] = prange_only()
    return njit(cache=True, no_cfunc_wrapper=True, no_cpython_wrapper=not python, **options)


_ENTRIES: dict = {}
_OPTIONS = ("error_model", "parallel", "inline", "fastmath", "boundscheck")


def python_entry(dispatcher):
    """A Python-callable compilation of an engine kernel that has no CPython
    entry point (:func:`kernel`): the same function and options, with the
    entry point, cached under its own name (``<qualname>__python``: numba's
    cache keys on the function's name and code, not its options). For tests
    and profiles; the engine itself never calls it."""
    if not hasattr(dispatcher, "py_func"):
        raise TypeError(f"dispatcher must be a numba kernel, got {dispatcher!r}")
    f = dispatcher.py_func
    if f not in _ENTRIES:
        g = types.FunctionType(f.__code__, f.__globals__, f.__name__, f.__defaults__,
                               f.__closure__)
        g.__qualname__ = f.__qualname__ + "__python"
        g.__module__ = f.__module__
        g.__doc__ = f.__doc__
        opts = {k: v for k, v in dispatcher.targetoptions.items() if k in _OPTIONS}
        if isinstance(opts.get("parallel"), dict):      # consumed by numba: rebuild it
            opts["parallel"] = prange_only()
        _ENTRIES[f] = njit(cache=True, **opts)(g)
    return _ENTRIES[f]
