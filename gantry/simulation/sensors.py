"""Encoder quantization (Section 2.3): linear 1 um, rotary 2*pi/40 mrad.

The thesis gives only the resolutions. gantry models each encoder as an ideal
mid-tread quantizer, ``x_meas = quantum * round(x / quantum)`` (no noise, no
delay, which matches "virtually no noise present", Section 3.4). The
quantization error is therefore bounded by half a quantum. A quantum of zero
disables quantization.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gantry._validate import require_nonnegative
from gantry.params import PROTOTYPE, SensorParameters


def quantize(x: np.ndarray | float, quantum: float) -> np.ndarray | float:
    """Ideal mid-tread encoder reading of ``x`` with resolution ``quantum``.

    Parameters
    ----------
    x : float or ndarray
        True position (linear [m] or angular [rad]).
    quantum : float
        Encoder resolution (Section 2.3); 0 means an exact sensor.

    Returns
    -------
    float or ndarray
        ``quantum * round(x / quantum)``.
    """
    quantum = require_nonnegative("quantum", quantum)
    if quantum == 0.0:
        return x
    return quantum * np.round(np.asarray(x, dtype=float) / quantum) if np.ndim(x) else \
        quantum * float(np.round(float(x) / quantum))


@dataclass(frozen=True)
class EncoderSet:
    """Resolutions of the encoders used in the simulation (Section 2.3).

    Attributes
    ----------
    linear : float
        Joint, tip and head linear encoders [m] (thesis: 1 um).
    rotary : float
        y-axis motor shaft encoder [rad] (thesis: 2*pi/40 mrad).
    """

    linear: float
    rotary: float

    @classmethod
    def from_params(cls, sensors: SensorParameters = PROTOTYPE.sensors) -> "EncoderSet":
        """Resolutions from :class:`gantry.params.SensorParameters`."""
        return cls(linear=sensors.linear_resolution, rotary=sensors.rotary_resolution)

    @classmethod
    def exact(cls) -> "EncoderSet":
        """Unquantized sensors (for convergence studies and comparisons)."""
        return cls(linear=0.0, rotary=0.0)
