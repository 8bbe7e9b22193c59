"""Tests of gantry.analysis.norms (H-inf norm by Hamiltonian bisection)."""

from __future__ import annotations

import math

import control
import numpy as np
import pytest
import slycot

from gantry.analysis.norms import hinf_norm, sigma_max_sweep
from gantry.errors import ConfigError, DimensionError, ParameterError


def test_first_order_analytic():
    # analytic: ||k a/(s + a)||_inf = k at omega = 0
    sys = control.ss(control.tf([3.0 * 5.0], [1.0, 5.0]))
    norm, w = hinf_norm(sys)
    assert norm == pytest.approx(3.0, rel=1e-7)
    assert w == pytest.approx(0.0, abs=1e-6)


@pytest.mark.parametrize("zeta", [0.5, 0.1, 0.01, 0.001])
@pytest.mark.parametrize("wn", [1.0, 580.0, 3e4])
def test_resonance_peak_analytic(zeta, wn):
    # analytic: wn^2/(s^2 + 2 zeta wn s + wn^2) peaks at 1/(2 zeta sqrt(1 - zeta^2))
    # at omega = wn sqrt(1 - 2 zeta^2) (zeta < 1/sqrt 2)
    sys = control.ss(control.tf([wn ** 2], [1.0, 2 * zeta * wn, wn ** 2]))
    norm, w = hinf_norm(sys)
    assert norm == pytest.approx(1.0 / (2 * zeta * math.sqrt(1 - zeta ** 2)), rel=1e-7)
    assert w == pytest.approx(wn * math.sqrt(1 - 2 * zeta ** 2), rel=1e-3)


def test_feedthrough_dominated_peak_at_infinity():
    # analytic: G = 2 - 1/(s+1) has |G(j w)| increasing to 2 as w -> inf
    sys = control.ss(-1.0, 1.0, -1.0, 2.0)
    norm, w = hinf_norm(sys)
    assert norm == pytest.approx(2.0, rel=1e-7)
    assert w == math.inf


def _rand_stable(seed: int, n: int, m: int, p: int, spread: float = 1.0):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A = A - (np.max(np.linalg.eigvals(A).real) + 0.05) * np.eye(n)
    T = np.diag(10.0 ** rng.uniform(-spread, spread, n))   # badly scaled realization
    A = np.linalg.solve(T, A @ T)
    B = np.linalg.solve(T, rng.standard_normal((n, m)))
    C = rng.standard_normal((p, n)) @ T
    D = 0.3 * rng.standard_normal((p, m))
    return A, B, C, D


@pytest.mark.parametrize("seed", range(8))
def test_against_slycot_ab13dd(seed):
    # second algorithm: SLICOT AB13DD (Bruinsma-Steinbuch in Fortran, with its own equilibration)
    n, m, p = 3 + seed % 5, 1 + seed % 3, 1 + (seed + 1) % 3
    A, B, C, D = _rand_stable(seed, n, m, p, spread=2.0)
    ref, _ = slycot.ab13dd("C", "I", "S", "D", n, m, p, A, np.eye(n), B, C, D)
    norm, _ = hinf_norm((A, B, C, D))
    assert norm == pytest.approx(float(ref), rel=1e-6)


@pytest.mark.parametrize("seed", range(4))
def test_against_dense_sweep(seed):
    # second algorithm: dense frequency sweep is a lower bound, close to the norm
    A, B, C, D = _rand_stable(100 + seed, 6, 2, 2)
    norm, w_pk = hinf_norm((A, B, C, D))
    omega = np.concatenate([np.logspace(-3, 3, 4000), [w_pk]]) if math.isfinite(w_pk) else np.logspace(-3, 3, 4000)
    sweep = sigma_max_sweep((A, B, C, D), omega)
    assert np.max(sweep) <= norm * (1 + 1e-9)
    assert np.max(sweep) >= norm * (1 - 1e-3)


def test_sweep_matches_python_control_frequency_response():
    # second algorithm: python-control frequency response
    A, B, C, D = _rand_stable(7, 4, 2, 3)
    sys = control.ss(A, B, C, D)
    omega = np.logspace(-2, 2, 50)
    resp = sys(1j * omega)                      # (p, m, k)
    ref = np.array([np.linalg.norm(resp[:, :, k], 2) for k in range(omega.size)])
    np.testing.assert_allclose(sigma_max_sweep(sys, omega), ref, rtol=1e-10)


def test_unstable_is_infinite():
    assert hinf_norm(control.ss(1.0, 1.0, 1.0, 0.0))[0] == math.inf


def test_bad_input():
    with pytest.raises(ConfigError, match="continuous-time"):
        hinf_norm(control.ss(0.5, 1.0, 1.0, 0.0, dt=0.1))
    with pytest.raises(DimensionError, match="state-space"):
        hinf_norm("not a system")
    with pytest.raises(ParameterError, match="rtol"):
        hinf_norm(control.ss(-1.0, 1.0, 1.0, 0.0), rtol=-1.0)
