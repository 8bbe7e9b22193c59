"""``gantry tune``: the thesis's weight-tuning loop, automated (docs/tuning.md).

:func:`run_tune` runs (or resumes) the experiment's ``tune:`` study and writes its
outputs; the modules: :mod:`~gantry.runner.tuning.objective` (the number a trial is
judged by), :mod:`~gantry.runner.tuning.trial` (one trial in a worker process),
:mod:`~gantry.runner.tuning.study` (Optuna's ask/tell loop, the stored study, resuming),
:mod:`~gantry.runner.tuning.outputs` (trials table, best trial, YAML snippet, figures),
:mod:`~gantry.runner.tuning.per_sweep` (one study per sweep value: Section 5.3's GS2 per beam).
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
    """Run the study of ``exp.tune`` up to its budget (or ``trials``); write and return its outputs.

    With ``tune.per`` (a sweep of the experiment): one study per sweep value, run together
    (:mod:`~gantry.runner.tuning.per_sweep`); the summary then has ``per_rows``, one row per value.
    """
    from gantry.runner.tuning.study import run_studies

    tune = getattr(exp, "tune", None)
    if tune is None:
        raise ConfigError(f"{experiment_file}: the experiment has no tune: section (docs/tuning.md).")
    if tune.per is None:
        (study, folder, counts), = run_studies([exp], tune, opts, trials=trials, restart=restart)
        return _summary(exp, tune, study, folder, counts, experiment_file)
    from gantry.io.sweep_values import derived_experiments
    from gantry.runner.tuning.per_sweep import per_sweep_rows, sweep_of, write_per_sweep

    sweep = sweep_of(exp, tune)
    pairs = derived_experiments(exp, sweep)
    budget = trials if trials is not None else tune.trials
    done = run_studies([e for _, e in pairs], tune, opts, trials=trials, restart=restart,
                       label=f"tuning {tune.tuned_id} per {sweep.name}: {len(pairs)} studies x {budget} trials")
    outs = [_summary(e, tune, *res, experiment_file) for (_, e), res in zip(pairs, done)]
    rows = per_sweep_rows(sweep, [v for v, _ in pairs], outs)
    files = write_per_sweep(exp, tune, opts, rows, experiment_file=experiment_file)
    return {"tuned_design": tune.tuned_id, "base_design": tune.design, "per": sweep.name,
            "trials": sum(o["trials"] for o in outs), "new_trials": sum(o["new_trials"] for o in outs),
            "resumed_interrupted": sum(o["resumed_interrupted"] for o in outs),
            "states": {s: sum(o["states"][s] for o in outs) for s in TRIAL_STATES},
            "per_rows": rows, "files": files, "studies": [o["tune_folder"] for o in outs]}


def _summary(exp: Experiment, tune: Any, study: Any, folder: Path, counts: dict[str, int],
             experiment_file: str) -> dict[str, Any]:
    """Write one study's outputs; its summary."""
    from gantry.runner.tuning.outputs import write_outputs

    out = write_outputs(exp, tune, study, folder, experiment_file=experiment_file)
    rows = out["counted"]
    return {"tune_folder": str(Path(folder)), "tuned_design": tune.tuned_id, "base_design": tune.design,
            "trials": counts["total"], "new_trials": counts["new"], "resumed_interrupted": counts["resumed_interrupted"],
            "states": {s: sum(r["state"] == s for r in rows) for s in TRIAL_STATES},
            "best": out["best"], "files": out["files"], "trial_rows": rows,
            "thesis_objective_ms": out["thesis_objective_ms"]}
