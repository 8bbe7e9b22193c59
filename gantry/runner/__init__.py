"""The experiment runner: what ``gantry design / simulate / report / run / check`` do.

Each function takes an experiment file and :class:`RunOptions`, does its work
through the library, writes results under ``results/<experiment name>/`` and
returns a typed summary (:class:`gantry.runner.summary.StageSummary`; the CLI
renders it, the runner never prints). Every result directory records the
resolved experiment, versions, solver versions, git commit and wall times in
``run.json``.

Before any work, the experiment is loaded and fully validated
(:func:`gantry.io.experiment_loader.load_experiment`), the results folder is checked
(:meth:`RunOptions.prepare`) and temporary files left by killed runs are
removed (:func:`gantry.io.results.clean_stray_temporaries`); a bad input
therefore writes nothing. docs/reliability.md describes what a user sees in
each failure.
"""

from __future__ import annotations

import json
import time
from dataclasses import replace
from pathlib import Path
from typing import Any, Callable

from gantry.io.experiment import Experiment, resolved_dict
from gantry.io.experiment_loader import load_experiment
from gantry.io.results import inside, write_json, writes_confined_to
from gantry.provenance import provenance
from gantry.runner.options import RunOptions
from gantry.runner.preparation import prepare
from gantry.runner.summary import StageSummary

__all__ = ["RunOptions", "design", "simulate", "sweep", "report", "run", "check", "robustness", "bench_namerikawa",
           "validate", "tune", "export", "StageSummary"]


def _record_run(exp: Experiment, path: Path, opts: RunOptions, stage: str, wall: float,
                extra: dict[str, Any] | None = None) -> None:
    out = opts.out_dir(exp.name)
    run_file = out / "run.json"
    rec: dict[str, Any] = {}
    if run_file.exists():
        try:
            rec = json.loads(run_file.read_text(encoding="utf-8"))
        except (OSError, ValueError):   # unreadable: start a new record
            rec = {}
        if not isinstance(rec, dict):
            rec = {}
    rec["experiment_file"] = str(path)
    rec["experiment"] = resolved_dict(exp)
    rec["overrides"] = list(opts.overrides)
    rec["provenance"] = provenance()
    rec.setdefault("wall_times_s", {})[stage] = round(wall, 3)
    if extra:
        rec.setdefault("stages", {})[stage] = extra
    write_json(run_file, rec)


def _stage(stage: str, path: str | Path, opts: RunOptions | None,
           work: Callable[[Experiment, RunOptions], dict[str, Any]], exp: Experiment | None = None) -> StageSummary:
    """Load the experiment (unless given), run one stage's ``work``, record its wall time in run.json."""
    opts = opts or RunOptions()
    path = Path(path)
    exp = exp if exp is not None else load_experiment(path, opts.overrides)
    prepare(exp, opts)
    with writes_confined_to(opts.results_root):
        t0 = time.perf_counter()
        summary = work(exp, opts)
        wall = time.perf_counter() - t0
        _record_run(exp, path, opts, stage, wall)
    return {"stage": stage, "experiment": exp.name, "out_dir": str(opts.out_dir(exp.name)), **summary,
            "wall_time_s": wall}


def design(path: str | Path, opts: RunOptions | None = None, *, exp: Experiment | None = None) -> StageSummary:
    """Synthesize, verify and store every design of the experiment (cached)."""
    from gantry.runner.designs import run_designs

    return _stage("design", path, opts, lambda exp, o: {"designs": run_designs(exp, o)}, exp)


def simulate(path: str | Path, opts: RunOptions | None = None, *, exp: Experiment | None = None) -> StageSummary:
    """Run every scenario of the experiment (MCAP logs and settling times), then its sampling study."""
    from gantry.runner.designs import run_designs
    from gantry.runner.scenarios import run_scenarios

    def work(exp: Experiment, o: RunOptions) -> dict[str, Any]:
        run_designs(exp, o)  # cached: loads stored designs
        out: dict[str, Any] = {"scenarios": run_scenarios(exp, o)}
        if exp.sampling is not None:
            from gantry.runner.sampling import run_sampling

            out["sampling"] = run_sampling(exp, o)
        return out

    return _stage("simulate", path, opts, work, exp)


def report(path: str | Path, opts: RunOptions | None = None, *, exp: Experiment | None = None) -> StageSummary:
    """Write report.md, tables.json, CSV tables and figures for the experiment."""
    from gantry.runner.reporting import write_experiment_report

    return _stage("report", path, opts, write_experiment_report, exp)


def sweep(path: str | Path, opts: RunOptions | None = None, *, exp: Experiment | None = None) -> StageSummary:
    """Run the experiment's parameter sweeps (through the executor: local processes or Dask)."""
    from gantry.runner.sweeps import run_sweeps

    return _stage("sweep", path, opts,
                  lambda exp, o: {"sweeps": {k: len(v) for k, v in run_sweeps(exp, o).items()}}, exp)


def validate(path: str | Path, opts: RunOptions | None = None) -> StageSummary:
    """Load and check the experiment (and the results folder) without running or writing anything."""
    from gantry.io.motion_specs import beam_profile, head_case, scenario_id

    opts = opts or RunOptions()
    exp = load_experiment(path, opts.overrides)
    params = exp.model.parameters()
    ids = set()
    for sc in exp.scenarios:
        for p in sc.profiles:
            _, dist_mm, kind = beam_profile(p, params)
            for case in sc.heads:
                label = head_case(sc, case, dist_mm)[2]
                ids.update(scenario_id(c, dist_mm, kind, label)
                           for c in ([d.id for d in exp.designs] if sc.controllers == "all" else sc.controllers))
    runs = len(ids)
    sampling_runs = 0 if exp.sampling is None else exp.sampling.n_runs(len(exp.designs))
    return {"stage": "validate", "experiment": exp.name, "valid": True, "n_designs": len(exp.designs),
            "n_scenario_runs": runs, "n_sweep_values": sum(len(s.values) for s in exp.sweeps),
            "n_ensemble_members": 0 if exp.simulation.ensemble is None else exp.simulation.ensemble.members,
            "n_sampling_runs": sampling_runs, "would_write": str(opts.out_dir(exp.name))}


def run(path: str | Path, opts: RunOptions | None = None) -> StageSummary:
    """design + simulate + sweeps + report (the experiment is loaded and validated once, before any of them).

    The designs of the experiment and of its sweeps run first, through one executor and longest
    first, so that the slow GS designs overlap with the others instead of running stage by stage.
    """
    opts = opts or RunOptions()
    t0 = time.perf_counter()
    exp = load_experiment(path, opts.overrides)
    again = replace(opts, force=False)  # the designs are (re)done once, first: later stages load them

    def designs(e: Experiment, o: RunOptions) -> dict[str, Any]:
        from gantry.io.sweep_values import derived_experiments
        from gantry.runner.designs import DESIGN_COST, design_work, run_design_work, run_designs
        from gantry.runner.sampling import study_experiment

        swept = [x for sw in e.sweeps for _, x in derived_experiments(e, sw)]
        study = [x for x in (study_experiment(e),) if x is not None]   # the sampling study's discrete designs
        own = design_work([e, *study], o)
        mine = {it[2] for it in own}
        # a sweep value whose design fails is reported in the sweep's row, not the end of the run
        sweep_items = [it for it in design_work(swept, o, tolerate_failures=True) if it[2] not in mine]
        items = sorted(own + sweep_items, key=lambda it: -DESIGN_COST.get(it[0].type, 15.0))
        designed = run_design_work(items, o)
        return {"designs": run_designs(e, again, designed=designed)}

    d = _stage("design", path, opts, designs, exp)
    s = simulate(path, again, exp=exp) if exp.scenarios or exp.sampling else {"scenarios": []}
    if exp.sweeps:
        sweep(path, again, exp=exp)
    r = report(path, opts, exp=exp)
    return {"stage": "run", "experiment": r["experiment"], "designs": d["designs"], "scenarios": s["scenarios"],
            "tables": r.get("tables"), "report": r.get("report"), "out_dir": r.get("out_dir"),
            "wall_time_s": time.perf_counter() - t0, "_tables": r.get("_tables")}


def tune(path: str | Path, opts: RunOptions | None = None, *, trials: int | None = None,
         restart: bool = False) -> StageSummary:
    """Run (or resume) the experiment's weight-tuning study (``tune:`` section, docs/tuning.md)."""
    from gantry.runner.tuning import run_tune

    return _stage("tune", path, opts, lambda exp, o: run_tune(exp, o, experiment_file=str(path), trials=trials,
                                                              restart=restart))


def check(path: str | Path, opts: RunOptions | None = None, *, baseline: str | Path | None = None,
          update: bool = False) -> StageSummary:
    """Rerun designs and scenarios and compare with the committed baseline."""
    from gantry.runner.regression import run_check

    return run_check(Path(path), opts or RunOptions(), baseline=baseline, update=update)


def robustness(path: str | Path, opts: RunOptions | None = None) -> StageSummary:
    """Structured-singular-value robustness analysis of the experiment's controllers."""
    from gantry.runner.robust import run_robustness

    return run_robustness(Path(path), opts or RunOptions())


def bench_namerikawa(opts: RunOptions | None = None) -> StageSummary:
    """Namerikawa (1996) benchmarks; writes results/bench/namerikawa.json."""
    from gantry.bench.namerikawa import run_namerikawa_bench

    opts = opts or RunOptions()
    opts.prepare()
    rows = run_namerikawa_bench()
    out = inside(opts.results_root, "bench", "namerikawa.json")
    with writes_confined_to(opts.results_root):
        write_json(out, rows)
    from gantry.reports.writer import TableSpec

    return {"stage": "bench", "out": str(out),
            "_tables": [TableSpec("namerikawa", "Namerikawa (1996) benchmarks: computed vs printed", rows,
                                  ["quantity", "computed", "printed"])]}


def export(path: str | Path, fmt: str, *, design_id: str | None = None, output: str | Path | None = None,
           method: str | None = None, opts: RunOptions | None = None) -> Path:
    """``gantry export``: write a stored design as .mat / .json / .npz (:mod:`gantry.io.export`); return the file.

    ``path`` is a design folder, or an experiment file with ``design_id`` (its folder
    ``results/<experiment>/designs/<id>``, made by ``gantry design``). Default output: next to the
    design folder, ``<folder>.<fmt>``.

    Raises
    ------
    ConfigError
        A missing or corrupt design, an experiment file without ``design_id`` (or a folder with one), an
        unknown format or method.
    """
    from gantry.errors import ConfigError
    from gantry.io.controller_store import load_design
    from gantry.io.export import default_export_path, export_design

    opts = opts or RunOptions()
    path = Path(path)
    if path.suffix.lower() in (".yaml", ".yml") and path.is_file():
        exp = load_experiment(path, opts.overrides)
        ids = [d.id for d in exp.designs]
        if design_id not in ids:
            raise ConfigError(f"{path}: --design {design_id!r}: give the id of one of its designs; allowed: {ids}.")
        folder = opts.out_dir(exp.name) / "designs" / design_id
        if not folder.is_dir():
            raise ConfigError(f"{path}: design {design_id} is not stored in {folder}; run 'gantry design {path}' first.")
        path = folder
    elif design_id is not None:
        raise ConfigError(f"--design {design_id!r} is for an experiment file; {path} is taken as a design folder.")
    design = load_design(path)
    return export_design(design, output if output is not None else default_export_path(design, fmt), fmt,
                         method=method)
