"""Gain-scheduled LPV H-infinity synthesis, Theorem 4.3 (Apkarian-Adams), (4.15)-(4.21).

Given a gridded LPV generalized plant G(theta) (4.12) with rate bounds (4.13),
find parameter-dependent X(theta), Y(theta), A_hat, B_hat, C_hat, D_hat
(4.16), written in a basis (:mod:`gantry.synthesis.basis`; the thesis uses the
affine basis (4.29) and D_hat = 0), such that for all grid points theta_i and
all rate vertices nu_j the LMIs (4.15)

.. math::

    \\begin{bmatrix}
    \\dot X + XA + A^TX + \\hat B C_2 + C_2^T\\hat B^T & \\star & \\star & \\star\\\\
    \\hat A^T + A + B_2\\hat D C_2 & -\\dot Y + AY + YA^T + B_2\\hat C + \\hat C^TB_2^T & \\star & \\star\\\\
    (XB_1 + \\hat B D_{21})^T & (B_1 + B_2\\hat D D_{21})^T & -\\gamma I & \\star\\\\
    C_1 + D_{12}\\hat D C_2 & C_1Y + D_{12}\\hat C & D_{11} + D_{12}\\hat D D_{21} & -\\gamma I
    \\end{bmatrix} < 0,
    \\qquad
    \\begin{bmatrix} X & I\\\\ I & Y\\end{bmatrix} > 0

hold, with X_dot = sum_i (dX/dtheta_i) nu_i. Since X_dot is affine in the
rate, the two rate bounds suffice (Section 4.2.1). gamma is minimized (4.30);
a back-off solve at (1 + delta) gamma_opt conditions I - XY; the solution is
verified on a dense grid and, if it fails, the worst points are added to the
design grid (the thesis's refinement loop). The controller (4.14) is built at
any (theta, theta_dot) by (4.17)-(4.21).

Numerics (docs/gs_design.md): the LMIs are solved in scaled coordinates: a
frequency scaling s -> w0 s' (realization (A/w0, B/sqrt(w0), C/sqrt(w0), D),
which leaves X, Y unchanged; the rate bounds become nu/w0) and a diagonal
state scaling common to all grid points. ``variable_bound`` R means
X(theta_i) <= R I and Y(theta_i) <= R I in these scaled coordinates by
default (``bound_coordinates="original"``: in the plant's coordinates, the
meaning of the LTI engine's option; see docs/gs_design.md why the default
differs). Debug output: ``logging.getLogger("gantry.synthesis.lpv")``.
"""

from __future__ import annotations

import logging
import time
import warnings
from dataclasses import dataclass, replace
from typing import Any, Mapping, Sequence

import numpy as np

from gantry._validate import (require_int_at_least, require_nonnegative, require_one_of,
                              require_positive)
from gantry.errors import (InfeasibleError, ParameterError, SolverAccuracyWarning, SolverError,
                           VerificationError)
from gantry.synthesis.basis import Basis, constant_basis, polynomial_basis
from gantry.synthesis.lpv_plant import GriddedLPVPlant, PlantStack
from gantry.synthesis.plant import GeneralizedPlant

__all__ = ["LPVSynthesisOptions", "LPVSolution", "LMIVerification", "LPVSynthesisResult",
           "ControllerMatrices", "SolveReport", "hinf_lpv", "verify_lpv", "lmi_blocks",
           "FACTORIZATIONS"]

_log = logging.getLogger(__name__)

#: Factorizations I - XY = N M of (4.17) (Scherer).
FACTORIZATIONS = ("N=I-XY,M=I", "N=X-inv(Y),M=-Y", "N=-X,M=Y-inv(X)")


# --------------------------------------------------------------------- options
@dataclass(frozen=True, kw_only=True)
class LPVSynthesisOptions:
    """Options of :func:`hinf_lpv` (Theorem 4.3 on a grid).

    Parameters
    ----------
    basis : {"affine", "quadratic", "constant"} or Basis
        Basis for X, Y, A_hat, B_hat, C_hat (and D_hat). Thesis: affine (4.29).
    x_constant, y_constant : bool
        Make X (resp. Y) parameter-independent (constant basis): removes the
        theta_dot dependence of the controller when combined with the matching
        factorization (N = I resp. M = I), Section 4.2.1.
    dhat_free : bool
        If False (thesis), D_hat = 0 and thus D_K = 0 (4.21).
    variable_bound : float or None
        Feasibility radius R: X(theta_i) <= R I, Y(theta_i) <= R I at every
        design point; None = unbounded.
    bound_coordinates : {"scaled", "original"}
        Coordinates in which the bound R applies. "scaled" (default): the
        frequency- and state-scaled coordinates in which the LMIs are solved
        (data of order one). "original": the plant's own coordinates, the
        meaning of the LTI engine's ``variable_bound``; for the GS plants it
        mixes state units (N/s of the actuator against m of the beam) and
        makes the problem ill-posed (docs/gs_design.md).
    backoff : float
        delta >= 0 of the back-off solve at gamma = (1 + delta) gamma_opt
        (``backoff_objective``); 0 = return the min-gamma solution.
    backoff_objective : {"feasibility", "condition"}
        Fixed-gamma problem of the back-off / bisection solves.
        "feasibility": [X I; I Y] >= coupling_margin I, minimize the bound
        slacks (keeps X, Y small). "condition": minimize the condition number
        of [X I; I Y] (homogenized, as the LTI engine); fails on the singular
        GS problems whose solutions need a huge condition number.
    coupling_margin : float
        mu of [X I; I Y] >= mu I in the feasibility back-off (scaled coordinates).
    backoff_margin : float
        The feasibility back-off imposes L <= -backoff_margin I (scaled
        coordinates), so that (4.15) also holds between the design points.
    strict_margin : float
        L < 0 is imposed as L <= -strict_margin I in scaled coordinates.
    frequency_scale : float or None
        w0 of s -> w0 s'; None = automatic (geometric mean of the smallest and
        largest pole moduli over the design grid, poles below 1e-6 of the
        largest ignored, rounded to a power of 2).
    state_scaling : bool
        Diagonal state scaling (``balance_states`` of the grid-mean plant)
        common to all grid points.
    gamma_max : float
        Upper bound on gamma in the first solve.
    gamma_start : float
        First gamma of the bisection fallback when no min-gamma value is
        known (doubled until feasible).
    bisection_rtol : float
        Relative width hi/lo - 1 at which the gamma bisection stops.
    solver : str
        cvxpy conic solver (default "CLARABEL").
    solver_eps : float
        Requested solver accuracy.
    solver_max_iter : int
        Solver iteration limit.
    accept_inaccurate : bool
        Accept "optimal_inaccurate" (with a SolverAccuracyWarning) if the
        solution passes its own residual check; otherwise raise SolverError.
    refine_rounds : int
        Maximum number of refinement rounds after a failed dense-grid check.
    refine_points : int
        Worst dense-grid points added to the design grid per round.
    verbose : bool
        Solver output.
    """

    basis: str | Basis = "affine"
    x_constant: bool = False
    y_constant: bool = False
    dhat_free: bool = False
    variable_bound: float | None = 1e8
    bound_coordinates: str = "scaled"
    backoff: float = 0.01
    backoff_objective: str = "feasibility"
    coupling_margin: float = 1e-3
    backoff_margin: float = 1e-4
    strict_margin: float = 1e-8
    frequency_scale: float | None = None
    state_scaling: bool = True
    gamma_max: float = 1e6
    gamma_start: float = 8.0
    bisection_rtol: float = 0.02
    solver: str = "CLARABEL"
    solver_eps: float = 1e-9
    solver_max_iter: int = 500
    accept_inaccurate: bool = True
    refine_rounds: int = 6
    refine_points: int = 3
    verbose: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.basis, Basis):
            require_one_of("basis", self.basis, ["affine", "quadratic", "constant"])
        for name in ("x_constant", "y_constant", "dhat_free", "state_scaling", "accept_inaccurate", "verbose"):
            if not isinstance(getattr(self, name), bool):
                raise ParameterError(f"The '{name}' parameter must be a bool. Got {getattr(self, name)!r} instead.")
        if self.variable_bound is not None:
            require_positive("variable_bound", self.variable_bound)
        require_one_of("bound_coordinates", self.bound_coordinates, ["scaled", "original"])
        require_nonnegative("backoff", self.backoff)
        if self.backoff > 1.0:
            raise ParameterError(f"The 'backoff' parameter must lie in [0, 1]. Got {self.backoff!r} instead.")
        require_nonnegative("strict_margin", self.strict_margin)
        require_one_of("backoff_objective", self.backoff_objective, ["feasibility", "condition"])
        require_nonnegative("coupling_margin", self.coupling_margin)
        require_nonnegative("backoff_margin", self.backoff_margin)
        if self.frequency_scale is not None:
            require_positive("frequency_scale", self.frequency_scale)
        require_positive("gamma_max", self.gamma_max)
        require_positive("gamma_start", self.gamma_start)
        require_positive("bisection_rtol", self.bisection_rtol)
        require_one_of("solver", self.solver, ["CLARABEL", "SCS", "MOSEK", "CVXOPT"])
        require_positive("solver_eps", self.solver_eps)
        require_int_at_least("solver_max_iter", self.solver_max_iter, 1)
        require_int_at_least("refine_rounds", self.refine_rounds, 0)
        require_int_at_least("refine_points", self.refine_points, 1)

    def to_record(self) -> dict[str, Any]:
        """JSON-able dict of the options."""
        out: dict[str, Any] = {}
        for k in self.__dataclass_fields__:
            v = getattr(self, k)
            out[k] = v.label if isinstance(v, Basis) else v
        return out


# ------------------------------------------------------------------ records
@dataclass(frozen=True)
class ControllerMatrices:
    """State-space matrices (A_K, B_K, C_K, D_K) of (4.14) at one (theta, theta_dot)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    theta: dict[str, float]
    theta_dot: dict[str, float]
    cond_N: float
    cond_M: float

    def to_statespace(self, *, inputs: Sequence[str] | None = None, outputs: Sequence[str] | None = None):
        """A ``control.StateSpace`` of the frozen controller."""
        import control

        kw = {}
        if inputs is not None:
            kw["inputs"] = list(inputs)
        if outputs is not None:
            kw["outputs"] = list(outputs)
        return control.ss(self.A, self.B, self.C, self.D, **kw)


@dataclass(frozen=True)
class SolveReport:
    """Status of one conic solve.

    ``residual`` is our own check: the largest eigenvalue of the imposed LMIs
    (L + strict_margin I, and the bounds) at the solution, over the design
    grid (<= ~solver_eps when the constraints hold).
    """

    stage: str
    status: str
    gamma: float
    kappa: float | None
    solve_time: float
    iterations: int | None
    residual: float
    coupling_min_eig: float
    n_variables: int
    n_lmis: int


@dataclass(frozen=True)
class LPVSolution:
    """Solution (4.16) in the scaled coordinates, with the scaling to undo it.

    X(theta) = sum_k f_k(theta) Xk[k], likewise Y, Ah, Bh, Ch, Dh.
    Scaled plant: A_s = T^-1 A T / w0, B_s = T^-1 B / sqrt(w0),
    C_s = C T / sqrt(w0), D_s = D (T = diag(t)).
    """

    gamma: float
    basis_X: Basis
    basis_Y: Basis
    basis_hat: Basis
    Xk: np.ndarray
    Yk: np.ndarray
    Ahk: np.ndarray
    Bhk: np.ndarray
    Chk: np.ndarray
    Dhk: np.ndarray
    w0: float
    t: np.ndarray

    def evaluate(self, points: np.ndarray, rates: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Batched X, Y, Ah, Bh, Ch, Dh at points (G, np); X_dot, Y_dot at (points, scaled rates)."""
        P = np.atleast_2d(points)
        fX, fY, fH = (b.values(P) for b in (self.basis_X, self.basis_Y, self.basis_hat))
        out = {
            "X": np.einsum("gk,kij->gij", fX, self.Xk),
            "Y": np.einsum("gk,kij->gij", fY, self.Yk),
            "Ah": np.einsum("gk,kij->gij", fH, self.Ahk),
            "Bh": np.einsum("gk,kij->gij", fH, self.Bhk),
            "Ch": np.einsum("gk,kij->gij", fH, self.Chk),
            "Dh": np.einsum("gk,kij->gij", fH, self.Dhk),
        }
        if rates is not None:
            R = np.atleast_2d(rates)
            out["Xd"] = np.einsum("gk,kij->gij", self.basis_X.rate_values(P, R), self.Xk)
            out["Yd"] = np.einsum("gk,kij->gij", self.basis_Y.rate_values(P, R), self.Yk)
        return out

    @property
    def theta_dot_dependent(self) -> bool:
        """True if both X and Y vary with theta (then A_K depends on theta_dot for every (4.17) choice)."""
        return not (self.basis_X.is_constant or self.basis_Y.is_constant)


@dataclass(frozen=True)
class LMIVerification:
    """Dense-grid check of (4.15) at a given solution.

    Attributes
    ----------
    points : (G, n_parameters) array
        theta values checked.
    rates : (V, n_parameters) array
        Rate vertices checked (physical units).
    lmi_max_eig : (G, V) array
        Largest eigenvalue of the LMI of (4.15) (scaled coordinates); must be < 0.
    coupling_min_eig : (G,) array
        Smallest eigenvalue of [X I; I Y]; must be > 0.
    passed : bool
    worst_lmi : float
    worst_coupling : float
    elapsed : float
        Seconds for assembling and the batched eigenvalue computation.
    """

    points: np.ndarray
    rates: np.ndarray
    lmi_max_eig: np.ndarray
    coupling_min_eig: np.ndarray
    passed: bool
    worst_lmi: float
    worst_coupling: float
    elapsed: float

    def worst_points(self, k: int, *, separation: float = 0.0) -> np.ndarray:
        """Up to k violating points, worst first, at least ``separation`` apart (max-norm)."""
        score = np.maximum(self.lmi_max_eig.max(axis=1), -self.coupling_min_eig)
        chosen: list[int] = []
        for i in np.argsort(-score):
            if score[i] < 0 or len(chosen) >= k:
                break
            if all(np.max(np.abs(self.points[i] - self.points[j])) > separation for j in chosen):
                chosen.append(int(i))
        return self.points[chosen]


@dataclass(frozen=True, eq=False)
class LPVSynthesisResult:
    """Result of :func:`hinf_lpv`.

    Attributes
    ----------
    gamma : float
        Certified L2-gain bound: the gamma at which the returned solution was
        solved (back-off value) and verified on the dense grid.
    gamma_opt : float
        Minimum gamma on the (final) design grid.
    solution : LPVSolution
    plant : GriddedLPVPlant
        Final design grid (after refinement), in the coordinates the LMIs were
        posed in (``coordinates`` applied).
    solves : tuple of SolveReport
        Every conic solve, in order.
    verification : LMIVerification or None
        Dense-grid check of the returned solution (None if not requested).
    design_points : (G, n_parameters) array
    refinement_rounds : int
    options : LPVSynthesisOptions
    coordinates : PlantScaling or None
        The common transform of :func:`hinf_lpv` (None: the plant's own coordinates).
    """

    gamma: float
    gamma_opt: float
    solution: LPVSolution
    plant: GriddedLPVPlant
    solves: tuple[SolveReport, ...]
    verification: LMIVerification | None
    design_points: np.ndarray
    refinement_rounds: int
    options: LPVSynthesisOptions
    elapsed: float = 0.0
    coordinates: Any = None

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
        thd = _theta_dict(self.plant.names, theta_dot, "theta_dot")
        K = construct_controller(self.solution, self.plant, theta, {k: v / sc.omega0 for k, v in thd.items()},
                                 factorization=factorization, plant=None if plant is None else sc.apply(plant))
        A, B, C, D = sc.unscale_controller(K.A, K.B, K.C, K.D)
        return replace(K, A=A, B=B, C=C, D=D, theta_dot=thd)

    def record(self) -> dict[str, Any]:
        """JSON-able summary: gamma, solves (status, residuals), verification."""
        v = self.verification
        ok = [s for s in self.solves if s.status in ("optimal", "optimal_inaccurate") and s.gamma == self.gamma]
        final = ok[-1] if ok else None
        return {
            "gamma": self.gamma,
            "solver_status": None if final is None else final.status,
            "status": None if final is None else final.status,
            "solver_residual": None if final is None else final.residual,
            "gamma_opt": self.gamma_opt,
            "design_points": self.design_points.tolist(),
            "refinement_rounds": self.refinement_rounds,
            "solves": [s.__dict__ for s in self.solves],
            "dense_max_eig": None if v is None else v.worst_lmi,
            "dense_min_coupling_eig": None if v is None else v.worst_coupling,
            "dense_points": None if v is None else int(v.points.shape[0]),
            "dense_verification_seconds": None if v is None else v.elapsed,
            "verified": None if v is None else v.passed,
            "frequency_scale": self.solution.w0,
            "coordinates": None if self.coordinates is None else self.coordinates.to_record(),
            "options": self.options.to_record(),
            "elapsed_seconds": self.elapsed,
        }


# ------------------------------------------------------------- LMI assembly
def _T(M):
    return M.T if not isinstance(M, np.ndarray) else np.swapaxes(M, -1, -2)


def lmi_blocks(v: Mapping[str, Any], P: Mapping[str, Any], gamma: Any, *, eye=None,
               bmat=None, s: Any = 1.0) -> Any:
    """The matrix of the first LMI (4.15) (symmetric, < 0 required).

    Works for cvxpy expressions (``bmat = cvxpy.bmat``) and for batched numpy
    arrays (default, leading grid axis). ``v`` has X, Y, Xd, Yd, Ah, Bh, Ch, Dh;
    ``P`` has A, B1, B2, C1, C2, D11, D12, D21. ``s`` multiplies the terms
    free of variables (homogenization of the back-off solve).
    """
    X, Y, Xd, Yd = v["X"], v["Y"], v["Xd"], v["Yd"]
    Ah, Bh, Ch, Dh = v["Ah"], v["Bh"], v["Ch"], v["Dh"]
    A, B1, B2, C1, C2, D11, D12, D21 = (P[k] for k in ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21"))
    b11 = Xd + X @ A + _T(A) @ X + Bh @ C2 + _T(Bh @ C2)
    b21 = _T(Ah) + s * A + B2 @ Dh @ C2
    b22 = -Yd + A @ Y + Y @ _T(A) + B2 @ Ch + _T(B2 @ Ch)
    b31 = _T(X @ B1 + Bh @ D21)
    b32 = _T(s * B1 + B2 @ Dh @ D21)
    b41 = s * C1 + D12 @ Dh @ C2
    b42 = C1 @ Y + D12 @ Ch
    b43 = s * D11 + D12 @ Dh @ D21
    nw, nz = D11.shape[-1], D11.shape[-2]
    g33 = -(s * gamma) * eye(nw)
    g44 = -(s * gamma) * eye(nz)
    rows = [[b11, _T(b21), _T(b31), _T(b41)],
            [b21, b22, _T(b32), _T(b42)],
            [b31, b32, g33, _T(b43)],
            [b41, b42, b43, g44]]
    return bmat(rows)


def _np_eye_batched(G: int):
    return lambda m: np.broadcast_to(np.eye(m), (G, m, m))


def _stack_dict(S: PlantStack) -> dict[str, np.ndarray]:
    return {k: getattr(S, k) for k in ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22")}


def _scale_stack(S: PlantStack, w0: float, t: np.ndarray) -> dict[str, np.ndarray]:
    """Scaled plant matrices: A_s = T^-1 A T / w0, B_s = T^-1 B / sqrt(w0), C_s = C T / sqrt(w0)."""
    d = _stack_dict(S)
    r = np.sqrt(w0)
    ti = 1.0 / t
    return {
        "A": ti[None, :, None] * d["A"] * t[None, None, :] / w0,
        "B1": ti[None, :, None] * d["B1"] / r,
        "B2": ti[None, :, None] * d["B2"] / r,
        "C1": d["C1"] * t[None, None, :] / r,
        "C2": d["C2"] * t[None, None, :] / r,
        "D11": d["D11"], "D12": d["D12"], "D21": d["D21"], "D22": d["D22"],
    }


def _assemble_numpy(sol: LPVSolution, Ps: Mapping[str, np.ndarray], points: np.ndarray,
                    rates_scaled: np.ndarray, gamma: float) -> np.ndarray:
    """Batched LMI matrices (G, L, L) at paired (points, scaled rates)."""
    v = sol.evaluate(points, rates_scaled)
    G = points.shape[0]
    M = lmi_blocks(v, Ps, gamma, eye=_np_eye_batched(G), bmat=np.block)
    return 0.5 * (M + _T(M))


def _coupling_numpy(sol: LPVSolution, points: np.ndarray) -> np.ndarray:
    v = sol.evaluate(points)
    X, Y = v["X"], v["Y"]
    G, n = X.shape[0], X.shape[1]
    I = np.broadcast_to(np.eye(n), (G, n, n))
    M = np.block([[X, I], [I, Y]])
    return 0.5 * (M + _T(M))


# ---------------------------------------------------------------- scaling
def _auto_frequency(S: PlantStack) -> float:
    """Geometric mean of the smallest and largest relevant pole modulus over the grid, a power of 2.

    Poles below 1e-6 times the largest modulus (integrators, the near-integrator
    of W_z1 = S_d^-1 (4.31) at 4e-5 rad/s) are ignored: they would drag w0
    far below the band where the LMI data live.
    """
    mags = np.abs(np.concatenate([np.linalg.eigvals(A) for A in S.A]))
    big = float(mags.max(initial=0.0))
    if big <= 0.0 or not np.isfinite(big):
        return 1.0
    nz = mags[mags > 1e-6 * big]
    return float(np.exp2(np.round(np.log2(np.sqrt(nz.min() * big)))))


def _state_scaling(S: PlantStack, w0: float) -> np.ndarray:
    """Diagonal state scaling common to all grid points: balance the frequency-scaled mean plant.

    Uses :func:`gantry.synthesis.scaling.balance_states` (Osborne, powers of 2)
    on [A B; C 0] of the grid-mean of the frequency-scaled matrices.
    """
    from gantry.synthesis.scaling import balance_states

    r = np.sqrt(w0)
    A = np.mean(S.A, axis=0) / w0
    B = np.concatenate([np.mean(S.B1, axis=0), np.mean(S.B2, axis=0)], axis=1) / r
    C = np.concatenate([np.mean(S.C1, axis=0), np.mean(S.C2, axis=0)], axis=0) / r
    return np.asarray(balance_states(A, B, C), dtype=float)


def _resolve_bases(options: LPVSynthesisOptions, plant: GriddedLPVPlant) -> tuple[Basis, Basis, Basis]:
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
        degree = {"constant": 0, "affine": 1, "quadratic": 2}[options.basis]
        base = polynomial_basis(names, degree, center=center, scale=scale)
    const = constant_basis(names)
    bX = const if options.x_constant else base
    bY = const if options.y_constant else base
    if not base.is_constant:
        for p in plant.parameters:
            if not all(np.isfinite(p.rate_bounds)):
                raise ParameterError(f"A parameter-dependent basis needs finite rate bounds; "
                                     f"'{p.name}' has {p.rate_bounds}.")
    return bX, bY, base


# ------------------------------------------------------------------- solve
def _solve_once(plant: GriddedLPVPlant, options: LPVSynthesisOptions, w0: float, t: np.ndarray,
                bases: tuple[Basis, Basis, Basis], *, gamma_fixed: float | None, stage: str
                ) -> tuple[LPVSolution, SolveReport]:
    """One conic solve of (4.15) on the design grid.

    ``gamma_fixed = None``: minimize gamma. Otherwise the back-off solve at the
    fixed gamma minimizes the condition number kappa of [X I; I Y] over the
    grid, homogenized as in the LTI engine: all variables are multiplied by
    s > 0, the constant terms of (4.15) by s, and ``I <= s [X I; I Y] <= kappa I``.
    """
    import cvxpy as cp

    bX, bY, bH = bases
    S = plant.stacked()
    if np.any(S.D22 != 0):
        from gantry.errors import DimensionError

        raise DimensionError("hinf_lpv needs D22 = 0 (no direct feedthrough from u to y); got a nonzero D22.")
    Ps = _scale_stack(S, w0, t)
    pts = plant.points
    G = pts.shape[0]
    n, nu, ny = S.A.shape[1], S.B2.shape[2], S.C2.shape[1]
    rates_s = plant.rate_vertices / w0
    KX, KY, KH = len(bX), len(bY), len(bH)
    Xk = [cp.Variable((n, n), symmetric=True, name=f"X{k}") for k in range(KX)]
    Yk = [cp.Variable((n, n), symmetric=True, name=f"Y{k}") for k in range(KY)]
    Ahk = [cp.Variable((n, n), name=f"Ah{k}") for k in range(KH)]
    Bhk = [cp.Variable((n, ny), name=f"Bh{k}") for k in range(KH)]
    Chk = [cp.Variable((nu, n), name=f"Ch{k}") for k in range(KH)]
    Dhk = [cp.Variable((nu, ny), name=f"Dh{k}") for k in range(KH)] if options.dhat_free else None
    conditioning = gamma_fixed is not None and options.backoff_objective == "condition"
    feasibility = gamma_fixed is not None and not conditioning
    if feasibility:
        gamma = float(gamma_fixed)
        s_var = kappa = None
        sc = 1.0
    elif conditioning:
        gamma = float(gamma_fixed)
        s_var = cp.Variable(nonneg=True, name="s")
        kappa = cp.Variable(name="kappa")
        sc = s_var
    else:
        gamma = cp.Variable(name="gamma")
        s_var = kappa = None
        sc = 1.0
    fX, fY, fH = bX.values(pts), bY.values(pts), bH.values(pts)
    eps = options.strict_margin
    eps_l = max(eps, options.backoff_margin) if feasibility else eps

    def comb(f: np.ndarray, Vs: list) -> Any:
        terms = [float(c) * V for c, V in zip(f, Vs) if c != 0.0]
        return sum(terms[1:], terms[0]) if terms else None

    R = options.variable_bound
    rX = rY = None
    if options.bound_coordinates == "original":
        # X_orig = T^-1 X_s T^-1 <= R I  <=>  X_s <= R T^2 ;  Y_orig = T Y_s T <= R I  <=>  Y_s <= R T^-2
        bdX, bdY = t ** 2, t ** -2
    else:
        bdX = bdY = np.ones(t.size)
    if R is not None:
        rX, rY = cp.Variable(nonneg=True, name="rX"), cp.Variable(nonneg=True, name="rY")
    cons: list = []
    n_lmis = 0
    Zn = np.zeros((n, n))
    for g in range(G):
        P = {k: Ps[k][g] for k in ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21")}
        X = comb(fX[g], Xk)
        Y = comb(fY[g], Yk)
        X = Zn if X is None else X
        Y = Zn if Y is None else Y
        Ah, Bh, Ch = comb(fH[g], Ahk), comb(fH[g], Bhk), comb(fH[g], Chk)
        Dh = comb(fH[g], Dhk) if Dhk is not None else None
        Dh = np.zeros((nu, ny)) if Dh is None else Dh
        for r in rates_s:
            dX = bX.rate_values(pts[g:g + 1], r[None, :])[0]
            dY = bY.rate_values(pts[g:g + 1], r[None, :])[0]
            Xd = comb(dX, Xk)
            Yd = comb(dY, Yk)
            v = {"X": X, "Y": Y, "Xd": Zn if Xd is None else Xd, "Yd": Zn if Yd is None else Yd,
                 "Ah": Ah, "Bh": Bh, "Ch": Ch, "Dh": Dh}
            M = lmi_blocks(v, P, gamma, eye=np.eye, bmat=cp.bmat, s=sc)
            L = M.shape[0]
            cons.append(0.5 * (M + M.T) << -eps_l * np.eye(L))
            n_lmis += 1
        I = np.eye(n)
        Cpl = cp.bmat([[X, sc * I], [sc * I, Y]])
        Cpl = 0.5 * (Cpl + Cpl.T)
        if conditioning:
            cons += [Cpl >> np.eye(2 * n), Cpl << kappa * np.eye(2 * n)]
        elif feasibility:
            cons.append(Cpl >> options.coupling_margin * np.eye(2 * n))
        else:
            cons.append(Cpl >> eps * np.eye(2 * n))
        n_lmis += 1
        if R is not None:
            cons += [X << rX * np.diag(bdX / np.max(bdX)), Y << rY * np.diag(bdY / np.max(bdY))]
    if R is not None:
        cons += [rX <= sc * R * float(np.max(bdX)), rY <= sc * R * float(np.max(bdY))]
    if conditioning:
        objective = cp.Minimize(kappa)
    elif feasibility:
        objective = cp.Minimize((rX + rY) / (2.0 * R)) if R is not None else cp.Minimize(0)
    else:
        cons += [gamma <= options.gamma_max, gamma >= 0]
        objective = cp.Minimize(gamma)
    prob = cp.Problem(objective, cons)
    kwargs: dict[str, Any] = {}
    if options.solver == "CLARABEL":
        # chordal decomposition off: Clarabel 0.11 panics in decomp_augment on some of these problems
        kwargs = dict(tol_gap_abs=options.solver_eps, tol_gap_rel=options.solver_eps,
                      tol_feas=options.solver_eps, max_iter=options.solver_max_iter,
                      chordal_decomposition_enable=False)
    elif options.solver == "SCS":
        kwargs = dict(eps=options.solver_eps, max_iters=options.solver_max_iter)
    t0 = time.perf_counter()
    try:
        prob.solve(solver=options.solver, verbose=options.verbose, **kwargs)
    except (KeyboardInterrupt, SystemExit):
        raise
    except BaseException as exc:  # cvxpy SolverError, numerical failures, pyo3 PanicException
        raise SolverError(f"LPV LMI solve ({stage}) failed in {options.solver}: {exc}") from exc
    elapsed = time.perf_counter() - t0
    status = str(prob.status)
    if status in ("infeasible", "infeasible_inaccurate"):
        raise InfeasibleError(f"The LPV LMIs (4.15) are infeasible ({stage}, status {status}).")
    if status not in ("optimal", "optimal_inaccurate"):
        raise SolverError(f"LPV LMI solve ({stage}) ended with status {status!r}.")
    gval = float(gamma_fixed) if gamma_fixed is not None else float(gamma.value)
    sv = float(s_var.value) if conditioning else 1.0
    if not sv > 0:
        raise SolverError(f"LPV LMI solve ({stage}): homogenization factor s = {sv} is not positive.")

    def val(Vs: list | None, shape: tuple[int, ...]) -> np.ndarray:
        if Vs is None:
            return np.zeros((KH,) + shape)
        # a basis term that enters no constraint (e.g. f_k = 0 at every grid point) has no value: 0
        return np.stack([np.zeros(V.shape) if V.value is None else np.asarray(V.value, dtype=float)
                         for V in Vs]) / sv

    Xv, Yv = val(Xk, (n, n)), val(Yk, (n, n))
    sol = LPVSolution(gamma=gval, basis_X=bX, basis_Y=bY, basis_hat=bH,
                      Xk=0.5 * (Xv + np.swapaxes(Xv, 1, 2)), Yk=0.5 * (Yv + np.swapaxes(Yv, 1, 2)),
                      Ahk=val(Ahk, (n, n)), Bhk=val(Bhk, (n, ny)), Chk=val(Chk, (nu, n)),
                      Dhk=val(Dhk, (nu, ny)), w0=w0, t=t.copy())
    # own residual check on the design grid (unhomogenized, i.e. divided by s)
    V = rates_s.shape[0]
    Pg = {k: np.repeat(Ps[k], V, axis=0) for k in Ps}
    Lm = _assemble_numpy(sol, Pg, np.repeat(pts, V, axis=0), np.tile(rates_s, (G, 1)), gval)
    lmi_res = float(np.max(np.linalg.eigvalsh(Lm)[:, -1] + eps_l / sv))
    cpl_min = float(np.min(np.linalg.eigvalsh(_coupling_numpy(sol, pts))[:, 0]))
    residual = max(lmi_res, -cpl_min)
    n_var = sum(int(np.prod(v.shape)) for v in prob.variables())
    _log.debug("%s gamma=%.6g status=%s total %.2fs solver %s", stage, gval, status, elapsed,
               getattr(prob.solver_stats, "solve_time", None))
    report = SolveReport(stage=stage, status=status, gamma=gval,
                         kappa=float(kappa.value) if conditioning else None, solve_time=elapsed,
                         iterations=getattr(prob.solver_stats, "num_iters", None),
                         residual=residual, coupling_min_eig=cpl_min, n_variables=n_var, n_lmis=n_lmis)
    if status == "optimal_inaccurate":
        tol = 1e3 * options.solver_eps * max(1.0, gval)
        if not options.accept_inaccurate or residual > tol:
            raise SolverError(f"LPV LMI solve ({stage}) returned 'optimal_inaccurate' with residual "
                              f"{residual:.3g} (tolerance {tol:.3g}); not accepted.")
        warnings.warn(f"LPV LMI solve ({stage}): solver status 'optimal_inaccurate'; residual "
                      f"{residual:.3g} passed the check.", SolverAccuracyWarning, stacklevel=3)
    return sol, report


def verify_lpv(solution: LPVSolution, plant: GriddedLPVPlant, *, gamma: float | None = None) -> LMIVerification:
    """Insert a solution into (4.15) on every point of ``plant``'s grid (batched eigvalsh).

    Parameters
    ----------
    solution : LPVSolution
    plant : GriddedLPVPlant
        The verification grid (e.g. x_H in 0.2:0.001:0.6) with its rate bounds.
    gamma : float, optional
        Bound to check (default ``solution.gamma``).

    Returns
    -------
    LMIVerification
        Passed iff every LMI max eigenvalue < 0 and every coupling eigenvalue > 0.
    """
    t0 = time.perf_counter()
    g = solution.gamma if gamma is None else float(gamma)
    S = plant.stacked()
    Ps = _scale_stack(S, solution.w0, solution.t)
    pts = plant.points
    rates = plant.rate_vertices
    V = rates.shape[0]
    G = pts.shape[0]
    Pg = {k: np.repeat(Ps[k], V, axis=0) for k in Ps}
    pts_r = np.repeat(pts, V, axis=0)
    rts_r = np.tile(rates / solution.w0, (G, 1))
    Lm = _assemble_numpy(solution, Pg, pts_r, rts_r, g)
    lmi = np.linalg.eigvalsh(Lm)[:, -1].reshape(G, V)
    cpl = np.linalg.eigvalsh(_coupling_numpy(solution, pts))[:, 0]
    worst_l, worst_c = float(lmi.max()), float(cpl.min())
    return LMIVerification(points=pts, rates=rates, lmi_max_eig=lmi, coupling_min_eig=cpl,
                           passed=bool(worst_l < 0 and worst_c > 0), worst_lmi=worst_l,
                           worst_coupling=worst_c, elapsed=time.perf_counter() - t0)


def _failed_report(stage: str, gamma: float, exc: Exception) -> SolveReport:
    status = "infeasible" if isinstance(exc, InfeasibleError) else "solver_error"
    _log.debug("%s gamma=%.6g: %s", stage, gamma, exc)
    return SolveReport(stage=stage, status=status, gamma=float(gamma), kappa=None, solve_time=float("nan"),
                       iterations=None, residual=float("nan"), coupling_min_eig=float("nan"),
                       n_variables=0, n_lmis=0)


def _minimize_gamma(design: GriddedLPVPlant, options: LPVSynthesisOptions, w0: float, t: np.ndarray,
                    bases: tuple[Basis, Basis, Basis], solves: list[SolveReport], rounds: int
                    ) -> tuple[LPVSolution, float]:
    """gamma_opt and the (back-off, conditioned) solution on the design grid.

    1. minimize gamma directly; 2. condition at (1 + backoff) gamma_opt.
    Singular problems (D12 = 0, all GS designs) often make the interior-point
    method stall on step 1 (gamma decreases ever more slowly as X, Y approach
    the variable bound). Then gamma is found by geometric bisection on the
    fixed-gamma conditioning problem, to the relative tolerance
    ``options.bisection_rtol``; ``gamma_opt`` is then the largest gamma
    found infeasible (a lower bracket).
    """
    lo = 0.0
    try:
        sol1, rep1 = _solve_once(design, options, w0, t, bases, gamma_fixed=None, stage=f"min-gamma[{rounds}]")
        solves.append(rep1)
        g_opt = sol1.gamma
        if options.backoff == 0:
            return sol1, g_opt
        g_b = (1.0 + options.backoff) * g_opt
        try:
            sol_b, rep_b = _solve_once(design, options, w0, t, bases, gamma_fixed=g_b, stage=f"backoff[{rounds}]")
            solves.append(rep_b)
            return sol_b, g_opt
        except (InfeasibleError, SolverError) as exc:
            solves.append(_failed_report(f"backoff[{rounds}]", g_b, exc))
            lo = g_b
    except SolverError as exc:
        solves.append(_failed_report(f"min-gamma[{rounds}]", float("nan"), exc))
    # bisection on the conditioning problem
    best: LPVSolution | None = None
    growth = 1.0 + max(4.0 * options.bisection_rtol, 0.05) if lo > 0 else 2.0
    hi = lo * growth if lo > 0 else options.gamma_start
    while best is None:
        if hi > options.gamma_max:
            raise InfeasibleError(f"The LPV LMIs (4.15) have no solution with gamma <= gamma_max = "
                                  f"{options.gamma_max:g} (design grid of {design.size} points).")
        try:
            best, rep = _solve_once(design, options, w0, t, bases, gamma_fixed=hi, stage=f"bisect[{rounds}]")
            solves.append(rep)
        except (InfeasibleError, SolverError) as exc:
            solves.append(_failed_report(f"bisect[{rounds}]", hi, exc))
            lo, hi = hi, growth * hi
            growth = growth ** 2
    while lo <= 0 or hi / lo - 1.0 > options.bisection_rtol:
        mid = 0.5 * hi if lo <= 0 else float(np.sqrt(lo * hi))
        if lo <= 0 and mid < 1e-3:
            break
        try:
            cand, rep = _solve_once(design, options, w0, t, bases, gamma_fixed=mid, stage=f"bisect[{rounds}]")
            solves.append(rep)
            best, hi = cand, mid
        except (InfeasibleError, SolverError) as exc:
            solves.append(_failed_report(f"bisect[{rounds}]", mid, exc))
            lo = mid
    return best, lo


def hinf_lpv(plant: GriddedLPVPlant, *, options: LPVSynthesisOptions | None = None,
             verify_grid: Mapping[str, Sequence[float]] | None = None,
             on_failure: str = "refine", coordinates: Any = None) -> LPVSynthesisResult:
    """Minimize gamma subject to Theorem 4.3's LMIs (4.15) on the grid of ``plant`` (4.30).

    Parameters
    ----------
    plant : GriddedLPVPlant
        Design grid Theta x Theta_d, e.g. x_H in {0.18, 0.2, ..., 0.65} and the
        rate bounds {-3.5, 3.5} m/s (4.30).
    options : LPVSynthesisOptions, optional
    verify_grid : mapping name -> points, optional
        Dense verification grid (needs ``plant.evaluator``); None = no check.
    on_failure : {"refine", "raise"}
        On a failed dense-grid check: add the worst points to the design grid
        and solve again (up to ``options.refine_rounds``), or raise.
    coordinates : PlantScaling, optional
        One common norm-preserving transform applied to every grid plant
        (:meth:`GriddedLPVPlant.transformed`) before the LMIs are posed; the
        variable bound, residuals and dense-grid eigenvalues are then in these
        coordinates, and :meth:`LPVSynthesisResult.controller` maps the
        controller back to the plant's own units.

    Returns
    -------
    LPVSynthesisResult

    Raises
    ------
    InfeasibleError, SolverError
        From the conic solves.
    VerificationError
        If the dense-grid check still fails after the refinement rounds.
    """
    t_start = time.perf_counter()
    options = options or LPVSynthesisOptions()
    require_one_of("on_failure", on_failure, ["refine", "raise"])
    if coordinates is not None:
        plant = plant.transformed(coordinates)
    bases = _resolve_bases(options, plant)
    S = plant.stacked()
    w0 = options.frequency_scale or _auto_frequency(S)
    t = _state_scaling(S, w0) if options.state_scaling else np.ones(S.A.shape[1])
    dense = plant.resample(verify_grid) if verify_grid is not None else None
    solves: list[SolveReport] = []
    design = plant
    rounds = 0
    g_prev: float | None = None
    while True:
        sol = None
        if g_prev is not None:
            # refinement round: first try the previous (verified-elsewhere) gamma on the refined grid
            try:
                sol, rep = _solve_once(design, options, w0, t, bases, gamma_fixed=g_prev, stage=f"refine[{rounds}]")
                solves.append(rep)
            except (InfeasibleError, SolverError) as exc:
                solves.append(_failed_report(f"refine[{rounds}]", g_prev, exc))
                sol = None
        if sol is None:
            sol, gamma_opt = _minimize_gamma(design, options, w0, t, bases, solves, rounds)
        g_prev = sol.gamma
        ver = verify_lpv(sol, dense) if dense is not None else None
        if ver is not None:
            k = int(np.argmax(ver.lmi_max_eig.max(axis=1)))
            _log.debug("round %d: gamma %.5g, dense max eig %.3g at %s, min coupling %.3g; design grid %s",
                       rounds, sol.gamma, ver.worst_lmi, ver.points[k].tolist(), ver.worst_coupling,
                       design.points.ravel().tolist())
        if ver is None or ver.passed:
            break
        if on_failure == "raise" or rounds >= options.refine_rounds:
            raise VerificationError(
                f"Dense-grid verification of (4.15) failed after {rounds} refinement round(s): "
                f"max LMI eigenvalue {ver.worst_lmi:.3g} (must be < 0), min coupling eigenvalue "
                f"{ver.worst_coupling:.3g} (must be > 0).")
        span = np.array([np.ptp(dense.grid[nm]) for nm in dense.names])
        worst = ver.worst_points(options.refine_points, separation=float(0.05 * span.min()))
        new_grid = {}
        for j, name in enumerate(design.names):
            new_grid[name] = np.unique(np.concatenate([design.grid[name], worst[:, j]]))
        design = design.resample(new_grid)
        rounds += 1
    return LPVSynthesisResult(gamma=sol.gamma, gamma_opt=gamma_opt, solution=sol, plant=design,
                              solves=tuple(solves), verification=ver, design_points=design.points,
                              refinement_rounds=rounds, options=options,
                              elapsed=time.perf_counter() - t_start, coordinates=coordinates)


# --------------------------------------------------------- construction
def _theta_dict(names: Sequence[str], value: Mapping[str, float] | float, what: str) -> dict[str, float]:
    if isinstance(value, Mapping):
        missing = [n for n in names if n not in value]
        if missing:
            raise ParameterError(f"{what} must give {list(names)}; missing {missing}.")
        return {n: float(value[n]) for n in names}
    if len(names) != 1:
        raise ParameterError(f"{what}: give a mapping for the parameters {list(names)}.")
    return {names[0]: float(value)}


def construct_controller(solution: LPVSolution, lpv: GriddedLPVPlant, theta: Mapping[str, float] | float,
                         theta_dot: Mapping[str, float] | float = 0.0, *,
                         factorization: str = "N=I-XY,M=I",
                         plant: GeneralizedPlant | None = None) -> ControllerMatrices:
    """Controller (4.14) at (theta, theta_dot) by (4.17)-(4.21).

    .. math::

        A_K = N^{-1}(X\\dot Y + N\\dot M + \\hat A - X(A - B_2\\hat D C_2)Y
              - \\hat B C_2 Y - X B_2 \\hat C) M^{-1},\\quad
        B_K = N^{-1}(\\hat B - X B_2 \\hat D),\\quad
        C_K = (\\hat C - \\hat D C_2 Y) M^{-1},\\quad D_K = \\hat D,

    computed in the scaled coordinates and returned in physical time units
    (A_K * w0, B_K * sqrt(w0), C_K * sqrt(w0)).
    """
    require_one_of("factorization", factorization, FACTORIZATIONS)
    names = lpv.names
    th = _theta_dict(names, theta, "theta")
    thd = _theta_dict(names, theta_dot, "theta_dot")
    P = plant if plant is not None else lpv.evaluate(**th)
    w0, t = solution.w0, solution.t
    S = PlantStack(*(getattr(P, k)[None] for k in ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21", "D22")))
    Ps = {k: v[0] for k, v in _scale_stack(S, w0, t).items()}
    pt = np.array([[th[n] for n in names]])
    rt = np.array([[thd[n] for n in names]]) / w0
    v = {k: a[0] for k, a in solution.evaluate(pt, rt).items()}
    X, Y, Xd, Yd = v["X"], v["Y"], v["Xd"], v["Yd"]
    Ah, Bh, Ch, Dh = v["Ah"], v["Bh"], v["Ch"], v["Dh"]
    A, B2, C2 = Ps["A"], Ps["B2"], Ps["C2"]
    n = A.shape[0]
    I = np.eye(n)
    if factorization == "N=I-XY,M=I":
        N, M, Md = I - X @ Y, I, np.zeros((n, n))
    elif factorization == "N=X-inv(Y),M=-Y":
        N, M, Md = X - np.linalg.inv(Y), -Y, -Yd
    else:
        Xi = np.linalg.inv(X)
        N, M, Md = -X, Y - Xi, Yd + Xi @ Xd @ Xi
    inner = X @ Yd + N @ Md + Ah - X @ (A - B2 @ Dh @ C2) @ Y - Bh @ C2 @ Y - X @ B2 @ Ch
    AK = np.linalg.solve(N, inner) @ np.linalg.inv(M)
    BK = np.linalg.solve(N, Bh - X @ B2 @ Dh)
    CK = (Ch - Dh @ C2 @ Y) @ np.linalg.inv(M)
    DK = Dh.copy()
    r = np.sqrt(w0)
    return ControllerMatrices(A=np.ascontiguousarray(AK * w0), B=np.ascontiguousarray(BK * r),
                              C=np.ascontiguousarray(CK * r), D=np.ascontiguousarray(DK),
                              theta=th, theta_dot=thd, cond_N=float(np.linalg.cond(N)),
                              cond_M=float(np.linalg.cond(M)))
