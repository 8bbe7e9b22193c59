"""``--set KEY=VALUE`` (gantry.io.overrides): applied before validation, named in errors, part of the design cache
key, recorded in run.json."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from small_experiments import small_lti

from gantry.errors import ConfigError
from gantry.io.experiment_loader import load_experiment
from gantry.io.overrides import parse_override, parse_value
from gantry.runner.designs import design_key

EXPERIMENTS = Path(__file__).resolve().parent.parent / "experiments"


def _spec(exp, design_id):
    return next(d for d in exp.designs if d.id == design_id)


@pytest.mark.parametrize("text, value", [("2e4", 2e4), ("1e5", 1e5), ("3", 3), ("true", True), ("[0.2, 0.4]", [0.2, 0.4]),
                                         ("smooth", "smooth"), ("{distance_mm: 250}", {"distance_mm": 250}),
                                         ('"1e5"', "1e5")])
def test_values_read_as_json_then_yaml(text, value):
    got = parse_value(text)
    assert got == value and type(got) is type(value)


def test_override_changes_the_design_and_its_cache_key():
    base = load_experiment(EXPERIMENTS / "lti.yaml")
    new = load_experiment(EXPERIMENTS / "lti.yaml", ["designs.LTI.weights.W_d1=1e5"])
    assert _spec(base, "LTI").weights.W_d1 == 9e4 and _spec(new, "LTI").weights.W_d1 == 1e5
    params = base.model.parameters()
    assert design_key(_spec(new, "LTI"), params) != design_key(_spec(base, "LTI"), params)
    # the other design is untouched, and an override to the file's own value keeps the key
    assert design_key(_spec(new, "LTI-1.67"), params) == design_key(_spec(base, "LTI-1.67"), params)
    same = load_experiment(EXPERIMENTS / "lti.yaml", ["designs.LTI.weights.W_d1=9e4"])
    assert design_key(_spec(same, "LTI"), params) == design_key(_spec(base, "LTI"), params)


def test_ids_with_dots_indices_and_top_level_fields():
    exp = load_experiment(EXPERIMENTS / "default.yaml",
                          ["designs.LTI-1.67.weights.W_z3=7", "scenarios.0.horizon=0.9", "simulation.quantize=false"])
    assert _spec(exp, "LTI-1.67").weights.W_z3 == 7 and _spec(exp, "LTI").weights.W_z3 == 6
    assert exp.scenarios[0].horizon == 0.9 and exp.simulation.quantize is False


@pytest.mark.parametrize("override, match", [
    ("designs.LTI.weights.W_d1=abc", r"--set designs.LTI.weights.W_d1=abc: designs.LTI.weights.W_d1: .*number.*'abc'"),
    ("designs.LTI.weights.W_d1=-5", r"--set designs.LTI.weights.W_d1=-5: designs.LTI.weights.W_d1: .*greater than or equal to 0 \(got -5\)"),
    ("designs.GS9.weights.W_d1=2e4", r"no entry 'GS9' in designs; allowed: \['LTI', 'LTI-1.67'\] or an index 0..1"),
    ("designs.LTI.weights.W_x=1", r"--set designs.LTI.weights.W_x=1: .*'W_x' is not a field there; fields: \[.*'W_d1'"),
    ("designs.LTI.weights", r"expected KEY=VALUE"),
    ("scenarios.0.heads=[0.9]", r"--set scenarios.0.heads=\[0.9\]\)"),    # a check after the schema: head off the beam
])
def test_bad_overrides_are_named(override, match):
    with pytest.raises(ConfigError, match=match):
        load_experiment(EXPERIMENTS / "lti.yaml", [override])


def test_parse_override_keeps_the_text():
    ov = parse_override("designs.GS2.weights.W_d1 = 2e4")
    assert (ov.key, ov.value, ov.text) == ("designs.GS2.weights.W_d1", 2e4, "designs.GS2.weights.W_d1 = 2e4")


def test_cli_design_with_set_records_the_override(tmp_path):
    from cli.main import app

    exp = tmp_path / "ov.yaml"
    exp.write_text(small_lti("ov"))
    res = CliRunner().invoke(app, ["design", str(exp), "--results", str(tmp_path / "r"),
                                   "--set", "designs.LTI.weights.W_d1=1e5"])
    assert res.exit_code == 0, res.output
    (folder,) = [p for p in (tmp_path / "r").iterdir() if p.name.startswith("ov+")]   # kept apart (issue 28)
    run = json.loads((folder / "run.json").read_text())
    assert run["overrides"] == ["designs.LTI.weights.W_d1=1e5"]
    assert run["experiment"]["designs"][0]["weights"]["W_d1"] == 1e5
    # the synthesis saw the new weight, and the design is cached under the overridden spec's key
    loaded = load_experiment(exp, ["designs.LTI.weights.W_d1=1e5"])
    key = design_key(loaded.designs[0], loaded.model.parameters())
    record = json.loads((tmp_path / "r" / "cache" / "designs" / f"LTI-{key}" / "record.json").read_text())
    assert record["parameters"]["W_d1"] == 1e5
    bad = CliRunner().invoke(app, ["validate", str(exp), "--set", "designs.LTI.weights.W_d1=abc"])
    assert bad.exit_code == 2 and "--set designs.LTI.weights.W_d1=abc" in bad.output


def test_set_results_go_to_their_own_folder_and_the_report_lists_them(tmp_path):
    # issue 28: `--set` results overwrote the unmodified experiment's folder, and report.md did not say so
    import hashlib

    from cli.main import app

    exp = tmp_path / "ov.yaml"
    exp.write_text(small_lti("ov", (10,), horizon=0.3))
    ov = "designs.LTI.weights.W_d1=1e5"
    res = CliRunner().invoke(app, ["run", str(exp), "--results", str(tmp_path / "r"), "--set", ov])
    assert res.exit_code == 0, res.output
    folder = tmp_path / "r" / f"ov+{hashlib.sha256(ov.encode()).hexdigest()[:8]}"
    assert f"results in {folder}" in " ".join(res.output.split())
    report = (folder / "report.md").read_text()
    assert f"**Changed by --set**" in report and f"`{ov}`" in report and f"overrides: ['{ov}']" in report
    assert json.loads((folder / "run.json").read_text())["overrides"] == [ov]
    assert not (tmp_path / "r" / "ov").exists()        # the file's own folder is not touched
