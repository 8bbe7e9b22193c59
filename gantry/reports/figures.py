"""Report figures (PNG and SVG): bar charts in the style of Figures 4.19, 4.20, 5.2, and hooks for
the design (Figure 4.2/4.9) and response (Figures 4.3-4.18) plots of the other modules."""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from gantry.io.results import atomic_write_bytes  # noqa: E402


def _save(fig, out: Path, stem: str) -> list[str]:
    figdir = out / "figures"
    figdir.mkdir(parents=True, exist_ok=True)
    paths = []
    for ext in ("png", "svg"):
        buf = io.BytesIO()   # atomic, with gantry's temporary names (cleaned if a run is killed)
        fig.savefig(buf, format=ext, dpi=120, bbox_inches="tight")
        atomic_write_bytes(figdir / f"{stem}.{ext}", buf.getvalue())
        paths.append(f"figures/{stem}.{ext}")
    plt.close(fig)
    return paths


def settling_bars(table, *, key: str, title: str, out: Path, stem: str) -> list[tuple[str, str]]:
    """Figure 4.19/4.20 style: the worse of joint/tip settling per case, simulated vs thesis."""
    rows = table.rows
    if not rows:
        return []
    cases = []
    for r in rows:
        c = str(r[key])
        if c not in cases:
            cases.append(c)
    ctrls = []
    for r in rows:
        if r["controller"] not in ctrls:
            ctrls.append(r["controller"])
    fig, ax = plt.subplots(figsize=(8, 3.6))
    width = 0.8 / max(1, 2 * len(ctrls))
    x = np.arange(len(cases))
    for k, c in enumerate(ctrls):
        sim, ref = [], []
        for case in cases:
            r = next((r for r in rows if r["controller"] == c and str(r[key]) == case), None)
            vals = [r.get("joint_ms"), r.get("tip_ms")] if r else [None]
            sim.append(max(vals) if r and None not in vals else np.nan)
            tv = [r.get("joint_ms_thesis"), r.get("tip_ms_thesis")] if r else [None]
            ref.append(max(tv) if r and None not in tv else np.nan)
        ax.bar(x + (2 * k) * width, sim, width, label=f"{c} simulated")
        ax.bar(x + (2 * k + 1) * width, ref, width, label=f"{c} thesis (experiment)", alpha=0.5, hatch="//")
    ax.set_xticks(x + width * (len(ctrls) - 0.5))
    ax.set_xticklabels(cases)
    ax.set_ylabel("settling time [ms] (worse of joint, tip)")
    ax.set_title(title)
    ax.legend(fontsize=7, ncols=2)
    paths = _save(fig, out, stem)
    return [(title, paths[0])]


def beam_study_bars(table, *, out: Path) -> list[tuple[str, str]]:
    """Figure 5.2 style: head y settling time (and joint, tip) against beam mass."""
    rows = [r for r in table.rows]
    if not rows:
        return []
    fig, ax = plt.subplots(figsize=(7, 3.4))
    x = np.arange(len(rows))
    for k, (key, lab) in enumerate((("head_y_ms", "head (y)"), ("joint_ms", "joint"), ("tip_ms", "tip"))):
        vals = [r.get(key) if r.get(key) is not None else np.nan for r in rows]
        ax.bar(x + (k - 1) * 0.27, vals, 0.27, label=lab)
    ax.set_xticks(x)
    ax.set_xticklabels([f"{r['beam_mass_pct']:g} %" for r in rows])
    ax.set_xlabel("beam mass M_B / M_B,0")
    ax.set_ylabel("+-10 um settling time [ms]")
    ax.set_title("Figure 5.2 style: beam design study (GS2 per beam), simulated")
    ax.legend(fontsize=8)
    paths = _save(fig, out, "fig_5_2")
    return [("Figure 5.2 style: settling time vs beam mass", paths[0])]


def make_figure(name: str, *, out: Path, tables: dict[str, Any], experiment) -> list[tuple[str, str]]:
    """Make the named figure; return (caption, relative path) pairs for report.md."""
    if name in ("4.19", "settling_0_5m"):
        made = []
        for tid, ttl in (("4.1", "Figure 4.19 style: smooth 0.5 m"), ("4.2", "Figure 4.19 style: bang-bang 0.5 m")):
            if tid in tables:
                made += settling_bars(tables[tid], key="head", title=ttl, out=out, stem=f"fig_4_19_{tid}")
        return made
    if name in ("4.20", "settling_distance"):
        made = []
        for tid, ttl in (("4.3", "Figure 4.20 style: smooth, by distance"),
                         ("4.4", "Figure 4.20 style: bang-bang, by distance")):
            if tid in tables:
                made += settling_bars(tables[tid], key="distance_mm", title=ttl, out=out, stem=f"fig_4_20_{tid}")
        return made
    if name == "5.2" and "5.3" in tables:
        return beam_study_bars(tables["5.3"], out=out)
    from gantry.reports import figure_hooks

    return figure_hooks.make(name, out=out, tables=tables, experiment=experiment, save=_save)
