"""Checks of an experiment beyond its schema, run when it loads, before any design runs.

:func:`check_experiment` finds everything that can be known without
designing, and reports it with the file, line and field
(docs/reliability.md, "What is validated where"):

* design ids are unique; scenarios and sweeps name designs that exist;
* the model overrides resolve to valid parameters (Table 2.1 records);
* designs: the weights the design type uses (:data:`~gantry.io.experiment_designs.WEIGHTS_USED`),
  GS weights > 0, an LTI x_H on the beam, GS grids on the beam, a
  reading the GS designs support, a sampling time equal to the simulation's
  when a scenario uses the design;
* scenarios: every beam profile can be built, asks the drive for at most
  :data:`~gantry.io.limits.PROFILE_FORCE_FACTOR` F_max (rigid-body force
  (3.15)) and fits the horizon; every head position and moving-head profile
  stays on the beam, inside a GS controller's scheduling range and under its
  rate bound; scenario ids are safe file names; at most
  :data:`~gantry.io.limits.SCENARIO_RUNS_MAX` runs;
* sweeps: the parameter paths exist and every value gives an experiment that
  passes all of the above;
* the sampling study: its controllers and discrete designs exist (the latter
  LTI), every T is a multiple of the simulation's T = 1e-4 s (the head's servo
  loop keeps that rate, docs/sampling.md), the prewarping frequency lies below
  the Nyquist frequency pi/T of every T, the profile and head motion are
  feasible as for scenarios, and the study's runs stay within
  :data:`~gantry.io.limits.SCENARIO_RUNS_MAX`; the "sampling" tables and figure
  need a study.
* the tuning study (``tune:``, :mod:`gantry.io.tune_spec`): its design exists, the tuned weights are
  used by that design type, the tuned id is new, and the tuned design at both ends of every range
  passes the design checks above; its runs pass the scenario checks (as a scenario of the tuned design).
"""

from __future__ import annotations

import json
import math
import re
from typing import Any, Callable

from pydantic import ValidationError

from gantry.errors import GantryError
from gantry.io import limits as L
from gantry.io.experiment import Experiment, validation_problems
from gantry.io.experiment_designs import GS_READINGS, WEIGHTS_USED, DesignSpec
from gantry.io.experiment_fields import safe_name_error
from gantry.io.experiment_scenarios import OptimalProfile, ScenarioSpec
from gantry.io.experiment_studies import SweepSpec
from gantry.io.locations import Issues, Source
from gantry.io.motion_specs import beam_profile, head_case, scenario_id
from gantry.io.sweep_values import derived_data, sweep_base, validate_derived

Add = Callable[[tuple[Any, ...], str], None]


def _default(name: str) -> Any:
    """The schema default of a DesignSpec field."""
    return DesignSpec.model_fields[name].get_default(call_default_factory=True)


def check_experiment(exp: Experiment, source: Source) -> None:
    """Raise one ConfigError listing every problem of ``exp`` (module docstring); return None if there is none."""
    issues = Issues(source)
    _check(exp, issues.add)
    for s, sweep in enumerate(exp.sweeps):
        _check_sweep(exp, s, sweep, issues.add)
    issues.raise_if_any()


def _fmt_loc(loc: tuple[Any, ...]) -> str:
    return ".".join(str(p) for p in loc)


def _check(exp: Experiment, add: Add) -> None:
    specs: dict[str, int] = {}
    for k, d in enumerate(exp.designs):
        if d.id in specs:
            add(("designs", k, "id"), f"design id {d.id!r} is used twice (also designs.{specs[d.id]}); ids must be "
                                      "unique")
        specs.setdefault(d.id, k)
    params = _parameters(exp, add)
    if params is None:
        return
    simulated = {c for sc in exp.scenarios for c in (specs if sc.controllers == "all" else sc.controllers)}
    for k, d in enumerate(exp.designs):
        _check_design(("designs", k), d, params, add, simulated=d.id in simulated)
    _check_scenarios(exp, params, add)
    _check_sampling(exp, params, add)
    _check_tune(exp, params, add)


def _parameters(exp: Experiment, add: Add):
    """The resolved model parameters, or None after reporting why they do not resolve."""
    beam = exp.model.beam
    for pct, absolute in (("beam_mass_pct", "rho_A"), ("I_z_pct", "I_z")):
        if getattr(beam, pct) is not None and getattr(beam, absolute) is not None:
            add(("model", "beam", pct), f"give either {pct} or {absolute}, not both ({absolute} would win silently)")
    try:
        return exp.model.parameters()
    except GantryError as exc:
        m = re.search(r"The '(\w+)' parameter", str(exc))
        loc: tuple[Any, ...] = ("model",)
        for section in ("beam", "head", "transmission", "friction", "inner_loop"):
            if m and m.group(1) in getattr(exp.model, section).model_fields_set:
                loc = ("model", section, m.group(1))
        add(loc, str(exc))
        return None


def _on_beam(x: float, l: float) -> bool:
    return 0.0 <= x <= l


def _check_design(loc: tuple[Any, ...], d: DesignSpec, params, add: Add, *, simulated: bool) -> None:
    l = params.beam.l
    used = WEIGHTS_USED[d.type]
    given = {k for k, v in d.weights.model_dump().items() if v is not None}
    for name in sorted(given - used):
        add(loc + ("weights", name), f"not used by {d.type} designs; allowed for {d.type}: {sorted(used)}")
    if d.synthesis.domain == "discrete" and d.type != "LTI":
        add(loc + ("synthesis", "domain"), f"only LTI designs can be synthesized in discrete time; this design is "
                                           f"{d.type}")
    if d.type == "LTI":
        if not _on_beam(d.x_H, l):
            add(loc + ("x_H",), f"must lie on the beam [0, {l:g}] m (model.beam.l); got {d.x_H!r}")
        for name in ("design_grid", "rate_bounds", "controller_grid", "parameter_dependence", "d2", "design_modes"):
            if getattr(d, name) != _default(name):
                add(loc + (name,), "only used by GS designs (this design is LTI)")
        for name in ("feasibility_radius", "gamma_search", "basis", "dhat_free", "bisection_rtol", "special_cases",
                     "region_steps", "rebalance_iter"):
            if getattr(d.synthesis, name) is not None:
                add(loc + ("synthesis", name), "only used by GS designs (this design is LTI)")
    else:
        if d.synthesis.gamma_search != "bisection":
            for name in ("bisection_rtol", "special_cases", "region_steps"):
                if getattr(d.synthesis, name) is not None:
                    add(loc + ("synthesis", name), "only used by the bisection search (synthesis.gamma_search: "
                                                   "bisection); the default search is backoff")
        for name in ("W_d1", "W_d2", "W_z3"):
            if getattr(d.weights, name) == 0:
                add(loc + ("weights", name), f"must be > 0 for {d.type} designs; got 0")
        if d.reading not in GS_READINGS:
            add(loc + ("reading",), f"reading {d.reading!r} is not available for GS designs; allowed: "
                                    f"{sorted(GS_READINGS)}")
        if d.x_H != _default("x_H"):
            add(loc + ("x_H",), "only used by LTI designs (GS designs are scheduled on x_H)")
        if d.type != "GS3" and d.d2 != _default("d2"):
            add(loc + ("d2",), "only used by GS3 designs (the others measure one position)")
        for i, x in enumerate(d.design_grid or ()):
            if not _on_beam(x, l):
                add(loc + ("design_grid", i), f"must lie on the beam [0, {l:g}] m; got {x!r}")
        g = d.controller_grid
        for name in ("start", "stop"):
            if not _on_beam(getattr(g, name), l):
                add(loc + ("controller_grid", name), f"must lie on the beam [0, {l:g}] m; got {getattr(g, name)!r}")
        if d.design_grid and (g.start < d.design_grid[0] or g.stop > d.design_grid[-1]):
            add(loc + ("controller_grid",), f"[{g.start:g}, {g.stop:g}] m must lie within the design grid "
                                            f"[{d.design_grid[0]:g}, {d.design_grid[-1]:g}] m (no extrapolation)")
    T = params.sensors.T
    if simulated and not math.isclose(d.discretization.T, T, rel_tol=1e-9):
        add(loc + ("discretization", "T"), f"must equal the simulation's sampling time {T:g} s (params.sensors.T), "
                                           f"since a scenario uses this design; got {d.discretization.T!r}")


def _scheduling(d: DesignSpec) -> tuple[float, float] | None:
    """The x_H range a design's controller is defined on (None: LTI, anywhere)."""
    return None if d.type == "LTI" else (d.controller_grid.start, d.controller_grid.stop)


def _check_drive(loc: tuple[Any, ...], p: Any, prof: Any, params, add: Add) -> None:
    """The rigid-body force (3.15) the beam profile asks for, against the drive limit."""
    F_max = params.transmission.F_max
    M, F_v, F_c = params.total_mass, params.friction.F_v, params.friction.F_c
    if isinstance(p, OptimalProfile):
        if p.F_max > F_max:
            add(loc + ("F_max",), f"must be <= the drive's F_max = {F_max:g} N (model.transmission.F_max); "
                                  f"got {p.F_max!r}")
        return
    force = M * prof.peak_acceleration + F_v * prof.peak_velocity + F_c
    if force > L.PROFILE_FORCE_FACTOR * F_max:
        add(loc, f"the profile asks the drive for {force:.0f} N (rigid-body force (3.15) M a + F_v v + F_c), more "
                 f"than {L.PROFILE_FORCE_FACTOR:g} x F_max = {L.PROFILE_FORCE_FACTOR * F_max:.0f} N: the beam "
                 "cannot follow it; lower a_max or v_max")


def _spelled(v: Any) -> str:
    """A spec as text (what a run's content is compared by)."""
    dump = v.model_dump(mode="json") if hasattr(v, "model_dump") else v
    return json.dumps(dump, sort_keys=True, default=str)


def _profiles(loc: tuple[Any, ...], sc: ScenarioSpec, params, add: Add) -> list[tuple[float, str, str]]:
    """(distance in mm, kind, the profile as given) of the scenario's feasible beam profiles; the others are
    reported."""
    out = []
    for i, p in enumerate(sc.profiles):
        ploc = loc + ("profiles", i)
        if isinstance(p, OptimalProfile) and p.F_max <= params.friction.F_c:
            add(ploc + ("F_max",), f"must exceed the Coulomb friction F_c = {params.friction.F_c:g} N, or no motion "
                                   f"is possible; got {p.F_max!r}")
            continue
        try:
            prof, dist_mm, kind = beam_profile(p, params)
            duration = float(prof.duration)
        except (GantryError, ArithmeticError, ValueError) as exc:
            add(ploc, f"no such profile: {exc}")
            continue
        if not math.isfinite(duration):
            add(ploc, "the profile's duration is not finite")
            continue
        _check_drive(ploc, p, prof, params, add)
        if duration > sc.horizon:
            add(loc + ("horizon",), f"must cover the motion: profiles.{i} lasts {duration:.4f} s; got {sc.horizon!r}")
        out.append((dist_mm, kind, _spelled(p)))
    return out


def _check_head(loc: tuple[Any, ...], hloc: tuple[Any, ...], sc: ScenarioSpec, hp: Any, hx: float | None,
                designs: list[DesignSpec], l: float, add: Add) -> None:
    """Head positions on the beam and inside every GS controller's scheduling range and rate bound."""
    if hx is not None:
        lo = hi = hx
        where, what = hloc, f"head position {hx:g} m"
    else:
        lo, hi = sorted((float(hp.start), float(hp.start + hp.distance)))
        where = loc + ("head_profile",) if sc.head_profile is not None else loc + ("head_start",)
        what = f"the moving head (from {hp.start:g} m to {hp.start + hp.distance:g} m)"
        if float(hp.duration) > sc.horizon:
            add(loc + ("horizon",), f"must cover the head motion, which lasts {float(hp.duration):.4f} s; "
                                    f"got {sc.horizon!r}")
    if not (_on_beam(lo, l) and _on_beam(hi, l)):
        add(where, f"{what} must stay on the beam [0, {l:g}] m")
        return
    for d in designs:
        rng = _scheduling(d)
        if rng is None:
            continue
        if lo < rng[0] - 1e-9 or hi > rng[1] + 1e-9:
            add(where, f"{what} must stay within the scheduling range [{rng[0]:g}, {rng[1]:g}] m of {d.type} design "
                       f"{d.id!r} (its controller_grid; no extrapolation)")
        if hp is not None:
            rb = max(abs(r) for r in d.rate_bounds)
            if hp.peak_velocity > rb * (1 + 1e-9):
                add(loc + ("head_profile",) if sc.head_profile is not None else hloc, f"the head velocity {hp.peak_velocity:.4g} m/s exceeds the rate bound {rb:g} m/s of "
                           f"design {d.id!r} ((4.30), rate_bounds)")


def _controllers(loc: tuple[Any, ...], controllers: Any, specs: dict[str, DesignSpec], add: Add) -> list[str]:
    """The design ids that ``controllers`` ("all" or a list of ids, at ``loc``) names; unknown ids are reported."""
    if controllers == "all":
        if not specs:
            add(loc + ("controllers",), "'all', but the experiment defines no designs")
        return [c for c in specs if not specs[c].optional]
    known = []
    for j, c in enumerate(controllers):
        if c in specs and specs[c].optional:
            add(loc + ("controllers", j), f"design {c!r} is optional (it may fail and is then only reported); "
                                          "an optional design cannot be simulated")
        elif c in specs:
            known.append(c)
        else:
            add(loc + ("controllers", j), f"unknown design id {c!r}; defined: {list(specs)}")
    return known


def _check_scenarios(exp: Experiment, params, add: Add) -> None:
    specs = {d.id: d for d in exp.designs}
    l = params.beam.l
    horizons: dict[str, tuple[float, int]] = {}
    contents: dict[str, tuple[tuple, int]] = {}
    n_runs = 0
    for i, sc in enumerate(exp.scenarios):
        loc = ("scenarios", i)
        ctrl = _controllers(loc, sc.controllers, specs, add)
        if not _on_beam(sc.head_start, l):
            add(loc + ("head_start",), f"must lie on the beam [0, {l:g}] m; got {sc.head_start!r}")
            continue
        if sc.head_profile is not None and "moving" not in sc.heads:
            add(loc + ("head_profile",), "only used by the 'moving' head case, which 'heads' does not list")
        designs = [specs[c] for c in ctrl]
        for dist_mm, kind, spelled in _profiles(loc, sc, params, add):
            for h, case in enumerate(sc.heads):
                hloc = loc + ("heads", h)
                try:
                    hp, hx, label = head_case(sc, case, dist_mm)
                except (GantryError, ArithmeticError, ValueError) as exc:
                    add(loc + ("head_profile",) if sc.head_profile is not None else hloc, f"no such head motion: {exc}")
                    continue
                _check_head(loc, hloc, sc, hp, hx, designs, l, add)
                for c in ctrl:
                    sid = scenario_id(c, dist_mm, kind, label)
                    n_runs += 1
                    bad = safe_name_error(sid, 4 * L.NAME_MAX)
                    if bad:
                        add(hloc, f"scenario id {bad}")
                    prev = horizons.setdefault(sid, (sc.horizon, i))
                    if prev[0] != sc.horizon:
                        add(loc + ("horizon",), f"scenario {sid} is also run by scenarios.{prev[1]} with horizon "
                                                f"{prev[0]} s; one run cannot have two horizons (got {sc.horizon})")
                    # a run's content beyond its id: the profile as given, the head's start and motion (issue 25:
                    # runs that differ only there got one id and the second was dropped from its table)
                    content = (spelled, case, sc.head_start if case == "moving" else None,
                               _spelled(sc.head_profile) if case == "moving" else None)
                    first = contents.setdefault(sid, (content, i))
                    if first[0] != content:
                        what = [name for name, a, b in zip(("beam profile", "head case", "head_start",
                                                            "head_profile"), first[0], content) if a != b]
                        add(hloc, f"scenario {sid} is also run by scenarios.{first[1]} with another "
                                  f"{' and '.join(what)}; runs with one id must be the same run (give one of them "
                                  "another controller id or distance, or put it into another experiment)")
    if n_runs > L.SCENARIO_RUNS_MAX:
        add(("scenarios",), f"expand to {n_runs} simulated runs; at most {L.SCENARIO_RUNS_MAX} "
                            "(gantry.io.limits.SCENARIO_RUNS_MAX)")
    ens = exp.simulation.ensemble
    if ens is not None:
        from gantry.simulation.ensemble import bounds_problems

        # against this experiment's model (a zeta factor must keep its damping below 1)
        for name, why in bounds_problems(ens.bounds(), params):
            add(("simulation", "ensemble", "parameters", name), why)
        if ens.members * len(horizons) > L.ENSEMBLE_RUNS_MAX:
            add(("simulation", "ensemble", "members"),
                f"{ens.members} members x {len(horizons)} scenario runs = {ens.members * len(horizons)} runs; at "
                f"most {L.ENSEMBLE_RUNS_MAX} (gantry.io.limits.ENSEMBLE_RUNS_MAX)")


def _check_sweep(exp: Experiment, s: int, sweep: SweepSpec, add: Add) -> None:
    loc = ("sweeps", s)
    ids = [d.id for d in exp.designs]
    for j, d in enumerate(sweep.designs or ()):
        if d not in ids:
            add(loc + ("designs", j), f"unknown design id {d!r}; defined: {ids}")
    tables = {sc.table for sc in exp.scenarios}
    for j, t in enumerate(sweep.scenario_tables or ()):
        if t not in tables:
            add(loc + ("scenario_tables", j), f"no scenario has table {t!r}; scenario tables: "
                                              f"{sorted(x for x in tables if x)}")
    base = sweep_base(exp, sweep)
    settling = {"settling", "joint_ms", "tip_ms", "head_y_ms"} & set(sweep.outputs)
    if settling and not base["scenarios"]:
        add(loc + ("outputs",), f"{sorted(settling)} need scenarios, and the sweep re-runs none")
    for i, value in enumerate(sweep.values):
        vloc = loc + ("values", i)
        try:
            data = derived_data(base, exp.name, sweep, i)
        except GantryError as exc:
            add(loc + ("parameter",), str(exc))
            return
        try:
            derived = validate_derived(data)
        except ValidationError as exc:
            for where, msg in validation_problems(exc, data):
                add(vloc, f"with this value, {_fmt_loc(where)}: {msg}")
            continue
        _check(derived, lambda where, msg, vloc=vloc: add(vloc, f"with this value, {_fmt_loc(where)}: {msg}"))


def _check_sampling(exp: Experiment, params, add: Add) -> None:
    """The sampling study (module docstring) and the tables/figure that need it."""
    sp = exp.sampling
    if sp is None:
        for kind, names in (("tables", exp.tables), ("figures", exp.figures)):
            for j, t in enumerate(names):
                if str(t).startswith("sampling"):
                    add((kind, j), f"{t!r} needs a sampling study ('sampling:' here or in an included file)")
        return
    loc = ("sampling",)
    specs = {d.id: d for d in exp.designs}
    ctrl = _controllers(loc, sp.controllers, specs, add)
    T0 = params.sensors.T
    for j, T in enumerate(sp.T):
        ratio = T / T0
        if round(ratio) < 1 or not math.isclose(ratio, round(ratio), rel_tol=1e-9):
            add(loc + ("T", j), f"must be a multiple of the simulation's sampling time {T0:g} s (the head's servo "
                                f"loop keeps that rate; docs/sampling.md); got {T!r}")
    l = params.beam.l
    if not _on_beam(sp.prewarp_x_H, l):
        add(loc + ("prewarp_x_H",), f"must lie on the beam [0, {l:g}] m; got {sp.prewarp_x_H!r}")
    elif "tustin_prewarp" in sp.methods:
        from gantry.model.beam import lpv_beam

        w1 = float(lpv_beam(params, exp.model.n_modes).bending_frequencies(sp.prewarp_x_H)[0])
        for j, T in enumerate(sp.T):
            if not w1 * T < math.pi:
                add(loc + ("T", j), f"the prewarping frequency {w1:.4g} rad/s (first bending mode at x_H = "
                                    f"{sp.prewarp_x_H:g} m) must lie below the Nyquist frequency pi/T = "
                                    f"{math.pi / T:.4g} rad/s; got T = {T!r}")
    n_disc = 0
    if sp.discrete_design is not None:
        dd = sp.discrete_design
        for j, d in enumerate(dd.designs):
            if d not in specs:
                add(loc + ("discrete_design", "designs", j), f"unknown design id {d!r}; defined: {list(specs)}")
            elif specs[d].type != "LTI":
                add(loc + ("discrete_design", "designs", j), f"design {d!r} is {specs[d].type}; only LTI designs can "
                                                             "be synthesized in discrete time")
        n_disc = len(dd.designs) * len(dd.T)
    sc = sp.scenario()

    def add_profile(where: tuple[Any, ...], msg: str) -> None:
        # the scenario helpers name "profiles.0"; the study has one "profile"
        add(loc + ("profile",) + where[3:] if where[1:3] == ("profiles", 0) else where, msg)

    dist = _profiles(loc, sc, params, add_profile)
    for dist_mm, _kind, _spelled_p in dist:
        try:
            hp, hx, _label = head_case(sc, sp.head, dist_mm)
        except (GantryError, ArithmeticError, ValueError) as exc:
            add(loc + ("head_profile",) if sp.head_profile is not None else loc + ("head",), f"no such head motion: {exc}")
            continue
        _check_head(loc, loc + ("head",), sc, hp, hx, [specs[c] for c in ctrl], l, add)
    runs = sp.n_runs(len(exp.designs))
    if runs > L.SCENARIO_RUNS_MAX:
        add(loc, f"expands to {runs} simulated runs; at most {L.SCENARIO_RUNS_MAX} (gantry.io.limits.SCENARIO_RUNS_MAX)")


def _check_tune(exp: Experiment, params, add: Add) -> None:
    tune = getattr(exp, "tune", None)   # only a TuningExperiment has the section
    if tune is None:
        return
    loc = ("tune",)
    specs = {d.id: d for d in exp.designs}
    base = specs.get(tune.design)
    if base is None:
        add(loc + ("design",), f"no design {tune.design!r} in this experiment; designs: {sorted(specs)}")
        return
    if tune.tuned_id in specs:
        add(loc + ("id",), f"the tuned design's id {tune.tuned_id!r} is already a design of this experiment; "
                           "choose a new id")
        return
    if tune.per is not None:
        sweeps = {sw.name: sw for sw in exp.sweeps}
        sweep = sweeps.get(tune.per)
        if sweep is None:
            add(loc + ("per",), f"no sweep {tune.per!r} in this experiment; sweeps: {sorted(sweeps)}")
            return
        if sweep.designs is not None and tune.design not in sweep.designs:
            add(loc + ("per",), f"sweep {tune.per!r} re-runs the designs {sweep.designs}, not the tuned design "
                                f"{tune.design!r}")
            return
    used = WEIGHTS_USED[base.type]
    for i, p in enumerate(tune.parameters):
        parts = p.path.split(".")
        name = parts[1]
        if name not in used:
            add(loc + ("parameters", i, "path"), f"{name!r} is not a weight of {base.type} designs; allowed: "
                                                 f"{sorted(used)}")
            return
        pair = name == "W_z1_mix"
        if pair and len(parts) != 3:
            add(loc + ("parameters", i, "path"), "W_z1_mix is a pair; tune one entry of it: weights.W_z1_mix.0 "
                                                 "(e_J) or weights.W_z1_mix.1 (e_T)")
            return
        if pair and (int(parts[2]) > 1 or base.weights.W_z1_mix is None):
            add(loc + ("parameters", i, "path"), "the index of W_z1_mix is 0 (e_J) or 1 (e_T), and the base "
                                                 "design must give W_z1_mix")
            return
        if not pair and len(parts) != 2:
            add(loc + ("parameters", i, "path"), f"{name} is a scalar weight: weights.{name}, without an index")
            return
    def remap(prefix: tuple[Any, ...], at: tuple[Any, ...]) -> Add:
        return lambda l, msg: add(at + tuple(l[len(prefix):]), msg)

    for end in ("low", "high"):
        spec = tune.tuned_design(base, {p.path: getattr(p, end) for p in tune.parameters})
        _check_design(("designs", 0), spec, params, remap(("designs", 0), loc + ("parameters",)), simulated=True)
    try:
        sc = tune.objective_scenario()
    except ValidationError as exc:   # pragma: no cover - the same fields were validated by the schema
        data = tune.scenarios.model_dump(mode="json", exclude_none=True)
        for l, msg in validation_problems(exc, data):
            add(loc + ("scenarios",) + tuple(l), msg)
        return
    derived = exp.model_copy(update={"designs": [spec], "scenarios": [sc]})
    _check_scenarios(derived, params, remap(("scenarios", 0), loc + ("scenarios",)))
