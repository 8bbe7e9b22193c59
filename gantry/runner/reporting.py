"""``gantry report``: tables, figures and report.md of one experiment."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from gantry.io.experiment import Experiment, resolved_dict
from gantry.provenance import provenance
from gantry.reports.writer import TableSpec, write_markdown, write_tables
from gantry.runner.options import RunOptions
from gantry.runner.tables import build_tables

EXPLANATIONS = {
    "4.1": ("Simulation vs experiment. The thesis's numbers are measurements on the prototype; the simulation "
            "lacks the prototype's unmodeled effects (motor and belt dynamics beyond (2.23)-(2.24), time-varying "
            "belt tension, joint clearance of ~20 um, friction beyond (2.16)). See the per-table notes in "
            "docs/report_notes.md."),
}


def _figures(exp: Experiment, out: Path, tables: list[TableSpec]) -> list[tuple[str, str]]:
    figs: list[tuple[str, str]] = []
    from gantry.reports import figures as F

    by_id = {t.id: t for t in tables}
    for fig in exp.figures:
        made = F.make_figure(fig, out=out, tables=by_id, experiment=exp)
        figs.extend(made)
    return figs


def write_experiment_report(exp: Experiment, opts: RunOptions) -> dict[str, Any]:
    """Build the experiment's tables and figures; write tables.json, CSVs, report.md."""
    out = opts.out_dir(exp.name)
    out.mkdir(parents=True, exist_ok=True)
    params = exp.model.parameters()
    ctx = {"out_dir": out, "experiment": exp, "notes": _notes()}
    tables = build_tables(exp.tables, params, ctx)
    prov = provenance(experiment=exp.name)
    write_tables(out, tables, experiment=resolved_dict(exp), provenance=prov)
    figs = _figures(exp, out, tables)
    intro = (exp.description + "\n\n" if exp.description else "") + (
        "Every number in these tables is computed by gantry; columns ending in `_thesis` are the values printed "
        "in the thesis, shown as references, and `_diff` columns are computed minus thesis.")
    write_markdown(out, f"gantry report: {exp.name}", tables, intro=intro, figures=figs, provenance=prov)
    return {"out_dir": str(out), "report": str(out / "report.md"), "tables": [t.id for t in tables],
            "_tables": tables}


def _notes() -> dict[str, str]:
    from gantry.reports.notes import TABLE_NOTES

    return TABLE_NOTES
