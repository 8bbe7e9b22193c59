"""MCAP logs of simulation runs (protobuf messages; Foxglove-readable, with a 3-D view).

One file per scenario. Log times are wall-clock times: ``log_time`` (and
``publish_time``) = the run start ``log_time_origin_ns`` (nanoseconds since the
Unix epoch, recorded in the ``gantry`` metadata record, with its UTC text
``log_time_origin_utc``) + the simulation time. The runner gives every scenario
of one ``gantry simulate`` / ``gantry run`` the same origin, so the logs of a run
line up on one Foxglove timeline; a log written directly takes the start of its
simulation (``SimulationResult.info["started_utc_ns"]``).

Topics are namespaced per case and controller, ``/<ns>/...`` with
``ns = <case>/<controller>`` (:func:`gantry.io.foxglove.topic_namespace`: the
scenario id without its leading controller, e.g.
``/500mm-smooth-moving/LTI/y_axis/joint``), so that two controllers' logs
opened together overlay instead of colliding. Each signal topic carries one
protobuf message of doubles per logged sample; each channel's schema is a
protobuf FileDescriptorSet (schema encoding ``protobuf``, message type
``gantry.<Message>``, e.g. ``gantry.Joint``). A metadata record ``gantry``
holds the experiment, scenario, controller id, package versions, git commit
(:func:`gantry.provenance.provenance`), the time origin, the namespace and the
scene settings, and a second record ``gantry.units`` the unit of every field.

Signal topics under ``/<ns>/`` and their fields (units in ``gantry.units``;
field number 1 is ``t``, the simulation time [s], the others follow in this
order)::

    y_axis/reference   Reference   r, r_dot                    beam reference
    y_axis/joint       Joint       y, y_meas, e, v, v_est      joint position, error r - y_J, velocities (3.11)
    y_axis/tip         Tip         y, y_meas, e, v             tip
    y_axis/head        HeadY       y, e                        head y-position W(x_H)^T q (2.20), error
    x_axis/head        HeadX       x, x_ref, x_meas, e, v, v_est, F_t, F_f   head along the beam, FIR (3.12)
    y_axis/controller  Controller  u_K, u_tilde, T_1, limit_active
    y_axis/current     Current     i_q                         current command (2.26)
    y_axis/force       Force       F_ty, F_f0, F_fl            belt force, friction at joint and tip (2.16)
    y_axis/scheduling  Scheduling  theta, theta_rate, clamped, rate_clamped   GS scheduling parameter, its rate,
                                                               1 while clamped to the grid / rate bounds
    y_axis/actuator    Actuator    phi_1 (belt drive) or x_T1 (ideal actuator (3.6) output state)

Foxglove topics under ``/<ns>/`` (Foxglove's schemas, :mod:`gantry.io.foxglove`)::

    scene        foxglove.SceneUpdate      beam deflection line, head and carriage boxes, 200 Hz
    transforms   foxglove.FrameTransforms  world -> <ns>/carriage -> <ns>/head, <ns>/tip, 200 Hz
    log          foxglove.Log              run start, motion end, settling instants (INFO); drive limit,
                                           clamped scheduling parameter or rate, simulator warnings (WARNING)

Why protobuf and not JSON (the format up to issue 15): formatting the
decimal text of ~40 numbers per logged sample costs more than simulating the
sample, while a message of doubles is serialized for all samples at once by
numpy (:mod:`gantry.io._mcap_bulk`) and keeps every value exactly. Foxglove
plots both the same way (message path ``/500mm-smooth-moving/LTI/y_axis/joint.e``).
:func:`read_mcap` also reads the earlier logs (JSON, flat topics, times from 0).

The file is written to a temporary file in the target directory and renamed
(atomic).
"""

from __future__ import annotations

import datetime as _dt
import json
import os
import time
from functools import lru_cache
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from gantry._validate import require_int_at_least
from gantry.errors import ConfigError
from gantry.io.results import atomic_write_bytes, to_json

#: topic below the namespace -> {field name in the message: trace name in SimulationResult.signals}
TOPICS: dict[str, dict[str, str]] = {
    "y_axis/reference": {"r": "r", "r_dot": "r_dot"},
    "y_axis/joint": {"y": "y_J", "y_meas": "y_J_meas", "e": "e_J", "v": "v_J", "v_est": "v_J_est"},
    "y_axis/tip": {"y": "y_T", "y_meas": "y_T_meas", "e": "e_T", "v": "v_T"},
    "y_axis/head": {"y": "y_H", "e": "e_H"},
    "x_axis/head": {"x": "x_H", "x_ref": "x_H_ref", "x_meas": "x_H_meas", "e": "e_x", "v": "v_H",
                    "v_est": "v_H_est", "F_t": "F_tx", "F_f": "F_fx"},
    "y_axis/controller": {"u_K": "u_K", "u_tilde": "u_tilde", "T_1": "T_1", "limit_active": "limit_active"},
    "y_axis/current": {"i_q": "i_q"},
    "y_axis/force": {"F_ty": "F_ty", "F_f0": "F_f0", "F_fl": "F_fl"},
    "y_axis/scheduling": {"theta": "theta", "theta_rate": "theta_rate", "clamped": "schedule_clamped",
                          "rate_clamped": "rate_clamped"},
    "y_axis/actuator": {"phi_1": "phi_1", "x_T1": "x_T1"},
}

#: topic below the namespace -> protobuf message type (``gantry.<name>``; the names of the logs before issue 14)
MESSAGES: dict[str, str] = {
    "y_axis/reference": "Reference", "y_axis/joint": "Joint", "y_axis/tip": "Tip", "y_axis/head": "HeadY",
    "x_axis/head": "HeadX", "y_axis/controller": "Controller", "y_axis/current": "Current",
    "y_axis/force": "Force", "y_axis/scheduling": "Scheduling", "y_axis/actuator": "Actuator",
}

#: Foxglove topics below the namespace -> their schema (message type of foxglove-schemas-protobuf)
FOXGLOVE_TOPICS: dict[str, str] = {"scene": "foxglove.SceneUpdate", "transforms": "foxglove.FrameTransforms",
                                   "log": "foxglove.Log"}


def _varint(value: int) -> bytes:
    out = bytearray()
    while True:
        byte = value & 0x7F
        value >>= 7
        if value:
            out.append(byte | 0x80)
        else:
            out.append(byte)
            return bytes(out)


def _field(number: int, payload: bytes | str | int) -> bytes:
    """One protobuf field: length-delimited for bytes/str (wire type 2), varint for int (wire type 0)."""
    if isinstance(payload, int):
        return _varint(number << 3) + _varint(payload)
    data = payload.encode() if isinstance(payload, str) else payload
    return _varint(number << 3 | 2) + _varint(len(data)) + data


@lru_cache(maxsize=64)
def protobuf_schema(message: str, fields: tuple[str, ...]) -> bytes:
    """FileDescriptorSet (google/protobuf/descriptor.proto) of message ``gantry.<message>``: ``double t = 1``,
    then the fields as ``double``, numbered 2, 3, ... in order (proto3)."""
    # FieldDescriptorProto: name 1, number 3, label 4 (LABEL_OPTIONAL = 1), type 5 (TYPE_DOUBLE = 1), json_name 10
    field_protos = b"".join(_field(2, _field(1, f) + _field(3, k + 1) + _field(4, 1) + _field(5, 1) + _field(10, f))
                            for k, f in enumerate(["t", *fields]))
    descriptor = _field(1, message) + field_protos                               # DescriptorProto
    file = (_field(1, f"gantry/{message}.proto") + _field(2, "gantry")
            + _field(4, descriptor) + _field(12, "proto3"))                       # FileDescriptorProto
    return _field(1, file)                                                       # FileDescriptorSet


def protobuf_template(n_fields: int) -> tuple[bytes, tuple[int, ...]]:
    """A message of ``n_fields`` doubles, field numbers 1, 2, ...: its bytes with zero values, and the offsets
    of the values.

    Each field is a key byte (field number << 3 | 1: wire type 1, 64-bit; one byte up to field 15) and
    8 bytes of little-endian double. Every field is written, zeros included, so all messages are
    9 bytes per field.
    """
    if n_fields > 15:
        raise ValueError("protobuf_template: field numbers above 15 need two-byte keys")
    template = b"".join(bytes([(j + 1) << 3 | 1]) + bytes(8) for j in range(n_fields))
    return template, tuple(9 * j + 1 for j in range(n_fields))


def log_time_origin(result: Any, start_time_ns: int | None = None) -> int:
    """The wall-clock origin of a log's times [ns since the Unix epoch]: ``start_time_ns`` if given, else the
    start of the simulation (``result.info["started_utc_ns"]``), else now."""
    if start_time_ns is not None:
        return int(start_time_ns)
    started = getattr(result, "info", {}).get("started_utc_ns")
    return int(started) if started is not None else time.time_ns()


def _utc_text(ns: int) -> str:
    return _dt.datetime.fromtimestamp(ns / 1e9, tz=_dt.timezone.utc).isoformat(timespec="microseconds")


def write_mcap(result: Any, path: str | os.PathLike[str], **options: Any) -> Path:
    """Write one simulation run as an MCAP file at ``path`` (atomic; parent folders are created).

    ``options`` are those of :func:`encode_mcap`.
    """
    return atomic_write_bytes(path, encode_mcap(result, **options))


def encode_mcap(result: Any, *, metadata: Mapping[str, Any] | None = None,
                decimation: int | None = None, compression: str = "zstd", start_time_ns: int | None = None,
                namespace: str | None = None, scene: bool = True, scene_rate_hz: float | None = None,
                exaggeration: float | None = None) -> bytes:
    """One simulation run as the bytes of an MCAP file.

    Parameters
    ----------
    result : gantry.simulation.SimulationResult
        The run to log (traces at the control rate).
    metadata : mapping, keyword-only
        Extra metadata (e.g. ``{"experiment": "table_4_1"}``); merged into the
        ``gantry`` record together with provenance, scenario and controller id.
    decimation : int, keyword-only
        Log every n-th control sample; default the scenario's
        ``log_decimation`` (10: 1 kHz at T = 1e-4 s).
    compression : {"zstd", "lz4", "none"}, keyword-only
        Chunk compression.
    start_time_ns : int, keyword-only
        Wall-clock time of simulation time 0 [ns since the Unix epoch]
        (:func:`log_time_origin`); default the start of the simulation.
    namespace : str, keyword-only
        Topic namespace; default :func:`gantry.io.foxglove.topic_namespace` of the scenario and controller.
    scene : bool, keyword-only
        Log the 3-D scene and its frame tree (needs ``result.deflection``).
    scene_rate_hz : float, keyword-only
        Scene rate; default :data:`gantry.io.foxglove.SCENE_RATE_HZ` (200 Hz).
    exaggeration : float, keyword-only
        Bending exaggeration of the scene; default :func:`gantry.io.foxglove.exaggeration_factor`.

    Returns
    -------
    pathlib.Path
        The written file.
    """
    from gantry.io import foxglove as fx
    from gantry.io._mcap_bulk import BulkChannel, ChannelGroup, SparseChannel, mcap_bytes
    from gantry.provenance import provenance

    if compression not in ("zstd", "lz4", "none"):
        raise ConfigError(f"The 'compression' parameter must be one of ['zstd', 'lz4', 'none']. "
                          f"Got {compression!r} instead.")
    if decimation is None:
        decimation = int(getattr(result.scenario, "log_decimation", 10))
    decimation = require_int_at_least("decimation", decimation, 1)
    rate = fx.SCENE_RATE_HZ if scene_rate_hz is None else float(scene_rate_hz)
    if not rate > 0.0:
        raise ConfigError(f"The 'scene_rate_hz' parameter must be > 0. Got {scene_rate_hz!r} instead.")
    if exaggeration is not None and not float(exaggeration) > 0.0:
        raise ConfigError(f"The 'exaggeration' parameter must be > 0. Got {exaggeration!r} instead.")
    ns = namespace.strip("/") if namespace else fx.topic_namespace(result.name, result.controller_id)
    origin = log_time_origin(result, start_time_ns)
    t_all = np.asarray(result.t)
    log_all = origin + np.round(t_all * 1e9).astype(np.int64)
    t = t_all[::decimation]
    channels = []
    for topic, fields in TOPICS.items():
        present = [f for f, sig in fields.items() if sig in result.signals]
        if not present:
            continue
        values = np.empty((t.size, len(present) + 1))
        values[:, 0] = t
        for j, f in enumerate(present, start=1):
            values[:, j] = np.asarray(result.signals[fields[f]])[::decimation]
        template, offsets = protobuf_template(len(present) + 1)
        name = MESSAGES[topic]
        channels.append(BulkChannel(topic=f"/{ns}/{topic}", message_encoding="protobuf", schema_name=f"gantry.{name}",
                                    schema_encoding="protobuf", schema_data=protobuf_schema(name, tuple(present)),
                                    template=template, value_offsets=offsets, values=values))
    groups = [ChannelGroup(channels, log_all[::decimation], np.arange(0, t_all.size, decimation))]
    meta: dict[str, str] = {
        "scenario": result.name, "controller_id": result.controller_id,
        "experiment": str(result.info.get("experiment", "")),
        "decimation": str(decimation), "sampling_time_s": str(result.info.get("T", "")),
        "metrics": to_json(result.metrics.as_dict()), "info": to_json(result.info),
        "log_time_origin_ns": str(origin), "log_time_origin_utc": _utc_text(origin), "topic_namespace": f"/{ns}",
    }
    frames = fx.scene_frames(result, ns, log_all, rate_hz=rate, exaggeration=exaggeration) if scene else None
    if frames is not None:
        fschemas = _foxglove_schemas()
        bulk = []
        for topic, (lay, vals, ints) in (("scene", frames.scene), ("transforms", frames.transforms)):
            bulk.append(BulkChannel(topic=f"/{ns}/{topic}", message_encoding="protobuf",
                                    schema_name=FOXGLOVE_TOPICS[topic], schema_encoding="protobuf",
                                    schema_data=fschemas[FOXGLOVE_TOPICS[topic]], template=lay.template,
                                    value_offsets=lay.doubles, values=vals, varint_offsets=lay.varints,
                                    varints=ints))
        groups.append(ChannelGroup(bulk, log_all[frames.samples], frames.samples))
        meta.update({"scene.exaggeration": f"{frames.exaggeration:g}", "scene.rate_hz": f"{rate:g}",
                     "scene.frames": f"world -> {ns}/carriage -> {ns}/head, {ns}/tip",
                     "scene.drawing": "beam point j at (x_j, k (W(x_j)^T q - y_J), 0) in the carriage frame, "
                                      "k = scene.exaggeration; carriage at (0, y_J, 0) in world, to scale"})
    log_ns, log_msgs = fx.log_messages(result, origin)
    sparse = [SparseChannel(topic=f"/{ns}/log", message_encoding="protobuf", schema_name="foxglove.Log",
                            schema_encoding="protobuf", schema_data=_foxglove_schemas()["foxglove.Log"],
                            log_time_ns=log_ns, messages=log_msgs)]
    prov = provenance()
    meta["git_commit"] = str(prov.get("git_commit", "unknown"))
    meta["versions"] = json.dumps(prov.get("versions", {}))
    meta["created_utc"] = str(prov.get("created_utc", ""))
    for key, val in (metadata or {}).items():
        meta[str(key)] = val if isinstance(val, str) else to_json(val).strip()
    units = {k: str(v) for k, v in result.units.items()}
    return mcap_bytes(groups, sparse=sparse, metadata={"gantry": meta, "gantry.units": units},
                      compression=compression)


@lru_cache(maxsize=1)
def _foxglove_schemas() -> dict[str, bytes]:
    """FileDescriptorSets of the Foxglove schemas used (from foxglove-schemas-protobuf)."""
    from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
    from foxglove_schemas_protobuf.Log_pb2 import Log
    from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

    from gantry.io.foxglove import descriptor_set

    return {cls.DESCRIPTOR.full_name: descriptor_set(cls) for cls in (SceneUpdate, FrameTransforms, Log)}


def _read_varint(buf: bytes, i: int) -> tuple[int, int]:
    value, shift = 0, 0
    while True:
        b = buf[i]
        i += 1
        value |= (b & 0x7F) << shift
        shift += 7
        if not b & 0x80:
            return value, i


def _parse_protobuf(buf: bytes) -> dict[int, list]:
    """Field number -> values of a protobuf message: int (varint), float (64-bit: double), bytes (length-delimited)."""
    out: dict[int, list] = {}
    i = 0
    while i < len(buf):
        key, i = _read_varint(buf, i)
        number, wire = key >> 3, key & 7
        if wire == 0:
            val, i = _read_varint(buf, i)
        elif wire == 1:
            val = float(np.frombuffer(buf, dtype="<f8", count=1, offset=i)[0])
            i += 8
        elif wire == 2:
            ln, i = _read_varint(buf, i)
            val, i = buf[i:i + ln], i + ln
        else:
            raise ValueError(f"unsupported protobuf wire type {wire}")
        out.setdefault(number, []).append(val)
    return out


def _schema_fields(schema_data: bytes) -> dict[int, str]:
    """Field number -> name of the message of a FileDescriptorSet written by :func:`protobuf_schema`."""
    file = _parse_protobuf(schema_data)[1][0]               # FileDescriptorSet.file
    message = _parse_protobuf(file)[4][0]                   # FileDescriptorProto.message_type
    fields = (_parse_protobuf(f) for f in _parse_protobuf(message)[2])   # DescriptorProto.field
    return {f[3][0]: f[1][0].decode() for f in fields}      # number -> name


def read_mcap(path: str | os.PathLike[str]) -> tuple[dict[str, list[dict]], dict[str, dict[str, str]]]:
    """Read a gantry MCAP file back: the signal messages per topic and the metadata records.

    Returns
    -------
    messages : dict of topic -> list of dict
        The decoded ``gantry.*`` messages (and the JSON messages of logs before issue 15) in log-time
        order, each with ``log_time_ns``; the Foxglove topics (``foxglove.*`` schemas) are left out:
        read them with the mcap reader and the classes of foxglove-schemas-protobuf.
    metadata : dict of name -> dict
        The metadata records (``gantry``, ``gantry.units``).
    """
    from mcap.reader import make_reader

    messages: dict[str, list[dict]] = {}
    fields: dict[int, dict[int, str]] = {}
    with open(path, "rb") as fh:
        reader = make_reader(fh)
        for schema, channel, message in reader.iter_messages(log_time_order=True):
            if schema is not None and schema.name.startswith("foxglove."):
                continue
            if channel.message_encoding == "protobuf":
                if channel.id not in fields:
                    fields[channel.id] = _schema_fields(schema.data)
                names = fields[channel.id]
                rec = {names[k]: v[0] for k, v in _parse_protobuf(message.data).items()}
            else:  # JSON logs written before issue 15
                rec = json.loads(message.data)
            rec["log_time_ns"] = message.log_time
            messages.setdefault(channel.topic, []).append(rec)
        fh.seek(0)
        reader = make_reader(fh)
        meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    return messages, meta
