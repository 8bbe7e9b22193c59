"""Tests of gantry.blocks.weights: (4.7)-(4.9), (4.31)."""

from __future__ import annotations

import numpy as np
import pytest

from gantry.blocks import weights as wt
from gantry.errors import ParameterError

W = 1j * np.logspace(-2, 5, 57)


def _eval(tf, s):
    return np.asarray(tf(s), dtype=complex).reshape(-1)


def test_T_d_plus_S_d_is_one(thesis):
    # analytic: S_d = 1 - T_d (text after (4.7)), thesis LTI parameters
    p = thesis["designs"]["LTI"]
    T = wt.T_d(omega=p["omega"], zeta=p["zeta"])
    S = wt.S_d(omega=p["omega"], zeta=p["zeta"])
    np.testing.assert_allclose(_eval(T, W) + _eval(S, W), 1.0, atol=1e-12)


def test_T_d_second_order_values():
    # analytic: T_d(0) = 1, |T_d(j omega)| = 1/(2 zeta) at the natural frequency
    T = wt.T_d(omega=400.0, zeta=0.9)
    assert abs(_eval(T, np.array([0.0]))[0] - 1.0) < 1e-14
    assert abs(abs(_eval(T, np.array([400j]))[0]) - 1.0 / 1.8) < 1e-12


def test_W_z1_is_inverse_of_G_I_S_d(thesis):
    # analytic: (4.9) W_z1 = 1 / (G_I S_d)
    p = thesis["designs"]["LTI"]
    Wz1 = wt.W_z1(omega=p["omega"], zeta=p["zeta"], c_I=p["c_I"])
    G = wt.G_I(c_I=p["c_I"])
    S = wt.S_d(omega=p["omega"], zeta=p["zeta"])
    np.testing.assert_allclose(_eval(Wz1, W) * _eval(G, W) * _eval(S, W), 1.0, rtol=1e-10)
    # stable, biproper: poles -c_I and -2 zeta omega, W_z1(inf) = 1
    np.testing.assert_allclose(np.sort(Wz1.poles().real), [-p["c_I"], -2 * p["zeta"] * p["omega"]])
    assert abs(_eval(Wz1, np.array([1e9j]))[0] - 1.0) < 1e-5


def test_G_I_integrator():
    # analytic: G_I(s) = 1 + c_I/s, pole at 0, zero at -c_I
    G = wt.G_I(c_I=1000.0)
    np.testing.assert_allclose(G.poles(), [0.0])
    np.testing.assert_allclose(G.zeros(), [-1000.0])
    np.testing.assert_allclose(_eval(G, np.array([10j])), 1 + 1000 / 10j)


def test_first_order_sensitivity(thesis):
    # (4.31): S_d(0) = 1e-7 (stated in the text), S_d(inf) = 1, bandwidth ~ omega
    omega = thesis["designs"]["GS2"]["omega"]
    S = wt.S_d_first_order(omega=omega)
    assert abs(_eval(S, np.array([0.0]))[0].real - 1e-7) < 1e-13
    assert abs(abs(_eval(S, np.array([1e9j]))[0]) - 1.0) < 1e-6
    # |S_d(j 0.997475 omega)| = 1/sqrt(2) (pole frequency, zero negligible)
    assert abs(abs(_eval(S, np.array([0.997475j * omega]))[0]) - 2 ** -0.5) < 1e-6
    Wz = wt.W_z1_first_order(omega=omega)
    np.testing.assert_allclose(_eval(Wz, W) * _eval(S, W), 1.0, rtol=1e-10)


@pytest.mark.parametrize("tf", [wt.W_z1(), wt.G_I(), wt.S_d(), wt.T_d(), wt.S_d_first_order(),
                                wt.W_z1_first_order()])
def test_as_state_space_matches_tf(tf):
    # second algorithm: evaluate the realization vs the transfer function
    ss = wt.as_state_space(tf, inputs="a", outputs="b")
    np.testing.assert_allclose(np.asarray(ss(W)).reshape(-1), _eval(tf, W), rtol=1e-9)
    assert ss.input_labels == ["a"] and ss.output_labels == ["b"]
    assert ss.nstates == len(tf.poles())


@pytest.mark.parametrize("call, match", [
    (lambda: wt.T_d(omega=-1.0), "omega"),
    (lambda: wt.S_d(zeta=0.0), "zeta"),
    (lambda: wt.G_I(c_I=float("nan")), "c_I"),
    (lambda: wt.W_z1(c_I=0.0), "c_I"),
    (lambda: wt.S_d_first_order(omega=0.0), "omega"),
])
def test_bad_parameters(call, match):
    with pytest.raises(ParameterError, match=match):
        call()
