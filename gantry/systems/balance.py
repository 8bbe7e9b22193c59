"""Diagonal state balancing of a state-space realization (powers of 2, exact in floating point).

Used by the synthesis scaling (:mod:`gantry.synthesis.scaling`), the H-inf norm
(:mod:`gantry.analysis.norms`), the frequency responses (:mod:`gantry.systems.freqresp`)
and the PBH test of :class:`~gantry.systems.plant.GeneralizedPlant`.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["balance_states", "pow2", "MAX_LOG2"]

#: |log2| bound on any single scale factor.
MAX_LOG2 = 60


def pow2(x: np.ndarray | float) -> np.ndarray:
    """Round positive numbers to the nearest power of 2 (in log scale)."""
    e = np.clip(np.round(np.log2(x)), -MAX_LOG2, MAX_LOG2)
    return np.exp2(e)


def xy_balancing_factors(dx: np.ndarray, dy: np.ndarray, max_log2: int = 8) -> np.ndarray | None:
    """State scaling factors ``f_i = (Y_ii / X_ii)^(1/4)`` that equalize the diagonals ``dx``, ``dy`` of the
    Lyapunov variables X and Y of an H-inf LMI solution, clipped to [2^-max_log2, 2^max_log2] and rounded to
    powers of 2 (:func:`pow2`); used by the LTI and the LPV engines' rebalancing.

    ``dx``, ``dy``: the diagonals, (n,), or one row per grid point, (G, n), whose geometric means over the
    points are used (the LPV X(theta), Y(theta)); signs are ignored. None when there is nothing to do: a
    diagonal entry that is zero or not finite, or every factor 1.
    """
    dx, dy = np.abs(np.asarray(dx, dtype=float)), np.abs(np.asarray(dy, dtype=float))
    if not (np.all(np.isfinite(dx)) and np.all(np.isfinite(dy)) and np.all(dx > 0) and np.all(dy > 0)):
        return None
    if dx.ndim == 2:
        dx, dy = np.exp(np.mean(np.log(dx), axis=0)), np.exp(np.mean(np.log(dy), axis=0))
    lim = 2.0 ** max_log2
    f = pow2(np.clip((dy / dx) ** 0.25, 1.0 / lim, lim))
    return None if np.all(f == 1.0) else f


def balance_states(A: np.ndarray, B: np.ndarray, C: np.ndarray, *,
                   max_sweeps: int = 100) -> np.ndarray:
    """Diagonal state scaling ``t`` that balances ``[A B; C 0]``.

    With ``T = diag(t)`` and ``x = T x_s`` the balanced matrices are
    ``T^-1 A T``, ``T^-1 B``, ``C T``. For every state i the 2-norm of row i of
    ``[A B]`` and of column i of ``[A; C]`` (diagonal of A excluded) are made
    equal to within a factor 2 (Osborne's iteration; SLICOT TB01ID does the
    same with 1-norms).

    Parameters
    ----------
    A, B, C : ndarray
        State-space matrices (n x n, n x m, p x n).
    max_sweeps : int
        Iteration limit.

    Returns
    -------
    ndarray
        The n diagonal entries of T, powers of 2.
    """
    A = np.array(A, dtype=float)
    n = A.shape[0]
    B = np.array(B, dtype=float).reshape(n, -1)
    C = np.array(C, dtype=float).reshape(-1, n)
    t = np.ones(n)
    if n == 0:
        return t
    for _ in range(max_sweeps):
        changed = False
        for i in range(n):
            col = math.sqrt(float(np.sum(A[:, i] ** 2) - A[i, i] ** 2 + np.sum(C[:, i] ** 2)))
            row = math.sqrt(float(np.sum(A[i, :] ** 2) - A[i, i] ** 2 + np.sum(B[i, :] ** 2)))
            if col <= 0.0 or row <= 0.0 or not (math.isfinite(col) and math.isfinite(row)):
                continue
            f = float(pow2(math.sqrt(row / col)))
            new_log = math.log2(t[i] * f)
            if f == 1.0 or abs(new_log) > MAX_LOG2:
                continue
            # only accept the step if it reduces row+col (guarantees termination)
            if (col * f + row / f) < 0.95 * (col + row):
                A[:, i] *= f
                C[:, i] *= f
                A[i, :] /= f
                B[i, :] /= f
                t[i] *= f
                changed = True
        if not changed:
            break
    return t
