"""Tests of gantry.synthesis.basis (basis functions of Theorem 4.3, (4.29))."""

from __future__ import annotations

import numpy as np
import pytest

from gantry.errors import DimensionError, ParameterError
from gantry.synthesis.basis import affine_basis, constant_basis, polynomial_basis


def test_affine_basis_spans_thesis_form():
    # (4.29): X = X0 + theta X1; our basis is {1, (theta - c)/s}: same span.
    b = affine_basis(["x_H"], center={"x_H": 0.415}, scale={"x_H": 0.235})
    P = np.array([[0.18], [0.4], [0.65]])
    F = b.values(P)
    assert F.shape == (3, 2)
    np.testing.assert_allclose(F[:, 0], 1.0)
    np.testing.assert_allclose(F[:, 1], (P[:, 0] - 0.415) / 0.235)  # analytic
    assert b.label == "affine" and not b.is_constant


@pytest.mark.parametrize("degree", [1, 2, 3])
def test_gradients_match_finite_differences(degree):
    # second algorithm: central finite differences of f_k
    b = polynomial_basis(["a", "b"], degree, center={"a": 0.3, "b": -1.0}, scale={"a": 0.2, "b": 2.0})
    P = np.array([[0.25, 0.5], [0.41, -2.0]])
    G = b.gradients(P)
    h = 1e-6
    for i in range(2):
        dP = np.zeros_like(P)
        dP[:, i] = h
        fd = (b.values(P + dP) - b.values(P - dP)) / (2 * h)
        np.testing.assert_allclose(G[:, :, i], fd, rtol=1e-6, atol=1e-8)


def test_rate_values_are_gradient_dot_rate():
    b = polynomial_basis(["x_H"], 2, center={"x_H": 0.4}, scale={"x_H": 0.2})
    P = np.array([[0.5]])
    R = np.array([[3.5]])
    # d/dt p^2 = 2 p (1/s) theta_dot, p = 0.5 (analytic)
    np.testing.assert_allclose(b.rate_values(P, R)[0], [0.0, 3.5 / 0.2, 2 * 0.5 * 3.5 / 0.2])


def test_constant_basis_has_zero_gradient():
    b = constant_basis(["x_H"])
    assert b.is_constant and len(b) == 1
    assert np.all(b.gradients(np.array([[0.3], [0.5]])) == 0)


def test_mapping_input_and_bad_shapes():
    b = affine_basis(["x_H"])
    np.testing.assert_allclose(b.values({"x_H": 0.3}), [[1.0, 0.3]])
    with pytest.raises(ParameterError, match="Missing basis parameters"):
        b.values({"theta": 0.3})
    with pytest.raises(DimensionError, match="columns"):
        b.values(np.zeros((3, 2)))
    with pytest.raises(ParameterError, match="scale"):
        affine_basis(["x_H"], scale={"x_H": 0.0})
    with pytest.raises(ParameterError, match="degree"):
        polynomial_basis(["x_H"], -1)
