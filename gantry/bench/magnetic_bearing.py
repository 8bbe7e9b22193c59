"""Magnetic bearing, Namerikawa (1996) Section 3.2.

The 12-state model (3.31)-(3.33) with Table 3.3, the loop-shaping weights
(3.57)-(3.61) and the McFarlane-Glover stability margin eps_max of the
shaped plant.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import control
import numpy as np
import scipy.linalg as sla
from scipy.optimize import brentq

from gantry._validate import require_nonnegative, require_one_of, require_positive
from gantry.bench.zpk import lead_lag
from gantry.systems.freqresp import freqresp
from gantry.systems.lft import abcd

__all__ = ["MagneticBearingParameters", "magnetic_bearing_axis", "magnetic_bearing_model", "magnetic_bearing_weights",
           "shaped_plant", "ncf_stability_margin", "omega0_limit"]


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
        w = lead_lag(1300.0, [tp * 5, tp * 35, tp * 50], [tp * 0.01, tp * 700, tp * 1200])
    else:
        w = lead_lag(1100.0, [tp * 5, tp * 25, tp * 40], [tp * 0.01, tp * 700, tp * 1200])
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
