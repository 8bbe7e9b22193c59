"""Jerk-limited point-to-point motion profile (thesis Section 3.6, Figure 3.2).

Figure 3.2 is lost; the profile is reconstructed from the text: a *symmetric
trapezoidal* acceleration curve with rise time ``t_r``, plateau ``a_max`` and
velocity limit ``v_max``, so the jerk is ``j_max = a_max / t_r``. The move
consists of seven phases (durations in brackets)::

    1 jerk +j        [t_j]      acceleration rises 0 -> a_p
    2 constant a_p   [t_a]
    3 jerk -j        [t_j]      acceleration falls a_p -> 0, velocity = v_p
    4 cruise v_p     [t_v]
    5 jerk -j        [t_j]      mirror image of 1-3 (deceleration)
    6 constant -a_p  [t_a]
    7 jerk +j        [t_j]

For long moves ``t_j = t_r``, ``a_p = a_max``, ``v_p = v_max``; short moves
degenerate (no cruise, no acceleration plateau); the phase durations are
solved in closed form, see :func:`_phase_times` and ``docs/motion.md``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from gantry._validate import require_finite, require_positive
from gantry.errors import ParameterError

__all__ = [
    "MotionProfile",
    "ProfileSamples",
    "PhaseTimes",
    "jerk_limited_profile",
    "ProfileSpec",
    "THESIS_PROFILES",
    "SMOOTH_JERK_LIMIT",
    "HEAD_PROFILE",
    "thesis_profile",
    "head_profile",
]

# jerk sign of each of the seven phases, in units of j_max
_JERK_SIGNS = np.array([1.0, 0.0, -1.0, 0.0, -1.0, 0.0, 1.0])


@dataclass(frozen=True)
class PhaseTimes:
    """Exact phase durations of the jerk-limited profile (Figure 3.2).

    Attributes
    ----------
    t_j : float
        Duration of each of the four jerk phases [s] (``= t_r`` unless a_max is not reached).
    t_a : float
        Duration of each constant-acceleration phase [s] (0 if a_max is not reached).
    t_v : float
        Duration of the constant-velocity (cruise) phase [s] (0 if v_max is not reached).
    v_p : float
        Peak velocity actually reached [m/s] (``<= v_max``).
    a_p : float
        Peak acceleration actually reached [m/s^2] (``<= a_max``).
    case : str
        ``"full"`` (a_max and v_max reached), ``"no_cruise"`` (a_max reached, v_max not),
        ``"no_plateau"`` (v_max reached, a_max not) or ``"triangular"`` (neither).
    """

    t_j: float
    t_a: float
    t_v: float
    v_p: float
    a_p: float
    case: str


def _phase_times(D: float, v_max: float, a_max: float, t_r: float) -> PhaseTimes:
    """Solve the phase durations for a move of length ``D > 0`` exactly.

    The acceleration half (phases 1-3) lasts ``T_acc = 2 t_j + t_a`` and ends at
    ``v_p = a_p (t_j + t_a)``; its velocity curve is point-symmetric about its
    midpoint, so it covers ``v_p T_acc / 2``. The cruise covers the rest.
    If ``v_p T_acc > D`` the cruise vanishes and ``v_p`` is the root of
    ``v_p T_acc(v_p) = D``:

    * a_max reached (``D >= 2 a_max t_r^2``): ``v_p^2/a_max + v_p t_r = D``,
    * a_max not reached: ``T_acc = 2 sqrt(v_p/j)`` so ``v_p = (D^2 j / 4)^(1/3)``.
    """
    j = a_max / t_r
    # acceleration half limited by v_max
    if v_max >= a_max * t_r:
        t_j, t_a, a_p = t_r, v_max / a_max - t_r, a_max
    else:
        t_j = math.sqrt(v_max / j)
        t_a, a_p = 0.0, j * t_j
    T_acc = 2.0 * t_j + t_a
    if v_max * T_acc <= D:
        t_v = (D - v_max * T_acc) / v_max
        case = "full" if t_a > 0.0 else "no_plateau"
        return PhaseTimes(t_j=t_j, t_a=t_a, t_v=t_v, v_p=v_max, a_p=a_p, case=case)
    # v_max not reached: no cruise
    if D >= 2.0 * a_max * t_r**2:
        v_p = 0.5 * a_max * (-t_r + math.sqrt(t_r**2 + 4.0 * D / a_max))
        t_a = max(v_p / a_max - t_r, 0.0)
        return PhaseTimes(t_j=t_r, t_a=t_a, t_v=0.0, v_p=v_p, a_p=a_max, case="no_cruise")
    t_j = (D / (2.0 * j)) ** (1.0 / 3.0)
    return PhaseTimes(t_j=t_j, t_a=0.0, t_v=0.0, v_p=j * t_j**2, a_p=j * t_j, case="triangular")


@dataclass(frozen=True)
class ProfileSamples:
    """A motion profile sampled at ``t = k T`` (arrays of equal length).

    Attributes
    ----------
    t : numpy.ndarray
        Sample times [s].
    p, v, a, j : numpy.ndarray
        Position [m], velocity [m/s], acceleration [m/s^2] and jerk [m/s^3].
    T : float
        Sampling time [s].
    """

    t: np.ndarray
    p: np.ndarray
    v: np.ndarray
    a: np.ndarray
    j: np.ndarray
    T: float


@dataclass(frozen=True)
class MotionProfile:
    """Jerk-limited point-to-point move of Figure 3.2 (Section 3.6).

    Parameters
    ----------
    distance : float
        Signed travel distance [m] (the sign gives the direction; must be != 0).
    v_max : float
        Maximum velocity [m/s] (> 0).
    a_max : float
        Maximum acceleration [m/s^2] (> 0).
    t_r : float
        Acceleration rise time [s] (> 0); jerk ``j_max = a_max / t_r``.
    start : float, optional
        Start position [m] (default 0).

    Notes
    -----
    The derived attribute :attr:`phases` holds the exact phase durations. The
    profile starts at t = 0 at rest and ends at :attr:`duration` at rest at
    ``start + distance``.

    References
    ----------
    Rieber (2001), Section 3.6, Figure 3.2 and Table 3.1.
    """

    distance: float
    v_max: float
    a_max: float
    t_r: float
    start: float = 0.0
    phases: PhaseTimes = field(init=False, repr=False, compare=False)
    _tb: np.ndarray = field(init=False, repr=False, compare=False)
    _x0: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        D = require_finite("distance", self.distance)
        if D == 0.0:
            raise ParameterError(
                "The 'distance' parameter must be != 0 (its sign gives the direction). Got 0 instead.")
        require_positive("v_max", self.v_max)
        require_positive("a_max", self.a_max)
        require_positive("t_r", self.t_r)
        require_finite("start", self.start)
        ph = _phase_times(abs(D), float(self.v_max), float(self.a_max), float(self.t_r))
        durations = np.array([ph.t_j, ph.t_a, ph.t_j, ph.t_v, ph.t_j, ph.t_a, ph.t_j])
        tb = np.concatenate(([0.0], np.cumsum(durations)))
        # state (p, v, a) of the unit-direction profile at the start of each phase
        j = self.a_max / self.t_r
        x0 = np.zeros((7, 3))
        p = v = a = 0.0
        for k in range(7):
            x0[k] = (p, v, a)
            jk, d = _JERK_SIGNS[k] * j, durations[k]
            p, v, a = (p + v * d + a * d**2 / 2.0 + jk * d**3 / 6.0,
                       v + a * d + jk * d**2 / 2.0,
                       a + jk * d)
        object.__setattr__(self, "phases", ph)
        object.__setattr__(self, "_tb", tb)
        object.__setattr__(self, "_x0", x0)

    # ------------------------------------------------------------------ properties
    @property
    def direction(self) -> float:
        """+1.0 or -1.0, the sign of :attr:`distance`."""
        return 1.0 if self.distance > 0 else -1.0

    @property
    def j_max(self) -> float:
        """Jerk magnitude ``j_max = a_max / t_r`` [m/s^3] (Section 3.6)."""
        return self.a_max / self.t_r

    @property
    def duration(self) -> float:
        """Total duration ``4 t_j + 2 t_a + t_v`` of the move [s]."""
        return float(self._tb[-1])

    @property
    def peak_velocity(self) -> float:
        """Peak speed actually reached [m/s] (``<= v_max``; unsigned)."""
        return self.phases.v_p

    @property
    def peak_acceleration(self) -> float:
        """Peak acceleration magnitude actually reached [m/s^2] (``<= a_max``)."""
        return self.phases.a_p

    @property
    def end(self) -> float:
        """End position ``start + distance`` [m]."""
        return self.start + self.distance

    @property
    def phase_boundaries(self) -> np.ndarray:
        """Start times of the seven phases plus the end time (8 values) [s]."""
        return self._tb.copy()

    @property
    def phase_states(self) -> np.ndarray:
        """Unit-direction state (p - start, v, a) at each phase start, shape (7, 3)."""
        return self._x0.copy()

    def phase_jerks(self) -> np.ndarray:
        """Signed jerk of each of the seven phases [m/s^3], in the move's direction."""
        return self.direction * _JERK_SIGNS * self.j_max

    # ------------------------------------------------------------------ evaluation
    def evaluate(self, t: float | np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Exact position, velocity, acceleration and jerk at time(s) ``t``.

        Parameters
        ----------
        t : float or array_like
            Time(s) [s]. Before 0 the profile rests at ``start``; after
            :attr:`duration` it rests at ``start + distance``. At a phase
            boundary the jerk of the phase that begins there is returned.

        Returns
        -------
        p, v, a, j : numpy.ndarray
            Arrays of the shape of ``t`` (0-d for a scalar).
        """
        t = np.asarray(t, dtype=float)
        tb = self._tb
        k = np.clip(np.searchsorted(tb, t, side="right") - 1, 0, 6)
        tau = t - tb[k]
        p0, v0, a0 = self._x0[k, 0], self._x0[k, 1], self._x0[k, 2]
        jk = _JERK_SIGNS[k] * self.j_max
        p = p0 + v0 * tau + a0 * tau**2 / 2.0 + jk * tau**3 / 6.0
        v = v0 + a0 * tau + jk * tau**2 / 2.0
        a = a0 + jk * tau
        before, after = t < 0.0, t >= tb[-1]
        D = abs(self.distance)
        p = np.where(before, 0.0, np.where(after, D, p))
        v = np.where(before | after, 0.0, v)
        a = np.where(before | after, 0.0, a)
        jk = np.where(before | after, 0.0, jk)
        s = self.direction
        return self.start + s * p, s * v, s * a, s * jk

    def sample(self, T: float, t_end: float | None = None) -> ProfileSamples:
        """Sample the profile at ``t = k T``, ``k = 0 .. ceil(t_end / T)``.

        Parameters
        ----------
        T : float
            Sampling time [s] (> 0), e.g. 1e-4 (Section 3.5).
        t_end : float, optional
            Last time to cover [s] (>= 0); default :attr:`duration`. The last
            sample lies at or just after ``t_end``.
        """
        T = require_positive("T", T)
        if t_end is None:
            t_end = self.duration
        else:
            t_end = require_finite("t_end", t_end)
            if t_end < 0:
                raise ParameterError(f"The 't_end' parameter must be >= 0. Got {t_end!r} instead.")
        n = int(math.ceil(t_end / T - 1e-9)) + 1
        t = np.arange(n) * T
        p, v, a, j = self.evaluate(t)
        return ProfileSamples(t=t, p=p, v=v, a=a, j=j, T=T)


def jerk_limited_profile(distance: float, *, v_max: float, a_max: float, t_r: float,
                         start: float = 0.0) -> MotionProfile:
    """Build the jerk-limited profile of Figure 3.2 (Section 3.6).

    Parameters
    ----------
    distance : float
        Signed travel distance [m], != 0.
    v_max, a_max, t_r : float
        Velocity limit [m/s], acceleration limit [m/s^2], acceleration rise
        time [s]; all > 0. ``j_max = a_max / t_r``.
    start : float, optional
        Start position [m].

    Returns
    -------
    MotionProfile

    Raises
    ------
    gantry.errors.ParameterError
        If distance is 0 or v_max, a_max, t_r are not > 0.

    Examples
    --------
    >>> prof = jerk_limited_profile(0.5, v_max=2.8, a_max=24.0, t_r=0.01)
    >>> round(prof.duration * 1e3, 1)   # = D/v_max + v_max/a_max + t_r
    305.2
    """
    return MotionProfile(distance=distance, v_max=v_max, a_max=a_max, t_r=t_r, start=start)


# ---------------------------------------------------------------------------
# The thesis's named profiles (program data: Table 3.1 and Section 3.6)
# ---------------------------------------------------------------------------

@dataclass(frozen=True)
class ProfileSpec:
    """Parameters of one named reference profile (a row of Table 3.1).

    Attributes
    ----------
    distance_mm : int
        Beam travel distance [mm].
    kind : str
        ``"smooth"`` or ``"bang-bang"``.
    v_max, a_max, t_r : float
        Profile parameters [m/s], [m/s^2], [s].
    """

    distance_mm: int
    kind: str
    v_max: float
    a_max: float
    t_r: float


#: Table 3.1 of the thesis: beam reference profiles (the program's definitions
#: of the named profiles; tests compare them with thesis_tables.yaml).
THESIS_PROFILES: tuple[ProfileSpec, ...] = (
    ProfileSpec(500, "smooth", 2.4, 32.0, 0.040),
    ProfileSpec(500, "bang-bang", 2.4, 24.0, 1.0e-7),
    ProfileSpec(250, "smooth", 2.3, 31.0, 0.037),
    ProfileSpec(250, "bang-bang", 2.4, 30.0, 1.0e-7),
    ProfileSpec(100, "smooth", 1.3, 29.0, 0.035),
    ProfileSpec(100, "bang-bang", 1.8, 30.0, 1.0e-7),
    ProfileSpec(50, "smooth", 0.8, 26.0, 0.031),
    ProfileSpec(50, "bang-bang", 1.3, 30.0, 1.0e-7),
    ProfileSpec(25, "smooth", 0.5, 19.0, 0.023),
    ProfileSpec(25, "bang-bang", 0.9, 30.0, 1.0e-7),
    ProfileSpec(10, "smooth", 0.3, 12.5, 0.015),
    ProfileSpec(10, "bang-bang", 0.6, 30.0, 1.0e-7),
)

#: "Smooth" means a_max / t_r <= 850 m/s^3 (Section 3.6).
SMOOTH_JERK_LIMIT = 850.0

#: Head profile along the beam, Section 3.6: (v_max, a_max, t_r, x_H0, x_Hd).
HEAD_PROFILE = {"v_max": 2.5, "a_max": 25.0, "t_r": 0.02, "x_start": 0.2, "x_end": 0.6}


def thesis_profile(distance_mm: int, kind: str, *, start: float = 0.0) -> MotionProfile:
    """Return the named beam reference profile of Table 3.1 (Section 3.6).

    Parameters
    ----------
    distance_mm : int
        One of 500, 250, 100, 50, 25, 10 [mm].
    kind : str
        ``"smooth"`` or ``"bang-bang"``.
    start : float, optional
        Start position [m].

    Raises
    ------
    gantry.errors.ParameterError
        If the pair is not a row of Table 3.1.
    """
    kinds = sorted({s.kind for s in THESIS_PROFILES})
    if kind not in kinds:
        raise ParameterError(f"The 'kind' parameter must be one of {kinds}. Got {kind!r} instead.")
    for spec in THESIS_PROFILES:
        if spec.distance_mm == distance_mm and spec.kind == kind:
            return jerk_limited_profile(spec.distance_mm * 1e-3, v_max=spec.v_max,
                                        a_max=spec.a_max, t_r=spec.t_r, start=start)
    allowed = sorted({s.distance_mm for s in THESIS_PROFILES}, reverse=True)
    raise ParameterError(
        f"The 'distance_mm' parameter must be one of {allowed} (Table 3.1). Got {distance_mm!r} instead.")


def head_profile(*, x_start: float | None = None, x_end: float | None = None) -> MotionProfile:
    """Head motion along the beam of Section 3.6 (v_max 2.5, a_max 25, t_r 0.02).

    By default the head moves from x_H,0 = 0.2 m to x_H,d = 0.6 m, simultaneous
    to the 0.5 m beam motion (the thesis's worst-case experiment).

    Parameters
    ----------
    x_start, x_end : float, optional
        Start and end head positions [m]; default 0.2 and 0.6.
    """
    x0 = HEAD_PROFILE["x_start"] if x_start is None else x_start
    x1 = HEAD_PROFILE["x_end"] if x_end is None else x_end
    return jerk_limited_profile(x1 - x0, v_max=HEAD_PROFILE["v_max"], a_max=HEAD_PROFILE["a_max"],
                                t_r=HEAD_PROFILE["t_r"], start=x0)
