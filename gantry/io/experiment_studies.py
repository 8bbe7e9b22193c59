"""The studies of the experiment schema: parameter sweeps and the sampling study (docs/sampling.md)."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import AfterValidator, Field, ValidationInfo, field_validator

from gantry.io import limits as L
from gantry.io.experiment_fields import SafeName, SamplingT, StrictRecord, unique_values, within
from gantry.io.experiment_scenarios import ExplicitProfile, NamedProfile, ProfileSpec, ScenarioSpec, ScenarioTable

__all__ = ["SweepSpec", "DiscreteDesignSpec", "SamplingSpec"]


class SweepSpec(StrictRecord):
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

    @property
    def parameters(self) -> list[str]:
        """The swept path(s) as a list (one entry for a single parameter)."""
        return list(self.parameter) if isinstance(self.parameter, list) else [self.parameter]

    def assignments(self, value: Any) -> list[tuple[str, Any]]:
        """(path, value) of each swept parameter for one entry of ``values``."""
        return list(zip(self.parameters, value if isinstance(self.parameter, list) else [value]))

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


class DiscreteDesignSpec(StrictRecord):
    """LTI designs to synthesize in discrete time at the given sampling times (docs/sampling.md)."""

    designs: Annotated[list[SafeName], Field(min_length=1, max_length=10), AfterValidator(unique_values)]
    T: Annotated[list[SamplingT], Field(min_length=1, max_length=L.SAMPLING_T_MAX_COUNT), AfterValidator(unique_values)]


class SamplingSpec(StrictRecord):
    """The sampling study (docs/sampling.md): the 0.5 m smooth move with moving head for every
    controller x sampling time x discretization method x computation delay x actuator model.

    Each controller is rediscretized from its stored continuous matrices at every T (GS: each of
    the 2q controllers (4.23)); the inner loop (3.5) is discretized at T by the same method, and the
    head-velocity FIR filter (3.12) uses T. ``tustin_prewarp`` prewarps every discretized block at
    the first bending frequency of the simulation beam with the head at ``prewarp_x_H``.
    """

    controllers: Annotated[list[SafeName], Field(min_length=1, max_length=20), AfterValidator(unique_values)] | \
        Literal["all"] = "all"
    T: Annotated[list[SamplingT], Field(min_length=1, max_length=L.SAMPLING_T_MAX_COUNT),
                 AfterValidator(unique_values)] = Field(default_factory=lambda: [1e-4, 2e-4, 5e-4, 1e-3, 2e-3])
    methods: Annotated[list[Literal["zoh", "tustin", "tustin_prewarp"]], Field(min_length=1),
                       AfterValidator(unique_values)] = Field(default_factory=lambda: ["zoh", "tustin", "tustin_prewarp"])
    delay_samples: Annotated[list[Annotated[int, within(0, L.DELAY_SAMPLES_MAX, "computation delay in samples")]],
                             Field(min_length=1), AfterValidator(unique_values)] = Field(default_factory=lambda: [0, 1])
    actuators: Annotated[list[Literal["compensated", "ideal"]], Field(min_length=1), AfterValidator(unique_values)] = \
        Field(default_factory=lambda: ["compensated"])
    prewarp_x_H: Annotated[float, Field(ge=0)] = Field(
        0.4, description="Head position [m] at which the first bending frequency (the prewarping frequency) is taken.")
    profile: ProfileSpec = Field(default_factory=lambda: NamedProfile(distance_mm=500, type="smooth"))
    head: Literal["0.2", "0.4", "0.6", "moving"] | float = "moving"
    head_profile: ExplicitProfile | None = None
    head_start: float = 0.2
    horizon: Annotated[float, Field(gt=0), within(0, L.HORIZON_MAX, "simulated time", " s")] = 1.5
    stability_points: Annotated[int, within(1, L.STABILITY_POINTS_MAX, "frozen head positions of the "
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
