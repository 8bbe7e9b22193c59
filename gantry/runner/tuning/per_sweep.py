"""One tuning study per value of a sweep (``tune.per``): Section 5.3's GS2 controller tuned per beam.

The thesis: for each redesigned beam of Table 5.2 "a gain-scheduled H-inf controller has been created
according to GS design 2 ... and has been tuned for desired behavior"; Figure 5.2 shows the achievable
+-10 um head settling times against the beam mass, best at 50 %. ``gantry tune`` with ``per: <sweep>``
runs the tune section once per sweep value on that value's derived experiment (the sweep's model
change, e.g. the beam's mass and I_z), with the same budget and seed, and writes the summary here:
``results/<experiment>/tune/per_<sweep>.json`` / ``.csv`` (the best trial of each study) and
``per_<sweep>.png`` (settling time of each study's best trial against the sweep value, beside the
thesis's reference), and ``per_<sweep>.yaml``: an experiment whose sweep sets, with each value, that
value's tuned weights (the sweep's parameters plus ``designs.0.weights.*``), so that ``gantry run`` on it
gives the Table 5.3 / Figure 5.2 of the tuned beams through the ordinary report, from the trials'
cached designs (a value without a complete trial keeps the base design's weights, and says so).

The thesis's Figure 5.2 is lost; the figure shows the reference of :mod:`gantry.reports.beam_reference`
(Table 5.1's move times and the best beam of the text) beside ours (docs/tuning.md, "Per-beam tuning").
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from gantry.io.experiment import Experiment
from gantry.io.experiment_studies import SweepSpec
from gantry.io.results import inside, result_dir, write_csv, write_json
from gantry.io.tune_spec import TuneSpec, weight_value
from gantry.provenance import provenance
from gantry.reports.beam_reference import thesis_beam_reference
from gantry.runner.tuning.objective import MEASURE_KEYS
from gantry.runner.tuning.trial import TRIAL_STATES

__all__ = ["sweep_of", "per_sweep_rows", "write_per_sweep", "tuned_sweep_experiment"]


def sweep_of(exp: Experiment, tune: TuneSpec) -> SweepSpec:
    """The sweep named by ``tune.per`` (checked when the experiment loads)."""
    return next(s for s in exp.sweeps if s.name == tune.per)


def _columns(sweep: SweepSpec, value: Any) -> dict[str, Any]:
    """The sweep value as one column per parameter (last path segment: model.beam.beam_mass_pct -> beam_mass_pct)."""
    return {p.rsplit(".", 1)[-1]: v for p, v in sweep.assignments(value)}


def per_sweep_rows(sweep: SweepSpec, values: Sequence[Any], outcomes: Sequence[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per sweep value: its study's trial counts, best trial, weights, gamma and settling times.

    ``outcomes``: per value, the dict of :func:`gantry.runner.tuning.run_tune`'s single-study summary
    (``trial_rows``, ``best``, ``tune_folder``). The row marked ``best`` has the smallest objective.
    """
    moves, _ = thesis_beam_reference()
    rows = []
    for value, out in zip(values, outcomes):
        counted = out["trial_rows"]
        best = out["best"]
        row: dict[str, Any] = {**_columns(sweep, value), "study": Path(out["tune_folder"]).parent.name,
                               "trials": len(counted),
                               **{s: sum(r["state"] == s for r in counted) for s in TRIAL_STATES}}
        if best is None:
            row.update(best_trial=None, objective_ms=None, gamma=None, settled=False)
        else:
            runs = best.get("runs") or []
            row.update(best_trial=best["number"], objective_ms=best["value"], gamma=best.get("gamma"),
                       **{f"w:{k}": v for k, v in best["values"].items()},
                       **{f"{m}_ms": _worst(runs, m) for m in MEASURE_KEYS},
                       settled=bool(runs) and all(_worst(runs, m) is not None for m in MEASURE_KEYS))
        if "beam_mass_pct" in row:
            row["T_move_ms_thesis"] = moves.get(float(row["beam_mass_pct"]))
        rows.append(row)
    done = [r for r in rows if r["objective_ms"] is not None and r["settled"]]
    top = min(done, key=lambda r: r["objective_ms"]) if done else None
    # Figure 5.2 plots the head's settling time: the best beam by that measure as well
    heads = [r for r in done if r.get("head_y_ms") is not None]
    top_head = min(heads, key=lambda r: r["head_y_ms"]) if heads else None
    for r in rows:
        r["best"] = r is top
        r["best_head"] = r is top_head
    return rows


def _worst(runs: Sequence[dict[str, Any]], measure: str) -> float | None:
    vals = [r.get(f"{measure}_ms") for r in runs]
    return None if not vals or any(v is None for v in vals) else float(max(vals))


def tuned_sweep_experiment(exp: Experiment, tune: TuneSpec, rows: list[dict[str, Any]], *,
                           experiment_file: str) -> str:
    """``per_<sweep>.yaml`` (module docstring): the experiment of the tuned values, as YAML text."""
    import yaml

    from gantry.runner.tuning.study import base_design

    sweep = sweep_of(exp, tune)
    base = base_design(exp, tune)
    spec = tune.tuned_design(base, {})
    params = sweep.parameters
    paths = [p.path for p in tune.parameters]
    values, notes = [], []
    for value, row in zip(sweep.values, rows):
        vals = [v for _, v in sweep.assignments(value)]
        tuned = [row.get(f"w:{p}") for p in paths]
        if any(v is None for v in tuned):
            tuned = [weight_value(base.weights, p) for p in paths]
            notes.append(f"# {value}: no complete trial; the base design's weights")
        values.append(vals + tuned)
    scenario = tune.objective_scenario().model_dump(mode="json", exclude_none=True)
    if sweep.scenario_tables:
        scenario["table"] = sweep.scenario_tables[0]
    name = f"{exp.name}_tuned"
    data = {"name": name,
            "description": f"{sweep.name} sweep with the weights tuned per value by `gantry tune {experiment_file}`.",
            "model": exp.model.model_dump(mode="json", exclude_defaults=True),
            "simulation": exp.simulation.model_dump(mode="json", exclude_defaults=True),
            "designs": [spec.model_dump(mode="json", exclude_defaults=True, exclude_none=True) | {"id": spec.id,
                                                                                                 "type": spec.type}],
            "scenarios": [scenario],
            "sweeps": [{"name": sweep.name, "parameter": params + [f"designs.0.{p}" for p in paths],
                        "values": values, "outputs": list(sweep.outputs), "designs": [spec.id],
                        **({"scenario_tables": list(sweep.scenario_tables)} if sweep.scenario_tables else {})}],
            # the sweep's scenario tables (Table 5.3 for the beam study) and its figure, unless the experiment names its own
            "tables": list(exp.tables) or list(sweep.scenario_tables or []),
            "figures": list(exp.figures) or (["5.2"] if "5.3" in (sweep.scenario_tables or []) else [])}
    data = {k: v for k, v in data.items() if v not in ({}, [])}
    prov = provenance()
    head = [f"# {name}: the {sweep.name} sweep of {experiment_file} with each value's best tuned weights",
            f"# (gantry tune, sampler {tune.sampler}, seed {tune.seed}, {max((r['trials'] for r in rows), default=0)} "
            f"trials per value; gantry {prov['versions'].get('gantry')}, commit {prov.get('git_commit')}).",
            "# `gantry run` on it redesigns nothing that the studies designed (same specs: cache hits).", *notes]
    return "\n".join(head) + "\n" + yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=110)


def write_per_sweep(exp: Experiment, tune: TuneSpec, opts: Any, rows: list[dict[str, Any]], *,
                    experiment_file: str) -> dict[str, str]:
    """Write ``per_<sweep>.json`` / ``.csv`` / ``.png`` / ``.yaml`` into ``results/<experiment>/tune/``; return
    their paths."""
    from gantry.io.results import atomic_write_text
    from gantry.reports.tuning import per_sweep_figure

    folder = result_dir(inside(opts.out_dir(exp.name), "tune"))
    sweep = sweep_of(exp, tune)
    _, best_ref = thesis_beam_reference()
    stem = f"per_{sweep.name}"
    meta = {"experiment_file": experiment_file, "experiment": exp.name, "sweep": sweep.model_dump(mode="json"),
            "tuned_design": tune.tuned_id, "base_design": tune.design, "sampler": tune.sampler, "seed": tune.seed,
            "trials_per_study": max((r["trials"] for r in rows), default=0),
            "objective": tune.objective.model_dump(mode="json"),
            "thesis_best_beam_mass_pct": best_ref, "provenance": provenance(experiment=exp.name)}
    files = {f"{stem}.json": write_json(folder / f"{stem}.json", {**meta, "rows": rows})}
    cols = list(dict.fromkeys(k for r in rows for k in r))
    files[f"{stem}.csv"] = write_csv(folder / f"{stem}.csv", rows, cols)
    files[f"{stem}.yaml"] = atomic_write_text(folder / f"{stem}.yaml", tuned_sweep_experiment(
        exp, tune, rows, experiment_file=experiment_file))
    if rows and "beam_mass_pct" in rows[0]:
        files[f"{stem}.png"] = per_sweep_figure(
            rows, folder / f"{stem}.png",
            title=f"Figure 5.2 style: {tune.tuned_id} tuned per beam ({meta['trials_per_study']} trials each, "
                  f"seed {tune.seed})")
    return {k: str(v) for k, v in files.items()}
