"""Lazy matplotlib import shared by the picture modules (matplotlib is optional)."""
from __future__ import annotations

import sys
from typing import Any

from ..diagnostics import Diagnostic, GraphrtError


class MissingDependency(GraphrtError):
    """An optional package needed for this picture is not installed."""


def pyplot() -> Any:
    """`matplotlib.pyplot` with the non-interactive Agg backend, or `MissingDependency`."""
    try:
        import matplotlib
    except ImportError:
        raise MissingDependency(Diagnostic(
            code="missing-dependency",
            message="this picture needs matplotlib, which is not installed",
            hint="pip install 'graphrt[plot]', or write .svg/.dot with `graphrt draw`")) from None
    if "matplotlib.pyplot" not in sys.modules:   # files only: never open a window
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt
