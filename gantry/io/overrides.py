"""Command-line overrides of experiment fields: ``--set designs.GS2.weights.W_d1=2e4``.

An override is ``KEY=VALUE``. KEY is a dotted path into the resolved experiment (the file with its
includes merged and every default filled in, as recorded in run.json); in a list, an entry is named
by its ``id`` or ``name`` (``designs.LTI-1.67``, ``sweeps.wd1``) or by its index (``scenarios.0``).
VALUE is read as JSON (``2e4``, ``true``, ``[0.2, 0.4]``, ``"text"``), else as YAML (``smooth``,
``{distance_mm: 250, type: smooth}``).

The overrides are applied before the experiment is validated, so a bad override gets the same
check as a bad field of the file, and the message names the override. They change the design
specs and therefore the design cache keys (:func:`gantry.runner.designs.design_key`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import yaml

from gantry.errors import ConfigError
from gantry.io.sweep_values import set_path

__all__ = ["Override", "parse_override", "apply_overrides", "culprit"]


@dataclass(frozen=True)
class Override:
    """One ``--set KEY=VALUE``: the text as given, the dotted key and the parsed value."""

    text: str
    key: str
    value: Any


def parse_value(text: str) -> Any:
    """``text`` as YAML with the YAML 1.2 core schema's numbers (JSON is YAML; a plain word stays a string;
    ``0400`` is 400, not octal; a number outside the normal float range is refused,
    :class:`~gantry.reference.Yaml12Loader`)."""
    from gantry.reference import load_yaml

    if len(text) > 10_000:
        raise ConfigError(f"value of {len(text)} characters; a --set value is a number, a word or a short list.")
    try:
        return load_yaml(text)
    except RecursionError:
        raise ConfigError(f"value {text[:40]!r}... nests too deeply.") from None
    except yaml.YAMLError as exc:
        problem = getattr(exc, "problem", None) or str(exc).splitlines()[0]
        raise ConfigError(f"value {text!r} is not a valid YAML / JSON value: {problem}.") from None


def parse_override(text: str) -> Override:
    """Parse ``KEY=VALUE``.

    Raises
    ------
    ConfigError
        No ``=``, or an empty key or value.
    """
    key, sep, value = text.partition("=")
    key = key.strip()
    if not sep or not key or not value.strip():
        raise ConfigError(f"--set {text!r}: expected KEY=VALUE with a dotted KEY, e.g. "
                          "--set designs.GS2.weights.W_d1=2e4.")
    try:
        return Override(text, key, parse_value(value.strip()))
    except ConfigError as exc:
        raise ConfigError(f"--set {text}: {exc}") from None


def _index_path(data: dict[str, Any], ov: Override) -> list[str]:
    """The key with list entries named by id / name turned into indices (ids may contain dots)."""
    parts = ov.key.split(".")
    out: list[str] = []
    cur: Any = data
    i = 0
    while i < len(parts):
        part = parts[i]
        if isinstance(cur, list) and not part.isdigit():
            names = [e.get("id", e.get("name")) if isinstance(e, dict) else None for e in cur]
            for k in range(len(parts) - i, 0, -1):          # the longest run of parts that names an entry
                cand = ".".join(parts[i:i + k])
                if cand in names:
                    part, i = str(names.index(cand)), i + k - 1
                    break
            else:
                where = ".".join(out) or "(top level)"
                raise ConfigError(f"--set {ov.text}: no entry {part!r} in {where}; "
                                  f"allowed: {[n for n in names if n is not None]} or an index 0..{len(cur) - 1}.")
        out.append(part)
        if isinstance(cur, dict):
            cur = cur.get(part)
        elif isinstance(cur, list) and part.isdigit() and int(part) < len(cur):
            cur = cur[int(part)]
        else:
            cur = None
        i += 1
    return out


def apply_overrides(data: dict[str, Any], overrides: Sequence[Override]) -> list[tuple[str, ...]]:
    """Set each override in ``data`` (resolved experiment data, changed in place), in order.

    Returns the index path of each override (for naming it in validation messages).

    Raises
    ------
    ConfigError
        A key that names no field, naming the override and the fields allowed there.
    """
    paths = []
    for ov in overrides:
        path = _index_path(data, ov)
        try:
            set_path(data, ".".join(path), ov.value)
        except ConfigError as exc:
            raise ConfigError(f"--set {ov.text}: {exc}") from None
        paths.append(tuple(path))
    return paths


def culprit(loc: Sequence[Any], overrides: Sequence[Override], paths: Sequence[tuple[str, ...]]) -> str:
    """``--set ...`` of the override whose path contains (or is contained in) the error location ``loc``."""
    where = tuple(str(p) for p in loc)
    for ov, p in zip(overrides, paths):
        n = min(len(p), len(where))
        if p[:n] == where[:n]:
            return f"--set {ov.text}"
    return "with " + ", ".join(f"--set {ov.text}" for ov in overrides)
