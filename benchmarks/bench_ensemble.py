"""Benchmark: the ensemble stage against single runs, at the runner's own scenario settings (issue 27).

Experiment: ``experiments/ensemble.yaml`` (LTI, GS2, LTI-tuned, GS2-tuned on the 0.5 m moves of Tables
4.1/4.2, 32 runs of 1.5 s, n_sub = 4, stiction, half/half friction, quantized encoders; 32 members each).
Designs come from the cache under ``results/`` (designed on the first call, about 70 s). Timed in one
process, one after the other:

* the 32 nominal runs, one by one in this process (``simulate`` of each job) -> single-run rate;
* the ensemble stage (members 1..N-1 of every run) through the runner's executor with ``--jobs``
  workers -> ensemble rate, and its ratio to the single-run rate.

Measured 2026-12-25 (2 cores): 14.2 single runs/s (21x real time), 32.4 member runs/s with 2 workers
(ratio 2.28, above the 2 cores: the single runs, timed first in the main process, are slower per run
than the members in the workers; not yet explained), the ensemble stage 30.6 s for N = 32.

Target (issue 27): with cached designs the ensemble stage of N = 32 takes under 120 s on 2 cores.

Run:  python benchmarks/bench_ensemble.py [--jobs 2] [--members 32]
"""

from __future__ import annotations

import argparse
import time
import warnings
from pathlib import Path

from gantry.errors import GantryWarning

ROOT = Path(__file__).resolve().parent.parent
TARGET_S = 120.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--members", type=int, default=32)
    args = ap.parse_args()

    from gantry.io.experiment_loader import load_experiment
    from gantry.runner.designs import run_designs
    from gantry.runner.ensembles import run_ensembles
    from gantry.runner.options import RunOptions
    from gantry.runner.scenarios import build_jobs, compile_kernels
    from gantry.runner.sim_adapter import settling_record
    from gantry.simulation.simulator import simulate

    exp = load_experiment(ROOT / "experiments" / "ensemble.yaml",
                          overrides=(f"simulation.ensemble.members={args.members}",))
    opts = RunOptions(results_root=ROOT / "results", jobs=args.jobs)
    run_designs(exp, opts)
    compile_kernels()
    jobs = build_jobs(exp, opts)
    warnings.simplefilter("ignore", GantryWarning)

    t0 = time.perf_counter()
    rows = []
    for job in jobs:
        res = simulate(job.scenario, params=job.params)
        rows.append({"settling": {k: settling_record(s) for k, s in res.metrics.by_signal().items()}, "metrics": {}})
    single = time.perf_counter() - t0
    horizon = sum(j.scenario.horizon for j in jobs)

    t0 = time.perf_counter()
    run_ensembles(exp, opts, jobs, rows)
    ens = time.perf_counter() - t0
    n_members = len(jobs) * (args.members - 1)

    print(f"scenarios: {len(jobs)} runs, {horizon:.1f} s simulated in all, n_sub = {exp.simulation.n_sub}")
    print(f"single runs (1 process):  {len(jobs) / single:7.2f} runs/s  ({horizon / single:5.1f}x real time)")
    print(f"ensemble ({args.jobs} workers):    {n_members / ens:7.2f} runs/s  ({n_members} member runs in {ens:.1f} s)")
    print(f"ensemble / single rate:   {n_members / ens / (len(jobs) / single):7.2f}  ({args.jobs} workers)")
    print(f"ensemble stage {ens:.1f} s for N = {args.members}: {'within' if ens < TARGET_S else 'OVER'} the "
          f"{TARGET_S:.0f} s target")


if __name__ == "__main__":
    main()
