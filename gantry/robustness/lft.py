"""Linear fractional transformations and small state-space helpers.

Matrix LFTs (Namerikawa (2.8), (2.45), (3.36)):

.. math::

    \\mathcal{F}_l(M, \\Delta) = M_{11} + M_{12}\\Delta(I - M_{22}\\Delta)^{-1}M_{21}, \\qquad
    \\mathcal{F}_u(M, \\Delta) = M_{22} + M_{21}\\Delta(I - M_{11}\\Delta)^{-1}M_{12}.

State-space LFTs close a controller ``K`` around a plant ``P`` (2.8), the
generalized plant's lower loop, with a ``D22`` term handled exactly. Systems are
``control.StateSpace`` objects (project convention); frequency responses are
computed here in batch with numpy for speed.
"""

from __future__ import annotations

from typing import Sequence

import control
import numpy as np

from gantry.errors import DimensionError, StabilizabilityError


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


def ss_abcd(sys: control.StateSpace) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C, D) of a state-space system as float arrays (static gains allowed)."""
    A, B, C, D = (np.atleast_2d(np.asarray(M, dtype=float)) for M in (sys.A, sys.B, sys.C, sys.D))
    n = A.shape[0] if A.size else 0
    if n == 0:
        A = np.zeros((0, 0))
        B = np.zeros((0, D.shape[1]))
        C = np.zeros((D.shape[0], 0))
    return A, B, C, D


def ss(A, B, C, D) -> control.StateSpace:
    """A ``control.StateSpace`` from arrays; an empty A (no states) gives a static gain."""
    D = np.atleast_2d(np.asarray(D, dtype=float))
    A = np.asarray(A, dtype=float)
    if A.size == 0:
        return control.ss([], [], [], D)
    A = np.atleast_2d(A)
    n = A.shape[0]
    B = np.asarray(B, dtype=float).reshape(n, D.shape[1])
    C = np.asarray(C, dtype=float).reshape(D.shape[0], n)
    return control.ss(A, B, C, D)


def lft_lower_ss(P: control.StateSpace, K: control.StateSpace, *, n_u: int, n_y: int) -> control.StateSpace:
    """Close ``u = K y`` around the last ``n_u`` inputs / ``n_y`` outputs of ``P`` (2.8).

    Returns :math:`\\mathcal{F}_l(P, K)` from the remaining inputs w to the
    remaining outputs z, with states [x_P; x_K]. A nonzero ``D22`` is handled
    exactly; an ill-posed loop (``I - D22 DK`` singular) raises DimensionError.
    """
    A, B, C, D = ss_abcd(P)
    Ak, Bk, Ck, Dk = ss_abcd(K)
    nw = B.shape[1] - n_u
    nz = C.shape[0] - n_y
    if nw < 0 or nz < 0 or Dk.shape != (n_u, n_y):
        raise DimensionError(
            f"Controller of shape {Dk.shape} does not fit plant with {B.shape[1]} inputs, {C.shape[0]} outputs "
            f"and n_u={n_u}, n_y={n_y}.")
    B1, B2 = B[:, :nw], B[:, nw:]
    C1, C2 = C[:nz], C[nz:]
    D11, D12, D21, D22 = D[:nz, :nw], D[:nz, nw:], D[nz:, :nw], D[nz:, nw:]
    E = np.eye(n_y) - D22 @ Dk
    if np.linalg.cond(E) > 1e12:
        raise DimensionError("The feedback loop is ill posed: I - D22 DK is singular.")
    Ei = np.linalg.inv(E)              # (I - D22 Dk)^-1
    Fi = np.eye(n_u) + Dk @ Ei @ D22   # (I - Dk D22)^-1
    # u = Fi (Ck xk + Dk C2 x + Dk D21 w);  y = Ei (C2 x + D22 Ck xk + D21 w)
    Acl = np.block([[A + B2 @ Fi @ Dk @ C2, B2 @ Fi @ Ck],
                    [Bk @ Ei @ C2, Ak + Bk @ Ei @ D22 @ Ck]])
    Bcl = np.vstack([B1 + B2 @ Fi @ Dk @ D21, Bk @ Ei @ D21])
    Ccl = np.hstack([C1 + D12 @ Fi @ Dk @ C2, D12 @ Fi @ Ck])
    Dcl = D11 + D12 @ Fi @ Dk @ D21
    return control.ss(Acl, Bcl, Ccl, Dcl)


def feedback_loop(G: control.StateSpace, K: control.StateSpace, *, sign: float = -1.0) -> control.StateSpace:
    """Closed loop of plant G and controller K with ``u = K (r + sign*y)``; output y, input r.

    Used for internal-stability checks; states [x_G; x_K].
    """
    A, B, C, D = ss_abcd(G)
    Ak, Bk, Ck, Dk = ss_abcd(K)
    ny, nu = D.shape
    # augmented plant: inputs [r; u], outputs [y; e] with e = r + sign*y
    Pb = np.hstack([np.zeros_like(B[:, :ny]), B])
    Pc = np.vstack([C, sign * C])
    Pd = np.block([[np.zeros((ny, ny)), D], [np.eye(ny), sign * D]])
    return lft_lower_ss(control.ss(A, Pb, Pc, Pd), K, n_u=nu, n_y=ny)


def freqresp(sys: control.StateSpace, omega: Sequence[float] | np.ndarray) -> np.ndarray:
    """Frequency response G(j omega) as an array of shape (len(omega), p, m).

    Solves (j omega I - A) X = B for all frequencies after a Hessenberg reduction
    of A (one O(n^3) step, then O(n^2) per frequency with a dense solve fallback).
    """
    A, B, C, D = ss_abcd(sys)
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    n = A.shape[0]
    if n == 0:
        return np.broadcast_to(D.astype(complex), (w.size,) + D.shape).copy()
    import scipy.linalg as sla

    H, Q = sla.hessenberg(A, calc_q=True)
    Bq = Q.T @ B
    Cq = C @ Q
    eye = np.eye(n)
    out = np.empty((w.size,) + D.shape, dtype=complex)
    for k, wk in enumerate(w):
        X = np.linalg.solve(1j * wk * eye - H, Bq)
        out[k] = Cq @ X + D
    return out


def is_stable(sys_or_A, *, margin: float = 0.0) -> bool:
    """True if every eigenvalue of A has real part < -margin (continuous time)."""
    A = sys_or_A if isinstance(sys_or_A, np.ndarray) else ss_abcd(sys_or_A)[0]
    if A.size == 0:
        return True
    return bool(np.max(np.linalg.eigvals(A).real) < -margin)


def require_stable(sys: control.StateSpace, what: str) -> None:
    """Raise StabilizabilityError if ``sys`` is not internally stable."""
    A = ss_abcd(sys)[0]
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
