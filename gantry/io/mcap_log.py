"""MCAP logs of simulation runs (JSON messages with JSON schemas; Foxglove-readable).

One file per scenario. Each topic carries one JSON object per logged sample;
``log_time`` and ``publish_time`` are the simulation time in nanoseconds. A
metadata record ``gantry`` holds the experiment, scenario, controller id,
package versions and git commit (:func:`gantry.provenance.provenance`), and a
second record ``gantry.units`` the unit of every field.

Topics and fields (units in ``gantry.units``)::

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

The file is written to a temporary file in the target directory and renamed
(atomic).
"""

from __future__ import annotations

import io
import json
import os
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


def _schema(topic: str, fields: Mapping[str, str], units: Mapping[str, str]) -> dict:
    props: dict[str, Any] = {"t": {"type": "number", "description": "simulation time [s]"}}
    for f, sig in fields.items():
        props[f] = {"type": "number", "description": f"{sig} [{units.get(sig, '')}]"}
    return {"type": "object", "title": f"gantry{topic.replace('/', '.')}", "properties": props,
            "required": list(props)}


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
    from mcap.writer import CompressionType, Writer

    from gantry.provenance import provenance

    comp = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4, "none": CompressionType.NONE}
    if compression not in comp:
        raise ConfigError(f"The 'compression' parameter must be one of {list(comp)}. Got {compression!r} instead.")
    if decimation is None:
        decimation = int(getattr(result.scenario, "log_decimation", 10))
    decimation = require_int_at_least("decimation", decimation, 1)
    t = np.asarray(result.t)
    idx = np.arange(0, t.size, decimation)
    buf = io.BytesIO()
    writer = Writer(buf, compression=comp[compression])
    writer.start(profile="", library="gantry")
    channels: dict[str, tuple[int, dict[str, np.ndarray]]] = {}
    for topic, fields in TOPICS.items():
        present = {f: np.asarray(result.signals[s]) for f, s in fields.items() if s in result.signals}
        if not present:
            continue
        schema = _schema(topic, {f: fields[f] for f in present}, result.units)
        sid = writer.register_schema(name=schema["title"], encoding="jsonschema",
                                     data=json.dumps(schema).encode())
        cid = writer.register_channel(topic=topic, message_encoding="json", schema_id=sid)
        channels[topic] = (cid, present)
    for k in idx:
        ns = int(round(float(t[k]) * 1e9))
        for topic, (cid, present) in channels.items():
            msg = {"t": float(t[k])}
            for f, arr in present.items():
                msg[f] = float(arr[k])
            writer.add_message(channel_id=cid, log_time=ns, publish_time=ns, sequence=int(k),
                               data=json.dumps(msg).encode())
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
    writer.add_metadata(name="gantry", data=meta)
    writer.add_metadata(name="gantry.units", data={k: str(v) for k, v in result.units.items()})
    writer.finish()
    return atomic_write_bytes(path, buf.getvalue())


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
    with open(path, "rb") as fh:
        reader = make_reader(fh)
        for _schema_, channel, message in reader.iter_messages(log_time_order=True):
            rec = json.loads(message.data)
            rec["log_time_ns"] = message.log_time
            messages.setdefault(channel.topic, []).append(rec)
        fh.seek(0)
        reader = make_reader(fh)
        meta = {m.name: dict(m.metadata) for m in reader.iter_metadata()}
    return messages, meta
