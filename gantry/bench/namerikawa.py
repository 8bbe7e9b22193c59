"""Benchmark plants of Namerikawa (1996), rebuilt from the printed data.

* Electromagnetic suspension (EMS), Section 3.1: Model[A1] (3.4), nominal
  model (3.12)/(3.13), weights (3.16)-(3.20), the generalized plant of
  Figure 3.4 (reconstructed, see :func:`ems_generalized_plant`), the central
  H-infinity controller at gamma = 1.3 (3.27) against the printed K1 (3.28),
  and mu (block structure (3.22)) with the printed K1 (3.28) and K2 (3.30).
* Magnetic bearing, Section 3.2: the 12-state model (3.31)-(3.33) with
  Table 3.3, the shaping weights (3.57)-(3.61) and the McFarlane-Glover
  stability margin eps_max.
* Active pantograph, Chapter 4: the model (4.14)-(4.15) with Table 4.1
  (transfer function (4.16)), and stability of the closed loops with the
  printed K_mu (4.33) and K_game (4.34) over the Table 4.2 parameter box.

The printed numbers live in :mod:`gantry.bench.namerikawa_printed`; they are
shown beside the computed values by :func:`run_namerikawa_bench`, never used
as results. Choices and findings are documented in ``docs/namerikawa.md``.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace
from typing import Any, Literal, Sequence

import control
import numpy as np
import scipy.linalg as sla
from scipy.optimize import brentq, linear_sum_assignment

from gantry._validate import require_int_at_least, require_nonnegative, require_one_of, require_positive
from gantry.bench.namerikawa_printed import printed, source
from gantry.robustness.glover_doyle import central_controller
from gantry.robustness.lft import feedback_loop, zpk_to_ss
from gantry.robustness.mu import mu_sweep
from gantry.robustness.uncertainty import BlockStructure, complex_scalar
from gantry.systems.connect import build_generalized_plant, gain_block, ss_block, sum_block
from gantry.systems.freqresp import freqresp
from gantry.systems.lft import abcd, closed_loop
from gantry.systems.plant import GeneralizedPlant

G_ACC = 9.8  # gravity used only for the equilibrium check of the EMS data [m/s^2]


# =========================================================================== zpk helpers
@dataclass(frozen=True)
class ZPK:
    """Zeros, poles and gain ``k`` of ``k prod(s - z) / prod(s - p)`` (SISO)."""

    zeros: np.ndarray
    poles: np.ndarray
    gain: float


def zpk_of(sys: control.StateSpace, *, cancel_tol: float = 1e-6) -> ZPK:
    """Zeros, poles and zpk gain of a SISO system (minimal realization first)."""
    sysm = control.minreal(sys, tol=cancel_tol, verbose=False) if sys.nstates else sys
    p = np.asarray(control.poles(sysm), dtype=complex)
    z = np.asarray(control.zeros(sysm), dtype=complex)
    z = z[np.isfinite(z)]
    s0 = 1j * 1.234
    val = complex(freqresp(sysm, [s0.imag])[0, 0, 0])
    k = val * np.prod(s0 - p) / np.prod(s0 - z)
    return ZPK(zeros=z, poles=p, gain=float(k.real))


def match_roots(computed: Sequence[complex], reference: Sequence[complex]) -> tuple[np.ndarray, np.ndarray]:
    """Pair computed roots with reference roots (min-cost assignment on relative distance).

    Returns (computed_in_reference_order, relative_errors). Extra computed roots are dropped.
    """
    c = np.asarray(computed, dtype=complex)
    r = np.asarray(reference, dtype=complex)
    cost = np.abs(c[:, None] - r[None, :]) / np.maximum(np.abs(r[None, :]), 1e-12)
    ri, ci = linear_sum_assignment(cost.T)
    out = np.empty(r.size, dtype=complex)
    out[ri] = c[ci]
    return out, np.abs(out - r) / np.maximum(np.abs(r), 1e-12)


def _tf(num: Sequence[float], den: Sequence[float]) -> control.StateSpace:
    return control.ss(control.tf(list(num), list(den)))


def _lead_lag(gain: float, zeros_hz_or_rad: Sequence[float], poles: Sequence[float]) -> control.StateSpace:
    """gain * prod(1 + s/z_i) / prod(1 + s/p_i) with corner frequencies in rad/s."""
    num = np.array([gain])
    for z in zeros_hz_or_rad:
        num = np.polymul(num, [1.0 / z, 1.0])
    den = np.array([1.0])
    for p in poles:
        den = np.polymul(den, [1.0 / p, 1.0])
    return _tf(num, den)


# =========================================================================== EMS (Section 3.1)
@dataclass(frozen=True)
class EMSParameters:
    """Table 3.1, nominal column (SI units)."""

    m: float = 1.75
    X: float = 5.00e-3
    I: float = 1.06
    L: float = 5.08e-1
    R: float = 2.32e1
    k: float = 2.90e-4
    x_0: float = -6.41e-4

    def __post_init__(self) -> None:
        for f in ("m", "X", "I", "L", "R", "k"):
            require_positive(f, getattr(self, f))


def ems_model_a1(p: EMSParameters = EMSParameters()) -> control.StateSpace:
    """Model[A1] (3.4): states [x, xdot, i], input e, output x."""
    g = p.X + p.x_0
    A = np.array([[0.0, 1.0, 0.0],
                  [2 * p.k * p.I ** 2 / (p.m * g ** 3), 0.0, -2 * p.k * p.I / (p.m * g ** 2)],
                  [0.0, 0.0, -p.R / p.L]])
    B = np.array([[0.0], [0.0], [1.0 / p.L]])
    C = np.array([[1.0, 0.0, 0.0]])
    return control.ss(A, B, C, 0.0)


def ems_model(source_: Literal["printed", "table"] = "printed") -> control.StateSpace:
    """EMS nominal model: the printed (3.12), or Model[A1] (3.4) recomputed from Table 3.1."""
    require_one_of("source", source_, ("printed", "table"))
    if source_ == "table":
        return ems_model_a1()
    A = np.asarray(printed("ems.A_nom"), dtype=float)
    B = np.asarray(printed("ems.B_nom"), dtype=float).reshape(3, 1)
    return control.ss(A, B, np.array([[1.0, 0.0, 0.0]]), 0.0)


@dataclass(frozen=True)
class EMSWeights:
    """Weights (3.16)-(3.20) as state-space systems (static ones as gains)."""

    W_add_l: float
    W_add_r: control.StateSpace
    W_perf_l: float
    W_perf_r: control.StateSpace

    @property
    def W_add(self) -> control.StateSpace:
        """W_add = W_add_l W_add_r (3.16)."""
        return self.W_add_l * self.W_add_r

    @property
    def W_perf(self) -> control.StateSpace:
        """W_perf = W_perf_l W_perf_r (3.19)."""
        return self.W_perf_l * self.W_perf_r


def ems_weights() -> EMSWeights:
    """Uncertainty and performance weights, factored as in (3.18) and (3.20)."""
    W_add_r = _lead_lag(1.4, [8.0, 170.0, 420.0], [30.0, 35.0, 38.0])   # (3.18)
    W_perf_r = _lead_lag(2.0e7, [], [0.1])                              # (3.20)
    return EMSWeights(W_add_l=1.0e-5, W_add_r=W_add_r, W_perf_l=1.0e-5, W_perf_r=W_perf_r)


def ems_generalized_plant(G: control.StateSpace | None = None, W: EMSWeights | None = None) -> GeneralizedPlant:
    """Generalized plant of Figure 3.4 (reconstructed; the figure is lost), from named blocks.

    w = [w_add, w_perf], u = [u], z = [z_add, z_perf], y = [y]:

    .. math::

        y_p = G u + W_{add,l} w_{add} + W_{perf,l} w_{perf},\\quad
        z_{add} = W_{add,r} u,\\quad z_{perf} = W_{perf,r} y_p,\\quad y = -y_p

    so that with ``u = K y`` the closed loop is
    ``[[-W_add_r K S W_add_l, -W_add_r K S W_perf_l], [W_perf_r S W_add_l, W_perf_r S W_perf_l]]``,
    S = (1 + G K)^{-1}: its (1,1) entry is the robust-stability test (3.17) and
    its (2,2) entry the performance test (3.21).
    """
    G = ems_model() if G is None else G
    W = ems_weights() if W is None else W
    blocks = [ss_block(G.A, G.B, G.C, G.D, inputs="u", outputs="g", name="G"),
              ss_block(W.W_add_r.A, W.W_add_r.B, W.W_add_r.C, W.W_add_r.D, inputs="u", outputs="z_add", name="Wa"),
              ss_block(W.W_perf_r.A, W.W_perf_r.B, W.W_perf_r.C, W.W_perf_r.D, inputs="yp", outputs="z_perf",
                       name="Wp"),
              gain_block(np.diag([W.W_add_l, W.W_perf_l]), inputs=["w_add", "w_perf"], outputs=["d_add", "d_perf"],
                         name="Wl"),
              sum_block(["g", "d_add", "d_perf"], "yp", name="sum"),
              gain_block(-1.0, inputs="yp", outputs="y", name="neg")]
    return build_generalized_plant(blocks, w=["w_add", "w_perf"], u=["u"], z=["z_add", "z_perf"], y=["y"],
                                   name="EMS")


def ems_printed_controller(name: Literal["K1", "K2"]) -> control.StateSpace:
    """The printed controller K1 (3.28) or K2 (3.30) as a state-space system (u = K y)."""
    require_one_of("name", name, ("K1", "K2"))
    return zpk_to_ss(printed(f"ems.{name}.zeros"), printed(f"ems.{name}.poles"), printed(f"ems.{name}.gain"))


EMS_STRUCTURE = BlockStructure.of(complex_scalar("add"), complex_scalar("perf"))
"""Block structure Delta_P (3.22): Delta_add and Delta_perf, both 1x1 complex."""


def ems_mu_peak(K: control.StateSpace, *, omega: np.ndarray | None = None,
                G: control.StateSpace | None = None):
    """mu sweep of F_l(P, K) with the structure (3.22) (robust performance test (3.25))."""
    cl = closed_loop(ems_generalized_plant(G), K)
    A = abcd(cl)[0]
    if np.max(np.linalg.eigvals(A).real) >= 0:
        from gantry.errors import StabilizabilityError
        raise StabilizabilityError("The EMS closed loop is unstable; mu analysis needs a stable loop (Theorem 2.6).")
    w = np.logspace(-2, 4, 300) if omega is None else omega
    return mu_sweep(cl, EMS_STRUCTURE, w)


# =========================================================================== magnetic bearing (Section 3.2)
@dataclass(frozen=True)
class MagneticBearingParameters:
    """Table 3.3 (SI units); alpha = 0 as in the text."""

    m: float = 1.39e1
    J_x: float = 1.348e-2
    J_y: float = 2.326e-1
    l_l: float = 1.30e-1
    l_r: float = 1.30e-1
    l_m: float = 0.0
    F_1: float = 9.09e1          # F_l1, F_r1 (upper magnets, carry the weight)
    F_2: float = 2.20e1          # F_l2..l4, F_r2..r4
    I_1: float = 6.3e-1          # I_l1, I_r1
    I_2: float = 3.1e-1          # I_l2..l4, I_r2..r4
    W: float = 5.5e-4
    R: float = 1.07e1
    L: float = 2.85e-1
    alpha: float = 0.0


def magnetic_bearing_axis(direction: Literal["v", "h"],
                          p: MagneticBearingParameters = MagneticBearingParameters()) -> control.StateSpace:
    """Vertical (A_v) or horizontal (A_h) 6-state model of (3.31)-(3.33) at p = 0 rotation.

    States [g_l, g_r, g_l', g_r', i_l, i_r]; inputs voltages [e_l, e_r]; outputs gaps [g_l, g_r].
    """
    require_one_of("direction", direction, ("v", "h"))
    Z, I2 = np.zeros((2, 2)), np.eye(2)
    a = p.alpha / (p.l_l + p.l_r)
    A1 = a * np.array([[(p.l_r - p.l_m) * (1 / p.m - p.l_l * p.l_m / p.J_y), (p.l_l - p.l_m) * (1 / p.m - p.l_l * p.l_m / p.J_y)],
                       [(p.l_r - p.l_m) * (1 / p.m + p.l_r * p.l_m / p.J_y), (p.l_l - p.l_m) * (1 / p.m + p.l_r * p.l_m / p.J_y)]])
    A2 = np.array([[-1 / p.m - p.l_l ** 2 / p.J_y, -1 / p.m + p.l_l * p.l_r / p.J_y],
                   [-1 / p.m + p.l_l * p.l_r / p.J_y, -1 / p.m - p.l_r ** 2 / p.J_y]])
    if direction == "v":
        A4 = -2 / p.W * np.diag([p.F_1 + p.F_2, p.F_1 + p.F_2])
        A5 = 2 * np.diag([p.F_1 / p.I_1 + p.F_2 / p.I_2] * 2)
    else:
        A4 = -2 / p.W * np.diag([p.F_2 + p.F_2, p.F_2 + p.F_2])
        A5 = 2 * np.diag([p.F_2 / p.I_2 + p.F_2 / p.I_2] * 2)
    A = np.block([[Z, I2, Z], [A1 + A2 @ A4, Z, A2 @ A5], [Z, Z, -(p.R / p.L) * I2]])
    B = np.vstack([Z, Z, I2 / p.L])
    C = np.hstack([I2, Z, Z])
    return control.ss(A, B, C, np.zeros((2, 2)))


def magnetic_bearing_model(rot_speed: float = 0.0,
                           p: MagneticBearingParameters = MagneticBearingParameters()) -> control.StateSpace:
    """The full 12-state model (3.31)-(3.32) with gyroscopic coupling p A_vh (rot_speed p in rad/s).

    Inputs [u_v; u_h], outputs [y_v; y_h] (the unbalance input w of (3.31) is omitted).
    """
    require_nonnegative("rot_speed", rot_speed)
    Gv, Gh = magnetic_bearing_axis("v", p), magnetic_bearing_axis("h", p)
    A3 = p.J_x / (p.J_y * (p.l_l + p.l_r)) * np.array([[-p.l_l, p.l_l], [p.l_r, -p.l_r]])
    Avh = np.zeros((6, 6))
    Avh[2:4, 2:4] = A3
    A = np.block([[Gv.A, rot_speed * Avh], [-rot_speed * Avh, Gh.A]])
    B = sla.block_diag(Gv.B, Gh.B)
    C = sla.block_diag(Gv.C, Gh.C)
    return control.ss(A, B, C, np.zeros((4, 4)))


def magnetic_bearing_weights(direction: Literal["v", "h"]) -> tuple[control.StateSpace, float]:
    """Shaping weights (W1, W2): (3.57)-(3.58) vertical, (3.60)-(3.61) horizontal."""
    require_one_of("direction", direction, ("v", "h"))
    tp = 2 * np.pi
    if direction == "v":
        w = _lead_lag(1300.0, [tp * 5, tp * 35, tp * 50], [tp * 0.01, tp * 700, tp * 1200])
    else:
        w = _lead_lag(1100.0, [tp * 5, tp * 25, tp * 40], [tp * 0.01, tp * 700, tp * 1200])
    return control.append(w, w), 1.0e4


def shaped_plant(direction: Literal["v", "h"]) -> control.StateSpace:
    """G_s = W2 G W1 (3.49) for one axis (12 states; the thesis reduced it to 8, see docs)."""
    W1, W2 = magnetic_bearing_weights(direction)
    G = magnetic_bearing_axis(direction)
    Gs = W2 * (G * W1)
    return control.ss(Gs.A, Gs.B, Gs.C, Gs.D)


def ncf_stability_margin(Gs: control.StateSpace) -> float:
    """McFarlane-Glover maximal stability margin eps_max = (1 + rho(X Z))^{-1/2} (Section 3.2.3, [44]).

    X and Z solve the normalized coprime-factor Riccati equations of a strictly
    proper G_s = (A, B, C): ``A'X + XA - XBB'X + C'C = 0`` and
    ``AZ + ZA' - ZC'CZ + BB' = 0``.
    """
    A, B, C, D = abcd(Gs)
    if np.any(D):
        from gantry.errors import DimensionError
        raise DimensionError("ncf_stability_margin expects a strictly proper shaped plant (D = 0).")
    X = sla.solve_continuous_are(A, B, C.T @ C, np.eye(B.shape[1]))
    Z = sla.solve_continuous_are(A.T, C.T, B @ B.T, np.eye(C.shape[0]))
    return float((1.0 + np.max(np.abs(np.linalg.eigvals(X @ Z)))) ** -0.5)


def omega0_limit(direction: Literal["v", "h"], gamma: float) -> float:
    """Largest omega0 satisfying (3.47), gamma sigma(N_s(j omega0)) > 1, on a grid + root refinement."""
    gamma = require_positive("gamma", gamma)
    Gs = shaped_plant(direction)

    def h(w: float) -> float:
        s1 = np.linalg.norm(freqresp(Gs, [w])[0], 2)
        return gamma * np.sqrt(s1 ** 2 / (1 + s1 ** 2)) - 1.0

    ws = np.logspace(0, 4, 400)
    v = np.array([h(x) for x in ws])
    idx = np.nonzero((v[:-1] > 0) & (v[1:] <= 0))[0]
    if idx.size == 0:
        return float("nan")
    i = idx[-1]
    return float(brentq(h, ws[i], ws[i + 1]))


# =========================================================================== pantograph (Chapter 4)
@dataclass(frozen=True)
class PantographParameters:
    """Table 4.1 (SI units)."""

    M_1: float = 0.195
    M_2: float = 0.58
    M_3: float = 4.6
    K_1: float = 590.0
    K_2: float = 2450.0
    D_1: float = 0.05
    D_2: float = 40.0
    K_a: float = 19.42
    L: float = 0.095
    R: float = 9.95

    @property
    def M(self) -> float:
        """M = 4 M_1 / 3 + M_2, the "M_12" of (4.14) (defined after (4.5))."""
        return 4.0 * self.M_1 / 3.0 + self.M_2


PANTOGRAPH_VARIATION = {"K_a": 0.15, "L": 0.10, "R": 0.05, "K_1": 0.12, "D_1": 0.12}
"""Table 4.2: relative parameter variation."""


def pantograph_model(p: PantographParameters = PantographParameters()) -> control.StateSpace:
    """(4.14)-(4.15): x = [i, x_1, v_1, x_2, v_2], u = e, y = f_c.

    Row 2 of A is [0 0 1 0 0] (x_1' = v_1; the printed row [0 0 0 0 1] is a
    typo) and M_12 = M = 4 M_1/3 + M_2; both reproduce (4.16).
    """
    M = p.M
    A = np.array([[-p.R / p.L, 0.0, -p.K_a / p.L, 0.0, p.K_a / p.L],
                  [0.0, 0.0, 1.0, 0.0, 0.0],
                  [p.K_a / M, -4 * p.K_1 / M, -4 * p.D_1 / M, 0.0, 0.0],
                  [0.0, 0.0, 0.0, 0.0, 1.0],
                  [-p.K_a / p.M_3, 0.0, 0.0, -p.K_2 / p.M_3, -p.D_2 / p.M_3]])
    B = np.array([[1.0 / p.L], [0.0], [0.0], [0.0], [0.0]])
    C = np.array([[4 * p.M_1 * p.K_a / (3 * M), 4 * p.M_2 * p.K_1 / M, 4 * p.M_2 * p.D_1 / M, 0.0, 0.0]])
    return control.ss(A, B, C, 0.0)


def _cc(a: float, b: float) -> list[complex]:
    return [complex(-a, b), complex(-a, -b)]


def pantograph_printed_controller(name: Literal["K_mu", "K_game"]) -> control.StateSpace:
    """K_mu (4.33) or K_game (4.34) as printed, feedback u = K (r - f_c)."""
    require_one_of("name", name, ("K_mu", "K_game"))
    if name == "K_mu":
        z = [-26.5, -3.64e9] + _cc(5.40, 106) + _cc(8.93, 28.4) + _cc(16.7, 74.3)
        p = [-6.01, -5.36e4] + _cc(5.77, 23.0) + _cc(6.69, 104) + _cc(7.04, 109)
        return zpk_to_ss(z, p, 1.75e-5)
    z = [-3.14, -4.71] + _cc(5.54, 22.7) + _cc(38.2, 67.9) + _cc(54.7, 16.3)
    p = [-0.625] + _cc(2.05, 22.5) + [-2.79, -6.42, -85.7, -496.0] + _cc(10.4, 95.4)
    return zpk_to_ss(z, p, 529.0)


@dataclass(frozen=True)
class BoxStability:
    """Closed-loop stability over a parameter box (vertices + interior grid).

    Attributes
    ----------
    n_points, n_stable : int
        Points checked and points with a stable closed loop.
    worst_abscissa : float
        Largest real part of a closed-loop pole over all points [1/s].
    worst_point : dict
        Relative parameter deviations at the worst point.
    nominal_abscissa : float
        Spectral abscissa at the nominal parameters.
    """

    n_points: int
    n_stable: int
    worst_abscissa: float
    worst_point: dict
    nominal_abscissa: float


def pantograph_box_stability(K: control.StateSpace, *, n_grid: int = 3,
                             variation: dict[str, float] | None = None) -> BoxStability:
    """Stability of the pantograph loop over the Table 4.2 box.

    Every point of an ``n_grid``^5 grid on [-1, 1]^5 (``n_grid`` >= 2 includes
    the 32 vertices; 3 adds the centre and the face/edge midpoints) is checked
    by the closed-loop eigenvalues with negative feedback u = K (r - f_c).
    """
    require_int_at_least("n_grid", n_grid, 2)
    var = dict(PANTOGRAPH_VARIATION if variation is None else variation)
    nominal = PantographParameters()
    names = list(var)
    levels = np.linspace(-1.0, 1.0, n_grid)
    worst, worst_pt, n_st, n_pts = -np.inf, {}, 0, 0

    def abscissa(p: PantographParameters) -> float:
        cl = feedback_loop(pantograph_model(p), K, sign=-1.0)
        return float(np.max(np.linalg.eigvals(abcd(cl)[0]).real))

    for combo in itertools.product(levels, repeat=len(names)):
        p = replace(nominal, **{n: getattr(nominal, n) * (1 + var[n] * c) for n, c in zip(names, combo)})
        a = abscissa(p)
        n_pts += 1
        n_st += int(a < 0)
        if a > worst:
            worst, worst_pt = a, {n: float(var[n] * c) for n, c in zip(names, combo)}
    return BoxStability(n_points=n_pts, n_stable=n_st, worst_abscissa=float(worst), worst_point=worst_pt,
                        nominal_abscissa=abscissa(nominal))


# =========================================================================== the benchmark table
def _row(quantity: str, computed: Any, key: str | None, *, note: str = "", printed_value: Any = None) -> dict:
    pv = printed(key) if key is not None else printed_value
    row: dict[str, Any] = {"quantity": quantity, "computed": computed, "printed": pv,
                           "source": source(key) if key is not None else ""}
    if isinstance(computed, (int, float)) and isinstance(pv, (int, float)) and pv != 0:
        row["rel_error"] = abs(float(computed) - float(pv)) / abs(float(pv))
    if note:
        row["note"] = note
    return row


def _roots(x: np.ndarray) -> list:
    return [complex(v) if abs(complex(v).imag) > 0 else float(complex(v).real) for v in x]


def _root_rows(prefix: str, zc: np.ndarray, key: str) -> list[dict]:
    ref = printed(key)
    matched, rel = match_roots(zc, ref)
    return [{"quantity": prefix, "computed": _roots(matched), "printed": _roots(np.asarray(ref, dtype=complex)),
             "source": source(key), "rel_error": float(np.max(rel))}]


def ems_central_k1(*, gamma: float = 1.3, model: Literal["printed", "table"] = "printed"):
    """Central controller for (3.27) with the given model (default: printed (3.12))."""
    P = ems_generalized_plant(ems_model(model))
    return central_controller(P, gamma=gamma)


def ems_gamma_reproducing_print() -> float:
    """The gamma at which the central controller's fastest real pole equals the printed -734.7 (diagnostic).

    Explains the small gain difference at gamma = 1.3 (docs/namerikawa.md).
    """
    target = abs(min(p.real for p in np.asarray(printed("ems.K1.poles"), dtype=complex)))
    P = ems_generalized_plant()

    def f(g: float) -> float:
        K = central_controller(P, gamma=g, verify=False).K
        return float(np.max(np.abs(np.linalg.eigvals(abcd(K)[0]).real))) - target

    return float(brentq(f, 1.28, 1.32, xtol=1e-6))


def ems_k2_diagnostic(*, grid: np.ndarray | None = None):
    """Rebuild K2 (3.30): K step at gamma_2 = 1.0 (3.29) with a first-order D(s) (diagnostic).

    The D-scale's zero (-176.6) and pole (-15.75) are read off the printed K2
    (the scaled plant's extra states appear as a pole and a zero of K2); only its
    gain is fitted, by log-least squares to the optimal D-scales of the mu upper
    bound of F_l(P, K1) with the central K1 at gamma = 1.3 (the first D-K step).
    Returns (CentralController, fitted gain).
    """
    from gantry.robustness.dk import _scaled_plant

    w = np.logspace(-1, 3, 200) if grid is None else grid
    K1 = ems_central_k1(gamma=1.3).K
    P = ems_generalized_plant()
    sw = mu_sweep(closed_loop(P, K1), EMS_STRUCTURE, w, lower=False)
    shape = np.abs((1j * w + 176.6) / (1j * w + 15.75))
    g = float(np.exp(np.mean(np.log(sw.d_scales[:, 0] / shape))))
    D = control.ss(control.tf([g, g * 176.6], [1.0, 15.75]))
    Ps = _scaled_plant(P, EMS_STRUCTURE, [D, None])
    return central_controller(Ps, gamma=1.0), g


def run_namerikawa_bench(*, include_box: bool = True, n_grid: int = 3) -> list[dict]:
    """All benchmark rows {"quantity", "computed", "printed", "source", ["rel_error"], ["note"]}.

    Parameters
    ----------
    include_box : bool
        Run the pantograph parameter-box stability check (n_grid^5 loops).
    n_grid : int
        Grid levels per parameter for the box check.
    """
    rows: list[dict] = []
    # ---- EMS model
    Gp = ems_model("printed")
    zg = zpk_of(Gp)
    rows.append(_row("EMS G_nom (3.13) gain, from (3.12)", zg.gain, "ems.G_nom.gain"))
    rows += _root_rows("EMS G_nom (3.13) poles, from (3.12)", zg.poles, "ems.G_nom.poles")
    zt = zpk_of(ems_model("table"))
    rows.append(_row("EMS G_nom gain, Model[A1] (3.4) from Table 3.1", zt.gain, "ems.G_nom.gain",
                     note="third-digit difference from (3.12): see docs/namerikawa.md"))
    rows += _root_rows("EMS G_nom poles, Model[A1] from Table 3.1", zt.poles, "ems.G_nom.poles")
    # ---- EMS central controller
    for model in ("printed", "table"):
        res = ems_central_k1(model=model)
        zk = zpk_of(res.K)
        tag = "(3.12)" if model == "printed" else "Table 3.1"
        rows.append(_row(f"EMS central K1 at gamma=1.3, model {tag}: gain", zk.gain, "ems.K1.gain"))
        rows += _root_rows(f"EMS central K1 at gamma=1.3, model {tag}: zeros", zk.zeros, "ems.K1.zeros")
        rows += _root_rows(f"EMS central K1 at gamma=1.3, model {tag}: poles", zk.poles, "ems.K1.poles")
        rows.append(_row(f"EMS central K1, model {tag}: closed-loop H-inf norm", res.closed_loop_norm, None,
                         printed_value="< 1.3 (3.27)"))
    g_fit = ems_gamma_reproducing_print()
    rows.append(_row("EMS gamma at which the central K1's fastest pole equals the printed 734.7 (diagnostic)",
                     g_fit, "ems.gamma1", note="print consistent with a gamma slightly below 1.3"))
    # ---- EMS mu with printed controllers
    for name, key in (("K1", "ems.K1.mu_peak"), ("K2", "ems.K2.mu_peak")):
        sw = ems_mu_peak(ems_printed_controller(name))
        rows.append(_row(f"EMS mu peak (3.25) upper bound, printed {name}", sw.peak_upper, key))
        rows.append(_row(f"EMS mu peak (3.25) lower bound, printed {name}", sw.peak_lower, key))
        rows.append(_row(f"EMS mu peak frequency, printed {name} [rad/s]", sw.omega_peak, None, printed_value=None))
    res2, g2 = ems_k2_diagnostic()
    zk2 = zpk_of(res2.K)
    rows.append(_row("EMS K2 rebuilt at gamma=1.0, D(s) = g(s+176.6)/(s+15.75), g fitted (diagnostic): gain",
                     zk2.gain, "ems.K2.gain", note=f"g = {g2:.4g}; D zero/pole read off the printed K2"))
    rows += _root_rows("EMS K2 rebuilt (diagnostic): zeros", zk2.zeros, "ems.K2.zeros")
    rows += _root_rows("EMS K2 rebuilt (diagnostic): poles", zk2.poles, "ems.K2.poles")
    # ---- magnetic bearing
    for d, ke, kg in (("v", "mb.eps_v_max", "mb.gamma_v"), ("h", "mb.eps_h_max", "mb.gamma_h")):
        eps = ncf_stability_margin(shaped_plant(d))
        rows.append(_row(f"Magnetic bearing eps_max ({'vertical' if d == 'v' else 'horizontal'}), 12-state G_s", eps, ke))
        rows.append(_row(f"Magnetic bearing gamma_min = 1/eps_max ({d})", 1.0 / eps, kg,
                         note="printed gamma is the chosen design value >= gamma_min"))
    w0 = min(omega0_limit("v", printed("mb.gamma_v")), omega0_limit("h", printed("mb.gamma_h")))
    rows.append(_row("Magnetic bearing omega0 limit of (3.47) [rad/s], 12-state G_s", w0, "mb.omega0_limit",
                     note="thesis used 8-state reduced shaped plants; not reproducible exactly"))
    # ---- pantograph
    zp = zpk_of(pantograph_model())
    rows.append(_row("Pantograph G(s) (4.16) gain", zp.gain, "pg.G.gain"))
    rows += _root_rows("Pantograph G(s) (4.16) zeros", zp.zeros, "pg.G.zeros")
    rows += _root_rows("Pantograph G(s) (4.16) poles", zp.poles, "pg.G.poles")
    if include_box:
        for name in ("K_mu", "K_game"):
            bs = pantograph_box_stability(pantograph_printed_controller(name), n_grid=n_grid)
            quantity = f"Pantograph {name}: stable points of the Table 4.2 box (n_grid={n_grid})"
            if name == "K_mu":
                rows.append(_row(quantity, f"{bs.n_stable}/{bs.n_points}", "pg.box_stable"))
            else:
                rows.append(_row(quantity, f"{bs.n_stable}/{bs.n_points}", None,
                                 note="the text makes no robustness claim for K_game"))
            rows.append(_row(f"Pantograph {name}: worst closed-loop spectral abscissa over the box [1/s]",
                             bs.worst_abscissa, None, printed_value=None))
    return rows
