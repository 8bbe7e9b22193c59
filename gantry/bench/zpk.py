"""Zeros, poles and gain of SISO systems, root matching, and the transfer-function helpers of the benchmarks."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import control
import numpy as np
from scipy.optimize import linear_sum_assignment

from gantry.systems.freqresp import freqresp

__all__ = ["ZPK", "zpk_of", "match_roots", "tf_ss", "lead_lag"]


@dataclass(frozen=True)
class ZPK:
    """Zeros, poles and gain ``k`` of ``k prod(s - z) / prod(s - p)`` (SISO)."""

    zeros: np.ndarray
    poles: np.ndarray
    gain: float


def zpk_of(sys: control.StateSpace, *, cancel_tol: float = 1e-6) -> ZPK:
    """Zeros, poles and zpk gain of a SISO system (minimal realization first)."""
    sysm = control.minreal(sys, tol=cancel_tol, verbose=False) if sys.nstates else sys
    p = np.asarray(control.poles(sysm), dtype=complex)
    z = np.asarray(control.zeros(sysm), dtype=complex)
    z = z[np.isfinite(z)]
    s0 = 1j * 1.234
    val = complex(freqresp(sysm, [s0.imag])[0, 0, 0])
    k = val * np.prod(s0 - p) / np.prod(s0 - z)
    return ZPK(zeros=z, poles=p, gain=float(k.real))


def match_roots(computed: Sequence[complex], reference: Sequence[complex]) -> tuple[np.ndarray, np.ndarray]:
    """Pair computed roots with reference roots (min-cost assignment on relative distance).

    Returns (computed_in_reference_order, relative_errors). Extra computed roots are dropped.
    """
    c = np.asarray(computed, dtype=complex)
    r = np.asarray(reference, dtype=complex)
    cost = np.abs(c[:, None] - r[None, :]) / np.maximum(np.abs(r[None, :]), 1e-12)
    ri, ci = linear_sum_assignment(cost.T)
    out = np.empty(r.size, dtype=complex)
    out[ri] = c[ci]
    return out, np.abs(out - r) / np.maximum(np.abs(r), 1e-12)


def tf_ss(num: Sequence[float], den: Sequence[float]) -> control.StateSpace:
    """num(s)/den(s) (coefficients, highest power first) as a StateSpace."""
    return control.ss(control.tf(list(num), list(den)))


def lead_lag(gain: float, zeros_hz_or_rad: Sequence[float], poles: Sequence[float]) -> control.StateSpace:
    """gain * prod(1 + s/z_i) / prod(1 + s/p_i) with corner frequencies in rad/s."""
    num = np.array([gain])
    for z in zeros_hz_or_rad:
        num = np.polymul(num, [1.0 / z, 1.0])
    den = np.array([1.0])
    for p in poles:
        den = np.polymul(den, [1.0 / p, 1.0])
    return tf_ss(num, den)
