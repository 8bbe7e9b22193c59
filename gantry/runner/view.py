"""``gantry view RUN``: how to open a run's MCAP logs in Foxglove (nothing is started or written).

Returns a typed plan (:class:`ViewPlan`): the log files of a results folder, their topic namespaces,
the time origin and the scene settings read from each log's metadata, and the panel settings that show
the 3-D view, the errors and the log lines (docs/foxglove.md). The CLI prints it.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from gantry.errors import ConfigError


@dataclass(frozen=True)
class LogEntry:
    """One MCAP log: file, topic namespace, time origin (UTC) and bending exaggeration of its scene."""

    path: Path
    namespace: str
    origin_utc: str
    exaggeration: str


@dataclass(frozen=True)
class ViewPlan:
    """The logs of a run and how to show them in Foxglove.

    Attributes
    ----------
    logs : tuple of LogEntry
        The MCAP files, sorted by name.
    steps : tuple of str
        What to do in Foxglove, in order (plain text, one step per line).
    """

    logs: tuple[LogEntry, ...]
    steps: tuple[str, ...]


def _mcap_files(run: Path) -> list[Path]:
    if run.is_file():
        return [run] if run.suffix == ".mcap" else []
    for folder in (run / "scenarios", run):
        files = sorted(folder.glob("*.mcap"))
        if files:
            return files
    return []


def view_plan(run: str | os.PathLike[str]) -> ViewPlan:
    """The MCAP logs under ``run`` (a results folder ``results/<experiment>``, its ``scenarios/`` folder or
    one ``.mcap`` file) and the steps that open them in Foxglove.

    Raises
    ------
    ConfigError
        ``run`` does not exist or holds no MCAP log, or a log is not one gantry wrote.
    """
    from mcap.reader import make_reader

    path = Path(run)
    if not path.exists():
        raise ConfigError(f"gantry view: {path} does not exist; give a results folder (e.g. results/default), "
                          "its scenarios/ folder or an .mcap file.")
    files = _mcap_files(path)
    if not files:
        raise ConfigError(f"gantry view: no MCAP log (*.mcap) in {path} or {path / 'scenarios'}; "
                          "`gantry simulate` writes them.")
    logs = []
    for f in files:
        with open(f, "rb") as fh:
            meta = {m.name: dict(m.metadata) for m in make_reader(fh).iter_metadata()}
        g = meta.get("gantry", {})
        if "topic_namespace" not in g:
            raise ConfigError(f"gantry view: {f} has no 'topic_namespace' in its 'gantry' metadata (a log written "
                              "before issue 14, or not by gantry); simulate again to get a Foxglove view.")
        logs.append(LogEntry(path=f, namespace=g["topic_namespace"], origin_utc=g.get("log_time_origin_utc", ""),
                             exaggeration=g.get("scene.exaggeration", "no scene")))
    ns = logs[0].namespace
    steps = (
        "Open Foxglove (https://app.foxglove.dev or the desktop app) and choose 'Open local file(s)'; select "
        "the files listed above (several at once: their times share one origin, so the runs play side by side).",
        f"3D panel: display frame 'world'; enable the topics {ns}/scene and {ns}/transforms (one pair per log). "
        "The bending is drawn exaggerated by the factor listed per log; the travel is to scale.",
        f"Plot panel: message paths such as {ns}/y_axis/joint.e and {ns}/y_axis/tip.e "
        "(the errors [m]; field t is the simulation time [s]).",
        f"Log panel: topic {ns}/log (settling instants, end of motion, drive limit and clamping warnings).",
    )
    return ViewPlan(logs=tuple(logs), steps=steps)


#: The signals a layout plots per log: ``<namespace>/y_axis/<name>`` messages, field ``e`` (the error [m]).
PLOT_SIGNALS = ("joint", "tip")


def foxglove_layout(plan: ViewPlan) -> dict[str, object]:
    """A Foxglove layout (the JSON of "Import layout") for the logs of ``plan``: a 3D panel with every log's
    scene and transforms in the frame ``world``, a Plot panel of the joint and tip errors of every log, and a
    Log panel of the first log's ``/log`` topic (docs/foxglove.md)."""
    topics: dict[str, object] = {}
    paths = []
    for log in plan.logs:
        ns = log.namespace
        topics[f"{ns}/scene"] = {"visible": True}
        topics[f"{ns}/transforms"] = {"visible": True}
        paths += [{"value": f"{ns}/y_axis/{name}.e", "enabled": True, "timestampMethod": "receiveTime",
                   "label": f"{ns.strip('/')} {name} error [m]"} for name in PLOT_SIGNALS]
    return {
        "configById": {
            "3D!gantry": {"followTf": "world", "followMode": "follow-pose", "topics": topics, "layers": {},
                          "scene": {}, "transforms": {}},
            "Plot!gantry": {"paths": paths, "showLegend": True, "legendDisplay": "floating",
                            "showPlotValuesInLegend": False, "isSynced": True, "xAxisVal": "timestamp"},
            "RosOut!gantry": {"searchTerms": [], "minLogLevel": 1, "topicToRender": f"{plan.logs[0].namespace}/log"},
        },
        "globalVariables": {},
        "userNodes": {},
        "playbackConfig": {"speed": 1.0},
        "layout": {"direction": "row", "first": "3D!gantry", "splitPercentage": 55,
                   "second": {"direction": "column", "first": "Plot!gantry", "second": "RosOut!gantry",
                              "splitPercentage": 65}},
    }


def layout_topics(layout: dict[str, object]) -> list[tuple[str, str | None]]:
    """Every (topic, field or None) a layout of :func:`foxglove_layout` names (its test checks them in the MCAP)."""
    cfg = layout["configById"]
    out: list[tuple[str, str | None]] = [(t, None) for t in cfg["3D!gantry"]["topics"]]
    out += [tuple(p["value"].rsplit(".", 1)) for p in cfg["Plot!gantry"]["paths"]]
    out.append((cfg["RosOut!gantry"]["topicToRender"], None))
    return out
