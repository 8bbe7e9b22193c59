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
