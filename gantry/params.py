"""Prototype parameters of the gantry robot (thesis Table 2.1, Section 3.2).

All values are SI. Each record is an immutable, validated dataclass; use
:func:`dataclasses.replace` to vary one field (e.g. a redesigned beam,
Section 5.2). :data:`PROTOTYPE` is the Siemens prototype of the thesis.

The numbers are the program's defaults, not test references: tests compare
against ``gantry/data/thesis_tables.yaml`` (a verbatim copy of the thesis's
printed numbers).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from gantry._validate import require_nonnegative, require_positive, require_in_range


@dataclass(frozen=True)
class BeamParameters:
    """Euler-Bernoulli beam with a joint mass at x = 0 (Section 2.2.1, Table 2.1).

    Attributes
    ----------
    E : float
        Modulus of elasticity [N/m^2].
    I_z : float
        Area moment of inertia of the cross section [m^4].
    rho_A : float
        Mass per unit length rho*A [kg/m].
    l : float
        Beam length [m].
    M_J : float
        Joint mass at x = 0 [kg].
    zeta : float
        Modal damping ratio of every flexible mode (Table 2.2: 0.02) [-].
    """

    E: float = 2.1e11
    I_z: float = 3.868e-7
    rho_A: float = 10.9
    l: float = 0.8
    M_J: float = 7.41
    zeta: float = 0.02

    def __post_init__(self) -> None:
        for name in ("E", "I_z", "rho_A", "l"):
            require_positive(name, getattr(self, name))
        require_nonnegative("M_J", self.M_J)
        require_in_range("zeta", self.zeta, 0.0, 1.0, high_open=True)

    @property
    def M_B(self) -> float:
        """Beam mass M_B = rho*A*l [kg]."""
        return self.rho_A * self.l


@dataclass(frozen=True)
class HeadParameters:
    """Placement head (Section 2.2.2, (2.25); Table 2.1).

    Attributes
    ----------
    M_H : float
        Head mass [kg].
    z_H : float
        Head centre of gravity below the beam neutral axis [m] (Appendix A).
    x_H_min, x_H_max : float
        Range of head positions along the beam [m] (Section 2.3).
    """

    M_H: float = 7.57
    z_H: float = -0.058
    x_H_min: float = 0.2
    x_H_max: float = 0.6

    def __post_init__(self) -> None:
        require_nonnegative("M_H", self.M_H)
        require_nonnegative("x_H_min", self.x_H_min)
        require_positive("x_H_max", self.x_H_max)
        if not self.x_H_max > self.x_H_min:
            from gantry.errors import ParameterError
            raise ParameterError(
                f"The 'x_H_max' parameter must be > x_H_min = {self.x_H_min}. Got {self.x_H_max} instead.")


@dataclass(frozen=True)
class TransmissionParameters:
    """Belt-drive transmission (2.23)-(2.24), Table 2.1.

    Attributes
    ----------
    r_1 : float
        Driving pulley radius [m].
    J_1 : float
        Driving pulley + motor moment of inertia [kg m^2].
    k : float
        Belt spring constant [N/m].
    torque_constant : float
        N_p * lambda_m of the motor, (2.26) [N m/A].
    F_max : float
        Peak drive force available, about 900 N (Section 2.3) [N].
    """

    r_1: float = 0.0167
    J_1: float = 7.47e-4
    k: float = 2.8e6
    torque_constant: float = 0.77
    F_max: float = 900.0

    def __post_init__(self) -> None:
        for name in ("r_1", "J_1", "k", "torque_constant", "F_max"):
            require_positive(name, getattr(self, name))


@dataclass(frozen=True)
class FrictionParameters:
    """Friction (2.16) of the y-axis, Table 2.1.

    Attributes
    ----------
    F_v : float
        Viscous friction coefficient [N s/m].
    F_c : float
        Coulomb friction level [N].
    sat_slope : float
        Slope of the saturation that replaces sgn(v) [s/m] (thesis: 1e4).
    """

    F_v: float = 100.0
    F_c: float = 50.0
    sat_slope: float = 1.0e4

    def __post_init__(self) -> None:
        require_nonnegative("F_v", self.F_v)
        require_nonnegative("F_c", self.F_c)
        require_positive("sat_slope", self.sat_slope)


@dataclass(frozen=True)
class InnerLoopParameters:
    """Inner-loop transmission compensator (3.5) design parameters (Section 3.2).

    Attributes
    ----------
    omega_t : float
        Desired actuator natural frequency omega~ [rad/s].
    zeta_t : float
        Desired actuator damping ratio zeta~ [-].
    alpha_t : float
        Pole-zero cancellation parameter alpha~ [rad/s].
    """

    omega_t: float = 2000.0
    zeta_t: float = 0.9
    alpha_t: float = 2000.0

    def __post_init__(self) -> None:
        require_positive("omega_t", self.omega_t)
        require_positive("zeta_t", self.zeta_t)
        require_positive("alpha_t", self.alpha_t)


@dataclass(frozen=True)
class SensorParameters:
    """Sensor resolutions (Section 2.3) and the controller sampling time (Section 3.5).

    Attributes
    ----------
    linear_resolution : float
        Linear encoder quantum (joint, tip, head) [m].
    rotary_resolution : float
        Rotary encoder quantum, 2*pi/40 mrad [rad].
    T : float
        Controller sampling time [s].
    """

    linear_resolution: float = 1.0e-6
    rotary_resolution: float = 2.0 * 3.141592653589793 / 40.0 * 1e-3
    T: float = 1.0e-4

    def __post_init__(self) -> None:
        require_nonnegative("linear_resolution", self.linear_resolution)
        require_nonnegative("rotary_resolution", self.rotary_resolution)
        require_positive("T", self.T)


@dataclass(frozen=True)
class GantryParameters:
    """All prototype parameters together (Table 2.1 + Section 3.2)."""

    beam: BeamParameters = field(default_factory=BeamParameters)
    head: HeadParameters = field(default_factory=HeadParameters)
    transmission: TransmissionParameters = field(default_factory=TransmissionParameters)
    friction: FrictionParameters = field(default_factory=FrictionParameters)
    inner_loop: InnerLoopParameters = field(default_factory=InnerLoopParameters)
    sensors: SensorParameters = field(default_factory=SensorParameters)

    @property
    def total_mass(self) -> float:
        """Complete moving mass M = M_J + M_B + M_H [kg] (Section 2.2.2, 5.1)."""
        return self.beam.M_J + self.beam.M_B + self.head.M_H

    def with_beam(self, **changes: float) -> "GantryParameters":
        """Return a copy with beam fields replaced (e.g. a redesigned beam)."""
        return replace(self, beam=replace(self.beam, **changes))


PROTOTYPE = GantryParameters()
"""The Siemens prototype gantry robot of the thesis (Table 2.1)."""


#: Bounds of the optional unmodelled prototype effects (SI: s, -, m), their physical ranges
#: (docs/uncertainty.md, "The thesis's LTI degradation"): checked by
#: :class:`gantry.simulation.scenario.ModelTerms` and by the experiment field ``simulation.model_terms``.
MODEL_TERM_BOUNDS = {"current_loop_tau": (0.0, 2e-3), "belt_stiffness_change": (-0.5, 0.5),
                     "joint_clearance": (0.0, 1e-4)}
