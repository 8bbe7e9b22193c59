"""What a tuning study writes under ``results/<experiment>/tune/`` (docs/tuning.md, "Outputs").

* ``trials.json`` / ``trials.csv``: every trial (number, state, weights, objective, gamma and checks of its
  design, wall times, each run's value; the reason of a pruned or failed trial), with the provenance;
* ``best.json``: the best complete trial;
* ``tuned.yaml``: the tuned design as a YAML snippet to paste into an experiment's ``designs:`` list
  (it designs to the same cache entry as the best trial);
* ``convergence.png``, ``slices.png``.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from gantry.io.experiment import Experiment
from gantry.io.results import atomic_write_text, remove_result, write_csv, write_json
from gantry.io.tune_spec import TuneSpec
from gantry.provenance import provenance
from gantry.runner.tuning.objective import thesis_reference
from gantry.runner.tuning.study import base_design
from gantry.runner.tuning.trial import TRIAL_STATES

__all__ = ["trial_rows", "best_row", "tuned_snippet", "write_outputs"]

_STATES = {"COMPLETE": "complete", "PRUNED": "pruned", "FAIL": "failed", "RUNNING": "running", "WAITING": "waiting"}


def trial_rows(study: Any) -> list[dict[str, Any]]:
    """One row per trial of ``study`` (interrupted trials included, marked)."""
    rows = []
    for t in study.get_trials(deepcopy=False):
        out = dict(t.user_attrs.get("outcome") or {})
        state = _STATES.get(t.state.name, t.state.name.lower())
        if t.user_attrs.get("interrupted"):
            state = "interrupted"
        value = t.value if t.state.name == "COMPLETE" else out.get("value")
        rows.append({"number": t.number, "state": state, "value": value,
                     "values": t.user_attrs.get("values") or {}, "reason": t.user_attrs.get("reason"),
                     **{k: out.get(k) for k in ("gamma", "gamma_bracket_low", "frozen_lower_bound",
                                                "sampled_max_spectral_radius", "max_pole_modulus", "design_seconds",
                                                "design_wall_time_s", "design_cached", "sim_wall_time_s",
                                                "solver_warnings")},
                     "runs": out.get("runs") or []})
    return rows


def best_row(rows: list[dict[str, Any]]) -> dict[str, Any] | None:
    """The complete trial with the smallest objective (the earliest on ties); None if none completed."""
    done = [r for r in rows if r["state"] == "complete" and r["value"] is not None]
    return min(done, key=lambda r: (r["value"], r["number"])) if done else None


def tuned_snippet(exp: Experiment, tune: TuneSpec, best: dict[str, Any], *, experiment_file: str, n_trials: int) -> str:
    """The tuned design as YAML for an experiment's ``designs:`` list, with where it came from."""
    spec = tune.tuned_design(base_design(exp, tune), best["values"])
    data = spec.model_dump(mode="json", exclude_defaults=True, exclude_none=True)
    data = {"id": spec.id, "type": spec.type, **{k: v for k, v in data.items() if k not in ("id", "type")}}
    prov = provenance()
    head = [f"# {spec.id}: tuned by `gantry tune {experiment_file}` (study {exp.name!r}, sampler {tune.sampler}, "
            f"seed {tune.seed}, {n_trials} trials;",
            f"# best trial {best['number']}: objective {best['value']:.1f} ms, gamma {best.get('gamma')}).",
            f"# gantry {prov['versions'].get('gantry')}, commit {prov.get('git_commit')}. Tuned weights: "
            + ", ".join(f"{k} = {v:g}" for k, v in best["values"].items()) + ".",
            "# Paste into an experiment's designs: list (the same spec designs to the best trial's cache entry)."]
    return "\n".join(head) + "\n" + yaml.safe_dump([data], sort_keys=False, default_flow_style=None, width=110)


def _csv_rows(rows: list[dict[str, Any]]) -> tuple[list[dict[str, Any]], list[str]]:
    run_ids = sorted({r["id"] for row in rows for r in row["runs"]})
    params = sorted({k for row in rows for k in row["values"]})
    flat = []
    for row in rows:
        runs = {r["id"]: r["value"] for r in row["runs"]}
        flat.append({**{k: v for k, v in row.items() if k not in ("values", "runs")},
                     **{p: row["values"].get(p) for p in params}, **{f"run:{i}": runs.get(i) for i in run_ids}})
    cols = ["number", "state", "value", *params, "gamma", "gamma_bracket_low", "frozen_lower_bound",
            "sampled_max_spectral_radius", "max_pole_modulus", "design_seconds", "design_wall_time_s",
            "design_cached", "sim_wall_time_s", "solver_warnings", "reason", *(f"run:{i}" for i in run_ids)]
    return flat, cols


def write_outputs(exp: Experiment, tune: TuneSpec, study: Any, folder: Path, *, experiment_file: str) -> dict[str, Any]:
    """Write the study's outputs (module docstring); return {"rows", "counted" (the trials that count in the
    budget), "best", "files", "thesis_objective_ms"}."""
    from gantry.reports.tuning import convergence_figure, slice_figure

    rows = trial_rows(study)
    best = best_row(rows)
    counted = [r for r in rows if r["state"] in TRIAL_STATES]    # not interrupted, waiting or running
    meta = {"experiment_file": experiment_file, "experiment": exp.name, "tuned_design": tune.tuned_id,
            "base_design": tune.design, "sampler": tune.sampler, "seed": tune.seed,
            "parameters": [p.model_dump(mode="json") for p in tune.parameters],
            "objective": tune.objective.model_dump(mode="json"), "n_trials": len(counted),
            "thesis_objective_ms": thesis_reference(tune, base_design(exp, tune).type),
            "provenance": provenance(experiment=exp.name)}
    files = {"trials.json": write_json(folder / "trials.json", {**meta, "trials": rows})}
    flat, cols = _csv_rows(rows)
    files["trials.csv"] = write_csv(folder / "trials.csv", flat, cols)
    files["best.json"] = write_json(folder / "best.json", {**meta, "best": best})
    snippet = folder / "tuned.yaml"
    if best is not None:
        files["tuned.yaml"] = atomic_write_text(snippet, tuned_snippet(exp, tune, best, experiment_file=experiment_file,
                                                                       n_trials=len(counted)))
    else:
        remove_result(snippet)
    title = f"{tune.tuned_id}: {len(counted)} trials ({tune.sampler}, seed {tune.seed})"
    ref = meta["thesis_objective_ms"]
    files["convergence.png"] = convergence_figure(counted, folder / "convergence.png", title=title, reference_ms=ref)
    files["slices.png"] = slice_figure(counted, [(p.path, p.log) for p in tune.parameters], folder / "slices.png",
                                       title=title, reference_ms=ref)
    return {"rows": rows, "counted": counted, "best": best, "files": {k: str(v) for k, v in files.items()},
            "thesis_objective_ms": ref}
