"""Permanent-magnet synchronous motor with current drive, (2.26) and (3.3).

.. math::

    T_m \\approx N_p\\lambda_m i_q, \\qquad i_{q,c} = \\frac{T_{md}}{N_p\\lambda_m} \\quad (2.26)

The desired torque for a controller output u~ follows from (3.3) with T_1
replaced by T_md (Section 3.1): T_md = r_1 (1 + J_1/(r_1^2 M)) u~.
"""

from __future__ import annotations

import numpy as np

from gantry._validate import require_positive
from gantry.model.transmission import BeltDrive

__all__ = ["current_command", "motor_torque", "torque_for_u_tilde", "current_for_u_tilde"]


def current_command(T_md: float | np.ndarray, torque_constant: float) -> float | np.ndarray:
    """Commanded q-axis current i_qc = T_md / (N_p lambda_m), (2.26) [A].

    Parameters
    ----------
    T_md : float or array_like
        Desired motor torque [N m].
    torque_constant : float
        N_p lambda_m [N m/A], > 0 (Table 2.1: 0.77).
    """
    kt = require_positive("torque_constant", torque_constant)
    out = np.asarray(T_md, dtype=float) / kt
    return float(out) if out.ndim == 0 else out


def motor_torque(i_q: float | np.ndarray, torque_constant: float) -> float | np.ndarray:
    """Electromagnetic torque T_m = N_p lambda_m i_q (before (2.26)) [N m]."""
    kt = require_positive("torque_constant", torque_constant)
    out = np.asarray(i_q, dtype=float) * kt
    return float(out) if out.ndim == 0 else out


def torque_for_u_tilde(u_tilde: float | np.ndarray, drive: BeltDrive) -> float | np.ndarray:
    """Desired torque T_md for a controller output u~: (3.3) solved for T_1 [N m]."""
    return drive.torque(u_tilde)


def current_for_u_tilde(u_tilde: float | np.ndarray, drive: BeltDrive,
                        torque_constant: float) -> float | np.ndarray:
    """Current command for u~: (3.3) then (2.26) [A] (Section 3.1)."""
    return current_command(drive.torque(u_tilde), torque_constant)
