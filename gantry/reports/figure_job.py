"""The plan of one report figure (:class:`FigureJob`), shared by :mod:`gantry.reports.figures` (the bar
charts, drawing and caching) and :mod:`gantry.reports.figure_hooks` (figures of stored designs and traces)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable

__all__ = ["FigureJob"]


@dataclass(frozen=True)
class FigureJob:
    """One report figure: ``draw(*args)`` returns a matplotlib Figure saved as ``figures/<stem>.png/.svg``.

    Attributes
    ----------
    stem, caption : str
        File stem and the caption in report.md.
    draw : callable
        A module-level function (picklable by reference).
    args : tuple
        Its picklable arguments.
    inputs : tuple of str
        Files the figure is drawn from; their contents enter the cache key (``.npz``: the arrays).
    writes_files : bool
        ``draw(*args, png_path, svg_path)`` writes the two files itself instead of returning a Figure.
    """

    stem: str
    caption: str
    draw: Callable[..., Any]
    args: tuple = ()
    inputs: tuple[str, ...] = ()
    writes_files: bool = False
