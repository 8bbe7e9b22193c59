"""Tests of the Glover-Doyle central controller (Namerikawa Theorems 2.1-2.2)."""

from __future__ import annotations

import control
import numpy as np
import pytest
import scipy.linalg as sla

import slycot

from gantry.errors import InfeasibleError, ParameterError, StabilizabilityError
from gantry.robustness.glover_doyle import central_controller, gamma_optimal, ric
from gantry.systems import GeneralizedPlant, closed_loop, freqresp


def _plant(seed, n=4, m1=3, m2=1, p1=3, p2=2, d=0.3):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    B = rng.standard_normal((n, m1 + m2))
    C = rng.standard_normal((p1 + p2, n))
    D = d * rng.standard_normal((p1 + p2, m1 + m2))
    return GeneralizedPlant.from_counts(control.ss(A, B, C, D), nu=m2, ny=p2)


def test_ric_matches_scipy_care():
    # second algorithm: scipy's solve_continuous_are on A'X + XA - XBR^-1B'X + Q = 0
    rng = np.random.default_rng(0)
    A = rng.standard_normal((5, 5))
    B = rng.standard_normal((5, 2))
    Q = np.eye(5)
    H = np.block([[A, -B @ B.T], [-Q, -A.T]])
    assert np.allclose(ric(H), sla.solve_continuous_are(A, B, Q, np.eye(2)), atol=1e-8)


@pytest.mark.parametrize("seed", [3, 5, 8])
def test_central_controller_equals_slycot_sb10fd(seed):
    # second algorithm: SLICOT SB10FD computes the same central controller at a fixed gamma
    P = _plant(seed)
    g = gamma_optimal(P, rtol=1e-2).gamma * 1.5
    ours = central_controller(P, gamma=g)
    A, B, C, D = P.packed()
    Ak, Bk, Ck, Dk, _ = slycot.sb10fd(P.n, P.nw + P.nu, P.nz + P.ny, P.nu, P.ny, g, A, B, C, D)
    ref = control.ss(Ak, Bk, Ck, Dk)
    w = np.logspace(-2, 2, 9)
    Kw, Rw = freqresp(ours.K, w), freqresp(ref, w)
    assert np.max(np.abs(Kw - Rw)) <= 1e-6 * np.max(np.abs(Rw))
    assert ours.closed_loop_norm < g


def test_gamma_optimal_matches_python_control_hinfsyn():
    # second algorithm: python-control hinfsyn (SLICOT SB10AD) optimal gamma
    P = _plant(11, d=0.0)
    sys = control.ss(P.A, np.hstack([P.B1, P.B2]), np.vstack([P.C1, P.C2]),
                     np.block([[np.zeros((3, 3)), np.array([[0], [0], [1.0]])],
                               [np.array([[0, 1.0, 0], [0, 0, 1.0]]), np.zeros((2, 1))]]))
    P = GeneralizedPlant.from_counts(sys, nu=1, ny=2)
    ours = gamma_optimal(P, rtol=1e-4)
    _, _, gam_ref, _ = control.hinfsyn(sys, 2, 1)
    assert ours.gamma == pytest.approx(gam_ref, rel=2e-3)


def test_below_optimal_gamma_is_infeasible():
    P = _plant(3)
    g = gamma_optimal(P, rtol=1e-3).gamma
    with pytest.raises(InfeasibleError):
        central_controller(P, gamma=0.9 * g)


def test_closed_loop_verified_independently():
    # closed-loop norm recomputed on a dense frequency grid (independent of the Hamiltonian test)
    P = _plant(5)
    g = 2.0 * gamma_optimal(P, rtol=1e-2).gamma
    r = central_controller(P, gamma=g)
    cl = closed_loop(P, r.K)
    w = np.logspace(-3, 3, 2000)
    grid_peak = max(np.linalg.norm(M, 2) for M in freqresp(cl, w))
    assert grid_peak <= r.closed_loop_norm * (1 + 1e-6) < g
    assert np.max(np.linalg.eigvals(cl.A).real) < 0


def test_bad_inputs():
    P = _plant(3)
    with pytest.raises(ParameterError, match="gamma"):
        central_controller(P, gamma=-1.0)
    Pbad = P.with_matrices(D11=np.zeros((3, 3)), D12=np.zeros((3, 1)), D21=np.zeros((2, 3)))  # D12 = 0 violates (A3)
    with pytest.raises(StabilizabilityError, match="A3"):
        central_controller(Pbad, gamma=10.0)
