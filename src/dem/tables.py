"""The thesis's simulation parameter tables (as printed), shipped with the
package as ``dem/data/thesis_tables.toml`` (a copy of ``shared/thesis/tables.toml``)."""
from __future__ import annotations

import tomllib
from functools import lru_cache
from importlib import resources

__all__ = ["thesis_table", "table_names"]


@lru_cache(maxsize=1)
def _all() -> dict:
    text = resources.files("dem").joinpath("data/thesis_tables.toml").read_text()
    return tomllib.loads(text)


def table_names() -> list[str]:
    """Names of the printed tables.

    The simulation tables ``table_2_3`` ... ``table_8_2`` (each also a scene
    preset: :data:`dem.PRESETS`, :meth:`dem.Scene.preset`) and
    ``experiments_2_1``, the bead and lid masses of the shallow-bed
    experiments (Table 2.1), which is data, not a scene.
    """
    return sorted(_all())


def thesis_table(name: str) -> dict:
    """The printed values of one table (SI units), a fresh copy."""
    data = _all()
    if not isinstance(name, str) or name not in data:
        raise ValueError(f"name must be one of {table_names()}, got {name!r}")
    return dict(data[name])
