"""Tests of D-K iteration and the rational D-scale fit."""

from __future__ import annotations

import control
import numpy as np
import pytest

from gantry.bench.ems import EMS_STRUCTURE, ems_generalized_plant
from gantry.errors import ConfigError, DimensionError
from gantry.robustness.dk import dk_iteration, fit_d_scale
from gantry.systems.freqresp import freqresp
from gantry.robustness.uncertainty import BlockStructure, complex_scalar


@pytest.mark.parametrize("zeros, poles, gain", [([2.0], [50.0], 3.0), ([1.0, 30.0], [5.0, 400.0], 0.2)])
def test_fit_recovers_known_rational_scale(zeros, poles, gain):
    # analytic reference: samples of a known stable minimum-phase d(s) are fitted exactly
    w = np.logspace(-2, 4, 80)
    s = 1j * w
    d = gain * np.prod([(s + z) for z in zeros], axis=0) / np.prod([(s + p) for p in poles], axis=0)
    f = fit_d_scale(w, np.abs(d), order=len(zeros))
    assert f.rms_log_error < 1e-4
    got = np.abs(freqresp(f.sys, w)[:, 0, 0])
    assert np.allclose(got, np.abs(d), rtol=1e-3)
    assert np.all(np.real(control.poles(f.sys)) < 0) and np.all(np.real(control.zeros(f.sys)) < 0)


def test_fit_order_zero_is_geometric_mean():
    f = fit_d_scale(np.array([1.0, 10.0]), np.array([2.0, 8.0]), order=0)
    assert float(f.sys.D[0, 0]) == pytest.approx(4.0)


def test_dk_on_ems_reaches_robust_performance():
    # Sec. 3.1.4: D-K iteration brings the mu peak of the EMS loop below 1 (the text's K2 (3.30));
    # and mu <= gamma of each K step (mu <= sigma(D F D^-1), (2.42))
    P = ems_generalized_plant()
    r = dk_iteration(P, EMS_STRUCTURE, omega=np.logspace(-2, 4, 100), d_order=2, max_iter=2)
    h = r.history
    assert h[0].mu_peak > 1.0            # plain H-inf design: no robust performance (as K1)
    assert r.mu.peak_upper < 1.0         # after D-K: robust performance (as K2)
    assert h[-1].mu_peak < h[0].mu_peak
    for it in h:
        assert it.mu_peak <= it.gamma * (1 + 1e-3)


def test_bad_inputs():
    with pytest.raises(ConfigError, match="order"):
        fit_d_scale(np.ones(20), np.ones(20), order=5)
    with pytest.raises(DimensionError, match="positive"):
        fit_d_scale(np.linspace(0, 1, 20), np.ones(20), order=1)
    P = ems_generalized_plant()
    with pytest.raises(DimensionError, match="structure"):
        dk_iteration(P, BlockStructure.of(complex_scalar("a")), omega=[1.0])
    with pytest.raises(ConfigError, match="repeated"):
        dk_iteration(P, BlockStructure.of(complex_scalar("a", 2)), omega=[1.0])
