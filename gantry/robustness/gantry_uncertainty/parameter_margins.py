"""Real-parameter margins of the gantry loop (k, F_v, M_H): mu beside the exact value.

The closed-loop A is affine in each real parameter, so ``A(delta) = A_0 + delta
B_p C_p`` is an exact LFT (:func:`affine_lft`). Its mu (real block treated as
complex: valid, conservative) is set beside the exact margin of an eigenvalue
sweep (:func:`eigen_sweep_margin`) and, for rank-one blocks, the real mu from
the Nyquist crossings of M(j omega) (:func:`real_mu_rank_one`).
:func:`quantity_of_uncertainty` is the iteration of Namerikawa Section 2.4.1
on the belt stiffness.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Literal

import control
import numpy as np

from gantry._validate import require_nonnegative, require_positive
from gantry.blocks.loop import LoopParameters
from gantry.errors import ConfigError, StabilizabilityError
from gantry.params import PROTOTYPE, GantryParameters
from gantry.robustness.gantry_uncertainty.loop import DEFAULT_OMEGA, closed_loop_function, spectral_abscissa
from gantry.robustness.mu import mu_sweep
from gantry.robustness.uncertainty import BlockStructure, real_scalar
from gantry.systems.freqresp import freqresp

__all__ = ["ParametricLFT", "affine_lft", "eigen_sweep_margin", "real_mu_rank_one", "ParameterMargin",
           "parameter_margin", "QuantityResult", "quantity_of_uncertainty", "percent_text"]


@dataclass(frozen=True)
class ParametricLFT:
    """``A(delta) = A0 + delta B_p C_p`` with the seen-by-delta system M(s) = C_p (sI - A0)^{-1} B_p.

    Attributes
    ----------
    name : str
        Parameter name.
    A0, B_p, C_p : ndarray
        Nominal closed-loop matrix and the rank-r factors.
    rank : int
        r, the repetition of the real scalar block delta I_r.
    nominal, unit : float
        The parameter is ``p = nominal + delta * unit``.
    """

    name: str
    A0: np.ndarray
    B_p: np.ndarray
    C_p: np.ndarray
    rank: int
    nominal: float
    unit: float

    def M(self) -> control.StateSpace:
        """M(s) = C_p (sI - A0)^{-1} B_p (w = delta z closes the loop with w -> B_p, z = C_p x)."""
        return control.ss(self.A0, self.B_p, self.C_p, np.zeros((self.rank, self.rank)))

    def A(self, delta: float) -> np.ndarray:
        """Closed-loop matrix at relative variation delta."""
        return self.A0 + delta * self.B_p @ self.C_p

    @property
    def structure(self) -> BlockStructure:
        """The real scalar block delta I_r."""
        return BlockStructure.of(real_scalar(self.name, self.rank))


def affine_lft(name: str, A_of: Callable[[float], np.ndarray], nominal: float, unit: float, *,
               rank_tol: float = 1e-10) -> ParametricLFT:
    """Extract ``A(p0 + delta*unit) = A0 + delta B C`` from an affine matrix function (checked).

    Raises
    ------
    ConfigError
        If A is not affine in the parameter (second difference not ~0).
    """
    A0 = A_of(nominal)
    Ap = A_of(nominal + unit)
    Am = A_of(nominal - unit)
    dA = Ap - A0
    scale = max(1.0, float(np.max(np.abs(A0))))
    if np.max(np.abs(Ap + Am - 2 * A0)) > 1e-8 * scale:
        raise ConfigError(f"The closed-loop matrix is not affine in {name!r}; cannot build an exact LFT.")
    U, s, Vt = np.linalg.svd(dA)
    r = int(np.sum(s > rank_tol * max(s[0], 1e-300)))
    if r == 0:
        raise ConfigError(f"The closed loop does not depend on {name!r}.")
    sq = np.sqrt(s[:r])
    return ParametricLFT(name=name, A0=A0, B_p=U[:, :r] * sq, C_p=(Vt[:r].T * sq).T, rank=r,
                         nominal=float(nominal), unit=float(unit))


def eigen_sweep_margin(A_of_delta: Callable[[float], np.ndarray], *, delta_max: float,
                       n_grid: int = 400, tol: float = 1e-6) -> float:
    """Smallest delta in (0, delta_max] at which A(delta) has an eigenvalue with Re >= 0.

    A grid (denser near 0) locates the first unstable point; bisection refines
    the boundary to ``tol`` (relative). Returns inf if stable on the whole grid.
    A(0) must be stable.
    """
    require_positive("delta_max", delta_max)
    if spectral_abscissa(A_of_delta(0.0)) >= 0:
        raise StabilizabilityError("The nominal closed loop is unstable; no stability margin exists.")
    grid = delta_max * np.linspace(0, 1, n_grid + 1)[1:] ** 2
    prev = 0.0
    for d in grid:
        if spectral_abscissa(A_of_delta(d)) >= 0:
            lo, hi = prev, d
            while hi - lo > tol * max(hi, 1e-12):
                mid = 0.5 * (lo + hi)
                if spectral_abscissa(A_of_delta(mid)) >= 0:
                    hi = mid
                else:
                    lo = mid
            return float(0.5 * (lo + hi))
        prev = d
    return float("inf")


def real_mu_rank_one(M: control.StateSpace, omega: np.ndarray) -> tuple[float, float]:
    """Exact real mu peak of a SISO M(j omega) (rank-one real block): max |M| where Im M = 0.

    Checks omega = 0 and every sign change of Im M on the grid (refined by
    bisection). Returns (peak, omega_at_peak). Note M(jw) real with M > 0 means
    delta = +1/M destabilizes, M < 0 means delta = -1/M.
    """
    w = np.concatenate([[0.0], np.asarray(omega, dtype=float)])
    R = freqresp(M, w)[:, 0, 0]
    best, wbest = abs(R[0].real), 0.0
    im = R.imag
    for i in range(1, w.size - 1):
        if im[i] == 0 or np.sign(im[i]) != np.sign(im[i + 1]):
            lo, hi = w[i], w[i + 1]
            flo = im[i]
            for _ in range(60):
                mid = 0.5 * (lo + hi)
                fm = freqresp(M, [mid])[0, 0, 0].imag
                if np.sign(fm) == np.sign(flo):
                    lo, flo = mid, fm
                else:
                    hi = mid
            val = abs(freqresp(M, [0.5 * (lo + hi)])[0, 0, 0].real)
            if val > best:
                best, wbest = val, 0.5 * (lo + hi)
    return float(best), float(wbest)


@dataclass(frozen=True)
class ParameterMargin:
    """Robust-stability margin of one real parameter, mu beside the exact value.

    Attributes
    ----------
    name : str
        Parameter ("k", "F_v", "M_H").
    nominal : float
        Nominal value (SI).
    mu_peak : float
        Peak of the mu upper bound of delta I_r treated as complex (per unit relative variation).
    omega_peak : float
        Frequency of the peak [rad/s].
    mu_margin : float
        1/mu_peak: guaranteed relative variation (e.g. 0.25 = +-25 %).
    exact_minus, exact_plus : float
        First destabilizing relative variation below and above nominal
        (eigenvalue sweep; inf if none within the searched range).
    exact_margin : float
        min(exact_minus, exact_plus): the symmetric exact margin.
    real_mu_margin : float or None
        1/(real mu peak) from the Nyquist crossings (rank-one blocks only), a second exact value.
    conservatism : float
        exact_margin / mu_margin (>= 1; 1 = mu is exact).
    summary : str
        E.g. "robustly stable for k within +-12.3 % (mu) / -40.1 %..+inf (exact)".
    """

    name: str
    nominal: float
    mu_peak: float
    omega_peak: float
    mu_margin: float
    exact_minus: float
    exact_plus: float
    exact_margin: float
    real_mu_margin: float | None
    conservatism: float
    summary: str


def percent_text(x: float) -> str:
    """A relative value as a percentage with one decimal ("12.3 %"), or "inf"."""
    return "inf" if not np.isfinite(x) else f"{100 * x:.1f} %"


def parameter_margin(K: control.StateSpace, name: Literal["k", "F_v", "M_H"], *,
                     lp: LoopParameters = LoopParameters(), params: GantryParameters = PROTOTYPE,
                     omega: np.ndarray = DEFAULT_OMEGA, delta_max: float = 20.0) -> ParameterMargin:
    """mu margin and exact margin of one real parameter at a frozen head position.

    Parameters
    ----------
    K : control.StateSpace
        Position controller (inputs from {"r", "e_J", "e_T"}, output u_K).
    name : {"k", "F_v", "M_H"}
        The parameter. k and F_v: relative variation of the value. M_H: relative
        variation of c = M_H/(1 + M_H |W(x_H)|^2) for mu, mapped to M_H in the summary;
        the exact sweep is done directly in M_H.
    lp : LoopParameters
        Nominal loop (x_H, N, ...).
    omega : array
        mu frequency grid [rad/s].
    delta_max : float
        Largest relative increase searched by the eigenvalue sweep (decreases
        stop at the physical bound -1, i.e. value 0).
    """
    if name not in ("k", "F_v", "M_H"):
        raise ConfigError(f"The 'name' parameter must be one of ['k', 'F_v', 'M_H']. Got {name!r} instead.")
    if name == "M_H":
        from gantry.model.modes import beam_modes

        wv = beam_modes(params.beam, lp.N).W(lp.x_H)
        a = float(wv @ wv)
        c0 = lp.M_H / (1 + lp.M_H * a)
        lft = affine_lft("M_H", closed_loop_function("c", lp, params, K), c0, c0)
        nominal = lp.M_H

        def A_exact(rel: float) -> np.ndarray:
            return closed_loop_function("M_H", lp, params, K)(lp.M_H * (1 + rel))
    else:
        nominal = getattr(lp, name)
        lft = affine_lft(name, closed_loop_function(name, lp, params, K), nominal, nominal)

        def A_exact(rel: float) -> np.ndarray:
            return lft.A(rel)
    if spectral_abscissa(lft.A0) >= 0:
        raise StabilizabilityError(f"The nominal gantry loop at x_H = {lp.x_H} is unstable with this controller.")
    sw = mu_sweep(lft.M(), lft.structure, omega, lower=False)
    mu_margin = 1.0 / sw.peak_upper if sw.peak_upper > 0 else np.inf
    ex_plus = eigen_sweep_margin(A_exact, delta_max=delta_max)
    ex_minus = eigen_sweep_margin(lambda d: A_exact(-d), delta_max=0.999999)
    ex = min(ex_plus, ex_minus)
    rmu = None
    if lft.rank == 1 and name != "M_H":
        pk, _ = real_mu_rank_one(lft.M(), omega)
        rmu = 1.0 / pk if pk > 0 else np.inf
    cons = ex / mu_margin if np.isfinite(ex) and mu_margin > 0 else np.inf
    lo_txt = "down to 0 (no loss)" if not np.isfinite(ex_minus) or ex_minus >= 0.999 else f"-{percent_text(ex_minus)}"
    hi_txt = f"+{percent_text(ex_plus)}" if np.isfinite(ex_plus) else f"no loss up to +{percent_text(delta_max)}"
    if name == "M_H":
        # map the c-margin back: c = c0 (1 +- m) -> M_H = c / (1 - c a)
        m = mu_margin
        lo_c, hi_c = c0 * (1 - m), c0 * (1 + m)
        lo_M = max(lo_c, 0.0) / (1 - max(lo_c, 0.0) * a)
        hi_M = hi_c / (1 - hi_c * a) if hi_c * a < 1 else np.inf
        ex_lo = 0.0 if not np.isfinite(ex_minus) else nominal * (1 - ex_minus)
        ex_hi = nominal * (1 + ex_plus)
        summary = (f"robustly stable for M_H in [{lo_M:.3g}, {hi_M:.3g}] kg (mu, via c) / "
                   f"[{ex_lo:.3g}, {ex_hi:.3g}] kg (exact eigenvalue sweep)")
    else:
        summary = (f"robustly stable for {name} within +-{percent_text(mu_margin)} (mu, real treated as complex) / "
                   f"{lo_txt} .. {hi_txt} (exact eigenvalue sweep)")
    return ParameterMargin(name=name, nominal=float(nominal), mu_peak=sw.peak_upper, omega_peak=sw.omega_peak,
                           mu_margin=float(mu_margin), exact_minus=float(ex_minus), exact_plus=float(ex_plus),
                           exact_margin=float(ex), real_mu_margin=rmu, conservatism=float(cons), summary=summary)


@dataclass(frozen=True)
class QuantityResult:
    """Largest belt-stiffness variation tolerated (Namerikawa Section 2.4.1 iteration).

    Attributes
    ----------
    mu_variation : float
        Largest relative k variation X with sup mu < 1 for the structure
        {k: +-X, F_v: +-fv_variation} (bisection on X, real blocks as complex).
    exact_variation : float
        Largest X such that the loop is stable for all k in [k0(1-X), k0(1+X)] and
        F_v at its nominal and extreme values (eigenvalue sweep).
    iterations : list of (X, mu_peak)
        The bisection history (Step 5 "judgement" of the iterative design).
    fv_variation : float
        Fixed friction uncertainty used alongside.
    """

    mu_variation: float
    exact_variation: float
    iterations: list
    fv_variation: float


def quantity_of_uncertainty(K: control.StateSpace, *, lp: LoopParameters = LoopParameters(),
                            params: GantryParameters = PROTOTYPE, fv_variation: float = 0.5,
                            omega: np.ndarray | None = None, x_max: float = 4.0, tol: float = 0.01
                            ) -> QuantityResult:
    """Bisect the belt-stiffness uncertainty size until robust stability is lost (Sec. 2.4.1).

    For each trial size X the set G (Step 1) is ``k = k0 (1 + X delta_k)``,
    ``F_v = F_v0 (1 + fv_variation delta_F)``; the mu test (Step 5) is
    ``sup_w mu < 1`` with the structure diag(delta_k, delta_F I_2). Because A
    is affine in k and F_v separately (no product terms), the joint LFT is
    exact with blocks of rank 1 and 2.
    """
    require_nonnegative("fv_variation", fv_variation)
    require_positive("x_max", x_max)
    w = DEFAULT_OMEGA[::3] if omega is None else omega
    k0, f0 = lp.k, lp.F_v
    Ak = affine_lft("k", closed_loop_function("k", lp, params, K), k0, k0)
    has_fv = fv_variation > 0 and f0 > 0
    if has_fv:
        Af = affine_lft("F_v", closed_loop_function("F_v", lp, params, K), f0, f0 * fv_variation)
    A0 = Ak.A0

    def peak(X: float) -> float:
        Bs = [X * Ak.B_p]
        Cs = [Ak.C_p]
        blocks = [real_scalar("k", Ak.rank)]
        if has_fv:
            Bs.append(Af.B_p)
            Cs.append(Af.C_p)
            blocks.append(real_scalar("F_v", Af.rank))
        B = np.hstack(Bs)
        C = np.vstack(Cs)
        M = control.ss(A0, B, C, np.zeros((C.shape[0], B.shape[1])))
        return mu_sweep(M, BlockStructure(tuple(blocks)), w, lower=False).peak_upper

    hist = []
    lo, hi = 0.0, x_max
    p_hi = peak(hi)
    hist.append((hi, p_hi))
    if p_hi < 1:
        lo = hi
    else:
        while hi - lo > tol * max(hi, 1e-9):
            mid = 0.5 * (lo + hi)
            p = peak(mid)
            hist.append((mid, p))
            if p < 1:
                lo = mid
            else:
                hi = mid
    # exact: stable for all k in the interval at F_v nominal and at its extremes
    fvals = [0.0] + ([-1.0, 1.0] if has_fv else [])
    ex = np.inf
    for fd in fvals:
        base = A0 + (fd * Af.B_p @ Af.C_p if has_fv else 0.0)

        def A_of(d: float, base=base) -> np.ndarray:
            return base + d * Ak.B_p @ Ak.C_p

        if spectral_abscissa(base) >= 0:
            ex = 0.0
            break
        ex = min(ex, eigen_sweep_margin(A_of, delta_max=20.0), eigen_sweep_margin(lambda d: A_of(-d), delta_max=0.999999))
    return QuantityResult(mu_variation=float(lo), exact_variation=float(ex), iterations=hist,
                          fv_variation=float(fv_variation))
