"""The LPV beam model (2.17)-(2.22) and the design model of Section 3.3.

Galerkin's method with the rigid mode and N flexible modes (2.11)-(2.15) gives

.. math::

    M(x_H)\\ddot q + C_d \\dot q + K q = B_f F,\\qquad
    M(x_H) = I + M_H W(x_H) W^T(x_H),

    C_d = \\mathrm{diag}(2\\zeta_i\\omega_i),\\quad K = \\mathrm{diag}(\\omega_i^2),\\quad
    B_f = [W(0), W(l)],\\quad F = [F_0, F_l]^T,

and the first-order form (2.22) with x_B = [q, dq/dt]. Outputs (2.19)-(2.21):
y_J = W(0)^T q, y_H = W(x_H)^T q, y_T = W(l)^T q.

Signal names of :meth:`LPVBeam.state_space`: inputs ``F_0`` (force at the
joint, "joint"), ``F_l`` (force at the tip, "tip"), ``F_H`` (force at the head,
"head": an extra input not in (2.17), W(x_H)); outputs ``y_J``, ``y_T``,
``y_H`` and the velocities ``v_J``, ``v_T``, ``v_H``; states ``q0..qN``,
``dq0..dqN``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from gantry._validate import require_in_range, require_nonnegative, require_one_of
from gantry.errors import ParameterError
from gantry.model.modes import BeamModes, beam_modes
from gantry.params import GantryParameters, PROTOTYPE

__all__ = ["LPVBeam", "lpv_beam"]

_POSITIONS = {"joint": "y_J", "tip": "y_T", "head": "y_H"}
_VELOCITIES = {"joint_velocity": "v_J", "tip_velocity": "v_T", "head_velocity": "v_H"}
_INPUTS = {"joint": "F_0", "tip": "F_l", "head": "F_H"}


@dataclass(frozen=True)
class LPVBeam:
    """Beam with moving head mass as an LPV system in x_H (2.17), (2.22).

    Attributes
    ----------
    modes : BeamModes
        Rigid + N flexible modes (2.7)-(2.9).
    M_H : float
        Head mass [kg] (Table 2.1: 7.57), >= 0.
    """

    modes: BeamModes
    M_H: float

    def __post_init__(self) -> None:
        require_nonnegative("M_H", self.M_H)

    # ------------------------------------------------------------------ basics
    @property
    def N(self) -> int:
        """Number of flexible modes."""
        return self.modes.N

    @property
    def n_states(self) -> int:
        """Order 2 (N + 1) of (2.22)."""
        return 2 * (self.N + 1)

    @property
    def state_names(self) -> list[str]:
        """State names q0..qN, dq0..dqN of x_B in (2.22)."""
        n = self.N + 1
        return [f"q{i}" for i in range(n)] + [f"dq{i}" for i in range(n)]

    def _x_H(self, x_H: float) -> float:
        return require_in_range("x_H", x_H, 0.0, self.modes.beam.l)

    def M(self, x_H: float) -> np.ndarray:
        """Mass matrix M(x_H) = I + M_H W(x_H) W(x_H)^T of (2.17), from (2.15)."""
        w = self.modes.W(self._x_H(x_H))
        return np.eye(self.N + 1) + self.M_H * np.outer(w, w)

    def M_inv(self, x_H: float) -> np.ndarray:
        """Inverse of M(x_H) (2.17) by the Sherman-Morrison formula.

        .. math:: M^{-1} = I - \\frac{M_H\\, w w^T}{1 + M_H w^T w}, \\quad w = W(x_H)
        """
        w = self.modes.W(self._x_H(x_H))
        return np.eye(self.N + 1) - (self.M_H / (1.0 + self.M_H * (w @ w))) * np.outer(w, w)

    def acceleration(self, x_H: float, q: np.ndarray, dq: np.ndarray, F: np.ndarray,
                     *, inputs: Sequence[str] = ("joint", "tip")) -> np.ndarray:
        """Generalized accelerations from (2.17): M^{-1}(x_H) (B_f F - C_d dq - K q).

        Parameters
        ----------
        x_H : float
            Head position [m] (may vary in time; (2.17) is used as written, with
            M(x_H(t)) and no dM/dt term).
        q, dq : array_like
            Generalized coordinates and velocities, shape (N+1,).
        F : array_like
            Forces on the selected ``inputs`` [N]; default F = [F_0, F_l] of (2.17).
        inputs : sequence of {"joint", "tip", "head"}
            Where the forces act.
        """
        x_H = self._x_H(x_H)
        w = self.modes.W(x_H)
        Bf = self._force_columns(inputs, x_H)
        om = self.modes.omega
        rhs = Bf @ np.atleast_1d(np.asarray(F, dtype=float)) - 2.0 * self.modes.zeta * om * np.asarray(dq) \
            - om ** 2 * np.asarray(q)
        return rhs - (self.M_H * (w @ rhs) / (1.0 + self.M_H * (w @ w))) * w

    @property
    def C_d(self) -> np.ndarray:
        """Damping matrix C_d = diag(2 zeta_i omega_i) of (2.17)."""
        return np.diag(2.0 * self.modes.zeta * self.modes.omega)

    @property
    def K(self) -> np.ndarray:
        """Stiffness matrix K = diag(omega_i^2) of (2.17)."""
        return np.diag(self.modes.omega ** 2)

    @property
    def B_f(self) -> np.ndarray:
        """Input matrix B_f = [W(0), W(l)] of (2.17), shape (N+1, 2)."""
        return np.column_stack([self.modes.W(0.0), self.modes.W(self.modes.beam.l)])

    def _force_columns(self, inputs: Sequence[str], x_H: float) -> np.ndarray:
        if isinstance(inputs, str):
            inputs = (inputs,)
        cols = []
        for name in inputs:
            require_one_of("inputs", name, list(_INPUTS))
            x = {"joint": 0.0, "tip": self.modes.beam.l, "head": x_H}[name]
            cols.append(self.modes.W(x))
        if not cols:
            raise ParameterError("The 'inputs' parameter must name at least one force. Got () instead.")
        return np.column_stack(cols)

    def output_row(self, which: str, x_H: float | None = None) -> np.ndarray:
        """Output row of C_B for y_J, y_T, y_H (2.19)-(2.21) or their velocities.

        Parameters
        ----------
        which : {"joint", "tip", "head", "joint_velocity", "tip_velocity", "head_velocity"}
            ``"joint"`` -> [W(0)^T, 0] (2.19), ``"head"`` -> [W(x_H)^T, 0] (2.20),
            ``"tip"`` -> [W(l)^T, 0] (2.21); ``*_velocity`` -> [0, W^T].
        x_H : float, optional
            Head position [m]; required for ``"head"`` outputs.

        Returns
        -------
        numpy.ndarray
            Shape (2 (N+1),).
        """
        require_one_of("which", which, list(_POSITIONS) + list(_VELOCITIES))
        base = which.replace("_velocity", "")
        if base == "head":
            if x_H is None:
                raise ParameterError("The 'x_H' parameter is required for head outputs. Got None instead.")
            x = self._x_H(x_H)
        else:
            x = 0.0 if base == "joint" else self.modes.beam.l
        w = self.modes.W(x)
        z = np.zeros_like(w)
        return np.concatenate([z, w]) if which.endswith("_velocity") else np.concatenate([w, z])

    # ------------------------------------------------------------ state space
    def A_B(self, x_H: float) -> np.ndarray:
        """System matrix A_B(x_H) of (2.22)."""
        n = self.N + 1
        Minv = self.M_inv(x_H)
        return np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ self.K, -Minv @ self.C_d]])

    def B_B(self, x_H: float, inputs: Sequence[str] = ("joint", "tip")) -> np.ndarray:
        """Input matrix B_B(x_H) = [0; M^{-1}(x_H) B_f] of (2.22).

        ``inputs`` selects the columns: "joint" (F_0, W(0)), "tip" (F_l, W(l)),
        "head" (a force at the head, W(x_H)). The default is B_f of (2.17);
        Section 3.3 uses ("joint",).
        """
        x_H = self._x_H(x_H)
        n = self.N + 1
        Bf = self._force_columns(inputs, x_H)
        return np.vstack([np.zeros((n, Bf.shape[1])), self.M_inv(x_H) @ Bf])

    def C_B(self, x_H: float | None = None, outputs: Sequence[str] = ("joint",)) -> np.ndarray:
        """Output matrix C_B of (2.22), rows from :meth:`output_row` (Section 3.3)."""
        if isinstance(outputs, str):
            outputs = (outputs,)
        return np.vstack([self.output_row(o, x_H) for o in outputs])

    def state_space(self, x_H: float, *, inputs: Sequence[str] = ("joint",),
                    outputs: Sequence[str] = ("joint",)) -> control.StateSpace:
        """Frozen-x_H LTI model (A_B, B_B, C_B) of (2.22) with named signals.

        Parameters
        ----------
        x_H : float
            Head position, 0 <= x_H <= l [m].
        inputs : sequence of {"joint", "tip", "head"}
            Forces F_0, F_l, F_H [N]. Section 3.3 uses ("joint",).
        outputs : sequence of {"joint", "tip", "head", "joint_velocity", ...}
            Named y_J, y_T, y_H, v_J, v_T, v_H [m, m/s].

        Returns
        -------
        control.StateSpace
            States q0..qN, dq0..dqN.
        """
        import control  # lazily: python-control costs ~1 s to import

        if isinstance(inputs, str):
            inputs = (inputs,)
        if isinstance(outputs, str):
            outputs = (outputs,)
        A = self.A_B(x_H)
        B = self.B_B(x_H, inputs)
        C = self.C_B(x_H, outputs)
        D = np.zeros((C.shape[0], B.shape[1]))
        names_out = [_POSITIONS.get(o) or _VELOCITIES[o] for o in outputs]
        return control.ss(A, B, C, D, inputs=[_INPUTS[i] for i in inputs], outputs=names_out,
                          states=self.state_names, name="beam")

    def eigenvalues(self, x_H: float) -> np.ndarray:
        """Eigenvalues of A_B(x_H) (2.22), sorted by ascending |Im|, then Re."""
        ev = np.linalg.eigvals(self.A_B(x_H))
        return ev[np.lexsort((ev.real, np.abs(ev.imag)))]

    def bending_frequencies(self, x_H: float) -> np.ndarray:
        """Undamped natural frequencies of the N flexible modes at x_H [rad/s], ascending.

        Square roots of the generalized eigenvalues of K v = omega^2 M(x_H) v
        (2.17) without damping; the rigid mode (omega = 0) is dropped.
        """
        from scipy.linalg import eigh

        lam = eigh(self.K, self.M(x_H), eigvals_only=True)
        lam = np.sort(np.clip(lam, 0.0, None))
        return np.sqrt(lam[1:])


def lpv_beam(params: GantryParameters | None = None, N: int = 5) -> LPVBeam:
    """Build the LPV beam (2.17)/(2.22) for the given parameters.

    Parameters
    ----------
    params : GantryParameters, optional
        Robot data (default :data:`gantry.params.PROTOTYPE`); uses ``params.beam``
        and ``params.head.M_H``.
    N : int
        Number of flexible modes (thesis: 5 for simulation, 1 for design, Section 3.3).
    """
    if params is None:
        params = PROTOTYPE
    return LPVBeam(modes=beam_modes(params.beam, N), M_H=params.head.M_H)
