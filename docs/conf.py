"""Sphinx configuration: API reference from the numpydoc docstrings
(autodoc + autosummary + numpydoc) and a gallery page generated from the
figure scripts (docs/gallery.py). Build: ``make docs`` -> docs/_build/html."""
import os
import pathlib
import sys

DOCS = pathlib.Path(__file__).resolve().parent
ROOT = DOCS.parent
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(DOCS))
os.environ.setdefault("MPLBACKEND", "Agg")

import gallery  # noqa: E402  (docs/gallery.py)
import make_validation  # noqa: E402  (docs/make_validation.py)
import dem  # noqa: E402
from sphinx.ext import autosummary as _autosummary  # noqa: E402

_first_sentence = _autosummary.extract_summary


def _summary(doc, settings):
    """autosummary's one-line summary, but never cut inside an inline literal
    (``(v_j - v_i) . n`` holds a ". "): then the whole first paragraph."""
    text = _first_sentence(doc, settings)
    if text.count("``") % 2 == 0:
        return text
    para: list[str] = []
    for line in doc:
        if not line.strip():
            if para:
                break
            continue
        para.append(line.strip())
    return " ".join(para)


_autosummary.extract_summary = _summary

project = "granular-vibration"
author = "The granular-vibration authors"
copyright = "2026, " + author
release = version = dem.__version__      # single-sourced from pyproject.toml

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.mathjax",
    "numpydoc",
]
templates_path = ["_templates"]
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]
root_doc = "index"

# autodoc / autosummary: one page per module, members as listed in __all__
autosummary_generate = True
autosummary_imported_members = False
autosummary_ignore_module_all = False   # a module's page lists its __all__
autodoc_default_options = {"members": True, "show-inheritance": True}
autodoc_member_order = "bysource"
autodoc_typehints = "none"          # the numpydoc Parameters sections carry the types
autodoc_mock_imports: list[str] = []

# numpydoc: no per-member stub pages (they would need their own toctree)
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_validation_checks: set[str] = set()

# the package's docstrings use :func:`name` for their own functions, resolved by the
# current module; names that cannot be resolved stay plain text
nitpicky = False
suppress_warnings = ["autosummary.import_cycle"]

html_theme = "alabaster"
html_theme_options = {"description": "Vibrated granular beds after Wassgren (1996)",
                      "page_width": "1100px", "sidebar_width": "230px"}
html_static_path: list[str] = []
html_title = "granular-vibration"


def _architecture(path: pathlib.Path) -> None:
    """docs/_gen/architecture.inc: ARCHITECTURE.md shown as text when the file
    exists, a note when it does not (so the build never fails on it)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if (ROOT / "ARCHITECTURE.md").exists():
        text = (".. literalinclude:: ../ARCHITECTURE.md\n"   # relative to docs/architecture.rst
                "   :language: markdown\n")
    else:
        text = "*ARCHITECTURE.md is not in this checkout yet.*\n"
    if not path.exists() or path.read_text() != text:
        path.write_text(text)


def _generate(app):
    gallery.write(DOCS / "_gen" / "gallery.rst")     # from figures/*.py (git-ignored)
    _architecture(DOCS / "_gen" / "architecture.inc")
    make_validation.write_all()     # docs/validation/chapter_*.rst from figures/*.json (committed)


def setup(app):
    app.connect("builder-inited", _generate)
