"""The linear y-axis loop: from the force command u_K to the measured positions, built from named blocks.

Three readings of the same physics, each the series / feedback connection of blocks
(:func:`gantry.systems.build_generalized_plant`); a test shows that they agree where they should:

* :func:`loop_model` with ``actuator="ideal"`` -- the design model of Section 3.3: the ideal actuator (3.6)
  in series with the beam (2.22) (joint force only, friction excluded);
* :func:`loop_model` with ``actuator="compensated"`` -- the compensated belt drive (3.5) + (2.23)-(2.24)
  with its rigid load model, reduced to its minimal part, in series with the beam;
* :func:`evaluation_loop` -- the belt drive coupled to the flexible beam at the joint,
  ``F_t = k (r_1 phi_1 - y_J)``, with the inner-loop compensator (3.5) *designed for the nominal k and M*
  (it does not know the actual belt stiffness), the head mass in ``M(x_H) = I + M_H W W^T`` and the
  viscous part ``F_v v`` of the friction (2.16) split between the joint and the tip guides; the Coulomb
  part is a bounded disturbance and does not enter stability. The robustness analysis perturbs its
  :class:`LoopParameters` (belt stiffness, friction, head mass).

Ports: input ``u_K`` [N]; outputs ``y_J`` (and ``y_T``) [m].
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

import control
import numpy as np

from gantry._validate import require_in_range, require_int_at_least, require_nonnegative, require_positive
from gantry.blocks.actuator import actuator_block
from gantry.blocks.beam import beam_block
from gantry.model.beam import LPVBeam, lpv_beam
from gantry.model.modes import beam_modes
from gantry.model.transmission import belt_drive, inner_loop_compensator
from gantry.params import PROTOTYPE, GantryParameters
from gantry.errors import DimensionError
from gantry.systems.connect import build_generalized_plant, gain_block, ss_block, sum_block
from gantry.systems.lft import abcd, closed_loop_matrices

__all__ = ["loop_model", "evaluation_loop", "error_loop_matrix", "LoopParameters"]

_OUT = {"joint": "y_J", "tip": "y_T"}
_ERRORS = {"e_J": "y_J", "e_T": "y_T"}


def loop_model(params: GantryParameters = PROTOTYPE, *, x_H: float = 0.5, N: int = 1, actuator: str = "ideal",
               outputs: Sequence[str] = ("joint",), joint_damping: float = 0.0) -> control.StateSpace:
    """The actuator in series with the N-mode beam: u_K to ``y_J`` (and ``y_T``), Section 3.3.

    Parameters
    ----------
    params : GantryParameters
    x_H : float
        Frozen head position [m].
    N : int
        Flexible modes (design: 1; simulation: 5).
    actuator : {"ideal", "compensated"}
        The ideal actuator (3.6), or the compensated belt drive (module docstring).
    outputs : sequence of {"joint", "tip"}
    joint_damping : float
        Linear viscous friction c >= 0 at the joint, F_0 = u_B - c v_J [N s/m] (the viscous part F_v of
        (2.16) is 100; the saturation that replaces sgn(v) acts like c = F_c * 1e4 = 5e5 near standstill).

    Returns
    -------
    control.StateSpace
        States: actuator, then beam (q, dq).
    """
    c = require_nonnegative("joint_damping", joint_damping)
    outs = tuple(outputs)
    beam = beam_block(lpv_beam(params, N), x_H, inputs=("joint",), outputs=outs + ("joint_velocity",))
    blocks = [actuator_block(params, actuator), beam, gain_block(-c, inputs="v_J", outputs="f_damp", name="damping"),
              sum_block(["u_B", "f_damp"], "F_0", name="sum_F")]
    P = build_generalized_plant(blocks, w=[], u=["u_K"], z=[], y=[_OUT[o] for o in outs], name="loop")
    return P.sys


@dataclass(frozen=True)
class LoopParameters:
    """Physical values of the evaluation loop (:func:`evaluation_loop`) that the robustness analysis perturbs.

    Attributes
    ----------
    k : float
        Belt stiffness [N/m] (Table 2.1: 2.8e6).
    F_v : float
        Viscous friction coefficient, joint + tip [N s/m] (Table 2.1: 100).
    M_H : float
        Head mass [kg] (7.57).
    x_H : float
        Frozen head position [m].
    N : int
        Flexible modes of the beam (5 as the simulator; 1 as the design model).
    friction_joint_fraction : float
        Share of F_v acting at the joint guide (rest at the tip).
    compensator_tracks_k : bool
        False (default, the physical reading): the inner-loop compensator (3.5)
        keeps its design for the nominal k of ``params``. True: it is redesigned
        for the actual k, as :func:`gantry.simulation.simulate` does when given
        parameters with another k (used to cross-check with the project simulator;
        the loop is then not affine in k, so only exact sweeps apply).
    """

    k: float = PROTOTYPE.transmission.k
    F_v: float = PROTOTYPE.friction.F_v
    M_H: float = PROTOTYPE.head.M_H
    x_H: float = 0.5
    N: int = 5
    friction_joint_fraction: float = 0.5
    compensator_tracks_k: bool = False

    def __post_init__(self) -> None:
        require_positive("k", self.k)
        require_nonnegative("F_v", self.F_v)
        require_nonnegative("M_H", self.M_H)
        require_in_range("x_H", self.x_H, 0.0, PROTOTYPE.beam.l)
        require_int_at_least("N", self.N, 0)
        require_in_range("friction_joint_fraction", self.friction_joint_fraction, 0.0, 1.0)


def evaluation_loop(lp: LoopParameters = LoopParameters(), params: GantryParameters = PROTOTYPE, *,
                    head_factor: float | None = None, k: float | None = None) -> control.StateSpace:
    """The belt drive coupled to the flexible beam (module docstring): u_K [N] to [y_J, y_T] [m].

    Parameters
    ----------
    lp : LoopParameters
    params : GantryParameters
        The nominal data the inner-loop compensator is designed for.
    head_factor : float, optional
        The head-mass factor c = M_H / (1 + M_H |W(x_H)|^2) of the Sherman-Morrison form of M^-1(x_H), in
        which the loop is affine (overrides ``lp.M_H``).
    k : float, optional
        Belt stiffness overriding ``lp.k`` without its validation (the affine extrapolation of the robustness
        LFT may pass through k <= 0).

    Returns
    -------
    control.StateSpace
        States: beam (q0..qN, dq0..dqN), motor (phi_1, dphi_1), compensator (xK).
    """
    k_belt = lp.k if k is None else float(k)
    modes = beam_modes(params.beam, lp.N)
    M_H = lp.M_H
    if head_factor is not None:
        w = modes.W(lp.x_H)
        M_H = head_factor / (1.0 - head_factor * float(w @ w))
    beam = beam_block(_beam(modes, M_H), lp.x_H, inputs=("joint", "tip"),
                      outputs=("joint", "tip", "joint_velocity", "tip_velocity"))
    drive0 = belt_drive(params)                    # nominal drive: the compensator's design data
    if lp.compensator_tracks_k:
        drive0 = replace(drive0, k=k_belt)
    comp = inner_loop_compensator(params.inner_loop, drive0)
    r1, J1 = params.transmission.r_1, params.transmission.J_1
    fJ = lp.friction_joint_fraction * lp.F_v
    fT = lp.F_v - fJ
    motor = ss_block([[0.0, 1.0], [0.0, 0.0]], [[0.0, 0.0], [-r1 / J1, 1.0 / J1]], [[1.0, 0.0]], [[0.0, 0.0]],
                     inputs=["F_t", "T_1"], outputs=["phi_1"], states=["phi_1", "dphi_1"], name="motor")
    blocks = [beam, motor, comp,
              sum_block(["F_t", "f_J"], "F_0", name="sum_F0"),
              gain_block(-fJ, inputs="v_J", outputs="f_J", name="friction_joint"),
              gain_block(-fT, inputs="v_T", outputs="F_l", name="friction_tip"),
              gain_block(r1, inputs="phi_1", outputs="r1_phi", name="pulley"),
              sum_block(["r1_phi", "-y_J"], "y_tilde", name="sum_y"),
              gain_block(k_belt, inputs="y_tilde", outputs="F_t", name="belt"),
              gain_block(1.0 / drive0.k, inputs="u_K", outputs="r_tilde", name="r_tilde"),
              sum_block(["r_tilde", "-y_tilde"], "e_tilde", name="sum_e"),
              gain_block(drive0.torque_gain, inputs="u_tilde", outputs="T_1", name="torque")]
    P = build_generalized_plant(blocks, w=[], u=["u_K"], z=[], y=["y_J", "y_T"], name="gantry_loop")
    return P.sys


def _beam(modes, M_H: float) -> LPVBeam:
    # the head mass of the evaluation loop may be perturbed beyond the range LPVBeam validates (affine LFT)
    obj = object.__new__(LPVBeam)
    object.__setattr__(obj, "modes", modes)
    object.__setattr__(obj, "M_H", float(M_H))
    return obj



def error_loop_matrix(G: control.StateSpace, K: object, inputs: Sequence[str]) -> np.ndarray:
    """State matrix of the loop u_K = K [r, e_J(, e_T)] around the loop model G, at r = 0 (states [x_G; x_K]).

    ``G`` maps u_K to ``y_J`` (and ``y_T``); the controller inputs ``inputs`` are named from
    {"r", "e_J", "e_T"} with e_J = r - y_J, e_T = r - y_T (Sections 4.1.2, 4.2.3). The loop is the lower LFT
    of :mod:`gantry.systems.lft`.
    """
    A, B, C, D = abcd(G)
    outs = list(G.output_labels)
    rows = []
    for name in inputs:
        if name == "r":
            rows.append(np.zeros(A.shape[0]))
        elif name in _ERRORS and _ERRORS[name] in outs:
            rows.append(-C[outs.index(_ERRORS[name])])
        else:
            raise DimensionError(f"error_loop_matrix: controller input {name!r} is not measured by the loop "
                                 f"(outputs {outs}); allowed: 'r' and the errors of {outs}.")
    if np.any(D):
        raise DimensionError("error_loop_matrix: the loop model must be strictly proper.")
    P = {"A": A, "B2": B, "C2": np.array(rows).reshape(len(rows), A.shape[0])}
    return closed_loop_matrices(P, K)[0]
