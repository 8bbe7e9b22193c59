"""Every python example of docs/*.md runs (README.md: tests/test_readme.py), and prints what the page says (issue 13).

Reference: the outputs written on the pages. Each ```python block must be in doctest form
(``>>>`` prompts); the blocks of one page share their names, in order, like one doctest file.
They run in a temporary directory (files an example writes land there) with the repository's
``experiments/`` reachable as ``REPO / "experiments"``. An example that needs minutes is marked
``# doctest: +SKIP``, with its reason in a ``>>> # ...`` comment before it (checked).
"""

from __future__ import annotations

import doctest
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
#: README.md runs from the repository root (its paths point there): tests/test_readme.py
PAGES = sorted((REPO / "docs").glob("*.md"))
FENCE = re.compile(r"^```python[^\n]*\n(.*?)^```", re.S | re.M)
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def python_blocks(text: str) -> list[tuple[int, str]]:
    """(line number of the block's first line, block text) of every ```python fence."""
    return [(text[:m.start(1)].count("\n") + 1, m.group(1)) for m in FENCE.finditer(text)]


def _pages_with_examples() -> list[Path]:
    return [p for p in PAGES if python_blocks(p.read_text(encoding="utf-8"))]


def test_the_collector_sees_the_examples():
    # the pages that document the library API carry examples; a broken fence pattern finds none
    names = {p.name for p in _pages_with_examples()}
    assert {"simulation.md", "synthesis.md", "lti_design.md", "robustness.md"} <= names


@pytest.mark.parametrize("page", _pages_with_examples(), ids=lambda p: p.name)
def test_page_examples_run(page, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    parser = doctest.DocTestParser()
    runner = doctest.DocTestRunner(optionflags=FLAGS)
    globs = {"REPO": REPO}
    for lineno, block in python_blocks(page.read_text(encoding="utf-8")):
        assert ">>>" in block, f"{page.name}:{lineno}: a python example must be in doctest form (>>> prompts)"
        prompts = [(i, line.lstrip()) for i, line in enumerate(block.splitlines()) if line.lstrip().startswith(">>>")]
        for k, (i, line) in enumerate(prompts):
            if "+SKIP" in line:           # the reason: a ">>> # ..." comment before this run of skipped examples
                j = k - 1
                while j >= 0 and "+SKIP" in prompts[j][1]:
                    j -= 1
                assert j >= 0 and prompts[j][1].startswith(">>> # "), \
                    f"{page.name}:{lineno + i}: a skipped example needs its reason in a '>>> # ...' line before it"
        test = parser.get_doctest(block, globs, f"{page.name}:{lineno}", str(page), lineno - 1)
        runner.run(test, clear_globs=False)
        globs = test.globs                   # DocTest copies its globals: hand the names on to the next block
    failed, attempted = runner.summarize(verbose=False)
    assert attempted > 0 and failed == 0, f"{failed} of {attempted} examples of {page.name} failed (output above)"
