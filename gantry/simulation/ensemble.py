"""Ensembles of runs over the model's uncertainty (issue 27; docs/uncertainty.md).

One controller, designed on the nominal model, is simulated on N members of
a family of plants: member 0 is the nominal run, members 1..N-1 are drawn by
a seeded Latin hypercube (:class:`scipy.stats.qmc.LatinHypercube`) over

* the model's uncertainty (:data:`UNCERTAIN_PARAMETERS`): Coulomb and
  viscous friction (2.16), the joint/tip friction split, the modal damping,
  the belt stiffness k (2.23) and the head mass, each within bounds stated
  and justified in docs/uncertainty.md; and
* numerical nuisance (``nuisance=True``): the rest position within one count
  of the linear encoder (:attr:`Scenario.initial_offset`) and the start of
  the motion within one sample (:attr:`Scenario.start_delay`), which move
  nothing physical but the phase of the quantizer and of the 10 kHz grid.

The controller and the inner-loop compensator (3.5) stay those of the
nominal model (:attr:`Scenario.compensator_params`): a member with another
belt stiffness is a plant the compensator was not designed for.

A member is a pure function of (seed, N, bounds, its index): two ensembles
with the same seed are bit-identical.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Mapping

import numpy as np

from gantry.errors import ConfigError
from gantry.params import GantryParameters
from gantry.simulation.scenario import Scenario

__all__ = ["UncertainParameter", "UNCERTAIN_PARAMETERS", "NUISANCE", "Member", "draw_members",
           "member_parameters", "member_scenario", "bounds_problems", "check_bounds"]


@dataclass(frozen=True)
class UncertainParameter:
    """One uncertain model parameter of an ensemble.

    Attributes
    ----------
    name : str
        The key in an experiment's ``simulation.ensemble.parameters``.
    relative : bool
        True: bounds are factors of the nominal value (so that they follow a model override); False:
        the bounds are values of the parameter itself.
    bounds : (float, float)
        Default bounds (docs/uncertainty.md says why).
    allowed : (float, float)
        The physical range the bounds must stay in (closed), checked when the experiment loads.
    unit : str
        Unit of the bounds ("x nominal" for factors).
    """

    name: str
    relative: bool
    bounds: tuple[float, float]
    allowed: tuple[float, float]
    unit: str
    description: str


UNCERTAIN_PARAMETERS: dict[str, UncertainParameter] = {p.name: p for p in (
    UncertainParameter("F_c", True, (0.7, 1.3), (0.0, 10.0), "x nominal",
                       "Coulomb friction F_c of (2.16) (Table 2.1: approximately 50 N)"),
    UncertainParameter("F_v", True, (0.7, 1.3), (0.0, 10.0), "x nominal",
                       "viscous friction F_v of (2.16) (Table 2.1: approximately 100 N s/m)"),
    UncertainParameter("friction_joint_fraction", False, (0.3, 0.7), (0.0, 1.0), "share",
                       "share of the friction at the joint, the rest at the tip (the thesis does not say)"),
    UncertainParameter("zeta", True, (0.5, 2.0), (0.0, 40.0), "x nominal",
                       "modal damping ratio of every flexible mode (heuristic in the thesis: 0.02)"),
    UncertainParameter("k", True, (0.8, 1.2), (0.01, 10.0), "x nominal",
                       "belt stiffness k of (2.23) (the belt tension varies, Chapter 6)"),
    UncertainParameter("M_H", True, (0.95, 1.05), (0.1, 10.0), "x nominal",
                       "placement-head mass M_H (Table 2.1: 7.57 kg; a picked part adds to it)"),
)}

#: The nuisance coordinates of a member: rest position within one encoder count, motion start within a sample.
NUISANCE = ("encoder_phase", "start_phase")


@dataclass(frozen=True)
class Member:
    """One member of an ensemble: its index, parameter values and nuisance coordinates.

    ``values`` maps each uncertain parameter to its factor (``relative``) or value; ``encoder_phase`` and
    ``start_phase`` lie in [0, 1): the rest position is ``(encoder_phase - 0.5)`` encoder counts off the
    reference, the motion starts ``start_phase`` samples late (member 0 and an ensemble without nuisance:
    0.5 and 0, the nominal run).
    """

    index: int
    values: dict[str, float] = field(default_factory=dict)
    encoder_phase: float = 0.5
    start_phase: float = 0.0

    def as_dict(self) -> dict[str, float | int]:
        return {"member": self.index, **self.values, "encoder_phase": self.encoder_phase,
                "start_phase": self.start_phase}


def bounds_problems(bounds: Mapping[str, tuple[float, float]], params: GantryParameters) -> list[tuple[str, str]]:
    """(parameter, what is wrong) for every bound of an ensemble that is not allowed with the model ``params``.

    Refused: an unknown parameter, bounds not finite or low > high, bounds outside the parameter's
    physical range (:attr:`UncertainParameter.allowed`), and a ``zeta`` factor that makes a mode
    overdamped with this model's damping.
    """
    out: list[tuple[str, str]] = []
    for name, (lo, hi) in bounds.items():
        if name not in UNCERTAIN_PARAMETERS:
            out.append((name, f"not an uncertain parameter of the ensemble; allowed: {', '.join(UNCERTAIN_PARAMETERS)}."))
            continue
        p = UNCERTAIN_PARAMETERS[name]
        lo, hi = float(lo), float(hi)
        if not (np.isfinite(lo) and np.isfinite(hi)) or lo > hi:
            out.append((name, f"bounds must be finite with low <= high; got [{lo:g}, {hi:g}]."))
        elif lo < p.allowed[0] or hi > p.allowed[1]:
            out.append((name, f"bounds [{lo:g}, {hi:g}] leave the physical range [{p.allowed[0]:g}, "
                              f"{p.allowed[1]:g}] ({p.unit}; {p.description})."))
        elif name == "zeta" and params.beam.zeta * hi >= 1.0:
            out.append((name, f"a factor {hi:g} on the modal damping {params.beam.zeta:g} gives zeta = "
                              f"{params.beam.zeta * hi:g} >= 1; the factors must keep every mode underdamped "
                              f"(high < {1.0 / params.beam.zeta:g})."))
    return out


def check_bounds(bounds: Mapping[str, tuple[float, float]], params: GantryParameters) -> None:
    """Raise on the first of :func:`bounds_problems`.

    Raises
    ------
    ConfigError
        ``<parameter>: <what is wrong>``.
    """
    for name, why in bounds_problems(bounds, params)[:1]:
        raise ConfigError(f"{name}: {why}")


def draw_members(n: int, seed: int, bounds: Mapping[str, tuple[float, float]], *,
                 nuisance: bool = True) -> list[Member]:
    """Member 0 (nominal) and members 1..n-1 from a seeded Latin hypercube over ``bounds`` (and the nuisance).

    Each member's values are ``lo + u (hi - lo)`` with ``u`` its hypercube coordinate; the hypercube has one
    dimension per parameter in ``bounds`` (in their order), then the two nuisance coordinates.

    Raises
    ------
    ConfigError
        If ``n < 1``.
    """
    from scipy.stats import qmc

    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ConfigError(f"an ensemble has at least one member (the nominal run); got {n!r}.")
    names = list(bounds)
    nominal = {k: 1.0 if UNCERTAIN_PARAMETERS[k].relative else None for k in names}
    members = [Member(0, {k: v for k, v in nominal.items() if v is not None})]
    dim = len(names) + (len(NUISANCE) if nuisance else 0)
    if n == 1 or dim == 0:
        return members + [Member(i) for i in range(1, n)]
    u = qmc.LatinHypercube(d=dim, rng=np.random.default_rng(seed)).random(n - 1)
    for i, row in enumerate(u, start=1):
        values = {k: float(bounds[k][0] + row[j] * (bounds[k][1] - bounds[k][0])) for j, k in enumerate(names)}
        phases = (float(row[-2]), float(row[-1])) if nuisance else (0.5, 0.0)
        members.append(Member(i, values, *phases))
    return members


def member_parameters(params: GantryParameters, member: Member) -> GantryParameters:
    """The plant parameters of ``member`` (its factors applied to the nominal ``params``)."""
    v = member.values
    f = lambda name: float(v.get(name, 1.0))  # noqa: E731
    return replace(
        params,
        friction=replace(params.friction, F_c=params.friction.F_c * f("F_c"), F_v=params.friction.F_v * f("F_v")),
        beam=replace(params.beam, zeta=params.beam.zeta * f("zeta")),
        transmission=replace(params.transmission, k=params.transmission.k * f("k")),
        head=replace(params.head, M_H=params.head.M_H * f("M_H")),
    )


def member_scenario(scenario: Scenario, member: Member, params: GantryParameters) -> Scenario:
    """``scenario`` for ``member``: its friction split, encoder and start phases; the nominal compensator.

    ``params`` are the nominal parameters the controller and the inner-loop compensator were designed with.
    """
    friction = scenario.friction
    if "friction_joint_fraction" in member.values:
        friction = replace(friction, joint_fraction=member.values["friction_joint_fraction"])
    q = params.sensors.linear_resolution if scenario.quantize else 0.0
    return replace(scenario, name=f"{scenario.name}#m{member.index}", friction=friction,
                   initial_offset=(member.encoder_phase - 0.5) * q,
                   start_delay=member.start_phase * float(params.sensors.T), compensator_params=params)
