"""Tests of gantry.synthesis.lmi (LTI H-inf by LMIs, Theorem 4.2 / (4.15)) and gantry.synthesis.verify."""

from __future__ import annotations

import json
import warnings

import control
import numpy as np
import pytest

from gantry.errors import (DimensionError, InfeasibleError, ParameterError, SolverAccuracyWarning,
                           SolverError, StabilizabilityError, VerificationError)
from gantry.synthesis import lmi as lmi_mod
from gantry.synthesis import lmi_problem
from gantry.synthesis.lmi import hinf_lmi
from gantry.synthesis.options import SynthesisOptions
from gantry.systems.plant import GeneralizedPlant
from gantry.synthesis.riccati import hinf_riccati
from gantry.synthesis.verify import absorb_D22, verify_controller
from gantry.systems.lft import closed_loop, closed_loop_matrices


def rand_plant(seed: int) -> GeneralizedPlant:
    """Seeded random regular plant: n = 2..8, nu, ny = 1..2, D11 != 0, D22 != 0 for every third seed.

    A has its rightmost eigenvalue in [-0.5, 1] (unstable ones included); B2, C2
    are dense, so (A, B2) is stabilizable and (C2, A) detectable generically
    (checked by the synthesis). D12 = [0; I] + noise, D21 = [0 I] + noise: regular.
    """
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 9))
    nu, ny = int(rng.integers(1, 3)), int(rng.integers(1, 3))
    nz, nw = nu + int(rng.integers(1, 3)), ny + int(rng.integers(1, 3))
    A = rng.standard_normal((n, n)) / np.sqrt(n)
    A = A - (np.max(np.linalg.eigvals(A).real) - rng.uniform(-1.0, 0.5)) * np.eye(n)
    D12 = np.vstack([np.zeros((nz - nu, nu)), np.eye(nu)]) + 0.1 * rng.standard_normal((nz, nu))
    D21 = np.hstack([np.zeros((ny, nw - ny)), np.eye(ny)]) + 0.1 * rng.standard_normal((ny, nw))
    return GeneralizedPlant.from_matrices(A=A, B1=rng.standard_normal((n, nw)), B2=rng.standard_normal((n, nu)),
                            C1=rng.standard_normal((nz, n)), C2=rng.standard_normal((ny, n)),
                            D11=0.2 * rng.standard_normal((nz, nw)), D12=D12, D21=D21,
                            D22=0.1 * rng.standard_normal((ny, nu)) if seed % 3 == 0 else None,
                            name=f"rand{seed}")


def k0_optimal_plant() -> GeneralizedPlant:
    """x' = -x + w1, z = [x; u], y = x + w2, u does not act on x (B2 = 0).

    Analytic: z1 = w1/(s+1) is independent of K, and any K != 0 only adds
    z2 = u, so K = 0 is optimal and gamma_opt = ||1/(s+1)||_inf = 1.
    """
    return GeneralizedPlant.from_matrices(A=[[-1.0]], B1=[[1.0, 0.0]], B2=[[0.0]], C1=[[1.0], [0.0]], C2=[[1.0]],
                            D12=[[0.0], [1.0]], D21=[[0.0, 1.0]], name="k0")


@pytest.fixture(scope="module")
def lmi_vs_riccati():
    out = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SolverAccuracyWarning)
        for seed in range(20):
            P = rand_plant(seed)
            out.append((P, hinf_lmi(P), hinf_riccati(P)))
    return out


def test_random_plants_cover_the_required_sizes(lmi_vs_riccati):
    sizes = {P.n for P, _, _ in lmi_vs_riccati}
    assert min(sizes) == 2 and max(sizes) == 8 and len(sizes) >= 5
    assert any(np.any(P.D22) for P, _, _ in lmi_vs_riccati)
    assert all(np.any(P.D11) for P, _, _ in lmi_vs_riccati)
    assert len({(P.nw, P.nu, P.nz, P.ny) for P, _, _ in lmi_vs_riccati}) >= 6


def test_lmi_gamma_matches_riccati_within_1_percent(lmi_vs_riccati):
    # second algorithm: Glover-Doyle Riccati (SLICOT SB10FD) with bisection, rtol 1e-4
    for P, r_lmi, r_ric in lmi_vs_riccati:
        assert r_lmi.gamma_opt == pytest.approx(r_ric.gamma_opt, rel=0.01), P.name


def test_verified_norm_within_1_percent_of_gamma(lmi_vs_riccati):
    # independent check: Hamiltonian-bisection norm of the closed loop (not SLICOT)
    for P, r, _ in lmi_vs_riccati:
        assert r.closed_loop_stable and np.all(r.closed_loop_poles.real < 0), P.name
        assert 0.99 * r.gamma <= r.verified_norm <= 1.01 * r.gamma, P.name
        assert r.gamma == pytest.approx((1 + r.options.backoff) * r.gamma_opt, rel=1e-12)
        # controller signal names follow the plant
        assert list(r.controller.input_labels) == list(P.y_names)
        assert list(r.controller.output_labels) == list(P.u_names)


def test_record_is_json(lmi_vs_riccati):
    _, r, rr = lmi_vs_riccati[0]
    for res in (r, rr):
        rec = res.to_record()
        text = json.dumps(rec, allow_nan=False)
        for key in ("gamma", "verified_norm", "closed_loop_stable", "closed_loop_poles", "solver_status",
                    "residuals", "reconstruction_cond"):
            assert key in rec
        assert json.loads(text)["method"] in ("lmi", "riccati")


def test_analytic_k0_plant():
    # analytic: gamma_opt = 1 (see k0_optimal_plant)
    r = hinf_lmi(k0_optimal_plant())
    assert r.gamma_opt == pytest.approx(1.0, rel=1e-4)
    assert r.verified_norm <= r.gamma * (1 + 1e-6)
    assert r.verified_norm >= 1.0 - 1e-9      # cannot beat the K-independent channel


def test_fixed_gamma_feasible_and_infeasible():
    P = k0_optimal_plant()
    r = hinf_lmi(P, gamma=1.5)
    assert r.gamma == 1.5 and r.verified_norm <= 1.5 * (1 + r.options.verify_tol)
    # analytic: gamma < 1 is impossible
    with pytest.raises(InfeasibleError, match="gamma = 0.9"):
        hinf_lmi(P, gamma=0.9)


def test_unstabilizable_plant_rejected():
    # analytic: unstable mode x1' = x1 not reached by u
    P = GeneralizedPlant.from_matrices(A=[[1.0, 0.0], [0.0, -1.0]], B1=[[1.0], [1.0]], B2=[[0.0], [1.0]],
                         C1=[[1.0, 1.0], [0.0, 0.0]], C2=[[1.0, 1.0]], D12=[[0.0], [1.0]], D21=[[1.0]])
    with pytest.raises(StabilizabilityError, match="not stabilizable"):
        hinf_lmi(P)


def test_undetectable_plant_rejected():
    P = GeneralizedPlant.from_matrices(A=[[1.0, 0.0], [0.0, -1.0]], B1=[[1.0], [1.0]], B2=[[1.0], [1.0]],
                         C1=[[1.0, 1.0], [0.0, 0.0]], C2=[[0.0, 1.0]], D12=[[0.0], [1.0]], D21=[[1.0]])
    with pytest.raises(StabilizabilityError, match="not detectable"):
        hinf_lmi(P)


def test_bad_arguments():
    P = k0_optimal_plant()
    with pytest.raises(DimensionError, match="GeneralizedPlant"):
        hinf_lmi(P.to_statespace())
    with pytest.raises(ParameterError, match="gamma"):
        hinf_lmi(P, gamma=-1.0)
    with pytest.raises(ParameterError, match="solver"):
        SynthesisOptions(solver="NOPE")
    with pytest.raises(ParameterError, match="backoff"):
        SynthesisOptions(backoff=-0.1)
    with pytest.raises(ParameterError, match="bound_frame"):
        SynthesisOptions(bound_frame="weird")
    with pytest.raises(TypeError):
        SynthesisOptions(0.1)  # keyword-only


def test_status_handling():
    info = {"iterations": 3}
    lmi_problem.check_status("optimal", "x", info)
    with pytest.warns(SolverAccuracyWarning, match="optimal_inaccurate"):
        lmi_problem.check_status("optimal_inaccurate", "x", info)
    with pytest.raises(InfeasibleError, match="infeasible"):
        lmi_problem.check_status("infeasible", "x", info)
    with pytest.raises(SolverError, match="unbounded"):
        lmi_problem.check_status("unbounded", "x", info)
    with pytest.raises(SolverError, match="solver_error"):
        lmi_problem.check_status("solver_error", "x", info)


def test_singular_plant_lmi_handles_it_and_bound_matters():
    # D12 = 0 on the performance output (the thesis's W_z2 -> 0): singular problem.
    # Analytic lower bound: z1 = x1 with x1' = -x1 + w1 + u has gamma >= 0 ... the LMI must
    # still return a verified controller, and a smaller variable bound cannot give a smaller gamma.
    P = GeneralizedPlant.from_matrices(A=[[0.0, 1.0], [0.0, -1.0]], B1=[[0.0, 0.0], [1.0, 0.0]], B2=[[0.0], [1.0]],
                         C1=[[1.0, 0.0], [0.0, 0.0]], C2=[[1.0, 0.0]], D12=[[0.0], [1e-10]],
                         D21=[[0.0, 1.0]], name="singular")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SolverAccuracyWarning)
        r_small = hinf_lmi(P, options=SynthesisOptions(variable_bound=1e2))
        r_big = hinf_lmi(P, options=SynthesisOptions(variable_bound=1e5))
    assert r_small.closed_loop_stable and r_big.closed_loop_stable
    assert r_big.verified_norm <= r_big.gamma * 1.02
    assert r_big.gamma_opt <= r_small.gamma_opt * (1 + 1e-3)
    with pytest.raises(Exception, match="singular"):
        hinf_riccati(P)


# ---- verify.py -------------------------------------------------------------------

def _plant_with_D22() -> GeneralizedPlant:
    P = rand_plant(3)
    assert np.any(P.D22)
    return P


def test_closed_loop_matches_frequency_domain_lft():
    # second algorithm: the lower LFT in the frequency domain,
    # G_cl(s) = P11 + P12 K (I - P22 K)^-1 P21 with positive feedback u = K y (4.2), D22 != 0
    P = _plant_with_D22()
    rng = np.random.default_rng(1)
    nk = 3
    Ak = -2 * np.eye(nk) + 0.2 * rng.standard_normal((nk, nk))
    Bk, Ck = 0.3 * rng.standard_normal((nk, P.ny)), 0.3 * rng.standard_normal((P.nu, nk))
    Dk = 0.1 * rng.standard_normal((P.nu, P.ny))
    K = control.ss(Ak, Bk, Ck, Dk, inputs=list(P.y_names), outputs=list(P.u_names), name="K")
    cl = closed_loop(P, K)
    assert list(cl.input_labels) == list(P.w_names) and list(cl.output_labels) == list(P.z_names)
    A, B, C, D = P.packed()
    for s in (0.3j, 2j, 1 + 1j):
        G = C @ np.linalg.solve(s * np.eye(P.n) - A, B) + D
        P11, P12 = G[:P.nz, :P.nw], G[:P.nz, P.nw:]
        P21, P22 = G[P.nz:, :P.nw], G[P.nz:, P.nw:]
        Ks = Ck @ np.linalg.solve(s * np.eye(nk) - Ak, Bk) + Dk
        ref = P11 + P12 @ Ks @ np.linalg.solve(np.eye(P.ny) - P22 @ Ks, P21)
        np.testing.assert_allclose(np.atleast_2d(cl(s)), ref, rtol=1e-9, atol=1e-12)


def test_absorb_D22_gives_the_loop_of_the_D22_free_design():
    # analytic: K = K0 (I + D22 K0)^-1 on the plant with D22 equals K0 on the plant without D22
    P = _plant_with_D22()
    rng = np.random.default_rng(2)
    K0 = (-np.eye(2), rng.standard_normal((2, P.ny)), rng.standard_normal((P.nu, 2)),
          0.2 * rng.standard_normal((P.nu, P.ny)))
    K = absorb_D22(*K0, P.D22)
    a = closed_loop_matrices(P, K)
    b = closed_loop_matrices(P.without_D22(), K0)
    for s in (0.5j, 3j):
        Ga = a[2] @ np.linalg.solve(s * np.eye(a[0].shape[0]) - a[0], a[1]) + a[3]
        Gb = b[2] @ np.linalg.solve(s * np.eye(b[0].shape[0]) - b[0], b[1]) + b[3]
        np.testing.assert_allclose(Ga, Gb, rtol=1e-9, atol=1e-12)


def test_verification_rejects_bad_controllers():
    P = k0_optimal_plant()
    # a static K = 0 controller has norm exactly 1 (analytic)
    K0 = (np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.zeros((1, 1)))
    rep = verify_controller(P, K0, gamma=1.0, tol=1e-6)
    assert rep.hinf_norm == pytest.approx(1.0, rel=1e-7)
    with pytest.raises(VerificationError, match="exceeds"):
        verify_controller(P, K0, gamma=0.9, tol=0.01)
    # an unstable controller: x_K' = x_K + y
    Kbad = (np.array([[1.0]]), np.array([[1.0]]), np.array([[1.0]]), np.zeros((1, 1)))
    with pytest.raises(VerificationError, match="unstable"):
        verify_controller(P, Kbad, gamma=10.0)
    with pytest.raises(VerificationError, match="reconstruction condition"):
        verify_controller(P, K0, gamma=1.0, reconstruction_cond=1e14, max_cond=1e12)
    with pytest.raises(DimensionError, match="controller must map"):
        closed_loop(P, (np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), np.zeros((1, 2))))


# ---- invariance of the whole engine under a change of units -------------------------

def _change_units(P: GeneralizedPlant, *, omega0: float, seed: int) -> GeneralizedPlant:
    """The same plant with time in units of 1/omega0, states and u, y in random powers of 10.

    G_new(s) = diag(I, S_y^-1) G(s / omega0) diag(I, S_u): the optimal gamma is unchanged (analytic).
    """
    from gantry.synthesis.scaling import transform_plant

    rng = np.random.default_rng(seed)
    return transform_plant(P, omega0=omega0, t=10.0 ** rng.integers(-4, 5, P.n),
                           s_u=10.0 ** rng.integers(-4, 5, P.nu), s_y=10.0 ** rng.integers(-4, 5, P.ny))


@pytest.mark.parametrize("seed", [2, 7])
def test_gamma_invariant_under_change_of_units_regular(seed):
    # analytic: gamma_opt does not depend on units of time, states, u and y
    P = rand_plant(seed)
    Q = _change_units(P, omega0=1e-3, seed=seed)      # time in ms: poles x 1000
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SolverAccuracyWarning)
        rP, rQ = hinf_lmi(P), hinf_lmi(Q)
    assert rQ.gamma_opt == pytest.approx(rP.gamma_opt, rel=2e-3)
    assert rQ.verified_norm <= rQ.gamma * 1.01


def test_badly_scaled_singular_plant():
    # the singular plant of test_singular_plant_... in badly chosen units (time in 1/3000 s,
    # states and signals spanning 1e-4..1e4) with D12 = 1e-10: the engine must still return a
    # verified controller, with about the same gamma (singular: the infimum is approached, so 5 %)
    P = GeneralizedPlant.from_matrices(A=[[0.0, 1.0], [0.0, -1.0]], B1=[[0.0, 0.0], [1.0, 0.0]], B2=[[0.0], [1.0]],
                         C1=[[1.0, 0.0], [0.0, 0.0]], C2=[[1.0, 0.0]], D12=[[0.0], [1e-10]],
                         D21=[[0.0, 1.0]], name="singular")
    Q = _change_units(P, omega0=1.0 / 3000.0, seed=3)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SolverAccuracyWarning)
        rP = hinf_lmi(P, options=SynthesisOptions(variable_bound=None))
        rQ = hinf_lmi(Q, options=SynthesisOptions(variable_bound=None))
    assert rQ.closed_loop_stable and rQ.verified_norm <= rQ.gamma * 1.02
    assert rQ.gamma_opt == pytest.approx(rP.gamma_opt, rel=0.05)


def test_verified_norms_agree_with_slicot_ab13dd(lmi_vs_riccati):
    # second algorithm for the verification itself: SLICOT AB13DD on every synthesized closed loop
    import slycot

    for P, r, _ in lmi_vs_riccati:
        A, B, C, D = closed_loop_matrices(P, r.controller)
        n = A.shape[0]
        ref, _ = slycot.ab13dd("C", "I", "S", "D", n, B.shape[1], C.shape[0], A, np.eye(n), B, C, D)
        assert r.verified_norm == pytest.approx(float(ref), rel=1e-6), P.name


def test_thesis_figure_4_1_plant():
    # integration: the singular (W_z2 = 1e-10) Figure 4.1 plant of gantry.designs with default options.
    # Property (analytic): a smaller variable bound cannot give a smaller gamma.
    from gantry.designs.figure_4_1 import lti_generalized_plant

    P = lti_generalized_plant()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SolverAccuracyWarning)
        r_def = hinf_lmi(P)
        r_small = hinf_lmi(P, options=SynthesisOptions(variable_bound=1e2))
    for r in (r_def, r_small):
        assert r.closed_loop_stable
        assert r.verified_norm <= r.gamma * (1 + r.options.verify_tol)
    assert r_def.gamma_opt <= r_small.gamma_opt * (1 + 1e-3)


# ---- enforcement of solver status and verification inside hinf_lmi ---------------

def _patched_solve(monkeypatch, status: str):
    orig = lmi_problem.solve_conic

    def fake(prob, options):
        st, info = orig(prob, options)
        info["status"] = status
        return status, info

    monkeypatch.setattr(lmi_problem, "solve_conic", fake)


def test_inaccurate_status_warns_but_verified_result_is_returned(monkeypatch):
    _patched_solve(monkeypatch, "optimal_inaccurate")
    with pytest.warns(SolverAccuracyWarning, match="optimal_inaccurate"):
        r = hinf_lmi(k0_optimal_plant())
    assert r.solver_status == "optimal_inaccurate"
    assert r.verified_norm <= r.gamma * (1 + r.options.verify_tol)


def test_solver_failure_status_raises(monkeypatch):
    _patched_solve(monkeypatch, "solver_error")
    with pytest.raises(SolverError, match="solver_error"):
        hinf_lmi(k0_optimal_plant())


def test_unverifiable_controller_is_never_returned(monkeypatch):
    # sabotage the reconstruction: a destabilizing controller must raise VerificationError
    def bad(P, sol):
        n = P.n
        return (np.eye(n), np.ones((n, P.ny)), np.ones((P.nu, n)), 10.0 * np.ones((P.nu, P.ny))), 1.0

    monkeypatch.setattr(lmi_mod, "reconstruct_controller", bad)
    with pytest.raises(VerificationError, match="no reconstructed controller passed verification"):
        hinf_lmi(k0_optimal_plant())


def test_no_control_input_is_a_dimension_error():
    P = GeneralizedPlant.from_matrices(A=[[-1.0]], B1=[[1.0]], B2=np.zeros((1, 0)), C1=[[1.0]], C2=[[1.0]], D21=[[1.0]])
    with pytest.raises(DimensionError, match="nu=0"):
        hinf_lmi(P)


# ---- large optima and badly scaled data (issue 24, item 6) ---------------------------

@pytest.mark.parametrize("seed", range(8))
def test_large_optima_in_bad_units_are_certified_within_2_percent_of_riccati(seed):
    # the random plant with its disturbances scaled so that gamma_opt is 1e4, 1e5 and 9e5 (T_zw scales with
    # w: analytic), in units where states, u and y span 1e-3 .. 1e3; second algorithm: the Glover-Doyle
    # Riccati bisection (SLICOT SB10FD). Certified within 2 % above it, never below, verified norm <= gamma.
    from gantry.synthesis.scaling import transform_plant

    P = rand_plant(seed)
    base = hinf_riccati(P).gamma_opt
    rng = np.random.default_rng(100 + seed)
    units = dict(omega0=1.0, t=10.0 ** rng.integers(-3, 4, P.n), s_u=10.0 ** rng.integers(-3, 4, P.nu),
                 s_y=10.0 ** rng.integers(-3, 4, P.ny))
    for target in (1e4, 1e5, 9e5):
        g = target / base
        Q = transform_plant(GeneralizedPlant.from_matrices(
            A=P.A, B1=P.B1 * g, B2=P.B2, C1=P.C1, C2=P.C2, D11=P.D11 * g, D12=P.D12, D21=P.D21 * g, D22=P.D22,
            name=f"{P.name}x{target:g}"), **units)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SolverAccuracyWarning)
            ric = hinf_riccati(Q, options=SynthesisOptions(gamma_max=1e8)).gamma_opt
            lmi = hinf_lmi(Q)
        assert ric == pytest.approx(target, rel=2e-3), Q.name
        assert ric * (1 - 2e-3) <= lmi.gamma <= 1.02 * ric, Q.name
        assert lmi.verified_norm <= lmi.gamma * 1.001, Q.name
