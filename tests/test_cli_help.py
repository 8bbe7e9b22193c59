"""The command line's help, version, completion and choices: plain words, the exit codes the code uses,
choices that are the library's own lists."""

from __future__ import annotations

import re
import subprocess
import sys

import pytest
from typer.testing import CliRunner

import gantry
from cli import main as cli_main
from cli.main import app


def _help(*args: str) -> str:
    res = CliRunner().invoke(app, [*args, "--help"], env={"COLUMNS": "200"})
    assert res.exit_code == 0, res.output
    return res.output


def test_help_says_what_the_tool_does_and_lists_every_exit_code():
    text = _help()
    assert "Reproduce J. M. Rieber's 2001 thesis" in text
    assert not re.search(r"``|:mod:|:func:|:class:", text)          # no raw reST
    codes = {int(c) for c in re.findall(r"\b(\d+) (?=[a-z])", text.split("Exit codes:")[1])}
    used = {v for k, v in vars(cli_main).items() if k.startswith("EXIT_") and isinstance(v, int)}
    assert codes == used == {0, 1, 2, 3, 4, 70, 130}
    for command in ("validate", "design", "simulate", "report", "sweep", "run", "check", "robustness", "export"):
        assert re.search(rf"^\s+{command}\s+\S", text, re.M), command


def test_version_and_completion():
    res = CliRunner().invoke(app, ["--version"])
    assert res.exit_code == 0 and res.output.strip() == f"gantry {gantry.__version__}"
    assert "--install-completion" in _help()


def test_choices_are_the_librarys():
    from gantry.executor import EXECUTORS
    from gantry.io.controller_store import DISCRETE, METHODS
    from gantry.io.export import FORMATS

    assert tuple(e.value for e in cli_main.Executor) == tuple(EXECUTORS)
    assert tuple(f.value for f in cli_main.ExportFormat) == FORMATS
    assert {m.value for m in cli_main.ExportMethod} == {*METHODS, "cont", DISCRETE}
    bad = CliRunner().invoke(app, ["run", "--executor", "slurm"])
    assert bad.exit_code == 2 and "'slurm' is not one of 'local', 'dask'" in bad.output


@pytest.mark.parametrize("command", ["run", "design", "simulate", "validate", "check", "sweep", "report", "robustness"])
def test_every_experiment_command_takes_set(command):
    assert "--set KEY=VALUE" in _help(command)


def test_help_does_not_load_the_library():
    # `gantry --help` stays fast: neither the runner nor the numerical stack is imported for it
    code = ("import sys; from cli.main import app; from typer.testing import CliRunner; CliRunner().invoke(app, ['--help']);"
            "print(sorted(m for m in ('gantry.runner', 'control', 'cvxpy', 'numba', 'scipy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
