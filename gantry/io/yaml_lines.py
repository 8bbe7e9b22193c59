"""YAML loading that remembers the line of every key, within limits.

Used so that a validation error can name the file, the line and the field.
Hostile or broken files get a :class:`~gantry.errors.ConfigError` naming the
file and line instead of a traceback or a runaway process
(docs/reliability.md):

* the file must be at most :data:`~gantry.io.limits.MAX_FILE_BYTES`, UTF-8
  text without NUL bytes;
* nesting deeper than :data:`~gantry.io.limits.MAX_DEPTH`, more than
  :data:`~gantry.io.limits.MAX_ALIASES` alias uses, recursive aliases, or more
  than :data:`~gantry.io.limits.MAX_NODES` nodes once aliases are expanded
  ("billion laughs") are refused before anything is built from the file;
* a key given twice in one mapping is an error naming both lines (PyYAML
  would silently keep the last one).

The line table is built on the composed node graph without expanding
aliases: a node reached a second time through an alias is not walked again,
so its fields report the line of the alias.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from gantry.errors import ConfigError
from gantry.io.limits import MAX_ALIASES, MAX_DEPTH, MAX_FILE_BYTES, MAX_NODES
from gantry.io.results import read_regular
from gantry.reference import Yaml12Loader

Path_ = tuple[Any, ...]
_MERGE = "tag:yaml.org,2002:merge"


def _read_text(path: Path) -> str:
    """The file's text: bounded size, UTF-8, no NUL bytes."""
    try:
        raw = read_regular(path, MAX_FILE_BYTES)
    except OSError as exc:
        raise ConfigError(f"{path}: cannot read experiment file ({exc.strerror or exc}).") from None
    if len(raw) > MAX_FILE_BYTES:
        raise ConfigError(f"{path}: experiment file larger than {MAX_FILE_BYTES} bytes (limit of "
                          "gantry.io.limits.MAX_FILE_BYTES); an experiment is a few kB of YAML.")
    if raw[:2] in (b"\xff\xfe", b"\xfe\xff") or raw[:4] in (b"\0\0\xfe\xff", b"\xff\xfe\0\0"):
        raise ConfigError(f"{path}:1: UTF-16 or UTF-32 text (byte-order mark); save the experiment file as UTF-8.")
    nul = raw.find(b"\0")
    if nul >= 0:
        line = raw[:nul].count(b"\n") + 1
        raise ConfigError(f"{path}:{line}: binary data (a NUL byte), not a YAML text file.")
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[:exc.start].count(b"\n") + 1
        raise ConfigError(f"{path}:{line}: not UTF-8 text (byte 0x{raw[exc.start]:02x} at offset {exc.start}); "
                          "save the experiment file as UTF-8.") from None
    return text.lstrip("\ufeff")


def _mark_line(exc: yaml.YAMLError, text: str) -> str:
    mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
    if mark is not None:
        return f":{mark.line + 1}"
    if isinstance(getattr(exc, "position", None), int):   # ReaderError: a character YAML does not allow
        return f":{text[:exc.position].count(chr(10)) + 1}"
    return ""


def _prescan(path: Path, text: str) -> None:
    """Depth and alias counts from the event stream (the parser is iterative, the composer is not)."""
    depth = aliases = 0
    for ev in yaml.parse(text, Loader=yaml.SafeLoader):
        if isinstance(ev, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
            depth += 1
            if depth > MAX_DEPTH:
                raise ConfigError(f"{path}:{ev.start_mark.line + 1}: nesting deeper than {MAX_DEPTH} levels "
                                  "(limit of gantry.io.limits.MAX_DEPTH); experiments nest a few levels.")
        elif isinstance(ev, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
            depth -= 1
        elif isinstance(ev, yaml.AliasEvent):
            aliases += 1
            if aliases > MAX_ALIASES:
                raise ConfigError(f"{path}:{ev.start_mark.line + 1}: more than {MAX_ALIASES} alias uses "
                                  "(*name; limit of gantry.io.limits.MAX_ALIASES).")


def _check_graph(path: Path, root: yaml.Node) -> None:
    """Expanded size, recursive aliases and duplicate keys of the composed graph."""
    size: dict[int, int] = {}
    active: set[int] = set()

    def visit(node: yaml.Node) -> int:
        key = id(node)
        if key in size:
            return size[key]
        if key in active:
            raise ConfigError(f"{path}:{node.start_mark.line + 1}: recursive alias (a node that contains itself).")
        active.add(key)
        n = 1
        if isinstance(node, yaml.MappingNode):
            seen: dict[str, int] = {}
            for k, v in node.value:
                line = k.start_mark.line + 1
                if not isinstance(k, yaml.ScalarNode):
                    raise ConfigError(f"{path}:{line}: a mapping key must be a plain name, not a "
                                      f"{'list' if isinstance(k, yaml.SequenceNode) else 'mapping'} ('? [a, b]' "
                                      "or '{a: 1}: ...'); experiment keys are field names.")
                if k.tag != _MERGE:
                    if k.value in seen:
                        raise ConfigError(f"{path}:{line}: duplicate key '{k.value}' (first given on line "
                                          f"{seen[k.value]}); give each key once.")
                    seen[k.value] = line
                n += visit(k) + visit(v)
        elif isinstance(node, yaml.SequenceNode):
            for item in node.value:
                n += visit(item)
        active.discard(key)
        if n > MAX_NODES:
            raise ConfigError(f"{path}:{node.start_mark.line + 1}: more than {MAX_NODES} YAML nodes once aliases "
                              "are expanded (limit of gantry.io.limits.MAX_NODES; an alias bomb?).")
        size[key] = n
        return n

    visit(root)


def _walk(node: yaml.Node, path: Path_, lines: dict[Path_, int], seen: set[int]) -> None:
    lines.setdefault(path, node.start_mark.line + 1)
    if id(node) in seen:       # reached again through an alias: do not expand it
        return
    seen.add(id(node))
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            key = key_node.value
            lines[path + (key,)] = key_node.start_mark.line + 1
            _walk(value_node, path + (key,), lines, seen)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            lines[path + (i,)] = item.start_mark.line + 1
            _walk(item, path + (i,), lines, seen)


def load_yaml_with_lines(path: str | Path) -> tuple[Any, dict[Path_, int]]:
    """Load a YAML file; return ``(data, lines)`` with ``lines[path_tuple] = line number``.

    Raises
    ------
    ConfigError
        If the file cannot be read, is not UTF-8 text, is not valid YAML, or
        exceeds a limit of :mod:`gantry.io.limits` (the message names the file
        and line).
    """
    path = Path(path)
    text = _read_text(path)
    loader = None
    try:
        _prescan(path, text)
        loader = Yaml12Loader(text)
        node = loader.get_single_node()
        lines: dict[Path_, int] = {}
        if node is None:
            return None, lines
        _check_graph(path, node)
        _walk(node, (), lines, set())
        data = loader.construct_document(node)
    except yaml.YAMLError as exc:
        raise ConfigError(f"{path}{_mark_line(exc, text)}: invalid YAML: {getattr(exc, 'problem', None) or exc}") from None
    finally:
        if loader is not None:
            loader.dispose()
    return data, lines


def line_of(lines: dict[Path_, int], loc: Path_) -> int | None:
    """The line of ``loc`` or of its nearest ancestor that has one."""
    loc = tuple(loc)
    while loc:
        if loc in lines:
            return lines[loc]
        loc = loc[:-1]
    return lines.get(())
