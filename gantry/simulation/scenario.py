"""Simulation scenarios: what is moved, by which controller, how it is integrated.

A :class:`Scenario` is an immutable description; :func:`gantry.simulation.simulate`
runs it. Choices the thesis leaves open are explicit, documented fields:

* :class:`FrictionSplit` -- how F_c and F_v of Table 2.1 are shared between
  the joint (F_fy0) and the tip (F_fyl) in (2.17). Default: all at the joint
  (joint_fraction = 1). Reason: with a share F_c,tip at the tip, the
  saturated friction (2.16) holds the tip bent by up to F_c,tip / k_tip
  (k_tip = 3 E I_z / l^3 = 4.8e5 N/m: ~50 um for half of F_c) and releases it by
  creep with time constant ~ F_c,tip 1e4 / k_tip (~0.5 s), so the tip would
  settle hundreds of ms after the joint -- contradicting the thesis, whose
  measured joint and tip settling times agree to ~1 % (Table 4.1) and whose
  simulated joint, head and tip "enter the +-10 um corridor within about
  10 ms of each other" (Section 5.3). ``FrictionSplit.rails()`` gives the
  half-and-half split (one rail at each end) for comparison; see
  docs/simulation.md for its effect.
* :class:`HeadAxis` -- the x-axis head friction and position controller (the
  thesis used an x-axis controller from earlier work that it does not
  describe). Default: a discrete PID with filtered derivative plus
  feedforward M_H a_ref + friction, poles placed at
  (s + omega_i)(s^2 + 2 zeta omega s + omega^2) for the head mass.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from gantry._validate import (require_finite, require_in_range, require_int_at_least, require_nonnegative,
                              require_one_of, require_positive)
from gantry.controllers.discretize import Discretization
from gantry.errors import ConfigError
from gantry.params import MODEL_TERM_BOUNDS

#: Computation delays of the digital controller the simulator supports [samples].
DELAYS = (0, 1)


@runtime_checkable
class ProfileLike(Protocol):
    """A reference motion (e.g. :class:`gantry.motion.profile.MotionProfile`)."""

    @property
    def duration(self) -> float: ...

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]: ...


@dataclass(frozen=True)
class FrictionSplit:
    """Share of the y-axis friction (2.16) carried at the joint and at the tip.

    Attributes
    ----------
    joint_fraction : float
        Fraction of F_c and F_v acting at the joint (x = 0); the rest acts at
        the tip (x = l). Default 1.0: all friction at the joint (drive train
        and joint carriage; the rigid-body view of (3.15)). 0.5: a rail at
        each end carries half (:meth:`rails`).
    scale : float
        Factor on F_c and F_v of Table 2.1 (0 switches friction off).
    """

    joint_fraction: float = 1.0
    scale: float = 1.0

    def __post_init__(self) -> None:
        require_in_range("joint_fraction", self.joint_fraction, 0.0, 1.0)
        require_nonnegative("scale", self.scale)

    @classmethod
    def rails(cls) -> "FrictionSplit":
        """Half of the friction at each end of the beam (one rail at each end)."""
        return cls(joint_fraction=0.5)

    @classmethod
    def off(cls) -> "FrictionSplit":
        """No friction (free-response checks)."""
        return cls(scale=0.0)


@dataclass(frozen=True)
class ModelTerms:
    """Prototype effects the thesis's model (Chapter 2) leaves out, each optional (all 0: the nominal model).

    Attributes
    ----------
    current_loop_tau : float
        Time constant [s] of the motor's current loop as a first-order lag of the torque command (the thesis
        takes the current loop as ideal, Section 2.2); in [0, 2e-3] s (a 80 Hz - infinite bandwidth loop).
    belt_stiffness_change : float
        Relative change kappa of the belt stiffness over the 0.5 m stroke, k(y_J) = k (1 + kappa y_J / 0.5 m)
        (the belt tension that varies, Chapter 6); in [-0.5, 0.5].
    joint_clearance : float
        Clearance [m] in the belt and joint coupling: no belt force within +-clearance/2 of the unstretched
        belt; in [0, 1e-4] m.
    """

    current_loop_tau: float = 0.0
    belt_stiffness_change: float = 0.0
    joint_clearance: float = 0.0

    def __post_init__(self) -> None:
        for name, (lo, hi) in MODEL_TERM_BOUNDS.items():
            object.__setattr__(self, name, require_in_range(name, getattr(self, name), lo, hi))

    def kernel_terms(self, T: float) -> np.ndarray:
        """(a, kappa, clearance) for the kernel: a = exp(-T / tau) of the current loop (0: none)."""
        a = float(np.exp(-T / self.current_loop_tau)) if self.current_loop_tau > 0 else 0.0
        return np.array([a, float(self.belt_stiffness_change), float(self.joint_clearance)])


@dataclass(frozen=True)
class HeadAxis:
    """x-axis model and position controller of the head (2.25), Section 3.6.

    The thesis does not give the x-axis friction or controller; these are
    gantry's choices (docs/simulation.md).

    Attributes
    ----------
    F_c, F_v : float
        Coulomb [N] and viscous [N s/m] friction of the head on the beam
        (2.16 with the same saturation slope as the y-axis).
    omega, zeta, omega_i : float
        Closed-loop pole placement of the PID on the head mass: poles of
        (s + omega_i)(s^2 + 2 zeta omega s + omega^2) [rad/s, -, rad/s].
    tau_d : float
        Time constant of the first-order filter on the derivative (velocity
        error from the FIR estimate (3.12)) [s].
    feedforward : bool
        Add M_H a_ref + F_v v_ref + F_c sat(v_ref) (the nominal friction).
    F_max : float or None
        Force limit of the x-axis drive [N]; None = unlimited.
    T : float or None
        Sampling time of the x-axis controller [s]; None = the y-axis sampling
        time T. A shorter one (T / HeadAxis.T an integer) keeps the head's servo
        loop, and so the head trajectory, independent of the y-axis T (the
        sampling study, docs/sampling.md); the head measurement is still sampled,
        and its velocity estimated by (3.12), at T.
    """

    F_c: float = 15.0
    F_v: float = 30.0
    omega: float = 200.0
    zeta: float = 0.9
    omega_i: float = 60.0
    tau_d: float = 2.5e-4
    feedforward: bool = True
    F_max: float | None = None
    T: float | None = None

    def __post_init__(self) -> None:
        require_nonnegative("F_c", self.F_c)
        require_nonnegative("F_v", self.F_v)
        require_positive("omega", self.omega)
        require_positive("zeta", self.zeta)
        require_nonnegative("omega_i", self.omega_i)
        require_positive("tau_d", self.tau_d)
        if self.F_max is not None:
            require_positive("F_max", self.F_max)
        if self.T is not None:
            require_positive("T", self.T)

    def gains(self, M_H: float) -> tuple[float, float, float]:
        """(K_p, K_i, K_d) placing the poles for the head mass M_H."""
        w, z, wi = self.omega, self.zeta, self.omega_i
        return (M_H * (w * w + 2 * z * w * wi), M_H * w * w * wi, M_H * (2 * z * w + wi))


@dataclass(frozen=True)
class Scenario:
    """One closed-loop simulation run.

    Attributes
    ----------
    name : str
        Scenario id (file names, logs).
    beam_profile : ProfileLike or None
        y-axis reference r(t) (Table 3.1 profiles); None = hold r = 0.
    horizon : float
        Simulated time [s]; must cover the motion (and should leave time to settle).
    controller : PositionController or None
        Position controller (:mod:`gantry.simulation.controller`); None = open
        loop (zero actuator command), e.g. for free-response checks.
    head_profile : ProfileLike or None
        x-axis reference of the head (moving-head case).
    head_fixed : float or None
        Fixed head position [m] (fixed-head case). Exactly one of
        ``head_profile`` and ``head_fixed`` must be given.
    actuator : {"compensated", "ideal"}
        "compensated": belt drive (2.23)-(2.24) with the discrete inner loop
        (3.5); "ideal": the compensated-actuator model (3.6).
    friction : FrictionSplit
        Friction split and scale.
    head_axis : HeadAxis
        x-axis friction and controller.
    n_sub : int
        Internal integration steps per sampling period T (h = T / n_sub).
    N : int
        Number of flexible modes (thesis simulation model: 5).
    quantize : bool
        Quantize the encoders (Section 2.3).
    force_limit : bool
        Apply the drive limit (|u~| <= F_max via the current command, or
        |u_K| <= F_max for the ideal actuator).
    log_decimation : int
        Keep every n-th control sample in MCAP logs (10 -> 1 kHz at T = 1e-4 s).
    initial_tip_impulse : float
        Impulse applied at the tip at t = 0 [N s] (free-response checks).
    experiment : str
        Free-text experiment id stored in logs.
    delay_samples : {0, 1}
        Computation delay of the digital controller in samples: 0 applies the
        actuator command computed from the samples at t_k over [t_k, t_k+1)
        (the thesis's simulation); 1 applies it over [t_k+1, t_k+2) (a DSP that
        outputs the result of one sampling period at the start of the next).
    inner_loop : Discretization
        How the inner-loop compensator (3.5) is discretized at T (default ZOH).
    initial_offset : float
        Position of the beam at t = 0 relative to r(0) [m] (an ensemble's encoder phase: the rest position
        within one count of the linear encoder); the controller starts as if at r(0).
    start_delay : float
        The beam motion starts this late [s], 0 <= start_delay < T (an ensemble's phase of the motion start
        within one sample); settling times are still measured from the start of the motion.
    compensator_params : GantryParameters or None
        Parameters the inner-loop compensator (3.5) was designed with, when they differ from the simulated
        plant's (an ensemble member with another belt stiffness keeps the nominal compensator); None: the
        plant's own.
    model_terms : ModelTerms
        The optional unmodelled prototype effects (current-loop lag, belt stiffness along the stroke, joint
        clearance); default: none (the thesis's model).
    """

    name: str
    beam_profile: ProfileLike | None
    horizon: float
    controller: object | None
    head_profile: ProfileLike | None = None
    head_fixed: float | None = None
    actuator: str = "compensated"
    friction: FrictionSplit = field(default_factory=FrictionSplit)
    head_axis: HeadAxis = field(default_factory=HeadAxis)
    n_sub: int = 2
    N: int = 5
    quantize: bool = True
    force_limit: bool = True
    log_decimation: int = 10
    initial_tip_impulse: float = 0.0
    experiment: str = ""
    delay_samples: int = 0
    inner_loop: Discretization = field(default_factory=Discretization)
    initial_offset: float = 0.0
    start_delay: float = 0.0
    compensator_params: object | None = None
    model_terms: ModelTerms = field(default_factory=ModelTerms)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ConfigError(f"The 'name' parameter must be a non-empty string. Got {self.name!r} instead.")
        require_positive("horizon", self.horizon)
        require_one_of("actuator", self.actuator, ("compensated", "ideal"))
        require_int_at_least("n_sub", self.n_sub, 1)
        require_int_at_least("N", self.N, 1)
        require_int_at_least("log_decimation", self.log_decimation, 1)
        if (self.head_profile is None) == (self.head_fixed is None):
            raise ConfigError("Scenario: give exactly one of 'head_profile' (moving head) and 'head_fixed' "
                              f"(fixed head); got head_profile={self.head_profile!r}, head_fixed={self.head_fixed!r}.")
        for nm in ("beam_profile", "head_profile"):
            p = getattr(self, nm)
            if p is not None and not isinstance(p, ProfileLike):
                raise ConfigError(f"The '{nm}' parameter must have .duration and .evaluate(t). "
                                  f"Got {type(p).__name__} instead.")
        if self.head_fixed is not None:
            object.__setattr__(self, "head_fixed", require_finite("head_fixed", self.head_fixed))
        require_finite("initial_tip_impulse", self.initial_tip_impulse)
        require_finite("initial_offset", self.initial_offset)
        if not 0.0 <= require_finite("start_delay", self.start_delay) < 1e-3:
            raise ConfigError(f"The 'start_delay' parameter must lie in [0, 1e-3) s (within one sample). "
                              f"Got {self.start_delay!r} instead.")
        if isinstance(self.delay_samples, bool) or self.delay_samples not in DELAYS:
            raise ConfigError(f"The 'delay_samples' parameter must be one of {list(DELAYS)}. "
                              f"Got {self.delay_samples!r} instead.")
        if not isinstance(self.model_terms, ModelTerms):
            raise ConfigError(f"The 'model_terms' parameter must be a ModelTerms. Got "
                              f"{type(self.model_terms).__name__} instead.")
        if not isinstance(self.inner_loop, Discretization):
            raise ConfigError(f"The 'inner_loop' parameter must be a Discretization. Got "
                              f"{type(self.inner_loop).__name__} instead.")

    @property
    def motion_duration(self) -> float:
        """Duration of the longest commanded motion [s] (0 if nothing moves)."""
        d = 0.0
        for p in (self.beam_profile, self.head_profile):
            if p is not None:
                d = max(d, float(p.duration))
        return d
