"""The records of :func:`~gantry.synthesis.lpv.search.hinf_lpv`: each tried gamma, the gamma search, the result.

:class:`LPVSynthesisResult` holds the certified solution and builds the
controller (4.14) from it by (4.17)-(4.21) at any (theta, theta_dot), in the
units of the plant given to ``hinf_lpv``; :class:`GammaSearch` says how the
certified gamma was bracketed (:mod:`~gantry.synthesis.lpv.search`).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any, Mapping, Sequence

import numpy as np

from gantry.synthesis.lpv.construct import ControllerMatrices, construct_controller, construct_controllers, theta_dict
from gantry.synthesis.lpv.options import LPVSynthesisOptions
from gantry.synthesis.lpv.solution import LPVSolution
from gantry.synthesis.lpv.solve import SolveReport
from gantry.synthesis.lpv.verify import LMIVerification
from gantry.synthesis.pole_region import PoleRegion
from gantry.systems.grid import Gridded
from gantry.systems.plant import GeneralizedPlant

__all__ = ["SearchStep", "GammaSearch", "LPVSynthesisResult", "Rejection"]


@dataclass(frozen=True)
class Rejection:
    """An acceptance test's verdict against a candidate: why, and where.

    ``points`` (k, n_parameters): the frozen parameter values at which the candidate failed (e.g. the worst
    x_H of an unstable loop). The search adds them to the design grid and to the points where the pole region
    is imposed, and solves the same gamma again (as the thesis's refinement does for the dense check of
    (4.15)), before it gives the gamma up.
    """

    reason: str
    points: np.ndarray | None = None

    def __str__(self) -> str:
        return self.reason


@dataclass(frozen=True)
class SearchStep:
    """One tried gamma: what was asked and what came out.

    ``outcome``: "certified", "infeasible" (on the design grid), "dense check
    failed" (after the refinement rounds), "solver error".
    """

    stage: str
    variant: str
    gamma: float
    outcome: str
    design_points: int
    worst_dense: float | None

    def to_record(self) -> dict[str, Any]:
        """JSON-able dict."""
        return dict(self.__dict__)


@dataclass(frozen=True)
class GammaSearch:
    """How the certified gamma was found (module docstring).

    Attributes
    ----------
    method : str
        ``options.gamma_search``.
    lower_bound : float or None
        The caller's lower bound (frozen optimum).
    bracket : (float, float)
        (largest gamma known not to be achieved, or the lower bound; certified gamma).
    min_gamma : dict
        Variant -> value of its min-gamma solve on the first design grid (None: failed).
    certified : dict
        Variant -> best certified gamma of that variant (None: none).
    steps : tuple of SearchStep
    variant : str
        Variant of the returned solution.
    without_region : (float, float) or None
        With a pole region: the bracket of the first phase, solved without it.
    """

    method: str
    lower_bound: float | None
    bracket: tuple[float, float]
    min_gamma: dict[str, float | None]
    certified: dict[str, float | None]
    steps: tuple[SearchStep, ...]
    variant: str
    without_region: tuple[float, float] | None = None

    def to_record(self) -> dict[str, Any]:
        """JSON-able dict."""
        return {"method": self.method, "lower_bound": self.lower_bound, "bracket": list(self.bracket),
                "min_gamma": dict(self.min_gamma), "certified": dict(self.certified),
                "steps": [s.to_record() for s in self.steps], "variant": self.variant,
                "bracket_without_pole_region": None if self.without_region is None else list(self.without_region)}


@dataclass(frozen=True, eq=False)
class LPVSynthesisResult:
    """Result of :func:`hinf_lpv`.

    Attributes
    ----------
    gamma : float
        Certified L2-gain bound: the returned solution satisfies (4.15) at this
        gamma on the design grid and on the dense verification grid.
    gamma_opt : float
        The min-gamma solve's value for X(theta), Y(theta) on the first design
        grid (the solver's claim; may lie above ``gamma``, see the module
        docstring); nan if it failed.
    solution : LPVSolution
    plant : Gridded of GeneralizedPlant
        Final design grid (after refinement), in the coordinates the LMIs were
        posed in (``coordinates`` applied).
    solves : tuple of SolveReport
        Every conic solve, in order.
    verification : LMIVerification or None
        Dense-grid check of the returned solution (None if not requested).
    design_points : (G, n_parameters) array
    refinement_rounds : int
        Refinement rounds run in the whole search.
    options : LPVSynthesisOptions
    elapsed : float
    coordinates : PlantScaling or None
        The common transform of :func:`hinf_lpv` (None: the plant's own coordinates).
    search : GammaSearch
    region : PoleRegion or None
        The pole region in solver time units (as imposed).
    split : dict
        Wall seconds of the synthesis by kind of work: "construction" (assembling the conic data, once per
        grid and formulation), "solver" (the conic solves), "dense_check" (:func:`verify_lpv`),
        "acceptance" (the caller's acceptance test), "reconstruction" (the controller check at the design
        points); the rest of ``elapsed`` is bookkeeping.
    """

    gamma: float
    gamma_opt: float
    solution: LPVSolution
    plant: Gridded
    solves: tuple[SolveReport, ...]
    verification: LMIVerification | None
    design_points: np.ndarray
    refinement_rounds: int
    options: LPVSynthesisOptions
    elapsed: float = 0.0
    coordinates: Any = None
    search: GammaSearch | None = None
    region: PoleRegion | None = None
    split: Mapping[str, float] = field(default_factory=dict)

    @property
    def bracket(self) -> tuple[float, float]:
        """(lower end, certified gamma) of the search."""
        return self.search.bracket if self.search is not None else (float("nan"), self.gamma)

    def controller(self, theta: Mapping[str, float] | float, theta_dot: Mapping[str, float] | float = 0.0, *,
                   factorization: str = "N=I-XY,M=I",
                   plant: GeneralizedPlant | None = None) -> ControllerMatrices:
        """Controller matrices (4.17)-(4.21) at (theta, theta_dot) for the plant given to :func:`hinf_lpv`.

        With ``coordinates`` the rate is converted to scaled time and the
        controller mapped back (:meth:`PlantScaling.unscale_controller`), so
        the matrices are in the units of the original plant.

        Parameters
        ----------
        theta, theta_dot : mapping name -> value, or float for one parameter
        factorization : str
            One of :data:`FACTORIZATIONS` for I - XY = N M (4.17).
        plant : GeneralizedPlant, optional
            The (original-coordinate) plant at theta (default: evaluated).
        """
        sc = self.coordinates
        if sc is None:
            return construct_controller(self.solution, self.plant, theta, theta_dot,
                                        factorization=factorization, plant=plant)
        thd = theta_dict(self.plant.names, theta_dot, "theta_dot")
        K = construct_controller(self.solution, self.plant, theta, {k: v / sc.omega0 for k, v in thd.items()},
                                 factorization=factorization, plant=None if plant is None else sc.apply(plant))
        A, B, C, D = sc.unscale_controller(K.A, K.B, K.C, K.D)
        return replace(K, A=A, B=B, C=C, D=D, theta_dot=thd)

    def controllers(self, plants: Sequence[GeneralizedPlant], theta: np.ndarray, theta_dot: np.ndarray, *,
                    factorization: str = "N=I-XY,M=I") -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Stacked controller matrices (4.17)-(4.21) at many points at once (units of the plant given to :func:`hinf_lpv`).

        Parameters
        ----------
        plants : sequence of GeneralizedPlant
            The plant (in its own coordinates) at each point.
        theta, theta_dot : (G, n_parameters) arrays
        """
        sc = self.coordinates
        Ps = [P if sc is None else sc.apply(P) for P in plants]
        S = {k: np.stack([getattr(P, k) for P in Ps]) for k in ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21",
                                                                 "D22")}
        rates = np.atleast_2d(np.asarray(theta_dot, dtype=float))
        A, B, C, D, _, _ = construct_controllers(self.solution, S, theta,
                                                 rates if sc is None else rates / sc.omega0,
                                                 factorization=factorization)
        return (A, B, C, D) if sc is None else sc.unscale_controller(A, B, C, D)

    def record(self) -> dict[str, Any]:
        """JSON-able summary: gamma, bracket, solves (status, residuals), dense verification."""
        v = self.verification
        final = next((s for s in reversed(self.solves) if s.status in ("optimal", "optimal_inaccurate")
                      and s.gamma == self.gamma), None)
        return {
            "gamma": self.gamma,
            "gamma_opt": self.gamma_opt,
            "gamma_bracket": list(self.bracket),
            "gamma_search": None if self.search is None else self.search.to_record(),
            "solver_status": None if final is None else final.status,
            "solver_residual": None if final is None else final.residual,
            "solution_variant": None if self.search is None else self.search.variant,
            "ahat": "eliminated" if self.solution.ahat_eliminated else "basis",
            "design_points": self.design_points.tolist(),
            "refinement_rounds": self.refinement_rounds,
            "solves": [s.to_record() for s in self.solves],
            "dense_verification": None if v is None else v.to_record(),
            "verified": None if v is None else v.passed,
            "pole_region_solver_units": None if self.region is None else self.region.to_record(),
            "frequency_scale": self.solution.w0,
            # T = diag(t) of the solver's coordinates (the balancing, and the rebalancing of a search with
            # rebalance_iter): variable_bound and the residuals apply to the LMIs in these coordinates
            "solver_state_scaling": np.asarray(self.solution.t, dtype=float).tolist(),
            "coordinates": None if self.coordinates is None else self.coordinates.to_record(),
            "options": self.options.to_record(),
            "elapsed_seconds": self.elapsed,
            "time_split_seconds": {k: round(float(v), 4) for k, v in self.split.items()},
        }
