"""Benchmark: closed-loop simulation speed (target: 1 s simulated in < 0.2 s wall).

Full model (rigid + 5 flexible modes, belt drive + discrete inner loop (3.5),
friction at joint and tip, quantized encoders), moving head (Section 3.6), an
interpolated GS controller (4.28) on a q = 41 grid with 10 states, T = 1e-4 s,
0.5 m smooth beam move, 1 s horizon. Also the throughput of simulate_many.

Run:  python benchmarks/bench_simulation.py           (speed)
      python benchmarks/bench_simulation.py --study   (+ convergence and friction-split tables)
      python benchmarks/bench_simulation.py --lti-table   (+ Tables 4.1/4.2 LTI rows, both LTI readings)

The machine is shared: compare the CPU time with the target when the load is high.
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
                walls, cpus = [], []
                for _ in range(5):
                    t0, c0 = time.perf_counter(), time.process_time()
                    simulate(s)
                    walls.append(time.perf_counter() - t0)
                    cpus.append(time.process_time() - c0)
                w, c = min(walls), min(cpus)
                print(f"1 s simulated, GS q=41 n=10, friction {split_name}, n_sub={n_sub}: "
                      f"{w:.3f} s wall, {c:.3f} s CPU ({1 / w:.1f}x real time); target < {TARGET_S} s wall -> "
                      f"{'OK' if w < TARGET_S else 'MISSED'}")
        scs = [Scenario(name=f"m{x}", beam_profile=sc.beam_profile, horizon=1.0, controller=ctrl,
                        head_fixed=x) for x in (0.2, 0.3, 0.4, 0.5, 0.6, 0.25, 0.35, 0.45)]
        for jobs in (1, 2):
            t0 = time.perf_counter()
            simulate_many(scs, jobs=jobs)
            w = time.perf_counter() - t0
            print(f"simulate_many: 8 scenarios x 1 s, jobs={jobs}: {w:.2f} s wall")


def study() -> None:
    """Convergence in h and effect of the friction split (numbers quoted in docs/simulation.md)."""
    from gantry.simulation.baseline import baseline_pid

    ctrl = baseline_pid()
    try:
        from gantry.designs.lti import design_lti
        from gantry.simulation import DiscreteLTI

        lti = DiscreteLTI.from_object(design_lti().zoh)
    except Exception as exc:  # pragma: no cover - depends on the LTI helper
        print(f"(LTI design unavailable: {exc})")
        lti = None
    fmt = lambda s: "   -   " if s is None or s.time_ms is None else f"{s.time_ms:7.2f}"  # noqa: E731
    print("\nconvergence: baseline PID, 25 mm smooth, head 0.2 -> 0.225 m, 0.8 s; joint / tip / head_y / head_x [ms]")
    for quant in (False, True):
        for split_name, split in (("joint", FrictionSplit()), ("rails", FrictionSplit.rails())):
            for n_sub in (2, 4, 8):
                sc = Scenario(name="c", beam_profile=thesis_profile(25, "smooth"), horizon=0.8, controller=ctrl,
                              head_profile=head_profile(x_start=0.2, x_end=0.225), friction=split,
                              quantize=quant, n_sub=n_sub)
                m = simulate(sc).metrics
                print(f"  quantize={quant!s:5} friction={split_name:5} n_sub={n_sub}: "
                      f"{fmt(m.joint)} {fmt(m.tip)} {fmt(m.head_y)} {fmt(m.head_x)}")
    ctrls = [("baseline", ctrl)] + ([("LTI", lti)] if lti is not None else [])
    print("\nfriction split: 0.5 m smooth, moving head 0.2 -> 0.6 m, 1.5 s; joint / tip / head_y [ms] "
          "(thesis LTI 372 / 371)")
    for cname, c in ctrls:
        for split_name, split in (("joint 1.0", FrictionSplit()), ("0.8", FrictionSplit(joint_fraction=0.8)),
                                  ("rails 0.5", FrictionSplit.rails())):
            for quant in (True, False):
                sc = Scenario(name="l", beam_profile=thesis_profile(500, "smooth"), horizon=1.5, controller=c,
                              head_profile=head_profile(), friction=split, quantize=quant)
                m = simulate(sc).metrics
                print(f"  {cname:8} friction={split_name:9} quantize={quant!s:5}: {fmt(m.joint)} "
                      f"{fmt(m.tip)} {fmt(m.head_y)}  peak err {1e3 * m.peak_error_motion:.1f} mm, "
                      f"limit {m.limit_samples} samples")

def lti_table() -> None:
    """Tables 4.1/4.2 (LTI rows) with both readings of the LTI design (docs/simulation.md)."""
    from gantry.designs.figure_4_1 import REPRODUCING_READING
    from gantry.designs.lti import THESIS_GAMMA_OPTIONS, design_lti
    from gantry.reference import thesis_tables
    from gantry.simulation import DiscreteLTI

    th = thesis_tables()
    ctrls = {"LTI-1.67": DiscreteLTI.from_object(design_lti(reading=REPRODUCING_READING,
                                                            options=THESIS_GAMMA_OPTIONS).zoh, name="LTI-1.67"),
             "LTI-2.9": DiscreteLTI.from_object(design_lti().zoh, name="LTI-2.9")}
    scs, keys = [], []
    for cn, c in ctrls.items():
        for split_name, split in (("joint", FrictionSplit()), ("rails", FrictionSplit.rails())):
            for kind, tab in (("smooth", "table_4_1"), ("bang-bang", "table_4_2")):
                for head in ("0.2", "0.4", "0.6", "moving"):
                    kw = dict(head_profile=head_profile()) if head == "moving" else dict(head_fixed=float(head))
                    scs.append(Scenario(name=f"{cn}-{split_name}-{kind}-{head}", beam_profile=thesis_profile(500, kind),
                                        horizon=1.5, controller=c, friction=split, **kw))
                    keys.append((cn, split_name, kind, head, th[tab]["LTI"][head]))
    f = lambda st: "   -  " if st is None or st.time_ms is None else f"{st.time_ms:6.1f}"  # noqa: E731
    print("\nTables 4.1 / 4.2, LTI: joint / tip / tip with offset removed [ms] (simulated, 1.5 s) vs thesis (experiment)")
    for k, r in zip(keys, simulate_many(scs, jobs=2)):
        m = r.metrics
        print(f"  {k[0]:8} {k[1]:5} {k[2]:9} {k[3]:6} {f(m.joint)} {f(m.tip)} {f(m.tip_offset_removed)}   thesis {k[4]}"
              f"   peak error {1e3 * m.peak_error_motion:.1f} mm, limit {m.limit_samples} samples")

if __name__ == "__main__":
    import sys

    warnings.simplefilter("ignore", GantryWarning)
    main()
    if "--study" in sys.argv:
        study()
    if "--lti-table" in sys.argv:
        lti_table()
