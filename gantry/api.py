"""The public API of gantry: what ``import gantry`` offers a user's script.

``gantry.load_experiment(path)``
    Load and validate an experiment file (:class:`~gantry.io.experiment.Experiment`).
``gantry.design(spec, params)``
    Synthesize and verify one design of an experiment; returns the controller
    (:class:`~gantry.io.controller_store.StoredDesign`, the type :func:`load_design` returns).
``gantry.simulate(scenario)``
    One closed-loop simulation (:class:`~gantry.simulation.scenario.Scenario`; its controller may
    be a design); returns a :class:`~gantry.simulation.result.SimulationResult`.
``gantry.load_design(path)``
    Load a stored design folder (``results/<experiment>/designs/<id>``), checking its content hash.
``gantry.export_design(design, path, format)``
    Write a design as ``.mat`` (MATLAB / LPVTools), ``.json`` or ``.npz`` (:mod:`gantry.io.export`).

Every controller offers ``.to_statespace()`` (a named ``control.StateSpace``, discrete with
``dt = T`` or continuous), ``.at(x_H, x_H_dot)`` (the GS controller interpolated by (4.28)) and,
for GS designs, ``.grid()`` (the controller grid K_{i,j} (4.23)).

``import gantry`` stays cheap: these names are imported when first used (``gantry.__getattr__``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from gantry.io.controller_store import StoredDesign, load_design
from gantry.io.experiment_loader import load_experiment
from gantry.io.export import export_design

if TYPE_CHECKING:
    from gantry.io.experiment_designs import DesignSpec
    from gantry.params import GantryParameters
    from gantry.simulation.scenario import Scenario
    from gantry.simulation.result import SimulationResult

__all__ = ["load_experiment", "design", "simulate", "load_design", "export_design", "StoredDesign"]


def design(spec: "DesignSpec", params: "GantryParameters | None" = None) -> StoredDesign:
    """Synthesize, verify and return one design (nothing is written; store it with ``save_design``).

    Parameters
    ----------
    spec : DesignSpec
        One entry of an experiment's ``designs`` (``exp.designs[0]``), e.g. the LTI design of
        Section 4.1.2 or GS1-GS3 of Section 4.2.
    params : GantryParameters, optional
        The model (``exp.model.parameters()``); default: Table 2.1.

    Returns
    -------
    StoredDesign
        The verified controller and its record (gamma, checks, solver status), ``path`` None.

    Raises
    ------
    InfeasibleError, SolverError, VerificationError
        The synthesis failed or a check of the controller failed (it is then not returned).
    """
    from gantry.params import PROTOTYPE
    from gantry.runner.adapters import run_design_spec

    record, arrays = run_design_spec(spec, PROTOTYPE if params is None else params)
    return StoredDesign(None, record, arrays)


def scenario(name: str, beam_profile: Any, horizon: float, controller: Any, *, head_profile: Any = None,
             head_fixed: float | None = None, simulation: Any = None, n_modes: int = 5) -> "Scenario":
    """A run as ``gantry simulate`` builds it: the experiments' simulation settings, not the bare
    :class:`Scenario` defaults (half the friction at each end, n_sub = 4, quantized encoders, the
    compensated drive; ``simulation``: an experiment's ``simulation`` section to use instead).
    With :func:`simulate` it gives the CLI's number for the same run (tests/test_api.py checks it).
    """
    from gantry.runner.scenarios import runner_scenario

    return runner_scenario(name, beam_profile, horizon, controller, head_profile=head_profile, head_fixed=head_fixed,
                           simulation=simulation, n_modes=n_modes)


def simulate(scenario: "Scenario", *, params: "GantryParameters | None" = None,
             friction_model: str = "stiction") -> "SimulationResult":
    """Run one closed-loop simulation, as ``gantry simulate`` does.

    Parameters
    ----------
    scenario : Scenario
        The run; its ``controller`` may be a design (:func:`design`, :func:`load_design`), whose
        stored discrete matrices are used.
    params : GantryParameters, optional, keyword-only
        The model; default Table 2.1.
    friction_model : {"stiction", "thesis"}, keyword-only
        As the experiment field ``simulation.friction_model``: "stiction" (default of the
        experiments) or the thesis's saturated sign function (2.16).
    """
    from gantry._validate import require_one_of
    from gantry.params import PROTOTYPE
    from gantry.runner.scenarios import simulation_parameters
    from gantry.simulation.simulator import simulate as _simulate

    require_one_of("friction_model", friction_model, ("stiction", "thesis"))
    return _simulate(scenario, params=simulation_parameters(PROTOTYPE if params is None else params, friction_model))
