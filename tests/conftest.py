import os

from hypothesis import settings

# CI runs the property tests derandomized (same examples every run); locally
# they explore new examples each time.
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")

# One numba thread unless a test asks for more (Simulation(threads=...)): a
# shared or loaded machine makes OpenMP teams wait on each other, and most
# tests are about physics, not speed. The thread tests pass threads= and set
# numba's thread count themselves.
import numba  # noqa: E402

numba.set_num_threads(1)

# No first-compile notice of dem.warmup on stderr (tests check stderr line by
# line, and a fresh clone compiles in the first test that runs the engine); the
# notice's own tests turn it on in their subprocesses. Set before any test
# starts a subprocess, which inherits it.
os.environ.setdefault("DEM_COMPILE_NOTICE", "0")
