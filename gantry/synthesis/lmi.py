"""LTI H-infinity synthesis by LMIs (thesis Section 4.1.1, Theorems 4.1/4.2).

The LMIs solved are the change-of-variables form of Gahinet and Apkarian
(the LTI special case of the thesis's Theorem 4.3, LMI (4.15), without the
rate terms ``+-Xdot``, ``-+Ydot``), in the unknowns
``(gamma, X, Y, A_hat, B_hat, C_hat, D_hat)``:

.. math::

    \\begin{bmatrix}
    XA + A^TX + \\hat B C_2 + (\\star) & \\star & \\star & \\star \\\\
    \\hat A^T + A + B_2 \\hat D C_2 & AY + YA^T + B_2 \\hat C + (\\star) & \\star & \\star \\\\
    (XB_1 + \\hat B D_{21})^T & (B_1 + B_2 \\hat D D_{21})^T & -\\gamma I & \\star \\\\
    C_1 + D_{12} \\hat D C_2 & C_1 Y + D_{12} \\hat C & D_{11} + D_{12} \\hat D D_{21} & -\\gamma I
    \\end{bmatrix} < 0, \\qquad
    \\begin{bmatrix} X & I \\\\ I & Y \\end{bmatrix} > 0 .

It is the bounded real lemma (4.5) of Theorem 4.1 after the congruence
with ``[I X; 0 N^T]`` / ``[Y I; M^T 0]`` (X, Y the plant blocks of P and
P^-1), equivalent to the projected LMIs (4.6) of Theorem 4.2. The controller
(4.2) is reconstructed directly (``N M^T = I - XY``):

.. math::

    D_K = \\hat D, \\; C_K = (\\hat C - D_K C_2 Y) M^{-T}, \\;
    B_K = N^{-1} (\\hat B - X B_2 D_K), \\;
    A_K = N^{-1} (\\hat A - X (A + B_2 D_K C_2) Y - N B_K C_2 Y - X B_2 C_K M^T) M^{-T}.

Pipeline (see ``docs/synthesis.md``): reject a non-stabilizable /
non-detectable plant; set D22 = 0 (restored at the end by
:func:`~gantry.synthesis.verify.absorb_D22`); scale
(:mod:`gantry.synthesis.scaling`); solve 1: minimize gamma; solve 2
("back-off"): at ``gamma_b = (1 + backoff) gamma_opt`` minimize the
condition number of ``[X I; I Y]``; reconstruct; unscale; verify
(:func:`~gantry.synthesis.verify.verify_controller`).
"""

from __future__ import annotations

import math
import time
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np

from gantry.errors import (DimensionError, InfeasibleError, SolverAccuracyWarning, SolverError,
                           VerificationError)
from gantry.synthesis.options import SynthesisOptions
from gantry.synthesis.plant import GeneralizedPlant
from gantry.synthesis.scaling import PlantScaling, compute_scaling
from gantry.synthesis.verify import (HinfResult, absorb_D22, check_controller, controller_ss,
                                     verify_controller)

__all__ = ["hinf_lmi", "HinfResult", "LMISolution", "solve_lmi", "reconstruct_controller"]

_CLARABEL_EXTRA: dict = {}
_BACKOFF_MODES = ("max_margin", "min_cond", "feasible")
_OK = ("optimal",)
_INACCURATE = ("optimal_inaccurate",)
_INFEASIBLE = ("infeasible", "infeasible_inaccurate")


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


def _sym(M):
    return 0.5 * (M + M.T)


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
        return _sym(np.block(rows))
    return _sym(cp.bmat(rows))


def _solve(prob, options: SynthesisOptions) -> tuple[str, dict]:
    import cvxpy as cp

    kw: dict[str, Any] = {"verbose": options.verbose}
    if options.solver == "CLARABEL":
        kw.update(tol_gap_abs=options.solver_eps, tol_gap_rel=options.solver_eps,
                  tol_feas=options.solver_eps, max_iter=options.solver_max_iter, **_CLARABEL_EXTRA)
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


def _check_status(status: str, what: str, info: dict) -> None:
    if status in _OK:
        return
    if status in _INACCURATE:
        warnings.warn(f"{what}: solver status {status!r}; the result is accepted only if it "
                      "passes the independent verification.", SolverAccuracyWarning, stacklevel=3)
        return
    if status in _INFEASIBLE:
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
           "coupling_min_eig": float(np.min(np.linalg.eigvalsh(_sym(Z)))),
           "coupling_max_eig": float(np.max(np.linalg.eigvalsh(_sym(Z))))}
    if bound_X is not None:
        out["bound_X_min_eig"] = float(np.min(np.linalg.eigvalsh(_sym(bound_X - X))))
        out["bound_Y_min_eig"] = float(np.min(np.linalg.eigvalsh(_sym(bound_Y - Y))))
    return out


def _bound_cons(X, Y, bound_X, bound_Y, s) -> list:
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


def solve_lmi(P: GeneralizedPlant, *, gamma: float | None, options: SynthesisOptions,
              bound_X: np.ndarray | None, bound_Y: np.ndarray | None,
              mode: str = "min_gamma") -> LMISolution:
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

    Returns
    -------
    LMISolution

    Raises
    ------
    InfeasibleError, SolverError
    """
    import cvxpy as cp

    n, nu, ny = P.n, P.nu, P.ny
    eps = options.strict_margin
    N = 2 * n + P.nw + P.nz
    X = cp.Variable((n, n), symmetric=True)
    Y = cp.Variable((n, n), symmetric=True)
    Ah = cp.Variable((n, n))
    Bh = cp.Variable((n, ny))
    Ch = cp.Variable((nu, n))
    Dh = cp.Variable((nu, ny))
    I = np.eye(n)
    cons = []
    s_var = None
    extra = {}
    if mode == "min_gamma":
        g = cp.Variable()
        L = _lmi_blocks(P, X, Y, Ah, Bh, Ch, Dh, g)
        cons += [L << -eps * np.eye(N), cp.bmat([[X, I], [I, Y]]) >> 0, g >= 0]
        cons += _bound_cons(X, Y, bound_X, bound_Y, 1.0)
        obj = cp.Minimize(g)
    elif mode == "min_cond":
        s_var = cp.Variable(nonneg=True)
        kappa = cp.Variable()
        extra["kappa"] = kappa
        L = _lmi_blocks(P, X, Y, Ah, Bh, Ch, Dh, float(gamma), s=s_var)
        Z = cp.bmat([[X, s_var * I], [s_var * I, Y]])
        cons += [L << -eps * np.eye(N), Z >> np.eye(2 * n), Z << kappa * np.eye(2 * n)]
        cons += _bound_cons(X, Y, bound_X, bound_Y, s_var)
        obj = cp.Minimize(kappa)
    elif mode == "max_margin":
        if bound_X is None:
            raise SolverError("max_margin mode needs variable bounds.")
        t = cp.Variable()
        extra["t"] = t
        L = _lmi_blocks(P, X, Y, Ah, Bh, Ch, Dh, float(gamma))
        cons += [L << -eps * np.eye(N), cp.bmat([[X, I], [I, Y]]) >> t * np.eye(2 * n)]
        cons += _bound_cons(X, Y, bound_X, bound_Y, 1.0)
        obj = cp.Maximize(t)
    elif mode == "feasible":
        L = _lmi_blocks(P, X, Y, Ah, Bh, Ch, Dh, float(gamma))
        cons += [L << -eps * np.eye(N), cp.bmat([[X, I], [I, Y]]) >> eps * np.eye(2 * n)]
        cons += _bound_cons(X, Y, bound_X, bound_Y, 1.0)
        obj = cp.Minimize(0)
    else:
        raise ValueError(f"unknown mode {mode!r}")
    prob = cp.Problem(obj, cons)
    what = "LMI (4.15) minimize gamma" if gamma is None else f"LMI (4.15) [{mode}] at fixed gamma = {gamma:.6g}"
    status, info = _solve(prob, options)
    _check_status(status, what, info)
    s = 1.0 if s_var is None else float(s_var.value)
    if not s > 0 or X.value is None:
        raise SolverError(f"{what}: solver returned no usable solution (status {status!r}).")
    vals = {"X": _sym(X.value) / s, "Y": _sym(Y.value) / s, "Ah": Ah.value / s, "Bh": Bh.value / s,
            "Ch": Ch.value / s, "Dh": Dh.value / s}
    g_val = float(g.value) if gamma is None else float(gamma)
    info["mode"] = mode
    info.update(_margins(P, vals, g_val, bound_X, bound_Y))
    for k, v in extra.items():
        info[k] = float(v.value)
    if s_var is not None:
        info["s"] = s
    return LMISolution(gamma=g_val, status=status, info=info, **vals)


def reconstruct_controller(P: GeneralizedPlant, sol: LMISolution) -> tuple[tuple[np.ndarray, ...], float]:
    """Controller (4.2) from a solution of (4.15), for a plant with D22 = 0.

    Uses ``N M^T = I - XY`` split by the SVD ``I - XY = U S V^T``,
    ``N = U S^1/2``, ``M = V S^1/2`` (formulas in the module docstring).

    Returns
    -------
    (Ak, Bk, Ck, Dk), cond
        Controller matrices and the condition number of ``I - XY``.
    """
    A, B2, C2 = P.A, P.B2, P.C2
    X, Y, Ah, Bh, Ch, Dh = sol.X, sol.Y, sol.Ah, sol.Bh, sol.Ch, sol.Dh
    n = P.n
    IXY = np.eye(n) - X @ Y
    U, S, Vt = np.linalg.svd(IXY)
    if S[-1] <= 0 or not np.all(np.isfinite(S)):
        return None, math.inf  # type: ignore[return-value]
    cond = float(S[0] / S[-1])
    rs = np.sqrt(S)
    N = U * rs[None, :]
    Mt = rs[:, None] * Vt            # M^T
    Ninv = (U / rs[None, :]).T       # S^-1/2 U^T
    MinvT = Vt.T / rs[None, :]       # V S^-1/2
    Dk = Dh
    Ck = (Ch - Dk @ C2 @ Y) @ MinvT
    Bk = Ninv @ (Bh - X @ B2 @ Dk)
    Ak = Ninv @ (Ah - X @ (A + B2 @ Dk @ C2) @ Y - N @ Bk @ C2 @ Y - X @ B2 @ Ck @ Mt) @ MinvT
    return (Ak, Bk, Ck, Dk), cond


def _bounds(scaling: PlantScaling, R: float | None, t_frame: np.ndarray | None = None):
    """The variable bound ``X_f, Y_f <= R I`` in the frame ``x = T_f x_f`` mapped to the scaled coordinates.

    ``X_s = (T/T_f) X_f (T/T_f)`` and ``Y_s = (T_f/T) Y_f (T_f/T)``, so the bound
    becomes ``X_s <= R (T/T_f)^2``, ``Y_s <= R (T_f/T)^2``. ``t_frame=None`` is
    the original frame (T_f = I).
    """
    if R is None:
        return None, None
    ratio2 = (scaling.t if t_frame is None else scaling.t / t_frame) ** 2
    return np.diag(R * ratio2), np.diag(R / ratio2)


def _bounds_with_cap(bX, bY, cap: float | None, n: int):
    """Combine the variable bound with a scalar cap ``X, Y <= cap I`` (scaled coordinates)."""
    if cap is None:
        return bX, bY
    capm = cap * np.eye(n)
    if bX is None:
        return capm, capm
    return np.minimum(bX, capm) + 0 * bX, np.minimum(bY, capm)


def _try_backoff(P: GeneralizedPlant, P0: GeneralizedPlant, Ps: GeneralizedPlant, scaling: PlantScaling,
                 sol1: LMISolution | None, gamma_b_s: float, opts: SynthesisOptions, bX, bY,
                 log: list) -> tuple[Any, LMISolution, float, Any] | None:
    """Back-off solves at the scaled gamma ``gamma_b_s``; first verified controller wins."""
    cap = None
    if sol1 is not None:
        cap = 10.0 * max(float(np.max(np.linalg.eigvalsh(sol1.X))), float(np.max(np.linalg.eigvalsh(sol1.Y))), 1.0)
    gamma_b = gamma_b_s * scaling.gamma0
    for mode in _BACKOFF_MODES:
        entry: dict[str, Any] = {"mode": mode, "gamma": gamma_b}
        log.append(entry)
        if mode == "max_margin":
            bx, by = _bounds_with_cap(bX, bY, cap if cap is not None else 1e6, P.n)
        else:
            bx, by = bX, bY
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", SolverAccuracyWarning)
                sol = solve_lmi(Ps, gamma=gamma_b_s, options=opts, bound_X=bx, bound_Y=by, mode=mode)
        except (SolverError, InfeasibleError) as exc:
            entry["error"] = f"{type(exc).__name__}: {exc}"
            continue
        entry.update(sol.info)
        Ks, cond = reconstruct_controller(Ps, sol)
        entry["reconstruction_cond"] = cond
        if Ks is None:
            entry["error"] = "I - XY singular"
            continue
        Ak, Bk, Ck, Dk = scaling.unscale_controller(*Ks)
        try:
            Ak, Bk, Ck, Dk = absorb_D22(Ak, Bk, Ck, Dk, P.D22)
        except VerificationError as exc:
            entry["error"] = str(exc)
            continue
        rep = check_controller(P, (Ak, Bk, Ck, Dk), gamma=gamma_b, tol=opts.verify_tol,
                               reconstruction_cond=cond, max_cond=opts.max_cond)
        entry["verified_norm"] = rep.hinf_norm
        entry["passed"] = rep.passed
        if rep.passed:
            return (Ak, Bk, Ck, Dk), sol, cond, rep
        entry["error"] = "; ".join(rep.failures)
    return None


def hinf_lmi(P: GeneralizedPlant, *, options: SynthesisOptions | None = None,
             gamma: float | None = None) -> HinfResult:
    """LTI H-inf controller by LMI optimization (Theorem 4.2 / LTI form of (4.15)).

    Minimizes gamma over the LMIs (module docstring), backs off to
    ``(1 + options.backoff) gamma_opt`` for a well-conditioned reconstruction,
    and returns a controller only after independent verification.

    Parameters
    ----------
    P : GeneralizedPlant
        Generalized plant (4.1); D22 may be nonzero.
    options : SynthesisOptions, optional
    gamma : float, optional
        Fixed bound: find a controller with ``||G_cl|| < gamma`` (no
        minimization; ``gamma_opt`` is then reported equal to ``gamma``).
        Raises InfeasibleError if there is none.

    Returns
    -------
    HinfResult

    Raises
    ------
    StabilizabilityError
        (A, B2) not stabilizable or (C2, A) not detectable.
    DimensionError
        P has no control input or no measurement.
    InfeasibleError
        No controller for the fixed gamma (or for gamma <= gamma_max).
    SolverError
        The conic solver failed.
    VerificationError
        No reconstructed controller passed the independent checks.
    """
    from gantry._validate import require_positive
    from gantry.synthesis.scaling import _pow2

    t0 = time.perf_counter()
    opts = SynthesisOptions() if options is None else options
    if not isinstance(opts, SynthesisOptions):
        raise DimensionError(f"options must be a SynthesisOptions; got {type(opts).__name__}.")
    if not isinstance(P, GeneralizedPlant):
        raise DimensionError(f"P must be a GeneralizedPlant; got {type(P).__name__}.")
    if P.nu == 0 or P.ny == 0 or P.n == 0:
        raise DimensionError(f"{P.name}: H-inf synthesis needs n, nu, ny >= 1; got n={P.n}, "
                             f"nu={P.nu}, ny={P.ny}.")
    if gamma is not None:
        require_positive("gamma", gamma)
    P0 = P.without_D22()
    residuals: dict[str, Any] = {}
    P0.check_stabilizable_detectable() if not opts.scale else None

    def make_scaling(g0: float) -> PlantScaling:
        if not opts.scale:
            return PlantScaling.identity(P0)
        return compute_scaling(P0, omega0=opts.frequency_scale, gamma0=float(g0))

    if opts.bound_frame == "balanced":
        t_frame = make_scaling(1.0).t
    else:
        t_frame = None

    # ---- solve 1: minimize gamma (with gamma normalization) -------------------
    sol1: LMISolution | None = None
    g0 = float(_pow2(gamma)) if (gamma is not None and opts.scale) else 1.0
    scaling = make_scaling(g0)
    Ps = scaling.apply(P0)
    Ps.check_stabilizable_detectable()
    solve1_log: list = []
    if gamma is None:
        tried = {g0}
        candidates = [1e2, 1e-2, 1e4]
        for _ in range(5):
            bX, bY = _bounds(scaling, opts.variable_bound, t_frame)
            try:
                with warnings.catch_warnings(record=True) as caught:
                    warnings.simplefilter("always", SolverAccuracyWarning)
                    s1 = solve_lmi(Ps, gamma=None, options=opts, bound_X=bX, bound_Y=bY, mode="min_gamma")
                solve1_log.append({"gamma0": scaling.gamma0, **s1.info})
            except SolverError as exc:
                solve1_log.append({"gamma0": scaling.gamma0, "error": str(exc)})
                nxt = [c for c in candidates if c not in tried]
                if not nxt or not opts.scale:
                    break
                g0 = nxt[0]
            else:
                if sol1 is None or s1.status in _OK or sol1.status not in _OK:
                    sol1, sol1_scaling, sol1_caught = s1, scaling, caught
                if not opts.scale or (0.25 <= s1.gamma <= 4.0 and s1.status in _OK):
                    break
                g_new = float(_pow2(s1.gamma * scaling.gamma0))
                if g_new in tried:
                    break
                g0 = g_new
            tried.add(g0)
            scaling = make_scaling(g0)
            Ps = scaling.apply(P0)
        residuals["solve_min_gamma"] = solve1_log
        if sol1 is None:
            raise SolverError(f"{P.name}: the gamma minimization failed for every normalization tried: "
                              + "; ".join(str(e.get("error")) for e in solve1_log))
        for c in sol1_caught:
            warnings.warn(c.message, SolverAccuracyWarning, stacklevel=2)
        scaling = sol1_scaling
        Ps = scaling.apply(P0)
        gamma_opt = sol1.gamma * scaling.gamma0
        if gamma_opt > opts.gamma_max:
            raise InfeasibleError(f"{P.name}: the minimal gamma {gamma_opt:.6g} exceeds gamma_max = "
                                  f"{opts.gamma_max:.6g}.")
        deltas = [opts.backoff * 4.0 ** k for k in range(4)] if opts.backoff > 0 else [0.0, 0.01, 0.04]
    else:
        gamma_opt = float(gamma)
        deltas = [0.0]
    bX, bY = _bounds(scaling, opts.variable_bound, t_frame)

    # ---- solve 2: back-off + reconstruction + verification ---------------------
    backoff_log: list = []
    found = None
    for delta in deltas:
        if gamma is None and delta == 0.0:
            # reconstruct from solve 1 directly
            backoff_log.append({"mode": "solve1", "gamma": gamma_opt})
            Ks, cond = reconstruct_controller(Ps, sol1)
            if Ks is not None:
                Ak, Bk, Ck, Dk = absorb_D22(*scaling.unscale_controller(*Ks), P.D22)
                rep = check_controller(P, (Ak, Bk, Ck, Dk), gamma=gamma_opt, tol=opts.verify_tol,
                                       reconstruction_cond=cond, max_cond=opts.max_cond)
                backoff_log[-1].update(verified_norm=rep.hinf_norm, passed=rep.passed)
                if rep.passed:
                    found = ((Ak, Bk, Ck, Dk), sol1, cond, rep)
                    gamma_b = gamma_opt
                    break
            continue
        gamma_b_s = (1.0 + delta) * (gamma_opt / scaling.gamma0)
        try:
            found = _try_backoff(P, P0, Ps, scaling, sol1, gamma_b_s, opts, bX, bY, backoff_log)
        except InfeasibleError:
            found = None
        if found is not None:
            gamma_b = gamma_b_s * scaling.gamma0
            break
    residuals["backoff"] = backoff_log
    if found is None:
        solved = [e for e in backoff_log if "error" not in e or e.get("passed") is False]
        if gamma is not None and not solved and any("InfeasibleError" in str(e.get("error", ""))
                                                    for e in backoff_log):
            raise InfeasibleError(f"{P.name}: no controller achieves gamma = {gamma:.6g}: the LMIs (4.15) are "
                                  "infeasible (" + "; ".join(str(e.get("error")) for e in backoff_log) + ").")
        raise VerificationError(f"{P.name}: no reconstructed controller passed verification; attempts: "
                                + "; ".join(f"{e.get('mode')} at gamma {e.get('gamma'):.6g}: "
                                            f"{e.get('error', 'failed')}" for e in backoff_log))
    if gamma is None and gamma_b > (1.0 + opts.backoff) * gamma_opt * (1 + 1e-12):
        warnings.warn(f"{P.name}: back-off increased to gamma = {gamma_b:.6g} = "
                      f"(1 + {gamma_b / gamma_opt - 1:.3g}) gamma_opt for a verified controller.",
                      SolverAccuracyWarning, stacklevel=2)
    (Ak, Bk, Ck, Dk), sol, cond, rep = found
    if sol.status in _INACCURATE:
        warnings.warn(f"{P.name}: back-off solve status {sol.status!r}; the controller passed the "
                      "independent verification.", SolverAccuracyWarning, stacklevel=2)
    if gamma is None and rep.hinf_norm < gamma_opt * (1.0 - 1e-3):
        # a verified controller beats the "minimal" gamma: solve 1 stopped short of the infimum
        residuals["gamma_opt_inexact"] = True
        warnings.warn(f"{P.name}: the verified closed-loop norm {rep.hinf_norm:.6g} is below gamma_opt = "
                      f"{gamma_opt:.6g}: the gamma minimization stopped short of the infimum (typical of "
                      "singular problems); the reported gamma is still a verified bound.",
                      SolverAccuracyWarning, stacklevel=2)
    K = controller_ss(P, Ak, Bk, Ck, Dk, name="K_lmi")
    return HinfResult(controller=K, gamma=gamma_b, gamma_opt=gamma_opt, verified_norm=rep.hinf_norm,
                      closed_loop_poles=rep.closed_loop_poles, closed_loop_stable=rep.closed_loop_stable,
                      solver_status=sol.status, solver_residuals=residuals, reconstruction_cond=cond,
                      method="lmi", options=opts, scaling=scaling.to_record(),
                      wall_time_s=time.perf_counter() - t0, verification=rep)
