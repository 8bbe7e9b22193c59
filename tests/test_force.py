"""Tests of the required drive force (3.15)/(5.1)."""

from __future__ import annotations

import numpy as np
import pytest

from gantry.errors import ParameterError
from gantry.motion.force import check_force_limit, peak_force, required_force
from gantry.motion.profile import jerk_limited_profile, thesis_profile
from gantry.params import PROTOTYPE


def test_total_moving_mass(thesis):
    # Section 5.1: M_0 = M_B,0 + M_J + M_H = 23.7 kg (Table 2.1 masses)
    t21 = thesis["table_2_1"]
    assert PROTOTYPE.total_mass == pytest.approx(t21["M_B"] + t21["M_J"] + t21["M_H"])
    assert PROTOTYPE.total_mass == pytest.approx(23.7, abs=0.05)


def test_peak_force_analytic_full_case():
    # analytic: for M >> F_v t_r the peak lies at the end of the constant-
    # acceleration phase, F = M a + F_v (v - a t_r/2) + F_c  (v there = v_max - a t_r / 2)
    M, F_v, F_c = 23.7, 100.0, 50.0
    prof = jerk_limited_profile(0.5, v_max=2.8, a_max=24.0, t_r=0.01)
    pk = peak_force(prof, M=M, F_v=F_v, F_c=F_c)
    assert pk.F_peak == pytest.approx(M * 24 + F_v * (2.8 - 24 * 0.005) + F_c, rel=1e-13)
    assert pk.phase == 1
    assert pk.t_peak == pytest.approx(2.8 / 24, rel=1e-12)  # t_r + t_a


@pytest.mark.parametrize("M, F_v, F_c", [(23.7, 100.0, 50.0), (0.5, 400.0, 10.0), (5.0, 0.0, 0.0)])
@pytest.mark.parametrize("distance", [0.5, -0.05, 0.002])
def test_peak_force_against_dense_sampling(M, F_v, F_c, distance):
    # second algorithm: max |F| on a 1 us grid (slightly below the supremum).
    # The (0.5 kg, 400 N s/m) case puts the peak inside a jerk phase (stationary point).
    prof = jerk_limited_profile(distance, v_max=2.0, a_max=30.0, t_r=0.02)
    pk = peak_force(prof, M=M, F_v=F_v, F_c=F_c)
    tr = required_force(prof, M=M, F_v=F_v, F_c=F_c, T=1e-6)
    F_grid = np.max(np.abs(tr.F))
    assert F_grid <= pk.F_peak * (1 + 1e-12)
    assert F_grid == pytest.approx(pk.F_peak, rel=1e-4)


def test_interior_stationary_point_found():
    # F_v a > M j in the ramp-down phase: F keeps rising after the plateau ends
    prof = jerk_limited_profile(0.5, v_max=2.0, a_max=30.0, t_r=0.02)
    pk = peak_force(prof, M=0.5, F_v=400.0, F_c=10.0)
    tb = prof.phase_boundaries
    assert pk.phase == 2 and tb[2] < pk.t_peak < tb[3]


def test_required_force_formula():
    prof = thesis_profile(100, "smooth")
    tr = required_force(prof, M=23.7, F_v=100.0, F_c=50.0, T=1e-4)
    p, v, a, _ = prof.evaluate(tr.t)
    np.testing.assert_allclose(tr.F, 23.7 * a + 100.0 * v + 50.0 * np.sign(v))
    assert tr.F[0] == 0.0  # at rest: sgn(0) = 0
    assert tr.T == 1e-4


def test_check_force_limit_passes_and_raises():
    prof = jerk_limited_profile(0.5, v_max=2.8, a_max=24.0, t_r=0.01)
    pk = check_force_limit(prof, M=23.7, F_v=100.0, F_c=50.0, F_max=890.0)
    assert pk.F_peak == pytest.approx(886.8, abs=1e-9)  # analytic, as above
    with pytest.raises(ParameterError, match=r"peak force \|F\| = 886\.8 N.*exceeds the force limit F_max = 880 N"):
        check_force_limit(prof, M=23.7, F_v=100.0, F_c=50.0, F_max=880.0)


@pytest.mark.parametrize("kwargs, match", [
    (dict(M=0.0, F_v=100.0, F_c=50.0), r"'M'.*> 0"),
    (dict(M=23.7, F_v=-1.0, F_c=50.0), r"'F_v'.*>= 0"),
    (dict(M=23.7, F_v=100.0, F_c=-5.0), r"'F_c'.*>= 0"),
])
def test_bad_force_input(kwargs, match):
    prof = thesis_profile(50, "smooth")
    with pytest.raises(ParameterError, match=match):
        peak_force(prof, **kwargs)
    with pytest.raises(ParameterError, match=match):
        required_force(prof, **kwargs)


@pytest.mark.parametrize("F_max, match", [
    (0.0, r"'F_max'.*> 0"),
    (-890.0, r"'F_max'.*> 0"),
    # 500 mm smooth profile of Table 3.1 with M_0 = 23.7 kg: 23.7*32 + 100*(2.4 - 0.64) + 50 = 984.4 N
    (900.0, r"\|F\| = 984\.4 N .*exceeds the force limit F_max = 900 N"),
])
def test_bad_force_limit(F_max, match):
    with pytest.raises(ParameterError, match=match):
        check_force_limit(thesis_profile(500, "smooth"), M=23.7, F_v=100, F_c=50, F_max=F_max)


def test_largest_mass_without_friction_is_force_over_peak_acceleration():
    from gantry.motion.force import largest_mass, peak_force
    from gantry.motion.profile import thesis_profile

    for dist, kind in ((500, "smooth"), (250, "bang-bang"), (10, "smooth")):
        prof = thesis_profile(dist, kind)
        # F = M a(t): the bound is F_max / max|a| (analytic)
        assert largest_mass(prof, F_v=0.0, F_c=0.0, F_max=890.0) == pytest.approx(890.0 / prof.peak_acceleration,
                                                                                  rel=1e-7)
        # with friction: the profile needs exactly 890 N at that mass (second algorithm: the exact peak)
        M = largest_mass(prof, F_v=100.0, F_c=50.0, F_max=890.0)
        assert peak_force(prof, M=M, F_v=100.0, F_c=50.0).F_peak == pytest.approx(890.0, rel=1e-6)


def test_table_3_1_profiles_fit_890_n_only_below_the_prototype_mass():
    from gantry.params import PROTOTYPE
    from gantry.reports.foundation import table_3_1_rows

    rows = table_3_1_rows()
    binding = min(rows, key=lambda r: r["M_max_890_kg"])
    assert (binding["distance_mm"], binding["type"]) == (250, "bang-bang")
    assert binding["M_max_890_kg"] == pytest.approx(20.0, abs=0.05)
    assert binding["M_max_890_kg"] < PROTOTYPE.total_mass
