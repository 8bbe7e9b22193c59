"""The experiment runner: what ``gantry design / simulate / report / run / check`` do.

Each function takes an experiment file and :class:`RunOptions`, does its work
through the library, writes results under ``results/<experiment name>/`` and
returns a summary dict (the CLI prints it). Every result directory records the
resolved experiment, versions, solver versions, git commit and wall times in
``run.json``.

Before any work, the experiment is loaded and fully validated
(:func:`gantry.io.experiment.load_experiment`), the results folder is checked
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

from gantry.io.experiment import Experiment, load_experiment, resolved_dict
from gantry.io.results import clean_stray_temporaries, inside, write_json
from gantry.provenance import provenance
from gantry.runner.options import RunOptions

__all__ = ["RunOptions", "design", "simulate", "sweep", "report", "run", "check", "robustness", "bench_namerikawa",
           "validate", "print_summary"]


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
    rec["provenance"] = provenance()
    rec.setdefault("wall_times_s", {})[stage] = round(wall, 3)
    if extra:
        rec.setdefault("stages", {})[stage] = extra
    write_json(run_file, rec)


def prepare(exp: Experiment, opts: RunOptions) -> None:
    """Check the results folder and remove stray temporaries of killed runs (before a stage's work)."""
    opts.prepare(exp.name)
    for folder in (opts.out_dir(exp.name), opts.cache_dir):
        clean_stray_temporaries(folder)


def _stage(stage: str, path: str | Path, opts: RunOptions | None,
           work: Callable[[Experiment, RunOptions], dict[str, Any]], exp: Experiment | None = None) -> dict[str, Any]:
    """Load the experiment (unless given), run one stage's ``work``, record its wall time in run.json."""
    opts = opts or RunOptions()
    path = Path(path)
    exp = exp if exp is not None else load_experiment(path)
    prepare(exp, opts)
    t0 = time.perf_counter()
    summary = work(exp, opts)
    wall = time.perf_counter() - t0
    _record_run(exp, path, opts, stage, wall)
    return {"stage": stage, "experiment": exp.name, "out_dir": str(opts.out_dir(exp.name)), **summary,
            "wall_time_s": wall}


def design(path: str | Path, opts: RunOptions | None = None, *, exp: Experiment | None = None) -> dict[str, Any]:
    """Synthesize, verify and store every design of the experiment (cached)."""
    from gantry.runner.designs import run_designs

    return _stage("design", path, opts, lambda exp, o: {"designs": run_designs(exp, o)}, exp)


def simulate(path: str | Path, opts: RunOptions | None = None, *, exp: Experiment | None = None) -> dict[str, Any]:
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


def report(path: str | Path, opts: RunOptions | None = None, *, exp: Experiment | None = None) -> dict[str, Any]:
    """Write report.md, tables.json, CSV tables and figures for the experiment."""
    from gantry.runner.reporting import write_experiment_report

    return _stage("report", path, opts, write_experiment_report, exp)


def sweep(path: str | Path, opts: RunOptions | None = None, *, exp: Experiment | None = None) -> dict[str, Any]:
    """Run the experiment's parameter sweeps (through the executor: local processes or Dask)."""
    from gantry.runner.sweeps import run_sweeps

    return _stage("sweep", path, opts,
                  lambda exp, o: {"sweeps": {k: len(v) for k, v in run_sweeps(exp, o).items()}}, exp)


def validate(path: str | Path, opts: RunOptions | None = None) -> dict[str, Any]:
    """Load and check the experiment (and the results folder) without running or writing anything."""
    from gantry.io.motion_specs import beam_profile, head_case, scenario_id

    opts = opts or RunOptions()
    exp = load_experiment(path)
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
            "n_sampling_runs": sampling_runs, "would_write": str(opts.out_dir(exp.name))}


def run(path: str | Path, opts: RunOptions | None = None) -> dict[str, Any]:
    """design + simulate + sweeps + report (the experiment is loaded and validated once, before any of them).

    The designs of the experiment and of its sweeps run first, through one executor and longest
    first, so that the slow GS designs overlap with the others instead of running stage by stage.
    """
    opts = opts or RunOptions()
    t0 = time.perf_counter()
    exp = load_experiment(path)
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


def check(path: str | Path, opts: RunOptions | None = None, *, baseline: str | Path | None = None,
          update: bool = False) -> dict[str, Any]:
    """Rerun designs and scenarios and compare with the committed baseline."""
    from gantry.runner.regression import run_check

    return run_check(Path(path), opts or RunOptions(), baseline=baseline, update=update)


def robustness(path: str | Path, opts: RunOptions | None = None) -> dict[str, Any]:
    """Structured-singular-value robustness analysis of the experiment's controllers."""
    from gantry.runner.robust import run_robustness

    return run_robustness(Path(path), opts or RunOptions())


def bench_namerikawa(opts: RunOptions | None = None) -> dict[str, Any]:
    """Namerikawa (1996) benchmarks; writes results/bench/namerikawa.json."""
    from gantry.bench.namerikawa import run_namerikawa_bench

    opts = opts or RunOptions()
    opts.prepare()
    rows = run_namerikawa_bench()
    out = inside(opts.results_root, "bench", "namerikawa.json")
    write_json(out, rows)
    from gantry.reports.writer import TableSpec

    return {"stage": "bench", "out": str(out),
            "_tables": [TableSpec("namerikawa", "Namerikawa (1996) benchmarks: computed vs printed", rows,
                                  ["quantity", "computed", "printed"])]}


def print_summary(summary: dict[str, Any], console) -> None:
    """Print a stage summary (and its tables) to a rich console; names and messages print literally."""
    from rich.text import Text

    from gantry.reports.writer import fmt, print_tables

    def say(*parts: str | tuple[str, str]) -> None:
        console.print(Text.assemble(*parts), highlight=False)

    if summary.get("_tables"):
        print_tables(summary["_tables"], console)
    for d in summary.get("designs", []) or []:
        if d.get("error"):
            say(f"design {d['id']:<8} {d['type']:<4} failed (optional design, reported): {d['error']}")
            continue
        if d.get("verified_norm") is not None:
            check = f"verified = {fmt(d.get('verified_norm'))}"
        else:
            check = (f"dense max eig = {fmt(d.get('dense_max_eig'))}, frozen max norm = "
                     f"{fmt(d.get('frozen_norm_max'))}, 10 kHz rho = {fmt(d.get('sampled_max_spectral_radius'))}")
        say(f"design {d['id']:<8} {d['type']:<4} gamma = {fmt(d.get('gamma'))}"
            f" (thesis {fmt(d.get('gamma_thesis'))}), {check}{' [cached]' if d.get('cached') else ''}")
    for s in summary.get("scenarios", []) or []:
        st = s.get("settling", {})
        def cell(k):
            v = st.get(k, {})
            return fmt(v.get("time_ms")) if v.get("settled") else "not settled"
        say(f"scenario {s['id']:<40} joint {cell('joint'):>8} ms  tip {cell('tip'):>8} ms")
    if summary.get("stage") == "validate":
        say(("valid: ", "green"), f"experiment {summary['experiment']}: {summary['n_designs']} designs, "
            f"{summary['n_scenario_runs']} scenario runs, {summary['n_sweep_values']} sweep values, "
            f"{summary.get('n_sampling_runs', 0)} sampling-study runs; results would go to {summary['would_write']}")
    if summary.get("sampling"):
        say(f"sampling study: {summary['sampling']['runs']} runs -> {summary['sampling']['index']}")
    if "passed" in summary:
        if summary.get("updated"):
            say(("baseline written", "green"), f": {summary['updated']} ({summary.get('n_produced', 0)} values)")
        else:
            say(("check passed", "green") if summary["passed"] else ("check FAILED", "red"),
                f" ({summary.get('n_compared', 0)} of {summary.get('n_produced', 0)} values compared"
                f" with {summary.get('baseline')})")
        for f in summary.get("failures", []):
            say(f"  {f}")
    if summary.get("out_dir"):
        say(f"results in {summary['out_dir']}" +
            (f" ({summary['wall_time_s']:.1f} s)" if "wall_time_s" in summary else ""))
