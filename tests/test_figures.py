"""Tests of the report figure jobs (gantry.reports.figures): planning, drawing, reuse of unchanged figures."""

from __future__ import annotations

import pickle

import numpy as np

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
