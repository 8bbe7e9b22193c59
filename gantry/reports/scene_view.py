"""A matplotlib rendering of the 3-D scene of an MCAP log (what Foxglove's 3-D panel shows, seen from above).

Reads the ``foxglove.SceneUpdate`` and ``foxglove.FrameTransforms`` messages of a log written by
:func:`gantry.io.mcap_log.write_mcap` and draws, at a few instants, the beam line and the head
in the world frame (x along the beam, y the direction of travel), with the carriage's travel
removed so that the exaggerated bending is visible. A preview of a log without Foxglove, and the
check that the logged geometry is what the docs describe (docs/foxglove.md).
"""

from __future__ import annotations

import os
from typing import Any, Sequence

import numpy as np

from gantry.reports.canvas import new_figure


def read_scene(path: str | os.PathLike[str]) -> list[dict[str, Any]]:
    """The scene frames of a log: per frame the simulation time [s], the beam points (x, y) in the carriage
    frame, the carriage y [m] and the head (x, y) in the carriage frame."""
    from foxglove_schemas_protobuf.FrameTransforms_pb2 import FrameTransforms
    from foxglove_schemas_protobuf.SceneUpdate_pb2 import SceneUpdate
    from mcap.reader import make_reader

    scenes: dict[int, Any] = {}
    tfs: dict[int, Any] = {}
    with open(path, "rb") as fh:
        reader = make_reader(fh)
        for schema, _channel, message in reader.iter_messages(log_time_order=True):
            if schema.name == "foxglove.SceneUpdate":
                scenes[message.log_time] = SceneUpdate.FromString(message.data)
            elif schema.name == "foxglove.FrameTransforms":
                tfs[message.log_time] = FrameTransforms.FromString(message.data)
        fh.seek(0)
        meta = {m.name: dict(m.metadata) for m in make_reader(fh).iter_metadata()}
    origin = int(meta["gantry"]["log_time_origin_ns"])
    frames = []
    for lt in sorted(scenes):
        beam = next(e for e in scenes[lt].entities if e.id.endswith("/beam"))
        tf = {t.child_frame_id.rsplit("/", 1)[-1]: t.translation for t in tfs[lt].transforms}
        frames.append({"t": (lt - origin) / 1e9,
                       "beam": np.array([(p.x, p.y) for p in beam.lines[0].points]),
                       "carriage_y": tf["carriage"].y, "head": (tf["head"].x, tf["head"].y)})
    return frames


def scene_figure(path: str | os.PathLike[str], *, times: Sequence[float] | None = None):
    """The beam and the head at ``times`` [s] (default 6 instants over the run), seen from above.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from mcap.reader import make_reader

    frames = read_scene(path)
    with open(path, "rb") as fh:
        g = next(m for m in make_reader(fh).iter_metadata() if m.name == "gantry").metadata
    k = float(g["scene.exaggeration"])
    ts = np.array([f["t"] for f in frames])
    times = list(times) if times is not None else list(np.linspace(ts[0], ts[-1], 6))
    fig = new_figure(figsize=(8.0, 3.8))
    ax = fig.subplots()
    for j, t in enumerate(times):
        f = frames[int(np.argmin(np.abs(ts - t)))]
        color = f"C{j % 10}"
        ax.plot(f["beam"][:, 0], f["beam"][:, 1] * 1e3, color=color, lw=1.5,
                label=f"t = {f['t'] * 1e3:.0f} ms, carriage at y = {f['carriage_y'] * 1e3:.1f} mm")
        ax.plot([f["head"][0]], [f["head"][1] * 1e3], "s", color=color, ms=7)
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_xlabel("x along the beam [m] (joint at 0, tip at the right)")
    ax.set_ylabel(f"drawn bending k (w(x) - y_J) [mm], k = {k:g}")
    ax.set_title(f"{g['topic_namespace']}: scene of the MCAP log (beam line, head box as a square), "
                 f"bending x{k:g}", fontsize=9)
    ax.legend(fontsize=7, loc="best")
    ax.grid(True, lw=0.3)
    fig.tight_layout()
    return fig
