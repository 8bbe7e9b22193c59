"""Ideal positioning time of a reference profile (Table 3.1, "ideal pos. time").

Definition used (see docs/motion.md for the evidence): the ideal positioning
time is the instant after which the *ideal* reference position stays inside
the +-tol corridor around the target for good (tol = 10 um as for the
settling times of Chapter 4). Because the profile is monotone, this is the
unique root of ``|start + distance - p(t)| = tol``; it is found exactly on
the piecewise-cubic position (root of the cubic of the phase that contains
it), not on a sample grid.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq

from gantry._validate import require_positive
from gantry.motion.profile import _JERK_SIGNS, MotionProfile

__all__ = ["ideal_positioning_time", "POSITIONING_TOLERANCE"]

#: +-10 um corridor of the thesis's settling and positioning times [m].
POSITIONING_TOLERANCE = 10e-6


def ideal_positioning_time(profile: MotionProfile, *, tol: float = POSITIONING_TOLERANCE) -> float:
    """Time at which the ideal reference enters the +-tol corridor for good.

    .. math:: t_{pos} = \\min\\{t : |p(\\tau) - p_{end}| < tol \\ \\forall \\tau \\ge t\\}

    Parameters
    ----------
    profile : MotionProfile
        The reference motion (Figure 3.2).
    tol : float, optional
        Half-width of the corridor [m] (> 0), default 10e-6.

    Returns
    -------
    float
        Ideal positioning time [s]; 0 if ``tol >= |distance|``.

    References
    ----------
    Rieber (2001), Table 3.1 ("ideal pos. time"); Section 5.1 (+-10 um).
    """
    tol = require_positive("tol", tol)
    D = abs(profile.distance)
    if tol >= D:
        return 0.0
    target = D - tol
    tb = profile.phase_boundaries
    x0 = profile.phase_states
    j = profile.j_max
    # phase positions are non-decreasing; find the phase whose end passes the target
    p_end = np.append(x0[1:, 0], D)
    k = int(np.searchsorted(p_end, target, side="left"))
    k = min(k, 6)
    p0, v0, a0 = x0[k]
    jk = _JERK_SIGNS[k] * j
    d = tb[k + 1] - tb[k]

    def residual(tau: float) -> float:
        return p0 + v0 * tau + a0 * tau**2 / 2.0 + jk * tau**3 / 6.0 - target

    lo, hi = residual(0.0), residual(d)
    if lo >= 0.0:
        return float(tb[k])
    if hi <= 0.0:  # rounding: the phase ends exactly at the target
        return float(tb[k + 1])
    tau = brentq(residual, 0.0, d, xtol=1e-15, rtol=4 * np.finfo(float).eps, maxiter=200)
    return float(tb[k] + tau)
