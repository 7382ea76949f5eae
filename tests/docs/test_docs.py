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


# ------------------------------------------------------------------ pages and the API reference
def _public_modules(package: str) -> set[str]:
    """Every importable module of a package whose dotted path has no _private part."""
    base = ROOT / "src"
    names = set()
    for path in (base / package).rglob("*.py"):
        parts = list(path.relative_to(base).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        if any(p.startswith("_") for p in parts) or parts[-1] == "__main__":
            continue
        names.add(".".join(parts))
    return names


def test_api_reference_lists_every_public_module():
    text = (ROOT / "docs" / "api" / "index.rst").read_text(encoding="utf-8")
    listed = {line.strip() for line in text.splitlines() if line.startswith("   ")
              and not line.strip().startswith(":")}
    missing = sorted((_public_modules("dem") | _public_modules("bounceball")) - listed)
    assert not missing, f"docs/api/index.rst lacks {missing}"
    assert "dem.io.lammps" in listed


def _toctree(path: pathlib.Path) -> set[str]:
    lines = path.read_text(encoding="utf-8").splitlines()
    return {ln.strip() for ln in lines if ln.startswith("   ") and ln.strip()
            and not ln.strip().startswith(":")}


@pytest.mark.parametrize("folder", ["guide", "validation"])
def test_every_page_of_a_folder_is_in_its_toctree(folder):
    pages = {p.stem for p in (ROOT / "docs" / folder).glob("*.rst") if p.stem != "index"}
    assert pages, folder
    assert pages <= _toctree(ROOT / "docs" / folder / "index.rst")


def test_index_links_guide_validation_architecture_and_changelog():
    toc = _toctree(ROOT / "docs" / "index.rst")
    assert {"guide/index", "validation/index", "api/index", "architecture", "changelog"} <= toc
