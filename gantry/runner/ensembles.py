"""The ensemble stage of ``gantry simulate``: every scenario run again on the members of an ensemble (issue 27).

With ``simulation.ensemble`` in the experiment, each scenario's nominal run (member 0, with its MCAP log and
traces, as without an ensemble) is followed by members 1..N-1 (:mod:`gantry.simulation.ensemble`), run in
batches through the run's executor and written nowhere but in the scenario's summary: its JSON (and
``scenarios/index.json``) gains an ``ensemble`` record with every member's parameters and settling times, and
the settling distribution of each signal (:func:`gantry.analysis.distribution.summarize`).
"""

from __future__ import annotations

from typing import Any

from gantry.analysis.distribution import summarize
from gantry.io.experiment import Experiment
from gantry.runner.options import RunOptions
from gantry.runner.progress import map_items
from gantry.simulation.ensemble import Member, draw_members, member_parameters, member_scenario

#: The settling signals of a run (the keys of its summary's ``settling``) that an ensemble summarizes.
SIGNALS = ("joint", "tip", "tip_raw", "head_y", "head_y_raw", "head_x")
#: Members simulated per task: enough to keep a worker's numba kernel busy, few enough to balance two cores.
BATCH = 8


def _settling(s: Any) -> float | None:
    return None if s is None or not s.settled else float(s.time_ms)


def run_members(task: tuple[Any, list[Member]]) -> list[dict[str, Any]]:
    """Simulate the members of one batch for one scenario job; their settling times, nothing written."""
    from gantry.simulation.simulator import simulate

    job, members = task
    out = []
    for m in members:
        res = simulate(member_scenario(job.scenario, m, job.params), params=member_parameters(job.params, m))
        mt = res.metrics
        out.append({**m.as_dict(), **{f"{k}_ms": _settling(v) for k, v in mt.by_signal().items()},
                    "final_error_um": mt.final_error * 1e6, "limit_hit": bool(mt.limit_hit)})
    return out


def _nominal_member(row: dict[str, Any], member: Member, job: Any) -> dict[str, Any]:
    """Member 0's record from the nominal run's summary; a share it does not vary is the run's own."""
    st = row["settling"]
    return {"friction_joint_fraction": job.scenario.friction.joint_fraction, **member.as_dict(),
            **{f"{k}_ms": (st[k]["time_ms"] if st.get(k) and st[k]["settled"] else None)
                                   for k in SIGNALS},
            "final_error_um": row.get("metrics", {}).get("final_error_um"),
            "limit_hit": bool(row.get("metrics", {}).get("limit_hit"))}


def run_ensembles(exp: Experiment, opts: RunOptions, jobs: list[Any], rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Add an ``ensemble`` record to each nominal row (in place and returned); members 1..N-1 are simulated here."""
    spec = exp.simulation.ensemble
    if spec is None or not jobs:
        return rows
    bounds = spec.bounds()
    members = draw_members(spec.members, spec.seed, bounds, nuisance=spec.nuisance)
    tasks = [(job, members[i:i + BATCH]) for job in jobs for i in range(1, len(members), BATCH)]
    done = map_items(opts, run_members, tasks, f"ensemble: {len(members) - 1} members x {len(jobs)} scenarios") \
        if tasks else []
    per_job: dict[str, list[dict[str, Any]]] = {job.id: [] for job in jobs}
    for (job, _), res in zip(tasks, done, strict=True):
        per_job[job.id] += res
    for job, row in zip(jobs, rows, strict=True):
        runs = [_nominal_member(row, members[0], job)] + per_job[job.id]
        row["ensemble"] = {
            "members": len(runs), "seed": spec.seed, "nuisance": spec.nuisance,
            "bounds": {k: list(v) for k, v in bounds.items()},
            "settling": {k: summarize([r[f"{k}_ms"] for r in runs]).as_dict() for k in SIGNALS
                         if row["settling"].get(k) is not None},
            "runs": runs,
        }
    return rows
