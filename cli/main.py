"""The ``gantry`` command line: a thin layer over :mod:`gantry.runner`.

Each command parses arguments, loads and validates the experiment, calls one
library function and prints its summary (:mod:`cli.render`). Only cli/ prints or exits.
Messages print literally (text in brackets is never read as console markup).

Exit codes (stable, for scripts):

==== =====================================================================
0    success
1    ``gantry check``: a settling time or gamma moved beyond its tolerance
2    bad input: experiment file, field or parameter (message names it)
3    synthesis failed: infeasible, solver failure, or a failed verification
4    simulation failed
70   internal error (a bug: please report it with the traceback)
130  interrupted (Ctrl-C); nothing half-written is left, a rerun redoes the rest
==== =====================================================================
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.text import Text

from gantry import errors

app = typer.Typer(add_completion=False, no_args_is_help=False, help=__doc__.split("\n\n")[0],
                  pretty_exceptions_enable=False)
bench_app = typer.Typer(add_completion=False, help="Benchmarks against other published results.")
app.add_typer(bench_app, name="bench")

console = Console(width=None if sys.stdout.isatty() else 160)
err_console = Console(stderr=True, width=None if sys.stderr.isatty() else 160, markup=False, highlight=False)

DEFAULT_EXPERIMENT = Path("experiments/default.yaml")

EXIT_OK, EXIT_CHECK, EXIT_INPUT, EXIT_SYNTHESIS, EXIT_SIMULATION, EXIT_INTERNAL = 0, 1, 2, 3, 4, 70
EXIT_INTERRUPTED = 130


def _exit_code(exc: BaseException) -> int:
    if isinstance(exc, (errors.ConfigError, errors.DimensionError, errors.StabilizabilityError)):
        return EXIT_INPUT
    if isinstance(exc, (errors.InfeasibleError, errors.SolverError, errors.VerificationError)):
        return EXIT_SYNTHESIS
    if isinstance(exc, errors.SimulationError):
        return EXIT_SIMULATION
    return EXIT_INTERNAL


def _run(fn, *args, **kwargs):
    """Call a library function; map gantry errors to messages and exit codes (the message prints literally)."""
    try:
        return fn(*args, **kwargs)
    except errors.GantryError as exc:
        err_console.print(Text.assemble(("error:", "bold red"), " ", str(exc)), soft_wrap=True)
        raise typer.Exit(_exit_code(exc)) from None
    except KeyboardInterrupt:
        err_console.print("interrupted")
        raise typer.Exit(EXIT_INTERRUPTED) from None
    except EOFError as exc:  # click would report it as "Aborted!" (exit 1); it is a bug
        raise RuntimeError(f"unexpected end of input: {exc}") from exc


def _experiment_path(path: Optional[Path]) -> Path:
    if path is None:
        path = DEFAULT_EXPERIMENT
        if not path.exists():
            # installed elsewhere: fall back to the experiments bundled next to the package
            here = Path(__file__).resolve().parent.parent / "experiments" / "default.yaml"
            path = here
    return path


ExperimentArg = typer.Argument(None, help="Experiment YAML file (default: experiments/default.yaml).",
                               show_default=False)
JobsOpt = typer.Option(1, "--jobs", "-j", min=1, help="Parallel worker processes.")
ForceOpt = typer.Option(False, "--force", help="Redo cached designs.")
ResultsOpt = typer.Option(Path("results"), "--results", help="Results root directory.")
ExecutorOpt = typer.Option("local", "--executor", help="Executor for scenarios and sweeps: local or dask.")
SchedulerOpt = typer.Option(None, "--scheduler", help="Dask scheduler address (with --executor dask).")


def _runner():
    from gantry import runner

    return runner


def _render():
    from cli import render

    return render


def _options(jobs: int, executor: str, scheduler: Optional[str], results: Path, force: bool = False):
    r = _runner()
    from cli.render import RichProgress

    return _run(r.RunOptions, jobs=jobs, executor=executor, scheduler=scheduler, results_root=results, force=force,
                progress=RichProgress(console))


def _stage(name: str, experiment: Optional[Path], opts) -> None:
    """Run one runner stage on the experiment and print its summary."""
    r = _runner()
    summary = _run(getattr(r, name), _experiment_path(experiment), opts)
    _run(_render().print_summary, summary, console)


@app.command()
def validate(experiment: Optional[Path] = ExperimentArg, results: Path = ResultsOpt) -> None:
    """Check the experiment file (schema, limits, feasibility) without running or writing anything."""
    _stage("validate", experiment, _options(1, "local", None, results))


@app.command()
def design(experiment: Optional[Path] = ExperimentArg, force: bool = ForceOpt, jobs: int = JobsOpt,
           results: Path = ResultsOpt, executor: str = ExecutorOpt, scheduler: Optional[str] = SchedulerOpt) -> None:
    """Synthesize, verify and store the experiment's controllers."""
    _stage("design", experiment, _options(jobs, executor, scheduler, results, force))


@app.command()
def simulate(experiment: Optional[Path] = ExperimentArg, force: bool = ForceOpt, jobs: int = JobsOpt,
             results: Path = ResultsOpt, executor: str = ExecutorOpt,
             scheduler: Optional[str] = SchedulerOpt) -> None:
    """Run the experiment's closed-loop scenarios; write MCAP logs and settling times."""
    _stage("simulate", experiment, _options(jobs, executor, scheduler, results, force))


@app.command()
def report(experiment: Optional[Path] = ExperimentArg, results: Path = ResultsOpt, jobs: int = JobsOpt) -> None:
    """Write report.md, tables.json, CSV tables and figures; print the tables."""
    _stage("report", experiment, _options(jobs, "local", None, results))


@app.command()
def sweep(experiment: Optional[Path] = ExperimentArg, jobs: int = JobsOpt, results: Path = ResultsOpt,
          executor: str = ExecutorOpt, scheduler: Optional[str] = SchedulerOpt) -> None:
    """Run the experiment's parameter sweeps (local processes or Dask)."""
    _stage("sweep", experiment, _options(jobs, executor, scheduler, results))


@app.command()
def run(experiment: Optional[Path] = ExperimentArg, force: bool = ForceOpt, jobs: int = JobsOpt,
        results: Path = ResultsOpt, executor: str = ExecutorOpt, scheduler: Optional[str] = SchedulerOpt) -> None:
    """design + simulate + report."""
    _stage("run", experiment, _options(jobs, executor, scheduler, results, force))


@app.command()
def check(experiment: Optional[Path] = ExperimentArg, baseline: Optional[Path] = typer.Option(
        None, "--baseline", help="Baseline JSON (default results/baseline/<name>.json)."),
        jobs: int = JobsOpt, results: Path = ResultsOpt,
        update: bool = typer.Option(False, "--update", help="Write the current values as the new baseline.")) -> None:
    """Rerun and compare settling times and gammas with the committed baseline."""
    r = _runner()
    outcome = _run(r.check, _experiment_path(experiment), _options(jobs, "local", None, results),
                   baseline=baseline, update=update)
    _run(_render().print_summary, outcome, console)
    if not outcome.get("passed", False):
        raise typer.Exit(EXIT_CHECK)


@app.command()
def robustness(experiment: Optional[Path] = ExperimentArg, results: Path = ResultsOpt, jobs: int = JobsOpt) -> None:
    """Structured-singular-value robustness margins of the experiment's controllers."""
    _stage("robustness", experiment, _options(jobs, "local", None, results))


@app.command()
def view(run: Path = typer.Argument(Path("results/default"), help="Results folder (results/<experiment>), its "
                                    "scenarios/ folder, or one .mcap file.")) -> None:
    """Print how to open a run's MCAP logs in Foxglove (3-D view, plots, log lines)."""
    from gantry.runner.view import view_plan

    plan = _run(view_plan, run)
    for log in plan.logs:
        console.print(f"{log.path}  topics {log.namespace}/...  t = 0 at {log.origin_utc}  "
                      f"bending x{log.exaggeration}", markup=False, highlight=False)
    for k, step in enumerate(plan.steps, start=1):
        console.print(f"{k}. {step}", markup=False, highlight=False)


@bench_app.command("namerikawa")
def bench_namerikawa(results: Path = ResultsOpt) -> None:
    """Namerikawa (1996) benchmark plants: computed vs printed values."""
    r = _runner()
    summary = _run(r.bench_namerikawa, _options(1, "local", None, results))
    _run(_render().print_summary, summary, console)


def _terminate_as_interrupt(signum, frame) -> None:  # pragma: no cover - signal handler
    # SIGTERM (kill, a CI timeout) ends a run as Ctrl-C does: workers are stopped, nothing half-written stays
    raise KeyboardInterrupt


def main() -> None:  # pragma: no cover - console entry
    import signal

    signal.signal(signal.SIGTERM, _terminate_as_interrupt)
    try:
        app()
    except SystemExit:
        raise
    except KeyboardInterrupt:  # a second Ctrl-C while the first is handled
        sys.exit(EXIT_INTERRUPTED)
    except Exception:  # internal error: show the traceback, exit 70
        import traceback

        traceback.print_exc()
        sys.exit(EXIT_INTERNAL)


if __name__ == "__main__":  # pragma: no cover
    main()
