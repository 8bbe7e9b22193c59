"""The sampling study end to end (gantry.runner.sampling, experiments/sampling.yaml), on the LTI design.

References: the ordinary scenario stage (the study's T = 0.1 ms, ZOH, no-delay run is the same simulation as
the Table 4.1 moving-head scenario), the discrete design's own verification record, and the study's schema
rules (file, line, field).
"""

from __future__ import annotations

import json
import math
import warnings
from pathlib import Path

import pytest

from gantry.errors import ConfigError
from gantry.io.experiment_loader import load_experiment
from gantry.runner import RunOptions, run

from small_experiments import LTI_DESIGN

STUDY = (
    "sampling:\n  controllers: [LTI]\n  T: [1.0e-4, 5.0e-4]\n  methods: [zoh, tustin]\n  delay_samples: [0, 1]\n"
    "  actuators: [ideal, compensated]\n  horizon: 0.8\n  stability_points: 5\n"
    "  discrete_design: {designs: [LTI], T: [2.0e-3]}\n"
)
EXPERIMENT = (
    f"name: study\ndesigns:\n{LTI_DESIGN}{STUDY}"
    "scenarios:\n  - controllers: [LTI]\n    profiles: [{distance_mm: 500, type: smooth}]\n    heads: [moving]\n"
    "    horizon: 0.8\n    table: \"4.1\"\nsimulation: {mcap: false}\n"
    "tables: [\"4.1\", sampling, sampling_summary, sampling_limit, sampling_designs]\nfigures: [sampling]\n"
)


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    root = tmp_path_factory.mktemp("study")
    path = root / "study.yaml"
    path.write_text(EXPERIMENT)
    out = root / "results"
    with warnings.catch_warnings():  # solver accuracy notes of the discrete synthesis, scheduling clamps ...
        warnings.simplefilter("ignore")
        run(path, RunOptions(results_root=out))
    return out / "study", json.loads((out / "study" / "sampling" / "index.json").read_text())


def test_every_run_is_computed_or_marked(study):
    _, idx = study
    rows = idx["rows"]
    # 1 controller x 2 T x 2 methods + 1 discrete design, x 2 delays x 2 actuators
    assert len(rows) == (4 + 1) * 4
    for r in rows:
        assert r["status"] in ("settled", "not settled", "unstable", "diverged")
        assert math.isfinite(r["rho"]) and r["rho"] > 0
        if r["status"] == "settled":
            assert r["joint_ms"] > 0 and r["tip_ms"] > 0 and r["peak_error_mm"] > 0
            assert r["result"] == "settled"
        else:
            assert f"rho = {r['rho']:.4f}" in r["result"]
        if r["status"] == "unstable":
            assert r["rho"] >= 1.0
    # the step of the integrator is the same at every T: n_sub scales with T
    assert {r["n_sub"] for r in rows if r["T_ms"] == 0.5} == {20}


def test_study_at_the_thesis_rate_is_the_scenario_run(study):
    # the study's T = 0.1 ms / ZOH / no delay / compensated run and the Table 4.1 scenario are the same simulation
    out, idx = study
    scen = {s["id"]: s for s in json.loads((out / "scenarios" / "index.json").read_text())}["LTI-500mm-smooth-moving"]
    row = next(r for r in idx["rows"] if r["controller"] == "LTI" and r["T_ms"] == 0.1 and r["method"] == "zoh"
               and r["delay_samples"] == 0 and r["actuator"] == "compensated")
    assert row["joint_ms"] == pytest.approx(scen["settling"]["joint"]["time_ms"], abs=1e-9)
    assert row["tip_ms"] == pytest.approx(scen["settling"]["tip"]["time_ms"], abs=1e-9)


def test_inner_loop_limits_the_compensated_drive(study):
    # the digital inner loop (3.5) alone is unstable under ZOH at 0.5 ms (the belt drive's pole-zero
    # cancellation at alpha = 2000 rad/s needs more than 2 kHz); the trapezoidal inner loop is stable there
    _, idx = study
    get = lambda m, a: next(r for r in idx["rows"] if r["controller"] == "LTI" and r["T_ms"] == 0.5  # noqa: E731
                            and r["method"] == m and r["delay_samples"] == 0 and r["actuator"] == a)
    assert get("zoh", "compensated")["status"] == "unstable" and get("zoh", "compensated")["rho"] > 1.05
    assert get("tustin", "compensated")["rho"] < 1.0


def test_report_tables_figure_and_verdict(study):
    out, idx = study
    report = (out / "report.md").read_text(encoding="utf-8")
    titles = json.loads((out / "tables.json").read_text())["titles"]
    for t in ("sampling", "sampling_summary", "sampling_limit", "sampling_designs"):
        # gantry's own tables are headed by their title (the id only names the CSV file)
        assert f"\n## {titles[t]}\n" in report and f"## Table {t}" not in report
        assert (out / f"table_{t}.csv").exists()
    assert "Does the thesis's remark hold here?" in report
    assert "Same performance as ZOH for this particular choice of T" in report
    assert (out / "figures" / "fig_sampling.png").exists()
    tables = json.loads((out / "tables.json").read_text())["tables"]
    (limit,) = [r for r in tables["sampling_limit"] if r["actuator"] == "ideal" and r["delay"] == 0]
    assert limit["design"] == "LTI" and "discrete_ms" in limit and "tustin_all_ms" in limit
    (d,) = idx["designs"]
    disc = json.loads((out / "sampling" / "designs" / "LTI-discrete-2ms" / "record.json").read_text())
    assert d["gamma_discrete"] == disc["gamma"] and disc["kind"] == "LTI-discrete" and disc["T"] == 2e-3
    assert d["norm_discrete_design"] <= 1.02 * d["gamma_discrete"]
    # ZOH of the continuous design at 2 ms does not stabilize the design plant; the discrete design does
    assert d["norm_zoh"] is None and d["rho_zoh"] > 1.0


@pytest.mark.parametrize("body, match", [
    ("  T: [1.0e-4, 3.3e-4]\n", r"sampling\.T\.1: must be a multiple of the simulation's sampling time"),
    ("  T: [8.0e-3]\n", r"sampling\.T\.0: the prewarping frequency .* must lie below the Nyquist frequency"),
    ("  controllers: [X]\n", r"sampling\.controllers\.0: unknown design id 'X'"),
    ("  delay_samples: [0, 2]\n", r"sampling\.delay_samples\.1: must lie in \[0, 1\]"),
    ("  methods: [zoh, zoh]\n", r"sampling\.methods: must not repeat a value"),
    ("  discrete_design: {designs: [LTI], T: [1.0e-3]}\n  bogus: 1\n", r"sampling\.bogus: unknown key"),
])
def test_bad_study_names_file_line_field(tmp_path, body, match):
    p = tmp_path / "bad.yaml"
    p.write_text(f"name: bad\ndesigns:\n{LTI_DESIGN}sampling:\n{body}")
    with pytest.raises(ConfigError, match=match) as exc:
        load_experiment(p)
    assert f"{p}:" in str(exc.value)


def test_study_tables_need_a_study_and_discrete_synthesis_is_lti_only(tmp_path):
    p = tmp_path / "t.yaml"
    p.write_text(f"name: t\ndesigns:\n{LTI_DESIGN}tables: [sampling]\n")
    with pytest.raises(ConfigError, match=r":6: tables\.0: 'sampling' needs a sampling study"):
        load_experiment(p)
    p.write_text("name: t\ndesigns:\n  - {id: G, type: GS2, synthesis: {domain: discrete}}\n")
    with pytest.raises(ConfigError, match=r"designs\.G\.synthesis\.domain: only LTI designs"):
        load_experiment(p)


def test_study_is_merged_from_an_include_and_errors_name_the_included_file(tmp_path):
    inc = tmp_path / "inc.yaml"
    inc.write_text(f"name: inc\ndesigns:\n{LTI_DESIGN}sampling:\n  T: [1.0e-4, 2.5e-4]\n")
    top = tmp_path / "top.yaml"
    top.write_text("name: top\ninclude: [inc.yaml]\n")
    with pytest.raises(ConfigError, match=rf"{inc}:7: sampling\.T\.1: must be a multiple"):
        load_experiment(top)
    inc.write_text(f"name: inc\ndesigns:\n{LTI_DESIGN}sampling:\n  T: [1.0e-4, 2.0e-4]\n")
    assert load_experiment(top).sampling.T == [1e-4, 2e-4]
    top.write_text("name: top\ninclude: [inc.yaml]\nsampling:\n  T: [1.0e-4]\n")
    with pytest.raises(ConfigError, match="a second, different sampling study"):
        load_experiment(top)


def test_bundled_study_is_part_of_the_thesis_experiment():
    root = Path(__file__).resolve().parent.parent / "experiments"
    thesis, sampling = load_experiment(root / "thesis.yaml"), load_experiment(root / "sampling.yaml")
    assert thesis.sampling == sampling.sampling
    assert sampling.sampling.T == [1e-4, 2e-4, 5e-4, 1e-3, 2e-3]
    assert sampling.sampling.methods == ["zoh", "tustin", "tustin_prewarp"]
    assert sampling.sampling.delay_samples == [0, 1]
    assert {"sampling", "sampling_limit"} <= set(thesis.tables) and "sampling" in thesis.figures
