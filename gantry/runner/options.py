"""Run options shared by the runner commands."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any


@dataclass
class RunOptions:
    """How to run an experiment (set by the CLI or by a user script).

    Attributes
    ----------
    jobs : int
        Parallel worker processes for scenarios and sweeps.
    executor : str
        "local" (processes on this machine) or "dask".
    scheduler : str or None
        Dask scheduler address (``--executor dask``); None starts a LocalCluster.
    results_root : Path
        Root of the results tree; an experiment writes to ``results_root/<name>/``.
    force : bool
        Redo cached designs.
    console : rich.console.Console or None
        Where progress bars go; None disables progress output.
    """

    jobs: int = 1
    executor: str = "local"
    scheduler: str | None = None
    results_root: Path = Path("results")
    force: bool = False
    console: Any = None

    def out_dir(self, name: str) -> Path:
        return Path(self.results_root) / name

    @property
    def cache_dir(self) -> Path:
        return Path(self.results_root) / "cache"
