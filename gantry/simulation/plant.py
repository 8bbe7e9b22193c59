"""Numerical data of the simulated y-axis plant, taken from :mod:`gantry.model`.

The simulator integrates, at every internal step, the LPV beam (2.17) whose
mass matrix ``M(x_H(t)) = I + M_H W(x_H(t)) W(x_H(t))^T`` follows the actual
head position, coupled at the joint to the belt drive (2.23)-(2.24):

.. math::

    M(x_H)\\ddot q + C_d \\dot q + K q = W(0)\\,(F_{ty} - F_{fy0}) - W(l)\\,F_{fyl},
    \\qquad F_{ty} = k (r_1\\varphi_1 - y_J),\\quad y_J = W(0)^T q,

    J_1 \\ddot\\varphi_1 = -r_1 F_{ty} + T_1 .

This module only collects the arrays (omega_i, zeta_i, W(0), W(l), and W along
the head trajectory) so the numba kernel needs no Python objects.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np

from gantry.params import GantryParameters, PROTOTYPE


@dataclass(frozen=True)
class PlantArrays:
    """Modal data of the beam (2.17) and transmission data (2.23)-(2.24).

    Attributes
    ----------
    omega, zeta : ndarray, shape (N+1,)
        Natural frequencies [rad/s] and damping ratios of the modes (Table 2.2).
    W0, Wl : ndarray, shape (N+1,)
        Mode shapes at the joint W(0) and at the tip W(l) [1/sqrt(kg)].
    M_H : float
        Head mass [kg].
    r_1, J_1, k : float
        Pulley radius [m], pulley + motor inertia [kg m^2], belt stiffness [N/m].
    M_total : float
        M = M_J + M_B + M_H used in (3.3) [kg].
    l : float
        Beam length [m].
    """

    omega: np.ndarray
    zeta: np.ndarray
    W0: np.ndarray
    Wl: np.ndarray
    M_H: float
    r_1: float
    J_1: float
    k: float
    M_total: float
    l: float
    _modes: object
    _grid: np.ndarray = field(repr=False)
    _Wg: np.ndarray = field(repr=False)
    _dWg: np.ndarray = field(repr=False)

    def W(self, x: np.ndarray | float) -> np.ndarray:
        """Mode shapes W(x) (2.8) from gantry.model; shape (len(x), N+1) for an array x."""
        return np.asarray(self._modes.W(x), dtype=float)

    def W_fast(self, x: np.ndarray) -> np.ndarray:
        """W(x) by cubic Hermite interpolation of W and W' tabulated every l/8000.

        The interpolation error is below (alpha_N h)^4 / 384 ~ 1e-15 relative
        for N = 5 (h = 1e-4 m); used for the head trajectory tables, where W is
        needed at tens of thousands of positions.
        """
        x = np.clip(np.asarray(x, dtype=float).ravel(), 0.0, self.l)
        g = self._grid
        hstep = g[1] - g[0]
        i = np.minimum((x / hstep).astype(np.int64), g.size - 2)
        s = ((x - g[i]) / hstep)[:, None]
        h00 = 2 * s ** 3 - 3 * s ** 2 + 1
        h10 = s ** 3 - 2 * s ** 2 + s
        h01 = -2 * s ** 3 + 3 * s ** 2
        h11 = s ** 3 - s ** 2
        return (h00 * self._Wg[i] + h10 * hstep * self._dWg[i]
                + h01 * self._Wg[i + 1] + h11 * hstep * self._dWg[i + 1])

    def hermite_tables(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(grid, W(grid), W'(grid)): the tables of :meth:`W_fast`, for the fused simulation kernel.

        ``grid`` is uniform on [0, l] (8001 points); ``W(grid)`` and ``W'(grid)``
        have shape (8001, N+1).
        """
        return self._grid, self._Wg, self._dWg

    @property
    def n_modes(self) -> int:
        """N + 1 (rigid + flexible modes)."""
        return int(self.omega.size)


@lru_cache(maxsize=16)
def plant_arrays(params: GantryParameters = PROTOTYPE, *, N: int = 5) -> PlantArrays:
    """Collect the simulation arrays from :func:`gantry.model.beam.lpv_beam` (2.17).

    Parameters
    ----------
    params : GantryParameters
        Robot data (Table 2.1).
    N : int, keyword-only
        Number of flexible modes (thesis simulation model: 5, Section 3.3).

    Results are cached per (params, N) (both immutable).
    """
    from gantry.model.beam import lpv_beam

    beam = lpv_beam(params, N=N)
    modes = beam.modes
    l = params.beam.l
    grid = np.linspace(0.0, l, 8001)
    t = params.transmission
    return PlantArrays(
        omega=np.array(modes.omega, dtype=float),
        zeta=np.array(modes.zeta, dtype=float),
        W0=np.array(modes.W(0.0), dtype=float),
        Wl=np.array(modes.W(l), dtype=float),
        M_H=float(params.head.M_H),
        r_1=float(t.r_1), J_1=float(t.J_1), k=float(t.k),
        M_total=float(params.total_mass), l=float(l),
        _modes=modes, _grid=grid,
        _Wg=np.asarray(modes.W(grid), dtype=float), _dWg=np.asarray(modes.W_derivative(grid, 1), dtype=float),
    )
