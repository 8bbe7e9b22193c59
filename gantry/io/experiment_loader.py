"""Loading an experiment file: YAML with line numbers, the schema (:mod:`gantry.io.experiment`), the
includes, then the checks that need the resolved model (:mod:`gantry.io.experiment_checks`).

The loader sits above both modules, so that the schema does not import its checks (no import cycle).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Sequence

from pydantic import ValidationError

from gantry.errors import ConfigError
from gantry.io.experiment import Experiment, resolved_dict, validation_problems
from gantry.io.tune_spec import TuningExperiment
from gantry.io.experiment_checks import check_experiment
from gantry.io.limits import MAX_INCLUDE_DEPTH
from gantry.io.locations import Source, element_names
from gantry.io.overrides import Override, apply_overrides, culprit, parse_override
from gantry.io.yaml_lines import load_yaml_with_lines

__all__ = ["load_experiment", "format_validation_error"]


def format_validation_error(source: Source, exc: ValidationError, data: Any) -> str:
    """One ``file:line: field: message (got ...)`` line per pydantic error (lines from ``source``)."""
    msgs = [source.message(loc, msg) for loc, msg in validation_problems(exc, data)]
    seen: set[str] = set()
    return "\n".join(m for m in msgs if not (m in seen or seen.add(m)))


def load_experiment(path: str | Path, overrides: Sequence[str] = ()) -> Experiment:
    """Load and validate an experiment file (YAML); includes are merged; nothing is run or written.

    The schema is checked first, then everything that can be checked without
    designing (:func:`gantry.io.experiment_checks.check_experiment`).

    Parameters
    ----------
    path : path-like
        The experiment file.
    overrides : sequence of str
        ``KEY=VALUE`` field overrides (``--set``, :mod:`gantry.io.overrides`), applied to the
        resolved experiment before it is validated (again) and checked.

    Raises
    ------
    ConfigError
        With a message naming the file, the line, the field and what is allowed (and the
        override, if one made the experiment invalid).
    """
    exp, source = _load(Path(path), ())
    if overrides:
        return _overridden(exp, source, [parse_override(o) for o in overrides])
    check_experiment(exp, source)
    return exp


def _overridden(exp: Experiment, source: Source, overrides: list[Override]) -> Experiment:
    """``exp`` with the overrides applied, schema-validated and checked; errors name the override."""
    for o in overrides:
        if o.key.split(".")[0] == "include":
            raise ConfigError(f"{source.path}: --set {o.text}: includes are resolved when the file loads; --set "
                              "changes fields of the resolved experiment (put the include into the file).")
    data = resolved_dict(exp)
    paths = apply_overrides(data, overrides)
    try:
        new = type(exp).model_validate(data)
    except ValidationError as exc:
        named = Source(source.path, {}, names=element_names(data))
        msgs = [f"{source.path}: {culprit(loc, overrides, paths)}: {named.label(loc)}: {msg}"
                for loc, msg in validation_problems(exc, data)]
        raise ConfigError("\n".join(dict.fromkeys(msgs))) from None
    try:
        check_experiment(new, source)
    except ConfigError as exc:
        raise ConfigError(f"{exc}\n(with {', '.join(f'--set {o.text}' for o in overrides)})") from None
    return new


def _load(path: Path, chain: tuple[Path, ...]) -> tuple[Experiment, Source]:
    """Schema-validate one file and merge its includes (``chain``: the files that include it)."""
    data, lines = load_yaml_with_lines(path)
    source = Source(path, lines, names=element_names(data))
    if not isinstance(data, dict):
        what = "an empty file" if data is None else type(data).__name__
        raise ConfigError(f"{path}:{lines.get((), 1)}: (top level): an experiment file must be a YAML mapping of "
                          f"fields (name: ..., designs: ...); got {what}.")
    try:
        exp = TuningExperiment.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(format_validation_error(source, exc, data)) from None
    source.designs = [(source, i) for i in range(len(exp.designs))]
    if exp.include:
        exp = _merge_includes(path, exp, source, chain + (path.resolve(),))
    return exp, source


def _merge_includes(path: Path, exp: Experiment, source: Source, chain: tuple[Path, ...]) -> Experiment:
    """Merge the designs of the included files (by id; a clash with different settings is an error) and their
    sampling study (at most one, or identical ones)."""
    designs = list(exp.designs)
    sampling = exp.sampling
    for i, inc in enumerate(exp.include):
        loc = ("include", i)
        target = path.parent / inc
        try:
            resolved = target.resolve()
        except (OSError, RuntimeError, ValueError) as exc:    # ValueError: a NUL byte in the path
            raise ConfigError(source.message(loc, f"cannot resolve included file {str(target)!r} ({exc})")) from None
        if resolved in chain:
            cycle = " -> ".join(str(p) for p in chain[chain.index(resolved):] + (resolved,))
            raise ConfigError(source.message(loc, f"include cycle: {cycle}"))
        if len(chain) >= MAX_INCLUDE_DEPTH:
            raise ConfigError(source.message(loc, f"includes nested deeper than {MAX_INCLUDE_DEPTH} files "
                                                  f"(gantry.io.limits.MAX_INCLUDE_DEPTH): "
                                                  + " -> ".join(str(p) for p in chain + (resolved,))))
        if not resolved.is_file():
            raise ConfigError(source.message(loc, f"included file {str(target)!r} does not exist or is not a file"))
        sub, sub_source = _load(resolved, chain)
        if sub.sampling is not None:
            if sampling is None:
                sampling, source.sampling = sub.sampling, sub_source.sampling or sub_source
            elif sampling != sub.sampling:
                first = source.message(("sampling",), "first definition")
                raise ConfigError(sub_source.message(("sampling",), f"a second, different sampling study (included "
                                                                    f"by {path}; {first})"))
        known = {d.id: k for k, d in enumerate(designs)}
        for j, d in enumerate(sub.designs):
            k = known.get(d.id)
            if k is None:
                designs.append(d)
                source.designs.append(sub_source.designs[j])
            elif designs[k] != d:
                first = source.message(("designs", k, "id"), "first definition")
                raise ConfigError(sub_source.message(("designs", j, "id"),
                                                     f"design id {d.id!r} defined twice with different settings "
                                                     f"(included by {path}; {first})"))
    return exp.model_copy(update={"designs": designs, "include": [], "sampling": sampling})
