"""Small modules (issue 13): no module of gantry/ or cli/ is longer than 500 lines, except the numba kernel.

Reference: the line count of each source file (as ``wc -l`` counts it). The y-axis kernel and its
reference twin are one numba loop each and are exempt by name.
"""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
MAX_LINES = 500
#: one numba loop each (gantry/simulation/_kernel.py and the kernel it is checked against)
EXEMPT = frozenset({"gantry/simulation/_kernel.py", "gantry/simulation/_kernel_reference.py"})


def _line_count(path: Path) -> int:
    return path.read_bytes().count(b"\n")


def _too_long(root: Path, packages: tuple[str, ...] = ("gantry", "cli")) -> dict[str, int]:
    out = {}
    for pkg in packages:
        for p in sorted((root / pkg).rglob("*.py")):
            rel = p.relative_to(root).as_posix()
            n = _line_count(p)
            if n > MAX_LINES and rel not in EXEMPT:
                out[rel] = n
    return out


def test_no_module_over_500_lines():
    assert _too_long(ROOT) == {}, f"modules over {MAX_LINES} lines: split them along their seams"


def test_the_exempt_kernels_exist():
    # an exemption must name a real file, or it silently exempts nothing
    for rel in EXEMPT:
        assert (ROOT / rel).is_file(), rel


@pytest.mark.parametrize("n, over", [(MAX_LINES, False), (MAX_LINES + 1, True)])
def test_the_count_sees_a_long_module(tmp_path, n, over):
    (tmp_path / "gantry" / "sub").mkdir(parents=True)
    (tmp_path / "cli").mkdir()
    (tmp_path / "gantry" / "sub" / "long.py").write_text("x = 1\n" * n)
    (tmp_path / "cli" / "short.py").write_text("x = 1\n")
    assert _too_long(tmp_path) == ({"gantry/sub/long.py": n} if over else {})


def test_test_loops_over_zip_check_the_lengths():
    # issue 26: loops over zip(a, b) passed on nothing when one side was empty or shorter
    import re

    here = Path(__file__).resolve().parent
    loose = [f"{p.name}:{i}" for p in sorted(here.glob("*.py")) for i, ln in enumerate(p.read_text().splitlines(), 1)
             if re.search(r"\bfor\b.*\bin zip\(", ln) and "strict=True" not in ln]
    assert loose == [], "zip loops without strict=True: " + ", ".join(loose)
