"""``gantry design``: run, verify, cache and store the experiment's designs.

Designs are cached under ``results/cache/designs/<id>-<hash>/`` by a hash of
everything they depend on: the design spec, the resolved model parameters and
the gantry version. ``--force`` redoes them. Each experiment's result
directory gets a copy under ``designs/<id>/`` and an index
``designs/index.json``.
"""

from __future__ import annotations

import dataclasses
import shutil
import time
from pathlib import Path
from typing import Any

import gantry
from gantry.io.controller_store import load_design, save_design
from gantry.io.experiment import DesignSpec, Experiment
from gantry.io.results import write_json
from gantry.reference import thesis_tables
from gantry.runner.options import RunOptions
from gantry.runner.progress import map_items


def design_key(spec: DesignSpec, params) -> str:
    """Cache key: hash of the design spec, the model parameters, the gantry version and its source code."""
    import hashlib
    import json

    from gantry.provenance import source_fingerprint

    blob = json.dumps({"spec": spec.model_dump(mode="json"), "params": dataclasses.asdict(params),
                       "version": gantry.__version__, "source": source_fingerprint()},
                      sort_keys=True, default=str).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


def _work(item: tuple[DesignSpec, Any, str]) -> str:
    """Run one design and store it in the cache directory (runs in a worker process)."""
    from gantry.runner.adapters import run_design_spec

    spec, params, cache_dir = item
    t0 = time.perf_counter()
    record, arrays = run_design_spec(spec, params)
    record["wall_time_s"] = round(time.perf_counter() - t0, 3)
    save_design(cache_dir, record, arrays)
    return cache_dir


def summary_row(spec: DesignSpec, record: dict[str, Any], cached: bool) -> dict[str, Any]:
    ref = thesis_tables()["designs"].get(spec.type, {})
    return {"id": spec.id, "type": spec.type, "gamma": record.get("gamma"), "gamma_thesis": ref.get("gamma"),
            "verified_norm": record.get("verified_norm"), "dense_max_eig": record.get("dense_max_eig"),
            "closed_loop_stable": record.get("closed_loop_stable"), "solver_status": record.get("solver_status"),
            "variable_bound": record.get("variable_bound"), "cached": cached,
            "wall_time_s": record.get("wall_time_s"), "frozen_norm_max": record.get("frozen_norm_max"),
            "sampled_max_spectral_radius": record.get("sampled_max_spectral_radius")}


def design_dirs(exp: Experiment, opts: RunOptions, params=None) -> dict[str, Path]:
    """Cache directory of every design of ``exp`` (whether or not it exists yet)."""
    params = params if params is not None else exp.model.parameters()
    root = opts.cache_dir / "designs"
    return {d.id: root / f"{d.id}-{design_key(d, params)}" for d in exp.designs}


#: Relative cost of a design by type (wall time in s on the 2-core reference machine, main at 30d6ea8:
#: GS1 ~118, GS3 ~42, GS2 ~13-20, LTI ~2): only used to start the longest designs first.
DESIGN_COST = {"GS1": 120.0, "GS3": 45.0, "GS2": 15.0, "LTI": 2.0}


def design_work(experiments: list[Experiment], opts: RunOptions) -> list[tuple[DesignSpec, Any, str]]:
    """The design work items (spec, parameters, cache directory) of ``experiments`` that are not cached
    (or all with ``--force``), without duplicates, longest first (by :data:`DESIGN_COST`)."""
    items: dict[str, tuple[DesignSpec, Any, str]] = {}
    for exp in experiments:
        params = exp.model.parameters()
        for d in exp.designs:
            cache = design_dirs(exp, opts, params)[d.id]
            if opts.force or not (cache / "record.json").exists():
                items.setdefault(str(cache), (d, params, str(cache)))
    return sorted(items.values(), key=lambda it: -DESIGN_COST.get(it[0].type, 15.0))


def run_design_work(items: list[tuple[DesignSpec, Any, str]], opts: RunOptions) -> set[str]:
    """Run design work items through the executor (longest first); return their cache directories."""
    if items:
        map_items(opts, _work, items, f"designing {', '.join(spec.id for spec, _, _ in items)}")
    return {cache for _, _, cache in items}


def run_designs(exp: Experiment, opts: RunOptions, *, designed: set[str] | None = None) -> list[dict[str, Any]]:
    """Design (or load from cache) every controller of ``exp``; return their summary rows.

    ``designed``: cache directories that this run has just designed (by :func:`run_design_work`);
    they are reported as not cached.
    """
    if not exp.designs:
        return []
    params = exp.model.parameters()
    dirs = design_dirs(exp, opts, params)
    fresh = run_design_work(design_work([exp], opts), opts) | (designed or set())
    out = opts.out_dir(exp.name) / "designs"
    rows = []
    for d in exp.designs:
        stored = load_design(dirs[d.id])
        target = out / d.id
        if target.exists():
            shutil.rmtree(target)
        shutil.copytree(dirs[d.id], target)
        rows.append(summary_row(d, stored.record, cached=str(dirs[d.id]) not in fresh))
    write_json(out / "index.json", rows)
    return rows
