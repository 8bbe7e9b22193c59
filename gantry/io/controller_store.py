"""Stored controllers: a documented on-disk format that loads back.

A design directory holds two files, both written atomically (the directory is
assembled under a temporary name and renamed into place):

``record.json``
    The verification record (gamma, verified norm, closed-loop poles, solver
    status and residuals, reconstruction conditioning, versions ...), plus
    ``kind`` ("LTI" or "GS"), ``inputs`` (controller input names, e.g.
    ``["r", "e_J"]``), ``outputs`` (``["u_K"]``) and ``T`` (sampling time).

``controller.npz``
    Controller matrices. LTI: ``cont_A, cont_B, cont_C, cont_D`` (continuous,
    the final controller with the integrator filter absorbed), and
    ``zoh_A ... zoh_D``, ``tustin_A ... tustin_D`` (discrete, (3.14) and
    trapezoidal). GS: the same keys with a leading ``(q, 2)`` grid axis
    (controllers K_{i,j} of (4.23)), plus ``theta_grid`` (q,) and
    ``rate_pair`` (2,).

Load with :func:`load_design`; :func:`position_controller` turns a stored
design into the simulator's controller object.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gantry.errors import ConfigError
from gantry.io.results import to_json

METHODS = ("zoh", "tustin")


@dataclass(frozen=True)
class StoredDesign:
    """A design loaded from disk."""

    path: Path
    record: dict[str, Any]
    arrays: dict[str, np.ndarray]

    @property
    def kind(self) -> str:
        return self.record["kind"]

    def matrices(self, method: str = "zoh") -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C, D) of the discrete (``zoh``/``tustin``) or continuous (``cont``) controller."""
        if method not in METHODS + ("cont",):
            raise ConfigError(f"discretization method {method!r}; allowed: {list(METHODS + ('cont',))}.")
        return tuple(self.arrays[f"{method}_{m}"] for m in "ABCD")  # type: ignore[return-value]


def save_design(directory: str | os.PathLike[str], record: dict[str, Any], arrays: dict[str, np.ndarray]) -> Path:
    """Write ``record.json`` and ``controller.npz`` into ``directory`` atomically."""
    directory = Path(directory)
    for key in ("kind", "inputs", "outputs", "T"):
        if key not in record:
            raise ConfigError(f"design record lacks '{key}'.")
    directory.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{directory.name}.", dir=directory.parent))
    try:
        (tmp / "record.json").write_text(to_json(record), encoding="utf-8")
        np.savez(tmp / "controller.npz", **{k: np.asarray(v) for k, v in arrays.items()})
        if directory.exists():
            old = directory.with_name(f".{directory.name}.old")
            if old.exists():
                shutil.rmtree(old)
            directory.rename(old)
            tmp.rename(directory)
            shutil.rmtree(old)
        else:
            tmp.rename(directory)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return directory


def load_design(directory: str | os.PathLike[str]) -> StoredDesign:
    """Load a stored design (see the module docstring for the format)."""
    directory = Path(directory)
    try:
        record = json.loads((directory / "record.json").read_text(encoding="utf-8"))
        with np.load(directory / "controller.npz") as npz:
            arrays = {k: npz[k] for k in npz.files}
    except (OSError, ValueError) as exc:
        raise ConfigError(f"{directory}: not a readable stored design ({exc}).") from None
    return StoredDesign(directory, record, arrays)


def position_controller(design: StoredDesign, *, method: str = "zoh", name: str | None = None):
    """The simulator's controller object (DiscreteLTI or ScheduledGrid) for a stored design."""
    from gantry.simulation.controller import DiscreteLTI, ScheduledGrid

    A, B, C, D = design.matrices(method)
    inputs = tuple(design.record["inputs"])
    name = name or design.record.get("id", design.kind)
    T = float(design.record["T"])
    if design.kind == "LTI":
        return DiscreteLTI(A, B, C, D, T, inputs, name)
    return ScheduledGrid(design.arrays["theta_grid"], design.arrays["rate_pair"], A, B, C, D, T, inputs, name)
