"""Tests of gantry.model.friction (2.16) and of the head point mass (2.25) it acts on."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from gantry.errors import ParameterError
from gantry.model.friction import friction_force, friction_force_params, sat
from gantry.model.head import HeadMass, head_mass
from gantry.params import FrictionParameters, PROTOTYPE


def test_outside_transient_region_is_coulomb_plus_viscous(thesis):
    # analytic (2.16): |v| >= 1/sigma = 1e-4 m/s -> F_c sgn(v) + F_v v; Table 2.1 F_c = 50, F_v = 100
    t = thesis["table_2_1"]
    v = np.array([-2.0, -1e-3, -1e-4, 1e-4, 0.5, 3.0])
    F = friction_force(v, F_c=t["F_c"], F_v=t["F_v"], sat_slope=float(t["friction_sat_slope"]))
    np.testing.assert_allclose(F, t["F_c"] * np.sign(v) + t["F_v"] * v, rtol=1e-14)


def test_transient_region_is_linear_with_slope_1e4(thesis):
    # text after (2.16): saturation with slope 1e4 s/m -> F = (F_c 1e4 + F_v) v for |v| < 1e-4
    t = thesis["table_2_1"]
    v = np.linspace(-0.9e-4, 0.9e-4, 7)
    F = friction_force(v, F_c=50.0, F_v=100.0)
    sigma = float(t["friction_sat_slope"])  # float(): PyYAML reads "1.0e4" as a str
    np.testing.assert_allclose(F, (50.0 * sigma + 100.0) * v, rtol=1e-12, atol=1e-15)
    assert friction_force(0.0, F_c=50.0, F_v=100.0) == 0.0


def test_odd_continuous_and_scalar_type():
    v = np.linspace(-1e-3, 1e-3, 2001)
    F = friction_force(v, F_c=50.0, F_v=100.0)
    np.testing.assert_allclose(F, -F[::-1], atol=1e-12)
    assert np.max(np.abs(np.diff(F))) < 50.0 * 1e4 * (v[1] - v[0]) * 1.0001 + 100.0 * (v[1] - v[0])
    assert isinstance(friction_force(0.2, F_c=50.0, F_v=100.0), float)
    assert friction_force(np.zeros((2, 3)), F_c=1.0, F_v=1.0).shape == (2, 3)


def test_params_variant():
    p = PROTOTYPE.friction
    assert friction_force_params(0.3, p) == pytest.approx(50.0 + 100.0 * 0.3)
    assert friction_force_params(1e-5, FrictionParameters(F_v=0.0, F_c=10.0, sat_slope=1e3)) == pytest.approx(10.0 * 1e-2)


def test_sat():
    assert sat(3.0) == 1.0 and sat(-0.25) == -0.25
    np.testing.assert_array_equal(sat(np.array([-5.0, 0.0, 5.0])), [-1.0, 0.0, 1.0])


@pytest.mark.parametrize("kw, name", [(dict(F_c=-1.0, F_v=1.0), "F_c"), (dict(F_c=1.0, F_v=-1.0), "F_v"),
                                      (dict(F_c=1.0, F_v=1.0, sat_slope=0.0), "sat_slope")])
def test_bad_friction_parameters(kw, name):
    with pytest.raises(ParameterError, match=f"'{name}'"):
        friction_force(0.1, **kw)


# ----------------------------------------------------------------- head (2.25)

def test_head_coasting_against_friction_analytic():
    # analytic: M_H dv/dt = -(F_c + F_v v) for v > 1e-4 gives
    # v(t) = (v0 + F_c/F_v) exp(-F_v t / M_H) - F_c/F_v
    head = head_mass(PROTOTYPE.head)
    F_c, F_v, v0 = 50.0, 100.0, 1.0

    def rhs(t, x):
        return head.rhs(t, x, 0.0, friction_force(x[1], F_c=F_c, F_v=F_v))

    t_end = 0.05
    sol = solve_ivp(rhs, (0.0, t_end), [0.0, v0], rtol=1e-10, atol=1e-12)
    v_exact = (v0 + F_c / F_v) * np.exp(-F_v * t_end / head.M_H) - F_c / F_v
    assert sol.y[1, -1] == pytest.approx(v_exact, rel=1e-7)


def test_head_state_space():
    h = HeadMass(M_H=7.57)
    ss = h.state_space()
    assert ss.input_labels == ["F_tx", "F_fx"] and ss.output_labels == ["x_H", "dx_H"]
    np.testing.assert_allclose(ss.B[1], [1 / 7.57, -1 / 7.57])
    assert h.acceleration(10.0, 2.43) == pytest.approx(1.0)
    with pytest.raises(ParameterError, match="'M_H'"):
        HeadMass(M_H=0.0)
