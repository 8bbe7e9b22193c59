"""``gantry simulate``: expand the experiment's scenario specs and run them.

Each scenario spec expands to (controller x beam profile x head case) runs.
Scenario ids read ``<controller>-<distance>mm-<type>-<head>``, e.g.
``LTI-500mm-smooth-moving`` or ``GS2-500mm-bang-bang-0.4``. The profiles and
head cases are those of :mod:`gantry.io.motion_specs` (checked when the
experiment loads).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from gantry.errors import ConfigError
from gantry.io.controller_store import load_design, position_controller
from gantry.io.experiment import Experiment
from gantry.io.motion_specs import beam_profile, head_case, scenario_id
from gantry.io.results import check_replaceable, inside, remove_result, write_json
from gantry.runner.options import RunOptions
from gantry.runner.progress import map_items


@dataclass(frozen=True)
class ScenarioJob:
    """One run: everything a worker process needs (picklable)."""

    id: str
    controller_id: str
    tables: tuple[str, ...]
    distance_mm: float
    profile_type: str
    head: str
    scenario: Any            # gantry.simulation.scenario.Scenario
    params: Any              # GantryParameters
    out_dir: str
    mcap: bool
    metadata: dict[str, Any]
    #: wall-clock time of simulation time 0 in the MCAP log [ns since the Unix epoch]: the start of the
    #: simulate stage, shared by the scenarios of one run so that their logs line up in Foxglove
    log_time_origin_ns: int | None = None


#: Slope of the saturated sign function of (2.16) for ``friction_model: stiction`` [s/m]: with the
#: simulator's implicit friction stage this is Coulomb stiction (creep below 1e-8 m/s at 40 N).
STICTION_SAT_SLOPE = 1.0e8


def simulation_parameters(params, friction_model: str):
    """The parameters the simulator gets: ``friction_model`` "stiction" sets sat_slope = STICTION_SAT_SLOPE."""
    if friction_model == "thesis":
        return params
    return replace(params, friction=replace(params.friction, sat_slope=STICTION_SAT_SLOPE))


def runner_scenario(name: str, beam_profile: Any, horizon: float, controller: Any, *, head_profile: Any = None,
                    head_fixed: float | None = None, simulation: Any = None, n_modes: int = 5,
                    experiment: str = "") -> Any:
    """The :class:`~gantry.simulation.scenario.Scenario` of one run with an experiment's simulation settings.

    The one place a run's scenario is made: ``gantry simulate`` builds every job with it, and
    ``gantry.scenario`` is this function, so that a script gets the CLI's number (issue 27: the API's
    Scenario defaulted to all friction at the joint and n_sub = 2, the runner to half/half and n_sub = 4).
    ``simulation`` is the experiment's ``simulation:`` section (:class:`gantry.io.experiment_scenarios.
    SimulationSpec`; default: its defaults), ``n_modes`` its ``model.n_modes``.
    """
    from gantry.io.experiment_scenarios import SimulationSpec
    from gantry.simulation.scenario import FrictionSplit, ModelTerms, Scenario

    sim = simulation if simulation is not None else SimulationSpec()
    mt = sim.model_terms
    T = float(getattr(controller, "T", 1e-4) or 1e-4)
    return Scenario(name=name, beam_profile=beam_profile, horizon=horizon, controller=controller,
                    head_profile=head_profile, head_fixed=head_fixed, actuator=sim.actuator,
                    friction=FrictionSplit(joint_fraction=sim.friction_joint_fraction),
                    n_sub=sim.n_sub, N=n_modes, quantize=sim.quantize,
                    log_decimation=max(1, int(round(1.0 / (sim.log_rate_hz * T)))),
                    experiment=experiment, delay_samples=sim.delay_samples,
                    model_terms=ModelTerms(current_loop_tau=mt.current_loop_tau_ms * 1e-3,
                                           belt_stiffness_change=mt.belt_stiffness_change,
                                           joint_clearance=mt.joint_clearance_um * 1e-6))


def build_jobs(exp: Experiment, opts: RunOptions) -> list[ScenarioJob]:
    """Expand the experiment's scenario specs into jobs (designs must exist in the cache)."""
    from gantry.provenance import provenance
    from gantry.runner.designs import design_dirs

    params = exp.model.parameters()
    dirs = design_dirs(exp, opts, params)
    sim_params = simulation_parameters(params, exp.simulation.friction_model)
    specs = {d.id: d for d in exp.designs}
    out = opts.out_dir(exp.name) / "scenarios"
    prov = provenance(experiment=exp.name)
    run_start_ns = time.time_ns()
    by_id: dict[str, ScenarioJob] = {}
    sim = exp.simulation
    for spec in exp.scenarios:
        ctrl_ids = list(specs) if spec.controllers == "all" else spec.controllers
        for cid in ctrl_ids:
            stored = load_design(dirs[cid])
            method = "disc" if stored.kind == "LTI-discrete" else specs[cid].discretization.method
            ctrl = position_controller(stored, method=method, name=cid)
            for p in spec.profiles:
                prof, dist_mm, kind = beam_profile(p, params)
                for case in spec.heads:
                    hp, hx, label = head_case(spec, case, dist_mm)
                    sid = scenario_id(cid, dist_mm, kind, label)
                    inside(out, f"{sid}.json")  # a safe file name inside the results root (checked at load)
                    _not_a_users_file(out, sid)
                    scen = runner_scenario(sid, prof, spec.horizon, ctrl, head_profile=hp, head_fixed=hx,
                                           simulation=sim, n_modes=exp.model.n_modes, experiment=exp.name)
                    meta = {"experiment": exp.name, "scenario": sid, "controller_id": cid,
                            "controller_record": str(dirs[cid] / "record.json"),
                            "git_commit": prov["git_commit"], **{f"version.{k}": v for k, v in prov["versions"].items()}}
                    table = (spec.table,) if spec.table else ()
                    if sid in by_id:
                        # the same run listed by two tables (e.g. the 0.5 m moving-head move of Tables 4.1
                        # and 4.3): simulate it once and report it in both, if the settings agree
                        prev = by_id[sid]
                        if prev.scenario.horizon != scen.horizon:
                            raise ConfigError(f"experiment {exp.name}: scenario {sid} appears twice with different "
                                              f"horizons ({prev.scenario.horizon} s, {scen.horizon} s).")
                        by_id[sid] = replace(prev, tables=prev.tables + tuple(t for t in table if t not in prev.tables))
                        continue
                    by_id[sid] = ScenarioJob(sid, cid, table, dist_mm, kind, label, scen, sim_params, str(out),
                                             sim.mcap, meta, run_start_ns)
    return list(by_id.values())


def _not_a_users_file(out: Path, sid: str) -> None:
    """Refuse, before any run, to replace a file at a run's output path that gantry did not write (issue 25:
    a user's file where an MCAP log goes was replaced without a word); the writer checks again."""
    for suffix in (".mcap", ".json", ".traces.npz"):
        check_replaceable(out / f"{sid}{suffix}")


def _run_job(job: ScenarioJob) -> dict[str, Any]:
    """Simulate one job, write its MCAP log and JSON summary; return the summary row."""
    from gantry.runner.sim_adapter import simulate_job

    return simulate_job(job)


def compile_kernels() -> None:
    """Compile the numba kernels of the simulation in this process, or load them from numba's cache.

    The first call in a fresh environment compiles them (~13 s) into numba's on-disk cache; every
    later process loads them from there (~0.5 s). Called before parallel workers start, so that they
    load the cache instead of each compiling the kernels at the same time.
    """
    from gantry.io.mcap_log import encode_mcap
    from gantry.motion.profile import head_profile, thesis_profile
    from gantry.simulation import Scenario, simulate
    from gantry.simulation.baseline import baseline_pid

    sc = Scenario(name="compile-kernels", beam_profile=thesis_profile(10, "smooth"), horizon=0.08,
                  controller=baseline_pid(), head_profile=head_profile(x_start=0.2, x_end=0.21))
    encode_mcap(simulate(sc))     # the log's encoders too; nothing is written


def run_scenarios(exp: Experiment, opts: RunOptions) -> list[dict[str, Any]]:
    """Run every scenario of ``exp`` (in parallel with ``opts.jobs``); write ``scenarios/index.json``.

    The index is removed first and written last: after an interruption there is no index, and a
    rerun simulates every scenario again (their files are each written atomically).
    """
    index = opts.out_dir(exp.name) / "scenarios" / "index.json"
    remove_result(index)   # written again only when every scenario has run
    jobs = build_jobs(exp, opts)
    if not jobs:
        return []
    if opts.jobs > 1 and len(jobs) > 1 and opts.executor == "local":
        compile_kernels()
    rows = map_items(opts, _run_job, jobs, f"simulating {len(jobs)} scenarios")
    if exp.simulation.ensemble is not None:
        from gantry.runner.ensembles import run_ensembles

        rows = run_ensembles(exp, opts, jobs, rows)
        for job, row in zip(jobs, rows, strict=True):     # the run's summary with its ensemble
            write_json(Path(job.out_dir) / f"{job.id}.json", row)
    write_json(index, rows)
    return rows
