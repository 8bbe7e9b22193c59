"""Shared test fixtures."""

from __future__ import annotations

import os

import matplotlib
import pytest

matplotlib.use("Agg")
os.environ.setdefault("MPLBACKEND", "Agg")


@pytest.fixture(scope="session")
def thesis():
    """The thesis's printed numbers (gantry/data/thesis_tables.yaml)."""
    from gantry.reference import thesis_tables

    return thesis_tables()


@pytest.fixture(scope="session")
def lti_design():
    """The LTI-1.67 design of experiments/default.yaml, synthesized once through the public API (~1 s)."""
    from pathlib import Path

    import gantry

    exp = gantry.load_experiment(Path(__file__).resolve().parent.parent / "experiments" / "default.yaml")
    spec = next(d for d in exp.designs if d.id == "LTI-1.67")
    return gantry.design(spec, exp.model.parameters())


@pytest.fixture()
def gs_design(tmp_path):
    """A synthetic GS design (tests/stored_designs.py), stored and loaded back."""
    from stored_designs import save_gs_design

    import gantry

    return gantry.load_design(save_gs_design(tmp_path / "GS-test"))
