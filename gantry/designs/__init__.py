"""gantry.designs: the thesis's generalized plants and weights (Sections 4.1.2, 4.2.3).

LTI design (Section 4.1.2): :func:`gantry.designs.lti.design_lti`, the
synthesis diagram :mod:`gantry.designs.figure_4_1`, weights
:mod:`gantry.blocks.weights`, analyses :mod:`gantry.designs.lti_analysis`.
Submodules are imported on demand (``from gantry.designs.lti import design_lti``).
"""
