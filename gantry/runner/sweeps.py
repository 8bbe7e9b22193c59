"""Parameter sweeps through the executor interface (local processes or Dask).

A sweep varies one dotted parameter path of the experiment (or several
together), and for every value runs the derived experiment's designs and,
when settling outputs are asked for, its scenarios. Each value is one work
item, so ``--jobs N`` or ``--executor dask`` spread a sweep over processes or
machines. Results go to ``results/<experiment>/sweeps/<sweep name>.json``.
"""

from __future__ import annotations

import copy
from dataclasses import replace
from typing import Any

from pydantic import ValidationError

from gantry.errors import ConfigError
from gantry.io.experiment import Experiment, SweepSpec, resolved_dict
from gantry.io.results import write_json
from gantry.runner.options import RunOptions
from gantry.runner.progress import map_items


def _set_path(data: dict[str, Any], dotted: str, value: Any, *, where: str) -> None:
    parts = dotted.split(".")
    cur: Any = data
    for k, part in enumerate(parts[:-1]):
        key: Any = int(part) if isinstance(cur, list) else part
        try:
            cur = cur[key]
        except (KeyError, IndexError, TypeError):
            raise ConfigError(f"{where}: parameter path '{dotted}': '{'.'.join(parts[:k + 1])}' does not exist.") from None
    last: Any = int(parts[-1]) if isinstance(cur, list) else parts[-1]
    if isinstance(cur, dict) and last not in cur:
        raise ConfigError(f"{where}: parameter path '{dotted}': '{parts[-1]}' is not a field there; "
                          f"fields: {sorted(cur)}.")
    cur[last] = value


def derived_experiments(exp: Experiment, sweep: SweepSpec) -> list[tuple[Any, Experiment]]:
    """(value, experiment) for every value of the sweep; each experiment is validated."""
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
    params = sweep.parameter if isinstance(sweep.parameter, list) else [sweep.parameter]
    out = []
    for i, value in enumerate(sweep.values):
        vals = value if isinstance(sweep.parameter, list) else [value]
        d = copy.deepcopy(base)
        for p, v in zip(params, vals):
            _set_path(d, p, v, where=f"sweeps.{sweep.name}.values.{i}")
        d["name"] = f"{exp.name}.{sweep.name}.{i}"
        try:
            out.append((value, Experiment.model_validate(d)))
        except ValidationError as exc:
            raise ConfigError(f"sweep {sweep.name}, value {value!r}: {exc}") from None
    return out


def _sweep_item(item: tuple[Any, Experiment, SweepSpec, RunOptions]) -> dict[str, Any]:
    from gantry.runner.designs import run_designs
    from gantry.runner.scenarios import run_scenarios

    value, exp, sweep, opts = item
    row: dict[str, Any] = {"value": value}
    designs = run_designs(exp, opts)
    for d in designs:
        for key in ("gamma", "verified_norm"):
            if key in sweep.outputs:
                row[f"{d['id']}.{key}"] = d.get(key)
    if any(o in sweep.outputs for o in ("settling", "joint_ms", "tip_ms", "head_y_ms")) and exp.scenarios:
        for s in run_scenarios(exp, opts):
            for part in ("joint", "tip", "head_y"):
                st = s["settling"].get(part)
                if st is not None:
                    row[f"{s['id']}.{part}_ms"] = st["time_ms"] if st["settled"] else None
    return row


def run_sweeps(exp: Experiment, opts: RunOptions) -> dict[str, list[dict[str, Any]]]:
    """Run every sweep of ``exp``; return {sweep name: rows}."""
    results: dict[str, list[dict[str, Any]]] = {}
    for sweep in exp.sweeps:
        items = [(v, e, sweep, replace(opts, jobs=1, console=None)) for v, e in derived_experiments(exp, sweep)]
        rows = map_items(opts, _sweep_item, items, f"sweep {sweep.name}")
        write_json(opts.out_dir(exp.name) / "sweeps" / f"{sweep.name}.json",
                   {"sweep": sweep.model_dump(mode="json"), "rows": rows})
        results[sweep.name] = rows
    return results
