"""One conic problem of Theorem 4.3 on a design grid: minimize gamma, or find a solution at a fixed gamma.

:class:`DesignProblem` assembles the LMIs (4.15) (or the two LMIs left after
eliminating A_hat), the coupling [X I; I Y] > 0, the variable bounds, the
feasibility radius and the pole-region LMIs at every design point and rate
vertex, once, as conic data (:mod:`gantry.synthesis.conic`), solved by CVXOPT
with a structured KKT solver (:mod:`gantry.synthesis.sdp`) or by Clarabel; at a
fixed gamma only the right-hand side depends on gamma, so the solves of one
search re-use one assembly.
Every solve is checked by our own residual (largest eigenvalue of the imposed
LMIs at the returned point) and recorded in a :class:`SolveReport`.
"""

from __future__ import annotations

import logging
import time
import warnings
from dataclasses import dataclass, replace
from typing import Any, Mapping

import numpy as np

from gantry.errors import DimensionError, InfeasibleError, SolverAccuracyWarning, SolverError
from gantry.synthesis.basis import Basis
from gantry.synthesis.conic import AffineLMIProgram, solve_clarabel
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
    attempts: int = 1
    solver: str = ""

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
    """The LMIs of Theorem 4.3 on the grid of ``plant``, in the coordinates (w0, t), as conic data.

    The LMIs are the numpy functions of :mod:`~gantry.synthesis.lpv.lmis` and
    :mod:`~gantry.synthesis.pole_region`, turned into conic data by probing
    (:class:`~gantry.synthesis.conic.AffineLMIProgram`): assembled once per grid, at a fixed gamma
    only the right-hand side changes, so the bisection and back-off solves re-use one assembly.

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
        self.eps_l = max(options.strict_margin, options.backoff_margin) if fixed_gamma else options.strict_margin
        self.eps_c = options.coupling_margin if fixed_gamma else options.strict_margin
        self.region = None if options.pole_region is None else options.pole_region.scaled(region_scale * self.w0)
        R = options.variable_bound
        prog = AffineLMIProgram()
        prog.variable("X", (len(bX), n, n), symmetric=True)
        prog.variable("Y", (len(bY), n, n), symmetric=True)
        if not eliminated:
            prog.variable("Ah", (len(bH), n, n))
        prog.variable("Bh", (len(bH), n, ny))
        prog.variable("Ch", (len(bH), nu, n))
        if options.dhat_free:
            prog.variable("Dh", (len(bH), nu, ny))
        # r: the bounds X <= r_X I, Y <= r_Y I (needed for the variable bound R, and for the "bound" objective)
        self.minimize_bound = fixed_gamma and options.fixed_objective == "bound"
        with_r = R is not None or self.minimize_bound
        if with_r:
            prog.variable("r", (2,))
        self._prog = prog
        fX, fY, fH = bX.values(self.points), bY.values(self.points), bH.values(self.points)
        hats = ["Bh", "Ch"] + ([] if eliminated else ["Ah"]) + (["Dh"] if options.dhat_free else [])

        def local(g: int, rate: np.ndarray | None = None, names: tuple[str, ...] = ("X", "Y", "hats")
                  ) -> dict[str, tuple[str, np.ndarray]]:
            """The local values at design point g (and rate vertex): X(theta_g) = sum_k f_k X_k, ..."""
            out: dict[str, tuple[str, np.ndarray]] = {}
            if "X" in names:
                out["X"] = ("X", fX[g])
            if "Y" in names:
                out["Y"] = ("Y", fY[g])
            if "hats" in names:
                out.update({h: (h, fH[g]) for h in hats})
            if rate is not None:
                pt = self.points[g:g + 1]
                out["Xd"] = ("X", bX.rate_values(pt, rate[None, :])[0])
                out["Yd"] = ("Y", bY.rate_values(pt, rate[None, :])[0])
            return out

        def full(v: Mapping[str, np.ndarray]) -> dict[str, np.ndarray]:
            """The local values with zero D_hat (thesis) and A_hat (eliminated) filled in."""
            B = v["X"].shape[0]
            out = dict(v)
            out.setdefault("Dh", np.zeros((B, nu, ny)))
            out.setdefault("Ah", np.zeros((B, n, n)))
            return out

        in_region = [self.region is not None and (region_points is None or bool(np.any(
            np.all(np.abs(np.asarray(region_points) - self.points[g][None, :]) <= 1e-12, axis=1)))) for g in range(G)]
        n_reg = 0 if self.region is None else len(region_lmis(self.region, np.zeros((1, 2 * n, 2 * n)),
                                                              np.zeros((1, 2 * n, 2 * n)), bmat=np.block))
        for g in range(G):
            P = {k: self.Ps[k][g] for k in _PLANT_KEYS}
            for j, r in enumerate(self.rates_s):
                if eliminated:
                    for part in (0, 1):
                        prog.lmi(lambda v, gam, P=P, part=part: eliminated_blocks(
                            full(v), P, gam, eye=batched_eye(v["X"].shape[0]))[part], local=local(g, r),
                                 margin=self.eps_l, label=f"(4.15) eliminated {part + 1}, point {g}, rate {j}")
                else:
                    prog.lmi(lambda v, gam, P=P: lmi_blocks(full(v), P, gam, eye=batched_eye(v["X"].shape[0])),
                             local=local(g, r), margin=self.eps_l, label=f"(4.15) point {g}, rate {j}")
            prog.lmi(lambda v, gam: -coupling(v["X"], v["Y"], eye=batched_eye(v["X"].shape[0])),
                     local=local(g, names=("X", "Y")), margin=self.eps_c, label=f"[X I; I Y] point {g}")
            if in_region[g]:
                for k in range(n_reg):
                    prog.lmi(lambda v, gam, P=P, k=k: region_lmis(
                        self.region, *closed_loop_lmi_matrices(full(v), P, eye=batched_eye(v["X"].shape[0]),
                                                               bmat=np.block), bmat=np.block)[k],
                             local=local(g), margin=self.eps_l, label=f"pole region {k}, point {g}")
            if with_r:
                for name, idx in (("X", 0), ("Y", 1)):
                    prog.lmi(lambda v, gam, name=name, idx=idx: v[name] - v["r"][:, idx, None, None] * np.eye(n)[None],
                             local={name: local(g, names=(name,))[name], "r": ("r", None)},
                             label=f"{name} <= r I, point {g}")
        if R is not None:
            # r <= R written as 1 - r / R >= 0: a right-hand side of 1e8 made CVXOPT's infeasibility test take
            # a near-certificate for one (GS2 at gamma 4.67, feasible)
            prog.nonneg(lambda v, gam: np.concatenate([v["r"], 1.0 - v["r"] / R], axis=1), local={"r": ("r", None)},
                        label="0 <= r <= R")
        if self.minimize_bound:
            prog.objective("r", np.full(2, 0.5))
        if options.feasibility_radius is not None:
            rad = float(options.feasibility_radius)
            names = [k for k in ("X", "Y", "Ah", "Bh", "Ch", "Dh") if k in prog.names]
            prog.second_order(lambda v, gam: np.concatenate(
                [np.full((v["X"].shape[0], 1), rad)] + [v[k].reshape(v[k].shape[0], -1) for k in names], axis=1),
                local={k: (k, None) for k in names}, label="feasibility radius")
        if not fixed_gamma:
            prog.nonneg(lambda v, gam: np.concatenate([gam[:, 0], options.gamma_max - gam[:, 0]], axis=1),
                        local={}, label="0 <= gamma <= gamma_max")
        self.data = prog.assemble()
        self.cost = prog.cost_vector()
        self.n_lmis = self.data.n_lmis
        self.n_variables = self.data.n_variables

    # ------------------------------------------------------------------ solve
    def _solver_attempts(self) -> list[tuple[str, dict[str, Any]]]:
        """(solver, settings) tried in turn when a solve fails numerically (not when it is infeasible)."""
        o = self.options
        eps = o.solver_eps
        if o.solver == "CVXOPT":
            # relative gap and residuals 10 eps: CVXOPT's dual residual stalls near 1e-6 on the GS problems
            # while gamma has converged to 1e-8 (GS2 min-gamma: 4.58228 after 35 iterations)
            # three rounds of iterative refinement of each KKT solve: with CVXOPT's default (one) the GS2
            # min-gamma solve stalls after 35 iterations (dual residual 1e-6 .. 5e-4, 100 iterations), with
            # three it converges in 32
            base = dict(abstol=eps, reltol=10 * eps, feastol=10 * eps, maxiters=o.solver_max_iter, refinement=3)
            # a stalled solve is retried with more refinement, then with the relative gap relaxed
            return [("CVXOPT", base), ("CVXOPT", dict(base, refinement=6)),
                    ("CVXOPT", dict(base, refinement=6, reltol=1e2 * eps))]
        # Clarabel: chordal decomposition off (Clarabel 0.11 panics in decomp_augment on some of these problems);
        # faer, Clarabel's supernodal LDL, 2-6x faster than qdldl here; one thread (multi-threaded faer is not
        # deterministic); then a larger static regularization, then no equilibration
        base = dict(tol_gap_abs=eps, tol_gap_rel=eps, tol_feas=eps, max_iter=o.solver_max_iter,
                    chordal_decomposition_enable=False, direct_solve_method="faer", max_threads=1)
        return [("CLARABEL", base), ("CLARABEL", dict(base, static_regularization_constant=1e-7)),
                ("CLARABEL", dict(base, equilibrate_enable=False))]

    def solve(self, gamma: float | None = None, *, stage: str) -> tuple[LPVSolution, SolveReport]:
        """One solve; ``gamma`` is required iff the problem was built with ``fixed_gamma``.

        A solve that fails numerically (an exception, or a status other than optimal / infeasible) is
        retried with the next settings of :meth:`_solver_attempts`; every attempt is counted in the report.

        Raises
        ------
        InfeasibleError
            The solver certified infeasibility.
        SolverError
            The solver failed with every setting, or stopped inaccurately with a residual above
            1e3 solver_eps gamma (or ``accept_inaccurate=False``).
        """
        from gantry.synthesis.sdp import solve_cvxopt

        o = self.options
        if self.fixed_gamma and gamma is None:
            raise DimensionError("This DesignProblem has a fixed gamma: pass gamma.")
        t0 = time.perf_counter()
        tried: list[str] = []
        res = None
        best = None
        # with the "bound" objective and CVXOPT, feasibility first (c = 0: CVXOPT converges in ~25 iterations and
        # its infeasibility verdict is reliable), then the objective (below); Clarabel solves the objective itself
        two_stage = self.minimize_bound and o.solver == "CVXOPT"
        cost = np.zeros_like(self.cost) if two_stage else self.cost
        for solver, kwargs in self._solver_attempts():
            run = solve_cvxopt if solver == "CVXOPT" else solve_clarabel
            try:
                res = run(self.data, cost, gamma=None if gamma is None else float(gamma), settings=kwargs,
                          minimize_gamma=not self.fixed_gamma)
            except (KeyboardInterrupt, SystemExit):
                raise
            except BaseException as exc:  # numerical failures, pyo3 PanicException, ArithmeticError
                tried.append(f"{type(exc).__name__}: {exc}"[:120])
                continue
            if res.status in ("optimal", "infeasible"):
                break
            tried.append(res.status)
            best = best or res              # an inaccurate stop: kept, accepted if its residual passes
            res = None
        res = res or best
        if two_stage and res is not None and res.status != "infeasible":
            res = self._bounded(res, float(gamma), tried)
        elapsed = time.perf_counter() - t0
        if res is None:
            raise SolverError(f"LPV LMI solve ({stage}) failed in {o.solver} ({len(tried)} settings tried: "
                              f"{'; '.join(tried)}).")
        if res.status in ("infeasible", "infeasible_inaccurate"):
            raise InfeasibleError(f"The LPV LMIs (4.15) are infeasible ({stage}, status {res.status}).")
        status = "optimal" if res.status == "optimal" else "optimal_inaccurate"
        gval = res.gamma
        sol = self._solution(res.x, gval)
        residual, cpl_min = self._residual(sol)
        report = SolveReport(stage=stage, variant=self.variant, status=status, gamma=gval, solve_time=elapsed,
                             iterations=res.iterations, residual=residual,
                             coupling_min_eig=cpl_min, n_variables=self.n_variables, n_lmis=self.n_lmis,
                             design_points=int(self.points.shape[0]), attempts=len(tried) + (res is not best),
                             solver=res.solver, detail="; ".join(tried))
        _log.debug("%s [%s] gamma=%.6g status=%s %.2fs residual %.2g", stage, self.variant, gval, status,
                   elapsed, residual)
        if status == "optimal_inaccurate":
            tol = 1e3 * o.solver_eps * max(1.0, gval)
            if not o.accept_inaccurate or not residual <= tol:
                raise SolverError(f"LPV LMI solve ({stage}) stopped inaccurately ({res.status}) with residual "
                                  f"{residual:.3g} (tolerance {tol:.3g}); not accepted.")
            warnings.warn(f"LPV LMI solve ({stage}): solver status {res.status!r}; residual "
                          f"{residual:.3g} passed the check.", SolverAccuracyWarning, stacklevel=3)
        return sol, report

    def _bounded(self, feasible: Any, gamma: float, tried: list[str]) -> Any:
        """The "bound" objective at a feasible gamma (CVXOPT): minimize (r_X + r_Y) / 2 over X <= r_X I, Y <= r_Y I.

        Small X and Y keep I - XY away from singular and the controller (4.17)-(4.21) moderate; the
        feasibility point of the first solve lies deep inside the set, where X reaches 1e6 (GS2) and the
        frozen loop with the 12th-order beam is unstable near x_H = 0.35 m (docs/gs_design.md, "Back-off
        objective"). CVXOPT's iterates on this objective stall before its stopping test (dual residual
        ~1e-1 after 100 iterations) and its infeasibility test fires on a feasible problem, so the solve is
        stopped at ``objective_iter`` iterations with the infeasibility test off, and its point is taken
        when our own residual passes; else the feasibility point stays.
        """
        from gantry.synthesis.sdp import solve_cvxopt

        o = self.options
        kwargs = dict(self._solver_attempts()[0][1], feastol=1e-12, maxiters=o.objective_iter)
        try:
            res = solve_cvxopt(self.data, self.cost, gamma=gamma, settings=kwargs)
        except (ArithmeticError, ValueError) as exc:
            tried.append(f"bound objective: {type(exc).__name__}")
            return feasible
        if res.status == "infeasible":
            tried.append("bound objective: infeasible verdict (ignored, feasible point kept)")
            return feasible
        residual, _ = self._residual(self._solution(res.x, gamma))
        if not residual <= 0.0:
            tried.append(f"bound objective: residual {residual:.2g} (feasible point kept)")
            return feasible
        return replace(res, status="optimal", iterations=feasible.iterations + res.iterations,
                       solve_seconds=feasible.solve_seconds + res.solve_seconds)

    def _solution(self, x: np.ndarray, gval: float) -> LPVSolution:
        n, nu, ny = self.dims
        K = len(self.bases[2])
        v = {k: a[0] for k, a in self._prog.unpack(x[None, :]).items()}
        return LPVSolution(gamma=gval, basis_X=self.bases[0], basis_Y=self.bases[1], basis_hat=self.bases[2],
                           Xk=v["X"], Yk=v["Y"], Ahk=v.get("Ah"), Bhk=v["Bh"], Chk=v["Ch"],
                           Dhk=v.get("Dh", np.zeros((K, nu, ny))), w0=self.w0, t=self.t.copy())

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
