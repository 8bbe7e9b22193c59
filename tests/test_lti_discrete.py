"""Tests of the LTI design synthesized in discrete time (gantry.designs.lti_discrete).

References: the simulator's own sampled-data loop model (gantry.simulation.linear_loop, built from the
simulation plant arrays, not from Figure 4.1's blocks) must have exactly the closed-loop poles of the discrete
design plant with the discrete controller; the discrete closed-loop norm of the verification; and
the final controller on the plant measuring e_J (the same loop computed a second way).
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from gantry.designs.lti_discrete import design_lti_discrete, discrete_loop_norm
from gantry.errors import SolverAccuracyWarning
from gantry.params import PROTOTYPE
from gantry.simulation.linear_loop import sampled_loop_matrix
from gantry.systems.lft import closed_loop_matrices

T = 1e-3


@pytest.fixture(scope="module")
def design():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", SolverAccuracyWarning)
        return design_lti_discrete(T=T)


def test_discrete_design_is_verified(design):
    # the literal reading (gamma 2.97 in continuous time): a verified discrete bound of the same size
    assert design.verification.passed and design.verification.spectral_radius < 1.0
    assert design.verified_norm <= 1.02 * design.gamma
    assert 2.0 < design.gamma < 4.0
    assert design.final_controller.n == 10 and design.final_controller.T == T
    assert design.final_controller.input_names == ("r", "e_J")
    norm, rho = discrete_loop_norm(design.plant, design.controller)
    assert norm == pytest.approx(design.verified_norm, rel=1e-6) and rho < 1.0


def test_design_plant_and_simulated_loop_have_the_same_poles(design):
    # the simulator's loop model with the design beam (N = 1, x_H = 0.5 m) and the ideal actuator (3.6), closed
    # by the final controller K diag(1, G_I,d), against the discrete design plant closed by K: same loop, so the
    # simulator's 16 poles are among the design loop's 18 (the extra two: W_z1, which the loop does not see)
    p = dataclasses.replace(PROTOTYPE, sensors=dataclasses.replace(PROTOTYPE.sensors, T=T))
    K = design.final_controller
    sim = np.linalg.eigvals(sampled_loop_matrix((K.A, K.B, K.C, K.D), K.input_names, x_H=0.5, T=T, params=p, N=1,
                                                actuator="ideal"))
    des = np.linalg.eigvals(closed_loop_matrices(design.plant, design.controller)[0])
    assert sim.size == 16 and des.size == 18
    for z in sim:
        assert np.min(np.abs(des - z)) <= 1e-6 * max(1.0, abs(z))


def test_final_controller_on_the_e_J_plant_has_the_verified_norm(design):
    # the same loop computed twice: the synthesized K on the eps plant (the verification) and the final controller
    # K diag(1, G_I,d) on the e_J plant, whose own integrator copy for z1 is an uncontrollable mode (removed)
    from gantry.designs.lti_discrete import discrete_lti_plant, final_loop_norm

    Pe, _ = discrete_lti_plant(T=T, measurement="e_J")
    K = design.final_controller
    norm, rho = final_loop_norm(Pe, (K.A, K.B, K.C, K.D), T=T)
    assert norm == pytest.approx(design.verified_norm, rel=1e-4)
    assert rho == pytest.approx(design.verification.spectral_radius, rel=1e-9)
