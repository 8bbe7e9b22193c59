"""The thesis's Section 4.3 conclusions on Tables 4.1-4.4, each checked on the computed settling times.

Every claim is evaluated by one function on a table of (controller type, table, case) -> (joint, tip)
settling times [ms]; the same function runs on the thesis's printed Tables 4.1-4.4 (its "thesis" column,
so the thesis's own numbers are recomputed, not quoted) and on ours, for each set of designs: the
thesis-weight designs (ids LTI, GS1, GS2, GS3) and the tuned ones (ids <type>-tuned, docs/tuning.md).
"Worse" is the larger of joint and tip settling (Figure 4.19's measure); a run that does not settle has
no time, and a claim that needs it does not hold.

The claims (Section 4.3, "Settling Times of 0.5 m Beam Motion"; "Settling Times of Beam Motions of
Varying Distance" for the GS-vs-LTI comparison):

a. smooth, moving head: tip within 1 % of joint for every controller except GS3 (11 %);
b. smooth, moving head: GS2 best, LTI close;
c. bang-bang, moving head: LTI's tip 21 % above its joint, the GS controllers within 1.5 %, GS2's joint
   and tip within 6 ms in every head case;
d. bang-bang, moving head: LTI about 18 % slower than GS2 (worse of joint, tip);
e. fixed heads: no large sensitivity to the head position, a tendency to slower settling at larger x_H.

What "holds" means is stated per row (a tolerance where the thesis gives a number).

With ensembles (``simulation.ensemble``, docs/uncertainty.md) each claim and comparison is also
evaluated on every member's times (member m of every scenario together: one plausible machine), and
the tables say in how many members it holds: a conclusion that holds in 3 of 32 members is a knife-edge,
not a result.
"""

from __future__ import annotations

from typing import Any, Callable, Mapping, Sequence

from gantry.reference import thesis_tables
from gantry.reports.writer import TableSpec

__all__ = ["Times", "CLAIMS", "thesis_times", "computed_times", "ensemble_members", "claim_rows", "comparison_rows",
           "DESIGN_SETS", "section_4_3_table", "gs_vs_lti_table"]

#: (controller type, table id, case) -> (joint ms or None, tip ms or None)
Times = Mapping[tuple[str, str, str], tuple[float | None, float | None]]
TYPES = ("LTI", "GS1", "GS2", "GS3")
FIXED = ("0.2", "0.4", "0.6")
#: The design sets a claim is checked for: name -> id of each design type in it.
DESIGN_SETS = {"thesis weights": {t: t for t in TYPES}, "tuned": {t: f"{t}-tuned" for t in TYPES}}


def thesis_times(ref: Mapping[str, Any]) -> dict[tuple[str, str, str], tuple[float | None, float | None]]:
    """The printed Tables 4.1-4.4 as :data:`Times` (``ref``: gantry/data/thesis_tables.yaml)."""
    out = {}
    for table in ("4.1", "4.2", "4.3", "4.4"):
        for typ, cases in (ref.get(f"table_{table.replace('.', '_')}") or {}).items():
            for case, (joint, tip) in cases.items():
                out[(typ, table, str(case))] = (float(joint), float(tip))
    return out


def computed_times(scenarios: Sequence[Mapping[str, Any]], ids: Mapping[str, str], member: int | None = None
                   ) -> dict[tuple[str, str, str], tuple[float | None, float | None]]:
    """Our settling times as :data:`Times` for the designs ``ids`` (type -> design id), from scenarios/index.json.

    ``member``: the times of that ensemble member (0 is the nominal run); scenarios without one are left out.
    """
    by_id = {v: k for k, v in ids.items()}
    out = {}
    for s in scenarios:
        typ = by_id.get(s.get("controller"))
        if typ is None:
            continue
        runs = (s.get("ensemble") or {}).get("runs") or []
        if member is not None and member >= len(runs):
            continue
        for table in s.get("tables", ()):
            case = s["head"] if table in ("4.1", "4.2") else f"{float(s['distance_mm']):g}"
            if member is None:
                st = s["settling"]
                out[(typ, table, case)] = tuple(st[p]["time_ms"] if st[p]["settled"] else None
                                                for p in ("joint", "tip"))
            else:
                out[(typ, table, case)] = (runs[member]["joint_ms"], runs[member]["tip_ms"])
    return out


def ensemble_members(scenarios: Sequence[Mapping[str, Any]]) -> int:
    """Members every scenario with an ensemble has (0: no ensemble)."""
    sizes = [len(s["ensemble"]["runs"]) for s in scenarios if (s.get("ensemble") or {}).get("runs")]
    return min(sizes) if sizes else 0


class _Missing(Exception):
    """A value the claim needs is not there: not simulated (``measured`` False), or did not settle."""

    def __init__(self, text: str, measured: bool) -> None:
        super().__init__(text)
        self.measured = measured


def _get(t: Times, typ: str, table: str, case: str) -> tuple[float, float]:
    if (typ, table, case) not in t:
        raise _Missing(f"no {typ} design of this set in the run ({table}, {case})", measured=False)
    joint, tip = t[(typ, table, case)]
    if joint is None or tip is None:
        raise _Missing(f"{typ} does not settle ({table}, {case})", measured=True)
    return joint, tip


def _worse(t: Times, typ: str, table: str, case: str) -> float:
    return max(_get(t, typ, table, case))


def _margin(t: Times, typ: str, table: str, case: str) -> float:
    """(tip - joint) / joint."""
    joint, tip = _get(t, typ, table, case)
    return (tip - joint) / joint


def _pct(x: float) -> str:
    return f"{100 * x:+.1f} %"


def _claim_a(t: Times) -> tuple[str, bool]:
    m = {typ: _margin(t, typ, "4.1", "moving") for typ in TYPES}
    others = max(abs(m[x]) for x in ("LTI", "GS1", "GS2"))
    return ", ".join(f"{k} {_pct(v)}" for k, v in m.items()), others <= 0.015 and abs(m["GS3"]) >= 0.05


def _claim_b(t: Times) -> tuple[str, bool]:
    w = {typ: _worse(t, typ, "4.1", "moving") for typ in TYPES}
    best = min(w, key=w.get)
    gap = w["LTI"] / w["GS2"] - 1.0
    return (", ".join(f"{k} {v:.0f}" for k, v in w.items()) + f" ms; best {best}; LTI vs GS2 {_pct(gap)}",
            best == "GS2" and gap <= 0.05)


def _claim_c(t: Times) -> tuple[str, bool]:
    lti = _margin(t, "LTI", "4.2", "moving")
    gs = {typ: _margin(t, typ, "4.2", "moving") for typ in ("GS1", "GS2", "GS3")}
    gs2 = max(abs(_get(t, "GS2", "4.2", c)[1] - _get(t, "GS2", "4.2", c)[0]) for c in FIXED + ("moving",))
    text = f"LTI tip vs joint {_pct(lti)}; " + ", ".join(f"{k} {_pct(v)}" for k, v in gs.items()) + \
        f"; GS2 |tip - joint| <= {gs2:.0f} ms"
    return text, lti >= 0.10 and all(abs(v) <= 0.015 for v in gs.values()) and gs2 < 6.0


def _claim_d(t: Times) -> tuple[str, bool]:
    lti, gs2 = _worse(t, "LTI", "4.2", "moving"), _worse(t, "GS2", "4.2", "moving")
    return f"LTI {lti:.0f} ms, GS2 {gs2:.0f} ms: LTI {_pct(lti / gs2 - 1.0)}", lti / gs2 - 1.0 >= 0.09


def _claim_e(t: Times) -> tuple[str, bool]:
    parts, spreads, rising = [], [], 0
    for table in ("4.1", "4.2"):
        for typ in TYPES:
            w = [_worse(t, typ, table, c) for c in FIXED]
            spread = max(w) / min(w) - 1.0
            spreads.append(spread)
            rising += w[2] >= w[0]
            parts.append(f"{typ}/{table} {spread * 100:.0f} %")
    n = len(spreads)
    return (f"spread over x_H (max/min - 1): " + ", ".join(parts) + f"; slower at 0.6 than 0.2 in {rising} of {n}",
            max(spreads) <= 0.10 and rising > n / 2)


#: (claim id, the thesis's statement, what "holds" means, evaluator).
CLAIMS: tuple[tuple[str, str, str, Callable[[Times], tuple[str, bool]]], ...] = (
    ("a", "smooth, moving head: tip within 1 % of joint for all controllers except GS3 (11 %)",
     "LTI, GS1, GS2 within 1.5 %; GS3 at least 5 %", _claim_a),
    ("b", "smooth, moving head: GS2 best, LTI quite close", "GS2 has the lowest worse-of-joint/tip time; LTI "
     "within 5 % of it", _claim_b),
    ("c", "bang-bang, moving head: LTI's tip 21 % above its joint; GS within 1.5 %; GS2 within 6 ms",
     "LTI at least +10 %; GS1-GS3 within 1.5 %; GS2 within 6 ms in all four head cases", _claim_c),
    ("d", "bang-bang, moving head: LTI about 18 % slower than GS2", "LTI's worse-of-joint/tip at least 9 % above "
     "GS2's", _claim_d),
    ("e", "fixed heads: no large sensitivity to head position, tendency to slower settling at larger x_H",
     "spread over 0.2/0.4/0.6 m at most 10 % for every controller (Tables 4.1, 4.2); slower at 0.6 than at 0.2 "
     "for most", _claim_e),
)


def _evaluate(fn: Callable[[Times], tuple[str, bool]], t: Times) -> tuple[str, str]:
    try:
        text, ok = fn(t)
    except _Missing as exc:
        return str(exc), "does not hold" if exc.measured else "not measured"
    return text, "holds" if ok else "does not hold"


def claim_rows(thesis: Times, ours: Mapping[str, Times],
               members: Mapping[str, Sequence[Times]] | None = None) -> list[dict[str, Any]]:
    """One row per claim and design set: the thesis's numbers, ours, the verdict on each.

    ``members``: per design set, the :data:`Times` of each ensemble member; the row then says in how many
    members the claim holds.
    """
    rows = []
    for cid, statement, criterion, fn in CLAIMS:
        t_text, t_verdict = _evaluate(fn, thesis)
        for name, times in ours.items():
            if not times:
                continue
            o_text, o_verdict = _evaluate(fn, times)
            row = {"claim": cid, "thesis_statement": statement, "designs": name, "criterion": criterion,
                   "thesis_numbers": t_text, "thesis_verdict": t_verdict, "ours": o_text, "verdict": o_verdict}
            per = (members or {}).get(name) or []
            if per:
                held = sum(_evaluate(fn, m)[1] == "holds" for m in per)
                row["holds_in_members"] = f"{held} of {len(per)}"
            rows.append(row)
    return rows


def _tally(t: Times, table: str, cases: Sequence[str], gs: str = "GS2",
           tie: float = 0.02) -> tuple[str, int, int, int, int]:
    """(verdict, better, ties, worse, missing) of ``gs`` against LTI over the cases of ``table`` (worse of
    joint/tip; within ``tie``: a tie); the verdict is "beats", "loses to", "ties with" or "-" (nothing settled)."""
    beats = ties = loses = missing = 0
    for c in cases:
        try:
            g, lti = _worse(t, gs, table, c), _worse(t, "LTI", table, c)
        except _Missing:
            missing += 1
            continue
        if g < lti * (1 - tie):
            beats += 1
        elif g > lti * (1 + tie):
            loses += 1
        else:
            ties += 1
    verdict = ("beats" if beats > loses else "loses to" if loses > beats else "ties with") if beats + ties + loses else "-"
    return verdict, beats, ties, loses, missing


def _compare(t: Times, table: str, cases: Sequence[str], gs: str = "GS2", tie: float = 0.02) -> str:
    """How ``gs`` compares with LTI over the cases of ``table``, as text (:func:`_tally`)."""
    verdict, beats, ties, loses, missing = _tally(t, table, cases, gs, tie)
    extra = f", {missing} not settled or missing" if missing else ""
    return f"{gs} {verdict} LTI ({beats} better, {ties} within {100 * tie:.0f} %, {loses} worse{extra})"


def comparison_rows(thesis: Times, ours: Mapping[str, Times],
                    members: Mapping[str, Sequence[Times]] | None = None) -> list[dict[str, Any]]:
    """Per table of 4.1-4.4: whether GS2 beats, ties or loses to LTI, the thesis's and ours per design set
    (with ``members``: the share of ensemble members in which GS2 beats, ties with or loses to LTI)."""
    cases = {"4.1": FIXED + ("moving",), "4.2": FIXED + ("moving",),
             "4.3": ("10", "25", "50", "100", "250", "500"), "4.4": ("10", "25", "50", "100", "250", "500")}
    rows = []
    for table, cs in cases.items():
        row = {"table": table, "thesis": _compare(thesis, table, cs)}
        for name, times in ours.items():
            if times:
                row[name] = _compare(times, table, cs)
            per = (members or {}).get(name) or []
            if times and per:
                verdicts = [_tally(m, table, cs)[0] for m in per]
                said = {"beats": "beats", "ties with": "ties with", "loses to": "loses to", "-": "not settled"}
                row[f"{name} (members)"] = ", ".join(f"{said[v]} in {verdicts.count(v)}" for v in said
                                                     if verdicts.count(v)) + f" of {len(per)}"
        rows.append(row)
    return rows


# ------------------------------------------------------------------ report tables
def _times(ctx) -> tuple[Any, dict[str, Any]]:
    from gantry.runner.tables import load_index   # tables imports this module's builders lazily

    scen = load_index(ctx["out_dir"], "scenarios/index.json")
    return thesis_times(thesis_tables()), {name: computed_times(scen, ids) for name, ids in DESIGN_SETS.items()}


def _member_times(ctx) -> dict[str, list[Times]]:
    from gantry.runner.tables import load_index

    scen = load_index(ctx["out_dir"], "scenarios/index.json")
    n = ensemble_members(scen)
    return {name: [computed_times(scen, ids, m) for m in range(n)] for name, ids in DESIGN_SETS.items()} if n else {}


def section_4_3_table(params, ctx) -> TableSpec:
    """The thesis's Section 4.3 conclusions, checked (gantry.runner.section_4_3)."""
    thesis, ours = _times(ctx)
    members = _member_times(ctx)
    return TableSpec("section_4_3", "The thesis's Section 4.3 conclusions on Tables 4.1/4.2, checked",
                     claim_rows(thesis, ours, members),
                     ["claim", "thesis_statement", "designs", "criterion", "thesis_numbers", "thesis_verdict", "ours",
                      "verdict"] + (["holds_in_members"] if members else []),
                     notes="Each claim is evaluated by the same function on the thesis's printed Tables 4.1/4.2 "
                           "(thesis_numbers, thesis_verdict) and on our settling times, per design set: the "
                           "thesis-weight designs (LTI, GS1-GS3) and the tuned ones (<type>-tuned, "
                           "docs/tuning.md). Times are the worse of joint and tip (tip with the steady offset "
                           "removed, as the thesis's tables); a run that does not settle makes a claim that needs "
                           "it not hold ('not measured': a design the claim needs is not in that set, e.g. no "
                           "GS1-tuned). Criteria put a tolerance on the thesis's numbers (module "
                           "gantry/runner/section_4_3.py).")


def gs_vs_lti_table(params, ctx) -> TableSpec:
    """Per table of 4.1-4.4: GS2 against LTI, the thesis's comparison beside ours."""
    thesis, ours = _times(ctx)
    rows = comparison_rows(thesis, ours, _member_times(ctx))
    names = [k for k in ours if any(k in r for r in rows)]
    cols = ["table", "thesis"] + names + [f"{k} (members)" for k in names if any(f"{k} (members)" in r for r in rows)]
    return TableSpec("gs_vs_lti", "GS2 against LTI in Tables 4.1-4.4 (worse of joint and tip, 2 % = a tie)", rows,
                     cols, notes="Counts of head cases (4.1, 4.2) or distances (4.3, 4.4) where GS2 settles more "
                                 "than 2 % faster (better), within 2 % (tie) or more than 2 % slower (worse) than "
                                 "LTI of the same design set; the thesis column is computed the same way from its "
                                 "printed tables.")
