"""Benchmark: closed-loop simulation speed (target: 1 s simulated in < 0.2 s wall).

Full model (rigid + 5 flexible modes, belt drive + discrete inner loop (3.5),
friction at joint and tip, quantized encoders), moving head (Section 3.6), an
interpolated GS controller (4.28) on a q = 41 grid with 10 states, T = 1e-4 s,
0.5 m smooth beam move, 1 s horizon. Also the throughput of simulate_many.

Run:  python benchmarks/bench_simulation.py
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from gantry.errors import GantryWarning
from gantry.motion.profile import head_profile, thesis_profile
from gantry.simulation import FrictionSplit, Scenario, ScheduledGrid, simulate, simulate_many
from gantry.simulation.baseline import baseline_pid

TARGET_S = 0.2  # wall time for 1 s simulated (5x faster than real time)


def gs_controller(q: int = 41, n: int = 10) -> ScheduledGrid:
    """A q x 2 grid of 10-state controllers: the baseline PID padded with decoupled
    stable states whose matrices vary with theta and rate (same arithmetic per
    step as a real GS controller)."""
    pid = baseline_pid()
    nk = pid.n_states
    th = np.linspace(0.2, 0.6, q)
    A = np.zeros((q, 2, n, n)); B = np.zeros((q, 2, n, 2)); C = np.zeros((q, 2, 1, n)); D = np.zeros((q, 2, 1, 2))
    rng = np.random.default_rng(0)
    pad = np.diag(rng.uniform(0.5, 0.9, n - nk))
    for i, t in enumerate(th):
        for j in range(2):
            A[i, j, :nk, :nk] = pid.A
            A[i, j, nk:, nk:] = pad * (1 + 0.01 * t + 0.001 * j)
            B[i, j, :nk] = pid.B
            B[i, j, nk:] = 1e-3
            C[i, j, 0, :nk] = pid.C[0]
            D[i, j] = pid.D
    return ScheduledGrid(th, np.array([-3.5, 3.5]), A, B, C, D, T=pid.T, name="GS-bench")


def main() -> None:
    ctrl = gs_controller()
    sc = Scenario(name="bench", beam_profile=thesis_profile(500, "smooth"), horizon=1.0, controller=ctrl,
                  head_profile=head_profile(), friction=FrictionSplit.rails())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", GantryWarning)
        simulate(sc)  # compile / load the numba cache
        for split_name, split in (("rails (0.5)", FrictionSplit.rails()), ("joint (1.0)", FrictionSplit())):
            for n_sub in (2, 4):
                s = Scenario(name="bench", beam_profile=sc.beam_profile, horizon=1.0, controller=ctrl,
                             head_profile=sc.head_profile, friction=split, n_sub=n_sub)
                walls = []
                for _ in range(3):
                    t0 = time.perf_counter()
                    simulate(s)
                    walls.append(time.perf_counter() - t0)
                w = min(walls)
                print(f"1 s simulated, GS q=41 n=10, friction {split_name}, n_sub={n_sub}: "
                      f"{w:.3f} s wall ({1 / w:.1f}x real time); target < {TARGET_S} s -> "
                      f"{'OK' if w < TARGET_S else 'MISSED'}")
        scs = [Scenario(name=f"m{x}", beam_profile=sc.beam_profile, horizon=1.0, controller=ctrl,
                        head_fixed=x) for x in (0.2, 0.3, 0.4, 0.5, 0.6, 0.25, 0.35, 0.45)]
        for jobs in (1, 2):
            t0 = time.perf_counter()
            simulate_many(scs, jobs=jobs)
            w = time.perf_counter() - t0
            print(f"simulate_many: 8 scenarios x 1 s, jobs={jobs}: {w:.2f} s wall")


if __name__ == "__main__":
    main()
