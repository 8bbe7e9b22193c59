"""The number a tuning trial is judged by (docs/tuning.md, "Objective").

A trial designs one controller and simulates the objective's runs (every
profile x head case of ``tune.scenarios``). Each run gets a value in ms:

* settled in every measure (joint, and tip with the steady offset removed,
  as the thesis's tables): the largest of those settling times;
* not settled in some measure: ``unsettled_penalty_ms`` plus 1 ms per um of
  the run's final joint error (the mean distance to the target over the last
  50 ms), at most ``unsettled_penalty_ms`` more, so that the sampler can still
  rank two trials that both leave the joint stuck by friction (the failure of
  the thesis-weight GS designs in this simulator, docs/gs_design.md
  "Settling") while a diverging loop does not dwarf every other value;

plus ``peak_error_weight`` ms per mm of the largest joint error during the
move. With ``statistic`` other than "nominal" a run's value is that quantile
(median, p75, p90; inverted CDF, the value of one member) of its values over an
ensemble of ``members`` (docs/uncertainty.md), member 0 being the nominal run.
The trial's value is the maximum (default) or the mean over its runs.
A trial whose design fails a verification check has no value: it is a failed
trial with its reason, never a result.
"""

from __future__ import annotations

from typing import Any, Mapping, Sequence

from gantry.io.tune_spec import TuneObjective

__all__ = ["run_value", "trial_value", "ensemble_value", "MEASURE_KEYS", "QUANTILES", "thesis_reference"]

#: The quantile of each ``objective.statistic`` over an ensemble.
QUANTILES = {"median": 0.5, "p75": 0.75, "p90": 0.9}

#: Settling-time key of each objective measure in :meth:`ScenarioMetrics.as_dict`.
MEASURE_KEYS = {"joint": "joint_settling_ms", "tip": "tip_offset_removed_settling_ms",
                "head_y": "head_y_offset_removed_settling_ms"}


def run_value(metrics: Mapping[str, Any], objective: TuneObjective) -> float:
    """Value of one simulated run [ms] (module docstring) from its ``ScenarioMetrics.as_dict()``."""
    times = [metrics.get(MEASURE_KEYS[m]) for m in objective.measures]
    if all(t is not None for t in times):
        value = float(max(times))
    else:
        stuck = min(abs(float(metrics.get("final_error_um") or 0.0)), objective.unsettled_penalty_ms)
        value = objective.unsettled_penalty_ms + stuck
    return value + objective.peak_error_weight * float(metrics.get("peak_error_motion_mm") or 0.0)


def ensemble_value(values: Sequence[float], objective: TuneObjective) -> float:
    """A run's value over its ensemble members' values: the ``objective.statistic`` quantile (inverted CDF)."""
    import numpy as np

    return float(np.quantile(np.asarray(values, dtype=float), QUANTILES[objective.statistic], method="inverted_cdf"))


def trial_value(values: Sequence[float], objective: TuneObjective) -> float:
    """Value of a trial from its runs' values: their maximum or mean (``objective.reduce``)."""
    if not values:
        raise ValueError("a trial needs at least one run")
    return float(max(values)) if objective.reduce == "max" else float(sum(values) / len(values))


def thesis_reference(tune: Any, design_type: str) -> float | None:
    """The objective evaluated on the thesis's measured settling times of ``design_type``, where the thesis
    has every run of the objective (Tables 4.1/4.2: the 0.5 m moves at head 0.2/0.4/0.6/moving; Tables 4.3/4.4:
    the moves of every distance with the moving head); None otherwise. Shown beside a study's objective."""
    from gantry.io.experiment_scenarios import NamedProfile
    from gantry.reference import thesis_tables

    if any(m not in ("joint", "tip") for m in tune.objective.measures):
        return None         # the thesis's tables have joint and tip times only
    ref = thesis_tables()
    values = []
    for p in tune.scenarios.profiles:
        if not isinstance(p, NamedProfile):
            return None
        for head in tune.scenarios.heads:
            if p.distance_mm == 500 and str(head) in ("0.2", "0.4", "0.6", "moving"):
                table = "table_4_1" if p.type == "smooth" else "table_4_2"
                pair = ((ref.get(table) or {}).get(design_type) or {}).get(str(head))
            elif head == "moving":
                table = "table_4_3" if p.type == "smooth" else "table_4_4"
                pair = ((ref.get(table) or {}).get(design_type) or {}).get(str(p.distance_mm))
            else:
                pair = None
            if pair is None:
                return None
            measured = {"joint": pair[0], "tip": pair[1]}
            values.append(max(float(measured[m]) for m in tune.objective.measures))
    return trial_value(values, tune.objective) if values else None
