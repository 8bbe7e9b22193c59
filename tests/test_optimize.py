"""Tests of the time-optimal positioning study (Section 5.1, Table 5.1)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from gantry.errors import InfeasibleError, ParameterError
from gantry.motion.force import peak_force
from gantry.motion.optimize import (
    SECTION_5_1,
    beam_mass_study,
    max_feasible_a_max,
    optimize_positioning,
)
from gantry.motion.profile import jerk_limited_profile
from gantry.reports.foundation import table_5_1_rows


@pytest.fixture(scope="module")
def study(thesis):
    fractions = tuple(r["beam_mass_pct"] / 100 for r in thesis["table_5_1"])
    return beam_mass_study(fractions)


def test_section_5_1_problem_data(thesis):
    # Section 5.1 text: 0.5 m, t_r = 0.01 s, |F| <= 890 N, F_v = 100, F_c = 50
    assert SECTION_5_1 == {"distance": 0.5, "t_r": 0.01, "F_max": 890.0, "F_v": 100.0, "F_c": 50.0}
    assert SECTION_5_1["F_v"] == thesis["table_2_1"]["F_v"] and SECTION_5_1["F_c"] == thesis["table_2_1"]["F_c"]


def test_T_s_within_1_percent(study, thesis):
    # Table 5.1 T_s (printed in ms)
    for case, row in zip(study, thesis["table_5_1"], strict=True):
        assert case.optimum.T_s * 1e3 == pytest.approx(row["T_s_ms"], rel=0.01), row


def test_mass_ratios(study, thesis):
    # Table 5.1 M/M_0 (printed to 0.1 %)
    for case, row in zip(study, thesis["table_5_1"], strict=True):
        assert case.mass_ratio * 100 == pytest.approx(row["total_mass_pct"], rel=1e-3)


def test_optimum_parameters_near_thesis(study, thesis):
    # the thesis rounds a_max to 0.5-1 m/s^2 and v_max to 0.1 m/s; the optimum is flat
    # (30 % row: ours 30.9 m/s^2, 3.12 m/s vs printed 30, 3.2 -- 3 % apart)
    for case, row in zip(study, thesis["table_5_1"], strict=True):
        assert case.optimum.a_max == pytest.approx(row["a_max"], rel=0.035)
        assert case.optimum.v_max == pytest.approx(row["v_max"], rel=0.035)
        assert case.optimum.peak_force == pytest.approx(890.0, rel=1e-9)  # constraint active


def test_optimum_beats_thesis_rounded_parameters(study, thesis):
    # thesis's own (a_max, v_max): feasible and no faster than our optimum,
    # except the 40 % row: 29.5 m/s^2 with 3.1 m/s needs 890.1 N (0.1 N, 0.01 % over the limit)
    p = SECTION_5_1
    for case, row in zip(study, thesis["table_5_1"], strict=True):
        prof = jerk_limited_profile(p["distance"], v_max=row["v_max"], a_max=row["a_max"], t_r=p["t_r"])
        F = peak_force(prof, M=case.M, F_v=p["F_v"], F_c=p["F_c"]).F_peak
        if row["beam_mass_pct"] == 40:
            assert 890.0 < F < 890.2
        else:
            assert F <= 890.0
            assert case.optimum.T_s <= prof.duration
        # the thesis's T_s is the total profile duration of its parameters (to +-3 ms; 30 % row 272.9 vs 270)
        assert prof.duration * 1e3 == pytest.approx(row["T_s_ms"], abs=3.0)


def test_100_percent_row_is_profile_duration(thesis):
    # evidence that T_s is the total duration: 0.5/2.8 + 2.8/24 + 0.01 s = 305.24 ms vs printed 305
    prof = jerk_limited_profile(0.5, v_max=2.8, a_max=24.0, t_r=0.01)
    assert prof.duration * 1e3 == pytest.approx(thesis["table_5_1"][0]["T_s_ms"], abs=0.5)


@pytest.mark.parametrize("frac", [1.0, 0.4, 0.1])
def test_against_closed_form(frac):
    # second algorithm: with both limits reached and the force peak at the end of the
    # plateau, a(v) = (F_max - F_c - F_v v) / (M - F_v t_r / 2) and T(v) = D/v + v/a + t_r
    M = 7.41 + frac * 8.72 + 7.57
    D, t_r, F_max, F_v, F_c = 0.5, 0.01, 890.0, 100.0, 50.0
    a_of_v = lambda v: (F_max - F_c - F_v * v) / (M - F_v * t_r / 2)
    res = minimize_scalar(lambda v: D / v + v / a_of_v(v) + t_r, bounds=(0.5, 8.0), method="bounded",
                          options={"xatol": 1e-12})
    opt = optimize_positioning(D, M=M, t_r=t_r, F_max=F_max, F_v=F_v, F_c=F_c)
    assert opt.T_s == pytest.approx(res.fun, rel=1e-9)
    assert opt.v_max == pytest.approx(res.x, rel=1e-4)
    assert opt.a_max == pytest.approx(a_of_v(res.x), rel=1e-4)


def test_max_feasible_a_max_boundary():
    kw = dict(v_max=2.8, t_r=0.01, M=23.7, F_v=100.0, F_c=50.0, F_max=890.0)
    a = max_feasible_a_max(0.5, **kw)
    # analytic: 23.2 a + 100 * 2.8 + 50 = 890
    assert a == pytest.approx((890 - 50 - 280) / 23.2, rel=1e-10)
    prof = jerk_limited_profile(0.5, v_max=2.8, a_max=a, t_r=0.01)
    assert peak_force(prof, M=23.7, F_v=100, F_c=50).F_peak <= 890.0


def test_short_move_optimum_is_force_feasible():
    # a short move where v_max is never reached: the optimum still satisfies (5.1)
    opt = optimize_positioning(0.01, M=23.7, t_r=0.01)
    assert opt.profile.phases.t_v < 1e-9  # never cruises
    assert opt.v_max == pytest.approx(opt.profile.peak_velocity, rel=1e-12)
    assert opt.peak_force <= 890.0 + 1e-9
    # a slightly larger a_max would break the force limit
    prof = jerk_limited_profile(0.01, v_max=opt.v_max, a_max=opt.a_max * 1.001, t_r=0.01)
    assert peak_force(prof, M=23.7, F_v=100, F_c=50).F_peak > 890.0


def test_no_viscous_friction_analytic():
    # F_v = 0: the peak force M a + F_c does not depend on v, so the optimum never cruises:
    # a = (F_max - F_c)/M and T = 2 (v_p/a + t_r) with v_p^2/a + v_p t_r = D (no_cruise case)
    M, D, t_r = 23.7, 0.5, 0.01
    opt = optimize_positioning(D, M=M, t_r=t_r, F_v=0.0, F_c=50.0)
    a = 840.0 / M
    v_p = np.roots([1 / a, t_r, -D]).max()
    assert opt.a_max == pytest.approx(a, rel=1e-9)
    assert opt.T_s == pytest.approx(2 * (v_p / a + t_r), rel=1e-9)
    assert opt.v_max == pytest.approx(v_p, rel=1e-9)


def test_table_5_1_rows(thesis):
    rows = table_5_1_rows()
    assert len(rows) == len(thesis["table_5_1"])
    for r, ref in zip(rows, thesis["table_5_1"], strict=True):
        for key in ("total_mass_pct", "a_max", "v_max", "T_s_ms"):
            assert r[f"{key}_thesis"] == ref[key]
        assert r["T_s_ms"] == pytest.approx(r["T_s_ms_thesis"], rel=0.01)
        assert r["thesis_params_feasible"] == (r["beam_mass_pct"] != 40)
        assert np.isfinite(r["T_s_ms_at_thesis_params"])


@pytest.mark.parametrize("call, exc, match", [
    (lambda: optimize_positioning(0.0, M=23.7), ParameterError, r"'distance'.*!= 0"),
    (lambda: optimize_positioning(0.5, M=-1.0), ParameterError, r"'M'.*> 0"),
    (lambda: optimize_positioning(0.5, M=23.7, t_r=0.0), ParameterError, r"'t_r'.*> 0"),
    (lambda: optimize_positioning(0.5, M=23.7, F_c=900.0), InfeasibleError, r"F_c = 900.0 N must be < F_max"),
    (lambda: optimize_positioning(0.5, M=23.7, n_grid=2), ParameterError, r"'n_grid'.*>= 5"),
    (lambda: max_feasible_a_max(0.5, v_max=0.0, t_r=0.01, M=23.7, F_v=100, F_c=50, F_max=890),
     ParameterError, r"'v_max'.*> 0"),
    (lambda: beam_mass_study((-0.1,)), ParameterError, r"'beam mass fraction'.*\[0.0, 1000.0\]"),
])
def test_bad_optimization_input(call, exc, match):
    with pytest.raises(exc, match=match):
        call()
