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

  With a prewarping frequency omega_p (0 < omega_p < pi/T) the map is
  s = (omega_p / tan(omega_p T/2)) (z - 1)/(z + 1), i.e. the formulas above with
  T replaced by T_w = 2 tan(omega_p T/2)/omega_p (python-control's
  ``sample_system(..., prewarp_frequency=...)``): the discrete response matches
  the continuous one exactly at omega_p.

Both take a continuous ``control.StateSpace`` and return a discrete one with
``dt = T`` and the same signal and state names. :func:`discretize_matrices`
does the same on plain matrices, with any leading grid axes (the (q, 2) grid of
the GS controllers (4.23)); :class:`Discretization` is the typed record of a
method and its prewarping frequency.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from gantry._validate import require_positive
from gantry.errors import DimensionError, ParameterError

__all__ = ["zoh", "tustin", "discretize", "discretize_matrices", "Discretization", "METHODS"]

#: Discretization methods accepted by :func:`discretize`.
METHODS = ("zoh", "tustin")


def _warped_T(T: float, prewarp: float | None) -> float:
    """T_w = 2 tan(omega_p T/2)/omega_p of the prewarped bilinear map (T itself without prewarping)."""
    if prewarp is None:
        return T
    w = require_positive("prewarp", prewarp)
    if not w * T < math.pi:
        raise ParameterError(f"The 'prewarp' parameter must lie below the Nyquist frequency pi/T = {math.pi / T:.6g} "
                             f"rad/s for T = {T:g} s. Got {w!r} instead.")
    return 2.0 * math.tan(0.5 * w * T) / w


@dataclass(frozen=True)
class Discretization:
    """How a continuous block is discretized at the sampling time T (Section 3.5).

    Attributes
    ----------
    method : {"zoh", "tustin"}
        Zero-order hold (3.14) or the trapezoidal rule.
    prewarp : float or None
        Prewarping frequency omega_p [rad/s] of the trapezoidal rule (None: none);
        only with ``method="tustin"``.
    """

    method: str = "zoh"
    prewarp: float | None = None

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ParameterError(f"The 'method' parameter must be one of {list(METHODS)}. Got {self.method!r} instead.")
        if self.prewarp is not None:
            if self.method != "tustin":
                raise ParameterError(f"The 'prewarp' parameter is only used by the 'tustin' method. Got "
                                     f"{self.prewarp!r} with method {self.method!r}.")
            object.__setattr__(self, "prewarp", require_positive("prewarp", self.prewarp))

    @property
    def label(self) -> str:
        """``"zoh"``, ``"tustin"`` or ``"tustin_prewarp"``."""
        return "tustin_prewarp" if self.prewarp is not None else self.method

    def matrices(self, A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray,
                 T: float) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(A, B, C, D) discretized at T (see :func:`discretize_matrices`)."""
        return discretize_matrices(A, B, C, D, T, method=self.method, prewarp=self.prewarp)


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


def tustin_matrices(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, T: float, *,
                    prewarp: float | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Trapezoidal (bilinear) matrices (module docstring); with ``prewarp``, T -> T_w = 2 tan(omega_p T/2)/omega_p.

    Raises
    ------
    ParameterError
        If I - A T_w/2 is singular (a pole at s = 2/T_w), or ``prewarp`` is not below pi/T.
    """
    T = require_positive("T", T)
    Tw = _warped_T(T, prewarp)
    A = np.atleast_2d(np.asarray(A, dtype=float))
    n = A.shape[0]
    B = np.asarray(B, dtype=float).reshape(n, -1)
    C = np.asarray(C, dtype=float).reshape(-1, n)
    D = np.asarray(D, dtype=float).reshape(C.shape[0], B.shape[1])
    L = np.eye(n) - 0.5 * Tw * A
    try:
        lu = scipy.linalg.lu_factor(L, check_finite=True)
    except (ValueError, np.linalg.LinAlgError) as exc:  # pragma: no cover - lu_factor warns, not raises
        raise ParameterError(f"Tustin discretization: I - A T/2 is singular for T = {T}.") from exc
    if n and np.linalg.cond(L) > 1e14:
        raise ParameterError(f"Tustin discretization: I - A T/2 is singular (a pole at s = 2/T) for T = {T}.")
    Ad = scipy.linalg.lu_solve(lu, np.eye(n) + 0.5 * Tw * A) if n else A
    Bd = scipy.linalg.lu_solve(lu, B * Tw) if n else B
    Cd = scipy.linalg.lu_solve(lu, C.T, trans=1).T if n else C
    Dd = D + 0.5 * (C @ Bd) if n else D
    return Ad, Bd, Cd, Dd


def tustin(sys: control.StateSpace, T: float, *, prewarp: float | None = None) -> control.StateSpace:
    """Trapezoidal (Tustin, bilinear) discretization (Section 3.5), optionally prewarped.

    Parameters
    ----------
    sys : control.StateSpace
        Continuous-time system.
    T : float
        Sampling time T > 0 [s].
    prewarp : float, optional, keyword-only
        Prewarping frequency omega_p [rad/s], 0 < omega_p < pi/T: the discrete
        frequency response equals the continuous one at omega_p.

    Returns
    -------
    control.StateSpace
        Discrete system with ``dt = T``; its transfer function is
        G(2/T (z - 1)/(z + 1)), or G(omega_p/tan(omega_p T/2) (z - 1)/(z + 1)).

    Raises
    ------
    ParameterError
        If T is not positive, sys is not continuous-time, I - A T/2 is singular
        (a pole of sys at s = 2/T), or ``prewarp`` is not in (0, pi/T).
    """
    T = require_positive("T", T)
    A, B, C, D = _continuous(sys)
    Ad, Bd, Cd, Dd = tustin_matrices(A, B, C, D, T, prewarp=prewarp)
    return _named(sys, Ad, Bd, Cd, Dd, T, "tustin")


def discretize_matrices(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, T: float, *,
                        method: str = "zoh", prewarp: float | None = None
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Discretize continuous (A, B, C, D) at T: ZOH (3.14) or (prewarped) Tustin.

    The matrices may carry leading grid axes, e.g. the (q, 2, ...) arrays of the
    2q GS controllers (4.23): ``A`` (..., n, n), ``B`` (..., n, m), ``C``
    (..., p, n), ``D`` (..., p, m); each grid point is discretized on its own.

    Parameters
    ----------
    A, B, C, D : ndarray
        Continuous matrices.
    T : float
        Sampling time [s].
    method : {"zoh", "tustin"}, keyword-only
    prewarp : float, optional, keyword-only
        Prewarping frequency of the Tustin method [rad/s].

    Returns
    -------
    (Ad, Bd, Cd, Dd) : tuple of ndarray
        Same shapes as the inputs.
    """
    rule = Discretization(method, prewarp)
    A, B, C, D = (np.asarray(M, dtype=float) for M in (A, B, C, D))
    if A.ndim < 2 or A.shape[-1] != A.shape[-2]:
        raise DimensionError(f"discretize_matrices: A must end in a square (n, n) block; got shape {A.shape}.")
    grid = A.shape[:-2]
    if B.shape[:-2] != grid or C.shape[:-2] != grid or D.shape[:-2] != grid:
        raise DimensionError(f"discretize_matrices: A, B, C, D must share the grid axes {grid}; got "
                             f"{A.shape}, {B.shape}, {C.shape}, {D.shape}.")
    out = [np.empty_like(M) for M in (A, B, C, D)]
    for idx in np.ndindex(*grid):
        if rule.method == "zoh":
            Ad, Bd = zoh_matrices(A[idx], B[idx], T)
            mats = (Ad, Bd, C[idx], D[idx])
        else:
            mats = tustin_matrices(A[idx], B[idx], C[idx], D[idx], T, prewarp=rule.prewarp)
        for o, M in zip(out, mats):
            o[idx] = M
    return tuple(out)  # type: ignore[return-value]


def discretize(sys: control.StateSpace, T: float, *, method: str = "zoh",
               prewarp: float | None = None) -> control.StateSpace:
    """Discretize with ``method`` in :data:`METHODS` ("zoh" (3.14) or "tustin", optionally prewarped)."""
    rule = Discretization(method, prewarp)
    return zoh(sys, T) if rule.method == "zoh" else tustin(sys, T, prewarp=rule.prewarp)
