"""Tests of the closed-loop simulator (gantry.simulation).

References: the model's own eigenvalue problem (gantry.model.beam), Table 2.2
(thesis fixture), an exact ZOH-discretized linear closed loop built
independently from the design-model loop of gantry.blocks.loop, an explicit RK4 run of the
same model (second integrator), and the interpolation formula (4.28).
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from gantry.errors import ConfigError, GantryWarning, SimulationError
from gantry.motion.profile import head_profile, jerk_limited_profile, thesis_profile
from gantry.params import PROTOTYPE
from gantry.simulation import (DiscreteLTI, FrictionSplit, ModelTerms, Scenario, ScheduledGrid, simulate,
                               simulate_many)
from gantry.simulation import kernel_setup
from gantry.simulation.baseline import baseline_pid
from gantry.simulation.controller import zoh


@pytest.fixture(scope="module")
def pid():
    return baseline_pid()


def _free_frequency(res) -> float:
    """Dominant angular frequency of y_T - y_J (Hann window, zero-padded FFT)."""
    d = res["y_T"] - res["y_J"]
    d = d - d.mean()
    nfft = 1 << 21
    sp = np.abs(np.fft.rfft(d * np.hanning(d.size), nfft))
    w = 2 * np.pi * np.fft.rfftfreq(nfft, res.t[1] - res.t[0])
    return float(w[1 + np.argmax(sp[1:])])


def _free(params, x_H):
    sc = Scenario(name="free", beam_profile=None, horizon=0.3, controller=None, head_fixed=x_H,
                  actuator="ideal", friction=FrictionSplit.off(), quantize=False, initial_tip_impulse=1e-3)
    return simulate(sc, params=params)


@pytest.mark.parametrize("x_H", [0.2, 0.6])
def test_free_response_first_bending_frequency_matches_model(x_H):
    # reference: generalized eigenproblem K v = w^2 M(x_H) v of (2.17) (gantry.model)
    from gantry.model.beam import lpv_beam

    w_model = lpv_beam(PROTOTYPE).bending_frequencies(x_H)[0]
    assert _free_frequency(_free(PROTOTYPE, x_H)) == pytest.approx(w_model, rel=0.01)


def test_free_response_without_head_mass_is_table_2_2(thesis):
    # reference: Table 2.2, omega_1 = 579.41 rad/s (beam with joint mass only)
    params = dataclasses.replace(PROTOTYPE, head=dataclasses.replace(PROTOTYPE.head, M_H=0.0))
    w_sim = _free_frequency(_free(params, 0.4))
    assert w_sim == pytest.approx(thesis["table_2_2"]["omega"][1], rel=0.01)


def _linear_reference(res, ctrl, x_H):
    """Exact ZOH closed loop of the design-model loop (ideal actuator + 12th-order beam), no friction."""
    from gantry.blocks.loop import loop_model

    P = loop_model(PROTOTYPE, x_H=x_H, N=5, outputs=("joint", "tip"))
    Ad, Bd = zoh(np.asarray(P.A), np.asarray(P.B), PROTOTYPE.sensors.T)
    C = np.asarray(P.C)
    x = np.zeros(Ad.shape[0])
    xi = np.zeros(ctrl.n_states)
    out = np.zeros((res.t.size, 2))
    for k, r in enumerate(res["r"]):
        y = C @ x
        out[k] = y
        yv = np.array([r, r - y[0]])
        u = ctrl.C @ xi + ctrl.D @ yv
        xi = ctrl.A @ xi + ctrl.B @ yv
        x = Ad @ x + Bd @ u
    return out


def test_matches_exact_linear_closed_loop_and_converges_third_order(pid):
    # reference: exact discrete closed loop (matrix exponential) of the linear model
    x_H = 0.3
    errs = []
    for n_sub in (2, 4):
        sc = Scenario(name="lin", beam_profile=thesis_profile(10, "smooth"), horizon=0.1, controller=pid,
                      head_fixed=x_H, actuator="ideal", friction=FrictionSplit.off(), quantize=False,
                      force_limit=False, n_sub=n_sub)
        res = simulate(sc)
        ref = _linear_reference(res, pid, x_H)
        errs.append(max(np.max(np.abs(res["y_J"] - ref[:, 0])), np.max(np.abs(res["y_T"] - ref[:, 1]))))
    assert errs[1] < 1e-6                       # 10 mm move reproduced to < 1 um
    assert errs[0] / errs[1] > 5.0              # ARS(4,4,3): third order (ratio ~8)


def test_baseline_is_linearly_stable_at_every_head_position(pid):
    # reference: spectral radius of the exact discrete closed loop (design-model loop, N = 5)
    from gantry.blocks.loop import loop_model

    for x_H in np.linspace(0.0, 0.8, 9):
        P = loop_model(PROTOTYPE, x_H=float(x_H), N=5)
        Ad, Bd = zoh(np.asarray(P.A), np.asarray(P.B), PROTOTYPE.sensors.T)
        C = np.asarray(P.C)
        Acl = np.block([[Ad - Bd @ pid.D[:, 1:2] @ C, Bd @ pid.C], [-pid.B[:, 1:2] @ C, pid.A]])
        assert np.max(np.abs(np.linalg.eigvals(Acl))) < 1.0


def _settling_triplet(res):
    m = res.metrics
    return [m.joint, m.tip, m.head_y, m.head_x]


@pytest.mark.parametrize("split", [FrictionSplit(), FrictionSplit.rails()], ids=["joint", "rails"])
def test_settling_times_converge_when_halving_h(pid, split):
    # convergence: h = T/2 -> T/4 changes every settling time by < 0.5 ms
    hp = head_profile(x_start=0.2, x_end=0.225)
    out = []
    for n_sub in (2, 4):
        sc = Scenario(name="conv", beam_profile=thesis_profile(25, "smooth"), horizon=0.8, controller=pid,
                      head_profile=hp, friction=split, quantize=False, n_sub=n_sub)
        out.append(_settling_triplet(simulate(sc)))
    n_settled = 0
    for a, b in zip(*out, strict=True):
        assert a.settled == b.settled
        if a.settled:
            n_settled += 1
            assert abs(a.time_ms - b.time_ms) < 0.5
    assert n_settled >= 2


def test_friction_integrator_agrees_with_explicit_rk4(pid, monkeypatch):
    # second algorithm: classical RK4 with friction in the right-hand side and a
    # step small enough for the stiff friction (n_sub = 32) vs ARS(4,4,3), n_sub = 2
    kw = dict(name="rk4", beam_profile=thesis_profile(25, "smooth"), horizon=0.4, controller=pid,
              head_fixed=0.4, friction=FrictionSplit.rails(), quantize=False)
    ref_imex = simulate(Scenario(n_sub=2, **kw))
    monkeypatch.setattr(kernel_setup, "SCHEME", 1)
    ref_rk4 = simulate(Scenario(n_sub=32, **kw))
    # positions agree to a fraction of the encoder quantum (1 um) everywhere
    for name in ("y_J", "y_T"):
        assert np.max(np.abs(ref_imex[name] - ref_rk4[name])) < 0.3e-6, name
    # friction forces agree in the mean; single samples at the stick transition
    # (velocity through the 1e-4 m/s saturation band) may differ by some N
    for name in ("F_f0", "F_fl"):
        assert np.sqrt(np.mean((ref_imex[name] - ref_rk4[name]) ** 2)) < 1.0, name


def test_moving_head_run_reports_everything(pid, thesis):
    hp = head_profile(x_start=0.2, x_end=0.225)
    sc = Scenario(name="moving", beam_profile=thesis_profile(25, "smooth"), horizon=0.8, controller=pid,
                  head_profile=hp)
    res = simulate(sc)
    m = res.metrics
    # the head follows the profile and settles (x-axis controller of HeadAxis)
    assert m.head_x is not None and m.head_x.settled
    assert abs(res["x_H"][-1] - 0.225) < 10e-6
    # measured head position is the quantized true one (1 um)
    assert np.max(np.abs(res["x_H_meas"] - res["x_H"])) <= 0.5e-6 + 1e-12
    # scheduling parameter = measured head position, rate = FIR (3.12) estimate
    np.testing.assert_array_equal(res["theta"], res["x_H_meas"])
    np.testing.assert_array_equal(res["theta_rate"], res["v_H_est"])
    assert m.joint.settled and m.tip.settled
    assert m.joint.time_ms > 1e3 * thesis_profile(25, "smooth").duration
    assert set(res.units) == set(res.signals)


def test_head_x_settling_beside_thesis(pid, thesis):
    # Section 3.6 head motion 0.2 -> 0.6 m; thesis Figure 4.6: 342 ms (experiment, earlier x-axis controller)
    sc = Scenario(name="head", beam_profile=None, horizon=0.5, controller=None, head_profile=head_profile(),
                  actuator="ideal")
    m = simulate(sc).metrics
    assert m.head_x.settled
    # cannot settle before the reference arrives (ideal positioning time 280 ms)
    assert m.head_x.time_ms > 1e3 * head_profile().duration - 10.0
    # thesis Figure 4.6: 342 ms with its earlier (unpublished) x-axis controller; gantry's is its own, so only
    # the order of magnitude is comparable (Table head of report.md): within a factor 1.5
    assert thesis["head_settling_ms_0_4m"] / 1.5 <= m.head_x.time_ms <= 1.5 * thesis["head_settling_ms_0_4m"]


def test_interpolated_gs_with_constant_grid_equals_lti(pid):
    # a ScheduledGrid whose 2q corner matrices are all equal must reproduce the LTI run (4.28)
    q = 5
    grid = ScheduledGrid(theta_grid=np.linspace(0.1, 0.7, q), rate_pair=np.array([-3.5, 3.5]),
                         A=np.broadcast_to(pid.A, (q, 2) + pid.A.shape), B=np.broadcast_to(pid.B, (q, 2) + pid.B.shape),
                         C=np.broadcast_to(pid.C, (q, 2) + pid.C.shape), D=np.broadcast_to(pid.D, (q, 2) + pid.D.shape),
                         T=pid.T, inputs=pid.inputs, name="GS-const")
    kw = dict(beam_profile=thesis_profile(10, "smooth"), horizon=0.15, head_profile=head_profile(x_start=0.2, x_end=0.21))
    a = simulate(Scenario(name="a", controller=pid, **kw))
    b = simulate(Scenario(name="b", controller=grid, **kw))
    np.testing.assert_allclose(a["y_J"], b["y_J"], rtol=0, atol=1e-12)


def test_interpolation_formula_4_28():
    # reference: (4.24)-(4.28) evaluated by hand for matrices linear in theta and rate
    th = np.linspace(0.2, 0.6, 41)
    rate = np.array([-3.5, 3.5])
    A = np.zeros((41, 2, 1, 1))
    for i, t in enumerate(th):
        for j, v in enumerate(rate):
            A[i, j, 0, 0] = 0.5 + 0.3 * t + 0.01 * v
    B = np.ones((41, 2, 1, 2)); C = np.ones((41, 2, 1, 1)); D = np.zeros((41, 2, 1, 2))
    g = ScheduledGrid(th, rate, A, B, C, D, T=1e-4)
    for t, v in ((0.2, -3.5), (0.337, 1.2), (0.6, 3.5), (0.4999, 0.0)):
        Ai, *_ = g.matrices(t, v)
        assert Ai[0, 0] == pytest.approx(0.5 + 0.3 * t + 0.01 * v, abs=1e-12)


def _gs_like(pid, lo=0.2, hi=0.6):
    q = 3
    rep = lambda M: np.broadcast_to(M, (q, 2) + M.shape)  # noqa: E731
    return ScheduledGrid(np.linspace(lo, hi, q), np.array([-3.5, 3.5]), rep(pid.A), rep(pid.B), rep(pid.C),
                         rep(pid.D), T=pid.T, name="GS-test")


def test_bad_input_errors(pid):
    prof = thesis_profile(10, "smooth")
    gs = _gs_like(pid)
    with pytest.raises(SimulationError, match="horizon"):
        simulate(Scenario(name="h", beam_profile=prof, horizon=0.05, controller=pid, head_fixed=0.4))
    with pytest.raises(SimulationError, match="scheduling range"):
        simulate(Scenario(name="s", beam_profile=prof, horizon=0.1, controller=gs, head_fixed=0.7))
    with pytest.raises(SimulationError, match="scheduling range"):
        simulate(Scenario(name="s", beam_profile=prof, horizon=0.3, controller=gs,
                          head_profile=head_profile(x_start=0.1, x_end=0.5)))
    fast = jerk_limited_profile(0.4, v_max=4.0, a_max=60.0, t_r=0.01, start=0.2)
    with pytest.raises(SimulationError, match="rate bound"):
        simulate(Scenario(name="r", beam_profile=prof, horizon=0.3, controller=gs, head_profile=fast))
    with pytest.raises(SimulationError, match="on the beam"):
        simulate(Scenario(name="b", beam_profile=prof, horizon=0.1, controller=pid, head_fixed=0.9))
    with pytest.raises(ConfigError, match="exactly one"):
        Scenario(name="x", beam_profile=prof, horizon=0.1, controller=pid)
    with pytest.raises(ConfigError, match="actuator"):
        Scenario(name="x", beam_profile=prof, horizon=0.1, controller=pid, head_fixed=0.4, actuator="magic")
    slow = DiscreteLTI(pid.A, pid.B, pid.C, pid.D, T=1e-3)
    with pytest.raises(ConfigError, match="sampling time"):
        simulate(Scenario(name="T", beam_profile=prof, horizon=0.1, controller=slow, head_fixed=0.4))


def test_outside_considered_head_range_warns(pid):
    # Section 2.3: considered head positions are [0.2, 0.6] m; an LTI run outside warns
    sc = Scenario(name="w", beam_profile=thesis_profile(10, "smooth"), horizon=0.1, controller=pid, head_fixed=0.7)
    with pytest.warns(GantryWarning, match="considered range"):
        res = simulate(sc)
    assert res.warnings


def test_simulate_many_parallel_equals_sequential(pid):
    scs = [Scenario(name=f"p{x}", beam_profile=thesis_profile(10, "smooth"), horizon=0.1, controller=pid,
                    head_fixed=x) for x in (0.2, 0.6)]
    seq = simulate_many(scs, jobs=1)
    par = simulate_many(scs, jobs=2)
    for a, b in zip(seq, par, strict=True):
        assert a.name == b.name
        np.testing.assert_array_equal(a["y_J"], b["y_J"])


def test_compensated_inner_loop_tracks_ideal_actuator():
    # (3.5) closed around the belt drive should behave like (3.6): compare the
    # belt force with the ideal actuator's output for the same command (no friction)
    c = baseline_pid(feedforward=False)
    kw = dict(beam_profile=thesis_profile(10, "smooth"), horizon=0.08, controller=c, head_fixed=0.4,
              friction=FrictionSplit.off(), quantize=False, force_limit=False)
    ideal = simulate(Scenario(name="i", actuator="ideal", **kw))
    comp = simulate(Scenario(name="c", actuator="compensated", **kw))
    peak = np.max(np.abs(ideal["F_ty"]))
    assert np.max(np.abs(ideal["F_ty"] - comp["F_ty"])) < 0.05 * peak
    assert np.max(np.abs(ideal["y_J"] - comp["y_J"])) < 0.02 * 0.01


def _lti_controller():
    from gantry.designs.lti import design_lti

    return DiscreteLTI.from_object(design_lti().zoh)


@pytest.fixture(scope="module")
def lti_500_moving():
    """Table 4.1, LTI (literal reading of Figure 4.1), 0.5 m smooth move, moving head, 1.5 s, with the
    runner's simulation settings (stiction, half of the friction at each end; docs/simulation.md) under
    which report.md compares with the thesis."""
    from gantry.runner.scenarios import simulation_parameters

    sc = Scenario(name="lti-500-moving", beam_profile=thesis_profile(500, "smooth"), horizon=1.5,
                  controller=_lti_controller(), head_profile=head_profile(), friction=FrictionSplit.rails())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GantryWarning)
        return simulate(sc, params=simulation_parameters(PROTOTYPE, "stiction")).metrics


def test_lti_smooth_500_moving_head_settles(lti_500_moving, thesis):
    # Table 4.1, LTI, moving head: thesis (experiment) 372 / 371 ms; simulated within 10 % (README,
    # docs/lti_design.md: the literal reading settles 5 % later than the prototype)
    # (tip: the thesis's method, the steady tip-joint offset removed, Section 4.1.3)
    m = lti_500_moving
    tip = m.tip_offset_removed
    assert m.joint.settled and tip.settled
    # horizon 1.5 s: the error must stay in the corridor for >= 0.3 s after settling
    assert m.joint.margin_ms > 300.0 and tip.margin_ms > 300.0
    assert m.joint.time_ms > 1e3 * thesis_profile(500, "smooth").duration - 10.0
    j, t = thesis["table_4_1"]["LTI"]["moving"]
    assert m.joint.time_ms == pytest.approx(j, rel=0.10)
    assert tip.time_ms == pytest.approx(t, rel=0.10)


@pytest.mark.xfail(strict=True, reason="peak error 29.8 mm against the thesis's about 17.5 mm (Section 4.3): the "
                                       "literal Figure 4.1 reading (gamma 2.97) is softer than the thesis's "
                                       "controller; LTI-1.67 gives 18.0 mm (report.md, Table 4.1)")
def test_lti_500_moving_peak_error_beside_thesis(lti_500_moving):
    # the thesis gives the peak error only in the text ("about 17.5 mm", Section 4.3)
    assert 1e3 * lti_500_moving.peak_error_motion == pytest.approx(17.5, rel=0.15)


def test_response_figures_render(pid, tmp_path):
    from gantry.reports.canvas import save_figure
    from gantry.reports.responses import error_zoom_figure, overview_figure

    res = simulate(Scenario(name="fig", beam_profile=thesis_profile(10, "smooth"), horizon=0.12,
                            controller=pid, head_fixed=0.4))
    p1 = save_figure(overview_figure(res), tmp_path / "overview.png", dpi=40)
    p2 = save_figure(error_zoom_figure([res, res], labels=["a", "b"]), tmp_path / "zoom.png", dpi=40)
    assert p1.stat().st_size > 1000 and p2.stat().st_size > 1000


def test_mass_matrix_follows_the_moving_head():
    # M(x_H(t)) is evaluated at the actual head position: after the head has moved
    # 0.2 -> 0.6 m the free beam rings at the x_H = 0.6 frequency of the model
    # (eigenproblem of (2.17)), not at the x_H = 0.2 one.
    from gantry.model.beam import lpv_beam

    sc = Scenario(name="free-moving", beam_profile=None, horizon=0.9, controller=None, head_profile=head_profile(),
                  actuator="ideal", friction=FrictionSplit.off(), quantize=False, initial_tip_impulse=1e-3)
    res = simulate(sc)
    late = res.t >= 0.4
    part = dataclasses.replace(res, t=res.t[late], signals={k: v[late] for k, v in res.signals.items()})
    w = lpv_beam(PROTOTYPE).bending_frequencies
    assert _free_frequency(part) == pytest.approx(w(0.6)[0], rel=0.01)
    assert abs(_free_frequency(part) - w(0.2)[0]) > 0.1 * w(0.2)[0]


def test_motion_from_a_nonzero_start(pid):
    # initial state of Section 4.1.2: at rest at y_J = r(t0) with u_K(t0) = 0; the
    # response is then translation invariant (same errors as a move starting at 0)
    runs = []
    for start in (0.0, 0.25):
        prof = jerk_limited_profile(0.01, v_max=0.3, a_max=12.5, t_r=0.015, start=start)
        runs.append(simulate(Scenario(name="offset", beam_profile=prof, horizon=0.1, controller=pid,
                                      head_fixed=0.4, quantize=False)))
    assert runs[1]["y_J"][0] == pytest.approx(0.25, abs=1e-12)
    assert abs(runs[1]["u_K"][0]) < 1e-3
    np.testing.assert_allclose(runs[1]["e_J"], runs[0]["e_J"], rtol=0, atol=1e-9)


def test_adapter_for_interpolated_controller_objects(pid):
    # an object shaped like gantry.controllers.interpolation's controller (grid arrays,
    # rate bounds, input names) is wrapped into a ScheduledGrid without copying semantics
    from types import SimpleNamespace

    from gantry.simulation.controller import as_position_controller

    q = 3
    rep = lambda M: np.broadcast_to(M, (q, 2) + M.shape).copy()  # noqa: E731
    obj = SimpleNamespace(theta_grid=np.linspace(0.2, 0.6, q), rate_bounds=(-3.5, 3.5), A=rep(pid.A),
                          B=rep(pid.B), C=rep(pid.C)[:, :, 0, :], D=rep(pid.D)[:, :, 0, :], T=pid.T,
                          input_names=("r", "e_J"), name="GS-obj")
    ctrl = as_position_controller(obj)
    assert isinstance(ctrl, ScheduledGrid) and ctrl.name == "GS-obj" and ctrl.inputs == ("r", "e_J")
    np.testing.assert_array_equal(ctrl.C[1, 0], pid.C)
    with pytest.raises(ConfigError, match="not a position controller"):
        as_position_controller(object())


def test_too_coarse_internal_step_rejected(pid):
    # a stiffer beam (75 % mass, same I_z: omega_5 ~ 31500 rad/s) needs n_sub >= 3
    params = PROTOTYPE.with_beam(rho_A=0.75 * PROTOTYPE.beam.rho_A)
    sc = Scenario(name="stiff", beam_profile=thesis_profile(10, "smooth"), horizon=0.1, controller=pid,
                  head_fixed=0.4, n_sub=2)
    with pytest.raises(ConfigError, match="'n_sub' parameter must be >= 3"):
        simulate(sc, params=params)
    res = simulate(dataclasses.replace(sc, n_sub=3), params=params)
    assert res.metrics.peak_force > 0


def test_interpolated_controller_of_the_gs_module_matches_4_28():
    # the simulator's ScheduledGrid made from the GS module's controller object reproduces its matrices
    # (the formula (4.24)-(4.28) itself, gantry.systems.grid, is checked by hand in tests/test_interpolation.py)
    from gantry.controllers import interpolation as interp
    from gantry.simulation.controller import as_position_controller

    def fn(th, thd):  # a continuous controller whose matrices depend on (theta, theta_dot)
        A = np.array([[-100.0 - 50 * th, 1.0], [0.0, -300.0 + 10 * thd]])
        B = np.array([[1.0, 2.0 + th], [0.5, -1.0]])
        C = np.array([[1e4 * (1 + th), -3e3]])
        D = np.array([[0.0, 1e5 * (1 + 0.1 * thd)]])
        return A, B, C, D

    ic = interp.build_interpolated_controller(fn, theta_grid=np.linspace(0.2, 0.6, 41), rate_bounds=(-3.5, 3.5),
                                              T=1e-4, input_names=("r", "e_J"))
    sg = as_position_controller(ic)
    assert isinstance(sg, ScheduledGrid)
    rng = np.random.default_rng(3)
    for th, thd in zip(rng.uniform(0.2, 0.6, 20), rng.uniform(-3.5, 3.5, 20), strict=True):
        for mine, theirs in zip(sg.matrices(th, thd), ic.matrices(th, thd), strict=True):
            np.testing.assert_allclose(mine, theirs, rtol=1e-12, atol=1e-12)


def test_simulating_an_interpolated_controller_object(pid):
    # the GS module's controller object goes straight into a Scenario; constant matrices -> LTI result
    from gantry.controllers import interpolation as interp

    ic = interp.build_interpolated_controller(lambda th, thd: (pid.A, pid.B, pid.C, pid.D),
                                              theta_grid=np.linspace(0.2, 0.6, 5), rate_bounds=(-3.5, 3.5),
                                              T=pid.T, method="continuous", input_names=("r", "e_J"))
    kw = dict(beam_profile=thesis_profile(10, "smooth"), horizon=0.15, head_profile=head_profile(x_start=0.2, x_end=0.21))
    a = simulate(Scenario(name="lti", controller=pid, **kw))
    b = simulate(Scenario(name="gs", controller=ic, **kw))
    np.testing.assert_allclose(a["y_J"], b["y_J"], rtol=0, atol=1e-12)
    assert b.metrics.schedule_clamped_samples == 0


def test_tip_offset_removal_metric(pid):
    # Section 4.1.3: a steady tip-joint offset is removed before judging the tip; with
    # friction at the tip (rails split) the model holds the beam bent
    sc = Scenario(name="off", beam_profile=thesis_profile(25, "smooth"), horizon=0.8, controller=pid,
                  head_fixed=0.4, friction=FrictionSplit.rails())
    res = simulate(sc)
    m = res.metrics
    last = res.t >= res.t[-1] - 0.05
    assert m.tip_offset == pytest.approx(np.mean(res["y_T"][last] - res["y_J"][last]))
    assert m.tip_offset_removed is not None
    d = m.as_dict()
    assert d["tip_offset_um"] == pytest.approx(1e6 * m.tip_offset)


def test_stiction_holds_the_stopped_beam_the_thesis_slope_lets_it_creep():
    # docs/simulation.md "Friction model": with the implicit friction stage, sat_slope = 1e8 s/m
    # (the runner's friction_model "stiction") is Coulomb stiction; with the thesis's 1e4 s/m a
    # stopped beam creeps at ~F / (F_c 1e4) under the controller's holding force
    from gantry.runner.scenarios import STICTION_SAT_SLOPE, simulation_parameters

    ctrl = _lti_controller()
    assert simulation_parameters(PROTOTYPE, "thesis") is PROTOTYPE
    stick = simulation_parameters(PROTOTYPE, "stiction")
    assert stick.friction.sat_slope == STICTION_SAT_SLOPE == 1e8 and PROTOTYPE.friction.sat_slope == 1e4
    sc = Scenario(name="creep", beam_profile=thesis_profile(500, "smooth"), horizon=1.5, controller=ctrl,
                  head_fixed=0.4, friction=FrictionSplit.rails())
    drift = {}
    for label, p in (("thesis", PROTOTYPE), ("stiction", stick)):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", GantryWarning)
            res = simulate(sc, params=p)
        k0, k1 = np.searchsorted(res.t, [1.0, 1.5 - 1e-9])
        drift[label] = abs(res["y_J"][k1] - res["y_J"][k0])
        held = np.abs(res["u_K"][k0:k1]).max()
        assert held > 1.0    # the controller still pushes against friction after the move
    assert drift["stiction"] < 1e-7        # stuck: < 0.1 um in 0.5 s
    assert drift["thesis"] > 1e-6          # creeps: > 1 um in 0.5 s


def _varying_grid(pid, q: int = 9) -> ScheduledGrid:
    """A GS-like grid (4.23) whose matrices change with theta and rate: the PID plus stable extra
    states whose poles and couplings depend on both, so the interpolation (4.28) really acts."""
    nk, extra = pid.n_states, 3
    th = np.linspace(0.2, 0.6, q)
    n = nk + extra
    A = np.zeros((q, 2, n, n)); B = np.zeros((q, 2, n, 2)); C = np.zeros((q, 2, 1, n)); D = np.zeros((q, 2, 1, 2))
    for i, t in enumerate(th):
        for j in range(2):
            A[i, j, :nk, :nk] = pid.A
            A[i, j, nk:, nk:] = np.diag([0.5, 0.7, 0.9]) * (1.0 + 0.05 * t + 0.01 * j)
            B[i, j, :nk] = pid.B
            B[i, j, nk:] = 1e-3 * (1.0 + t)
            C[i, j, 0, :nk] = pid.C[0]
            C[i, j, 0, nk:] = 0.1 * (t - 0.4) + 0.02 * j
            D[i, j] = pid.D
    return ScheduledGrid(th, np.array([-3.5, 3.5]), A, B, C, D, T=pid.T, name="GS-varying")


STICTION = dataclasses.replace(PROTOTYPE, friction=dataclasses.replace(PROTOTYPE.friction, sat_slope=1e8))


@pytest.mark.parametrize("case", ["gs-moving-rails-stiction", "lti-fixed-bang-bang", "ideal-moving-impulse",
                                  "lti-moving-model-terms"])
def test_fused_kernel_equals_the_reference_kernel(pid, case):
    # reference: the previous kernel (gantry.simulation._kernel_reference), which reads W(x_H) and the
    # Sherman-Morrison data from stage tables built in numpy; the fused kernel evaluates them itself
    # (round-off differs in the last bits: numpy's pow and BLAS dot products).
    if case == "gs-moving-rails-stiction":
        params = STICTION
        sc = Scenario(name=case, beam_profile=thesis_profile(500, "smooth"), horizon=0.9,
                      controller=_varying_grid(pid), head_profile=head_profile(), friction=FrictionSplit.rails())
    elif case == "lti-fixed-bang-bang":
        params = PROTOTYPE
        sc = Scenario(name=case, beam_profile=thesis_profile(25, "bang-bang"), horizon=0.6, controller=pid,
                      head_fixed=0.4)
    elif case == "lti-moving-model-terms":
        # every optional unmodelled term on (issue 27, item 5)
        params = STICTION
        sc = Scenario(name=case, beam_profile=thesis_profile(50, "bang-bang"), horizon=0.6, controller=pid,
                      head_profile=head_profile(x_start=0.2, x_end=0.3),
                      model_terms=ModelTerms(current_loop_tau=5e-4, belt_stiffness_change=0.4, joint_clearance=3e-5))
    else:
        params = PROTOTYPE
        sc = Scenario(name=case, beam_profile=thesis_profile(25, "smooth"), horizon=0.6, controller=pid,
                      head_profile=head_profile(x_start=0.2, x_end=0.225), actuator="ideal",
                      initial_tip_impulse=1e-3, friction=FrictionSplit(joint_fraction=0.8))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GantryWarning)
        fused = simulate(sc, params=params)
        ref = simulate(sc, params=params, kernel="reference")
    assert fused.info["kernel"] == "fused" and ref.info["kernel"] == "reference"
    assert set(fused.signals) == set(ref.signals)
    for name, b in ref.signals.items():
        a = fused[name]
        scale = float(np.max(np.abs(b)))
        # friction forces: the saturated sign function (slope up to 1e8 s/m) turns velocity round-off
        # (~1e-17 m/s) into ~1e-7 N, so they are compared at 1e-7 of their peak
        rtol = 1e-7 if name in ("F_f0", "F_fl") else 1e-9
        assert np.max(np.abs(a - b)) <= rtol * scale, name
    for part in ("joint", "tip", "head_y", "head_x", "tip_offset_removed", "head_y_offset_removed"):
        sa, sb = getattr(fused.metrics, part), getattr(ref.metrics, part)
        if sb is None:
            assert sa is None
            continue
        assert sa.settled == sb.settled, part
        if sb.time_ms is not None:
            assert abs(sa.time_ms - sb.time_ms) <= 0.01, part
    assert fused.metrics.limit_samples == ref.metrics.limit_samples


def test_unknown_kernel_is_rejected(pid):
    from gantry.errors import ParameterError

    sc = Scenario(name="k", beam_profile=thesis_profile(10, "smooth"), horizon=0.1, controller=pid, head_fixed=0.4)
    with pytest.raises(ParameterError, match="kernel"):
        simulate(sc, kernel="fast")
