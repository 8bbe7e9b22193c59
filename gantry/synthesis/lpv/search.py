"""The gamma search of :func:`hinf_lpv`: from min-gamma solves to a certified, bracketed gamma.

A gamma counts as *achieved* only when a solution of the LMIs at that gamma
passes the dense-grid check of (4.15) (Section 4.2.1), after the thesis's
refinement loop (the worst dense points are added to the design grid and the
LMIs solved again), the reconstruction check and the caller's acceptance test.

``gamma_search="backoff"`` (the GS designs' default; :mod:`~gantry.synthesis.lpv.backoff`):
one min-gamma solve, then certified solves on a fixed ladder of back-offs from it
(2 %, 5 %, 12.5 %, ...), two bisection steps below a rung above the first.
Possible because CVXOPT solves the min-gamma problem to its optimum
(docs/gs_design.md, section 3, "Solver").

``gamma_search="bisection"`` (the previous engine's search, kept as an option):

1. minimize gamma on the design grid for X(theta), Y(theta) and, with
   ``special_cases``, for constant Y and constant X; certify each at
   (1 + backoff) times its minimum: the upper end of the bracket;
2. the lower end is the caller's ``lower_bound`` (e.g. the largest frozen
   Riccati optimum over the grid: no LPV controller beats a frozen point);
3. bisect (geometric mean) on the fixed-gamma problems until certified / lower
   - 1 <= ``bisection_rtol`` or ``bisection_steps`` solves. A gamma that is
   infeasible on the design grid, or whose solution still fails the dense check
   after refinement, raises the lower end; a solver error does not.
"""

from __future__ import annotations

import logging
import math
import time
from contextlib import contextmanager
from dataclasses import dataclass, replace
from typing import Any, Callable, Iterator, Mapping, Sequence

import numpy as np

from gantry._validate import require_one_of
from gantry.errors import InfeasibleError, ParameterError, SolverError, VerificationError
from gantry.synthesis.basis import Basis, constant_basis, polynomial_basis
from gantry.synthesis.lpv.backoff import backoff_search
from gantry.synthesis.lpv.construct import construct_controllers
from gantry.synthesis.lpv.coordinates import auto_frequency_of_grid, grid_state_scaling, rebalance_factors
from gantry.synthesis.lpv.options import BASIS_DEGREES, LPVSynthesisOptions
from gantry.synthesis.lpv.result import GammaSearch, LPVSynthesisResult, Rejection, SearchStep
from gantry.synthesis.lpv.solution import LPVSolution
from gantry.synthesis.lpv.solve import DesignProblem, SolveReport, failed_report
from gantry.synthesis.lpv.verify import LMIVerification, verify_lpv
from gantry.synthesis.scaling import transform_gridded
from gantry.systems.grid import Gridded

__all__ = ["hinf_lpv"]

_log = logging.getLogger("gantry.synthesis.lpv")
PD = "X(theta), Y(theta)"
#: Doublings of gamma tried when no min-gamma value gives a certified start.
_DOUBLINGS = 10


# ---------------------------------------------------------------- scaling
def _base_basis(options: LPVSynthesisOptions, plant: Gridded) -> Basis:
    names = plant.names
    if isinstance(options.basis, Basis):
        if tuple(options.basis.parameter_names) != tuple(names):
            raise ParameterError(f"The basis acts on {list(options.basis.parameter_names)}; "
                                 f"the plant is scheduled by {list(names)}.")
        base = options.basis
    else:
        center = {p.name: 0.5 * (plant.grid[p.name][0] + plant.grid[p.name][-1]) for p in plant.parameters}
        scale = {p.name: (0.5 * (plant.grid[p.name][-1] - plant.grid[p.name][0]) or 1.0)
                 for p in plant.parameters}
        degree = BASIS_DEGREES[options.basis]
        base = polynomial_basis(names, degree, center=center, scale=scale)
    if not base.is_constant:
        for p in plant.parameters:
            if not all(np.isfinite(p.rate_bounds)):
                raise ParameterError(f"A parameter-dependent basis needs finite rate bounds; "
                                     f"'{p.name}' has {p.rate_bounds}.")
    return base


def _variant_bases(variant: str, base: Basis, names: Sequence[str]) -> tuple[Basis, Basis, Basis]:
    const = constant_basis(names)
    bX = const if variant in ("X constant", "X, Y constant") else base
    bY = const if variant in ("Y constant", "X, Y constant") else base
    return bX, bY, base


# ----------------------------------------------------------------- search
@dataclass(frozen=True)
class _Cert:
    gamma: float
    solution: LPVSolution
    verification: LMIVerification | None
    variant: str
    points: np.ndarray


class _Search:
    """State of one hinf_lpv call: the (growing) design grid, compiled problems, the log."""

    def __init__(self, plant: Gridded, dense: Gridded | None, options: LPVSynthesisOptions,
                 w0: float, t: np.ndarray, region_scale: float, on_failure: str,
                 progress: Callable[[str], None] | None):
        self.design, self.dense, self.options = plant, dense, options
        self.w0, self.t, self.region_scale, self.on_failure = w0, t, region_scale, on_failure
        self.base = _base_basis(options, plant)
        self.region = None if options.pole_region is None else options.pole_region.scaled(region_scale * w0)
        self.cache: dict[tuple[str, bool, int], DesignProblem] = {}
        self.region_points = plant.points
        self.solves: list[SolveReport] = []
        self.steps: list[SearchStep] = []
        self.rounds = 0
        self.last_min: LPVSolution | None = None
        self.progress = progress
        self.accept: Callable[[LPVSynthesisResult], str | Rejection | None] | None = None
        self.coordinates: Any = None
        self.split = {"construction": 0.0, "solver": 0.0, "dense_check": 0.0, "acceptance": 0.0,
                      "reconstruction": 0.0}

    @property
    def last_outcome(self) -> str:
        """The verdict of the last step ("certified", "rejected", "infeasible", "solver error", ...)."""
        return self.steps[-1].outcome.split(":", 1)[0] if self.steps else ""

    @contextmanager
    def _timed(self, kind: str) -> Iterator[None]:
        """Add the wall time of the block to ``split[kind]``."""
        t0 = time.perf_counter()
        try:
            yield
        finally:
            self.split[kind] += time.perf_counter() - t0

    def provisional(self, sol: LPVSolution, ver: LMIVerification | None) -> LPVSynthesisResult:
        """A result around a candidate solution (for the caller's acceptance test)."""
        return LPVSynthesisResult(gamma=sol.gamma, gamma_opt=float("nan"), solution=sol, plant=self.design,
                                  solves=(), verification=ver, design_points=self.design.points,
                                  refinement_rounds=self.rounds, options=self.options,
                                  coordinates=self.coordinates, region=self.region)

    def result(self, best: _Cert, g_opt: float | None, search: GammaSearch, elapsed: float) -> LPVSynthesisResult:
        """The search's result around its certificate ``best``."""
        return LPVSynthesisResult(gamma=best.gamma, gamma_opt=float("nan") if g_opt is None else g_opt,
                                  solution=best.solution, plant=self.design, solves=tuple(self.solves),
                                  verification=best.verification, design_points=best.points,
                                  refinement_rounds=self.rounds, options=self.options, elapsed=elapsed,
                                  coordinates=self.coordinates, search=search, region=self.region,
                                  split=dict(self.split))

    def bracket(self) -> tuple[float, float]:
        """(lo, hi) of the search so far: hi the lowest certified gamma (inf before one), lo the highest of the
        last min-gamma value and the gammas below hi found infeasible (0 before any); a rejected gamma (the
        caller's acceptance test) is no bound. At the end of a back-off search this is the recorded
        ``GammaSearch.bracket``."""
        hi = min((s.gamma for s in self.steps if s.outcome == "certified"), default=math.inf)
        lows = [s.gamma for s in self.steps if s.outcome == "infeasible" and s.gamma < hi]
        if self.last_min is not None:
            lows.append(float(self.last_min.gamma))
        return max(lows, default=0.0), hi

    def _say(self, text: str) -> None:
        _log.debug(text)
        if self.progress is not None:
            lo, hi = self.bracket()
            n = len(self.solves)
            self.progress(f"{text}; solve {n}, bracket [{lo:.5g}, {hi:.5g}], "
                          f"{self.split['solver'] / max(n, 1):.1f} s per solve")

    def problem(self, variant: str, fixed: bool, opts: LPVSynthesisOptions) -> DesignProblem:
        key = (variant, fixed, id(opts))
        if key not in self.cache:
            with self._timed("construction"):
                self.cache[key] = DesignProblem(self.design, opts, self.w0, self.t,
                                                _variant_bases(variant, self.base, self.design.names),
                                                fixed_gamma=fixed, region_scale=self.region_scale, variant=variant,
                                                region_points=self.region_points)
        return self.cache[key]

    def min_gamma(self, variant: str, opts: LPVSynthesisOptions, stage: str = "min-gamma") -> float | None:
        prob = self.problem(variant, False, opts)
        try:
            with self._timed("solver"):
                sol, rep = prob.solve(stage=stage)
        except (InfeasibleError, SolverError) as exc:
            self.solves.append(failed_report(stage, variant, float("nan"), exc, self.design.size))
            return None
        self.solves.append(rep)
        self.last_min = sol
        self._say(f"{stage} ({variant}): {sol.gamma:.5g}")
        return sol.gamma

    def rebalanced_min_gamma(self, variant: str, opts: LPVSynthesisOptions) -> float | None:
        """The min-gamma solve, then ``options.rebalance_iter`` re-solves in state coordinates that equalize the
        diagonals of X and Y (:func:`~gantry.synthesis.lpv.coordinates.rebalance_factors`); the search goes on in
        the last coordinates whose solve succeeded. Returns the last min-gamma value (None if the first solve failed)."""
        g = self.min_gamma(variant, opts)
        for _ in range(self.options.rebalance_iter if g is not None else 0):
            f = rebalance_factors(self.last_min, self.design.points)
            if f is None:
                break
            t_prev, sol_prev = self.t, self.last_min
            self.t = self.t * f
            self.cache.clear()
            self._say(f"{variant}: states rebalanced from the min-gamma solution (log2 factors "
                      f"{np.log2(f).astype(int).tolist()})")
            g2 = self.min_gamma(variant, opts)
            if g2 is None:           # keep the coordinates of the last successful solve
                self.t, self.last_min = t_prev, sol_prev
                self.cache.clear()
                break
            g = g2
        return g

    def _refine(self, ver: LMIVerification) -> None:
        dense = self.dense
        span = np.array([np.ptp(dense.grid[nm]) for nm in dense.names])
        self._add_points(ver.worst_points(self.options.refine_points, separation=float(0.05 * span.min())))

    def _add_points(self, pts: np.ndarray, *, region: bool = False) -> bool:
        """Add parameter points (k, n_parameters) to the design grid (and, with ``region``, to the points where
        the pole region is imposed). False when nothing was new."""
        pts = np.atleast_2d(np.asarray(pts, dtype=float))
        new_grid = {name: np.unique(np.concatenate([self.design.grid[name], pts[:, j]]))
                    for j, name in enumerate(self.design.names)}
        grew = any(new_grid[nm].size > self.design.grid[nm].size for nm in self.design.names)
        old_region = self.region_points
        if region and self.region is not None:
            self.region_points = np.unique(np.concatenate([self.region_points, pts]), axis=0)
        if not grew and self.region_points.shape[0] == old_region.shape[0]:
            return False
        if grew:
            self.design = self.design.resample(new_grid)
        self.cache.clear()
        self.rounds += 1
        return True

    def certify(self, variant: str, gamma: float, stage: str, opts: LPVSynthesisOptions) -> _Cert | None:
        """A solution at ``gamma`` that passes the dense check of (4.15) (refining the grid), whose controllers
        pass their checks at the design points and the caller's acceptance test; or None.

        The pole region is imposed at the initial design points (the thesis's grid); the
        frozen closed-loop poles are checked between them by the caller (eigenvalues, and the
        acceptance test), which is cheaper than region LMIs at every refined point.
        """
        worst = None
        rejections = 0
        for rnd in range(self.options.refine_rounds + 1):
            prob = self.problem(variant, True, opts)
            try:
                with self._timed("solver"):
                    sol, rep = prob.solve(gamma, stage=stage)
            except (InfeasibleError, SolverError) as exc:
                self.solves.append(failed_report(stage, variant, gamma, exc, self.design.size))
                outcome = "infeasible" if isinstance(exc, InfeasibleError) else "solver error"
                self._step(stage, variant, gamma, outcome, worst)
                return None
            self.solves.append(rep)
            with self._timed("dense_check"):
                ver = None if self.dense is None else verify_lpv(sol, self.dense)
                worst = None if ver is None else float(np.max(ver.scores()))
            if ver is None or ver.passed:
                with self._timed("reconstruction"):
                    reason = self._reconstruction_failure(sol)
                # the caller's acceptance test applies to the final formulation only (not to phase 1 of a
                # pole-region search)
                if reason is None and self.accept is not None and opts is self.options:
                    with self._timed("acceptance"):
                        reason = self.accept(self.provisional(sol, ver))
                if reason:
                    pts = getattr(reason, "points", None)
                    rejections += 1
                    if (pts is not None and self.on_failure != "raise" and rnd < self.options.refine_rounds
                            and rejections <= self.options.reject_rounds and self._add_points(pts, region=True)):
                        self._step(stage, variant, gamma, f"refined: {reason}", worst)
                        continue
                    self._step(stage, variant, gamma, f"rejected: {reason}", worst)
                    return None
                self._step(stage, variant, gamma, "certified", worst)
                return _Cert(gamma, sol, ver, variant, self.design.points)
            if self.on_failure == "raise" or rnd == self.options.refine_rounds:
                break
            self._refine(ver)
        self._step(stage, variant, gamma, "dense check failed", worst)
        return None

    def _reconstruction_failure(self, sol: LPVSolution) -> str | None:
        """Check the controllers (4.17)-(4.21) of a solution at the design points (theta_dot = 0).

        An LMI solution is not a controller until it is checked: with a nearly singular I - XY the
        reconstruction can lose the certificate. Each frozen loop must be stable with an H-inf norm
        (Hamiltonian bisection) <= gamma (1 + 1e-3), in the solver's plant coordinates (the norm is
        invariant under them).
        """
        from gantry.analysis.norms import hinf_norm
        from gantry.systems.lft import closed_loop_matrices

        plants = self.design.values
        S = {k: np.stack([getattr(P, k) for P in plants]) for k in ("A", "B1", "B2", "C1", "C2", "D11", "D12",
                                                                     "D21", "D22")}
        pts = self.design.points
        K = construct_controllers(sol, S, pts, np.zeros_like(pts))[:4]
        for i, P in enumerate(plants):
            M = closed_loop_matrices(P, tuple(k[i] for k in K))
            if not np.all(np.isfinite(M[0])) or np.max(np.linalg.eigvals(M[0]).real) >= 0:
                return f"reconstructed controller unstable at {pts[i].tolist()}"
            norm = hinf_norm(M)[0]
            if not norm <= sol.gamma * (1 + 1e-3):
                return f"reconstructed controller has norm {norm:.5g} > gamma at {pts[i].tolist()}"
        return None

    def _step(self, stage: str, variant: str, gamma: float, outcome: str, worst: float | None) -> None:
        self.steps.append(SearchStep(stage=stage, variant=variant, gamma=float(gamma), outcome=outcome,
                                     design_points=self.design.size, worst_dense=worst))
        self._say(f"{stage} ({variant}): gamma {gamma:.5g} {outcome.split(' (')[0]} ({self.design.size} design "
                  f"points)")

    def bisect(self, variant: str, best: _Cert, lo: float, opts: LPVSynthesisOptions, stage: str,
               steps: int, rtol: float | None = None) -> tuple[_Cert, float]:
        """Geometric bisection between lo (not achieved) and best.gamma (certified)."""
        rtol = self.options.bisection_rtol if rtol is None else rtol
        low = lo                     # the point to bisect from; lo itself moves only on "not achieved"
        for _ in range(steps):
            if low > 0 and best.gamma / low - 1.0 <= rtol:
                break
            mid = math.sqrt(low * best.gamma) if low > 0 else 0.5 * best.gamma
            cert = self.certify(variant, mid, stage, opts)
            if cert is not None:
                best = cert
            elif self.last_outcome == "solver error":
                low = mid            # no verdict on mid: go on above it, the bracket stays where it was
            else:
                lo = low = mid
        return best, lo


def _variants(options: LPVSynthesisOptions, base: Basis) -> list[str]:
    main = "X, Y constant" if base.is_constant else options.variant_label
    if options.gamma_search != "bisection" or not options.special_cases or base.is_constant or main != PD:
        return [main]
    return [PD, "Y constant", "X constant"]


def hinf_lpv(plant: Gridded, *, options: LPVSynthesisOptions | None = None,
             verify_grid: Mapping[str, Sequence[float]] | None = None,
             on_failure: str = "refine", coordinates: Any = None, lower_bound: float | None = None,
             progress: Callable[[str], None] | None = None,
             accept: Callable[[LPVSynthesisResult], str | Rejection | None] | None = None) -> LPVSynthesisResult:
    """Certified gain-scheduled H-inf synthesis: Theorem 4.3's LMIs (4.15) on the grid of ``plant`` (4.30).

    Parameters
    ----------
    plant : Gridded of GeneralizedPlant
        Design grid Theta x Theta_d, e.g. x_H in {0.18, 0.2, ..., 0.65} and the
        rate bounds {-3.5, 3.5} m/s (4.30).
    options : LPVSynthesisOptions, optional
    verify_grid : mapping name -> points, optional
        Dense verification grid (needs ``plant.evaluator``); None = a gamma is
        certified by the design grid alone.
    on_failure : {"refine", "raise"}
        On a failed dense-grid check: add the worst points to the design grid
        and solve again (up to ``options.refine_rounds`` per gamma), or give up
        that gamma at once.
    coordinates : PlantScaling, optional
        One common norm-preserving transform applied to every grid plant
        (:func:`~gantry.synthesis.scaling.transform_gridded`) before the LMIs are posed; the
        variable bound, residuals and dense-grid eigenvalues are then in these
        coordinates, and :meth:`LPVSynthesisResult.controller` maps the
        controller back to the plant's own units.
    lower_bound : float, optional
        A gamma that no controller can beat (e.g. the largest frozen-parameter
        optimum over the grid): the lower end of the bisection bracket.
    progress : callable, optional
        Called with a short text after each solve.
    accept : callable, optional
        ``accept(candidate) -> None | reason``: an acceptance test of a candidate
        that passed the dense check (e.g. the 10 kHz sampled-data stability of its
        interpolated controllers); a rejected gamma counts as not achieved. A
        :class:`~gantry.synthesis.lpv.result.Rejection` with ``points`` first adds
        them to the design grid and the pole-region points and solves again (within
        ``options.refine_rounds``).

    Returns
    -------
    LPVSynthesisResult

    Raises
    ------
    InfeasibleError
        No gamma <= ``options.gamma_max`` could be certified and the LMIs were infeasible.
    VerificationError
        No solution passed the dense-grid check.
    """
    from threadpoolctl import threadpool_limits

    # one BLAS thread: the structured KKT products are small (2-5x slower with OpenBLAS's threads here), and a
    # solve then runs the same floating-point operations on a machine with any number of cores
    with threadpool_limits(limits=1, user_api="blas"):
        return _hinf_lpv(plant, options=options, verify_grid=verify_grid, on_failure=on_failure,
                         coordinates=coordinates, lower_bound=lower_bound, progress=progress, accept=accept)


def _hinf_lpv(plant: Gridded, *, options: LPVSynthesisOptions | None,
              verify_grid: Mapping[str, Sequence[float]] | None, on_failure: str, coordinates: Any,
              lower_bound: float | None, progress: Callable[[str], None] | None,
              accept: Callable[[LPVSynthesisResult], str | Rejection | None] | None) -> LPVSynthesisResult:
    t_start = time.perf_counter()
    options = options or LPVSynthesisOptions()
    require_one_of("on_failure", on_failure, ["refine", "raise"])
    if lower_bound is not None and not (math.isfinite(lower_bound) and lower_bound >= 0):
        raise ParameterError(f"The 'lower_bound' parameter must be a finite number >= 0. Got {lower_bound!r}.")
    region_scale = 1.0 if coordinates is None else float(coordinates.omega0)
    if coordinates is not None:
        plant = transform_gridded(plant, coordinates)
    S = plant.stacked()
    w0 = options.frequency_scale or auto_frequency_of_grid(S)
    t = grid_state_scaling(S, w0) if options.state_scaling else np.ones(S["A"].shape[1])
    dense = plant.resample(verify_grid) if verify_grid is not None else None
    run = _Search(plant, dense, options, w0, t, region_scale, on_failure, progress)
    run.accept, run.coordinates = accept, coordinates
    variants = _variants(options, run.base)
    main = variants[0]
    if options.gamma_search == "backoff":
        best, lo, g_first = backoff_search(run, main, options)
        search = GammaSearch(method="backoff", lower_bound=lower_bound, bracket=(float(lo), best.gamma),
                             min_gamma={main: g_first}, certified={main: best.gamma}, steps=tuple(run.steps),
                             variant=best.variant, without_region=None)
        return run.result(best, g_first, search, time.perf_counter() - t_start)
    two_phase = options.pole_region is not None and options.ahat == "basis" and options.gamma_search == "bisection"
    # phase 1 without the pole region, A_hat eliminated (fast); phase 2 with the options as given
    fast = replace(options, pole_region=None, ahat="eliminated") if two_phase else options
    mins: dict[str, float | None] = {main: run.rebalanced_min_gamma(main, fast)}
    certified: dict[str, float | None] = {}
    best: _Cert | None = None
    g0 = mins[main]
    if g0 is not None:
        g = max((1.0 + options.backoff) * g0, 1e-9)
        for _ in range(4):   # back-off escalation: x4 the margin each time
            best = run.certify(main, g, "certify", fast)
            if best is not None or g > options.gamma_max:
                break
            g = g * (1.0 + 4.0 * max(options.backoff, 0.01))
    if best is None:
        # no min-gamma value to start from: double a gamma until one is certified
        g = max([g0 or 0.0, lower_bound or 0.0, 1.0])
        for _ in range(_DOUBLINGS):
            if g > options.gamma_max:
                break
            best = run.certify(main, g, "bracket", fast)
            if best is not None:
                break
            g *= 2.0
        if best is None:
            raise VerificationError(
                f"Dense-grid verification of (4.15) failed: no solution passed for gamma up to {g / 2:.4g} "
                f"({run.design.size} design points, {run.rounds} refinement rounds); last steps: "
                + "; ".join(f"{s.variant} {s.gamma:.4g}: {s.outcome}" for s in run.steps[-4:]))
    not_achieved = [s.gamma for s in run.steps if s.outcome != "certified" and s.gamma < best.gamma]
    lo = max([lower_bound or 0.0] + not_achieved)
    if options.gamma_search == "bisection":
        # with a pole region, phase 1 only brackets the start of phase 2: half the precision suffices
        rtol = 2.0 * options.bisection_rtol if two_phase else options.bisection_rtol
        best, lo = run.bisect(main, best, lo, fast, "bisect", options.bisection_steps, rtol=rtol)
    certified[main] = best.gamma
    if len(variants) > 1:
        # the special cases X or Y constant can never do better than X(theta), Y(theta): check them at the
        # lower end of the bracket (in phase 1's formulation); one certified there is taken
        for variant in variants[1:]:
            cert = run.certify(variant, lo, "special case", fast) if lo > 0 else None
            certified[variant] = None if cert is None else cert.gamma
            if cert is not None and cert.gamma < best.gamma:
                best = cert
    phase1 = (lo, best.gamma) if two_phase else None
    if two_phase:
        # the pole region costs gamma: step up from the unconstrained certified gamma, then bisect (at most
        # options.region_steps solves), on the design grid refined in phase 1 (the region is imposed at the
        # initial design points only)
        main = best.variant
        run.cache.clear()
        g, cert = best.gamma, None
        for _ in range(_DOUBLINGS):
            g *= 1.0 + max(4.0 * options.bisection_rtol, 0.05)
            if g > options.gamma_max:
                break
            cert = run.certify(main, g, "region", options)
            if cert is not None:
                break
            lo = g
        if cert is None:
            raise VerificationError(
                f"No gamma up to {g:.4g} gave a solution with the pole region {options.pole_region.to_record()} "
                f"that passed the dense-grid check and the acceptance test; last steps: "
                + "; ".join(f"{st.gamma:.4g}: {st.outcome}" for st in run.steps[-3:]))
        best, lo = run.bisect(main, cert, lo, options, "region bisect", options.region_steps)
        certified[f"{main}, pole region"] = best.gamma
    search = GammaSearch(method=options.gamma_search, lower_bound=lower_bound, bracket=(float(lo), best.gamma),
                         min_gamma=mins, certified=certified, steps=tuple(run.steps), variant=best.variant,
                         without_region=phase1)
    g_opt = mins.get(variants[0])
    return run.result(best, g_opt, search, time.perf_counter() - t_start)
