"""gantry.blocks: the named blocks of the thesis's block diagrams, for :func:`gantry.systems.build_generalized_plant`.

* :mod:`~gantry.blocks.beam` -- the beam (2.22) frozen at x_H, with the flexible coordinates as outputs;
* :mod:`~gantry.blocks.actuator` -- the ideal actuator (3.6) and the compensated belt drive (3.5) + (2.23)-(2.24);
* :mod:`~gantry.blocks.weights` -- the weights and filters (4.7)-(4.9), (4.31);
* :mod:`~gantry.blocks.loop` -- the linear y-axis loop from the force command u_K to the measured positions, in
  its three readings (design model, compensated transmission, the belt drive with physical parameters).

Every generalized plant of gantry (LTI Figure 4.1, GS1-GS3, the check loops, the robustness loop, the
Namerikawa benchmarks) is wired from these blocks and the sums and gains of :mod:`gantry.systems.connect`.
"""

from gantry.blocks.actuator import compensated_actuator_block, ideal_actuator_block
from gantry.blocks.beam import beam_block
from gantry.blocks.loop import LoopParameters, evaluation_loop, loop_model

__all__ = ["beam_block", "ideal_actuator_block", "compensated_actuator_block", "loop_model", "evaluation_loop",
           "LoopParameters"]
