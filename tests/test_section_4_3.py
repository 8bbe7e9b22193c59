"""The Section 4.3 conclusions (gantry/runner/section_4_3.py): on the thesis's own printed Tables 4.1-4.4 every
claim holds with the numbers the thesis states; changed numbers make them fail; a missing design is 'not measured'."""

from __future__ import annotations

import pytest

from gantry.reference import thesis_tables
from gantry.runner.section_4_3 import CLAIMS, claim_rows, comparison_rows, computed_times, thesis_times


@pytest.fixture(scope="module")
def printed():
    return thesis_times(thesis_tables())


def test_every_claim_holds_on_the_thesis_tables(printed):
    rows = claim_rows(printed, {"printed": printed})
    assert [r["claim"] for r in rows] == [c[0] for c in CLAIMS]
    assert all(r["thesis_verdict"] == "holds" and r["verdict"] == "holds" for r in rows), rows
    text = {r["claim"]: r["thesis_numbers"] for r in rows}
    # the percentages the thesis states, recomputed from its tables
    assert "GS3 +11.1 %" in text["a"]                    # "the margin is 11 %"
    assert "LTI tip vs joint +20.7 %" in text["c"]       # "increased by 21 %"
    assert "LTI +18.4 %" in text["d"]                    # "about 18 % larger"


def test_changed_numbers_break_the_claims(printed):
    worse = dict(printed)
    worse[("LTI", "4.2", "moving")] = (363.0, 370.0)     # LTI's bang-bang tip no longer lags
    worse[("GS2", "4.1", "moving")] = (363.0, 500.0)
    verdicts = {r["claim"]: r["verdict"] for r in claim_rows(printed, {"x": worse})}
    assert verdicts == {"a": "does not hold", "b": "does not hold", "c": "does not hold", "d": "does not hold",
                        "e": "holds"}


def test_unsettled_does_not_hold_and_missing_is_not_measured(printed):
    unsettled = dict(printed)
    unsettled[("GS1", "4.1", "moving")] = (None, 390.0)
    missing = {k: v for k, v in printed.items() if k[0] != "GS1"}
    rows = {r["designs"]: r for r in claim_rows(printed, {"unsettled": unsettled, "missing": missing})
            if r["claim"] == "a"}
    assert rows["unsettled"]["verdict"] == "does not hold" and "GS1 does not settle" in rows["unsettled"]["ours"]
    assert rows["missing"]["verdict"] == "not measured"


def test_gs2_against_lti_per_table_on_the_thesis_tables(printed):
    rows = {r["table"]: r["thesis"] for r in comparison_rows(printed, {})}
    # Figure 4.19's reading: LTI slightly better for fixed heads, GS2 ahead with the moving head (4.1); GS2
    # clearly better in bang-bang moves (4.2)
    assert rows["4.1"].startswith("GS2 loses to LTI (0 better, 1 within 2 %, 3 worse")
    assert rows["4.2"].startswith("GS2 beats LTI (2 better, 1 within 2 %, 1 worse")


def test_computed_times_read_the_scenario_index():
    scen = [{"controller": "GS2-tuned", "tables": ["4.1", "4.3"], "head": "moving", "distance_mm": 500.0,
             "settling": {"joint": {"settled": True, "time_ms": 400.0}, "tip": {"settled": False, "time_ms": None}}},
            {"controller": "other", "tables": ["4.1"], "head": "0.2", "distance_mm": 500.0,
             "settling": {"joint": {"settled": True, "time_ms": 1.0}, "tip": {"settled": True, "time_ms": 1.0}}}]
    t = computed_times(scen, {"GS2": "GS2-tuned"})
    assert t == {("GS2", "4.1", "moving"): (400.0, None), ("GS2", "4.3", "500"): (400.0, None)}


def test_claims_and_comparisons_are_counted_over_ensemble_members(printed):
    # member m of every scenario together is one plausible machine: the thesis's own times hold every claim;
    # a member in which LTI's bang-bang tip no longer lags breaks claim c (and d) in that member only
    from gantry.runner.section_4_3 import ensemble_members

    broken = dict(printed)
    broken[("LTI", "4.2", "moving")] = (363.0, 370.0)
    per = [printed, broken, printed]
    rows = {r["claim"]: r for r in claim_rows(printed, {"x": printed}, {"x": per})}
    assert rows["c"]["holds_in_members"] == "2 of 3" and rows["b"]["holds_in_members"] == "3 of 3"
    comp = {r["table"]: r for r in comparison_rows(printed, {"x": printed}, {"x": per})}
    assert comp["4.2"]["x (members)"] == "beats in 2, ties with in 1 of 3"
    scen = [{"controller": "LTI", "tables": ["4.1"], "head": "moving", "distance_mm": 500.0,
             "settling": {"joint": {"settled": True, "time_ms": 1.0}, "tip": {"settled": True, "time_ms": 2.0}},
             "ensemble": {"runs": [{"joint_ms": 1.0, "tip_ms": 2.0}, {"joint_ms": 3.0, "tip_ms": None}]}}]
    assert ensemble_members(scen) == 2 and ensemble_members([{**scen[0], "ensemble": None}]) == 0
    assert computed_times(scen, {"LTI": "LTI"}, member=1) == {("LTI", "4.1", "moving"): (3.0, None)}
