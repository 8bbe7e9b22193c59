"""One scenario prepared for the y-axis kernel, and the kernel run (steps 1-4 of :mod:`gantry.simulation.simulator`).

:func:`prepare_scenario` validates the scenario (horizon, head on the beam and in
the controller's scheduling range and rate bound (4.30), integrator step),
simulates the head (x-axis) first, and collects the kernel's inputs: the
reference, the controller grid arrays and its steady initial state, the
inner loop (3.5) discretized at T (:func:`inner_loop_coefficients`), the
drive limits and the friction split (2.16). :func:`run_kernel` runs the fused
or the reference kernel on it.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Sequence

import numpy as np

from gantry.controllers.discretize import Discretization
from gantry.errors import ConfigError, SimulationError
from gantry.params import GantryParameters
from gantry.simulation import _kernel as K
from gantry.simulation.controller import (PositionController, ScheduledGrid, as_position_controller,
                                         steady_initial_state, zoh)
from gantry.simulation.plant import PlantArrays, plant_arrays
from gantry.simulation.scenario import Scenario
from gantry.simulation.xaxis import HeadTrajectory, fixed_head, simulate_head

__all__ = ["SCHEME", "OMEGA_H_MAX", "KernelSetup", "prepare_scenario", "run_kernel", "inner_loop_coefficients",
           "check_head"]


#: integration scheme of the y-axis kernel (:mod:`gantry.simulation._kernel`): 0 = ARS(4,4,3), 1 = classical RK4
SCHEME = 0
#: stability limit (with margin) of omega h for the explicit part of ARS(4,4,3) (exact: 1.57)
OMEGA_H_MAX = 1.5


def _input_index(inputs: Sequence[str]) -> np.ndarray:
    return np.array([{"r": 0, "e_J": 1, "e_T": 2}[n] for n in inputs], dtype=np.int64)


def check_head(scenario: Scenario, ctrl, params: GantryParameters) -> list[str]:
    """Validate the head positions/rates against the model and the controller."""
    notes: list[str] = []
    l = params.beam.l
    if scenario.head_fixed is not None:
        xs = np.array([scenario.head_fixed])
        vmax = 0.0
    else:
        prof = scenario.head_profile
        tt = np.linspace(0.0, float(prof.duration), 2001)
        p, v, _, _ = prof.evaluate(tt)
        xs = np.asarray(p, dtype=float)
        vmax = float(np.max(np.abs(v)))
    if xs.min() < 0.0 or xs.max() > l:
        raise SimulationError(f"head position must stay on the beam [0, {l}] m; the scenario reaches "
                              f"[{xs.min():.4g}, {xs.max():.4g}] m.")
    if isinstance(ctrl, ScheduledGrid):
        lo, hi = ctrl.theta_range
        tol = 1e-9
        if xs.min() < lo - tol or xs.max() > hi + tol:
            raise SimulationError(
                f"head position x_H must lie in the scheduling range [{lo}, {hi}] m of controller "
                f"'{ctrl.name}'; the scenario reaches [{xs.min():.4g}, {xs.max():.4g}] m (no extrapolation).")
        rb = float(np.max(np.abs(ctrl.rate_pair)))
        if vmax > rb * (1 + 1e-9):
            raise SimulationError(
                f"head velocity must stay within the rate bound |v_H| <= {rb} m/s of controller "
                f"'{ctrl.name}' ((4.30)); the head profile reaches {vmax:.4g} m/s.")
    lo, hi = params.head.x_H_min, params.head.x_H_max
    if xs.min() < lo - 1e-9 or xs.max() > hi + 1e-9:
        notes.append(f"head positions [{xs.min():.4g}, {xs.max():.4g}] m leave the considered range "
                     f"[{lo}, {hi}] m (Section 2.3).")
    return notes


@dataclass(frozen=True)
class KernelSetup:
    """One scenario prepared for the y-axis kernel (built by :func:`prepare_scenario`).

    ``args`` holds the kernel arguments by name: everything but the head
    trajectory, which each kernel takes in its own form (see :func:`run_kernel`).
    """

    scenario: Scenario
    plant: PlantArrays
    head: HeadTrajectory
    ctrl: PositionController | None
    controller_id: str
    t: np.ndarray
    r_dot: np.ndarray
    t_motion: float
    t_start: float
    notes: list[str]
    args: dict[str, Any]
    info: dict[str, Any]


def prepare_scenario(scenario: Scenario, params: GantryParameters) -> KernelSetup:
    """Validate ``scenario``, simulate the head (x-axis) and collect the y-axis kernel's inputs."""
    if not isinstance(scenario, Scenario):
        raise ConfigError(f"simulate: expected a Scenario; got {type(scenario).__name__}.")
    T = float(params.sensors.T)
    if scenario.horizon + 1e-12 < scenario.motion_duration:
        raise SimulationError(
            f"The 'horizon' of scenario '{scenario.name}' must be >= the motion duration "
            f"{scenario.motion_duration:.4f} s. Got {scenario.horizon} s instead.")
    ctrl = None
    if scenario.controller is not None:
        ctrl = as_position_controller(scenario.controller)
        if not math.isclose(float(ctrl.T), T, rel_tol=1e-9):
            raise ConfigError(f"controller '{ctrl.name}' has sampling time T = {ctrl.T} s; the simulation "
                              f"samples at T = {T} s (params.sensors.T).")
    notes = check_head(scenario, ctrl, params)
    n_steps = int(round(scenario.horizon / T)) + 1
    n_sub = scenario.n_sub
    qlin = params.sensors.linear_resolution if scenario.quantize else 0.0
    qrot = params.sensors.rotary_resolution if scenario.quantize else 0.0
    ks = params.friction.sat_slope
    plant = plant_arrays(params, N=scenario.N)
    # explicit part of ARS(4,4,3) is stable on the imaginary axis for omega h < 1.57
    w_max = float(np.max(plant.omega))
    if SCHEME == 0 and w_max * T / n_sub > OMEGA_H_MAX:
        need = int(math.ceil(w_max * T / OMEGA_H_MAX))
        raise ConfigError(
            f"The 'n_sub' parameter must be >= {need} for this beam (highest mode {w_max:.0f} rad/s: "
            f"omega h must stay <= {OMEGA_H_MAX} for the explicit integrator). Got {n_sub} instead.")

    # ---------------- x-axis first (independent of the y-axis)
    if scenario.head_fixed is not None:
        head = fixed_head(scenario.head_fixed, n_steps=n_steps, T=T, quantum=qlin)
    else:
        head = simulate_head(scenario.head_profile, n_steps=n_steps, T=T, n_sub=n_sub, M_H=plant.M_H,
                             axis=scenario.head_axis, sat_slope=ks, quantum=qlin)  # at the x-axis's own rate
        if head.x_stages.min() < 0.0 or head.x_stages.max() > plant.l:
            raise SimulationError(f"simulated head left the beam: x_H in [{head.x_stages.min():.4g}, "
                                  f"{head.x_stages.max():.4g}] m.")

    # ---------------- reference
    t = np.arange(n_steps) * T
    t_start = float(scenario.start_delay)
    if scenario.beam_profile is not None:
        r, rdot, _, _ = scenario.beam_profile.evaluate(np.maximum(t - t_start, 0.0) if t_start else t)
        r = np.asarray(r, dtype=float)
        rdot = np.asarray(rdot, dtype=float)
        t_motion = float(scenario.beam_profile.duration) + t_start
    else:
        r = np.zeros(n_steps)
        rdot = np.zeros(n_steps)
        t_motion = 0.0
    y0 = float(r[0])

    # ---------------- controller arrays
    if ctrl is not None:
        ga = ctrl.grid_arrays()
        KA = np.ascontiguousarray(ga.A, dtype=float)
        KB = np.ascontiguousarray(ga.B, dtype=float)
        KC = np.ascontiguousarray(ga.C[:, :, 0, :], dtype=float)
        KD = np.ascontiguousarray(ga.D[:, :, 0, :], dtype=float)
        th = ga.theta
        th0, dth = float(th[0]), float(th[1] - th[0]) if th.size > 1 else 1.0
        rate0, rate1 = float(ga.rate[0]), float(ga.rate[1])
        in_idx = _input_index(ctrl.inputs)
        y_init = np.array([y0 if n == "r" else 0.0 for n in ctrl.inputs])
        if isinstance(ctrl, ScheduledGrid):
            A0, B0, C0, D0 = ctrl.matrices(float(head.x_meas[0]), 0.0)
        else:
            A0, B0, C0, D0 = ga.A[0, 0], ga.B[0, 0], ga.C[0, 0], ga.D[0, 0]
        xi0 = steady_initial_state(A0, B0, C0, D0, y_init)
        controller_id = ctrl.name
    else:
        KA = np.zeros((1, 2, 1, 1)); KB = np.zeros((1, 2, 1, 1))
        KC = np.zeros((1, 2, 1)); KD = np.zeros((1, 2, 1))
        th0, dth, rate0, rate1 = 0.0, 1.0, -1.0, 1.0
        in_idx = np.array([0], dtype=np.int64)
        xi0 = np.zeros(1)
        controller_id = "open-loop"

    # ---------------- inner loop (3.5), ZOH-discretized, and drive limits
    comp = scenario.compensator_params if scenario.compensator_params is not None else params
    ad, bd0, bd1, ct, dt0, dt1, g = inner_loop_coefficients(comp, scenario.inner_loop)
    tc = params.transmission.torque_constant
    F_max = params.transmission.F_max
    i_max = g * F_max / tc if scenario.force_limit else math.inf
    F_max_ideal = F_max if scenario.force_limit else math.inf
    mode = 0 if scenario.actuator == "compensated" else 1

    # ---------------- friction split
    fs = scenario.friction
    Fc, Fv = params.friction.F_c * fs.scale, params.friction.F_v * fs.scale
    FcJ, FvJ = Fc * fs.joint_fraction, Fv * fs.joint_fraction
    FcT, FvT = Fc - FcJ, Fv - FvJ

    # ---------------- initial state: at rest at y = r(0)
    n = plant.n_modes
    q0 = np.zeros(n)
    y_rest = y0 + float(scenario.initial_offset)
    q0[0] = y_rest / plant.W0[0]
    z0 = np.array([y_rest / plant.r_1, 0.0]) if mode == 0 else np.zeros(2)
    args = dict(n_steps=n_steps, T=T, n_sub=n_sub, om2=plant.omega ** 2, cd=2.0 * plant.zeta * plant.omega,
                W0=plant.W0, Wl=plant.Wl, MH=plant.M_H,
                r_ref=r, xHm=np.ascontiguousarray(head.x_meas), vHe=np.ascontiguousarray(head.v_est),
                vH_true=np.ascontiguousarray(head.v),
                mode=mode, k=plant.k, r1=plant.r_1, J1=plant.J_1, g=g, tc=tc, i_max=i_max, F_max_ideal=F_max_ideal,
                ad=ad, bd0=bd0, bd1=bd1, ct=ct, dt0=dt0, dt1=dt1,
                wt=params.inner_loop.omega_t, zt=params.inner_loop.zeta_t,
                FcJ=FcJ, FvJ=FvJ, FcT=FcT, FvT=FvT, ks=ks, qlin=qlin, qrot=qrot,
                KA=KA, KB=KB, KC=KC, KD=KD, th0=th0, dth=dth, rate0=rate0, rate1=rate1, in_idx=in_idx,
                closed_loop=ctrl is not None, xi0=xi0, q0=q0, qd0=np.zeros(n), z0=z0, scheme=SCHEME,
                delay=scenario.delay_samples, terms=scenario.model_terms.kernel_terms(T))
    info = {
        "T": T, "n_sub": n_sub, "h": T / n_sub, "N": scenario.N, "actuator": scenario.actuator,
        "friction_joint_fraction": fs.joint_fraction, "friction_scale": fs.scale,
        "F_c_joint": FcJ, "F_v_joint": FvJ, "F_c_tip": FcT, "F_v_tip": FvT,
        "quantize": scenario.quantize, "force_limit": scenario.force_limit, "F_max": F_max,
        "i_max": i_max, "head": "fixed" if head.fixed else "moving",
        "head_fixed": scenario.head_fixed, "motion_duration": t_motion, "horizon": scenario.horizon,
        "delay_samples": scenario.delay_samples, "inner_loop": scenario.inner_loop.label,
        "current_loop_tau": scenario.model_terms.current_loop_tau,
        "belt_stiffness_change": scenario.model_terms.belt_stiffness_change,
        "joint_clearance": scenario.model_terms.joint_clearance,
        "inner_loop_prewarp": scenario.inner_loop.prewarp, "head_axis_T": head.T_axis,
    }
    return KernelSetup(scenario=scenario, plant=plant, head=head, ctrl=ctrl, controller_id=controller_id, t=t,
                  r_dot=rdot, t_motion=t_motion, t_start=t_start, notes=notes, args=args, info=info)


def run_kernel(setup: KernelSetup, kernel: str) -> tuple[np.ndarray, np.ndarray, float, float]:
    """Run the y-axis kernel on ``setup``; return (out (N_CH, n_steps), q (N+1, n_steps), wall time, CPU time).

    "fused" takes the head as its stage positions and evaluates W(x_H) itself
    (fixed head: W(x_H) evaluated exactly here); "reference" takes the
    trajectory tables of :func:`gantry.simulation._kernel_reference.trajectory_tables`.
    """
    plant, head, args = setup.plant, setup.head, dict(setup.args)
    n, n_steps = plant.n_modes, args["n_steps"]
    if kernel == "reference":
        from gantry.simulation import _kernel_reference as R

        tables = R.trajectory_tables(plant, head.x_stages)
        w_start = tables[0][0]
        args.update(Wtab=tables[0], A0tab=tables[1], ALtab=tables[2], Gtab=tables[3])
        run = R.run_y_axis
    else:
        grid, Wg, dWg = plant.hermite_tables()
        w_fixed = np.asarray(plant.W(head.x_stages[:1]), dtype=float).reshape(n) if head.fixed else np.zeros(0)
        w_start = w_fixed if head.fixed else plant.W_fast(head.x_stages[:1])[0]
        args.update(x_st=np.ascontiguousarray(head.x_stages), w_fixed=w_fixed, Wg=Wg, dWg=dWg, grid=grid, l=plant.l)
        run = K.run_y_axis
    out = np.zeros((K.N_CH, n_steps))
    q_out = np.zeros((n, n_steps))
    impulse = setup.scenario.initial_tip_impulse
    if impulse:
        Mmat = np.eye(n) + plant.M_H * np.outer(w_start, w_start)
        args["qd0"] = np.linalg.solve(Mmat, plant.Wl * impulse)
    t0, c0 = time.perf_counter(), time.process_time()
    status, k_fail = run(**args, out=out, q_out=q_out)
    t_kernel, c_kernel = time.perf_counter() - t0, time.process_time() - c0
    if status != 0:
        sc = setup.scenario
        raise SimulationError(f"scenario '{sc.name}' diverged at t = {k_fail * args['T']:.4f} s "
                              f"(controller '{setup.controller_id}', actuator '{sc.actuator}', n_sub = {sc.n_sub}).")
    return out, q_out, t_kernel, c_kernel


@lru_cache(maxsize=64)
def inner_loop_coefficients(params: GantryParameters, rule: Discretization = Discretization()) -> tuple[float, ...]:
    """Inner-loop compensator (3.5) discretized at T by ``rule`` (default ZOH), and the torque gain of (3.3).

    Returns (a_d, b_d0, b_d1, c_d, d_d0, d_d1, torque_gain); cached per parameter set and rule.
    (ZOH keeps C and D of (3.5); the trapezoidal rule changes them too.)
    """
    from gantry.model.transmission import belt_drive, inner_loop_matrices

    drive = belt_drive(params)
    A_K, B_K, C_K, D_K = inner_loop_matrices(params.inner_loop, drive)
    if rule.method == "zoh":
        Ad, Bd = zoh(A_K, B_K, float(params.sensors.T))
        Cd, Dd = C_K, D_K
    else:
        Ad, Bd, Cd, Dd = rule.matrices(A_K, B_K, C_K, D_K, float(params.sensors.T))
    dt0, dt1 = (float(v) for v in np.asarray(Dd)[0])
    return (float(Ad[0, 0]), float(Bd[0, 0]), float(Bd[0, 1]), float(np.asarray(Cd)[0, 0]), dt0, dt1,
            float(drive.torque_gain))
