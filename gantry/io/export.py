"""Exporting a design for use elsewhere: MATLAB (``.mat``, an LPVTools-style struct), JSON, NumPy ``.npz``.

All three formats hold the same fields (:func:`export_fields`); the ``.mat`` file holds them as one
struct ``K``:

``A, B, C, D``
    The controller matrices stacked over the grid: ``n x n x N``, ``n x ny x N``, ``nu x n x N``,
    ``nu x ny x N`` with N = q * 2 grid controllers K_{i,j} (4.23) of a GS design (N = 1 for an
    LTI design). Point k is ``grid.points[k]``; the head position varies fastest
    (k = i + q j, MATLAB's column-major order), so ``reshape(K.A, n, n, q, 2)`` is the
    ``q x 2`` array an LPVTools ``rgrid`` expects.
``Ts``
    Sampling time of these matrices [s] (0: continuous, MATLAB's convention); ``T`` the design's.
``method``
    ``"zoh"`` (3.14), ``"tustin"``, ``"cont"`` or ``"disc"`` (:meth:`StoredDesign.matrices`).
``InputName, OutputName``
    Signal names (``{'r', 'e_J'}``, ``{'u_K'}``).
``grid``
    ``names`` (``{'x_H', 'x_H_dot'}``; empty for LTI), one vector per name (``x_H``: theta_1 ...
    theta_q [m]; ``x_H_dot``: theta_d1, theta_d2 [m/s]), ``shape`` ([q, 2]) and ``points`` (N x 2).
``rate_bounds``
    ``x_H``: (theta_d1, theta_d2) in m/s, the rate bounds of the synthesis (4.13) (empty for LTI).
``gamma, gamma_thesis, checks``
    The certified L2 gain, the thesis's printed value, and the scalar checks of the record
    (verified norm, closed-loop stability, solver status, dense-grid LMI eigenvalue, frozen and
    10 kHz checks; whichever the design type has).
``name, kind, type, source``
    Design id, "LTI" / "GS" / "LTI-discrete", the design type, and where it came from (folder,
    content hash, gantry version).

In MATLAB: ``K = gantry_to_pss('GS2.mat')``. Every ``.mat`` export writes the function
``gantry_to_pss.m`` (:data:`MATLAB_RECIPE`) beside it: it returns an ``ss`` for an LTI design (grid
shape ``[1, 1]``) and, with LPVTools, a ``pss`` over an ``rgrid`` of (x_H, x_H_dot) for a GS design.

JSON holds the arrays as nested lists of the same shapes (``A[i][j][k]``), is strict JSON (no NaN),
and ``.npz`` holds one array per field, nested names joined by dots (``grid.x_H``, ``checks.verified_norm``).
Every file is written to a temporary file and renamed.
"""

from __future__ import annotations

import io
import json
import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from gantry.errors import ConfigError
from gantry.io.controller_store import SCHEDULING, StoredDesign
from gantry.io.results import atomic_write_bytes, atomic_write_text

__all__ = ["FORMATS", "CHECK_KEYS", "MATLAB_RECIPE", "export_fields", "export_design", "default_export_path"]

#: ``gantry_to_pss.m``, written beside every ``.mat`` export (tests/test_export.py rebuilds a design as it does).
MATLAB_RECIPE = """function sys = gantry_to_pss(file)
%GANTRY_TO_PSS  The controller of a gantry .mat export: an ss (LTI design) or a pss over an rgrid (GS design).
%   sys = gantry_to_pss('GS2.mat') needs LPVTools for a GS design (pss, rgrid); an LTI design is a plain ss.
%   K.A is n x n x N with N = q * 2 grid points, x_H varying fastest (MATLAB's column-major order), so
%   reshape(K.A, n, n, q, 2) is the q x 2 array of the grid (x_H, x_H_dot); written by gantry export.
S = load(file);
K = S.K;
n = size(K.A, 1);
sz = double(K.grid.shape(:)');
A = reshape(K.A, n, n, sz(1), sz(2));
B = reshape(K.B, n, [], sz(1), sz(2));
C = reshape(K.C, [], n, sz(1), sz(2));
D = reshape(K.D, size(K.D, 1), [], sz(1), sz(2));
sys = ss(A, B, C, D, K.Ts);
sys.InputName = K.InputName;
sys.OutputName = K.OutputName;
if ~isempty(K.grid.names)
    sys = pss(sys, rgrid(K.grid.names, {K.grid.x_H, K.grid.x_H_dot}));
end
end
"""

#: Export formats (file suffixes).
FORMATS = ("mat", "json", "npz")
#: Record entries exported as ``checks`` (those a design type has; None and NaN are left out).
CHECK_KEYS = ("verified_norm", "gamma_opt", "closed_loop_stable", "solver_status", "dense_max_eig",
              "frozen_norm_max", "sampled_max_spectral_radius", "max_pole_modulus", "gamma_bracket_low",
              "frozen_lower_bound_value", "reconstruction_cond")


def _scalar(v: Any) -> bool:
    """A finite number, a bool or a word (a record's "nan" for "not computed" is left out)."""
    if isinstance(v, str):
        return v.strip().lower() not in ("nan", "inf", "-inf", "")
    if isinstance(v, bool):
        return True
    return isinstance(v, (int, float)) and math.isfinite(v)


def _stack(M: np.ndarray, scheduled: bool) -> np.ndarray:
    """(q, 2, r, c) -> (r, c, 2q) with the first grid axis fastest; (r, c) -> (r, c, 1)."""
    M = np.asarray(M, dtype=float)
    if not scheduled:
        return M[:, :, None].copy()
    q, v = M.shape[:2]
    return np.ascontiguousarray(np.transpose(M, (2, 3, 1, 0)).reshape(M.shape[2], M.shape[3], v * q))


def export_fields(design: StoredDesign, method: str | None = None) -> dict[str, Any]:
    """The exported fields of ``design`` (module docstring), arrays as ndarrays.

    Parameters
    ----------
    design : StoredDesign
    method : {"zoh", "tustin", "cont"} or "disc", optional
        Which matrices (default: the design's default, the simulator's discrete controller).
    """
    from gantry.reference import thesis_tables

    method = method or design.default_method
    mats = design.matrices(method)
    fields: dict[str, Any] = {"name": design.id, "kind": design.kind, "type": str(design.record.get("type", design.kind)),
                              "method": method, "Ts": design.dt(method), "T": design.T}
    for key, M in zip("ABCD", mats):
        fields[key] = _stack(M, design.scheduled)
    fields["InputName"] = list(design.inputs)
    fields["OutputName"] = list(design.outputs)
    if design.scheduled:
        th, rt = (np.asarray(design.arrays[k], dtype=float) for k in ("theta_grid", "rate_pair"))
        xh, xhd = np.meshgrid(th, rt, indexing="xy")   # (2, q): x_H along a row, so ravel() has x_H fastest
        fields["grid"] = {"names": list(SCHEDULING), "x_H": th, "x_H_dot": rt,
                          "shape": np.array([th.size, rt.size], dtype=float),
                          "points": np.column_stack([xh.ravel(), xhd.ravel()])}
        fields["rate_bounds"] = {"x_H": rt.copy()}
    else:   # one grid point; empty fields are empty arrays (an empty struct read back as [[None]], issue 28)
        fields["grid"] = {"names": [], "x_H": np.zeros(0), "x_H_dot": np.zeros(0), "shape": np.array([1.0, 1.0]),
                          "points": np.zeros((1, 0))}
        fields["rate_bounds"] = {"x_H": np.zeros(0)}
    gamma = design.gamma
    fields["gamma"] = float("nan") if gamma is None else gamma
    ref = thesis_tables()["designs"].get(str(design.record.get("type", "")), {}).get("gamma")
    fields["gamma_thesis"] = float("nan") if ref is None else float(ref)
    fields["checks"] = {k: design.record[k] for k in CHECK_KEYS if _scalar(design.record.get(k))}
    digest = design.record.get("content_sha256") or {}
    fields["source"] = {"design": "" if design.path is None else str(design.path),
                        "content_sha256": str(digest.get("arrays", "")) if isinstance(digest, dict) else "",
                        "gantry_version": str((design.record.get("provenance") or {}).get("versions", {})
                                              .get("gantry", ""))}
    return fields


def _json_value(v: Any) -> Any:
    if isinstance(v, dict):
        return {k: _json_value(x) for k, x in v.items()}
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, float) and not math.isfinite(v):
        return None          # strict JSON: an unknown gamma_thesis is null
    return v


def _mat_value(v: Any) -> Any:
    if isinstance(v, dict):
        return {k: _mat_value(x) for k, x in v.items()}
    if isinstance(v, list) and all(isinstance(x, str) for x in v):
        return np.array(v, dtype=object).reshape(1, len(v)) if v else np.zeros((1, 0), dtype=object)  # cell row
    if isinstance(v, bool):
        return np.array(v)
    return v


def _flat(prefix: str, v: Any, out: dict[str, np.ndarray]) -> None:
    if isinstance(v, dict):
        for k, x in v.items():
            _flat(f"{prefix}.{k}" if prefix else k, x, out)
        return
    out[prefix] = np.asarray(v, dtype=str) if isinstance(v, list) else np.asarray(v)


def default_export_path(design: StoredDesign, fmt: str) -> Path:
    """``<design folder>.<fmt>``, next to the design folder (``results/<exp>/designs/LTI.mat``)."""
    if design.path is None:
        raise ConfigError(f"design {design.id} is not stored; give the output file.")
    return Path(design.path).with_name(f"{Path(design.path).name}.{fmt}")


def export_design(design: StoredDesign, path: str | os.PathLike[str], fmt: str | None = None, *,
                  method: str | None = None) -> Path:
    """Write ``design`` to ``path`` as ``.mat``, ``.json`` or ``.npz`` (atomically); return the path.

    Parameters
    ----------
    design : StoredDesign
    path : path-like
        The output file.
    fmt : {"mat", "json", "npz"}, optional
        Default: the file's suffix.
    method : str, optional, keyword-only
        Which matrices (:func:`export_fields`).

    Raises
    ------
    ConfigError
        An unknown format or method.
    """
    path = Path(path)
    fmt = fmt or path.suffix.lstrip(".").lower()
    if fmt not in FORMATS:
        raise ConfigError(f"export format {fmt!r} (file {path}); allowed: {list(FORMATS)}.")
    fields = export_fields(design, method)
    if fmt == "json":
        return atomic_write_text(path, json.dumps(_json_value(fields), indent=1, allow_nan=False) + "\n")
    buf = io.BytesIO()
    if fmt == "mat":
        import scipy.io

        scipy.io.savemat(buf, {"K": _mat_value(fields)}, oned_as="column", long_field_names=True)
        recipe = path.with_name("gantry_to_pss.m")
        if not (recipe.is_file() and recipe.read_text(encoding="utf-8", errors="replace") == MATLAB_RECIPE):
            atomic_write_text(recipe, MATLAB_RECIPE)
    else:
        flat: dict[str, np.ndarray] = {}
        _flat("", fields, flat)
        np.savez(buf, **flat)
    return atomic_write_bytes(path, buf.getvalue())
