"""Figures without pyplot: gantry never selects a matplotlib backend.

Figures are :class:`matplotlib.figure.Figure` objects made directly, not through
``matplotlib.pyplot``: saving one to PNG or SVG uses matplotlib's renderer for
that format, so drawing a report neither needs nor changes the user's backend
(nothing is chosen at import or when gantry draws, and a notebook or GUI session
keeps its own). matplotlib itself is imported only when a figure is drawn (~1 s).
"""

from __future__ import annotations

import io
import os
from pathlib import Path
from typing import Any

#: the micro sign for axis labels and legends
UM = "µm"


def new_figure(*, figsize: tuple[float, float]) -> Any:
    """A new matplotlib Figure of ``figsize`` inches, not registered with pyplot."""
    from matplotlib.figure import Figure

    return Figure(figsize=figsize)


def figure_bytes(fig: Any, fmt: str, *, dpi: int = 120, tight: bool = True) -> bytes:
    """The figure rendered as ``fmt`` ("png", "svg", "pdf", ...)."""
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=dpi, bbox_inches="tight" if tight else None)
    return buf.getvalue()


def save_figure(fig: Any, path: str | os.PathLike[str], *, dpi: int = 120, tight: bool = True) -> Path:
    """Save a figure atomically, format from the file suffix."""
    from gantry.io.results import atomic_write_bytes

    path = Path(path)
    return atomic_write_bytes(path, figure_bytes(fig, path.suffix.lstrip(".") or "png", dpi=dpi, tight=tight))
