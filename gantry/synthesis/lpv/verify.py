"""Dense-grid verification of a solution of (4.15) (Section 4.2.1): batched, independent of the solver."""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from gantry.synthesis.lpv.lmis import batched_eye, coupling, lmi_blocks, sym
from gantry.synthesis.lpv.solution import LPVSolution, scale_stack
from gantry.synthesis.lpv.solve import region_check
from gantry.systems.grid import Gridded
from gantry.synthesis.pole_region import PoleRegion

__all__ = ["LMIVerification", "verify_lpv"]

_PLANT_KEYS = ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21")


@dataclass(frozen=True)
class LMIVerification:
    """Dense-grid check of (4.15) at a given solution.

    Attributes
    ----------
    points : (G, n_parameters) array
        theta values checked.
    rates : (V, n_parameters) array
        Rate vertices checked (physical units of the checked plant).
    gamma : float
        The bound checked.
    lmi_max_eig : (G, V) array
        Largest eigenvalue of the LMI of (4.15) (solver coordinates); must be < 0.
    coupling_min_eig : (G,) array
        Smallest eigenvalue of [X I; I Y]; must be > 0.
    region_max_eig : (G,) array or None
        Largest eigenvalue of the pole-region LMIs (theta_dot = 0); must be < 0.
    passed : bool
    worst_lmi, worst_coupling : float
    worst_region : float or None
    elapsed : float
        Seconds for assembling and the batched eigenvalue computations.
    """

    points: np.ndarray
    rates: np.ndarray
    gamma: float
    lmi_max_eig: np.ndarray
    coupling_min_eig: np.ndarray
    region_max_eig: np.ndarray | None
    passed: bool
    worst_lmi: float
    worst_coupling: float
    worst_region: float | None
    elapsed: float

    def scores(self) -> np.ndarray:
        """Per point the worst violation (>= 0 fails): max of the LMI, -coupling and region eigenvalues."""
        s = np.maximum(self.lmi_max_eig.max(axis=1), -self.coupling_min_eig)
        return s if self.region_max_eig is None else np.maximum(s, self.region_max_eig)

    def worst_points(self, k: int, *, separation: float = 0.0) -> np.ndarray:
        """Up to k violating points, worst first, at least ``separation`` apart (max-norm)."""
        score = self.scores()
        chosen: list[int] = []
        for i in np.argsort(-score):
            if score[i] < 0 or len(chosen) >= k:
                break
            if all(np.max(np.abs(self.points[i] - self.points[j])) > separation for j in chosen):
                chosen.append(int(i))
        return self.points[chosen]

    def to_record(self) -> dict:
        """JSON-able summary."""
        return {"passed": self.passed, "gamma": self.gamma, "points": int(self.points.shape[0]),
                "rate_vertices": int(self.rates.shape[0]), "max_lmi_eig": self.worst_lmi,
                "min_coupling_eig": self.worst_coupling, "max_region_eig": self.worst_region,
                "seconds": self.elapsed}


def verify_lpv(solution: LPVSolution, plant: Gridded, *, gamma: float | None = None,
               region: PoleRegion | None = None) -> LMIVerification:
    """Insert a solution into (4.15) on every point of ``plant``'s grid (batched ``eigvalsh``).

    Parameters
    ----------
    solution : LPVSolution
    plant : Gridded of GeneralizedPlant
        The verification grid (e.g. x_H in 0.2:0.001:0.6) with its rate bounds,
        in the coordinates of the design (same transform as the design plant).
    gamma : float, optional
        Bound to check (default ``solution.gamma``).
    region : PoleRegion, optional
        Pole region in solver time units (already scaled), checked at theta_dot = 0.

    Returns
    -------
    LMIVerification
        Passed iff every LMI eigenvalue < 0, every coupling eigenvalue > 0 and
        (with a region) every region eigenvalue < 0. When A_hat was eliminated,
        (4.15) is checked with the A_hat of :func:`ahat_from_projection`, i.e.
        the full LMI the controller construction relies on.
    """
    t0 = time.perf_counter()
    g = solution.gamma if gamma is None else float(gamma)
    Ps = scale_stack(plant.stacked(), solution.w0, solution.t)
    pts, rates = plant.points, plant.rate_vertices
    G, V = pts.shape[0], rates.shape[0]
    Pg = {k: np.repeat(Ps[k], V, axis=0) for k in _PLANT_KEYS}
    v = solution.evaluate(np.repeat(pts, V, axis=0), np.tile(rates / solution.w0, (G, 1)), plant=Pg, gamma=g)
    lmi = np.linalg.eigvalsh(sym(lmi_blocks(v, Pg, g, eye=batched_eye(G * V))))[:, -1].reshape(G, V)
    v0 = solution.evaluate(pts)
    cpl = np.linalg.eigvalsh(sym(coupling(v0["X"], v0["Y"], eye=batched_eye(G))))[:, 0]
    reg = region_check(region, solution, Ps, pts) if region is not None else None
    worst_l, worst_c = float(lmi.max()), float(cpl.min())
    worst_r = None if reg is None else float(reg.max())
    passed = bool(worst_l < 0 and worst_c > 0 and (worst_r is None or worst_r < 0))
    return LMIVerification(points=pts, rates=rates, gamma=g, lmi_max_eig=lmi, coupling_min_eig=cpl,
                           region_max_eig=reg, passed=passed, worst_lmi=worst_l, worst_coupling=worst_c,
                           worst_region=worst_r, elapsed=time.perf_counter() - t0)
