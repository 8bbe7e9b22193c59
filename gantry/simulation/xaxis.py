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
from dataclasses import dataclass, replace

import numpy as np

from gantry.errors import ConfigError
from gantry.simulation._kernel import HX_F, HX_FF, HX_SAT, HX_V, HX_VE, HX_X, HX_XM, N_HX, run_x_axis
from gantry.simulation.scenario import HeadAxis, ProfileLike
from gantry.simulation.velocity import estimate_velocity, fir_differentiator_coefficients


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
    T_axis : float or None
        Sampling time of the x-axis controller [s] (None: a fixed head, no controller).
        When it is shorter than the y-axis T, the arrays above are the x-axis's
        samples at t = k T and ``v_est`` is the FIR estimate (3.12) at T of those
        measurements (what the y-axis controller schedules on).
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
    T_axis: float | None = None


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

    Notes
    -----
    With ``axis.T`` set (and shorter than T), the x-axis loop runs at its own
    sampling time T_x = axis.T: T / T_x = R must be an integer and ``n_sub`` a
    multiple of R, so that both axes integrate with the same internal step
    h = T / n_sub = T_x / (n_sub / R) and the stage positions ``x_stages`` are
    those the y-axis needs. The head trajectory then does not depend on T.

    Raises
    ------
    ConfigError
        ``axis.T`` longer than T, T not a multiple of it, or ``n_sub`` not a multiple of T / axis.T.
    """
    R = _axis_ratio(axis, T, n_sub)
    if R > 1:
        fine = simulate_head(profile, n_steps=n_steps * R, T=T / R, n_sub=n_sub // R, M_H=M_H,
                             axis=replace(axis, T=None), sat_slope=sat_slope, quantum=quantum, fir_order=fir_order)
        sl = slice(0, n_steps * R, R)
        x_meas = np.ascontiguousarray(fine.x_meas[sl])
        return HeadTrajectory(t=np.arange(n_steps) * T, x_ref=fine.x_ref[sl].copy(), x=fine.x[sl].copy(),
                              v=fine.v[sl].copy(), x_meas=x_meas, v_est=estimate_velocity(x_meas, T, p=fir_order),
                              F_tx=fine.F_tx[sl].copy(), F_fx=fine.F_fx[sl].copy(), saturated=fine.saturated[sl].copy(),
                              x_stages=fine.x_stages, fixed=False, T_axis=fine.T_axis)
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
                          fixed=False, T_axis=float(T))


def _axis_ratio(axis: HeadAxis, T: float, n_sub: int) -> int:
    """R = T / axis.T (1 when the x-axis samples at T); checks the conditions of :func:`simulate_head`."""
    if axis.T is None or math.isclose(axis.T, T, rel_tol=1e-9):
        return 1
    R = int(round(T / axis.T))
    if R < 1 or not math.isclose(R * axis.T, T, rel_tol=1e-9):
        raise ConfigError(f"The x-axis sampling time (HeadAxis.T = {axis.T:g} s) must divide the sampling time "
                          f"T = {T:g} s into an integer number of x-axis samples.")
    if n_sub % R:
        raise ConfigError(f"The 'n_sub' parameter must be a multiple of T / HeadAxis.T = {R} (both axes integrate "
                          f"with the same internal step). Got {n_sub} instead.")
    return R
