"""Progress reporting (gantry.runner.progress): the runner reports to a reporter it is given and never prints.

References: the items themselves (one bar of len(items), advanced once per item; a notice passed through
verbatim) and the source tree (no call of ``print`` or write to sys.stdout / sys.stderr in gantry/, the
rendering lives in cli/; import-linter's forbidden contract keeps rich and typer out of gantry/).
"""

from __future__ import annotations

import ast
from contextlib import contextmanager
from pathlib import Path

import pytest

from gantry.runner.options import RunOptions
from gantry.runner.progress import map_items, notice

GANTRY = Path(__file__).resolve().parent.parent / "gantry"


class _Recorder:
    """A ProgressReporter that records what it is told."""

    def __init__(self) -> None:
        self.bars: list[tuple[str, int]] = []
        self.advanced = 0
        self.notices: list[str] = []

    @contextmanager
    def bar(self, description: str, total: int):
        self.bars.append((description, total))
        rec = self

        class _B:
            def advance(self, n: int = 1) -> None:
                rec.advanced += n
        yield _B()

    def notice(self, text: str) -> None:
        self.notices.append(text)


def _square(x: int) -> int:
    return x * x


def _chatty(x: int) -> int:
    from gantry.executor import report_event

    for k in range(3):
        report_event(f"item {x}: step {k}")
    return x


class _Noting(_Recorder):
    """A recorder whose bar also takes events (``note``), in the order they arrive, with the advances."""

    @contextmanager
    def bar(self, description: str, total: int):
        self.log: list[str] = []
        rec = self

        class _B:
            def advance(self, n: int = 1) -> None:
                rec.log.append("advance")

            def note(self, text: str) -> None:
                rec.log.append(text)
        yield _B()


@pytest.mark.parametrize("jobs", [1, 2])
def test_events_of_a_running_item_reach_the_bar_before_its_result(jobs):
    # reference: the work function's own sequence: each item's three events, in order, before its advance
    rec = _Noting()
    assert map_items(RunOptions(progress=rec, jobs=jobs), _chatty, [0, 1, 2], "chatty", isolate=True) == [0, 1, 2]
    assert rec.log.count("advance") == 3
    for x in range(3):
        mine = [e for e in rec.log if e.startswith(f"item {x}:")]
        assert mine == [f"item {x}: step {k}" for k in range(3)]
    # every advance follows the three events of an item that has not advanced yet
    done: set[int] = set()
    for j, e in enumerate(rec.log):
        if e == "advance":
            finished = {x for x in range(3) if f"item {x}: step 2" in rec.log[:j]} - done
            assert finished, rec.log
            done.add(min(finished))


def test_a_bar_without_note_and_no_reporter_get_no_events():
    assert map_items(RunOptions(progress=_Recorder()), _chatty, [5], "old reporter") == [5]
    assert map_items(RunOptions(), _chatty, [6], "nobody") == [6]


def test_map_items_reports_one_bar_advanced_once_per_item():
    rec = _Recorder()
    out = map_items(RunOptions(progress=rec), _square, range(5), "squares [0, 4]")
    assert out == [0, 1, 4, 9, 16]
    assert rec.bars == [("squares [0, 4]", 5)] and rec.advanced == 5


def test_notice_reaches_the_reporter_verbatim_and_is_silent_without_one():
    rec = _Recorder()
    notice(RunOptions(progress=rec), "cache entry [x] corrupt: redone")
    assert rec.notices == ["cache entry [x] corrupt: redone"]
    notice(RunOptions(), "nobody listens")           # no reporter: nothing happens, nothing raises
    assert map_items(RunOptions(), _square, [3], "one") == [9]


def _printing_calls(source: str, name: str) -> list[str]:
    tree = ast.parse(source)
    hits = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Call):
            continue
        f = node.func
        if isinstance(f, ast.Name) and f.id in ("print", "breakpoint"):
            hits.append(f"{name}:{node.lineno}: {f.id}()")
        elif (isinstance(f, ast.Attribute) and f.attr in ("write", "print")
              and isinstance(f.value, ast.Attribute) and f.value.attr in ("stdout", "stderr")):
            hits.append(f"{name}:{node.lineno}: {ast.unparse(f)}()")
    return hits


def test_the_library_never_prints():
    files = sorted(GANTRY.rglob("*.py"))
    assert len(files) > 50
    hits = [h for p in files for h in _printing_calls(p.read_text(encoding="utf-8"), str(p.relative_to(GANTRY)))]
    assert hits == [], "only cli/ prints; the library returns typed results: " + "; ".join(hits)


def test_the_print_finder_finds_prints():
    src = "import sys\ndef f():\n    print('x')\n    sys.stderr.write('y')\n    log.print('not stdout')\n"
    assert _printing_calls(src, "m.py") == ["m.py:3: print()", "m.py:4: sys.stderr.write()"]


def test_a_run_into_a_log_prints_one_line_per_event(tmp_path):
    # issue 28: a redirected run printed nothing until the end, then every bar at once
    import re

    from small_experiments import small_lti
    from typer.testing import CliRunner

    from cli.main import app

    (tmp_path / "sc.yaml").write_text(small_lti("sc", (10, 25), horizon=0.3))
    res = CliRunner().invoke(app, ["run", str(tmp_path / "sc.yaml"), "--results", str(tmp_path / "r")])
    assert res.exit_code == 0, res.output
    events = [ln for ln in res.output.splitlines() if ln.startswith("  ")]
    assert re.fullmatch(r"  LTI: LTI design started \(\d+\.\d s\)", events[0])
    assert re.fullmatch(r"  LTI: done, gamma \d\.\d+, checks passed \(\d+\.\d s\)", events[1])
    lines = [ln for ln in res.output.splitlines() if not ln.startswith("  ")]
    i = lines.index("designing LTI: started (1 items)")
    assert re.fullmatch(r"designing LTI: 1/1 done \(\d+\.\d s\)", lines[i + 1])
    assert re.fullmatch(r"designing LTI: finished in \d+\.\d s", lines[i + 2])
    j = lines.index("simulating 2 scenarios: started (2 items)")
    assert [ln.split(":")[1].split("(")[0].strip() for ln in lines[j + 1:j + 3]] == ["1/2 done", "2/2 done"]
    assert "━" not in res.output          # no bar drawn into a file


def test_the_terminal_bar_shows_the_last_event_of_each_item():
    # reference: the events given, keyed by their item (the text before ': '), the latest one kept
    from cli.render import _Bar

    class _Prog:
        fields: dict = {}

        def update(self, task, **kw):
            self.fields.update(kw)
    prog = _Prog()
    bar = _Bar(prog, 0)
    for text in ("GS2: min-gamma 4.58", "GS1: started", "GS2: back-off gamma 4.67 certified"):
        bar.note(text)
    assert prog.fields["status"] == "GS2: back-off gamma 4.67 certified | GS1: started"
