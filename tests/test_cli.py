"""The CLI: foundation report end to end, exit codes, no tracebacks for user errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from cli.main import app

ROOT = Path(__file__).resolve().parent.parent
runner = CliRunner()


@pytest.fixture(scope="module")
def foundation_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("results")
    res = runner.invoke(app, ["report", str(ROOT / "experiments" / "foundation.yaml"), "--results", str(out)])
    assert res.exit_code == 0, res.output
    return out / "foundation", res.output


def test_report_writes_files(foundation_report):
    out, _ = foundation_report
    for name in ("report.md", "tables.json", "table_2_2.csv", "table_3_1.csv", "table_5_1.csv",
                 "table_5_2.csv", "table_a_1.csv", "table_eig.csv", "run.json"):
        assert (out / name).exists(), name


def test_tables_json_shape_and_values(foundation_report, thesis):
    out, _ = foundation_report
    data = json.loads((out / "tables.json").read_text())
    tables = data["tables"]
    assert set(tables) == {"2.2", "eig", "3.1", "5.1", "5.2", "A.1"}
    # every computed key has its thesis value beside it (thesis_tables.yaml keys)
    t22 = tables["2.2"]
    assert [r["omega_thesis"] for r in t22] == thesis["table_2_2"]["omega"]
    assert t22[1]["omega"] == pytest.approx(579.41, abs=0.005)  # Table 2.2, printed digits
    for r in tables["3.1"]:
        assert abs(r["ideal_ms"] - r["ideal_ms_thesis"]) <= 1.0  # Table 3.1 within +-1 ms
    for r in tables["5.1"]:
        assert r["T_s_ms"] == pytest.approx(r["T_s_ms_thesis"], rel=0.01)
    for r in tables["5.2"]:
        assert abs(r["b_cm"] - r["b_cm_thesis"]) <= 0.01
    # the eigenvalue table: first bending frequency falls from 0.2 m to 0.6 m
    eig = {r["x_H"]: r["omega_1"] for r in tables["eig"]}
    assert eig[0.6] < eig[0.2]
    # provenance recorded
    assert data["provenance"]["versions"]["gantry"]
    assert "git_commit" in data["provenance"]
    run = json.loads((out / "run.json").read_text())
    assert run["experiment"]["name"] == "foundation"
    assert "report" in run["wall_times_s"]


def test_report_prints_tables(foundation_report):
    _, output = foundation_report
    assert "Table 2.2" in output and "579.41 (579.41)" in output


@pytest.mark.parametrize("body, code, text", [
    ("name: x\nbogus: 1\n", 2, "bogus: unknown key"),
    ("name: x\ndesigns:\n  - {id: A, type: LTI, weights: {omega: 0}}\n", 2, "omega: Input should be greater than 0"),
])
def test_bad_experiment_exit_code_no_traceback(tmp_path, body, code, text):
    p = tmp_path / "bad.yaml"
    p.write_text(body)
    res = runner.invoke(app, ["report", str(p), "--results", str(tmp_path / "r")])
    assert res.exit_code == code
    assert text in res.output
    assert "Traceback" not in res.output


def test_missing_file_exit_code(tmp_path):
    res = runner.invoke(app, ["design", str(tmp_path / "missing.yaml")])
    assert res.exit_code == 2 and "cannot read experiment file" in res.output


def test_validate_counts_without_writing(tmp_path):
    res = runner.invoke(app, ["validate", str(ROOT / "experiments" / "thesis.yaml"), "--results", str(tmp_path / "r")])
    assert res.exit_code == 0, res.output
    # the whole thesis: its 5 designs, the 5 tuned ones (tuned.yaml) and the per-beam tuned GS2 (beam_tuned.yaml);
    # 71 distinct simulated runs of the thesis-weight designs, 64 of the tuned ones, 1 of the per-beam design on
    # the prototype beam, each a 32-member ensemble; the 7-beam sweep twice (thesis weights, tuned per beam)
    assert ("valid: experiment thesis: 11 designs, 136 scenario runs (each an ensemble of 32 members), 14 sweep "
            "values") in " ".join(res.output.split())
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("body, text", [
    # the nearest allowed key (letters that read as digits first), then every key allowed there (issue 28)
    ("name: x\ndesigns:\n  - {id: A, type: LTI, weights: {W_dl: 3}}\n",
     "designs.A.weights.W_dl: unknown key; did you mean 'W_d1'? allowed here: W_d1, W_d2, W_z1_mix, W_z2, W_z3, "
     "c_I, omega, zeta"),
    ("name: x\nsimulaton: {}\n", "simulaton: unknown key; did you mean 'simulation'? allowed here: check, "
                                 "description, designs,"),
    ("name: x\nmodel: {beam: {EE: 1}}\n", "model.beam.EE: unknown key; did you mean 'E'? allowed here: E, I_z,"),
    ("name: x\nzzz: 1\n", "zzz: unknown key; allowed here: check,"),
])
def test_an_unknown_key_names_the_nearest_and_the_allowed_keys(tmp_path, body, text):
    p = tmp_path / "bad.yaml"
    p.write_text(body)
    res = runner.invoke(app, ["validate", str(p)])
    assert res.exit_code == 2 and text in " ".join(res.output.split()), res.output


def test_a_design_folder_that_does_not_exist_is_no_stored_design(tmp_path):
    res = runner.invoke(app, ["export", str(tmp_path / "results" / "x" / "designs" / "LTI"), "--format", "json"])
    assert res.exit_code == 2, res.output
    assert f"no stored design at {tmp_path / 'results' / 'x' / 'designs' / 'LTI'}: the folder does not exist" in \
        " ".join(res.output.split())
    assert "corrupt" not in res.output
