"""``gantry tune``: the thesis's weight-tuning loop, automated (docs/tuning.md).

:func:`run_tune` runs (or resumes) the experiment's ``tune:`` study and writes its
outputs; the modules: :mod:`~gantry.runner.tuning.objective` (the number a trial is
judged by), :mod:`~gantry.runner.tuning.trial` (one trial in a worker process),
:mod:`~gantry.runner.tuning.study` (Optuna's ask/tell loop, the stored study, resuming),
:mod:`~gantry.runner.tuning.outputs` (trials table, best trial, YAML snippet, figures).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from gantry.errors import ConfigError
from gantry.io.experiment import Experiment
from gantry.runner.options import RunOptions
from gantry.runner.tuning.trial import TRIAL_STATES

__all__ = ["run_tune"]


def run_tune(exp: Experiment, opts: RunOptions, *, experiment_file: str, trials: int | None = None,
             restart: bool = False) -> dict[str, Any]:
    """Run the study of ``exp.tune`` up to its budget (or ``trials``); write and return its outputs."""
    from gantry.runner.tuning.outputs import write_outputs
    from gantry.runner.tuning.study import run_study

    tune = getattr(exp, "tune", None)
    if tune is None:
        raise ConfigError(f"{experiment_file}: the experiment has no tune: section (docs/tuning.md).")
    study, folder, counts = run_study(exp, tune, opts, trials=trials, restart=restart)
    out = write_outputs(exp, tune, study, folder, experiment_file=experiment_file)
    rows = out["counted"]
    return {"tune_folder": str(Path(folder)), "tuned_design": tune.tuned_id, "base_design": tune.design,
            "trials": counts["total"], "new_trials": counts["new"], "resumed_interrupted": counts["resumed_interrupted"],
            "states": {s: sum(r["state"] == s for r in rows) for s in TRIAL_STATES},
            "best": out["best"], "files": out["files"], "trial_rows": rows,
            "thesis_objective_ms": out["thesis_objective_ms"]}
