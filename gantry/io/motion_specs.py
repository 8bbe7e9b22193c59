"""From the scenario specs of an experiment to motion profiles and scenario ids.

Used twice: by the experiment checks when the file loads (feasibility of
every profile and head case before any design runs) and by the scenario
stage (:mod:`gantry.runner.scenarios`) to build the runs, so both see the
same profiles.

Head cases: a fixed position ("0.2", "0.4", "0.6" or a number), or
"moving". The moving head follows the Section 3.6 head profile (v_max 2.5
m/s, a_max 25 m/s^2, t_r 0.02 s) from ``head_start`` (0.2 m) over 0.4 m for
the 0.5 m beam move, and over the beam's own distance for the shorter moves
(Tables 4.3/4.4: "a simultaneous motion along the x-axis of equal length as
the beam motion") -- the thesis does not give the head profile parameters for
those, so gantry uses the same Section 3.6 parameters. An explicit
``head_profile`` in the experiment overrides this.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

from gantry.errors import ConfigError
from gantry.io.experiment_scenarios import ExplicitProfile, NamedProfile, OptimalProfile, ScenarioSpec


@lru_cache(maxsize=256)
def _optimal(distance: float, M: float, t_r: float, F_max: float, F_v: float, F_c: float):
    from gantry.motion.optimize import optimize_positioning

    return optimize_positioning(distance, M=M, t_r=t_r, F_max=F_max, F_v=F_v, F_c=F_c).profile


def beam_profile(p: Any, params) -> tuple[Any, float, str]:
    """(profile, distance in mm, kind) of one beam profile spec; kind is "smooth", "bang-bang" or "optimal"."""
    from gantry.motion.profile import SMOOTH_JERK_LIMIT, jerk_limited_profile, thesis_profile

    if isinstance(p, NamedProfile):
        return thesis_profile(p.distance_mm, p.type), float(p.distance_mm), p.type
    if isinstance(p, ExplicitProfile):
        kind = "smooth" if p.a_max / p.t_r <= SMOOTH_JERK_LIMIT else "bang-bang"
        return (jerk_limited_profile(p.distance, v_max=p.v_max, a_max=p.a_max, t_r=p.t_r),
                round(abs(p.distance) * 1e3, 6), kind)
    if isinstance(p, OptimalProfile):
        prof = _optimal(p.optimal_distance, params.total_mass, p.t_r, p.F_max, params.friction.F_v,
                        params.friction.F_c)
        return prof, round(abs(p.optimal_distance) * 1e3, 6), "optimal"
    raise ConfigError(f"unknown profile spec {p!r}")  # pragma: no cover - schema prevents it


def head_case(spec: ScenarioSpec, case: Any, distance_mm: float) -> tuple[Any, float | None, str]:
    """(head_profile, head_fixed, label) for one head case of ``spec`` (module docstring)."""
    from gantry.motion.profile import head_profile, jerk_limited_profile

    if case == "moving":
        if spec.head_profile is not None:
            hp = spec.head_profile
            return jerk_limited_profile(hp.distance, v_max=hp.v_max, a_max=hp.a_max, t_r=hp.t_r,
                                        start=spec.head_start), None, "moving"
        d = 0.4 if distance_mm >= 500 else distance_mm * 1e-3
        return head_profile(x_start=spec.head_start, x_end=spec.head_start + d), None, "moving"
    x = float(case)
    return None, x, (case if isinstance(case, str) else f"{x:g}")


def scenario_id(controller_id: str, distance_mm: float, kind: str, head_label: str) -> str:
    """``<controller>-<distance>mm-<type>-<head>``, e.g. ``LTI-500mm-smooth-moving``."""
    return f"{controller_id}-{distance_mm:g}mm-{kind}-{head_label}"
