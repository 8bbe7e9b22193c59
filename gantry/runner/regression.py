"""``gantry check``: regression of settling times and gammas against a committed baseline.

The baseline (``results/baseline/<experiment name>.json`` unless the
experiment or ``--baseline`` names another file) holds::

    {"designs": {"LTI": {"gamma": 1.7}, ...},
     "scenarios": {"LTI-500mm-smooth-moving": {"joint_ms": 380.1, "tip_ms": 380.3, ...}, ...},
     "provenance": {...}}

The check fails (exit 1) when

* a settling time moves by more than ``check.settling_tol_ms`` (default 1 ms),
  a gamma by more than ``check.gamma_rtol`` (default 1 %), or a scenario's final
  joint error ``final_error_um`` (where the baseline has it: the regression of a
  loop that does not settle) by more than ``check.final_error_tol_um`` (1 um);
* a value settled before and not now, or the reverse (``null`` = not settled);
* a design, scenario or value is in the baseline but not produced now, or
  produced now but not in the baseline -- so the check compares every value
  the experiment produces, and a baseline of ``{}`` fails instead of passing
  on nothing.

With an ensemble (``simulation.ensemble``, docs/uncertainty.md) each scenario's entry also holds, per
signal (joint, tip), every member's settling time, their median and the settled share, and each design
the content hash of its controller (``controller_sha256``, of the stored arrays). A nominal run is
bit-reproducible only with the same controller (the simulator is; a controller designed on another
machine differs in its last digits and moves knife-edge cells by tens of ms,
``../shared/measurements/portability``). So:

* same controller as the baseline's: the nominal run is compared as above (to ``settling_tol_ms``);
* another controller (its gamma within ``gamma_rtol``): the nominal run of a scenario with ensemble
  statistics is not compared (listed in the notes), the ensemble is: the median must lie in the
  baseline's distribution-free 99.9 % interval of the median (order statistics of its members,
  :func:`gantry.analysis.distribution.median_interval`; a bimodal cell gets an interval spanning both
  modes), widened by ``settling_tol_ms``; the settled share within ``3 sqrt(p (1 - p) / N) + 2 / N``.

The ensemble is compared in both cases.

``--update`` writes the current values as the new baseline (explicitly; a
check never rewrites it on its own). A baseline that is not valid JSON of
that shape is bad input (exit 2).
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path
from typing import Any

from gantry.analysis.distribution import median_interval
from gantry.errors import ConfigError
from gantry.io.experiment_loader import load_experiment
from gantry.io.limits import MAX_FILE_BYTES
from gantry.io.results import read_regular, write_json, writes_confined_to
from gantry.provenance import provenance
from gantry.runner.options import RunOptions
from gantry.runner.preparation import prepare

SETTLING_KEYS = ("joint_ms", "tip_ms", "head_y_ms", "head_x_ms")
#: Mean joint distance to the destination over the last 50 ms [um] (ScenarioMetrics.final_error).
FINAL_KEY = "final_error_um"
#: Content hash of a design's stored controller arrays (gantry.io.controller_store.arrays_digest).
HASH_FIELD = "controller_sha256"
#: The signals whose ensemble statistics a baseline holds.
ENSEMBLE_PARTS = ("joint", "tip")
#: Ensemble statistics compared (median, settled share); the members' times are the tolerances' input.
ENSEMBLE_VALUES = tuple(f"{p}_{k}" for p in ENSEMBLE_PARTS for k in ("median_ms", "settled_frac"))
ENSEMBLE_LISTS = tuple(f"{p}_members_ms" for p in ENSEMBLE_PARTS)
ENSEMBLE_KEYS = ENSEMBLE_VALUES + ENSEMBLE_LISTS + ("members",)
#: Confidence of the baseline's distribution-free interval of a median (gantry.analysis.distribution).
MEDIAN_CONFIDENCE = 0.999


def current_values(designs: list[dict[str, Any]], scenarios: list[dict[str, Any]],
                   controller_hashes: dict[str, str] | None = None) -> dict[str, Any]:
    """The regression-relevant numbers of a run (with each design's controller hash where given)."""
    out: dict[str, Any] = {"designs": {}, "scenarios": {}}
    for d in designs:
        out["designs"][d["id"]] = {"gamma": d.get("gamma")}
        if (controller_hashes or {}).get(d["id"]):
            out["designs"][d["id"]][HASH_FIELD] = controller_hashes[d["id"]]
    for s in scenarios:
        vals: dict[str, Any] = {"controller": s["controller"]} if s.get("controller") else {}
        for part in ("joint", "tip", "head_y", "head_x"):
            st = s.get("settling", {}).get(part)
            if st is not None:
                vals[f"{part}_ms"] = st["time_ms"] if st["settled"] else None
        final = s.get("metrics", {}).get(FINAL_KEY)
        if final is not None:
            vals[FINAL_KEY] = final
        ens = s.get("ensemble") or {}
        if all(p in (ens.get("settling") or {}) for p in ENSEMBLE_PARTS):
            vals["members"] = ens["members"]
            for p in ENSEMBLE_PARTS:
                d = ens["settling"][p]
                vals.update({f"{p}_median_ms": d["median_ms"], f"{p}_settled_frac": d["settled_fraction"],
                             f"{p}_members_ms": [r[f"{p}_ms"] for r in ens["runs"]]})
        out["scenarios"][s["id"]] = vals
    return out


def count_values(values: dict[str, Any]) -> int:
    """Number of values (gammas, settling times, ensemble medians and settled shares) in a record."""
    return len(values.get("designs", {})) + sum(
        len([k for k in v if k in SETTLING_KEYS or k == FINAL_KEY or k in ENSEMBLE_VALUES])
        for v in values.get("scenarios", {}).values())


def settled_tolerance(fraction: float, members: int) -> float:
    """``3 sqrt(p (1 - p) / N) + 2 / N`` of an ensemble's settled share."""
    return 3.0 * math.sqrt(max(fraction * (1.0 - fraction), 0.0) / members) + 2.0 / members


def _ensemble_failures(sid: str, ref: dict[str, Any], cur: dict[str, Any], floor_ms: float) -> tuple[list[str], int]:
    """The ensemble statistics of one scenario against the baseline's (module docstring)."""
    if "members" not in cur:
        return [f"scenario {sid}: ensemble statistics in the baseline but no ensemble now"], 0
    n_ref, failures, n = int(ref["members"]), [], 0
    if cur["members"] != n_ref:
        return [f"scenario {sid}: ensemble of {cur['members']} members vs {n_ref} in the baseline"], 0
    for p in ENSEMBLE_PARTS:
        m0, m1 = ref.get(f"{p}_median_ms"), cur.get(f"{p}_median_ms")
        lo, hi = median_interval(ref.get(f"{p}_members_ms") or [m0], MEDIAN_CONFIDENCE)
        n += 1
        if not lo - floor_ms <= (math.inf if m1 is None else m1) <= hi + floor_ms:
            failures.append(f"scenario {sid}: ensemble median {p} {_fmt(m1)} vs baseline {_fmt(m0)}, outside the "
                            f"baseline's {MEDIAN_CONFIDENCE:.1%} interval of the median [{_fmt(_fin(lo))}, "
                            f"{_fmt(_fin(hi))}] over {n_ref} members (+- {floor_ms} ms)")
        f0, f1 = ref.get(f"{p}_settled_frac"), cur.get(f"{p}_settled_frac")
        n += 1
        if f0 is None or f1 is None or abs(f1 - f0) > settled_tolerance(f0, n_ref):
            failures.append(f"scenario {sid}: ensemble {p} settled in {f1} of the members vs {f0} in the baseline "
                            f"(tolerance {settled_tolerance(f0 or 0.0, n_ref):.2f})")
    return failures, n


def _final_failures(sid: str, ref: dict[str, Any], cur: dict[str, Any], tol_um: float) -> list[str]:
    """The final joint error, compared where the baseline has it (older baselines do not)."""
    if FINAL_KEY not in ref:
        return []
    v0, v1 = ref[FINAL_KEY], cur.get(FINAL_KEY)
    if v1 is None:
        return [f"scenario {sid}: {FINAL_KEY} in the baseline but not produced now"]
    if v0 is None or abs(v1 - v0) > tol_um:
        return [f"scenario {sid}: {FINAL_KEY} {v1:.2f} um vs baseline {v0} um (tolerance {tol_um} um)"]
    return []


def _number_or_null(v: Any) -> bool:
    """None, or a finite number that a float holds (a 400-digit integer overflowed ``math.isfinite``)."""
    if v is None:
        return True
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return False
    try:
        return math.isfinite(float(v))
    except OverflowError:
        return False


def read_baseline(path: Path) -> dict[str, Any]:
    """Read and check a baseline file.

    Raises
    ------
    ConfigError
        Unreadable, not JSON, or not ``{"designs": {id: {"gamma": x}}, "scenarios": {id: {key: x}}}``
        with numbers or null.
    """
    try:
        raw = read_regular(path, MAX_FILE_BYTES)
        if len(raw) > MAX_FILE_BYTES:
            raise ConfigError(f"baseline file {path}: larger than {MAX_FILE_BYTES} bytes; a baseline is a few kB.")
        data = json.loads(raw.decode("utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"baseline file {path} does not exist (create it with `gantry check --update`).") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"baseline file {path}: cannot read it ({getattr(exc, 'strerror', None) or exc}).") from None
    except ValueError as exc:
        raise ConfigError(f"baseline file {path}: not valid JSON ({exc}).") from None
    if not isinstance(data, dict):
        raise ConfigError(f"baseline file {path}: must be a JSON object with 'designs' and 'scenarios'; "
                          f"got {type(data).__name__}.")
    for group, keys in (("designs", ("gamma",)), ("scenarios", SETTLING_KEYS + (FINAL_KEY,) + ENSEMBLE_KEYS)):
        entries = data.get(group, {})
        if not isinstance(entries, dict):
            raise ConfigError(f"baseline file {path}: '{group}' must be an object; got {type(entries).__name__}.")
        for name, vals in entries.items():
            if not isinstance(vals, dict):
                raise ConfigError(f"baseline file {path}: {group}.{name} must be an object of values.")
            for k, v in vals.items():
                if (k, group) in ((HASH_FIELD, "designs"), ("controller", "scenarios")):
                    if not (isinstance(v, str) and re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.+-]{0,127}", v)):
                        raise ConfigError(f"baseline file {path}: {group}.{name}.{k} = {v!r}; must be a hash or "
                                          "a design id.")
                    continue
                if k in ENSEMBLE_LISTS and group == "scenarios":
                    if not (isinstance(v, list) and len(v) <= 4096 and all(_number_or_null(x) for x in v)):
                        raise ConfigError(f"baseline file {path}: {group}.{name}.{k} must be a list of finite "
                                          "numbers or null (the members' settling times).")
                    continue
                if k not in keys or not _number_or_null(v):
                    raise ConfigError(f"baseline file {path}: {group}.{name}.{k} = {v!r}; allowed keys {list(keys)} "
                                      "with a finite number or null.")
    return data


def _fmt(v: float | None) -> str:
    return "not settled" if v is None else f"{v:.2f} ms"


def _fin(v: float) -> float | None:
    return v if math.isfinite(v) else None if v > 0 else -math.inf


def judged_by_ensemble(baseline: dict[str, Any], now: dict[str, Any]) -> dict[str, int]:
    """Scenarios whose nominal values are judged by their ensemble, with the number of those values.

    A scenario is, when the baseline has its ensemble statistics and its controller's content hash differs
    from the baseline's (or either has none).
    """
    base_d, now_d = baseline.get("designs", {}), now.get("designs", {})
    out: dict[str, int] = {}
    for sid, ref in baseline.get("scenarios", {}).items():
        cur = now.get("scenarios", {}).get(sid)
        if cur is None or "members" not in ref:
            continue
        cid = ref.get("controller")
        h0, h1 = (base_d.get(cid) or {}).get(HASH_FIELD), (now_d.get(cid) or {}).get(HASH_FIELD)
        if h0 is None or h0 != h1:
            out[sid] = len([k for k in cur if k in SETTLING_KEYS or k == FINAL_KEY])
    return out


def compare(baseline: dict[str, Any], now: dict[str, Any], *, settling_tol_ms: float,
            gamma_rtol: float, final_error_tol_um: float = 1.0,
            notes: list[str] | None = None) -> tuple[list[str], int]:
    """Return (failure messages, number of values compared); see the module docstring for what fails.

    ``notes`` (if given) receives one line per scenario whose nominal run was judged by its ensemble.
    """
    failures: list[str] = []
    n = 0
    base_d, now_d = baseline.get("designs", {}), now["designs"]
    judged = judged_by_ensemble(baseline, now)
    for did in list(base_d) + [d for d in now_d if d not in base_d]:
        ref, cur = base_d.get(did), now_d.get(did)
        if cur is None:
            failures.append(f"design {did}: in the baseline but not computed now")
            continue
        if ref is None:
            failures.append(f"design {did}: computed now (gamma {cur.get('gamma')}) but not in the baseline")
            continue
        g0, g1 = ref.get("gamma"), cur.get("gamma")
        n += 1
        if g0 is None or g1 is None or abs(g1 - g0) > gamma_rtol * abs(g0):
            failures.append(f"design {did}: gamma {g1} vs baseline {g0} (tolerance {gamma_rtol:.1%})")
    base_s, now_s = baseline.get("scenarios", {}), now["scenarios"]
    for sid in list(base_s) + [s for s in now_s if s not in base_s]:
        ref, cur = base_s.get(sid), now_s.get(sid)
        if cur is None:
            failures.append(f"scenario {sid}: in the baseline but not simulated now")
            continue
        if ref is None:
            failures.append(f"scenario {sid}: simulated now but not in the baseline")
            continue
        if "members" in ref:
            ens_fail, k = _ensemble_failures(sid, ref, cur, settling_tol_ms)
            failures += ens_fail
            n += k
            if sid in judged:
                if notes is not None:
                    notes.append(f"scenario {sid}: controller {ref.get('controller')} differs from the baseline's "
                                 f"(another machine or solver build): its {judged[sid]} nominal values are judged "
                                 "by the ensemble, not compared")
                continue
        for key in SETTLING_KEYS:
            if key not in ref and key not in cur:
                continue
            if key not in cur:
                failures.append(f"scenario {sid}: {key} in the baseline but not produced now")
                continue
            v0, v1 = ref.get(key), cur[key]
            if key not in ref:
                failures.append(f"scenario {sid}: {key} produced now ({_fmt(v1)}) but not in the baseline")
                continue
            n += 1
            if (v0 is None) != (v1 is None):
                failures.append(f"scenario {sid}: {key} {_fmt(v1)} vs baseline {_fmt(v0)}")
            elif v0 is not None and abs(v1 - v0) > settling_tol_ms:
                failures.append(f"scenario {sid}: {key} {v1:.2f} ms vs baseline {v0:.2f} ms "
                                f"(tolerance {settling_tol_ms} ms)")
        if FINAL_KEY in ref:
            n += 1
        failures += _final_failures(sid, ref, cur, final_error_tol_um)
    produced = count_values(now) - sum(judged.values())
    if n < produced:
        failures.append(f"the baseline covers {n} of the {produced} values this experiment produces")
    return failures, n


def baseline_path(path: Path, exp, opts: RunOptions, baseline: str | Path | None) -> Path:
    """The baseline file: ``--baseline``, else the experiment's ``check.baseline``, else results/baseline/<name>.json."""
    if baseline is not None:
        return Path(baseline)
    if exp.check.baseline:
        return Path(exp.check.baseline)
    return Path(opts.results_root) / "baseline" / f"{exp.name}.json"


def run_check(path: Path, opts: RunOptions, *, baseline: str | Path | None = None,
              update: bool = False) -> dict[str, Any]:
    """Rerun the experiment's designs and scenarios and compare with the baseline (``update``: rewrite it)."""
    from gantry.runner.designs import run_designs
    from gantry.runner.scenarios import run_scenarios

    if update and opts.overrides and baseline is None:
        raise ConfigError(f"{path}: --update with --set {' '.join(opts.overrides)} would write the experiment's "
                          "committed baseline from an overridden experiment; drop --set, or name another file "
                          "with --baseline.")
    exp = load_experiment(path, opts.overrides)
    if not exp.designs and not exp.scenarios:
        raise ConfigError(f"{path}: nothing to check: the experiment has no designs and no scenarios.")
    base_path = baseline_path(path, exp, opts, baseline)
    if update and baseline is None and not base_path.resolve().is_relative_to(Path(opts.results_root).resolve()):
        raise ConfigError(f"{path}: check.baseline {base_path} lies outside the results root "
                          f"{opts.results_root}; name it with --baseline to update it there.")
    if base_path.is_dir():
        raise ConfigError(f"baseline file {base_path} is a folder.")
    ref = None if update else read_baseline(base_path)   # a bad baseline is reported before any work
    prepare(exp, opts)
    with writes_confined_to(opts.results_root):
        designs = run_designs(exp, opts)
        scenarios = run_scenarios(exp, opts) if exp.scenarios else []
    now = current_values(designs, scenarios, controller_hashes(exp, opts))
    produced = count_values(now)
    if update:   # the one write a user may send outside the results root (--baseline names it)
        write_json(base_path, {**now, "provenance": provenance(experiment=str(path))})
        return {"passed": True, "updated": str(base_path), "n_compared": 0, "n_produced": produced,
                "failures": [], "designs": designs, "scenarios": scenarios}
    notes: list[str] = []
    failures, n = compare(ref, now, settling_tol_ms=exp.check.settling_tol_ms, gamma_rtol=exp.check.gamma_rtol,
                          final_error_tol_um=exp.check.final_error_tol_um, notes=notes)
    return {"passed": not failures, "failures": failures, "n_compared": n, "n_produced": produced,
            "n_judged": sum(judged_by_ensemble(ref, now).values()),
            "baseline": str(base_path), "designs": designs, "scenarios": scenarios, "lines": notes}


def controller_hashes(exp: Any, opts: RunOptions) -> dict[str, str]:
    """The content hash of each stored design's controller arrays (its record's ``content_sha256.arrays``)."""
    from gantry.io.controller_store import HASH_KEY
    from gantry.runner.designs import design_dirs

    out: dict[str, str] = {}
    for did, folder in design_dirs(exp, opts).items():
        try:
            record = json.loads(read_regular(folder / "record.json", MAX_FILE_BYTES).decode("utf-8"))
            out[did] = record[HASH_KEY]["arrays"]
        except (OSError, ValueError, KeyError, TypeError):   # an optional design that failed has no folder
            continue
    return out
