"""Electromagnetic suspension (EMS), Namerikawa (1996) Section 3.1.

Model[A1] (3.4) and the nominal model (3.12)/(3.13), the weights
(3.16)-(3.20), the generalized plant of Figure 3.4 (reconstructed, see
:func:`ems_generalized_plant`), the central H-infinity controller at
gamma = 1.3 (3.27) against the printed K1 (3.28), mu (block structure
(3.22)) with the printed K1 (3.28) and K2 (3.30), and the diagnostics that
explain the differences (docs/namerikawa.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import control
import numpy as np
from scipy.optimize import brentq

from gantry._validate import require_one_of, require_positive
from gantry.bench.namerikawa_printed import printed
from gantry.bench.zpk import lead_lag
from gantry.robustness.glover_doyle import central_controller
from gantry.robustness.lft import zpk_to_ss
from gantry.robustness.mu import mu_sweep
from gantry.robustness.uncertainty import BlockStructure, complex_scalar
from gantry.systems.connect import build_generalized_plant, gain_block, ss_block, sum_block
from gantry.systems.lft import abcd, closed_loop
from gantry.systems.plant import GeneralizedPlant

__all__ = ["G_ACC", "EMSParameters", "ems_model_a1", "ems_model", "EMSWeights", "ems_weights", "ems_generalized_plant",
           "ems_printed_controller", "EMS_STRUCTURE", "ems_mu_peak", "ems_central_k1", "ems_gamma_reproducing_print",
           "ems_k2_diagnostic"]


G_ACC = 9.8  # gravity used only for the equilibrium check of the EMS data [m/s^2]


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
    W_add_r = lead_lag(1.4, [8.0, 170.0, 420.0], [30.0, 35.0, 38.0])   # (3.18)
    W_perf_r = lead_lag(2.0e7, [], [0.1])                              # (3.20)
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
