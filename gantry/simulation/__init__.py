"""Closed-loop simulation of the gantry robot (Sections 2.2, 3.1-3.7, 4.1.2, 4.2.3).

Public API::

    from gantry.simulation import Scenario, simulate, simulate_many, DiscreteLTI, ScheduledGrid
"""

from gantry.simulation.controller import DiscreteLTI, PositionController, ScheduledGrid, as_position_controller
from gantry.simulation.scenario import FrictionSplit, HeadAxis, ModelTerms, Scenario
from gantry.simulation.result import ScenarioMetrics, SimulationResult
from gantry.simulation.simulator import simulate, simulate_many

__all__ = ["DiscreteLTI", "ScheduledGrid", "PositionController", "as_position_controller",
           "FrictionSplit", "HeadAxis", "ModelTerms", "Scenario", "ScenarioMetrics", "SimulationResult",
           "simulate", "simulate_many"]
