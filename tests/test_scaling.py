"""Tests of gantry.synthesis.scaling (norm-preserving plant scaling)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import slycot

from gantry.analysis.norms import hinf_norm, sigma_max_sweep
from gantry.errors import DimensionError
from gantry.systems.plant import GeneralizedPlant
from gantry.synthesis.scaling import (PlantScaling, auto_frequency, balance_states, compute_scaling,
                                      transform_plant)
from gantry.systems.lft import closed_loop_matrices


def _badly_scaled_plant(seed: int = 0) -> GeneralizedPlant:
    rng = np.random.default_rng(seed)
    n, nw, nu, nz, ny = 5, 2, 1, 2, 2
    A = rng.standard_normal((n, n)) - 2.5 * np.eye(n)
    T = np.diag(10.0 ** rng.uniform(-3, 3, n))
    A = np.linalg.solve(T, A @ T) * 300.0          # fast, badly balanced
    B = np.linalg.solve(T, rng.standard_normal((n, nw + nu)))
    C = rng.standard_normal((nz + ny, n)) @ T
    D = rng.standard_normal((nz + ny, nw + nu))
    return GeneralizedPlant.from_matrices(A=A, B1=B[:, :nw], B2=1e3 * B[:, nw:], C1=C[:nz], C2=1e-2 * C[nz:],
                            D11=D[:nz, :nw], D12=1e3 * D[:nz, nw:], D21=1e-2 * D[nz:, :nw],
                            D22=0.1 * D[nz:, nw:])


def test_symmetric_frequency_scaling_preserves_norm_and_response():
    # analytic: G_s(j w) = G(j w0 w) for A/w0, B/sqrt(w0), C/sqrt(w0)
    P = _badly_scaled_plant()
    w0 = 512.0
    Ps = transform_plant(P, omega0=w0, t=np.ones(P.n), s_u=np.ones(P.nu), s_y=np.ones(P.ny))
    A, B, C, D = P.packed()
    As, Bs, Cs, Ds = Ps.packed()
    omega = np.logspace(-1, 1, 7)
    np.testing.assert_allclose(sigma_max_sweep((As, Bs, Cs, Ds), omega),
                               sigma_max_sweep((A, B, C, D), w0 * omega), rtol=1e-10)
    assert hinf_norm((As, Bs, Cs, Ds))[0] == pytest.approx(hinf_norm((A, B, C, D))[0], rel=1e-7)


def test_unsymmetric_frequency_scaling_is_equivalent():
    # analytic: (A/w0, B/w0, C) is the symmetric version after x -> sqrt(w0) x: same transfer function
    P = _badly_scaled_plant(1)
    A, B, C, D = P.packed()
    w0 = 300.0
    omega = np.logspace(-1, 1, 5)
    np.testing.assert_allclose(sigma_max_sweep((A / w0, B / w0, C, D), omega),
                               sigma_max_sweep((A / w0, B / math.sqrt(w0), C / math.sqrt(w0), D), omega),
                               rtol=1e-10)


def test_full_scaling_transfer_function_relation():
    # analytic: G_s(j w) = diag(I/sqrt(g0), S_y^-1) G(j w0 w) diag(I/sqrt(g0), S_u)
    P = _badly_scaled_plant(2)
    sc = compute_scaling(P, gamma0=4.0)
    Ps = sc.apply(P)
    w0 = sc.omega0
    for w in (0.3, 1.0, 3.0):
        def G(Q, s):
            A, B, C, D = Q.packed()
            return C @ np.linalg.solve(s * np.eye(Q.n) - A, B) + D
        Gs = G(Ps, 1j * w)
        Go = G(P, 1j * w0 * w)
        L = np.diag(np.concatenate([np.full(P.nz, 1 / math.sqrt(sc.gamma0)), 1 / sc.s_y]))
        R = np.diag(np.concatenate([np.full(P.nw, 1 / math.sqrt(sc.gamma0)), sc.s_u]))
        np.testing.assert_allclose(Gs, L @ Go @ R, rtol=1e-9, atol=1e-12 * np.abs(Gs).max())


def test_controller_unscaling_gives_the_same_closed_loop():
    # analytic: K = S_u K_s(s/w0) S_y^-1 closes the same loop, norm scaled by gamma0
    P = _badly_scaled_plant(3)
    sc = compute_scaling(P, gamma0=8.0)
    Ps = sc.apply(P)
    rng = np.random.default_rng(0)
    Ks = (-3.0 * np.eye(2) + 0.1 * rng.standard_normal((2, 2)), 1e-3 * rng.standard_normal((2, P.ny)),
          1e-3 * rng.standard_normal((P.nu, 2)), np.zeros((P.nu, P.ny)))
    K = sc.unscale_controller(*Ks)
    cl = closed_loop_matrices(P, K)
    cls = closed_loop_matrices(Ps, Ks)
    n_cl, n_cls = hinf_norm(cl)[0], hinf_norm(cls)[0]
    assert np.max(np.linalg.eigvals(cl[0]).real) < 0
    assert n_cl == pytest.approx(sc.gamma0 * n_cls, rel=1e-6)


def test_balance_states_equalizes_rows_and_columns():
    # property of Osborne balancing: row/column norms equal within a factor 2 (powers-of-2 steps)
    P = _badly_scaled_plant(4)
    A, B, C, _ = P.packed()
    t = balance_states(A, B, C)
    Ab = A * t[None, :] / t[:, None]
    Bb = B / t[:, None]
    Cb = C * t[None, :]
    for i in range(P.n):
        col = math.sqrt(np.sum(Ab[:, i] ** 2) - Ab[i, i] ** 2 + np.sum(Cb[:, i] ** 2))
        row = math.sqrt(np.sum(Ab[i, :] ** 2) - Ab[i, i] ** 2 + np.sum(Bb[i, :] ** 2))
        assert 0.2 < row / col < 5.0
    assert np.all(np.log2(t) == np.round(np.log2(t)))   # powers of 2: exact scaling


def test_balancing_reduces_norm_like_slicot_tb01id():
    # second algorithm: SLICOT TB01ID (1-norm balancing of [A B; C 0]); both must reduce the norm a lot
    P = _badly_scaled_plant(5)
    A, B, C, _ = P.packed()
    S = np.block([[A, B], [C, np.zeros((C.shape[0], B.shape[1]))]])
    t = balance_states(A, B, C)
    Sb = np.block([[A * t[None, :] / t[:, None], B / t[:, None]],
                   [C * t[None, :], np.zeros((C.shape[0], B.shape[1]))]])
    _, Ai, Bi, Ci, _ = slycot.tb01id(P.n, B.shape[1], C.shape[0], 10.0, A.copy(), B.copy(), C.copy(), job="A")
    Si = np.block([[Ai, Bi], [Ci, np.zeros((C.shape[0], B.shape[1]))]])
    ours, theirs, orig = np.linalg.norm(Sb, 1), np.linalg.norm(Si, 1), np.linalg.norm(S, 1)
    assert ours < 1e-2 * orig
    assert ours < 4.0 * theirs


def test_auto_frequency_is_geometric_mean_of_pole_moduli():
    # analytic: poles at 1, 100 and 1e4 rad/s -> w0 = sqrt(1 * 1e4) = 100 (rounded to 2^7 = 128)
    A = np.diag([-1.0, -100.0, -1e4, 0.0])
    assert auto_frequency(A) == 128.0


def test_scaling_dimension_errors():
    P = _badly_scaled_plant()
    with pytest.raises(DimensionError, match="scaling vectors"):
        transform_plant(P, omega0=1.0, t=np.ones(P.n + 1), s_u=np.ones(P.nu), s_y=np.ones(P.ny))


def test_identity_scaling_is_identity():
    P = _badly_scaled_plant()
    Ps = PlantScaling.identity(P).apply(P)
    for a, b in zip(P.packed(), Ps.packed(), strict=True):
        np.testing.assert_array_equal(a, b)


def test_d12_floor_lifts_nearly_singular_D12():
    # W_z2 = 1e-10 style: after the unit u-normalization D12 would be ~1e-10; the floor raises it
    # to >= d12_floor / sqrt(2) (power-of-2 rounding) while the transfer function relation holds
    P = _badly_scaled_plant(6)
    P = GeneralizedPlant.from_matrices(A=P.A, B1=P.B1, B2=P.B2, C1=P.C1, C2=P.C2, D11=P.D11,
                         D12=np.array([[0.0], [1e-10]]), D21=P.D21)
    plain = compute_scaling(P, d12_floor=0.0).apply(P)
    lifted_sc = compute_scaling(P, d12_floor=1e-3)
    lifted = lifted_sc.apply(P)
    assert np.linalg.norm(plain.D12) < 1e-8
    assert 1e-3 / math.sqrt(2) <= np.linalg.norm(lifted.D12) <= 1e-3 * math.sqrt(2)
    # still the same plant up to the known transformation (checked through the closed-loop norm of K = 0)
    K0 = (np.zeros((0, 0)), np.zeros((0, P.ny)), np.zeros((P.nu, 0)), np.zeros((P.nu, P.ny)))
    assert hinf_norm(closed_loop_matrices(lifted, K0))[0] == pytest.approx(
        hinf_norm(closed_loop_matrices(P, K0))[0], rel=1e-6)


def test_xy_balancing_factors_equalize_the_diagonals_in_powers_of_two():
    # f = (Y_ii / X_ii)^(1/4) rounded to powers of 2: X = diag(1, 1e-4), Y = diag(1, 1e4) gives f = (1, 100) -> (1, 128);
    # one row per grid point: geometric means first; nothing to do (all factors 1, a zero diagonal): None
    from gantry.systems.balance import xy_balancing_factors

    assert xy_balancing_factors(np.array([1.0, 1e-4]), np.array([1.0, 1e4])).tolist() == [1.0, 128.0]
    assert xy_balancing_factors(np.array([[1.0, 1e-6], [1.0, 1e-2]]), np.array([[1.0, 1e4], [1.0, 1e4]])).tolist() \
        == [1.0, 128.0]
    assert xy_balancing_factors(np.array([-1e-30, 1.0]), np.array([1e30, 1.0]))[0] == 2.0 ** 8   # clipped, sign ignored
    assert xy_balancing_factors(np.array([1.0, 2.0]), np.array([1.0, 2.0])) is None
    assert xy_balancing_factors(np.array([0.0, 1.0]), np.array([1.0, 1.0])) is None
