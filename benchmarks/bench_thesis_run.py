"""Benchmark: `gantry run experiments/thesis.yaml`, cold and with cached designs (issue target: < 15 min cold,
< 3 min cached, on a 2-core machine).

Usage: python benchmarks/bench_thesis_run.py [--jobs 2] [--experiment experiments/thesis.yaml]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _run(exp: Path, results: Path, jobs: int) -> float:
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", "cli.main", "run", str(exp), "--results", str(results), "--jobs", str(jobs)],
                   cwd=ROOT, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--experiment", type=Path, default=ROOT / "experiments" / "thesis.yaml")
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        cold = _run(args.experiment, Path(tmp), args.jobs)
        print(f"cold run:   {cold:8.1f} s  (target < 900 s)  {'OK' if cold < 900 else 'MISSED'}")
        warm = _run(args.experiment, Path(tmp), args.jobs)
        print(f"cached run: {warm:8.1f} s  (target < 180 s)  {'OK' if warm < 180 else 'MISSED'}")


if __name__ == "__main__":
    main()
