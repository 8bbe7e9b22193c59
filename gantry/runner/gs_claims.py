"""The thesis's statements on its GS synthesis (Section 4.2), each checked on the designs of
experiments/gs_claims.yaml (report table ``gs_claims``)."""

from __future__ import annotations

from typing import Any

from gantry.reports.columns import failure_reason
from gantry.reports.writer import TableSpec

__all__ = ["GS_CLAIMS", "gs_claims_table"]


#: The thesis's statements on its GS synthesis (Section 4.2) and the designs of experiments/gs_claims.yaml that
#: test them: (claim, thesis statement, reference design, variant designs, what "holds" means).
GS_CLAIMS = (
    ("parameter-dependent X, Y", "Setting either X or Y constant introduces conservatism (Section 4.2.1)",
     "GS2", ("GS2-Yconst", "GS2-Xconst"), "reference gamma below both variants'"),
    ("affine basis (4.29)", "a simple linear dependence was best suited to achieve the control objectives "
     "(Section 4.2.3; gantry's default is quadratic)", "GS2-affine", ("GS2",), "affine gamma within 5 % of the "
     "quadratic one"),
    ("z2 not used", "use of z2 results in bad performance due to early termination of the LMI optimization "
     "process (GS design 1)", "GS2", ("GS2-z2",), "settling (0.5 m, moving head) no later without z2; if neither settles, final error no larger"),
    ("D_K = 0", "D_K was set to be the zero matrix in advance, because the results improved considerably "
     "(GS design 1)", "GS2", ("GS2-Dfree",), "settling (0.5 m, moving head) no later with D_K = 0; if neither settles, final error no larger"),
    ("q_flex reading", "(reading of the lost Figure 4.8; the LTI gamma 1.67 is reproduced with c_14 q_1)",
     "GS2", ("GS2-q1k",), "(no claim: the two readings side by side)"),
)


def gs_claims_table(params, ctx) -> TableSpec:
    """The thesis's GS-synthesis statements, each with the computed numbers of its designs.

    A design that failed (optional designs of experiments/gs_claims.yaml) has no gamma: it is shown with
    its failure and counts as worse than any certified gamma.
    """
    from gantry.runner.tables import load_index   # tables imports this module's builder lazily

    designs = {d["id"]: d for d in load_index(ctx["out_dir"], "designs/index.json")}
    settle: dict[str, float | None] = {}
    final: dict[str, float | None] = {}
    for sc in load_index(ctx["out_dir"], "scenarios/index.json"):
        if sc.get("head") == "moving" and float(sc.get("distance_mm", 0)) == 500 and sc.get("type") == "smooth":
            st = [sc["settling"][p] for p in ("joint", "tip")]
            settle[sc["controller"]] = max(x["time_ms"] for x in st) if all(x["settled"] for x in st) else None
            final[sc["controller"]] = sc.get("metrics", {}).get("final_error_um")

    def gam(i: str) -> float:
        g = (designs.get(i) or {}).get("gamma")
        return float("inf") if g is None else float(g)

    def cell(i: str) -> str:
        d = designs[i]
        if d.get("gamma") is not None:
            return f"{d['gamma']:.3f}"
        return "failed: " + failure_reason(d.get("error", "no gamma"))

    rows = []
    for name, statement, ref, variants, criterion in GS_CLAIMS:
        ids = (ref,) + variants
        if not all(i in designs for i in ids):
            continue
        g = {i: gam(i) for i in ids}
        t = {i: settle.get(i) for i in ids}
        verdict = "-"
        if name == "parameter-dependent X, Y":
            verdict = ("not measured" if g[ref] == float("inf") else
                       "holds" if all(g[ref] < g[v] for v in variants) else "does not hold")
        elif name == "affine basis (4.29)":
            verdict = "holds" if g[ref] <= 1.05 * g[variants[0]] else "does not hold"
        elif name in ("z2 not used", "D_K = 0"):
            a, b = t[ref], t[variants[0]]
            fa, fb = final.get(ref), final.get(variants[0])
            if a is None and b is None:      # neither settles: the one that ends nearer the destination
                verdict = ("not measured" if fa is None or fb is None else
                           f"holds by the final error (neither settles; {abs(fa):.0f} vs {abs(fb):.0f} um)"
                           if abs(fa) <= abs(fb) else
                           f"does not hold by the final error (neither settles; {abs(fa):.0f} vs {abs(fb):.0f} um)")
            else:
                verdict = "holds" if (a is not None and (b is None or a <= b + 1.0)) else "does not hold"
        rows.append({"claim": name, "thesis": statement, "designs": ", ".join(ids),
                     "gamma": "; ".join(cell(i) for i in ids),
                     "settling_ms": ", ".join("-" if i not in settle else "not settled" if t[i] is None
                                              else f"{t[i]:.0f}" for i in ids),
                     "final_error_um": ", ".join("-" if final.get(i) is None else f"{final[i]:.1f}" for i in ids),
                     "criterion": criterion, "verdict": verdict})
    return TableSpec("gs_claims", "The thesis's statements on the GS synthesis, checked", rows,
                     ["claim", "thesis", "designs", "gamma", "settling_ms", "final_error_um", "criterion", "verdict"],
                     notes="Each row compares the reference design (first id) with its variants, all with the same "
                           "weights, grid (4.30), pole region and certified bisection (docs/gs_design.md): gamma is "
                           "the certified L2-gain bound of each (failed: no certified gamma, with the search's "
                           "reason), settling_ms the worse of joint and tip +-10 um settling of the 0.5 m smooth "
                           "move with moving head (where simulated, '-' where not), final_error_um the joint's "
                           "distance to the destination over the last 50 ms of that run.")
