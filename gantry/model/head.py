"""Placement head on the x-axis as a point mass, (2.25).

.. math:: M_H \\ddot x_H(t) = F_{tx}(t) - F_{fx}(t)

The thesis gives no friction data for the x-axis; :meth:`HeadMass.rhs` takes the
friction force F_fx as an input (e.g. from :func:`gantry.model.friction.friction_force`).
The simulated x-axis (its friction and gantry's servo) is
:class:`gantry.simulation.scenario.HeadAxis`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from gantry._validate import require_positive
from gantry.params import PROTOTYPE, HeadParameters

__all__ = ["HeadMass", "head_mass"]


@dataclass(frozen=True)
class HeadMass:
    """Point-mass head (2.25).

    Attributes
    ----------
    M_H : float
        Head mass [kg] (Table 2.1: 7.57), > 0.
    """

    M_H: float

    def __post_init__(self) -> None:
        require_positive("M_H", self.M_H)

    def acceleration(self, F_tx: float | np.ndarray, F_fx: float | np.ndarray = 0.0) -> float | np.ndarray:
        """Head acceleration (F_tx - F_fx) / M_H of (2.25) [m/s^2]."""
        return (np.asarray(F_tx, dtype=float) - np.asarray(F_fx, dtype=float)) / self.M_H

    def rhs(self, t: float, x: np.ndarray, F_tx: float, F_fx: float = 0.0) -> np.ndarray:
        """ODE right-hand side d/dt [x_H, dx_H] of (2.25), signature usable by ``solve_ivp``."""
        return np.array([x[1], (F_tx - F_fx) / self.M_H])

    def state_space(self) -> control.StateSpace:
        """(2.25) as LTI system: states [x_H, dx_H], inputs [F_tx, F_fx], outputs [x_H, dx_H]."""
        import control  # lazily: python-control costs ~1 s to import

        A = np.array([[0.0, 1.0], [0.0, 0.0]])
        B = np.array([[0.0, 0.0], [1.0 / self.M_H, -1.0 / self.M_H]])
        return control.ss(A, B, np.eye(2), np.zeros((2, 2)), inputs=["F_tx", "F_fx"],
                          outputs=["x_H", "dx_H"], states=["x_H", "dx_H"], name="head")


def head_mass(head: HeadParameters | None = None) -> HeadMass:
    """Build the head model (2.25) from :class:`HeadParameters` (default prototype)."""
    if head is None:
        head = PROTOTYPE.head
    return HeadMass(M_H=head.M_H)
