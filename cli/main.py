"""The gantry command line: a thin Typer layer over gantry.runner.

Each command parses arguments, loads and validates the experiment, calls one
library function and prints its summary (cli/render.py). Only cli/ prints or exits.
Messages print literally (text in brackets is never read as console markup).
The help texts below are what a user reads: plain words, no markup.
"""

from __future__ import annotations

import errno
import sys
from enum import Enum
from pathlib import Path
from typing import List, Optional

import typer
from rich.console import Console
from rich.text import Text

from cli.terminal import TerminalStream
from gantry import __version__, errors

HELP = """Reproduce J. M. Rieber's 2001 thesis on H-infinity and gain-scheduled control of a flexible
gantry-robot beam: design the controllers by LMI optimization and verify them, simulate the
closed loop of the 12th-order beam with friction and the 10 kHz controller, and write the
settling-time tables beside the thesis's numbers.

An experiment file (YAML, experiments/) says what to design, simulate and report; without one,
experiments/default.yaml is used. Results go to results/<experiment name>/.
"""

EXIT_CODES = """Exit codes: 0 success; 1 gantry check found a moved value; 2 bad input (the message names the
file, field and what is allowed); 3 synthesis or verification failed; 4 simulation failed;
70 internal error (a bug, please report it with the traceback); 130 interrupted (nothing
half-written is left, a rerun redoes the rest)."""

app = typer.Typer(add_completion=True, no_args_is_help=False, help=HELP, epilog=EXIT_CODES,
                  pretty_exceptions_enable=False, rich_markup_mode=None)
bench_app = typer.Typer(add_completion=False, help="Benchmarks against other published results.",
                        rich_markup_mode=None)
app.add_typer(bench_app, name="bench")

# the terminal is written last and its failures never stop a stage (cli/terminal.py)
stdout, stderr = TerminalStream("stdout"), TerminalStream("stderr")
console = Console(file=stdout, width=None if stdout.isatty() else 160)
err_console = Console(file=stderr, width=None if stderr.isatty() else 160, markup=False, highlight=False)

DEFAULT_EXPERIMENT = Path("experiments/default.yaml")

EXIT_OK, EXIT_CHECK, EXIT_INPUT, EXIT_SYNTHESIS, EXIT_SIMULATION, EXIT_INTERNAL = 0, 1, 2, 3, 4, 70
EXIT_INTERRUPTED = 130
#: OSError numbers that are the environment's fault (exit 2 with the path, not a traceback).
ENVIRONMENT_ERRNOS = frozenset(getattr(errno, n) for n in ("ENOSPC", "EDQUOT", "EFBIG", "EROFS", "EACCES", "EPERM",
                                                          "ENOTDIR", "EISDIR", "ENOENT", "ELOOP", "ENAMETOOLONG",
                                                          "EMFILE", "ENFILE", "EIO") if hasattr(errno, n))


class Executor(str, Enum):
    """Where scenarios and sweeps run (the names of gantry.executor.EXECUTORS)."""

    local = "local"
    dask = "dask"


class ExportFormat(str, Enum):
    """File formats of gantry export (gantry.io.export.FORMATS)."""

    mat = "mat"
    json = "json"
    npz = "npz"


class ExportMethod(str, Enum):
    """Which controller matrices gantry export writes."""

    zoh = "zoh"
    tustin = "tustin"
    cont = "cont"
    disc = "disc"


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
    except OSError as exc:
        if exc.errno not in ENVIRONMENT_ERRNOS:
            raise
        # the machine, not the input: a full disk, a quota, a read-only or vanished folder (nothing half-written)
        where = f" ({exc.filename})" if exc.filename else ""
        err_console.print(Text.assemble(("error:", "bold red"), f" {exc.strerror or exc}{where}; "
                                        "nothing half-written is left. Free the space or choose another --results, "
                                        "then rerun (finished work is kept)."), soft_wrap=True)
        raise typer.Exit(EXIT_INPUT) from None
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
ResultsOpt = typer.Option("results", "--results", help="Results root directory.")
ExecutorOpt = typer.Option(Executor.local, "--executor", help="Where scenarios and sweeps run: on this machine "
                                                              "(local) or on a Dask cluster (dask).")
SchedulerOpt = typer.Option(None, "--scheduler", help="Dask scheduler address (with --executor dask).")
SetOpt = typer.Option(None, "--set", metavar="KEY=VALUE",
                      help="Change one field of the experiment, e.g. --set designs.GS2.weights.W_d1=2e4 (repeatable; "
                           "checked like the file, recorded in run.json, part of the design cache key).")


def _version(value: bool) -> None:
    if value:
        console.print(f"gantry {__version__}", highlight=False, markup=False)
        raise typer.Exit(EXIT_OK)


@app.callback()
def _main(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                       help="Print the gantry version and exit.")) -> None:
    """The gantry command line (the text is HELP above)."""


def _runner():
    from gantry import runner

    return runner


def _render():
    from cli import render

    return render


def _options(jobs: int, executor: Executor | str, scheduler: Optional[str], results: str | Path, force: bool = False,
             overrides: Optional[List[str]] = None):
    r = _runner()
    from cli.render import progress_for

    return _run(r.RunOptions, jobs=jobs, executor=Executor(executor).value, scheduler=scheduler, results_root=results,
                force=force, progress=progress_for(console), overrides=tuple(overrides or ()))


def _stage(name: str, experiment: Optional[Path], opts) -> None:
    """Run one runner stage on the experiment and print its summary."""
    r = _runner()
    summary = _run(getattr(r, name), _experiment_path(experiment), opts)
    _run(_render().print_summary, summary, console)


@app.command()
def validate(experiment: Optional[Path] = ExperimentArg, results: str = ResultsOpt,
             overrides: Optional[List[str]] = SetOpt) -> None:
    """Check the experiment file (schema, limits, feasibility) without running or writing anything."""
    _stage("validate", experiment, _options(1, "local", None, results, overrides=overrides))


@app.command()
def design(experiment: Optional[Path] = ExperimentArg, force: bool = ForceOpt, jobs: int = JobsOpt,
           results: str = ResultsOpt, executor: Executor = ExecutorOpt, scheduler: Optional[str] = SchedulerOpt,
           overrides: Optional[List[str]] = SetOpt) -> None:
    """Synthesize, verify and store the experiment's controllers (cached by a hash of their inputs)."""
    _stage("design", experiment, _options(jobs, executor, scheduler, results, force, overrides))


@app.command()
def simulate(experiment: Optional[Path] = ExperimentArg, force: bool = ForceOpt, jobs: int = JobsOpt,
             results: str = ResultsOpt, executor: Executor = ExecutorOpt,
             scheduler: Optional[str] = SchedulerOpt, overrides: Optional[List[str]] = SetOpt) -> None:
    """Run the experiment's closed-loop scenarios and its sampling study; write MCAP logs and settling times."""
    _stage("simulate", experiment, _options(jobs, executor, scheduler, results, force, overrides))


@app.command()
def report(experiment: Optional[Path] = ExperimentArg, results: str = ResultsOpt, jobs: int = JobsOpt,
           overrides: Optional[List[str]] = SetOpt) -> None:
    """Write report.md, tables.json, CSV tables and figures; print the tables."""
    _stage("report", experiment, _options(jobs, "local", None, results, overrides=overrides))


@app.command()
def sweep(experiment: Optional[Path] = ExperimentArg, jobs: int = JobsOpt, results: str = ResultsOpt,
          executor: Executor = ExecutorOpt, scheduler: Optional[str] = SchedulerOpt,
          overrides: Optional[List[str]] = SetOpt) -> None:
    """Run the experiment's parameter sweeps (each value a derived experiment; local processes or Dask)."""
    _stage("sweep", experiment, _options(jobs, executor, scheduler, results, overrides=overrides))


@app.command()
def run(experiment: Optional[Path] = ExperimentArg, force: bool = ForceOpt, jobs: int = JobsOpt,
        results: str = ResultsOpt, executor: Executor = ExecutorOpt, scheduler: Optional[str] = SchedulerOpt,
        overrides: Optional[List[str]] = SetOpt) -> None:
    """Everything: design, simulate (with the sampling study), the parameter sweeps, then report."""
    _stage("run", experiment, _options(jobs, executor, scheduler, results, force, overrides))


@app.command()
def check(experiment: Optional[Path] = ExperimentArg, baseline: Optional[Path] = typer.Option(
        None, "--baseline", help="Baseline JSON (default results/baseline/<name>.json)."),
        jobs: int = JobsOpt, results: str = ResultsOpt,
        update: bool = typer.Option(False, "--update", help="Write the current values as the new baseline."),
        overrides: Optional[List[str]] = SetOpt) -> None:
    """Rerun and compare settling times and gammas with the committed baseline (exit 1 if one moved)."""
    r = _runner()
    outcome = _run(r.check, _experiment_path(experiment), _options(jobs, "local", None, results, overrides=overrides),
                   baseline=baseline, update=update)
    _run(_render().print_summary, outcome, console)
    if not outcome.get("passed", False):
        raise typer.Exit(EXIT_CHECK)


@app.command()
def tune(experiment: Path = typer.Argument(..., show_default=False,
                                          help="Experiment YAML file with a tune: section (docs/tuning.md)."),
         trials: Optional[int] = typer.Option(None, "--trials", min=1,
                                              help="Budget: trials the study holds when done (default: tune.trials)."),
         restart: bool = typer.Option(False, "--restart", help="Delete the stored study and start anew."),
         jobs: int = JobsOpt, results: str = ResultsOpt, executor: Executor = ExecutorOpt,
         scheduler: Optional[str] = SchedulerOpt, overrides: Optional[List[str]] = SetOpt) -> None:
    """Tune a design's weights against closed-loop simulations (Optuna); resumes an interrupted study."""
    r = _runner()
    summary = _run(r.tune, experiment, _options(jobs, executor, scheduler, results, overrides=overrides),
                   trials=trials, restart=restart)
    _run(_render().print_summary, summary, console)


@app.command()
def robustness(experiment: Optional[Path] = ExperimentArg, results: str = ResultsOpt, jobs: int = JobsOpt,
               overrides: Optional[List[str]] = SetOpt) -> None:
    """Structured-singular-value robustness margins of the experiment's controllers."""
    _stage("robustness", experiment, _options(jobs, "local", None, results, overrides=overrides))


@app.command()
def export(design: Path = typer.Argument(..., show_default=False,
                                             help="A stored design folder, e.g. results/default/designs/LTI, or an "
                                                  "experiment file with --design."),
           fmt: ExportFormat = typer.Option(ExportFormat.mat, "--format", "-f",
                                            help="mat (MATLAB / LPVTools struct K), json or npz."),
           design_id: Optional[str] = typer.Option(None, "--design", help="Design id, when DESIGN is an "
                                                                          "experiment file."),
           output: Optional[Path] = typer.Option(None, "--output", "-o",
                                                 help="Output file (default: next to the design folder, "
                                                      "<folder>.<format>)."),
           method: Optional[ExportMethod] = typer.Option(None, "--method", help="Which matrices: zoh (default, "
                                                         "the 10 kHz controller), tustin, cont (continuous) or disc "
                                                         "(a design synthesized in discrete time)."),
           results: str = ResultsOpt) -> None:
    """Write a stored controller as a MATLAB, JSON or NumPy file (matrices over the grid, names, gamma, checks)."""
    r = _runner()
    out = _run(r.export, design, fmt.value, design_id=design_id, output=output,
               method=None if method is None else method.value, opts=_options(1, "local", None, results))
    console.print(Text(f"wrote {out}"), soft_wrap=True, highlight=False)


@app.command()
def view(run: Path = typer.Argument(Path("results/default"), help="Results folder (results/<experiment>), its "
                                    "scenarios/ folder, or one .mcap file."),
         layout: Optional[Path] = typer.Option(None, "--layout", help="Also write a Foxglove layout (JSON, "
                                                                      "'Import layout' in Foxglove) for these logs.")
         ) -> None:
    """Print how to open a run's MCAP logs in Foxglove (3-D view, plots, log lines)."""
    from gantry.runner.view import view_plan

    plan = _run(view_plan, run)
    if layout is not None:
        from gantry.io.results import write_json
        from gantry.runner.view import foxglove_layout

        _run(write_json, layout, foxglove_layout(plan))
        console.print(f"Foxglove layout: {layout} (Foxglove: Layouts -> Import from file)", markup=False,
                      highlight=False)
    for log in plan.logs:
        console.print(f"{log.path}  topics {log.namespace}/...  t = 0 at {log.origin_utc}  "
                      f"bending x{log.exaggeration}", markup=False, highlight=False)
    for k, step in enumerate(plan.steps, start=1):
        console.print(f"{k}. {step}", markup=False, highlight=False)


@bench_app.command("namerikawa")
def bench_namerikawa(results: str = ResultsOpt) -> None:
    """Namerikawa (1996) benchmark plants: computed vs printed values."""
    r = _runner()
    summary = _run(r.bench_namerikawa, _options(1, "local", None, results))
    _run(_render().print_summary, summary, console)


def _terminate_as_interrupt(signum, frame) -> None:  # pragma: no cover - signal handler
    # SIGTERM (kill, a CI timeout) ends a run as Ctrl-C does: workers are stopped, nothing half-written stays
    raise KeyboardInterrupt


def _why(exc: BaseException) -> str:
    return getattr(exc, "strerror", None) or str(exc) or type(exc).__name__


def main() -> None:  # pragma: no cover - console entry
    import signal

    signal.signal(signal.SIGTERM, _terminate_as_interrupt)
    try:
        app()
    except SystemExit:
        if stdout.lost is not None and getattr(stdout.lost, "errno", None) != errno.EPIPE:
            # the results are written; say once, where it can still be read (a closed pipe, `| head`, is no news)
            err_console.print(f"gantry: the terminal output was lost ({_why(stdout.lost)}); the results are written "
                              "as usual, see report.md and run.json in the results folder.")
        raise
    except KeyboardInterrupt:  # a second Ctrl-C while the first is handled
        sys.exit(EXIT_INTERRUPTED)
    except Exception:  # internal error: show the traceback, exit 70
        import traceback

        traceback.print_exc()
        sys.exit(EXIT_INTERNAL)


if __name__ == "__main__":  # pragma: no cover
    main()
