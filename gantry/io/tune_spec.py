"""The ``tune:`` section of an experiment: the thesis's weight-tuning loop (Section 4.1.2, after (4.11)).

The thesis chose its weights "through an iterative process ... tested via
closed-loop simulations and experiments on the prototype machine". ``gantry
tune`` automates that loop against the project's simulator (docs/tuning.md):
it redesigns one design of the experiment with the weights of each trial,
runs the objective's scenarios, and lets an Optuna sampler choose the next
weights. This module is the schema; :mod:`gantry.tuning` runs it.

Example::

    tune:
      design: GS2              # the design of this experiment whose weights are tuned
      id: GS2-tuned            # id of the tuned design (trials and the YAML snippet)
      parameters:
        - {path: weights.W_d1, low: 2.0e3, high: 1.0e5, log: true}
      trials: 16
      seed: 1
"""

from __future__ import annotations

from typing import Annotated, Any, Literal, Mapping

from pydantic import AfterValidator, Field, model_validator

from gantry.io import limits as L
from gantry.io.experiment import Experiment
from gantry.io.experiment_designs import DesignSpec
from gantry.io.experiment_fields import NonNegFloat, PositiveFloat, SafeName, StrictRecord, within
from gantry.io.experiment_scenarios import ExplicitProfile, NamedProfile, ProfileSpec, ScenarioSpec

__all__ = ["weight_updates", "weight_value", "TuneParameter", "TuneObjective", "TuneScenarios", "TuneSpec", "TUNABLE_PREFIXES",
           "DEFAULT_TUNE_PROFILES", "DEFAULT_TUNE_HEADS",
           "TuningExperiment"]

#: Dotted paths of a design spec that a tuning parameter may set (numbers only).
TUNABLE_PREFIXES = ("weights.",)


def _tunable(path: str) -> str:
    parts = path.split(".")
    if not path.startswith(TUNABLE_PREFIXES) or not (len(parts) == 2 or (len(parts) == 3 and parts[2].isdigit())):
        raise ValueError(f"must be a design weight, {'/'.join(p + '<name>' for p in TUNABLE_PREFIXES)} "
                         f"(e.g. weights.W_d1), or one entry of a pair weight, weights.<name>.<index> "
                         f"(e.g. weights.W_z1_mix.0); got {path!r}")
    return path


def weight_updates(weights: Any, values: Mapping[str, float]) -> dict[str, Any]:
    """The weight fields that ``values`` (tuned path -> value) set: scalars, or entries of pair weights."""
    out: dict[str, Any] = {}
    for path, v in values.items():
        parts = path.split(".")
        if len(parts) == 2:
            out[parts[1]] = float(v)
        else:
            name, k = parts[1], int(parts[2])
            pair = list(out.get(name) or getattr(weights, name) or ())
            if k >= len(pair):
                raise ValueError(f"{path}: {name} has {len(pair)} entries")
            pair[k] = float(v)
            out[name] = tuple(pair)
    return out


def weight_value(weights: Any, path: str) -> float | None:
    """The value of a tuned path (a scalar weight or an entry of a pair) in ``weights``; None: the design
    type's default."""
    parts = path.split(".")
    v = getattr(weights, parts[1])
    if v is None:
        return None
    return float(v[int(parts[2])] if len(parts) == 3 else v)


class TuneParameter(StrictRecord):
    """One tuned weight: a dotted path into the design spec and its search range."""

    path: Annotated[str, AfterValidator(_tunable)] = Field(
        ..., description="Design field set by the trial, e.g. weights.W_d1 (the weights of gantry.designs).")
    low: PositiveFloat = Field(..., description="Lower end of the search range.")
    high: PositiveFloat = Field(..., description="Upper end of the search range (> low).")
    log: bool = Field(True, description="Sample on a log scale (weights span decades).")
    digits: Annotated[int, Field(ge=1, le=15)] = Field(
        3, description="Significant digits the suggested value is rounded to before the design (the value "
                       "designed, stored and written into the snippet is the rounded one).")

    @model_validator(mode="after")
    def _range(self) -> "TuneParameter":
        if not self.high > self.low:
            raise ValueError(f"high must be > low; got low={self.low!r}, high={self.high!r}")
        return self


#: The objective's default moves: the 0.5 m smooth and bang-bang moves of Tables 4.1/4.2.
DEFAULT_TUNE_PROFILES = (NamedProfile(distance_mm=500, type="smooth"), NamedProfile(distance_mm=500, type="bang-bang"))
#: The objective's default head cases (the moving head first: it decides pruning).
DEFAULT_TUNE_HEADS = ("moving", "0.2", "0.4", "0.6")


class TuneScenarios(StrictRecord):
    """The closed-loop simulations a trial is judged by (every profile x every head case)."""

    profiles: Annotated[list[ProfileSpec], Field(min_length=1, max_length=20)] = Field(
        default_factory=lambda: list(DEFAULT_TUNE_PROFILES),
        description="Beam moves (named Table 3.1 profiles or explicit ones); default 0.5 m smooth and bang-bang.")
    heads: Annotated[list[Literal["0.2", "0.4", "0.6", "moving"] | float], Field(min_length=1, max_length=20)] = Field(
        default_factory=lambda: list(DEFAULT_TUNE_HEADS), description="Head cases; the first case of the first "
                                                                      "profile is simulated first (pruning).")
    head_profile: ExplicitProfile | None = Field(
        None, description="Head x-axis profile for 'moving' (as a scenario's); default: Section 3.6 for 0.5 m.")
    head_start: float = 0.2
    horizon: Annotated[float, Field(gt=0), within(0, L.HORIZON_MAX, "simulated time", " s")] = 1.5


class TuneObjective(StrictRecord):
    """What a trial's number is (docs/tuning.md, "Objective")."""

    measures: Annotated[list[Literal["joint", "tip", "head_y"]], Field(min_length=1)] = Field(
        default_factory=lambda: ["joint", "tip"],
        description="Settling times taken into the objective (tip: offset removed, as the thesis's tables; "
                    "head_y: the head's y position, Figure 5.2).")
    reduce: Literal["max", "mean"] = Field("max", description="Worst (max) or mean settling time over the runs.")
    unsettled_penalty_ms: PositiveFloat = Field(
        3000.0, description="Value of a run that does not settle within the horizon, plus 1 ms per um of its "
                            "final joint error, at most as much again (so that the sampler can still tell two "
                            "unsettled trials apart, and a diverging loop does not dwarf the rest) [ms].")
    peak_error_weight: NonNegFloat = Field(
        0.0, description="ms added per mm of the largest |e_J| during the move (0 = settling time only).")
    prune_first: bool = Field(True, description="Stop a trial whose first run does not settle (Optuna: pruned).")
    statistic: Literal["nominal", "median", "p75", "p90"] = Field(
        "nominal", description="A run's value: its nominal run's, or that quantile of its values over an ensemble "
                               "of `members` (bounds and seed of the experiment's simulation.ensemble, else the "
                               "defaults and seed 0; docs/uncertainty.md), so that one stick does not win or lose "
                               "a trial.")
    members: Annotated[int, Field(ge=2), within(2, L.ENSEMBLE_MEMBERS_MAX, "each member is one more run of every "
                                                                        "objective scenario per trial")] = 16


class TuneSpec(StrictRecord):
    """The ``tune:`` section (module docstring)."""

    design: SafeName = Field(..., description="Id of the design of this experiment whose weights are tuned.")
    id: SafeName | None = Field(None, description="Id of the tuned design; default <design>-tuned.")
    parameters: Annotated[list[TuneParameter], Field(min_length=1, max_length=8)]
    scenarios: TuneScenarios = TuneScenarios()
    objective: TuneObjective = TuneObjective()
    start: Annotated[list[dict[str, float]], Field(max_length=20)] = Field(
        default_factory=list, description="Weights evaluated first, before the sampler's own (path -> value, "
                                          "every tuned path, inside its range), e.g. the thesis's weights.")
    trials: Annotated[int, Field(ge=1), within(1, L.TUNE_TRIALS_MAX, "trials of one study (each is a "
                                                                       "design and its simulations)")] = 20
    startup_trials: Annotated[int, Field(ge=1, le=100)] = Field(
        6, description="Random trials before the TPE sampler models the objective.")
    seed: Annotated[int, Field(ge=0)] = 0
    sampler: Literal["tpe", "random"] = "tpe"
    per: SafeName | None = Field(
        None, description="Name of a sweep of this experiment: one study per sweep value, each with the same "
                          "budget and seed, on that value's derived experiment (Section 5.3: GS2 tuned per "
                          "beam); the trials of all studies run through the executor together.")

    @model_validator(mode="after")
    def _unique(self) -> "TuneSpec":
        paths = [p.path for p in self.parameters]
        if len(set(paths)) != len(paths):
            raise ValueError(f"parameters: each path at most once; got {paths}")
        by_path = {p.path: p for p in self.parameters}
        for i, point in enumerate(self.start):
            if set(point) != set(by_path):
                raise ValueError(f"start.{i}: give a value for every tuned path {sorted(by_path)}; got {sorted(point)}")
            for path, v in point.items():
                p = by_path[path]
                if not p.low <= v <= p.high:
                    raise ValueError(f"start.{i}: {path} = {v!r} lies outside its range [{p.low:g}, {p.high:g}]")
        if len(self.start) > self.trials:
            raise ValueError(f"start: {len(self.start)} points but only {self.trials} trials")
        return self

    @property
    def tuned_id(self) -> str:
        """Id of the tuned design."""
        return self.id or f"{self.design}-tuned"

    def tuned_design(self, base: DesignSpec, values: Mapping[str, float]) -> DesignSpec:
        """The tuned design: ``base`` with ``values`` (path -> value) set, id :attr:`tuned_id`, not optional."""
        weights = base.weights.model_copy(update=weight_updates(base.weights, values))
        return base.model_copy(update={"id": self.tuned_id, "optional": False, "weights": weights})

    def objective_scenario(self) -> ScenarioSpec:
        """The objective's runs as a scenario spec of the tuned design."""
        data = self.scenarios.model_dump(mode="json", exclude_none=True)
        return ScenarioSpec.model_validate({**data, "controllers": [self.tuned_id]})


class TuningExperiment(Experiment):
    """An experiment file with an optional ``tune:`` section (what :func:`load_experiment` returns).

    The section is a subclass field, so that the base schema (:mod:`gantry.io.experiment`) does not
    depend on tuning; a ``tune:`` section of an included file is not used (only the top file's).
    """

    tune: TuneSpec | None = Field(None, description="The weight-tuning study of `gantry tune` (docs/tuning.md).")
