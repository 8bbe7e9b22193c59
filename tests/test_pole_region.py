"""Tests of gantry.synthesis.pole_region (Chilali-Gahinet LMI regions) and their use in the LTI engine.

References: the region LMIs are checked against the closed-loop eigenvalues they
are meant to bound (computed independently by numpy), on a double integrator whose
unconstrained H-inf controller is fast (cheap control), so that each region is
active; and the LMI characterization itself against an analytic case (a diagonal
A with known eigenvalues, where X = I is a certificate iff the eigenvalues lie in
the region).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from gantry.errors import ParameterError
from gantry.synthesis.lmi import hinf_lmi
from gantry.synthesis.options import SynthesisOptions
from gantry.systems.plant import GeneralizedPlant
from gantry.synthesis.pole_region import PoleRegion, region_lmis


def double_integrator() -> GeneralizedPlant:
    """x'' = u + d, z = [10 x; 0.01 u], y = x + 0.01 n: cheap control, fast unconstrained poles."""
    return GeneralizedPlant.from_matrices(A=np.array([[0.0, 1.0], [0.0, 0.0]]), B1=np.array([[0.0, 0.0], [1.0, 0.0]]),
                            B2=np.array([[0.0], [1.0]]), C1=np.array([[10.0, 0.0], [0.0, 0.0]]),
                            D12=np.array([[0.0], [0.01]]), C2=np.array([[1.0, 0.0]]), D21=np.array([[0.0, 0.01]]),
                            name="double_integrator")


@pytest.fixture(scope="module")
def unconstrained():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return hinf_lmi(double_integrator())


@pytest.mark.parametrize("region", [
    PoleRegion(max_modulus=5.0),
    PoleRegion(max_angle_deg=40.0),
    PoleRegion(min_decay=0.5, max_modulus=6.0),
    PoleRegion(max_decay=8.0, max_angle_deg=60.0),
    PoleRegion(disk_center=-4.0, disk_radius=4.0),
])
def test_closed_loop_poles_lie_in_the_requested_region(region, unconstrained):
    # the unconstrained design violates the region (the constraint is active) ...
    assert not np.all(region.contains(unconstrained.closed_loop_poles))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        r = hinf_lmi(double_integrator(), options=SynthesisOptions(pole_region=region))
    # ... the constrained one puts every closed-loop pole (independent eigenvalues) inside, at a higher gamma
    poles = r.closed_loop_poles
    assert np.all(region.contains(poles, rtol=1e-6)), poles
    assert r.gamma >= unconstrained.gamma_opt * (1 - 1e-3)
    assert r.verification.passed


@pytest.mark.parametrize("region, eigs, inside", [
    (PoleRegion(max_modulus=3.0), [-1.0, -2.5], True),
    (PoleRegion(max_modulus=3.0), [-1.0, -3.5], False),
    (PoleRegion(min_decay=1.0), [-1.5, -4.0], True),
    (PoleRegion(min_decay=1.0), [-0.5, -4.0], False),
    (PoleRegion(max_decay=2.0), [-1.5, -0.1], True),
    (PoleRegion(max_decay=2.0), [-2.5, -0.1], False),
    (PoleRegion(disk_center=-2.0, disk_radius=1.0), [-1.5, -2.9], True),
    (PoleRegion(disk_center=-2.0, disk_radius=1.0), [-0.5, -2.0], False),
])
def test_region_lmi_with_identity_certificate_matches_eigenvalues(region, eigs, inside):
    # analytic: for A = diag(eigs) (normal), X = I certifies the region iff every eigenvalue lies in it
    A = np.diag(eigs)
    mats = region_lmis(region, np.eye(2), A, bmat=np.block)
    ok = all(np.max(np.linalg.eigvalsh(0.5 * (M + M.T))) < 0 for M in mats)
    assert ok == inside == bool(np.all(region.contains(np.array(eigs, dtype=complex))))


def test_sector_lmi_for_a_complex_pair():
    # analytic: s = -1 +- 2j has angle atan(2) = 63.4 deg from the negative real axis; A = [[-1, 2], [-2, -1]]
    # is normal, so X = I certifies the sector iff 63.4 < phi
    A = np.array([[-1.0, 2.0], [-2.0, -1.0]])
    for phi, inside in ((70.0, True), (60.0, False)):
        M, = region_lmis(PoleRegion(max_angle_deg=phi), np.eye(2), A, bmat=np.block)
        assert (np.max(np.linalg.eigvalsh(M)) < 0) == inside
    assert math.degrees(math.atan(2.0)) == pytest.approx(63.43, abs=0.01)


def test_scaling_and_margin():
    r = PoleRegion(max_modulus=1e4, min_decay=10.0, disk_center=-5e3, disk_radius=5e3)
    s = r.scaled(1e3)
    assert (s.max_modulus, s.min_decay, s.disk_center, s.disk_radius) == (10.0, 0.01, -5.0, 5.0)
    assert r.margin(np.array([-100.0 + 0j])) == pytest.approx(90.0)      # min_decay is the closest
    assert r.margin(np.array([-20.0 + 1000j])) < 0                        # outside the disk through 0
    rec = r.to_record()
    assert rec["max_modulus"] == 1e4 and rec["max_angle_deg"] is None


@pytest.mark.parametrize("kwargs, match", [
    ({}, "at least one"),
    ({"max_modulus": -1.0}, "max_modulus"),
    ({"max_angle_deg": 95.0}, "max_angle_deg"),
    ({"min_decay": 5.0, "max_modulus": 2.0}, "empty"),
    ({"min_decay": 5.0, "max_decay": 2.0}, "empty"),
    ({"disk_center": -1.0}, "both"),
    ({"disk_center": 1.0, "disk_radius": 2.0}, "disk_center"),
])
def test_region_validation(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        PoleRegion(**kwargs)
