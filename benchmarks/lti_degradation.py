"""Issue 27, item 5: does an unmodelled prototype effect reproduce the thesis's LTI degradation?

Reads a run of ``experiments/lti_degradation.yaml`` (the literal LTI design with one optional model term per
sweep, ``simulation.model_terms``) and prints, per term and value, against the thesis's LTI rows:

* the key cell: Table 4.2's bang-bang 0.5 m move with the head moving, tip / joint (thesis 438 / 363 = 1.21);
* the fit: RMS of simulated - thesis over the joint and tip of Tables 4.1/4.2's eight LTI cells (fitted on);
* held out: the same RMS over Tables 4.3/4.4's LTI rows, 10-250 mm, moving head (not used to choose);
* cells not settled (counted, left out of the RMS).

Run:  gantry run experiments/lti_degradation.yaml --jobs 2 && python benchmarks/lti_degradation.py
      python benchmarks/lti_degradation.py --results DIR      (the run's results root; default results/)
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path

from gantry.reference import thesis_tables

FIT = [("4.1", "500mm-smooth", h) for h in ("0.2", "0.4", "0.6", "moving")] + \
      [("4.2", "500mm-bang-bang", h) for h in ("0.2", "0.4", "0.6", "moving")]
HELD_OUT = [("4.3", f"{d}mm-smooth", "moving") for d in (10, 25, 50, 100, 250)] + \
           [("4.4", f"{d}mm-bang-bang", "moving") for d in (10, 25, 50, 100, 250)]


def _thesis(table: str, case: str, head: str) -> tuple[float, float]:
    ref = thesis_tables()[f"table_{table.replace('.', '_')}"]["LTI"]
    key = head if table in ("4.1", "4.2") else case.split("mm")[0]
    return tuple(float(v) for v in ref[key])


def _cells(values: dict, cells: list) -> tuple[float, int]:
    """(RMS of simulated - thesis over the cells' joint and tip, number not settled)."""
    err, missing = [], 0
    for table, case, head in cells:
        thesis = _thesis(table, case, head)
        for part, ref in zip(("joint", "tip"), thesis, strict=True):
            v = values.get(f"LTI-{case}-{head}.{part}_ms")
            if v is None:
                missing += 1
            else:
                err.append(v - ref)
    return (math.sqrt(sum(e * e for e in err) / len(err)) if err else math.nan), missing


def _row(label: str, values: dict) -> str:
    j, t = values.get("LTI-500mm-bang-bang-moving.joint_ms"), values.get("LTI-500mm-bang-bang-moving.tip_ms")
    key = f"{t:.1f} / {j:.1f} = {t / j:.3f}" if j and t else "not settled"
    fit, fm = _cells(values, FIT)
    held, hm = _cells(values, HELD_OUT)
    return f"| {label} | {key} | {fit:.1f} ({fm}) | {held:.1f} ({hm}) |"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", default="results", help="results root of the run (default results/)")
    out = Path(ap.parse_args().results) / "lti_degradation"
    nominal = {}
    for s in json.loads((out / "scenarios" / "index.json").read_text()):
        for part in ("joint", "tip"):
            st = s["settling"].get(part)
            nominal[f"{s['id']}.{part}_ms"] = st["time_ms"] if st and st["settled"] else None
    print("| model term | 4.2 moving-head tip / joint [ms] (thesis 438 / 363 = 1.21) | fit RMS, Tables 4.1/4.2 "
          "[ms] (not settled) | held out RMS, Tables 4.3/4.4 [ms] (not settled) |")
    print("| --- | --- | --- | --- |")
    print(_row("none (the thesis's model)", nominal))
    for sweep in ("current_loop", "belt_stiffness", "clearance"):
        data = json.loads((out / "sweeps" / f"{sweep}.json").read_text())
        path = data["sweep"]["parameter"].rsplit(".", 1)[-1]
        for r in data["rows"]:
            print(_row(f"{path} = {r['value']:g}", r))


if __name__ == "__main__":
    main()
