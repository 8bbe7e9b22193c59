"""Tests of the LPV engine: gantry.synthesis.lpv_plant and gantry.synthesis.lpv (Theorem 4.3, (4.15)-(4.21)).

A small parameter-dependent plant (2 states, regular: D12, D21 of full rank)
where the answers can be checked independently: the Riccati H-inf synthesis
of python-control/SLICOT (second algorithm), the Hamiltonian H-inf norm of
gantry.analysis.norms, and the bounded real lemma (4.5) with a rate term.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from gantry.errors import DimensionError, ParameterError
from gantry.synthesis.lpv import FACTORIZATIONS, LPVSynthesisOptions, hinf_lpv, verify_lpv
from gantry.synthesis.lpv_plant import GriddedLPVPlant, SchedulingParameter
from gantry.synthesis.plant import GeneralizedPlant


def toy_plant(p: float, *, dependent: bool = True) -> GeneralizedPlant:
    a = p if dependent else 0.5
    A = np.array([[0.0, 1.0], [-1.0 - a, -0.4 + 0.2 * a]])
    return GeneralizedPlant(A=A, B1=np.array([[0.0, 0.0], [1.0 + 0.3 * a, 0.0]]), B2=np.array([[0.0], [1.0]]),
                            C1=np.array([[1.0, 0.0], [0.0, 0.0]]), C2=np.array([[1.0, 0.0]]),
                            D12=np.array([[0.0], [1.0]]), D21=np.array([[0.0, 1.0]]), name="toy")


def toy_lpv(*, dependent: bool = True, grid=(0.0, 0.5, 1.0), rate=0.5) -> GriddedLPVPlant:
    par = SchedulingParameter("p", bounds=(0.0, 1.0), rate_bounds=(-rate, rate))
    return GriddedLPVPlant.from_function(lambda th: toy_plant(th["p"], dependent=dependent), [par], {"p": list(grid)})


PLAIN = dict(frequency_scale=1.0, state_scaling=False)  # scaled = original coordinates


@pytest.fixture(scope="module")
def toy_result():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return hinf_lpv(toy_lpv(grid=(0.0, 0.25, 0.5, 0.75, 1.0)), options=LPVSynthesisOptions(**PLAIN),
                        verify_grid={"p": np.linspace(0.0, 1.0, 101)})


def _closed_loop(P: GeneralizedPlant, K):
    from gantry.synthesis.verify import closed_loop_matrices

    return closed_loop_matrices(P, (K.A, K.B, K.C, K.D))


# ----------------------------------------------------------------- plant type
def test_gridded_plant_is_addressed_by_name():
    lpv = toy_lpv()
    assert lpv.names == ("p",) and lpv.size == 3 and lpv.shape == (3,)
    np.testing.assert_array_equal(lpv.at(p=0.5).A, toy_plant(0.5).A)
    np.testing.assert_array_equal(lpv.evaluate(p=0.3).A, toy_plant(0.3).A)
    np.testing.assert_array_equal(lpv.rate_vertices, [[-0.5], [0.5]])
    assert lpv.stacked().A.shape == (3, 2, 2)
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
        GriddedLPVPlant.from_function(lambda th: toy_plant(th["p"]), [par], {"p": [0.5, 0.2]})
    with pytest.raises(ParameterError, match="must lie in"):
        GriddedLPVPlant.from_function(lambda th: toy_plant(th["p"]), [par], {"p": [0.5, 1.2]})
    P3 = GeneralizedPlant(A=np.eye(3), B1=np.zeros((3, 2)), B2=np.ones((3, 1)), C1=np.zeros((2, 3)),
                          C2=np.ones((1, 3)))
    with pytest.raises(DimensionError, match="dimensions"):
        GriddedLPVPlant(parameters=(par,), grid={"p": [0.0, 1.0]}, plants=(toy_plant(0.0), P3))


def test_options_validation():
    with pytest.raises(ParameterError, match="basis"):
        LPVSynthesisOptions(basis="cubic")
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
    K = res.controller(0.5, 0.0)
    norm, _ = hinf_norm(_closed_loop(toy_plant(0.5, dependent=False), K))
    assert norm == pytest.approx(res.gamma_opt, rel=1e-3)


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
    from dataclasses import replace

    P22 = replace(P, D22=np.array([[0.1]]))
    lpv = GriddedLPVPlant(parameters=(par,), grid={"p": [0.2]}, plants=(P22,))
    with pytest.raises(DimensionError, match="D22"):
        hinf_lpv(lpv)


def test_record_reports_status_and_residuals(toy_result):
    rec = toy_result.record()
    assert rec["verified"] is True and rec["dense_max_eig"] < 0
    assert all(s["status"] in ("optimal", "optimal_inaccurate", "solver_error", "infeasible") for s in rec["solves"])
    assert rec["solves"][0]["stage"].startswith("min-gamma")


def _bump_plant(p: float) -> GeneralizedPlant:
    """Equal plants at p = 0 and p = 1, a lightly damped one in between: a 2-point design grid misses it."""
    b = np.sin(np.pi * p)
    A = np.array([[0.0, 1.0], [-1.0 - 3.0 * b, -0.4 + 0.38 * b]])
    return GeneralizedPlant(A=A, B1=np.array([[0.0, 0.0], [1.0, 0.0]]), B2=np.array([[0.0], [1.0]]),
                            C1=np.array([[1.0, 0.0], [0.0, 0.0]]), C2=np.array([[1.0, 0.0]]),
                            D12=np.array([[0.0], [0.1]]), D21=np.array([[0.0, 1.0]]), name="bump")


def test_refinement_loop_adds_the_violating_points():
    # the thesis's loop (Section 4.2.1): a failed dense-grid check adds the worst points and solves again
    from gantry.errors import VerificationError

    par = SchedulingParameter("p", bounds=(0.0, 1.0), rate_bounds=(-0.1, 0.1))
    lpv = GriddedLPVPlant.from_function(lambda th: _bump_plant(th["p"]), [par], {"p": [0.0, 1.0]})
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
