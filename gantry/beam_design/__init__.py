"""Beam redesign: hollow square section (5.2)-(5.5) and stresses (5.8), (A.4), (A.7);
Section 5.2, Appendix A, Tables 5.2 and A.1."""

from gantry.beam_design.section import (
    RATIO_AT_LIMIT,
    RATIO_LIMIT,
    RHO_STEEL,
    THESIS_BEAMS,
    BeamSpec,
    HollowSquareSection,
    hollow_square_section,
    section_at_ratio,
    thesis_beam,
)
from gantry.beam_design.stresses import (
    SIGMA_Y_DEFAULT,
    BeamStresses,
    beam_stresses,
    bending_stress,
    shear_stress_shear_force,
    shear_stress_torsion,
)

__all__ = [
    "RHO_STEEL", "RATIO_LIMIT", "RATIO_AT_LIMIT", "HollowSquareSection", "BeamSpec", "THESIS_BEAMS",
    "hollow_square_section", "section_at_ratio", "thesis_beam",
    "SIGMA_Y_DEFAULT", "BeamStresses", "beam_stresses", "bending_stress",
    "shear_stress_shear_force", "shear_stress_torsion",
]
