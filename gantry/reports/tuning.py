"""Figures of a tuning study: convergence (objective per trial, best so far) and slices (objective vs each weight).

Drawn with :class:`matplotlib.figure.Figure` (no pyplot, no global backend), written atomically.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Mapping, Sequence

from gantry.reports.canvas import save_figure

__all__ = ["convergence_figure", "slice_figure", "per_sweep_figure"]

_MARK = {"complete": ("o", "C0", "complete"), "pruned": ("x", "C1", "pruned (first run unsettled)"),
         "failed": ("v", "C3", "failed (design did not pass its checks)")}


def _plotted(rows: Sequence[Mapping[str, Any]], ceiling: float) -> list[tuple[Mapping[str, Any], float]]:
    """(row, y) of every trial: failed trials (no value) are drawn at the top of the axis."""
    return [(r, float(r["value"]) if r.get("value") is not None else ceiling) for r in rows
            if r.get("state") in _MARK]


def _ceiling(rows: Sequence[Mapping[str, Any]]) -> float:
    vals = [float(r["value"]) for r in rows if r.get("value") is not None]
    return 1.1 * max(vals) if vals else 1.0


def convergence_figure(rows: Sequence[Mapping[str, Any]], path: Path, *, title: str,
                       reference_ms: float | None = None) -> Path:
    """Objective of each trial and the best complete trial so far; ``reference_ms``: a horizontal line
    (e.g. the thesis's measured settling time of the worst objective run)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 4.0))
    ax = fig.add_subplot()
    top = _ceiling(rows)
    for state, (marker, color, label) in _MARK.items():
        pts = [(r["number"], y) for r, y in _plotted(rows, top) if r["state"] == state]
        if pts:
            ax.scatter([p[0] for p in pts], [p[1] for p in pts], marker=marker, color=color, label=label, zorder=3)
    best, xs, ys = None, [], []
    for r in sorted(rows, key=lambda r: r["number"]):
        if r.get("state") == "complete" and (best is None or r["value"] < best):
            best = float(r["value"])
        if best is not None:
            xs.append(r["number"])
            ys.append(best)
    if xs:
        ax.step(xs, ys, where="post", color="k", label="best so far")
    if reference_ms is not None:
        ax.axhline(reference_ms, color="0.5", ls="--", label=f"thesis {reference_ms:g} ms")
    ax.set_yscale("log")
    ax.set_xlabel("trial")
    ax.set_ylabel("objective [ms] (log scale)")
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    return save_figure(fig, path, dpi=110, tight=False)


def slice_figure(rows: Sequence[Mapping[str, Any]], parameters: Sequence[tuple[str, bool]], path: Path, *,
                 title: str, reference_ms: float | None = None) -> Path:
    """Objective against each tuned weight (``parameters``: (path, log scale)), one panel each."""
    from matplotlib.figure import Figure

    n = max(1, len(parameters))
    fig = Figure(figsize=(3.6 * n, 3.6))
    top = _ceiling(rows)
    for k, (name, log) in enumerate(parameters):
        ax = fig.add_subplot(1, n, k + 1)
        for state, (marker, color, label) in _MARK.items():
            pts = [(r["values"][name], y) for r, y in _plotted(rows, top) if r["state"] == state and
                   name in (r.get("values") or {})]
            if pts:
                ax.scatter([p[0] for p in pts], [p[1] for p in pts], marker=marker, color=color, label=label)
        if reference_ms is not None:
            ax.axhline(reference_ms, color="0.5", ls="--", label=f"thesis {reference_ms:g} ms")
        if log:
            ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(name)
        if k == 0:
            ax.set_ylabel("objective [ms]")
            ax.legend(fontsize=7)
        ax.grid(True, alpha=0.3)
    fig.suptitle(title)
    fig.tight_layout()
    return save_figure(fig, path, dpi=110, tight=False)


def per_sweep_figure(rows: Sequence[Mapping[str, Any]], path: Path, *, title: str) -> Path:
    """Figure 5.2 style: settling times of each beam's best tuned trial against the beam mass, beside the
    thesis's reference (:mod:`gantry.reports.beam_reference`); a beam without a settled trial is marked at
    the top of the axis."""
    from matplotlib.figure import Figure

    from gantry.reports.beam_reference import draw_thesis_beam_reference, thesis_beam_reference

    fig = Figure(figsize=(7.0, 4.0))
    ax = fig.add_subplot()
    rows = sorted(rows, key=lambda r: -float(r["beam_mass_pct"]))
    x = [float(r["beam_mass_pct"]) for r in rows]
    vals = [v for r in rows for v in (r.get("head_y_ms"), r.get("joint_ms"), r.get("tip_ms")) if v is not None]
    top = 1.08 * max(vals + list(thesis_beam_reference()[0].values()) + [1.0])
    for key, label, marker in (("head_y_ms", "head y", "o"), ("joint_ms", "joint", "s"),
                               ("tip_ms", "tip (offset removed)", "^")):
        y = [float(r[key]) if r.get(key) is not None else float("nan") for r in rows]
        ax.plot(x, y, marker=marker, lw=1.5 if key == "head_y_ms" else 0.8, label=label)
    miss = [xi for xi, r in zip(x, rows) if not r.get("settled")]
    if miss:
        ax.scatter(miss, [top] * len(miss), marker="x", color="C3", zorder=3, label="no settled trial")
    draw_thesis_beam_reference(ax, x)
    for r in rows:
        if r.get("best_head"):
            ax.scatter([float(r["beam_mass_pct"])], [float(r["head_y_ms"])], s=160, facecolors="none",
                       edgecolors="k", zorder=4, label="best beam by head settling (ours)")
        if r.get("best"):
            ax.scatter([float(r["beam_mass_pct"])], [float(r["objective_ms"])], s=220, marker="s",
                       facecolors="none", edgecolors="0.3", zorder=4, label="best beam by the objective (ours)")
    ax.set_xlim(max(x) + 5, min(x) - 5)
    ax.set_xlabel("beam mass M_B / M_B,0 [%]")
    ax.set_ylabel("±10 um settling time [ms]")
    ax.set_title(title, fontsize=9)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return save_figure(fig, path, dpi=110, tight=False)
