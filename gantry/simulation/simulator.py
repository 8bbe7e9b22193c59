"""Closed-loop simulation of the gantry robot (Sections 2.2, 3.1-3.7, 4.1.2, 4.2.3).

Per sampling instant t_k = k T (T = 1e-4 s, Section 3.5) the digital
controller

1. reads the quantized encoders (joint y_J, tip y_T, head x_H: 1 um; motor
   pulley phi_1: 2 pi/40 mrad), the FIR head-velocity estimate (3.12) and the
   Backward-Euler joint velocity (3.11, logged only);
2. computes the position controller (3.14) -- LTI, or the interpolated GS
   controller (4.24)-(4.28) scheduled by the measured x_H and estimated v_H --
   from y = [r, e_J] (or [r, e_J, e_T]), giving the force command u_K;
3. computes the inner-loop compensator (3.5), ZOH-discretized, from
   r~ = u_K / k and y~ = r_1 phi_1 - y_J, giving u~; the motor torque is
   T_1 = r_1 (1 + J_1/(r_1^2 M)) u~ (inverse of (3.3)) and the current command
   i_q = T_1 / (N_p lambda_m) (2.26), limited to the drive's peak force;
4. holds T_1 constant (ZOH) while the continuous plant -- belt drive
   (2.23)-(2.24) coupled to the LPV beam (2.17) with M(x_H(t)) following the
   actual head position, friction (2.16) at joint and tip -- is integrated
   over n_sub internal steps (see :mod:`gantry.simulation._kernel`).

With ``actuator="ideal"`` steps 3-4 use the compensated-actuator model (3.6)
driven directly by u_K instead of belt, motor and inner loop.
"""

from __future__ import annotations

import math
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Iterable, Sequence

import numpy as np

from gantry.analysis.settling import SettlingResult, settling_time
from gantry._validate import require_one_of
from gantry.controllers.discretize import Discretization
from gantry.errors import ConfigError, GantryWarning, SimulationError
from gantry.params import GantryParameters, PROTOTYPE
from gantry.simulation import _kernel as K
from gantry.simulation.deflection import BeamDeflection, beam_deflection
from gantry.simulation.controller import (PositionController, ScheduledGrid, as_position_controller,
                                         steady_initial_state, zoh)
from gantry.simulation.plant import PlantArrays, plant_arrays
from gantry.simulation.scenario import Scenario
from gantry.simulation.xaxis import HeadTrajectory, fixed_head, simulate_head

#: settling corridor of the thesis (Section 4.3)
SETTLING_TOL = 10e-6
SCHEME = 0
#: the y-axis kernels (:func:`simulate`'s ``kernel``)
KERNELS = ("fused", "reference")
#: stability limit (with margin) of omega h for the explicit part of ARS(4,4,3) (exact: 1.57)
OMEGA_H_MAX = 1.5

UNITS: dict[str, str] = {
    "t": "s", "r": "m", "y_J": "m", "y_T": "m", "y_H": "m", "y_J_meas": "m", "y_T_meas": "m",
    "e_J": "m", "e_T": "m", "e_H": "m", "v_J": "m/s", "v_T": "m/s", "v_J_est": "m/s",
    "u_K": "N", "u_tilde": "N", "T_1": "N m", "i_q": "A", "F_ty": "N", "F_f0": "N", "F_fl": "N",
    "theta": "m", "theta_rate": "m/s", "phi_1": "rad", "x_T1": "N", "limit_active": "1",
    "x_H": "m", "x_H_ref": "m", "x_H_meas": "m", "v_H": "m/s", "v_H_est": "m/s",
    "e_x": "m", "F_tx": "N", "F_fx": "N", "r_dot": "m/s", "schedule_clamped": "1", "rate_clamped": "1",
}
"""Units of the named traces of :class:`SimulationResult`."""

DESCRIPTIONS: dict[str, str] = {
    "r": "beam reference position r(t)", "y_J": "joint position W(0)^T q (2.19)",
    "y_T": "tip position W(l)^T q (2.21)", "y_H": "head y-position W(x_H)^T q (2.20)",
    "e_J": "joint error r - y_J", "e_T": "tip error r - y_T", "e_H": "head y error r - y_H",
    "v_J_est": "joint velocity, Backward Euler (3.11) of measured y_J",
    "v_H_est": "head velocity, FIR (3.12) of measured x_H", "u_K": "position controller output",
    "u_tilde": "inner-loop output u~ (3.5)", "T_1": "motor torque", "i_q": "current command (2.26)",
    "F_ty": "belt force on the joint k(r_1 phi_1 - y_J)", "F_f0": "friction at the joint",
    "F_fl": "friction at the tip", "theta": "scheduling parameter (measured x_H)",
    "theta_rate": "scheduling rate (estimated v_H)", "e_x": "head x error x_H,ref - x_H",
    "limit_active": "1 while the drive force limit clamps the command",
    "schedule_clamped": "1 while the measured x_H is clamped to the GS grid border",
    "rate_clamped": "1 while the estimated v_H is clamped to the rate bounds",
}


@dataclass(frozen=True)
class ScenarioMetrics:
    """Result record of one scenario (Tables 4.1-4.4 quantities).

    Attributes
    ----------
    joint, tip, head_y : SettlingResult
        +-10 um settling of y_J, y_T and y_H = W(x_H)^T q (2.20) onto the
        destination r_end, counted from the start of the motion (Section 4.3).
    head_x : SettlingResult or None
        +-10 um settling of the head along the beam onto its destination
        (None for a fixed head).
    peak_error_motion : float
        max |e_J| while the reference moves [m].
    peak_force : float
        max |F_ty|, the belt force on the joint [N].
    peak_command : float
        max |u_K| [N].
    limit_hit : bool
        The drive limit was active at least once.
    limit_samples : int
        Number of samples with the limit active.
    schedule_clamped_samples, rate_clamped_samples : int
        Samples where the measured x_H or estimated v_H lay outside the GS grid
        and were clamped to its border (never extrapolated).
    tip_offset : float
        Mean tip-joint offset y_T - y_J over the last 50 ms of the horizon [m].
    tip_offset_removed : SettlingResult
        Tip settling after subtracting ``tip_offset`` -- the thesis's data
        processing ("tip position usually deviated from joint position by about
        20 um in average ... this offset ... was removed in all position error
        plots", Section 4.1.3). With friction at the tip the model holds such an
        offset (the beam stays bent by up to F_c,tip / k_tip).
    final_error : float
        Mean joint distance to the destination r_end - y_J over the last 50 ms of
        the horizon [m]: where a loop does not settle, whether it is left stuck
        by friction (a steady offset above the +-10 um band) or still moving.
    """

    joint: SettlingResult
    tip: SettlingResult
    head_y: SettlingResult
    head_x: SettlingResult | None
    peak_error_motion: float
    peak_force: float
    peak_command: float
    limit_hit: bool
    limit_samples: int
    schedule_clamped_samples: int
    rate_clamped_samples: int
    tip_offset: float = 0.0
    tip_offset_removed: SettlingResult | None = None
    final_error: float = 0.0

    def as_dict(self) -> dict:
        """Flat dict (ms / um / N) for tables and JSON."""
        def st(s: SettlingResult | None) -> float | None:
            return None if s is None else s.time_ms
        return {
            "joint_settling_ms": st(self.joint), "tip_settling_ms": st(self.tip),
            "head_y_settling_ms": st(self.head_y), "head_x_settling_ms": st(self.head_x),
            "joint_settled": self.joint.settled, "tip_settled": self.tip.settled,
            "peak_error_motion_mm": 1e3 * self.peak_error_motion, "peak_force_N": self.peak_force,
            "peak_command_N": self.peak_command, "limit_hit": self.limit_hit,
            "limit_samples": self.limit_samples, "schedule_clamped_samples": self.schedule_clamped_samples,
            "rate_clamped_samples": self.rate_clamped_samples,
            "tip_offset_um": 1e6 * self.tip_offset,
            "tip_offset_removed_settling_ms": st(self.tip_offset_removed),
            "final_error_um": 1e6 * self.final_error,
        }


@dataclass(frozen=True)
class SimulationResult:
    """Traces and metrics of one simulated scenario.

    Attributes
    ----------
    name : str
        Scenario name.
    controller_id : str
        Controller name ("open-loop" without controller).
    t : ndarray
        Sample times k T [s].
    signals : dict of str -> ndarray
        Named traces at the control rate (see :data:`UNITS`).
    units : dict of str -> str
        Unit of each trace.
    metrics : ScenarioMetrics
        Settling times, peaks, limits.
    warnings : tuple of str
        Warnings raised during the run (also issued as GantryWarning).
    info : dict
        Integration and configuration details (T, n_sub, actuator, friction
        split, wall time, start time ``started_utc_ns``, ...).
    scenario : Scenario
        The scenario that was run.
    deflection : BeamDeflection
        The modal coordinates q(t_k) and the mode shapes along the beam: the
        deflection line W(x)^T q(t_k) (2.8) of every sample.
    """

    name: str
    controller_id: str
    t: np.ndarray
    signals: dict[str, np.ndarray]
    units: dict[str, str]
    metrics: ScenarioMetrics
    warnings: tuple[str, ...]
    info: dict
    scenario: Scenario = field(repr=False)
    deflection: BeamDeflection | None = field(default=None, repr=False)

    def __getitem__(self, name: str) -> np.ndarray:
        try:
            return self.signals[name]
        except KeyError:
            raise KeyError(f"no trace '{name}'; available: {sorted(self.signals)}") from None


def _input_index(inputs: Sequence[str]) -> np.ndarray:
    return np.array([{"r": 0, "e_J": 1, "e_T": 2}[n] for n in inputs], dtype=np.int64)


def _check_head(scenario: Scenario, ctrl, params: GantryParameters) -> list[str]:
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


def simulate(scenario: Scenario, *, params: GantryParameters = PROTOTYPE, kernel: str = "fused") -> SimulationResult:
    """Simulate one scenario of the closed-loop gantry robot.

    Parameters
    ----------
    scenario : Scenario
        What to simulate (profiles, head, controller, actuator model, integration).
    params : GantryParameters, keyword-only
        Robot parameters (Table 2.1, Section 3.2); default the prototype.
    kernel : {"fused", "reference"}, keyword-only
        "fused" (default): the fused numba loop of :mod:`gantry.simulation._kernel`,
        which evaluates W(x_H) inside the loop. "reference": the previous kernel
        (:mod:`gantry.simulation._kernel_reference`, stage tables built in numpy),
        kept to check the fused one against; same trajectories to ~1e-15 relative,
        several times slower.

    Returns
    -------
    SimulationResult
        Traces at the control rate and the metrics record.

    Raises
    ------
    SimulationError
        Horizon shorter than the motion, head outside the beam or the
        controller's scheduling range, head faster than the rate bound,
        divergence.
    ConfigError
        Controller sampling time different from T, bad controller object.
    """
    wall0 = time.perf_counter()
    started_ns = time.time_ns()
    require_one_of("kernel", kernel, KERNELS)
    setup = _setup(scenario, params)
    out, q_out, t_kernel, c_kernel = _run_kernel(setup, kernel)
    sig = _signals(out, setup.head, setup.r_dot, setup.args["mode"])
    metrics = _metrics(sig, setup.t, setup.t_motion, setup.head)
    notes = setup.notes + _clamp_notes(setup.ctrl, sig, metrics)
    for msg in notes:
        warnings.warn(f"scenario '{scenario.name}': {msg}", GantryWarning, stacklevel=2)
    wall = time.perf_counter() - wall0
    info = {**setup.info, "wall_time_s": wall, "kernel_time_s": t_kernel, "kernel_cpu_s": c_kernel,
            "realtime_factor": scenario.horizon / wall if wall > 0 else math.inf, "kernel": kernel,
            "experiment": scenario.experiment, "started_utc_ns": started_ns}
    return SimulationResult(name=scenario.name, controller_id=setup.controller_id, t=setup.t, signals=sig,
                            units={k: UNITS[k] for k in sig}, metrics=metrics, warnings=tuple(notes),
                            info=info, scenario=scenario,
                            deflection=beam_deflection(setup.plant.W, setup.plant.l, q_out))


@dataclass(frozen=True)
class _Setup:
    """One scenario prepared for the y-axis kernel (built by :func:`_setup`).

    ``args`` holds the kernel arguments by name: everything but the head
    trajectory, which each kernel takes in its own form (see :func:`_run_kernel`).
    """

    scenario: Scenario
    plant: PlantArrays
    head: HeadTrajectory
    ctrl: PositionController | None
    controller_id: str
    t: np.ndarray
    r_dot: np.ndarray
    t_motion: float
    notes: list[str]
    args: dict[str, Any]
    info: dict[str, Any]


def _setup(scenario: Scenario, params: GantryParameters) -> _Setup:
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
    notes = _check_head(scenario, ctrl, params)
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
    if scenario.beam_profile is not None:
        r, rdot, _, _ = scenario.beam_profile.evaluate(t)
        r = np.asarray(r, dtype=float)
        rdot = np.asarray(rdot, dtype=float)
        t_motion = float(scenario.beam_profile.duration)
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
    ad, bd0, bd1, ct, dt0, dt1, g = _inner_loop(params, scenario.inner_loop)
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
    q0[0] = y0 / plant.W0[0]
    z0 = np.array([y0 / plant.r_1, 0.0]) if mode == 0 else np.zeros(2)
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
                delay=scenario.delay_samples)
    info = {
        "T": T, "n_sub": n_sub, "h": T / n_sub, "N": scenario.N, "actuator": scenario.actuator,
        "friction_joint_fraction": fs.joint_fraction, "friction_scale": fs.scale,
        "F_c_joint": FcJ, "F_v_joint": FvJ, "F_c_tip": FcT, "F_v_tip": FvT,
        "quantize": scenario.quantize, "force_limit": scenario.force_limit, "F_max": F_max,
        "i_max": i_max, "head": "fixed" if head.fixed else "moving",
        "head_fixed": scenario.head_fixed, "motion_duration": t_motion, "horizon": scenario.horizon,
        "delay_samples": scenario.delay_samples, "inner_loop": scenario.inner_loop.label,
        "inner_loop_prewarp": scenario.inner_loop.prewarp, "head_axis_T": head.T_axis,
    }
    return _Setup(scenario=scenario, plant=plant, head=head, ctrl=ctrl, controller_id=controller_id, t=t,
                  r_dot=rdot, t_motion=t_motion, notes=notes, args=args, info=info)


def _run_kernel(setup: _Setup, kernel: str) -> tuple[np.ndarray, np.ndarray, float, float]:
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


def _clamp_notes(ctrl, sig: dict[str, np.ndarray], metrics: ScenarioMetrics) -> list[str]:
    """Warnings for scheduling samples clamped to the GS grid border."""
    notes: list[str] = []
    if ctrl is None or not ctrl.scheduled:
        return notes
    ga = ctrl.grid_arrays()
    lo_t, hi_t = float(ga.theta[0]), float(ga.theta[-1])
    lo_r, hi_r = float(ga.rate[0]), float(ga.rate[1])
    th_exc = max(0.0, float(np.max(sig["theta"])) - hi_t, lo_t - float(np.min(sig["theta"])))
    r_exc = max(0.0, float(np.max(sig["theta_rate"])) - hi_r, lo_r - float(np.min(sig["theta_rate"])))
    for nm, cnt, exc, unit in (
            (f"measured x_H outside the scheduling grid [{lo_t}, {hi_t}] m", metrics.schedule_clamped_samples,
             th_exc * 1e6, "um"),
            (f"estimated v_H outside the rate bounds [{lo_r}, {hi_r}] m/s", metrics.rate_clamped_samples,
             r_exc, "m/s")):
        if cnt:
            notes.append(f"{nm} at {cnt} samples (by up to {exc:.3g} {unit}); clamped to the grid border "
                         "(not extrapolated).")
    return notes


@lru_cache(maxsize=64)
def _inner_loop(params: GantryParameters, rule: Discretization = Discretization()) -> tuple[float, ...]:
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


def _signals(out: np.ndarray, head: HeadTrajectory, rdot: np.ndarray, mode: int) -> dict[str, np.ndarray]:
    """Named traces from the kernel's output ``out`` (N_CH, n_steps)."""
    c = lambda i: np.ascontiguousarray(out[i])  # noqa: E731
    r = c(K.CH_R)
    s = {
        "t": c(K.CH_T), "r": r, "r_dot": rdot,
        "y_J": c(K.CH_YJ), "y_T": c(K.CH_YT), "y_H": c(K.CH_YH),
        "y_J_meas": c(K.CH_YJM), "y_T_meas": c(K.CH_YTM),
        "e_J": r - out[K.CH_YJ], "e_T": r - out[K.CH_YT], "e_H": r - out[K.CH_YH],
        "v_J": c(K.CH_VJ), "v_T": c(K.CH_VT), "v_J_est": c(K.CH_VJE),
        "u_K": c(K.CH_UK), "u_tilde": c(K.CH_UT), "T_1": c(K.CH_T1), "i_q": c(K.CH_IQ),
        "F_ty": c(K.CH_FTY), "F_f0": c(K.CH_FF0), "F_fl": c(K.CH_FFL),
        "theta": c(K.CH_TH), "theta_rate": c(K.CH_RATE),
        "limit_active": c(K.CH_SAT),
        "x_H": head.x, "x_H_ref": head.x_ref, "x_H_meas": head.x_meas, "v_H": head.v, "v_H_est": head.v_est,
        "e_x": head.x_ref - head.x, "F_tx": head.F_tx, "F_fx": head.F_fx,
    }
    s["phi_1" if mode == 0 else "x_T1"] = c(K.CH_PHI)
    s["schedule_clamped"] = c(K.CH_SCH)
    s["rate_clamped"] = c(K.CH_RCL)
    return s


def _metrics(sig: dict[str, np.ndarray], t: np.ndarray, t_motion: float, head: HeadTrajectory) -> ScenarioMetrics:
    sch = int(np.sum(sig["schedule_clamped"] > 0.5))
    rcl = int(np.sum(sig["rate_clamped"] > 0.5))
    # settling is measured on the distance to the destination (the final
    # reference), from the start of the motion; after the motion this equals
    # the tracking error r(t) - y(t) shown in the thesis's error plots.
    st = lambda e: settling_time(t, e, tol=SETTLING_TOL, t0=0.0)  # noqa: E731
    r_end = sig["r"][-1]
    moving = t <= t_motion + 1e-12
    peak_err = float(np.max(np.abs(sig["e_J"][moving]))) if moving.any() else 0.0
    lim = int(np.sum(sig["limit_active"] > 0.5))
    last = t >= t[-1] - 0.05
    tip_offset = float(np.mean(sig["y_T"][last] - sig["y_J"][last]))
    return ScenarioMetrics(
        joint=st(r_end - sig["y_J"]), tip=st(r_end - sig["y_T"]), head_y=st(r_end - sig["y_H"]),
        head_x=None if head.fixed else st(head.x_ref[-1] - head.x),
        peak_error_motion=peak_err, peak_force=float(np.max(np.abs(sig["F_ty"]))),
        peak_command=float(np.max(np.abs(sig["u_K"]))), limit_hit=lim > 0, limit_samples=lim,
        schedule_clamped_samples=sch, rate_clamped_samples=rcl,
        tip_offset=tip_offset, tip_offset_removed=st(r_end - sig["y_T"] + tip_offset),
        final_error=float(np.mean(r_end - sig["y_J"][last])))


def _simulate_star(args: tuple[Scenario, GantryParameters]) -> SimulationResult:
    scenario, params = args
    return simulate(scenario, params=params)


def simulate_many(scenarios: Iterable[Scenario], *, params: GantryParameters = PROTOTYPE,
                  jobs: int = 1) -> list[SimulationResult]:
    """Simulate several scenarios, in parallel processes when ``jobs > 1``.

    Parameters
    ----------
    scenarios : iterable of Scenario
        The runs; results come back in the same order.
    params : GantryParameters, keyword-only
        Robot parameters shared by all runs.
    jobs : int, keyword-only
        Number of worker processes (concurrent.futures.ProcessPoolExecutor);
        1 runs sequentially in this process.

    Returns
    -------
    list of SimulationResult
    """
    from gantry._validate import require_int_at_least

    jobs = require_int_at_least("jobs", jobs, 1)
    scenarios = list(scenarios)
    if jobs == 1 or len(scenarios) <= 1:
        return [simulate(s, params=params) for s in scenarios]
    with ProcessPoolExecutor(max_workers=min(jobs, len(scenarios))) as pool:
        results = list(pool.map(_simulate_star, [(s, params) for s in scenarios]))
    for res in results:  # warnings raised in the workers are re-issued here
        for msg in res.warnings:
            warnings.warn(f"scenario '{res.name}': {msg}", GantryWarning, stacklevel=2)
    return results
