"""gantry tune (docs/tuning.md): the objective, a tiny study, failed and interrupted trials, resuming, the snippet.

The studies tune an LTI design (a design takes about a second) on a 10 mm move over 0.4 s.
"""

from __future__ import annotations

import json
import textwrap
from pathlib import Path

import pytest
import yaml

from gantry.errors import ConfigError
from gantry.io.experiment_loader import load_experiment
from gantry.io.tune_spec import TuneObjective
from gantry.runner import RunOptions
from gantry.runner import tune as run_tune
from gantry.runner.tuning.objective import run_value, trial_value
from gantry.runner.tuning.study import round_value

TINY = """\
name: {name}
designs:
  - id: LTI
    type: LTI
{synthesis}
tune:
  design: LTI
  parameters:
    - {{path: weights.W_d1, low: 1.0e3, high: 1.0e5}}
  scenarios:
    profiles: [{{distance_mm: 10, type: smooth}}]
    heads: ["0.4"]
    horizon: 0.4
  trials: {trials}
  startup_trials: 2
  seed: 3
"""


def _write(tmp: Path, name: str = "tiny", trials: int = 2, synthesis: str = "") -> Path:
    p = tmp / f"{name}.yaml"
    p.write_text(TINY.format(name=name, trials=trials, synthesis=synthesis), encoding="utf-8")
    return p


# ------------------------------------------------------------------ objective (analytic)
def test_run_value_settled_is_the_worst_measure():
    obj = TuneObjective()
    m = {"joint_settling_ms": 400.0, "tip_offset_removed_settling_ms": 420.5, "final_error_um": 3.0,
         "peak_error_motion_mm": 20.0}
    assert run_value(m, obj) == 420.5
    assert run_value(m, TuneObjective(measures=["joint"])) == 400.0
    assert run_value(m, TuneObjective(peak_error_weight=2.0)) == pytest.approx(420.5 + 40.0)


def test_run_value_head_measure_is_the_head_settling_time():
    m = {"joint_settling_ms": 400.0, "tip_offset_removed_settling_ms": 420.5, "head_y_settling_ms": 440.0, "head_y_offset_removed_settling_ms": 431.0}
    assert run_value(m, TuneObjective(measures=["joint", "tip", "head_y"])) == 431.0
    assert run_value(m, TuneObjective(measures=["head_y"])) == 431.0


def test_run_value_unsettled_is_penalty_plus_final_error():
    obj = TuneObjective(unsettled_penalty_ms=3000.0)
    m = {"joint_settling_ms": None, "tip_offset_removed_settling_ms": 300.0, "final_error_um": -57.0}
    assert run_value(m, obj) == pytest.approx(3057.0)
    assert run_value({**m, "final_error_um": 1.6e5}, obj) == pytest.approx(6000.0)   # capped
    assert trial_value([1.0, 5.0, 3.0], obj) == 5.0
    assert trial_value([1.0, 5.0, 3.0], TuneObjective(reduce="mean")) == 3.0


def test_thesis_reference_is_the_objective_on_the_printed_tables(tmp_path):
    from gantry.runner.tuning.objective import thesis_reference

    exp = load_experiment(Path(__file__).resolve().parents[1] / "experiments" / "tune_gs2.yaml")
    # worst of joint and tip of GS2 over Tables 4.1/4.2, 0.5 m, heads 0.2/0.4/0.6/moving: 389 ms (4.1, 0.6 m)
    assert thesis_reference(exp.tune, "GS2") == 389.0
    assert thesis_reference(exp.tune, "LTI") == 438.0       # Table 4.2, moving head: the tip
    small = load_experiment(Path(__file__).resolve().parents[1] / "experiments" / "tune_lti_small.yaml")
    # mean over 10-100 mm, smooth and bang-bang, moving head (Tables 4.3/4.4) of the worse of joint and tip
    expected = sum([145, 143, 189, 207, 248, 254, 220, 248]) / 8
    assert thesis_reference(small.tune, "LTI") == pytest.approx(expected)
    assert thesis_reference(small.tune, "GS1") is None      # GS1 is not in Tables 4.3/4.4


def test_round_value_significant_digits():
    assert round_value(23412.8377, 3) == 23400.0
    assert round_value(0.0123456, 2) == 0.012
    assert round_value(7.0, 3) == 7.0


# ------------------------------------------------------------------ schema
@pytest.mark.parametrize("tune, message", [
    ("design: GS9\n  parameters: [{path: weights.W_d1, low: 1.0, high: 2.0}]", "no design 'GS9'"),
    ("design: LTI\n  parameters: [{path: design_grid, low: 1.0, high: 2.0}]", "must be a design weight"),
    ("design: LTI\n  parameters: [{path: weights.W_d1, low: 2.0, high: 1.0}]", "high must be > low"),
    ("design: LTI\n  id: LTI\n  parameters: [{path: weights.W_d1, low: 1.0, high: 2.0}]", "already a design"),
    ("design: LTI\n  parameters: [{path: weights.W_z1_mix, low: 1.0, high: 2.0}]", "not a weight of LTI"),
    ("design: LTI\n  parameters: [{path: weights.W_d1.0, low: 1.0, high: 2.0}]", "scalar weight"),
    ("design: LTI\n  parameters: [{path: weights.W_d1.x, low: 1.0, high: 2.0}]", "must be a design weight"),
    ("design: LTI\n  parameters: [{path: weights.W_d1, low: 1.0, high: 2.0}]\n  trials: 0", "greater than or equal"),
    ("design: LTI\n  per: beams\n  parameters: [{path: weights.W_d1, low: 1.0, high: 2.0}]", "no sweep 'beams'"),
])
def test_bad_tune_section_is_refused_at_load(tmp_path, tune, message):
    p = tmp_path / "bad.yaml"
    p.write_text(f"name: bad\ndesigns:\n  - id: LTI\n    type: LTI\ntune:\n  {tune}\n", encoding="utf-8")
    with pytest.raises(ConfigError) as exc:
        load_experiment(p)
    assert message in str(exc.value)
    assert "tune." in str(exc.value) and str(p) in str(exc.value)


def test_pair_weight_entry_is_tuned_alone(tmp_path):
    """weights.W_z1_mix.1: the tip's share of (4.34) is set, the joint's stays the base design's."""
    base = "name: gs3\ndesigns:\n  - id: GS3\n    type: GS3\n    weights: {W_z1_mix: [0.75, 0.25]}\ntune:\n  design: GS3\n"
    p = tmp_path / "pair.yaml"
    p.write_text(base + "  parameters: [{path: weights.W_z1_mix.1, low: 0.02, high: 0.5}]\n", encoding="utf-8")
    exp = load_experiment(p)
    spec = exp.tune.tuned_design(exp.designs[0], {"weights.W_z1_mix.1": 0.08})
    assert spec.weights.W_z1_mix == (0.75, 0.08) and exp.designs[0].weights.W_z1_mix == (0.75, 0.25)
    for path, message in (("weights.W_z1_mix", "tune one entry"), ("weights.W_z1_mix.2", "index of W_z1_mix")):
        p.write_text(base + f"  parameters: [{{path: {path}, low: 0.02, high: 0.5}}]\n", encoding="utf-8")
        with pytest.raises(ConfigError, match=message):
            load_experiment(p)


def test_experiment_without_tune_section_is_refused(tmp_path):
    p = tmp_path / "plain.yaml"
    p.write_text("name: plain\ndesigns:\n  - id: LTI\n    type: LTI\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="no tune: section"):
        run_tune(p, RunOptions(results_root=tmp_path / "r"))


# ------------------------------------------------------------------ studies
@pytest.fixture(scope="module")
def tiny_study(tmp_path_factory):
    """A 2-trial study; the same study in another experiment (same seed, shared design cache); and the
    first one resumed to 3 trials."""
    tmp = tmp_path_factory.mktemp("tune")
    root = tmp / "results"
    a = run_tune(_write(tmp, "tiny_a"), RunOptions(results_root=root))
    b = run_tune(_write(tmp, "tiny_b"), RunOptions(results_root=root))
    resumed = run_tune(_write(tmp, "tiny_a"), RunOptions(results_root=root), trials=3)
    return tmp, root, a, b, resumed


def test_tiny_study_is_reproducible_with_a_fixed_seed(tiny_study):
    _, _, a, b, _ = tiny_study
    assert a["trials"] == b["trials"] == 2
    rows_a = [(r["number"], r["values"], r["value"], r["gamma"]) for r in a["trial_rows"]]
    rows_b = [(r["number"], r["values"], r["value"], r["gamma"]) for r in b["trial_rows"]]
    assert rows_a == rows_b
    assert all(r["state"] == "complete" and r["value"] > 0 for r in a["trial_rows"])
    # weights are designed rounded to 3 significant digits and lie in the range
    for r in a["trial_rows"]:
        w = r["values"]["weights.W_d1"]
        assert 1e3 <= w <= 1e5 and round_value(w, 3) == w


def test_objective_is_the_simulated_settling_time(tiny_study):
    _, _, a, _, _ = tiny_study
    for r in a["trial_rows"]:
        (run,) = r["runs"]
        if run["joint_ms"] is not None and run["tip_ms"] is not None:
            assert r["value"] == pytest.approx(max(run["joint_ms"], run["tip_ms"]))
        else:
            assert r["value"] == pytest.approx(3000.0 + min(abs(run["final_error_um"]), 3000.0))


def test_resumed_study_continues_from_the_stored_trials(tiny_study):
    _, _, a, _, resumed = tiny_study
    assert resumed["trials"] == 3 and resumed["new_trials"] == 1
    first = {r["number"]: (r["values"], r["value"]) for r in a["trial_rows"]}
    again = {r["number"]: (r["values"], r["value"]) for r in resumed["trial_rows"]}
    assert set(again) == {0, 1, 2}
    assert all(again[k] == first[k] for k in first)


def test_outputs_and_snippet_designs_to_the_best_trials_cache_entry(tiny_study):
    tmp, root, _, _, resumed = tiny_study
    folder = root / "tiny_a" / "tune"
    for f in ("study.db", "trials.json", "trials.csv", "best.json", "convergence.png", "slices.png", "tuned.yaml"):
        assert (folder / f).stat().st_size > 0, f
    table = json.loads((folder / "trials.json").read_text())
    assert table["n_trials"] == 3 and table["provenance"]["git_commit"]
    assert len((folder / "trials.csv").read_text().strip().splitlines()) == 1 + 3
    best = resumed["best"]
    assert best["value"] == min(r["value"] for r in resumed["trial_rows"] if r["state"] == "complete")
    # paste the snippet into an experiment: it loads, and its design is the best trial's cached design
    snippet = yaml.safe_load((folder / "tuned.yaml").read_text())
    exp_file = tmp / "pasted.yaml"
    exp_file.write_text(yaml.safe_dump({"name": "pasted", "designs": snippet}), encoding="utf-8")
    from gantry.runner.designs import design_dirs

    exp = load_experiment(exp_file)
    assert exp.designs[0].weights.W_d1 == best["values"]["weights.W_d1"]
    cache = design_dirs(exp, RunOptions(results_root=root))["LTI-tuned"]
    assert (cache / "record.json").exists()
    assert json.loads((cache / "record.json").read_text())["gamma"] == pytest.approx(best["gamma"], rel=1e-12)


def test_study_with_other_settings_is_not_continued(tiny_study, tmp_path):
    tmp, root, _, _, _ = tiny_study
    p = _write(tmp_path, "tiny_a")
    p.write_text(p.read_text().replace("seed: 3", "seed: 4"), encoding="utf-8")
    with pytest.raises(ConfigError, match="other settings"):
        run_tune(p, RunOptions(results_root=root))


def test_trial_whose_design_fails_is_a_failed_trial(tmp_path):
    # X, Y <= 1e-9 I: the LMIs are infeasible for every weight
    p = _write(tmp_path, "infeasible", trials=1, synthesis="    synthesis: {variable_bound: 1.0e-9}")
    out = run_tune(p, RunOptions(results_root=tmp_path / "r"))
    (row,) = out["trial_rows"]
    assert row["state"] == "failed" and row["value"] is None
    assert "Infeasible" in row["reason"] or "infeasible" in row["reason"]
    assert out["best"] is None and "tuned.yaml" not in out["files"]


def test_interrupted_trial_is_asked_again_and_not_counted(tmp_path):
    import optuna

    p = _write(tmp_path, "interrupted", trials=1)
    root = tmp_path / "r"
    db = root / "interrupted" / "tune" / "study.db"
    db.parent.mkdir(parents=True)
    from gantry.runner.tuning.study import study_settings

    exp = load_experiment(p)
    study = optuna.create_study(study_name="interrupted", storage=f"sqlite:///{db}", direction="minimize")
    study.set_user_attr("settings", study_settings(exp, exp.tune))
    left = study.ask({"weights.W_d1": optuna.distributions.FloatDistribution(1e3, 1e5, log=True)})
    left.set_user_attr("values", {"weights.W_d1": round_value(left.params["weights.W_d1"], 3)})
    del study                   # as if the process had been killed: the trial stays RUNNING
    out = run_tune(p, RunOptions(results_root=root))
    assert out["resumed_interrupted"] == 1 and out["trials"] == 1
    (row,) = out["trial_rows"]
    assert row["number"] == 1 and row["state"] == "complete"
    assert row["values"]["weights.W_d1"] == round_value(left.params["weights.W_d1"], 3)
    every = json.loads((root / "interrupted" / "tune" / "trials.json").read_text())["trials"]
    assert [r["state"] for r in every] == ["interrupted", "complete"]


# ------------------------------------------------------------------ one study per sweep value (Section 5.3)
PER = TINY.replace("tune:\n", """sweeps:
  - name: beam_mass
    parameter: [model.beam.beam_mass_pct, model.beam.I_z_pct]
    values: [[100, 100.0], [50, 64.5]]
    designs: [LTI]
tune:
  per: beam_mass
""").replace("  seed: 3", "  seed: 3\n  objective: {{measures: [joint, tip, head_y]}}")


def test_per_sweep_study_is_one_study_per_value(tmp_path):
    """tune.per: one study per beam, each equal to the study of that beam's experiment run on its own."""
    p = tmp_path / "per.yaml"
    p.write_text(PER.format(name="per", trials=1, synthesis=""), encoding="utf-8")
    root = tmp_path / "r"
    out = run_tune(p, RunOptions(results_root=root))
    rows = out["per_rows"]
    assert [(r["beam_mass_pct"], r["I_z_pct"]) for r in rows] == [(100, 100.0), (50, 64.5)]
    assert [r["T_move_ms_thesis"] for r in rows] == [305.0, 282.0]       # Table 5.1
    assert out["trials"] == 2 and all(r["trials"] == 1 for r in rows)
    for i in range(2):
        assert (root / f"per.beam_mass.{i}" / "tune" / "study.db").exists()
    for f in ("per_beam_mass.json", "per_beam_mass.csv", "per_beam_mass.png"):
        assert (root / "per" / "tune" / f).stat().st_size > 0
    settled = [r for r in rows if r["settled"]]
    assert sum(r["best"] for r in rows) == (1 if settled else 0)
    assert sum(r["best_head"] for r in rows) == (1 if settled else 0)
    # per_beam_mass.yaml: the sweep with each beam's tuned weights; its designs are the trials' cache entries
    from gantry.io.sweep_values import derived_experiments
    from gantry.runner.designs import design_dirs

    gen = load_experiment(root / "per" / "tune" / "per_beam_mass.yaml")
    derived = derived_experiments(gen, gen.sweeps[0])
    assert [v[:2] for v, _ in derived] == [[100, 100.0], [50, 64.5]]
    for (value, e), r in zip(derived, rows, strict=True):
        assert e.designs[0].weights.W_d1 == r["w:weights.W_d1"] == value[2]
        entry = design_dirs(e, RunOptions(results_root=root))[e.designs[0].id]
        assert json.loads((entry / "record.json").read_text())["gamma"] == pytest.approx(r["gamma"], rel=1e-12)
    # the 50 % beam's study, run alone on an experiment with that beam: the same trial value
    alone = tmp_path / "alone.yaml"
    alone.write_text(TINY.format(name="alone", trials=1, synthesis="").replace(
        "designs:", "model:\n  beam: {beam_mass_pct: 50, I_z_pct: 64.5}\ndesigns:", 1).replace(
        "  seed: 3", "  seed: 3\n  objective: {measures: [joint, tip, head_y]}"), encoding="utf-8")
    ref = run_tune(alone, RunOptions(results_root=tmp_path / "r2"))
    assert rows[1]["objective_ms"] == pytest.approx(ref["best"]["value"], rel=1e-9)
    assert rows[1]["gamma"] == pytest.approx(ref["best"]["gamma"], rel=1e-9)
    assert rows[0]["gamma"] != pytest.approx(rows[1]["gamma"], rel=1e-6)   # the beams differ


def test_settings_of_a_study_made_before_a_new_schema_field_still_match():
    from gantry.runner.tuning.study import same_settings

    stored = {"tune": {"seed": 1, "parameters": [{"path": "weights.W_d1", "low": 1.0}]}}
    now = {"tune": {"seed": 1, "per": None, "parameters": [{"path": "weights.W_d1", "low": 1.0, "digits": 3}]}}
    given = {"tune": {"seed": 1, "parameters": [{"path": "weights.W_d1", "low": 1.0}]}}   # defaults left out
    assert same_settings(stored, now, given)
    # the new field set to a non-default value, a changed value, a removed field: not the same study
    assert not same_settings(stored, now, {"tune": {"seed": 1, "per": "beams", "parameters": [{}]}})
    assert not same_settings(stored, {"tune": {**now["tune"], "seed": 2}}, given)
    assert not same_settings({"tune": {**stored["tune"], "gone": 1}}, now, given)


def test_an_ensemble_objective_is_the_quantile_of_the_members_values(tmp_path):
    # objective.statistic: median over 5 members (issue 27): the run's value is the 3rd smallest of its
    # members' values (inverted CDF), member 0 being the nominal run, and every member value is kept
    from gantry.runner.tuning.objective import ensemble_value

    obj = TuneObjective(statistic="median", members=5)
    assert ensemble_value([5.0, 1.0, 4.0, 2.0, 3.0], obj) == 3.0
    assert ensemble_value([1.0, 2.0, 9.0, 10.0], TuneObjective(statistic="p75", members=4)) == 9.0
    p = _write(tmp_path, "ens_tune", trials=1)
    p.write_text(p.read_text().replace("  trials: 1\n", "  trials: 1\n  objective: {statistic: median, members: 5}\n"))
    out = run_tune(p, RunOptions(results_root=tmp_path / "results"))
    (trial,) = out["trial_rows"]
    (run,) = trial["runs"]
    assert len(run["member_values"]) == 5 and run["member_values"][0] == run["nominal_value"]
    assert trial["value"] == pytest.approx(sorted(run["member_values"])[2])
