"""Table 5.3 (the beam design study, Figure 5.2) from one or more beam-study sweeps, nominal and as ensembles.

References: the sweep rows written here (known settling times, by construction), the order statistics of
their members computed by hand, and the figure's plotted data read back.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from gantry.io.experiment_loader import load_experiment
from gantry.runner.beam_table import _t53

BEAMS = [[100, 100.0], [50, 64.5], [20, 15.8]]
EXP = """name: b
designs:
  - {id: GS2, type: GS2}
  - {id: GS2-beam-tuned, type: GS2, weights: {omega: 737.0, W_d1: 128000.0, W_d2: 0.5, W_z3: 2.57}}
scenarios:
  - controllers: [GS2, GS2-beam-tuned]
    profiles: [{optimal_distance: 0.5, t_r: 0.01, F_max: 890}]
    heads: [moving]
    head_profile: {distance: 0.4, v_max: 3.0, a_max: 30, t_r: 0.01}
    horizon: 1.5
    table: "5.3"
sweeps:
  - name: beam_mass
    parameter: [model.beam.beam_mass_pct, model.beam.I_z_pct]
    values: [[100, 100.0], [50, 64.5], [20, 15.8]]
    outputs: [gamma, settling]
    designs: [GS2]
    scenario_tables: ["5.3"]
  - name: beam_mass_tuned
    parameter: [model.beam.beam_mass_pct, model.beam.I_z_pct, designs.0.weights.W_d1]
    values: [[100, 100.0, 1.0e5], [50, 64.5, 1.1e5], [20, 15.8, 9.0e4]]
    outputs: [gamma, settling]
    designs: [GS2-beam-tuned]
    scenario_tables: ["5.3"]
tables: ["5.3"]
figures: ["5.2"]
"""


def _write(out: Path, exp, name: str, design: str, nominal, members=None) -> None:
    sweep = next(s for s in exp.sweeps if s.name == name)
    rows = []
    for k, value in enumerate(sweep.values):
        sid = f"{design}-opt-moving"
        j, t, h = nominal[k]
        row = {"value": value, f"{design}.gamma": 5.0 + k, f"{sid}.joint_ms": j, f"{sid}.tip_ms": t,
               f"{sid}.head_y_ms": h}
        if members is not None:
            row[f"{sid}.members"] = members[k]
        rows.append(row)
    (out / "sweeps").mkdir(parents=True, exist_ok=True)
    (out / "sweeps" / f"{name}.json").write_text(json.dumps({"sweep": sweep.model_dump(mode="json"), "rows": rows}))


@pytest.fixture
def exp(tmp_path):
    (tmp_path / "b.yaml").write_text(EXP)
    return load_experiment(tmp_path / "b.yaml")


def test_one_block_of_rows_per_beam_sweep_with_its_own_best_beam(exp, tmp_path):
    out = tmp_path / "r"
    _write(out, exp, "beam_mass", "GS2", [(400, 380, 390), (None, 350, 360), (500, 450, 460)])
    _write(out, exp, "beam_mass_tuned", "GS2-beam-tuned", [(420, 400, 410), (380, 370, 375), (600, 500, 520)])
    t = _t53(None, {"out_dir": out, "experiment": exp})
    assert [r["controller"] for r in t.rows] == ["GS2"] * 3 + ["GS2-beam-tuned"] * 3
    assert [r["worst_ms"] for r in t.rows] == [400, None, 500, 420, 380, 600]
    assert [r["beam_mass_pct"] for r in t.rows if r["best"]] == [100, 50]      # per design
    assert [r.get("w:W_d1") for r in t.rows] == [None] * 3 + [1.0e5, 1.1e5, 9.0e4]
    assert "GS2: 100 % of M_B,0" in t.notes and "GS2-beam-tuned: 50 % of M_B,0" in t.notes
    assert "worst_ensemble" not in t.columns


def test_ensemble_members_give_the_robust_best_beam(exp, tmp_path):
    out = tmp_path / "r"
    rng = np.random.default_rng(0)
    members, nominal = [], []
    for centre in (400.0, 380.0, 500.0):      # beam 50 % is nominally the best ...
        m = [{"joint": float(centre + d), "tip": float(centre - 20 + d), "head_y": float(centre - 10 + d)}
             for d in rng.uniform(-5, 5, 9)]
        members.append(m)
        nominal.append((m[0]["joint"], m[0]["tip"], m[0]["head_y"]))
    for m in members[1][1:6]:                 # ... but in 5 of its 9 members the joint sticks outside the band
        m["joint"] = None
    _write(out, exp, "beam_mass", "GS2", nominal, members)
    t = _t53(None, {"out_dir": out, "experiment": exp})
    assert [r["beam_mass_pct"] for r in t.rows if r["best"]] == [50]
    assert [r["beam_mass_pct"] for r in t.rows if r["best_median"]] == [100]
    worst0 = sorted(max(m["joint"], m["tip"], m["head_y"]) for m in members[0])
    assert t.rows[0]["worst_median_ms"] == pytest.approx(worst0[4])       # the 5th of 9 (inverted CDF)
    assert t.rows[1]["worst_settled_pct"] == pytest.approx(100 * 4 / 9)
    assert t.rows[1]["worst_median_ms"] is None                            # most members not settled
    assert "worst_ensemble" in t.columns and "best_median" in t.columns


def test_the_figure_has_a_panel_per_design_and_marks_unsettled_beams(exp, tmp_path):
    from gantry.reports.figures import beam_study_figure

    out = tmp_path / "r"
    _write(out, exp, "beam_mass", "GS2", [(400, 380, 390), (None, 350, 360), (500, 450, 460)])
    _write(out, exp, "beam_mass_tuned", "GS2-beam-tuned", [(420, 400, 410), (380, 370, 375), (600, 500, 520)])
    t = _t53(None, {"out_dir": out, "experiment": exp})
    fig = beam_study_figure(t.rows)
    axes = [ax for ax in fig.axes if ax.get_title()]
    assert [ax.get_title() for ax in axes] == ["GS2 (one set of weights)", "GS2-beam-tuned (weights tuned per beam)"]
    texts = [tx.get_text() for tx in axes[0].texts]
    assert texts.count("n.s.") == 1 and not [tx for tx in axes[1].texts if tx.get_text() == "n.s."]
    joint_heights = sorted(p.get_height() for p in axes[1].patches if np.isfinite(p.get_height()))
    for v in (420, 380, 600, 400, 370, 500, 410, 375, 520):
        assert v in joint_heights


def test_a_sweep_keeps_each_members_settling_times(tmp_path):
    # reference: the same derived experiment run by the ensemble stage directly (its members' times)
    from small_experiments import small_lti

    from gantry.io.sweep_values import derived_experiments
    from gantry.runner.options import RunOptions
    from gantry.runner.scenarios import run_scenarios
    from gantry.runner.sweeps import _sweep_item

    text = small_lti("sw", (10,), horizon=0.3).replace("simulation: {mcap: false}",
                                                        "simulation: {mcap: false, ensemble: {members: 3, seed: 1}}")
    text += "sweeps:\n  - name: s\n    parameter: model.beam.zeta\n    values: [0.02]\n    outputs: [settling]\n"
    (tmp_path / "sw.yaml").write_text(text)
    exp = load_experiment(tmp_path / "sw.yaml")
    opts = RunOptions(results_root=str(tmp_path / "r"))
    (value, derived), = derived_experiments(exp, exp.sweeps[0])
    row = _sweep_item((value, derived, exp.sweeps[0], opts))
    (key,) = [k for k in row if k.endswith(".members")]
    direct = run_scenarios(derived, opts)[0]["ensemble"]["runs"]
    assert row[key] == [{k: r[f"{k}_ms"] for k in ("joint", "tip", "head_y")} for r in direct]
    assert len(row[key]) == 3


def test_the_thesis_runs_the_per_beam_weights_of_beam_tuned():
    # reference: experiments/beam_tuned.yaml (the tuning study's snippet), which thesis.yaml repeats
    root = Path(__file__).resolve().parent.parent / "experiments"
    thesis, tuned = load_experiment(root / "thesis.yaml"), load_experiment(root / "beam_tuned.yaml")
    sweep = next(s for s in thesis.sweeps if s.name == "beam_mass_tuned")
    (own,) = tuned.sweeps
    assert sweep.parameters == own.parameters and sweep.values == own.values and len(sweep.values) == 7
    assert sweep.designs == own.designs == ["GS2-beam-tuned"]
    ids = {d.id: d for d in thesis.designs}
    assert ids["GS2-beam-tuned"] == tuned.designs[0]
