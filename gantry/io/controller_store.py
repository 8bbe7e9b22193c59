"""Stored controllers: a documented on-disk format that loads back, with a content hash.

A design folder holds three files, assembled in a temporary folder and renamed
into place (a reader sees the old folder, no folder, or the new one, never a
mix):

``record.json``
    The verification record (gamma, verified norm, closed-loop poles, solver
    status and residuals, reconstruction conditioning, versions ...), plus
    ``kind`` ("LTI" or "GS"), ``inputs`` (controller input names, e.g.
    ``["r", "e_J"]``), ``outputs`` (``["u_K"]``), ``T`` (sampling time),
    ``format`` (:data:`FORMAT`) and ``content_sha256``:
    ``{"record": <hex>, "arrays": <hex>}`` (:func:`record_digest`,
    :func:`arrays_digest`).

``controller.npz``
    Controller matrices. LTI: ``cont_A, cont_B, cont_C, cont_D`` (continuous,
    the final controller with the integrator filter absorbed), and
    ``zoh_A ... zoh_D``, ``tustin_A ... tustin_D`` (discrete, (3.14) and
    trapezoidal). GS: the same keys with a leading ``(q, 2)`` grid axis
    (controllers K_{i,j} of (4.23)), plus ``theta_grid`` (q,) and
    ``rate_pair`` (2,). LTI-discrete (an LTI design synthesized in discrete
    time at ``T``, :mod:`gantry.designs.lti_discrete`): ``disc_A ... disc_D``
    only (there is no continuous controller to rediscretize).

``.gantry-design``
    A marker: the folder was made by gantry, so gantry may replace it.

Load with :func:`load_design`: it checks both hashes and the keys, and raises
:class:`~gantry.errors.CorruptDesignError` with the reason if anything does not
match (an edited gamma, scaled matrices, a truncated or empty file, a missing
file); :func:`position_controller` turns a stored design into the simulator's
controller object.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from gantry.errors import ConfigError, CorruptDesignError
from gantry.io.results import file_mode, make_temp_dir, to_json

METHODS = ("zoh", "tustin")
#: The matrices of a design synthesized in discrete time (kind "LTI-discrete").
DISCRETE = "disc"
#: Version of the stored format (2: content hash and marker file).
FORMAT = 2
#: The marker file of a design folder made by gantry.
MARKER = ".gantry-design"
HASH_KEY = "content_sha256"
_REQUIRED = {"LTI": tuple(f"{p}_{m}" for p in ("cont",) + METHODS for m in "ABCD")}
_REQUIRED["GS"] = _REQUIRED["LTI"] + ("theta_grid", "rate_pair")
_REQUIRED["LTI-discrete"] = tuple(f"{DISCRETE}_{m}" for m in "ABCD")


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
        """(A, B, C, D) of the discrete (``zoh``/``tustin``), continuous (``cont``) or discrete-designed
        (``disc``, kind "LTI-discrete") controller."""
        allowed = (DISCRETE,) if self.kind == "LTI-discrete" else METHODS + ("cont",)
        if method not in allowed:
            raise ConfigError(f"discretization method {method!r} for a {self.kind} design; allowed: {list(allowed)}.")
        return tuple(self.arrays[f"{method}_{m}"] for m in "ABCD")  # type: ignore[return-value]


def arrays_digest(arrays: dict[str, np.ndarray]) -> str:
    """SHA-256 over the arrays' names, dtypes, shapes and bytes, in name order."""
    h = hashlib.sha256()
    for k in sorted(arrays):
        a = np.ascontiguousarray(arrays[k])
        h.update(f"{k}|{a.dtype.str}|{a.shape}|".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def record_digest(record: dict[str, Any]) -> str:
    """SHA-256 of the record as stored (JSON, keys sorted), without its ``content_sha256`` entry."""
    plain = json.loads(to_json({k: v for k, v in record.items() if k != HASH_KEY}))
    return hashlib.sha256(json.dumps(plain, sort_keys=True, allow_nan=True).encode()).hexdigest()


def _write(path: Path, data: bytes) -> None:
    with open(path, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.chmod(path, file_mode())


def is_design_folder(directory: str | os.PathLike[str]) -> bool:
    """True if ``directory`` is a real folder (not a link) with gantry's marker file."""
    d = Path(directory)
    return d.is_dir() and not d.is_symlink() and (d / MARKER).is_file()


def replace_folder(tmp: Path, directory: Path) -> None:
    """Rename the finished folder ``tmp`` to ``directory``, replacing an earlier gantry design folder there.

    Raises
    ------
    ConfigError
        If ``directory`` exists and is not a design folder made by gantry (it is never removed then).
    """
    if directory.is_symlink() or directory.exists():
        if not is_design_folder(directory):
            raise ConfigError(f"{directory} exists and was not made by gantry (no {MARKER} marker); "
                              "gantry does not remove it. Move it away or choose another --results folder.")
        old = make_temp_dir(directory.parent, directory.name + ".old")
        old.rmdir()
        directory.rename(old)
        tmp.rename(directory)
        shutil.rmtree(old)
    else:
        tmp.rename(directory)


def save_design(directory: str | os.PathLike[str], record: dict[str, Any], arrays: dict[str, np.ndarray]) -> Path:
    """Write ``record.json``, ``controller.npz`` and the marker into ``directory`` atomically, with hashes."""
    import io

    directory = Path(directory)
    for key in ("kind", "inputs", "outputs", "T"):
        if key not in record:
            raise ConfigError(f"design record lacks '{key}'.")
    arrays = {k: np.asarray(v) for k, v in arrays.items()}
    record = {**{k: v for k, v in record.items() if k != HASH_KEY}, "format": FORMAT}
    record[HASH_KEY] = {"record": record_digest(record), "arrays": arrays_digest(arrays)}
    directory.parent.mkdir(parents=True, exist_ok=True)
    tmp = make_temp_dir(directory.parent, directory.name)
    try:
        buf = io.BytesIO()
        np.savez(buf, **arrays)
        _write(tmp / "controller.npz", buf.getvalue())
        _write(tmp / "record.json", to_json(record).encode("utf-8"))
        _write(tmp / MARKER, b"made by gantry: this folder may be replaced by gantry design\n")
        replace_folder(tmp, directory)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return directory


def copy_design(source: str | os.PathLike[str], directory: str | os.PathLike[str]) -> Path:
    """Copy a stored design folder to ``directory`` atomically (replacing only a gantry design folder)."""
    source, directory = Path(source), Path(directory)
    directory.parent.mkdir(parents=True, exist_ok=True)
    tmp = make_temp_dir(directory.parent, directory.name)
    try:
        for name in ("record.json", "controller.npz", MARKER):
            shutil.copyfile(source / name, tmp / name)
            os.chmod(tmp / name, file_mode())
        replace_folder(tmp, directory)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return directory


def load_design(directory: str | os.PathLike[str]) -> StoredDesign:
    """Load a stored design and check it (see the module docstring for the format).

    Raises
    ------
    CorruptDesignError
        If a file is missing, unreadable or malformed, a required entry is
        missing, or a content hash does not match.
    """
    directory = Path(directory)
    try:
        text = (directory / "record.json").read_text(encoding="utf-8")
    except FileNotFoundError:
        raise CorruptDesignError(directory, "record.json is missing") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise CorruptDesignError(directory, f"record.json is unreadable ({exc})") from None
    try:
        record = json.loads(text)
    except ValueError as exc:
        raise CorruptDesignError(directory, f"record.json is not valid JSON ({exc})") from None
    if not isinstance(record, dict):
        raise CorruptDesignError(directory, "record.json is not a JSON object")
    stored = record.get(HASH_KEY)
    if not (isinstance(stored, dict) and isinstance(stored.get("record"), str) and isinstance(stored.get("arrays"), str)):
        raise CorruptDesignError(directory, f"record.json has no content hash ('{HASH_KEY}'; written by an older gantry?)")
    if record_digest(record) != stored["record"]:
        raise CorruptDesignError(directory, "record.json does not match its content hash (edited?)")
    kind = record.get("kind")
    if kind not in _REQUIRED:
        raise CorruptDesignError(directory, f"record.json names kind {kind!r}; allowed: {sorted(_REQUIRED)}")
    try:
        with np.load(directory / "controller.npz", allow_pickle=False) as npz:
            arrays = {k: npz[k] for k in npz.files}
    except FileNotFoundError:
        raise CorruptDesignError(directory, "controller.npz is missing") from None
    except (OSError, ValueError, EOFError, KeyError, zipfile.BadZipFile) as exc:
        raise CorruptDesignError(directory, f"controller.npz is unreadable ({type(exc).__name__}: {exc or 'empty'})") from None
    missing = [k for k in _REQUIRED[kind] if k not in arrays]
    if missing:
        raise CorruptDesignError(directory, f"controller.npz lacks {missing}")
    if arrays_digest(arrays) != stored["arrays"]:
        raise CorruptDesignError(directory, "controller.npz does not match its content hash (matrices changed?)")
    return StoredDesign(directory, record, arrays)


def position_controller(design: StoredDesign, *, method: str = "zoh", name: str | None = None,
                        T: float | None = None, prewarp: float | None = None):
    """The simulator's controller object (DiscreteLTI or ScheduledGrid) for a stored design.

    Parameters
    ----------
    design : StoredDesign
    method : {"zoh", "tustin"} (or "disc" for an LTI-discrete design), keyword-only
    name : str, optional, keyword-only
    T : float, optional, keyword-only
        Sampling time [s]. Default (or equal to the stored ``T``, without
        ``prewarp``): the stored discrete matrices. Otherwise the stored continuous
        controller ``cont_*`` is discretized at T by ``method`` (for GS designs each of
        the 2q controllers (4.23), the grid of the interpolation (4.28)).
    prewarp : float, optional, keyword-only
        Prewarping frequency of the Tustin method [rad/s] (rediscretizes).
    """
    import math

    from gantry.simulation.controller import DiscreteLTI, ScheduledGrid

    inputs = tuple(design.record["inputs"])
    name = name or design.record.get("id", design.kind)
    T_stored = float(design.record["T"])
    if (T is None or math.isclose(T, T_stored, rel_tol=1e-12)) and prewarp is None:
        A, B, C, D = design.matrices(method)
        T = T_stored
    elif design.kind == "LTI-discrete":
        raise ConfigError(f"design {name} was synthesized in discrete time at T = {T_stored:g} s; it cannot be "
                          f"rediscretized (asked for T = {T!r}, prewarp = {prewarp!r}).")
    else:
        from gantry.controllers.discretize import discretize_matrices

        T = T_stored if T is None else float(T)
        A, B, C, D = discretize_matrices(*design.matrices("cont"), T, method=method, prewarp=prewarp)
    if design.kind in ("LTI", "LTI-discrete"):
        return DiscreteLTI(A, B, C, D, T, inputs, name)
    return ScheduledGrid(design.arrays["theta_grid"], design.arrays["rate_pair"], A, B, C, D, T, inputs, name)
