"""Tests of the MCAP writer (gantry.io.mcap_log): read back with the mcap reader."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gantry.io.mcap_log import FOXGLOVE_TOPICS, TOPICS, read_mcap, write_mcap
from gantry.motion.profile import head_profile, thesis_profile
from gantry.simulation import Scenario, simulate
from gantry.simulation.baseline import baseline_pid


@pytest.fixture(scope="module")
def result():
    sc = Scenario(name="mcap-test", beam_profile=thesis_profile(10, "smooth"), horizon=0.1,
                  controller=baseline_pid(), head_profile=head_profile(x_start=0.2, x_end=0.21),
                  experiment="unit-test")
    return simulate(sc)


NS = "/mcap-test/baseline-PID"       # the scenario name does not start with the controller: kept whole
ORIGIN = 1_765_000_000_123_456_789   # 2025-12-06, ns since the Unix epoch


def test_channels_counts_and_times(result, tmp_path):
    path = write_mcap(result, tmp_path / "run.mcap", metadata={"experiment": "unit-test"}, decimation=10,
                      start_time_ns=ORIGIN)
    assert path.exists()
    assert not list(tmp_path.glob(".*.tmp"))            # atomic: no temporary file left
    messages, meta = read_mcap(path)
    n_expected = len(range(0, result.t.size, 10))        # 1 kHz from 10 kHz
    assert set(messages) == {f"{NS}/{topic}" for topic in TOPICS}
    for topic, msgs in messages.items():
        assert len(msgs) == n_expected, topic
        # log_time is the run start plus the simulation time in ns
        assert msgs[3]["log_time_ns"] == ORIGIN + round(result.t[30] * 1e9)
    # values are the traces at the decimated samples, exactly (doubles)
    np.testing.assert_array_equal([m["e"] for m in messages[f"{NS}/y_axis/joint"]], result["e_J"][::10])
    np.testing.assert_array_equal([m["theta"] for m in messages[f"{NS}/y_axis/scheduling"]], result["theta"][::10])
    g = meta["gantry"]
    assert g["controller_id"] == "baseline-PID" and g["scenario"] == "mcap-test"
    assert g["experiment"] == "unit-test"
    assert "numpy" in json.loads(g["versions"]) and g["git_commit"]
    assert meta["gantry.units"]["y_J"] == "m"
    assert g["log_time_origin_ns"] == str(ORIGIN) and g["log_time_origin_utc"] == "2025-12-06T05:46:40.123457+00:00"
    assert g["topic_namespace"] == NS


def _protobuf_classes(summary):
    """Message classes built by google.protobuf from each channel's FileDescriptorSet (independent decoder)."""
    from google.protobuf import descriptor_pb2, descriptor_pool, message_factory

    classes = {}
    for ch in summary.channels.values():
        schema = summary.schemas[ch.schema_id]
        fds = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
        pool = descriptor_pool.DescriptorPool()
        for f in fds.file:
            pool.Add(f)
        classes[ch.id] = message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name))
    return classes


def test_protobuf_schemas_and_messages_decode_with_google_protobuf(result, tmp_path):
    # reference decoder: google.protobuf, from the FileDescriptorSet stored as each channel's schema
    from mcap.reader import make_reader

    path = write_mcap(result, tmp_path / "s.mcap", compression="lz4")
    with open(path, "rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        classes = _protobuf_classes(summary)
        decoded: dict[str, list] = {}
        for schema, channel, message in reader.iter_messages(log_time_order=True):
            assert schema.encoding == "protobuf" and channel.message_encoding == "protobuf"
            decoded.setdefault(channel.topic, []).append(classes[channel.id].FromString(message.data))
    k = np.arange(0, result.t.size, result.scenario.log_decimation)
    for topic, fields in TOPICS.items():
        msgs = decoded[f"{NS}/{topic}"]
        assert len(msgs) == k.size, topic
        np.testing.assert_array_equal([m.t for m in msgs], result.t[k])            # exact: doubles, no text
        for field, trace in fields.items():
            if trace in result.signals:
                np.testing.assert_array_equal([getattr(m, field) for m in msgs], result[trace][k])


def test_container_is_indexed_and_valid(result, tmp_path, monkeypatch):
    # reference: the mcap package's readers (CRC-validating stream reader, indexed seeking reader, summary)
    from mcap.reader import make_reader
    from mcap.stream_reader import StreamReader

    from gantry.io import _mcap_bulk

    monkeypatch.setattr(_mcap_bulk, "CHUNK_SIZE", 100_000)            # several chunks, the last one partial
    path = write_mcap(result, tmp_path / "full.mcap", decimation=1, start_time_ns=ORIGIN)
    n = result.t.size
    n_scene = len(range(0, n, 50))                                    # 200 Hz from 10 kHz
    with open(path, "rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        stats = summary.statistics
        topics = {c.id: c.topic for c in summary.channels.values()}
        counts = {topics[i]: c for i, c in stats.channel_message_counts.items()}
        n_log = counts[f"{NS}/log"]
        n_all = n * len(TOPICS) + 2 * n_scene + n_log
        assert stats.message_count == n_all and stats.chunk_count == len(summary.chunk_indexes) > 1
        assert {counts[f"{NS}/{t}"] for t in TOPICS} == {n}
        assert counts[f"{NS}/scene"] == counts[f"{NS}/transforms"] == n_scene and n_log >= 3
        assert stats.message_start_time == ORIGIN and stats.message_end_time == ORIGIN + round(result.t[-1] * 1e9)
        indexed = [(c.topic, m.log_time, m.sequence, m.data) for _s, c, m in reader.iter_messages()]
    with open(path, "rb") as fh:
        records = list(StreamReader(fh, validate_crcs=True).records)   # raises on a CRC mismatch
    streamed = [r for r in records if type(r).__name__ == "Message"]
    assert len(streamed) == len(indexed) == n_all
    assert [(topics[m.channel_id], m.log_time, m.sequence, m.data) for m in streamed] == indexed
    times = [t for _, t, _, _ in indexed]
    assert times == sorted(times)                               # written in log-time order
    # every message index entry points at a message record of its channel and log time in its chunk
    import zstandard

    with open(path, "rb") as fh:
        chunked = list(StreamReader(fh, emit_chunks=True).records)
    n_checked = 0
    for rec in chunked:
        if type(rec).__name__ == "Chunk":
            data = zstandard.ZstdDecompressor().decompress(rec.data, max_output_size=rec.uncompressed_size)
        elif type(rec).__name__ == "MessageIndex":
            for log_time, offset in rec.records:
                assert data[offset] == 0x05                                          # Message opcode
                assert int.from_bytes(data[offset + 9:offset + 11], "little") == rec.channel_id
                assert int.from_bytes(data[offset + 15:offset + 23], "little") == log_time
                n_checked += 1
    assert n_checked == n_all
    seq = [s for topic, _t, s, _d in indexed if topic == f"{NS}/y_axis/joint"]
    assert seq == list(range(n))                                 # sequence = control sample index
    seq = [s for topic, _t, s, _d in indexed if topic == f"{NS}/scene"]
    assert seq == list(range(0, n, 50))


def test_reads_json_logs_written_before_protobuf(tmp_path):
    # the JSON format of the logs before issue 15 (mcap Writer, one json.dumps per message) still reads
    from mcap.writer import Writer

    path = tmp_path / "old.mcap"
    with open(path, "wb") as fh:
        w = Writer(fh)
        w.start()
        sid = w.register_schema(name="gantry.joint", encoding="jsonschema", data=b"{}")
        cid = w.register_channel(topic="/joint", message_encoding="json", schema_id=sid)
        for k in range(3):
            w.add_message(channel_id=cid, log_time=k * 1000, publish_time=k * 1000, data=json.dumps({"t": k, "e": 0.5}).encode())
        w.finish()
    messages, _ = read_mcap(path)
    assert [m["t"] for m in messages["/joint"]] == [0, 1, 2] and messages["/joint"][2]["log_time_ns"] == 2000


def test_default_decimation_from_scenario(result, tmp_path):
    messages, _ = read_mcap(write_mcap(result, tmp_path / "d.mcap"))
    assert len(messages[f"{NS}/y_axis/reference"]) == len(range(0, result.t.size, result.scenario.log_decimation))
    # without a given origin the log times start at the wall-clock start of the simulation
    first = messages[f"{NS}/y_axis/reference"][0]["log_time_ns"]
    assert first == result.info["started_utc_ns"] > 1_577_836_800 * 10**9      # after 2020-01-01


def test_bad_options(result, tmp_path):
    from gantry.errors import ConfigError, ParameterError

    with pytest.raises(ConfigError, match="compression"):
        write_mcap(result, tmp_path / "x.mcap", compression="gzip")
    with pytest.raises(ParameterError, match="decimation"):
        write_mcap(result, tmp_path / "x.mcap", decimation=0)
    with pytest.raises(ConfigError, match="scene_rate_hz"):
        write_mcap(result, tmp_path / "x.mcap", scene_rate_hz=0.0)
    with pytest.raises(ConfigError, match="exaggeration"):
        write_mcap(result, tmp_path / "x.mcap", exaggeration=-1.0)
