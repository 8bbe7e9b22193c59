"""One conic problem of Theorem 4.3 on a design grid: minimize gamma, or find a solution at a fixed gamma.

:class:`DesignProblem` assembles the LMIs (4.15) (or the two LMIs left after
eliminating A_hat), the coupling [X I; I Y] > 0, the variable bounds, the
feasibility radius and the pole-region LMIs at every design point and rate
vertex, once; at a fixed gamma, gamma is a cvxpy ``Parameter`` so that the
bisection re-solves without re-compiling (the canonicalization is cached).
Every solve is checked by our own residual (largest eigenvalue of the imposed
LMIs at the returned point) and recorded in a :class:`SolveReport`.
"""

from __future__ import annotations

import logging
import time
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from gantry.errors import DimensionError, InfeasibleError, SolverAccuracyWarning, SolverError
from gantry.synthesis.basis import Basis
from gantry.synthesis.lpv.lmis import batched_eye, coupling, eliminated_blocks, lmi_blocks, sym
from gantry.synthesis.lpv.options import LPVSynthesisOptions
from gantry.synthesis.lpv.solution import LPVSolution, scale_stack
from gantry.systems.grid import Gridded
from gantry.synthesis.pole_region import PoleRegion, closed_loop_lmi_matrices, region_lmis

__all__ = ["SolveReport", "DesignProblem", "failed_report", "region_check"]

_log = logging.getLogger("gantry.synthesis.lpv")
_PLANT_KEYS = ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21")


@dataclass(frozen=True)
class SolveReport:
    """Status of one conic solve.

    Attributes
    ----------
    stage : str
        What the solve was for ("min-gamma", "certify", "bisect", ...).
    variant : str
        Lyapunov variables: "X(theta), Y(theta)", "Y constant", "X constant".
    status : str
        Solver status, or "infeasible" / "solver_error" for a failed solve.
    gamma : float
        The gamma solved for (minimized value, or the fixed one).
    solve_time : float
        Wall seconds of the solve (compilation included).
    iterations : int or None
    residual : float
        Our own check: the largest eigenvalue of the imposed LMIs
        (+ their margin) at the solution over the design grid (<= ~solver_eps
        when the constraints hold); nan for a failed solve.
    coupling_min_eig : float
        Smallest eigenvalue of [X I; I Y] over the design grid.
    n_variables : int
    n_lmis : int
    design_points : int
    detail : str
        The error message of a failed solve.
    """

    stage: str
    variant: str
    status: str
    gamma: float
    solve_time: float
    iterations: int | None
    residual: float
    coupling_min_eig: float
    n_variables: int
    n_lmis: int
    design_points: int
    detail: str = ""

    def to_record(self) -> dict[str, Any]:
        """JSON-able dict."""
        return dict(self.__dict__)


def failed_report(stage: str, variant: str, gamma: float, exc: Exception, points: int) -> SolveReport:
    """The report of a solve that raised (``InfeasibleError`` -> "infeasible", else "solver_error")."""
    status = "infeasible" if isinstance(exc, InfeasibleError) else "solver_error"
    _log.debug("%s [%s] gamma=%.6g: %s", stage, variant, gamma, exc)
    return SolveReport(stage=stage, variant=variant, status=status, gamma=float(gamma), solve_time=float("nan"),
                       iterations=None, residual=float("nan"), coupling_min_eig=float("nan"), n_variables=0,
                       n_lmis=0, design_points=points, detail=str(exc)[:300])


class DesignProblem:
    """The LMIs of Theorem 4.3 on the grid of ``plant``, in the coordinates (w0, t).

    Parameters
    ----------
    plant : Gridded of GeneralizedPlant
        Design grid (already in the design coordinates).
    options : LPVSynthesisOptions
    w0, t : float, ndarray
        Frequency and diagonal state scaling of the solver coordinates.
    bases : (Basis, Basis, Basis)
        Bases of X, Y and the hat variables.
    fixed_gamma : bool
        True: gamma is a parameter (:meth:`solve` takes it); False: minimized.
    region_scale : float
        The options' pole region (rad/s of the caller's plant) is divided by
        this and by ``w0`` to give it in solver time units (pass ``omega0`` of
        the design coordinates).
    variant : str
        Label for the reports.
    region_points : (K, n_parameters) array, optional
        The design points at which the pole region is imposed (default: all).
    """

    def __init__(self, plant: Gridded, options: LPVSynthesisOptions, w0: float, t: np.ndarray,
                 bases: tuple[Basis, Basis, Basis], *, fixed_gamma: bool, region_scale: float = 1.0,
                 variant: str = "X(theta), Y(theta)", region_points: np.ndarray | None = None):
        import cvxpy as cp

        S = plant.stacked()
        if np.any(S["D22"] != 0):
            raise DimensionError("hinf_lpv needs D22 = 0 (no direct feedthrough from u to y); got a nonzero D22.")
        self.options, self.w0, self.t, self.bases, self.variant = options, float(w0), np.asarray(t, float), bases, variant
        self.fixed_gamma = fixed_gamma
        self.Ps = scale_stack(S, self.w0, self.t)
        self.points = plant.points
        self.rates_s = plant.rate_vertices / self.w0
        G = self.points.shape[0]
        n, nu, ny = S["A"].shape[1], S["B2"].shape[2], S["C2"].shape[1]
        self.dims = (n, nu, ny)
        bX, bY, bH = bases
        eliminated = options.ahat == "eliminated"
        self.Xk = [cp.Variable((n, n), symmetric=True, name=f"X{k}") for k in range(len(bX))]
        self.Yk = [cp.Variable((n, n), symmetric=True, name=f"Y{k}") for k in range(len(bY))]
        self.Ahk = None if eliminated else [cp.Variable((n, n), name=f"Ah{k}") for k in range(len(bH))]
        self.Bhk = [cp.Variable((n, ny), name=f"Bh{k}") for k in range(len(bH))]
        self.Chk = [cp.Variable((nu, n), name=f"Ch{k}") for k in range(len(bH))]
        self.Dhk = [cp.Variable((nu, ny), name=f"Dh{k}") for k in range(len(bH))] if options.dhat_free else None
        self.gamma = cp.Parameter(nonneg=True, name="gamma") if fixed_gamma else cp.Variable(name="gamma")
        self.eps_l = max(options.strict_margin, options.backoff_margin) if fixed_gamma else options.strict_margin
        self.eps_c = options.coupling_margin if fixed_gamma else options.strict_margin
        self.region = None if options.pole_region is None else options.pole_region.scaled(region_scale * self.w0)
        fX, fY, fH = bX.values(self.points), bY.values(self.points), bH.values(self.points)
        Zn = np.zeros((n, n))

        def comb(f: np.ndarray, Vs: list | None, zero: np.ndarray) -> Any:
            if Vs is None:
                return zero
            terms = [float(c) * V for c, V in zip(f, Vs) if c != 0.0]
            return sum(terms[1:], terms[0]) if terms else zero

        R = options.variable_bound
        self.rX = self.rY = None
        if R is not None:
            self.rX, self.rY = cp.Variable(nonneg=True, name="rX"), cp.Variable(nonneg=True, name="rY")
        cons: list = []
        n_lmis = 0
        g_ = self.gamma
        for g in range(G):
            P = {k: self.Ps[k][g] for k in _PLANT_KEYS}
            X, Y = comb(fX[g], self.Xk, Zn), comb(fY[g], self.Yk, Zn)
            v = {"X": X, "Y": Y, "Bh": comb(fH[g], self.Bhk, np.zeros((n, ny))),
                 "Ch": comb(fH[g], self.Chk, np.zeros((nu, n))),
                 "Dh": comb(fH[g], self.Dhk, np.zeros((nu, ny))),
                 "Ah": comb(fH[g], self.Ahk, Zn)}
            for r in self.rates_s:
                v["Xd"] = comb(bX.rate_values(self.points[g:g + 1], r[None, :])[0], self.Xk, Zn)
                v["Yd"] = comb(bY.rate_values(self.points[g:g + 1], r[None, :])[0], self.Yk, Zn)
                mats = (eliminated_blocks(v, P, g_, eye=np.eye, bmat=cp.bmat) if eliminated
                        else (lmi_blocks(v, P, g_, eye=np.eye, bmat=cp.bmat),))
                for M in mats:
                    cons.append(sym(M) << -self.eps_l * np.eye(M.shape[0]))
                    n_lmis += 1
            cons.append(sym(coupling(X, Y, bmat=cp.bmat)) >> self.eps_c * np.eye(2 * n))
            n_lmis += 1
            if self.region is not None and (region_points is None or bool(np.any(
                    np.all(np.abs(region_points - self.points[g][None, :]) <= 1e-12, axis=1)))):
                calX, calA = closed_loop_lmi_matrices(v, P, eye=np.eye, bmat=cp.bmat)
                for M in region_lmis(self.region, calX, calA, bmat=cp.bmat):
                    cons.append(sym(M) << -self.eps_l * np.eye(M.shape[0]))
                    n_lmis += 1
            if R is not None:
                cons += [X << self.rX * np.eye(n), Y << self.rY * np.eye(n)]
        if R is not None:
            cons += [self.rX <= R, self.rY <= R]
        if options.feasibility_radius is not None:
            allv = [V for Vs in (self.Xk, self.Yk, self.Ahk, self.Bhk, self.Chk, self.Dhk) if Vs for V in Vs]
            cons.append(cp.norm(cp.hstack([cp.vec(V) for V in allv]), 2) <= options.feasibility_radius)
        if fixed_gamma:
            objective = cp.Minimize((self.rX + self.rY) / (2.0 * R)) if R is not None else cp.Minimize(0)
        else:
            cons += [self.gamma <= options.gamma_max, self.gamma >= 0]
            objective = cp.Minimize(self.gamma)
        self.problem = cp.Problem(objective, cons)
        self.n_lmis = n_lmis
        self.n_variables = sum(int(np.prod(v.shape)) for v in self.problem.variables())

    # ------------------------------------------------------------------ solve
    def _solver_attempts(self) -> list[dict[str, Any]]:
        """Solver settings tried in turn when a solve fails numerically (not when it is infeasible)."""
        o = self.options
        if o.solver == "CLARABEL":
            # chordal decomposition off: Clarabel 0.11 panics in decomp_augment on some of these problems.
            # faer: Clarabel's supernodal LDL, 2-6x faster than the default qdldl on these dense LMI blocks;
            # one thread: multi-threaded faer is not deterministic and failed on problems it solves on one.
            # Its numerical breakdowns near the feasibility boundary are retried with a 10x larger static
            # regularization, then without equilibration (qdldl, the other fallback tried, is 4x slower).
            base = dict(tol_gap_abs=o.solver_eps, tol_gap_rel=o.solver_eps, tol_feas=o.solver_eps,
                        max_iter=o.solver_max_iter, chordal_decomposition_enable=False)
            fast = dict(base, direct_solve_method="faer", max_threads=1)
            return [fast, dict(fast, static_regularization_constant=1e-7), dict(fast, equilibrate_enable=False)]
        if o.solver == "SCS":
            return [dict(eps=o.solver_eps, max_iters=o.solver_max_iter)]
        return [{}]

    def solve(self, gamma: float | None = None, *, stage: str) -> tuple[LPVSolution, SolveReport]:
        """One solve; ``gamma`` is required iff the problem was built with ``fixed_gamma``.

        Raises
        ------
        InfeasibleError
            The solver certified infeasibility.
        SolverError
            The solver failed, or returned "optimal_inaccurate" with a residual
            above 1e3 solver_eps gamma (or ``accept_inaccurate=False``).
        """
        o = self.options
        if self.fixed_gamma:
            if gamma is None:
                raise DimensionError("This DesignProblem has a fixed gamma: pass gamma.")
            self.gamma.value = float(gamma)
        t0 = time.perf_counter()
        attempts = self._solver_attempts()
        for k, kwargs in enumerate(attempts):
            try:
                with warnings.catch_warnings():
                    warnings.filterwarnings("ignore", message="Solution may be inaccurate")
                    self.problem.solve(solver=o.solver, verbose=o.verbose, **kwargs)
                break
            except (KeyboardInterrupt, SystemExit):
                raise
            except BaseException as exc:  # cvxpy SolverError, numerical failures, pyo3 PanicException
                if k == len(attempts) - 1:
                    raise SolverError(f"LPV LMI solve ({stage}) failed in {o.solver} ({len(attempts)} settings "
                                      f"tried): {exc}") from exc
        elapsed = time.perf_counter() - t0
        status = str(self.problem.status)
        if status in ("infeasible", "infeasible_inaccurate"):
            raise InfeasibleError(f"The LPV LMIs (4.15) are infeasible ({stage}, status {status}).")
        if status not in ("optimal", "optimal_inaccurate"):
            raise SolverError(f"LPV LMI solve ({stage}) ended with status {status!r}.")
        gval = float(self.gamma.value)
        sol = self._solution(gval)
        residual, cpl_min = self._residual(sol)
        stats = self.problem.solver_stats
        report = SolveReport(stage=stage, variant=self.variant, status=status, gamma=gval, solve_time=elapsed,
                             iterations=getattr(stats, "num_iters", None), residual=residual,
                             coupling_min_eig=cpl_min, n_variables=self.n_variables, n_lmis=self.n_lmis,
                             design_points=int(self.points.shape[0]))
        _log.debug("%s [%s] gamma=%.6g status=%s %.2fs residual %.2g", stage, self.variant, gval, status,
                   elapsed, residual)
        if status == "optimal_inaccurate":
            tol = 1e3 * o.solver_eps * max(1.0, gval)
            if not o.accept_inaccurate or residual > tol:
                raise SolverError(f"LPV LMI solve ({stage}) returned 'optimal_inaccurate' with residual "
                                  f"{residual:.3g} (tolerance {tol:.3g}); not accepted.")
            warnings.warn(f"LPV LMI solve ({stage}): solver status 'optimal_inaccurate'; residual "
                          f"{residual:.3g} passed the check.", SolverAccuracyWarning, stacklevel=3)
        return sol, report

    def _solution(self, gval: float) -> LPVSolution:
        n, nu, ny = self.dims
        K = len(self.bases[2])

        def val(Vs: list | None, shape: tuple[int, ...]) -> np.ndarray | None:
            if Vs is None:
                return None
            # a basis term that enters no constraint (f_k = 0 at every grid point) has no value: 0
            return np.stack([np.zeros(shape) if V.value is None else np.asarray(V.value, dtype=float) for V in Vs])

        Xv, Yv = val(self.Xk, (n, n)), val(self.Yk, (n, n))
        Dh = val(self.Dhk, (nu, ny))
        return LPVSolution(gamma=gval, basis_X=self.bases[0], basis_Y=self.bases[1], basis_hat=self.bases[2],
                           Xk=0.5 * (Xv + np.swapaxes(Xv, 1, 2)), Yk=0.5 * (Yv + np.swapaxes(Yv, 1, 2)),
                           Ahk=val(self.Ahk, (n, n)), Bhk=val(self.Bhk, (n, ny)), Chk=val(self.Chk, (nu, n)),
                           Dhk=np.zeros((K, nu, ny)) if Dh is None else Dh, w0=self.w0, t=self.t.copy())

    def _residual(self, sol: LPVSolution) -> tuple[float, float]:
        """Largest eigenvalue of the imposed LMIs + margin, and the smallest coupling eigenvalue (design grid)."""
        G, V = self.points.shape[0], self.rates_s.shape[0]
        Pg = {k: np.repeat(self.Ps[k], V, axis=0) for k in _PLANT_KEYS}
        v = sol.evaluate(np.repeat(self.points, V, axis=0), np.tile(self.rates_s, (G, 1)), plant=Pg)
        eye = batched_eye(G * V)
        mats = (eliminated_blocks(v, Pg, sol.gamma, eye=eye) if sol.ahat_eliminated
                else (lmi_blocks(v, Pg, sol.gamma, eye=eye),))
        worst = max(float(np.max(np.linalg.eigvalsh(sym(M))[:, -1])) for M in mats) + self.eps_l
        v0 = sol.evaluate(self.points)
        cpl = float(np.min(np.linalg.eigvalsh(sym(coupling(v0["X"], v0["Y"], eye=batched_eye(G))))[:, 0]))
        return max(worst, self.eps_c - cpl), cpl


def region_check(region: PoleRegion | None, sol: LPVSolution, Ps: dict[str, np.ndarray],
                 points: np.ndarray) -> np.ndarray | None:
    """Largest eigenvalue of the pole-region LMIs at each point (< 0 required); None without a region."""
    if region is None:
        return None
    G = points.shape[0]
    v = sol.evaluate(points, plant=Ps)
    calX, calA = closed_loop_lmi_matrices(v, Ps, eye=batched_eye(G), bmat=np.block)
    return np.max(np.stack([np.linalg.eigvalsh(sym(M))[:, -1] for M in region_lmis(region, calX, calA,
                                                                                  bmat=np.block)]), axis=0)
