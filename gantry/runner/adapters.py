"""Adapters from experiment design specs to the design library.

``run_design_spec(spec, params)`` runs one design (LTI: :func:`gantry.designs.lti.design_lti`, or
:func:`gantry.designs.lti_discrete.design_lti_discrete` with ``synthesis.domain: discrete``;
GS1-GS3: :func:`gantry.designs.gs.design_gs`), which verifies it or raises,
and returns ``(record, arrays)`` in the stored-controller format of
:mod:`gantry.io.controller_store`.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from gantry.io.experiment_designs import DesignSpec


def _weights(spec: DesignSpec) -> dict[str, Any]:
    return {k: v for k, v in spec.weights.model_dump().items() if v is not None}


def _ss_arrays(prefix: str, A, B, C, D) -> dict[str, np.ndarray]:
    return {f"{prefix}_A": np.asarray(A, float), f"{prefix}_B": np.asarray(B, float),
            f"{prefix}_C": np.asarray(C, float), f"{prefix}_D": np.asarray(D, float)}


def _lti(spec: DesignSpec, params) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    from gantry.designs.figure_4_1 import READINGS
    from gantry.designs.lti import DEFAULT_LMI_OPTIONS, THESIS_GAMMA_OPTIONS, design_lti

    # the literal reading's documented default bound (1e2) vs the bound with which the
    # gamma-reproducing reading gives ~1.66 (1e8), both in design coordinates (docs/lti_design.md)
    opts = DEFAULT_LMI_OPTIONS if spec.reading == "literal" else THESIS_GAMMA_OPTIONS
    changes = {}
    if spec.synthesis.variable_bound is not None:
        changes["variable_bound"] = spec.synthesis.variable_bound
    if spec.synthesis.backoff is not None:
        changes["backoff"] = spec.synthesis.backoff
    region = spec.synthesis.region_or_default(None)
    if region is not None:
        # the LMIs of the LTI design are solved in design coordinates (time in 1/omega0): the region follows
        from gantry.designs.lti import DesignCoordinates

        changes["pole_region"] = region.scaled(DesignCoordinates().omega0)
    if changes:
        opts = dataclasses.replace(opts, **changes)
    w = _weights(spec)
    w.pop("W_z1_mix", None)
    d = design_lti(params, x_H=spec.x_H, options=opts, T=spec.discretization.T, reading=READINGS[spec.reading], **w)
    K = d.final_controller
    arrays = _ss_arrays("cont", K.A, K.B, K.C, K.D)
    arrays.update(_ss_arrays("zoh", d.zoh.A, d.zoh.B, d.zoh.C, d.zoh.D))
    arrays.update(_ss_arrays("tustin", d.tustin.A, d.tustin.B, d.tustin.C, d.tustin.D))
    rec = d.record()
    syn, ver = rec.get("synthesis", {}), rec.get("verification_si", {})
    # the issue-3 record fields at the top level (the SI-unit verification is the authoritative one)
    rec.update({"closed_loop_poles": ver.get("closed_loop_poles", syn.get("closed_loop_poles")),
                "residuals": syn.get("residuals"),
                "reconstruction_cond": ver.get("reconstruction_cond", syn.get("reconstruction_cond")),
                "versions": rec.get("provenance", {}).get("versions")})
    rec.update({"id": spec.id, "kind": "LTI", "type": spec.type, "inputs": list(K.input_labels),
                "outputs": list(K.output_labels), "T": spec.discretization.T,
                "variable_bound": opts.variable_bound, "reading_name": spec.reading,
                "solver_status": rec.get("synthesis", {}).get("solver_status")})
    return rec, arrays


def _lti_discrete(spec: DesignSpec, params) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """An LTI design synthesized in discrete time at ``spec.discretization.T`` (kind "LTI-discrete")."""
    from gantry.designs.figure_4_1 import READINGS
    from gantry.designs.lti_discrete import DISCRETE_LMI_OPTIONS, design_lti_discrete

    opts = DISCRETE_LMI_OPTIONS
    changes = {k: v for k, v in (("variable_bound", spec.synthesis.variable_bound),
                                 ("backoff", spec.synthesis.backoff)) if v is not None}
    if changes:
        opts = dataclasses.replace(opts, **changes)
    w = _weights(spec)
    w.pop("W_z1_mix", None)
    d = design_lti_discrete(params, T=spec.discretization.T, x_H=spec.x_H, reading=READINGS[spec.reading],
                            options=opts, **w)
    K = d.final_controller
    arrays = _ss_arrays("disc", K.A, K.B, K.C, K.D)
    rec = d.record()
    rec.update({"id": spec.id, "kind": "LTI-discrete", "type": spec.type, "inputs": list(K.input_names),
                "outputs": list(K.output_names), "T": spec.discretization.T, "variable_bound": opts.variable_bound,
                "reading_name": spec.reading, "solver_status": d.result.solver_status,
                "residuals": rec["synthesis"].get("residuals"),
                "reconstruction_cond": float(d.result.reconstruction_cond),
                "versions": rec.get("provenance", {}).get("versions")})
    return rec, arrays


def _gs(spec: DesignSpec, params) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    from gantry.runner.gs_adapter import run_gs

    return run_gs(spec, params)


def run_design_spec(spec: DesignSpec, params) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Run one design; it is verified by the design library or an error is raised."""
    if spec.type == "LTI":
        return _lti_discrete(spec, params) if spec.synthesis.domain == "discrete" else _lti(spec, params)
    return _gs(spec, params)
