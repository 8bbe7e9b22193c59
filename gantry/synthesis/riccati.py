"""LTI H-infinity synthesis by Riccati equations (Glover-Doyle, via SLICOT SB10FD).

A second, independent algorithm for the problem of Section 4.1.1: for a
given gamma, SB10FD computes the Glover-Doyle (1988) central controller from
the two H-inf Riccati equations, or reports that gamma is not admissible.
The minimal gamma is found by a **bounded** bisection on
``[gamma_low, gamma_high]`` (python-control's ``hinfsyn`` starts SB10AD at
1e100 and can hang on infeasible problems).

Only *regular* problems are handled: D12 full column rank, D21 full row
rank (relative smallest singular value >= 1e-8 after the u/y normalization of
:mod:`gantry.synthesis.scaling`), and no invariant zeros on the imaginary axis. Singular problems
(e.g. the thesis's ``W_z2 = 1e-10``) raise ConfigError; use
:func:`gantry.synthesis.lmi.hinf_lmi` for them.

A gamma counts as achieved if SB10FD succeeds and the controller passes
:func:`gantry.synthesis.verify.check_controller` with tolerance 1e-6 on the
scaled plant (SB10FD alone can return a stabilizing controller whose
closed-loop norm exceeds gamma many times near the optimum). The controller returned is computed at
``(1 + options.backoff) * gamma_opt`` (as for the LMI method) and verified
on the original plant.
"""

from __future__ import annotations

import math
import time

import numpy as np

from gantry._validate import require_int_at_least, require_positive
from gantry.errors import ConfigError, DimensionError, InfeasibleError, SolverError
from gantry.synthesis.options import SynthesisOptions
from gantry.systems.plant import GeneralizedPlant
from gantry.synthesis.scaling import PlantScaling, compute_scaling
from gantry.synthesis.verify import HinfResult, absorb_D22, check_controller, controller_ss, verify_controller

#: relative sigma_min of D12 / D21 (after u/y normalization) below which the problem counts as singular
_REGULAR_TOL = 1e-8

_SINGULAR_INFO = {1: "[A - jwI, B2; C1, D12] loses column rank on the imaginary axis",
                  2: "[A - jwI, B1; C2, D21] loses row rank on the imaginary axis",
                  3: "D12 does not have full column rank",
                  4: "D21 does not have full row rank"}


def _sb10fd(Ps: GeneralizedPlant, gamma: float):
    """One SB10FD call. Returns (K tuple, rcond) or (None, info)."""
    import slycot
    from slycot.exceptions import SlycotArithmeticError, SlycotParameterError

    A, B, C, D = Ps.packed()
    try:
        Ak, Bk, Ck, Dk, rcond = slycot.sb10fd(Ps.n, Ps.nw + Ps.nu, Ps.nz + Ps.ny, Ps.nu, Ps.ny, gamma,
                                              A, B, C, D)
    except SlycotArithmeticError as exc:
        info = int(getattr(exc, "info", -1))
        if info in _SINGULAR_INFO:
            raise ConfigError(f"{Ps.name}: the H-inf problem is singular ({_SINGULAR_INFO[info]}); "
                              "the Riccati method needs a regular problem - use hinf_lmi.") from exc
        return None, info
    except SlycotParameterError as exc:
        raise DimensionError(f"{Ps.name}: SB10FD rejected the dimensions: {exc}") from exc
    return (Ak, Bk, Ck, Dk), rcond


def _admissible(Ps: GeneralizedPlant, gamma: float):
    """SB10FD succeeds at gamma and its controller passes :func:`check_controller` (tol 1e-6).

    SB10FD's own admissibility tests are not enough numerically: near the
    optimum it can return a stabilizing controller whose closed-loop norm is
    far above gamma, so every candidate is checked.
    """
    K, rc = _sb10fd(Ps, gamma)
    if K is None:
        return None, rc
    if not np.all(np.isfinite(K[0])):
        return None, "non-finite controller"
    rep = check_controller(Ps, K, gamma=gamma, tol=1e-6)
    if not rep.passed:
        return None, rep.failures
    return K, rc


def hinf_riccati(P: GeneralizedPlant, *, gamma_low: float | None = None, gamma_high: float | None = None,
                 rtol: float = 1e-4, max_iter: int = 60,
                 options: SynthesisOptions | None = None) -> HinfResult:
    """LTI H-inf controller by Glover-Doyle Riccati formulas with bounded gamma bisection.

    Solves the problem of Theorem 4.2 (closed loop (4.3) stable with
    ``||G_cl||_inf < gamma``) for regular plants.

    Parameters
    ----------
    P : GeneralizedPlant
        Regular generalized plant (4.1); D22 may be nonzero.
    gamma_low : float, optional
        A gamma known not to be achievable (default: ``1e-6 * gamma_high``
        or the first non-admissible value found going down).
    gamma_high : float, optional
        A gamma known to be achievable (default: found by doubling from 1 up
        to ``options.gamma_max``).
    rtol : float
        Stop when ``(gamma_high - gamma_low) <= rtol * gamma_high``.
    max_iter : int
        Limit on the number of SB10FD calls in the bisection.
    options : SynthesisOptions, optional
        ``scale``, ``frequency_scale``, ``backoff``, ``gamma_max``,
        ``verify_tol`` and ``max_cond`` are used.

    Returns
    -------
    HinfResult
        ``gamma_opt`` is the smallest admissible gamma found, ``gamma``
        the back-off gamma at which the returned controller was computed.

    Raises
    ------
    ConfigError
        The problem is singular.
    StabilizabilityError, DimensionError, InfeasibleError, VerificationError
    """
    t0 = time.perf_counter()
    opts = SynthesisOptions() if options is None else options
    require_positive("rtol", rtol)
    require_int_at_least("max_iter", max_iter, 1)
    if not isinstance(P, GeneralizedPlant):
        raise DimensionError(f"P must be a GeneralizedPlant; got {type(P).__name__}.")
    if P.nu == 0 or P.ny == 0 or P.n == 0:
        raise DimensionError(f"{P.name}: H-inf synthesis needs n, nu, ny >= 1; got n={P.n}, "
                             f"nu={P.nu}, ny={P.ny}.")
    if P.nz < P.nu or P.nw < P.ny:
        raise ConfigError(f"{P.name}: the H-inf problem is singular (nz={P.nz} < nu={P.nu} or "
                          f"nw={P.nw} < ny={P.ny}); use hinf_lmi.")
    P0 = P.without_D22()
    # no D12 floor here: the regularity test must see D12, D21 as they are (unit u/y normalization)
    scaling = (compute_scaling(P0, omega0=opts.frequency_scale, d12_floor=0.0) if opts.scale
               else PlantScaling.identity(P0))
    Ps = scaling.apply(P0)
    Ps.check_stabilizable_detectable()
    if not Ps.is_regular(tol=_REGULAR_TOL):
        r12, r21 = Ps.rank_D12_D21()
        raise ConfigError(f"{P.name}: the H-inf problem is singular (relative sigma_min(D12) = {r12:.3g}, "
                          f"sigma_min(D21) = {r21:.3g}); the Riccati method needs D12 of full column "
                          "rank and D21 of full row rank - use hinf_lmi.")
    calls = 0
    hi = None if gamma_high is None else require_positive("gamma_high", gamma_high)
    lo = None if gamma_low is None else require_positive("gamma_low", gamma_low)
    if hi is not None:
        K_hi, _ = _admissible(Ps, hi)
        calls += 1
        if K_hi is None:
            raise InfeasibleError(f"{P.name}: gamma_high = {hi:.6g} is not achievable.")
    else:
        g = 1.0 if lo is None else 2.0 * lo
        while True:
            K_hi, _ = _admissible(Ps, g)
            calls += 1
            if K_hi is not None:
                hi = g
                break
            lo = g if lo is None or g > lo else lo
            g *= 2.0
            if g > opts.gamma_max:
                raise InfeasibleError(f"{P.name}: no admissible gamma <= gamma_max = {opts.gamma_max:.3g} "
                                      "(Riccati method).")
    if lo is None:
        # go down to find a non-admissible gamma
        g = hi / 2.0
        while g > 1e-12 * hi:
            K, _ = _admissible(Ps, g)
            calls += 1
            if K is None:
                lo = g
                break
            hi = g
            g /= 2.0
        else:
            lo = 0.0
    if lo >= hi:
        raise ConfigError(f"gamma_low = {lo:.6g} must be < gamma_high = {hi:.6g}.")
    it = 0
    while hi - lo > rtol * hi and it < max_iter:
        g = math.sqrt(lo * hi) if lo > 0 else hi / 2.0
        K, _ = _admissible(Ps, g)
        calls += 1
        it += 1
        if K is None:
            lo = g
        else:
            hi = g
    gamma_opt = hi
    gamma_b = (1.0 + opts.backoff) * gamma_opt
    Ks, rc = _sb10fd(Ps, gamma_b)
    if Ks is None:
        raise SolverError(f"{P.name}: SB10FD failed at the back-off gamma {gamma_b:.6g} (info {rc}).")
    rc_arr = np.asarray(rc, dtype=float)
    cond = float(1.0 / np.min(rc_arr)) if np.all(rc_arr > 0) else math.inf
    Ak, Bk, Ck, Dk = scaling.unscale_controller(*Ks)
    Ak, Bk, Ck, Dk = absorb_D22(Ak, Bk, Ck, Dk, P.D22)
    K = controller_ss(P, Ak, Bk, Ck, Dk, name="K_riccati")
    # the SB10FD condition estimates are reported, not enforced: the closed loop is verified
    rep = verify_controller(P, K, gamma=gamma_b, tol=opts.verify_tol, reconstruction_cond=cond)
    residuals = {"sb10fd_calls": calls, "bisection_iterations": it, "gamma_low": lo, "gamma_high": hi,
                 "rcond": np.asarray(rc).tolist()}
    return HinfResult(controller=K, gamma=gamma_b, gamma_opt=gamma_opt, verified_norm=rep.hinf_norm,
                      closed_loop_poles=rep.closed_loop_poles, closed_loop_stable=rep.closed_loop_stable,
                      solver_status="optimal", solver_residuals=residuals, reconstruction_cond=cond,
                      method="riccati", options=opts, scaling=scaling.to_record(),
                      wall_time_s=time.perf_counter() - t0, verification=rep)
