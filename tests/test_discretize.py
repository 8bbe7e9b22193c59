"""Tests of gantry.controllers.discretize (3.14) and gantry.controllers.lti."""

from __future__ import annotations

import control
import numpy as np
import pytest

from gantry.controllers.discretize import Discretization, discretize, discretize_matrices, tustin, zoh
from gantry.controllers.lti import DiscreteController, filter_input_channel, lti_controller
from gantry.blocks.weights import G_I
from gantry.errors import DimensionError, ParameterError


def _random_ss(seed: int = 3):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((5, 5)) - 3 * np.eye(5)
    return control.ss(A, rng.standard_normal((5, 2)), rng.standard_normal((3, 5)), rng.standard_normal((3, 2)),
                      inputs=["a", "b"], outputs=["x", "y", "z"], name="K")


def test_zoh_first_order_analytic():
    # analytic ZOH of a/(s + a): Abar = exp(-aT), Bbar = (1 - exp(-aT)) (b = a, c = 1)
    a, T = 50.0, 1e-3
    d = zoh(control.ss([[-a]], [[a]], [[1.0]], [[0.0]]), T)
    assert abs(d.A[0, 0] - np.exp(-a * T)) < 1e-15
    assert abs(d.B[0, 0] - (1 - np.exp(-a * T))) < 1e-15
    assert d.dt == T


def test_zoh_integrator_analytic():
    # analytic ZOH of a singular A (the integrator of G_I): Abar = 1, Bbar = T
    d = zoh(control.ss([[0.0]], [[1.0]], [[1.0]], [[0.0]]), 1e-4)
    assert d.A[0, 0] == 1.0 and abs(d.B[0, 0] - 1e-4) < 1e-20


@pytest.mark.parametrize("method", ["zoh", "tustin"])
def test_matches_control_c2d(method):
    # second algorithm: python-control c2d (scipy cont2discrete)
    s = _random_ss()
    a = discretize(s, 2e-3, method=method)
    b = control.c2d(s, 2e-3, method)
    for M, N in zip((a.A, a.B, a.C, a.D), (b.A, b.B, b.C, b.D), strict=True):
        np.testing.assert_allclose(M, N, atol=1e-12)
    assert a.input_labels == s.input_labels and a.output_labels == s.output_labels


def test_tustin_frequency_warping():
    # analytic: Tustin maps s = (2/T)(z - 1)/(z + 1), so Gd(e^{jwT}) = G(j (2/T) tan(wT/2))
    s, T = _random_ss(), 1e-3
    d = tustin(s, T)
    for w in (3.0, 300.0):
        z = np.exp(1j * w * T)
        np.testing.assert_allclose(np.asarray(d(z)), np.asarray(s(1j * 2 / T * np.tan(w * T / 2))), rtol=1e-9)


def test_bad_input():
    with pytest.raises(ParameterError, match="'T'"):
        zoh(_random_ss(), -1.0)
    with pytest.raises(ParameterError, match="continuous-time"):
        zoh(control.c2d(_random_ss(), 0.1), 0.1)
    with pytest.raises(ParameterError, match="method"):
        discretize(_random_ss(), 0.1, method="euler")
    with pytest.raises(DimensionError):
        zoh(np.eye(2), 0.1)


def test_filter_input_channel_matches_series():
    # second algorithm: python-control series/append of K and diag(1, G_I)
    K = _random_ss()
    Kf = filter_input_channel(K, G_I(c_I=1000.0), channel="b", new_name="e")
    assert Kf.input_labels == ["a", "e"] and Kf.nstates == K.nstates + 1
    ref = K * control.append(control.ss([], [], [], [[1.0]]), control.tf2ss(G_I(c_I=1000.0)))
    w = 1j * np.logspace(-1, 4, 20)
    np.testing.assert_allclose(np.asarray(Kf(w)), np.asarray(ref(w)), rtol=1e-9)


def test_discrete_controller_initial_state():
    # Section 4.1.2: u(t0) = 0 and xi_1 = xi_0 for y0 = [r0, 0]
    K = filter_input_channel(_random_ss(), G_I(c_I=1000.0), channel="b", new_name="e")
    K = control.ss(K.A, K.B, K.C[:1], K.D[:1], inputs=K.input_labels, outputs=["u"], states=K.state_labels)
    Kd = lti_controller(K, T=1e-4)
    rec = Kd.initial_state_record(np.array([0.3, 0.0]))
    assert rec.rank == Kd.n
    assert abs(rec.u0[0]) < 1e-9
    assert rec.step_residual < 1e-9 * max(1.0, np.linalg.norm(rec.xi0))
    # stepping it with constant input keeps the output at zero
    U = Kd.run(np.tile([0.3, 0.0], (50, 1)), rec.xi0)
    assert np.max(np.abs(U)) < 1e-8
    assert Kd.A.dtype == np.float64 and Kd.A.flags.c_contiguous


def test_discrete_controller_validation():
    with pytest.raises(DimensionError):
        DiscreteController(A=np.eye(2), B=np.ones((3, 1)), C=np.ones((1, 2)), D=np.zeros((1, 1)), T=1e-4,
                           input_names=("y",), output_names=("u",), name="bad")
    Kd = lti_controller(_random_ss(), T=1e-3)
    with pytest.raises(DimensionError, match="y0"):
        Kd.initial_state(np.zeros(5))
    with pytest.raises(ParameterError):
        lti_controller("not a controller")


# --------------------------------------------------------------------------- the sampling study's discretizations
#: The sampling times of the sampling study (experiments/sampling.yaml, issue 16).
STUDY_T = (1e-4, 2e-4, 5e-4, 1e-3, 2e-3)


def _controller_like(seed: int = 7):
    """A continuous controller with poles from 1 to 1e4 rad/s and an integrator, as the thesis's (order 10)."""
    rng = np.random.default_rng(seed)
    poles = -np.concatenate([[0.0], np.logspace(0, 4, 9)])
    V = rng.standard_normal((10, 10))
    A = V @ np.diag(poles) @ np.linalg.inv(V)
    return A, 1e3 * rng.standard_normal((10, 2)), rng.standard_normal((1, 10)), rng.standard_normal((1, 2))


def _close(ours, ref, tol=1e-10):
    for M, N in zip(ours, ref, strict=True):
        M, N = np.asarray(M), np.asarray(N)
        assert np.max(np.abs(M - N)) <= tol * max(1.0, float(np.max(np.abs(N))))


@pytest.mark.parametrize("T", STUDY_T)
@pytest.mark.parametrize("method, prewarp", [("zoh", None), ("tustin", None), ("tustin", 563.87)])
def test_discretize_matrices_match_control_sample_system(T, method, prewarp):
    # second implementation: python-control's sample_system (scipy.signal.cont2discrete; prewarping by its
    # prewarp_frequency) at every T of the study, to 1e-10 of the largest entry
    A, B, C, D = _controller_like()
    ref = control.sample_system(control.ss(A, B, C, D), T, method, prewarp_frequency=prewarp)
    _close(discretize_matrices(A, B, C, D, T, method=method, prewarp=prewarp), (ref.A, ref.B, ref.C, ref.D))


@pytest.mark.parametrize("T", STUDY_T)
@pytest.mark.parametrize("method, prewarp", [("zoh", None), ("tustin", None), ("tustin", 563.87)])
def test_rediscretized_stored_design_matches_control_sample_system(T, method, prewarp):
    # the path of the sampling study: a stored design's continuous matrices (LTI, and the (q, 2) grid of a GS
    # design) rediscretized at T by position_controller, against sample_system of every grid controller
    from gantry.io.controller_store import StoredDesign, position_controller

    A, B, C, D = _controller_like()
    # stored at 5e-5 s, so that every T of the study is a rediscretization from cont_*
    lti = StoredDesign(path=None, record={"kind": "LTI", "inputs": ["r", "e_J"], "outputs": ["u_K"], "T": 5e-5},
                       arrays={"cont_A": A, "cont_B": B, "cont_C": C, "cont_D": D})
    ref = control.sample_system(control.ss(A, B, C, D), T, method, prewarp_frequency=prewarp)
    c = position_controller(lti, method=method, T=T, prewarp=prewarp)
    assert c.T == T
    _close((c.A, c.B, c.C, c.D), (ref.A, ref.B, ref.C, ref.D))
    grid = {f"cont_{m}": np.stack([np.stack([M * (1 + 0.1 * i + 0.01 * j) if m == "B" else M for j in range(2)])
                                   for i in range(3)]) for m, M in zip("ABCD", (A, B, C, D), strict=True)}
    gs = StoredDesign(path=None, record={"kind": "GS", "inputs": ["r", "e_J"], "outputs": ["u_K"], "T": 5e-5},
                      arrays={**grid, "theta_grid": np.array([0.2, 0.4, 0.6]), "rate_pair": np.array([-3.5, 3.5])})
    g = position_controller(gs, method=method, T=T, prewarp=prewarp)
    for i in range(3):
        for j in range(2):
            r = control.sample_system(control.ss(*(grid[f"cont_{m}"][i, j] for m in "ABCD")), T, method,
                                      prewarp_frequency=prewarp)
            _close((g.A[i, j], g.B[i, j], g.C[i, j], g.D[i, j]), (r.A, r.B, r.C, r.D))


def test_stored_matrices_are_used_at_the_stored_T():
    # the default path (T = the stored 1e-4 s, no prewarping) keeps the stored discrete matrices bit for bit
    from gantry.io.controller_store import StoredDesign, position_controller

    A, B, C, D = _controller_like()
    arrays = {"cont_A": A, "cont_B": B, "cont_C": C, "cont_D": D}
    arrays.update({f"zoh_{m}": M + 1.0 for m, M in zip("ABCD", (A, B, C, D), strict=True)})
    st = StoredDesign(path=None, record={"kind": "LTI", "inputs": ["r", "e_J"], "outputs": ["u_K"], "T": 1e-4},
                      arrays=arrays)
    c = position_controller(st, method="zoh", T=1e-4)
    assert np.array_equal(c.A, A + 1.0) and np.array_equal(c.D, D + 1.0)


@pytest.mark.parametrize("T", STUDY_T)
@pytest.mark.parametrize("method, prewarp", [("zoh", None), ("tustin", None), ("tustin", 563.87)])
def test_inner_loop_discretization_matches_control_sample_system(T, method, prewarp):
    # the inner-loop compensator (3.5) as the simulator discretizes it at T
    from dataclasses import replace

    from gantry.model.transmission import belt_drive, inner_loop_matrices
    from gantry.params import PROTOTYPE
    from gantry.simulation.kernel_setup import inner_loop_coefficients

    p = replace(PROTOTYPE, sensors=replace(PROTOTYPE.sensors, T=T))
    ad, bd0, bd1, cd, dd0, dd1, g = inner_loop_coefficients(p, Discretization(method, prewarp))
    ref = control.sample_system(control.ss(*inner_loop_matrices(p.inner_loop, belt_drive(p))), T, method,
                                prewarp_frequency=prewarp)
    _close(([[ad]], [[bd0, bd1]], [[cd]], [[dd0, dd1]]), (ref.A, ref.B, ref.C, ref.D))
    assert g == pytest.approx(belt_drive(p).torque_gain)


def test_prewarped_tustin_is_exact_at_the_prewarping_frequency():
    # analytic: with prewarping at w_p the map is s = w_p/tan(w_p T/2) (z - 1)/(z + 1), so
    # G_d(e^{j w_p T}) = G(j w_p) exactly
    s, T, wp = _random_ss(), 2e-3, 500.0
    d = tustin(s, T, prewarp=wp)
    np.testing.assert_allclose(np.asarray(d(np.exp(1j * wp * T))), np.asarray(s(1j * wp)), rtol=1e-10)


def test_discretization_record_and_bad_prewarp():
    assert Discretization().label == "zoh" and Discretization("tustin", 500.0).label == "tustin_prewarp"
    with pytest.raises(ParameterError, match="only used by the 'tustin'"):
        Discretization("zoh", 500.0)
    with pytest.raises(ParameterError, match="Nyquist"):
        tustin(_random_ss(), 2e-3, prewarp=2000.0)       # 2000 rad/s > pi / 2 ms = 1571 rad/s
    with pytest.raises(DimensionError, match="grid axes"):
        discretize_matrices(np.zeros((2, 3, 3)), np.zeros((3, 3, 1)), np.zeros((2, 1, 3)), np.zeros((2, 1, 1)), 1e-3)
