"""The README's Python examples run as doctests (from the repository root, where its paths point)."""

from __future__ import annotations

import doctest
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def test_readme_examples(monkeypatch):
    monkeypatch.chdir(ROOT)
    result = doctest.testfile(str(ROOT / "README.md"), module_relative=False, optionflags=doctest.ELLIPSIS,
                              raise_on_error=False, verbose=False, report=True)
    assert result.attempted >= 10      # the examples were found (a README without them would pass silently)
    assert result.failed == 0
