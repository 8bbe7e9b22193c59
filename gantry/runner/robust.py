"""``gantry robustness``: structured-singular-value margins of the experiment's controllers.

For every stored design of the experiment (designed first if needed), the
real-parameter margins (belt stiffness k, viscous friction F_v, head mass
M_H) by mu and by a direct eigenvalue sweep, the head-position and
unmodeled-mode covers, and the quantity-of-uncertainty bisection on k
(:func:`gantry.robustness.gantry_uncertainty.gantry_robustness`). Written to
``results/<experiment>/robustness.json`` and ``robustness.csv``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from gantry.io.controller_store import load_design
from gantry.io.experiment import Experiment
from gantry.io.experiment_loader import load_experiment
from gantry.io.results import write_csv, write_json, writes_confined_to
from gantry.provenance import provenance
from gantry.reports.writer import TableSpec
from gantry.runner.options import RunOptions
from gantry.runner.preparation import prepare


def run_robustness(path: Path, opts: RunOptions) -> dict[str, Any]:
    """Run the robustness analysis for every design of the experiment at ``path``."""

    exp = load_experiment(path, opts.overrides)
    prepare(exp, opts)
    with writes_confined_to(opts.results_root):
        return _robustness(path, exp, opts)


def _robustness(path: Path, exp: Experiment, opts: RunOptions) -> dict[str, Any]:
    from gantry.robustness.gantry_uncertainty import gantry_robustness, stored_controller
    from gantry.runner.designs import design_dirs, run_designs

    params = exp.model.parameters()
    run_designs(exp, opts)
    dirs = design_dirs(exp, opts, params)
    from gantry.errors import GantryError

    results, failed = [], []
    rows: list[dict[str, Any]] = []
    for d in exp.designs:
        stored = load_design(dirs[d.id])
        if stored.kind == "LTI-discrete":
            # the margins are computed for continuous loops; a discrete-time design has no continuous controller
            note = "synthesized in discrete time: the continuous-time mu analysis does not apply"
            failed.append({"controller": d.id, "error": note})
            rows.append({"controller": d.id, "uncertainty": "—", "mu": "—", "exact": "—", "conservatism": None,
                         "note": note})
            continue
        ctrl = stored_controller(stored)
        try:
            res = gantry_robustness({d.id: ctrl}, params=params)
        except GantryError as exc:
            # e.g. a controller whose nominal loop with the 12th-order beam is unstable: no margin exists
            failed.append({"controller": d.id, "error": str(exc)})
            rows.append({"controller": d.id, "uncertainty": "nominal loop (N = 5 beam)", "mu": "—",
                         "exact": "unstable", "conservatism": None, "note": str(exc)})
            continue
        results += res
        rows += [r for x in res for r in x.table_rows()]
    out = opts.out_dir(exp.name)
    write_json(out / "robustness.json", {"controllers": [r.to_record() for r in results], "failed": failed,
                                          "provenance": provenance(experiment=str(path))})
    write_csv(out / "robustness.csv", rows)
    return {"stage": "robustness", "experiment": exp.name, "out_dir": str(out),
            "lines": [line for res in results for line in res.summary_lines()],
            "_tables": [TableSpec("robustness", "Robustness margins: mu bound vs exact real-parameter sweep", rows,
                                  ["controller", "uncertainty", "mu", "exact", "conservatism"])]}
