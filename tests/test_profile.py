"""Tests of the jerk-limited profile (Section 3.6, Figure 3.2, Table 3.1)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

from gantry.errors import ParameterError
from gantry.motion.profile import (
    HEAD_PROFILE,
    SMOOTH_JERK_LIMIT,
    THESIS_PROFILES,
    head_profile,
    jerk_limited_profile,
    thesis_profile,
)

# one profile per degenerate case; the expected case is derived by hand from
# the closed-form thresholds (v_max vs a_max t_r, D vs v_max T_acc, D vs 2 a t_r^2)
CASES = {
    "full": dict(distance=0.5, v_max=2.8, a_max=24.0, t_r=0.01),        # a t_r = 0.24 < 2.8, D > v T_acc
    "no_cruise": dict(distance=0.1, v_max=3.0, a_max=30.0, t_r=0.01),   # v_p = 1.5887 < 3, D > 2 a t_r^2
    "no_plateau": dict(distance=0.5, v_max=0.2, a_max=30.0, t_r=0.01),  # v_max < a t_r = 0.3
    "triangular": dict(distance=0.002, v_max=3.0, a_max=30.0, t_r=0.01),  # D < 2 a t_r^2 = 0.006
}


def test_table_3_1_definitions_match_thesis(thesis):
    # the program's Table 3.1 data vs the transcribed thesis table
    ref = thesis["table_3_1"]
    assert len(THESIS_PROFILES) == len(ref)
    for spec, row in zip(THESIS_PROFILES, ref, strict=True):
        assert (spec.distance_mm, spec.kind) == (row["distance_mm"], row["type"])
        assert spec.v_max == pytest.approx(row["v_max"])
        assert spec.a_max == pytest.approx(row["a_max"])
        assert spec.t_r == pytest.approx(row["t_r"])


def test_smooth_profiles_satisfy_jerk_definition():
    # Section 3.6: "smooth" <=> a_max/t_r <= 850 m/s^3
    for spec in THESIS_PROFILES:
        prof = thesis_profile(spec.distance_mm, spec.kind)
        assert (prof.j_max <= SMOOTH_JERK_LIMIT) == (spec.kind == "smooth")


def test_head_profile_matches_thesis(thesis):
    ref = thesis["head_profile"]
    prof = head_profile()
    assert (prof.v_max, prof.a_max, prof.t_r) == (ref["v_max"], ref["a_max"], ref["t_r"])
    assert prof.start == ref["x_start"] and prof.end == pytest.approx(ref["x_end"])
    assert HEAD_PROFILE["x_end"] == ref["x_end"]
    p, v, a, _ = prof.evaluate([0.0, prof.duration])
    np.testing.assert_allclose(p, [0.2, 0.6], atol=1e-15)
    # analytic duration in the "full" case: D/v + v/a + t_r = 0.16 + 0.1 + 0.02
    assert prof.duration == pytest.approx(0.4 / 2.5 + 2.5 / 25 + 0.02, rel=1e-12)


@pytest.mark.parametrize("case", list(CASES))
def test_case_detection_and_limits(case):
    prof = jerk_limited_profile(**CASES[case])
    assert prof.phases.case == case
    assert prof.peak_velocity <= prof.v_max * (1 + 1e-12)
    assert prof.peak_acceleration <= prof.a_max * (1 + 1e-12)
    s = prof.sample(1e-5)
    assert np.max(np.abs(s.v)) <= prof.peak_velocity * (1 + 1e-12)
    assert np.max(np.abs(s.a)) <= prof.peak_acceleration * (1 + 1e-12)
    assert np.max(np.abs(s.j)) == pytest.approx(prof.j_max)
    # the sampled extremes approach the reported peaks
    assert np.max(np.abs(s.v)) == pytest.approx(prof.peak_velocity, rel=1e-4)
    assert np.max(np.abs(s.a)) == pytest.approx(prof.peak_acceleration, rel=2e-3)


def test_analytic_durations():
    # full: T = D/v + v/a + t_r
    d = CASES["full"]
    assert jerk_limited_profile(**d).duration == pytest.approx(
        d["distance"] / d["v_max"] + d["v_max"] / d["a_max"] + d["t_r"], rel=1e-13)
    # triangular: D = 2 j t_j^3 -> T = 4 (D / (2 j))^(1/3)
    d = CASES["triangular"]
    j = d["a_max"] / d["t_r"]
    assert jerk_limited_profile(**d).duration == pytest.approx(4 * (d["distance"] / (2 * j)) ** (1 / 3), rel=1e-13)
    # no plateau: v_max = j t_j^2, T = 4 t_j + (D - 2 v_max t_j)/v_max
    d = CASES["no_plateau"]
    j = d["a_max"] / d["t_r"]
    t_j = math.sqrt(d["v_max"] / j)
    assert jerk_limited_profile(**d).duration == pytest.approx(
        4 * t_j + (d["distance"] - 2 * d["v_max"] * t_j) / d["v_max"], rel=1e-13)
    # no cruise: D = v_p (v_p/a + t_r), T = 2 (v_p/a + t_r)
    d = CASES["no_cruise"]
    a, t_r, D = d["a_max"], d["t_r"], d["distance"]
    v_p = np.roots([1 / a, t_r, -D]).max()
    assert jerk_limited_profile(**d).duration == pytest.approx(2 * (v_p / a + t_r), rel=1e-13)


@pytest.mark.parametrize("case", list(CASES))
def test_integrating_jerk_reproduces_profile(case):
    # second algorithm: integrate the sampled acceleration numerically
    prof = jerk_limited_profile(**CASES[case], start=0.3)
    t = np.linspace(0, prof.duration, 200001)
    p, v, a, _ = prof.evaluate(t)
    v_num = cumulative_trapezoid(a, t, initial=0.0)
    p_num = 0.3 + cumulative_trapezoid(v_num, t, initial=0.0)
    np.testing.assert_allclose(v_num, v, atol=1e-6 * prof.peak_velocity)
    np.testing.assert_allclose(p_num, p, atol=1e-7 * abs(prof.distance) + 1e-12)
    assert p[-1] == pytest.approx(0.3 + prof.distance, abs=1e-15)


@pytest.mark.parametrize("case", list(CASES))
def test_continuity_at_phase_boundaries(case):
    prof = jerk_limited_profile(**CASES[case])
    tb = prof.phase_boundaries
    eps = 1e-10
    left = prof.evaluate(tb - eps)
    right = prof.evaluate(tb + eps)
    scale = (abs(prof.distance), prof.peak_velocity, prof.peak_acceleration)
    for k in range(3):
        np.testing.assert_allclose(left[k], right[k], atol=1e-6 * scale[k])


def test_end_state_exact_for_all_thesis_profiles():
    for spec in THESIS_PROFILES:
        prof = thesis_profile(spec.distance_mm, spec.kind)
        # the exact piecewise cubic (just before the end) lands on the target
        p, v, a, _ = prof.evaluate(prof.duration * (1 - 1e-13))
        assert p == pytest.approx(prof.distance, abs=1e-12)
        assert abs(v) < 1e-9 and abs(a) < 1e-4 * prof.a_max


def test_case_boundaries_are_continuous():
    # duration is continuous where the profile changes shape (D = 2 a t_r^2 and D = v T_acc)
    a, t_r, v = 30.0, 0.01, 3.0
    for D_star in (2 * a * t_r**2, v * (v / a + t_r)):
        lo = jerk_limited_profile(D_star * (1 - 1e-9), v_max=v, a_max=a, t_r=t_r)
        hi = jerk_limited_profile(D_star * (1 + 1e-9), v_max=v, a_max=a, t_r=t_r)
        assert lo.phases.case != hi.phases.case
        assert lo.duration == pytest.approx(hi.duration, rel=1e-7)


def test_negative_distance_mirrors():
    fwd = jerk_limited_profile(0.25, v_max=2.3, a_max=31, t_r=0.037, start=0.1)
    bwd = jerk_limited_profile(-0.25, v_max=2.3, a_max=31, t_r=0.037, start=0.1)
    t = np.linspace(-0.01, fwd.duration + 0.01, 501)
    pf, vf, af, jf = fwd.evaluate(t)
    pb, vb, ab, jb = bwd.evaluate(t)
    np.testing.assert_allclose(pb - 0.1, -(pf - 0.1), atol=1e-15)
    np.testing.assert_allclose(vb, -vf)
    np.testing.assert_allclose(ab, -af)
    np.testing.assert_allclose(jb, -jf)
    assert bwd.end == pytest.approx(-0.15)


def test_outside_the_move():
    prof = jerk_limited_profile(0.1, v_max=1.3, a_max=29, t_r=0.035, start=-0.2)
    p, v, a, j = prof.evaluate(np.array([-1.0, prof.duration, prof.duration + 5.0]))
    np.testing.assert_array_equal(p, [-0.2, -0.2 + 0.1, -0.2 + 0.1])
    np.testing.assert_array_equal(v, 0.0)
    np.testing.assert_array_equal(a, 0.0)
    np.testing.assert_array_equal(j, 0.0)
    p0, *_ = prof.evaluate(0.0)
    assert np.ndim(p0) == 0 and float(p0) == -0.2


def test_sample_grid():
    prof = thesis_profile(500, "smooth")
    s = prof.sample(1e-4)
    assert s.T == 1e-4
    np.testing.assert_allclose(np.diff(s.t), 1e-4)
    assert s.t[0] == 0.0 and s.t[-1] >= prof.duration and s.t[-2] < prof.duration
    assert s.p[-1] == pytest.approx(0.5) and s.v[-1] == 0.0
    s2 = prof.sample(1e-3, t_end=0.5)
    assert len(s2.t) == 501 and s2.t[-1] == pytest.approx(0.5)
    assert len(s2.p) == len(s2.v) == len(s2.a) == len(s2.j) == 501


@pytest.mark.parametrize("kwargs, match", [
    (dict(distance=0.0, v_max=1.0, a_max=1.0, t_r=0.01), r"'distance'.*!= 0.*Got 0"),
    (dict(distance=0.5, v_max=0.0, a_max=1.0, t_r=0.01), r"'v_max'.*> 0.*Got 0.0"),
    (dict(distance=0.5, v_max=-1.0, a_max=1.0, t_r=0.01), r"'v_max'.*> 0.*Got -1.0"),
    (dict(distance=0.5, v_max=1.0, a_max=0.0, t_r=0.01), r"'a_max'.*> 0"),
    (dict(distance=0.5, v_max=1.0, a_max=-3.0, t_r=0.01), r"'a_max'.*> 0"),
    (dict(distance=0.5, v_max=1.0, a_max=1.0, t_r=0.0), r"'t_r'.*> 0.*Got 0.0"),
    (dict(distance=0.5, v_max=1.0, a_max=1.0, t_r=-0.01), r"'t_r'.*> 0"),
    (dict(distance=float("nan"), v_max=1.0, a_max=1.0, t_r=0.01), r"'distance'.*finite"),
])
def test_bad_profile_input(kwargs, match):
    d = kwargs.pop("distance")
    with pytest.raises(ParameterError, match=match):
        jerk_limited_profile(d, **kwargs)


@pytest.mark.parametrize("call, match", [
    (lambda: thesis_profile(300, "smooth"), r"'distance_mm'.*one of \[500, 250, 100, 50, 25, 10\].*300"),
    (lambda: thesis_profile(500, "jerky"), r"'kind'.*one of.*'jerky'"),
    (lambda: thesis_profile(500, "smooth").sample(0.0), r"'T'.*> 0"),
    (lambda: thesis_profile(500, "smooth").sample(1e-4, t_end=-1.0), r"'t_end'.*>= 0"),
])
def test_bad_named_profile_and_sampling(call, match):
    with pytest.raises(ParameterError, match=match):
        call()
