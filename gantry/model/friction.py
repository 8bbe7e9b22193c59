"""Mechanical friction (2.16) with the signum replaced by a saturation.

.. math::

    F_f(t) = F_c\\,\\mathrm{sgn}(v(t)) + F_v\\,v(t), \\qquad
    \\mathrm{sgn}(v) \\approx \\mathrm{sat}(\\sigma v) = \\min(1, \\max(-1, \\sigma v)),

with the transient slope sigma = 10^4 s/m of the thesis (text after (2.16)):
the Coulomb force ramps linearly for |v| < 1/sigma = 0.1 mm/s.
"""

from __future__ import annotations

import numpy as np

from gantry._validate import require_nonnegative, require_positive
from gantry.params import FrictionParameters

__all__ = ["friction_force", "friction_force_params", "sat"]


def sat(x: float | np.ndarray) -> float | np.ndarray:
    """Unit saturation sat(x) = min(1, max(-1, x)) (replaces sgn in (2.16))."""
    out = np.clip(np.asarray(x, dtype=float), -1.0, 1.0)
    return float(out) if out.ndim == 0 else out


def friction_force(v: float | np.ndarray, *, F_c: float, F_v: float,
                   sat_slope: float = 1.0e4) -> float | np.ndarray:
    """Friction force F_f = F_c sat(sat_slope v) + F_v v, (2.16).

    Parameters
    ----------
    v : float or array_like
        Velocity [m/s].
    F_c : float
        Coulomb friction level [N], >= 0 (Table 2.1: about 50).
    F_v : float
        Viscous friction coefficient [N s/m], >= 0 (Table 2.1: about 100).
    sat_slope : float
        Slope sigma of the saturation replacing sgn [s/m], > 0 (thesis: 1e4).

    Returns
    -------
    float or numpy.ndarray
        F_f [N], same shape as ``v``; opposes the motion when subtracted from
        the drive force, F = F_ty - F_f (2.17).
    """
    F_c = require_nonnegative("F_c", F_c)
    F_v = require_nonnegative("F_v", F_v)
    sat_slope = require_positive("sat_slope", sat_slope)
    va = np.asarray(v, dtype=float)
    out = F_c * np.clip(sat_slope * va, -1.0, 1.0) + F_v * va
    return float(out) if out.ndim == 0 else out


def friction_force_params(v: float | np.ndarray, params: FrictionParameters) -> float | np.ndarray:
    """(2.16) with F_c, F_v and the saturation slope taken from ``params``."""
    return friction_force(v, F_c=params.F_c, F_v=params.F_v, sat_slope=params.sat_slope)
