"""Robustness analysis: LFTs, structured singular value bounds, Glover-Doyle H-infinity, D-K iteration,
and the robust-stability margins of the gantry loop (second thesis: Namerikawa 1996).

Public API
----------
* :mod:`~gantry.robustness.uncertainty`: ``UncertainBlock``, ``BlockStructure``, ``complex_scalar``,
  ``real_scalar``, ``complex_full``
* :mod:`~gantry.robustness.lft`: ``lft_lower``, ``lft_upper`` (matrix LFTs), ``feedback_loop``
* :mod:`~gantry.robustness.mu`: ``mu_bounds``, ``mu_sweep``, ``MuBounds``, ``MuSweep``
* :mod:`~gantry.robustness.glover_doyle`: ``central_controller``, ``gamma_optimal``, ``ric``
* :mod:`~gantry.robustness.dk`: ``fit_d_scale``, ``dk_iteration``
* :mod:`~gantry.robustness.gantry_uncertainty` (package: ``loop``, ``parameter_margins``,
  ``dynamic_margins``, ``cross_checks``, ``report``): ``gantry_robustness``, ``parameter_margin``,
  ``head_position_margin``, ``bending_modes_margin``, ``quantity_of_uncertainty``, ``simulate_margin``
"""

from gantry.robustness.dk import DKResult, dk_iteration, fit_d_scale
from gantry.robustness.glover_doyle import CentralController, central_controller, gamma_optimal, ric
from gantry.robustness.lft import feedback_loop, lft_lower, lft_upper
from gantry.robustness.mu import MuBounds, MuSweep, mu_bounds, mu_sweep
from gantry.robustness.uncertainty import BlockStructure, UncertainBlock, complex_full, complex_scalar, real_scalar

__all__ = [
    "BlockStructure", "UncertainBlock", "complex_full", "complex_scalar", "real_scalar",
    "lft_lower", "lft_upper", "feedback_loop",
    "MuBounds", "MuSweep", "mu_bounds", "mu_sweep",
    "CentralController", "central_controller", "gamma_optimal", "ric",
    "DKResult", "dk_iteration", "fit_d_scale",
]
