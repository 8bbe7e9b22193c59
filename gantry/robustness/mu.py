"""Structured singular value bounds (Namerikawa Section 2.3.1, (2.32)-(2.42)): one matrix, and a frequency sweep.

.. math::

    \\max_{Q \\in \\mathbf{Q}} \\rho(QM) \\le \\mu_{\\mathbf{\\Delta}}(M)
    \\le \\inf_{D \\in \\mathbf{D}} \\bar\\sigma(DMD^{-1})            \\qquad (2.42)

Upper bound
    ``method="fast"``: Osborne balancing of the block-norm matrix, then BFGS on
    :math:`\\bar\\sigma(T_L M T_R^{-1})` with the analytic gradient (scalar
    scales ``d I`` for full and 1x1 scalar blocks, a full invertible ``T`` for
    repeated scalar blocks, whose Hermitian ``D = T^* T`` is the scaling of
    (2.37)). Real blocks are treated as complex here (a valid but more
    conservative bound).

    ``method="lmi"``: the convex (D, G) bound of Fan, Tits and Doyle (1991),
    :math:`M^* D M + j(GM - M^* G) - \\beta^2 D \\preceq 0`, with G-scalings on
    the real blocks, solved by bisection on beta with cvxpy/Clarabel. It is
    exact for the convex bound and lower than the fast bound when real blocks
    are present; it is slower (about 0.3-1 s per matrix).

Lower bound
    The power iteration of Packard and Doyle (1988) for complex blocks, from
    several starts. Every lower bound returned is *validated*: a Delta in the
    structure is built and ``rho(M Delta) / sigma_max(Delta)`` is reported
    (for real blocks only real eigenvalues count), so it is always a true lower
    bound. For real blocks the iteration is run as if complex and projected to
    the vertices (sign of the real part, or all sign patterns when there are
    few real blocks); with complex blocks present, these are then rotated by a
    common phase until an eigenvalue crosses the real axis. The real lower
    bound can be loose (real mu is discontinuous in frequency, and is zero
    wherever no real eigenvalue exists).

The upper bounds are computed in :mod:`~gantry.robustness.mu_upper`, the lower
bound in :mod:`~gantry.robustness.mu_lower`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Sequence

import numpy as np

from gantry._validate import require_int_at_least, require_one_of
from gantry.errors import DimensionError
from gantry.robustness.uncertainty import BlockStructure
from gantry.robustness.mu_lower import lower_bound
from gantry.robustness.mu_upper import DScaling, upper_bound_fast, upper_bound_lmi
from gantry.systems.freqresp import freqresp

__all__ = ["MuBounds", "MuSweep", "mu_bounds", "mu_sweep", "UpperMethod"]

UpperMethod = Literal["fast", "lmi"]


@dataclass(frozen=True)
class MuBounds:
    """Bounds on mu of one constant matrix (2.42).

    Attributes
    ----------
    upper, lower : float
        Upper and lower bounds, ``lower <= mu <= upper``.
    d_scales : ndarray
        Per-block scale magnitudes |d_i| of the optimal ``T_L M T_R^{-1}`` (the
        scalar, or for a repeated block the geometric mean of the singular
        values of ``T``), normalized so the last block is 1. Used by D-K.
    delta : ndarray
        The perturbation that certifies the lower bound (``det(I - M delta) = 0``,
        ``sigma_max(delta) = 1/lower``); zeros if lower = 0.
    method : str
        Upper-bound method used.
    """

    upper: float
    lower: float
    d_scales: np.ndarray
    delta: np.ndarray
    method: str


@dataclass(frozen=True)
class MuSweep:
    """mu bounds over a frequency grid (Theorem 2.6, (2.50)).

    Attributes
    ----------
    omega : ndarray
        Frequencies [rad/s].
    upper, lower : ndarray
        Bounds at each frequency.
    d_scales : ndarray
        (len(omega), n_blocks) scale magnitudes for D-fitting.
    peak_upper, omega_peak : float
        sup over the grid of the upper bound and its frequency.
    peak_lower, omega_peak_lower : float
        sup over the grid of the lower bound and its frequency.
    margin : float
        Robust stability margin 1/peak_upper (guaranteed): every structured
        perturbation with ||Delta||_inf < margin is tolerated.
    margin_upper : float
        1/peak_lower: some perturbation of this size destabilizes (inf if 0).
    method : str
        Upper-bound method.
    """

    omega: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    d_scales: np.ndarray
    peak_upper: float
    omega_peak: float
    peak_lower: float
    omega_peak_lower: float
    margin: float
    margin_upper: float
    method: str


def mu_bounds(M: np.ndarray, structure: BlockStructure, *, method: UpperMethod = "fast",
              n_starts: int = 4, seed: int = 0, tol: float = 1e-5) -> MuBounds:
    """Upper and lower bounds of mu_Delta(M) (2.32), (2.41)-(2.42).

    Parameters
    ----------
    M : (n_z, n_w) complex array
        The matrix seen by the perturbation (w = Delta z).
    structure : BlockStructure
        The block structure (2.29).
    method : {"fast", "lmi"}
        Upper bound: D-scaling by Osborne + BFGS (real blocks as complex), or the
        convex D,G-scaling LMI (G-scalings on real blocks) by bisection.
    n_starts : int
        Random starts of the power iteration (in addition to the SVD start).
    seed : int
        Seed of the random starts (results are reproducible).
    tol : float
        Relative bisection tolerance of the LMI bound.

    Returns
    -------
    MuBounds
    """
    require_one_of("method", method, ("fast", "lmi"))
    require_int_at_least("n_starts", n_starts, 0)
    M = structure.check_matrix(M)
    rng = np.random.default_rng(seed)
    lower, delta, _ = lower_bound(M, structure, rng, n_starts, None)
    upper, x = upper_bound_fast(M, structure)
    sc = DScaling.build(structure)
    if method == "lmi":
        upper = upper_bound_lmi(M, structure, lower, upper, tol=tol)
    upper = max(upper, lower)
    return MuBounds(upper=float(upper), lower=float(lower), d_scales=sc.magnitudes(x),
                    delta=delta, method=method)


def mu_sweep(sys_or_response, structure: BlockStructure, omega: Sequence[float] | np.ndarray, *,
             method: UpperMethod = "fast", n_starts: int = 1, seed: int = 0,
             lower: bool = True, refine: int = 3) -> MuSweep:
    """mu bounds of a stable system's frequency response over ``omega`` (Theorem 2.6, (2.50)).

    Parameters
    ----------
    sys_or_response : control.StateSpace or ndarray
        The closed loop M(s) seen by Delta (inputs w, outputs z), or a
        precomputed response of shape (len(omega), n_z, n_w).
    structure : BlockStructure
        Block structure of Delta.
    omega : array
        Frequencies [rad/s], > 0 recommended (0 is allowed).
    method : {"fast", "lmi"}
        Upper-bound method at each frequency (see :func:`mu_bounds`).
    n_starts : int
        Extra random starts of the power iteration per frequency (the previous
        frequency's vectors are always used as a warm start).
    lower : bool
        Compute the lower bound (power iteration) too.
    refine : int
        Number of the highest local maxima of the upper bound refined by a bounded
        scalar search between their grid neighbours (only when a system, not a
        response array, is given). Sharp peaks of lightly damped modes are
        otherwise missed by a grid. ``peak_upper``/``omega_peak`` then come from
        the refined values; the arrays stay on the grid.

    Returns
    -------
    MuSweep
    """
    require_one_of("method", method, ("fast", "lmi"))
    w = np.atleast_1d(np.asarray(omega, dtype=float))
    if w.ndim != 1 or w.size == 0:
        raise DimensionError(f"omega must be a non-empty 1-D array; got shape {w.shape}.")
    R = sys_or_response if isinstance(sys_or_response, np.ndarray) else freqresp(sys_or_response, w)
    if R.shape[0] != w.size:
        raise DimensionError(f"Response has {R.shape[0]} frequencies, omega has {w.size}.")
    rng = np.random.default_rng(seed)
    sc = DScaling.build(structure)
    up = np.zeros(w.size)
    lo = np.zeros(w.size)
    ds = np.zeros((w.size, len(structure.blocks)))
    x_prev = None
    warm = None
    for k in range(w.size):
        M = structure.check_matrix(R[k])
        if lower:
            lo[k], _, warm = lower_bound(M, structure, rng, n_starts, warm)
        u, x_prev = upper_bound_fast(M, structure, x_prev)
        if method == "lmi":
            u = upper_bound_lmi(M, structure, lo[k], u)
        up[k] = max(u, lo[k])
        ds[k] = sc.magnitudes(x_prev)
    ku = int(np.argmax(up))
    kl = int(np.argmax(lo))
    pu, pl = float(up[ku]), float(lo[kl])
    wpk = float(w[ku])
    if refine > 0 and not isinstance(sys_or_response, np.ndarray) and w.size >= 3:
        import scipy.optimize as so_

        interior = [k for k in range(1, w.size - 1) if up[k] >= up[k - 1] and up[k] >= up[k + 1]]
        interior.sort(key=lambda k: -up[k])

        def neg_upper(x: float) -> float:
            Mx = structure.check_matrix(freqresp(sys_or_response, [x])[0])
            return -upper_bound_fast(Mx, structure)[0]

        for k in interior[:refine]:
            a, b = float(w[k - 1]), float(w[k + 1])
            r = so_.minimize_scalar(neg_upper, bounds=(a, b), method="bounded", options={"xatol": 1e-6 * b})
            if -r.fun > pu:
                pu, wpk = float(-r.fun), float(r.x)
    return MuSweep(omega=w, upper=up, lower=lo, d_scales=ds, peak_upper=pu, omega_peak=wpk,
                   peak_lower=pl, omega_peak_lower=float(w[kl]),
                   margin=(1.0 / pu if pu > 0 else np.inf), margin_upper=(1.0 / pl if pl > 0 else np.inf),
                   method=method)
