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
from typing import TYPE_CHECKING, Any

import numpy as np

from gantry.errors import ConfigError, CorruptDesignError, MissingDesignError
from gantry.io.results import file_mode, make_temp_dir, result_dir, to_json, with_filename

if TYPE_CHECKING:
    import control

    from gantry.systems.grid import Gridded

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


#: Names of the two scheduling variables of a GS controller (4.22)-(4.28): head position and velocity.
SCHEDULING = ("x_H", "x_H_dot")


@dataclass(frozen=True)
class StoredDesign:
    """A synthesized, verified controller: the record and matrices of a stored design.

    The one controller type of the public API: :func:`load_design` returns it for a design folder,
    :func:`gantry.design` for a design computed in memory (``path`` None). An LTI controller is
    the one-point case of a GS controller.

    Attributes
    ----------
    path : Path or None
        The design folder (None for a design not stored).
    record : dict
        The verification record (see the module docstring).
    arrays : dict of ndarray
        The controller matrices (see the module docstring).

    Examples
    --------
    ``K.to_statespace()`` is the controller as a ``control.StateSpace`` with named signals,
    discrete with ``dt = T`` (ZOH (3.14), the matrices the simulator uses) or continuous
    (``method="cont"``); for a GS design ``K.at(x_H, x_H_dot)`` is the interpolated controller
    (4.28) there and ``K.grid()`` the whole grid K_{i,j} (4.23).
    """

    path: Path | None
    record: dict[str, Any]
    arrays: dict[str, np.ndarray]

    @property
    def kind(self) -> str:
        """"LTI", "GS" or "LTI-discrete"."""
        return self.record["kind"]

    @property
    def id(self) -> str:
        """The design id of the experiment (e.g. ``"LTI"``, ``"GS2"``)."""
        return str(self.record.get("id", self.kind))

    @property
    def system_name(self) -> str:
        """The id as a python-control system name (which allows no '.': ``"LTI-1.67"`` -> ``"LTI-1_67"``);
        the grid controller K_{i,j} of :meth:`grid` is ``<name>_<i>_<j>`` (0-based)."""
        return self.id.replace(".", "_")

    @property
    def gamma(self) -> float | None:
        """The certified L2-gain bound gamma of the synthesis (None if not recorded)."""
        g = self.record.get("gamma")
        return None if g is None else float(g)

    @property
    def T(self) -> float:
        """Sampling time of the stored discrete matrices [s]."""
        return float(self.record["T"])

    @property
    def inputs(self) -> tuple[str, ...]:
        """Controller input names, e.g. ``("r", "e_J")``."""
        return tuple(self.record["inputs"])

    @property
    def outputs(self) -> tuple[str, ...]:
        """Controller output names (``("u_K",)``)."""
        return tuple(self.record["outputs"])

    @property
    def scheduled(self) -> bool:
        """True for a gain-scheduled (GS) design."""
        return self.kind == "GS"

    @property
    def default_method(self) -> str:
        """``"zoh"`` (``"disc"`` for a design synthesized in discrete time)."""
        return DISCRETE if self.kind == "LTI-discrete" else "zoh"

    def matrices(self, method: str = "zoh") -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C, D) of the discrete (``zoh``/``tustin``), continuous (``cont``) or discrete-designed
        (``disc``, kind "LTI-discrete") controller."""
        allowed = (DISCRETE,) if self.kind == "LTI-discrete" else METHODS + ("cont",)
        if method not in allowed:
            raise ConfigError(f"discretization method {method!r} for a {self.kind} design; allowed: {list(allowed)}.")
        return tuple(self.arrays[f"{method}_{m}"] for m in "ABCD")  # type: ignore[return-value]

    def dt(self, method: str | None = None) -> float:
        """Sampling time of ``method``'s matrices: ``T`` [s], or 0 for the continuous controller (``"cont"``)."""
        return 0.0 if (method or self.default_method) == "cont" else self.T

    def scheduling_range(self) -> dict[str, tuple[float, float]]:
        """Where a GS controller is defined: ``{"x_H": (theta_1, theta_q), "x_H_dot": (theta_d1, theta_d2)}``
        ((4.22), (4.26)); empty for an LTI design."""
        if not self.scheduled:
            return {}
        th, rt = self.arrays["theta_grid"], self.arrays["rate_pair"]
        return {"x_H": (float(th[0]), float(th[-1])), "x_H_dot": (float(rt[0]), float(rt[-1]))}

    def to_statespace(self, method: str | None = None, *, x_H: float | None = None,
                      x_H_dot: float = 0.0) -> "control.StateSpace":
        """The controller as a ``control.StateSpace`` with named inputs and outputs.

        Parameters
        ----------
        method : {"zoh", "tustin", "cont"} or "disc", optional
            Discrete matrices (ZOH (3.14) or trapezoidal, ``dt = T``), the continuous controller
            (``dt = 0``), or the matrices of a design synthesized in discrete time (``"disc"``, the
            only one it has). Default :attr:`default_method`.
        x_H, x_H_dot : float, keyword-only
            Head position [m] and velocity [m/s] of a GS controller: its matrices are interpolated
            there by (4.24)-(4.28) (required for a GS design, inside :meth:`scheduling_range`).
            An LTI controller is the same at every head position.

        Raises
        ------
        ConfigError
            An unknown method, a GS design without ``x_H``, or a point outside the controller grid.
        """
        method = method or self.default_method
        A, B, C, D = self.matrices(method)
        if self.scheduled:
            if x_H is None:
                rng = self.scheduling_range()
                raise ConfigError(f"design {self.id} is gain-scheduled: give the head position, "
                                  f"to_statespace(x_H=..., x_H_dot=...) with x_H in {list(rng['x_H'])} m and "
                                  f"x_H_dot in {list(rng['x_H_dot'])} m/s, or take the whole grid with .grid().")
            A, B, C, D = self._interpolate((A, B, C, D), x_H, x_H_dot)
        return _statespace((A, B, C, D), self.dt(method), self.inputs, self.outputs, self.system_name)

    def at(self, x_H: float, x_H_dot: float = 0.0, *, method: str | None = None) -> "control.StateSpace":
        """The controller at head position ``x_H`` [m] and velocity ``x_H_dot`` [m/s] (4.28), as a StateSpace.

        For an LTI design this is :meth:`to_statespace` (the same controller everywhere).
        """
        return self.to_statespace(method, x_H=x_H, x_H_dot=x_H_dot)

    def grid(self, method: str | None = None) -> "Gridded[control.StateSpace]":
        """The whole controller grid K_{i,j} (4.23): a :class:`~gantry.systems.grid.Gridded` StateSpace on
        ``x_H`` (the grid theta_1 ... theta_q, rate bounds (theta_d1, theta_d2)) x ``x_H_dot`` (the two rate
        vertices; its own rate is not bounded by the design and is recorded as (0, 0)); ``.at(x_H=..,
        x_H_dot=..)`` addresses one grid controller by name.

        Raises
        ------
        ConfigError
            For an LTI design, which has no grid (use :meth:`to_statespace`).
        """
        from gantry.systems.grid import Gridded, SchedulingGrid, SchedulingParameter

        if not self.scheduled:
            raise ConfigError(f"design {self.id} is {self.kind}: it has no controller grid; use .to_statespace().")
        method = method or self.default_method
        mats = self.matrices(method)
        th, rt = self.arrays["theta_grid"], self.arrays["rate_pair"]
        params = (SchedulingParameter("x_H", (float(th[0]), float(th[-1])), (float(rt[0]), float(rt[1])), "m"),
                  SchedulingParameter("x_H_dot", (float(rt[0]), float(rt[1])), (0.0, 0.0), "m/s"))
        sg = SchedulingGrid(params, {"x_H": th, "x_H_dot": rt})
        values = [_statespace(tuple(M[i, j] for M in mats), self.dt(method), self.inputs, self.outputs,
                              f"{self.system_name}_{i}_{j}")
                  for i in range(th.size) for j in range(rt.size)]
        return Gridded(sg, values)

    def position_controller(self, *, method: str | None = None, T: float | None = None,
                            prewarp: float | None = None):
        """The simulator's controller object for this design (:func:`position_controller`)."""
        return position_controller(self, method=method or self.default_method, T=T, prewarp=prewarp)

    def _interpolate(self, mats: tuple[np.ndarray, ...], x_H: float, x_H_dot: float) -> tuple[np.ndarray, ...]:
        from gantry.systems.grid import blend, grid_weights

        for var, value in zip(SCHEDULING, (x_H, x_H_dot)):
            lo, hi = self.scheduling_range()[var]
            v = float(value)
            if not (np.isfinite(v) and lo - 1e-12 <= v <= hi + 1e-12):
                raise ConfigError(f"design {self.id}: {var} = {value!r} is outside the controller grid "
                                  f"[{lo:g}, {hi:g}]; allowed: values in that range (no extrapolation).")
        i, eta, eta_d = grid_weights(self.arrays["theta_grid"], self.arrays["rate_pair"], x_H, x_H_dot)
        return tuple(blend(M, i, eta, eta_d) for M in mats)


def _statespace(mats: tuple[np.ndarray, ...], dt: float, inputs: tuple[str, ...], outputs: tuple[str, ...],
                name: str) -> "control.StateSpace":
    """A named ``control.StateSpace`` (python-control is imported here, when a StateSpace is asked for: it
    costs a few tenths of a second that loading and simulating a design do not need)."""
    import control

    A, B, C, D = (np.array(M, dtype=float) for M in mats)
    return control.ss(A, B, C, D, dt, inputs=list(inputs), outputs=list(outputs), name=name)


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
    result_dir(directory.parent)
    tmp = make_temp_dir(directory.parent, directory.name)
    try:
        buf = io.BytesIO()
        np.savez(buf, **arrays)
        _write(tmp / "controller.npz", buf.getvalue())
        _write(tmp / "record.json", to_json(record).encode("utf-8"))
        _write(tmp / MARKER, b"made by gantry: this folder may be replaced by gantry design\n")
        replace_folder(tmp, directory)
    except BaseException as exc:
        shutil.rmtree(tmp, ignore_errors=True)
        if isinstance(exc, OSError):       # name the design folder, not the temporary one that is gone
            raise with_filename(exc, directory) from exc
        raise
    return directory


def copy_design(source: str | os.PathLike[str], directory: str | os.PathLike[str]) -> Path:
    """Copy a stored design folder to ``directory`` atomically (replacing only a gantry design folder)."""
    source, directory = Path(source), Path(directory)
    result_dir(directory.parent)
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
    if not directory.is_dir():
        raise MissingDesignError(directory, "the folder does not exist (a design folder is results/<experiment>/"
                                            "designs/<id> after `gantry design`, or a cache entry)") from None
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
