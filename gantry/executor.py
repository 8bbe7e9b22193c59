"""One executor interface for scenarios and sweeps.

``make_executor("local", jobs=N)`` runs work items in local processes (or in
this process for ``jobs == 1``); ``make_executor("dask", scheduler=ADDRESS)``
sends them to a Dask distributed cluster, for users who outgrow one machine
(``scheduler=None`` starts a ``LocalCluster``).

Work functions must be importable top-level functions and their arguments
picklable. Results come back in input order.
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from typing import Any, Callable, Protocol, Sequence

from gantry.errors import ConfigError


class Executor(Protocol):
    """Maps a function over work items; results in input order."""

    name: str

    def map(self, fn: Callable[[Any], Any], items: Sequence[Any], *,
            on_done: Callable[[int], None] | None = None) -> list[Any]:
        ...

    def close(self) -> None:
        ...


@dataclass
class LocalExecutor:
    """Local processes (``jobs > 1``) or the calling process (``jobs == 1``)."""

    jobs: int = 1
    name: str = "local"

    def map(self, fn, items, *, on_done=None):
        items = list(items)
        if self.jobs <= 1 or len(items) <= 1:
            out = []
            for i, it in enumerate(items):
                out.append(fn(it))
                if on_done:
                    on_done(i)
            return out
        import multiprocessing as mp

        ctx = mp.get_context("spawn")
        results: list[Any] = [None] * len(items)
        with ProcessPoolExecutor(max_workers=min(self.jobs, len(items)), mp_context=ctx) as pool:
            futs = {pool.submit(fn, it): i for i, it in enumerate(items)}
            from concurrent.futures import as_completed

            for fut in as_completed(futs):
                i = futs[fut]
                results[i] = fut.result()
                if on_done:
                    on_done(i)
        return results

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

    def map(self, fn, items, *, on_done=None):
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


def make_executor(kind: str = "local", *, jobs: int = 1, scheduler: str | None = None) -> Executor:
    """Return an executor by name ("local" or "dask")."""
    if kind == "local":
        if scheduler:
            raise ConfigError("--scheduler is only valid with --executor dask.")
        return LocalExecutor(jobs=max(1, int(jobs)))
    if kind == "dask":
        return DaskExecutor(scheduler=scheduler, n_workers=max(1, int(jobs)))
    raise ConfigError(f"Unknown executor {kind!r}; allowed: 'local', 'dask'.")
