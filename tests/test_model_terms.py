"""The optional unmodelled prototype effects (issue 27, item 5; gantry.simulation.scenario.ModelTerms).

References: analytic -- the first-order lag's step response 1 - exp(-t / tau) at the sample times, a
dead zone of width c and a stiffness scaled by (1 + kappa y_J / 0.5 m); the nominal model when every term
is 0 (the same run bit for bit); the experiment's bounds.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from gantry.errors import ConfigError
from gantry.simulation import ModelTerms
from gantry.simulation._kernel import BELT_STROKE, _belt_force, _current_lag


def test_the_current_loop_lag_is_the_first_order_step_response_at_the_samples():
    T, tau = 1e-4, 5e-4
    a = ModelTerms(current_loop_tau=tau).kernel_terms(T)[0]
    u, got = 0.0, []
    for _ in range(20):
        u = _current_lag(a, u, 1.0)
        got.append(u)
    n = np.arange(1, 21)
    np.testing.assert_allclose(got, 1.0 - np.exp(-n * T / tau), rtol=1e-12)
    assert ModelTerms().kernel_terms(T)[0] == 0.0                 # no lag: the command passes unchanged


def test_belt_force_clearance_and_stiffness_along_the_stroke():
    k, r1 = 2.0e6, 0.02
    phi = 1e-3 / r1                                                  # the motor side 1 mm ahead
    assert _belt_force(k, r1, phi, 0.0, 0.0, 0.0) == k * (r1 * phi - 0.0)      # (2.23) exactly
    # a clearance c: no force within +-c/2, then the stretch minus c/2
    assert _belt_force(k, r1, phi, 1e-3 - 1e-5, 0.0, 3e-5) == 0.0
    assert _belt_force(k, r1, phi, 0.0, 0.0, 4e-4) == pytest.approx(k * (1e-3 - 2e-4), rel=1e-12)
    assert _belt_force(k, r1, -phi, 0.0, 0.0, 4e-4) == pytest.approx(-k * (1e-3 - 2e-4), rel=1e-12)
    # kappa: k (1 + kappa y_J / 0.5 m)
    yJ = 0.25
    assert _belt_force(k, r1, (yJ + 1e-3) / r1, yJ, 0.4, 0.0) == pytest.approx(
        k * (1 + 0.4 * yJ / BELT_STROKE) * 1e-3, rel=1e-9)


@pytest.mark.parametrize("field, value", [("current_loop_tau", 3e-3), ("current_loop_tau", -1e-4),
                                          ("belt_stiffness_change", 0.6), ("joint_clearance", 2e-4),
                                          ("joint_clearance", math.nan)])
def test_terms_outside_their_physical_range_are_refused(field, value):
    with pytest.raises(ConfigError, match=field):
        ModelTerms(**{field: value})


def test_the_experiment_field_is_bounded_and_named(tmp_path):
    from typer.testing import CliRunner

    from cli.main import app

    (tmp_path / "x.yaml").write_text("name: x\nsimulation:\n  model_terms: {current_loop_tau_ms: 5}\n")
    res = CliRunner().invoke(app, ["validate", str(tmp_path / "x.yaml")])
    assert res.exit_code == 2
    assert "x.yaml:3: simulation.model_terms.current_loop_tau_ms: must lie in [0, 2] ms" in " ".join(res.output.split())


def test_all_terms_zero_is_the_nominal_model_bit_for_bit():
    # reference: the same scenario without the model_terms field (the default ModelTerms())
    import dataclasses
    import warnings

    from gantry.motion.profile import head_profile, thesis_profile
    from gantry.simulation import Scenario, simulate
    from gantry.simulation.baseline import baseline_pid

    sc = Scenario(name="n", beam_profile=thesis_profile(25, "smooth"), horizon=0.3, controller=baseline_pid(),
                  head_profile=head_profile(x_start=0.2, x_end=0.25))
    explicit = dataclasses.replace(sc, model_terms=ModelTerms(0.0, 0.0, 0.0))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        a, b = simulate(sc), simulate(explicit)
    assert all(np.array_equal(a.signals[k], b.signals[k]) for k in a.signals)
    with_lag = simulate(dataclasses.replace(sc, model_terms=ModelTerms(current_loop_tau=1e-3)))
    assert not np.array_equal(a.signals["y_J"], with_lag.signals["y_J"])   # a term changes the run
