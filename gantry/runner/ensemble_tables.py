"""The report's view of ensembles (docs/uncertainty.md): distribution cells of Tables 4.1-4.4 and sensitivities.

* :func:`ensemble_cells`: per cell of a settling table, the members' median [p10-p90], settled share and
  the thesis's percentile (:func:`gantry.analysis.distribution.summarize`), and every member's time.
* :func:`sensitivity_rows` / :func:`sensitivity_table` (table ``ensemble_sensitivity``): per design and
  0.5 m table (4.1 smooth, 4.2 bang-bang), Spearman's rho of each uncertain parameter against the group's
  worst settling time over its head cases (:func:`gantry.analysis.sensitivity.rank_sensitivities`), and the
  first-order variance-based index of each (:func:`gantry.analysis.sensitivity.first_order_indices`).
"""

from __future__ import annotations

from typing import Any

from gantry.analysis.distribution import worst_of
from gantry.reports.writer import TableSpec
from gantry.simulation.ensemble import NUISANCE, UNCERTAIN_PARAMETERS

ENSEMBLE_NOTE = (" Ensemble columns (docs/uncertainty.md): median [p10-p90] of the members' settling times in "
                 "ms, the share of members that settled, and the percentile at which the thesis's measured time "
                 "lies among the members; an unsettled member counts as later than every settled one. "
                 "tables.json keeps every member's times (`<signal>_members_ms`).")


def ensemble_cells(ens: dict[str, Any], thesis_pair: Any) -> dict[str, Any]:
    """The distribution columns of one cell: per signal numbers, a display text and every member's time."""
    from gantry.analysis.distribution import summarize

    out: dict[str, Any] = {}
    for part, idx in (("joint", 0), ("tip", 1), ("head_y", None)):
        times = [r.get(f"{part}_ms") for r in ens.get("runs", [])]
        if not times:
            continue
        thesis = thesis_pair[idx] if (thesis_pair and idx is not None) else None
        d = summarize(times, thesis)
        out.update({f"{part}_median_ms": d.median_ms, f"{part}_p10_ms": d.p10_ms, f"{part}_p90_ms": d.p90_ms,
                    f"{part}_settled_pct": 100.0 * d.settled_fraction, f"{part}_thesis_pctl": d.thesis_percentile,
                    f"{part}_members_ms": times})
        if idx is not None:
            out[f"{part}_ensemble"] = d.text()
    return out



#: The tables whose cells form one sensitivity group per design (the 0.5 m moves).
SENSITIVITY_TABLES = ("4.1", "4.2")


def _worst(run: dict[str, Any]) -> float | None:
    """The worse of joint and tip of one member (None: one of them did not settle)."""
    return worst_of((run.get("joint_ms"), run.get("tip_ms")))


def sensitivity_rows(scenarios: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per design and table of :data:`SENSITIVITY_TABLES`: rho of every sampled parameter, strongest first.

    The group's value of member m is the worst over the group's cells (head cases) of the worse of joint and
    tip; a member that does not settle in one of them ranks last.
    """
    from gantry.analysis.sensitivity import first_order_indices, rank_sensitivities

    rows: list[dict[str, Any]] = []
    groups: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for s in scenarios:
        for t in s.get("tables", ()):
            if t in SENSITIVITY_TABLES and (s.get("ensemble") or {}).get("runs"):
                groups.setdefault((s["controller"], t), []).append(s)
    for (ctrl, table), cells in groups.items():
        n = min(len(c["ensemble"]["runs"]) for c in cells)
        if n < 4:
            continue
        worst = []
        for m in range(n):
            worst.append(worst_of(_worst(c["ensemble"]["runs"][m]) for c in cells))
        runs = cells[0]["ensemble"]["runs"][:n]
        names = [k for k in (*UNCERTAIN_PARAMETERS, *NUISANCE) if all(k in r for r in runs) and
                 len({r[k] for r in runs}) > 1]
        samples = {k: [r[k] for r in runs] for k in names}
        first = {f.parameter: f for f in first_order_indices(samples, worst)} if n >= 8 else {}
        for rank, sens in enumerate(rank_sensitivities(samples, worst), start=1):
            f = first.get(sens.parameter)
            rows.append({"controller": ctrl, "table": table, "cells": len(cells), "members": n, "rank": rank,
                         "parameter": sens.parameter, "rho": sens.rho, "rho_low": sens.low, "rho_high": sens.high,
                         "resolved": sens.resolved,
                         "S1": None if f is None else f.rho, "S1_low": None if f is None else f.low,
                         "S1_high": None if f is None else f.high,
                         "S1_resolved": None if f is None else f.resolved})
    return rows


def sensitivity_table(scenarios: list[dict[str, Any]]) -> TableSpec:
    """Table ``ensemble_sensitivity`` of the rows of ``scenarios/index.json``: what moves the 0.5 m settling times."""
    rows = sensitivity_rows(scenarios)
    return TableSpec("ensemble_sensitivity", "What moves the 0.5 m settling times: Spearman's rho over the ensemble",
                     rows, ["controller", "table", "rank", "parameter", "rho", "rho_low", "rho_high", "resolved",
                            "S1", "S1_low", "S1_high", "S1_resolved"],
                     notes="Per design and table (4.1 smooth, 4.2 bang-bang 0.5 m), the group's value of a member "
                           "is its worst settling time (worse of joint and tip) over the head cases; rho is "
                           "Spearman's rank correlation of each uncertain parameter with it (+1: slower with a "
                           "larger value), with a 90 % percentile-bootstrap interval over the members; "
                           "'resolved': the interval excludes 0. Parameters are factors of the nominal value "
                           "(friction_joint_fraction: the share at the joint; encoder_phase, start_phase: the "
                           "numerical nuisance). S1: the first-order variance-based index of the parameter on the "
                           "members' ranks (given-data estimator, bias-corrected: 0 = no effect; it also sees a "
                           "non-monotone effect), with a 90 % subsampling interval; 'S1_resolved': the interval "
                           "excludes 0 (gantry/analysis/sensitivity.py: why no Saltelli design).")
