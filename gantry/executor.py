"""One executor interface for designs, scenarios and sweeps.

``make_executor("local", jobs=N)`` runs work items in local worker processes
(or in this process for ``jobs == 1``); ``make_executor("dask",
scheduler=ADDRESS)`` sends them to a Dask distributed cluster, for users who
outgrow one machine (``scheduler=None`` starts a ``LocalCluster``).

Interrupts: the local worker processes ignore SIGINT, and the calling process
waits for them in short, interruptible steps. On Ctrl-C (or any error) it
terminates every worker at once and re-raises, so a long solve in compiled
code (Clarabel, LAPACK) never delays an interrupt. ``isolate=True`` runs even
a single item in a worker process for that reason (the design stage uses it).
Inside a worker process, work runs in that process (workers do not nest). A
worker that dies without a result (killed, out of memory) is an error naming
its exit code, never a hang.

Work functions must be importable top-level functions and their arguments
picklable. Results come back in input order.

Events: a work function may call :func:`report_event` with a line of text (a
design's solve k, its gamma and bracket); the executor hands it to the
caller's ``on_event(index, text)`` while the item still runs -- through the
worker's pipe for local processes, directly in this process. The Dask
executor drops events (its workers have no channel back before the result).
"""

from __future__ import annotations

from collections import deque
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Callable, Iterator, Protocol, Sequence

from gantry.errors import ConfigError

#: Seconds between checks for finished work (an interrupt is handled within this time).
POLL_S = 0.1
#: Seconds a terminated worker gets before it is killed.
TERMINATE_GRACE_S = 1.0


class Executor(Protocol):
    """Maps a function over work items; results in input order."""

    name: str

    def map(self, fn: Callable[[Any], Any], items: Sequence[Any], *,
            on_done: Callable[[int], None] | None = None,
            on_event: Callable[[int, str], None] | None = None) -> list[Any]:
        ...

    def close(self) -> None:
        ...


#: Where :func:`report_event` sends text while a work item runs (None: nowhere).
_event_sink: Callable[[str], None] | None = None


def report_event(text: str) -> None:
    """Tell the caller of the running work item something (module docstring); a no-op outside a work item."""
    if _event_sink is not None:
        _event_sink(text)


@contextmanager
def _events_to(sink: Callable[[str], None] | None) -> Iterator[None]:
    global _event_sink
    old, _event_sink = _event_sink, sink
    try:
        yield
    finally:
        _event_sink = old


class _Event(tuple):
    """``(index, text)`` of an event, sent from a worker process before the item's result."""


class WorkerDiedError(RuntimeError):
    """A worker process ended without returning its result (killed, crashed, out of memory)."""


class _RemoteTraceback(Exception):
    """The traceback of an error raised in a worker process (shown as the error's cause)."""

    def __str__(self) -> str:
        return str(self.args[0])


#: Seconds between a worker's checks that its parent is still alive.
PARENT_POLL_S = 0.5


def _exit_when_orphaned(parent: int) -> None:
    """End this worker process as soon as its parent is gone (killed by SIGKILL or SIGTERM, where no
    ``finally`` of the parent runs): a design must not keep computing for a run that no longer exists."""
    import os
    import threading
    import time

    def watch() -> None:
        while True:
            time.sleep(PARENT_POLL_S)
            if os.getppid() != parent:
                os._exit(1)

    threading.Thread(target=watch, name="gantry-orphan-watch", daemon=True).start()


def _worker_main(conn, parent: int | None = None) -> None:
    """A worker process: ignore SIGINT (the parent decides), run (index, fn, item) messages until None;
    exit when the parent process ``parent`` is gone."""
    import signal
    import traceback

    if parent is not None:
        _exit_when_orphaned(parent)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if hasattr(signal, "pthread_sigmask"):   # blocked by the parent while this process started
        signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            return
        if msg is None:
            return
        i, fn, item = msg

        def send_event(text: str, i: int = i) -> None:
            try:
                conn.send(_Event((i, str(text))))
            except (BrokenPipeError, EOFError, OSError):   # the parent is gone: the watchdog ends us
                pass

        try:
            with _events_to(send_event):
                reply = (i, True, fn(item), None)
        except BaseException as exc:  # noqa: BLE001 - every failure goes back to the parent
            reply = (i, False, exc, traceback.format_exc())
        try:
            conn.send(reply)
        except (BrokenPipeError, EOFError, OSError):
            return
        except Exception as exc:  # the result or the error does not pickle
            conn.send((i, False, RuntimeError(f"work item {i}: result could not be sent back ({exc!r})"), None))


def in_worker_process() -> bool:
    """True inside a worker process of an executor (multiprocessing child or Dask worker)."""
    import multiprocessing as mp

    return mp.parent_process() is not None


def _start_without_sigint(proc) -> None:
    """Start ``proc`` with SIGINT blocked, so a Ctrl-C during its start-up cannot interrupt its imports."""
    import signal

    if not hasattr(signal, "pthread_sigmask"):
        proc.start()
        return
    # the resource tracker first: multiprocessing starts it in the first proc.start() and unblocks SIGINT
    # after it (resource_tracker.ensure_running), so the first worker started with SIGINT unblocked and a
    # Ctrl-C 20-100 ms after it printed "Fatal Python error: init_import_site" (issue 25)
    from multiprocessing import resource_tracker

    resource_tracker.ensure_running()
    old = signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
    try:
        proc.start()
    finally:
        signal.pthread_sigmask(signal.SIG_SETMASK, old)


def map_in_processes(fn: Callable[[Any], Any], items: Sequence[Any], *, processes: int,
                     on_done: Callable[[int], None] | None = None,
                     on_event: Callable[[int, str], None] | None = None) -> list[Any]:
    """Run ``fn`` over ``items`` in ``processes`` spawned workers (module docstring); results in input order."""
    import multiprocessing as mp
    import os
    from multiprocessing.connection import wait

    items = list(items)
    ctx = mp.get_context("spawn")
    todo = deque(range(len(items)))
    results: list[Any] = [None] * len(items)
    workers: list[tuple[Any, Any]] = []
    busy: dict[int, int] = {}          # worker index -> item index
    finished = False
    try:
        for _ in range(max(1, min(processes, len(items)))):
            here, there = ctx.Pipe()
            proc = ctx.Process(target=_worker_main, args=(there, os.getpid()), daemon=True)
            _start_without_sigint(proc)
            there.close()
            workers.append((proc, here))

        def feed(w: int) -> None:
            if todo:
                i = todo.popleft()
                busy[w] = i
                workers[w][1].send((i, fn, items[i]))

        for w in range(len(workers)):
            feed(w)
        while busy:
            waiting = [workers[w][1] for w in busy] + [workers[w][0].sentinel for w in busy]
            wait(waiting, timeout=POLL_S)
            for w in list(busy):
                proc, conn = workers[w]
                reply = None
                if conn.poll():
                    try:
                        reply = conn.recv()
                    except (EOFError, OSError):   # the worker died: its end of the pipe closed
                        proc.join(TERMINATE_GRACE_S)
                if isinstance(reply, _Event):
                    if on_event:
                        on_event(*reply)
                    continue
                if reply is not None:
                    i, ok, value, tb = reply
                    del busy[w]
                    if not ok:
                        from gantry.errors import GantryError

                        if tb and not isinstance(value, GantryError):
                            raise value from _RemoteTraceback(tb)
                        raise value
                    results[i] = value
                    if on_done:
                        on_done(i)
                    feed(w)
                elif not proc.is_alive() or conn.closed:
                    raise WorkerDiedError(f"a worker process ended (exit code {proc.exitcode}) while running work "
                                          f"item {busy[w]}; nothing of that item was kept.")
        finished = True
        return results
    finally:
        for proc, conn in workers:
            if finished:
                try:
                    conn.send(None)
                except OSError:
                    pass
            else:
                proc.terminate()
        for proc, conn in workers:
            proc.join(TERMINATE_GRACE_S if not finished else 5.0)
            if proc.is_alive():
                proc.kill()
                proc.join()
            conn.close()


@dataclass
class LocalExecutor:
    """Local worker processes (``jobs > 1`` or ``isolate``) or the calling process (``jobs == 1``)."""

    jobs: int = 1
    isolate: bool = False
    name: str = "local"

    def map(self, fn, items, *, on_done=None, on_event=None):
        items = list(items)
        parallel = self.jobs > 1 and len(items) > 1
        if not items or not (parallel or self.isolate) or in_worker_process():
            out = []
            for i, it in enumerate(items):
                sink = None if on_event is None else (lambda text, i=i: on_event(i, str(text)))
                with _events_to(sink if sink is not None else _event_sink):
                    out.append(fn(it))
                if on_done:
                    on_done(i)
            return out
        return map_in_processes(fn, items, processes=self.jobs, on_done=on_done, on_event=on_event)

    def close(self) -> None:
        pass


@dataclass
class DaskExecutor:
    """A Dask distributed client (``scheduler`` address, or a LocalCluster if None)."""

    scheduler: str | None = None
    n_workers: int = 2
    name: str = "dask"
    _client: Any = field(default=None, repr=False)
    _cluster: Any = field(default=None, repr=False)

    def _ensure(self):
        if self._client is None:
            from distributed import Client, LocalCluster

            if self.scheduler:
                self._client = Client(self.scheduler)
            else:
                self._cluster = LocalCluster(n_workers=self.n_workers, threads_per_worker=1,
                                             processes=True, dashboard_address=None)
                self._client = Client(self._cluster)
        return self._client

    def map(self, fn, items, *, on_done=None, on_event=None):
        from distributed import as_completed

        client = self._ensure()
        items = list(items)
        futs = client.map(fn, items, pure=False)
        index = {f.key: i for i, f in enumerate(futs)}
        results: list[Any] = [None] * len(items)
        for fut in as_completed(futs):
            i = index[fut.key]
            results[i] = fut.result()
            if on_done:
                on_done(i)
        return results

    def close(self) -> None:
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._client = self._cluster = None


EXECUTORS = ("local", "dask")


def make_executor(kind: str = "local", *, jobs: int = 1, scheduler: str | None = None,
                  isolate: bool = False) -> Executor:
    """Return an executor by name ("local" or "dask"); ``isolate``: local work always in worker processes."""
    if kind == "local":
        if scheduler:
            raise ConfigError("--scheduler is only valid with --executor dask.")
        return LocalExecutor(jobs=max(1, int(jobs)), isolate=isolate)
    if kind == "dask":
        return DaskExecutor(scheduler=scheduler, n_workers=max(1, int(jobs)))
    raise ConfigError(f"Unknown executor {kind!r}; allowed: 'local', 'dask'.")
