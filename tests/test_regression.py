"""``gantry check``: the comparison logic (no simulation needed), and a check that can fail (CLI)."""

import json

import pytest
from small_experiments import small_lti

from gantry.errors import ConfigError
from gantry.runner.regression import compare, current_values, read_baseline

BASE = {"designs": {"LTI": {"gamma": 2.0}},
        "scenarios": {"s1": {"joint_ms": 370.0, "tip_ms": 371.0}, "s2": {"joint_ms": None}}}


def _now(gamma=2.0, joint=370.0, tip=371.0, s2=None):
    return {"designs": {"LTI": {"gamma": gamma}},
            "scenarios": {"s1": {"joint_ms": joint, "tip_ms": tip}, "s2": {"joint_ms": s2}}}


def test_identical_passes():
    failures, n = compare(BASE, _now(), settling_tol_ms=1.0, gamma_rtol=0.01)
    assert failures == [] and n == 4


def test_settling_shift_beyond_tolerance_fails():
    failures, _ = compare(BASE, _now(joint=371.5), settling_tol_ms=1.0, gamma_rtol=0.01)
    assert len(failures) == 1 and "joint_ms 371.50 ms vs baseline 370.00" in failures[0]
    failures, _ = compare(BASE, _now(joint=370.9), settling_tol_ms=1.0, gamma_rtol=0.01)
    assert failures == []


def test_gamma_shift_beyond_tolerance_fails():
    failures, _ = compare(BASE, _now(gamma=2.03), settling_tol_ms=1.0, gamma_rtol=0.01)
    assert len(failures) == 1 and "gamma" in failures[0]


def test_settled_state_change_fails():
    failures, _ = compare(BASE, _now(s2=300.0), settling_tol_ms=1.0, gamma_rtol=0.01)
    assert len(failures) == 1 and "not settled" in failures[0]


def test_missing_entries_fail():
    failures, _ = compare(BASE, {"designs": {}, "scenarios": {}}, settling_tol_ms=1.0, gamma_rtol=0.01)
    assert len(failures) == 3


def test_current_values_shape():
    now = current_values([{"id": "LTI", "gamma": 1.5}],
                         [{"id": "s", "settling": {"joint": {"settled": True, "time_ms": 3.0},
                                                    "tip": {"settled": False, "time_ms": None}}}])
    assert now == {"designs": {"LTI": {"gamma": 1.5}}, "scenarios": {"s": {"joint_ms": 3.0, "tip_ms": None}}}


# --------------------------------------------------------------------------- a check that can fail (issue 12)
def test_empty_baseline_fails():
    failures, n = compare({}, _now(), settling_tol_ms=1.0, gamma_rtol=0.01)
    assert n == 0 and len(failures) == 4           # 1 design + 2 scenarios + "0 of 4 values" summary
    assert failures[-1] == "the baseline covers 0 of the 4 values this experiment produces"


def test_scenario_missing_on_either_side_fails():
    now = _now()
    now["scenarios"]["s3"] = {"joint_ms": 100.0}
    failures, n = compare(BASE, now, settling_tol_ms=1.0, gamma_rtol=0.01)
    assert "scenario s3: simulated now but not in the baseline" in failures and n == 4
    del now["scenarios"]["s1"]
    failures, _ = compare(BASE, now, settling_tol_ms=1.0, gamma_rtol=0.01)
    assert "scenario s1: in the baseline but not simulated now" in failures


def test_value_missing_on_either_side_fails():
    now = _now()
    now["scenarios"]["s1"]["head_x_ms"] = 270.0
    failures, n = compare(BASE, now, settling_tol_ms=1.0, gamma_rtol=0.01)
    assert failures == ["scenario s1: head_x_ms produced now (270.00 ms) but not in the baseline",
                        "the baseline covers 4 of the 5 values this experiment produces"] and n == 4
    del now["scenarios"]["s1"]["tip_ms"]
    failures, _ = compare(BASE, now, settling_tol_ms=1.0, gamma_rtol=0.01)
    assert "scenario s1: tip_ms in the baseline but not produced now" in failures


def test_settled_to_not_settled_fails():
    failures, _ = compare(BASE, _now(joint=None), settling_tol_ms=1.0, gamma_rtol=0.01)
    assert failures == ["scenario s1: joint_ms not settled vs baseline 370.00 ms"]


def test_design_computed_now_but_not_in_baseline_fails():
    now = _now()
    now["designs"]["GS2"] = {"gamma": 10.9}
    failures, _ = compare(BASE, now, settling_tol_ms=1.0, gamma_rtol=0.01)
    assert failures[0] == "design GS2: computed now (gamma 10.9) but not in the baseline"


@pytest.mark.parametrize("text, match", [
    ("{", "not valid JSON"),
    ("[]", "must be a JSON object"),
    ('{"designs": []}', "'designs' must be an object"),
    ('{"scenarios": {"s": {"joint_ms": "fast"}}}', r"scenarios\.s\.joint_ms = 'fast'; allowed keys"),
    ('{"designs": {"LTI": {"gamma": true}}}', r"designs\.LTI\.gamma = True"),
])
def test_bad_baseline_is_config_error(tmp_path, text, match):
    p = tmp_path / "b.json"
    p.write_text(text)
    with pytest.raises(ConfigError, match=match):
        read_baseline(p)


SMALL = small_lti("small", (10,), horizon=0.4)


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    from typer.testing import CliRunner

    from cli.main import app

    root = tmp_path_factory.mktemp("check")
    (root / "small.yaml").write_text(SMALL)
    cli = CliRunner()

    def check(*extra):
        res = cli.invoke(app, ["check", str(root / "small.yaml"), "--results", str(root / "results"),
                               "--baseline", str(root / "base.json"), *extra])
        return res.exit_code, " ".join(res.output.split())
    return root, check


def test_check_cli_fails_on_nothing_and_passes_after_update(small):
    root, check = small
    (root / "base.json").write_text("{}")
    code, out = check()
    assert code == 1 and "check FAILED (0 of 6 values compared" in out
    assert "the baseline covers 0 of the 6 values this experiment produces" in out
    code, out = check("--update")
    assert code == 0 and "baseline written" in out
    written = json.loads((root / "base.json").read_text())
    assert set(written["scenarios"]) == {"LTI-10mm-smooth-moving"} and set(written["designs"]) == {"LTI"}
    code, out = check()
    assert code == 0 and "check passed (6 of 6 values compared" in out
    # a settled value turned into "not settled" in the baseline: fails
    edited = json.loads((root / "base.json").read_text())
    edited["scenarios"]["LTI-10mm-smooth-moving"]["joint_ms"] = None
    (root / "base.json").write_text(json.dumps(edited))
    code, out = check()
    assert code == 1 and "joint_ms" in out and "vs baseline not settled" in out
    (root / "base.json").write_text("[1, 2]")
    code, out = check()
    assert code == 2 and "must be a JSON object" in out


def test_final_joint_error_is_compared_where_the_baseline_has_it():
    # a loop that does not settle is still regressed: by its final joint error (1 um tolerance)
    base = {"designs": {}, "scenarios": {"s": {"joint_ms": None, "final_error_um": 26.1}}}
    now = {"designs": {}, "scenarios": {"s": {"joint_ms": None, "final_error_um": 26.6}}}
    failures, n = compare(base, now, settling_tol_ms=1.0, gamma_rtol=0.01, final_error_tol_um=1.0)
    assert failures == [] and n == 2
    now["scenarios"]["s"]["final_error_um"] = 27.3
    failures, _ = compare(base, now, settling_tol_ms=1.0, gamma_rtol=0.01, final_error_tol_um=1.0)
    assert len(failures) == 1 and "final_error_um" in failures[0]
    # produced now but not in the baseline: the baseline no longer covers every value
    failures, _ = compare({"designs": {}, "scenarios": {"s": {"joint_ms": None}}}, now,
                          settling_tol_ms=1.0, gamma_rtol=0.01)
    assert any("covers 1 of the 2" in f for f in failures)
    rows = current_values([], [{"id": "s", "settling": {"joint": {"settled": False, "time_ms": None}},
                                "metrics": {"final_error_um": 26.1}}])
    assert rows["scenarios"]["s"] == {"joint_ms": None, "final_error_um": 26.1}


def test_update_with_set_is_refused_without_an_explicit_baseline(tmp_path):
    from gantry.runner import RunOptions, check

    (tmp_path / "small.yaml").write_text(SMALL)
    opts = RunOptions(results_root=tmp_path / "results", overrides=("designs.LTI.weights.W_d1=1e5",))
    with pytest.raises(ConfigError, match="overridden experiment"):
        check(tmp_path / "small.yaml", opts, update=True)
    assert not (tmp_path / "results").exists() or not list((tmp_path / "results").rglob("*.json"))


# --------------------------------------------------------------------------- ensembles (issue 27)
# 16 members 350, 352, ..., 380 ms: the 99.9 % interval of the median is [x_(2), x_(15)] = [352, 378] ms
MEMBERS = [350.0 + 2 * i for i in range(16)]


def _ens(joint=370.0, median=365.0, frac=1.0, sha="a" * 64, members=MEMBERS):
    return {"designs": {"LTI": {"gamma": 2.0, "controller_sha256": sha}},
            "scenarios": {"s1": {"controller": "LTI", "joint_ms": joint, "members": len(members),
                                 "joint_median_ms": median, "joint_settled_frac": frac, "joint_members_ms": members,
                                 "tip_median_ms": 380.0, "tip_settled_frac": 1.0, "tip_members_ms": [380.0] * 16}}}


def test_the_interval_of_a_median_is_a_pair_of_order_statistics():
    from scipy.stats import binom

    from gantry.analysis.distribution import median_interval

    assert median_interval(MEMBERS) == (352.0, 378.0)
    # k = 2 for N = 16: P(B < 2) = 2.6e-4 <= 5e-4 < P(B < 3) = 2.1e-3
    assert binom.cdf(1, 16, 0.5) <= 5e-4 < binom.cdf(2, 16, 0.5)
    assert median_interval([1.0, None, 3.0, None] * 4) == (1.0, float("inf"))
    assert median_interval([1.0, 2.0, 3.0]) == (float("-inf"), float("inf"))     # too few members for 99.9 %


def test_with_the_baselines_controller_the_nominal_run_is_compared_exactly():
    failures, n = compare(_ens(), _ens(joint=390.0), settling_tol_ms=1.0, gamma_rtol=0.01)
    assert failures == ["scenario s1: joint_ms 390.00 ms vs baseline 370.00 ms (tolerance 1.0 ms)"] and n == 6


def test_with_another_controller_the_ensemble_judges_the_run():
    notes: list[str] = []
    failures, n = compare(_ens(), _ens(joint=520.0, median=378.9, sha="b" * 64), settling_tol_ms=1.0,
                          gamma_rtol=0.01, notes=notes)
    assert failures == [] and n == 5       # gamma + 2 medians + 2 settled shares; joint_ms judged by them
    assert notes and "controller LTI differs from the baseline's" in notes[0]
    failures, _ = compare(_ens(), _ens(median=379.1, sha="b" * 64), settling_tol_ms=1.0, gamma_rtol=0.01)
    assert len(failures) == 1 and "ensemble median joint 379.10 ms vs baseline 365.00 ms, outside the baseline's " \
        "99.9% interval of the median [352.00 ms, 378.00 ms] over 16 members" in failures[0]
    failures, _ = compare(_ens(), _ens(median=None, sha="b" * 64), settling_tol_ms=1.0, gamma_rtol=0.01)
    assert len(failures) == 1 and "median joint not settled" in failures[0]
    # a settled share of 1 tolerates two flips of 16 (3 sqrt(0) + 2/16), not three
    assert compare(_ens(), _ens(frac=14 / 16, sha="b" * 64), settling_tol_ms=1.0, gamma_rtol=0.01)[0] == []
    failures, _ = compare(_ens(), _ens(frac=13 / 16, sha="b" * 64), settling_tol_ms=1.0, gamma_rtol=0.01)
    assert len(failures) == 1 and "settled in 0.8125 of the members vs 1.0" in failures[0]


def test_an_ensemble_baseline_needs_an_ensemble_now(tmp_path):
    now = _ens()
    for k in [k for k in now["scenarios"]["s1"] if "median" in k or "frac" in k or "members" in k]:
        del now["scenarios"]["s1"][k]
    failures, _ = compare(_ens(), now, settling_tol_ms=1.0, gamma_rtol=0.01)
    assert "ensemble statistics in the baseline but no ensemble now" in failures[0]
    (tmp_path / "b.json").write_text(json.dumps(_ens()))
    assert read_baseline(tmp_path / "b.json")["designs"]["LTI"]["controller_sha256"] == "a" * 64
    (tmp_path / "c.json").write_text(json.dumps(_ens(sha="../../x")))
    with pytest.raises(ConfigError, match=r"designs\.LTI\.controller_sha256 = '\.\./\.\./x'; must be a hash"):
        read_baseline(tmp_path / "c.json")
    (tmp_path / "d.json").write_text(json.dumps(_ens(members=["x"] * 16)))
    with pytest.raises(ConfigError, match=r"scenarios\.s1\.joint_members_ms must be a list of finite numbers"):
        read_baseline(tmp_path / "d.json")
