"""Run one scenario job: simulate, write the MCAP log, traces and a JSON summary."""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import numpy as np

from gantry.io.results import write_json, write_npz

#: Traces kept (decimated) for report figures, besides the full MCAP log.
FIGURE_TRACES = ("r", "y_J", "y_T", "y_H", "e_J", "e_T", "e_H", "u_K", "F_ty", "theta", "theta_rate", "e_x")


def settling_record(s) -> dict[str, Any] | None:
    """A run summary's record of one :class:`~gantry.analysis.settling.SettlingResult` (None stays None)."""
    if s is None:
        return None
    return {"settled": bool(s.settled), "time_ms": s.time_ms, "reason": s.reason}


def simulate_job(job) -> dict[str, Any]:
    """Simulate ``job`` (a :class:`gantry.runner.scenarios.ScenarioJob`); return its summary row."""
    from gantry.io.mcap_log import write_mcap
    from gantry.simulation.simulator import simulate

    t0 = time.perf_counter()
    res = simulate(job.scenario, params=job.params)
    wall = time.perf_counter() - t0
    out = Path(job.out_dir)
    m = res.metrics
    row: dict[str, Any] = {
        "id": job.id, "controller": job.controller_id, "tables": list(job.tables), "distance_mm": job.distance_mm,
        "type": job.profile_type, "head": job.head,
        # "tip": the thesis's method (its tables come from plots with the ~20 um steady tip-joint offset
        # removed, Section 4.1.3); "tip_raw": without that correction. "head_y" (Figure 5.2) likewise.
        "settling": {k: settling_record(s) for k, s in m.by_signal().items()},
        "metrics": m.as_dict(), "warnings": list(res.warnings), "sim_wall_time_s": round(wall, 3),
        "info": {k: v for k, v in res.info.items() if isinstance(v, (int, float, str, bool))},
    }
    if job.mcap:
        path = write_mcap(res, out / f"{job.id}.mcap", metadata=job.metadata,
                          start_time_ns=getattr(job, "log_time_origin_ns", None))
        row["mcap"] = str(path.name)
    dec = max(1, int(getattr(job.scenario, "log_decimation", 10)))
    traces = {k: np.asarray(res.signals[k])[::dec] for k in FIGURE_TRACES if k in res.signals}
    write_npz(out / f"{job.id}.traces.npz", t=np.asarray(res.t)[::dec], **traces)
    write_json(out / f"{job.id}.json", row)
    return row
