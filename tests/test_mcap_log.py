"""Tests of the MCAP writer (gantry.io.mcap_log): read back with the mcap reader."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gantry.io.mcap_log import TOPICS, read_mcap, write_mcap
from gantry.motion.profile import head_profile, thesis_profile
from gantry.simulation import Scenario, simulate
from gantry.simulation.baseline import baseline_pid


@pytest.fixture(scope="module")
def result():
    sc = Scenario(name="mcap-test", beam_profile=thesis_profile(10, "smooth"), horizon=0.1,
                  controller=baseline_pid(), head_profile=head_profile(x_start=0.2, x_end=0.21),
                  experiment="unit-test")
    return simulate(sc)


def test_channels_counts_and_times(result, tmp_path):
    path = write_mcap(result, tmp_path / "run.mcap", metadata={"experiment": "unit-test"}, decimation=10)
    assert path.exists()
    assert not list(tmp_path.glob(".*.tmp"))            # atomic: no temporary file left
    messages, meta = read_mcap(path)
    n_expected = len(range(0, result.t.size, 10))        # 1 kHz from 10 kHz
    assert set(messages) == set(TOPICS)
    for topic, msgs in messages.items():
        assert len(msgs) == n_expected, topic
        # log_time is the simulation time in ns
        assert msgs[3]["log_time_ns"] == round(result.t[30] * 1e9)
    # values are the traces at the decimated samples
    np.testing.assert_allclose([m["e"] for m in messages["/joint"]], result["e_J"][::10])
    np.testing.assert_allclose([m["theta"] for m in messages["/scheduling"]], result["theta"][::10])
    g = meta["gantry"]
    assert g["controller_id"] == "baseline-PID" and g["scenario"] == "mcap-test"
    assert g["experiment"] == "unit-test"
    assert "numpy" in json.loads(g["versions"]) and g["git_commit"]
    assert meta["gantry.units"]["y_J"] == "m"


def test_schemas_are_json_schemas(result, tmp_path):
    from mcap.reader import make_reader

    path = write_mcap(result, tmp_path / "s.mcap", compression="lz4")
    with open(path, "rb") as fh:
        summary = make_reader(fh).get_summary()
    assert summary is not None
    for schema in summary.schemas.values():
        assert schema.encoding == "jsonschema"
        sch = json.loads(schema.data)
        assert sch["type"] == "object" and "t" in sch["properties"]
    for ch in summary.channels.values():
        assert ch.message_encoding == "json"


def test_default_decimation_from_scenario(result, tmp_path):
    messages, _ = read_mcap(write_mcap(result, tmp_path / "d.mcap"))
    assert len(messages["/reference"]) == len(range(0, result.t.size, result.scenario.log_decimation))


def test_bad_options(result, tmp_path):
    from gantry.errors import ConfigError, ParameterError

    with pytest.raises(ConfigError, match="compression"):
        write_mcap(result, tmp_path / "x.mcap", compression="gzip")
    with pytest.raises(ParameterError, match="decimation"):
        write_mcap(result, tmp_path / "x.mcap", decimation=0)
