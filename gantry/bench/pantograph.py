"""Active pantograph, Namerikawa (1996) Chapter 4.

The model (4.14)-(4.15) with Table 4.1 (transfer function (4.16)), the
printed controllers K_mu (4.33) and K_game (4.34), and the stability of their
closed loops over the Table 4.2 parameter box.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass, replace
from typing import Literal

import control
import numpy as np

from gantry._validate import require_int_at_least, require_one_of
from gantry.robustness.lft import feedback_loop, zpk_to_ss
from gantry.systems.lft import abcd

__all__ = ["PantographParameters", "PANTOGRAPH_VARIATION", "pantograph_model", "pantograph_printed_controller",
           "BoxStability", "pantograph_box_stability"]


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
