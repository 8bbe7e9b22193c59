"""Tests of the FIR velocity estimators (3.10)-(3.12)."""

from __future__ import annotations

import numpy as np
import pytest

from gantry.errors import ParameterError
from gantry.simulation.velocity import (FIRVelocityEstimator, backward_euler_velocity, estimate_velocity,
                                        fir_differentiator_coefficients)

T = 1e-4


def test_p1_is_backward_euler_3_11():
    # (3.11): v = (x_k - x_{k-1}) / T
    np.testing.assert_allclose(fir_differentiator_coefficients(1, T), np.array([1.0, -1.0]) / T)


def test_p2_is_3_12():
    # (3.12): v = (3 x_k - 4 x_{k-1} + x_{k-2}) / (2T)
    np.testing.assert_allclose(fir_differentiator_coefficients(2, T), np.array([3.0, -4.0, 1.0]) / (2 * T))


@pytest.mark.parametrize("p", [1, 2, 3, 4])
def test_exact_for_polynomials_of_order_p(p):
    # the polynomial fit (3.8) is exact for polynomials of order <= p
    t = np.arange(50) * T
    coef = np.arange(1, p + 2, dtype=float)
    x = sum(c * t ** i for i, c in enumerate(coef))
    v_true = sum(i * c * t ** (i - 1) for i, c in enumerate(coef) if i > 0)
    v = estimate_velocity(x, T, p=p)
    np.testing.assert_allclose(v[p:], v_true[p:], rtol=1e-6, atol=1e-6)


def test_second_order_filter_beats_backward_euler_on_a_sine():
    # analytic: truncation error of BE is O(T), of (3.12) O(T^2)
    t = np.arange(2000) * T
    w = 2 * np.pi * 20
    x = np.sin(w * t)
    v_true = w * np.cos(w * t)
    e1 = np.max(np.abs(backward_euler_velocity(x, T)[5:] - v_true[5:]))
    e2 = np.max(np.abs(estimate_velocity(x, T, p=2)[5:] - v_true[5:]))
    assert e2 < 0.05 * e1


def test_stateful_estimator_equals_batch():
    rng = np.random.default_rng(1)
    x = np.cumsum(rng.normal(size=100)) * 1e-6 + 0.2
    est = FIRVelocityEstimator(T=T, p=2)
    est.reset(x[0])
    v = [est.update(xi) for xi in x]
    np.testing.assert_allclose(v, estimate_velocity(x, T, p=2), rtol=1e-12, atol=1e-9)


def test_bad_order():
    with pytest.raises(ParameterError, match="'p'"):
        fir_differentiator_coefficients(0, T)
