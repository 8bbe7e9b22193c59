"""Progress of long work, reported to whoever runs it: the runner never prints.

The runner reports through a :class:`ProgressReporter` given in
:attr:`gantry.runner.options.RunOptions.progress`: a bar per batch of work
(designs, scenarios, sweep values), events of an item while it runs (a
design's solves: stage, gamma, bracket, time per solve; see
:func:`gantry.executor.report_event`) as the bar's ``note``, and notices
(e.g. a corrupt cache entry being redone). The CLI passes one that draws on the terminal
(:class:`cli.render.RichProgress`); a script may pass its own, or None for
silence.
"""

from __future__ import annotations

from contextlib import AbstractContextManager, contextmanager
from typing import Any, Callable, Iterable, Iterator, Protocol

__all__ = ["Bar", "ProgressReporter", "progress_bar", "notice", "map_items"]


class Bar(Protocol):
    """One progress bar: ``advance(n)`` after n more items are done; ``note(text)``: what an item is doing
    now (optional: a bar without it gets no events)."""

    def advance(self, n: int = 1) -> None: ...

    def note(self, text: str) -> None: ...


class ProgressReporter(Protocol):
    """Where the runner reports progress (module docstring).

    ``bar(description, total)`` is a context manager yielding a :class:`Bar`;
    ``notice(text)`` tells the user something while the work goes on. Text is
    meant literally (a name such as ``[low, high]`` is not markup).
    """

    def bar(self, description: str, total: int) -> AbstractContextManager[Bar]: ...

    def notice(self, text: str) -> None: ...


class _Null:
    def advance(self, n: int = 1) -> None:
        pass

    def note(self, text: str) -> None:
        pass


@contextmanager
def progress_bar(reporter: ProgressReporter | None, description: str, total: int) -> Iterator[Bar]:
    """The reporter's bar for ``total`` items (a no-op bar if ``reporter`` is None)."""
    if reporter is None:
        yield _Null()
        return
    with reporter.bar(description, total) as bar:
        yield bar


def notice(opts: Any, text: str) -> None:
    """Tell the user something while the work goes on (e.g. a corrupt cache entry being redone)."""
    if opts.progress is not None:
        opts.progress.notice(text)


def map_items(opts: Any, fn: Callable[[Any], Any], items: Iterable[Any], description: str, *,
              isolate: bool = False) -> list:
    """Map ``fn`` over ``items`` with the run's executor (local processes or Dask), showing progress.

    ``isolate``: run the items in worker processes even with one job, so that Ctrl-C ends them at once
    (:mod:`gantry.executor`).
    """
    from gantry.executor import make_executor

    items = list(items)
    ex = make_executor(opts.executor, jobs=min(opts.jobs, max(1, len(items))), scheduler=opts.scheduler,
                       isolate=isolate)
    try:
        with progress_bar(opts.progress, description, len(items)) as bar:
            note = getattr(bar, "note", None)
            return ex.map(fn, items, on_done=lambda i: bar.advance(),
                          on_event=None if note is None else (lambda i, text: note(text)))
    finally:
        ex.close()
