"""The motion part of the experiment schema: beam profiles, head cases, scenarios, simulation settings.

A profile is named (Table 3.1), explicit (Figure 3.2) or time-optimal
(Section 5.1); a scenario spec simulates every profile x head case x
controller.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Union

from pydantic import AfterValidator, Discriminator, Field, Tag, field_validator

from gantry.io import limits as L
from gantry.io.experiment_fields import PositiveFloat, SafeName, StrictRecord, move_length, within
from gantry.params import MODEL_TERM_BOUNDS

__all__ = ["ExplicitProfile", "NamedProfile", "OptimalProfile", "ProfileSpec", "ScenarioTable", "ScenarioSpec",
           "EnsembleSpec", "SimulationSpec"]


class ExplicitProfile(StrictRecord):
    """A jerk-limited profile given by its parameters (Figure 3.2)."""

    distance: float = Field(..., description="Move length [m]; sign = direction; != 0.")
    v_max: Annotated[float, Field(gt=0), within(0, L.PROFILE_V_MAX, "velocity limit", " m/s")]
    a_max: Annotated[float, Field(gt=0), within(0, L.PROFILE_A_MAX, "acceleration limit", " m/s^2")]
    t_r: Annotated[float, within(L.T_R_MIN, L.T_R_MAX, "acceleration rise time; bang-bang profiles use 1e-7",
                                  " s")]

    @field_validator("distance")
    @classmethod
    def _nonzero(cls, v: float) -> float:
        return move_length(v)


class NamedProfile(StrictRecord):
    """A Table 3.1 profile by distance and type."""

    distance_mm: Literal[10, 25, 50, 100, 250, 500]
    type: Literal["smooth", "bang-bang"]


class OptimalProfile(StrictRecord):
    """The time-optimal jerk-limited profile for the experiment's beam (Section 5.1, Table 5.1)."""

    optimal_distance: Annotated[float, AfterValidator(move_length)] = Field(0.5, description="Move length [m].")
    t_r: Annotated[float, within(L.T_R_MIN, L.T_R_MAX, "acceleration rise time", " s")] = 0.01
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


class ScenarioSpec(StrictRecord):
    """A set of simulated scenarios: every beam profile x every head case x every controller."""

    controllers: Annotated[list[SafeName], Field(min_length=1)] | Literal["all"] = "all"
    profiles: Annotated[list[ProfileSpec], Field(min_length=1, max_length=100)] = Field(
        default_factory=lambda: [NamedProfile(distance_mm=500, type="smooth")])
    heads: Annotated[list[Literal["0.2", "0.4", "0.6", "moving"] | float], Field(min_length=1, max_length=100)] = \
        Field(default_factory=lambda: ["moving"])
    head_profile: ExplicitProfile | None = Field(
        None, description="Head x-axis profile for 'moving'; default: Section 3.6 for 0.5 m, else the beam distance.")
    head_start: float = 0.2
    horizon: Annotated[float, Field(gt=0), within(0, L.HORIZON_MAX, "simulated samples at 10 kHz are kept in "
                                                                     "memory; the thesis uses 1.5 s", " s")] = \
        Field(0.8, description="Simulated time after the start of the motion [s].")
    table: ScenarioTable | None = None


class EnsembleSpec(StrictRecord):
    """Every scenario run as an ensemble over the model's uncertainty (gantry.simulation.ensemble; docs/uncertainty.md).

    ``parameters`` maps uncertain parameters to ``[low, high]`` bounds: factors of the nominal value, except
    ``friction_joint_fraction`` (the share itself). Omitted: the documented defaults of every parameter; ``{}``:
    the nuisance only. Member 0 is the nominal run.
    """

    members: Annotated[int, Field(ge=1), within(1, L.ENSEMBLE_MEMBERS_MAX, "each member is one more run of every "
                                                                          "scenario")] = 32
    seed: Annotated[int, Field(ge=0, le=2**63 - 1)] = 0
    parameters: dict[str, Annotated[list[float], Field(min_length=2, max_length=2)]] | None = Field(
        None, description="Bounds per uncertain parameter; null: every parameter with its default bounds.")
    nuisance: bool = Field(True, description="Also vary the rest position within one encoder count and the motion "
                                             "start within one sample.")

    @field_validator("parameters")
    @classmethod
    def _known(cls, v: dict[str, list[float]] | None) -> dict[str, list[float]] | None:
        from gantry.params import GantryParameters
        from gantry.simulation.ensemble import check_bounds

        if v is not None:
            check_bounds({k: (b[0], b[1]) for k, b in v.items()}, GantryParameters())
        return v

    def bounds(self) -> dict[str, tuple[float, float]]:
        """The bounds of every varied parameter (defaults filled in when ``parameters`` is null)."""
        from gantry.simulation.ensemble import UNCERTAIN_PARAMETERS

        if self.parameters is None:
            return {k: p.bounds for k, p in UNCERTAIN_PARAMETERS.items()}
        return {k: (float(b[0]), float(b[1])) for k, b in self.parameters.items()}


def _term_bounds(name: str, unit: float) -> tuple[float, float]:
    """The bounds of a model term (:data:`gantry.params.MODEL_TERM_BOUNDS`, SI) in the field's unit."""
    lo, hi = MODEL_TERM_BOUNDS[name]
    return lo * unit, hi * unit


class ModelTermsSpec(StrictRecord):
    """Optional prototype effects the thesis's model leaves out (docs/uncertainty.md, "The thesis's LTI
    degradation"; :class:`gantry.simulation.scenario.ModelTerms`). All 0 (default): the thesis's model."""

    current_loop_tau_ms: Annotated[float, within(*_term_bounds("current_loop_tau", 1e3), "time constant of the "
                                                  "current loop as a first-order lag", " ms")] = 0.0
    belt_stiffness_change: Annotated[float, within(*_term_bounds("belt_stiffness_change", 1.0), "relative change "
                                                   "of the belt stiffness over the 0.5 m stroke")] = 0.0
    joint_clearance_um: Annotated[float, within(*_term_bounds("joint_clearance", 1e6), "clearance in the belt and "
                                                "joint coupling", " um")] = 0.0


class SimulationSpec(StrictRecord):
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
    log_rate_hz: Annotated[float, within(L.LOG_RATE_MIN, L.LOG_RATE_MAX, "at most the 10 kHz control rate",
                                          " Hz")] = 1000.0
    mcap: bool = True
    ensemble: EnsembleSpec | None = Field(None, description="Run every scenario as an ensemble over the model's "
                                                            "uncertainty (docs/uncertainty.md); null: nominal only.")
    model_terms: ModelTermsSpec = Field(default_factory=ModelTermsSpec,
                                        description="Optional unmodelled prototype effects (all 0: none).")
    delay_samples: Annotated[int, within(0, L.DELAY_SAMPLES_MAX, "computation delay of the digital controller "
                                                                  "in samples")] = Field(
        0, description="0: the command computed at t_k is applied at t_k (the thesis's simulation); 1: at t_k+1.")
