"""Tests of gantry.model.modes: Table 2.2, analytic limits, orthogonality (2.9)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from scipy.integrate import quad

from gantry.errors import ParameterError
from gantry.model.modes import beam_modes, frequency_equation, frequency_roots
from gantry.params import BeamParameters, PROTOTYPE


def _decimals(printed: float | int) -> int:
    """Number of decimals printed in the thesis (the YAML keeps them: 3228.0, 0.1245, 16593)."""
    text = repr(printed)
    return len(text.split(".")[1]) if "." in text else 0


@pytest.fixture(scope="module")
def modes():
    return beam_modes(PROTOTYPE.beam, N=5)


@pytest.mark.parametrize("key", ["omega", "alpha", "c1", "c2", "c3", "c4", "zeta"])
def test_table_2_2_every_printed_digit(modes, thesis, key):
    # source: thesis Table 2.2 (gantry/data/thesis_tables.yaml), rounded to the printed digits
    printed = thesis["table_2_2"][key]
    computed = {"omega": modes.omega, "alpha": modes.alpha, "zeta": modes.zeta,
                "c1": modes.c[:, 0], "c2": modes.c[:, 1], "c3": modes.c[:, 2], "c4": modes.c[:, 3]}[key]
    assert len(printed) == 6
    for i, p in enumerate(printed):
        d = _decimals(p)
        assert round(float(computed[i]), d) == pytest.approx(float(p), abs=0.1 ** (d + 3)), (key, i, computed[i], p)


def test_rigid_mode_is_constant(modes, thesis):
    # source: text after (2.9): W_0 = 1/sqrt(M_J + rho_A l); Table 2.1 M_B = 8.72 kg
    b = PROTOTYPE.beam
    W0 = 1.0 / math.sqrt(b.M_J + thesis["table_2_1"]["M_B"])
    x = np.linspace(0.0, b.l, 7)
    np.testing.assert_allclose(modes.W(x)[:, 0], W0, rtol=1e-12)


def test_frequency_equation_vanishes_at_roots(modes):
    # the roots make the printed frequency equation zero (relative to its size cosh(alpha l))
    mu = PROTOTYPE.beam.M_J / PROTOTYPE.beam.M_B
    for z in modes.alpha[1:] * PROTOTYPE.beam.l:
        assert abs(frequency_equation(z, mu)) / math.cosh(z) < 1e-12
    assert frequency_equation(0.0, mu) == 0.0  # rigid mode alpha_0 = 0


def test_clamped_limit_M_J_to_infinity():
    # source: clamped-free cantilever roots of 1 + cos z cosh z = 0 (e.g. Blevins, Formulas
    # for Natural Frequency and Mode Shape, Table 8-1): 1.87510, 4.69409, 7.85476
    z = frequency_roots(1e9, 3)
    np.testing.assert_allclose(z, [1.875104, 4.694091, 7.854757], atol=1e-5)


def test_massless_joint_M_J_zero():
    # analytic: with M_J = 0 the equation is sin z cosh z + cos z sinh z = 0, i.e.
    # tan z = -tanh z (guided-free beam); roots -> (4n - 1) pi / 4 and first root 2.36502
    z = frequency_roots(0.0, 6)
    np.testing.assert_allclose(np.tan(z), -np.tanh(z), atol=1e-10)
    assert z[0] == pytest.approx(2.365020, abs=1e-6)
    np.testing.assert_allclose(z[3:], (4 * np.arange(4, 7) - 1) * np.pi / 4, atol=1e-6)


def test_roots_interlace_between_limits():
    # physical: adding joint mass lowers every root from guided-free towards clamped-free
    z_free = frequency_roots(0.0, 8)
    z_mid = frequency_roots(0.85, 8)
    z_clamped = frequency_roots(1e9, 8)
    assert np.all(z_clamped < z_mid) and np.all(z_mid < z_free)


def test_orthogonality_2_9_by_adaptive_quadrature(modes):
    # second, independent check of (2.9): scipy.integrate.quad on the literal (2.7) with c
    b = PROTOTYPE.beam
    n = modes.N + 1
    G = np.zeros((n, n))
    W0 = modes.W_direct(0.0)
    for i in range(n):
        for j in range(i, n):
            f = lambda x, i=i, j=j: modes.W_direct(x)[i] * modes.W_direct(x)[j]
            G[i, j] = G[j, i] = b.M_J * W0[i] * W0[j] + b.rho_A * quad(f, 0.0, b.l, limit=200, epsabs=1e-13)[0]
    np.testing.assert_allclose(G, np.eye(n), atol=1e-9)


def test_mode_shapes_satisfy_boundary_conditions(modes):
    # (2.6), with W'''(0) as in (2.2): W'(0) = 0, EI W'''(0) = M_J omega^2 W(0), W''(l) = W'''(l) = 0
    b = PROTOTYPE.beam
    EI = b.E * b.I_z
    for i in range(1, modes.N + 1):
        scale = modes.alpha[i] ** 3 * np.max(np.abs(modes.c[i]))
        assert abs(modes.W_derivative(0.0, 1)[i]) < 1e-10 * scale
        assert abs(EI * modes.W_derivative(0.0, 3)[i] - b.M_J * modes.omega[i] ** 2 * modes.W(0.0)[i]) < 1e-8 * EI * scale
        assert abs(modes.W_derivative(b.l, 2)[i]) < 1e-10 * scale * modes.alpha[i]
        assert abs(modes.W_derivative(b.l, 3)[i]) < 1e-10 * scale * modes.alpha[i]


def test_W_satisfies_ode_2_4(modes):
    # (2.4): W'''' = alpha^4 W, checked at interior points
    x = np.linspace(0.05, 0.75, 5)
    np.testing.assert_allclose(modes.W_derivative(x, 4), modes.W(x) * modes.alpha ** 4,
                               rtol=1e-9, atol=1e-9 * modes.alpha[-1] ** 4)


def test_stable_and_direct_evaluation_agree(modes):
    x = np.linspace(0.0, PROTOTYPE.beam.l, 11)
    np.testing.assert_allclose(modes.W(x), modes.W_direct(x), atol=1e-10)


def test_many_modes_stay_orthonormal():
    # N = 20: the stable basis keeps (2.9) (Gauss-Legendre, independent of the normalization nodes count)
    m = beam_modes(PROTOTYPE.beam, N=20)
    assert m.N == 20 and m.omega.shape == (21,) and m.c.shape == (21, 4)
    t, w = np.polynomial.legendre.leggauss(400)
    l = PROTOTYPE.beam.l
    x, w = 0.5 * l * (t + 1), 0.5 * l * w
    Wx = m.W(x)
    G = PROTOTYPE.beam.rho_A * (Wx * w[:, None]).T @ Wx + PROTOTYPE.beam.M_J * np.outer(m.W(0.0), m.W(0.0))
    np.testing.assert_allclose(G, np.eye(21), atol=1e-9)
    assert np.all(np.diff(m.omega) > 0)


def test_N_zero_is_rigid_only():
    m = beam_modes(N=0)
    assert m.N == 0 and m.omega.tolist() == [0.0]


def test_other_beam_scales_as_theory():
    # analytic: omega ~ sqrt(E I_z / rho_A) alpha^2, alpha l depends only on M_J/(rho_A l)
    b2 = dataclasses.replace(PROTOTYPE.beam, I_z=4 * PROTOTYPE.beam.I_z)
    np.testing.assert_allclose(beam_modes(b2, N=3).omega, 2 * beam_modes(PROTOTYPE.beam, N=3).omega, rtol=1e-12)


@pytest.mark.parametrize("N, match", [(-1, "'N'.*>= 0"), (1.5, "'N'.*integer"), (True, "'N'.*integer")])
def test_bad_N(N, match):
    with pytest.raises(ParameterError, match=match):
        beam_modes(N=N)


@pytest.mark.parametrize("field, value", [("E", 0.0), ("I_z", -1.0), ("rho_A", 0.0), ("l", -0.8), ("M_J", -1.0)])
def test_bad_beam_parameters(field, value):
    with pytest.raises(ParameterError, match=f"'{field}'"):
        BeamParameters(**{field: value})


def test_W_outside_beam(modes):
    with pytest.raises(ParameterError, match=r"'x'.*\[0, 0.8\].*0.9"):
        modes.W(0.9)


def test_bad_mass_ratio():
    with pytest.raises(ParameterError, match="'mass_ratio'"):
        frequency_equation(1.0, -0.1)


@pytest.mark.parametrize("M_J", [0.0, 100.0])
def test_other_joint_masses_orthonormal_and_bc(M_J):
    # (2.9) and (2.6) for a massless and a heavy joint
    b = dataclasses.replace(PROTOTYPE.beam, M_J=M_J)
    m = beam_modes(b, N=4)
    t, w = np.polynomial.legendre.leggauss(200)
    x, w = 0.5 * b.l * (t + 1), 0.5 * b.l * w
    Wx = m.W(x)
    G = b.rho_A * (Wx * w[:, None]).T @ Wx + M_J * np.outer(m.W(0.0), m.W(0.0))
    np.testing.assert_allclose(G, np.eye(5), atol=1e-10)
    EI = b.E * b.I_z
    np.testing.assert_allclose(m.W_derivative(0.0, 1), 0.0, atol=1e-9)
    np.testing.assert_allclose(EI * m.W_derivative(0.0, 3), M_J * m.omega ** 2 * m.W(0.0),
                               atol=1e-9 * EI * m.alpha[-1] ** 3)
    np.testing.assert_allclose(m.W_derivative(b.l, 2)[1:] / m.alpha[1:] ** 2, 0.0, atol=1e-10)


def test_numpy_integer_N_accepted_and_cached():
    assert beam_modes(N=np.int64(3)) is beam_modes(N=3)


def test_k_coefficients_match_printed_3x3_system(modes):
    # second algorithm: the 3x3 system printed after (2.8) gives k_{i,j} = c_{i,j} / c_{i,4}
    b = PROTOTYPE.beam
    for i in range(1, modes.N + 1):
        a = modes.alpha[i]
        z = a * b.l
        beta = a * b.M_J / b.rho_A
        A = np.array([[1.0, 0.0, 1.0], [-1.0, -beta, 1.0], [-np.sin(z), -np.cos(z), np.sinh(z)]])
        k = np.linalg.solve(A, [0.0, beta, -np.cosh(z)])
        np.testing.assert_allclose(modes.c[i, :3] / modes.c[i, 3], k, rtol=1e-8)
