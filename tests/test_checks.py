"""The one check record (gantry.synthesis.checks.Check) of the LTI and GS results.

References: a live second algorithm for the H-inf norm (python-control's ``linfnorm``, SLICOT AB13DD,
where gantry's own norm is a Hamiltonian bisection), numpy's eigenvalues of the closed loop built by
hand, and the pole region's definition (|s| < r).
"""

from __future__ import annotations

import ast
from pathlib import Path

import control
import numpy as np
import pytest

from gantry.synthesis.checks import Check, failed_checks
from gantry.synthesis.pole_region import PoleRegion
from gantry.synthesis.verify import check_controller
from gantry.systems.plant import GeneralizedPlant

GANTRY = Path(__file__).resolve().parent.parent / "gantry"


def _plant() -> GeneralizedPlant:
    # x' = x + w1 + u, z = [x; 0.1 u], y = x + w2: unstable open loop, stabilized by u = -k y
    return GeneralizedPlant.from_matrices(A=[[1.0]], B1=[[1.0, 0.0]], B2=[[1.0]], C1=[[1.0], [0.0]], C2=[[1.0]],
                                          D12=[[0.0], [0.1]], D21=[[0.0, 1.0]])


def _static(k: float):
    return (np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[-k]]))


def _reference_norm(k: float) -> float:
    # closed loop by hand: x' = (1 - k) x + w1 - k w2, z = [x; -0.1 k (x + w2)]
    sys = control.ss([[1.0 - k]], [[1.0, -k]], [[1.0], [-0.1 * k]], [[0.0, 0.0], [0.0, -0.1 * k]])
    return float(control.linfnorm(sys)[0])


def test_verification_checks_against_a_second_norm_algorithm():
    k = 3.0
    ref = _reference_norm(k)
    rep = check_controller(_plant(), _static(k), gamma=1.1 * ref, tol=0.0)
    by = {c.name: c for c in rep.checks}
    assert list(by) == ["closed_loop_stable", "hinf_norm"]
    assert by["closed_loop_stable"].passed and by["closed_loop_stable"].value == pytest.approx(1.0 - k, rel=1e-12)
    assert by["hinf_norm"].value == pytest.approx(ref, rel=1e-6) and by["hinf_norm"].limit == pytest.approx(1.1 * ref)
    assert by["hinf_norm"].passed and rep.passed and failed_checks(rep.checks) == []


def test_a_failed_check_is_named_and_the_report_fails():
    k = 3.0
    ref = _reference_norm(k)
    rep = check_controller(_plant(), _static(k), gamma=0.9 * ref, tol=0.01)
    bad = failed_checks(rep.checks)
    assert [c.name for c in bad] == ["hinf_norm"] and not rep.passed
    assert bad[0].value > bad[0].limit == pytest.approx(0.9 * ref * 1.01)
    unstable = check_controller(_plant(), _static(0.5), gamma=10.0)        # pole at +0.5
    assert [c.name for c in failed_checks(unstable.checks)] == ["closed_loop_stable", "hinf_norm"]
    assert unstable.checks[0].value == pytest.approx(0.5)


def test_pole_region_and_reconstruction_checks_appear_when_asked_for():
    # pole at 1 - k = -2: inside |s| < 3 (margin 1), outside |s| < 1.5 (margin -0.5)
    ok = check_controller(_plant(), _static(3.0), gamma=10.0, pole_region=PoleRegion(max_modulus=3.0),
                          reconstruction_cond=50.0, max_cond=100.0)
    by = {c.name: c for c in ok.checks}
    assert by["pole_region"].passed and by["pole_region"].value == pytest.approx(1.0)
    assert by["reconstruction_cond"].passed and (by["reconstruction_cond"].value, by["reconstruction_cond"].limit) == (50.0, 100.0)
    bad = check_controller(_plant(), _static(3.0), gamma=10.0, pole_region=PoleRegion(max_modulus=1.5),
                           reconstruction_cond=500.0, max_cond=100.0)
    assert sorted(c.name for c in failed_checks(bad.checks)) == ["pole_region", "reconstruction_cond"]
    assert {c.name: c for c in bad.checks}["pole_region"].value == pytest.approx(-0.5)


def test_record_is_json_safe():
    rec = Check("hinf_norm", False, float("inf"), 2.0, "unstable").to_record()
    assert rec == {"name": "hinf_norm", "passed": False, "value": "inf", "limit": 2.0, "detail": "unstable"}


def test_check_is_defined_in_one_place():
    defs = [p.relative_to(GANTRY).as_posix() for p in GANTRY.rglob("*.py")
            for n in ast.walk(ast.parse(p.read_text(encoding="utf-8")))
            if isinstance(n, ast.ClassDef) and n.name == "Check"]
    assert defs == ["synthesis/checks.py"]
