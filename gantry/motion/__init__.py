"""Reference motion: jerk-limited profile (Section 3.6), required force (3.15)/(5.1),
ideal positioning time (Table 3.1) and time-optimal positioning (Section 5.1, Table 5.1)."""

from gantry.motion.force import ForceTrace, PeakForce, check_force_limit, peak_force, required_force
from gantry.motion.ideal import POSITIONING_TOLERANCE, ideal_positioning_time
from gantry.motion.optimize import (
    SECTION_5_1,
    TABLE_5_1_FRACTIONS,
    BeamMassCase,
    PositioningOptimum,
    beam_mass_study,
    max_feasible_a_max,
    optimize_positioning,
)
from gantry.motion.profile import (
    HEAD_PROFILE,
    SMOOTH_JERK_LIMIT,
    THESIS_PROFILES,
    MotionProfile,
    PhaseTimes,
    ProfileSamples,
    ProfileSpec,
    head_profile,
    jerk_limited_profile,
    thesis_profile,
)

__all__ = [
    "MotionProfile", "PhaseTimes", "ProfileSamples", "ProfileSpec", "THESIS_PROFILES",
    "SMOOTH_JERK_LIMIT", "HEAD_PROFILE", "jerk_limited_profile", "thesis_profile", "head_profile",
    "ForceTrace", "PeakForce", "required_force", "peak_force", "check_force_limit",
    "POSITIONING_TOLERANCE", "ideal_positioning_time",
    "SECTION_5_1", "TABLE_5_1_FRACTIONS", "PositioningOptimum", "BeamMassCase",
    "max_feasible_a_max", "optimize_positioning", "beam_mass_study",
]
