"""The beam block: the LPV beam (2.17)/(2.22) frozen at a head position x_H, with named ports.

Ports
-----
inputs : ``F_0`` (force at the joint), ``F_l`` (at the tip), ``F_H`` (at the head) [N], as selected
outputs : ``y_J``, ``y_T``, ``y_H`` (2.19)-(2.21) and ``v_J``, ``v_T``, ``v_H`` [m, m/s], as selected; with
    ``flexible`` the generalized coordinates ``q1 .. qN`` of the flexible modes (2.11)
states : ``q0 .. qN``, ``dq0 .. dqN``
"""

from __future__ import annotations

from typing import Sequence

import control
import numpy as np

from gantry._validate import require_one_of
from gantry.model.beam import LPVBeam

__all__ = ["beam_block", "FLEXIBLE_READINGS"]

#: Readings of the flexible coordinate q_i in a performance output (docs/lti_design.md): the Galerkin
#: coordinate itself, or c_{i,4} q_i (the k-form of the mode shape (2.8)).
FLEXIBLE_READINGS = ("q1", "q1_k_normalized")


def beam_block(beam: LPVBeam, x_H: float, *, inputs: Sequence[str] = ("joint",),
               outputs: Sequence[str] = ("joint",), flexible: str | None = None, name: str = "beam") -> control.StateSpace:
    """The beam (A_B(x_H), B_B(x_H), C_B) of (2.22) as a named block (module docstring).

    Parameters
    ----------
    beam : LPVBeam
        From :func:`gantry.model.beam.lpv_beam`.
    x_H : float
        Frozen head position [m].
    inputs, outputs : sequence of str
        As :meth:`LPVBeam.state_space` ("joint", "tip", "head"; "joint_velocity", ...).
    flexible : {"q1", "q1_k_normalized"} or None
        Add the flexible coordinates ``q1 .. qN`` as outputs: q_i, or c_{i,4} q_i.
    name : str
    """
    sys = beam.state_space(x_H, inputs=inputs, outputs=outputs)
    if flexible is None:
        return control.ss(sys.A, sys.B, sys.C, sys.D, inputs=list(sys.input_labels), outputs=list(sys.output_labels),
                          states=list(sys.state_labels), name=name)
    require_one_of("flexible", flexible, FLEXIBLE_READINGS)
    N, n = beam.N, 2 * (beam.N + 1)
    rows = np.zeros((N, n))
    for i in range(1, N + 1):
        rows[i - 1, i] = beam.modes.c[i, 3] if flexible == "q1_k_normalized" else 1.0
    C = np.vstack([np.asarray(sys.C), rows])
    D = np.vstack([np.asarray(sys.D), np.zeros((N, sys.ninputs))])
    return control.ss(sys.A, sys.B, C, D, inputs=list(sys.input_labels),
                      outputs=list(sys.output_labels) + [f"q{i}" for i in range(1, N + 1)],
                      states=list(sys.state_labels), name=name)
