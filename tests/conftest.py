import os
import pathlib
import sys

import pytest
from hypothesis import settings

# The tests live by package (tests/bounceball, tests/dem, tests/docs); the shared helpers
# (scenes, _catalogue, trajectory_hashes) and the catalogues that others import sit here.
TESTS = pathlib.Path(__file__).resolve().parent
for _p in (TESTS, TESTS / "bounceball", TESTS / "dem"):
    if str(_p) not in sys.path:
        sys.path.insert(0, str(_p))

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


# ---------------------------------------------------------------- factories (HOOMD style)
@pytest.fixture
def scene_factory():
    """``scene_factory(kind="shallow", **overrides)``: one of the small scenes of
    tests/scenes.py (``shallow``, ``deep``, ``hopper``, ``lone``)."""
    import scenes
    kinds = {"shallow": scenes.shallow_bed, "deep": scenes.deep_bed,
             "hopper": scenes.hopper_bed, "lone": scenes.lone_discs}

    def make(kind: str = "shallow", **overrides):
        return kinds[kind](**overrides)
    return make


@pytest.fixture
def simulation_factory():
    """``simulation_factory(scene=None, **options)``: a one-thread Simulation
    (default scene: tests/scenes.shallow_bed, 10 samples a cycle)."""
    import scenes
    return scenes.simulation
