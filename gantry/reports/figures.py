"""Report figures (PNG and SVG): bar charts in the style of Figures 4.19, 4.20, 5.2, and hooks for
the design (Figure 4.2/4.9) and response (Figures 4.3-4.18) plots of the other modules.

A report's figures are planned as :class:`FigureJob` records (:func:`figure_jobs`): a top-level
drawing function and its picklable arguments, so the runner can draw them in parallel through its
executor. :func:`draw_figure` reuses the files of a figure whose inputs (arguments, the data files
it is drawn from, the plotting code and the matplotlib version) have not changed since it was
drawn: a rerun with unchanged results redraws nothing.
"""

from __future__ import annotations

import hashlib
from pathlib import Path
from typing import Any

import numpy as np

from gantry.analysis.distribution import summarize, worst_of
from gantry.io.results import result_dir
from gantry.reports import figure_hooks
from gantry.reports.canvas import UM, figure_bytes, new_figure
from gantry.reports.columns import WEIGHT_PREFIX
from gantry.reports.figure_job import FigureJob


def _file_digest(path: str) -> bytes:
    p = Path(path)
    if p.suffix == ".npz":  # the zip members carry time stamps: hash the arrays
        h = hashlib.sha256()
        with np.load(p) as z:
            for name in sorted(z.files):
                h.update(name.encode())
                h.update(np.ascontiguousarray(z[name]).tobytes())
        return h.digest()
    return hashlib.sha256(p.read_bytes()).digest()


def figure_key(job: FigureJob) -> str:
    """Cache key of a figure: its stem, drawing function, arguments, input files, plotting code, matplotlib."""
    from gantry.provenance import source_fingerprint

    h = hashlib.sha256()
    from importlib.metadata import version

    for part in (job.stem, job.caption, f"{job.draw.__module__}.{job.draw.__qualname__}", repr(job.args),
                 version("matplotlib"), source_fingerprint(("reports", "designs/lti_analysis.py"))):
        h.update(part.encode())
    for path in job.inputs:
        h.update(_file_digest(path))
    return h.hexdigest()[:32]


def _key_file(out: Path, stem: str) -> Path:
    return out / "figures" / f".{stem}.key"


def figure_is_current(job: FigureJob, out: Path, key: str) -> bool:
    """True if ``figures/<stem>.png`` and ``.svg`` exist and were drawn from inputs with this key."""
    kf = _key_file(out, job.stem)
    figdir = out / "figures"
    return (kf.exists() and kf.read_text().strip() == key and (figdir / f"{job.stem}.png").exists()
            and (figdir / f"{job.stem}.svg").exists())


def draw_figure(job: FigureJob, out: Path, key: str | None = None) -> tuple[str, str]:
    """Draw ``job`` (unless current), save PNG and SVG; return (caption, relative PNG path)."""
    from gantry.io.results import atomic_write_text

    key = key or figure_key(job)
    if not figure_is_current(job, out, key):
        if job.writes_files:
            figdir = result_dir(out / "figures")
            job.draw(*job.args, figdir / f"{job.stem}.png", figdir / f"{job.stem}.svg")
        else:
            _save(job.draw(*job.args), out, job.stem)
        atomic_write_text(_key_file(out, job.stem), key + "\n")
    return job.caption, f"figures/{job.stem}.png"


def _save(fig, out: Path, stem: str) -> list[str]:
    from gantry.io.results import atomic_write_bytes

    figdir = result_dir(out / "figures")
    paths = []
    for ext in ("png", "svg"):   # atomic, with gantry's temporary names (cleaned if a run is killed)
        atomic_write_bytes(figdir / f"{stem}.{ext}", figure_bytes(fig, ext))
        paths.append(f"figures/{stem}.{ext}")
    return paths


def settling_bars_figure(rows: list[dict], key: str, title: str):
    """Figure 4.19/4.20 style: the worse of joint/tip settling per case, simulated beside the thesis's value.

    One color per design (the thesis's value beside it in the same color, hatched); designs tuned by
    `gantry tune` (ids ``*-tuned``) in their own panel below the thesis-weight designs; a run that did not
    settle is a bar at the top of the axis marked "n.s."; the legend sits outside the data; a figure with no
    computed time says so in its title.
    """
    cases = list(dict.fromkeys(str(r[key]) for r in rows))
    ctrls = list(dict.fromkeys(r["controller"] for r in rows))
    from matplotlib import colormaps

    # one color per design: matplotlib's ten-color cycle, tab20 beyond ten designs
    color = {c: f"C{k}" if len(ctrls) <= 10 else colormaps["tab20"](k % 20) for k, c in enumerate(ctrls)}
    sets = [("thesis weights", [c for c in ctrls if not c.endswith("-tuned")]),
            ("tuned (gantry tune)", [c for c in ctrls if c.endswith("-tuned")])]
    sets = [(name, cs) for name, cs in sets if cs]

    def worse(r: dict | None, a: str, b: str) -> float | None:
        return worst_of((r.get(a), r.get(b))) if r else None

    found = [worse(r, "joint_ms", "tip_ms") for r in rows]
    refs = [worse(r, "joint_ms_thesis", "tip_ms_thesis") for r in rows]
    top = 1.12 * max([v for v in found + refs if v is not None] or [1.0])
    fig = new_figure(figsize=(9, 3.0 * len(sets) + 0.6))
    axes = np.atleast_1d(fig.subplots(len(sets), 1, squeeze=False)[:, 0])
    x = np.arange(len(cases))
    for ax, (set_name, cs) in zip(axes, sets):
        width = 0.8 / max(1, 2 * len(cs))
        for k, c in enumerate(cs):
            sim, ref, unsettled = [], [], []
            for case in cases:
                r = next((r for r in rows if r["controller"] == c and str(r[key]) == case), None)
                v = worse(r, "joint_ms", "tip_ms")
                sim.append(top if (r is not None and v is None) else (np.nan if v is None else v))
                unsettled.append(r is not None and v is None)
                tv = worse(r, "joint_ms_thesis", "tip_ms_thesis")
                ref.append(np.nan if tv is None else tv)
            pos = x + (2 * k) * width
            bars = ax.bar(pos, sim, width, color=color[c], label=f"{c} simulated")
            for b, ns in zip(bars, unsettled):
                if ns:
                    b.set_alpha(0.3)
                    ax.text(b.get_x() + b.get_width() / 2, top, "n.s.", ha="center", va="bottom", fontsize=6,
                            rotation=90)
            ax.bar(pos + width, ref, width, color=color[c], alpha=0.45, hatch="//", edgecolor=color[c],
                   label=f"{c} thesis (experiment)")
        ax.set_xticks(x + width * (len(cs) - 0.5))
        ax.set_xticklabels(cases)
        ax.set_ylim(0, top * 1.1)
        ax.set_ylabel("settling [ms]\n(worse of joint, tip)", fontsize=8)
        ax.set_title(set_name, fontsize=8)
        ax.legend(fontsize=6, ncols=1, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    computed = sum(v is not None for v in found)
    fig.suptitle(title + ("" if computed else ": no simulated run settled (only the thesis's values are drawn)")
                 + ("" if computed == len(found) else f"; n.s. = not settled within the horizon"), fontsize=9)
    return fig


def beam_study_figure(rows: list[dict]):
    """Figure 5.2 style: head y settling time (and joint, tip) against beam mass, one panel per design (the
    thesis's weights, tuned per beam), beside the thesis's reference (:mod:`gantry.reports.beam_reference`);
    a beam whose loop did not settle is a hatched bar at the top marked "n.s."."""
    from gantry.reports.beam_reference import draw_thesis_beam_reference

    designs = list(dict.fromkeys(r.get("controller", "GS2") for r in rows))
    fig = new_figure(figsize=(7.5, 3.0 * len(designs)))
    axes = np.atleast_1d(fig.subplots(len(designs), 1, squeeze=False)[:, 0])
    done = [r.get(k) for r in rows for k in ("head_y_ms", "joint_ms", "tip_ms") if r.get(k) is not None]
    top = max(done, default=1000.0) * 1.08
    for ax, design in zip(axes, designs, strict=True):
        mine = [r for r in rows if r.get("controller", "GS2") == design]
        x = np.arange(len(mine))
        failed = [j for j, r in enumerate(mine) if r.get("design_error")]
        for k, (key, lab) in enumerate((("head_y_ms", "head (y)"), ("joint_ms", "joint"), ("tip_ms", "tip"))):
            pos = x + (k - 1) * 0.27
            vals = [r.get(key) for r in mine]
            ax.bar(pos, [v if v is not None else np.nan for v in vals], 0.27, label=lab, color=f"C{k}")
            unsettled = [j for j, v in enumerate(vals) if v is None and j not in failed]
            if unsettled:
                ax.bar(pos[unsettled], [top] * len(unsettled), 0.27, fill=False, hatch="//", edgecolor=f"C{k}")
                for j in unsettled:
                    ax.text(pos[j], top, "n.s.", ha="center", va="bottom", fontsize=6)
        for j in failed:
            ax.text(x[j], 0.05 * top, "no design", ha="center", va="bottom", fontsize=7, rotation=90)
        ens = [(j, summarize(r["worst_members_ms"])) for j, r in enumerate(mine) if r.get("worst_members_ms")]
        if ens:
            # the ensemble: median [p10-p90] of the worst of joint, tip, head y (unsettled: at the top)
            def at(v: float | None) -> float:
                return top if v is None else min(v, top)
            med = np.array([at(e.median_ms) for _, e in ens])
            p10, p90 = np.array([at(e.p10_ms) for _, e in ens]), np.array([at(e.p90_ms) for _, e in ens])
            ax.errorbar(x[[j for j, _ in ens]] + 0.45, med, yerr=[med - p10, p90 - med], fmt="D", color="k",
                        ms=3, lw=0.8, capsize=2, label="ensemble: worst, median [p10-p90]")
        masses = [float(r["beam_mass_pct"]) for r in mine]
        draw_thesis_beam_reference(ax, masses, x_of=lambda m, masses=masses: masses.index(float(m)))
        ax.set_xticks(x)
        ax.set_xticklabels([f"{r['beam_mass_pct']:g} %" for r in mine])
        ax.set_ylim(0, top * 1.1)
        ax.set_ylabel(f"±10 {UM} settling [ms]")
        tuned = any(k.startswith(WEIGHT_PREFIX) for r in mine for k in r)
        ax.set_title(design + (" (weights tuned per beam)" if tuned else " (one set of weights)"), fontsize=9)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    axes[-1].set_xlabel("beam mass M_B / M_B,0")
    fig.subplots_adjust(hspace=0.45)
    computed = any(r.get("worst_ms") is not None for r in rows)
    fig.suptitle("Figure 5.2 style: beam design study (one GS2 design per beam), simulated"
                 + ("" if computed else ": no beam's loop settled (only the thesis's reference is drawn)"),
                 fontsize=9)
    return fig


def sampling_figure(rows: list[dict]):
    """Settling time (worse of joint and tip) against the sampling time T, one panel per design and
    actuator, one line per discretization method and computation delay ("discrete": the design synthesized
    in discrete time at each T); runs that do not settle are marked at the top of the panel (x: linear loop
    unstable, o: stable but not settled)."""
    from gantry.reports.sampling import METHOD_ORDER, design_of, worst_ms

    ctrls = list(dict.fromkeys(design_of(r) for r in rows))
    acts = list(dict.fromkeys(r["actuator"] for r in rows))
    fig = new_figure(figsize=(2.6 * len(ctrls) + 1, 2.6 * len(acts) + 0.6))
    axes = fig.subplots(len(acts), len(ctrls), squeeze=False, sharex=True, sharey=True)
    settled = [worst_ms(r) for r in rows if worst_ms(r) is not None]
    top = 1.08 * max(settled) if settled else 1.0
    colors = {m: f"C{k}" for k, m in enumerate(METHOD_ORDER)}
    for i, act in enumerate(acts):
        for j, c in enumerate(ctrls):
            ax = axes[i][j]
            sel = [r for r in rows if design_of(r) == c and r["actuator"] == act]
            for m in METHOD_ORDER:
                for d, ls in ((0, "-"), (1, "--")):
                    pts = sorted((r["T_ms"], r) for r in sel if r["method"] == m and r["delay_samples"] == d)
                    if not pts:
                        continue
                    T = [p[0] for p in pts]
                    y = [worst_ms(p[1]) if worst_ms(p[1]) is not None else np.nan for p in pts]
                    ax.plot(T, y, ls, color=colors[m], marker=".", lw=1, label=f"{m}, delay {d}")
                    for t, r in pts:
                        if worst_ms(r) is None:
                            ax.plot([t], [top], "x" if r["status"] in ("unstable", "diverged") else "o",
                                    color=colors[m], mfc="none", ms=5)
            ax.set_xscale("log")
            ax.set_title(f"{c}, {act}", fontsize=8)
            if i == len(acts) - 1:
                ax.set_xlabel("T [ms]")
            if j == 0:
                ax.set_ylabel("settling [ms]")
    axes[0][0].legend(fontsize=6)
    fig.suptitle("Settling time (worse of joint, tip) vs sampling time; top row of markers: not settled "
                 "(x: unstable)", fontsize=9)
    return fig


def figure_jobs(name: str, *, out: Path, tables: dict[str, Any], experiment) -> list[FigureJob]:
    """The figures of the named report figure (see :data:`gantry.reports.figure_hooks.KNOWN`)."""
    jobs: list[FigureJob] = []
    if name in ("4.19", "settling_0_5m"):
        for tid, ttl in (("4.1", "Figure 4.19 style: smooth 0.5 m"), ("4.2", "Figure 4.19 style: bang-bang 0.5 m")):
            if tid in tables and tables[tid].rows:
                jobs.append(FigureJob(f"fig_4_19_{tid}", ttl, settling_bars_figure, (tables[tid].rows, "head", ttl)))
        return jobs
    if name in ("4.20", "settling_distance"):
        for tid, ttl in (("4.3", "Figure 4.20 style: smooth, by distance"),
                         ("4.4", "Figure 4.20 style: bang-bang, by distance")):
            if tid in tables and tables[tid].rows:
                jobs.append(FigureJob(f"fig_4_20_{tid}", ttl, settling_bars_figure,
                                      (tables[tid].rows, "distance_mm", ttl)))
        return jobs
    if name == "ensembles":
        from gantry.reports.ensemble_figure import ensemble_figure

        for tid, key in (("4.1", "head"), ("4.2", "head"), ("4.3", "distance_mm"), ("4.4", "distance_mm")):
            rows = tables[tid].rows if tid in tables else []
            if any(r.get("joint_members_ms") for r in rows):
                ttl = f"Table {tid}"
                jobs.append(FigureJob(f"fig_ensemble_{tid.replace('.', '_')}", f"{ttl}: settling-time distributions",
                                      ensemble_figure, (rows, key, ttl)))
        return jobs
    if name == "tornado":          # drawn from the table ensemble_sensitivity (list it in the experiment's tables)
        from gantry.reports.ensemble_figure import tornado_figure

        rows = tables["ensemble_sensitivity"].rows if "ensemble_sensitivity" in tables else []
        for ctrl in dict.fromkeys(r["controller"] for r in rows):
            jobs.append(FigureJob(f"fig_tornado_{ctrl}", f"{ctrl}: sensitivity of the 0.5 m settling times",
                                  tornado_figure, (rows, ctrl)))
        return jobs
    if name == "sampling":
        from gantry.reports.sampling import load_study

        study = load_study(out)
        if study and study["rows"]:
            jobs.append(FigureJob("fig_sampling", "Settling time vs sampling time per discretization method",
                                  sampling_figure, (study["rows"],)))
        return jobs
    if name == "5.2":
        if "5.3" in tables and tables["5.3"].rows:
            jobs.append(FigureJob("fig_5_2", "Figure 5.2 style: settling time vs beam mass", beam_study_figure,
                                  (tables["5.3"].rows,)))
        return jobs
    return figure_hooks.jobs(name, out=out, experiment=experiment)


def make_figure(name: str, *, out: Path, tables: dict[str, Any], experiment) -> list[tuple[str, str]]:
    """Make the named figure in this process; return (caption, relative path) pairs for report.md."""
    return [draw_figure(job, out) for job in figure_jobs(name, out=out, tables=tables, experiment=experiment)]
