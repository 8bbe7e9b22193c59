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

The parts of the schema: :mod:`~gantry.io.experiment_fields` (field types),
:mod:`~gantry.io.experiment_designs` (designs), :mod:`~gantry.io.experiment_scenarios`
(profiles, scenarios, simulation), :mod:`~gantry.io.experiment_studies` (sweeps,
sampling study); this module holds the model overrides, the regression check,
the experiment record and the error formatting.
"""

from __future__ import annotations

import functools
import json
from typing import Annotated, Any, Literal

from pydantic import Field, ValidationError, ValidationInfo, field_validator

from gantry.io import limits as L
from gantry.io.experiment_designs import DesignSpec
from gantry.io.experiment_fields import RESERVED_NAMES, NonNegFloat, PositiveFloat, StrictRecord, safe_name_error
from gantry.io.experiment_scenarios import ScenarioSpec, SimulationSpec
from gantry.io.experiment_studies import SamplingSpec, SweepSpec

__all__ = ["Experiment", "ModelSpec", "CheckSpec", "TableId", "FigureId", "validation_problems", "resolved_dict"]


class BeamOverrides(StrictRecord):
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


class HeadOverrides(StrictRecord):
    M_H: NonNegFloat | None = None
    z_H: float | None = None
    x_H_min: NonNegFloat | None = None
    x_H_max: PositiveFloat | None = None


class TransmissionOverrides(StrictRecord):
    r_1: PositiveFloat | None = None
    J_1: PositiveFloat | None = None
    k: PositiveFloat | None = None
    torque_constant: PositiveFloat | None = None
    F_max: PositiveFloat | None = None


class FrictionOverrides(StrictRecord):
    F_v: NonNegFloat | None = None
    F_c: NonNegFloat | None = None
    sat_slope: PositiveFloat | None = None


class InnerLoopOverrides(StrictRecord):
    omega_t: PositiveFloat | None = None
    zeta_t: PositiveFloat | None = None
    alpha_t: PositiveFloat | None = None


class ModelSpec(StrictRecord):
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


class CheckSpec(StrictRecord):
    settling_tol_ms: PositiveFloat = 1.0
    gamma_rtol: PositiveFloat = 0.01
    final_error_tol_um: PositiveFloat = Field(
        1.0, description="Tolerance on a scenario's final joint error (where the baseline has one) [um].")
    baseline: str | None = Field(None, description="Baseline file (default results/baseline/<name>.json); a "
                                                     "relative path without '..', from the working directory.")

    @field_validator("baseline")
    @classmethod
    def _inside_project(cls, v: str | None) -> str | None:
        """A baseline named by the experiment stays in the project: relative, no '..' (issue 25: ``../../../../etc/
        passwd`` was read and compared); ``gantry check --baseline PATH`` names any other file."""
        from pathlib import PurePath

        if v is None:
            return v
        p = PurePath(v)
        if not v.strip() or "\0" in v or p.is_absolute() or ".." in p.parts:
            raise ValueError(f"must be a relative path inside the project, without '..' (for another file use "
                             f"gantry check --baseline); got {v!r}")
        return v


TableId = Literal["2.2", "3.1", "5.1", "5.2", "A.1", "eig", "4.1", "4.2", "4.3", "4.4", "5.3", "gamma", "head",
                  "gs_claims", "sampling", "sampling_summary", "sampling_limit", "sampling_designs", "section_4_3",
                  "gs_vs_lti", "tuned_weights", "sweeps", "ensemble_sensitivity"]
#: Figure names (gantry.reports.figures.make_figure; "settling_0_5m" and "settling_distance" are the
#: long names of "4.19" and "4.20").
FigureId = Literal["4.19", "settling_0_5m", "4.20", "settling_distance", "5.2", "sensitivity", "sampling",
                   "responses", "ensembles", "tornado"]


class Experiment(StrictRecord):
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


@functools.lru_cache(maxsize=1)
def _schema() -> dict[str, Any]:
    return Experiment.model_json_schema()


def allowed_keys(path: tuple[Any, ...]) -> list[str]:
    """The keys the schema allows in the mapping at ``path`` of an experiment (union members merged)."""
    schema = _schema()
    defs = schema.get("$defs", {})

    def expand(nodes: list[dict[str, Any]]) -> list[dict[str, Any]]:
        out: list[dict[str, Any]] = []
        todo = list(nodes)
        while todo:
            node = todo.pop()
            if "$ref" in node:
                todo.append(defs.get(node["$ref"].rsplit("/", 1)[-1], {}))
            for key in ("anyOf", "oneOf", "allOf"):
                todo += node.get(key, [])
            out.append(node)
        return out

    nodes = [schema]
    for part in path:
        nxt: list[dict[str, Any]] = []
        for node in expand(nodes):
            if isinstance(part, int):
                nxt += [node["items"]] if isinstance(node.get("items"), dict) else node.get("prefixItems", [])
            elif part in node.get("properties", {}):
                nxt.append(node["properties"][part])
            elif isinstance(node.get("additionalProperties"), dict):
                nxt.append(node["additionalProperties"])
        nodes = nxt
    return sorted({k for node in expand(nodes) for k in node.get("properties", {})})


def unknown_key_message(path: tuple[Any, ...]) -> str:
    """"unknown key", the nearest allowed key if one is close, and the allowed keys there."""
    import difflib

    key = str(path[-1]) if path else ""
    allowed = allowed_keys(path[:-1])
    if not allowed:
        return "unknown key (not allowed here)"
    look_alike = str.maketrans("lio", "110")      # W_dl for W_d1: letters that read as digits first
    near = [a for a in allowed if a.lower().translate(look_alike) == key.lower().translate(look_alike)] or \
        difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
    hint = f"did you mean {near[0]!r}? " if near else ""
    return f"unknown key; {hint}allowed here: {', '.join(allowed)}"


def validation_problems(exc: ValidationError, data: Any) -> list[tuple[tuple[Any, ...], str]]:
    """(field path in ``data``, message) for every pydantic error, without type tags, with the value received."""
    out = []
    for err in exc.errors():
        msg = err.get("msg", "invalid")
        kind = err.get("type")
        if kind == "extra_forbidden":
            msg = unknown_key_message(_data_path(data, tuple(err.get("loc", ()))))
        elif kind == "value_error":
            msg = msg.removeprefix("Value error, ")
        got = err.get("input")
        quiet = kind in ("missing", "extra_forbidden", "value_error") or isinstance(got, (dict, list))
        out.append((_data_path(data, tuple(err.get("loc", ()))), msg + ("" if quiet else f" (got {_short(got)})")))
    return out


def resolved_dict(exp: Experiment) -> dict[str, Any]:
    """The fully resolved experiment as plain data (recorded with every result)."""
    return json.loads(exp.model_dump_json())
