"""Hollow square beam cross section (thesis Section 5.2, (5.2)-(5.5), Figure 5.1).

Given beam mass ``M_B`` and area moment of inertia ``I_z`` the outer and inner
widths ``b``, ``b_i`` follow from

.. math:: M_B = \\varrho (b^2 - b_i^2) l \\quad (5.3), \\qquad
          I_z = \\tfrac{1}{12}(b^4 - b_i^4) \\quad (5.4),

i.e. with ``A = M_B / (rho l)`` and ``S = b^2 + b_i^2 = 12 I_z / A``:
``b^2 = (S + A)/2``, ``b_i^2 = (S - A)/2``. The anti-buckling rule (5.5)
``b_i / b < 0.9`` is enforced strictly.

Decision on the thesis rows printed with b_i/b = 0.90 (see docs/motion.md):
the 30 %, 20 % and 10 % beams of Table 5.2 are the stiffest sections allowed
by (5.5) (b_i/b = 0.9 to four digits); the printed I_z percentages are
rounded. From the printed pairs, 30 % and 20 % give b_i/b = 0.89996 and
0.89983 (admissible), but 10 % with I_z = 4.0 % gives b_i/b = 0.9010 (rejected,
and b = 2.717 cm instead of the printed 2.70). :func:`thesis_beam` therefore
replaces a printed pair that violates (5.5) by the stiffest admissible section
of the same mass, b_i/b = :data:`RATIO_AT_LIMIT` = 0.8999 (I_z = 3.953 % for
the 10 % beam), which reproduces b = 2.70 cm, b_i = 2.43 cm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from gantry._validate import require_in_range, require_positive
from gantry.errors import ParameterError
from gantry.params import PROTOTYPE

__all__ = [
    "RHO_STEEL",
    "RATIO_LIMIT",
    "RATIO_AT_LIMIT",
    "HollowSquareSection",
    "BeamSpec",
    "THESIS_BEAMS",
    "hollow_square_section",
    "section_at_ratio",
    "thesis_beam",
]

#: Density of the beam material (steel) [kg/m^3], Section 5.2.
RHO_STEEL = 7850.0
#: Upper limit (exclusive) of b_i / b against local buckling, (5.5).
RATIO_LIMIT = 0.9
#: b_i / b used for the stiffest admissible section ("at the limit" of (5.5)).
RATIO_AT_LIMIT = 0.8999


@dataclass(frozen=True)
class HollowSquareSection:
    """Hollow square cross section of a beam of length ``l`` (Figure 5.1).

    Attributes
    ----------
    b, b_i : float
        Outer and inner width [m] (``0 <= b_i < b``).
    l : float
        Beam length [m].
    rho : float
        Material density [kg/m^3].
    """

    b: float
    b_i: float
    l: float = 0.8
    rho: float = RHO_STEEL

    def __post_init__(self) -> None:
        require_positive("b", self.b)
        require_in_range("b_i", self.b_i, 0.0, self.b, high_open=True)
        require_positive("l", self.l)
        require_positive("rho", self.rho)

    @property
    def A_cs(self) -> float:
        """Cross-section area ``b^2 - b_i^2`` [m^2], (5.2)."""
        return self.b**2 - self.b_i**2

    @property
    def M_B(self) -> float:
        """Beam mass ``rho (b^2 - b_i^2) l`` [kg], (5.3)."""
        return self.rho * self.A_cs * self.l

    @property
    def rho_A(self) -> float:
        """Mass per unit length [kg/m] (the ``rho_A`` of BeamParameters)."""
        return self.rho * self.A_cs

    @property
    def I_z(self) -> float:
        """Area moment of inertia ``(b^4 - b_i^4)/12`` [m^4], (5.4)."""
        return (self.b**4 - self.b_i**4) / 12.0

    @property
    def ratio(self) -> float:
        """``b_i / b`` (printed as "b/b_i" in Table 5.2), limited by (5.5)."""
        return self.b_i / self.b

    @property
    def wall_thickness(self) -> float:
        """``b - b_i`` [m] (Section 5.2; the thin-wall ``t`` of (A.7) uses this)."""
        return self.b - self.b_i

    @property
    def Q(self) -> float:
        """First moment of area of one half, ``(b^3 - b_i^3)/8`` [m^3], (A.2)."""
        return (self.b**3 - self.b_i**3) / 8.0


def _check_ratio(ratio: float) -> None:
    if not ratio < RATIO_LIMIT:
        raise ParameterError(
            f"b_i/b = {ratio:.5f} must be < {RATIO_LIMIT} (anti-buckling rule (5.5)); "
            f"lower I_z or raise M_B.")


def hollow_square_section(M_B: float, I_z: float, *, rho: float = RHO_STEEL,
                          l: float = PROTOTYPE.beam.l, check_buckling: bool = True) -> HollowSquareSection:
    """Solve (5.3)-(5.4) for the widths ``b``, ``b_i`` of a hollow square section.

    Parameters
    ----------
    M_B : float
        Beam mass [kg] (> 0).
    I_z : float
        Area moment of inertia [m^4] (>= that of a solid square of equal mass).
    rho : float, optional
        Density [kg/m^3], default 7850 (steel).
    l : float, optional
        Beam length [m], default 0.8.
    check_buckling : bool, optional
        Enforce (5.5) ``b_i / b < 0.9`` (default True).

    Returns
    -------
    HollowSquareSection

    Raises
    ------
    gantry.errors.ParameterError
        If ``I_z < A^2 / 12`` (no hollow square has it) or ``b_i/b >= 0.9`` (5.5).

    References
    ----------
    Rieber (2001), (5.2)-(5.5).
    """
    M_B = require_positive("M_B", M_B)
    I_z = require_positive("I_z", I_z)
    rho = require_positive("rho", rho)
    l = require_positive("l", l)
    A = M_B / (rho * l)
    I_solid = A**2 / 12.0
    if I_z < I_solid * (1.0 - 1e-12):
        raise ParameterError(
            f"The 'I_z' parameter must be >= {I_solid:.4g} m^4 (solid square of mass M_B = {M_B} kg). "
            f"Got {I_z!r} instead.")
    S = 12.0 * I_z / A
    b = math.sqrt((S + A) / 2.0)
    b_i = math.sqrt(max((S - A) / 2.0, 0.0))
    if check_buckling:
        _check_ratio(b_i / b)
    return HollowSquareSection(b=b, b_i=b_i, l=l, rho=rho)


def section_at_ratio(M_B: float, *, ratio: float, rho: float = RHO_STEEL,
                     l: float = PROTOTYPE.beam.l) -> HollowSquareSection:
    """Hollow square section of mass ``M_B`` with a given ``b_i / b``, (5.3).

    ``b = sqrt(A / (1 - ratio^2))``, ``b_i = ratio * b``; with ``ratio`` close
    to 0.9 this is the stiffest section (5.5) admits for the mass.

    Parameters
    ----------
    M_B : float
        Beam mass [kg].
    ratio : float
        ``b_i / b`` in [0, 0.9).
    rho, l : float, optional
        Density [kg/m^3] and length [m].
    """
    M_B = require_positive("M_B", M_B)
    ratio = require_in_range("b_i/b", ratio, 0.0, 1.0, high_open=True)
    _check_ratio(ratio)
    A = M_B / (require_positive("rho", rho) * require_positive("l", l))
    b = math.sqrt(A / (1.0 - ratio**2))
    return HollowSquareSection(b=b, b_i=ratio * b, l=l, rho=rho)


@dataclass(frozen=True)
class BeamSpec:
    """A beam of the design family of Table 5.2 (the program's design inputs).

    Attributes
    ----------
    beam_mass_pct : float
        M_B / M_B,0 [%].
    I_z_pct : float
        I_z / I_z,0 [%] as printed (rounded to 0.1 %).
    a_max : float
        Maximum acceleration used for the stresses [m/s^2] (the a_max column of
        Table 5.2, Table 5.1's values rounded; 29 for the 40 % beam).
    """

    beam_mass_pct: float
    I_z_pct: float
    a_max: float


#: The beam family of Tables 5.2/A.1: (M_B %, I_z %, a_max).
THESIS_BEAMS: tuple[BeamSpec, ...] = (
    BeamSpec(100, 100.0, 24.0),
    BeamSpec(75, 100.0, 26.0),
    BeamSpec(60, 92.8, 27.0),
    BeamSpec(50, 64.5, 28.0),
    BeamSpec(40, 52.3, 29.0),
    BeamSpec(30, 35.6, 30.0),
    BeamSpec(20, 15.8, 32.0),
    BeamSpec(10, 4.0, 33.0),
)


def thesis_beam(beam_mass_pct: float, *, M_B0: float = PROTOTYPE.beam.M_B,
                I_z0: float = PROTOTYPE.beam.I_z, rho: float = RHO_STEEL,
                l: float = PROTOTYPE.beam.l) -> tuple[HollowSquareSection, BeamSpec, bool]:
    """Section of a beam of Table 5.2 from its (M_B %, I_z %) pair, (5.3)-(5.5).

    If the printed (rounded) I_z violates (5.5) (only the 10 % beam: b_i/b =
    0.9010), the section is replaced by the stiffest admissible one,
    ``b_i/b = RATIO_AT_LIMIT`` = 0.8999, of the same mass.

    Parameters
    ----------
    beam_mass_pct : float
        One of the M_B percentages of :data:`THESIS_BEAMS`.
    M_B0, I_z0 : float, optional
        Nominal beam mass [kg] (8.72) and moment of inertia [m^4] (3.868e-7).
    rho, l : float, optional
        Density and length.

    Returns
    -------
    section : HollowSquareSection
    spec : BeamSpec
    capped : bool
        True if the printed pair violated (5.5) and the section was capped.
    """
    for spec in THESIS_BEAMS:
        if spec.beam_mass_pct == beam_mass_pct:
            break
    else:
        allowed = [s.beam_mass_pct for s in THESIS_BEAMS]
        raise ParameterError(
            f"The 'beam_mass_pct' parameter must be one of {allowed} (Table 5.2). Got {beam_mass_pct!r} instead.")
    M_B = spec.beam_mass_pct / 100.0 * M_B0
    I_z = spec.I_z_pct / 100.0 * I_z0
    literal = hollow_square_section(M_B, I_z, rho=rho, l=l, check_buckling=False)
    if literal.ratio >= RATIO_LIMIT:
        return section_at_ratio(M_B, ratio=RATIO_AT_LIMIT, rho=rho, l=l), spec, True
    return literal, spec, False
