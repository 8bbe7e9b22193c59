"""LMI pole regions (Chilali and Gahinet, 1996) for H-infinity synthesis.

An LMI region D = {s : L + M s + M^T conj(s) < 0} contains the closed-loop
poles of A_cl iff there is a P > 0 with

.. math::

    L \\otimes P + M \\otimes (P A_{cl}) + M^T \\otimes (A_{cl}^T P) < 0 .

With the change of variables of (4.15) (the congruence with
``Pi_1 = [Y I; M^T 0]`` that turns the bounded real lemma (4.5) into (4.15)),
``Pi_1^T P Pi_1`` and ``Pi_1^T P A_cl Pi_1`` become, in the thesis's block
order (X first),

.. math::

    \\mathcal{X} = \\begin{bmatrix} X & I \\\\ I & Y \\end{bmatrix},\\qquad
    \\mathcal{A} = \\begin{bmatrix} XA + \\hat B C_2 & \\hat A \\\\
                                 A + B_2 \\hat D C_2 & AY + B_2 \\hat C \\end{bmatrix},

so that ``He(A) = A + A^T`` is the upper-left 2 x 2 block of (4.15) without
the rate terms. Sharing X, Y with (4.15) (one Lyapunov matrix for the
H-inf and the pole constraints) is the usual, conservative, choice of
Chilali, Gahinet and Apkarian (1999); at theta_dot = 0 the frozen controller
of (4.18) is exactly the one these matrices describe.

The three regions of :class:`PoleRegion` (any combination, intersected):

* disk ``|s| < r`` (``max_modulus``):  ``[[-r X, A], [A^T, -r X]] < 0``;
* disk ``|s + q| < r`` (``disk_center = -q``, ``disk_radius = r``):
  ``[[-r X, A + q X], [A^T + q X, -r X]] < 0``. With r = q (a disk through the
  origin) every pole has |s| < 2q and damping ratio > |s| / (2q): fast modes
  must be well damped, slow ones only stable;
* half-plane ``Re s < -alpha`` (``min_decay``): ``He(A) + 2 alpha X < 0``;
* half-plane ``Re s > -h`` (``max_decay``, the fastest decay rate):
  ``-He(A) - 2 h X < 0`` (half the size of the disk LMI);
* conic sector ``|Im s| < tan(phi) (-Re s)`` (``max_angle_deg`` = phi,
  damping >= cos phi):
  ``[[sin(phi) He(A), cos(phi) (A - A^T)], [cos(phi) (A^T - A), sin(phi) He(A)]] < 0``.

References: M. Chilali, P. Gahinet, "H-infinity design with pole placement
constraints: an LMI approach", IEEE TAC 41(3), 1996; C. Scherer, P. Gahinet,
M. Chilali, "Multiobjective output-feedback control via LMI optimization",
IEEE TAC 42(7), 1997.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

import numpy as np

from gantry._validate import require_positive
from gantry.errors import ParameterError

__all__ = ["PoleRegion", "closed_loop_lmi_matrices", "region_lmis"]


@dataclass(frozen=True, kw_only=True)
class PoleRegion:
    """Intersection of a disk, a half-plane and a sector in the s-plane (units rad/s).

    Parameters
    ----------
    max_modulus : float or None
        r of the disk |s| < r [rad/s] (e.g. a fraction of the Nyquist
        frequency pi / T of the digital implementation).
    min_decay : float or None
        alpha of Re s < -alpha [rad/s] (alpha > 0: a decay rate; alpha = 0 is
        plain stability and not allowed here, use None).
    max_angle_deg : float or None
        Half-angle phi of the sector around the negative real axis, 0 < phi < 90
        [deg]; every pole then has damping ratio >= cos(phi).
    max_decay : float or None
        h of Re s > -h [rad/s]: no pole decays faster than h (a bound on the
        speed of the real parts; with a sector it bounds the modulus too).
    disk_center, disk_radius : float or None
        A disk |s - c| < r on the real axis (c = ``disk_center`` <= 0, r > 0)
        [rad/s]; both or neither.
    """

    max_modulus: float | None = None
    min_decay: float | None = None
    max_angle_deg: float | None = None
    max_decay: float | None = None
    disk_center: float | None = None
    disk_radius: float | None = None

    def __post_init__(self) -> None:
        if (self.disk_center is None) != (self.disk_radius is None):
            raise ParameterError("A pole-region disk needs both 'disk_center' and 'disk_radius'.")
        if self.disk_radius is not None:
            object.__setattr__(self, "disk_radius", require_positive("disk_radius", self.disk_radius))
            c = float(self.disk_center)
            if not (math.isfinite(c) and c <= 0.0):
                raise ParameterError(f"The 'disk_center' parameter must be <= 0 (on the negative real axis). "
                                     f"Got {self.disk_center!r} instead.")
            object.__setattr__(self, "disk_center", c)
        if self.max_modulus is not None:
            object.__setattr__(self, "max_modulus", require_positive("max_modulus", self.max_modulus))
        if self.min_decay is not None:
            object.__setattr__(self, "min_decay", require_positive("min_decay", self.min_decay))
        if self.max_decay is not None:
            object.__setattr__(self, "max_decay", require_positive("max_decay", self.max_decay))
        if self.max_angle_deg is not None:
            a = require_positive("max_angle_deg", self.max_angle_deg)
            if not a < 90.0:
                raise ParameterError(f"The 'max_angle_deg' parameter must lie in (0, 90). Got {a!r} instead.")
            object.__setattr__(self, "max_angle_deg", a)
        if self.is_empty:
            raise ParameterError("A pole region needs at least one of 'max_modulus', 'min_decay', "
                                 "'max_decay', 'max_angle_deg', 'disk_center'/'disk_radius'.")
        if self.max_modulus is not None and self.min_decay is not None and self.min_decay >= self.max_modulus:
            raise ParameterError(f"The pole region is empty: min_decay {self.min_decay:g} >= max_modulus "
                                 f"{self.max_modulus:g} rad/s.")
        if self.max_decay is not None and self.min_decay is not None and self.min_decay >= self.max_decay:
            raise ParameterError(f"The pole region is empty: min_decay {self.min_decay:g} >= max_decay "
                                 f"{self.max_decay:g} rad/s.")

    @property
    def is_empty(self) -> bool:
        """True if no constraint is set."""
        return (self.max_modulus is None and self.min_decay is None and self.max_angle_deg is None
                and self.max_decay is None and self.disk_radius is None)

    def scaled(self, omega: float) -> "PoleRegion":
        """The region in the time-scaled coordinates s' = s / omega (disk and decay divided by omega)."""
        require_positive("omega", omega)
        return PoleRegion(max_modulus=None if self.max_modulus is None else self.max_modulus / omega,
                          min_decay=None if self.min_decay is None else self.min_decay / omega,
                          max_angle_deg=self.max_angle_deg,
                          max_decay=None if self.max_decay is None else self.max_decay / omega,
                          disk_center=None if self.disk_center is None else self.disk_center / omega,
                          disk_radius=None if self.disk_radius is None else self.disk_radius / omega)

    def contains(self, poles: np.ndarray, *, rtol: float = 0.0) -> np.ndarray:
        """Boolean mask: which poles lie in the (closed, ``rtol``-relaxed) region."""
        s = np.asarray(poles, dtype=complex)
        ok = np.ones(s.shape, dtype=bool)
        if self.max_modulus is not None:
            ok &= np.abs(s) <= self.max_modulus * (1.0 + rtol)
        if self.min_decay is not None:
            ok &= s.real <= -self.min_decay * (1.0 - rtol)
        if self.max_decay is not None:
            ok &= s.real >= -self.max_decay * (1.0 + rtol)
        if self.disk_radius is not None:
            ok &= np.abs(s - self.disk_center) <= self.disk_radius * (1.0 + rtol)
        if self.max_angle_deg is not None:
            phi = math.radians(self.max_angle_deg)
            ok &= np.abs(s.imag) <= math.tan(phi) * (-s.real) * (1.0 + rtol) + 0.0
            ok &= s.real <= 0.0
        return ok

    def margin(self, poles: np.ndarray) -> float:
        """Worst distance into the region (>= 0 inside), in rad/s (disk, decay) or rad (sector, as tan)."""
        s = np.asarray(poles, dtype=complex).ravel()
        if s.size == 0:
            return math.inf
        vals = []
        if self.max_modulus is not None:
            vals.append(float(np.min(self.max_modulus - np.abs(s))))
        if self.min_decay is not None:
            vals.append(float(np.min(-s.real - self.min_decay)))
        if self.max_decay is not None:
            vals.append(float(np.min(s.real + self.max_decay)))
        if self.disk_radius is not None:
            vals.append(float(np.min(self.disk_radius - np.abs(s - self.disk_center))))
        if self.max_angle_deg is not None:
            phi = math.radians(self.max_angle_deg)
            vals.append(float(np.min(math.sin(phi) * (-s.real) - math.cos(phi) * np.abs(s.imag))))
        return min(vals)

    def to_record(self) -> dict[str, Any]:
        """JSON-able dict (units rad/s and deg)."""
        return {"max_modulus": self.max_modulus, "min_decay": self.min_decay, "max_decay": self.max_decay,
                "max_angle_deg": self.max_angle_deg, "disk_center": self.disk_center, "disk_radius": self.disk_radius}


def closed_loop_lmi_matrices(v: dict[str, Any], P: dict[str, Any], *, eye: Callable[[int], Any], bmat,
                             s: Any = 1.0) -> tuple[Any, Any]:
    """(calX, calA) of the module docstring for variables ``v`` (X, Y, Ah, Bh, Ch, Dh) and plant ``P``.

    Works for cvxpy expressions (``bmat=cvxpy.bmat``, ``eye=numpy.eye``) and
    batched numpy arrays. ``s`` multiplies the terms free of variables (the
    homogenization of a fixed-gamma conditioning solve).
    """
    X, Y, Ah, Bh, Ch, Dh = (v[k] for k in ("X", "Y", "Ah", "Bh", "Ch", "Dh"))
    A, B2, C2 = P["A"], P["B2"], P["C2"]
    n = A.shape[-1]
    I = eye(n)
    calX = bmat([[X, s * I], [s * I, Y]])
    calA = bmat([[X @ A + Bh @ C2, Ah], [s * A + B2 @ Dh @ C2, A @ Y + B2 @ Ch]])
    return calX, calA


def _T(M):
    return M.T if not isinstance(M, np.ndarray) else np.swapaxes(M, -1, -2)


def region_lmis(region: PoleRegion, calX: Any, calA: Any, *, bmat) -> list[Any]:
    """The matrices that must be negative definite for the poles to lie in ``region``.

    ``calX``, ``calA`` as returned by :func:`closed_loop_lmi_matrices`, in the
    coordinates (time scale) of ``region`` (use :meth:`PoleRegion.scaled`).
    """
    He = calA + _T(calA)
    out: list[Any] = []
    if region.max_modulus is not None:
        r = float(region.max_modulus)
        out.append(bmat([[-r * calX, calA], [_T(calA), -r * calX]]))
    if region.min_decay is not None:
        out.append(He + 2.0 * float(region.min_decay) * calX)
    if region.max_decay is not None:
        out.append(-He - 2.0 * float(region.max_decay) * calX)
    if region.disk_radius is not None:
        r, q = float(region.disk_radius), -float(region.disk_center)
        out.append(bmat([[-r * calX, calA + q * calX], [_T(calA) + q * calX, -r * calX]]))
    if region.max_angle_deg is not None:
        phi = math.radians(float(region.max_angle_deg))
        sk = calA - _T(calA)
        out.append(bmat([[math.sin(phi) * He, math.cos(phi) * sk], [-math.cos(phi) * sk, math.sin(phi) * He]]))
    return out

