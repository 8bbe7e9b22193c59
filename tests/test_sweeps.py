"""Sweeps: derived experiments (no synthesis needed)."""

from pathlib import Path

import pytest

from gantry.errors import ConfigError
from gantry.io.experiment_loader import load_experiment
from gantry.runner.sweeps import derived_experiments

ROOT = Path(__file__).resolve().parent.parent


def test_beam_study_sweep_derives_one_experiment_per_beam():
    exp = load_experiment(ROOT / "experiments" / "thesis.yaml")
    assert [s.name for s in exp.sweeps] == ["beam_mass", "beam_mass_tuned"]
    sweep = exp.sweeps[0]
    derived = derived_experiments(exp, sweep)
    assert len(derived) == len(sweep.values) == 7
    for (mass, iz), (_, e) in zip(sweep.values, derived, strict=True):
        p = e.model.parameters()
        # M_B = beam_mass_pct % of 8.72 kg and I_z = I_z_pct % of 3.868e-7 m^4 (Table 2.1, Table 5.2)
        assert p.beam.M_B == pytest.approx(8.72 * mass / 100)
        assert p.beam.I_z == pytest.approx(3.868e-7 * iz / 100)
        assert [d.id for d in e.designs] == ["GS2"]          # only the design the sweep re-runs
        assert {s.table for s in e.scenarios} == {"5.3"}     # only the beam-study scenarios
        assert e.sweeps == [] and e.tables == []


def test_bad_sweep_path_is_config_error_at_load(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text("name: s\nsweeps:\n  - name: x\n    parameter: model.beam.nonsense\n    values: [1]\n")
    with pytest.raises(ConfigError, match=r"s\.yaml:4: sweeps\.x\.parameter: .*'nonsense' is not a field there"):
        load_experiment(p)
