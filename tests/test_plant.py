"""Tests of gantry.systems.plant (GeneralizedPlant (4.1): a partitioned view of a control.StateSpace)."""

from __future__ import annotations

import json

import control
import numpy as np
import pytest

from gantry.errors import DimensionError, StabilizabilityError
from gantry.systems.plant import GeneralizedPlant


def _plant(**kw):
    base = dict(A=[[0.0, 1.0], [0.0, 0.0]], B1=[[0.0], [1.0]], B2=[[0.0], [1.0]], C1=[[1.0, 0.0]],
                C2=[[1.0, 0.0]], D12=[[1.0]], D21=[[1.0]])
    base.update(kw)
    return GeneralizedPlant.from_matrices(**base)


def test_dimensions_and_default_names():
    P = _plant()
    assert (P.n, P.nw, P.nu, P.nz, P.ny) == (2, 1, 1, 1, 1)
    assert P.w_names == ("w1",) and P.y_names == ("y1",)
    assert P.D22.shape == (1, 1) and not np.any(P.D22)


@pytest.mark.parametrize("kw, match", [
    (dict(A=[[0.0, 1.0]]), "A must be square"),
    (dict(B2=[[0.0], [1.0], [2.0]]), "B2 must have 2 rows"),
    (dict(C1=[[1.0, 0.0, 0.0]]), "C1 must have 2 columns"),
    (dict(D12=[[1.0, 2.0]]), "D12 must have 1 columns"),
    (dict(w=("a", "b")), "w: expected 1 names"),
    (dict(A=[[np.nan, 0.0], [0.0, 0.0]]), "non-finite"),
])
def test_dimension_errors(kw, match):
    with pytest.raises(DimensionError, match=match):
        _plant(**kw)


def test_roundtrip_statespace():
    P = _plant(w=("r",), u=("u_K",), z=("z1",), y=("eps",))
    sys = P.to_statespace()
    assert isinstance(sys, control.StateSpace) and list(sys.input_labels) == ["r", "u_K"]
    Q = GeneralizedPlant(sys, w=["r"], u=["u_K"], z=["z1"], y=["eps"])
    for a, b in zip(P.packed(), Q.packed(), strict=True):
        np.testing.assert_array_equal(a, b)
    assert Q.u_names == ("u_K",)


def test_groups_reorder_the_view_and_must_cover_all_signals():
    sys = control.ss([[-1.0]], [[1.0, 2.0]], [[1.0], [3.0]], [[0.0, 0.0], [0.0, 0.0]],
                     inputs=["u", "w"], outputs=["y", "z"])
    P = GeneralizedPlant(sys, w=["w"], u=["u"], z=["z"], y=["y"])
    assert P.B1[0, 0] == 2.0 and P.B2[0, 0] == 1.0 and P.C1[0, 0] == 3.0 and P.C2[0, 0] == 1.0
    assert list(P.sys.input_labels) == ["w", "u"] and list(P.sys.output_labels) == ["z", "y"]
    with pytest.raises(DimensionError, match="must cover all signals"):
        GeneralizedPlant(sys, w=["w"], u=[], z=["z"], y=["y"])
    with pytest.raises(DimensionError, match="unknown signals"):
        GeneralizedPlant(sys, w=["d"], u=["u"], z=["z"], y=["y"])


def test_stabilizable_detectable_ok():
    _plant().check_stabilizable_detectable()    # double integrator, controllable and observable


def test_unstabilizable_raises_and_names_the_mode():
    # analytic: the integrator x1' = 0 is not reached by u (B2 = [0; 1], no coupling)
    P = _plant(A=[[0.0, 0.0], [0.0, -1.0]], C2=[[1.0, 1.0]])
    with pytest.raises(StabilizabilityError, match=r"\(A, B2\) is not stabilizable.*\[0\]"):
        P.check_stabilizable_detectable()


def test_undetectable_raises():
    # analytic: the unstable mode x2' = x2 is not seen by y = x1 (no coupling)
    P = _plant(A=[[-1.0, 0.0], [0.0, 1.0]], B2=[[1.0], [1.0]], C2=[[1.0, 0.0]])
    with pytest.raises(StabilizabilityError, match=r"\(C2, A\) is not detectable"):
        P.check_stabilizable_detectable()


def test_uncontrollable_stable_mode_is_fine():
    # a stable uncontrollable mode does not prevent stabilization
    P = _plant(A=[[-2.0, 0.0], [0.0, 1.0]], B2=[[0.0], [1.0]], C2=[[1.0, 1.0]])
    P.check_stabilizable_detectable()


def test_regularity():
    assert _plant().is_regular()
    assert not _plant(D12=[[0.0]]).is_regular()
    assert not _plant(D21=[[1e-12]]).is_regular()


def test_without_D22_and_record():
    P = _plant(D22=[[0.5]])
    assert np.all(P.without_D22().D22 == 0) and P.D22[0, 0] == 0.5
    json.dumps(P.to_record(), allow_nan=False)


def test_from_counts_takes_the_last_inputs_and_outputs_as_u_and_y():
    # python-control's hinfsyn convention, for systems built elsewhere
    sys = control.rss(3, 3, 2)
    P = GeneralizedPlant.from_counts(sys, nu=1, ny=1)
    assert (P.nw, P.nu, P.nz, P.ny) == (1, 1, 2, 1)
    np.testing.assert_array_equal(P.B2, np.asarray(sys.B)[:, 1:])
