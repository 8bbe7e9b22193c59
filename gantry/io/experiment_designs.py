"""The design part of the experiment schema: one controller design (LTI, GS1-GS3) and its settings.

Weights (Sections 4.1.2, 4.2.3), the synthesis options and the pole region,
the discretization (Section 4.1.2), the design and controller grids (4.23),
(4.30) and the rate bounds (4.13).
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import AfterValidator, Field, ValidationInfo, field_validator, model_validator

from gantry.errors import ParameterError
from gantry.io import limits as L
from gantry.io.experiment_fields import NonNegFloat, Pair, PositiveFloat, SafeName, StrictRecord, increasing, within

__all__ = ["Weights", "WEIGHTS_USED", "GS_READINGS", "PoleRegionSpec", "SynthesisSpec", "DiscretizationSpec",
           "GridSpec", "DesignSpec"]


class Weights(StrictRecord):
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


class PoleRegionSpec(StrictRecord):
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


class SynthesisSpec(StrictRecord):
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
        None, description="GS: backoff (default: one min-gamma solve, then certified solves at 2 %, 5 %, 12.5 % ... "
                          "above it, docs/gs_design.md) or the certified bisection of the previous engine.")
    basis: Literal["affine", "quadratic", "cubic", "constant"] | None = Field(
        None, description="GS: basis of X, Y and the hat variables; null = quadratic, cubic with design_modes > 1 "
                          "(the thesis's (4.29) is affine).")
    rebalance_iter: Annotated[int, Field(ge=0, le=10)] | None = Field(
        None, description="GS: re-solves of the first min-gamma problem in states rebalanced from its X and Y; "
                          "null = 0, 2 with design_modes > 1.")
    dhat_free: bool | None = Field(None, description="GS: D_hat free instead of D_hat = 0 (thesis); null = 0.")
    backoff: NonNegFloat | None = Field(None, description="Back-off solve at (1 + backoff) * gamma_opt; null = 0.02 (GS).")
    bisection_rtol: Annotated[float, Field(gt=0, le=1)] | None = Field(
        None, description="GS, gamma_search bisection: the bisection stops when certified / lower - 1 <= this; "
                          "null = 0.02.")
    special_cases: bool | None = Field(
        None, description="GS, gamma_search bisection: also solve the constant-X and constant-Y special cases at "
                          "the bracket's low end; null = yes.")
    region_steps: Annotated[int, Field(ge=0, le=20)] | None = Field(
        None, description="GS, gamma_search bisection: bisection solves with the pole region after its first "
                          "certified gamma; null = 2.")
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


class DiscretizationSpec(StrictRecord):
    T: Annotated[float, within(L.T_MIN, L.T_MAX, "controller sampling time", " s")] = 1e-4
    method: Literal["zoh", "tustin"] = "zoh"


class GridSpec(StrictRecord):
    start: float
    stop: float
    q: Annotated[int, Field(ge=2), within(2, L.Q_MAX, "controllers on the interpolation grid (4.23); "
                                                        "the thesis uses 41")]

    @field_validator("stop")
    @classmethod
    def _order(cls, v: float, info: ValidationInfo) -> float:
        start = info.data.get("start")
        if start is not None and not v > start:
            raise ValueError(f"must be > start ({start}); got {v}")
        return v


class DesignSpec(StrictRecord):
    """One controller design."""

    id: SafeName
    type: Literal["LTI", "GS1", "GS2", "GS3"]
    optional: bool = Field(False, description="A synthesis or check failure of this design is recorded and reported "
                                              "(design index, tables) instead of ending the run; its scenarios "
                                              "must not be simulated. Not part of the design cache key.")
    weights: Weights = Weights()
    x_H: Annotated[float, Field(ge=0)] = Field(0.5, description="LTI design head position [m].")
    design_grid: Annotated[list[float] | None, Field(min_length=2, max_length=L.DESIGN_GRID_MAX),
                           AfterValidator(increasing)] = Field(None, description="GS design grid (4.30) [m].")
    rate_bounds: Pair = (-3.5, 3.5)
    verify_step: Annotated[float, within(L.VERIFY_STEP_MIN, L.VERIFY_STEP_MAX, "verification grid step",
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
    design_modes: Annotated[int, Field(ge=1, le=L.DESIGN_MODES_MAX)] = Field(
        1, description="GS designs: flexible modes N of the design model (2.22); 1 = the thesis's (Section 3.3), "
                       "2 adds the second bending mode (the light beams of Section 5.3, docs/tuning.md).")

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
