"""A baseline position controller for tests and comparisons (not from the thesis).

A PID with filtered derivative in series with a lag, acting on the joint
error e_J, with the same input vector y = [r, e_J] as the thesis's LTI
controller (4.11) (the r channel feeds a rigid-body feedforward). The PID is
designed by pole placement on the rigid-body model M s^2
(M = M_J + M_B + M_H): without actuator dynamics and lag the closed loop has
the characteristic polynomial (s + omega_i)(s^2 + 2 zeta omega s + omega^2).

.. math::

    u_K = \\Big(K_p + \\frac{K_i}{s} + \\frac{K_d s}{\\tau s + 1}\\Big)
          \\frac{s + z_l}{s + p_l}\\, e_J + M a_r + F_v v_r,
    \\quad K_p = M(\\omega^2 + 2\\zeta\\omega\\omega_i),\\;
    K_i = M\\omega^2\\omega_i,\\; K_d = M(2\\zeta\\omega + \\omega_i)

It is discretized with ZOH (3.14) at T. It is a stand-in for the H-inf
designs (gantry.designs) and a reference point for them. The defaults
(omega = 120 rad/s, tau = 1 ms, lag 120/2 rad/s, no integrator) keep the discrete closed loop with the
12th-order beam and the ideal actuator (3.6) stable for every head position
0 <= x_H <= l (checked in tests/test_simulation.py); faster tunings
destabilize the second bending mode (~2300-2900 rad/s with the joint
coupling), which joint feedback sees through the actuator lag.
"""

from __future__ import annotations

import numpy as np

from gantry._validate import require_nonnegative, require_positive
from gantry.params import GantryParameters, PROTOTYPE
from gantry.simulation.controller import DiscreteLTI


def baseline_pid(params: GantryParameters = PROTOTYPE, *, omega: float = 120.0, zeta: float = 0.9,
                 omega_i: float = 0.0, tau: float = 1.0 / 1000.0, lag_zero: float = 120.0,
                 lag_pole: float = 2.0, feedforward: bool = True, name: str = "baseline-PID") -> DiscreteLTI:
    """Discrete PID + lag (ZOH, (3.14)) on e_J with inputs [r, e_J], pole placement on M s^2.

    Parameters
    ----------
    params : GantryParameters
        Robot data; uses the total moving mass, F_v and the sampling time.
    omega, zeta, omega_i : float, keyword-only
        Desired rigid-body closed-loop poles (s + omega_i)(s^2 + 2 zeta omega s + omega^2)
        [rad/s, -, rad/s]; omega_i = 0 drops the integrator (the lag provides
        the low-frequency gain).
    tau : float, keyword-only
        Derivative filter time constant [s].
    lag_zero, lag_pole : float, keyword-only
        Lag L(s) = (s + lag_zero)/(s + lag_pole) in series with the PID, raising
        the gain below ~lag_zero by lag_zero/lag_pole against the friction creep
        (2.16 with the saturation is a 5e5 N s/m damper below 1e-4 m/s).
        lag_zero = lag_pole disables it.
    feedforward : bool, keyword-only
        Add the rigid-body feedforward u_ff = M a_r + F_v v_r through the r
        input, with a_r, v_r from backward differences of the r samples.
    name : str, keyword-only
        Controller id.

    Returns
    -------
    DiscreteLTI
        States [lag, derivative filter, (integral)] + [r_{k-1}, r_{k-2}] for
        the feedforward.
    """
    omega = require_positive("omega", omega)
    zeta = require_positive("zeta", zeta)
    omega_i = require_nonnegative("omega_i", omega_i)
    tau = require_positive("tau", tau)
    z_l = require_positive("lag_zero", lag_zero)
    p_l = require_positive("lag_pole", lag_pole)
    M = params.total_mass
    Kp = M * (omega ** 2 + 2 * zeta * omega * omega_i)
    Ki = M * omega ** 2 * omega_i
    Kd = M * (2 * zeta * omega + omega_i)
    # e_f = L(s) e = e + x_l, x_l' = -p x_l + (z - p) e;  x_d' = (e_f - x_d)/tau;  x_i' = e_f
    # u = Kp e_f + Kd (e_f - x_d)/tau + Ki x_i
    A = np.array([[-p_l, 0.0], [1.0 / tau, -1.0 / tau]])
    B = np.array([[0.0, z_l - p_l], [0.0, 1.0 / tau]])
    C = np.array([[Kp + Kd / tau, -Kd / tau]])
    D = np.array([[0.0, Kp + Kd / tau]])
    if omega_i > 0:
        A = np.block([[A, np.zeros((2, 1))], [np.array([[1.0, 0.0, 0.0]])]])
        B = np.vstack([B, [[0.0, 1.0]]])
        C = np.hstack([C, [[Ki]]])
    T = params.sensors.T
    pid = DiscreteLTI.from_continuous(A, B, C, D, T=T, inputs=("r", "e_J"), name=name)
    if not feedforward:
        return pid
    # discrete rigid-body inverse on the reference samples (centred at k - 1):
    # u_ff = M (r_k - 2 r_{k-1} + r_{k-2}) / T^2 + F_v (r_k - r_{k-1}) / T,
    # states s1 = r_{k-1}, s2 = r_{k-2}. (A continuous filter s^2/(tau s + 1)^n
    # driven by the ZOH-held r aliases the staircase ripple into a bias ~ M v T / tau^2.)
    F_v = params.friction.F_v
    n = pid.n_states
    Ad = np.block([[pid.A, np.zeros((n, 2))], [np.zeros((2, n)), np.array([[0.0, 0.0], [1.0, 0.0]])]])
    Bd = np.vstack([pid.B, [[1.0, 0.0], [0.0, 0.0]]])
    Cd = np.hstack([pid.C, [[-2 * M / T ** 2 - F_v / T, M / T ** 2]]])
    Dd = pid.D + np.array([[M / T ** 2 + F_v / T, 0.0]])
    return DiscreteLTI(Ad, Bd, Cd, Dd, T, ("r", "e_J"), name)
