"""The conic layer of the LPV engine: probed LMI data (gantry.synthesis.conic) and the CVXOPT solver with the
structured KKT system (gantry.synthesis.sdp), against the Hamiltonian H-inf norm and CVXOPT's own KKT solver."""

from __future__ import annotations

import numpy as np
import pytest

from gantry.analysis.norms import hinf_norm
from gantry.synthesis.conic import AffineLMIProgram, solve_clarabel
from gantry.synthesis.sdp import pivot_terms, solve_cvxopt

SETTINGS = dict(abstol=1e-8, reltol=1e-8, feastol=1e-8, maxiters=100, refinement=3)


def _random_stable(seed: int, n: int = 4, m: int = 2, p: int = 2):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((n, n))
    A -= (np.max(np.linalg.eigvals(A).real) + 0.5 + rng.random()) * np.eye(n)
    return A, rng.standard_normal((n, m)), rng.standard_normal((p, n)), 0.3 * rng.standard_normal((p, m))


def _bounded_real(A, B, C, D) -> AffineLMIProgram:
    """min gamma s.t. [A'P + PA, PB, C'; B'P, -gamma I, D'; C, D, -gamma I] < 0, P > 0 (the bounded-real lemma):
    its optimum is ||G||_inf."""
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    prog = AffineLMIProgram()
    prog.variable("P", (1, n, n), symmetric=True)
    loc = {"P": ("P", np.ones(1))}

    def brl(v, gam):
        P = v["P"]
        N = P.shape[0]
        At, Bt = np.broadcast_to(A, (N, n, n)), np.broadcast_to(B, (N, n, m))
        Ct, Dt = np.broadcast_to(C, (N, p, n)), np.broadcast_to(D, (N, p, m))
        g = gam[:, :1, :1]
        return np.block([[np.swapaxes(At, 1, 2) @ P + P @ At, P @ Bt, np.swapaxes(Ct, 1, 2)],
                         [np.swapaxes(P @ Bt, 1, 2), -g * np.eye(m), np.swapaxes(Dt, 1, 2)],
                         [Ct, Dt, -g * np.eye(p)]])

    prog.lmi(brl, local=loc, margin=1e-9, label="bounded real")
    prog.lmi(lambda v, gam: -v["P"], local=loc, margin=1e-9, label="P > 0")
    prog.nonneg(lambda v, gam: np.concatenate([gam[:, 0], 1e3 - gam[:, 0]], axis=1), local={}, label="gamma")
    return prog


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_min_gamma_of_the_bounded_real_lemma_is_the_hamiltonian_norm(seed):
    sys = _random_stable(seed)
    data = _bounded_real(*sys).assemble()
    c = np.zeros(data.n_variables)
    norm = hinf_norm(sys)[0]
    for structured in (True, False):
        res = solve_cvxopt(data, c, gamma=None, settings=SETTINGS, minimize_gamma=True, structured=structured)
        assert res.status == "optimal"
        assert res.gamma == pytest.approx(norm, rel=1e-5)


def test_structured_and_default_kkt_take_the_same_steps():
    """The structured Schur complement is the same linear algebra as CVXOPT's dense one: same iterations, same
    point (to round-off of the factorizations)."""
    data = _bounded_real(*_random_stable(3)).assemble()
    c = np.zeros(data.n_variables)
    a = solve_cvxopt(data, c, gamma=None, settings=SETTINGS, minimize_gamma=True, structured=True)
    b = solve_cvxopt(data, c, gamma=None, settings=SETTINGS, minimize_gamma=True, structured=False)
    assert a.iterations == b.iterations
    assert np.allclose(a.x, b.x, rtol=1e-5, atol=1e-7 * np.max(np.abs(b.x)))


def test_fixed_gamma_below_the_norm_is_infeasible_and_above_feasible():
    sys = _random_stable(4)
    norm = hinf_norm(sys)[0]
    data = _bounded_real(*sys).assemble()
    c = np.zeros(data.n_variables)
    assert solve_cvxopt(data, c, gamma=0.97 * norm, settings=SETTINGS).status == "infeasible"
    res = solve_cvxopt(data, c, gamma=1.03 * norm, settings=SETTINGS)
    assert res.status == "optimal"
    # the point returned satisfies the LMI by our own eigenvalues (not the solver's word)
    n = sys[0].shape[0]
    iu = np.triu_indices(n)
    P = np.zeros((n, n))
    P[iu] = res.x
    P = P + np.triu(P, 1).T
    A, B, C, D = sys
    g = 1.03 * norm
    M = np.block([[A.T @ P + P @ A, P @ B, C.T], [B.T @ P, -g * np.eye(2), D.T], [C, D, -g * np.eye(2)]])
    assert np.max(np.linalg.eigvalsh(M)) < 0
    assert np.min(np.linalg.eigvalsh(P)) > 0


def test_clarabel_agrees_on_a_well_conditioned_problem():
    """Clarabel is kept for comparison: on a small, well-scaled problem it finds the same optimum (its failures
    on the GS problems are documented in docs/gs_design.md, "Solver")."""
    sys = _random_stable(5)
    data = _bounded_real(*sys).assemble()
    res = solve_clarabel(data, np.zeros(data.n_variables), gamma=None, minimize_gamma=True,
                         settings=dict(tol_gap_abs=1e-9, tol_gap_rel=1e-9, tol_feas=1e-9))
    assert res.status == "optimal"
    assert res.gamma == pytest.approx(hinf_norm(sys)[0], rel=1e-5)


def test_pivot_terms_rebuild_the_coefficient_matrices_exactly():
    rng = np.random.default_rng(7)
    m, d = 30, 9
    F = np.zeros((m, d, d))
    for j in range(m):                       # the structure of LMI coefficients: a few rows/columns each
        rows = rng.choice(d, size=rng.integers(1, 3), replace=False)
        for r in rows:
            g = rng.standard_normal(d) * (rng.random(d) < 0.5)
            F[j, r, :] += g
            F[j, :, r] += g
    owner, pivot, g = pivot_terms(F)
    R = np.zeros_like(F)
    for o, p, gv in zip(owner, pivot, g, strict=True):
        R[o, p, :] += gv
        R[o, :, p] += gv
    assert np.array_equal(np.sort(owner), owner)
    assert np.allclose(R, F, rtol=0, atol=1e-14)
    assert len(owner) <= 2 * m + 2 * m       # one or two terms per row touched
