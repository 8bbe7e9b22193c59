"""Report table of the tuned designs: each weight beside the thesis's value (docs/tuning.md)."""

from __future__ import annotations

from gantry.reference import thesis_tables
from gantry.reports.writer import TableSpec

__all__ = ["tuned_weights_table"]


def tuned_weights_table(params, ctx) -> TableSpec:
    """Per tuned design (id <type>-tuned): each weight beside the thesis's value for its design type."""
    exp = ctx["experiment"]
    ref = thesis_tables()["designs"]
    rows = []
    for d in exp.designs:
        if not d.id.endswith("-tuned"):
            continue
        thesis_w = ref.get(d.type, {})
        for name, value in d.weights.model_dump().items():
            base = thesis_w.get(name)
            if value is None and base is None:
                continue
            tuned = base if value is None else value
            rows.append({"design": d.id, "type": d.type, "weight": name, "tuned": tuned, "thesis": base,
                         "ratio": (tuned / base) if isinstance(tuned, (int, float)) and isinstance(base, (int, float))
                         and base else None, "changed": value is not None and value != base})
    return TableSpec("tuned_weights", "Weights of the tuned designs beside the thesis's", rows,
                     ["design", "type", "weight", "tuned", "thesis", "ratio", "changed"],
                     notes="The tuned designs come from `gantry tune` studies (docs/tuning.md; experiments/tuned.yaml "
                           "names each study, its seed and budget). A weight the design does not set takes the "
                           "thesis's value; ratio = tuned / thesis.")
