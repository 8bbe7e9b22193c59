"""gantry.io.controller_store: stored designs load back, carry content hashes, and refuse corruption."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gantry.errors import ConfigError, CorruptDesignError
from gantry.io.controller_store import (FORMAT, HASH_KEY, MARKER, arrays_digest, copy_design, load_design,
                                        record_digest, save_design)


def _design(tmp_path, name="D"):
    rng = np.random.default_rng(0)
    arrays = {f"{p}_{m}": rng.standard_normal((3, 3)) for p in ("cont", "zoh", "tustin") for m in "ABCD"}
    record = {"kind": "LTI", "inputs": ["r", "e_J"], "outputs": ["u_K"], "T": 1e-4, "gamma": 2.97,
              "closed_loop_poles": np.array([-1 + 2j, -1 - 2j]), "residual": float("nan")}
    return save_design(tmp_path / name, record, arrays), arrays


def test_round_trip_with_hashes(tmp_path):
    path, arrays = _design(tmp_path)
    d = load_design(path)
    assert d.record["format"] == FORMAT and (path / MARKER).is_file()
    assert d.record[HASH_KEY] == {"record": record_digest(d.record), "arrays": arrays_digest(arrays)}
    for k, v in arrays.items():
        np.testing.assert_array_equal(d.arrays[k], v)
    # complex poles and NaN survive the JSON round trip with the same digest
    assert d.record["closed_loop_poles"] == {"real": [-1.0, -1.0], "imag": [2.0, -2.0]}


def test_arrays_digest_sees_every_change():
    a = {"zoh_A": np.eye(2)}
    assert arrays_digest(a) != arrays_digest({"zoh_A": 10 * np.eye(2)})
    assert arrays_digest(a) != arrays_digest({"zoh_A": np.eye(2).astype(np.float32)})
    assert arrays_digest(a) != arrays_digest({"zoh_B": np.eye(2)})
    assert arrays_digest(a) != arrays_digest({"zoh_A": np.eye(2).reshape(1, 4)})


def test_replacing_keeps_one_complete_folder(tmp_path):
    path, _ = _design(tmp_path)
    save_design(path, {"kind": "LTI", "inputs": [], "outputs": [], "T": 1e-4, "gamma": 3.0},
                {f"{p}_{m}": np.zeros((1, 1)) for p in ("cont", "zoh", "tustin") for m in "ABCD"})
    assert load_design(path).record["gamma"] == 3.0
    assert sorted(p.name for p in tmp_path.iterdir()) == ["D"]     # no temporary or old folder left


def test_a_folder_without_marker_is_never_replaced(tmp_path):
    path, _ = _design(tmp_path)
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    with pytest.raises(ConfigError, match="was not made by gantry"):
        copy_design(path, tmp_path / "mine")
    assert (tmp_path / "mine" / "notes.txt").read_text() == "keep"


@pytest.mark.parametrize("damage, reason", [
    (lambda p: (p / "record.json").write_text(json.dumps({**json.loads((p / "record.json").read_text()),
                                                          "gamma": 1.0})), "does not match its content hash"),
    (lambda p: (p / "record.json").write_text("null"), "not a JSON object"),
    (lambda p: (p / "record.json").write_bytes(b"\xff\xfe"), "record.json is unreadable"),
    (lambda p: (p / "controller.npz").write_bytes(b"PK\x03\x04garbage"), "controller.npz is unreadable"),
])
def test_corruption_is_reported_with_its_reason(tmp_path, damage, reason):
    path, _ = _design(tmp_path)
    damage(path)
    with pytest.raises(CorruptDesignError, match=reason) as exc:
        load_design(path)
    assert exc.value.path == path and reason.split()[0] in exc.value.reason
