"""``gantry report``: tables, figures and report.md of one experiment."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from gantry.io.experiment import Experiment, resolved_dict
from gantry.io.results import result_dir
from gantry.provenance import provenance
from gantry.reports.writer import TableSpec, write_markdown, write_tables
from gantry.runner.options import RunOptions
from gantry.runner.progress import map_items
from gantry.runner.tables import build_tables

EXPLANATIONS = {
    "4.1": ("Simulation vs experiment. The thesis's numbers are measurements on the prototype; the simulation "
            "lacks the prototype's unmodeled effects (motor and belt dynamics beyond (2.23)-(2.24), time-varying "
            "belt tension, joint clearance of ~20 um, friction beyond (2.16)). See the per-table notes in "
            "docs/report_notes.md."),
}


def _draw(item) -> tuple[str, str]:
    from gantry.reports.figures import draw_figure

    job, out, key = item
    return draw_figure(job, Path(out), key)


def _figures(exp: Experiment, out: Path, tables: list[TableSpec], opts: RunOptions) -> list[tuple[str, str]]:
    """Plan every figure, then draw those whose inputs changed through the run's executor (in parallel)."""
    from gantry.reports import figures as F

    by_id = {t.id: t for t in tables}
    jobs = [job for fig in exp.figures for job in F.figure_jobs(fig, out=out, tables=by_id, experiment=exp)]
    keys = [F.figure_key(job) for job in jobs]
    todo = [(job, str(out), key) for job, key in zip(jobs, keys) if not F.figure_is_current(job, out, key)]
    if todo:
        map_items(opts, _draw, todo, f"drawing {len(todo)} of {len(jobs)} figures")
    return [(job.caption, f"figures/{job.stem}.png") for job in jobs]


def write_experiment_report(exp: Experiment, opts: RunOptions) -> dict[str, Any]:
    """Build the experiment's tables and figures; write tables.json, CSVs, report.md."""
    out = result_dir(opts.out_dir(exp.name))
    params = exp.model.parameters()
    ctx = {"out_dir": out, "experiment": exp, "notes": _notes()}
    tables = build_tables(exp.tables, params, ctx)
    prov = provenance(experiment=exp.name)
    if opts.overrides:
        prov["overrides"] = list(opts.overrides)
    write_tables(out, tables, experiment=resolved_dict(exp), provenance=prov)
    figs = _figures(exp, out, tables, opts)
    intro = (exp.description + "\n\n" if exp.description else "") + (
        "**Changed by --set** (this run is not the experiment file as written; its results are kept apart, "
        f"in {out.name}/): " + ", ".join(f"`{o}`" for o in opts.overrides) + ".\n\n" if opts.overrides else "") + (
        "Every number in these tables is computed by gantry; columns marked *(thesis)* are the values printed "
        "in the thesis, shown as references, and *(sim − thesis)* columns are computed minus thesis. Headers "
        "give the unit; the CSV files and `tables.json` keep the unrounded values under the keys of the "
        "header (`joint [ms]` is `joint_ms`, `joint (thesis) [ms]` is `joint_ms_thesis`, `(sim − thesis)` is "
        "`_diff`).")
    write_markdown(out, f"gantry report: {exp.name}", tables, intro=intro, figures=figs, provenance=prov)
    return {"out_dir": str(out), "report": str(out / "report.md"), "tables": [t.id for t in tables],
            "_tables": tables}


def _notes() -> dict[str, str]:
    from gantry.reports.notes import TABLE_NOTES

    return TABLE_NOTES
