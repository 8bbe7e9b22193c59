"""Provenance records: package, solver and library versions, git commit.

Every result gantry writes carries :func:`provenance` so that a number can be
traced back to the code and solvers that computed it.
"""

from __future__ import annotations

import datetime as _dt
import platform
import subprocess
from functools import lru_cache
from importlib import metadata
from pathlib import Path
from typing import Any

import gantry

_PACKAGES = ("numpy", "scipy", "cvxpy", "clarabel", "cvxopt", "threadpoolctl", "control", "slycot", "mcap", "protobuf",
             "foxglove-schemas-protobuf", "pydantic", "matplotlib")


@lru_cache(maxsize=1)
def versions() -> dict[str, str]:
    """Versions of gantry, Python and the numerical packages it relies on."""
    out = {"gantry": gantry.__version__, "python": platform.python_version()}
    for name in _PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


@lru_cache(maxsize=1)
def git_commit() -> str:
    """The git commit of the source tree (with ``+dirty`` if modified), or "unknown"."""
    here = Path(__file__).resolve().parent
    try:
        sha = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True,
                             text=True, timeout=5, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, timeout=5).stdout.strip()
        return sha + ("+dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


#: The parts of gantry a design depends on (the cache key of designs covers their source).
DESIGN_SOURCES = ("model", "systems", "synthesis", "designs", "controllers", "analysis", "params.py", "_validate.py",
                  "runner/adapters.py", "runner/gs_adapter.py",
                  "errors.py", "reference.py", "data")


@lru_cache(maxsize=None)
def source_fingerprint(parts: tuple[str, ...] = DESIGN_SOURCES) -> str:
    """SHA-256 (16 hex digits) of gantry's source files under ``parts``: changes whenever that code does.

    Used in the design cache key, so a cached design is never reused by
    different design code (the package version alone does not change between
    development commits).
    """
    import hashlib

    root = Path(__file__).resolve().parent
    h = hashlib.sha256()
    files = []
    for part in parts:
        p = root / part
        files += [p] if p.is_file() else sorted(p.rglob("*.py")) + sorted(p.rglob("*.yaml"))
    for f in files:
        h.update(str(f.relative_to(root)).encode())
        h.update(f.read_bytes())
    return h.hexdigest()[:16]


def provenance(**extra: Any) -> dict[str, Any]:
    """A provenance record: versions, git commit, UTC time, plus ``extra`` fields."""
    rec: dict[str, Any] = {
        "versions": versions(),
        "git_commit": git_commit(),
        "design_source_fingerprint": source_fingerprint(),
        "created_utc": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
    }
    rec.update(extra)
    return rec
