"""The harness of the bad-input catalogues (``tests/*/test_bad_inputs_*.py``; the
rows live with each package, the machinery here):

* :func:`run_isolated`: one child process runs the calls one after the other;
  the parent waits at most ``timeout`` seconds for each, records a hang (and
  restarts the child after it) or a crash (the child died), so one bad call
  cannot take the test session down or stall it;
* fresh Matplotlib targets for the plot entry points, and the wrapper that
  calls a plot function and reduces what it drew to a summary the catalogue
  checks.
"""
from __future__ import annotations

import functools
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


def run_isolated(prelude: str, n: int, timeout: float = 30.0, startup: float = 300.0) -> list:
    """Run ``run(0) .. run(n-1)`` (defined by ``prelude``) in a child process.

    Returns one dict per call: ``status`` is ``returned``/``raised`` (with the
    child's fields), ``hang`` (no answer within ``timeout`` s; the child is
    killed and a new one continues) or ``crash`` (the child died, e.g. a
    segmentation fault; ``returncode`` is kept)."""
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
                    out = answer(timeout)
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
