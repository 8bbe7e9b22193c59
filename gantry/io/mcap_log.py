"""MCAP logs of simulation runs (protobuf messages; Foxglove-readable).

One file per scenario. Each topic carries one protobuf message per logged
sample, all fields ``double``; ``log_time`` and ``publish_time`` are the
simulation time in nanoseconds. Each channel's schema is a protobuf
FileDescriptorSet (schema encoding ``protobuf``, message type
``gantry.<Topic>``, e.g. ``gantry.Joint``), as Foxglove and the MCAP tools
expect. A metadata record ``gantry`` holds the experiment, scenario,
controller id, package versions and git commit
(:func:`gantry.provenance.provenance`), and a second record ``gantry.units``
the unit of every field.

Topics and fields (units in ``gantry.units``; field number 1 is ``t``, the
simulation time [s], the others follow in this order)::

    /reference   r, r_dot                     beam reference
    /joint       y, y_meas, e, v, v_est       joint position, error r - y_J, velocities (3.11)
    /tip         y, y_meas, e, v              tip
    /head_y      y, e                         head y-position W(x_H)^T q (2.20), error
    /head_x      x, x_ref, x_meas, e, v, v_est, F_t, F_f   head along the beam, FIR (3.12)
    /controller  u_K, u_tilde, T_1, limit_active
    /current     i_q                          current command (2.26)
    /force       F_ty, F_f0, F_fl             belt force, friction at joint and tip (2.16)
    /scheduling  theta, theta_rate            GS scheduling parameter and its rate
    /actuator    phi_1 (belt drive) or x_T1 (ideal actuator (3.6) output state)

Why protobuf and not JSON (the format up to issue 15): formatting the
decimal text of ~40 numbers per logged sample costs more than simulating the
sample, while a message of doubles is serialized for all samples at once by
numpy (:mod:`gantry.io._mcap_bulk`) and keeps every value exactly. Foxglove
plots both the same way (message path ``/joint.e``). :func:`read_mcap` also
reads the earlier JSON logs.

The file is written to a temporary file in the target directory and renamed
(atomic).
"""

from __future__ import annotations

import json
import os
from functools import lru_cache
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from gantry._validate import require_int_at_least
from gantry.errors import ConfigError
from gantry.io.results import atomic_write_bytes, to_json

#: topic -> {field name in the message: trace name in SimulationResult.signals}
TOPICS: dict[str, dict[str, str]] = {
    "/reference": {"r": "r", "r_dot": "r_dot"},
    "/joint": {"y": "y_J", "y_meas": "y_J_meas", "e": "e_J", "v": "v_J", "v_est": "v_J_est"},
    "/tip": {"y": "y_T", "y_meas": "y_T_meas", "e": "e_T", "v": "v_T"},
    "/head_y": {"y": "y_H", "e": "e_H"},
    "/head_x": {"x": "x_H", "x_ref": "x_H_ref", "x_meas": "x_H_meas", "e": "e_x", "v": "v_H",
                "v_est": "v_H_est", "F_t": "F_tx", "F_f": "F_fx"},
    "/controller": {"u_K": "u_K", "u_tilde": "u_tilde", "T_1": "T_1", "limit_active": "limit_active"},
    "/current": {"i_q": "i_q"},
    "/force": {"F_ty": "F_ty", "F_f0": "F_f0", "F_fl": "F_fl"},
    "/scheduling": {"theta": "theta", "theta_rate": "theta_rate"},
    "/actuator": {"phi_1": "phi_1", "x_T1": "x_T1"},
}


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


def message_name(topic: str) -> str:
    """Protobuf message type of a topic: ``/head_x`` -> ``HeadX``."""
    return "".join(part.capitalize() for part in topic.strip("/").split("_"))


@lru_cache(maxsize=64)
def protobuf_schema(topic: str, fields: tuple[str, ...]) -> bytes:
    """FileDescriptorSet (google/protobuf/descriptor.proto) of the topic's message: ``double t = 1``, then
    the fields as ``double``, numbered 2, 3, ... in order (proto3)."""
    # FieldDescriptorProto: name 1, number 3, label 4 (LABEL_OPTIONAL = 1), type 5 (TYPE_DOUBLE = 1), json_name 10
    field_protos = b"".join(_field(2, _field(1, f) + _field(3, k + 1) + _field(4, 1) + _field(5, 1) + _field(10, f))
                            for k, f in enumerate(["t", *fields]))
    message = _field(1, message_name(topic)) + field_protos                     # DescriptorProto
    file = (_field(1, f"gantry/{topic.strip('/')}.proto") + _field(2, "gantry")
            + _field(4, message) + _field(12, "proto3"))                          # FileDescriptorProto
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


def write_mcap(result: Any, path: str | os.PathLike[str], *, metadata: Mapping[str, Any] | None = None,
               decimation: int | None = None, compression: str = "zstd") -> Path:
    """Write one simulation run as an MCAP file (atomic).

    Parameters
    ----------
    result : gantry.simulation.SimulationResult
        The run to log (traces at the control rate).
    path : path-like
        Target file (``.mcap``); parent directories are created.
    metadata : mapping, keyword-only
        Extra metadata (e.g. ``{"experiment": "table_4_1"}``); merged into the
        ``gantry`` record together with provenance, scenario and controller id.
    decimation : int, keyword-only
        Log every n-th control sample; default the scenario's
        ``log_decimation`` (10: 1 kHz at T = 1e-4 s).
    compression : {"zstd", "lz4", "none"}, keyword-only
        Chunk compression.

    Returns
    -------
    pathlib.Path
        The written file.
    """
    from gantry.io._mcap_bulk import BulkChannel, mcap_bytes
    from gantry.provenance import provenance

    if compression not in ("zstd", "lz4", "none"):
        raise ConfigError(f"The 'compression' parameter must be one of ['zstd', 'lz4', 'none']. "
                          f"Got {compression!r} instead.")
    if decimation is None:
        decimation = int(getattr(result.scenario, "log_decimation", 10))
    decimation = require_int_at_least("decimation", decimation, 1)
    t = np.asarray(result.t)[::decimation]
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
        channels.append(BulkChannel(topic=topic, message_encoding="protobuf", schema_name=f"gantry.{message_name(topic)}",
                                    schema_encoding="protobuf", schema_data=protobuf_schema(topic, tuple(present)),
                                    template=template, value_offsets=offsets, values=values))
    meta = {
        "scenario": result.name, "controller_id": result.controller_id,
        "experiment": str(result.info.get("experiment", "")),
        "decimation": str(decimation), "sampling_time_s": str(result.info.get("T", "")),
        "metrics": to_json(result.metrics.as_dict()), "info": to_json(result.info),
    }
    prov = provenance()
    meta["git_commit"] = str(prov.get("git_commit", "unknown"))
    meta["versions"] = json.dumps(prov.get("versions", {}))
    meta["created_utc"] = str(prov.get("created_utc", ""))
    for key, val in (metadata or {}).items():
        meta[str(key)] = val if isinstance(val, str) else to_json(val).strip()
    units = {k: str(v) for k, v in result.units.items()}
    log_ns = np.round(t * 1e9).astype(np.int64)
    data = mcap_bytes(channels, log_ns, np.arange(0, np.asarray(result.t).size, decimation),
                      metadata={"gantry": meta, "gantry.units": units}, compression=compression)
    return atomic_write_bytes(path, data)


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
    """Read a gantry MCAP file back: messages per topic and the metadata records.

    Returns
    -------
    messages : dict of topic -> list of dict
        Decoded JSON messages in log-time order, each with ``log_time_ns``.
    metadata : dict of name -> dict
        The metadata records (``gantry``, ``gantry.units``).
    """
    from mcap.reader import make_reader

    messages: dict[str, list[dict]] = {}
    fields: dict[int, dict[int, str]] = {}
    with open(path, "rb") as fh:
        reader = make_reader(fh)
        for schema, channel, message in reader.iter_messages(log_time_order=True):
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
