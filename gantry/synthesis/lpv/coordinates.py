"""The solver coordinates of the LPV LMIs: frequency scale w0, diagonal state scaling t, and the rebalancing
of t from a min-gamma solution (:func:`~gantry.synthesis.lpv.search.hinf_lpv`)."""

from __future__ import annotations

from typing import Mapping

import numpy as np

from gantry.synthesis.lpv.solution import LPVSolution
from gantry.synthesis.scaling import balance_states
from gantry.systems.balance import xy_balancing_factors

__all__ = ["auto_frequency_of_grid", "grid_state_scaling", "rebalance_factors"]


def auto_frequency_of_grid(S: Mapping[str, np.ndarray]) -> float:
    """Geometric mean of the smallest and largest relevant pole modulus over the grid, a power of 2.

    Poles below 1e-6 times the largest modulus (integrators, the near-integrator
    of W_z1 = S_d^-1 (4.31) at 4e-5 rad/s) are ignored: they would drag w0
    far below the band where the LMI data live.
    """
    mags = np.abs(np.concatenate([np.linalg.eigvals(A) for A in S["A"]]))
    big = float(mags.max(initial=0.0))
    if big <= 0.0 or not np.isfinite(big):
        return 1.0
    nz = mags[mags > 1e-6 * big]
    return float(np.exp2(np.round(np.log2(np.sqrt(nz.min() * big)))))


def grid_state_scaling(S: Mapping[str, np.ndarray], w0: float) -> np.ndarray:
    """Diagonal state scaling common to all grid points: balance the frequency-scaled mean plant."""
    r = np.sqrt(w0)
    A = np.mean(S["A"], axis=0) / w0
    B = np.concatenate([np.mean(S["B1"], axis=0), np.mean(S["B2"], axis=0)], axis=1) / r
    C = np.concatenate([np.mean(S["C1"], axis=0), np.mean(S["C2"], axis=0)], axis=0) / r
    return np.asarray(balance_states(A, B, C), dtype=float)


def rebalance_factors(sol: LPVSolution, points: np.ndarray) -> np.ndarray | None:
    """:func:`~gantry.systems.balance.xy_balancing_factors` of a solution's diagonals of X and Y at the design
    points (geometric means over them); None when nothing changes or a diagonal is not positive."""
    v = sol.evaluate(points)
    return xy_balancing_factors(np.diagonal(v["X"], axis1=1, axis2=2), np.diagonal(v["Y"], axis1=1, axis2=2))
