"""One vocabulary (issue 13): each concept is defined in exactly one module of gantry and imported from there.

Reference: the source tree itself (every top-level class and function definition of gantry/, by AST),
against the table below. A second definition of a concept anywhere in gantry/ fails, and so does a
concept that moved without the table (and docs/architecture.md) following it.
"""

from __future__ import annotations

import ast
import importlib
from collections import defaultdict
from pathlib import Path

import pytest

GANTRY = Path(__file__).resolve().parent.parent / "gantry"

#: concept -> the one module that defines it
CONCEPTS = {
    # systems and blocks
    "GeneralizedPlant": "gantry.systems.plant",
    "SchedulingParameter": "gantry.systems.grid",
    "SchedulingGrid": "gantry.systems.grid",
    "Gridded": "gantry.systems.grid",
    "build_generalized_plant": "gantry.systems.connect",
    "closed_loop": "gantry.systems.lft",
    "closed_loop_matrices": "gantry.systems.lft",
    "lft": "gantry.systems.lft",
    "freqresp": "gantry.systems.freqresp",
    "balance_states": "gantry.systems.balance",
    "grid_weights": "gantry.systems.grid",          # (4.24)-(4.26)
    "blend": "gantry.systems.grid",                 # (4.28)
    "beam_block": "gantry.blocks.beam",
    "actuator_block": "gantry.blocks.actuator",
    "loop_model": "gantry.blocks.loop",
    "evaluation_loop": "gantry.blocks.loop",
    "LoopParameters": "gantry.blocks.loop",
    # model and simulation
    "HeadMass": "gantry.model.head",                # the point mass (2.25)
    "HeadAxis": "gantry.simulation.scenario",       # the simulated x-axis: friction and gantry's servo
    "KernelSetup": "gantry.simulation.kernel_setup",
    # synthesis, checks, norms
    "SynthesisOptions": "gantry.synthesis.options",
    "PlantScaling": "gantry.synthesis.scaling",
    "HinfResult": "gantry.synthesis.verify",
    "VerificationReport": "gantry.synthesis.verify",
    "LPVSynthesisResult": "gantry.synthesis.lpv.result",
    "Check": "gantry.synthesis.checks",
    "LMISolution": "gantry.synthesis.lmi_problem",
    "sym": "gantry.synthesis.lpv.lmis",             # (M + M^T) / 2, shared by the LTI and LPV LMIs
    "hinf_norm": "gantry.analysis.norms",
    # designs and results
    "LTIDesign": "gantry.designs.lti",
    "GSDesign": "gantry.designs.gs.design",
    "StoredDesign": "gantry.io.controller_store",
    "SimulationResult": "gantry.simulation.result",
    "SettlingResult": "gantry.analysis.settling",
    "ScenarioMetrics": "gantry.simulation.result",
    "ControllerRobustness": "gantry.robustness.gantry_uncertainty.report",
    "MuSweep": "gantry.robustness.mu",
    # application
    "load_experiment": "gantry.io.experiment_loader",
    "RunOptions": "gantry.runner.options",
    "ProgressReporter": "gantry.runner.progress",
    "StageSummary": "gantry.runner.summary",
    "TableSpec": "gantry.reports.writer",
    "FigureJob": "gantry.reports.figure_job",
}


def _definitions(root: Path = GANTRY) -> dict[str, list[str]]:
    out: dict[str, list[str]] = defaultdict(list)
    for p in sorted(root.rglob("*.py")):
        mod = ".".join((root.name,) + p.relative_to(root).with_suffix("").parts)
        for node in ast.parse(p.read_text(encoding="utf-8")).body:
            if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
                out[node.name].append(mod.removesuffix(".__init__"))
    return out


DEFS = _definitions()


@pytest.mark.parametrize("name, module", sorted(CONCEPTS.items()))
def test_each_concept_is_defined_once_and_imported_from_there(name, module):
    assert DEFS.get(name) == [module], f"{name}: defined in {DEFS.get(name)}, expected only in {module}"
    assert getattr(importlib.import_module(module), name).__module__ == module


#: Public names defined in two modules on purpose: name -> the modules and why.
TWINS = {
    # the fused numba kernel and the kernel it is checked against (tests/test_simulation.py)
    "run_y_axis": ["gantry.simulation._kernel", "gantry.simulation._kernel_reference"],
    # the runner's stages call the library function of the same name; gantry.simulate(scenario) is the API's
    "simulate": ["gantry.api", "gantry.runner", "gantry.simulation.simulator"],
    # the library API designs one spec (gantry.design(spec)); the runner's stage designs an experiment file
    "design": ["gantry.api", "gantry.runner"],
    # different comparisons: the sampling study's table vs the CI regression
    "compare": ["gantry.reports.sampling", "gantry.runner.regression"],
}


def test_no_other_public_name_is_defined_twice():
    twice = {name: mods for name, mods in DEFS.items() if len(mods) > 1 and not name.startswith("_")}
    assert twice == TWINS


def test_the_scan_sees_a_second_definition(tmp_path):
    pkg = tmp_path / "pkg"
    (pkg / "sub").mkdir(parents=True)
    (pkg / "__init__.py").write_text("class Plant:\n    pass\n")
    (pkg / "sub" / "copy.py").write_text("def helper():\n    class Plant: ...\nclass Plant:\n    pass\n")
    defs = _definitions(pkg)
    assert defs["Plant"] == ["pkg", "pkg.sub.copy"] and defs["helper"] == ["pkg.sub.copy"]
