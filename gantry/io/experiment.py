"""Experiment files: a validated schema (pydantic) for YAML experiments.

An experiment names the model (Table 2.1 defaults, overridable), the
controller designs (LTI, GS1-GS3 with weights, grids, rate bounds,
discretization), the motion scenarios (beam and head profiles, head cases),
the simulation settings, the tables and figures to produce, parameter sweeps,
and the regression-check tolerances.

Unknown keys are errors, and so are values of the wrong type: the schema is
strict (``omega: true`` or ``q: "41"`` are not numbers), numbers must be
finite, names that become folders (experiment name, design ids, sweep names)
must be safe path components, and sizes are bounded (:mod:`gantry.io.limits`).
What needs the resolved model (head positions on the beam, profile
feasibility, sweep paths, ...) is checked right after the schema by
:func:`gantry.io.experiment_checks.check_experiment`;
:func:`gantry.io.experiment_loader.load_experiment` runs both, before any design runs. Every error names the file, the line, the
field and what is allowed, e.g.::

    experiments/lti.yaml:12: designs.0.weights.omega: Input should be greater than 0 (got -400)
"""

from __future__ import annotations

import json
import re
from typing import Annotated, Any, Literal, Union

from pydantic import (AfterValidator, BaseModel, BeforeValidator, ConfigDict, Discriminator, Field, Tag,
                      ValidationError, ValidationInfo, field_validator, model_validator)

from gantry.errors import ParameterError
from gantry.io import limits as L


def _as_tuple(v: Any) -> Any:
    """YAML has no tuples: accept a list where the schema has a fixed-length pair."""
    return tuple(v) if isinstance(v, list) else v


def _within(lo: float, hi: float, why: str, unit: str = ""):
    """An AfterValidator: the value must lie in [lo, hi] (the error states the bound and why)."""
    def check(v: float) -> float:
        if not lo <= v <= hi:
            raise ValueError(f"must lie in [{lo:g}, {hi:g}]{unit} ({why}); got {v!r}")
        return v
    return AfterValidator(check)


_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")
#: Folders of the results root that are not experiments (an experiment of that name would mix into them).
RESERVED_NAMES = frozenset({"cache", "baseline", "bench"})


def safe_name_error(v: str, max_len: int = L.NAME_MAX) -> str | None:
    """Why ``v`` is not a safe path component (None if it is one)."""
    if not isinstance(v, str) or not (1 <= len(v) <= max_len) or not _NAME.fullmatch(v):
        return (f"must be 1-{max_len} characters from A-Z a-z 0-9 _ . - starting with a letter or digit "
                f"(it becomes a folder or file name); got {v!r}")
    return None


def _safe_name(v: str) -> str:
    msg = safe_name_error(v)
    if msg:
        raise ValueError(msg)
    return v


PositiveFloat = Annotated[float, Field(gt=0)]
NonNegFloat = Annotated[float, Field(ge=0)]
Pair = Annotated[tuple[float, float], BeforeValidator(_as_tuple)]
SafeName = Annotated[str, AfterValidator(_safe_name)]


class _Strict(BaseModel):
    """Strict records: unknown keys, wrong types (a bool for a number) and inf/nan are errors."""

    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True, strict=True,
                              allow_inf_nan=False)


# --------------------------------------------------------------------------- model
class BeamOverrides(_Strict):
    """Overrides of the beam parameters (Table 2.1). Omitted fields keep the prototype value."""

    E: PositiveFloat | None = None
    I_z: PositiveFloat | None = None
    rho_A: PositiveFloat | None = None
    l: PositiveFloat | None = None
    M_J: NonNegFloat | None = None
    zeta: Annotated[float, Field(ge=0, lt=1)] | None = None
    beam_mass_pct: Annotated[float, Field(gt=0, le=100)] | None = Field(
        None, description="Redesigned beam (Section 5.2): beam mass in % of the prototype's M_B.")
    I_z_pct: Annotated[float, Field(gt=0, le=1000)] | None = Field(
        None, description="Redesigned beam: I_z in % of the prototype's I_z.")


class HeadOverrides(_Strict):
    M_H: NonNegFloat | None = None
    z_H: float | None = None
    x_H_min: NonNegFloat | None = None
    x_H_max: PositiveFloat | None = None


class TransmissionOverrides(_Strict):
    r_1: PositiveFloat | None = None
    J_1: PositiveFloat | None = None
    k: PositiveFloat | None = None
    torque_constant: PositiveFloat | None = None
    F_max: PositiveFloat | None = None


class FrictionOverrides(_Strict):
    F_v: NonNegFloat | None = None
    F_c: NonNegFloat | None = None
    sat_slope: PositiveFloat | None = None


class InnerLoopOverrides(_Strict):
    omega_t: PositiveFloat | None = None
    zeta_t: PositiveFloat | None = None
    alpha_t: PositiveFloat | None = None


class ModelSpec(_Strict):
    """Physical model: Table 2.1 defaults plus overrides."""

    beam: BeamOverrides = BeamOverrides()
    head: HeadOverrides = HeadOverrides()
    transmission: TransmissionOverrides = TransmissionOverrides()
    friction: FrictionOverrides = FrictionOverrides()
    inner_loop: InnerLoopOverrides = InnerLoopOverrides()
    n_modes: Annotated[int, Field(ge=1, le=20)] = Field(5, description="Flexible modes of the simulation model (thesis: 5).")

    def parameters(self):
        """The resolved :class:`gantry.params.GantryParameters`."""
        from dataclasses import replace

        from gantry.params import PROTOTYPE

        p = PROTOTYPE
        beam = {k: v for k, v in self.beam.model_dump().items()
                if v is not None and k not in ("beam_mass_pct", "I_z_pct")}
        if self.beam.beam_mass_pct is not None:
            beam.setdefault("rho_A", p.beam.rho_A * self.beam.beam_mass_pct / 100.0)
        if self.beam.I_z_pct is not None:
            beam.setdefault("I_z", p.beam.I_z * self.beam.I_z_pct / 100.0)
        def sub(obj, over):
            changes = {k: v for k, v in over.model_dump().items() if v is not None}
            return replace(obj, **changes) if changes else obj
        return replace(p, beam=replace(p.beam, **beam) if beam else p.beam,
                       head=sub(p.head, self.head), transmission=sub(p.transmission, self.transmission),
                       friction=sub(p.friction, self.friction), inner_loop=sub(p.inner_loop, self.inner_loop))


# --------------------------------------------------------------------------- designs
class Weights(_Strict):
    """Design weights (Sections 4.1.2, 4.2.3). Omitted fields take the thesis's value for the design type."""

    omega: PositiveFloat | None = None
    zeta: PositiveFloat | None = None
    c_I: PositiveFloat | None = None
    W_d1: NonNegFloat | None = None
    W_d2: NonNegFloat | None = None
    W_z2: NonNegFloat | None = None
    W_z3: NonNegFloat | None = None
    W_z1_mix: Pair | None = None


#: The weights each design type uses (Sections 4.1.2, 4.2.3): GS2/GS3 have a first-order S_d (4.31)
#: without zeta and no integrator filter (c_I); W_z1_mix is GS3's (4.34). A weight a type does not use
#: is an error (it would be ignored).
WEIGHTS_USED: dict[str, frozenset[str]] = {
    "LTI": frozenset({"omega", "zeta", "c_I", "W_d1", "W_d2", "W_z2", "W_z3"}),
    "GS1": frozenset({"omega", "zeta", "c_I", "W_d1", "W_d2", "W_z2", "W_z3"}),
    "GS2": frozenset({"omega", "W_d1", "W_d2", "W_z2", "W_z3"}),
    "GS3": frozenset({"omega", "W_d1", "W_d2", "W_z2", "W_z3", "W_z1_mix"}),
}
#: Readings of the lost synthesis diagrams a GS design supports, and the q_flex they select.
GS_READINGS = {"literal": "q1", "q1_k_normalized": "q1_k_normalized"}


class PoleRegionSpec(_Strict):
    """LMI pole region of the closed loop (Chilali-Gahinet), rad/s and deg (gantry.synthesis.pole_region)."""

    max_modulus: PositiveFloat | None = Field(None, description="|s| < max_modulus [rad/s].")
    min_decay: PositiveFloat | None = Field(None, description="Re s < -min_decay [rad/s].")
    max_decay: PositiveFloat | None = Field(None, description="Re s > -max_decay [rad/s].")
    max_angle_deg: Annotated[float, Field(gt=0, lt=90)] | None = Field(
        None, description="|Im s| < tan(angle) (-Re s): damping >= cos(angle).")

    @model_validator(mode="after")
    def _not_empty(self) -> "PoleRegionSpec":
        if all(v is None for v in (self.max_modulus, self.min_decay, self.max_decay, self.max_angle_deg)):
            raise ValueError("give at least one of max_modulus, min_decay, max_decay, max_angle_deg "
                             "(or pole_region: off)")
        try:
            self.region()              # PoleRegion's own checks (an empty intersection, ...), in one place
        except ParameterError as exc:
            raise ValueError(str(exc)) from None
        return self

    def region(self):
        """The :class:`~gantry.synthesis.pole_region.PoleRegion`."""
        from gantry.synthesis.pole_region import PoleRegion

        return PoleRegion(max_modulus=self.max_modulus, min_decay=self.min_decay, max_decay=self.max_decay,
                          max_angle_deg=self.max_angle_deg)


class SynthesisSpec(_Strict):
    variable_bound: PositiveFloat | None = Field(
        None, description="Bound X, Y <= R I on the LMI variables, in the design's coordinates "
                          "(docs/lti_design.md, docs/gs_design.md); null = the design's documented default.")
    feasibility_radius: PositiveFloat | None = Field(
        None, description="GS: Euclidean norm of all LMI decision variables <= this (LMI Lab's feasibility "
                          "radius), in the design's coordinates; null = not imposed.")
    pole_region: PoleRegionSpec | Literal["off"] | None = Field(
        None, description="Closed-loop pole region imposed with the LMIs; null = the design's default "
                          "(GS: max_modulus 3e3 rad/s; LTI: none), off = none.")
    gamma_search: Literal["bisection", "backoff"] | None = Field(
        None, description="GS: certified bisection (default) or the single min-gamma + back-off solve.")
    basis: Literal["affine", "quadratic", "constant"] | None = Field(
        None, description="GS: basis of X, Y and the hat variables; null = quadratic (the thesis's (4.29) is affine).")
    dhat_free: bool | None = Field(None, description="GS: D_hat free instead of D_hat = 0 (thesis); null = 0.")
    backoff: NonNegFloat | None = Field(None, description="Back-off solve at (1 + backoff) * gamma_opt; null = default.")
    bisection_rtol: Annotated[float, Field(gt=0, le=1)] | None = Field(
        None, description="GS: the bisection stops when certified / lower - 1 <= this; null = 0.02 (docs/gs_design.md). "
                          "A coarser value (e.g. 0.08, used by the tuning studies) costs up to that much gamma "
                          "and saves solves.")
    special_cases: bool | None = Field(
        None, description="GS: also solve the constant-X and constant-Y special cases at the bracket's low end; "
                          "null = yes.")
    region_steps: Annotated[int, Field(ge=0, le=20)] | None = Field(
        None, description="GS: bisection solves with the pole region after its first certified gamma; null = 2.")
    domain: Literal["continuous", "discrete"] = Field(
        "continuous", description="continuous: synthesize a continuous controller and discretize it at "
                                  "discretization.T (Section 4.1.2); discrete (LTI only): discretize the generalized "
                                  "plant at discretization.T and synthesize a discrete controller (docs/sampling.md).")

    def region_or_default(self, default):
        """The PoleRegion to use: the spec's, None for 'off', else ``default``."""
        if self.pole_region == "off":
            return None
        if self.pole_region is None:
            return default
        return self.pole_region.region()


class DiscretizationSpec(_Strict):
    T: Annotated[float, _within(L.T_MIN, L.T_MAX, "controller sampling time", " s")] = 1e-4
    method: Literal["zoh", "tustin"] = "zoh"


class GridSpec(_Strict):
    start: float
    stop: float
    q: Annotated[int, Field(ge=2), _within(2, L.Q_MAX, "controllers on the interpolation grid (4.23); "
                                                        "the thesis uses 41")]

    @field_validator("stop")
    @classmethod
    def _order(cls, v: float, info: ValidationInfo) -> float:
        start = info.data.get("start")
        if start is not None and not v > start:
            raise ValueError(f"must be > start ({start}); got {v}")
        return v


def _increasing(v: list[float] | None) -> list[float] | None:
    if v is not None and any(b <= a for a, b in zip(v, v[1:])):
        raise ValueError(f"must be strictly increasing; got {v}")
    return v


class DesignSpec(_Strict):
    """One controller design."""

    id: SafeName
    type: Literal["LTI", "GS1", "GS2", "GS3"]
    optional: bool = Field(False, description="A synthesis or check failure of this design is recorded and reported "
                                              "(design index, tables) instead of ending the run; its scenarios "
                                              "must not be simulated. Not part of the design cache key.")
    weights: Weights = Weights()
    x_H: Annotated[float, Field(ge=0)] = Field(0.5, description="LTI design head position [m].")
    design_grid: Annotated[list[float] | None, Field(min_length=2, max_length=L.DESIGN_GRID_MAX),
                           AfterValidator(_increasing)] = Field(None, description="GS design grid (4.30) [m].")
    rate_bounds: Pair = (-3.5, 3.5)
    verify_step: Annotated[float, _within(L.VERIFY_STEP_MIN, L.VERIFY_STEP_MAX, "verification grid step",
                                          " m")] = 0.001
    controller_grid: GridSpec = GridSpec(start=0.2, stop=0.6, q=41)
    synthesis: SynthesisSpec = SynthesisSpec()
    discretization: DiscretizationSpec = DiscretizationSpec()
    parameter_dependence: Literal["XY", "X_const", "Y_const"] = "XY"
    d2: Literal["shared", "per_sensor"] | None = Field(
        None, description="GS3: one sensor noise d2 on both positions (w = [r, d1, d2], (4.32)) or one per "
                          "sensor; null = the design's default (per sensor, docs/gs_design.md).")
    reading: str = Field("literal", description="Reading of the lost synthesis diagram (Figure 4.1/4.7/4.8), "
                                                "a key of gantry.designs.figure_4_1.READINGS (docs/lti_design.md).")

    @field_validator("reading")
    @classmethod
    def _reading(cls, v: str) -> str:
        from gantry.designs.figure_4_1 import READINGS

        if v not in READINGS:
            raise ValueError(f"unknown reading {v!r}; allowed: {sorted(READINGS)}")
        return v

    @field_validator("rate_bounds")
    @classmethod
    def _rates(cls, v: tuple[float, float]) -> tuple[float, float]:
        lo, hi = v
        if not hi > lo:
            raise ValueError(f"must be [low, high] with high > low; got {list(v)}")
        if max(abs(lo), abs(hi)) > L.RATE_BOUND_MAX:
            raise ValueError(f"must lie in [-{L.RATE_BOUND_MAX:g}, {L.RATE_BOUND_MAX:g}] m/s (head velocity; the "
                             f"thesis uses +-3.5); got {list(v)}")
        return v


# --------------------------------------------------------------------------- scenarios
class ExplicitProfile(_Strict):
    """A jerk-limited profile given by its parameters (Figure 3.2)."""

    distance: float = Field(..., description="Move length [m]; sign = direction; != 0.")
    v_max: Annotated[float, Field(gt=0), _within(0, L.PROFILE_V_MAX, "velocity limit", " m/s")]
    a_max: Annotated[float, Field(gt=0), _within(0, L.PROFILE_A_MAX, "acceleration limit", " m/s^2")]
    t_r: Annotated[float, _within(L.T_R_MIN, L.T_R_MAX, "acceleration rise time; bang-bang profiles use 1e-7",
                                  " s")]

    @field_validator("distance")
    @classmethod
    def _nonzero(cls, v: float) -> float:
        return _move_length(v)


def _move_length(v: float) -> float:
    if v == 0:
        raise ValueError("distance must be != 0")
    if abs(v) > L.DISTANCE_MAX:
        raise ValueError(f"must lie in [-{L.DISTANCE_MAX:g}, {L.DISTANCE_MAX:g}] m (the y-axis travels about 1 m); "
                         f"got {v!r}")
    return v


class NamedProfile(_Strict):
    """A Table 3.1 profile by distance and type."""

    distance_mm: Literal[10, 25, 50, 100, 250, 500]
    type: Literal["smooth", "bang-bang"]


class OptimalProfile(_Strict):
    """The time-optimal jerk-limited profile for the experiment's beam (Section 5.1, Table 5.1)."""

    optimal_distance: Annotated[float, AfterValidator(_move_length)] = Field(0.5, description="Move length [m].")
    t_r: Annotated[float, _within(L.T_R_MIN, L.T_R_MAX, "acceleration rise time", " s")] = 0.01
    F_max: PositiveFloat = 890.0


def _profile_kind(v: Any) -> str:
    if isinstance(v, dict):
        if "distance_mm" in v:
            return "named"
        return "optimal" if "optimal_distance" in v else "explicit"
    return {NamedProfile: "named", OptimalProfile: "optimal"}.get(type(v), "explicit")


ProfileSpec = Annotated[Union[Annotated[NamedProfile, Tag("named")], Annotated[ExplicitProfile, Tag("explicit")],
                              Annotated[OptimalProfile, Tag("optimal")]],
                        Discriminator(_profile_kind)]


ScenarioTable = Literal["4.1", "4.2", "4.3", "4.4", "5.3"]


class ScenarioSpec(_Strict):
    """A set of simulated scenarios: every beam profile x every head case x every controller."""

    controllers: Annotated[list[SafeName], Field(min_length=1)] | Literal["all"] = "all"
    profiles: Annotated[list[ProfileSpec], Field(min_length=1, max_length=100)] = Field(
        default_factory=lambda: [NamedProfile(distance_mm=500, type="smooth")])
    heads: Annotated[list[Literal["0.2", "0.4", "0.6", "moving"] | float], Field(min_length=1, max_length=100)] = \
        Field(default_factory=lambda: ["moving"])
    head_profile: ExplicitProfile | None = Field(
        None, description="Head x-axis profile for 'moving'; default: Section 3.6 for 0.5 m, else the beam distance.")
    head_start: float = 0.2
    horizon: Annotated[float, Field(gt=0), _within(0, L.HORIZON_MAX, "simulated samples at 10 kHz are kept in "
                                                                     "memory; the thesis uses 1.5 s", " s")] = \
        Field(0.8, description="Simulated time after the start of the motion [s].")
    table: ScenarioTable | None = None


class SimulationSpec(_Strict):
    """Simulation settings (docs/simulation.md).

    ``friction_joint_fraction``: share of the y-axis friction (2.16) at the joint; the rest acts at
    the tip. The thesis does not say; gantry's default 0.5 has the beam resting on one rail at each
    end. (All friction at the joint, 1.0, destabilizes the gamma-1.67 LTI design at fixed heads 0.2
    and 0.4 m; see docs/simulation.md.) ``n_sub``: integration substeps per sampling period
    (2 is converged to < 0.06 ms with exact encoders; 4 leaves a margin).
    ``friction_model``: "stiction" (default) replaces the slope sigma = 1e4 s/m of the saturated sign
    function in (2.16) by 1e8 s/m, so that the beam sticks at standstill as the hardware does; "thesis"
    keeps the model's slope (``model.friction.sat_slope``, Table 2.1 text: 1e4 s/m), under which the
    beam creeps at F / (F_c sigma) ~ 80 um/s against a 40 N holding force and many loops never stay
    within +-10 um (docs/simulation.md, "Friction model").
    """

    actuator: Literal["compensated", "ideal"] = "compensated"
    n_sub: Annotated[int, Field(ge=1, le=1000)] = 4
    friction_joint_fraction: Annotated[float, Field(ge=0, le=1)] = 0.5
    friction_model: Literal["stiction", "thesis"] = "stiction"
    quantize: bool = True
    log_rate_hz: Annotated[float, _within(L.LOG_RATE_MIN, L.LOG_RATE_MAX, "at most the 10 kHz control rate",
                                          " Hz")] = 1000.0
    mcap: bool = True
    delay_samples: Annotated[int, _within(0, L.DELAY_SAMPLES_MAX, "computation delay of the digital controller "
                                                                  "in samples")] = Field(
        0, description="0: the command computed at t_k is applied at t_k (the thesis's simulation); 1: at t_k+1.")


class SweepSpec(_Strict):
    """A parameter sweep: dotted parameter path(s), their values, the outputs to collect.

    With several parameters, each value is a list with one entry per parameter
    (they vary together, e.g. the beam study's (beam_mass_pct, I_z_pct) pairs).
    """

    name: SafeName
    parameter: str | Annotated[list[str], Field(min_length=1, max_length=20)] = Field(
        ..., description="Dotted path(s) into the experiment, e.g. 'designs.0.weights.W_z3' or "
                         "'model.beam.beam_mass_pct'.")
    values: list[Any] = Field(..., min_length=1, max_length=L.SWEEP_VALUES_MAX)
    outputs: list[Literal["gamma", "verified_norm", "settling", "joint_ms", "tip_ms", "head_y_ms"]] = Field(
        default_factory=lambda: ["gamma"])
    designs: list[SafeName] | None = Field(None, description="Design ids the sweep re-runs (default: all).")
    scenario_tables: list[ScenarioTable] | None = Field(
        None, description="Only the scenario specs with these 'table' values are re-run (default: all).")

    @field_validator("values")
    @classmethod
    def _shape(cls, values: list[Any], info: ValidationInfo) -> list[Any]:
        parameter = info.data.get("parameter")
        if isinstance(parameter, list):
            for i, v in enumerate(values):
                if not isinstance(v, list) or len(v) != len(parameter):
                    raise ValueError(f"values[{i}] must be a list of {len(parameter)} entries "
                                     f"(one per parameter {parameter}); got {v!r}")
        return values


def _unique(v: list[Any] | None) -> list[Any] | None:
    if v is not None and len(set(v)) != len(v):
        raise ValueError(f"must not repeat a value; got {v}")
    return v


SamplingT = Annotated[float, _within(L.T_MIN, L.T_MAX, "sampling time", " s")]


class DiscreteDesignSpec(_Strict):
    """LTI designs to synthesize in discrete time at the given sampling times (docs/sampling.md)."""

    designs: Annotated[list[SafeName], Field(min_length=1, max_length=10), AfterValidator(_unique)]
    T: Annotated[list[SamplingT], Field(min_length=1, max_length=L.SAMPLING_T_MAX_COUNT), AfterValidator(_unique)]


class SamplingSpec(_Strict):
    """The sampling study (docs/sampling.md): the 0.5 m smooth move with moving head for every
    controller x sampling time x discretization method x computation delay x actuator model.

    Each controller is rediscretized from its stored continuous matrices at every T (GS: each of
    the 2q controllers (4.23)); the inner loop (3.5) is discretized at T by the same method, and the
    head-velocity FIR filter (3.12) uses T. ``tustin_prewarp`` prewarps every discretized block at
    the first bending frequency of the simulation beam with the head at ``prewarp_x_H``.
    """

    controllers: Annotated[list[SafeName], Field(min_length=1, max_length=20), AfterValidator(_unique)] | \
        Literal["all"] = "all"
    T: Annotated[list[SamplingT], Field(min_length=1, max_length=L.SAMPLING_T_MAX_COUNT),
                 AfterValidator(_unique)] = Field(default_factory=lambda: [1e-4, 2e-4, 5e-4, 1e-3, 2e-3])
    methods: Annotated[list[Literal["zoh", "tustin", "tustin_prewarp"]], Field(min_length=1),
                       AfterValidator(_unique)] = Field(default_factory=lambda: ["zoh", "tustin", "tustin_prewarp"])
    delay_samples: Annotated[list[Annotated[int, _within(0, L.DELAY_SAMPLES_MAX, "computation delay in samples")]],
                             Field(min_length=1), AfterValidator(_unique)] = Field(default_factory=lambda: [0, 1])
    actuators: Annotated[list[Literal["compensated", "ideal"]], Field(min_length=1), AfterValidator(_unique)] = \
        Field(default_factory=lambda: ["compensated"])
    prewarp_x_H: Annotated[float, Field(ge=0)] = Field(
        0.4, description="Head position [m] at which the first bending frequency (the prewarping frequency) is taken.")
    profile: ProfileSpec = Field(default_factory=lambda: NamedProfile(distance_mm=500, type="smooth"))
    head: Literal["0.2", "0.4", "0.6", "moving"] | float = "moving"
    head_profile: ExplicitProfile | None = None
    head_start: float = 0.2
    horizon: Annotated[float, Field(gt=0), _within(0, L.HORIZON_MAX, "simulated time", " s")] = 1.5
    stability_points: Annotated[int, _within(1, L.STABILITY_POINTS_MAX, "frozen head positions of the "
                                                                        "spectral-radius check")] = 17
    discrete_design: DiscreteDesignSpec | None = None

    def n_runs(self, n_designs: int) -> int:
        """Simulated runs of the study in an experiment with ``n_designs`` designs: (controllers x T x methods
        + discrete designs x their T) x delays x actuators."""
        n_ctrl = n_designs if self.controllers == "all" else len(self.controllers)
        dd = self.discrete_design
        n_disc = 0 if dd is None else len(dd.designs) * len(dd.T)
        return (n_ctrl * len(self.T) * len(self.methods) + n_disc) * len(self.delay_samples) * len(self.actuators)

    def scenario(self) -> "ScenarioSpec":
        """The study's motion as a scenario spec (for the profile and head-case helpers)."""
        return ScenarioSpec(controllers="all", profiles=[self.profile], heads=[self.head],
                            head_profile=self.head_profile, head_start=self.head_start, horizon=self.horizon)


class CheckSpec(_Strict):
    settling_tol_ms: PositiveFloat = 1.0
    gamma_rtol: PositiveFloat = 0.01
    final_error_tol_um: PositiveFloat = Field(
        1.0, description="Tolerance on a scenario's final joint error (where the baseline has one) [um].")
    baseline: str | None = Field(None, description="Baseline file (default results/baseline/<name>.json).")


TableId = Literal["2.2", "3.1", "5.1", "5.2", "A.1", "eig", "4.1", "4.2", "4.3", "4.4", "5.3", "gamma", "head",
                  "gs_claims", "sampling", "sampling_summary", "sampling_limit", "sampling_designs", "section_4_3",
                  "gs_vs_lti", "tuned_weights", "sweeps"]
#: Figure names (gantry.reports.figures.make_figure; "settling_0_5m" and "settling_distance" are the
#: long names of "4.19" and "4.20").
FigureId = Literal["4.19", "settling_0_5m", "4.20", "settling_distance", "5.2", "sensitivity", "sampling",
                   "responses"]


class Experiment(_Strict):
    """A gantry experiment file.

    Cross-field rules (unique design ids, known controllers, head positions,
    profiles, sweeps) are checked by
    :func:`gantry.io.experiment_checks.check_experiment`, which
    :func:`load_experiment` runs after the schema.
    """

    name: str
    description: Annotated[str, Field(max_length=10_000)] = ""
    model: ModelSpec = ModelSpec()
    designs: Annotated[list[DesignSpec], Field(max_length=100)] = Field(default_factory=list)
    scenarios: Annotated[list[ScenarioSpec], Field(max_length=100)] = Field(default_factory=list)
    simulation: SimulationSpec = SimulationSpec()
    tables: list[TableId] = Field(default_factory=list)
    figures: list[FigureId] = Field(default_factory=list)
    sweeps: Annotated[list[SweepSpec], Field(max_length=20)] = Field(default_factory=list)
    sampling: SamplingSpec | None = Field(
        None, description="The sampling study (docs/sampling.md); merged from an included file if not given here.")
    check: CheckSpec = CheckSpec()
    include: Annotated[list[str], Field(max_length=20)] = Field(
        default_factory=list, description="Other experiment files (relative paths) whose designs (and sampling "
                                          "study) are merged in.")

    @field_validator("name")
    @classmethod
    def _name(cls, v: str, info: ValidationInfo) -> str:
        # a sweep's derived experiments are named "<experiment>.<sweep>.<index>" (gantry.io.sweep_values)
        derived = bool(info.context and info.context.get("derived"))
        msg = safe_name_error(v, 2 * L.NAME_MAX + 12 if derived else L.NAME_MAX)
        if msg:
            raise ValueError(msg)
        if v in RESERVED_NAMES:
            raise ValueError(f"{v!r} is a folder of the results root that is not an experiment; "
                             f"reserved: {sorted(RESERVED_NAMES)}")
        return v



def _data_path(data: Any, loc: tuple) -> tuple:
    """Keep the parts of a pydantic error location that address the data (drop type tags)."""
    out: list[Any] = []
    cur = data
    for part in loc:
        if isinstance(cur, dict) and isinstance(part, str) and part in cur:
            out.append(part)
            cur = cur[part]
        elif isinstance(cur, list) and isinstance(part, int) and 0 <= part < len(cur):
            out.append(part)
            cur = cur[part]
        elif isinstance(cur, dict) and isinstance(part, str) and not out[-1:] == [part]:
            # a key that is missing or unknown: it is the field being reported
            if part not in ("named", "explicit", "optimal") and "[" not in part and part not in ("float", "int", "str", "bool"):
                out.append(part)
                cur = None
    return tuple(out)


def _short(v: Any, n: int = 80) -> str:
    r = repr(v)
    return r if len(r) <= n else r[:n - 3] + "..."


def validation_problems(exc: ValidationError, data: Any) -> list[tuple[tuple[Any, ...], str]]:
    """(field path in ``data``, message) for every pydantic error, without type tags, with the value received."""
    out = []
    for err in exc.errors():
        msg = err.get("msg", "invalid")
        kind = err.get("type")
        if kind == "extra_forbidden":
            msg = "unknown key (not allowed here)"
        elif kind == "value_error":
            msg = msg.removeprefix("Value error, ")
        got = err.get("input")
        quiet = kind in ("missing", "extra_forbidden", "value_error") or isinstance(got, (dict, list))
        out.append((_data_path(data, tuple(err.get("loc", ()))), msg + ("" if quiet else f" (got {_short(got)})")))
    return out


def resolved_dict(exp: Experiment) -> dict[str, Any]:
    """The fully resolved experiment as plain data (recorded with every result)."""
    return json.loads(exp.model_dump_json())
