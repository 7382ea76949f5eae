"""The example notebooks in notebooks/ run top to bottom on a fresh kernel.

Each notebook keeps its settings in one cell tagged ``parameters`` (the
papermill convention). The default suite executes every notebook with the
smaller settings of ``SMOKE`` below injected after that cell, so that all three
take well under a minute together once numba's cache is warm; ``make
notebooks`` (``pytest -m slow tests/docs/test_notebooks.py``) executes them as
committed. Notebooks run in memory in a scratch directory and are never written
back; the committed files must carry no outputs, so executing one never dirties
git.
"""
from __future__ import annotations

import ast
import os
import pathlib
import time

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]
NOTEBOOKS = sorted((ROOT / "notebooks").glob("*.ipynb"))
TIMEOUT_S = 300          # per cell; shared CI machines are slower than the budget's machine

# the default suite's settings, injected after each notebook's `parameters` cell: every name
# must already be set there (a renamed parameter fails the test instead of being ignored)
SMOKE = {
    "01_bouncing_ball_map": {"N_GAMMA": 80},
    "02_dem_run": {"CYCLES": 8, "START": 2},
    "03_dem_vs_map": {"GAMMAS": [2.0], "CYCLES": 8, "TRANSIENT": 4, "MAP_POINTS": 60},
}

nbformat = pytest.importorskip("nbformat")


def test_there_are_example_notebooks():
    names = [p.stem for p in NOTEBOOKS]
    assert len(names) >= 3, names
    assert sorted(SMOKE) == names, "every notebook needs small settings in SMOKE"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_committed_notebook_is_valid_and_has_no_outputs(path):
    nb = nbformat.read(path, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code, f"{path.name} has no code cell"
    dirty = [i for i, c in enumerate(nb.cells) if c.cell_type == "code"
             and (c.get("outputs") or c.get("execution_count") is not None)]
    assert not dirty, (f"{path.name}: cells {dirty} carry outputs; clear them before committing "
                       "(jupyter nbconvert --clear-output --inplace)")


def _parameters_cell(nb, name):
    cells = [i for i, c in enumerate(nb.cells)
             if c.cell_type == "code" and "parameters" in c.metadata.get("tags", [])]
    assert len(cells) == 1, f"{name}: want exactly one cell tagged 'parameters', found {len(cells)}"
    return cells[0]


def _assigned_names(source):
    names = set()
    for node in ast.parse(source).body:
        if isinstance(node, ast.Assign):
            for target in node.targets:
                names |= {n.id for n in ast.walk(target) if isinstance(n, ast.Name)}
    return names


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_parameters_cell_sets_every_smoke_setting(path):
    nb = nbformat.read(path, as_version=4)
    i = _parameters_cell(nb, path.name)
    missing = set(SMOKE[path.stem]) - _assigned_names(nb.cells[i].source)
    assert not missing, f"{path.name}: the parameters cell does not set {sorted(missing)}"


def _execute(path, tmp_path, monkeypatch, overrides):
    nbclient = pytest.importorskip("nbclient")
    pytest.importorskip("ipykernel")
    # the kernel inherits this environment: the worktree's packages, the kernel's own inline
    # matplotlib backend (figures become PNG outputs), one numba thread
    monkeypatch.setenv("PYTHONPATH", os.pathsep.join([str(ROOT / "src"),
                                                      os.environ.get("PYTHONPATH", "")]))
    monkeypatch.delenv("MPLBACKEND", raising=False)
    monkeypatch.setenv("NUMBA_NUM_THREADS", "1")
    nb = nbformat.read(path, as_version=4)
    if overrides:
        i = _parameters_cell(nb, path.name)
        cell = nbformat.v4.new_code_cell(
            "# injected by tests/docs/test_notebooks.py\n"
            + "\n".join(f"{k} = {v!r}" for k, v in overrides.items()))
        cell.metadata["tags"] = ["injected-parameters"]
        nb.cells.insert(i + 1, cell)
    client = nbclient.NotebookClient(nb, timeout=TIMEOUT_S, kernel_name="python3",
                                     resources={"metadata": {"path": str(tmp_path)}})
    t = time.perf_counter()
    client.execute()                      # raises CellExecutionError naming the failing cell
    seconds = time.perf_counter() - t
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.outputs
              if o.output_type == "error"]
    assert not errors
    images = sum(1 for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
                 if "image/png" in o.get("data", {}))
    assert images >= 1, f"{path.name} drew no figure"
    assert not list(tmp_path.glob("*.ipynb"))
    print(f"{path.name}: {seconds:.1f} s")
    return nb


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes_on_small_settings(path, tmp_path, monkeypatch):
    nb = _execute(path, tmp_path, monkeypatch, SMOKE[path.stem])
    # the injected values were the ones used: the cell after `parameters` ran, without error
    injected = [c for c in nb.cells if "injected-parameters" in c.metadata.get("tags", [])]
    assert len(injected) == 1 and injected[0].execution_count is not None


@pytest.mark.slow
@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_executes_as_committed(path, tmp_path, monkeypatch):
    _execute(path, tmp_path, monkeypatch, {})
