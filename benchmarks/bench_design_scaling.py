"""Benchmark: design cost vs problem size (issue 15), with the fitted power law.

* LTI design (Section 4.1.2, :func:`gantry.designs.lti.design_lti`) vs the number of states of the
  generalized plant, varied through the design model's flexible modes N = 1, 2, 3;
* GS2 design (Section 4.2.3, :func:`gantry.designs.gs.design_gs`) vs the number of design grid
  points (the LMIs (4.15) are imposed at every point; the design's refinement may add points).

Prints wall time, the number of states or points, and the exponent p of time ~ size^p fitted in
log-log. The GS numbers are those of the GS synthesis as it stands (the lead's rework of
gantry/synthesis/lpv.py for issue 11 will change them).

Usage: python benchmarks/bench_design_scaling.py [--lti-N 1 2 3] [--gs-points 4 7 10] [--skip-gs]
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

from gantry.errors import GantryError


def _fit(sizes: list[float], times: list[float]) -> float:
    return float(np.polyfit(np.log(sizes), np.log(times), 1)[0])


def lti(Ns: list[int]) -> None:
    from gantry.designs.lti import design_lti

    sizes, times = [], []
    print("LTI design vs states (design model with N flexible modes):")
    for N in Ns:
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                d = design_lti(N=N)
        except GantryError as exc:
            print(f"  N = {N}: failed after {time.perf_counter() - t0:.1f} s ({type(exc).__name__}: {str(exc)[:90]})")
            continue
        dt = time.perf_counter() - t0
        n = int(np.asarray(d.controller.A).shape[0])   # full-order controller = generalized plant's order
        sizes.append(n)
        times.append(dt)
        print(f"  N = {N}: {n:3d} states, {dt:6.2f} s, gamma = {d.gamma:.4g}")
    if len(sizes) > 1:
        print(f"  time ~ states^{_fit(sizes, times):.1f}")


def gs(points: list[int]) -> None:
    from gantry.designs.gs import design_gs

    sizes, times = [], []
    print("GS2 design vs design grid points (current synthesis; changes with issue 11):")
    for p in points:
        grid = list(np.round(np.concatenate([[0.18], np.linspace(0.2, 0.6, p - 2), [0.65]]), 4))
        t0 = time.perf_counter()
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                d = design_gs("GS2", design_grid=grid)
        except GantryError as exc:
            print(f"  {p:2d} grid points: failed after {time.perf_counter() - t0:.1f} s ({type(exc).__name__})")
            continue
        dt = time.perf_counter() - t0
        used = int(d.synthesis.design_points.shape[0])
        sizes.append(used)
        times.append(dt)
        print(f"  {p:2d} grid points ({used} after refinement): {dt:6.1f} s, gamma = {d.gamma:.4g}")
    if len(sizes) > 1:
        print(f"  time ~ points^{_fit(sizes, times):.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lti-N", type=int, nargs="+", default=[1, 2, 3])
    ap.add_argument("--gs-points", type=int, nargs="+", default=[4, 7, 10])
    ap.add_argument("--skip-gs", action="store_true")
    args = ap.parse_args()
    lti(args.lti_N)
    if not args.skip_gs:
        gs(args.gs_points)


if __name__ == "__main__":
    main()
