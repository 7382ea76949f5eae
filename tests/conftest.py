import os

from hypothesis import settings

# CI runs the property tests derandomized (same examples every run); locally
# they explore new examples each time.
settings.register_profile("ci", derandomize=True, print_blob=True)
if os.environ.get("CI"):
    settings.load_profile("ci")
