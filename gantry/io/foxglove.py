"""Foxglove messages of a simulated run: the 3-D scene, its frame tree and the log lines (issue 14).

The schemas are Foxglove's own (``foxglove.SceneUpdate``, ``foxglove.FrameTransforms``,
``foxglove.Log``), taken from the maintained ``foxglove-schemas-protobuf`` package: each
channel's schema is the FileDescriptorSet of the message and of the files it imports
(:func:`descriptor_set`), as the Foxglove app and the MCAP tools expect.

**The scene** (:func:`scene_channels`), drawn at ``SCENE_RATE_HZ`` (200 Hz):

* frames: ``world`` -> ``<ns>/carriage`` (translation (0, y_J, 0): the joint, carried by
  the y-axis; the rigid motion is drawn to scale) -> ``<ns>/head`` (x_H, k (y_H - y_J), 0)
  and ``<ns>/tip`` (l, k (y_T - y_J), 0);
* entities: the beam, a line strip in ``<ns>/carriage`` through the deflection line
  w(x_j, t) = W(x_j)^T q(t) (2.8) at ``N_STATIONS`` stations, drawn as (x_j, k (w - y_J), 0);
  the head, a box in ``<ns>/head``; the carriage, a box in ``<ns>/carriage``.

k is the **exaggeration factor** of the bending (the beam bends by micrometres to
millimetres while it travels 0.5 m): by default the 1-2-5 number that draws the largest
bending of the run at about a tenth of the beam length (:func:`exaggeration_factor`); it is
recorded in the log's metadata (``scene.exaggeration``).

Speed: the scene's messages have a fixed layout (every value written, the time stamps as
5-byte varints, which protobuf parsers accept), so they are serialized for all frames at once
like the other topics (:class:`Layout`, :mod:`gantry.io._mcap_bulk`); building them one by
one with the protobuf classes costs tens of microseconds per frame.

**The log lines** (:func:`log_messages`): run start, end of the motion, each settling instant
(INFO), every interval in which the drive force limit, the scheduling grid border or the rate
bound clamped a value, and the simulator's warnings (WARNING).
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import lru_cache
from typing import Any, Callable

import numpy as np

#: rate of the 3-D scene and frame tree [Hz]
SCENE_RATE_HZ = 200.0
#: largest number of log lines per kind of event (the rest are summarized in one line)
MAX_EVENT_LINES = 50
#: the drawn bending, k max |w(x, t) - y_J(t)|, is about this fraction of the beam length
EXAGGERATION_TARGET = 0.1

_DOUBLE_SENTINEL = 1.2345678901234567e300
_VARINT_SENTINEL = 1 << 28          # 5-byte varints from 2**28 on


def descriptor_set(message_class: Any) -> bytes:
    """Serialized FileDescriptorSet of a protobuf message class and of every file it imports."""
    from google.protobuf import descriptor_pb2

    files: list[Any] = []

    def add(fd: Any) -> None:
        if fd.name in (f.name for f in files):
            return
        for dep in fd.dependencies:
            add(dep)
        files.append(fd)

    add(message_class.DESCRIPTOR.file)
    fds = descriptor_pb2.FileDescriptorSet()
    for fd in files:
        fds.file.add().ParseFromString(fd.serialized_pb)
    return fds.SerializeToString()


class _Sentinels:
    """Distinct placeholder values, remembered in the order they were handed out."""

    def __init__(self) -> None:
        self.doubles: list[float] = []
        self.varints: list[int] = []

    def d(self) -> float:
        self.doubles.append(_DOUBLE_SENTINEL * (1.0 + 1e-6 * (len(self.doubles) + 1)))
        return self.doubles[-1]

    def v(self) -> int:
        self.varints.append(_VARINT_SENTINEL + 1021 * (len(self.varints) + 1))
        return self.varints[-1]


def _varint_bytes(value: int) -> bytes:
    out = bytearray()
    while True:
        byte = value & 0x7F
        value >>= 7
        out.append(byte | (0x80 if value else 0))
        if not value:
            return bytes(out)


@dataclass(frozen=True)
class Layout:
    """A protobuf message of fixed layout: its bytes, the offsets of its doubles and of its 5-byte varints."""

    template: bytes
    doubles: tuple[int, ...]
    varints: tuple[int, ...]


def layout(build: Callable[[_Sentinels], Any]) -> Layout:
    """Serialize the message ``build(sentinels)`` and find the placeholders in its bytes.

    ``build`` sets every value that changes from message to message to ``sentinels.d()``
    (doubles) or ``sentinels.v()`` (integers below 2**35, e.g. time stamps); the order of these
    calls is the order of :attr:`Layout.doubles` and :attr:`Layout.varints`.
    """
    s = _Sentinels()
    data = build(s).SerializeToString()

    def find(pattern: bytes) -> int:
        at = data.find(pattern)
        if at < 0 or data.find(pattern, at + 1) >= 0:
            raise ValueError("layout: a placeholder is missing or not unique in the serialized message")
        return at

    doubles = tuple(find(np.float64(v).astype("<f8").tobytes()) for v in s.doubles)
    varints = []
    for v in s.varints:
        enc = _varint_bytes(v)
        assert len(enc) == 5
        varints.append(find(enc))
    return Layout(template=data, doubles=doubles, varints=tuple(varints))


def safe_name(text: str) -> str:
    """A topic or frame path component: characters other than letters, digits, ``_ . -`` become ``_``."""
    return re.sub(r"[^A-Za-z0-9_.\-]", "_", str(text)) or "_"


def topic_namespace(scenario: str, controller: str) -> str:
    """``<case>/<controller>`` of a run: the scenario name without its leading ``<controller>-``.

    The runner's scenario ids start with the controller (``LTI-500mm-smooth-moving``), so the
    case comes first and two controllers of the same case are siblings
    (``/500mm-smooth-moving/LTI/...``, ``/500mm-smooth-moving/GS2/...``).
    """
    case = str(scenario)
    prefix = f"{controller}-"
    if case.startswith(prefix) and len(case) > len(prefix):
        case = case[len(prefix):]
    return f"{safe_name(case)}/{safe_name(controller)}"


def exaggeration_factor(bending: float, length: float) -> float:
    """The 1-2-5 number k with k * bending at most ``EXAGGERATION_TARGET * length`` (1 for no bending)."""
    if not bending > 0.0 or not np.isfinite(bending):
        return 1.0
    raw = EXAGGERATION_TARGET * length / bending
    if raw <= 1.0:
        return 1.0
    decade = 10.0 ** np.floor(np.log10(raw))
    return float(max(m * decade for m in (1.0, 2.0, 5.0) if m * decade <= raw * (1 + 1e-12)))


def _timestamp(msg_ts: Any, s: _Sentinels) -> None:
    msg_ts.seconds = s.v()
    msg_ts.nanos = s.v()


def _rgba(color: Any, r: float, g: float, b: float, a: float = 1.0) -> None:
    color.r, color.g, color.b, color.a = r, g, b, a


@lru_cache(maxsize=32)
def scene_layout(ns: str, n_points: int, stations: tuple[float, ...]) -> Layout:
    """Layout of the SceneUpdate of one frame: beam line (``n_points`` y values), head and carriage boxes.

    Placeholders: doubles = the y of each beam point; varints = (seconds, nanos) of the three entities.
    """
    from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate

    def build(s: _Sentinels) -> Any:
        msg = SceneUpdate()
        beam = msg.entities.add()
        _timestamp(beam.timestamp, s)
        beam.frame_id, beam.id, beam.frame_locked = f"{ns}/carriage", f"{ns}/beam", True
        line = beam.lines.add()
        line.pose.orientation.w = 1.0
        line.thickness = 0.012
        _rgba(line.color, 0.25, 0.45, 0.85)
        for x in stations:
            p = line.points.add()
            p.x, p.y = x, s.d()
        for ent_id, frame, size, rgb in (("head", "head", (0.08, 0.07, 0.06), (0.9, 0.45, 0.1)),
                                         ("carriage", "carriage", (0.12, 0.14, 0.08), (0.5, 0.5, 0.5))):
            ent = msg.entities.add()
            _timestamp(ent.timestamp, s)
            ent.frame_id, ent.id, ent.frame_locked = f"{ns}/{frame}", f"{ns}/{ent_id}", True
            cube = ent.cubes.add()
            cube.pose.orientation.w = 1.0
            cube.size.x, cube.size.y, cube.size.z = size
            _rgba(cube.color, *rgb)
        return msg

    lay = layout(build)
    assert len(lay.doubles) == n_points
    return lay


@lru_cache(maxsize=32)
def transforms_layout(ns: str, length: float) -> Layout:
    """Layout of the FrameTransforms of one frame: world -> carriage -> head, tip.

    Placeholders: doubles = (y_carriage, x_head, y_head, y_tip); varints = (seconds, nanos) of each transform.
    """
    from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms

    def build(s: _Sentinels) -> Any:
        msg = FrameTransforms()
        for parent, child, xyz in (("world", f"{ns}/carriage", (0.0, "d", 0.0)),
                                   (f"{ns}/carriage", f"{ns}/head", ("d", "d", 0.0)),
                                   (f"{ns}/carriage", f"{ns}/tip", (length, "d", 0.0))):
            tf = msg.transforms.add()
            _timestamp(tf.timestamp, s)
            tf.parent_frame_id, tf.child_frame_id = parent, child
            tf.translation.x, tf.translation.y, tf.translation.z = (s.d() if c == "d" else c for c in xyz)
            tf.rotation.w = 1.0
        return msg

    return layout(build)


@dataclass(frozen=True)
class SceneFrames:
    """The scene of a run at the scene rate: what :func:`gantry.io.mcap_log.write_mcap` logs.

    Attributes
    ----------
    samples : ndarray of int
        Control samples drawn.
    exaggeration : float
        Bending exaggeration factor k.
    scene, transforms : (Layout, values, varints)
        Layout and per-frame doubles and varints of the SceneUpdate and FrameTransforms messages.
    """

    samples: np.ndarray
    exaggeration: float
    scene: tuple[Layout, np.ndarray, np.ndarray]
    transforms: tuple[Layout, np.ndarray, np.ndarray]


def scene_frames(result: Any, ns: str, log_time_ns: np.ndarray, *, rate_hz: float = SCENE_RATE_HZ,
                 exaggeration: float | None = None) -> SceneFrames | None:
    """The 3-D scene of ``result`` at ``rate_hz`` (None if the result has no deflection record).

    Parameters
    ----------
    result : gantry.simulation.SimulationResult
        The run (with :attr:`~gantry.simulation.simulator.SimulationResult.deflection`).
    ns : str
        Topic and frame namespace (:func:`topic_namespace`).
    log_time_ns : ndarray of int, shape (n_steps,)
        Log time of every control sample [ns since the Unix epoch].
    rate_hz : float, keyword-only
        Scene rate; frames every round(1 / (rate_hz T)) control samples.
    exaggeration : float, keyword-only
        Bending exaggeration factor; default :func:`exaggeration_factor` of the run's largest bending.
    """
    defl = getattr(result, "deflection", None)
    if defl is None:
        return None
    t = np.asarray(result.t)
    T = float(t[1] - t[0]) if t.size > 1 else 1.0
    stride = max(1, int(round(1.0 / (rate_hz * T))))
    k = np.arange(0, t.size, stride)
    w = defl.line(k)                                             # (m, n_x)
    yJ = np.asarray(result["y_J"])[k]
    bend = w - yJ[:, None]
    if exaggeration is None:
        exaggeration = exaggeration_factor(float(np.max(np.abs(bend))) if bend.size else 0.0, defl.length)
    kx = float(exaggeration)
    stamps = np.asarray(log_time_ns, dtype=np.int64)[k]
    secs, nanos = np.divmod(stamps, 1_000_000_000)
    ts = np.column_stack([secs, nanos])
    scene = scene_layout(ns, defl.x.size, tuple(float(x) for x in defl.x))
    tfs = transforms_layout(ns, defl.length)
    tf_vals = np.column_stack([yJ, np.asarray(result["x_H"])[k], kx * (np.asarray(result["y_H"])[k] - yJ),
                               kx * (np.asarray(result["y_T"])[k] - yJ)])
    return SceneFrames(samples=k, exaggeration=kx, scene=(scene, kx * bend, np.tile(ts, 3)),
                       transforms=(tfs, tf_vals, np.tile(ts, 3)))


def _intervals(active: np.ndarray) -> list[tuple[int, int]]:
    """(first, last + 1) sample of each run of ``active > 0.5``."""
    a = np.concatenate([[False], np.asarray(active) > 0.5, [False]])
    d = np.flatnonzero(np.diff(a.astype(np.int8)))
    return list(zip(d[::2].tolist(), d[1::2].tolist()))


def log_events(result: Any) -> list[tuple[float, int, str]]:
    """The log lines of a run: (simulation time [s], level, text), in time order.

    Levels are those of ``foxglove.Log``: 2 INFO, 3 WARNING.
    """
    INFO, WARNING = 2, 3
    t = np.asarray(result.t)
    T = float(t[1] - t[0]) if t.size > 1 else 0.0
    ev: list[tuple[float, int, str]] = [
        (0.0, INFO, f"run start: scenario {result.name}, controller {result.controller_id}")]
    ev += [(0.0, WARNING, str(w)) for w in result.warnings]
    t_motion = float(result.info.get("motion_duration", 0.0) or 0.0)
    if t_motion > 0.0:
        ev.append((t_motion, INFO, f"end of the beam motion (t = {t_motion * 1e3:.1f} ms)"))
    m = result.metrics
    for part, st in (("joint", m.joint), ("tip (offset removed)", m.tip_offset_removed), ("tip", m.tip),
                     ("head y (offset removed)", m.head_y_offset_removed), ("head y", m.head_y),
                     ("head x", m.head_x)):
        if st is None:
            continue
        if st.settled and st.time_ms is not None:
            ev.append((st.time_ms / 1e3, INFO, f"{part} settled into +-10 µm at {st.time_ms:.1f} ms"))
        else:
            ev.append((float(t[-1]), WARNING, f"{part} not settled within the horizon"))
    sig = result.signals
    F_max = result.info.get("F_max")
    for key, what in (("limit_active", f"drive force limit ({F_max:g} N) clamps the command" if F_max else
                       "drive force limit clamps the command"),
                      ("schedule_clamped", "measured x_H outside the scheduling grid: clamped to its border"),
                      ("rate_clamped", "estimated v_H outside the rate bounds: clamped")):
        if key not in sig:
            continue
        runs = _intervals(sig[key])
        for a, b in runs[:MAX_EVENT_LINES]:
            ev.append((float(t[a]), WARNING, f"{what} from {t[a] * 1e3:.1f} ms for {(b - a) * T * 1e3:.1f} ms"))
        if len(runs) > MAX_EVENT_LINES:
            a = runs[MAX_EVENT_LINES][0]
            ev.append((float(t[a]), WARNING, f"{what}: {len(runs) - MAX_EVENT_LINES} more intervals"))
    return sorted(ev, key=lambda e: e[0])


def log_messages(result: Any, start_ns: int) -> tuple[np.ndarray, list[bytes]]:
    """``foxglove.Log`` messages of :func:`log_events`: (log times [ns], serialized messages)."""
    from foxglove_schemas_protobuf.Log_pb2 import Log

    times, msgs = [], []
    for t, level, text in log_events(result):
        ns = int(start_ns) + int(round(t * 1e9))
        msg = Log(level=level, message=text, name="gantry.simulation")
        msg.timestamp.seconds, msg.timestamp.nanos = divmod(ns, 1_000_000_000)
        times.append(ns)
        msgs.append(msg.SerializeToString())
    return np.asarray(times, dtype=np.int64), msgs
