"""Frequency response G(j omega) = C (j omega I - A)^-1 B + D of a state-space system, written once.

The states are first balanced (:func:`~gantry.systems.balance.balance_states`,
a diagonal similarity in powers of 2, which leaves G unchanged) and A is
reduced to Hessenberg form once, so each frequency costs one O(n^2)
Hessenberg solve. ``control.StateSpace.__call__`` was seen to be inaccurate for
the badly scaled generalized plants of the thesis (docs/lti_design.md).
"""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np
import scipy.linalg

from gantry.systems.balance import balance_states
from gantry.systems.lft import abcd

__all__ = ["freqresp"]


def freqresp(sys: Any, omega: Sequence[float] | np.ndarray) -> np.ndarray:
    """Frequency response G(j omega), shape (len(omega), p, m).

    Parameters
    ----------
    sys : control.StateSpace or (A, B, C, D)
        Continuous-time system (a static gain is allowed).
    omega : array_like
        Frequencies [rad/s].
    """
    A, B, C, D = abcd(sys)
    w = np.atleast_1d(np.asarray(omega, dtype=float)).reshape(-1)
    n = A.shape[0]
    if n == 0:
        return np.broadcast_to(D.astype(complex), (w.size,) + D.shape).copy()
    t = balance_states(A, B, C)
    As, Bs, Cs = A * t[None, :] / t[:, None], B / t[:, None], C * t[None, :]
    H, Q = scipy.linalg.hessenberg(As, calc_q=True)
    Bq, Cq = Q.T @ Bs, Cs @ Q
    eye = np.eye(n)
    out = np.empty((w.size,) + D.shape, dtype=complex)
    for k, wk in enumerate(w):
        out[k] = Cq @ np.linalg.solve(1j * wk * eye - H, Bq) + D
    return out
