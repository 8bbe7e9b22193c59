"""Tests of the encoder quantization (Section 2.3)."""

from __future__ import annotations

import numpy as np
import pytest

from gantry.errors import ParameterError
from gantry.simulation.sensors import EncoderSet, quantize


def test_resolutions_from_table(thesis):
    enc = EncoderSet.from_params()
    # Section 2.3 / thesis_tables.yaml: 1 um linear, 2 pi / 40 mrad rotary
    assert enc.linear == pytest.approx(thesis["table_2_1"]["sensor_resolution_linear"])
    assert enc.rotary == pytest.approx(thesis["table_2_1"]["sensor_resolution_rotary"], rel=1e-7)


def test_quantization_error_bounded_by_half_quantum():
    x = np.linspace(-1e-3, 1e-3, 10001)
    q = 1e-6
    xq = quantize(x, q)
    assert np.max(np.abs(xq - x)) <= q / 2 + 1e-15
    # readings are integer multiples of the quantum
    np.testing.assert_allclose(xq / q, np.round(xq / q), atol=1e-9)


def test_scalar_and_zero_quantum():
    assert quantize(1.26e-6, 1e-6) == pytest.approx(1e-6)
    assert quantize(1.26e-6, 0.0) == 1.26e-6


def test_negative_quantum_rejected():
    with pytest.raises(ParameterError, match="'quantum'"):
        quantize(1.0, -1e-6)
