"""Hostile input and corrupted caches (issue 12): nothing lost, nothing silently wrong.

Each hostile case runs the CLI (``gantry run`` unless stated) in a sandbox
folder and asserts the exit code, that the message names the file, line and
field (a regex on the whole message, brackets included, so console markup
cannot eat them), that no traceback is printed, and that nothing was written
anywhere in the sandbox (a bad input is refused before any work). The
experiments are refused in milliseconds; the limits are those of
gantry.io.limits (docs/reliability.md).

Then: property-based fuzzing of the bundled experiments (Hypothesis), and
each kind of cache corruption, detected and redesigned.
"""

from __future__ import annotations

import json
import os
import re
import resource
import shutil
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st
from small_experiments import LTI_DESIGN as LTI_DESIGN_TEXT, small_lti
from typer.testing import CliRunner

from cli.main import app

ROOT = Path(__file__).resolve().parent.parent
EXPERIMENTS = ROOT / "experiments"
runner = CliRunner()

LTI = "designs:\n  - {id: A, type: LTI}\n"
GS = "designs:\n  - {id: A, type: GS2}\n"


def snapshot(folder: Path) -> dict[str, tuple[int, int]]:
    """Every file, folder and link under ``folder`` with its size and modification time."""
    out = {}
    for p in sorted(folder.rglob("*")):
        st_ = p.lstat()
        out[str(p.relative_to(folder))] = (st_.st_size, st_.st_mtime_ns)
    return out


def flat(text: str) -> str:
    return " ".join(text.split())


@dataclass
class Case:
    """A hostile input: files to write, CLI arguments, expected exit code and message (regex)."""

    id: str
    files: dict[str, str | bytes]
    message: str
    args: tuple[str, ...] = ("run", "exp.yaml", "--results", "results")
    code: int = 2
    setup: Callable[[Path], None] | None = field(default=None, repr=False)


def _deep(n: int) -> str:
    return "name: x\ndescription: " + "[" * n + "]" * n + "\n"


def _bomb() -> str:
    lines = ['name: x', 'a0: &a0 ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]']
    for k in range(1, 9):
        lines.append(f"a{k}: &a{k} [" + ", ".join([f"*a{k - 1}"] * 9) + "]")
    return "\n".join(lines) + "\n"


def _chain(n: int) -> dict[str, str]:
    files = {"exp.yaml": "name: x\ninclude: [c1.yaml]\n"}
    for k in range(1, n):
        files[f"c{k}.yaml"] = f"name: c{k}\ninclude: [c{k + 1}.yaml]\n"
    files[f"c{n}.yaml"] = f"name: c{n}\n"
    return files


def _link_below(sub: str):
    """A link at results/<sub> to a folder outside the sandbox's work folder (with a user's index.json in it)."""
    def setup(work: Path) -> None:
        (work.parent / "outside").mkdir()
        (work.parent / "outside" / "index.json").write_text("the user's own file")
        (work / "results" / sub).parent.mkdir(parents=True)
        (work / "results" / sub).symlink_to(work.parent / "outside")
    return setup


def _symlink_out(work: Path) -> None:
    (work.parent / "outside").mkdir()
    (work / "results").mkdir()
    (work / "results" / "x").symlink_to(work.parent / "outside")


def _link_loop(work: Path) -> None:
    (work / "loop1").symlink_to("loop2")
    (work / "loop2").symlink_to("loop1")


CASES = [
    # ---- names that become paths (the data-loss reports of the issue)
    Case("name-dot", {"exp.yaml": 'name: "."\n'}, r"exp\.yaml:1: name: must be 1-64 characters .* got '\.'"),
    Case("name-dotdot", {"exp.yaml": 'name: ".."\n' + LTI}, r"exp\.yaml:1: name: must be 1-64 characters .* got '\.\.'"),
    Case("name-separator", {"exp.yaml": 'name: "a/b"\n'}, r"exp\.yaml:1: name: .* got 'a/b'"),
    Case("name-escape", {"exp.yaml": 'name: "../../etc"\n'}, r"exp\.yaml:1: name: .* got '\.\./\.\./etc'"),
    Case("name-too-long", {"exp.yaml": f"name: {'x' * 65}\n"}, r"exp\.yaml:1: name: must be 1-64 characters"),
    Case("name-reserved", {"exp.yaml": "name: cache\n"}, r"exp\.yaml:1: name: 'cache' is a folder of the results root"),
    Case("design-id-dotdot", {"exp.yaml": 'name: "."\ndesigns:\n  - {id: "..", type: LTI}\n'},
         r"exp\.yaml:3: designs\.0\.id: must be 1-64 characters .* got '\.\.'"),
    Case("design-id-space", {"exp.yaml": 'name: x\ndesigns:\n  - {id: "a b", type: LTI}\n'},
         r"exp\.yaml:3: designs\.0\.id: .* got 'a b'"),
    Case("sweep-name-separator", {"exp.yaml": 'name: x\n' + LTI + 'sweeps:\n  - name: "../s"\n'
                                                                    '    parameter: designs.0.x_H\n    values: [0.4]\n'},
         r"exp\.yaml:5: sweeps\.0\.name: .* got '\.\./s'"),
    Case("controller-ref-escape", {"exp.yaml": 'name: x\n' + LTI + 'scenarios:\n  - controllers: ["../A"]\n'},
         r"exp\.yaml:5: scenarios\.0\.controllers\.0: .* got '\.\./A'"),
    Case("results-link-outside", {"exp.yaml": "name: x\n"},
         r"results path results/x is a link to .*; gantry writes only inside the results root", setup=_symlink_out),
    # ---- parsing limits
    Case("alias-bomb", {"exp.yaml": _bomb()}, r"exp\.yaml:\d+: more than 64 alias uses"),
    Case("alias-expansion", {"exp.yaml": "name: x\na: &a [" + ", ".join(["1"] * 3000) + "]\nb: [*a, *a, *a, *a, *a, "
                                         "*a, *a, *a]\n"}, r"exp\.yaml:3: more than 20000 YAML nodes once aliases"),
    Case("recursive-alias", {"exp.yaml": "name: x\na: &a [1, *a]\n"}, r"exp\.yaml:2: recursive alias"),
    Case("nesting-3000", {"exp.yaml": _deep(3000)}, r"exp\.yaml:2: nesting deeper than 32 levels"),
    Case("file-too-large", {"exp.yaml": "name: x\n" + "#" * (1 << 20) + "\n"},
         r"exp\.yaml: experiment file larger than 1048576 bytes"),
    Case("not-utf8", {"exp.yaml": b"name: x\ndescription: caf\xe9\n"}, r"exp\.yaml:2: not UTF-8 text \(byte 0xe9"),
    Case("binary", {"exp.yaml": b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR"}, r"exp\.yaml:3: binary data \(a NUL byte\)"),
    Case("empty-file", {"exp.yaml": ""}, r"exp\.yaml:1: \(top level\): an experiment file must be a YAML mapping"),
    Case("not-a-mapping", {"exp.yaml": "- 1\n- 2\n"}, r"exp\.yaml:1: \(top level\): .* got list"),
    Case("two-documents", {"exp.yaml": "name: x\n---\nname: y\n"}, r"exp\.yaml:2: invalid YAML"),
    Case("python-tag", {"exp.yaml": "name: !!python/object:os.system x\n"}, r"exp\.yaml:1: invalid YAML"),
    Case("duplicate-key", {"exp.yaml": "name: x\ndescription: a\nname: y\n"},
         r"exp\.yaml:3: duplicate key 'name' \(first given on line 1\)"),
    Case("duplicate-weight", {"exp.yaml": "name: x\ndesigns:\n  - id: A\n    type: LTI\n    weights:\n      omega: 400\n"
                                          "      omega: 500\n"}, r"exp\.yaml:7: duplicate key 'omega' \(first given on line 6\)"),
    Case("include-cycle", {"exp.yaml": "name: x\ninclude: [b.yaml]\n", "b.yaml": "name: b\ninclude: [exp.yaml]\n"},
         r"b\.yaml:2: include\.0: include cycle: \S*exp\.yaml -> \S*b\.yaml -> \S*exp\.yaml"),
    Case("include-self", {"exp.yaml": "name: x\ninclude: [exp.yaml]\n"}, r"exp\.yaml:2: include\.0: include cycle"),
    Case("include-too-deep", _chain(10), r"c7\.yaml:2: include\.0: includes nested deeper than 8 files"),
    Case("include-missing", {"exp.yaml": "name: x\ninclude: [nope.yaml]\n"},
         r"exp\.yaml:2: include\.0: included file 'nope\.yaml' does not exist"),
    Case("include-conflict", {"exp.yaml": "name: x\n" + LTI + "include: [b.yaml]\n",
                              "b.yaml": "name: b\ndesigns:\n  - {id: A, type: GS2}\n"},
         r"b\.yaml:3: designs\.A\.id: design id 'A' defined twice with different settings"),
    Case("bool-is-not-a-number", {"exp.yaml": "name: x\ndesigns:\n  - id: A\n    type: LTI\n    weights: {omega: true}\n"},
         r"exp\.yaml:5: designs\.A\.weights\.omega: Input should be a valid number \(got True\)"),
    Case("string-is-not-a-number", {"exp.yaml": "name: x\ndesigns:\n  - id: A\n    type: LTI\n    x_H: '0.5'\n"},
         r"exp\.yaml:5: designs\.A\.x_H: Input should be a valid number \(got '0\.5'\)"),
    Case("float-is-not-an-int", {"exp.yaml": "name: x\nmodel: {n_modes: 5.5}\n"},
         r"exp\.yaml:2: model\.n_modes: Input should be a valid integer"),
    # ---- resource bounds
    Case("grid-q-1e8", {"exp.yaml": "name: x\ndesigns:\n  - id: A\n    type: GS2\n    controller_grid: "
                                    "{start: 0.2, stop: 0.6, q: 100000000}\n"},
         r"exp\.yaml:5: designs\.A\.controller_grid\.q: must lie in \[2, 401\] .* got 100000000"),
    Case("verify-step-1e-12", {"exp.yaml": "name: x\ndesigns:\n  - {id: A, type: GS2, verify_step: 1.0e-12}\n"},
         r"exp\.yaml:3: designs\.A\.verify_step: must lie in \[0\.0001, 0\.1\] m"),
    Case("log-rate-1e12", {"exp.yaml": "name: x\nsimulation:\n  log_rate_hz: 1.0e12\n"},
         r"exp\.yaml:3: simulation\.log_rate_hz: must lie in \[1, 10000\] Hz"),
    Case("horizon-1e9", {"exp.yaml": "name: x\n" + LTI + "scenarios:\n  - {controllers: [A], horizon: 1.0e9}\n"},
         r"exp\.yaml:5: scenarios\.0\.horizon: must lie in \[0, 20\] s"),
    Case("horizon-inf", {"exp.yaml": "name: x\n" + LTI + "scenarios:\n  - {controllers: [A], horizon: .inf}\n"},
         r"exp\.yaml:5: scenarios\.0\.horizon: Input should be a finite number"),
    Case("horizon-nan", {"exp.yaml": "name: x\n" + LTI + "scenarios:\n  - {controllers: [A], horizon: .nan}\n"},
         r"exp\.yaml:5: scenarios\.0\.horizon: Input should be a finite number"),
    Case("design-grid-huge", {"exp.yaml": "name: x\ndesigns:\n  - id: A\n    type: GS2\n    design_grid: ["
                                          + ", ".join(f"{0.18 + k * 0.001:.3f}" for k in range(100)) + "]\n"},
         r"exp\.yaml:5: designs\.A\.design_grid: List should have at most 41 items"),
    # ---- found before any design runs (were found after the designs, or with the wrong field)
    Case("lti-x_H-off-beam", {"exp.yaml": "name: x\ndesigns:\n  - id: A\n    type: LTI\n    x_H: 0.9\n"},
         r"exp\.yaml:5: designs\.A\.x_H: must lie on the beam \[0, 0\.8\] m \(model\.beam\.l\); got 0\.9"),
    Case("head-fixed-off-beam", {"exp.yaml": "name: x\n" + LTI + "scenarios:\n  - controllers: [A]\n"
                                             "    heads: ['0.2', 0.95]\n"},
         r"exp\.yaml:6: scenarios\.0\.heads\.1: head position 0\.95 m must stay on the beam \[0, 0\.8\] m"),
    Case("head-start-off-beam", {"exp.yaml": "name: x\n" + LTI + "scenarios:\n  - controllers: [A]\n"
                                             "    head_start: 0.6\n"},
         r"exp\.yaml:6: scenarios\.0\.head_start: the moving head \(from 0\.6 m to 1 m\) must stay on the beam"),
    Case("head-profile-off-beam", {"exp.yaml": "name: x\n" + LTI + "scenarios:\n  - controllers: [A]\n    head_profile: "
                                               "{distance: -0.5, v_max: 2, a_max: 20, t_r: 0.02}\n"},
         r"exp\.yaml:6: scenarios\.0\.head_profile: the moving head \(from 0\.2 m to -0\.3 m\) must stay on the beam"),
    Case("gs-head-outside-scheduling", {"exp.yaml": "name: x\n" + GS + "scenarios:\n  - controllers: [A]\n"
                                                    "    heads: [0.7]\n"},
         r"exp\.yaml:6: scenarios\.0\.heads\.0: head position 0\.7 m must stay within the scheduling range "
         r"\[0\.2, 0\.6\] m of GS2 design 'A'"),
    Case("gs-head-too-fast", {"exp.yaml": "name: x\ndesigns:\n  - {id: A, type: GS2, rate_bounds: [-1, 1]}\n"
                                          "scenarios:\n  - controllers: [A]\n"},
         r"exp\.yaml:5: scenarios\.0\.heads\.0: the head velocity 2\.5 m/s exceeds the rate bound 1 m/s of design 'A'"),
    Case("horizon-shorter-than-move", {"exp.yaml": "name: x\n" + LTI + "scenarios:\n  - controllers: [A]\n"
                                                   "    horizon: 0.2\n"},
         r"exp\.yaml:6: scenarios\.0\.horizon: must cover the motion: profiles\.0 lasts 0\.3233 s; got 0\.2"),
    Case("impossible-optimal-profile", {"exp.yaml": "name: x\n" + LTI + "scenarios:\n  - controllers: [A]\n"
                                                    "    profiles:\n      - {optimal_distance: 0.5, F_max: 40}\n"},
         r"exp\.yaml:7: scenarios\.0\.profiles\.0\.F_max: must exceed the Coulomb friction F_c = 50 N"),
    Case("optimal-profile-above-drive", {"exp.yaml": "name: x\n" + LTI + "scenarios:\n  - controllers: [A]\n"
                                                     "    profiles:\n      - {optimal_distance: 0.5, F_max: 5000}\n"},
         r"exp\.yaml:7: scenarios\.0\.profiles\.0\.F_max: must be <= the drive's F_max = 900 N"),
    Case("profile-beyond-drive", {"exp.yaml": "name: x\n" + LTI + "scenarios:\n  - controllers: [A]\n    profiles:\n"
                                              "      - {distance: 0.5, v_max: 3, a_max: 200, t_r: 0.01}\n"},
         r"exp\.yaml:7: scenarios\.0\.profiles\.0: the profile asks the drive for 5090 N .* more than 1\.5 x F_max"),
    Case("bad-sweep-path", {"exp.yaml": "name: x\nsweeps:\n  - name: s\n    parameter: model.beam.nonsense\n"
                                        "    values: [1]\n"},
         r"exp\.yaml:4: sweeps\.s\.parameter: parameter path 'model\.beam\.nonsense': 'nonsense' is not a field"),
    Case("bad-sweep-index", {"exp.yaml": "name: x\n" + LTI + "sweeps:\n  - name: s\n    parameter: designs.3.x_H\n"
                                         "    values: [0.4]\n"},
         r"exp\.yaml:6: sweeps\.s\.parameter: parameter path 'designs\.3\.x_H': 'designs\.3' does not exist"),
    Case("bad-sweep-value", {"exp.yaml": "name: x\n" + LTI + "sweeps:\n  - name: s\n    parameter: designs.0.x_H\n"
                                         "    values:\n      - 0.4\n      - 1.5\n"},
         r"exp\.yaml:9: sweeps\.s\.values\.1: with this value, designs\.0\.x_H: must lie on the beam \[0, 0\.8\] m"),
    Case("unknown-figure", {"exp.yaml": "name: x\nfigures: [sensitivity, fig9]\n"},
         r"exp\.yaml:2: figures\.1: Input should be '4\.19', .* or 'tornado' \(got 'fig9'\)"),
    Case("unknown-table", {"exp.yaml": "name: x\ntables:\n  - '2.2'\n  - '9.9'\n"},
         r"exp\.yaml:4: tables\.1: Input should be '2\.2'"),
    Case("unknown-controller", {"exp.yaml": "name: x\n" + LTI + "scenarios:\n  - controllers: [B]\n"},
         r"exp\.yaml:5: scenarios\.0\.controllers\.0: unknown design id 'B'; defined: \['A'\]"),
    Case("duplicate-design-id", {"exp.yaml": "name: x\ndesigns:\n  - {id: A, type: LTI}\n  - {id: A, type: GS2}\n"},
         r"exp\.yaml:4: designs\.1\.id: design id 'A' is used twice"),
    Case("rate-bounds-brackets", {"exp.yaml": "name: x\ndesigns:\n  - {id: A, type: GS2, rate_bounds: [3, 1]}\n"},
         r"exp\.yaml:3: designs\.A\.rate_bounds: must be \[low, high\] with high > low; got \[3\.0, 1\.0\]"),
    Case("grid-reversed", {"exp.yaml": "name: x\ndesigns:\n  - id: A\n    type: GS2\n    controller_grid:\n"
                                       "      start: 0.6\n      stop: 0.2\n      q: 3\n"},
         r"exp\.yaml:7: designs\.A\.controller_grid\.stop: must be > start \(0\.6\); got 0\.2"),
    Case("weight-unused-by-type", {"exp.yaml": "name: x\ndesigns:\n  - id: A\n    type: GS2\n    weights: {zeta: 0.9}\n"},
         r"exp\.yaml:5: designs\.A\.weights\.zeta: not used by GS2 designs; allowed for GS2: \["),
    Case("gs-weight-zero", {"exp.yaml": "name: x\ndesigns:\n  - id: A\n    type: GS2\n    weights:\n      W_d2: 0\n"},
         r"exp\.yaml:6: designs\.A\.weights\.W_d2: must be > 0 for GS2 designs"),
    Case("sampling-time-mismatch", {"exp.yaml": "name: x\ndesigns:\n  - id: A\n    type: LTI\n    discretization: "
                                                "{T: 1.0e-3}\nscenarios:\n  - controllers: [A]\n"},
         r"exp\.yaml:5: designs\.A\.discretization\.T: must equal the simulation's sampling time 0\.0001 s"),
    Case("model-head-range", {"exp.yaml": "name: x\nmodel:\n  head:\n    x_H_min: 0.5\n    x_H_max: 0.3\n"},
         r"exp\.yaml:5: model\.head\.x_H_max: The 'x_H_max' parameter must be > x_H_min = 0\.5"),
    Case("pct-and-absolute", {"exp.yaml": "name: x\nmodel:\n  beam: {beam_mass_pct: 50, rho_A: 5}\n"},
         r"exp\.yaml:3: model\.beam\.beam_mass_pct: give either beam_mass_pct or rho_A, not both"),
    # ---- options and the results folder
    Case("unknown-executor", {"exp.yaml": "name: x\n"},
         r"Invalid value for '--executor'.*'slurm' is not one of 'local', 'dask'",
         args=("run", "exp.yaml", "--results", "results", "--executor", "slurm")),
    Case("scheduler-without-dask", {"exp.yaml": "name: x\n"}, r"--scheduler is only valid with --executor dask",
         args=("run", "exp.yaml", "--results", "results", "--scheduler", "tcp://x:1")),
    Case("results-is-a-file", {"exp.yaml": "name: x\n", "results": "not a folder"},
         r"results path results exists and is not a folder"),
    Case("results-cannot-be-created", {"exp.yaml": "name: x\n", "blocker": "a file"},
         r"cannot create the results folder blocker/sub \(Not a directory\)",
         args=("run", "exp.yaml", "--results", "blocker/sub")),
    Case("experiment-folder-is-a-file", {"exp.yaml": "name: x\n", "results/x": "a file"},
         r"results path results/x exists and is not a folder"),
    Case("missing-experiment", {}, r"nope\.yaml: cannot read experiment file", args=("design", "nope.yaml")),
    Case("experiment-is-a-folder", {"exp.yaml/inner": "x"}, r"exp\.yaml: cannot read experiment file"),
    # ---- numbers: the YAML 1.2 core schema (issue 25)
    Case("subnormal-float", {"exp.yaml": "name: x\nmodel:\n  beam: {E: 1e-320}\n"},
         r"exp\.yaml:3: .*1e-320 is outside the range of normal floating-point numbers"),
    Case("float-overflow", {"exp.yaml": "name: x\nmodel:\n  beam: {E: 1e400}\n"},
         r"exp\.yaml:3: .*1e400 is outside the range of normal floating-point numbers"),
    Case("binary-integer", {"exp.yaml": "name: x\n" + "designs:\n  - {id: A, type: LTI, weights: {omega: 0b101}}\n"},
         r"exp\.yaml:3: .*omega"),
    Case("sexagesimal-integer", {"exp.yaml": "name: x\n" + "designs:\n  - {id: A, type: LTI, weights: {omega: 1:30}}\n"},
         r"exp\.yaml:3: .*omega"),
    Case("experiment-is-a-fifo", {}, r"exp\.yaml: cannot read experiment file \(it is a FIFO \(named pipe\), not a regular file\)",
         setup=lambda work: os.mkfifo(work / "exp.yaml")),
    Case("complex-key", {"exp.yaml": "name: x\n? [a, b]\n: 1\n"}, r"exp\.yaml:2: a mapping key must be a plain name, not a list"),
    Case("nul-in-include", {"exp.yaml": 'name: x\ninclude: ["a\\0b.yaml"]\n'},
         r"exp\.yaml:2: include\.0: cannot resolve included file .*embedded null byte"),
    Case("set-include", {"exp.yaml": "name: x\n" + LTI}, r"--set include=\[other\.yaml\]: includes are resolved when the file loads",
         args=("run", "exp.yaml", "--results", "results", "--set", "include=[other.yaml]")),
    Case("set-deeply-nested", {"exp.yaml": "name: x\n" + LTI}, r"nests too deeply",
         args=("run", "exp.yaml", "--results", "results", "--set", "description=" + "[" * 3000 + "]" * 3000)),
    # ---- scenario ids that would collide (issue 25: the second run was dropped, its row showed the first's)
    Case("scenario-id-head-start", {"exp.yaml": "name: x\n" + LTI + (
        "scenarios:\n"
        "  - {controllers: [A], profiles: [{distance_mm: 500, type: smooth}], heads: [moving], head_start: 0.2}\n"
        "  - {controllers: [A], profiles: [{distance_mm: 500, type: smooth}], heads: [moving], head_start: 0.35}\n")},
         r"exp\.yaml:\d+: scenarios\.1\.heads\.0: scenario A-500mm-smooth-moving is also run by scenarios\.0 with "
         r"another head_start"),
    Case("scenario-id-F_max", {"exp.yaml": "name: x\n" + LTI + (
        "scenarios:\n"
        "  - {controllers: [A], profiles: [{optimal_distance: 0.5, t_r: 0.01, F_max: 400}], heads: ['0.4'], horizon: 1.5}\n"
        "  - {controllers: [A], profiles: [{optimal_distance: 0.5, t_r: 0.01, F_max: 800}], heads: ['0.4'], horizon: 1.5}\n")},
         r"scenarios\.1\.heads\.0: scenario A-500mm-optimal-0\.4 is also run by scenarios\.0 with another beam profile"),
    Case("baseline-outside-project", {"exp.yaml": "name: x\n" + LTI + "check: {baseline: ../../../../etc/passwd}\n"},
         r"exp\.yaml:4: check\.baseline: must be a relative path inside the project, without '\.\.'",
         args=("check", "exp.yaml", "--results", "results")),
    # ---- links inside the results tree that point outside it (issue 25: designs were copied through them)
    Case("link-at-designs", {"exp.yaml": "name: x\n" + LTI}, r"results path results/x/designs is a link to .*outside"
         r"|results/x/designs is a link to .*; gantry writes only inside the results root", setup=_link_below("x/designs")),
    Case("link-at-cache-designs", {"exp.yaml": "name: x\n" + LTI},
         r"results/cache/designs is a link to .*; gantry writes only inside the results root",
         setup=_link_below("cache/designs")),
    Case("link-at-figures", {"exp.yaml": "name: x\n" + LTI},
         r"results/x/figures is a link to .*; gantry writes only inside the results root", setup=_link_below("x/figures")),
    # ---- the results tree itself (issue 25: tracebacks in a worker after the designs ran)
    Case("results-empty", {"exp.yaml": "name: x\n" + LTI}, r"--results '': the results root must be a folder, not an "
         r"empty name", args=("run", "exp.yaml", "--results", "")),
    Case("results-link-loop", {"exp.yaml": "name: x\n" + LTI}, r"the results folder loop1 is a symbolic link loop",
         args=("run", "exp.yaml", "--results", "loop1"), setup=_link_loop),
    Case("results-not-utf8", {"exp.yaml": "name: x\n" + LTI}, r"--results 'r\\udcff': the results path is not valid "
         r"UTF-8", args=("run", "exp.yaml", "--results", "r\udcff")),
    Case("cache-is-a-file", {"exp.yaml": "name: x\n" + LTI, "results/cache": "a user's file"},
         r"results path results/cache exists and is not a folder; gantry writes a folder there"),
    Case("cache-designs-is-a-file", {"exp.yaml": "name: x\n" + LTI, "results/cache/designs": "a user's file"},
         r"results path results/cache/designs exists and is not a folder"),
    Case("experiment-designs-is-a-file", {"exp.yaml": "name: x\n" + LTI, "results/x/designs": "a user's file"},
         r"results path results/x/designs exists and is not a folder"),
    Case("subnormal-set", {"exp.yaml": "name: x\n" + LTI}, r"--set designs\.A\.weights\.omega=1e-320: .*outside the range",
         args=("run", "exp.yaml", "--results", "results", "--set", "designs.A.weights.omega=1e-320")),
]


def test_at_least_40_hostile_cases():
    assert len(CASES) >= 40 and len({c.id for c in CASES}) == len(CASES)


@pytest.mark.parametrize("case", CASES, ids=[c.id for c in CASES])
def test_hostile_input(case, tmp_path, monkeypatch):
    sandbox = tmp_path / "sandbox"
    work = sandbox / "work"
    work.mkdir(parents=True)
    for name, body in case.files.items():
        (work / name).parent.mkdir(parents=True, exist_ok=True)
        (work / name).write_bytes(body if isinstance(body, bytes) else body.encode())
    if case.setup:
        case.setup(work)
    monkeypatch.chdir(work)
    before = snapshot(sandbox)
    t0 = time.perf_counter()
    res = runner.invoke(app, list(case.args))
    wall = time.perf_counter() - t0
    out = flat(res.output)
    assert res.exit_code == case.code, res.output
    assert re.search(case.message, out), out
    assert "Traceback" not in res.output
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    assert snapshot(sandbox) == before, "a refused input wrote something"
    assert wall < 10.0, f"refusing the input took {wall:.1f} s"


# --------------------------------------------------------------------------- fuzzing
BUNDLED = sorted(EXPERIMENTS.glob("*.yaml"))
HOSTILE_VALUES = st.one_of(
    st.none(), st.booleans(), st.integers(min_value=-10**12, max_value=10**12),
    st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([0, -1, 1e300, -1e-300, 1e-12, 1e9]),
    st.text(max_size=30), st.sampled_from([".", "..", "../x", "a/b", "x" * 100, "cache", "[low, high]", "all", "moving"]),
    st.lists(st.floats(allow_nan=False, min_value=-10, max_value=10), max_size=5),
    st.dictionaries(st.sampled_from(["start", "stop", "q", "bogus"]), st.integers(-5, 500), max_size=3),
)


def _paths(data, prefix=()):
    yield prefix
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _paths(v, prefix + (i,))


def _mutate(data, path, op, value):
    if not path:
        return value if op == "replace" else data
    parent = data
    for p in path[:-1]:
        parent = parent[p]
    key = path[-1]
    if op == "replace":
        parent[key] = value
    elif op == "delete":
        del parent[key]
    elif op == "duplicate" and isinstance(parent, list):
        parent.insert(key, parent[key])
    elif op == "add" and isinstance(parent, dict):
        parent[f"extra_{key}"] = value
    return data


@pytest.fixture(scope="module")
def experiment_copies(tmp_path_factory):
    folder = tmp_path_factory.mktemp("fuzz") / "experiments"
    shutil.copytree(EXPERIMENTS, folder)
    return folder


@settings(max_examples=250, deadline=5000, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(which=st.sampled_from([p.name for p in BUNDLED]), pick=st.integers(min_value=0),
       op=st.sampled_from(["replace", "replace", "delete", "duplicate", "add"]), value=HOSTILE_VALUES)
def test_fuzzed_bundled_experiments_succeed_or_exit_2(experiment_copies, which, pick, op, value):
    # a random mutation of a bundled experiment: `gantry validate` accepts it or refuses it with
    # exit 2 and a file:line: message; never a traceback, within 5 s (deadline) and bounded memory
    data = yaml.safe_load((EXPERIMENTS / which).read_text())
    paths = list(_paths(data))
    data = _mutate(data, paths[pick % len(paths)], op, value)
    target = experiment_copies / f"fuzz_{which}"
    target.write_text(yaml.safe_dump(data, sort_keys=False))
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    res = runner.invoke(app, ["validate", str(target), "--results", str(experiment_copies / "results")])
    assert res.exit_code in (0, 2), res.output
    assert "Traceback" not in res.output
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    event(f"exit {res.exit_code}")
    if res.exit_code == 2:
        lines = [ln for ln in res.output.splitlines() if ln.strip()]
        assert lines[0].startswith("error: ")
        for ln in [lines[0][len("error: "):]] + lines[1:]:
            assert re.match(rf"{re.escape(str(experiment_copies))}/\S+\.yaml:\d+: |\.\.\. and \d+ more", ln), ln
    assert resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - rss0 < 200_000, "validation grew memory > 200 MB"
    assert not (experiment_copies / "results").exists()


# --------------------------------------------------------------------------- corrupted caches
def _scale_matrices(d: Path) -> None:
    with np.load(d / "controller.npz") as npz:
        arrays = {k: npz[k] for k in npz.files}
    arrays["zoh_C"] = arrays["zoh_C"] * 10.0
    np.savez(d / "controller.npz", **arrays)


def _edit_gamma(d: Path) -> None:
    rec = json.loads((d / "record.json").read_text())
    rec["gamma"] = 1.0
    (d / "record.json").write_text(json.dumps(rec))


def _truncate(d: Path) -> None:
    data = (d / "controller.npz").read_bytes()
    (d / "controller.npz").write_bytes(data[: len(data) // 2])


def _partial_npz(d: Path) -> None:
    # a valid npz that lacks matrices (as left by an interrupted writer of another tool)
    with np.load(d / "controller.npz") as npz:
        arrays = {k: npz[k] for k in npz.files if not k.startswith("tustin")}
    np.savez(d / "controller.npz", **arrays)


CORRUPTIONS = {
    "edited-gamma": (_edit_gamma, "record.json does not match its content hash"),
    "scaled-matrices": (_scale_matrices, "controller.npz does not match its content hash"),
    "truncated-npz": (_truncate, "controller.npz is unreadable"),
    "empty-npz": (lambda d: (d / "controller.npz").write_bytes(b""), "controller.npz is unreadable"),
    "partial-npz": (_partial_npz, r"controller.npz lacks \['tustin_A'"),
    "missing-npz": (lambda d: (d / "controller.npz").unlink(), "controller.npz is missing"),
    "missing-record": (lambda d: (d / "record.json").unlink(), "record.json is missing"),
    "malformed-record": (lambda d: (d / "record.json").write_text('{"gamma": 2.97,'), "record.json is not valid JSON"),
    "record-without-hash": (lambda d: (d / "record.json").write_text(json.dumps({"kind": "LTI", "gamma": 2.97})),
                            "record.json has no content hash"),
}
LTI_ONE = small_lti("one")


@pytest.fixture(scope="module")
def designed(tmp_path_factory):
    """One LTI design in a results folder (copied for each corruption)."""
    root = tmp_path_factory.mktemp("cache")
    (root / "one.yaml").write_text(LTI_ONE)
    res = runner.invoke(app, ["design", str(root / "one.yaml"), "--results", str(root / "results")])
    assert res.exit_code == 0, res.output
    return root


@dataclass
class CacheCopy:
    """A copy of the designed results folder; :meth:`design` reruns ``gantry design`` on it."""

    work: Path

    @property
    def root(self) -> Path:
        return self.work / "results"

    @property
    def cached(self) -> Path:
        (cached,) = (self.root / "cache" / "designs").iterdir()
        return cached

    def design(self):
        """``gantry design`` on the copy; nothing outside the results root may change."""
        outside = {k: v for k, v in snapshot(self.work).items() if not k.startswith("results")}
        res = runner.invoke(app, ["design", str(self.work / "one.yaml"), "--results", str(self.root)])
        assert {k: v for k, v in snapshot(self.work).items() if not k.startswith("results")} == outside
        assert "Traceback" not in res.output
        return res


@pytest.fixture
def cache_copy(designed, tmp_path) -> CacheCopy:
    shutil.copytree(designed, tmp_path / "r")
    return CacheCopy(tmp_path / "r")


@pytest.mark.parametrize("kind", list(CORRUPTIONS))
def test_corrupt_cache_is_detected_and_redesigned(cache_copy, kind):
    corrupt, reason = CORRUPTIONS[kind]
    cached = cache_copy.cached
    good = json.loads((cached / "record.json").read_text())
    corrupt(cached)
    res = cache_copy.design()
    assert res.exit_code == 0, res.output
    assert re.search(rf"cached design LTI is corrupt: {reason}.*; redesigning", flat(res.output)), res.output
    assert "[cached]" not in res.output
    # redesigned: the stored design loads, passes its hashes, and has the uninterrupted gamma (same inputs)
    from gantry.io.controller_store import load_design

    again = load_design(cached)
    assert again.record["gamma"] == pytest.approx(good["gamma"], rel=1e-9)
    copy = load_design(cache_copy.root / "one" / "designs" / "LTI")
    assert copy.record["gamma"] == again.record["gamma"]
    np.testing.assert_array_equal(copy.arrays["zoh_C"], again.arrays["zoh_C"])


def test_folder_not_made_by_gantry_is_never_removed(cache_copy):
    # a design copy would replace results/one/designs/LTI; a folder there that gantry did not make stays
    target = cache_copy.root / "one" / "designs" / "LTI"
    shutil.rmtree(target)
    target.mkdir()
    (target / "thesis_notes.txt").write_text("precious")
    res = cache_copy.design()
    assert res.exit_code == 2
    assert re.search(r"designs/LTI exists and was not made by gantry \(no \.gantry-design marker\)", flat(res.output))
    assert (target / "thesis_notes.txt").read_text() == "precious"


def test_stray_temporaries_are_ignored_and_cleaned(cache_copy):
    # temporaries of a killed run (its pid no longer runs) next to the cache and the results copy
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    cached = cache_copy.cached
    stray_dir = cached.parent / f".{cached.name}.gantry-tmp-{dead.pid}-abc"
    stray_dir.mkdir()
    (stray_dir / "record.json").write_text("{")
    stray_file = cache_copy.root / "one" / "designs" / f".index.json.gantry-tmp-{dead.pid}-xyz"
    stray_file.write_text("[")
    live = cache_copy.root / "one" / f".run.json.gantry-tmp-{os.getpid()}-live"   # a running writer's: kept
    live.write_text("")
    res = cache_copy.design()
    assert res.exit_code == 0, res.output
    assert "[cached]" in res.output          # the stray folder was not read as the design
    assert not stray_dir.exists() and not stray_file.exists()
    assert live.exists()


def test_swapped_cache_entries_are_corrupt_not_each_others_design(tmp_path):
    # issue 25: two intact entries whose folders were swapped (a restore gone wrong) pass their own content
    # hashes; the entry's recorded design id and entry name (under the hash) must match what is asked for
    text = ("name: two\ndesigns:\n" + LTI_DESIGN_TEXT
            + "  - id: LTI-b\n    type: LTI\n    weights: {omega: 400, zeta: 0.9, c_I: 1000, W_d1: 2.0e4, W_d2: 0.1, "
              "W_z2: 1.0e-10, W_z3: 6}\n")
    (tmp_path / "two.yaml").write_text(text)
    args = ["design", str(tmp_path / "two.yaml"), "--results", str(tmp_path / "results")]
    first = runner.invoke(app, args)
    assert first.exit_code == 0, first.output
    from gantry.io.controller_store import load_design

    cache = tmp_path / "results" / "cache" / "designs"
    a, b = sorted(cache.iterdir(), key=lambda p: p.name)          # LTI-..., LTI-b-...
    gammas = {p.name: load_design(p).record["gamma"] for p in (a, b)}
    assert gammas[a.name] != pytest.approx(gammas[b.name], rel=1e-3)
    tmp = a.with_name("swap")
    a.rename(tmp)
    b.rename(a)
    tmp.rename(b)
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    assert "[cached]" not in res.output
    for name in ("LTI", "LTI-b"):
        assert re.search(rf"cached design {name} is corrupt: the entry holds design .*; redesigning", flat(res.output))
    assert {p.name: load_design(p).record["gamma"] for p in (a, b)} == pytest.approx(gammas, rel=1e-9)



def test_leading_zero_integers_are_decimal_as_in_yaml_1_2(tmp_path):
    # issue 25: YAML 1.1 read "omega: 0400" as octal 256; the YAML 1.2 core schema reads 400
    from gantry.io.experiment_loader import load_experiment

    (tmp_path / "exp.yaml").write_text("name: x\ndesigns:\n  - {id: A, type: LTI, weights: {omega: 0400, W_z3: 0777}}\n")
    w = load_experiment(tmp_path / "exp.yaml").designs[0].weights
    assert (w.omega, w.W_z3) == (400, 777)



def test_a_fifo_as_baseline_is_refused_not_waited_on(tmp_path):
    # issue 25: open() of a FIFO blocks until a writer comes; the baseline is checked to be a regular file
    from gantry.errors import ConfigError
    from gantry.runner.regression import read_baseline

    os.mkfifo(tmp_path / "b.json")
    t0 = time.perf_counter()
    with pytest.raises(ConfigError, match=r"b\.json: cannot read it \(it is a FIFO \(named pipe\), not a regular file\)"):
        read_baseline(tmp_path / "b.json")
    assert time.perf_counter() - t0 < 5.0



def test_a_huge_integer_in_a_baseline_is_refused_with_its_key(tmp_path):
    # issue 25: a 400-digit integer raised OverflowError (exit 70)
    from gantry.errors import ConfigError
    from gantry.runner.regression import read_baseline

    (tmp_path / "b.json").write_text('{"designs": {"LTI": {"gamma": 1' + "0" * 400 + '}}, "scenarios": {}}')
    with pytest.raises(ConfigError, match=r"designs\.LTI\.gamma = 10+; allowed keys \['gamma'\] with a finite number"):
        read_baseline(tmp_path / "b.json")


def test_a_users_file_where_a_run_writes_is_not_replaced(tmp_path):
    # issue 25: a file the user put where a run's log or summary goes was replaced without a word
    (tmp_path / "sc.yaml").write_text(small_lti("sc", (10,), horizon=0.3))
    args = ["run", str(tmp_path / "sc.yaml"), "--results", str(tmp_path / "results")]
    target = tmp_path / "results" / "sc" / "scenarios" / "LTI-10mm-smooth-moving.json"
    target.parent.mkdir(parents=True)
    target.write_text("my notes, not a gantry summary")
    res = runner.invoke(app, args)
    assert res.exit_code == 2, res.output
    assert re.search(r"LTI-10mm-smooth-moving\.json exists and was not written by gantry .*does not replace it",
                     flat(res.output)), res.output
    assert target.read_text() == "my notes, not a gantry summary"
    target.unlink()
    again = runner.invoke(app, args)            # without it, the run goes through; a rerun replaces its own files
    assert again.exit_code == 0, again.output
    assert runner.invoke(app, args).exit_code == 0


# --------------------------------------------------------------------------- the machine, not the input (issue 25)
GANTRY = [sys.executable, "-c", "from cli.main import main; main()"]


def test_a_read_only_experiment_folder_is_refused_before_any_work(tmp_path, monkeypatch):
    # root passes every permission test, so as root the read-only folder is what os.access reports
    (tmp_path / "sc.yaml").write_text(small_lti("sc", (10,), horizon=0.3))
    folder = tmp_path / "results" / "sc"
    folder.mkdir(parents=True)
    if os.geteuid() == 0:
        real = os.access
        monkeypatch.setattr(os, "access", lambda p, m, **kw: False if Path(p) == folder else real(p, m, **kw))
    else:
        folder.chmod(0o555)
    before = snapshot(tmp_path)
    res = runner.invoke(app, ["run", str(tmp_path / "sc.yaml"), "--results", str(tmp_path / "results")])
    folder.chmod(0o755)
    assert res.exit_code == 2, res.output
    assert re.search(rf"the results folder {re.escape(str(folder))} is not writable; gantry writes there",
                     flat(res.output)), res.output
    assert snapshot(tmp_path) == before


def _limit_file_size(limit: int) -> Callable[[], None]:
    def apply() -> None:   # in the child: writes past `limit` bytes fail with EFBIG instead of killing it
        import signal

        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return apply


def test_a_full_disk_is_exit_2_with_the_file_and_nothing_half_written(tmp_path):
    # a file-size limit makes every write past 20 kB fail as a full disk would (EFBIG, like ENOSPC): the
    # design's record.json (26 kB) cannot be written; before, a traceback from the worker (exit 70)
    (tmp_path / "sc.yaml").write_text(small_lti("sc", (10,), horizon=0.3))
    res = subprocess.run(GANTRY + ["run", "sc.yaml", "--results", "results"], cwd=tmp_path, capture_output=True,
                         text=True, preexec_fn=_limit_file_size(20_000), timeout=300)
    err = flat(res.stderr)
    assert res.returncode == 2, res.stderr
    assert re.search(r"error: File too large \(results/cache/designs/LTI-[0-9a-f]{16}\); nothing half-written is "
                     r"left\.", err), err
    assert "Traceback" not in res.stderr
    left = [p for p in (tmp_path / "results").rglob("*") if p.is_file()]
    assert left == [], left     # no temporary, no partial record, no design folder without its files


def test_a_full_stdout_does_not_abort_a_run_whose_results_are_written(tmp_path):
    # `gantry run > /dev/full`: every terminal write fails with ENOSPC; before, the simulate stage was aborted
    (tmp_path / "sc.yaml").write_text(small_lti("sc", (10,), horizon=0.3))
    with open("/dev/full", "w") as full:
        res = subprocess.run(GANTRY + ["run", "sc.yaml", "--results", "results"], cwd=tmp_path, stdout=full,
                             stderr=subprocess.PIPE, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert "Traceback" not in res.stderr
    assert re.search(r"the terminal output was lost \(No space left on device\); the results are written",
                     flat(res.stderr)), res.stderr
    index = json.loads((tmp_path / "results" / "sc" / "scenarios" / "index.json").read_text())
    assert [r["id"] for r in index] == ["LTI-10mm-smooth-moving"]     # the simulate stage finished
    assert (tmp_path / "results" / "sc" / "report.md").read_text().startswith("# gantry report: sc")


def test_the_terminal_shows_what_its_encoding_cannot_as_question_marks(monkeypatch):
    # PYTHONIOENCODING=ascii: gamma, dashes and +- in a table raised UnicodeEncodeError after the results
    import io

    from cli import main as cli_main
    from cli.terminal import TerminalStream

    raw = io.BytesIO()
    monkeypatch.setattr(sys, "stdout", io.TextIOWrapper(raw, encoding="ascii", errors="strict"))
    out = TerminalStream("stdout")
    assert out.write("γ = 2.97 — ±10 µm\n") == len("γ = 2.97 — ±10 µm\n")
    out.flush()
    assert out.lost is None and raw.getvalue() == b"? = 2.97 ? ?10 ?m\n"
    assert isinstance(cli_main.console.file, TerminalStream) and isinstance(cli_main.err_console.file, TerminalStream)


def test_a_link_put_into_the_tree_during_a_run_is_not_written_through(tmp_path, monkeypatch):
    # check_tree looks before the run; a link made after it (here: when the scenarios are built) is refused
    # when a file would be written through it (issue 25: containment at the moment of writing)
    import gantry.runner.scenarios as scenarios

    (tmp_path / "sc.yaml").write_text(small_lti("sc", (10,), horizon=0.3))
    outside = tmp_path / "outside"
    outside.mkdir()
    (outside / "index.json").write_text("the user's own file")
    real = scenarios.build_jobs

    def swap_in_a_link(exp, opts):
        jobs = real(exp, opts)
        target = tmp_path / "results" / "sc" / "scenarios"
        shutil.rmtree(target, ignore_errors=True)
        target.symlink_to(outside)
        return jobs

    monkeypatch.setattr(scenarios, "build_jobs", swap_in_a_link)
    res = runner.invoke(app, ["run", str(tmp_path / "sc.yaml"), "--results", str(tmp_path / "results")])
    assert res.exit_code == 2, res.output
    assert re.search(r"result path .*/results/sc/scenarios/LTI-10mm-smooth-moving\.(json|traces\.npz) resolves to "
                     r".*/outside/.*, outside the results root", flat(res.output)), res.output
    assert sorted(p.name for p in outside.iterdir()) == ["index.json"]
    assert (outside / "index.json").read_text() == "the user's own file"


def test_workers_check_the_same_results_root(tmp_path):
    # the confinement travels to spawned workers (environment), so a design saved in a worker is checked too
    from gantry.errors import ConfigError
    from gantry.executor import map_in_processes
    from gantry.io.results import remove_result, writes_confined_to

    (tmp_path / "outside").mkdir()
    (tmp_path / "outside" / "keep.json").write_text("{}")
    (tmp_path / "root").mkdir()
    (tmp_path / "root" / "link").symlink_to(tmp_path / "outside")
    with writes_confined_to(tmp_path / "root"):
        with pytest.raises(ConfigError, match=r"resolves to .*/outside/keep\.json, outside the results root"):
            map_in_processes(remove_result, [tmp_path / "root" / "link" / "keep.json"], processes=1)
    assert (tmp_path / "outside" / "keep.json").exists()
    remove_result(tmp_path / "root" / "link" / "keep.json")   # outside a stage: a user's script is not confined
    assert not (tmp_path / "outside" / "keep.json").exists()


# --------------------------------------------------------------------------- experiments generated from the schema
def _schema() -> tuple[dict, dict]:
    from gantry.io.experiment import Experiment

    s = Experiment.model_json_schema()
    return s, s.get("$defs", {})


_IDS = st.sampled_from(["LTI", "GS2", "A", "B", "moving", "0.4", "smooth", "bang-bang", "x"])
_WRONG_TYPE = st.one_of(st.none(), st.booleans(), st.text(max_size=8), st.lists(st.integers(-3, 3), max_size=2),
                        st.dictionaries(st.sampled_from(["a", "id", "type"]), st.integers(0, 3), max_size=2),
                        st.sampled_from([float("nan"), float("inf"), -0.0, 10**400, 1e-320, 5e-324]))


def _number(node: dict, integer: bool) -> st.SearchStrategy:
    """A number inside the field's bounds, or just outside one of them (a range fault)."""
    lo = node.get("minimum", node.get("exclusiveMinimum"))
    hi = node.get("maximum", node.get("exclusiveMaximum"))
    edges = [v for b in (lo, hi) if b is not None for v in (b, b - 1e-12 * max(1, abs(b)), b + 1e-12 * max(1, abs(b)))]
    if integer:
        inside_ = st.integers(min_value=None if lo is None else int(lo), max_value=None if hi is None else int(hi))
        edges = [int(v) + d for v in edges for d in (-1, 0, 1)]
    else:
        inside_ = st.floats(min_value=lo, max_value=hi, allow_nan=False, allow_infinity=False,
                            exclude_min="exclusiveMinimum" in node, exclude_max="exclusiveMaximum" in node)
    return st.one_of(inside_, st.sampled_from(edges)) if edges else inside_


def from_schema(node: dict, defs: dict, depth: int = 0) -> st.SearchStrategy:
    """Instances of a JSON-schema ``node`` of the experiment (pydantic's), with a type fault now and then."""
    if "$ref" in node:
        return st.deferred(lambda: from_schema(defs[node["$ref"].rsplit("/", 1)[-1]], defs, depth))
    if depth > 6:
        return st.none()
    for key in ("anyOf", "oneOf"):
        if key in node:
            return st.one_of([from_schema(n, defs, depth) for n in node[key]])
    if "allOf" in node:
        return from_schema(node["allOf"][0], defs, depth)
    if "const" in node:
        good = st.just(node["const"])
    elif "enum" in node:
        good = st.sampled_from(node["enum"])
    else:
        kind = node.get("type")
        if kind == "object":
            props = node.get("properties", {})
            required = set(node.get("required", []))
            good = st.fixed_dictionaries({k: from_schema(v, defs, depth + 1) for k, v in props.items() if k in required},
                                         optional={k: from_schema(v, defs, depth + 1) for k, v in props.items()
                                                   if k not in required})
            extra = node.get("additionalProperties")
            if isinstance(extra, dict) and not props:
                good = st.dictionaries(_IDS, from_schema(extra, defs, depth + 1), max_size=3)
        elif kind == "array":
            if "prefixItems" in node:
                good = st.tuples(*(from_schema(n, defs, depth + 1) for n in node["prefixItems"])).map(list)
            else:
                good = st.lists(from_schema(node.get("items", {}), defs, depth + 1),
                                min_size=node.get("minItems", 0), max_size=min(node.get("maxItems", 3), 3))
        elif kind in ("number", "integer"):
            good = _number(node, kind == "integer")
        elif kind == "string":
            good = st.one_of(_IDS, st.text(max_size=12))
        elif kind == "boolean":
            good = st.booleans()
        elif kind == "null":
            good = st.none()
        else:
            good = _WRONG_TYPE
    if depth == 0:                                      # the document itself is a mapping
        return good
    return st.one_of(*[good] * 9, _WRONG_TYPE)          # about one field in ten has the wrong type


def _encode(text: str, fault: str, at: int) -> bytes:
    """The experiment's YAML text as bytes, with one encoding fault."""
    raw = text.encode("utf-8")
    at = at % (len(raw) + 1)
    return {"none": raw, "bom": b"\xef\xbb\xbf" + raw, "utf16": text.encode("utf-16"),
            "latin1": text.encode("latin-1", "replace"), "invalid-byte": raw[:at] + b"\xff\xfe" + raw[at:],
            "nul": raw[:at] + b"\x00" + raw[at:], "crlf": raw.replace(b"\n", b"\r\n"), "truncated": raw[:at],
            "lone-surrogate": raw[:at] + b"\xed\xa0\x80" + raw[at:], "tab-indent": raw.replace(b"\n  ", b"\n\t")}[fault]


_SCHEMA, _DEFS = _schema()
EXPERIMENTS_FROM_SCHEMA = st.tuples(from_schema(_SCHEMA, _DEFS), st.booleans()).map(
    lambda t: {**t[0], "name": "gen"} if t[1] else t[0])     # half with a valid name, to reach the deeper checks


@pytest.fixture(scope="module")
def watched(tmp_path_factory):
    base = tmp_path_factory.mktemp("schema-fuzz")
    (base / "work").mkdir()
    (base / "outside").mkdir()
    (base / "outside" / "index.json").write_text("the user's own file")
    return base


@settings(max_examples=250, deadline=5000, derandomize=True, database=None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow, HealthCheck.data_too_large])
@given(doc=EXPERIMENTS_FROM_SCHEMA,
       fault=st.sampled_from(["none", "none", "bom", "utf16", "latin1", "invalid-byte", "nul", "crlf", "truncated",
                              "lone-surrogate", "tab-indent"]),
       at=st.integers(min_value=0), unicode=st.booleans())
def test_experiments_generated_from_the_schema_exit_0_or_2_and_write_nothing_outside(watched, doc, fault, at,
                                                                                     unicode):
    # issue 25: experiment files built from the schema (pydantic's JSON schema of Experiment) with type faults
    # (one field in ten), range faults (values at and just past each bound) and encoding faults: `gantry
    # validate` exits 0 or 2, never with a traceback, and changes nothing outside the results root
    work, outside = watched / "work", watched / "outside"
    text = yaml.safe_dump(doc, sort_keys=False, allow_unicode=unicode)
    target = work / "exp.yaml"
    target.write_bytes(_encode(text, fault, at))
    before = snapshot(outside)
    res = runner.invoke(app, ["validate", str(target), "--results", str(work / "results")])
    event(f"exit {res.exit_code}, fault {fault}")
    assert res.exit_code in (0, 2), res.output
    assert "Traceback" not in res.output
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    if res.exit_code == 2:
        assert res.output.lstrip().startswith("error: ") and str(target) in flat(res.output), res.output
    assert snapshot(outside) == before
    assert not (work / "results").exists()     # validate writes nothing


@pytest.fixture(scope="module")
def one_run(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("users-files")
    (tmp / "sc.yaml").write_text(small_lti("sc", (10,), horizon=0.3))
    assert runner.invoke(app, ["run", str(tmp / "sc.yaml"), "--results", str(tmp / "results")]).exit_code == 0
    return tmp


@pytest.mark.parametrize("name, stage", [("report.md", "report"), ("tables.json", "report"), ("run.json", "report"),
                                         ("designs/index.json", "design")])
def test_a_users_file_where_a_report_or_index_goes_is_not_replaced(one_run, name, stage):
    # issue 25: the marker rule of design folders, extended to every file a stage writes (OWN_SIGNATURES)
    target = one_run / "results" / "sc" / name
    assert target.is_file()
    kept = target.read_bytes()
    target.write_text("my notes about this run\n")
    res = runner.invoke(app, [stage, str(one_run / "sc.yaml"), "--results", str(one_run / "results")])
    assert res.exit_code == 2, res.output
    assert re.search(rf"{re.escape(name)} exists and was not written by gantry \(it does not begin like the "
                     rf"{target.suffix[1:]} files gantry writes\); gantry does not replace it", flat(res.output))
    assert target.read_text() == "my notes about this run\n"
    assert not [p for p in target.parent.iterdir() if ".gantry-tmp-" in p.name]
    target.write_bytes(kept)
