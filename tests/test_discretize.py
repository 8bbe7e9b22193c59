"""Tests of gantry.controllers.discretize (3.14) and gantry.controllers.lti."""

from __future__ import annotations

import control
import numpy as np
import pytest

from gantry.controllers.discretize import discretize, tustin, zoh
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
    for M, N in zip((a.A, a.B, a.C, a.D), (b.A, b.B, b.C, b.D)):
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
