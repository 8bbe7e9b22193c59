"""Actuator blocks: the force command u_K to the force on the beam's joint.

Ports
-----
input : ``u_K`` (force command of the position controller) [N] (renamed with ``input``)
output : ``u_B`` (force on the beam) [N] (renamed with ``output``)

* :func:`ideal_actuator_block` -- the compensated actuator as designed, (3.6) = (3.4): states ``xT1, xT2``
  (the Figure 4.1 plant and the GS plants);
* :func:`compensated_actuator_block` -- the inner-loop compensator (3.5) closed around the belt drive
  (2.23)-(2.24) with its rigid load, output the belt force F_t, reduced to its minimal part: the rigid load
  states are unobservable from F_t (a double pole at 0) and are removed, leaving (3.4) and the stable
  cancelled pole at -alpha~ (states ``xT1 .. xT3``).
"""

from __future__ import annotations

import control

from gantry._validate import require_one_of
from gantry.model.transmission import belt_drive, compensated_transmission, ideal_actuator
from gantry.params import GantryParameters
from gantry.systems.connect import ss_block

__all__ = ["ideal_actuator_block", "compensated_actuator_block", "actuator_block", "ACTUATORS"]

#: Actuator models of the linear loops.
ACTUATORS = ("ideal", "compensated")

#: Tolerance of the minimal realization of the compensated transmission.
MINREAL_TOL = 1e-7


def ideal_actuator_block(params: GantryParameters, *, input: str = "u_K", output: str = "u_B",
                         name: str = "actuator") -> control.StateSpace:
    """The ideal actuator (3.6) from ``input`` to ``output`` (states ``xT1, xT2``)."""
    S = ideal_actuator(params.inner_loop)
    return ss_block(S.A, S.B, S.C, S.D, inputs=input, outputs=output, states=list(S.state_labels), name=name)


def compensated_actuator_block(params: GantryParameters, *, input: str = "u_K", output: str = "u_B",
                               name: str = "actuator") -> control.StateSpace:
    """The compensated belt drive (3.5) + (2.23)-(2.24), u_K to the belt force, minimal (module docstring)."""
    S = compensated_transmission(params.inner_loop, belt_drive(params), outputs=("F_t",))
    S = control.minreal(S, tol=MINREAL_TOL, verbose=False)
    return ss_block(S.A, S.B, S.C, S.D, inputs=input, outputs=output, states="xT", name=name)


def actuator_block(params: GantryParameters, actuator: str, **kw) -> control.StateSpace:
    """The actuator block of ``actuator`` in :data:`ACTUATORS`."""
    require_one_of("actuator", actuator, ACTUATORS)
    return (ideal_actuator_block if actuator == "ideal" else compensated_actuator_block)(params, **kw)
