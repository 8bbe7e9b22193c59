"""Belt-drive transmission (2.23)-(2.24) and its inner-loop compensation (3.1)-(3.6).

The complete moving mass M (joint + beam + head) is taken as rigid here, as in
Section 2.2.2: with the flexible beam attached, the transmission of Section 3.2
still sees only the force F_t = k y~.

Signal names: ``T_1`` motor torque [N m], ``u_tilde`` transformed input of
(3.3) [N], ``r_tilde`` inner-loop reference [m], ``e_tilde`` = r~ - y~ [m],
``u_K`` force command of the outer loop [N], ``u_B`` actuator force [N],
``y`` load position [m], ``phi_1`` pulley angle [rad], ``y_tilde`` = r_1 phi_1 - y
[m], ``F_t`` = k y~ belt force on the load [N].
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np

from gantry._validate import require_one_of, require_positive
from gantry.params import GantryParameters, InnerLoopParameters, PROTOTYPE

__all__ = ["BeltDrive", "belt_drive", "inner_loop_compensator", "ideal_actuator",
           "compensated_transmission"]


@dataclass(frozen=True)
class BeltDrive:
    """Belt drive with rigid load mass, (2.23)-(2.24).

    .. math::

        M\\ddot y = k(r_1\\varphi_1 - y), \\qquad
        J_1\\ddot\\varphi_1 = -r_1 k (r_1\\varphi_1 - y) + T_1

    Attributes
    ----------
    M : float
        Complete moving mass [kg] (default M_J + M_B + M_H = 23.7 kg).
    r_1 : float
        Driving pulley radius [m].
    J_1 : float
        Driving pulley + motor inertia [kg m^2].
    k : float
        Belt spring constant [N/m].
    """

    M: float
    r_1: float
    J_1: float
    k: float

    def __post_init__(self) -> None:
        for name in ("M", "r_1", "J_1", "k"):
            require_positive(name, getattr(self, name))

    @property
    def M_tilde(self) -> float:
        """M~ = (1/M + r_1^2/J_1)^{-1} of (3.3) [kg]."""
        return 1.0 / (1.0 / self.M + self.r_1 ** 2 / self.J_1)

    @property
    def torque_gain(self) -> float:
        """g with T_1 = g u~, g = r_1 (1 + J_1/(r_1^2 M)) (inverse of (3.3)) [m]."""
        return self.r_1 * (1.0 + self.J_1 / (self.r_1 ** 2 * self.M))

    def u_tilde(self, T_1: float | np.ndarray) -> float | np.ndarray:
        """Transformed input u~ = (1 + J_1/(r_1^2 M))^{-1} T_1 / r_1 of (3.3) [N]."""
        return np.asarray(T_1, dtype=float) / self.torque_gain if np.ndim(T_1) else float(T_1) / self.torque_gain

    def torque(self, u_tilde: float | np.ndarray) -> float | np.ndarray:
        """Motor torque T_1 = r_1 (1 + J_1/(r_1^2 M)) u~, the inverse of (3.3) [N m]."""
        return np.asarray(u_tilde, dtype=float) * self.torque_gain if np.ndim(u_tilde) else float(u_tilde) * self.torque_gain

    def state_space(self) -> control.StateSpace:
        """(2.23)-(2.24): states [y, dy, phi_1, dphi_1], input T_1, outputs [y, phi_1, y_tilde, F_t]."""
        import control  # lazily: python-control costs ~1 s to import

        M, r1, J1, k = self.M, self.r_1, self.J_1, self.k
        A = np.array([[0.0, 1.0, 0.0, 0.0],
                      [-k / M, 0.0, k * r1 / M, 0.0],
                      [0.0, 0.0, 0.0, 1.0],
                      [r1 * k / J1, 0.0, -r1 ** 2 * k / J1, 0.0]])
        B = np.array([[0.0], [0.0], [0.0], [1.0 / J1]])
        C = np.array([[1.0, 0.0, 0.0, 0.0],
                      [0.0, 0.0, 1.0, 0.0],
                      [-1.0, 0.0, r1, 0.0],
                      [-k, 0.0, k * r1, 0.0]])
        return control.ss(A, B, C, np.zeros((4, 1)), inputs=["T_1"],
                          outputs=["y", "phi_1", "y_tilde", "F_t"],
                          states=["y", "dy", "phi_1", "dphi_1"], name="belt_drive")

    def transformed_state_space(self) -> control.StateSpace:
        """(3.1)-(3.2): states [y, dy, y_tilde, dy_tilde], input u_tilde, outputs [y, y_tilde, F_t].

        .. math:: M\\ddot y = k\\tilde y, \\qquad \\tilde M \\ddot{\\tilde y} = -k\\tilde y + \\tilde u
        """
        import control  # lazily: python-control costs ~1 s to import

        M, Mt, k = self.M, self.M_tilde, self.k
        A = np.array([[0.0, 1.0, 0.0, 0.0],
                      [0.0, 0.0, k / M, 0.0],
                      [0.0, 0.0, 0.0, 1.0],
                      [0.0, 0.0, -k / Mt, 0.0]])
        B = np.array([[0.0], [0.0], [0.0], [1.0 / Mt]])
        C = np.array([[1.0, 0.0, 0.0, 0.0],
                      [0.0, 0.0, 1.0, 0.0],
                      [0.0, 0.0, k, 0.0]])
        return control.ss(A, B, C, np.zeros((3, 1)), inputs=["u_tilde"],
                          outputs=["y", "y_tilde", "F_t"],
                          states=["y", "dy", "y_tilde", "dy_tilde"], name="belt_drive_transformed")


def belt_drive(params: GantryParameters | None = None, M: float | None = None) -> BeltDrive:
    """Build the belt drive (2.23)-(2.24) from the parameters.

    Parameters
    ----------
    params : GantryParameters, optional
        Default :data:`gantry.params.PROTOTYPE` (Table 2.1).
    M : float, optional
        Load mass [kg]; default the complete moving mass M_J + M_B + M_H.
    """
    if params is None:
        params = PROTOTYPE
    if M is None:
        M = params.total_mass
    t = params.transmission
    return BeltDrive(M=require_positive("M", M), r_1=t.r_1, J_1=t.J_1, k=t.k)


def inner_loop_matrices(inner: InnerLoopParameters, drive: BeltDrive):
    """(A_K, B_K, C_K, D_K) of the inner-loop compensator (3.5) as arrays (see :func:`inner_loop_compensator`)."""
    w, z, a = inner.omega_t, inner.zeta_t, inner.alpha_t
    Mt, k = drive.M_tilde, drive.k
    tzw = 2.0 * z * w
    A_K = np.array([[-(tzw + a)]])
    B_K = np.array([[tzw * a * (tzw + a), -tzw * (w ** 2 + tzw * a + a ** 2)]])
    C_K = np.array([[Mt]])
    D_K = np.array([[k - tzw * a * Mt, -k + Mt * (w ** 2 + tzw * a)]])
    return A_K, B_K, C_K, D_K


def inner_loop_compensator(inner: InnerLoopParameters, drive: BeltDrive) -> control.StateSpace:
    """Inner-loop transmission compensator (3.5).

    .. math::

        \\tilde A_K = -(2\\tilde\\zeta\\tilde\\omega + \\tilde\\alpha),\\quad
        \\tilde B_K = [2\\tilde\\zeta\\tilde\\omega\\tilde\\alpha(2\\tilde\\zeta\\tilde\\omega+\\tilde\\alpha),\\;
                      -2\\tilde\\zeta\\tilde\\omega(\\tilde\\omega^2 + 2\\tilde\\zeta\\tilde\\omega\\tilde\\alpha + \\tilde\\alpha^2)],

        \\tilde C_K = \\tilde M,\\quad
        \\tilde D_K = [k - 2\\tilde\\zeta\\tilde\\omega\\tilde\\alpha\\tilde M,\\;
                      -k + \\tilde M(\\tilde\\omega^2 + 2\\tilde\\zeta\\tilde\\omega\\tilde\\alpha)]

    Inputs ``r_tilde``, ``e_tilde`` (= r~ - y~), output ``u_tilde``; state ``xK``.
    """
    import control  # lazily: python-control costs ~1 s to import

    A_K, B_K, C_K, D_K = inner_loop_matrices(inner, drive)
    return control.ss(A_K, B_K, C_K, D_K, inputs=["r_tilde", "e_tilde"], outputs=["u_tilde"],
                      states=["xK"], name="inner_loop")


def ideal_actuator(inner: InnerLoopParameters | None = None) -> control.StateSpace:
    """Ideal actuator dynamics (3.6) = (3.4) from u_K to u_B.

    .. math::

        A_T = \\begin{bmatrix}0 & 1\\\\ -\\tilde\\omega^2 & -2\\tilde\\zeta\\tilde\\omega\\end{bmatrix},\\;
        B_T = \\begin{bmatrix}0\\\\ \\tilde\\omega^2\\end{bmatrix},\\;
        C_T = [1\\;0],\\; D_T = 0

    Input ``u_K`` [N], output ``u_B`` [N], states ``xT1``, ``xT2``.
    """
    import control  # lazily: python-control costs ~1 s to import

    if inner is None:
        inner = PROTOTYPE.inner_loop
    w, z = inner.omega_t, inner.zeta_t
    A = np.array([[0.0, 1.0], [-w ** 2, -2.0 * z * w]])
    B = np.array([[0.0], [w ** 2]])
    C = np.array([[1.0, 0.0]])
    return control.ss(A, B, C, np.zeros((1, 1)), inputs=["u_K"], outputs=["u_B"],
                      states=["xT1", "xT2"], name="actuator")


_CT_OUTPUTS = ("F_t", "y", "phi_1", "y_tilde", "u_tilde", "T_1")


def compensated_transmission(inner: InnerLoopParameters, drive: BeltDrive, *,
                             outputs: Sequence[str] = ("F_t",), reduced: bool = False) -> control.StateSpace:
    """Compensator (3.5) closed around the belt drive (2.23)-(2.24), r~ = u_K / k.

    The compensator measures y and phi_1 (y~ = r_1 phi_1 - y), its output u~ is
    turned into the motor torque T_1 by inverting (3.3). From u_K to the belt
    force F_t = k y~ this equals (3.4)/(3.6) exactly (after a stable pole-zero
    cancellation at -alpha~, and with the load states unobservable from F_t).

    Parameters
    ----------
    inner : InnerLoopParameters
        omega~, zeta~, alpha~ (Section 3.2).
    drive : BeltDrive
        The transmission with its rigid load mass.
    outputs : sequence of {"F_t", "y", "phi_1", "y_tilde", "u_tilde", "T_1"}
        Outputs of the returned system.
    reduced : bool
        If True, return the exact 3-state realization in the coordinates of
        (3.1)-(3.2) (states ``y_tilde``, ``dy_tilde``, ``xK``) without the load
        states y, dy, which are unobservable from F_t, y~, u~ and T_1 and carry
        a double pole at s = 0 (a problem for H-infinity synthesis). Outputs
        "y" and "phi_1" are then not available.

    Returns
    -------
    control.StateSpace
        Input ``u_K``; states y, dy, phi_1, dphi_1, xK (or y_tilde, dy_tilde, xK).
    """
    import control  # lazily: python-control costs ~1 s to import

    if isinstance(outputs, str):
        outputs = (outputs,)
    allowed = _CT_OUTPUTS[:1] + _CT_OUTPUTS[3:] if reduced else _CT_OUTPUTS
    for o in outputs:
        require_one_of("outputs", o, allowed)
    A_K, B_K, C_K, D_K = inner_loop_matrices(inner, drive)
    a, b1, b2 = A_K[0, 0], B_K[0, 0], B_K[0, 1]
    mt, d1, d2 = C_K[0, 0], D_K[0, 0], D_K[0, 1]
    if reduced:
        return _reduced_compensated(drive, outputs, a, b1, b2, mt, d1, d2)
    plant = drive.state_space()
    Ad, Bd = plant.A, plant.B
    C_yt = np.array([[-1.0, 0.0, drive.r_1, 0.0]])
    g, k = drive.torque_gain, drive.k
    # u~ = mt xK + (d1 + d2) r - d2 y~,   r = u_K / k,   T_1 = g u~
    Cu = np.hstack([-d2 * C_yt, [[mt]]])
    Du = np.array([[(d1 + d2) / k]])
    A = np.block([[Ad - g * d2 * Bd @ C_yt, g * mt * Bd],
                  [-b2 * C_yt, np.array([[a]])]])
    B = np.vstack([g * Bd * (d1 + d2) / k, [[(b1 + b2) / k]]])
    rows = {
        "F_t": (np.hstack([k * C_yt, [[0.0]]]), np.zeros((1, 1))),
        "y": (np.array([[1.0, 0, 0, 0, 0]]), np.zeros((1, 1))),
        "phi_1": (np.array([[0.0, 0, 1, 0, 0]]), np.zeros((1, 1))),
        "y_tilde": (np.hstack([C_yt, [[0.0]]]), np.zeros((1, 1))),
        "u_tilde": (Cu, Du),
        "T_1": (g * Cu, g * Du),
    }
    C = np.vstack([rows[o][0] for o in outputs])
    D = np.vstack([rows[o][1] for o in outputs])
    return control.ss(A, B, C, D, inputs=["u_K"], outputs=list(outputs),
                      states=["y", "dy", "phi_1", "dphi_1", "xK"], name="compensated_transmission")


def _reduced_compensated(drive: BeltDrive, outputs: Sequence[str], a: float, b1: float, b2: float,
                         mt: float, d1: float, d2: float) -> control.StateSpace:
    """(3.2) + (3.5) in states [y~, dy~, xK]: M~ y~'' = -k y~ + u~, r~ = u_K / k."""
    import control  # lazily: python-control costs ~1 s to import

    k, Mt, g = drive.k, drive.M_tilde, drive.torque_gain
    A = np.array([[0.0, 1.0, 0.0],
                  [(-k - d2) / Mt, 0.0, mt / Mt],
                  [-b2, 0.0, a]])
    B = np.array([[0.0], [(d1 + d2) / (k * Mt)], [(b1 + b2) / k]])
    Cu, Du = np.array([[-d2, 0.0, mt]]), np.array([[(d1 + d2) / k]])
    rows = {
        "F_t": (np.array([[k, 0.0, 0.0]]), np.zeros((1, 1))),
        "y_tilde": (np.array([[1.0, 0.0, 0.0]]), np.zeros((1, 1))),
        "u_tilde": (Cu, Du),
        "T_1": (g * Cu, g * Du),
    }
    C = np.vstack([rows[o][0] for o in outputs])
    D = np.vstack([rows[o][1] for o in outputs])
    return control.ss(A, B, C, D, inputs=["u_K"], outputs=list(outputs),
                      states=["y_tilde", "dy_tilde", "xK"], name="compensated_transmission")
