"""Tests of gantry.synthesis.riccati (Glover-Doyle via SLICOT SB10FD, bounded bisection)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

from gantry.errors import ConfigError, InfeasibleError, StabilizabilityError
from gantry.synthesis.options import SynthesisOptions
from gantry.systems.plant import GeneralizedPlant
from gantry.synthesis.riccati import hinf_riccati

sys.path.insert(0, str(Path(__file__).parent))
from test_lmi import k0_optimal_plant, rand_plant  # noqa: E402


def test_analytic_k0_plant():
    # analytic: gamma_opt = 1 (K = 0 optimal, see test_lmi.k0_optimal_plant)
    r = hinf_riccati(k0_optimal_plant(), rtol=1e-6)
    assert r.gamma_opt == pytest.approx(1.0, rel=1e-4)
    assert r.closed_loop_stable and r.verified_norm <= r.gamma * (1 + 1e-6)


@pytest.mark.parametrize("seed", [1, 4, 9])
def test_against_slicot_sb10ad(seed):
    # second algorithm: SLICOT SB10AD (its own gamma iteration, the routine behind python-control's
    # hinfsyn), started from a finite gamma and in bisection mode (job=1) to keep it fast
    import slycot

    P = rand_plant(seed).without_D22()
    r = hinf_riccati(P, rtol=1e-5)
    A, B, C, D = P.packed()
    g_ref = slycot.sb10ad(P.n, P.nw + P.nu, P.nz + P.ny, P.nu, P.ny, 10.0 * r.gamma_opt, A, B, C, D,
                          job=1, gtol=1e-6)[0]
    assert r.gamma_opt == pytest.approx(float(g_ref), rel=2e-3)


def test_bounded_bisection_respects_given_bracket():
    P = rand_plant(1)
    free = hinf_riccati(P)
    r = hinf_riccati(P, gamma_low=0.5 * free.gamma_opt, gamma_high=4.0 * free.gamma_opt, rtol=1e-4)
    assert r.gamma_opt == pytest.approx(free.gamma_opt, rel=2e-4)
    assert r.solver_residuals["bisection_iterations"] <= 60


def test_singular_problem_rejected():
    P = GeneralizedPlant.from_matrices(A=[[0.0, 1.0], [0.0, -1.0]], B1=[[0.0, 0.0], [1.0, 0.0]], B2=[[0.0], [1.0]],
                         C1=[[1.0, 0.0], [0.0, 0.0]], C2=[[1.0, 0.0]], D12=[[0.0], [0.0]], D21=[[0.0, 1.0]])
    with pytest.raises(ConfigError, match="singular"):
        hinf_riccati(P)


def test_too_few_outputs_is_singular():
    P = GeneralizedPlant.from_matrices(A=[[-1.0]], B1=[[1.0]], B2=[[1.0]], C1=[[1.0]], C2=[[1.0]], D12=[[1.0]], D21=[[1.0]],
                         name="ok")
    hinf_riccati(P)     # regular: fine
    Q = GeneralizedPlant.from_matrices(A=[[-1.0]], B1=[[1.0]], B2=[[1.0, 1.0]], C1=[[1.0]], C2=[[1.0]],
                         D12=[[1.0, 0.0]], D21=[[1.0]])
    with pytest.raises(ConfigError, match="singular"):
        hinf_riccati(Q)


def test_infeasible_bounds():
    P = k0_optimal_plant()
    with pytest.raises(InfeasibleError, match="gamma_max"):
        hinf_riccati(P, options=SynthesisOptions(gamma_max=0.5))
    with pytest.raises(InfeasibleError, match="gamma_high"):
        hinf_riccati(P, gamma_high=0.9)


def test_unstabilizable_rejected():
    P = GeneralizedPlant.from_matrices(A=[[1.0, 0.0], [0.0, -1.0]], B1=[[1.0], [1.0]], B2=[[0.0], [1.0]],
                         C1=[[1.0, 1.0], [0.0, 0.0]], C2=[[1.0, 1.0]], D12=[[0.0], [1.0]], D21=[[1.0]])
    with pytest.raises(StabilizabilityError, match="not stabilizable"):
        hinf_riccati(P)
