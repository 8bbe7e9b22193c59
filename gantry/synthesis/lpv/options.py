"""Options of the gain-scheduled synthesis :func:`~gantry.synthesis.lpv.hinf_lpv` (one typed record)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from gantry._validate import require_int_at_least, require_nonnegative, require_one_of, require_positive
from gantry.errors import ParameterError
from gantry.synthesis.basis import Basis
from gantry.synthesis.pole_region import PoleRegion

__all__ = ["LPVSynthesisOptions", "GAMMA_SEARCHES", "AHAT_MODES"]

#: Gamma searches of :func:`hinf_lpv` (docs/gs_design.md, section 2).
GAMMA_SEARCHES = ("bisection", "backoff")
#: The objective of a fixed-gamma solve: the bounds r of X <= r_X I, Y <= r_Y I, or none (feasibility).
FIXED_OBJECTIVES = ("bound", "none")
#: How A_hat(theta) of (4.16) is represented.
AHAT_MODES = ("eliminated", "basis")
#: Conic solvers of the LPV engine (it assembles their data itself, :mod:`gantry.synthesis.conic`).
LPV_SOLVERS = ("CVXOPT", "CLARABEL")
#: The named polynomial bases and their degree.
BASIS_DEGREES = {"constant": 0, "affine": 1, "quadratic": 2, "cubic": 3}


@dataclass(frozen=True, kw_only=True)
class LPVSynthesisOptions:
    """Options of :func:`~gantry.synthesis.lpv.hinf_lpv` (Theorem 4.3 on a grid).

    Parameters
    ----------
    basis : {"affine", "quadratic", "cubic", "constant"} or Basis
        Basis of X, Y, B_hat, C_hat (and D_hat, and A_hat with ``ahat="basis"``):
        polynomials in the normalized parameter. Thesis: affine (4.29).
    x_constant, y_constant : bool
        X (resp. Y) parameter-independent: with the matching factorization
        (N = I resp. M = I) the controller does not depend on theta_dot
        (Section 4.2.1).
    dhat_free : bool
        False (thesis): D_hat = 0, hence D_K = 0 (4.21).
    ahat : {"eliminated", "basis"}
        "eliminated" (default): A_hat enters (4.15) only in the (2,1) block, so
        by the projection lemma (4.15) holds for some A_hat(theta) iff the two
        smaller LMIs of :func:`~gantry.synthesis.lpv.lmis.eliminated_blocks`
        hold; A_hat(theta) is then computed pointwise by the explicit formula
        of :func:`~gantry.synthesis.lpv.lmis.ahat_from_projection` (a smooth
        function of theta, no rate dependence). This is the full
        parameter-dependent A_hat(theta) of Theorem 4.3, of which the thesis's
        basis expansion (4.29) is a special case, so gamma can only be lower.
        "basis": A_hat(theta) in the basis, as the thesis (needed with a
        ``pole_region``, whose LMIs contain A_hat).
    variable_bound : float or None
        R of X(theta_i) <= R I, Y(theta_i) <= R I at every design point, in the
        coordinates the LMIs are solved in; None = unbounded.
    feasibility_radius : float or None
        LMI Lab's feasibility radius: the Euclidean norm of the vector of all
        decision variables (every basis coefficient of X, Y, B_hat, C_hat,
        D_hat, and A_hat with ``ahat="basis"``) <= this value, in solver
        coordinates; None = not imposed.
    pole_region : PoleRegion or None
        LMI pole region (Chilali-Gahinet) for the frozen closed loop
        (theta_dot = 0) at every design point, with the X(theta), Y(theta) of
        (4.15) (:mod:`gantry.synthesis.pole_region`), in rad/s of the plant
        given to :func:`hinf_lpv` (before ``coordinates``). Needs ``ahat="basis"``.
    gamma_search : {"bisection", "backoff"}
        "bisection" (default): bracket gamma between a lower bound (the
        caller's ``lower_bound``, e.g. the frozen Riccati optimum, and every
        gamma found infeasible) and the best certified gamma (the min-gamma
        solve backed off, and the constant-X / constant-Y special cases), then
        bisect on the fixed-gamma feasibility problem; a gamma counts as
        achieved only when its solution passes the dense-grid check
        (after refinement). "backoff": one min-gamma solve and one back-off
        solve at (1 + backoff) gamma_opt, then refinement (the engine before
        the bisection; kept for comparison).
    special_cases : bool
        With "bisection": also solve the constant-Y and constant-X problems
        (special cases of X(theta), Y(theta)) and start from the best of them,
        so the parameter-dependent result is never worse.
    bisection_rtol : float
        Stop when certified / lower - 1 <= this.
    bisection_steps : int
        Largest number of fixed-gamma bisection solves.
    region_steps : int
        With a pole region: largest number of bisection solves of the second
        phase (with the region), after its first certified gamma.
    backoff : float
        delta >= 0: the first certified point is sought at (1 + delta) times the
        min-gamma value.
    backoff_steps : int
        "backoff" search: the number of back-offs tried (``backoff`` times 1, 2.5, 2.5^2, ..., at most 4,
        :func:`~gantry.synthesis.lpv.backoff.backoff_ladder`) before the search gives up.
    backoff_bisect : int
        "backoff" search: geometric bisection steps between a certified rung above the first and the rung
        below it.
    fixed_objective : {"bound", "none"}
        Objective of the fixed-gamma solves: minimize the bounds r of X <= r_X I, Y <= r_Y I (after a
        feasibility solve), or none (the feasibility point; the GS designs' default, docs/gs_design.md).
    objective_iter : int
        Iteration limit of the "bound" objective solve.
    reject_rounds : int
        Per gamma: how often a candidate rejected by the acceptance test at given points (a
        :class:`~gantry.synthesis.lpv.result.Rejection`) adds them to the design grid and the pole-region
        points and is solved again (within ``refine_rounds``). One round rescues GS2 (4.81: the 10 kHz loop
        at x_H = 0.35 m); more rarely rescue the frozen 12th-order loop and cost ~1.5 s each.
    coupling_margin : float
        mu of [X I; I Y] >= mu I in the fixed-gamma solves (solver coordinates).
    backoff_margin : float
        The fixed-gamma solves impose (4.15) <= -backoff_margin I, so that it
        also holds between design points.
    strict_margin : float
        L < 0 is imposed as L <= -strict_margin I in the min-gamma solve.
    frequency_scale : float or None
        w0 of s -> w0 s'; None = automatic (geometric mean of the smallest and
        largest pole moduli over the design grid, poles below 1e-6 of the
        largest ignored, rounded to a power of 2).
    state_scaling : bool
        Diagonal state scaling (``balance_states`` of the grid-mean plant)
        common to all grid points.
    gamma_max : float
        Upper bound on gamma.
    solver : {"CVXOPT", "CLARABEL"}
        Conic solver: CVXOPT's ``conelp`` with the structured KKT solver of
        :mod:`gantry.synthesis.sdp` (default), or Clarabel, which reports "Solved" far from the
        optimum on the GS problems (docs/gs_design.md, "Solver"; kept for comparison).
    solver_eps : float
        Requested solver accuracy.
    solver_max_iter : int
        Solver iteration limit (solves that succeed take 20-70 iterations here;
        near the feasibility boundary Clarabel may iterate without progress).
    accept_inaccurate : bool
        Accept "optimal_inaccurate" (with a SolverAccuracyWarning) if the
        solution passes its own residual check; otherwise raise SolverError.
    refine_rounds : int
        Refinement rounds (worst dense points added to the design grid) per
        certified gamma.
    refine_points : int
        Dense-grid points added per round.
    verbose : bool
        Solver output.
    rebalance_iter : int
        Re-solves of the first min-gamma problem in state coordinates that
        equalize the diagonals of X and Y, ``f_i = (Y_ii / X_ii)^(1/4)``
        (geometric means over the design grid, powers of 2), before the gamma
        search: the LPV analogue of the LTI engine's rebalancing
        (:func:`gantry.synthesis.lmi.hinf_lmi`). 0 = off (default). The
        search then runs in the last coordinates whose solve succeeded (each
        solution records its state scaling ``t``).
    """

    basis: str | Basis = "affine"
    x_constant: bool = False
    y_constant: bool = False
    dhat_free: bool = False
    ahat: str = "eliminated"
    variable_bound: float | None = 1e8
    feasibility_radius: float | None = None
    pole_region: PoleRegion | None = None
    gamma_search: str = "bisection"
    special_cases: bool = True
    bisection_rtol: float = 0.02
    bisection_steps: int = 10
    region_steps: int = 2
    backoff: float = 0.01
    backoff_steps: int = 8
    fixed_objective: str = "bound"
    objective_iter: int = 40
    backoff_bisect: int = 2
    reject_rounds: int = 1
    coupling_margin: float = 1e-3
    backoff_margin: float = 1e-4
    strict_margin: float = 1e-8
    frequency_scale: float | None = None
    state_scaling: bool = True
    gamma_max: float = 1e6
    solver: str = "CVXOPT"
    solver_eps: float = 1e-7
    solver_max_iter: int = 100
    accept_inaccurate: bool = True
    refine_rounds: int = 6
    refine_points: int = 3
    verbose: bool = False
    rebalance_iter: int = 0

    def __post_init__(self) -> None:
        if not isinstance(self.basis, Basis):
            require_one_of("basis", self.basis, list(BASIS_DEGREES))
        require_int_at_least("rebalance_iter", self.rebalance_iter, 0)
        for name in ("x_constant", "y_constant", "dhat_free", "state_scaling", "accept_inaccurate", "verbose",
                     "special_cases"):
            if not isinstance(getattr(self, name), bool):
                raise ParameterError(f"The '{name}' parameter must be a bool. Got {getattr(self, name)!r} instead.")
        require_one_of("ahat", self.ahat, AHAT_MODES)
        require_one_of("gamma_search", self.gamma_search, GAMMA_SEARCHES)
        require_one_of("fixed_objective", self.fixed_objective, FIXED_OBJECTIVES)
        if self.variable_bound is not None:
            require_positive("variable_bound", self.variable_bound)
        if self.feasibility_radius is not None:
            require_positive("feasibility_radius", self.feasibility_radius)
        if self.pole_region is not None:
            if not isinstance(self.pole_region, PoleRegion):
                raise ParameterError(f"The 'pole_region' parameter must be a PoleRegion. Got "
                                     f"{self.pole_region!r} instead.")
            if self.ahat != "basis":
                raise ParameterError("A 'pole_region' needs ahat='basis' (its LMIs contain A_hat).")
        require_nonnegative("backoff", self.backoff)
        if self.backoff > 1.0:
            raise ParameterError(f"The 'backoff' parameter must lie in [0, 1]. Got {self.backoff!r} instead.")
        require_positive("bisection_rtol", self.bisection_rtol)
        require_int_at_least("backoff_steps", self.backoff_steps, 1)
        require_int_at_least("objective_iter", self.objective_iter, 1)
        require_int_at_least("backoff_bisect", self.backoff_bisect, 0)
        require_int_at_least("reject_rounds", self.reject_rounds, 0)
        require_int_at_least("bisection_steps", self.bisection_steps, 0)
        require_int_at_least("region_steps", self.region_steps, 0)
        require_nonnegative("strict_margin", self.strict_margin)
        require_nonnegative("coupling_margin", self.coupling_margin)
        require_nonnegative("backoff_margin", self.backoff_margin)
        if self.frequency_scale is not None:
            require_positive("frequency_scale", self.frequency_scale)
        require_positive("gamma_max", self.gamma_max)
        require_one_of("solver", self.solver, list(LPV_SOLVERS))
        require_positive("solver_eps", self.solver_eps)
        require_int_at_least("solver_max_iter", self.solver_max_iter, 1)
        require_int_at_least("refine_rounds", self.refine_rounds, 0)
        require_int_at_least("refine_points", self.refine_points, 1)

    @property
    def variant_label(self) -> str:
        """Which Lyapunov variables vary with theta: "X(theta), Y(theta)", "Y constant", ..."""
        if self.x_constant and self.y_constant:
            return "X, Y constant"
        if self.y_constant:
            return "Y constant"
        if self.x_constant:
            return "X constant"
        return "X(theta), Y(theta)"

    def to_record(self) -> dict[str, Any]:
        """JSON-able dict of the options."""
        out: dict[str, Any] = {}
        for k in self.__dataclass_fields__:
            v = getattr(self, k)
            if isinstance(v, Basis):
                v = v.label
            elif isinstance(v, PoleRegion):
                v = v.to_record()
            out[k] = v
        return out
