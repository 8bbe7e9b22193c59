"""Experiment files: a validated schema (pydantic) for YAML experiments.

An experiment names the model (Table 2.1 defaults, overridable), the
controller designs (LTI, GS1-GS3 with weights, grids, rate bounds,
discretization), the motion scenarios (beam and head profiles, head cases),
the simulation settings, the tables and figures to produce, parameter sweeps,
and the regression-check tolerances.

Unknown keys are errors. Every error names the file, the line, the field and
what is allowed, e.g.::

    experiments/lti.yaml:12: controllers.0.weights.omega: Input should be greater than 0 (got -400)
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path
from typing import Annotated, Any, Literal, Union

from pydantic import (BaseModel, ConfigDict, Discriminator, Field, Tag, ValidationError, field_validator,
                      model_validator)

from gantry.errors import ConfigError
from gantry.io.yaml_lines import line_of, load_yaml_with_lines

PositiveFloat = Annotated[float, Field(gt=0)]
NonNegFloat = Annotated[float, Field(ge=0)]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True)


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
    W_z1_mix: tuple[float, float] | None = None


class SynthesisSpec(_Strict):
    variable_bound: PositiveFloat | None = Field(
        None, description="Feasibility radius on the LMI variables, in the design's coordinates "
                          "(docs/lti_design.md, docs/gs_design.md); null = the design's documented default.")
    backoff: NonNegFloat | None = Field(None, description="Back-off solve at (1 + backoff) * gamma_opt; null = default.")


class DiscretizationSpec(_Strict):
    T: PositiveFloat = 1e-4
    method: Literal["zoh", "tustin"] = "zoh"


class GridSpec(_Strict):
    start: float
    stop: float
    q: Annotated[int, Field(ge=2)]

    @model_validator(mode="after")
    def _order(self) -> "GridSpec":
        if not self.stop > self.start:
            raise ValueError(f"stop ({self.stop}) must be > start ({self.start})")
        return self


class DesignSpec(_Strict):
    """One controller design."""

    id: str = Field(..., min_length=1, pattern=r"^[A-Za-z0-9_.-]+$")
    type: Literal["LTI", "GS1", "GS2", "GS3"]
    weights: Weights = Weights()
    x_H: Annotated[float, Field(ge=0)] = Field(0.5, description="LTI design head position [m].")
    design_grid: list[float] | None = Field(None, description="GS design grid (4.30) [m].")
    rate_bounds: tuple[float, float] = (-3.5, 3.5)
    verify_step: PositiveFloat = 0.001
    controller_grid: GridSpec = GridSpec(start=0.2, stop=0.6, q=41)
    synthesis: SynthesisSpec = SynthesisSpec()
    discretization: DiscretizationSpec = DiscretizationSpec()
    parameter_dependence: Literal["XY", "X_const", "Y_const"] = "XY"
    reading: str = Field("literal", description="Reading of the lost synthesis diagram (Figure 4.1/4.7/4.8), "
                                                "a key of gantry.designs.figure_4_1.READINGS (docs/lti_design.md).")

    @field_validator("reading")
    @classmethod
    def _reading(cls, v: str) -> str:
        from gantry.designs.figure_4_1 import READINGS

        if v not in READINGS:
            raise ValueError(f"unknown reading {v!r}; allowed: {sorted(READINGS)}")
        return v

    @model_validator(mode="after")
    def _rates(self) -> "DesignSpec":
        lo, hi = self.rate_bounds
        if not hi > lo:
            raise ValueError(f"rate_bounds must be [low, high] with high > low; got {list(self.rate_bounds)}")
        return self


# --------------------------------------------------------------------------- scenarios
class ExplicitProfile(_Strict):
    """A jerk-limited profile given by its parameters (Figure 3.2)."""

    distance: float = Field(..., description="Move length [m]; sign = direction; != 0.")
    v_max: PositiveFloat
    a_max: PositiveFloat
    t_r: PositiveFloat

    @field_validator("distance")
    @classmethod
    def _nonzero(cls, v: float) -> float:
        if v == 0:
            raise ValueError("distance must be != 0")
        return v


class NamedProfile(_Strict):
    """A Table 3.1 profile by distance and type."""

    distance_mm: Literal[10, 25, 50, 100, 250, 500]
    type: Literal["smooth", "bang-bang"]


class OptimalProfile(_Strict):
    """The time-optimal jerk-limited profile for the experiment's beam (Section 5.1, Table 5.1)."""

    optimal_distance: float = Field(0.5, description="Move length [m].")
    t_r: PositiveFloat = 0.01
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


class ScenarioSpec(_Strict):
    """A set of simulated scenarios: every beam profile x every head case x every controller."""

    controllers: list[str] | Literal["all"] = "all"
    profiles: list[ProfileSpec] = Field(
        default_factory=lambda: [NamedProfile(distance_mm=500, type="smooth")])
    heads: list[Literal["0.2", "0.4", "0.6", "moving"] | float] = Field(default_factory=lambda: ["moving"])
    head_profile: ExplicitProfile | None = Field(
        None, description="Head x-axis profile for 'moving'; default: Section 3.6 for 0.5 m, else the beam distance.")
    head_start: float = 0.2
    horizon: PositiveFloat = Field(0.8, description="Simulated time after the start of the motion [s].")
    table: Literal["4.1", "4.2", "4.3", "4.4", "5.3"] | None = None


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
    log_rate_hz: PositiveFloat = 1000.0
    mcap: bool = True


class SweepSpec(_Strict):
    """A parameter sweep: dotted parameter path(s), their values, the outputs to collect.

    With several parameters, each value is a list with one entry per parameter
    (they vary together, e.g. the beam study's (beam_mass_pct, I_z_pct) pairs).
    """

    name: str = Field(..., pattern=r"^[A-Za-z0-9_.-]+$")
    parameter: str | list[str] = Field(..., description="Dotted path(s) into the experiment, e.g. 'designs.0.weights.W_z3' or 'model.beam.beam_mass_pct'.")
    values: list[Any] = Field(..., min_length=1)
    outputs: list[Literal["gamma", "verified_norm", "settling", "joint_ms", "tip_ms", "head_y_ms"]] = Field(
        default_factory=lambda: ["gamma"])
    designs: list[str] | None = Field(None, description="Design ids the sweep re-runs (default: all).")
    scenario_tables: list[str] | None = Field(
        None, description="Only the scenario specs with these 'table' values are re-run (default: all).")

    @model_validator(mode="after")
    def _shape(self) -> "SweepSpec":
        if isinstance(self.parameter, list):
            for i, v in enumerate(self.values):
                if not isinstance(v, list) or len(v) != len(self.parameter):
                    raise ValueError(f"values[{i}] must be a list of {len(self.parameter)} entries "
                                     f"(one per parameter {self.parameter}); got {v!r}")
        return self


class CheckSpec(_Strict):
    settling_tol_ms: PositiveFloat = 1.0
    gamma_rtol: PositiveFloat = 0.01
    baseline: str | None = Field(None, description="Baseline file (default results/baseline/<name>.json).")


TableId = Literal["2.2", "3.1", "5.1", "5.2", "A.1", "eig", "4.1", "4.2", "4.3", "4.4", "5.3", "gamma", "head"]


class Experiment(_Strict):
    """A gantry experiment file."""

    name: str = Field(..., pattern=r"^[A-Za-z0-9_.-]+$")
    description: str = ""
    model: ModelSpec = ModelSpec()
    designs: list[DesignSpec] = Field(default_factory=list)
    scenarios: list[ScenarioSpec] = Field(default_factory=list)
    simulation: SimulationSpec = SimulationSpec()
    tables: list[TableId] = Field(default_factory=list)
    figures: list[str] = Field(default_factory=list)
    sweeps: list[SweepSpec] = Field(default_factory=list)
    check: CheckSpec = CheckSpec()
    include: list[str] = Field(default_factory=list, description="Other experiment files (relative paths) whose designs are merged in.")

    @model_validator(mode="after")
    def _references(self) -> "Experiment":
        ids = [d.id for d in self.designs]
        if len(set(ids)) != len(ids):
            raise ValueError(f"design ids must be unique; got {ids}")
        for i, sc in enumerate(self.scenarios):
            if self.include:
                break  # checked again after the includes are merged
            if sc.controllers != "all":
                unknown = [c for c in sc.controllers if c not in ids]
                if unknown:
                    raise ValueError(f"scenarios.{i}.controllers: unknown design ids {unknown}; defined: {ids}")
        return self

    def content_hash(self, *parts: Any) -> str:
        """A stable hash of ``parts`` (JSON-serializable) for caching."""
        blob = json.dumps(parts, sort_keys=True, default=str).encode()
        return hashlib.sha256(blob).hexdigest()[:16]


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


def _format_errors(path: Path, exc: ValidationError, lines: dict, data: Any) -> str:
    msgs = []
    for err in exc.errors():
        loc = tuple(err.get("loc", ()))
        data_loc = _data_path(data, loc)
        line = line_of(lines, data_loc)
        where = f"{path}:{line}" if line else f"{path}"
        field = ".".join(str(p) for p in data_loc) or "(top level)"
        msg = err.get("msg", "invalid")
        if err.get("type") == "extra_forbidden":
            msg = "unknown key (not allowed here)"
        got = err.get("input")
        got_s = "" if err.get("type") in ("missing", "extra_forbidden") or isinstance(got, (dict, list)) else f" (got {got!r})"
        msgs.append(f"{where}: {field}: {msg}{got_s}")
    # de-duplicate, keep order
    seen: set[str] = set()
    out = [m for m in msgs if not (m in seen or seen.add(m))]
    return "\n".join(out)


def load_experiment(path: str | Path) -> Experiment:
    """Load and validate an experiment file (YAML). Includes are merged.

    Raises
    ------
    ConfigError
        With a message naming the file, the line, the field and what is allowed.
    """
    path = Path(path)
    data, lines = load_yaml_with_lines(path)
    if not isinstance(data, dict):
        raise ConfigError(f"{path}: an experiment file must be a YAML mapping (got {type(data).__name__}).")
    try:
        exp = Experiment.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(_format_errors(path, exc, lines, data)) from None
    if exp.include:
        exp = _merge_includes(path, exp)
    return exp


def _merge_includes(path: Path, exp: Experiment) -> Experiment:
    """Merge the designs of the included experiment files (by id; a clash with different settings is an error)."""
    designs = list(exp.designs)
    for inc in exp.include:
        sub = load_experiment((path.parent / inc).resolve())
        known = {d.id: d for d in designs}
        for d in sub.designs:
            if d.id in known and known[d.id] != d:
                raise ConfigError(f"{path}: include {inc}: design id {d.id!r} defined twice with different settings.")
            if d.id not in known:
                designs.append(d)
    merged = exp.model_copy(update={"designs": designs, "include": []})
    try:
        return Experiment.model_validate(merged.model_dump())
    except ValidationError as exc:
        raise ConfigError(f"{path}: after merging includes: {exc}") from None


def resolved_dict(exp: Experiment) -> dict[str, Any]:
    """The fully resolved experiment as plain data (recorded with every result)."""
    return json.loads(exp.model_dump_json())
