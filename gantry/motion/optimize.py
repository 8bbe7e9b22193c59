"""Time-optimal jerk-limited profile under a force limit (Section 5.1, Table 5.1).

Problem (Section 5.1): a rigid body of mass ``M`` moves ``distance`` (0.5 m)
with the profile of Figure 3.2 at fixed rise time ``t_r`` (0.01 s); choose
``a_max`` and ``v_max`` to minimise the positioning time subject to
``|M a + F_v v + F_c sgn v| <= F_max`` (5.1) with F_max = 890 N, F_v = 100,
F_c = 50.

Positioning time: Table 5.1's T_s equals the *total profile duration*
(305.2 ms for the thesis's a_max = 24, v_max = 2.8 at 100 % beam mass; the
+-10 um entry time of :mod:`gantry.motion.ideal` is about 3 ms shorter), so
the duration is minimised; the +-10 um time is reported beside it.

Method: the peak force (exact, :func:`gantry.motion.force.peak_force`)
increases with ``a_max`` at fixed ``v_max``, so for each ``v_max`` the largest
feasible ``a_max`` is found by bisection (:func:`max_feasible_a_max`); the
duration along this boundary is then minimised over ``v_max`` by a grid
followed by a bounded scalar search around the best grid point.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from gantry._validate import require_finite, require_in_range, require_nonnegative, require_positive
from gantry.errors import InfeasibleError, ParameterError
from gantry.motion.force import peak_force
from gantry.motion.ideal import POSITIONING_TOLERANCE, ideal_positioning_time
from gantry.motion.profile import MotionProfile, jerk_limited_profile
from gantry.params import PROTOTYPE, GantryParameters

__all__ = [
    "SECTION_5_1",
    "TABLE_5_1_FRACTIONS",
    "PositioningOptimum",
    "BeamMassCase",
    "max_feasible_a_max",
    "optimize_positioning",
    "beam_mass_study",
]

#: Section 5.1 assumptions: distance [m], t_r [s], F_max [N], F_v [N s/m], F_c [N].
SECTION_5_1 = {"distance": 0.5, "t_r": 0.01, "F_max": 890.0, "F_v": 100.0, "F_c": 50.0}

#: Beam-mass fractions M_B / M_B,0 of Table 5.1.
TABLE_5_1_FRACTIONS: tuple[float, ...] = (1.0, 0.75, 0.6, 0.5, 0.4, 0.3, 0.2, 0.1)


@dataclass(frozen=True)
class PositioningOptimum:
    """Result of :func:`optimize_positioning`.

    Attributes
    ----------
    distance, M, t_r, F_max, F_v, F_c : float
        The problem data (SI units).
    a_max, v_max : float
        Optimal profile parameters [m/s^2], [m/s]. If the optimal move never
        cruises (short moves), ``v_max`` is the peak velocity reached (any
        larger value gives the same profile).
    T_s : float
        Optimal positioning time = total profile duration [s].
    ideal_time : float
        Time the ideal reference enters +-10 um of the target [s].
    peak_force : float
        Exact peak ``|F|`` of the optimal profile [N] (<= F_max).
    profile : MotionProfile
        The optimal profile.
    """

    distance: float
    M: float
    t_r: float
    F_max: float
    F_v: float
    F_c: float
    a_max: float
    v_max: float
    T_s: float
    ideal_time: float
    peak_force: float
    profile: MotionProfile


def _feasible(distance: float, a: float, v: float, t_r: float, M: float, F_v: float, F_c: float,
              F_max: float) -> bool:
    prof = jerk_limited_profile(distance, v_max=v, a_max=a, t_r=t_r)
    return peak_force(prof, M=M, F_v=F_v, F_c=F_c).F_peak <= F_max


def _check_problem(distance: float, t_r: float, M: float, F_v: float, F_c: float,
                   F_max: float) -> None:
    d = require_finite("distance", distance)
    if d == 0.0:
        raise ParameterError("The 'distance' parameter must be != 0. Got 0 instead.")
    require_positive("t_r", t_r)
    require_positive("M", M)
    require_nonnegative("F_v", F_v)
    require_nonnegative("F_c", F_c)
    require_positive("F_max", F_max)
    if not F_c < F_max:
        raise InfeasibleError(
            f"No motion is possible: the Coulomb friction F_c = {F_c} N must be < F_max = {F_max} N.")


def max_feasible_a_max(distance: float, *, v_max: float, t_r: float, M: float, F_v: float,
                       F_c: float, F_max: float, rtol: float = 1e-12) -> float:
    """Largest ``a_max`` for which the profile satisfies ``|F| <= F_max``, (5.1).

    Parameters
    ----------
    distance : float
        Travel distance [m] (!= 0).
    v_max, t_r : float
        Fixed velocity limit [m/s] and rise time [s].
    M, F_v, F_c, F_max : float
        Mass [kg], viscous [N s/m] and Coulomb [N] friction, force limit [N].
    rtol : float, optional
        Relative bisection tolerance on ``a_max``.

    Returns
    -------
    float
        The boundary value (feasible to within ``rtol``; the returned value
        itself is feasible).

    Raises
    ------
    gantry.errors.InfeasibleError
        If no ``a_max > 0`` is feasible for this ``v_max``.
    """
    require_positive("v_max", v_max)
    _check_problem(distance, t_r, M, F_v, F_c, F_max)
    require_in_range("rtol", rtol, 0.0, 1e-2, low_open=True)
    hi = 2.0 * F_max / M
    for _ in range(200):
        if not _feasible(distance, hi, v_max, t_r, M, F_v, F_c, F_max):
            break
        hi *= 2.0
    else:  # pragma: no cover - the peak acceleration always grows with a_max
        raise InfeasibleError("Could not bracket the force limit in a_max.")
    lo = hi
    for _ in range(200):
        lo /= 2.0
        if _feasible(distance, lo, v_max, t_r, M, F_v, F_c, F_max):
            break
    else:
        raise InfeasibleError(
            f"No a_max > 0 satisfies |F| <= F_max = {F_max} N for v_max = {v_max} m/s (5.1).")
    while hi - lo > rtol * hi:
        mid = 0.5 * (lo + hi)
        if _feasible(distance, mid, v_max, t_r, M, F_v, F_c, F_max):
            lo = mid
        else:
            hi = mid
    return lo


def optimize_positioning(distance: float = 0.5, *, M: float, t_r: float = 0.01,
                         F_max: float = 890.0, F_v: float = 100.0, F_c: float = 50.0,
                         n_grid: int = 41, tol: float = POSITIONING_TOLERANCE) -> PositioningOptimum:
    """Minimise the duration of the jerk-limited move subject to (5.1) (Section 5.1).

    .. math:: \\min_{a_{max}, v_{max}} T(a_{max}, v_{max}) \\quad
              \\text{s.t.} \\quad |M a(t) + F_v v(t) + F_c \\operatorname{sgn} v(t)| \\le F_{y,max}

    Parameters
    ----------
    distance : float, optional
        Travel distance [m], default 0.5.
    M : float
        Moving mass [kg], e.g. ``M_J + M_B + M_H``.
    t_r : float, optional
        Fixed acceleration rise time [s], default 0.01.
    F_max, F_v, F_c : float, optional
        Force limit [N], viscous [N s/m] and Coulomb [N] friction (Section 5.1 defaults).
    n_grid : int, optional
        Number of v_max grid points before the local refinement (>= 5).
    tol : float, optional
        Corridor for the reported +-10 um ideal time [m].

    Returns
    -------
    PositioningOptimum

    References
    ----------
    Rieber (2001), Section 5.1, (5.1), Table 5.1.
    """
    _check_problem(distance, t_r, M, F_v, F_c, F_max)
    if n_grid < 5:
        raise ParameterError(f"The 'n_grid' parameter must be >= 5. Got {n_grid!r} instead.")
    D = abs(distance)
    # the cruise needs F_v v + F_c <= F_max; a faster v_max can still be optimal
    # if it is never reached, so search up to twice that speed.
    v_steady = (F_max - F_c) / F_v if F_v > 0 else np.sqrt(2.0 * F_max / M * D) * 2.0
    v_hi = 2.0 * v_steady
    v_lo = 1e-3 * v_hi

    def duration(v: float) -> float:
        a = max_feasible_a_max(distance, v_max=v, t_r=t_r, M=M, F_v=F_v, F_c=F_c, F_max=F_max)
        return jerk_limited_profile(distance, v_max=v, a_max=a, t_r=t_r).duration

    grid = np.geomspace(v_lo, v_hi, n_grid)
    T_grid = np.array([duration(v) for v in grid])
    i = int(np.argmin(T_grid))
    lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, n_grid - 1)]
    res = minimize_scalar(duration, bounds=(lo, hi), method="bounded",
                          options={"xatol": 1e-9 * hi, "maxiter": 200})
    v_opt = float(res.x) if res.fun <= T_grid[i] else float(grid[i])
    a_opt = max_feasible_a_max(distance, v_max=v_opt, t_r=t_r, M=M, F_v=F_v, F_c=F_c, F_max=F_max)
    prof = jerk_limited_profile(distance, v_max=v_opt, a_max=a_opt, t_r=t_r)
    if prof.phases.t_v == 0.0 and prof.peak_velocity < v_opt:
        # v_max is not reached: every v_max >= v_p gives this same profile; report the smallest
        v_opt = prof.peak_velocity
        prof = jerk_limited_profile(distance, v_max=v_opt, a_max=a_opt, t_r=t_r)
    pk = peak_force(prof, M=M, F_v=F_v, F_c=F_c)
    return PositioningOptimum(distance=float(distance), M=float(M), t_r=float(t_r), F_max=float(F_max),
                              F_v=float(F_v), F_c=float(F_c), a_max=a_opt, v_max=v_opt,
                              T_s=prof.duration, ideal_time=ideal_positioning_time(prof, tol=tol),
                              peak_force=pk.F_peak, profile=prof)


@dataclass(frozen=True)
class BeamMassCase:
    """One row of the beam-mass study (Table 5.1).

    Attributes
    ----------
    beam_mass_fraction : float
        M_B / M_B,0.
    M : float
        Total moving mass M_J + M_B + M_H [kg].
    mass_ratio : float
        M / M_0 with the nominal total mass M_0.
    optimum : PositioningOptimum
        The time-optimal profile for this mass.
    """

    beam_mass_fraction: float
    M: float
    mass_ratio: float
    optimum: PositioningOptimum


def beam_mass_study(fractions: tuple[float, ...] = TABLE_5_1_FRACTIONS, *,
                    params: GantryParameters = PROTOTYPE, distance: float = SECTION_5_1["distance"],
                    t_r: float = SECTION_5_1["t_r"], F_max: float = SECTION_5_1["F_max"],
                    F_v: float = SECTION_5_1["F_v"], F_c: float = SECTION_5_1["F_c"]) -> list[BeamMassCase]:
    """Optimal positioning for reduced beam masses (Section 5.1, Table 5.1).

    ``M = M_J + frac * M_B,0 + M_H`` with M_J, M_B,0 = rho_A l, M_H from ``params``.

    Parameters
    ----------
    fractions : tuple of float, optional
        Beam-mass fractions M_B / M_B,0 in (0, 1e3]; default those of Table 5.1.
    params : GantryParameters, optional
        Nominal parameters (default the prototype, M_0 = 23.7 kg).
    distance, t_r, F_max, F_v, F_c : float, optional
        Problem data of Section 5.1.

    Returns
    -------
    list of BeamMassCase
    """
    M_J, M_B0, M_H = params.beam.M_J, params.beam.M_B, params.head.M_H
    M_0 = M_J + M_B0 + M_H
    out = []
    for frac in fractions:
        frac = require_in_range("beam mass fraction", frac, 0.0, 1e3)
        M = M_J + frac * M_B0 + M_H
        opt = optimize_positioning(distance, M=M, t_r=t_r, F_max=F_max, F_v=F_v, F_c=F_c)
        out.append(BeamMassCase(beam_mass_fraction=frac, M=M, mass_ratio=M / M_0, optimum=opt))
    return out
