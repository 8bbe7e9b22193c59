"""Closed loop (4.3) and independent verification of synthesized controllers.

Every controller returned by :mod:`gantry.synthesis.lmi` or
:mod:`gantry.synthesis.riccati` has passed :func:`verify_controller`:

* all closed-loop poles in the open left half plane,
* closed-loop H-inf norm, computed by Hamiltonian bisection
  (:func:`gantry.analysis.norms.hinf_norm`, not SLICOT), at most
  ``(1 + tol) * gamma``,
* (optionally) the condition number of the controller reconstruction at
  most ``max_cond``.

A failed check raises :class:`~gantry.errors.VerificationError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from gantry._validate import require_nonnegative, require_positive
from gantry.analysis.norms import hinf_norm
from gantry.errors import VerificationError
from gantry.synthesis.checks import Check, _json_float
from gantry.synthesis.options import SynthesisOptions
from gantry.systems.lft import closed_loop_matrices, abcd
from gantry.systems.plant import GeneralizedPlant


def controller_ss(P: GeneralizedPlant, Ak, Bk, Ck, Dk, *, name: str = "K"):
    """A ``control.StateSpace`` controller (4.2) with inputs ``P.y_names`` and outputs ``P.u_names``."""
    import control

    nk = np.asarray(Ak).shape[0]
    return control.ss(Ak, Bk, Ck, Dk, inputs=list(P.y_names), outputs=list(P.u_names),
                      states=[f"xK{i + 1}" for i in range(nk)], name=name)


def absorb_D22(Ak, Bk, Ck, Dk, D22: np.ndarray):
    """Controller for a plant with ``D22 != 0`` from one designed for ``D22 = 0``.

    If ``K0`` is designed for the plant with ``y0 = y - D22 u``, the same loop is
    obtained with ``K = K0 (I + D22 K0)^-1`` acting on ``y``.

    Returns
    -------
    tuple
        ``(Ak, Bk, Ck, Dk)`` of K.

    Raises
    ------
    VerificationError
        If ``I + D_K D22`` is singular (ill-posed loop).
    """
    Ak, Bk, Ck, Dk = abcd((Ak, Bk, Ck, Dk))
    D22 = np.asarray(D22, dtype=float)
    if not np.any(D22):
        return Ak, Bk, Ck, Dk
    nu = Dk.shape[0]
    Mw = np.eye(nu) + Dk @ D22
    if np.linalg.cond(Mw) > 1e12:
        raise VerificationError("I + D_K D22 is singular: the loop with D22 != 0 is ill-posed.")
    Z = np.linalg.inv(Mw)
    C = Z @ Ck
    D = Z @ Dk
    A = Ak - Bk @ D22 @ C
    B = Bk - Bk @ D22 @ D
    return A, B, C, D


@dataclass(frozen=True)
class VerificationReport:
    """Outcome of :func:`verify_controller`.

    Attributes
    ----------
    closed_loop_poles : ndarray
        Eigenvalues of A_cl (4.3).
    closed_loop_stable : bool
        All poles with Re < 0.
    max_real_pole : float
        Largest real part of the closed-loop poles.
    hinf_norm : float
        Closed-loop H-inf norm (Hamiltonian bisection), ``inf`` if unstable.
    peak_frequency : float
        Frequency of the peak (rad/s).
    gamma : float
        The bound being verified.
    tol : float
        Relative tolerance: pass if ``hinf_norm <= (1 + tol) gamma``.
    reconstruction_cond : float
        Condition number of the reconstruction (nan if not given).
    passed : bool
    failures : tuple of str
    max_cond : float
        The bound on ``reconstruction_cond`` that was checked (nan: none).
    pole_region_margin : float
        :meth:`~gantry.synthesis.pole_region.PoleRegion.margin` of the poles (nan: no region checked).
    """

    closed_loop_poles: np.ndarray
    closed_loop_stable: bool
    max_real_pole: float
    hinf_norm: float
    peak_frequency: float
    gamma: float
    tol: float
    reconstruction_cond: float = math.nan
    passed: bool = True
    failures: tuple[str, ...] = field(default_factory=tuple)
    max_cond: float = math.nan
    pole_region_margin: float = math.nan

    @property
    def checks(self) -> list[Check]:
        """The checks of this report as :class:`~gantry.synthesis.checks.Check` records.

        Closed-loop stability (4.3), the independent H-inf norm against (1 + tol) gamma, and, where they
        were asked for, the pole region (its :meth:`~gantry.synthesis.pole_region.PoleRegion.margin`,
        >= 0 inside) and the reconstruction condition number.
        """
        out = [Check("closed_loop_stable", bool(self.closed_loop_stable), float(self.max_real_pole), 0.0,
                     "largest real part of the closed-loop poles (4.3) < 0"),
               Check("hinf_norm", bool(self.closed_loop_stable and self.hinf_norm <= (1.0 + self.tol) * self.gamma),
                     float(self.hinf_norm), (1.0 + self.tol) * float(self.gamma),
                     f"closed-loop H-inf norm (Hamiltonian bisection) <= (1 + {self.tol:g}) gamma")]
        if not math.isnan(self.pole_region_margin):
            out.append(Check("pole_region", not any("pole region" in f for f in self.failures),
                             float(self.pole_region_margin), 0.0,
                             "margin of the closed-loop poles in the pole region >= 0 (relative 1e-6)"))
        if not math.isnan(self.max_cond):
            out.append(Check("reconstruction_cond", bool(self.reconstruction_cond <= self.max_cond),
                             float(self.reconstruction_cond), float(self.max_cond),
                             "condition number of the controller reconstruction <= max_cond"))
        return out

    def to_record(self) -> dict:
        """JSON-able dict."""
        return {"closed_loop_poles": {"real": self.closed_loop_poles.real.tolist(),
                                      "imag": self.closed_loop_poles.imag.tolist()},
                "closed_loop_stable": bool(self.closed_loop_stable),
                "max_real_pole": float(self.max_real_pole),
                "hinf_norm": _json_float(self.hinf_norm), "peak_frequency": _json_float(self.peak_frequency),
                "gamma": float(self.gamma), "tol": float(self.tol),
                "reconstruction_cond": _json_float(self.reconstruction_cond),
                "passed": bool(self.passed), "failures": list(self.failures)}


def check_controller(P: GeneralizedPlant, K: Any, *, gamma: float, tol: float = 0.02,
                     reconstruction_cond: float | None = None,
                     max_cond: float | None = None, pole_region: Any = None) -> VerificationReport:
    """Like :func:`verify_controller` but return the report without raising.

    With ``pole_region`` (a :class:`~gantry.synthesis.pole_region.PoleRegion`
    in the time units of P) every closed-loop pole must lie in it (relative 1e-6).
    """
    require_positive("gamma", gamma)
    require_nonnegative("tol", tol)
    Acl, Bcl, Ccl, Dcl = closed_loop_matrices(P, K)
    poles = np.linalg.eigvals(Acl) if Acl.size else np.zeros(0, dtype=complex)
    max_re = float(np.max(poles.real)) if poles.size else -math.inf
    stable = bool(max_re < 0.0)
    failures = []
    if not stable:
        failures.append(f"closed loop unstable: largest pole real part {max_re:.6g} >= 0")
        norm, w_pk = math.inf, math.nan
    else:
        norm, w_pk = hinf_norm((Acl, Bcl, Ccl, Dcl))
        if not norm <= (1.0 + tol) * gamma:
            failures.append(f"closed-loop H-inf norm {norm:.6g} exceeds (1 + {tol:g}) * gamma = "
                            f"{(1.0 + tol) * gamma:.6g}")
    region_margin = math.nan
    if pole_region is not None and poles.size:
        region_margin = float(pole_region.margin(poles))
        inside = pole_region.contains(poles, rtol=1e-6)
        if not np.all(inside):
            failures.append(f"{int(np.sum(~inside))} closed-loop pole(s) outside the pole region "
                            f"{pole_region.to_record()} (margin {pole_region.margin(poles):.4g})")
    rc = math.nan if reconstruction_cond is None else float(reconstruction_cond)
    if max_cond is not None and reconstruction_cond is not None and not rc <= max_cond:
        failures.append(f"reconstruction condition number {rc:.3g} exceeds max_cond = {max_cond:.3g}")
    return VerificationReport(closed_loop_poles=poles, closed_loop_stable=stable, max_real_pole=max_re,
                              hinf_norm=float(norm), peak_frequency=float(w_pk), gamma=float(gamma),
                              tol=float(tol), reconstruction_cond=rc, passed=not failures,
                              failures=tuple(failures),
                              max_cond=math.nan if max_cond is None or reconstruction_cond is None else float(max_cond),
                              pole_region_margin=region_margin)


def verify_controller(P: GeneralizedPlant, K: Any, *, gamma: float, tol: float = 0.02,
                      reconstruction_cond: float | None = None,
                      max_cond: float | None = None) -> VerificationReport:
    """Verify a controller K (4.2) for the plant P (4.1) against the bound gamma.

    Checks the closed loop (4.3): all poles with Re < 0 (Theorem 4.1's
    "A_cl stable") and ``||G_cl||_inf <= (1 + tol) gamma`` with the norm
    computed independently by :func:`gantry.analysis.norms.hinf_norm`.

    Parameters
    ----------
    P : GeneralizedPlant
    K : control.StateSpace or tuple
        Controller ``(A_K, B_K, C_K, D_K)`` from y to u.
    gamma : float
        The bound to verify.
    tol : float
        Relative tolerance on the norm.
    reconstruction_cond, max_cond : float, optional
        If both given, also require ``reconstruction_cond <= max_cond``.

    Returns
    -------
    VerificationReport

    Raises
    ------
    VerificationError
        If any check fails.
    """
    rep = check_controller(P, K, gamma=gamma, tol=tol, reconstruction_cond=reconstruction_cond,
                           max_cond=max_cond)
    if not rep.passed:
        raise VerificationError(f"{P.name}: controller failed verification: " + "; ".join(rep.failures) + ".")
    return rep


@dataclass(frozen=True)
class HinfResult:
    """Result of an H-inf synthesis, the same fields whatever the method.

    Attributes
    ----------
    controller : control.StateSpace
        Verified controller (4.2), inputs ``P.y_names``, outputs ``P.u_names``.
    gamma : float
        Bound certified by the optimization (the back-off gamma if a
        back-off solve was done; the fixed gamma if one was given).
    gamma_opt : float
        Minimized gamma of the first solve (equal to ``gamma`` when a fixed
        gamma was given).
    verified_norm : float
        Closed-loop H-inf norm by Hamiltonian bisection.
    closed_loop_poles : ndarray
    closed_loop_stable : bool
    solver_status : str
        Status of the solve that produced the controller (all solves are in
        ``solver_residuals``).
    solver_residuals : dict
        Per solve: status, iterations, solver residuals and LMI eigenvalue margins.
    reconstruction_cond : float
        Condition number of the controller reconstruction.
    method : str
        ``"lmi"`` or ``"riccati"``.
    options : SynthesisOptions
    scaling : dict
        The scaling used (see :class:`gantry.synthesis.scaling.PlantScaling`).
    wall_time_s : float
    verification : VerificationReport
    """

    controller: Any
    gamma: float
    gamma_opt: float
    verified_norm: float
    closed_loop_poles: np.ndarray
    closed_loop_stable: bool
    solver_status: str
    solver_residuals: dict
    reconstruction_cond: float
    method: str
    options: SynthesisOptions
    scaling: dict
    wall_time_s: float
    verification: VerificationReport | None = None

    def to_record(self) -> dict:
        """JSON-able record (controller matrices included)."""
        K = self.controller
        return {"method": self.method, "gamma": float(self.gamma), "gamma_opt": float(self.gamma_opt),
                "verified_norm": _json_float(self.verified_norm),
                "closed_loop_stable": bool(self.closed_loop_stable),
                "closed_loop_poles": {"real": np.asarray(self.closed_loop_poles).real.tolist(),
                                      "imag": np.asarray(self.closed_loop_poles).imag.tolist()},
                "solver_status": self.solver_status, "residuals": _jsonable(self.solver_residuals),
                "reconstruction_cond": _json_float(self.reconstruction_cond),
                "options": self.options.to_record(), "scaling": _jsonable(self.scaling),
                "wall_time_s": float(self.wall_time_s),
                "controller": {"A": np.asarray(K.A).tolist(), "B": np.asarray(K.B).tolist(),
                               "C": np.asarray(K.C).tolist(), "D": np.asarray(K.D).tolist(),
                               "inputs": list(K.input_labels), "outputs": list(K.output_labels)}}


def _jsonable(obj: Any) -> Any:
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.floating, float)):
        return _json_float(float(obj))
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (np.bool_,)):
        return bool(obj)
    return obj
