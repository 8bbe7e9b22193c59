"""``gantry design``: run, verify, cache and store the experiment's designs."""

from __future__ import annotations

from typing import Any

from gantry.io.experiment import Experiment
from gantry.runner.options import RunOptions


def run_designs(exp: Experiment, opts: RunOptions) -> list[dict[str, Any]]:
    """Design (or load from cache) every controller of ``exp``; return their summary records."""
    if not exp.designs:
        return []
    raise NotImplementedError
