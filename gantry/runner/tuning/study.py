"""The tuning study: Optuna's ask/tell loop over trials run by the executor (docs/tuning.md).

The study lives in ``results/<experiment>/tune/study.db`` (SQLite, Optuna's
RDB storage), so an interrupted tuning resumes: trials that finished are kept;
trials that were running when it stopped are marked failed ("interrupted",
not counted in the budget) and their weights are asked again first. Trials
run in batches of ``--jobs`` through the run's executor (local worker
processes, or Dask), each in its own process so that Ctrl-C ends it at once;
the TPE sampler is told a batch's results before it proposes the next batch
("constant liar" for the trials still running). With ``tune.per`` (one study
per value of a sweep, e.g. per beam in Section 5.3) the studies' trials share
the batches (:func:`run_studies`); each study has its own database in its
derived experiment's folder, ``results/<experiment>.<sweep>.<i>/tune/``.

The stored study records the settings it was made with (the tune section, the
base design, the model and the simulation settings); a study made with other
settings is an error, not silently continued (``--restart`` starts anew).
"""

from __future__ import annotations

import json
import math
import warnings
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator

from gantry.errors import ConfigError
from gantry.io.experiment import Experiment
from gantry.io.experiment_designs import DesignSpec
from gantry.io.results import check_replaceable, inside, remove_result, result_dir
from gantry.io.tune_spec import TuneParameter, TuneSpec
from gantry.runner.options import RunOptions
from gantry.runner.progress import progress_bar
from gantry.runner.tuning.trial import TrialJob, run_trial

__all__ = ["tune_folder", "base_design", "trial_experiment", "round_value", "run_studies",
           "study_settings", "same_settings"]

#: Optuna state of each trial outcome.
_STATE = {"complete": "COMPLETE", "pruned": "PRUNED", "failed": "FAIL"}


def tune_folder(exp: Experiment, opts: RunOptions) -> Path:
    """``results/<experiment>/tune``: the study, the trials table, the figures and the snippet."""
    return inside(opts.out_dir(exp.name), "tune")


def round_value(value: float, digits: int) -> float:
    """``value`` rounded to ``digits`` significant digits (the value a trial designs with)."""
    if value == 0 or not math.isfinite(value):
        return float(value)
    return float(f"{value:.{digits - 1}e}")


def base_design(exp: Experiment, tune: TuneSpec) -> DesignSpec:
    """The design of ``exp`` that ``tune`` tunes."""
    for d in exp.designs:
        if d.id == tune.design:
            return d
    raise ConfigError(f"experiment {exp.name}: tune.design {tune.design!r} is not a design of the experiment; "
                      f"designs: {[d.id for d in exp.designs]}.")


def trial_experiment(exp: Experiment, tune: TuneSpec, values: dict[str, float]) -> Experiment:
    """A derived experiment: the trial's design and the objective's runs only, without MCAP logs."""
    spec = tune.tuned_design(base_design(exp, tune), values)
    return exp.model_copy(update={"designs": [spec], "scenarios": [tune.objective_scenario()],
                                  "simulation": exp.simulation.model_copy(update={"mcap": False}),
                                  "sweeps": [], "sampling": None, "tables": [], "figures": [], "tune": None})


def study_settings(exp: Experiment, tune: TuneSpec, *, exclude_defaults: bool = False) -> dict[str, Any]:
    """What a stored study must have been made with to be continued (module docstring)."""
    base = base_design(exp, tune)
    kw = {"mode": "json", "exclude_defaults": exclude_defaults}
    return json.loads(json.dumps({
        "tune": tune.model_dump(exclude={"trials"}, **kw),
        "base_design": base.model_dump(exclude={"optional"}, **kw),
        "model": exp.model.model_dump(**kw), "simulation": exp.simulation.model_dump(**kw),
    }, sort_keys=True))


def same_settings(stored: Any, current: Any, given: Any) -> bool:
    """Whether a stored study's settings are the current ones.

    ``current``: :func:`study_settings` now; ``given``: the same without default values. A field that the
    stored settings lack (a schema field added since the study was made) matches if it has its default
    now (it is then absent from ``given``); every other field must be equal.
    """
    if isinstance(stored, dict) and isinstance(current, dict):
        if any(k not in current for k in stored):
            return False
        for k, v in current.items():
            sub = given.get(k) if isinstance(given, dict) else None
            if k not in stored:
                if isinstance(given, dict) and k in given:
                    return False
                continue
            if not same_settings(stored[k], v, sub):
                return False
        return True
    if isinstance(stored, list) and isinstance(current, list):
        subs = given if isinstance(given, list) and len(given) == len(current) else [None] * len(current)
        return len(stored) == len(current) and all(same_settings(a, b, g) for a, b, g in zip(stored, current, subs))
    return stored == current


@contextmanager
def _quiet_optuna() -> Iterator[Any]:
    """Optuna without its own log lines and experimental-feature warnings (the runner never prints)."""
    import optuna

    level = optuna.logging.get_verbosity()
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", optuna.exceptions.ExperimentalWarning)
            yield optuna
    finally:
        optuna.logging.set_verbosity(level)


def _distribution(optuna: Any, p: TuneParameter) -> Any:
    return optuna.distributions.FloatDistribution(p.low, p.high, log=p.log)


def _sampler(optuna: Any, tune: TuneSpec, n_done: int) -> Any:
    # the sampler's random state is not stored with the study: a resumed study seeds it with the seed and
    # the number of stored trials, so that a given interruption point always continues the same way
    seed = tune.seed + n_done
    if tune.sampler == "random":
        return optuna.samplers.RandomSampler(seed=seed)
    return optuna.samplers.TPESampler(seed=seed, n_startup_trials=tune.startup_trials, constant_liar=True)


def _counted(t: Any) -> bool:
    """A finished trial that counts in the budget (not one marked interrupted)."""
    return t.state.is_finished() and not t.user_attrs.get("interrupted", False)


def _open_study(optuna: Any, exp: Experiment, tune: TuneSpec, opts: RunOptions, restart: bool) -> dict[str, Any]:
    """Create or load the stored study of ``exp`` (settings check, start points, interrupted trials)."""
    folder = tune_folder(exp, opts)
    db = result_dir(folder) / "study.db"    # SQLite writes it in place: its folder is checked here
    check_replaceable(db)                   # and a file there that is not a SQLite database is a user's
    if restart:
        remove_result(db)
    settings = study_settings(exp, tune)
    counts = {"new": 0, "resumed_interrupted": 0}
    storage = optuna.storages.RDBStorage(f"sqlite:///{db}")
    study = optuna.create_study(study_name=exp.name, storage=storage, direction="minimize", load_if_exists=True)
    stored = study.user_attrs.get("settings")
    if stored is None:
        study.set_user_attr("settings", settings)
        for point in tune.start:     # the start points, once, when the study is made
            study.enqueue_trial(dict(point), skip_if_exists=False)
    elif not same_settings(stored, settings, study_settings(exp, tune, exclude_defaults=True)):
        raise ConfigError(f"{db}: this study was made with other settings (tune section, base design "
                          f"{tune.design!r}, model or simulation); rerun with --restart to start a new study, "
                          f"or restore the settings.")
    # trials left running by an interrupted tuning: failed, not counted, asked again first
    for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        storage.set_trial_user_attr(t._trial_id, "interrupted", True)
        study.tell(t.number, state=optuna.trial.TrialState.FAIL)
        study.enqueue_trial(t.params, skip_if_exists=False)
        counts["resumed_interrupted"] += 1
    done = sum(_counted(t) for t in study.get_trials(deepcopy=False))
    study.sampler = _sampler(optuna, tune, done)
    return {"exp": exp, "tune": tune, "study": study, "folder": folder, "counts": counts, "done": done}


def run_studies(experiments: list[Experiment], tune: TuneSpec, opts: RunOptions, *, trials: int | None = None,
                restart: bool = False, label: str | None = None) -> list[tuple[Any, Path, dict[str, int]]]:
    """Run (or continue) one study of ``tune`` per experiment (e.g. one per beam of a sweep, ``tune.per``),
    each until it holds ``trials`` counted trials; their trials run through one executor together.

    Each round asks every unfinished study for ceil(jobs / unfinished studies) trials (at least one), so
    that ``--jobs`` workers (or a Dask cluster) are kept busy across the studies; every study is told its
    round's results before it proposes the next ones. Returns (study, folder, counts) per experiment.
    """
    from gantry.executor import make_executor

    budget = int(trials if trials is not None else tune.trials)
    if budget < 1:
        raise ConfigError(f"--trials must be >= 1; got {budget}.")
    dists = {p.path: p for p in tune.parameters}
    with _quiet_optuna() as optuna:
        states = [_open_study(optuna, e, tune, opts, restart) for e in experiments]
        ex = make_executor(opts.executor, jobs=opts.jobs, scheduler=opts.scheduler, isolate=True)
        text = label or f"tuning {tune.tuned_id}: {budget} trials"
        try:
            with progress_bar(opts.progress, text, budget * len(states)) as bar:
                bar.advance(sum(min(st["done"], budget) for st in states))
                while any(st["done"] < budget for st in states):
                    active = [st for st in states if st["done"] < budget]
                    per_study = max(1, math.ceil(opts.jobs / len(active)))
                    batch: list[tuple[dict[str, Any], Any]] = []
                    jobs = []
                    for st in active:
                        for _ in range(min(per_study, budget - st["done"])):
                            tr = st["study"].ask({p.path: _distribution(optuna, p) for p in dists.values()})
                            values = {path: round_value(tr.params[path], dists[path].digits) for path in dists}
                            tr.set_user_attr("values", values)
                            batch.append((st, tr))
                            jobs.append(TrialJob(number=tr.number, values=values,
                                                 experiment=trial_experiment(st["exp"], tune, values),
                                                 results_root=str(opts.results_root), objective=tune.objective))
                    outcomes = ex.map(run_trial, jobs, on_done=lambda i: bar.advance())
                    for (st, tr), res in zip(batch, outcomes):
                        _tell(optuna, st["study"], tr, res)
                        st["done"] += 1
                        st["counts"]["new"] += 1
        finally:
            ex.close()
    out = []
    for st in states:
        st["counts"]["total"] = st["done"]
        out.append((st["study"], st["folder"], st["counts"]))
    return out


def _tell(optuna: Any, study: Any, trial: Any, outcome: dict[str, Any]) -> None:
    """Record a trial's outcome in the study (its attributes, then its state and value)."""
    trial.set_user_attr("outcome", json.loads(json.dumps(outcome, default=str)))
    trial.set_user_attr("reason", outcome.get("reason"))
    state = _STATE[outcome["state"]]
    if state == "COMPLETE":
        study.tell(trial, outcome["value"])
        return
    if state == "PRUNED" and outcome.get("value") is not None:
        trial.report(float(outcome["value"]), step=0)
    study.tell(trial, state=getattr(optuna.trial.TrialState, state))
