"""gantry: L2-gain (H-infinity) control of a flexible gantry-robot beam.

A reproduction of J. M. Rieber, *L2-Gain Based Control of a Flexible
Parameter-Varying Robot Link* (Diplomarbeit, Stuttgart / Georgia Tech, 2001),
referred to throughout the docstrings as "the thesis"; equation numbers such as
``(2.17)`` refer to it.

The public API (:mod:`gantry.api`): ``gantry.load_experiment``, ``gantry.design``,
``gantry.scenario`` (a run with the experiments' simulation settings), ``gantry.simulate``, ``gantry.load_design``, ``gantry.export_design``, ``gantry.StoredDesign``
(the controller type) and ``gantry.Scenario``. They are imported on first use, so that
``import gantry`` (and ``gantry --help``) stays fast.
"""

from __future__ import annotations

from typing import Any

__version__ = "0.1.0"

#: Public name -> module that defines it (imported on first access).
_LAZY = {"load_experiment": "gantry.api", "design": "gantry.api", "simulate": "gantry.api", "scenario": "gantry.api",
         "load_design": "gantry.api", "export_design": "gantry.api", "StoredDesign": "gantry.api",
         "Scenario": "gantry.simulation.scenario"}

__all__ = ["__version__", *_LAZY]


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        import importlib

        value = getattr(importlib.import_module(_LAZY[name]), name)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'gantry' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_LAZY))
