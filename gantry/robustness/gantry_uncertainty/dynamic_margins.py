"""Dynamic margins of the gantry loop: the head position and the unmodelled bending modes as covers.

The variation of the loop with x_H (or the modes 2..N beyond the 1-mode
model) is covered by a fitted weight W (Namerikawa (2.61)-(2.63)); mu of one
full complex block is sigma_max of the system seen by it. Beside it, the
direct check closes the controller around every member of the real family.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Callable, Literal

import control
import numpy as np

from gantry.blocks.loop import LoopParameters, evaluation_loop
from gantry.errors import ConfigError
from gantry.params import PROTOTYPE, GantryParameters
from gantry.robustness.dk import fit_d_scale
from gantry.robustness.gantry_uncertainty.loop import (DEFAULT_OMEGA, X_H_RANGE, closed_loop_matrix,
                                                       error_controller, spectral_abscissa)
from gantry.robustness.mu import mu_sweep
from gantry.robustness.uncertainty import BlockStructure, complex_full
from gantry.systems.freqresp import freqresp
from gantry.systems.lft import abcd, lft

__all__ = ["DynamicMargin", "covering_weight", "head_position_margin", "bending_modes_margin"]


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
