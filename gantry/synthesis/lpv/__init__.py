"""Gain-scheduled LPV H-infinity synthesis, Theorem 4.3 (Apkarian-Adams), (4.15)-(4.21).

Given a gridded LPV generalized plant G(theta) (4.12) with rate bounds (4.13),
find parameter-dependent X(theta), Y(theta), A_hat, B_hat, C_hat, D_hat
(4.16), written in a basis (:mod:`gantry.synthesis.basis`; the thesis uses the
affine basis (4.29) and D_hat = 0), such that for all grid points theta_i and
all rate vertices nu_j the LMIs (4.15)

.. math::

    \\begin{bmatrix}
    \\dot X + XA + A^TX + \\hat B C_2 + C_2^T\\hat B^T & \\star & \\star & \\star\\\\
    \\hat A^T + A + B_2\\hat D C_2 & -\\dot Y + AY + YA^T + B_2\\hat C + \\hat C^TB_2^T & \\star & \\star\\\\
    (XB_1 + \\hat B D_{21})^T & (B_1 + B_2\\hat D D_{21})^T & -\\gamma I & \\star\\\\
    C_1 + D_{12}\\hat D C_2 & C_1Y + D_{12}\\hat C & D_{11} + D_{12}\\hat D D_{21} & -\\gamma I
    \\end{bmatrix} < 0,
    \\qquad
    \\begin{bmatrix} X & I\\\\ I & Y\\end{bmatrix} > 0

hold, with X_dot = sum_i (dX/dtheta_i) nu_i (affine in the rate, so the two
rate bounds suffice, Section 4.2.1). A gamma is *certified* when its solution
also passes the dense-grid check (the thesis's validation on 0.2:0.001:0.6),
after the thesis's refinement loop; the search for the smallest certified
gamma is in :mod:`~gantry.synthesis.lpv.search`. The controller (4.14) is
built at any (theta, theta_dot) by (4.17)-(4.21)
(:mod:`~gantry.synthesis.lpv.construct`).

Modules: ``options`` (the typed options), ``lmis`` ((4.15), the A_hat-eliminated
pair, [X I; I Y]), ``solution`` (LPVSolution), ``solve`` (one conic problem),
``verify`` (dense grid), ``search`` (gamma search, :func:`hinf_lpv`), ``result`` (its records),
``construct`` ((4.17)-(4.21)). Debug output: ``logging.getLogger("gantry.synthesis.lpv")``.
"""

from gantry.synthesis.lpv.construct import FACTORIZATIONS, ControllerMatrices, construct_controller
from gantry.synthesis.lpv.lmis import ahat_from_projection, eliminated_blocks, lmi_blocks
from gantry.synthesis.lpv.options import LPVSynthesisOptions
from gantry.synthesis.lpv.result import GammaSearch, LPVSynthesisResult, Rejection, SearchStep
from gantry.synthesis.lpv.search import hinf_lpv
from gantry.synthesis.lpv.solution import LPVSolution
from gantry.synthesis.lpv.solve import SolveReport
from gantry.synthesis.lpv.verify import LMIVerification, verify_lpv

__all__ = ["LPVSynthesisOptions", "LPVSolution", "LMIVerification", "LPVSynthesisResult", "ControllerMatrices",
           "SolveReport", "GammaSearch", "SearchStep", "hinf_lpv", "verify_lpv", "lmi_blocks",
           "eliminated_blocks", "ahat_from_projection", "construct_controller", "FACTORIZATIONS"]
