"""Stored designs for tests that must not synthesize: a synthetic GS design folder in the stored format.

The controller grid K_{i,j} (4.23) is a 4th-order controller with inputs (r, e_J) whose poles and gains
vary smoothly with the head position and its rate; its discrete matrices come from python-control's
``sample_system`` (an implementation independent of gantry's discretization).
"""

from __future__ import annotations

from pathlib import Path

import control
import numpy as np

from gantry.io.controller_store import save_design

THETA = np.linspace(0.2, 0.6, 5)
RATES = np.array([-3.5, 3.5])
T = 1e-4
#: 50 frequencies up to 0.9 x the Nyquist frequency at 10 kHz [rad/s].
OMEGA = np.logspace(0, np.log10(0.9 * np.pi / T), 50)


def _continuous(x_H: float, rate: float) -> tuple[np.ndarray, ...]:
    w = 300.0 * (1.0 + x_H)                       # a lightly damped pair moving with x_H
    A = np.array([[0.0, 1.0, 0.0, 0.0],
                  [-w ** 2, -0.4 * w, 50.0 * rate, 0.0],
                  [0.0, 0.0, -800.0 - 100.0 * x_H, 10.0],
                  [0.0, 0.0, 0.0, -2.0]])
    B = np.array([[0.0, 0.0], [1.0, -1.0 - x_H], [0.5, 2.0], [0.0, 1.0]])
    C = np.array([[1e4 * (1 + 0.2 * rate), 20.0, -3e2, 5e3 * x_H]])
    D = np.array([[0.0, 1e2 * (1 + x_H)]])
    return A, B, C, D


def gs_arrays() -> dict[str, np.ndarray]:
    """The stored arrays: ``cont_*``, ``zoh_*``, ``tustin_*`` on the (q, 2) grid, ``theta_grid``, ``rate_pair``."""
    out: dict[str, list] = {f"{p}_{m}": [] for p in ("cont", "zoh", "tustin") for m in "ABCD"}
    for th in THETA:
        rows: dict[str, list] = {k: [] for k in out}
        for rt in RATES:
            mats = _continuous(float(th), float(rt))
            sysc = control.ss(*mats)
            for p, sys in (("cont", sysc), ("zoh", control.sample_system(sysc, T, "zoh")),
                           ("tustin", control.sample_system(sysc, T, "tustin"))):
                for m in "ABCD":
                    rows[f"{p}_{m}"].append(np.asarray(getattr(sys, m), dtype=float))
        for k in out:
            out[k].append(rows[k])
    arrays = {k: np.array(v) for k, v in out.items()}
    arrays.update(theta_grid=THETA.copy(), rate_pair=RATES.copy())
    return arrays


def save_gs_design(folder: Path, design_id: str = "GS-test") -> Path:
    """Write the synthetic GS design to ``folder`` (the stored format, with hashes)."""
    record = {"id": design_id, "kind": "GS", "type": "GS2", "inputs": ["r", "e_J"], "outputs": ["u_K"], "T": T,
              "gamma": 4.2, "dense_max_eig": -1e-6, "frozen_norm_max": 4.1, "solver_status": "optimal",
              "sampled_max_spectral_radius": 0.9999, "closed_loop_stable": True}
    return save_design(folder, record, gs_arrays())


def relative_response_error(a: control.StateSpace, b: control.StateSpace, omega: np.ndarray = OMEGA) -> float:
    """max |H_a(jw) - H_b(jw)| / max |H_b(jw)| over ``omega`` and every input-output pair."""
    Ha = np.asarray(control.frequency_response(a, omega).complex)
    Hb = np.asarray(control.frequency_response(b, omega).complex)
    return float(np.max(np.abs(Ha - Hb)) / np.max(np.abs(Hb)))
