"""Run options shared by the runner commands, and the results tree they write to."""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from gantry.errors import ConfigError
from gantry.io.results import inside
from gantry.runner.progress import ProgressReporter

#: Most worker processes (``--jobs``); more than the machine's cores only costs memory.
JOBS_MAX = 256


@dataclass
class RunOptions:
    """How to run an experiment (set by the CLI or by a user script).

    Attributes
    ----------
    jobs : int
        Parallel worker processes for designs, scenarios and sweeps (1 to :data:`JOBS_MAX`).
    executor : str
        "local" (processes on this machine) or "dask".
    scheduler : str or None
        Dask scheduler address (``--executor dask``); None starts a LocalCluster.
    results_root : Path
        Root of the results tree; an experiment writes to ``results_root/<name>/``, designs are
        cached in ``results_root/cache/``. Every output path stays inside it (:func:`gantry.io.results.inside`).
    force : bool
        Redo cached designs.
    progress : ProgressReporter or None
        Where progress bars and notices go (:class:`gantry.runner.progress.ProgressReporter`; the CLI
        passes one that draws on the terminal); None: silent. The runner itself never prints.
    overrides : tuple of str
        ``KEY=VALUE`` experiment-field overrides (``--set``, :mod:`gantry.io.overrides`), applied when
        the experiment loads and recorded in run.json.

    Raises
    ------
    ConfigError
        An unknown executor, a scheduler without Dask, or a number of jobs out of range.
    """

    jobs: int = 1
    executor: str = "local"
    scheduler: str | None = None
    results_root: Path = Path("results")
    force: bool = False
    progress: ProgressReporter | None = None
    overrides: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        from gantry.executor import EXECUTORS

        if self.executor not in EXECUTORS:
            raise ConfigError(f"--executor {self.executor!r}: unknown executor; allowed: "
                              f"{', '.join(repr(e) for e in EXECUTORS)}.")
        if self.scheduler and self.executor != "dask":
            raise ConfigError("--scheduler is only valid with --executor dask.")
        if isinstance(self.jobs, bool) or not isinstance(self.jobs, int) or not 1 <= self.jobs <= JOBS_MAX:
            raise ConfigError(f"--jobs must be an integer in [1, {JOBS_MAX}]; got {self.jobs!r}.")
        self.results_root = Path(self.results_root)
        self.overrides = tuple(self.overrides)

    def out_dir(self, name: str) -> Path:
        """``results_root/<name>`` (a safe name that stays inside the results root)."""
        return inside(self.results_root, name)

    @property
    def cache_dir(self) -> Path:
        return inside(self.results_root, "cache")

    def prepare(self, *names: str) -> None:
        """Create the results root (and check it and ``results_root/<name>`` are writable folders), before any work.

        Raises
        ------
        ConfigError
            If the root or an experiment folder is a file, cannot be created or is not writable.
        """
        root = self.results_root
        for path in (root, *(self.out_dir(n) for n in names)):
            if path.exists() and not path.is_dir():
                raise ConfigError(f"results path {path} exists and is not a folder (--results {root}).")
        try:
            root.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ConfigError(f"cannot create the results folder {root} ({exc.strerror or exc}); choose another "
                              "with --results.") from None
        if not os.access(root, os.W_OK | os.X_OK):
            raise ConfigError(f"the results folder {root} is not writable; choose another with --results.")
        self.check_no_links(*names)

    #: The folders gantry writes into, below the results root and below each experiment folder.
    _ROOT_FOLDERS = ("cache", "cache/designs", "baseline", "bench")
    _EXPERIMENT_FOLDERS = ("", "designs", "scenarios", "figures", "sampling", "sampling/designs", "sweeps", "tune")

    def check_no_links(self, *names: str) -> None:
        """Refuse a symbolic link (or anything that resolves outside the results root) where gantry writes.

        A link at ``results/<exp>/designs`` pointing elsewhere made every design copy, and the removal of an
        ``index.json``, happen there (issue 25): the containment test joined the folder first and then
        resolved links relative to it. Checked before any work, for the folders of the results tree.

        Raises
        ------
        ConfigError
            Naming the link and where it points.
        """
        root = Path(self.results_root)
        base = root.resolve()
        paths = [root / f for f in self._ROOT_FOLDERS]
        for n in names:
            paths += [root / n / f if f else root / n for f in self._EXPERIMENT_FOLDERS]
        for path in paths:
            if path.is_symlink() or (path.exists() and not path.resolve().is_relative_to(base)):
                raise ConfigError(f"results path {path} is a link to {path.resolve()}; gantry writes only inside the "
                                  f"results root {base} and does not follow links there. Remove the link, or "
                                  "choose another --results.")
