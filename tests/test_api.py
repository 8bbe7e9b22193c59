"""The public API (gantry.api): load_experiment, design, simulate, load_design, and the controller type's
``to_statespace`` / ``at`` / ``grid``, against independent references (the thesis's gamma, python-control's
discretization, the analytic value of the interpolation (4.28) at a cell centre)."""

from __future__ import annotations

import subprocess
import sys
from dataclasses import replace

import control
import numpy as np
import pytest

import gantry
from gantry.errors import ConfigError

from stored_designs import relative_response_error as _rel


def test_import_gantry_is_cheap_and_lazy():
    # the public names are attributes of the package, but none of the heavy modules loads with `import gantry`
    code = ("import sys, gantry; heavy = [m for m in ('control', 'cvxpy', 'numba', 'scipy', 'gantry.api') "
            "if m in sys.modules]; print(heavy, sorted(n for n in gantry.__all__ if not n.startswith('_')))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == ("[] ['Scenario', 'StoredDesign', 'design', 'export_design', 'load_design', "
                           "'load_experiment', 'scenario', 'simulate']")
    with pytest.raises(AttributeError, match="no attribute 'nothing'"):
        gantry.nothing  # noqa: B018


def test_design_reaches_the_thesis_gamma(lti_design, thesis):
    # Section 4.1.2: gamma = 1.67 with the reading that penalizes q_flex (docs/lti_design.md)
    assert lti_design.path is None and lti_design.id == "LTI-1.67" and lti_design.kind == "LTI"
    assert lti_design.gamma == pytest.approx(thesis["designs"]["LTI"]["gamma"], rel=0.01)
    assert lti_design.record["closed_loop_stable"] is True


def test_to_statespace_names_and_matches_python_control_discretization(lti_design):
    sd = lti_design.to_statespace()
    sc = lti_design.to_statespace("cont")
    assert (sd.input_labels, sd.output_labels, sd.dt, sc.dt) == (["r", "e_J"], ["u_K"], 1e-4, 0)
    assert sd.name == "LTI-1_67" and sd.nstates == lti_design.arrays["zoh_A"].shape[0]
    # the stored ZOH matrices (3.14) against python-control's sample_system of the stored continuous controller
    assert _rel(sd, control.sample_system(sc, 1e-4, "zoh")) < 1e-9
    assert _rel(lti_design.to_statespace("tustin"), control.sample_system(sc, 1e-4, "tustin")) < 1e-9
    # an LTI controller is the same at every head position
    assert _rel(lti_design.at(0.25, 1.0), sd) == 0.0


def test_lti_has_no_grid_and_bad_method_is_named(lti_design):
    with pytest.raises(ConfigError, match="LTI-1.67 is LTI: it has no controller grid"):
        lti_design.grid()
    with pytest.raises(ConfigError, match=r"method 'foh' .*allowed: \['zoh', 'tustin', 'cont'\]"):
        lti_design.to_statespace("foh")


def test_gs_at_grid_point_and_cell_centre(gs_design):
    g = gs_design.grid()
    th, rt = gs_design.arrays["theta_grid"], gs_design.arrays["rate_pair"]
    assert g.names == ("x_H", "x_H_dot") and g.shape == (th.size, 2) and len(g) == 2 * th.size
    assert g.parameter("x_H").rate_bounds == (-3.5, 3.5)
    K13 = g.at(x_H=th[1], x_H_dot=rt[1])
    assert K13.name == "GS-test_1_1" and K13.input_labels == ["r", "e_J"] and K13.dt == 1e-4
    np.testing.assert_array_equal(K13.A, gs_design.arrays["zoh_A"][1, 1])
    assert _rel(gs_design.at(th[1], rt[1]), K13) < 1e-12
    # (4.28) at eta = eta_d = 1/2 is the mean of the four corner controllers' matrices
    mid = gs_design.at(0.5 * (th[1] + th[2]), 0.0, method="cont")
    corners = [gs_design.arrays[f"cont_{m}"][1:3] for m in "ABCD"]
    for M, corner in zip((mid.A, mid.B, mid.C, mid.D), corners, strict=True):
        np.testing.assert_allclose(M, corner.mean(axis=(0, 1)), rtol=1e-12, atol=1e-9)
    assert mid.dt == 0


@pytest.mark.parametrize("call, match", [
    (lambda K: K.to_statespace(), r"gain-scheduled: give the head position.*x_H in \[0.2, 0.6\] m"),
    (lambda K: K.at(0.65), r"x_H = 0.65 is outside the controller grid \[0.2, 0.6\]"),
    (lambda K: K.at(0.4, -4.0), r"x_H_dot = -4.0 is outside the controller grid \[-3.5, 3.5\]"),
    (lambda K: K.at(float("nan")), r"x_H = nan is outside"),
])
def test_gs_refuses_points_off_its_grid(gs_design, call, match):
    with pytest.raises(ConfigError, match=match):
        call(gs_design)


def test_simulate_takes_a_design_and_the_experiments_friction(lti_design):
    from gantry.motion.profile import thesis_profile
    from gantry.runner.scenarios import STICTION_SAT_SLOPE
    from gantry.params import PROTOTYPE
    from gantry.simulation import simulate as core_simulate

    sc = gantry.Scenario(name="api", beam_profile=thesis_profile(10, "smooth"), horizon=0.3, controller=lti_design,
                         head_fixed=0.4)
    res = gantry.simulate(sc)
    # the same run through the simulator with the design's simulator controller and the stiction slope
    stiction = replace(PROTOTYPE, friction=replace(PROTOTYPE.friction, sat_slope=STICTION_SAT_SLOPE))
    ref = core_simulate(replace(sc, controller=lti_design.position_controller()), params=stiction)
    np.testing.assert_array_equal(res.signals["y_J"], ref.signals["y_J"])
    thesis_friction = gantry.simulate(sc, friction_model="thesis")
    assert not np.array_equal(thesis_friction.signals["y_J"], ref.signals["y_J"])
    assert res.metrics.joint.settled
    with pytest.raises(ConfigError, match=r"'friction_model' parameter must be one of \['stiction', 'thesis'\]"):
        gantry.simulate(sc, friction_model="coulomb")


def test_a_scripted_run_gives_the_clis_number_to_the_last_digit(tmp_path):
    # issue 27, item 6: gantry.scenario is the runner's own scenario builder, so a script that loads the
    # CLI's stored design and simulates the same move gets the CLI's settling time bit for bit
    import json

    from small_experiments import small_lti
    from typer.testing import CliRunner

    from cli.main import app
    from gantry.motion.profile import head_profile, thesis_profile

    (tmp_path / "sc.yaml").write_text(small_lti("sc", (10,), horizon=0.3))
    res = CliRunner().invoke(app, ["run", str(tmp_path / "sc.yaml"), "--results", str(tmp_path / "r")])
    assert res.exit_code == 0, res.output
    (row,) = json.loads((tmp_path / "r" / "sc" / "scenarios" / "index.json").read_text())
    K = gantry.load_design(tmp_path / "r" / "sc" / "designs" / "LTI")
    exp = gantry.load_experiment(tmp_path / "sc.yaml")
    run = gantry.simulate(gantry.scenario("LTI-10mm-smooth-moving", thesis_profile(10, "smooth"), 0.3, K,
                                          head_profile=head_profile(x_start=0.2, x_end=0.2 + 10 * 1e-3),
                                          simulation=exp.simulation))
    assert run.metrics.joint.time_ms == row["settling"]["joint"]["time_ms"]
    assert run.metrics.tip_offset_removed.time_ms == row["settling"]["tip"]["time_ms"]
    # the bare Scenario's defaults are another run (all friction at the joint, n_sub = 2)
    bare = gantry.simulate(gantry.Scenario(name="bare", beam_profile=thesis_profile(10, "smooth"), horizon=0.3,
                                           controller=K, head_profile=head_profile(x_start=0.2, x_end=0.21)))
    assert bare.metrics.joint.time_ms != row["settling"]["joint"]["time_ms"]
