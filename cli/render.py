"""Rendering for the terminal: progress bars, stage summaries and tables (rich). Only cli/ prints.

Text prints literally: rich markup in a name or a message (``[low, high]``) is never interpreted.
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from typing import Any, Iterator, Sequence

from rich.console import Console
from rich.markup import escape
from rich.table import Table
from rich.text import Text

from gantry.analysis.distribution import CellDistribution
from gantry.reports.writer import TableSpec, fmt
from gantry.runner.summary import StageSummary

__all__ = ["RichProgress", "LineProgress", "progress_for", "print_summary", "print_tables"]


class _Bar:
    def __init__(self, progress: Any, task: Any) -> None:
        self._p, self._t = progress, task
        self._now: dict[str, str] = {}

    def advance(self, n: int = 1) -> None:
        self._p.advance(self._t, n)

    def note(self, text: str) -> None:
        """Show what the items are doing now: the last event of each (keyed by the text before ': ')."""
        self._now[text.partition(": ")[0]] = text
        self._p.update(self._t, status=" | ".join(self._now.values()))


class RichProgress:
    """A :class:`gantry.runner.progress.ProgressReporter` drawing on a rich console."""

    def __init__(self, console: Console) -> None:
        self.console = console

    @contextmanager
    def bar(self, description: str, total: int) -> Iterator[_Bar]:
        """A progress bar for ``total`` items."""
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

        with Progress(TextColumn("{task.description}", markup=False), BarColumn(), MofNCompleteColumn(),
                      TimeElapsedColumn(), TextColumn("{task.fields[status]}", markup=False),
                      console=self.console, transient=False) as prog:
            yield _Bar(prog, prog.add_task(description, total=total, status=""))

    def notice(self, text: str) -> None:
        """Print a notice literally."""
        self.console.print(text, markup=False, highlight=False)


class _LineBar:
    def __init__(self, console: Console, description: str, total: int) -> None:
        self._c, self._d, self._total, self._done, self._t0 = console, description, total, 0, time.perf_counter()

    def advance(self, n: int = 1) -> None:
        self._done += n
        self._c.print(f"{self._d}: {self._done}/{self._total} done ({time.perf_counter() - self._t0:.1f} s)",
                      markup=False, highlight=False, soft_wrap=True)

    def note(self, text: str) -> None:
        self._c.print(f"  {text} ({time.perf_counter() - self._t0:.1f} s)", markup=False, highlight=False,
                      soft_wrap=True)


class LineProgress:
    """A :class:`gantry.runner.progress.ProgressReporter` for a log file or a pipe: one line per event.

    A redirected run (``gantry run ... > run.log``) printed nothing for the whole run and then every bar at
    once (issue 28); this one prints a line when a batch starts, each time an item of it is done (with
    the elapsed time) and when it ends, flushed at once.
    """

    def __init__(self, console: Console) -> None:
        self.console = console

    @contextmanager
    def bar(self, description: str, total: int) -> Iterator[_LineBar]:
        t0 = time.perf_counter()
        self.console.print(f"{description}: started ({total} items)", markup=False, highlight=False, soft_wrap=True)
        yield _LineBar(self.console, description, total)
        self.console.print(f"{description}: finished in {time.perf_counter() - t0:.1f} s", markup=False,
                           highlight=False, soft_wrap=True)

    def notice(self, text: str) -> None:
        self.console.print(text, markup=False, highlight=False, soft_wrap=True)


def progress_for(console: Console) -> "RichProgress | LineProgress":
    """Bars on a terminal, one line per event elsewhere (a log file, a pipe, CI)."""
    return RichProgress(console) if console.is_terminal else LineProgress(console)


def print_tables(tables: Sequence[TableSpec], console: Console) -> None:
    """Print the tables to a rich console, readable in a terminal.

    A computed column ``x`` and its reference ``x_thesis`` share one cell,
    ``computed (thesis)``; ``_diff`` columns are left to the files.
    """
    from gantry.reports.columns import header

    for t in tables:
        tab = Table(title=escape(f"Table {t.id}: {t.title}"), title_justify="left", show_lines=False)
        cols = [c for c in t.shown_columns if not c.endswith("_diff")]
        shown = [c for c in cols if not (c.endswith("_thesis") and c[:-7] in cols)]
        for c in shown:
            label = f"{header(c)} (thesis)" if f"{c}_thesis" in cols else header(c)
            tab.add_column(escape(label), justify="right", overflow="fold")
        for row in t.rows:
            cells = []
            for c in shown:
                cell = fmt(row.get(c))
                if f"{c}_thesis" in cols:
                    cell += f" ({fmt(row.get(c + '_thesis'))})"
                cells.append(cell)
            tab.add_row(*(escape(c) for c in cells))
        console.print(tab)


def print_summary(summary: StageSummary, console: Console) -> None:
    """Print a stage summary (and its tables) to a rich console; names and messages print literally."""
    def say(*parts: str | tuple[str, str]) -> None:
        console.print(Text.assemble(*parts), highlight=False)

    for line in summary.get("lines", []) or []:
        console.print(line, highlight=False, markup=False)
    if summary.get("_tables"):
        print_tables(summary["_tables"], console)
    for d in summary.get("designs", []) or []:
        if d.get("error"):
            say(f"design {d['id']:<8} {d['type']:<4} failed (optional design, reported): {d['error']}")
            continue
        if d.get("verified_norm") is not None:
            check = f"verified = {fmt(d.get('verified_norm'))}"
        else:
            check = (f"dense max eig = {fmt(d.get('dense_max_eig'))}, frozen max norm = "
                     f"{fmt(d.get('frozen_norm_max'))}, 10 kHz rho = {fmt(d.get('sampled_max_spectral_radius'))}")
        say(f"design {d['id']:<8} {d['type']:<4} gamma = {fmt(d.get('gamma'))}"
            f" (thesis {fmt(d.get('gamma_thesis'))}), {check}{' [cached]' if d.get('cached') else ''}"
            + (f"; {d['solver_warnings']} solver-accuracy warnings (record.json)" if d.get("solver_warnings") else ""))
    for s in summary.get("scenarios", []) or []:
        st = s.get("settling", {})

        def cell(k: str) -> str:
            v = st.get(k, {})
            return f"{fmt(v.get('time_ms')):>8} ms" if v.get("settled") else "not settled"
        line = f"scenario {s['id']:<40} joint {cell('joint'):>11}  tip {cell('tip'):>11}"
        ens = (s.get("ensemble") or {}).get("settling") or {}
        if ens.get("joint") and ens.get("tip"):
            joint, tip = CellDistribution(**ens["joint"]), CellDistribution(**ens["tip"])
            line += f"  N={joint.members}: joint {joint.short_text()}, tip {tip.short_text()}"
        say(line)
    if summary.get("stage") == "validate":
        say(("valid: ", "green"), f"experiment {summary['experiment']}: {summary['n_designs']} designs, "
            f"{summary['n_scenario_runs']} scenario runs"
            + (f" (each an ensemble of {summary['n_ensemble_members']} members)" if summary.get('n_ensemble_members')
               else "") + f", {summary['n_sweep_values']} sweep values, "
            f"{summary.get('n_sampling_runs', 0)} sampling-study runs; results would go to {summary['would_write']}")
    if summary.get("sampling"):
        say(f"sampling study: {summary['sampling']['runs']} runs -> {summary['sampling']['index']}")
    if summary.get("stage") == "tune":
        st = summary.get("states", {})
        say(f"tuning {summary['tuned_design']} (from {summary['base_design']}): {summary['trials']} trials "
            f"({summary['new_trials']} new, {summary['resumed_interrupted']} interrupted ones asked again): "
            f"{st.get('complete', 0)} complete, {st.get('pruned', 0)} pruned, {st.get('failed', 0)} failed")
        for r in summary.get("per_rows", []):
            keys = [k for k in r if k in ("beam_mass_pct", "I_z_pct")] or [next(iter(r))]
            val = "-" if r.get("objective_ms") is None else f"{r['objective_ms']:.1f} ms"
            w = ", ".join(f"{k[2:].split('.', 1)[-1]} = {v:g}" for k, v in r.items() if k.startswith("w:"))
            say(f"  {' / '.join(f'{k} {r[k]:g}' for k in keys):<28} {r['trials']} trials "
                f"({r['complete']} complete, {r['pruned']} pruned, {r['failed']} failed)  best {val:>10}  {w}"
                + ("  <- best" if r.get("best") else "") + ("  <- best head time" if r.get("best_head") else ""))
        if summary.get("per"):
            say(f"per-{summary['per']} summary: {', '.join(summary['files'].values())}")
        for r in summary.get("trial_rows", []):
            vals = ", ".join(f"{k.split('.', 1)[-1]} = {v:g}" for k, v in r["values"].items())
            val = "-" if r["value"] is None else f"{r['value']:.1f} ms"
            say(f"  trial {r['number']:>3} {r['state']:<8} {val:>10}  {vals}"
                + (f"  gamma {fmt(r['gamma'])}" if r.get("gamma") is not None else "")
                + (f", {r['solver_warnings']} solver-accuracy warnings" if r.get("solver_warnings") else "")
                + (f"  ({r['reason']})" if r.get("reason") else ""))
        best = summary.get("best")
        if summary.get("per"):
            pass
        elif best is None:
            say(("no trial completed", "red"), ": no tuned design")
        else:
            ref = summary.get("thesis_objective_ms")
            say(("best", "green"), f": trial {best['number']}, objective {best['value']:.1f} ms"
                + (f" (the thesis's measured times give {ref:.0f} ms)" if ref is not None else "") + ", "
                + ", ".join(f"{k} = {v:g}" for k, v in best["values"].items())
                + f"; snippet {summary['files'].get('tuned.yaml')}")
    if "passed" in summary:
        if summary.get("updated"):
            say(("baseline written", "green"), f": {summary['updated']} ({summary.get('n_produced', 0)} values)")
        else:
            say(("check passed", "green") if summary["passed"] else ("check FAILED", "red"),
                f" ({summary.get('n_compared', 0)} of {summary.get('n_produced', 0)} values compared"
                f" with {summary.get('baseline')}"
                + (f"; {summary['n_judged']} nominal values of controllers that differ from the baseline's judged "
                   "by their ensembles" if summary.get("n_judged") else "") + ")")
        for f in summary.get("failures", []):
            say(f"  {f}")
    if summary.get("out_dir"):
        say(f"results in {summary['out_dir']}" +
            (f" ({summary['wall_time_s']:.1f} s)" if "wall_time_s" in summary else ""))
