"""``gantry check``: regression of settling times and gammas against a committed baseline.

The baseline (``results/baseline/<experiment name>.json`` unless the
experiment or ``--baseline`` names another file) holds::

    {"designs": {"LTI": {"gamma": 1.7}, ...},
     "scenarios": {"LTI-500mm-smooth-moving": {"joint_ms": 380.1, "tip_ms": 380.3, ...}, ...},
     "provenance": {...}}

A settling time that moves by more than ``check.settling_tol_ms`` (default
1 ms), a gamma that moves by more than ``check.gamma_rtol`` (default 1 %), a
value that settled before and not now (or the reverse), or a baseline entry
that is missing now, fails the check.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from gantry.errors import ConfigError
from gantry.io.experiment import load_experiment
from gantry.io.results import write_json
from gantry.provenance import provenance
from gantry.runner.options import RunOptions

SETTLING_KEYS = ("joint_ms", "tip_ms", "head_y_ms", "head_x_ms")


def current_values(designs: list[dict[str, Any]], scenarios: list[dict[str, Any]]) -> dict[str, Any]:
    """The regression-relevant numbers of a run."""
    out: dict[str, Any] = {"designs": {}, "scenarios": {}}
    for d in designs:
        out["designs"][d["id"]] = {"gamma": d.get("gamma")}
    for s in scenarios:
        vals = {}
        for part in ("joint", "tip", "head_y", "head_x"):
            st = s.get("settling", {}).get(part)
            if st is not None:
                vals[f"{part}_ms"] = st["time_ms"] if st["settled"] else None
        out["scenarios"][s["id"]] = vals
    return out


def compare(baseline: dict[str, Any], now: dict[str, Any], *, settling_tol_ms: float,
            gamma_rtol: float) -> tuple[list[str], int]:
    """Return (failure messages, number of values compared)."""
    failures: list[str] = []
    n = 0
    for did, ref in baseline.get("designs", {}).items():
        cur = now["designs"].get(did)
        if cur is None:
            failures.append(f"design {did}: in the baseline but not computed now")
            continue
        g0, g1 = ref.get("gamma"), cur.get("gamma")
        n += 1
        if g0 is None or g1 is None or abs(g1 - g0) > gamma_rtol * abs(g0):
            failures.append(f"design {did}: gamma {g1} vs baseline {g0} (tolerance {gamma_rtol:.1%})")
    for sid, ref in baseline.get("scenarios", {}).items():
        cur = now["scenarios"].get(sid)
        if cur is None:
            failures.append(f"scenario {sid}: in the baseline but not simulated now")
            continue
        for key in SETTLING_KEYS:
            if key not in ref:
                continue
            n += 1
            v0, v1 = ref[key], cur.get(key)
            if (v0 is None) != (v1 is None):
                failures.append(f"scenario {sid}: {key} {'not settled' if v1 is None else v1} vs baseline "
                                f"{'not settled' if v0 is None else v0}")
            elif v0 is not None and abs(v1 - v0) > settling_tol_ms:
                failures.append(f"scenario {sid}: {key} {v1:.2f} ms vs baseline {v0:.2f} ms "
                                f"(tolerance {settling_tol_ms} ms)")
    return failures, n


def run_check(path: Path, opts: RunOptions, *, baseline: str | Path | None = None,
              update: bool = False) -> dict[str, Any]:
    """Rerun the experiment's designs and scenarios and compare with the baseline."""
    from gantry.runner.designs import run_designs
    from gantry.runner.scenarios import run_scenarios

    exp = load_experiment(path)
    base_path = Path(baseline or exp.check.baseline or (Path(opts.results_root) / "baseline" / f"{exp.name}.json"))
    designs = run_designs(exp, opts)
    scenarios = run_scenarios(exp, opts) if exp.scenarios else []
    now = current_values(designs, scenarios)
    if update:
        write_json(base_path, {**now, "provenance": provenance(experiment=str(path))})
        return {"passed": True, "updated": str(base_path), "n_compared": 0, "failures": [],
                "designs": designs, "scenarios": scenarios}
    if not base_path.exists():
        raise ConfigError(f"{path}: baseline file {base_path} does not exist (create it with `gantry check --update`).")
    ref = json.loads(base_path.read_text())
    failures, n = compare(ref, now, settling_tol_ms=exp.check.settling_tol_ms, gamma_rtol=exp.check.gamma_rtol)
    return {"passed": not failures, "failures": failures, "n_compared": n, "baseline": str(base_path),
            "designs": designs, "scenarios": scenarios}
