"""Tests of gantry.robustness.mu against cases where mu is known exactly."""

from __future__ import annotations

import control
import numpy as np
import pytest

from gantry.errors import DimensionError, ParameterError
from gantry.robustness.lft import zpk_to_ss
from gantry.robustness.mu import mu_bounds, mu_sweep
from gantry.robustness.uncertainty import BlockStructure, complex_full, complex_scalar, real_scalar


def _cplx(rng, *shape):
    return rng.standard_normal(shape) + 1j * rng.standard_normal(shape)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("method", ["fast", "lmi"])
def test_full_complex_block_gives_sigma_max(seed, method):
    # Namerikawa p. 20: Delta = C^{n x n} => mu = sigma_max(M)
    M = _cplx(np.random.default_rng(seed), 4, 4)
    r = mu_bounds(M, BlockStructure.of(complex_full("F", 4)), method=method)
    s = np.linalg.norm(M, 2)
    assert r.upper == pytest.approx(s, rel=1e-6)
    assert r.lower == pytest.approx(s, rel=1e-6)


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("method", ["fast", "lmi"])
def test_repeated_complex_scalar_gives_spectral_radius(seed, method):
    # Namerikawa p. 20: Delta = {delta I} => mu = rho(M)
    M = _cplx(np.random.default_rng(seed), 4, 4)
    r = mu_bounds(M, BlockStructure.of(complex_scalar("d", 4)), method=method)
    rho = np.max(np.abs(np.linalg.eigvals(M)))
    assert r.lower == pytest.approx(rho, rel=1e-6)
    assert r.upper == pytest.approx(rho, rel=1e-4)


@pytest.mark.parametrize("seed", range(5))
def test_diagonal_structure_between_rho_and_sigma(seed):
    # (2.35): rho(M) <= mu <= sigma_max(M)
    M = _cplx(np.random.default_rng(seed), 5, 5)
    st = BlockStructure.of(complex_scalar("a"), complex_full("B", 2), complex_scalar("c"), complex_scalar("d"))
    r = mu_bounds(M, st)
    rho, s = np.max(np.abs(np.linalg.eigvals(M))), np.linalg.norm(M, 2)
    assert rho * (1 - 1e-9) <= r.lower <= r.upper * (1 + 1e-9) <= s * (1 + 1e-9)


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("method", ["fast", "lmi"])
def test_rank_one_matrix_exact_formula(seed, method):
    # analytic: M = a b^*, diagonal complex scalars => mu = sum_i |a_i b_i|
    rng = np.random.default_rng(seed)
    a, b = _cplx(rng, 5), _cplx(rng, 5)
    M = np.outer(a, b.conj())
    st = BlockStructure.of(*[complex_scalar(f"d{i}") for i in range(5)])
    r = mu_bounds(M, st, method=method)
    exact = np.sum(np.abs(a * b))
    assert r.upper == pytest.approx(exact, rel=1e-5)
    assert r.lower == pytest.approx(exact, rel=1e-5)


def test_lower_bound_is_certified_by_its_delta():
    # definition (2.32): det(I - M Delta) = 0 with sigma_max(Delta) = 1/mu_lower
    M = _cplx(np.random.default_rng(7), 4, 4)
    st = BlockStructure.of(complex_scalar("a"), complex_full("B", 2), complex_scalar("c"))
    r = mu_bounds(M, st)
    assert abs(np.linalg.det(np.eye(4) - M @ r.delta)) < 1e-8 * np.linalg.norm(M, 2) ** 4
    assert np.linalg.norm(r.delta, 2) == pytest.approx(1.0 / r.lower, rel=1e-8)


def test_g_scaling_tightens_bound_for_real_blocks():
    # real blocks: the (D,G) LMI bound (second algorithm) is <= the complex D bound, and the exact
    # real mu of a single real scalar is |m| for real m and 0 for non-real m
    M = _cplx(np.random.default_rng(1), 4, 4)
    st = BlockStructure.of(real_scalar("a"), real_scalar("b"), complex_full("F", 2))
    fast = mu_bounds(M, st, method="fast")
    lmi = mu_bounds(M, st, method="lmi")
    assert lmi.upper < fast.upper * (1 - 1e-3)
    one = BlockStructure.of(real_scalar("k"))
    assert mu_bounds(np.array([[1.0 + 1.0j]]), one, method="lmi").upper < 1e-2
    assert mu_bounds(np.array([[-2.5 + 0j]]), one).lower == pytest.approx(2.5)


@pytest.mark.parametrize("seed", [0, 1])
def test_mixed_real_complex_lower_bound_is_certified(seed):
    # definition (2.32) with real blocks: the returned Delta has real scalar blocks, det(I - M Delta) = 0,
    # and lower <= the (D,G) upper bound (second algorithm)
    M = _cplx(np.random.default_rng(seed), 4, 4)
    st = BlockStructure.of(real_scalar("F", 2), complex_full("P", 1), real_scalar("k"))
    r = mu_bounds(M, st, method="lmi")
    assert 0 < r.lower <= r.upper * (1 + 1e-6)
    D = r.delta
    assert abs(D[0, 0].imag) < 1e-12 and abs(D[3, 3].imag) < 1e-12 and D[0, 0] == pytest.approx(D[1, 1])
    assert abs(np.linalg.det(np.eye(4) - M @ D)) < 1e-8 * np.linalg.norm(M, 2) ** 4
    assert np.linalg.norm(D, 2) == pytest.approx(1 / r.lower, rel=1e-8)


def test_mu_sweep_of_scalar_system_is_its_gain():
    # single 1x1 complex block: mu(M(jw)) = |M(jw)|, peak = H-inf norm of a 2nd-order resonance
    wn, z = 10.0, 0.05
    G = control.ss(control.tf([wn ** 2], [1, 2 * z * wn, wn ** 2]))
    w = np.linspace(8, 12, 401)
    sw = mu_sweep(G, BlockStructure.of(complex_scalar("d")), w)
    peak = 1 / (2 * z * np.sqrt(1 - z ** 2))  # analytic resonance peak
    assert sw.peak_upper == pytest.approx(peak, rel=1e-4)
    assert sw.omega_peak == pytest.approx(wn * np.sqrt(1 - 2 * z ** 2), abs=0.01)
    assert sw.margin == pytest.approx(1 / sw.peak_upper)


def test_bad_inputs_raise():
    st = BlockStructure.of(complex_scalar("a"))
    with pytest.raises(ParameterError, match="method"):
        mu_bounds(np.eye(1), st, method="bogus")
    with pytest.raises(DimensionError, match="shape"):
        mu_bounds(np.eye(2), st)
    with pytest.raises(DimensionError, match="omega"):
        mu_sweep(zpk_to_ss([], [-1.0], 1.0), st, [])
