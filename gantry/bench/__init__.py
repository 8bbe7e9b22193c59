"""Benchmark plants from the literature (Namerikawa 1996): see :mod:`gantry.bench.namerikawa`."""

from gantry.bench.namerikawa import run_namerikawa_bench

__all__ = ["run_namerikawa_bench"]
