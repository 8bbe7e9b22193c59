"""What the runner returns: one summary per stage, typed (the CLI renders it; the runner never prints).

A summary is a :class:`StageSummary` mapping: the keys a stage fills are listed
below, the others are absent. ``designs`` and ``scenarios`` are the rows of
the stored results (:class:`DesignRow`, :class:`ScenarioRow`); ``_tables``
are the tables to show (:class:`gantry.reports.writer.TableSpec`), and
``lines`` are text lines to show as they are (e.g. the robustness margins).
"""

from __future__ import annotations

from typing import Any, TypedDict

__all__ = ["DesignRow", "ScenarioRow", "StageSummary"]


class DesignRow(TypedDict, total=False):
    """One stored design (:func:`gantry.runner.designs.summary_row`): gamma and its checks."""

    id: str
    type: str
    gamma: float | None
    gamma_thesis: float | None
    gamma_opt: float | None
    gamma_bracket_low: float | None
    verified_norm: float | None
    dense_max_eig: float | None
    closed_loop_stable: bool | None
    solver_status: str | None
    variable_bound: float | None
    frozen_norm_max: float | None
    frozen_lower_bound: float | None
    sampled_max_spectral_radius: float | None
    max_pole_modulus: float | None
    solver_warnings: int         # solver-accuracy warnings the design raised (messages in its record.json)
    cached: bool
    cache_note: str | None
    wall_time_s: float | None
    error: str | None            # an optional design that failed: its reason (no gamma, nothing stored)


class ScenarioRow(TypedDict, total=False):
    """One simulated scenario: its id, settling times per position and the files written."""

    id: str
    settling: dict[str, dict[str, Any]]


class StageSummary(TypedDict, total=False):
    """The summary of one runner stage (module docstring).

    Attributes
    ----------
    stage : str
        "validate", "design", "simulate", "sweep", "report", "run", "check", "robustness", "tune" or "bench".
    experiment, out_dir : str
        The experiment's name and results folder.
    wall_time_s : float
        Wall time of the stage [s].
    designs, scenarios : list
        Rows of the designs and scenarios (design, simulate, run, check).
    sweeps : dict of str to int
        Values run per sweep.
    tables, report : list of str, str
        Table ids and the report file (report, run).
    sampling : dict
        The sampling study's run count and index file (simulate; :func:`gantry.runner.sampling.run_sampling`).
    valid, n_designs, n_scenario_runs, n_ensemble_members, n_sweep_values, n_sampling_runs, would_write
        What ``validate`` found (``n_ensemble_members``: members per scenario run, 0 without an ensemble) and
        where results would go.
    passed, failures, n_compared, n_produced, baseline, updated
        The regression check: whether it passed, what moved, the baseline file (or the one written).
    out : str
        The file a benchmark wrote.
    tune_folder, tuned_design, base_design, trials, new_trials, resumed_interrupted, states, best, files, trial_rows, thesis_objective_ms
        A tuning study (:func:`gantry.runner.tuning.run_tune`): its folder, the tuned and base design ids, the
        trials it holds (new this call, interrupted ones asked again), trials per state, the best complete
        trial (None if none), the files written, one row per trial, the objective on the thesis's measured
        times (None where the thesis has no value for every run).
    lines : list of str
        Text to show as it is.
    """

    stage: str
    experiment: str
    out_dir: str
    wall_time_s: float
    designs: list[DesignRow]
    scenarios: list[ScenarioRow]
    sweeps: dict[str, int]
    tables: list[str]
    report: str
    _tables: list[Any]
    sampling: dict[str, Any]
    valid: bool
    n_designs: int
    n_scenario_runs: int
    n_ensemble_members: int
    n_sweep_values: int
    n_sampling_runs: int
    would_write: str
    passed: bool
    failures: list[str]
    n_compared: int
    n_produced: int
    baseline: str
    updated: str
    out: str
    tune_folder: str
    tuned_design: str
    base_design: str
    trials: int
    new_trials: int
    resumed_interrupted: int
    states: dict[str, int]
    best: dict[str, Any] | None
    files: dict[str, str]
    trial_rows: list[dict[str, Any]]
    thesis_objective_ms: float | None
    lines: list[str]
