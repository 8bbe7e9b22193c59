"""Where a field of a loaded experiment is written: file and line, for error messages.

An experiment's designs may come from ``include:`` files; a :class:`Source`
remembers, for every merged design, the file and position it came from, so
that an error about ``designs.3.x_H`` names the included file and the line
there. A field of a design or a sweep is named by the element's id
(``designs.LTI.weights.W_d1``, ``sweeps.heads.values.1``), as ``--set`` writes
it, where that id is a valid name used once in its list; otherwise by index. :class:`Issues` collects the problems found in one pass and raises one
:class:`~gantry.errors.ConfigError` listing them all.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gantry.errors import ConfigError
from gantry.io.experiment_fields import safe_name_error
from gantry.io.yaml_lines import line_of

#: At most this many problems are listed in one error (the rest are counted).
MAX_LISTED = 20

#: Top-level lists whose elements a message names by this key of theirs instead of by index.
NAMED_LISTS = {"designs": "id", "sweeps": "name"}


def element_names(data: Any) -> dict[tuple[str, int], str]:
    """``{(list, index): id}`` for the elements of :data:`NAMED_LISTS` in raw experiment ``data`` whose id is a
    valid name (:func:`gantry.io.experiment_fields.safe_name_error`) used once in its list."""
    out: dict[tuple[str, int], str] = {}
    if not isinstance(data, dict):
        return out
    for key, by in NAMED_LISTS.items():
        items = data.get(key)
        if not isinstance(items, list):
            continue
        ids = [item.get(by) if isinstance(item, dict) else None for item in items]
        for k, v in enumerate(ids):
            if isinstance(v, str) and safe_name_error(v) is None and ids.count(v) == 1:
                out[(key, k)] = v
    return out


@dataclass
class Source:
    """An experiment file's path and line table, and the origin of its merged designs.

    Attributes
    ----------
    path : Path
        The experiment file.
    lines : dict
        ``lines[field path tuple] = line`` (:func:`gantry.io.yaml_lines.load_yaml_with_lines`).
    designs : list of (Source, int)
        For design ``k`` of the merged experiment: the file it was written in and its index there.
    sampling : Source or None
        The file the merged sampling study was written in (None: this one).
    names : dict
        ``names[(list, index)] = id`` for this file's designs and sweeps (:func:`element_names`).
    """

    path: Path
    lines: dict[tuple[Any, ...], int]
    designs: list[tuple["Source", int]] = field(default_factory=list)
    sampling: "Source | None" = None
    names: dict[tuple[str, int], str] = field(default_factory=dict)

    def label(self, loc: tuple[Any, ...]) -> str:
        """The field path ``loc`` of this file as a message names it (module docstring)."""
        parts = list(loc)
        if len(parts) >= 2 and (parts[0], parts[1]) in self.names:
            parts[1] = self.names[(parts[0], parts[1])]
        return ".".join(str(p) for p in parts) or "(top level)"

    def locate(self, loc: tuple[Any, ...]) -> tuple[Path, int | None, str]:
        """(file, line, the field's label in that file) of the field path ``loc`` of the merged experiment."""
        loc = tuple(loc)
        if len(loc) >= 2 and loc[0] == "designs" and isinstance(loc[1], int) and loc[1] < len(self.designs):
            src, j = self.designs[loc[1]]
            if src is not self:
                return src.locate(("designs", j) + loc[2:])
        if loc[:1] == ("sampling",) and self.sampling is not None and self.sampling is not self:
            return self.sampling.locate(loc)
        return self.path, line_of(self.lines, loc), self.label(loc)

    def message(self, loc: tuple[Any, ...], msg: str) -> str:
        """``file:line: field.path: msg``."""
        path, line, name = self.locate(loc)
        where = f"{path}:{line}" if line else f"{path}"
        return f"{where}: {name}: {msg}"


@dataclass
class Issues:
    """Problems found in one validation pass, raised together."""

    source: Source
    messages: list[str] = field(default_factory=list)

    def add(self, loc: tuple[Any, ...], msg: str) -> None:
        """Record a problem of the field at ``loc``."""
        text = self.source.message(loc, msg)
        if text not in self.messages:
            self.messages.append(text)

    def raise_if_any(self) -> None:
        """Raise one ConfigError listing the problems (if there are any)."""
        if self.messages:
            shown = self.messages[:MAX_LISTED]
            more = len(self.messages) - len(shown)
            raise ConfigError("\n".join(shown + ([f"... and {more} more problems"] if more > 0 else [])))
