"""Tests of gantry.model.transmission: (2.23)-(2.24), (3.1)-(3.6)."""

from __future__ import annotations

import control
import numpy as np
import pytest

from gantry.errors import ParameterError
from gantry.model.motor import current_command, current_for_u_tilde, motor_torque
from gantry.model.transmission import (BeltDrive, belt_drive, compensated_transmission,
                                       ideal_actuator, inner_loop_compensator)
from gantry.params import InnerLoopParameters, PROTOTYPE


def _freqresp(sys, w):
    """C (sI - A)^-1 B + D by a dense solve (python-control's evaluation loses ~6 digits
    near the unobservable rigid-body double pole of the drive)."""
    n = sys.nstates
    return np.array([(sys.C @ np.linalg.solve(1j * wi * np.eye(n) - sys.A, sys.B) + sys.D)[0, 0] for wi in w])


def _desired(inner, w):
    # (3.4): omega~^2 / (s^2 + 2 zeta~ omega~ s + omega~^2)
    s = 1j * np.asarray(w)
    return inner.omega_t ** 2 / (s ** 2 + 2 * inner.zeta_t * inner.omega_t * s + inner.omega_t ** 2)


@pytest.fixture(scope="module")
def drive():
    return belt_drive(PROTOTYPE)


def test_default_mass_and_M_tilde(drive, thesis):
    # Section 2.2.2: M = M_J + M_B + M_H; (3.3): M~ = (1/M + r_1^2/J_1)^-1 from Table 2.1 values
    t = thesis["table_2_1"]
    M = t["M_J"] + t["M_B"] + t["M_H"]
    assert drive.M == pytest.approx(M, rel=1e-12)
    assert drive.M_tilde == pytest.approx(1.0 / (1.0 / M + t["r_1"] ** 2 / t["J_1"]), rel=1e-12)


def test_u_tilde_and_torque_are_inverse(drive):
    # (3.3) and its inverse
    T = np.array([-2.0, 0.0, 3.5])
    np.testing.assert_allclose(drive.torque(drive.u_tilde(T)), T, rtol=1e-14)
    assert drive.u_tilde(1.0) == pytest.approx(1.0 / (drive.r_1 * (1 + drive.J_1 / (drive.r_1 ** 2 * drive.M))))


def test_change_of_variables_3_1_3_2(drive):
    # (2.23)-(2.24) with T_1 = torque(u~) and y~ = r_1 phi_1 - y equal (3.1)-(3.2): similarity transform
    orig = drive.state_space()
    tr = drive.transformed_state_space()
    r1 = drive.r_1
    T = np.array([[1, 0, 0, 0], [0, 1, 0, 0], [-1, 0, r1, 0], [0, -1, 0, r1]], dtype=float)  # z = T x
    Ti = np.linalg.inv(T)
    np.testing.assert_allclose(T @ orig.A @ Ti, tr.A, rtol=1e-10, atol=1e-6)
    np.testing.assert_allclose(T @ orig.B * drive.torque_gain, tr.B, rtol=1e-12)


def test_transmission_transfer_function(drive):
    # text after (3.3): G~(s) = Y~(s) / U~(s) = 1 / (M~ s^2 + k)
    tr = drive.transformed_state_space()
    w = np.logspace(0, 5, 30)
    sub = control.ss(tr.A, tr.B, tr.C[1:2], tr.D[1:2])
    np.testing.assert_allclose(_freqresp(sub, w), 1.0 / (drive.M_tilde * (1j * w) ** 2 + drive.k), rtol=1e-9)


def test_belt_natural_frequency(drive):
    # analytic: the unloaded drive has eigenvalues 0, 0, +-j sqrt(k / M~)
    ev = np.linalg.eigvals(drive.state_space().A)
    np.testing.assert_allclose(np.sort(np.abs(ev.imag))[-1], np.sqrt(drive.k / drive.M_tilde), rtol=1e-10)


@pytest.mark.parametrize("inner", [PROTOTYPE.inner_loop,
                                   InnerLoopParameters(omega_t=1500.0, zeta_t=0.7, alpha_t=800.0)])
def test_compensated_transmission_equals_3_4(drive, inner):
    # (3.5) + (2.23)-(2.24), r~ = u_K / k: u_K -> F_t = k y~ is exactly (3.4) (Section 3.2)
    ct = compensated_transmission(inner, drive)
    assert ct.input_labels == ["u_K"] and ct.output_labels == ["F_t"] and ct.nstates == 5
    w = np.logspace(0, 5, 60)
    np.testing.assert_allclose(_freqresp(ct, w), _desired(inner, w), rtol=1e-9)
    # ideal actuator (3.6) realizes the same transfer function
    np.testing.assert_allclose(_freqresp(ideal_actuator(inner), w), _desired(inner, w), rtol=1e-12)


def test_compensated_transmission_poles(drive):
    # closed-loop poles: (3.4) pair, the cancelled pole at -alpha~, rigid-load double pole at 0
    inner = PROTOTYPE.inner_loop
    ct = compensated_transmission(inner, drive)
    ev = np.linalg.eigvals(ct.A)
    w, z, a = inner.omega_t, inner.zeta_t, inner.alpha_t
    wanted = np.roots([1, 2 * z * w, w ** 2])
    for p in list(wanted) + [-a]:
        assert np.min(np.abs(ev - p)) < 1e-6 * w
    assert np.sum(np.abs(ev) < 1e-3) == 2
    # after removing the unobservable and cancelled modes only the (3.4) pair remains
    red = control.minreal(ct, tol=1e-6, verbose=False)
    np.testing.assert_allclose(np.sort_complex(red.poles()), np.sort_complex(wanted), rtol=1e-6)


def test_compensator_on_transformed_model_loop_algebra(drive):
    # second derivation: with G~ = 1/(M~ s^2 + k) and u~ = K1 r~ + K2 (r~ - y~),
    # y~/r~ = (K1 + K2) / (1/G~ + K2) must equal (3.4)
    inner = PROTOTYPE.inner_loop
    K = inner_loop_compensator(inner, drive)
    w = np.logspace(0, 5, 40)
    s = 1j * w
    Ks = np.array([K.C @ np.linalg.solve(si * np.eye(1) - K.A, K.B) + K.D for si in s])[:, 0, :]
    G = 1.0 / (drive.M_tilde * s ** 2 + drive.k)
    np.testing.assert_allclose((Ks[:, 0] + Ks[:, 1]) / (1 / G + Ks[:, 1]), _desired(inner, w), rtol=1e-9)


def test_compensated_transmission_with_other_load():
    # the compensation uses M~ and hence M; exactness holds for any rigid load mass
    d = belt_drive(PROTOTYPE, M=10.0)
    w = np.logspace(1, 4, 20)
    np.testing.assert_allclose(_freqresp(compensated_transmission(PROTOTYPE.inner_loop, d), w),
                               _desired(PROTOTYPE.inner_loop, w), rtol=1e-9)


def test_compensated_transmission_dc_gain_and_torque(drive):
    # output definitions: F_t = k y~ and T_1 = g u~ (inverse of (3.3)) at every frequency
    ct = compensated_transmission(PROTOTYPE.inner_loop, drive, outputs=("F_t", "y_tilde", "u_tilde", "T_1"))
    assert ct.output_labels == ["F_t", "y_tilde", "u_tilde", "T_1"]
    w = np.logspace(1, 4, 10)
    H = np.array([ct.C @ np.linalg.solve(1j * wi * np.eye(5) - ct.A, ct.B) + ct.D for wi in w])[:, :, 0]
    np.testing.assert_allclose(H[:, 0], drive.k * H[:, 1], rtol=1e-12)
    np.testing.assert_allclose(H[:, 3], drive.torque_gain * H[:, 2], rtol=1e-12)


def test_motor_current_command(drive, thesis):
    # (2.26): i_qc = T_md / (N_p lambda_m), torque constant 0.77 Nm/A (Table 2.1)
    kt = thesis["table_2_1"]["torque_constant"]
    assert current_command(0.77, kt) == pytest.approx(1.0)
    assert motor_torque(current_command(1.3, kt), kt) == pytest.approx(1.3)
    assert current_for_u_tilde(100.0, drive, kt) == pytest.approx(drive.torque(100.0) / kt)
    with pytest.raises(ParameterError, match="'torque_constant'"):
        current_command(1.0, 0.0)


@pytest.mark.parametrize("field", ["M", "r_1", "J_1", "k"])
def test_bad_drive_parameters(field):
    kw = dict(M=23.7, r_1=0.0167, J_1=7.47e-4, k=2.8e6)
    kw[field] = 0.0
    with pytest.raises(ParameterError, match=f"'{field}'"):
        BeltDrive(**kw)


def test_bad_outputs_and_mass(drive):
    with pytest.raises(ParameterError, match="'outputs'"):
        compensated_transmission(PROTOTYPE.inner_loop, drive, outputs=("torque",))
    with pytest.raises(ParameterError, match="'M'"):
        belt_drive(PROTOTYPE, M=-1.0)


def test_reduced_compensated_transmission(drive):
    # the 3-state realization in (3.1)-(3.2) coordinates: same transfer functions as the full
    # loop built on (2.23)-(2.24) (independent construction), stable poles = (3.4) pair and -alpha~
    inner = PROTOTYPE.inner_loop
    outs = ("F_t", "y_tilde", "u_tilde", "T_1")
    full = compensated_transmission(inner, drive, outputs=outs)
    red = compensated_transmission(inner, drive, outputs=outs, reduced=True)
    assert red.nstates == 3 and red.state_labels == ["y_tilde", "dy_tilde", "xK"]
    w = np.logspace(0, 5, 25)
    for j in range(4):
        np.testing.assert_allclose(_freqresp(control.ss(red.A, red.B, red.C[j:j + 1], red.D[j:j + 1]), w),
                                   _freqresp(control.ss(full.A, full.B, full.C[j:j + 1], full.D[j:j + 1]), w),
                                   rtol=1e-9)
    wanted = list(np.roots([1, 2 * inner.zeta_t * inner.omega_t, inner.omega_t ** 2])) + [-inner.alpha_t]
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(red.A)), np.sort_complex(wanted), rtol=1e-9)
    with pytest.raises(ParameterError, match="'outputs'"):
        compensated_transmission(inner, drive, outputs=("y",), reduced=True)
