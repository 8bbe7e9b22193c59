"""Benchmark of one tuning trial (docs/tuning.md): a design with the trial's weights and the objective's runs.

For each study file given (default: experiments/tune_lti.yaml and experiments/tune_gs2.yaml) it runs the
trial of the study's first start point (the thesis's weights) in a fresh results root (no design cache), in
this process, and prints the design time (synthesis + every check), the simulation time of the objective's
runs and their sum, against the target of 30 s per trial on the 2-core reference machine. With
``--study results/<exp>/tune/trials.json`` it also summarizes the recorded trial times of a study that ran.

Run::

    python benchmarks/bench_tune_trial.py
    python benchmarks/bench_tune_trial.py experiments/tune_lti.yaml --study results/tune_gs2/tune/trials.json

Results are also written to ``benchmarks/results/tune_trial.json``.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import tempfile
import time
import warnings
from pathlib import Path

TARGET_TRIAL_S = 30.0
ROOT = Path(__file__).resolve().parents[1]


def one_trial(path: Path) -> dict:
    from gantry.io.experiment_loader import load_experiment
    from gantry.runner.tuning.study import trial_experiment
    from gantry.runner.tuning.trial import TrialJob, run_trial

    exp = load_experiment(path)
    tune = exp.tune
    values = dict(tune.start[0]) if tune.start else {p.path: p.low for p in tune.parameters}
    with tempfile.TemporaryDirectory() as tmp, warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        out = run_trial(TrialJob(number=0, values=values, experiment=trial_experiment(exp, tune, values),
                                 results_root=tmp, objective=tune.objective))
        wall = time.perf_counter() - t0
    return {"study": str(path), "values": values, "state": out["state"], "value": out["value"],
            "gamma": out.get("gamma"), "design_s": out["design_wall_time_s"], "sim_s": out.get("sim_wall_time_s"),
            "runs": len(out["runs"]), "trial_s": wall, "target_s": TARGET_TRIAL_S}


def study_summary(trials_json: Path) -> dict:
    data = json.loads(trials_json.read_text())
    rows = [r for r in data["trials"] if r["state"] in ("complete", "pruned", "failed")]
    fresh = [r for r in rows if not r.get("design_cached")]
    d = [r["design_wall_time_s"] for r in fresh if r.get("design_wall_time_s") is not None]
    s = [r["sim_wall_time_s"] for r in rows if r.get("sim_wall_time_s") is not None]
    return {"study": str(trials_json), "trials": len(rows), "designed": len(d),
            "design_s_median": statistics.median(d) if d else None, "design_s_max": max(d) if d else None,
            "sim_s_median": statistics.median(s) if s else None}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("studies", nargs="*", type=Path,
                    default=[ROOT / "experiments/tune_lti.yaml", ROOT / "experiments/tune_gs2.yaml"])
    ap.add_argument("--study", type=Path, action="append", default=[], help="trials.json of a study that ran")
    args = ap.parse_args(argv)
    out = {"trials": [], "studies": []}
    for path in args.studies:
        r = one_trial(path)
        out["trials"].append(r)
        print(f"{path.name}: trial {r['trial_s']:.1f} s (design {r['design_s']:.1f} s, {r['runs']} runs "
              f"{r['sim_s']:.1f} s) vs target {TARGET_TRIAL_S:.0f} s: ratio {r['trial_s'] / TARGET_TRIAL_S:.2f}; "
              f"{r['state']}, objective {r['value']}, gamma {r['gamma']}")
    for p in args.study:
        s = study_summary(p)
        out["studies"].append(s)
        print(f"{p}: {s['trials']} trials, {s['designed']} designed: design median {s['design_s_median']} s, "
              f"max {s['design_s_max']} s; simulations median {s['sim_s_median']} s")
    res = ROOT / "benchmarks/results"
    res.mkdir(exist_ok=True)
    (res / "tune_trial.json").write_text(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
