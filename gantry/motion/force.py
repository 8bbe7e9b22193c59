"""Drive force required by a reference motion, (3.15) and (5.1).

A rigid body of mass ``M`` (total moving mass ``M_J + M_B + M_H``, 23.7 kg for
the prototype) following the profile needs

.. math:: F(t) = M a(t) + F_v v(t) + F_c \\operatorname{sgn}(v(t)),

with the friction of (2.16). :func:`peak_force` evaluates ``max |F|`` exactly:
within each of the seven phases ``a`` is linear and ``v`` quadratic in time
and ``sgn v`` is constant, so ``F`` is a quadratic whose extreme values lie at
the phase ends or at its stationary point.
"""

from __future__ import annotations

from dataclasses import dataclass

import math

import numpy as np

from gantry._validate import require_nonnegative, require_positive
from gantry.errors import ParameterError
from gantry.motion.profile import _JERK_SIGNS, MotionProfile

__all__ = ["ForceTrace", "PeakForce", "required_force", "peak_force", "check_force_limit", "largest_mass"]


@dataclass(frozen=True)
class ForceTrace:
    """Required force (3.15) sampled at ``t = k T``.

    Attributes
    ----------
    t : numpy.ndarray
        Sample times [s].
    F : numpy.ndarray
        Required drive force [N].
    T : float
        Sampling time [s].
    """

    t: np.ndarray
    F: np.ndarray
    T: float


@dataclass(frozen=True)
class PeakForce:
    """Exact supremum of ``|F(t)|`` over the move, (3.15).

    Attributes
    ----------
    F_peak : float
        ``sup_t |F(t)|`` [N] (the Coulomb term is taken with the sign of v in
        the interior of each phase, i.e. the one-sided limit at v = 0).
    t_peak : float
        Time at which it is attained [s].
    phase : int
        Index 0..6 of the phase (Figure 3.2) containing ``t_peak``.
    """

    F_peak: float
    t_peak: float
    phase: int


def _check_masses(M: float, F_v: float, F_c: float) -> None:
    require_positive("M", M)
    require_nonnegative("F_v", F_v)
    require_nonnegative("F_c", F_c)


def required_force(profile: MotionProfile, *, M: float, F_v: float, F_c: float,
                   T: float = 1.0e-4, t_end: float | None = None) -> ForceTrace:
    """Sampled force ``F = M a + F_v v + F_c sgn(v)`` needed by a profile, (3.15)/(5.1).

    Parameters
    ----------
    profile : MotionProfile
        Reference motion.
    M : float
        Moving mass [kg] (> 0), e.g. ``PROTOTYPE.total_mass``.
    F_v : float
        Viscous friction coefficient [N s/m] (>= 0).
    F_c : float
        Coulomb friction level [N] (>= 0).
    T : float, optional
        Sampling time [s], default 1e-4 (Section 3.5).
    t_end : float, optional
        Last time to cover [s], default the profile duration.

    Returns
    -------
    ForceTrace

    References
    ----------
    Rieber (2001), (3.15), (5.1), friction (2.16).
    """
    _check_masses(M, F_v, F_c)
    s = profile.sample(T, t_end)
    F = M * s.a + F_v * s.v + F_c * np.sign(s.v)
    return ForceTrace(t=s.t, F=F, T=s.T)


def peak_force(profile: MotionProfile, *, M: float, F_v: float, F_c: float) -> PeakForce:
    """Exact ``sup |F(t)|`` of (3.15)/(5.1) over all phases of the profile.

    Parameters
    ----------
    profile : MotionProfile
        Reference motion.
    M, F_v, F_c : float
        Mass [kg], viscous [N s/m] and Coulomb [N] friction, as in :func:`required_force`.

    Returns
    -------
    PeakForce

    Notes
    -----
    In phase k with start state (v0, a0) and jerk j_k,
    ``F(tau) = M (a0 + j_k tau) + F_v (v0 + a0 tau + j_k tau^2/2) + F_c s_k``,
    a quadratic with stationary point ``tau* = -(M j_k + F_v a0) / (F_v j_k)``.
    For the prototype the peak lies at the end of the constant-acceleration
    phase: ``F = M a_max + F_v (v_max - a_max t_r / 2) + F_c``.

    References
    ----------
    Rieber (2001), (3.15), (5.1).
    """
    _check_masses(M, F_v, F_c)
    tb = profile.phase_boundaries
    x0 = profile.phase_states
    j = profile.j_max
    best = PeakForce(F_peak=0.0, t_peak=0.0, phase=0)
    for k in range(7):
        d = tb[k + 1] - tb[k]
        if d <= 0.0:
            continue
        _, v0, a0 = x0[k]
        jk = _JERK_SIGNS[k] * j
        v_mid = v0 + a0 * d / 2 + jk * d**2 / 8
        s_k = 1.0 if v_mid > 0 else (-1.0 if v_mid < 0 else 0.0)
        taus = [0.0, d]
        if F_v > 0.0 and jk != 0.0:
            tau_star = -(M * jk + F_v * a0) / (F_v * jk)
            if 0.0 < tau_star < d:
                taus.append(tau_star)
        for tau in taus:
            F = M * (a0 + jk * tau) + F_v * (v0 + a0 * tau + jk * tau**2 / 2) + F_c * s_k
            if abs(F) > best.F_peak:
                best = PeakForce(F_peak=float(abs(F)), t_peak=float(tb[k] + tau), phase=k)
    return best


def check_force_limit(profile: MotionProfile, *, M: float, F_v: float, F_c: float,
                      F_max: float) -> PeakForce:
    """Raise unless ``|F(t)| <= F_max`` for the whole move, (3.15)/(5.1).

    Parameters
    ----------
    profile : MotionProfile
        Reference motion.
    M, F_v, F_c : float
        Mass [kg], viscous [N s/m] and Coulomb [N] friction.
    F_max : float
        Available peak force F_y,max [N] (> 0); 890 N in Section 5.1.

    Returns
    -------
    PeakForce
        The exact peak force, when within the limit.

    Raises
    ------
    gantry.errors.ParameterError
        Naming the peak force, when and the limit, if the profile needs more.
    """
    F_max = require_positive("F_max", F_max)
    pk = peak_force(profile, M=M, F_v=F_v, F_c=F_c)
    if pk.F_peak > F_max:
        raise ParameterError(
            f"The profile (a_max={profile.a_max}, v_max={profile.v_max}, t_r={profile.t_r}) needs a "
            f"peak force |F| = {pk.F_peak:.1f} N at t = {pk.t_peak * 1e3:.1f} ms, which exceeds "
            f"the force limit F_max = {F_max:g} N (3.15): |F| must be <= {F_max:g} N.")
    return pk


def largest_mass(profile: MotionProfile, *, F_v: float, F_c: float, F_max: float,
                 rtol: float = 1e-9) -> float:
    """The largest moving mass M for which the profile needs at most ``F_max``: sup_t |F(t)| <= F_max (3.15).

    |F(t)| = |M a(t) + F_v v(t) + F_c sgn v(t)| grows with M wherever the profile accelerates (and the
    drive's force limit binds there), so the bound is found by bisection on :func:`peak_force`; 0 if
    even M -> 0 needs more (friction alone), inf for a profile without acceleration.

    Used to read Table 3.1: which moving mass its profiles were designed for (docs/motion.md).
    """
    F_max = require_positive("F_max", F_max)
    tiny = 1e-9
    if peak_force(profile, M=tiny, F_v=F_v, F_c=F_c).F_peak > F_max:
        return 0.0
    lo, hi = tiny, 1.0
    while peak_force(profile, M=hi, F_v=F_v, F_c=F_c).F_peak <= F_max:
        lo, hi = hi, 2.0 * hi
        if hi > 1e9:
            return math.inf
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        if peak_force(profile, M=mid, F_v=F_v, F_c=F_c).F_peak <= F_max:
            lo = mid
        else:
            hi = mid
    return lo
