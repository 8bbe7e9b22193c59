"""Progress bars and notices for long work (rich), silent when no console is given.

Text is printed literally: rich markup in a name or a message (``[low, high]``)
is never interpreted.
"""

from __future__ import annotations

from contextlib import contextmanager
from typing import Iterator


class _Null:
    def advance(self, n: int = 1) -> None:  # noqa: D401 - trivial
        pass


class _Bar:
    def __init__(self, progress, task) -> None:
        self._p, self._t = progress, task

    def advance(self, n: int = 1) -> None:
        self._p.advance(self._t, n)


@contextmanager
def progress_bar(console, description: str, total: int) -> Iterator[_Bar | _Null]:
    """A rich progress bar on ``console`` (no-op if console is None)."""
    if console is None:
        yield _Null()
        return
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    with Progress(TextColumn("{task.description}", markup=False), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  console=console, transient=False) as prog:
        task = prog.add_task(description, total=total)
        yield _Bar(prog, task)


def notice(opts, text: str) -> None:
    """Tell the user something while the work goes on (e.g. a corrupt cache entry being redone)."""
    if opts.console is not None:
        opts.console.print(text, markup=False, highlight=False)


def map_items(opts, fn, items, description: str, *, isolate: bool = False) -> list:
    """Map ``fn`` over ``items`` with the run's executor (local processes or Dask), showing progress.

    ``isolate``: run the items in worker processes even with one job, so that Ctrl-C ends them at once
    (:mod:`gantry.executor`).
    """
    from gantry.executor import make_executor

    items = list(items)
    ex = make_executor(opts.executor, jobs=min(opts.jobs, max(1, len(items))), scheduler=opts.scheduler,
                       isolate=isolate)
    try:
        with progress_bar(opts.console, description, len(items)) as bar:
            return ex.map(fn, items, on_done=lambda i: bar.advance())
    finally:
        ex.close()
