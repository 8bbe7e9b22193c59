"""Norm-preserving scaling of a generalized plant before H-inf synthesis.

The closed-loop H-inf norm from w to z is invariant under

* a frequency scaling ``s = omega0 * s_s`` applied symmetrically,
  ``A -> A/omega0``, ``B -> B/sqrt(omega0)``, ``C -> C/sqrt(omega0)``, ``D -> D``
  (then ``G_s(s_s) = G(omega0 s_s)``; the Lyapunov matrix of the bounded real
  lemma (4.5) is unchanged, ``P_s = P``);
* a diagonal state scaling ``x = T x_s``: ``A -> T^-1 A T``, ``B -> T^-1 B``,
  ``C -> C T`` (then ``X_s = T X T`` and ``Y_s = T^-1 Y T^-1`` for the
  variables X, Y of (4.15));
* a uniform (scalar) scaling of w and z, ``w = sqrt(gamma0) w_s``,
  ``z_s = z / sqrt(gamma0)``: ``B1, D21, C1, D12 -> /sqrt(gamma0)``,
  ``D11 -> D11/gamma0``; the norm is divided by gamma0 exactly, and the LMI
  (4.15) only undergoes the congruence ``diag(I, I, I/sqrt(gamma0), I/sqrt(gamma0))``
  (with gamma -> gamma/gamma0): X, Y and the controller are unchanged. This
  normalizes the optimal gamma to about 1;
* a scaling of the control input ``u = S_u u_s`` and of the measurement
  ``y_s = S_y^-1 y``: the controller for the scaled plant maps to
  ``K(s) = S_u K_s(s/omega0) S_y^-1``.

``w`` and ``z`` are never scaled individually (they define the norm); only
the common scalar gamma0 is divided out, and multiplied back into gamma.

:func:`compute_scaling` chooses ``omega0`` as the geometric mean of the
smallest and the largest nonzero pole modulus, the state scaling ``T`` by
balancing the system matrix ``[A B; C 0]`` (Osborne iteration on the state
rows/columns only, like SLICOT TB01ID), and ``S_u``, ``S_y`` so that the
columns of ``[B2; D12]`` and the rows of ``[C2 D21]`` have unit 2-norm -
except that a nonzero column of D12 (row of D21) is not allowed to fall below
``d12_floor`` (nearly singular problems, see :func:`compute_scaling`).
All factors are powers of 2 (exact in floating point).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from gantry.errors import DimensionError
from gantry.systems.balance import balance_states, pow2
from gantry.systems.grid import Gridded
from gantry.systems.plant import GeneralizedPlant

def transform_plant(P: GeneralizedPlant, *, omega0: float, t: np.ndarray,
                    s_u: np.ndarray, s_y: np.ndarray, gamma0: float = 1.0) -> GeneralizedPlant:
    """Apply frequency, state and u/y scaling to a plant (see module docstring).

    Parameters
    ----------
    P : GeneralizedPlant
        The plant (4.1).
    omega0 : float
        Frequency scale; the scaled plant is ``G(omega0 s_s)``.
    t, s_u, s_y : ndarray
        Diagonals of T (states), S_u (controls), S_y (measurements).
    gamma0 : float
        Common scale of w and z: the scaled norm is ``||G_zw|| / gamma0``.

    Returns
    -------
    GeneralizedPlant
        The scaled plant, with the same signal names.
    """
    t = np.asarray(t, dtype=float)
    s_u = np.asarray(s_u, dtype=float)
    s_y = np.asarray(s_y, dtype=float)
    if t.shape != (P.n,) or s_u.shape != (P.nu,) or s_y.shape != (P.ny,):
        raise DimensionError(
            f"scaling vectors must have sizes n={P.n}, nu={P.nu}, ny={P.ny}; "
            f"got {t.shape}, {s_u.shape}, {s_y.shape}.")
    r = math.sqrt(omega0)
    rg = math.sqrt(gamma0)
    Ti = 1.0 / t
    A = (Ti[:, None] * P.A * t[None, :]) / omega0
    B1 = (Ti[:, None] * P.B1) / (r * rg)
    B2 = (Ti[:, None] * P.B2 * s_u[None, :]) / r
    C1 = (P.C1 * t[None, :]) / (r * rg)
    C2 = ((1.0 / s_y)[:, None] * P.C2 * t[None, :]) / r
    D11 = np.array(P.D11) / gamma0
    D12 = P.D12 * s_u[None, :] / rg
    D21 = (1.0 / s_y)[:, None] * P.D21 / rg
    D22 = (1.0 / s_y)[:, None] * P.D22 * s_u[None, :]
    return GeneralizedPlant.from_matrices(A, B1, B2, C1, C2, D11, D12, D21, D22, w=P.w_names, u=P.u_names,
                                          z=P.z_names, y=P.y_names, states=P.state_names, name=P.name + "_scaled")


@dataclass(frozen=True)
class PlantScaling:
    """A norm-preserving scaling of a generalized plant (see module docstring).

    Attributes
    ----------
    omega0 : float
        Frequency scale (``s = omega0 s_s``).
    t : ndarray
        Diagonal of the state scaling T (``x = T x_s``).
    s_u : ndarray
        Diagonal of S_u (``u = S_u u_s``).
    s_y : ndarray
        Diagonal of S_y (``y = S_y y_s``).
    gamma0 : float
        Common scale of w and z (``gamma = gamma0 * gamma_s``).
    """

    omega0: float
    t: np.ndarray
    s_u: np.ndarray
    s_y: np.ndarray
    gamma0: float = 1.0

    @classmethod
    def identity(cls, P: GeneralizedPlant) -> "PlantScaling":
        """The trivial scaling (all factors 1)."""
        return cls(1.0, np.ones(P.n), np.ones(P.nu), np.ones(P.ny))

    def apply(self, P: GeneralizedPlant) -> GeneralizedPlant:
        """The scaled plant."""
        return transform_plant(P, omega0=self.omega0, t=self.t, s_u=self.s_u, s_y=self.s_y,
                               gamma0=self.gamma0)

    def unscale_controller(self, Ak: np.ndarray, Bk: np.ndarray, Ck: np.ndarray,
                           Dk: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Controller of the original plant from one of the scaled plant.

        ``K(s) = S_u K_s(s/omega0) S_y^-1``, realized as
        ``(omega0 Ak, sqrt(omega0) Bk S_y^-1, sqrt(omega0) S_u Ck, S_u Dk S_y^-1)``.
        """
        r = math.sqrt(self.omega0)
        iy = 1.0 / self.s_y
        return (self.omega0 * np.asarray(Ak), r * np.asarray(Bk) * iy[None, :],
                r * self.s_u[:, None] * np.asarray(Ck), self.s_u[:, None] * np.asarray(Dk) * iy[None, :])

    def X_to_original(self, X_s: np.ndarray) -> np.ndarray:
        """X of (4.15) (block of the closed-loop Lyapunov matrix P) in original coordinates: ``T^-1 X_s T^-1``."""
        ti = 1.0 / self.t
        return ti[:, None] * X_s * ti[None, :]

    def Y_to_original(self, Y_s: np.ndarray) -> np.ndarray:
        """Y of (4.15) (block of P^-1) in original coordinates: ``T Y_s T``."""
        return self.t[:, None] * Y_s * self.t[None, :]

    def to_record(self) -> dict:
        """JSON-able summary (log2 of the factors)."""
        return {"omega0": float(self.omega0), "gamma0": float(self.gamma0),
                "log2_t": np.log2(self.t).tolist(),
                "log2_s_u": np.log2(self.s_u).tolist(),
                "log2_s_y": np.log2(self.s_y).tolist()}


def auto_frequency(A: np.ndarray) -> float:
    """Geometric mean of the smallest and largest nonzero pole modulus of A (1 if none)."""
    A = np.asarray(A, dtype=float)
    if A.size == 0:
        return 1.0
    mags = np.abs(np.linalg.eigvals(A))
    big = float(np.max(mags)) if mags.size else 0.0
    if big <= 0.0 or not math.isfinite(big):
        return 1.0
    nz = mags[mags > 1e-9 * big]
    w0 = math.sqrt(float(np.min(nz)) * big)
    return float(pow2(w0))


def compute_scaling(P: GeneralizedPlant, *, omega0: float | None = None, gamma0: float = 1.0,
                    rounds: int = 3, d12_floor: float = 1e-3) -> PlantScaling:
    """Choose the scaling of :class:`PlantScaling` for a plant.

    Parameters
    ----------
    P : GeneralizedPlant
        The plant (4.1).
    omega0 : float or None
        Frequency scale; ``None`` = :func:`auto_frequency`.
    gamma0 : float
        Common w/z scale (an estimate of the optimal gamma); not chosen here.
    rounds : int
        Alternations of state balancing and u/y normalization.
    d12_floor : float
        If a column of the scaled D12 is nonzero but smaller than this (a
        nearly singular problem), the control input is scaled up until it
        equals ``d12_floor`` and the states are re-balanced (the large B2 is
        absorbed by the state scaling); likewise a row of D21 by scaling y
        down. 0 disables. Without this, D12 = 2.5e-11 next to ||B2|| = 1 on the
        gantry plant (W_z2 = 1e-10) made Clarabel fail (docs/synthesis.md).

    Returns
    -------
    PlantScaling
    """
    w0 = auto_frequency(P.A) if omega0 is None else float(omega0)
    t = np.ones(P.n)
    s_u = np.ones(P.nu)
    s_y = np.ones(P.ny)
    for _ in range(rounds):
        Ps = transform_plant(P, omega0=w0, t=t, s_u=s_u, s_y=s_y, gamma0=gamma0)
        A, B, C, _ = Ps.packed()
        t = t * balance_states(A, B, C)
        Ps = transform_plant(P, omega0=w0, t=t, s_u=s_u, s_y=s_y, gamma0=gamma0)
        cu = np.linalg.norm(np.vstack([Ps.B2, Ps.D12]), axis=0)
        ry = np.linalg.norm(np.hstack([Ps.C2, Ps.D21]), axis=1)
        s_u = s_u * np.where(cu > 0, pow2(1.0 / np.where(cu > 0, cu, 1.0)), 1.0)
        s_y = s_y * np.where(ry > 0, pow2(np.where(ry > 0, ry, 1.0)), 1.0)
    if d12_floor > 0 and (P.nu or P.ny):
        # nearly singular D12 (e.g. W_z2 = 1e-10): raise u so that the D12 column is not lost
        # in rounding next to B2; likewise lower y for a nearly singular D21 row; then
        # re-balance the states (the large B2 / C2 are absorbed by T)
        Ps = transform_plant(P, omega0=w0, t=t, s_u=s_u, s_y=s_y, gamma0=gamma0)
        cd = np.linalg.norm(Ps.D12, axis=0)
        rd = np.linalg.norm(Ps.D21, axis=1)
        up = np.where((cd > 0) & (cd < d12_floor), d12_floor / np.where(cd > 0, cd, 1.0), 1.0)
        uy = np.where((rd > 0) & (rd < d12_floor), d12_floor / np.where(rd > 0, rd, 1.0), 1.0)
        if np.any(up > 1.0) or np.any(uy > 1.0):
            s_u = s_u * pow2(up)
            s_y = s_y / pow2(uy)
            for _ in range(rounds):
                Ps = transform_plant(P, omega0=w0, t=t, s_u=s_u, s_y=s_y, gamma0=gamma0)
                A, B, C, _ = Ps.packed()
                t = t * balance_states(A, B, C)
    return PlantScaling(w0, t, s_u, s_y, float(gamma0))


def transform_gridded(plant: Gridded, scaling: PlantScaling) -> Gridded:
    """A gridded plant (4.12) in the coordinates of a :class:`PlantScaling`.

    Every sample (and the evaluator) is mapped by ``scaling.apply``; the rate
    bounds become per scaled time unit (``theta_dot / omega0``, since
    ``s = omega0 s_s``). One transform for all grid points keeps X(theta),
    Y(theta) and their derivatives in common coordinates.
    """
    w0 = float(scaling.omega0)
    params = tuple(replace(p, rate_bounds=tuple(float(r) / w0 for r in p.rate_bounds)) for p in plant.parameters)
    return plant.map(scaling.apply).with_parameters(params)

