"""Checks of a GS design beyond (4.15): frozen stability, 10 kHz sampled-data stability, frozen norms, pole region,
and the frozen-parameter lower bound on gamma. All batched over the grid of head positions.

Each check returns a typed record with ``passed``/``stable`` and ``to_record()``;
:func:`gantry.designs.gs.design_gs` raises :class:`~gantry.errors.VerificationError`
when a check fails.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar, Sequence

import numpy as np
import scipy.linalg

from gantry.designs.gs.lower_bound import LOWER_BOUND_TOL, FrozenBound, frozen_lower_bound, lower_bound_failure
from gantry.designs.gs.plants import (CONTROLLER_GRID, DESIGN_GRID, VERIFY_GRID, GSWeights, _blocks, _build,
                                      _loop_blocks, loop_stack)
from gantry.errors import ParameterError
from gantry.params import PROTOTYPE, GantryParameters
from gantry.synthesis.checks import Check
from gantry.synthesis.lpv import LPVSynthesisResult
from gantry.systems.lft import closed_loop_matrices
from gantry.synthesis.pole_region import PoleRegion
from gantry.systems.grid import blend, grid_weights  # (4.24)-(4.28): the one implementation

__all__ = ["design_checks", "FrozenCheck", "SampledCheck", "FrozenNormCheck", "PoleRegionCheck", "FrozenBound", "final_controllers",
           "frozen_stability", "sampled_stability", "frozen_norms", "pole_region_check", "frozen_lower_bound",
           "lower_bound_failure", "LOWER_BOUND_TOL"]


def final_controllers(synth: LPVSynthesisResult, weights: GSWeights, x_H: Sequence[float],
                      x_H_dot: float | Sequence[float] = 0.0, *, params: GantryParameters,
                      factorization: str = "N=I-XY,M=I", with_G_I: bool = True) -> tuple[np.ndarray, ...]:
    """Stacked final controllers (A, B, C, D) in SI units at each x_H, inputs [r, e_J(, e_T)].

    ``params`` is required: (4.17)-(4.21) use the plant matrices, so they must be those of the model the
    synthesis was run on (a default model silently gave wrong controllers for other beams).

    (4.17)-(4.21) for all points at once; for GS1 (and ``with_G_I``) the eps
    input is filtered by G_I (4.8): K diag(1, G_I), order n + 1, as the LTI design.
    """
    xs = np.asarray(x_H, dtype=float).ravel()
    xd = np.broadcast_to(np.asarray(x_H_dot, dtype=float), xs.shape)
    b = _blocks(weights, params, weights.design_modes, "ideal")
    plants = [_build(b, float(x)) for x in xs]
    AK, BK, CK, DK = synth.controllers(plants, xs[:, None], xd[:, None], factorization=factorization)
    if weights.kind != "GS1" or not with_G_I:
        return AK, BK, CK, DK
    # K diag(1, G_I): G_I = 1 + c_I / s on input 2, state x_F: dx_F = e_J, eps = c_I x_F + e_J
    G, nK = AK.shape[0], AK.shape[1]
    c = weights.c_I
    A = np.zeros((G, nK + 1, nK + 1))
    A[:, :nK, :nK] = AK
    A[:, :nK, nK] = c * BK[:, :, 1]
    B = np.zeros((G, nK + 1, BK.shape[2]))
    B[:, :nK] = BK
    B[:, nK, 1] = 1.0
    C = np.concatenate([CK, c * DK[:, :, [1]]], axis=2)
    return A, B, C, DK.copy()


#: Decay rate [rad/s] that a loop must beat to count as stable: frozen max Re(pole) < -STABILITY_MARGIN, 10 kHz
#: spectral radius < exp(-STABILITY_MARGIN T) (= 1 - 1e-5). A stated margin, so that round-off (1e-12 on these
#: eigenvalues) cannot flip an accept/reject decision of the search; the certified designs have -6.8 .. -7.6 rad/s
#: and 0.9992-0.9993 (docs/gs_design.md, "Margins"). A pole slower than 0.1 rad/s (time constant 10 s) is no
#: use for a 0.5 s move either.
STABILITY_MARGIN = 0.1


def sampled_limit(T: float) -> float:
    """The spectral-radius limit of the 10 kHz check at sampling time T: exp(-STABILITY_MARGIN T)."""
    return float(np.exp(-STABILITY_MARGIN * T))


# ------------------------------------------------------------------ records
def _worst(x: np.ndarray, v: np.ndarray, fn=np.argmax) -> tuple[float, float]:
    k = int(fn(v))
    return float(x[k]), float(v[k])


class _StabilityOverGrid:
    """What :class:`FrozenCheck` and :class:`SampledCheck` share: a stability measure per frozen x_H
    (the field named ``_measure``), its worst point, and the limit it must stay below."""

    _measure: ClassVar[str]
    _limit: ClassVar[float]
    _name: ClassVar[str]
    _condition: ClassVar[str]

    def _worst_point(self) -> tuple[float, float]:
        return _worst(self.x_H, getattr(self, self._measure))

    @property
    def limit(self) -> float:
        """The value the measure must stay below (the stability margin included)."""
        return self._limit

    @property
    def worst_x_H(self) -> float:
        """Where the measure is largest [m]."""
        return self._worst_point()[0]

    def to_record(self) -> dict[str, Any]:
        """JSON-able summary."""
        x, v = self._worst_point()
        return {"label": self.label, "stable": self.stable, "worst_x_H": x, f"worst_{self._measure}": v,
                "points": int(self.x_H.size)}

    def check(self) -> Check:
        """As a :class:`~gantry.synthesis.checks.Check`: the worst value against the limit."""
        x, v = self._worst_point()
        return Check(f"{self._name} ({self.label})", bool(self.stable), v, self.limit,
                     f"{self._condition} over {self.x_H.size} frozen x_H; worst at x_H = {x:g} m")


@dataclass(frozen=True)
class FrozenCheck(_StabilityOverGrid):
    """Frozen-parameter closed-loop stability over a grid of x_H (theta_dot = 0).

    Attributes
    ----------
    label : str
    x_H : (G,) array
    max_real_pole : (G,) array
        Largest real part of the closed-loop poles (must be < 0).
    stable : bool
    """

    label: str
    x_H: np.ndarray
    max_real_pole: np.ndarray
    stable: bool

    _measure: ClassVar[str] = "max_real_pole"
    _limit: ClassVar[float] = -STABILITY_MARGIN
    _name: ClassVar[str] = "frozen_stability"
    _condition: ClassVar[str] = f"max Re(pole) < -{STABILITY_MARGIN:g} rad/s"


@dataclass(frozen=True)
class SampledCheck(_StabilityOverGrid):
    """Sampled-data stability of the 10 kHz loop over x_H (theta_dot = 0).

    The plant (u_K -> y) is discretized by ZOH at T (the D/A converter holds
    u_K), closed with the discrete controller of the implementation (the
    interpolated controller (4.28) at (x_H, 0)); the loop is stable iff the
    spectral radius rho of its transition matrix is < 1. A continuous-time
    frozen check passes controllers whose poles are too fast for 10 kHz, and
    the interpolation (4.28) between the controller grid points can
    destabilize a loop whose grid-point controllers are all fine
    (docs/gs_design.md), so this check is part of the design.
    """

    label: str
    x_H: np.ndarray
    spectral_radius: np.ndarray
    stable: bool

    T: float = 1e-4

    _measure: ClassVar[str] = "spectral_radius"
    _name: ClassVar[str] = "sampled_stability"
    _condition: ClassVar[str] = f"spectral radius < exp(-{STABILITY_MARGIN:g} rad/s * T)"

    @property
    def limit(self) -> float:
        return sampled_limit(self.T)


@dataclass(frozen=True)
class FrozenNormCheck:
    """Independent check of the L2-gain bound at frozen parameters (theta_dot = 0).

    (4.15) is affine in theta_dot and holds at both rate bounds, hence at
    theta_dot = 0; with X_dot = Y_dot = 0 it is the bounded-real LMI of the
    frozen loop, so ||T_zw(x_H)||_inf < gamma at every x_H. The norm is
    computed by Hamiltonian bisection (:func:`gantry.analysis.norms.hinf_norm`)
    on the SI-unit design plant with the SI-unit controller, independently of
    the LMI solution and the scaling.
    """

    x_H: np.ndarray
    norm: np.ndarray
    gamma: float
    passed: bool
    tol: float

    def to_record(self) -> dict[str, Any]:
        """JSON-able summary."""
        x, v = _worst(self.x_H, self.norm)
        return {"passed": self.passed, "gamma": self.gamma, "max_norm": v, "worst_x_H": x, "tol": self.tol,
                "points": int(self.x_H.size), "method": "Hamiltonian bisection (Bruinsma-Steinbuch)"}

    def check(self) -> Check:
        """As a :class:`~gantry.synthesis.checks.Check`: the largest frozen norm against (1 + tol) gamma."""
        x, v = _worst(self.x_H, self.norm)
        return Check("frozen_norm", bool(self.passed), v, (1.0 + self.tol) * self.gamma,
                     f"frozen H-inf norm (Hamiltonian bisection) <= (1 + {self.tol:g}) gamma over "
                     f"{self.x_H.size} x_H; worst at x_H = {x:g} m")


@dataclass(frozen=True)
class PoleRegionCheck:
    """The frozen closed-loop poles (design plant with its weights, theta_dot = 0) against the pole region.

    The region LMIs are imposed at the design points (``design_x_H``);
    ``passed`` requires every frozen closed-loop pole inside the region there
    (up to ``rtol``). Between them the poles are reported (``dense_inside``,
    the fraction of the dense grid inside the region); what the region is for,
    the 10 kHz loop, is checked on the dense grid by :class:`SampledCheck`.

    Attributes
    ----------
    region : PoleRegion
    x_H : (G,) array
        Dense grid.
    margin : (G,) array
        :meth:`PoleRegion.margin` of the closed-loop poles (>= 0 inside) [rad/s].
    max_modulus : (G,) array
        Largest closed-loop pole modulus [rad/s].
    design_x_H : (K,) array
    design_margin : (K,) array
    passed : bool
    dense_inside : float
        Fraction of the dense grid with every pole inside the region.
    """

    region: PoleRegion
    x_H: np.ndarray
    margin: np.ndarray
    max_modulus: np.ndarray
    design_x_H: np.ndarray
    design_margin: np.ndarray
    passed: bool
    dense_inside: float
    rtol: float = 1e-6

    def to_record(self) -> dict[str, Any]:
        """JSON-able summary."""
        x, v = _worst(self.x_H, self.margin, np.argmin)
        return {"region": self.region.to_record(), "passed": self.passed,
                "design_points_min_margin": float(np.min(self.design_margin)),
                "dense_min_margin": v, "dense_worst_x_H": x, "dense_fraction_inside": self.dense_inside,
                "max_pole_modulus": float(np.max(self.max_modulus)), "points": int(self.x_H.size)}

    def check(self) -> Check:
        """As a :class:`~gantry.synthesis.checks.Check`: the smallest margin at the design points against 0."""
        return Check("pole_region", bool(self.passed), float(np.min(self.design_margin)), 0.0,
                     f"pole-region margin >= 0 (relative {self.rtol:g}) at the {self.design_x_H.size} design "
                     f"points; {100 * self.dense_inside:.0f} % of the dense grid inside")


# ------------------------------------------------------------------ checks
def frozen_stability(synth: LPVSynthesisResult, weights: GSWeights, *, x_H: Sequence[float] = VERIFY_GRID,
                     params: GantryParameters, N: int = 1, actuator: str = "ideal",
                     factorization: str = "N=I-XY,M=I", label: str | None = None,
                     controllers: tuple[np.ndarray, ...] | None = None) -> FrozenCheck:
    """Closed-loop poles of the frozen controller K(x_H, 0) with a plant model, over x_H.

    ``N = 1, actuator = "ideal"`` is the design model (Section 3.3);
    ``N = 5, actuator = "compensated"`` the 12th-order beam with the compensated
    belt drive (Sections 3.2, 3.3). ``controllers``: the stacked final
    controllers at ``x_H`` if already computed.
    """
    xs = np.asarray(x_H, dtype=float)
    K = controllers if controllers is not None else final_controllers(synth, weights, xs, params=params,
                                                                      factorization=factorization)
    P = loop_stack(_loop_blocks(weights.kind == "GS3", params, N, actuator), xs)
    worst = np.max(np.linalg.eigvals(closed_loop_matrices(P, K)[0]).real, axis=1)
    return FrozenCheck(label=label or f"N={N}, {actuator} actuator", x_H=xs, max_real_pole=worst,
                       stable=bool(np.all(worst < FrozenCheck._limit)))


def _zoh_stack(A: np.ndarray, B: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
    """ZOH (3.14) of stacked (A, B): exp([[A, B], [0, 0]] T) (Van Loan), batched."""
    G, n, m = B.shape
    M = np.zeros((G, n + m, n + m))
    M[:, :n, :n] = A * T
    M[:, :n, n:] = B * T
    E = scipy.linalg.expm(M)
    return E[:, :n, :n], E[:, :n, n:]


def interpolated_matrices(controller: Any, x_H: np.ndarray, x_H_dot: float = 0.0) -> tuple[np.ndarray, ...]:
    """(4.24)-(4.28) for many x_H at once (inside the controller grid): stacked (A, B, C, D)."""
    g = np.asarray(controller.theta_grid, dtype=float)
    lo, hi = controller.rate_bounds
    x = np.asarray(x_H, dtype=float)
    if np.any(x < g[0] - 1e-12) or np.any(x > g[-1] + 1e-12):
        raise ParameterError(f"x_H must lie in the controller grid [{g[0]}, {g[-1]}]; got [{x.min()}, {x.max()}].")
    k, eta, ed = grid_weights(g, (lo, hi), x, float(x_H_dot))                    # (4.24)-(4.26)
    return tuple(blend(np.asarray(getattr(controller, m)), k, eta, ed) for m in "ABCD")   # (4.28)


def sampled_stability(controller: Any, *, kind: str, x_H: Sequence[float] = VERIFY_GRID,
                      params: GantryParameters = PROTOTYPE, N: int = 1, actuator: str = "ideal",
                      label: str | None = None) -> SampledCheck:
    """Spectral radius of the ZOH plant (3.14) with the discrete interpolated controller (4.28), over x_H.

    ``controller`` is an :class:`~gantry.controllers.interpolation.InterpolatedController`
    of a discrete method ("zoh" or "tustin"); its sampling time T is used for the plant.
    """
    if controller.method == "continuous":
        raise ParameterError("sampled_stability needs a discrete controller (method 'zoh' or 'tustin').")
    T = float(controller.T)
    xs = np.asarray(x_H, dtype=float)
    P = loop_stack(_loop_blocks(kind == "GS3", params, N, actuator), xs)
    # ZOH plant (u held over T): the lower LFT with the discrete controller gives the transition matrix
    Ad, Bd = _zoh_stack(P["A"], P["B2"], T)
    Pd = dict(P, A=Ad, B2=Bd)
    rho = np.max(np.abs(np.linalg.eigvals(closed_loop_matrices(Pd, interpolated_matrices(controller, xs))[0])), axis=1)
    return SampledCheck(label=label or f"N={N}, {actuator} actuator, T={T:g} s", x_H=xs, spectral_radius=rho,
                        stable=bool(np.all(rho < sampled_limit(T))), T=T)


def frozen_norms(synth: LPVSynthesisResult, weights: GSWeights, *, x_H: Sequence[float] = CONTROLLER_GRID,
                 params: GantryParameters, factorization: str = "N=I-XY,M=I",
                 tol: float = 0.01) -> FrozenNormCheck:
    """Closed-loop H-inf norm of the design plant with K(x_H, 0) at each x_H (:class:`FrozenNormCheck`)."""
    from gantry.analysis.norms import hinf_norm

    xs = np.asarray(x_H, dtype=float)
    b = _blocks(weights, params, weights.design_modes, "ideal")
    K = final_controllers(synth, weights, xs, params=params, factorization=factorization, with_G_I=False)
    norms = np.array([hinf_norm(closed_loop_matrices(_build(b, float(x)), tuple(M[i] for M in K)))[0]
                      for i, x in enumerate(xs)])
    g = float(synth.gamma)
    return FrozenNormCheck(x_H=xs, norm=norms, gamma=g, passed=bool(np.max(norms) <= g * (1.0 + tol)), tol=tol)


def pole_region_check(synth: LPVSynthesisResult, weights: GSWeights, region: PoleRegion, *,
                      x_H: Sequence[float] = VERIFY_GRID, design_x_H: Sequence[float] = DESIGN_GRID,
                      params: GantryParameters, factorization: str = "N=I-XY,M=I",
                      rtol: float = 1e-6) -> PoleRegionCheck:
    """Closed-loop poles of the design plant (with weights) and K(x_H, 0) against ``region`` (:class:`PoleRegionCheck`)."""
    b = _blocks(weights, params, weights.design_modes, "ideal")

    def poles(xs: np.ndarray) -> np.ndarray:
        K = final_controllers(synth, weights, xs, params=params, factorization=factorization, with_G_I=False)
        return np.linalg.eigvals(closed_loop_matrices(loop_stack(b, xs, performance=True), K)[0])

    xs, xd = np.asarray(x_H, dtype=float), np.asarray(design_x_H, dtype=float)
    pd, pk = poles(xd), poles(xs)
    scale = max(region.max_modulus or 0.0, region.min_decay or 0.0, 1.0)
    m_design = np.array([region.margin(p) for p in pd])
    m_dense = np.array([region.margin(p) for p in pk])
    return PoleRegionCheck(region=region, x_H=xs, margin=m_dense, max_modulus=np.max(np.abs(pk), axis=1),
                           design_x_H=xd, design_margin=m_design,
                           passed=bool(np.all(m_design >= -rtol * scale)),
                           dense_inside=float(np.mean(m_dense >= -rtol * scale)), rtol=rtol)


def design_checks(design: Any) -> list[Check]:
    """The checks of a GS design (:class:`~gantry.designs.gs.design.GSDesign`) as
    :class:`~gantry.synthesis.checks.Check` records, the same record as the LTI design's
    (:attr:`gantry.designs.lti.LTIDesign.checks`).

    In order: the dense-grid verification of (4.15) at the certified gamma (largest LMI eigenvalue < 0,
    [X I; I Y] > 0, pole-region LMIs), the frozen closed-loop stability (each model), the 10 kHz
    sampled-data stability, the independent frozen H-inf norms, the frozen poles in the pole region.
    """
    out: list[Check] = []
    v = design.synthesis.verification
    if v is not None:
        where = f"{len(v.points)} points x {len(v.rates)} rate vertices"
        out.append(Check("lmi_4_15", bool(float(v.worst_lmi) < 0.0), float(v.worst_lmi), 0.0,
                         f"largest eigenvalue of the LMI (4.15) < 0 at gamma = {v.gamma:.6g}, {where}"))
        out.append(Check("coupling", bool(float(v.worst_coupling) > 0.0), float(v.worst_coupling), 0.0,
                         f"smallest eigenvalue of [X I; I Y] > 0, {len(v.points)} points"))
        if v.worst_region is not None:
            out.append(Check("pole_region_lmi", bool(float(v.worst_region) < 0.0), float(v.worst_region), 0.0,
                             f"largest eigenvalue of the pole-region LMIs < 0, {len(v.points)} points"))
    out += [c.check() for c in design.frozen_checks]
    out += [c.check() for c in design.sampled_checks]
    for c in (design.frozen_norm, design.pole_region):
        if c is not None:
            out.append(c.check())
    return out
