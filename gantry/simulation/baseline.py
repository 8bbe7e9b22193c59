"""A baseline position controller for tests and comparisons (not from the thesis).

A PID with filtered derivative acting on the joint error e_J, with the same
input vector y = [r, e_J] as the thesis's LTI controller (4.11) (the r
channel is unused), designed by pole placement on the rigid-body model
M s^2 (M = M_J + M_B + M_H): the closed loop without actuator dynamics has
the characteristic polynomial (s + omega_i)(s^2 + 2 zeta omega s + omega^2).

.. math::

    u_K = K_p e_J + K_i \\int e_J\\,dt + K_d \\frac{s}{\\tau s + 1} e_J,
    \\quad K_p = M(\\omega^2 + 2\\zeta\\omega\\omega_i),\\;
    K_i = M\\omega^2\\omega_i,\\; K_d = M(2\\zeta\\omega + \\omega_i)

It is discretized with ZOH (3.14) at T. It is a stand-in for the H-inf
designs (gantry.designs) and a reference point for them. The defaults
(omega = 120 rad/s, tau = 1 ms) keep the discrete closed loop with the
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
                 omega_i: float = 20.0, tau: float = 1.0 / 1000.0, feedforward: bool = True,
                 tau_ff: float = 1.0 / 2000.0, name: str = "baseline-PID") -> DiscreteLTI:
    """Discrete PID (ZOH, (3.14)) on e_J with inputs [r, e_J], pole placement on M s^2.

    Parameters
    ----------
    params : GantryParameters
        Robot data; uses the total moving mass and the sampling time.
    omega, zeta, omega_i : float, keyword-only
        Desired closed-loop poles (s + omega_i)(s^2 + 2 zeta omega s + omega^2)
        [rad/s, -, rad/s].
    tau : float, keyword-only
        Derivative filter time constant [s].
    feedforward : bool, keyword-only
        Add the reference feedforward u_ff = (M s^2 + F_v s) r / (tau_ff s + 1)^2
        through the r input (rigid-body inverse with a double low-pass).
    tau_ff : float, keyword-only
        Time constant of the feedforward filter [s] (default 1/omega~ of (3.4)).
    name : str, keyword-only
        Controller id.

    Returns
    -------
    DiscreteLTI
        States [integral of e_J, derivative-filter state] (+ 2 feedforward
        filter states).
    """
    omega = require_positive("omega", omega)
    zeta = require_positive("zeta", zeta)
    omega_i = require_nonnegative("omega_i", omega_i)
    tau = require_positive("tau", tau)
    M = params.total_mass
    Kp = M * (omega ** 2 + 2 * zeta * omega * omega_i)
    Ki = M * omega ** 2 * omega_i
    Kd = M * (2 * zeta * omega + omega_i)
    A = np.array([[0.0, 0.0], [0.0, -1.0 / tau]])
    B = np.array([[0.0, 1.0], [0.0, 1.0 / tau]])
    C = np.array([[Ki, -Kd / tau]])
    D = np.array([[0.0, Kp + Kd / tau]])
    if feedforward:
        tf = require_positive("tau_ff", tau_ff)
        F_v = params.friction.F_v
        # x1' = (r - x1)/tf, x2' = (x1 - x2)/tf; s r_f = (x1 - x2)/tf, s^2 r_f = (r - 2 x1 + x2)/tf^2
        A = np.block([[A, np.zeros((2, 2))], [np.zeros((2, 2)), np.array([[-1 / tf, 0.0], [1 / tf, -1 / tf]])]])
        B = np.vstack([B, [[1 / tf, 0.0], [0.0, 0.0]]])
        C = np.hstack([C, [[-2 * M / tf ** 2 + F_v / tf, M / tf ** 2 - F_v / tf]]])
        D = D + np.array([[M / tf ** 2, 0.0]])
    return DiscreteLTI.from_continuous(A, B, C, D, T=params.sensors.T, inputs=("r", "e_J"), name=name)
