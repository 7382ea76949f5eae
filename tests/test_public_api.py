"""The public API of both packages, and the one rule between them.

Like scipy's ``_lib/tests/test_public_api.py``: the lists below are what a user
may import; a change to them is deliberate (edit the list with the change).
Modules whose name starts with ``_`` (``dem._engine``) are internal.

The rule: no module of one package imports a private name (``_x``) of the
other (``bounceball._checks`` was borrowed by 13 dem modules until issue 25).
"""
from __future__ import annotations

import ast
import importlib
import pathlib

import pytest

SRC = pathlib.Path(__file__).resolve().parents[1] / "src"
PACKAGES = ("bounceball", "dem")

PUBLIC_MODULES = [
    "bounceball", "bounceball.attractor", "bounceball.bifurcation", "bounceball.cli",
    "bounceball.clitools", "bounceball.fixed_points", "bounceball.flight", "bounceball.hopper",
    "bounceball.impact", "bounceball.kinks", "bounceball.mapping", "bounceball.orbit",
    "bounceball.plot", "bounceball.symbolic", "bounceball.units", "bounceball.validation",
    "dem.analysis.crosscheck", "dem.plot.crosscheck", "dem.studies.crosscheck",
    "dem.plot.shallow", "dem.studies.shallow", "bounceball.bench", "dem.bench",
    "dem.bench.engine", "dem.bench.lammps", "dem.bench.accuracy", "dem.bench.sorting",
    "dem.bench.energy", "dem.bench.fields", "dem.bench.instructions", "dem.bench.coldstart",
    "dem.bench.drift",
    "dem.bench.targets", "dem.bench.profile",
    "dem.plot.bench",
    "dem", "dem.analysis", "dem.analysis.compare", "dem.analysis.convection",
    "dem.analysis.convection_thesis", "dem.analysis.recorder", "dem.analysis.trends",
    "dem.analysis.discharge", "dem.analysis.fields", "dem.analysis.measure", "dem.analysis.kinks",
    "dem.analysis.waves", "dem.cli", "dem.constants", "dem.geometry", "dem.hopper", "dem.io",
    "dem.io.bed_state", "dem.io.checkpoint", "dem.io.export", "dem.io.files", "dem.io.lammps",
    "dem.io.snapshot", "dem.io.sweep", "dem.parameters", "dem.plot", "dem.plot.bed",
    "dem.plot.comparison", "dem.plot.convection", "dem.plot.fields", "dem.plot.hopper",
    "dem.plot.probes", "dem.plot.waves", "dem.scene", "dem.simulation", "dem.studies",
    "dem.studies.base", "dem.studies.convection", "dem.studies.flights", "dem.studies.hopper",
    "dem.studies.phase_map", "dem.studies.waves", "dem.studies.kinks", "dem.studies.kink_spacing",
    "dem.tables", "dem.warmup",
]

DEM_ALL = {
    "ContactParameters", "contact_parameters", "time_step", "particle_mass", "particle_inertia",
    "thesis_table", "table_names", "Scene", "PRESETS", "Simulation", "SimulationError",
    "RunResult", "Status", "Drive", "Walls", "box_walls", "measure", "export", "plot",
    "compare", "Comparison", "effective_restitution", "measure_flights", "rest_height",
    "fields", "convection", "waves", "lammps", "hopper", "grid", "run_sweep", "Checkpoint",
    "Snapshots", "BedState", "PhenomenaRecorder", "RunPhenomena", "studies",
}


def _modules(package: str):
    root = SRC / package
    for path in sorted(root.rglob("*.py")):
        rel = path.relative_to(SRC).with_suffix("")
        parts = list(rel.parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        elif parts[-1] == "__main__":
            continue
        yield ".".join(parts), path


def _is_private(dotted: str) -> bool:
    return any(p.startswith("_") for p in dotted.split("."))


def test_public_modules_are_the_listed_ones():
    found = sorted(m for pkg in PACKAGES for m, _ in _modules(pkg) if not _is_private(m))
    assert found == sorted(PUBLIC_MODULES), (
        "public modules changed: update PUBLIC_MODULES deliberately "
        f"(new: {sorted(set(found) - set(PUBLIC_MODULES))}, "
        f"gone: {sorted(set(PUBLIC_MODULES) - set(found))})")


@pytest.mark.parametrize("name", PUBLIC_MODULES)
def test_public_module_imports_and_lists_its_names(name):
    mod = importlib.import_module(name)
    for attr in getattr(mod, "__all__", ()):
        assert hasattr(mod, attr), f"{name}.__all__ names {attr!r}, which it does not define"


def test_dem_all_is_the_listed_api_and_importable():
    import dem
    assert set(dem.__all__) == DEM_ALL
    for name in dem.__all__:
        assert getattr(dem, name) is not None


def _imports(path: pathlib.Path, module: str):
    """(line, imported dotted name) of every import in ``path``, the source of the
    dotted ``module``; relative imports resolved."""
    tree = ast.parse(path.read_text())
    pkg_parts = module.split(".") if path.name == "__init__.py" else module.split(".")[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                yield node.lineno, a.name
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg_parts[: len(pkg_parts) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            yield node.lineno, target
            for a in node.names:
                yield node.lineno, f"{target}.{a.name}"


@pytest.mark.parametrize("package", PACKAGES)
def test_no_private_name_of_the_other_package_is_imported(package):
    others = [p for p in PACKAGES if p != package]
    bad = []
    for name, path in _modules(package):
        for line, target in _imports(path, name):
            top = target.split(".")[0]
            if top in others and _is_private(target):
                bad.append(f"{path.relative_to(SRC)}:{line} imports {target}")
    assert not bad, "\n".join(bad)


def test_the_rule_catches_a_private_import(tmp_path):
    """The check above can fail: imports of bounceball._x, absolute or relative, are found."""
    fake = tmp_path / "probe.py"
    fake.write_text("from bounceball._hidden import thing\nimport bounceball.flight\n"
                    "from ..._secret import x\n")
    hits = [t for _, t in _imports(fake, "dem.analysis.probe") if _is_private(t)]
    assert hits == ["bounceball._hidden", "bounceball._hidden.thing", "_secret", "_secret.x"]
