"""gantry.io.yaml_lines: line numbers, aliases not expanded, limits."""

from __future__ import annotations

import pytest

from gantry.errors import ConfigError
from gantry.io.yaml_lines import line_of, load_yaml_with_lines


def _load(tmp_path, text: str):
    p = tmp_path / "e.yaml"
    p.write_text(text)
    return load_yaml_with_lines(p)


def test_lines_of_keys_and_items(tmp_path):
    data, lines = _load(tmp_path, "name: x\ndesigns:\n  - id: A\n    x_H: 0.5\n  - id: B\n")
    assert data == {"name": "x", "designs": [{"id": "A", "x_H": 0.5}, {"id": "B"}]}
    assert lines[("designs", 0, "x_H")] == 4 and lines[("designs", 1)] == 5
    assert line_of(lines, ("designs", 1, "type")) == 5     # a missing field: the line of its parent


def test_aliases_load_but_are_not_walked_again(tmp_path):
    data, lines = _load(tmp_path, "w: &w {omega: 400, zeta: 0.9}\nd:\n  a: *w\n  b: *w\n")
    assert data["d"]["a"] == data["d"]["b"] == {"omega": 400, "zeta": 0.9}
    assert lines[("w", "omega")] == 1
    assert ("d", "a", "omega") not in lines and line_of(lines, ("d", "b", "omega")) == 4


def test_merge_keys_are_not_duplicates(tmp_path):
    data, _ = _load(tmp_path, "base: &b {omega: 400, zeta: 0.9}\nw:\n  <<: *b\n  omega: 500\n")
    assert data["w"] == {"omega": 500, "zeta": 0.9}


def test_yaml_1_2_floats(tmp_path):
    data, _ = _load(tmp_path, "a: 1e4\nb: 2.1e11\nc: 5\n")
    assert data == {"a": 1e4, "b": 2.1e11, "c": 5} and isinstance(data["a"], float) and isinstance(data["c"], int)


@pytest.mark.parametrize("text, match", [
    ("a: [" + "[" * 40 + "]" * 40 + "]\n", r":1: nesting deeper than 32"),
    ("a:\n" + "".join(f"  k{i}: *x\n" for i in range(70)), r"more than 64 alias uses"),
    ("a: 1\nb:\n  c: 2\n  c: 3\n", r":4: duplicate key 'c' \(first given on line 3\)"),
    ("a: \x07\n", r":1: invalid YAML"),
])
def test_limits_and_errors(tmp_path, text, match):
    with pytest.raises(ConfigError, match=match):
        _load(tmp_path, text)
