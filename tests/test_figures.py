"""Tests of the report figure jobs (gantry.reports.figures): planning, drawing, reuse of unchanged figures."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

from gantry.reports.figure_hooks import response_jobs
from gantry.reports.figure_job import FigureJob
from gantry.reports.figures import (draw_figure, figure_is_current, figure_jobs, figure_key,
                                    settling_bars_figure)
from gantry.reports.writer import TableSpec

ROWS = [{"controller": "LTI", "head": h, "joint_ms": 380.0 + i, "tip_ms": 381.0, "joint_ms_thesis": 372,
         "tip_ms_thesis": 371} for i, h in enumerate(("0.2", "0.4", "0.6", "moving"))]


def _bars() -> FigureJob:
    return figure_jobs("4.19", out=None, tables={"4.1": TableSpec("4.1", "t", ROWS)}, experiment=None)[0]


def test_jobs_are_picklable_and_draw_png_and_svg(tmp_path):
    job = _bars()
    assert job.stem == "fig_4_19_4.1" and job.draw is settling_bars_figure
    job = pickle.loads(pickle.dumps(job))            # what the process executor sends to a worker
    caption, png = draw_figure(job, tmp_path)
    assert png == "figures/fig_4_19_4.1.png" and caption.startswith("Figure 4.19")
    assert (tmp_path / png).stat().st_size > 1000 and (tmp_path / "figures" / "fig_4_19_4.1.svg").exists()
    assert figure_is_current(job, tmp_path, figure_key(job))


def test_unchanged_figure_is_reused_and_a_changed_one_redrawn(tmp_path):
    job = _bars()
    draw_figure(job, tmp_path)
    png = tmp_path / "figures" / "fig_4_19_4.1.png"
    png.write_bytes(b"marker")                       # a redraw would overwrite it
    draw_figure(_bars(), tmp_path)
    assert png.read_bytes() == b"marker"
    rows = [dict(r) for r in ROWS]
    rows[0]["joint_ms"] = 500.0                      # new data -> new key -> redrawn
    changed = figure_jobs("4.19", out=None, tables={"4.1": TableSpec("4.1", "t", rows)}, experiment=None)[0]
    assert figure_key(changed) != figure_key(job) and not figure_is_current(changed, tmp_path, figure_key(changed))
    draw_figure(changed, tmp_path)
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_response_pages_key_on_the_trace_arrays_not_the_npz_bytes(tmp_path):
    import json

    from gantry.io.results import write_json, write_npz

    scen = tmp_path / "scenarios"
    rows = []
    for k in range(5):
        sid = f"s{k}"
        write_npz(scen / f"{sid}.traces.npz", t=np.linspace(0, 1, 11), e_J=np.full(11, 1e-6 * k))
        rows.append({"id": sid, "settling": {"joint": {"settled": True, "time_ms": 100.0 + k},
                                             "tip": {"settled": False, "time_ms": None}}, "sim_wall_time_s": k})
    write_json(scen / "index.json", rows)
    jobs = response_jobs(tmp_path)
    assert [j.stem for j in jobs] == ["fig_responses_1", "fig_responses_2"]   # four scenarios per page
    key = figure_key(jobs[1])
    # rewritten with the same arrays (new zip time stamps) and a new wall time: same key
    write_npz(scen / "s4.traces.npz", t=np.linspace(0, 1, 11), e_J=np.full(11, 4e-6))
    rows[4]["sim_wall_time_s"] = 99
    (scen / "index.json").write_text(json.dumps(rows))
    assert figure_key(response_jobs(tmp_path)[1]) == key
    write_npz(scen / "s4.traces.npz", t=np.linspace(0, 1, 11), e_J=np.full(11, 5e-6))
    assert figure_key(response_jobs(tmp_path)[1]) != key


def test_every_settling_marker_sits_on_the_curve_its_time_was_measured_on():
    # issue 28: "head y settled, 390 ms" was drawn on the raw head-y curve, 26 um outside the band, while
    # the time was that of the offset-removed head y (the tables' head_y column)
    from gantry.reports.canvas import new_figure
    from gantry.reports.responses import error_panel

    t = np.linspace(0.0, 800.0, 801)
    decay = 40.0 * np.exp(-t / 80.0)
    e_J, e_T, e_H = decay, decay - 20.0, decay - 30.9        # tip and head end 20 / 30.9 um off the joint
    settling = {"joint": 300.0, "tip": 310.0, "tip_raw": None, "head_y": 390.0, "head_y_raw": None}
    ax = new_figure(figsize=(6, 3)).subplots()
    error_panel(ax, t, e_J, e_T, tip_offset_um=20.0, t_motion_ms=250.0, settling=settling, e_H_um=e_H,
                head_offset_um=30.9)
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    curve_of = {"joint": "joint e_J", "tip (offset removed)": "tip e_T, offset y_T - y_J = +20.0 µm removed",
                "head y (offset removed)": "head e_H (y), offset y_H - y_J = +30.9 µm removed"}
    for name, curve in curve_of.items():
        (marker,) = [ln for lab, ln in lines.items() if lab.startswith(f"{name} settled, ")]
        x, y = marker.get_xdata()[0], marker.get_ydata()[0]
        cx, cy = lines[curve].get_xdata(), lines[curve].get_ydata()
        assert y == np.interp(x, cx, cy), name
        assert abs(y) <= 10.0 + 1e-9 or name == "joint", (name, y)    # on the curve, inside the band
    head = [ln for lab, ln in lines.items() if lab.startswith("head y (offset removed) settled")][0]
    assert head.get_ydata()[0] == np.interp(390.0, t, e_H + 30.9)
    assert "head y raw not settled" in ax.get_title() and "head y (offset removed) 390 ms" in ax.get_title()


def test_settling_bars_one_color_per_design_and_unsettled_marked_at_the_top():
    # issue 28: repeated colors, gaps for unsettled cells, no panels per design set
    from matplotlib.colors import to_rgb

    from gantry.reports.figures import settling_bars_figure

    rows = [{"controller": "LTI", "head": "moving", "joint_ms": 380.0, "tip_ms": 376.0, "joint_ms_thesis": 363.0,
             "tip_ms_thesis": 438.0},
            {"controller": "GS2", "head": "moving", "joint_ms": None, "tip_ms": None, "joint_ms_thesis": 365.0,
             "tip_ms_thesis": 370.0},
            {"controller": "LTI-tuned", "head": "moving", "joint_ms": 355.0, "tip_ms": 357.0,
             "joint_ms_thesis": 363.0, "tip_ms_thesis": 438.0}]
    fig = settling_bars_figure(rows, "head", "test")
    top, bottom = fig.axes[0], fig.axes[1]
    assert (top.get_title(), bottom.get_title()) == ("thesis weights", "tuned (gantry tune)")
    by_label = {c.get_label(): c.patches[0] for c in top.containers}
    assert to_rgb(by_label["LTI simulated"].get_facecolor()) == to_rgb(by_label["LTI thesis (experiment)"].get_facecolor())
    assert to_rgb(by_label["LTI simulated"].get_facecolor()) != to_rgb(by_label["GS2 simulated"].get_facecolor())
    gs2 = by_label["GS2 simulated"]
    assert gs2.get_height() == pytest.approx(1.12 * 438.0)                 # at the top of the axis, not a gap
    assert [t.get_text() for t in top.texts] == ["n.s."]
    assert "n.s. = not settled" in fig._suptitle.get_text()
    nothing = settling_bars_figure([dict(rows[1])], "head", "empty")
    assert "no simulated run settled" in nothing._suptitle.get_text()
