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
(:mod:`gantry.synthesis.scaling`: frequency, gamma normalization, u/y,
state balancing, rebalancing from the solution); solve 1: minimize gamma
(variable bound imposed lazily); solve 2 ("back-off"): at
``gamma_b = (1 + backoff) gamma_opt`` minimize the condition number (or
maximize the margin) of ``[X I; I Y]``; reconstruct; unscale; verify
(:func:`~gantry.synthesis.verify.verify_controller`) - escalating the
back-off if no controller passes.

The conic problem itself (assembly, solve, status) is :mod:`gantry.synthesis.lmi_problem`.
"""

from __future__ import annotations

import math
import time
import warnings
from typing import Any, Callable

import numpy as np

from gantry.errors import (DimensionError, InfeasibleError, SolverAccuracyWarning, SolverError,
                           VerificationError)
from gantry.synthesis.lmi_problem import INACCURATE_STATUS, OK_STATUS, LMISolution, solve_lmi
from gantry.synthesis.lpv.lmis import sym
from gantry.synthesis.options import SynthesisOptions
from gantry.synthesis.scaling import PlantScaling, compute_scaling
from gantry.synthesis.verify import HinfResult, absorb_D22, check_controller, controller_ss
from gantry.systems.balance import pow2, xy_balancing_factors
from gantry.systems.plant import GeneralizedPlant

__all__ = ["hinf_lmi", "HinfResult", "LMISolution", "solve_lmi", "reconstruct_controller"]

_BACKOFF_MODES = ("min_cond", "max_margin", "feasible")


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


def _frame_factor(scaling: PlantScaling, t_frame: np.ndarray | None) -> np.ndarray:
    """``r = T / T_f`` with ``X_s = r X_f r`` and ``Y_s = r^-1 Y_f r^-1``."""
    return scaling.t if t_frame is None else scaling.t / t_frame


def _frame_norms(scaling: PlantScaling, t_frame, sol: LMISolution) -> tuple[float, float]:
    """``lambda_max`` of X and Y in the frame of the variable bound."""
    r = _frame_factor(scaling, t_frame)
    rr = r[:, None] * r[None, :]
    return (float(np.max(np.linalg.eigvalsh(sym(sol.X / rr)))),
            float(np.max(np.linalg.eigvalsh(sym(sol.Y * rr)))))


def _within_bound(scaling: PlantScaling, t_frame, sol: LMISolution, R: float | None) -> bool:
    if R is None:
        return True
    nx, ny_ = _frame_norms(scaling, t_frame, sol)
    return nx <= R * (1 + 1e-6) and ny_ <= R * (1 + 1e-6)


def _cap_bounds(bX, bY, cap: float | None, n: int):
    """Combine a diagonal bound with a scalar cap ``X, Y <= cap I`` (elementwise min of the diagonals)."""
    if cap is None:
        return bX, bY
    c = np.full(n, cap)
    if bX is None:
        return np.diag(c), np.diag(c)
    return np.diag(np.minimum(np.diag(bX), c)), np.diag(np.minimum(np.diag(bY), c))


class _Run:
    """State of one hinf_lmi call (plant, options, frame of the variable bound, logs)."""

    def __init__(self, P: GeneralizedPlant, opts: SynthesisOptions):
        self.P = P
        self.P0 = P.without_D22()
        self.opts = opts
        self.R = opts.variable_bound
        self.t_frame = self.scaling(1.0).t if (opts.bound_frame == "balanced" and opts.scale) else None
        self.log: list[dict] = []

    def region(self, scaling: PlantScaling):
        """The options' pole region in the time units of the scaled plant (s = omega0 s_s)."""
        r = self.opts.pole_region
        return None if r is None else r.scaled(scaling.omega0)

    def scaling(self, g0: float) -> PlantScaling:
        if not self.opts.scale:
            return PlantScaling.identity(self.P0)
        return compute_scaling(self.P0, omega0=self.opts.frequency_scale, gamma0=float(g0),
                               d12_floor=self.opts.d12_floor)

    def bounds(self, scaling: PlantScaling):
        return _bounds(scaling, self.R, self.t_frame)

    def solve(self, scaling: PlantScaling, *, mode: str, gamma_s: float | None = None, bounded: bool = False,
              cap: float | None = None, phase: str = "") -> LMISolution:
        bX, bY = self.bounds(scaling) if bounded else (None, None)
        bX, bY = _cap_bounds(bX, bY, cap, self.P.n)
        entry: dict[str, Any] = {"phase": phase, "mode": mode, "gamma0": scaling.gamma0, "bounded": bounded}
        self.log.append(entry)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", SolverAccuracyWarning)
                sol = solve_lmi(scaling.apply(self.P0), gamma=gamma_s, options=self.opts, bound_X=bX,
                                bound_Y=bY, mode=mode, region=self.region(scaling))
        except (SolverError, InfeasibleError) as exc:
            entry["error"] = f"{type(exc).__name__}: {exc}"
            raise
        entry.update(sol.info)
        entry["gamma"] = sol.gamma * scaling.gamma0
        if self.R is not None:
            entry["frame_norm_X"], entry["frame_norm_Y"] = _frame_norms(scaling, self.t_frame, sol)
        return sol


def _rebalanced(scaling: PlantScaling, sol: LMISolution) -> PlantScaling | None:
    """State scaling that equalizes the diagonals of X and Y: ``f = (Y_ii / X_ii)^(1/4)``."""
    f = xy_balancing_factors(np.diag(sol.X), np.diag(sol.Y))
    if f is None:
        return None
    return PlantScaling(scaling.omega0, scaling.t * f, scaling.s_u, scaling.s_y, scaling.gamma0)


def _minimize_gamma(run: _Run) -> tuple[LMISolution, PlantScaling]:
    """Solve 1: minimize gamma. See docs/synthesis.md ("solve 1").

    (a) gamma normalization: re-solve with ``gamma0 = gamma_opt`` until the
    scaled optimum lies in [1/4, 4]; (b) rebalancing: re-solve after the state
    scaling that equalizes diag(X) and diag(Y), while gamma improves by > 0.1 %
    and the solution satisfies the variable bound; (c) the variable bound is
    imposed as a constraint only if the first solution violates it (a feasible
    point of the unbounded problem within the bound is feasible for the
    bounded one), then (a)-(b) are repeated with the bound.
    """

    opts = run.opts

    def better(a, b):
        return b is None or a[0].gamma * a[1].gamma0 < b[0].gamma * b[1].gamma0 * (1 - 1e-3)

    def search(bounded: bool, g_start: float):
        best = None
        g0, tried = g_start, set()
        fallbacks = [g_start * 1e2, g_start * 1e-2, g_start * 1e4, g_start * 1e-4]
        for _ in range(6):
            tried.add(g0)
            sc = run.scaling(g0)
            try:
                sol = run.solve(sc, mode="min_gamma", bounded=bounded, phase="normalize")
            except SolverError:
                nxt = [c for c in fallbacks if c not in tried]
                if not nxt or not opts.scale:
                    break
                g0 = nxt[0]
                continue
            if better((sol, sc), best):
                best = (sol, sc)
            if not opts.scale or (0.25 <= sol.gamma <= 4.0 and sol.status in OK_STATUS):
                break
            g_new = float(pow2(sol.gamma * sc.gamma0))
            if g_new in tried:
                break
            g0 = g_new
        if best is None:
            return None
        for _ in range(opts.rebalance_iter if opts.scale else 0):
            sc2 = _rebalanced(best[1], best[0])
            if sc2 is None:
                break
            try:
                sol2 = run.solve(sc2, mode="min_gamma", bounded=bounded, phase="rebalance")
            except SolverError:
                break
            if not better((sol2, sc2), best):
                break
            if not bounded and not _within_bound(sc2, run.t_frame, sol2, run.R):
                break  # keep the last solution that satisfies the variable bound
            best = (sol2, sc2)
        return best

    best = search(False, 1.0)
    if best is None:
        raise SolverError(f"{run.P.name}: the gamma minimization failed for every scaling tried: "
                          + "; ".join(str(e.get("error")) for e in run.log if "error" in e))
    if not _within_bound(best[1], run.t_frame, best[0], run.R):
        bounded = search(True, best[1].gamma0)
        if bounded is None:
            raise SolverError(f"{run.P.name}: the gamma minimization with variable_bound = {run.R:.3g} failed: "
                              + "; ".join(str(e.get("error")) for e in run.log if "error" in e))
        best = bounded
    return best


def reconstruct_and_check(P: GeneralizedPlant, Ps: GeneralizedPlant, scaling: PlantScaling, sol: LMISolution,
                          entry: dict, check: Callable[[tuple[np.ndarray, ...], float], Any]):
    """Reconstruct (in the scaled plant ``Ps``), unscale, absorb D22 and check one LMI solution.

    ``check(K, reconstruction_cond)`` returns a report with ``hinf_norm``, ``passed`` and ``failures``
    (:func:`~gantry.synthesis.verify.check_controller` or its discrete twin). What happens is written
    into the solve's log ``entry``. Returns (K, cond, report), or None if any step fails.
    """
    Ks, cond = reconstruct_controller(Ps, sol)
    entry["reconstruction_cond"] = cond
    if Ks is None:
        entry["error"] = "I - XY singular"
        return None
    Ak, Bk, Ck, Dk = scaling.unscale_controller(*Ks)
    try:
        K = absorb_D22(Ak, Bk, Ck, Dk, P.D22)
    except VerificationError as exc:
        entry["error"] = str(exc)
        return None
    rep = check(K, cond)
    entry["verified_norm"] = rep.hinf_norm
    entry["passed"] = rep.passed
    if not rep.passed:
        entry["error"] = "; ".join(rep.failures)
        return None
    return K, cond, rep


def _controller_from(run: _Run, scaling: PlantScaling, sol: LMISolution, gamma_b: float, entry: dict):
    """Reconstruct, unscale, absorb D22 and check one LMI solution; return (K, cond, report) or None."""
    opts = run.opts
    return reconstruct_and_check(
        run.P, scaling.apply(run.P0), scaling, sol, entry,
        lambda K, cond: check_controller(run.P, K, gamma=gamma_b, tol=opts.verify_tol, reconstruction_cond=cond,
                                         max_cond=opts.max_cond, pole_region=opts.pole_region))


def _backoff(run: _Run, scaling: PlantScaling, sol1: LMISolution, gamma_b: float):
    """Solve 2 at ``gamma_b`` (modes in turn) and return the first verified controller, or None."""
    gamma_b_s = gamma_b / scaling.gamma0
    cap = 10.0 * max(float(np.max(np.linalg.eigvalsh(sol1.X))), float(np.max(np.linalg.eigvalsh(sol1.Y))), 1.0)
    for mode in _BACKOFF_MODES:
        try:
            sol = run.solve(scaling, mode=mode, gamma_s=gamma_b_s, bounded=False,
                            cap=cap if mode == "max_margin" else None, phase="backoff")
            if not _within_bound(scaling, run.t_frame, sol, run.R):
                sol = run.solve(scaling, mode=mode, gamma_s=gamma_b_s, bounded=True,
                                cap=cap if mode == "max_margin" else None, phase="backoff")
        except (SolverError, InfeasibleError):
            continue
        entry = run.log[-1]
        if not _within_bound(scaling, run.t_frame, sol, run.R):
            entry["error"] = "solution violates the variable bound"
            continue
        out = _controller_from(run, scaling, sol, gamma_b, entry)
        if out is not None:
            return out[0], sol, out[1], out[2]
    return None


def checked_inputs(P: GeneralizedPlant, options: SynthesisOptions | None) -> SynthesisOptions:
    """The synthesis options (default :class:`SynthesisOptions`) once ``P`` and ``options`` are what an H-inf
    synthesis (continuous or discrete) needs; raises :class:`~gantry.errors.DimensionError` otherwise."""
    opts = SynthesisOptions() if options is None else options
    if not isinstance(opts, SynthesisOptions):
        raise DimensionError(f"options must be a SynthesisOptions; got {type(opts).__name__}.")
    if not isinstance(P, GeneralizedPlant):
        raise DimensionError(f"P must be a GeneralizedPlant; got {type(P).__name__}.")
    if P.nu == 0 or P.ny == 0 or P.n == 0:
        raise DimensionError(f"{P.name}: H-inf synthesis needs n, nu, ny >= 1; got n={P.n}, "
                             f"nu={P.nu}, ny={P.ny}.")
    return opts


def hinf_lmi(P: GeneralizedPlant, *, options: SynthesisOptions | None = None,
             gamma: float | None = None) -> HinfResult:
    """LTI H-inf controller by LMI optimization (Theorem 4.2 / LTI form of (4.15)).

    Minimizes gamma over the LMIs (module docstring), backs off to
    ``(1 + options.backoff) gamma_opt`` for a well-conditioned reconstruction,
    and returns a controller only after independent verification. If no
    controller passes at ``(1 + backoff) gamma_opt``, the back-off is
    increased (x4, up to three times) and a SolverAccuracyWarning is issued.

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

    t0 = time.perf_counter()
    opts = checked_inputs(P, options)
    if gamma is not None:
        require_positive("gamma", gamma)
    run = _Run(P, opts)
    run.scaling(1.0).apply(run.P0).check_stabilizable_detectable()
    residuals: dict[str, Any] = {"solves": run.log}

    if gamma is None:
        sol1, scaling = _minimize_gamma(run)
        gamma_opt = sol1.gamma * scaling.gamma0
        if gamma_opt > opts.gamma_max:
            raise InfeasibleError(f"{P.name}: the minimal gamma {gamma_opt:.6g} exceeds gamma_max = "
                                  f"{opts.gamma_max:.6g}.")
        deltas = [opts.backoff * 4.0 ** k for k in range(4)] if opts.backoff > 0 else [0.0, 0.01, 0.04, 0.16]
    else:
        gamma_opt = float(gamma)
        scaling = run.scaling(float(pow2(gamma)))
        try:
            sol1 = run.solve(scaling, mode="feasible", gamma_s=gamma / scaling.gamma0, bounded=False,
                             phase="fixed")
            if not _within_bound(scaling, run.t_frame, sol1, run.R):
                sol1 = run.solve(scaling, mode="feasible", gamma_s=gamma / scaling.gamma0, bounded=True,
                                 phase="fixed")
        except InfeasibleError as exc:
            raise InfeasibleError(f"{P.name}: no controller achieves gamma = {gamma:.6g}: {exc}") from exc
        deltas = [0.0]

    found = None
    gamma_b = gamma_opt
    for delta in deltas:
        gamma_b = (1.0 + delta) * gamma_opt
        if delta == 0.0 and gamma is None:
            entry = {"phase": "backoff", "mode": "solve1", "gamma": gamma_b}
            run.log.append(entry)
            out = _controller_from(run, scaling, sol1, gamma_b, entry)
            found = None if out is None else (out[0], sol1, out[1], out[2])
        else:
            found = _backoff(run, scaling, sol1, gamma_b)
        if found is not None:
            break
    if found is None:
        raise VerificationError(f"{P.name}: no reconstructed controller passed verification; attempts: "
                                + "; ".join(f"{e.get('mode')} at gamma {e.get('gamma', float('nan')):.6g}: "
                                            f"{e.get('error', 'failed')}" for e in run.log
                                            if e.get("phase") in ("backoff", "fixed")))
    (Ak, Bk, Ck, Dk), sol, cond, rep = found
    if gamma is None and gamma_b > (1.0 + opts.backoff) * gamma_opt * (1 + 1e-12):
        warnings.warn(f"{P.name}: back-off increased to gamma = {gamma_b:.6g} = "
                      f"(1 + {gamma_b / gamma_opt - 1:.3g}) gamma_opt for a verified controller.",
                      SolverAccuracyWarning, stacklevel=2)
    statuses = [e.get("status") for e in run.log if e.get("status")]
    if sol.status in INACCURATE_STATUS or sol1.status in INACCURATE_STATUS:
        warnings.warn(f"{P.name}: solver status 'optimal_inaccurate' in solve 1 or 2; the controller passed "
                      "the independent verification.", SolverAccuracyWarning, stacklevel=2)
    if gamma is None and rep.hinf_norm < gamma_opt * (1.0 - 1e-3):
        # a verified controller beats the "minimal" gamma: solve 1 stopped short of the infimum
        residuals["gamma_opt_inexact"] = True
        warnings.warn(f"{P.name}: the verified closed-loop norm {rep.hinf_norm:.6g} is below gamma_opt = "
                      f"{gamma_opt:.6g}: the gamma minimization stopped short of the infimum (typical of "
                      "singular problems); the reported gamma is still a verified bound.",
                      SolverAccuracyWarning, stacklevel=2)
    if run.R is not None:
        nx, ny_ = _frame_norms(scaling, run.t_frame, sol)
        residuals["variable_bound"] = {"R": run.R, "frame": opts.bound_frame, "norm_X": nx, "norm_Y": ny_,
                                       "active": bool(max(nx, ny_) >= 0.99 * run.R)}
    residuals["statuses"] = statuses
    residuals["backoff_used"] = gamma_b / gamma_opt - 1.0
    K = controller_ss(P, Ak, Bk, Ck, Dk, name="K_lmi")
    return HinfResult(controller=K, gamma=gamma_b, gamma_opt=gamma_opt, verified_norm=rep.hinf_norm,
                      closed_loop_poles=rep.closed_loop_poles, closed_loop_stable=rep.closed_loop_stable,
                      solver_status=sol.status, solver_residuals=residuals, reconstruction_cond=cond,
                      method="lmi", options=opts, scaling=scaling.to_record(),
                      wall_time_s=time.perf_counter() - t0, verification=rep)
