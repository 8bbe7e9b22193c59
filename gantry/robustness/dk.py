"""D-K iteration (mu-synthesis) with rational D-scale fits (Namerikawa Sec. 3.1.4, (3.27)-(3.30), Sec. 4.4.3).

One iteration:

1. **K step** -- for the scaled plant ``P_D = diag(D(s), I) P diag(D(s)^{-1}, I)``
   find the (near) gamma-optimal central H-infinity controller
   (:func:`gantry.robustness.glover_doyle.gamma_optimal`).
2. **D step** -- compute the mu upper bound of ``F_l(P, K)(j omega)`` on a
   grid; its optimal scales ``d_i(omega)`` (:class:`~gantry.robustness.mu.MuSweep`)
   are fitted, block by block, by a stable, minimum-phase, biproper transfer
   function of the chosen order (:func:`fit_d_scale`).

Restriction: the D-scales of the iteration are scalar per block (``d_i(s) I``),
i.e. blocks must be full complex blocks or non-repeated scalars (the EMS and
pantograph structures (3.22), (4.24) are of this kind); real blocks are
treated as complex (no G-scaling in synthesis).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import control
import numpy as np
from scipy.optimize import least_squares

from gantry._validate import require_int_at_least
from gantry.errors import ConfigError, DimensionError
from gantry.robustness.glover_doyle import CentralController, central_controller, gamma_optimal
from gantry.systems.lft import closed_loop
from gantry.systems.plant import GeneralizedPlant
from gantry.robustness.mu import MuSweep, mu_sweep
from gantry.robustness.uncertainty import BlockStructure


@dataclass(frozen=True)
class DFit:
    """A fitted scale ``d(s) = g prod(s + z_i) / prod(s + p_i)`` (all z_i, p_i > 0).

    Attributes
    ----------
    sys : control.StateSpace
        The fitted d(s) (stable, minimum phase, biproper).
    order : int
        Number of poles (= number of zeros).
    rms_log_error : float
        RMS of log10|d(j w)| - log10(target) over the fitted points.
    """

    sys: control.StateSpace
    order: int
    rms_log_error: float


@dataclass(frozen=True)
class DKIteration:
    """One D-K step: the controller's gamma and the resulting mu peak."""

    gamma: float
    mu_peak: float
    omega_peak: float
    controller_order: int
    d_fit_errors: tuple[float, ...]


@dataclass(frozen=True)
class DKResult:
    """Result of :func:`dk_iteration`.

    Attributes
    ----------
    K : control.StateSpace
        Controller with the smallest mu peak found (u = K y).
    mu : MuSweep
        mu bounds of F_l(P, K) for that controller.
    history : tuple of DKIteration
        One record per K step (the first is the plain H-infinity design, D = I (3.27)).
    """

    K: control.StateSpace
    mu: MuSweep
    history: tuple[DKIteration, ...] = field(default_factory=tuple)


def fit_d_scale(omega: Sequence[float], d: Sequence[float], *, order: int) -> DFit:
    """Fit |d(j omega)| by a stable minimum-phase biproper transfer function (log-magnitude LSQ).

    Parameters
    ----------
    omega : array
        Frequencies [rad/s], > 0.
    d : array
        Target magnitudes, > 0.
    order : int
        0 (constant) to 4 real pole/zero pairs.

    Returns
    -------
    DFit
    """
    require_int_at_least("order", order, 0)
    if order > 4:
        raise ConfigError(f"The 'order' parameter must lie in [0, 4]. Got {order} instead.")
    w = np.asarray(omega, dtype=float)
    t = np.asarray(d, dtype=float)
    if w.shape != t.shape or w.ndim != 1 or w.size < 2 * order + 1:
        raise DimensionError(f"omega and d must be 1-D of equal length >= {2 * order + 1}; got {w.shape}, {t.shape}.")
    if np.any(w <= 0) or np.any(t <= 0):
        raise DimensionError("omega and d must be positive for a log-magnitude fit.")
    lt = np.log10(t)
    lw = np.log10(w)
    if order == 0:
        g = 10 ** np.mean(lt)
        return DFit(sys=control.ss([], [], [], [[g]]), order=0, rms_log_error=float(np.std(lt)))

    def mag(params: np.ndarray) -> np.ndarray:
        lg = params[0]
        zs = 10 ** params[1:1 + order]
        ps = 10 ** params[1 + order:]
        s = 1j * w
        h = np.full(w.shape, 10 ** lg, dtype=complex)
        for z, p in zip(zs, ps):
            h *= (s + z) / (s + p)
        return np.log10(np.abs(h))

    lo_w, hi_w = lw.min() - 1.0, lw.max() + 1.0
    corners = np.linspace(lw.min(), lw.max(), 2 * order + 2)[1:-1]
    best = None
    for shift in (0.0, 0.5, -0.5):
        # start: alternating zero/pole corners (lead or lag, chosen by the data)
        z0 = corners[0::2] + shift * 0.3
        p0 = corners[1::2] + shift * 0.3
        for zz, pp in ((z0, p0), (p0, z0)):
            x0 = np.concatenate([[np.mean(lt)], np.clip(zz, lo_w, hi_w), np.clip(pp, lo_w, hi_w)])
            x0[0] = np.mean(lt) - np.mean(mag(x0) - x0[0])
            lb = np.concatenate([[-np.inf], np.full(2 * order, lo_w)])
            ub = np.concatenate([[np.inf], np.full(2 * order, hi_w)])
            res = least_squares(lambda x: mag(x) - lt, x0, bounds=(lb, ub), method="trf")
            if best is None or res.cost < best.cost:
                best = res
    x = best.x
    zs = -(10 ** x[1:1 + order])
    ps = -(10 ** x[1 + order:])
    num = 10 ** x[0] * np.real(np.poly(zs))
    den = np.real(np.poly(ps))
    sys = control.ss(control.tf(num, den))
    err = float(np.sqrt(np.mean((mag(x) - lt) ** 2)))
    return DFit(sys=sys, order=order, rms_log_error=err)


def _scaled_plant(P: GeneralizedPlant, structure: BlockStructure,
                  fits: list[control.StateSpace | None]) -> GeneralizedPlant:
    """diag(D_z(s), I_ny) P diag(D_w(s)^{-1}, I_nu)."""
    left, right = [], []
    for i, b in enumerate(structure.blocks):
        f = fits[i]
        for _ in range(b.n_z):
            left.append(control.ss([], [], [], [[1.0]]) if f is None else f)
        for _ in range(b.n_w):
            right.append(control.ss([], [], [], [[1.0]]) if f is None else control.ss(control.tf(1, 1) / control.tf(f)))
    for _ in range(P.ny):
        left.append(control.ss([], [], [], [[1.0]]))
    for _ in range(P.nu):
        right.append(control.ss([], [], [], [[1.0]]))
    DL = control.append(*left)
    DR = control.append(*right)
    Ps = DL * P.sys * DR
    sys = control.ss(Ps.A, Ps.B, Ps.C, Ps.D, inputs=list(P.w_names + P.u_names), outputs=list(P.z_names + P.y_names))
    return GeneralizedPlant(sys, w=P.w_names, u=P.u_names, z=P.z_names, y=P.y_names, name=f"{P.name}_D")


def dk_iteration(P: GeneralizedPlant, structure: BlockStructure, *,
                 omega: Sequence[float], d_order: int = 1, max_iter: int = 3, gamma_rtol: float = 1e-3,
                 K0: control.StateSpace | None = None) -> DKResult:
    """mu-synthesis by D-K iteration (Sec. 3.1.4).

    Parameters
    ----------
    P : GeneralizedPlant
        Generalized plant; its w and z ordered as ``structure``.
    structure : BlockStructure
        Uncertainty + performance blocks (e.g. (3.22)); scalar-scaled blocks only.
    omega : array
        Frequency grid for the mu analysis and the D fits [rad/s].
    d_order : int
        Order of each fitted D scale (0..4); the thesis uses 1 (Sec. 3.1.4).
    max_iter : int
        Number of D-K steps after the first H-infinity design.
    gamma_rtol : float
        Relative tolerance of the gamma bisection in each K step.
    K0 : control.StateSpace, optional
        Initial controller (skips the first K step).

    Returns
    -------
    DKResult
    """
    require_int_at_least("max_iter", max_iter, 0)
    for b in structure.blocks:
        if b.is_scalar and b.size > 1:
            raise ConfigError(
                f"dk_iteration supports scalar D-scales only; block {b.name!r} is a repeated scalar of size {b.size}.")
    if structure.n_z != P.nz or structure.n_w != P.nw:
        raise DimensionError(
            f"Plant has nw={P.nw} exogenous inputs / nz={P.nz} performance outputs; structure needs "
            f"w={structure.n_w}, z={structure.n_z}.")
    w = np.asarray(omega, dtype=float)
    history: list[DKIteration] = []
    fits: list[control.StateSpace | None] = [None] * len(structure.blocks)
    fit_err: tuple[float, ...] = ()
    best: tuple[float, control.StateSpace, MuSweep] | None = None
    for it in range(max_iter + 1):
        if it == 0 and K0 is not None:
            K, gam = K0, float("nan")
        else:
            Ps = _scaled_plant(P, structure, fits)
            res: CentralController = gamma_optimal(Ps, rtol=gamma_rtol)
            # back off 1 % from the optimum: the central controller at gamma_opt is ill-conditioned
            res = central_controller(Ps, gamma=res.gamma * 1.01)
            K, gam = res.K, res.gamma
        cl = closed_loop(P, K)
        sw = mu_sweep(cl, structure, w, lower=False)
        history.append(DKIteration(gamma=gam, mu_peak=sw.peak_upper, omega_peak=sw.omega_peak,
                                   controller_order=K.nstates, d_fit_errors=fit_err))
        if best is None or sw.peak_upper < best[0]:
            best = (sw.peak_upper, K, sw)
        if it == max_iter:
            break
        new_fits: list[control.StateSpace | None] = []
        errs = []
        for i in range(len(structure.blocks)):
            if i == len(structure.blocks) - 1:
                new_fits.append(None)  # normalization: last block's scale is 1
                continue
            f = fit_d_scale(w, sw.d_scales[:, i], order=d_order)
            new_fits.append(f.sys)
            errs.append(f.rms_log_error)
        fits, fit_err = new_fits, tuple(errs)
    assert best is not None
    cl = closed_loop(P, best[1])
    final = mu_sweep(cl, structure, w, lower=True)
    return DKResult(K=best[1], mu=final, history=tuple(history))
