"""Tests of gantry.analysis.settling against analytic signals."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gantry.analysis.settling import SettlingResult, settling_time
from gantry.errors import DimensionError, ParameterError, SimulationError


def test_exponential_decay_matches_tau_ln_A_over_tol():
    # analytic: |A e^{-t/tau}| = tol at t = tau ln(A / tol)
    A, tau, tol = 1e-3, 0.02, 10e-6
    t = np.linspace(0.0, 0.3, 30001)
    res = settling_time(t, A * np.exp(-t / tau), tol=tol)
    assert res.settled
    assert res.time_ms == pytest.approx(1e3 * tau * math.log(A / tol), abs=1e-3)


def test_damped_oscillation_last_exit_of_envelope_peaks():
    # analytic: e = A e^{-sigma t} cos(w t); the last exit happens near the last
    # extremum whose envelope value exceeds tol, i.e. within half a period
    # after the envelope crossing t_env = ln(A/tol)/sigma, and not before
    # the last extremum above tol.
    A, sigma, w, tol = 1e-3, 20.0, 2 * math.pi * 50, 10e-6
    t = np.linspace(0.0, 0.5, 500001)
    e = A * np.exp(-sigma * t) * np.cos(w * t)
    res = settling_time(t, e, tol=tol)
    t_env = math.log(A / tol) / sigma
    assert res.settled
    assert t_env - math.pi / w <= res.time_ms / 1e3 <= t_env
    # the signal stays in the corridor after the reported instant
    after = t > res.time_ms / 1e3 + 1e-6
    assert np.all(np.abs(e[after]) <= tol)
    # and is outside just before it
    before = (t < res.time_ms / 1e3) & (t > res.time_ms / 1e3 - 2e-3)
    assert np.any(np.abs(e[before]) > tol)


def test_t0_shifts_the_origin():
    A, tau, tol = 1e-3, 0.02, 10e-6
    t = np.linspace(0.0, 0.3, 30001)
    e = np.where(t < 0.1, A, A * np.exp(-(t - 0.1) / tau))
    res = settling_time(t, e, tol=tol, t0=0.1)
    assert res.time_ms == pytest.approx(1e3 * tau * math.log(A / tol), abs=1e-3)


def test_not_settled_reports_no_number():
    t = np.linspace(0.0, 0.1, 101)
    res = settling_time(t, 1e-3 * np.exp(-t / 0.5))
    assert isinstance(res, SettlingResult)
    assert not res.settled and res.time_ms is None
    assert "end of horizon" in res.reason


def test_never_left_corridor_is_zero():
    t = np.linspace(0.0, 0.1, 101)
    res = settling_time(t, np.full_like(t, 1e-6))
    assert res.settled and res.time_ms == 0.0


@pytest.mark.parametrize("t, e, kw, exc, match", [
    (np.arange(5.0), np.zeros(4), {}, DimensionError, "equal length"),
    (np.array([0.0, 1.0, 1.0]), np.zeros(3), {}, DimensionError, "strictly increasing"),
    (np.arange(3.0), np.zeros(3), {"tol": -1.0}, ParameterError, "'tol'"),
    (np.arange(3.0), np.array([0.0, np.nan, 0.0]), {}, SimulationError, "NaN"),
    (np.arange(3.0), np.zeros(3), {"t0": 5.0}, SimulationError, "after the end"),
])
def test_bad_input(t, e, kw, exc, match):
    with pytest.raises(exc, match=match):
        settling_time(t, e, **kw)


def test_entering_just_before_the_end_is_not_settled():
    """A decay that reaches the corridor 10 ms before the end has not been shown to stay inside."""
    import numpy as np

    from gantry.analysis.settling import settling_time

    t = np.linspace(0.0, 1.0, 10001)
    tau = 0.99 / np.log(100e-6 / 10e-6)          # |e| = 100 um exp(-t/tau) hits 10 um at t = 0.99 s
    e = 100e-6 * np.exp(-t / tau)
    res = settling_time(t, e, tol=10e-6)
    assert not res.settled and res.time_ms is None and "before the end" in res.reason
    res = settling_time(t, e, tol=10e-6, min_margin=0.005)
    assert res.settled and abs(res.time_ms - 990.0) < 0.2  # analytic: tau ln(A/tol)
