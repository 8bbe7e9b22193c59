"""The three gain-scheduled H-infinity designs of Section 4.2.3 (Figures 4.7, 4.8).

* :mod:`~gantry.designs.gs.plants`: weights and generalized plants G(x_H) (4.12), grids (4.30);
* :mod:`~gantry.designs.gs.checks`: frozen, sampled-data (10 kHz), frozen-norm and pole-region
  checks, and the frozen-parameter lower bound on gamma;
* :mod:`~gantry.designs.gs.design`: :func:`design_gs`, from weights to verified, interpolated controllers.
"""

from gantry.designs.gs.checks import (FrozenBound, design_checks, FrozenCheck, FrozenNormCheck, PoleRegionCheck, SampledCheck,
                                      final_controllers, frozen_lower_bound, frozen_norms, frozen_stability,
                                      interpolated_matrices, pole_region_check, sampled_stability)
from gantry.designs.gs.design import GSDesign, default_gs_options, design_gs, final_controller
from gantry.designs.gs.plants import (CONTROLLER_GRID, DEFAULT_POLE_REGION, DEFAULT_W_Z2, DESIGN_COORDINATES_X_H,
                                      DESIGN_GRID, KINDS, RATE_BOUNDS, VERIFY_GRID, GSWeights, design_scaling,
                                      gs_lpv_plant, gs_plant, gs_weights, physical_plant)

__all__ = ["GSWeights", "GSDesign", "design_checks", "FrozenCheck", "SampledCheck", "FrozenNormCheck", "PoleRegionCheck",
           "FrozenBound", "gs_weights", "gs_plant", "gs_lpv_plant", "physical_plant", "design_scaling",
           "design_gs", "default_gs_options", "final_controller", "final_controllers", "frozen_stability",
           "sampled_stability", "frozen_norms", "pole_region_check", "frozen_lower_bound", "interpolated_matrices",
           "DESIGN_GRID", "RATE_BOUNDS", "VERIFY_GRID", "CONTROLLER_GRID", "DESIGN_COORDINATES_X_H", "DEFAULT_W_Z2",
           "DEFAULT_POLE_REGION", "KINDS"]
