"""The LMIs of Theorem 4.3, written once for cvxpy expressions and for batched numpy arrays.

``v`` holds the variables at one (theta, theta_dot) (X, Y, Xd, Yd, Ah, Bh,
Ch, Dh), ``P`` the plant matrices (A, B1, B2, C1, C2, D11, D12, D21). For
numpy every array may carry a leading batch axis; pass ``bmat=numpy.block``
and a batched ``eye``; for cvxpy ``bmat=cvxpy.bmat``, ``eye=numpy.eye``.

* :func:`lmi_blocks` is (4.15);
* :func:`eliminated_blocks` are the two LMIs left after eliminating A_hat from
  (4.15) by the projection lemma, and :func:`ahat_from_projection` the A_hat
  that then satisfies (4.15) (module docstring of :mod:`gantry.synthesis.lpv`);
* :func:`coupling` is [X I; I Y] of (4.15).
"""

from __future__ import annotations

from typing import Any, Callable, Mapping

import numpy as np

__all__ = ["lmi_blocks", "eliminated_blocks", "ahat_from_projection", "coupling", "batched_eye", "sym"]


def _T(M):
    return M.T if not isinstance(M, np.ndarray) else np.swapaxes(M, -1, -2)


def sym(M):
    """(M + M^T) / 2 (batched for numpy)."""
    return 0.5 * (M + _T(M))


def batched_eye(G: int) -> Callable[[int], np.ndarray]:
    """``eye(m)`` broadcast to (G, m, m)."""
    return lambda m: np.broadcast_to(np.eye(m), (G, m, m))


def _plant(P: Mapping[str, Any]):
    return tuple(P[k] for k in ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21"))


def lmi_blocks(v: Mapping[str, Any], P: Mapping[str, Any], gamma: Any, *, eye=np.eye, bmat=np.block) -> Any:
    """The matrix of the first LMI (4.15) (symmetric, < 0 required)."""
    X, Y, Xd, Yd = v["X"], v["Y"], v["Xd"], v["Yd"]
    Ah, Bh, Ch, Dh = v["Ah"], v["Bh"], v["Ch"], v["Dh"]
    A, B1, B2, C1, C2, D11, D12, D21 = _plant(P)
    b11 = Xd + X @ A + _T(A) @ X + Bh @ C2 + _T(Bh @ C2)
    b21 = _T(Ah) + A + B2 @ Dh @ C2
    b22 = -Yd + A @ Y + Y @ _T(A) + B2 @ Ch + _T(B2 @ Ch)
    b31 = _T(X @ B1 + Bh @ D21)
    b32 = _T(B1 + B2 @ Dh @ D21)
    b41 = C1 + D12 @ Dh @ C2
    b42 = C1 @ Y + D12 @ Ch
    b43 = D11 + D12 @ Dh @ D21
    nw, nz = D11.shape[-1], D11.shape[-2]
    rows = [[b11, _T(b21), _T(b31), _T(b41)],
            [b21, b22, _T(b32), _T(b42)],
            [b31, b32, -gamma * eye(nw), _T(b43)],
            [b41, b42, b43, -gamma * eye(nz)]]
    return bmat(rows)


def _q_blocks(v: Mapping[str, Any], P: Mapping[str, Any], gamma: Any, eye, bmat):
    """Q1, Q2 (rows 1 and 2 of (4.15) right of the 2x2 block) and S (the lower-right block)."""
    X, Y, Bh, Ch, Dh = v["X"], v["Y"], v["Bh"], v["Ch"], v["Dh"]
    A, B1, B2, C1, C2, D11, D12, D21 = _plant(P)
    nw, nz = D11.shape[-1], D11.shape[-2]
    Dcl = D11 + D12 @ Dh @ D21
    Q1 = bmat([[X @ B1 + Bh @ D21, _T(C1 + D12 @ Dh @ C2)]])
    Q2 = bmat([[B1 + B2 @ Dh @ D21, _T(C1 @ Y + D12 @ Ch)]])
    S = bmat([[-gamma * eye(nw), _T(Dcl)], [Dcl, -gamma * eye(nz)]])
    return Q1, Q2, S


def eliminated_blocks(v: Mapping[str, Any], P: Mapping[str, Any], gamma: Any, *, eye=np.eye,
                      bmat=np.block) -> tuple[Any, Any]:
    """The two LMIs (< 0) equivalent to (4.15) being solvable in A_hat (projection lemma).

    .. math::

        \\begin{bmatrix} \\dot X + XA + A^TX + \\hat B C_2 + C_2^T\\hat B^T & Q_1 \\\\ Q_1^T & S \\end{bmatrix} < 0,
        \\qquad
        \\begin{bmatrix} -\\dot Y + AY + YA^T + B_2\\hat C + \\hat C^T B_2^T & Q_2 \\\\ Q_2^T & S \\end{bmatrix} < 0

    with Q1 = [X B1 + B_hat D21, (C1 + D12 D_hat C2)^T], Q2 = [B1 + B2 D_hat D21,
    (C1 Y + D12 C_hat)^T] and S = [-gamma I, D_cl^T; D_cl, -gamma I]: A_hat
    appears in (4.15) only in the (1, 2) block, so a free A_hat exists iff the
    two principal submatrices without row/column 2 and without row/column 1 are
    negative definite.
    """
    X, Y, Xd, Yd, Bh, Ch, Dh = (v[k] for k in ("X", "Y", "Xd", "Yd", "Bh", "Ch", "Dh"))
    A, B1, B2, C1, C2, D11, D12, D21 = _plant(P)
    Q1, Q2, S = _q_blocks(v, P, gamma, eye, bmat)
    P1 = Xd + X @ A + _T(A) @ X + Bh @ C2 + _T(Bh @ C2)
    P2 = -Yd + A @ Y + Y @ _T(A) + B2 @ Ch + _T(B2 @ Ch)
    return bmat([[P1, Q1], [_T(Q1), S]]), bmat([[P2, Q2], [_T(Q2), S]])


def ahat_from_projection(v: Mapping[str, np.ndarray], P: Mapping[str, np.ndarray], gamma: float) -> np.ndarray:
    """A_hat(theta) with which (4.15) holds whenever :func:`eliminated_blocks` hold (numpy, batched).

    With Z = A_hat + (A + B2 D_hat C2)^T the (1, 2) block of (4.15), the choice
    Z = Q1 S^-1 Q2^T makes the Schur complement of S block diagonal, with the
    Schur complements of the two eliminated LMIs on its diagonal:

    .. math::

        \\hat A = -(A + B_2\\hat D C_2)^T + Q_1 S^{-1} Q_2^T .

    It does not depend on theta_dot.
    """
    G = np.shape(v["X"])[:-2]
    eye = batched_eye(G[0]) if G else np.eye
    Q1, Q2, S = _q_blocks(v, P, gamma, eye, np.block)
    A, B2, C2, Dh = P["A"], P["B2"], P["C2"], v["Dh"]
    return -_T(A + B2 @ Dh @ C2) + Q1 @ np.linalg.solve(S, _T(Q2))


def coupling(X: Any, Y: Any, *, eye=np.eye, bmat=np.block, s: Any = 1.0) -> Any:
    """[X I; I Y] of (4.15) (``s`` multiplies I)."""
    n = X.shape[-1]
    I = eye(n)
    return bmat([[X, s * I], [s * I, Y]])
