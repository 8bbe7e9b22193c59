"""Options of the LTI H-infinity synthesis (one typed, validated record).

The fields and their meaning are documented in ``docs/synthesis.md``. The
record is frozen; use :func:`dataclasses.replace` to derive a variant::

    opts = dataclasses.replace(SynthesisOptions(), backoff=0.05)
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

from gantry._validate import require_nonnegative, require_one_of, require_positive
from gantry.errors import ParameterError
from gantry.synthesis.pole_region import PoleRegion

#: Conic solvers the LMI engine accepts (cvxpy names).
SOLVERS = ("CLARABEL", "SCS", "MOSEK", "CVXOPT")


@dataclass(frozen=True, kw_only=True)
class SynthesisOptions:
    """Options of :func:`gantry.synthesis.lmi.hinf_lmi` and :func:`~gantry.synthesis.riccati.hinf_riccati`.

    Parameters
    ----------
    solver : str
        cvxpy solver name for the LMIs (default ``"CLARABEL"``).
    variable_bound : float or None
        Feasibility radius R: the constraints ``X <= R I`` and ``Y <= R I``
        (i.e. ``||X||_2, ||Y||_2 <= R`` as X, Y > 0) on the LMI variables of
        (4.15), in the state coordinates selected by ``bound_frame``, like the
        feasibility radius of MATLAB's LMI Lab. ``None`` = unbounded.
    bound_frame : {"balanced", "original"}
        State coordinates in which ``variable_bound`` applies. ``"balanced"``
        (default): the realization balanced by
        :func:`gantry.synthesis.scaling.compute_scaling` with ``gamma0 = 1``
        (a deterministic function of the plant, invariant, up to powers of 2,
        under a change of the units of the states). ``"original"``: the
        coordinates of the plant as given (depends on the units chosen for
        the states; numerically harder when these are badly scaled). With
        ``scale=False`` the bound always applies in the original coordinates.
    backoff : float
        Relative back-off delta >= 0: the controller is reconstructed from a
        second solve at ``gamma = (1 + delta) * gamma_opt`` that minimizes the
        condition number of ``[X I; I Y]``. ``0`` reconstructs from the first
        solve directly (not recommended).
    scale : bool
        Apply the scaling pipeline of :mod:`gantry.synthesis.scaling`
        (frequency, u/y and diagonal state scaling) before solving.
    d12_floor : float
        Smallest norm allowed for a nonzero column of D12 (row of D21) after
        the u/y normalization of the scaling pipeline (nearly singular
        problems such as W_z2 = 1e-10); see
        :func:`gantry.synthesis.scaling.compute_scaling`. 0 disables.
    rebalance_iter : int
        Extra solves of the gamma minimization after re-scaling the states so
        that diag(X) = diag(Y) (stops when gamma improves by less than 0.1 %).
        Helps singular problems get closer to their infimum.
    frequency_scale : float or None
        The frequency w0 of the scaling ``s -> w0 s``; ``None`` = automatic
        (geometric mean of the smallest and largest pole moduli).
    gamma_max : float
        Upper bound imposed on gamma in the first solve; infeasible beyond.
    strict_margin : float
        The strict LMIs ``L < 0`` are imposed as ``L <= -strict_margin * I``
        in the scaled coordinates (where the data are of order one).
    verify_tol : float
        A controller passes verification if its closed-loop H-inf norm
        (Hamiltonian bisection) is ``<= (1 + verify_tol) * gamma``.
    max_cond : float
        Largest accepted condition number of the controller reconstruction
        (of ``I - XY`` for the LMI method); larger raises VerificationError.
    solver_eps : float
        Relative and absolute accuracy requested from the conic solver.
    solver_max_iter : int
        Iteration limit of the conic solver.
    verbose : bool
        Pass ``verbose`` to the solver.
    pole_region : PoleRegion or None
        LMI pole region (Chilali-Gahinet, :mod:`gantry.synthesis.pole_region`)
        for the closed-loop poles, imposed with the X, Y of (4.15), in rad/s
        of the plant given to :func:`~gantry.synthesis.lmi.hinf_lmi` (LMI
        method only); the verification then also requires every closed-loop
        pole inside the region.
    """

    solver: str = "CLARABEL"
    variable_bound: float | None = 1e8
    bound_frame: str = "balanced"
    backoff: float = 0.01
    scale: bool = True
    d12_floor: float = 1e-3
    rebalance_iter: int = 4
    frequency_scale: float | None = None
    gamma_max: float = 1e6
    strict_margin: float = 1e-8
    verify_tol: float = 0.02
    max_cond: float = 1e12
    solver_eps: float = 1e-7
    solver_max_iter: int = 500
    verbose: bool = False
    pole_region: PoleRegion | None = None

    def __post_init__(self) -> None:
        require_one_of("solver", self.solver, SOLVERS)
        if self.pole_region is not None and not isinstance(self.pole_region, PoleRegion):
            raise ParameterError(f"The 'pole_region' parameter must be a PoleRegion. Got {self.pole_region!r} instead.")
        if self.variable_bound is not None:
            require_positive("variable_bound", self.variable_bound)
        require_one_of("bound_frame", self.bound_frame, ("balanced", "original"))
        require_nonnegative("backoff", self.backoff)
        if self.backoff > 1.0:
            raise ParameterError(f"The 'backoff' parameter must lie in [0, 1]. Got {self.backoff!r} instead.")
        if not isinstance(self.scale, bool):
            raise ParameterError(f"The 'scale' parameter must be a bool. Got {self.scale!r} instead.")
        if self.frequency_scale is not None:
            require_positive("frequency_scale", self.frequency_scale)
        require_positive("gamma_max", self.gamma_max)
        require_nonnegative("strict_margin", self.strict_margin)
        require_nonnegative("verify_tol", self.verify_tol)
        require_positive("max_cond", self.max_cond)
        require_positive("solver_eps", self.solver_eps)
        require_nonnegative("d12_floor", self.d12_floor)
        if isinstance(self.rebalance_iter, bool) or not isinstance(self.rebalance_iter, int) \
                or self.rebalance_iter < 0:
            raise ParameterError(
                f"The 'rebalance_iter' parameter must be an integer >= 0. Got {self.rebalance_iter!r} instead.")
        if isinstance(self.solver_max_iter, bool) or not isinstance(self.solver_max_iter, int) \
                or self.solver_max_iter < 1:
            raise ParameterError(
                f"The 'solver_max_iter' parameter must be an integer >= 1. Got {self.solver_max_iter!r} instead.")

    def to_record(self) -> dict[str, Any]:
        """JSON-able dict of the options (``None`` stays ``None``)."""
        rec = asdict(self)
        rec["pole_region"] = None if self.pole_region is None else self.pole_region.to_record()
        for k, v in rec.items():
            if isinstance(v, float) and not math.isfinite(v):
                rec[k] = str(v)
        return rec
