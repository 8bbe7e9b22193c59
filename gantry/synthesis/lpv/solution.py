"""A solution (4.16) of Theorem 4.3's LMIs, and the scaling of the coordinates it lives in."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Mapping

import numpy as np

from gantry.errors import DimensionError
from gantry.synthesis.basis import Basis
from gantry.synthesis.lpv.lmis import ahat_from_projection

__all__ = ["LPVSolution", "scale_stack"]


def scale_stack(S: Mapping[str, np.ndarray], w0: float, t: np.ndarray) -> dict[str, np.ndarray]:
    """Scaled plant matrices (stacked, :meth:`Gridded.stacked`): A_s = T^-1 A T / w0, B_s = T^-1 B / sqrt(w0),
    C_s = C T / sqrt(w0)."""
    d = dict(S)
    r = np.sqrt(w0)
    ti = 1.0 / t
    return {
        "A": ti[None, :, None] * d["A"] * t[None, None, :] / w0,
        "B1": ti[None, :, None] * d["B1"] / r,
        "B2": ti[None, :, None] * d["B2"] / r,
        "C1": d["C1"] * t[None, None, :] / r,
        "C2": d["C2"] * t[None, None, :] / r,
        "D11": d["D11"], "D12": d["D12"], "D21": d["D21"], "D22": d["D22"],
    }


@dataclass(frozen=True)
class LPVSolution:
    """Solution (4.16) in the solver's coordinates, with the scaling to undo it.

    X(theta) = sum_k f_k(theta) Xk[k], likewise Y, B_hat, C_hat, D_hat and,
    when ``Ahk`` is given, A_hat. ``Ahk = None``: A_hat was eliminated and is
    computed pointwise from the plant (:func:`ahat_from_projection`).
    Scaled plant: A_s = T^-1 A T / w0, B_s = T^-1 B / sqrt(w0),
    C_s = C T / sqrt(w0), D_s = D (T = diag(t)).
    """

    gamma: float
    basis_X: Basis
    basis_Y: Basis
    basis_hat: Basis
    Xk: np.ndarray
    Yk: np.ndarray
    Ahk: np.ndarray | None
    Bhk: np.ndarray
    Chk: np.ndarray
    Dhk: np.ndarray
    w0: float
    t: np.ndarray

    @property
    def ahat_eliminated(self) -> bool:
        """True if A_hat is computed from the plant (projection lemma), not stored."""
        return self.Ahk is None

    def evaluate(self, points: np.ndarray, rates: np.ndarray | None = None, *,
                 plant: Mapping[str, np.ndarray] | None = None, gamma: float | None = None) -> dict[str, np.ndarray]:
        """Batched X, Y, Ah, Bh, Ch, Dh at points (G, np); Xd, Yd at (points, scaled rates).

        ``plant``: the scaled plant matrices at the points (batched, as
        :func:`scale_stack` returns them); needed for A_hat when it was eliminated,
        which is then computed for ``gamma`` (default: the solution's).
        """
        P = np.atleast_2d(points)
        fX, fY, fH = (b.values(P) for b in (self.basis_X, self.basis_Y, self.basis_hat))
        out = {
            "X": np.einsum("gk,kij->gij", fX, self.Xk),
            "Y": np.einsum("gk,kij->gij", fY, self.Yk),
            "Bh": np.einsum("gk,kij->gij", fH, self.Bhk),
            "Ch": np.einsum("gk,kij->gij", fH, self.Chk),
            "Dh": np.einsum("gk,kij->gij", fH, self.Dhk),
        }
        if rates is not None:
            R = np.atleast_2d(rates)
            out["Xd"] = np.einsum("gk,kij->gij", self.basis_X.rate_values(P, R), self.Xk)
            out["Yd"] = np.einsum("gk,kij->gij", self.basis_Y.rate_values(P, R), self.Yk)
        if self.Ahk is not None:
            out["Ah"] = np.einsum("gk,kij->gij", fH, self.Ahk)
        elif plant is not None:
            if plant["A"].shape[0] != P.shape[0]:
                raise DimensionError(f"plant has {plant['A'].shape[0]} samples for {P.shape[0]} points.")
            out["Ah"] = ahat_from_projection(out, plant, self.gamma if gamma is None else float(gamma))
        return out

    @property
    def theta_dot_dependent(self) -> bool:
        """True if both X and Y vary with theta (then A_K depends on theta_dot for every (4.17) choice)."""
        return not (self.basis_X.is_constant or self.basis_Y.is_constant)

    @property
    def variables(self) -> int:
        """Number of scalar decision variables (symmetric X, Y counted once)."""
        n = self.Xk.shape[-1]
        sym = n * (n + 1) // 2
        out = (self.Xk.shape[0] + self.Yk.shape[0]) * sym + self.Bhk.size + self.Chk.size
        out += 0 if self.Ahk is None else self.Ahk.size
        return int(out + (self.Dhk.size if np.any(self.Dhk) else 0))
