"""Collect the report tables of an experiment and write them.

Foundation tables (2.2, eig, 3.1, 5.1, 5.2, A.1) are computed here from the
library; the settling-time tables (4.1-4.4, 5.3) and the gamma table are
built from what ``gantry design`` and ``gantry simulate`` stored under the
experiment's result directory.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Callable

from gantry.runner.beam_table import _t53
from gantry.reference import thesis_tables
from gantry.reports.columns import SETTLING_COLUMNS, WEIGHT_PREFIX, failure_reason
from gantry.reports.writer import TableSpec

# --------------------------------------------------------------------------- foundation


def _t22(params, ctx) -> TableSpec:
    from gantry.reports.model_tables import table_2_2_rows

    rows = table_2_2_rows(params, N=5)
    cols = ["mode"] + [c for k in ("omega", "alpha", "c1", "c2", "c3", "c4", "zeta") for c in (k, f"{k}_thesis")]
    return TableSpec("2.2", "Beam modes of the prototype (2.7)-(2.9)", rows, cols,
                     notes="Computed by `gantry.model.modes.beam_modes` (frequency equation after (2.7), "
                           "normalization (2.9)); `_thesis` columns are the printed Table 2.2.")


def _teig(params, ctx) -> TableSpec:
    from gantry.reports.model_tables import eigenvalue_rows

    rows = eigenvalue_rows(params, N=5)
    cols = ["x_H"] + [f"{k}_{i}" for i in range(1, 6) for k in ("omega",)] + ["zeta_1"]
    return TableSpec("eig", "Bending frequencies [rad/s] of the 12th-order beam model (2.22) vs head position",
                     rows, cols,
                     notes="Undamped natural frequencies of the flexible modes of (2.22) with N = 5. The first "
                           "bending frequency falls as the head moves toward the tip. The complex eigenvalues "
                           "are in the CSV (`eigenvalues` column). Table 2.2's 579.41 rad/s is the beam without head.")


def _t31(params, ctx) -> TableSpec:
    from gantry.reports.foundation import table_3_1_rows

    rows = table_3_1_rows()
    return TableSpec("3.1", "Reference motion profiles and ideal positioning times", rows,
                     ["distance_mm", "type", "v_max", "a_max", "t_r", "ideal_ms", "ideal_ms_thesis", "peak_force_N",
                      "M_max_890_kg"],
                     notes="Ideal positioning time = the time at which the ideal reference enters the +-10 um "
                           "corridor around the target for good (docs/motion.md); all 12 rows agree with the "
                           "thesis within 0.4 ms. `peak_force_N` is the rigid-body force (3.15) with M = 23.7 kg, "
                           "F_v = 100, F_c = 50: several profiles need more than the ~900 N the drive delivers "
                           "(the thesis's \"just shy of saturation\" fits only the 500 mm bang-bang row), so "
                           "simulated moves on those profiles run into the force limit. `M_max_890_kg`: the "
                           "largest moving mass for which the profile needs at most 890 N (the limit of Section "
                           "5.1, whose Table 5.1 uses M = 23.7 kg): the twelve profiles fit 890 N only for "
                           "M <= 20.0 kg (250 mm bang-bang; 500 mm smooth 20.7 kg), so they were designed for a "
                           "lighter moving mass than Table 2.1's (docs/motion.md, 'Drive limit').")


def _t51(params, ctx) -> TableSpec:
    from gantry.reports.foundation import table_5_1_rows

    rows = table_5_1_rows()
    return TableSpec("5.1", "Ideal positioning times for reduced beam mass (0.5 m, t_r = 0.01 s, |F| <= 890 N)", rows,
                     ["beam_mass_pct", "total_mass_pct", "total_mass_pct_thesis", "a_max", "a_max_thesis",
                      "v_max", "v_max_thesis", "T_s_ms", "T_s_ms_thesis", "T_s_ms_at_thesis_params"],
                     notes="`a_max`, `v_max`, `T_s_ms`: our optimum; `T_s_ms_at_thesis_params`: the profile duration "
                           "for the thesis's rounded (a_max, v_max).")


def _t52(params, ctx) -> TableSpec:
    from gantry.reports.foundation import table_5_2_rows

    rows = table_5_2_rows()
    return TableSpec("5.2", "Modified beam designs (hollow square section)", rows,
                     ["beam_mass_pct", "I_z_pct", "b_cm", "b_cm_thesis", "b_i_cm", "b_i_cm_thesis",
                      "a_max", "sigma_max", "sigma_max_thesis"])


def _ta1(params, ctx) -> TableSpec:
    from gantry.reports.foundation import table_a_1_rows

    rows = table_a_1_rows()
    return TableSpec("A.1", "Modified beam designs, extended (shear stresses)", rows,
                     ["beam_mass_pct", "b_cm", "b_i_cm", "sigma_max", "sigma_max_thesis", "tau_max_1",
                      "tau_max_1_thesis", "tau_max_2", "tau_max_2_thesis"])


# --------------------------------------------------------------------------- designs & scenarios

THESIS_HEAD_KEYS = ("0.2", "0.4", "0.6", "moving")


def load_index(out_dir: Path, name: str) -> list[dict[str, Any]]:
    """The rows of an index the runner wrote (``designs/index.json``, ``scenarios/index.json``); [] if none."""
    p = out_dir / name
    if not p.exists():
        return []
    return json.loads(p.read_text())


#: The gamma table's columns, explained (the note lists those some row has a value for).
GAMMA_NOTES = {
    "gamma": "the bound certified by our LMI solution",
    "gamma (GS)": "the smallest gamma of the search whose solution passed the dense-grid check of (4.15) and whose "
                  "interpolated 10 kHz controller is stable",
    "gamma_bracket_low": "the largest gamma not achieved (GS)",
    "frozen_lower_bound": "the largest frozen-parameter Riccati optimum over the design grid, which no LPV "
                          "controller can beat (GS)",
    "gamma_opt": "the min-gamma solve's value, which stops above the optimum in these singular problems",
    "verified_norm": "the independently computed closed-loop H-inf norm (LTI; Hamiltonian bisection)",
    "frozen_norm_max": "largest Hamiltonian-bisection H-inf norm of the frozen loops K(x_H, 0) (GS; must be <= gamma)",
    "dense_max_eig": "largest eigenvalue of (4.15) over x_H = 0.2:0.001:0.6 x the rate bounds (GS; must be < 0)",
    "sampled_max_spectral_radius": "worst 10 kHz ZOH loop (GS; must be < 1)",
    "max_pole_modulus": "fastest frozen closed-loop pole [rad/s] (GS; pole region |s| < 3e3 rad/s by default, "
                        "imposed at the design points)",
    "variable_bound": "the bound on the LMI variables' norm (LTI; docs/lti_design.md)",
    "solver_status": "the conic solver's status of the final solve",
}


def _gamma_notes(rows: list[dict[str, Any]]) -> str:
    """The explanations of :data:`GAMMA_NOTES` for the columns some row has a value in (``gamma (GS)`` where a
    row is a GS design)."""
    def shown(key: str) -> bool:
        if key == "gamma (GS)":
            return any(str(r.get("type", "")).startswith("GS") and r.get("gamma") is not None for r in rows)
        return any(r.get(key) is not None for r in rows)

    return "; ".join(f"{k}: {text}" for k, text in GAMMA_NOTES.items() if shown(k)) + "."


def _tgamma(params, ctx) -> TableSpec:
    designs = load_index(ctx["out_dir"], "designs/index.json")
    ref = thesis_tables()["designs"]
    keys = ("verified_norm", "gamma_bracket_low", "gamma_opt", "frozen_lower_bound", "dense_max_eig",
            "frozen_norm_max", "sampled_max_spectral_radius", "max_pole_modulus", "variable_bound", "solver_status")
    rows = []
    for d in designs:
        r = {"controller": d["id"], "type": d["type"], "gamma": d.get("gamma"),
             "gamma_thesis": ref.get(d["type"], {}).get("gamma")}
        r.update({k: d.get(k) for k in keys})
        if d.get("error"):
            r["design_error"] = failure_reason(d["error"])
        rows.append(r)
    return TableSpec("gamma", "L2-gain bounds of the designs", rows,
                     ["controller", "type", "gamma", "gamma_thesis", "gamma_bracket_low", "frozen_lower_bound",
                      "gamma_opt", "verified_norm", "frozen_norm_max", "dense_max_eig",
                      "sampled_max_spectral_radius", "max_pole_modulus", "variable_bound", "solver_status"]
                     + (["design_error"] if any("design_error" in r for r in rows) else []),
                     notes=_gamma_notes(rows))


def previous_baseline(ctx: dict) -> dict[str, Any] | None:
    """The committed earlier results of this experiment (``<results>/baseline/<name>_previous.json``), if any.

    Written from a run of an earlier gantry version (its ``source`` says which); the settling tables show
    its values beside the current ones so that a report says what changed.
    """
    exp = ctx.get("experiment")
    if exp is None:
        return None
    path = Path(ctx["out_dir"]).parent / "baseline" / f"{exp.name}_previous.json"
    if not path.exists():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return data if isinstance(data, dict) else None


def _previous_note(table_id: str, rows: list[dict[str, Any]], prev: dict[str, Any]) -> str:
    """One line per GS controller: its settling times now against the previous baseline's."""
    lines = []
    for r in rows:
        if not str(r["controller"]).startswith("GS") or "joint_ms_prev" not in r:
            continue
        case = r.get("head", r.get("distance_mm"))

        def fmt(v):
            return "not settled" if v is None else f"{v:.0f}"

        lines.append(f"{r['controller']} {case}: joint {fmt(r['joint_ms_prev'])} -> {fmt(r['joint_ms'])} ms, "
                     f"tip {fmt(r['tip_ms_prev'])} -> {fmt(r['tip_ms'])} ms")
    if not lines:
        return ""
    return ("\n\n**Against the previous baseline** (" + str(prev.get("source", "")) + "; gamma "
            + ", ".join(f"{k} {v:.3g}" for k, v in sorted(prev.get("gamma", {}).items()) if k.startswith("GS"))
            + "), previous -> now: " + "; ".join(lines) + ".")




def _settling_table(table_id: str, title: str, key: str):
    def build(params, ctx) -> TableSpec:
        scen = [s for s in load_index(ctx["out_dir"], "scenarios/index.json") if table_id in s.get("tables", ())]
        prev = previous_baseline(ctx)
        prev_rows = ((prev or {}).get("tables") or {}).get(table_id) or {}
        ref = thesis_tables().get(f"table_{table_id.replace('.', '_')}", {})
        # the thesis's row for a controller is that of its design type (LTI, GS1, ...)
        types = {d["id"]: d["type"] for d in load_index(ctx["out_dir"], "designs/index.json")}
        rows = []
        for s in scen:
            if key == "head":
                case = s["head"]
            else:
                case = f"{float(s['distance_mm']):g}"   # thesis keys "10", "500" (distance_mm may be 500.0)
            thesis_pair = (ref.get(types.get(s["controller"], s["controller"]), {}) or {}).get(case)
            row: dict[str, Any] = {"controller": s["controller"]}
            if key == "head":
                row["head"] = case
            else:
                row["distance_mm"] = s["distance_mm"]
            for part, idx in (("joint", 0), ("tip", 1)):
                st = s["settling"][part]
                val = st["time_ms"] if st["settled"] else None
                row[f"{part}_ms"] = val
                row[f"{part}_ms_thesis"] = thesis_pair[idx] if thesis_pair else None
                row[f"{part}_ms_diff"] = (val - thesis_pair[idx]) if (val is not None and thesis_pair) else None
                if not st["settled"]:
                    row[f"{part}_reason"] = st.get("reason")
            for part in ("tip_raw", "head_y", "head_y_raw", "head_x"):
                st = s["settling"].get(part)
                if st is not None:
                    row[f"{part}_ms"] = st["time_ms"] if st["settled"] else None
            p = prev_rows.get(f"{s['controller']}|{row.get('head', row.get('distance_mm'))}")
            if p is not None:
                row["joint_ms_prev"], row["tip_ms_prev"] = p.get("joint_ms"), p.get("tip_ms")
            if s.get("ensemble"):
                from gantry.runner.ensemble_tables import ensemble_cells

                row.update(ensemble_cells(s["ensemble"], thesis_pair))
            row["tip_offset_um"] = s.get("metrics", {}).get("tip_offset_um")
            row["final_error_um"] = s.get("metrics", {}).get("final_error_um")
            row["peak_error_mm"] = s.get("metrics", {}).get("peak_error_motion_mm")
            row["limit_hit"] = s.get("metrics", {}).get("limit_hit")
            rows.append(row)
        cols = ["controller", key if key == "head" else "distance_mm", "joint_ms", "joint_ms_thesis", "joint_ms_diff",
                "tip_ms", "tip_ms_thesis", "tip_ms_diff", "tip_raw_ms", "tip_offset_um", "final_error_um", "head_y_ms",
                "head_x_ms", "peak_error_mm"]
        notes = ctx.get("notes", {}).get(table_id, "")
        if not any(str(types.get(s["controller"], "")).startswith("GS") for s in scen):
            from gantry.reports.notes import GS_NOTE

            notes = notes.replace(GS_NOTE, "")      # an LTI-only table: the GS paragraph does not apply
        if any("joint_ensemble" in r for r in rows):
            from gantry.runner.ensemble_tables import ENSEMBLE_NOTE

            cols[cols.index("tip_ms_diff") + 1:cols.index("tip_ms_diff") + 1] = ["joint_ensemble", "tip_ensemble"]
            notes += ENSEMBLE_NOTE
        if any("joint_ms_prev" in r for r in rows):
            cols[cols.index("tip_ms_diff") + 1:cols.index("tip_ms_diff") + 1] = ["joint_ms_prev", "tip_ms_prev"]
            notes += _previous_note(table_id, rows, prev)
        return TableSpec(table_id, title, rows, cols, notes=notes, unsettled=SETTLING_COLUMNS)
    return build


def _thead(params, ctx) -> TableSpec:
    """x-axis head settling (+-10 um) of the moving-head 0.5 m scenarios, beside the thesis's 342 ms (Figure 4.6)."""
    ref = thesis_tables()["head_settling_ms_0_4m"]
    rows = []
    for s in load_index(ctx["out_dir"], "scenarios/index.json"):
        hx = s["settling"].get("head_x")
        if s.get("head") != "moving" or hx is None or s.get("distance_mm") != 500:
            continue
        val = hx["time_ms"] if hx["settled"] else None
        rows.append({"scenario": s["id"], "head_x_ms": val, "head_x_ms_thesis": ref,
                     "head_x_ms_diff": None if val is None else val - ref})
    return TableSpec("head", "x-axis head settling time [ms], 0.4 m head move (Figure 4.6)", rows,
                     ["scenario", "head_x_ms", "head_x_ms_thesis", "head_x_ms_diff"], unsettled=("head_x_ms",),
                     notes="The head is moved by gantry's x-axis controller (docs/simulation.md); the thesis used "
                           "an unpublished controller from earlier work, so only the order of magnitude is comparable.")


def _tsweeps(params, ctx) -> TableSpec:
    """Every sweep of the experiment: one row per value and run (design or scenario), from sweeps/<name>.json."""
    rows: list[dict[str, Any]] = []
    for sw in ctx["experiment"].sweeps:
        path = ctx["out_dir"] / "sweeps" / f"{sw.name}.json"
        if not path.exists():
            continue
        for r in json.loads(path.read_text()).get("rows", []):
            value = r.get("value")
            if r.get("error"):
                rows.append({"sweep": sw.name, "value": value, "error": failure_reason(r["error"])})
                continue
            runs: dict[str, dict[str, Any]] = {}
            for key, v in r.items():
                if key != "value" and "." in key:
                    run, quantity = key.rsplit(".", 1)
                    runs.setdefault(run, {})[quantity] = v
            rows += [{"sweep": sw.name, "value": value, "run": run, **q} for run, q in runs.items()]
    cols = ["sweep", "value", "run"] + [c for c in ("gamma", "joint_ms", "tip_ms", "head_y_ms", "error")
                                        if any(c in r for r in rows)]
    return TableSpec("sweeps", "Parameter sweeps: every value and its outputs", rows, cols,
                     notes="One row per sweep value and run (each value is a derived experiment whose designs and "
                           "scenarios are rerun): `gamma` of a design, `joint_ms` / `tip_ms` / `head_y_ms` the "
                           "settling times of a scenario (empty: not settled), `error` a design that failed.")


def _sampling_study(ctx) -> dict[str, Any]:
    from gantry.reports.sampling import load_study

    return load_study(ctx["out_dir"]) or {"rows": [], "designs": [], "study": {}}


def _tsampling(params, ctx) -> TableSpec:
    """The sampling study, one row per run (docs/sampling.md)."""
    from gantry.reports.sampling import thesis_remark

    study = _sampling_study(ctx)
    rows = study["rows"]
    cols = ["controller", "design", "actuator", "delay_samples", "T_ms", "method", "joint_ms", "tip_ms",
            "peak_error_mm", "rho", "rho_worst_x_H", "result"]
    notes = [ctx.get("notes", {}).get("sampling", "")]
    wp = study.get("prewarp_rad_s")
    if wp:
        notes.append(f"Prewarping frequency (tustin_prewarp): {wp:.2f} rad/s, the first bending frequency of the "
                     f"simulation beam with the head at x_H = {study['study'].get('prewarp_x_H')} m.")
    notes.append("**Does the thesis's remark hold here?** (Section 4.2.3: trapezoidal = ZOH at T = 0.1 ms, better "
                 "at lower sampling rates)\n\n" + thesis_remark(rows)["text"])
    for act in sorted({r["actuator"] for r in rows} - {"compensated"}):
        notes.append(f"With the {act} actuator (no digital inner loop):\n\n" + thesis_remark(rows, actuator=act)["text"])
    if any(r["delay_samples"] == 1 for r in rows):
        notes.append("With a one-sample computation delay:\n\n" + thesis_remark(rows, delay=1)["text"])
    return TableSpec("sampling", "Sampling time x discretization x delay: settling [ms], peak error, spectral radius",
                     rows, cols, notes="\n\n".join(n for n in notes if n), unsettled=("joint_ms", "tip_ms"))


def _sampling_view(table_id: str, title: str, rows_of: str, notes: str):
    """A table of the sampling study's runs reduced by ``gantry.reports.sampling.<rows_of>``."""
    def build(params, ctx) -> TableSpec:
        from gantry.reports import sampling

        rows = getattr(sampling, rows_of)(_sampling_study(ctx)["rows"])
        # largest-T rows: an empty <method>_ms means the move did not settle at any T of the study
        unsettled = tuple(dict.fromkeys(k for r in rows for k in r if k.endswith("_ms")))
        return TableSpec(table_id, title, rows, notes=notes, unsettled=unsettled)
    return build


def _tsampling_designs(params, ctx) -> TableSpec:
    rows = _sampling_study(ctx)["designs"]
    return TableSpec("sampling_designs", "Discrete-time synthesis vs discretizing the continuous design: "
                     "closed-loop L2 gain on the discrete design plant", rows,
                     ["design", "T_ms", "gamma_continuous", "gamma_discrete", "norm_discrete_design", "norm_zoh",
                      "norm_tustin", "norm_tustin_prewarp", "rho_discrete_design", "rho_zoh", "rho_tustin",
                      "rho_tustin_prewarp"],
                     notes="Discrete design plant: Figure 4.1 with the actuator and the N = 1 design beam "
                           "ZOH-discretized at T and G_I, W_z1 by Tustin (gantry.designs.lti_discrete). "
                           "`gamma_discrete`: certified bound of the discrete synthesis; `norm_*`: discrete H-inf "
                           "norm w -> z of this plant closed by the implemented final controller: the discrete "
                           "design's, or the continuous design's discretized by ZOH / Tustin / prewarped Tustin "
                           "(empty: the loop is unstable, `rho_*` >= 1). `gamma_continuous`: the continuous "
                           "design's bound on the continuous plant.")


TABLES: dict[str, Callable[[Any, dict], TableSpec]] = {
    "sampling": _tsampling,
    "sampling_summary": _sampling_view(
        "sampling_summary", "Sampling study at a glance: joint / tip settling [ms] per method", "summary_rows",
        "Cells: joint / tip +-10 um settling time [ms] (tip with the steady offset removed, as the thesis's tables), "
        "or why the run did not settle with the spectral radius rho of the loop's linear part (max over the frozen "
        "head positions of the move; rho >= 1: unstable)."),
    "sampling_limit": _sampling_view(
        "sampling_limit", "Largest sampling time [ms] at which the move still settles", "largest_T_rows",
        "`<method>_ms`: the largest T of the study at which the move settles; `<method>_all_ms`: the largest T up "
        "to which it settles at every T of the study (empty: not even at the smallest T)."),
    "sampling_designs": _tsampling_designs,
    "gs_claims": lambda params, ctx: _lazy("gantry.runner.gs_claims", "gs_claims_table")(params, ctx),
    "sweeps": _tsweeps,
    "section_4_3": lambda params, ctx: _lazy("gantry.runner.section_4_3", "section_4_3_table")(params, ctx),
    "gs_vs_lti": lambda params, ctx: _lazy("gantry.runner.section_4_3", "gs_vs_lti_table")(params, ctx),
    "ensemble_sensitivity": lambda params, ctx: _lazy("gantry.runner.ensemble_tables", "sensitivity_table")(
        load_index(ctx["out_dir"], "scenarios/index.json")),
    "tuned_weights": lambda params, ctx: _lazy("gantry.runner.tuning.tables", "tuned_weights_table")(params, ctx),
    "head": _thead,
    "5.3": _t53,
    "2.2": _t22,
    "eig": _teig,
    "3.1": _t31,
    "5.1": _t51,
    "5.2": _t52,
    "A.1": _ta1,
    "gamma": _tgamma,
    "4.1": _settling_table("4.1", "+-10 um settling times [ms], smooth 0.5 m beam motion", "head"),
    "4.2": _settling_table("4.2", "+-10 um settling times [ms], bang-bang 0.5 m beam motion", "head"),
    "4.3": _settling_table("4.3", "+-10 um settling times [ms], smooth motions of varying distance, moving head",
                           "distance_mm"),
    "4.4": _settling_table("4.4", "+-10 um settling times [ms], bang-bang motions of varying distance, moving head",
                           "distance_mm"),
}


def _lazy(module: str, name: str) -> Callable[..., TableSpec]:
    """A table builder of another module (imported when the table is built: those modules import this one)."""
    import importlib

    return getattr(importlib.import_module(module), name)


def build_tables(table_ids, params, ctx) -> list[TableSpec]:
    """Build the requested tables in order."""
    return [TABLES[t](params, ctx) for t in table_ids if t in TABLES]
