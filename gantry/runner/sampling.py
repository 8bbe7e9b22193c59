"""The sampling study: sampling time, discretization method and computation delay (docs/sampling.md).

For every controller of the study, sampling time T, method ("zoh" (3.14),
"tustin", "tustin_prewarp"), computation delay (0 or 1 sample) and actuator
model, one simulation of the study's move (default: the 0.5 m smooth move with
the head moving 0.2 -> 0.6 m) and the spectral radius of the loop's linear part
(:mod:`gantry.simulation.linear_loop`) over the frozen head positions of the
move. Consistency at every T:

* the position controller is rediscretized from its stored continuous matrices
  (:func:`gantry.io.controller_store.position_controller`; GS: each of the 2q
  controllers (4.23), then interpolated online by (4.28));
* the inner loop (3.5) is discretized at T by the same method (prewarped at the
  same frequency); with a design synthesized in discrete time it is discretized
  by Tustin, the rule under which it stays stable up to the largest T (0.5 ms
  against 0.2 ms for ZOH, docs/sampling.md);
* the head velocity that schedules the GS controllers is the FIR estimate (3.12)
  at T of the head position sampled at T;
* the plant is integrated with the same internal step h at every T
  (``n_sub = simulation.n_sub * T / 1e-4``), and the head's own servo loop (x-axis,
  gantry's choice, not the thesis's controller) keeps its 10 kHz rate, so that
  the head moves identically at every T and only the y-axis loop changes.

The LTI designs listed under ``discrete_design`` are also synthesized in
discrete time at their T (:mod:`gantry.designs.lti_discrete`; cached like every
design), simulated the same way, and compared on the discrete design plant with
the continuous design discretized by each method (``sampling_designs``).

Results: ``results/<experiment>/sampling/index.json`` (the rows of every run and
the design comparison); the report tables ``sampling``, ``sampling_summary``,
``sampling_limit``, ``sampling_designs`` (:mod:`gantry.runner.tables`) and the
figure ``sampling`` (:mod:`gantry.reports.figures`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from gantry.io.experiment import Experiment
from gantry.io.experiment_designs import DesignSpec
from gantry.io.experiment_studies import SamplingSpec
from gantry.io.results import remove_result, write_json
from gantry.runner.options import RunOptions
from gantry.runner.progress import map_items

#: Methods of the study and the discretization (method, prewarped?) each stands for; "discrete": synthesized at T.
METHODS = {"zoh": ("zoh", False), "tustin": ("tustin", False), "tustin_prewarp": ("tustin", True)}


def discrete_design_id(base: str, T: float) -> str:
    """Id of the discrete-time design of ``base`` at T, e.g. ``LTI-discrete-1ms``."""
    return f"{base}-discrete-{T * 1e3:g}ms"


def study_designs(exp: Experiment) -> list[DesignSpec]:
    """The designs the sampling study adds: each ``discrete_design`` LTI design synthesized at each of its T."""
    sp = exp.sampling
    if sp is None or sp.discrete_design is None:
        return []
    specs = {d.id: d for d in exp.designs}
    out = []
    for base in sp.discrete_design.designs:
        for T in sp.discrete_design.T:
            d = specs[base]
            out.append(d.model_copy(update={
                "id": discrete_design_id(base, T),
                "discretization": d.discretization.model_copy(update={"T": float(T)}),
                "synthesis": d.synthesis.model_copy(update={"domain": "discrete"})}))
    return out


def study_experiment(exp: Experiment) -> Experiment | None:
    """An experiment holding only the study's added designs (for the design stage), or None."""
    designs = study_designs(exp)
    if not designs:
        return None
    return exp.model_copy(update={"designs": designs, "scenarios": [], "sweeps": [], "sampling": None,
                                  "tables": [], "figures": []})


def prewarp_frequency(exp: Experiment) -> float:
    """The prewarping frequency [rad/s]: first bending frequency of the simulation beam at ``prewarp_x_H``."""
    from gantry.model.beam import lpv_beam

    return float(lpv_beam(exp.model.parameters(), exp.model.n_modes).bending_frequencies(exp.sampling.prewarp_x_H)[0])


@dataclass(frozen=True)
class SamplingJob:
    """One controller at one T and method, with the (delay, actuator) variants to run (picklable)."""

    controller: str
    base: str                   # the design a discrete design was made from (else the controller itself)
    design_type: str
    design_dir: str
    T: float
    method: str                 # "zoh", "tustin", "tustin_prewarp" or "discrete"
    prewarp: float | None
    variants: tuple[tuple[int, str], ...]
    profile: Any
    head_profile: Any
    head_fixed: float | None
    x_H_check: tuple[float, ...]
    horizon: float
    params: Any                 # simulation parameters with sensors.T = T
    n_sub: int
    N: int
    friction_joint_fraction: float
    quantize: bool
    T_head: float               # sampling time of the head's servo loop (the simulation's T = 1e-4 s)


def _motion(sp: SamplingSpec, params) -> tuple[Any, Any, float | None, tuple[float, ...]]:
    """(beam profile, head profile, fixed head, frozen head positions of the stability check)."""
    from gantry.io.motion_specs import beam_profile, head_case

    sc = sp.scenario()
    prof, dist_mm, _ = beam_profile(sp.profile, params)
    hp, hx, _ = head_case(sc, sp.head, dist_mm)
    if hx is not None:
        xs = (float(hx),)
    else:
        lo, hi = sorted((float(hp.start), float(hp.start + hp.distance)))
        xs = tuple(float(x) for x in np.linspace(lo, hi, sp.stability_points))
    return prof, hp, hx, xs


def build_sampling_jobs(exp: Experiment, opts: RunOptions) -> list[SamplingJob]:
    """Expand the study into jobs (the designs, including the discrete ones, must be in the cache)."""
    from gantry.io.controller_store import load_design
    from gantry.runner.designs import design_dirs
    from gantry.runner.scenarios import simulation_parameters

    sp = exp.sampling
    params = exp.model.parameters()
    sim = exp.simulation
    sim_params = simulation_parameters(params, sim.friction_model)
    T0 = float(params.sensors.T)
    dirs = design_dirs(exp, opts, params)
    extra = study_experiment(exp)
    if extra is not None:
        dirs.update(design_dirs(extra, opts, params))
    controllers = [d.id for d in exp.designs] if sp.controllers == "all" else list(sp.controllers)
    types = {d.id: d.type for d in exp.designs}
    wp = prewarp_frequency(exp) if "tustin_prewarp" in sp.methods else None
    prof, hp, hx, xs = _motion(sp, params)
    variants = tuple((int(d), a) for a in sp.actuators for d in sp.delay_samples)
    jobs = []

    def job(cid: str, dtype: str, T: float, method: str, prewarp: float | None,
            design: str | None = None) -> SamplingJob:
        R = int(round(T / T0))
        return SamplingJob(controller=cid, base=design or cid, design_type=dtype, design_dir=str(dirs[cid]),
                           T=float(T), method=method, prewarp=prewarp, variants=variants, profile=prof,
                           head_profile=hp, head_fixed=hx, x_H_check=xs, horizon=sp.horizon,
                           params=replace(sim_params, sensors=replace(sim_params.sensors, T=float(T))),
                           n_sub=sim.n_sub * R,
                           N=exp.model.n_modes, friction_joint_fraction=sim.friction_joint_fraction,
                           quantize=sim.quantize, T_head=T0)

    for cid in controllers:
        load_design(dirs[cid])  # present and intact (designed by the design stage)
        for T in sp.T:
            for m in sp.methods:
                jobs.append(job(cid, types[cid], T, m, wp if METHODS[m][1] else None))
    for base in ([] if sp.discrete_design is None else sp.discrete_design.designs):
        for T in sp.discrete_design.T:
            jobs.append(job(discrete_design_id(base, T), "LTI (discrete)", T, "discrete", None, design=base))
    return jobs


def _controller(job: SamplingJob):
    from gantry.io.controller_store import load_design, position_controller

    stored = load_design(job.design_dir)
    if job.method == "discrete":
        return position_controller(stored, method="disc", name=job.controller)
    method = METHODS[job.method][0]
    return position_controller(stored, method=method, name=job.controller, T=job.T, prewarp=job.prewarp)


def _inner_rule(job: SamplingJob):
    from gantry.controllers.discretize import Discretization

    if job.method == "discrete":
        return Discretization("tustin")   # the inner loop of a discrete design: the rule stable up to the largest T
    return Discretization(METHODS[job.method][0], job.prewarp)


def run_sampling_job(job: SamplingJob) -> list[dict[str, Any]]:
    """Simulate one controller at one T and method for each (delay, actuator) variant; return the rows."""
    import time
    import warnings

    from gantry.errors import SimulationError
    from gantry.simulation import FrictionSplit, HeadAxis, Scenario, simulate
    from gantry.simulation.linear_loop import loop_stability

    ctrl = _controller(job)
    rule = _inner_rule(job)
    if getattr(ctrl, "scheduled", False):
        def at(x: float):
            return ctrl.matrices(x, 0.0)
    else:
        def at(x: float):
            return (ctrl.A, ctrl.B, ctrl.C, ctrl.D)
    rows = []
    for delay, actuator in job.variants:
        rid = f"{job.controller}-T{job.T * 1e6:g}us-{job.method}-d{delay}-{actuator}"
        t0 = time.perf_counter()
        stab = loop_stability(at, ctrl.inputs, x_H=job.x_H_check, T=job.T, params=job.params, N=job.N,
                              actuator=actuator, inner_loop=rule, delay_samples=delay)
        sc = Scenario(name=rid, beam_profile=job.profile, horizon=job.horizon, controller=ctrl,
                      head_profile=job.head_profile, head_fixed=job.head_fixed, actuator=actuator,
                      friction=FrictionSplit(joint_fraction=job.friction_joint_fraction),
                      head_axis=HeadAxis(T=job.T_head), n_sub=job.n_sub, N=job.N, quantize=job.quantize,
                      delay_samples=delay, inner_loop=rule)
        row: dict[str, Any] = {"id": rid, "controller": job.controller, "design": job.base, "type": job.design_type,
                               "T_ms": job.T * 1e3, "method": job.method, "delay_samples": delay,
                               "actuator": actuator, "prewarp_rad_s": job.prewarp,
                               "rho": stab.max_spectral_radius, "rho_worst_x_H": stab.worst_x_H,
                               "linear_stable": stab.stable, "n_sub": job.n_sub}
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")   # clamped scheduling samples etc.: counted in the metrics
                res = simulate(sc, params=job.params)
        except SimulationError as exc:
            row.update({"status": "diverged", "error": str(exc)})
        else:
            m = res.metrics
            st = lambda s: s.time_ms if s is not None and s.settled else None  # noqa: E731
            row.update({"joint_ms": st(m.joint), "tip_ms": st(m.tip_offset_removed), "tip_raw_ms": st(m.tip),
                        "head_y_ms": st(m.head_y), "head_x_ms": st(m.head_x),
                        "peak_error_mm": 1e3 * m.peak_error_motion, "peak_command_N": m.peak_command,
                        "limit_samples": m.limit_samples})
            settled = m.joint.settled and m.tip_offset_removed is not None and m.tip_offset_removed.settled
            row["status"] = "settled" if settled else ("unstable" if not stab.stable else "not settled")
        row["result"] = result_text(row)
        row["wall_time_s"] = round(time.perf_counter() - t0, 3)
        rows.append(row)
    return rows


def result_text(row: dict[str, Any]) -> str:
    """The cell of a run: ``settled`` or what went wrong, with the spectral radius."""
    rho = row.get("rho")
    tail = f" (rho = {rho:.4f})" if rho is not None else ""
    return {"settled": "settled", "not settled": "not settled" + tail, "unstable": "unstable" + tail,
            "diverged": "unstable, diverged" + tail}[row["status"]]


def design_comparison(exp: Experiment, opts: RunOptions) -> list[dict[str, Any]]:
    """Per discrete design: its certified gamma beside the discrete closed-loop L2 gain, on the same discrete design
    plant (:func:`gantry.designs.lti_discrete.final_loop_norm`), of the implemented final controllers: the discrete
    design's, and the continuous design's discretized by each method at the same T.

    Raises
    ------
    VerificationError
        If the discrete design's norm evaluated this way differs from its verified norm (same loop, two
        computations) by more than 0.1 %.
    """
    from gantry.controllers.discretize import discretize_matrices
    from gantry.designs.figure_4_1 import READINGS
    from gantry.designs.lti_discrete import discrete_lti_plant, final_loop_norm
    from gantry.errors import VerificationError
    from gantry.io.controller_store import load_design
    from gantry.runner.designs import design_dirs

    extra = study_experiment(exp)
    if extra is None:
        return []
    params = exp.model.parameters()
    dirs = design_dirs(exp, opts, params)
    ddirs = design_dirs(extra, opts, params)
    specs = {d.id: d for d in exp.designs}
    wp = prewarp_frequency(exp)
    rows = []
    for base in exp.sampling.discrete_design.designs:
        spec = specs[base]
        cont = load_design(dirs[base])
        w = {k: v for k, v in spec.weights.model_dump().items() if v is not None and k != "W_z1_mix"}
        for T in exp.sampling.discrete_design.T:
            did = discrete_design_id(base, T)
            disc = load_design(ddirs[did])
            Pe, _ = discrete_lti_plant(params, T=T, x_H=spec.x_H, reading=READINGS[spec.reading], measurement="e_J",
                                       **w)
            norm_d, rho_d = final_loop_norm(Pe, disc.matrices("disc"), T=T)
            ref = disc.record.get("verified_norm")
            if ref is None or not abs(norm_d - ref) <= 1e-3 * ref:
                raise VerificationError(f"sampling study: the closed-loop norm of {did} on the design plant, "
                                        f"{norm_d:.6g}, differs from its verified norm {ref!r}.")
            row: dict[str, Any] = {"design": base, "T_ms": T * 1e3, "gamma_continuous": cont.record.get("gamma"),
                                   "gamma_discrete": disc.record.get("gamma"), "norm_discrete_design": norm_d,
                                   "rho_discrete_design": rho_d}
            for m, (method, pw) in METHODS.items():
                if pw and not wp * T < math.pi:
                    row[f"norm_{m}"], row[f"rho_{m}"] = None, None
                    continue
                Kd = discretize_matrices(*cont.matrices("cont"), T, method=method, prewarp=wp if pw else None)
                norm, rho = final_loop_norm(Pe, Kd, T=T)
                row[f"norm_{m}"] = norm if math.isfinite(norm) else None
                row[f"rho_{m}"] = rho
            rows.append(row)
    return rows


def design_study(exp: Experiment, opts: RunOptions) -> list[str]:
    """Design (or load from the cache) the study's discrete designs; copy them to ``sampling/designs/``."""
    from gantry.io.controller_store import copy_design
    from gantry.io.results import inside
    from gantry.runner.designs import design_dirs, design_work, run_design_work

    extra = study_experiment(exp)
    if extra is None:
        return []
    run_design_work(design_work([extra], opts), opts)
    out = opts.out_dir(exp.name) / "sampling" / "designs"
    dirs = design_dirs(extra, opts)
    for d in extra.designs:
        copy_design(dirs[d.id], inside(out, d.id))
    return [d.id for d in extra.designs]


def run_sampling(exp: Experiment, opts: RunOptions) -> dict[str, Any]:
    """Run the sampling study of ``exp``; write ``sampling/index.json``.

    The experiment's designs must be in the cache; the study's discrete designs are
    designed (or loaded) here. The index is removed first and written last (an
    interrupted study leaves none).
    """
    from gantry.runner.scenarios import compile_kernels

    index = opts.out_dir(exp.name) / "sampling" / "index.json"
    remove_result(index)
    design_study(exp, opts)
    jobs = build_sampling_jobs(exp, opts)
    if opts.jobs > 1 and len(jobs) > 1 and opts.executor == "local":
        compile_kernels()
    n_runs = sum(len(j.variants) for j in jobs)
    parts = map_items(opts, run_sampling_job, jobs, f"sampling study: {n_runs} runs")
    rows = [r for part in parts for r in part]
    comparison = design_comparison(exp, opts)
    prewarp = prewarp_frequency(exp) if "tustin_prewarp" in exp.sampling.methods else None
    write_json(index, {"study": exp.sampling.model_dump(mode="json"), "prewarp_rad_s": prewarp,
                       "rows": rows, "designs": comparison})
    return {"runs": len(rows), "index": str(index)}
