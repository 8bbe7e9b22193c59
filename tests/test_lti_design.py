"""Tests of the LTI H-inf design (Section 4.1.2): Figure 4.1 builder, design, analyses."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from gantry.designs.figure_4_1 import (READINGS, REPRODUCING_READING, THESIS_READING, LTIReading, design_beam,
                                       lti_generalized_plant)
from gantry.designs.lti import THESIS_GAMMA_OPTIONS, design_lti
from gantry.blocks.loop import loop_model
from gantry.designs.lti_analysis import robust_stability, sensitivity, singular_value_spread
from gantry.systems.freqresp import freqresp
from gantry.blocks.weights import G_I
from gantry.errors import ParameterError

# Riccati optimum (Glover-Doyle, slycot sb10fd bisection in a separate scratch script with
# Table 2.2's printed mode coefficients, not gantry's modes) of the literal reading:
RICCATI_REF = {1e-6: 2.7601, 1e-8: 2.5433, 1e-10: 2.4986}
# documented band of the LMI gamma_opt at variable_bound = 1e2 (design coordinates), docs/lti_design.md
LMI_BAND = (2.85, 3.10)


@pytest.fixture(scope="module")
def design():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return design_lti()


def test_design_verified(design):
    # independent check: Hamiltonian-bisection norm of the SI closed loop vs the LMI gamma
    assert design.verification.closed_loop_stable
    assert design.verified_norm <= 1.02 * design.gamma
    assert design.result.verified_norm <= 1.02 * design.gamma
    assert np.all(design.verification.closed_loop_poles.real < 0)


def test_gamma_beside_thesis(design, thesis):
    # reported beside the thesis's 1.67; asserted against our reading's band, and against
    # the Riccati optimum (a bounded LMI cannot beat the unconstrained optimum)
    g_thesis = thesis["designs"]["LTI"]["gamma"]
    assert LMI_BAND[0] <= design.gamma_opt <= LMI_BAND[1]
    assert design.gamma_opt >= RICCATI_REF[1e-10] * (1 - 2e-3)
    rec = design.record()
    assert rec["thesis_gamma"] == g_thesis and rec["gamma"] == design.gamma
    assert design.reading == THESIS_READING and rec["reading"]["q_flex"] == "q1"


def test_reproducing_reading_gives_thesis_gamma(thesis):
    # thesis Section 4.1.2: gamma = 1.67 after LMI optimization; reproduced by q_flex = c_{1,4} q_1
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = design_lti(reading=REPRODUCING_READING, options=THESIS_GAMMA_OPTIONS)
    g_thesis = thesis["designs"]["LTI"]["gamma"]
    assert abs(d.gamma_opt / g_thesis - 1) < 0.02
    assert d.verified_norm <= 1.02 * d.gamma
    # documented finding (docs/lti_design.md): this controller destabilizes the 2nd bending mode of the
    # N = 5 beam without friction, and is stable once the joint is damped as by the friction model
    assert robust_stability(d).worst_damping < 0
    assert robust_stability(d, joint_damping=1e4).all_stable


@pytest.mark.parametrize("W_z2", [1e-6, 1e-8, 1e-10])
def test_riccati_matches_reference(W_z2):
    # second algorithm: independent scratch Riccati bisection (Table 2.2 coefficients)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        d = design_lti(method="riccati", W_z2=W_z2)
    assert abs(d.gamma_opt / RICCATI_REF[W_z2] - 1) < 2e-3
    assert d.verified_norm <= 1.02 * d.gamma


def test_controller_order(design, thesis):
    # Section 4.1.2: order 10 after multiplying the error channel by G_I
    assert design.controller.nstates == design.plant.n == 9
    assert design.controller_order == thesis["designs"]["LTI"]["controller_order"]
    assert list(design.final_controller.input_labels) == ["r", "e_J"]


def test_final_controller_is_K_times_G_I(design):
    # analytic: K_final(s) = K(s) diag(1, G_I(s))
    w = np.array([0.5, 30.0, 700.0, 5e3])
    Kf = freqresp(design.final_controller, w)
    K = freqresp(design.controller, w)
    g = np.asarray(G_I(c_I=1000.0)(1j * w)).reshape(-1)
    np.testing.assert_allclose(Kf[:, 0, 0], K[:, 0, 0], rtol=1e-6)
    np.testing.assert_allclose(Kf[:, 0, 1], K[:, 0, 1] * g, rtol=1e-6)


def test_discretizations_agree_at_low_frequency(design):
    # ZOH (3.14) and Tustin vs the continuous controller: |Kd(e^{jwT}) - K(jw)| small for wT << 1
    T = design.zoh.T
    w = np.array([1.0, 10.0, 100.0])
    Kc = freqresp(design.final_controller, w)[:, 0, :]
    for Kd in (design.zoh, design.tustin):
        z = np.exp(1j * w * T)
        A, B, C, D = Kd.A, Kd.B, Kd.C, Kd.D
        Kz = np.array([C @ np.linalg.solve(zk * np.eye(Kd.n) - A, B) + D for zk in z])[:, 0, :]
        np.testing.assert_allclose(np.abs(Kz), np.abs(Kc), rtol=2e-2)


def test_initial_state(design):
    # Section 4.1.2: u_K(t0) = 0 and xi_1 = xi_0 for y0 = [r(t0), 0]
    for Kd in (design.zoh, design.tustin):
        rec = Kd.initial_state_record(np.array([0.25, 0.0]))
        assert rec.rank == Kd.n
        assert abs(rec.u0[0]) < 1e-6
        assert rec.step_residual <= 1e-9 * max(1.0, float(np.linalg.norm(rec.xi0)))
        U = Kd.run(np.tile([0.25, 0.0], (200, 1)), rec.xi0)
        assert np.max(np.abs(U)) < 1e-5


def test_robust_stability_over_x_H(design):
    # Section 4.1.2: stable for every frozen x_H in 0.2:0.01:0.6 with the 12th-order beam
    rec = robust_stability(design, N=5, actuator="compensated")
    assert rec.x_H.size == 41
    assert rec.all_stable
    assert rec.worst_damping > 0
    assert np.all(rec.sampled_spectral_radius < 1)


def test_sensitivity_respects_hinf_bound(design):
    # analytic: z1 <- r is S_d^{-1} (1 - T_ry), so |E_ry / S_d| <= ||T_zw||_inf at every frequency
    r = sensitivity(design, omega=np.logspace(-1, 5, 300))
    assert np.max(np.abs(r.E_ry / r.S_d)) <= design.verified_norm * (1 + 1e-6)
    np.testing.assert_allclose(r.S + r.T, 1.0, atol=1e-9)
    assert abs(r.S[0]) < 1e-3 and abs(abs(r.T[0]) - 1) < 1e-3


def test_design_checks_pass_and_the_norm_agrees_with_slicot(design):
    # the Check records of the LTI result; the verified norm against a second algorithm (SLICOT AB13DD via
    # python-control's linfnorm; gantry's own is a Hamiltonian bisection), relative 1e-3
    import control

    from gantry.systems.lft import closed_loop_matrices

    by = {c.name: c for c in design.checks}
    assert list(by) == ["closed_loop_stable", "hinf_norm"] and all(c.passed for c in design.checks)
    assert by["closed_loop_stable"].value < 0 and by["hinf_norm"].value == design.verified_norm
    assert by["hinf_norm"].limit == pytest.approx(1.02 * design.gamma)
    ref = float(control.linfnorm(control.ss(*closed_loop_matrices(design.plant, design.controller)))[0])
    assert by["hinf_norm"].value == pytest.approx(ref, rel=1e-3)


def test_plot_sensitivity(design, tmp_path):
    from gantry.reports.figure_hooks import plot_sensitivity

    p = plot_sensitivity(design, tmp_path / "fig_4_2.png")
    assert p.exists() and p.stat().st_size > 1000


def test_plant_structure(thesis):
    # (4.10)-(4.11): D21 = [[1, 0, 0], [1, 0, -W_d2]], z1 <- r feedthrough W_z1(inf) G_I(inf) = 1
    p = thesis["designs"]["LTI"]
    P = lti_generalized_plant()
    assert P.n == 9 and P.w_names == ("r", "d1", "d2") and P.y_names == ("r", "eps")
    np.testing.assert_allclose(P.D21, [[1, 0, 0], [1, 0, -p["W_d2"]]], atol=1e-14)
    np.testing.assert_allclose(P.D11[0], [1, 0, -p["W_d2"]], atol=1e-14)
    np.testing.assert_allclose(P.D12.ravel(), [0, p["W_z2"], 0], atol=1e-20)


def test_plant_eps_channel_is_block_product():
    # second computation: eps <- u_K of the plant = -G_I * actuator * beam (blocks evaluated separately)
    P = lti_generalized_plant()
    w = np.array([3.0, 300.0, 3000.0])
    sysP = (P.A, P.B2, P.C2[[1]], P.D22[[1]])
    got = freqresp(sysP, w)[:, 0, 0]
    G = freqresp(loop_model(x_H=0.5, N=1), w)[:, 0, 0]
    ref = -np.asarray(G_I(c_I=1000.0)(1j * w)).reshape(-1) * G
    np.testing.assert_allclose(got, ref, rtol=1e-8)


@pytest.mark.parametrize("name", sorted(READINGS))
def test_readings_build(name):
    P = lti_generalized_plant(reading=READINGS[name])
    assert P.n == 9 and P.nz == (4 if READINGS[name].q_flex == "q1_dq1" else 3)


def test_coupled_basis_same_physics():
    # a change of state basis must not change the joint output: y_J <- F_0 identical
    w = np.array([10.0, 500.0, 2000.0])
    a = freqresp(design_beam(), w)[:, 0, 0]
    b = freqresp(design_beam(reading=LTIReading(basis="coupled_modal")), w)[:, 0, 0]
    np.testing.assert_allclose(a, b, rtol=1e-9)


def test_spread_minimizer_near_thesis_choice():
    # Section 4.1.2: the spread is "minimal for chi ~ 0.5"; our relative measure's minimizer
    rec = singular_value_spread(chi=np.round(np.arange(0.2, 0.61, 0.04), 10))
    assert 0.44 <= rec.argmin_chi_relative <= 0.56


@pytest.mark.parametrize("kw, match", [
    (dict(method="newton"), "method"),
    (dict(reading="literal"), "reading"),
    (dict(T=0.0), "'T'"),
    (dict(W_z3=-1.0), "W_z3"),
])
def test_bad_input(kw, match):
    with pytest.raises(ParameterError, match=match):
        design_lti(**kw)


def test_bad_reading():
    with pytest.raises(ParameterError, match="q_flex"):
        LTIReading(q_flex="tip")


def test_gamma_table_row_matches_design(design):
    # the table function reruns the same designs: its literal entry equals the fixture's gamma_opt
    from gantry.designs.lti_analysis import gamma_table

    rows = gamma_table({"literal": THESIS_READING}, riccati_W_z2=(1e-6,), lmi_bounds=(1e2,), robust=False)
    assert len(rows) == 1 and rows[0]["q_flex"] == "q1"
    assert abs(rows[0]["lmi_bound=100"] - design.gamma_opt) < 1e-6 * design.gamma_opt
    assert abs(rows[0]["riccati_W_z2=1e-06"] / RICCATI_REF[1e-6] - 1) < 2e-3


def test_joint_damping_validation(design):
    with pytest.raises(ParameterError, match="joint_damping"):
        robust_stability(design, joint_damping=-1.0)
