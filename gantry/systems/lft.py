"""The lower LFT: a controller closed around a generalized plant, (4.2)-(4.3), written once.

With ``u = K y`` (positive feedback, (4.2)) and ``y = C2 x + D21 w + D22 u``,
``u = Q (D_K C2 x + C_K x_K + D_K D21 w)``, ``Q = (I - D_K D22)^-1``:

.. math::

    A_{cl} = \\begin{bmatrix} A + B_2 U_x & B_2 U_K \\\\ B_K (C_2 + D_{22} U_x) & A_K + B_K D_{22} U_K \\end{bmatrix},
    \\; B_{cl} = \\begin{bmatrix} B_1 + B_2 U_w \\\\ B_K (D_{21} + D_{22} U_w) \\end{bmatrix},
    \\; C_{cl} = [C_1 + D_{12} U_x,\\; D_{12} U_K], \\; D_{cl} = D_{11} + D_{12} U_w

with ``U_x = Q D_K C_2``, ``U_K = Q C_K``, ``U_w = Q D_K D_{21}``; for ``D22 = 0`` this is
exactly (4.3) (also Namerikawa (2.8)). Every closed loop of gantry -- synthesis
verification, the frozen and 10 kHz checks of the GS designs, the robustness loop,
the benchmarks -- is this function; the matrices may carry leading batch axes
(one closed loop per grid point).
"""

from __future__ import annotations

from typing import Any, Mapping

import control
import numpy as np

from gantry.errors import DimensionError, VerificationError
from gantry.systems.plant import GeneralizedPlant

__all__ = ["abcd", "closed_loop_matrices", "closed_loop", "lft"]

_P = ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22")


def _T(M: np.ndarray) -> np.ndarray:
    return np.swapaxes(M, -1, -2)


def abcd(K: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A_K, B_K, C_K, D_K) of a controller: a state-space system, a gantry Controller at one point, or a 4-tuple.

    Arrays with leading batch axes are kept as they are (one controller per grid point).
    """
    if isinstance(K, (tuple, list)) and len(K) == 4:
        Ak, Bk, Ck, Dk = K
    else:
        Ak, Bk, Ck, Dk = K.A, K.B, K.C, K.D
    Ak, Bk, Ck, Dk = (np.asarray(M, dtype=float) for M in (Ak, Bk, Ck, Dk))
    if Ak.ndim > 2:
        return Ak, Bk, Ck, Dk
    Dk = np.atleast_2d(Dk)
    nk = Ak.shape[0] if Ak.size else 0
    return (Ak.reshape(nk, nk), Bk.reshape(nk, Dk.shape[1]), Ck.reshape(Dk.shape[0], nk), Dk)


def _blocks(P: GeneralizedPlant | Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
    if isinstance(P, GeneralizedPlant):
        return {k: getattr(P, k) for k in _P}
    out = {k: np.asarray(P[k], dtype=float) for k in _P if k in P}
    A = out["A"]
    lead = A.shape[:-2]
    n = A.shape[-1]
    nu, ny = out["B2"].shape[-1], out["C2"].shape[-2]
    nw = out["B1"].shape[-1] if "B1" in out else 0
    nz = out["C1"].shape[-2] if "C1" in out else 0
    defaults = {"B1": (n, nw), "C1": (nz, n), "D11": (nz, nw), "D12": (nz, nu), "D21": (ny, nw), "D22": (ny, nu)}
    for k, shape in defaults.items():
        if k not in out:
            out[k] = np.zeros(lead + shape)
    return out


def closed_loop_matrices(P: GeneralizedPlant | Mapping[str, np.ndarray],
                         K: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A_cl, B_cl, C_cl, D_cl) of the lower LFT of P and K (module docstring), D22 handled.

    Parameters
    ----------
    P : GeneralizedPlant or mapping of its blocks
        The plant; a mapping ``{"A": ..., "B2": ..., "C2": ...}`` (missing blocks zero) may hold
        stacked matrices (G, ., .), one plant per grid point.
    K : state-space system, Controller at one point, or (A_K, B_K, C_K, D_K)
        From y to u (stacked like P if P is).

    Raises
    ------
    DimensionError
        The controller does not map the plant's measurements to its controls.
    VerificationError
        ``I - D_K D22`` is singular (ill-posed loop).
    """
    p = _blocks(P)
    Ak, Bk, Ck, Dk = abcd(K)
    nu, ny = p["B2"].shape[-1], p["C2"].shape[-2]
    if Dk.shape[-2:] != (nu, ny):
        raise DimensionError(f"controller must map ny={ny} measurements to nu={nu} controls; "
                             f"got D_K of shape {Dk.shape[-2:]}.")
    Mw = np.eye(nu) - Dk @ p["D22"]
    if np.max(np.linalg.cond(Mw)) > 1e12:
        raise VerificationError("I - D_K D22 is singular: the closed loop is ill-posed.")
    Q = np.linalg.inv(Mw)
    Ux = Q @ Dk @ p["C2"]
    Uk = Q @ Ck
    Uw = Q @ Dk @ p["D21"]
    Acl = np.block([[p["A"] + p["B2"] @ Ux, p["B2"] @ Uk],
                    [Bk @ (p["C2"] + p["D22"] @ Ux), Ak + Bk @ p["D22"] @ Uk]])
    Bcl = np.concatenate([p["B1"] + p["B2"] @ Uw, Bk @ (p["D21"] + p["D22"] @ Uw)], axis=-2)
    Ccl = np.concatenate([p["C1"] + p["D12"] @ Ux, p["D12"] @ Uk], axis=-1)
    Dcl = p["D11"] + p["D12"] @ Uw
    return Acl, Bcl, Ccl, Dcl


def closed_loop(P: GeneralizedPlant, K: Any) -> control.StateSpace:
    """The closed loop (4.3) from w to z as a ``control.StateSpace`` (inputs ``P.w_names``, outputs ``P.z_names``)."""
    Acl, Bcl, Ccl, Dcl = closed_loop_matrices(P, K)
    nk = Acl.shape[0] - P.n
    states = list(P.state_names) + [f"xK{i + 1}" for i in range(nk)]
    return control.ss(Acl, Bcl, Ccl, Dcl, inputs=list(P.w_names), outputs=list(P.z_names), states=states,
                      name=f"{P.name}_cl")


def lft(P: control.StateSpace, K: Any, *, nu: int, ny: int) -> control.StateSpace:
    """:math:`\\mathcal{F}_l(P, K)` for a system whose last ``nu`` inputs / ``ny`` outputs are u / y.

    For plants built elsewhere (``control.hinfsyn``'s convention); the same algebra as
    :func:`closed_loop`, states [x_P; x_K].
    """
    return closed_loop(GeneralizedPlant.from_counts(P, nu=nu, ny=ny), K)
