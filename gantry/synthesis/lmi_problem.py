"""The LTI form of LMI (4.15) as one conic problem: assembly, solve, status check, margins.

:func:`solve_lmi` poses (4.15) without the rate terms (module docstring of
:mod:`gantry.synthesis.lmi`) for an already scaled plant with D22 = 0, in one
of four modes (minimize gamma; at fixed gamma minimize the condition number
of ``[X I; I Y]``, maximize its margin, or find any feasible point), solves it
with cvxpy and checks the solver status explicitly (:func:`check_status`).
The discrete-time engine (:mod:`gantry.synthesis.lmi_discrete`) shares the
solve, the status check and the variable-bound constraints.
"""

from __future__ import annotations

import time
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from gantry.errors import InfeasibleError, SolverAccuracyWarning, SolverError
from gantry.synthesis.lpv.lmis import sym
from gantry.synthesis.options import SynthesisOptions
from gantry.systems.plant import GeneralizedPlant

__all__ = ["LMISolution", "solve_lmi", "solve_conic", "check_status", "solved_values", "lmi_variables",
           "bound_constraints", "OK_STATUS", "INACCURATE_STATUS", "INFEASIBLE_STATUS"]

OK_STATUS = ("optimal",)
INACCURATE_STATUS = ("optimal_inaccurate",)
INFEASIBLE_STATUS = ("infeasible", "infeasible_inaccurate")


@dataclass(frozen=True)
class LMISolution:
    """Numerical solution of the LMIs (scaled coordinates) and its diagnostics."""

    gamma: float
    X: np.ndarray
    Y: np.ndarray
    Ah: np.ndarray
    Bh: np.ndarray
    Ch: np.ndarray
    Dh: np.ndarray
    status: str
    info: dict


def _lmi_blocks(P: GeneralizedPlant, X, Y, Ah, Bh, Ch, Dh, gamma, s=1.0):
    """The (4.15) LMI matrix (no rate terms) as a cvxpy/numpy expression.

    ``s`` multiplies the constant part (A, B1, C1, D11, gamma I): with the
    homogenized variables ``v' = s v`` this gives ``s * L(v)``.
    """
    import cvxpy as cp

    A, B1, B2, C1, C2, D11, D12, D21 = P.A, P.B1, P.B2, P.C1, P.C2, P.D11, P.D12, P.D21
    nw, nz = P.nw, P.nz
    M11 = X @ A + A.T @ X + Bh @ C2 + C2.T @ Bh.T
    M21 = Ah.T + s * A + B2 @ Dh @ C2
    M22 = A @ Y + Y @ A.T + B2 @ Ch + Ch.T @ B2.T
    M31 = (X @ B1 + Bh @ D21).T
    M32 = (s * B1 + B2 @ Dh @ D21).T
    M41 = s * C1 + D12 @ Dh @ C2
    M42 = C1 @ Y + D12 @ Ch
    M43 = s * D11 + D12 @ Dh @ D21
    gI_w = -gamma * s * np.eye(nw) if not isinstance(gamma, cp.Expression) else -gamma * np.eye(nw)
    gI_z = -gamma * s * np.eye(nz) if not isinstance(gamma, cp.Expression) else -gamma * np.eye(nz)
    rows = [[M11, M21.T, M31.T, M41.T],
            [M21, M22, M32.T, M42.T],
            [M31, M32, gI_w, M43.T],
            [M41, M42, M43, gI_z]]
    if isinstance(X, np.ndarray):
        return sym(np.block(rows))
    return sym(cp.bmat(rows))


def solve_conic(prob, options: SynthesisOptions) -> tuple[str, dict]:
    """Solve a cvxpy problem with the options' solver and tolerances; returns (status, info: iterations, times, objective)."""
    import cvxpy as cp

    kw: dict[str, Any] = {"verbose": options.verbose}
    if options.solver == "CLARABEL":
        kw.update(tol_gap_abs=options.solver_eps, tol_gap_rel=options.solver_eps,
                  tol_feas=options.solver_eps, max_iter=options.solver_max_iter)
    elif options.solver == "SCS":
        kw.update(eps=options.solver_eps, max_iters=max(options.solver_max_iter, 10000))
    t0 = time.perf_counter()
    try:
        with warnings.catch_warnings():
            # cvxpy's generic "Solution may be inaccurate" warning: the status is checked explicitly
            warnings.filterwarnings("ignore", message="Solution may be inaccurate")
            prob.solve(solver=options.solver, **kw)
    except cp.error.SolverError as exc:  # NumericalError, missing solver, ...
        raise SolverError(f"solver {options.solver} failed: {exc}") from exc
    st = prob.solver_stats
    info = {"status": prob.status, "iterations": getattr(st, "num_iters", None),
            "solve_time_s": getattr(st, "solve_time", None), "wall_time_s": time.perf_counter() - t0,
            "objective": None if prob.value is None else float(prob.value)}
    return prob.status, info


def check_status(status: str, what: str, info: dict) -> None:
    """Accept "optimal"; warn on "optimal_inaccurate" (verification decides); raise on anything else."""
    if status in OK_STATUS:
        return
    if status in INACCURATE_STATUS:
        warnings.warn(f"{what}: solver status {status!r}; the result is accepted only if it "
                      "passes the independent verification.", SolverAccuracyWarning, stacklevel=3)
        return
    if status in INFEASIBLE_STATUS:
        raise InfeasibleError(f"{what}: the LMIs are infeasible (solver status {status!r}).")
    raise SolverError(f"{what}: solver status {status!r} (iterations: {info.get('iterations')}).")


def _margins(P: GeneralizedPlant, sol_vals: dict, gamma: float, bound_X, bound_Y) -> dict:
    """LMI eigenvalue margins at a numerical solution (scaled coordinates)."""
    X, Y = sol_vals["X"], sol_vals["Y"]
    L = _lmi_blocks(P, X, Y, sol_vals["Ah"], sol_vals["Bh"], sol_vals["Ch"], sol_vals["Dh"], gamma)
    n = P.n
    Z = np.block([[X, np.eye(n)], [np.eye(n), Y]])
    out = {"lmi_max_eig": float(np.max(np.linalg.eigvalsh(L))),
           "lmi_norm": float(np.linalg.norm(L, 2)),
           "coupling_min_eig": float(np.min(np.linalg.eigvalsh(sym(Z)))),
           "coupling_max_eig": float(np.max(np.linalg.eigvalsh(sym(Z))))}
    if bound_X is not None:
        out["bound_X_min_eig"] = float(np.min(np.linalg.eigvalsh(sym(bound_X - X))))
        out["bound_Y_min_eig"] = float(np.min(np.linalg.eigvalsh(sym(bound_Y - Y))))
    return out


def bound_constraints(X, Y, bound_X, bound_Y, s) -> list:
    """``X <= s bound_X``, ``Y <= s bound_Y`` written with scalar slacks.

    ``bound_X = R D_X`` (D_X diagonal): imposed as ``X <= r_X D_X``,
    ``0 <= r_X <= s R``. The matrix constraint then has a slack of the size
    of X (not of R = 1e8), which keeps the conic problem well scaled.
    """
    import cvxpy as cp

    if bound_X is None:
        return []
    out = []
    for V, Bd in ((X, bound_X), (Y, bound_Y)):
        d = np.diag(Bd)
        R = float(np.max(d))
        r = cp.Variable(nonneg=True)
        out += [V << r * np.diag(d / R), r <= s * R]
    return out


def lmi_variables(P: GeneralizedPlant) -> tuple:
    """The cvxpy variables of the change of variables: X, Y (symmetric, n x n), A_hat, B_hat, C_hat, D_hat."""
    import cvxpy as cp

    n, nu, ny = P.n, P.nu, P.ny
    return (cp.Variable((n, n), symmetric=True), cp.Variable((n, n), symmetric=True), cp.Variable((n, n)),
            cp.Variable((n, ny)), cp.Variable((nu, n)), cp.Variable((nu, ny)))


def solved_values(prob, what: str, options: SynthesisOptions, variables: tuple, s_var: Any = None
                  ) -> tuple[str, dict, dict[str, np.ndarray], float]:
    """Solve ``prob``, check its status, and read the solution of the change of variables.

    ``variables`` are the cvxpy variables (X, Y, A_hat, B_hat, C_hat, D_hat); with the
    homogenizing scalar ``s_var`` the values are divided by it. Returns (status, info, values
    by name "X", "Y", "Ah", "Bh", "Ch", "Dh", s). Shared by the continuous and discrete engines.
    """
    X, Y, Ah, Bh, Ch, Dh = variables
    status, info = solve_conic(prob, options)
    check_status(status, what, info)
    s = 1.0 if s_var is None else float(s_var.value)
    if not s > 0 or X.value is None:
        raise SolverError(f"{what}: solver returned no usable solution (status {status!r}).")
    vals = {"X": sym(X.value) / s, "Y": sym(Y.value) / s, "Ah": Ah.value / s, "Bh": Bh.value / s,
            "Ch": Ch.value / s, "Dh": Dh.value / s}
    return status, info, vals, s


def solve_lmi(P: GeneralizedPlant, *, gamma: float | None, options: SynthesisOptions,
              bound_X: np.ndarray | None, bound_Y: np.ndarray | None,
              mode: str = "min_gamma", region: Any = None) -> LMISolution:
    """Solve the LTI form of (4.15) for a plant with D22 = 0 (already scaled).

    Parameters
    ----------
    P : GeneralizedPlant
        Plant with ``D22 = 0``, in the coordinates in which to solve.
    gamma : float or None
        ``None`` for ``mode="min_gamma"``; the fixed gamma otherwise.
    options : SynthesisOptions
    bound_X, bound_Y : ndarray or None
        Diagonal upper bounds ``X <= bound_X``, ``Y <= bound_Y`` (the
        variable bound mapped to these coordinates); ``None`` = no bound.
    mode : {"min_gamma", "min_cond", "max_margin", "feasible"}
        ``min_gamma``: minimize gamma (solve 1).
        ``min_cond``: fixed gamma, minimize the condition number kappa of
        ``[X I; I Y]`` (homogenized: ``I <= s [X I; I Y] <= kappa I`` with the
        variables scaled by s).
        ``max_margin``: fixed gamma, maximize t with ``[X I; I Y] >= t I``
        (within the bounds, which are then required).
        ``feasible``: fixed gamma, any strictly feasible point.
    region : PoleRegion, optional
        Pole region in the time units of P (already scaled), imposed with the
        same X, Y (:mod:`gantry.synthesis.pole_region`).

    Returns
    -------
    LMISolution

    Raises
    ------
    InfeasibleError, SolverError
    """
    import cvxpy as cp

    n = P.n
    eps = options.strict_margin
    N = 2 * n + P.nw + P.nz
    X, Y, Ah, Bh, Ch, Dh = lmi_variables(P)
    I = np.eye(n)
    cons = []
    s_var = None
    extra = {}
    if mode == "min_gamma":
        g = cp.Variable()
        L = _lmi_blocks(P, X, Y, Ah, Bh, Ch, Dh, g)
        cons += [L << -eps * np.eye(N), cp.bmat([[X, I], [I, Y]]) >> 0, g >= 0]
        cons += bound_constraints(X, Y, bound_X, bound_Y, 1.0)
        obj = cp.Minimize(g)
    elif mode == "min_cond":
        s_var = cp.Variable(nonneg=True)
        kappa = cp.Variable()
        extra["kappa"] = kappa
        L = _lmi_blocks(P, X, Y, Ah, Bh, Ch, Dh, float(gamma), s=s_var)
        Z = cp.bmat([[X, s_var * I], [s_var * I, Y]])
        cons += [L << -eps * np.eye(N), Z >> np.eye(2 * n), Z << kappa * np.eye(2 * n)]
        cons += bound_constraints(X, Y, bound_X, bound_Y, s_var)
        obj = cp.Minimize(kappa)
    elif mode == "max_margin":
        if bound_X is None:
            raise SolverError("max_margin mode needs variable bounds.")
        t = cp.Variable()
        extra["t"] = t
        L = _lmi_blocks(P, X, Y, Ah, Bh, Ch, Dh, float(gamma))
        cons += [L << -eps * np.eye(N), cp.bmat([[X, I], [I, Y]]) >> t * np.eye(2 * n)]
        cons += bound_constraints(X, Y, bound_X, bound_Y, 1.0)
        obj = cp.Maximize(t)
    elif mode == "feasible":
        L = _lmi_blocks(P, X, Y, Ah, Bh, Ch, Dh, float(gamma))
        cons += [L << -eps * np.eye(N), cp.bmat([[X, I], [I, Y]]) >> eps * np.eye(2 * n)]
        cons += bound_constraints(X, Y, bound_X, bound_Y, 1.0)
        obj = cp.Minimize(0)
    else:
        raise ValueError(f"unknown mode {mode!r}")
    if region is not None:
        from gantry.synthesis.pole_region import closed_loop_lmi_matrices, region_lmis

        sr = 1.0 if s_var is None else s_var
        v = {"X": X, "Y": Y, "Ah": Ah, "Bh": Bh, "Ch": Ch, "Dh": Dh}
        Pm = {"A": P.A, "B2": P.B2, "C2": P.C2}
        calX, calA = closed_loop_lmi_matrices(v, Pm, eye=np.eye, bmat=cp.bmat, s=sr)
        for M in region_lmis(region, calX, calA, bmat=cp.bmat):
            cons.append(sym(M) << -eps * np.eye(M.shape[0]))
    prob = cp.Problem(obj, cons)
    what = "LMI (4.15) minimize gamma" if gamma is None else f"LMI (4.15) [{mode}] at fixed gamma = {gamma:.6g}"
    status, info, vals, s = solved_values(prob, what, options, (X, Y, Ah, Bh, Ch, Dh), s_var)
    g_val = float(g.value) if gamma is None else float(gamma)
    info["mode"] = mode
    info.update(_margins(P, vals, g_val, bound_X, bound_Y))
    for k, v in extra.items():
        info[k] = float(v.value)
    if s_var is not None:
        info["s"] = s
    return LMISolution(gamma=g_val, status=status, info=info, **vals)
