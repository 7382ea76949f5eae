"""Helpers shared by the bad-input catalogues (``tests/test_bad_inputs_*.py``):
fresh Matplotlib targets for the plot entry points, and the wrapper that calls
a plot function and reduces what it drew to a summary the catalogue checks."""
from __future__ import annotations

import functools


def new_axes():
    """A fresh small Axes."""
    import matplotlib.pyplot as plt
    return plt.subplots(figsize=(2, 1.5))[1]


def new_figure():
    """A fresh small Figure with one line drawn."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(1, 1))
    ax.plot([0, 1], [0, 1])
    return fig


def drawn_with(summary):
    """Decorator factory: ``drawn_with(summary)(func)`` calls ``func`` and returns
    ``summary`` of its result, closing every figure afterwards."""
    def drawn(func):
        @functools.wraps(func)
        def call(*args, **kwargs):
            import matplotlib.pyplot as plt
            try:
                return summary(func(*args, **kwargs))
            finally:
                plt.close("all")
        if not hasattr(func, "__name__"):
            call.__name__ = "drawn"
        return call
    return drawn
