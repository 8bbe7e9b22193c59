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
    """SafeLoader that also reads ``2.1e11`` / ``9.0e4`` as floats.

    PyYAML follows YAML 1.1, where a float needs a dot and a signed exponent
    (``2.1e+11``); the file is kept verbatim, so the YAML 1.2 float syntax is
    added here.
    """


Yaml12Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?(?:[eE][-+]?[0-9]+)?
                |[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                |[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def load_yaml(text: str) -> Any:
    """Parse YAML text with YAML-1.2-style floats (``1e4`` is a float)."""
    return yaml.load(text, Loader=Yaml12Loader)  # noqa: S506 - SafeLoader subclass


@lru_cache(maxsize=1)
def thesis_tables() -> dict[str, Any]:
    """Return the parsed ``thesis_tables.yaml`` (cached; do not mutate)."""
    text = resources.files("gantry.data").joinpath("thesis_tables.yaml").read_text(encoding="utf-8")
    return load_yaml(text)
