"""Discretization of continuous-time controllers (Section 3.5).

* :func:`zoh` -- zero-order hold (3.14) through the block matrix exponential

  .. math::

      \\exp\\left(\\begin{bmatrix} A & B \\\\ 0 & 0 \\end{bmatrix} T\\right)
      = \\begin{bmatrix} \\bar A & \\bar B \\\\ 0 & I \\end{bmatrix},\\qquad
      \\bar A = e^{AT},\\quad \\bar B = \\int_0^T e^{A(T-\\tau)} B\\, d\\tau,

  C and D unchanged (Van Loan's identity; exact also for singular A, e.g. the
  integrator of G_I (4.8)).
* :func:`tustin` -- trapezoidal (bilinear) rule s = (2/T)(z - 1)/(z + 1), the
  comparison method of Section 3.5 ("virtually identical results" at T = 1e-4 s):

  .. math::

      \\bar A = (I - \\tfrac{T}{2}A)^{-1}(I + \\tfrac{T}{2}A),\\;
      \\bar B = (I - \\tfrac{T}{2}A)^{-1} B T,\\;
      \\bar C = C (I - \\tfrac{T}{2}A)^{-1},\\;
      \\bar D = D + \\tfrac{T}{2} C (I - \\tfrac{T}{2}A)^{-1} B

  (the realization of :func:`scipy.signal.cont2discrete` with ``"bilinear"``).

Both take a continuous ``control.StateSpace`` and return a discrete one with
``dt = T`` and the same signal and state names.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from gantry._validate import require_positive
from gantry.errors import DimensionError, ParameterError

__all__ = ["zoh", "tustin", "discretize", "METHODS"]

#: Discretization methods accepted by :func:`discretize`.
METHODS = ("zoh", "tustin")


def _continuous(sys: control.StateSpace) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    import control  # lazily: python-control costs ~1 s to import

    if not isinstance(sys, control.StateSpace):
        raise DimensionError(f"expected a control.StateSpace; got {type(sys).__name__}.")
    if sys.dt not in (0, None):
        raise ParameterError(f"The 'sys' parameter must be a continuous-time system (dt = 0). Got dt = {sys.dt!r} instead.")
    return tuple(np.asarray(M, dtype=float) for M in (sys.A, sys.B, sys.C, sys.D))  # type: ignore[return-value]


def _named(sys: control.StateSpace, A, B, C, D, T: float, suffix: str) -> control.StateSpace:
    import control  # lazily: python-control costs ~1 s to import

    return control.ss(A, B, C, D, T, inputs=list(sys.input_labels), outputs=list(sys.output_labels),
                      states=list(sys.state_labels), name=f"{sys.name}_{suffix}")


def zoh_matrices(A: np.ndarray, B: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
    """ZOH matrices (3.14): Abar = e^{AT}, Bbar = int_0^T e^{A(T - tau)} B dtau.

    Both from one block matrix exponential expm([[A, B], [0, 0]] T).
    """
    A = np.atleast_2d(np.asarray(A, dtype=float))
    B = np.asarray(B, dtype=float).reshape(A.shape[0], -1)
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n] = A * T
    M[:n, n:] = B * T
    E = scipy.linalg.expm(M)
    return E[:n, :n], E[:n, n:]


def zoh(sys: control.StateSpace, T: float) -> control.StateSpace:
    """Zero-order-hold discretization (3.14) of an LTI system.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system (A, B, C, D) of (3.13) with constant matrices.
    T : float
        Sampling time T > 0 [s] (thesis: 1e-4 s).

    Returns
    -------
    control.StateSpace
        Discrete system xi_{k+1} = Abar xi_k + Bbar y_k, u_k = C xi_k + D y_k
        with ``dt = T`` (3.14).

    Raises
    ------
    ParameterError
        If T is not positive or sys is not continuous-time.
    """
    T = require_positive("T", T)
    A, B, C, D = _continuous(sys)
    Ad, Bd = zoh_matrices(A, B, T)
    return _named(sys, Ad, Bd, C, D, T, "zoh")


def tustin(sys: control.StateSpace, T: float) -> control.StateSpace:
    """Trapezoidal (Tustin, bilinear) discretization (Section 3.5).

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system.
    T : float
        Sampling time T > 0 [s].

    Returns
    -------
    control.StateSpace
        Discrete system with ``dt = T``; its transfer function is
        G(2/T (z - 1)/(z + 1)).

    Raises
    ------
    ParameterError
        If T is not positive, sys is not continuous-time, or I - A T/2 is singular
        (a pole of sys at s = 2/T).
    """
    T = require_positive("T", T)
    A, B, C, D = _continuous(sys)
    n = A.shape[0]
    L = np.eye(n) - 0.5 * T * A
    try:
        lu = scipy.linalg.lu_factor(L, check_finite=True)
    except (ValueError, np.linalg.LinAlgError) as exc:  # pragma: no cover - lu_factor warns, not raises
        raise ParameterError(f"Tustin discretization: I - A T/2 is singular for T = {T}.") from exc
    if n and np.linalg.cond(L) > 1e14:
        raise ParameterError(f"Tustin discretization: I - A T/2 is singular (a pole at s = 2/T) for T = {T}.")
    Ad = scipy.linalg.lu_solve(lu, np.eye(n) + 0.5 * T * A) if n else A
    Bd = scipy.linalg.lu_solve(lu, B * T) if n else B
    Cd = scipy.linalg.lu_solve(lu, C.T, trans=1).T if n else C
    Dd = D + 0.5 * (C @ Bd) if n else D
    return _named(sys, Ad, Bd, Cd, Dd, T, "tustin")


def discretize(sys: control.StateSpace, T: float, *, method: str = "zoh") -> control.StateSpace:
    """Discretize with ``method`` in :data:`METHODS` ("zoh" (3.14) or "tustin")."""
    if method not in METHODS:
        raise ParameterError(f"The 'method' parameter must be one of {list(METHODS)}. Got {method!r} instead.")
    return zoh(sys, T) if method == "zoh" else tustin(sys, T)
