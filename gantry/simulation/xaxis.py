"""x-axis: the placement head as a point mass (2.25) under position control.

.. math:: M_H \\ddot x_H = F_{tx} - F_{fx}, \\qquad F_{fx} = F_c\\,\\mathrm{sat}(10^4 \\dot x_H) + F_v \\dot x_H

The x-axis does not depend on the y-axis (Section 2.2.1), so it is simulated
first; the y-axis simulation then uses the resulting head trajectory x_H(t)
(at every internal integration stage) in M(x_H(t)), and the measured x_H and
its FIR velocity estimate (3.12) at the sampling instants for scheduling.

The x-axis controller is gantry's choice (:class:`HeadAxis`): the thesis
used one from earlier work without describing it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from gantry.simulation._kernel import HX_F, HX_FF, HX_SAT, HX_V, HX_VE, HX_X, HX_XM, N_HX, run_x_axis
from gantry.simulation.scenario import HeadAxis, ProfileLike
from gantry.simulation.velocity import fir_differentiator_coefficients


@dataclass(frozen=True)
class HeadTrajectory:
    """Head motion along the beam, at the control samples and at the internal stages.

    Attributes
    ----------
    t : ndarray, shape (n,)
        Sample times k T [s].
    x_ref, x, v, x_meas, v_est : ndarray, shape (n,)
        Reference, true position and velocity, quantized measurement and FIR
        estimate (3.12) [m, m/s].
    F_tx, F_fx : ndarray, shape (n,)
        Drive and friction forces [N].
    saturated : ndarray of bool, shape (n,)
        Drive force limit active.
    x_stages : ndarray, shape (3 n n_sub + 1,)
        True head position at t_k + (m + c) h, c in {0, 1/2, 2/3}, for every
        internal step m (the stage times of the integrators, see
        :mod:`gantry.simulation._kernel`), plus the final end point; between
        the step boundaries by cubic Hermite interpolation of (x_H, v_H)
        (4th-order accurate), computed by the x-axis kernel.
    fixed : bool
        True for a fixed head (all arrays constant).
    """

    t: np.ndarray
    x_ref: np.ndarray
    x: np.ndarray
    v: np.ndarray
    x_meas: np.ndarray
    v_est: np.ndarray
    F_tx: np.ndarray
    F_fx: np.ndarray
    saturated: np.ndarray
    x_stages: np.ndarray
    fixed: bool


def _stage_weights(h: float) -> np.ndarray:
    """Cubic Hermite weights (h00, h10 h, h01, h11 h) of the stage fractions c = 1/2 and 2/3 of a step h."""
    rows = []
    for c in (0.5, 2.0 / 3.0):
        h00 = 2 * c ** 3 - 3 * c ** 2 + 1
        h10 = c ** 3 - 2 * c ** 2 + c
        h01 = -2 * c ** 3 + 3 * c ** 2
        h11 = c ** 3 - c ** 2
        rows.append((h00, h10 * h, h01, h11 * h))
    return np.array(rows)


def fixed_head(x_H: float, *, n_steps: int, T: float, quantum: float) -> HeadTrajectory:
    """A head held at ``x_H`` (fixed-head experiments of Tables 4.1, 4.2)."""
    t = np.arange(n_steps) * T
    const = np.full(n_steps, x_H)
    xm = quantum * np.round(x_H / quantum) if quantum > 0 else x_H
    z = np.zeros(n_steps)
    return HeadTrajectory(t=t, x_ref=const, x=const, v=z, x_meas=np.full(n_steps, xm), v_est=z.copy(),
                          F_tx=z.copy(), F_fx=z.copy(), saturated=np.zeros(n_steps, bool),
                          x_stages=np.array([x_H]), fixed=True)


def simulate_head(profile: ProfileLike, *, n_steps: int, T: float, n_sub: int, M_H: float,
                  axis: HeadAxis, sat_slope: float, quantum: float, fir_order: int = 2) -> HeadTrajectory:
    """Simulate the head (2.25) following ``profile`` with the x-axis controller.

    Parameters
    ----------
    profile : ProfileLike
        Head reference x_ref(t) (Section 3.6: 0.2 -> 0.6 m, v_max 2.5 m/s,
        a_max 25 m/s^2, t_r 0.02 s).
    n_steps : int
        Number of control samples.
    T : float
        Sampling time [s].
    n_sub : int
        Internal steps per sample.
    M_H : float
        Head mass [kg].
    axis : HeadAxis
        Friction and controller choices.
    sat_slope : float
        Slope of the friction saturation [s/m] (thesis: 1e4).
    quantum : float
        Head encoder resolution [m].
    fir_order : int
        Order p of the velocity FIR filter (3.10); 2 is (3.12).

    Returns
    -------
    HeadTrajectory
    """
    t = np.arange(n_steps) * T
    p, v, a, _ = profile.evaluate(t)
    p, v, a = (np.asarray(arr, dtype=float) for arr in (p, v, a))
    Kp, Ki, Kd = axis.gains(M_H)
    alpha_d = math.exp(-T / axis.tau_d)
    F_max = math.inf if axis.F_max is None else float(axis.F_max)
    x_st = np.zeros(3 * n_steps * n_sub + 1)
    out = np.zeros((N_HX, n_steps))
    h_fir = fir_differentiator_coefficients(fir_order, T)
    run_x_axis(n_steps, T, n_sub, float(M_H), float(axis.F_c), float(axis.F_v), float(sat_slope),
               float(quantum), p, v, a, float(p[0]), Kp, Ki, Kd, alpha_d, bool(axis.feedforward),
               float(axis.F_c), float(axis.F_v), F_max, h_fir, _stage_weights(T / n_sub), x_st, out)
    return HeadTrajectory(t=t, x_ref=p, x=out[HX_X], v=out[HX_V], x_meas=out[HX_XM], v_est=out[HX_VE],
                          F_tx=out[HX_F], F_fx=out[HX_FF], saturated=out[HX_SAT] > 0.5, x_stages=x_st,
                          fixed=False)
