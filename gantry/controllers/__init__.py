"""gantry.controllers: discretization (ZOH (3.14), Tustin) and discrete controllers (Sections 3.5, 4.1.2).

:mod:`gantry.controllers.discretize` -- ``zoh(sys, T)``, ``tustin(sys, T)``;
:mod:`gantry.controllers.lti` -- ``DiscreteController``, ``lti_controller``.
"""

from gantry.controllers.discretize import tustin, zoh
from gantry.controllers.lti import DiscreteController, lti_controller

__all__ = ["zoh", "tustin", "DiscreteController", "lti_controller"]
