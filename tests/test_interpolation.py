"""Tests of gantry.controllers.interpolation ((4.22)-(4.28))."""

from __future__ import annotations

import numpy as np
import pytest

from gantry.controllers.interpolation import (InterpolatedController, build_interpolated_controller,
                                              interpolation_error)
from gantry.errors import DimensionError, GantryWarning, ParameterError


def _bilinear(theta: float, theta_dot: float):
    """Controller matrices affine in theta and theta_dot: (4.28) must reproduce them exactly."""
    A = np.array([[-1.0 - theta, 2.0 * theta_dot], [0.5, -3.0 + theta * theta_dot]])
    B = np.array([[1.0, theta], [0.0, 1.0]])
    C = np.array([[theta_dot, 1.0]])
    D = np.zeros((1, 2))
    return A, B, C, D


def _smooth(theta: float, theta_dot: float):
    A = np.array([[-np.exp(theta), np.sin(3 * theta) + 0.1 * theta_dot], [1.0, -2.0]])
    B = np.array([[1.0, 0.0], [np.cos(theta), 1.0]])
    C = np.array([[theta ** 2, 1.0]])
    D = np.zeros((1, 2))
    return A, B, C, D


def _ctrl(fn=_bilinear, q=5, method="continuous", **kw):
    return build_interpolated_controller(fn, theta_grid=np.linspace(0.2, 0.6, q), rate_bounds=(-3.5, 3.5),
                                         T=1e-4, method=method, input_names=("r", "e_J"), **kw)


def test_bilinear_matrices_are_reproduced_exactly():
    # analytic: (4.28) is exact for matrices bilinear in (theta, theta_dot) on each cell
    K = _ctrl()
    for th, thd in [(0.2, -3.5), (0.33, 1.2), (0.6, 3.5), (0.451, 0.0)]:
        for got, exp in zip(K.matrices(th, thd), _bilinear(th, thd), strict=True):
            np.testing.assert_allclose(got, exp, atol=1e-12)


def test_weights_follow_424_to_426():
    K = _ctrl(q=41)
    kappa, eta, eta_d = K.weights(0.2345, 1.75)
    # (4.24): kappa = floor((0.2345 - 0.2)/0.01) = 3 (0-based); (4.25), (4.26)
    assert kappa == 3
    assert eta == pytest.approx(0.45)
    assert eta_d == pytest.approx((1.75 + 3.5) / 7.0)
    # right end: last interval with eta = 1
    assert K.weights(0.6, 0.0)[:2] == (39, pytest.approx(1.0))


def test_out_of_range_raises_or_clamps():
    K = _ctrl()
    with pytest.raises(ParameterError, match="outside"):
        K.matrices(0.61, 0.0)
    with pytest.raises(ParameterError, match="x_H_dot"):
        K.matrices(0.3, 4.0)
    Kc = _ctrl(out_of_range="clamp")
    with pytest.warns(GantryWarning, match="clamped"):
        got = Kc.matrices(0.7, -5.0)
    for g, e in zip(got, _bilinear(0.6, -3.5), strict=True):
        np.testing.assert_allclose(g, e, atol=1e-12)


def test_arrays_are_contiguous_float64_and_shapes_checked():
    K = _ctrl(method="zoh")
    for M in (K.A, K.B, K.C, K.D):
        assert M.dtype == np.float64 and M.flags["C_CONTIGUOUS"]
    assert K.A.shape == (5, 2, 2, 2) and K.B.shape == (5, 2, 2, 2)
    with pytest.raises(DimensionError, match="shape"):
        InterpolatedController(theta_grid=np.linspace(0, 1, 3), rate_bounds=(-1, 1), A=np.zeros((3, 2, 2, 3)),
                               B=np.zeros((3, 2, 2, 1)), C=np.zeros((3, 2, 1, 2)), D=np.zeros((3, 2, 1, 1)),
                               T=1e-4, input_names=("y",), output_names=("u",))
    with pytest.raises(ParameterError, match="uniform"):
        InterpolatedController(theta_grid=np.array([0.0, 0.1, 0.5]), rate_bounds=(-1, 1), A=np.zeros((3, 2, 2, 2)),
                               B=np.zeros((3, 2, 2, 1)), C=np.zeros((3, 2, 1, 2)), D=np.zeros((3, 2, 1, 1)),
                               T=1e-4, input_names=("y",), output_names=("u",))


def test_zoh_entries_match_scipy_discretization():
    # second algorithm: scipy.signal.cont2discrete (ZOH) at a grid point
    from scipy.signal import cont2discrete

    K = _ctrl(method="zoh")
    A, B, C, D = _bilinear(0.3, 3.5)
    Ad, Bd, *_ = cont2discrete((A, B, C, D), 1e-4, method="zoh")
    np.testing.assert_allclose(K.A[1, 1], Ad, atol=1e-12)
    np.testing.assert_allclose(K.B[1, 1], Bd, atol=1e-12)


def test_interpolation_error_decreases_quadratically():
    # piecewise-linear interpolation of smooth data: error ~ (delta theta)^2 (analytic rate)
    e1 = interpolation_error(_smooth, q=5, theta_range=(0.2, 0.6), rate_bounds=(-3.5, 3.5)).relative_error
    e2 = interpolation_error(_smooth, q=9, theta_range=(0.2, 0.6), rate_bounds=(-3.5, 3.5)).relative_error
    assert 0 < e2 < e1
    assert e1 / e2 == pytest.approx(4.0, rel=0.25)


def _integrating(theta: float, theta_dot: float):
    """Integrator on e_J, first-order state on r: steady state with u = 0 is known analytically."""
    A = np.array([[0.0, 0.0], [1.0, -2.0]])
    B = np.array([[0.0, 1.0], [1.0, 0.0]])
    C = np.array([[1.0, 1.0]])
    return A, B, C, np.zeros((1, 2))


@pytest.mark.parametrize("method", ["zoh", "continuous"])
def test_initial_state_rule_of_section_412(method):
    # analytic: dx1 = e_J = 0, dx2 = x1 - 2 x2 + r = 0, u = x1 + x2 = 0  ->  x = [-r/3, r/3]
    K = _ctrl(fn=_integrating, method=method)
    r0 = 0.3
    xi = K.initial_state(np.array([r0, 0.0]), 0.4)
    np.testing.assert_allclose(xi, [-r0 / 3, r0 / 3], rtol=1e-6, atol=1e-9)
    with pytest.raises(DimensionError, match="y0"):
        K.initial_state(np.zeros(3), 0.4)
