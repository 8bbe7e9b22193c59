"""Tests of gantry.systems.connect (block-diagram builder of (4.1))."""

from __future__ import annotations

import numpy as np
import pytest

from gantry.errors import DimensionError
from gantry.systems.connect import build_generalized_plant, gain_block, sum_block, tf_block
from gantry.systems.plant import GeneralizedPlant


def _freq(P: GeneralizedPlant, s: complex) -> np.ndarray:
    A, B, C, D = P.packed()
    return C @ np.linalg.solve(s * np.eye(P.n) - A, B) + D


def _mixed_sensitivity_by_hand(k_u: float = 0.1) -> GeneralizedPlant:
    """Hand-built plant: G = 1/(s(s+1)), W1 = (s+2)/(s+0.01), e = r - y_G - n.

    States x = [y_G, dy_G, x_W]; inputs [r, n | u]; outputs [z1, z2 | e, r].
    z1 = W1 e = e + 1.99 x_W with x_W' = -0.01 x_W + e.
    """
    A = np.array([[0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [-1.0, 0.0, -0.01]])
    B1 = np.array([[0.0, 0.0], [0.0, 0.0], [1.0, -1.0]])
    B2 = np.array([[0.0], [1.0], [0.0]])
    C1 = np.array([[-1.0, 0.0, 1.99], [0.0, 0.0, 0.0]])
    D11 = np.array([[1.0, -1.0], [0.0, 0.0]])
    D12 = np.array([[0.0], [k_u]])
    C2 = np.array([[-1.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    D21 = np.array([[1.0, -1.0], [1.0, 0.0]])
    return GeneralizedPlant.from_matrices(A=A, B1=B1, B2=B2, C1=C1, C2=C2, D11=D11, D12=D12, D21=D21)


def _mixed_sensitivity_by_blocks(k_u: float = 0.1) -> GeneralizedPlant:
    return build_generalized_plant(
        [tf_block([1.0], [1.0, 1.0, 0.0], input="u", output="y_G", name="G"),
         tf_block([1.0, 2.0], [1.0, 0.01], input="e", output="z1", name="W1"),
         gain_block(k_u, inputs="u", outputs="z2", name="W2"),
         sum_block(["r", "-y_G", "-n"], "e")],
        w=["r", "n"], u=["u"], z=["z1", "z2"], y=["e", "r"], name="mixsens")


def test_builder_matches_hand_built_plant():
    # independent reference: the plant written out by hand; realizations differ, so
    # compare transfer matrices at several frequencies and the poles
    P = _mixed_sensitivity_by_blocks()
    H = _mixed_sensitivity_by_hand()
    assert P.n == H.n == 3
    assert P.w_names == ("r", "n") and P.u_names == ("u",)
    assert P.z_names == ("z1", "z2") and P.y_names == ("e", "r")
    for s in (0.1j, 1j, 10j, 0.5 + 2j):
        np.testing.assert_allclose(_freq(P, s), _freq(H, s), rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(P.A)),
                               np.sort_complex(np.linalg.eigvals(H.A)), atol=1e-12)


def test_passthrough_of_external_input_to_y():
    P = _mixed_sensitivity_by_blocks()
    # y2 = r: row "r" of [C2 D21 D22] is [0 0 0 | 1 0 | 0]
    i = P.y_names.index("r")
    assert not np.any(P.C2[i]) and list(P.D21[i]) == [1.0, 0.0] and P.D22[i, 0] == 0.0


@pytest.mark.parametrize("kw, match", [
    (dict(w=["r", "nope"]), "not inputs of any block"),
    (dict(z=["z1", "zz"]), "not outputs of any block"),
    (dict(w=["r", "r"]), "more than once"),
])
def test_bad_signals(kw, match):
    args = dict(w=["r", "n"], u=["u"], z=["z1", "z2"], y=["e", "r"])
    args.update(kw)
    blocks = [tf_block([1.0], [1.0, 1.0, 0.0], input="u", output="y_G", name="G"),
              tf_block([1.0, 2.0], [1.0, 0.01], input="e", output="z1", name="W1"),
              gain_block(0.1, inputs="u", outputs="z2", name="W2"),
              sum_block(["r", "-y_G", "-n"], "e")]
    with pytest.raises(DimensionError, match=match):
        build_generalized_plant(blocks, **args)


def test_unconnected_block_input_is_an_error():
    blocks = [tf_block([1.0], [1.0, 1.0], input="u", output="y_G", name="G"),
              sum_block(["r", "-y_G", "-forgotten"], "e")]
    with pytest.raises(DimensionError, match="forgotten|unused|not connected"):
        build_generalized_plant(blocks, w=["r"], u=["u"], z=["y_G"], y=["e"])


def test_gain_block_shape_error():
    with pytest.raises(DimensionError, match="does not map"):
        gain_block(np.ones((2, 3)), inputs=["a", "b"], outputs=["c"])


def test_unused_block_output_is_allowed():
    # a diagnostic output that is neither in z nor in y is harmless
    blocks = [tf_block([1.0], [1.0, 1.0], input="u", output="y_G", name="G"),
              gain_block(2.0, inputs="u", outputs="spare", name="spare"),
              sum_block(["r", "-y_G"], "e")]
    P = build_generalized_plant(blocks, w=["r"], u=["u"], z=["y_G"], y=["e"])
    assert P.n == 1 and P.z_names == ("y_G",)


@pytest.mark.parametrize("algebra", ["exact", "python-control"])
def test_both_algebras_match_the_hand_built_plant(algebra):
    P = build_generalized_plant(
        [tf_block([1.0], [1.0, 1.0, 0.0], input="u", output="y_G", name="G"),
         tf_block([1.0, 2.0], [1.0, 0.01], input="e", output="z1", name="W1"),
         gain_block(0.1, inputs="u", outputs="z2", name="W2"),
         sum_block(["r", "-y_G", "-n"], "e")],
        w=["r", "n"], u=["u"], z=["z1", "z2"], y=["e", "r"], algebra=algebra)
    H = _mixed_sensitivity_by_hand()
    for s in (0.1j, 1j, 10j):
        np.testing.assert_allclose(_freq(P, s), _freq(H, s), rtol=1e-10, atol=1e-12)


def test_the_algebras_agree_entry_by_entry_on_figure_4_1():
    # the exact signal-flow algebra against python-control's numerically linearized interconnect: the
    # same realization (states in block order), entries equal up to the last bits of the finite differences
    from gantry.designs.figure_4_1 import lti_blocks

    blocks, z = lti_blocks()
    kw = dict(w=["r", "d1", "d2"], u=["u_K"], z=z, y=["r", "eps"])
    exact = build_generalized_plant(blocks, **kw)
    pc = build_generalized_plant(blocks, **kw, algebra="python-control")
    assert exact.state_names == pc.state_names
    for a, b in zip(exact.packed(), pc.packed(), strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-13, atol=0)


def test_algebraic_loop_and_double_producer_are_errors():
    loop = [gain_block(0.5, inputs="b", outputs="a", name="g1"), sum_block(["u", "a"], "b")]
    with pytest.raises(DimensionError, match="algebraic loop"):
        build_generalized_plant(loop, w=[], u=["u"], z=["a"], y=["b"])
    twice = [gain_block(1.0, inputs="u", outputs="y", name="g1"), gain_block(2.0, inputs="u", outputs="y", name="g2")]
    with pytest.raises(DimensionError, match="produced more than once"):
        build_generalized_plant(twice, w=[], u=["u"], z=[], y=["y"])
