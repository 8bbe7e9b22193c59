"""`gantry design` on the LTI experiment: stored record and controller load back and are consistent."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from gantry.io.controller_store import load_design, position_controller
from gantry.runner import RunOptions, design

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def lti_designs(tmp_path_factory):
    out = tmp_path_factory.mktemp("res")
    summary = design(ROOT / "experiments" / "lti.yaml", RunOptions(results_root=out))
    return out, summary


def test_record_has_issue_fields(lti_designs):
    out, summary = lti_designs
    rec = json.loads((out / "lti" / "designs" / "LTI" / "record.json").read_text())
    for key in ("gamma", "verified_norm", "closed_loop_stable", "closed_loop_poles", "solver_status",
                "residuals", "reconstruction_cond", "versions"):
        assert key in rec, key
    assert rec["closed_loop_stable"] is True
    assert rec["verified_norm"] <= 1.02 * rec["gamma"]
    poles = np.array([complex(p["real"], p["imag"]) if isinstance(p, dict) else p
                      for p in rec["closed_loop_poles"]]) if isinstance(rec["closed_loop_poles"], list) else None
    if poles is None:  # stored as {"real": [...], "imag": [...]}
        cp = rec["closed_loop_poles"]
        poles = np.asarray(cp["real"]) + 1j * np.asarray(cp["imag"])
    assert np.all(poles.real < 0)


def test_stored_controller_loads_back_and_matches_zoh_of_continuous(lti_designs):
    from gantry.controllers.discretize import zoh_matrices

    out, _ = lti_designs
    d = load_design(out / "lti" / "designs" / "LTI")
    A, B, C, D = d.matrices("cont")
    Ad, Bd, Cd, Dd = d.matrices("zoh")
    # second computation of (3.14) from the stored continuous controller
    Ad2, Bd2 = zoh_matrices(A, B, d.record["T"])
    assert np.allclose(Ad, Ad2, rtol=1e-9, atol=1e-12) and np.allclose(Bd, Bd2, rtol=1e-9, atol=1e-12)
    assert A.shape[0] == 10  # thesis: "This controller then has an order of 10"
    ctrl = position_controller(d)
    assert ctrl.inputs == ("r", "e_J") and ctrl.n_states == 10


def test_design_cache_hit(lti_designs):
    out, _ = lti_designs
    again = design(ROOT / "experiments" / "lti.yaml", RunOptions(results_root=out))
    assert all(row["cached"] for row in again["designs"])
    gammas = {r["id"]: r["gamma"] for r in again["designs"]}
    # the gamma-reproducing reading lands at the thesis's 1.67 (Section 4.1.2), the literal reading does not
    assert gammas["LTI-1.67"] == pytest.approx(1.67, rel=0.01)
    assert gammas["LTI"] > 2.0


def test_design_work_of_experiment_and_sweeps_is_one_list_longest_first(tmp_path):
    # gantry run schedules the thesis's designs and the two beam-mass sweeps' 7 GS2 designs each in one pass
    from gantry.io.experiment_loader import load_experiment
    from gantry.runner.designs import DESIGN_COST, design_work
    from gantry.runner.sweeps import derived_experiments

    exp = load_experiment(Path(__file__).resolve().parent.parent / "experiments" / "thesis.yaml")
    swept = [x for sw in exp.sweeps for _, x in derived_experiments(exp, sw)]
    opts = RunOptions(results_root=tmp_path)
    items = design_work([exp, *swept, exp], opts)           # the experiment twice: no duplicates
    n = len(exp.designs)                                    # the thesis's 5 and the tuned designs
    assert [len(sw.values) for sw in exp.sweeps] == [7, 7]
    assert n >= 5 and len(items) == n + 14
    kinds = [spec.type for spec, _, _ in items]
    n_lti = sum(d.type == "LTI" for d in exp.designs)
    assert kinds[0] == "GS1" and kinds[-n_lti:] == ["LTI"] * n_lti
    costs = [DESIGN_COST[k] for k in kinds]
    assert costs == sorted(costs, reverse=True)
    assert len({cache for _, _, cache in items}) == n + 14  # the sweeps' beams have their own cache keys
    assert design_work([exp], RunOptions(results_root=tmp_path, force=True))[0][0].type == "GS1"


def test_optional_design_that_fails_is_reported_not_fatal(tmp_path):
    # an optional design whose LMIs are infeasible (a pole region no controller reaches: Re s < -5e4 rad/s
    # inside |s| < 6e4) is recorded with its reason; the run goes on and the other designs are stored
    (tmp_path / "o.yaml").write_text(
        "name: opt\ndescription: optional design\n"
        f"include: [{ROOT / 'experiments' / 'lti.yaml'}]\n"
        "designs:\n  - {id: LTI-fast, type: LTI, optional: true, "
        "synthesis: {pole_region: {min_decay: 50000, max_modulus: 60000}}}\n"
        "scenarios: []\ntables: [gamma]\n")
    out = tmp_path / "res"
    summary = design(tmp_path / "o.yaml", RunOptions(results_root=out))
    rows = {d["id"]: d for d in summary["designs"]}
    assert rows["LTI-fast"]["gamma"] is None and "infeasible" in rows["LTI-fast"]["error"]
    assert rows["LTI"]["gamma"] == pytest.approx(2.97, rel=0.01)
    index = json.loads((out / "opt" / "designs" / "index.json").read_text())
    assert {d["id"] for d in index} == {"LTI", "LTI-1.67", "LTI-fast"}
    assert not (out / "opt" / "designs" / "LTI-fast").exists()      # nothing stored for the failed design


def test_optional_design_cannot_be_simulated(tmp_path):
    from gantry.errors import ConfigError
    from gantry.io.experiment_loader import load_experiment

    (tmp_path / "o.yaml").write_text(
        "name: opt\ndescription: optional design\n"
        "designs:\n  - {id: A, type: LTI, optional: true}\n"
        "scenarios:\n  - controllers: [A]\n    profiles: [{distance_mm: 10, type: smooth}]\n    heads: [moving]\n")
    with pytest.raises(ConfigError, match="optional"):
        load_experiment(tmp_path / "o.yaml")


def test_solver_accuracy_warnings_go_into_the_record_not_the_terminal(tmp_path, monkeypatch, recwarn):
    # a design whose solver warned (twice the same message, once another) keeps the messages with their
    # counts in its record, or in its failure file when it then fails; nothing escapes to the caller
    import warnings

    from gantry.errors import SolverAccuracyWarning, VerificationError
    from gantry.io.experiment_loader import load_experiment
    from gantry.runner import adapters
    from gantry.runner.designs import _work, failure_file

    def noisy(spec, params, fail=False):
        for m in ("step 1 inaccurate", "step 1 inaccurate", "step 2 inaccurate"):
            warnings.warn(m, SolverAccuracyWarning)
        if fail:
            raise VerificationError("dense-grid check failed")
        return real(spec, params)

    real = adapters.run_design_spec
    exp = load_experiment(ROOT / "experiments" / "lti.yaml")
    spec, params = exp.designs[0], exp.model.parameters()
    monkeypatch.setattr(adapters, "run_design_spec", noisy)
    _work((spec, params, tmp_path / "ok"))
    expected = [{"message": "step 1 inaccurate", "count": 2}, {"message": "step 2 inaccurate", "count": 1}]
    assert load_design(tmp_path / "ok").record["solver_warnings"] == expected
    monkeypatch.setattr(adapters, "run_design_spec", lambda s, p: noisy(s, p, fail=True))
    _work((spec, params, tmp_path / "bad", True))
    assert json.loads(failure_file(tmp_path / "bad").read_text())["solver_warnings"] == expected
    assert not [w for w in recwarn if issubclass(w.category, SolverAccuracyWarning)]
