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
        the experiment loads and recorded in run.json and report.md; the results then go to
        ``results_root/<name>+<hash of the overrides>/`` (:meth:`folder_name`).

    Raises
    ------
    ConfigError
        An unknown executor, a scheduler without Dask, or a number of jobs out of range.
    """

    jobs: int = 1
    executor: str = "local"
    scheduler: str | None = None
    results_root: Path | str = Path("results")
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
        if isinstance(self.results_root, str) and not self.results_root.strip():
            raise ConfigError("--results '': the results root must be a folder, not an empty name (it would be "
                              "the working folder).")
        self.results_root = Path(self.results_root)
        self.overrides = tuple(self.overrides)

    def out_dir(self, name: str) -> Path:
        """``results_root/<name>``, or ``results_root/<name>+<hash>`` with overrides (:meth:`folder_name`)."""
        return inside(self.results_root, self.folder_name(name))

    def folder_name(self, name: str) -> str:
        """The experiment's results folder: its name, plus ``+`` and 8 hex digits of the overrides if any.

        A run with ``--set`` is another experiment: its results must not replace those of the file as
        written (issue 28). The hash is of the override texts in their order, so the same ``--set``
        options reuse their folder; run.json and report.md list them.
        """
        if not self.overrides:
            return name
        import hashlib

        return f"{name}+{hashlib.sha256(chr(10).join(self.overrides).encode()).hexdigest()[:8]}"

    @property
    def cache_dir(self) -> Path:
        return inside(self.results_root, "cache")

    def prepare(self, *names: str) -> None:
        """Create the results root and check every folder gantry writes into, before any work.

        Checked for the root, ``cache/``, ``cache/designs/`` and each experiment folder with its
        ``designs/``, ``scenarios/``, ``figures/``, ... (:meth:`check_tree`): a file where a folder
        goes, a link, a link loop or a folder without write permission is refused here, with its
        path, instead of failing in a worker after the designs ran (issue 25).

        Raises
        ------
        ConfigError
            If the root cannot be created, or a folder of the tree is a file, a link or not writable.
        """
        root = self.results_root
        try:
            str(root).encode("utf-8")
        except UnicodeEncodeError:
            raise ConfigError(f"--results {os.fsdecode(root)!a}: the results path is not valid UTF-8; the result "
                              "files record it (JSON, MCAP are UTF-8). Choose a path with a UTF-8 name.") from None
        self.check_tree(*names, create_root=True)

    #: The folders gantry writes into, below the results root and below each experiment folder.
    _ROOT_FOLDERS = ("cache", "cache/designs", "baseline", "bench")
    _EXPERIMENT_FOLDERS = ("", "designs", "scenarios", "figures", "sampling", "sampling/designs", "sweeps", "tune")

    def check_tree(self, *names: str, create_root: bool = False) -> None:
        """Refuse, where gantry writes, a file, a symbolic link (or anything resolving outside the root), or a folder it cannot write.

        A link at ``results/<exp>/designs`` pointing elsewhere made every design copy, and the removal of an
        ``index.json``, happen there (issue 25): the containment test joined the folder first and then
        resolved links relative to it. Parents come before their subfolders, so the first bad component
        is the one named.

        Raises
        ------
        ConfigError
            Naming the path and what is wrong with it.
        """
        root = Path(self.results_root)
        hint = f"choose another with --results (now {os.fsdecode(root)})"
        try:
            if root.is_symlink():
                root.resolve(strict=True)        # a link to a folder is allowed as the root itself, a loop is not
            if root.exists() and not root.is_dir():
                raise ConfigError(f"results path {root} exists and is not a folder; {hint}.")
            if create_root:
                root.mkdir(parents=True, exist_ok=True)
            base = root.resolve(strict=True)
        except RuntimeError:
            raise ConfigError(f"the results folder {root} is a symbolic link loop; {hint}.") from None
        except OSError as exc:
            raise ConfigError(f"cannot create the results folder {root} ({exc.strerror or exc}); {hint}.") from None
        if not base.is_dir():
            raise ConfigError(f"results path {root} exists and is not a folder; {hint}.")
        paths = [root, *(root / f for f in self._ROOT_FOLDERS)]
        for n in names:
            n = self.folder_name(n)
            paths += [root / n / f if f else root / n for f in self._EXPERIMENT_FOLDERS]
        for path in paths:
            if path != root and path.is_symlink():
                raise ConfigError(f"results path {path} is a link to {os.readlink(path)}; gantry writes only inside "
                                  f"the results root {base} and does not follow links there. Remove the link, or "
                                  f"{hint}.")
            if not path.exists():
                continue
            if not path.is_dir():
                raise ConfigError(f"results path {path} exists and is not a folder; gantry writes a folder there. "
                                  f"Move the file away, or {hint}.")
            if not path.resolve().is_relative_to(base):
                raise ConfigError(f"results path {path} resolves to {path.resolve()}, outside the results root {base}.")
            if not os.access(path, os.W_OK | os.X_OK):
                raise ConfigError(f"the results folder {path} is not writable; gantry writes there. Make it "
                                  f"writable, or {hint}.")
