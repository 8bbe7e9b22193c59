"""Benchmark: whole-process run times of the CLI (issue 15 targets, 2 cores).

* ``gantry run experiments/thesis.yaml --jobs 2`` cold (fresh results directory, fresh numba cache:
  what a new checkout pays): target < 180 s; then again with the designs cached: target < 15 s;
* ``gantry run`` (the default experiment, designs cached): target < 5 s;
* ``gantry --help``: target < 0.3 s;
* experiment validation (``load_experiment`` of thesis.yaml) without importing python-control.

Each command runs as its own process (``python -m cli.main``); the stage wall times of each run come
from its ``run.json``. The machine is shared: run it when the load is low, and compare the cold run
with the sum of the design times it prints (the GS designs dominate it).

Usage: python benchmarks/bench_thesis_run.py [--jobs 2] [--repeat 5] [--skip-cold]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGETS = {"cold": 180.0, "cached": 15.0, "default": 5.0, "help": 0.3}


def _gantry(args: list[str], env: dict[str, str]) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "cli.main", *args], cwd=ROOT, check=True, stdout=subprocess.DEVNULL,
                   env=env)
    return time.perf_counter() - t0


def _stages(results: Path, name: str) -> str:
    rec = json.loads((results / name / "run.json").read_text())
    return ", ".join(f"{k} {v:.1f} s" for k, v in rec.get("wall_times_s", {}).items())


def _verdict(kind: str, value: float) -> str:
    return f"(target < {TARGETS[kind]:g} s) {'OK' if value < TARGETS[kind] else 'MISSED'}"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=5, help="runs of the short commands (median)")
    ap.add_argument("--skip-cold", action="store_true", help="only the short commands")
    args = ap.parse_args()
    env = dict(os.environ, MPLBACKEND="Agg")
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        if not args.skip_cold:
            cold_env = dict(env, NUMBA_CACHE_DIR=str(tmp / "numba-cache"))
            thesis = ["run", "experiments/thesis.yaml", "--results", str(tmp / "thesis"), "--jobs", str(args.jobs)]
            cold = _gantry(thesis, cold_env)
            print(f"gantry run thesis.yaml --jobs {args.jobs}, cold:   {cold:7.1f} s {_verdict('cold', cold)}")
            print(f"    stages: {_stages(tmp / 'thesis', 'thesis')}")
            idx = json.loads((tmp / "thesis" / "thesis" / "designs" / "index.json").read_text())
            print("    designs: " + ", ".join(f"{d['id']} {d['wall_time_s']:.0f} s" for d in idx))
            cached = _gantry(thesis, cold_env)
            print(f"gantry run thesis.yaml --jobs {args.jobs}, cached: {cached:7.1f} s {_verdict('cached', cached)}")
            print(f"    stages: {_stages(tmp / 'thesis', 'thesis')}")
        default = ["run", "--results", str(tmp / "default")]
        _gantry(default, env)   # designs the two LTI controllers once
        runs = [_gantry(default, env) for _ in range(args.repeat)]
        med = statistics.median(runs)
        print(f"gantry run (default, cached): median {med:5.2f} s of {args.repeat} {_verdict('default', med)}")
        print(f"    stages: {_stages(tmp / 'default', 'default')}")
        helps = [_gantry(["--help"], env) for _ in range(args.repeat)]
        med = statistics.median(helps)
        print(f"gantry --help: median {med:5.3f} s of {args.repeat} {_verdict('help', med)}")
    probe = ("import sys, time; t = time.perf_counter(); from gantry.io.experiment_loader import load_experiment; "
             "load_experiment('experiments/thesis.yaml'); "
             "print(f'{time.perf_counter() - t:.2f}', 'control' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, check=True, capture_output=True, text=True)
    secs, imported = out.stdout.split()
    print(f"experiment validation of thesis.yaml: {secs} s in a fresh process; python-control imported: {imported}")


if __name__ == "__main__":
    main()
