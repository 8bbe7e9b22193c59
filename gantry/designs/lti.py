"""The thesis's LTI H-infinity design (Section 4.1.2) and its implementation (Section 3.5).

:func:`design_lti` builds the generalized plant of Figure 4.1
(:mod:`gantry.designs.figure_4_1`), synthesizes the controller with
:func:`gantry.synthesis.lmi.hinf_lmi` (thesis: "LMI optimization") or
:func:`gantry.synthesis.riccati.hinf_riccati`, multiplies its error input by
G_I (4.8) ("Controller Implementation") and discretizes it by ZOH (3.14) and
Tustin at T = 1e-4 s.

Design coordinates (a numerical choice the thesis does not need to state):
the synthesis is run on the plant expressed in *design coordinates*
(:class:`DesignCoordinates`): the control input in units of ``u_unit``
(default 1e5 N, so that W_z2 = 1e-10 becomes D12 = 1e-5 instead of 1e-10),
time in units of 1/omega0 (default 1e-3 s) and diagonally balanced states
(:func:`gantry.synthesis.scaling.balance_states`). This is a norm-preserving
transformation (:class:`gantry.synthesis.scaling.PlantScaling`); the
controller is mapped back and verified again on the plant in SI units. The
engine's own scaling normalizes the column [B2; D12] to unit norm, which
leaves D12 = 2.5e-11 beside ||B2|| ~ 1 for this plant: the conic solver then
fails (see ``docs/lti_design.md``). The LMI variable bound ``options.variable_bound``
is therefore understood in design coordinates.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any

import control
import numpy as np

from gantry._validate import require_one_of, require_positive
from gantry.controllers.lti import DiscreteController, filter_input_channel, lti_controller
from gantry.designs.figure_4_1 import THESIS_READING, LTIReading, lti_generalized_plant
from gantry.blocks.weights import G_I
from gantry.errors import ParameterError, VerificationError
from gantry.params import PROTOTYPE, GantryParameters
from gantry.synthesis.options import SynthesisOptions
from gantry.systems.plant import GeneralizedPlant
from gantry.synthesis.scaling import PlantScaling, transform_plant
from gantry.systems.balance import balance_states
from gantry.synthesis.checks import Check
from gantry.synthesis.verify import VerificationReport, controller_ss, verify_controller

__all__ = ["DesignCoordinates", "LTIDesign", "design_lti", "DEFAULT_LMI_OPTIONS", "THESIS_GAMMA_OPTIONS", "THESIS_GAMMA_KEY",
           "thesis_lti_values"]

#: Default LMI options of the design: variable bound 1e2 in design coordinates (module docstring),
#: the largest tried bound whose controller is robustly stable with the N = 5 beam (docs/lti_design.md).
DEFAULT_LMI_OPTIONS = SynthesisOptions(scale=False, variable_bound=1e2, backoff=0.01)
#: LMI options with which REPRODUCING_READING gives gamma_opt ~ 1.66 (thesis 1.67), docs/lti_design.md.
THESIS_GAMMA_OPTIONS = SynthesisOptions(scale=False, variable_bound=1e8, backoff=0.01)
#: Key of the thesis's gamma in ``gantry.reference.thesis_tables()``.
THESIS_GAMMA_KEY = ("designs", "LTI", "gamma")


def thesis_lti_values() -> dict:
    """The thesis's printed LTI design numbers (``thesis_tables()["designs"]["LTI"]``), for "thesis" columns."""
    from gantry.reference import thesis_tables

    return dict(thesis_tables()["designs"]["LTI"])


@dataclass(frozen=True, kw_only=True)
class DesignCoordinates:
    """Norm-preserving coordinates in which the synthesis is run (module docstring).

    Parameters
    ----------
    u_unit : float
        Unit of the control input in the synthesis [N] (u_K = u_unit * u_s).
    omega0 : float
        Frequency unit [rad/s] (s = omega0 s_s).
    balance : bool
        Diagonally balance the states (powers of 2).
    """

    u_unit: float = 1e5
    omega0: float = 1e3
    balance: bool = True

    def __post_init__(self) -> None:
        require_positive("u_unit", self.u_unit)
        require_positive("omega0", self.omega0)

    def scaling(self, P: GeneralizedPlant) -> PlantScaling:
        """The :class:`PlantScaling` of the plant P (y unscaled)."""
        s_u = np.full(P.nu, float(self.u_unit))
        s_y = np.ones(P.ny)
        t = np.ones(P.n)
        if self.balance:
            Pu = transform_plant(P, omega0=self.omega0, t=t, s_u=s_u, s_y=s_y)
            A, B, C, _ = Pu.packed()
            t = balance_states(A, B, C)
        return PlantScaling(float(self.omega0), t, s_u, s_y)


@dataclass(frozen=True)
class LTIDesign:
    """The LTI H-inf design of Section 4.1.2, from plant to discrete controllers.

    Attributes
    ----------
    plant : GeneralizedPlant
        Figure 4.1 in SI units (9 states: beam 4, actuator 2, G_I 1, W_z1 2).
    design_plant : GeneralizedPlant
        The same plant in design coordinates (what the solver saw).
    scaling : PlantScaling
        The map between the two.
    result : HinfResult
        The synthesis result on ``design_plant`` (gamma, gamma_opt, solver status ...).
    controller : control.StateSpace
        Synthesized controller K for ``plant``: inputs [r, eps], output u_K (order 9).
    verification : VerificationReport
        Independent check of ``controller`` on ``plant`` (SI units).
    final_controller : control.StateSpace
        K diag(1, G_I): inputs [r, e_J], output u_K (order 10, Section 4.1.2).
    zoh, tustin : DiscreteController
        ``final_controller`` discretized by ZOH (3.14) and Tustin at ``T``.
    parameters : dict
        omega, zeta, c_I, W_d1, W_d2, W_z2, W_z3, x_H, N, T.
    reading : LTIReading
    coordinates : DesignCoordinates
    method : str
        ``"lmi"`` or ``"riccati"``.
    wall_time_s : float
        Time of :func:`design_lti` [s].
    """

    plant: GeneralizedPlant
    design_plant: GeneralizedPlant
    scaling: PlantScaling
    result: Any
    controller: control.StateSpace
    verification: VerificationReport
    final_controller: control.StateSpace
    zoh: DiscreteController
    tustin: DiscreteController
    parameters: dict
    reading: LTIReading
    coordinates: DesignCoordinates
    method: str
    wall_time_s: float
    params: GantryParameters = field(default=PROTOTYPE, repr=False)

    @property
    def gamma(self) -> float:
        """Bound certified by the synthesis (back-off gamma)."""
        return float(self.result.gamma)

    @property
    def gamma_opt(self) -> float:
        """Minimized gamma of the synthesis."""
        return float(self.result.gamma_opt)

    @property
    def verified_norm(self) -> float:
        """Closed-loop H-inf norm of ``controller`` with ``plant`` (Hamiltonian bisection)."""
        return float(self.verification.hinf_norm)

    @property
    def checks(self) -> list[Check]:
        """The checks of the design (:class:`~gantry.synthesis.checks.Check`): the independent verification
        of ``controller`` on ``plant`` in SI units (closed-loop stability (4.3), H-inf norm against
        (1 + tol) gamma)."""
        return list(self.verification.checks)

    @property
    def controller_order(self) -> int:
        """Order of the final controller (thesis: 10)."""
        return int(self.final_controller.nstates)

    def record(self) -> dict:
        """JSON-able record: computed numbers beside the thesis's, provenance."""
        from gantry.provenance import provenance

        thesis = thesis_lti_values()
        return {
            "design": "LTI (Section 4.1.2)",
            "method": self.method,
            "reading": self.reading.to_record(),
            "parameters": dict(self.parameters),
            "coordinates": {"u_unit": self.coordinates.u_unit, "omega0": self.coordinates.omega0,
                            "balance": self.coordinates.balance},
            "gamma": self.gamma, "gamma_opt": self.gamma_opt, "verified_norm": self.verified_norm,
            "thesis_gamma": thesis["gamma"],
            "synthesized_order": int(self.controller.nstates),
            "controller_order": self.controller_order,
            "thesis_controller_order": thesis["controller_order"],
            "closed_loop_stable": bool(self.verification.closed_loop_stable),
            "synthesis": self.result.to_record(),
            "verification_si": self.verification.to_record(),
            "zoh": self.zoh.to_record(), "tustin": self.tustin.to_record(),
            "wall_time_s": self.wall_time_s,
            "provenance": provenance(),
        }


def _synthesize(Pd: GeneralizedPlant, method: str, options: SynthesisOptions | None):
    if method == "lmi":
        from gantry.synthesis.lmi import hinf_lmi

        return hinf_lmi(Pd, options=DEFAULT_LMI_OPTIONS if options is None else options)
    from gantry.synthesis.riccati import hinf_riccati

    opts = SynthesisOptions(scale=False) if options is None else options
    return hinf_riccati(Pd, options=opts)


def design_lti(params: GantryParameters = PROTOTYPE, *, omega: float = 400.0, zeta: float = 0.9,
               c_I: float = 1000.0, W_d1: float = 9e4, W_d2: float = 0.1, W_z2: float = 1e-10,
               W_z3: float = 6.0, x_H: float = 0.5, N: int = 1, reading: LTIReading = THESIS_READING,
               method: str = "lmi", options: SynthesisOptions | None = None,
               coordinates: DesignCoordinates = DesignCoordinates(), T: float = 1e-4,
               verify_tol: float = 0.02) -> LTIDesign:
    """Run the LTI H-inf design of Section 4.1.2.

    Parameters
    ----------
    params : GantryParameters
        Robot data (Table 2.1, Section 3.2).
    omega, zeta : float
        T_d (4.7) parameters (thesis: 400, 0.9).
    c_I : float
        G_I (4.8) zero (thesis: 1000).
    W_d1, W_d2, W_z2, W_z3 : float
        Constant weights (thesis: 9e4, 0.1, 1e-10, 6).
    x_H : float
        Head position of the design model [m] (thesis: 0.5).
    N : int
        Flexible modes of the design beam (thesis: 1).
    reading : LTIReading
        Reading of the lost Figure 4.1 (``docs/lti_design.md``). Default: the
        literal, robustly stable reading (gamma ~ 2.94). ``REPRODUCING_READING``
        with :data:`THESIS_GAMMA_OPTIONS` gives the thesis's gamma ~ 1.66 but
        destabilizes the second bending mode of the N = 5 beam.
    method : {"lmi", "riccati"}
        Synthesis engine (thesis: LMI). The Riccati method needs W_z2 > 0
        and, at W_z2 = 1e-10, works only thanks to the design coordinates.
    options : SynthesisOptions, optional
        Engine options; default :data:`DEFAULT_LMI_OPTIONS` (LMI) or
        ``SynthesisOptions(scale=False)`` (Riccati). ``variable_bound`` is in
        design coordinates.
    coordinates : DesignCoordinates
        The design coordinates (module docstring).
    T : float
        Sampling time of the discrete controllers [s] (thesis: 1e-4).
    verify_tol : float
        The controller must give ``||T_zw||_inf <= (1 + verify_tol) gamma`` on
        the plant in SI units.

    Returns
    -------
    LTIDesign

    Raises
    ------
    VerificationError
        Closed loop unstable or norm above (1 + verify_tol) gamma in SI units.
    SolverError, InfeasibleError, ConfigError
        From the synthesis engine.
    """
    t0 = time.perf_counter()
    require_one_of("method", method, ("lmi", "riccati"))
    require_positive("T", T)
    if not isinstance(reading, LTIReading):
        raise ParameterError(f"The 'reading' parameter must be an LTIReading. Got {type(reading).__name__} instead.")
    P = lti_generalized_plant(params, omega=omega, zeta=zeta, c_I=c_I, W_d1=W_d1, W_d2=W_d2, W_z2=W_z2,
                              W_z3=W_z3, x_H=x_H, N=N, reading=reading)
    scaling = coordinates.scaling(P)
    Pd = scaling.apply(P)
    res = _synthesize(Pd, method, options)
    Kd = res.controller
    Ak, Bk, Ck, Dk = scaling.unscale_controller(np.asarray(Kd.A), np.asarray(Kd.B), np.asarray(Kd.C),
                                                np.asarray(Kd.D))
    K = controller_ss(P, Ak, Bk, Ck, Dk, name="K_LTI")
    try:
        rep = verify_controller(P, K, gamma=res.gamma, tol=verify_tol)
    except VerificationError as exc:
        raise VerificationError(f"LTI design ({reading.label}): {exc}") from exc
    K_final = filter_input_channel(K, G_I(c_I=c_I), channel="eps", new_name="e_J", name="K_LTI_final")
    zoh = lti_controller(K_final, T=T, method="zoh", name="K_LTI_zoh")
    tus = lti_controller(K_final, T=T, method="tustin", name="K_LTI_tustin")
    parameters = {"omega": omega, "zeta": zeta, "c_I": c_I, "W_d1": W_d1, "W_d2": W_d2, "W_z2": W_z2,
                  "W_z3": W_z3, "x_H": x_H, "N": N, "T": T}
    return LTIDesign(plant=P, design_plant=Pd, scaling=scaling, result=res, controller=K, verification=rep,
                     final_controller=K_final, zoh=zoh, tustin=tus, parameters=parameters, reading=reading,
                     coordinates=coordinates, method=method, wall_time_s=time.perf_counter() - t0,
                     params=params)
