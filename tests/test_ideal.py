"""Tests of the ideal positioning time (Table 3.1, "ideal pos. time")."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gantry.errors import ParameterError
from gantry.motion.ideal import ideal_positioning_time
from gantry.motion.profile import THESIS_PROFILES, jerk_limited_profile, thesis_profile


@pytest.mark.parametrize("spec", THESIS_PROFILES, ids=lambda s: f"{s.distance_mm}-{s.kind}")
def test_table_3_1_ideal_times(thesis, spec):
    # thesis Table 3.1 prints the ideal positioning time rounded to 1 ms
    ref = {(r["distance_mm"], r["type"]): r["ideal_ms"] for r in thesis["table_3_1"]}
    t = ideal_positioning_time(thesis_profile(spec.distance_mm, spec.kind)) * 1e3
    assert t == pytest.approx(ref[(spec.distance_mm, spec.kind)], abs=1.0)


def test_500mm_rows_to_a_tenth(thesis):
    # the check quoted in the task: 319.1 ms smooth, 307.4 ms bang-bang
    assert ideal_positioning_time(thesis_profile(500, "smooth")) * 1e3 == pytest.approx(319.1, abs=0.05)
    assert ideal_positioning_time(thesis_profile(500, "bang-bang")) * 1e3 == pytest.approx(307.4, abs=0.05)


def test_bang_bang_analytic():
    # with t_r -> 0 the last phase is constant deceleration: the remaining
    # distance a tau^2 / 2 equals tol at tau = sqrt(2 tol / a) before the end
    prof = jerk_limited_profile(0.5, v_max=2.4, a_max=24.0, t_r=1e-9)
    expected = prof.duration - math.sqrt(2 * 10e-6 / 24.0)
    assert ideal_positioning_time(prof) == pytest.approx(expected, abs=1e-8)


@pytest.mark.parametrize("spec", THESIS_PROFILES[::3], ids=lambda s: f"{s.distance_mm}-{s.kind}")
def test_against_dense_sampling(spec):
    # second algorithm: last sample outside the corridor on a 1 us grid
    prof = thesis_profile(spec.distance_mm, spec.kind, start=0.05)
    T = 1e-6
    s = prof.sample(T)
    outside = np.nonzero(np.abs(s.p - prof.end) >= 10e-6)[0]
    t_grid = s.t[outside[-1]]
    t = ideal_positioning_time(prof)
    assert t_grid <= t <= t_grid + T + 1e-12


def test_exact_root_and_corridor():
    prof = jerk_limited_profile(-0.1, v_max=1.3, a_max=29, t_r=0.035, start=0.2)
    tol = 5e-6
    t = ideal_positioning_time(prof, tol=tol)
    p, *_ = prof.evaluate(t)
    assert abs(p - prof.end) == pytest.approx(tol, rel=1e-6)
    p_after, *_ = prof.evaluate(np.linspace(t + 1e-9, prof.duration + 0.01, 1000))
    assert np.all(np.abs(p_after - prof.end) < tol)


def test_tolerance_larger_than_distance():
    prof = jerk_limited_profile(1e-5, v_max=1, a_max=1, t_r=0.01)
    assert ideal_positioning_time(prof, tol=2e-5) == 0.0


@pytest.mark.parametrize("tol, match", [(0.0, r"'tol'.*> 0"), (-1e-6, r"'tol'.*> 0"),
                                        (float("inf"), r"'tol'.*finite")])
def test_bad_tolerance(tol, match):
    with pytest.raises(ParameterError, match=match):
        ideal_positioning_time(thesis_profile(10, "smooth"), tol=tol)
