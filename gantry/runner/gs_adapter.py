"""Adapter from a GS design spec to :func:`gantry.designs.gs.design_gs` and the stored format."""

from __future__ import annotations

from typing import Any

import numpy as np

from gantry.executor import report_event
from gantry.io.experiment_designs import GS_READINGS, DesignSpec


def run_gs(spec: DesignSpec, params) -> tuple[dict[str, Any], dict[str, np.ndarray]]:
    """Run a GS1-GS3 design (verified on the dense grid or it raises); return (record, arrays)."""
    from gantry.controllers.interpolation import build_interpolated_controller
    from gantry.designs.gs import DEFAULT_POLE_REGION, DESIGN_GRID, RATE_BOUNDS, default_gs_options, design_gs

    from gantry.errors import ConfigError

    w = {k: v for k, v in spec.weights.model_dump().items() if v is not None}
    q_flex = GS_READINGS.get(spec.reading)
    if q_flex is None:  # pragma: no cover - checked when the experiment loads
        raise ConfigError(f"design {spec.id}: reading {spec.reading!r} is not available for GS designs; "
                          f"allowed: {sorted(GS_READINGS)}.")
    w["q_flex"] = q_flex
    if spec.type == "GS3" and spec.d2 is not None:
        w["shared_d2"] = spec.d2 == "shared"
    if spec.design_modes != 1:
        w["design_modes"] = spec.design_modes
    if "W_z1_mix" in w:
        w["W_z1_mix"] = tuple(w["W_z1_mix"])
    syn = spec.synthesis
    changes: dict = {"pole_region": syn.region_or_default(DEFAULT_POLE_REGION)}
    for key in ("variable_bound", "feasibility_radius", "backoff", "gamma_search", "basis", "dhat_free",
                "bisection_rtol", "special_cases", "region_steps", "rebalance_iter"):
        if getattr(syn, key) is not None:
            changes[key] = getattr(syn, key)
    if spec.parameter_dependence == "X_const":
        changes["x_constant"] = True
    elif spec.parameter_dependence == "Y_const":
        changes["y_constant"] = True
    opts = default_gs_options(design_modes=spec.design_modes, **changes)
    grid = tuple(spec.design_grid) if spec.design_grid else DESIGN_GRID
    rates = tuple(spec.rate_bounds) if spec.rate_bounds else RATE_BOUNDS
    T = spec.discretization.T
    d = design_gs(spec.type, params, options=opts, q=spec.controller_grid.q, T=T, method="zoh",
                  controller_range=(spec.controller_grid.start, spec.controller_grid.stop),
                  verify_step=spec.verify_step, progress=lambda text: report_event(f"{spec.id}: {text}"),
                  design_grid=grid, rate_bounds=rates, **w)
    zoh = d.controller
    theta = np.asarray(zoh.theta_grid, float)
    fn = d.continuous_controller
    common = dict(theta_grid=theta, rate_bounds=tuple(rates), T=T, input_names=tuple(zoh.input_names),
                  output_names=tuple(zoh.output_names))
    tus = build_interpolated_controller(fn, method="tustin", **common)
    cont = build_interpolated_controller(fn, method="continuous", **common)
    arrays: dict[str, np.ndarray] = {"theta_grid": theta, "rate_pair": np.asarray(rates, float)}
    for prefix, c in (("zoh", zoh), ("tustin", tus), ("cont", cont)):
        for m in "ABCD":
            arrays[f"{prefix}_{m}"] = np.ascontiguousarray(getattr(c, m), dtype=float)
    rec = d.record()
    rec.update({"id": spec.id, "kind": "GS", "type": spec.type, "inputs": list(zoh.input_names),
                "outputs": list(zoh.output_names), "T": T, "gamma": float(d.gamma),
                "variable_bound": getattr(opts, "variable_bound", None)})
    # search and independent checks, flattened for the summary and the gamma table
    rec["frozen_norm_max"] = (rec.get("frozen_norm") or {}).get("max_norm")
    rho = [c["worst_spectral_radius"] for c in rec.get("sampled_checks", [])]
    rec["sampled_max_spectral_radius"] = max(rho) if rho else None
    rec["dense_max_eig"] = (rec.get("dense_verification") or {}).get("max_lmi_eig")
    rec["gamma_bracket_low"] = (rec.get("gamma_bracket") or [None])[0]
    rec["frozen_lower_bound_value"] = (rec.get("frozen_lower_bound") or {}).get("lower_bound")
    region = rec.get("pole_region") or {}
    rec["max_pole_modulus"] = region.get("max_pole_modulus")
    return rec, arrays
