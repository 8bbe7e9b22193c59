"""Ensembles over the model's uncertainty (issue 27): members, their statistics, the runner's ensemble stage.

References: hand-computed order statistics (the inverted-CDF percentile rule), the defining property of a
Latin hypercube (one point per stratum in every dimension), bit-identity with the nominal run and between
two ensembles of one seed, and the thesis's printed times placed among the members.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from small_experiments import small_lti
from typer.testing import CliRunner

from cli.main import app
from gantry.analysis.distribution import summarize, thesis_percentile
from gantry.errors import ConfigError
from gantry.motion.profile import head_profile, thesis_profile
from gantry.params import GantryParameters
from gantry.simulation import Scenario, simulate
from gantry.simulation.baseline import baseline_pid
from gantry.simulation.ensemble import (UNCERTAIN_PARAMETERS, Member, check_bounds, draw_members, member_parameters,
                                        member_scenario)

runner = CliRunner()
DEFAULT_BOUNDS = {k: p.bounds for k, p in UNCERTAIN_PARAMETERS.items()}


# --------------------------------------------------------------------------- statistics
def test_percentiles_are_member_times_and_unsettled_members_count_as_latest():
    # sorted: 100, 150, 200, not settled (+inf); inverted CDF: p10 -> 1st, p50 -> 2nd, p90 -> 4th of 4
    d = summarize([150.0, 100.0, None, 200.0], thesis_ms=150.0)
    assert (d.members, d.nominal_ms, d.p10_ms, d.median_ms, d.p90_ms) == (4, 150.0, 100.0, 150.0, None)
    assert d.settled_fraction == 0.75
    assert d.thesis_percentile == pytest.approx(100 * (1 + 0.5) / 4)   # one earlier, one tie counted half
    assert d.text() == "150 [100-n.s.], 75% settled, thesis at p38"


def test_a_median_is_not_settled_exactly_when_half_the_members_are_not():
    assert summarize([1.0, None]).median_ms == 1.0            # inverted CDF at 0.5 of 2: the 1st
    assert summarize([1.0, None, None]).median_ms is None
    assert summarize([None]).nominal_ms is None and summarize([None]).settled_fraction == 0.0


def test_thesis_percentile_against_numpy_ranks():
    rng = np.random.default_rng(3)
    t = rng.uniform(100, 300, 57)
    for ref in (50.0, 180.0, 400.0, float(t[7])):
        expected = 100 * (np.sum(t < ref) + 0.5 * np.sum(t == ref)) / t.size
        assert thesis_percentile(list(t), ref) == pytest.approx(expected)
    assert thesis_percentile([1.0], None) is None
    with pytest.raises(ValueError):
        summarize([])


# --------------------------------------------------------------------------- members
def test_members_are_a_latin_hypercube_and_a_pure_function_of_the_seed():
    n = 33
    a, b = draw_members(n, 7, DEFAULT_BOUNDS), draw_members(n, 7, DEFAULT_BOUNDS)
    assert a == b and a != draw_members(n, 8, DEFAULT_BOUNDS)
    assert a[0] == Member(0, {k: 1.0 for k, p in UNCERTAIN_PARAMETERS.items() if p.relative})
    for k, (lo, hi) in DEFAULT_BOUNDS.items():       # one member per stratum of every dimension
        u = np.array([(m.values[k] - lo) / (hi - lo) for m in a[1:]])
        assert sorted(np.floor(u * (n - 1)).astype(int)) == list(range(n - 1)), k
    for attr in ("encoder_phase", "start_phase"):
        u = np.array([getattr(m, attr) for m in a[1:]])
        assert sorted(np.floor(u * (n - 1)).astype(int)) == list(range(n - 1)), attr
    assert all(m.encoder_phase == 0.5 and m.start_phase == 0.0 for m in draw_members(5, 1, {}, nuisance=False))
    assert member_scenario(_scenario(), a[0], GantryParameters()).initial_offset == 0.0


def test_bounds_outside_the_physical_range_are_refused():
    p = GantryParameters()
    with pytest.raises(ConfigError, match=r"F_c: bounds \[-0.1, 1\] leave the physical range \[0, 10\]"):
        check_bounds({"F_c": (-0.1, 1.0)}, p)
    with pytest.raises(ConfigError, match=r"bogus: not an uncertain parameter .*allowed: F_c, F_v"):
        check_bounds({"bogus": (1.0, 2.0)}, p)
    with pytest.raises(ConfigError, match=r"zeta: a factor 25 on the modal damping 0.05 gives zeta = 1.25 >= 1"):
        check_bounds({"zeta": (1.0, 25.0)}, GantryParameters(beam=p.beam.__class__(zeta=0.05)))
    with pytest.raises(ConfigError, match=r"friction_joint_fraction: bounds \[0.5, 1.2\]"):
        check_bounds({"friction_joint_fraction": (0.5, 1.2)}, p)


def _scenario(**kw) -> Scenario:
    return Scenario(name="m", beam_profile=thesis_profile(25, "smooth"), horizon=0.4, controller=baseline_pid(),
                    head_profile=head_profile(x_start=0.2, x_end=0.225), n_sub=2, **kw)


def test_member_0_is_the_nominal_run_bit_for_bit():
    p = GantryParameters()
    sc = _scenario()
    m0 = draw_members(4, 0, DEFAULT_BOUNDS)[0]
    nominal, member = simulate(sc, params=p), simulate(member_scenario(sc, m0, p), params=member_parameters(p, m0))
    for k in ("y_J", "y_T", "u_K"):
        assert np.array_equal(nominal.signals[k], member.signals[k]), k
    assert nominal.metrics.joint == member.metrics.joint


def test_a_member_changes_the_plant_not_the_compensator():
    p = GantryParameters()
    m = Member(1, {"k": 1.2, "F_c": 1.3, "zeta": 2.0, "M_H": 1.05, "F_v": 0.7, "friction_joint_fraction": 0.3})
    q = member_parameters(p, m)
    assert (q.transmission.k, q.friction.F_c, q.friction.F_v, q.beam.zeta, q.head.M_H) == pytest.approx(
        (1.2 * 2.8e6, 65.0, 70.0, 0.04, 1.05 * 7.57))
    sc = member_scenario(_scenario(), m, p)
    assert sc.compensator_params is p and sc.friction.joint_fraction == 0.3
    # the inner loop designed for the nominal belt, simulated on a stiffer one, is another loop than the one
    # redesigned for it: the compensator really stays nominal
    own = simulate(sc.__class__(**{**sc.__dict__, "compensator_params": None}), params=q)
    kept = simulate(sc, params=q)
    assert not np.array_equal(own.signals["F_ty"], kept.signals["F_ty"])


def test_the_nuisance_moves_the_phases_only():
    p = GantryParameters()
    T, q = p.sensors.T, p.sensors.linear_resolution
    m = Member(3, {}, encoder_phase=0.9, start_phase=0.25)
    sc = member_scenario(_scenario(), m, p)
    assert sc.initial_offset == pytest.approx(0.4 * q) and sc.start_delay == pytest.approx(0.25 * T)
    res = simulate(sc, params=p)
    t = res.t
    r, _, _, _ = sc.beam_profile.evaluate(np.maximum(t - 0.25 * T, 0.0))
    assert np.allclose(res.signals["r"], r, rtol=0, atol=1e-15)          # the motion starts a quarter sample late
    assert res.signals["y_J"][0] == pytest.approx(0.4 * q, abs=1e-12)    # at rest 0.4 um off the reference
    nominal = simulate(_scenario(), params=p)
    assert abs(res.metrics.joint.time_ms - nominal.metrics.joint.time_ms) < 30.0


# --------------------------------------------------------------------------- the runner's ensemble stage
ENSEMBLE = "  ensemble: {members: 6, seed: 11}\n"


def _experiment(tmp_path, members_line: str = ENSEMBLE):
    text = small_lti("ens", (10, 25), horizon=0.3).replace("simulation: {mcap: false}\n",
                                                        "simulation:\n  mcap: false\n" + members_line)
    (tmp_path / "ens.yaml").write_text(text + 'tables: ["4.3"]\nfigures: ["ensembles"]\n')
    return tmp_path / "ens.yaml"


def test_the_runner_adds_an_ensemble_to_each_run_and_its_table_cells(tmp_path):
    # two scenarios on two workers (the kernels are compiled first, writing nothing: issue 25's confinement)
    exp = _experiment(tmp_path)
    args = ["run", str(exp), "--results", str(tmp_path / "results"), "--jobs", "2"]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    assert "N=6: joint" in res.output
    row = json.loads((tmp_path / "results/ens/scenarios/index.json").read_text())[0]
    ens = row["ensemble"]
    assert ens["members"] == 6 and len(ens["runs"]) == 6 and ens["seed"] == 11
    assert ens["runs"][0]["joint_ms"] == row["settling"]["joint"]["time_ms"]     # member 0 is the nominal run
    times = [r["joint_ms"] for r in ens["runs"]]
    assert ens["settling"]["joint"] == summarize(times).as_dict()
    cell = json.loads((tmp_path / "results/ens/tables.json").read_text())["tables"]["4.3"][0]
    assert cell["joint_members_ms"] == times
    d = summarize(times, 142.0)                                                   # Table 4.3, LTI, 10 mm: 142 ms
    assert cell["joint_median_ms"] == d.median_ms and cell["joint_thesis_pctl"] == d.thesis_percentile
    assert cell["joint_ensemble"] == d.text()
    report = (tmp_path / "results/ens/report.md").read_text()
    assert "joint ensemble: median [p10-p90]" in report and "figures/fig_ensemble_4_3.png" in report
    assert (tmp_path / "results/ens/figures/fig_ensemble_4_3.png").read_bytes()[:4] == b"\x89PNG"
    again = runner.invoke(app, ["simulate", str(exp), "--results", str(tmp_path / "results")])  # same seed:
    assert again.exit_code == 0, again.output                                      # bit-identical
    assert json.loads((tmp_path / "results/ens/scenarios/index.json").read_text())[0]["ensemble"] == ens


@pytest.mark.parametrize("line, message", [
    ("  ensemble: {members: 2000}\n", r"simulation\.ensemble\.members: must lie in \[1, 1024\]"),
    ("  ensemble: {parameters: {F_v: [-1, 1]}}\n", r"simulation\.ensemble\.parameters: F_v: bounds \[-1, 1\] leave "
                                                   r"the physical range"),
    ("  ensemble: {parameters: {belt: [1, 2]}}\n", r"belt: not an uncertain parameter of the ensemble; allowed:"),
    ("  ensemble: {members: 3, sed: 1}\n", r"simulation\.ensemble\.sed: "),
])
def test_bad_ensembles_are_refused_at_load_with_file_line_and_field(tmp_path, line, message):
    exp = _experiment(tmp_path, line)
    res = runner.invoke(app, ["run", str(exp), "--results", str(tmp_path / "results")])
    assert res.exit_code == 2, res.output
    assert f"{exp}:" in res.output and __import__("re").search(message, " ".join(res.output.split())), res.output
    assert not (tmp_path / "results").exists()


def test_damping_factors_are_checked_against_the_experiments_own_model(tmp_path):
    exp = _experiment(tmp_path, "  ensemble: {parameters: {zeta: [1, 30]}}\nmodel: {beam: {zeta: 0.05}}\n")
    res = runner.invoke(app, ["validate", str(exp)])
    assert res.exit_code == 2 and math.isclose(0.05 * 30, 1.5)
    assert "simulation.ensemble.parameters.zeta: a factor 30 on the modal damping 0.05 gives zeta = 1.5 >= 1" in \
        " ".join(res.output.split())


# --------------------------------------------------------------------------- sensitivities
def test_rank_sensitivities_are_spearmans_rho_with_unsettled_members_last():
    from scipy.stats import spearmanr

    from gantry.analysis.sensitivity import rank_sensitivities

    rng = np.random.default_rng(5)
    x = {"strong": rng.uniform(size=32), "weak": rng.uniform(size=32), "none": rng.uniform(size=32)}
    t = list(300 + 60 * x["strong"] - 8 * x["weak"] + rng.normal(0, 2, 32))
    t[int(np.argmax(x["strong"]))] = None                     # the slowest member did not settle
    y = np.array([np.inf if v is None else v for v in t])
    out = {s.parameter: s for s in rank_sensitivities(x, t)}
    for k in x:
        assert out[k].rho == pytest.approx(spearmanr(x[k], y).statistic, abs=1e-12)
        assert out[k].low <= out[k].rho <= out[k].high
    assert out["strong"].resolved and out["strong"].rho > 0.9
    assert [s.parameter for s in rank_sensitivities(x, t)][0] == "strong"
    assert rank_sensitivities(x, t) == rank_sensitivities(x, t)            # seeded bootstrap
    with pytest.raises(ValueError, match="at least 4 members"):
        rank_sensitivities({"a": [1, 2, 3]}, [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match="a has 3 values for 4 members"):
        rank_sensitivities({"a": [1, 2, 3]}, [1.0, 2.0, 3.0, 4.0])


def test_sensitivity_rows_group_the_head_cases_of_a_table_by_their_worst_member():
    from gantry.runner.ensemble_tables import sensitivity_rows

    k = [1.0, 0.8, 0.9, 1.1, 1.2, 0.85]

    def cell(head, times):
        runs = [{"member": i, "k": k[i], "joint_ms": t, "tip_ms": t} for i, t in enumerate(times)]
        return {"controller": "LTI", "tables": ["4.1"], "head": head, "ensemble": {"runs": runs}}
    # the worst over the two head cases grows with k in every member
    rows = sensitivity_rows([cell("0.2", [300 + 100 * v for v in k]), cell("0.4", [290.0] * 6)])
    (row,) = rows
    assert (row["controller"], row["table"], row["parameter"], row["cells"], row["members"]) == \
        ("LTI", "4.1", "k", 2, 6)
    assert row["rho"] == pytest.approx(1.0)
    assert row["S1"] is None                       # 6 members: too few for the first-order index (8)


def test_sensitivity_rows_carry_the_first_order_index_of_the_same_members():
    # reference: first_order_indices called on the same members' worst times
    from gantry.analysis.sensitivity import first_order_indices
    from gantry.runner.ensemble_tables import sensitivity_rows

    rng = np.random.default_rng(5)
    k, fc = rng.uniform(0.5, 1.5, 16), rng.uniform(0.5, 1.5, 16)
    times = (300 + 80 * k).tolist()
    runs = [{"member": i, "k": k[i], "F_c": fc[i], "joint_ms": t, "tip_ms": t} for i, t in enumerate(times)]
    rows = sensitivity_rows([{"controller": "LTI", "tables": ["4.2"], "head": "moving", "ensemble": {"runs": runs}}])
    ref = {f.parameter: f for f in first_order_indices({"k": k, "F_c": fc}, times)}
    assert {r["parameter"]: r["S1"] for r in rows} == {p: f.rho for p, f in ref.items()}
    assert next(r for r in rows if r["parameter"] == "k")["S1_resolved"]


def test_first_order_indices_against_the_analytic_sobol_indices():
    # reference: Y = X1 + 0.5 X2 with X1, X2 ~ U(0, 1) independent and X3 without effect: first-order indices
    # S1 = 1 / 1.25 = 0.8, S2 = 0.25 / 1.25 = 0.2, S3 = 0 (variance shares of a linear model); on ranks and
    # with bins of width 1/M the estimate is S (1 - 1/M^2) for a linear effect (within-bin variance), so M = 16
    from gantry.analysis.sensitivity import first_order_indices

    rng = np.random.default_rng(3)
    x = rng.uniform(size=(3, 1024))
    y = x[0] + 0.5 * x[1]
    out = {s.parameter: s for s in first_order_indices({"x1": x[0], "x2": x[1], "x3": x[2]}, y.tolist(),
                                                       bins=16, n_boot=200)}
    assert out["x1"].rho == pytest.approx(0.8, abs=0.05) and out["x2"].rho == pytest.approx(0.2, abs=0.05)
    assert abs(out["x3"].rho) < 0.03 and not out["x3"].resolved and out["x1"].resolved
    # a non-monotone effect: Spearman's rho near 0, the first-order index clearly not
    from gantry.analysis.sensitivity import rank_sensitivities

    u = rng.uniform(-1, 1, 256)
    v = (u ** 2).tolist()
    (rho,) = rank_sensitivities({"u": u}, v, n_boot=200)
    (s1,) = first_order_indices({"u": u}, v, n_boot=200)
    assert not rho.resolved and s1.rho > 0.7 and s1.resolved
    with pytest.raises(ValueError, match="at least 8 members"):
        first_order_indices({"a": [1, 2, 3]}, [1.0, 2.0, 3.0])
