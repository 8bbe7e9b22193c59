"""Velocity estimation from sampled positions (Section 3.4, (3.7)-(3.12)).

A polynomial of order p is fitted through the current and the p preceding
position samples (3.8); its derivative at the current instant (3.10) is a
p-th order FIR filter. p = 1 is Backward Euler (3.11), used by the prototype's
signal processing electronics for the joint velocity; p = 2 is (3.12), used in
the thesis for the head velocity that schedules the GS controllers.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from gantry._validate import require_int_at_least, require_positive
from gantry.errors import DimensionError


def fir_differentiator_coefficients(p: int, T: float) -> np.ndarray:
    """FIR coefficients h with v(kT) ~ sum_m h[m] x((k-m)T), from (3.8)-(3.10).

    Parameters
    ----------
    p : int
        Polynomial order (3.7), p >= 1.
    T : float
        Sampling time [s].

    Returns
    -------
    ndarray, shape (p+1,)
        ``h[m]`` multiplies the sample m steps in the past. p = 1 gives
        ``[1, -1]/T`` (3.11); p = 2 gives ``[3, -4, 1]/(2T)`` (3.12).

    Notes
    -----
    The fit is exact for polynomials of order <= p, so the estimate is exact
    for positions that are polynomials of that order. The coefficients are
    computed in the local time tau = t - kT (no large powers of kT), which is
    algebraically identical to (3.8)-(3.10).
    """
    p = require_int_at_least("p", p, 1)
    T = require_positive("T", T)
    tau = -np.arange(p + 1, dtype=float)  # sample times (k-m)T - kT in units of T
    V = np.vander(tau, p + 1, increasing=True)  # rows: [1, tau, tau^2, ...]
    # v(0) = c_1 = e_1^T V^{-1} x  (3.10 at tau = 0)
    h = np.linalg.solve(V.T, np.eye(p + 1)[1])
    return h / T


@dataclass
class FIRVelocityEstimator:
    """Stateful FIR velocity estimator (3.10); p = 2 is (3.12).

    Call :meth:`reset` with the initial position (the p pre-defined initial
    values x_H(-pT) ... x_H(-T) of Section 3.4 are set equal to it, i.e. the
    head is at rest), then :meth:`update` once per sample.
    """

    T: float
    p: int = 2
    _h: np.ndarray = field(init=False, repr=False)
    _buf: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        self._h = fir_differentiator_coefficients(self.p, self.T)
        self._buf = np.zeros(self.p + 1)

    def reset(self, x0: float) -> None:
        """Fill the history with ``x0`` (system at rest)."""
        self._buf[:] = x0

    def update(self, x: float) -> float:
        """Push the new sample x(kT) and return the velocity estimate v(kT)."""
        self._buf[1:] = self._buf[:-1].copy()
        self._buf[0] = x
        return float(self._h @ self._buf)


def estimate_velocity(x: np.ndarray, T: float, *, p: int = 2) -> np.ndarray:
    """Apply the FIR estimator (3.10) to a whole sampled trace.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Position samples x(kT), k = 0..n-1.
    T : float
        Sampling time [s].
    p : int, keyword-only
        Filter order; 2 is (3.12), 1 is Backward Euler (3.11).

    Returns
    -------
    ndarray, shape (n,)
        Velocity estimates; the p samples before k = 0 are taken equal to x[0].
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1:
        raise DimensionError(f"estimate_velocity: x must be 1-D; got shape {x.shape}.")
    h = fir_differentiator_coefficients(p, T)
    padded = np.concatenate([np.full(p, x[0] if x.size else 0.0), x])
    return np.convolve(padded, h, mode="valid")


def backward_euler_velocity(x: np.ndarray, T: float) -> np.ndarray:
    """Backward Euler velocity (3.11): v(kT) = (x(kT) - x((k-1)T))/T."""
    return estimate_velocity(x, T, p=1)
