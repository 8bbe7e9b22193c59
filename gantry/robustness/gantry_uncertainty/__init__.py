"""Uncertainty descriptions and robust-stability margins of the gantry y-axis loop.

The gantry thesis checked robust stability only by simulation; small-gain
arguments "were not found very expressive" (Sections 4.1.2, 6), and the
positioning performance is sensitive to belt tension and friction (Section 6).
This module quantifies that with the structured singular value and, side by
side, with the exact answer for real parameters (a direct eigenvalue sweep).

Evaluation loop (linear, frozen x_H)
------------------------------------
:func:`gantry.blocks.loop.evaluation_loop` couples, in physical coordinates,

* the beam (2.17) with ``N`` flexible modes and the head mass
  (``M(x_H) = I + M_H W W^T``),
* the belt drive (2.23)-(2.24) with belt stiffness ``k``: ``F_t = k (r_1 phi_1 - y_J)``
  acting on the joint,
* the inner-loop compensator (3.5), *designed with the nominal k and M*
  (it does not know the actual belt stiffness),
* the viscous part ``F_v v`` of the friction (2.16), split between joint and
  tip guides with ``friction_joint_fraction`` (default 0.5, as the simulator);
  the Coulomb part is a bounded disturbance and does not enter stability.

Its input is the force command ``u_K``, its outputs ``y_J`` and ``y_T``.
The controller closes ``u_K = K e`` with ``e_J = r - y_J`` (``e_T = r - y_T``).

Uncertainties
-------------
``k``, ``F_v``
    Real parameters; the closed-loop A is affine in each, so
    ``A(delta) = A_0 + delta B_p C_p`` exactly (rank 1 for k, 2 for F_v): a real
    scalar block (repeated for F_v). ``delta`` is the relative variation
    (delta = 0.3 means +30 %).
``M_H``
    Enters through ``c = M_H / (1 + M_H |W(x_H)|^2)`` (Sherman-Morrison form of
    M^{-1}), in which A is affine; the LFT is built in c and the margin mapped
    back to an M_H interval.
``x_H``
    Head position as an additive dynamic perturbation covering
    ``G(x_H) - G(x_H0)`` over ``x_H`` in [0.2, 0.6] by a fitted weight
    (Namerikawa (2.61)-(2.63)); a 1 x n_y full complex block.
``modes``
    Unmodelled bending modes 2..5: additive weight covering
    ``G_5(x_H) - G_1(x_H)``; nominal loop with the 1-mode beam.

Margins
-------
For each real parameter: ``mu`` (real block treated as complex -- valid,
conservative), the exact margin by an eigenvalue sweep of ``A_0 + delta B C``
(fine grid + bisection, both signs), and for rank-one blocks the real-mu value
from the Nyquist crossings of ``M(j omega)`` (a second exact method). For
dynamic blocks: ``mu`` (= sigma_max, exact for a single full block) and the
direct check over the real family (eigenvalues at each x_H, or with the
5-mode beam).

Modules
-------
``loop``
    The controller with named inputs and the closed-loop matrix.
``parameter_margins``
    k, F_v, M_H: exact LFTs, mu, eigenvalue sweeps, the quantity-of-uncertainty loop.
``dynamic_margins``
    x_H and the unmodelled modes as weighted covers.
``cross_checks``
    The margins confirmed by linear and project simulations.
``report``
    :func:`gantry_robustness`, all margins of each controller.
"""

from gantry.robustness.gantry_uncertainty.cross_checks import (ProjectSimulationCheck, SimulationCheck,
                                                               exact_k_margin, simulate_margin,
                                                               simulate_margin_project)
from gantry.robustness.gantry_uncertainty.dynamic_margins import (DynamicMargin, bending_modes_margin,
                                                                  covering_weight, head_position_margin)
from gantry.robustness.gantry_uncertainty.loop import (DEFAULT_OMEGA, X_H_RANGE, as_controller,
                                                       closed_loop_function, closed_loop_matrix, error_controller,
                                                       spectral_abscissa, stored_controller)
from gantry.robustness.gantry_uncertainty.parameter_margins import (ParameterMargin, ParametricLFT,
                                                                    QuantityResult, affine_lft,
                                                                    eigen_sweep_margin, parameter_margin,
                                                                    quantity_of_uncertainty, real_mu_rank_one)
from gantry.robustness.gantry_uncertainty.report import ControllerRobustness, gantry_robustness

__all__ = ["DEFAULT_OMEGA", "X_H_RANGE", "as_controller", "error_controller", "stored_controller",
           "closed_loop_matrix", "closed_loop_function", "spectral_abscissa",
           "ParametricLFT", "affine_lft", "eigen_sweep_margin", "real_mu_rank_one", "ParameterMargin",
           "parameter_margin", "QuantityResult", "quantity_of_uncertainty",
           "DynamicMargin", "covering_weight", "head_position_margin", "bending_modes_margin",
           "SimulationCheck", "simulate_margin", "exact_k_margin", "ProjectSimulationCheck",
           "simulate_margin_project", "ControllerRobustness", "gantry_robustness"]
