"""The three gain-scheduled H-infinity designs of Section 4.2.3 (Figures 4.7, 4.8).

Generalized plants G(x_H) (4.12), scheduled by theta = x_H, built block by
block from the design model of Section 3.3 (beam (2.22) with N = 1 flexible
mode after the ideal actuator (3.6)) and the weights of
:mod:`gantry.designs.weights`:

* GS1 (Figure 4.7): as the LTI design of Figure 4.1 but scheduled. Integrator
  filter G_I (4.8) on e_J, eps = G_I e_J, z1 = W_z1 eps with W_z1 (4.9),
  y = [r, eps] (4.11); the final controller is K diag(1, G_I) (inputs [r, e_J]).
* GS2 (Figure 4.8): no integrator filter; z1 = S_d^-1 e_J with the first-order
  S_d of (4.31); y = [r, e_J] (4.33).
* GS3: as GS2 with e = [e_J, e_T] fed back, y = [r, e_J, e_T], and
  z1 = S_d^-1 (0.75 e_J + 0.25 e_T) (4.34).

In every design w = [r, d1, d2] (GS3: d2 = [d2_J, d2_T], one noise per
sensor, see docs/gs_design.md), z = [z1, z2, z3] with z3 = W_z3 q_flex and
z2 = W_z2 u_K, u = u_K. Deviation: the thesis does not use z2; gantry keeps a
small W_z2 = 1e-5 (:data:`DEFAULT_W_Z2`) because without it the lowest-gamma
controllers have poles near 13 krad/s and their 10 kHz ZOH loop is unstable
(the sampled-data check of :func:`design_gs` rejects them;
docs/gs_investigation.md). ``W_z2=0`` (or None) drops z2 as in the thesis.
d1 is a force W_d1 d1 at the beam joint (so B1 depends on x_H, as the thesis
states: "only A and B1 depend on theta"), d2 an output disturbance W_d2 d2 on
the measured position(s). The block reading is documented in docs/gs_design.md.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from gantry._validate import require_int_at_least, require_one_of, require_positive
from gantry.errors import ParameterError
from gantry.params import PROTOTYPE, GantryParameters
from gantry.synthesis.lpv import LPVSynthesisOptions, LPVSynthesisResult, hinf_lpv
from gantry.synthesis.lpv_plant import GriddedLPVPlant, SchedulingParameter
from gantry.designs.lti import DesignCoordinates
from gantry.synthesis.plant import GeneralizedPlant
from gantry.synthesis.scaling import PlantScaling

__all__ = ["GSWeights", "GSDesign", "FrozenCheck", "gs_weights", "gs_plant", "gs_lpv_plant", "final_controller",
           "physical_plant", "design_gs", "frozen_stability", "DESIGN_GRID", "RATE_BOUNDS",
           "VERIFY_GRID", "CONTROLLER_GRID", "default_gs_options", "design_scaling", "SampledCheck",
           "sampled_stability", "FrozenNormCheck", "frozen_norms", "DESIGN_COORDINATES_X_H", "DEFAULT_W_Z2"]

#: Design grid Theta of (4.30) [m].
DESIGN_GRID = (0.18, 0.2, 0.3, 0.4, 0.5, 0.6, 0.65)
#: Rate bounds Theta_d of (4.30) [m/s].
RATE_BOUNDS = (-3.5, 3.5)
#: Dense verification grid {0.2, 0.201, ..., 0.6} m (Section 4.2.3).
VERIFY_GRID = tuple(np.round(np.linspace(0.2, 0.6, 401), 6))
#: Head position at which the common design coordinates are computed [m] (:func:`design_scaling`).
DESIGN_COORDINATES_X_H = 0.4
#: Controller grid {0.2, 0.21, ..., 0.6} m, q = 41 (Section 4.2.3).
CONTROLLER_GRID = tuple(np.round(np.linspace(0.2, 0.6, 41), 6))

_KINDS = ("GS1", "GS2", "GS3")
#: Weight of z2 = W_z2 u_K in all GS designs (module docstring; thesis: z2 not used).
DEFAULT_W_Z2 = 1e-5

_DEFAULTS: dict[str, dict[str, Any]] = {
    "GS1": dict(omega=450.0, zeta=0.9, c_I=1100.0, W_d1=2000.0, W_d2=0.3, W_z3=5.0, W_z1_mix=None, W_z2=DEFAULT_W_Z2),
    "GS2": dict(omega=400.0, zeta=None, c_I=None, W_d1=2000.0, W_d2=0.5, W_z3=5.0, W_z1_mix=None, W_z2=DEFAULT_W_Z2),
    "GS3": dict(omega=450.0, zeta=None, c_I=None, W_d1=2000.0, W_d2=0.1, W_z3=4.0, W_z1_mix=(0.75, 0.25), W_z2=DEFAULT_W_Z2),
}


@dataclass(frozen=True)
class GSWeights:
    """Design parameters of one GS design (Section 4.2.3).

    Attributes
    ----------
    kind : {"GS1", "GS2", "GS3"}
    omega : float
        Bandwidth parameter of S_d [rad/s].
    zeta : float or None
        Damping of the second-order S_d (GS1 only).
    c_I : float or None
        Integrator filter zero (4.8) (GS1 only).
    W_d1, W_d2, W_z3 : float
        Constant weights on d1 (force at the joint), d2 (measurement) and q_flex.
    W_z1_mix : tuple of float or None
        GS3: weights of e_J and e_T in z1 (4.34).
    W_z2 : float or None
        Weight of z2 = W_z2 u_K; None or 0 = z2 not used (thesis). Default
        :data:`DEFAULT_W_Z2` (module docstring).
    shared_d2 : bool
        GS3 only: one d2 on both sensors (D21 then loses row rank) instead of
        one per sensor (default).
    q_flex : {"q1", "q1_k_normalized"}
        Reading of q_flex in z3 = W_z3 q_flex, as the LTI design's readings
        (docs/lti_design.md): the Galerkin coordinate q_1 (literal, default),
        or c_{1,4} q_1 (the k-form of (2.8); the reading that reproduces the
        LTI gamma = 1.67).
    """

    kind: str
    omega: float
    zeta: float | None
    c_I: float | None
    W_d1: float
    W_d2: float
    W_z3: float
    W_z1_mix: tuple[float, float] | None = None
    W_z2: float | None = None
    shared_d2: bool = False
    q_flex: str = "q1"

    def __post_init__(self) -> None:
        require_one_of("kind", self.kind, _KINDS)
        require_one_of("q_flex", self.q_flex, ["q1", "q1_k_normalized"])
        require_positive("omega", self.omega)
        for name in ("W_d1", "W_d2", "W_z3"):
            require_positive(name, getattr(self, name))
        if self.kind == "GS1":
            require_positive("zeta", self.zeta)
            require_positive("c_I", self.c_I)
        if self.kind == "GS3":
            if self.W_z1_mix is None or len(self.W_z1_mix) != 2:
                raise ParameterError(f"The 'W_z1_mix' parameter must be a pair (4.34). Got {self.W_z1_mix!r} instead.")
            object.__setattr__(self, "W_z1_mix", tuple(float(v) for v in self.W_z1_mix))
        if self.W_z2 is not None and float(self.W_z2) == 0.0:
            object.__setattr__(self, "W_z2", None)
        if self.W_z2 is not None:
            require_positive("W_z2", self.W_z2)

    def to_record(self) -> dict[str, Any]:
        """JSON-able dict."""
        return dict(self.__dict__)


def gs_weights(kind: str, **overrides: Any) -> GSWeights:
    """The thesis's parameters of ``kind`` (Section 4.2.3), with overrides.

    Unknown keywords raise ParameterError.
    """
    require_one_of("kind", kind, _KINDS)
    base = dict(_DEFAULTS[kind])
    allowed = set(base) | {"W_z2", "shared_d2", "q_flex"}
    unknown = sorted(set(overrides) - allowed)
    if unknown:
        raise ParameterError(f"Unknown weight parameters {unknown} for {kind}; allowed: {sorted(allowed)}.")
    base.update(overrides)
    return GSWeights(kind=kind, **base)


# ------------------------------------------------------------------ blocks
def _ss_of(tf) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    from gantry.designs.weights import as_state_space

    S = as_state_space(tf)
    return tuple(np.asarray(M, dtype=float) for M in (S.A, S.B, S.C, S.D))  # type: ignore[return-value]


def _actuator(params: GantryParameters, actuator: str):
    from gantry.model import transmission as tr

    require_one_of("actuator", actuator, ["ideal", "compensated"])
    if actuator == "ideal":
        S = tr.ideal_actuator(params.inner_loop)
    else:
        import control

        S = tr.compensated_transmission(params.inner_loop, tr.belt_drive(params), outputs=("F_t",))
        # the rigid load states (y, dy) are unobservable from F_t (marginal modes at 0): keep the
        # minimal part, which is (3.4) plus the stable cancelled pole at -alpha~
        S = control.minreal(S, tol=1e-7, verbose=False)
    return tuple(np.asarray(M, dtype=float) for M in (S.A, S.B, S.C, S.D))


@dataclass(frozen=True)
class _Blocks:
    """Constant blocks of a GS plant, built once per design."""

    weights: GSWeights
    beam: Any
    act: tuple[np.ndarray, ...]
    W: tuple[np.ndarray, ...]
    N: int


def _blocks(weights: GSWeights, params: GantryParameters, N: int, actuator: str) -> _Blocks:
    from gantry.designs import weights as wmod
    from gantry.model.beam import lpv_beam

    if weights.kind == "GS1":
        Wtf = wmod.W_z1(omega=weights.omega, zeta=weights.zeta, c_I=weights.c_I)
    else:
        Wtf = wmod.W_z1_first_order(omega=weights.omega)
    return _Blocks(weights=weights, beam=lpv_beam(params, N), act=_actuator(params, actuator),
                   W=_ss_of(Wtf), N=N)


def _build(b: _Blocks, x_H: float, *, performance: bool = True) -> GeneralizedPlant:
    """Assemble the generalized plant of Figure 4.7 / 4.8 at x_H (module docstring)."""
    wt = b.weights
    kind = wt.kind
    A_T, B_T, C_T, D_T = b.act
    A_B = b.beam.A_B(x_H)
    B_B = b.beam.B_B(x_H, ("joint",))
    C_J = b.beam.C_B(None, ("joint",))
    C_Tp = b.beam.C_B(None, ("tip",))
    A_W, B_W, C_W, D_W = b.W
    tip = kind == "GS3"
    integ = kind == "GS1" and performance
    nT, nB = A_T.shape[0], A_B.shape[0]
    nI = 1 if integ else 0
    nW = A_W.shape[0] if performance else 0
    n = nT + nB + nI + nW
    sT, sB = slice(0, nT), slice(nT, nT + nB)
    sI = slice(nT + nB, nT + nB + nI)
    sW = slice(nT + nB + nI, n)
    # exogenous inputs
    if tip and not wt.shared_d2:
        w_names = ["r", "d1", "d2_J", "d2_T"]
    else:
        w_names = ["r", "d1", "d2"]
    if not performance:
        w_names = ["r", "d1"]
    iw = {k: i for i, k in enumerate(w_names)}
    nw = len(w_names)
    A = np.zeros((n, n))
    B1 = np.zeros((n, nw))
    B2 = np.zeros((n, 1))
    A[sT, sT] = A_T
    B2[sT] = B_T
    A[sB, sB] = A_B
    A[sB, sT] = B_B @ C_T
    B2[sB] = B_B @ D_T
    B1[sB, iw["d1"]] = B_B[:, 0] * wt.W_d1

    def pos_error(C_row: np.ndarray, d2_key: str | None) -> tuple[np.ndarray, np.ndarray]:
        ex = np.zeros(n)
        ex[sB] = -C_row.ravel()
        ew = np.zeros(nw)
        ew[iw["r"]] = 1.0
        if d2_key is not None and d2_key in iw:
            ew[iw[d2_key]] = -wt.W_d2
        return ex, ew

    d2J = "d2_J" if "d2_J" in iw else "d2"
    d2T = "d2_T" if "d2_T" in iw else "d2"
    eJ = pos_error(C_J, d2J)
    eT = pos_error(C_Tp, d2T) if tip else None
    if integ:
        A[sI, :] = eJ[0]
        B1[sI, :] = eJ[1]
        eps = (eJ[0].copy(), eJ[1].copy())
        eps[0][sI] += wt.c_I
        s_in, meas = eps, [("r", None), ("eps", eps)]
    elif tip:
        m1, m2 = wt.W_z1_mix
        s_in = (m1 * eJ[0] + m2 * eT[0], m1 * eJ[1] + m2 * eT[1])
        meas = [("r", None), ("e_J", eJ), ("e_T", eT)]
    else:
        s_in = eJ
        meas = [("r", None), ("e_J", eJ)]
    z_rows_x, z_rows_w, z_rows_u, z_names = [], [], [], []
    if performance:
        A[sW, sW] = A_W
        A[sW, :] += B_W @ s_in[0][None, :]
        B1[sW, :] += B_W @ s_in[1][None, :]
        zx = np.zeros(n)
        zx[sW] = C_W.ravel()
        zx += D_W[0, 0] * s_in[0]
        z_rows_x.append(zx)
        z_rows_w.append(D_W[0, 0] * s_in[1])
        z_rows_u.append(np.zeros(1))
        z_names.append("z1")
        if wt.W_z2 is not None:
            z_rows_x.append(np.zeros(n))
            z_rows_w.append(np.zeros(nw))
            z_rows_u.append(np.array([wt.W_z2]))
            z_names.append("z2")
    nq = b.N + 1
    for i in range(1, nq):
        zx = np.zeros(n)
        zx[nT + i] = wt.W_z3 * (b.beam.modes.c[i, 3] if wt.q_flex == "q1_k_normalized" else 1.0)
        z_rows_x.append(zx)
        z_rows_w.append(np.zeros(nw))
        z_rows_u.append(np.zeros(1))
        z_names.append("z3" if b.N == 1 else f"z3_{i}")
    C1 = np.vstack(z_rows_x)
    D11 = np.vstack(z_rows_w)
    D12 = np.vstack(z_rows_u)
    C2 = np.zeros((len(meas), n))
    D21 = np.zeros((len(meas), nw))
    for k, (name, sig) in enumerate(meas):
        if sig is None:
            D21[k, iw["r"]] = 1.0
        else:
            C2[k], D21[k] = sig
    states = ([f"xT{i + 1}" for i in range(nT)] + list(b.beam.state_names) + (["x_I"] if integ else [])
              + [f"x_Wz1_{i + 1}" for i in range(nW)])
    return GeneralizedPlant(A=A, B1=B1, B2=B2, C1=C1, C2=C2, D11=D11, D12=D12, D21=D21,
                            w_names=tuple(w_names), u_names=("u_K",), z_names=tuple(z_names),
                            y_names=tuple(m[0] for m in meas), state_names=tuple(states),
                            name=f"{kind}_plant")


def gs_plant(x_H: float, *, kind: str = "GS2", weights: GSWeights | None = None,
             params: GantryParameters = PROTOTYPE, N: int = 1, actuator: str = "ideal") -> GeneralizedPlant:
    """Generalized plant (4.12) of a GS design at a frozen head position x_H.

    Parameters
    ----------
    x_H : float
        Head position [m], 0 <= x_H <= l.
    kind : {"GS1", "GS2", "GS3"}
    weights : GSWeights, optional
        Default: the thesis's (:func:`gs_weights`).
    params : GantryParameters
    N : int
        Flexible beam modes (design: 1).
    actuator : {"ideal", "compensated"}
        Ideal actuator (3.6) or the compensated belt drive.
    """
    weights = weights or gs_weights(kind)
    require_int_at_least("N", N, 1)
    return _build(_blocks(weights, params, N, actuator), x_H)


def _loop_blocks(tip: bool, params: GantryParameters, N: int, actuator: str) -> _Blocks:
    """Blocks of the unweighted loop of :func:`physical_plant` (y = [r, e_J] or, with ``tip``, [r, e_J, e_T])."""
    return _blocks(gs_weights("GS3" if tip else "GS2"), params, N, actuator)


def physical_plant(x_H: float, *, tip: bool = False, params: GantryParameters = PROTOTYPE, N: int = 5,
                   actuator: str = "compensated", _blocks_cache: _Blocks | None = None) -> GeneralizedPlant:
    """Loop for stability checks: w = [r, d1], u = u_K, y = [r, e_J] (or [r, e_J, e_T]), no weights."""
    b = _blocks_cache or _loop_blocks(tip, params, N, actuator)
    return _build(b, x_H, performance=False)


def gs_lpv_plant(kind: str = "GS2", *, weights: GSWeights | None = None, params: GantryParameters = PROTOTYPE,
                 grid: Sequence[float] = DESIGN_GRID, rate_bounds: tuple[float, float] = RATE_BOUNDS,
                 bounds: tuple[float, float] = (0.18, 0.65), N: int = 1,
                 actuator: str = "ideal") -> GriddedLPVPlant:
    """The GS design plant G(x_H) on the design grid (4.30), scheduled by ``x_H``, in SI units.

    :func:`design_gs` hands it to :func:`hinf_lpv` together with the common
    transform of :func:`design_scaling` (``coordinates``).
    """
    weights = weights or gs_weights(kind)
    b = _blocks(weights, params, N, actuator)
    par = SchedulingParameter("x_H", bounds=tuple(bounds), rate_bounds=tuple(rate_bounds), unit="m")
    return GriddedLPVPlant.from_function(lambda th: _build(b, th["x_H"]), [par], {"x_H": list(grid)})


def design_scaling(weights: GSWeights, params: GantryParameters = PROTOTYPE, *,
                   coordinates: DesignCoordinates | None = None,
                   x_H_ref: float = DESIGN_COORDINATES_X_H) -> PlantScaling:
    """One common norm-preserving transform of all GS grid plants (docs/gs_design.md).

    The LTI design's :class:`~gantry.designs.lti.DesignCoordinates` (u_K in
    1e5 N, time in ms, states balanced) computed on the plant at ``x_H_ref``
    and applied to every grid point, so that the LMI variable bound and the
    solver see the same well-scaled data as in the LTI design. Without it the
    LPV engine's own scaling (u in N, balancing of the grid-mean plant) gives
    gamma 22.0 instead of 10.98 for GS2 (docs/gs_investigation.md).
    """
    coordinates = coordinates or DesignCoordinates()
    return coordinates.scaling(_build(_blocks(weights, params, 1, "ideal"), float(x_H_ref)))


# ----------------------------------------------------------------- checks
@dataclass(frozen=True)
class FrozenCheck:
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

    def to_record(self) -> dict[str, Any]:
        """JSON-able summary."""
        k = int(np.argmax(self.max_real_pole))
        return {"label": self.label, "stable": self.stable, "worst_x_H": float(self.x_H[k]),
                "worst_max_real_pole": float(self.max_real_pole[k]), "points": int(self.x_H.size)}


def _final_controller(synth: LPVSynthesisResult, weights: GSWeights, x_H: float, x_H_dot: float,
                      factorization: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Controller with inputs [r, e_J(, e_T)] in SI units: for GS1 the eps input is filtered by G_I (4.8)."""
    K = synth.controller({"x_H": x_H}, {"x_H": x_H_dot}, factorization=factorization)
    AK, BK, CK, DK = K.A, K.B, K.C, K.D
    if weights.kind != "GS1":
        return AK, BK, CK, DK
    # K diag(1, G_I): G_I = 1 + c_I / s on input 2, state x_F: dx_F = e_J, eps = c_I x_F + e_J
    nK = AK.shape[0]
    b2, d2 = BK[:, [1]], DK[:, [1]]
    A = np.block([[AK, weights.c_I * b2], [np.zeros((1, nK)), np.zeros((1, 1))]])
    B = np.vstack([BK, np.array([[0.0, 1.0]])])
    C = np.hstack([CK, weights.c_I * d2])
    D = DK.copy()
    return A, B, C, D


def final_controller(synth: LPVSynthesisResult, weights: GSWeights, x_H: float, x_H_dot: float = 0.0,
                     factorization: str = "N=I-XY,M=I") -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Final continuous controller (A, B, C, D) at (x_H, x_H_dot), inputs [r, e_J(, e_T)], output u_K.

    (4.18)-(4.21); for GS1 with the integrator filter G_I (4.8) on the eps input
    (K diag(1, G_I), order n + 1), as the LTI design (Section 4.1.2).
    """
    return _final_controller(synth, weights, x_H, x_H_dot, factorization)


def frozen_stability(synth: LPVSynthesisResult, weights: GSWeights, *, x_H: Sequence[float] = VERIFY_GRID,
                     params: GantryParameters = PROTOTYPE, N: int = 1, actuator: str = "ideal",
                     factorization: str = "N=I-XY,M=I", label: str | None = None) -> FrozenCheck:
    """Closed-loop poles of the frozen controller K(x_H, 0) with a plant model, over x_H.

    ``N = 1, actuator = "ideal"`` is the design model (Section 3.3);
    ``N = 5, actuator = "compensated"`` the 12th-order beam with the compensated
    belt drive (Sections 3.2, 3.3).
    """
    from gantry.synthesis.verify import closed_loop_matrices

    b = _loop_blocks(weights.kind == "GS3", params, N, actuator)
    xs = np.asarray(x_H, dtype=float)
    worst = np.empty(xs.size)
    for i, x in enumerate(xs):
        P = _build(b, float(x), performance=False)
        K = _final_controller(synth, weights, float(x), 0.0, factorization)
        Acl = closed_loop_matrices(P, K)[0]
        worst[i] = float(np.max(np.linalg.eigvals(Acl).real))
    lab = label or f"N={N}, {actuator} actuator"
    return FrozenCheck(label=lab, x_H=xs, max_real_pole=worst, stable=bool(np.all(worst < 0)))


@dataclass(frozen=True)
class SampledCheck:
    """Sampled-data stability of the 10 kHz loop over x_H (theta_dot = 0).

    The plant (u_K -> y) is discretized by ZOH at T (the D/A converter holds
    u_K), closed with the discrete controller of the implementation (the
    interpolated controller (4.28) at (x_H, 0)); the loop is stable iff the
    spectral radius rho of its transition matrix is < 1. A continuous-time
    frozen check passes controllers whose poles are too fast for 10 kHz
    (docs/gs_investigation.md, Section 4), so this check is part of the design.

    Attributes
    ----------
    label : str
    x_H : (G,) array
    spectral_radius : (G,) array
    stable : bool
    """

    label: str
    x_H: np.ndarray
    spectral_radius: np.ndarray
    stable: bool

    def to_record(self) -> dict[str, Any]:
        """JSON-able summary."""
        k = int(np.argmax(self.spectral_radius))
        return {"label": self.label, "stable": self.stable, "worst_x_H": float(self.x_H[k]),
                "worst_spectral_radius": float(self.spectral_radius[k]), "points": int(self.x_H.size)}


def sampled_stability(controller: Any, *, kind: str, x_H: Sequence[float] = VERIFY_GRID,
                      params: GantryParameters = PROTOTYPE, N: int = 1, actuator: str = "ideal",
                      label: str | None = None) -> SampledCheck:
    """Spectral radius of the ZOH plant (3.14) with the discrete interpolated controller, over x_H.

    ``controller`` is an :class:`~gantry.controllers.interpolation.InterpolatedController`
    of a discrete method ("zoh" or "tustin"); its sampling time T is used for the plant.
    """
    from dataclasses import replace

    from gantry.controllers.discretize import zoh_matrices
    from gantry.synthesis.verify import closed_loop_matrices

    if controller.method == "continuous":
        raise ParameterError("sampled_stability needs a discrete controller (method 'zoh' or 'tustin').")
    T = float(controller.T)
    b = _loop_blocks(kind == "GS3", params, N, actuator)
    xs = np.asarray(x_H, dtype=float)
    rho = np.empty(xs.size)
    for i, x in enumerate(xs):
        P = _build(b, float(x), performance=False)
        # ZOH plant (w and u held over T); the lower LFT with the discrete controller gives the
        # transition matrix of the sampled loop by the same algebra as (4.3)
        Ad, Bd = zoh_matrices(P.A, np.hstack([P.B1, P.B2]), T)
        Pd = replace(P, A=Ad, B1=Bd[:, :P.nw], B2=Bd[:, P.nw:])
        Acl = closed_loop_matrices(Pd, controller.matrices(float(x), 0.0))[0]
        rho[i] = float(np.max(np.abs(np.linalg.eigvals(Acl))))
    lab = label or f"N={N}, {actuator} actuator, T={T:g} s"
    return SampledCheck(label=lab, x_H=xs, spectral_radius=rho, stable=bool(np.all(rho < 1.0)))


@dataclass(frozen=True)
class FrozenNormCheck:
    """Independent check of the L2-gain bound at frozen parameters (theta_dot = 0).

    (4.15) is affine in theta_dot and holds at both rate bounds, hence at
    theta_dot = 0; with X_dot = Y_dot = 0 it is the bounded-real LMI of the
    frozen loop, so ||T_zw(x_H)||_inf < gamma at every x_H. The norm is
    computed by Hamiltonian bisection (:func:`gantry.analysis.norms.hinf_norm`)
    on the SI-unit design plant with the SI-unit controller, independently of
    the LMI solution and the scaling.

    Attributes
    ----------
    x_H : (G,) array
    norm : (G,) array
    gamma : float
    passed : bool
        max norm <= gamma (1 + tol).
    tol : float
    """

    x_H: np.ndarray
    norm: np.ndarray
    gamma: float
    passed: bool
    tol: float

    def to_record(self) -> dict[str, Any]:
        """JSON-able summary."""
        k = int(np.argmax(self.norm))
        return {"passed": self.passed, "gamma": self.gamma, "max_norm": float(self.norm[k]),
                "worst_x_H": float(self.x_H[k]), "tol": self.tol, "points": int(self.x_H.size),
                "method": "Hamiltonian bisection (Bruinsma-Steinbuch)"}


def frozen_norms(synth: LPVSynthesisResult, weights: GSWeights, *, x_H: Sequence[float] = CONTROLLER_GRID,
                 params: GantryParameters = PROTOTYPE, factorization: str = "N=I-XY,M=I",
                 tol: float = 0.01) -> FrozenNormCheck:
    """Closed-loop H-inf norm of the design plant with K(x_H, 0) at each x_H (:class:`FrozenNormCheck`)."""
    from gantry.analysis.norms import hinf_norm
    from gantry.synthesis.verify import closed_loop_matrices

    b = _blocks(weights, params, 1, "ideal")
    xs = np.asarray(x_H, dtype=float)
    norms = np.empty(xs.size)
    for i, x in enumerate(xs):
        P = _build(b, float(x))
        K = synth.controller({"x_H": float(x)}, {"x_H": 0.0}, factorization=factorization)   # GS1: before G_I
        norms[i] = hinf_norm(closed_loop_matrices(P, K))[0]
    g = float(synth.gamma)
    return FrozenNormCheck(x_H=xs, norm=norms, gamma=g, passed=bool(np.max(norms) <= g * (1.0 + tol)), tol=tol)


# ----------------------------------------------------------------- design
def default_gs_options(**changes: Any) -> LPVSynthesisOptions:
    """Synthesis options of the GS designs: quadratic basis, D_hat = 0, bound 1e8, solver_eps 1e-7.

    The LMIs are solved on the plants in the common design coordinates of
    :func:`design_scaling` (as the LTI design), so the engine's own frequency
    and state scaling are off (``frequency_scale=1``, ``state_scaling=False``)
    and the bound R = 1e8 applies in design coordinates, as for the LTI design
    that reproduces gamma = 1.67.

    Deviation from the thesis: (4.29) uses the affine basis; with our design
    model the affine basis costs gamma (GS2: 16.8 against 4.5 in the same
    coordinates, docs/gs_investigation.md), so the quadratic basis
    X(theta) = X_0 + p X_1 + p^2 X_2 is the default. Pass ``basis="affine"``
    to run the thesis's choice.
    """
    base = dict(basis="quadratic", solver_eps=1e-7, frequency_scale=1.0, state_scaling=False)
    base.update(changes)
    return LPVSynthesisOptions(**base)


@dataclass(frozen=True, eq=False)
class GSDesign:
    """One GS design (Section 4.2.3): synthesis, verification, controllers, checks.

    Attributes
    ----------
    kind : str
    weights : GSWeights
    synthesis : LPVSynthesisResult
        gamma, solver reports, dense-grid verification (4.15), all in the
        design coordinates ``synthesis.coordinates`` (:func:`design_scaling`).
    controller : InterpolatedController or None
        The 2q discretized controllers (4.23) for online interpolation (4.28).
    frozen_checks : tuple of FrozenCheck
        Continuous-time frozen-parameter stability (design model, 12th-order beam).
    thesis_gamma : float or None
    elapsed : float
    factorization : str
    sampled_checks : tuple of SampledCheck
        Stability of the sampled-data loop with the discrete controller.
    frozen_norm : FrozenNormCheck or None
        Independent (Hamiltonian) H-inf norm of the frozen loops against gamma.
    """

    kind: str
    weights: GSWeights
    synthesis: LPVSynthesisResult
    controller: Any
    frozen_checks: tuple[FrozenCheck, ...]
    thesis_gamma: float | None
    elapsed: float
    factorization: str = "N=I-XY,M=I"
    sampled_checks: tuple[SampledCheck, ...] = ()
    frozen_norm: FrozenNormCheck | None = None

    @property
    def gamma(self) -> float:
        """Certified L2-gain bound (back-off gamma, verified on the dense grid)."""
        return self.synthesis.gamma

    def continuous_controller(self, x_H: float, x_H_dot: float = 0.0):
        """Final continuous controller (A, B, C, D) at (x_H, x_H_dot) in SI units, inputs [r, e_J(, e_T)]."""
        return _final_controller(self.synthesis, self.weights, x_H, x_H_dot, self.factorization)

    def record(self) -> dict[str, Any]:
        """JSON-able record: gamma (computed) beside the thesis value, solver status, checks."""
        rec = self.synthesis.record()
        rec.update({
            "kind": self.kind,
            "gamma_thesis": self.thesis_gamma,
            "weights": self.weights.to_record(),
            "frozen_checks": [c.to_record() for c in self.frozen_checks],
            "sampled_checks": [c.to_record() for c in self.sampled_checks],
            "frozen_norm": None if self.frozen_norm is None else self.frozen_norm.to_record(),
            "design_elapsed_seconds": self.elapsed,
            "factorization": self.factorization,
            "controller_grid_q": None if self.controller is None else int(self.controller.theta_grid.size),
        })
        return rec


def design_gs(kind: str = "GS2", params: GantryParameters = PROTOTYPE, *,
              options: LPVSynthesisOptions | None = None, verify: bool = True,
              controllers: bool = True, checks: bool = True, q: int = 41, T: float = 1e-4,
              method: str = "zoh", factorization: str = "N=I-XY,M=I",
              design_grid: Sequence[float] = DESIGN_GRID, rate_bounds: tuple[float, float] = RATE_BOUNDS,
              coordinates: DesignCoordinates | None = DesignCoordinates(),
              **weights: Any) -> GSDesign:
    """Run one of the thesis's GS designs (Section 4.2.3) (default options: :func:`default_gs_options`).

    Parameters
    ----------
    kind : {"GS1", "GS2", "GS3"}
    params : GantryParameters
    options : LPVSynthesisOptions, optional
        Default: :func:`default_gs_options` (quadratic basis, D_hat = 0, bound 1e8).
    verify : bool
        Dense-grid check on x_H in 0.2:0.001:0.6 (refinement loop on failure).
    controllers : bool
        Build the q controllers (4.23), discretized (ZOH, T), for interpolation.
    checks : bool
        Frozen-parameter checks: continuous-time stability with the design model
        and with the 12th-order beam + compensated transmission, sampled-data
        stability of both with the discrete controller (needs ``controllers``),
        and the independent frozen H-inf norm against gamma. A failed check
        raises :class:`~gantry.errors.VerificationError`.
    q, T, method :
        Controller grid size, sampling time [s], "zoh" or "tustin".
    factorization : str
        Choice in (4.17).
    design_grid, rate_bounds :
        (4.30).
    coordinates : DesignCoordinates or None
        Common design coordinates of all grid plants (:func:`design_scaling`);
        None = solve on the SI plants with the engine's own scaling (then pass
        options with ``frequency_scale=None, state_scaling=True``).
    **weights :
        Overrides of :func:`gs_weights` (omega, W_d1, ...).

    Returns
    -------
    GSDesign
    """
    from gantry.errors import VerificationError
    from gantry.reference import thesis_tables

    t0 = time.perf_counter()
    wt = gs_weights(kind, **weights)
    sc = None if coordinates is None else design_scaling(wt, params, coordinates=coordinates)
    lpv = gs_lpv_plant(kind, weights=wt, params=params, grid=design_grid, rate_bounds=rate_bounds)
    if options is None:
        options = default_gs_options() if sc is not None else default_gs_options(frequency_scale=None,
                                                                                  state_scaling=True)
    synth = hinf_lpv(lpv, options=options, verify_grid={"x_H": VERIFY_GRID} if verify else None, coordinates=sc)
    ctrl = None
    if controllers:
        from gantry.controllers.interpolation import build_interpolated_controller

        grid = np.linspace(min(VERIFY_GRID), max(VERIFY_GRID), require_int_at_least("q", q, 2))
        y_names = ("r", "e_J", "e_T") if kind == "GS3" else ("r", "e_J")
        ctrl = build_interpolated_controller(
            lambda th, thd: _final_controller(synth, wt, th, thd, factorization),
            theta_grid=grid, rate_bounds=rate_bounds, T=T, method=method,
            input_names=y_names, output_names=("u_K",))
    frozen: list[FrozenCheck] = []
    sampled: list[SampledCheck] = []
    fnorm = None
    if checks:
        models = ((1, "ideal", "design model (N=1, ideal actuator)"),
                  (5, "compensated", "12th-order beam (N=5), compensated transmission"))
        for N, act, lab in models:
            frozen.append(frozen_stability(synth, wt, params=params, N=N, actuator=act,
                                           factorization=factorization, label=lab))
        if ctrl is not None and ctrl.method != "continuous":
            for N, act, lab in models:
                sampled.append(sampled_stability(ctrl, kind=kind, params=params, N=N, actuator=act,
                                                 label=f"{lab}, {method.upper()} T = {T:g} s"))
        fnorm = frozen_norms(synth, wt, params=params, factorization=factorization)
        failed = ([c.label for c in frozen if not c.stable] + [c.label for c in sampled if not c.stable]
                  + ([] if fnorm.passed else [f"frozen H-inf norm {np.max(fnorm.norm):.4g} > gamma {fnorm.gamma:.4g}"]))
        if failed:
            raise VerificationError(f"{kind} design failed its checks: {'; '.join(failed)}.")
    try:
        g_th = float(thesis_tables()["designs"][kind]["gamma"])
    except Exception:  # pragma: no cover - reference file missing
        g_th = None
    return GSDesign(kind=kind, weights=wt, synthesis=synth, controller=ctrl, frozen_checks=tuple(frozen),
                    thesis_gamma=g_th, elapsed=time.perf_counter() - t0, factorization=factorization,
                    sampled_checks=tuple(sampled), frozen_norm=fnorm)
