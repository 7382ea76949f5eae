"""`make figures` must leave `git status` clean on a fresh clone.

The rule (figures/make_all.py): paper figures are rewritten in place with the
same bytes; everything timing-based goes to the git-ignored figures/out/; the
committed benchmark results are written only by their own make targets.
These checks are static or cheap; ``make check-clean`` runs the real thing
(``make figures``, then compares ``git status`` and the diff before and after).
"""
from __future__ import annotations

import ast
import importlib.util
import os
import pathlib
import shutil
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
FIGURES = ROOT / "figures"
GIT = shutil.which("git")


def _make_all():
    spec = importlib.util.spec_from_file_location("make_all", FIGURES / "make_all.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def _in_git_checkout() -> bool:
    return GIT is not None and subprocess.run(
        [GIT, "rev-parse", "--is-inside-work-tree"], cwd=ROOT, capture_output=True,
        text=True).stdout.strip() == "true"


needs_git = pytest.mark.skipif(not _in_git_checkout(), reason="needs a git checkout")


def _ignored(path: pathlib.Path) -> bool:
    return subprocess.run([GIT, "check-ignore", "-q", str(path)], cwd=ROOT).returncode == 0


def _tracked(path: pathlib.Path) -> bool:
    return subprocess.run([GIT, "ls-files", "--error-unmatch", str(path)], cwd=ROOT,
                          capture_output=True).returncode == 0


def _writes(script: pathlib.Path) -> dict:
    """What a script writes, read from its source: PNG names given to save()
    and whether it writes any other file (write_text, to_csv, to_json, ...)."""
    tree = ast.parse(script.read_text(encoding="utf-8"))
    pngs, other = [], []
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            f = node.func
            name = f.attr if isinstance(f, ast.Attribute) else getattr(f, "id", "")
            if name == "save" and len(node.args) >= 2:
                a = node.args[1]
                pngs.append(a.value if isinstance(a, ast.Constant) else ast.unparse(a))
            elif name in ("write_text", "write_bytes", "to_csv", "to_json", "to_parquet",
                          "savefig", "to_netcdf", "open"):
                other.append(name)
    return {"pngs": pngs, "other": other}


def test_make_all_runs_every_paper_figure_and_benchmark_it_lists():
    ma = _make_all()
    jobs = ma.jobs()
    assert [j[0] for j in jobs] == ma.FIGURES + [b[0] for b in ma.BENCHMARKS]
    for name, _, _ in jobs:
        assert (FIGURES / name).exists(), name
    assert ma.OUT == FIGURES / "out"


def test_paper_figures_write_only_pngs_through_save():
    """A paper figure script writes nothing but PNGs via _common.save (which
    strips the software stamp); another file would need its own rule."""
    ma = _make_all()
    for name in ma.FIGURES:
        w = _writes(FIGURES / name)
        assert w["pngs"] and all(p.endswith(".png") for p in w["pngs"]), (name, w)
        assert not w["other"], (name, w)


@needs_git
def test_paper_figures_are_committed_and_benchmark_outputs_are_ignored():
    ma = _make_all()
    for name, args, folder in ma.jobs():
        if folder == FIGURES:       # rewritten in place: must be deterministic and tracked
            for png in _writes(FIGURES / name)["pngs"]:
                assert _tracked(FIGURES / png), f"{png} (from {name}) is not committed"
        else:                       # timing-based: only into an ignored folder
            assert args[-2:] == ["--out", str(folder)], (name, args)
            assert _ignored(folder / "probe.json"), f"{folder} is not git-ignored"
    # the quick benchmark is never committed; the reference results are
    for stale in ("bench_dem_quick.json", "bench_dem_quick.csv", "bench_dem_quick.png"):
        assert not _tracked(FIGURES / stale), stale
    for ref in ("bench_impact_solver.json", "bench_dem.json", "bench_dem_energy.json"):
        assert _tracked(FIGURES / ref), ref


def test_benchmarks_write_where_they_are_told(tmp_path, monkeypatch):
    """_common.output_dir() follows $FIGURES_OUT and --out; save() writes there."""
    sys.path.insert(0, str(FIGURES))
    try:
        import _common
    finally:
        sys.path.remove(str(FIGURES))
    import matplotlib.pyplot as plt
    monkeypatch.delenv(_common.OUT_ENV, raising=False)
    assert _common.output_dir() == FIGURES
    _common.set_output_dir(tmp_path / "out")
    assert os.environ[_common.OUT_ENV] == str(tmp_path / "out")
    fig, ax = plt.subplots(figsize=(2, 2))
    ax.plot([0, 1], [1, 0])
    path = _common.save(fig, "probe.png")
    assert path == tmp_path / "out" / "probe.png" and path.read_bytes()[:4] == b"\x89PNG"
    for script in ("bench_impact_solver.py", "bench_dem.py", "bench_dem_energy.py"):
        src = (FIGURES / script).read_text(encoding="utf-8")
        assert "set_output_dir(args.out)" in src and "HERE /" not in src, script


def test_a_paper_figure_reruns_to_the_same_bytes(tmp_path):
    """fig_8_6_hopper twice in fresh interpreters: identical PNG bytes (the
    software stamp stripped, no dates, no random state)."""
    env = dict(os.environ, MPLBACKEND="Agg",
               PYTHONPATH=os.pathsep.join([str(ROOT / "src"), os.environ.get("PYTHONPATH", "")]))
    out = []
    for k in range(2):
        env["FIGURES_OUT"] = str(tmp_path / str(k))
        subprocess.run([sys.executable, str(FIGURES / "fig_8_6_hopper.py")], env=env, check=True,
                       capture_output=True, timeout=120)
        out.append((tmp_path / str(k) / "fig_8_6_hopper.png").read_bytes())
    assert out[0] == out[1]
