"""The experiments a parameter sweep derives: one per value, each validated.

A sweep varies one dotted parameter path of the experiment (or several
together). For value ``i`` the derived experiment is the resolved experiment
reduced to the sweep's designs and scenario tables, with the path(s) set to
the value and the name ``<experiment>.<sweep>.<i>``. The experiment checks
derive them all when the file loads, so a bad path or a value that makes an
invalid experiment is reported before any design runs.
"""

from __future__ import annotations

import copy
from typing import Any

from pydantic import ValidationError

from gantry.errors import ConfigError
from gantry.io.experiment import Experiment, resolved_dict
from gantry.io.experiment_studies import SweepSpec


def set_path(data: dict[str, Any], dotted: str, value: Any) -> None:
    """Set ``data[a][b]... = value`` for ``dotted = "a.b..."``; a missing field raises ConfigError."""
    parts = dotted.split(".")
    cur: Any = data
    for k, part in enumerate(parts):
        last = k == len(parts) - 1
        if isinstance(cur, list):
            if not (part.isdigit() and int(part) < len(cur)):
                raise ConfigError(f"parameter path '{dotted}': '{'.'.join(parts[:k + 1])}' does not exist "
                                  f"(a list of {len(cur)} entries there).")
            key: Any = int(part)
        elif isinstance(cur, dict):
            if part not in cur:
                what = "is not a field there" if last else "does not exist"
                raise ConfigError(f"parameter path '{dotted}': '{part}' {what}; fields: {sorted(cur)}.")
            key = part
        else:
            raise ConfigError(f"parameter path '{dotted}': '{'.'.join(parts[:k])}' is a value, not a group of "
                              "fields.")
        if last:
            cur[key] = value
        else:
            cur = cur[key]


def sweep_base(exp: Experiment, sweep: SweepSpec) -> dict[str, Any]:
    """The resolved experiment reduced to what ``sweep`` re-runs (no sweeps, sampling study, tables or figures)."""
    base = resolved_dict(exp)
    base["sweeps"] = []
    if sweep.designs is not None:
        base["designs"] = [d for d in base["designs"] if d["id"] in sweep.designs]
    if sweep.scenario_tables is not None:
        base["scenarios"] = [s for s in base["scenarios"] if s.get("table") in sweep.scenario_tables]
    keep = {d["id"] for d in base["designs"]}
    for sc in base["scenarios"]:
        if sc["controllers"] != "all":
            sc["controllers"] = [c for c in sc["controllers"] if c in keep]
    base["scenarios"] = [sc for sc in base["scenarios"] if sc["controllers"] == "all" or sc["controllers"]]
    base["tables"] = []
    base["figures"] = []
    base["sampling"] = None   # a sweep re-runs designs and scenarios, not the sampling study
    base.pop("tune", None)    # nor a tuning study (gantry.io.tune_spec.TuningExperiment)
    return base


def derived_data(base: dict[str, Any], exp_name: str, sweep: SweepSpec, i: int) -> dict[str, Any]:
    """The plain data of value ``i``'s derived experiment (path errors raise ConfigError)."""
    d = copy.deepcopy(base)
    for p, v in sweep.assignments(sweep.values[i]):
        set_path(d, p, v)
    d["name"] = f"{exp_name}.{sweep.name}.{i}"
    return d


def validate_derived(d: dict[str, Any]) -> Experiment:
    """Schema-validate a derived experiment's data (pydantic ValidationError on failure)."""
    return Experiment.model_validate(d, context={"derived": True})


def derived_experiments(exp: Experiment, sweep: SweepSpec) -> list[tuple[Any, Experiment]]:
    """(value, experiment) for every value of the sweep; each experiment is validated.

    Raises
    ------
    ConfigError
        A parameter path that does not exist, or a value that makes the experiment invalid.
    """
    base = sweep_base(exp, sweep)
    out = []
    for i, value in enumerate(sweep.values):
        try:
            d = derived_data(base, exp.name, sweep, i)
        except ConfigError as exc:
            raise ConfigError(f"sweeps.{sweep.name}: {exc}") from None
        try:
            out.append((value, validate_derived(d)))
        except ValidationError as exc:
            raise ConfigError(f"sweep {sweep.name}, value {value!r}: {exc}") from None
    return out
