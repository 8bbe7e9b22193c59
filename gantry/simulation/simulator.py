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

Modules: :mod:`~gantry.simulation.kernel_setup` (validation, the x-axis, the
kernel inputs, the kernel run), :mod:`~gantry.simulation.result` (named traces,
metrics); this module holds :func:`simulate` and :func:`simulate_many`.
"""

from __future__ import annotations

import math
import time
import warnings
from concurrent.futures import ProcessPoolExecutor
from typing import Iterable

from gantry._validate import require_one_of
from gantry.errors import GantryWarning
from gantry.params import PROTOTYPE, GantryParameters
from gantry.simulation.kernel_setup import prepare_scenario, run_kernel
from gantry.simulation.result import UNITS, SimulationResult, clamp_notes, named_signals, scenario_metrics
from gantry.simulation.deflection import beam_deflection
from gantry.simulation.scenario import Scenario

__all__ = ["KERNELS", "simulate", "simulate_many"]


#: the y-axis kernels (:func:`simulate`'s ``kernel``)
KERNELS = ("fused", "reference")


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
    setup = prepare_scenario(scenario, params)
    out, q_out, t_kernel, c_kernel = run_kernel(setup, kernel)
    sig = named_signals(out, setup.head, setup.r_dot, setup.args["mode"])
    metrics = scenario_metrics(sig, setup.t, setup.t_motion, setup.head, t_start=setup.t_start)
    notes = setup.notes + clamp_notes(setup.ctrl, sig, metrics)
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
