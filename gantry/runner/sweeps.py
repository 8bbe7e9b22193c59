"""Parameter sweeps through the executor interface (local processes or Dask).

A sweep varies one dotted parameter path of the experiment (or several
together), and for every value runs the derived experiment's designs and,
when settling outputs are asked for, its scenarios. Each value is one work
item, so ``--jobs N`` or ``--executor dask`` spread a sweep over processes or
machines (inside a work item, the designs and scenarios run in that worker).
Results go to ``results/<experiment>/sweeps/<sweep name>.json``. The derived
experiments are those of :mod:`gantry.io.sweep_values`.

With an ensemble (``simulation.ensemble``) each value's scenarios are run as ensembles too, and a row keeps,
per scenario, every member's settling times (``<scenario>.members``: joint, tip, head_y in ms, None = not
settled): Table 5.3 shows them as distributions.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any

from gantry.io.experiment import Experiment
from gantry.io.experiment_studies import SweepSpec
from gantry.io.results import inside, write_json
from gantry.io.sweep_values import derived_experiments
from gantry.runner.options import RunOptions
from gantry.runner.progress import map_items


#: The settling signals a sweep row keeps of each ensemble member.
MEMBER_SIGNALS = ("joint", "tip", "head_y")


def _sweep_item(item: tuple[Any, Experiment, SweepSpec, RunOptions]) -> dict[str, Any]:
    from gantry.runner.designs import run_designs
    from gantry.runner.scenarios import run_scenarios

    from gantry.errors import InfeasibleError, SolverError, VerificationError

    value, exp, sweep, opts = item
    row: dict[str, Any] = {"value": value}
    try:
        designs = run_designs(exp, opts)
    except (VerificationError, InfeasibleError, SolverError) as exc:
        row["error"] = f"design failed: {exc}"
        return row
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
            if s.get("ensemble"):
                row[f"{s['id']}.members"] = [{k: r.get(f"{k}_ms") for k in MEMBER_SIGNALS}
                                             for r in s["ensemble"]["runs"]]
    return row


def run_sweeps(exp: Experiment, opts: RunOptions) -> dict[str, list[dict[str, Any]]]:
    """Run every sweep of ``exp``; return {sweep name: rows}."""
    results: dict[str, list[dict[str, Any]]] = {}
    for sweep in exp.sweeps:
        inner = replace(opts, jobs=1, progress=None, executor="local", scheduler=None)
        items = [(v, e, sweep, inner) for v, e in derived_experiments(exp, sweep)]
        rows = map_items(opts, _sweep_item, items, f"sweep {sweep.name}")
        write_json(inside(opts.out_dir(exp.name) / "sweeps", f"{sweep.name}.json"),
                   {"sweep": sweep.model_dump(mode="json"), "rows": rows})
        results[sweep.name] = rows
    return results
