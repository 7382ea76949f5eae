"""The validation pages (docs/make_validation.py): generated from the committed
result files and docs/validation/thesis_values.toml, up to date, complete, and
quoting the thesis as it is written.

The quote check needs the thesis text: it looks for ``WASSGREN_THESIS`` (a
path) or ``../shared/seed/000_641d4dd2d1ff1e8c.txt`` beside the repository, and
is skipped without it.
"""
from __future__ import annotations

import os
import pathlib
import re
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "docs"))
import make_validation as mv  # noqa: E402

VERDICTS = {"agrees", "partly", "disagrees", "not reproduced", "not comparable", "no thesis value"}
TV = mv.thesis_values()


def test_pages_and_readme_headline_are_up_to_date():
    stale = [str(p.relative_to(ROOT)) for p in mv.stale()]
    assert not stale, f"run `python docs/make_validation.py`: out of date {stale}"


def test_every_item_has_a_value_function_and_the_fields_a_row_needs():
    ids = [it["id"] for it in TV["item"]]
    assert len(ids) == len(set(ids)), "duplicate ids in thesis_values.toml"
    assert set(ids) == set(mv.OURS), (set(ids) ^ set(mv.OURS))
    for it in TV["item"]:
        assert it["chapter"] in mv.CHAPTERS, it["id"]
        assert it["verdict"] in VERDICTS, it["id"]
        for key in ("item", "what", "thesis", "why", "command"):
            assert it.get(key), (it["id"], key)
        assert "section" in it, it["id"]
    assert {it["chapter"] for it in TV["item"]} | {5} == set(mv.CHAPTERS)


def test_every_chapter_5_number_has_its_section_and_overrides_match_a_number():
    numbers = mv.load("dem_ch5.json")["numbers"]
    items = {c["item"] for c in TV["ch5"]}
    assert {n["item"] for n in numbers} <= items
    keys = {(n["item"], n["quantity"]) for n in numbers}
    for o in TV["ch5_override"]:
        assert (o["item"], o["quantity"]) in keys, o
        assert o["verdict"] in VERDICTS and o["why"], o


def test_every_source_named_on_a_page_exists():
    for path, text in mv.outputs().items():
        for rel in set(re.findall(r"figures/[\w./-]+\.json", text)):
            assert (ROOT / rel).exists(), (path.name, rel)


def test_pages_carry_every_item_and_its_verdict():
    pages = mv.outputs()
    for it in TV["item"]:
        text = pages[mv.OUT / f"chapter_{it['chapter']}.rst"]
        assert mv._cell(it["verdict"] + ": ") in text, it["id"]
    ch5 = pages[mv.OUT / "chapter_5.rst"]
    assert ch5.count("   * - ") == len(mv.load("dem_ch5.json")["numbers"]) + 1


# the review's flagged statements (thesis-fidelity-r3.md section 2) stay corrected
MISQUOTES = ["which convection wins", "mostly in flight", "gives no h0/d = 10",
             "≈ 0.73", "disagrees** on when", "0.27 (Γ − 4) = 0.68, 0.81, 0.95 and"]


SOURCES = [p for p in sorted((ROOT / "docs").glob("**/*.rst"))
           if not {"_build", "_gen", "generated"} & set(p.parts)] + [ROOT / "README.md"]


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_flagged_misquote_comes_back(path):
    text = path.read_text(encoding="utf-8")
    for bad in MISQUOTES:
        assert bad not in text, f"{path.name}: {bad!r}"


# ------------------------------------------------------------------ quotes
def _thesis_text() -> str | None:
    for cand in (os.environ.get("WASSGREN_THESIS"),
                 ROOT.parent / "shared" / "seed" / "000_641d4dd2d1ff1e8c.txt"):
        if cand and pathlib.Path(cand).is_file():
            return pathlib.Path(cand).read_text(encoding="utf-8")
    return None


_SYMBOLS = [(r"\rm", ""), (r"\approx", ""), ("≈", ""), (r"\Gamma", "gamma"), ("Γ", "gamma"),
            (r"\mu", "mu"), ("μ", "mu"), (r"\phi", "phi"), ("φ", "phi"), (r"\pi", "pi"),
            ("π", "pi"), (r"\epsilon", "epsilon"), ("ε", "epsilon"), (r"\lambda", "lambda"),
            ("λ", "lambda"), (r"\Delta", "delta"), ("Δ", "delta")]


def normalise(text: str) -> str:
    """Letters and digits only, LaTeX and Unicode symbols spelled alike, so that
    ``$\\Gamma'_1 \\approx 3.6$`` and ``Γ'_1 ≈ 3.6`` compare equal."""
    for a, b in _SYMBOLS:
        text = text.replace(a, b)
    return re.sub(r"[^a-z0-9]", "", text.lower())


def test_a_made_up_quote_is_not_found():
    text = _thesis_text()
    if text is None:
        pytest.skip("the thesis text is not available (set WASSGREN_THESIS)")
    assert normalise("most of the wall shear acts while the bed is in flight") not in normalise(text)


def test_normalise_spells_latex_and_unicode_alike():
    assert normalise(r"At  $\Gamma = \Gamma'_1 \approx 3.6$  a") == normalise("At Γ = Γ'_1 ≈ 3.6 a")
    assert normalise(r"$\mu_{pp} = 0$") == normalise("μ_pp = 0")


QUOTES = [(it["id"], it["quote"]) for it in TV["item"] if it.get("quote")] + \
         [(c["item"], c["quote"]) for c in TV["ch5"] if c.get("quote")]


@pytest.mark.parametrize("key,quote", QUOTES, ids=[k for k, _ in QUOTES])
def test_quote_is_in_the_thesis(key, quote):
    text = _thesis_text()
    if text is None:
        pytest.skip("the thesis text is not available (set WASSGREN_THESIS)")
    parts = [p for p in re.split(r"\s*\.\.\.\s*", quote) if p]
    thesis = normalise(text)
    for part in parts:
        assert normalise(part) in thesis, f"{key}: not in the thesis: {part!r}"
