"""``gantry design``: run, verify, cache and store the experiment's designs.

Designs are cached under ``results/cache/designs/<id>-<hash>/`` by a hash of
everything they depend on: the design spec, the resolved model parameters and
the gantry version. ``--force`` redoes them. A cached design is used only if
it loads and matches its content hash (:mod:`gantry.io.controller_store`);
otherwise the user is told "cached design X is corrupt: <reason>;
redesigning" and it is redone. Each design runs in a worker process, so that
Ctrl-C ends a long solve at once (:mod:`gantry.executor`).

Each experiment's result directory gets a copy under ``designs/<id>/`` and an
index ``designs/index.json``; the index is removed when the stage starts and
written when it completes, so an interrupted stage leaves no index that a
later stage would read.
"""

from __future__ import annotations

import dataclasses
import time
import warnings
from pathlib import Path
from typing import Any

import gantry
from gantry.errors import CorruptDesignError, SolverAccuracyWarning
from gantry.io.controller_store import StoredDesign, copy_design, load_design, save_design
from gantry.io.experiment import Experiment
from gantry.io.experiment_designs import DesignSpec
from gantry.io.results import inside, remove_result, write_json
from gantry.reference import thesis_tables
from gantry.runner.options import RunOptions
from gantry.executor import report_event
from gantry.runner.progress import map_items, notice


def design_key(spec: DesignSpec, params) -> str:
    """Cache key: hash of the design spec, the model parameters, the gantry version and its source code."""
    import hashlib
    import json

    from gantry.provenance import source_fingerprint

    blob = json.dumps({"spec": spec.model_dump(mode="json", exclude={"optional"}), "params": dataclasses.asdict(params),
                       "version": gantry.__version__, "source": source_fingerprint()},
                      sort_keys=True, default=str).encode()
    return hashlib.sha256(blob).hexdigest()[:16]


def failure_file(cache_dir: str | Path) -> Path:
    """Where a design that failed its synthesis or checks records the failure (beside its cache folder)."""
    p = Path(cache_dir)
    return p.with_name(p.name + ".failed.json")


def solver_warnings(caught: list[warnings.WarningMessage]) -> list[dict[str, Any]]:
    """The solver-accuracy warnings a design raised, each message once with its count, in order.

    They are kept in the design's record (and failure file) instead of being printed by the worker
    process that ran the design: the library never prints, and the CLI summarizes them.
    """
    counts: dict[str, int] = {}
    for w in caught:
        if issubclass(w.category, SolverAccuracyWarning):
            counts[str(w.message)] = counts.get(str(w.message), 0) + 1
    return [{"message": m, "count": n} for m, n in counts.items()]


def warning_count(record: dict[str, Any]) -> int:
    """How many solver-accuracy warnings a stored design's record lists (:func:`solver_warnings`)."""
    return sum(int(w["count"]) for w in record.get("solver_warnings") or [])


def _work(item: tuple) -> str:
    """Run one design and store it in the cache directory (runs in a worker process).

    Items ``(spec, params, cache_dir)`` must succeed; items with a fourth element ``True`` (sweep designs)
    may fail: a synthesis or verification failure (deterministic for the same key) is recorded in
    :func:`failure_file` instead of raising, so a sweep reports it per value and a rerun does not redo it.
    """
    from gantry.errors import InfeasibleError, SolverError, VerificationError
    from gantry.runner.adapters import run_design_spec

    spec, params, cache_dir = item[:3]
    tolerate = len(item) > 3 and bool(item[3])
    t0 = time.perf_counter()
    report_event(f"{spec.id}: {spec.type} design started")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", SolverAccuracyWarning)
        try:
            record, arrays = run_design_spec(spec, params)
        except (VerificationError, InfeasibleError, SolverError) as exc:
            if not tolerate:
                raise
            write_json(failure_file(cache_dir), {"id": spec.id, "error": f"{type(exc).__name__}: {exc}",
                                                 "wall_time_s": round(time.perf_counter() - t0, 3),
                                                 "solver_warnings": solver_warnings(caught)})
            return cache_dir
    record["wall_time_s"] = round(time.perf_counter() - t0, 3)
    record["solver_warnings"] = solver_warnings(caught)
    # the entry's identity, under its content hash: loading compares it with what was asked for
    record["cache_entry"] = Path(cache_dir).name
    save_design(cache_dir, record, arrays)
    report_event(f"{spec.id}: done, gamma {record.get('gamma', float('nan')):.5g}, checks passed")
    return cache_dir


def known_failure(cache_dir: str | Path, opts: RunOptions) -> str | None:
    """The recorded failure of a design (None if there is none, or with ``--force``)."""
    import json

    f = failure_file(cache_dir)
    if opts.force or not f.exists():
        return None
    try:
        return str(json.loads(f.read_text(encoding="utf-8")).get("error"))
    except (OSError, ValueError):
        return None


def summary_row(spec: DesignSpec, record: dict[str, Any], cached: bool, cache_note: str | None = None) -> dict[str, Any]:
    ref = thesis_tables()["designs"].get(spec.type, {})
    return {"id": spec.id, "type": spec.type, "gamma": record.get("gamma"), "gamma_thesis": ref.get("gamma"),
            "verified_norm": record.get("verified_norm"), "dense_max_eig": record.get("dense_max_eig"),
            "closed_loop_stable": record.get("closed_loop_stable"), "solver_status": record.get("solver_status"),
            "variable_bound": record.get("variable_bound"), "cached": cached,
            "wall_time_s": record.get("wall_time_s"), "frozen_norm_max": record.get("frozen_norm_max"),
            "sampled_max_spectral_radius": record.get("sampled_max_spectral_radius"), "cache_note": cache_note,
            "gamma_opt": record.get("gamma_opt"), "gamma_bracket_low": record.get("gamma_bracket_low"),
            "frozen_lower_bound": record.get("frozen_lower_bound_value"),
            "max_pole_modulus": record.get("max_pole_modulus"),
            "solver_warnings": warning_count(record)}


def design_dirs(exp: Experiment, opts: RunOptions, params=None) -> dict[str, Path]:
    """Cache directory of every design of ``exp`` (whether or not it exists yet)."""
    params = params if params is not None else exp.model.parameters()
    root = opts.cache_dir / "designs"
    return {d.id: inside(root, f"{d.id}-{design_key(d, params)}") for d in exp.designs}


def _cached(spec: DesignSpec, directory: Path, opts: RunOptions) -> tuple[StoredDesign | None, str | None]:
    """The cached design if it exists and is intact; else None and, for a corrupt one, the notice given."""
    if opts.force or not (directory.exists() or directory.is_symlink()):
        return None, None
    try:
        stored = load_design(directory)
        _check_identity(spec, directory, stored.record)
        return stored, None
    except CorruptDesignError as exc:
        note = f"cached design {spec.id} is corrupt: {exc.reason}; redesigning"
        notice(opts, note)
        return None, note


def _check_identity(spec: DesignSpec, directory: Path, record: dict[str, Any]) -> None:
    """An intact entry must also be the one asked for: its recorded design id and cache entry name (both under
    the content hash) against ``spec.id`` and the folder's name; a swapped or copied folder is corrupt."""
    held = (record.get("id"), record.get("cache_entry"))
    if held != (spec.id, directory.name):
        raise CorruptDesignError(directory, f"the entry holds design {held[0]!r} (entry {held[1]!r}), not "
                                            f"{spec.id!r} ({directory.name!r}): folders swapped or copied?")


def design_or_load(spec: DesignSpec, params, cache_dir: str | Path, opts: RunOptions
                   ) -> tuple[StoredDesign | None, str | None, bool]:
    """(stored design, failure, cached) of one design, in this process: the intact cache entry, or a
    new design stored there; a design that fails its synthesis or a check gives (None, reason, ...),
    and the failure is recorded beside the entry (:func:`failure_file`), so it is not redone."""
    cache = Path(cache_dir)
    stored, _ = _cached(spec, cache, opts)
    if stored is not None:
        return stored, None, True
    failed = known_failure(cache, opts)
    if failed is None:
        _work((spec, params, str(cache), True))
        failed = known_failure(cache, opts)
    return (None, failed, False) if failed is not None else (load_design(cache), None, False)


#: Relative cost of a design by type (wall time in s on the 2-core reference machine): only used to
#: start the longest designs first.
DESIGN_COST = {"GS1": 120.0, "GS3": 45.0, "GS2": 15.0, "LTI-discrete": 7.0, "LTI": 2.0}


def _cost(spec: DesignSpec) -> float:
    return DESIGN_COST.get("LTI-discrete" if spec.synthesis.domain == "discrete" else spec.type, 15.0)


def design_work(experiments: list[Experiment], opts: RunOptions, notes: dict[str, str] | None = None, *,
                tolerate_failures: bool = False) -> list[tuple]:
    """The design work items (spec, parameters, cache directory) of ``experiments`` that are not cached
    intact (or all with ``--force``), without duplicates, longest first (by :data:`DESIGN_COST`).

    A corrupt cache entry is reported ("cached design X is corrupt: ...; redesigning") and
    redone; ``notes`` collects those notices by cache directory. ``tolerate_failures`` (sweep
    designs): a failing design records its failure instead of ending the run (:func:`_work`), and a
    recorded failure is not redone (unless ``--force``).
    """
    items: dict[str, tuple[DesignSpec, Any, str]] = {}
    for exp in experiments:
        params = exp.model.parameters()
        dirs = design_dirs(exp, opts, params)
        for d in exp.designs:
            cache = dirs[d.id]
            if str(cache) in items:
                continue
            stored, note = _cached(d, cache, opts)
            if stored is None and known_failure(cache, opts) is None:
                items[str(cache)] = (d, params, str(cache)) + ((True,) if tolerate_failures or d.optional else ())
                if note and notes is not None:
                    notes[str(cache)] = note
    return sorted(items.values(), key=lambda it: -_cost(it[0]))


def run_design_work(items: list[tuple], opts: RunOptions) -> set[str]:
    """Run design work items through the executor, each in a worker process (longest first);
    return their cache directories."""
    if items:
        map_items(opts, _work, items, f"designing {', '.join(it[0].id for it in items)}", isolate=True)
    return {it[2] for it in items}


def run_designs(exp: Experiment, opts: RunOptions, *, designed: set[str] | None = None) -> list[dict[str, Any]]:
    """Design (or load from cache) every controller of ``exp``; return their summary rows.

    ``designed``: cache directories that this run has just designed (by :func:`run_design_work`);
    they are reported as not cached.
    """
    if not exp.designs:
        return []
    params = exp.model.parameters()
    dirs = design_dirs(exp, opts, params)
    out = opts.out_dir(exp.name) / "designs"
    remove_result(out / "index.json")
    notes: dict[str, str] = {}
    fresh = run_design_work(design_work([exp], opts, notes), opts) | (designed or set())
    rows = []
    for d in exp.designs:
        failed = known_failure(dirs[d.id], opts)
        if failed is not None and d.optional:
            rows.append({"id": d.id, "type": d.type, "gamma": None,
                         "gamma_thesis": thesis_tables()["designs"].get(d.type, {}).get("gamma"),
                         "error": failed, "cached": str(dirs[d.id]) not in fresh})
            continue
        if failed is not None:
            from gantry.errors import VerificationError

            raise VerificationError(f"design {d.id} failed (recorded in {failure_file(dirs[d.id]).name}; "
                                    f"--force redoes it): {failed}")
        stored = load_design(dirs[d.id])
        copy_design(dirs[d.id], inside(out, d.id))
        rows.append(summary_row(d, stored.record, cached=str(dirs[d.id]) not in fresh,
                                cache_note=notes.get(str(dirs[d.id]))))
    write_json(out / "index.json", rows)
    return rows
