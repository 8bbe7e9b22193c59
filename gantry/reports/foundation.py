"""Report rows for reference motion and beam redesign: Tables 3.1, 5.1, 5.2 and A.1.

Every value is computed by :mod:`gantry.motion` / :mod:`gantry.beam_design`;
the thesis's printed value is placed beside it under the same key plus
``_thesis`` (keys as in ``thesis_tables.yaml``). Units: times in ms, lengths
in cm, stresses in MPa, forces in N, percentages in %.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Any

from gantry.beam_design.section import RATIO_LIMIT, THESIS_BEAMS, thesis_beam
from gantry.beam_design.stresses import SIGMA_Y_DEFAULT, beam_stresses
from gantry.motion.force import largest_mass, peak_force
from gantry.motion.ideal import ideal_positioning_time
from gantry.motion.optimize import SECTION_5_1, BeamMassCase, beam_mass_study
from gantry.motion.profile import SMOOTH_JERK_LIMIT, THESIS_PROFILES, jerk_limited_profile
from gantry.params import PROTOTYPE
from gantry.reference import thesis_tables

__all__ = ["table_3_1_rows", "table_5_1_rows", "table_5_2_rows", "table_a_1_rows"]


def table_3_1_rows() -> list[dict[str, Any]]:
    """Table 3.1: reference profiles and their ideal (+-10 um) positioning times.

    Keys: ``distance_mm``, ``type``, ``v_max``, ``a_max``, ``t_r`` (the program's
    profile definitions) and their ``_thesis`` values; ``ideal_ms`` (entry into
    +-10 um, :func:`gantry.motion.ideal.ideal_positioning_time`) and
    ``ideal_ms_thesis``; ``duration_ms`` (total profile duration), ``case``
    (which limits are reached), ``j_max``, ``smooth`` (a_max/t_r <= 850 m/s^3),
    ``peak_force_N`` for the prototype's total mass and friction (3.15), and ``M_max_890_kg``, the largest
    moving mass for which the profile needs at most the 890 N of Section 5.1 (the mass the profile
    fits; Table 2.1's moving mass is 23.7 kg).
    """
    ref = {(r["distance_mm"], r["type"]): r for r in thesis_tables()["table_3_1"]}
    M = PROTOTYPE.total_mass
    fr = PROTOTYPE.friction
    rows = []
    for spec in THESIS_PROFILES:
        prof = jerk_limited_profile(spec.distance_mm * 1e-3, v_max=spec.v_max, a_max=spec.a_max,
                                    t_r=spec.t_r)
        row: dict[str, Any] = {
            "distance_mm": spec.distance_mm,
            "type": spec.kind,
            "v_max": spec.v_max,
            "a_max": spec.a_max,
            "t_r": spec.t_r,
            "ideal_ms": ideal_positioning_time(prof) * 1e3,
            "duration_ms": prof.duration * 1e3,
            "case": prof.phases.case,
            "peak_velocity": prof.peak_velocity,
            "peak_acceleration": prof.peak_acceleration,
            "j_max": prof.j_max,
            "smooth": bool(prof.j_max <= SMOOTH_JERK_LIMIT),
            "peak_force_N": peak_force(prof, M=M, F_v=fr.F_v, F_c=fr.F_c).F_peak,
            "M_max_890_kg": largest_mass(prof, F_v=fr.F_v, F_c=fr.F_c, F_max=SECTION_5_1["F_max"]),
        }
        r = ref.get((spec.distance_mm, spec.kind))
        if r is not None:
            for key in ("v_max", "a_max", "t_r", "ideal_ms"):
                row[f"{key}_thesis"] = r[key]
        rows.append(row)
    return rows


@lru_cache(maxsize=1)
def _study() -> tuple[BeamMassCase, ...]:
    fractions = tuple(r["beam_mass_pct"] / 100.0 for r in thesis_tables()["table_5_1"])
    return tuple(beam_mass_study(fractions))


def table_5_1_rows() -> list[dict[str, Any]]:
    """Table 5.1: optimal rigid-body positioning for reduced beam mass (Section 5.1).

    Keys: ``beam_mass_pct``; computed ``total_mass_pct`` (M/M_0), ``a_max``,
    ``v_max``, ``T_s_ms`` (optimal total profile duration), ``T_s_ratio_pct``
    (T_s/T_s,0), ``ideal_ms`` (+-10 um entry time of the optimal profile),
    ``peak_force_N``; the thesis's ``total_mass_pct_thesis``, ``a_max_thesis``,
    ``v_max_thesis``, ``T_s_ms_thesis``, ``T_s_ratio_pct_thesis`` (from the
    printed T_s; the printed T_s/T_s,0 column is not in thesis_tables.yaml); for the
    thesis's rounded (a_max, v_max): ``T_s_ms_at_thesis_params``,
    ``peak_force_at_thesis_params_N`` and ``thesis_params_feasible``
    (|F| <= 890 N).
    """
    ref = thesis_tables()["table_5_1"]
    cases = _study()
    p = SECTION_5_1
    T_s0 = cases[0].optimum.T_s if cases[0].beam_mass_fraction == 1.0 else None
    T_s0_thesis = next((r["T_s_ms"] for r in ref if r["beam_mass_pct"] == 100), None)
    rows = []
    for case, r in zip(cases, ref):
        o = case.optimum
        th = jerk_limited_profile(p["distance"], v_max=r["v_max"], a_max=r["a_max"], t_r=p["t_r"])
        F_th = peak_force(th, M=case.M, F_v=p["F_v"], F_c=p["F_c"]).F_peak
        row: dict[str, Any] = {
            "beam_mass_pct": r["beam_mass_pct"],
            "M_kg": case.M,
            "total_mass_pct": case.mass_ratio * 100.0,
            "a_max": o.a_max,
            "v_max": o.v_max,
            "T_s_ms": o.T_s * 1e3,
            "T_s_ratio_pct": (o.T_s / T_s0 * 100.0) if T_s0 else None,
            "ideal_ms": o.ideal_time * 1e3,
            "peak_force_N": o.peak_force,
            "T_s_ms_at_thesis_params": th.duration * 1e3,
            "peak_force_at_thesis_params_N": F_th,
            "thesis_params_feasible": bool(F_th <= p["F_max"]),
            "total_mass_pct_thesis": r["total_mass_pct"],
            "a_max_thesis": r["a_max"],
            "v_max_thesis": r["v_max"],
            "T_s_ms_thesis": r["T_s_ms"],
            "T_s_ratio_pct_thesis": (r["T_s_ms"] / T_s0_thesis * 100.0) if T_s0_thesis else None,
        }
        rows.append(row)
    return rows


def _beam_rows(sigma_y: float) -> list[dict[str, Any]]:
    """All computed beam-family values (Tables 5.2 and A.1)."""
    ref = {r["beam_mass_pct"]: r for r in thesis_tables()["table_5_2_and_a_1"]}
    a_opt = {round(c.beam_mass_fraction * 100): c.optimum.a_max for c in _study()}
    I_z0 = PROTOTYPE.beam.I_z
    rows = []
    for spec in THESIS_BEAMS:
        sec, _, capped = thesis_beam(spec.beam_mass_pct)
        st = beam_stresses(sec, a_max=spec.a_max, sigma_y=sigma_y)
        row: dict[str, Any] = {
            "beam_mass_pct": spec.beam_mass_pct,
            "I_z_pct": sec.I_z / I_z0 * 100.0,
            "b_cm": sec.b * 100.0,
            "b_i_cm": sec.b_i * 100.0,
            "ratio": sec.ratio,
            "ratio_ok": bool(sec.ratio < RATIO_LIMIT),
            "capped": capped,
            "a_max": spec.a_max,
            "sigma_max": st.sigma_max / 1e6,
            "sigma_ok": st.sigma_ok,
            "tau_max_1": st.tau_max_1 / 1e6,
            "tau_max_2": st.tau_max_2 / 1e6,
            "tau_ok": bool(st.tau_1_ok and st.tau_2_ok),
        }
        a_o = a_opt.get(round(spec.beam_mass_pct))
        if a_o is not None:
            row["a_max_opt"] = a_o
            row["sigma_max_at_a_opt"] = beam_stresses(sec, a_max=a_o, sigma_y=sigma_y).sigma_max / 1e6
        r = ref.get(spec.beam_mass_pct)
        if r is not None:
            for key in ("I_z_pct", "b_cm", "b_i_cm", "a_max", "sigma_max", "tau_max_1", "tau_max_2"):
                row[f"{key}_thesis"] = r[key]
        rows.append(row)
    return rows


_A1_ONLY = ("tau_max_1", "tau_max_2", "tau_ok", "tau_max_1_thesis", "tau_max_2_thesis")


def table_5_2_rows(*, sigma_y: float = SIGMA_Y_DEFAULT) -> list[dict[str, Any]]:
    """Table 5.2: hollow square beam family and maximum bending stress (5.3)-(5.8).

    Inputs per row are the thesis's (M_B %, I_z %, a_max) of
    :data:`gantry.beam_design.section.THESIS_BEAMS`. Keys: ``beam_mass_pct``;
    computed ``I_z_pct``, ``b_cm``, ``b_i_cm``, ``ratio`` (b_i/b), ``sigma_max``
    [MPa] at the table's ``a_max``, ``sigma_ok`` (< sigma_y), ``capped`` (printed
    I_z violated (5.5), see docs/motion.md); ``a_max_opt`` (our Table 5.1
    optimum) and ``sigma_max_at_a_opt``; ``_thesis`` values for ``I_z_pct``,
    ``b_cm``, ``b_i_cm``, ``a_max``, ``sigma_max``.
    """
    return [{k: v for k, v in r.items() if k not in _A1_ONLY} for r in _beam_rows(sigma_y)]


def table_a_1_rows(*, sigma_y: float = SIGMA_Y_DEFAULT) -> list[dict[str, Any]]:
    """Table A.1: Table 5.2 extended by the shear stresses (A.4) and (A.7) [MPa].

    Same rows as :func:`table_5_2_rows` plus ``tau_max_1``, ``tau_max_2``,
    ``tau_ok`` (both < sigma_y/2) and their ``_thesis`` values.
    """
    return _beam_rows(sigma_y)
