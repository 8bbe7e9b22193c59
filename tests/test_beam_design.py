"""Tests of the beam redesign (Section 5.2, Appendix A, Tables 5.2 and A.1)."""

from __future__ import annotations

import math

import pytest

from gantry.beam_design.section import (
    RATIO_AT_LIMIT,
    THESIS_BEAMS,
    HollowSquareSection,
    hollow_square_section,
    section_at_ratio,
    thesis_beam,
)
from gantry.beam_design.stresses import (
    beam_stresses,
    bending_stress,
    shear_stress_shear_force,
    shear_stress_torsion,
)
from gantry.errors import ParameterError
from gantry.reports.foundation import table_5_2_rows, table_a_1_rows

M_B0, I_z0, M_H, z_H, l = 8.72, 3.868e-7, 7.57, -0.058, 0.8


def _rows(thesis):
    return {r["beam_mass_pct"]: r for r in thesis["table_5_2_and_a_1"]}


def test_beam_inputs_match_thesis(thesis):
    # the program's design inputs (M_B %, I_z %, a_max) vs the printed Table 5.2
    ref = thesis["table_5_2_and_a_1"]
    assert [(s.beam_mass_pct, s.I_z_pct, s.a_max) for s in THESIS_BEAMS] == \
        [(r["beam_mass_pct"], r["I_z_pct"], r["a_max"]) for r in ref]


@pytest.mark.parametrize("spec", THESIS_BEAMS, ids=lambda s: f"{s.beam_mass_pct}%")
def test_dimensions_table_5_2(thesis, spec):
    # Table 5.2: b, b_i printed in cm to 0.01 cm
    r = _rows(thesis)[spec.beam_mass_pct]
    sec, _, capped = thesis_beam(spec.beam_mass_pct)
    assert sec.b * 100 == pytest.approx(r["b_cm"], abs=0.01)
    assert sec.b_i * 100 == pytest.approx(r["b_i_cm"], abs=0.01)
    assert sec.ratio < 0.9
    assert capped == (spec.beam_mass_pct == 10)
    # mass is always the requested one (5.3)
    assert sec.M_B == pytest.approx(spec.beam_mass_pct / 100 * M_B0, rel=1e-12)


@pytest.mark.parametrize("spec", THESIS_BEAMS, ids=lambda s: f"{s.beam_mass_pct}%")
def test_stresses_table_a_1(thesis, spec):
    # Table A.1: sigma_max (5.8), tau_max_1 (A.4), tau_max_2 (A.7) in MPa
    r = _rows(thesis)[spec.beam_mass_pct]
    sec, _, _ = thesis_beam(spec.beam_mass_pct)
    st = beam_stresses(sec, a_max=spec.a_max)
    assert st.sigma_max / 1e6 == pytest.approx(r["sigma_max"], rel=0.01)
    assert st.tau_max_1 / 1e6 == pytest.approx(r["tau_max_1"], rel=0.01)
    assert st.tau_max_2 / 1e6 == pytest.approx(r["tau_max_2"], rel=0.01)
    assert st.ok  # all thesis beams are inside the linear elastic range at 200 MPa


def test_printed_rows_at_the_limit(thesis):
    # decision (docs/motion.md): 30 % and 20 % printed pairs are admissible (b_i/b just
    # below 0.9); the 10 % pair (I_z = 4.0 %) gives b_i/b = 0.9010 and is rejected
    for pct, I_pct in ((30, 35.6), (20, 15.8)):
        sec = hollow_square_section(pct / 100 * M_B0, I_pct / 100 * I_z0)
        assert 0.8998 < sec.ratio < 0.9
    with pytest.raises(ParameterError, match=r"b_i/b = 0\.9010\d must be < 0\.9"):
        hollow_square_section(0.1 * M_B0, 0.04 * I_z0)
    literal = hollow_square_section(0.1 * M_B0, 0.04 * I_z0, check_buckling=False)
    assert literal.b * 100 == pytest.approx(2.7166, abs=1e-4)  # 0.017 cm off the printed 2.70
    capped, _, flag = thesis_beam(10)
    assert flag and capped.ratio == pytest.approx(RATIO_AT_LIMIT)
    assert capped.I_z / I_z0 * 100 == pytest.approx(4.0, abs=0.05)  # 3.95 % rounds to the printed 4.0


def test_section_round_trip_analytic():
    # (5.3)-(5.4) inverted, then re-evaluated from the widths
    sec = hollow_square_section(5.0, 2.5e-7, rho=7850, l=0.8)
    assert sec.M_B == pytest.approx(5.0, rel=1e-13)
    assert sec.I_z == pytest.approx(2.5e-7, rel=1e-12)
    assert sec.A_cs == pytest.approx(5.0 / (7850 * 0.8), rel=1e-13)
    # solid square limit: I_z = A^2/12 gives b_i = 0
    A = 5.0 / (7850 * 0.8)
    solid = hollow_square_section(5.0, A**2 / 12)
    assert solid.b_i == pytest.approx(0.0, abs=1e-9) and solid.b == pytest.approx(math.sqrt(A))
    sr = section_at_ratio(5.0, ratio=0.8)
    assert sr.ratio == pytest.approx(0.8) and sr.M_B == pytest.approx(5.0)


def test_bending_stress_from_moment():
    # second route: sigma = M_b,max c / I_z (5.6) with M_b,max = M_H a l + M_B a l / 2 (5.7)
    sec = HollowSquareSection(b=0.05, b_i=0.04)
    a = 28.0
    M_b = M_H * a * l + 0.5 * sec.M_B * a * l
    assert bending_stress(sec, a_max=a) == pytest.approx(M_b * (sec.b / 2) / sec.I_z, rel=1e-13)
    # (A.1): tau = V Q / (I_z b) with V = (M_B + M_H) a (A.3), Q = (b^3 - b_i^3)/8 (A.2)
    V = (sec.M_B + M_H) * a
    assert shear_stress_shear_force(sec, a_max=a) == pytest.approx(V * sec.Q / (sec.I_z * sec.b), rel=1e-13)
    # (A.6): tau = M_t / (2 t A_m), M_t = M_H a |z_H| (A.5), t = b - b_i, A_m = ((b + b_i)/2)^2
    M_t = M_H * a * abs(z_H)
    A_m = ((sec.b + sec.b_i) / 2) ** 2
    assert shear_stress_torsion(sec, a_max=a) == pytest.approx(M_t / (2 * (sec.b - sec.b_i) * A_m), rel=1e-13)


def test_stress_proportional_to_acceleration():
    # (5.8): a 30 % larger acceleration raises sigma by 30 % (Section 5.2 remark)
    sec, spec, _ = thesis_beam(10)
    s1 = beam_stresses(sec, a_max=spec.a_max)
    s2 = beam_stresses(sec, a_max=1.3 * spec.a_max)
    assert s2.sigma_max == pytest.approx(1.3 * s1.sigma_max, rel=1e-13)
    assert not s2.sigma_ok and s2.tau_1_ok and s2.tau_2_ok  # 243 MPa > 200 MPa
    with pytest.raises(ParameterError, match=r"sigma_max = 242\.\d MPa \(5\.8\) must be < sigma_y = 200 MPa"):
        s2.check_yield()
    assert s1.check_yield() is s1


def test_shear_yield_message():
    sec = HollowSquareSection(b=0.01, b_i=0.0089)
    st = beam_stresses(sec, a_max=3000.0, sigma_y=700e6)
    assert not st.tau_2_ok
    with pytest.raises(ParameterError, match=r"tau_max_2 = .* MPa \(A\.7\) must be < sigma_y/2 = 350 MPa"):
        st.check_yield()


def test_report_rows(thesis):
    rows52, rowsA1 = table_5_2_rows(), table_a_1_rows()
    assert [r["beam_mass_pct"] for r in rows52] == [r["beam_mass_pct"] for r in thesis["table_5_2_and_a_1"]]
    for r52, rA1 in zip(rows52, rowsA1, strict=True):
        assert "tau_max_1" not in r52 and "tau_max_1" in rA1
        assert r52["b_cm"] == pytest.approx(r52["b_cm_thesis"], abs=0.01)
        assert rA1["tau_max_2"] == pytest.approx(rA1["tau_max_2_thesis"], rel=0.01)
        assert r52["sigma_max_at_a_opt"] >= r52["sigma_max"] * 0.98


@pytest.mark.parametrize("call, match", [
    (lambda: hollow_square_section(0.0, 1e-7), r"'M_B'.*> 0"),
    (lambda: hollow_square_section(8.72, -1e-7), r"'I_z'.*> 0"),
    (lambda: hollow_square_section(8.72, 1e-8), r"'I_z'.*>= .* m\^4 \(solid square"),
    (lambda: hollow_square_section(8.72, 1e-5), r"b_i/b = 0\.9\d+ must be < 0\.9"),
    (lambda: section_at_ratio(8.72, ratio=0.9), r"b_i/b = 0\.90000 must be < 0\.9"),
    (lambda: HollowSquareSection(b=0.04, b_i=0.05), r"'b_i'.*\[0.0, 0.04\)"),
    (lambda: thesis_beam(33), r"'beam_mass_pct'.*one of"),
    (lambda: beam_stresses(HollowSquareSection(b=0.05, b_i=0.04), a_max=0.0), r"'a_max'.*> 0"),
    (lambda: beam_stresses(HollowSquareSection(b=0.05, b_i=0.04), a_max=1.0, sigma_y=-1), r"'sigma_y'.*> 0"),
])
def test_bad_beam_input(call, match):
    with pytest.raises(ParameterError, match=match):
        call()
