"""Maximum beam stresses under acceleration (Section 5.2, Appendix A).

Cantilever beam of length ``l`` clamped at the joint, mass ``M_B`` spread
uniformly, head ``M_H`` at the tip (worst case), all accelerated by ``a_max``:

* bending (5.8):  ``sigma_max = 3 a_max b l (2 M_H + M_B) / (b^4 - b_i^4)``
* shear by shear force (A.4):
  ``tau_max_1 = 3 a_max (M_H + M_B)(b^3 - b_i^3) / (2 b (b^4 - b_i^4))``
* shear by torsion, thin-walled tube (A.7):
  ``tau_max_2 = 2 M_H a_max |z_H| / ((b - b_i)(b + b_i)^2)``

Yield checks (Section 5.2, Appendix A): ``sigma_max < sigma_y`` and
``tau < sigma_y / 2`` with sigma_y = 200 MPa by default.
"""

from __future__ import annotations

from dataclasses import dataclass

from gantry._validate import require_finite, require_nonnegative, require_positive
from gantry.beam_design.section import HollowSquareSection
from gantry.errors import ParameterError
from gantry.params import PROTOTYPE

__all__ = [
    "SIGMA_Y_DEFAULT",
    "BeamStresses",
    "bending_stress",
    "shear_stress_shear_force",
    "shear_stress_torsion",
    "beam_stresses",
]

#: Yield stress of steel used in the thesis [Pa] (lower end of 200-700 MPa).
SIGMA_Y_DEFAULT = 200e6


def bending_stress(section: HollowSquareSection, *, a_max: float,
                   M_H: float = PROTOTYPE.head.M_H) -> float:
    """Maximum bending stress (5.8) [Pa].

    .. math:: \\sigma_{max} = \\frac{3 a_{max} b l (2 M_H + M_B)}{b^4 - b_i^4}

    from ``M_b,max = M_H a_max l + M_B a_max l / 2`` (5.7) and (5.6) with c = b/2.

    Parameters
    ----------
    section : HollowSquareSection
    a_max : float
        Maximum acceleration [m/s^2] (> 0).
    M_H : float, optional
        Head mass [kg], default 7.57.
    """
    a_max = require_positive("a_max", a_max)
    M_H = require_nonnegative("M_H", M_H)
    b, bi, l = section.b, section.b_i, section.l
    return 3.0 * a_max * b * l * (2.0 * M_H + section.M_B) / (b**4 - bi**4)


def shear_stress_shear_force(section: HollowSquareSection, *, a_max: float,
                             M_H: float = PROTOTYPE.head.M_H) -> float:
    """Maximum shear stress due to shear force (A.4) [Pa].

    .. math:: \\tau_{max,1} = \\frac{3 a_{max}(M_H + M_B)(b^3 - b_i^3)}{2 b (b^4 - b_i^4)}

    from (A.1) with Q of (A.2) and ``V_b,max = (M_B + M_H) a_max`` (A.3).
    """
    a_max = require_positive("a_max", a_max)
    M_H = require_nonnegative("M_H", M_H)
    b, bi = section.b, section.b_i
    return 3.0 * a_max * (M_H + section.M_B) * (b**3 - bi**3) / (2.0 * b * (b**4 - bi**4))


def shear_stress_torsion(section: HollowSquareSection, *, a_max: float,
                         M_H: float = PROTOTYPE.head.M_H, z_H: float = PROTOTYPE.head.z_H) -> float:
    """Maximum torsional shear stress, thin-walled tube estimate (A.7) [Pa].

    .. math:: \\tau_{max,2} = \\frac{2 M_H a_{max} |z_H|}{(b - b_i)(b + b_i)^2}

    from (A.5)-(A.6) with ``t = b - b_i`` and ``A_m = (b + b_i)^2 / 4`` as printed
    in Appendix A (the thesis takes the full difference b - b_i as wall thickness).
    """
    a_max = require_positive("a_max", a_max)
    M_H = require_nonnegative("M_H", M_H)
    z_H = require_finite("z_H", z_H)
    b, bi = section.b, section.b_i
    return 2.0 * M_H * a_max * abs(z_H) / ((b - bi) * (b + bi) ** 2)


@dataclass(frozen=True)
class BeamStresses:
    """Maximum stresses of a beam section and their yield checks (5.8), (A.4), (A.7).

    Attributes
    ----------
    section : HollowSquareSection
    a_max : float
        Acceleration used [m/s^2].
    sigma_max, tau_max_1, tau_max_2 : float
        Bending, shear-force and torsional shear stresses [Pa].
    sigma_y : float
        Yield stress [Pa]; shear limit is sigma_y / 2.
    sigma_ok, tau_1_ok, tau_2_ok : bool
        ``sigma_max < sigma_y``, ``tau_max_1 < sigma_y/2``, ``tau_max_2 < sigma_y/2``.
    """

    section: HollowSquareSection
    a_max: float
    sigma_max: float
    tau_max_1: float
    tau_max_2: float
    sigma_y: float
    sigma_ok: bool
    tau_1_ok: bool
    tau_2_ok: bool

    @property
    def ok(self) -> bool:
        """True if all three yield checks pass."""
        return self.sigma_ok and self.tau_1_ok and self.tau_2_ok

    def failures(self) -> list[str]:
        """Human-readable description of each failed yield check (empty if ok)."""
        msgs = []
        lim_s, lim_t = self.sigma_y / 1e6, self.sigma_y / 2e6
        if not self.sigma_ok:
            msgs.append(f"bending stress sigma_max = {self.sigma_max / 1e6:.1f} MPa (5.8) "
                        f"must be < sigma_y = {lim_s:g} MPa")
        if not self.tau_1_ok:
            msgs.append(f"shear stress tau_max_1 = {self.tau_max_1 / 1e6:.3f} MPa (A.4) "
                        f"must be < sigma_y/2 = {lim_t:g} MPa")
        if not self.tau_2_ok:
            msgs.append(f"torsional shear stress tau_max_2 = {self.tau_max_2 / 1e6:.3f} MPa (A.7) "
                        f"must be < sigma_y/2 = {lim_t:g} MPa")
        return msgs

    def check_yield(self) -> "BeamStresses":
        """Return self, or raise ParameterError naming every stress above its limit."""
        msgs = self.failures()
        if msgs:
            raise ParameterError(
                f"Beam b = {self.section.b * 100:.2f} cm, b_i = {self.section.b_i * 100:.2f} cm at "
                f"a_max = {self.a_max:g} m/s^2 leaves the linear elastic range: " + "; ".join(msgs) + ".")
        return self


def beam_stresses(section: HollowSquareSection, *, a_max: float, M_H: float = PROTOTYPE.head.M_H,
                  z_H: float = PROTOTYPE.head.z_H, sigma_y: float = SIGMA_Y_DEFAULT) -> BeamStresses:
    """All maximum stresses (5.8), (A.4), (A.7) and yield flags for a section.

    Parameters
    ----------
    section : HollowSquareSection
    a_max : float
        Maximum acceleration [m/s^2].
    M_H : float, optional
        Head mass [kg] (7.57).
    z_H : float, optional
        Head centre of gravity below the neutral axis [m] (-0.058).
    sigma_y : float, optional
        Yield stress [Pa] (200 MPa).

    Returns
    -------
    BeamStresses
        Call :meth:`BeamStresses.check_yield` to raise on a failed check.
    """
    sigma_y = require_positive("sigma_y", sigma_y)
    s = bending_stress(section, a_max=a_max, M_H=M_H)
    t1 = shear_stress_shear_force(section, a_max=a_max, M_H=M_H)
    t2 = shear_stress_torsion(section, a_max=a_max, M_H=M_H, z_H=z_H)
    return BeamStresses(section=section, a_max=float(a_max), sigma_max=s, tau_max_1=t1, tau_max_2=t2,
                        sigma_y=sigma_y, sigma_ok=s < sigma_y, tau_1_ok=t1 < sigma_y / 2,
                        tau_2_ok=t2 < sigma_y / 2)
