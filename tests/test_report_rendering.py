"""How report.md and the response figure show results (gantry.reports.columns, writer, responses).

References: the expected strings are written out by hand from the rules of docs/report.md (units from the
key, one format per quantity, two distinct marks), and the figure's curves are compared with the trace
arrays they are drawn from.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gantry.reference import thesis_tables
from gantry.reports.columns import NOT_APPLICABLE, NOT_SETTLED, cell, format_value, header, heading, prose
from gantry.reports.writer import TableSpec, markdown_table, write_markdown


@pytest.mark.parametrize("key, text", [
    ("joint_ms", "joint [ms]"), ("joint_ms_thesis", "joint (thesis) [ms]"),
    ("joint_ms_diff", "joint (sim − thesis) [ms]"), ("joint_ms_prev", "joint (previous) [ms]"),
    ("tip_offset_um", "tip_offset [µm]"), ("peak_error_mm", "peak_error [mm]"), ("distance_mm", "distance [mm]"),
    ("omega", "omega [rad/s]"), ("omega_thesis", "omega (thesis) [rad/s]"), ("omega_3", "omega_3 [rad/s]"),
    ("a_max", "a_max [m/s²]"), ("c1", "c1 [1/√kg]"), ("peak_force_N", "peak_force [N]"),
    ("beam_mass_pct", "beam_mass [%]"), ("b_cm_thesis", "b (thesis) [cm]"), ("zeta", "zeta"),
    ("controller", "controller"), ("T_s_ms_at_thesis_params", "T_s at the thesis's (a_max, v_max) [ms]"),
    ("w:W_d1", "weight W_d1"), ("w:omega", "weight omega [rad/s]")])
def test_headers_carry_units(key, text):
    assert header(key) == text


@pytest.mark.parametrize("key, value, text", [
    ("joint_ms", 390.5923559, "390.6"), ("joint_ms_diff", 18.5923, "+18.6"), ("tip_ms_diff", -44.18, "-44.2"),
    ("joint_ms_thesis", 372, "372"), ("c1_thesis", 0.1534, "0.1534"), ("tip_offset_um", 48.79912, "48.8"),
    ("peak_error_mm", 29.81234, "29.81"), ("peak_force_N", 984.4, "984"), ("t_r", 1e-7, "1e-07"),
    ("variable_bound", 1e8, "1e+08"), ("omega", 579.41234, "579.41"), ("T_ms", 0.05, "0.05"),
    ("best", True, "yes"), ("type", "smooth", "smooth")])
def test_one_format_per_quantity(key, value, text):
    assert format_value(value, key) == text


def test_not_settled_and_not_applicable_are_distinct():
    unsettled = ("tip_raw_ms", "head_x_ms")
    row = {"tip_raw_ms": None, "joint_ms_thesis": None}      # head_x_ms absent: a fixed head has no x move
    assert cell(row, "tip_raw_ms", unsettled) == NOT_SETTLED
    assert cell(row, "head_x_ms", unsettled) == NOT_APPLICABLE
    assert cell(row, "joint_ms_thesis", unsettled) == NOT_APPLICABLE
    assert NOT_SETTLED != NOT_APPLICABLE


def _scenario_row(sid, head, tip_raw_settled, head_x):
    st = lambda ok, ms: {"settled": ok, "time_ms": ms if ok else None, "reason": "settled" if ok else "outside"}  # noqa: E731
    row = {"id": sid, "controller": "LTI", "tables": ["4.1"], "distance_mm": 500.0, "type": "smooth", "head": head,
           "settling": {"joint": st(True, 390.59), "tip": st(True, 390.24), "tip_raw": st(tip_raw_settled, 401.0),
                        "head_y": st(False, None)},
           "metrics": {"tip_offset_um": 48.799, "final_error_um": 4.3831, "peak_error_motion_mm": 29.812,
                       "limit_hit": True}}
    if head_x is not None:
        row["settling"]["head_x"] = st(True, head_x)
    return row


def test_settling_table_marks_and_units(tmp_path):
    from gantry.io.results import write_json
    from gantry.runner.tables import TABLES

    write_json(tmp_path / "designs" / "index.json", [{"id": "LTI", "type": "LTI"}])
    write_json(tmp_path / "scenarios" / "index.json", [_scenario_row("LTI-500mm-smooth-0.2", "0.2", False, None),
                                                       _scenario_row("LTI-500mm-smooth-moving", "moving", True, 276.48)])
    spec = TABLES["4.1"](None, {"out_dir": tmp_path})
    md = markdown_table(spec).splitlines()
    head = [h.strip() for h in md[0].strip("|").split("|")]
    cols = {h: i for i, h in enumerate(head)}
    fixed = [c.strip() for c in md[2].strip("|").split("|")]
    moving = [c.strip() for c in md[3].strip("|").split("|")]
    assert "joint [ms]" in cols and "joint (thesis) [ms]" in cols and "tip_offset [µm]" in cols
    ref = thesis_tables()["table_4_1"]["LTI"]["0.2"][0]                         # printed, head at 0.2 m
    assert fixed[cols["joint [ms]"]] == "390.6" and fixed[cols["joint (thesis) [ms]"]] == f"{ref:g}"
    assert fixed[cols["joint (sim − thesis) [ms]"]] == f"{390.59 - ref:+.1f}"
    assert fixed[cols["tip_raw [ms]"]] == NOT_SETTLED and moving[cols["tip_raw [ms]"]] == "401.0"
    assert fixed[cols["head_x [ms]"]] == NOT_APPLICABLE and moving[cols["head_x [ms]"]] == "276.5"
    assert fixed[cols["head_y (offset removed) [ms]"]] == NOT_SETTLED
    # the machine-readable rows keep the unrounded values and None for both kinds
    assert spec.rows[0]["joint_ms"] == 390.59 and spec.rows[0]["tip_raw_ms"] is None and "head_x_ms" not in spec.rows[0]


def test_headings_and_prose(tmp_path):
    assert heading("4.1", "+-10 um settling times [ms]") == "Table 4.1: ±10 µm settling times [ms]"
    assert heading("A.1", "Shear") == "Table A.1: Shear"
    assert heading("eig", "Bending frequencies") == "Bending frequencies"          # no internal id as a title
    assert prose("1 um encoders, +-10 um; `tip_offset_um` and `+-1`") == "1 µm encoders, ±10 µm; `tip_offset_um` and `+-1`"
    assert prose("maximum, sum, 80 um/s") == "maximum, sum, 80 µm/s"
    tables = [TableSpec("eig", "Bending frequencies", [{"x_H": 0.2}]),
              TableSpec("gamma", "L2-gain bounds", [{"gamma": 1.67}], notes="+-10 um")]
    text = write_markdown(tmp_path, "r", tables).read_text(encoding="utf-8")
    assert "## Bending frequencies" in text and "## L2-gain bounds" in text and "Table eig" not in text
    assert "±10 µm" in text and "+-10 um" not in text and NOT_SETTLED in text and NOT_APPLICABLE in text


def test_response_figure_draws_raw_and_offset_removed_tip(tmp_path):
    from gantry.io.results import write_json, write_npz
    from gantry.reports.figure_hooks import response_jobs

    t = np.linspace(0.0, 0.8, 801)
    e_J = 1e-6 * np.where(t < 0.39, 50.0, 5.0)
    e_T = e_J - 48.8e-6                                   # the raw tip sits 48.8 µm below: outside the corridor
    write_npz(tmp_path / "scenarios" / "s.traces.npz", t=t, e_J=e_J, e_T=e_T, e_H=e_J)
    write_json(tmp_path / "scenarios" / "index.json", [{
        "id": "s", "metrics": {"tip_offset_um": 48.8}, "info": {"motion_duration": 0.3233},
        "settling": {"joint": {"settled": True, "time_ms": 390.0}, "tip": {"settled": True, "time_ms": 391.0},
                     "tip_raw": {"settled": False, "time_ms": None}, "head_y": {"settled": False, "time_ms": None}}}])
    job = response_jobs(tmp_path)[0]
    fig = job.draw(*job.args)
    ax = fig.axes[0]
    labels = ax.get_legend_handles_labels()[1]
    assert "±10 µm corridor" in labels and "tip e_T, raw" in labels and "end of motion, 323 ms" in labels
    assert "joint settled, 390 ms" in labels and "tip (offset removed) settled, 391 ms" in labels
    assert not any("raw settled" in lab for lab in labels)                    # the raw tip did not settle
    lines = {ln.get_label(): ln for ln in ax.get_lines()}
    removed = next(ln for lab, ln in lines.items() if lab.startswith("tip e_T, offset"))
    np.testing.assert_allclose(removed.get_ydata(), e_T * 1e6 + 48.8, atol=1e-9)   # µm, offset removed
    np.testing.assert_allclose(lines["tip e_T, raw"].get_ydata(), e_T * 1e6, atol=1e-9)
    title = ax.get_title()
    assert "joint 390 ms" in title and "tip (offset removed) 391 ms" in title and "tip raw not settled" in title
    assert ax.get_ylabel() == "position error [µm]"
    # the settling marker sits on its curve at the settling instant
    marker = lines["joint settled, 390 ms"]
    assert marker.get_xdata()[0] == 390.0 and marker.get_ydata()[0] == pytest.approx(np.interp(390.0, t * 1e3, e_J * 1e6))


def test_drawing_never_selects_a_matplotlib_backend(tmp_path):
    # reference: a fresh interpreter; gantry draws and saves a figure without importing pyplot
    code = (
        "import sys, matplotlib\n"
        "before = matplotlib.rcParams._get_backend_or_none()\n"
        "from gantry.reports.figures import settling_bars_figure\n"
        "from gantry.reports.canvas import save_figure\n"
        "fig = settling_bars_figure([{'controller': 'LTI', 'head': 'moving', 'joint_ms': 1.0, 'tip_ms': 2.0}], "
        "'head', 't')\n"
        f"save_figure(fig, {str(tmp_path / 'f.png')!r})\n"
        "assert 'matplotlib.pyplot' not in sys.modules, 'pyplot imported'\n"
        "assert matplotlib.rcParams._get_backend_or_none() == before, 'backend changed'\n")
    subprocess.run([sys.executable, "-c", code], check=True, timeout=120)
    assert (tmp_path / "f.png").read_bytes()[:4] == b"\x89PNG"
    src = Path(__file__).resolve().parent.parent / "gantry"
    assert not [p for p in src.rglob("*.py") if "matplotlib.use(" in p.read_text(encoding="utf-8")]


def test_a_column_without_any_value_is_not_shown_but_an_unsettled_one_is():
    # issue 28: an LTI-only report carried nine GS-only gamma columns full of n/a
    from gantry.reports.writer import TableSpec, markdown_table

    spec = TableSpec("t", "t", [{"controller": "LTI", "gamma": 2.97, "dense_max_eig": None, "joint_ms": None},
                                {"controller": "LTI-1.67", "gamma": 1.67, "joint_ms": None}],
                     ["controller", "gamma", "dense_max_eig", "joint_ms"], unsettled=("joint_ms",))
    assert spec.shown_columns == ["controller", "gamma", "joint_ms"]
    text = markdown_table(spec)
    assert "dense_max_eig" not in text and text.count("not settled") == 2
    assert spec.display_columns == ["controller", "gamma", "dense_max_eig", "joint_ms"]   # the CSV keeps it


def test_the_gamma_note_explains_only_the_columns_shown():
    # issue 28: an LTI-only report explained GS-only columns (reference: the rows given)
    from gantry.runner.tables import GAMMA_NOTES, _gamma_notes

    lti = [{"controller": "LTI", "type": "LTI", "gamma": 2.97, "verified_norm": 2.94, "dense_max_eig": None}]
    text = _gamma_notes(lti)
    assert "GS" not in text.replace("(LTI", "") and "verified_norm" in text and "dense_max_eig" not in text
    gs = lti + [{"controller": "GS2", "type": "GS2", "gamma": 4.9, "dense_max_eig": -2e-3}]
    text = _gamma_notes(gs)
    assert GAMMA_NOTES["gamma (GS)"] in text and GAMMA_NOTES["dense_max_eig"] in text
    assert GAMMA_NOTES["frozen_norm_max"] not in text
