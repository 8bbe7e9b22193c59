"""Report rows and the verdict on the thesis's remark from the sampling study's runs (docs/sampling.md).

The thesis (Section 4.2.3, "Controller Implementation"; also Section 3.5):
"A controller discretization via trapezoidal approximation was applied for
comparative reasons, and yielded the same performance as the ZOH
discretization for this particular choice of sampling time T. The trapezoidal
approximation method yielded better performance than the ZOH method in
simulations at lower sampling rates, however." :func:`thesis_remark` tests
both sentences on the computed runs (rows of
:func:`gantry.runner.sampling.run_sampling_job`) and says, with the numbers,
whether they hold.

Comparison rule: a run's performance is the worse of its joint and tip
settling times (+-10 um, tip with the steady offset removed as in the
thesis's tables); two runs perform the same if both settle within
max(:data:`SAME_MS`, :data:`SAME_REL` x the later one) of each other -- the
scatter that 1 um encoders give between otherwise equivalent runs is about
2 ms at the joint and up to 8 ms for a creeping tip (docs/simulation.md) -- or
neither settles (then the spectral radii of their linear loops are compared);
otherwise the one that settles, or settles earlier, is better.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Iterable

from gantry.analysis.distribution import worst_of

#: Two settling times within max(SAME_MS, SAME_REL x the later one) [ms] count as the same performance.
SAME_MS = 2.0
SAME_REL = 0.01
#: Methods in table order.
METHOD_ORDER = ("zoh", "tustin", "tustin_prewarp", "discrete")


def worst_ms(row: dict[str, Any]) -> float | None:
    """The worse of joint and tip settling [ms] (None unless both settled)."""
    return worst_of((row.get("joint_ms"), row.get("tip_ms")))


def _cell(row: dict[str, Any] | None) -> str:
    """``joint / tip`` [ms] of a settled run, else its result text (with the spectral radius)."""
    if row is None:
        return "—"
    if row.get("status") == "settled":
        return f"{row['joint_ms']:.1f} / {row['tip_ms']:.1f}"
    return str(row.get("result", row.get("status")))


def compare(a: dict[str, Any], b: dict[str, Any]) -> str:
    """"better", "same" or "worse": run ``a`` against run ``b`` (module docstring)."""
    wa, wb = worst_ms(a), worst_ms(b)
    if wa is None and wb is None:
        return "same"
    if wb is None:
        return "better"
    if wa is None:
        return "worse"
    if abs(wa - wb) <= max(SAME_MS, SAME_REL * max(wa, wb)):
        return "same"
    return "better" if wa < wb else "worse"


def design_of(row: dict[str, Any]) -> str:
    """The design a run belongs to: its controller, or the design a discrete design was synthesized from."""
    return row.get("design") or row["controller"]


def _index(rows: Iterable[dict[str, Any]]) -> dict[tuple, dict[str, Any]]:
    return {(design_of(r), r["actuator"], r["delay_samples"], r["T_ms"], r["method"]): r for r in rows}


def _controllers(rows: list[dict[str, Any]]) -> list[str]:
    return list(dict.fromkeys(design_of(r) for r in rows))


def summary_rows(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """One row per (design, actuator, delay, T) with a ``joint / tip`` cell and rho per method ("discrete": the
    design synthesized in discrete time at that T)."""
    idx = _index(rows)
    keys = sorted(dict.fromkeys((design_of(r), r["actuator"], r["delay_samples"], r["T_ms"]) for r in rows),
                  key=lambda k: (_controllers(rows).index(k[0]), k[1], k[2], k[3]))
    methods = [m for m in METHOD_ORDER if any(r["method"] == m for r in rows)]
    out = []
    for k in keys:
        row: dict[str, Any] = {"design": k[0], "actuator": k[1], "delay": k[2], "T_ms": k[3]}
        for m in methods:
            r = idx.get(k + (m,))
            row[m] = _cell(r)
            row[f"rho_{m}"] = None if r is None else r.get("rho")
        out.append(row)
    return out


def largest_T_rows(rows: list[dict[str, Any]]) -> list[dict[str, Any]]:
    """Per (design, actuator, delay): the largest T [ms] at which the move still settles, per method ("discrete":
    the designs synthesized in discrete time at their T).

    Also the largest T up to which it settles at every T of the study (``_all`` columns).
    """
    idx = _index(rows)
    methods = [m for m in METHOD_ORDER if any(r["method"] == m for r in rows)]
    keys = list(dict.fromkeys((design_of(r), r["actuator"], r["delay_samples"]) for r in rows))
    out = []
    for k in keys:
        row: dict[str, Any] = {"design": k[0], "actuator": k[1], "delay": k[2]}
        for m in methods:
            Ts = sorted(r["T_ms"] for r in rows if (design_of(r), r["actuator"], r["delay_samples"]) == k
                        and r["method"] == m)
            if not Ts:
                row[f"{m}_ms"] = row[f"{m}_all_ms"] = None
                continue
            ok = [T for T in Ts if idx[k + (T, m)]["status"] == "settled"]
            row[f"{m}_ms"] = max(ok) if ok else None
            upto = None
            for T in Ts:
                if idx[k + (T, m)]["status"] != "settled":
                    break
                upto = T
            row[f"{m}_all_ms"] = upto
        out.append(row)
    return out


def thesis_remark(rows: list[dict[str, Any]], *, actuator: str = "compensated", delay: int = 0) -> dict[str, Any]:
    """Test the thesis's two sentences on the runs with ``actuator`` and ``delay`` (module docstring).

    Returns
    -------
    dict
        ``same_at_T`` (list of per-controller verdicts at the smallest T), ``lower_rates``
        (per controller and larger T: the comparison of Tustin with ZOH), ``holds_same``,
        ``holds_better`` (True: Tustin better more often than worse -- ``verdict`` "holds" if
        never worse, else "holds in part"; False; None when nothing settles to compare), ``verdict`` and ``text`` (a Markdown
        paragraph with the numbers).
    """
    sel = [r for r in rows if r["actuator"] == actuator and r["delay_samples"] == delay
           and r["method"] in ("zoh", "tustin")]
    idx = _index(sel)
    ctrls = [c for c in _controllers(sel) if any(design_of(r) == c and r["method"] == "tustin" for r in sel)]
    Ts = sorted({r["T_ms"] for r in sel})
    if not ctrls or not Ts:
        return {"same_at_T": [], "lower_rates": [], "holds_same": None, "holds_better": None,
                "verdict": "not testable", "text": "The study has no ZOH/Tustin pair to compare for this setting."}
    T0 = Ts[0]
    same, lower = [], []
    for c in ctrls:
        z, t = idx.get((c, actuator, delay, T0, "zoh")), idx.get((c, actuator, delay, T0, "tustin"))
        if z is not None and t is not None:
            v = compare(t, z)
            same.append({"controller": c, "T_ms": T0, "zoh": _cell(z), "tustin": _cell(t),
                         "verdict": "same, neither settles" if v == "same" and worst_ms(t) is None else v})
        for T in Ts[1:]:
            z, t = idx.get((c, actuator, delay, T, "zoh")), idx.get((c, actuator, delay, T, "tustin"))
            if z is None or t is None:
                continue
            v = compare(t, z)
            entry = {"controller": c, "T_ms": T, "zoh": _cell(z), "tustin": _cell(t), "verdict": v,
                     "rho_zoh": z.get("rho"), "rho_tustin": t.get("rho")}
            if v == "same" and worst_ms(t) is None:
                entry["verdict"] = "neither settles"
            lower.append(entry)
    n_same_T0 = sum(s["verdict"].startswith("same") for s in same)
    holds_same = (n_same_T0 == len(same)) if same else None
    n_better = sum(e["verdict"] == "better" for e in lower)
    n_worse = sum(e["verdict"] == "worse" for e in lower)
    n_same = sum(e["verdict"] == "same" for e in lower)
    neither = [e for e in lower if e["verdict"] == "neither settles" and e["rho_zoh"] is not None
               and e["rho_tustin"] is not None]
    n_rho = sum(e["rho_tustin"] < e["rho_zoh"] for e in neither)
    if n_better + n_worse + n_same == 0:
        verdict, holds_better = "not testable (neither method settles at any lower rate)", None
    elif n_worse == 0 and n_better > 0:
        verdict, holds_better = "holds", True
    elif n_better > n_worse:
        verdict, holds_better = "holds in part", True
    else:
        verdict, holds_better = "does not hold", False
    lines = [f"Setting: {actuator} drive, computation delay {delay}, the study's move; performance = worse of "
             f"joint and tip +-10 um settling; 'same' = within max({SAME_MS:g} ms, {100 * SAME_REL:g} %)."]
    lines.append("")
    lines.append(f"* **\"Same performance as ZOH for this particular choice of T\"** (T = {T0:g} ms): "
                 + ("holds" if holds_same else (f"holds for {n_same_T0} of {len(same)} controllers"
                                                if holds_same is False else "not testable"))
                 + " -- " + "; ".join(f"{s['controller']}: ZOH {s['zoh']}, Tustin {s['tustin']} ({s['verdict']})"
                                      for s in same) + ".")
    if lower:
        lines.append(f"* **\"Trapezoidal better than ZOH at lower sampling rates\"**: {verdict} -- of {len(lower)} "
                     f"(controller, T) pairs above {T0:g} ms, Tustin is better in {n_better}, the same in {n_same}, "
                     f"worse in {n_worse}; neither settles in {len(lower) - n_better - n_same - n_worse}, and there "
                     f"Tustin's loop has the smaller spectral radius in {n_rho} of {len(neither)}.")
        for e in lower:
            extra = ""
            if e["verdict"] == "neither settles" and e["rho_zoh"] is not None and e["rho_tustin"] is not None:
                extra = f"; spectral radius ZOH {e['rho_zoh']:.4f}, Tustin {e['rho_tustin']:.4f}"
            lines.append(f"  * {e['controller']}, T = {e['T_ms']:g} ms: ZOH {e['zoh']}, Tustin {e['tustin']} -> "
                         f"{e['verdict']}{extra}")
    return {"same_at_T": same, "lower_rates": lower, "holds_same": holds_same, "holds_better": holds_better,
            "verdict": verdict, "text": "\n".join(lines)}


def load_study(out_dir: Path) -> dict[str, Any] | None:
    """The sampling study's index, ``<out_dir>/sampling/index.json`` written by
    :func:`gantry.runner.sampling.run_sampling` (None if the study has not run)."""
    import json

    p = Path(out_dir) / "sampling" / "index.json"
    return json.loads(p.read_text()) if p.exists() else None
