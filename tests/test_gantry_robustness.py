"""Robust-stability margins of the gantry loop: mu beside the exact real-parameter answer."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from gantry.errors import ConfigError, ParameterError
from gantry.params import PROTOTYPE
from gantry.blocks.loop import LoopParameters, evaluation_loop
from gantry.robustness.gantry_uncertainty import (
    affine_lft, closed_loop_matrix, eigen_sweep_margin, gantry_robustness, head_position_margin,
    parameter_margin, quantity_of_uncertainty, real_mu_rank_one, simulate_margin,
    closed_loop_function,
)
from gantry.systems.freqresp import freqresp

W_TEST = np.logspace(0, 4.5, 120)


@pytest.fixture(scope="module")
def K_lti():
    from gantry.designs.lti import design_lti

    return design_lti().final_controller


@pytest.fixture(scope="module")
def k_margin(K_lti):
    return parameter_margin(K_lti, "k", omega=W_TEST)


def test_affine_lft_reproduces_the_perturbed_loop(K_lti):
    # the LFT A0 + delta B C equals the loop rebuilt with k0 (1 + delta) (exact, (2.59))
    lp = LoopParameters()
    lft = affine_lft("k", closed_loop_function("k", lp, PROTOTYPE, K_lti), lp.k, lp.k)
    assert lft.rank == 1
    for d in (-0.4, 0.3, 1.7):
        A = closed_loop_matrix(evaluation_loop(replace(lp, k=lp.k * (1 + d))), K_lti)
        assert np.allclose(lft.A(d), A, rtol=1e-9, atol=1e-6)


def test_k_margin_exact_equals_real_mu_and_mu_is_conservative(k_margin):
    # two exact methods agree: eigenvalue sweep and the Nyquist crossing of M(jw) (real mu, rank one);
    # complex mu can only be more conservative (its margin is smaller)
    m = k_margin
    assert m.real_mu_margin == pytest.approx(m.exact_margin, rel=2e-3)
    assert m.mu_margin <= m.exact_margin * (1 + 1e-6)
    assert m.conservatism >= 1.0
    assert np.isfinite(m.exact_margin)


def test_k_margin_confirmed_by_simulation(K_lti, k_margin):
    # closed-loop linear simulation 5 % inside the exact margin decays, 5 % outside grows
    m = k_margin
    side = -1.0 if m.exact_minus <= m.exact_plus else 1.0
    s = simulate_margin(K_lti, m.exact_margin, side=side, factor=0.05)
    assert s.growth_inside < 0.1
    assert s.growth_outside > 10.0


def test_eigen_sweep_margin_analytic():
    # analytic: A = diag(-1, -2) + d*E11*3 is unstable for d >= 1/3
    A0 = np.diag([-1.0, -2.0])
    E = np.zeros((2, 2))
    E[0, 0] = 3.0
    assert eigen_sweep_margin(lambda d: A0 + d * E, delta_max=5.0) == pytest.approx(1 / 3, rel=1e-5)
    assert eigen_sweep_margin(lambda d: A0 - d * E, delta_max=5.0) == np.inf


def test_real_mu_rank_one_analytic():
    # M(s) = 2/(s+1)^2 crosses the real axis at w = 1 with M = -1 and at w = 0 with M = 2
    import control

    M = control.ss(control.tf([2.0], [1.0, 2.0, 1.0]))
    pk, wpk = real_mu_rank_one(M, np.logspace(-2, 2, 200))
    assert pk == pytest.approx(2.0, rel=1e-6) and wpk == 0.0


def test_quantity_of_uncertainty_consistent(K_lti, k_margin):
    # without friction uncertainty the bisection (Sec. 2.4.1) returns 1/mu_peak of the k block alone
    q = quantity_of_uncertainty(K_lti, fv_variation=0.0, omega=W_TEST, tol=0.002)
    assert q.mu_variation == pytest.approx(k_margin.mu_margin, rel=0.01)
    assert q.exact_variation == pytest.approx(k_margin.exact_margin, rel=1e-3)
    assert q.mu_variation <= q.exact_variation


def test_head_position_cover_and_direct_check(K_lti):
    # the unstructured cover (2.63) is a valid but conservative test; the direct family check is exact
    h = head_position_margin(lambda x: K_lti, omega=W_TEST, n_x=5)
    assert h.family_stable
    lo, hi = h.extra["stable_interval"]
    assert lo <= 0.2 and hi >= 0.6
    assert h.mu_peak > 0


def test_gantry_robustness_report_runs_for_lti(K_lti):
    rep = gantry_robustness({"LTI": K_lti}, x_H_grid=(0.5,), parameters=("k",), omega=W_TEST[::2],
                            dynamic=False, quantity=False)
    r = rep[0]
    assert r.worst["k"].exact_margin > 0
    assert any(line.strip().startswith("k: robustly stable within") for line in r.summary_lines())
    rec = r.to_record()
    assert rec["controller"] == "LTI"
    rows = r.table_rows()
    assert rows[0]["uncertainty"].startswith("k") and rows[0]["conservatism"] >= 1.0


def test_bad_inputs(K_lti):
    with pytest.raises(ParameterError, match="x_H"):
        LoopParameters(x_H=2.0)
    with pytest.raises(ConfigError, match="name"):
        parameter_margin(K_lti, "zeta")


def test_scheduled_controller_callable_and_tuple_inputs(K_lti):
    # a "gain-scheduled" controller given as x_H -> (A, B, C, D) tuple (as GSDesign.continuous_controller)
    # frozen at each x_H must give the same margins as the LTI controller it wraps
    abcd = tuple(np.asarray(M) for M in (K_lti.A, K_lti.B, K_lti.C, K_lti.D))
    rep = gantry_robustness({"wrapped": lambda x: abcd, "LTI": K_lti}, x_H_grid=(0.3,), parameters=("k",),
                            omega=W_TEST[::2], dynamic=False, quantity=False)
    a, b = rep[0].worst["k"], rep[1].worst["k"]
    assert a.exact_margin == pytest.approx(b.exact_margin, rel=1e-9)
    assert a.mu_peak == pytest.approx(b.mu_peak, rel=1e-6)


def test_controller_without_error_input_raises():
    from gantry.robustness.gantry_uncertainty import as_controller, error_controller

    with pytest.raises(ConfigError, match="no error input"):
        error_controller(as_controller((np.zeros((1, 1)), np.ones((1, 1)), np.ones((1, 1)), np.zeros((1, 1))),
                                       input_names=("r",)))


@pytest.mark.slow
def test_project_simulator_cross_check(K_lti):
    # independent code: the project simulator (sampled controller and inner loop, T = 1e-4 s). It redesigns
    # the compensator (3.5) for the actual k, so compare with exact_k_margin(compensator_tracks_k=True):
    # a stiffer belt destabilizes there. The sampled loop is stable 5 % inside the continuous-time margin and
    # unstable 25 % outside it (the ZOH shifts the boundary by ~+19 % at the ~4 krad/s crossing, docs/robustness.md).
    from gantry.designs.lti import design_lti
    from gantry.robustness.gantry_uncertainty import exact_k_margin, simulate_margin_project
    from gantry.simulation.controller import DiscreteLTI

    lo, hi = exact_k_margin(K_lti, lp=LoopParameters(compensator_tracks_k=True, F_v=0.0))
    assert lo == np.inf and 10 < hi < 30
    ctrl = DiscreteLTI.from_object(design_lti().zoh)
    inside = simulate_margin_project(ctrl, hi, side=1.0, factor=0.05)
    outside = simulate_margin_project(ctrl, hi, side=1.0, factor=0.25)
    assert inside.growth_inside < 1e-3
    assert outside.growth_outside > 1.0


def test_stored_gs_controller_frozen_interpolation():
    # (4.28) at theta_dot = 0 with a symmetric rate pair: mean of the two rate vertices, linear in theta
    from gantry.robustness.gantry_uncertainty import stored_controller

    class Stored:
        kind = "GS"
        record = {"inputs": ["r", "e_J"]}
        arrays = {"theta_grid": np.array([0.2, 0.4, 0.6]), "rate_pair": np.array([-3.5, 3.5])}

        def matrices(self, method):
            assert method == "cont"
            D = np.zeros((3, 2, 1, 2))
            for i in range(3):
                for j in range(2):
                    D[i, j, 0, 1] = 10 * i + j
            return np.zeros((3, 2, 1, 1)), np.zeros((3, 2, 1, 2)), np.zeros((3, 2, 1, 1)), D

    K = stored_controller(Stored())
    assert K(0.3).D[0, 1] == pytest.approx(5.5)   # between 0.5 (theta=0.2) and 10.5 (theta=0.4)
    assert K(0.6).D[0, 1] == pytest.approx(20.5)
    assert list(K(0.5).input_labels) == ["r", "e_J"]


def test_cover_interconnections_match_frequency_domain_formulas(K_lti):
    # analytic: additive M = -K S W, input-multiplicative M = -T W, S = 1/(1 + K_e G), T = K_e G S (SISO e_J)
    import control

    from gantry.robustness.gantry_uncertainty.dynamic_margins import _additive_M, _multiplicative_M
    from gantry.robustness.gantry_uncertainty.loop import error_controller

    G = evaluation_loop()
    W = control.ss(control.tf([1.0, 10.0], [1.0, 100.0]))
    w = np.array([3.0, 80.0, 700.0])
    Ke, outs = error_controller(K_lti)
    g = freqresp(G, w)[:, 0, 0]
    k = freqresp(Ke, w)[:, 0, 0]
    ww = freqresp(W, w)[:, 0, 0]
    S = 1 / (1 + k * g)
    assert np.allclose(freqresp(_additive_M(G, K_lti, W), w)[:, 0, 0], -k * S * ww, rtol=1e-4)
    assert np.allclose(freqresp(_multiplicative_M(G, K_lti, W), w)[:, 0, 0], -k * g * S * ww, rtol=1e-4)
