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
