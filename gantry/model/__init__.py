"""gantry.model: the physical model of the gantry robot (thesis Ch. 2, Sections 3.2-3.3).

* :mod:`~gantry.model.modes`: mode shapes and frequencies (2.7)-(2.9), Table 2.2
* :mod:`~gantry.model.beam`: LPV beam (2.17)-(2.22), design model (Section 3.3)
* :mod:`~gantry.model.transmission`: belt drive (2.23)-(2.24), compensator (3.5), actuator (3.6)
* :mod:`~gantry.model.friction`: friction (2.16)
* :mod:`~gantry.model.head`: head point mass (2.25)
* :mod:`~gantry.model.motor`: current command (2.26)
"""

from gantry.model.beam import LPVBeam, lpv_beam
from gantry.model.friction import friction_force, friction_force_params
from gantry.model.head import HeadMass, head_mass
from gantry.model.modes import BeamModes, beam_modes, frequency_equation, frequency_roots
from gantry.model.motor import current_command, current_for_u_tilde, motor_torque, torque_for_u_tilde
from gantry.model.transmission import (BeltDrive, belt_drive, compensated_transmission,
                                       ideal_actuator, inner_loop_compensator)

__all__ = [
    "BeamModes", "beam_modes", "frequency_equation", "frequency_roots",
    "LPVBeam", "lpv_beam",
    "BeltDrive", "belt_drive", "inner_loop_compensator", "ideal_actuator", "compensated_transmission",
    "friction_force", "friction_force_params",
    "HeadMass", "head_mass",
    "current_command", "motor_torque", "torque_for_u_tilde", "current_for_u_tilde",
]
