"""Tests of the LPV engine: gridded plants (gantry.systems.grid) and gantry.synthesis.lpv (Theorem 4.3, (4.15)-(4.21)).

A small parameter-dependent plant (2 states, regular: D12, D21 of full rank)
where the answers can be checked independently: the Riccati H-inf synthesis
of python-control/SLICOT (second algorithm), the Hamiltonian H-inf norm of
gantry.analysis.norms, and the bounded real lemma (4.5) with a rate term.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from gantry.errors import DimensionError, InfeasibleError, ParameterError, VerificationError
from gantry.synthesis.lpv import FACTORIZATIONS, LPVSynthesisOptions, hinf_lpv, verify_lpv
from gantry.systems.grid import Gridded, SchedulingGrid, SchedulingParameter
from gantry.systems.plant import GeneralizedPlant


def toy_plant(p: float, *, dependent: bool = True) -> GeneralizedPlant:
    a = p if dependent else 0.5
    A = np.array([[0.0, 1.0], [-1.0 - a, -0.4 + 0.2 * a]])
    return GeneralizedPlant.from_matrices(A=A, B1=np.array([[0.0, 0.0], [1.0 + 0.3 * a, 0.0]]), B2=np.array([[0.0], [1.0]]),
                            C1=np.array([[1.0, 0.0], [0.0, 0.0]]), C2=np.array([[1.0, 0.0]]),
                            D12=np.array([[0.0], [1.0]]), D21=np.array([[0.0, 1.0]]), name="toy")


def toy_lpv(*, dependent: bool = True, grid=(0.0, 0.5, 1.0), rate=0.5) -> Gridded:
    par = SchedulingParameter("p", bounds=(0.0, 1.0), rate_bounds=(-rate, rate))
    return Gridded.sample(lambda th: toy_plant(th["p"], dependent=dependent), SchedulingGrid([par], {"p": list(grid)}))


PLAIN = dict(frequency_scale=1.0, state_scaling=False)  # scaled = original coordinates


@pytest.fixture(scope="module")
def toy_result():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return hinf_lpv(toy_lpv(grid=(0.0, 0.25, 0.5, 0.75, 1.0)), options=LPVSynthesisOptions(**PLAIN),
                        verify_grid={"p": np.linspace(0.0, 1.0, 101)})


def _closed_loop(P: GeneralizedPlant, K):
    from gantry.systems.lft import closed_loop_matrices

    return closed_loop_matrices(P, (K.A, K.B, K.C, K.D))


# ----------------------------------------------------------------- plant type
def test_gridded_plant_is_addressed_by_name():
    lpv = toy_lpv()
    assert lpv.names == ("p",) and lpv.size == 3 and lpv.shape == (3,)
    np.testing.assert_array_equal(lpv.at(p=0.5).A, toy_plant(0.5).A)
    np.testing.assert_array_equal(lpv.evaluate(p=0.3).A, toy_plant(0.3).A)
    np.testing.assert_array_equal(lpv.rate_vertices, [[-0.5], [0.5]])
    assert lpv.stacked()["A"].shape == (3, 2, 2)
    with pytest.raises(ParameterError, match="not a grid point"):
        lpv.at(p=0.3)
    with pytest.raises(ParameterError, match="missing"):
        lpv.evaluate(theta=0.3)
    with pytest.raises(ParameterError, match=r"lie in \[0.0, 1.0\]"):
        lpv.evaluate(p=1.5)


@pytest.mark.parametrize("kwargs, exc, match", [
    (dict(bounds=(1.0, 0.0), rate_bounds=(-1, 1)), ParameterError, "theta_lo < theta_hi"),
    (dict(bounds=(0.0, 1.0), rate_bounds=(1, -1)), ParameterError, "nu_lo <= nu_hi"),
    (dict(bounds=(0.0, float("nan")), rate_bounds=(-1, 1)), ParameterError, "finite"),
])
def test_scheduling_parameter_validation(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        SchedulingParameter("p", **kwargs)


def test_grid_validation():
    par = SchedulingParameter("p", bounds=(0.0, 1.0), rate_bounds=(-1, 1))
    with pytest.raises(ParameterError, match="strictly increasing"):
        SchedulingGrid([par], {"p": [0.5, 0.2]})
    with pytest.raises(ParameterError, match="must lie in"):
        SchedulingGrid([par], {"p": [0.5, 1.2]})
    P3 = GeneralizedPlant.from_matrices(A=np.eye(3), B1=np.zeros((3, 2)), B2=np.ones((3, 1)), C1=np.zeros((2, 3)),
                          C2=np.ones((1, 3)))
    with pytest.raises(DimensionError, match="dimensions"):
        Gridded(SchedulingGrid([par], {"p": [0.0, 1.0]}), (toy_plant(0.0), P3))


def test_options_validation():
    with pytest.raises(ParameterError, match="basis"):
        LPVSynthesisOptions(basis="quartic")
    with pytest.raises(ParameterError, match="rebalance_iter"):
        LPVSynthesisOptions(rebalance_iter=-1)
    with pytest.raises(ParameterError, match="backoff"):
        LPVSynthesisOptions(backoff=2.0)
    with pytest.raises(ParameterError, match="variable_bound"):
        LPVSynthesisOptions(variable_bound=-1.0)


# ------------------------------------------------------------ synthesis checks
def test_constant_plant_lpv_gamma_equals_lti_gamma():
    # second implementation: the LTI LMI engine gantry.synthesis.lmi.hinf_lmi (Theorem 4.2 form,
    # its own scaling and solve); and the achieved closed-loop H-inf norm (Hamiltonian bisection)
    from gantry.analysis.norms import hinf_norm
    from gantry.synthesis.lmi import hinf_lmi

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = hinf_lpv(toy_lpv(dependent=False), options=LPVSynthesisOptions(backoff=0.0))
        lti = hinf_lmi(toy_plant(0.0, dependent=False))
    assert res.gamma_opt == pytest.approx(lti.gamma_opt, rel=1e-4)
    # the certified gamma lies within the bisection tolerance above the optimum, and the
    # achieved closed-loop norm between the optimum and the certified bound
    assert lti.gamma_opt * (1 - 1e-4) <= res.gamma <= lti.gamma_opt * (1 + 2 * res.options.bisection_rtol)
    K = res.controller(0.5, 0.0)
    norm, _ = hinf_norm(_closed_loop(toy_plant(0.5, dependent=False), K))
    assert lti.gamma_opt * (1 - 1e-3) <= norm <= res.gamma * (1 + 1e-6)


def test_lpv_gamma_bounds_frozen_closed_loops(toy_result):
    # independent check: Hamiltonian H-inf norm of each frozen loop (theta_dot = 0) is <= gamma
    from gantry.analysis.norms import hinf_norm

    res = toy_result
    assert res.verification is not None and res.verification.passed
    for p in (0.0, 0.13, 0.5, 0.77, 1.0):
        K = res.controller(p, 0.0)
        Acl, Bcl, Ccl, Dcl = _closed_loop(toy_plant(p), K)
        assert np.max(np.linalg.eigvals(Acl).real) < 0
        norm, _ = hinf_norm((Acl, Bcl, Ccl, Dcl))
        assert norm <= res.gamma * (1 + 1e-6)


@pytest.mark.parametrize("factorization", FACTORIZATIONS)
def test_construction_satisfies_rate_dependent_bounded_real_lemma(toy_result, factorization):
    # independent check of (4.17)-(4.21) incl. the X Ydot + N Mdot term: the closed loop with
    # K(theta, theta_dot) and P(theta) = [X N; N^T Z] built from X, Y, N, M satisfies (4.5) with P_dot.
    res = toy_result
    sol = res.solution
    assert sol.w0 == 1.0 and np.all(sol.t == 1.0)

    def P_of(p):
        v = sol.evaluate(np.array([[p]]))
        X, Y = v["X"][0], v["Y"][0]
        I = np.eye(2)
        if factorization == "N=I-XY,M=I":
            N, M = I - X @ Y, I
        elif factorization == "N=X-inv(Y),M=-Y":
            N, M = X - np.linalg.inv(Y), -Y
        else:
            N, M = -X, Y - np.linalg.inv(X)
        Pi1 = np.block([[Y, I], [M, np.zeros((2, 2))]])
        Pi2 = np.block([[I, X], [np.zeros((2, 2)), N.T]])
        return Pi2 @ np.linalg.inv(Pi1)

    h = 1e-6
    for p, pd in [(0.3, 0.5), (0.3, -0.5), (0.62, 0.5), (0.9, -0.2)]:
        K = res.controller(p, pd, factorization=factorization)
        Acl, Bcl, Ccl, Dcl = _closed_loop(toy_plant(p), K)
        P = P_of(p)
        Pdot = (P_of(p + h) - P_of(p - h)) / (2 * h) * pd
        g = res.gamma
        L = np.block([[Acl.T @ P + P @ Acl + Pdot, P @ Bcl, Ccl.T],
                      [Bcl.T @ P, -g * np.eye(Bcl.shape[1]), Dcl.T],
                      [Ccl, Dcl, -g * np.eye(Ccl.shape[0])]])
        L = 0.5 * (L + L.T)
        assert np.max(np.linalg.eigvalsh(L)) < 1e-6 * np.linalg.norm(L, 2)
        assert np.min(np.linalg.eigvalsh(0.5 * (P + P.T))) > 0


def test_dense_verification_catches_corrupted_solution(toy_result):
    from dataclasses import replace

    res = toy_result
    dense = toy_lpv().resample({"p": np.linspace(0, 1, 101)})
    good = verify_lpv(res.solution, dense)
    assert good.passed and good.worst_lmi < 0 and good.worst_coupling > 0
    assert good.lmi_max_eig.shape == (101, 2)
    # corrupt: flip the sign of the theta-dependent part of X -> LMIs fail somewhere on the grid
    Xk = res.solution.Xk.copy()
    Xk[0] = -Xk[0]
    bad = verify_lpv(replace(res.solution, Xk=Xk), dense)
    assert not bad.passed and bad.worst_lmi > 0
    # gamma below the certified one also fails
    assert not verify_lpv(res.solution, dense, gamma=0.5 * res.gamma).passed


def test_constant_Y_removes_rate_dependence_and_costs_gamma(toy_result):
    # Section 4.2.1: Y constant and M = I -> A_K independent of theta_dot; conservatism: gamma >=
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        resY = hinf_lpv(toy_lpv(grid=(0.0, 0.25, 0.5, 0.75, 1.0)),
                        options=LPVSynthesisOptions(y_constant=True, **PLAIN))
    K1 = resY.controller(0.4, -0.5, factorization="N=I-XY,M=I")
    K2 = resY.controller(0.4, 0.5, factorization="N=I-XY,M=I")
    np.testing.assert_allclose(K1.A, K2.A, rtol=1e-10, atol=1e-10)
    assert resY.gamma_opt >= toy_result.gamma_opt * (1 - 1e-4)
    assert resY.solution.basis_Y.is_constant and not resY.solution.theta_dot_dependent


def test_nonzero_D22_is_rejected():
    par = SchedulingParameter("p", bounds=(0.0, 1.0), rate_bounds=(-1, 1))
    P = toy_plant(0.2)
    P22 = P.with_matrices(D22=np.array([[0.1]]))
    lpv = Gridded(SchedulingGrid([par], {"p": [0.2]}), (P22,))
    with pytest.raises(DimensionError, match="D22"):
        hinf_lpv(lpv)


def test_record_reports_status_and_residuals(toy_result):
    rec = toy_result.record()
    assert rec["verified"] is True and rec["dense_verification"]["max_lmi_eig"] < 0
    assert all(s["status"] in ("optimal", "optimal_inaccurate", "solver_error", "infeasible") for s in rec["solves"])
    assert rec["solves"][0]["stage"].startswith("min-gamma")
    lo, hi = rec["gamma_bracket"]
    assert hi == rec["gamma"] and 0 <= lo <= hi


def _bump_plant(p: float) -> GeneralizedPlant:
    """Equal plants at p = 0 and p = 1, a lightly damped one in between: a 2-point design grid misses it."""
    b = np.sin(np.pi * p)
    A = np.array([[0.0, 1.0], [-1.0 - 3.0 * b, -0.4 + 0.38 * b]])
    return GeneralizedPlant.from_matrices(A=A, B1=np.array([[0.0, 0.0], [1.0, 0.0]]), B2=np.array([[0.0], [1.0]]),
                            C1=np.array([[1.0, 0.0], [0.0, 0.0]]), C2=np.array([[1.0, 0.0]]),
                            D12=np.array([[0.0], [0.1]]), D21=np.array([[0.0, 1.0]]), name="bump")


def test_refinement_loop_adds_the_violating_points():
    # the thesis's loop (Section 4.2.1): a failed dense-grid check adds the worst points and solves again
    from gantry.errors import VerificationError

    par = SchedulingParameter("p", bounds=(0.0, 1.0), rate_bounds=(-0.1, 0.1))
    lpv = Gridded.sample(lambda th: _bump_plant(th["p"]), SchedulingGrid([par], {"p": [0.0, 1.0]}))
    dense = {"p": np.linspace(0.0, 1.0, 51)}
    opts = LPVSynthesisOptions(basis="constant", **PLAIN)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        with pytest.raises(VerificationError, match="Dense-grid verification"):
            hinf_lpv(lpv, options=opts, verify_grid=dense, on_failure="raise")
        res = hinf_lpv(lpv, options=opts, verify_grid=dense)
    assert res.refinement_rounds >= 1 and res.verification.passed
    added = set(np.round(res.design_points.ravel(), 6)) - {0.0, 1.0}
    assert added and all(0.05 < p < 0.95 for p in added)


def test_single_point_grid_reduces_to_lti():
    # one grid point, affine basis: the p-coordinate is 0 there, the problem is the LTI one
    from gantry.synthesis.lmi import hinf_lmi

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = hinf_lpv(toy_lpv(grid=(0.4,)), options=LPVSynthesisOptions(backoff=0.0))
        lti = hinf_lmi(toy_plant(0.4))
    assert res.gamma_opt == pytest.approx(lti.gamma_opt, rel=1e-4)


# ----------------------------------------------------------- the gamma search (bisection, bounds, special cases)
@pytest.mark.parametrize("x_H", [0.2, 0.4, 0.6])
def test_bisection_reaches_the_riccati_optimum_of_a_frozen_plant(x_H):
    # second algorithm: the Glover-Doyle Riccati synthesis (SLICOT SB10FD, bisection to 1e-4) on the frozen
    # GS2 plant made regular by z2 = 1e-6 u_K, in the design coordinates; the LPV engine's fixed-gamma
    # bisection on a one-point grid (constant basis, no rates) must land within 2 % of it, both ways: on this
    # nearly singular plant SB10FD's admissibility test is itself good to about 1 % (measured at x_H = 0.2:
    # an LMI controller with a verified closed-loop norm of 3.790 where SB10FD stops at 3.832), and Clarabel
    # fails numerically on fixed-gamma problems within about 1 % of the optimum (each failure counts as "not
    # achieved"; measured 0.6-1.7 % above SB10FD at x_H = 0.4, 0.6). The well-conditioned toy plant below is
    # held to 0.5 %. The margins that keep (4.15) valid between grid points are set small (one point).
    from gantry.analysis.norms import hinf_norm
    from gantry.designs.gs import design_scaling, gs_weights
    from gantry.designs.gs.plants import _blocks, _build
    from gantry.params import PROTOTYPE
    from gantry.synthesis.options import SynthesisOptions
    from gantry.synthesis.riccati import hinf_riccati
    from gantry.systems.lft import closed_loop_matrices

    w = gs_weights("GS2", W_z2=1e-6)
    b = _blocks(w, PROTOTYPE, 1, "ideal")
    sc = design_scaling(w)
    par = SchedulingParameter("x_H", bounds=(0.18, 0.65), rate_bounds=(0.0, 0.0))
    lpv = Gridded.sample(lambda th: _build(b, th["x_H"]), SchedulingGrid([par], {"x_H": [x_H]}))
    opts = LPVSynthesisOptions(basis="constant", frequency_scale=1.0, state_scaling=False, bisection_rtol=0.002,
                               backoff_margin=1e-7, coupling_margin=1e-6)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = hinf_lpv(lpv, options=opts, coordinates=sc)
        ric = hinf_riccati(sc.apply(_build(b, x_H)), options=SynthesisOptions(scale=False), rtol=1e-4)
    assert res.gamma == pytest.approx(ric.gamma_opt, rel=0.02)
    # the controller achieves its certificate (independent Hamiltonian norm)
    K = res.controller(x_H, 0.0)
    assert hinf_norm(closed_loop_matrices(_build(b, x_H), (K.A, K.B, K.C, K.D)))[0] <= res.gamma * (1 + 1e-6)
    lo, hi = res.bracket
    assert lo <= hi == res.gamma
    # the min-gamma solve alone is no certificate of the optimum: the bisection is never worse than it
    assert res.gamma <= res.gamma_opt * (1 + res.options.backoff) * (1 + 1e-9)


def test_bisection_reaches_the_riccati_optimum_of_a_regular_toy_plant():
    # a well-conditioned regular plant: the bisection lands within its tolerance (0.5 %) above SB10FD
    from gantry.synthesis.riccati import hinf_riccati

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = hinf_lpv(toy_lpv(dependent=False, grid=(0.5,)),
                       options=LPVSynthesisOptions(bisection_rtol=0.005, backoff_margin=1e-8, coupling_margin=1e-8,
                                                   **PLAIN))
        ric = hinf_riccati(toy_plant(0.5, dependent=False), rtol=1e-6)
    assert ric.gamma_opt * (1 - 1e-4) <= res.gamma <= ric.gamma_opt * 1.005


def test_certified_gamma_is_never_below_the_frozen_optimum():
    # soundness: (4.15) at theta_dot = 0 is the bounded-real LMI of each frozen plant, so a certified LPV
    # gamma below the largest frozen Riccati optimum would be a bug (second algorithm: SB10FD per point)
    from gantry.synthesis.riccati import hinf_riccati

    grid = (0.0, 0.25, 0.5, 0.75, 1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        frozen = [hinf_riccati(toy_plant(p), rtol=1e-5).gamma_opt for p in grid]
        res = hinf_lpv(toy_lpv(grid=grid), options=LPVSynthesisOptions(**PLAIN), lower_bound=max(frozen),
                       verify_grid={"p": np.linspace(0.0, 1.0, 101)})
    assert res.gamma >= max(frozen) * (1 - 1e-4)
    assert res.bracket[0] >= max(frozen) * (1 - 1e-12)   # the bound is the lower end of the bracket
    assert res.record()["gamma_search"]["lower_bound"] == pytest.approx(max(frozen))


def test_parameter_dependent_result_is_not_worse_than_its_special_cases():
    # X(theta), Y(theta) contains constant X and constant Y: on the same grid its certified gamma may not
    # exceed theirs (beyond the bisection tolerance); the special cases are run to completion here
    grid = (0.0, 0.25, 0.5, 0.75, 1.0)
    dense = {"p": np.linspace(0.0, 1.0, 101)}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        pd = hinf_lpv(toy_lpv(grid=grid, rate=2.0), options=LPVSynthesisOptions(**PLAIN), verify_grid=dense)
        cy = hinf_lpv(toy_lpv(grid=grid, rate=2.0), options=LPVSynthesisOptions(y_constant=True, **PLAIN),
                      verify_grid=dense)
        cx = hinf_lpv(toy_lpv(grid=grid, rate=2.0), options=LPVSynthesisOptions(x_constant=True, **PLAIN),
                      verify_grid=dense)
    tol = 1 + pd.options.bisection_rtol
    assert pd.gamma <= cy.gamma * tol and pd.gamma <= cx.gamma * tol
    rec = pd.record()["gamma_search"]
    assert set(rec["certified"]) >= {"X(theta), Y(theta)", "Y constant", "X constant"}


def test_acceptance_test_rejects_candidates():
    # a caller's acceptance test (design_gs: the 10 kHz loop) turns a certified gamma into "not achieved"
    calls = []

    def accept(cand):
        calls.append(cand.gamma)
        return "too small" if cand.gamma < 2.0 else None

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = hinf_lpv(toy_lpv(grid=(0.0, 0.5, 1.0)), options=LPVSynthesisOptions(**PLAIN), accept=accept)
    assert calls and res.gamma >= 2.0
    assert any(s["outcome"].startswith("rejected") for s in res.record()["gamma_search"]["steps"])


def test_eliminated_and_basis_ahat_agree_on_a_constant_plant():
    # the projection-lemma elimination of A_hat is exact: on an LTI plant (constant basis) both
    # formulations bisect to the same gamma (within the bisection tolerance)
    opts = dict(PLAIN, bisection_rtol=0.005)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        e = hinf_lpv(toy_lpv(dependent=False, grid=(0.5,)), options=LPVSynthesisOptions(ahat="eliminated", **opts))
        b = hinf_lpv(toy_lpv(dependent=False, grid=(0.5,)), options=LPVSynthesisOptions(ahat="basis", **opts))
    assert e.gamma == pytest.approx(b.gamma, rel=0.012)
    assert e.solution.ahat_eliminated and not b.solution.ahat_eliminated


def _skewed_toy_lpv(s: float) -> Gridded:
    """The toy plant in the state coordinates x = diag(1, s) x' (the same system, badly scaled for s << 1)."""
    T = np.diag([1.0, s])
    Ti = np.linalg.inv(T)

    def plant(th) -> GeneralizedPlant:
        P = toy_plant(th["p"])
        return GeneralizedPlant.from_matrices(A=Ti @ P.A @ T, B1=Ti @ P.B1, B2=Ti @ P.B2, C1=P.C1 @ T, C2=P.C2 @ T,
                                              D11=P.D11, D12=P.D12, D21=P.D21, D22=P.D22, name="skewed toy")

    par = SchedulingParameter("p", bounds=(0.0, 1.0), rate_bounds=(-0.5, 0.5))
    return Gridded.sample(plant, SchedulingGrid([par], {"p": [0.0, 0.5, 1.0]}))


def test_rebalancing_recovers_the_gamma_of_a_badly_scaled_plant():
    # gamma does not depend on the state coordinates; the fixed LMI margins and the variable bound do. In the
    # coordinates x = diag(1, 1e-3) x' the plain search certifies only a much larger gamma; rebalanced from
    # its first min-gamma solution (f = (Y_ii / X_ii)^(1/4)) it reaches the well-scaled plant's gamma, with a
    # state scaling that undoes the skew (2^10 ~ 1e3)
    # (with CVXOPT the plain search finds the margin-ed fixed-gamma problems infeasible up to gamma 851: the
    # margins 1e-4 I and 1e-3 I are not invariant under the skew)
    opts = dict(PLAIN, bisection_rtol=0.005)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = hinf_lpv(_skewed_toy_lpv(1.0), options=LPVSynthesisOptions(**opts))
        try:
            plain = hinf_lpv(_skewed_toy_lpv(1e-3), options=LPVSynthesisOptions(**opts)).gamma
        except (VerificationError, InfeasibleError):
            plain = float("inf")
        reb = hinf_lpv(_skewed_toy_lpv(1e-3), options=LPVSynthesisOptions(rebalance_iter=2, **opts))
    assert reb.gamma == pytest.approx(ref.gamma, rel=0.01)
    assert plain > 2.0 * ref.gamma
    assert np.log2(reb.solution.t).tolist() == pytest.approx([0.0, np.round(np.log2(1e3))], abs=1.0)
    assert reb.record()["solver_state_scaling"] == reb.solution.t.tolist()   # the record says which coordinates


def test_cubic_basis_has_four_terms_per_parameter():
    from gantry.synthesis.lpv.search import _base_basis

    b = _base_basis(LPVSynthesisOptions(basis="cubic", **PLAIN), toy_lpv(grid=(0.0, 0.25, 0.5, 0.75, 1.0)))
    assert len(b) == 4


def test_clarabel_and_cvxopt_certify_the_same_gamma_on_a_regular_toy_plant():
    # the two conic solvers of the engine on a small, well-scaled problem (second algorithm for the solver);
    # with the default "bound" objective each solves it itself (CVXOPT in two stages, Clarabel directly)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        res = {s: hinf_lpv(_skewed_toy_lpv(1.0), options=LPVSynthesisOptions(solver=s, **PLAIN))
               for s in ("CVXOPT", "CLARABEL")}
    assert res["CLARABEL"].gamma == pytest.approx(res["CVXOPT"].gamma, rel=0.01)
    assert {s.solver for s in res["CLARABEL"].solves if s.solver} == {"CLARABEL"}
    assert not any("bound objective" in s.detail for s in res["CLARABEL"].solves)
