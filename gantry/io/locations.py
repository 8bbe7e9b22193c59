"""Where a field of a loaded experiment is written: file and line, for error messages.

An experiment's designs may come from ``include:`` files; a :class:`Source`
remembers, for every merged design, the file and position it came from, so
that an error about ``designs.3.x_H`` names the included file and the line
there. :class:`Issues` collects the problems found in one pass and raises one
:class:`~gantry.errors.ConfigError` listing them all.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from gantry.errors import ConfigError
from gantry.io.yaml_lines import line_of

#: At most this many problems are listed in one error (the rest are counted).
MAX_LISTED = 20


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
    """

    path: Path
    lines: dict[tuple[Any, ...], int]
    designs: list[tuple["Source", int]] = field(default_factory=list)
    sampling: "Source | None" = None

    def locate(self, loc: tuple[Any, ...]) -> tuple[Path, int | None, tuple[Any, ...]]:
        """(file, line, field path in that file) of the field path ``loc`` of the merged experiment."""
        loc = tuple(loc)
        if len(loc) >= 2 and loc[0] == "designs" and isinstance(loc[1], int) and loc[1] < len(self.designs):
            src, j = self.designs[loc[1]]
            if src is not self:
                return src.locate(("designs", j) + loc[2:])
        if loc[:1] == ("sampling",) and self.sampling is not None and self.sampling is not self:
            return self.sampling.locate(loc)
        return self.path, line_of(self.lines, loc), loc

    def message(self, loc: tuple[Any, ...], msg: str) -> str:
        """``file:line: field.path: msg``."""
        path, line, local = self.locate(loc)
        where = f"{path}:{line}" if line else f"{path}"
        name = ".".join(str(p) for p in local) or "(top level)"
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
