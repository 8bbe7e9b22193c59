"""The block library (gantry.blocks): every linear model of the y-axis loop from the same blocks, and they agree.

References: the hand assembly of the GS plant (4.12) written out entry by entry (the index arithmetic gantry
used before the block library; the block-built plant must equal it to the last bit, since the LMI solutions
are that sensitive, docs/lti_design.md), and the physics: the compensated transmission (3.5) + (2.23)-(2.24)
equals the ideal actuator (3.6) exactly after its pole-zero cancellation, and the belt drive coupled to the
flexible beam equals the design model well below the actuator bandwidth.
"""

from __future__ import annotations

import numpy as np
import pytest

from gantry.blocks.loop import LoopParameters, error_loop_matrix, evaluation_loop, loop_model
from gantry.blocks.weights import W_z1, W_z1_first_order, as_state_space
from gantry.designs.gs.plants import _blocks, _build, gs_weights, physical_plant
from gantry.model.beam import lpv_beam
from gantry.model.transmission import ideal_actuator
from gantry.params import PROTOTYPE
from gantry.systems import freqresp

W_LOW = np.logspace(0, 1.5, 6)            # well below omega~ = 2000 rad/s and the first bending mode
W_ALL = np.logspace(0, 4, 9)


def _hand_gs(kind: str, x_H: float) -> dict[str, np.ndarray]:
    """(4.12) for GS1 / GS2 written out entry by entry: states [x_T, x_B, (x_I), x_W]."""
    wt = gs_weights(kind)
    beam = lpv_beam(PROTOTYPE, 1)
    act = ideal_actuator(PROTOTYPE.inner_loop)
    A_T, B_T, C_T = (np.asarray(M) for M in (act.A, act.B, act.C))
    Wtf = W_z1(omega=wt.omega, zeta=wt.zeta, c_I=wt.c_I) if kind == "GS1" else W_z1_first_order(omega=wt.omega)
    W = as_state_space(Wtf)
    A_W, B_W, C_W, D_W = (np.asarray(M) for M in (W.A, W.B, W.C, W.D))
    A_B, B_B, C_J = beam.A_B(x_H), beam.B_B(x_H, ("joint",)), beam.C_B(None, ("joint",))
    nT, nB, nI, nW = 2, 4, int(kind == "GS1"), A_W.shape[0]
    n = nT + nB + nI + nW
    sB, sW = slice(nT, nT + nB), slice(nT + nB + nI, n)
    A, B1, B2 = np.zeros((n, n)), np.zeros((n, 3)), np.zeros((n, 1))
    A[:nT, :nT], B2[:nT] = A_T, B_T
    A[sB, sB], A[sB, :nT] = A_B, B_B @ C_T
    B1[sB, 1] = B_B[:, 0] * wt.W_d1
    eJx, eJw = np.zeros(n), np.array([1.0, 0.0, -wt.W_d2])
    eJx[sB] = -C_J.ravel()
    sx, sw = eJx.copy(), eJw.copy()
    if nI:                                   # x_I' = e_J, eps = e_J + c_I x_I
        A[nT + nB], B1[nT + nB] = eJx, eJw
        sx[nT + nB] += wt.c_I
    A[sW, sW] = A_W
    A[sW, :] += B_W @ sx[None, :]
    B1[sW, :] += B_W @ sw[None, :]
    C1 = np.zeros((2, n))
    C1[0, sW] = C_W.ravel()
    C1[0] += D_W[0, 0] * sx
    C1[1, nT + 1] = wt.W_z3
    D11 = np.vstack([D_W[0, 0] * sw, np.zeros(3)])
    C2, D21 = np.vstack([np.zeros(n), sx]), np.vstack([[1.0, 0.0, 0.0], sw])
    return dict(A=A, B1=B1, B2=B2, C1=C1, C2=C2, D11=D11, D21=D21)


@pytest.mark.parametrize("kind", ["GS1", "GS2"])
@pytest.mark.parametrize("x_H", [0.18, 0.4137, 0.65])
def test_gs_plant_from_blocks_equals_the_hand_assembly_bit_for_bit(kind, x_H):
    P = _build(_blocks(gs_weights(kind), PROTOTYPE, 1, "ideal"), x_H)
    for k, M in _hand_gs(kind, x_H).items():
        assert np.array_equal(getattr(P, k), M), k
    assert P.y_names == (("r", "eps") if kind == "GS1" else ("r", "e_J")) and P.z_names == ("z1", "z3")


def test_the_linear_loop_models_agree():
    # 1. compensated transmission vs ideal actuator: equal (up to rounding) at all frequencies, (3.4) = (3.6)
    ideal = freqresp(loop_model(PROTOTYPE, x_H=0.5, N=5), W_ALL)[:, 0, 0]
    comp = freqresp(loop_model(PROTOTYPE, x_H=0.5, N=5, actuator="compensated"), W_ALL)[:, 0, 0]
    np.testing.assert_allclose(comp, ideal, rtol=1e-8)
    # 2. the belt drive coupled to the flexible beam (robustness loop, no friction) equals them well below the
    #    actuator bandwidth (it differs near the bending modes: the drive's load is the flexible beam there)
    ev = freqresp(evaluation_loop(LoopParameters(F_v=0.0, N=5, x_H=0.5)), W_LOW)[:, 0, 0]
    np.testing.assert_allclose(ev, freqresp(loop_model(PROTOTYPE, x_H=0.5, N=5), W_LOW)[:, 0, 0], rtol=1e-3)
    # 3. the GS check loop (u_K -> e_J at r = 0) is minus the compensated loop model
    P = physical_plant(0.5)
    G_e = freqresp((P.A, P.B2, P.C2[[1]], P.D22[[1]]), W_ALL)[:, 0, 0]
    np.testing.assert_allclose(G_e, -comp, rtol=1e-8)


def test_error_loop_closes_the_errors_of_the_named_inputs():
    # u_K = K [r, e_J] with K = static gain on e_J: A_cl = A - B k C (r does not enter at r = 0)
    G = loop_model(PROTOTYPE, x_H=0.5, N=1)
    k = 1e3
    A = error_loop_matrix(G, (np.zeros((0, 0)), np.zeros((0, 2)), np.zeros((1, 0)), np.array([[0.0, k]])),
                          ["r", "e_J"])
    np.testing.assert_allclose(A, np.asarray(G.A) - k * np.asarray(G.B) @ np.asarray(G.C), rtol=1e-14)
    with pytest.raises(Exception, match="not measured"):
        error_loop_matrix(G, (np.zeros((0, 0)), np.zeros((0, 1)), np.zeros((1, 0)), np.array([[1.0]])), ["e_T"])
