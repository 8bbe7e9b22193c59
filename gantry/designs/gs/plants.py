"""Generalized plants of the three gain-scheduled designs of Section 4.2.3 (Figures 4.7, 4.8).

Generalized plants G(x_H) (4.12), scheduled by theta = x_H, built block by
block from the design model of Section 3.3 (beam (2.22) with N = 1 flexible
mode after the ideal actuator (3.6)) and the weights of
:mod:`gantry.blocks.weights`:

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

import functools
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from gantry._validate import require_int_at_least, require_one_of, require_positive
from gantry.blocks import weights as wmod
from gantry.blocks.actuator import actuator_block
from gantry.blocks.beam import beam_block
from gantry.designs.lti import DesignCoordinates
from gantry.errors import ParameterError
from gantry.model.beam import lpv_beam
from gantry.params import PROTOTYPE, GantryParameters
from gantry.systems.grid import Gridded, SchedulingGrid, SchedulingParameter
from gantry.systems.plant import GeneralizedPlant
from gantry.synthesis.pole_region import PoleRegion
from gantry.synthesis.scaling import PlantScaling
from gantry.systems.connect import build_generalized_plant, gain_block, ss_block, sum_block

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
#: |s| < 3e3 rad/s, a tenth of the Nyquist frequency pi / T = 31.4 krad/s of the 10 kHz controller.
#: |s| < 1e4 also gives a stable 10 kHz loop (GS2 gamma 4.55 against 5.06), but its controllers have
#: 460x the high-frequency gain (|K_eJ| 4e7 N/m at 1e4 rad/s) and rate terms X Y_dot so large that the
#: head's stop at x_H = 0.6 m drives u_K to 8.8 kN (0.5 m move: 84 mm peak error against 29 mm).
DEFAULT_POLE_REGION = PoleRegion(max_modulus=3.0e3)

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
    design_modes : int
        Flexible modes N of the design model (2.22) (Section 3.3: N = 1, the
        thesis's choice and the default). N = 2 puts the second bending mode
        into the design plant, for the light beams of Section 5.3 whose second
        mode falls into the controller's band (docs/gs_design.md, section 9); z3 still
        weights the first mode only (a choice: the second mode is in the model
        so that the controller does not destabilize it, not as a performance
        output).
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
    design_modes: int = 1

    def __post_init__(self) -> None:
        require_one_of("kind", self.kind, _KINDS)
        require_int_at_least("design_modes", self.design_modes, 1)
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
    allowed = set(base) | {"W_z2", "shared_d2", "q_flex", "design_modes"}
    unknown = sorted(set(overrides) - allowed)
    if unknown:
        raise ParameterError(f"Unknown weight parameters {unknown} for {kind}; allowed: {sorted(allowed)}.")
    base.update(overrides)
    return GSWeights(kind=kind, **base)


# ------------------------------------------------------------------ blocks
@dataclass(frozen=True)
class _Blocks:
    """The constant blocks of a GS plant (actuator, W_z1, G_I), built once per design; the beam is built per x_H.

    ``plants`` memoizes :func:`_build` per (x_H, performance): the checks of one design ask for the same
    dense-grid plants at every candidate gamma (about 9000 builds of 400 distinct plants for GS2).
    """

    weights: GSWeights
    beam: Any
    act: Any
    W: Any
    G_I: Any
    N: int
    plants: dict = field(default_factory=dict, repr=False, compare=False)


@functools.lru_cache(maxsize=16)
def _blocks(weights: GSWeights, params: GantryParameters, N: int, actuator: str) -> _Blocks:
    """The blocks of one (weights, model, N, actuator), shared by every check of a design (and their plants)."""
    if weights.kind == "GS1":
        Wtf = wmod.W_z1(omega=weights.omega, zeta=weights.zeta, c_I=weights.c_I)
        G_I = wmod.as_state_space(wmod.G_I(c_I=weights.c_I), name="G_I", inputs="e_J", outputs="eps", states="x_I")
    else:
        Wtf = wmod.W_z1_first_order(omega=weights.omega)
        G_I = None
    return _Blocks(weights=weights, beam=lpv_beam(params, N), act=actuator_block(params, actuator),
                   W=wmod.as_state_space(Wtf, name="W_z1", states="x_Wz1"), G_I=G_I, N=N)


def _build(b: _Blocks, x_H: float, *, performance: bool = True) -> GeneralizedPlant:
    """The generalized plant of Figure 4.7 / 4.8 at x_H from named blocks (module docstring).

    ``performance=False``: the unweighted loop of :func:`physical_plant` (w = [r, d1], no z).
    Built once per (x_H, performance) and block set (``b.plants``).
    """
    key = (float(x_H), bool(performance))
    if key not in b.plants:
        b.plants[key] = _assemble(b, float(x_H), performance=performance)
    return b.plants[key]


def _assemble(b: _Blocks, x_H: float, *, performance: bool) -> GeneralizedPlant:
    wt = b.weights
    kind = wt.kind
    tip = kind == "GS3"
    integ = kind == "GS1" and performance
    if not performance:
        w = ["r", "d1"]
    elif tip and not wt.shared_d2:
        w = ["r", "d1", "d2_J", "d2_T"]
    else:
        w = ["r", "d1", "d2"]
    flexible = ("q1_k_normalized" if wt.q_flex == "q1_k_normalized" else "q1") if performance else None
    beam = beam_block(b.beam, x_H, inputs=("joint",), outputs=("joint", "tip") if tip else ("joint",),
                      flexible=flexible)
    blocks = [b.act, beam]
    if integ:
        blocks.append(b.G_I)                                                    # eps = G_I e_J (4.8)
    blocks += [gain_block(wt.W_d1, inputs="d1", outputs="f_d1", name="W_d1"),  # force at the joint
               sum_block(["u_B", "f_d1"], "F_0", name="sum_F")]
    for err, pos, noise in (("e_J", "y_J", "d2_J" if "d2_J" in w else "d2"), ("e_T", "y_T", "d2_T" if "d2_T" in w else "d2")):
        if err == "e_T" and not tip:
            continue
        if noise in w:
            blocks += [gain_block(wt.W_d2, inputs=noise, outputs=f"n_{err}", name=f"W_d2_{err}"),
                       sum_block(["r", f"-{pos}", f"-n_{err}"], err, name=f"sum_{err}")]
        else:
            blocks.append(sum_block(["r", f"-{pos}"], err, name=f"sum_{err}"))
    if integ:
        y = ["r", "eps"]
    elif tip:
        y = ["r", "e_J", "e_T"]
    else:
        y = ["r", "e_J"]
    z: list[str] = []
    if performance:
        if integ:
            s_in = "eps"
        elif tip:
            s_in = "e_mix"
            blocks.append(gain_block(np.array([list(wt.W_z1_mix)]), inputs=["e_J", "e_T"], outputs="e_mix",
                                     name="mix"))                              # (4.34)
        else:
            s_in = "e_J"
        blocks.append(ss_block(b.W.A, b.W.B, b.W.C, b.W.D, inputs=s_in, outputs="z1", states="x_Wz1", name="W_z1"))
        z.append("z1")
        if wt.W_z2 is not None:
            blocks.append(gain_block(wt.W_z2, inputs="u_K", outputs="z2", name="W_z2"))
            z.append("z2")
        blocks.append(gain_block(wt.W_z3, inputs="q1", outputs="z3", name="W_z3"))   # the first mode only
        z.append("z3")
    # states in block order: actuator, beam, [G_I], W_z1
    order = [b.act, beam] + ([b.G_I] if integ else []) + [x for x in blocks if x.name == "W_z1"]
    rest = [x for x in blocks if all(x is not o for o in order)]
    return build_generalized_plant(order + rest, w=w, u=["u_K"], z=z, y=y, name=f"{kind}_plant")


def gs_plant(x_H: float, *, kind: str = "GS2", weights: GSWeights | None = None,
             params: GantryParameters = PROTOTYPE, N: int | None = None, actuator: str = "ideal") -> GeneralizedPlant:
    """Generalized plant (4.12) of a GS design at a frozen head position x_H.

    Parameters
    ----------
    x_H : float
        Head position [m], 0 <= x_H <= l.
    kind : {"GS1", "GS2", "GS3"}
    weights : GSWeights, optional
        Default: the thesis's (:func:`gs_weights`).
    params : GantryParameters
    N : int, optional
        Flexible beam modes; default the design model's, ``weights.design_modes`` (thesis: 1).
    actuator : {"ideal", "compensated"}
        Ideal actuator (3.6) or the compensated belt drive.
    """
    weights = weights or gs_weights(kind)
    N = weights.design_modes if N is None else N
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
                 bounds: tuple[float, float] = (0.18, 0.65), N: int | None = None,
                 actuator: str = "ideal") -> Gridded:
    """The GS design plant G(x_H) on the design grid (4.30), scheduled by ``x_H``, in SI units.

    :func:`design_gs` hands it to :func:`hinf_lpv` together with the common
    transform of :func:`design_scaling` (``coordinates``).
    """
    weights = weights or gs_weights(kind)
    b = _blocks(weights, params, weights.design_modes if N is None else N, actuator)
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
    return coordinates.scaling(_build(_blocks(weights, params, weights.design_modes, "ideal"), float(x_H_ref)))


def loop_stack(b: _Blocks, x_H: Sequence[float], *, performance: bool = False) -> dict[str, np.ndarray]:
    """The plants of :func:`_build` at every x_H, matrices stacked along a leading axis (batched checks)."""
    Ps = [_build(b, float(x), performance=performance) for x in x_H]
    return {k: np.stack([getattr(P, k) for P in Ps]) for k in ("A", "B1", "B2", "C1", "C2", "D11", "D12", "D21",
                                                                "D22")}
