"""Report output: ``tables.json``, one CSV per table, ``report.md``, terminal tables.

``tables.json`` has the shape::

    {"tables": {"2.2": [row, ...], "3.1": [...], ...},
     "titles": {"2.2": "...", ...},
     "experiment": {...resolved experiment...},
     "provenance": {...versions, git commit...}}

Each row carries the computed values under the key used in
``thesis_tables.yaml`` and the thesis's value under the same key plus
``_thesis``. The thesis's values are references shown beside computed ones.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Sequence

from gantry.io.results import atomic_write_text, write_csv, write_json


@dataclass
class TableSpec:
    """One report table: id (thesis numbering), title, rows, display columns, notes.

    ``unsettled`` lists the settling-time columns, whose empty cells (key present, value None) read
    "not settled" in report.md (other empty cells: "n/a"; :mod:`gantry.reports.columns`).
    """

    id: str
    title: str
    rows: list[dict[str, Any]]
    columns: list[str] | None = None
    notes: str = ""
    unsettled: tuple[str, ...] = field(default=())

    @property
    def display_columns(self) -> list[str]:
        if self.columns is not None:
            return self.columns
        cols: list[str] = []
        for row in self.rows:
            for k in row:
                if k not in cols:
                    cols.append(k)
        return cols

    @property
    def shown_columns(self) -> list[str]:
        """The display columns that have a value in some row (report.md and the terminal; issue 28: an
        LTI-only report showed nine GS-only columns of n/a). Settling columns (``unsettled``) always show:
        an empty one means "not settled". CSV files and tables.json keep every column."""
        return [c for i, c in enumerate(self.display_columns)
                if i == 0 or c in self.unsettled or any(r.get(c) is not None for r in self.rows)]

    @property
    def file_stem(self) -> str:
        return "table_" + self.id.replace(".", "_").replace(" ", "_").lower()


def fmt(value: Any, digits: int = 5, max_items: int = 6) -> str:
    """Format a cell: numbers to ``digits`` significant digits, None as an em dash."""
    if value is None:
        return "—"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "nan"
        if value == 0:
            return "0"
        if abs(value) >= 1e6 or abs(value) < 1e-3:
            return f"{value:.{digits - 1}e}"
        return f"{value:.{digits}g}"
    if isinstance(value, complex):
        return f"{fmt(value.real, digits)}{'+' if value.imag >= 0 else '-'}{fmt(abs(value.imag), digits)}j"
    if isinstance(value, dict) and set(value) == {"real", "imag"}:
        return fmt(complex(value["real"], value["imag"]), digits)
    if isinstance(value, (list, tuple)):
        items = [fmt(v, 4) for v in value[:max_items]]
        more = f", ... ({len(value)} values)" if len(value) > max_items else ""
        return "[" + ", ".join(items) + more + "]"
    return str(value)


def markdown_table(spec: TableSpec) -> str:
    """The table as GitHub-flavoured Markdown: headers with units, cells formatted by quantity, "not settled"
    and "n/a" for the two kinds of empty cells (:mod:`gantry.reports.columns`)."""
    from gantry.reports.columns import cell, header

    cols = spec.shown_columns
    lines = ["| " + " | ".join(header(c) for c in cols) + " |", "|" + "|".join(" --- " for _ in cols) + "|"]
    for row in spec.rows:
        lines.append("| " + " | ".join(cell(row, c, spec.unsettled) for c in cols) + " |")
    return "\n".join(lines)


def write_tables(out_dir: Path, tables: Sequence[TableSpec], *, experiment: dict[str, Any] | None = None,
                 provenance: dict[str, Any] | None = None, extra: dict[str, Any] | None = None) -> Path:
    """Write ``tables.json`` and one CSV per table into ``out_dir``."""
    out_dir = Path(out_dir)
    payload: dict[str, Any] = {
        "tables": {t.id: t.rows for t in tables},
        "titles": {t.id: t.title for t in tables},
        "experiment": experiment or {},
        "provenance": provenance or {},
    }
    if extra:
        payload.update(extra)
    for t in tables:
        cols = t.display_columns
        all_cols = cols + [k for r in t.rows for k in r if k not in cols]
        seen: list[str] = []
        for c in all_cols:
            if c not in seen:
                seen.append(c)
        write_csv(out_dir / f"{t.file_stem}.csv", t.rows, columns=seen)
    return write_json(out_dir / "tables.json", payload)


def write_markdown(out_dir: Path, title: str, tables: Sequence[TableSpec], *,
                   intro: str = "", figures: Iterable[tuple[str, str]] = (),
                   sections: Iterable[tuple[str, str]] = (), provenance: dict[str, Any] | None = None) -> Path:
    """Write ``report.md``: intro, each table with its notes, figures, extra sections, provenance.

    Headings, notes and captions are shown with ± and µm (:func:`gantry.reports.columns.prose`); the
    thesis's tables are headed "Table <number>: <title>", gantry's own tables by their title.
    """
    from gantry.reports.columns import LEGEND, heading, prose

    parts = [f"# {title}", ""]
    if intro:
        parts += [prose(intro), ""]
    if tables:
        parts += [LEGEND, ""]
    for t in tables:
        parts += [f"## {heading(t.id, t.title)}", "", markdown_table(t), ""]
        if t.notes:
            parts += [prose(t.notes), ""]
        parts += [f"CSV: [{t.file_stem}.csv]({t.file_stem}.csv)", ""]
    figs = list(figures)
    if figs:
        parts += ["## Figures", ""]
        for caption, rel in figs:
            parts += [f"### {prose(caption)}", "", f"![{prose(caption)}]({rel})", ""]
    for head, body in sections:
        parts += [f"## {prose(head)}", "", prose(body), ""]
    if provenance:
        parts += ["## Provenance", "", "```", *(f"{k}: {v}" for k, v in _flatten(provenance)), "```", ""]
    return atomic_write_text(Path(out_dir) / "report.md", "\n".join(parts))


def _flatten(d: dict[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    out: list[tuple[str, Any]] = []
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out += _flatten(v, key + ".")
        else:
            out.append((key, v))
    return out
