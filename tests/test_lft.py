"""Tests of gantry.robustness.lft and gantry.robustness.uncertainty."""

from __future__ import annotations

import control
import numpy as np
import pytest

from gantry.errors import ConfigError, DimensionError, ParameterError
from gantry.robustness.lft import feedback_loop, lft_lower, lft_upper, zpk_to_ss
from gantry.systems import freqresp, lft
from gantry.robustness.uncertainty import BlockStructure, UncertainBlock, complex_full, complex_scalar, real_scalar


def test_lower_lft_matches_loop_equations():
    # reference: solve the loop equations (2.44) e = M11 d + M12 w, z = M21 d + M22 w, w = Delta z directly
    rng = np.random.default_rng(0)
    M = rng.standard_normal((5, 4))
    Delta = 0.3 * rng.standard_normal((2, 3))  # w (2) = Delta z (3): M22 is 3x2
    F = lft_lower(M, Delta)
    d = rng.standard_normal(2)
    M11, M12, M21, M22 = M[:2, :2], M[:2, 2:], M[2:, :2], M[2:, 2:]
    # unknown w: w = Delta (M21 d + M22 w)
    w = np.linalg.solve(np.eye(2) - Delta @ M22, Delta @ M21 @ d)
    e = M11 @ d + M12 @ w
    assert np.allclose(F @ d, e)


def test_upper_lft_is_lower_lft_of_swapped_matrix():
    # analytic identity: F_u(M, D) = F_l(M', D) with M' = [[M22, M21], [M12, M11]]
    rng = np.random.default_rng(1)
    M = rng.standard_normal((4, 4))
    Delta = 0.4 * rng.standard_normal((1, 1))
    Mswap = np.block([[M[1:, 1:], M[1:, :1]], [M[:1, 1:], M[:1, :1]]])
    assert np.allclose(lft_upper(M, Delta), lft_lower(Mswap, Delta))


def test_coprime_factor_ulft_3_36_gives_perturbed_plant():
    # (3.36)-(3.37) with Delta = [Delta_N, Delta_M] reproduces (M + D_M)^{-1} (N + D_N) (scalar case)
    N, Mf, dN, dM = 0.7 + 0.2j, 1.3 - 0.1j, 0.05, -0.08
    G = N / Mf
    # upper loop: inputs [phi; u] -> outputs [zN; zM; y] with zN = u, zM = y = M^-1 phi + G u
    P = np.array([[0, 1], [1 / Mf, G], [1 / Mf, G]], dtype=complex)
    Delta = np.array([[dN, -dM]])  # phi = dN*zN - dM*zM
    Gd = lft_upper(P, Delta)
    assert np.allclose(Gd, (N + dN) / (Mf + dM))


def test_ill_posed_lft_raises():
    M = np.array([[1.0, 1.0], [1.0, 1.0]])
    with pytest.raises(DimensionError, match="ill posed"):
        lft_lower(M, np.array([[1.0]]))


def test_ss_lft_matches_frequency_domain_formula_with_d22():
    # reference: the matrix LFT (2.8) applied point-wise in frequency
    rng = np.random.default_rng(2)
    P = control.rss(4, 3, 3)
    P = control.ss(P.A, P.B, P.C, 0.2 * rng.standard_normal((3, 3)))
    K = control.rss(2, 1, 1)
    K = control.ss(K.A, K.B, K.C, [[0.3]])
    cl = lft(P, K, nu=1, ny=1)
    w = np.array([0.3, 2.0, 11.0])
    Pw, Kw, Cw = freqresp(P, w), freqresp(K, w), freqresp(cl, w)
    for k in range(w.size):
        assert np.allclose(Cw[k], lft_lower(Pw[k], Kw[k]))


def test_freqresp_matches_python_control():
    sys = control.rss(6, 2, 3)
    w = np.logspace(-1, 2, 5)
    ref = np.moveaxis(sys(1j * w), -1, 0)
    assert np.allclose(freqresp(sys, w), ref)


def test_feedback_loop_matches_python_control_feedback():
    G = zpk_to_ss([-1.0], [-2.0, -3.0, 0.5], 4.0)
    K = zpk_to_ss([], [-10.0], 20.0)
    ours = np.sort_complex(np.linalg.eigvals(feedback_loop(G, K).A))
    ref = np.sort_complex(control.poles(control.feedback(G * K, 1)))
    assert np.allclose(ours, ref)


def test_block_structure_sizes_and_assembly():
    st = BlockStructure.of(real_scalar("k", 2), complex_full("perf", 1, 2), complex_scalar("c"))
    assert (st.n_z, st.n_w) == (5, 4)
    D = st.assemble([0.5, np.array([[1.0, 2.0]]), 1j])
    assert D.shape == (4, 5)
    assert np.allclose(D[:2, :2], 0.5 * np.eye(2)) and D[3, 4] == 1j
    assert st.index("perf") == 1


@pytest.mark.parametrize("make, match", [
    (lambda: UncertainBlock("x", "bogus"), "kind"),
    (lambda: UncertainBlock("x", "real_scalar", 0), "x.size"),
    (lambda: UncertainBlock("x", "real_scalar", 1, 2), "cols"),
    (lambda: BlockStructure.of(real_scalar("a"), real_scalar("a")), "unique"),
    (lambda: BlockStructure(()), "at least one"),
    (lambda: BlockStructure.of(real_scalar("a")).index("b"), "No uncertainty block"),
])
def test_bad_structures_raise(make, match):
    with pytest.raises((ConfigError, ParameterError), match=match):
        make()


def test_check_matrix_shape():
    st = BlockStructure.of(complex_scalar("a"), complex_scalar("b"))
    with pytest.raises(DimensionError, match=r"\(2, 2\)"):
        st.check_matrix(np.zeros((3, 2)))
