"""The LTI H-inf design of Section 4.1.2 synthesized in discrete time (the design-time option of docs/sampling.md).

The thesis designs a continuous controller and discretizes it (ZOH (3.14),
Section 4.1.2 "Controller Implementation"). At a larger sampling time T the
alternative is to discretize the generalized plant of Figure 4.1 and synthesize
a discrete controller directly (:func:`gantry.synthesis.lmi_discrete.hinf_lmi_discrete`,
the discrete bounded real lemma). The discrete generalized plant
(:func:`discrete_lti_plant`) is what the digital loop sees:

* the physical part -- actuator (3.6) in series with the design beam (rigid +
  N = 1 flexible mode at x_H = 0.5 m) with the input disturbance W_d1 d1 -- is
  ZOH-discretized as one block (its inputs u_K and d1 are held over T by the D/A
  converter, (3.14)); its outputs y_J, q_flex are sampled;
* the integrator filter G_I (4.8) and the weight W_z1 (4.9) act on the sampled
  error e_J,k = r_k - y_J,k (- W_d2 d2,k); they are discretized by the
  trapezoidal rule (Tustin), the usual choice for weights because it keeps their
  frequency shapes; the constant weights stay constant.

G_I is part of the generalized plant as in the continuous design, and the final
controller multiplies the error input of the synthesized controller by the
same discrete G_I, so the implemented controller is exactly the one designed
(order 9 + 1 = 10, as in Section 4.1.2). The synthesis runs in the design
coordinates of :mod:`gantry.designs.lti` without the time scaling (omega0 = 1:
a discrete plant has no time unit to change): u_K in units of 1e5 N and
balanced states.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gantry._validate import require_positive
from gantry.controllers.discretize import tustin, zoh
from gantry.controllers.lti import DiscreteController, filter_input_channel
from gantry.designs.figure_4_1 import THESIS_READING, LTIReading, lti_blocks
from gantry.designs.lti import DesignCoordinates
from gantry.errors import ParameterError
from gantry.params import PROTOTYPE, GantryParameters
from gantry.synthesis.options import SynthesisOptions
from gantry.systems.plant import GeneralizedPlant
from gantry.synthesis.scaling import PlantScaling

__all__ = ["discrete_lti_plant", "design_lti_discrete", "DiscreteLTIDesign", "DISCRETE_LMI_OPTIONS",
           "discrete_loop_norm", "final_loop_norm"]

#: Options of the discrete synthesis: as the continuous design's (back-off 1 %), no variable bound unless needed.
DISCRETE_LMI_OPTIONS = SynthesisOptions(scale=False, variable_bound=None, backoff=0.01)
#: Blocks of Figure 4.1 that form the physical part, ZOH-discretized as one (held inputs u_K, d1).
_PHYSICAL = ("beam", "actuator", "W_d1", "sum_u", "sum_F")
#: Dynamic weights on the sampled error, discretized by the trapezoidal rule.
_FILTERS = ("G_I", "W_z1")


def discrete_lti_plant(params: GantryParameters = PROTOTYPE, *, T: float, omega: float = 400.0, zeta: float = 0.9,
                       c_I: float = 1000.0, W_d1: float = 9e4, W_d2: float = 0.1, W_z2: float = 1e-10,
                       W_z3: float = 6.0, x_H: float = 0.5, N: int = 1,
                       reading: LTIReading = THESIS_READING, measurement: str = "eps") -> tuple[GeneralizedPlant, Any]:
    """The discrete generalized plant of Figure 4.1 at sampling time T (module docstring).

    Parameters are those of :func:`gantry.designs.figure_4_1.lti_generalized_plant`, plus

    T : float, keyword-only
        Sampling time [s].
    measurement : {"eps", "e_J"}, keyword-only
        The second measurement: the filtered error eps (the synthesis plant), or the error
        e_J itself -- the plant a *final* controller (its error input filtered by G_I) is
        closed around (:func:`final_loop_norm`).

    Returns
    -------
    P_d : GeneralizedPlant
        The discrete plant (its matrices are those of the difference equations),
        w = (r, d1, d2), u = (u_K,), z = (z1, z2, z3[, z3b]), y = (r, eps).
    G_I_d : control.StateSpace
        The discrete integrator filter used in P_d (dt = T), for the final controller.
    """
    import control

    from gantry.systems.connect import build_generalized_plant

    T = require_positive("T", T)
    if measurement not in ("eps", "e_J"):
        raise ParameterError(f"The 'measurement' parameter must be 'eps' or 'e_J'. Got {measurement!r} instead.")
    blocks, z = lti_blocks(params, omega=omega, zeta=zeta, c_I=c_I, W_d1=W_d1, W_d2=W_d2, W_z2=W_z2, W_z3=W_z3,
                           x_H=x_H, N=N, reading=reading)
    by_name = {b.name: b for b in blocks}
    missing = [b for b in _PHYSICAL + _FILTERS if b not in by_name]
    if missing:  # pragma: no cover - lti_blocks names its blocks
        raise ParameterError(f"discrete_lti_plant: Figure 4.1 lacks the blocks {missing}.")
    q_out = [o for o in by_name["beam"].output_labels if o != "y_J"]
    ins = ["u_K", "d1"]
    outs = ["y_J"] + q_out
    phys = control.interconnect([by_name[b] for b in _PHYSICAL], inplist=ins, outlist=outs, inputs=ins,
                                outputs=outs, name="physical")
    phys_d = zoh(control.ss(phys), T)
    filters = {b: tustin(by_name[b], T) for b in _FILTERS}
    rest = [b for b in blocks if b.name not in _PHYSICAL + _FILTERS]
    Pd = build_generalized_plant([phys_d, *filters.values(), *rest], w=["r", "d1", "d2"], u=["u_K"], z=z,
                                 y=["r", measurement], name="P_LTI_discrete")
    return Pd, filters["G_I"]


def discrete_loop_norm(Pd: GeneralizedPlant, K: Any) -> tuple[float, float]:
    """(discrete H-inf norm, spectral radius) of the closed loop (4.3) of the discrete plant with a discrete K."""
    from gantry.analysis.norms import hinf_norm_discrete
    from gantry.systems.lft import closed_loop_matrices

    cl = closed_loop_matrices(Pd, K)
    rho = float(np.max(np.abs(np.linalg.eigvals(cl[0]))))
    return (hinf_norm_discrete(cl)[0] if rho < 1.0 else float("inf")), rho


def final_loop_norm(Pe: GeneralizedPlant, K_final: Any, *, T: float) -> tuple[float, float]:
    """(discrete H-inf norm w -> z, spectral radius of the physical loop) of a final controller on the plant with
    measurement e_J (``discrete_lti_plant(..., measurement="e_J")``).

    The final controller K diag(1, G_I) carries its own integrator, and the plant keeps one for z1 = W_z1 G_I e_J
    outside the loop. That copy's pole at z = 1 is cancelled by the zero of the loop's sensitivity there (integral
    action), so it is an uncontrollable mode of the closed-loop realization: with v its left eigenvector,
    v^T B_cl = 0 and ker(v^T) is invariant and holds B_cl, so the realization restricted to ker(v^T) has the same
    transfer function without the mode (exact deflation; repeated for every mode with |z| >= 1 that the inputs
    cannot reach -- a mode they reach makes the norm infinite). Stability is that of the physical loop: the closed
    loop without the weight states G_I and W_z1, which do not feed back (the matrix is block triangular).
    """
    import scipy.linalg

    from gantry.analysis.norms import hinf_norm_discrete
    from gantry.systems.lft import closed_loop_matrices

    A, B, C, D = closed_loop_matrices(Pe, K_final)
    weights = [i for i, name in enumerate(Pe.state_names) if name.startswith(("G_I", "W_z1"))]
    loop = [i for i in range(A.shape[0]) if i not in weights]
    rho = float(np.max(np.abs(np.linalg.eigvals(A[np.ix_(loop, loop)]))))
    if not rho < 1.0:
        return float("inf"), rho
    for _ in range(A.shape[0]):
        lam, vl = scipy.linalg.eig(A, left=True, right=False)
        marginal = np.flatnonzero(np.abs(lam) >= 1.0 - 1e-9)
        if marginal.size == 0:
            break
        k = int(marginal[0])
        v = vl[:, k]
        reach = float(np.linalg.norm(v.conj() @ B) / (np.linalg.norm(v) * max(np.linalg.norm(B), 1e-300)))
        if reach > 1e-8 or abs(lam[k].imag) > 1e-12:
            return float("inf"), rho
        Q = scipy.linalg.null_space(np.real(v)[None, :])
        A, B, C = Q.T @ A @ Q, Q.T @ B, C @ Q
    return hinf_norm_discrete((A, B, C, D))[0], rho


@dataclass(frozen=True)
class DiscreteLTIDesign:
    """The LTI design synthesized in discrete time at T.

    Attributes
    ----------
    plant : GeneralizedPlant
        The discrete generalized plant (SI units).
    T : float
        Sampling time [s].
    result : HinfResult
        The synthesis on the plant in design coordinates (gamma, gamma_opt, solver status, ...).
    controller : control.StateSpace
        Discrete controller for ``plant`` (inputs [r, eps], dt = T).
    verification : DiscreteVerificationReport
        Independent check of ``controller`` on ``plant`` (SI units).
    final_controller : DiscreteController
        ``controller`` with its error input filtered by the discrete G_I (inputs [r, e_J], order 10).
    parameters : dict
    reading : LTIReading
    wall_time_s : float
    """

    plant: GeneralizedPlant
    T: float
    result: Any
    controller: Any
    verification: Any
    final_controller: DiscreteController
    parameters: dict
    reading: LTIReading
    wall_time_s: float
    params: GantryParameters = field(default=PROTOTYPE, repr=False)

    @property
    def gamma(self) -> float:
        """Bound certified by the synthesis (back-off gamma)."""
        return float(self.result.gamma)

    @property
    def verified_norm(self) -> float:
        """Discrete closed-loop H-inf norm of ``controller`` with ``plant``."""
        return float(self.verification.hinf_norm)

    def record(self) -> dict:
        """JSON-able record."""
        from gantry.provenance import provenance

        return {"design": "LTI (Section 4.1.2), synthesized in discrete time", "method": "lmi_discrete",
                "T": self.T, "reading": self.reading.to_record(), "parameters": dict(self.parameters),
                "gamma": self.gamma, "gamma_opt": float(self.result.gamma_opt), "verified_norm": self.verified_norm,
                "spectral_radius": float(self.verification.spectral_radius),
                "closed_loop_stable": bool(self.verification.closed_loop_stable),
                "controller_order": int(self.final_controller.n), "synthesis": self.result.to_record(),
                "verification_si": self.verification.to_record(), "discrete": self.final_controller.to_record(),
                "wall_time_s": self.wall_time_s, "provenance": provenance()}


def design_lti_discrete(params: GantryParameters = PROTOTYPE, *, T: float, omega: float = 400.0, zeta: float = 0.9,
                        c_I: float = 1000.0, W_d1: float = 9e4, W_d2: float = 0.1, W_z2: float = 1e-10,
                        W_z3: float = 6.0, x_H: float = 0.5, N: int = 1, reading: LTIReading = THESIS_READING,
                        options: SynthesisOptions | None = None, u_unit: float = 1e5,
                        verify_tol: float = 0.02) -> DiscreteLTIDesign:
    """Run the LTI H-inf design of Section 4.1.2 in discrete time at sampling time T.

    Parameters
    ----------
    params, omega, zeta, c_I, W_d1, W_d2, W_z2, W_z3, x_H, N, reading
        As :func:`gantry.designs.lti.design_lti`.
    T : float, keyword-only
        Sampling time [s].
    options : SynthesisOptions, optional
        Default :data:`DISCRETE_LMI_OPTIONS`.
    u_unit : float
        Unit of u_K in the synthesis [N] (the design coordinates of :mod:`gantry.designs.lti`).
    verify_tol : float
        The controller must give a discrete ``||T_zw||_inf <= (1 + verify_tol) gamma`` on the plant in SI units.

    Returns
    -------
    DiscreteLTIDesign

    Raises
    ------
    VerificationError
        Closed loop unstable or norm above (1 + verify_tol) gamma in SI units.
    SolverError, InfeasibleError
        From the synthesis.
    """
    from gantry.errors import VerificationError
    from gantry.synthesis.lmi_discrete import check_discrete_controller, hinf_lmi_discrete
    from gantry.synthesis.verify import controller_ss

    import control

    t0 = time.perf_counter()
    Pd, G_I_d = discrete_lti_plant(params, T=T, omega=omega, zeta=zeta, c_I=c_I, W_d1=W_d1, W_d2=W_d2, W_z2=W_z2,
                                   W_z3=W_z3, x_H=x_H, N=N, reading=reading)
    scaling: PlantScaling = DesignCoordinates(u_unit=u_unit, omega0=1.0).scaling(Pd)
    res = hinf_lmi_discrete(scaling.apply(Pd), T=T, options=DISCRETE_LMI_OPTIONS if options is None else options)
    Ks = res.controller
    Ak, Bk, Ck, Dk = scaling.unscale_controller(np.asarray(Ks.A), np.asarray(Ks.B), np.asarray(Ks.C),
                                                np.asarray(Ks.D))
    rep = check_discrete_controller(Pd, (Ak, Bk, Ck, Dk), gamma=res.gamma, tol=verify_tol)
    if not rep.passed:
        raise VerificationError(f"discrete LTI design at T = {T:g} s ({reading.label}): " + "; ".join(rep.failures))
    Kc = controller_ss(Pd, Ak, Bk, Ck, Dk, name="K_LTI_d")
    Kf = filter_input_channel(Kc, G_I_d, channel="eps", new_name="e_J", name="K_LTI_discrete")
    final = DiscreteController(A=Kf.A, B=Kf.B, C=Kf.C, D=Kf.D, T=float(T), input_names=tuple(Kf.input_labels),
                               output_names=tuple(Kf.output_labels), name="K_LTI_discrete", method="discrete",
                               state_names=tuple(Kf.state_labels))
    K = control.ss(Ak, Bk, Ck, Dk, T, inputs=list(Pd.y_names), outputs=list(Pd.u_names),
                   states=list(Kc.state_labels), name="K_LTI_d")
    parameters = {"omega": omega, "zeta": zeta, "c_I": c_I, "W_d1": W_d1, "W_d2": W_d2, "W_z2": W_z2,
                  "W_z3": W_z3, "x_H": x_H, "N": N, "T": T, "u_unit": u_unit}
    return DiscreteLTIDesign(plant=Pd, T=float(T), result=res, controller=K, verification=rep, final_controller=final,
                             parameters=parameters, reading=reading, wall_time_s=time.perf_counter() - t0,
                             params=params)
