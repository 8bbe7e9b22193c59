"""Benchmark: LTI LMI H-inf synthesis on a badly scaled gantry-like plant.

A stand-in for the thesis's Figure 4.1 plant (built here, not the real
design of ``gantry.designs``): rigid mode + one flexible mode at 580 rad/s,
second-order actuator at 2000 rad/s, integrator filter G_I (4.8) with
c_I = 1000, loop-shaping weight W_z1 (4.9) with omega = 400, zeta = 0.9
(poles at 720 and 1000 rad/s), W_d1 = 9e4, W_d2 = 0.1, W_z2 = 1e-10
(singular: D12 ~ 0), W_z3 = 6.

Target for the real gantry LTI design: < 10 s. Run::

    python benchmarks/bench_lmi.py
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from gantry.systems.connect import build_generalized_plant, gain_block, sum_block, tf_block
from gantry.systems.plant import GeneralizedPlant

TARGET_S = 10.0


def gantry_like_plant(*, W_z2: float = 1e-10, W_d1: float = 9e4, W_d2: float = 0.1, W_z3: float = 6.0,
                      omega: float = 400.0, zeta: float = 0.9, c_I: float = 1000.0) -> GeneralizedPlant:
    """Badly scaled 9-state generalized plant shaped like the thesis's Figure 4.1."""
    import control

    m = 12.0                       # kg, beam + carriage (rigid mode)
    w_f, z_f, b_f = 580.0, 0.02, 0.04   # flexible mode
    w_a, z_a = 2000.0, 0.7         # compensated belt drive ("actuator")
    # beam: input force F, outputs joint position y_J and flexible coordinate q_flex
    A_B = np.array([[0, 1, 0, 0], [0, 0, 0, 0], [0, 0, 0, 1], [0, 0, -w_f ** 2, -2 * z_f * w_f]])
    B_B = np.array([[0], [1 / m], [0], [b_f]])
    C_B = np.array([[1, 0, 0.3, 0], [0, 0, 1, 0]])
    beam = control.ss(A_B, B_B, C_B, np.zeros((2, 1)), inputs=["F"], outputs=["y_J", "q_flex"], name="beam",
                      states=["q_r", "dq_r", "q_f", "dq_f"])
    act = tf_block([w_a ** 2], [1, 2 * z_a * w_a, w_a ** 2], input="F_cmd", output="F_act", name="actuator")
    blocks = [
        beam, act,
        sum_block(["F_act", "d1w"], "F"),
        sum_block(["u_K"], "F_cmd", name="ucmd"),
        gain_block(W_d1 * 1e-4, inputs="d1", outputs="d1w", name="W_d1"),   # d1 in units of 1e4 N
        sum_block(["r", "-y_J", "-d2w"], "e_J"),
        gain_block(W_d2 * 1e-3, inputs="d2", outputs="d2w", name="W_d2"),   # d2 in mm
        tf_block([1, c_I], [1, 0], input="e_J", output="eps", name="G_I"),
        tf_block([1, 2 * zeta * omega, omega ** 2], np.polymul([1, c_I], [1, 2 * zeta * omega]),
                 input="eps", output="z1", name="W_z1"),
        gain_block(W_z2, inputs="u_K", outputs="z2", name="W_z2"),
        gain_block(W_z3, inputs="q_flex", outputs="z3", name="W_z3"),
    ]
    return build_generalized_plant(blocks, w=["r", "d1", "d2"], u=["u_K"], z=["z1", "z2", "z3"],
                                   y=["r", "eps"], name="gantry_like")


def main() -> None:
    from gantry.synthesis.lmi import hinf_lmi
    from gantry.synthesis.options import SynthesisOptions
    from gantry.synthesis.riccati import hinf_riccati

    P = gantry_like_plant()
    lam = np.abs(np.linalg.eigvals(P.A))
    print(f"plant: n={P.n}, pole moduli in [{lam.min():.3g}, {lam.max():.3g}] rad/s, "
          f"max|A| = {np.max(np.abs(P.A)):.3g}, W_z2 = 1e-10 (singular)")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        res = hinf_lmi(P)
        dt = time.perf_counter() - t0
    print(f"hinf_lmi (defaults, variable_bound=1e8 balanced): gamma_opt = {res.gamma_opt:.5g}, gamma = "
          f"{res.gamma:.5g}, verified norm = {res.verified_norm:.5g}, reconstruction cond = "
          f"{res.reconstruction_cond:.3g}, status = {res.solver_status}, solves = "
          f"{len(res.solver_residuals['solves'])}")
    print(f"wall time: {dt:.2f} s (target < {TARGET_S:.0f} s) -> {'OK' if dt < TARGET_S else 'SLOW'}")
    print("effect of variable_bound (balanced frame):")
    for R in (1e4, 1e6, 1e8, None):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t0 = time.perf_counter()
            r = hinf_lmi(P, options=SynthesisOptions(variable_bound=R))
            dt = time.perf_counter() - t0
        print(f"  R = {R!s:>6}: gamma_opt = {r.gamma_opt:.4g}, verified = {r.verified_norm:.4g}, {dt:.1f} s")
    # regular variant (W_z2 = 1e-2): LMI against Riccati
    Pr = gantry_like_plant(W_z2=1e-2)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        rl = hinf_lmi(Pr)
        t_l = time.perf_counter() - t0
        t0 = time.perf_counter()
        try:
            rr = hinf_riccati(Pr)
            ric = f"{rr.gamma_opt:.5g} ({time.perf_counter() - t0:.1f} s)"
        except Exception as exc:  # noqa: BLE001 - report, do not hide
            ric = f"failed: {type(exc).__name__}: {exc}"
    print(f"regular variant W_z2 = 1e-2: LMI gamma_opt = {rl.gamma_opt:.5g} ({t_l:.1f} s), Riccati = {ric}")
    # the real gantry LTI plant (Figure 4.1, built by gantry.designs), when available
    try:
        from gantry.designs.figure_4_1 import REPRODUCING_READING, THESIS_READING, lti_generalized_plant
    except ImportError:
        return
    for label, reading in (("literal", THESIS_READING), ("reproducing", REPRODUCING_READING)):
        Pg = lti_generalized_plant(reading=reading)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            t0 = time.perf_counter()
            rg = hinf_lmi(Pg)
            dt = time.perf_counter() - t0
        print(f"Figure 4.1 plant ({label}, n={Pg.n}), hinf_lmi defaults: gamma_opt = {rg.gamma_opt:.4g} "
              f"(thesis 1.67), verified = {rg.verified_norm:.4g}, {dt:.2f} s "
              f"(target < {TARGET_S:.0f} s) -> {'OK' if dt < TARGET_S else 'SLOW'}")


if __name__ == "__main__":
    main()
