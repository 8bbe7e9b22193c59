"""Linear fractional transformations and small state-space helpers.

Matrix LFTs (Namerikawa (2.8), (2.45), (3.36)):

.. math::

    \\mathcal{F}_l(M, \\Delta) = M_{11} + M_{12}\\Delta(I - M_{22}\\Delta)^{-1}M_{21}, \\qquad
    \\mathcal{F}_u(M, \\Delta) = M_{22} + M_{21}\\Delta(I - M_{11}\\Delta)^{-1}M_{12}.

Closing a controller around a state-space plant (2.8) is
:func:`gantry.systems.lft.closed_loop` (one lower LFT for all of gantry);
:func:`feedback_loop` builds the unity-feedback loop from it.
"""

from __future__ import annotations

from typing import Sequence

import control
import numpy as np

from gantry.errors import DimensionError, StabilizabilityError
from gantry.systems.lft import abcd, lft


def _split(M: np.ndarray, rows: int, cols: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    return M[:rows, :cols], M[:rows, cols:], M[rows:, :cols], M[rows:, cols:]


def _operands(M: np.ndarray, Delta: np.ndarray):
    """M and Delta as 2-D arrays with their shapes (a, b) = Delta.shape, (p, q) = M.shape, checked to fit."""
    M = np.atleast_2d(np.asarray(M))
    Delta = np.atleast_2d(np.asarray(Delta))
    a, b = Delta.shape
    p, q = M.shape
    if a > q or b > p:
        raise DimensionError(f"Delta of shape {Delta.shape} does not fit M of shape {M.shape}.")
    return M, Delta, a, b, p, q


def lft_lower(M: np.ndarray, Delta: np.ndarray) -> np.ndarray:
    """Lower LFT :math:`\\mathcal{F}_l(M,\\Delta)` (2.8), (2.45), (2.47).

    Parameters
    ----------
    M : (p, q) array
        Coefficient matrix; its lower-right block ``M22`` has the shape of ``Delta.T``.
    Delta : (a, b) array
        Closes the lower loop: ``w = Delta z`` with ``z = M21 d + M22 w``.

    Returns
    -------
    ndarray
        The (p - b) x (q - a) matrix.

    Raises
    ------
    DimensionError
        If the shapes do not fit or the LFT is ill posed (``I - M22 Delta`` singular).
    """
    M, Delta, a, b, p, q = _operands(M, Delta)
    M11, M12, M21, M22 = _split(M, p - b, q - a)
    X = np.eye(b) - M22 @ Delta
    if np.linalg.cond(X) > 1e14:
        raise DimensionError("The lower LFT is ill posed: I - M22 Delta is singular (Theorem 2.4).")
    return M11 + M12 @ Delta @ np.linalg.solve(X, M21)


def lft_upper(M: np.ndarray, Delta: np.ndarray) -> np.ndarray:
    """Upper LFT :math:`\\mathcal{F}_u(M,\\Delta)` (3.36).

    ``Delta`` (a x b) closes the upper loop: ``w = Delta z`` with ``z = M11 w + M12 d``,
    so ``M11`` is b x a.
    """
    M, Delta, a, b, p, q = _operands(M, Delta)
    M11, M12, M21, M22 = _split(M, b, a)
    X = np.eye(b) - M11 @ Delta
    if np.linalg.cond(X) > 1e14:
        raise DimensionError("The upper LFT is ill posed: I - M11 Delta is singular.")
    return M22 + M21 @ Delta @ np.linalg.solve(X, M12)


def feedback_loop(G: control.StateSpace, K: control.StateSpace, *, sign: float = -1.0) -> control.StateSpace:
    """Closed loop of plant G and controller K with ``u = K (r + sign*y)``; output y, input r.

    Used for internal-stability checks; states [x_G; x_K].
    """
    A, B, C, D = abcd(G)
    ny, nu = D.shape
    # augmented plant: inputs [r; u], outputs [y; e] with e = r + sign*y
    Pb = np.hstack([np.zeros_like(B[:, :ny]), B])
    Pc = np.vstack([C, sign * C])
    Pd = np.block([[np.zeros((ny, ny)), D], [np.eye(ny), sign * D]])
    return lft(control.ss(A, Pb, Pc, Pd), K, nu=nu, ny=ny)


def is_stable(sys_or_A, *, margin: float = 0.0) -> bool:
    """True if every eigenvalue of A has real part < -margin (continuous time)."""
    A = sys_or_A if isinstance(sys_or_A, np.ndarray) else abcd(sys_or_A)[0]
    if A.size == 0:
        return True
    return bool(np.max(np.linalg.eigvals(A).real) < -margin)


def require_stable(sys: control.StateSpace, what: str) -> None:
    """Raise StabilizabilityError if ``sys`` is not internally stable."""
    A = abcd(sys)[0]
    if A.size and np.max(np.linalg.eigvals(A).real) >= 0:
        worst = np.max(np.linalg.eigvals(A).real)
        raise StabilizabilityError(f"{what} is not stable: largest real part of a pole is {worst:.4g} >= 0.")


def tf_to_ss(num: Sequence[float], den: Sequence[float]) -> control.StateSpace:
    """SISO transfer function (polynomial coefficients, highest power first) to a minimal StateSpace."""
    return control.ss(control.tf(list(num), list(den)))


def zpk_to_ss(zeros: Sequence[complex], poles: Sequence[complex], gain: float) -> control.StateSpace:
    """SISO zero-pole-gain (k * prod(s - z) / prod(s - p)) to a real StateSpace (balanced companion)."""
    num = np.real_if_close(gain * np.poly(list(zeros)) if len(zeros) else np.array([gain]))
    den = np.real_if_close(np.poly(list(poles)))
    return control.ss(control.tf(np.real(num), np.real(den)))
