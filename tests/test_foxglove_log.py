"""The Foxglove view of an MCAP log (gantry.io.foxglove): every message validated against its schema.

References: google.protobuf decodes each message with the class built from the FileDescriptorSet stored
in the file (no unknown bytes allowed), the stored schemas are compared with Foxglove's own
(foxglove-schemas-protobuf), and the drawn geometry is checked against the simulator's own traces
(joint, tip and head y-positions, computed in the kernel from W(0), W(l) and W(x_H)).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.interpolate import CubicSpline

from gantry.io import foxglove as fx
from gantry.io.mcap_log import FOXGLOVE_TOPICS, TOPICS, write_mcap
from gantry.motion.profile import head_profile, thesis_profile
from gantry.params import PROTOTYPE
from gantry.simulation import Scenario, simulate
from gantry.simulation.baseline import baseline_pid

T_2020_NS = 1_577_836_800 * 10**9      # 2020-01-01T00:00:00Z


@pytest.fixture(scope="module")
def run():
    # 0.5 m smooth move: the rigid-body force (3.15) exceeds the 900 N drive limit, so the limit is hit
    sc = Scenario(name="baseline-PID-500mm-smooth-moving", beam_profile=thesis_profile(500, "smooth"),
                  horizon=0.4, controller=baseline_pid(), head_profile=head_profile(x_start=0.2, x_end=0.6))
    return simulate(sc)


@pytest.fixture(scope="module")
def log(run, tmp_path_factory):
    """Every message of the written log, decoded with the classes built from the file's own schemas."""
    from google.protobuf import descriptor_pool, descriptor_pb2, message_factory
    from mcap.reader import make_reader

    path = write_mcap(run, tmp_path_factory.mktemp("fx") / "run.mcap")
    out = {"messages": [], "schemas": {}, "path": path}
    with open(path, "rb") as fh:
        reader = make_reader(fh)
        summary = reader.get_summary()
        classes = {}
        for ch in summary.channels.values():
            schema = summary.schemas[ch.schema_id]
            pool = descriptor_pool.DescriptorPool()
            fds = descriptor_pb2.FileDescriptorSet.FromString(schema.data)
            for f in fds.file:
                pool.Add(f)
            classes[ch.id] = message_factory.GetMessageClass(pool.FindMessageTypeByName(schema.name))
            out["schemas"][ch.topic] = (schema.name, fds)
        for schema, channel, message in reader.iter_messages(log_time_order=False):   # file order
            out["messages"].append((channel.topic, message.log_time, message.publish_time,
                                    classes[channel.id].FromString(message.data)))
        fh.seek(0)
        out["meta"] = {m.name: dict(m.metadata) for m in make_reader(fh).iter_metadata()}
    return out


def _unknown(msg) -> int:
    """Number of unknown fields in ``msg`` and its sub-messages (bytes the schema does not describe)."""
    from google.protobuf.unknown_fields import UnknownFieldSet

    n = len(UnknownFieldSet(msg))
    for fd, value in msg.ListFields():
        if fd.message_type is None:
            continue
        for sub in (value if fd.is_repeated else [value]):
            n += _unknown(sub)
    return n


def test_every_message_validates_against_its_schema(log):
    assert log["messages"]
    for topic, _lt, _pt, msg in log["messages"]:
        assert _unknown(msg) == 0, topic
        assert msg.IsInitialized(), topic


def test_foxglove_channels_use_foxglove_schemas(log):
    # the stored schemas are Foxglove's well-known ones, as packaged by foxglove-schemas-protobuf
    from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
    from foxglove_schemas_protobuf.Log_pb2 import Log
    from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
    from google.protobuf import descriptor_pb2

    ns = log["meta"]["gantry"]["topic_namespace"]
    for cls in (SceneUpdate, FrameTransforms, Log):
        topic = next(t for t, s in FOXGLOVE_TOPICS.items() if s == cls.DESCRIPTOR.full_name)
        name, fds = log["schemas"][f"{ns}/{topic}"]
        assert name == cls.DESCRIPTOR.full_name
        expected = descriptor_pb2.FileDescriptorProto()
        cls.DESCRIPTOR.file.CopyToProto(expected)
        stored = next(f for f in fds.file if f.name == cls.DESCRIPTOR.file.name)
        assert stored.message_type == expected.message_type


def test_topics_and_times(log, run):
    ns = log["meta"]["gantry"]["topic_namespace"]
    assert ns == "/500mm-smooth-moving/baseline-PID"          # case first, then the controller
    topics = {t for t, *_ in log["messages"]}
    assert topics == {f"{ns}/{t}" for t in TOPICS} | {f"{ns}/{t}" for t in FOXGLOVE_TOPICS}
    times = np.array([lt for _t, lt, _p, _m in log["messages"]], dtype=np.int64)
    assert np.all(np.diff(times) >= 0)                         # written in log-time order
    assert times.min() > T_2020_NS                             # wall clock: Foxglove's timeline is not 1970
    origin = int(log["meta"]["gantry"]["log_time_origin_ns"])
    assert origin == run.info["started_utc_ns"] == times.min()
    assert times.max() == origin + round(run.t[-1] * 1e9)
    # the time stamps inside the Foxglove messages equal the log times
    for topic, lt, pt, msg in log["messages"]:
        assert pt == lt
        stamps = ([e.timestamp for e in msg.entities] if topic.endswith("/scene") else
                  [tf.timestamp for tf in msg.transforms] if topic.endswith("/transforms") else
                  [msg.timestamp] if topic.endswith("/log") else [])
        for s in stamps:
            assert s.seconds * 10**9 + s.nanos == lt, topic


def test_scene_draws_the_deflection_line(log, run):
    g = log["meta"]["gantry"]
    ns = g["topic_namespace"].strip("/")
    k = float(g["scene.exaggeration"])
    origin = int(g["log_time_origin_ns"])
    scenes = [(lt, m) for t, lt, _p, m in log["messages"] if t.endswith("/scene")]
    tfs = [(lt, m) for t, lt, _p, m in log["messages"] if t.endswith("/transforms")]
    assert len(scenes) == len(tfs) == len(range(0, run.t.size, 50))          # 200 Hz
    bend_max = 0.0
    for (lt, scene), (lt2, tf) in zip(scenes, tfs, strict=True):
        assert lt == lt2
        i = int(round((lt - origin) / 1e9 / 1e-4))                            # control sample
        yJ, yT, yH, xH = (float(run[n][i]) for n in ("y_J", "y_T", "y_H", "x_H"))
        beam = next(e for e in scene.entities if e.id == f"{ns}/beam")
        assert beam.frame_id == f"{ns}/carriage"
        x = np.array([p.x for p in beam.lines[0].points])
        y = np.array([p.y for p in beam.lines[0].points])
        assert x[0] == 0.0 and x[-1] == pytest.approx(PROTOTYPE.beam.l)       # joint ... tip
        assert y[0] / k == pytest.approx(0.0, abs=1e-12)                         # W(0)^T q - y_J
        assert y[-1] / k + yJ == pytest.approx(yT, abs=1e-12)                   # W(l)^T q = y_T of the kernel
        # the head sits on the drawn line: spline through the stations at x_H vs the kernel's W(x_H)^T q
        bend = yH - yJ
        assert CubicSpline(x, y)(xH) / k == pytest.approx(bend, abs=2e-3 * max(1e-6, np.max(np.abs(y)) / k))
        bend_max = max(bend_max, float(np.max(np.abs(y))) / k)
        frames = {t.child_frame_id: t for t in tf.transforms}
        assert frames[f"{ns}/carriage"].parent_frame_id == "world"
        assert frames[f"{ns}/carriage"].translation.y == pytest.approx(yJ, abs=1e-15)
        assert frames[f"{ns}/head"].parent_frame_id == f"{ns}/carriage"
        assert frames[f"{ns}/head"].translation.x == pytest.approx(xH, abs=1e-15)
        assert frames[f"{ns}/head"].translation.y == pytest.approx(k * bend, abs=1e-12)
        assert frames[f"{ns}/tip"].translation.x == pytest.approx(PROTOTYPE.beam.l)
        assert frames[f"{ns}/tip"].translation.y == pytest.approx(y[-1], abs=1e-12)
        assert all(t.rotation.w == 1.0 for t in tf.transforms)
    # the exaggeration draws the largest bending at a tenth of the beam length or less (1-2-5 steps)
    assert 0.04 * PROTOTYPE.beam.l < k * bend_max <= 0.1 * PROTOTYPE.beam.l * (1 + 1e-12)


def test_log_lines(log, run):
    g = log["meta"]["gantry"]
    origin = int(g["log_time_origin_ns"])
    lines = [(lt, m.level, m.message) for t, lt, _p, m in log["messages"] if t.endswith("/log")]
    text = [s for _lt, _lv, s in lines]
    assert text[0].startswith("run start")
    t_motion = run.info["motion_duration"]
    assert (origin + round(t_motion * 1e9), 2, f"end of the beam motion (t = {t_motion * 1e3:.1f} ms)") in lines
    # the drive limit: one WARNING at the start of each interval of the simulator's limit_active trace
    active = np.asarray(run["limit_active"]) > 0.5
    assert active.any()
    starts = np.flatnonzero(active & ~np.concatenate([[False], active[:-1]]))
    limit = [(lt, lv) for lt, lv, s in lines if s.startswith("drive force limit (900 N)")]
    assert [lt for lt, _lv in limit] == [origin + round(run.t[i] * 1e9) for i in starts[:fx.MAX_EVENT_LINES]]
    assert {lv for _lt, lv in limit} == {3}                                       # WARNING
    st = run.metrics.joint
    if st.settled:
        assert any(s == f"joint settled into +-10 µm at {st.time_ms:.1f} ms" for s in text)
    else:
        assert "joint not settled within the horizon" in text


def test_clamped_scheduling_parameter_is_logged(run):
    # a synthetic clamp trace: two intervals -> two WARNING lines at their first samples, with their lengths
    clamp = np.zeros(run.t.size)
    clamp[100:130] = 1.0
    clamp[2000:2001] = 1.0
    fake = dataclasses.replace(run, signals={**run.signals, "schedule_clamped": clamp})
    ev = [(t, lv, s) for t, lv, s in fx.log_events(fake) if "scheduling grid" in s]
    assert [(round(t, 9), lv) for t, lv, _s in ev] == [(0.01, 3), (0.2, 3)]
    assert ev[0][2].endswith("from 10.0 ms for 3.0 ms") and ev[1][2].endswith("for 0.1 ms")


@pytest.mark.parametrize("bending, length, k", [(2e-3, 1.0, 50.0), (3e-3, 1.0, 20.0), (1.1e-6, 1.0, 5e4),
                                                (0.0, 1.0, 1.0), (0.5, 1.0, 1.0)])
def test_exaggeration_factor(bending, length, k):
    assert fx.exaggeration_factor(bending, length) == pytest.approx(k)


@pytest.mark.parametrize("scenario, controller, ns", [
    ("LTI-500mm-smooth-moving", "LTI", "500mm-smooth-moving/LTI"),
    ("LTI-1.67-500mm-bang-bang-0.4", "LTI-1.67", "500mm-bang-bang-0.4/LTI-1.67"),
    ("my run", "GS2", "my_run/GS2"),
    ("GS2", "GS2", "GS2/GS2")])
def test_topic_namespace(scenario, controller, ns):
    assert fx.topic_namespace(scenario, controller) == ns


def test_scene_preview_reads_the_logged_geometry(log, run):
    from gantry.reports.scene_view import read_scene, scene_figure

    frames = read_scene(log["path"])
    k = np.arange(0, run.t.size, 50)
    assert [round(f["t"], 9) for f in frames] == [round(float(x), 9) for x in run.t[k]]
    np.testing.assert_allclose([f["head"][0] for f in frames], run["x_H"][k], atol=1e-15)
    np.testing.assert_allclose([f["carriage_y"] for f in frames], run["y_J"][k], atol=1e-15)
    fig = scene_figure(log["path"], times=[0.1, 0.2, 0.3])
    assert len(fig.axes[0].get_lines()) == 2 * 3 + 1          # a beam line and a head marker per instant, the axis


def test_view_plan_lists_the_logs_and_how_to_open_them(log, tmp_path):
    from typer.testing import CliRunner

    from cli.main import app
    from gantry.errors import ConfigError
    from gantry.runner.view import view_plan

    g = log["meta"]["gantry"]
    plan = view_plan(log["path"].parent)
    (entry,) = plan.logs
    assert entry.path == log["path"] and entry.namespace == g["topic_namespace"]
    assert entry.origin_utc == g["log_time_origin_utc"] and entry.exaggeration == g["scene.exaggeration"]
    assert any(f"{g['topic_namespace']}/scene" in s for s in plan.steps)
    with pytest.raises(ConfigError, match="no MCAP log"):
        view_plan(tmp_path)
    out = CliRunner().invoke(app, ["view", str(log["path"])])
    assert out.exit_code == 0 and f"{g['topic_namespace']}/log" in out.output
    assert CliRunner().invoke(app, ["view", str(tmp_path / "missing")]).exit_code == 2


def test_gantry_view_writes_a_layout_whose_topics_and_fields_are_in_the_run(tmp_path):
    # issue 28: `gantry view` printed four manual steps; every topic and message path of the layout exists
    import json

    from mcap.reader import make_reader
    from small_experiments import small_lti
    from typer.testing import CliRunner

    from cli.main import app
    from gantry.io.mcap_log import read_mcap
    from gantry.runner.view import layout_topics

    (tmp_path / "v.yaml").write_text(small_lti("v", (10,), horizon=0.2).replace("mcap: false", "mcap: true"))
    runner = CliRunner()
    assert runner.invoke(app, ["simulate", str(tmp_path / "v.yaml"), "--results", str(tmp_path / "r")]).exit_code == 0
    res = runner.invoke(app, ["view", str(tmp_path / "r" / "v"), "--layout", str(tmp_path / "layout.json")])
    assert res.exit_code == 0, res.output
    layout = json.loads((tmp_path / "layout.json").read_text())
    assert set(layout["configById"]) == {"3D!gantry", "Plot!gantry", "RosOut!gantry"}
    (mcap,) = (tmp_path / "r" / "v" / "scenarios").glob("*.mcap")
    with open(mcap, "rb") as fh:
        channels = {c.topic for c in make_reader(fh).get_summary().channels.values()}
    messages, _ = read_mcap(mcap)
    named = layout_topics(layout)
    assert len(named) == 5       # scene, transforms, joint.e, tip.e, log
    for topic, fld in named:
        assert topic in channels, topic
        if fld is not None:
            assert fld in messages[topic][0], (topic, fld)
