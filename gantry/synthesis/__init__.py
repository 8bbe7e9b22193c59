"""H-infinity synthesis: generalized plants, LMI (LTI and LPV) and Riccati.

The most used names are re-exported here::

    from gantry.synthesis import GeneralizedPlant, build_generalized_plant, hinf_lmi, hinf_riccati
"""

from gantry.systems.connect import build_generalized_plant
from gantry.synthesis.lmi import hinf_lmi
from gantry.synthesis.options import SynthesisOptions
from gantry.systems.plant import GeneralizedPlant
from gantry.synthesis.riccati import hinf_riccati
from gantry.synthesis.verify import HinfResult, verify_controller

__all__ = ["GeneralizedPlant", "build_generalized_plant", "hinf_lmi", "hinf_riccati", "SynthesisOptions",
           "HinfResult", "verify_controller"]
