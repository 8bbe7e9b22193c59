"""benchmarks/compare_tables.py: the before/after check of a refactoring names every moved number."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np

_SPEC = importlib.util.spec_from_file_location("compare_tables",
                                               Path(__file__).parents[1] / "benchmarks" / "compare_tables.py")
ct = importlib.util.module_from_spec(_SPEC)
_SPEC.loader.exec_module(ct)

TABLES = {"gamma": [{"controller": "LTI", "gamma": 2.9700591309556037, "solver_status": "optimal"}],
          "4.1": [{"controller": "LTI", "joint_ms": 390.59, "tip_ms": None, "limit_hit": True}]}


def _root(tmp: Path, name: str, tables: dict, arrays: dict | None = None) -> Path:
    root = tmp / name
    (root / "thesis").mkdir(parents=True)
    (root / "thesis" / "tables.json").write_text(json.dumps({"tables": tables, "provenance": {"git": name}}))
    if arrays is not None:
        (root / "thesis" / "designs" / "LTI").mkdir(parents=True)
        np.savez(root / "thesis" / "designs" / "LTI" / "controller.npz", **arrays)
    return root


def test_identical_roots_have_no_difference(tmp_path):
    a = _root(tmp_path, "a", TABLES, {"zoh_A": np.eye(2)})
    b = _root(tmp_path, "b", TABLES, {"zoh_A": np.eye(2)})
    assert ct.compare_roots(a, b, rtol=1e-9, designs=True) == ([], 1)
    assert ct.main([str(a), str(b), "--designs"]) == 0


def test_every_moved_value_is_named(tmp_path):
    moved = json.loads(json.dumps(TABLES))
    moved["gamma"][0]["gamma"] *= 1 + 1e-8          # beyond 1e-9 relative
    moved["4.1"][0]["tip_ms"] = 390.0               # null -> number
    moved["4.1"][0]["joint_ms"] *= 1 + 1e-12        # within tolerance
    a = _root(tmp_path, "a", TABLES, {"zoh_A": np.eye(2)})
    b = _root(tmp_path, "b", moved, {"zoh_A": np.eye(2) * (1 + 1e-6)})
    diffs, n = ct.compare_roots(a, b, rtol=1e-9, designs=True)
    assert n == 1 and len(diffs) == 3
    assert any("thesis.gamma[0: LTI].gamma" in d and "relative 1e-08" in d for d in diffs)
    assert any("thesis.4.1[0: LTI].tip_ms: None -> 390.0" in d for d in diffs)
    assert any("designs.LTI.zoh_A: 2 of 4 entries differ" in d for d in diffs)
    assert ct.main([str(a), str(b), "--designs"]) == 1


def test_two_tables_files_are_compared_directly(tmp_path):
    moved = json.loads(json.dumps(TABLES))
    moved["gamma"][0]["solver_status"] = "optimal_inaccurate"
    a = _root(tmp_path, "a", TABLES) / "thesis" / "tables.json"
    b = _root(tmp_path, "b", moved) / "thesis" / "tables.json"
    assert ct.compare_files(a, a, rtol=1e-9) == []
    assert ct.compare_files(a, b, rtol=1e-9) == ["thesis.gamma[0: LTI].solver_status: 'optimal' -> 'optimal_inaccurate'"]
    assert ct.main([str(a), str(a)]) == 0 and ct.main([str(a), str(b)]) == 1
