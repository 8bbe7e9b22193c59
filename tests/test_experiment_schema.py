"""Experiment schema: bundled files validate; bad input names file, line, field."""

from __future__ import annotations

from pathlib import Path

import pytest

from gantry.errors import ConfigError
from gantry.io.experiment import Experiment
from gantry.io.experiment_loader import load_experiment

ROOT = Path(__file__).resolve().parent.parent
BUNDLED = sorted((ROOT / "experiments").glob("*.yaml"))


@pytest.mark.parametrize("path", BUNDLED, ids=[p.name for p in BUNDLED])
def test_bundled_experiments_validate(path):
    exp = load_experiment(path)
    assert isinstance(exp, Experiment)
    assert exp.name


def test_default_experiment_exists():
    assert (ROOT / "experiments" / "default.yaml").exists()


@pytest.mark.parametrize("body, match", [
    ("name: x\nfoo: 1\n", r":2: foo: unknown key"),
    ("name: x\ndesigns:\n  - id: A\n    type: LTI\n    weights: {omega: -1}\n", r":5: designs\.A\.weights\.omega: Input should be greater than 0"),
    ("name: x\ndesigns:\n  - id: A\n    type: LQR\n", r":4: designs\.A\.type: Input should be 'LTI', 'GS1', 'GS2' or 'GS3'"),
    ("name: x\nscenarios:\n  - profiles:\n      - {distance: 0, v_max: 1, a_max: 1, t_r: 0.1}\n", r":4: scenarios\.0\.profiles\.0\.distance: .*distance must be != 0"),
    ("name: x\nscenarios:\n  - profiles:\n      - {distance_mm: 7, type: smooth}\n", r"distance_mm: Input should be 10, 25, 50, 100, 250 or 500"),
    ("name: x\ndesigns:\n  - {id: A, type: LTI}\nscenarios:\n  - controllers: [B]\n", r":5: scenarios\.0\.controllers\.0: unknown design id 'B'; defined: \['A'\]"),
    ("name: x\nmodel:\n  beam:\n    M_J: -2\n", r":4: model\.beam\.M_J: Input should be greater than or equal to 0"),
    ("name: x\ndesigns:\n  - {id: A, type: LTI, design_modes: 2}\n", r"designs\.A\.design_modes: only used by GS designs"),
    ("name: x\ndesigns:\n  - {id: A, type: GS2, design_modes: 4}\n", r"designs\.A\.design_modes: Input should be less than or equal to 3"),
    ("- 1\n- 2\n", r"must be a YAML mapping"),
    ("name: [unclosed\n", r"invalid YAML"),
])
def test_bad_input_names_file_line_field(tmp_path, body, match):
    p = tmp_path / "bad.yaml"
    p.write_text(body)
    with pytest.raises(ConfigError, match=match) as exc:
        load_experiment(p)
    assert str(p) in str(exc.value)


def test_missing_file_is_config_error(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        load_experiment(tmp_path / "nope.yaml")


def test_model_overrides_resolve_to_parameters(tmp_path):
    p = tmp_path / "m.yaml"
    p.write_text("name: m\nmodel:\n  beam: {beam_mass_pct: 50, I_z_pct: 64.5}\n  head: {M_H: 5}\n")
    params = load_experiment(p).model.parameters()
    # 50 % of the prototype beam mass 8.72 kg (Table 2.1), I_z 64.5 % of 3.868e-7 m^4
    assert params.beam.M_B == pytest.approx(4.36)
    assert params.beam.I_z == pytest.approx(0.645 * 3.868e-7)
    assert params.head.M_H == 5
    assert params.beam.M_J == 7.41


def test_include_merges_designs(tmp_path):
    (tmp_path / "a.yaml").write_text("name: a\ndesigns:\n  - {id: L, type: LTI}\ntables: ['2.2']\n")
    (tmp_path / "b.yaml").write_text("name: b\ninclude: [a.yaml]\ntables: ['3.1']\nscenarios:\n  - controllers: [L]\n")
    exp = load_experiment(tmp_path / "b.yaml")
    assert [d.id for d in exp.designs] == ["L"]
    assert exp.tables == ["3.1"]  # only designs are merged
    assert exp.scenarios[0].controllers == ["L"]


def test_pole_region_spec_refuses_an_empty_region_with_its_field(tmp_path):
    # the schema uses PoleRegion's own checks: Re s < -5e3 inside |s| < 3e3 is empty
    from gantry.errors import ConfigError
    from gantry.io.experiment_loader import load_experiment

    (tmp_path / "e.yaml").write_text(
        "name: e\ndescription: d\ndesigns:\n"
        "  - {id: A, type: LTI, synthesis: {pole_region: {max_modulus: 3000, min_decay: 5000}}}\n")
    with pytest.raises(ConfigError, match=r"(?s)pole_region.*min_decay 5000 >= max_modulus 3000"):
        load_experiment(tmp_path / "e.yaml")
