"""The thesis's printed numbers, as references for tests and reports.

``gantry/data/thesis_tables.yaml`` is an unchanged copy of
``shared/reference/thesis_tables.yaml``. Reports show these values *beside*
computed ones; they are never written into an output as a result.
"""

from __future__ import annotations

from functools import lru_cache
from importlib import resources
from typing import Any

import yaml


@lru_cache(maxsize=1)
def thesis_tables() -> dict[str, Any]:
    """Return the parsed ``thesis_tables.yaml`` (cached; do not mutate)."""
    text = resources.files("gantry.data").joinpath("thesis_tables.yaml").read_text(encoding="utf-8")
    return yaml.safe_load(text)
