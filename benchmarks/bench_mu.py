"""Benchmark: mu frequency sweep of the gantry loop (target: < 30 s for 300 points, ~25 states).

Loop: the LTI controller of Section 4.1.2 (order 10) around the linear evaluation plant
(5-mode beam, belt drive with compensator (3.5), viscous friction; 15 states), with the
structure diag(delta_k, delta_Fv I_2) (belt stiffness +-100 %, friction +-100 %).

Run:  python benchmarks/bench_mu.py
"""

from __future__ import annotations

import time

import control
import numpy as np

TARGET_S = 30.0


def main() -> None:
    from gantry.designs.lti import design_lti
    from gantry.params import PROTOTYPE
    from gantry.blocks.loop import LoopParameters
    from gantry.robustness.gantry_uncertainty import affine_lft, closed_loop_function
    from gantry.robustness.mu import mu_sweep
    from gantry.robustness.uncertainty import BlockStructure, real_scalar

    K = design_lti().final_controller
    lp = LoopParameters()
    Ak = affine_lft("k", closed_loop_function("k", lp, PROTOTYPE, K), lp.k, lp.k)
    Af = affine_lft("F_v", closed_loop_function("F_v", lp, PROTOTYPE, K), lp.F_v, lp.F_v)
    B = np.hstack([Ak.B_p, Af.B_p])
    C = np.vstack([Ak.C_p, Af.C_p])
    M = control.ss(Ak.A0, B, C, np.zeros((C.shape[0], B.shape[1])))
    st = BlockStructure.of(real_scalar("k", Ak.rank), real_scalar("F_v", Af.rank))
    omega = np.logspace(0, 4.5, 300)
    t0 = time.perf_counter()
    sw = mu_sweep(M, st, omega, lower=True)
    dt = time.perf_counter() - t0
    print(f"states of M: {M.nstates}, blocks: {[b.name + ':' + str(b.size) for b in st.blocks]}, points: {omega.size}")
    print(f"mu upper peak {sw.peak_upper:.4g} at {sw.omega_peak:.4g} rad/s; lower peak {sw.peak_lower:.4g}")
    print(f"measured: {dt:.2f} s   target: < {TARGET_S:.0f} s   {'OK' if dt < TARGET_S else 'SLOW'}")


if __name__ == "__main__":
    main()
