"""Generalized plants of the three gain-scheduled designs of Section 4.2.3 (Figures 4.7, 4.8).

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

In GS1 and GS2 w = [r, d1, d2], z = [z1, z3] with z3 = W_z3 q_flex, u = u_K:
the thesis drops z2 in all three designs, and so does gantry for GS1 and GS2
(``W_z2 > 0`` adds z2 = W_z2 u_K). The problem is then singular (D12 = 0):
near the optimum the controllers get poles far above the 10 kHz sampling rate
and the sampled loop goes unstable, so the synthesis imposes a pole region
|s| < :data:`DEFAULT_POLE_REGION` on the frozen closed loops at the design
points (Chilali-Gahinet, with the X(theta), Y(theta) of (4.15)) and accepts a
gamma only if the 10 kHz loop of its interpolated controller is stable
(docs/gs_design.md, section 2). Deviation for GS3: with the thesis's structure
(no z2, one d2 shared by both sensors as w of (4.32)) no gamma up to 8.8 gave a
10 kHz loop stable with the 12th-order beam (the tip feedback destabilizes the
second bending mode; with a shared d2 the difference e_J - e_T is noise-free and
the design relies on it), so GS3 keeps z2 = :data:`GS3_W_Z2` u_K and one noise
per sensor (w = [r, d1, d2_J, d2_T]); ``W_z2=0, shared_d2=True`` gives the
thesis's structure. d1 is a force W_d1 d1 at the beam joint (so B1 depends on
x_H, as the thesis states: "only A and B1 depend on theta"), d2 an output
disturbance W_d2 d2 on the measured
position(s). The block reading is documented in docs/gs_design.md.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np

from gantry._validate import require_int_at_least, require_one_of, require_positive
from gantry.designs.lti import DesignCoordinates
from gantry.errors import ParameterError
from gantry.params import PROTOTYPE, GantryParameters
from gantry.systems.grid import Gridded, SchedulingGrid, SchedulingParameter
from gantry.systems.plant import GeneralizedPlant
from gantry.synthesis.pole_region import PoleRegion
from gantry.synthesis.scaling import PlantScaling

__all__ = ["GSWeights", "gs_weights", "gs_plant", "gs_lpv_plant", "physical_plant", "design_scaling",
           "loop_stack", "DESIGN_GRID", "RATE_BOUNDS", "VERIFY_GRID", "CONTROLLER_GRID", "DESIGN_COORDINATES_X_H",
           "DEFAULT_W_Z2", "DEFAULT_POLE_REGION", "KINDS"]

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

#: The three GS designs of Section 4.2.3.
KINDS = ("GS1", "GS2", "GS3")
_KINDS = KINDS
#: Weight of z2 = W_z2 u_K in the GS designs: None, z2 not used (thesis, Section 4.2.3).
DEFAULT_W_Z2 = None
#: GS3's z2 weight (a deviation, module docstring).
GS3_W_Z2 = 1e-5
#: Pole region of the frozen closed loops at the design points [rad/s] (docs/gs_design.md, section 2):
#: |s| < 1e4 rad/s, about a third of the Nyquist frequency pi / T = 31.4 krad/s of the 10 kHz controller.
DEFAULT_POLE_REGION = PoleRegion(max_modulus=1.0e4)

_DEFAULTS: dict[str, dict[str, Any]] = {
    "GS1": dict(omega=450.0, zeta=0.9, c_I=1100.0, W_d1=2000.0, W_d2=0.3, W_z3=5.0, W_z1_mix=None, W_z2=DEFAULT_W_Z2),
    "GS2": dict(omega=400.0, zeta=None, c_I=None, W_d1=2000.0, W_d2=0.5, W_z3=5.0, W_z1_mix=None, W_z2=DEFAULT_W_Z2),
    # GS3: z2 and one noise per sensor, deviations (module docstring): with the thesis's structure no gamma up
    # to 8.8 gave a 10 kHz loop that is stable with the 12th-order beam (docs/gs_design.md)
    "GS3": dict(omega=450.0, zeta=None, c_I=None, W_d1=2000.0, W_d2=0.1, W_z3=4.0, W_z1_mix=(0.75, 0.25),
                W_z2=GS3_W_Z2, shared_d2=False),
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
        Weight of z2 = W_z2 u_K; None or 0 = z2 not used (thesis, default).
    shared_d2 : bool
        GS3 only: one d2 on both sensors, w = [r, d1, d2] as (4.32) (default;
        D21 then loses row rank, which the LMI route does not need), or one
        noise per sensor (False).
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
    shared_d2: bool = True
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
    return GeneralizedPlant.from_matrices(A, B1, B2, C1, C2, D11, D12, D21, w=tuple(w_names), u=("u_K",),
                                          z=tuple(z_names), y=tuple(m[0] for m in meas), states=tuple(states),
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
                 actuator: str = "ideal") -> Gridded:
    """The GS design plant G(x_H) on the design grid (4.30), scheduled by ``x_H``, in SI units.

    :func:`design_gs` hands it to :func:`hinf_lpv` together with the common
    transform of :func:`design_scaling` (``coordinates``).
    """
    weights = weights or gs_weights(kind)
    b = _blocks(weights, params, N, actuator)
    par = SchedulingParameter("x_H", bounds=tuple(bounds), rate_bounds=tuple(rate_bounds), unit="m")
    return Gridded.sample(lambda th: _build(b, th["x_H"]), SchedulingGrid([par], {"x_H": list(grid)}))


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


def loop_stack(b: _Blocks, x_H: Sequence[float], *, performance: bool = False) -> dict[str, np.ndarray]:
    """The plants of :func:`_build` at every x_H, matrices stacked along a leading axis (batched checks)."""
    Ps = [_build(b, float(x), performance=performance) for x in x_H]
    return {k: np.stack([getattr(P, k) for P in Ps]) for k in ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21",
                                                                "D22")}
