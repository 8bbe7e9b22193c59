"""Table 5.3 (the beam design study, Section 5.3 / Figure 5.2) from the experiment's beam-study sweeps.

Each sweep with ``scenario_tables: ["5.3"]`` (the beam study with the thesis's weights, ``beam_mass``; in
``thesis.yaml`` also the one with each beam's tuned weights) gives one block of rows, one per beam, with its
design's best beam. With an ensemble, every beam's members give the distribution of the worst of joint, tip
and head y, and the beam with the shortest median (:func:`_beam_distribution`).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from gantry.analysis.distribution import summarize, worst_of
from gantry.io.experiment_studies import SweepSpec
from gantry.reference import thesis_tables
from gantry.reports.columns import SETTLING_COLUMNS, WEIGHT_PREFIX, failure_reason
from gantry.reports.writer import TableSpec
from gantry.runner.sweeps import MEMBER_SIGNALS


def beam_study_sweeps(ctx: dict) -> list[Path]:
    """The result files of the experiment's sweeps that feed Table 5.3 (``scenario_tables: ["5.3"]``): the beam
    study with the thesis's weights (``beam_mass``) and, in ``thesis.yaml``, the one with each beam's tuned
    weights."""
    exp = ctx.get("experiment")
    names = [sw.name for sw in exp.sweeps if "5.3" in (sw.scenario_tables or [])] if exp is not None else []
    return [p for p in (ctx["out_dir"] / "sweeps" / f"{n}.json" for n in names or ["beam_mass"]) if p.exists()]


def _beam_rows(path: Path) -> list[dict[str, Any]]:
    """Table 5.3's rows of one beam-study sweep (its design, each beam's mass, I_z, weights and times)."""
    data = json.loads(path.read_text())
    sweep = SweepSpec.model_validate(data["sweep"])
    design = (sweep.designs or ["GS2"])[0]
    rows: list[dict[str, Any]] = []
    for r in data["rows"]:
        vals = dict(sweep.assignments(r["value"]))
        # the beam's mass and I_z among the sweep's parameters (the tuned sweep also sets the weights)
        row: dict[str, Any] = {"controller": design, "beam_mass_pct": vals.get("model.beam.beam_mass_pct"),
                               "I_z_pct": vals.get("model.beam.I_z_pct")}
        row.update({f"{WEIGHT_PREFIX}{k.rsplit('.', 1)[-1]}": v for k, v in vals.items() if ".weights." in k})
        for k, v in r.items():
            if k.endswith(".gamma"):
                row["gamma"] = v
            for part in MEMBER_SIGNALS:
                if k.endswith(f".{part}_ms"):
                    row[f"{part}_ms"] = v
        row["worst_ms"] = worst_of(row.get(f"{part}_ms") for part in MEMBER_SIGNALS)
        members = next((v for k, v in r.items() if k.endswith(".members")), None)
        if members:
            row.update(_beam_distribution(members))
        if r.get("error"):
            row["design_error"] = failure_reason(r["error"])
        rows.append(row)
    _mark_best(rows, "worst_ms", "best")
    if any("worst_median_ms" in r for r in rows):
        # the robust verdict: the beam whose members' median worst time is the shortest
        _mark_best(rows, "worst_median_ms", "best_median")
    return rows


def _mark_best(rows: list[dict[str, Any]], key: str, flag: str) -> None:
    """``row[flag]``: the row is the beam with the shortest ``key`` (none if no beam has a value)."""
    ranked = [r for r in rows if r.get(key) is not None]
    best = min(ranked, key=lambda r: r[key])["beam_mass_pct"] if ranked else None
    for r in rows:
        r[flag] = r["beam_mass_pct"] == best


def _beam_distribution(members: list[dict[str, Any]]) -> dict[str, Any]:
    """Table 5.3's ensemble columns of one beam: per signal and for the worst of the three, median [p10-p90]
    and settled share (:func:`gantry.analysis.distribution.summarize`; no thesis value: Figure 5.2 is lost),
    and every member's times."""
    out: dict[str, Any] = {}
    series = {part: [m.get(part) for m in members] for part in MEMBER_SIGNALS}
    series["worst"] = [worst_of(m.get(part) for part in MEMBER_SIGNALS) for m in members]
    for part, times in series.items():
        d = summarize(times)
        out[f"{part}_ensemble"] = d.text()
        out[f"{part}_members_ms"] = times
        if part == "worst":
            out.update({"worst_median_ms": d.median_ms, "worst_settled_pct": 100.0 * d.settled_fraction})
    return out


BEAM_ENSEMBLE_NOTE = (" worst_ensemble: the worst of joint, tip and head y of each member of the ensemble "
                      "(docs/uncertainty.md), median [p10-p90] in ms and the share of members in which all three "
                      "settled; best_median: the beam with the shortest median (the verdict that one stick of the "
                      "joint does not decide). tables.json keeps every member's times per signal.")


def _t53(params, ctx) -> TableSpec:
    """Figure 5.2 study: settling time against beam mass, one block of rows per beam-study sweep (design)."""
    rows = [r for path in beam_study_sweeps(ctx) for r in _beam_rows(path)]
    ref = thesis_tables()["beam_design_study"]["best_beam_mass_pct"]
    verdicts = []
    for design in dict.fromkeys(r["controller"] for r in rows):
        mine = [r for r in rows if r["controller"] == design]
        best = next((r["beam_mass_pct"] for r in mine if r["best"]), None)
        txt = (f"{best} % of M_B,0" if best is not None else
               "none: no beam's closed loop settled within the horizon (see the notes of Table 4.1)")
        failed = [r["beam_mass_pct"] for r in mine if r.get("design_error")]
        if failed:
            txt += (f"; the design failed for the beams of {failed} % mass with these weights (column "
                    "design_error: the search's reason)")
        verdicts.append(f"{design}: {txt}")
    best_txt = "; ".join(verdicts) or "none: no beam study was run"
    notes = (f"Best beam mass (shortest worst-of-joint/tip/head settling time) per design: {best_txt} "
             f"(thesis, Figure 5.2: about {ref} %). One GS2 design per beam (Section 5.3), 0.5 m move on the "
             "beam's own time-optimal profile (Table 5.1), head 0.2 -> 0.6 m with v_max 3 m/s, a_max 30 m/s^2, "
             "t_r 0.01 s. A design with weights columns was tuned per beam by the thesis's method (`gantry tune "
             "experiments/tune_beams.yaml`, its weights in experiments/beam_tuned.yaml); the thesis's own tuned "
             "weights per beam are not printed. Tip and head y: settling with the steady offset from the joint "
             "(the beam's static bend under friction at the tip) removed, as the thesis's tip times "
             "(Section 4.1.3).")
    return TableSpec("5.3", "Beam design study: settling times [ms] vs beam mass (Figure 5.2)", rows,
                     ["controller", "beam_mass_pct", "I_z_pct"]
                     + sorted({k for r in rows for k in r if k.startswith(WEIGHT_PREFIX)})
                     + ["gamma", "joint_ms", "tip_ms", "head_y_ms", "worst_ms", "best"]
                     + (["worst_ensemble", "best_median"] if any("worst_ensemble" in r for r in rows) else [])
                     + (["design_error"] if any("design_error" in r for r in rows) else []),
                     notes=notes + (BEAM_ENSEMBLE_NOTE if any("worst_ensemble" in r for r in rows) else ""),
                     unsettled=SETTLING_COLUMNS)
