"""Discrete-time H-infinity synthesis by LMIs: the discrete bounded real lemma (Section 3.5 done at design time).

Instead of designing a continuous controller and discretizing it (3.14), the
generalized plant is discretized and a discrete controller synthesized
directly. For a discrete plant

.. math::

    x_{k+1} = A x_k + B_1 w_k + B_2 u_k, \\quad z_k = C_1 x_k + D_{11} w_k + D_{12} u_k, \\quad
    y_k = C_2 x_k + D_{21} w_k + D_{22} u_k

and a controller (A_K, B_K, C_K, D_K) the closed loop (4.3) (same algebra as in
continuous time) is stable with ||T_zw||_inf < gamma iff (discrete bounded real
lemma) there is P > 0 with

.. math::

    \\begin{bmatrix} P & P A_{cl} & P B_{cl} & 0 \\\\ \\star & P & 0 & C_{cl}^T \\\\
    \\star & \\star & \\gamma I & D_{cl}^T \\\\ \\star & \\star & \\star & \\gamma I \\end{bmatrix} > 0 .

The congruence with diag(Pi_1, Pi_1, I, I), P Pi_1 = Pi_2, Pi_1 = [Y I; M^T 0],
Pi_2 = [I X; 0 N^T], and the change of variables of
:mod:`gantry.synthesis.lmi` (Gahinet-Apkarian; Scherer, Gahinet and Chilali
1997, discrete case),

.. math::

    \\hat A = N A_K M^T + N B_K C_2 Y + X B_2 C_K M^T + X (A + B_2 D_K C_2) Y,\\;
    \\hat B = N B_K + X B_2 D_K,\\; \\hat C = C_K M^T + D_K C_2 Y,\\; \\hat D = D_K,

give the LMI in (gamma, X, Y, A^, B^, C^, D^)

.. math::

    \\begin{bmatrix}
    Y & I & AY + B_2\\hat C & A + B_2\\hat D C_2 & B_1 + B_2 \\hat D D_{21} & 0 \\\\
    I & X & \\hat A & XA + \\hat B C_2 & X B_1 + \\hat B D_{21} & 0 \\\\
    \\star & \\star & Y & I & 0 & (C_1 Y + D_{12}\\hat C)^T \\\\
    \\star & \\star & I & X & 0 & (C_1 + D_{12}\\hat D C_2)^T \\\\
    \\star & \\star & 0 & 0 & \\gamma I & (D_{11} + D_{12}\\hat D D_{21})^T \\\\
    0 & 0 & \\star & \\star & \\star & \\gamma I \\end{bmatrix} > 0,

and the controller follows from the same reconstruction as in continuous time
(:func:`gantry.synthesis.lmi.reconstruct_controller`, N M^T = I - XY).

Pipeline (as :func:`gantry.synthesis.lmi.hinf_lmi`, without the frequency
scaling, which has no discrete counterpart): D22 = 0 for the synthesis
(restored by :func:`gantry.synthesis.verify.absorb_D22`); state balancing and
u/y normalization (:func:`gantry.synthesis.scaling.compute_scaling` with
omega0 = 1); solve 1: minimize gamma (gamma normalized to about 1 by
re-solving); solve 2 at (1 + backoff) gamma_opt: minimize the condition number
of [X I; I Y]; reconstruct, unscale, verify with :func:`check_discrete_controller`
(spectral radius of A_cl < 1 and the discrete H-inf norm,
:func:`gantry.analysis.norms.hinf_norm_discrete`, at most (1 + verify_tol)
gamma), escalating the back-off if no controller passes.
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gantry.analysis.norms import hinf_norm_discrete
from gantry.errors import InfeasibleError, SolverAccuracyWarning, SolverError, VerificationError
from gantry.synthesis.lmi import checked_inputs, reconstruct_and_check
from gantry.synthesis.lmi_problem import LMISolution, bound_constraints, lmi_variables, solved_values
from gantry.synthesis.lpv.lmis import sym
from gantry.synthesis.options import SynthesisOptions
from gantry.systems.plant import GeneralizedPlant
from gantry.synthesis.scaling import PlantScaling, compute_scaling
from gantry.synthesis.verify import HinfResult
from gantry.systems.lft import closed_loop_matrices

__all__ = ["hinf_lmi_discrete", "check_discrete_controller", "DiscreteVerificationReport", "discrete_lmi_matrix"]


@dataclass(frozen=True)
class DiscreteVerificationReport:
    """Independent check of a discrete controller on a discrete plant.

    Attributes
    ----------
    closed_loop_poles : ndarray
        Eigenvalues of A_cl (z-plane).
    spectral_radius : float
        max |z| (< 1: stable).
    closed_loop_stable : bool
    hinf_norm : float
        Discrete closed-loop H-inf norm (inf if unstable).
    peak_frequency : float
        Where it is attained, as omega T in [0, pi] (rad per sample).
    gamma, tol : float
        The bound verified and the relative tolerance.
    reconstruction_cond : float
    passed : bool
    failures : tuple of str
    """

    closed_loop_poles: np.ndarray
    spectral_radius: float
    closed_loop_stable: bool
    hinf_norm: float
    peak_frequency: float
    gamma: float
    tol: float
    reconstruction_cond: float = math.nan
    passed: bool = True
    failures: tuple[str, ...] = field(default_factory=tuple)

    def to_record(self) -> dict:
        """JSON-able dict."""
        f = lambda x: float(x) if math.isfinite(float(x)) else str(float(x))  # noqa: E731
        return {"closed_loop_poles": {"real": self.closed_loop_poles.real.tolist(),
                                      "imag": self.closed_loop_poles.imag.tolist()},
                "spectral_radius": float(self.spectral_radius), "closed_loop_stable": bool(self.closed_loop_stable),
                "hinf_norm": f(self.hinf_norm), "peak_frequency": f(self.peak_frequency), "gamma": float(self.gamma),
                "tol": float(self.tol), "reconstruction_cond": f(self.reconstruction_cond), "passed": bool(self.passed),
                "failures": list(self.failures)}


def check_discrete_controller(P: GeneralizedPlant, K: Any, *, gamma: float, tol: float = 0.02,
                              reconstruction_cond: float | None = None,
                              max_cond: float | None = None) -> DiscreteVerificationReport:
    """Check a discrete controller K on the discrete plant P (no exception; see the report's ``failures``).

    Closed loop (4.3) stable (spectral radius < 1) and its discrete H-inf norm at
    most ``(1 + tol) gamma``; optionally the reconstruction condition number at most ``max_cond``.
    """
    Acl, Bcl, Ccl, Dcl = closed_loop_matrices(P, K)
    poles = np.linalg.eigvals(Acl) if Acl.size else np.zeros(0, dtype=complex)
    rho = float(np.max(np.abs(poles))) if poles.size else 0.0
    failures = []
    if not rho < 1.0:
        failures.append(f"closed loop unstable: spectral radius {rho:.6g} >= 1")
        norm, w_pk = math.inf, math.nan
    else:
        norm, w_pk = hinf_norm_discrete((Acl, Bcl, Ccl, Dcl))
        if not norm <= (1.0 + tol) * gamma:
            failures.append(f"closed-loop discrete H-inf norm {norm:.6g} exceeds (1 + {tol:g}) * gamma = "
                            f"{(1.0 + tol) * gamma:.6g}")
    rc = math.nan if reconstruction_cond is None else float(reconstruction_cond)
    if max_cond is not None and reconstruction_cond is not None and not rc <= max_cond:
        failures.append(f"reconstruction condition number {rc:.3g} exceeds max_cond = {max_cond:.3g}")
    return DiscreteVerificationReport(closed_loop_poles=poles, spectral_radius=rho, closed_loop_stable=rho < 1.0,
                                      hinf_norm=float(norm), peak_frequency=float(w_pk), gamma=float(gamma),
                                      tol=float(tol), reconstruction_cond=rc, passed=not failures,
                                      failures=tuple(failures))


def discrete_lmi_matrix(P: GeneralizedPlant, X, Y, Ah, Bh, Ch, Dh, gamma, s=1.0):
    """The LMI matrix of the module docstring (must be > 0) as a cvxpy or numpy expression.

    ``s`` multiplies its constant part (the identity blocks, A, B1, C1, D11 and
    gamma I): with homogenized variables ``v' = s v`` it equals ``s * L(v)``.
    """
    import cvxpy as cp

    A, B1, B2, C1, C2, D11, D12, D21 = P.A, P.B1, P.B2, P.C1, P.C2, P.D11, P.D12, P.D21
    n, nw, nz = P.n, P.nw, P.nz
    expr = not isinstance(X, np.ndarray)
    I = np.eye(n)
    sI = s * I
    Z = lambda r, c: np.zeros((r, c))  # noqa: E731
    G = gamma * np.eye(nw) if expr and isinstance(gamma, cp.Expression) else gamma * s * np.eye(nw)
    Gz = gamma * np.eye(nz) if expr and isinstance(gamma, cp.Expression) else gamma * s * np.eye(nz)
    R11 = A @ Y + B2 @ Ch
    R12 = s * A + B2 @ Dh @ C2
    R21 = Ah
    R22 = X @ A + Bh @ C2
    W1 = s * B1 + B2 @ Dh @ D21
    W2 = X @ B1 + Bh @ D21
    V1 = C1 @ Y + D12 @ Ch
    V2 = s * C1 + D12 @ Dh @ C2
    Dcl = s * D11 + D12 @ Dh @ D21
    rows = [[Y, sI, R11, R12, W1, Z(n, nz)],
            [sI, X, R21, R22, W2, Z(n, nz)],
            [R11.T, R21.T, Y, sI, Z(n, nw), V1.T],
            [R12.T, R22.T, sI, X, Z(n, nw), V2.T],
            [W1.T, W2.T, Z(nw, n), Z(nw, n), G, Dcl.T],
            [Z(nz, n), Z(nz, n), V1, V2, Dcl, Gz]]
    if not expr:
        return sym(np.block(rows))
    return sym(cp.bmat(rows))


def _solve_discrete(P: GeneralizedPlant, *, gamma: float | None, options: SynthesisOptions,
                    mode: str, bounded: bool = True) -> LMISolution:
    """One solve: ``mode="min_gamma"`` (minimize gamma) or ``"min_cond"`` (fixed gamma, minimize cond [X I; I Y]).

    ``bounded``: impose ``X, Y <= options.variable_bound I`` (if a bound is set).
    """
    import cvxpy as cp

    n = P.n
    N = 4 * n + P.nw + P.nz
    eps = options.strict_margin
    X, Y, Ah, Bh, Ch, Dh = lmi_variables(P)
    R = options.variable_bound if bounded else None
    bound = None if R is None else R * np.eye(n)   # X, Y <= R I, imposed with scalar slacks
    info_extra: dict[str, Any] = {}
    if mode == "min_gamma":
        g = cp.Variable()
        L = discrete_lmi_matrix(P, X, Y, Ah, Bh, Ch, Dh, g)
        cons = [L >> eps * np.eye(N), g >= 0]
        cons += bound_constraints(X, Y, bound, bound, 1.0)
        obj = cp.Minimize(g)
        s_var = None
    else:
        s_var = cp.Variable(nonneg=True)
        kappa = cp.Variable()
        L = discrete_lmi_matrix(P, X, Y, Ah, Bh, Ch, Dh, float(gamma), s=s_var)
        Zc = cp.bmat([[X, s_var * np.eye(n)], [s_var * np.eye(n), Y]])
        cons = [L >> eps * np.eye(N), Zc >> np.eye(2 * n), Zc << kappa * np.eye(2 * n)]
        cons += bound_constraints(X, Y, bound, bound, s_var)
        obj = cp.Minimize(kappa)
        info_extra["kappa"] = kappa
    prob = cp.Problem(obj, cons)
    what = ("discrete LMI minimize gamma" if mode == "min_gamma"
            else f"discrete LMI [{mode}] at fixed gamma = {gamma:.6g}")
    status, info, vals, _ = solved_values(prob, what, options, (X, Y, Ah, Bh, Ch, Dh), s_var)
    g_val = float(g.value) if mode == "min_gamma" else float(gamma)
    Lnum = discrete_lmi_matrix(P, vals["X"], vals["Y"], vals["Ah"], vals["Bh"], vals["Ch"], vals["Dh"], g_val)
    info.update({"mode": mode, "lmi_min_eig": float(np.min(np.linalg.eigvalsh(Lnum)))})
    for k, v in info_extra.items():
        info[k] = float(v.value)
    return LMISolution(gamma=g_val, status=status, info=info, **vals)


def _norm_XY(sol: LMISolution) -> float:
    """max(lambda_max(X), lambda_max(Y)) of a solution (scaled coordinates)."""
    return max(float(np.max(np.linalg.eigvalsh(sol.X))), float(np.max(np.linalg.eigvalsh(sol.Y))))


def _controller(P: GeneralizedPlant, P0s: GeneralizedPlant, scaling: PlantScaling, sol: LMISolution,
                gamma: float, opts: SynthesisOptions, entry: dict):
    """:func:`~gantry.synthesis.lmi.reconstruct_and_check` with the discrete check (and its spectral radius)."""
    def check(K, cond):
        rep = check_discrete_controller(P, K, gamma=gamma, tol=opts.verify_tol, reconstruction_cond=cond,
                                        max_cond=opts.max_cond)
        entry["spectral_radius"] = rep.spectral_radius
        return rep

    return reconstruct_and_check(P, P0s, scaling, sol, entry, check)


def hinf_lmi_discrete(P: GeneralizedPlant, *, T: float, options: SynthesisOptions | None = None) -> HinfResult:
    """Discrete-time H-inf controller by LMI optimization (discrete bounded real lemma, module docstring).

    Parameters
    ----------
    P : GeneralizedPlant
        The *discrete* generalized plant (its matrices are those of the
        difference equations in the module docstring); D11 and D22 may be nonzero.
    T : float, keyword-only
        Its sampling time [s] (stored with the controller).
    options : SynthesisOptions, optional, keyword-only
        ``solver``, ``variable_bound`` (``X, Y <= R I`` in the scaled coordinates, imposed
        only when the unbounded solution violates it),
        ``backoff``, ``scale`` (state balancing and u/y normalization),
        ``d12_floor``, ``strict_margin``, ``verify_tol``, ``max_cond``,
        ``solver_eps``, ``solver_max_iter``, ``verbose``, ``gamma_max``
        (``frequency_scale``, ``bound_frame`` and ``rebalance_iter`` do not apply).

    Returns
    -------
    HinfResult
        ``method = "lmi_discrete"``; ``controller`` is a discrete ``control.StateSpace``
        (dt = T); ``verification`` a :class:`DiscreteVerificationReport`.

    Raises
    ------
    StabilizabilityError, DimensionError, InfeasibleError, SolverError, VerificationError
        As :func:`gantry.synthesis.lmi.hinf_lmi` (stabilizability is tested on the
        unit circle's exterior: eigenvalues with |z| >= 1).
    """
    import control

    from gantry._validate import require_positive
    from gantry.systems.balance import pow2

    t0 = time.perf_counter()
    T = require_positive("T", T)
    opts = checked_inputs(P, options)
    _check_discrete_stabilizable(P)
    P0 = P.without_D22()
    log: list[dict] = []

    def scaling_for(g0: float) -> PlantScaling:
        if not opts.scale:
            return PlantScaling(1.0, np.ones(P.n), np.ones(P.nu), np.ones(P.ny), float(g0))
        return compute_scaling(P0, omega0=1.0, gamma0=float(g0), d12_floor=opts.d12_floor)

    def run(sc: PlantScaling, mode: str, gamma_s: float | None) -> LMISolution:
        entry: dict[str, Any] = {"mode": mode, "gamma0": sc.gamma0}
        log.append(entry)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", SolverAccuracyWarning)
                # the variable bound is imposed only if the unbounded solution violates it (as in hinf_lmi)
                sol = _solve_discrete(sc.apply(P0), gamma=gamma_s, options=opts, mode=mode, bounded=False)
                if opts.variable_bound is not None and _norm_XY(sol) > opts.variable_bound * (1 + 1e-6):
                    entry["bounded"] = True
                    sol = _solve_discrete(sc.apply(P0), gamma=gamma_s, options=opts, mode=mode, bounded=True)
        except (SolverError, InfeasibleError) as exc:
            entry["error"] = f"{type(exc).__name__}: {exc}"
            raise
        entry.update(sol.info)
        entry["gamma"] = sol.gamma * sc.gamma0
        return sol

    # solve 1: minimize gamma, normalizing it to about 1 (re-solve with gamma0 = gamma_opt)
    g0, best = 1.0, None
    for _ in range(4):
        sc = scaling_for(g0)
        sol = run(sc, "min_gamma", None)
        if best is None or sol.gamma * sc.gamma0 < best[0].gamma * best[1].gamma0:
            best = (sol, sc)
        if not opts.scale or 0.25 <= sol.gamma <= 4.0:
            break
        g_new = float(pow2(sol.gamma * sc.gamma0))
        if g_new == g0:
            break
        g0 = g_new
    sol1, scaling = best
    gamma_opt = sol1.gamma * scaling.gamma0
    if gamma_opt > opts.gamma_max:
        raise InfeasibleError(f"{P.name}: the minimal gamma {gamma_opt:.6g} exceeds gamma_max = {opts.gamma_max:.6g}.")
    P0s = scaling.apply(P0)
    found = None
    deltas = [opts.backoff * 4.0 ** k for k in range(4)] if opts.backoff > 0 else [0.0, 0.01, 0.04, 0.16]
    gamma_b = gamma_opt
    for delta in deltas:
        gamma_b = (1.0 + delta) * gamma_opt
        try:
            sol = sol1 if delta == 0.0 else run(scaling, "min_cond", gamma_b / scaling.gamma0)
        except (SolverError, InfeasibleError):
            continue
        entry = log[-1] if delta else {"mode": "solve1", "gamma": gamma_b}
        if not delta:
            log.append(entry)
        out = _controller(P, P0s, scaling, sol, gamma_b, opts, entry)
        if out is not None:
            found = (out, sol)
            break
    if found is None:
        raise VerificationError(f"{P.name}: no reconstructed discrete controller passed verification; attempts: "
                                + "; ".join(f"{e.get('mode')} at gamma {e.get('gamma', float('nan')):.6g}: "
                                            f"{e.get('error', 'failed')}" for e in log))
    ((Ak, Bk, Ck, Dk), cond, rep), sol = found
    if gamma_b > (1.0 + opts.backoff) * gamma_opt * (1 + 1e-12):
        warnings.warn(f"{P.name}: back-off increased to gamma = {gamma_b:.6g} = (1 + {gamma_b / gamma_opt - 1:.3g}) "
                      "gamma_opt for a verified discrete controller.", SolverAccuracyWarning, stacklevel=2)
    if sol.status != "optimal" or sol1.status != "optimal":
        warnings.warn(f"{P.name}: solver status {sol1.status!r} / {sol.status!r}; the discrete controller passed the "
                      "independent verification.", SolverAccuracyWarning, stacklevel=2)
    K = control.ss(Ak, Bk, Ck, Dk, T, inputs=list(P.y_names), outputs=list(P.u_names),
                   states=[f"xK{i + 1}" for i in range(Ak.shape[0])], name="K_lmi_discrete")
    residuals = {"solves": log, "statuses": [e.get("status") for e in log if e.get("status")],
                 "backoff_used": gamma_b / gamma_opt - 1.0, "T": T}
    return HinfResult(controller=K, gamma=gamma_b, gamma_opt=gamma_opt, verified_norm=rep.hinf_norm,
                      closed_loop_poles=rep.closed_loop_poles, closed_loop_stable=rep.closed_loop_stable,
                      solver_status=sol.status, solver_residuals=residuals, reconstruction_cond=cond,
                      method="lmi_discrete", options=opts, scaling=scaling.to_record(),
                      wall_time_s=time.perf_counter() - t0, verification=rep)


def _check_discrete_stabilizable(P: GeneralizedPlant, tol: float = 1e-9) -> None:
    """(A, B2) stabilizable and (C2, A) detectable in discrete time (PBH test at every |lambda| >= 1)."""
    from gantry.errors import StabilizabilityError

    n = P.n
    lams = np.linalg.eigvals(P.A)
    bad_c, bad_o = [], []
    nb = max(float(np.linalg.norm(np.hstack([P.A, P.B2]), 2)), 1e-300)
    no = max(float(np.linalg.norm(np.vstack([P.A, P.C2]), 2)), 1e-300)
    for lam in lams:
        if abs(lam) < 1.0 - tol:
            continue
        Ml = P.A - lam * np.eye(n)
        if np.linalg.svd(np.hstack([Ml, P.B2]), compute_uv=False)[n - 1] <= tol * nb:
            bad_c.append(complex(lam))
        if np.linalg.svd(np.vstack([Ml, P.C2]), compute_uv=False)[n - 1] <= tol * no:
            bad_o.append(complex(lam))
    msgs = []
    if bad_c:
        msgs.append(f"(A, B2) is not stabilizable: modes {bad_c} with |z| >= 1 cannot be moved by u")
    if bad_o:
        msgs.append(f"(C2, A) is not detectable: modes {bad_o} with |z| >= 1 are not seen by y")
    if msgs:
        raise StabilizabilityError(f"{P.name}: " + "; ".join(msgs) + ".")
