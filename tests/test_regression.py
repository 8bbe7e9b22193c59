"""Regression comparison logic of ``gantry check`` (no simulation needed)."""

from gantry.runner.regression import compare, current_values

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
