"""Figures that need stored designs or simulation traces (S/T plots, responses)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from gantry.errors import ConfigError

KNOWN = ("4.19", "4.20")


def make(name: str, *, out: Path, tables: dict[str, Any], experiment, save) -> list[tuple[str, str]]:
    raise ConfigError(f"Unknown figure {name!r} in 'figures'; allowed: {list(KNOWN)}.")
