"""gantry.systems: named-signal linear systems, the core vocabulary every other package speaks.

* :class:`GeneralizedPlant` -- a ``control.StateSpace`` whose signals are grouped into w, u, z, y (4.1);
* :class:`SchedulingParameter`, :class:`SchedulingGrid`, :class:`Gridded` -- anything that varies with the
  scheduling parameter, on a grid (plants (4.12), closed loops), with the interpolation (4.24)-(4.28);
* :func:`build_generalized_plant` with :func:`gain_block`, :func:`sum_block`, :func:`tf_block`,
  :func:`ss_block` -- wiring named blocks (the thesis's blocks are in :mod:`gantry.blocks`);
* :func:`closed_loop` / :func:`closed_loop_matrices` -- the one lower LFT (4.3);
* :func:`freqresp`, :func:`balance_states`.
"""

from gantry.systems.balance import balance_states
from gantry.systems.connect import build_generalized_plant, gain_block, ss_block, sum_block, tf_block
from gantry.systems.freqresp import freqresp
from gantry.systems.grid import Gridded, SchedulingGrid, SchedulingParameter, blend, grid_weights
from gantry.systems.lft import closed_loop, closed_loop_matrices, abcd, lft
from gantry.systems.plant import GeneralizedPlant

__all__ = ["GeneralizedPlant", "SchedulingParameter", "SchedulingGrid", "Gridded", "grid_weights", "blend",
           "build_generalized_plant", "gain_block", "sum_block", "tf_block", "ss_block", "closed_loop",
           "closed_loop_matrices", "abcd", "lft", "freqresp", "balance_states"]
