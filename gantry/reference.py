"""The thesis's printed numbers, as references for tests and reports.

``gantry/data/thesis_tables.yaml`` is an unchanged copy of
``shared/reference/thesis_tables.yaml``. Reports show these values *beside*
computed ones; they are never written into an output as a result.
"""

from __future__ import annotations

import re
from functools import lru_cache
from importlib import resources
from typing import Any

import yaml


class Yaml12Loader(yaml.SafeLoader):
    """SafeLoader with the YAML 1.2 core schema's numbers instead of YAML 1.1's.

    PyYAML follows YAML 1.1: a float needs a dot and a signed exponent (``2.1e+11``), and ``0400`` is
    octal (256), ``0b101`` binary, ``1:30`` sexagesimal (90). Here, as in YAML 1.2: an integer is
    ``[-+]?[0-9]+`` in decimal (``0400`` is 400), a float ``1e4``, ``9.0e4``, ``.5``, ``.inf``, ``.nan``;
    the other forms stay strings (and the schema then names the field). A finite number that overflows
    to inf or underflows to a subnormal or zero (``1e400``, ``1e-320``) is refused with its line: no model
    parameter lives there, and a subnormal silently turns every frequency of the model into 0.
    """


_INT, _FLOAT = "tag:yaml.org,2002:int", "tag:yaml.org,2002:float"
Yaml12Loader.yaml_implicit_resolvers = {
    first: [(tag, rx) for tag, rx in resolvers if tag not in (_INT, _FLOAT)]
    for first, resolvers in yaml.SafeLoader.yaml_implicit_resolvers.items()}
# the integer resolver first: a plain 400 matches both
Yaml12Loader.add_implicit_resolver(_INT, re.compile(r"^[-+]?[0-9]+$"), list("-+0123456789"))
Yaml12Loader.add_implicit_resolver(
    _FLOAT,
    re.compile(r"""^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?
                |[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def _construct_int(loader: yaml.SafeLoader, node: yaml.ScalarNode) -> int:
    text = loader.construct_scalar(node)
    try:
        return int(text, 10)
    except ValueError:  # an explicit !!int tag on a non-decimal form
        raise yaml.constructor.ConstructorError(None, None, f"{text!r} is not a decimal integer",
                                                node.start_mark) from None


def _construct_float(loader: yaml.SafeLoader, node: yaml.ScalarNode) -> float:
    import math
    import sys

    text = str(loader.construct_scalar(node))
    low = text.lower().lstrip("+-")
    if low in (".inf", ".nan"):
        return yaml.SafeLoader.construct_yaml_float(loader, node)
    try:
        value = float(text)
    except ValueError:
        raise yaml.constructor.ConstructorError(None, None, f"{text!r} is not a number", node.start_mark) from None
    mantissa = low.split("e")[0].strip(".0")
    if math.isinf(value) or (mantissa and abs(value) < sys.float_info.min):
        raise yaml.constructor.ConstructorError(
            None, None, f"{text} is outside the range of normal floating-point numbers "
                        f"({sys.float_info.min:.3g} .. {sys.float_info.max:.3g} in magnitude)", node.start_mark)
    return value


Yaml12Loader.add_constructor(_INT, _construct_int)
Yaml12Loader.add_constructor(_FLOAT, _construct_float)


def load_yaml(text: str) -> Any:
    """Parse YAML text with the YAML 1.2 core schema's numbers (:class:`Yaml12Loader`)."""
    return yaml.load(text, Loader=Yaml12Loader)  # noqa: S506 - SafeLoader subclass


@lru_cache(maxsize=1)
def thesis_tables() -> dict[str, Any]:
    """Return the parsed ``thesis_tables.yaml`` (cached; do not mutate)."""
    text = resources.files("gantry.data").joinpath("thesis_tables.yaml").read_text(encoding="utf-8")
    return load_yaml(text)
