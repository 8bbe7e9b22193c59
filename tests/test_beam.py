"""Tests of gantry.model.beam: LPV beam (2.17)-(2.22), design model (Section 3.3)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gantry.errors import ParameterError
from gantry.blocks.loop import loop_model
from gantry.model.beam import LPVBeam, lpv_beam
from gantry.model.modes import beam_modes
from gantry.params import PROTOTYPE


@pytest.fixture(scope="module")
def beam():
    return lpv_beam(PROTOTYPE, N=5)


def _no_head():
    return dataclasses.replace(PROTOTYPE, head=dataclasses.replace(PROTOTYPE.head, M_H=0.0))


def test_twelfth_order(beam):
    # Section 3.3: N = 5 flexible modes + rigid mode -> 12th-order model
    sys = beam.state_space(0.4)
    assert sys.nstates == 12 and sys.ninputs == 1 and sys.noutputs == 1
    assert sys.input_labels == ["F_0"] and sys.output_labels == ["y_J"]
    assert sys.state_labels[:2] == ["q0", "q1"] and sys.state_labels[-1] == "dq5"


def test_first_bending_frequency_without_head(thesis):
    # source: Table 2.2 omega_1 = 579.41 rad/s; with M_H = 0, M = I and the modes are exact
    b0 = lpv_beam(_no_head(), N=5)
    for x_H in (0.2, 0.4, 0.6):
        f = b0.bending_frequencies(x_H)
        assert round(f[0], 2) == thesis["table_2_2"]["omega"][1]
        np.testing.assert_allclose(f, thesis["table_2_2"]["omega"][1:], rtol=5e-5)


def test_first_bending_frequency_falls_toward_tip(beam):
    # physical: the head mass moves toward the tip (antinode of mode 1) -> omega_1 falls
    f1 = [beam.bending_frequencies(x)[0] for x in (0.2, 0.4, 0.6)]
    assert f1[0] > f1[1] > f1[2]
    assert f1[2] < 579.41  # below the head-free value (Table 2.2)


def test_first_bending_frequency_peaks_at_node_of_mode_1(beam):
    # physical: omega_1(x_H) is not monotone; where the head sits on the node of the head-free
    # mode 1 (W_1(x) = 0, x = 0.309 m) it barely detunes mode 1, so omega_1 is largest there
    from scipy.optimize import brentq

    node = brentq(lambda x: beam.modes.W(x)[1], 0.1, 0.5)
    xs = np.linspace(0.2, 0.6, 81)
    f1 = np.array([beam.bending_frequencies(x)[0] for x in xs])
    assert abs(xs[np.argmax(f1)] - node) <= 0.005 + 1e-12
    assert f1.max() == pytest.approx(579.41, rel=1e-3)  # Table 2.2 omega_1


def test_higher_modes_above_350_Hz(beam):
    # Section 3.3: "these [higher-order] modes represent frequencies above 350 Hz"
    xs = np.linspace(0.2, 0.6, 41)
    f2 = np.array([beam.bending_frequencies(x)[1] for x in xs])
    assert f2.min() / (2 * np.pi) > 350.0


def test_eigenvalues_match_generalized_eigenproblem(beam):
    # second algorithm: eig(A_B) vs the undamped eigenproblem K v = w^2 M v plus modal damping
    # (light damping zeta = 0.02 shifts |lambda| from omega by < 1e-3 relative)
    for x_H in (0.2, 0.4, 0.6):
        ev = beam.eigenvalues(x_H)
        assert ev.shape == (12,)
        assert np.all(ev.real <= 1e-9)
        wn = np.sort(np.abs(ev[np.abs(ev.imag) > 1.0]))[::2]
        np.testing.assert_allclose(wn, beam.bending_frequencies(x_H), rtol=1e-3)
        # two rigid-body eigenvalues at 0
        assert np.sum(np.abs(ev) < 1e-6) == 2


def test_rayleigh_quotient_upper_bound(beam):
    # independent check: Rayleigh quotient with the head-free mode 1 shape bounds omega_1(x_H)
    for x_H in (0.2, 0.4, 0.6):
        # trial vector: head-free mode 1, made M-orthogonal to the rigid mode e0 (K e0 = 0)
        M = beam.M(x_H)
        e0, e1 = np.eye(6)[0], np.eye(6)[1]
        v = e1 - (e0 @ M @ e1) / (e0 @ M @ e0) * e0
        R = np.sqrt(v @ beam.K @ v / (v @ M @ v))
        assert beam.bending_frequencies(x_H)[0] <= R * (1 + 1e-12)


def test_mass_matrix_definition(beam):
    # (2.17): M = I + M_H W W^T
    w = beam.modes.W(0.3)
    np.testing.assert_allclose(beam.M(0.3), np.eye(6) + PROTOTYPE.head.M_H * np.outer(w, w), rtol=1e-14)
    np.testing.assert_allclose(np.diag(beam.K), beam.modes.omega ** 2)
    np.testing.assert_allclose(np.diag(beam.C_d), 2 * 0.02 * beam.modes.omega)
    assert beam.B_f.shape == (6, 2)


def test_rigid_body_dc_behaviour(beam, thesis):
    # analytic: a constant force F on the free structure accelerates it as a rigid body:
    # joint/tip/head acceleration -> F / (M_J + M_B + M_H) (low-frequency limit of s^2 G(s))
    M_tot = thesis["table_2_1"]["M_J"] + thesis["table_2_1"]["M_B"] + thesis["table_2_1"]["M_H"]
    sys = beam.state_space(0.5, inputs=("joint",), outputs=("joint", "tip", "head"))
    s = 1j * 1e-2
    H = sys.C @ np.linalg.solve(s * np.eye(12) - sys.A, sys.B)
    np.testing.assert_allclose((s ** 2 * H).real.ravel(), 1.0 / M_tot, rtol=1e-6)


def test_rigid_mode_only_is_a_point_mass(thesis):
    # analytic: N = 0 -> M = 1 + M_H W0^2, W0^2 = 1/(M_J + M_B): y = F / (M_J + M_B + M_H) / s^2
    b = lpv_beam(PROTOTYPE, N=0)
    A, B = b.A_B(0.3), b.B_B(0.3, ("joint",))
    M_tot = thesis["table_2_1"]["M_J"] + thesis["table_2_1"]["M_B"] + thesis["table_2_1"]["M_H"]
    np.testing.assert_allclose(A, [[0, 1], [0, 0]], atol=1e-14)
    assert (b.output_row("joint") @ B)[0] == 0.0
    assert b.output_row("joint")[0] * B[1, 0] == pytest.approx(1.0 / M_tot, rel=1e-12)


def test_output_rows(beam):
    # (2.19)-(2.21)
    n = 6
    np.testing.assert_allclose(beam.output_row("joint"), np.r_[beam.modes.W(0.0), np.zeros(n)])
    np.testing.assert_allclose(beam.output_row("tip"), np.r_[beam.modes.W(0.8), np.zeros(n)])
    np.testing.assert_allclose(beam.output_row("head", 0.4), np.r_[beam.modes.W(0.4), np.zeros(n)])
    np.testing.assert_allclose(beam.output_row("tip_velocity"), np.r_[np.zeros(n), beam.modes.W(0.8)])


def test_design_model_loop_is_actuator_then_beam():
    # Section 3.3: series connection (A_T..) then (A_B, B_B, C_B) with N = 1 -> 6th order
    from gantry.model.transmission import ideal_actuator

    P = loop_model(PROTOTYPE, x_H=0.5, outputs=("joint", "tip"))
    assert P.nstates == 6 and P.input_labels == ["u_K"] and P.output_labels == ["y_J", "y_T"]
    b = lpv_beam(PROTOTYPE, N=1).state_space(0.5, outputs=("joint", "tip"))
    act = ideal_actuator(PROTOTYPE.inner_loop)
    for w in (10.0, 300.0, 3000.0):
        s = 1j * w
        Hp = P.C @ np.linalg.solve(s * np.eye(6) - P.A, P.B)
        Hb = b.C @ np.linalg.solve(s * np.eye(4) - b.A, b.B)
        Ha = act.C @ np.linalg.solve(s * np.eye(2) - act.A, act.B)
        np.testing.assert_allclose(Hp, Hb * Ha[0, 0], rtol=1e-10)


@pytest.mark.parametrize("x_H", [-0.01, 0.81, float("nan")])
def test_bad_head_position(beam, x_H):
    with pytest.raises(ParameterError, match="'x_H'"):
        beam.state_space(x_H)


def test_bad_names_and_mass(beam):
    with pytest.raises(ParameterError, match="'which'"):
        beam.output_row("middle")
    with pytest.raises(ParameterError, match="'inputs'"):
        beam.B_B(0.4, ("motor",))
    with pytest.raises(ParameterError, match="'x_H'"):
        beam.output_row("head")
    with pytest.raises(ParameterError, match="'M_H'"):
        LPVBeam(modes=beam_modes(N=1), M_H=-1.0)


def test_sherman_morrison_inverse_and_acceleration(beam):
    # second algorithm: Sherman-Morrison M^-1 vs numpy.linalg.inv; acceleration vs A_B x + B_B F (2.22)
    rng = np.random.default_rng(0)
    for x_H in (0.0, 0.33, 0.8):
        np.testing.assert_allclose(beam.M_inv(x_H), np.linalg.inv(beam.M(x_H)), rtol=1e-12, atol=1e-14)
        q, dq, F = rng.normal(size=6) * 1e-4, rng.normal(size=6) * 1e-2, rng.normal(size=2) * 100
        xdot = beam.A_B(x_H) @ np.r_[q, dq] + beam.B_B(x_H) @ F
        np.testing.assert_allclose(beam.acceleration(x_H, q, dq, F), xdot[6:], rtol=1e-10, atol=1e-9)
