"""The settling-time distributions of a table's cells: one box per cell, the thesis's measurement marked.

For Tables 4.1-4.4 of an experiment with ``simulation.ensemble`` (docs/uncertainty.md): two panels (joint,
tip), one box per cell (controller x head or distance) over the members that settled (whiskers at p10 and
p90, the box from p25 to p75, the median as a line), the nominal run as a dot, the thesis's measured time
as a red diamond, and members that did not settle within the horizon as x marks above the boxes with
their count in the label.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from gantry.reports.canvas import UM, new_figure


def _label(row: dict[str, Any], key: str) -> str:
    case = row[key]
    return f"{row['controller']}\n{case if key == 'head' else f'{float(case):g} mm'}"


def ensemble_figure(rows: list[dict[str, Any]], key: str, title: str) -> Any:
    """One figure of a settling table's ensemble cells (``rows`` of Table 4.x with ``<part>_members_ms``)."""
    rows = [r for r in rows if r.get("joint_members_ms")]
    fig = new_figure(figsize=(max(6.0, 0.55 * len(rows) + 2.0), 6.4))
    axes = fig.subplots(2, 1, sharex=True)
    x = np.arange(1, len(rows) + 1)
    for ax, part in zip(axes, ("joint", "tip")):
        settled = [[t for t in r.get(f"{part}_members_ms", []) if t is not None] for r in rows]
        top = max((max(s) for s in settled if s), default=1.0)
        top = max(top, max((r.get(f"{part}_ms_thesis") or 0.0) for r in rows)) * 1.06
        keep = [i for i, s in enumerate(settled) if s]
        if keep:
            ax.boxplot([settled[i] for i in keep], positions=x[keep], widths=0.55, whis=(10, 90), showfliers=False,
                       medianprops={"color": "C0"})
        for i, r in enumerate(rows):
            n_out = sum(t is None for t in r.get(f"{part}_members_ms", []))
            if n_out:
                ax.plot([x[i]], [top], "x", color="C3", ms=6)
                ax.annotate(f"{n_out} n.s.", (x[i], top), textcoords="offset points", xytext=(0, 4), ha="center",
                            fontsize=6, color="C3")
            nominal = r.get(f"{part}_ms")
            if nominal is not None:
                ax.plot([x[i]], [nominal], "o", color="k", ms=3, label="nominal run" if i == 0 else None)
            thesis = r.get(f"{part}_ms_thesis")
            if thesis is not None and math.isfinite(thesis):
                ax.plot([x[i]], [thesis], "D", color="C3", ms=5, mfc="none",
                        label="thesis (experiment)" if i == 0 else None)
        ax.set_ylabel(f"{part}: ±10 {UM} settling [ms]")
        ax.set_ylim(top=top * 1.08)
        ax.grid(axis="y", lw=0.3)
    axes[0].legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.005, 1.0))   # outside the data
    axes[1].set_xticks(x)
    axes[1].set_xticklabels([_label(r, key) for r in rows], fontsize=6, rotation=90)
    n = len(rows[0]["joint_members_ms"]) if rows else 0
    fig.suptitle(f"{title}: {n}-member ensembles (box p25-p75, whiskers p10-p90; x: members not settled)",
                 fontsize=9)
    return fig


def tornado_figure(rows: list[dict[str, Any]], controller: str) -> Any:
    """Tornado chart of one design: Spearman's rho of each parameter per 0.5 m table, with its 90 % interval."""
    rows = [r for r in rows if r["controller"] == controller]
    tables = list(dict.fromkeys(r["table"] for r in rows))
    n_par = max((sum(r["table"] == t for r in rows) for t in tables), default=1)
    fig = new_figure(figsize=(4.2 * max(1, len(tables)), 0.32 * n_par + 1.4))
    axes = np.atleast_1d(fig.subplots(1, max(1, len(tables)), sharex=True, squeeze=False)[0])
    for ax, table in zip(axes, tables):
        sel = sorted((r for r in rows if r["table"] == table), key=lambda r: abs(r["rho"]))
        y = np.arange(len(sel))
        from matplotlib.colors import to_rgba

        colors = [to_rgba("C3" if r["rho"] > 0 else "C0", 1.0 if r["resolved"] else 0.35) for r in sel]
        ax.barh(y, [r["rho"] for r in sel], color=colors)
        ax.errorbar([r["rho"] for r in sel], y, xerr=[[r["rho"] - r["rho_low"] for r in sel],
                                                      [r["rho_high"] - r["rho"] for r in sel]],
                    fmt="none", ecolor="k", lw=0.8, capsize=2)
        ax.set_yticks(y)
        ax.set_yticklabels([r["parameter"] for r in sel], fontsize=7)
        ax.axvline(0.0, color="k", lw=0.5)
        ax.set_xlim(-1, 1)
        ax.set_title(f"Table {table} (0.5 m)", fontsize=8)
        ax.set_xlabel("Spearman's rho with the worst settling time", fontsize=7)
    fig.suptitle(f"{controller}: what moves the settling time (red: slower with a larger value; pale: the 90 % "
                 "interval contains 0)", fontsize=8)
    return fig
