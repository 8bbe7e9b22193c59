"""Tests of the sampled-data loop model (gantry.simulation.linear_loop), the computation delay and the
head's own sampling rate.

References: the simulator itself (friction off, exact encoders, no drive limit: the loop is linear, so its
samples must follow s_{k+1} = Phi s_k, to the integrator's third-order error); time invariance (a one-sample
delay of an open-loop command shifts the response by exactly one sample); the x-axis at 10 kHz sampled at T.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gantry.controllers.discretize import Discretization
from gantry.errors import ConfigError
from gantry.motion.profile import head_profile, thesis_profile
from gantry.params import PROTOTYPE
from gantry.simulation import DiscreteLTI, FrictionSplit, HeadAxis, Scenario, simulate
from gantry.simulation.baseline import baseline_pid
from gantry.simulation.linear_loop import loop_stability, sampled_loop_matrix
from gantry.simulation.plant import plant_arrays
from gantry.simulation.velocity import estimate_velocity
from gantry.simulation.xaxis import simulate_head


@pytest.fixture(scope="module")
def pid():
    return baseline_pid()


def _with_T(T: float):
    return dataclasses.replace(PROTOTYPE, sensors=dataclasses.replace(PROTOTYPE.sensors, T=T))


@pytest.mark.parametrize("actuator", ["compensated", "ideal"])
@pytest.mark.parametrize("delay", [0, 1])
@pytest.mark.parametrize("rule", [Discretization(), Discretization("tustin", 500.0)], ids=["zoh", "tustin_prewarp"])
def test_transition_matrix_is_the_simulated_loop(pid, actuator, delay, rule):
    # the free response to a tip impulse, head fixed at 0.4 m: simulator samples vs Phi^k s_0
    x_H, impulse = 0.4, 0.01
    sc = Scenario(name="lin", beam_profile=None, horizon=0.03, controller=pid, head_fixed=x_H,
                  friction=FrictionSplit.off(), quantize=False, force_limit=False, initial_tip_impulse=impulse,
                  delay_samples=delay, inner_loop=rule, actuator=actuator, n_sub=32)
    res = simulate(sc)
    Phi = sampled_loop_matrix((pid.A, pid.B, pid.C, pid.D), pid.inputs, x_H=x_H, T=pid.T, actuator=actuator,
                              inner_loop=rule, delay_samples=delay)
    p = plant_arrays(PROTOTYPE, N=5)
    n = p.n_modes
    w = p.W(x_H).reshape(n)
    s = np.zeros(Phi.shape[0])
    s[n:2 * n] = np.linalg.solve(np.eye(n) + p.M_H * np.outer(w, w), p.Wl * impulse)   # q' after the impulse
    y = []
    for _ in res.t:
        y.append(p.W0 @ s[:n])
        s = Phi @ s
    y = np.array(y)
    # third-order integrator at h = T/32: 3e-6 of the peak measured (2e-4 at n_sub = 8: a factor 60 for 4x h)
    assert np.max(np.abs(y - res["y_J"])) <= 2e-5 * np.max(np.abs(y))


def test_one_sample_delay_shifts_an_open_loop_response_by_one_sample():
    # time invariance: a command that depends on r only (no feedback), applied one sample later, moves the
    # beam exactly one sample later (head fixed, friction and drive limit on: all time-invariant)
    T = 1e-4
    ff = DiscreteLTI(A=[[0.0]], B=[[0.0, 0.0]], C=[[0.0]], D=[[2e4, 0.0]], T=T, inputs=("r", "e_J"), name="ff")
    base = Scenario(name="ff", beam_profile=thesis_profile(10, "smooth"), horizon=0.2, controller=ff,
                    head_fixed=0.4, actuator="ideal")
    y0 = simulate(base)["y_J"]
    y1 = simulate(dataclasses.replace(base, delay_samples=1))["y_J"]
    assert np.max(np.abs(y0)) > 1e-3
    assert y1[0] == y0[0]
    np.testing.assert_allclose(y1[1:], y0[:-1], rtol=0, atol=1e-12 * np.max(np.abs(y0)))


def test_delay_lowers_the_stability_margin(pid):
    # a static gain k on y_J with a one-sample delay: the characteristic polynomial of [[A_d, B_d], [-k C, 0]];
    # the delay adds a pole at z = 0 for k = 0 and, for a gain near the limit, moves the loop towards |z| = 1
    kw = dict(x_H=[0.3, 0.5], T=1e-3, params=_with_T(1e-3), actuator="ideal")
    K = lambda x: (np.zeros((1, 1)), np.zeros((1, 2)), np.zeros((1, 1)), np.array([[0.0, 3e4]]))  # noqa: E731
    r0 = loop_stability(K, ("r", "e_J"), delay_samples=0, **kw)
    r1 = loop_stability(K, ("r", "e_J"), delay_samples=1, **kw)
    assert r1.max_spectral_radius > r0.max_spectral_radius


def test_kernels_agree_with_a_delay(pid):
    sc = Scenario(name="d", beam_profile=thesis_profile(25, "smooth"), horizon=0.3, controller=pid,
                  head_profile=head_profile(x_start=0.2, x_end=0.225), delay_samples=1,
                  inner_loop=Discretization("tustin"))
    a, b = simulate(sc), simulate(sc, kernel="reference")
    for name in ("y_J", "y_T", "u_K", "T_1"):
        assert np.max(np.abs(a[name] - b[name])) <= 1e-9 * np.max(np.abs(b[name])), name
    assert a.info["delay_samples"] == 1 and a.info["inner_loop"] == "tustin"


def test_head_servo_at_its_own_rate_is_sampled_at_T():
    # the x-axis at 1e-4 s inside a 5e-4 s simulation: the head moves as in the 1e-4 s simulation, its samples
    # are every fifth, and the scheduling velocity is the FIR filter (3.12) at T of the sampled measurement
    prof, T0, R, n = head_profile(), 1e-4, 5, 400
    kw = dict(M_H=plant_arrays(PROTOTYPE).M_H, sat_slope=1e8, quantum=1e-6)
    fine = simulate_head(prof, n_steps=n * R, T=T0, n_sub=4, axis=HeadAxis(), **kw)
    coarse = simulate_head(prof, n_steps=n, T=R * T0, n_sub=4 * R, axis=HeadAxis(T=T0), **kw)
    np.testing.assert_array_equal(coarse.x, fine.x[::R])
    np.testing.assert_array_equal(coarse.x_stages, fine.x_stages)
    np.testing.assert_allclose(coarse.v_est, estimate_velocity(fine.x_meas[::R], R * T0), rtol=0, atol=1e-12)
    assert coarse.T_axis == pytest.approx(T0)
    with pytest.raises(ConfigError, match="multiple of T / HeadAxis.T"):
        simulate_head(prof, n_steps=n, T=R * T0, n_sub=7, axis=HeadAxis(T=T0), **kw)
    with pytest.raises(ConfigError, match="integer number"):
        simulate_head(prof, n_steps=n, T=2.5 * T0, n_sub=10, axis=HeadAxis(T=T0), **kw)


def test_bad_delay_is_refused(pid):
    with pytest.raises(ConfigError, match="delay_samples"):
        Scenario(name="x", beam_profile=None, horizon=0.1, controller=pid, head_fixed=0.4, delay_samples=2)
    with pytest.raises(ConfigError, match="delay_samples"):
        sampled_loop_matrix((pid.A, pid.B, pid.C, pid.D), pid.inputs, x_H=0.4, T=pid.T, delay_samples=True + 1)
