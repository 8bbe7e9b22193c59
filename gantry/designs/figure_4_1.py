"""The synthesis diagram of the LTI H-infinity design (thesis Figure 4.1, reconstructed).

Figure 4.1 is lost; this is its reconstruction from the text of Section 4.1.2
and (4.7)-(4.11) (see ``docs/lti_design.md`` for the argument and the table of
alternative readings)::

                                                          +--------------------------> y1 = r
                                                          |
    r ----------------------------------------------------+
                                                          | +
      d1 --[W_d1]--+                                      v        e_J          eps
                   | +            u_B   +   F_0          (Σ)-----[G_I]---+----------> y2 = eps
    u_K -+-->[Actuator (3.6)]------>(Σ)---->[Beam, x_H = 0.5]     ^ -    |
         |                                   |  y_J        +      |      +--[W_z1]---> z1
         |                                   +----------->(Σ)-----+
         |                                   |  q_flex     ^ +
         +--[W_z2]--> z2                     +--[W_z3]--> z3
                                                           |
                                             d2 --[W_d2]---+

Blocks: "Actuator Dynamics" = compensated belt drive (3.6); "Beam Dynamics" =
(A_B, B_B, C_B) of (2.22) with the rigid mode and N = 1 flexible mode at
x_H = 0.5 m, joint force input (Section 3.3); "Integrator" G_I (4.8); W_z1
(4.9); constant weights W_d1, W_d2, W_z2, W_z3. Signals (4.10)-(4.11):
w = [r, d1, d2], u = u_K, z = [W_z1 eps, W_z2 u_K, W_z3 q_flex],
y = [r, eps], eps = G_I e_J, e_J = r - y_J (with d2: r - y_J - W_d2 d2).

The integrator G_I is a block of the generalized plant (so the plant has
4 + 2 + 1 + 2 = 9 states and the synthesized controller has order 9); the
final controller multiplies its error input by G_I (Section 4.1.2,
"Controller Implementation"), order 9 + 1 = 10 as the thesis states.

Alternative readings of the lost figure are selected with :class:`LTIReading`
(:data:`READINGS`); :data:`THESIS_READING` is the literal one (default),
:data:`REPRODUCING_READING` (q_flex = c_{1,4} q_1) the one whose gamma matches
the thesis's 1.67.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
import scipy.linalg

from gantry._validate import require_in_range, require_nonnegative, require_one_of, require_positive
from gantry.blocks.weights import G_I, W_z1, as_state_space
from gantry.params import PROTOTYPE, GantryParameters
from gantry.systems.plant import GeneralizedPlant

__all__ = ["LTIReading", "THESIS_READING", "REPRODUCING_READING", "READINGS", "lti_generalized_plant",
           "lti_blocks", "design_beam"]

_D1 = ("beam_force", "actuator_input")
_D2 = ("joint_output", "filtered_measurement")
_QFLEX = ("q1", "q1_dq1", "head_deflection", "tip_deflection", "head_flexible", "tip_flexible",
          "q1_k_normalized")
_BASIS = ("galerkin", "coupled_modal")
_Z1 = ("eps", "e_J")


@dataclass(frozen=True, kw_only=True)
class LTIReading:
    """One reading of the lost Figure 4.1 (the choices the text leaves open).

    Parameters
    ----------
    d1_entry : {"beam_force", "actuator_input"}
        Where the input disturbance W_d1 d1 ("e.g. a friction force") enters:
        added to the actuator force u_B acting on the beam joint, or to the
        actuator input u_K.
    d2_entry : {"joint_output", "filtered_measurement"}
        Where the output disturbance W_d2 d2 ("sensor noise or unmodeled
        dynamics") enters: added to y_J before the error (so it is seen by
        z1 and y2 alike), or to the measured filtered error eps only (y2 =
        eps + W_d2 d2; z1 sees the noise-free eps).
    q_flex : {"q1", "q1_dq1", "head_deflection", "tip_deflection", "head_flexible", "tip_flexible", "q1_k_normalized"}
        The penalized flexible activity: the generalized coordinate q_1 of
        the flexible mode (2.11); q_1 and dq_1/dt; the deflection
        (W_1(x) - W_1(0)) q_1 of the beam at the head x = x_H or the tip x = l
        relative to the joint; the flexible part W_1(x) q_1 of the
        displacement (2.11) at the head or the tip; the coordinate
        c_{1,4} q_1 of the mode shape in the k-form of (2.8) (cosh
        coefficient 1 instead of the normalization (2.9)).
    basis : {"galerkin", "coupled_modal"}
        Beam state coordinates: the Galerkin coordinates q of (2.11)/(2.17)
        (M(x_H) not diagonal), or the modal coordinates eta of the beam with
        the head at x_H (q = V eta, V^T M(x_H) V = I), in which q_flex means
        eta_1. Physical outputs (y_J, deflections) do not depend on it.
    z1_on : {"eps", "e_J"}
        W_z1 weighs the filtered error eps = G_I e_J (text: "applied to the
        filtered position error") or the error e_J itself.
    """

    d1_entry: str = "beam_force"
    d2_entry: str = "joint_output"
    q_flex: str = "q1"
    basis: str = "galerkin"
    z1_on: str = "eps"

    def __post_init__(self) -> None:
        require_one_of("d1_entry", self.d1_entry, _D1)
        require_one_of("d2_entry", self.d2_entry, _D2)
        require_one_of("q_flex", self.q_flex, _QFLEX)
        require_one_of("basis", self.basis, _BASIS)
        require_one_of("z1_on", self.z1_on, _Z1)

    @property
    def label(self) -> str:
        """Short label, e.g. ``d1=beam_force,d2=joint_output,q=q1,basis=galerkin,z1=eps``."""
        return (f"d1={self.d1_entry},d2={self.d2_entry},q={self.q_flex},basis={self.basis},"
                f"z1={self.z1_on}")

    def to_record(self) -> dict:
        """JSON-able dict."""
        return asdict(self)


#: The reading used by default: the most literal one (see docs/lti_design.md).
THESIS_READING = LTIReading()

#: The reading whose LMI gamma reproduces the thesis's 1.67 (q_flex = c_{1,4} q_1; numerically
#: the same as the head's flexible displacement W_1(0.5) q_1): 1.658-1.668 for variable bounds
#: 3e4-1e10 (design coordinates), but not robustly stable with the N = 5 beam (docs/lti_design.md).
REPRODUCING_READING = LTIReading(q_flex="q1_k_normalized")

#: The readings tabulated in docs/lti_design.md.
READINGS: dict[str, LTIReading] = {
    "literal": THESIS_READING,
    "d1_actuator": LTIReading(d1_entry="actuator_input"),
    "d2_measurement": LTIReading(d2_entry="filtered_measurement"),
    "q1_dq1": LTIReading(q_flex="q1_dq1"),
    "head_deflection": LTIReading(q_flex="head_deflection"),
    "tip_deflection": LTIReading(q_flex="tip_deflection"),
    "coupled_modal": LTIReading(basis="coupled_modal"),
    "head_flexible": LTIReading(q_flex="head_flexible"),
    "tip_flexible": LTIReading(q_flex="tip_flexible"),
    "q1_k_normalized": LTIReading(q_flex="q1_k_normalized"),
    "z1_on_e_J": LTIReading(z1_on="e_J"),
    "head_deflection_d2_measurement": LTIReading(q_flex="head_deflection", d2_entry="filtered_measurement"),
}


def design_beam(params: GantryParameters = PROTOTYPE, *, x_H: float = 0.5, N: int = 1,
                reading: LTIReading = THESIS_READING) -> control.StateSpace:
    """The "Beam Dynamics" block of Figure 4.1: (A_B, B_B, C_B) of (2.22) at a frozen x_H.

    Parameters
    ----------
    params : GantryParameters
        Robot data (Table 2.1).
    x_H : float
        Head position [m] (thesis: 0.5).
    N : int
        Flexible modes (thesis design: 1, Section 3.3).
    reading : LTIReading
        Selects the state basis and the ``q_flex`` output.

    Returns
    -------
    control.StateSpace
        Input ``F_0`` (joint force [N]); outputs ``y_J`` [m] (2.19) and
        ``q_flex`` (one or two signals ``q_flex``/``dq_flex``); states
        ``q0..qN, dq0..dqN`` (Galerkin) or ``eta0..etaN, deta0..detaN``.
    """
    import control  # lazily: python-control costs ~1 s to import

    from gantry.model.beam import lpv_beam

    beam = lpv_beam(params, N)
    x_H = require_in_range("x_H", x_H, 0.0, params.beam.l)
    A = beam.A_B(x_H)
    B = beam.B_B(x_H, ("joint",))
    n = N + 1
    W0 = beam.modes.W(0.0)
    Wx = beam.modes.W(x_H)
    Wl = beam.modes.W(params.beam.l)
    C_y = np.concatenate([W0, np.zeros(n)])[None, :]
    e1 = np.zeros(2 * n)
    e1[1] = 1.0
    de1 = np.zeros(2 * n)
    de1[n + 1] = 1.0
    # flexible activity in Galerkin coordinates; deflections use all flexible modes
    rel_head = np.concatenate([[0.0], Wx[1:] - W0[1:], np.zeros(n)])
    rel_tip = np.concatenate([[0.0], Wl[1:] - W0[1:], np.zeros(n)])
    abs_head = np.concatenate([[0.0], Wx[1:], np.zeros(n)])
    abs_tip = np.concatenate([[0.0], Wl[1:], np.zeros(n)])
    k_norm = np.zeros(2 * n)
    k_norm[1] = beam.modes.c[1, 3]  # q~_1 = c_{1,4} q_1 for W~_1 = W_1 / c_{1,4} (k-form of (2.8))
    states = beam.state_names
    if reading.basis == "coupled_modal":
        # q = V eta with K V = M V Lambda, V^T M V = I (modes of the beam with the head at x_H)
        lam, V = scipy.linalg.eigh(beam.K, beam.M(x_H))
        order = np.argsort(lam)
        V = V[:, order]
        for i in range(n):  # deterministic sign: positive joint deflection of each mode
            if V[:, i] @ W0 < 0:
                V[:, i] = -V[:, i]
        T = scipy.linalg.block_diag(V, V)
        Ti = np.linalg.inv(T)
        A, B = Ti @ A @ T, Ti @ B
        C_y, rel_head, rel_tip = C_y @ T, rel_head @ T, rel_tip @ T
        abs_head, abs_tip = abs_head @ T, abs_tip @ T
        k_norm = np.zeros(2 * n)
        k_norm[1] = beam.modes.c[1, 3]
        states = [f"eta{i}" for i in range(n)] + [f"deta{i}" for i in range(n)]
        # in the modal basis q_flex is eta_1 itself: e1, de1 keep their meaning
    rows = {"q1": [e1], "q1_dq1": [e1, de1], "head_deflection": [rel_head],
            "tip_deflection": [rel_tip], "head_flexible": [abs_head],
            "tip_flexible": [abs_tip], "q1_k_normalized": [k_norm]}[reading.q_flex]
    q_names = ["q_flex"] if len(rows) == 1 else ["q_flex", "dq_flex"]
    C = np.vstack([C_y] + [np.atleast_2d(r) for r in rows])
    return control.ss(A, B, C, np.zeros((C.shape[0], 1)), inputs=["F_0"], outputs=["y_J"] + q_names,
                      states=list(states), name="beam")


def lti_blocks(params: GantryParameters = PROTOTYPE, *, omega: float = 400.0, zeta: float = 0.9,
               c_I: float = 1000.0, W_d1: float = 9e4, W_d2: float = 0.1, W_z2: float = 1e-10,
               W_z3: float = 6.0, x_H: float = 0.5, N: int = 1,
               reading: LTIReading = THESIS_READING) -> tuple[list, list[str]]:
    """The blocks and signals of Figure 4.1 (read next to the diagram in the module docstring).

    Parameters are those of :func:`lti_generalized_plant`.

    Returns
    -------
    blocks : list
        Named python-control blocks; equal signal names are connected.
    z : list of str
        Names of the performance outputs (``z1, z2, z3`` or ``z1, z2, z3, z3b``).
    """
    from gantry.blocks.actuator import ideal_actuator_block
    from gantry.systems.connect import gain_block, sum_block

    for name, v in (("W_d1", W_d1), ("W_d2", W_d2), ("W_z2", W_z2), ("W_z3", W_z3)):
        require_nonnegative(name, v)
    beam = design_beam(params, x_H=x_H, N=N, reading=reading)            # F_0 -> y_J, q_flex
    q_out = [o for o in beam.output_labels if o != "y_J"]
    z3 = ["z3"] if len(q_out) == 1 else ["z3", "z3b"]
    act = ideal_actuator_block(params, input="u_act", output="u_B")      # u_act -> u_B (3.6)
    measured_noise = reading.d2_entry == "filtered_measurement"
    eps_name = "eps_true" if measured_noise else "eps"
    blocks = [
        beam,
        act,
        gain_block(W_d1, inputs="d1", outputs="f_d1", name="W_d1"),      # input disturbance force
        gain_block(W_d2, inputs="d2", outputs="n_d2", name="W_d2"),      # output disturbance
        gain_block(W_z2, inputs="u_K", outputs="z2", name="W_z2"),       # z2 = W_z2 u_K
        gain_block(W_z3, inputs=q_out, outputs=z3, name="W_z3"),         # z3 = W_z3 q_flex
        as_state_space(G_I(c_I=c_I), name="G_I", inputs="e_J", outputs=eps_name, states="x_I"),
        as_state_space(W_z1(omega=omega, zeta=zeta, c_I=c_I), name="W_z1",
                       inputs=eps_name if reading.z1_on == "eps" else "e_J", outputs="z1", states="x_Wz1"),
    ]
    if reading.d1_entry == "beam_force":
        blocks += [sum_block(["u_K"], "u_act", name="sum_u"),              # u_act = u_K
                   sum_block(["u_B", "f_d1"], "F_0", name="sum_F")]        # F_0 = u_B + W_d1 d1
    else:
        blocks += [sum_block(["u_K", "f_d1"], "u_act", name="sum_u"),      # u_act = u_K + W_d1 d1
                   sum_block(["u_B"], "F_0", name="sum_F")]                # F_0 = u_B
    if measured_noise:
        blocks += [sum_block(["r", "-y_J"], "e_J", name="sum_e"),          # e_J = r - y_J
                   sum_block([eps_name, "n_d2"], "eps", name="sum_eps")]   # y2 = eps + W_d2 d2
    else:
        blocks += [sum_block(["r", "-y_J", "-n_d2"], "e_J", name="sum_e")]  # e_J = r - (y_J + W_d2 d2)
    return blocks, ["z1", "z2"] + z3


def lti_generalized_plant(params: GantryParameters = PROTOTYPE, *, omega: float = 400.0, zeta: float = 0.9,
                          c_I: float = 1000.0, W_d1: float = 9e4, W_d2: float = 0.1, W_z2: float = 1e-10,
                          W_z3: float = 6.0, x_H: float = 0.5, N: int = 1,
                          reading: LTIReading = THESIS_READING) -> GeneralizedPlant:
    """Generalized plant (4.1) of Figure 4.1 with w = [r, d1, d2], z = [z1, z2, z3], y = [r, eps], u = u_K.

    Parameters
    ----------
    params : GantryParameters
        Robot data (Table 2.1, inner loop of Section 3.2).
    omega, zeta : float
        T_d (4.7) parameters (thesis: 400, 0.9).
    c_I : float
        Integrator filter (4.8) zero (thesis: 1000).
    W_d1, W_d2, W_z2, W_z3 : float
        Constant weights (thesis: 9e4, 0.1, 1e-10, 6).
    x_H : float
        Frozen head position of the design model [m] (thesis: 0.5).
    N : int
        Flexible modes of the design beam (thesis: 1).
    reading : LTIReading
        Reading of the lost Figure 4.1 (default :data:`THESIS_READING`).

    Returns
    -------
    GeneralizedPlant
        Named ``w = (r, d1, d2)``, ``u = (u_K,)``, ``z = (z1, z2, z3[, z3b])``,
        ``y = (r, eps)``; states ``beam_q0, beam_q1, beam_dq0, beam_dq1``,
        ``actuator_xT1, actuator_xT2``, ``G_I_x_I_1``, ``W_z1_x_Wz1_1, W_z1_x_Wz1_2``.
    """
    from gantry.systems.connect import build_generalized_plant

    require_positive("omega", omega)
    blocks, z = lti_blocks(params, omega=omega, zeta=zeta, c_I=c_I, W_d1=W_d1, W_d2=W_d2, W_z2=W_z2,
                           W_z3=W_z3, x_H=x_H, N=N, reading=reading)
    # python-control's (numerically linearized) interconnection: the LTI design's numbers are those of this
    # algebra; the exact one differs in the last bit of four entries (gantry.systems.connect, docs/lti_design.md)
    return build_generalized_plant(blocks, w=["r", "d1", "d2"], u=["u_K"], z=z, y=["r", "eps"],
                                   name="P_LTI", algebra="python-control")
