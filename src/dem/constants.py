"""Constants of :mod:`dem`, one definition each, shared with :mod:`bounceball`
(whose :mod:`bounceball.units` is where SI meets the dimensionless map)."""
from __future__ import annotations

from bounceball.units import G_STANDARD, TWO_PI

__all__ = ["G_STANDARD", "TWO_PI"]
