"""The documentation's own logic: the gallery page (docs/gallery.py) shows
every committed figure, and every image it shows exists. The Sphinx build
itself is ``make docs`` (run by .ci/run)."""
from __future__ import annotations

import pathlib
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "docs"))
import gallery  # noqa: E402


def test_gallery_lists_every_figure_script_with_its_pngs():
    entries = {e["script"]: e for e in gallery.entries()}
    scripts = {p.name for p in (ROOT / "figures").glob("*.py")
               if not p.name.startswith("_") and p.name != "make_all.py"}
    assert set(entries) == scripts
    assert entries["fig_impact_phase.py"]["pngs"] == ["fig_impact_phase_e05.png"]
    assert entries["bench_dem.py"]["pngs"] == ["bench_dem.png"]          # {stem}.png resolved
    assert set(entries["fig_dem_speed_accuracy.py"]["pngs"]) == {"fig_dem_speed_accuracy.png",
                                                                "fig_map_vs_dem_cost.png"}
    for e in entries.values():
        assert e["title"] and e["target"], e["script"]      # a docstring and a make target


def test_gallery_shows_every_committed_png_and_only_existing_ones(tmp_path):
    try:
        tracked = subprocess.run(["git", "ls-files", "figures/*.png"], cwd=ROOT, check=True,
                                 capture_output=True, text=True).stdout.split()
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("needs a git checkout")
    text = gallery.write(tmp_path / "gallery.rst").read_text(encoding="utf-8")
    shown = [line.split("/figures/")[1] for line in text.splitlines()
             if line.startswith(".. figure:: ")]
    top = [p for p in tracked if "/" not in p[len("figures/"):]]   # scripts' own subfolders aside
    assert sorted(shown) == sorted(pathlib.Path(p).name for p in top)
    assert all((ROOT / "figures" / name).exists() for name in shown)
