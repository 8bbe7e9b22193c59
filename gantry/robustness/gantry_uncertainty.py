"""Uncertainty descriptions and robust-stability margins of the gantry y-axis loop.

The gantry thesis checked robust stability only by simulation; small-gain
arguments "were not found very expressive" (Sections 4.1.2, 6), and the
positioning performance is sensitive to belt tension and friction (Section 6).
This module quantifies that with the structured singular value and, side by
side, with the exact answer for real parameters (a direct eigenvalue sweep).

Evaluation loop (linear, frozen x_H)
------------------------------------
:func:`gantry.blocks.loop.evaluation_loop` couples, in physical coordinates,

* the beam (2.17) with ``N`` flexible modes and the head mass
  (``M(x_H) = I + M_H W W^T``),
* the belt drive (2.23)-(2.24) with belt stiffness ``k``: ``F_t = k (r_1 phi_1 - y_J)``
  acting on the joint,
* the inner-loop compensator (3.5), *designed with the nominal k and M*
  (it does not know the actual belt stiffness),
* the viscous part ``F_v v`` of the friction (2.16), split between joint and
  tip guides with ``friction_joint_fraction`` (default 0.5, as the simulator);
  the Coulomb part is a bounded disturbance and does not enter stability.

Its input is the force command ``u_K``, its outputs ``y_J`` and ``y_T``.
The controller closes ``u_K = K e`` with ``e_J = r - y_J`` (``e_T = r - y_T``).

Uncertainties
-------------
``k``, ``F_v``
    Real parameters; the closed-loop A is affine in each, so
    ``A(delta) = A_0 + delta B_p C_p`` exactly (rank 1 for k, 2 for F_v): a real
    scalar block (repeated for F_v). ``delta`` is the relative variation
    (delta = 0.3 means +30 %).
``M_H``
    Enters through ``c = M_H / (1 + M_H |W(x_H)|^2)`` (Sherman-Morrison form of
    M^{-1}), in which A is affine; the LFT is built in c and the margin mapped
    back to an M_H interval.
``x_H``
    Head position as an additive dynamic perturbation covering
    ``G(x_H) - G(x_H0)`` over ``x_H`` in [0.2, 0.6] by a fitted weight
    (Namerikawa (2.61)-(2.63)); a 1 x n_y full complex block.
``modes``
    Unmodelled bending modes 2..5: additive weight covering
    ``G_5(x_H) - G_1(x_H)``; nominal loop with the 1-mode beam.

Margins
-------
For each real parameter: ``mu`` (real block treated as complex -- valid,
conservative), the exact margin by an eigenvalue sweep of ``A_0 + delta B C``
(fine grid + bisection, both signs), and for rank-one blocks the real-mu value
from the Nyquist crossings of ``M(j omega)`` (a second exact method). For
dynamic blocks: ``mu`` (= sigma_max, exact for a single full block) and the
direct check over the real family (eigenvalues at each x_H, or with the
5-mode beam).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable, Literal, Mapping, Sequence

import control
import numpy as np

from gantry._validate import require_nonnegative, require_positive
from gantry.errors import ConfigError, DimensionError, StabilizabilityError
from gantry.params import PROTOTYPE, GantryParameters
from gantry.blocks.loop import LoopParameters, error_loop_matrix, evaluation_loop
from gantry.robustness.dk import fit_d_scale
from gantry.systems.freqresp import freqresp
from gantry.systems.lft import abcd, lft
from gantry.robustness.mu import mu_sweep
from gantry.robustness.uncertainty import BlockStructure, complex_full, real_scalar

DEFAULT_OMEGA = np.logspace(0, 4.5, 300)
"""Default frequency grid [rad/s] for the mu sweeps of the gantry loop."""

X_H_RANGE = (0.2, 0.6)
"""Head-position range of the design envelope (Section 2.3) [m]."""


# =========================================================================== controller handling
_DEFAULT_INPUTS = {1: ("e_J",), 2: ("r", "e_J"), 3: ("r", "e_J", "e_T")}


def as_controller(obj, *, input_names: Sequence[str] | None = None) -> control.StateSpace:
    """A position controller as a ``control.StateSpace`` with named inputs.

    ``obj`` is a StateSpace or an (A, B, C, D) tuple (e.g. ``GSDesign.continuous_controller(x_H)``).
    Inputs are named ``input_names`` if given; else a StateSpace keeps names from
    {"r", "e_J", "e_T"}, and unnamed inputs are read by count: 1 -> (e_J,),
    2 -> (r, e_J), 3 -> (r, e_J, e_T) (the thesis's LTI/GS1-GS2 and GS3 controllers).
    """
    if isinstance(obj, control.StateSpace):
        A, B, C, D = abcd(obj)
        labels = list(getattr(obj, "input_labels", []))
    else:
        try:
            A, B, C, D = (np.atleast_2d(np.asarray(M, dtype=float)) for M in obj)
        except (TypeError, ValueError):
            raise ConfigError(f"A controller must be a StateSpace or an (A, B, C, D) tuple; got {type(obj).__name__}.") from None
        labels = []
    m = D.shape[1]
    if input_names is not None:
        names = tuple(input_names)
    elif labels and set(labels) <= {"r", "e_J", "e_T"}:
        names = tuple(labels)
    elif m in _DEFAULT_INPUTS:
        names = _DEFAULT_INPUTS[m]
    else:
        raise ConfigError(f"Cannot name the {m} controller inputs; pass input_names from ['r', 'e_J', 'e_T'].")
    if len(names) != m:
        raise DimensionError(f"Controller has {m} inputs; got {len(names)} input names {list(names)}.")
    if A.size == 0:
        return control.ss([], [], [], D, inputs=list(names), outputs=["u_K"])
    return control.ss(A, B, C, D, inputs=list(names), outputs=["u_K"])


def error_controller(K) -> tuple[control.StateSpace, tuple[int, ...]]:
    """The error channels of a position controller and the plant outputs they read.

    ``K`` (see :func:`as_controller`) has inputs from {"r", "e_J", "e_T"} and one
    output u_K. Returns (K_e, output_indices): K_e keeps the columns of the error
    inputs, output_indices index [y_J, y_T].
    """
    K = as_controller(K)
    labels = list(K.input_labels)
    cols, outs = [], []
    for i, lab in enumerate(labels):
        if lab == "e_J":
            cols.append(i)
            outs.append(0)
        elif lab == "e_T":
            cols.append(i)
            outs.append(1)
    if not cols:
        raise ConfigError(f"The controller has no error input e_J/e_T; inputs are {labels}.")
    A, B, C, D = abcd(K)
    if C.shape[0] != 1:
        raise DimensionError(f"The position controller must have one output u_K; got {C.shape[0]}.")
    return control.ss(A, B[:, cols], C, D[:, cols]), tuple(outs)


def stored_controller(design) -> "control.StateSpace | Callable[[float], control.StateSpace]":
    """Continuous controller of a stored design (``gantry.io.controller_store.StoredDesign``).

    LTI: a StateSpace with the record's input names. GS: a callable x_H ->
    StateSpace frozen at theta = x_H, theta_dot = 0, by the two-dimensional
    interpolation (4.28) of the stored continuous grid controllers: linear in
    theta between the neighbouring grid points (4.23)-(4.25), and in theta_dot with
    eta_d = -theta_d1 / (theta_d2 - theta_d1) (the one-dimensional case after (4.28)).
    """
    A, B, C, D = (np.asarray(M, dtype=float) for M in design.matrices("cont"))
    inputs = tuple(design.record.get("inputs", ()))
    if design.kind == "LTI":
        return as_controller((A, B, C, D), input_names=inputs or None)
    grid = np.asarray(design.arrays["theta_grid"], dtype=float)
    rate = np.asarray(design.arrays["rate_pair"], dtype=float)
    eta_d = -rate[0] / (rate[1] - rate[0])

    def at(x_H: float) -> control.StateSpace:
        x = float(np.clip(x_H, grid[0], grid[-1]))
        kap = int(np.clip(np.searchsorted(grid, x, side="right") - 1, 0, grid.size - 2))
        eta = (x - grid[kap]) / (grid[kap + 1] - grid[kap])

        def mix(M: np.ndarray) -> np.ndarray:
            lo = (1 - eta_d) * M[kap, 0] + eta_d * M[kap, 1]
            hi = (1 - eta_d) * M[kap + 1, 0] + eta_d * M[kap + 1, 1]
            return (1 - eta) * lo + eta * hi

        return as_controller((mix(A), mix(B), mix(C), mix(D)), input_names=inputs or None)

    return at


def closed_loop_matrix(G: control.StateSpace, K) -> np.ndarray:
    """State matrix of the loop ``u_K = K (r - y)`` at r = 0 (states [x_G; x_K]); see
    :func:`gantry.blocks.loop.error_loop_matrix`."""
    Kc = as_controller(K)
    return error_loop_matrix(G, Kc, list(Kc.input_labels))


def spectral_abscissa(A: np.ndarray) -> float:
    """Largest real part of the eigenvalues of A [1/s]."""
    return float(np.max(np.linalg.eigvals(A).real))


# =========================================================================== real-parameter LFT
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


# =========================================================================== exact margins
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


# =========================================================================== results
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


@dataclass(frozen=True)
class DynamicMargin:
    """Robust-stability margin against a weighted dynamic (complex full) perturbation.

    Attributes
    ----------
    name : str
        "x_H" or "modes".
    mu_peak, omega_peak : float
        sup_omega sigma_max(W K S) (= mu for one full block) and its frequency.
    mu_margin : float
        1/mu_peak: multiple of the covering weight that is tolerated.
    weight_order : int
        Order of the fitted covering weight (2.62).
    family_stable : bool
        Direct check: the closed loop is stable for every member of the real family
        (all x_H of the range; or the 5-mode beam at all x_H).
    family_min_decay : float
        Min over the family of -(spectral abscissa) [1/s].
    extra : dict
        Method-specific data (e.g. the largest stable x_H interval).
    summary : str
    """

    name: str
    mu_peak: float
    omega_peak: float
    mu_margin: float
    weight_order: int
    family_stable: bool
    family_min_decay: float
    extra: dict = field(default_factory=dict)
    summary: str = ""


# =========================================================================== analyses
def closed_loop_function(name: str, lp: LoopParameters, params: GantryParameters, K
                         ) -> Callable[[float], np.ndarray]:
    """v -> closed-loop state matrix with parameter ``name`` set to v (others from ``lp``).

    ``name`` is a field of :class:`~gantry.blocks.loop.LoopParameters` ("k", "F_v", ...) or "c", the
    head-mass factor c = M_H/(1 + M_H |W(x_H)|^2). Used to extract the LFTs
    (:func:`affine_lft`) and for eigenvalue sweeps.
    """
    def f(v: float) -> np.ndarray:
        if name == "c":
            G = evaluation_loop(lp, params, head_factor=v)
        elif name == "k":
            # k may go through zero in the affine extrapolation: no validation
            G = evaluation_loop(lp, params, k=v)
        else:
            G = evaluation_loop(replace(lp, **{name: v}), params)
        return closed_loop_matrix(G, K)
    return f


_a_of_param = closed_loop_function


def _fmt_pct(x: float) -> str:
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
        lft = affine_lft("M_H", _a_of_param("c", lp, params, K), c0, c0)
        nominal = lp.M_H

        def A_exact(rel: float) -> np.ndarray:
            return _a_of_param("M_H", lp, params, K)(lp.M_H * (1 + rel))
    else:
        nominal = getattr(lp, name)
        lft = affine_lft(name, _a_of_param(name, lp, params, K), nominal, nominal)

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
    lo_txt = "down to 0 (no loss)" if not np.isfinite(ex_minus) or ex_minus >= 0.999 else f"-{_fmt_pct(ex_minus)}"
    hi_txt = f"+{_fmt_pct(ex_plus)}" if np.isfinite(ex_plus) else f"no loss up to +{_fmt_pct(delta_max)}"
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
        summary = (f"robustly stable for {name} within +-{_fmt_pct(mu_margin)} (mu, real treated as complex) / "
                   f"{lo_txt} .. {hi_txt} (exact eigenvalue sweep)")
    return ParameterMargin(name=name, nominal=float(nominal), mu_peak=sw.peak_upper, omega_peak=sw.omega_peak,
                           mu_margin=float(mu_margin), exact_minus=float(ex_minus), exact_plus=float(ex_plus),
                           exact_margin=float(ex), real_mu_margin=rmu, conservatism=float(cons), summary=summary)


def covering_weight(omega: np.ndarray, target: np.ndarray, *, order: int = 2) -> control.StateSpace:
    """Stable min-phase W(s) with |W(j w)| >= target(w) on the grid (2.62): fit, then scale up."""
    f = fit_d_scale(omega, np.maximum(target, 1e-300), order=order)
    mag = np.abs(freqresp(f.sys, omega)[:, 0, 0])
    scale = float(np.max(target / mag))
    return scale * f.sys


def _error_loop(G0: control.StateSpace, K: control.StateSpace):
    """K's error part K_e and G0's (A, B, C, D) restricted to the outputs whose errors K_e uses."""
    Ke, outs = error_controller(K)
    A, B, C, D = abcd(G0)
    return Ke, A, B, C[list(outs)], D[list(outs)]


def _additive_M(G0: control.StateSpace, K: control.StateSpace, W: control.StateSpace) -> control.StateSpace:
    """System seen by an additive output perturbation y = (G0 + W Delta) u: M = -(I + K_e G0)^{-1} K_e W."""
    Ke, A, B, C, D = _error_loop(G0, K)
    ny = C.shape[0]
    # P: inputs [d (ny); u], outputs [u_out; e], e = -(G0 u + d)
    Pa = control.ss(A, np.hstack([np.zeros((A.shape[0], ny)), B]),
                    np.vstack([np.zeros((1, A.shape[0])), -C]),
                    np.block([[np.zeros((1, ny)), np.ones((1, 1))], [-np.eye(ny), -D]]))
    cl = lft(Pa, Ke, nu=1, ny=ny)  # d -> u
    return cl * W if ny == 1 else cl * control.append(*([W] * ny))


def _multiplicative_M(G0: control.StateSpace, K: control.StateSpace, W: control.StateSpace) -> control.StateSpace:
    """System seen by an input-multiplicative perturbation G = G0 (1 + W Delta): M = -(1 + K_e G0)^{-1} K_e G0 W."""
    Ke, A, B, C, D = _error_loop(G0, K)
    ny = C.shape[0]
    # P: inputs [d; u], outputs [u_out; e], e = -G0 (u + d)
    Pm = control.ss(A, np.hstack([B, B]), np.vstack([np.zeros((1, A.shape[0])), -C]),
                    np.block([[np.zeros((1, 1)), np.ones((1, 1))], [-D, -D]]))
    return lft(Pm, Ke, nu=1, ny=ny) * W


def _cover(kind: str, R0: np.ndarray, Rx: np.ndarray, outs: tuple[int, ...]) -> np.ndarray:
    d = (Rx - R0)[:, list(outs), 0]
    if kind == "additive":
        return np.linalg.norm(d, axis=1)
    if len(outs) != 1:
        raise ConfigError("A multiplicative cover needs a controller with one error input (e_J); use 'additive'.")
    return np.abs(d[:, 0] / R0[:, outs[0], 0])


def head_position_margin(K_at: Callable[[float], control.StateSpace], *, x_H0: float = 0.5,
                         x_range: tuple[float, float] = X_H_RANGE, lp: LoopParameters = LoopParameters(),
                         params: GantryParameters = PROTOTYPE, omega: np.ndarray = DEFAULT_OMEGA,
                         order: int = 2, n_x: int = 9,
                         kind: Literal["additive", "multiplicative"] = "additive") -> DynamicMargin:
    """x_H as a dynamic perturbation covering G(x_H) - G(x_H0), x_H in ``x_range`` ((2.61)-(2.63)).

    ``kind="additive"``: G = G0 + W Delta, |W| >= |G(x_H) - G0| (2.62);
    ``kind="multiplicative"``: G = G0 (1 + W Delta), |W| >= |G(x_H) - G0| / |G0|
    (one error input only).

    ``K_at(x_H)`` returns the controller used at x_H (LTI: the same for all);
    the mu test uses K_at(x_H0). The direct check closes K_at(x) around G(x) for
    a dense x grid and also searches the largest stable x interval in [0, l].
    """
    xs = np.linspace(x_range[0], x_range[1], n_x)
    G0 = evaluation_loop(replace(lp, x_H=x_H0), params)
    R0 = freqresp(G0, omega)
    Ke, outs = error_controller(K_at(x_H0))
    if kind not in ("additive", "multiplicative"):
        raise ConfigError(f"The 'kind' parameter must be one of ['additive', 'multiplicative']. Got {kind!r} instead.")
    target = np.zeros(omega.size)
    for x in xs:
        Rx = freqresp(evaluation_loop(replace(lp, x_H=float(x)), params), omega)
        target = np.maximum(target, _cover(kind, R0, Rx, outs))
    W = covering_weight(omega, target, order=order)
    if kind == "additive":
        M = _additive_M(G0, K_at(x_H0), W)
        # one full complex block (w: n_y channels added to y, z: u): mu = sigma_max, computed by mu_sweep
        st = BlockStructure.of(complex_full("x_H", len(outs), 1))
    else:
        M = _multiplicative_M(G0, K_at(x_H0), W)
        st = BlockStructure.of(complex_full("x_H", 1, 1))
    sw = mu_sweep(M, st, omega, lower=False)
    mu_pk = sw.peak_upper
    # direct family check
    decays = []
    dense = np.linspace(x_range[0], x_range[1], 41)
    for x in dense:
        A = closed_loop_matrix(evaluation_loop(replace(lp, x_H=float(x)), params), K_at(float(x)))
        decays.append(-spectral_abscissa(A))
    l = params.beam.l
    lo = hi = x_H0
    for x in np.linspace(x_H0, l, 33)[1:]:
        if spectral_abscissa(closed_loop_matrix(evaluation_loop(replace(lp, x_H=float(x)), params), K_at(float(x)))) >= 0:
            break
        hi = float(x)
    for x in np.linspace(x_H0, 0.0, 33)[1:]:
        if spectral_abscissa(closed_loop_matrix(evaluation_loop(replace(lp, x_H=float(x)), params), K_at(float(x)))) >= 0:
            break
        lo = float(x)
    stable = bool(min(decays) > 0)
    margin = 1.0 / mu_pk if mu_pk > 0 else np.inf
    summary = (f"mu of the {kind} x_H cover: peak {mu_pk:.3g} -> {'robustly stable' if mu_pk < 1 else 'not proven'} "
               f"for the set (2.63) (margin x{margin:.3g}); direct: {'stable' if stable else 'UNSTABLE'} for all "
               f"x_H in [{x_range[0]}, {x_range[1]}], stable interval found [{lo:.3g}, {hi:.3g}] m")
    return DynamicMargin(name="x_H", mu_peak=mu_pk, omega_peak=sw.omega_peak, mu_margin=float(margin),
                         weight_order=order, family_stable=stable, family_min_decay=float(min(decays)),
                         extra={"stable_interval": (lo, hi), "x_grid": dense.tolist(), "decay": decays,
                                "kind": kind},
                         summary=summary)


def bending_modes_margin(K_at: Callable[[float], control.StateSpace], *, N_true: int = 5,
                         x_range: tuple[float, float] = X_H_RANGE, lp: LoopParameters = LoopParameters(),
                         params: GantryParameters = PROTOTYPE, omega: np.ndarray = DEFAULT_OMEGA,
                         order: int = 2, n_x: int = 5) -> DynamicMargin:
    """Unmodelled bending modes 2..N_true: additive cover of G_N(x_H) - G_1(x_H) at each x_H of the range.

    The mu value is the worst over the x grid of sup_w sigma(W K S_1(x)); the
    direct check closes each K_at(x) around the N_true-mode plant.
    """
    xs = np.linspace(x_range[0], x_range[1], n_x)
    worst, wpk = 0.0, float(omega[0])
    decays = []
    for x in xs:
        G1 = evaluation_loop(replace(lp, x_H=float(x), N=1), params)
        GN = evaluation_loop(replace(lp, x_H=float(x), N=N_true), params)
        Ke, outs = error_controller(K_at(float(x)))
        d = (freqresp(GN, omega) - freqresp(G1, omega))[:, list(outs), 0]
        W = covering_weight(omega, np.linalg.norm(d, axis=1), order=order)
        st = BlockStructure.of(complex_full("modes", len(outs), 1))
        sw = mu_sweep(_additive_M(G1, K_at(float(x)), W), st, omega, lower=False)
        if sw.peak_upper > worst:
            worst, wpk = sw.peak_upper, sw.omega_peak
        decays.append(-spectral_abscissa(closed_loop_matrix(GN, K_at(float(x)))))
    stable = bool(min(decays) > 0)
    margin = 1.0 / worst if worst > 0 else np.inf
    summary = (f"mu of the modes-2..{N_true} cover: peak {worst:.3g} -> "
               f"{'robustly stable' if worst < 1 else 'not proven'} (margin x{margin:.3g}); direct: "
               f"{'stable' if stable else 'UNSTABLE'} with the {N_true}-mode beam at all x_H of the range")
    return DynamicMargin(name="modes", mu_peak=worst, omega_peak=wpk, mu_margin=float(margin), weight_order=order,
                         family_stable=stable, family_min_decay=float(min(decays)),
                         extra={"N_true": N_true}, summary=summary)


# =========================================================================== quantity of uncertainty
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
    Ak = affine_lft("k", _a_of_param("k", lp, params, K), k0, k0)
    has_fv = fv_variation > 0 and f0 > 0
    if has_fv:
        Af = affine_lft("F_v", _a_of_param("F_v", lp, params, K), f0, f0 * fv_variation)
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


# =========================================================================== simulation check
@dataclass(frozen=True)
class SimulationCheck:
    """Linear closed-loop simulations just inside and just outside an exact k margin.

    Attributes
    ----------
    delta_inside, delta_outside : float
        Relative k variations simulated.
    growth_inside, growth_outside : float
        max|y_J| over the last quarter / max|y_J| over the first quarter of the
        initial-condition response (< 1 decays, > 1 grows).
    t_end : float
        Simulated time [s].
    """

    delta_inside: float
    delta_outside: float
    growth_inside: float
    growth_outside: float
    t_end: float


def simulate_margin(K: control.StateSpace, delta_star: float, *, name: Literal["k", "F_v"] = "k",
                    side: float = 1.0, lp: LoopParameters = LoopParameters(), params: GantryParameters = PROTOTYPE,
                    factor: float = 0.05, seed: int = 0) -> SimulationCheck:
    """Confirm an exact margin by linear closed-loop simulation (scipy) at (1 -+ factor) delta_star.

    The closed loop ``x' = A(delta) x`` is simulated from a random initial
    state with ``scipy.signal.lsim`` (exact discretization); y_J is the output.
    """
    import scipy.signal as ss_

    require_positive("delta_star", delta_star)
    lft = affine_lft(name, _a_of_param(name, lp, params, K), getattr(lp, name), getattr(lp, name))
    d_in, d_out = side * delta_star * (1 - factor), side * delta_star * (1 + factor)
    A_in, A_out = lft.A(d_in), lft.A(d_out)
    ev_out = np.linalg.eigvals(A_out)
    sigma = float(np.max(ev_out.real))
    ev_in = np.linalg.eigvals(A_in)
    sigma_in = float(np.max(ev_in.real))
    rate = max(abs(sigma), abs(sigma_in), 1e-3)
    t_end = float(np.clip(12.0 / rate, 0.05, 200.0))
    n = A_in.shape[0]
    nG = A_in.shape[0] - error_controller(K)[0].nstates
    C = np.zeros((1, n))
    Gs = evaluation_loop(lp, params)
    C[0, :nG] = np.asarray(Gs.C)[0]
    x0 = np.random.default_rng(seed).standard_normal(n) * 1e-6
    t = np.linspace(0.0, t_end, 20001)

    def growth(A: np.ndarray) -> float:
        sys = ss_.StateSpace(A, np.zeros((n, 1)), C, np.zeros((1, 1)))
        _, y, _ = ss_.lsim(sys, np.zeros_like(t), t, X0=x0)
        y = np.abs(np.asarray(y).ravel())
        q = t.size // 4
        return float(np.max(y[-q:]) / max(np.max(y[:q]), 1e-300))

    return SimulationCheck(delta_inside=d_in, delta_outside=d_out, growth_inside=growth(A_in),
                           growth_outside=growth(A_out), t_end=t_end)


def exact_k_margin(K, *, lp: LoopParameters = LoopParameters(), params: GantryParameters = PROTOTYPE,
                   delta_max: float = 20.0) -> tuple[float, float]:
    """Exact (minus, plus) relative k margins by rebuilding the loop at each k (any compensator option).

    Unlike :func:`parameter_margin` this needs no affine LFT, so it also works with
    ``lp.compensator_tracks_k = True``.
    """
    Kc = as_controller(K)

    def A_of(rel: float) -> np.ndarray:
        return closed_loop_matrix(evaluation_loop(replace(lp, k=lp.k * (1 + rel)), params), Kc)

    return (eigen_sweep_margin(lambda d: A_of(-d), delta_max=0.999999),
            eigen_sweep_margin(A_of, delta_max=delta_max))


@dataclass(frozen=True)
class ProjectSimulationCheck:
    """The project simulator (:func:`gantry.simulation.simulate`) run just inside / outside a k margin.

    Attributes
    ----------
    k_inside, k_outside : float
        Belt stiffness of the two runs [N/m].
    growth_inside, growth_outside : float
        max|y_J - mean| over the last quarter / over the first quarter after a tip impulse.
    horizon : float
        Simulated time [s].
    """

    k_inside: float
    k_outside: float
    growth_inside: float
    growth_outside: float
    horizon: float


def simulate_margin_project(discrete_controller, delta_star: float, *, side: float = -1.0, x_H: float = 0.5,
                            factor: float = 0.05, horizon: float = 1.5, impulse: float = 1e-2,
                            params: GantryParameters = PROTOTYPE) -> ProjectSimulationCheck:
    """Confirm a k margin with the project's (nonlinear, sampled) simulator, friction off, no quantization.

    The simulator redesigns the inner loop (3.5) for the k in ``params``, so
    ``delta_star`` must come from :func:`exact_k_margin` with
    ``compensator_tracks_k=True``. ``discrete_controller`` is a simulator
    controller (e.g. ``DiscreteLTI.from_object(design.zoh)``).
    """
    from gantry.simulation import simulate
    from gantry.simulation.scenario import FrictionSplit, Scenario

    require_positive("delta_star", delta_star)
    k0 = params.transmission.k
    out = []
    ks = (k0 * (1 + side * delta_star * (1 - factor)), k0 * (1 + side * delta_star * (1 + factor)))
    for k in ks:
        p = replace(params, transmission=replace(params.transmission, k=k))
        sc = Scenario(name="k_margin", beam_profile=None, horizon=horizon, controller=discrete_controller,
                      head_fixed=x_H, friction=FrictionSplit.off(), quantize=False, force_limit=False,
                      initial_tip_impulse=impulse)
        y = np.asarray(simulate(sc, params=p).signals["y_J"], dtype=float)
        q = y.size // 4
        a = np.abs(y[-q:] - np.mean(y[-q:]))
        b = np.abs(y[:q] - np.mean(y[:q]))
        out.append(float(np.max(a) / max(np.max(b), 1e-300)) if np.all(np.isfinite(y)) else float("inf"))
    return ProjectSimulationCheck(k_inside=ks[0], k_outside=ks[1], growth_inside=out[0], growth_outside=out[1],
                                  horizon=horizon)


# =========================================================================== library entry point
@dataclass(frozen=True)
class ControllerRobustness:
    """All margins of one controller.

    Attributes
    ----------
    controller : str
        Name ("LTI", "GS2", ...).
    x_H_grid : list of float
        Frozen head positions analysed.
    parameters : dict
        {parameter name: [ParameterMargin per x_H]}.
    worst : dict
        {parameter name: ParameterMargin with the smallest exact margin over the grid}.
    head_position : DynamicMargin or None
    modes : DynamicMargin or None
    quantity : QuantityResult or None
        Largest tolerated belt-stiffness variation (at x_H = 0.5).
    """

    controller: str
    x_H_grid: list
    parameters: dict
    worst: dict
    head_position: DynamicMargin | None
    modes: DynamicMargin | None
    quantity: QuantityResult | None

    def summary_lines(self) -> list[str]:
        """Human-readable lines (the CLI prints them)."""
        out = [f"[{self.controller}] frozen x_H grid {self.x_H_grid} m"]
        for name, lst in self.parameters.items():
            mu_min = min(m.mu_margin for m in lst)
            ex_lo = min(m.exact_minus for m in lst)
            ex_hi = min(m.exact_plus for m in lst)
            ex = min(ex_lo, ex_hi)
            cons = f"x{ex / mu_min:.3g}" if np.isfinite(ex) and mu_min > 0 else "n/a (no exact loss found)"
            if name == "M_H":
                out.append(f"  worst over the grid: {self.worst[name].summary}")
            else:
                lo_txt = "down to 0" if ex_lo >= 0.999 else f"-{_fmt_pct(ex_lo)}"
                hi_txt = f"+{_fmt_pct(ex_hi)}" if np.isfinite(ex_hi) else "no loss found above"
                out.append(f"  {name}: robustly stable within +-{_fmt_pct(mu_min)} (mu, all x_H) / "
                           f"{lo_txt} .. {hi_txt} (exact, all x_H); mu conservatism {cons}")
        if self.head_position is not None:
            out.append("  " + self.head_position.summary)
        if self.modes is not None:
            out.append("  " + self.modes.summary)
        if self.quantity is not None:
            q = self.quantity
            out.append(f"  quantity of uncertainty (F_v +-{100 * q.fv_variation:.0f} %): largest k variation "
                       f"+-{100 * q.mu_variation:.1f} % (mu) / +-{_fmt_pct(q.exact_variation)} (exact)")
        return out

    def table_rows(self) -> list[dict]:
        """One row per uncertainty: {"controller", "uncertainty", "mu", "exact", "conservatism"} (for CLI tables)."""
        rows = []
        for name, lst in self.parameters.items():
            mu_min = min(m.mu_margin for m in lst)
            ex_lo = min(m.exact_minus for m in lst)
            ex_hi = min(m.exact_plus for m in lst)
            ex = min(ex_lo, ex_hi)
            rows.append({"controller": self.controller, "uncertainty": f"{name} (relative, worst x_H)",
                         "mu": f"+-{_fmt_pct(mu_min)}",
                         "exact": f"-{_fmt_pct(min(ex_lo, 1.0))} .. +{_fmt_pct(ex_hi)}",
                         "conservatism": (ex / mu_min) if np.isfinite(ex) and mu_min > 0 else None})
        for dm in (self.head_position, self.modes):
            if dm is not None:
                rows.append({"controller": self.controller, "uncertainty": f"{dm.name} (additive cover)",
                             "mu": f"peak {dm.mu_peak:.3g}",
                             "exact": "family stable" if dm.family_stable else "family UNSTABLE",
                             "conservatism": None})
        if self.quantity is not None:
            q = self.quantity
            rows.append({"controller": self.controller,
                         "uncertainty": f"largest k variation with F_v +-{100 * q.fv_variation:.0f} %",
                         "mu": f"+-{100 * q.mu_variation:.1f} %", "exact": f"+-{_fmt_pct(q.exact_variation)}",
                         "conservatism": (q.exact_variation / q.mu_variation) if q.mu_variation > 0 and
                         np.isfinite(q.exact_variation) else None})
        return rows

    def to_record(self) -> dict:
        """JSON-able record."""
        from dataclasses import asdict

        def clean(v):
            if isinstance(v, float) and not np.isfinite(v):
                return None if np.isnan(v) else ("inf" if v > 0 else "-inf")
            if isinstance(v, dict):
                return {k: clean(x) for k, x in v.items()}
            if isinstance(v, (list, tuple)):
                return [clean(x) for x in v]
            return v

        return clean({
            "controller": self.controller, "x_H_grid": list(self.x_H_grid),
            "parameters": {k: [asdict(p) for p in v] for k, v in self.parameters.items()},
            "worst": {k: asdict(v) for k, v in self.worst.items()},
            "head_position": asdict(self.head_position) if self.head_position else None,
            "modes": asdict(self.modes) if self.modes else None,
            "quantity": asdict(self.quantity) if self.quantity else None,
            "summary": self.summary_lines(),
        })


def gantry_robustness(controllers: Mapping[str, control.StateSpace | Callable[[float], control.StateSpace]], *,
                      x_H_grid: Sequence[float] = (0.2, 0.35, 0.5, 0.6), parameters: Sequence[str] = ("k", "F_v", "M_H"),
                      params: GantryParameters = PROTOTYPE, N: int = 5, omega: np.ndarray = DEFAULT_OMEGA,
                      dynamic: bool = True, quantity: bool = True, fv_variation: float = 0.5
                      ) -> list[ControllerRobustness]:
    """Robustness report for each controller (the CLI ``gantry robustness`` calls this).

    Parameters
    ----------
    controllers : mapping name -> controller or callable x_H -> controller
        An LTI controller, or a gain-scheduled one frozen at x_H (e.g.
        ``GSDesign.continuous_controller``, which returns (A, B, C, D)). A
        controller is a StateSpace or (A, B, C, D) with inputs [r, e_J] or
        [r, e_J, e_T] (see :func:`as_controller`) and output u_K.
    x_H_grid : sequence of float
        Frozen head positions [m].
    parameters : sequence of {"k", "F_v", "M_H"}
        Real parameters to analyse.
    N : int
        Flexible modes of the evaluation beam.
    dynamic : bool
        Also analyse the head-position cover and the unmodelled modes.
    quantity : bool
        Run the quantity-of-uncertainty bisection on k (at x_H = 0.5).
    fv_variation : float
        Friction uncertainty used in the quantity loop.

    Returns
    -------
    list of ControllerRobustness
    """
    out = []
    for cname, ctrl in controllers.items():
        if callable(ctrl) and not isinstance(ctrl, control.StateSpace):
            def K_at(x: float, f=ctrl) -> control.StateSpace:
                return as_controller(f(x))
        else:
            fixed = as_controller(ctrl)

            def K_at(x: float, c=fixed) -> control.StateSpace:
                return c
        per: dict[str, list[ParameterMargin]] = {p: [] for p in parameters}
        for x in x_H_grid:
            lp = LoopParameters(x_H=float(x), N=N)
            for p in parameters:
                per[p].append(parameter_margin(K_at(float(x)), p, lp=lp, params=params, omega=omega))
        worst = {p: min(v, key=lambda m: m.exact_margin) for p, v in per.items()}
        hp = md = None
        if dynamic:
            hp = head_position_margin(K_at, lp=LoopParameters(N=N), params=params, omega=omega)
            md = bending_modes_margin(K_at, N_true=max(N, 2), lp=LoopParameters(N=N), params=params, omega=omega)
        q = quantity_of_uncertainty(K_at(0.5), lp=LoopParameters(N=N), params=params,
                                    fv_variation=fv_variation) if quantity else None
        out.append(ControllerRobustness(controller=cname, x_H_grid=[float(x) for x in x_H_grid], parameters=per,
                                        worst=worst, head_position=hp, modes=md, quantity=q))
    return out
