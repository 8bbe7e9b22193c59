"""The frozen lower bound of the GS designs: frozen-parameter Riccati optima over the design grid (docs/gs_design.md,
section 3). No LPV controller beats a frozen point ((4.15) at theta_dot = 0 is the frozen bounded-real LMI)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from gantry.designs.gs.plants import DESIGN_GRID, GSWeights, _blocks, _build, design_scaling
from gantry.params import PROTOTYPE, GantryParameters
from gantry.systems.plant import GeneralizedPlant

__all__ = ["FrozenBound", "frozen_lower_bound", "lower_bound_failure", "EPS_GAP_MAX", "LOWER_BOUND_TOL"]


#: Largest last-decade relative change of the regularized frozen optima for them to count as a lower bound.
EPS_GAP_MAX = 0.1
#: Measurement-noise regularization of a rank-deficient D21 per unit of the z2 regularization (m per N):
#: eps = 1e-8 .. 1e-10 N gives 1e-4 .. 1e-6 m, against W_d2 = 0.1 .. 0.5 m of the designs.
_EPS_Y_PER_EPS_U = 1e4


def _regularized(P: GeneralizedPlant, eps: float) -> GeneralizedPlant:
    """P with z2 = eps u and, where D21 lacks row rank, an extra noise (1e4 eps) on every measurement."""
    nz, nu, nw, ny = P.nz, P.nu, P.nw, P.ny
    C1 = np.vstack([P.C1, np.zeros((nu, P.n))])
    D11 = np.vstack([P.D11, np.zeros((nu, nw))])
    D12 = np.vstack([P.D12, eps * np.eye(nu)])
    z_names = tuple(P.z_names) + tuple(f"z_eps{i + 1}" for i in range(nu))
    B1, D21, w_names = P.B1, P.D21, tuple(P.w_names)
    if np.linalg.matrix_rank(P.D21) < ny:
        B1 = np.hstack([P.B1, np.zeros((P.n, ny))])
        D21 = np.hstack([P.D21, _EPS_Y_PER_EPS_U * eps * np.eye(ny)])
        D11 = np.hstack([D11, np.zeros((nz + nu, ny))])
        w_names = w_names + tuple(f"w_eps{i + 1}" for i in range(ny))
    return GeneralizedPlant.from_matrices(P.A, B1, P.B2, C1, P.C2, D11, D12, D21, P.D22, w=w_names, u=P.u_names,
                                          z=z_names, y=P.y_names, states=P.state_names, name=P.name)


def frozen_lower_bound(weights: GSWeights, *, x_H: Sequence[float] = DESIGN_GRID,
                       params: GantryParameters = PROTOTYPE, eps: Sequence[float] = (1e-8, 1e-9, 1e-10),
                       rtol: float = 2e-3) -> FrozenBound:
    """Frozen-parameter H-inf optima over ``x_H`` (:class:`FrozenBound`), eps in N of u_K (z2 = eps u_K)."""
    from gantry.synthesis.options import SynthesisOptions
    from gantry.synthesis.riccati import hinf_riccati

    xs = np.asarray(x_H, dtype=float)
    b = _blocks(weights, params, weights.design_modes, "ideal")
    sc = design_scaling(weights, params)
    opts = SynthesisOptions(scale=False)
    P0 = _build(b, float(xs[0]))
    regular = P0.is_regular()
    eps_list = (0.0,) if regular else tuple(float(e) for e in eps)
    table = np.full((xs.size, len(eps_list)), np.nan)
    for i, x in enumerate(xs):
        P = _build(b, float(x))
        prev = None
        for j, e in enumerate(eps_list):
            Pe = P if e == 0.0 else _regularized(P, e)
            # the optimum decreases with eps: the previous eps's optimum is achievable (warm bracket)
            hi = None if prev is None else prev * (1.0 + 2.0 * rtol)
            try:
                table[i, j] = hinf_riccati(sc.apply(Pe), options=opts, rtol=rtol, gamma_high=hi,
                                           gamma_low=None if hi is None else 0.7 * prev).gamma_opt
            except Exception:  # noqa: BLE001 - a failed Riccati point is reported as nan
                try:
                    table[i, j] = hinf_riccati(sc.apply(Pe), options=opts, rtol=rtol).gamma_opt
                except Exception:  # noqa: BLE001
                    table[i, j] = np.nan
            prev = table[i, j] if np.isfinite(table[i, j]) else prev
    with np.errstate(all="ignore"):
        gamma = np.array([np.nanmin(row) if np.any(np.isfinite(row)) else np.nan for row in table])
    gap = 0.0
    if table.shape[1] >= 2:
        last, prev = table[:, -1], table[:, -2]
        ok = np.isfinite(last) & np.isfinite(prev)
        gap = float(np.max(np.maximum(prev[ok] - last[ok], 0.0) / prev[ok])) if np.any(ok) else math.nan
    return FrozenBound(x_H=xs, gamma=gamma, eps=eps_list, table=table, eps_gap=gap, regularized=not regular)



#: A certified gamma more than this fraction below the frozen lower bound is a bug (the bound is an
#: eps -> 0 estimate from above; twice its last-decade change is added, :class:`FrozenBound`).
LOWER_BOUND_TOL = 0.02


def lower_bound_failure(gamma: float, bound: FrozenBound | None) -> str | None:
    """The failure message if a certified LPV ``gamma`` lies below the frozen lower bound, else None.

    No LPV controller can beat a frozen point ((4.15) at theta_dot = 0 is the frozen bounded-real LMI), so
    this is a bug in the synthesis or the bound, never a result.
    """
    if bound is None or bound.lower_bound is None:
        return None
    tol = LOWER_BOUND_TOL + 2.0 * max(bound.eps_gap if np.isfinite(bound.eps_gap) else 0.0, 0.0)
    if gamma < bound.lower_bound * (1.0 - tol):
        return (f"certified gamma {gamma:.4g} is below the frozen lower bound {bound.lower_bound:.4g} "
                f"(tolerance {tol:.1%}): a bug, no LPV controller can beat a frozen point")
    return None


@dataclass(frozen=True)
class FrozenBound:
    """Frozen-parameter H-inf optima over the design grid: a lower bound on any LPV gamma.

    An LPV solution of (4.15) satisfies, at theta_dot = 0, the bounded-real
    LMI of every frozen plant of the grid, so its gamma cannot be below the
    largest frozen optimum. The frozen optima are computed by the
    Glover-Doyle Riccati synthesis (:func:`~gantry.synthesis.riccati.hinf_riccati`,
    bisection to 0.2 %), which needs a regular problem; for the singular GS
    problems (D12 = 0, and D21 rank deficient with one shared d2) z2 = eps u_K
    and an extra measurement noise 1e4 eps d_extra are added. Both only enlarge the
    closed-loop operator, so the optimum decreases to the singular one as
    eps -> 0; ``gamma`` is the smallest value over ``eps`` (an estimate of the
    eps -> 0 limit from above; the change over the last decade of eps is in
    ``eps_gap``).

    Attributes
    ----------
    x_H : (K,) array
    gamma : (K,) array
    eps : tuple of float
    table : (K, len(eps)) array
        Optimum per point and eps (nan: Riccati failed).
    eps_gap : float
        Largest relative decrease of the optimum between the last two eps.
    regularized : bool
        False if the design problem was regular (one value per point, eps unused).
    """

    x_H: np.ndarray
    gamma: np.ndarray
    eps: tuple[float, ...]
    table: np.ndarray
    eps_gap: float
    regularized: bool

    @property
    def converged(self) -> bool:
        """True if the eps -> 0 estimate has settled (last-decade change <= :data:`EPS_GAP_MAX`)."""
        return bool(np.isfinite(self.eps_gap) and self.eps_gap <= EPS_GAP_MAX)

    @property
    def lower_bound(self) -> float | None:
        """The largest frozen optimum over the grid; None if the Riccati synthesis failed everywhere or the
        regularized optima did not settle (GS3 with one shared d2: the extra noise is amplified by the 1e7 DC
        gain of W_z1 (4.31), so the optima fall by 30 % per decade of eps)."""
        g = self.gamma[np.isfinite(self.gamma)]
        return float(np.max(g)) if g.size and self.converged else None

    def to_record(self) -> dict[str, Any]:
        """JSON-able summary."""
        return {"lower_bound": self.lower_bound, "converged": self.converged, "x_H": self.x_H.tolist(),
                "gamma": self.gamma.tolist(), "eps": list(self.eps), "eps_gap": self.eps_gap,
                "regularized": self.regularized,
                "method": "Glover-Doyle Riccati (SB10FD), bisection rtol 2e-3, per design-grid point"}
