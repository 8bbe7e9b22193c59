"""One tuning trial (runs in a worker process): design with the trial's weights, verify, simulate.

The trial's design is the tuned design (id ``tune.tuned_id``) with the
trial's weights, designed and verified exactly as ``gantry design`` does
(:func:`gantry.runner.designs.run_design_spec` through the design cache): a
design that fails any of its checks (infeasible LMIs, a failed dense-grid or
10 kHz check, ...) makes the trial *failed*, with the reason. Because the
cache key is the design spec, the best trial's design is the one that
``gantry run`` later finds in the cache for the pasted snippet.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from gantry.io.experiment import Experiment
from gantry.io.experiment_scenarios import EnsembleSpec
from gantry.io.tune_spec import TuneObjective
from gantry.runner.tuning.objective import MEASURE_KEYS, ensemble_value, run_value, trial_value
from gantry.simulation.ensemble import Member, draw_members, member_parameters, member_scenario

__all__ = ["TrialJob", "run_trial", "TRIAL_STATES"]

#: What a trial can end as (the Optuna states they are told as).
TRIAL_STATES = ("complete", "pruned", "failed")


@dataclass(frozen=True)
class TrialJob:
    """Everything a worker needs for one trial (picklable).

    ``experiment``: a derived experiment with the trial's design as its only design and the
    objective's runs as its only scenario spec (no MCAP logs).
    """

    number: int
    values: dict[str, float]
    experiment: Experiment
    results_root: str
    objective: TuneObjective


def _design(exp: Experiment, root: str) -> tuple[dict[str, Any] | None, str | None, float, bool]:
    """(record, failure reason, wall time, cached) of the trial's design, through the design cache."""
    from gantry.runner.designs import design_dirs, design_or_load
    from gantry.runner.options import RunOptions

    opts = RunOptions(results_root=Path(root))
    spec = exp.designs[0]
    params = exp.model.parameters()
    t0 = time.perf_counter()
    stored, failed, cached = design_or_load(spec, params, design_dirs(exp, opts, params)[spec.id], opts)
    return (None if stored is None else stored.record), failed, time.perf_counter() - t0, cached


def _members(job: TrialJob) -> list[Member]:
    """The ensemble members of the objective's runs (none for ``statistic: nominal``)."""
    if job.objective.statistic == "nominal":
        return []
    ens = job.experiment.simulation.ensemble or EnsembleSpec()      # the defaults: every parameter, seed 0
    return draw_members(job.objective.members, ens.seed, ens.bounds(), nuisance=ens.nuisance)


def run_trial(job: TrialJob) -> dict[str, Any]:
    """Run one trial; return its outcome (state, value, runs, the design's gamma and checks)."""
    from gantry.runner.designs import warning_count
    from gantry.runner.options import RunOptions
    from gantry.runner.scenarios import build_jobs
    from gantry.simulation.simulator import simulate

    out: dict[str, Any] = {"number": job.number, "values": dict(job.values)}
    record, reason, design_s, cached = _design(job.experiment, job.results_root)
    out.update(design_wall_time_s=round(design_s, 3), design_cached=cached)
    if record is None:
        return {**out, "state": "failed", "reason": reason, "value": None, "runs": []}
    out.update(gamma=record.get("gamma"), gamma_bracket_low=record.get("gamma_bracket_low"),
               frozen_lower_bound=record.get("frozen_lower_bound_value"),
               sampled_max_spectral_radius=record.get("sampled_max_spectral_radius"),
               max_pole_modulus=record.get("max_pole_modulus"), design_seconds=record.get("wall_time_s"),
               solver_warnings=warning_count(record))
    t0 = time.perf_counter()
    runs: list[dict[str, Any]] = []
    jobs = build_jobs(job.experiment, RunOptions(results_root=Path(job.results_root)))
    members = _members(job)
    for k, sj in enumerate(jobs):
        m = simulate(sj.scenario, params=sj.params).metrics.as_dict()
        v = run_value(m, job.objective)
        extra: dict[str, Any] = {}
        if members:
            values = [v] + [run_value(simulate(member_scenario(sj.scenario, mb, sj.params),
                                               params=member_parameters(sj.params, mb)).metrics.as_dict(),
                                      job.objective) for mb in members[1:]]
            extra = {"nominal_value": v, "member_values": values}
            v = ensemble_value(values, job.objective)
        runs.append({"id": sj.id, "value": v, "final_error_um": m.get("final_error_um"),
                     "peak_error_motion_mm": m.get("peak_error_motion_mm"),
                     **{f"{name}_ms": m.get(key) for name, key in MEASURE_KEYS.items()}, **extra})
        settled = (v < job.objective.unsettled_penalty_ms if members else
                   all(m.get(MEASURE_KEYS[name]) is not None for name in job.objective.measures))
        if k == 0 and job.objective.prune_first and not settled and len(jobs) > 1:
            return {**out, "state": "pruned", "reason": f"first run {sj.id} did not settle", "value": v,
                    "runs": runs, "sim_wall_time_s": round(time.perf_counter() - t0, 3)}
    return {**out, "state": "complete", "reason": None, "value": trial_value([r["value"] for r in runs], job.objective),
            "runs": runs, "sim_wall_time_s": round(time.perf_counter() - t0, 3)}
