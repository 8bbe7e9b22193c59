"""Settling-time tables 4.1-4.4: computed cells beside the thesis's (thesis_tables.yaml) values."""

from __future__ import annotations

import json

import pytest

from gantry.runner.tables import TABLES


def _write_run(out, designs, scenarios):
    """A result directory with just the two index files the table builders read."""
    for name, rows in (("designs", designs), ("scenarios", scenarios)):
        (out / name).mkdir()
        (out / name / "index.json").write_text(json.dumps(rows))


def _scen(cid, table, settled_ms, **key):
    st = {"settled": True, "time_ms": settled_ms}
    return {"controller": cid, "tables": [table], "settling": {"joint": st, "tip": st}, "metrics": {}, **key}


@pytest.mark.parametrize("dist", [500, 500.0, 10.0])
def test_distance_tables_carry_thesis_values(tmp_path, thesis, dist):
    _write_run(tmp_path, [{"id": "LTI-1.67", "type": "LTI"}], [_scen("LTI-1.67", "4.3", 380.0, distance_mm=dist)])
    spec = TABLES["4.3"](None, {"out_dir": tmp_path})
    (row,) = spec.rows
    j, t = thesis["table_4_3"]["LTI"][f"{float(dist):g}"]
    assert (row["joint_ms_thesis"], row["tip_ms_thesis"]) == (j, t)
    assert row["joint_ms_diff"] == pytest.approx(380.0 - j)


def test_head_tables_carry_thesis_values(tmp_path, thesis):
    _write_run(tmp_path, [{"id": "GS2", "type": "GS2"}], [_scen("GS2", "4.1", 400.0, head="moving")])
    (row,) = TABLES["4.1"](None, {"out_dir": tmp_path}).rows
    assert row["joint_ms_thesis"] == thesis["table_4_1"]["GS2"]["moving"][0] == 363


def test_gs_claims_verdicts_from_gammas_failures_and_final_errors(tmp_path):
    # synthetic designs/scenarios: the verdicts follow the criteria of GS_CLAIMS, a failed variant counts
    # as worse than any certified gamma, and where neither loop settles the final error decides
    import json

    from gantry.runner.tables import TABLES

    (tmp_path / "designs").mkdir()
    (tmp_path / "scenarios").mkdir()
    designs = [{"id": "GS2", "type": "GS2", "gamma": 5.0}, {"id": "GS2-Yconst", "type": "GS2", "gamma": 5.8},
               {"id": "GS2-Xconst", "type": "GS2", "gamma": None, "error": "VerificationError: none up to 68"},
               {"id": "GS2-affine", "type": "GS2", "gamma": 5.1}, {"id": "GS2-z2", "type": "GS2", "gamma": 6.2},
               {"id": "GS2-Dfree", "type": "GS2", "gamma": 4.5}, {"id": "GS2-q1k", "type": "GS2", "gamma": 3.0}]
    (tmp_path / "designs" / "index.json").write_text(json.dumps(designs))

    def scen(c, settled_ms, final_um):
        st = {"settled": settled_ms is not None, "time_ms": settled_ms}
        return {"controller": c, "head": "moving", "distance_mm": 500, "type": "smooth",
                "settling": {"joint": st, "tip": st}, "metrics": {"final_error_um": final_um}}
    (tmp_path / "scenarios" / "index.json").write_text(json.dumps(
        [scen("GS2", None, 26.0), scen("GS2-z2", None, -104.0), scen("GS2-Dfree", 400.0, 1.0)]))
    rows = {r["claim"]: r for r in TABLES["gs_claims"](None, {"out_dir": tmp_path}).rows}
    assert rows["parameter-dependent X, Y"]["verdict"] == "holds"
    assert "failed: none up to 68" in rows["parameter-dependent X, Y"]["gamma"]
    assert rows["affine basis (4.29)"]["verdict"] == "holds"              # 5.1 <= 1.05 * 5.0
    assert rows["z2 not used"]["verdict"].startswith("holds by the final error")   # 26 um vs |-104| um
    assert rows["D_K = 0"]["verdict"] == "does not hold"                   # D free settles, D_K = 0 does not
    assert rows["q_flex reading"]["verdict"] == "-"


def test_sweeps_table_has_one_row_per_value_and_run(tmp_path):
    import json
    from types import SimpleNamespace

    from gantry.runner.tables import TABLES

    (tmp_path / "sweeps").mkdir()
    (tmp_path / "sweeps" / "F_max.json").write_text(json.dumps({"rows": [
        {"value": 900.0, "LTI.gamma": 2.97, "LTI-500mm-smooth-moving.joint_ms": 390.6,
         "LTI-500mm-smooth-moving.tip_ms": None},
        {"value": 1500.0, "error": "design failed: VerificationError: no"}]}))
    exp = SimpleNamespace(sweeps=[SimpleNamespace(name="F_max", parameter="model.transmission.F_max")])
    t = TABLES["sweeps"](None, {"out_dir": tmp_path, "experiment": exp})
    assert t.rows == [{"sweep": "F_max", "value": 900.0, "run": "LTI", "gamma": 2.97},
                      {"sweep": "F_max", "value": 900.0, "run": "LTI-500mm-smooth-moving", "joint_ms": 390.6,
                       "tip_ms": None},
                      {"sweep": "F_max", "value": 1500.0, "error": "no"}]
