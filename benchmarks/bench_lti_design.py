"""Benchmark: wall time of the LTI H-inf design of Section 4.1.2 (target < 10 s on 2 cores).

Run:  python benchmarks/bench_lti_design.py [--repeat 3]

Prints the time of :func:`gantry.designs.lti.design_lti` (plant, LMI synthesis,
verification, G_I, ZOH + Tustin) with the thesis parameters, and of the
robust-stability sweep over x_H, beside the target.
"""

from __future__ import annotations

import argparse
import time
import warnings

TARGET_S = 10.0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    from gantry.designs.lti import design_lti, thesis_lti_values
    from gantry.designs.lti_analysis import robust_stability

    times, d = [], None
    for _ in range(args.repeat):
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            d = design_lti()
        times.append(time.perf_counter() - t0)
    t0 = time.perf_counter()
    rs = robust_stability(d)
    t_rs = time.perf_counter() - t0
    best = min(times)
    print(f"design_lti (LMI): best {best:.2f} s of {args.repeat} (all: {', '.join(f'{t:.2f}' for t in times)}); "
          f"target < {TARGET_S:.0f} s -> {'OK' if best < TARGET_S else 'MISSED'}")
    print(f"  gamma_opt = {d.gamma_opt:.4f}, gamma = {d.gamma:.4f}, verified = {d.verified_norm:.4f} "
          f"(thesis {thesis_lti_values()['gamma']})")
    print(f"robust_stability (41 x_H, N = 5, continuous + sampled): {t_rs:.2f} s; all stable = {rs.all_stable}, "
          f"worst damping {rs.worst_damping:.4f} at x_H = {rs.worst_x_H}")


if __name__ == "__main__":
    main()
